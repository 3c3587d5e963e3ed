//! Generates the JS-10's dynamics from `js10.toml` into OUT_DIR/js10.rs. Editing the table
//! regenerates them on the next build; an invalid table fails the build with its message. The long
//! functions are built for AVX-512 too, chosen at run time (`cpu_dispatch`).

fn main() {
    if let Err(e) = codegen::Builder::new().table("js10.toml").cpu_dispatch(true).generate() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
