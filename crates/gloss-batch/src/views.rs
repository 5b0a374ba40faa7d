//! A job's camera set (docs/batch.md, "Views"): the scene's own camera, a
//! turntable, a list of eyes, or random views on a sphere from a seed. A
//! view is placed by the library's framing (`Scene::frame`, conventions §1
//! "Framing") exactly as `gloss render --orbit AZ,EL --fit F --fov D` or
//! `--eye X,Y,Z --target T` places it, so a batch frame and the command's
//! picture are the same bytes.

use glam::Vec3;
use gloss::{Camera, Framing, Projection, Scene};
use serde::{Deserialize, Serialize};

/// How far from the target a framed view's eye is.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Distance {
    /// As close as it can be with the model within `fit` of the frame.
    Fit,
    /// This many scene units from the framing's target.
    Units(f32),
}

/// The views of every input of a job.
#[derive(Clone, Debug, PartialEq)]
pub enum ViewSet {
    /// One view: the scene's own camera (a model alone: its default framing).
    Own,
    /// `frames` views around the vertical axis, frame k at azimuth
    /// `start + 360° k / frames`, all at `elevation`.
    Turntable {
        /// How many views.
        frames: u32,
        /// Degrees above the horizontal.
        elevation_deg: f32,
        /// The azimuth of view 0, degrees from the front (+z) towards +x.
        start_deg: f32,
        /// Their distance.
        distance: Distance,
    },
    /// One view from each eye, looking at `target` (the scene's own
    /// camera's target when `None`).
    Eyes {
        /// The eyes, world space.
        eyes: Vec<Vec3>,
        /// The point looked at.
        target: Option<Vec3>,
    },
    /// `count` directions uniform on the sphere's band between two
    /// elevations, drawn from `seed` (docs/batch.md gives the generator).
    Random {
        /// How many views.
        count: u32,
        /// The generator's seed.
        seed: u64,
        /// Lowest and highest elevation, degrees.
        elevation_deg: (f32, f32),
        /// Their distance.
        distance: Distance,
    },
}

/// One view, before it meets a scene.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum View {
    /// The scene's own camera.
    Own,
    /// Framed from a direction.
    Orbit {
        /// Degrees around from the front (+z) towards +x.
        azimuth_deg: f32,
        /// Degrees above the horizontal.
        elevation_deg: f32,
        /// How far.
        distance: Distance,
    },
    /// From an eye point.
    Eye {
        /// The eye, world space.
        eye: Vec3,
        /// The point looked at; `None`: the scene camera's.
        target: Option<Vec3>,
    },
}

impl ViewSet {
    /// How many views.
    pub fn len(&self) -> usize {
        match self {
            ViewSet::Own => 1,
            ViewSet::Turntable { frames, .. } => *frames as usize,
            ViewSet::Eyes { eyes, .. } => eyes.len(),
            ViewSet::Random { count, .. } => *count as usize,
        }
    }

    /// Whether there is no view (never, for a checked job).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Every view, in order.
    pub fn views(&self) -> Vec<View> {
        match self {
            ViewSet::Own => vec![View::Own],
            ViewSet::Turntable {
                frames,
                elevation_deg,
                start_deg,
                distance,
            } => (0..*frames)
                .map(|k| View::Orbit {
                    azimuth_deg: turntable_azimuth(*start_deg, k, *frames),
                    elevation_deg: *elevation_deg,
                    distance: *distance,
                })
                .collect(),
            ViewSet::Eyes { eyes, target } => eyes
                .iter()
                .map(|&eye| View::Eye {
                    eye,
                    target: *target,
                })
                .collect(),
            ViewSet::Random {
                count,
                seed,
                elevation_deg: (lo, hi),
                distance,
            } => {
                let mut rng = SplitMix64(*seed);
                let (s_lo, s_hi) = (
                    f64::from(*lo).to_radians().sin(),
                    f64::from(*hi).to_radians().sin(),
                );
                (0..*count)
                    .map(|_| {
                        let (u, v) = (rng.unit(), rng.unit());
                        // Uniform in area: sin(elevation) uniform over the band.
                        let el = (s_lo + (s_hi - s_lo) * u)
                            .clamp(-1.0, 1.0)
                            .asin()
                            .to_degrees();
                        View::Orbit {
                            azimuth_deg: (360.0 * v - 180.0) as f32,
                            elevation_deg: el as f32,
                            distance: *distance,
                        }
                    })
                    .collect()
            }
        }
    }
}

