//! Writing logs in the format the reader takes: excitation trajectories, simulation logs.

use super::error::WriteError;
use super::header::Group;
use std::fmt::Write as _;
use std::io::Write;

/// Which column groups a written log has. Columns are written in the order `t`, `q1..qn`,
/// `qd1..qdn`, `qdd1..qddn`, `tau1..taun`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layout {
    /// The joint count n.
    pub dof: usize,
    /// With `qd1..qdn`.
    pub velocity: bool,
    /// With `qdd1..qddn`.
    pub acceleration: bool,
    /// With `tau1..taun` (a log to be read back needs them).
    pub torque: bool,
}

impl Layout {
    /// The header names, in column order.
    ///
    /// ```
    /// use js10_identify::log::Layout;
    /// let layout = Layout { dof: 2, velocity: true, acceleration: false, torque: true };
    /// assert_eq!(layout.header().join(","), "t,q1,q2,qd1,qd2,tau1,tau2");
    /// ```
    pub fn header(&self) -> Vec<String> {
        let mut names = vec!["t".to_string()];
        for group in self.groups() {
            names.extend((0..self.dof).map(|j| group.name(j)));
        }
        names
    }

    fn groups(&self) -> impl Iterator<Item = Group> + use<> {
        let present = [true, self.velocity, self.acceleration, self.torque];
        Group::ALL.into_iter().zip(present).filter(|(_, p)| *p).map(|(g, _)| g)
    }
}

/// One sample to write: the quantities the [`Layout`] has must be `Some`, the others `None`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Row<'a> {
    /// Time (s).
    pub t: f64,
    /// Positions, one per joint.
    pub q: &'a [f64],
    /// Velocities, if the layout has them.
    pub qd: Option<&'a [f64]>,
    /// Accelerations, if the layout has them.
    pub qdd: Option<&'a [f64]>,
    /// Torques, if the layout has them.
    pub tau: Option<&'a [f64]>,
}

impl<'a> Row<'a> {
    fn group(&self, group: Group) -> Option<&'a [f64]> {
        match group {
            Group::Q => Some(self.q),
            Group::Qd => self.qd,
            Group::Qdd => self.qdd,
            Group::Tau => self.tau,
        }
    }
}

/// Writes a header, then rows, refusing anything the reader would refuse (wrong joint counts,
/// non-finite values, time not increasing), so that every file it writes reads back.
///
/// Numbers are written in the shortest form that reads back to the same `f64`. Rows are
/// written one `write_all` each: wrap a file in a `BufWriter`.
///
/// ```
/// use js10_identify::log::{Layout, LogWriter, Row};
/// let layout = Layout { dof: 1, velocity: false, acceleration: false, torque: true };
/// let mut writer = LogWriter::new(Vec::new(), layout).unwrap();
/// writer.write_row(&Row { t: 0.0, q: &[0.5], qd: None, qdd: None, tau: Some(&[-2.0]) }).unwrap();
/// let text = String::from_utf8(writer.finish().unwrap()).unwrap();
/// assert_eq!(text, "t,q1,tau1\n0e0,5e-1,-2e0\n");
/// ```
pub struct LogWriter<W: Write> {
    out: W,
    layout: Layout,
    /// The file line the next row goes to.
    line: usize,
    previous_t: Option<f64>,
    buffer: String,
}

impl<W: Write> LogWriter<W> {
    /// Writes the header.
    pub fn new(mut out: W, layout: Layout) -> Result<Self, WriteError> {
        if layout.dof == 0 {
            return Err(WriteError::NoJoints);
        }
        writeln!(out, "{}", layout.header().join(","))?;
        Ok(LogWriter { out, layout, line: 2, previous_t: None, buffer: String::new() })
    }

    /// Writes `# text` lines (one per line of `text`): the reader skips them.
    pub fn comment(&mut self, text: &str) -> Result<(), WriteError> {
        for line in text.lines() {
            writeln!(self.out, "# {line}")?;
            self.line += 1;
        }
        Ok(())
    }

    /// Checks and writes one row.
    pub fn write_row(&mut self, row: &Row<'_>) -> Result<(), WriteError> {
        self.check(row)?;
        self.buffer.clear();
        let _ = write!(self.buffer, "{:e}", row.t);
        for group in self.layout.groups() {
            for v in row.group(group).unwrap_or_default() {
                let _ = write!(self.buffer, ",{v:e}");
            }
        }
        self.buffer.push('\n');
        self.out.write_all(self.buffer.as_bytes())?;
        self.previous_t = Some(row.t);
        self.line += 1;
        Ok(())
    }

    /// Flushes and returns the output.
    pub fn finish(mut self) -> Result<W, WriteError> {
        self.out.flush()?;
        Ok(self.out)
    }

    fn check(&self, row: &Row<'_>) -> Result<(), WriteError> {
        let line = self.line;
        if !row.t.is_finite() {
            return Err(WriteError::NonFinite { line, column: "t".into(), value: row.t });
        }
        if let Some(previous) = self.previous_t.filter(|&p| row.t <= p) {
            return Err(WriteError::TimeNotIncreasing { line, t: row.t, previous });
        }
        let wanted = [true, self.layout.velocity, self.layout.acceleration, self.layout.torque];
        for (group, in_layout) in Group::ALL.into_iter().zip(wanted) {
            match (row.group(group), in_layout) {
                (Some(values), true) => self.check_values(values, group)?,
                (None, false) => {}
                (_, in_layout) => return Err(WriteError::Layout { line, quantity: group.prefix(), in_layout }),
            }
        }
        Ok(())
    }

    fn check_values(&self, values: &[f64], group: Group) -> Result<(), WriteError> {
        let (line, expected) = (self.line, self.layout.dof);
        if values.len() != expected {
            return Err(WriteError::Shape { line, quantity: group.prefix(), expected, found: values.len() });
        }
        match values.iter().position(|v| !v.is_finite()) {
            Some(j) => Err(WriteError::NonFinite { line, column: group.name(j), value: values[j] }),
            None => Ok(()),
        }
    }
}
