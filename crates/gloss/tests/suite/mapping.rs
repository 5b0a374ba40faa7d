//! Two-part mapping (issue 3, item 4; conventions §7): analytic answers for every
//! S-map, the O-map identities the issue names (a concentric sphere by
//! centroid and surface normal, a plane-mapped square, the open cylinder's
//! top, the reflected ray against the eye), the frame fit, the u seam and
//! the box blend, and all 16 S × O pairs on a cube and a sphere.

use glam::{Vec2, Vec3};
use gloss::testing::mapping::{
    box_weights, cube_face_uv, environment_uv, wrap_du, Frame, MapHit, OMapping, Surface, TwoPart,
};
use gloss::Shape;

const SURFACES: [Surface; 4] = [
    Surface::Plane,
    Surface::Cylinder,
    Surface::Sphere,
    Surface::Box,
];
const OMAPS: [OMapping; 4] = [
    OMapping::Normal,
    OMapping::Centroid,
    OMapping::SurfaceNormal,
    OMapping::Reflection,
];

/// A small deterministic generator (xorshift), uniform in [0, 1).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    /// A uniform direction on the unit sphere.
    fn direction(&mut self) -> Vec3 {
        let z = 2.0 * self.next() - 1.0;
        let phi = std::f64::consts::TAU * self.next();
        let s = (1.0 - z * z).sqrt();
        Vec3::new((s * phi.cos()) as f32, (s * phi.sin()) as f32, z as f32)
    }
}

fn frame(centre: Vec3, size: Vec3) -> Frame {
    Frame::new(centre, Vec3::X, Vec3::Y, Vec3::Z, size).expect("valid frame")
}

fn two_part(surface: Surface, via: OMapping, frame: Frame) -> TwoPart {
    TwoPart {
        surface,
        via,
        frame,
        box_blend: 0.0,
    }
}

fn assert_uv(got: Vec2, want: Vec2, tol: f32, what: &str) {
    assert!(
        (got - want).abs().max_element() <= tol,
        "{what}: uv {got} != {want} (tolerance {tol})"
    );
}

fn hit(m: &TwoPart, p: Vec3, n: Vec3) -> MapHit {
    m.map(p, n, Vec3::ZERO, Vec3::new(0.0, 0.0, 10.0))
        .unwrap_or_else(|| panic!("{:?} via {:?} misses at {p}", m.surface, m.via))
}

/// The tests sit in `mapping` so that `cargo test -p gloss --lib mapping
/// --test mapping` selects them by name.
mod mapping {
    use super::*;

    #[test]
    fn concentric_sphere_same_uv_by_centroid_and_surface_normal() {
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        for centre in [Vec3::ZERO, Vec3::new(2.0, -1.0, 3.0)] {
            // The default frame of the sphere's bounding box: concentric, r = √3.
            let m = TwoPart::fit(
                Surface::Sphere,
                OMapping::Centroid,
                centre - Vec3::ONE,
                centre + Vec3::ONE,
            )
            .unwrap();
            assert!((m.frame.centre() - centre).length() < 1e-6);
            assert!((m.frame.size().x - 3f32.sqrt()).abs() < 1e-6);
            let by_normal = TwoPart {
                via: OMapping::SurfaceNormal,
                ..m
            };
            for _ in 0..1000 {
                let d = rng.direction();
                let p = centre + d;
                let a = m.map(p, d, centre, Vec3::ZERO).expect("centroid ray hits");
                let b = by_normal
                    .map(p, d, centre, Vec3::ZERO)
                    .expect("projection hits");
                assert_uv(a.uv, b.uv, 1e-5, "centroid vs surface normal");
                // Both are the sphere S-map of the direction.
                let u = 0.5 + (d.x as f64).atan2(d.z as f64) / std::f64::consts::TAU;
                let v = 0.5 + (d.y as f64).asin() / std::f64::consts::PI;
                assert_uv(a.uv, Vec2::new(u as f32, v as f32), 1e-5, "sphere S-map");
                assert!((a.q - (centre + d * 3f32.sqrt())).length() < 1e-5);
            }
        }
    }

