// The browser lab (docs/lab.md) in Debian's headless Chromium, served by
// `gloss lab` itself:
//
//   node check-lab.mjs GLOSS_BINARY OUT_DIR [ASSETS_DIR]
//
// (with GLOSS_LAB_WEB=DIR it tests the page files of DIR, served by
// `gloss lab --web DIR`, instead of those built into the binary).
//
// 1. The page is valid HTML, loads with no console error, no failed request
//    and none outside the lab's own server, and shows its first render
//    within 5 s.
// 2. Byte identity: for the built-in scene and five scene files (procedural
//    two-part mapping, an image texture, bump + normal + environment maps
//    with files, environment and bump maps made from the scene, the
//    procedural sky as background and in mirrors), the
//    canvas's pixels equal `gloss render`'s PNG of the same scene, and
//    "download scene" gives a file that `gloss render` renders to those
//    same bytes.
// 3. Interactions: the shading select changes the picture; dragging
//    orbits the camera (the scene's eye moves); a click on a pixel shows
//    its trace, whose bytes are the canvas pixel's; dropping an OBJ with
//    its MTL and textures renders it (the shared assets' spider).
// 4. Bad input (a broken OBJ, a PNG claiming to be huge, a text file named
//    .png) shows the library's message in the page, and the page keeps
//    working.
// Exits 0 when all hold; otherwise prints every problem and exits 1.
// scripts/browser-test runs it. On a mismatch the canvas and the native
// picture are written to OUT_DIR as PNGs, with their difference.

import { spawn, execFileSync } from 'node:child_process';
import { mkdirSync, readFileSync, writeFileSync, copyFileSync, existsSync, readdirSync } from 'node:fs';
import { join, resolve, basename, dirname } from 'node:path';
import { inflateSync, deflateSync } from 'node:zlib';
import { fileURLToPath } from 'node:url';
import { HtmlValidate } from 'html-validate';
import { chromium } from 'playwright-core';
import { CHROMIUM, FLAGS } from './chromium.mjs';

const here = dirname(fileURLToPath(import.meta.url));
const root = resolve(here, '../..');

const [gloss, outArg, assetsArg] = process.argv.slice(2);
if (!gloss || !outArg) {
  console.error('usage: node check-lab.mjs GLOSS_BINARY OUT_DIR [ASSETS_DIR]');
  process.exit(2);
}
const out = resolve(outArg);
mkdirSync(out, { recursive: true });
const problems = [];
const note = (s) => console.log(`lab check: ${s}`);
const problem = (s) => {
  problems.push(s);
  console.error(`lab check: PROBLEM: ${s}`);
};

// ------------------------------------------------------------ PNG in and out

/** Decodes an 8-bit RGB or RGBA, non-interlaced PNG (what gloss writes). */
function decodePng(bytes) {
  let at = 8;
  let width = 0, height = 0, type = 0;
  const idat = [];
  while (at < bytes.length) {
    const len = bytes.readUInt32BE(at);
    const kind = bytes.toString('latin1', at + 4, at + 8);
    const data = bytes.subarray(at + 8, at + 8 + len);
    if (kind === 'IHDR') {
      width = data.readUInt32BE(0);
      height = data.readUInt32BE(4);
      if (data[8] !== 8 || data[12] !== 0) throw new Error('only 8-bit non-interlaced PNGs');
      type = data[9];
    } else if (kind === 'IDAT') idat.push(data);
    at += 12 + len;
  }
  const channels = { 2: 3, 6: 4 }[type];
  if (!channels) throw new Error(`PNG colour type ${type} is not RGB or RGBA`);
  const raw = inflateSync(Buffer.concat(idat));
  const stride = width * channels;
  const rows = Buffer.alloc(stride * height);
  for (let y = 0; y < height; y++) {
    const f = raw[y * (stride + 1)];
    const src = raw.subarray(y * (stride + 1) + 1, (y + 1) * (stride + 1));
    const dst = rows.subarray(y * stride, (y + 1) * stride);
    const up = y > 0 ? rows.subarray((y - 1) * stride, y * stride) : Buffer.alloc(stride);
    for (let i = 0; i < stride; i++) {
      const a = i >= channels ? dst[i - channels] : 0;
      const b = up[i];
      const c = i >= channels ? up[i - channels] : 0;
      let p;
      switch (f) {
        case 0: p = 0; break;
        case 1: p = a; break;
        case 2: p = b; break;
        case 3: p = (a + b) >> 1; break;
        case 4: {
          const pa = Math.abs(b - c), pb = Math.abs(a - c), pc = Math.abs(a + b - 2 * c);
          p = pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
          break;
        }
        default: throw new Error(`PNG filter ${f}`);
      }
      dst[i] = (src[i] + p) & 255;
    }
  }
  const rgba = Buffer.alloc(width * height * 4);
  for (let i = 0; i < width * height; i++) {
    for (let k = 0; k < 3; k++) rgba[i * 4 + k] = rows[i * channels + k];
    rgba[i * 4 + 3] = channels === 4 ? rows[i * channels + 3] : 255;
  }
  return { width, height, rgba };
}

