//! `vbi rainflow`: rainflow-count the stress histories of a CSV file (one column per history).
use anyhow::{Context, Result};
use std::path::PathBuf;
use vbi_fatigue::histories::parse_csv;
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

/// `vbi rainflow`.
pub fn main(a: Args) -> Result<()> {
    let file = a.input.display().to_string();
    let text = vbi_io::read_text(&a.input, vbi_io::MAX_TEXT_BYTES)?;
    // every history counted before anything is printed or written: a bad column leaves no output
    let mut counted = Vec::new();
    for (name, x) in parse_csv(&text, &file)? {
        let cycles = count(&name, &x, a.residue).with_context(|| file.clone())?;
        counted.push((name, cycles));
    }
    let mut json = serde_json::Map::new();
    for (name, cycles) in counted {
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
