//! Procedural textures, named and parameterised.
//!
//! Contract:
//! - Input: a [`Procedural`] (a closed set of patterns, each with documented
//!   defaults from [`Procedural::from_name`]) and a point of texture space
//!   (u right, v up, conventions §6), or a 3D point for the solid textures.
//! - Output: linear RGBA in [0, 1] with alpha 1 ([`Procedural::eval`]; only
//!   the sky's sun may be brighter, up to [`MAX_SUN_COLOR`]), or a
//!   W×H row-major image whose texel (i, j), j = 0 the top row, is `eval` at
//!   the texel centre u = (i + 0.5)/W, v = 1 − (j + 0.5)/H
//!   ([`Procedural::render`]); the two agree bit for bit.
//! - Invariants: evaluation is pure and deterministic (seeded integer hashing
//!   and a seeded permutation, no global RNG), never panics, and returns
//!   finite values in that range even for parameters that
//!   [`Procedural::validate`] would refuse. Every pattern but the sky (a
//!   latitude–longitude image, periodic in u only) is periodic with
//!   period 1 in u and v (the noise lattices wrap), so REPEAT wrapping shows
//!   no seam — except wood, whose rings are mirrored about u = 0 as a trunk's
//!   are about its axis: its edges u = 0 and u = 1 still meet exactly when
//!   `rings` is an integer, so [0, 1] repeats without a seam.
//! - Why: the lecture's labs texture objects with wood and with "a white
//!   image with noise added" (its bump map); checker and UV grid make the
//!   orientation of a mapping visible; a generated texture needs no file,
//!   and the sky is an environment that needs none either.

use glam::Vec3;

use crate::error::{Error, Result};

