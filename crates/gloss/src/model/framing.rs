//! A camera that frames every object of a scene (conventions §1, "Framing"):
//! from a direction given as azimuth and elevation around the objects'
//! world bounds, at the distance where the nearest-to-the-edge vertex sits
//! at `fill` of the way from the frame's centre to its edge. What a model
//! shown alone gets (`gloss render model.obj`, its `--view` and `--orbit`).

use glam::Vec3;

use crate::math;

use super::{Camera, Projection, Scene};

/// How [`Scene::frame`] places its camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Framing {
    /// Degrees around the vertical axis from the front (+z): 90 looks from
    /// the right (+x), 180 from behind, −90 from the left.
    pub azimuth_deg: f32,
    /// Degrees above the horizontal: 90 looks straight down, −90 up.
    pub elevation_deg: f32,
    /// The share of the frame's half-width or half-height (whichever is
    /// reached first) that the farthest-out vertex reaches: 0.8 leaves a
    /// tenth of the frame free on each side. In (0, 1].
    pub fill: f32,
    /// The vertical field of view, degrees.
    pub fov_y_deg: f32,
}

impl Default for Framing {
    /// A three-quarter view: 35° to the right, 25° above, filling 80 %.
    fn default() -> Framing {
        Framing {
            azimuth_deg: 35.0,
            elevation_deg: 25.0,
            fill: 0.8,
            fov_y_deg: 40.0,
        }
    }
}

impl Framing {
    /// The named views, as (name, azimuth, elevation): the six axis views,
    /// and `iso`, the isometric direction (1, 1, 1) — 45° around, 35.26° up.
    pub const VIEWS: &'static [(&'static str, f32, f32)] = &[
        ("front", 0.0, 0.0),
        ("back", 180.0, 0.0),
        ("left", -90.0, 0.0),
        ("right", 90.0, 0.0),
        ("top", 0.0, 90.0),
        ("bottom", 0.0, -90.0),
        ("iso", 45.0, 35.264_39),
    ];

    /// The default framing seen from the named view, `None` for a name not
    /// in [`Framing::VIEWS`].
    pub fn view(name: &str) -> Option<Framing> {
        let &(_, azimuth_deg, elevation_deg) = Framing::VIEWS.iter().find(|v| v.0 == name)?;
        Some(Framing {
            azimuth_deg,
            elevation_deg,
            ..Framing::default()
        })
    }

    /// The unit direction from the target to the eye, and the camera's up:
    /// +y, except looking straight down (up −z: the front at the bottom of
    /// the picture) or straight up (up +z).
    pub fn direction(&self) -> (Vec3, Vec3) {
        let (az, el) = (
            self.azimuth_deg.to_radians(),
            self.elevation_deg.to_radians(),
        );
        let dir = Vec3::new(
            math::cos(el) * math::sin(az),
            math::sin(el),
            math::cos(el) * math::cos(az),
        );
        let up = if self.elevation_deg >= 89.99 {
            Vec3::new(-math::sin(az), 0.0, -math::cos(az))
        } else if self.elevation_deg <= -89.99 {
            Vec3::new(math::sin(az), 0.0, math::cos(az))
        } else {
            Vec3::Y
        };
        (dir, up)
    }
}

impl Scene {
    /// The objects' world-space bounds (finite vertices only), `None` when
    /// there is none.
    pub fn world_bounds(&self) -> Option<(Vec3, Vec3)> {
        let mut bounds: Option<(Vec3, Vec3)> = None;
        for w in self.world_points() {
            bounds = Some(match bounds {
                None => (w, w),
                Some((a, b)) => (a.min(w), b.max(w)),
            });
        }
        bounds
    }

