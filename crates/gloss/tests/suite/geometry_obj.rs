//! OBJ + MTL loading: the real assets, a corpus of broken files, known answers.
//!
//! The assets live outside the repository (`GLOSS_ASSETS`, or
//! `<workspace>/../shared/assets`); tests that need them say "SKIPPED" and
//! return when they are missing. The broken corpus is in `tests/data/bad_obj/`.

use std::path::{Path, PathBuf};

use glam::{Vec2, Vec3};
use gloss::obj::{self, ObjFile};
use gloss::testing::newell_normal;
use gloss::Error;
use gloss::Mesh;
use proptest::prelude::*;

fn bad(name: &str) -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/bad_obj")).join(name)
}

fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            walk(&p, out);
        } else if p.extension().is_some_and(|e| e.eq_ignore_ascii_case("obj")) {
            out.push(p);
        }
    }
}

fn load(dir: &Path, rel: &str) -> ObjFile {
    obj::load(&dir.join(rel)).unwrap_or_else(|e| panic!("{rel}: {e}"))
}

fn tri_area(m: &Mesh, t: usize) -> Vec3 {
    let [a, b, c] = m.triangles[t].map(|i| m.positions[i as usize]);
    (b - a).cross(c - a) * 0.5
}

/// The files of the assets that are broken, with the line `Error::Mesh` must name.
const EXPECTED_FAILURES: &[(&str, usize, &str)] = &[
    // One `v` line; faces use vertices 1..8.
    (
        "obj2gltf-specs/box-incomplete-attributes/box-incomplete-positions.obj",
        29,
        "vertex index 2 is out of range",
    ),
    // One `vn` line; faces use normals 1..6.
    (
        "obj2gltf-specs/box-incomplete-attributes/box-incomplete-normals.obj",
        32,
        "normal index 2 is out of range",
    ),
    // One `vt` line; faces use uvs 1..20.
    (
        "obj2gltf-specs/box-incomplete-attributes/box-incomplete-uvs.obj",
        17,
        "texture coordinate index 2 is out of range",
    ),
    // `f -4 -3 -2` with no vertex at all.
    (
        "tinyobjloader-models/invalid-relative-vertex-index.obj",
        1,
        "vertex index -4 is out of range",
    ),
    // `f 0/0/0 …`: OBJ indices start at 1.
    (
        "tinyobjloader-models/issue-140-zero-face-idx.obj",
        16,
        "index 0",
    ),
];

#[test]
fn every_asset_obj_loads_or_fails_as_expected() {
    let dir = assets_or_skip!("every_asset_obj_loads_or_fails_as_expected");
    let mut files = Vec::new();
    walk(&dir, &mut files);
    assert!(
        files.len() >= 30,
        "only {} OBJ files under {}",
        files.len(),
        dir.display()
    );
    let mut failed = Vec::new();
    for f in &files {
        let rel = f
            .strip_prefix(&dir)
            .unwrap()
            .to_string_lossy()
            .replace('\\', "/");
        match obj::load(f) {
            Ok(o) => {
                o.mesh.validate().unwrap_or_else(|e| panic!("{rel}: {e}"));
                assert!(!o.mesh.triangles.is_empty(), "{rel}: no triangles");
                assert!(!o.mesh.materials.is_empty(), "{rel}: no material slot");
                assert!(
                    o.mesh
                        .triangle_material
                        .iter()
                        .all(|&s| (s as usize) < o.mesh.materials.len()),
                    "{rel}"
                );
                assert!(
                    o.mesh
                        .normals
                        .iter()
                        .all(|n| (n.length() - 1.0).abs() < 1e-4),
                    "{rel}: normals not unit"
                );
            }
            Err(e) => {
                let Error::Mesh {
                    file,
                    line,
                    message,
                } = &e
                else {
                    panic!("{rel}: not a mesh error: {e}")
                };
                assert_eq!(file, f, "{rel}");
                let expected = EXPECTED_FAILURES
                    .iter()
                    .find(|(name, _, _)| *name == rel)
                    .unwrap_or_else(|| panic!("{rel} failed unexpectedly: {e}"));
                assert_eq!(*line, expected.1, "{rel}: {e}");
                assert!(message.contains(expected.2), "{rel}: {e}");
                failed.push(rel);
            }
        }
    }
    failed.sort();
    let mut expected: Vec<String> = EXPECTED_FAILURES.iter().map(|f| f.0.to_string()).collect();
    expected.sort();
    assert_eq!(failed, expected);
}