/// Turntable view k of n from `start`: `start + 360 k / n` degrees,
/// computed in f64 and rounded once.
fn turntable_azimuth(start: f32, k: u32, n: u32) -> f32 {
    (f64::from(start) + 360.0 * f64::from(k) / f64::from(n)) as f32
}

/// SplitMix64 (Steele, Lea and Flood 2014): the seed's stream of random
/// views, fixed by its definition (docs/batch.md) so any language can
/// repeat it.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A number in [0, 1): the top 53 bits over 2⁵³.
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Points `scene`'s camera for `view`, a frame of the scene's size, with
/// `fov` and `fit` for framed views; what `gloss render`'s camera flags do
/// (`--orbit`, `--fit`, `--fov`; `--eye`, `--target`).
pub fn place(scene: &mut Scene, view: &View, fov: f32, fit: f32) {
    let aspect = scene.settings.width as f32 / scene.settings.height.max(1) as f32;
    match *view {
        View::Own => {}
        View::Orbit {
            azimuth_deg,
            elevation_deg,
            distance,
        } => {
            let framing = Framing {
                azimuth_deg,
                elevation_deg,
                fill: fit,
                fov_y_deg: fov,
            };
            scene.camera = scene.frame(aspect, &framing);
            if let Distance::Units(d) = distance {
                let c = &mut scene.camera;
                let dir = (c.eye - c.target).normalize_or_zero();
                c.eye = c.target + dir * d;
                refit(scene);
            }
        }
        View::Eye { eye, target } => {
            scene.camera.eye = eye;
            if let Some(t) = target {
                scene.camera.target = t;
            }
            refit(scene);
        }
    }
}

/// The near and far planes fitted to the objects from the camera's new eye.
fn refit(scene: &mut Scene) {
    let mut camera: Camera = scene.camera;
    scene.fit_depth(&mut camera);
    scene.camera = camera;
}

/// The camera's vertical field of view in degrees (`None`: orthographic).
pub fn fov_of(camera: &Camera) -> Option<f32> {
    match camera.projection {
        Projection::Perspective { fov_y_deg } => Some(fov_y_deg),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix64_gives_its_published_stream() {
        // The first outputs for seed 1234567 (the reference C code's test values).
        let mut r = SplitMix64(1234567);
        let got: Vec<u64> = (0..3).map(|_| r.next()).collect();
        assert_eq!(
            got,
            [
                6457827717110365317,
                3203168211198807973,
                9817491932198370423
            ]
        );
    }

    #[test]
    fn turntable_views_go_round_evenly() {
        let set = ViewSet::Turntable {
            frames: 4,
            elevation_deg: 20.0,
            start_deg: 10.0,
            distance: Distance::Fit,
        };
        let az: Vec<f32> = set
            .views()
            .iter()
            .map(|v| match v {
                View::Orbit { azimuth_deg, .. } => *azimuth_deg,
                _ => panic!(),
            })
            .collect();
        assert_eq!(az, [10.0, 100.0, 190.0, 280.0]);
    }

    #[test]
    fn random_views_stay_in_their_band_and_repeat_by_seed() {
        let set = |seed| ViewSet::Random {
            count: 200,
            seed,
            elevation_deg: (10.0, 60.0),
            distance: Distance::Fit,
        };
        let a = set(7).views();
        assert_eq!(a, set(7).views());
        assert_ne!(a, set(8).views());
        let mut upper = 0;
        for v in &a {
            let View::Orbit {
                azimuth_deg,
                elevation_deg,
                ..
            } = *v
            else {
                panic!()
            };
            assert!((10.0..=60.0).contains(&elevation_deg), "{elevation_deg}");
            assert!((-180.0..180.0).contains(&azimuth_deg));
            upper += usize::from(elevation_deg > 37.0);
        }
        // Uniform in area: sin 37° is about halfway between sin 10° and sin 60°.
        assert!((70..130).contains(&upper), "{upper} of 200 above 37°");
    }
}
