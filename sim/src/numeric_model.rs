//! The numeric reference of `codegen` as a controller model: the oracle for the generated code,
//! the baseline of the benchmarks, and a model for robots without generated code.

use codegen::numeric::{Model, Vector};
use controller::{CycleState, RobotDynamics};

/// The numeric reference (CRBA, RNEA and recursive kinematics) as a [`RobotDynamics`]: the
/// oracle for the generated path and the baseline of the benchmarks.
#[derive(Clone, Debug)]
pub struct Numeric<const N: usize> {
    /// The robot's numeric model, e.g. `Model::new(&table.robot)`.
    pub model: Model<N>,
}

impl<const N: usize> RobotDynamics<N> for Numeric<N> {
    fn cycle(&self, q: &Vector<N>, qd: &Vector<N>) -> CycleState<N> {
        let ee = self.model.end_effector(q);
        CycleState {
            mass_matrix: self.model.mass_matrix(q),
            bias: self.model.bias(q, qd),
            gravity: self.model.gravity_torques(q),
            position: ee.translation,
            rotation: ee.rotation,
            jacobian: self.model.jacobian(q),
            jdot_qdot: self.model.jdot_qdot(q, qd),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::js10_table;
    use controller::Js10;

    /// The generated and numeric paths fill every field the same way (layout, transposition).
    #[test]
    fn generated_and_numeric_cycles_agree() {
        let numeric = Numeric { model: Model::<6>::new(&js10_table().unwrap()).unwrap() };
        let q = Vector::<6>::from([0.1, -0.4, 0.7, 0.2, -0.5, 0.3]);
        let qd = Vector::<6>::from([0.3, -0.2, 0.5, -0.1, 0.4, -0.6]);
        let (g, n) = (Js10::default().cycle(&q, &qd), numeric.cycle(&q, &qd));
        let close = |what: &str, a: &[f64], b: &[f64]| {
            for (x, y) in a.iter().zip(b) {
                assert!((x - y).abs() <= 1e-12 * y.abs().max(1.0), "{what}: {x} vs {y}");
            }
        };
        close("A", g.mass_matrix.as_slice(), n.mass_matrix.as_slice());
        close("b", g.bias.as_slice(), n.bias.as_slice());
        close("g", g.gravity.as_slice(), n.gravity.as_slice());
        close("position", g.position.as_slice(), n.position.as_slice());
        close("rotation", g.rotation.as_slice(), n.rotation.as_slice());
        close("J", g.jacobian.as_slice(), n.jacobian.as_slice());
        close("Jdot qd", g.jdot_qdot.as_slice(), n.jdot_qdot.as_slice());
    }
}
