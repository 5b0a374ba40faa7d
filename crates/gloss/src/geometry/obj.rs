//! Wavefront OBJ + MTL loading.

use std::path::Path;

use crate::error::Result;
use crate::geometry::Mesh;

/// A loaded OBJ file: every object and group merged into one mesh whose
/// `triangle_material` slots index `mesh.materials`, plus warnings about
/// problems that did not stop the load (a missing MTL, a missing texture).
#[derive(Clone, Debug)]
pub struct ObjFile {
    pub mesh: Mesh,
    pub warnings: Vec<String>,
}

/// Loads an OBJ file and its MTL libraries.
pub fn load(path: &Path) -> Result<ObjFile> {
    let _ = path;
    todo!("helper A")
}