/// A procedural texture: a closed set of patterns (an enum, matched).
/// Colours are linear RGB in [0, 1] (the sky's sun may be brighter). Defaults are those of
/// [`Procedural::from_name`]; [`Procedural::validate`] gives the ranges.
///
/// ```
/// use gloss::procedural::{Param, Procedural};
/// use gloss::Sampler;
/// use glam::Vec2;
///
/// // A 2 × 2 checker, black and white: square (0, 0) at the bottom-left is `color_a`.
/// let checker = Procedural::with_params(
///     "checker",
///     &[
///         ("squares_u", Param::Number(2.0)),
///         ("squares_v", Param::Number(2.0)),
///         ("color_a", Param::Color([0.0; 3])),
///         ("color_b", Param::Color([1.0; 3])),
///     ],
/// )?;
/// assert_eq!(checker.eval(0.25, 0.25), [0.0, 0.0, 0.0, 1.0]);
/// assert_eq!(checker.eval(0.75, 0.25), [1.0, 1.0, 1.0, 1.0]);
///
/// // As a texture with its mip chain; texel centres read back exactly.
/// let tex = checker.to_texture(4, 4)?;
/// assert_eq!(tex.sample(Sampler::default(), Vec2::new(0.125, 0.125), 0.0)[0], 0.0);
/// assert!(Procedural::from_name("chequer").is_err()); // suggests "checker"
/// # Ok::<(), gloss::Error>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Procedural {
    /// `squares_u` × `squares_v` squares; the square (i, j), counted from the
    /// bottom-left (u = 0, v = 0), has `color_a` when i + j is even.
    /// Defaults: 8 × 8, a = 0.9 grey, b = 0.1 grey.
    Checker {
        /// Squares across u.
        squares_u: u32,
        /// Squares up v.
        squares_v: u32,
        /// The colour of the squares with i + j even, (0, 0) among them.
        color_a: [f32; 3],
        /// The colour of the others.
        color_b: [f32; 3],
    },
    /// A UV test grid of `cells` × `cells` cells (2..=256), each its own
    /// colour: the hue follows the column (left to right), the brightness the
    /// row (dark at the bottom, light at the top), so a flipped u or v is
    /// obvious. Cell borders are drawn `line_width` (a fraction of a cell,
    /// centred on the border) wide in `line_color`.
    /// Defaults: 8 cells, line width 0.06, line colour 0.01 grey.
    UvGrid {
        /// Cells per side, 2..=256.
        cells: u32,
        /// Border width, as a fraction of a cell, in [0, 1].
        line_width: f32,
        /// The borders' colour.
        line_color: [f32; 3],
    },
    /// Wood: rings around the solid y axis, r = √(x² + z²) (in the plane
    /// z = 0 that is r = u: the grain of a plank, running along v), displaced
    /// by `turbulence` × a Perlin sum of `octaves` octaves at `scale` cells
    /// across u (a quarter as many along v: the grain is stretched).
    /// Defaults: 8 rings, turbulence 1, scale 4, 4 octaves, seed 1,
    /// light = sRGB (222, 184, 135), dark = sRGB (120, 72, 36) in linear.
    Wood {
        /// Rings per unit of distance from the axis (an integer repeats without a seam).
        rings: f32,
        /// How far the noise displaces the rings, in rings.
        turbulence: f32,
        /// Noise lattice cells per unit along x and z (a quarter as many along y).
        scale: u32,
        /// Noise octaves, each twice the frequency and half the amplitude.
        octaves: u32,
        /// Seed of the noise's permutation.
        seed: u32,
        /// The early wood, at the start of each ring.
        light: [f32; 3],
        /// The late wood, in the middle of each ring.
        dark: [f32; 3],
    },
    /// Marble (Perlin 1985): veins where sin(2π(veins·x + turbulence·T(p)))
    /// crosses zero, T the sum over octaves of |noise|/2^o.
    /// Defaults: 3 veins, turbulence 1.5, scale 4, 5 octaves, seed 1,
    /// base = sRGB (235, 233, 228), vein = sRGB (70, 72, 80) in linear.
    Marble {
        /// Periods of the sine per unit along x (u).
        veins: u32,
        /// How far T bends the veins, in periods of the sine.
        turbulence: f32,
        /// Noise lattice cells per unit.
        scale: u32,
        /// Octaves of T.
        octaves: u32,
        /// Seed of the noise's permutation.
        seed: u32,
        /// The stone between the veins.
        base: [f32; 3],
        /// The veins.
        vein_color: [f32; 3],
    },
    /// Bricks in `rows` courses (counted from v = 0) of `bricks_per_row`
    /// bricks; odd courses are shifted by `offset` of a brick (0.5: running
    /// bond). Joints are `mortar` wide, as a fraction of a course's height,
    /// in both directions, centred on the joint lines.
    /// Defaults: 8 rows, 4 bricks per row, mortar 0.12, offset 0.5,
    /// brick = sRGB (155, 62, 42), mortar = sRGB (200, 198, 190) in linear.
    Bricks {
        /// Courses up v.
        rows: u32,
        /// Bricks per course across u.
        bricks_per_row: u32,
        /// Joint width, as a fraction of a course's height, in [0, 1].
        mortar: f32,
        /// Shift of the odd courses, as a fraction of a brick, in [0, 1].
        offset: f32,
        /// The bricks.
        brick_color: [f32; 3],
        /// The joints.
        mortar_color: [f32; 3],
    },
    /// Value noise: random values on a periodic lattice of `scale` cells per
    /// unit, quintic interpolation, `octaves` octaves (each twice the
    /// frequency and half the amplitude), normalised to [0, 1]. Grey.
    /// Defaults: scale 8, 4 octaves, seed 1.
    ValueNoise {
        /// Lattice cells per unit of the first octave.
        scale: u32,
        /// Octaves, 1..=12.
        octaves: u32,
        /// Seed of the lattice values (octave o uses seed + o).
        seed: u32,
    },
    /// Improved Perlin gradient noise (Perlin 2002) with a seeded permutation
    /// on a periodic lattice of `scale` cells per unit; the octave sum is
    /// normalised by the sum of the amplitudes and mapped n ↦ 0.5 + 0.5·n.
    /// It is 0.5 at the lattice points. Grey. Defaults: scale 8, 4 octaves, seed 1.
    Perlin {
        /// Lattice cells per unit of the first octave.
        scale: u32,
        /// Octaves, 1..=12.
        octaves: u32,
        /// Seed of the permutation.
        seed: u32,
    },
    /// The lecture's bump map: "a white bitmap … then the Add Noise filter".
    /// A `resolution` × `resolution` grid of texels (the lecture's is 300),
    /// each 1 + `noise_amount`·n with n uniform in [−1, 1], clipped to [0, 1]
    /// as an editor clips; monochrome, linear (a height map, conventions §3).
    /// Mean 1 − amount/4, so most of it is white. Defaults: amount 0.3, 300, seed 1.
    LectureBump {
        /// The noise's amplitude a, in [0, 1].
        noise_amount: f32,
        /// Texels per side of the noise grid.
        resolution: u32,
        /// Seed of the noise.
        seed: u32,
    },
    /// A clear sky as a latitude–longitude image, for a sphere environment
    /// (conventions §10): u is the azimuth φ = 360°·(u − ½), measured from +z
    /// (u = ½, the image's middle) towards +x (u = ¾); v is the elevation
    /// θ = 180°·(v − ½), so the middle row is the horizon, the top row the
    /// zenith (+y) and the bottom row the nadir. With s = sin θ:
    /// above the horizon (θ ≥ 0) the sky mix(`horizon`, `zenith`, 1 − (1 − s)³)
    /// (a pale band at the horizon that turns to the zenith's blue within
    /// some 30°); below it the ground, `ground`·(1 − 0.4·|s|) (darker
    /// towards the nadir). The sun is a disk of angular radius `sun_size`
    /// degrees around the direction (cos E sin A, sin E, cos E cos A),
    /// A = `sun_azimuth`, E = `sun_elevation`: inside it the colour is
    /// `sun_color` (linear, may exceed 1: a bright highlight in mirrors);
    /// outside it, at an angle γ from the sun's centre, a glow
    /// 0.1·`sun_color`·(1 − x)³ with x = (γ − r)/(4r + 5°), r = `sun_size`,
    /// is added to the sky. The ground hides the sun: disk and glow are drawn
    /// above the horizon only. `sun_size = 0` is a sky without a sun.
    /// Periodic in u; v runs once from the nadir to the zenith (not a tile).
    /// Defaults: zenith = sRGB (60, 115, 200), horizon = sRGB (200, 222, 240),
    /// ground = sRGB (92, 84, 72) in linear, sun colour (20, 18, 15),
    /// azimuth 30°, elevation 35°, size 1.5°.
    Sky {
        /// The colour straight up.
        zenith: [f32; 3],
        /// The colour along the horizon (the sky's side).
        horizon: [f32; 3],
        /// The ground's colour at the horizon (0.6 of it at the nadir).
        ground: [f32; 3],
        /// The sun's disk, linear RGB, each channel in [0, 10000].
        sun_color: [f32; 3],
        /// Degrees from +z towards +x (90: +x, 180: −z), in [−360, 360].
        sun_azimuth: f32,
        /// Degrees above the horizon, in [−90, 90] (below 0 the sun is hidden).
        sun_elevation: f32,
        /// The disk's angular radius in degrees, in [0, 45] (0: no sun).
        sun_size: f32,
    },
}

/// A value for [`Procedural::set`]: a number (counts, seeds and reals) or a
/// linear RGB colour.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Param {
    /// A count, a seed or a real number.
    Number(f64),
    /// A linear RGB colour.
    Color([f32; 3]),
}

/// As a scene file writes it: `2.5`, `[0.8, 0.2, 0.1]`.
impl std::fmt::Display for Param {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Param::Number(n) => write!(f, "{n}"),
            Param::Color([r, g, b]) => write!(f, "[{r}, {g}, {b}]"),
        }
    }
}

/// The names [`Procedural::from_name`] accepts, in the order of the enum.
pub const NAMES: [&str; 9] = [
    "checker",
    "uv_grid",
    "wood",
    "marble",
    "bricks",
    "value_noise",
    "perlin",
    "lecture_bump",
    "sky",
];

/// The brightest channel of the sky's `sun_color` (linear).
pub const MAX_SUN_COLOR: f32 = 10_000.0;

/// Largest width or height [`Procedural::render`] accepts.
pub const MAX_SIDE: u32 = crate::limits::MAX_PROCEDURAL_SIDE;
/// Largest texel count [`Procedural::render`] accepts: 2^26 texels, 1 GiB of RGBA f32.
pub const MAX_TEXELS: u64 = 1 << 26;

