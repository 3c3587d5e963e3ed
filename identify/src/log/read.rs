//! Parsing a log's text: the header, then one row per sample.

use super::JointLog;
use super::error::{LogError, excerpt};
use super::header::{Header, parse_header};
use crate::JointSeries;

/// Lines that carry content, with their 1-based line numbers: blank lines and `#` comments are
/// skipped, surrounding whitespace (and the `\r` of `\r\n`) removed.
fn content_lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.split('\n').enumerate().map(|(i, l)| (i + 1, l.trim())).filter(|(_, l)| !l.is_empty() && !l.starts_with('#'))
}

/// Text to a log for `dof` joints.
pub(crate) fn parse(text: &str, dof: usize) -> Result<JointLog, LogError> {
    if dof == 0 {
        return Err(LogError::NoJoints);
    }
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut lines = content_lines(text);
    let (header_line, header_text) = lines.next().ok_or(LogError::Empty)?;
    if is_numeric_row(header_text) {
        return Err(LogError::MissingHeader { line: header_line });
    }
    let header = parse_header(header_text, header_line, dof)?;
    let mut table = Table::new(&header);
    for (line, text) in lines {
        table.push_row(line, text)?;
    }
    table.into_log()
}

/// Bytes to a log. Bytes that are not UTF-8 become U+FFFD: harmless in a comment, and a field
/// holding one fails as "not a number" with its line and column.
pub(crate) fn parse_bytes(bytes: &[u8], dof: usize) -> Result<JointLog, LogError> {
    parse(&String::from_utf8_lossy(bytes), dof)
}

fn is_numeric_row(text: &str) -> bool {
    text.split(',').all(|f| f.trim().parse::<f64>().is_ok())
}

/// The values read so far, one vector per header field.
struct Table<'h> {
    header: &'h Header,
    fields: Vec<Vec<f64>>,
    lines: Vec<usize>,
}

impl<'h> Table<'h> {
    fn new(header: &'h Header) -> Self {
        Table { header, fields: vec![Vec::new(); header.names.len()], lines: Vec::new() }
    }

    fn push_row(&mut self, line: usize, text: &str) -> Result<(), LogError> {
        let expected = self.header.names.len();
        let found = text.bytes().filter(|&b| b == b',').count() + 1;
        if found != expected {
            return Err(LogError::FieldCount { line, expected, found, header_line: self.header.line });
        }
        for ((field, column), name) in text.split(',').zip(&mut self.fields).zip(&self.header.names) {
            column.push(parse_value(field.trim(), line, name)?);
        }
        self.check_time(line)?;
        self.lines.push(line);
        Ok(())
    }

    /// The newest `t` must come after the one before it.
    fn check_time(&self, line: usize) -> Result<(), LogError> {
        let t = &self.fields[self.header.time];
        if let ([.., previous, now], Some(&previous_line)) = (t.as_slice(), self.lines.last())
            && now <= previous
        {
            return Err(LogError::TimeNotIncreasing { line, t: *now, previous_line, previous: *previous });
        }
        Ok(())
    }

    fn into_log(self) -> Result<JointLog, LogError> {
        if self.lines.is_empty() {
            return Err(LogError::NoRows { header_line: self.header.line });
        }
        let (fields, rows) = (&self.fields, self.lines.len());
        let series = |positions: &[usize]| {
            let values = (0..rows).flat_map(|k| positions.iter().map(move |&p| fields[p][k])).collect();
            JointSeries::from_flat(positions.len(), values)
        };
        let h = self.header;
        // `series` fails only for zero joints, which `parse` refused.
        Ok(JointLog {
            t: fields[h.time].clone(),
            q: series(&h.q).ok_or(LogError::NoJoints)?,
            tau: series(&h.tau).ok_or(LogError::NoJoints)?,
            qd: h.qd.as_deref().and_then(series),
            qdd: h.qdd.as_deref().and_then(series),
            lines: self.lines,
        })
    }
}

fn parse_value(field: &str, line: usize, column: &str) -> Result<f64, LogError> {
    // The error's strings are built only on failure: this runs for every field.
    match field.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(LogError::NonFinite { line, column: column.to_string(), text: excerpt(field) }),
        Err(_) => Err(LogError::NotANumber { line, column: column.to_string(), text: excerpt(field) }),
    }
}
