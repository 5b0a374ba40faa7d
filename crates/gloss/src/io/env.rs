//! Environment maps from files: the six faces of a cube map found beside a
//! prefix (conventions §10). The maps themselves, and their lookups, are
//! [`crate::texture::env`].

use std::path::{Path, PathBuf};

use crate::color::ColorSpace;
use crate::error::{Error, Result};
use crate::io::image;
use crate::io::resolve::{Disk, Resolver};
use crate::limits::Limits;
use crate::texture::env::{CubeMap, FACE_NAMES};
use crate::texture::Texture;

/// Finds the six face images beside `prefix` — a folder (`sky/` with
/// `px.png`, `posx.jpg` or `+x.hdr` …) or a file-name prefix (`sky_`
/// for `sky_px.png` …) — and loads them as colour textures in `space`.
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
    let faces: Vec<Texture> = paths
        .iter()
        .map(|p| image::load_in(files, p, space, limits))
        .collect::<Result<_>>()?;
    let faces: [Texture; 6] = faces.try_into().expect("six faces");
    CubeMap::new(faces).map_err(|e| Error::Image {
        path: prefix.to_path_buf(),
        message: e.to_string(),
    })
}

/// The six face files for [`load_cube_faces`].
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
    let entries: Vec<PathBuf> = files.list(&dir)?;
    let mut out: Vec<PathBuf> = Vec::with_capacity(6);
    for names in FACE_NAMES {
        let mut found: Vec<&PathBuf> = entries
            .iter()
            .filter(|p| {
                let Some(s) = p.file_stem().map(|s| s.to_string_lossy().to_lowercase()) else {
                    return false;
                };
                let Some(rest) = s.strip_prefix(&stem.to_lowercase()) else {
                    return false;
                };
                names.contains(&rest)
            })
            .collect();
        found.sort();
        match found.first() {
            Some(p) => out.push((*p).clone()),
            None => {
                return Err(Error::Image {
                    path: prefix.to_path_buf(),
                    message: format!(
                        "no cube face '{}' found (looked in {} for {} + one of {} with an image extension)",
                        names[0],
                        dir.display(),
                        if stem.is_empty() { "<nothing>" } else { &stem },
                        names.join(", ")
                    ),
                })
            }
        }
    }
    Ok(out.try_into().expect("six faces"))
}
