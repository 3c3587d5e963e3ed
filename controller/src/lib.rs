//! Operational-space unified motion and force control (Khatib 1987) for the JS-10 and any robot
//! with generated or numeric dynamics: the control law and what it needs every cycle, nothing
//! more. It depends on nalgebra alone and allocates nothing per cycle. The simulator, the paper's
//! scenarios, the plots and the numeric reference as a model are in the `js10-sim` crate.
//!
//! - [`model`]: the per-cycle robot state ([`model::CycleState`]) and the [`model::RobotDynamics`]
//!   trait, implemented for the generated code ([`generated_robot!`] for any generated module)
//!   and for [`model::Scaled`] models with a known error.
//! - `Js10` (feature `js10`, off by default): the JS-10's generated code as a model. The feature
//!   builds the `js10-dynamics` crate, whose build script runs the code generator.
//! - [`task`]: which rows of the 6-D end-effector task are controlled.
//! - [`operational_space`]: Lambda, mu and p (paper eqs. 9-11), with singularity handling.
//! - [`selection`]: Omega and Omega-bar in a task frame of any orientation.
//! - [`unified`]: the unified motion and force control law (eqs. 5-7, 12-14, 18).
//! - [`friction`]: joint friction compensation ([`Config::with_friction`]).
//! - [`rotation`]: the orientation error as a rotation vector.
//! - [`trajectory`]: linear segments with parabolic blends (Craig ch. 7) for straight lines and
//!   circles in operational space, and the paper's section 4.1 path.

// No unwrap/expect on paths user input reaches: failures are typed errors (tests may unwrap).
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]
// The one unsafe call: `step`'s AVX-512 build, after the CPU check.
#![deny(unsafe_code)]
mod cpu;
pub mod friction;
mod linalg;
pub mod model;
pub mod operational_space;
pub mod rotation;
pub mod selection;
pub mod task;
pub mod trajectory;
pub mod unified;

/// Re-exported for [`generated_robot!`] and for callers that name the state's types.
pub use nalgebra;

pub use friction::{FRICTION_SMOOTHING_VELOCITY, Friction};
#[cfg(any(feature = "js10", test))]
pub use model::Js10;
pub use model::{CycleState, RobotDynamics, Scaled};
pub use operational_space::{Conditioning, Error, Regularization, TaskDynamics};
pub use selection::Selection;
pub use task::TaskRows;
pub use unified::{Command, Config, ForceFeedforward, ForceGains, Measurement, MotionGains, Saturation, Setpoint, UnifiedController};