#[test]
fn spot_counts() {
    let dir = assets_or_skip!("spot_counts");
    // (file, vertices = distinct v/vt corners, triangles, polygons)
    for (rel, v, t, p) in [
        ("spot/spot_triangulated.obj", 3225, 5856, 5856),
        ("spot/spot_quadrangulated.obj", 3225, 5856, 2928),
        // 4 triangles, 160 quads, 16 pentagons.
        ("spot/spot_control_mesh.obj", 267, 4 + 160 * 2 + 16 * 3, 180),
    ] {
        let o = load(&dir, rel);
        let m = &o.mesh;
        assert_eq!(
            (m.positions.len(), m.triangles.len(), m.polygons.len()),
            (v, t, p),
            "{rel}"
        );
        assert!(m.normals.is_empty(), "{rel}: spot has no normals");
        assert_eq!(m.uvs.len(), v, "{rel}");
        // (Spot's uvs overshoot the unit square a little, e.g. 1.00065 and −0.052.)
        assert!(
            m.uvs
                .iter()
                .all(|uv| uv.cmpge(Vec2::splat(-0.1)).all() && uv.cmple(Vec2::splat(1.1)).all()),
            "{rel}"
        );
        assert!(o.warnings.is_empty(), "{rel}: {:?}", o.warnings);
        assert_eq!(m.materials.len(), 1);
        assert_eq!(m.materials[0].name, "");
    }
}

/// Each polygon's triangles wind like it and their areas add up to its area.
/// `tolerance` is relative: 1e-4 for planar polygons, more for non-planar ones.
fn assert_polygons_tiled(m: &Mesh, what: &str, tolerance: f32) {
    let mut area = vec![Vec3::ZERO; m.polygons.len()];
    let mut abs_area = vec![0.0f32; m.polygons.len()];
    for t in 0..m.triangles.len() {
        let p = m.triangle_polygon[t] as usize;
        let a = tri_area(m, t);
        assert!(
            a.dot(m.polygons[p].normal) >= -1e-6,
            "{what}: triangle {t} winds against its polygon"
        );
        area[p] += a;
        abs_area[p] += a.length();
    }
    for p in 0..m.polygons.len() {
        // For a planar polygon the vector sum equals the polygon's (Newell)
        // area, and no triangle overlaps another if the unsigned sum is the same.
        assert!(
            (area[p].length() - abs_area[p]).abs() <= tolerance * abs_area[p],
            "{what}: polygon {p} overlaps"
        );
    }
}

#[test]
fn concave_66_gon_is_ear_clipped_exactly() {
    let dir = assets_or_skip!("concave_66_gon_is_ear_clipped_exactly");
    let o = load(&dir, "assimp-obj/concave_polygon.obj");
    let m = &o.mesh;
    assert_eq!(m.polygons.len(), 1);
    assert_eq!(m.triangles.len(), 64, "a 66-gon has 64 triangles");
    // The polygon's area from the shoelace (Newell) formula in its own plane
    // (it lies in the plane x = −1.146).
    let text = std::fs::read_to_string(dir.join("assimp-obj/concave_polygon.obj")).unwrap();
    let verts: Vec<Vec3> = text
        .lines()
        .filter_map(|l| l.strip_prefix("v "))
        .map(|l| {
            let c: Vec<f32> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
            Vec3::new(c[0], c[1], c[2])
        })
        .collect();
    let face: Vec<Vec3> = text
        .lines()
        .find_map(|l| l.strip_prefix("f "))
        .unwrap()
        .split_whitespace()
        .map(|c| {
            let i: i64 = c.split('/').next().unwrap().parse().unwrap();
            verts[if i < 0 {
                (verts.len() as i64 + i) as usize
            } else {
                i as usize - 1
            }]
        })
        .collect();
    assert_eq!(face.len(), 66);
    let shoelace: f32 = (0..66)
        .map(|i| {
            let (a, b) = (face[i], face[(i + 1) % 66]);
            a.y * b.z - b.y * a.z
        })
        .sum::<f32>()
        .abs()
        * 0.5;
    let sum: f32 = (0..m.triangles.len())
        .map(|t| tri_area(m, t).length())
        .sum();
    assert!(
        (sum - shoelace).abs() < 1e-4 * shoelace,
        "triangles {sum} vs polygon {shoelace}"
    );
    assert!(shoelace > 0.1, "{shoelace}");
    assert_polygons_tiled(m, "concave_polygon.obj", 1e-4);
    assert!((m.polygons[0].normal.abs() - Vec3::X).length() < 1e-5);
    // The centroid is the plain average of the 66 corners.
    let avg = face.iter().sum::<Vec3>() / 66.0;
    assert!((m.polygons[0].centroid - avg).length() < 1e-5);
}

