//! The scene-file loader: the documented example loads to known values in
//! both formats, and every broken file in tests/data/bad_scenes/ is reported
//! at its exact line and column with its key path (and a "did you mean").

use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::{Mat4, Quat, Vec2, Vec3, Vec4};
use gloss::scene_file::{self, Format, MeshSource, SceneDescription};
use gloss::Error;
use gloss::Shape;
use gloss::{
    Camera, Cull, Encoding, Interpolation, Light, LightingModel, Material, NormalOptions,
    NormalSource, Projection, Shading,
};
use gloss::{Mesh, MtlMaterial};

fn data(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(rel)
}

fn parse_file(path: &Path) -> gloss::Result<SceneDescription> {
    let text = std::fs::read_to_string(path).expect("test file readable");
    scene_file::parse(&text, Format::from_path(path), path)
}

fn parse_str(text: &str) -> gloss::Result<SceneDescription> {
    scene_file::parse(text, Format::Toml, Path::new("/scenes/test.toml"))
}

fn parse_err(text: &str) -> (usize, usize, String) {
    match parse_str(text) {
        Err(Error::Scene {
            line,
            column,
            message,
            ..
        }) => (line, column, message),
        Err(e) => panic!("expected a scene error, got {e}"),
        Ok(_) => panic!("expected an error for:\n{text}"),
    }
}

fn approx_mat(a: Mat4, b: Mat4) -> bool {
    a.abs_diff_eq(b, 1e-5)
}

fn approx_vec(a: Vec3, b: Vec3) -> bool {
    a.abs_diff_eq(b, 1e-5)
}

// ------------------------------------------------------------------ broken files

