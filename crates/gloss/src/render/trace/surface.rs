//! One fragment of a traced pixel shaded as the frame shades it
//! (docs/trace.md): the triangle's vertices, its barycentrics, then
//! constant, Gouraud or Phong lighting term by term, the texture lookups,
//! the perturbed normal and the reflection, finished by the frame's own
//! [`finish`]. Which interpolation a pixel gets follows the runs of
//! `tile.rs` and `runs.rs`: the plain Phong and Gouraud runs interpolate
//! by [`raster::point_barycentrics`], the per-pixel surface runs by
//! [`texturing::interpolate_exact`].

use glam::{Vec2, Vec3};
use serde::Serialize;

use crate::mapping::OMapping;
use crate::model::{EnvCombine, Interpolation, Material, Scene, Shading, TexCoords};
use crate::raster::{self, RasterTri, SUBPIXEL_BITS};
use crate::shade::{lighting_told, LightSet, Lit, ShadeLight, Viewer};
use crate::texture::env::{face_coords, Environment};
use crate::texture::lod;
use crate::texturing::{self, PixelPlanes};

use super::super::prepare::{slot_of, tri_vertices, world_tri, Extras, Frame, Prepared};
use super::super::runs::finish;
use super::super::scratch::Maps;

/// The surface a fragment shows and how its colour was made.
#[derive(Clone, Debug, Serialize)]
pub struct SurfaceTrace {
    /// The object (index and name), the triangle of its mesh, the polygon
    /// it came from, and whether its back is seen.
    pub object: u32,
    /// The object's name.
    pub object_name: String,
    /// The triangle's index in the object's mesh.
    pub triangle: u32,
    /// The polygon of the mesh the triangle came from.
    pub polygon: u32,
    /// The triangle's back is seen (its normals are flipped).
    pub back: bool,
    /// The material's slot in the object.
    pub material: u32,
    /// "constant", "gouraud" or "phong"; "perspective" or "screen".
    pub shading: String,
    /// "perspective" or "screen".
    pub interpolation: String,
    /// The triangle's corners.
    pub vertices: [VertexTrace; 3],
    /// Clipping against the near or far plane cut the triangle: the
    /// raster drew a piece of it.
    pub clipped: bool,
    /// The barycentrics of the shading point in the window (linear in x,
    /// y, from the snapped corners), and those the renderer interpolates
    /// with (perspective-correct, or the same as screen-linear).
    pub screen_barycentrics: Option<[f64; 3]>,
    /// The barycentrics the renderer interpolates with.
    pub barycentrics: [f32; 3],
    /// Window depth at the shading point.
    pub depth: f32,
    /// Constant shading's model.
    pub constant: Option<ConstantTrace>,
    /// Gouraud shading's corners and interpolation.
    pub gouraud: Option<GouraudTrace>,
    /// Phong shading's model at the pixel.
    pub phong: Option<LitTrace>,
    /// The diffuse map's lookup, then the specular map's.
    pub textures: Vec<LookupTrace>,
    /// A bump or normal map's steps and the normal before and after.
    pub perturbed: Option<PerturbTrace>,
    /// The environment reflection.
    pub reflection: Option<ReflectionTrace>,
    /// How the pieces make the colour, and the colour.
    pub combine: String,
    /// The colour (linear RGB).
    pub color: [f32; 3],
}

/// One corner of the triangle.
#[derive(Clone, Debug, Serialize)]
pub struct VertexTrace {
    /// The vertex's index in the mesh.
    pub index: u32,
    /// The object's index in the scene.
    pub object: [f32; 3],
    /// World position.
    pub world: [f32; 3],
    /// The world normal (unit; zero when the mesh has none).
    pub normal: [f32; 3],
    /// Clip-space position.
    pub clip: [f32; 4],
    /// Window x, y (pixels, y down, snapped to 1/256) and depth; none
    /// behind the eye (w ≤ 0).
    pub window: Option<[f64; 3]>,
    /// The (u, v) coordinate.
    pub uv: Option<[f32; 2]>,
}

/// Constant shading: the model once per polygon.
#[derive(Clone, Debug, Serialize)]
pub struct ConstantTrace {
    /// The polygon's centroid (world) and its Newell normal (world, unit,
    /// turned to the side seen), where the model is evaluated.
    pub lit: LitTrace,
}