/// Lattice sizes are bounded so that u·the finest lattice cell still spans 2^8 steps of
/// an f32 u near 1: scale·2^(octaves−1) ≤ 2^16.
const MAX_SCALE: u32 = 4096;
const MAX_OCTAVES: u32 = 12;
const MAX_FREQUENCY: u64 = 1 << 16;

/// sRGB 8-bit → linear, for readable colour defaults.
fn srgb8(c: [u8; 3]) -> [f32; 3] {
    c.map(|x| {
        let s = x as f32 / 255.0;
        if s <= 0.04045 {
            s / 12.92
        } else {
            crate::math::powf((s + 0.055) / 1.055, 2.4)
        }
    })
}

impl Procedural {
    /// The pattern called `name`, with its defaults. Case, `-` and spaces are
    /// forgiven (`"UV-grid"` is `uv_grid`). An unknown name is an
    /// [`Error::Invalid`] that lists the valid names and suggests the nearest.
    pub fn from_name(name: &str) -> Result<Procedural> {
        let key: String = name
            .trim()
            .chars()
            .map(|c| match c {
                '-' | ' ' => '_',
                c => c.to_ascii_lowercase(),
            })
            .collect();
        Ok(match key.as_str() {
            "checker" => Procedural::Checker {
                squares_u: 8,
                squares_v: 8,
                color_a: [0.9; 3],
                color_b: [0.1; 3],
            },
            "uv_grid" => Procedural::UvGrid {
                cells: 8,
                line_width: 0.06,
                line_color: [0.01; 3],
            },
            "wood" => Procedural::Wood {
                rings: 8.0,
                turbulence: 1.0,
                scale: 4,
                octaves: 4,
                seed: 1,
                light: srgb8([222, 184, 135]),
                dark: srgb8([120, 72, 36]),
            },
            "marble" => Procedural::Marble {
                veins: 3,
                turbulence: 1.5,
                scale: 4,
                octaves: 5,
                seed: 1,
                base: srgb8([235, 233, 228]),
                vein_color: srgb8([70, 72, 80]),
            },
            "bricks" => Procedural::Bricks {
                rows: 8,
                bricks_per_row: 4,
                mortar: 0.12,
                offset: 0.5,
                brick_color: srgb8([155, 62, 42]),
                mortar_color: srgb8([200, 198, 190]),
            },
            "value_noise" => Procedural::ValueNoise {
                scale: 8,
                octaves: 4,
                seed: 1,
            },
            "perlin" => Procedural::Perlin {
                scale: 8,
                octaves: 4,
                seed: 1,
            },
            "lecture_bump" => Procedural::LectureBump {
                noise_amount: 0.3,
                resolution: 300,
                seed: 1,
            },
            "sky" => Procedural::Sky {
                zenith: srgb8([60, 115, 200]),
                horizon: srgb8([200, 222, 240]),
                ground: srgb8([92, 84, 72]),
                sun_color: [20.0, 18.0, 15.0],
                sun_azimuth: 30.0,
                sun_elevation: 35.0,
                sun_size: 1.5,
            },
            _ => {
                let hint = crate::error::did_you_mean(&key, &NAMES);
                return Err(Error::Invalid {
                    what: "procedural texture",
                    message: format!(
                        "unknown name \"{name}\"{hint} (valid names: {})",
                        NAMES.join(", ")
                    ),
                });
            }
        })
    }

    /// The pattern called `name` with its defaults, then each (key, value)
    /// of `params` set by [`Procedural::set`], then validated: the one call a
    /// scene file or the command line needs.
    pub fn with_params(name: &str, params: &[(&str, Param)]) -> Result<Procedural> {
        let mut t = Procedural::from_name(name)?;
        for (key, value) in params {
            t.set(key, *value)?;
        }
        t.validate()?;
        Ok(t)
    }

