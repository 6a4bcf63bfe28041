//! The seed's §7.4 study with the core's monolithic solver (real coordinates, 25 elements,
//! dt = 0.02 s, Rayleigh 2 % at the first and last frequency): max midspan deflection of EC1
//! types 1, 2, 3, 5, 7, 9, 10 as moving loads and as 3-DOF cars.
use vbi_core::solve::{monolithic, Crossing, FeBridge};
use vbi_core::train::Train;
use vbi_core::vehicle::{MovingLoad, Suspensions, ThreeDof, VehicleBuilder};
use vbi_fe::damping::Rayleigh;
use vbi_fe::eigen;

fn main() {
    let l = vbi_fe::reference::PONTELAGOSCURO_SPAN;
    let beam = vbi_fe::reference::pontelagoscuro().beam().unwrap().assemble().unwrap();
    let md = eigen::modes(&beam.k, &beam.m, &[]).unwrap();
    let c = Rayleigh::from_pairs(md.omega[0], 0.02, *md.omega.last().unwrap(), 0.02).unwrap().matrix(&beam.m, &beam.k);
    let bridge = FeBridge::new(beam, &c);
    let dt: f64 = std::env::args().nth(1).map(|s| s.parse().unwrap()).unwrap_or(0.02);
    println!("type,speed_kmh,ml_max_mm,vbi_max_mm");
    for ty in [1, 2, 3, 5, 7, 9, 10] {
        let t = Train::catalogue(&format!("ec1-{ty}")).unwrap();
        let last = t.axles.last().unwrap().offset - t.axles[0].offset;
        let cr = Crossing::until_clear(t.speed, 0.0, dt, l, last, 2.0);
        let ml = monolithic(&bridge, &MovingLoad.build(&t, &Suspensions::default()).unwrap(), &cr, l / 2.0).unwrap();
        let vb = monolithic(&bridge, &ThreeDof.build(&t, &Suspensions::default()).unwrap(), &cr, l / 2.0).unwrap();
        println!("{ty},{:.0},{:.2},{:.2}", t.speed * 3.6, ml.max_w() * 1e3, vb.max_w() * 1e3);
    }
}
