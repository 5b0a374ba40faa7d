//! The Utah teapot: Newell's 32 bicubic Bezier patches and their control points.
//!
//! Input: a tessellation `level` (segments per patch side, clamped to 1..=256).
//! Output: a [`Mesh`] in Gloss's frame: y up, the base on y = 0, the body's
//! axis on the y axis, the spout pointing along +x (the handle along −x), and
//! uniformly scaled so that the full height (the lid's knob) is 1.5 units —
//! Newell's data is z up with height 3.15, so every point is mapped
//! `(x, y, z) ↦ (x, z, −y) · 1.5 / 3.15` (a rotation about x, then a scale).
//!
//! Each patch is sampled at (level + 1)² points of its own (uvs = the patch
//! parameters, so the vertices at patch seams are duplicated with the same
//! bits: the Bernstein weights and sums are written symmetrically so that a
//! boundary curve evaluates to identical bits from either patch). Normals are
//! analytic (∂P/∂u × ∂P/∂v); where a derivative vanishes (the collapsed rows at
//! the lid's knob and the centre of the base) the normal is taken a little
//! way inside the patch, never NaN. Each grid cell is one polygon (two
//! triangles); a cell with a collapsed edge is one triangle. Every patch is
//! oriented so that its normals point out of the teapot: the orientation of
//! each patch is decided by ray parity against a coarse tessellation (a ray
//! from the surface along an outward normal crosses the surface an even
//! number of times), because the original data mixes orientations.

use glam::{Vec2, Vec3};

use crate::geometry::{newell_normal, Mesh, MeshParts, Polygon};

/// Newell's 32 patches: 16 zero-based indices into [`VERTICES`] each, row-major
/// (`p[4 * i + j]`, i along the patch's u, j along v).
pub const PATCHES: [[u16; 16]; 32] = [
    [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15],
    [3, 16, 17, 18, 7, 19, 20, 21, 11, 22, 23, 24, 15, 25, 26, 27],
    [
        18, 28, 29, 30, 21, 31, 32, 33, 24, 34, 35, 36, 27, 37, 38, 39,
    ],
    [30, 40, 41, 0, 33, 42, 43, 4, 36, 44, 45, 8, 39, 46, 47, 12],
    [
        12, 13, 14, 15, 48, 49, 50, 51, 52, 53, 54, 55, 56, 57, 58, 59,
    ],
    [
        15, 25, 26, 27, 51, 60, 61, 62, 55, 63, 64, 65, 59, 66, 67, 68,
    ],
    [
        27, 37, 38, 39, 62, 69, 70, 71, 65, 72, 73, 74, 68, 75, 76, 77,
    ],
    [
        39, 46, 47, 12, 71, 78, 79, 48, 74, 80, 81, 52, 77, 82, 83, 56,
    ],
    [
        56, 57, 58, 59, 84, 85, 86, 87, 88, 89, 90, 91, 92, 93, 94, 95,
    ],
    [
        59, 66, 67, 68, 87, 96, 97, 98, 91, 99, 100, 101, 95, 102, 103, 104,
    ],
    [
        68, 75, 76, 77, 98, 105, 106, 107, 101, 108, 109, 110, 104, 111, 112, 113,
    ],
    [
        77, 82, 83, 56, 107, 114, 115, 84, 110, 116, 117, 88, 113, 118, 119, 92,
    ],
    [
        120, 121, 122, 123, 124, 125, 126, 127, 128, 129, 130, 131, 132, 133, 134, 135,
    ],
    [
        123, 136, 137, 120, 127, 138, 139, 124, 131, 140, 141, 128, 135, 142, 143, 132,
    ],
    [
        132, 133, 134, 135, 144, 145, 146, 147, 148, 149, 150, 151, 68, 152, 153, 154,
    ],
    [
        135, 142, 143, 132, 147, 155, 156, 144, 151, 157, 158, 148, 154, 159, 160, 68,
    ],
    [
        161, 162, 163, 164, 165, 166, 167, 168, 169, 170, 171, 172, 173, 174, 175, 176,
    ],
    [
        164, 177, 178, 161, 168, 179, 180, 165, 172, 181, 182, 169, 176, 183, 184, 173,
    ],
    [
        173, 174, 175, 176, 185, 186, 187, 188, 189, 190, 191, 192, 193, 194, 195, 196,
    ],
    [
        176, 183, 184, 173, 188, 197, 198, 185, 192, 199, 200, 189, 196, 201, 202, 193,
    ],
    [
        203, 203, 203, 203, 206, 207, 208, 209, 210, 210, 210, 210, 211, 212, 213, 214,
    ],
    [
        203, 203, 203, 203, 209, 216, 217, 218, 210, 210, 210, 210, 214, 219, 220, 221,
    ],
    [
        203, 203, 203, 203, 218, 223, 224, 225, 210, 210, 210, 210, 221, 226, 227, 228,
    ],
    [
        203, 203, 203, 203, 225, 229, 230, 206, 210, 210, 210, 210, 228, 231, 232, 211,
    ],
    [
        211, 212, 213, 214, 233, 234, 235, 236, 237, 238, 239, 240, 241, 242, 243, 244,
    ],
    [
        214, 219, 220, 221, 236, 245, 246, 247, 240, 248, 249, 250, 244, 251, 252, 253,
    ],
    [
        221, 226, 227, 228, 247, 254, 255, 256, 250, 257, 258, 259, 253, 260, 261, 262,
    ],
    [
        228, 231, 232, 211, 256, 263, 264, 233, 259, 265, 266, 237, 262, 267, 268, 241,
    ],
    [
        269, 269, 269, 269, 278, 279, 280, 281, 274, 275, 276, 277, 270, 271, 272, 273,
    ],
    [
        269, 269, 269, 269, 281, 288, 289, 290, 277, 285, 286, 287, 273, 282, 283, 284,
    ],
    [
        269, 269, 269, 269, 290, 297, 298, 299, 287, 294, 295, 296, 284, 291, 292, 293,
    ],
    [
        269, 269, 269, 269, 299, 304, 305, 278, 296, 302, 303, 274, 293, 300, 301, 270,
    ],
];