    /// The parameter names of this pattern, as [`Procedural::set`] takes them.
    pub fn keys(&self) -> &'static [&'static str] {
        match self {
            Procedural::Checker { .. } => &["squares_u", "squares_v", "color_a", "color_b"],
            Procedural::UvGrid { .. } => &["cells", "line_width", "line_color"],
            Procedural::Wood { .. } => &[
                "rings",
                "turbulence",
                "scale",
                "octaves",
                "seed",
                "light",
                "dark",
            ],
            Procedural::Marble { .. } => &[
                "veins",
                "turbulence",
                "scale",
                "octaves",
                "seed",
                "base",
                "vein_color",
            ],
            Procedural::Bricks { .. } => &[
                "rows",
                "bricks_per_row",
                "mortar",
                "offset",
                "brick_color",
                "mortar_color",
            ],
            Procedural::ValueNoise { .. } | Procedural::Perlin { .. } => {
                &["scale", "octaves", "seed"]
            }
            Procedural::LectureBump { .. } => &["noise_amount", "resolution", "seed"],
            Procedural::Sky { .. } => &[
                "zenith",
                "horizon",
                "ground",
                "sun_color",
                "sun_azimuth",
                "sun_elevation",
                "sun_size",
            ],
        }
    }

    /// Sets one parameter by its name (one of [`Procedural::keys`]): a count
    /// or seed takes a whole [`Param::Number`] in 0..=2^32−1, a real number a
    /// finite [`Param::Number`], a colour a [`Param::Color`] (linear RGB).
    /// An unknown key or a value of the wrong kind is an [`Error::Invalid`]
    /// (with "did you mean" for a near miss). Ranges are checked by
    /// [`Procedural::validate`], since some depend on two keys.
    pub fn set(&mut self, key: &str, value: Param) -> Result<()> {
        enum Slot<'a> {
            Count(&'a mut u32),
            Real(&'a mut f32),
            Rgb(&'a mut [f32; 3]),
        }
        use Slot::{Count, Real, Rgb};
        let (name, keys) = (self.name(), self.keys());
        let slot = match (self, key) {
            (Procedural::Checker { squares_u: x, .. }, "squares_u")
            | (Procedural::Checker { squares_v: x, .. }, "squares_v")
            | (Procedural::UvGrid { cells: x, .. }, "cells")
            | (Procedural::Wood { scale: x, .. }, "scale")
            | (Procedural::Wood { octaves: x, .. }, "octaves")
            | (Procedural::Wood { seed: x, .. }, "seed")
            | (Procedural::Marble { veins: x, .. }, "veins")
            | (Procedural::Marble { scale: x, .. }, "scale")
            | (Procedural::Marble { octaves: x, .. }, "octaves")
            | (Procedural::Marble { seed: x, .. }, "seed")
            | (Procedural::Bricks { rows: x, .. }, "rows")
            | (
                Procedural::Bricks {
                    bricks_per_row: x, ..
                },
                "bricks_per_row",
            )
            | (Procedural::ValueNoise { scale: x, .. }, "scale")
            | (Procedural::ValueNoise { octaves: x, .. }, "octaves")
            | (Procedural::ValueNoise { seed: x, .. }, "seed")
            | (Procedural::Perlin { scale: x, .. }, "scale")
            | (Procedural::Perlin { octaves: x, .. }, "octaves")
            | (Procedural::Perlin { seed: x, .. }, "seed")
            | (Procedural::LectureBump { resolution: x, .. }, "resolution")
            | (Procedural::LectureBump { seed: x, .. }, "seed") => Count(x),
            (Procedural::UvGrid { line_width: x, .. }, "line_width")
            | (Procedural::Wood { rings: x, .. }, "rings")
            | (Procedural::Wood { turbulence: x, .. }, "turbulence")
            | (Procedural::Marble { turbulence: x, .. }, "turbulence")
            | (Procedural::Bricks { mortar: x, .. }, "mortar")
            | (Procedural::Bricks { offset: x, .. }, "offset")
            | (
                Procedural::LectureBump {
                    noise_amount: x, ..
                },
                "noise_amount",
            )
            | (Procedural::Sky { sun_azimuth: x, .. }, "sun_azimuth")
            | (
                Procedural::Sky {
                    sun_elevation: x, ..
                },
                "sun_elevation",
            )
            | (Procedural::Sky { sun_size: x, .. }, "sun_size") => Real(x),
            (Procedural::Checker { color_a: x, .. }, "color_a")
            | (Procedural::Checker { color_b: x, .. }, "color_b")
            | (Procedural::UvGrid { line_color: x, .. }, "line_color")
            | (Procedural::Wood { light: x, .. }, "light")
            | (Procedural::Wood { dark: x, .. }, "dark")
            | (Procedural::Marble { base: x, .. }, "base")
            | (Procedural::Marble { vein_color: x, .. }, "vein_color")
            | (Procedural::Bricks { brick_color: x, .. }, "brick_color")
            | (
                Procedural::Bricks {
                    mortar_color: x, ..
                },
                "mortar_color",
            )
            | (Procedural::Sky { zenith: x, .. }, "zenith")
            | (Procedural::Sky { horizon: x, .. }, "horizon")
            | (Procedural::Sky { ground: x, .. }, "ground")
            | (Procedural::Sky { sun_color: x, .. }, "sun_color") => Rgb(x),
            _ => {
                return Err(Error::Invalid {
                    what: "procedural texture parameter",
                    message: format!(
                        "{name} has no key \"{key}\"{} (its keys: {})",
                        crate::error::did_you_mean(key, keys),
                        keys.join(", ")
                    ),
                })
            }
        };
        let wrong = |kind: &str| Error::Invalid {
            what: "procedural texture parameter",
            message: format!("{name}.{key} = {value}: expected {kind}"),
        };
        match (slot, value) {
            (Count(x), Param::Number(n)) => {
                if n.fract() != 0.0 || !(0.0..=u32::MAX as f64).contains(&n) {
                    return Err(wrong("a whole number in 0..=4294967295"));
                }
                *x = n as u32;
            }
            (Real(x), Param::Number(n)) => {
                if !n.is_finite() {
                    return Err(wrong("a finite number"));
                }
                *x = n as f32;
            }
            (Rgb(x), Param::Color(c)) => *x = c,
            (Rgb(_), _) => return Err(wrong("a colour [r, g, b] (linear)")),
            (_, _) => return Err(wrong("a number")),
        }
        Ok(())
    }

    /// Renders at `width` × `height` ([`Procedural::render`]) into a
    /// [`Texture`](super::Texture) with its mip chain, ready to sample.
    pub fn to_texture(&self, width: u32, height: u32) -> Result<super::Texture> {
        let texels = self.render(width, height)?;
        let flat: Vec<f32> = texels.iter().flatten().copied().collect();
        super::Texture::from_rgba_f32(width, height, &flat)
    }

    /// The name [`Procedural::from_name`] knows this pattern by.
    pub fn name(&self) -> &'static str {
        match self {
            Procedural::Checker { .. } => NAMES[0],
            Procedural::UvGrid { .. } => NAMES[1],
            Procedural::Wood { .. } => NAMES[2],
            Procedural::Marble { .. } => NAMES[3],
            Procedural::Bricks { .. } => NAMES[4],
            Procedural::ValueNoise { .. } => NAMES[5],
            Procedural::Perlin { .. } => NAMES[6],
            Procedural::LectureBump { .. } => NAMES[7],
            Procedural::Sky { .. } => NAMES[8],
        }
    }

    /// Checks every parameter: counts ≥ 1 (UV grid ≥ 2), noise lattices
    /// within bounds (scale ≤ 4096, octaves ≤ 12, scale·2^(octaves−1) ≤ 2^16),
    /// fractions in range, colours finite and in [0, 1] (the sky's
    /// `sun_color` in [0, [`MAX_SUN_COLOR`]]), the sky's angles in degrees
    /// within the ranges its fields give.
    pub fn validate(&self) -> Result<()> {
        let bad = |message: String| Error::Invalid {
            what: "procedural texture parameter",
            message: format!("{}: {message}", self.name()),
        };
        let count = |key: &str, n: u32, lo: u32, hi: u32| {
            if (lo..=hi).contains(&n) {
                Ok(())
            } else {
                Err(bad(format!("{key} = {n}, must be in {lo}..={hi}")))
            }
        };
        let real = |key: &str, x: f32, lo: f32, hi: f32| {
            if x.is_finite() && x >= lo && x <= hi {
                Ok(())
            } else {
                Err(bad(format!("{key} = {x}, must be in [{lo}, {hi}]")))
            }
        };
        let color = |key: &str, c: [f32; 3]| {
            if c.iter().all(|x| x.is_finite() && (0.0..=1.0).contains(x)) {
                Ok(())
            } else {
                Err(bad(format!(
                    "{key} = {}, each channel must be in [0, 1] (linear RGB)",
                    Param::Color(c)
                )))
            }
        };
        let lattice = |scale: u32, octaves: u32| {
            count("scale", scale, 1, MAX_SCALE)?;
            count("octaves", octaves, 1, MAX_OCTAVES)?;
            if (scale as u64) << (octaves - 1) > MAX_FREQUENCY {
                return Err(bad(format!(
                    "scale·2^(octaves−1) = {scale}·2^{} exceeds 2^16",
                    octaves - 1
                )));
            }
            Ok(())
        };
        match *self {
            Procedural::Checker {
                squares_u,
                squares_v,
                color_a,
                color_b,
            } => {
                count("squares_u", squares_u, 1, 1 << 20)?;
                count("squares_v", squares_v, 1, 1 << 20)?;
                color("color_a", color_a)?;
                color("color_b", color_b)
            }
            Procedural::UvGrid {
                cells,
                line_width,
                line_color,
            } => {
                count("cells", cells, 2, 256)?;
                real("line_width", line_width, 0.0, 1.0)?;
                color("line_color", line_color)
            }
            Procedural::Wood {
                rings,
                turbulence,
                scale,
                octaves,
                light,
                dark,
                ..
            } => {
                real("rings", rings, 0.0, 1.0e6)?;
                real("turbulence", turbulence, 0.0, 1.0e3)?;
                lattice(scale, octaves)?;
                color("light", light)?;
                color("dark", dark)
            }
            Procedural::Marble {
                veins,
                turbulence,
                scale,
                octaves,
                base,
                vein_color,
                ..
            } => {
                count("veins", veins, 0, 1 << 20)?;
                real("turbulence", turbulence, 0.0, 1.0e3)?;
                lattice(scale, octaves)?;
                color("base", base)?;
                color("vein_color", vein_color)
            }
            Procedural::Bricks {
                rows,
                bricks_per_row,
                mortar,
                offset,
                brick_color,
                mortar_color,
            } => {
                count("rows", rows, 1, 1 << 20)?;
                count("bricks_per_row", bricks_per_row, 1, 1 << 20)?;
                real("mortar", mortar, 0.0, 1.0)?;
                real("offset", offset, 0.0, 1.0)?;
                color("brick_color", brick_color)?;
                color("mortar_color", mortar_color)
            }
            Procedural::ValueNoise { scale, octaves, .. }
            | Procedural::Perlin { scale, octaves, .. } => lattice(scale, octaves),
            Procedural::LectureBump {
                noise_amount,
                resolution,
                ..
            } => {
                real("noise_amount", noise_amount, 0.0, 1.0)?;
                count("resolution", resolution, 1, MAX_SIDE)
            }
            Procedural::Sky {
                zenith,
                horizon,
                ground,
                sun_color,
                sun_azimuth,
                sun_elevation,
                sun_size,
            } => {
                color("zenith", zenith)?;
                color("horizon", horizon)?;
                color("ground", ground)?;
                if !sun_color
                    .iter()
                    .all(|x| x.is_finite() && (0.0..=MAX_SUN_COLOR).contains(x))
                {
                    return Err(bad(format!(
                        "sun_color = {}, each channel must be in [0, {MAX_SUN_COLOR}] (linear RGB; \
                         above 1 is brighter than white)",
                        Param::Color(sun_color)
                    )));
                }
                real("sun_azimuth", sun_azimuth, -360.0, 360.0)?;
                real("sun_elevation", sun_elevation, -90.0, 90.0)?;
                real("sun_size", sun_size, 0.0, 45.0)
            }
        }
    }

    /// The texture at (u, v), linear RGBA in [0, 1], alpha 1. Periodic with
    /// period 1 in u and v. A non-finite coordinate is read as 0. For many
    /// lookups, build one [`Procedural::evaluator`] instead.
    pub fn eval(&self, u: f32, v: f32) -> [f32; 4] {
        self.evaluator().eval(u, v)
    }

    /// The solid texture at the point p: wood, marble and the two noises
    /// use p in 3D (the noise is periodic with period 1 along each axis);
    /// the flat patterns read (p.x, p.y) as (u, v). `eval_solid([u, v, 0])`
    /// equals `eval(u, v)`.
    pub fn eval_solid(&self, p: [f32; 3]) -> [f32; 4] {
        self.evaluator().eval_solid(p)
    }

    /// This texture prepared for many lookups (its permutation built once).
    pub fn evaluator(&self) -> Evaluator {
        let seed = match *self {
            Procedural::Wood { seed, .. }
            | Procedural::Marble { seed, .. }
            | Procedural::Perlin { seed, .. } => Some(seed),
            _ => None,
        };
        let sun = match *self {
            Procedural::Sky {
                sun_azimuth,
                sun_elevation,
                ..
            } => sun_direction(sun_azimuth, sun_elevation),
            _ => Vec3::ZERO,
        };
        Evaluator {
            tex: *self,
            perm: seed.map(permutation).unwrap_or([0; 256]),
            sun,
        }
    }

    /// A `width` × `height` image, row-major, j = 0 the top row; texel (i, j)
    /// is exactly `eval((i + 0.5)/W, 1 − (j + 0.5)/H)` (conventions §6). Rows are
    /// computed in parallel; the result does not depend on the thread count.
    /// Errors: invalid parameters or a 0 side ([`Error::Invalid`]); a side
    /// over [`MAX_SIDE`] or more than [`MAX_TEXELS`] texels ([`Error::Limit`]),
    /// refused before allocating.
    pub fn render(&self, width: u32, height: u32) -> Result<Vec<[f32; 4]>> {
        if width == 0 || height == 0 {
            return Err(Error::Invalid {
                what: "procedural texture size",
                message: format!("{width}×{height}: each side must be at least 1"),
            });
        }
        if width > MAX_SIDE || height > MAX_SIDE {
            return Err(Error::Limit(format!(
                "procedural texture {width}×{height}: a side exceeds {MAX_SIDE}"
            )));
        }
        if width as u64 * height as u64 > MAX_TEXELS {
            return Err(Error::Limit(format!(
                "procedural texture {width}×{height}: more than {MAX_TEXELS} texels"
            )));
        }
        self.validate()?;
        let ev = self.evaluator();
        let (w, h) = (width as usize, height as usize);
        let mut out = vec![[0.0f32; 4]; w * h];
        crate::exec::for_each_chunk_mut(&mut out, w, |j, row| {
            // conventions §6: texel centres; v counts up from the bottom row.
            let v = 1.0 - (j as f32 + 0.5) / height as f32;
            for (i, texel) in row.iter_mut().enumerate() {
                let u = (i as f32 + 0.5) / width as f32;
                *texel = ev.eval(u, v);
            }
        });
        Ok(out)
    }
}

