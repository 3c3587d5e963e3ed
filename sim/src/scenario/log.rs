//! A table of logged signals: one row per control cycle, written as CSV and read back.

use std::fmt;
use std::io::{self, Write};
use std::path::Path;

/// Named columns of `f64`, filled a row at a time.
#[derive(Clone, Debug, PartialEq)]
pub struct Log {
    columns: Vec<String>,
    values: Vec<f64>,
}

impl Log {
    pub fn new<S: Into<String>>(columns: impl IntoIterator<Item = S>) -> Self {
        Log { columns: columns.into_iter().map(Into::into).collect(), values: Vec::new() }
    }

    /// Appends a row: a short one is padded with NaN, a long one cut to the column count, so the
    /// table stays rectangular.
    pub fn push(&mut self, row: &[f64]) {
        let n = self.columns.len();
        self.values.extend(row.iter().copied().chain(std::iter::repeat(f64::NAN)).take(n));
    }

    /// Room for `rows` more rows.
    pub fn reserve(&mut self, rows: usize) {
        self.values.reserve(rows * self.columns.len());
    }

    pub fn columns(&self) -> &[String] {
        &self.columns
    }

    pub fn rows(&self) -> usize {
        if self.columns.is_empty() { 0 } else { self.values.len() / self.columns.len() }
    }

    /// One column's values, or `None` for an unknown name.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let i = self.columns.iter().position(|c| c == name)?;
        Some(self.values.iter().skip(i).step_by(self.columns.len()).copied().collect())
    }

    /// Row `r`, or `None` past the last.
    pub fn row(&self, r: usize) -> Option<&[f64]> {
        let n = self.columns.len();
        self.values.get(r * n..(r + 1) * n)
    }

    /// Every row in order.
    pub fn iter_rows(&self) -> impl Iterator<Item = &[f64]> {
        self.values.chunks_exact(self.columns.len().max(1))
    }

    pub fn write_csv(&self, path: &Path) -> io::Result<()> {
        let mut out = io::BufWriter::new(std::fs::File::create(path)?);
        writeln!(out, "{}", self.columns.join(","))?;
        for values in self.iter_rows() {
            let row: Vec<String> = values.iter().map(|v| format!("{v:e}")).collect();
            writeln!(out, "{}", row.join(","))?;
        }
        out.flush()
    }

    /// Reads a log in the format [`Log::write_csv`] writes: a header of unique column names,
    /// then rows of as many numbers (`NaN` and `inf` allowed). Blank lines are skipped.
    ///
    /// ```
    /// let log = js10_sim::Log::from_csv("t,x\n0,1.5\n1e-3,-2\n").unwrap();
    /// assert_eq!(log.column("x"), Some(vec![1.5, -2.0]));
    /// let e = js10_sim::Log::from_csv("t,x\n0,oops\n").unwrap_err();
    /// assert_eq!(e.to_string(), "line 2, column `x`: `oops` is not a number (write a decimal such as 0.25 or 2.5e-3)");
    /// ```
    pub fn from_csv(text: &str) -> Result<Log, LogError> {
        let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty());
        let (_, header) = lines.next().ok_or(LogError::Empty)?;
        let mut log = Log::new(parse_header(header)?);
        for (index, line) in lines {
            log.push(&parse_row(&log.columns, index + 1, line)?);
        }
        Ok(log)
    }

    /// Reads a CSV log from a file (see [`Log::from_csv`]).
    pub fn read_csv(path: &Path) -> Result<Log, LogError> {
        let text = std::fs::read_to_string(path).map_err(|e| LogError::Io(format!("cannot read {}: {e}", path.display())))?;
        Log::from_csv(&text)
    }
}

/// Why a CSV log could not be read: each says where and how to fix it.
#[derive(Clone, Debug, PartialEq)]
pub enum LogError {
    /// The file could not be read.
    Io(String),
    /// No header line.
    Empty,
    /// Header column `column` (1-based) is empty or repeats an earlier name.
    Header { column: usize, name: String },
    /// Line `line` has `found` fields where the header has `expected`.
    Width { line: usize, expected: usize, found: usize },
    /// Line `line`'s field in column `column` is not a number.
    Value { line: usize, column: String, text: String },
}

