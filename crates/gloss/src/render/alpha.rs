//! Alpha masks (conventions §2, "Alpha masks"): whether a cut-out surface
//! is there at one sample — its material's α times its diffuse map's alpha
//! at that sample, against the cutoff. The frame's raster and the shadow
//! maps ask the same question, so a mask casts the shadow of its cut-out;
//! the blended layers ask for α itself.

use crate::geometry::Mesh;
use crate::model::{AlphaMode, Material, Object};
use crate::raster::{RasterTri, Sample};
use crate::shade::Viewer;
use crate::texturing::{self, PixelPlanes, TriVertices};

use super::prepare::{material_of, tri_vertices};

/// One masked or blended triangle, ready to be asked for its α at samples.
pub(super) struct MaskTest<'a> {
    material: &'a Material,
    tri: TriVertices,
    eye: Viewer,
}

impl<'a> MaskTest<'a> {
    /// The test for triangle `t` of `mesh` drawn as `object` (`eye` in
    /// object space, for two-part mappings), or `None` when its material is
    /// opaque.
    pub(super) fn of(
        object: &'a Object,
        mesh: &Mesh,
        t: usize,
        eye: Viewer,
    ) -> Option<MaskTest<'a>> {
        let material = material_of(object, mesh, t)?;
        if material.alpha_mode == AlphaMode::Opaque {
            return None;
        }
        Some(MaskTest {
            material,
            tri: tri_vertices(mesh, mesh.triangles[t]),
            eye,
        })
    }

    /// Whether the surface is there at sample `at` of pixel (x, y) of
    /// `piece` (one set-up piece of the triangle): α ≥ cutoff, α the
    /// material's times the diffuse map's alpha filtered at the sample with
    /// the sample's own derivatives (a mapping that misses gives 0).
    /// A blended surface keeps every sample (blending reads its α).
    pub(super) fn keeps(&self, piece: &RasterTri, x: i32, y: i32, at: Sample) -> bool {
        match self.material.alpha_mode {
            AlphaMode::Mask { cutoff } => self.alpha(piece, x, y, at) >= cutoff,
            _ => true,
        }
    }

    /// α at that sample: the material's times the diffuse map's alpha.
    pub(super) fn alpha(&self, piece: &RasterTri, x: i32, y: i32, at: Sample) -> f32 {
        let px = PixelPlanes::at(
            piece,
            (x - piece.x0) as f32 + at.px.0,
            (y - piece.y0) as f32 + at.px.1,
        );
        let texel = match &self.material.diffuse_map {
            Some(map) => match texturing::tex_coord(map, &self.tri, &px, self.eye) {
                Some(tc) => map.texture.sample_tc(map.sampler, &tc)[3],
                None => 0.0,
            },
            None => 1.0,
        };
        self.material.alpha * texel
    }
}