/// Gouraud shading: the model at the corners, then interpolated.
#[derive(Clone, Debug, Serialize)]
pub struct GouraudTrace {
    /// The model at each corner.
    pub vertices: [LitTrace; 3],
    /// The lecture's scanline form of the same interpolation.
    pub scanline: Option<Scanline>,
    /// D and S interpolated with the renderer's barycentrics.
    pub diffuse: [f32; 3],
    /// The specular half S.
    pub specular: [f32; 3],
}

/// The lecture's Gouraud interpolation along the pixel's scanline: the
/// intensity I = D + S at the two edge points Ia, Ib (each interpolated
/// along its edge by y), then at the pixel Ip (by x). Exact for
/// screen-linear interpolation; with perspective-correct interpolation
/// the renderer's value differs by the perspective weighting.
#[derive(Clone, Debug, Serialize)]
pub struct Scanline {
    /// The scanline's y and the pixel's x (the shading point, in pixels).
    pub y: f64,
    /// x in pixels.
    pub x: f64,
    /// The left crossing (Ia).
    pub a: EdgePoint,
    /// The right crossing (Ib).
    pub b: EdgePoint,
    /// Ip = (xb − x)/(xb − xa)·Ia + (x − xa)/(xb − xa)·Ib.
    pub ip: [f64; 3],
    /// What the renderer interpolated (I from its barycentrics).
    pub renderer: [f32; 3],
}

/// Where the scanline crosses an edge of the triangle.
#[derive(Clone, Debug, Serialize)]
pub struct EdgePoint {
    /// The edge's corners (0, 1, 2), their y, and x at the crossing.
    pub edge: [usize; 2],
    /// y of the edge's first corner.
    pub y1: f64,
    /// y of the edge's second corner.
    pub y2: f64,
    /// x in pixels.
    pub x: f64,
    /// I = (y − y2)/(y1 − y2)·I1 + (y1 − y)/(y1 − y2)·I2.
    pub i: [f64; 3],
}

/// The lighting model at one point (conventions §4).
#[derive(Clone, Debug, Serialize)]
pub struct LitTrace {
    /// P, the unit N the model used, and V.
    pub point: [f32; 3],
    /// The unit normal N.
    pub normal: [f32; 3],
    /// V, towards the viewer.
    pub v: [f32; 3],
    /// The normal as interpolated, before it was renormalised.
    pub interpolated: Option<[f32; 3]>,
    /// The highlight's model: "phong" (R·V) or "blinn" (N·H).
    pub model: String,
    /// The highlight's exponent n.
    pub shininess: f32,
    /// ke, and ka⊙Ia.
    pub emission: [f32; 3],
    /// ka⊙Ia.
    pub ambient: [f32; 3],
    /// Each light's terms, in scene order.
    pub lights: Vec<LightTrace>,
    /// D = ke + ka⊙Ia + kd⊙Σ Il·max(N·L, 0) and S = ks⊙Σ Il·(R·V)^n.
    pub diffuse: [f32; 3],
    /// The specular half S.
    pub specular: [f32; 3],
}

/// One light's terms at a point.
#[derive(Clone, Debug, Serialize)]
pub struct LightTrace {
    /// The light's index among the scene's lights, and its kind.
    pub light: u32,
    /// "directional", "point" or "spot".
    pub kind: String,
    /// L, the unit vector towards the light.
    pub l: [f32; 3],
    /// att = 1 / (c + l·d + q·d²).
    pub attenuation: f32,
    /// The spot cone's falloff.
    pub cone: f32,
    /// N·L.
    pub n_dot_l: f32,
    /// The shadow map's visibility.
    pub visibility: f32,
    /// Il × att × cone × visibility.
    pub il: [f32; 3],
    /// R = 2(N·L)N − L (phong) or H = normalize(L + V) (blinn).
    pub r_or_h: [f32; 3],
    /// R·V (phong) or N·H (blinn).
    pub s: f32,
    /// kd⊙Il·max(N·L, 0) and ks⊙Il·max(s, 0)^n.
    pub diffuse: [f32; 3],
    /// The specular half S.
    pub specular: [f32; 3],
}