#[test]
fn concave_box_and_spot_polygons_are_tiled() {
    let dir = assets_or_skip!("concave_box_and_spot_polygons_are_tiled");
    // (Not spot_control_mesh.obj: one of its sliver quads is twisted — a bow
    // tie in its own plane — so no triangulation can wind like it.)
    for (rel, tolerance) in [
        ("obj2gltf-specs/concave/concave.obj", 1e-4),
        ("tinyobjloader-models/cornell_box.obj", 1e-3),
        // Spot's quads are far from planar (the triangles' normals differ a
        // lot): only the winding is checked.
        ("spot/spot_quadrangulated.obj", f32::INFINITY),
    ] {
        assert_polygons_tiled(&load(&dir, rel).mesh, rel, tolerance);
    }
}

fn sorted_triangles(m: &Mesh) -> Vec<[[u32; 3]; 3]> {
    let mut v: Vec<[[u32; 3]; 3]> = m
        .triangles
        .iter()
        .map(|t| t.map(|i| m.positions[i as usize].to_array().map(f32::to_bits)))
        .collect();
    v.sort();
    v
}

#[test]
fn negative_indices_and_w_component_match_their_plain_twins() {
    let dir = assets_or_skip!("negative_indices_and_w_component_match_their_plain_twins");
    let neg = load(
        &dir,
        "obj2gltf-specs/box-negative-indices/box-negative-indices.obj",
    )
    .mesh;
    let plain = load(
        &dir,
        "obj2gltf-specs/box-positions-only/box-positions-only.obj",
    )
    .mesh;
    assert_eq!((neg.positions.len(), neg.triangles.len()), (8, 12));
    assert_eq!(sorted_triangles(&neg), sorted_triangles(&plain));
    // tinyobjloader's cube with w: every position divided by its w.
    let w = load(&dir, "tinyobjloader-models/cube-vertex-w-component.obj").mesh;
    let cube = load(&dir, "tinyobjloader-models/cube.obj").mesh;
    assert_eq!(w.triangles.len(), cube.triangles.len());
    let text =
        std::fs::read_to_string(dir.join("tinyobjloader-models/cube-vertex-w-component.obj"))
            .unwrap();
    let first = text.lines().find_map(|l| l.strip_prefix("v ")).unwrap();
    let c: Vec<f32> = first
        .split_whitespace()
        .map(|x| x.parse().unwrap())
        .collect();
    if c.len() == 4 {
        assert!(w.positions.contains(&(Vec3::new(c[0], c[1], c[2]) / c[3])));
    }
    // Many negative indices and groups: the Cornell box merges 8 groups.
    let cb = load(&dir, "tinyobjloader-models/cornell_box.obj").mesh;
    assert_eq!(
        cb.materials
            .iter()
            .map(|m| m.name.as_str())
            .collect::<Vec<_>>(),
        ["white", "red", "green", "blue", "light"]
    );
    let red = cb.triangle_material.iter().filter(|&&s| s == 1).count();
    assert!(red > 0 && red < cb.triangles.len());
}

