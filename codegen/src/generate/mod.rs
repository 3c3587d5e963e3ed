//! From a validated robot to the generated module's source and its report. The
//! [`catalogue`] says what a module contains and which backends can build each function: the
//! [`akb`] backend (Symbolica: derive, combine constants, Horner form) for A, B, C and g, the
//! [`fused`] backend (symbolic execution of the recursive algorithms on the expression graph)
//! for every function. Where both can, the shorter code wins. The [`crate::emit`] stage writes
//! the Rust. This module only assembles.

pub mod akb;
pub mod base;
pub mod catalogue;
pub mod constant_table;
pub mod fused;
pub mod prune;
pub mod report;

pub use crate::emit::dispatch::CPU_DISPATCH_MIN_OPERATIONS;
pub use crate::error::GenerateError;
pub use fused::ForwardDynamicsMethods;
pub use report::{AKB_TOTAL, ConstantReport, FunctionReport, Report, TermCounts};

use crate::emit::{self, Derived, FunctionCode, Naming, Parameters};
use crate::graph::lanes::LaneFunction;
use crate::graph::{Graph, Id};
use crate::model::Robot;
use akb::Akb;
use base::BaseParameters;
use catalogue::{Backend, FUNCTIONS, Function, STRUCTS, Sizes};
use constant_table::{ConstantTable, Formula, Slot};
use fused::Fused;
use quote::quote;
use std::collections::{HashMap, HashSet};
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
    generate_with(robot, source, &Options::default())
}

/// How to generate (see [`generate_with`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Options {
    /// Significance pruning of A, B, C and g at this tolerance, a fraction in `[0, 1)` (see
    /// [`prune`]); `None`: exact.
    pub prune: Option<f64>,
    /// Run-time CPU dispatch of the functions of at least this many operations: built for the
    /// target and for AVX-512 as well, the build chosen at run time (see [`crate::emit::dispatch`];
    /// [`CPU_DISPATCH_MIN_OPERATIONS`] is where it starts to pay). `None`: one build of each
    /// function, no `unsafe` in the module.
    pub cpu_dispatch: Option<usize>,
}

