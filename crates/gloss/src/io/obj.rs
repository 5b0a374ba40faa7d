//! Wavefront OBJ + MTL loading.
//!
//! Input: an OBJ file (and the MTL libraries it names, and — only to check
//! that they exist — the texture files those name). Output: an [`ObjFile`]:
//! one [`Mesh`] holding every object and group of the file, plus warnings.
//!
//! How the work is split, and why:
//! 1. The whole file is read (refused over [`MAX_FILE_BYTES`]); tabs become
//!    spaces, a UTF-8 BOM is blanked, invalid UTF-8 is replaced (a warning).
//! 2. A light validation pass over every statement checks what `tobj` would
//!    reject without a line number or could panic on: numbers that do not
//!    parse, `f` corners that are malformed (`1/`, `1/2/3/4`), zero indices,
//!    indices out of range of the elements defined *so far* (negative ones
//!    relative to them), faces of fewer than 3 corners, `v` with w = 0.
//!    Each gives [`Error::Mesh`] with the 1-based line. Statements `tobj`
//!    would misread are neutralised in place (the same bytes, so lines keep
//!    their numbers): `l` lines (tobj turns 3-point lines into faces) are
//!    commented out, vertex colours are blanked (Gloss does not use them and
//!    tobj fails on files where only some vertices have them).
//! 3. `tobj` parses the geometry with `single_index` (one vertex per distinct
//!    (v, vt, vn) corner) and triangulation off, so polygons are kept.
//!    MTL files are parsed here, not by tobj (which keeps texture options in
//!    the path, drops `norm`, and panics on `Kd 1 1`); tobj is only told the
//!    material names so that its `usemtl` lookup works.
//! 4. Polygons are triangulated here: a fan when convex, ear clipping in the
//!    plane of the polygon's Newell normal when not; every triangle keeps the
//!    polygon's winding and remembers its polygon (Newell normal and vertex
//!    average of the original polygon).
//!
//! Decisions:
//! - Material slots: `mesh.materials` are the MTL materials in the order the
//!   libraries were read; if any face has no material (no `usemtl`, or a
//!   name no MTL defines — a warning), one more slot is appended: the default
//!   [`MtlMaterial`] with the name "". A file without faces of a material and
//!   without MTL has the single "" slot.
//! - Attributes: uvs (normals) are empty if no corner has one. If only some
//!   corners have uvs, the others get (0, 0) and a warning. If only some have
//!   normals — or a file normal is zero or not finite — the normals are
//!   dropped (empty, so the renderer recomputes them) with a warning.
//!   File normals are normalised.
//! - NaN or infinite coordinates are a warning naming the line; the mesh keeps
//!   them (the renderer drops triangles with non-finite vertices).
//! - `v x y z w` is the point (x/w, y/w, z/w), as the OBJ format's rational
//!   (homogeneous) form says; w = 0 is an error, and w ≠ 1 a warning, since
//!   many loaders ignore w and would show the model at another size.
//! - A missing MTL file, a missing texture file, a `usemtl` of an unknown
//!   material: warnings (strings naming the file, the line and what is
//!   missing), never errors. A malformed MTL statement is a warning naming
//!   the MTL file and line (the statement is skipped), and the statements
//!   Gloss does not use (`map_Ka`, `map_Ke`, `map_Ns`, …) are named in one
//!   warning per MTL file; `illum` and `Ni` are ignored quietly.
//! - `mtllib a.mtl b.mtl` names several libraries; names with spaces work
//!   when the whole remainder is one existing file or when each name ends in
//!   `.mtl`. Backslashes in `mtllib` and map paths are turned into `/`.
//! - Limits: files over [`MAX_FILE_BYTES`] (2 GiB) and meshes of more than
//!   [`MAX_COUNT`] (2³¹) vertices or corners are refused with
//!   [`Error::Limit`]; concave polygons of more than [`MAX_EAR_CLIP`] corners
//!   are fanned (a warning) to bound the ear clipper's time.
//!
//! Never panics, on any input.

use std::cell::RefCell;
use std::collections::HashMap;
use std::path::Path;

use glam::{Vec2, Vec3};

use crate::error::{Error, Result};
use crate::geometry::{newell_normal, Mesh, MeshParts, MtlMaterial, Polygon};
use crate::io::resolve::{Disk, Resolver};

/// Largest OBJ or MTL file read: 2 GiB.
pub const MAX_FILE_BYTES: u64 = 2 << 30;
/// Largest number of vertices, or of face corners, in one mesh: 2³¹.
pub const MAX_COUNT: usize = 1 << 31;
/// Concave polygons with more corners than this are fanned, not ear-clipped.
pub const MAX_EAR_CLIP: usize = 4096;

/// A loaded OBJ file: every object and group merged into one mesh whose
/// `triangle_material` slots index `mesh.materials`, plus warnings about
/// problems that did not stop the load (a missing MTL, a missing texture).
#[derive(Clone, Debug)]
pub struct ObjFile {
    /// Every object and group of the file, with its MTL materials as slots.
    pub mesh: Mesh,
    /// Problems that did not stop the load, each naming its file (and line,
    /// where there is one).
    pub warnings: Vec<String>,
}

/// Loads an OBJ file and its MTL libraries (resolved against the OBJ's folder)
/// from the disk.
pub fn load(path: &Path) -> Result<ObjFile> {
    load_in(&Disk, path)
}

