//! Run-time CPU dispatch ([`crate::Builder::cpu_dispatch`]): the long functions compiled twice,
//! for the build's target and for x86-64 with AVX-512, and the second chosen where the CPU has it.
//!
//! AVX-512's 32 vector registers (16 without it) are what the long generated functions lack:
//! without them they spill hundreds of values to the stack. A portable build (no `-C
//! target-cpu`) still runs the AVX-512 code where the CPU and the operating system support it.
//! The values are the same bit for bit: Rust neither fuses nor reorders floating-point
//! operations, whatever the instruction set. The exception is a function with a lanes build
//! ([`crate::graph::lanes`]: the derivatives, where forward mode by eight directions per
//! instruction takes fewer instructions than scalar code): its AVX-512 build is that, and agrees
//! with the portable one within rounding. The short functions stay as they are: the AVX-512
//! build cannot be inlined into its portable caller, and behind a call they were slower (see
//! [`CPU_DISPATCH_MIN_OPERATIONS`]).
//!
//! The module gets, beside its public functions (the long ones now small dispatchers):
//! - `kernel`: the bodies, `#[inline(always)]`, so that each build below holds a whole copy;
//! - `portable`: the build for the target alone, public, never dispatched;
//! - `avx512`: the build with AVX-512 enabled, behind `#[target_feature]`;
//! - `lanes`: the lanes builds, also behind `#[target_feature]`, and the `Lanes` vector they use;
//! - `cpu`: the detection (CPUID and XGETBV, `no_std`), once, cached in an atomic;
//! - `runs_avx512()`: what the dispatchers chose.
//!
//! The unsafe code is two kinds of block, each after the check that makes it sound: a call of an
//! `avx512` or `lanes` function once `cpu::avx512()` has found the features (or on a target that
//! has them), and XGETBV once CPUID has said that the operating system enabled it.

use super::function::{FunctionCode, function_item};
use super::{doc, quiet_code};
use proc_macro2::TokenStream;
use quote::quote;

/// The target features of the `avx512` build (x86-64-v4 without CD).
pub const AVX512_FEATURES: &str = "avx512f,avx512vl,avx512dq,avx512bw";

/// The shortest function (multiplications and additions) that [`crate::Builder::cpu_dispatch`]
/// dispatches. Measured on a 2-core AMD EPYC (paired runs against the portable build inlined into
/// its caller): behind its call, which a portable caller cannot inline, the AVX-512 build made A
/// (184-259 operations) 13-14 % slower and the PUMA 560's g 26 %; from 277 to 333 operations
/// (the PUMA's b and b + g, the kinematics) the results were mixed, from 12 % faster to 10 %
/// slower; from 419 on (A^-1, the JS-10's b and b + g, `dynamics`, `forward_dynamics`, `all`,
/// the derivatives) it was as fast or faster, by up to 50 %.
pub const CPU_DISPATCH_MIN_OPERATIONS: usize = 400;

/// The condition under which the module dispatches: an x86-64 build without those features
/// (with them, the portable build already is the AVX-512 one).
fn dispatching() -> TokenStream {
    quote!(all(
        target_arch = "x86_64",
        not(all(target_feature = "avx512f", target_feature = "avx512vl", target_feature = "avx512dq", target_feature = "avx512bw"))
    ))
}

/// An x86-64 target with the `avx512` build's features.
fn avx512_target() -> TokenStream {
    quote!(all(
        target_arch = "x86_64",
        target_feature = "avx512f",
        target_feature = "avx512vl",
        target_feature = "avx512dq",
        target_feature = "avx512bw"
    ))
}

