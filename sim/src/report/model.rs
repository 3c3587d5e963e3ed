//! What the results page shows, as data: serialised to JSON and embedded in the page, which only
//! draws it (no kinematics or numerics in the browser).

use serde::{Deserialize, Serialize};

/// A point or vector in the robot's base frame (m, or N for a force).
pub type Point = [f64; 3];

/// Everything on one page.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PageData {
    pub title: String,
    /// One line under the title: what wrote the page.
    pub subtitle: String,
    /// The 3D replays, one per scenario (a selector switches between them).
    pub replays: Vec<Replay>,
    /// Tables of this run's numbers beside the paper's.
    pub comparisons: Vec<Comparison>,
    /// PNG plots, as `data:` URLs so that the page stays one file.
    pub plots: Vec<Plot>,
    /// The identification scenario's fit, when there is one.
    pub identification: Option<Identification>,
}

/// One scenario's log, ready to replay: every vector has one entry per frame.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Replay {
    /// A short key (`motion`, `force`); the page's selector and test address replays by it.
    pub name: String,
    pub title: String,
    pub robot: String,
    /// Time of each frame (s).
    pub time: Vec<f64>,
    /// Per frame, the arm as a polyline: the base origin, each joint frame's origin, the end
    /// effector (computed from the table's kinematics, so the page needs none).
    pub chain: Vec<Vec<Point>>,
    /// The end effector as logged (`x, y, z`) and its reference (`x_d, y_d, z_d`), if logged.
    pub actual: Vec<Point>,
    pub reference: Option<Vec<Point>>,
    /// The contact force on the end effector (`f_x, f_y, f_z`), if logged.
    pub force: Option<Vec<Point>>,
    pub wall: Option<WallGeometry>,
    /// How many log rows one frame stands for (1: every row).
    pub stride: usize,
}

/// A plane: a point on it and its outward unit normal.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct WallGeometry {
    pub point: Point,
    pub normal: Point,
}

/// A table of quantities, this toolkit's value beside the paper's.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Comparison {
    pub title: String,
    pub rows: Vec<ComparisonRow>,
    /// A line under the table (how the numbers were measured).
    pub note: String,
}

/// One quantity; values are already formatted with their unit. `paper` is empty where the paper
/// gives no number.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ComparisonRow {
    pub quantity: String,
    pub value: String,
    pub paper: String,
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Plot {
    pub title: String,
    /// The file it came from (shown as the caption), e.g. `motion.png`.
    pub file: String,
    /// `data:image/png;base64,...`.
    pub src: String,
}

/// A parameter identification's result: estimates beside the table's values and, over time, the
/// measured joint torques beside the identified model's prediction.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Identification {
    pub title: String,
    pub parameters: Vec<IdentifiedParameter>,
    /// Sample times (s) and, per joint, the measured and the predicted torque (N m) there.
    pub time: Vec<f64>,
    pub measured: Vec<Vec<f64>>,
    pub predicted: Vec<Vec<f64>>,
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct IdentifiedParameter {
    pub name: String,
    pub estimate: f64,
    /// The table's value, when the table has one.
    pub reference: Option<f64>,
}