/// The 306 control points, z up, in Newell's units (height 3.15).
pub const VERTICES: [[f32; 3]; 306] = [
    [1.4, 0.0, 2.4],
    [1.4, -0.784, 2.4],
    [0.784, -1.4, 2.4],
    [0.0, -1.4, 2.4],
    [1.3375, 0.0, 2.53125],
    [1.3375, -0.749, 2.53125],
    [0.749, -1.3375, 2.53125],
    [0.0, -1.3375, 2.53125],
    [1.4375, 0.0, 2.53125],
    [1.4375, -0.805, 2.53125],
    [0.805, -1.4375, 2.53125],
    [0.0, -1.4375, 2.53125],
    [1.5, 0.0, 2.4],
    [1.5, -0.84, 2.4],
    [0.84, -1.5, 2.4],
    [0.0, -1.5, 2.4],
    [-0.784, -1.4, 2.4],
    [-1.4, -0.784, 2.4],
    [-1.4, 0.0, 2.4],
    [-0.749, -1.3375, 2.53125],
    [-1.3375, -0.749, 2.53125],
    [-1.3375, 0.0, 2.53125],
    [-0.805, -1.4375, 2.53125],
    [-1.4375, -0.805, 2.53125],
    [-1.4375, 0.0, 2.53125],
    [-0.84, -1.5, 2.4],
    [-1.5, -0.84, 2.4],
    [-1.5, 0.0, 2.4],
    [-1.4, 0.784, 2.4],
    [-0.784, 1.4, 2.4],
    [0.0, 1.4, 2.4],
    [-1.3375, 0.749, 2.53125],
    [-0.749, 1.3375, 2.53125],
    [0.0, 1.3375, 2.53125],
    [-1.4375, 0.805, 2.53125],
    [-0.805, 1.4375, 2.53125],
    [0.0, 1.4375, 2.53125],
    [-1.5, 0.84, 2.4],
    [-0.84, 1.5, 2.4],
    [0.0, 1.5, 2.4],
    [0.784, 1.4, 2.4],
    [1.4, 0.784, 2.4],
    [0.749, 1.3375, 2.53125],
    [1.3375, 0.749, 2.53125],
    [0.805, 1.4375, 2.53125],
    [1.4375, 0.805, 2.53125],
    [0.84, 1.5, 2.4],
    [1.5, 0.84, 2.4],
    [1.75, 0.0, 1.875],
    [1.75, -0.98, 1.875],
    [0.98, -1.75, 1.875],
    [0.0, -1.75, 1.875],
    [2.0, 0.0, 1.35],
    [2.0, -1.12, 1.35],
    [1.12, -2.0, 1.35],
    [0.0, -2.0, 1.35],
    [2.0, 0.0, 0.9],
    [2.0, -1.12, 0.9],
    [1.12, -2.0, 0.9],
    [0.0, -2.0, 0.9],
    [-0.98, -1.75, 1.875],
    [-1.75, -0.98, 1.875],
    [-1.75, 0.0, 1.875],
    [-1.12, -2.0, 1.35],
    [-2.0, -1.12, 1.35],
    [-2.0, 0.0, 1.35],
    [-1.12, -2.0, 0.9],
    [-2.0, -1.12, 0.9],
    [-2.0, 0.0, 0.9],
    [-1.75, 0.98, 1.875],
    [-0.98, 1.75, 1.875],
    [0.0, 1.75, 1.875],
    [-2.0, 1.12, 1.35],
    [-1.12, 2.0, 1.35],
    [0.0, 2.0, 1.35],
    [-2.0, 1.12, 0.9],
    [-1.12, 2.0, 0.9],
    [0.0, 2.0, 0.9],
    [0.98, 1.75, 1.875],
    [1.75, 0.98, 1.875],
    [1.12, 2.0, 1.35],
    [2.0, 1.12, 1.35],
    [1.12, 2.0, 0.9],
    [2.0, 1.12, 0.9],
    [2.0, 0.0, 0.45],
    [2.0, -1.12, 0.45],
    [1.12, -2.0, 0.45],
    [0.0, -2.0, 0.45],
    [1.5, 0.0, 0.225],
    [1.5, -0.84, 0.225],
    [0.84, -1.5, 0.225],
    [0.0, -1.5, 0.225],
    [1.5, 0.0, 0.15],
    [1.5, -0.84, 0.15],
    [0.84, -1.5, 0.15],
    [0.0, -1.5, 0.15],
    [-1.12, -2.0, 0.45],
    [-2.0, -1.12, 0.45],
    [-2.0, 0.0, 0.45],
    [-0.84, -1.5, 0.225],
    [-1.5, -0.84, 0.225],
    [-1.5, 0.0, 0.225],
    [-0.84, -1.5, 0.15],
    [-1.5, -0.84, 0.15],
    [-1.5, 0.0, 0.15],
    [-2.0, 1.12, 0.45],
    [-1.12, 2.0, 0.45],
    [0.0, 2.0, 0.45],
    [-1.5, 0.84, 0.225],
    [-0.84, 1.5, 0.225],
    [0.0, 1.5, 0.225],
    [-1.5, 0.84, 0.15],
    [-0.84, 1.5, 0.15],
    [0.0, 1.5, 0.15],
    [1.12, 2.0, 0.45],
    [2.0, 1.12, 0.45],
    [0.84, 1.5, 0.225],
    [1.5, 0.84, 0.225],
    [0.84, 1.5, 0.15],
    [1.5, 0.84, 0.15],
    [-1.6, 0.0, 2.025],
    [-1.6, -0.3, 2.025],
    [-1.5, -0.3, 2.25],
    [-1.5, 0.0, 2.25],
    [-2.3, 0.0, 2.025],
    [-2.3, -0.3, 2.025],
    [-2.5, -0.3, 2.25],
    [-2.5, 0.0, 2.25],
    [-2.7, 0.0, 2.025],
    [-2.7, -0.3, 2.025],
    [-3.0, -0.3, 2.25],
    [-3.0, 0.0, 2.25],
    [-2.7, 0.0, 1.8],
    [-2.7, -0.3, 1.8],
    [-3.0, -0.3, 1.8],
    [-3.0, 0.0, 1.8],
    [-1.5, 0.3, 2.25],
    [-1.6, 0.3, 2.025],
    [-2.5, 0.3, 2.25],
    [-2.3, 0.3, 2.025],
    [-3.0, 0.3, 2.25],
    [-2.7, 0.3, 2.025],
    [-3.0, 0.3, 1.8],
    [-2.7, 0.3, 1.8],
    [-2.7, 0.0, 1.575],
    [-2.7, -0.3, 1.575],
    [-3.0, -0.3, 1.35],
    [-3.0, 0.0, 1.35],
    [-2.5, 0.0, 1.125],
    [-2.5, -0.3, 1.125],
    [-2.65, -0.3, 0.9375],
    [-2.65, 0.0, 0.9375],
    [-2.0, -0.3, 0.9],
    [-1.9, -0.3, 0.6],
    [-1.9, 0.0, 0.6],
    [-3.0, 0.3, 1.35],
    [-2.7, 0.3, 1.575],
    [-2.65, 0.3, 0.9375],
    [-2.5, 0.3, 1.125],
    [-1.9, 0.3, 0.6],
    [-2.0, 0.3, 0.9],
    [1.7, 0.0, 1.425],
    [1.7, -0.66, 1.425],
    [1.7, -0.66, 0.6],
    [1.7, 0.0, 0.6],
    [2.6, 0.0, 1.425],
    [2.6, -0.66, 1.425],
    [3.1, -0.66, 0.825],
    [3.1, 0.0, 0.825],
    [2.3, 0.0, 2.1],
    [2.3, -0.25, 2.1],
    [2.4, -0.25, 2.025],
    [2.4, 0.0, 2.025],
    [2.7, 0.0, 2.4],
    [2.7, -0.25, 2.4],
    [3.3, -0.25, 2.4],
    [3.3, 0.0, 2.4],
    [1.7, 0.66, 0.6],
    [1.7, 0.66, 1.425],
    [3.1, 0.66, 0.825],
    [2.6, 0.66, 1.425],
    [2.4, 0.25, 2.025],
    [2.3, 0.25, 2.1],
    [3.3, 0.25, 2.4],
    [2.7, 0.25, 2.4],
    [2.8, 0.0, 2.475],
    [2.8, -0.25, 2.475],
    [3.525, -0.25, 2.49375],
    [3.525, 0.0, 2.49375],
    [2.9, 0.0, 2.475],
    [2.9, -0.15, 2.475],
    [3.45, -0.15, 2.5125],
    [3.45, 0.0, 2.5125],
    [2.8, 0.0, 2.4],
    [2.8, -0.15, 2.4],
    [3.2, -0.15, 2.4],
    [3.2, 0.0, 2.4],
    [3.525, 0.25, 2.49375],
    [2.8, 0.25, 2.475],
    [3.45, 0.15, 2.5125],
    [2.9, 0.15, 2.475],
    [3.2, 0.15, 2.4],
    [2.8, 0.15, 2.4],
    [0.0, 0.0, 3.15],
    [0.0, -0.002, 3.15],
    [0.002, 0.0, 3.15],
    [0.8, 0.0, 3.15],
    [0.8, -0.45, 3.15],
    [0.45, -0.8, 3.15],
    [0.0, -0.8, 3.15],
    [0.0, 0.0, 2.85],
    [0.2, 0.0, 2.7],
    [0.2, -0.112, 2.7],
    [0.112, -0.2, 2.7],
    [0.0, -0.2, 2.7],
    [-0.002, 0.0, 3.15],
    [-0.45, -0.8, 3.15],
    [-0.8, -0.45, 3.15],
    [-0.8, 0.0, 3.15],
    [-0.112, -0.2, 2.7],
    [-0.2, -0.112, 2.7],
    [-0.2, 0.0, 2.7],
    [0.0, 0.002, 3.15],
    [-0.8, 0.45, 3.15],
    [-0.45, 0.8, 3.15],
    [0.0, 0.8, 3.15],
    [-0.2, 0.112, 2.7],
    [-0.112, 0.2, 2.7],
    [0.0, 0.2, 2.7],
    [0.45, 0.8, 3.15],
    [0.8, 0.45, 3.15],
    [0.112, 0.2, 2.7],
    [0.2, 0.112, 2.7],
    [0.4, 0.0, 2.55],
    [0.4, -0.224, 2.55],
    [0.224, -0.4, 2.55],
    [0.0, -0.4, 2.55],
    [1.3, 0.0, 2.55],
    [1.3, -0.728, 2.55],
    [0.728, -1.3, 2.55],
    [0.0, -1.3, 2.55],
    [1.3, 0.0, 2.4],
    [1.3, -0.728, 2.4],
    [0.728, -1.3, 2.4],
    [0.0, -1.3, 2.4],
    [-0.224, -0.4, 2.55],
    [-0.4, -0.224, 2.55],
    [-0.4, 0.0, 2.55],
    [-0.728, -1.3, 2.55],
    [-1.3, -0.728, 2.55],
    [-1.3, 0.0, 2.55],
    [-0.728, -1.3, 2.4],
    [-1.3, -0.728, 2.4],
    [-1.3, 0.0, 2.4],
    [-0.4, 0.224, 2.55],
    [-0.224, 0.4, 2.55],
    [0.0, 0.4, 2.55],
    [-1.3, 0.728, 2.55],
    [-0.728, 1.3, 2.55],
    [0.0, 1.3, 2.55],
    [-1.3, 0.728, 2.4],
    [-0.728, 1.3, 2.4],
    [0.0, 1.3, 2.4],
    [0.224, 0.4, 2.55],
    [0.4, 0.224, 2.55],
    [0.728, 1.3, 2.55],
    [1.3, 0.728, 2.55],
    [0.728, 1.3, 2.4],
    [1.3, 0.728, 2.4],
    [0.0, 0.0, 0.0],
    [1.5, 0.0, 0.15],
    [1.5, 0.84, 0.15],
    [0.84, 1.5, 0.15],
    [0.0, 1.5, 0.15],
    [1.5, 0.0, 0.075],
    [1.5, 0.84, 0.075],
    [0.84, 1.5, 0.075],
    [0.0, 1.5, 0.075],
    [1.425, 0.0, 0.0],
    [1.425, 0.798, 0.0],
    [0.798, 1.425, 0.0],
    [0.0, 1.425, 0.0],
    [-0.84, 1.5, 0.15],
    [-1.5, 0.84, 0.15],
    [-1.5, 0.0, 0.15],
    [-0.84, 1.5, 0.075],
    [-1.5, 0.84, 0.075],
    [-1.5, 0.0, 0.075],
    [-0.798, 1.425, 0.0],
    [-1.425, 0.798, 0.0],
    [-1.425, 0.0, 0.0],
    [-1.5, -0.84, 0.15],
    [-0.84, -1.5, 0.15],
    [0.0, -1.5, 0.15],
    [-1.5, -0.84, 0.075],
    [-0.84, -1.5, 0.075],
    [0.0, -1.5, 0.075],
    [-1.425, -0.798, 0.0],
    [-0.798, -1.425, 0.0],
    [0.0, -1.425, 0.0],
    [0.84, -1.5, 0.15],
    [1.5, -0.84, 0.15],
    [0.84, -1.5, 0.075],
    [1.5, -0.84, 0.075],
    [0.798, -1.425, 0.0],
    [1.425, -0.798, 0.0],
];