/// One texture lookup (conventions §6–§8).
#[derive(Clone, Debug, Serialize)]
pub struct LookupTrace {
    /// "diffuse" or "specular"; "uv" or the two-part mapping.
    pub map: String,
    /// "uv" or the two-part mapping.
    pub coords: String,
    /// The object point and normal a two-part mapping maps.
    pub object_point: Option<[[f32; 3]; 2]>,
    /// The O-mapping's ray, in words.
    pub ray: Option<String>,
    /// Where the ray meets the S-surface (object space).
    pub surface_point: Option<[f32; 3]>,
    /// The box face the ray met (0–5: +x, −x, +y, −y, +z, −z).
    pub face: Option<u8>,
    /// The surface point's (u, v) before the map's scale and offset.
    pub surface_uv: Option<[f32; 2]>,
    /// The mapping missed: the material's miss colour.
    pub miss: bool,
    /// The (u, v) coordinate.
    pub uv: [f32; 2],
    /// ∂(u, v)/∂x.
    pub duv_dx: [f32; 2],
    /// ∂(u, v)/∂y.
    pub duv_dy: [f32; 2],
    /// ρ_x, ρ_y (level-0 texels per pixel) and λ.
    pub rho: [f32; 2],
    /// The level of detail λ.
    pub lambda: f32,
    /// The filter that ran.
    pub filter: String,
    /// The mip levels read.
    pub levels: Vec<LevelTrace>,
    /// Anisotropic: the probes' count, λ′ and positions.
    pub probes: Option<(u32, f32, Vec<[f32; 2]>)>,
    /// EWA: the ellipse's axes (level-0 texels) and ℓ.
    pub ellipse: Option<([f32; 2], [f32; 2], f32)>,
    /// The colour (linear RGB).
    pub color: [f32; 3],
}

/// One mip level a lookup reads.
#[derive(Clone, Debug, Serialize)]
pub struct LevelTrace {
    /// The level (0: the full-size image).
    pub level: u32,
    /// Its size in texels.
    pub size: [u32; 2],
    /// Its weight.
    pub weight: f32,
    /// The texels read (nearest one, bilinear four; none listed for the
    /// anisotropic probes and the EWA ellipse, which read many).
    pub texels: Vec<TexelRead>,
}

/// One texel read, with its weight in its level.
#[derive(Clone, Debug, Serialize)]
pub struct TexelRead {
    /// Its (column, row).
    pub at: [u32; 2],
    /// Its weight.
    pub weight: f32,
    /// Its RGBA.
    pub texel: [f32; 4],
}

/// A bump map (conventions §9): h at the pixel's (u, v) and one level-0
/// texel along u and v (the map filtered at the pixel's footprint), their
/// differences, the surface's P_u and P_v (Blinn's displacement) or the
/// tangent frame (texel space); a normal map: its texel, the tangent-space
/// normal (2c − 1, x and y × scale) and the frame it is turned by.
#[derive(Clone, Debug, Serialize)]
pub struct PerturbTrace {
    /// The bump map's (u, v), its taps h, h(u + 1 texel), h(v + 1 texel),
    /// and their differences h_u, h_v (per texel).
    pub bump_uv: Option<[f32; 2]>,
    /// The three taps.
    pub heights: Option<[f32; 3]>,
    /// h_u and h_v, per level-0 texel.
    pub slopes: Option<[f32; 2]>,
    /// The bump strength and its space ("surface" or "texel").
    pub strength: Option<f32>,
    /// "surface" (Blinn's, along P_u and P_v) or "texel" (tangent frame).
    pub space: Option<String>,
    /// P_u and P_v (world).
    pub p_u: Option<[f32; 3]>,
    /// P_v (world).
    pub p_v: Option<[f32; 3]>,
    /// The unit tangent and bitangent.
    pub tangent: Option<[[f32; 3]; 2]>,
    /// The normal map's texel and its tangent-space normal.
    pub texel: Option<[f32; 4]>,
    /// (2r − 1)·scale, (2g − 1)·scale, 2b − 1.
    pub tangent_normal: Option<[f32; 3]>,
    /// The interpolated normal, and the perturbed one (not unit: the
    /// lighting renormalises it).
    pub before: [f32; 3],
    /// The perturbed normal.
    pub after: [f32; 3],
}