/// A [`Procedural`] with its seeded permutation built, for many lookups.
#[derive(Clone, Debug)]
pub struct Evaluator {
    tex: Procedural,
    perm: [u8; 256],
    /// The sky's unit direction to the sun (zero for other patterns).
    sun: Vec3,
}

impl Evaluator {
    /// As [`Procedural::eval`].
    pub fn eval(&self, u: f32, v: f32) -> [f32; 4] {
        self.eval_solid([u, v, 0.0])
    }

    /// As [`Procedural::eval_solid`].
    pub fn eval_solid(&self, p: [f32; 3]) -> [f32; 4] {
        let p = p.map(|x| if x.is_finite() { x } else { 0.0 });
        let [u, v, _] = p;
        let rgb = match self.tex {
            Procedural::Checker {
                squares_u,
                squares_v,
                color_a,
                color_b,
            } => {
                // Square index, wrapped so that the pattern has period 1.
                let i = cell(u, squares_u.max(1));
                let j = cell(v, squares_v.max(1));
                if (i + j) % 2 == 0 {
                    color_a
                } else {
                    color_b
                }
            }
            Procedural::UvGrid {
                cells,
                line_width,
                line_color,
            } => uv_grid(u, v, cells.clamp(2, 256), line_width, line_color),
            Procedural::Wood {
                rings,
                turbulence,
                scale,
                octaves,
                light,
                dark,
                ..
            } => {
                // Distance from the trunk's axis (the y axis), displaced by noise.
                let r = (p[0] * p[0] + p[2] * p[2]).sqrt();
                // The noise is stretched 4:1 along the trunk (v), as grain is.
                let n = 2.0 * self.perlin_sum(p, scale, octaves, 4) - 1.0;
                // The ring phase is reduced mod 1 before the noise is added, so that an
                // integer number of rings meets itself exactly at u = 0 and u = 1.
                let t = fract(fract(rings * r) + turbulence * n);
                // Ring profile: light early wood darkening smoothly into the
                // late wood, w = ((1 − cos 2πt)/2)^3 ∈ [0, 1].
                let w =
                    crate::math::powi(0.5 - 0.5 * crate::math::cos(std::f32::consts::TAU * t), 3);
                mix(light, dark, w)
            }
            Procedural::Marble {
                veins,
                turbulence,
                scale,
                octaves,
                base,
                vein_color,
                ..
            } => {
                // Perlin's marble: s = sin(2π(veins·x + turbulence·T(p))), with
                // an integer number of veins so it is periodic in u.
                let t = self.turbulence(p, scale, octaves);
                // The vein phase is reduced mod 1 first, so u = 0 and u = 1 agree exactly.
                let phase = fract(veins as f32 * p[0]) + turbulence * t;
                let s = crate::math::sin(std::f32::consts::TAU * phase);
                // Thin veins where s crosses zero: w = (1 − |s|)^4.
                let w = crate::math::powi(1.0 - s.abs(), 4);
                mix(base, vein_color, w)
            }
            Procedural::Bricks {
                rows,
                bricks_per_row,
                mortar,
                offset,
                brick_color,
                mortar_color,
            } => {
                if in_mortar(u, v, rows.max(1), bricks_per_row.max(1), mortar, offset) {
                    mortar_color
                } else {
                    brick_color
                }
            }
            Procedural::ValueNoise {
                scale,
                octaves,
                seed,
            } => {
                [octave_sum(p, scale, octaves, |q, f, o| {
                    value_noise(q, f, seed.wrapping_add(o))
                }); 3]
            }
            Procedural::Perlin { scale, octaves, .. } => [self.perlin_sum(p, scale, octaves, 1); 3],
            Procedural::LectureBump {
                noise_amount,
                resolution,
                seed,
            } => {
                // One random value per texel of the lecture's bitmap, n ∈ [−1, 1].
                let n = resolution.max(1);
                let (i, j) = (cell(u, n), cell(v, n));
                let r = unit(hash3(i as u32, j as u32, 0, seed)) * 2.0 - 1.0;
                // White plus noise, clipped as an image editor clips.
                [(1.0 + noise_amount * r).clamp(0.0, 1.0); 3]
            }
            Procedural::Sky { .. } => sky(&self.tex, self.sun, u, v),
        };
        // Only the sky's sun may be brighter than 1.
        let hi = if matches!(self.tex, Procedural::Sky { .. }) {
            MAX_SUN_COLOR
        } else {
            1.0
        };
        let c = rgb.map(|x| if x.is_nan() { 0.0 } else { x.clamp(0.0, hi) });
        [c[0], c[1], c[2], 1.0]
    }