/// (file, line, column, substrings the message must contain).
const BAD: &[(&str, usize, usize, &[&str])] = &[
    ("syntax_error.toml", 3, 10, &["TOML syntax error"]),
    (
        "unknown_key_near.toml",
        3,
        24,
        &["\"shinyness\": unknown key in objects[0].material; did you mean \"shininess\"?"],
    ),
    (
        "unknown_key_far.toml",
        3,
        1,
        &[
            "\"sparkle\": unknown key in render",
            "valid keys: width, height, background, threads, encoding",
        ],
    ),
    (
        "wrong_type.toml",
        5,
        6,
        &["objects[0].material.kd: expected a number or an array of 3 numbers, found a string"],
    ),
    (
        "bad_enum.toml",
        3,
        11,
        &[
            "objects[0].shading",
            "\"gourad\"",
            "did you mean \"gouraud\"?",
            "constant, flat, gouraud, phong",
        ],
    ),
    (
        "width_zero.toml",
        2,
        9,
        &["render.width", "between 1 and 16384", "found 0"],
    ),
    (
        "width_too_big.toml",
        2,
        9,
        &["render.width", "between 1 and 16384", "found 20000"],
    ),
    (
        "too_many_pixels.toml",
        2,
        1,
        &["render: 16384x16384 is over the limit of 67108864 pixels"],
    ),
    (
        "width_fraction.toml",
        2,
        9,
        &["render.width: expected an integer, found 800.5"],
    ),
    (
        "inf_fov.toml",
        3,
        7,
        &["camera.fov: must be a finite number, found 1e999"],
    ),
    (
        "nan_color.toml",
        3,
        13,
        &["lights[0].color[1]: must be a finite number, found nan"],
    ),
    (
        "negative_shininess.toml",
        3,
        26,
        &["objects[0].material.shininess: must be ≥ 0, found -4"],
    ),
    (
        "negative_color.toml",
        3,
        19,
        &["objects[0].material.kd", "≥ 0"],
    ),
    (
        "missing_mesh.toml",
        4,
        1,
        &["objects[0]: missing key \"mesh\""],
    ),
    (
        "unknown_shape.toml",
        2,
        18,
        &[
            "objects[0].mesh.shape",
            "\"teapott\"",
            "did you mean \"teapot\"?",
            "uv_sphere",
        ],
    ),
    (
        "unknown_shape_far.toml",
        2,
        18,
        &["objects[0].mesh.shape: unknown value \"sphere\"; did you mean \"uv_sphere\" or \"icosphere\"? (valid values: teapot, uv_sphere"],
    ),
    (
        "mesh_file_table.toml",
        2,
        10,
        &["\"file\": a mesh file is given as the path itself: objects[0].mesh = \"model.obj\""],
    ),
    (
        "shape_param_typo.toml",
        2,
        26,
        &["\"sise\": unknown key in objects[0].mesh; did you mean \"size\"?"],
    ),
    (
        "shape_segments_low.toml",
        2,
        42,
        &["objects[0].mesh.segments: must be between 3 and 4096, found 2"],
    ),
    (
        "matrix_and_translate.toml",
        6,
        1,
        &[
            "objects[0].transform",
            "either matrix or translate/rotate/scale, not both",
        ],
    ),
    (
        "singular_matrix.toml",
        3,
        24,
        &["objects[0].transform.matrix", "singular"],
    ),
    (
        "not_affine.toml",
        3,
        67,
        &["objects[0].transform.matrix[3]", "[0, 0, 0, 1]"],
    ),
    (
        "zero_scale.toml",
        3,
        23,
        &["objects[0].transform.scale", "singular"],
    ),
    (
        "eye_equals_target.toml",
        3,
        10,
        &["camera.target", "eye and target are the same point"],
    ),
    (
        "up_parallel.toml",
        4,
        6,
        &["camera.up", "parallel to the view direction"],
    ),
    (
        "fov_180.toml",
        2,
        7,
        &["camera.fov", "between 0 and 180", "found 180"],
    ),
    (
        "far_before_near.toml",
        3,
        7,
        &["camera.far", "greater than near"],
    ),
    (
        "near_zero.toml",
        2,
        8,
        &["camera.near: must be > 0 for a perspective camera"],
    ),
    (
        "ortho_missing_height.toml",
        1,
        1,
        &["camera: missing key \"height\""],
    ),
    (
        "ortho_with_fov.toml",
        4,
        7,
        &["camera.fov", "only a perspective camera"],
    ),
    (
        "zero_direction.toml",
        3,
        13,
        &["lights[0].direction: must be a non-zero direction"],
    ),
    (
        "light_wrong_key.toml",
        3,
        1,
        &["\"direction\": unknown key in lights[0] (a point light; valid keys: type, position"],
    ),
    (
        "light_bad_type.toml",
        2,
        8,
        &[
            "lights[0].type: unknown value \"torch\"",
            "ambient, directional, point, spot",
        ],
    ),
    (
        "light_missing_type.toml",
        1,
        1,
        &["lights[0]: missing key \"type\""],
    ),
    (
        "lights_not_array.toml",
        1,
        1,
        &["lights: expected an array of tables ([[lights]]), found a table"],
    ),
    (
        "camara.toml",
        4,
        2,
        &["\"camara\": unknown key in the top-level table; did you mean \"camera\"?"],
    ),
    (
        "duplicate_key.toml",
        4,
        1,
        &["TOML syntax error: duplicate key \"eye\""],
    ),
    ("not_utf8.toml", 3, 6, &["not UTF-8 text: byte 0x", "at offset"]),
    (
        "syntax_error.json",
        2,
        29,
        &["JSON syntax error: trailing comma"],
    ),
    (
        "wrong_type.json",
        5,
        27,
        &["objects[1].material.kd: expected a number or an array of 3 numbers, found a string"],
    ),
    ("duplicate_key.json", 2, 29, &["duplicate key \"width\""]),
    (
        "unknown_key.json",
        2,
        33,
        &["\"fvo\": unknown key in camera; did you mean \"fov\"?"],
    ),
    (
        "null_value.json",
        2,
        24,
        &["render.width: expected an integer, found null"],
    ),
    // Textures (docs/scene-format.md, "Textures").
    (
        "texture_unknown_key.toml",
        3,
        37,
        &["\"filtr\": unknown key in objects[0].texture; did you mean \"filter\"?"],
    ),
    (
        "texture_key_typo.toml",
        3,
        1,
        &["\"specular_textrue\": unknown key in objects[0]; did you mean \"specular_texture\"?"],
    ),
    (
        "texture_bad_filter.toml",
        6,
        10,
        &["objects[0].texture.filter: unknown value \"trilnear\"; did you mean \"trilinear\"?"],
    ),
    (
        "texture_image_and_procedural.toml",
        6,
        1,
        &["objects[0].texture: give either image or procedural, not both"],
    ),
    (
        "texture_no_source.toml",
        3,
        11,
        &["objects[0].texture: missing key \"image\" (or \"procedural\""],
    ),
    (
        "texture_bad_procedural.toml",
        3,
        26,
        &["objects[0].texture.procedural: unknown name \"chekcer\"; did you mean \"checker\"?"],
    ),
    (
        "texture_bad_param.toml",
        6,
        27,
        &["\"sqaures_v\": unknown key in objects[0].texture.params (a checker texture); did you mean \"squares_v\"?"],
    ),
    (
        "texture_param_out_of_range.toml",
        6,
        10,
        &["objects[0].texture.params: checker: squares_u = 0"],
    ),
    (
        "texture_size_with_image.toml",
        3,
        40,
        &["objects[0].texture.size: only a procedural texture has a size"],
    ),
    (
        "texture_color_space_procedural.toml",
        3,
        48,
        &["objects[0].texture.color_space: a procedural texture is linear already"],
    ),
    (
        "texture_bad_wrap.toml",
        3,
        40,
        &["objects[0].texture.wrap: unknown value \"clmap\"; did you mean \"clamp\"?"],
    ),
    (
        "texture_mapping_string.toml",
        3,
        43,
        &["objects[0].texture.mapping: \"sphere\" is a surface: write mapping = { surface = \"sphere\" }"],
    ),
    (
        "texture_bad_via.toml",
        6,
        39,
        &["objects[0].texture.mapping.via: unknown value \"reflexion\"; did you mean \"reflection\"?"],
    ),
    (
        "texture_mapping_unknown_key.toml",
        6,
        33,
        &["\"center\": unknown key in objects[0].texture.mapping; did you mean \"centre\"?"],
    ),
    (
        "texture_blend_not_box.toml",
        6,
        43,
        &["objects[0].texture.mapping.blend: only a box mapping blends"],
    ),
    (
        "texture_axes_not_orthogonal.toml",
        6,
        39,
        &["objects[0].texture.mapping.axes: axis y = [1, 1, 0] is not of unit length"],
    ),
    (
        "texture_zero_size.toml",
        6,
        40,
        &["objects[0].texture.mapping.size: the radius must be > 0, found 0"],
    ),
    (
        "texture_anisotropy_range.toml",
        6,
        18,
        &["objects[0].specular_texture.max_anisotropy: must be between 1 and 64, found 100"],
    ),
    (
        "texture_limits_unknown_key.toml",
        3,
        38,
        &["\"max_byte\": unknown key in render.texture_limits; did you mean \"max_bytes\"?"],
    ),
    (
        "texture_limits_zero.toml",
        2,
        32,
        &["render.texture_limits.max_width: must be between 1 and 65536, found 0"],
    ),
    (
        "miss_color_negative.toml",
        3,
        35,
        &["objects[0].material.miss_color: colour channels must be ≥ 0"],
    ),
    // Bump, normal and environment mapping (docs/scene-format.md).
    (
        "bump_unknown_key.toml",
        3,
        33,
        &["\"strenght\": unknown key in objects[0].bump; did you mean \"strength\"?"],
    ),
    (
        "bump_bad_space.toml",
        6,
        9,
        &["objects[0].bump.space: unknown value \"world\"", "surface, texel"],
    ),
    (
        "normal_map_scale_array.toml",
        3,
        41,
        &["objects[0].normal_map.scale", "uv_scale = [su, sv]"],
    ),
    (
        "reflection_bad_combine.toml",
        3,
        49,
        &["objects[0].reflection.combine", "did you mean \"mix\"?", "add, mix, multiply"],
    ),
    (
        "reflection_env_string.toml",
        3,
        30,
        &["objects[0].reflection.environment", "did you mean \"scene\"?"],
    ),
    (
        "reflection_face_size_with_map.toml",
        6,
        13,
        &["objects[0].reflection.face_size: only a cube map made from the scene"],
    ),
    (
        "reflection_face_size_zero.toml",
        3,
        51,
        &["objects[0].reflection.face_size: must be between 1 and 2048, found 0"],
    ),
    (
        "reflection_face_size_too_big.toml",
        3,
        51,
        &["objects[0].reflection.face_size: must be between 1 and 2048, found 4096"],
    ),
    (
        "reflection_reflectivity_range.toml",
        3,
        54,
        &["objects[0].reflection.reflectivity: every channel must be between 0 and 1"],
    ),
    (
        "reflection_missing_environment.toml",
        4,
        1,
        &["objects[0].reflection: missing key \"environment\""],
    ),
    (
        "reflection_unknown_key.toml",
        3,
        39,
        &["\"reflectivty\": unknown key in objects[0].reflection; did you mean \"reflectivity\"?"],
    ),
    (
        "reflection_unknown_key.json",
        5,
        47,
        &["\"combin\": unknown key in objects[0].reflection; did you mean \"combine\"?"],
    ),
    (
        "env_two_kinds.toml",
        2,
        32,
        &["render.environment: give exactly one of cube, cross, sphere, cylinder and procedural"],
    ),
    (
        "env_no_kind.toml",
        3,
        1,
        &["render.environment: missing key \"cube\""],
    ),
    (
        "env_unknown_key.toml",
        2,
        17,
        &["\"spher\": unknown key in render.environment; did you mean \"sphere\"?"],
    ),
    (
        "env_bad_color_space.toml",
        2,
        51,
        &["render.environment.color_space", "did you mean \"srgb\"?"],
    ),
    (
        "env_not_a_table.toml",
        2,
        15,
        &["render.environment: expected an environment table", "found a string"],
    ),
    (
        "env_procedural_unknown.toml",
        2,
        30,
        &["render.environment.procedural: unknown name \"skye\"; did you mean \"sky\"?"],
    ),
    (
        "env_procedural_and_sphere.toml",
        2,
        37,
        &["render.environment: give exactly one of cube, cross, sphere, cylinder and procedural"],
    ),
    (
        "env_procedural_bad_param.toml",
        6,
        10,
        &["objects[0].reflection.environment.params: sky: sun_elevation = 120, must be in [-90, 90]"],
    ),
    (
        "bounces_too_many.toml",
        2,
        11,
        &["render.bounces: must be between 1 and 8, found 9"],
    ),
];