/// [`load`] through `files`: the OBJ, its MTL libraries and the check that
/// their texture maps exist all go through the resolver.
pub fn load_in(files: &dyn Resolver, path: &Path) -> Result<ObjFile> {
    let bytes = read_bounded(files, path)?;
    let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
    load_bytes(files, bytes, path, Some(&base))
}

/// Loads OBJ text held in memory. `name` is the file name used in errors and
/// warnings; MTL libraries are looked up in `base_dir` (none are read when it
/// is `None`: each `mtllib` is then a warning).
pub fn load_from_str(text: &str, name: &Path, base_dir: Option<&Path>) -> Result<ObjFile> {
    load_bytes(&Disk, text.as_bytes().to_vec(), name, base_dir)
}

/// Reads a whole file, refusing one larger than [`MAX_FILE_BYTES`].
fn read_bounded(files: &dyn Resolver, path: &Path) -> Result<Vec<u8>> {
    files.read(path, MAX_FILE_BYTES)
}

fn too_big(path: &Path, len: u64) -> Error {
    Error::Limit(format!(
        "{}: {len} bytes, more than the {MAX_FILE_BYTES} bytes (2 GiB) a mesh file may have",
        path.display()
    ))
}

fn mesh_error(file: &Path, line: usize, message: impl Into<String>) -> Error {
    Error::Mesh {
        file: file.to_path_buf(),
        line,
        message: message.into(),
    }
}

/// Text ready for parsing: tabs → spaces, BOM blanked, valid UTF-8.
fn clean_text(mut bytes: Vec<u8>, file: &Path, warnings: &mut Vec<String>) -> Vec<u8> {
    for b in bytes.iter_mut() {
        if *b == b'\t' {
            *b = b' ';
        }
    }
    if bytes.starts_with(&[0xEF, 0xBB, 0xBF]) {
        bytes[..3].copy_from_slice(b"   ");
    }
    match String::from_utf8(bytes) {
        Ok(s) => s.into_bytes(),
        Err(e) => {
            let at = e.utf8_error().valid_up_to();
            let bytes = e.into_bytes();
            let line = bytes[..at].iter().filter(|&&b| b == b'\n').count() + 1;
            warnings.push(format!(
                "{}:{line}: not valid UTF-8; invalid bytes replaced by U+FFFD",
                file.display()
            ));
            String::from_utf8_lossy(&bytes).into_owned().into_bytes()
        }
    }
}

/// Lines with their 1-based number and byte offset in the text.
fn lines(text: &str) -> impl Iterator<Item = (usize, usize, &str)> {
    let mut offset = 0;
    text.split('\n').enumerate().map(move |(i, l)| {
        let start = offset;
        offset += l.len() + 1;
        (i + 1, start, l.strip_suffix('\r').unwrap_or(l))
    })
}

/// Byte range of each whitespace-separated token of `line`.
fn token_spans(line: &str) -> impl Iterator<Item = (usize, &str)> {
    line.split(' ')
        .scan(0usize, |pos, tok| {
            let start = *pos;
            *pos += tok.len() + 1;
            Some((start, tok))
        })
        .flat_map(|(start, tok)| {
            // `split(' ')` leaves other whitespace (\r, \x0b, …) inside tokens.
            let mut out = Vec::new();
            let mut s = 0;
            for (i, c) in tok.char_indices() {
                if c.is_whitespace() {
                    if s < i {
                        out.push((start + s, &tok[s..i]));
                    }
                    s = i + c.len_utf8();
                }
            }
            if s < tok.len() {
                out.push((start + s, &tok[s..]));
            }
            out
        })
}

/// The text after the statement's keyword, trimmed.
fn rest_of<'a>(line: &'a str, keyword: &str) -> &'a str {
    let t = line.trim_start();
    t.get(keyword.len()..).unwrap_or("").trim()
}

fn parse_f32(tok: &str) -> Option<f32> {
    tok.parse::<f32>().ok()
}

/// What the validation pass learnt about the file.
#[derive(Default)]
struct Scan {
    /// Per face corner, in file order: bit 0 = has vt, bit 1 = has vn.
    corner_flags: Vec<u8>,
    /// `mtllib` statements: (line, remainder).
    mtllibs: Vec<(usize, String)>,
    /// `usemtl` statements: (line, name).
    usemtls: Vec<(usize, String)>,
    /// Byte ranges to overwrite with spaces (vertex colours), with zeros
    /// (indices of absent vt/vn), and bytes to turn into '#'.
    blank: Vec<(usize, usize)>,
    zero: Vec<(usize, usize)>,
    comment_out: Vec<usize>,
}

/// Resolves one index of a face corner: OBJ indices are 1-based, negative
/// ones count back from the last element defined so far.
fn resolve_index(tok: &str, count: usize, what: &str) -> std::result::Result<usize, String> {
    let digits = tok.strip_prefix(['-', '+']).unwrap_or(tok);
    if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
        return Err(format!("'{tok}' is not a {what} index"));
    }
    let out_of_range = || format!("{what} index {tok} is out of range ({count} defined so far)");
    let Ok(k) = tok.parse::<i64>() else {
        return Err(out_of_range());
    };
    if k == 0 {
        return Err(format!("{what} index 0: OBJ indices start at 1"));
    }
    let i = if k > 0 { k - 1 } else { count as i64 + k };
    if i < 0 || i >= count as i64 {
        return Err(out_of_range());
    }
    Ok(i as usize)
}

