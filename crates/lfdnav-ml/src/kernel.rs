//! The SIMD kernels the prediction layouts choose from at run time.
//!
//! The fast layouts, which decide many splits at once (boosting's
//! [`MaskedTrees`](crate::boost::MaskedTrees), the forest's
//! [`RankedBlocks`](crate::tree::ranked_blocks::RankedBlocks)), are built for one SIMD kernel,
//! normally [`Kernel::detect`]'s, and not at all for [`Kernel::Portable`]: a CPU without AVX2
//! predicts through each model's portable fallback (the forest's float blocks, boosting's arena
//! walk). The SIMD code runs through `pulp`'s safe dispatch, so the crate keeps
//! `forbid(unsafe_code)`.

#[cfg(target_arch = "x86_64")]
use pulp::x86::{V3, V4};

/// How a layout decides the splits of a tree or block.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kernel {
    /// No SIMD layout: the portable fallback of each model, one split at a time along the
    /// row's path (any CPU).
    Portable,
    /// Many splits at once with AVX2 (and SSSE3) byte shuffles and compares (x86-64 CPUs of
    /// level v3: AVX2, FMA, BMI1/2 and LZCNT, which every x86-64 CPU since about 2015 has).
    Avx2,
    /// As [`Kernel::Avx2`], with AVX-512 where a layout has a use for it (one 64-byte shuffle
    /// and one compare into a mask register), on x86-64 CPUs of level v4 (AVX-512 F, BW, CD,
    /// DQ and VL).
    Avx512,
}

impl Kernel {
    /// The fastest kernel this CPU runs.
    pub fn detect() -> Kernel {
        #[cfg(target_arch = "x86_64")]
        {
            if V4::is_available() {
                return Kernel::Avx512;
            }
            if V3::is_available() {
                return Kernel::Avx2;
            }
        }
        Kernel::Portable
    }

    /// Whether this CPU can run the kernel.
    pub fn is_supported(self) -> bool {
        #[cfg(target_arch = "x86_64")]
        {
            match self {
                Kernel::Portable => true,
                Kernel::Avx2 => V3::is_available(),
                Kernel::Avx512 => V4::is_available(),
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            self == Kernel::Portable
        }
    }

    /// Every kernel this CPU runs, the portable one first.
    pub fn supported() -> Vec<Kernel> {
        [Kernel::Portable, Kernel::Avx2, Kernel::Avx512].into_iter().filter(|k| k.is_supported()).collect()
    }
}
