// The controls: the sections of the page's aside, each bound to keys of
// the edited document (scene.js). syncControls sets them from the document;
// their handlers edit it (edit, editObject) and the edit renders. The
// lights' fieldsets are lights.js's; the file inputs are files.js's.

import { $, on, fillSelect, setSelect, setRange, enable } from './dom.js';
import { clone, round, clamp, colorToHex, hexToColor } from './util.js';
import {
  state,
  doc,
  obj,
  objectsOf,
  objOf,
  sizeOf,
  startDoc,
  replaceDoc,
  edit,
  editObject,
  envOfDoc,
  envTablesOf,
  retexture,
  remap,
  revia,
} from './scene.js';
import { changed } from './render.js';
import { showSceneText } from './errors.js';
import { images, models, cubeGroups, openModel, FACE_KEYS } from './files.js';
import { cameraOf, setCamera, frameCamera } from './camera.js';
import { syncLights, addLight } from './lights.js';

const SHAPES_FALLBACK = ['teapot', 'uv_sphere', 'icosphere', 'cube', 'cylinder', 'cone', 'torus', 'plane'];

// The environment kinds an image can be, in the order offered (the first
// is the default), and their labels.
const IMAGE_ENV_KINDS = ['sphere', 'cylinder', 'cross'];
const IMAGE_ENV_LABELS = { sphere: 'panorama (sphere)', cylinder: 'cylinder panorama', cross: 'cube cross' };
let imageEnvKinds = IMAGE_ENV_KINDS;

// The procedural sky's sun controls: [id, params key, default]
// (docs/scene-format.md, "A procedural sky").
const SKY_SUN = [
  ['sky-azimuth', 'sun_azimuth', 30],
  ['sky-elevation', 'sun_elevation', 35],
];

const PASS_LEGENDS = {
  depth: 'Distance from the camera plane: nearest white, farthest black.',
  normal: 'The interpolated, renormalised shading normal as n/2 + ½.',
  geometric_normal: "The triangle's own normal as n/2 + ½: the facets.",
  uv: "The mesh's (u, v) as red and green.",
  barycentric: "The perspective-correct barycentrics of the triangle's corners.",
  triangle_id: 'A colour per triangle: how the mesh was cut.',
  facing: 'Green where the front of a triangle is seen, red where its back.',
  mip_level: 'The level of detail λ of the diffuse map: blue level 0 … red level 8.',
  texel_density: 'Level-0 texels per pixel: blue 1/16, green 1, red 16.',
  anisotropy: "The footprint's long axis over its short one: blue 1 … red 16.",
  wireframe: 'The picture with the edges of the original polygons.',
  triangle_wireframe: 'The picture with the edges of every triangle.',
  gouraud_vs_phong: '|Gouraud − Phong| per pixel: blue 0 … red 0.25.',
};

// The ramp passes' scales (docs/passes.md): [low, high], or grey for depth.
const PASS_RAMPS = {
  depth: ['near', 'far', true],
  mip_level: ['level 0', 'level 8'],
  texel_density: ['1/16', '16 texels per pixel'],
  anisotropy: ['1', '16'],
  gouraud_vs_phong: ['0', '0.25'],
};

// ---------------------------------------------------------------- options from the vocabulary and files

/** The options that name the vocabulary's words and the files held. */
export function buildOptions() {
  const v = state.vocab;
  const shapes = v.shapes || SHAPES_FALLBACK;
  const shapeGroup = document.createElement('optgroup');
  shapeGroup.label = "built-in shapes (replace the object's mesh)";
  shapeGroup.append(...shapes.map((s) => new Option(s, `shape:${s}`)));
  const groups = [shapeGroup];
  if (models().length) {
    const fileGroup = document.createElement('optgroup');
    fileGroup.label = 'model files (a new scene that frames the model)';
    fileGroup.append(...models().map((m) => new Option(`file: ${m}`, `file:${m}`)));
    groups.push(fileGroup);
  }
  $('shape').replaceChildren(...groups);
  const procs = v.procedurals || [];
  const imageOptions = images().map((i) => [`image:${i}`, `image: ${i}`]);
  fillSelect($('tex-source'), [['none', 'none'], ...procs.map((p) => [`procedural:${p}`, `procedural: ${p}`]), ...imageOptions]);
  const bumpProcs = ['lecture_bump', ...procs.filter((p) => p !== 'lecture_bump')];
  fillSelect($('bump-source'), [['none', 'none'], ...bumpProcs.map((p) => [`procedural:${p}`, `procedural: ${p}`]), ...imageOptions]);
  fillSelect($('nmap-source'), [['none', 'none'], ...imageOptions]);
  // The environments: the procedural ones (the sky first: it is made for
  // it), the complete cube maps and the images among the files.
  const envProcs = v.environment_procedurals || ['sky'];
  const skyFirst = envProcs.includes('sky') ? ['sky', ...envProcs.filter((p) => p !== 'sky')] : envProcs;
  fillSelect($('env-source'), [
    ['none', 'none'],
    ...skyFirst.map((p) => [`procedural:${p}`, p === 'sky' ? 'procedural sky' : `procedural: ${p}`]),
    ...cubeGroups().map((g) => [g.key, g.label]),
    ...imageOptions,
  ]);
}