/// The validation pass (see the module doc, step 2).
fn scan(text: &str, file: &Path, warnings: &mut Vec<String>) -> Result<Scan> {
    let mut s = Scan::default();
    let (mut nv, mut nvt, mut nvn) = (0usize, 0usize, 0usize);
    let mut non_finite_warnings = 0usize;
    let (mut warned_vt, mut warned_vn) = (false, false);
    // Vertices with a weight w ≠ 1: (first line, count).
    let mut weighted: Option<(usize, usize)> = None;
    for (line_no, offset, line) in lines(text) {
        let mut toks = token_spans(line);
        let Some((kw_at, kw)) = toks.next() else {
            continue;
        };
        let err = |m: String| mesh_error(file, line_no, m);
        let mut non_finite = |vals: &[f32], what: &str, warnings: &mut Vec<String>| {
            if vals.iter().any(|x| !x.is_finite()) {
                non_finite_warnings += 1;
                if non_finite_warnings <= 20 {
                    warnings.push(format!(
                        "{}:{line_no}: {what} has a NaN or infinite coordinate (kept; such triangles are not drawn)",
                        file.display()
                    ));
                }
            }
        };
        match kw {
            "v" => {
                let rest: Vec<(usize, &str)> = toks.collect();
                let nums: Vec<Option<f32>> = rest.iter().map(|(_, t)| parse_f32(t)).collect();
                if let Some(k) = nums.iter().position(|x| x.is_none()) {
                    return Err(err(format!("'{}' is not a number", rest[k].1)));
                }
                let nums: Vec<f32> = nums.into_iter().flatten().collect();
                match nums.len() {
                    3 => non_finite(&nums, "vertex", warnings),
                    4 => {
                        if nums[3] == 0.0 {
                            return Err(err("vertex weight w is 0".into()));
                        }
                        let p: Vec<f32> = nums[..3].iter().map(|x| x / nums[3]).collect();
                        non_finite(&p, "vertex", warnings);
                        if nums[3] != 1.0 {
                            let (first, n) = weighted.unwrap_or((line_no, 0));
                            weighted = Some((first, n + 1));
                        }
                    }
                    6 => {
                        non_finite(&nums[..3], "vertex", warnings);
                        // Vertex colours: not used; blanked so tobj never sees them.
                        let (a, b) = (rest[3].0, rest[5].0 + rest[5].1.len());
                        s.blank.push((offset + a, offset + b));
                    }
                    n => {
                        return Err(err(format!(
                        "a vertex needs 3 numbers (x y z), 4 (x y z w) or 6 (x y z r g b), not {n}"
                    )))
                    }
                }
                nv += 1;
            }
            "vt" => {
                let rest: Vec<&str> = toks.map(|(_, t)| t).collect();
                if rest.len() < 2 {
                    return Err(err("a texture coordinate needs 2 numbers (u v)".into()));
                }
                let mut vals = [0.0f32; 2];
                for (k, t) in rest.iter().take(3).enumerate() {
                    let x = parse_f32(t).ok_or_else(|| err(format!("'{t}' is not a number")))?;
                    if k < 2 {
                        vals[k] = x;
                    }
                }
                non_finite(&vals, "texture coordinate", warnings);
                nvt += 1;
            }
            "vn" => {
                let rest: Vec<&str> = toks.map(|(_, t)| t).collect();
                if rest.len() < 3 {
                    return Err(err("a normal needs 3 numbers".into()));
                }
                let mut vals = [0.0f32; 3];
                for (k, t) in rest.iter().take(3).enumerate() {
                    vals[k] = parse_f32(t).ok_or_else(|| err(format!("'{t}' is not a number")))?;
                }
                non_finite(&vals, "normal", warnings);
                nvn += 1;
            }
            "f" => {
                let corners: Vec<(usize, &str)> = toks.collect();
                if corners.len() < 3 {
                    return Err(err(format!(
                        "a face needs at least 3 vertices, this one has {}",
                        corners.len()
                    )));
                }
                for (at, c) in corners {
                    let parts: Vec<&str> = c.split('/').collect();
                    if parts.len() > 3 {
                        return Err(err(format!(
                            "'{c}': a face corner is v, v/vt, v/vt/vn or v//vn"
                        )));
                    }
                    if parts[0].is_empty() {
                        return Err(err(format!("'{c}': the vertex index is missing")));
                    }
                    resolve_index(parts[0], nv, "vertex").map_err(err)?;
                    let mut flags = 0u8;
                    // An index into a kind of which none is defined (yet) is a
                    // common exporter slip: warn, and turn it into "missing"
                    // for tobj by overwriting it with zeros (tobj reads 0 as absent).
                    let mut absent =
                        |part: &str,
                         skip: usize,
                         what: &str,
                         warned: &mut bool,
                         warnings: &mut Vec<String>| {
                            let start = offset + at + skip;
                            s.zero.push((start, start + part.len()));
                            if !*warned {
                                *warned = true;
                                warnings.push(format!(
                                "{}:{line_no}: faces refer to {what}s but none is defined before them; ignored",
                                file.display()
                            ));
                            }
                        };
                    if parts.len() >= 2 {
                        if parts[1].is_empty() {
                            if parts.len() == 2 {
                                return Err(err(format!(
                                    "'{c}': the texture index after '/' is missing"
                                )));
                            }
                        } else if nvt == 0 {
                            resolve_index(parts[1], i64::MAX as usize, "texture coordinate")
                                .map_err(err)?;
                            absent(
                                parts[1],
                                parts[0].len() + 1,
                                "texture coordinate",
                                &mut warned_vt,
                                warnings,
                            );
                        } else {
                            resolve_index(parts[1], nvt, "texture coordinate").map_err(err)?;
                            flags |= 1;
                        }
                    }
                    if parts.len() == 3 {
                        if parts[2].is_empty() {
                            return Err(err(format!(
                                "'{c}': the normal index after '/' is missing"
                            )));
                        }
                        if nvn == 0 {
                            resolve_index(parts[2], i64::MAX as usize, "normal").map_err(err)?;
                            absent(
                                parts[2],
                                parts[0].len() + parts[1].len() + 2,
                                "normal",
                                &mut warned_vn,
                                warnings,
                            );
                        } else {
                            resolve_index(parts[2], nvn, "normal").map_err(err)?;
                            flags |= 2;
                        }
                    }
                    s.corner_flags.push(flags);
                }
                if s.corner_flags.len() > MAX_COUNT {
                    return Err(Error::Limit(format!(
                        "{}: more than 2^31 face corners",
                        file.display()
                    )));
                }
            }
            // Lines (and tobj would read `l a b c` as a face): not drawn.
            "l" => s.comment_out.push(offset + kw_at),
            "mtllib" => s.mtllibs.push((line_no, rest_of(line, kw).to_string())),
            "usemtl" => {
                let name = rest_of(line, kw);
                if name.is_empty() {
                    return Err(err("usemtl without a material name".into()));
                }
                s.usemtls.push((line_no, name.to_string()));
            }
            _ => {}
        }
    }
    if nv > MAX_COUNT {
        return Err(Error::Limit(format!(
            "{}: more than 2^31 vertices",
            file.display()
        )));
    }
    if non_finite_warnings > 20 {
        warnings.push(format!(
            "{}: {} statements with NaN or infinite numbers in all",
            file.display(),
            non_finite_warnings
        ));
    }
    if let Some((first, n)) = weighted {
        warnings.push(format!(
            "{}:{first}: {n} vertex(es) have a weight w other than 1 and are divided by it (x/w, \
             y/w, z/w: the OBJ format's rational form); many loaders ignore w, so other tools may \
             show this model at another size",
            file.display()
        ));
    }
    Ok(s)
}

