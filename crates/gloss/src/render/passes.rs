//! Diagnostic passes (docs/passes.md): what the raster saw at each pixel
//! centre — the visible triangle, its barycentrics and the attributes they
//! interpolate — as images of numbers, from the frame's own prepare, setup,
//! binning and depth test (one sample per pixel; blended surfaces are not
//! in them, cut-outs are).

use glam::{Vec2, Vec3};

use crate::error::Result;
use crate::framebuffer::Framebuffer;
use crate::model::Scene;
use crate::raster::{self, RasterTri, Sample, Tiles, Viewport, NO_TRIANGLE, TILE};
use crate::texture::sampler::{lod, scale_factors_sq};
use crate::texturing::{self, PixelPlanes};

use super::prepare::{prepare_frame, slot_of, tri_vertices, Frame, Prepared};
use super::scratch::TileScratch;
use super::tile::{raster_tile, Pass};
use super::{check, setup};

/// A diagnostic pass: what each pixel of [`Renderer::passes`]'s image
/// holds (docs/passes.md). Pixels where no triangle is seen hold 0 with
/// alpha 0; the others alpha 1.
///
/// [`Renderer::passes`]: super::Renderer::passes
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PassKind {
    /// The distance from the camera plane along the view direction, in
    /// scene units (r = g = b).
    Depth,
    /// The shading normal: the vertex normals interpolated with the
    /// perspective-correct barycentrics and renormalised, world space,
    /// turned to the side the triangle is seen from.
    Normal,
    /// The triangle's own normal (its world corners' cross product),
    /// world space, turned to the side it is seen from.
    GeometricNormal,
    /// The mesh's (u, v) interpolated (b = 0); alpha 0 on meshes without
    /// uvs.
    Uv,
    /// The perspective-correct barycentrics of the triangle's corners 0, 1
    /// and 2.
    Barycentric,
    /// The object, triangle and polygon index (as exact floats, below 2²⁴).
    TriangleId,
    /// 1 where the triangle's front face is seen, −1 where its back (r = g
    /// = b).
    Facing,
    /// Of the material's diffuse map (else its specular map): the level of
    /// detail λ the sampler computes (conventions §7) with the map's bias,
    /// clamped to its levels [0, levels − 1] (r = g = b); alpha 0 without a
    /// map or where a two-part mapping misses.
    MipLevel,
    /// The same map's footprint: level-0 texels per pixel along the
    /// longer of the two screen axes, 2^λ without the bias (r = g = b).
    TexelDensity,
    /// The same footprint's elongation: the longer screen axis's texel
    /// length over the shorter's (≥ 1; r = g = b).
    Anisotropy,
    /// The picture as its 8-bit display values ÷ 255 (the scene's
    /// exposure, tone curve and encoding), with the edges of the original
    /// polygons — not of their triangles — and the silhouettes drawn over
    /// it in amber, one pixel wide; alpha 1 everywhere.
    Wireframe,
    /// [`PassKind::Wireframe`] with the edges of every triangle.
    TriangleWireframe,
    /// |Gouraud − Phong|: the scene rendered with every object Gouraud-
    /// and then Phong-shaded, the absolute difference of the linear
    /// colours per channel (the frames' own sample counts); alpha 1.
    GouraudVsPhong,
}

impl PassKind {
    /// Every pass, in the order of docs/passes.md.
    pub const ALL: [PassKind; 13] = [
        PassKind::Depth,
        PassKind::Normal,
        PassKind::GeometricNormal,
        PassKind::Uv,
        PassKind::Barycentric,
        PassKind::TriangleId,
        PassKind::Facing,
        PassKind::MipLevel,
        PassKind::TexelDensity,
        PassKind::Anisotropy,
        PassKind::Wireframe,
        PassKind::TriangleWireframe,
        PassKind::GouraudVsPhong,
    ];

    /// The pass called `name` (as [`PassKind::name`] spells it).
    pub fn from_name(name: &str) -> Option<PassKind> {
        PassKind::ALL.into_iter().find(|p| p.name() == name)
    }

