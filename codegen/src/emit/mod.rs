//! Rust emission: a generated module's items from the catalogue, the backends' graphs and the
//! constant table. Allocation-free, panic-free, `no_std` code (`libm` for sin/cos).
//!
//! The module is built with `quote`, parsed back with `syn` (proof that it is valid Rust) and
//! formatted with `prettyplease`; everything iterates in a fixed order, so the same table gives
//! byte-identical output. Every item carries the attributes that keep a user's build quiet when
//! the module is included in a crate that uses only part of it.

mod constants;
pub mod expr;
mod function;
pub mod ident;
mod items;

pub use constants::{Derived, constants_items};
pub use expr::{Naming, Parameters, body, f64_tokens, formula_text, index};
pub use function::{FunctionCode, function_item};
pub use items::{header_items, struct_item};

use proc_macro2::TokenStream;
use quote::quote;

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