    #[test]
    fn plane_mapped_square_equals_its_own_uv() {
        // A tilted frame: z = (0, 0.6, 0.8), x = (1, 0, 0), y = z × x.
        let z = Vec3::new(0.0, 0.6, 0.8);
        let x = Vec3::X;
        let y = z.cross(x);
        let (w, h) = (2.0, 3.0);
        let f = Frame::new(Vec3::new(0.3, -0.2, 1.0), x, y, z, Vec3::new(w, h, 1.0)).unwrap();
        let c = f.centre();
        let [x, y, z] = f.axes();
        for via in [OMapping::Normal, OMapping::SurfaceNormal] {
            let m = two_part(Surface::Plane, via, f);
            for i in 0..=10 {
                for j in 0..=10 {
                    let (s, t) = (i as f32 / 10.0, j as f32 / 10.0);
                    // The square's own parameterisation: uv = (s, t).
                    let p = c + (s - 0.5) * w * x + (t - 0.5) * h * y;
                    for n in [z, -z] {
                        let got = m.map(p, n, c, c + 5.0 * z).expect("square on the plane");
                        assert_uv(got.uv, Vec2::new(s, t), 1e-6, "plane-mapped square");
                        assert!((got.q - p).length() < 1e-5);
                        assert_eq!(got.face, None);
                    }
                }
            }
        }
        // A point off the plane projects orthogonally (O-map 3) ...
        let m = two_part(Surface::Plane, OMapping::SurfaceNormal, f);
        let p = c + 0.5 * x - 0.75 * y - 4.0 * z;
        assert_uv(
            m.map(p, y, c, c).unwrap().uv,
            Vec2::new(0.5 + 0.5 / w, 0.5 - 0.75 / h),
            1e-6,
            "projection",
        );
        // ... and a normal parallel to the plane never meets it (O-map 1).
        let m = two_part(Surface::Plane, OMapping::Normal, f);
        assert_eq!(m.map(p, x, c, c), None);
        assert_eq!(m.map(p, -z, c, c), None, "plane behind the normal");
    }

    #[test]
    fn plane_mapping_of_the_built_in_plane_equals_its_mesh_uvs() {
        // The built-in plane lies in xz with normal +y, u along +x and v
        // along −z: the frame x = X, y = −Z, z = Y (right-handed) of its size.
        let size = 3.0;
        let mesh = Shape::Plane {
            size,
            subdivisions: 6,
        }
        .mesh();
        assert_eq!(mesh.uvs.len(), mesh.positions.len());
        assert_eq!(mesh.normals.len(), mesh.positions.len());
        let f = Frame::new(
            Vec3::ZERO,
            Vec3::X,
            Vec3::NEG_Z,
            Vec3::Y,
            Vec3::new(size, size, 1.0),
        )
        .unwrap();
        for via in [OMapping::Normal, OMapping::SurfaceNormal] {
            let m = two_part(Surface::Plane, via, f);
            for ((&p, &n), &uv) in mesh.positions.iter().zip(&mesh.normals).zip(&mesh.uvs) {
                let got = m.map(p, n, Vec3::ZERO, Vec3::Y).expect("on the plane");
                assert_uv(got.uv, uv, 1e-6, "built-in plane");
            }
        }
    }

    #[test]
    fn open_cylinder_top_misses_by_normal_and_centroid() {
        let (lo, hi) = (Vec3::splat(-1.0), Vec3::splat(1.0));
        let centroid = Vec3::ZERO;
        for p in [
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(0.1, 1.0, -0.2),
            Vec3::new(-0.3, 0.9, 0.25),
        ] {
            for via in [OMapping::Normal, OMapping::Centroid] {
                let m = TwoPart::fit(Surface::Cylinder, via, lo, hi).unwrap();
                assert_eq!(
                    m.map(p, Vec3::Y, centroid, Vec3::new(0.0, 0.0, 5.0)),
                    None,
                    "{via:?} at {p} leaves through the open top: miss_color"
                );
                // The closed sphere and box have no such hole.
                for s in [Surface::Sphere, Surface::Box] {
                    let m = TwoPart::fit(s, via, lo, hi).unwrap();
                    assert!(m.map(p, Vec3::Y, centroid, Vec3::ZERO).is_some());
                }
            }
        }
        // The side still maps, and the rim heights are v = 0 and v = 1.
        let m = TwoPart::fit(Surface::Cylinder, OMapping::Normal, lo, hi).unwrap();
        let r = 2f32.sqrt();
        // The ray (0, 0.5, 0) + t(0, 1, 1)/√2 meets r = √2 at height 0.5 + √2 > 1: a miss.
        let miss = m.map(
            Vec3::new(0.0, 0.5, 0.0),
            Vec3::new(0.0, 1.0, 1.0),
            centroid,
            Vec3::ZERO,
        );
        assert_eq!(miss, None);
        let side = hit(&m, Vec3::new(0.0, 0.2, 0.0), Vec3::new(0.0, 0.0, 1.0));
        assert!((side.q - Vec3::new(0.0, 0.2, r)).length() < 1e-6);
        assert_uv(side.uv, Vec2::new(0.5, 0.6), 1e-6, "cylinder side");
    }

