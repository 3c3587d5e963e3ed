//! From a validated robot to the generated module's source and its report. The
//! [`catalogue`] says what a module contains and which backend builds each function: the
//! [`akb`] backend (Symbolica: derive, combine constants, Horner form) for A, B, C and g, the
//! [`fused`] backend (symbolic execution of the recursive algorithms on the expression graph)
//! for the per-cycle functions. The [`crate::emit`] stage writes the Rust. This module only
//! assembles.

pub mod akb;
pub mod catalogue;
pub mod constant_table;
pub mod fused;
pub mod report;

pub use crate::error::GenerateError;
pub use report::{AKB_TOTAL, ConstantReport, FunctionReport, Report, TermCounts};

use crate::emit::{self, FunctionCode, Naming};
use crate::graph::Id;
use crate::model::Robot;
use akb::Akb;
use catalogue::{Backend, FUNCTIONS, STRUCTS};
use constant_table::ConstantTable;
use fused::Fused;
use quote::quote;
use std::time::Instant;

/// Generated source and report.
#[derive(Clone, Debug)]
pub struct Generated {
    pub code: String,
    pub report: Report,
}

/// Generates the module for `robot`; `source` names the table in the header.
///
/// The robot is validated first (a robot built in code may hold anything). The Symbolica work
/// runs on a worker thread, so this may be called from any thread (see [`crate::symbolic::worker`]).
pub fn generate(robot: &Robot, source: &str) -> Result<Generated, GenerateError> {
    robot.validate().map_err(GenerateError::Invalid)?;
    let start = Instant::now();
    let akb = akb::build(robot)?;
    let fused = Fused::build(robot);
    let table = constant_table(robot, &akb, &fused);
    let names: Vec<String> = table.slots.iter().map(|s| s.name.clone()).collect();
    let joint_angles = crate::symbolic::joint_angles(robot);
    let functions: Vec<FunctionCode> = FUNCTIONS
        .iter()
        .map(|spec| {
            let (graph, angles) = match spec.backend {
                Backend::Akb => (&akb.graph, &akb.angles),
                Backend::Fused => (&fused.graph, &joint_angles),
            };
            let outputs = outputs(spec, &akb, &fused);
            FunctionCode { spec, graph, outputs, naming: Naming { angles, constants: &names }, dof: robot.dof() }
        })
        .collect();
    let code = module_code(robot, source, &table, &functions)?;
    let mut report = report::build(robot, &akb, &table, &functions);
    report.generation_seconds = start.elapsed().as_secs_f64();
    Ok(Generated { code, report })
}

/// The constants of both backends: the AKB's combined constants and variants (whose slots the
/// AKB graph reads), then the standard parameters the fused graph reads.
fn constant_table(robot: &Robot, akb: &Akb, fused: &Fused) -> ConstantTable {
    let mut table = ConstantTable { slots: akb.slots.clone(), checks: Vec::new() };
    for check in &akb.vanished {
        table.add_check(check.clone());
    }
    table.add_standard(&fused.standard, &crate::parameters::values(robot));
    table
}

/// A function's outputs: its quantities' nodes, in the order of its value's shape.
fn outputs(spec: &catalogue::Function, akb: &Akb, fused: &Fused) -> Vec<Id> {
    let quantity = |name: &str| match spec.backend {
        Backend::Akb => akb.quantity(name).map(<[Id]>::to_vec),
        Backend::Fused => fused.quantity(name),
    };
    // The catalogue names only quantities its backend builds (a unit test checks every one).
    spec.value.quantities().into_iter().flat_map(|q| quantity(q).unwrap_or_default()).collect()
}

fn module_code(robot: &Robot, source: &str, table: &ConstantTable, functions: &[FunctionCode]) -> Result<String, GenerateError> {
    let header = emit::header_items(&robot.name, source, robot.dof());
    let structs = STRUCTS.iter().map(|s| emit::struct_item(s));
    let constants = emit::constants_items(robot, table);
    let items = functions.iter().map(emit::function_item);
    Ok(emit::format(quote!(#header #(#structs)* #constants #(#items)*))?)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every quantity the catalogue names has a producer with as many outputs as its shape.
    #[test]
    fn every_function_gets_its_outputs() {
        for (name, robot) in crate::fleet::tables().into_iter().filter(|(n, _)| n == "planar-2r.toml" || n == "scara.toml") {
            let (akb, fused) = (akb::build(&robot).unwrap(), Fused::build(&robot));
            for f in &FUNCTIONS {
                assert_eq!(outputs(f, &akb, &fused).len(), f.value.len(robot.dof()), "{name}: {}", f.name);
            }
        }
    }
}
