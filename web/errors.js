// What the page says back: the error panel (the library's message), the
// warnings, and the scene file panel, the TOML the edited side renders
// with the line an error names marked.

import { $ } from './dom.js';
import { state, doc } from './scene.js';
import { call } from './client.js';

/** Shows `text` in the error panel ('' hides it). */
export function showError(text) {
  const el = $('error');
  el.textContent = text;
  el.hidden = !text;
  showSceneText();
}

let sceneTextSeq = 0;

/** Fills the scene file panel (when open) with the TOML the edited side
 * renders, its lines numbered and the line an error names marked. */
export async function showSceneText() {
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

export function showWarnings(list) {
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
