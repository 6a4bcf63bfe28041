//! Integration tests of the structural-dynamics core, strongest oracle first:
//! closed forms (beam frequencies, Frýba, PL³/48EI), convergence slopes, then properties of the
//! coupled solver (limits, momentum balance, modal = real coordinates).
use nalgebra::DMatrix;
use std::f64::consts::PI;
use vbi_core::newmark::NewmarkParams;
use vbi_core::solve::{monolithic, Crossing, FeBridge, ModalBridge};
use vbi_core::vehicle::{BuildDefault, Contact, ContactSpring, LinearVehicle};
use vbi_fe::beam::BeamModel;
use vbi_fe::damping::Rayleigh;
use vbi_fe::eigen;
use vbi_fe::modal::{ModalDamping, ModalModel};

const L: f64 = vbi_fe::reference::PONTELAGOSCURO_SPAN;
const M: f64 = 3790.81;
const EI: f64 = 2e11 * 1.3645;

fn freqs(span: f64, n: usize, ei: f64, m: f64) -> Vec<f64> {
    let b = BeamModel::simply_supported(span, n, ei, m).unwrap().assemble().unwrap();
    eigen::modes(&b.k, &b.m, &[]).unwrap().frequencies_hz()
}

#[test]
fn pontelagoscuro_equivalent_beam_frequencies_table_7_1() {
    let f = freqs(L, 25, EI, M);
    // seed Table 7.1 prints 3.778 and 15.106 Hz; closed form (jπ/L)²√(EI/m)/2π = 3.7773, 15.109
    let exact = |j: f64| (j * PI / L).powi(2) * (EI / M).sqrt() / (2.0 * PI);
    assert!((f[0] - exact(1.0)).abs() < 1e-6 * exact(1.0), "f1 = {} vs closed form {}", f[0], exact(1.0));
    // the seed's I = 1.3645 m⁴ comes from a 3-digit deflection (δ = 1.60 mm ± 0.005): ±0.3 % in I,
    // ±0.16 % in f. Our 3.7773 Hz is 0.02 % below the printed 3.778 Hz.
    assert!((f[0] - 3.778).abs() < 0.0016 * 3.778, "f1 = {} vs seed 3.778", f[0]);
    // FE error of mode 2 with 25 elements is < 1e-5 relative (h⁴ convergence)
    assert!((f[1] - exact(2.0)).abs() < 1e-4 * exact(2.0), "f2 = {} vs {}", f[1], exact(2.0));
    assert!((f[1] - 15.106).abs() < 0.0016 * 15.106, "f2 = {} vs seed 15.106", f[1]);
    let f34 = freqs(34.0, 25, 9.92e10, 11400.0);
    assert!((f34[0] - 4.01).abs() < 0.005, "34 m beam f1 = {}", f34[0]);
}

#[test]
fn frequencies_converge_at_fourth_order() {
    let exact = (3.0 * PI / L).powi(2) * (EI / M).sqrt() / (2.0 * PI);
    let err: Vec<f64> = [4usize, 8, 16].iter().map(|&n| (freqs(L, n, EI, M)[2] - exact) / exact).collect();
    assert!(err.iter().all(|e| *e > 0.0), "consistent mass FE is stiff: {err:?}");
    for w in err.windows(2) {
        let slope = (w[0] / w[1]).log2();
        assert!((slope - 4.0).abs() < 0.3, "slope {slope}, errors {err:?}");
    }
}

fn single_load(p: f64) -> LinearVehicle {
    LinearVehicle {
        model: "ml".into(),
        m: DMatrix::zeros(0, 0),
        c: DMatrix::zeros(0, 0),
        k: DMatrix::zeros(0, 0),
        dof_names: vec![],
        contacts: vec![Contact::vertical(0.0, p, 0.0)],
        body_dofs: vec![],
        components: 1,
        body_lateral: vec![],
    }
}

fn fe_bridge(n: usize, zeta: Option<f64>) -> FeBridge {
    let beam = BeamModel::simply_supported(L, n, EI, M).unwrap().assemble().unwrap();
    let c = match zeta {
        None => faer::Mat::zeros(beam.n_dof(), beam.n_dof()),
        Some(z) => {
            let md = eigen::modes(&beam.k, &beam.m, &[]).unwrap();
            Rayleigh::from_pairs(md.omega[0], z, *md.omega.last().unwrap(), z).unwrap().matrix(&beam.m, &beam.k)
        }
    };
    FeBridge::new(beam, &c)
}

