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

/// The sum of the sample offsets (1/256 pixel) of every subset of a
/// pattern's samples, and its size, looked up by the subset's bit mask
/// (bit k for sample k): a table for samples 0–7 and one for 8–15, so a
/// mixed pixel's fragment finds its offset sum and sample count in two
/// lookups (conventions §2, "Multisampling"). Integer sums, so the same
/// as adding sample by sample.
#[derive(Clone, Debug)]
pub struct SampleSums {
    low: Vec<(i32, i32, u32)>,
    high: Vec<(i32, i32, u32)>,
}

impl SampleSums {
    /// The tables of the positions `samples` (at most 16).
    pub fn new(samples: &[Sample]) -> SampleSums {
        assert!(samples.len() <= 16, "{} samples; at most 16", samples.len());
        let table = |part: &[Sample]| -> Vec<(i32, i32, u32)> {
            (0..256u32)
                .map(|mask| {
                    part.iter()
                        .enumerate()
                        .filter(|&(k, _)| mask >> k & 1 == 1)
                        .fold((0, 0, 0), |(x, y, n), (_, s)| {
                            (x + s.sub.0 as i32, y + s.sub.1 as i32, n + 1)
                        })
                })
                .collect()
        };
        let (low, high) = samples.split_at(samples.len().min(8));
        SampleSums {
            low: table(low),
            high: table(high),
        }
    }

    /// Σ offsets of the samples whose bits `mask` sets, and how many
    /// they are (bits past the pattern's samples count nothing).
    #[inline(always)]
    pub fn of(&self, mask: u32) -> ((i32, i32), u32) {
        let (a, b) = (
            self.low[(mask & 0xff) as usize],
            self.high[(mask >> 8 & 0xff) as usize],
        );
        ((a.0 + b.0, a.1 + b.1), a.2 + b.2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every subset's table sum is the sample-by-sample sum, and its count
    /// the mask's bits, for every pattern (all 2^16 masks of the 16 one).
    #[test]
    fn sample_sums_are_the_sums_of_the_masked_offsets() {
        for n in COUNTS {
            let samples: Vec<Sample> = pattern(n)
                .unwrap()
                .iter()
                .map(|&o| Sample::sixteenths(o))
                .collect();
            let sums = SampleSums::new(&samples);
            for mask in 0..1u32 << n {
                let mut want = (0, 0);
                for (k, s) in samples.iter().enumerate() {
                    if mask >> k & 1 == 1 {
                        want.0 += s.sub.0 as i32;
                        want.1 += s.sub.1 as i32;
                    }
                }
                let got = sums.of(mask);
                assert_eq!(
                    got,
                    (want, mask.count_ones()),
                    "{n} samples, mask {mask:#x}"
                );
            }
        }
        // A known answer: samples 1 and 3 of the 4 pattern, (6, −2) and
        // (2, 6) sixteenths, are (128, 64) in 1/256 pixel.
        let four: Vec<Sample> = pattern(4)
            .unwrap()
            .iter()
            .map(|&o| Sample::sixteenths(o))
            .collect();
        assert_eq!(SampleSums::new(&four).of(0b1010), ((128, 64), 2));
    }
}
