//! Shadow maps drawn from the scene (conventions §4, "Shadows"): for each
//! light with `shadow` set, the depth of every object seen from the light —
//! one orthographic view fitted across the light (directional) or six 90°
//! faces around it (point, spot) — by the same setup and depth test as a
//! frame's, so coverage follows the top-left rule on snapped vertices.
//!
//! Both faces of every triangle are drawn (no culling), and the depth kept
//! per texel is the nearest (a minimum: the same bytes in any order, on any
//! number of threads).

use std::sync::Arc;

use glam::Vec3;

use super::alpha::MaskTest;
use super::prepare::blended;
use super::{Progress, Stage};

use crate::error::{Error, Result};
use crate::exec;
use crate::limits::{MAX_SHADOW_CUBE_FACE, MAX_SHADOW_SIDE};
use crate::model::{AlphaMode, Cull, Interpolation, Light, Scene, Shadow};
use crate::raster::{
    self, Chunk, Sample, SetupMode, Tiles, Viewport, CHUNK_TRIS, NO_TRIANGLE, TILE,
};
use crate::shade::shadow::{view_from_world, ShadowMap, ShadowView, ViewKind, CUBE_FACES};
use crate::shade::Viewer;

/// `maps[i]`: the shadow map of `scene.lights[i]`, or `None` (no shadows, or
/// nothing in the scene to cast them).
/// `progress` counts the lights done and stops between lights once cancelled.
pub(super) fn shadow_maps(
    scene: &Scene,
    progress: &Progress,
) -> Result<Vec<Option<Arc<ShadowMap>>>> {
    let mut maps = Vec::with_capacity(scene.lights.len());
    let bounds = world_bounds(scene);
    let casting = scene
        .lights
        .iter()
        .filter(|l| {
            matches!(
                l,
                Light::Directional {
                    shadow: Some(_),
                    ..
                } | Light::Point {
                    shadow: Some(_),
                    ..
                } | Light::Spot {
                    shadow: Some(_),
                    ..
                }
            )
        })
        .count();
    if casting > 0 {
        progress.enter(Stage::ShadowMaps { done: 0, total: 0 }, casting as u64);
    }
    for light in &scene.lights {
        progress.check()?;
        let (s, from) = match *light {
            Light::Directional {
                direction,
                shadow: Some(s),
                ..
            } => (s, Caster::Along(direction)),
            Light::Point {
                position,
                shadow: Some(s),
                ..
            }
            | Light::Spot {
                position,
                shadow: Some(s),
                ..
            } => (s, Caster::From(position)),
            _ => {
                maps.push(None);
                continue;
            }
        };
        check(&s, matches!(from, Caster::From(_)))?;
        let map = bounds.and_then(|b| match from {
            Caster::Along(direction) => directional(scene, direction, s, b),
            Caster::From(position) => cube(scene, position, s, b),
        });
        maps.push(map.map(Arc::new));
        progress.step();
    }
    Ok(maps)
}

/// Where a shadowing light's rays come from.
enum Caster {
    /// Parallel, along a directional light's direction.
    Along(Vec3),
    /// From a point or spot light's position.
    From(Vec3),
}

/// The settings a map can be made with (the scene file checks the same,
/// with the key's line; this is for scenes made through the API).
fn check(s: &Shadow, cube: bool) -> Result<()> {
    let bad = |message: String| {
        Err(Error::Invalid {
            what: "shadow",
            message,
        })
    };
    let max = if cube {
        MAX_SHADOW_CUBE_FACE
    } else {
        MAX_SHADOW_SIDE
    };
    let r = s.resolution_or_default(cube);
    if r > max {
        return bad(format!("resolution {r}: at most {max}"));
    }
    if s.kernel == 0 || s.kernel % 2 == 0 || s.kernel > Shadow::MAX_KERNEL {
        return bad(format!(
            "kernel {}: must be odd, 1 to {}",
            s.kernel,
            Shadow::MAX_KERNEL
        ));
    }
    if !(s.bias >= 0.0 && s.bias.is_finite() && s.slope_bias >= 0.0 && s.slope_bias.is_finite()) {
        return bad(format!(
            "bias {} and slope bias {}: must be finite and ≥ 0",
            s.bias, s.slope_bias
        ));
    }
    if let Some((lo, hi)) = s.bounds {
        if !(lo.is_finite() && hi.is_finite() && lo.cmple(hi).all()) {
            return bad(format!("box {lo} to {hi}: min must be ≤ max, finite"));
        }
    }
    Ok(())
}