/// An environment reflection (conventions §10).
#[derive(Clone, Debug, Serialize)]
pub struct ReflectionTrace {
    /// The mirror direction R = 2(N·V)N − V (world).
    pub direction: [f32; 3],
    /// The environment's kind, and for a cube map the face (+x, −x, …),
    /// its (u, v) and λ.
    pub environment: String,
    /// The cube face (+x, −x, …).
    pub face: Option<String>,
    /// The face's (u, v).
    pub face_uv: Option<[f32; 2]>,
    /// The level of detail λ.
    pub lambda: Option<f32>,
    /// E, the reflectivity ρ and the combine rule.
    pub color: [f32; 3],
    /// The reflectivity ρ.
    pub reflectivity: [f32; 3],
    /// The combine rule.
    pub combine: String,
}

/// What one fragment needs from the frame.
pub(super) struct Fragment<'a> {
    pub(super) fr: &'a Frame<'a>,
    pub(super) scene: &'a Scene,
    pub(super) tri: &'a RasterTri,
    /// The pixel, and the shading point's offset from its centre.
    pub(super) x: u32,
    pub(super) y: u32,
    pub(super) at: (f32, f32),
}

fn a3(v: Vec3) -> [f32; 3] {
    v.to_array()
}

/// Σ b_k · a_k, per component ((a₀b₀ + a₁b₁) + a₂b₂), the order of the
/// runs' four-lane interpolation.
fn lerp3(a: &[Vec3; 3], b: [f32; 3]) -> Vec3 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

