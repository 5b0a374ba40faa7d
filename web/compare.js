// Compare mode: document B beside A on one canvas (A left of the divider,
// B right of it), which side the controls edit, and the divider, dragged
// on the picture or set by its range input. What reads the controls again
// after a switch is the `sync` callback given to wireCompare.

import { $, on } from './dom.js';
import { clone, clamp } from './util.js';
import { state } from './scene.js';
import { changed, compose, canvas } from './render.js';
import { showSceneText } from './errors.js';

function placeDivider() {
  $('divider-line').style.left = `${state.split * 100}%`;
}

export function wireCompare({ sync }) {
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
    sync();
    changed(false);
  });
  on('side', 'change', () => {
    state.side = $('side').value === 'B' && state.compare ? 'B' : 'A';
    sync();
    showSceneText(); // the scene file panel shows the side now edited
  });
  on('divider', 'input', () => {
    state.split = Number($('divider').value) / 100;
    placeDivider();
    compose();
  });

  // the divider, dragged on the picture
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
