//! Generates the JS-10's dynamics from `js10.toml` into OUT_DIR/js10.rs. Editing the table
//! regenerates them on the next build; an invalid table fails the build with its message.

fn main() {
    if let Err(e) = codegen::Builder::new().table("js10.toml").generate() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
