//! Joint limits, and the exact scaling of a trajectory into them.

use super::ExcitationError;
use super::fourier::{FourierTrajectory, Grid, JointState};

/// Relative room left inside every limit, so that rounding cannot push a value across.
const SAFETY: f64 = 1e-9;

/// The limits one joint's excitation must respect. A missing limit does not constrain that
/// quantity; a joint needs at least one (otherwise nothing bounds its amplitude). Without a
/// position range the trajectory is centred on q0 = 0; with one, the optimizer places q0 in it.
///
/// ```
/// use js10_identify::excitation::JointLimits;
/// let limits = JointLimits::new().position(-1.5, 1.5).velocity(2.0);
/// assert_eq!((limits.position, limits.velocity, limits.acceleration), (Some((-1.5, 1.5)), Some(2.0), None));
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct JointLimits {
    /// Lower and upper position (rad or m).
    pub position: Option<(f64, f64)>,
    /// Largest |qd|.
    pub velocity: Option<f64>,
    /// Largest |qdd|.
    pub acceleration: Option<f64>,
}

impl JointLimits {
    /// No limits (add them with the builder methods).
    pub fn new() -> Self {
        JointLimits::default()
    }

    /// With the position range `[lower, upper]`.
    pub fn position(self, lower: f64, upper: f64) -> Self {
        JointLimits { position: Some((lower, upper)), ..self }
    }

    /// With |qd| <= `max`.
    pub fn velocity(self, max: f64) -> Self {
        JointLimits { velocity: Some(max), ..self }
    }

    /// With |qdd| <= `max`.
    pub fn acceleration(self, max: f64) -> Self {
        JointLimits { acceleration: Some(max), ..self }
    }

    /// The middle of the position range, or 0 without one.
    pub(crate) fn center(&self) -> f64 {
        self.position.map_or(0.0, |(lower, upper)| 0.5 * (lower + upper))
    }

    fn check(&self, joint: usize) -> Result<(), ExcitationError> {
        let error = |which, problem: String| ExcitationError::Limit { joint: joint + 1, which, problem };
        if let Some((lower, upper)) = self.position
            && !(lower.is_finite() && upper.is_finite() && lower < upper)
        {
            return Err(error("position", format!("[{lower}, {upper}] is not a range of finite numbers with lower < upper")));
        }
        for (which, bound) in [("velocity", self.velocity), ("acceleration", self.acceleration)] {
            if let Some(max) = bound
                && !(max.is_finite() && max > 0.0)
            {
                return Err(error(which, format!("{max} must be a positive finite bound on the magnitude")));
            }
        }
        if self.position.is_none() && self.velocity.is_none() && self.acceleration.is_none() {
            return Err(ExcitationError::Unbounded { joint: joint + 1 });
        }
        Ok(())
    }
}

/// Checks one set of limits per joint.
pub(crate) fn check_limits(limits: &[JointLimits], dof: usize) -> Result<(), ExcitationError> {
    if limits.len() != dof {
        return Err(ExcitationError::LimitCount { expected: dof, found: limits.len() });
    }
    limits.iter().enumerate().try_for_each(|(j, l)| l.check(j))
}

/// Upper bounds, over the whole period (not only at grid points), of one joint's excursions.
struct Excursions {
    above: f64,
    below: f64,
    speed: f64,
    acceleration: f64,
}

/// Each joint's excursions from the check grid: the largest grid value plus f'' h^2 / 8, the
/// most a function with |f''| <= f'' can exceed the larger end of an interval h long. Bounds of
/// f'' come from the coefficients.
fn excursions(trajectory: &FourierTrajectory, grid: &Grid) -> Vec<Excursions> {
    let h = grid.step(trajectory.period());
    let margin = |j, power| trajectory.amplitude_sum(j, power) * h * h / 8.0;
    let mut found: Vec<Excursions> = (0..trajectory.dof())
        .map(|j| {
            let (q, qd, qdd) = (margin(j, 1), margin(j, 2), margin(j, 3));
            Excursions { above: q, below: q, speed: qd, acceleration: qdd }
        })
        .collect();
    let mut peaks: Vec<[f64; 4]> = vec![[f64::NEG_INFINITY, f64::NEG_INFINITY, 0.0, 0.0]; trajectory.dof()];
    let mut state = JointState::default();
    for k in 0..grid.len() {
        trajectory.fill(grid.point(k).1, &mut state);
        for (j, peak) in peaks.iter_mut().enumerate() {
            let deviation = state.q[j] - trajectory.q0()[j];
            *peak = [peak[0].max(deviation), peak[1].max(-deviation), peak[2].max(state.qd[j].abs()), peak[3].max(state.qdd[j].abs())];
        }
    }
    for (e, p) in found.iter_mut().zip(&peaks) {
        // The deviation's mean over a period is 0, so the peaks are >= 0 on any grid.
        e.above += p[0].max(0.0);
        e.below += p[1].max(0.0);
        e.speed += p[2];
        e.acceleration += p[3];
    }
    found
}