impl Fragment<'_> {
    /// The fragment shaded, told.
    pub(super) fn shade(&self) -> SurfaceTrace {
        let (fr, tri) = (self.fr, self.tri);
        let p: &Prepared = &fr.objects[tri.object as usize];
        let t = tri.triangle as usize;
        let slot = slot_of(p.object, p.mesh, t);
        let material = p.material_base as usize + slot;
        let m: &Material = fr.materials[material];
        let extras: Extras = fr.extras[material];
        let vi = p.mesh.triangles[t];
        let fx = (self.x as i32 - tri.x0) as f32 + self.at.0;
        let fy = (self.y as i32 - tri.y0) as f32 + self.at.1;
        // The runs' planes: a run's first pixel is at fx + 0.
        let px = PixelPlanes::at(tri, fx + 0.0, fy);
        let b = raster::point_barycentrics(tri, [fx; 4], [fy; 4]).map(|l| l.to_array()[0]);
        let w = world_tri(p, tri, vi);
        let flip = if tri.back { -1.0 } else { 1.0 };
        let vertices = vi.map(|k| self.vertex(p, k));
        let (screen, clipped) = self.screen_barycentrics(&vertices, tri);
        let mut out = SurfaceTrace {
            object: tri.object,
            object_name: p.object.name.clone(),
            triangle: tri.triangle,
            polygon: p.mesh.triangle_polygon[t],
            back: tri.back,
            material: slot as u32,
            shading: format!("{:?}", p.object.shading).to_lowercase(),
            interpolation: match p.object.interpolation {
                Interpolation::Perspective => "perspective".into(),
                Interpolation::Screen => "screen".into(),
            },
            vertices,
            clipped,
            screen_barycentrics: screen,
            barycentrics: b,
            depth: tri.z.at(fx, fy),
            constant: None,
            gouraud: None,
            phong: None,
            textures: Vec::new(),
            perturbed: None,
            reflection: None,
            combine: String::new(),
            color: [0.0; 3],
        };
        // Texture colours (conventions §5–§8): the scalar reference lookups.
        let tv = tri_vertices(p.mesh, vi);
        let mut kd = Vec3::ONE;
        let mut ks = Vec3::ONE;
        for (name, map, slot) in [
            ("diffuse", &m.diffuse_map, &mut kd),
            ("specular", &m.specular_map, &mut ks),
        ] {
            let Some(map) = map else { continue };
            let (look, c) = lookup(name, map, m.miss_color, &tv, &px, p.eye);
            *slot = c;
            out.textures.push(look);
        }
        // The surface runs' point and normal (bump, normal maps, reflections).
        let face_normal = (p.object.shading == Shading::Constant).then(|| {
            let poly = p.mesh.polygons[p.mesh.triangle_polygon[t] as usize];
            p.transforms.world_from_object_normal * poly.normal * flip
        });
        let pos_exact = texturing::interpolate_exact(&w.p, &px);
        let mut n_exact = face_normal.unwrap_or_else(|| texturing::interpolate_exact(&w.n, &px));
        if extras.perturbed {
            let before = n_exact;
            let mut told = texturing::Perturbation::default();
            n_exact = texturing::perturbed_normal_told(
                m.bump.as_ref(),
                m.normal_map.as_ref(),
                &tv,
                &w,
                &px,
                p.eye,
                n_exact,
                &mut told,
            );
            let bump = m.bump.as_ref();
            out.perturbed = Some(PerturbTrace {
                bump_uv: told.bump_uv.map(|v| v.to_array()),
                heights: told.bump_uv.map(|_| told.heights),
                slopes: told.bump_uv.map(|_| [told.du, told.dv]),
                strength: bump.map(|b| b.strength),
                space: bump.map(|b| format!("{:?}", b.space).to_lowercase()),
                p_u: told.frame.map(|f| a3(f.0)),
                p_v: told.frame.map(|f| a3(f.1)),
                tangent: told.tangents.map(|(t, b)| [a3(t), a3(b)]),
                texel: told.texel,
                tangent_normal: told.tangent_normal.map(a3),
                before: a3(before),
                after: a3(n_exact),
            });
        }
        let mut env = Vec3::ZERO;
        if extras.reflective {
            let (trace, e) = self.reflection(m, material, pos_exact, n_exact, &w, &px, face_normal);
            env = e;
            out.reflection = Some(trace);
        }
        // The lighting, as the shading mode spreads it.
        let lights = &fr.lights;
        let lit: Lit = match p.object.shading {
            Shading::Constant => {
                let poly = p.mesh.polygons[p.mesh.triangle_polygon[t] as usize];
                let centre = p
                    .transforms
                    .world_from_object
                    .transform_point3(poly.centroid);
                let n = face_normal.expect("constant shading");
                let (trace, lit) = lit_trace(self.scene, lights, &fr.viewer, m, centre, n, None);
                out.constant = Some(ConstantTrace { lit: trace });
                lit
            }
            Shading::Gouraud => {
                let v = &p.vb.vertices;
                let (traces, lits): (Vec<LitTrace>, Vec<Lit>) = vi
                    .iter()
                    .map(|&k| {
                        // The material the vertex stage lit this vertex with.
                        let slot = p.vb.lit_material[k as usize] as usize;
                        let vm = p.object.materials.get(slot).unwrap_or(m);
                        let vx = &v[k as usize];
                        let n = vx.normal * flip;
                        lit_trace(self.scene, lights, &fr.viewer, vm, vx.world, n, None)
                    })
                    .unzip();
                let lits: [Lit; 3] = [lits[0], lits[1], lits[2]];
                let d = lerp3(&lits.map(|c| c.diffuse), b);
                let s = lerp3(&lits.map(|c| c.specular), b);
                let totals = lits.map(|c| c.total());
                let total = lerp3(&totals, b);
                let scanline = scanline(&out.vertices, &totals, self, total);
                out.gouraud = Some(GouraudTrace {
                    vertices: traces.try_into().expect("three corners"),
                    scanline,
                    diffuse: a3(d),
                    specular: a3(s),
                });
                if !extras.any() {
                    // The plain run interpolates D + S of the corners at once.
                    out.combine = "I = Σ βk (D + S)k".into();
                    out.color = a3(total);
                    return out;
                }
                Lit {
                    diffuse: d,
                    specular: s,
                }
            }
            Shading::Phong => {
                // The surface runs interpolate exactly; the plain run by lanes.
                let (pos, n) = if extras.perturbed || extras.reflective {
                    (pos_exact, n_exact)
                } else {
                    (lerp3(&w.p, b), lerp3(&w.n, b))
                };
                let (trace, lit) = lit_trace(self.scene, lights, &fr.viewer, m, pos, n, Some(n));
                out.phong = Some(trace);
                lit
            }
        };
        let c = match extras.any() {
            true => {
                let maps = Maps {
                    kd: &[kd],
                    ks: &[ks],
                    env: &[env],
                };
                finish(m, extras, &maps, 0, lit)
            }
            false => lit.total(),
        };
        out.combine = combine_rule(m, extras);
        out.color = a3(c);
        out
    }

    /// Corner `k` of the mesh, through the vertex stage.
    fn vertex(&self, p: &Prepared, k: u32) -> VertexTrace {
        let v = &p.vb.vertices[k as usize];
        let s = &self.scene.settings;
        let window = (v.clip.w > 0.0).then(|| {
            let (wx, wy) = window_xy(v.clip, s.width, s.height);
            let z = v.clip.z as f64 / v.clip.w as f64 * 0.5 + 0.5;
            [wx, wy, z]
        });
        VertexTrace {
            index: k,
            object: a3(p.mesh.positions[k as usize]),
            world: a3(v.world),
            normal: a3(v.normal),
            clip: v.clip.to_array(),
            window,
            uv: (!p.mesh.uvs.is_empty()).then(|| p.mesh.uvs[k as usize].to_array()),
        }
    }

    /// The shading point's barycentrics in the window, and whether the
    /// raster's piece is the whole triangle.
    fn screen_barycentrics(
        &self,
        v: &[VertexTrace; 3],
        tri: &RasterTri,
    ) -> (Option<[f64; 3]>, bool) {
        let Some(w) = v.iter().map(|v| v.window).collect::<Option<Vec<_>>>() else {
            return (None, true);
        };
        let sub = (1u32 << SUBPIXEL_BITS) as f64;
        let mut corners: Vec<(i64, i64)> = w
            .iter()
            .map(|c| ((c[0] * sub).round() as i64, (c[1] * sub).round() as i64))
            .collect();
        let mut piece: Vec<(i64, i64)> =
            (0..3).map(|k| (tri.x[k] as i64, tri.y[k] as i64)).collect();
        corners.sort_unstable();
        piece.sort_unstable();
        let clipped = corners != piece;
        let (x, y) = (
            self.x as f64 + 0.5 + self.at.0 as f64,
            self.y as f64 + 0.5 + self.at.1 as f64,
        );
        let e =
            |a: &[f64; 3], b: &[f64; 3]| (b[1] - a[1]) * (x - a[0]) - (b[0] - a[0]) * (y - a[1]);
        let area =
            (w[1][1] - w[0][1]) * (w[2][0] - w[0][0]) - (w[1][0] - w[0][0]) * (w[2][1] - w[0][1]);
        if area == 0.0 {
            return (None, clipped);
        }
        let b = [e(&w[1], &w[2]), e(&w[2], &w[0]), e(&w[0], &w[1])].map(|v| v / area);
        (Some(b), clipped)
    }

    /// The reflection of the surface runs, told, and E.
    #[allow(clippy::too_many_arguments)]
    fn reflection(
        &self,
        m: &Material,
        material: usize,
        pos: Vec3,
        n: Vec3,
        w: &texturing::WorldTri,
        px: &PixelPlanes,
        face_normal: Option<Vec3>,
    ) -> (ReflectionTrace, Vec3) {
        let r = m.reflection.as_ref().expect("reflective");
        let env = self.fr.envs[material].as_deref();
        let (dp, dn) = texturing::world_derivatives(w, px);
        let dn = match face_normal {
            Some(_) => (Vec3::ZERO, Vec3::ZERO),
            None => dn,
        };
        let [r0, rx, ry] = texturing::mirror(&self.fr.viewer, pos, n, dp, dn);
        let e = env
            .and_then(|e| texturing::reflected(e, &r.sampler, &self.fr.viewer, pos, n, dp, dn))
            .unwrap_or(m.miss_color);
        let (kind, face, face_uv, lambda) = match env {
            Some(Environment::Cube(c)) => {
                let (f, tc) = face_coords(r0, rx, ry);
                let names = ["+x", "-x", "+y", "-y", "+z", "-z"];
                let size = c.size();
                (
                    "cube",
                    Some(names[f as usize].to_string()),
                    Some(tc.uv.to_array()),
                    Some(lod(&tc, size, size, r.sampler.lod_bias)),
                )
            }
            Some(Environment::Sphere(_)) => ("sphere", None, None, None),
            Some(Environment::Cylinder(_)) => ("cylinder", None, None, None),
            None => ("none (the miss colour)", None, None, None),
        };
        let trace = ReflectionTrace {
            direction: a3(r0),
            environment: kind.into(),
            face,
            face_uv,
            lambda,
            color: a3(e),
            reflectivity: a3(r.reflectivity),
            combine: format!("{:?}", r.combine).to_lowercase(),
        };
        (trace, e)
    }
}