/// The world box around every object (their meshes' bounds, transformed).
fn world_bounds(scene: &Scene) -> Option<(Vec3, Vec3)> {
    let mut out: Option<(Vec3, Vec3)> = None;
    for o in &scene.objects {
        let Some((lo, hi)) = o.mesh.bounds() else {
            continue;
        };
        for c in corners(lo, hi) {
            let w = o.world_from_object.transform_point3(c);
            if !w.is_finite() {
                continue;
            }
            out = Some(match out {
                Some((a, b)) => (a.min(w), b.max(w)),
                None => (w, w),
            });
        }
    }
    out
}

fn corners(lo: Vec3, hi: Vec3) -> [Vec3; 8] {
    std::array::from_fn(|k| {
        Vec3::new(
            if k & 1 == 0 { lo.x } else { hi.x },
            if k & 2 == 0 { lo.y } else { hi.y },
            if k & 4 == 0 { lo.z } else { hi.z },
        )
    })
}

/// A directional light's map: an orthographic square across the light
/// around the box (`s.bounds` or the scene's), deep enough for the whole
/// scene, so that everything between the light and the box casts.
fn directional(
    scene: &Scene,
    direction: Vec3,
    s: Shadow,
    scene_box: (Vec3, Vec3),
) -> Option<ShadowMap> {
    let forward = direction.normalize_or_zero();
    if forward == Vec3::ZERO {
        return None;
    }
    let helper = if forward.y.abs() < 0.9 {
        Vec3::Y
    } else {
        Vec3::Z
    };
    let right = forward.cross(helper).normalize();
    let up = right.cross(forward);
    let axes = view_from_world(Vec3::ZERO, right, up, forward);
    let extent = |(lo, hi): (Vec3, Vec3)| {
        let mut a = Vec3::splat(f32::INFINITY);
        let mut b = Vec3::splat(f32::NEG_INFINITY);
        for c in corners(lo, hi) {
            let v = axes.transform_point3(c);
            a = a.min(v);
            b = b.max(v);
        }
        (a, b)
    };
    let (slo, shi) = extent(scene_box);
    let (blo, bhi) = extent(s.bounds.unwrap_or(scene_box));
    let centre = (blo + bhi) * 0.5;
    let size = (shi - slo).max_element().max(1e-6);
    // A margin of 1% of the scene, so that its outermost points stay off the map's edge.
    let half = ((bhi - blo).x.max((bhi - blo).y) * 0.5).max(1e-6) * 1.01;
    let (near, far) = (slo.z - 0.01 * size, shi.z + 0.01 * size);
    let eye = right * centre.x + up * centre.y;
    let mut view = ShadowView::new(
        view_from_world(eye, right, up, forward),
        ViewKind::Orthographic { half },
        near,
        far,
        s.resolution_or_default(false),
    );
    draw(scene, &mut view, Viewer::Towards(-forward));
    Some(ShadowMap {
        views: vec![view],
        centre: None,
        settings: s,
    })
}

/// A point or spot light's map: six 90° faces around `position`, from a
/// thousandth of the farthest corner of the scene's box to just past it.
fn cube(scene: &Scene, position: Vec3, s: Shadow, (lo, hi): (Vec3, Vec3)) -> Option<ShadowMap> {
    let reach = corners(lo, hi)
        .iter()
        .map(|c| (*c - position).length())
        .fold(0.0f32, f32::max);
    if !(reach > 0.0 && reach.is_finite()) {
        return None;
    }
    let size = s.resolution_or_default(true);
    let views = exec::map(&CUBE_FACES, |&(forward, right, up)| {
        let mut view = ShadowView::new(
            view_from_world(position, right, up, forward),
            ViewKind::Face,
            reach * 1e-3,
            reach * 1.01,
            size,
        );
        draw(scene, &mut view, Viewer::At(position));
        view
    });
    Some(ShadowMap {
        views,
        centre: Some(position),
        settings: s,
    })
}

