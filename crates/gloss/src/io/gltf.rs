//! glTF 2.0 files (`.gltf` + `.bin` + images, `.glb`, embedded `data:` URIs)
//! → Gloss objects, cameras and warnings.
//!
//! **Input**: a path and the texture decode [`Limits`]. **Output**: a
//! [`GltfScene`]: one [`Object`] per primitive instance (placed by the node
//! hierarchy of the file's default scene), every camera of that scene, and
//! warnings for what was read but not used. Everything is checked before it
//! is used; a broken file is an error that names it, never a panic, an
//! out-of-bounds read or an allocation the file's size does not justify.
//!
//! **What is read** (the `gltf` crate parses and validates the JSON — every
//! index reference in range —; the buffers, accessors and images are read
//! here, so that every byte range and every decode is checked):
//! - Buffers: the GLB `BIN` chunk, `data:` URIs (base64 or percent-encoded),
//!   or files beside the `.gltf` (the URI percent-decoded: `cesium%20logo.png`
//!   is `cesium logo.png`). Other URI schemes are an error. A buffer shorter
//!   than its `byteLength` is an error; a file is read up to `byteLength`.
//! - Accessors: every component type (normalised or not, glTF §3.11), any
//!   `byteStride`, sparse accessors, accessors without a buffer view (zeros).
//!   The byte range `offset + stride·(count − 1) + element size` must lie in
//!   the buffer view, and the view in its buffer (checked in u64 arithmetic
//!   before anything is allocated).
//! - Primitives: `TRIANGLES`, `TRIANGLE_STRIP`, `TRIANGLE_FAN` (the strip's
//!   odd triangles re-wound as glTF §3.7.2.1 says); points and lines are
//!   skipped with a warning. Indices optional; an index past the vertex
//!   count, or a non-finite position, normal, uv or tangent, is an error.
//! - Meshes without `NORMAL` get flat normals, as glTF requires ("client
//!   implementations MUST calculate flat normals"), through
//!   [`normals::apply`] with a 0° crease. `TEXCOORD_n` (n chosen by the
//!   material's base colour texture, else its normal texture, default 0) is
//!   converted to Gloss's v-up space: **uv = (u, 1 − v)** (conventions §6).
//! - Tangents: `TANGENT` is kept with its `w`. glTF's bitangent
//!   `w·(N × T)` points towards the image's top, i.e. along −v of glTF's
//!   uvs, which is +v after the conversion: the file's `w` is already the
//!   handedness in Gloss's space and is kept as it is (MikkTSpace on the
//!   converted uvs, [`tangents::mikktspace`], gives the same `w`; tested on
//!   NormalTangentMirrorTest). Without `TANGENT`, a primitive whose material
//!   has a normal map gets MikkTSpace tangents here, after its normals are
//!   final; other meshes keep `tangents` empty.
//! - Nodes: `world_from_object` = the product of the matrices (or T·R·S) from
//!   the scene's root down. A node reached twice (a cycle, or two parents) is
//!   an error. Where the product has a negative determinant the triangles of
//!   that instance are re-wound (tangents' `w` is left alone: the renderer
//!   flips the handedness of any mirroring transform), so faces
//!   stay counter-clockwise from outside in world space, as glTF §3.7.4
//!   requires. Skins, morph targets and animations are ignored (warning).
//! - Cameras (glTF §3.10): placed by their node — `eye` = the node's origin,
//!   `target` one unit along its −z, `up` its +y. Perspective: `yfov` (radians
//!   → degrees), `znear`, `zfar`; an infinite `zfar` becomes 2 × the
//!   distance from the eye to the farthest corner of the objects' bounds
//!   (at least 1000 × znear). Orthographic: `height = 2·ymag`, `znear`,
//!   `zfar`. `aspectRatio` and `xmag` are not used: the frame's size sets
//!   the aspect.
//!
//! **Materials** — glTF's metallic-roughness model mapped onto Phong
//! (conventions §4; docs/gltf.md says the same), with base = `baseColorFactor.rgb`,
//! m = `metallicFactor`, r = `roughnessFactor` (both clamped to [0, 1]):
//! - `kd = base·(1 − m)`, `ka = kd`, `ks = mix(0.04, base, m)` (the
//!   dielectric F0 of 4 % for m = 0, the base colour for a metal),
//!   `model = Blinn`, `shininess = 2/α² − 2` with α = r² (the Blinn-Phong
//!   exponent with the same slope distribution as Beckmann of roughness α,
//!   Walter et al. 2007), clamped to [1, 4096] (r = 0 gives 4096);
//! - `baseColorTexture` → `diffuse_map` (sRGB), which multiplies emission,
//!   ambient and diffuse (conventions §5): kd_eff = tex · base · (1 − m); when
//!   m = 1 it is also the `specular_map` (ks_eff = tex · base), otherwise the
//!   specular colour does not follow the texture;
//! - `normalTexture` → `normal_map` (linear) with its `scale`;
//! - `emissiveFactor` × `KHR_materials_emissive_strength` → `emission`
//!   (multiplied by the base colour texture where there is one, as every
//!   Gloss diffuse map does); `emissiveTexture`, `occlusionTexture`,
//!   `metallicRoughnessTexture`, alpha modes other than OPAQUE and vertex
//!   colours are not used (one warning each);
//! - `doubleSided` → [`Cull::None`] (two-sided lighting), else [`Cull::Back`];
//! - samplers: `wrapS` → `wrap_u`, `wrapT` → `wrap_v` (REPEAT, CLAMP_TO_EDGE,
//!   MIRRORED_REPEAT → repeat, clamp, mirror: each is symmetric about the
//!   integers, so the v flip does not change it), the mag and min filters as
//!   given, and bilinear / trilinear where the file gives none.
//!
//! **KHR_texture_transform** in Gloss's space. glTF looks up
//! uv′ = O + R_g·(S ⊙ uv) in glTF's space, R_g = [[c, s], [−s, c]]
//! (c = cos θ, s = sin θ). With F(u, v) = (u, 1 − v) taking glTF's space to
//! Gloss's and back, the Gloss lookup of a mesh uv `a` is F(O + R_g·(S ⊙ F(a))),
//! which is exactly a [`TextureMap`]'s `R(θ)·(a ⊙ S) + offset` with R the
//! counter-clockwise rotation by the SAME θ, the same `scale` S and
//! **offset = (Oₓ + sin θ · S_y, 1 − O_y − cos θ · S_y)**; every transform is
//! expressible. The identity gives offset (0, 0). A transform's `texCoord`
//! overrides the texture's.
//!
//! **Extensions**: supported are [`SUPPORTED_EXTENSIONS`]; any other in
//! `extensionsRequired` is an error naming it and the file, in
//! `extensionsUsed` a warning.
//!
//! **Images** are decoded under the caller's [`Limits`]: files through
//! [`texture::load`](fn@texture::load), bytes (GLB buffer views, `data:` URIs) by the same
//! rules here ([`decode_image`]): the header is read first, and a size past
//! the limits is refused before any pixel buffer exists. Each image is
//! decoded once per colour space and shared. An image that cannot be used
//! (a missing file, undecodable bytes, over the limits) is a warning and its
//! map is dropped — the policy of MTL maps, since third-party files are
//! often incomplete; a buffer view outside its buffer is an error.

use std::borrow::Cow;
use std::collections::{HashMap, HashSet};
use std::path::{Component, Path, PathBuf};
use std::sync::Arc;

use glam::{Mat4, Vec2, Vec3, Vec4};
use gltf::json;