    #[test]
    fn reflection_follows_the_eye_as_the_reflected_ray_predicts() {
        // Sphere of radius 2 at the origin; p = (0, 0, 1) with normal +z.
        let m = two_part(
            Surface::Sphere,
            OMapping::Reflection,
            frame(Vec3::ZERO, Vec3::splat(2.0)),
        );
        let (p, n) = (Vec3::new(0.0, 0.0, 1.0), Vec3::Z);
        // Eye on the normal: I = −z, r = +z, q = (0, 0, 2).
        let a = m.map(p, n, Vec3::ZERO, Vec3::new(0.0, 0.0, 5.0)).unwrap();
        assert!((a.q - Vec3::new(0.0, 0.0, 2.0)).length() < 1e-6);
        assert_uv(a.uv, Vec2::new(0.5, 0.5), 1e-6, "eye on the normal");
        // Eye at (3, 0, 5): I = (−0.6, 0, −0.8), n·I = −0.8, r = (−0.6, 0, 0.8);
        // |p + t r|² = 4 ⇒ t² + 1.6t − 3 = 0 ⇒ t = (−1.6 + √14.56)/2.
        let t = (-1.6 + 14.56f64.sqrt()) / 2.0;
        let q = (-0.6 * t, 0.0, 1.0 + 0.8 * t);
        let b = m.map(p, n, Vec3::ZERO, Vec3::new(3.0, 0.0, 5.0)).unwrap();
        assert!((b.q - Vec3::new(q.0 as f32, 0.0, q.2 as f32)).length() < 1e-6);
        let u = 0.5 + q.0.atan2(q.2) / std::f64::consts::TAU;
        assert_uv(b.uv, Vec2::new(u as f32, 0.5), 1e-6, "eye at (3, 0, 5)");
        assert!(b.uv.x < a.uv.x, "the eye moved to +x, the reflection to −x");

        // A plane at z = 3 (10 × 10), p at the origin facing it.
        let m = two_part(
            Surface::Plane,
            OMapping::Reflection,
            frame(Vec3::new(0.0, 0.0, 3.0), Vec3::new(10.0, 10.0, 1.0)),
        );
        // Eye (0, −4, 3): I = (0, 0.8, −0.6), r = (0, 0.8, 0.6), t = 5, q = (0, 4, 3).
        let a = m.map(Vec3::ZERO, Vec3::Z, Vec3::ZERO, Vec3::new(0.0, -4.0, 3.0));
        let a = a.unwrap();
        assert!((a.q - Vec3::new(0.0, 4.0, 3.0)).length() < 1e-5);
        assert_uv(a.uv, Vec2::new(0.5, 0.9), 1e-6, "plane, eye (0, −4, 3)");
        // Eye (4, 0, 3): r = (−0.8, 0, 0.6), q = (−4, 0, 3).
        let b = m.map(Vec3::ZERO, Vec3::Z, Vec3::ZERO, Vec3::new(4.0, 0.0, 3.0));
        let b = b.unwrap();
        assert!((b.q - Vec3::new(-4.0, 0.0, 3.0)).length() < 1e-5);
        assert_uv(b.uv, Vec2::new(0.1, 0.5), 1e-6, "plane, eye (4, 0, 3)");
        // Eye behind the point: the reflection runs away from the plane.
        let away = m.map(Vec3::ZERO, Vec3::Z, Vec3::ZERO, Vec3::new(0.0, -4.0, -3.0));
        assert_eq!(away, None);
        // The eye at the point has no view direction.
        assert_eq!(m.map(Vec3::ZERO, Vec3::Z, Vec3::ZERO, Vec3::ZERO), None);
    }