    /// The Perlin octave sum at p, mapped from [−1, 1] to [0, 1].
    /// The lattice along y is `stretch_y` times coarser (still an integer
    /// number of cells per unit, so the sum stays periodic).
    fn perlin_sum(&self, p: [f32; 3], scale: u32, octaves: u32, stretch_y: u32) -> f32 {
        octave_sum(p, scale, octaves, |q, f, _| {
            let fy = (f / stretch_y.max(1)).max(1);
            0.5 + 0.5 * perlin(&self.perm, q, [f, fy, f])
        })
    }

    /// Perlin's turbulence T(p) = Σ |noise(2^o p)| / 2^o, normalised by Σ 2^−o to [0, 1].
    fn turbulence(&self, p: [f32; 3], scale: u32, octaves: u32) -> f32 {
        octave_sum(p, scale, octaves, |q, f, _| {
            perlin(&self.perm, q, [f; 3]).abs()
        })
    }
}

/// Σ_o 2^−o · noise(p, frequency scale·2^o, o) / Σ_o 2^−o over the octaves,
/// so the sum of values in [0, 1] stays in [0, 1]. The parameters are
/// clamped to the bounds `validate` enforces, so no frequency overflows.
fn octave_sum(
    p: [f32; 3],
    scale: u32,
    octaves: u32,
    noise: impl Fn([f32; 3], u32, u32) -> f32,
) -> f32 {
    let scale = scale.clamp(1, MAX_SCALE);
    let octaves = octaves.clamp(1, MAX_OCTAVES);
    let (mut sum, mut norm, mut amp) = (0.0f32, 0.0f32, 1.0f32);
    for o in 0..octaves {
        let f = ((scale as u64) << o).min(MAX_FREQUENCY) as u32;
        sum += amp * noise(p, f, o);
        norm += amp;
        amp *= 0.5;
    }
    sum / norm
}