use crate::color::ColorSpace;
use crate::error::{Error, Result};
use crate::geometry::{normals, tangents, Mesh};
use crate::io::image;
use crate::io::resolve::{Disk, Resolver};
use crate::limits::Limits;
use crate::model::{
    AlphaMode, Camera, Cull, Interpolation, LightingModel, Material, NormalMap, NormalOptions,
    NormalSource, Object, Projection, Shading, TexCoords, TextureMap,
};
use crate::texture::{MagFilter, MinFilter, Sampler, Texture, Wrap};

/// Largest `.gltf`, `.glb` or `.bin` file read: 2 GiB (as for OBJ files).
pub const MAX_FILE_BYTES: u64 = 2 << 30;

/// Largest number of vertices in all of a file's meshes together (2²⁸; a
/// mesh is built per primitive, so many primitives sharing one accessor
/// cannot multiply memory past it).
pub const MAX_VERTICES: u64 = 1 << 28;

/// The glTF extensions Gloss reads; another one in `extensionsRequired` is
/// an error.
pub const SUPPORTED_EXTENSIONS: &[&str] =
    &["KHR_texture_transform", "KHR_materials_emissive_strength"];

/// What a glTF file gives Gloss.
#[derive(Clone, Debug, Default)]
pub struct GltfScene {
    /// One per primitive instance, in node order (depth first).
    pub objects: Vec<Object>,
    /// The cameras of the scene's nodes, with their names.
    pub cameras: Vec<(String, Camera)>,
    /// What was read but not used, or skipped.
    pub warnings: Vec<String>,
}

impl GltfScene {
    /// World-space bounds of every object (`None` when nothing is finite).
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        let mut out: Option<(Vec3, Vec3)> = None;
        for o in &self.objects {
            let Some((lo, hi)) = o.mesh.bounds() else {
                continue;
            };
            for k in 0..8 {
                let c = Vec3::new(
                    if k & 1 == 0 { lo.x } else { hi.x },
                    if k & 2 == 0 { lo.y } else { hi.y },
                    if k & 4 == 0 { lo.z } else { hi.z },
                );
                let p = o.world_from_object.transform_point3(c);
                if !p.is_finite() {
                    continue;
                }
                out = Some(match out {
                    None => (p, p),
                    Some((a, b)) => (a.min(p), b.max(p)),
                });
            }
        }
        out
    }
}

fn err(file: &Path, message: impl Into<String>) -> Error {
    Error::Mesh {
        file: file.to_path_buf(),
        line: 0,
        message: message.into(),
    }
}

/// Loads a `.gltf` or `.glb` file from the disk (see the module contract).
pub fn load(path: &Path, limits: &Limits) -> Result<GltfScene> {
    load_in(&Disk, path, limits)
}

/// [`load`] through `files`: the file, its buffers and its images.
pub fn load_in(files: &dyn Resolver, path: &Path, limits: &Limits) -> Result<GltfScene> {
    let bytes = read_file(files, path, path, None)?;
    let (json_bytes, bin) = if bytes.starts_with(b"glTF") {
        split_glb(&bytes).map_err(|m| err(path, m))?
    } else {
        (&bytes[..], None)
    };
    // A UTF-8 byte-order mark before the JSON (some exporters write one).
    let json_bytes = json_bytes
        .strip_prefix(b"\xef\xbb\xbf")
        .unwrap_or(json_bytes);
    let raw: serde_json::Value =
        serde_json::from_slice(json_bytes).map_err(|e| err(path, format!("invalid JSON: {e}")))?;
    let mut warnings = Vec::new();
    check_header(path, &raw, &mut warnings)?;
    let root: json::Root = json::deserialize::from_slice(json_bytes)
        .map_err(|e| err(path, format!("not a valid glTF document: {e}")))?;
    // The `gltf` crate is given only what the checks above let through;
    // should it still panic on some malformed input, that is this file's
    // error, not the caller's crash.
    let file_len = bytes.len() as u64;
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        finish(files, path, limits, file_len, bin, &raw, warnings, root)
    }))
    .unwrap_or_else(|p| {
        let what = p
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| p.downcast_ref::<String>().cloned())
            .unwrap_or_default();
        Err(err(
            path,
            format!("malformed glTF (the reader failed: {what})"),
        ))
    })
}

/// Validation by the `gltf` crate, then the buffers and the scene.
#[allow(clippy::too_many_arguments)] // one call, in `load_in`
fn finish(
    files: &dyn Resolver,
    path: &Path,
    limits: &Limits,
    file_len: u64,
    bin: Option<&[u8]>,
    raw: &serde_json::Value,
    warnings: Vec<String>,
    root: json::Root,
) -> Result<GltfScene> {
    let doc = gltf::Document::from_json(root).map_err(|e| match e {
        gltf::Error::Validation(list) => {
            let shown: Vec<String> = list
                .iter()
                .take(8)
                .map(|(p, e)| format!("{p}: {e}"))
                .collect();
            err(
                path,
                format!(
                    "invalid glTF ({} problem{}): {}",
                    list.len(),
                    if list.len() == 1 { "" } else { "s" },
                    shown.join("; ")
                ),
            )
        }
        other => err(path, format!("invalid glTF: {other}")),
    })?;
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let mut loader = Loader {
        files,
        path,
        dir,
        doc: &doc,
        raw,
        buffers: Vec::new(),
        data_budget: file_len,
        limits: *limits,
        warnings,
        warned: HashSet::new(),
        images: HashMap::new(),
        meshes: HashMap::new(),
        vertices_read: 0,
        triangles_read: 0,
    };
    loader.load_buffers(bin)?;
    loader.run()
}

/// Reads the first `want` bytes of `file` (all of it when `None`) through
/// `files`, refusing a file over [`MAX_FILE_BYTES`] or shorter than `want`.
/// Errors name `owner` (the glTF file) and `file`.
fn read_file(
    files: &dyn Resolver,
    owner: &Path,
    file: &Path,
    want: Option<u64>,
) -> Result<Vec<u8>> {
    let mut out = files.read(file, MAX_FILE_BYTES).map_err(|e| match e {
        Error::Io { source, .. } if owner != file => {
            err(owner, format!("cannot read '{}': {source}", file.display()))
        }
        Error::Limit(m) => err(
            owner,
            format!("{m} (a glTF file or buffer may have at most {MAX_FILE_BYTES} bytes, 2 GiB)"),
        ),
        other => other,
    })?;
    let len = out.len() as u64;
    let want = want.unwrap_or(len);
    if len < want {
        return Err(err(
            owner,
            format!(
                "'{}' has {len} bytes, fewer than the {want} bytes its buffer declares",
                file.display()
            ),
        ));
    }
    out.truncate(want as usize);
    Ok(out)
}

fn le_u32(b: &[u8], at: usize) -> u32 {
    u32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]])
}

