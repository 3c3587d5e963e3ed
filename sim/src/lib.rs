//! Closed-loop simulation of the `controller` crate's unified motion and force control on the
//! JS-10: everything around the controller that a robot does not run, kept out of the
//! controller so that a real-time build links none of it.
//!
//! - [`plant`]: the [`Simulator`], the numeric reference's forward dynamics integrated by RK4 (it
//!   is independent of the generated code the controller runs on).
//! - [`contact`]: a [`Wall`] the controller does not know (penalty contact).
//! - [`sensor`]: the [`WristSensor`] (noise, low-pass filter, fault injection) and the
//!   [`ImpactDetector`].
//! - [`identification`]: a generated robot's excitation trajectory, and identification from a
//!   joint log to base parameters and a table ([`identification::BaseRegressor`]).
//! - [`numeric_model`]: the numeric reference as a controller model ([`Numeric`]), the oracle for
//!   the generated code.
//! - [`table_limits`]: a table's joint torque limits and friction for the controller's
//!   configuration ([`torque_limits`], [`table_friction`]).
//! - [`scenario`]: the paper's experiments (motion, robustness, force), their numbers, a [`Log`]
//!   of every signal and the controller's step [`Timing`](scenario::Timing).
//! - [`report`]: the results page, one self-contained `index.html` that replays the scenarios'
//!   logs in 3D (three.js, vendored in `assets/viewer/`) beside their numbers and the paper's.
//! - `plot` (feature `plot`): PNG line and bar charts, with the bundled DejaVu Sans font.

// No unwrap/expect on paths user input reaches: failures are typed errors (tests may unwrap).
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]
pub mod contact;
pub mod identification;
pub mod numeric_model;
pub mod plant;
#[cfg(feature = "plot")]
pub mod plot;
pub mod report;
pub mod scenario;
pub mod sensor;
pub mod table_limits;

pub use contact::{Contact, Wall, WallError};
pub use numeric_model::Numeric;
pub use plant::{FRICTION_SMOOTHING_VELOCITY, SimError, Simulator};
pub use scenario::{Log, LogError};
pub use sensor::{Impact, ImpactDetector, SensorFault, WristSensor};
pub use table_limits::{table_friction, torque_limits};