    #[test]
    fn sphere_and_cylinder_s_maps_known_answers() {
        let sphere = two_part(
            Surface::Sphere,
            OMapping::SurfaceNormal,
            frame(Vec3::ZERO, Vec3::ONE),
        );
        let cases = [
            (Vec3::Z, Vec2::new(0.5, 0.5)),
            (Vec3::X, Vec2::new(0.75, 0.5)),
            (-Vec3::X, Vec2::new(0.25, 0.5)),
            (Vec3::new(1.0, 0.0, 1.0).normalize(), Vec2::new(0.625, 0.5)),
            (Vec3::new(0.0, 1.0, 1.0).normalize(), Vec2::new(0.5, 0.75)),
        ];
        for (d, uv) in cases {
            assert_uv(hit(&sphere, d * 0.5, d).uv, uv, 1e-6, "sphere");
        }
        assert!((hit(&sphere, Vec3::Y * 0.3, Vec3::Y).uv.y - 1.0).abs() < 1e-6);
        assert!(hit(&sphere, -Vec3::Y * 0.3, Vec3::Y).uv.y.abs() < 1e-6);
        // The seam: −z is u = 0 from the −x side and u = 1 from the +x side.
        let west = hit(&sphere, Vec3::new(-1e-3, 0.0, -1.0), Vec3::Z).uv.x;
        let east = hit(&sphere, Vec3::new(1e-3, 0.0, -1.0), Vec3::Z).uv.x;
        assert!(west < 1e-3 && east > 1.0 - 1e-3);
        assert!(wrap_du(east - west).abs() < 1e-3);
        // The centre itself takes +z.
        assert_uv(
            hit(&sphere, Vec3::ZERO, Vec3::Y).uv,
            Vec2::new(0.5, 0.5),
            0.0,
            "centre",
        );

        // Cylinder r = 1, h = 4 (from y = −2 to 2).
        let cyl = two_part(
            Surface::Cylinder,
            OMapping::SurfaceNormal,
            frame(Vec3::ZERO, Vec3::new(1.0, 4.0, 1.0)),
        );
        for (y, v) in [
            (-2.0, 0.0),
            (-1.0, 0.25),
            (0.0, 0.5),
            (1.0, 0.75),
            (2.0, 1.0),
        ] {
            let got = hit(&cyl, Vec3::new(0.0, y, 0.5), Vec3::Z);
            assert_uv(got.uv, Vec2::new(0.5, v), 1e-6, "cylinder height");
            assert!((got.q - Vec3::new(0.0, y, 1.0)).length() < 1e-6);
        }
        assert_uv(
            hit(&cyl, Vec3::new(0.3, 0.0, 0.0), Vec3::Z).uv,
            Vec2::new(0.75, 0.5),
            1e-6,
            "+x",
        );
        assert_uv(
            hit(&cyl, Vec3::new(0.0, 0.0, -0.3), Vec3::Z).uv,
            Vec2::new(1.0, 0.5),
            1e-6,
            "−z is the seam",
        );
        // Beyond the height the projection finds no point of the finite cylinder.
        assert_eq!(
            cyl.map(Vec3::new(0.0, 2.5, 0.5), Vec3::Z, Vec3::ZERO, Vec3::Z),
            None
        );
        // Rays: from inside along +x at height 1 → (1, 1, 0).
        let ray = two_part(Surface::Cylinder, OMapping::Normal, cyl.frame);
        let got = hit(&ray, Vec3::new(0.2, 1.0, 0.0), Vec3::X);
        assert!((got.q - Vec3::new(1.0, 1.0, 0.0)).length() < 1e-6);
        // From outside the cylinder, towards it: the near side.
        let got = hit(&ray, Vec3::new(0.0, 0.0, 3.0), -Vec3::Z);
        assert!((got.q - Vec3::new(0.0, 0.0, 1.0)).length() < 1e-6);
        // Along the axis: never meets the side.
        assert_eq!(ray.map(Vec3::ZERO, -Vec3::Y, Vec3::ZERO, Vec3::Z), None);
    }

    /// Each box face: outward normal N, its "right" R and "up" U as seen from
    /// outside (the OpenGL cube-map orientation with v counted from the bottom).
    const FACES: [(u8, Vec3, Vec3, Vec3); 6] = [
        (0, Vec3::X, Vec3::NEG_Z, Vec3::Y),
        (1, Vec3::NEG_X, Vec3::Z, Vec3::Y),
        (2, Vec3::Y, Vec3::X, Vec3::NEG_Z),
        (3, Vec3::NEG_Y, Vec3::X, Vec3::Z),
        (4, Vec3::Z, Vec3::X, Vec3::Y),
        (5, Vec3::NEG_Z, Vec3::NEG_X, Vec3::Y),
    ];