/// The largest factor (at most 1) by which a joint's coefficients may be multiplied so that
/// every limit holds with `SAFETY` to spare.
fn admissible_factor(e: &Excursions, limits: &JointLimits, q0: f64) -> f64 {
    let room = |limit: f64, excursion: f64| if excursion > 0.0 { (1.0 - SAFETY) * limit / excursion } else { f64::INFINITY };
    let mut factor: f64 = 1.0;
    if let Some((lower, upper)) = limits.position {
        factor = factor.min(room(upper - q0, e.above)).min(room(q0 - lower, e.below));
    }
    if let Some(max) = limits.velocity {
        factor = factor.min(room(max, e.speed));
    }
    if let Some(max) = limits.acceleration {
        factor = factor.min(room(max, e.acceleration));
    }
    factor.max(0.0)
}

/// Scales each joint's coefficients down (never up) until its limits hold everywhere, judged
/// on `grid`. q0 must lie within the position range.
pub(crate) fn scale_into_limits(trajectory: &mut FourierTrajectory, limits: &[JointLimits], grid: &Grid) {
    let found = excursions(trajectory, grid);
    for (j, (e, l)) in found.iter().zip(limits).enumerate() {
        let factor = admissible_factor(e, l, trajectory.q0()[j]);
        if factor < 1.0 {
            trajectory.scale_joint(j, factor);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checks_each_limit() {
        let ok = JointLimits::new().position(-1.0, 1.0);
        assert!(check_limits(&[ok, ok], 2).is_ok());
        assert!(matches!(check_limits(&[ok], 2), Err(ExcitationError::LimitCount { expected: 2, found: 1 })));
        let bad = [
            JointLimits::new().position(1.0, -1.0),
            JointLimits::new().position(0.0, f64::INFINITY),
            JointLimits::new().velocity(0.0),
            JointLimits::new().acceleration(f64::NAN),
        ];
        for limits in bad {
            assert!(matches!(check_limits(&[ok, limits], 2), Err(ExcitationError::Limit { joint: 2, .. })), "{limits:?}");
        }
        let e = check_limits(&[JointLimits::new()], 1).unwrap_err();
        assert!(matches!(e, ExcitationError::Unbounded { joint: 1 }));
        assert!(e.to_string().contains("give at least one"));
    }

    #[test]
    fn scaling_reaches_the_tightest_limit_and_never_scales_up() {
        // q = 0.2 + sin(t) (T = 2 pi, a = 1): |q - q0| <= 1, |qd| <= 1, |qdd| <= 1.
        let make = || FourierTrajectory::new(2.0 * std::f64::consts::PI, vec![0.2], vec![vec![1.0]], vec![vec![0.0]]).unwrap();
        let grid = Grid::new(2.0 * std::f64::consts::PI, 1, 2000);
        let cases = [
            (JointLimits::new().position(-0.3, 0.7), 0.5),
            (JointLimits::new().velocity(0.25), 0.25),
            (JointLimits::new().acceleration(0.1).velocity(3.0), 0.1),
            (JointLimits::new().velocity(5.0), 1.0),
        ];
        for (limits, expected) in cases {
            let mut t = make();
            scale_into_limits(&mut t, &[limits], &grid);
            let scale = t.a()[0][0];
            // Just inside: the grid margin and SAFETY cost a little.
            assert!(scale <= expected && scale > expected * (1.0 - 1e-5), "{limits:?}: {scale}");
        }
    }
}
