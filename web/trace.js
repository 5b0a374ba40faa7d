// The pixel trace panel: a clicked pixel's trace from the worker (the same
// text as `gloss trace`), its swatch and bytes (#trace's data-x, data-y
// and data-rgba), and the ring on the picture around it.

import { $ } from './dom.js';
import { clamp } from './util.js';
import { state, doc, sizeOf } from './scene.js';
import { call } from './client.js';
import { jobFor, generation, canvas } from './render.js';
import { showError } from './errors.js';

let traceSeq = 0;
let traceGen = -1;

/** Says so when the trace shown is of a picture the page no longer shows. */
export function markTraceStale() {
  const el = $('trace');
  if (traceGen >= 0 && traceGen !== generation() && !el.dataset.stale) {
    el.dataset.stale = '1';
    $('trace-summary').textContent += ' (of an earlier picture: click again)';
  }
}

/** Traces the pixel under the page point (clientX, clientY): of B when
 * it is right of the compare divider, else of A. */
export async function tracePixelAt(clientX, clientY) {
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
  const sentGen = generation();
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

/** The ring around the traced pixel. */
function placeMark(side, x, y) {
  const [w, h] = sizeOf(state.docs[side] || doc());
  const mark = $('trace-mark');
  mark.style.left = `${((x + 0.5) / w) * 100}%`;
  mark.style.top = `${((y + 0.5) / h) * 100}%`;
  mark.hidden = false;
}