#[test]
fn mtl_maps_options_and_paths() {
    let dir = assets_or_skip!("mtl_maps_options_and_paths");
    let m = load(
        &dir,
        "obj2gltf-specs/box-texture-options/box-texture-options.obj",
    )
    .mesh;
    let mat = &m.materials[0];
    assert_eq!(mat.name, "Material");
    assert_eq!(mat.map_kd.as_deref(), Some("diffuse.png"));
    assert_eq!(mat.map_kd_options, "-s 1.0 1.0 1.0 -o 0.0 0.0 0.0");
    assert_eq!(mat.map_ks.as_deref(), Some("specular.jpeg"));
    assert_eq!(mat.map_bump.as_deref(), Some("bump.png"));
    assert_eq!(mat.map_bump_options, "-bm 0.2");
    assert_eq!(mat.kd, Some(Vec3::splat(0.64)));
    assert_eq!(mat.ka, Some(Vec3::splat(0.2)));
    assert_eq!(mat.ke, Some(Vec3::splat(0.1)));
    assert_eq!(mat.ns, Some(96.078_43));
    assert_eq!(mat.d, Some(0.9));
    // Windows paths, in `mtllib` and in `map_Kd`.
    let w = load(
        &dir,
        "obj2gltf-specs/box-windows-paths/box-windows-paths.obj",
    )
    .mesh;
    assert_eq!(
        w.materials[0].map_kd.as_deref(),
        Some("./images/cesium.png")
    );
    let spider = load(&dir, "assimp-obj/spider.obj");
    assert_eq!(spider.mesh.materials.len(), 5);
    assert!(spider.mesh.materials.iter().all(|m| m
        .map_kd
        .as_deref()
        .is_some_and(|p| !p.contains('\\') && p.ends_with(".jpg"))));
    assert!(
        spider.warnings.iter().all(|w| !w.contains("not found")),
        "{:?}",
        spider.warnings
    );
    // Names with spaces, options after the file name, `norm`.
    let ws = load(
        &dir,
        "tinyobjloader-models/texture-filename-with-whitespace.obj",
    )
    .mesh;
    assert_eq!(ws.materials[0].map_kd.as_deref(), Some("texture 01.png"));
    assert_eq!(ws.materials[1].map_bump.as_deref(), Some("bump 01.png"));
    assert_eq!(ws.materials[1].map_bump_options, "-bm 2");
    let t85 = load(&dir, "tinyobjloader-models/texture-options-issue-85.obj").mesh;
    let bm2 = t85.materials.iter().find(|m| m.name == "bm2").unwrap();
    assert_eq!(bm2.map_bump.as_deref(), Some("bumpmap2.jpg"));
    assert_eq!(bm2.map_bump_options, "-imfchan r -bm 1.5");
    let norm = load(&dir, "tinyobjloader-models/norm-texopt.obj");
    assert_eq!(
        norm.mesh.materials[0].map_norm.as_deref(),
        Some("normalmap.jpg")
    );
    assert_eq!(norm.mesh.materials[0].map_norm_options, "-bm 3");
    // Libraries with spaces in their names, two on one line.
    let sp = load(&dir, "obj2gltf-specs/box-mtllib-spaces/box mtllib.obj").mesh;
    assert_eq!(
        sp.materials
            .iter()
            .map(|m| m.name.as_str())
            .collect::<Vec<_>>(),
        ["Red", "Green", "Blue"]
    );
    // Tabs between numbers and keywords.
    let tabs = load(&dir, "obj2gltf-specs/box-with-tabs/box-with-tabs.obj");
    assert_eq!(tabs.mesh.triangles.len(), 12);
    assert_eq!(tabs.mesh.materials[0].name, "Material");
    assert!(tabs.warnings.is_empty(), "{:?}", tabs.warnings);
}

