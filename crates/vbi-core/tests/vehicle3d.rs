//! The 27-DOF car: symmetric positive semi-definite K and C, five rigid-body modes with the wheels
//! free, static equilibrium, bounce / pitch / roll frequencies against their exact reduced
//! systems, and no lateral motion on a straight, centred run.
#![allow(clippy::needless_range_loop)]
use nalgebra::{DMatrix, DVector, SymmetricEigen};
use vbi_core::test_models::{Car3d, Car3dData, Car3dGeometry, N_BODY, N_DOF};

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

mod train_model {
    //! The 27dof vehicle model of a whole train ([`vbi_core::vehicle3d::Spatial`]).
    use super::*;
    use vbi_core::train::{Train, VehicleRole};
    use vbi_core::vehicle::{LinearVehicle, Suspensions, VehicleBuilder};
    use vbi_core::vehicle3d::Spatial;

    fn dof(v: &LinearVehicle, name: &str) -> usize {
        v.dof_names.iter().position(|n| n == name).unwrap_or_else(|| panic!("no DOF {name}"))
    }

    #[test]
    fn an_etr500y_car_of_the_train_equals_the_single_car_assembly() {
        // independent code paths: the train builder (rail weights, any bogie layout) and Car3d
        // (one 27 × 27 energy matrix, then partitioned)
        let t = Train::catalogue("etr500y").unwrap();
        let v = Spatial.build(&t, &Suspensions::default()).unwrap();
        let k = (0..t.vehicles.len()).find(|&k| t.vehicles[k].role == VehicleRole::PassengerCar).unwrap();
        let ax = t.vehicle_axles(k);
        assert_eq!(ax.len(), 4);
        let off: Vec<f64> = ax.iter().map(|&i| v.contacts[i].offset).collect();
        let (c1, c2) = (0.5 * (off[0] + off[1]), 0.5 * (off[2] + off[3]));
        let car = Car3d::new(&Car3dData::ETR500Y_CAR, &Car3dGeometry::etr500y(0.5 * (c2 - c1), 0.5 * (off[1] - off[0]), false)).unwrap();
        let mut idx = Vec::new();
        for body in ["body".to_string(), "bogie[1]".into(), "bogie[2]".into()] {
            for d in vbi_core::vehicle3d::BODY_DOFS {
                idx.push(dof(&v, &format!("car[{}].{body}.{d}", k + 1)));
            }
        }
        let (m, c, kk) = car.body_block();
        let rel = |a: f64, b: f64, scale: f64| (a - b).abs() <= 1e-12 * scale;
        let (ks, cs) = (kk.amax(), c.amax());
        for a in 0..N_BODY {
            assert!(rel(v.m[(idx[a], idx[a])], m[(a, a)], m[(a, a)]), "M {a}: {} vs {}", v.m[(idx[a], idx[a])], m[(a, a)]);
            for b in 0..N_BODY {
                assert!(rel(v.k[(idx[a], idx[b])], kk[(a, b)], ks), "K {a},{b}: {} vs {}", v.k[(idx[a], idx[b])], kk[(a, b)]);
                assert!(rel(v.c[(idx[a], idx[b])], c[(a, b)], cs), "C {a},{b}");
            }
            // no coupling to the other vehicles
            for j in (0..v.n_dof()).filter(|j| !idx.contains(j)) {
                assert_eq!(v.k[(idx[a], j)], 0.0);
            }
        }
        // contact forces for an arbitrary state (less the static loads, which come from the train)
        let n = v.n_dof();
        let mut u = vec![0.0; n];
        let mut ud = vec![0.0; n];
        let (mut u15, mut ud15) = (vec![0.0; N_BODY], vec![0.0; N_BODY]);
        for a in 0..N_BODY {
            u15[a] = 1e-3 * ((a * 7 % 11) as f64 - 5.0);
            ud15[a] = 1e-2 * ((a * 5 % 13) as f64 - 6.0);
            u[idx[a]] = u15[a];
            ud[idx[a]] = ud15[a];
        }
        let (mut w12, mut wd12, mut wa12) = (vec![0.0; 12], vec![0.0; 12], vec![0.0; 12]);
        for r in 0..12 {
            w12[r] = 1e-3 * ((r * 3 % 7) as f64 - 3.0);
            wd12[r] = 1e-2 * ((r * 5 % 9) as f64 - 4.0);
            wa12[r] = 0.1 * ((r * 2 % 5) as f64 - 2.0);
        }
        // the track's (z, y, φ) at rail level; Car3d's wheelset (y, z, φ) is at the axle centre,
        // H = 0.45 m above: y_c = y + Hφ, and its roll moment moves down by H·F_y
        let h = 0.45;
        let track = |s: &[f64], w: usize| [s[3 * w], s[3 * w + 1], s[3 * w + 2]];
        let to_car = |s: &[f64]| -> Vec<f64> { (0..4).flat_map(|w| [s[3 * w + 1] + h * s[3 * w + 2], s[3 * w], s[3 * w + 2]]).collect() };
        let fc = car.rail_forces(&u15, &ud15, &to_car(&w12), &to_car(&wd12), &to_car(&wa12));
        for (w, &i) in ax.iter().enumerate() {
            let f = v.rail_forces(i, &u, &ud, track(&w12, w), track(&wd12, w), track(&wa12, w));
            let want = [fc[3 * w + 1], fc[3 * w], fc[3 * w + 2] + h * fc[3 * w]];
            let (fq, wq) = (f[0] - v.contacts[i].static_load, want[0] - car.static_load[w]);
            let scale = fc.iter().fold(1.0f64, |a, x| a.max(x.abs()));
            for (a, b) in [(fq, wq), (f[1], want[1]), (f[2], want[2])] {
                assert!((a - b).abs() <= 1e-10 * scale, "wheelset {w}: {f:?} vs {want:?}");
            }
        }
    }

