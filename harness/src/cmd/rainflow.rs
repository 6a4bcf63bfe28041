//! `vbi rainflow`: rainflow-count the stress histories of a CSV file (one column per history).
use anyhow::{bail, Context, Result};
use std::path::PathBuf;
use vbi_fatigue::rainflow::{count, Residue};

/// Arguments of `vbi rainflow`.
#[derive(clap::Args)]
pub struct Args {
    /// CSV: a header of history names, then one row per sample; a shorter history leaves its
    /// trailing cells empty.
    input: PathBuf,
    /// The residue: half cycles (ASTM) or the block repeated.
    #[arg(long, default_value = "half")]
    residue: Residue,
    /// Write the cycles as JSON here (`{history: [[range, mean, count, start, end], …]}`);
    /// default: a range/count table per history on stdout.
    #[arg(short, long)]
    out: Option<PathBuf>,
}

/// Read ragged columns; errors name file, line and column.
fn columns(text: &str, file: &str) -> Result<Vec<(String, Vec<f64>)>> {
    let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty());
    let Some((_, header)) = lines.next() else { bail!("{file}: empty file") };
    let mut cols: Vec<(String, Vec<f64>, bool)> = header.split(',').map(|h| (h.trim().to_string(), Vec::new(), false)).collect();
    for (i, l) in lines {
        let cells: Vec<&str> = l.split(',').map(str::trim).collect();
        if cells.len() > cols.len() {
            bail!("{file}:{}: {} cells for {} columns", i + 1, cells.len(), cols.len());
        }
        for (k, (name, v, ended)) in cols.iter_mut().enumerate() {
            match cells.get(k).copied().unwrap_or("") {
                "" => *ended = true,
                s if *ended => bail!("{file}:{}: column '{name}': '{s}' after an empty cell", i + 1),
                s => v.push(s.parse().with_context(|| format!("{file}:{}: column '{name}': '{s}' is not a number", i + 1))?),
            }
        }
    }
    Ok(cols.into_iter().map(|(n, v, _)| (n, v)).collect())
}

/// `vbi rainflow`.
pub fn main(a: Args) -> Result<()> {
    let file = a.input.display().to_string();
    let text = std::fs::read_to_string(&a.input).with_context(|| format!("reading {file}"))?;
    let mut json = serde_json::Map::new();
    for (name, x) in columns(&text, &file)? {
        let cycles = count(&name, &x, a.residue).with_context(|| file.clone())?;
        if a.out.is_none() {
            println!("# {name}: {} cycles (range, mean, count)", cycles.len());
            for c in &cycles {
                println!("{},{},{}", c.range, c.mean, c.count);
            }
        }
        let rows: Vec<serde_json::Value> = cycles.iter().map(|c| serde_json::json!([c.range, c.mean, c.count, c.start, c.end])).collect();
        json.insert(name, rows.into());
    }
    if let Some(out) = &a.out {
        vbi_report::write_atomic(out, serde_json::to_string(&json)?.as_bytes())?;
    }
    Ok(())
}
