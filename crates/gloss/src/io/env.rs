//! Environment maps from files: the six faces of a cube map found beside a
//! prefix (conventions §10). The maps themselves, and their lookups, are
//! [`crate::texture::env`].

use std::path::{Path, PathBuf};

use crate::color::ColorSpace;
use crate::error::{Error, Result};
use crate::io::image;
use crate::io::resolve::{Disk, Resolver};
use crate::limits::Limits;
use crate::texture::env::{CubeMap, FACE_SCHEMES};
use crate::texture::Texture;

/// Finds the six face images beside `prefix` — a folder (`sky/` with
/// `px.png`, `posx.jpg`, `+x.hdr` or `right.jpg` …) or a file-name prefix
/// (`sky_` for `sky_px.png` …), named by one of
/// [`FACE_SCHEMES`](crate::image::FACE_SCHEMES) — and
/// loads them as colour textures in `space`.
pub fn load_cube_faces(prefix: &Path, space: ColorSpace, limits: &Limits) -> Result<CubeMap> {
    load_cube_faces_in(&Disk, prefix, space, limits)
}

/// [`load_cube_faces`] through `files`.
pub fn load_cube_faces_in(
    files: &dyn Resolver,
    prefix: &Path,
    space: ColorSpace,
    limits: &Limits,
) -> Result<CubeMap> {
    let paths = find_faces(files, prefix)?;
    load_cube_files_in(files, &paths, prefix, space, limits)
}

/// Six named face files (+x, −x, +y, −y, +z, −z) as a cube map; a face
/// size mismatch is reported at `name` (the folder, prefix or scene key).
pub fn load_cube_files_in(
    files: &dyn Resolver,
    paths: &[PathBuf; 6],
    name: &Path,
    space: ColorSpace,
    limits: &Limits,
) -> Result<CubeMap> {
    let faces: Vec<Texture> = paths
        .iter()
        .map(|p| image::load_in(files, p, space, limits))
        .collect::<Result<_>>()?;
    let faces: [Texture; 6] = faces.try_into().expect("six faces");
    CubeMap::new(faces).map_err(|e| Error::Image {
        path: name.to_path_buf(),
        message: e.to_string(),
    })
}

/// The six face files for [`load_cube_faces`]: the first scheme of
/// [`FACE_SCHEMES`] whose six names are all there (the first file in name
/// order where one name has several extensions).
fn find_faces(files: &dyn Resolver, prefix: &Path) -> Result<[PathBuf; 6]> {
    let (dir, stem) = if files.is_dir(prefix) {
        (prefix.to_path_buf(), String::new())
    } else {
        let dir = prefix
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."))
            .to_path_buf();
        let stem = prefix
            .file_name()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        (dir, stem)
    };
    let stem = stem.to_lowercase();
    let mut entries: Vec<PathBuf> = files.list(&dir)?;
    entries.sort();
    // What each file stands for after the prefix: "px", "right", …
    let face_of = |p: &PathBuf| -> Option<String> {
        let s = p.file_stem()?.to_string_lossy().to_lowercase();
        s.strip_prefix(&stem).map(str::to_string)
    };
    let find = |name: &str| entries.iter().find(|p| face_of(p).as_deref() == Some(name));
    let mut best: (usize, &[&str; 6]) = (0, &FACE_SCHEMES[0]);
    for scheme in &FACE_SCHEMES {
        let found: Vec<&PathBuf> = scheme.iter().filter_map(|n| find(n)).collect();
        if found.len() == 6 {
            let out: Vec<PathBuf> = found.into_iter().cloned().collect();
            return Ok(out.try_into().expect("six faces"));
        }
        if found.len() > best.0 {
            best = (found.len(), scheme);
        }
    }
    let listed: Vec<String> = entries
        .iter()
        .filter(|p| face_of(p).is_some())
        .take(12)
        .map(|p| {
            p.file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default()
        })
        .collect();
    let (found, scheme) = best;
    let what = if found > 0 {
        let missing: Vec<&str> = scheme
            .iter()
            .copied()
            .filter(|n| find(n).is_none())
            .collect();
        format!(
            "the faces named {} are incomplete: no {}",
            scheme.join(" "),
            missing.join(", ")
        )
    } else {
        "no cube face 'px' (nor any other scheme's) found".to_string()
    };
    let schemes: Vec<String> = FACE_SCHEMES.iter().map(|s| s.join(" ")).collect();
    Err(Error::Image {
        path: prefix.to_path_buf(),
        message: format!(
            "{what} (looked in {} for {} + a face name with an image extension, any case; schemes tried: {}; files there: {})",
            if dir.as_os_str().is_empty() { ".".into() } else { dir.display().to_string() },
            if stem.is_empty() { "<nothing>" } else { &stem },
            schemes.join(" | "),
            if listed.is_empty() {
                "none".to_string()
            } else {
                listed.join(", ")
            }
        ),
    })
}