    /// Every object's vertices in world space, the non-finite ones left out.
    fn world_points(&self) -> impl Iterator<Item = Vec3> + '_ {
        self.objects.iter().flat_map(|o| {
            o.mesh
                .positions
                .iter()
                .map(|p| o.world_from_object.transform_point3(*p))
                .filter(|w| w.is_finite())
        })
    }

    /// [`Scene::frame`] with the default three-quarter [`Framing`].
    pub fn framing_camera(&self, aspect: f32) -> Camera {
        self.frame(aspect, &Framing::default())
    }

    /// A perspective camera for a frame of `aspect` = width / height that
    /// looks at the middle of the objects' world bounds from `framing`'s
    /// direction, as close as it can be with every vertex within `fill` of
    /// the frame's half-width and half-height (conventions §1, "Framing").
    /// A scene with no vertex is framed as the cube [−1, 1]³.
    pub fn frame(&self, aspect: f32, framing: &Framing) -> Camera {
        let bounds = self.world_bounds();
        let (lo, hi) = bounds.unwrap_or((Vec3::splat(-1.0), Vec3::ONE));
        let centre = (lo + hi) * 0.5;
        let aspect = if aspect.is_finite() && aspect > 0.0 {
            aspect
        } else {
            1.0
        };
        let fov_y = if framing.fov_y_deg.is_finite() {
            framing.fov_y_deg.clamp(1.0, 170.0)
        } else {
            40.0
        };
        let fill = if framing.fill.is_finite() {
            framing.fill.clamp(0.01, 1.0)
        } else {
            0.8
        };
        let ty = math::tan(fov_y.to_radians() * 0.5) * fill;
        let tx = ty * aspect;
        let (dir, up) = framing.direction();
        let right = (-dir).cross(up).normalize();
        let cam_up = right.cross(-dir);
        // A vertex at (x, y) across the view and w towards the eye is inside
        // the filled part of the frame when |x| ≤ tx (d − w) and |y| ≤
        // ty (d − w): the nearest eye distance d is the largest of these.
        let (mut distance, mut w_max, mut w_min) = (0.0f32, f32::MIN, f32::MAX);
        let mut take = |p: Vec3| {
            let r = p - centre;
            let (x, y, w) = (r.dot(right), r.dot(cam_up), r.dot(dir));
            distance = distance.max(w + x.abs() / tx).max(w + y.abs() / ty);
            w_max = w_max.max(w);
            w_min = w_min.min(w);
        };
        match bounds {
            Some(_) => self.world_points().for_each(&mut take),
            None => (0..8).for_each(|k| {
                let c = |bit: usize, a: f32, b: f32| if k >> bit & 1 == 0 { a } else { b };
                take(Vec3::new(
                    c(0, lo.x, hi.x),
                    c(1, lo.y, hi.y),
                    c(2, lo.z, hi.z),
                ))
            }),
        }
        let size = (hi - lo).length().max(1e-3);
        if !distance.is_finite() || distance <= w_max {
            distance = w_max.max(0.0) + size;
        }
        let (near, far) = depth_range(distance - w_max, distance - w_min, size);
        Camera {
            eye: centre + dir * distance,
            target: centre,
            up,
            projection: Projection::Perspective { fov_y_deg: fov_y },
            near,
            far,
        }
    }

    /// Fits `camera`'s near and far planes to every vertex as seen from its
    /// eye along its view direction, by the rule of [`Scene::frame`] (for a
    /// camera moved after framing: `gloss render --eye`). Leaves them as
    /// they are when there is no vertex or every one is behind the eye.
    pub fn fit_depth(&self, camera: &mut Camera) {
        let Some((lo, hi)) = self.world_bounds() else {
            return;
        };
        let forward = (camera.target - camera.eye).normalize_or_zero();
        let (mut nearest, mut farthest) = (f32::MAX, f32::MIN);
        for p in self.world_points() {
            let d = (p - camera.eye).dot(forward);
            (nearest, farthest) = (nearest.min(d), farthest.max(d));
        }
        if farthest > 0.0 {
            (camera.near, camera.far) =
                depth_range(nearest, farthest, (hi - lo).length().max(1e-3));
        }
    }
}

/// Near and far planes for vertices between depths `nearest` and
/// `farthest` (along the view direction) of a scene `size` across: a 5 %
/// margin behind, 10 % in front, and near at least 10⁻⁵ of far (a vertex
/// at or behind the eye gets that bound).
fn depth_range(nearest: f32, farthest: f32, size: f32) -> (f32, f32) {
    let far = farthest * 1.05 + size * 1e-3;
    ((nearest * 0.9).max(far * 1e-5), far)
}