/// [`generate`] with options: with `prune`, the AKB forms of A, B, C and g drop the terms
/// [`prune::prune`] finds insignificant, the report's `pruning` gives the certified bounds and
/// the functions' docs say what was dropped.
pub fn generate_with(robot: &Robot, source: &str, options: &Options) -> Result<Generated, GenerateError> {
    robot.check_size(crate::model::Purpose::Generate).map_err(GenerateError::TooLarge)?;
    robot.validate().map_err(GenerateError::Invalid)?;
    let start = Instant::now();
    let (akb, akb_stopped) = match akb::build_with(robot, options.prune)? {
        Ok(akb) => (akb, None),
        Err(over) => (Akb::unavailable(), Some(over)),
    };
    let fused = Fused::build(robot);
    let plan = Plan::new(&akb, &fused, options.cpu_dispatch);
    let table = constant_table(robot, &akb, &fused, &plan);
    let names: Vec<String> = table.slots.iter().map(|s| s.name.clone()).collect();
    let joint_angles = crate::symbolic::joint_angles(robot);
    let sizes = Sizes { dof: robot.dof(), base: fused.base.len() };
    let none = HashMap::new();
    let backends: [Option<Backend>; 4] =
        std::array::from_fn(|q| FUNCTIONS.iter().zip(&plan.choices).find(|(f, _)| f.name == prune::QUANTITIES[q]).map(|(_, (b, _))| *b));
    let pruning = akb.pruning.as_ref().map(|p| p.report(&akb.table, backends));
    let functions: Vec<FunctionCode> = FUNCTIONS
        .iter()
        .zip(&plan.choices)
        .zip(&plan.lanes)
        .map(|((spec, (backend, outputs)), &lanes)| {
            let (graph, angles, precomputed) = match backend {
                Backend::Akb => (&akb.graph, &akb.angles, &none),
                Backend::Fused => (&fused.graph, &joint_angles, &plan.precomputed),
            };
            let naming = Naming { angles, constants: &names, precomputed, parameters: Parameters::Fields };
            let note = pruning.as_ref().map(|p| pruning_note(p, spec.name, *backend));
            FunctionCode { spec, graph, outputs: outputs.clone(), naming, backend: *backend, sizes, note, lanes }
        })
        .collect();
    let derived = Derived { graph: &fused.graph, nodes: &plan.derived };
    let items = match options.cpu_dispatch {
        Some(min_operations) => emit::dispatched_items(&functions, min_operations),
        None => functions.iter().map(emit::function_item).collect(),
    };
    // The `Lanes` vector, where a function is computed by lanes.
    let lanes = functions.iter().any(|f| f.lanes.is_some()).then(emit::lanes_items);
    let code = module_code(robot, source, sizes, &table, &derived, quote!(#items #lanes), &fused.base)?;
    let mut report = report::build(robot, &akb, &table, &functions, &fused);
    report.pruning = pruning;
    report.akb = akb_stopped.map_or_else(|| "derived".to_string(), |over| format!("not used: {over}"));
    report.generation_seconds = start.elapsed().as_secs_f64();
    Ok(Generated { code, report })
}

/// The line a pruned module's function gets in its docs: what was dropped and the bound, or that
/// it is exact.
fn pruning_note(p: &prune::PruningReport, name: &str, backend: Backend) -> String {
    let percent = p.tolerance * 100.0;
    match p.functions.iter().find(|f| f.name == name) {
        Some(f) if backend == Backend::Akb => format!(
            "Pruned at {percent} %: {} of {} terms dropped; certified |error| <= {:.3e} per element over the joint-limit box \
             (every element's bound is in the report).",
            f.dropped_terms,
            f.dropped_terms + f.kept_terms,
            f.max_error_bound
        ),
        Some(_) => format!("Exact (pruning at {percent} % kept the recursive algorithms' code, which is shorter)."),
        None => format!("Exact: pruning at {percent} % applies to the AKB forms of A, B, C and g only."),
    }
}

/// Which backend builds each function, and what the fused functions precompute.
struct Plan<'a> {
    /// Per catalogue function: its backend and its outputs there.
    choices: Vec<(Backend, Vec<Id>)>,
    /// Per catalogue function: its lanes build, where it has one.
    lanes: Vec<Option<&'a LaneFunction>>,
    /// The fused graph's parameter-only nodes that run-time code reads, in evaluation order.
    derived: Vec<Id>,
    /// The same, by their `Constants` field.
    precomputed: HashMap<Id, String>,
}

impl<'a> Plan<'a> {
    /// With CPU dispatch (`Options::cpu_dispatch`), the dispatched functions that lanes compute
    /// in fewer operations than scalar code get a lanes build.
    fn new(akb: &Akb, fused: &'a Fused, cpu_dispatch: Option<usize>) -> Plan<'a> {
        let choices: Vec<(Backend, Vec<Id>)> = FUNCTIONS.iter().map(|f| choose(f, akb, fused)).collect();
        let lanes = FUNCTIONS
            .iter()
            .zip(&choices)
            .map(|(f, (backend, outputs))| {
                let min = cpu_dispatch?;
                let by_lanes = fused.lanes(f.name).filter(|_| *backend == Backend::Fused)?;
                let scalar = runtime_operations(&fused.graph, outputs);
                let vector = fused::lanes_operations(&fused.graph, by_lanes);
                (scalar >= min && vector < scalar).then_some(by_lanes)
            })
            .collect();
        let mut plan = Plan { choices, lanes, derived: Vec::new(), precomputed: HashMap::new() };
        plan.derived = fused.graph.parameter_frontier(&plan.fused_outputs());
        plan.precomputed = plan.derived.iter().enumerate().map(|(k, &id)| (id, format!("d{k}"))).collect();
        plan
    }

    /// Every node the fused functions' code reads: their outputs, and the scalars of their lanes.
    fn fused_outputs(&self) -> Vec<Id> {
        let outputs = self.choices.iter().filter(|(b, _)| *b == Backend::Fused).flat_map(|(_, o)| o.iter().copied());
        outputs.chain(self.lanes.iter().flatten().flat_map(|f| f.scalars())).collect()
    }
}

/// The backend whose code for `f` takes the fewest run-time operations (ties: the first listed).
fn choose(f: &Function, akb: &Akb, fused: &Fused) -> (Backend, Vec<Id>) {
    let cost = |backend: Backend, outputs: &[Id]| match backend {
        Backend::Akb => akb.graph.count(outputs).arithmetic(),
        Backend::Fused => runtime_operations(&fused.graph, outputs),
    };
    let available = f.backends.iter().filter(|&&b| b != Backend::Akb || akb.is_available());
    let candidates = available.map(|&b| (b, outputs(f, b, akb, fused)));
    let mut best: Option<(usize, Backend, Vec<Id>)> = None;
    for (backend, outs) in candidates {
        let c = cost(backend, &outs);
        if best.as_ref().is_none_or(|(bc, _, _)| c < *bc) {
            best = Some((c, backend, outs));
        }
    }
    best.map_or((Backend::Fused, Vec::new()), |(_, b, o)| (b, o))
}

/// Run-time operations of fused outputs when their parameter-only parts are precomputed.
fn runtime_operations(g: &Graph, outputs: &[Id]) -> usize {
    let given: HashSet<Id> = g.parameter_frontier(outputs).into_iter().collect();
    g.count_given(outputs, &given).arithmetic()
}

/// A function's outputs in a backend: its quantities' nodes, in the order of its value's shape.
fn outputs(spec: &Function, backend: Backend, akb: &Akb, fused: &Fused) -> Vec<Id> {
    let quantity = |name: &str| match backend {
        Backend::Akb => akb.quantity(name).map(<[Id]>::to_vec),
        Backend::Fused => fused.quantity(name),
    };
    // The catalogue names only quantities its backends build (a unit test checks every one).
    spec.value.quantities().into_iter().flat_map(|q| quantity(q).unwrap_or_default()).collect()
}

/// The constants: the AKB's combined constants and variants (whose slots the AKB graph reads),
/// the standard parameters the fused functions read at run time, and their precomputed nodes.
fn constant_table(robot: &Robot, akb: &Akb, fused: &Fused, plan: &Plan) -> ConstantTable {
    let mut table = ConstantTable { slots: akb.slots.clone(), checks: Vec::new() };
    for check in &akb.vanished {
        table.add_check(check.clone());
    }
    let values = crate::parameters::values(robot);
    let fields = parameters_read(fused, plan);
    table.add_standard(&fields, &values, &fused.live);
    let input = |i: crate::graph::Input| match i {
        crate::graph::Input::Parameter(p) => values[p],
        _ => f64::NAN,
    };
    let derived_values = fused.graph.eval(&plan.derived, &input);
    for (k, (&id, value)) in plan.derived.iter().zip(derived_values).enumerate() {
        let formula_text = emit::formula_text(&fused.graph, id);
        table.slots.push(Slot { name: format!("d{k}"), formula_text, value, formula: Formula::Derived(k) });
    }
    table
}

/// The standard parameters that fused run-time code reads directly (not through a precomputed node).
fn parameters_read(fused: &Fused, plan: &Plan) -> Vec<usize> {
    let outputs = plan.fused_outputs();
    let given: HashSet<Id> = plan.precomputed.keys().copied().collect();
    let mut read: Vec<usize> = fused
        .graph
        .reachable_given(&outputs, &given)
        .into_iter()
        .filter(|id| !given.contains(id))
        .filter_map(|id| match fused.graph.node(id) {
            crate::graph::Node::Input(crate::graph::Input::Parameter(p)) => Some(p),
            _ => None,
        })
        .collect();
    read.sort();
    read
}

fn module_code(
    robot: &Robot,
    source: &str,
    sizes: Sizes,
    table: &ConstantTable,
    derived: &Derived,
    functions: proc_macro2::TokenStream,
    base: &BaseParameters,
) -> Result<String, GenerateError> {
    let header = emit::header_items(&robot.name, source, sizes);
    let structs = STRUCTS.iter().map(|s| emit::struct_item(s));
    let constants = emit::constants_items(robot, table, derived, base);
    let trig = emit::trig_items();
    Ok(emit::format(quote!(#header #(#structs)* #constants #functions #trig))?)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every quantity the catalogue names has a producer with as many outputs as its shape.
    #[test]
    fn every_function_gets_its_outputs() {
        for (name, robot) in crate::fleet::tables().into_iter().filter(|(n, _)| n == "planar-2r.toml" || n == "scara.toml") {
            let (akb, fused) = (akb::build(&robot).unwrap().unwrap(), Fused::build(&robot));
            for f in &FUNCTIONS {
                for &backend in f.backends {
                    let sizes = Sizes { dof: robot.dof(), base: fused.base.len() };
                    assert_eq!(outputs(f, backend, &akb, &fused).len(), f.value.len(sizes), "{name}: {} by {backend:?}", f.name);
                }
            }
        }
    }
}
