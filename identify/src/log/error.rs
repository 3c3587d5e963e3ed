//! Errors of reading and writing joint logs: each names the line, the column and the fix.

use std::fmt;

/// Why a joint log could not be read or used. Lines are 1-based lines of the file (comment and
/// blank lines count); columns are named by their header name.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum LogError {
    /// The file could not be read.
    Io { path: String, message: String },
    /// The caller asked for a robot with no joints.
    NoJoints,
    /// Nothing but blank and `#` comment lines.
    Empty,
    /// The first line that is not a comment holds numbers, not column names.
    MissingHeader { line: usize },
    /// A header field is empty (`position` counts fields from 1).
    EmptyColumnName { line: usize, position: usize },
    /// The same name twice in the header (positions count fields from 1).
    DuplicateColumn { line: usize, name: String, first: usize, second: usize },
    /// Header names this robot's log does not have.
    UnknownColumns { line: usize, names: Vec<String>, dof: usize },
    /// Required columns (`t`, `q1..qn`, `tau1..taun`) the header lacks.
    MissingColumns { line: usize, names: Vec<String> },
    /// Some but not all columns of an optional group (`qd` or `qdd`).
    PartialGroup { line: usize, group: String, missing: Vec<String>, dof: usize },
    /// The header is a complete log for `found` joints, the robot has `expected`.
    JointCountMismatch { line: usize, found: usize, expected: usize },
    /// A header and no data rows.
    NoRows { header_line: usize },
    /// A data row with more or fewer fields than the header.
    FieldCount { line: usize, expected: usize, found: usize, header_line: usize },
    /// A field that does not parse as a number (`text` is cut to 40 characters).
    NotANumber { line: usize, column: String, text: String },
    /// NaN, an infinity, or a number too large for f64.
    NonFinite { line: usize, column: String, text: String },
    /// `t` does not increase from the previous row to this one.
    TimeNotIncreasing { line: usize, t: f64, previous_line: usize, previous: f64 },
    /// Fewer rows than a use of the log needs; `reason` says which use.
    TooFewRows { rows: usize, needed: usize, reason: String },
    /// The step from the previous row to this one differs from the median step (`expected`) by
    /// more than `tolerance` (relative).
    NonUniformSampling { line: usize, dt: f64, expected: f64, tolerance: f64 },
    /// A log built from series of different joint counts or lengths (`of` is "joints" or
    /// "samples").
    Shape { quantity: String, expected: usize, found: usize, of: &'static str },
}

impl LogError {
    /// The 1-based file line the error is about, if it is about one.
    pub fn line(&self) -> Option<usize> {
        use LogError::*;
        match self {
            MissingHeader { line }
            | EmptyColumnName { line, .. }
            | DuplicateColumn { line, .. }
            | UnknownColumns { line, .. }
            | MissingColumns { line, .. }
            | PartialGroup { line, .. }
            | JointCountMismatch { line, .. }
            | FieldCount { line, .. }
            | NotANumber { line, .. }
            | NonFinite { line, .. }
            | TimeNotIncreasing { line, .. }
            | NonUniformSampling { line, .. } => Some(*line),
            NoRows { header_line } => Some(*header_line),
            Io { .. } | NoJoints | Empty | TooFewRows { .. } | Shape { .. } => None,
        }
    }

    /// The column (header name) the error is about, if it is about one.
    pub fn column(&self) -> Option<&str> {
        match self {
            LogError::NotANumber { column, .. } | LogError::NonFinite { column, .. } => Some(column),
            LogError::DuplicateColumn { name, .. } => Some(name),
            LogError::TimeNotIncreasing { .. } | LogError::NonUniformSampling { .. } => Some("t"),
            _ => None,
        }
    }
}

/// The columns a log for `dof` joints takes, for messages.
pub(crate) fn accepted_columns(dof: usize) -> String {
    format!("t, q1..q{dof}, tau1..tau{dof}, and optionally all of qd1..qd{dof} and all of qdd1..qdd{dof}")
}