#[test]
fn missing_mtl_and_texture_are_warnings() {
    let dir = assets_or_skip!("missing_mtl_and_texture_are_warnings");
    let o = load(
        &dir,
        "obj2gltf-specs/box-missing-mtllib/box-missing-mtllib.obj",
    );
    assert!(
        o.warnings
            .iter()
            .any(|w| w.contains("box.mtl") && w.contains("not found")),
        "{:?}",
        o.warnings
    );
    // Faces with an unknown material get the default slot "".
    assert_eq!(o.mesh.materials.len(), 1);
    assert_eq!(o.mesh.materials[0], gloss::MtlMaterial::default());
    let o = load(
        &dir,
        "obj2gltf-specs/box-missing-texture/box-missing-texture.obj",
    );
    assert!(
        o.warnings
            .iter()
            .any(|w| w.contains("cesium.png") && w.contains("not found")),
        "{:?}",
        o.warnings
    );
}

#[test]
fn partial_and_missing_attributes() {
    let dir = assets_or_skip!("partial_and_missing_attributes");
    // 8 of 24 corners without vt or vn: uvs filled with 0, normals dropped.
    let o = load(
        &dir,
        "obj2gltf-specs/box-mixed-attributes/box-mixed-attributes.obj",
    );
    assert_eq!(o.mesh.uvs.len(), o.mesh.positions.len());
    assert!(o.mesh.normals.is_empty());
    assert_eq!(o.warnings.len(), 2, "{:?}", o.warnings);
    // Faces naming vt and vn that no line defines: attributes ignored, a warning.
    let o = load(
        &dir,
        "obj2gltf-specs/box-missing-attributes/box-missing-attributes.obj",
    );
    assert!(o.mesh.uvs.is_empty() && o.mesh.normals.is_empty());
    assert_eq!(o.mesh.positions.len(), 8);
    assert!(
        o.warnings
            .iter()
            .any(|w| w.contains(":15:") && w.contains("normal")),
        "{:?}",
        o.warnings
    );
    let o = load(&dir, "tinyobjloader-models/smoothing-group-two-squares.obj");
    assert_eq!(o.mesh.triangles.len(), 3);
}

#[test]
fn inline_text_merges_objects_and_fills_partial_uvs() {
    let text = "o a\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\n\
                f 1/1 2/2 3/3\no b\nf 1 3 4\n";
    let o = obj::load_from_str(text, Path::new("inline.obj"), None).unwrap();
    let m = &o.mesh;
    assert_eq!(m.triangles.len(), 2);
    assert_eq!(m.polygons.len(), 2);
    assert_eq!(m.uvs.len(), m.positions.len());
    // Object b's corners have no vt: their uvs are (0, 0).
    let b = m.triangles[1];
    assert!(b.iter().all(|&i| m.uvs[i as usize] == Vec2::ZERO));
    assert!(m.uvs.contains(&Vec2::new(1.0, 1.0)));
    assert!(
        o.warnings
            .iter()
            .any(|w| w.contains("3 of 6 face corners have no texture coordinate")),
        "{:?}",
        o.warnings
    );
    // Both triangles face +z.
    for t in 0..2 {
        assert!(tri_area(m, t).z > 0.0);
    }
}

#[test]
fn inline_materials_slots_and_defaults() {
    // No MTL read (no folder): the warning names the library, every face gets the default slot.
    let text = "mtllib lib.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n";
    let o = obj::load_from_str(text, Path::new("m.obj"), None).unwrap();
    assert!(o.warnings.iter().any(|w| w.contains("lib.mtl")));
    assert!(
        o.warnings
            .iter()
            .any(|w| w.contains("m.obj:5") && w.contains("red")),
        "{:?}",
        o.warnings
    );
    assert_eq!(o.mesh.triangle_material, vec![0]);
    assert_eq!(o.mesh.materials[0].name, "");
}

#[test]
fn vertex_colours_lines_and_normals() {
    // Colours on some vertices only; an `l` line; file normals are normalised.
    let text = "v 0 0 0 1 0 0\nv 2 0 0\nv 0 2 0 0 1 0\nvn 0 0 2\nl 1 2 3\nf 1//1 2//1 3//1\n";
    let o = obj::load_from_str(text, Path::new("c.obj"), None).unwrap();
    assert_eq!(o.mesh.triangles.len(), 1);
    assert_eq!(o.mesh.normals, vec![Vec3::Z; 3]);
    assert_eq!(o.mesh.positions[2], Vec3::new(0.0, 2.0, 0.0));
}

