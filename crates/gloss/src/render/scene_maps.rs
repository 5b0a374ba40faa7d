//! Environment maps made from the scene itself (conventions §10): six 90°
//! views from the centre of an object, rendered by the same renderer.

use std::sync::atomic::Ordering;
use std::sync::Arc;

use glam::Vec3;

use crate::error::{Error, Result};
use crate::framebuffer::Framebuffer;
use crate::limits::MAX_SCENE_MAP_FACE;
use crate::model::{EnvSource, Object, Projection, Scene};
use crate::texture::env::Environment;

use super::{render_frame, Progress, Stage};

/// Environment maps made from the scene (conventions §10), one per object whose
/// materials reflect [`EnvSource::Scene`]: six 90° square views from the
/// centre of the object's bounds, without the object, into a cube map.
/// With `bounces` = b > 1 this repeats b times, each round's views seeing
/// the other objects' maps of the round before (the first round sees them
/// without reflections).
pub(super) fn scene_maps(
    scene: &Scene,
    four_wide: bool,
    progress: &Progress,
) -> Result<Vec<Option<Arc<Environment>>>> {
    let n = scene.objects.len();
    let wants: Vec<Option<u32>> = scene
        .objects
        .iter()
        .map(|o| {
            o.materials
                .iter()
                .find_map(|m| match m.reflection.as_ref()?.source {
                    EnvSource::Scene { face_size } => Some(face_size),
                    EnvSource::Map(_) => None,
                })
        })
        .collect();
    let mut maps: Vec<Option<Arc<Environment>>> = vec![None; n];
    if wants.iter().all(Option::is_none) {
        return Ok(maps);
    }
    for (o, w) in scene.objects.iter().zip(&wants) {
        if let Some(size) = *w {
            if size == 0 || size > MAX_SCENE_MAP_FACE {
                return Err(Error::Invalid {
                    what: "environment",
                    message: format!(
                        "object '{}': a scene-made environment map's face size must be 1 to {MAX_SCENE_MAP_FACE}, not {size}",
                        o.name
                    ),
                });
            }
        }
    }
    // Progress: six faces per map per round (the faces' own renders count
    // nothing: each has a fresh `Progress`).
    let rounds = scene.settings.bounces.max(1);
    let per_round = wants.iter().flatten().count() as u64 * 6;
    progress.rounds.store(rounds, Ordering::Relaxed);
    progress.round.store(1, Ordering::Relaxed);
    progress.enter(
        Stage::SceneMaps {
            round: 1,
            rounds,
            faces_done: 0,
            faces: 0,
        },
        rounds as u64 * per_round,
    );
    for round in 1..=rounds {
        progress.round.store(round, Ordering::Relaxed);
        let mut next: Vec<Option<Arc<Environment>>> = vec![None; n];
        for (i, want) in wants.iter().enumerate() {
            let Some(size) = *want else { continue };
            // The scene without object i; the others reflect last round's maps.
            let objects: Vec<Object> = scene
                .objects
                .iter()
                .enumerate()
                .filter(|&(j, _)| j != i)
                .map(|(j, o)| {
                    let mut o = o.clone();
                    for m in &mut o.materials {
                        if let Some(r) = &mut m.reflection {
                            if let EnvSource::Scene { .. } = r.source {
                                match &maps[j] {
                                    Some(e) => r.source = EnvSource::Map(e.clone()),
                                    None => m.reflection = None,
                                }
                            }
                        }
                    }
                    o
                })
                .collect();
            let o = &scene.objects[i];
            let (lo, hi) = o.mesh.bounds().unwrap_or((Vec3::ZERO, Vec3::ZERO));
            let centre = o.world_from_object.transform_point3((lo + hi) * 0.5);
            let sub = Scene {
                settings: crate::model::RenderSettings {
                    width: size,
                    height: size,
                    bounces: 1,
                    ..scene.settings.clone()
                },
                camera: scene.camera,
                lights: scene.lights.clone(),
                objects,
            };
            next[i] = Some(Arc::new(Environment::Cube(cube_of(
                &sub, centre, four_wide, progress,
            )?)));
        }
        maps = next;
    }
    Ok(maps)
}

/// The six faces of a cube map seen from `centre` in `scene` (its camera's
/// near and far planes, its size as the face size), in OpenGL order and
/// orientation.
#[cfg(any(test, feature = "testing"))]
pub fn render_cube(scene: &Scene, centre: Vec3) -> Result<crate::texture::env::CubeMap> {
    cube_of(scene, centre, true, &Progress::default())
}

