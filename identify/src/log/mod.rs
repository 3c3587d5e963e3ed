//! The joint log: what the robot did along an excitation trajectory.
//!
//! A log is CSV text: a header line naming the columns, then one row per sample of
//! comma-separated numbers. The columns, in any order, are `t` (s), `q1..qn` (rad or m),
//! `tau1..taun` (N m or N), and optionally all of `qd1..qdn` and all of `qdd1..qddn`, where `n`
//! is the robot's joint count, which the caller gives. Whitespace around fields, `\r\n` line
//! endings, blank lines and `#` comment lines are allowed. `t` must strictly increase.
//!
//! ```
//! use js10_identify::log::JointLog;
//! let text = "# a 1-joint log\nt, q1, tau1\n0.000, 0.10, 1.5\n0.001, 0.11, 1.4\n";
//! let log = JointLog::parse(text, 1).unwrap();
//! assert_eq!((log.len(), log.t()[1], log.q().at(1)), (2, 0.001, Some(&[0.11][..])));
//!
//! let error = JointLog::parse("t,q1,tau1\n0,0.1,oops\n", 1).unwrap_err();
//! assert_eq!(error.to_string(), "line 2, column `tau1`: `oops` is not a number; write a decimal number such as 0.25 or 1.5e-3");
//! ```

mod error;
mod header;
mod read;
mod write;

pub use error::{LogError, WriteError};
pub use write::{Layout, LogWriter, Row};

use crate::JointSeries;
use std::io::Write;
use std::path::Path;

/// The default relative tolerance of [`JointLog::sample_period`]: 1 % of the mean step.
pub const DEFAULT_RATE_TOLERANCE: f64 = 0.01;

/// A validated joint log: at least one row, every value finite, `t` strictly increasing, every
/// quantity for the same joints at every sample.
#[derive(Clone, Debug, PartialEq)]
pub struct JointLog {
    t: Vec<f64>,
    q: JointSeries,
    tau: JointSeries,
    qd: Option<JointSeries>,
    qdd: Option<JointSeries>,
    /// The file line of each row.
    lines: Vec<usize>,
}

impl JointLog {
    /// Reads a log of a `dof`-joint robot from CSV text.
    pub fn parse(text: &str, dof: usize) -> Result<Self, LogError> {
        read::parse(text, dof)
    }

    /// Reads a log from bytes. Bytes that are not UTF-8 are read as U+FFFD: harmless in a
    /// comment, an error naming the line and column in a field.
    ///
    /// ```
    /// use js10_identify::log::JointLog;
    /// let log = JointLog::from_bytes(b"# \xe9t\xe9\nt,q1,tau1\n0,1,2\n", 1).unwrap();
    /// assert_eq!(log.line(0), Some(3));
    /// ```
    pub fn from_bytes(bytes: &[u8], dof: usize) -> Result<Self, LogError> {
        read::parse_bytes(bytes, dof)
    }

    /// Reads a log file.
    pub fn read_file(path: &Path, dof: usize) -> Result<Self, LogError> {
        let bytes = std::fs::read(path).map_err(|e| LogError::Io { path: path.display().to_string(), message: e.to_string() })?;
        Self::from_bytes(&bytes, dof)
    }

    /// A log from its series, checked as the reader checks a file. Errors name the line each
    /// sample would have if written (the header on line 1, sample `k` on line `k + 2`).
    ///
    /// ```
    /// use js10_identify::{JointSeries, log::JointLog};
    /// let q = JointSeries::from_flat(1, vec![0.0, 0.1]).unwrap();
    /// let tau = JointSeries::from_flat(1, vec![1.0, 1.1]).unwrap();
    /// assert!(JointLog::new(vec![0.0, 0.01], q.clone(), tau.clone(), None, None).is_ok());
    /// let error = JointLog::new(vec![0.0, 0.0], q, tau, None, None).unwrap_err();
    /// assert_eq!(error.line(), Some(3));
    /// ```
    pub fn new(t: Vec<f64>, q: JointSeries, tau: JointSeries, qd: Option<JointSeries>, qdd: Option<JointSeries>) -> Result<Self, LogError> {
        let lines = (0..t.len()).map(|k| k + 2).collect();
        let log = JointLog { t, q, tau, qd, qdd, lines };
        log.check()?;
        Ok(log)
    }

    /// Writes the log (columns `t, q, qd, qdd, tau`, the optional ones if present).
    ///
    /// ```
    /// use js10_identify::log::JointLog;
    /// let log = JointLog::parse("t,tau1,q1\n0,2,1\n0.5,3,1.25\n", 1).unwrap();
    /// let mut out = Vec::new();
    /// log.write_csv(&mut out).unwrap();
    /// assert_eq!(String::from_utf8(out).unwrap(), "t,q1,tau1\n0e0,1e0,2e0\n5e-1,1.25e0,3e0\n");
    /// ```
    pub fn write_csv<W: Write>(&self, out: W) -> Result<(), WriteError> {
        let layout = Layout { dof: self.dof(), velocity: self.qd.is_some(), acceleration: self.qdd.is_some(), torque: true };
        let mut writer = LogWriter::new(out, layout)?;
        fn at(s: &Option<JointSeries>, k: usize) -> Option<&[f64]> {
            s.as_ref().and_then(|s| s.at(k))
        }
        for (k, (&t, (q, tau))) in self.t.iter().zip(self.q.iter().zip(self.tau.iter())).enumerate() {
            writer.write_row(&Row { t, q, qd: at(&self.qd, k), qdd: at(&self.qdd, k), tau: Some(tau) })?;
        }
        writer.finish().map(|_| ())
    }