impl fmt::Display for LogError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use LogError::*;
        match self {
            Io { path, message } => write!(f, "cannot read log {path}: {message}"),
            NoJoints => write!(f, "a log is read for a robot with at least one joint; pass the robot's joint count"),
            Empty => write!(f, "the log is empty (only blank or # comment lines); write a header line and one row per sample"),
            MissingHeader { line } => write!(
                f,
                "line {line}: the first line holds numbers, not column names; start the file with a header such as \
                 `t,q1,...,tau1,...`"
            ),
            EmptyColumnName { line, position } => {
                write!(f, "line {line} (header), field {position}: the column has no name; remove the extra comma or name the column")
            }
            DuplicateColumn { line, name, first, second } => {
                write!(f, "line {line} (header): column `{name}` appears twice (fields {first} and {second}); keep one")
            }
            UnknownColumns { line, names, dof } => write!(
                f,
                "line {line} (header): unknown column{} {}; a log for {dof} joint{} takes {}",
                plural(names.len()),
                quoted(names),
                plural(*dof),
                accepted_columns(*dof)
            ),
            MissingColumns { line, names } => write!(
                f,
                "line {line} (header): missing column{} {}; every log needs t, the joint positions q and the torques tau",
                plural(names.len()),
                quoted(names)
            ),
            PartialGroup { line, group, missing, dof } => write!(
                f,
                "line {line} (header): some {group} columns are given but not {}; give all of {group}1..{group}{dof} or none \
                 (missing ones are estimated from q only when the whole group is absent)",
                quoted(missing)
            ),
            JointCountMismatch { line, found, expected } => write!(
                f,
                "line {line} (header): the columns are a log of {found} joint{} but the robot has {expected}; \
                 read the log with the robot it was recorded on, or log all {expected} joints",
                plural(*found)
            ),
            NoRows { header_line } => {
                write!(f, "line {header_line}: the log has a header but no data rows; add one row per sample")
            }
            FieldCount { line, expected, found, header_line } => write!(
                f,
                "line {line}: {found} field{} but the header (line {header_line}) has {expected}; \
                 write one value per column (a trailing comma counts as an empty field)",
                plural(*found)
            ),
            NotANumber { line, column, text } if text.is_empty() => {
                write!(f, "line {line}, column `{column}`: the field is empty; write a number")
            }
            NotANumber { line, column, text } => {
                write!(f, "line {line}, column `{column}`: `{text}` is not a number; write a decimal number such as 0.25 or 1.5e-3")
            }
            NonFinite { line, column, text } => write!(
                f,
                "line {line}, column `{column}`: `{text}` is not a finite number; replace NaN/infinite values \
                 (e.g. drop the row or interpolate the sample)"
            ),
            TimeNotIncreasing { line, t, previous_line, previous } => write!(
                f,
                "line {line}, column `t`: t = {t} s does not come after t = {previous} s on line {previous_line}; \
                 time must strictly increase: remove repeated rows or sort by time"
            ),
            TooFewRows { rows, needed, reason } => {
                write!(f, "the log has {rows} row{} but needs at least {needed}: {reason}; record a longer log", plural(*rows))
            }
            NonUniformSampling { line, dt, expected, tolerance } => write!(
                f,
                "line {line}, column `t`: the step from the previous row is {dt:e} s but the typical (median) step is {expected:e} s \
                 (tolerance {:.3} %); filtering needs uniform sampling: resample the log or cut it where samples were lost",
                tolerance * 100.0
            ),
            Shape { quantity, expected, found, of } => {
                write!(f, "{quantity} has {found} {of}, the log has {expected}; give every quantity the same {of}")
            }
        }
    }
}

impl std::error::Error for LogError {}

/// Why a log could not be written. Lines are those of the file being written (the header is
/// line 1, the first row line 2, ...).
#[derive(Debug)]
#[non_exhaustive]
pub enum WriteError {
    Io(std::io::Error),
    /// A layout with no joints.
    NoJoints,
    /// A row whose quantity has the wrong number of joints.
    Shape {
        line: usize,
        quantity: &'static str,
        expected: usize,
        found: usize,
    },
    /// A row that lacks a quantity the layout has, or has one the layout does not have.
    Layout {
        line: usize,
        quantity: &'static str,
        in_layout: bool,
    },
    /// NaN or infinite: the reader would refuse the file.
    NonFinite {
        line: usize,
        column: String,
        value: f64,
    },
    /// `t` not after the previous row's: the reader would refuse the file.
    TimeNotIncreasing {
        line: usize,
        t: f64,
        previous: f64,
    },
}

impl fmt::Display for WriteError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use WriteError::*;
        match self {
            Io(e) => write!(f, "cannot write log: {e}"),
            NoJoints => write!(f, "a log layout needs at least one joint"),
            Shape { line, quantity, expected, found } => {
                write!(f, "line {line}: {quantity} has {found} values for a {expected}-joint log; pass one value per joint")
            }
            Layout { line, quantity, in_layout: true } => {
                write!(
                    f,
                    "line {line}: the layout has {quantity} columns but the row gives none; pass {quantity} or drop it from the layout"
                )
            }
            Layout { line, quantity, .. } => {
                write!(f, "line {line}: the row gives {quantity} but the layout has no {quantity} columns; add them to the layout")
            }
            NonFinite { line, column, value } => {
                write!(f, "line {line}, column `{column}`: {value} is not finite; a log holds finite numbers only")
            }
            TimeNotIncreasing { line, t, previous } => {
                write!(
                    f,
                    "line {line}, column `t`: t = {t} s does not come after the previous row's {previous} s; time must strictly increase"
                )
            }
        }
    }
}

impl std::error::Error for WriteError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            WriteError::Io(e) => Some(e),
            _ => None,
        }
    }
}

impl From<std::io::Error> for WriteError {
    fn from(e: std::io::Error) -> Self {
        WriteError::Io(e)
    }
}

fn plural(n: usize) -> &'static str {
    if n == 1 { "" } else { "s" }
}

/// `a`, `b` and `c` for a message; a long list is cut after ten names.
fn quoted(names: &[String]) -> String {
    let mut shown: Vec<String> = names.iter().take(10).map(|n| format!("`{n}`")).collect();
    if names.len() > 10 {
        shown.push(format!("and {} more", names.len() - 10));
    }
    shown.join(", ")
}

/// At most 40 characters of a field, for a message.
pub(crate) fn excerpt(text: &str) -> String {
    let mut cut: String = text.chars().take(40).collect();
    if cut.len() < text.len() {
        cut.push_str("...");
    }
    cut
}
