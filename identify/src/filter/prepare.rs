//! From a log to the samples identification uses: filtered, differentiated, trimmed.

use super::butterworth::{CutoffPoint, Order};
use super::difference::{first_derivative, second_derivative};
use super::{FilterError, ZeroPhaseFilter};
use crate::JointSeries;
use crate::log::{DEFAULT_RATE_TOLERANCE, JointLog, LogError};

/// How [`prepare_with`] filters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PrepareOptions {
    /// The low-pass cutoff (Hz), in the sense of `cutoff_point`.
    pub cutoff_hz: f64,
    /// The order of one pass.
    pub order: Order,
    /// Which -3 dB point `cutoff_hz` names.
    pub cutoff_point: CutoffPoint,
    /// How far (relative) a time step may stray from the median step: filtering assumes
    /// uniform sampling.
    pub rate_tolerance: f64,
}

impl PrepareOptions {
    /// Order 4, cutoff at the zero-phase -3 dB point, [`DEFAULT_RATE_TOLERANCE`].
    pub fn new(cutoff_hz: f64) -> Self {
        PrepareOptions { cutoff_hz, order: Order::Four, cutoff_point: CutoffPoint::ZeroPhase, rate_tolerance: DEFAULT_RATE_TOLERANCE }
    }
}

/// Where a derivative in [`Samples`] came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Origin {
    /// Logged, then filtered.
    Logged,
    /// The central difference of the filtered logged velocity (the log has qd but no qdd).
    FromLoggedVelocity,
    /// Central differences of the filtered position.
    FromPosition,
}

/// Filtered, differentiated samples of a log, without the ends where the filter is unreliable.
/// Sample `k` is row [`log_index(k)`](Self::log_index) of the log.
#[derive(Clone, Debug, PartialEq)]
pub struct Samples {
    t: Vec<f64>,
    q: JointSeries,
    qd: JointSeries,
    qdd: JointSeries,
    tau: JointSeries,
    trimmed: usize,
    sample_period: f64,
    filter: ZeroPhaseFilter,
    qd_origin: Origin,
    qdd_origin: Origin,
}

/// [`prepare_with`] with [`PrepareOptions::new`]: order 4, zero-phase -3 dB at `cutoff_hz`.
///
/// ```
/// use js10_identify::{filter::prepare, log::JointLog};
/// let mut text = String::from("t,q1,tau1\n");
/// for k in 0..2000 {
///     let t = k as f64 * 1e-3;
///     text += &format!("{t},{},{}\n", t.sin(), 2.0 * t.cos());
/// }
/// let samples = prepare(&JointLog::parse(&text, 1).unwrap(), 20.0).unwrap();
/// let (start, end) = samples.trimmed();
/// assert_eq!(samples.len() + start + end, 2000);
/// for (t, qd) in samples.t().iter().zip(samples.qd().iter()) {
///     assert!((qd[0] - t.cos()).abs() < 1e-5);
/// }
/// ```
pub fn prepare(log: &JointLog, cutoff_hz: f64) -> Result<Samples, FilterError> {
    prepare_with(log, &PrepareOptions::new(cutoff_hz))
}

/// Filters q and tau (and the logged qd, qdd) with one zero-phase low-pass, so torque and motion
/// are treated alike; estimates qd and qdd by central differences when the log lacks them; trims
/// [`ZeroPhaseFilter::edge_samples`] samples at each end.
///
/// Errors: a log sampled non-uniformly (beyond `rate_tolerance`), a cutoff not below the
/// Nyquist frequency, a log too short to keep a sample after trimming.
pub fn prepare_with(log: &JointLog, options: &PrepareOptions) -> Result<Samples, FilterError> {
    let h = log.sample_period(options.rate_tolerance)?;
    let filter = ZeroPhaseFilter::new(options.order, options.cutoff_hz, 1.0 / h, options.cutoff_point)?;
    let edge = filter.edge_samples();
    log.require_rows(edge.saturating_mul(2).saturating_add(1), &trim_reason(&filter, h))?;
    let smooth = |s: &JointSeries| map_columns(s, |x| filter.apply(x));
    let q = smooth(log.q())?;
    let tau = smooth(log.tau())?;
    let (qd, qd_origin) = match log.qd() {
        Some(logged) => (smooth(logged)?, Origin::Logged),
        None => (map_columns(&q, |x| first_derivative(x, h))?, Origin::FromPosition),
    };
    let (qdd, qdd_origin) = match (log.qdd(), log.qd()) {
        (Some(logged), _) => (smooth(logged)?, Origin::Logged),
        // One difference of a logged velocity amplifies noise less than two of the position.
        (None, Some(_)) => (map_columns(&qd, |x| first_derivative(x, h))?, Origin::FromLoggedVelocity),
        (None, None) => (map_columns(&q, |x| second_derivative(x, h))?, Origin::FromPosition),
    };
    let (start, end) = (edge, log.len() - edge);
    Ok(Samples {
        t: log.t()[start..end].to_vec(),
        q: q.slice(start, end),
        qd: qd.slice(start, end),
        qdd: qdd.slice(start, end),
        tau: tau.slice(start, end),
        trimmed: edge,
        sample_period: h,
        filter,
        qd_origin,
        qdd_origin,
    })
}

