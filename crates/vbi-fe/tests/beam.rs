//! Beam model invariants and bad input.
use faer::{Col, Mat, Side};
use vbi_fe::beam::{BeamModel, MassFormulation, PointMass, Support, SupportKind};
use vbi_fe::eigen;
use vbi_fe::{FeError, InvalidValue};

fn freqs(b: &BeamModel) -> Vec<f64> {
    let a = b.assemble().unwrap();
    eigen::modes(&a.k, &a.m, &[]).unwrap().frequencies_hz()
}

fn sym_psd(a: &Mat<f64>) {
    assert!((a - a.transpose()).norm_max() <= 1e-12 * a.norm_max());
    let e = a.self_adjoint_eigenvalues(Side::Lower).unwrap();
    assert!(e.iter().all(|l| *l >= -1e-9 * a.norm_max()));
}

#[test]
fn free_free_beam_has_two_rigid_body_modes_and_total_mass() {
    let mut b = BeamModel::uniform(12.0, 6, 3e8, 500.0).unwrap();
    b.point_masses.push(PointMass { node: 3, mass: 700.0, rotary_inertia: 0.0 });
    let a = b.assemble().unwrap();
    sym_psd(&a.k);
    sym_psd(&a.m);
    let n = a.n_dof();
    // translation: w = 1, θ = 0; rotation about x = 0: w = x, θ = 1
    let tr = Col::from_fn(n, |i| if i % 2 == 0 { 1.0 } else { 0.0 });
    let rot = Col::from_fn(n, |i| if i % 2 == 0 { a.node_x[i / 2] } else { 1.0 });
    assert!((&a.k * &tr).norm_max() < 1e-6 * a.k.norm_max());
    assert!((&a.k * &rot).norm_max() < 1e-6 * a.k.norm_max());
    let mass: f64 = tr.transpose() * (&a.m * &tr);
    assert!((mass - (12.0 * 500.0 + 700.0)).abs() < 1e-9 * 6700.0);
    let f = freqs(&b);
    assert!(f[0] < 1e-4 * f[2] && f[1] < 1e-4 * f[2], "{:?}", &f[..3]);
}

#[test]
fn supports_springs_and_lumped_mass() {
    let (l, ei, m) = (20.0f64, 4e9f64, 2500.0f64);
    let exact_ss = (std::f64::consts::PI / l).powi(2) * (ei / m).sqrt() / (2.0 * std::f64::consts::PI);
    let exact_cc = 22.3733 / (l * l) * (ei / m).sqrt() / (2.0 * std::f64::consts::PI);
    let mut cc = BeamModel::uniform(l, 20, ei, m).unwrap();
    cc.supports = vec![Support { node: 0, kind: SupportKind::Clamped }, Support { node: 20, kind: SupportKind::Clamped }];
    assert!((freqs(&cc)[0] - exact_cc).abs() < 1e-4 * exact_cc);
    // stiff springs reproduce the constraints
    let mut sp = cc.clone();
    sp.supports = vec![
        Support { node: 0, kind: SupportKind::Spring { kv: 1e15, kr: 1e15 } },
        Support { node: 20, kind: SupportKind::Spring { kv: 1e15, kr: 1e15 } },
    ];
    assert!((freqs(&sp)[0] - exact_cc).abs() < 1e-4 * exact_cc);
    let mut hinge_sp = cc.clone();
    hinge_sp.supports = vec![
        Support { node: 0, kind: SupportKind::Spring { kv: 1e15, kr: 0.0 } },
        Support { node: 20, kind: SupportKind::Spring { kv: 1e15, kr: 0.0 } },
    ];
    assert!((freqs(&hinge_sp)[0] - exact_ss).abs() < 1e-4 * exact_ss);
    // a rotational spring stiffens between the hinge and the clamp (partial fixity)
    let mut part = hinge_sp.clone();
    part.supports[0].kind = SupportKind::Spring { kv: 1e15, kr: ei / l * 4.0 };
    part.supports[1].kind = SupportKind::Spring { kv: 1e15, kr: ei / l * 4.0 };
    let fp = freqs(&part)[0];
    assert!(fp > exact_ss * 1.01 && fp < exact_cc * 0.99, "{fp}");
    // lumped (HRZ) mass converges to the same frequency from below
    let mut lm = BeamModel::simply_supported(l, 40, ei, m).unwrap();
    lm.mass = MassFormulation::Lumped;
    let fl = freqs(&lm)[0];
    assert!(fl < exact_ss && (fl - exact_ss).abs() < 1e-3 * exact_ss, "{fl} vs {exact_ss}");
    sym_psd(&lm.assemble().unwrap().m);
}

