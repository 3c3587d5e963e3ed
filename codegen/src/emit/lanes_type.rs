// The vector of the functions computed by lanes (see `emit::lanes`), emitted verbatim
// (`emit::lanes_items`) and compiled here too, for its tests.

/// Eight derivatives side by side, one per lane, in an AVX-512 register: each method is one
/// vector instruction (two for `scale_sum`), a sum of a product taken as one fused multiply-add.
/// The methods need AVX-512 F and DQ, which the functions computed by lanes are compiled for.
#[cfg(target_arch = "x86_64")]
#[allow(dead_code)]
#[derive(Clone, Copy, Debug)]
struct Lanes(core::arch::x86_64::__m512d);

#[cfg(target_arch = "x86_64")]
#[allow(dead_code)]
impl Lanes {
    /// `x` in lane `LANE`, zero in the others.
    #[inline]
    #[target_feature(enable = "avx512f,avx512dq")]
    fn seed<const LANE: usize>(x: f64) -> Lanes {
        use core::arch::x86_64::{_mm512_maskz_mov_pd, _mm512_set1_pd};
        Lanes(_mm512_maskz_mov_pd(1 << LANE, _mm512_set1_pd(x)))
    }

    #[inline]
    #[target_feature(enable = "avx512f,avx512dq")]
    fn add(self, w: Lanes) -> Lanes {
        Lanes(core::arch::x86_64::_mm512_add_pd(self.0, w.0))
    }

    #[inline]
    #[target_feature(enable = "avx512f,avx512dq")]
    fn sub(self, w: Lanes) -> Lanes {
        Lanes(core::arch::x86_64::_mm512_sub_pd(self.0, w.0))
    }

    /// The sign bits flipped, as `-x` does.
    #[inline]
    #[target_feature(enable = "avx512f,avx512dq")]
    fn neg(self) -> Lanes {
        use core::arch::x86_64::{_mm512_set1_pd, _mm512_xor_pd};
        Lanes(_mm512_xor_pd(self.0, _mm512_set1_pd(-0.0)))
    }

    /// Every lane times `x`.
    #[inline]
    #[target_feature(enable = "avx512f,avx512dq")]
    fn scale(self, x: f64) -> Lanes {
        use core::arch::x86_64::{_mm512_mul_pd, _mm512_set1_pd};
        Lanes(_mm512_mul_pd(self.0, _mm512_set1_pd(x)))
    }

    /// `self x + w y`, the second product fused with the sum.
    #[inline]
    #[target_feature(enable = "avx512f,avx512dq")]
    fn scale_sum(self, x: f64, w: Lanes, y: f64) -> Lanes {
        self.scale(x).add_scaled(w, y)
    }

    /// `self + w x`, fused (one rounding).
    #[inline]
    #[target_feature(enable = "avx512f,avx512dq")]
    fn add_scaled(self, w: Lanes, x: f64) -> Lanes {
        use core::arch::x86_64::{_mm512_fmadd_pd, _mm512_set1_pd};
        Lanes(_mm512_fmadd_pd(w.0, _mm512_set1_pd(x), self.0))
    }

    /// The eight lanes.
    #[inline]
    #[target_feature(enable = "avx512f,avx512dq")]
    fn to_array(self) -> [f64; 8] {
        use core::arch::x86_64::{_mm_cvtsd_f64, _mm_unpackhi_pd, _mm512_extractf64x2_pd};
        let v = self.0;
        let pairs = [_mm512_extractf64x2_pd::<0>(v), _mm512_extractf64x2_pd::<1>(v), _mm512_extractf64x2_pd::<2>(v), _mm512_extractf64x2_pd::<3>(v)];
        core::array::from_fn(|k| {
            let pair = pairs[k / 2];
            if k % 2 == 0 { _mm_cvtsd_f64(pair) } else { _mm_cvtsd_f64(_mm_unpackhi_pd(pair, pair)) }
        })
    }
}
