//! One CPU detail that costs 10x if ignored.
//!
//! faer's matrix kernels (the `gemm` crate's AVX-512 micro-kernels) can return
//! with the upper halves of the vector registers dirty. Every legacy-SSE
//! instruction after that (our scalar code is built for baseline x86-64, and
//! so are parts of libm's sin/cos) then pays a state-transition penalty: the
//! geometry of a design took 8 ms instead of 0.6 ms after a solve. `settle`
//! clears the upper halves (`vzeroupper`) and is called after each faer call
//! on the hot path.

/// Clear the upper halves of the vector registers after faer kernels.
#[inline]
pub(crate) fn settle() {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx") {
            // SAFETY: the CPU supports AVX (checked above); vzeroupper only
            // zeroes the upper register halves, which hold no live values
            // between Rust statements.
            unsafe { zeroupper() }
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn zeroupper() {
    std::arch::x86_64::_mm256_zeroupper();
}