/// The functions, those of at least `min_operations` dispatching, and the modules behind them.
pub fn dispatched_items(functions: &[FunctionCode<'_>], min_operations: usize) -> TokenStream {
    // Counting a function's operations walks its graph: once per function.
    let dispatched: Vec<bool> = functions.iter().map(|f| f.counts().arithmetic() >= min_operations).collect();
    let with_flags = || functions.iter().zip(dispatched.iter().copied());
    let public = with_flags().map(|(f, d)| match (d, f.lanes.is_some()) {
        (true, true) => lanes_dispatcher(f),
        (true, false) => dispatcher(f),
        (false, _) => function_item(f),
    });
    let long: Vec<&FunctionCode> = with_flags().filter(|(_, d)| *d).map(|(f, _)| f).collect();
    let kernels = long.iter().map(|f| kernel(f));
    let portables = long.iter().map(|f| portable(f));
    let wrappers = long.iter().filter(|f| f.lanes.is_none()).map(|f| avx512_wrapper(f));
    let by_lanes: Vec<TokenStream> = long.iter().filter(|f| f.lanes.is_some()).map(|f| lanes_build(f)).collect();
    let lanes_module = (!by_lanes.is_empty()).then(|| {
        let q = quiet_code();
        quote! {
            /// The functions computed by lanes (eight derivatives per AVX-512 instruction), called
            /// only where the CPU has AVX-512.
            #q
            #[cfg(target_arch = "x86_64")]
            mod lanes {
                #[allow(unused_imports)]
                use super::*;
                #(#by_lanes)*
            }
        }
    });
    let short: Vec<_> = with_flags().filter(|(_, d)| !*d).map(|(f, _)| f.name()).collect();
    let same = (!short.is_empty()).then(|| quote!(pub use super::{#(#short),*};));
    let (when, q) = (dispatching(), quiet_code());
    let detection = detection();
    quote! {
        #(#public)*
        /// The module's functions built for the compilation target alone, never dispatched to
        /// AVX-512: the same values, bit for bit, as the functions of the module itself (the
        /// short ones, which are not dispatched, are those functions).
        #q
        pub mod portable {
            #[allow(unused_imports)]
            use super::*;
            #(#portables)*
            #same
        }
        /// The functions' bodies, inlined into each build.
        #q
        mod kernel {
            #[allow(unused_imports)]
            use super::*;
            #(#kernels)*
        }
        /// The functions built with AVX-512, called only where [`cpu::avx512`] has found it.
        #q
        #[cfg(#when)]
        mod avx512 {
            #[allow(unused_imports)]
            use super::*;
            #(#wrappers)*
        }
        #lanes_module
        #detection
    }
}

/// The public function: the AVX-512 build where the CPU has it, the portable one elsewhere.
fn dispatcher(f: &FunctionCode<'_>) -> TokenStream {
    let (name, params, args, ret) = (f.name(), f.parameters(), f.arguments(), f.return_type());
    let text = format!(
        "{}\n\nRuns the AVX-512 build of this function where the CPU has AVX-512 (see [`runs_avx512`]), \
         [`portable::{name}`] elsewhere: the same values, bit for bit.",
        f.docs()
    );
    let (docs, q, when) = (doc(&text), quiet_code(), dispatching());
    quote! {
        #docs
        #q
        #[allow(unsafe_code)]
        #[inline]
        pub fn #name(#(#params),*) -> #ret {
            #[cfg(#when)]
            if cpu::avx512() {
                // SAFETY: `cpu::avx512` has found every feature the `avx512` build is compiled
                // for, in the CPU and enabled by the operating system.
                return unsafe { avx512::#name(#(#args),*) };
            }
            portable::#name(#(#args),*)
        }
    }
}

/// The public function of one computed by lanes: the lanes build where the CPU has AVX-512 (on
/// an AVX-512 target, always), the portable one elsewhere.
fn lanes_dispatcher(f: &FunctionCode<'_>) -> TokenStream {
    let (name, params, args, ret) = (f.name(), f.parameters(), f.arguments(), f.return_type());
    let text = format!(
        "{}\n\nRuns the build computed by lanes where the CPU has AVX-512 (see [`runs_avx512`]), \
         [`portable::{name}`] elsewhere: the same derivatives within rounding (the two take their \
         operations in different orders).",
        f.docs()
    );
    let (docs, q, when, target) = (doc(&text), quiet_code(), dispatching(), avx512_target());
    quote! {
        #docs
        #q
        #[allow(unsafe_code)]
        #[inline]
        pub fn #name(#(#params),*) -> #ret {
            // SAFETY: the target has every feature the `lanes` build is compiled for.
            #[cfg(#target)]
            let value = unsafe { lanes::#name(#(#args),*) };
            #[cfg(not(#target))]
            let value = {
                #[cfg(#when)]
                if cpu::avx512() {
                    // SAFETY: `cpu::avx512` has found every feature the `lanes` build is compiled
                    // for, in the CPU and enabled by the operating system.
                    return unsafe { lanes::#name(#(#args),*) };
                }
                portable::#name(#(#args),*)
            };
            value
        }
    }
}

/// The build computed by lanes, for AVX-512.
fn lanes_build(f: &FunctionCode<'_>) -> TokenStream {
    let (name, params, ret, body, q) = (f.name(), f.parameters(), f.return_type(), f.lanes_body(), quiet_code());
    quote! {
        #q
        #[target_feature(enable = #AVX512_FEATURES)]
        pub(super) fn #name(#(#params),*) -> #ret {
            #body
        }
    }
}

fn kernel(f: &FunctionCode<'_>) -> TokenStream {
    let (name, params, ret, body, q) = (f.name(), f.parameters(), f.return_type(), f.body(), quiet_code());
    quote! {
        #q
        #[inline(always)]
        pub(super) fn #name(#(#params),*) -> #ret {
            #body
        }
    }
}

fn portable(f: &FunctionCode<'_>) -> TokenStream {
    let name = f.name();
    let docs = doc(&format!("[`{name}`](super::{name}) built for the compilation target alone."));
    calling_kernel(f, docs, quote!(#[inline] pub))
}

fn avx512_wrapper(f: &FunctionCode<'_>) -> TokenStream {
    calling_kernel(f, TokenStream::new(), quote!(#[target_feature(enable = #AVX512_FEATURES)] pub(super)))
}

/// A function that passes its arguments on to its kernel; `head` holds its attributes and
/// visibility.
fn calling_kernel(f: &FunctionCode<'_>, docs: TokenStream, head: TokenStream) -> TokenStream {
    let (name, params, args, ret, q) = (f.name(), f.parameters(), f.arguments(), f.return_type(), quiet_code());
    quote! {
        #docs
        #q
        #head fn #name(#(#params),*) -> #ret {
            kernel::#name(#(#args),*)
        }
    }
}

/// `runs_avx512()` and the `cpu` module.
fn detection() -> TokenStream {
    let (when, q) = (dispatching(), quiet_code());
    quote! {
        /// Whether this module's functions run their AVX-512 build on this CPU: detected at the
        /// first call (CPUID, and XGETBV for the operating system's support), then cached.
        /// Always true in a build for a target with AVX-512 (`-C target-cpu=native` on such a
        /// CPU), always false off x86-64.
        #q
        #[inline]
        pub fn runs_avx512() -> bool {
            #[cfg(#when)]
            let on = cpu::avx512();
            #[cfg(not(#when))]
            let on = cfg!(target_arch = "x86_64");
            on
        }
        /// AVX-512 detection without `std` (whose `is_x86_feature_detected!` does the same).
        #q
        #[cfg(#when)]
        #[allow(unsafe_code)]
        mod cpu {
            use core::arch::x86_64::{__cpuid, __cpuid_count, _xgetbv};
            use core::sync::atomic::{AtomicU8, Ordering};

            const UNKNOWN: u8 = 0;
            const ABSENT: u8 = 1;
            const PRESENT: u8 = 2;
            static AVX512: AtomicU8 = AtomicU8::new(UNKNOWN);

            /// Whether the CPU has AVX-512 F, VL, DQ and BW and the operating system saves their
            /// registers.
            #[inline]
            pub fn avx512() -> bool {
                match AVX512.load(Ordering::Relaxed) {
                    UNKNOWN => detect(),
                    state => state == PRESENT,
                }
            }

            /// Racing threads find the same answer: the order of their stores does not matter.
            #[cold]
            #[inline(never)]
            fn detect() -> bool {
                let present = supported();
                AVX512.store(if present { PRESENT } else { ABSENT }, Ordering::Relaxed);
                present
            }

            fn supported() -> bool {
                // CPUID leaf 1, ECX: the operating system has enabled XGETBV.
                const OSXSAVE: u32 = 1 << 27;
                // CPUID leaf 7, EBX: AVX-512 F (16), DQ (17), BW (30) and VL (31).
                const FEATURES: u32 = (1 << 16) | (1 << 17) | (1 << 30) | (1 << 31);
                // XCR0: the SSE (1) and AVX (2) registers, AVX-512's opmasks (5), the upper
                // halves of zmm0-15 (6) and zmm16-31 (7), all saved by the operating system.
                const STATES: u64 = (1 << 1) | (1 << 2) | (1 << 5) | (1 << 6) | (1 << 7);
                if __cpuid(0).eax < 7 || __cpuid(1).ecx & OSXSAVE == 0 {
                    return false;
                }
                // SAFETY: XGETBV exists and is enabled: CPUID said OSXSAVE.
                let xcr0 = unsafe { _xgetbv(0) };
                xcr0 & STATES == STATES && __cpuid_count(7, 0).ebx & FEATURES == FEATURES
            }
        }
    }
}
