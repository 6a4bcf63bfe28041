//! # Stress histories as CSV: the reader of `vbi rainflow`
//!
//! A header of history names, then one row per sample; a shorter history leaves its trailing
//! cells empty (ragged columns). Every cell must be a finite number; a history's name must be
//! unique and not empty. Errors name the file, the 1-based line and the column.
//!
//! The reader is bounded: at most [`MAX_HISTORIES`] columns (a header of a million commas asks
//! for nothing).
#![deny(clippy::indexing_slicing)]
use crate::error::{FatigueError, Result};

/// The most histories one file may hold.
pub const MAX_HISTORIES: usize = 100_000;

fn ferr(file: &str, line: usize, field: &str, reason: String) -> FatigueError {
    FatigueError::File { file: file.into(), line, field: field.into(), reason }
}

/// Parse ragged columns of stress samples.
pub fn parse_csv(text: &str, file: &str) -> Result<Vec<(String, Vec<f64>)>> {
    let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty());
    let Some((h, header)) = lines.next() else {
        return Err(ferr(file, 1, "header", "empty file: expected a header of history names".into()));
    };
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    if names.len() > MAX_HISTORIES {
        return Err(ferr(file, h + 1, "header", format!("{} columns; the limit is {MAX_HISTORIES}", names.len())));
    }
    for (k, n) in names.iter().enumerate() {
        if n.is_empty() {
            return Err(ferr(file, h + 1, &format!("column {}", k + 1), "empty history name".into()));
        }
        if names.iter().take(k).any(|m| m == n) {
            return Err(ferr(file, h + 1, n, format!("history '{n}' named twice")));
        }
    }
    let mut cols: Vec<(String, Vec<f64>, bool)> = names.iter().map(|n| (n.to_string(), Vec::new(), false)).collect();
    for (i, l) in lines {
        let cells: Vec<&str> = l.split(',').map(str::trim).collect();
        if cells.len() > cols.len() {
            return Err(ferr(file, i + 1, "row", format!("{} cells for {} columns", cells.len(), cols.len())));
        }
        for (k, (name, v, ended)) in cols.iter_mut().enumerate() {
            match cells.get(k).copied().unwrap_or("") {
                "" => *ended = true,
                s if *ended => {
                    return Err(ferr(file, i + 1, name, format!("'{s}' after an empty cell (a history ends at its first empty cell)")))
                }
                s => match s.parse::<f64>() {
                    Ok(x) if x.is_finite() => v.push(x),
                    Ok(x) => return Err(ferr(file, i + 1, name, format!("{x} is not finite"))),
                    Err(_) => return Err(ferr(file, i + 1, name, format!("'{s}' is not a number"))),
                },
            }
        }
    }
    Ok(cols.into_iter().map(|(n, v, _)| (n, v)).collect())
}

#[cfg(test)]
#[allow(clippy::indexing_slicing)]
mod tests {
    use super::*;

    #[test]
    fn ragged_columns_and_errors_by_line_and_column() {
        let h = parse_csv("a, b\n1,2\n3,\n5,\n", "s.csv").unwrap();
        assert_eq!(h, vec![("a".into(), vec![1.0, 3.0, 5.0]), ("b".into(), vec![2.0])]);
        let e = |t: &str| parse_csv(t, "s.csv").unwrap_err().to_string();
        assert_eq!(e(""), "s.csv:1: field 'header': empty file: expected a header of history names");
        assert_eq!(e("a,b\n1,2\n3,x\n"), "s.csv:3: field 'b': 'x' is not a number");
        assert_eq!(e("a,b\n1,2\n3,nan\n"), "s.csv:3: field 'b': NaN is not finite");
        assert_eq!(e("a,b\n1,\n3,4\n"), "s.csv:3: field 'b': '4' after an empty cell (a history ends at its first empty cell)");
        assert_eq!(e("a,a\n1,2\n"), "s.csv:1: field 'a': history 'a' named twice");
        assert_eq!(e("a,,b\n"), "s.csv:1: field 'column 2': empty history name");
        assert_eq!(e("a\n1,2\n"), "s.csv:2: field 'row': 2 cells for 1 columns");
    }
}
