//! Step-time statistics of a closed-loop run.

use std::fmt;
use std::time::Duration;

/// The controller's `step()` times and, when paced to the wall clock, the missed deadlines.
#[derive(Clone, Debug, PartialEq)]
pub struct Timing {
    /// Every step's duration (s), in order.
    steps: Vec<f64>,
    paced: bool,
    misses: usize,
    /// Wall-clock time of the whole run and simulated time (s).
    wall: f64,
    simulated: f64,
}

impl Timing {
    pub(crate) fn with_capacity(cycles: usize) -> Self {
        Timing { steps: Vec::with_capacity(cycles), paced: false, misses: 0, wall: 0.0, simulated: 0.0 }
    }

    pub(crate) fn record_step(&mut self, elapsed: Duration) {
        self.steps.push(elapsed.as_secs_f64());
    }

    pub(crate) fn record_deadline(&mut self, missed: bool) {
        self.paced = true;
        self.misses += missed as usize;
    }

    pub(crate) fn finish(&mut self, wall: Duration, simulated: f64) {
        self.wall = wall.as_secs_f64();
        self.simulated = simulated;
    }

    /// The `p`-th percentile (0-100) of the step time (s), nearest rank; 0 for an empty run.
    pub fn percentile(&self, p: f64) -> f64 {
        if self.steps.is_empty() {
            return 0.0;
        }
        let mut sorted = self.steps.clone();
        sorted.sort_by(f64::total_cmp);
        let rank = ((p.clamp(0.0, 100.0) / 100.0) * sorted.len() as f64).ceil() as usize;
        sorted[rank.clamp(1, sorted.len()) - 1]
    }

    pub fn steps(&self) -> &[f64] {
        &self.steps
    }

    /// Whether the run was paced to the wall clock.
    pub fn paced(&self) -> bool {
        self.paced
    }

    /// Control cycles that ended after their deadline (0 when not paced).
    pub fn deadline_misses(&self) -> usize {
        self.misses
    }

    /// Simulated time over wall-clock time: above 1 is faster than real time.
    pub fn real_time_factor(&self) -> f64 {
        if self.wall > 0.0 { self.simulated / self.wall } else { f64::INFINITY }
    }
}

impl fmt::Display for Timing {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let us = |p| self.percentile(p) * 1e6;
        write!(
            f,
            "controller step: median {:.2} us, p90 {:.2} us, p99 {:.2} us, max {:.2} us over {} cycles; ",
            us(50.0),
            us(90.0),
            us(99.0),
            us(100.0),
            self.steps.len()
        )?;
        if self.paced {
            write!(f, "paced to the wall clock: {} deadline misses", self.misses)
        } else {
            write!(f, "real-time factor {:.1} (simulated s per wall-clock s)", self.real_time_factor())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_by_nearest_rank() {
        let mut t = Timing::with_capacity(4);
        for us in [4, 1, 3, 2] {
            t.record_step(Duration::from_micros(us));
        }
        assert_eq!(t.percentile(50.0), 2e-6);
        assert_eq!(t.percentile(100.0), 4e-6);
        assert_eq!(t.percentile(0.0), 1e-6);
        assert_eq!(Timing::with_capacity(0).percentile(50.0), 0.0);
        t.record_deadline(true);
        t.record_deadline(false);
        assert_eq!(t.deadline_misses(), 1);
        assert!(t.to_string().contains("1 deadline misses"));
    }
}
