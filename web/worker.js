// The lab's Web Worker (a module worker): it owns the WebAssembly Lab and
// answers the page's requests, one at a time, so the page's main thread
// never renders.
//
// Protocol: the page posts { id, type, ...args }; the worker answers
// { id, ok: true, ...result } or { id, ok: false, error: message } (the
// library's message, as `gloss` prints it). A render that a newer render
// request replaced before it started is answered { id, ok: false,
// superseded: true } without rendering. An answer with crashed: true says
// the WebAssembly module trapped (out of memory, a panic): the page then
// replaces this worker with a fresh one.
//
//   init                          → { vocabulary, scene (a scene document), version }
//   render { jobs: [{ doc | toml, pass }] } → { pictures: [{ width, height, rgba, warnings }], ms }
//                                   (a job is a scene document, or a scene file's text)
//                                   (an error also says which job failed: { job })
//   trace { doc | toml, x, y }    → { text, json }
//   add_files { files: [{ name, bytes }] } → { names }
//   clear_files                   → { names }
//   model_scene { name, width, height } → { doc }
//   to_doc { toml }               → { doc }
//   to_toml { doc }               → { toml }
//   framed_camera { doc, azimuth, elevation } → { camera }

import init, {
  Lab,
  default_scene,
  toml_to_json,
  json_to_toml,
  vocabulary,
  version,
} from './pkg/gloss_web.js';

let lab = null;
// The module's URL is given (not left to gloss_web.js's default), so the
// worker works whether or not the build wrote a default path.
const ready = init({ module_or_path: new URL('./pkg/gloss_web_bg.wasm', import.meta.url) }).then(() => {
  lab = new Lab();
});
ready.catch(() => {}); // answered per request in drain()

/** The message of anything thrown (a wasm-bindgen JsError is an Error). */
function message(e) {
  if (e && typeof e.message === 'string') return e.message;
  return String(e);
}

/** A WebAssembly trap (a panic, or memory that could not grow): the
 * module's state is lost, and the page starts a fresh worker. */
function trapped(e) {
  return e instanceof WebAssembly.RuntimeError;
}

function toml(doc) {
  return json_to_toml(JSON.stringify(doc));
}

const handlers = {
  init() {
    return {
      vocabulary: JSON.parse(vocabulary()),
      scene: JSON.parse(toml_to_json(default_scene())),
      version: version(),
    };
  },

  render({ jobs }) {
    const start = performance.now();
    const pictures = [];
    const transfer = [];
    for (const [index, job] of jobs.entries()) {
      let pic;
      try {
        const text = job.toml ?? toml(job.doc);
        pic = job.pass ? lab.render_pass(text, job.pass) : lab.render(text);
      } catch (e) {
        throw Object.assign(new Error(message(e)), { job: index, crashed: trapped(e) });
      }
      try {
        const rgba = pic.rgba();
        pictures.push({ width: pic.width, height: pic.height, rgba, warnings: pic.warnings() });
        transfer.push(rgba.buffer);
      } finally {
        pic.free();
      }
    }
    const ms = performance.now() - start;
    return [{ pictures, ms }, transfer];
  },

  trace({ doc, toml: given, x, y }) {
    const text = given ?? toml(doc);
    const start = performance.now();
    const traced = lab.trace(text, x, y);
    let json, traceText;
    try {
      json = JSON.parse(traced.json());
      traceText = traced.text();
    } finally {
      traced.free();
    }
    return { text: traceText, json, ms: performance.now() - start };
  },

  add_files({ files }) {
    for (const f of files) lab.add_file(f.name, new Uint8Array(f.bytes));
    return { names: lab.file_names() };
  },

  clear_files() {
    lab.clear_files();
    return { names: lab.file_names() };
  },

  model_scene({ name, width, height }) {
    return { doc: JSON.parse(toml_to_json(lab.model_scene(name, width, height))) };
  },

  to_doc({ toml: text }) {
    return { doc: JSON.parse(toml_to_json(text)) };
  },

  to_toml({ doc }) {
    return { toml: toml(doc) };
  },

  framed_camera({ doc, azimuth, elevation }) {
    return { camera: JSON.parse(lab.framed_camera(toml(doc), azimuth, elevation)) };
  },
};

// Requests wait here in arrival order; a render request replaces every
// render request still waiting (dragging sends many; only the newest
// matters).
const queue = [];
let draining = false;

function answer(id, result) {
  if (Array.isArray(result)) {
    self.postMessage({ id, ok: true, ...result[0] }, result[1]);
  } else {
    self.postMessage({ id, ok: true, ...result });
  }
}

async function drain() {
  if (draining) return;
  draining = true;
  try {
    await ready;
  } catch (e) {
    while (queue.length) {
      const req = queue.shift();
      self.postMessage({ id: req.id, ok: false, error: `the WebAssembly module did not load: ${message(e)}` });
    }
    draining = false;
    return;
  }
  while (queue.length) {
    const req = queue.shift();
    const handler = handlers[req.type];
    try {
      if (!handler) throw new Error(`unknown request "${req.type}"`);
      answer(req.id, handler(req));
    } catch (e) {
      const crashed = Boolean(e && e.crashed) || trapped(e);
      self.postMessage({ id: req.id, ok: false, error: message(e), job: e && e.job, crashed });
    }
    // Let requests that arrived during this one in before the next.
    await new Promise((resolve) => setTimeout(resolve, 0));
  }
  draining = false;
}

self.onmessage = (event) => {
  const req = event.data;
  if (req.type === 'render') {
    for (let i = queue.length - 1; i >= 0; i--) {
      if (queue[i].type === 'render') {
        const [old] = queue.splice(i, 1);
        self.postMessage({ id: old.id, ok: false, superseded: true });
      }
    }
  }
  queue.push(req);
  drain();
};
