// The sine and cosine every generated module carries, emitted verbatim (`emit::trig_items`)
// and compiled here too, for its tests. One call takes every angle a function needs, so that
// the compiler can run the angles side by side in vector registers.

/// `(sin x, cos x)` of every angle: `x = k pi/2 + r` by a Cody-Waite reduction in two parts,
/// the fdlibm polynomials for `sin r` and `cos r` on `[-pi/4, pi/4]` (evaluated by Estrin's
/// scheme), and the quadrant `k mod 4` applied by swapping and sign bits instead of branches,
/// which random joint angles would mispredict. For `|x| < SINCOS_LIMIT`: within an ulp of
/// `libm`'s values where they are at least 1e-6 in magnitude, within half an ulp of 1 everywhere
/// (measured by this crate's tests, which fail beyond 2 ulps and 1 ulp of 1). A call with any
/// angle beyond, infinite or NaN returns `libm::sincos`'s values.
#[allow(dead_code, clippy::excessive_precision, clippy::needless_range_loop)]
#[inline(always)]
fn sincos<const K: usize>(x: [f64; K]) -> ([f64; K], [f64; K]) {
    // Folded without short-circuiting, so that the check vectorizes; NaN fails it.
    if !x.iter().fold(true, |ok, v| ok & (v.abs() < SINCOS_LIMIT)) {
        return sincos_libm(x);
    }
    // Lane by lane, one step at a time: the compiler puts the angles side by side in vector
    // registers.
    let lanes = |f: &dyn Fn(usize) -> f64| -> [f64; K] { core::array::from_fn(f) };
    let t = lanes(&|i| x[i] * core::f64::consts::FRAC_2_PI + ROUND);
    let k = lanes(&|i| t[i] - ROUND);
    let r = lanes(&|i| (x[i] - k[i] * PIO2_1) - k[i] * PIO2_23);
    let z = lanes(&|i| r[i] * r[i]);
    let z2 = lanes(&|i| z[i] * z[i]);
    let z4 = lanes(&|i| z2[i] * z2[i]);
    // Estrin's scheme: the powers and the pairs in parallel, half of Horner's chain.
    let [s1, s2, s3, s4, s5, s6] = SIN;
    let sin_poly = lanes(&|i| (s1 + z[i] * s2) + z2[i] * (s3 + z[i] * s4) + z4[i] * (s5 + z[i] * s6));
    let sin_r = lanes(&|i| r[i] + (r[i] * z[i]) * sin_poly[i]);
    let [c1, c2, c3, c4, c5, c6] = COS;
    let cos_poly = lanes(&|i| (c1 + z[i] * c2) + z2[i] * (c3 + z[i] * c4) + z4[i] * (c5 + z[i] * c6));
    let cos_r = lanes(&|i| (1.0 - 0.5 * z[i]) + z2[i] * cos_poly[i]);
    let mut s = [0.0; K];
    let mut c = [0.0; K];
    for i in 0..K {
        // Odd quadrants swap sine and cosine; quadrants 2 and 3 negate the sine, 1 and 2 the
        // cosine.
        let quadrant = t[i].to_bits();
        let swap = 0u64.wrapping_sub(quadrant & 1);
        let (sin_bits, cos_bits) = (sin_r[i].to_bits(), cos_r[i].to_bits());
        let sine = (sin_bits & !swap) | (cos_bits & swap);
        let cosine = (cos_bits & !swap) | (sin_bits & swap);
        s[i] = f64::from_bits(sine ^ ((quadrant & 2) << 62));
        c[i] = f64::from_bits(cosine ^ ((quadrant.wrapping_add(1) & 2) << 62));
    }
    (s, c)
}

/// [`sincos`] behind a call, for the longest functions (the derivatives, thousands of
/// operations): there the inlined vector code costs more in registers than the call saves.
#[allow(dead_code)]
#[inline(never)]
fn sincos_call<const K: usize>(x: [f64; K]) -> ([f64; K], [f64; K]) {
    sincos(x)
}

/// 1.5 * 2^52: adding it rounds `x 2/pi` to the nearest integer k, whose lowest bits are then
/// the lowest bits of the sum's representation.
#[allow(dead_code)]
const ROUND: f64 = 6755399441055744.0;
/// pi/2 = PIO2_1 + PIO2_23 within 7e-27: PIO2_1 has 33 bits, so that `k PIO2_1` is exact for
/// `|k| < 2^20`, and `x - k PIO2_1` is then exact too (Sterbenz).
#[allow(dead_code, clippy::excessive_precision)]
const PIO2_1: f64 = 1.57079632673412561417e+00;
#[allow(dead_code, clippy::excessive_precision)]
const PIO2_23: f64 = 6.07710050650619224932e-11;
/// fdlibm's minimax coefficients: `sin r = r + r z (S1 + z S2 + ...)`, `cos r = 1 - z/2 + z^2
/// (C1 + z C2 + ...)` with `z = r^2`, `|r| <= pi/4`.
#[allow(dead_code, clippy::excessive_precision)]
const SIN: [f64; 6] = [
    -1.66666666666666324348e-01,
    8.33333333332248946124e-03,
    -1.98412698298579493134e-04,
    2.75573137070700676789e-06,
    -2.50507602534068634195e-08,
    1.58969099521155010221e-10,
];
#[allow(dead_code, clippy::excessive_precision)]
const COS: [f64; 6] = [
    4.16666666666666019037e-02,
    -1.38888888888741095749e-03,
    2.48015872894767294178e-05,
    -2.75573143513906633035e-07,
    2.08757232129817482790e-09,
    -1.13596475577881948265e-11,
];
/// Below this `|x|` (`|k| < 2^16`) the reduction's own error, at most `|k|` times 1.4e-26, stays
/// below 1e-21.
#[allow(dead_code)]
const SINCOS_LIMIT: f64 = 1.0e5;

/// [`sincos`] for angles it does not take.
#[allow(dead_code, clippy::needless_range_loop)]
#[cold]
#[inline(never)]
fn sincos_libm<const K: usize>(x: [f64; K]) -> ([f64; K], [f64; K]) {
    let mut s = [0.0; K];
    let mut c = [0.0; K];
    for i in 0..K {
        (s[i], c[i]) = libm::sincos(x[i]);
    }
    (s, c)
}
