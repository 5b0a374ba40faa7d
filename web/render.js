// Render scheduling and the canvas: asks the worker for the pictures of
// the documents, one render in flight at a time, and draws them (A, or A
// left of the compare divider and B right of it). Also the page's busy
// state: body[data-state] and body[data-renders] (the tests read them).

import { $ } from './dom.js';
import { clone, clamp } from './util.js';
import { state } from './scene.js';
import { call, stopWorker } from './client.js';
import { showError, showWarnings } from './errors.js';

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
/** Resolved when the first full render has been drawn (or has failed). */
export const ready = new Promise((resolve) => {
  readyResolve = resolve;
});
let firstDone = false;
const waiters = []; // { gen, resolve }
const drawnListeners = [];

// Work that will change a document when it is done (files being read,
// a model framed, a scene file parsed): the page is busy meanwhile too.
let pendingEdits = 0;

/** The documents' generation: bumped by every change. */
export const generation = () => gen;

/** `fn()` runs after every picture drawn, preview or full. */
export function onDrawn(fn) {
  drawnListeners.push(fn);
}

function updateBusy() {
  document.body.dataset.state = inFlight || wanted || fullTimer || pendingEdits > 0 ? 'busy' : 'idle';
  // Stop is offered while a full render is in flight.
  $('stop-render').hidden = !(inFlight && !inFlight.preview);
}

/** The Stop button: ends the render in flight (its worker, which a fresh
 * one replaces with the same files); the documents stay as they are and
 * the next change renders them again. */
export function stopRender() {
  if (!inFlight) return;
  wanted = null;
  clearTimeout(fullTimer);
  fullTimer = null;
  stopWorker();
}

/** Runs `fn` (async) with the page busy until it is done. */
export async function busyWhile(fn) {
  pendingEdits++;
  updateBusy();
  try {
    return await fn();
  } finally {
    pendingEdits--;
    updateBusy();
  }
}

/** The worker stopped: no render is in flight any more. */
export function workerStopped() {
  inFlight = null;
  updateBusy();
}

/** Something changed: render it (a preview now and the full picture soon
 * when `preview`, else the full picture at once). */
export function changed(preview = false) {
  gen++;
  requestRender(preview);
}

/** changed(false), and a promise resolved when a full render of the
 * documents as they are now has been drawn (or has failed, its error
 * shown). */
export function changedAndDrawn() {
  gen++;
  const done = afterRender();
  requestRender(false);
  return done;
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
export function jobFor(s, preview) {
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
  const job = { preview: wish.preview, gen, sides, started: performance.now() };
  inFlight = job;
  updateBusy();
  call('render', { jobs })
    .then((answer) => {
      draw(answer.pictures, sides, job.preview);
      for (const fn of drawnListeners) fn();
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
      if (e.stopped) {
        showError(`The render was stopped after ${((performance.now() - job.started) / 1000).toFixed(1)} s. Change the scene (a smaller size, fewer samples) to render again.`);
        finished(job);
        return;
      }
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

function afterRender() {
  return new Promise((resolve) => waiters.push({ gen, resolve }));
}

// ---------------------------------------------------------------- the canvas

export const canvas = $('view');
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
export function compose() {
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
