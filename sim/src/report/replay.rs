//! A scenario log turned into a [`Replay`]: downsampled, with the arm's joint frame origins
//! computed per frame from the robot's table by the numeric reference's forward kinematics.

use super::model::{Point, Replay, WallGeometry};
use crate::Log;
use crate::contact::Wall;
use codegen::model::Robot;
use codegen::numeric::{MAX_DOF, Model, Vector};
use std::fmt;

/// Coordinates (m), forces (N) and times (s) are kept to this many decimals: a micrometre is
/// far below what a screen shows, and the page is half the size of full precision.
pub const DECIMALS: i32 = 6;

/// At most this many frames per replay: a 1 kHz log of a few seconds becomes a page of a few
/// hundred kilobytes that still plays smoothly.
pub const MAX_FRAMES: usize = 2000;

/// Why a log cannot be replayed.
#[derive(Clone, Debug, PartialEq)]
pub enum ReplayError {
    /// A column the replay needs is missing; `dof` is the robot's joint count.
    MissingColumn { column: String, dof: usize },
    /// The log has a header but no rows.
    NoRows,
    /// The robot has more joints than the numeric reference dispatches.
    TooManyJoints(usize),
    /// The table does not make a model.
    Model(String),
}

impl fmt::Display for ReplayError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ReplayError::MissingColumn { column, dof } => write!(
                f,
                "the log has no column `{column}`: a replay needs t, q1..q{dof} (rad or m) and x, y, z (m); \
                 x_d, y_d, z_d and f_x, f_y, f_z are optional (is the log from a robot with {dof} joints?)"
            ),
            ReplayError::NoRows => f.write_str("the log has a header but no rows: nothing to replay"),
            ReplayError::TooManyJoints(n) => write!(f, "{n} joints: the replay handles up to {MAX_DOF}"),
            ReplayError::Model(e) => write!(f, "the robot's table: {e}"),
        }
    }
}

impl std::error::Error for ReplayError {}

impl From<&Wall> for WallGeometry {
    fn from(wall: &Wall) -> Self {
        WallGeometry { point: (*wall.point()).into(), normal: wall.normal().into_inner().into() }
    }
}

impl Replay {
    /// The replay of `log` (columns `t`, `q1..qn`, `x, y, z`; optionally `x_d, y_d, z_d` and
    /// `f_x, f_y, f_z`) on `robot`, at most [`MAX_FRAMES`] frames, the last row always kept.
    pub fn from_log(name: &str, title: &str, log: &Log, robot: &Robot) -> Result<Replay, ReplayError> {
        let n = robot.dof();
        let required = |c: &str| log.column(c).ok_or_else(|| ReplayError::MissingColumn { column: c.into(), dof: n });
        let time = required("t")?;
        if time.is_empty() {
            return Err(ReplayError::NoRows);
        }
        let q: Vec<Vec<f64>> = (1..=n).map(|i| required(&format!("q{i}"))).collect::<Result<_, _>>()?;
        let [x, y, z] = ["x", "y", "z"].map(required);
        let (x, y, z) = (x?, y?, z?);
        let actual: Vec<Point> = (0..x.len()).map(|i| [x[i], y[i], z[i]]).collect();
        let frames = frame_rows(time.len());
        let chain = codegen::with_dof!(n, N => chains::<N>(robot, &q, &frames)?, _ => return Err(ReplayError::TooManyJoints(n)));
        let pick = |v: Vec<Point>| frames.iter().map(|&r| v[r].map(round)).collect::<Vec<_>>();
        Ok(Replay {
            name: name.into(),
            title: title.into(),
            robot: robot.name.clone(),
            time: frames.iter().map(|&r| round(time[r])).collect(),
            chain,
            actual: pick(actual),
            reference: points(log, ["x_d", "y_d", "z_d"]).map(pick),
            force: points(log, ["f_x", "f_y", "f_z"]).map(pick),
            wall: None,
            stride: frames.get(1).copied().unwrap_or(1),
        })
    }

