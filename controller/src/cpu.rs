//! What the CPU offers `UnifiedController::step`'s AVX-512 build.

/// Whether the CPU has AVX-512 F, VL, DQ and BW and the operating system saves their registers
/// (std's detection, cached by std): the features `step`'s AVX-512 build is compiled for.
pub(crate) fn has_avx512() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::is_x86_feature_detected!("avx512f")
            && std::is_x86_feature_detected!("avx512vl")
            && std::is_x86_feature_detected!("avx512dq")
            && std::is_x86_feature_detected!("avx512bw")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}