/// A texture statement split into its options and its file name.
fn texture_statement(rest: &str) -> (String, String) {
    let toks: Vec<&str> = rest.split_whitespace().collect();
    let mut options: Vec<&str> = Vec::new();
    let mut name: Vec<&str> = Vec::new();
    let mut i = 0;
    while i < toks.len() {
        let t = toks[i];
        // Options of the MTL spec and how many arguments each takes (min, max).
        let args = match t {
            "-blendu" | "-blendv" | "-cc" | "-clamp" | "-bm" | "-boost" | "-texres"
            | "-imfchan" | "-type" => Some((1, 1)),
            "-mm" => Some((2, 2)),
            "-o" | "-s" | "-t" => Some((1, 3)),
            _ => None,
        };
        match args {
            Some((min, max)) => {
                options.push(t);
                i += 1;
                let mut taken = 0;
                while taken < max && i < toks.len() {
                    // Beyond the required count, only numbers are arguments.
                    if taken >= min && parse_f32(toks[i]).is_none() {
                        break;
                    }
                    options.push(toks[i]);
                    i += 1;
                    taken += 1;
                }
            }
            None => {
                name.push(t);
                i += 1;
            }
        }
    }
    (options.join(" "), name.join(" ").replace('\\', "/"))
}

/// MTL statements Gloss reads and deliberately does not use, without a
/// warning: `illum` chooses among illumination models (Gloss has one, the
/// object's), `Ni` is the index of refraction (nothing refracts). Nearly
/// every exporter writes both.
const MTL_QUIET: &[&str] = &["illum", "Ni"];

