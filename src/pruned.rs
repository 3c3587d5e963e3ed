//! The JS-10 with a pruned model in the controller (`js10 simulate motion --prune`): A, b and g
//! from the kept terms of its AKB forms ([`codegen::generate::prune`]), pruned at run time from
//! the terms `build.rs` derived; the kinematics from the exact generated code.

use codegen::generate::prune::{PruneError, Pruning, TermModel, TermTable};
use controller::{CycleState, Js10, RobotDynamics};
use nalgebra::{SMatrix, SVector};

/// Every term of the JS-10's A, B, C and g, as `build.rs` derived them from `js10.toml`.
pub fn js10_terms() -> TermTable {
    // Written by build.rs with serde_json from the same type: it parses.
    serde_json::from_str(include_str!(concat!(env!("OUT_DIR"), "/js10_terms.json"))).expect("build.rs writes a valid term table")
}

/// A JS-10 controller model whose A, b = B [qd qd] + C [qd^2] and g are the pruned AKB forms.
#[derive(Clone, Debug)]
pub struct PrunedJs10 {
    pub model: TermModel,
    pub pruning: Pruning,
    exact: Js10,
}

impl PrunedJs10 {
    /// The model pruned at `tolerance` (a fraction in [0, 1)).
    pub fn new(tolerance: f64) -> Result<PrunedJs10, PruneError> {
        let (model, pruning) = TermModel::pruned(js10_terms(), tolerance)?;
        Ok(PrunedJs10 { model, pruning, exact: Js10::default() })
    }
}

impl RobotDynamics<6> for PrunedJs10 {
    fn cycle(&self, q: &SVector<f64, 6>, qd: &SVector<f64, 6>) -> CycleState<6> {
        let mut state = self.exact.cycle(q, qd);
        let (a, b, g) = self.model.dynamics(q.as_slice(), qd.as_slice());
        state.mass_matrix = SMatrix::from_fn(|i, j| a[i * 6 + j]);
        state.bias = SVector::from_column_slice(&b);
        state.gravity = SVector::from_column_slice(&g);
        state
    }
}