/** An RGBA PNG of `rgba` (for the failure pictures); `claim` gives its
 * header another size (a well-formed file that lies about its size). */
function encodePng(width, height, rgba, claim = { width, height }) {
  const crcTable = Array.from({ length: 256 }, (_, n) => {
    let c = n;
    for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
    return c >>> 0;
  });
  const crc = (buf) => {
    let c = 0xffffffff;
    for (const b of buf) c = crcTable[(c ^ b) & 255] ^ (c >>> 8);
    return (c ^ 0xffffffff) >>> 0;
  };
  const chunk = (kind, data) => {
    const head = Buffer.alloc(8);
    head.writeUInt32BE(data.length, 0);
    head.write(kind, 4, 'latin1');
    const tail = Buffer.alloc(4);
    tail.writeUInt32BE(crc(Buffer.concat([head.subarray(4), data])), 0);
    return Buffer.concat([head, data, tail]);
  };
  const ihdr = Buffer.alloc(13);
  ihdr.writeUInt32BE(claim.width, 0);
  ihdr.writeUInt32BE(claim.height, 4);
  ihdr[8] = 8;
  ihdr[9] = 6;
  const raw = Buffer.alloc((width * 4 + 1) * height);
  for (let y = 0; y < height; y++) {
    Buffer.from(rgba.subarray(y * width * 4, (y + 1) * width * 4)).copy(raw, y * (width * 4 + 1) + 1);
  }
  return Buffer.concat([
    Buffer.from([137, 80, 78, 71, 13, 10, 26, 10]),
    chunk('IHDR', ihdr),
    chunk('IDAT', deflateSync(raw)),
    chunk('IEND', Buffer.alloc(0)),
  ]);
}

/** Compares the canvas with a native PNG; on a mismatch writes both and the difference. */
function sameBytes(name, canvas, png) {
  const native = decodePng(png);
  if (canvas.width !== native.width || canvas.height !== native.height) {
    problem(`${name}: the canvas is ${canvas.width}x${canvas.height}, gloss render's picture ${native.width}x${native.height}`);
    return false;
  }
  let differing = 0, worst = 0;
  const diff = Buffer.alloc(native.rgba.length);
  for (let i = 0; i < native.rgba.length; i += 4) {
    let d = 0;
    for (let k = 0; k < 4; k++) d = Math.max(d, Math.abs(native.rgba[i + k] - canvas.rgba[i + k]));
    if (d > 0) differing++;
    worst = Math.max(worst, d);
    const v = d > 0 ? Math.min(255, 64 + d * 16) : 0;
    diff[i] = v; diff[i + 1] = v; diff[i + 2] = v; diff[i + 3] = 255;
  }
  if (differing === 0) return true;
  writeFileSync(join(out, `${name}.actual.png`), encodePng(canvas.width, canvas.height, canvas.rgba));
  writeFileSync(join(out, `${name}.native.png`), png);
  writeFileSync(join(out, `${name}.diff.png`), encodePng(canvas.width, canvas.height, diff));
  problem(`${name}: ${differing} pixel(s) of the canvas differ from gloss render's (by up to ${worst}/255); pictures in ${out}`);
  return false;
}

// ------------------------------------------------------------ the server

function startLab() {
  return new Promise((ok, fail) => {
    // GLOSS_LAB_WEB: test a page folder as it is on disk (gloss lab --web).
    const web = process.env.GLOSS_LAB_WEB ? ['--web', process.env.GLOSS_LAB_WEB] : [];
    const child = spawn(gloss, ['lab', '--port', '0', ...web], { stdio: ['ignore', 'pipe', 'pipe'] });
    let text = '', err = '';
    child.stdout.on('data', (d) => {
      text += d;
      const m = text.match(/gloss lab: (http:\/\/\S+)/);
      if (m) ok({ child, url: m[1] });
    });
    child.stderr.on('data', (d) => (err += d));
    child.on('exit', (code) => fail(new Error(`gloss lab exited (${code}): ${err.trim()}`)));
  });
}