/// Parses an MTL file. Texture files are checked for existence against
/// `dir`. Nothing in it is an error: a malformed statement is skipped with
/// a warning naming its line (the value keeps its default), and the
/// statements Gloss does not use (`map_Ka`, `map_Ke`, `map_Ns`, `map_d`,
/// `disp`, `Tf`, …; not [`MTL_QUIET`]) are named in one warning per file.
fn parse_mtl(
    files: &dyn Resolver,
    text: &str,
    file: &Path,
    dir: &Path,
    warnings: &mut Vec<String>,
) -> Result<Vec<MtlMaterial>> {
    let mut out: Vec<MtlMaterial> = Vec::new();
    // Statements after a `newmtl` without a name belong to no material.
    let mut in_unnamed = false;
    // Unused keywords, in the order first met, with their lines.
    let mut unused: Vec<(String, Vec<usize>)> = Vec::new();
    for (line_no, _, line) in lines(text) {
        let mut toks = line.split_whitespace();
        let Some(kw) = toks.next() else { continue };
        let skip = |warnings: &mut Vec<String>, m: String| {
            warnings.push(format!(
                "{}:{line_no}: {m}; the statement is ignored",
                file.display()
            ));
        };
        let number = |t: Option<&str>| -> std::result::Result<f32, String> {
            let t = t.ok_or_else(|| format!("{kw} needs a number"))?;
            parse_f32(t).ok_or_else(|| format!("{kw}: '{t}' is not a number"))
        };
        if kw == "newmtl" {
            let name = rest_of(line, kw);
            in_unnamed = name.is_empty();
            if in_unnamed {
                skip(warnings, "newmtl without a material name".into());
                continue;
            }
            out.push(MtlMaterial {
                name: name.to_string(),
                dir: dir.to_path_buf(),
                ..Default::default()
            });
            continue;
        }
        let Some(m) = out.last_mut().filter(|_| !in_unnamed) else {
            continue; // statements before the first newmtl belong to no material
        };
        match kw {
            "Ka" | "Kd" | "Ks" | "Ke" => {
                let vals: Vec<&str> = toks.collect();
                let rgb = match vals.as_slice() {
                    ["spectral", ..] => {
                        skip(warnings, format!("spectral {kw} is not supported"));
                        continue;
                    }
                    ["xyz", rest @ ..] | rest @ [..] => {
                        let nums: std::result::Result<Vec<f32>, String> = rest
                            .iter()
                            .map(|t| {
                                parse_f32(t).ok_or_else(|| format!("{kw}: '{t}' is not a number"))
                            })
                            .collect();
                        match nums.as_deref() {
                            Err(e) => {
                                skip(warnings, e.clone());
                                continue;
                            }
                            // One value is grey (the spec's "g and b default to r").
                            Ok([r]) => Vec3::splat(*r),
                            Ok([r, g, b, ..]) => Vec3::new(*r, *g, *b),
                            Ok(_) => {
                                skip(warnings, format!("{kw} needs 3 numbers (r g b)"));
                                continue;
                            }
                        }
                    }
                };
                match kw {
                    "Ka" => m.ka = Some(rgb),
                    "Kd" => m.kd = Some(rgb),
                    "Ks" => m.ks = Some(rgb),
                    _ => m.ke = Some(rgb),
                }
            }
            "Ns" | "d" | "Tr" => {
                let t = toks.next();
                // `d -halo 0.5`: the halo form; the factor is the same.
                let t = if kw == "d" && t == Some("-halo") {
                    toks.next()
                } else {
                    t
                };
                match number(t) {
                    Ok(v) if kw == "Ns" => m.ns = Some(v),
                    Ok(v) if kw == "d" => m.d = Some(v),
                    Ok(v) => m.tr = Some(v),
                    Err(e) => skip(warnings, e),
                }
            }
            "map_Kd" | "map_Ks" | "bump" | "map_Bump" | "map_bump" | "norm" | "map_norm" => {
                let (options, path) = texture_statement(rest_of(line, kw));
                if path.is_empty() {
                    skip(warnings, format!("{kw} without a file name"));
                    continue;
                }
                // A path the resolver refuses (a sandbox's) is an error
                // here, not the "not found" warning of a missing map.
                files
                    .check(&dir.join(&path))
                    .map_err(|e| mesh_error(file, line_no, format!("{kw} '{path}': {e}")))?;
                if !files.is_file(&dir.join(&path)) {
                    warnings.push(format!(
                        "{}:{line_no}: {kw} texture '{path}' not found (looked in {})",
                        file.display(),
                        folder_name(dir)
                    ));
                }
                let (slot, opts) = match kw {
                    "map_Kd" => (&mut m.map_kd, &mut m.map_kd_options),
                    "map_Ks" => (&mut m.map_ks, &mut m.map_ks_options),
                    "norm" | "map_norm" => (&mut m.map_norm, &mut m.map_norm_options),
                    _ => (&mut m.map_bump, &mut m.map_bump_options),
                };
                *slot = Some(path);
                *opts = options;
            }
            kw if MTL_QUIET.contains(&kw) => {}
            kw => match unused.iter_mut().find(|(k, _)| k == kw) {
                Some((_, at)) => at.push(line_no),
                None => unused.push((kw.to_string(), vec![line_no])),
            },
        }
    }
    if !unused.is_empty() {
        let list: Vec<String> = unused
            .iter()
            .map(|(kw, at)| match at.as_slice() {
                [one] => format!("{kw} (line {one})"),
                [first, ..] => format!("{kw} ({} lines from {first})", at.len()),
                [] => kw.clone(),
            })
            .collect();
        warnings.push(format!(
            "{}: statements Gloss reads but does not use, ignored: {}",
            file.display(),
            list.join(", ")
        ));
    }
    Ok(out)
}

/// A folder for a message: `.` for the current one (an empty path says
/// nothing).
fn folder_name(dir: &Path) -> String {
    match dir.as_os_str().is_empty() {
        true => ".".into(),
        false => dir.display().to_string(),
    }
}

