//! How far the assessed frame is from the measured modes it was calibrated on, sensor by sensor:
//! what the report draws beside the damage.
//!
//! The lowest [`calibration_modes`] of the frame's modes (those of its stress chain), as many as the
//! calibration computes, are paired with the evidence's measured modes by MAC at the sensors
//! (`vbi_update::frame::residuals`, as the calibration pairs them: among all of the chain's modes,
//! a local mode of high frequency can have a higher MAC at a few sensors than the global one). For a
//! pair, the model's shape at the sensors is scaled onto the measured one by least squares
//! (`α = φᵀψ / φᵀφ`, the scale a mode shape leaves free), and the residual at a sensor is
//! `α φₛ − ψₛ` as a share of the measured mode's peak `max |ψ|`. Each sensor is reported with its
//! largest residual over the paired modes and the mode it comes from; each mode with its frequency
//! error and MAC.
use crate::error::Result;

/// Modes the calibration computes and pairs from (`vbi_update::reconstruct::Options`'s default).
pub fn calibration_modes() -> usize {
    vbi_update::reconstruct::Options::default().n_modes
}

/// One measured mode against its model mode.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ModeFit {
    /// Measured mode (1-based).
    pub measured: usize,
    /// Model mode (1-based).
    pub model: usize,
    /// Measured frequency (Hz).
    pub f_measured: f64,
    /// Model frequency (Hz).
    pub f_model: f64,
    /// MAC.
    pub mac: f64,
}

/// One sensor's largest shape residual (module docs).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SensorFit {
    /// Sensor name.
    pub name: String,
    /// Largest |residual| over the paired modes, as a share of the mode's peak.
    pub worst: f64,
    /// The measured mode (1-based) it comes from.
    pub mode: usize,
}

/// The calibration's fit at the assessed frame (module docs).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Calibration {
    /// Where the modes come from.
    pub source: String,
    /// Measurement or a reference model's.
    pub measured: bool,
    /// The modes.
    pub modes: Vec<ModeFit>,
    /// The sensors, in the data's order.
    pub sensors: Vec<SensorFit>,
}

/// The fit of `modes` of `frame` to the evidence's modes (module docs); None when the evidence
/// holds no modes.
pub fn of(frame: &vbi_frame::Frame, modes: &vbi_frame::Modes, ev: &vbi_update::evidence::Evidence) -> Result<Option<Calibration>> {
    let Some(item) = &ev.modes else { return Ok(None) };
    let data = &item.data;
    let shapes = vbi_update::frame::shapes_at_data(frame, modes, data)?;
    let n = calibration_modes().max(data.n_modes()).min(shapes.len());
    let pairs = vbi_update::frame::residuals(&modes.frequencies_hz()[..n], &shapes[..n], data).1;
    let mut sensors: Vec<SensorFit> = data.sensors.iter().map(|s| SensorFit { name: s.name.clone(), worst: 0.0, mode: 0 }).collect();
    for p in &pairs {
        let phi = &shapes[p.model];
        let psi: Vec<f64> = data.shapes.iter().map(|row| row[p.measured]).collect();
        let peak = psi.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let den: f64 = phi.iter().map(|x| x * x).sum();
        if peak <= 0.0 || den <= 0.0 {
            continue;
        }
        let alpha = phi.iter().zip(&psi).map(|(x, y)| x * y).sum::<f64>() / den;
        for (s, (x, y)) in sensors.iter_mut().zip(phi.iter().zip(&psi)) {
            let r = (alpha * x - y).abs() / peak;
            if r > s.worst {
                s.worst = r;
                s.mode = p.measured + 1;
            }
        }
    }
    let modes = pairs
        .iter()
        .map(|p| ModeFit { measured: p.measured + 1, model: p.model + 1, f_measured: p.f_measured, f_model: p.f_model, mac: p.mac })
        .collect();
    let measured = matches!(item.kind, vbi_update::evidence::Kind::Measurement);
    Ok(Some(Calibration { source: item.source.clone(), measured, modes, sensors }))
}

/// The section of the report on the calibration's fit (empty without one).
pub fn markdown(c: Option<&Calibration>) -> String {
    let Some(c) = c else { return String::new() };
    let what = if c.measured { "measured" } else { "reference model's (not a measurement)" };
    let mut md = format!(
        "\n## The assessed model against the {what} modes\n\nFrom {}: each measured mode paired with the model mode of the best MAC at the sensors; a sensor's residual is its largest difference from the measured shape over the paired modes, after the best scale, as a share of the mode's peak (the drawing below).\n\n| measured mode | model mode | f measured (Hz) | f model (Hz) | difference (%) | MAC |\n|---|---|---|---|---|---|\n",
        c.source
    );
    for m in &c.modes {
        md += &format!(
            "| {} | {} | {:.3} | {:.3} | {:+.1} | {:.3} |\n",
            m.measured,
            m.model,
            m.f_measured,
            m.f_model,
            100.0 * (m.f_model - m.f_measured) / m.f_measured,
            m.mac
        );
    }
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_reconstructed_frame_fits_the_shipped_modes_sensor_by_sensor() {
        let frame = vbi_frame::Frame::new(vbi_frame::model::pontelagoscuro_reconstructed()).unwrap();
        let modes = frame.modes(20).unwrap();
        let ev = vbi_update::evidence::pontelagoscuro();
        let c = of(&frame, &modes, &ev).unwrap().unwrap();
        let data = &ev.modes.as_ref().unwrap().data;
        assert_eq!(c.modes.len(), data.n_modes());
        assert_eq!(c.sensors.len(), data.sensors.len());
        assert!(c.measured);
        // a residual is a share of a mode's peak after the best scale: between 0 and about 2
        for s in &c.sensors {
            assert!(s.worst.is_finite() && (0.0..2.0).contains(&s.worst), "{s:?}");
            assert!(s.worst == 0.0 || (1..=data.n_modes()).contains(&s.mode));
        }
        // the same frame's own modes as the "measurement" fit exactly
        let mut own = ev.clone();
        let item = own.modes.as_mut().unwrap();
        let shapes = vbi_update::frame::shapes_at_data(&frame, &modes, &item.data).unwrap();
        for (k, p) in c.modes.iter().enumerate() {
            item.data.frequency_hz[k] = modes.frequencies_hz()[p.model - 1];
            for (s, row) in item.data.shapes.iter_mut().enumerate() {
                row[k] = 2.0 * shapes[p.model - 1][s];
            }
        }
        let exact = of(&frame, &modes, &own).unwrap().unwrap();
        assert!(exact.sensors.iter().all(|s| s.worst < 1e-9), "{:?}", exact.sensors);
        assert!(exact.modes.iter().all(|m| (m.mac - 1.0).abs() < 1e-9 && m.f_model == m.f_measured));
    }
}
