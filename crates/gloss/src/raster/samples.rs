//! Multisample positions (conventions §2, "Multisampling"): the standard
//! sample patterns of Direct3D 11 (`D3D11_STANDARD_MULTISAMPLE_PATTERN`),
//! which Vulkan's standard sample locations repeat, for 1, 2, 4, 8 and 16
//! samples. Offsets are from the pixel centre in 1/16 pixel, x right, y
//! down (the raster's own axes), so each is an exact number of the
//! raster's 1/256-pixel sub-pixel units.

/// The sample counts a frame may use.
pub const COUNTS: [u32; 5] = [1, 2, 4, 8, 16];

const ONE: [(i8, i8); 1] = [(0, 0)];
const TWO: [(i8, i8); 2] = [(4, 4), (-4, -4)];
const FOUR: [(i8, i8); 4] = [(-2, -6), (6, -2), (-6, 2), (2, 6)];
const EIGHT: [(i8, i8); 8] = [
    (1, -3),
    (-1, 3),
    (5, 1),
    (-3, -5),
    (-5, 5),
    (-7, -1),
    (3, 7),
    (7, -7),
];
const SIXTEEN: [(i8, i8); 16] = [
    (1, 1),
    (-1, -3),
    (-3, 2),
    (4, -1),
    (-5, -2),
    (2, 5),
    (5, 3),
    (3, -5),
    (-2, 6),
    (0, -7),
    (-4, -6),
    (-6, 4),
    (-8, 0),
    (7, -4),
    (6, 7),
    (-7, -8),
];

/// The offsets of the `n`-sample pattern (1/16 pixel from the centre);
/// `None` for a count not in [`COUNTS`].
pub fn pattern(n: u32) -> Option<&'static [(i8, i8)]> {
    Some(match n {
        1 => &ONE,
        2 => &TWO,
        4 => &FOUR,
        8 => &EIGHT,
        16 => &SIXTEEN,
        _ => return None,
    })
}

/// One sample position: its offset from the pixel centre in sub-pixel
/// units (1/256 pixel) for the edge functions, and in pixels (exact in
/// f32) for the depth and attribute planes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    pub sub: (i64, i64),
    pub px: (f32, f32),
}

impl Sample {
    /// The pixel centre.
    pub const CENTRE: Sample = Sample {
        sub: (0, 0),
        px: (0.0, 0.0),
    };

    /// The sample at `(x, y)` sixteenths of a pixel from the centre.
    pub fn sixteenths((x, y): (i8, i8)) -> Sample {
        Sample {
            sub: (x as i64 * 16, y as i64 * 16),
            px: (x as f32 / 16.0, y as f32 / 16.0),
        }
    }
}