/// The file names of one `mtllib` statement: the whole remainder if that is a
/// file, else names split at whitespace, re-joined until each ends in `.mtl`.
fn mtllib_names(files: &dyn Resolver, rest: &str, dir: &Path) -> Vec<String> {
    let whole = rest.replace('\\', "/");
    if files.is_file(&dir.join(&whole)) {
        return vec![whole];
    }
    let mut names = Vec::new();
    let mut cur: Vec<&str> = Vec::new();
    for t in whole.split_whitespace() {
        cur.push(t);
        if t.to_ascii_lowercase().ends_with(".mtl") {
            names.push(cur.join(" "));
            cur.clear();
        }
    }
    if !cur.is_empty() {
        names.push(cur.join(" "));
    }
    names
}

/// State shared with tobj's material callback (which is `Fn`).
struct MtlState {
    materials: Vec<MtlMaterial>,
    warnings: Vec<String>,
    error: Option<Error>,
    next: usize,
}

fn load_bytes(
    files: &dyn Resolver,
    bytes: Vec<u8>,
    file: &Path,
    base_dir: Option<&Path>,
) -> Result<ObjFile> {
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(too_big(file, bytes.len() as u64));
    }
    let mut warnings = Vec::new();
    let mut bytes = clean_text(bytes, file, &mut warnings);
    let scan = {
        // `clean_text` returns valid UTF-8; a failure here is a bug, not a panic.
        let text = std::str::from_utf8(&bytes)
            .map_err(|e| mesh_error(file, 0, format!("text decoding failed: {e}")))?;
        scan(text, file, &mut warnings)?
    };
    // Neutralise what tobj must not see, byte for byte (ASCII over whole tokens).
    for &(a, b) in &scan.blank {
        if let Some(r) = bytes.get_mut(a..b) {
            r.fill(b' ');
        }
    }
    for &(a, b) in &scan.zero {
        if let Some(r) = bytes.get_mut(a..b) {
            r.fill(b'0');
        }
    }
    for &at in &scan.comment_out {
        if let Some(c) = bytes.get_mut(at) {
            *c = b'#';
        }
    }

    let state = RefCell::new(MtlState {
        materials: Vec::new(),
        warnings: Vec::new(),
        error: None,
        next: 0,
    });
    let loader = |_: &Path| -> tobj::MTLLoadResult {
        let mut st = state.borrow_mut();
        // tobj calls back once per `mtllib`, in order: use our own parse of
        // the statement (tobj splits the name at the first ' ' only).
        let k = st.next;
        st.next += 1;
        let Some((line, rest)) = scan.mtllibs.get(k) else {
            return Err(tobj::LoadError::OpenFileFailed);
        };
        let Some(dir) = base_dir else {
            st.warnings.push(format!(
                "{}:{line}: mtllib '{rest}' not read (no folder to look in)",
                file.display()
            ));
            return Err(tobj::LoadError::OpenFileFailed);
        };
        let mut names = HashMap::new();
        let mut loaded = Vec::new();
        for name in mtllib_names(files, rest, dir) {
            let path = dir.join(&name);
            if let Err(e) = files.check(&path) {
                // Refused (a sandbox's): the OBJ's error at its mtllib.
                if st.error.is_none() {
                    st.error = Some(mesh_error(file, *line, format!("mtllib '{name}': {e}")));
                }
                continue;
            }
            if !files.is_file(&path) {
                st.warnings.push(format!(
                    "{}:{line}: material library '{name}' not found ({})",
                    file.display(),
                    path.display()
                ));
                continue;
            }
            let parsed = read_bounded(files, &path).and_then(|b| {
                let mut w = Vec::new();
                let b = clean_text(b, &path, &mut w);
                let text = String::from_utf8_lossy(&b);
                let mtl_dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
                let mats = parse_mtl(files, &text, &path, &mtl_dir, &mut w)?;
                Ok((mats, w))
            });
            match parsed {
                Ok((mats, w)) => {
                    st.warnings.extend(w);
                    for m in mats {
                        // tobj's offsets must match ours: one tobj material per ours.
                        names.insert(m.name.clone(), loaded.len());
                        loaded.push(tobj::Material {
                            name: m.name.clone(),
                            ..Default::default()
                        });
                        st.materials.push(m);
                    }
                }
                Err(e) => {
                    if st.error.is_none() {
                        st.error = Some(e);
                    }
                }
            }
        }
        if loaded.is_empty() {
            return Err(tobj::LoadError::OpenFileFailed);
        }
        Ok((loaded, names.into_iter().collect()))
    };
    // (`..Default::default()` keeps this compiling if tobj's optional features are on.)
    #[allow(clippy::needless_update)]
    let options = tobj::LoadOptions {
        single_index: true,
        triangulate: false,
        ignore_points: true,
        ignore_lines: true,
        ..Default::default()
    };
    let result = tobj::load_obj_buf(&mut std::io::Cursor::new(&bytes), &options, loader);
    let MtlState {
        materials,
        warnings: mtl_warnings,
        error,
        ..
    } = state.into_inner();
    if let Some(e) = error {
        return Err(e);
    }
    warnings.extend(mtl_warnings);
    let (models, _) = result.map_err(|e| mesh_error(file, 0, format!("OBJ parse failed: {e}")))?;
    drop(bytes);

    for (line, name) in &scan.usemtls {
        if !materials.iter().any(|m| &m.name == name) {
            warnings.push(format!(
                "{}:{line}: usemtl '{name}': no such material (the default is used)",
                file.display()
            ));
        }
    }
    build_mesh(models, materials, &scan.corner_flags, file, &mut warnings)
        .map(|mesh| ObjFile { mesh, warnings })
}

