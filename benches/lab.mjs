// The browser lab's speed (benches/README.md, "The browser lab"): ms per
// frame of the built-in scene at 640x480 in each shading mode (and Phong
// with one sample, at full and at the drag preview's half size), rendered by
// the page's Web Worker in Debian's headless Chromium, beside the native
// single-thread figure of the same build (`gloss render --threads 1`,
// whose "rendered in" is the same work: the scene built and drawn).
//
//   node benches/lab.mjs [GLOSS_BINARY] [RUNS]
//
// Runs from tests/browser's node_modules (playwright-core). Each mode is
// rendered RUNS times (default 7) in the page and natively, interleaved,
// and the medians are printed with the CPU.

import { spawn, execFileSync } from 'node:child_process';
import { readFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '..');
const require = createRequire(join(root, 'tests/browser/package.json'));
const { chromium } = require('playwright-core');
const gloss = process.argv[2] || join(root, 'target/release/gloss');
const runs = Number(process.argv[3] || 7);

const median = (xs) => [...xs].sort((a, b) => a - b)[Math.floor(xs.length / 2)];
const cpu = readFileSync('/proc/cpuinfo', 'utf8').match(/model name\s*:\s*(.*)/)?.[1] ?? 'unknown CPU';

const child = spawn(gloss, ['lab', '--port', '0'], { stdio: ['ignore', 'pipe', 'inherit'] });
const url = await new Promise((ok) => child.stdout.on('data', (d) => {
  const m = String(d).match(/(http:\/\/\S+)/);
  if (m) ok(m[1]);
}));
const { CHROMIUM, FLAGS } = await import('../tests/browser/chromium.mjs');
const browser = await chromium.launch({ executablePath: CHROMIUM, args: FLAGS });
try {
  const tab = await browser.newPage();
  await tab.goto(url);
  await tab.evaluate(() => window.glossLab.ready);
  const base = await tab.evaluate(() => window.glossLab.scene());
  console.log(`${cpu}; ${runs} runs each, medians; the built-in scene (shadows on)`);
  console.log('shading   size     samples   page (wasm) ms   native 1 thread ms   ratio   page frames/s');
  const cases = [
    ['constant', 640, 480, 4], ['gouraud', 640, 480, 4], ['phong', 640, 480, 4],
    ['phong', 640, 480, 1], ['phong', 320, 240, 1],
  ];
  for (const [shading, width, height, samples] of cases) {
    const doc = structuredClone(base);
    for (const o of doc.objects) o.shading = shading;
    doc.render.width = width;
    doc.render.height = height;
    doc.render.samples = samples;
    const page = [], native = [];
    await tab.evaluate((d) => window.glossLab.setScene(d), doc); // warm-up
    for (let i = 0; i < runs; i++) {
      await tab.evaluate((d) => window.glossLab.setScene(d), doc);
      const text = await tab.textContent('#render-time');
      page.push(Number(text.match(/([\d.]+)\s*ms/)[1]));
      const said = execFileSync(gloss, [
        'render', join(root, 'docs/examples/teapot.toml'), '--size', `${width}x${height}`, '--samples', String(samples),
        '--threads', '1', '--shading', shading, '-o', '/tmp/gloss-lab-bench.png',
      ], { encoding: 'utf8' });
      native.push(Number(said.match(/rendered in ([\d.]+) ms/)[1]));
    }
    const [p, n] = [median(page), median(native)];
    const size = `${width}x${height}`;
    console.log(`${shading.padEnd(9)} ${size.padEnd(8)} ${String(samples).padStart(7)} ${p.toFixed(1).padStart(16)} ${n.toFixed(1).padStart(20)} ${(p / n).toFixed(2).padStart(7)} ${(1000 / p).toFixed(1).padStart(15)}`);
  }
} finally {
  await browser.close();
  child.kill();
}