/** Fills every select from the library's vocabulary (after init). */
export function buildVocabularyOptions() {
  const v = state.vocab;
  fillSelect($('lighting-model'), v.lighting_models || ['phong', 'blinn']);
  fillSelect($('tex-filter'), v.filters || ['trilinear']);
  fillSelect($('tex-wrap'), v.wraps || ['repeat', 'clamp', 'mirror']);
  const surfaces = [['uv', "uv (the mesh's own)"], ...(v.surfaces || []).map((s) => [s, `S-surface: ${s}`])];
  fillSelect($('tex-surface'), surfaces);
  fillSelect($('bump-surface'), surfaces);
  fillSelect($('tex-via'), v.o_mappings || ['surface_normal']);
  fillSelect($('bump-via'), v.o_mappings || ['surface_normal']);
  fillSelect($('bump-space'), v.bump_spaces || ['surface', 'texel']);
  fillSelect($('combine'), v.combines || ['add', 'mix', 'multiply']);
  fillSelect($('tone-map'), v.tone_maps || ['none']);
  // An image is one of the environment kinds that take a file name (a cube
  // takes six, found among the files; a procedural one none).
  const kinds = v.environments || IMAGE_ENV_KINDS;
  imageEnvKinds = [...IMAGE_ENV_KINDS, ...kinds.filter((k) => !IMAGE_ENV_KINDS.includes(k))].filter(
    (k) => kinds.includes(k) && k !== 'cube' && k !== 'procedural',
  );
  fillSelect($('env-kind'), imageEnvKinds.map((k) => [k, IMAGE_ENV_LABELS[k] || k]));
  fillSelect($('view-pass'), [['', 'the picture'], ...(v.passes || []).map((p) => [p, `pass: ${p}`])]);
  buildOptions();
}

// ---------------------------------------------------------------- controls from the document

/** Sets every control from the edited document (and its selected object). */
export function syncControls() {
  const d = doc();
  if (!d) return;
  const objects = objectsOf(d);
  state.selected = clamp(state.selected, 0, Math.max(0, objects.length - 1));
  fillSelect(
    $('object'),
    objects.map((o, i) => [String(i), `${i}: ${objectName(o)}`]),
  );
  $('object').value = String(state.selected);
  $('object').disabled = objects.length === 0;
  const o = objOf(d) || {};

  // mesh
  if (typeof o.mesh === 'string') setSelect($('shape'), `file:${o.mesh}`, `file: ${o.mesh}`);
  else if (o.mesh && typeof o.mesh === 'object') setSelect($('shape'), `shape:${o.mesh.shape}`, String(o.mesh.shape));
  $('shape').disabled = objects.length === 0;

  // shading
  setSelect($('shading'), o.shading === 'flat' ? 'constant' : o.shading || 'phong');

  // material
  const m = o.material && typeof o.material === 'object' ? o.material : null;
  $('material-note').textContent = m
    ? "This object's material (it replaces the mesh's MTL material and maps)."
    : "Not set: the mesh's own material (MTL) or the defaults. Editing writes a material, which replaces the MTL's (its maps too).";
  $('ka').value = colorToHex(m?.ka ?? 0.1);
  $('kd').value = colorToHex(m?.kd ?? 0.7);
  $('ks').value = colorToHex(m?.ks ?? 0.3);
  setRange('shininess', m?.shininess ?? 32);
  setSelect($('lighting-model'), m?.model ?? 'phong');
  $('material-reset').disabled = !m;

  syncLights(d, syncControls);
  syncTexture(o);
  syncBump(o);
  syncEnvironment(d, o);

  // camera
  const cam = cameraOf(d);
  setRange('fov', round(cam.fov, 1), `${round(cam.fov, 1)}°`);
  $('fov').disabled = cam.ortho;

  // render
  const r = d.render || {};
  setSelect($('samples'), String(r.samples ?? 4));
  const [w, h] = sizeOf(d);
  setSelect($('size'), `${w}x${h}`, `${w}×${h}`);
  setSelect($('tone-map'), r.tone_map ?? 'none');
  setRange('exposure', r.exposure ?? 0);
}

