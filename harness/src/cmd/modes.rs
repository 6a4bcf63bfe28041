//! `vbi modes`: natural frequencies of a uniform simply supported beam against the closed form.
use anyhow::Result;
use vbi_fe::reference::{pontelagoscuro, PONTELAGOSCURO_SPAN};

/// Arguments of `vbi modes` (defaults: the Pontelagoscuro equivalent beam).
#[derive(clap::Args)]
pub struct Args {
    /// Span (m).
    #[arg(long, default_value_t = PONTELAGOSCURO_SPAN)]
    span: f64,
    /// EI (N·m²).
    #[arg(long, default_value_t = pontelagoscuro().ei)]
    ei: f64,
    /// Mass per length (kg/m).
    #[arg(long, default_value_t = pontelagoscuro().mass_per_length)]
    mass: f64,
    /// Elements.
    #[arg(long, default_value_t = pontelagoscuro().elements)]
    elements: usize,
    /// How many to print.
    #[arg(long, default_value_t = 5)]
    modes: usize,
}

/// `vbi modes`.
pub fn main(a: Args) -> Result<()> {
    let b = vbi_fe::beam::BeamModel::simply_supported(a.span, a.elements, a.ei, a.mass)?.assemble()?;
    let md = vbi_fe::eigen::modes(&b.k, &b.m, &[])?;
    println!("mode,frequency_hz,closed_form_hz");
    for (j, f) in md.frequencies_hz().iter().take(a.modes).enumerate() {
        let jf = (j + 1) as f64;
        let exact = (jf * std::f64::consts::PI / a.span).powi(2) * (a.ei / a.mass).sqrt() / (2.0 * std::f64::consts::PI);
        println!("{},{f:.6},{exact:.6}", j + 1);
    }
    Ok(())
}