/// Merges tobj's models into one mesh, rebuilding partial uvs from the
/// per-corner flags of the validation pass, and triangulates the polygons.
fn build_mesh(
    models: Vec<tobj::Model>,
    mut materials: Vec<MtlMaterial>,
    corner_flags: &[u8],
    file: &Path,
    warnings: &mut Vec<String>,
) -> Result<Mesh> {
    let total_vertices: usize = models.iter().map(|m| m.mesh.positions.len() / 3).sum();
    let total_corners: usize = models.iter().map(|m| m.mesh.indices.len()).sum();
    if total_vertices > MAX_COUNT || total_corners > MAX_COUNT {
        return Err(Error::Limit(format!(
            "{}: more than 2^31 vertices or corners",
            file.display()
        )));
    }
    let internal = |m: &str| mesh_error(file, 0, format!("internal: {m}"));
    if total_corners != corner_flags.len() {
        return Err(internal("tobj's corners differ from the file's"));
    }
    let any_vt = corner_flags.iter().any(|f| f & 1 != 0);
    let all_vt = corner_flags.iter().all(|f| f & 1 != 0);
    let any_vn = corner_flags.iter().any(|f| f & 2 != 0);
    let all_vn = corner_flags.iter().all(|f| f & 2 != 0);

    let name = file
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let mut mesh = MeshParts {
        name,
        ..Default::default()
    };
    mesh.positions.reserve(total_vertices);
    let mut default_slot: Option<u32> = None;
    let mut corner_base = 0usize;
    let mut big_fans = 0usize;

    for model in models {
        let m = model.mesh;
        let nv = m.positions.len() / 3;
        let base = mesh.positions.len();
        mesh.positions.extend(
            m.positions
                .chunks_exact(3)
                .map(|c| Vec3::new(c[0], c[1], c[2])),
        );
        if any_vt {
            // Vertex k has a uv iff its corners have vt; tobj stored the uvs of
            // those vertices only, in vertex order.
            let mut has = vec![false; nv];
            for (c, &i) in m.indices.iter().enumerate() {
                if let (Some(h), Some(f)) =
                    (has.get_mut(i as usize), corner_flags.get(corner_base + c))
                {
                    *h = f & 1 != 0;
                }
            }
            let mut uv = m.texcoords.chunks_exact(2).map(|c| Vec2::new(c[0], c[1]));
            for h in has {
                mesh.uvs.push(if h {
                    uv.next().unwrap_or(Vec2::ZERO)
                } else {
                    Vec2::ZERO
                });
            }
        }
        if all_vn {
            if m.normals.len() != nv * 3 {
                return Err(internal("normal count"));
            }
            mesh.normals.extend(
                m.normals
                    .chunks_exact(3)
                    .map(|c| Vec3::new(c[0], c[1], c[2])),
            );
        }
        let slot = match m.material_id {
            Some(id) if id < materials.len() => id as u32,
            _ => *default_slot.get_or_insert(materials.len() as u32),
        };
        // Faces: `face_arities` is empty when every face is a triangle.
        let arities: Vec<usize> = if m.face_arities.is_empty() {
            vec![3; m.indices.len() / 3]
        } else {
            m.face_arities.iter().map(|&a| a as usize).collect()
        };
        if arities.iter().sum::<usize>() != m.indices.len() {
            return Err(internal("face sizes"));
        }
        let mut at = 0;
        for k in arities {
            let ring: Vec<u32> = m.indices[at..at + k]
                .iter()
                .map(|&i| (base + i as usize) as u32)
                .collect();
            at += k;
            if ring.iter().any(|&i| i as usize >= mesh.positions.len()) {
                return Err(internal("vertex index"));
            }
            let pts: Vec<Vec3> = ring.iter().map(|&i| mesh.positions[i as usize]).collect();
            let poly = mesh.polygons.len() as u32;
            mesh.polygons.push(Polygon {
                normal: newell_normal(&pts),
                centroid: pts.iter().copied().sum::<Vec3>() / k as f32,
            });
            let (tris, fanned) = triangulate(&pts);
            big_fans += fanned as usize;
            for t in tris {
                mesh.triangles.push(t.map(|i| ring[i]));
                mesh.triangle_polygon.push(poly);
                mesh.triangle_material.push(slot);
            }
        }
        corner_base += m.indices.len();
    }
    if default_slot.is_some() {
        materials.push(MtlMaterial::default());
    }
    mesh.materials = materials;
    if mesh.materials.is_empty() {
        mesh.materials.push(MtlMaterial::default());
    }
    if big_fans > 0 {
        warnings.push(format!("{}: {big_fans} concave polygons with more than {MAX_EAR_CLIP} corners were fanned, not ear-clipped", file.display()));
    }
    if any_vt && !all_vt {
        let missing = corner_flags.iter().filter(|f| *f & 1 == 0).count();
        warnings.push(format!(
            "{}: {missing} of {} face corners have no texture coordinate; they get (0, 0)",
            file.display(),
            corner_flags.len()
        ));
    }
    if any_vn && !all_vn {
        let missing = corner_flags.iter().filter(|f| *f & 2 == 0).count();
        warnings.push(format!("{}: {missing} of {} face corners have no normal; the file's normals are ignored (recomputed)", file.display(), corner_flags.len()));
    }
    if !mesh.normals.is_empty() {
        let bad = mesh
            .normals
            .iter()
            .filter(|n| !n.is_finite() || n.length_squared() == 0.0)
            .count();
        if bad > 0 {
            warnings.push(format!("{}: {bad} normals are zero or not finite; the file's normals are ignored (recomputed)", file.display()));
            mesh.normals.clear();
        } else {
            for n in &mut mesh.normals {
                *n = n.normalize_or(Vec3::Z);
            }
        }
    }
    Mesh::new(mesh)
}

