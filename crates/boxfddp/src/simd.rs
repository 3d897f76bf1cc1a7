//! Run-time choice of the AVX2 builds of the hot loops (backward pass, forward pass, box QP).
//!
//! Rust never fuses multiplications and additions on its own, so the AVX2 and portable builds of a
//! function compute bit-identical results; AVX2 only widens the vectors.

/// Whether the processor has AVX2 (cached by the standard library after the first call).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub(crate) fn has_avx2() -> bool {
    std::arch::is_x86_feature_detected!("avx2")
}
