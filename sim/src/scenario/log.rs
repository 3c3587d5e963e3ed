//! A table of logged signals: one row per control cycle, written as CSV.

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
    }
}
