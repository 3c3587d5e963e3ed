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

/// Table 4's position error for a model error `mismatch`, when the paper gives one.
pub fn paper_error(mismatch: f64) -> Option<f64> {
    MISMATCHES.iter().zip(PAPER_ERRORS).find(|(m, _)| (**m - mismatch).abs() < 1e-9).and_then(|(_, e)| e)
}

/// Table 4's cases.
pub fn run(options: &RunOptions) -> Result<Robustness, ScenarioError> {
    sweep(&MISMATCHES, options)
}

/// The section 4.1 run once per model error in `mismatches` (fractions: -0.1 is -10 %), in that
/// order. The runs are independent, so they share the machine's cores; with
/// `options.realtime` (paced to the wall clock) they run one after another.
pub fn sweep(mismatches: &[f64], options: &RunOptions) -> Result<Robustness, ScenarioError> {
    let case = |mismatch: f64| motion::run(&MotionScenario { mismatch, ..MotionScenario::default() }, options);
    let threads = if options.realtime { 1 } else { std::thread::available_parallelism().map_or(1, |n| n.get()) };
    // At least one case per worker (`chunks` takes no zero), also for an empty list.
    let chunk = mismatches.len().div_ceil(threads).max(1);
    let runs: Vec<Result<MotionRun, ScenarioError>> = std::thread::scope(|scope| {
        let workers: Vec<_> =
            mismatches.chunks(chunk).map(|part| scope.spawn(move || part.iter().map(|&m| case(m)).collect::<Vec<_>>())).collect();
        // A case that panicked (a bug) panics here, as it would have run alone.
        workers.into_iter().flat_map(|w| w.join().unwrap_or_else(|panic| std::panic::resume_unwind(panic))).collect()
    });
    Ok(Robustness { runs: runs.into_iter().collect::<Result<_, _>>()? })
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
        for run in &self.runs {
            let paper = paper_error(run.scenario.mismatch).map_or("-".to_string(), |p| format!("{p:.4e}"));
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The parallel sweep keeps the order asked for and gives each case's own numbers.
    #[test]
    fn a_sweep_runs_every_case_in_order() {
        let options = RunOptions::default();
        let sweep = sweep(&[-0.4, 0.1, -0.1], &options).unwrap();
        assert_eq!(sweep.runs.iter().map(|r| r.scenario.mismatch).collect::<Vec<_>>(), [-0.4, 0.1, -0.1]);
        let alone = motion::run(&MotionScenario { mismatch: 0.1, ..MotionScenario::default() }, &options).unwrap();
        assert_eq!(sweep.runs[1].max_error, alone.max_error);
        assert!(sweep.runs[0].max_error > sweep.runs[2].max_error);
        assert_eq!(paper_error(-0.1), Some(3.2886e-4));
        assert_eq!(paper_error(0.1), None);
    }
}
