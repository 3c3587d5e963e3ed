//! How the generator's cost grows: derivation and generation time and operation counts for
//! synthetic chains of 2 to 12 joints, axis-aligned and twisted (`model::synthetic`), as a
//! Markdown table on stdout (the README's). B is the Coriolis matrix (DOF x PAIRS), C the
//! centrifugal one. Symbolica's banner goes to stdout too, so redirect
//! and keep the table's lines:
//! `cargo run --release --example scaling | grep '^|'`.

use codegen::generate::generate;
use codegen::model::{Robot, synthetic};

fn main() {
    println!("| joints | frames | AKB expansion | derivation s | generation s | A | B | C | g | `dynamics` | `all` |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    for n in 2..=12 {
        for twisted in [false, true] {
            let robot = Robot::from_toml_str(&synthetic::chain_table(n, twisted)).expect("a valid table").robot;
            let generated = generate(&robot, "synthetic chain").expect("generation succeeds");
            let r = &generated.report;
            let ops = |name: &str| r.functions.iter().find(|f| f.name == name).map_or(0, |f| f.operations);
            // Past its budget the expansion stops early: its time is in the generation's.
            let (akb, derivation) =
                if r.akb == "derived" { ("used", format!("{:.2}", r.derivation_seconds)) } else { ("over budget", "-".to_string()) };
            println!(
                "| {n} | {} | {akb} | {derivation} | {:.2} | {} | {} | {} | {} | {} | {} |",
                if twisted { "twisted" } else { "aligned" },
                r.generation_seconds,
                ops("mass_matrix"),
                ops("coriolis_matrix"),
                ops("centrifugal_matrix"),
                ops("gravity"),
                ops("dynamics"),
                ops("all"),
            );
        }
    }
}
