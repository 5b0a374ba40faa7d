// The scene documents and their edits.
//
// The page's scene is a *scene document*: a JSON object with exactly the
// keys of a scene file (docs/scene-format.md). Controls edit its keys
// (deleting a key returns it to its default); the worker (worker.js) turns
// it into TOML and renders it with the same library as `gloss render`, so
// the canvas holds that command's bytes. Document A is the scene; in
// compare mode B is a second one, and `state.side` says which the
// controls edit.
//
// This module holds the page's state and imports only util.js: what a
// change sets going (a render, the controls read again) is given by lab.js
// through setDocumentHooks.

import { clone } from './util.js';

export const state = {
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

const hooks = {
  changed: () => {}, // (preview) → render the documents as they now are
  sync: () => {}, // → set the controls from the edited document
};

/** What an edit sets going: `changed(preview)` renders (render.js),
 * `sync()` reads the controls again from the document (controls.js). */
export function setDocumentHooks({ changed, sync }) {
  hooks.changed = changed;
  hooks.sync = sync;
}

/** The document the controls edit (A or B). */
export const doc = () => state.docs[state.side];
export const objectsOf = (d) => (Array.isArray(d.objects) ? d.objects : []);
/** The selected object of `d` (the last one when there are fewer). */
export const objOf = (d) => objectsOf(d)[Math.min(state.selected, objectsOf(d).length - 1)];
export const obj = () => objOf(doc());

export function sizeOf(d) {
  const r = d.render || {};
  return [Number(r.width ?? 800), Number(r.height ?? 600)];
}

/** A copy of `d` with the page's rules: samples 4 when it gives none. */
export function normalise(d) {
  if (!d || typeof d !== 'object' || Array.isArray(d)) throw new Error('a scene document is a JSON object');
  d = clone(d);
  if (!d.render || typeof d.render !== 'object') d.render = {};
  if (d.render.samples === undefined) d.render.samples = 4;
  return d;
}

/** The library's default scene at the page's size and samples. */
export function startDoc() {
  const d = clone(state.defaultDoc);
  if (!d.render) d.render = {};
  d.render.width = 640;
  d.render.height = 480;
  d.render.samples = 4;
  return d;
}

/** Makes `d` the document of `side`; `text`, when given, is the scene file
 * it was read from (rendered as it is until the document changes). */
export function replaceDoc(d, side, text) {
  state.docs[side] = normalise(d);
  state.source[side] = text ? { text, json: JSON.stringify(state.docs[side]) } : null;
  if (state.compare && side === 'A' && !state.docs.B) {
    state.docs.B = clone(state.docs.A);
    state.source.B = state.source.A;
  }
  state.selected = 0;
  hooks.sync();
  hooks.changed(false);
}

/** Edits the document the controls edit (A or B) and renders. */
export function edit(fn, preview = false) {
  const d = doc();
  if (!d) return;
  fn(d);
  hooks.changed(preview);
}

/** Edits the selected object of the edited document and renders. */
export function editObject(fn, preview = false) {
  edit((d) => {
    const o = objOf(d);
    if (o) fn(o, d);
  }, preview);
}

// ---------------------------------------------------------------- environments

/** The environment's table shown by the controls, from the background or
 * the first reflection that has one. */
export function envOfDoc(d) {
  const bg = d.render?.environment;
  if (bg && typeof bg === 'object') return bg;
  for (const o of objectsOf(d)) {
    const e = o.reflection?.environment;
    if (e && typeof e === 'object') return e;
  }
  return null;
}

/** Every environment table of `d`: the background's and the reflections'. */
export function envTablesOf(d) {
  const out = [];
  const bg = d.render?.environment;
  if (bg && typeof bg === 'object') out.push(bg);
  for (const o of objectsOf(d)) {
    const e = o.reflection?.environment;
    if (e && typeof e === 'object') out.push(e);
  }
  return out;
}

// ---------------------------------------------------------------- textures and mappings

/** A texture-like table given a new source ("none", "procedural:NAME",
 * "image:NAME" or a table's JSON), keeping its other keys. */
export function retexture(t, source, { size }) {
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

/** Gives a texture-like table the S-surface `surface` ("uv": none). */
export function remap(t, surface, via) {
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

/** Gives a two-part mapping the O-mapping `via`. */
export function revia(t, via) {
  if (!t || !t.mapping || typeof t.mapping !== 'object') return;
  if (via === 'surface_normal') delete t.mapping.via;
  else t.mapping.via = via;
}
