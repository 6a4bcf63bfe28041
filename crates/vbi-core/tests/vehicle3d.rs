//! The 27-DOF car: symmetric positive semi-definite K and C, five rigid-body modes with the wheels
//! free, static equilibrium, bounce / pitch / roll frequencies against their exact reduced
//! systems, and no lateral motion on a straight, centred run.
#![allow(clippy::needless_range_loop)]
use nalgebra::{DMatrix, DVector, SymmetricEigen};
use vbi_core::vehicle3d::{Car3d, Car3dData, Car3dGeometry, N_BODY, N_DOF};

fn car() -> (Car3d, Car3dData, Car3dGeometry) {
    let d = Car3dData::ETR500Y_CAR;
    let g = Car3dGeometry::etr500y(9.5, 1.5, false);
    (Car3d::new(&d, &g).unwrap(), d, g)
}

fn eig(a: &DMatrix<f64>) -> Vec<f64> {
    let mut v: Vec<f64> = SymmetricEigen::new(a.clone()).eigenvalues.iter().copied().collect();
    v.sort_by(f64::total_cmp);
    v
}

/// Generalised eigenvalues ω² of (K, M) for diagonal M.
fn omega2(k: &DMatrix<f64>, m: &DMatrix<f64>) -> Vec<f64> {
    let n = k.nrows();
    let s = DMatrix::from_fn(n, n, |i, j| k[(i, j)] / (m[(i, i)] * m[(j, j)]).sqrt());
    eig(&s)
}

fn two_dof(k: [[f64; 2]; 2], m: [f64; 2]) -> [f64; 2] {
    // det(K − λM) = 0
    let a = m[0] * m[1];
    let b = -(k[0][0] * m[1] + k[1][1] * m[0]);
    let c = k[0][0] * k[1][1] - k[0][1] * k[1][0];
    let r = (b * b - 4.0 * a * c).sqrt();
    [(-b - r) / (2.0 * a), (-b + r) / (2.0 * a)]
}

fn has(list: &[f64], x: f64, what: &str) {
    let best = list.iter().map(|v| ((v - x) / x).abs()).fold(f64::INFINITY, f64::min);
    assert!(best < 1e-9, "{what}: ω² = {x} not among the eigenvalues (closest relative {best:.2e})");
}

#[test]
fn stiffness_and_damping_are_symmetric_positive_semi_definite() {
    let (c, _, _) = car();
    for (name, a) in [("K", &c.k), ("C", &c.c)] {
        let top = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!((a - a.transpose()).iter().all(|v| v.abs() <= 1e-12 * top), "{name} symmetric");
        let e = eig(a);
        assert!(e[0] >= -1e-9 * e[N_DOF - 1], "{name} PSD: smallest eigenvalue {}", e[0]);
    }
    assert_eq!(c.k.nrows(), 27);
}

#[test]
fn five_rigid_body_modes_and_the_bogie_mechanisms_when_the_wheels_are_free() {
    // The 27 DOFs have no longitudinal motion, so the rigid motions are lateral, vertical, roll,
    // pitch and yaw: five (the sixth, along x, is not a DOF of the model). With the wheels free
    // there are four more zero-energy motions: each bogie, with its wheelsets following, pitches
    // and yaws about its centre, where the secondary springs hold it at a single point per side
    // (the model, like the seed's Fig. 4.2, has no longitudinal springs). On the rail the
    // wheelsets are held and the body block is positive definite.
    let (c, _, g) = car();
    let e = eig(&c.k);
    let zero = e.iter().filter(|v| v.abs() <= 1e-10 * e[N_DOF - 1]).count();
    assert_eq!(zero, 9, "{e:?}");
    let (_, _, kuu) = c.body_block();
    let eb = eig(&kuu);
    assert!(eb[0] > 1e-6 * eb[N_BODY - 1], "on the rail K_uu is positive definite: {eb:?}");
    // and the rigid motions themselves are free of force
    let a_bogie = [g.half_bogie_spacing, -g.half_bogie_spacing];
    let a_wheel = [
        g.half_bogie_spacing + g.half_wheelbase,
        g.half_bogie_spacing - g.half_wheelbase,
        -g.half_bogie_spacing + g.half_wheelbase,
        -g.half_bogie_spacing - g.half_wheelbase,
    ];
    let z_of = [g.z_body, g.z_bogie, g.z_bogie];
    let mut motions = vec![DVector::zeros(N_DOF); 5];
    for b in 0..3 {
        let o = 5 * b;
        let a = if b == 0 { 0.0 } else { a_bogie[b - 1] };
        motions[0][o] = 1.0; // lateral
        motions[1][o + 1] = 1.0; // vertical
        motions[2][o + 2] = 1.0; // roll about the x axis at rail level: y = −φ z
        motions[2][o] = -z_of[b];
        motions[3][o + 3] = 1.0; // pitch about the y axis through the body's centre: z = −θ a
        motions[3][o + 1] = -a;
        motions[4][o + 4] = 1.0; // yaw about the z axis through the body's centre: y = ψ a
        motions[4][o] = a;
    }
    for w in 0..4 {
        let o = N_BODY + 3 * w;
        motions[0][o] = 1.0;
        motions[1][o + 1] = 1.0;
        motions[2][o + 2] = 1.0;
        motions[2][o] = -g.z_axle;
        motions[3][o + 1] = -a_wheel[w];
        motions[4][o] = a_wheel[w];
    }
    // the bogie mechanisms: bogie j pitching (wheelsets z = −θ a_w) and yawing (y = ψ a_w)
    for j in 0..2 {
        let o = 5 * (j + 1);
        let (mut pitch, mut yaw) = (DVector::zeros(N_DOF), DVector::zeros(N_DOF));
        pitch[o + 3] = 1.0;
        yaw[o + 4] = 1.0;
        for (k, aw) in [g.half_wheelbase, -g.half_wheelbase].iter().enumerate() {
            let ow = N_BODY + 3 * (2 * j + k);
            pitch[ow + 1] = -aw;
            yaw[ow] = *aw;
        }
        motions.push(pitch);
        motions.push(yaw);
    }
    let top = c.k.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for (i, r) in motions.iter().enumerate() {
        let f = &c.k * r;
        assert!(f.amax() <= 1e-9 * top, "rigid motion {i}: force {:.3e}", f.amax());
    }
}

