//! The Phong lighting model for many pixels at once, eight lanes wide.
//!
//! Input: a [`Batch`] of interpolated positions and (un-normalised) normals
//! with a material index per pixel. Output: linear RGB per pixel, the same
//! formula as [`super::lighting`] (the scalar reference, which this path is
//! tested against). The kernel is written once over [`Lane8`] and runs on the
//! instruction set [`Isa::active`] names: `wide::f32x8` (two SSE2 registers
//! on x86-64) or one AVX2 register, the same bits on either (no FMA; the test
//! below holds them equal). A group of eight whose pixels do not share one
//! material falls back to the scalar reference.

use glam::Vec3;

use super::{lighting, LightSet, Lit, ShadeLight, Viewer};
use crate::model::{LightingModel, Material};
use crate::simd::isa::{Isa, Supported};
use crate::simd::lane8::Lane8;

const LANES: usize = 8;

/// Pixels waiting to be lit, structure of arrays, with a fixed capacity (one
/// tile's pixels), so that pushing is a plain store.
#[derive(Clone, Debug)]
pub struct Batch {
    /// World positions, x, y and z each a column of `capacity`.
    pub p: [Box<[f32]>; 3],
    /// World normals (not yet normalised), as `p`.
    pub n: [Box<[f32]>; 3],
    /// Index into the frame's material table.
    pub material: Box<[u32]>,
    /// Where the result goes (an index into the caller's pixel buffer).
    pub target: Box<[u32]>,
    len: usize,
}

impl Batch {
    /// A batch that holds up to `capacity` pixels.
    pub fn with_capacity(capacity: usize) -> Batch {
        let f = || vec![0f32; capacity].into_boxed_slice();
        Batch {
            p: [f(), f(), f()],
            n: [f(), f(), f()],
            material: vec![0; capacity].into_boxed_slice(),
            target: vec![0; capacity].into_boxed_slice(),
            len: 0,
        }
    }

    /// Empties the batch, keeping its storage.
    pub fn clear(&mut self) {
        self.len = 0;
    }

    /// Pixels pushed since the last [`Batch::clear`].
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether no pixel is waiting.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Adds the first `count` (≤ 4) of four pixels given per component, for
    /// targets `target`, `target + 1`, …
    #[inline(always)]
    pub fn push4(
        &mut self,
        p: &[[f32; 4]; 3],
        n: &[[f32; 4]; 3],
        count: usize,
        material: u32,
        target: u32,
    ) {
        let i = self.len;
        if i + 4 > self.target.len() {
            return;
        }
        for k in 0..3 {
            self.p[k][i..i + 4].copy_from_slice(&p[k]);
            self.n[k][i..i + 4].copy_from_slice(&n[k]);
        }
        for l in 0..4 {
            self.material[i + l] = material;
            self.target[i + l] = target + l as u32;
        }
        self.len = i + count.min(4);
    }

    /// [`Batch::push4`] for eight pixels (the first `count` ≤ 8 kept), in
    /// lanes `F`: the same entries as two `push4`s of lanes 0–3 and 4–7.
    #[inline(always)]
    pub fn push8<F: Lane8>(
        &mut self,
        p: &[F; 3],
        n: &[F; 3],
        count: usize,
        material: u32,
        target: u32,
    ) {
        let i = self.len;
        if i + LANES > self.target.len() {
            // Too near the end for a whole group: four at a time, as before.
            let (p, n) = (p.map(F::to_array), n.map(F::to_array));
            for h in 0..2 {
                let part = |a: &[[f32; 8]; 3]| {
                    a.map(|c| [c[4 * h], c[4 * h + 1], c[4 * h + 2], c[4 * h + 3]])
                };
                if count > 4 * h {
                    self.push4(
                        &part(&p),
                        &part(&n),
                        count - 4 * h,
                        material,
                        target + 4 * h as u32,
                    );
                }
            }
            return;
        }
        for k in 0..3 {
            self.p[k][i..i + LANES].copy_from_slice(&p[k].to_array());
            self.n[k][i..i + LANES].copy_from_slice(&n[k].to_array());
        }
        self.material[i..i + LANES].fill(material);
        for (l, t) in self.target[i..i + LANES].iter_mut().enumerate() {
            *t = target + l as u32;
        }
        self.len = i + count.min(LANES);
    }