/// Window x, y of a clip-space point as setup snaps it (conventions §2):
/// ((x/w + 1)·W/2, (1 − y/w)·H/2), rounded to 1/256 pixel.
fn window_xy(c: glam::Vec4, width: u32, height: u32) -> (f64, f64) {
    let sub = (1u32 << SUBPIXEL_BITS) as f64;
    let iw = 1.0 / c.w as f64;
    let (hw, hh) = (width as f64 * 0.5, height as f64 * 0.5);
    let x = ((c.x as f64 * iw + 1.0) * hw * sub).round() / sub;
    let y = ((1.0 - c.y as f64 * iw) * hh * sub).round() / sub;
    (x, y)
}

/// The lighting model at `p` with normal `n` (renormalised as the shading
/// batch does), term by term; the [`Lit`] is summed from the terms in the
/// order of [`crate::shade::lighting`].
fn lit_trace(
    scene: &Scene,
    lights: &LightSet,
    viewer: &Viewer,
    m: &Material,
    p: Vec3,
    n: Vec3,
    interpolated: Option<Vec3>,
) -> (LitTrace, Lit) {
    let n = n.normalize_or_zero();
    let v = viewer.v(p);
    // The scene's index of each non-ambient light.
    let index: Vec<u32> = scene
        .lights
        .iter()
        .enumerate()
        .filter(|(_, l)| !matches!(l, crate::model::Light::Ambient { .. }))
        .map(|(i, _)| i as u32)
        .collect();
    let mut terms = Vec::new();
    let lit = lighting_told(p, n, viewer, m, lights, |k, t| {
        terms.push(LightTrace {
            light: index[k],
            kind: match lights.lights[k] {
                ShadeLight::Directional { .. } => "directional",
                ShadeLight::Point { .. } => "point",
                ShadeLight::Spot { .. } => "spot",
            }
            .into(),
            l: a3(t.l),
            attenuation: t.attenuation,
            cone: t.cone,
            n_dot_l: t.n_dot_l,
            visibility: t.visibility,
            il: a3(t.il),
            r_or_h: a3(t.r_or_h),
            s: t.s,
            diffuse: a3(m.kd * t.diffuse),
            specular: a3(m.ks * t.specular),
        })
    });
    let trace = LitTrace {
        point: a3(p),
        normal: a3(n),
        v: a3(v),
        interpolated: interpolated.map(a3),
        model: format!("{:?}", m.model).to_lowercase(),
        shininess: m.shininess,
        emission: a3(m.emission),
        ambient: a3(m.ka * lights.ambient),
        lights: terms,
        diffuse: a3(lit.diffuse),
        specular: a3(lit.specular),
    };
    (trace, lit)
}

