//! Generates `OUT_DIR/arm.rs` from `arm.toml`; editing the table regenerates it.
#![deny(warnings)]

fn main() {
    if let Err(e) = codegen::Builder::new().table("arm.toml").generate() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