#[test]
fn polygon_records_newell_normal_and_centroid() {
    // An L-shaped concave hexagon in the xy plane.
    let text = "v 0 0 0\nv 2 0 0\nv 2 1 0\nv 1 1 0\nv 1 2 0\nv 0 2 0\nf 1 2 3 4 5 6\n";
    let o = obj::load_from_str(text, Path::new("l.obj"), None).unwrap();
    let m = &o.mesh;
    assert_eq!(m.triangles.len(), 4);
    assert_eq!(m.polygons[0].normal, Vec3::Z);
    assert!((m.polygons[0].centroid - Vec3::new(1.0, 1.0, 0.0)).length() < 1e-6);
    let area: f32 = (0..4).map(|t| tri_area(m, t).z).sum();
    assert!((area - 3.0).abs() < 1e-6, "{area}");
    assert!((0..4).all(|t| tri_area(m, t).z > 0.0));
    let pts: Vec<Vec3> = m.positions.clone();
    assert_eq!(newell_normal(&pts), Vec3::Z);
}

#[test]
fn unreadable_file_is_an_io_error() {
    let e = obj::load(Path::new("/nonexistent/dir/file.obj")).unwrap_err();
    assert!(matches!(e, Error::Io { .. }), "{e}");
    // A directory is not readable as a file either.
    let e = obj::load(Path::new(env!("CARGO_MANIFEST_DIR"))).unwrap_err();
    assert!(matches!(e, Error::Io { .. }), "{e}");
}

#[test]
fn bad_obj_corpus() {
    // (file, Some((line, part of the message))) for errors, None for a load with warnings.
    let cases: &[(&str, Option<(usize, &str)>)] = &[
        (
            "index_out_of_range.obj",
            Some((5, "vertex index 4 is out of range (3 defined so far)")),
        ),
        ("zero_index.obj", Some((5, "index 0"))),
        ("garbage_number.obj", Some((2, "'abc' is not a number"))),
        ("truncated_face.obj", Some((5, "at least 3 vertices"))),
        (
            "truncated_corner.obj",
            Some((5, "texture index after '/' is missing")),
        ),
        (
            "truncated_normal.obj",
            Some((5, "normal index after '/' is missing")),
        ),
        (
            "huge_index.obj",
            Some((6, "vertex index 99999999999 is out of range")),
        ),
        ("huge_negative_index.obj", Some((4, "out of range"))),
        ("zero_w.obj", Some((2, "w is 0"))),
        ("two_vertex_face.obj", Some((4, "at least 3 vertices"))),
        ("four_part_corner.obj", Some((4, "'1/2/3/4'"))),
        ("garbage_index.obj", Some((4, "'x' is not a vertex index"))),
        ("missing_mtl.obj", None),
        ("nan_vertex.obj", None),
        ("not_utf8.obj", None),
    ];
    for &(name, expect) in cases {
        let path = bad(name);
        if expect.is_some() {
            // A model file alone (`gloss render bad.obj`, `Scene.load`) fails
            // with the loader's own error: its file and line, no template key.
            let alone = gloss::scene_file::load_model(&path, 64, 48, gloss::Limits::default())
                .expect_err(name);
            let direct = obj::load(&path).expect_err(name);
            assert!(matches!(alone, Error::Mesh { .. }), "{name}: {alone}");
            assert_eq!(alone.to_string(), direct.to_string(), "{name}");
        }
        let result = obj::load(&path);
        match (expect, result) {
            (
                Some((line, text)),
                Err(Error::Mesh {
                    file,
                    line: got,
                    message,
                }),
            ) => {
                // The MTL's own errors name the MTL file.
                let expected_file = if name == "broken_mtl.obj" {
                    bad("broken.mtl")
                } else {
                    path.clone()
                };
                assert_eq!(file, expected_file, "{name}");
                assert_eq!(got, line, "{name}: {message}");
                assert!(message.contains(text), "{name}: {message}");
            }
            (None, Ok(o)) => {
                o.mesh.validate().unwrap();
                assert!(!o.warnings.is_empty(), "{name}: expected a warning");
                assert!(
                    o.warnings.iter().all(|w| w.contains(name)),
                    "{name}: {:?}",
                    o.warnings
                );
            }
            (e, r) => panic!("{name}: expected {e:?}, got {:?}", r.map(|o| o.warnings)),
        }
    }
    let nan = obj::load(&bad("nan_vertex.obj")).unwrap();
    assert!(
        nan.warnings.iter().any(|w| w.contains("nan_vertex.obj:3:")),
        "{:?}",
        nan.warnings
    );
    assert!(
        nan.warnings.iter().any(|w| w.contains("nan_vertex.obj:4:")),
        "{:?}",
        nan.warnings
    );
    assert_eq!(nan.mesh.triangles.len(), 2);
    assert!(nan.mesh.positions[2].x.is_nan());
    // A malformed MTL statement is a warning naming the MTL file and line
    // (issue 13 §2: the docs said so, the loader refused the model); the
    // value keeps its default.
    let broken = obj::load(&bad("broken_mtl.obj")).expect("an MTL problem is not an error");
    assert!(
        broken
            .warnings
            .iter()
            .any(|w| w.contains("broken.mtl:3: Kd needs 3 numbers") && w.contains("ignored")),
        "{:?}",
        broken.warnings
    );
    assert_eq!(broken.mesh.materials[0].kd, None);
    let missing = obj::load(&bad("missing_mtl.obj")).unwrap();
    assert!(missing
        .warnings
        .iter()
        .any(|w| w.contains("missing_mtl.obj:1:") && w.contains("does-not-exist.mtl")));
}