/// A diffuse or specular map's lookup, told, and its colour.
fn lookup(
    name: &str,
    map: &crate::model::TextureMap,
    miss: Vec3,
    tv: &texturing::TriVertices,
    px: &PixelPlanes,
    eye: Viewer,
) -> (LookupTrace, Vec3) {
    let (coords, object_point, ray, hit) = match &map.coords {
        TexCoords::Uv => ("uv".to_string(), None, None, None),
        TexCoords::TwoPart { mapping, centroid } => {
            let (p, n, hit) = texturing::two_part_hit(mapping, *centroid, tv, px, eye);
            let ray = match mapping.via {
                OMapping::Normal => "from P along its normal N",
                OMapping::Centroid => "from the object's centroid through P",
                OMapping::SurfaceNormal => "along the S-surface's own normal through P",
                OMapping::Reflection => "along the view ray reflected at P",
            };
            (
                format!("two-part: {:?} surface, {:?}", mapping.surface, mapping.via)
                    .to_lowercase(),
                Some([a3(p), a3(n)]),
                Some(ray.to_string()),
                hit,
            )
        }
    };
    let colour = texturing::sample(map, miss, tv, px, eye);
    let mut out = LookupTrace {
        map: name.into(),
        coords,
        object_point,
        ray,
        surface_point: hit.map(|h| a3(h.q)),
        face: hit.and_then(|h| h.face),
        surface_uv: hit.map(|h| h.uv.to_array()),
        miss: false,
        uv: [0.0; 2],
        duv_dx: [0.0; 2],
        duv_dy: [0.0; 2],
        rho: [0.0; 2],
        lambda: 0.0,
        filter: String::new(),
        levels: Vec::new(),
        probes: None,
        ellipse: None,
        color: a3(colour),
    };
    let Some(tc) = texturing::tex_coord(map, tv, px, eye) else {
        out.miss = true;
        return (out, colour);
    };
    let e = map.texture.explain(map.sampler, &tc);
    let v2 = |v: Vec2| v.to_array();
    out.uv = v2(tc.uv);
    out.duv_dx = v2(tc.duv_dx);
    out.duv_dy = v2(tc.duv_dy);
    out.rho = [e.rho.0, e.rho.1];
    out.lambda = e.lambda;
    out.filter = e.filter.into();
    out.levels = e
        .levels
        .iter()
        .map(|l| LevelTrace {
            level: l.level as u32,
            size: [l.size.0, l.size.1],
            weight: l.weight,
            texels: l
                .texels
                .iter()
                .map(|&(i, j, weight, texel)| TexelRead {
                    at: [i, j],
                    weight,
                    texel,
                })
                .collect(),
        })
        .collect();
    out.probes = e
        .probes
        .map(|(n, l, at)| (n, l, at.iter().map(|p| p.to_array()).collect()));
    out.ellipse = e
        .ellipse
        .map(|(a, b, ell)| (a.to_array(), b.to_array(), ell));
    // A blended box projection mixes three lookups: `sample` is its colour.
    (out, colour)
}

