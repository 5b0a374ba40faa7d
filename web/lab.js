// The Gloss lab page: the controls, the canvas and the scene documents.
//
// The page's scene is a *scene document*: a JSON object with exactly the
// keys of a scene file (docs/scene-format.md). Controls edit its keys
// (deleting a key returns it to its default); the worker (worker.js) turns
// it into TOML and renders it with the same library as `gloss render`, so
// the canvas holds that command's bytes.

const $ = (id) => document.getElementById(id);

// ---------------------------------------------------------------- worker

let worker = null;
let nextId = 1;
const calls = new Map();
// The files given to the lab, kept to give them again to a fresh worker.
const heldFiles = new Map();

function startWorker() {
  worker = new Worker(new URL('./worker.js', import.meta.url), { type: 'module' });
  worker.onmessage = onAnswer;
  worker.onerror = onWorkerError;
}

/** After a WebAssembly trap: a fresh worker with the same files. Requests
 * still waiting in the old one fail (a render is asked for again). */
function restartWorker() {
  worker.terminate();
  for (const [, waiting] of calls) waiting.reject(Object.assign(new Error('the lab restarted'), { restarted: true }));
  calls.clear();
  startWorker();
  call('init').catch(() => {});
  if (heldFiles.size) {
    const files = [...heldFiles].map(([name, bytes]) => ({ name, bytes: bytes.slice(0) }));
    call('add_files', { files }, files.map((f) => f.bytes)).catch(() => {});
  }
}

/** Asks the worker; resolves with its answer, rejects with an Error whose
 * message is the library's (`.superseded` when a newer render replaced it). */
function call(type, args = {}, transfer = []) {
  const id = nextId++;
  return new Promise((resolve, reject) => {
    calls.set(id, { resolve, reject });
    worker.postMessage({ id, type, ...args }, transfer);
  });
}

function onAnswer(event) {
  const answer = event.data;
  const waiting = calls.get(answer.id);
  if (!waiting) return;
  calls.delete(answer.id);
  if (answer.ok) {
    waiting.resolve(answer);
  } else {
    const e = new Error(answer.error || 'superseded');
    e.superseded = Boolean(answer.superseded);
    e.job = answer.job;
    if (answer.crashed) {
      e.message += ' (the renderer ran out of memory or stopped; the lab was restarted with the same files)';
      restartWorker();
    }
    waiting.reject(e);
  }
}

function onWorkerError(event) {
  event.preventDefault();
  const why = event.message ? `: ${event.message}` : '';
  showError(`The lab's worker could not start (is web/pkg/gloss_web.js built?)${why}`);
  for (const [, waiting] of calls) waiting.reject(new Error('the worker stopped'));
  calls.clear();
  inFlight = null;
  updateBusy();
}

startWorker();

// ---------------------------------------------------------------- state

const state = {
  vocab: null,
  defaultDoc: null,
  docs: { A: null, B: null },
  source: { A: null, B: null }, // { text, json }: the scene file a document was loaded from
  side: 'A',
  compare: false,
  selected: 0,
  files: [], // names held by the lab
  split: 0.5,
  pictures: null, // the pictures last drawn
  lastFullMs: 0,
};

const SHAPES_FALLBACK = ['teapot', 'uv_sphere', 'icosphere', 'cube', 'cylinder', 'cone', 'torus', 'plane'];
const MODEL_EXT = /\.(obj|gltf|glb)$/i;
const IMAGE_EXT = /\.(png|jpe?g|tga|bmp|hdr|exr|gif|webp|tiff?|pnm|ppm|qoi)$/i;
const FACE_SCHEMES = [
  ['px', 'nx', 'py', 'ny', 'pz', 'nz'],
  ['posx', 'negx', 'posy', 'negy', 'posz', 'negz'],
  ['+x', '-x', '+y', '-y', '+z', '-z'],
  ['right', 'left', 'top', 'bottom', 'front', 'back'],
];
const FACE_KEYS = ['px', 'nx', 'py', 'ny', 'pz', 'nz'];

const PASS_LEGENDS = {
  depth: 'Distance from the camera plane: nearest white, farthest black.',
  normal: 'The interpolated, renormalised shading normal as n/2 + ½.',
  geometric_normal: "The triangle's own normal as n/2 + ½: the facets.",
  uv: "The mesh's (u, v) as red and green.",
  barycentric: "The perspective-correct barycentrics of the triangle's corners.",
  triangle_id: 'A colour per triangle: how the mesh was cut.',
  facing: 'Green where the front of a triangle is seen, red where its back.',
  mip_level: 'The level of detail λ of the diffuse map: blue level 0 … red level 8.',
  texel_density: 'Level-0 texels per pixel: blue 1/16, green 1, red 16.',
  anisotropy: "The footprint's long axis over its short one: blue 1 … red 16.",
  wireframe: 'The picture with the edges of the original polygons.',
  triangle_wireframe: 'The picture with the edges of every triangle.',
  gouraud_vs_phong: '|Gouraud − Phong| per pixel: blue 0 … red 0.25.',
};

// The ramp passes' scales (docs/passes.md): [low, high], or grey for depth.
const PASS_RAMPS = {
  depth: ['near', 'far', true],
  mip_level: ['level 0', 'level 8'],
  texel_density: ['1/16', '16 texels per pixel'],
  anisotropy: ['1', '16'],
  gouraud_vs_phong: ['0', '0.25'],
};

const doc = () => state.docs[state.side];
const objectsOf = (d) => (Array.isArray(d.objects) ? d.objects : []);
const objOf = (d) => objectsOf(d)[Math.min(state.selected, objectsOf(d).length - 1)];
const obj = () => objOf(doc());
const clone = (v) => (v === undefined ? undefined : JSON.parse(JSON.stringify(v)));
const round = (v, digits = 5) => {
  const f = 10 ** digits;
  return Math.round(v * f) / f;
};
const clamp = (v, lo, hi) => Math.min(hi, Math.max(lo, v));

// ---------------------------------------------------------------- colours

function srgbToLinear(c) {
  return c <= 0.04045 ? c / 12.92 : ((c + 0.055) / 1.055) ** 2.4;
}
function linearToSrgb(c) {
  c = clamp(c, 0, 1);
  return c <= 0.0031308 ? 12.92 * c : 1.055 * c ** (1 / 2.4) - 0.055;
}
/** A scene colour (a number or [r, g, b]) as a colour picker's hex. */
function colorToHex(value) {
  const rgb = typeof value === 'number' ? [value, value, value] : Array.isArray(value) ? value : [0, 0, 0];
  return (
    '#' +
    rgb
      .slice(0, 3)
      .map((c) => Math.round(linearToSrgb(Number(c) || 0) * 255).toString(16).padStart(2, '0'))
      .join('')
  );
}
/** A colour picker's sRGB hex as a linear scene colour. */
function hexToColor(hex) {
  const n = parseInt(hex.slice(1), 16);
  const rgb = [(n >> 16) & 255, (n >> 8) & 255, n & 255].map((b) => round(srgbToLinear(b / 255), 5));
  return rgb;
}

// ---------------------------------------------------------------- vectors

const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const add = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
const scale = (a, s) => [a[0] * s, a[1] * s, a[2] * s];
const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const len = (a) => Math.sqrt(dot(a, a));
const norm = (a) => scale(a, 1 / (len(a) || 1));
const vec = (v, fallback) => (Array.isArray(v) && v.length === 3 ? v.map(Number) : fallback);

// ---------------------------------------------------------------- errors and warnings

function showError(text) {
  const el = $('error');
  el.textContent = text;
  el.hidden = !text;
  showSceneText();
}

let sceneTextSeq = 0;

/** Fills the scene file panel (when open) with the TOML the edited side
 * renders, its lines numbered and the line an error names marked. */
async function showSceneText() {
  const panel = $('scene-panel');
  if (!panel || !panel.open || !doc()) return;
  const seq = ++sceneTextSeq;
  const side = state.side;
  const src = state.source[side];
  let text;
  if (src && src.json === JSON.stringify(doc())) text = src.text;
  else {
    try {
      text = (await call('to_toml', { doc: doc() })).toml;
    } catch (e) {
      text = `(no TOML: ${e.message})`;
    }
  }
  if (seq !== sceneTextSeq) return;
  const m = /^lab\.toml:(\d+):/.exec($('error').textContent || '');
  const bad = m ? Number(m[1]) : 0;
  $('scene-text').replaceChildren(
    ...text.replace(/\n$/, '').split('\n').map((line, i) => {
      const span = document.createElement('span');
      span.textContent = line;
      if (i + 1 === bad) span.className = 'bad';
      return span;
    }),
  );
}