    /// The pass's name in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            PassKind::Depth => "depth",
            PassKind::Normal => "normal",
            PassKind::GeometricNormal => "geometric_normal",
            PassKind::Uv => "uv",
            PassKind::Barycentric => "barycentric",
            PassKind::TriangleId => "triangle_id",
            PassKind::Facing => "facing",
            PassKind::MipLevel => "mip_level",
            PassKind::TexelDensity => "texel_density",
            PassKind::Anisotropy => "anisotropy",
            PassKind::Wireframe => "wireframe",
            PassKind::TriangleWireframe => "triangle_wireframe",
            PassKind::GouraudVsPhong => "gouraud_vs_phong",
        }
    }
}

/// One pass of a frame.
#[derive(Clone, Debug)]
pub struct PassImage {
    /// Which pass.
    pub kind: PassKind,
    /// Its values per pixel (`values.color`, row-major, as [`PassKind`]
    /// says); `values.depth` is the raster's window depth, 1 where nothing
    /// is seen.
    pub values: Framebuffer,
}

impl PassImage {
    /// The values made viewable in [0, 1] (docs/passes.md): depth as grey,
    /// nearest white, over the range the pixels span; normals as n/2 + ½;
    /// uv and barycentrics as they are (clamped); triangle ids as a colour
    /// hashed from the id; facing green (front) or red (back); mip level,
    /// texel density and anisotropy on a blue–green–red ramp (levels 0–8,
    /// 1/16–16 texels per pixel, 1–16). Background pixels stay 0 with
    /// alpha 0.
    pub fn display(&self) -> Framebuffer {
        let mut out = self.values.clone();
        let seen = |p: &[f32; 4]| p[3] > 0.0;
        let (lo, hi) = self.depth_range().unwrap_or((0.0, 0.0));
        for p in out.color.iter_mut().filter(|p| seen(p)) {
            let [r, g, b, _] = *p;
            let rgb = match self.kind {
                PassKind::Depth => {
                    let t = if hi > lo { (hi - r) / (hi - lo) } else { 1.0 };
                    [t; 3]
                }
                PassKind::Normal | PassKind::GeometricNormal => {
                    [r * 0.5 + 0.5, g * 0.5 + 0.5, b * 0.5 + 0.5]
                }
                PassKind::Uv | PassKind::Barycentric => [r, g, b],
                PassKind::TriangleId => hashed_colour(r as u32, g as u32),
                PassKind::Facing if r > 0.0 => [0.1, 0.8, 0.2],
                PassKind::Facing => [0.9, 0.15, 0.1],
                PassKind::MipLevel => ramp(r / 8.0),
                // 1/16 to 16 texels per pixel, one texel per pixel at the middle.
                PassKind::TexelDensity => ramp((crate::math::log2(r.max(1e-6)) + 4.0) / 8.0),
                PassKind::Anisotropy => ramp(crate::math::log2(r.max(1.0)) / 4.0),
                // Display values already (opaque everywhere, like the next).
                PassKind::Wireframe | PassKind::TriangleWireframe => [r, g, b],
                // The largest channel's difference, 0 to 0.25.
                PassKind::GouraudVsPhong => ramp(r.max(g).max(b) * 4.0),
            };
            *p = [
                rgb[0].clamp(0.0, 1.0),
                rgb[1].clamp(0.0, 1.0),
                rgb[2].clamp(0.0, 1.0),
                1.0,
            ];
        }
        out
    }
}

/// The scale of a pass's picture: what [`PassImage::display`] maps along
/// it, for a legend — its title, the colours from the low end to the high
/// (`colour(t)`, t in [0, 1]), and labelled ticks at positions t.
#[derive(Clone, Debug, PartialEq)]
pub struct Legend {
    /// What the scale measures, with its unit.
    pub title: String,
    /// Labelled positions along the scale (t in [0, 1], low to high).
    pub ticks: Vec<(f32, String)>,
    /// The ramp (false colour) or a grey scale from white (t = 0) to black.
    ramp: bool,
}

impl Legend {
    /// The picture's colour at position t of the scale.
    pub fn colour(&self, t: f32) -> [f32; 3] {
        match self.ramp {
            true => ramp(t),
            false => [1.0 - t.clamp(0.0, 1.0); 3],
        }
    }
}

