//! CSV tables of time series: a header, then one row per sample, numbers in `{:.10e}`.
use std::fmt::Write;

/// A table of columns of numbers with extra integer/float columns written by the caller.
#[derive(Debug, Clone, Default)]
pub struct Table {
    /// Column names.
    pub columns: Vec<String>,
    /// Rows (each as long as `columns`).
    pub rows: Vec<Vec<f64>>,
}

impl Table {
    /// The CSV text, with `extra(k)` appended to row k (e.g. `",3,1.2e-1"`) and `extra_header`
    /// to the header.
    pub fn to_csv(&self, extra_header: &str, extra: impl Fn(usize) -> String) -> String {
        let mut csv = String::new();
        csv.push_str(&self.columns.join(","));
        csv.push_str(extra_header);
        csv.push('\n');
        for (k, row) in self.rows.iter().enumerate() {
            let line: Vec<String> = row.iter().map(|v| format!("{v:.10e}")).collect();
            csv.push_str(&line.join(","));
            let _ = writeln!(csv, "{}", extra(k));
        }
        csv
    }

    /// Column `k` as a vector.
    pub fn column(&self, k: usize) -> Vec<f64> {
        self.rows.iter().map(|r| r[k]).collect()
    }
}