/// Frýba's series for the midspan deflection (REFERENCE §4).
fn fryba_mid(p: f64, v: f64, t: f64) -> f64 {
    let w1 = (PI / L).powi(2) * (EI / M).sqrt();
    let alpha = v / (2.0 * w1 / (2.0 * PI) * L);
    let v0 = 2.0 * p * L.powi(3) / (PI.powi(4) * EI);
    let om = PI * v / L;
    (1..200)
        .map(|j| {
            let jf = j as f64;
            let term = if (jf - alpha).abs() < 1e-9 {
                // resonant term, limit α → j: [sin θ / j − j ω₁ t cos θ] / (2 j³), θ = j ω t
                let th = jf * om * t;
                (th.sin() / jf - jf * w1 * t * th.cos()) / (2.0 * jf.powi(3))
            } else {
                ((jf * om * t).sin() - alpha / jf * (jf * jf * w1 * t).sin()) / (jf * jf * (jf * jf - alpha * alpha))
            };
            term * (jf * PI / 2.0).sin()
        })
        .sum::<f64>()
        * v0
}

#[test]
fn single_force_matches_fryba_closed_form() {
    let p = 100e3;
    let f1 = (PI / L).powi(2) * (EI / M).sqrt() / (2.0 * PI);
    let bridge = fe_bridge(40, None);
    for alpha in [0.1, 0.3, 0.62, 1.0] {
        let v = alpha * 2.0 * f1 * L;
        let dt = 1.0 / (f1 * 2000.0);
        let cr = Crossing { speed: v, x0: 0.0, dt, t_end: L / v, newmark: NewmarkParams::default() };
        let r = monolithic(&bridge, &single_load(p), &cr, L / 2.0).unwrap();
        let fe_peak = r.max_w();
        let ex_peak = r.time.iter().map(|&t| fryba_mid(p, v, t)).fold(f64::MIN, f64::max);
        assert!((fe_peak - ex_peak).abs() < 0.005 * ex_peak, "α = {alpha}: FE {fe_peak} vs Frýba {ex_peak}");
        if alpha == 1.0 {
            let v0 = 2.0 * p * L.powi(3) / (PI.powi(4) * EI);
            let end = *r.w_obs.last().unwrap();
            assert!((end - PI / 2.0 * v0).abs() < 0.005 * PI / 2.0 * v0, "α = 1 exit deflection {end} vs {}", PI / 2.0 * v0);
        }
    }
}

#[test]
fn slow_load_reproduces_static_deflection() {
    let p = 100e3;
    let bridge = fe_bridge(25, Some(0.02));
    let cr = Crossing { speed: 0.5, x0: 0.0, dt: 0.05, t_end: L / 0.5, newmark: NewmarkParams::default() };
    let r = monolithic(&bridge, &single_load(p), &cr, L / 2.0).unwrap();
    let stat = p * L.powi(3) / (48.0 * EI);
    // α = 0.0011: dynamic increment of the order of α; 0.5 % margin
    assert!((r.max_w() - stat).abs() < 0.005 * stat, "{} vs PL³/48EI = {stat}", r.max_w());
}

fn sprung(k: f64, c: f64, ms: f64, mw: f64, q: f64) -> LinearVehicle {
    LinearVehicle {
        model: "sm".into(),
        m: DMatrix::from_element(1, 1, ms),
        c: DMatrix::from_element(1, 1, c),
        k: DMatrix::from_element(1, 1, k),
        dof_names: vec!["mass".into()],
        contacts: vec![Contact { springs: vec![ContactSpring::vertical(vec![(0, 1.0)], k, c)], ..Contact::vertical(0.0, q, mw) }],
        body_dofs: vec![Some(0)],
        components: 1,
        body_lateral: vec![],
    }
}

fn modal_bridge(n_modes: usize) -> ModalBridge {
    let b = BeamModel::simply_supported(L, 25, EI, M).unwrap();
    ModalBridge::new(ModalModel::from_beam("b", &b, n_modes, &ModalDamping::RayleighFirstLast(0.02)).unwrap())
}

#[test]
fn sprung_mass_contact_force_averages_static_weight() {
    let (ms, mw) = (40000.0, 2000.0);
    let q = (ms + mw) * vbi_core::G;
    let veh = sprung(1.2e6, 2e4, ms, mw, q);
    let v = 30.0;
    let cr = Crossing { speed: v, x0: 0.0, dt: 0.002, t_end: L / v + 3.0, newmark: NewmarkParams::default() };
    let r = monolithic(&modal_bridge(6), &veh, &cr, L / 2.0).unwrap();
    let f: Vec<f64> = r.force.iter().map(|f| f[0] - q).collect();
    let h = cr.dt;
    let integral: f64 = f.windows(2).map(|w| 0.5 * h * (w[0] + w[1])).sum();
    // ∫(F − Q) dt = −m_s Δu̇ − m_w Δż (momentum of the vehicle), small over a long record
    let mean = integral / r.time[r.time.len() - 1];
    assert!(mean.abs() < 1e-3 * q, "mean(F) − Q = {mean} N");
    assert!(f.iter().any(|x| x.abs() > 1e-3 * q), "the dynamic part must not vanish");
}

