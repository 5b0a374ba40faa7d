// The worker client: starts worker.js, asks it (call) and answers with
// promises; after a WebAssembly trap it starts a fresh worker and gives it
// the files the lab holds. Imports nothing: what a worker that cannot
// start means to the page is the callback given to startWorker.

let worker = null;
let nextId = 1;
const calls = new Map();
// The files given to the lab, kept to give them again to a fresh worker.
const heldFiles = new Map();
let failed = () => {};

/** Starts the worker; `onFailure(message)` runs when it cannot start
 * (then the requests waiting are rejected). */
export function startWorker(onFailure) {
  if (onFailure) failed = onFailure;
  worker = new Worker(new URL('./worker.js', import.meta.url), { type: 'module' });
  worker.onmessage = onAnswer;
  worker.onerror = onWorkerError;
}

/** Keeps a copy of a file given to the lab (for a fresh worker). */
export function holdFile(name, bytes) {
  heldFiles.set(name, bytes.slice(0));
}

export function forgetHeldFiles() {
  heldFiles.clear();
}

/** After a WebAssembly trap: a fresh worker with the same files. Requests
 * still waiting in the old one fail (a render is asked for again). */
function restartWorker() {
  replaceWorker(Object.assign(new Error('the lab restarted'), { restarted: true }));
}

/** Stops what the worker is doing now (a render that takes too long): the
 * worker is ended and a fresh one gets the same files. The requests
 * waiting fail with `.stopped`. */
export function stopWorker() {
  replaceWorker(Object.assign(new Error('the render was stopped'), { stopped: true }));
}

function replaceWorker(why) {
  worker.terminate();
  for (const [, waiting] of calls) waiting.reject(why);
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
export function call(type, args = {}, transfer = []) {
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
  const message = `The lab's worker could not start (is web/pkg/gloss_web.js built?)${why}`;
  failed(message);
  for (const [, waiting] of calls) waiting.reject(new Error('the worker stopped'));
  calls.clear();
}
