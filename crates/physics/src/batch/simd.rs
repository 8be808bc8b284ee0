//! The instruction sets a substep is compiled for, and the dispatch to them: the same code
//! (`Batch::substep_inline`) compiled once per set, chosen at run time.

use super::Batch;

/// Which instruction set the substeps are compiled for. Every choice gives the same bits:
/// the arithmetic is IEEE double precision with no fused multiply-add in all of them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Simd {
    /// Whatever the build targets (SSE2 on x86-64): runs everywhere.
    Portable,
    /// AVX2, chosen at run time when the processor has it.
    Avx2,
    /// AVX-512F, chosen at run time when the processor has it.
    Avx512,
}

impl Simd {
    /// The widest instruction set this processor offers.
    pub fn detect() -> Simd {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx512f") {
                return Simd::Avx512;
            }
            if std::arch::is_x86_feature_detected!("avx2") {
                return Simd::Avx2;
            }
        }
        Simd::Portable
    }

    /// Whether this processor can run `self`.
    pub fn is_available(self) -> bool {
        match self {
            Simd::Portable => true,
            #[cfg(target_arch = "x86_64")]
            Simd::Avx2 => std::arch::is_x86_feature_detected!("avx2"),
            #[cfg(target_arch = "x86_64")]
            Simd::Avx512 => std::arch::is_x86_feature_detected!("avx512f"),
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }
}

impl<const L: usize> Batch<L> {
    /// One substep (docs/physics.md §5) in every lane; returns each lane's self-collision
    /// verdict.
    pub fn substep(&mut self) -> [bool; L] {
        match self.simd {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `set_simd` and `Simd::detect` only choose sets the processor has.
            Simd::Avx512 => unsafe { self.substep_avx512() },
            #[cfg(target_arch = "x86_64")]
            // SAFETY: as above.
            Simd::Avx2 => unsafe { self.substep_avx2() },
            _ => self.substep_portable(),
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    fn substep_avx512(&mut self) -> [bool; L] {
        self.substep_inline()
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn substep_avx2(&mut self) -> [bool; L] {
        self.substep_inline()
    }

    fn substep_portable(&mut self) -> [bool; L] {
        self.substep_inline()
    }
}