#[test]
fn soft_suspension_is_a_moving_load_stiff_one_a_moving_mass() {
    let (ms, q) = (40000.0, 40000.0 * vbi_core::G);
    let bridge = modal_bridge(8);
    let v = 40.0;
    let cr = Crossing { speed: v, x0: 0.0, dt: 0.002, t_end: L / v + 1.0, newmark: NewmarkParams::default() };
    let ml = monolithic(&bridge, &single_load(q), &cr, L / 2.0).unwrap();
    let soft = monolithic(&bridge, &sprung(1e-3, 0.0, ms, 0.0, q), &cr, L / 2.0).unwrap();
    let d = ml.w_obs.iter().zip(&soft.w_obs).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(d < 1e-9 * ml.max_w(), "soft suspension differs from moving load by {d}");
    // moving mass: the whole mass as wheel (unsprung) mass
    let mm = LinearVehicle { contacts: vec![Contact::vertical(0.0, q, ms)], ..single_load(q) };
    // The mass parked at midspan (v → 0) and loaded suddenly. A moving stiff suspension follows the
    // rail's path and so carries the convective accelerations 2vφ'q̇ + v²φ''q that the wheel
    // kinematics of seed §4.4 (and ours) neglect; parked, the two limits coincide exactly.
    // Three modes (ω₃ = 213 rad/s) so that the suspension (500–1000 rad/s) is stiff for all of them.
    let cr = Crossing { speed: 1e-9, x0: L / 2.0, dt: 0.0002, t_end: 2.0, ..cr };
    let bridge = modal_bridge(3);
    let ml = monolithic(&bridge, &single_load(q), &cr, L / 2.0).unwrap();
    let mass = monolithic(&bridge, &mm, &cr, L / 2.0).unwrap();
    let dev = |k: f64| {
        let stiff = monolithic(&bridge, &sprung(k, 0.0, ms, 0.0, q), &cr, L / 2.0).unwrap();
        mass.w_obs.iter().zip(&stiff.w_obs).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max)
    };
    let (d0, d1) = (dev(1e10), dev(4e10));
    let dm = ml.w_obs.iter().zip(&mass.w_obs).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    // the sprung mass tends to the moving mass like (ω_bridge/ω_suspension)² ∝ 1/k
    assert!(d1 < 0.01 * dm, "k = 1e10: {d1} vs moving-mass effect {dm}");
    let slope = (d0 / d1).log(4.0);
    assert!((slope - 1.0).abs() < 0.25, "deviation should fall like 1/k: {d0} → {d1} (slope {slope})");
    assert!(dm > 0.01 * mass.max_w(), "moving mass must differ visibly from a moving load ({dm})");
}

#[test]
fn monolithic_modal_with_all_modes_equals_real_coordinates() {
    let t = vbi_core::train::Train::catalogue("ec1-9").unwrap();
    let veh = vbi_core::vehicle::ThreeDof.build_default(&t);
    let fe = fe_bridge(10, Some(0.02));
    let b = BeamModel::simply_supported(L, 10, EI, M).unwrap();
    let modal = ModalBridge::new(ModalModel::from_beam("b", &b, 20, &ModalDamping::RayleighFirstLast(0.02)).unwrap());
    let cr = Crossing { speed: t.speed, x0: 0.0, dt: 0.005, t_end: 3.0, newmark: NewmarkParams::default() };
    let r1 = monolithic(&fe, &veh, &cr, L / 2.0).unwrap();
    let r2 = monolithic(&modal, &veh, &cr, L / 2.0).unwrap();
    let scale = r1.max_w();
    for (a, b) in r1.w_obs.iter().zip(&r2.w_obs) {
        assert!((a - b).abs() < 1e-8 * scale, "{a} vs {b}");
    }
    for (fa, fb) in r1.force.iter().zip(&r2.force) {
        for (a, b) in fa.iter().zip(fb) {
            assert!((a - b).abs() < 1e-7 * a.abs().max(1.0), "force {a} vs {b}");
        }
    }
}
