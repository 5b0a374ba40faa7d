// The Gloss lab page: wires the modules and defines window.glossLab.
//
// The page's scene is a scene document (scene.js): a JSON object with the
// keys of a scene file, which the controls edit and a Web Worker
// (worker.js) renders with the same library as `gloss render`.
//
// The modules and their imports (index.html loads this one; the browser
// fetches the rest by its imports). An arrow is "imports"; every arrow points
// down the list, so there is no circle. Where a lower module must set off
// something of a higher one, it is given a callback here instead:
//
//   lab.js      → controls compare trace camera files render errors scene client dom util
//   controls.js → lights camera files render errors scene dom util   (the sections' controls)
//   compare.js  → render errors scene dom util                        (A | B, the divider)
//   trace.js    → render errors scene client dom util                 (the pixel trace panel)
//   lights.js   → scene dom util                                      (the lights' fieldsets)
//   camera.js   → render errors scene client util                     (orbit, pan, zoom, framing)
//   files.js    → render errors scene client dom                      (pickers, drop, models, images)
//   render.js   → errors scene client dom util                        (scheduling, the canvas)
//   errors.js   → scene client dom                                    (error, warnings, scene text)
//   scene.js    → util                                                (the documents, their edits)
//   client.js   → (nothing)                                           (the worker client)
//   dom.js      → (nothing)                                           (elements, control helpers)
//   util.js     → (nothing)                                           (values, vectors, colours)
//
// The callbacks given here: an edit of a document (scene.js) renders
// (render.changed) and reads the controls again (controls.syncControls);
// files.js and compare.js read the controls again too, and new files
// rebuild the options that name them (controls.buildOptions); a click on
// the picture (camera.js) traces the pixel (trace.tracePixelAt); each
// picture drawn (render.js) may leave the trace shown stale
// (trace.markTraceStale); a worker that cannot start (client.js) shows its
// error and ends the render in flight (render.workerStopped).

import { $ } from './dom.js';
import { clone } from './util.js';
import { state, normalise, startDoc, setDocumentHooks } from './scene.js';
import { call, startWorker } from './client.js';
import { ready, changed, changedAndDrawn, onDrawn, workerStopped, stopRender } from './render.js';
import { showError } from './errors.js';
import { wireFiles } from './files.js';
import { wireCamera } from './camera.js';
import { markTraceStale, tracePixelAt } from './trace.js';
import { wireCompare } from './compare.js';
import { wireControls, syncControls, buildOptions, buildVocabularyOptions, viewChanged } from './controls.js';

startWorker((message) => {
  showError(message);
  workerStopped();
});

setDocumentHooks({ changed, sync: syncControls });
onDrawn(markTraceStale);

async function start() {
  $('stop-render').addEventListener('click', stopRender);
  wireControls();
  wireFiles({ sync: syncControls, filesChanged: buildOptions });
  wireCompare({ sync: syncControls });
  wireCamera({ pick: tracePixelAt });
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
    return changedAndDrawn();
  },
  /** The TOML text of document A. */
  toml: () => call('to_toml', { doc: state.docs.A }).then((a) => a.toml),
};

start();