    /// Writes the log to a file (see [`write_csv`](Self::write_csv)).
    pub fn write_file(&self, path: &Path) -> Result<(), WriteError> {
        self.write_csv(std::io::BufWriter::new(std::fs::File::create(path)?))
    }

    /// The robot's joint count.
    pub fn dof(&self) -> usize {
        self.q.dof()
    }

    /// The number of samples (rows).
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Always false: a log has at least one row.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Sample times (s).
    pub fn t(&self) -> &[f64] {
        &self.t
    }

    /// Joint positions.
    pub fn q(&self) -> &JointSeries {
        &self.q
    }

    /// Joint torques (forces for prismatic joints).
    pub fn tau(&self) -> &JointSeries {
        &self.tau
    }

    /// Logged joint velocities, if the log has them.
    pub fn qd(&self) -> Option<&JointSeries> {
        self.qd.as_ref()
    }

    /// Logged joint accelerations, if the log has them.
    pub fn qdd(&self) -> Option<&JointSeries> {
        self.qdd.as_ref()
    }

    /// The file line of sample `k` (for a log built with [`new`](Self::new): `k + 2`).
    pub fn line(&self, k: usize) -> Option<usize> {
        self.lines.get(k).copied()
    }

    /// The mean sample period, if every step is within `tolerance` (relative) of the median
    /// step; otherwise an error naming the line where the sampling breaks. Needs two rows.
    ///
    /// ```
    /// use js10_identify::log::{JointLog, DEFAULT_RATE_TOLERANCE};
    /// let log = JointLog::parse("t,q1,tau1\n0,0,0\n0.01,0,0\n0.02,0,0\n0.04,0,0\n", 1).unwrap();
    /// let error = log.sample_period(DEFAULT_RATE_TOLERANCE).unwrap_err();
    /// assert_eq!(error.line(), Some(5)); // a sample lost between lines 4 and 5
    /// ```
    pub fn sample_period(&self, tolerance: f64) -> Result<f64, LogError> {
        self.require_rows(2, "a sample rate needs two samples")?;
        let steps: Vec<f64> = self.t.windows(2).map(|p| p[1] - p[0]).collect();
        // The median: one lost sample must not shift the reference it is measured against.
        let mut sorted = steps.clone();
        let (_, &mut median, _) = sorted.select_nth_unstable_by(steps.len() / 2, f64::total_cmp);
        for (k, &dt) in steps.iter().enumerate() {
            // False for a NaN tolerance too.
            let uniform = (dt - median).abs() <= tolerance * median;
            if !uniform {
                let line = self.lines.get(k + 1).copied().unwrap_or(k + 3);
                return Err(LogError::NonUniformSampling { line, dt, expected: median, tolerance });
            }
        }
        Ok((self.t[self.len() - 1] - self.t[0]) / steps.len() as f64)
    }

    /// `Ok` if the log has at least `needed` rows; otherwise an error that gives `reason` (why
    /// that many are needed, e.g. "identifying 13 parameters needs more samples than parameters").
    ///
    /// ```
    /// use js10_identify::log::JointLog;
    /// let log = JointLog::parse("t,q1,tau1\n0,0,0\n", 1).unwrap();
    /// let error = log.require_rows(14, "identifying 13 parameters needs more samples than parameters").unwrap_err();
    /// assert!(error.to_string().starts_with("the log has 1 row but needs at least 14: identifying 13"));
    /// ```
    pub fn require_rows(&self, needed: usize, reason: &str) -> Result<(), LogError> {
        if self.len() >= needed {
            return Ok(());
        }
        Err(LogError::TooFewRows { rows: self.len(), needed, reason: reason.to_string() })
    }

    /// The checks [`parse`](Self::parse) makes, for a log built from series.
    fn check(&self) -> Result<(), LogError> {
        if self.t.is_empty() {
            return Err(LogError::NoRows { header_line: 1 });
        }
        let dof = self.dof();
        let named = [("q", Some(&self.q)), ("tau", Some(&self.tau)), ("qd", self.qd.as_ref()), ("qdd", self.qdd.as_ref())];
        for (name, series) in named {
            let Some(series) = series else { continue };
            let shape = |expected, found, of| LogError::Shape { quantity: name.to_string(), expected, found, of };
            if series.dof() != dof {
                return Err(shape(dof, series.dof(), "joints"));
            }
            if series.len() != self.len() {
                return Err(shape(self.len(), series.len(), "samples"));
            }
            self.check_finite(name, series)?;
        }
        self.check_time()
    }

    fn check_finite(&self, name: &str, series: &JointSeries) -> Result<(), LogError> {
        let dof = series.dof();
        match series.as_flat().iter().position(|v| !v.is_finite()) {
            None => Ok(()),
            Some(i) => Err(LogError::NonFinite {
                line: self.lines.get(i / dof).copied().unwrap_or(0),
                column: format!("{name}{}", i % dof + 1),
                text: series.as_flat()[i].to_string(),
            }),
        }
    }

    fn check_time(&self) -> Result<(), LogError> {
        let line = |k: usize| self.lines.get(k).copied().unwrap_or(0);
        if let Some(k) = self.t.iter().position(|t| !t.is_finite()) {
            return Err(LogError::NonFinite { line: line(k), column: "t".into(), text: self.t[k].to_string() });
        }
        match self.t.windows(2).position(|p| p[1] <= p[0]) {
            None => Ok(()),
            Some(k) => {
                Err(LogError::TimeNotIncreasing { line: line(k + 1), t: self.t[k + 1], previous_line: line(k), previous: self.t[k] })
            }
        }
    }
}

#[cfg(test)]
mod tests;