/// The JSON and BIN chunks of a GLB (glTF §4.4), every length checked
/// against the bytes there are. Unknown chunk types are skipped.
fn split_glb(bytes: &[u8]) -> std::result::Result<(&[u8], Option<&[u8]>), String> {
    if bytes.len() < 12 {
        return Err(format!(
            "truncated GLB: {} bytes, the header alone has 12",
            bytes.len()
        ));
    }
    let version = le_u32(bytes, 4);
    if version != 2 {
        return Err(format!(
            "GLB version {version}: only version 2 is supported"
        ));
    }
    let length = le_u32(bytes, 8) as u64;
    if length > bytes.len() as u64 {
        return Err(format!(
            "the GLB header declares {length} bytes but the file has {}",
            bytes.len()
        ));
    }
    let data = &bytes[..length as usize];
    let (mut pos, mut chunk) = (12usize, 0usize);
    let (mut json, mut bin) = (None, None);
    while pos < data.len() {
        if data.len() - pos < 8 {
            return Err(format!(
                "GLB chunk {chunk}: truncated chunk header at byte {pos}"
            ));
        }
        let clen = le_u32(data, pos) as u64;
        let ctype = [data[pos + 4], data[pos + 5], data[pos + 6], data[pos + 7]];
        let start = pos + 8;
        let remain = (data.len() - start) as u64;
        if clen > remain {
            return Err(format!(
                "GLB chunk {chunk} ({}) declares {clen} bytes but only {remain} remain after byte {start}",
                String::from_utf8_lossy(&ctype).trim_end_matches('\0')
            ));
        }
        let end = start + clen as usize;
        match (&ctype, chunk) {
            (b"JSON", 0) => json = Some(&data[start..end]),
            (b"JSON", _) => return Err(format!("GLB chunk {chunk}: a second JSON chunk")),
            (_, 0) => return Err("GLB: the first chunk is not JSON".into()),
            (b"BIN\0", 1) => bin = Some(&data[start..end]),
            (b"BIN\0", _) => {
                return Err(format!("GLB chunk {chunk}: BIN must be the second chunk"))
            }
            _ => {}
        }
        pos = end;
        chunk += 1;
    }
    let json = json.ok_or("GLB without a JSON chunk")?;
    Ok((json, bin))
}

/// `asset.version` and the extension lists, from the raw JSON (so that the
/// error names the extension, before the `gltf` crate's validation).
fn check_header(path: &Path, raw: &serde_json::Value, warnings: &mut Vec<String>) -> Result<()> {
    let version = raw
        .get("asset")
        .and_then(|a| a.get("version"))
        .and_then(|v| v.as_str())
        .ok_or_else(|| err(path, "not a glTF file: no asset.version"))?;
    if !version.starts_with("2.") {
        return Err(err(
            path,
            format!("glTF version {version}: only 2.x is supported"),
        ));
    }
    let list = |key: &str| -> Vec<String> {
        raw.get(key)
            .and_then(|v| v.as_array())
            .map(|a| {
                a.iter()
                    .filter_map(|s| s.as_str().map(String::from))
                    .collect()
            })
            .unwrap_or_default()
    };
    // Shapes the `gltf` crate's validation lets through but its accessors
    // unwrap: an image with neither source (or a buffer view without a MIME
    // type), a camera whose type names a projection it does not have.
    let items = |key: &str| {
        raw.get(key)
            .and_then(|v| v.as_array())
            .cloned()
            .unwrap_or_default()
    };
    for (i, img) in items("images").iter().enumerate() {
        let ok = if img.get("bufferView").is_some() {
            img.get("mimeType").is_some_and(|m| m.is_string())
        } else {
            img.get("uri").is_some_and(|u| u.is_string())
        };
        if !ok {
            return Err(err(
                path,
                format!("image {i} has neither a uri nor a bufferView with a mimeType"),
            ));
        }
    }
    for (i, cam) in items("cameras").iter().enumerate() {
        let ty = cam.get("type").and_then(|t| t.as_str()).unwrap_or("");
        if !matches!(ty, "perspective" | "orthographic")
            || cam.get(ty).is_none_or(|v| !v.is_object())
        {
            return Err(err(
                path,
                format!("camera {i}: type '{ty}' without its '{ty}' object"),
            ));
        }
    }
    // Every primitive's accessor references (the crate's validation reads
    // the POSITION accessor before it checks the index).
    let n_accessors = items("accessors").len() as u64;
    for (mi, mesh) in items("meshes").iter().enumerate() {
        let prims = mesh
            .get("primitives")
            .and_then(|p| p.as_array())
            .cloned()
            .unwrap_or_default();
        for (pi, prim) in prims.iter().enumerate() {
            let attrs = prim.get("attributes").and_then(|a| a.as_object());
            let refs = attrs
                .into_iter()
                .flat_map(|a| a.iter().map(|(k, v)| (k.clone(), v)))
                .chain(prim.get("indices").map(|v| ("indices".to_string(), v)));
            for (key, v) in refs {
                if v.as_u64().is_none_or(|i| i >= n_accessors) {
                    return Err(err(
                        path,
                        format!(
                            "mesh {mi} primitive {pi}: {key} names accessor {v}, but there are {n_accessors}"
                        ),
                    ));
                }
            }
        }
    }
    for ext in list("extensionsRequired") {
        if !SUPPORTED_EXTENSIONS.contains(&ext.as_str()) {
            return Err(err(
                path,
                format!(
                    "the file requires the glTF extension '{ext}', which Gloss does not support \
                     (supported: {})",
                    SUPPORTED_EXTENSIONS.join(", ")
                ),
            ));
        }
    }
    for ext in list("extensionsUsed") {
        if !SUPPORTED_EXTENSIONS.contains(&ext.as_str()) {
            warnings.push(format!(
                "{}: extension '{ext}' is not supported and was ignored",
                path.display()
            ));
        }
    }
    Ok(())
}

/// An accessor type's name in the glTF specification.
fn type_name(d: gltf::accessor::Dimensions) -> &'static str {
    use gltf::accessor::Dimensions::*;
    match d {
        Scalar => "SCALAR",
        Vec2 => "VEC2",
        Vec3 => "VEC3",
        Vec4 => "VEC4",
        Mat2 => "MAT2",
        Mat3 => "MAT3",
        Mat4 => "MAT4",
    }
}

/// A component type's name in the glTF specification.
fn component_name(t: gltf::accessor::DataType) -> &'static str {
    use gltf::accessor::DataType::*;
    match t {
        I8 => "BYTE",
        U8 => "UNSIGNED_BYTE",
        I16 => "SHORT",
        U16 => "UNSIGNED_SHORT",
        U32 => "UNSIGNED_INT",
        F32 => "FLOAT",
    }
}

/// Decodes standard base64 (padding optional, no whitespace).
fn base64_decode(s: &str) -> Option<Vec<u8>> {
    let s = s.trim_end_matches('=');
    let mut out = Vec::with_capacity(s.len() / 4 * 3 + 3);
    let (mut acc, mut bits) = (0u32, 0u32);
    for c in s.bytes() {
        let v = match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' | b'-' => 62,
            b'/' | b'_' => 63,
            _ => return None,
        } as u32;
        acc = (acc << 6) | v;
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
            acc &= (1 << bits) - 1;
        }
    }
    Some(out)
}