impl PassImage {
    /// The scale of this pass's [`display`](PassImage::display) picture,
    /// for the passes that map a number onto colours: depth (over the
    /// range its pixels span), mip level, texel density, anisotropy and
    /// |Gouraud − Phong|; `None` for the others.
    pub fn legend(&self) -> Option<Legend> {
        let ticks = |labels: &[&str]| -> Vec<(f32, String)> {
            let n = (labels.len() - 1) as f32;
            labels
                .iter()
                .enumerate()
                .map(|(k, l)| (k as f32 / n, l.to_string()))
                .collect()
        };
        let (title, ticks, ramp) = match self.kind {
            PassKind::Depth => {
                let (lo, hi) = self.depth_range()?;
                let label = |v: f32| format!("{v:.3}");
                (
                    "distance from the camera plane (scene units)",
                    vec![(0.0, label(lo)), (1.0, label(hi))],
                    false,
                )
            }
            PassKind::MipLevel => (
                "mip level λ",
                ticks(&["0", "1", "2", "3", "4", "5", "6", "7", "8"]),
                true,
            ),
            PassKind::TexelDensity => (
                "level-0 texels per pixel",
                ticks(&["1/16", "1/4", "1", "4", "16"]),
                true,
            ),
            PassKind::Anisotropy => (
                "footprint elongation (major / minor)",
                ticks(&["1", "2", "4", "8", "16"]),
                true,
            ),
            PassKind::GouraudVsPhong => (
                "|Gouraud − Phong|, the largest channel (linear)",
                ticks(&["0", "0.0625", "0.125", "0.1875", "0.25"]),
                true,
            ),
            _ => return None,
        };
        Some(Legend {
            title: title.to_string(),
            ticks,
            ramp,
        })
    }

    /// The nearest and farthest depth of the pixels where something is seen.
    fn depth_range(&self) -> Option<(f32, f32)> {
        let (lo, hi) = self
            .values
            .color
            .iter()
            .filter(|p| p[3] > 0.0)
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p[0]), hi.max(p[0]))
            });
        (lo <= hi).then_some((lo, hi))
    }
}

/// The false-colour ramp of docs/passes.md: t = 0 blue, ½ green, 1 red
/// (clamped), through cyan and yellow.
fn ramp(t: f32) -> [f32; 3] {
    let t = t.clamp(0.0, 1.0) * 4.0;
    let stops = [
        [0.1, 0.2, 0.9],
        [0.1, 0.8, 0.9],
        [0.2, 0.85, 0.2],
        [0.95, 0.85, 0.1],
        [0.9, 0.15, 0.1],
    ];
    let k = (t as usize).min(3);
    let f = t - k as f32;
    [0, 1, 2].map(|c| stops[k][c] + (stops[k + 1][c] - stops[k][c]) * f)
}

/// A bright colour for triangle `t` of object `o`, fixed by the pair.
fn hashed_colour(o: u32, t: u32) -> [f32; 3] {
    // SplitMix64's finaliser: neighbouring ids get unrelated colours.
    let mut z = ((o as u64) << 32 | t as u64).wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^= z >> 31;
    let c = |k: u32| 0.25 + 0.75 * ((z >> (k * 16)) & 0xffff) as f32 / 65535.0;
    [c(0), c(1), c(2)]
}

/// The rendered frames some passes draw on.
pub(super) struct Pictures {
    /// The scene's picture (the wireframes).
    pub(super) frame: Option<Framebuffer>,
    /// Gouraud- and Phong-shaded (their difference).
    pub(super) modes: Option<(Framebuffer, Framebuffer)>,
}

/// What the raster shows at one pixel centre (its barycentrics, `b`
/// below, are the perspective-correct bits a run's pixel gets).
struct Hit {
    object: usize,
    triangle: usize,
    polygon: u32,
    back: bool,
    depth: f32,
}