#[test]
fn bad_input_names_the_field_and_the_value() {
    // the error names the field and carries the value given
    let field = |e: FeError| match e {
        FeError::Invalid(InvalidValue { field, value, .. }) => format!("{field} = {value}"),
        other => panic!("expected an invalid value, got {other}"),
    };
    assert_eq!(field(BeamModel::uniform(-1.0, 5, 1e9, 100.0).unwrap_err()), "span = -1");
    assert_eq!(field(BeamModel::uniform(10.0, 0, 1e9, 100.0).unwrap_err()), "elements = 0");
    assert_eq!(field(BeamModel::uniform(10.0, 5, -1e9, 100.0).unwrap_err()), "EI = -1000000000");
    assert_eq!(field(BeamModel::uniform(10.0, 5, 1e9, f64::NAN).unwrap_err()), "mass_per_length = NaN");
    let mut b = BeamModel::uniform(10.0, 5, 1e9, 100.0).unwrap();
    b.elements[2].ei = 0.0;
    assert_eq!(field(b.assemble().unwrap_err()), "elements[2].EI = 0");
    let mut b = BeamModel::uniform(10.0, 5, 1e9, 100.0).unwrap();
    b.supports.push(Support { node: 9, kind: SupportKind::Hinge });
    assert_eq!(field(b.assemble().unwrap_err()), "supports[0].node = 9");
    let mut b = BeamModel::uniform(10.0, 5, 1e9, 100.0).unwrap();
    b.supports.push(Support { node: 0, kind: SupportKind::Spring { kv: -5.0, kr: 0.0 } });
    assert_eq!(field(b.assemble().unwrap_err()), "supports[0].kv = -5");
    let b = BeamModel::simply_supported(10.0, 5, 1e9, 100.0).unwrap();
    let e = vbi_fe::modal::ModalModel::from_beam("x", &b, 3, &vbi_fe::modal::ModalDamping::Constant(1.0)).unwrap_err();
    assert_eq!(field(e), "damping = 1");
}

#[test]
fn non_uniform_beam_matches_uniform_when_properties_agree() {
    // a beam made of elements of different lengths but the same EI and m has the same f1
    let (l, ei, m) = (30.0f64, 8e9f64, 3000.0f64);
    let mut b = BeamModel::simply_supported(l, 3, ei, m).unwrap();
    b.elements = [3.0, 5.0, 7.0, 4.0, 6.0, 5.0].iter().map(|&len| vbi_fe::beam::Element { length: len, ei, mass_per_length: m }).collect();
    b.supports[1].node = 6;
    let exact = (std::f64::consts::PI / l).powi(2) * (ei / m).sqrt() / (2.0 * std::f64::consts::PI);
    assert!((freqs(&b)[0] - exact).abs() < 1e-3 * exact);
    // a stiffer middle raises f1
    let mut s = b.clone();
    s.elements[2].ei *= 3.0;
    s.elements[3].ei *= 3.0;
    assert!(freqs(&s)[0] > 1.05 * exact);
}