    #[test]
    fn box_faces_centres_corners_and_orientation() {
        let e = Vec3::new(1.0, 2.0, 3.0);
        let f = frame(Vec3::new(0.5, 0.0, -1.0), e);
        let c = f.centre();
        let proj = two_part(Surface::Box, OMapping::SurfaceNormal, f);
        let ray = two_part(Surface::Box, OMapping::Normal, f);
        for (face, n, right, up) in FACES {
            // "Right seen from outside" is (−N) × U.
            assert_eq!((-n).cross(up), right);
            let centre = c + n * e;
            for m in [&proj, &ray] {
                let at_centre = m.map(c, n, c, c).expect("hits the face");
                assert_eq!(at_centre.face, Some(face));
                assert!((at_centre.q - centre).length() < 1e-5);
                assert_uv(at_centre.uv, Vec2::new(0.5, 0.5), 1e-6, "face centre");
            }
            for (sr, su) in [(1.0, 1.0), (-1.0, -1.0), (1.0, -1.0), (-1.0, 1.0)] {
                let corner = centre + sr * right * e + su * up * e;
                let got = proj.map(corner, n, c, c).expect("corner");
                assert_eq!(got.face, Some(face));
                let want = Vec2::new(0.5 + 0.5 * sr, 0.5 + 0.5 * su);
                assert_uv(got.uv, want, 1e-6, "face corner");
                // The cube-map direction of the same corner from the centre.
                let (cf, cuv) = cube_face_uv(n * 1.5 + sr * right + su * up);
                assert_eq!(cf, face);
                assert_uv(
                    cuv,
                    Vec2::new(0.5 + 0.5 * sr / 1.5, 0.5 + 0.5 * su / 1.5),
                    1e-6,
                    "cube",
                );
            }
        }
        // A ray from outside enters through the near face.
        let got = ray
            .map(c + Vec3::new(0.0, 0.0, 10.0), -Vec3::Z, c, c)
            .unwrap();
        assert_eq!(got.face, Some(4));
        // A ray that passes the box by misses.
        let passing = ray.map(c + Vec3::new(5.0, 0.0, 0.0), Vec3::Z, c, c);
        assert_eq!(passing, None);
    }

    #[test]
    fn wrap_du_takes_u_differences_modulo_one() {
        for (du, want) in [
            (0.99f32 - 0.01, -0.02f32),
            (0.01 - 0.99, 0.02),
            (0.25, 0.25),
            (-0.25, -0.25),
            (0.5, -0.5),
            (-0.5, -0.5),
            (3.1, 0.1),
            (0.0, 0.0),
        ] {
            let got = wrap_du(du);
            assert!(
                (got - want).abs() < 1e-6,
                "wrap_du({du}) = {got}, not {want}"
            );
            assert!((-0.5..0.5).contains(&got));
        }
        assert!(wrap_du(f32::NAN).is_nan());
    }

    #[test]
    fn fit_encloses_the_bounds() {
        let bounds = [
            (Vec3::new(-1.0, -2.0, 0.5), Vec3::new(3.0, 1.0, 2.0)),
            (Vec3::splat(-1.0), Vec3::splat(1.0)),
            (Vec3::new(0.0, 0.0, 0.0), Vec3::new(2.0, 1.0, 0.0)),
        ];
        for (lo, hi) in bounds {
            for s in SURFACES {
                let f = Frame::fit(s, lo, hi).unwrap();
                let sz = f.size();
                let tol = 1e-5 * sz.max_element();
                let mut touches = false;
                for k in 0..8 {
                    let corner = Vec3::new(
                        if k & 1 == 0 { lo.x } else { hi.x },
                        if k & 2 == 0 { lo.y } else { hi.y },
                        if k & 4 == 0 { lo.z } else { hi.z },
                    );
                    let l = f.to_local(corner);
                    let (inside, on) = match s {
                        // The plane: in front of no corner, the corners project into w × h.
                        Surface::Plane => (
                            l.z <= tol
                                && l.x.abs() <= 0.5 * sz.x + tol
                                && l.y.abs() <= 0.5 * sz.y + tol,
                            (l.x.abs() - 0.5 * sz.x).abs() <= tol
                                && (l.y.abs() - 0.5 * sz.y).abs() <= tol,
                        ),
                        Surface::Cylinder => {
                            let rho = (l.x * l.x + l.z * l.z).sqrt();
                            (
                                rho <= sz.x + tol && l.y.abs() <= 0.5 * sz.y + tol,
                                (rho - sz.x).abs() <= tol,
                            )
                        }
                        Surface::Sphere => {
                            (l.length() <= sz.x + tol, (l.length() - sz.x).abs() <= tol)
                        }
                        Surface::Box => (
                            l.abs().cmple(sz + Vec3::splat(tol)).all(),
                            (l.abs() - sz).abs().min_element() <= tol,
                        ),
                    };
                    assert!(
                        inside,
                        "{s:?} fitted to {lo}..{hi} leaves out the corner {corner}"
                    );
                    touches |= on;
                }
                assert!(touches, "{s:?} fitted to {lo}..{hi} is not tight");
            }
        }
        assert!(Frame::fit(Surface::Box, Vec3::ONE, Vec3::ZERO).is_err());
        assert!(Frame::fit(Surface::Box, Vec3::ZERO, Vec3::splat(f32::NAN)).is_err());
        // A point object gets a non-degenerate frame.
        let f = Frame::fit(Surface::Box, Vec3::ONE, Vec3::ONE).unwrap();
        assert!(f.size().min_element() > 0.0);
    }