/// The lecture's scanline form of Gouraud's interpolation at the
/// fragment's point, from the corners' window positions and intensities.
fn scanline(v: &[VertexTrace; 3], i: &[Vec3; 3], f: &Fragment, renderer: Vec3) -> Option<Scanline> {
    let w: Vec<[f64; 3]> = v.iter().map(|v| v.window).collect::<Option<_>>()?;
    let y = f.y as f64 + 0.5 + f.at.1 as f64;
    let x = f.x as f64 + 0.5 + f.at.0 as f64;
    let id = |k: usize| [i[k].x as f64, i[k].y as f64, i[k].z as f64];
    let mut hits: Vec<EdgePoint> = Vec::new();
    for (a, b) in [(0usize, 1usize), (1, 2), (2, 0)] {
        // The lecture's order: corner 1 the lower on the screen (larger y).
        let (a, b) = if w[a][1] < w[b][1] { (b, a) } else { (a, b) };
        let (y1, y2) = (w[a][1], w[b][1]);
        if y1 == y2 || y < y1.min(y2) || y > y1.max(y2) {
            continue;
        }
        let (t1, t2) = ((y - y2) / (y1 - y2), (y1 - y) / (y1 - y2));
        let (i1, i2) = (id(a), id(b));
        hits.push(EdgePoint {
            edge: [a, b],
            y1,
            y2,
            x: t1 * w[a][0] + t2 * w[b][0],
            i: [0, 1, 2].map(|c| t1 * i1[c] + t2 * i2[c]),
        });
    }
    hits.sort_by(|p, q| p.x.total_cmp(&q.x));
    let (a, b) = (hits.first()?.clone(), hits.last()?.clone());
    let span = b.x - a.x;
    let ip = if span > 0.0 {
        [0, 1, 2].map(|c| (b.x - x) / span * a.i[c] + (x - a.x) / span * b.i[c])
    } else {
        a.i
    };
    Some(Scanline {
        y,
        x,
        a,
        b,
        ip,
        renderer: a3(renderer),
    })
}

/// How `finish` combines the pieces for material `m`.
fn combine_rule(m: &Material, extras: Extras) -> String {
    let mut c = match (extras.diffuse_map, extras.specular_map) {
        (true, true) => "c = Tkd⊙D + Tks⊙S",
        (true, false) => "c = Tkd⊙D + S",
        (false, true) => "c = D + Tks⊙S",
        (false, false) => "c = D + S",
    }
    .to_string();
    if let (Some(r), true) = (&m.reflection, extras.reflective) {
        c.push_str(match r.combine {
            EnvCombine::Add => ", then c + ρ⊙E",
            EnvCombine::Mix => ", then (1 − ρ)⊙c + ρ⊙E",
            EnvCombine::Multiply => ", then c⊙((1 − ρ) + ρ⊙E)",
        });
    }
    c
}