    /// [`Batch::push4`] for four pixels with targets of their own.
    #[inline(always)]
    pub fn push4_to(
        &mut self,
        p: &[[f32; 4]; 3],
        n: &[[f32; 4]; 3],
        count: usize,
        material: u32,
        targets: [u32; 4],
    ) {
        let i = self.len;
        self.push4(p, n, count, material, 0);
        if self.len > i {
            self.target[i..i + 4].copy_from_slice(&targets);
        }
    }

    /// Adds a pixel; a full batch drops it (callers size the batch to a tile).
    #[inline(always)]
    pub fn push(&mut self, p: Vec3, n: Vec3, material: u32, target: u32) {
        let i = self.len;
        if i >= self.target.len() {
            return;
        }
        self.p[0][i] = p.x;
        self.p[1][i] = p.y;
        self.p[2][i] = p.z;
        self.n[0][i] = n.x;
        self.n[1][i] = n.y;
        self.n[2][i] = n.z;
        self.material[i] = material;
        self.target[i] = target;
        self.len = i + 1;
    }
}

#[inline(always)]
fn load<F: Lane8>(a: &[f32], i: usize) -> F {
    let mut v = [0f32; LANES];
    v.copy_from_slice(&a[i..i + LANES]);
    F::from_array(v)
}

/// [`super::towards_point`] for eight points: L and att.
#[inline(always)]
fn towards_point<F: Lane8>(p: &[F; 3], position: Vec3, [c, lin, q]: [f32; 3]) -> ([F; 3], F) {
    let d = [
        F::splat(position.x) - p[0],
        F::splat(position.y) - p[1],
        F::splat(position.z) - p[2],
    ];
    let dist = dot(&d, &d).sqrt();
    let inv = F::splat(1.0) / dist;
    let att = if lin == 0.0 && q == 0.0 {
        F::splat(1.0 / c)
    } else {
        F::splat(1.0) / (F::splat(c) + F::splat(lin) * dist + F::splat(q) * dist * dist)
    };
    ([d[0] * inv, d[1] * inv, d[2] * inv], att)
}

