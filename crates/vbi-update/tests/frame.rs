//! The 3D calibration: an effect the declared frame model lacks (track mass, softer bracing) is
//! found in synthetic measurements and its size recovered; the shipped calibrated model is what the
//! calibration of the real measurements gives.
use vbi_update::frame::{apply, calibrate, predict, Setup};
use vbi_update::measured::{pontelagoscuro, ModalData};

fn stiffness_of(m: &vbi_frame::FrameSpec, g: &str) -> f64 {
    m.groups[m.group(g).unwrap()].stiffness
}

#[test]
fn undeclared_track_mass_and_soft_bracing_are_found_in_synthetic_modes() {
    // "measurements" of a bridge that carries 420 kg/m of track on each stringer and whose bracing
    // has 0.55 of the steel's stiffness — neither declared in the model — with small noise
    let base = vbi_frame::model::pontelagoscuro();
    let mut truth = base.clone();
    let s = truth.group("stringer").unwrap();
    truth.groups[s].added_mass = 420.0;
    let b = truth.group("bracing").unwrap();
    truth.groups[b].stiffness = 0.55;
    let real = pontelagoscuro();
    let (f, shapes) = predict(&truth, &real, 6).unwrap();
    let pairs = vbi_update::frame::residuals(&f, &shapes, &real).1;
    let mut data: ModalData = real.clone();
    for p in &pairs {
        // deterministic noise: ±0.2 % on frequencies, ±1 % of the peak on shapes
        let sgn = if p.measured % 2 == 0 { 1.0 } else { -1.0 };
        data.frequency_hz[p.measured] = f[p.model] * (1.0 + 0.002 * sgn);
        let peak = shapes[p.model].iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (si, row) in data.shapes.iter_mut().enumerate() {
            let n = 0.01 * peak * if (si + p.measured) % 3 == 0 { 1.0 } else { -0.5 };
            row[p.measured] = shapes[p.model][si] + n;
        }
    }
    let rep = calibrate(&base, &data, &Setup { max_generations: 40, ..Setup::pontelagoscuro() }).unwrap();
    println!(
        "chosen: {} {:?} chi2 {:.1} (two densities: {:.1})",
        rep.chosen.variant.name, rep.chosen.values, rep.chosen.chi2, rep.seed_update.chi2
    );
    assert_eq!(rep.chosen.variant.name, "track mass + bracing stiffness");
    // at the noise level (ν = 48 residuals), where the declared model's two densities are not
    assert!(rep.chosen.chi2 < 48.0 + 3.0 * (96.0f64).sqrt(), "χ² {}", rep.chosen.chi2);
    assert!(rep.seed_update.chi2 > 10.0 * rep.chosen.chi2);
    // a heavier deck (density of the lower groups) and track mass on the stringers both add mass
    // near deck level: modal data cannot tell them apart, so what is identified is the mass added
    // to the bridge, and the bracing stiffness
    let found = apply(&base, &rep.chosen.variant, &rep.chosen.values).unwrap();
    let (m_found, m_true, m_base) = (found.total_mass(), truth.total_mass(), base.total_mass());
    assert!(
        ((m_found - m_base) / (m_true - m_base) - 1.0).abs() < 0.1,
        "added mass {:.0} kg vs {:.0} kg",
        m_found - m_base,
        m_true - m_base
    );
    let v = &rep.chosen.values;
    assert!((v[3] - 0.55).abs() < 0.1 * 0.55, "bracing stiffness {}", v[3]);
}