// ------------------------------------------------------------ the page's state

async function canvasBytes(tab) {
  const c = await tab.evaluate(() => {
    const v = document.getElementById('view');
    const px = v.getContext('2d').getImageData(0, 0, v.width, v.height).data;
    return { width: v.width, height: v.height, rgba: Array.from(px) };
  });
  return { width: c.width, height: c.height, rgba: Uint8Array.from(c.rgba) };
}

function hash(bytes) {
  let h = 2166136261;
  for (const b of bytes) h = Math.imul(h ^ b, 16777619) >>> 0;
  return h;
}

/** Waits until the page has drawn a full render after `before` and is idle. */
async function rendered(tab, before, what) {
  try {
    await tab.waitForFunction(
      (n) => Number(document.body.dataset.renders || 0) > n && document.body.dataset.state === 'idle',
      before,
      { timeout: 60000 },
    );
  } catch {
    const error = await tab.textContent('#error').catch(() => '');
    problem(`${what}: no render was drawn within 60 s${error ? ` (the page says: ${error.trim()})` : ''}`);
    return false;
  }
  return true;
}

const renders = (tab) => tab.evaluate(() => Number(document.body.dataset.renders || 0));
const errorText = async (tab) => ((await tab.textContent('#error')) || '').trim();

/** Gives the page files through its file picker (the drop handler's twin). */
async function giveFiles(tab, paths) {
  await tab.setInputFiles('#files', paths);
}

/** Loads a scene file through "load scene"; resolves when it is drawn. */
async function loadScene(tab, path, what) {
  const before = await renders(tab);
  await tab.setInputFiles('#load-scene', path);
  return rendered(tab, before, what);
}

/** "download scene": the TOML the page saves. */
async function download(tab) {
  const [dl] = await Promise.all([tab.waitForEvent('download'), tab.click('#download-scene')]);
  const path = await dl.path();
  return readFileSync(path, 'utf8');
}

function renderNative(scene, png) {
  execFileSync(gloss, ['render', scene, '-o', png], { stdio: ['ignore', 'ignore', 'pipe'] });
  return readFileSync(png);
}

// ------------------------------------------------------------ the checks

async function validate(url) {
  const html = await (await fetch(url)).text();
  const validator = new HtmlValidate({
    extends: ['html-validate:standard', 'html-validate:a11y', 'html-validate:document'],
  });
  const report = await validator.validateString(html, 'web/index.html');
  for (const r of report.results) {
    for (const m of r.messages) problem(`web/index.html:${m.line}:${m.column}: invalid HTML: ${m.message} (${m.ruleId})`);
  }
}

