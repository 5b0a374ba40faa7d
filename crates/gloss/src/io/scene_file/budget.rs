//! The memory a scene asks for, estimated before it is allocated and
//! counted against its [`Budget`] (`[render] memory_limit`,
//! docs/robustness.md "Budgets", where each factor below is measured).
//!
//! Every estimate is an upper bound of what the code allocates, from
//! counts known before the allocation: the text's size and its object
//! count before parsing, a shape's vertex and triangle counts before it is
//! built, a file's size before it is read, an image's header before it is
//! decoded, the frame's size, samples, shadow maps and scene-made cube
//! maps before the build. A refusal names the key that asked.

use crate::geometry::Mesh;
use crate::limits::{show_bytes, texture_bytes, MAX_TRIANGLES};
use crate::model::Light;

use super::*;

/// Bytes of memory the parse of one byte of TOML may take (the syntax
/// crate's tree and this module's spanned tree together; measured: 76 for
/// an array of 5 million one-digit numbers, the worst case found).
pub(super) const TOML_TEXT_FACTOR: u64 = 80;
/// As [`TOML_TEXT_FACTOR`], for JSON (measured: 25).
pub(super) const JSON_TEXT_FACTOR: u64 = 28;
/// Bytes one `[[objects]]` entry may take from its parse to the built
/// object, beyond its text's share (its description, locations, materials;
/// measured: 3.7 KB an object for 10⁵ one-cube objects).
pub(super) const OBJECT_BYTES: u64 = 4096;
/// Bytes an OBJ file may take while it is read, per byte of the file
/// (measured: about 21).
pub(super) const OBJ_FILE_FACTOR: u64 = 24;

/// A mesh's bytes with its vertex normals and tangents (48 bytes a vertex,
/// 20 a triangle, 24 a polygon), times 3: the builders' growing arrays
/// (up to twice what they hold) and the copy the normals are finished in.
pub(super) fn mesh_bytes(vertices: u64, triangles: u64, polygons: u64) -> u64 {
    vertices
        .saturating_mul(48)
        .saturating_add(triangles.saturating_mul(20))
        .saturating_add(polygons.saturating_mul(24))
        .saturating_mul(3)
}

/// What one object's mesh costs the frame: its vertex stage (48 bytes a
/// vertex) and its set-up triangles with their bins (96 bytes a triangle;
/// measured: 111 bytes a triangle, vertices included, for a 2048² plane).
pub(super) fn frame_bytes(vertices: u64, triangles: u64) -> u64 {
    vertices
        .saturating_mul(48)
        .saturating_add(triangles.saturating_mul(96))
}

/// The counted bytes of a loaded mesh (its arrays as they are).
pub(super) fn loaded_mesh_bytes(m: &Mesh) -> u64 {
    mesh_bytes(
        m.positions.len() as u64,
        m.triangles.len() as u64,
        m.polygons.len() as u64,
    ) / 3
}

/// An upper bound of the objects `text` can hold, without parsing it:
/// in JSON the tables directly inside the top-level arrays; in TOML the
/// `[[` headers, and every `{` when the file writes an inline array of
/// objects.
fn object_bound(text: &str, format: Format) -> u64 {
    match format {
        Format::Json => {
            // Depth and container kinds of the first three levels, strings skipped.
            let (mut depth, mut kinds, mut count) = (0usize, [0u8; 3], 0u64);
            let mut bytes = text.bytes();
            while let Some(b) = bytes.next() {
                match b {
                    b'"' => {
                        while let Some(c) = bytes.next() {
                            match c {
                                b'\\' => {
                                    bytes.next();
                                }
                                b'"' => break,
                                _ => {}
                            }
                        }
                    }
                    b'{' | b'[' => {
                        if b == b'{' && depth == 2 && kinds[..2] == [b'{', b'['] {
                            count += 1;
                        }
                        if depth < 3 {
                            kinds[depth] = b;
                        }
                        depth += 1;
                    }
                    b'}' | b']' => depth = depth.saturating_sub(1),
                    _ => {}
                }
            }
            count
        }
        Format::Toml => {
            let headers = text.matches("[[").count() as u64;
            let inline = text.lines().any(|l| {
                let l = l.trim_start().trim_start_matches(['"', '\'']);
                l.strip_prefix("objects").is_some_and(|r| {
                    r.trim_start_matches(['"', '\'', ' ', '\t'])
                        .starts_with('=')
                })
            });
            headers
                + if inline {
                    text.matches('{').count() as u64
                } else {
                    0
                }
        }
    }
}

/// Refuses, before it is parsed, a scene text whose parse could take more
/// than `limit`: its size times the format's factor, and its objects.
pub(super) fn check_text(text: &str, format: Format, file: &Path, limit: u64) -> Result<()> {
    let factor = match format {
        Format::Toml => TOML_TEXT_FACTOR,
        Format::Json => JSON_TEXT_FACTOR,
    };
    let objects = object_bound(text, format);
    let need = (text.len() as u64)
        .saturating_mul(factor)
        .saturating_add(objects.saturating_mul(OBJECT_BYTES));
    if need > limit {
        return Err(Error::Limit(format!(
            "{}: reading this scene ({} bytes of {}, up to {objects} objects) needs up to {}, \
             over the memory limit of {} (--memory-limit; a scene's own [render] memory_limit \
             applies once it is read)",
            file.display(),
            text.len(),
            match format {
                Format::Toml => "TOML",
                Format::Json => "JSON",
            },
            show_bytes(need),
            show_bytes(limit)
        )));
    }
    Ok(())
}

