//! A CSV file read as strings, with typed access by column name.

use std::path::Path;

use super::ReportError;

#[derive(Clone, Debug)]
pub struct Table {
    pub headers: Vec<String>,
    pub rows: Vec<Vec<String>>,
}

impl Table {
    /// Reads `path`; `Ok(None)` when the file does not exist.
    pub fn read(path: &Path) -> Result<Option<Table>, ReportError> {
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
        Ok(Some(Table { headers, rows }))
    }

    fn col(&self, name: &str) -> usize {
        self.headers
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("column {name} missing"))
    }

    /// The value of `column` in `row`.
    pub fn get<'a>(&'a self, row: &'a [String], column: &str) -> &'a str {
        &row[self.col(column)]
    }

    /// The value of `column` in `row` as a number (NaN when empty or not a number).
    pub fn num(&self, row: &[String], column: &str) -> f64 {
        row[self.col(column)].parse().unwrap_or(f64::NAN)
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