function objectName(o) {
  if (typeof o.name === 'string') return o.name;
  if (typeof o.mesh === 'string') return o.mesh.replace(/^.*\//, '').replace(/\.[^.]*$/, '');
  if (o.mesh && typeof o.mesh === 'object') return o.mesh.shape;
  return 'object';
}

function sourceOf(t) {
  if (!t || typeof t !== 'object') return ['none'];
  if (typeof t.procedural === 'string') return [`procedural:${t.procedural}`, `procedural: ${t.procedural}`];
  if (typeof t.image === 'string') return [`image:${t.image}`, `image: ${t.image} (not among the files)`];
  return [JSON.stringify(t), 'from the scene'];
}

function mappingOf(t) {
  const m = t && t.mapping;
  if (m && typeof m === 'object') return [m.surface, m.via ?? 'surface_normal'];
  return ['uv', 'surface_normal'];
}

function syncTexture(o) {
  const t = o.texture && typeof o.texture === 'object' ? o.texture : null;
  setSelect($('tex-source'), ...sourceOf(t));
  const on = Boolean(t);
  enable(['tex-size', 'tex-scale', 'tex-surface', 'tex-via', 'tex-filter', 'tex-wrap', 'tex-aniso', 'tex-lod-bias'], on);
  $('tex-size').disabled = !(t && t.procedural);
  $('tex-size').value = String(t && t.size !== undefined ? (Array.isArray(t.size) ? t.size[0] : t.size) : 512);
  const sc = t && Array.isArray(t.scale) ? t.scale[0] : 1;
  setRange('tex-scale', sc);
  const [surface, via] = mappingOf(t);
  setSelect($('tex-surface'), surface);
  setSelect($('tex-via'), via);
  $('tex-via').disabled = !on || surface === 'uv';
  setSelect($('tex-filter'), t?.filter ?? 'trilinear');
  setSelect($('tex-wrap'), t?.wrap ?? 'repeat');
  setRange('tex-aniso', t?.max_anisotropy ?? 16);
  setRange('tex-lod-bias', t?.lod_bias ?? 0);
}

function syncBump(o) {
  const b = o.bump && typeof o.bump === 'object' ? o.bump : null;
  setSelect($('bump-source'), ...sourceOf(b));
  enable(['bump-strength', 'bump-space', 'bump-surface', 'bump-via'], Boolean(b));
  setRange('bump-strength', b?.strength ?? 0.05);
  setSelect($('bump-space'), b?.space ?? 'surface');
  const [surface, via] = mappingOf(b);
  setSelect($('bump-surface'), surface);
  setSelect($('bump-via'), via);
  $('bump-via').disabled = !b || surface === 'uv';
  const n = o.normal_map && typeof o.normal_map === 'object' ? o.normal_map : null;
  setSelect($('nmap-source'), ...sourceOf(n));
  $('nmap-scale').disabled = !n;
  setRange('nmap-scale', n?.scale ?? 1);
}

function syncEnvironment(d, o) {
  const env = envOfDoc(d);
  let kind = $('env-kind').value || 'sphere';
  if (!env) setSelect($('env-source'), 'none');
  else if (typeof env.procedural === 'string') setSelect($('env-source'), `procedural:${env.procedural}`, `procedural: ${env.procedural}`);
  else if (env.cube && typeof env.cube === 'object') {
    const g = cubeGroups().find((c) => FACE_KEYS.every((k) => c.table[k] === env.cube[k]));
    if (g) setSelect($('env-source'), g.key);
    else setSelect($('env-source'), JSON.stringify(env), 'cube map from the scene');
  } else {
    const k = imageEnvKinds.find((key) => typeof env[key] === 'string');
    if (k && images().includes(env[k])) {
      kind = k;
      setSelect($('env-source'), `image:${env[k]}`);
    } else {
      setSelect($('env-source'), JSON.stringify(env), `${Object.keys(env).join(', ')} from the scene`);
    }
  }
  $('env-kind').value = kind;
  $('env-kind').disabled = !$('env-source').value.startsWith('image:');
  syncSky(env);
  $('env-background').checked = Boolean(d.render?.environment);
  $('env-background').disabled = !env;
  const refl = o.reflection && typeof o.reflection === 'object' ? o.reflection : null;
  let rv = 'off';
  if (refl) rv = refl.environment === 'scene' ? 'scene' : 'environment';
  $('reflection').value = rv;
  $('reflection').querySelector('option[value="environment"]').disabled = !env && rv !== 'environment';
  enable(['reflectivity', 'combine'], Boolean(refl));
  const rho = refl?.reflectivity;
  setRange('reflectivity', Array.isArray(rho) ? rho[0] : rho ?? 0.8);
  setSelect($('combine'), refl?.combine ?? 'add');
  $('bounces').value = String(d.render?.bounces ?? 1);
}

/** The procedural sky's sun, when the environment is the sky. */
function syncSky(env) {
  const sky = env && env.procedural === 'sky' ? env : null;
  const params = sky && sky.params && typeof sky.params === 'object' ? sky.params : {};
  for (const [id, key, dflt] of SKY_SUN) {
    const v = Number(params[key] ?? dflt);
    setRange(id, v, `${v}°`);
    $(id).disabled = !sky;
  }
}

/** The environment table the controls choose, or null. A procedural one
 * keeps the parameters of the environment shown when it is the same
 * pattern (the sky keeps its sun). */
function envTable() {
  const v = $('env-source').value;
  if (v === 'none') return null;
  if (v.startsWith('procedural:')) {
    const name = v.slice(11);
    const shown = envOfDoc(doc());
    return shown && shown.procedural === name ? clone(shown) : { procedural: name };
  }
  if (v.startsWith('cube:')) {
    const g = cubeGroups().find((c) => c.key === v);
    return g ? { cube: { ...g.table } } : null;
  }
  if (v.startsWith('image:')) return { [$('env-kind').value || 'sphere']: v.slice(6) };
  try {
    return JSON.parse(v);
  } catch {
    return null;
  }
}

// ---------------------------------------------------------------- control handlers

/** Wires the controls of the sections (files, compare and the camera's
 * input are wired by their own modules). */
export function wireControls() {
  on('object', 'change', () => {
    state.selected = Number($('object').value) || 0;
    syncControls();
  });

  on('shape', 'change', () => {
    const v = $('shape').value;
    if (v.startsWith('file:')) {
      openModel(v.slice(5));
      return;
    }
    const o = obj();
    if (!o) return;
    // A framed model's camera (tight near and far planes) would not suit
    // the shape: frame the new mesh too.
    const wasFile = typeof o.mesh === 'string';
    o.mesh = { shape: v.slice(6) };
    o.name = v.slice(6);
    syncControls();
    if (wasFile) frameCamera();
    else changed(false);
  });

  on('reset-camera', 'click', () => frameCamera());
  on('scene-panel', 'toggle', showSceneText);
  on('fov', 'input', () => {
    $('fov-out').textContent = `${$('fov').value}°`;
    setCamera((cam) => (cam.fov = Number($('fov').value)), true);
  });
  on('default-scene', 'click', () => replaceDoc(startDoc(), state.side));

  on('shading', 'change', () => {
    const v = $('shading').value;
    if ($('shading-selected').checked) editObject((o) => (o.shading = v));
    else edit((d) => objectsOf(d).forEach((o) => (o.shading = v)));
  });

  // material
  const material = (o) => {
    if (!o.material || typeof o.material !== 'object') o.material = {};
    return o.material;
  };
  for (const k of ['ka', 'kd', 'ks']) {
    on(k, 'input', () => {
      editObject((o) => (material(o)[k] = hexToColor($(k).value)), true);
      $('material-reset').disabled = false;
    });
  }
  on('shininess', 'input', () => {
    $('shininess-out').textContent = $('shininess').value;
    editObject((o) => (material(o).shininess = Number($('shininess').value)), true);
  });
  on('lighting-model', 'change', () => editObject((o) => (material(o).model = $('lighting-model').value)));
  on('material-reset', 'click', () => {
    editObject((o) => delete o.material);
    syncControls();
  });

  on('add-light', 'click', () => {
    edit(addLight);
    syncControls();
  });

  // texture
  on('tex-source', 'change', () => {
    editObject((o) => {
      o.texture = retexture(o.texture, $('tex-source').value, { size: Number($('tex-size').value) || 512 });
      if (!o.texture) delete o.texture;
    });
    syncControls();
  });
  const texKey = (key, value, dflt, preview = false) =>
    editObject((o) => {
      if (!o.texture || typeof o.texture !== 'object') return;
      if (value === dflt) delete o.texture[key];
      else o.texture[key] = value;
    }, preview);
  on('tex-size', 'change', () => {
    const n = Math.round(Number($('tex-size').value));
    if (n >= 1) texKey('size', n, 512);
  });
  on('tex-scale', 'input', () => {
    const s = Number($('tex-scale').value);
    $('tex-scale-out').textContent = String(s);
    editObject((o) => {
      if (!o.texture) return;
      if (s === 1) delete o.texture.scale;
      else o.texture.scale = [s, s];
    }, true);
  });
  on('tex-surface', 'change', () => {
    editObject((o) => remap(o.texture, $('tex-surface').value, $('tex-via').value));
    syncControls();
  });
  on('tex-via', 'change', () => editObject((o) => revia(o.texture, $('tex-via').value)));
  on('tex-filter', 'change', () => texKey('filter', $('tex-filter').value, 'trilinear'));
  on('tex-wrap', 'change', () => {
    const v = $('tex-wrap').value;
    texKey('wrap', v.startsWith('[') ? JSON.parse(v) : v, 'repeat');
  });
  on('tex-aniso', 'input', () => {
    $('tex-aniso-out').textContent = $('tex-aniso').value;
    texKey('max_anisotropy', Number($('tex-aniso').value), 16, true);
  });
  on('tex-lod-bias', 'input', () => {
    $('tex-lod-bias-out').textContent = $('tex-lod-bias').value;
    texKey('lod_bias', Number($('tex-lod-bias').value), 0, true);
  });
  on('watch-mip', 'click', () => {
    $('view-pass').value = $('view-pass').value === 'mip_level' ? '' : 'mip_level';
    viewChanged();
  });

  // bump and normal maps
  on('bump-source', 'change', () => {
    editObject((o) => {
      const v = $('bump-source').value;
      const fresh = !o.bump;
      o.bump = retexture(o.bump, v, { size: 512 });
      if (!o.bump) delete o.bump;
      else if (fresh) o.bump.strength = Number($('bump-strength').value);
    });
    syncControls();
  });
  const bumpKey = (key, value, dflt, preview = false) =>
    editObject((o) => {
      if (!o.bump) return;
      if (value === dflt) delete o.bump[key];
      else o.bump[key] = value;
    }, preview);
  on('bump-strength', 'input', () => {
    $('bump-strength-out').textContent = $('bump-strength').value;
    bumpKey('strength', Number($('bump-strength').value), undefined, true);
  });
  on('bump-space', 'change', () => bumpKey('space', $('bump-space').value, 'surface'));
  on('bump-surface', 'change', () => {
    editObject((o) => remap(o.bump, $('bump-surface').value, $('bump-via').value));
    syncControls();
  });
  on('bump-via', 'change', () => editObject((o) => revia(o.bump, $('bump-via').value)));
  on('nmap-source', 'change', () => {
    editObject((o) => {
      const v = $('nmap-source').value;
      const fresh = !o.normal_map;
      o.normal_map = retexture(o.normal_map, v, {});
      if (!o.normal_map) delete o.normal_map;
      else if (fresh && Number($('nmap-scale').value) !== 1) o.normal_map.scale = Number($('nmap-scale').value);
    });
    syncControls();
  });
  on('nmap-scale', 'input', () => {
    $('nmap-scale-out').textContent = $('nmap-scale').value;
    editObject((o) => {
      if (!o.normal_map) return;
      const s = Number($('nmap-scale').value);
      if (s === 1) delete o.normal_map.scale;
      else o.normal_map.scale = s;
    }, true);
  });

  // environment and reflection
  const envChanged = () => {
    const table = envTable();
    edit((d) => {
      if (!d.render) d.render = {};
      if (table && $('env-background').checked) d.render.environment = clone(table);
      else delete d.render.environment;
      for (const o of objectsOf(d)) {
        const r = o.reflection;
        if (r && typeof r === 'object' && typeof r.environment === 'object') {
          if (table) r.environment = clone(table);
          else delete o.reflection;
        }
      }
    });
    syncControls();
  };
  on('env-source', 'change', () => {
    // A new environment is shown as the background unless asked otherwise.
    if (!doc().render?.environment && envOfDoc(doc()) === null) $('env-background').checked = true;
    envChanged();
  });
  on('env-kind', 'change', envChanged);
  for (const [id, key, dflt] of SKY_SUN) {
    on(id, 'input', () => {
      const v = Number($(id).value);
      $(`${id}-out`).textContent = `${v}°`;
      // Every sky of the document (background and mirrors) has this sun.
      edit((d) => {
        for (const t of envTablesOf(d)) {
          if (t.procedural !== 'sky') continue;
          const params = t.params && typeof t.params === 'object' ? t.params : {};
          if (v === dflt) delete params[key];
          else params[key] = v;
          if (Object.keys(params).length) t.params = params;
          else delete t.params;
        }
      }, true);
    });
  }
  on('env-background', 'change', envChanged);
  on('reflection', 'change', () => {
    const v = $('reflection').value;
    editObject((o) => {
      if (v === 'off') {
        delete o.reflection;
        return;
      }
      const r = o.reflection && typeof o.reflection === 'object' ? o.reflection : {};
      if (v === 'scene') {
        r.environment = 'scene';
      } else {
        const table = envTable();
        if (!table) return;
        r.environment = table;
        delete r.face_size;
      }
      if (r.reflectivity === undefined && Number($('reflectivity').value) !== 0.8) r.reflectivity = Number($('reflectivity').value);
      o.reflection = r;
    });
    syncControls();
  });
  on('reflectivity', 'input', () => {
    $('reflectivity-out').textContent = $('reflectivity').value;
    editObject((o) => {
      if (o.reflection) o.reflection.reflectivity = Number($('reflectivity').value);
    }, true);
  });
  on('combine', 'change', () =>
    editObject((o) => {
      if (!o.reflection) return;
      if ($('combine').value === 'add') delete o.reflection.combine;
      else o.reflection.combine = $('combine').value;
    }),
  );
  on('bounces', 'change', () => {
    const n = Math.round(Number($('bounces').value));
    if (!(n >= 1 && n <= 8)) return;
    edit((d) => {
      if (n === 1) delete d.render.bounces;
      else d.render.bounces = n;
    });
  });

  // render and view
  on('samples', 'change', () => edit((d) => (d.render.samples = Number($('samples').value))));
  on('size', 'change', () => {
    const v = $('size').value;
    const m = /^(\d+)x(\d+)$/.exec(v);
    if (!m) return;
    edit((d) => {
      d.render.width = Number(m[1]);
      d.render.height = Number(m[2]);
    });
  });
  on('tone-map', 'change', () =>
    edit((d) => {
      if ($('tone-map').value === 'none') delete d.render.tone_map;
      else d.render.tone_map = $('tone-map').value;
    }),
  );
  on('exposure', 'input', () => {
    $('exposure-out').textContent = $('exposure').value;
    edit((d) => {
      const e = Number($('exposure').value);
      if (e === 0) delete d.render.exposure;
      else d.render.exposure = e;
    }, true);
  });
  on('view-pass', 'change', viewChanged);
}

/** The view pass changed: its legend and ramp, and a full render. */
export function viewChanged() {
  const p = $('view-pass').value;
  $('pass-legend').textContent = p ? PASS_LEGENDS[p] || '' : '';
  const ramp = PASS_RAMPS[p];
  $('pass-ramp').hidden = !ramp;
  if (ramp) {
    $('ramp-low').textContent = ramp[0];
    $('ramp-high').textContent = ramp[1];
    $('pass-ramp').classList.toggle('grey', Boolean(ramp[2]));
  }
  $('watch-mip').textContent = p === 'mip_level' ? 'Back to the picture' : 'Watch the mip level';
  changed(false);
}

