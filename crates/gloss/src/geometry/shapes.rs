//! Built-in shapes by name: the Utah teapot and the usual primitives.
//! Every shape is centred on the origin, counter-clockwise seen from outside,
//! with smooth normals and uvs where the shape has a natural parameterisation.

use crate::geometry::Mesh;

/// A built-in shape with its parameters.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// The Utah teapot from its 32 bicubic Bezier patches, `level` segments per patch side.
    Teapot { level: u32 },
    UvSphere { radius: f32, segments: u32, rings: u32 },
    Icosphere { radius: f32, subdivisions: u32 },
    /// Axis-aligned cube with edge `size`, 6 quads (one polygon per face).
    Cube { size: f32 },
    /// Axis y, from −height/2 to +height/2.
    Cylinder { radius: f32, height: f32, segments: u32, capped: bool },
    /// Axis y, apex at +height/2.
    Cone { radius: f32, height: f32, segments: u32, capped: bool },
    /// Around the y axis.
    Torus { major: f32, minor: f32, segments_major: u32, segments_minor: u32 },
    /// In the xz plane, normal +y, `size` × `size`, `subdivisions` quads per side.
    Plane { size: f32, subdivisions: u32 },
}

impl Shape {
    /// Tessellates the shape.
    pub fn mesh(&self) -> Mesh {
        todo!("helper A")
    }
}