    #[test]
    fn frame_new_validates() {
        let ok = Frame::new(Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z, Vec3::ONE);
        assert!(ok.is_ok());
        for (x, y, z, size) in [
            (Vec3::X * 2.0, Vec3::Y, Vec3::Z, Vec3::ONE),
            (
                Vec3::X,
                Vec3::new(0.1, 1.0, 0.0).normalize(),
                Vec3::Z,
                Vec3::ONE,
            ),
            (Vec3::X, Vec3::Y, -Vec3::Z, Vec3::ONE),
            (Vec3::X, Vec3::Y, Vec3::Z, Vec3::new(1.0, 0.0, 1.0)),
            (
                Vec3::X,
                Vec3::Y,
                Vec3::Z,
                Vec3::new(1.0, f32::INFINITY, 1.0),
            ),
            (Vec3::splat(f32::NAN), Vec3::Y, Vec3::Z, Vec3::ONE),
        ] {
            assert!(
                Frame::new(Vec3::ZERO, x, y, z, size).is_err(),
                "{x} {y} {z} {size}"
            );
        }
        // Slightly off axes are made exactly orthonormal.
        let f = Frame::new(
            Vec3::ZERO,
            Vec3::new(1.0, 2e-5, 0.0),
            Vec3::Y,
            Vec3::Z,
            Vec3::ONE,
        )
        .unwrap();
        let [x, y, z] = f.axes();
        assert!(x.dot(y).abs() < 1e-7 && y.dot(z).abs() < 1e-7 && z.dot(x).abs() < 1e-7);
    }

    #[test]
    fn box_blend_weights() {
        // No blend: the dominant axis only.
        assert_eq!(box_weights(Vec3::new(0.2, -0.9, 0.3), 0.0), [0.0, 1.0, 0.0]);
        assert_eq!(
            box_weights(Vec3::new(0.2, -0.9, 0.3), f32::NAN),
            [0.0, 1.0, 0.0]
        );
        assert_eq!(box_weights(Vec3::ZERO, 0.5), [1.0, 0.0, 0.0]);
        // Full blend: proportional to |n|.
        let w = box_weights(Vec3::new(1.0, -2.0, 1.0), 1.0);
        assert!((w[0] - 0.25).abs() < 1e-6 && (w[1] - 0.5).abs() < 1e-6);
        // Across an edge (x = y) the weights are continuous and meet at ½.
        let mut prev = box_weights(Vec3::new(1.0, 0.0, 0.0), 0.3);
        for i in 1..=200 {
            let a = i as f32 / 200.0 * std::f32::consts::FRAC_PI_2;
            let w = box_weights(Vec3::new(a.cos(), a.sin(), 0.0), 0.3);
            assert!((w[0] + w[1] + w[2] - 1.0).abs() < 1e-6);
            assert!((w[0] - prev[0]).abs() < 0.05, "a jump at {a}");
            prev = w;
        }
        let w = box_weights(Vec3::new(1.0, 1.0, 0.0), 0.3);
        assert!((w[0] - 0.5).abs() < 1e-6 && (w[1] - 0.5).abs() < 1e-6);
        // Far from the edge one face only.
        assert_eq!(box_weights(Vec3::new(1.0, 0.5, 0.0), 0.3), [1.0, 0.0, 0.0]);

        // The projections of a box mapping carry the weights and the three faces.
        let mut m = TwoPart::fit(
            Surface::Box,
            OMapping::SurfaceNormal,
            Vec3::splat(-1.0),
            Vec3::splat(1.0),
        )
        .unwrap();
        m.box_blend = 0.3;
        let n = Vec3::new(1.0, 0.9, 0.0);
        let proj = m.box_projections(Vec3::new(0.2, 0.4, -0.1), n);
        let faces: Vec<_> = proj.iter().map(|(_, h)| h.map(|h| h.face)).collect();
        assert_eq!(faces, [Some(Some(0)), Some(Some(2)), Some(Some(4))]);
        let w = box_weights(n, 0.3);
        for i in 0..3 {
            assert_eq!(proj[i].0, w[i]);
        }
        // The dominant projection is what map gives.
        let single = m
            .map(Vec3::new(0.2, 0.4, -0.1), n, Vec3::ZERO, Vec3::Z)
            .unwrap();
        assert_eq!(proj[0].1, Some(single));
    }