#[test]
fn the_shipped_calibrated_model_is_the_calibration_of_the_measurements() {
    let base = vbi_frame::model::pontelagoscuro();
    let rep = calibrate(&base, &pontelagoscuro(), &Setup::pontelagoscuro()).unwrap();
    let mine = apply(&base, &rep.chosen.variant, &rep.chosen.values).unwrap();
    let shipped = vbi_frame::model::pontelagoscuro_calibrated();
    for g in &shipped.groups {
        let k = mine.group(&g.name).unwrap();
        let m = &mine.groups[k];
        // DE's stopping rule agrees to 1e-3 of the value; allow a few times that
        assert!((m.density - g.density).abs() <= 5e-3 * g.density, "{}: density {} vs shipped {}", g.name, m.density, g.density);
        assert!(
            (m.added_mass - g.added_mass).abs() <= 5e-3 * g.added_mass.max(100.0),
            "{}: added mass {} vs {}",
            g.name,
            m.added_mass,
            g.added_mass
        );
        assert!((stiffness_of(&mine, &g.name) - g.stiffness).abs() <= 5e-3 * g.stiffness, "{}: stiffness", g.name);
    }
    // and it improves on the model as built
    assert!(rep.chosen.chi2 < 0.5 * rep.initial.chi2);
}

#[test]
fn the_shipped_reconstructed_model_is_the_reconstruction_from_the_evidence() {
    use vbi_update::reconstruct as rc;
    let base = vbi_frame::model::pontelagoscuro();
    let ev = vbi_update::evidence::pontelagoscuro();
    let params = rc::params_of(&base).unwrap();
    let ec1: Vec<String> = (1..=12).map(|k| format!("ec1-{k}")).collect();
    let service = rc::Service::with_train(&rc::heaviest_train(&ec1, 59.4).unwrap());
    let st = rc::reconstruct_staged(&base, &params, &ev, &rc::Options { service: Some(service), ..Default::default() }).unwrap();
    let rec = &st.result;
    assert!(matches!(rec.convergence, rc::Convergence::Converged { .. }), "{:?}", rec.convergence);
    // the effects the evidence supports (docs/bridge-3d.md): the bearings, the roller's friction,
    // the bracing's slip — not the racking factors
    assert_eq!(st.not_added, vec!["racking".to_string()], "{:?}", st.stages);
    // the shipped file is this result: the parameters it records (`# fitted` lines) against the
    // re-run's, each within 2√MIN_DECREASE of its posterior standard deviation. A run stops where a
    // step lowers the cost by less than MIN_DECREASE; the cost is quadratic near the optimum with
    // one unit per posterior variance (the undeflated one; the reported ratio, deflated by the
    // Birge ratio, is larger), so a run stops within √MIN_DECREASE posterior σ of it, and two runs
    // that differ in the last bits (a summation order, faer's run-time SIMD choice) within twice
    // that (measured: 0.10 σ at most). The other optima found (docs/bridge-3d.md) keep fewer
    // effects and fail the check above.
    let text = include_str!("../../vbi-frame/data/pontelagoscuro.reconstructed.frame");
    let fitted = rc::fitted_values(text);
    assert_eq!(fitted.len(), rec.params.len(), "the shipped file records {} parameters", fitted.len());
    for ((p, x), (label, xf)) in rec.params.iter().zip(&rec.x).zip(&fitted) {
        assert_eq!(&p.label, label);
        let ratio = rec.identifiability.params.iter().find(|q| q.label == p.label).unwrap().ratio;
        let tol = 2.0 * rc::MIN_DECREASE.sqrt() * ratio * p.sigma;
        assert!((x - xf).abs() <= tol, "{label}: re-run {x} vs shipped {xf} (within {tol}: posterior σ/prior σ {ratio})");
    }
    // and the file's sections and groups are the base model at the recorded parameters
    let xf: Vec<f64> = fitted.iter().map(|f| f.1).collect();
    let at = rc::apply(&base, &rec.params, &xf);
    let shipped = vbi_frame::model::pontelagoscuro_reconstructed();
    for (a, b) in at.sections.iter().zip(&shipped.sections) {
        assert!((a.a - b.a).abs() < 1e-12 * b.a && (a.iy - b.iy).abs() < 1e-12 * b.iy, "{}: A {} vs {}", a.name, a.a, b.a);
    }
    for (a, b) in at.groups.iter().zip(&shipped.groups) {
        assert!((a.added_mass - b.added_mass).abs() < 1e-9 && (a.stiffness - b.stiffness).abs() < 1e-12 * b.stiffness, "{}", a.name);
    }
    // what the reconstruction reaches (docs/bridge-3d.md): the measured modes within 1 % with MAC
    // ≥ 0.95 (modes 1, 2, 4) and ≥ 0.85 (mode 3); the seed's mass within 3 %; every member passes
    // its service check
    for &(m, _, f, fm, mac) in &rec.after.pairs {
        assert!((f / fm - 1.0).abs() < 0.01, "mode {}: {f} vs {fm}", m + 1);
        assert!(mac >= if m == 2 { 0.85 } else { 0.95 }, "mode {}: MAC {mac}", m + 1);
    }
    for (it, v) in ev.items.iter().zip(&rec.after.items) {
        let e = v / it.value() - 1.0;
        match it.quantity {
            // the seed's steel-only frequencies within the 3 %, but the first lateral,
            // −4.5 %, the reconstruction's known miss (docs/bridge-3d.md)
            vbi_update::evidence::Quantity::Frequency { mode: vbi_update::evidence::ModeKind::Lateral, n: 1, .. } => {
                assert!(e.abs() < 0.05, "{}: {e}", it.label())
            }
            _ => assert!(e.abs() < 0.03, "{}: {e}", it.label()),
        }
    }
    assert!(rec.after.service.iter().all(|c| c.utilisation <= 1.0), "a member fails its service check");
    // the as-built guess failed it (the second diagonal buckles under dead load and the train)
    assert!(rec.before.service.iter().any(|c| c.utilisation > 1.0));
}