fn obj_text() -> impl Strategy<Value = String> {
    // Statements made of plausible and broken pieces.
    let token = prop::sample::select(vec![
        "v",
        "vt",
        "vn",
        "f",
        "l",
        "o",
        "g",
        "usemtl",
        "mtllib",
        "s",
        "#",
        "1",
        "2",
        "3",
        "-1",
        "-2",
        "0",
        "4",
        "1/1",
        "2/2/2",
        "3//3",
        "1/",
        "/",
        "//",
        "-1/-1/-1",
        "0.5",
        "-0.5",
        "nan",
        "inf",
        "1e39",
        "abc",
        "99999999999",
        "-9223372036854775808",
        "9223372036854775807",
        "1/2/3/4",
        "",
        " ",
        "\t",
    ]);
    let line = prop::collection::vec(token, 0..7).prop_map(|t| t.join(" "));
    prop::collection::vec(line, 0..25).prop_map(|l| l.join("\n"))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2048, ..ProptestConfig::default() })]

    #[test]
    fn never_panics_and_meshes_validate(text in obj_text()) {
        if let Ok(o) = obj::load_from_str(&text, Path::new("fuzz.obj"), None) {
            prop_assert!(o.mesh.validate().is_ok());
        }
    }

    #[test]
    fn valid_faces_always_load(n in 3usize..9, faces in prop::collection::vec(prop::collection::vec(-8i64..9, 3..7), 1..10)) {
        // Any face whose indices are in range (positive or negative) loads.
        let mut text = String::new();
        for i in 0..n {
            text += &format!("v {} {} {}\n", i as f32, (i * i) as f32 * 0.5, (i % 3) as f32);
        }
        let mut expect_ok = true;
        for f in &faces {
            text += "f";
            for &i in f {
                let ok = (i > 0 && i as usize <= n) || (i < 0 && (-i) as usize <= n);
                expect_ok &= ok;
                text += &format!(" {i}");
            }
            text += "\n";
        }
        let r = obj::load_from_str(&text, Path::new("gen.obj"), None);
        prop_assert_eq!(r.is_ok(), expect_ok, "{}", text);
        if let Ok(o) = r {
            let corners: usize = faces.iter().map(|f| f.len() - 2).sum();
            prop_assert_eq!(o.mesh.triangles.len(), corners);
            prop_assert!(o.mesh.validate().is_ok());
        }
    }
}