/// A budget error at `at` (with its position), or as it is without one.
pub(super) fn at(at: Option<&Location>, e: Error) -> Error {
    match (at, e) {
        (Some(l), Error::Limit(m)) => l.error(m),
        (_, e) => e,
    }
}

/// Counts what the description asks for before any mesh or texture is
/// made: its objects, the frame (its size, supersampling and samples),
/// the shadow maps and the cube maps made from the scene.
pub(super) fn charge_description(d: &SceneDescription, budget: &mut Budget) -> Result<()> {
    let file = d
        .objects
        .first()
        .map(|o| o.mesh_location.file.display().to_string());
    budget.charge(
        (d.objects.len() as u64).saturating_mul(OBJECT_BYTES),
        format_args!(
            "{}objects: {} objects",
            file.map_or(String::new(), |f| format!("{f}: ")),
            d.objects.len()
        ),
    )?;
    let s = &d.settings;
    let k = s.supersample.max(1) as u64;
    let pixels = s.width as u64 * s.height as u64;
    // The float frame (colour and depth, 20 bytes a pixel) at k×k the
    // size, and the picture it is resolved to (a float frame again, 20
    // bytes, and 4 of 8-bit colour). Samples live in the tiles' buffers,
    // not in the frame (measured: a 4096² PNG takes 124 MB with 1 or 16).
    let frame = (pixels * k * k)
        .saturating_mul(20)
        .saturating_add(pixels.saturating_mul(24));
    budget
        .charge(
            frame,
            format_args!(
                "the {}x{} frame (supersample {k}, {} samples)",
                s.width,
                s.height,
                s.samples.max(1)
            ),
        )
        .map_err(|e| at(d.spots.render.as_ref(), e))?;
    for (i, l) in d.lights.iter().enumerate() {
        let (shadow, cube) = match l {
            Light::Directional { shadow, .. } => (shadow, false),
            Light::Point { shadow, .. } | Light::Spot { shadow, .. } => (shadow, true),
            _ => continue,
        };
        let Some(sh) = shadow else { continue };
        let side = sh.resolution_or_default(cube) as u64;
        let bytes = side * side * 4 * if cube { 6 } else { 1 };
        budget
            .charge(
                bytes,
                format_args!("its shadow map of {side}x{side} texels"),
            )
            .map_err(|e| at(d.spots.lights.get(i), e))?;
    }
    // Scene-made cube maps: two rounds' maps alive at once when bounces > 1,
    // and the face being rendered (its float frame and its RGBA copy).
    let rounds = if s.bounces > 1 { 2 } else { 1 };
    let scene_maps: Vec<(u32, &Location)> = d
        .objects
        .iter()
        .filter_map(
            |o| match o.reflection.as_ref().map(|r| (&r.source, &r.location)) {
                Some((EnvSourceDescription::Scene { face_size }, l)) => Some((*face_size, l)),
                _ => None,
            },
        )
        .collect();
    let largest = scene_maps.iter().map(|m| m.0 as u64).max().unwrap_or(0);
    if !scene_maps.is_empty() {
        budget
            .charge(largest * largest * 36, "the face a cube map is rendered in")
            .map_err(|e| at(Some(scene_maps[0].1), e))?;
    }
    for (size, loc) in scene_maps {
        let bytes = 6 * texture_bytes(size, size) * rounds;
        budget
            .charge(
                bytes,
                format_args!(
                    "a cube map made from the scene, six {size}x{size} faces{}",
                    if rounds > 1 {
                        ", two rounds of bounces"
                    } else {
                        ""
                    }
                ),
            )
            .map_err(|e| at(Some(loc), e))?;
    }
    Ok(())
}

/// The triangles the frame holds so far, refused past [`MAX_TRIANGLES`]
/// (the frame would refuse them after every mesh was made).
pub(super) fn count_triangles(total: &mut u64, add: u64, loc: &Location) -> Result<()> {
    *total = total.saturating_add(add);
    if *total > MAX_TRIANGLES as u64 {
        return Err(loc.error(format!(
            "the scene's objects reach {total} triangles with this one ({add}), more than one \
             frame holds ({MAX_TRIANGLES})"
        )));
    }
    Ok(())
}

/// Counts drawing an object's mesh of `vertices` and `triangles`: its
/// triangles into the frame's running `total` (at most `MAX_TRIANGLES`)
/// and the bytes of its vertex stage and set-up triangles
/// ([`frame_bytes`]) into `budget`; `whose` ("the shape's", "its") names
/// the mesh in an error at `loc`.
pub(super) fn charge_drawing(
    budget: &mut Budget,
    total: &mut u64,
    (vertices, triangles): (u64, u64),
    whose: &str,
    loc: &Location,
) -> Result<()> {
    count_triangles(total, triangles, loc)?;
    budget
        .charge(
            frame_bytes(vertices, triangles),
            format_args!("drawing {whose} {triangles} triangles ({vertices} vertices)"),
        )
        .map_err(|e| at(Some(loc), e))
}