/// %XX decoding of a URI's bytes.
fn percent_decode(s: &str) -> Option<Vec<u8>> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hex = std::str::from_utf8(b.get(i + 1..i + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    Some(out)
}

/// The scheme of `uri` (RFC 3986 §3.1: a letter, then letters, digits, `+`,
/// `-` or `.`, then `:`, before any `/`, `?` or `#`), if it has one.
fn uri_scheme(uri: &str) -> Option<&str> {
    let end = uri.find(':')?;
    let scheme = &uri[..end];
    let mut chars = scheme.chars();
    let first = chars.next()?;
    (first.is_ascii_alphabetic()
        && chars.all(|c| c.is_ascii_alphanumeric() || matches!(c, '+' | '-' | '.')))
    .then_some(scheme)
}

/// The bytes of a `data:` URI, or `None` when `uri` is not one.
fn data_uri(uri: &str) -> Option<std::result::Result<Vec<u8>, String>> {
    let rest = uri.strip_prefix("data:")?;
    let Some((header, payload)) = rest.split_once(',') else {
        return Some(Err("a data: URI without ','".into()));
    };
    Some(if header.ends_with(";base64") {
        base64_decode(payload).ok_or_else(|| "a data: URI with invalid base64".to_string())
    } else {
        percent_decode(payload).ok_or_else(|| "a data: URI with an invalid %-escape".to_string())
    })
}

/// Decodes an image held in memory (a GLB buffer view, a `data:` URI) into
/// a texture, by the rules of [`texture::load`](fn@texture::load): the format is guessed from
/// the bytes, `limits` are given to image-rs before any pixel is decoded and
/// checked again against the header's size, sRGB 8- and 16-bit channels are
/// decoded to linear light in the `Srgb` space, float images kept as they
/// are. `label` names the image in errors.
pub fn decode_image(
    bytes: &[u8],
    label: &str,
    space: ColorSpace,
    limits: &Limits,
) -> Result<Texture> {
    image::load_from_memory(bytes, Path::new(label), space, limits)
}

/// What a glTF material becomes, with what its primitive must provide.
#[derive(Clone)]
struct MaterialInfo {
    material: Material,
    cull: Cull,
    /// The TEXCOORD set the textures read.
    uv_set: u32,
    /// A normal map: the mesh needs tangents.
    wants_tangents: bool,
    has_maps: bool,
}

/// (mesh, primitive, uv set, tangents wanted, re-wound).
type MeshKey = (usize, usize, u32, bool, bool);

/// A `KHR_texture_transform` as read: offset, rotation, scale, texCoord.
type RawTransform = ([f32; 2], f32, [f32; 2], Option<u32>);

struct Loader<'a> {
    files: &'a dyn Resolver,
    path: &'a Path,
    dir: PathBuf,
    doc: &'a gltf::Document,
    raw: &'a serde_json::Value,
    buffers: Vec<Cow<'a, [u8]>>,
    /// Bytes an accessor without a buffer view may expand to (the file and
    /// its buffers: nothing larger is justified by the input).
    data_budget: u64,
    limits: Limits,
    warnings: Vec<String>,
    warned: HashSet<String>,
    images: HashMap<(usize, ColorSpace), Option<Arc<Texture>>>,
    /// (mesh, primitive, uv set, tangents, re-wound) → the mesh (None: skipped).
    meshes: HashMap<MeshKey, Option<Arc<Mesh>>>,
    /// Vertices and triangles of every mesh built so far.
    vertices_read: u64,
    triangles_read: u64,
}

/// One attribute's values, f64 per component (exact for every glTF
/// component type), `count × comps` of them.
struct Values {
    data: Vec<f64>,
    comps: usize,
}

impl Values {
    fn count(&self) -> usize {
        self.data.len() / self.comps.max(1)
    }
    fn get<const N: usize>(&self, k: usize) -> [f32; N] {
        std::array::from_fn(|c| self.data[k * self.comps + c] as f32)
    }
}

impl<'a> Loader<'a> {
    fn warn(&mut self, message: String) {
        self.warnings
            .push(format!("{}: {message}", self.path.display()));
    }

    /// Warns once per `key`.
    fn warn_once(&mut self, key: &str, message: String) {
        if self.warned.insert(key.to_string()) {
            self.warn(message);
        }
    }

    fn fail(&self, message: impl Into<String>) -> Error {
        err(self.path, message)
    }

