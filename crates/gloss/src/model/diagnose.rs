//! What a scene or a frame of it will not show, told before or after a
//! render so that no picture is silently wrong (docs/scene-format.md,
//! "Errors"): objects with no triangles, objects the camera sees only
//! from the side their `cull` drops, and frames in which nothing was drawn.
//! The command line prints these as warnings and the Python package raises
//! them as `gloss.RenderWarning`; the renderer itself never looks at them.

use glam::Vec3;

use super::{AlphaMode, Cull, Projection, Scene};
use crate::framebuffer::{Framebuffer, Rgba8Image};

impl Scene {
    /// One warning per object whose mesh has no triangles (an empty OBJ,
    /// say: a file of NUL bytes loads as one): nothing of it can be drawn.
    pub fn empty_mesh_warnings(&self) -> Vec<String> {
        self.objects
            .iter()
            .filter(|o| o.mesh.triangles.is_empty())
            .map(|o| {
                format!(
                    "object '{}' has no triangles: nothing of it can be drawn (is its mesh file a model?)",
                    o.name
                )
            })
            .collect()
    }

    /// One warning per object whose every triangle in front of the camera
    /// faces the way its `cull` drops: a plane or a card seen from behind,
    /// a mesh wound the other way. Facing is judged in world space (the
    /// triangle's normal by its winding against the direction to the eye,
    /// or against the view direction of an orthographic camera), as the
    /// rasteriser judges it on screen for any triangle in front of the
    /// eye; triangles of zero area and wholly behind the near plane are
    /// left out.
    pub fn culled_object_warnings(&self) -> Vec<String> {
        let c = &self.camera;
        let forward = (c.target - c.eye).normalize_or_zero();
        let ortho = matches!(c.projection, Projection::Orthographic { .. });
        let mut out = Vec::new();
        for o in &self.objects {
            if o.cull == Cull::None {
                continue;
            }
            let m = o.world_from_object;
            let p = &o.mesh.positions;
            let (mut seen, mut kept) = (0usize, 0usize);
            for t in &o.mesh.triangles {
                let [a, b, cc] = t.map(|i| m.transform_point3(p[i as usize]));
                let in_front = [a, b, cc]
                    .iter()
                    .any(|&v| (v - c.eye).dot(forward) > c.near);
                let n = (b - a).cross(cc - a);
                if !in_front || n == Vec3::ZERO || !n.is_finite() {
                    continue;
                }
                let towards_eye = if ortho { -forward } else { c.eye - a };
                let front = n.dot(towards_eye) > 0.0;
                seen += 1;
                if front != (o.cull == Cull::Back) {
                    continue;
                }
                kept += 1;
            }
            if seen > 0 && kept == 0 {
                let (facing, word) = match o.cull {
                    Cull::Back => ("face away from it", "back"),
                    _ => ("face it", "front"),
                };
                out.push(format!(
                    "object '{}': all {seen} of its triangles in front of the camera {facing} and \
                     are culled (cull = \"{word}\"): nothing of it is drawn. Set cull = \"none\" \
                     (gloss render --cull none) to draw both sides, or look at it from the other side",
                    o.name
                ));
            }
        }
        out
    }

    /// A warning when `frame` (rendered from this scene) shows nothing but
    /// the background: no sample of any triangle passed the depth test
    /// (every depth is still the far value 1). `None` when something was
    /// drawn, or when blended objects (which write no depth) may have been.
    pub fn blank_frame_warning(&self, frame: &Framebuffer) -> Option<String> {
        self.blank_warning(frame.depth.iter().any(|&d| d < 1.0))
    }

    /// [`Scene::blank_frame_warning`] of a picture made by
    /// [`Renderer::render_rgba8`](crate::Renderer::render_rgba8), which
    /// keeps no depths but whether one was below 1 ([`Rgba8Image::drawn`]).
    pub fn blank_picture_warning(&self, picture: &Rgba8Image) -> Option<String> {
        self.blank_warning(picture.drawn())
    }

    /// The blank-frame warning, given whether any depth was below 1.
    fn blank_warning(&self, drawn: bool) -> Option<String> {
        if drawn {
            return None;
        }
        let blended = self.objects.iter().any(|o| {
            o.materials
                .iter()
                .any(|m| matches!(m.alpha_mode, AlphaMode::Blend))
        });
        if blended {
            return None;
        }
        let triangles: usize = self.objects.iter().map(|o| o.mesh.triangles.len()).sum();
        if triangles == 0 {
            return Some(
                "nothing was drawn: the scene has no triangles; the picture is the background alone"
                    .into(),
            );
        }
        let c = &self.camera;
        let mut w = format!(
            "nothing was drawn: all {triangles} triangle(s) were culled, behind the camera or outside \
             its near..far range ({} .. {}); the picture is the background alone. Check the camera \
             (eye, target, near, far) and each object's `cull`",
            c.near, c.far
        );
        if c.far / c.near > 1e6 {
            w.push_str(&format!(
                "; far / near = {:.0e} leaves f32 depth no precision (every depth rounds to the far \
                 plane): raise `near`",
                c.far / c.near
            ));
        }
        Some(w)
    }
}