/// [`render_cube`] with the four-pixel paths on or off, stopping between
/// faces once `progress` (the frame's) is cancelled.
pub(super) fn cube_of(
    scene: &Scene,
    centre: Vec3,
    four_wide: bool,
    progress: &Progress,
) -> Result<crate::texture::env::CubeMap> {
    use crate::texture::env::{face_direction, CubeMap};
    let size = scene.settings.width;
    let mut faces = Vec::with_capacity(6);
    for f in 0..6 {
        // A cancelled frame stops between faces (each renders on its own).
        progress.check()?;
        // A face looks at its centre; texel columns run along ∂dir/∂sc and
        // rows down along ∂dir/∂tc. A right-handed camera with up = −∂dir/∂tc
        // sees the face mirrored left to right (the GL cube-map frame is
        // left-handed), so the columns are flipped after rendering.
        let forward = face_direction(f, 0.0, 0.0).as_vec3();
        let down = (face_direction(f, 0.0, 1.0) - face_direction(f, 0.0, 0.0)).as_vec3();
        let mut sub = scene.clone();
        sub.camera = crate::model::Camera {
            eye: centre,
            target: centre + forward,
            up: -down,
            projection: Projection::Perspective { fov_y_deg: 90.0 },
            near: (scene.camera.near * 0.1).max(1e-5),
            far: scene.camera.far,
        };
        let mut fb = Framebuffer::new(size, size, scene.settings.background)?;
        render_frame(&sub, &mut fb, &Progress::default(), four_wide)?;
        progress.step();
        let n = size as usize;
        let mut data = Vec::with_capacity(n * n * 4);
        for j in 0..n {
            for i in 0..n {
                let [r, g, b, _] = fb.color[j * n + (n - 1 - i)];
                data.extend_from_slice(&[r, g, b, 1.0]);
            }
        }
        faces.push(crate::texture::Texture::from_rgba_f32(size, size, &data)?);
    }
    CubeMap::new(faces.try_into().expect("six faces"))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two mirrors, three bounces, one light casting shadows.
    const MIRRORS: &str = r#"
[render]
width = 32
height = 24
bounces = 3
[[lights]]
type = "directional"
direction = [-1, -1, -1]
shadows = true
[[lights]]
type = "ambient"
[[objects]]
mesh = { shape = "uv_sphere" }
transform = { translate = [-1.2, 0, 0] }
reflection = { environment = "scene", face_size = 4 }
[[objects]]
mesh = { shape = "uv_sphere" }
transform = { translate = [1.2, 0, 0] }
reflection = { environment = "scene", face_size = 4 }
[[objects]]
mesh = { shape = "cube" }
"#;

    fn mirrors() -> Scene {
        let path = std::path::Path::new("mirrors.toml");
        crate::scene_file::from_str(MIRRORS, crate::scene_file::Format::Toml, path)
            .unwrap()
            .scene
    }

    #[test]
    fn scene_maps_count_every_face_of_every_round() {
        let progress = Progress::default();
        let maps = scene_maps(&mirrors(), true, &progress).unwrap();
        assert_eq!(maps.iter().flatten().count(), 2);
        assert_eq!(
            progress.stage(),
            Stage::SceneMaps {
                round: 3,
                rounds: 3,
                faces_done: 36,
                faces: 36
            }
        );
        assert_eq!(
            progress.stage().describe(),
            "rendering the reflections made from the scene (bounce 3 of 3)"
        );
        assert_eq!(progress.units(), Some((36, 36, "cube faces")));
    }

    #[test]
    fn shadow_maps_count_the_lights_that_cast() {
        let progress = Progress::default();
        let maps = super::super::shadows::shadow_maps(&mirrors(), &progress).unwrap();
        assert_eq!(maps.iter().flatten().count(), 1);
        assert_eq!(progress.stage(), Stage::ShadowMaps { done: 1, total: 1 });
        assert_eq!(progress.units(), Some((1, 1, "lights")));
        // A frame runs them all and ends in its tiles, counted anew.
        let frame = super::super::Renderer::new(1)
            .unwrap()
            .render_with_progress(&mirrors(), &progress)
            .unwrap();
        assert_eq!(progress.stage(), Stage::Tiles);
        let (done, total) = progress.get();
        assert_eq!(
            (done, total),
            (total, super::super::Tiles::new(32, 24).count() as u64)
        );
        assert_eq!(frame.width(), 32);
        // Watching a second frame, it starts anew: no tiles are counted
        // before that frame's own (a cancelled frame stops at its start).
        progress.cancel();
        let second = super::super::Renderer::new(1).unwrap();
        assert!(second.render_with_progress(&mirrors(), &progress).is_err());
        assert_eq!(
            (progress.stage(), progress.get()),
            (Stage::Starting, (0, 0))
        );
    }
}