/// Issue 13 §2: MTL statements read but not used (`map_Ka`, `map_Ns`, …)
/// are named in one warning per file, with their lines; `illum` and `Ni`,
/// which nearly every exporter writes, are ignored quietly; a bare
/// `map_Kd` and `Kd a b c` are warnings, not errors.
#[test]
fn mtl_statements_not_used_are_named_once() {
    let mut files = gloss::resolve::Memory::new();
    files.insert(
        "m/t.obj",
        b"mtllib t.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n".to_vec(),
    );
    files.insert(
        "m/t.mtl",
        b"newmtl a\nKd a b c\nmap_Kd\nillum 2\nNi 1.45\nmap_Ka amb.png\nmap_Ns s1.png\nmap_Ns s2.png\nKs 0.2 0.2 0.2\n".to_vec(),
    );
    let o = obj::load_in(&files, std::path::Path::new("m/t.obj")).expect("loads");
    let w = o.warnings.join("\n");
    assert!(
        w.contains("t.mtl:2: Kd: 'a' is not a number; the statement is ignored"),
        "{w}"
    );
    assert!(
        w.contains("t.mtl:3: map_Kd without a file name; the statement is ignored"),
        "{w}"
    );
    assert!(
        w.contains("statements Gloss reads but does not use, ignored: map_Ka (line 6), map_Ns (2 lines from 7)"),
        "{w}"
    );
    assert!(!w.contains("illum") && !w.contains("Ni"), "{w}");
    let m = &o.mesh.materials[0];
    assert_eq!((m.kd, m.ks), (None, Some(glam::Vec3::splat(0.2))));
}

/// Issue 13 §3: MTL texture options by the spec's arities: `-s` and `-o`
/// take one to three numbers (here two), `-clamp` and `-bm` one, `-mm` two;
/// what follows is the file name, spaces and all.
#[test]
fn mtl_texture_options_take_the_specs_arities() {
    let mut files = gloss::resolve::Memory::new();
    files.insert(
        "m/t.obj",
        b"mtllib t.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n".to_vec(),
    );
    files.insert(
        "m/t.mtl",
        b"newmtl a\nmap_Kd -s 2 2 -clamp on -mm 0 1 my tex.png\nmap_Ks -o 0.5 spec.png\nbump -bm 0.3 -s 1 2 3 h.png\n".to_vec(),
    );
    let o = obj::load_in(&files, std::path::Path::new("m/t.obj")).expect("loads");
    let m = &o.mesh.materials[0];
    assert_eq!(m.map_kd.as_deref(), Some("my tex.png"));
    assert_eq!(m.map_kd_options, "-s 2 2 -clamp on -mm 0 1");
    assert_eq!(m.map_ks.as_deref(), Some("spec.png"));
    assert_eq!(m.map_ks_options, "-o 0.5");
    assert_eq!(m.map_bump.as_deref(), Some("h.png"));
    assert_eq!(m.map_bump_options, "-bm 0.3 -s 1 2 3");
}

/// Issue 13 §2: `v x y z w` is divided by w (the OBJ format's rational
/// form), which many loaders do not do: it was silent, it is a warning now,
/// naming the first such line and the count. w = 1 stays quiet.
#[test]
fn vertex_weights_are_divided_and_said() {
    let o = obj::load_from_str(
        "v 0 0 0 1\nv 2 0 0 2\nv 0 4 0 2\nf 1 2 3\n",
        "w.obj".as_ref(),
        None,
    )
    .unwrap();
    assert_eq!(o.mesh.positions[1], glam::Vec3::new(1.0, 0.0, 0.0));
    assert_eq!(o.mesh.positions[2], glam::Vec3::new(0.0, 2.0, 0.0));
    assert!(
        o.warnings
            .iter()
            .any(|w| w.contains("w.obj:2: 2 vertex(es) have a weight w other than 1")),
        "{:?}",
        o.warnings
    );
    let plain = obj::load_from_str(
        "v 0 0 0 1\nv 1 0 0 1\nv 0 1 0\nf 1 2 3\n",
        "p.obj".as_ref(),
        None,
    )
    .unwrap();
    assert!(plain.warnings.is_empty(), "{:?}", plain.warnings);
}