/// Files whose mistake is only found when the mesh is loaded.
const BAD_AT_LOAD: &[&str] = &[
    "missing_mesh_file.toml",
    "broken_obj.toml",
    "texture_uv_without_uvs.toml",
    "texture_missing_image.toml",
    "env_missing_file.toml",
    "gltf_missing_file.toml",
    "normal_map_without_uvs.toml",
];

#[test]
fn bad_scenes_report_file_line_column_and_key() {
    let mut failures = Vec::new();
    for (name, line, column, needles) in BAD {
        let path = data("bad_scenes").join(name);
        match scene_file::load(&path) {
            Err(Error::Scene {
                file: f,
                line: l,
                column: c,
                message,
            }) => {
                if f != path
                    || l != *line
                    || c != *column
                    || !needles.iter().all(|n| message.contains(n))
                {
                    failures.push(format!(
                        "{name}: got {}:{l}:{c}: {message}\n   want line {line}, column {column}, containing {needles:?}",
                        f.display()
                    ));
                }
            }
            Err(e) => failures.push(format!("{name}: not a scene error: {e}")),
            Ok(_) => failures.push(format!("{name}: loaded without an error")),
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn bad_scene_corpus_is_fully_listed() {
    let mut files: Vec<String> = std::fs::read_dir(data("bad_scenes"))
        .expect("bad_scenes exists")
        .map(|e| {
            e.expect("dir entry")
                .file_name()
                .to_string_lossy()
                .into_owned()
        })
        .filter(|n| n.ends_with(".toml") || n.ends_with(".json"))
        .collect();
    files.sort();
    let listed: Vec<&str> = BAD
        .iter()
        .map(|b| b.0)
        .chain(BAD_AT_LOAD.iter().copied())
        .collect();
    for f in &files {
        assert!(
            listed.contains(&f.as_str()),
            "{f} is in bad_scenes/ but not checked"
        );
    }
    assert!(files.len() >= 15);
}

#[test]
fn bad_scenes_parse_errors_do_not_need_meshes() {
    // The same errors come out of `parse`, which opens no file.
    for (name, line, column, _) in BAD.iter().filter(|b| b.0 != "not_utf8.toml") {
        let path = data("bad_scenes").join(name);
        match parse_file(&path) {
            Err(Error::Scene {
                line: l, column: c, ..
            }) => assert_eq!((l, c), (*line, *column), "{name}"),
            other => panic!("{name}: {other:?}"),
        }
    }
    // The load-time ones parse cleanly.
    for name in BAD_AT_LOAD {
        parse_file(&data("bad_scenes").join(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
}

#[test]
fn missing_mesh_file_is_reported_at_the_mesh_key() {
    let path = data("bad_scenes/missing_mesh_file.toml");
    match scene_file::load(&path) {
        Err(Error::Scene {
            file: f,
            line,
            column,
            message,
        }) => {
            assert_eq!((f, line, column), (path.clone(), 3, 8));
            assert!(
                message.starts_with("objects[0].mesh: cannot load the mesh"),
                "{message}"
            );
            assert!(message.contains("exist.obj"), "{message}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn broken_obj_names_the_scene_position_and_the_obj_line() {
    let path = data("bad_scenes/broken_obj.toml");
    match scene_file::load(&path) {
        Err(Error::Scene {
            line,
            column,
            message,
            ..
        }) => {
            assert_eq!((line, column), (5, 8));
            assert!(
                message.starts_with("objects[1].mesh: cannot load the mesh"),
                "{message}"
            );
            // The OBJ's own file and line (the face with index 7 is on line 3).
            assert!(message.contains("broken.obj:3"), "{message}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn loader_errors_are_wrapped_with_both_positions() {
    let text = "[[objects]]\nmesh = { shape = \"cube\" }\n[[objects]]\nname = \"b\"\nmesh = \"models/b.obj\"\n";
    let desc = parse_str(text).expect("parses");
    let err = desc
        .build_with(|src| match src {
            MeshSource::Shape(_) | MeshSource::Mesh(_) => Ok((tri_mesh(), Vec::new())),
            MeshSource::File(p) | MeshSource::Gltf(p) => Err(Error::Mesh {
                file: p.clone(),
                line: 12,
                message: "bad face".into(),
            }),
        })
        .expect_err("the loader fails");
    match err {
        Error::Scene {
            file: f,
            line,
            column,
            message,
        } => {
            assert_eq!(
                (f.as_path(), line, column),
                (Path::new("/scenes/test.toml"), 5, 8)
            );
            assert!(message.contains("objects[1].mesh"), "{message}");
            assert!(
                message.contains("/scenes/models/b.obj:12: bad face"),
                "{message}"
            );
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn an_invalid_mesh_from_a_loader_is_an_error_not_a_panic() {
    let desc = parse_str("[[objects]]\nmesh = \"x.obj\"\n").expect("parses");
    let mut bad = tri_mesh().into_parts();
    bad.triangles[0] = [0, 1, 99];
    let err = desc
        .build_with(|_| Ok((Mesh::new(bad.clone())?, Vec::new())))
        .expect_err("invalid");
    assert!(err.to_string().contains("triangle 0"), "{err}");
    assert!(
        matches!(&err, Error::Scene { line: 2, column: 8, message, .. } if message.contains("objects[0].mesh")),
        "{err}"
    );
}

// ------------------------------------------------------------------ unknown keys, did you mean

#[test]
fn did_you_mean_only_when_close() {
    let (_, _, m) = parse_err("[[lights]]\ntype = \"ambient\"\ncolr = 1\n");
    assert!(m.contains("did you mean \"color\"?"), "{m}");
    let (_, _, m) = parse_err("[render]\nxyz = 1\n");
    assert!(
        !m.contains("did you mean") && m.contains("valid keys"),
        "{m}"
    );
    // Transposition counts as one edit.
    let (_, _, m) = parse_err("[[objects]]\nmesh = \"a.obj\"\nshading = \"phnog\"\n");
    assert!(m.contains("did you mean \"phong\"?"), "{m}");
    // Case is ignored when suggesting, but not when matching.
    let (_, _, m) = parse_err("[render]\nencoding = \"SRGB\"\n");
    assert!(m.contains("did you mean \"srgb\"?"), "{m}");
    // A short word far from everything gets the list instead.
    let (l, c, m) = parse_err("[[objects]]\nmesh = \"a.obj\"\ncull = \"all\"\n");
    assert_eq!((l, c), (3, 8));
    assert!(
        !m.contains("did you mean") && m.contains("back, front, none"),
        "{m}"
    );
}

/// A word that is part of valid names is pointed at them (issue 13: `shape
/// = "sphere"` got no suggestion), and the command's `flat` is a scene word
/// too (issue 13: `--shading flat` worked, `shading = "flat"` was refused).
#[test]
fn did_you_mean_names_the_values_a_word_is_part_of() {
    let (l, c, m) = parse_err("[[objects]]\nmesh = { shape = \"sphere\" }\n");
    assert_eq!((l, c), (2, 18));
    assert!(
        m.contains("did you mean \"uv_sphere\" or \"icosphere\"?"),
        "{m}"
    );
    // Too short to be a part: the list alone.
    let (_, _, m) = parse_err("[[objects]]\nmesh = { shape = \"on\" }\n");
    assert!(
        !m.contains("did you mean") && m.contains("valid values"),
        "{m}"
    );
    let scene = parse_str("[[objects]]\nmesh = \"a.obj\"\nshading = \"flat\"\n").unwrap();
    assert_eq!(scene.objects[0].shading, Shading::Constant);
}

#[test]
fn dotted_and_nested_keys_have_paths() {
    let (l, c, m) = parse_err("[[objects]]\nmesh = \"a.obj\"\nmaterial.kd = [1, 2]\n");
    assert_eq!((l, c), (3, 15));
    assert!(m.starts_with("objects[0].material.kd: expected a number or an array of 3 numbers, found an array of 2 values"), "{m}");
    let (l, c, m) = parse_err("[[objects]]\nmesh = \"a.obj\"\ntransform = { matrix = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, \"x\"], [0, 0, 0, 1]] }\n");
    assert_eq!((l, c), (3, 63));
    assert!(
        m.starts_with("objects[0].transform.matrix[2][3]: expected a number, found a string"),
        "{m}"
    );
}

/// Issue 13: a JSON scene with a UTF-8 byte-order mark was a syntax error
/// at 1:1 (TOML already read one). Errors after it keep their positions.
#[test]
fn json_scene_with_a_byte_order_mark_is_read() {
    let text = "\u{feff}{\"objects\": [{\"mesh\": {\"shape\": \"cube\"}}]}";
    let d = scene_file::parse(text, Format::Json, Path::new("bom.json")).expect("parses");
    assert_eq!(d.objects.len(), 1);
    let text = "\u{feff}{\n  \"render\": {\"width\": \"wide\"}\n}";
    match scene_file::parse(text, Format::Json, Path::new("bom.json")) {
        Err(Error::Scene { line, column, .. }) => assert_eq!((line, column), (2, 23)),
        other => panic!("expected a scene error, got {other:?}"),
    }
}

#[test]
fn json_schema_errors_have_positions() {
    let text =
        "{\n  \"lights\": [\n    {\"type\": \"point\", \"position\": [0, 1, \"2\"]}\n  ]\n}\n";
    match scene_file::parse(text, Format::Json, Path::new("s.json")) {
        Err(Error::Scene {
            line,
            column,
            message,
            ..
        }) => {
            assert_eq!((line, column), (3, 42));
            assert!(
                message.starts_with("lights[0].position[2]: expected a number, found a string"),
                "{message}"
            );
        }
        other => panic!("{other:?}"),
    }
    // 1e999 cannot be written in JSON: serde_json refuses it as out of range.
    match scene_file::parse(
        "{\"camera\": {\"fov\": 1e999}}",
        Format::Json,
        Path::new("s.json"),
    ) {
        Err(Error::Scene {
            line: 1,
            column,
            message,
            ..
        }) => {
            assert!(
                column > 1 && message.contains("JSON syntax error"),
                "{message}"
            )
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn toml_inf_and_nan_literals_are_rejected() {
    let (l, c, m) = parse_err("[camera]\nnear = inf\n");
    assert_eq!((l, c), (2, 8));
    assert!(
        m.contains("camera.near: must be a finite number, found inf"),
        "{m}"
    );
    let (_, _, m) = parse_err("[[objects]]\nmesh = \"a.obj\"\nmaterial = { shininess = nan }\n");
    assert!(
        m.contains("objects[0].material.shininess: must be a finite number"),
        "{m}"
    );
    // A value that is finite as f64 but not as f32.
    let (_, _, m) = parse_err("[camera]\nfar = 1e300\n");
    assert!(m.contains("camera.far: must be a finite number"), "{m}");
}

#[test]
fn oversized_scene_text_is_refused() {
    let text = " ".repeat(64 * 1024 * 1024 + 1);
    assert!(matches!(parse_str(&text), Err(Error::Limit(_))));
}

#[test]
fn missing_scene_file_is_an_io_error() {
    assert!(matches!(
        scene_file::load(&data("scenes/no_such_scene.toml")),
        Err(Error::Io { .. })
    ));
}

// ------------------------------------------------------------------ the example

fn expected_camera() -> Camera {
    Camera {
        eye: Vec3::new(0.0, 2.0, 6.0),
        target: Vec3::new(0.0, 0.5, 0.0),
        up: Vec3::Y,
        projection: Projection::Perspective { fov_y_deg: 40.0 },
        near: 0.1,
        far: 100.0,
    }
}

#[test]
fn example_parses_to_the_documented_values() {
    let path = data("scenes/example.toml");
    let d = parse_file(&path).expect("the example parses");

    let s = &d.settings;
    assert_eq!(
        (s.width, s.height, s.threads, s.encoding),
        (640, 480, 0, Encoding::Srgb)
    );
    assert_eq!(s.background, [0.05, 0.05, 0.06, 1.0]);

    assert_eq!(d.camera, expected_camera());
    // The view matrix puts the eye at the origin, looking down −z at the target.
    let v = d.camera.view_from_world();
    assert!(approx_vec(v.transform_point3(d.camera.eye), Vec3::ZERO));
    let dist = (d.camera.target - d.camera.eye).length();
    assert!(approx_vec(
        v.transform_point3(d.camera.target),
        Vec3::new(0.0, 0.0, -dist)
    ));
    let p = d.camera.clip_from_view(640.0 / 480.0);
    let t = 1.0 / 20f32.to_radians().tan();
    assert!((p.y_axis.y - t).abs() < 1e-5 && (p.x_axis.x - t * 0.75).abs() < 1e-5);

    // Light colours are already multiplied by their intensity.
    assert_eq!(d.lights.len(), 3);
    match d.lights[0] {
        Light::Ambient { color } => assert!(approx_vec(color, Vec3::splat(0.2))),
        other => panic!("{other:?}"),
    }
    match d.lights[1] {
        Light::Directional {
            direction, color, ..
        } => {
            assert_eq!(direction, Vec3::splat(-1.0));
            assert!(approx_vec(color, Vec3::new(0.5, 0.45, 0.4)));
        }
        other => panic!("{other:?}"),
    }
    match d.lights[2] {
        Light::Point {
            position,
            color,
            attenuation,
            ..
        } => {
            assert_eq!(position, Vec3::new(3.0, 4.0, 5.0));
            assert_eq!(color, Vec3::splat(2.0));
            assert_eq!(attenuation, [1.0, 0.0, 0.01]);
        }
        other => panic!("{other:?}"),
    }

    let names: Vec<&str> = d.objects.iter().map(|o| o.name.as_str()).collect();
    assert_eq!(names, ["teapot", "floor", "triangle", "marker"]);
    let [teapot, floor, tri, marker] = &d.objects[..] else {
        panic!("four objects")
    };

    assert_eq!(teapot.mesh, MeshSource::Shape(Shape::Teapot { level: 8 }));
    assert!(approx_mat(
        teapot.world_from_object,
        Mat4::from_rotation_y(30f32.to_radians())
    ));
    let m = teapot.material.as_ref().expect("teapot material");
    assert_eq!(m.ka, Vec3::splat(0.1));
    assert_eq!(m.kd, Vec3::new(0.8, 0.3, 0.2));
    assert_eq!(m.ks, Vec3::splat(0.5));
    assert_eq!(m.shininess, 64.0);
    assert_eq!(m.emission, Vec3::ZERO);
    assert_eq!(m.model, LightingModel::Blinn);
    assert_eq!(teapot.shading, Shading::Phong);
    assert_eq!(teapot.normals, NormalOptions::default());
    assert_eq!(
        (teapot.cull, teapot.interpolation),
        (Cull::Back, Interpolation::Perspective)
    );

    assert_eq!(
        floor.mesh,
        MeshSource::Shape(Shape::Plane {
            size: 10.0,
            subdivisions: 4
        })
    );
    assert_eq!(floor.world_from_object, Mat4::IDENTITY);
    let fm = floor.material.as_ref().expect("floor material");
    // Keys left out of a material come from Material::default().
    assert_eq!(
        (fm.kd, fm.ks, fm.ka, fm.shininess),
        (Vec3::splat(0.6), Vec3::ZERO, Vec3::splat(0.1), 32.0)
    );
    assert_eq!(floor.shading, Shading::Gouraud);

    // Relative to the scene file's folder.
    assert_eq!(tri.mesh, MeshSource::File(data("scenes/tri.obj")));
    assert_eq!((tri.mesh_location.line, tri.mesh_location.column), (53, 8));
    assert_eq!(tri.mesh_location.key, "objects[2].mesh");
    assert!(tri.material.is_none());
    // scale (1, 2, 1), then 90° about x, then translate (2, 1, 0).
    let want = Mat4::from_scale_rotation_translation(
        Vec3::new(1.0, 2.0, 1.0),
        Quat::from_rotation_x(90f32.to_radians()),
        Vec3::new(2.0, 1.0, 0.0),
    );
    assert!(approx_mat(tri.world_from_object, want));
    assert!(approx_vec(
        tri.world_from_object.transform_point3(Vec3::Y),
        Vec3::new(2.0, 1.0, 2.0)
    ));
    assert_eq!(
        tri.normals,
        NormalOptions {
            source: NormalSource::Angle,
            crease_deg: Some(30.0)
        }
    );
    assert_eq!(
        (tri.cull, tri.interpolation, tri.shading),
        (Cull::None, Interpolation::Screen, Shading::Phong)
    );

    assert_eq!(marker.mesh, MeshSource::Shape(Shape::Cube { size: 0.2 }));
    // Row-major rows, column vectors: the last column is the translation.
    assert_eq!(
        marker.world_from_object.w_axis,
        Vec4::new(-2.0, 0.1, 0.0, 1.0)
    );
    assert_eq!(
        marker.world_from_object,
        Mat4::from_translation(Vec3::new(-2.0, 0.1, 0.0))
    );
    assert_eq!(
        marker.material.as_ref().map(|m| m.emission),
        Some(Vec3::new(1.0, 1.0, 0.2))
    );
    assert_eq!(marker.shading, Shading::Constant);
}

fn assert_same_description(a: &SceneDescription, b: &SceneDescription) {
    assert_eq!(a.settings, b.settings);
    assert_eq!(a.camera, b.camera);
    assert_eq!(a.lights, b.lights);
    assert_eq!(a.objects.len(), b.objects.len());
    for (x, y) in a.objects.iter().zip(&b.objects) {
        assert_eq!(x.name, y.name);
        assert_eq!(x.mesh, y.mesh);
        assert_eq!(x.world_from_object, y.world_from_object, "{}", x.name);
        assert_eq!(x.material, y.material, "{}", x.name);
        assert_eq!(x.normals, y.normals);
        assert_eq!(
            (x.shading, x.cull, x.interpolation),
            (y.shading, y.cull, y.interpolation)
        );
    }
}

#[test]
fn the_documented_example_is_the_tested_one() {
    let doc = std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../docs/scene-format.md"),
    )
    .expect("docs/scene-format.md");
    let start = doc.find("```toml\n").expect("a toml block") + "```toml\n".len();
    let len = doc[start..].find("```").expect("closed");
    let example = std::fs::read_to_string(data("scenes/example.toml")).expect("example");
    assert_eq!(
        &doc[start..start + len],
        example,
        "docs/scene-format.md and tests/data/scenes/example.toml differ"
    );
}

#[test]
fn example_json_equals_example_toml() {
    let t = parse_file(&data("scenes/example.toml")).expect("toml");
    let j = parse_file(&data("scenes/example.json")).expect("json");
    assert_same_description(&t, &j);
    assert_eq!(j.objects[2].mesh_location.file, data("scenes/example.json"));
}

/// A one-triangle mesh without materials.
fn tri_mesh() -> Mesh {
    Mesh::from_triangles(
        "tri",
        vec![Vec3::ZERO, Vec3::X, Vec3::Y],
        Vec::new(),
        vec![Vec2::ZERO, Vec2::X, Vec2::Y],
        vec![[0, 1, 2]],
    )
    .unwrap()
}

/// Two triangles in material slots 0 and 2 of a mesh with two MTL materials.
fn mtl_mesh() -> Mesh {
    let mut m = Mesh::from_triangles(
        "mtl",
        vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z],
        Vec::new(),
        Vec::new(),
        vec![[0, 1, 2], [0, 2, 3]],
    )
    .unwrap()
    .into_parts();
    m.triangle_material = vec![0, 2];
    m.materials = vec![
        MtlMaterial {
            name: "red".into(),
            ka: Some(Vec3::new(0.05, 0.0, 0.0)),
            kd: Some(Vec3::new(0.9, 0.1, 0.1)),
            ks: Some(Vec3::splat(0.4)),
            ns: Some(20.0),
            ..Default::default()
        },
        MtlMaterial {
            name: "glow".into(),
            ke: Some(Vec3::ONE),
            ns: Some(-1.0),
            ..Default::default()
        },
    ];
    Mesh::new(m).unwrap()
}

#[test]
fn example_builds_with_a_stub_loader() {
    let d = parse_file(&data("scenes/example.toml")).expect("parses");
    let mut calls = Vec::new();
    let loaded = d
        .build_with(|src| {
            calls.push(src.clone());
            match src {
                MeshSource::File(_) => Ok((mtl_mesh(), vec!["tri.mtl: a warning".to_string()])),
                MeshSource::Shape(_) | MeshSource::Gltf(_) | MeshSource::Mesh(_) => {
                    Ok((tri_mesh(), Vec::new()))
                }
            }
        })
        .expect("builds");
    assert_eq!(calls.len(), 4);
    let s = &loaded.scene;
    assert_eq!(s.camera, expected_camera());
    assert_eq!(s.objects.len(), 4);

    // A `material` key overrides every slot.
    let teapot = &s.objects[0];
    assert_eq!(teapot.materials.len(), 1);
    assert_eq!(teapot.materials[0].model, LightingModel::Blinn);

    // Without one, one material per slot from the MTL (slot 2 has no MTL entry: default).
    let tri = &s.objects[2];
    assert_eq!(tri.materials.len(), 3);
    let red = &tri.materials[0];
    assert_eq!(red.name, "red");
    assert_eq!(
        (red.ka, red.kd, red.ks, red.shininess),
        (
            Vec3::new(0.05, 0.0, 0.0),
            Vec3::new(0.9, 0.1, 0.1),
            Vec3::splat(0.4),
            20.0
        )
    );
    assert_eq!(red.emission, Vec3::ZERO);
    let glow = &tri.materials[1];
    assert_eq!(
        (glow.emission, glow.kd, glow.shininess),
        (Vec3::ONE, Material::default().kd, 32.0)
    );
    assert_eq!(tri.materials[2], Material::default());
    assert_eq!(
        tri.world_from_object,
        parse_file(&data("scenes/example.toml"))
            .expect("again")
            .objects[2]
            .world_from_object
    );

    // Loader warnings and the bad Ns of "glow" come back, naming the object.
    assert!(
        loaded
            .warnings
            .iter()
            .any(|w| w == "objects[2].mesh: tri.mtl: a warning"),
        "{:?}",
        loaded.warnings
    );
    assert!(
        loaded
            .warnings
            .iter()
            .any(|w| w.contains("\"glow\"") && w.contains("Ns")),
        "{:?}",
        loaded.warnings
    );
}

#[test]
fn objects_sharing_a_source_share_the_mesh() {
    let text = "[[objects]]\nmesh = \"a.obj\"\n[[objects]]\nmesh = \"a.obj\"\n[[objects]]\nmesh = \"a.obj\"\nnormals = \"area\"\n";
    let mut loads = 0;
    let loaded = parse_str(text)
        .expect("parses")
        .build_with(|_| {
            loads += 1;
            Ok((tri_mesh(), Vec::new()))
        })
        .expect("builds");
    assert_eq!(loads, 1);
    let o = &loaded.scene.objects;
    assert!(std::sync::Arc::ptr_eq(&o[0].mesh, &o[1].mesh));
    assert_eq!(o[0].name, "a");
    assert_eq!(
        o[0].materials,
        vec![Material {
            name: "default".into(),
            ..Material::default()
        }]
    );
}

#[test]
fn example_loads_with_real_meshes() {
    // Needs the OBJ loader and the built-in shapes.
    let t = scene_file::load(&data("scenes/example.toml")).expect("toml example loads");
    let j = scene_file::load(&data("scenes/example.json")).expect("json example loads");
    assert!(t.warnings.is_empty(), "{:?}", t.warnings);
    let (a, b) = (&t.scene, &j.scene);
    assert_eq!(
        (&a.settings, &a.camera, &a.lights),
        (&b.settings, &b.camera, &b.lights)
    );
    assert_eq!(a.objects.len(), 4);
    for (x, y) in a.objects.iter().zip(&b.objects) {
        assert_eq!(x.name, y.name);
        assert_eq!(x.world_from_object, y.world_from_object);
        assert_eq!(x.materials, y.materials);
        assert_eq!(
            (x.shading, x.cull, x.interpolation),
            (y.shading, y.cull, y.interpolation)
        );
        assert_eq!(x.mesh.positions, y.mesh.positions);
        assert_eq!(x.mesh.triangles, y.mesh.triangles);
        assert!(!x.mesh.triangles.is_empty(), "{}", x.name);
        assert_eq!(
            x.mesh.normals.len(),
            x.mesh.positions.len(),
            "{}: final normals",
            x.name
        );
    }
    let tri = &a.objects[2];
    assert_eq!(tri.materials.len(), 1);
    assert_eq!(tri.materials[0].name, "red");
    assert_eq!(tri.materials[0].kd, Vec3::new(0.9, 0.1, 0.1));
    assert_eq!(tri.materials[0].shininess, 20.0);
}

// ------------------------------------------------------------------ transforms, camera, defaults

fn only_transform(transform: &str) -> Mat4 {
    let text = format!("[[objects]]\nmesh = \"a.obj\"\ntransform = {transform}\n");
    parse_str(&text).expect("parses").objects[0].world_from_object
}

#[test]
fn rotation_is_about_x_then_y_then_z() {
    // x first takes +y to +z, then y takes +z to +x.
    let m = only_transform("{ rotate = [90, 90, 0] }");
    assert!(approx_vec(m.transform_point3(Vec3::Y), Vec3::X));
    // z last: +x → (rx) +x → (ry) −z → (rz 90°) −z.
    let m = only_transform("{ rotate = [0, 90, 90] }");
    assert!(approx_vec(
        m.transform_point3(Vec3::X),
        Vec3::new(0.0, 0.0, -1.0)
    ));
    let m = only_transform("{ rotate = [10, 20, 30] }");
    let want = Mat4::from_rotation_z(30f32.to_radians())
        * Mat4::from_rotation_y(20f32.to_radians())
        * Mat4::from_rotation_x(10f32.to_radians());
    assert!(approx_mat(m, want));
}

#[test]
fn scale_then_rotate_then_translate() {
    let m = only_transform("{ translate = [1, 2, 3], rotate = [0, 0, 90], scale = 2 }");
    // (1, 0, 0) → scale (2, 0, 0) → rotate z (0, 2, 0) → translate (1, 4, 3).
    assert!(approx_vec(
        m.transform_point3(Vec3::X),
        Vec3::new(1.0, 4.0, 3.0)
    ));
    let m = only_transform("{ scale = [1, 2, 3] }");
    assert_eq!(m, Mat4::from_scale(Vec3::new(1.0, 2.0, 3.0)));
    let m = only_transform("{ scale = -1 }");
    assert_eq!(m, Mat4::from_scale(Vec3::splat(-1.0)));
}

#[test]
fn orthographic_camera() {
    let d =
        parse_str("[camera]\nprojection = \"orthographic\"\nheight = 4\nnear = -10\nfar = 10\n")
            .expect("parses");
    assert_eq!(
        d.camera.projection,
        Projection::Orthographic { height: 4.0 }
    );
    assert_eq!((d.camera.near, d.camera.far), (-10.0, 10.0));
}

#[test]
fn an_empty_file_gives_the_defaults() {
    let d = parse_str("").expect("parses");
    assert_eq!(d.settings, gloss::RenderSettings::default());
    assert_eq!(d.camera, Camera::default());
    assert!(d.lights.is_empty() && d.objects.is_empty());
    let d = scene_file::parse("{}", Format::Json, Path::new("e.json")).expect("parses");
    assert_eq!(d.camera, Camera::default());
}

#[test]
fn light_and_background_defaults() {
    let d = parse_str("[render]\nbackground = [0.1, 0.2, 0.3, 0.5]\n[[lights]]\ntype = \"point\"\nposition = [1, 2, 3]\n")
        .expect("parses");
    assert_eq!(d.settings.background, [0.1, 0.2, 0.3, 0.5]);
    assert_eq!(
        d.lights,
        vec![Light::Point {
            position: Vec3::new(1.0, 2.0, 3.0),
            color: Vec3::ONE,
            attenuation: [1.0, 0.0, 0.0],
            shadow: None
        }]
    );
    let (l, c, m) = parse_err("[render]\nbackground = [0.1, 0.2]\n");
    assert_eq!((l, c), (2, 14));
    assert!(
        m.contains("render.background: expected a number or an array of 3 or 4 numbers"),
        "{m}"
    );
}

#[test]
fn mesh_paths_resolve_against_the_scene_folder() {
    let d = scene_file::parse(
        "[[objects]]\nmesh = \"models/a.obj\"\n[[objects]]\nmesh = \"/abs/b.obj\"\n",
        Format::Toml,
        Path::new("/home/u/scenes/s.toml"),
    )
    .expect("parses");
    assert_eq!(
        d.objects[0].mesh,
        MeshSource::File(PathBuf::from("/home/u/scenes/models/a.obj"))
    );
    assert_eq!(
        d.objects[1].mesh,
        MeshSource::File(PathBuf::from("/abs/b.obj"))
    );
}

#[test]
fn shape_defaults_and_limits() {
    let shape = |s: &str| match &parse_str(&format!("[[objects]]\nmesh = {s}\n"))
        .expect("parses")
        .objects[0]
        .mesh
    {
        MeshSource::Shape(s) => s.clone(),
        other => panic!("{other:?}"),
    };
    assert_eq!(shape("{ shape = \"teapot\" }"), Shape::Teapot { level: 8 });
    assert_eq!(
        shape("{ shape = \"uv_sphere\" }"),
        Shape::UvSphere {
            radius: 1.0,
            segments: 32,
            rings: 16
        }
    );
    assert_eq!(
        shape("{ shape = \"icosphere\", subdivisions = 0 }"),
        Shape::Icosphere {
            radius: 1.0,
            subdivisions: 0
        }
    );
    assert_eq!(shape("{ shape = \"cube\" }"), Shape::Cube { size: 2.0 });
    assert_eq!(
        shape("{ shape = \"cone\", capped = false }"),
        Shape::Cone {
            radius: 1.0,
            height: 2.0,
            segments: 32,
            capped: false
        }
    );
    assert_eq!(
        shape("{ shape = \"cylinder\" }"),
        Shape::Cylinder {
            radius: 1.0,
            height: 2.0,
            segments: 32,
            capped: true
        }
    );
    assert_eq!(
        shape("{ shape = \"torus\", major = 2 }"),
        Shape::Torus {
            major: 2.0,
            minor: 0.25,
            segments_major: 48,
            segments_minor: 24
        }
    );
    assert_eq!(
        shape("{ shape = \"plane\" }"),
        Shape::Plane {
            size: 2.0,
            subdivisions: 1
        }
    );
    let (_, _, m) = parse_err("[[objects]]\nmesh = { shape = \"icosphere\", subdivisions = 9 }\n");
    assert!(
        m.contains("objects[0].mesh.subdivisions: must be between 0 and 8"),
        "{m}"
    );
    let (l, c, m) = parse_err("[[objects]]\nmesh = { level = 3 }\n");
    assert_eq!((l, c), (2, 8));
    assert!(m.contains("objects[0].mesh: missing key \"shape\""), "{m}");
    let (_, _, m) = parse_err("[[objects]]\nmesh = 3\n");
    assert!(
        m.contains("objects[0].mesh: expected a file path (a string) or a shape table"),
        "{m}"
    );
}

#[test]
fn parse_shape_for_the_command_line() {
    assert_eq!(
        scene_file::parse_shape("teapot").expect("teapot"),
        Shape::Teapot { level: 8 }
    );
    assert_eq!(
        scene_file::parse_shape("torus:major=1.5, minor=0.5").expect("torus"),
        Shape::Torus {
            major: 1.5,
            minor: 0.5,
            segments_major: 48,
            segments_minor: 24
        }
    );
    assert_eq!(
        scene_file::parse_shape("{ shape = \"cube\", size = 3 }").expect("inline"),
        Shape::Cube { size: 3.0 }
    );
    match scene_file::parse_shape("cube:sise=2") {
        Err(Error::Invalid {
            what: "shape",
            message,
        }) => assert!(message.contains("did you mean \"size\""), "{message}"),
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        scene_file::parse_shape("spere"),
        Err(Error::Invalid { .. })
    ));
    assert!(matches!(
        scene_file::parse_shape("cube:size"),
        Err(Error::Invalid { .. })
    ));
    assert!(matches!(
        scene_file::parse_shape("cube:size=\"x"),
        Err(Error::Invalid { .. })
    ));
}

#[test]
fn format_from_extension() {
    assert_eq!(Format::from_path(Path::new("a/b.JSON")), Format::Json);
    assert_eq!(Format::from_path(Path::new("a/b.toml")), Format::Toml);
    assert_eq!(Format::from_path(Path::new("scene")), Format::Toml);
}

#[test]
fn finite_values_that_overflow_are_errors() {
    let (_, _, m) = parse_err("[camera]\nfov = 1e-40\n");
    assert!(
        m.contains("camera: the view or projection matrix is not finite"),
        "{m}"
    );
    let (l, c, m) = parse_err("[camera]\neye = [3e38, 0, 0]\ntarget = [-3e38, 0, 0]\n");
    assert_eq!((l, c), (3, 10));
    assert!(m.contains("too far apart"), "{m}");
    let (_, _, m) = parse_err("[[lights]]\ntype = \"ambient\"\ncolor = 3e38\nintensity = 10\n");
    assert!(
        m.contains("lights[0].intensity: color × intensity overflows"),
        "{m}"
    );
    let (_, _, m) = parse_err("[[lights]]\ntype = \"directional\"\ndirection = [3e38, 3e38, 0]\n");
    assert!(m.contains("lights[0].direction: is too long"), "{m}");
    // Huge but well-conditioned: fine. Huge and singular: caught (in f64).
    parse_str("[[objects]]\nmesh = \"a.obj\"\ntransform = { matrix = [[1e30, 0, 0, 0], [0, 1e30, 0, 0], [0, 0, 1e30, 0], [0, 0, 0, 1]] }\n")
        .expect("a huge, well-conditioned matrix is accepted");
    let (_, _, m) = parse_err("[[objects]]\nmesh = \"a.obj\"\ntransform = { matrix = [[1e30, 1e30, 0, 0], [1e30, 1e30, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]] }\n");
    assert!(m.contains("singular"), "{m}");
}

#[test]
fn deep_nesting_is_an_error_not_a_stack_overflow() {
    for (open, close) in [("[", "]"), ("{b=", "}")] {
        let n = 100_000;
        let text = format!("a = {}1{}\n", open.repeat(n), close.repeat(n));
        let text = if open == "[" {
            text.replace("[1]", "[]")
        } else {
            text
        };
        match parse_str(&text) {
            Err(Error::Scene { message, .. }) => {
                assert!(message.contains("syntax error"), "{message}")
            }
            other => panic!("{open}: {other:?}"),
        }
    }
    let text = format!("{{\"a\": {}{}}}", "[".repeat(100_000), "]".repeat(100_000));
    assert!(matches!(
        scene_file::parse(&text, Format::Json, Path::new("d.json")),
        Err(Error::Scene { line: 1, .. })
    ));
}

#[test]
fn built_in_shapes_load_through_the_default_loader() {
    let text = "[[objects]]\nmesh = { shape = \"cube\", size = 2 }\nnormals = \"average\"\ncrease_angle = 30\n\
                [[objects]]\nmesh = { shape = \"teapot\", level = 2 }\nmaterial = { kd = 0.5 }\n";
    let loaded = scene_file::from_str(text, Format::Toml, Path::new("shapes.toml")).expect("loads");
    assert!(loaded.warnings.is_empty());
    let [cube, teapot] = &loaded.scene.objects[..] else {
        panic!("two objects")
    };
    assert_eq!(
        (cube.name.as_str(), teapot.name.as_str()),
        ("cube", "teapot")
    );
    assert!(!cube.mesh.triangles.is_empty() && !teapot.mesh.triangles.is_empty());
    assert_eq!(cube.mesh.normals.len(), cube.mesh.positions.len());
    let (lo, hi) = cube.mesh.bounds().expect("bounds");
    assert!(approx_vec(lo, Vec3::splat(-1.0)) && approx_vec(hi, Vec3::splat(1.0)));
    assert_eq!(cube.materials, vec![Material::default()]);
    assert_eq!(teapot.materials.len(), 1);
    assert_eq!(teapot.materials[0].kd, Vec3::splat(0.5));
}

#[test]
fn caller_made_meshes_and_textures_replace_what_the_file_names() {
    use gloss::scene_file::TextureSource;
    let text = "[[objects]]\nmesh = { shape = \"cube\" }\ntexture = { procedural = \"checker\", size = 1 }\n\
                [[objects]]\nmesh = { shape = \"cube\" }\n";
    let mut desc = parse_str(text).expect("parses");
    let mesh = Arc::new(tri_mesh());
    let texture = Arc::new(
        gloss::Texture::from_rgba8(
            2,
            1,
            &[255, 0, 0, 255, 0, 0, 255, 255],
            gloss::ColorSpace::Srgb,
        )
        .expect("texture"),
    );
    for o in &mut desc.objects {
        o.mesh = MeshSource::Mesh(mesh.clone());
    }
    desc.objects[0]
        .texture
        .as_mut()
        .expect("texture key")
        .source = TextureSource::Texture(texture.clone());
    let mut calls = 0;
    let loaded = desc
        .build_with(|_| {
            calls += 1;
            Ok((tri_mesh(), Vec::new()))
        })
        .expect("builds");
    assert_eq!(calls, 0, "a caller's mesh never goes through the loader");
    let objects = &loaded.scene.objects;
    // The name is the one parsing gave (from the file's `mesh` key), and
    // the two objects share one mesh.
    assert_eq!(objects[0].name, "cube");
    assert!(Arc::ptr_eq(&objects[0].mesh, &objects[1].mesh));
    let map = objects[0].materials[0]
        .diffuse_map
        .as_ref()
        .expect("a diffuse map");
    assert!(Arc::ptr_eq(&map.texture, &texture));
    assert_eq!(
        texture.level(0).expect("level 0").texel(1, 0),
        [0.0, 0.0, 1.0, 1.0]
    );
}

/// Issue 13 §1: a material's `name` default, as docs/scene-format.md states
/// it: the object entry's name (its own default: the mesh file's stem or
/// the shape's name), also for a glTF entry whose objects are
/// `<name>/<mesh>`; a slot that takes its MTL material keeps the MTL name.
#[test]
fn material_name_defaults_as_documented() {
    let dir = data("scenes");
    let text = "[[objects]]\nmesh = { shape = \"cube\" }\nmaterial = { kd = 0.5 }\n\
                [[objects]]\nname = \"box\"\nmesh = { shape = \"cube\" }\nmaterial = { kd = 0.5 }\n\
                [[objects]]\nmesh = \"tri.obj\"\nmaterial = { kd = 0.5 }\n\
                [[objects]]\nmesh = \"tri.obj\"\n\
                [[objects]]\nname = \"x\"\nmesh = \"tri.gltf\"\nmaterial = { kd = 0.5 }\n";
    let scene = scene_file::from_str(text, Format::Toml, &dir.join("names.toml"))
        .unwrap()
        .scene;
    let names: Vec<(&str, &str)> = scene
        .objects
        .iter()
        .map(|o| (o.name.as_str(), o.materials[0].name.as_str()))
        .collect();
    assert_eq!(
        names,
        [
            ("cube", "cube"),
            ("box", "box"),
            ("tri", "tri"),
            ("tri", "red"),
            ("x/tri", "x")
        ]
    );
}