    #[test]
    fn environment_is_the_limit_of_a_huge_surface() {
        assert_uv(
            environment_uv(Surface::Sphere, Vec3::Z).unwrap(),
            Vec2::new(0.5, 0.5),
            1e-6,
            "env +z",
        );
        assert_uv(
            environment_uv(Surface::Sphere, Vec3::X * 3.0).unwrap(),
            Vec2::new(0.75, 0.5),
            1e-6,
            "env +x",
        );
        assert_eq!(environment_uv(Surface::Plane, -Vec3::Z), None);
        assert_eq!(environment_uv(Surface::Cylinder, Vec3::Y), None);
        assert_eq!(environment_uv(Surface::Sphere, Vec3::ZERO), None);
        let mut rng = Rng(12345);
        for s in SURFACES {
            let size = match s {
                Surface::Plane => Vec3::new(2.0, 3.0, 1.5),
                Surface::Cylinder => Vec3::new(1.0, 3.0, 1.0),
                Surface::Sphere => Vec3::ONE,
                Surface::Box => Vec3::new(1.0, 2.0, 0.5),
            };
            let big = |scale: f32| {
                let centre = if s == Surface::Plane {
                    Vec3::new(0.0, 0.0, size.z * scale)
                } else {
                    Vec3::ZERO
                };
                let sz = if s == Surface::Plane {
                    Vec3::new(size.x, size.y, size.z) * scale
                } else {
                    size * scale
                };
                two_part(s, OMapping::Reflection, frame(centre, sz))
            };
            let env = TwoPart {
                frame: frame(Vec3::ZERO, size),
                ..big(1.0)
            };
            let huge = big(1e5);
            let mut hits = 0;
            for _ in 0..200 {
                let p = rng.direction() * 0.1;
                let n = rng.direction();
                let eye = rng.direction() * 5.0;
                let (Some(a), Some(b)) =
                    (env.environment(p, n, eye), huge.map(p, n, Vec3::ZERO, eye))
                else {
                    continue;
                };
                // The box's faces and the seams can differ right at a boundary.
                let d = Vec2::new(wrap_du(a.x - b.uv.x), a.y - b.uv.y);
                if d.abs().max_element() < 1e-3 {
                    hits += 1;
                }
            }
            assert!(
                hits > 50,
                "{s:?}: only {hits} environment lookups match the huge surface"
            );
        }
    }

