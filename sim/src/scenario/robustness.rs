//! Table 4: the section 4.1 run with the controller's `A^, mu^, p^` scaled by `1 + e`.

use super::motion::{self, MotionRun, MotionScenario};
use super::{RunOptions, ScenarioError};
use std::fmt;

/// The model errors of Table 4 (with 0 added as the baseline).
pub const MISMATCHES: [f64; 4] = [0.0, -0.10, -0.20, -0.30];

/// Table 4's position errors (m) for -10, -20, -30 %; the paper gives none for 0.
pub const PAPER_ERRORS: [Option<f64>; 4] = [None, Some(3.2886e-4), Some(4.1567e-4), Some(5.9365e-4)];

/// One run per model error.
#[derive(Clone, Debug)]
pub struct Robustness {
    pub runs: Vec<MotionRun>,
}

pub fn run(options: &RunOptions) -> Result<Robustness, ScenarioError> {
    let runs = MISMATCHES
        .iter()
        .map(|&mismatch| motion::run(&MotionScenario { mismatch, ..MotionScenario::default() }, options))
        .collect::<Result<_, _>>()?;
    Ok(Robustness { runs })
}

impl Robustness {
    /// Whether the maximum error grows strictly with |e|.
    pub fn error_grows_with_mismatch(&self) -> bool {
        self.runs.windows(2).all(|w| w[1].max_error > w[0].max_error)
    }
}

impl fmt::Display for Robustness {
    /// Our table beside the paper's.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "{:>24} | {:>16} | {:>16} | {:>18}", "error of A, mu, p (%)", "max error (m)", "RMS error (m)", "paper, Table 4 (m)")?;
        writeln!(f, "{:-<24}-+-{:-<16}-+-{:-<16}-+-{:-<18}", "", "", "", "")?;
        for (run, paper) in self.runs.iter().zip(PAPER_ERRORS) {
            let paper = paper.map_or("-".to_string(), |p| format!("{p:.4e}"));
            writeln!(
                f,
                "{:>24} | {:>16.4e} | {:>16.4e} | {:>18}",
                format!("{:+.0}", run.scenario.mismatch * 100.0),
                run.max_error,
                run.rms_error,
                paper
            )?;
        }
        Ok(())
    }
}