async function main() {
  if (!existsSync(CHROMIUM)) {
    problem(`${CHROMIUM} is missing (apt-get install chromium)`);
    return;
  }
  const { child, url } = await startLab();
  const origin = new URL(url).origin;
  const browser = await chromium.launch({ executablePath: CHROMIUM, headless: true, args: FLAGS });
  try {
    await validate(url);
    const tab = await browser.newPage({ acceptDownloads: true, viewport: { width: 1400, height: 1000 } });
    const consoleErrors = [];
    tab.on('console', (m) => {
      if (m.type() === 'error') consoleErrors.push(m.text());
    });
    tab.on('pageerror', (e) => problem(`script error: ${e.message}`));
    tab.on('request', (r) => {
      if (!r.url().startsWith(origin) && !/^(data|blob):/.test(r.url())) problem(`the page asks outside the lab for ${r.url()}`);
    });
    tab.on('requestfailed', (r) => problem(`request failed: ${r.url()} (${r.failure()?.errorText})`));
    tab.on('response', (r) => {
      if (r.status() >= 400) problem(`${r.url()} answered ${r.status()}`);
    });

    // 1. The first render within 5 s.
    const t0 = Date.now();
    await tab.goto(url, { waitUntil: 'load' });
    try {
      await tab.waitForFunction(() => Number(document.body.dataset.renders || 0) >= 1, null, { timeout: 5000 });
      note(`the first render was drawn ${Date.now() - t0} ms after the page was asked for (${(await tab.textContent('#render-time')).trim()})`);
    } catch {
      problem(`no first render within 5 s (the page says: ${await errorText(tab)})`);
      return;
    }
    await tab.waitForFunction(() => document.body.dataset.state === 'idle', null, { timeout: 60000 });
    if (await errorText(tab)) problem(`the first render shows an error: ${await errorText(tab)}`);

    // 2. Byte identity: the built-in scene as the page starts.
    const work = join(out, 'scenes');
    mkdirSync(work, { recursive: true });
    {
      const toml = await download(tab);
      writeFileSync(join(work, 'default.toml'), toml);
      const png = renderNative(join(work, 'default.toml'), join(work, 'default.png'));
      if (sameBytes('default', await canvasBytes(tab), png)) note('the built-in scene: the canvas is gloss render\'s bytes');
    }
    // ... and scene files, each loaded with its files.
    const data = join(root, 'crates/gloss/tests/data/scenes');
    const flat = join(work, 'mapped');
    mkdirSync(flat, { recursive: true });
    // The page's file picker gives names without folders: the cube faces
    // of sky/ go in as sky_+x.png …, found by the prefix "sky_".
    for (const f of readdirSync(join(data, 'sky'))) copyFileSync(join(data, 'sky', f), join(flat, `sky_${f}`));
    for (const f of ['checker.png', 'tri.gltf']) copyFileSync(join(data, f), join(flat, f));
    writeFileSync(join(flat, 'mapped.toml'), readFileSync(join(data, 'mapped.toml'), 'utf8').replaceAll('"sky/"', '"sky_"'));
    const scenes = [
      { name: 'globe', scene: join(root, 'docs/examples/globe.toml'), files: [] },
      { name: 'textured', scene: join(data, 'textured.toml'), files: [join(data, 'checker.png')] },
      {
        name: 'mapped',
        scene: join(flat, 'mapped.toml'),
        files: readdirSync(flat).filter((f) => !f.endsWith('.toml')).map((f) => join(flat, f)),
      },
      { name: 'reflections', scene: join(root, 'docs/examples/reflections.toml'), files: [] },
      { name: 'sky', scene: join(root, 'docs/examples/sky.toml'), files: [] },
    ];
    for (const s of scenes) {
      if (s.files.length) await giveFiles(tab, s.files);
      if (!(await loadScene(tab, s.scene, s.name))) continue;
      const error = await errorText(tab);
      if (error) {
        problem(`${s.name}: the page shows an error: ${error}`);
        continue;
      }
      const canvas = await canvasBytes(tab);
      const native = renderNative(s.scene, join(work, `${s.name}.png`));
      const same = sameBytes(s.name, canvas, native);
      // The downloaded scene, beside the same files, renders to the same bytes.
      const dir = dirname(s.scene);
      const saved = join(dir === flat ? flat : work, `${s.name}.downloaded.toml`);
      writeFileSync(saved, await download(tab));
      const scene = dir === flat || s.files.length === 0 ? saved : (() => {
        const beside = join(work, s.name);
        mkdirSync(beside, { recursive: true });
        for (const f of s.files) copyFileSync(f, join(beside, basename(f)));
        const p = join(beside, 'lab.toml');
        copyFileSync(saved, p);
        return p;
      })();
      const again = renderNative(scene, join(work, `${s.name}.downloaded.png`));
      const alsoSame = sameBytes(`${s.name}.downloaded`, canvas, again);
      if (same && alsoSame) note(`${s.name}: the canvas is gloss render's bytes, and so is the downloaded scene's render`);
    }

    // 3. Interactions, from the built-in scene again.
    await giveFiles(tab, []);
    if (await loadScene(tab, join(work, 'default.toml'), 'the built-in scene again')) {
      const before = hash((await canvasBytes(tab)).rgba);
      let n = await renders(tab);
      await tab.selectOption('#shading', 'constant');
      if (await rendered(tab, n, 'the shading select')) {
        const after = hash((await canvasBytes(tab)).rgba);
        if (after === before) problem('choosing constant shading did not change the picture');
        else note('constant shading changes the picture');
        const doc = await tab.evaluate(() => window.glossLab.scene());
        if (!doc.objects.every((o) => o.shading === 'constant')) problem(`after choosing constant shading the scene's objects say ${doc.objects.map((o) => o.shading)}`);
      }
      // Orbit: drag across the canvas.
      const eye0 = (await tab.evaluate(() => window.glossLab.scene())).camera.eye;
      const box = await tab.locator('#view').boundingBox();
      n = await renders(tab);
      await tab.mouse.move(box.x + box.width * 0.5, box.y + box.height * 0.5);
      await tab.mouse.down();
      for (let i = 1; i <= 10; i++) await tab.mouse.move(box.x + box.width * (0.5 + i * 0.02), box.y + box.height * 0.5, { steps: 2 });
      await tab.mouse.up();
      if (await rendered(tab, n, 'the orbit')) {
        const eye1 = (await tab.evaluate(() => window.glossLab.scene())).camera.eye;
        if (JSON.stringify(eye0) === JSON.stringify(eye1)) problem(`dragging did not move the eye (${eye0})`);
        else note(`dragging orbits the camera: eye ${eye0.map((v) => v.toFixed(2))} → ${eye1.map((v) => v.toFixed(2))}`);
      }
      // A click on a pixel: its trace's bytes are the canvas pixel's.
      const canvas = await canvasBytes(tab);
      const cx = Math.floor(canvas.width * 0.45), cy = Math.floor(canvas.height * 0.55);
      await tab.mouse.click(box.x + (cx + 0.5) * (box.width / canvas.width), box.y + (cy + 0.5) * (box.height / canvas.height));
      try {
        await tab.waitForFunction(() => document.getElementById('trace').dataset.rgba, null, { timeout: 30000 });
        const t = await tab.evaluate(() => {
          const el = document.getElementById('trace');
          return { x: Number(el.dataset.x), y: Number(el.dataset.y), rgba: el.dataset.rgba, text: el.textContent };
        });
        const i = (t.y * canvas.width + t.x) * 4;
        const pixel = Array.from(canvas.rgba.subarray(i, i + 4)).join(',');
        if (t.x !== cx || t.y !== cy) problem(`a click on canvas pixel (${cx}, ${cy}) traced (${t.x}, ${t.y})`);
        if (t.rgba !== pixel) problem(`the trace of (${t.x}, ${t.y}) ends in ${t.rgba}, the canvas pixel is ${pixel}`);
        else if (!t.text.includes(`(${t.x}, ${t.y})`)) problem(`the trace panel does not name pixel (${t.x}, ${t.y})`);
        else note(`a click traces pixel (${t.x}, ${t.y}): ${t.rgba}, the canvas pixel's bytes`);
      } catch {
        problem(`a click on the canvas showed no trace (the page says: ${await errorText(tab)})`);
      }
    }

    // A dropped OBJ with its MTL and textures.
    const spider = assetsArg ? join(assetsArg, 'assimp-obj') : '';
    if (spider && existsSync(join(spider, 'spider.obj'))) {
      const n = await renders(tab);
      const names = ['spider.obj', 'spider.mtl', 'SpiderTex.jpg', 'drkwood2.jpg', 'engineflare1.jpg', 'wal67ar_small.jpg', 'wal69ar_small.jpg'];
      await giveFiles(tab, names.map((f) => join(spider, f)));
      if (await rendered(tab, n, 'the dropped spider.obj')) {
        const error = await errorText(tab);
        const doc = await tab.evaluate(() => window.glossLab.scene());
        if (error) problem(`the dropped spider.obj shows an error: ${error}`);
        else if (!JSON.stringify(doc.objects).includes('spider.obj')) problem(`after dropping spider.obj the scene's objects are ${JSON.stringify(doc.objects)}`);
        else {
          const toml = await download(tab);
          const beside = join(work, 'spider');
          mkdirSync(beside, { recursive: true });
          for (const f of names) copyFileSync(join(spider, f), join(beside, f));
          writeFileSync(join(beside, 'lab.toml'), toml);
          const png = renderNative(join(beside, 'lab.toml'), join(beside, 'lab.png'));
          if (sameBytes('spider', await canvasBytes(tab), png)) note('a dropped OBJ with its MTL and textures renders, as gloss render renders it');
        }
      }
    } else {
      const msg = `SKIPPED: the dropped-OBJ check because the shared assets (${spider || 'no ASSETS_DIR given'}) are missing`;
      if (process.env.CI === 'true') problem(`${msg} (CI must run it)`);
      else note(msg);
    }

    // 4. Bad input: each shows the library's message and the page goes on.
    const bad = join(out, 'bad');
    mkdirSync(bad, { recursive: true });
    writeFileSync(join(bad, 'broken.obj'), 'v 0 0 0\nv 1 0 0\nf 1 2 7\n');
    // A PNG whose header (its CRC right) claims 100000 x 100000 pixels:
    // refused by the limits from its header, before any pixel is decoded.
    writeFileSync(join(bad, 'huge.png'), encodePng(1, 1, Buffer.from([255, 0, 0, 255]), { width: 100000, height: 100000 }));
    writeFileSync(join(bad, 'words.png'), 'this is not an image\n');
    const texturedWith = (image) => {
      const p = join(bad, `uses-${image}.toml`);
      writeFileSync(p, `[render]\nwidth = 160\nheight = 120\n\n[[lights]]\ntype = "ambient"\n\n[[objects]]\nmesh = { shape = "cube" }\ntexture = { image = "${image}" }\n`);
      return p;
    };
    const cases = [
      { name: 'a broken OBJ', give: [join(bad, 'broken.obj')], scene: null, says: 'broken.obj:3' },
      { name: 'a huge PNG', give: [join(bad, 'huge.png')], scene: texturedWith('huge.png'), says: 'huge.png: Image size exceeds limit' },
      { name: 'a text file named .png', give: [join(bad, 'words.png')], scene: texturedWith('words.png'), says: 'words.png' },
    ];
    for (const c of cases) {
      await giveFiles(tab, c.give);
      if (c.scene) await tab.setInputFiles('#load-scene', c.scene);
      try {
        await tab.waitForFunction((s) => (document.getElementById('error').textContent || '').includes(s), c.says, { timeout: 30000 });
        note(`${c.name}: the page says "${(await errorText(tab)).split('\n')[0]}"`);
      } catch {
        problem(`${c.name}: the page did not show an error naming ${c.says} (it shows: "${await errorText(tab)}")`);
      }
      await tab.waitForFunction(() => document.body.dataset.state === 'idle', null, { timeout: 60000 }).catch(() => {});
      // The page keeps working: the built-in scene renders again, with no error.
      if (await loadScene(tab, join(work, 'default.toml'), `the built-in scene after ${c.name}`)) {
        const error = await errorText(tab);
        if (error) problem(`after ${c.name} a good scene still shows an error: ${error}`);
      }
    }
    // Loading a broken scene file names its line.
    await tab.setInputFiles('#load-scene', { name: 'bad.toml', mimeType: 'text/plain', buffer: Buffer.from('[render]\nwidth = 0\n') });
    try {
      await tab.waitForFunction(() => /:2:\d+/.test(document.getElementById('error').textContent || ''), null, { timeout: 30000 });
      note(`a bad scene file: the page says "${await errorText(tab)}"`);
    } catch {
      problem(`a scene file with width = 0 did not show an error with its line (it shows: "${await errorText(tab)}")`);
    }

    // 5. A render too slow to wait for: Stop ends it, and the page goes on.
    {
      const slow = await tab.evaluate(() => {
        const d = window.glossLab.scene();
        d.render = { ...(d.render || {}), width: 2048, height: 2048, samples: 4 };
        return d;
      });
      const t0 = Date.now();
      // Not awaited: it resolves only once the render is stopped.
      const drawn = tab.evaluate((d) => window.glossLab.setScene(d), slow);
      try {
        await tab.click('#stop-render', { timeout: 20000 });
        await tab.waitForFunction(() => (document.getElementById('error').textContent || '').includes('was stopped'), null, { timeout: 10000 });
        await drawn;
        await tab.waitForFunction(() => document.body.dataset.state === 'idle', null, { timeout: 10000 });
        note(`Stop ended a 2048x2048 render ${Date.now() - t0} ms after it was asked for: "${(await errorText(tab)).split('\n')[0]}"`);
      } catch (e) {
        problem(`Stop did not end a slow render (${e.message.split('\n')[0]}; the page says: "${await errorText(tab)}")`);
      }
      if (await loadScene(tab, join(work, 'default.toml'), 'the built-in scene after Stop')) {
        const error = await errorText(tab);
        if (error) problem(`after Stop a good scene still shows an error: ${error}`);
        else if (sameBytes('default after Stop', await canvasBytes(tab), readFileSync(join(work, 'default.png')))) note('after Stop the page renders again, the same bytes');
      }
    }

    for (const e of consoleErrors) {
      // The errors the page was made to show are not console errors; any other is.
      problem(`console error: ${e}`);
    }
  } finally {
    await browser.close();
    child.kill();
  }
}

try {
  await main();
} catch (e) {
  problem(`the check itself failed: ${e.stack || e}`);
}
if (problems.length > 0) {
  console.error(`lab check: FAILED (${problems.length} problem(s))`);
  process.exit(1);
}
console.log('lab check: passed');