#[test]
fn a_fit_from_the_shipped_reconstruction_converges_where_it_starts() {
    use vbi_update::reconstruct as rc;
    // the shipped file's recorded point is an optimum: a fit from it stops at once by the
    // convergence test (no step gains MIN_DECREASE and the Gauss–Newton step, the local model's
    // optimum, predicts no more than STALL_DECREASE) and moves no parameter by more than the
    // staged test's tolerance, 2√MIN_DECREASE posterior σ
    let base = vbi_frame::model::pontelagoscuro();
    let ev = vbi_update::evidence::pontelagoscuro();
    let all = rc::params_of(&base).unwrap();
    let fitted = rc::fitted_values(include_str!("../../vbi-frame/data/pontelagoscuro.reconstructed.frame"));
    let params: Vec<rc::Param> = fitted.iter().map(|(l, _)| all.iter().find(|p| &p.label == l).unwrap().clone()).collect();
    let x0: Vec<f64> = fitted.iter().map(|f| f.1).collect();
    let ec1: Vec<String> = (1..=12).map(|k| format!("ec1-{k}")).collect();
    let service = rc::Service::with_train(&rc::heaviest_train(&ec1, 59.4).unwrap());
    let rec = rc::reconstruct_from(&base, &params, &x0, &ev, &rc::Options { service: Some(service), ..Default::default() }).unwrap();
    assert!(matches!(rec.convergence, rc::Convergence::Converged { .. }), "{:?}", rec.convergence);
    for ((p, x), x0) in rec.params.iter().zip(&rec.x).zip(&x0) {
        let ratio = rec.identifiability.params.iter().find(|q| q.label == p.label).unwrap().ratio;
        let tol = 2.0 * rc::MIN_DECREASE.sqrt() * ratio * p.sigma;
        assert!((x - x0).abs() <= tol, "{}: from {x0} to {x} (within {tol})", p.label);
    }
    // a start of the wrong length is refused, naming the field
    let e = rc::reconstruct_from(&base, &params, &x0[1..], &ev, &rc::Options::default()).unwrap_err();
    assert!(e.to_string().contains("x0"), "{e}");
}
