//! Core benchmarks: a Newmark step of the 25-element beam; the monolithic VBI crossing of EC1 type 5
//! (96 axles, 3-DOF cars) over the 59.4 m beam (10 modes) at dt = 1 ms.
use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::{DMatrix, DVector};
use vbi_core::newmark::{Newmark, NewmarkParams};
use vbi_core::solve::{monolithic, Crossing, ModalBridge};
use vbi_core::train::Train;
use vbi_core::vehicle::{BuildDefault, ThreeDof};
use vbi_fe::beam::BeamModel;
use vbi_fe::damping::Rayleigh;
use vbi_fe::eigen;
use vbi_fe::modal::{ModalDamping, ModalModel};
use vbi_fe::reference::{PONTELAGOSCURO_MIDSPAN, PONTELAGOSCURO_SPAN};

fn beam() -> BeamModel {
    vbi_fe::reference::pontelagoscuro().beam().unwrap()
}

/// The beam's faer matrices as nalgebra ones, once, for the vehicle-side integrator.
fn dense(a: faer::MatRef<'_, f64>) -> DMatrix<f64> {
    DMatrix::from_fn(a.nrows(), a.ncols(), |i, j| a[(i, j)])
}

fn bench(c: &mut Criterion) {
    let a = beam().assemble().unwrap();
    let md = eigen::modes(&a.k, &a.m, &[]).unwrap();
    let cm: DMatrix<f64> =
        dense(Rayleigh::from_pairs(md.omega[0], 0.02, *md.omega.last().unwrap(), 0.02).unwrap().matrix(&a.m, &a.k).as_ref());
    let mut nm = Newmark::new(dense(a.m.as_ref()), cm, dense(a.k.as_ref()), 1e-3, NewmarkParams::default()).unwrap();
    let p = DVector::from_element(a.n_dof(), 1.0);
    let mut s = nm.initial(DVector::zeros(a.n_dof()), DVector::zeros(a.n_dof()), &p);
    c.bench_function("newmark_step_25_elements", |b| b.iter(|| nm.step(&mut s, p.as_slice())));

    let modal = ModalModel::from_beam("b", &beam(), 10, &ModalDamping::RayleighFirstLast(0.02)).unwrap();
    let bridge = ModalBridge::new(modal);
    let t = Train::catalogue("ec1-5").unwrap();
    let veh = ThreeDof.build_default(&t);
    let last = veh.contacts.last().unwrap().offset;
    let cr = Crossing::until_clear(t.speed, 0.0, 1e-3, PONTELAGOSCURO_SPAN, last, 0.0);
    let mut g = c.benchmark_group("monolithic");
    g.sample_size(10);
    g.bench_function(format!("ec1_5_3dof_crossing_{}_steps", cr.n_steps()), |b| {
        b.iter(|| monolithic(&bridge, &veh, &cr, PONTELAGOSCURO_MIDSPAN).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
