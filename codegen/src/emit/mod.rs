//! Rust emission: a generated module's items from the catalogue, the backends' graphs and the
//! constant table. Allocation-free, panic-free, `no_std` code, with its own vectorized sin/cos
//! (`sincos.rs`; `libm` beyond its range).
//!
//! The module is built with `quote`, parsed back with `syn` (proof that it is valid Rust) and
//! formatted with `prettyplease`; everything iterates in a fixed order, so the same table gives
//! byte-identical output. Every item carries the attributes that keep a user's build quiet when
//! the module is included in a crate that uses only part of it.

mod constants;
pub mod dispatch;
pub mod expr;
mod function;
pub mod ident;
mod items;
pub mod lanes;

pub use constants::{Derived, constants_items};
pub use dispatch::dispatched_items;
pub use expr::{Naming, Parameters, body, f64_tokens, formula_text, index};
pub use function::{FunctionCode, function_item};
pub use items::{header_items, struct_item};

use proc_macro2::TokenStream;
use quote::quote;

/// The module's `sincos` (see `sincos.rs`), verbatim.
pub fn trig_items() -> TokenStream {
    // The file is Rust this crate compiles too: it always parses.
    SINCOS.parse().unwrap_or_default()
}

const SINCOS: &str = include_str!("sincos.rs");

/// The `Lanes` vector of the functions computed by lanes (see `lanes_type.rs`), verbatim.
pub fn lanes_items() -> TokenStream {
    LANES_TYPE.parse().unwrap_or_default()
}

const LANES_TYPE: &str = include_str!("lanes_type.rs");

/// Parses the tokens as a file (proving they are valid Rust) and formats them.
pub fn format(tokens: TokenStream) -> Result<String, syn::Error> {
    let file: syn::File = syn::parse2(tokens)?;
    Ok(prettyplease::unparse(&file))
}