/// Height of Newell's teapot in its own units (the top of the lid's knob).
const NEWELL_HEIGHT: f32 = 3.15;
/// Height of the teapot that [`mesh`] returns.
pub const HEIGHT: f32 = 1.5;
/// Largest accepted `level` (32 · 256² cells ≈ 4 M triangles).
pub const MAX_LEVEL: u32 = 256;

/// The 4 × 4 control points of patch `p`, z up, Newell's units.
fn control_points(p: usize) -> [[Vec3; 4]; 4] {
    let mut cp = [[Vec3::ZERO; 4]; 4];
    for (k, &i) in PATCHES[p].iter().enumerate() {
        let [x, y, z] = VERTICES[i as usize];
        cp[k / 4][k % 4] = Vec3::new(x, y, z);
    }
    cp
}

/// Cubic Bernstein weights and their derivatives at t, with s = 1 − t given
/// separately so that sample k of n and sample n − k get mirrored bits.
fn bernstein(t: f32, s: f32) -> ([f32; 4], [f32; 4]) {
    // B0 = s³, B1 = 3ts², B2 = 3t²s, B3 = t³, written so that swapping (t, s)
    // swaps B0↔B3 and B1↔B2 bit for bit.
    let b = [s * s * s, 3.0 * t * (s * s), 3.0 * s * (t * t), t * t * t];
    // dB/dt: −3s², 3s(s − 2t), 3t(2s − t), 3t².
    let db = [
        -3.0 * (s * s),
        3.0 * s * (s - 2.0 * t),
        3.0 * t * (2.0 * s - t),
        3.0 * (t * t),
    ];
    (b, db)
}