    /// The same replay with `wall` drawn.
    pub fn with_wall(mut self, wall: WallGeometry) -> Self {
        self.wall = Some(wall);
        self
    }
}

/// The rows a replay keeps: every `stride`-th, so that there are at most [`MAX_FRAMES`], and
/// the last.
fn frame_rows(rows: usize) -> Vec<usize> {
    let stride = rows.div_ceil(MAX_FRAMES - 1).max(1);
    let mut kept: Vec<usize> = (0..rows).step_by(stride).collect();
    if kept.last() != Some(&(rows - 1)) {
        kept.push(rows - 1);
    }
    kept
}

/// `x` to [`DECIMALS`] decimals (NaN and infinities unchanged).
fn round(x: f64) -> f64 {
    let scale = 10f64.powi(DECIMALS);
    if x.is_finite() { (x * scale).round() / scale } else { x }
}

/// Three columns as points, if all three are logged.
fn points(log: &Log, names: [&str; 3]) -> Option<Vec<Point>> {
    let [x, y, z] = names.map(|c| log.column(c));
    let (x, y, z) = (x?, y?, z?);
    Some((0..x.len()).map(|i| [x[i], y[i], z[i]]).collect())
}

/// The arm's polyline at each kept row: base origin, joint frame origins, end effector.
fn chains<const N: usize>(robot: &Robot, q: &[Vec<f64>], rows: &[usize]) -> Result<Vec<Vec<Point>>, ReplayError> {
    let model = Model::<N>::new(robot).map_err(|e| ReplayError::Model(e.to_string()))?;
    let chain = |r: usize| {
        let q = Vector::<N>::from_fn(|i, _| q[i][r]);
        let joints = model.joint_frames(&q).map(|f| f.translation.into());
        let tip: Point = model.end_effector(&q).translation.into();
        std::iter::once([0.0; 3]).chain(joints).chain(std::iter::once(tip)).map(|p| p.map(round)).collect()
    };
    Ok(rows.iter().map(|&r| chain(r)).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_are_capped_and_keep_the_last_row() {
        assert_eq!(frame_rows(1), vec![0]);
        assert_eq!(frame_rows(3), vec![0, 1, 2]);
        let rows = frame_rows(3250);
        assert!(rows.len() <= MAX_FRAMES && rows.len() > MAX_FRAMES / 2, "{}", rows.len());
        assert_eq!((rows[0], rows[1], *rows.last().unwrap()), (0, 2, 3249));
    }

    /// The planar 2R arm stretched along x: joint origins and the tip where the table puts them.
    #[test]
    fn a_log_replays_on_its_robot_and_names_missing_columns() {
        let robot = Robot::from_toml_str(include_str!("../../../robots/planar-2r.toml")).unwrap().robot;
        let mut log = Log::new(["t", "q1", "q2", "x", "y", "z"]);
        log.push(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0]);
        log.push(&[0.5, 0.5, -0.5, 0.9, 0.3, 0.0]);
        let replay = Replay::from_log("r", "R", &log, &robot).unwrap();
        assert_eq!((replay.time.len(), replay.chain[0].len(), replay.stride), (2, 4, 1));
        assert_eq!((replay.reference.as_ref(), replay.force.as_ref()), (None, None));
        let tip = Model::<2>::new(&robot).unwrap().end_effector(&Vector::<2>::new(0.5, -0.5)).translation;
        assert_eq!(replay.chain[1][3], <[f64; 3]>::from(tip).map(round));
        assert_eq!((round(0.123_456_78), round(-2.5e-7), round(f64::NAN).is_nan()), (0.123_457, -0.0, true));
        let mut one_joint = Log::new(["t", "q1", "x", "y", "z"]);
        one_joint.push(&[0.0; 5]);
        let e = Replay::from_log("r", "R", &one_joint, &robot).unwrap_err();
        assert_eq!(e, ReplayError::MissingColumn { column: "q2".into(), dof: 2 });
        assert_eq!(Replay::from_log("r", "R", &Log::new(["t"]), &robot), Err(ReplayError::NoRows));
    }
}
