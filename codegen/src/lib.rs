//! Robot tables, the numeric reference dynamics, and (feature `symbolic`) the Symbolica-based
//! generator of explicit dynamics code.
//!
//! - [`model`]: the serial-chain model read from a TOML table, validated with messages that name
//!   the joint or link, the field and the line.
//! - [`numeric`]: recursive reference algorithms (RNEA, CRBA, kinematics, B and C, forward
//!   dynamics), allocation-free and generic over the number of joints.

pub mod model;
pub mod numeric;