/// Σ w_k P_k summed symmetrically ((w0P0 + w3P3) + (w1P1 + w2P2)), so that a
/// curve gives the same bits whichever end it is evaluated from.
fn combine(w: &[f32; 4], p: &[Vec3; 4]) -> Vec3 {
    (p[0] * w[0] + p[3] * w[3]) + (p[1] * w[1] + p[2] * w[2])
}

/// Point and partial derivatives of a patch for the weights along u and v.
fn eval(
    cp: &[[Vec3; 4]; 4],
    bu: &([f32; 4], [f32; 4]),
    bv: &([f32; 4], [f32; 4]),
) -> (Vec3, Vec3, Vec3) {
    // Reduce each row along v first (value and ∂/∂v), then the rows along u.
    let rows: [Vec3; 4] = std::array::from_fn(|i| combine(&bv.0, &cp[i]));
    let rows_dv: [Vec3; 4] = std::array::from_fn(|i| combine(&bv.1, &cp[i]));
    (
        combine(&bu.0, &rows),
        combine(&bu.1, &rows),
        combine(&bu.0, &rows_dv),
    )
}

/// Unnormalised analytic normal ∂P/∂u × ∂P/∂v at (u, v), stepping a little into
/// the patch where a derivative vanishes (a collapsed row); zero only if the
/// patch is degenerate everywhere near (u, v).
fn patch_normal(cp: &[[Vec3; 4]; 4], u: f32, v: f32) -> Vec3 {
    let mut step = 0.0f32;
    for _ in 0..4 {
        let uu = if u < 0.5 { u + step } else { u - step };
        let vv = if v < 0.5 { v + step } else { v - step };
        let (_, du, dv) = eval(cp, &bernstein(uu, 1.0 - uu), &bernstein(vv, 1.0 - vv));
        let n = du.cross(dv);
        // A cross product tiny against |du||dv| is a vanishing derivative.
        if n.is_finite()
            && n.length_squared() > 1e-12 * du.length_squared() * dv.length_squared()
            && n != Vec3::ZERO
        {
            return n;
        }
        step = if step == 0.0 { 1e-4 } else { step * 10.0 };
    }
    Vec3::ZERO
}