fn trim_reason(filter: &ZeroPhaseFilter, h: f64) -> String {
    let edge = filter.edge_samples();
    format!(
        "the order-{} zero-phase low-pass at {} Hz on {:.6} Hz samples is unreliable within {edge} samples ({:.4} s) of \
         each end, which are trimmed, and one sample must remain (a higher cutoff trims less)",
        filter.order().get(),
        filter.cutoff_hz(),
        filter.sample_rate_hz(),
        edge as f64 * h
    )
}

/// Applies `f` to each joint's signal.
fn map_columns(series: &JointSeries, f: impl Fn(&[f64]) -> Result<Vec<f64>, FilterError>) -> Result<JointSeries, FilterError> {
    let columns = (0..series.dof()).map(|j| f(&series.column(j))).collect::<Result<Vec<_>, _>>()?;
    let reason = "a joint's filtered signal changed length".to_string();
    JointSeries::from_columns(&columns).ok_or(FilterError::TooShort { samples: 0, needed: series.len(), reason })
}

impl Samples {
    /// Sample times (s).
    pub fn t(&self) -> &[f64] {
        &self.t
    }

    /// Filtered joint positions.
    pub fn q(&self) -> &JointSeries {
        &self.q
    }

    /// Joint velocities (see [`qd_origin`](Self::qd_origin)).
    pub fn qd(&self) -> &JointSeries {
        &self.qd
    }

    /// Joint accelerations (see [`qdd_origin`](Self::qdd_origin)).
    pub fn qdd(&self) -> &JointSeries {
        &self.qdd
    }

    /// Filtered joint torques.
    pub fn tau(&self) -> &JointSeries {
        &self.tau
    }

    /// The number of joints.
    pub fn dof(&self) -> usize {
        self.q.dof()
    }

    /// The number of samples kept.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Never true for samples [`prepare`] returns: at least one is kept.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// The log's sample period (s).
    pub fn sample_period(&self) -> f64 {
        self.sample_period
    }

    /// The filter that was applied.
    pub fn filter(&self) -> &ZeroPhaseFilter {
        &self.filter
    }

    /// Samples trimmed from the start and from the end of the log.
    pub fn trimmed(&self) -> (usize, usize) {
        (self.trimmed, self.trimmed)
    }

    /// The log row (0-based) of sample `k`; [`JointLog::line`] gives its file line.
    pub fn log_index(&self, k: usize) -> usize {
        k + self.trimmed
    }

    /// Where the velocities came from.
    pub fn qd_origin(&self) -> Origin {
        self.qd_origin
    }

    /// Where the accelerations came from.
    pub fn qdd_origin(&self) -> Origin {
        self.qdd_origin
    }

    /// `Ok` if at least `needed` samples were kept; otherwise an error in terms of log rows
    /// (the trimmed ends added back) that gives `reason`, e.g. "identifying 13 parameters needs
    /// more samples than parameters".
    pub fn require_samples(&self, needed: usize, reason: &str) -> Result<(), LogError> {
        if self.len() >= needed {
            return Ok(());
        }
        let ends = 2 * self.trimmed;
        let reason = format!("{reason}, and filtering trims {} rows at each end", self.trimmed);
        Err(LogError::TooFewRows { rows: self.len() + ends, needed: needed.saturating_add(ends), reason })
    }
}