/// Damping as engineers declare it: Rayleigh at two chosen modes or frequencies reproduces the
/// two ratios there (and `ζ(ω) = a₀/2ω + a₁ω/2` between them, below its anchors' ratios), per-mode
/// ratios are taken as given, the old default (the first and the last FE frequency) is unchanged,
/// and contradictory or incomplete declarations are refused by field.
#[test]
fn rayleigh_at_chosen_modes_and_per_mode_ratios() {
    use vbi_fe::spec::{BeamSpec, DampingKind, DampingSpec};
    let base = BeamSpec { modes: 6, ..vbi_fe::reference::pontelagoscuro() };
    let with = |d: DampingSpec| BeamSpec { damping: d, ..base.clone() }.modal();
    let at_modes = DampingSpec { kind: DampingKind::Rayleigh, ratio: 0.015, modes: Some([1, 3]), ..Default::default() };
    let m = with(at_modes.clone()).unwrap();
    assert!((m.zeta[0] - 0.015).abs() < 1e-12 && (m.zeta[2] - 0.015).abs() < 1e-12, "{:?}", m.zeta);
    // between equal anchors the curve dips below them, beyond them it rises (a₁ω/2 dominates)
    assert!(m.zeta[1] < 0.015 && m.zeta[5] > 0.015, "{:?}", m.zeta);
    // the same through frequencies: the anchors at modes 1 and 3's frequencies give the same ratios
    let f: Vec<f64> = m.omega.iter().map(|w| w / (2.0 * std::f64::consts::PI)).collect();
    let hz = with(DampingSpec { modes: None, frequencies_hz: Some([f[0], f[2]]), ..at_modes.clone() }).unwrap();
    for (a, b) in hz.zeta.iter().zip(&m.zeta) {
        assert!((a - b).abs() < 1e-12);
    }
    // two different ratios
    let two = with(DampingSpec { ratios: Some(vec![0.01, 0.03]), ..at_modes.clone() }).unwrap();
    assert!((two.zeta[0] - 0.01).abs() < 1e-12 && (two.zeta[2] - 0.03).abs() < 1e-12);
    // per mode, as given
    let v = vec![0.01, 0.011, 0.012, 0.013, 0.014, 0.015];
    let pm = with(DampingSpec { kind: DampingKind::PerMode, ratios: Some(v.clone()), ..Default::default() }).unwrap();
    assert_eq!(pm.zeta, v);
    // the old declaration: Rayleigh through `ratio` at the first and the last FE frequency
    let old = with(DampingSpec::default()).unwrap();
    let all = vbi_fe::modal::ModalModel::all_omega(&base.beam().unwrap()).unwrap();
    let r = vbi_fe::damping::Rayleigh::from_pairs(all[0], 0.02, *all.last().unwrap(), 0.02).unwrap();
    for (z, w) in old.zeta.iter().zip(&old.omega) {
        assert!((z - r.ratio(*w)).abs() < 1e-15);
    }
    // refused: both kinds of anchors, a mode beyond the model, the same mode twice, three
    // Rayleigh ratios, per-mode without ratios, too few per-mode ratios
    let field = |d: DampingSpec| match with(d).unwrap_err() {
        FeError::Invalid(InvalidValue { field, .. }) => field,
        e => panic!("{e}"),
    };
    assert_eq!(field(DampingSpec { frequencies_hz: Some([1.0, 9.0]), ..at_modes.clone() }), "damping");
    assert_eq!(field(DampingSpec { modes: Some([1, 999]), ..at_modes.clone() }), "damping.modes");
    assert_eq!(field(DampingSpec { modes: Some([2, 2]), ..at_modes.clone() }), "damping.modes");
    assert_eq!(field(DampingSpec { ratios: Some(vec![0.01, 0.02, 0.03]), ..at_modes.clone() }), "damping.ratios");
    assert_eq!(field(DampingSpec { kind: DampingKind::PerMode, ..Default::default() }), "damping.ratios");
    assert_eq!(field(DampingSpec { kind: DampingKind::PerMode, ratios: Some(vec![0.01; 3]), ..Default::default() }), "damping");
}
