// Debian's headless Chromium as the browser tests launch it: the binary and
// the flags ../shared/TOOLCHAIN.md gives for it on the project's machines.

export const CHROMIUM = '/usr/bin/chromium';
export const FLAGS = [
  '--headless',
  '--no-sandbox',
  '--disable-gpu',
  '--disable-background-networking',
  '--disable-component-update',
  '--disable-sync',
  '--no-first-run',
  '--disable-quic',
];