#[test]
fn static_equilibrium_on_a_rigid_rail() {
    let (c, d, _) = car();
    let (_, _, kuu) = c.body_block();
    let (_, kuw) = c.coupling();
    let gr = vbi_core::G;
    let mut f = DVector::zeros(N_BODY);
    f[1] = d.body_mass * gr;
    f[6] = d.bogie_mass * gr;
    f[11] = d.bogie_mass * gr;
    let u = kuu.clone().lu().solve(&f).unwrap();
    let (kv, kvv) = (d.primary_vertical.0, d.secondary_vertical.0);
    let dp = (d.body_mass * gr / 2.0 + d.bogie_mass * gr) / (4.0 * kv);
    let ds = d.body_mass * gr / (4.0 * kvv);
    assert!((u[1] - (dp + ds)).abs() < 1e-9 * u[1], "body {} vs {}", u[1], dp + ds);
    assert!((u[6] - dp).abs() < 1e-9 * dp && (u[11] - dp).abs() < 1e-9 * dp, "bogies");
    for i in [0, 2, 3, 4, 5, 7, 8, 9, 10, 12, 13, 14] {
        assert!(u[i].abs() < 1e-12, "dof {i} = {}", u[i]);
    }
    // the springs put the suspended weight on the wheelsets, evenly
    let rails = -(kuw.transpose() * &u);
    let each = (d.body_mass / 4.0 + d.bogie_mass / 2.0) * gr;
    for w in 0..4 {
        assert!((rails[3 * w + 1] - each).abs() < 1e-9 * each, "wheelset {w}: {} vs {each}", rails[3 * w + 1]);
        assert!(rails[3 * w].abs() < 1e-9 * each && rails[3 * w + 2].abs() < 1e-9 * each);
        assert!((c.static_load[w] - (each + d.wheel_mass * gr)).abs() < 1e-9 * each);
    }
}

#[test]
fn bounce_pitch_and_roll_frequencies_equal_their_exact_reduced_systems() {
    let (c, d, g) = car();
    let (muu, _, kuu) = c.body_block();
    let w2 = omega2(&kuu, &muu);
    let (kv, kvv) = (d.primary_vertical.0, d.secondary_vertical.0);
    let (mc, mb) = (d.body_mass, d.bogie_mass);
    // bounce: body and the two bogies in phase
    for x in two_dof([[4.0 * kvv, -4.0 * kvv], [-4.0 * kvv, 4.0 * kvv + 8.0 * kv]], [mc, 2.0 * mb]) {
        has(&w2, x, "bounce");
    }
    // body pitch with the bogies bouncing in antiphase
    let lc = g.half_bogie_spacing;
    for x in two_dof([[4.0 * kvv * lc * lc, 4.0 * kvv * lc], [4.0 * kvv * lc, 4.0 * kvv + 8.0 * kv]], [d.body_inertia[1], 2.0 * mb]) {
        has(&w2, x, "body pitch");
    }
    // bogie pitch on its two wheelsets
    has(&w2, 4.0 * kv * g.half_wheelbase.powi(2) / d.bogie_inertia[1], "bogie pitch");
    // roll: with every spring at the centres' height the lateral springs do not couple, and the
    // body and bogies roll on the vertical springs alone
    let flat = Car3dGeometry { z_axle: -1.0, z_bogie: -1.0, z_secondary: -1.0, z_body: -1.0, ..g };
    let cf = Car3d::new(&d, &flat).unwrap();
    let (mf, _, kf) = cf.body_block();
    let w2f = omega2(&kf, &mf);
    let (d1, d2) = (g.primary_half_gauge, g.secondary_half_gauge);
    for x in two_dof(
        [[4.0 * kvv * d2 * d2, -4.0 * kvv * d2 * d2], [-4.0 * kvv * d2 * d2, 4.0 * kvv * d2 * d2 + 8.0 * kv * d1 * d1]],
        [d.body_inertia[0], 2.0 * d.bogie_inertia[0]],
    ) {
        has(&w2f, x, "roll");
    }
    // the real geometry couples roll with lateral motion: those frequencies move
    let x = two_dof(
        [[4.0 * kvv * d2 * d2, -4.0 * kvv * d2 * d2], [-4.0 * kvv * d2 * d2, 4.0 * kvv * d2 * d2 + 8.0 * kv * d1 * d1]],
        [d.body_inertia[0], 2.0 * d.bogie_inertia[0]],
    )[0];
    let closest = w2.iter().map(|v| ((v - x) / x).abs()).fold(f64::INFINITY, f64::min);
    assert!(closest > 1e-3, "roll is coupled with lateral motion in the real geometry");
}