/// The passes `kinds` of `scene`'s frame (conventions §2's raster at one
/// sample per pixel, whatever the scene's `samples`; `supersample` is not
/// applied); `pictures`, the rendered frame for the wireframes and the
/// Gouraud and Phong frames for their difference.
pub(super) fn passes(
    scene: &Scene,
    kinds: &[PassKind],
    pictures: &Pictures,
) -> Result<Vec<PassImage>> {
    let picture = pictures.frame.as_ref();
    check(scene)?;
    let s = &scene.settings;
    let made = vec![None; scene.objects.len()];
    let shadows = vec![None; scene.lights.len()];
    let mut fr = prepare_frame(scene, &made, &shadows, true);
    let tiles = Tiles::new(s.width, s.height);
    let chunks = setup(&mut fr, &tiles, &Viewport::new(s.width, s.height));
    let mut images: Vec<PassImage> = kinds
        .iter()
        .map(|&kind| {
            Ok(PassImage {
                kind,
                values: Framebuffer::new(s.width, s.height, [0.0; 4])?,
            })
        })
        .collect::<Result<_>>()?;
    let view = scene.camera.view_from_world();
    // Per pixel (object, polygon, triangle), for the wireframes.
    let wires = pictures.frame.is_some();
    let mut seen: Vec<Option<(u32, u32, u32)>> = match wires {
        true => vec![None; (s.width * s.height) as usize],
        false => Vec::new(),
    };
    let samples = [Sample::CENTRE];
    let mut sc = TileScratch::new(&samples);
    for t in 0..tiles.count() {
        let rect = tiles.rect(t);
        let (x0, y0, x1, y1) = rect;
        raster_tile(&fr, &chunks, t, rect, &samples, &mut sc, Pass::Opaque);
        for y in y0..y1 {
            for x in x0..x1 {
                let i = ((y - y0) * TILE + (x - x0)) as usize;
                let id = sc.ids[i];
                if id == NO_TRIANGLE {
                    continue;
                }
                let tri = raster::lookup(&chunks, id);
                let p = &fr.objects[tri.object as usize];
                let fx = (x as i32 - tri.x0) as f32;
                let fy = (y as i32 - tri.y0) as f32;
                let b = raster::point_barycentrics(tri, [fx; 4], [fy; 4]).map(|l| l.to_array()[0]);
                let hit = Hit {
                    object: tri.object as usize,
                    triangle: tri.triangle as usize,
                    polygon: p.mesh.triangle_polygon[tri.triangle as usize],
                    back: tri.back,
                    depth: sc.depth[i],
                };
                let vi = p.mesh.triangles[hit.triangle];
                let v = &p.vb.vertices;
                let world = vi.map(|k| v[k as usize].world);
                let flip = if hit.back { -1.0 } else { 1.0 };
                let at = (y * s.width + x) as usize;
                if wires {
                    seen[at] = Some((tri.object, hit.polygon, tri.triangle));
                }
                // The texture passes share one footprint, made on first use.
                let mut fp: Option<Option<Footprint>> = None;
                for image in &mut images {
                    let value = match image.kind {
                        PassKind::Depth => {
                            let w = lerp3(world, b);
                            [-view.transform_point3(w).z; 3]
                        }
                        PassKind::Normal => {
                            let n = lerp3(vi.map(|k| v[k as usize].normal), b);
                            (n.normalize_or_zero() * flip).to_array()
                        }
                        PassKind::GeometricNormal => {
                            let n = (world[1] - world[0]).cross(world[2] - world[0]);
                            (n.normalize_or_zero() * flip).to_array()
                        }
                        PassKind::Uv => match p.mesh.uvs.is_empty() {
                            true => continue,
                            false => {
                                let uv = vi.map(|k| p.mesh.uvs[k as usize]);
                                let u: Vec2 = uv[0] * b[0] + uv[1] * b[1] + uv[2] * b[2];
                                [u.x, u.y, 0.0]
                            }
                        },
                        PassKind::Barycentric => b,
                        PassKind::TriangleId => {
                            [hit.object as f32, hit.triangle as f32, hit.polygon as f32]
                        }
                        PassKind::Facing => [flip; 3],
                        PassKind::Wireframe
                        | PassKind::TriangleWireframe
                        | PassKind::GouraudVsPhong => continue,
                        PassKind::MipLevel | PassKind::TexelDensity | PassKind::Anisotropy => {
                            let Some(f) =
                                fp.get_or_insert_with(|| footprint(&fr, p, tri, (fx, fy)))
                            else {
                                continue;
                            };
                            [match image.kind {
                                PassKind::MipLevel => f.level,
                                PassKind::TexelDensity => f.density,
                                _ => f.anisotropy,
                            }; 3]
                        }
                    };
                    image.values.color[at] = [value[0], value[1], value[2], 1.0];
                    image.values.depth[at] = hit.depth;
                }
            }
        }
    }
    for image in &mut images {
        if let (PassKind::GouraudVsPhong, Some((g, p))) = (image.kind, &pictures.modes) {
            for ((out, a), b) in image.values.color.iter_mut().zip(&g.color).zip(&p.color) {
                *out = [
                    (a[0] - b[0]).abs(),
                    (a[1] - b[1]).abs(),
                    (a[2] - b[2]).abs(),
                    1.0,
                ];
            }
            continue;
        }
        let triangles = match image.kind {
            PassKind::Wireframe => false,
            PassKind::TriangleWireframe => true,
            _ => continue,
        };
        let Some(picture) = picture else {
            continue;
        };
        let codes = picture.to_rgba8(scene.settings.display());
        for (c, px) in image.values.color.iter_mut().enumerate() {
            let k = &codes[c * 4..c * 4 + 4];
            *px = [k[0], k[1], k[2], 255].map(|v| v as f32 / 255.0);
        }
        let key = |p: Option<(u32, u32, u32)>| {
            p.map(|(o, poly, t)| (o, if triangles { t } else { poly }))
        };
        let (w, h) = (s.width as usize, s.height as usize);
        for y in 0..h {
            for x in 0..w {
                let Some(me) = key(seen[y * w + x]) else {
                    continue;
                };
                let at = |x: usize, y: usize| key(seen[y * w + x]);
                // One pixel wide: an inner edge on the pixel left of or
                // above it, a silhouette on the surface's side.
                let edge = (x + 1 < w && at(x + 1, y) != Some(me))
                    || (y + 1 < h && at(x, y + 1) != Some(me))
                    || (x > 0 && at(x - 1, y).is_none())
                    || (y > 0 && at(x, y - 1).is_none());
                if edge {
                    image.values.color[y * w + x] = [1.0, 0.75, 0.1, 1.0];
                }
            }
        }
    }
    Ok(images)
}