function showWarnings(list) {
  const el = $('warnings');
  el.replaceChildren(
    ...list.map((w) => {
      const li = document.createElement('li');
      li.textContent = w;
      return li;
    }),
  );
  el.hidden = list.length === 0;
}

// ---------------------------------------------------------------- rendering

// One render at a time in flight; what is wanted next waits in `wanted`
// (a newer wish replaces an older one). While dragging, previews at a
// lower resolution; FULL_DELAY ms after the last change, the full render.
const FULL_DELAY = 150;
let gen = 0; // bumped by every document change
let inFlight = null;
let wanted = null;
let fullTimer = null;
let renders = 0;
let readyResolve;
const ready = new Promise((resolve) => {
  readyResolve = resolve;
});
let firstDone = false;
const waiters = []; // { gen, resolve }

// Work that will change a document when it is done (files being read,
// a model framed, a scene file parsed): the page is busy meanwhile too.
let pendingEdits = 0;

function updateBusy() {
  document.body.dataset.state = inFlight || wanted || fullTimer || pendingEdits > 0 ? 'busy' : 'idle';
}

/** Runs `fn` (async) with the page busy until it is done. */
async function busyWhile(fn) {
  pendingEdits++;
  updateBusy();
  try {
    return await fn();
  } finally {
    pendingEdits--;
    updateBusy();
  }
}

/** Something changed: render it (a preview now and the full picture soon
 * when `preview`, else the full picture at once). */
function changed(preview = false) {
  gen++;
  requestRender(preview);
}

function requestRender(preview) {
  clearTimeout(fullTimer);
  fullTimer = null;
  if (preview) {
    wanted = { preview: true };
    fullTimer = setTimeout(() => {
      fullTimer = null;
      wanted = { preview: false };
      pump();
    }, FULL_DELAY);
  } else {
    wanted = { preview: false };
  }
  pump();
}

/** What the worker renders for side `s`: the scene file's own text while
 * its document is as loaded (so errors name the file's lines), else the
 * document (a preview: at a lower resolution, one sample). */
function jobFor(s, preview) {
  const d = state.docs[s];
  const src = state.source[s];
  if (!preview && src && src.json === JSON.stringify(d)) return { toml: src.text };
  return { doc: prepared(d, preview) };
}

function prepared(d, preview) {
  const c = clone(d);
  c.render = c.render && typeof c.render === 'object' ? c.render : {};
  if (preview) {
    const w = Number(c.render.width ?? 800);
    const h = Number(c.render.height ?? 600);
    const f = state.lastFullMs > 700 ? 4 : 2;
    c.render.width = Math.max(1, Math.round(w / f));
    c.render.height = Math.max(1, Math.round(h / f));
    c.render.samples = 1;
    delete c.render.supersample;
  }
  return c;
}

function pump() {
  updateBusy();
  if (inFlight || !wanted || !state.docs.A) return;
  const wish = wanted;
  wanted = null;
  const pass = $('view-pass').value || null;
  const sides = state.compare && state.docs.B ? ['A', 'B'] : ['A'];
  const jobs = sides.map((s) => ({ ...jobFor(s, wish.preview), pass }));
  const job = { preview: wish.preview, gen, sides };
  inFlight = job;
  updateBusy();
  call('render', { jobs })
    .then((answer) => {
      draw(answer.pictures, sides, job.preview);
      markTraceStale();
      const w = answer.pictures[0].width;
      const h = answer.pictures[0].height;
      const each = sides.length > 1 ? ' (A and B)' : '';
      $('render-time').textContent = `${Math.round(answer.ms)} ms · ${w}×${h}${job.preview ? ' · preview' : ''}${each}`;
      if (!job.preview || $('error').textContent) showError('');
      const warnings = [];
      answer.pictures.forEach((p, i) => {
        for (const w of p.warnings) warnings.push(sides.length > 1 ? `${sides[i]}: ${w}` : w);
      });
      if (answer.pictures.length > 1 && (answer.pictures[1].width !== w || answer.pictures[1].height !== h)) {
        warnings.push('A and B have different sizes: the canvas shows A alone.');
      }
      showWarnings(warnings);
      if (!job.preview) {
        state.lastFullMs = answer.ms;
        renders++;
        document.body.dataset.renders = String(renders);
        finished(job);
      }
    })
    .catch((e) => {
      if (e.superseded) return;
      if (e.restarted) {
        // lost with the old worker: ask the fresh one
        wanted = wanted || { preview: job.preview };
        return;
      }
      const prefix = sides.length > 1 && e.job !== undefined ? `${sides[e.job]}: ` : '';
      showError(prefix + e.message);
      if (!job.preview) finished(job);
    })
    .finally(() => {
      inFlight = null;
      pump();
    });
}

function finished(job) {
  if (!firstDone) {
    firstDone = true;
    readyResolve();
  }
  for (let i = waiters.length - 1; i >= 0; i--) {
    if (waiters[i].gen <= job.gen) {
      waiters[i].resolve();
      waiters.splice(i, 1);
    }
  }
}

/** A promise resolved when a full render of the documents as they are now
 * has been drawn (or has failed, its error shown). */
function afterRender() {
  return new Promise((resolve) => waiters.push({ gen, resolve }));
}

const canvas = $('view');
// The tests (and the trace) read the canvas back: keep it on the CPU.
const ctx = canvas.getContext('2d', { willReadFrequently: true });

function draw(pictures, sides, preview) {
  state.pictures = pictures;
  state.preview = preview;
  state.pictureSides = sides;
  compose();
}

/** Puts the last pictures on the canvas: A, or A left of the divider and
 * B right of it. */
function compose() {
  const pictures = state.pictures;
  if (!pictures) return;
  const a = pictures[0];
  const b = pictures[1];
  if (canvas.width !== a.width) canvas.width = a.width;
  if (canvas.height !== a.height) canvas.height = a.height;
  if (!state.preview) $('stage').style.setProperty('--aspect', String(a.width / a.height));
  let bytes = a.rgba;
  if (b && b.width === a.width && b.height === a.height) {
    bytes = new Uint8Array(a.rgba);
    const split = clamp(Math.round(state.split * a.width), 0, a.width);
    const row = a.width * 4;
    for (let y = 0; y < a.height; y++) {
      const start = y * row + split * 4;
      bytes.set(b.rgba.subarray(start, (y + 1) * row), start);
    }
  }
  const image = new ImageData(new Uint8ClampedArray(bytes.buffer, bytes.byteOffset, bytes.length), a.width, a.height);
  ctx.putImageData(image, 0, 0);
}

// ---------------------------------------------------------------- select helpers

function fillSelect(sel, items) {
  // items: [value, label] or value
  sel.replaceChildren(
    ...items.map((item) => {
      const [value, label] = Array.isArray(item) ? item : [item, item];
      return new Option(label, value);
    }),
  );
}

/** Selects `value` in `sel`, adding an option for a value the scene file
 * has that the page does not offer (kept as it is). */
function setSelect(sel, value, label) {
  for (const o of [...sel.options]) if (o.dataset.custom) o.remove();
  const v = typeof value === 'string' ? value : JSON.stringify(value);
  if (![...sel.options].some((o) => o.value === v)) {
    const o = new Option(label || `${typeof value === 'string' ? value : v} (from the scene)`, v);
    o.dataset.custom = '1';
    sel.add(o);
  }
  sel.value = v;
}

function setRange(id, value, text) {
  const el = $(id);
  el.value = String(value);
  const out = $(`${id}-out`);
  if (out) out.textContent = text ?? String(value);
}

function enable(ids, on) {
  for (const id of ids) $(id).disabled = !on;
}

// ---------------------------------------------------------------- files

function images() {
  return state.files.filter((n) => IMAGE_EXT.test(n));
}
function models() {
  return state.files.filter((n) => MODEL_EXT.test(n));
}