/// The lattice cell of x at `period` cells per unit, wrapped into 0..period.
fn cell(x: f32, period: u32) -> i64 {
    wrap((x * period as f32).floor() as i64, period)
}

/// i mod n into 0..n; the division only when i is outside (rare: u ∉ [0, 1)).
#[inline]
fn wrap(i: i64, n: u32) -> i64 {
    if (0..n as i64).contains(&i) {
        i
    } else {
        i.rem_euclid(n as i64)
    }
}

fn fract(x: f32) -> f32 {
    x - x.floor()
}

fn mix(a: [f32; 3], b: [f32; 3], t: f32) -> [f32; 3] {
    [0, 1, 2].map(|k| a[k] + (b[k] - a[k]) * t)
}

/// The unit direction of azimuth `azimuth_deg` (from +z towards +x) and
/// elevation `elevation_deg`, as the sphere environment maps (u, v).
fn sun_direction(azimuth_deg: f32, elevation_deg: f32) -> Vec3 {
    let rad = std::f32::consts::PI / 180.0;
    let (se, ce) = crate::math::sin_cos(elevation_deg * rad);
    let (ss, cs) = crate::math::sin_cos(azimuth_deg * rad);
    Vec3::new(ce * ss, se, ce * cs)
}

/// The sky of [`Procedural::Sky`] at (u, v): u the azimuth, v the
/// elevation; `sun` its [`sun_direction`], made once per evaluator.
fn sky(t: &Procedural, sun: Vec3, u: f32, v: f32) -> [f32; 3] {
    let Procedural::Sky {
        zenith,
        horizon,
        ground,
        sun_color,
        sun_size,
        ..
    } = *t
    else {
        return [0.0; 3];
    };
    use std::f32::consts::{PI, TAU};
    // The direction of (u, v), as the sphere environment's lookup inverts:
    // u = ½ + atan2(x, z)/2π, v = ½ + asin(y)/π. v outside [0, 1] is held
    // at the poles.
    let elevation = PI * (v.clamp(0.0, 1.0) - 0.5);
    let (s, c) = crate::math::sin_cos(elevation);
    if elevation < 0.0 {
        let dark = 1.0 - 0.4 * s.abs().min(1.0);
        return ground.map(|g| g * dark);
    }
    let (sa, ca) = crate::math::sin_cos(TAU * (u - 0.5));
    let d = Vec3::new(c * sa, s, c * ca);
    let k = 1.0 - s.min(1.0);
    let mut rgb = mix(horizon, zenith, 1.0 - k * k * k);
    if sun_size.is_nan() || sun_size <= 0.0 {
        return rgb;
    }
    let rad = PI / 180.0;
    // The angle between d and the sun, as atan2(|d × sun|, d · sun): exact
    // near 0, where acos(d · sun) is not.
    let gamma = crate::math::atan2(d.cross(sun).length(), d.dot(sun));
    let r = sun_size * rad;
    if gamma <= r {
        return sun_color;
    }
    let x = (gamma - r) / (4.0 * r + 5.0 * rad);
    if x < 1.0 {
        let w = 0.1 * (1.0 - x) * (1.0 - x) * (1.0 - x);
        rgb = [0, 1, 2].map(|k| rgb[k] + w * sun_color[k]);
    }
    rgb
}

/// The UV grid: hue by column, brightness by row, lines on the cell borders.
fn uv_grid(u: f32, v: f32, cells: u32, line_width: f32, line_color: [f32; 3]) -> [f32; 3] {
    let (x, y) = (u * cells as f32, v * cells as f32);
    // Distance from the nearest border, in cells (0 on a border, 0.5 at a centre).
    let edge = |t: f32| {
        let f = fract(t);
        f.min(1.0 - f)
    };
    if edge(x).min(edge(y)) < 0.5 * line_width {
        return line_color;
    }
    let (i, j) = (cell(u, cells), cell(v, cells));
    let n = cells as f32;
    // An sRGB display colour by HSV: hue = column / cells, saturation 0.7,
    // value from 0.3 (bottom row) to 1.0 (top row); then decoded to linear.
    let hue = i as f32 / n;
    let value = 0.3 + 0.7 * j as f32 / (n - 1.0);
    hsv_to_rgb(hue, 0.7, value).map(|s| {
        if s <= 0.04045 {
            s / 12.92
        } else {
            crate::math::powf((s + 0.055) / 1.055, 2.4)
        }
    })
}

fn hsv_to_rgb(h: f32, s: f32, v: f32) -> [f32; 3] {
    // Standard hexcone: sector k = ⌊6h⌋, position f within it.
    let h6 = fract(h) * 6.0;
    let k = h6.floor();
    let f = h6 - k;
    let (p, q, t) = (v * (1.0 - s), v * (1.0 - s * f), v * (1.0 - s * (1.0 - f)));
    match k as u32 % 6 {
        0 => [v, t, p],
        1 => [q, v, p],
        2 => [p, v, t],
        3 => [p, q, v],
        4 => [t, p, v],
        _ => [v, p, q],
    }
}

