//! A committed CSV file, checked when it is read: every column a figure reads is there, and every
//! cell of a numeric column is a number or empty (an absent value, such as the first row's
//! observed order). A stale or hand-edited file is reported naming the file, the line, the column
//! and the cell, instead of being drawn as NaN or stopping the program.

use std::path::{Path, PathBuf};

use super::ReportError;

/// The columns a figure reads from one file.
#[derive(Clone, Copy, Debug, Default)]
pub struct Columns<'a> {
    /// Read as text (labels, filters).
    pub text: &'a [&'a str],
    /// Read as numbers; each cell must parse as `f64` or be empty.
    pub numbers: &'a [&'a str],
}

/// A CSV file read as strings, with typed access by column name.
#[derive(Clone, Debug)]
pub struct Table {
    /// Where it was read from, for messages.
    pub path: PathBuf,
    /// The header row.
    pub headers: Vec<String>,
    /// The records, one string per column.
    pub rows: Vec<Vec<String>>,
}

impl Table {
    /// Reads `path` and checks `columns`; `Ok(None)` when the file does not exist.
    pub fn read(path: &Path, columns: Columns) -> Result<Option<Table>, ReportError> {
        if !path.exists() {
            return Ok(None);
        }
        let err = |e: csv::Error| ReportError(format!("{}: {e}", path.display()));
        let mut r = csv::Reader::from_path(path).map_err(err)?;
        let headers = r.headers().map_err(err)?.iter().map(String::from).collect();
        let rows = r
            .records()
            .map(|rec| rec.map(|r| r.iter().map(String::from).collect()))
            .collect::<Result<_, _>>()
            .map_err(err)?;
        let t = Table {
            path: path.to_path_buf(),
            headers,
            rows,
        };
        t.check(columns)?;
        Ok(Some(t))
    }

    fn check(&self, columns: Columns) -> Result<(), ReportError> {
        for name in columns.text.iter().chain(columns.numbers) {
            if !self.headers.iter().any(|h| h == name) {
                return Err(ReportError(format!(
                    "{}: no column `{name}` (the columns are {})",
                    self.path.display(),
                    self.headers.join(", ")
                )));
            }
        }
        for name in columns.numbers {
            let c = self.col(name);
            for (k, row) in self.rows.iter().enumerate() {
                let cell = &row[c];
                if !cell.is_empty() && cell.parse::<f64>().is_err() {
                    return Err(ReportError(format!(
                        "{}: line {}: column `{name}`: `{cell}` is not a number",
                        self.path.display(),
                        k + 2
                    )));
                }
            }
        }
        Ok(())
    }

    /// The index of a column; only columns checked at [`Table::read`] may be asked for (asking
    /// for another is a bug in the figure, not in the file).
    fn col(&self, name: &str) -> usize {
        self.headers
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("{}: column {name} was not declared", self.path.display()))
    }

    /// The value of `column` in `row`.
    pub fn get<'a>(&'a self, row: &'a [String], column: &str) -> &'a str {
        &row[self.col(column)]
    }

    /// The value of a numeric `column` in `row`; NaN where the cell is empty (absent).
    pub fn num(&self, row: &[String], column: &str) -> f64 {
        let cell = &row[self.col(column)];
        if cell.is_empty() {
            f64::NAN
        } else {
            cell.parse().expect("numeric cells are checked at read")
        }
    }

    /// Writes the table as CSV (atomically).
    pub fn write(&self, path: &Path) -> Result<(), ReportError> {
        let err = |e: String| ReportError(format!("{}: {e}", path.display()));
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record(&self.headers)
            .map_err(|e| err(e.to_string()))?;
        for r in &self.rows {
            w.write_record(r).map_err(|e| err(e.to_string()))?;
        }
        let bytes = w.into_inner().map_err(|e| err(e.to_string()))?;
        crate::io::write_atomic(path, &bytes).map_err(|e| err(e.to_string()))
    }

    /// Distinct values of `column`, in order of first appearance.
    pub fn distinct(&self, column: &str) -> Vec<String> {
        let c = self.col(column);
        let mut out: Vec<String> = Vec::new();
        for r in &self.rows {
            if !out.contains(&r[c]) {
                out.push(r[c].clone());
            }
        }
        out
    }
}
