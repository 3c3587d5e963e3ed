//! What the generator reports about one robot (written as JSON next to the code).

use super::catalogue::Backend;
use crate::graph::OpCount;
use serde::Serialize;

/// The report of one generated module.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    pub robot: String,
    pub dof: usize,
    /// Wall time of the symbolic derivation (both trigonometric bases) and of the whole
    /// generation, seconds.
    pub derivation_seconds: f64,
    pub generation_seconds: f64,
    /// The trigonometric basis of the AKB functions: `"angle sums"` (s23 = sin(q2 + q3) for
    /// parallel axes) or `"joint angles"`.
    pub basis: &'static str,
    /// `"derived"`, or why the AKB expansion was given up (then the fused backend builds every
    /// function).
    pub akb: String,
    pub functions: Vec<FunctionReport>,
    /// The two ways to `forward_dynamics` and their run-time operations; the generated function
    /// takes the fewer.
    pub forward_dynamics_methods: super::fused::ForwardDynamicsMethods,
    /// Trigonometric-monomial terms of the AKB forms (after combining, zeros removed).
    pub terms: TermCounts,
    pub constants: Vec<ConstantReport>,
    /// Terms that vanished because their combined constant is exactly zero for the table.
    pub vanished_terms: usize,
    /// The base parameters, in the order of the regressor's columns: name, formula in the
    /// standard parameters, value for the table.
    pub base_parameters: Vec<ConstantReport>,
    /// The pruning and its certified bounds, when the module was generated pruned
    /// ([`super::Options::prune`]); absent for an exact module.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pruning: Option<super::prune::PruningReport>,
}

/// Operation counts of one function, and the backend that produced it.
#[derive(Clone, Debug, Serialize)]
pub struct FunctionReport {
    pub name: String,
    /// `None` for a count over several functions (see [`AKB_TOTAL`]).
    pub backend: Option<Backend>,
    pub operations: usize,
    /// The longest chain of dependent operations (the sines and cosines, and the constants'
    /// precomputed parts, at depth zero): where it is long beside `operations`, the function's
    /// time is bounded by the chain's latency rather than by how many operations the processor
    /// runs at once.
    pub depth: usize,
    #[serde(flatten)]
    pub counts: OpCount,
    /// The build computed by lanes, where the function has one (CPU dispatch on, and fewer
    /// operations than the scalar code's): it runs where the CPU has AVX-512.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lanes: Option<LanesReport>,
}

/// What one call of a function's lanes build costs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct LanesReport {
    /// Scalar operations: the primal values and the factors the vector operations read.
    pub scalar_operations: usize,
    /// Eight-lane vector instructions (a fused multiply-add counted once).
    pub vector_operations: usize,
}

#[derive(Clone, Debug, Default, Serialize)]
pub struct TermCounts {
    pub mass_matrix: usize,
    pub coriolis: usize,
    pub centrifugal: usize,
    pub gravity: usize,
}

#[derive(Clone, Debug, Serialize)]
pub struct ConstantReport {
    pub name: String,
    pub formula: String,
    pub value: f64,
}

/// The report's name for A, B, C and g evaluated together, shared subexpressions counted once.
pub const AKB_TOTAL: &str = "mass_matrix+coriolis_matrix+centrifugal_matrix+gravity";

impl Report {
    pub fn function(&self, name: &str) -> Option<&FunctionReport> {
        self.functions.iter().find(|f| f.name == name)
    }

    /// The report as JSON without its timings, which differ from run to run (for comparisons).
    pub fn to_json_without_timings(&self) -> serde_json::Value {
        let mut value = serde_json::to_value(self).unwrap_or_default();
        if let Some(map) = value.as_object_mut() {
            map.remove("derivation_seconds");
            map.remove("generation_seconds");
        }
        value
    }
}

/// The report of a module from its parts.
pub(super) fn build(
    robot: &crate::model::Robot,
    akb: &super::Akb,
    table: &super::ConstantTable,
    functions: &[crate::emit::FunctionCode],
    fused: &super::Fused,
) -> Report {
    let mut reports: Vec<FunctionReport> = functions
        .iter()
        .map(|f| {
            let counts = f.counts();
            FunctionReport {
                name: f.spec.name.to_string(),
                backend: Some(f.backend),
                operations: counts.arithmetic(),
                depth: f.depth(),
                counts,
                lanes: f
                    .lane_counts()
                    .map(|(scalar, vector)| LanesReport { scalar_operations: scalar.arithmetic(), vector_operations: vector }),
            }
        })
        .collect();
    if akb.is_available() {
        let outputs = akb.outputs();
        let total = akb.graph.count(&outputs);
        let depth = akb.graph.depth(&outputs);
        reports.push(FunctionReport {
            name: AKB_TOTAL.to_string(),
            backend: None,
            operations: total.arithmetic(),
            depth,
            counts: total,
            lanes: None,
        });
    }
    let combined = table.slots.iter().filter(|s| matches!(s.formula, super::constant_table::Formula::Linear(_)));
    Report {
        robot: robot.name.clone(),
        dof: robot.dof(),
        derivation_seconds: akb.derivation_seconds,
        generation_seconds: 0.0,
        basis: if akb.angles.iter().any(|a| a.len() > 1) { "angle sums" } else { "joint angles" },
        akb: String::new(),
        functions: reports,
        terms: akb.terms.clone(),
        constants: combined.map(|s| ConstantReport { name: s.name.clone(), formula: s.formula_text.clone(), value: s.value }).collect(),
        vanished_terms: akb.vanished_terms,
        forward_dynamics_methods: fused.forward_dynamics_methods,
        base_parameters: fused
            .base
            .parameters
            .iter()
            .map(|b| ConstantReport { name: b.name.clone(), formula: b.formula.clone(), value: b.value })
            .collect(),
        pruning: None,
    }
}
