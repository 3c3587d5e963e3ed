//! Names in generated code, all in one place: trigonometric values, temporaries, fields.

use proc_macro2::Ident;
use quote::format_ident;

/// `s23` / `c23` for the sine or cosine of the angle that sums `joints` (from 0); joints from
/// 10 on are separated by underscores (`s9_10`).
pub fn trig(prefix: &str, joints: &[usize]) -> Ident {
    let separator = if joints.iter().any(|&j| j >= 9) { "_" } else { "" };
    let digits: Vec<String> = joints.iter().map(|j| (j + 1).to_string()).collect();
    format_ident!("{}{}", prefix, digits.join(separator))
}

/// The `n`-th temporary of a function body: `t0`, `t1`, ... in evaluation order.
pub fn temporary(n: usize) -> Ident {
    format_ident!("t{}", n)
}

/// The `k`-th scalar a function computed by lanes binds for its vector operations: `x0`, `x1`, ...
pub fn lane_scalar(k: usize) -> Ident {
    format_ident!("x{}", k)
}

/// Vector `j` of lane program `p`: `v0_0`, `v0_1`, ...
pub fn vector(p: usize, j: usize) -> Ident {
    format_ident!("v{}_{}", p, j)
}

/// The lanes of vector `j` of lane program `p` as an array: `a0_3`.
pub fn vector_lanes(p: usize, j: usize) -> Ident {
    format_ident!("a{}_{}", p, j)
}

/// A field of the generated `Constants` struct (a combined constant `k3`, a variant `k3_1`, a
/// standard parameter `ixx2`).
pub fn field(name: &str) -> Ident {
    format_ident!("{}", name)
}

/// The module name of a table file: its stem as a Rust identifier (`puma560-akb` -> `puma560_akb`).
///
/// ```
/// assert_eq!(codegen::emit::ident::module(std::path::Path::new("robots/puma560-akb.toml")), "puma560_akb");
/// assert_eq!(codegen::emit::ident::module(std::path::Path::new("7dof.urdf")), "r7dof");
/// ```
pub fn module(path: &std::path::Path) -> String {
    let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let mut name: String = stem.chars().map(|c| if c.is_ascii_alphanumeric() { c.to_ascii_lowercase() } else { '_' }).collect();
    if name.is_empty() || name.starts_with(|c: char| c.is_ascii_digit()) {
        name.insert(0, 'r');
    }
    name
}

/// A controller model type's name for a module: `puma560_akb` -> `Puma560Akb`.
///
/// ```
/// assert_eq!(codegen::emit::ident::type_name("puma560_akb"), "Puma560Akb");
/// ```
pub fn type_name(module: &str) -> String {
    module.split('_').filter(|w| !w.is_empty()).map(|w| w[..1].to_ascii_uppercase() + &w[1..]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trig_names() {
        assert_eq!(trig("s", &[1, 2]).to_string(), "s23");
        assert_eq!(trig("c", &[8, 9]).to_string(), "c9_10");
    }
}
