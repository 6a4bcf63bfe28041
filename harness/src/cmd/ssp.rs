//! `vbi ssp`: a scenario as an SSP 1.0 package.
use anyhow::{ensure, Result};
use std::path::PathBuf;
use vbi_cosim::scenario::Scenario;

/// Arguments of `vbi ssp`.
#[derive(clap::Args)]
pub struct Args {
    /// Scenario file (default: the built-in scenario, its FMUs built into a temporary directory).
    scenario: Option<PathBuf>,
    /// The .ssp to write (must not exist).
    #[arg(short, long, default_value = "vbi.ssp")]
    out: PathBuf,
}

/// `vbi ssp`.
pub fn main(a: Args) -> Result<()> {
    ensure!(!a.out.exists(), "{} already exists; remove it or choose another path (nothing was written)", a.out.display());
    let tmp = tempfile::tempdir()?;
    let sc = match &a.scenario {
        Some(p) => Scenario::from_file(p)?,
        None => {
            let mut sc = super::default_scenario(tmp.path())?;
            for f in &mut sc.fmu {
                f.path = tmp.path().join(&f.path);
            }
            sc
        }
    };
    vbi_cosim::ssp::write_ssp(&sc, &a.out)?;
    eprintln!("wrote {} ({} FMUs)", a.out.display(), sc.fmu.len());
    Ok(())
}