/// Draws every object's triangles into `view`: setup in fixed chunks, then
/// per tile the nearest window depth, turned into view depth. Alpha masks
/// cut their casters out as in the frame (`viewer`: the light, for
/// two-part mappings); blended (translucent) surfaces cast nothing.
fn draw(scene: &Scene, view: &mut ShadowView, viewer: Viewer) {
    let size = view.size;
    let clip_from_world = view.clip_from_view() * view.view_from_world;
    let vp = Viewport::new(size, size);
    let tiles = Tiles::new(size, size);
    // Perspective-correct barycentrics, for the texture coordinates of masks.
    let mode = SetupMode {
        cull: Cull::None,
        interpolation: Interpolation::Perspective,
    };
    let mut work: Vec<(usize, usize, usize)> = Vec::new();
    for (oi, o) in scene.objects.iter().enumerate() {
        let n = o.mesh.triangles.len();
        for start in (0..n).step_by(CHUNK_TRIS) {
            work.push((oi, start, (start + CHUNK_TRIS).min(n)));
        }
    }
    let chunks: Vec<Chunk> = exec::map(&work, |&(oi, start, end)| {
        let o = &scene.objects[oi];
        let m = clip_from_world * o.world_from_object;
        let pos = &o.mesh.positions;
        let mut out = Vec::new();
        for t in start..end {
            let clip = o.mesh.triangles[t].map(|v| m * pos[v as usize].extend(1.0));
            raster::setup_triangle(&vp, mode, clip, oi as u32, t as u32, &mut |r| out.push(r));
        }
        Chunk::bin(out, &tiles)
    });
    // Per object with a masked or blended material: the light in its space.
    let masks: Vec<Option<Viewer>> = scene
        .objects
        .iter()
        .map(|o| {
            let masked = o
                .materials
                .iter()
                .any(|m| m.alpha_mode != AlphaMode::Opaque);
            masked.then(|| viewer.transformed(o.world_from_object.inverse()))
        })
        .collect();
    let area = (TILE * TILE) as usize + raster::TILE_SLACK;
    // Per tile, the view depths of its texels, or None where no triangle
    // reaches it; a row of tiles at a time, so that no more than a row's
    // texels are held twice.
    let (kind, near, far, size) = (view.kind, view.near, view.far, view.size);
    let tile_depths = |t: usize| {
        if chunks.iter().all(|c| c.in_tile(t).is_empty()) {
            return None;
        }
        let (x0, y0, x1, y1) = tiles.rect(t);
        let mut depth = vec![1.0f32; area];
        let mut ids = vec![NO_TRIANGLE; area];
        let rect = (x0 as i32, y0 as i32, x1 as i32, y1 as i32);
        for (c, chunk) in chunks.iter().enumerate() {
            for &l in chunk.in_tile(t) {
                let tri = &chunk.tris[l as usize];
                let id = raster::vis_id(c, l);
                let o = &scene.objects[tri.object as usize];
                let t = tri.triangle as usize;
                let Some(eye) = masks[tri.object as usize] else {
                    raster::depth_test(tri, rect, &mut depth, &mut ids, id);
                    continue;
                };
                if blended(o, &o.mesh, t) {
                    continue; // translucent surfaces cast no shadow
                }
                let mask = MaskTest::of(o, &o.mesh, t, eye);
                match mask {
                    Some(m) => raster::depth_test_where(
                        tri,
                        rect,
                        Sample::CENTRE,
                        &mut depth,
                        &mut ids,
                        id,
                        |x, y| m.keeps(tri, x, y, Sample::CENTRE),
                    ),
                    None => raster::depth_test(tri, rect, &mut depth, &mut ids, id),
                }
            }
        }
        let mut out = Vec::with_capacity(((x1 - x0) * (y1 - y0)) as usize);
        for y in 0..y1 - y0 {
            for x in 0..x1 - x0 {
                let i = (y * TILE + x) as usize;
                out.push(if ids[i] == NO_TRIANGLE {
                    f32::INFINITY
                } else {
                    ShadowView::depth_at(kind, near, far, depth[i])
                });
            }
        }
        Some(out)
    };
    let cols = tiles.cols as usize;
    for row in 0..tiles.rows as usize {
        let done: Vec<Option<Vec<f32>>> = exec::map_range(cols, |c| tile_depths(row * cols + c));
        for (c, texels) in done.iter().enumerate() {
            write_tile(
                &tiles,
                row * cols + c,
                texels.as_deref(),
                size,
                &mut view.depth,
            );
        }
    }
}

/// Copies one tile's texels (if drawn) into the map's rows.
fn write_tile(tiles: &Tiles, t: usize, texels: Option<&[f32]>, size: u32, depth: &mut [f32]) {
    let Some(texels) = texels else { return };
    let (x0, y0, x1, _) = tiles.rect(t);
    let w = (x1 - x0) as usize;
    for (row, line) in texels.chunks(w).enumerate() {
        let start = (y0 as usize + row) * size as usize + x0 as usize;
        depth[start..start + w].copy_from_slice(line);
    }
}
