// Files: the file pickers, drag and drop onto the page, the files the lab
// holds (models, images, the cube maps among them), a model opened as a
// scene, and scene files loaded and downloaded.
//
// What a new list of files means to the controls (options rebuilt, the
// controls read again) is given by lab.js to wireFiles.

import { $, on } from './dom.js';
import { state, doc, sizeOf, replaceDoc } from './scene.js';
import { call, holdFile, forgetHeldFiles } from './client.js';
import { busyWhile, changed } from './render.js';
import { showError } from './errors.js';

export const MODEL_EXT = /\.(obj|gltf|glb)$/i;
export const IMAGE_EXT = /\.(png|jpe?g|tga|bmp|hdr|exr|gif|webp|tiff?|pnm|ppm|qoi)$/i;
const FACE_SCHEMES = [
  ['px', 'nx', 'py', 'ny', 'pz', 'nz'],
  ['posx', 'negx', 'posy', 'negy', 'posz', 'negz'],
  ['+x', '-x', '+y', '-y', '+z', '-z'],
  ['right', 'left', 'top', 'bottom', 'front', 'back'],
];
export const FACE_KEYS = ['px', 'nx', 'py', 'ny', 'pz', 'nz'];

const hooks = {
  sync: () => {}, // the controls read again from the document
  filesChanged: () => {}, // the options that name files rebuilt
};

export function images() {
  return state.files.filter((n) => IMAGE_EXT.test(n));
}
export function models() {
  return state.files.filter((n) => MODEL_EXT.test(n));
}

/** Complete cube maps among the images: [{ key, label, table }]. */
export function cubeGroups() {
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

// Work that replaces the scene from files (files with a model, a model
// chosen, a scene file loaded) is done in the order it was asked for, so
// the last one asked for makes the scene.
let turn = Promise.resolve();
function inTurn(fn) {
  const run = turn.then(fn);
  turn = run.catch(() => {});
  return run;
}

/** Gives the files to the lab; a model among them becomes the scene. */
function addFiles(list) {
  if (list.length === 0) return Promise.resolve();
  return busyWhile(() => inTurn(() => addFilesNow(list)));
}

async function addFilesNow(list) {
  const files = [];
  for (const { name, file } of list) {
    const bytes = await file.arrayBuffer();
    holdFile(name, bytes);
    files.push({ name, bytes });
  }
  try {
    const answer = await call('add_files', { files }, files.map((f) => f.bytes));
    state.files = answer.names;
  } catch (e) {
    showError(e.message);
    return;
  }
  refreshFileList();
  const model = list.map((f) => f.name).find((n) => MODEL_EXT.test(n));
  if (model) {
    await openModelNow(model);
  } else {
    hooks.sync();
    changed(false); // a scene may name the files just given
  }
}

/** Makes the model file `name` (held by the lab) the edited side's scene,
 * framed as `gloss render model.obj` frames it. */
export function openModel(name) {
  return busyWhile(() => inTurn(() => openModelNow(name)));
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
    hooks.sync();
  }
}

function refreshFileList() {
  const names = state.files;
  const ims = images();
  const mods = models();
  const parts = [];
  if (mods.length) parts.push(`models: ${mods.join(', ')}`);
  if (ims.length) parts.push(`images: ${ims.join(', ')} (choose them as a texture, bump or normal map or environment)`);
  const other = names.filter((n) => !IMAGE_EXT.test(n) && !MODEL_EXT.test(n));
  if (other.length) parts.push(`other: ${other.join(', ')}`);
  $('file-list').textContent = names.length ? `Files: ${parts.join('; ')}.` : 'No files yet.';
  hooks.filesChanged();
}

// ---------------------------------------------------------------- the inputs

/** Wires the file inputs, the scene file buttons and drag and drop;
 * `sync()` reads the controls again, `filesChanged()` rebuilds the options
 * that name files. */
export function wireFiles({ sync, filesChanged }) {
  hooks.sync = sync;
  hooks.filesChanged = filesChanged;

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

  on('forget-files', 'click', async () => {
    try {
      await call('clear_files');
    } catch (e) {
      showError(e.message);
      return;
    }
    forgetHeldFiles();
    state.files = [];
    refreshFileList();
    hooks.sync();
    changed(false);
  });

  on('load-scene', 'change', () => {
    const input = $('load-scene');
    const file = input.files[0];
    input.value = '';
    if (!file) return;
    busyWhile(() => inTurn(async () => {
      try {
        const text = await file.text();
        const answer = await call('to_doc', { toml: text });
        replaceDoc(answer.doc, state.side, text);
      } catch (e) {
        showError(e.message);
      }
    }));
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

  wireDrop();
}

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
        if (list.length) await inTurn(() => addFilesNow(list));
      });
    } catch (err) {
      showError(String(err && err.message ? err.message : err));
    }
  });
}