#[inline(always)]
fn dot<F: Lane8>(a: &[F; 3], b: &[F; 3]) -> F {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `v / |v|`, or zero where |v| = 0.
#[inline(always)]
fn normalize<F: Lane8>(v: [F; 3]) -> [F; 3] {
    let len2 = dot(&v, &v);
    let (zero, one) = (F::splat(0.0), F::splat(1.0));
    let ok = len2.gt(zero);
    let inv = ok.select(one / len2.sqrt(), zero);
    [v[0] * inv, v[1] * inv, v[2] * inv]
}

/// Lights every pixel of `batch`, calling `write(target, material, lit)` for
/// each, on the instruction set [`Isa::active`] names.
#[inline(never)]
pub fn shade(
    batch: &Batch,
    materials: &[&Material],
    viewer: &Viewer,
    lights: &LightSet,
    write: impl FnMut(u32, u32, Lit),
) {
    shade_into(
        Supported::active(),
        batch,
        materials,
        viewer,
        lights,
        Halves(write),
    )
}

/// Lights every pixel of `batch` and stores its colour, the sum of the two
/// halves with alpha 1, at `color[target]`: what [`shade`] with a `write`
/// that stores `lit.total()` does, with the same bits, a group's eight
/// lanes summed and stored without leaving the lanes. On the instruction
/// set `isa` (a `Supported` one: the CPU has it).
#[inline(never)]
pub fn shade_rgba_on(
    isa: Supported,
    batch: &Batch,
    materials: &[&Material],
    viewer: &Viewer,
    lights: &LightSet,
    color: &mut [[f32; 4]],
) {
    shade_into(isa, batch, materials, viewer, lights, Totals(color))
}

/// Lights every pixel of `batch` into `sink`, on the instruction set `isa`
/// (a `Supported` one: the CPU has it).
#[inline(always)]
pub fn shade_into(
    isa: Supported,
    batch: &Batch,
    materials: &[&Material],
    viewer: &Viewer,
    lights: &LightSet,
    sink: impl Sink,
) {
    #[cfg(target_arch = "x86_64")]
    if isa == Isa::Avx2 {
        /// [`shade_with`] compiled for AVX2.
        #[target_feature(enable = "avx2")]
        unsafe fn avx2(
            batch: &Batch,
            materials: &[&Material],
            viewer: &Viewer,
            lights: &LightSet,
            sink: impl Sink,
        ) {
            shade_with::<crate::simd::avx2::F8>(batch, materials, viewer, lights, sink)
        }
        // SAFETY: `isa` is AVX2 and a `Supported` one, so the CPU has it.
        return unsafe { avx2(batch, materials, viewer, lights, sink) };
    }
    let _ = isa;
    shade_with::<wide::f32x8>(batch, materials, viewer, lights, sink)
}

/// Where the lighting batch puts its results: a group of eight lanes that
/// share a material (lit in lanes `F`), or one pixel lit by the scalar
/// reference.
pub trait Sink {
    /// The eight pixels with targets `targets`, material `m`, and their
    /// diffuse and specular halves per component.
    fn group<F: Lane8>(&mut self, targets: &[u32], m: u32, d: [F; 3], sp: [F; 3]);
    /// One pixel.
    fn one(&mut self, target: u32, m: u32, lit: Lit);
}

/// Each pixel's two halves to a closure.
struct Halves<W>(W);

impl<W: FnMut(u32, u32, Lit)> Sink for Halves<W> {
    #[inline(always)]
    fn group<F: Lane8>(&mut self, targets: &[u32], m: u32, d: [F; 3], sp: [F; 3]) {
        let (d, sp) = (d.map(F::to_array), sp.map(F::to_array));
        for (l, &t) in targets.iter().enumerate() {
            let diffuse = Vec3::new(d[0][l], d[1][l], d[2][l]);
            let specular = Vec3::new(sp[0][l], sp[1][l], sp[2][l]);
            (self.0)(t, m, Lit { diffuse, specular });
        }
    }
    #[inline(always)]
    fn one(&mut self, target: u32, m: u32, lit: Lit) {
        (self.0)(target, m, lit)
    }
}

/// Each pixel's total, alpha 1, into a colour buffer.
pub struct Totals<'a>(pub &'a mut [[f32; 4]]);

impl Sink for Totals<'_> {
    #[inline(always)]
    fn group<F: Lane8>(&mut self, targets: &[u32], _: u32, d: [F; 3], sp: [F; 3]) {
        // `Lit::total` lane by lane: diffuse + specular per component.
        let px = F::rgb1([d[0] + sp[0], d[1] + sp[1], d[2] + sp[2]]);
        for (&t, p) in targets.iter().zip(px) {
            self.0[t as usize] = p;
        }
    }
    #[inline(always)]
    fn one(&mut self, target: u32, _: u32, lit: Lit) {
        let rgb = lit.total();
        self.0[target as usize] = [rgb.x, rgb.y, rgb.z, 1.0];
    }
}

/// [`shade`] with lanes `F`, into `out`.
#[inline(always)]
fn shade_with<F: Lane8>(
    batch: &Batch,
    materials: &[&Material],
    viewer: &Viewer,
    lights: &LightSet,
    mut out: impl Sink,
) {
    let n = batch.len();
    let full = n - n % LANES;
    let mut i = 0;
    while i < full {
        let m0 = batch.material[i];
        if batch.material[i..i + LANES].iter().all(|&m| m == m0) {
            let (d, sp) = shade8::<F>(batch, i, materials[m0 as usize], viewer, lights);
            out.group::<F>(&batch.target[i..i + LANES], m0, d, sp);
        } else {
            for l in i..i + LANES {
                let lit = scalar(batch, l, materials, viewer, lights);
                out.one(batch.target[l], batch.material[l], lit);
            }
        }
        i += LANES;
    }
    for l in full..n {
        let lit = scalar(batch, l, materials, viewer, lights);
        out.one(batch.target[l], batch.material[l], lit);
    }
}

/// The scalar reference for pixel `l` of the batch.
#[inline]
fn scalar(
    batch: &Batch,
    l: usize,
    materials: &[&Material],
    viewer: &Viewer,
    lights: &LightSet,
) -> Lit {
    let p = Vec3::new(batch.p[0][l], batch.p[1][l], batch.p[2][l]);
    let n = Vec3::new(batch.n[0][l], batch.n[1][l], batch.n[2][l]).normalize_or_zero();
    lighting(p, n, viewer, materials[batch.material[l] as usize], lights)
}