impl fmt::Display for LogError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LogError::Io(e) => f.write_str(e),
            LogError::Empty => f.write_str("the log is empty: its first line must name the columns, e.g. `t,x,y,z`"),
            LogError::Header { column, name } if name.is_empty() => {
                write!(f, "line 1, column {column}: the column has no name (give every column a name, comma-separated)")
            }
            LogError::Header { column, name } => {
                write!(f, "line 1, column {column}: `{name}` names an earlier column too (give each column its own name)")
            }
            LogError::Width { line, expected, found } => write!(
                f,
                "line {line}: {found} values but the header names {expected} columns (give one number per column, comma-separated)"
            ),
            LogError::Value { line, column, text } => {
                write!(f, "line {line}, column `{column}`: `{text}` is not a number (write a decimal such as 0.25 or 2.5e-3)")
            }
        }
    }
}

impl std::error::Error for LogError {}

fn parse_header(line: &str) -> Result<Vec<String>, LogError> {
    let mut names: Vec<String> = Vec::new();
    for (i, name) in line.split(',').map(str::trim).enumerate() {
        if name.is_empty() || names.iter().any(|n| n == name) {
            return Err(LogError::Header { column: i + 1, name: name.into() });
        }
        names.push(name.into());
    }
    Ok(names)
}

/// One data row; `line` is 1-based, for the message.
fn parse_row(columns: &[String], line: usize, text: &str) -> Result<Vec<f64>, LogError> {
    let fields: Vec<&str> = text.split(',').map(str::trim).collect();
    if fields.len() != columns.len() {
        return Err(LogError::Width { line, expected: columns.len(), found: fields.len() });
    }
    fields
        .iter()
        .zip(columns)
        .map(|(field, column)| {
            field.parse().map_err(|_| LogError::Value { line, column: column.clone(), text: field.chars().take(40).collect() })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_rows_and_csv() {
        let mut log = Log::new(["t", "x"]);
        log.push(&[0.0, 1.5]);
        log.push(&[0.001, -2.0]);
        assert_eq!(log.rows(), 2);
        assert_eq!(log.column("x"), Some(vec![1.5, -2.0]));
        assert_eq!(log.column("y"), None);
        assert_eq!((log.row(1), log.row(2)), (Some(&[0.001, -2.0][..]), None));
        let path = std::env::temp_dir().join(format!("js10-log-{}.csv", std::process::id()));
        log.write_csv(&path).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        std::fs::remove_file(&path).ok();
        assert_eq!(text, "t,x\n0e0,1.5e0\n1e-3,-2e0\n");
        assert_eq!(Log::from_csv(&text), Ok(log));
    }

    /// A written log reads back, NaN included; malformed ones name the line and the column.
    #[test]
    fn reading_csv_names_what_is_wrong() {
        let log = Log::from_csv("t, f\n0,NaN\n\n1,inf\n").unwrap();
        assert_eq!((log.rows(), log.row(1)), (2, Some(&[1.0, f64::INFINITY][..])));
        assert!(log.row(0).unwrap()[1].is_nan());
        assert_eq!(Log::from_csv(""), Err(LogError::Empty));
        assert_eq!(Log::from_csv("t,t\n"), Err(LogError::Header { column: 2, name: "t".into() }));
        assert_eq!(Log::from_csv("t,,x\n"), Err(LogError::Header { column: 2, name: "".into() }));
        assert_eq!(Log::from_csv("t,x\n0,1\n0\n"), Err(LogError::Width { line: 3, expected: 2, found: 1 }));
        let e = Log::from_csv("t,x\n0,1,2\n").unwrap_err().to_string();
        assert!(e.contains("line 2") && e.contains("3 values") && e.contains("2 columns"), "{e}");
        let e = Log::read_csv(Path::new("no/such/log.csv")).unwrap_err().to_string();
        assert!(e.contains("no/such/log.csv"), "{e}");
    }
}