/** Complete cube maps among the images: [{ key, label, table }]. */
function cubeGroups() {
  const groups = new Map();
  for (const name of images()) {
    const base = name.replace(/\.[^./]+$/, '');
    const lower = base.toLowerCase();
    FACE_SCHEMES.forEach((scheme, si) => {
      scheme.forEach((face, fi) => {
        if (!lower.endsWith(face)) return;
        const prefix = base.slice(0, base.length - face.length);
        // A letter before "px" etc. would be part of another word.
        if (si !== 2 && /[a-z0-9]$/i.test(prefix) && !/[_\-. /]$/.test(prefix) && prefix !== '') return;
        const key = `${si}:${prefix}`;
        if (!groups.has(key)) groups.set(key, { prefix, faces: {} });
        groups.get(key).faces[FACE_KEYS[fi]] = name;
      });
    });
  }
  const out = [];
  for (const [key, g] of groups) {
    if (FACE_KEYS.every((k) => g.faces[k])) {
      const table = {};
      for (const k of FACE_KEYS) table[k] = g.faces[k];
      out.push({ key: `cube:${key}`, label: `cube map ${g.prefix || ''}(${FACE_KEYS.map((k) => g.faces[k].replace(/^.*\//, '')).join(' ')})`, table });
    }
  }
  return out;
}

async function readDropped(dataTransfer) {
  const out = [];
  const entries = [...(dataTransfer.items || [])]
    .map((item) => (item.webkitGetAsEntry ? item.webkitGetAsEntry() : null))
    .filter(Boolean);
  if (entries.length === 0) {
    for (const f of dataTransfer.files || []) out.push({ name: f.name, file: f });
    return out;
  }
  async function walk(entry, path) {
    if (entry.isFile) {
      const file = await new Promise((resolve, reject) => entry.file(resolve, reject));
      out.push({ name: path + entry.name, file });
    } else if (entry.isDirectory) {
      const reader = entry.createReader();
      for (;;) {
        const batch = await new Promise((resolve, reject) => reader.readEntries(resolve, reject));
        if (batch.length === 0) break;
        for (const e of batch) await walk(e, `${path}${entry.name}/`);
      }
    }
  }
  for (const e of entries) await walk(e, '');
  return out;
}

/** Gives the files to the lab; a model among them becomes the scene. */
function addFiles(list) {
  if (list.length === 0) return Promise.resolve();
  return busyWhile(() => addFilesNow(list));
}

async function addFilesNow(list) {
  const files = [];
  for (const { name, file } of list) {
    const bytes = await file.arrayBuffer();
    heldFiles.set(name, bytes.slice(0));
    files.push({ name, bytes });
  }
  try {
    const answer = await call('add_files', { files }, files.map((f) => f.bytes));
    state.files = answer.names;
  } catch (e) {
    showError(e.message);
    return;
  }
  refreshFileOptions();
  const model = list.map((f) => f.name).find((n) => MODEL_EXT.test(n));
  if (model) {
    await openModelNow(model);
  } else {
    syncControls();
    changed(false); // a scene may name the files just given
  }
}

function openModel(name) {
  return busyWhile(() => openModelNow(name));
}

async function openModelNow(name) {
  const [w, h] = sizeOf(doc());
  try {
    const answer = await call('model_scene', { name, width: w, height: h });
    // A model keeps the page's samples (a loaded scene file brings its own).
    if (!answer.doc.render) answer.doc.render = {};
    answer.doc.render.samples = Number($('samples').value) || 4;
    replaceDoc(answer.doc, state.side);
  } catch (e) {
    showError(e.message);
    syncControls();
  }
}

function refreshFileOptions() {
  const names = state.files;
  const ims = images();
  const mods = models();
  const parts = [];
  if (mods.length) parts.push(`models: ${mods.join(', ')}`);
  if (ims.length) parts.push(`images: ${ims.join(', ')} (choose them as a texture, bump or normal map or environment)`);
  const other = names.filter((n) => !IMAGE_EXT.test(n) && !MODEL_EXT.test(n));
  if (other.length) parts.push(`other: ${other.join(', ')}`);
  $('file-list').textContent = names.length ? `Files: ${parts.join('; ')}.` : 'No files yet.';
  buildOptions();
}

// ---------------------------------------------------------------- options from the vocabulary and files

function buildOptions() {
  const v = state.vocab;
  const shapes = v.shapes || SHAPES_FALLBACK;
  const shapeGroup = document.createElement('optgroup');
  shapeGroup.label = "built-in shapes (replace the object's mesh)";
  shapeGroup.append(...shapes.map((s) => new Option(s, `shape:${s}`)));
  const groups = [shapeGroup];
  if (models().length) {
    const fileGroup = document.createElement('optgroup');
    fileGroup.label = 'model files (a new scene that frames the model)';
    fileGroup.append(...models().map((m) => new Option(`file: ${m}`, `file:${m}`)));
    groups.push(fileGroup);
  }
  $('shape').replaceChildren(...groups);
  const procs = v.procedurals || [];
  const imageOptions = images().map((i) => [`image:${i}`, `image: ${i}`]);
  fillSelect($('tex-source'), [['none', 'none'], ...procs.map((p) => [`procedural:${p}`, `procedural: ${p}`]), ...imageOptions]);
  const bumpProcs = ['lecture_bump', ...procs.filter((p) => p !== 'lecture_bump')];
  fillSelect($('bump-source'), [['none', 'none'], ...bumpProcs.map((p) => [`procedural:${p}`, `procedural: ${p}`]), ...imageOptions]);
  fillSelect($('nmap-source'), [['none', 'none'], ...imageOptions]);
  fillSelect($('env-source'), [
    ['none', 'none'],
    ['sky', 'procedural sky'],
    ...cubeGroups().map((g) => [g.key, g.label]),
    ...imageOptions,
  ]);
}

function buildVocabularyOptions() {
  const v = state.vocab;
  fillSelect($('lighting-model'), v.lighting_models || ['phong', 'blinn']);
  fillSelect($('tex-filter'), v.filters || ['trilinear']);
  fillSelect($('tex-wrap'), v.wraps || ['repeat', 'clamp', 'mirror']);
  const surfaces = [['uv', "uv (the mesh's own)"], ...(v.surfaces || []).map((s) => [s, `S-surface: ${s}`])];
  fillSelect($('tex-surface'), surfaces);
  fillSelect($('bump-surface'), surfaces);
  fillSelect($('tex-via'), v.o_mappings || ['surface_normal']);
  fillSelect($('bump-via'), v.o_mappings || ['surface_normal']);
  fillSelect($('bump-space'), v.bump_spaces || ['surface', 'texel']);
  fillSelect($('combine'), v.combines || ['add', 'mix', 'multiply']);
  fillSelect($('tone-map'), v.tone_maps || ['none']);
  fillSelect($('env-kind'), ['sphere', 'cylinder', 'cross'].map((k) => [k, { sphere: 'panorama (sphere)', cylinder: 'cylinder panorama', cross: 'cube cross' }[k]]));
  fillSelect($('view-pass'), [['', 'the picture'], ...(v.passes || []).map((p) => [p, `pass: ${p}`])]);
  buildOptions();
}

// ---------------------------------------------------------------- documents

function sizeOf(d) {
  const r = d.render || {};
  return [Number(r.width ?? 800), Number(r.height ?? 600)];
}

/** Makes `d` the document of `side`, with the page's rules: samples from
 * the samples control (4 when the document has none). */
function normalise(d) {
  if (!d || typeof d !== 'object' || Array.isArray(d)) throw new Error('a scene document is a JSON object');
  d = clone(d);
  if (!d.render || typeof d.render !== 'object') d.render = {};
  if (d.render.samples === undefined) d.render.samples = 4;
  return d;
}

/** Makes `d` the document of `side`; `text`, when given, is the scene file
 * it was read from (rendered as it is until the document changes). */
function replaceDoc(d, side, text) {
  state.docs[side] = normalise(d);
  state.source[side] = text ? { text, json: JSON.stringify(state.docs[side]) } : null;
  if (state.compare && side === 'A' && !state.docs.B) {
    state.docs.B = clone(state.docs.A);
    state.source.B = state.source.A;
  }
  state.selected = 0;
  syncControls();
  changed(false);
}

/** Edits the document the controls edit (A or B) and renders. */
function edit(fn, preview = false) {
  const d = doc();
  if (!d) return;
  fn(d);
  changed(preview);
}

