//! The crate's error type. Every message says what is wrong, where (sample, joint row, column or
//! parameter name, all 0-based indices unless a name says otherwise) and how to fix it.

use std::fmt;

/// A failure of accumulation, estimation or the consistent fit.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Error {
    #[error(
        "sample {sample}: the regressor is {rows} x {columns} but the problem has {expected_rows} joints and {expected_columns} \
         base parameters; pass one row per joint and one column per base parameter"
    )]
    RegressorShape { sample: usize, rows: usize, columns: usize, expected_rows: usize, expected_columns: usize },

    #[error("sample {sample}: {len} torques given but the problem has {expected} joints; pass one torque per joint")]
    TorqueLength { sample: usize, len: usize, expected: usize },

    #[error(
        "sample {sample}, row {row} (joint {}): {entry} is {value}; drop or repair this sample (it was not added, the \
         accumulator takes further samples)", row + 1
    )]
    NonFinite { sample: usize, row: usize, entry: Entry, value: f64 },

    #[error("{what}: expected {expected}, found {found}")]
    Dimension { what: String, expected: usize, found: usize },

    #[error("invalid input: {0}")]
    InvalidInput(String),

    #[error("invalid layout: {0}")]
    Layout(String),

    #[error("{rows} rows (samples x joints) for {parameters} parameters: record more samples (at least one more row than parameters)")]
    TooFewRows { rows: usize, parameters: usize },

    #[error(
        "joint {} has {rows} rows for the {parameters} parameters its torque depends on: its residual variance is undefined; \
         record more samples or use Weighting::Ordinary", joint + 1
    )]
    TooFewJointRows { joint: usize, rows: usize, parameters: usize },

    #[error("{0}")]
    RankDeficient(RankDeficiency),

    #[error("numerical failure: {0}")]
    Numerical(String),

    #[error("the equality constraints contradict each other (no theta satisfies them; residual {residual:.3e}): remove or correct one")]
    ContradictoryEqualities { residual: f64 },

    #[error("no physically consistent parameters satisfy the constraints: {0}")]
    Infeasible(String),
}

/// Which entry of a sample was not finite.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Entry {
    /// A regressor entry: its column and the parameter's name.
    Regressor { column: usize, name: String },
    /// The measured torque.
    Torque,
}

impl fmt::Display for Entry {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Entry::Regressor { column, name } => write!(f, "regressor column {column} ('{name}')"),
            Entry::Torque => write!(f, "the torque"),
        }
    }
}

/// The data do not determine every parameter: which ones, and how they are tied.
#[derive(Clone, Debug, PartialEq)]
pub struct RankDeficiency {
    /// The numerical rank of the (column-scaled) regressor.
    pub rank: usize,
    /// Number of parameters (columns).
    pub parameters: usize,
    /// One parameter per missing rank: dropping (or fixing) these restores full rank.
    pub unexcited: Vec<String>,
    /// For each name in `unexcited`, the other parameters its column is a combination of:
    /// `(name, c)` with `column(unexcited) / |column(unexcited)| ~ -sum c column(name) / |column(name)|`.
    /// Empty: the column is (nearly) zero, the data do not move the parameter at all.
    pub tied_to: Vec<Vec<(String, f64)>>,
    /// The smallest over the largest eigenvalue of the column-scaled normal matrix.
    pub eigenvalue_ratio: f64,
}

impl fmt::Display for RankDeficiency {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let missing = self.parameters - self.rank;
        write!(f, "the data do not excite {missing} of {} parameters (rank {}): ", self.parameters, self.rank)?;
        for (i, (name, tied)) in self.unexcited.iter().zip(&self.tied_to).enumerate() {
            if i > 0 {
                write!(f, "; ")?;
            }
            write!(f, "'{name}'")?;
            if tied.is_empty() {
                write!(f, " (its column is zero)")?;
            } else {
                let others: Vec<String> = tied.iter().map(|(n, c)| format!("'{n}' {c:+.2}")).collect();
                write!(f, " (not separable from {})", others.join(", "))?;
            }
        }
        write!(f, ". Record motion that excites them, or drop or fix these parameters")
    }
}