/// conventions §4 for the eight pixels at `i` that share material `m`.
#[inline(always)]
fn shade8<F: Lane8>(
    batch: &Batch,
    i: usize,
    m: &Material,
    viewer: &Viewer,
    lights: &LightSet,
) -> ([F; 3], [F; 3]) {
    let p = [
        load(&batch.p[0], i),
        load(&batch.p[1], i),
        load(&batch.p[2], i),
    ];
    let n = normalize([
        load(&batch.n[0], i),
        load(&batch.n[1], i),
        load(&batch.n[2], i),
    ]);
    // V = normalize(E − P), or the fixed direction of an orthographic viewer.
    let v = match *viewer {
        Viewer::At(e) => normalize([
            F::splat(e.x) - p[0],
            F::splat(e.y) - p[1],
            F::splat(e.z) - p[2],
        ]),
        Viewer::Towards(d) => [F::splat(d.x), F::splat(d.y), F::splat(d.z)],
    };
    let shininess = F::splat(m.shininess);
    let mut diff = [F::splat(0.0); 3];
    let mut spec = [F::splat(0.0); 3];
    for (light, shadow) in lights.lights.iter().zip(&lights.shadows) {
        let (l, att, color) = match *light {
            ShadeLight::Directional { to_light, color } => (
                [
                    F::splat(to_light.x),
                    F::splat(to_light.y),
                    F::splat(to_light.z),
                ],
                F::splat(1.0),
                color,
            ),
            ShadeLight::Point {
                position,
                color,
                attenuation,
            } => {
                let (l, att) = towards_point(&p, position, attenuation);
                (l, att, color)
            }
            ShadeLight::Spot {
                position,
                color,
                attenuation,
                axis,
                cos_outer,
                inv_span,
            } => {
                let (l, att) = towards_point(&p, position, attenuation);
                let a = [F::splat(axis.x), F::splat(axis.y), F::splat(axis.z)];
                let cos = -dot(&l, &a);
                let t = ((cos - F::splat(cos_outer)) * F::splat(inv_span))
                    .max(F::splat(0.0))
                    .min(F::splat(1.0));
                let cone = t * t * (F::splat(3.0) - F::splat(2.0) * t);
                (l, att * cone, color)
            }
        };
        // The fraction of the light that reaches each pixel, from the same
        // points and normals as the scalar reference's (conventions §4, "Shadows").
        let att = match shadow {
            Some(map) => {
                let mut vis = [1f32; LANES];
                for (l, v) in vis.iter_mut().enumerate() {
                    let at = |c: &[Box<[f32]>; 3]| Vec3::new(c[0][i + l], c[1][i + l], c[2][i + l]);
                    *v = map.visibility(at(&batch.p), at(&batch.n).normalize_or_zero());
                }
                att * F::from_array(vis)
            }
            None => att,
        };
        let n_dot_l = dot(&n, &l);
        let lit = n_dot_l.gt(F::splat(0.0));
        let s = match m.model {
            // R = 2 (N·L) N − L.
            LightingModel::Phong => {
                let k = F::splat(2.0) * n_dot_l;
                dot(&[k * n[0] - l[0], k * n[1] - l[1], k * n[2] - l[2]], &v)
            }
            // H = normalize(L + V).
            LightingModel::Blinn => dot(&n, &normalize([l[0] + v[0], l[1] + v[1], l[2] + v[2]])),
        };
        let s_on = lit & s.gt(F::splat(0.0));
        // max(s, tiny) keeps pow away from log(0); those lanes are masked off anyway.
        let power = s_on.select(s.max(F::splat(1e-30)).pow(shininess), F::splat(0.0));
        let d = lit.select(n_dot_l, F::splat(0.0));
        for k in 0..3 {
            let il = att * F::splat(color[k]);
            diff[k] = diff[k] + il * d;
            spec[k] = spec[k] + il * power;
        }
    }
    // The two halves as the scalar model sums them: (ke + ka⊙Ia) + kd⊙diff, and ks⊙spec.
    let half = |k: usize| {
        let base = m.emission[k] + m.ka[k] * lights.ambient[k];
        (
            F::splat(base) + F::splat(m.kd[k]) * diff[k],
            F::splat(m.ks[k]) * spec[k],
        )
    };
    let (h0, h1, h2) = (half(0), half(1), half(2));
    ([h0.0, h1.0, h2.0], [h0.1, h1.1, h2.1])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Light, Shadow, ShadowFilter};
    use crate::shade::shadow::{view_from_world, ShadowMap, ViewKind, CUBE_FACES};
    use std::sync::Arc;

    fn rng(state: &mut u64) -> f32 {
        *state ^= *state << 13;
        *state ^= *state >> 7;
        *state ^= *state << 17;
        (*state >> 40) as f32 / (1u64 << 24) as f32
    }

    /// The eight-wide kernel against the scalar reference, lane by lane, for
    /// every light kind, both highlight models, mixed materials (which take
    /// the scalar fallback) and zero normals.
    #[test]
    fn batch_equals_scalar_reference() {
        let mut s = 0x2545f4914f6cdd1du64;
        let mut r = || rng(&mut s);
        let scene_lights = [
            Light::Ambient {
                color: Vec3::new(0.1, 0.2, 0.3),
            },
            Light::Directional {
                direction: Vec3::new(-1.0, -2.0, -0.5),
                color: Vec3::new(0.8, 0.7, 0.6),
                shadow: None,
            },
            Light::Point {
                position: Vec3::new(3.0, 4.0, 5.0),
                color: Vec3::ONE,
                attenuation: [1.0, 0.0, 0.0],
                shadow: None,
            },
            Light::Point {
                position: Vec3::new(-2.0, 1.0, 3.0),
                color: Vec3::splat(2.0),
                attenuation: [0.5, 0.2, 0.05],
                shadow: None,
            },
            Light::Spot {
                position: Vec3::new(0.5, 4.0, 1.0),
                direction: Vec3::new(-0.1, -1.0, -0.2),
                color: Vec3::new(1.5, 1.2, 1.0),
                attenuation: [1.0, 0.1, 0.0],
                inner_deg: 10.0,
                outer_deg: 35.0,
                shadow: None,
            },
        ];
        // Shadow maps of random depths on the directional light (hard) and
        // the spot light (a cube, PCF): lanes in and out of shadow.
        let mut random_view = |m, kind, size: u32| {
            let mut v = super::super::shadow::ShadowView::new(m, kind, 0.1, 10.0, size);
            for d in &mut v.depth {
                *d = 1.0 + r() * 5.0;
            }
            v
        };
        let centre = Vec3::new(0.5, 4.0, 1.0);
        let hard = ShadowMap {
            views: vec![random_view(
                glam::Mat4::from_rotation_x(0.3)
                    * glam::Mat4::from_translation(Vec3::new(0.0, 0.0, 4.5)),
                ViewKind::Orthographic { half: 3.0 },
                64,
            )],
            centre: None,
            settings: Shadow {
                filter: ShadowFilter::Hard,
                ..Shadow::default()
            },
        };
        let cube = ShadowMap {
            views: CUBE_FACES
                .iter()
                .map(|&(f, r, u)| random_view(view_from_world(centre, r, u, f), ViewKind::Face, 32))
                .collect(),
            centre: Some(centre),
            settings: Shadow::default(),
        };
        let maps = [None, Some(Arc::new(hard)), None, None, Some(Arc::new(cube))];
        let lights = LightSet::with_shadows(&scene_lights, &maps);
        let mats: Vec<Material> = (0..3)
            .map(|k| Material {
                ka: Vec3::splat(0.1 * k as f32),
                kd: Vec3::new(0.8, 0.4, 0.2),
                ks: Vec3::splat(0.5),
                shininess: [1.0, 32.0, 200.0][k],
                emission: Vec3::new(0.0, 0.01 * k as f32, 0.0),
                model: if k == 1 {
                    LightingModel::Blinn
                } else {
                    LightingModel::Phong
                },
                ..Material::default()
            })
            .collect();
        let mats: Vec<&Material> = mats.iter().collect();
        for viewer in [
            Viewer::At(Vec3::new(0.0, 0.5, 4.0)),
            Viewer::Towards(Vec3::new(0.0, 0.0, 1.0)),
        ] {
            let mut batch = Batch::with_capacity(4003);
            for i in 0..4003u32 {
                let p = Vec3::new(r() * 4.0 - 2.0, r() * 4.0 - 2.0, r() * 4.0 - 2.0);
                let n = if i % 97 == 0 {
                    Vec3::ZERO
                } else {
                    Vec3::new(r() - 0.5, r() - 0.5, r() - 0.5) * 3.0
                };
                // Runs of one material, and some groups of eight that mix them.
                let m = if i % 50 < 40 { (i / 200) % 3 } else { i % 3 };
                batch.push(p, n, m, i);
            }
            // The maps shadow some pixels, light others and (PCF) part-shadow some.
            let seen = |m: &ShadowMap| {
                let mut kinds = [0; 3];
                for t in 0..batch.len() {
                    let p = Vec3::new(batch.p[0][t], batch.p[1][t], batch.p[2][t]);
                    let n = Vec3::new(batch.n[0][t], batch.n[1][t], batch.n[2][t]);
                    let v = m.visibility(p, n.normalize_or_zero());
                    kinds[if v == 0.0 {
                        0
                    } else if v == 1.0 {
                        2
                    } else {
                        1
                    }] += 1;
                }
                kinds
            };
            let (h, c) = (
                seen(maps[1].as_ref().unwrap()),
                seen(maps[4].as_ref().unwrap()),
            );
            assert!(h[0] > 100 && h[1] == 0 && h[2] > 100, "hard map: {h:?}");
            assert!(c[0] > 10 && c[1] > 100 && c[2] > 100, "cube map: {c:?}");
            let mut worst = 0f32;
            shade(&batch, &mats, &viewer, &lights, |t, _, lit| {
                let t = t as usize;
                let p = Vec3::new(batch.p[0][t], batch.p[1][t], batch.p[2][t]);
                let n = Vec3::new(batch.n[0][t], batch.n[1][t], batch.n[2][t]).normalize_or_zero();
                let want = lighting(p, n, &viewer, mats[batch.material[t] as usize], &lights);
                for (a, b) in [(lit.diffuse, want.diffuse), (lit.specular, want.specular)] {
                    let err = ((a - b).abs() / b.abs().max(Vec3::ONE)).max_element();
                    worst = worst.max(err);
                }
            });
            // pow and 1/sqrt differ from libm by a few ulps; 1e-5 is far below 1/255.
            assert!(worst < 1e-5, "worst relative difference {worst}");
            // Every instruction set this CPU has gives the baseline's bits.
            let bits = |isa: Supported| {
                let mut out = vec![[0u32; 6]; batch.len()];
                let write = |t: u32, _, lit: Lit| {
                    let (d, s) = (lit.diffuse.to_array(), lit.specular.to_array());
                    out[t as usize] = [d[0], d[1], d[2], s[0], s[1], s[2]].map(f32::to_bits);
                };
                shade_into(isa, &batch, &mats, &viewer, &lights, Halves(write));
                out
            };
            // The totals stored from the lanes: the halves' sum, alpha 1.
            let totals = |isa: Supported| {
                let mut color = vec![[f32::NAN; 4]; batch.len()];
                shade_rgba_on(isa, &batch, &mats, &viewer, &lights, &mut color);
                color
                    .iter()
                    .map(|c| c.map(f32::to_bits))
                    .collect::<Vec<_>>()
            };
            let base = bits(Supported::BASELINE);
            let base_totals: Vec<[u32; 4]> = base
                .iter()
                .map(|h| {
                    let f = h.map(f32::from_bits);
                    [f[0] + f[3], f[1] + f[4], f[2] + f[5], 1.0].map(f32::to_bits)
                })
                .collect();
            for isa in Supported::available() {
                assert!(
                    bits(isa) == base,
                    "{isa} lights differently from the baseline"
                );
                assert!(
                    totals(isa) == base_totals,
                    "{isa} stores other totals than the halves' sums"
                );
            }
            if !Isa::Avx2.supported() {
                eprintln!("skipped the AVX2 lanes: this CPU has no AVX2");
            }
        }
    }
}