    #[test]
    fn every_catalogue_train_builds_symmetric_grounded_and_in_static_equilibrium() {
        for name in Train::catalogue_names() {
            let t = Train::catalogue(&name).unwrap();
            let v = Spatial.build(&t, &Suspensions::default()).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(v.components, 3);
            for (what, a) in [("K", &v.k), ("C", &v.c)] {
                let top = a.amax();
                assert!((a - a.transpose()).amax() <= 1e-12 * top, "{name}: {what} symmetric");
                // PSD: A + 1e-9·max·I has a Cholesky factor (no eigenvalue below −1e-9·max)
                let shifted = a + DMatrix::identity(a.nrows(), a.nrows()) * (1e-9 * top);
                assert!(shifted.cholesky().is_some(), "{name}: {what} PSD");
            }
            // on the rail every body DOF is held (lateral, roll and yaw too): K positive definite
            assert!(v.k.clone().cholesky().is_some(), "{name}: K not positive definite on the rail");
            // vertical plane (z, pitch) and lateral plane (y, roll, yaw) decouple for a symmetric car
            let vert: Vec<bool> = v.dof_names.iter().map(|n| n.ends_with(".z") || n.ends_with(".pitch")).collect();
            let top = v.k.amax();
            for i in 0..v.n_dof() {
                for j in 0..v.n_dof() {
                    if vert[i] != vert[j] {
                        assert!(v.k[(i, j)].abs() <= 1e-12 * top, "{name}: {} – {}", v.dof_names[i], v.dof_names[j]);
                    }
                }
            }
            // at rest on a straight rigid rail: the static axle loads, no lateral force or moment
            let z = vec![0.0; v.n_dof()];
            for i in 0..v.contacts.len() {
                let f = v.rail_forces(i, &z, &z, [0.0; 3], [0.0; 3], [0.0; 3]);
                assert_eq!(f, [t.axles[i].load, 0.0, 0.0], "{name} axle {i}");
            }
            // mass balance: bodies + bogies + wheelsets = ΣQ/g (when the train does not give its
            // body masses, as the ETR500Y does)
            if t.body_mass.is_some() {
                continue;
            }
            let bodies: f64 = (0..v.n_dof()).filter(|&d| v.dof_names[d].ends_with(".z")).map(|d| v.m[(d, d)]).sum();
            let total = bodies + v.contacts.iter().map(|c| c.wheel_mass).sum::<f64>();
            assert!((total - t.total_load() / vbi_core::G).abs() < 1e-9 * total, "{name}: {total}");
        }
    }

    #[test]
    fn the_flat_coupling_of_the_fmu_equals_the_nested_form_of_the_monolithic_solver() {
        // FlatCoupling (the vehicle FMU's inner loop, by channel) against LinearVehicle::rhs and
        // ::rail_forces (the monolithic solver's), for arbitrary states, on a train with lone
        // wheelsets and articulation bogies too
        for name in ["etr500y", "ec1-4", "ec1-6", "ec1-5"] {
            let t = Train::catalogue(name).unwrap();
            let v = Spatial.build(&t, &Suspensions::default()).unwrap();
            let f = vbi_core::vehicle::FlatCoupling::new(&v);
            let (n, na) = (v.n_dof(), v.contacts.len());
            assert_eq!((f.components(), f.n_contacts()), (3, na));
            let val = |k: usize, a: usize, b: usize, s: f64| s * ((k * a % b) as f64 - (b / 2) as f64);
            let w: Vec<f64> = (0..3 * na).map(|k| val(k, 7, 11, 1e-3)).collect();
            let wd: Vec<f64> = (0..3 * na).map(|k| val(k, 5, 13, 1e-2)).collect();
            let wa: Vec<f64> = (0..3 * na).map(|k| val(k, 3, 7, 0.1)).collect();
            let u: Vec<f64> = (0..n).map(|d| val(d, 3, 17, 1e-3)).collect();
            let ud: Vec<f64> = (0..n).map(|d| val(d, 11, 19, 1e-2)).collect();
            let (mut p1, mut p2) = (vec![0.0; n], vec![0.0; n]);
            v.rhs(&w, &wd, &mut p1);
            f.rhs(&w, &wd, &mut p2);
            let scale = p1.iter().fold(1.0f64, |m, x| m.max(x.abs()));
            assert!(p1.iter().zip(&p2).all(|(a, b)| (a - b).abs() <= 1e-13 * scale), "{name}: rhs");
            let mut fl = vec![0.0; 3 * na];
            f.contact_forces(&u, &ud, &w, &wd, &wa, &mut fl);
            for i in 0..na {
                let at = |s: &[f64]| [s[i], s[na + i], s[2 * na + i]];
                let want = v.rail_forces(i, &u, &ud, at(&w), at(&wd), at(&wa));
                for c in 0..3 {
                    assert!((fl[c * na + i] - want[c]).abs() <= 1e-12 * t.axles[i].load, "{name} axle {i} component {c}");
                }
            }
        }
    }

    #[test]
    fn a_kind_without_lateral_data_is_refused_by_name() {
        let t = Train::catalogue("ec1-5").unwrap();
        let mut d = Suspensions::default();
        d.wagon.lateral = None;
        let e = Spatial.build(&t, &d).unwrap_err().to_string();
        assert!(e.contains("FreightWagon") && e.contains("lateral"), "{e}");
        let text = Suspensions::default().to_text().replacen("kpy = 2000000.0", "kpy = -1.0", 1);
        let e = Suspensions::parse(&text, "v.toml").unwrap_err().to_string();
        assert!(e.contains("v.toml:") && e.contains("wagon.lateral.kpy"), "{e}");
    }
}