    #[test]
    fn mapping_is_total_on_random_rotated_frames() {
        // Random frames, points, normals, centroids and eyes (with zero and
        // axis-aligned special cases): a hit always has finite (u, v) and a
        // q on the surface; a miss is None, never NaN.
        let mut rng = Rng(0xdead_beef_cafe_f00d);
        let mut hits = [[0usize; 4]; 4];
        for k in 0..400 {
            let z = rng.direction();
            let x = z.any_orthonormal_vector();
            let y = z.cross(x);
            let size = Vec3::new(
                0.1 + 3.0 * rng.next() as f32,
                0.1 + 3.0 * rng.next() as f32,
                0.1 + 3.0 * rng.next() as f32,
            );
            let centre = rng.direction() * 2.0 * rng.next() as f32;
            let f = Frame::new(centre, x, y, z, size).expect("orthonormal");
            let mut pick = |scale: f32| match k % 7 {
                0 => Vec3::ZERO,
                1 => Vec3::X * scale,
                _ => rng.direction() * scale * rng.next() as f32,
            };
            let (p, n, centroid, eye) = (pick(4.0), pick(1.0), pick(1.0), pick(8.0));
            for (i, s) in SURFACES.into_iter().enumerate() {
                for (j, via) in OMAPS.into_iter().enumerate() {
                    let m = two_part(s, via, f);
                    let Some(h) = m.map(p, n, centroid, eye) else {
                        continue;
                    };
                    hits[i][j] += 1;
                    assert!(
                        h.uv.is_finite() && h.q.is_finite(),
                        "{s:?} × {via:?}: {h:?}"
                    );
                    let l = f.to_local(h.q);
                    let tol = 1e-4 * size.max_element().max(l.length());
                    let off = match s {
                        Surface::Plane => l.z.abs(),
                        Surface::Cylinder => ((l.x * l.x + l.z * l.z).sqrt() - size.x).abs(),
                        Surface::Sphere => (l.length() - size.x).abs(),
                        Surface::Box => {
                            ((l.abs() / size).max_element() - 1.0).abs() * size.max_element()
                        }
                    };
                    assert!(
                        off <= tol,
                        "{s:?} × {via:?}: q = {} is {off} off the surface",
                        h.q
                    );
                }
            }
        }
        for (i, row) in hits.iter().enumerate() {
            for (j, &count) in row.iter().enumerate() {
                assert!(count > 0, "{:?} × {:?} never hit", SURFACES[i], OMAPS[j]);
            }
        }
    }

    #[test]
    fn all_sixteen_pairs_on_a_cube_and_a_sphere() {
        let meshes = [
            Shape::Cube { size: 2.0 }.mesh(),
            Shape::UvSphere {
                radius: 1.0,
                segments: 24,
                rings: 12,
            }
            .mesh(),
        ];
        let eyes = [Vec3::new(0.0, 0.0, 5.0), Vec3::new(3.0, 4.0, -2.0)];
        for mesh in &meshes {
            let (lo, hi) = mesh.bounds().unwrap();
            let centroid = (lo + hi) * 0.5;
            // Sample points: every vertex of every triangle and the triangle's
            // centroid, with the polygon's normal (and the vertex normal if any).
            let mut samples = Vec::new();
            for (t, tri) in mesh.triangles.iter().enumerate() {
                let poly = mesh.polygons[mesh.triangle_polygon[t] as usize];
                let ps = tri.map(|i| mesh.positions[i as usize]);
                samples.push(((ps[0] + ps[1] + ps[2]) / 3.0, poly.normal));
                for (k, &i) in tri.iter().enumerate() {
                    let n = mesh.normals.get(i as usize).copied().unwrap_or(poly.normal);
                    samples.push((ps[k], n));
                }
            }
            for s in SURFACES {
                for via in OMAPS {
                    let m = TwoPart::fit(s, via, lo, hi).unwrap();
                    let mut hits = 0;
                    for &(p, n) in &samples {
                        for eye in eyes {
                            let Some(h) = m.map(p, n, centroid, eye) else {
                                continue;
                            };
                            hits += 1;
                            assert!(
                                h.uv.is_finite() && h.q.is_finite(),
                                "{s:?} × {via:?} at {p}: {h:?}"
                            );
                            assert_eq!(h.face.is_some(), s == Surface::Box);
                            // q lies on the surface.
                            let l = m.frame.to_local(h.q);
                            let sz = m.frame.size();
                            let tol = 1e-4 * sz.max_element();
                            let off = match s {
                                Surface::Plane => l.z.abs(),
                                Surface::Cylinder => ((l.x * l.x + l.z * l.z).sqrt() - sz.x).abs(),
                                Surface::Sphere => (l.length() - sz.x).abs(),
                                Surface::Box => ((l.abs() / sz).max_element() - 1.0).abs() * sz.x,
                            };
                            assert!(off <= tol, "{s:?} × {via:?}: q = {} off by {off}", h.q);
                            if s != Surface::Plane {
                                assert!(
                                    h.uv.cmpge(Vec2::splat(-1e-5)).all()
                                        && h.uv.cmple(Vec2::splat(1.0 + 1e-5)).all(),
                                    "{s:?} × {via:?}: uv {} out of [0, 1]",
                                    h.uv
                                );
                            }
                        }
                    }
                    let all = samples.len() * eyes.len();
                    // Closed surfaces around the object never miss.
                    if matches!(s, Surface::Sphere | Surface::Box) {
                        assert_eq!(hits, all, "{s:?} × {via:?} missed");
                    }
                    assert!(hits > 0, "{s:?} × {via:?} never hits");
                }
            }
        }
    }
}