/// 2D cross product of (b − a) and (c − b): > 0 for a left (convex) turn.
fn turn(a: Vec2, b: Vec2, c: Vec2) -> f32 {
    (b - a).perp_dot(c - b)
}

/// Triangulates one polygon given its corner positions, returning triangles of
/// corner indices wound like the polygon, and whether a large concave polygon
/// had to be fanned. Convex (or degenerate) polygons are fanned from corner 0;
/// concave ones are ear-clipped in the plane of their Newell normal.
pub fn triangulate(pts: &[Vec3]) -> (Vec<[usize; 3]>, bool) {
    let k = pts.len();
    let fan = || {
        (1..k.saturating_sub(1))
            .map(|i| [0, i, i + 1])
            .collect::<Vec<_>>()
    };
    if k <= 3 {
        return (fan(), false);
    }
    let n = newell_normal(pts);
    if n == Vec3::ZERO || !pts.iter().all(|p| p.is_finite()) {
        return (fan(), false);
    }
    // A frame (u, v) of the polygon's plane with u × v = n, so that the polygon
    // runs counter-clockwise in (u, v) coordinates.
    let (u, mut v) = n.any_orthonormal_pair();
    if u.cross(v).dot(n) < 0.0 {
        v = -v;
    }
    let p2: Vec<Vec2> = pts
        .iter()
        .map(|p| Vec2::new((*p - pts[0]).dot(u), (*p - pts[0]).dot(v)))
        .collect();
    let scale = p2
        .iter()
        .fold(0.0f32, |m, p| m.max(p.abs().max_element()))
        .max(f32::MIN_POSITIVE);
    let eps = 1e-7 * scale * scale;
    if k == 4 {
        // A quad: of its two diagonals take the one whose triangles both wind
        // like the quad (the 0–2 fan first); a twisted quad gets the diagonal
        // whose worse triangle is the least wrong.
        let area = |a: usize, b: usize, c: usize| (p2[b] - p2[a]).perp_dot(p2[c] - p2[a]);
        let d02 = area(0, 1, 2).min(area(0, 2, 3));
        let d13 = area(1, 2, 3).min(area(1, 3, 0));
        return if d02 > 0.0 || d02 >= d13 {
            (vec![[0, 1, 2], [0, 2, 3]], false)
        } else {
            (vec![[1, 2, 3], [1, 3, 0]], false)
        };
    }
    let convex = (0..k).all(|i| turn(p2[(i + k - 1) % k], p2[i], p2[(i + 1) % k]) >= -eps);
    if convex {
        return (fan(), false);
    }
    if k > MAX_EAR_CLIP {
        return (fan(), true);
    }
    // Ear clipping: a convex corner whose triangle holds no other corner is an
    // ear; cut it off and go on. Scanning resumes where the last ear was cut.
    let mut ring: Vec<usize> = (0..k).collect();
    let mut out = Vec::with_capacity(k - 2);
    let mut start = 0usize;
    let inside = |p: Vec2, a: Vec2, b: Vec2, c: Vec2| {
        // p in the closed triangle abc (counter-clockwise): on the left of every edge.
        (b - a).perp_dot(p - a) >= 0.0
            && (c - b).perp_dot(p - b) >= 0.0
            && (a - c).perp_dot(p - c) >= 0.0
    };
    while ring.len() > 3 {
        let m = ring.len();
        let mut ear = None;
        for step in 0..m {
            let i = (start + step) % m;
            let (ia, ib, ic) = (ring[(i + m - 1) % m], ring[i], ring[(i + 1) % m]);
            let (a, b, c) = (p2[ia], p2[ib], p2[ic]);
            if turn(a, b, c) <= eps {
                continue;
            }
            let blocked = ring.iter().any(|&j| {
                let p = p2[j];
                j != ia && j != ib && j != ic && p != a && p != b && p != c && inside(p, a, b, c)
            });
            if !blocked {
                ear = Some(i);
                break;
            }
        }
        // No clean ear (a self-touching or numerically flat polygon): cut the
        // most convex corner so the loop always ends with k − 2 triangles.
        let i = ear.unwrap_or_else(|| {
            (0..m)
                .max_by(|&x, &y| {
                    let t = |i: usize| {
                        turn(
                            p2[ring[(i + m - 1) % m]],
                            p2[ring[i]],
                            p2[ring[(i + 1) % m]],
                        )
                    };
                    t(x).total_cmp(&t(y))
                })
                .unwrap_or(0)
        });
        out.push([ring[(i + m - 1) % m], ring[i], ring[(i + 1) % m]]);
        ring.remove(i);
        start = if i == 0 { 0 } else { i - 1 };
    }
    out.push([ring[0], ring[1], ring[2]]);
    (out, false)
}