/// Average-acceleration Newmark for M ü + C u̇ + K u = p(t).
fn newmark(
    m: &DMatrix<f64>,
    c: &DMatrix<f64>,
    k: &DMatrix<f64>,
    p: impl Fn(usize) -> DVector<f64>,
    dt: f64,
    n: usize,
) -> Vec<DVector<f64>> {
    let keff = k + c * (2.0 / dt) + m * (4.0 / (dt * dt));
    let lu = keff.lu();
    let nd = m.nrows();
    let (mut u, mut v, mut a) = (DVector::zeros(nd), DVector::zeros(nd), DVector::zeros(nd));
    let mut out = vec![u.clone()];
    for s in 1..=n {
        let rhs = p(s) + m * (&u * (4.0 / (dt * dt)) + &v * (4.0 / dt) + &a) + c * (&u * (2.0 / dt) + &v);
        let un = lu.solve(&rhs).unwrap();
        let vn = (&un - &u) * (2.0 / dt) - &v;
        let an = (&un - &u) * (4.0 / (dt * dt)) - &v * (4.0 / dt) - &a;
        (u, v, a) = (un, vn, an);
        out.push(u.clone());
    }
    out
}

#[test]
fn a_straight_centred_run_excites_no_lateral_motion_and_a_lateral_input_does() {
    let (c, _, g) = car();
    let (muu, cuu, kuu) = c.body_block();
    let (cuw, kuw) = c.coupling();
    let (dt, n, v) = (1e-3, 2000, 50.0);
    let a_wheel = [
        g.half_bogie_spacing + g.half_wheelbase,
        g.half_bogie_spacing - g.half_wheelbase,
        -g.half_bogie_spacing + g.half_wheelbase,
        -g.half_bogie_spacing - g.half_wheelbase,
    ];
    // a 2 mm, 5 m long vertical dip on both rails (same on left and right: centred), passed at v
    let dip = |x: f64| if (0.0..5.0).contains(&x) { 0.001 * (1.0 - (2.0 * std::f64::consts::PI * x / 5.0).cos()) } else { 0.0 };
    let run = |lateral: f64| {
        let w = |s: usize| {
            let t = s as f64 * dt;
            let mut w = DVector::zeros(12);
            let mut wd = DVector::zeros(12);
            for (i, aw) in a_wheel.iter().enumerate() {
                let x = v * t - (a_wheel[0] - aw);
                let h = 1e-4;
                w[3 * i + 1] = dip(x);
                wd[3 * i + 1] = v * (dip(x + h) - dip(x - h)) / (2.0 * h);
                w[3 * i] = lateral * dip(x);
                wd[3 * i] = lateral * v * (dip(x + h) - dip(x - h)) / (2.0 * h);
            }
            -(&kuw * w) - (&cuw * wd)
        };
        newmark(&muu, &cuu, &kuu, w, dt, n)
    };
    let lateral_dofs = [0, 2, 4, 5, 7, 9, 10, 12, 14];
    let vertical = run(0.0);
    let body_z = vertical.iter().map(|u| u[1].abs()).fold(0.0, f64::max);
    assert!(body_z > 1e-4, "the dip moves the body vertically ({body_z})");
    let lat = vertical.iter().flat_map(|u| lateral_dofs.map(|i| u[i].abs())).fold(0.0, f64::max);
    assert!(lat == 0.0, "lateral motion {lat:e} on a centred run");
    let with = run(1.0);
    let lat = with.iter().flat_map(|u| lateral_dofs.map(|i| u[i].abs())).fold(0.0, f64::max);
    assert!(lat > 1e-5, "a lateral rail input moves the car laterally ({lat:e})");
}

#[test]
fn bad_data_are_refused_by_name() {
    let g = Car3dGeometry::etr500y(9.5, 1.5, false);
    let d = Car3dData { body_mass: -1.0, ..Car3dData::ETR500Y_CAR };
    assert!(Car3d::new(&d, &g).unwrap_err().to_string().contains("body_mass"));
    let d = Car3dData { secondary_lateral: (f64::NAN, 0.0), ..Car3dData::ETR500Y_CAR };
    assert!(Car3d::new(&d, &g).unwrap_err().to_string().contains("secondary_lateral.k"));
}
