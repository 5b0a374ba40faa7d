// The Lights section: a fieldset per light of the edited document, made
// anew from the document each time the controls are read, and a light's
// change of type. After an edit that changes the fieldsets (a new type, a
// light removed) it calls the `resync` given to syncLights.

import { $, fillSelect } from './dom.js';
import { scale, norm, vec, colorToHex, hexToColor } from './util.js';
import { edit } from './scene.js';

const LIGHT_TYPES = ['ambient', 'directional', 'point', 'spot'];

/** The fieldsets of the lights of `d`; `resync()` reads the controls
 * again after an edit that changes them. */
export function syncLights(d, resync) {
  const box = $('lights');
  const lights = Array.isArray(d.lights) ? d.lights : [];
  // The fieldsets are made anew: keep the keyboard focus where it was.
  const focused = box.contains(document.activeElement) ? document.activeElement.id : '';
  box.replaceChildren(...lights.map((l, i) => lightFieldset(l, i, resync)));
  if (focused && $(focused)) $(focused).focus();
}

/** A light added by "Add a light". */
export function addLight(d) {
  if (!Array.isArray(d.lights)) d.lights = [];
  d.lights.push({ type: 'directional', direction: [-1, -1, -1], intensity: 0.5 });
}

function lightFieldset(l, i, resync) {
  const fs = document.createElement('fieldset');
  fs.className = 'light';
  const legend = document.createElement('legend');
  legend.textContent = `Light ${i + 1}: ${l.type}`;
  fs.append(legend);
  const id = (k) => `light-${i}-${k}`;
  const row = (key, labelText, control) => {
    const div = document.createElement('div');
    div.className = 'row';
    const label = document.createElement('label');
    label.textContent = labelText;
    label.htmlFor = control.id || '';
    div.append(label, control);
    fs.append(div);
    return div;
  };
  const editLight = (fn, preview = false) =>
    edit((dd) => {
      const light = dd.lights?.[i];
      if (light) fn(light);
    }, preview);

  const type = document.createElement('select');
  type.id = id('type');
  fillSelect(type, LIGHT_TYPES);
  type.value = l.type;
  type.addEventListener('change', () => {
    editLight((light) => retype(light, type.value));
    resync();
  });
  row('type', 'type', type);

  const vec3 = (key, fallback) => {
    const wrap = document.createElement('span');
    wrap.className = 'vec3';
    wrap.id = id(key);
    const v = vec(l[key], fallback);
    ['x', 'y', 'z'].forEach((axis, k) => {
      const input = document.createElement('input');
      input.type = 'number';
      input.step = '0.1';
      input.id = id(`${key}-${axis}`);
      input.value = String(v[k]);
      input.setAttribute('aria-label', `light ${i + 1} ${key} ${axis}`);
      input.addEventListener('change', () => {
        const n = Number(input.value);
        if (!Number.isFinite(n)) return;
        editLight((light) => {
          const cur = vec(light[key], fallback).slice();
          cur[k] = n;
          light[key] = cur;
        });
      });
      wrap.append(input);
    });
    const div = document.createElement('div');
    div.className = 'row';
    const label = document.createElement('label');
    label.textContent = key;
    label.htmlFor = id(`${key}-x`);
    div.append(label, wrap);
    fs.append(div);
  };
  if (l.type === 'directional' || l.type === 'spot') vec3('direction', [-1, -1, -1]);
  if (l.type === 'point' || l.type === 'spot') vec3('position', [3, 4, 5]);

  const color = document.createElement('input');
  color.type = 'color';
  color.id = id('color');
  color.value = colorToHex(l.color ?? 1);
  color.addEventListener('input', () => editLight((light) => (light.color = hexToColor(color.value)), true));
  row('color', 'colour', color);

  const intensity = document.createElement('input');
  intensity.type = 'range';
  intensity.min = '0';
  intensity.max = '3';
  intensity.step = '0.05';
  intensity.id = id('intensity');
  intensity.value = String(l.intensity ?? 1);
  const out = document.createElement('output');
  out.htmlFor = intensity.id;
  out.textContent = String(l.intensity ?? 1);
  intensity.addEventListener('input', () => {
    out.textContent = intensity.value;
    editLight((light) => (light.intensity = Number(intensity.value)), true);
  });
  row('intensity', 'intensity', intensity).append(out);

  if (l.type === 'spot') {
    for (const [key, text, dflt] of [
      ['inner_angle', 'inner angle', 0],
      ['outer_angle', 'outer angle', 45],
    ]) {
      const angle = document.createElement('input');
      angle.type = 'range';
      angle.min = key === 'inner_angle' ? '0' : '1';
      angle.max = '90';
      angle.step = '1';
      angle.id = id(key);
      angle.value = String(l[key] ?? dflt);
      const o = document.createElement('output');
      o.htmlFor = angle.id;
      o.textContent = `${angle.value}°`;
      angle.addEventListener('input', () => {
        o.textContent = `${angle.value}°`;
        editLight((light) => {
          const v = Number(angle.value);
          if (v === dflt) delete light[key];
          else light[key] = v;
        }, true);
      });
      row(key, text, angle).append(o);
    }
  }

  if (l.type !== 'ambient') {
    const shadows = document.createElement('input');
    shadows.type = 'checkbox';
    shadows.id = id('shadows');
    shadows.checked = l.shadows === true;
    shadows.addEventListener('change', () => editLight((light) => (light.shadows = shadows.checked)));
    row('shadows', 'shadows', shadows);
  }

  const remove = document.createElement('button');
  remove.type = 'button';
  remove.textContent = `Remove light ${i + 1}`;
  remove.addEventListener('click', () => {
    edit((dd) => dd.lights?.splice(i, 1));
    resync();
  });
  const div = document.createElement('div');
  div.className = 'row buttons';
  div.append(remove);
  fs.append(div);
  return fs;
}

function retype(light, type) {
  const old = light.type;
  light.type = type;
  const pos = vec(light.position, null);
  const dir = vec(light.direction, null);
  if (type === 'ambient') {
    for (const k of Object.keys(light)) if (!['type', 'color', 'intensity'].includes(k)) delete light[k];
    return;
  }
  if (type === 'directional' || type === 'spot') light.direction = dir || (pos ? scale(pos, -1) : [-1, -1, -1]);
  else delete light.direction;
  if (type === 'point' || type === 'spot') light.position = pos || (dir ? scale(norm(dir), -6) : [3, 4, 5]);
  else delete light.position;
  if (type !== 'spot') {
    delete light.inner_angle;
    delete light.outer_angle;
  }
  if (type === 'directional') delete light.attenuation;
  else delete light.shadow_box;
  if (old !== type && light.shadow_resolution !== undefined && type !== 'directional' && light.shadow_resolution > 2048) {
    light.shadow_resolution = 2048;
  }
}
