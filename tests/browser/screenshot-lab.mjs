// The README's picture of the browser lab (docs/images/lab.png): the page
// served by `gloss lab`, the built-in scene, one pixel clicked so that its
// trace shows. docs/images/make.sh runs it.
//
//   node screenshot-lab.mjs GLOSS_BINARY OUT.png

import { spawn } from 'node:child_process';
import { chromium } from 'playwright-core';
import { CHROMIUM, FLAGS } from './chromium.mjs';

const [gloss, out] = process.argv.slice(2);
if (!gloss || !out) {
  console.error('usage: node screenshot-lab.mjs GLOSS_BINARY OUT.png');
  process.exit(2);
}
const child = spawn(gloss, ['lab', '--port', '0'], { stdio: ['ignore', 'pipe', 'inherit'] });
const url = await new Promise((ok, fail) => {
  child.stdout.on('data', (d) => {
    const m = String(d).match(/(http:\/\/\S+)/);
    if (m) ok(m[1]);
  });
  child.on('exit', (code) => fail(new Error(`gloss lab exited (${code})`)));
});
const browser = await chromium.launch({
  executablePath: CHROMIUM,
  args: FLAGS,
});
try {
  const tab = await browser.newPage({ viewport: { width: 1360, height: 1180 } });
  await tab.goto(url);
  await tab.evaluate(() => window.glossLab.ready);
  const box = await tab.locator('#view').boundingBox();
  // A pixel on the teapot's lit side.
  await tab.mouse.click(box.x + box.width * 0.45, box.y + box.height * 0.55);
  await tab.waitForFunction(() => document.getElementById('trace').dataset.rgba);
  await tab.screenshot({ path: out });
  console.log(`${out}: the lab at ${url}`);
} finally {
  await browser.close();
  child.kill();
}