function editObject(fn, preview = false) {
  edit((d) => {
    const o = objOf(d);
    if (o) fn(o, d);
  }, preview);
}

// ---------------------------------------------------------------- controls from the document

function syncControls() {
  const d = doc();
  if (!d) return;
  const objects = objectsOf(d);
  state.selected = clamp(state.selected, 0, Math.max(0, objects.length - 1));
  fillSelect(
    $('object'),
    objects.map((o, i) => [String(i), `${i}: ${objectName(o)}`]),
  );
  $('object').value = String(state.selected);
  $('object').disabled = objects.length === 0;
  const o = objOf(d) || {};

  // mesh
  if (typeof o.mesh === 'string') setSelect($('shape'), `file:${o.mesh}`, `file: ${o.mesh}`);
  else if (o.mesh && typeof o.mesh === 'object') setSelect($('shape'), `shape:${o.mesh.shape}`, String(o.mesh.shape));
  $('shape').disabled = objects.length === 0;

  // shading
  setSelect($('shading'), o.shading === 'flat' ? 'constant' : o.shading || 'phong');

  // material
  const m = o.material && typeof o.material === 'object' ? o.material : null;
  $('material-note').textContent = m
    ? "This object's material (it replaces the mesh's MTL material and maps)."
    : "Not set: the mesh's own material (MTL) or the defaults. Editing writes a material, which replaces the MTL's (its maps too).";
  $('ka').value = colorToHex(m?.ka ?? 0.1);
  $('kd').value = colorToHex(m?.kd ?? 0.7);
  $('ks').value = colorToHex(m?.ks ?? 0.3);
  setRange('shininess', m?.shininess ?? 32);
  setSelect($('lighting-model'), m?.model ?? 'phong');
  $('material-reset').disabled = !m;

  syncLights(d);
  syncTexture(o);
  syncBump(o);
  syncEnvironment(d, o);

  // camera
  const cam = cameraOf(d);
  setRange('fov', round(cam.fov, 1), `${round(cam.fov, 1)}°`);
  $('fov').disabled = cam.ortho;

  // render
  const r = d.render || {};
  setSelect($('samples'), String(r.samples ?? 4));
  const [w, h] = sizeOf(d);
  setSelect($('size'), `${w}x${h}`, `${w}×${h}`);
  setSelect($('tone-map'), r.tone_map ?? 'none');
  setRange('exposure', r.exposure ?? 0);
}

