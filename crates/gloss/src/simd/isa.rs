//! Which instruction set the lane kernels run on: chosen once per process,
//! from what the CPU has, or forced by the caller (`gloss --isa`, the
//! `GLOSS_ISA` variable of the command line and the Python package).
//!
//! Every kernel gives the same bits on every instruction set — the wide
//! paths do the scalar reference's IEEE operations in its order and never
//! fuse a multiply and an add (docs/conventions.md §3, "The same bytes
//! everywhere") — so the choice changes the time and nothing else. That is
//! why a process-wide setting is safe: a render that starts on one path and
//! sees another chosen half-way still gives its bytes.

use std::sync::atomic::{AtomicU8, Ordering};

use crate::error::{Error, Result};

/// An instruction set for the lane kernels.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Isa {
    /// The target's baseline: SSE2 on x86-64 (four lanes a register, eight
    /// as two registers), `wide`'s portable lanes elsewhere.
    Baseline,
    /// AVX2 on x86-64: eight lanes a register. Never FMA.
    Avx2,
}

impl Isa {
    /// Every instruction set, narrowest first.
    pub const ALL: [Isa; 2] = [Isa::Baseline, Isa::Avx2];

    /// The name `--isa` and `GLOSS_ISA` take: `sse2` or `avx2`.
    pub fn name(self) -> &'static str {
        match self {
            Isa::Baseline => "sse2",
            Isa::Avx2 => "avx2",
        }
    }

    /// Reads a name of [`Isa::name`]'s (`baseline` is taken for `sse2`).
    /// `avx512` is refused with the reason: this build's widest path is
    /// AVX2.
    pub fn parse(name: &str) -> Result<Isa> {
        let invalid = |message: String| Error::Invalid {
            what: "isa",
            message,
        };
        match name.trim().to_ascii_lowercase().as_str() {
            "sse2" | "baseline" => Ok(Isa::Baseline),
            "avx2" => Ok(Isa::Avx2),
            "avx512" | "avx-512" => Err(invalid(
                "avx512: this build has no AVX-512 path; its widest is avx2".into(),
            )),
            other => Err(invalid(format!("{other:?}: expected sse2 or avx2"))),
        }
    }

    /// Whether this CPU runs the instruction set.
    pub fn supported(self) -> bool {
        match self {
            Isa::Baseline => true,
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2 => std::arch::is_x86_feature_detected!("avx2"),
            #[cfg(not(target_arch = "x86_64"))]
            Isa::Avx2 => false,
        }
    }

    /// The widest instruction set this CPU runs.
    pub fn best() -> Isa {
        Isa::ALL
            .into_iter()
            .rev()
            .find(|i| i.supported())
            .unwrap_or(Isa::Baseline)
    }

    /// The instruction sets this CPU runs, narrowest first.
    pub fn available() -> Vec<Isa> {
        Isa::ALL.into_iter().filter(|i| i.supported()).collect()
    }

    /// The instruction set the kernels use now: the one last given to
    /// [`Isa::set_active`], else [`Isa::best`].
    #[inline]
    pub fn active() -> Isa {
        match ACTIVE.load(Ordering::Relaxed) {
            1 => Isa::Baseline,
            2 => Isa::Avx2,
            _ => {
                // Only where nothing was chosen meanwhile: a `set_active` on
                // another thread wins over this default.
                let best = Isa::best();
                match ACTIVE.compare_exchange(0, best.code(), Ordering::Relaxed, Ordering::Relaxed)
                {
                    Ok(_) => best,
                    Err(_) => Isa::active(),
                }
            }
        }
    }

    /// Makes the kernels of this process use `self` from now on; an error
    /// (and no change) where the CPU does not run it.
    pub fn set_active(self) -> Result<()> {
        if !self.supported() {
            return Err(Error::Invalid {
                what: "isa",
                message: format!(
                    "{}: this CPU does not have it (it has {})",
                    self.name(),
                    Isa::available()
                        .iter()
                        .map(|i| i.name())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            });
        }
        ACTIVE.store(self.code(), Ordering::Relaxed);
        Ok(())
    }

    fn code(self) -> u8 {
        match self {
            Isa::Baseline => 1,
            Isa::Avx2 => 2,
        }
    }
}

impl std::fmt::Display for Isa {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// An instruction set this CPU was checked to run: what the lane kernels
/// take, so that no safe call can reach an AVX2 kernel on a CPU without
/// AVX2 (docs/robustness.md, "Guarantees"). Made only from the active set
/// ([`Isa::active`] is always one the CPU has: [`Isa::set_active`] checks,
/// [`Isa::best`] looks) or from [`Isa::available`]; it compares equal to
/// the [`Isa`] it holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) struct Supported(Isa);

impl Supported {
    /// The baseline, which every CPU of the target runs.
    #[cfg(test)]
    pub(crate) const BASELINE: Supported = Supported(Isa::Baseline);

    /// [`Isa::active`], checked.
    #[inline]
    pub(crate) fn active() -> Supported {
        Supported(Isa::active())
    }

    /// [`Isa::available`], checked.
    #[cfg(test)]
    pub(crate) fn available() -> Vec<Supported> {
        Isa::available().into_iter().map(Supported).collect()
    }
}

impl PartialEq<Isa> for Supported {
    #[inline(always)]
    fn eq(&self, other: &Isa) -> bool {
        self.0 == *other
    }
}

impl std::fmt::Display for Supported {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.0.fmt(f)
    }
}

/// 0 = not chosen yet; else [`Isa::code`].
static ACTIVE: AtomicU8 = AtomicU8::new(0);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_avx512_says_why() {
        for isa in Isa::ALL {
            assert_eq!(Isa::parse(isa.name()).unwrap(), isa);
        }
        assert_eq!(Isa::parse(" Baseline ").unwrap(), Isa::Baseline);
        let e = Isa::parse("avx512").unwrap_err().to_string();
        assert!(e.contains("no AVX-512 path"), "{e}");
        let e = Isa::parse("neon").unwrap_err().to_string();
        assert!(e.contains("expected sse2 or avx2"), "{e}");
        assert!(Isa::Baseline.supported());
        assert!(Isa::available().contains(&Isa::best()));
    }
}