    fn load_buffers(&mut self, bin: Option<&'a [u8]>) -> Result<()> {
        for b in self.doc.buffers() {
            let i = b.index();
            let len = b.length() as u64;
            let data: Cow<'a, [u8]> = match b.source() {
                gltf::buffer::Source::Bin => {
                    let bin = bin.ok_or_else(|| {
                        self.fail(format!(
                            "buffer {i} has no uri and there is no GLB BIN chunk to take it from"
                        ))
                    })?;
                    Cow::Borrowed(bin)
                }
                gltf::buffer::Source::Uri(uri) => {
                    Cow::Owned(self.uri_bytes(uri, Some(len), &format!("buffer {i}"))?)
                }
            };
            if (data.len() as u64) < len {
                return Err(self.fail(format!(
                    "buffer {i} declares {len} bytes (byteLength) but has only {}",
                    data.len()
                )));
            }
            let data = match data {
                Cow::Borrowed(b) => Cow::Borrowed(&b[..len as usize]),
                Cow::Owned(mut v) => {
                    v.truncate(len as usize);
                    Cow::Owned(v)
                }
            };
            self.data_budget = self.data_budget.saturating_add(len);
            self.buffers.push(data);
        }
        Ok(())
    }

    /// The file a relative URI names (percent-decoded, against the glTF's
    /// folder), in every mode: a scheme (`file:`, `http:`, …), an absolute
    /// path, or a path that climbs out of the glTF file's folder is refused
    /// (docs/gltf.md, "URIs"); then the resolver's own [`Resolver::check`]
    /// (a sandbox's), so that a refused file is an error, never a warning.
    fn uri_path(&self, uri: &str, what: &str) -> Result<PathBuf> {
        let refuse = |why: &str| {
            self.fail(format!(
                "{what}: the URI '{uri}' {why}; a glTF file may name only relative paths inside \
                 its own folder and data: URIs"
            ))
        };
        if uri_scheme(uri).is_some() {
            return Err(refuse("has a scheme Gloss does not read"));
        }
        let bytes = percent_decode(uri)
            .ok_or_else(|| self.fail(format!("{what}: the URI '{uri}' has an invalid %-escape")))?;
        let name = String::from_utf8(bytes)
            .map_err(|_| self.fail(format!("{what}: the URI '{uri}' is not UTF-8 once decoded")))?;
        if name.contains('\0') {
            return Err(refuse("holds a NUL byte once decoded"));
        }
        let relative = Path::new(&name);
        if relative.has_root() || relative.is_absolute() {
            return Err(refuse("is an absolute path"));
        }
        let mut depth = 0usize;
        for c in relative.components() {
            match c {
                Component::Normal(_) => depth += 1,
                Component::CurDir => {}
                Component::ParentDir if depth > 0 => depth -= 1,
                _ => return Err(refuse("climbs out of the glTF file's folder")),
            }
        }
        let file = self.dir.join(relative);
        self.files
            .check(&file)
            .map_err(|e| self.fail(format!("{what}: the URI '{uri}': {e}")))?;
        Ok(file)
    }

    /// The bytes a buffer or image URI stands for (at most `want` of a file).
    fn uri_bytes(&self, uri: &str, want: Option<u64>, what: &str) -> Result<Vec<u8>> {
        if let Some(d) = data_uri(uri) {
            return d.map_err(|m| self.fail(format!("{what}: {m}")));
        }
        let file = self.uri_path(uri, what)?;
        read_file(self.files, self.path, &file, want).map_err(|e| match e {
            Error::Mesh { message, .. } => self.fail(format!("{what}: {message}")),
            other => other,
        })
    }

    /// The bytes of a buffer view, checked against its buffer.
    fn view_bytes(&self, view: &gltf::buffer::View) -> Result<&[u8]> {
        let b = view.buffer().index();
        let buf = self.buffers.get(b).ok_or_else(|| {
            self.fail(format!(
                "bufferView {} names buffer {b}, which has no data",
                view.index()
            ))
        })?;
        let (start, len) = (view.offset() as u64, view.length() as u64);
        let end = start.saturating_add(len);
        if end > buf.len() as u64 {
            return Err(self.fail(format!(
                "bufferView {} (bytes {start}..{end}) runs past the end of buffer {b} ({} bytes)",
                view.index(),
                buf.len()
            )));
        }
        Ok(&buf[start as usize..end as usize])
    }

    /// Reads an accessor as f64 components, after checking its type and
    /// every byte range (module doc).
    fn read(&self, acc: &gltf::Accessor, what: &str, comps: usize) -> Result<Values> {
        use gltf::accessor::DataType;
        let i = acc.index();
        let dims = acc.dimensions().multiplicity();
        if dims != comps {
            return Err(self.fail(format!(
                "{what}: accessor {i} is {} ({dims} components), expected {comps}",
                type_name(acc.dimensions())
            )));
        }
        let ty = acc.data_type();
        let csize = ty.size();
        let elem = (csize * comps) as u64;
        let count = acc.count() as u64;
        let normalized = acc.normalized();
        let decode = move |b: &[u8]| -> f64 {
            let v = match ty {
                DataType::I8 => b[0] as i8 as f64,
                DataType::U8 => b[0] as f64,
                DataType::I16 => i16::from_le_bytes([b[0], b[1]]) as f64,
                DataType::U16 => u16::from_le_bytes([b[0], b[1]]) as f64,
                DataType::U32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
                DataType::F32 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            };
            if !normalized {
                return v;
            }
            match ty {
                DataType::I8 => (v / 127.0).max(-1.0),
                DataType::U8 => v / 255.0,
                DataType::I16 => (v / 32767.0).max(-1.0),
                DataType::U16 => v / 65535.0,
                _ => v,
            }
        };
        let total = count.saturating_mul(comps as u64);
        let mut data: Vec<f64>;
        if let Some(view) = acc.view() {
            let bytes = self.view_bytes(&view)?;
            let stride = view.stride().map_or(elem, |s| s as u64);
            if stride < elem {
                return Err(self.fail(format!(
                    "{what}: accessor {i} has elements of {elem} bytes but bufferView {} has a byteStride of {stride}",
                    view.index()
                )));
            }
            let offset = acc.offset() as u64;
            if count > 0 {
                let end = stride
                    .checked_mul(count - 1)
                    .and_then(|x| x.checked_add(offset))
                    .and_then(|x| x.checked_add(elem));
                if end.is_none_or(|e| e > bytes.len() as u64) {
                    return Err(self.fail(format!(
                        "{what}: accessor {i} ({count} elements of {elem} bytes, stride {stride}, \
                         offset {offset}) runs past the end of bufferView {} ({} bytes)",
                        view.index(),
                        bytes.len()
                    )));
                }
            }
            data = Vec::with_capacity(total as usize);
            for k in 0..count {
                let base = (offset + k * stride) as usize;
                for c in 0..comps {
                    let at = base + c * csize;
                    data.push(decode(&bytes[at..at + csize]));
                }
            }
        } else {
            if total.saturating_mul(csize as u64) > self.data_budget {
                return Err(self.fail(format!(
                    "{what}: accessor {i} has no bufferView and {count} elements, more than the file's size justifies"
                )));
            }
            data = vec![0.0; total as usize];
        }
        if let Some(sp) = acc.sparse() {
            let n = sp.count() as u64;
            if n > count {
                return Err(self.fail(format!(
                    "{what}: accessor {i} has {n} sparse values for {count} elements"
                )));
            }
            let idx = sp.indices();
            let isize = match idx.index_type() {
                gltf::accessor::sparse::IndexType::U8 => 1u64,
                gltf::accessor::sparse::IndexType::U16 => 2,
                gltf::accessor::sparse::IndexType::U32 => 4,
            };
            let ibytes = self.view_bytes(&idx.view())?;
            let ioff = idx.offset() as u64;
            let vals = sp.values();
            let vbytes = self.view_bytes(&vals.view())?;
            let voff = vals.offset() as u64;
            if ioff + n * isize > ibytes.len() as u64 || voff + n * elem > vbytes.len() as u64 {
                return Err(self.fail(format!(
                    "{what}: accessor {i}: its sparse indices or values run past their bufferView"
                )));
            }
            for k in 0..n {
                let at = (ioff + k * isize) as usize;
                let j = match isize {
                    1 => ibytes[at] as u64,
                    2 => u16::from_le_bytes([ibytes[at], ibytes[at + 1]]) as u64,
                    _ => le_u32(ibytes, at) as u64,
                };
                if j >= count {
                    return Err(self.fail(format!(
                        "{what}: accessor {i}: sparse index {j} is out of range ({count} elements)"
                    )));
                }
                for c in 0..comps {
                    let at = (voff + k * elem) as usize + c * csize;
                    data[j as usize * comps + c] = decode(&vbytes[at..at + csize]);
                }
            }
        }
        Ok(Values { data, comps })
    }

    fn run(mut self) -> Result<GltfScene> {
        let doc = self.doc;
        let scene = doc.default_scene().or_else(|| doc.scenes().next());
        if doc.scenes().len() > 1 {
            self.warn(format!(
                "the file has {} scenes; scene {} is loaded",
                doc.scenes().len(),
                scene.as_ref().map_or(0, |s| s.index())
            ));
        }
        let roots: Vec<gltf::Node> = match &scene {
            Some(s) => s.nodes().collect(),
            None => {
                // No scene: every node that is nobody's child.
                let mut child = vec![false; doc.nodes().len()];
                for n in doc.nodes() {
                    for c in n.children() {
                        child[c.index()] = true;
                    }
                }
                doc.nodes().filter(|n| !child[n.index()]).collect()
            }
        };
        if doc.nodes().len() == 0 && doc.meshes().len() > 0 {
            // Valid glTF (glTF 2.0 §3.5: a mesh is drawn where a node
            // instantiates it), but a user expects to see the meshes.
            self.warn(format!(
                "the file has {} mesh(es) but no nodes: glTF draws a mesh only where a node \
                 places it, so nothing is drawn (add a node with \"mesh\": 0)",
                doc.meshes().len()
            ));
        }
        if doc.animations().len() > 0 {
            self.warn(format!(
                "{} animation(s) ignored: the rest pose is drawn",
                doc.animations().len()
            ));
        }
        let mut objects = Vec::new();
        let mut cameras: Vec<(String, Camera, bool)> = Vec::new();
        let mut seen = vec![false; doc.nodes().len()];
        let mut stack: Vec<(gltf::Node, Mat4)> = roots
            .into_iter()
            .rev()
            .map(|n| (n, Mat4::IDENTITY))
            .collect();
        while let Some((node, parent)) = stack.pop() {
            let ni = node.index();
            if std::mem::replace(&mut seen[ni], true) {
                return Err(self.fail(format!(
                    "node {ni} is reached twice (a cycle in the node hierarchy, or two parents)"
                )));
            }
            let local = Mat4::from_cols_array_2d(&node.transform().matrix());
            let world = parent * local;
            if !world.is_finite() {
                return Err(self.fail(format!("node {ni} has a non-finite transform")));
            }
            if node.skin().is_some() {
                self.warn_once(
                    "skin",
                    "skins are ignored: meshes are drawn unskinned".into(),
                );
            }
            if let Some(mesh) = node.mesh() {
                let count = mesh.primitives().len();
                for prim in mesh.primitives() {
                    let base = node
                        .name()
                        .or(mesh.name())
                        .map(String::from)
                        .unwrap_or_else(|| format!("node{ni}"));
                    let name = if count > 1 {
                        format!("{base}#{}", prim.index())
                    } else {
                        base
                    };
                    if let Some(o) = self.object(&mesh, &prim, world, name)? {
                        objects.push(o);
                    }
                }
            }
            if let Some(cam) = node.camera() {
                if let Some((name, c, infinite)) = self.camera(&cam, &node, world) {
                    cameras.push((name, c, infinite));
                }
            }
            let children: Vec<_> = node.children().collect();
            for c in children.into_iter().rev() {
                stack.push((c, world));
            }
        }
        let mut out = GltfScene {
            objects,
            cameras: Vec::new(),
            warnings: Vec::new(),
        };
        let bounds = out.bounds();
        out.cameras = cameras
            .into_iter()
            .map(|(name, mut c, infinite)| {
                if infinite {
                    let reach = bounds.map_or(0.0, |(lo, hi)| {
                        let centre = (lo + hi) * 0.5;
                        (centre - c.eye).length() + (hi - lo).length() * 0.5
                    });
                    c.far = (2.0 * reach).max(1000.0 * c.near);
                }
                (name, c)
            })
            .collect();
        out.warnings = self.warnings;
        Ok(out)
    }

    /// A camera placed by its node; `None` (with a warning) when unusable.
    fn camera(
        &mut self,
        cam: &gltf::Camera,
        node: &gltf::Node,
        world: Mat4,
    ) -> Option<(String, Camera, bool)> {
        let name = cam
            .name()
            .or(node.name())
            .map(String::from)
            .unwrap_or_else(|| format!("camera{}", cam.index()));
        let eye = world.transform_point3(Vec3::ZERO);
        let fwd = world.transform_vector3(-Vec3::Z);
        let up = world.transform_vector3(Vec3::Y);
        if !(eye.is_finite()
            && fwd.length() > 1e-12
            && up.length() > 1e-12
            && fwd.cross(up).length() > 1e-12 * fwd.length() * up.length())
        {
            self.warn(format!(
                "camera '{name}': its node's transform is degenerate; skipped"
            ));
            return None;
        }
        let (projection, near, far, infinite) = match cam.projection() {
            gltf::camera::Projection::Perspective(p) => {
                let fov = p.yfov().to_degrees();
                let near = p.znear();
                let far = p.zfar();
                if !(fov > 0.0
                    && fov < 180.0
                    && near > 0.0
                    && near.is_finite()
                    && far.is_none_or(|f| f > near && f.is_finite()))
                {
                    self.warn(format!("camera '{name}': yfov {} rad, znear {near}, zfar {far:?} are not usable; skipped", p.yfov()));
                    return None;
                }
                (
                    Projection::Perspective { fov_y_deg: fov },
                    near,
                    far.unwrap_or(0.0),
                    far.is_none(),
                )
            }
            gltf::camera::Projection::Orthographic(o) => {
                let h = 2.0 * o.ymag().abs();
                let (near, far) = (o.znear(), o.zfar());
                if !(h > 0.0 && h.is_finite() && near >= 0.0 && far > near && far.is_finite()) {
                    self.warn(format!("camera '{name}': ymag {}, znear {near}, zfar {far} are not usable; skipped", o.ymag()));
                    return None;
                }
                (Projection::Orthographic { height: h }, near, far, false)
            }
        };
        Some((
            name,
            Camera {
                eye,
                target: eye + fwd.normalize(),
                up: up.normalize(),
                projection,
                near,
                far,
            },
            infinite,
        ))
    }

    fn object(
        &mut self,
        mesh: &gltf::Mesh,
        prim: &gltf::Primitive,
        world: Mat4,
        name: String,
    ) -> Result<Option<Object>> {
        let mut info = self.material(&prim.material())?;
        let rewind = world.determinant() < 0.0;
        let key = (
            mesh.index(),
            prim.index(),
            info.uv_set,
            info.wants_tangents,
            rewind,
        );
        let m = match self.meshes.get(&key) {
            Some(m) => m.clone(),
            None => {
                let m = self.mesh(mesh, prim, &info, rewind)?.map(Arc::new);
                self.meshes.insert(key, m.clone());
                m
            }
        };
        let Some(m) = m else { return Ok(None) };
        if info.has_maps && m.uvs.is_empty() {
            self.warn(format!(
                "'{name}': material '{}' has textures but the primitive has no TEXCOORD_{}: drawn untextured",
                info.material.name, info.uv_set
            ));
            info.material.diffuse_map = None;
            info.material.specular_map = None;
            info.material.normal_map = None;
        }
        Ok(Some(Object {
            name,
            mesh: m,
            world_from_object: world,
            materials: vec![info.material],
            shading: Shading::Phong,
            cull: info.cull,
            interpolation: Interpolation::Perspective,
        }))
    }

    fn mesh(
        &mut self,
        mesh: &gltf::Mesh,
        prim: &gltf::Primitive,
        info: &MaterialInfo,
        rewind: bool,
    ) -> Result<Option<Mesh>> {
        use gltf::mesh::{Mode, Semantic};
        let what = format!(
            "mesh {}{} primitive {}",
            mesh.index(),
            mesh.name().map(|n| format!(" ('{n}')")).unwrap_or_default(),
            prim.index()
        );
        let mode = prim.mode();
        if !matches!(
            mode,
            Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan
        ) {
            self.warn(format!(
                "{what}: mode {mode:?} is not drawn (only triangles); skipped"
            ));
            return Ok(None);
        }
        if prim.morph_targets().len() > 0 {
            self.warn_once(
                "morph",
                "morph targets are ignored: the base shape is drawn".into(),
            );
        }
        if prim.get(&Semantic::Colors(0)).is_some() {
            self.warn_once("colors", "vertex colours (COLOR_0) are ignored".into());
        }
        let pos = prim
            .get(&Semantic::Positions)
            .ok_or_else(|| self.fail(format!("{what} has no POSITION attribute")))?;
        if pos.data_type() != gltf::accessor::DataType::F32 {
            // glTF 2.0 §3.7.2.1: POSITION is VEC3 float; integer positions
            // are KHR_mesh_quantization's, which Gloss does not read.
            return Err(self.fail(format!(
                "{what}: POSITION accessor {} has component type {} ({}); glTF requires FLOAT \
                 (5126) without the KHR_mesh_quantization extension, which Gloss does not support",
                pos.index(),
                pos.data_type().as_gl_enum(),
                component_name(pos.data_type())
            )));
        }
        let p = self.read(&pos, &format!("{what} POSITION"), 3)?;
        let n = p.count();
        if n > u32::MAX as usize {
            return Err(self.fail(format!("{what}: {n} vertices, more than 2^32")));
        }
        let mut positions = Vec::with_capacity(n);
        for k in 0..n {
            let v = Vec3::from_array(p.get::<3>(k));
            if !v.is_finite() {
                return Err(self.fail(format!(
                    "{what}: POSITION of vertex {k} is not finite ({v})"
                )));
            }
            positions.push(v);
        }
        drop(p);
        let check_len = |name: &str, len: usize| {
            if len != n {
                Err(self.fail(format!("{what}: {len} {name} values for {n} vertices")))
            } else {
                Ok(())
            }
        };
        let mut normals = Vec::new();
        if let Some(acc) = prim.get(&Semantic::Normals) {
            let v = self.read(&acc, &format!("{what} NORMAL"), 3)?;
            check_len("NORMAL", v.count())?;
            for k in 0..n {
                let x = Vec3::from_array(v.get::<3>(k));
                if !x.is_finite() {
                    return Err(
                        self.fail(format!("{what}: NORMAL of vertex {k} is not finite ({x})"))
                    );
                }
                normals.push(x.normalize_or(Vec3::Z));
            }
        }
        let mut uvs = Vec::new();
        if let Some(acc) = prim.get(&Semantic::TexCoords(info.uv_set)) {
            let v = self.read(&acc, &format!("{what} TEXCOORD_{}", info.uv_set), 2)?;
            check_len("TEXCOORD", v.count())?;
            for k in 0..n {
                let [u, t] = v.get::<2>(k);
                if !(u.is_finite() && t.is_finite()) {
                    return Err(self.fail(format!(
                        "{what}: TEXCOORD_{} of vertex {k} is not finite",
                        info.uv_set
                    )));
                }
                uvs.push(Vec2::new(u, 1.0 - t));
            }
        }
        let mut tangents_in = Vec::new();
        if let Some(acc) = prim.get(&Semantic::Tangents) {
            if normals.is_empty() {
                self.warn(format!("{what}: TANGENT without NORMAL is ignored"));
            } else {
                let v = self.read(&acc, &format!("{what} TANGENT"), 4)?;
                check_len("TANGENT", v.count())?;
                for k in 0..n {
                    let x = Vec4::from_array(v.get::<4>(k));
                    if !x.is_finite() {
                        return Err(
                            self.fail(format!("{what}: TANGENT of vertex {k} is not finite"))
                        );
                    }
                    let w = if x.w < 0.0 { -1.0 } else { 1.0 };
                    tangents_in.push(x.truncate().normalize_or(Vec3::X).extend(w));
                }
            }
        }
        let order: Vec<u32> = match prim.indices() {
            Some(acc) => {
                if !matches!(
                    acc.data_type(),
                    gltf::accessor::DataType::U8
                        | gltf::accessor::DataType::U16
                        | gltf::accessor::DataType::U32
                ) {
                    return Err(self.fail(format!(
                        "{what}: indices accessor {} has component type {} (must be UNSIGNED_BYTE, \
                         UNSIGNED_SHORT or UNSIGNED_INT)",
                        acc.index(),
                        component_name(acc.data_type())
                    )));
                }
                let v = self.read(&acc, &format!("{what} indices"), 1)?;
                let mut out = Vec::with_capacity(v.data.len());
                for (k, &i) in v.data.iter().enumerate() {
                    if i >= n as f64 {
                        return Err(self.fail(format!(
                            "{what}: index {i} at position {k} is out of range ({n} vertices)"
                        )));
                    }
                    out.push(i as u32);
                }
                out
            }
            None => (0..n as u32).collect(),
        };
        let triangles: Vec<[u32; 3]> = match mode {
            Mode::Triangles => {
                if order.len() % 3 != 0 {
                    self.warn(format!(
                        "{what}: {} indices is not a multiple of 3; the last {} ignored",
                        order.len(),
                        order.len() % 3
                    ));
                }
                order.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect()
            }
            Mode::TriangleStrip => (0..order.len().saturating_sub(2))
                .map(|i| {
                    if i % 2 == 0 {
                        [order[i], order[i + 1], order[i + 2]]
                    } else {
                        [order[i], order[i + 2], order[i + 1]]
                    }
                })
                .collect(),
            _ => (0..order.len().saturating_sub(2))
                .map(|i| [order[i + 1], order[i + 2], order[0]])
                .collect(),
        };
        let name = mesh
            .name()
            .map(String::from)
            .unwrap_or_else(|| format!("mesh{}", mesh.index()));
        // Many primitives may read the same large accessors: the total is
        // bounded, not only each one.
        self.vertices_read = self.vertices_read.saturating_add(n as u64);
        self.triangles_read = self.triangles_read.saturating_add(triangles.len() as u64);
        if self.vertices_read > MAX_VERTICES
            || self.triangles_read > crate::limits::MAX_TRIANGLES as u64
        {
            return Err(Error::Limit(format!(
                "{}: more than {MAX_VERTICES} vertices or {} triangles in all meshes",
                self.path.display(),
                crate::limits::MAX_TRIANGLES
            )));
        }
        let bad = |e: Error| self.fail(format!("{what}: {e}"));
        let m = Mesh::from_triangles(&name, positions, normals, uvs, triangles).map_err(bad)?;
        let mut parts = m.into_parts();
        parts.tangents = tangents_in;
        let mut m = Mesh::new(parts).map_err(bad)?;
        if m.normals.is_empty() {
            // glTF §3.7.2.1: flat normals.
            m = normals::apply(
                &m,
                NormalOptions {
                    source: NormalSource::Average,
                    crease_deg: Some(0.0),
                },
            );
        }
        if info.wants_tangents && m.tangents.is_empty() {
            if let Some(t) = tangents::mikktspace(&m) {
                m.parts_mut().tangents = t;
            }
        }
        if rewind {
            // Under a mirroring transform: the triangles re-wound, so they
            // are counter-clockwise in world space; the vertex and polygon
            // normals (file or made above, from the file's winding) stay as
            // they are — the normal matrix mirrors them onto the world
            // faces. The tangents' w stays too: the renderer flips the
            // handedness of every object whose transform mirrors (the
            // bitangent w·(n × t) must follow M·∂P/∂v, and (M⁻ᵀn) × (Mt)
            // turns round when det M < 0), so flipping it here as well
            // would undo that.
            for t in &mut m.parts_mut().triangles {
                t.swap(1, 2);
            }
        }
        Ok(Some(m))
    }

    fn material(&mut self, mat: &gltf::Material) -> Result<MaterialInfo> {
        let pbr = mat.pbr_metallic_roughness();
        let [r, g, b, a] = pbr.base_color_factor();
        let base = Vec3::new(r, g, b);
        let metallic = pbr.metallic_factor().clamp(0.0, 1.0);
        let rough = pbr.roughness_factor().clamp(0.0, 1.0);
        let name = mat
            .name()
            .map(String::from)
            .unwrap_or_else(|| match mat.index() {
                Some(i) => format!("material{i}"),
                None => "default".into(),
            });
        let mname = format!("material '{name}'");
        let kd = base * (1.0 - metallic);
        let ks = Vec3::splat(0.04).lerp(base, metallic);
        let strength = mat.emissive_strength().unwrap_or(1.0);
        let emission = Vec3::from_array(mat.emissive_factor()) * strength;
        if !(base.is_finite() && emission.is_finite()) {
            return Err(self.fail(format!("{mname}: a non-finite colour factor")));
        }
        let mut material = Material {
            name: name.clone(),
            ka: kd,
            kd,
            ks,
            shininess: shininess_from_roughness(rough),
            emission,
            model: LightingModel::Blinn,
            alpha: if a.is_finite() {
                a.clamp(0.0, 1.0)
            } else {
                1.0
            },
            alpha_mode: match mat.alpha_mode() {
                gltf::material::AlphaMode::Mask => AlphaMode::Mask {
                    cutoff: mat.alpha_cutoff().unwrap_or(0.5).clamp(0.0, 1.0),
                },
                gltf::material::AlphaMode::Blend => AlphaMode::Blend,
                gltf::material::AlphaMode::Opaque => AlphaMode::Opaque,
            },
            ..Material::default()
        };
        let mut uv_set = None;
        let mut wants_tangents = false;
        if let Some(info) = pbr.base_color_texture() {
            let tt = info
                .texture_transform()
                .map(|t| (t.offset(), t.rotation(), t.scale(), t.tex_coord()));
            if let Some((map, set)) = self.texture_map(
                &info.texture(),
                info.tex_coord(),
                tt,
                ColorSpace::Srgb,
                &mname,
            )? {
                uv_set = Some(set);
                if metallic >= 1.0 {
                    material.specular_map = Some(map.clone());
                }
                material.diffuse_map = Some(map);
            }
        }
        if let Some(nt) = mat.normal_texture() {
            // The normal texture's KHR_texture_transform, from the raw JSON
            // (the crate exposes it only for textureInfo).
            let tt = mat.index().and_then(|i| {
                let t = self
                    .raw
                    .get("materials")?
                    .get(i)?
                    .get("normalTexture")?
                    .get("extensions")?
                    .get("KHR_texture_transform")?;
                Some(raw_transform(t))
            });
            let made = self.texture_map(
                &nt.texture(),
                nt.tex_coord(),
                tt,
                ColorSpace::Linear,
                &mname,
            )?;
            if let Some((map, set)) = made {
                if uv_set.is_some_and(|s| s != set) {
                    self.warn(format!(
                    "{mname}: the normal texture reads TEXCOORD_{set} and the base colour TEXCOORD_{}; the base colour's set is used for both",
                    uv_set.unwrap_or(0)
                ));
                }
                uv_set.get_or_insert(set);
                material.normal_map = Some(NormalMap {
                    map,
                    scale: nt.scale(),
                });
                wants_tangents = true;
            }
        }
        if pbr.metallic_roughness_texture().is_some() {
            self.warn_once(&format!("mr{name}"), format!("{mname}: metallicRoughnessTexture is not used (the factors set ks and shininess)"));
        }
        if mat.occlusion_texture().is_some() {
            self.warn_once(
                &format!("occ{name}"),
                format!("{mname}: occlusionTexture is not used"),
            );
        }
        if mat.emissive_texture().is_some() {
            self.warn_once(&format!("em{name}"), format!("{mname}: emissiveTexture is not used (emission is the factor, under the base colour texture)"));
        }
        let has_maps = material.diffuse_map.is_some() || material.normal_map.is_some();
        Ok(MaterialInfo {
            material,
            cull: if mat.double_sided() {
                Cull::None
            } else {
                Cull::Back
            },
            uv_set: uv_set.unwrap_or(0),
            wants_tangents,
            has_maps,
        })
    }

    /// A texture reference → a [`TextureMap`] in Gloss's space, and the uv
    /// set it reads.
    fn texture_map(
        &mut self,
        tex: &gltf::Texture,
        tex_coord: u32,
        transform: Option<RawTransform>,
        space: ColorSpace,
        what: &str,
    ) -> Result<Option<(TextureMap, u32)>> {
        let image = tex.source().index();
        let Some(texture) = self.image(image, space, what)? else {
            return Ok(None);
        };
        let s = tex.sampler();
        let wrap = |w: gltf::texture::WrappingMode| match w {
            gltf::texture::WrappingMode::ClampToEdge => Wrap::Clamp,
            gltf::texture::WrappingMode::MirroredRepeat => Wrap::Mirror,
            gltf::texture::WrappingMode::Repeat => Wrap::Repeat,
        };
        let sampler = Sampler {
            mag: match s.mag_filter() {
                Some(gltf::texture::MagFilter::Nearest) => MagFilter::Nearest,
                _ => MagFilter::Linear,
            },
            min: match s.min_filter() {
                Some(gltf::texture::MinFilter::Nearest) => MinFilter::Nearest,
                Some(gltf::texture::MinFilter::Linear) => MinFilter::Linear,
                Some(gltf::texture::MinFilter::NearestMipmapNearest) => {
                    MinFilter::NearestMipmapNearest
                }
                Some(gltf::texture::MinFilter::LinearMipmapNearest) => {
                    MinFilter::LinearMipmapNearest
                }
                Some(gltf::texture::MinFilter::NearestMipmapLinear) => {
                    MinFilter::NearestMipmapLinear
                }
                Some(gltf::texture::MinFilter::LinearMipmapLinear) | None => {
                    MinFilter::LinearMipmapLinear
                }
            },
            wrap_u: wrap(s.wrap_s()),
            wrap_v: wrap(s.wrap_t()),
            ..Sampler::default()
        };
        let mut map = TextureMap {
            texture,
            sampler,
            coords: TexCoords::Uv,
            scale: Vec2::ONE,
            offset: Vec2::ZERO,
            rotation: 0.0,
        };
        let mut set = tex_coord;
        if let Some((offset, rotation, scale, tc)) = transform {
            let (scale, offset) = (Vec2::from_array(scale), Vec2::from_array(offset));
            if !(scale.is_finite() && offset.is_finite() && rotation.is_finite()) {
                return Err(self.fail(format!("{what}: a non-finite KHR_texture_transform")));
            }
            let t = TextureTransform {
                offset,
                rotation,
                scale,
            }
            .to_gloss();
            map.scale = t.scale;
            map.offset = t.offset;
            map.rotation = t.rotation;
            if let Some(tc) = tc {
                set = tc;
            }
        }
        Ok(Some((map, set)))
    }

    /// The texture of image `index`: `None` (with a warning) when the image
    /// cannot be had — a missing file, undecodable bytes, over the limits —
    /// as for an MTL map (third-party files are often incomplete); a byte
    /// range outside its buffer is the file's error.
    fn image(
        &mut self,
        index: usize,
        space: ColorSpace,
        what: &str,
    ) -> Result<Option<Arc<Texture>>> {
        if let Some(t) = self.images.get(&(index, space)) {
            return Ok(t.clone());
        }
        let img = self
            .doc
            .images()
            .nth(index)
            .ok_or_else(|| self.fail(format!("{what}: image {index} does not exist")))?;
        let label = format!("{} image {index}", self.path.display());
        let made = match img.source() {
            gltf::image::Source::View { view, .. } => {
                let bytes = self.view_bytes(&view)?;
                decode_image(bytes, &label, space, &self.limits)
            }
            gltf::image::Source::Uri { uri, .. } => match data_uri(uri) {
                Some(Ok(bytes)) => decode_image(&bytes, &label, space, &self.limits),
                Some(Err(m)) => Err(self.fail(format!("image {index}: {m}"))),
                // A refused URI is the file's error; a missing or
                // undecodable image, a warning.
                None => {
                    let file = self.uri_path(uri, &format!("image {index}"))?;
                    image::load_in(self.files, &file, space, &self.limits)
                }
            },
        };
        let tex = match made {
            Ok(t) => Some(Arc::new(t)),
            Err(e) => {
                self.warn(format!("{what}: image {index} is not used: {e}"));
                None
            }
        };
        self.images.insert((index, space), tex.clone());
        Ok(tex)
    }
}