/// Whether (u, v) falls in a mortar joint of the brick pattern.
fn in_mortar(u: f32, v: f32, rows: u32, bricks: u32, mortar: f32, offset: f32) -> bool {
    let half = 0.5 * mortar;
    // Position within the course, in course heights: joints at 0 and 1.
    let y = v * rows as f32;
    let fy = fract(y);
    if fy < half || fy > 1.0 - half {
        return true;
    }
    // Odd courses shift by `offset` of a brick; the course index is wrapped
    // so the pattern has period 1 in v.
    let course = cell(v, rows);
    let shift = if course % 2 == 1 { offset } else { 0.0 };
    let fx = fract(u * bricks as f32 - shift);
    // A vertical joint's half-width in brick widths: `half` course heights,
    // one course height being bricks/rows brick widths in texture space.
    let half_x = half * bricks as f32 / rows as f32;
    fx < half_x || fx > 1.0 - half_x
}

/// Perlin's quintic fade 6t⁵ − 15t⁴ + 10t³: C² at the lattice points.
fn fade(t: f32) -> f32 {
    t * t * t * (t * (t * 6.0 - 15.0) + 10.0)
}

fn lerp(t: f32, a: f32, b: f32) -> f32 {
    a + t * (b - a)
}

/// The integer lattice corner below x at `freq` cells per unit, wrapped into
/// 0..freq, its successor (also wrapped) and the fraction of x past it.
fn lattice(x: f32, freq: u32) -> (u32, u32, f32) {
    let xs = x * freq as f32;
    let fl = xs.floor();
    let i0 = wrap(fl as i64, freq) as u32;
    let i1 = if i0 + 1 == freq { 0 } else { i0 + 1 };
    (i0, i1, xs - fl)
}

/// Improved Perlin noise (Perlin 2002) at p on a lattice of `freq[k]` cells per
/// unit along axis k, wrapped so the noise has period 1; value in about [−1, 1],
/// exactly 0 at lattice points.
fn perlin(perm: &[u8; 256], p: [f32; 3], freq: [u32; 3]) -> f32 {
    let (x0, x1, x) = lattice(p[0], freq[0]);
    let (y0, y1, y) = lattice(p[1], freq[1]);
    let (z0, z1, z) = lattice(p[2], freq[2]);
    // Corner hash by the permutation: P[P[P[x] + y] + z] (indices mod 256).
    let h = |xi: u32, yi: u32, zi: u32| {
        let a = perm[(xi & 255) as usize] as u32;
        let b = perm[((a + yi) & 255) as usize] as u32;
        perm[((b + zi) & 255) as usize]
    };
    let (u, v, w) = (fade(x), fade(y), fade(z));
    // Bilinear blend of one z-plane's four corners' gradient · offset.
    let plane = |zi: u32, dz: f32| {
        lerp(
            v,
            lerp(
                u,
                grad(h(x0, y0, zi), x, y, dz),
                grad(h(x1, y0, zi), x - 1.0, y, dz),
            ),
            lerp(
                u,
                grad(h(x0, y1, zi), x, y - 1.0, dz),
                grad(h(x1, y1, zi), x - 1.0, y - 1.0, dz),
            ),
        )
    };
    // Then across z. On a lattice plane (z = 0: every 2D lookup) the fade is
    // 0 and lerp(0, a, b) = a exactly, so the far plane is skipped.
    let near = plane(z0, z);
    if w == 0.0 {
        return near;
    }
    lerp(w, near, plane(z1, z - 1.0))
}

/// Perlin 2002's gradient: one of the 12 cube-edge directions (with 4
/// repeated to make 16) chosen by the low 4 bits, dotted with (x, y, z).
fn grad(hash: u8, x: f32, y: f32, z: f32) -> f32 {
    let h = hash & 15;
    let u = if h < 8 { x } else { y };
    let v = if h < 4 {
        y
    } else if h == 12 || h == 14 {
        x
    } else {
        z
    };
    (if h & 1 == 0 { u } else { -u }) + (if h & 2 == 0 { v } else { -v })
}

/// Value noise at p: hashed values in [0, 1] at the wrapped lattice corners,
/// blended with the quintic fade, so the result is in [0, 1].
fn value_noise(p: [f32; 3], freq: u32, seed: u32) -> f32 {
    let (x0, x1, x) = lattice(p[0], freq);
    let (y0, y1, y) = lattice(p[1], freq);
    let (z0, z1, z) = lattice(p[2], freq);
    let c = |xi, yi, zi| unit(hash3(xi, yi, zi, seed));
    let (u, v, w) = (fade(x), fade(y), fade(z));
    let plane = |zi| {
        lerp(
            v,
            lerp(u, c(x0, y0, zi), c(x1, y0, zi)),
            lerp(u, c(x0, y1, zi), c(x1, y1, zi)),
        )
    };
    // As in `perlin`: on a lattice plane the far plane has weight exactly 0.
    let near = plane(z0);
    if w == 0.0 {
        return near;
    }
    lerp(w, near, plane(z1))
}

/// A 32-bit integer mix (the "lowbias32" finaliser of Chris Wellons), a
/// bijection with good avalanche.
fn mix32(mut x: u32) -> u32 {
    x ^= x >> 16;
    x = x.wrapping_mul(0x7feb_352d);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846c_a68b);
    x ^= x >> 16;
    x
}

/// A hash of a lattice point and a seed, each fed through the mix in turn.
fn hash3(x: u32, y: u32, z: u32, seed: u32) -> u32 {
    let mut h = mix32(seed ^ 0x9e37_79b9);
    for k in [x, y, z] {
        h = mix32(h ^ k.wrapping_mul(0x85eb_ca6b));
    }
    h
}

/// The top 24 bits of a hash as an f32 in [0, 1] (exact: 24 bits fit the mantissa).
fn unit(h: u32) -> f32 {
    (h >> 8) as f32 / ((1u32 << 24) - 1) as f32
}

/// The seeded permutation of 0..=255: a Fisher–Yates shuffle driven by the
/// hash, a fresh table per seed (seed 0 is not the classic table).
fn permutation(seed: u32) -> [u8; 256] {
    let mut p = [0u8; 256];
    for (k, x) in p.iter_mut().enumerate() {
        *x = k as u8;
    }
    for k in (1..256u32).rev() {
        // Index uniform in 0..=k (the bias of the modulo is < 2^-24).
        let j = hash3(k, 0x51ed_270b, 0, seed) % (k + 1);
        p.swap(k as usize, j as usize);
    }
    p
}