/// Newell's z-up point to Gloss's y-up frame: (x, y, z) ↦ (x, z, −y) (a rotation
/// about x by −90°, determinant +1), then the uniform scale.
fn to_gloss(p: Vec3) -> Vec3 {
    Vec3::new(p.x, p.z, -p.y) * (HEIGHT / NEWELL_HEIGHT)
}

fn rotate_normal(n: Vec3) -> Vec3 {
    Vec3::new(n.x, n.z, -n.y)
}

/// Möller–Trumbore: the ray parameter t of the hit, if any.
fn ray_triangle(o: Vec3, d: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Option<f32> {
    let e1 = b - a;
    let e2 = c - a;
    let p = d.cross(e2);
    let det = e1.dot(p);
    if det.abs() < 1e-12 {
        return None;
    }
    let inv = 1.0 / det;
    let s = o - a;
    let u = s.dot(p) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(e1);
    let v = d.dot(q) * inv;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    let t = e2.dot(q) * inv;
    (t > 0.0).then_some(t)
}

/// For each patch, whether ∂P/∂u × ∂P/∂v points into the teapot (so the patch
/// must be flipped). Decided by ray parity: from three points of the patch,
/// offset along the normal, count crossings of a level-8 tessellation of all
/// patches; an odd count means the normal points inwards. Majority of three.
fn inward_patches() -> [bool; 32] {
    const N: usize = 8;
    let mut tris: Vec<[Vec3; 3]> = Vec::with_capacity(32 * N * N * 2);
    for p in 0..32 {
        let cp = control_points(p);
        let grid: Vec<Vec3> = (0..=N)
            .flat_map(|i| (0..=N).map(move |j| (i, j)))
            .map(|(i, j)| {
                let bu = bernstein(i as f32 / N as f32, (N - i) as f32 / N as f32);
                let bv = bernstein(j as f32 / N as f32, (N - j) as f32 / N as f32);
                eval(&cp, &bu, &bv).0
            })
            .collect();
        for i in 0..N {
            for j in 0..N {
                let at = |a: usize, b: usize| grid[a * (N + 1) + b];
                tris.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
                tris.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
            }
        }
    }
    let mut inward = [false; 32];
    for (p, flag) in inward.iter_mut().enumerate() {
        let cp = control_points(p);
        let mut odd_votes = 0;
        for (u, v) in [(0.5f32, 0.5f32), (0.31, 0.62), (0.67, 0.41)] {
            let (pt, _, _) = eval(&cp, &bernstein(u, 1.0 - u), &bernstein(v, 1.0 - v));
            let d = patch_normal(&cp, u, v).normalize_or_zero();
            // Offset well beyond the chord error of the level-8 facets (< 0.01).
            let o = pt + d * 0.05;
            let hits = tris
                .iter()
                .filter(|t| ray_triangle(o, d, t[0], t[1], t[2]).is_some())
                .count();
            odd_votes += hits % 2;
        }
        *flag = odd_votes >= 2;
    }
    inward
}

/// Tessellates the teapot (see the module doc for the frame and the rules).
pub fn mesh(level: u32) -> Mesh {
    let n = level.clamp(1, MAX_LEVEL) as usize;
    let inward = inward_patches();
    let side = n + 1;
    let mut positions = Vec::with_capacity(32 * side * side);
    let mut normals = Vec::with_capacity(32 * side * side);
    let mut uvs = Vec::with_capacity(32 * side * side);
    let mut triangles = Vec::with_capacity(32 * n * n * 2);
    let mut triangle_polygon = Vec::with_capacity(32 * n * n * 2);
    let mut polygons = Vec::with_capacity(32 * n * n);
    // Samples on a collapsed row (the lid's knob top, the base centre).
    let mut pole: Vec<bool> = Vec::with_capacity(32 * side * side);
    let basis: Vec<_> = (0..=n)
        .map(|k| bernstein(k as f32 / n as f32, (n - k) as f32 / n as f32))
        .collect();

    for (p, &flip) in inward.iter().enumerate() {
        let cp = control_points(p);
        let base = positions.len();
        // A boundary row/column whose four control points coincide is a point:
        // snap its samples to that point exactly so the collapsed cells are seen.
        let collapsed_row = |r: usize| cp[r].iter().all(|q| *q == cp[r][0]);
        let collapsed_col = |c: usize| (0..4).all(|r| cp[r][c] == cp[0][c]);
        for i in 0..=n {
            for j in 0..=n {
                let (mut pt, _, _) = eval(&cp, &basis[i], &basis[j]);
                let on_pole = (i == 0 && collapsed_row(0))
                    || (i == n && collapsed_row(3))
                    || (j == 0 && collapsed_col(0))
                    || (j == n && collapsed_col(3));
                if i == 0 && collapsed_row(0) {
                    pt = cp[0][0];
                } else if i == n && collapsed_row(3) {
                    pt = cp[3][0];
                } else if j == 0 && collapsed_col(0) {
                    pt = cp[0][0];
                } else if j == n && collapsed_col(3) {
                    pt = cp[0][3];
                }
                pole.push(on_pole);
                let (u, v) = (i as f32 / n as f32, j as f32 / n as f32);
                let nrm = patch_normal(&cp, u, v);
                let nrm = if flip { -nrm } else { nrm };
                positions.push(to_gloss(pt));
                normals.push(rotate_normal(nrm).normalize_or_zero());
                uvs.push(Vec2::new(u, v));
            }
        }
        for i in 0..n {
            for j in 0..n {
                let idx = |a: usize, b: usize| (base + a * side + b) as u32;
                // Corners in the order that runs counter-clockwise about ∂u × ∂v.
                let mut quad = [idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1)];
                if flip {
                    quad.reverse();
                }
                // Drop corners that repeat the previous one (a collapsed edge).
                let mut ring: Vec<u32> = Vec::with_capacity(4);
                for k in 0..4 {
                    let cur = quad[k];
                    let next = quad[(k + 1) % 4];
                    if positions[cur as usize] != positions[next as usize] {
                        ring.push(cur);
                    }
                }
                if ring.len() < 3 {
                    continue;
                }
                let pts: Vec<Vec3> = ring.iter().map(|&k| positions[k as usize]).collect();
                let poly = polygons.len() as u32;
                polygons.push(Polygon {
                    normal: newell_normal(&pts),
                    centroid: pts.iter().copied().sum::<Vec3>() / pts.len() as f32,
                });
                for k in 1..ring.len() - 1 {
                    triangles.push([ring[0], ring[k], ring[k + 1]]);
                    triangle_polygon.push(poly);
                }
            }
        }
    }
    // At a collapsed point every patch meeting there stepped into itself for
    // its normal, so the copies disagree (a star on the knob). The surface has
    // one normal there: the normalised sum of the copies' normals.
    let mut sums: std::collections::HashMap<[u32; 3], Vec3> = std::collections::HashMap::new();
    for (k, _) in pole.iter().enumerate().filter(|(_, &on)| on) {
        let key = positions[k].to_array().map(|c: f32| (c + 0.0).to_bits());
        *sums.entry(key).or_insert(Vec3::ZERO) += normals[k];
    }
    for (k, _) in pole.iter().enumerate().filter(|(_, &on)| on) {
        let key = positions[k].to_array().map(|c: f32| (c + 0.0).to_bits());
        if let Some(sum) = sums.get(&key) {
            normals[k] = sum.normalize_or(normals[k]);
        }
    }
    // A normal that vanished everywhere near its sample takes the normal of a
    // polygon of the vertex's patch; none does for this data, but never NaN.
    for (k, nrm) in normals.iter_mut().enumerate() {
        if *nrm == Vec3::ZERO {
            let patch = k / (side * side);
            *nrm = polygons
                .get(patch * n * n)
                .map(|q| q.normal)
                .filter(|q| *q != Vec3::ZERO)
                .unwrap_or(Vec3::Y);
        }
    }
    let t = triangles.len();
    Mesh::from_parts_unchecked(MeshParts {
        name: "teapot".into(),
        positions,
        normals,
        uvs,
        tangents: Vec::new(),
        triangles,
        triangle_polygon,
        polygons,
        triangle_material: vec![0; t],
        materials: Vec::new(),
    })
}