/// What the sampler sees of a pixel's texture footprint.
struct Footprint {
    level: f32,
    density: f32,
    anisotropy: f32,
}

/// The footprint at (fx, fy) from `tri`'s origin of the diffuse map (else
/// the specular map) of `tri`'s material: its coordinate and derivatives by
/// the shading pass's own [`texturing::tex_coord`], its λ by the sampler's
/// [`lod`].
fn footprint(fr: &Frame, p: &Prepared, tri: &RasterTri, at: (f32, f32)) -> Option<Footprint> {
    let t = tri.triangle as usize;
    let m = fr.materials[p.material_base as usize + slot_of(p.object, p.mesh, t)];
    let map = m.diffuse_map.as_ref().or(m.specular_map.as_ref())?;
    let tv = tri_vertices(p.mesh, p.mesh.triangles[t]);
    let px = PixelPlanes::at(tri, at.0, at.1);
    let tc = texturing::tex_coord(map, &tv, &px, p.eye)?;
    let tex = &map.texture;
    let (rx, ry) = scale_factors_sq(&tc, tex.width(), tex.height());
    let lambda = lod(&tc, tex.width(), tex.height(), map.sampler.lod_bias);
    let top = tex.levels().saturating_sub(1) as f32;
    Some(Footprint {
        level: lambda.clamp(0.0, top),
        density: rx.max(ry).sqrt(),
        anisotropy: match rx.min(ry) > 0.0 {
            true => (rx.max(ry) / rx.min(ry)).sqrt(),
            false => f32::INFINITY,
        },
    })
}

/// Σ b_k · a_k.
fn lerp3(a: [Vec3; 3], b: [f32; 3]) -> Vec3 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
