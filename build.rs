//! Generates the test fleet: every table in `robots/` becomes a module of `js10::fleet`, so that
//! the tests and the CLI can evaluate each robot's generated code.

use std::fmt::Write as _;
use std::path::PathBuf;

fn main() {
    println!("cargo:rerun-if-changed=robots");
    let mut tables: Vec<PathBuf> = std::fs::read_dir("robots")
        .expect("robots/ holds the fleet's tables")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml" || x == "urdf"))
        .collect();
    tables.sort();
    // The long functions run their AVX-512 build where the CPU has it, as `js10-dynamics`'s do.
    let builder = tables.iter().fold(codegen::Builder::new().cpu_dispatch(true), |b, t| b.table(t));
    let outputs = match builder.generate() {
        Ok(o) => o,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    };
    let mut fleet = String::from("// The fleet's generated modules (written by build.rs).\n");
    for (t, o) in tables.iter().zip(&outputs) {
        writeln!(fleet, "#[doc = \"Generated from `{}`.\"]", t.display()).unwrap();
        writeln!(fleet, "pub mod {} {{ include!(concat!(env!(\"OUT_DIR\"), \"/{}.rs\")); }}", o.module, o.module).unwrap();
    }
    // One controller model type per robot (`Puma560Akb`, ...), evaluated by its fused `all()`.
    for (t, o) in tables.iter().zip(&outputs) {
        let camel: String = o.module.split('_').map(|w| w[..1].to_ascii_uppercase() + &w[1..]).collect();
        writeln!(
            fleet,
            "controller::generated_robot!(\n    #[doc = \"The controller's model of `{}`: its generated code with its combined constants.\"]\n    pub struct {camel} for crate::fleet::{}\n);",
            t.display(),
            o.module
        )
        .unwrap();
    }
    // A dispatcher from a robot's name (`js10` or a table's file stem) to its module.
    fleet.push_str(
        "/// Runs `$body` with `$m` naming the generated module of robot `$name`, or `$otherwise`.\n\
         #[macro_export]\nmacro_rules! with_generated_robot {\n    ($name:expr, $m:ident => $body:expr, _ => $otherwise:expr) => {\n        match $name {\n            \"js10\" => { use ::js10_dynamics as $m; $body }\n",
    );
    for (t, o) in tables.iter().zip(&outputs) {
        let stem = t.file_stem().unwrap().to_string_lossy();
        writeln!(fleet, "            \"{stem}\" => {{ use $crate::fleet::{} as $m; $body }}", o.module).unwrap();
    }
    fleet.push_str("            _ => $otherwise,\n        }\n    };\n}\n");
    let names: Vec<String> = std::iter::once("\"js10\"".to_string())
        .chain(tables.iter().map(|t| format!("{:?}", t.file_stem().unwrap().to_string_lossy())))
        .collect();
    writeln!(
        fleet,
        "/// Every robot with generated code: `js10` and the fleet's table stems.\npub const ROBOTS: &[&str] = &[{}];",
        names.join(", ")
    )
    .unwrap();
    let out = PathBuf::from(std::env::var_os("OUT_DIR").unwrap());
    std::fs::write(out.join("fleet.rs"), fleet).unwrap();
    js10_terms(&out);
}

/// The JS-10's A, B, C and g as terms (`codegen::generate::prune::TermTable`), for the CLI's
/// `simulate motion --prune`, which prunes them at run time without the symbolic derivation.
fn js10_terms(out: &std::path::Path) {
    let table = "js10-dynamics/js10.toml";
    println!("cargo:rerun-if-changed={table}");
    let fail = |e: String| -> ! {
        eprintln!("error: {table}: {e}");
        std::process::exit(1);
    };
    let robot = codegen::model::Robot::from_path(table).unwrap_or_else(|e| fail(e.to_string())).robot;
    let akb = match codegen::generate::akb::build(&robot) {
        Ok(Ok(akb)) => akb,
        Ok(Err(over)) => fail(over.to_string()),
        Err(e) => fail(e.to_string()),
    };
    let json = serde_json::to_string(&akb.table).unwrap_or_else(|e| fail(e.to_string()));
    std::fs::write(out.join("js10_terms.json"), json).unwrap();
}