/// `text` as one `#[doc]` attribute per line, so that it renders as `///` comments.
pub fn doc(text: &str) -> TokenStream {
    let lines = text.lines().map(|l| if l.is_empty() { String::new() } else { format!(" {l}") });
    quote!(#(#[doc = #lines])*)
}

/// What keeps a user's build quiet on a generated const or struct it does not use.
pub fn quiet_item() -> TokenStream {
    quote!(#[allow(dead_code)])
}

/// The same for generated code: besides dead code, arguments a robot's formulas do not need
/// (a constant A takes no `q`) and clippy's style lints on machine-written formulas.
pub fn quiet_code() -> TokenStream {
    quote!(#[allow(dead_code, unused_variables, clippy::all, clippy::pedantic)])
}

/// The emitted `sincos` itself, against `libm` (within an ulp of the correctly rounded values).
#[cfg(test)]
mod sincos_tests {
    include!("sincos.rs");

    use rand::rngs::SmallRng;
    use rand::{Rng, SeedableRng};
    use std::f64::consts::{FRAC_PI_2, PI};

    /// Error of `got` against libm's `want` in ulps of `max(|want|, floor)`.
    fn ulps(got: f64, want: f64, floor: f64) -> f64 {
        let scale = want.abs().max(floor);
        (got - want).abs() / (scale * f64::EPSILON)
    }

    /// The largest error over `angles`: in ulps of the value, and in ulps of 1.
    fn worst(angles: &[f64]) -> (f64, f64) {
        let (mut relative, mut absolute) = (0.0f64, 0.0f64);
        for chunk in angles.chunks(6) {
            let x: [f64; 6] = std::array::from_fn(|i| chunk.get(i).copied().unwrap_or(0.0));
            let (s, c) = sincos(x);
            for i in 0..chunk.len() {
                let (ws, wc) = libm::sincos(x[i]);
                relative = relative.max(ulps(s[i], ws, 1e-6)).max(ulps(c[i], wc, 1e-6));
                absolute = absolute.max(ulps(s[i], ws, 1.0)).max(ulps(c[i], wc, 1.0));
            }
        }
        (relative, absolute)
    }

    #[test]
    fn joint_angles_are_within_an_ulp_or_two() {
        let mut rng = SmallRng::seed_from_u64(3);
        let angles: Vec<f64> = (0..600_000).map(|_| rng.gen_range(-4.0 * PI..4.0 * PI)).collect();
        let (relative, absolute) = worst(&angles);
        eprintln!("joint angles: {relative:.2} ulps of the value, {absolute:.2} of 1");
        assert!(relative <= 2.0 && absolute <= 1.0, "{relative} {absolute}");
    }

    #[test]
    fn large_angles_and_multiples_of_a_right_angle() {
        let mut rng = SmallRng::seed_from_u64(4);
        let mut angles: Vec<f64> = (0..300_000).map(|_| rng.gen_range(-SINCOS_LIMIT..SINCOS_LIMIT)).collect();
        for k in -2000..=2000 {
            let x = k as f64 * FRAC_PI_2;
            angles.extend([x, x.next_up(), x.next_down(), x + 1e-9, x - 1e-9, x + 0.5, x + FRAC_PI_2 / 2.0]);
        }
        let (relative, absolute) = worst(&angles);
        eprintln!("large angles: {relative:.2} ulps of the value (at least 1e-6), {absolute:.2} of 1");
        assert!(relative <= 2.0 && absolute <= 1.0, "{relative} {absolute}");
    }

    #[test]
    fn zero_tiny_huge_and_non_finite_angles() {
        let x = [0.0, -0.0, 1e-300, -5e-324, SINCOS_LIMIT, -1e300, f64::INFINITY, f64::NAN];
        let (s, c) = sincos(x);
        assert_eq!((s[0].to_bits(), c[0]), (0.0f64.to_bits(), 1.0));
        assert_eq!((s[1].to_bits(), c[1]), ((-0.0f64).to_bits(), 1.0));
        assert_eq!((s[2], c[2]), (1e-300, 1.0));
        assert_eq!((s[3], c[3]), (-5e-324, 1.0));
        // An angle at or beyond the limit sends the whole call to libm: bit for bit its values.
        for i in 4..6 {
            assert_eq!((s[i], c[i]), libm::sincos(x[i]), "{}", x[i]);
        }
        assert!(s[6].is_nan() && c[6].is_nan() && s[7].is_nan() && c[7].is_nan());
    }

    /// An angle's values do not depend on the other angles of the call or on how many there are
    /// (the functions of one module agree on every sine they share).
    #[test]
    fn values_do_not_depend_on_the_call() {
        let x = [0.3, -2.9, 3.1, 1.0e4, -0.7, 2.2, 0.01];
        let (s7, c7) = sincos(x);
        let (s_call, c_call) = sincos_call(x);
        for i in 0..7 {
            let (s1, c1) = sincos([x[i]]);
            assert_eq!((s7[i].to_bits(), c7[i].to_bits()), (s1[0].to_bits(), c1[0].to_bits()));
            assert_eq!((s7[i].to_bits(), c7[i].to_bits()), (s_call[i].to_bits(), c_call[i].to_bits()));
        }
    }
}

/// The emitted `Lanes` vector against lane-by-lane scalar arithmetic, where the CPU has AVX-512.
#[cfg(all(test, target_arch = "x86_64"))]
#[allow(unsafe_code)]
mod lanes_tests {
    include!("lanes_type.rs");

    #[target_feature(enable = "avx512f,avx512dq")]
    fn all_operations(x: f64, y: f64) -> [[f64; 8]; 7] {
        let (a, b) = (Lanes::seed::<2>(x).add(Lanes::seed::<5>(y)), Lanes::seed::<2>(y).sub(Lanes::seed::<7>(x)));
        [
            a.to_array(),
            a.add(b).to_array(),
            a.sub(b).to_array(),
            b.neg().to_array(),
            a.scale(y).to_array(),
            a.scale_sum(x, b, y).to_array(),
            a.add_scaled(b, x).to_array(),
        ]
    }

    #[test]
    fn lanes_compute_lane_by_lane() {
        if !(std::is_x86_feature_detected!("avx512f") && std::is_x86_feature_detected!("avx512dq")) {
            eprintln!("no AVX-512 here: the lanes are not run");
            return;
        }
        let (x, y) = (0.3, -1.7);
        // SAFETY: the CPU has AVX-512 F and DQ (checked above).
        let got = unsafe { all_operations(x, y) };
        let a = [0.0, 0.0, x, 0.0, 0.0, y, 0.0, 0.0];
        let b = [0.0, 0.0, y, 0.0, 0.0, 0.0, 0.0, -x];
        let lanes = |f: &dyn Fn(usize) -> f64| -> [f64; 8] { std::array::from_fn(f) };
        let want = [
            a,
            lanes(&|k| a[k] + b[k]),
            lanes(&|k| a[k] - b[k]),
            lanes(&|k| -b[k]),
            lanes(&|k| a[k] * y),
            lanes(&|k| b[k].mul_add(y, a[k] * x)),
            lanes(&|k| b[k].mul_add(x, a[k])),
        ];
        for (g, w) in got.iter().zip(&want) {
            let (g, w): (Vec<u64>, Vec<u64>) = (g.iter().map(|v| v.to_bits()).collect(), w.iter().map(|v| v.to_bits()).collect());
            assert_eq!(g, w);
        }
    }
}