/// A `KHR_texture_transform` object read from raw JSON (defaults as the
/// extension specifies).
fn raw_transform(v: &serde_json::Value) -> RawTransform {
    let pair = |key: &str, d: [f32; 2]| {
        v.get(key)
            .and_then(|a| a.as_array())
            .filter(|a| a.len() == 2)
            .and_then(|a| Some([a[0].as_f64()? as f32, a[1].as_f64()? as f32]))
            .unwrap_or(d)
    };
    let rotation = v.get("rotation").and_then(|r| r.as_f64()).unwrap_or(0.0) as f32;
    let tc = v
        .get("texCoord")
        .and_then(|t| t.as_u64())
        .map(|t| t.min(u32::MAX as u64) as u32);
    (
        pair("offset", [0.0, 0.0]),
        rotation,
        pair("scale", [1.0, 1.0]),
        tc,
    )
}

/// Blinn–Phong exponent for a glTF roughness r: α = r², n = 2/α² − 2,
/// clamped to [1, 4096] (module doc).
pub fn shininess_from_roughness(roughness: f32) -> f32 {
    let a = crate::math::powi(roughness.clamp(0.0, 1.0), 2);
    let n = 2.0 / (a * a) - 2.0;
    if n.is_nan() {
        4096.0
    } else {
        n.clamp(1.0, 4096.0)
    }
}

/// A `KHR_texture_transform` (in glTF's v-down uv space) or the equivalent
/// [`TextureMap`] parameters (in Gloss's v-up space).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TextureTransform {
    /// Added last: glTF's `offset` O, or Gloss's offset (module doc).
    pub offset: Vec2,
    /// θ in radians, glTF's `rotation`; the same θ in both spaces.
    pub rotation: f32,
    /// Multiplies the uv first: glTF's `scale` S, the same in both spaces.
    pub scale: Vec2,
}

impl TextureTransform {
    /// glTF's transform → the Gloss lookup R(θ)·(uv ⊙ S) + offset that reads
    /// the same texel for the converted uv (module doc): same θ and S,
    /// offset = (Oₓ + sin θ·S_y, 1 − O_y − cos θ·S_y).
    pub fn to_gloss(self) -> TextureTransform {
        let (s, c) = crate::math::sin_cos(self.rotation);
        TextureTransform {
            offset: Vec2::new(
                self.offset.x + s * self.scale.y,
                1.0 - self.offset.y - c * self.scale.y,
            ),
            rotation: self.rotation,
            scale: self.scale,
        }
    }
}