function objectName(o) {
  if (typeof o.name === 'string') return o.name;
  if (typeof o.mesh === 'string') return o.mesh.replace(/^.*\//, '').replace(/\.[^.]*$/, '');
  if (o.mesh && typeof o.mesh === 'object') return o.mesh.shape;
  return 'object';
}

function sourceOf(t) {
  if (!t || typeof t !== 'object') return ['none'];
  if (typeof t.procedural === 'string') return [`procedural:${t.procedural}`, `procedural: ${t.procedural}`];
  if (typeof t.image === 'string') return [`image:${t.image}`, `image: ${t.image} (not among the files)`];
  return [JSON.stringify(t), 'from the scene'];
}

function mappingOf(t) {
  const m = t && t.mapping;
  if (m && typeof m === 'object') return [m.surface, m.via ?? 'surface_normal'];
  return ['uv', 'surface_normal'];
}

function syncTexture(o) {
  const t = o.texture && typeof o.texture === 'object' ? o.texture : null;
  setSelect($('tex-source'), ...sourceOf(t));
  const on = Boolean(t);
  enable(['tex-size', 'tex-scale', 'tex-surface', 'tex-via', 'tex-filter', 'tex-wrap', 'tex-aniso', 'tex-lod-bias'], on);
  $('tex-size').disabled = !(t && t.procedural);
  $('tex-size').value = String(t && t.size !== undefined ? (Array.isArray(t.size) ? t.size[0] : t.size) : 512);
  const sc = t && Array.isArray(t.scale) ? t.scale[0] : 1;
  setRange('tex-scale', sc);
  const [surface, via] = mappingOf(t);
  setSelect($('tex-surface'), surface);
  setSelect($('tex-via'), via);
  $('tex-via').disabled = !on || surface === 'uv';
  setSelect($('tex-filter'), t?.filter ?? 'trilinear');
  setSelect($('tex-wrap'), t?.wrap ?? 'repeat');
  setRange('tex-aniso', t?.max_anisotropy ?? 16);
  setRange('tex-lod-bias', t?.lod_bias ?? 0);
}

function syncBump(o) {
  const b = o.bump && typeof o.bump === 'object' ? o.bump : null;
  setSelect($('bump-source'), ...sourceOf(b));
  enable(['bump-strength', 'bump-space', 'bump-surface', 'bump-via'], Boolean(b));
  setRange('bump-strength', b?.strength ?? 0.05);
  setSelect($('bump-space'), b?.space ?? 'surface');
  const [surface, via] = mappingOf(b);
  setSelect($('bump-surface'), surface);
  setSelect($('bump-via'), via);
  $('bump-via').disabled = !b || surface === 'uv';
  const n = o.normal_map && typeof o.normal_map === 'object' ? o.normal_map : null;
  setSelect($('nmap-source'), ...sourceOf(n));
  $('nmap-scale').disabled = !n;
  setRange('nmap-scale', n?.scale ?? 1);
}

/** The environment's table shown by the controls, from the background or
 * the first reflection that has one. */
function envOfDoc(d) {
  const bg = d.render?.environment;
  if (bg && typeof bg === 'object') return bg;
  for (const o of objectsOf(d)) {
    const e = o.reflection?.environment;
    if (e && typeof e === 'object') return e;
  }
  return null;
}

function syncEnvironment(d, o) {
  const env = envOfDoc(d);
  let kind = $('env-kind').value || 'sphere';
  if (!env) setSelect($('env-source'), 'none');
  else if (env.procedural === 'sky') setSelect($('env-source'), 'sky');
  else if (env.cube && typeof env.cube === 'object') {
    const g = cubeGroups().find((c) => FACE_KEYS.every((k) => c.table[k] === env.cube[k]));
    if (g) setSelect($('env-source'), g.key);
    else setSelect($('env-source'), JSON.stringify(env), 'cube map from the scene');
  } else {
    const k = ['sphere', 'cylinder', 'cross'].find((key) => typeof env[key] === 'string');
    if (k && images().includes(env[k])) {
      kind = k;
      setSelect($('env-source'), `image:${env[k]}`);
    } else {
      setSelect($('env-source'), JSON.stringify(env), `${Object.keys(env).join(', ')} from the scene`);
    }
  }
  $('env-kind').value = kind;
  $('env-kind').disabled = !$('env-source').value.startsWith('image:');
  $('env-background').checked = Boolean(d.render?.environment);
  $('env-background').disabled = !env;
  const refl = o.reflection && typeof o.reflection === 'object' ? o.reflection : null;
  let rv = 'off';
  if (refl) rv = refl.environment === 'scene' ? 'scene' : 'environment';
  $('reflection').value = rv;
  $('reflection').querySelector('option[value="environment"]').disabled = !env && rv !== 'environment';
  enable(['reflectivity', 'combine'], Boolean(refl));
  const rho = refl?.reflectivity;
  setRange('reflectivity', Array.isArray(rho) ? rho[0] : rho ?? 0.8);
  setSelect($('combine'), refl?.combine ?? 'add');
  $('bounces').value = String(d.render?.bounces ?? 1);
}

/** The environment table the controls choose, or null. */
function envTable() {
  const v = $('env-source').value;
  if (v === 'none') return null;
  if (v === 'sky') return { procedural: 'sky' };
  if (v.startsWith('cube:')) {
    const g = cubeGroups().find((c) => c.key === v);
    return g ? { cube: { ...g.table } } : null;
  }
  if (v.startsWith('image:')) return { [$('env-kind').value || 'sphere']: v.slice(6) };
  try {
    return JSON.parse(v);
  } catch {
    return null;
  }
}

// ---------------------------------------------------------------- lights

const LIGHT_TYPES = ['ambient', 'directional', 'point', 'spot'];

function syncLights(d) {
  const box = $('lights');
  const lights = Array.isArray(d.lights) ? d.lights : [];
  // The fieldsets are made anew: keep the keyboard focus where it was.
  const focused = box.contains(document.activeElement) ? document.activeElement.id : '';
  box.replaceChildren(...lights.map((l, i) => lightFieldset(l, i)));
  if (focused && $(focused)) $(focused).focus();
}

function lightFieldset(l, i) {
  const fs = document.createElement('fieldset');
  fs.className = 'light';
  const legend = document.createElement('legend');
  legend.textContent = `Light ${i + 1}: ${l.type}`;
  fs.append(legend);
  const id = (k) => `light-${i}-${k}`;
  const row = (key, labelText, control) => {
    const div = document.createElement('div');
    div.className = 'row';
    const label = document.createElement('label');
    label.textContent = labelText;
    label.htmlFor = control.id || '';
    div.append(label, control);
    fs.append(div);
    return div;
  };
  const editLight = (fn, preview = false) =>
    edit((dd) => {
      const light = dd.lights?.[i];
      if (light) fn(light);
    }, preview);

  const type = document.createElement('select');
  type.id = id('type');
  fillSelect(type, LIGHT_TYPES);
  type.value = l.type;
  type.addEventListener('change', () => {
    editLight((light) => retype(light, type.value));
    syncControls();
  });
  row('type', 'type', type);

  const vec3 = (key, fallback) => {
    const wrap = document.createElement('span');
    wrap.className = 'vec3';
    wrap.id = id(key);
    const v = vec(l[key], fallback);
    ['x', 'y', 'z'].forEach((axis, k) => {
      const input = document.createElement('input');
      input.type = 'number';
      input.step = '0.1';
      input.id = id(`${key}-${axis}`);
      input.value = String(v[k]);
      input.setAttribute('aria-label', `light ${i + 1} ${key} ${axis}`);
      input.addEventListener('change', () => {
        const n = Number(input.value);
        if (!Number.isFinite(n)) return;
        editLight((light) => {
          const cur = vec(light[key], fallback).slice();
          cur[k] = n;
          light[key] = cur;
        });
      });
      wrap.append(input);
    });
    const div = document.createElement('div');
    div.className = 'row';
    const label = document.createElement('label');
    label.textContent = key;
    label.htmlFor = id(`${key}-x`);
    div.append(label, wrap);
    fs.append(div);
  };
  if (l.type === 'directional' || l.type === 'spot') vec3('direction', [-1, -1, -1]);
  if (l.type === 'point' || l.type === 'spot') vec3('position', [3, 4, 5]);

  const color = document.createElement('input');
  color.type = 'color';
  color.id = id('color');
  color.value = colorToHex(l.color ?? 1);
  color.addEventListener('input', () => editLight((light) => (light.color = hexToColor(color.value)), true));
  row('color', 'colour', color);

  const intensity = document.createElement('input');
  intensity.type = 'range';
  intensity.min = '0';
  intensity.max = '3';
  intensity.step = '0.05';
  intensity.id = id('intensity');
  intensity.value = String(l.intensity ?? 1);
  const out = document.createElement('output');
  out.htmlFor = intensity.id;
  out.textContent = String(l.intensity ?? 1);
  intensity.addEventListener('input', () => {
    out.textContent = intensity.value;
    editLight((light) => (light.intensity = Number(intensity.value)), true);
  });
  row('intensity', 'intensity', intensity).append(out);

  if (l.type === 'spot') {
    for (const [key, text, dflt] of [
      ['inner_angle', 'inner angle', 0],
      ['outer_angle', 'outer angle', 45],
    ]) {
      const angle = document.createElement('input');
      angle.type = 'range';
      angle.min = key === 'inner_angle' ? '0' : '1';
      angle.max = '90';
      angle.step = '1';
      angle.id = id(key);
      angle.value = String(l[key] ?? dflt);
      const o = document.createElement('output');
      o.htmlFor = angle.id;
      o.textContent = `${angle.value}°`;
      angle.addEventListener('input', () => {
        o.textContent = `${angle.value}°`;
        editLight((light) => {
          const v = Number(angle.value);
          if (v === dflt) delete light[key];
          else light[key] = v;
        }, true);
      });
      row(key, text, angle).append(o);
    }
  }

  if (l.type !== 'ambient') {
    const shadows = document.createElement('input');
    shadows.type = 'checkbox';
    shadows.id = id('shadows');
    shadows.checked = l.shadows === true;
    shadows.addEventListener('change', () => editLight((light) => (light.shadows = shadows.checked)));
    row('shadows', 'shadows', shadows);
  }

  const remove = document.createElement('button');
  remove.type = 'button';
  remove.textContent = `Remove light ${i + 1}`;
  remove.addEventListener('click', () => {
    edit((dd) => dd.lights?.splice(i, 1));
    syncControls();
  });
  const div = document.createElement('div');
  div.className = 'row buttons';
  div.append(remove);
  fs.append(div);
  return fs;
}

function retype(light, type) {
  const old = light.type;
  light.type = type;
  const pos = vec(light.position, null);
  const dir = vec(light.direction, null);
  if (type === 'ambient') {
    for (const k of Object.keys(light)) if (!['type', 'color', 'intensity'].includes(k)) delete light[k];
    return;
  }
  if (type === 'directional' || type === 'spot') light.direction = dir || (pos ? scale(pos, -1) : [-1, -1, -1]);
  else delete light.direction;
  if (type === 'point' || type === 'spot') light.position = pos || (dir ? scale(norm(dir), -6) : [3, 4, 5]);
  else delete light.position;
  if (type !== 'spot') {
    delete light.inner_angle;
    delete light.outer_angle;
  }
  if (type === 'directional') delete light.attenuation;
  else delete light.shadow_box;
  if (old !== type && light.shadow_resolution !== undefined && type !== 'directional' && light.shadow_resolution > 2048) {
    light.shadow_resolution = 2048;
  }
}

// ---------------------------------------------------------------- control handlers

function on(id, event, fn) {
  $(id).addEventListener(event, fn);
}

function wireControls() {
  on('object', 'change', () => {
    state.selected = Number($('object').value) || 0;
    syncControls();
  });

  on('shape', 'change', () => {
    const v = $('shape').value;
    if (v.startsWith('file:')) {
      openModel(v.slice(5));
      return;
    }
    const o = obj();
    if (!o) return;
    // A framed model's camera (tight near and far planes) would not suit
    // the shape: frame the new mesh too.
    const wasFile = typeof o.mesh === 'string';
    o.mesh = { shape: v.slice(6) };
    o.name = v.slice(6);
    syncControls();
    if (wasFile) frameCamera();
    else changed(false);
  });

  // A folder keeps its files' paths (an MTL's "textures/brick.png" is found).
  $('folder').webkitdirectory = true;
  on('folder', 'change', () => {
    const input = $('folder');
    const list = [...input.files].map((f) => ({ name: f.webkitRelativePath || f.name, file: f }));
    input.value = '';
    addFiles(list);
  });
  on('files', 'change', () => {
    const input = $('files');
    const list = [...input.files].map((f) => ({ name: f.name, file: f }));
    input.value = '';
    addFiles(list);
  });

  on('reset-camera', 'click', () => frameCamera());
  on('scene-panel', 'toggle', showSceneText);
  on('side', 'change', showSceneText);
  on('fov', 'input', () => {
    $('fov-out').textContent = `${$('fov').value}°`;
    setCamera((cam) => (cam.fov = Number($('fov').value)), true);
  });
  on('forget-files', 'click', async () => {
    try {
      await call('clear_files');
    } catch (e) {
      showError(e.message);
      return;
    }
    heldFiles.clear();
    state.files = [];
    refreshFileOptions();
    syncControls();
    changed(false);
  });

  on('default-scene', 'click', () => replaceDoc(startDoc(), state.side));

  on('load-scene', 'change', () => {
    const input = $('load-scene');
    const file = input.files[0];
    input.value = '';
    if (!file) return;
    busyWhile(async () => {
      try {
        const text = await file.text();
        const answer = await call('to_doc', { toml: text });
        replaceDoc(answer.doc, state.side, text);
      } catch (e) {
        showError(e.message);
      }
    });
  });

  on('download-scene', 'click', async () => {
    try {
      const answer = await call('to_toml', { doc: doc() });
      const url = URL.createObjectURL(new Blob([answer.toml], { type: 'application/toml' }));
      const a = document.createElement('a');
      a.href = url;
      a.download = 'lab.toml';
      document.body.append(a);
      a.click();
      a.remove();
      setTimeout(() => URL.revokeObjectURL(url), 1000);
    } catch (e) {
      showError(e.message);
    }
  });

  on('shading', 'change', () => {
    const v = $('shading').value;
    if ($('shading-selected').checked) editObject((o) => (o.shading = v));
    else edit((d) => objectsOf(d).forEach((o) => (o.shading = v)));
  });

  // material
  const material = (o) => {
    if (!o.material || typeof o.material !== 'object') o.material = {};
    return o.material;
  };
  for (const k of ['ka', 'kd', 'ks']) {
    on(k, 'input', () => {
      editObject((o) => (material(o)[k] = hexToColor($(k).value)), true);
      $('material-reset').disabled = false;
    });
  }
  on('shininess', 'input', () => {
    $('shininess-out').textContent = $('shininess').value;
    editObject((o) => (material(o).shininess = Number($('shininess').value)), true);
  });
  on('lighting-model', 'change', () => editObject((o) => (material(o).model = $('lighting-model').value)));
  on('material-reset', 'click', () => {
    editObject((o) => delete o.material);
    syncControls();
  });

  on('add-light', 'click', () => {
    edit((d) => {
      if (!Array.isArray(d.lights)) d.lights = [];
      d.lights.push({ type: 'directional', direction: [-1, -1, -1], intensity: 0.5 });
    });
    syncControls();
  });

  // texture
  on('tex-source', 'change', () => {
    editObject((o) => {
      o.texture = retexture(o.texture, $('tex-source').value, { size: Number($('tex-size').value) || 512 });
      if (!o.texture) delete o.texture;
    });
    syncControls();
  });
  const texKey = (key, value, dflt, preview = false) =>
    editObject((o) => {
      if (!o.texture || typeof o.texture !== 'object') return;
      if (value === dflt) delete o.texture[key];
      else o.texture[key] = value;
    }, preview);
  on('tex-size', 'change', () => {
    const n = Math.round(Number($('tex-size').value));
    if (n >= 1) texKey('size', n, 512);
  });
  on('tex-scale', 'input', () => {
    const s = Number($('tex-scale').value);
    $('tex-scale-out').textContent = String(s);
    editObject((o) => {
      if (!o.texture) return;
      if (s === 1) delete o.texture.scale;
      else o.texture.scale = [s, s];
    }, true);
  });
  on('tex-surface', 'change', () => {
    editObject((o) => remap(o.texture, $('tex-surface').value, $('tex-via').value));
    syncControls();
  });
  on('tex-via', 'change', () => editObject((o) => revia(o.texture, $('tex-via').value)));
  on('tex-filter', 'change', () => texKey('filter', $('tex-filter').value, 'trilinear'));
  on('tex-wrap', 'change', () => {
    const v = $('tex-wrap').value;
    texKey('wrap', v.startsWith('[') ? JSON.parse(v) : v, 'repeat');
  });
  on('tex-aniso', 'input', () => {
    $('tex-aniso-out').textContent = $('tex-aniso').value;
    texKey('max_anisotropy', Number($('tex-aniso').value), 16, true);
  });
  on('tex-lod-bias', 'input', () => {
    $('tex-lod-bias-out').textContent = $('tex-lod-bias').value;
    texKey('lod_bias', Number($('tex-lod-bias').value), 0, true);
  });
  on('watch-mip', 'click', () => {
    $('view-pass').value = $('view-pass').value === 'mip_level' ? '' : 'mip_level';
    viewChanged();
  });

  // bump and normal maps
  on('bump-source', 'change', () => {
    editObject((o) => {
      const v = $('bump-source').value;
      const fresh = !o.bump;
      o.bump = retexture(o.bump, v, { size: 512 });
      if (!o.bump) delete o.bump;
      else if (fresh) o.bump.strength = Number($('bump-strength').value);
    });
    syncControls();
  });
  const bumpKey = (key, value, dflt, preview = false) =>
    editObject((o) => {
      if (!o.bump) return;
      if (value === dflt) delete o.bump[key];
      else o.bump[key] = value;
    }, preview);
  on('bump-strength', 'input', () => {
    $('bump-strength-out').textContent = $('bump-strength').value;
    bumpKey('strength', Number($('bump-strength').value), undefined, true);
  });
  on('bump-space', 'change', () => bumpKey('space', $('bump-space').value, 'surface'));
  on('bump-surface', 'change', () => {
    editObject((o) => remap(o.bump, $('bump-surface').value, $('bump-via').value));
    syncControls();
  });
  on('bump-via', 'change', () => editObject((o) => revia(o.bump, $('bump-via').value)));
  on('nmap-source', 'change', () => {
    editObject((o) => {
      const v = $('nmap-source').value;
      const fresh = !o.normal_map;
      o.normal_map = retexture(o.normal_map, v, {});
      if (!o.normal_map) delete o.normal_map;
      else if (fresh && Number($('nmap-scale').value) !== 1) o.normal_map.scale = Number($('nmap-scale').value);
    });
    syncControls();
  });
  on('nmap-scale', 'input', () => {
    $('nmap-scale-out').textContent = $('nmap-scale').value;
    editObject((o) => {
      if (!o.normal_map) return;
      const s = Number($('nmap-scale').value);
      if (s === 1) delete o.normal_map.scale;
      else o.normal_map.scale = s;
    }, true);
  });

  // environment and reflection
  const envChanged = () => {
    const table = envTable();
    edit((d) => {
      if (!d.render) d.render = {};
      if (table && $('env-background').checked) d.render.environment = clone(table);
      else delete d.render.environment;
      for (const o of objectsOf(d)) {
        const r = o.reflection;
        if (r && typeof r === 'object' && typeof r.environment === 'object') {
          if (table) r.environment = clone(table);
          else delete o.reflection;
        }
      }
    });
    syncControls();
  };
  on('env-source', 'change', () => {
    // A new environment is shown as the background unless asked otherwise.
    if (!doc().render?.environment && envOfDoc(doc()) === null) $('env-background').checked = true;
    envChanged();
  });
  on('env-kind', 'change', envChanged);
  on('env-background', 'change', envChanged);
  on('reflection', 'change', () => {
    const v = $('reflection').value;
    editObject((o) => {
      if (v === 'off') {
        delete o.reflection;
        return;
      }
      const r = o.reflection && typeof o.reflection === 'object' ? o.reflection : {};
      if (v === 'scene') {
        r.environment = 'scene';
      } else {
        const table = envTable();
        if (!table) return;
        r.environment = table;
        delete r.face_size;
      }
      if (r.reflectivity === undefined && Number($('reflectivity').value) !== 0.8) r.reflectivity = Number($('reflectivity').value);
      o.reflection = r;
    });
    syncControls();
  });
  on('reflectivity', 'input', () => {
    $('reflectivity-out').textContent = $('reflectivity').value;
    editObject((o) => {
      if (o.reflection) o.reflection.reflectivity = Number($('reflectivity').value);
    }, true);
  });
  on('combine', 'change', () =>
    editObject((o) => {
      if (!o.reflection) return;
      if ($('combine').value === 'add') delete o.reflection.combine;
      else o.reflection.combine = $('combine').value;
    }),
  );
  on('bounces', 'change', () => {
    const n = Math.round(Number($('bounces').value));
    if (!(n >= 1 && n <= 8)) return;
    edit((d) => {
      if (n === 1) delete d.render.bounces;
      else d.render.bounces = n;
    });
  });

  // render and view
  on('samples', 'change', () => edit((d) => (d.render.samples = Number($('samples').value))));
  on('size', 'change', () => {
    const v = $('size').value;
    const m = /^(\d+)x(\d+)$/.exec(v);
    if (!m) return;
    edit((d) => {
      d.render.width = Number(m[1]);
      d.render.height = Number(m[2]);
    });
  });
  on('tone-map', 'change', () =>
    edit((d) => {
      if ($('tone-map').value === 'none') delete d.render.tone_map;
      else d.render.tone_map = $('tone-map').value;
    }),
  );
  on('exposure', 'input', () => {
    $('exposure-out').textContent = $('exposure').value;
    edit((d) => {
      const e = Number($('exposure').value);
      if (e === 0) delete d.render.exposure;
      else d.render.exposure = e;
    }, true);
  });
  on('view-pass', 'change', viewChanged);

  // compare
  on('compare', 'change', () => {
    state.compare = $('compare').checked;
    if (state.compare) {
      state.docs.B = clone(state.docs.A);
      state.source.B = state.source.A;
    } else {
      state.docs.B = null;
      state.side = 'A';
      $('side').value = 'A';
    }
    $('side').disabled = !state.compare;
    $('divider').disabled = !state.compare;
    $('divider-line').hidden = !state.compare;
    placeDivider();
    syncControls();
    changed(false);
  });
  on('side', 'change', () => {
    state.side = $('side').value === 'B' && state.compare ? 'B' : 'A';
    syncControls();
  });
  on('divider', 'input', () => {
    state.split = Number($('divider').value) / 100;
    placeDivider();
    compose();
  });
}

/** Gives both documents the camera that frames the edited one's objects
 * from the three-quarter view. */
function frameCamera() {
  return busyWhile(frameCameraNow);
}

async function frameCameraNow() {
  try {
    const answer = await call('framed_camera', { doc: doc(), azimuth: 35, elevation: 25 });
    setCamera((cam) => {
      const c = answer.camera;
      cam.eye = c.eye.map((x) => round(x));
      cam.target = c.target.map((x) => round(x));
      cam.up = c.up.map((x) => round(x));
      cam.fov = round(c.fov, 4);
      cam.near = round(c.near, 6);
      cam.far = round(c.far, 4);
      delete cam.projection;
      delete cam.height;
    }, false);
  } catch (e) {
    showError(e.message);
    changed(false);
  }
}

function viewChanged() {
  const p = $('view-pass').value;
  $('pass-legend').textContent = p ? PASS_LEGENDS[p] || '' : '';
  const ramp = PASS_RAMPS[p];
  $('pass-ramp').hidden = !ramp;
  if (ramp) {
    $('ramp-low').textContent = ramp[0];
    $('ramp-high').textContent = ramp[1];
    $('pass-ramp').classList.toggle('grey', Boolean(ramp[2]));
  }
  $('watch-mip').textContent = p === 'mip_level' ? 'Back to the picture' : 'Watch the mip level';
  gen++;
  requestRender(false);
}

/** A texture-like table given a new source ("none", "procedural:NAME",
 * "image:NAME" or a table's JSON), keeping its other keys. */
function retexture(t, source, { size }) {
  if (source === 'none') return null;
  const out = t && typeof t === 'object' ? clone(t) : {};
  if (source.startsWith('procedural:')) {
    const name = source.slice(11);
    if (out.procedural !== name) delete out.params;
    delete out.image;
    delete out.color_space;
    out.procedural = name;
    if (size !== undefined && out.size === undefined && size !== 512) out.size = size;
  } else if (source.startsWith('image:')) {
    delete out.procedural;
    delete out.params;
    delete out.size;
    out.image = source.slice(6);
  } else {
    try {
      return JSON.parse(source);
    } catch {
      return out;
    }
  }
  return out;
}

function remap(t, surface, via) {
  if (!t || typeof t !== 'object') return;
  if (surface === 'uv') {
    delete t.mapping;
    return;
  }
  const old = t.mapping && typeof t.mapping === 'object' ? t.mapping : null;
  if (old && old.surface === surface) return;
  t.mapping = { surface };
  if (via && via !== 'surface_normal') t.mapping.via = via;
}

function revia(t, via) {
  if (!t || !t.mapping || typeof t.mapping !== 'object') return;
  if (via === 'surface_normal') delete t.mapping.via;
  else t.mapping.via = via;
}

// ---------------------------------------------------------------- camera

function cameraOf(d) {
  const c = d.camera && typeof d.camera === 'object' ? d.camera : {};
  return {
    eye: vec(c.eye, [0, 1, 5]),
    target: vec(c.target, [0, 0, 0]),
    up: vec(c.up, [0, 1, 0]),
    fov: Number(c.fov ?? 45),
    ortho: c.projection === 'orthographic',
    height: Number(c.height ?? 2),
  };
}

/** Edits the camera of the edited document and gives both documents the
 * same camera (compare mode shows one view of two scenes). */
function setCamera(fn, preview) {
  const d = doc();
  if (!d.camera || typeof d.camera !== 'object') d.camera = {};
  fn(d.camera);
  const other = state.side === 'A' ? 'B' : 'A';
  if (state.compare && state.docs[other]) state.docs[other].camera = clone(d.camera);
  changed(preview);
}

function orbit(dAz, dEl, preview = true) {
  const c = cameraOf(doc());
  const off = sub(c.eye, c.target);
  const r = len(off) || 1;
  let az = Math.atan2(off[0], off[2]);
  let el = Math.asin(clamp(off[1] / r, -1, 1));
  az -= (dAz * Math.PI) / 180;
  el = clamp(el + (dEl * Math.PI) / 180, (-89 * Math.PI) / 180, (89 * Math.PI) / 180);
  const eye = add(c.target, [r * Math.cos(el) * Math.sin(az), r * Math.sin(el), r * Math.cos(el) * Math.cos(az)]);
  setCamera((cam) => {
    cam.eye = eye.map((x) => round(x));
    cam.target = c.target.map((x) => round(x));
  }, preview);
}

function pan(dxPx, dyPx, preview = true) {
  const c = cameraOf(doc());
  const forward = norm(sub(c.target, c.eye));
  const right = norm(cross(forward, c.up));
  const up = cross(right, forward);
  const dist = len(sub(c.target, c.eye));
  const viewHeight = c.ortho ? c.height : 2 * dist * Math.tan((c.fov * Math.PI) / 360);
  const perPx = viewHeight / (canvas.getBoundingClientRect().height || 480);
  const move = add(scale(right, -dxPx * perPx), scale(up, dyPx * perPx));
  setCamera((cam) => {
    cam.eye = add(c.eye, move).map((x) => round(x));
    cam.target = add(c.target, move).map((x) => round(x));
  }, preview);
}

/** Moves the eye towards the target (factor < 1) or away; near and far
 * move with it (a framed model's tight clipping planes stay around it). An
 * orthographic camera's view height scales instead. */
function zoom(factor, preview = true) {
  const c = cameraOf(doc());
  if (c.ortho) {
    setCamera((cam) => (cam.height = round(clamp(c.height * factor, 1e-4, 1e5), 6)), preview);
    return;
  }
  const off = sub(c.eye, c.target);
  const r = len(off) || 1;
  const nr = clamp(r * factor, 1e-3, 1e4);
  const k = nr / r;
  setCamera((cam) => {
    cam.eye = add(c.target, scale(off, k)).map((x) => round(x));
    cam.target = c.target.map((x) => round(x));
    const near = Number(cam.near);
    const far = Number(cam.far);
    if (cam.near !== undefined && Number.isFinite(near) && near > 0) cam.near = round(near * k, 7);
    if (cam.far !== undefined && Number.isFinite(far)) cam.far = round(far * k, 5);
  }, preview);
}

// ---------------------------------------------------------------- pointer input

const pointers = new Map();
let press = null; // { x, y, moved, button, shift }
let pinch = null;

function wireCanvas() {
  canvas.addEventListener('contextmenu', (e) => e.preventDefault());
  canvas.addEventListener('pointerdown', (e) => {
    if (!state.docs.A) return;
    canvas.setPointerCapture(e.pointerId);
    pointers.set(e.pointerId, { x: e.clientX, y: e.clientY });
    if (pointers.size === 1) {
      press = { x: e.clientX, y: e.clientY, lastX: e.clientX, lastY: e.clientY, moved: false, button: e.button, shift: e.shiftKey };
    } else if (pointers.size === 2) {
      if (press) press.moved = true;
      pinch = pinchState();
    }
    e.preventDefault();
  });
  canvas.addEventListener('pointermove', (e) => {
    if (!pointers.has(e.pointerId)) return;
    pointers.set(e.pointerId, { x: e.clientX, y: e.clientY });
    if (pointers.size >= 2 && pinch) {
      const now = pinchState();
      if (now.dist > 0 && pinch.dist > 0) zoom(pinch.dist / now.dist);
      pan(now.x - pinch.x, now.y - pinch.y);
      pinch = now;
      return;
    }
    if (!press) return;
    const dx = e.clientX - press.lastX;
    const dy = e.clientY - press.lastY;
    if (!press.moved && Math.hypot(e.clientX - press.x, e.clientY - press.y) < 4) return;
    press.moved = true;
    canvas.classList.add('dragging');
    press.lastX = e.clientX;
    press.lastY = e.clientY;
    if (dx === 0 && dy === 0) return;
    if (press.button === 2 || press.button === 1 || press.shift || e.shiftKey) pan(dx, dy);
    else orbit(dx * 0.4, dy * 0.4);
  });
  const end = (e) => {
    if (!pointers.has(e.pointerId)) return;
    pointers.delete(e.pointerId);
    if (pointers.size < 2) pinch = null;
    if (pointers.size === 0) {
      canvas.classList.remove('dragging');
      if (press && !press.moved && press.button === 0 && e.type === 'pointerup') tracePixelAt(e.clientX, e.clientY);
      press = null;
    }
  };
  canvas.addEventListener('pointerup', end);
  canvas.addEventListener('pointercancel', end);
  canvas.addEventListener(
    'wheel',
    (e) => {
      e.preventDefault();
      const unit = e.deltaMode === 1 ? 16 : e.deltaMode === 2 ? 400 : 1;
      zoom(Math.exp(clamp(e.deltaY * unit, -200, 200) * 0.0015));
    },
    { passive: false },
  );
  canvas.addEventListener('keydown', (e) => {
    const step = 5;
    let handled = true;
    if (e.key === 'ArrowLeft') e.shiftKey ? pan(-20, 0) : orbit(-step, 0);
    else if (e.key === 'ArrowRight') e.shiftKey ? pan(20, 0) : orbit(step, 0);
    else if (e.key === 'ArrowUp') e.shiftKey ? pan(0, -20) : orbit(0, -step);
    else if (e.key === 'ArrowDown') e.shiftKey ? pan(0, 20) : orbit(0, step);
    else if (e.key === '+' || e.key === '=') zoom(0.9);
    else if (e.key === '-' || e.key === '_') zoom(1 / 0.9);
    else if (e.key === 'Enter' || e.key === ' ') {
      const r = canvas.getBoundingClientRect();
      tracePixelAt(r.left + r.width / 2, r.top + r.height / 2);
    } else handled = false;
    if (handled) e.preventDefault();
  });

  // the compare divider, dragged
  const line = $('divider-line');
  line.addEventListener('pointerdown', (e) => {
    line.setPointerCapture(e.pointerId);
    e.preventDefault();
    e.stopPropagation();
  });
  line.addEventListener('pointermove', (e) => {
    if (!line.hasPointerCapture(e.pointerId)) return;
    const r = canvas.getBoundingClientRect();
    state.split = clamp((e.clientX - r.left) / r.width, 0, 1);
    $('divider').value = String(Math.round(state.split * 100));
    placeDivider();
    compose();
  });
}

function pinchState() {
  const [a, b] = [...pointers.values()];
  return { dist: Math.hypot(a.x - b.x, a.y - b.y), x: (a.x + b.x) / 2, y: (a.y + b.y) / 2 };
}

/** The ring around the traced pixel. */
function placeMark(side, x, y) {
  const [w, h] = sizeOf(state.docs[side] || doc());
  const mark = $('trace-mark');
  mark.style.left = `${((x + 0.5) / w) * 100}%`;
  mark.style.top = `${((y + 0.5) / h) * 100}%`;
  mark.hidden = false;
}

function placeDivider() {
  $('divider-line').style.left = `${state.split * 100}%`;
}

// ---------------------------------------------------------------- the pixel trace

let traceSeq = 0;
let traceGen = -1;

/** Says so when the trace shown is of a picture the page no longer shows. */
function markTraceStale() {
  const el = $('trace');
  if (traceGen >= 0 && traceGen !== gen && !el.dataset.stale) {
    el.dataset.stale = '1';
    $('trace-summary').textContent += ' (of an earlier picture: click again)';
  }
}

async function tracePixelAt(clientX, clientY) {
  const r = canvas.getBoundingClientRect();
  const fx = clamp((clientX - r.left) / r.width, 0, 0.999999);
  const fy = clamp((clientY - r.top) / r.height, 0, 0.999999);
  const side = state.compare && state.docs.B && fx >= state.split ? 'B' : 'A';
  const d = state.docs[side];
  const [w, h] = sizeOf(d);
  const x = Math.floor(fx * w);
  const y = Math.floor(fy * h);
  await tracePixel(side, x, y);
}

async function tracePixel(side, x, y) {
  const seq = ++traceSeq;
  const sentGen = gen;
  $('trace-summary').textContent = `Tracing pixel (${x}, ${y})…`;
  try {
    const answer = await call('trace', { ...jobFor(side, false), x, y });
    if (seq !== traceSeq) return;
    const bytes = answer.json?.display?.bytes || [];
    const el = $('trace');
    traceGen = sentGen;
    delete el.dataset.stale;
    placeMark(side, x, y);
    el.textContent = answer.text;
    el.dataset.x = String(x);
    el.dataset.y = String(y);
    el.dataset.rgba = bytes.join(',');
    $('trace-swatch').style.background = bytes.length >= 3 ? `rgb(${bytes[0]} ${bytes[1]} ${bytes[2]} / ${(bytes[3] ?? 255) / 255})` : 'transparent';
    const which = state.compare ? ` of ${side}` : '';
    $('trace-summary').textContent = `pixel (${x}, ${y})${which}: rgba ${bytes.join(', ')} · ${Math.round(answer.ms)} ms`;
  } catch (e) {
    if (seq !== traceSeq) return;
    $('trace-summary').textContent = `No trace of pixel (${x}, ${y}).`;
    showError(e.message);
  }
}

// ---------------------------------------------------------------- drag and drop onto the page

function wireDrop() {
  let depth = 0;
  const hasFiles = (e) => [...(e.dataTransfer?.types || [])].includes('Files');
  window.addEventListener('dragenter', (e) => {
    if (!hasFiles(e)) return;
    e.preventDefault();
    depth++;
    document.body.classList.add('dropping');
  });
  window.addEventListener('dragover', (e) => {
    if (!hasFiles(e)) return;
    e.preventDefault();
    e.dataTransfer.dropEffect = 'copy';
  });
  window.addEventListener('dragleave', () => {
    depth = Math.max(0, depth - 1);
    if (depth === 0) document.body.classList.remove('dropping');
  });
  window.addEventListener('drop', async (e) => {
    e.preventDefault();
    depth = 0;
    document.body.classList.remove('dropping');
    if (!e.dataTransfer) return;
    try {
      const dropped = e.dataTransfer;
      await busyWhile(async () => {
        const list = await readDropped(dropped);
        if (list.length) await addFilesNow(list);
      });
    } catch (err) {
      showError(String(err && err.message ? err.message : err));
    }
  });
}

// ---------------------------------------------------------------- start

function startDoc() {
  const d = clone(state.defaultDoc);
  if (!d.render) d.render = {};
  d.render.width = 640;
  d.render.height = 480;
  d.render.samples = 4;
  return d;
}

async function start() {
  wireControls();
  wireCanvas();
  wireDrop();
  let init;
  try {
    init = await call('init');
  } catch (e) {
    showError(`The lab could not start: ${e.message}`);
    document.body.dataset.state = 'idle';
    return;
  }
  state.vocab = init.vocabulary;
  state.defaultDoc = init.scene;
  $('version').textContent = init.version;
  buildVocabularyOptions();
  state.docs.A = normalise(startDoc());
  syncControls();
  viewChanged();
}

window.glossLab = {
  ready,
  /** A deep copy of document A. */
  scene: () => clone(state.docs.A),
  /** Replaces document A and renders it; resolves when that render is drawn
   * (or has failed: its error is in #error). */
  setScene(d) {
    const side = state.side;
    state.side = 'A';
    try {
      state.docs.A = normalise(d);
      state.source.A = null;
    } catch (e) {
      state.side = side;
      showError(e.message);
      return Promise.resolve();
    }
    if (state.compare) state.docs.B = state.docs.B || clone(state.docs.A);
    state.side = side;
    syncControls();
    gen++;
    const done = afterRender();
    requestRender(false);
    return done;
  },
  /** The TOML text of document A. */
  toml: () => call('to_toml', { doc: state.docs.A }).then((a) => a.toml),
};

start();
