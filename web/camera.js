// The camera: orbit, pan and zoom from the pointer, the wheel, pinches and
// keys on the picture; framing the objects. A and B share one camera.
// A click (press and release without moving) is a pixel to trace: what
// that does is the `pick` callback given to wireCamera.

import { clone, round, clamp, sub, add, scale, cross, len, norm, vec } from './util.js';
import { state, doc } from './scene.js';
import { call } from './client.js';
import { busyWhile, changed, canvas } from './render.js';
import { showError } from './errors.js';

/** The camera of `d` with its defaults filled in. */
export function cameraOf(d) {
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
export function setCamera(fn, preview) {
  const d = doc();
  if (!d.camera || typeof d.camera !== 'object') d.camera = {};
  fn(d.camera);
  const other = state.side === 'A' ? 'B' : 'A';
  if (state.compare && state.docs[other]) state.docs[other].camera = clone(d.camera);
  changed(preview);
}

/** Gives both documents the camera that frames the edited one's objects
 * from the three-quarter view. */
export function frameCamera() {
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

// ---------------------------------------------------------------- pointer and key input

const pointers = new Map();
let press = null; // { x, y, moved, button, shift }
let pinch = null;

/** Wires the picture's input; `pick(clientX, clientY)` is a click. */
export function wireCamera({ pick }) {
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
      if (press && !press.moved && press.button === 0 && e.type === 'pointerup') pick(e.clientX, e.clientY);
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
      pick(r.left + r.width / 2, r.top + r.height / 2);
    } else handled = false;
    if (handled) e.preventDefault();
  });
}

function pinchState() {
  const [a, b] = [...pointers.values()];
  return { dist: Math.hypot(a.x - b.x, a.y - b.y), x: (a.x + b.x) / 2, y: (a.y + b.y) / 2 };
}
