//! The service check against hand calculations: EN 1993-1-1's curve c, a pinned strut, a
//! beam-column, and two simply supported girders under their weight and one axle.
use vbi_frame::design::{buckling_resistance, chi, service_check, utilisation, DesignOptions, Governing};
use vbi_frame::{Frame, FrameSpec};

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

#[test]
fn curve_c_reduction_factors_are_the_codes() {
    // χ = 1/(Φ + √(Φ² − λ̄²)), Φ = ½[1 + 0.49(λ̄ − 0.2) + λ̄²]: λ̄ = 1 gives Φ = 1.196, χ = 0.5399
    // (EN 1993-1-1 Fig. 6.4, curve c: 0.54); λ̄ = 0.5: Φ = 0.6985, χ = 0.8430; λ̄ = 2: Φ = 2.941,
    // χ = 0.1962
    assert!((chi(1.0, 0.49) - 0.539_9).abs() < 1e-4);
    assert!((chi(0.5, 0.49) - 0.843_0).abs() < 1e-4, "{}", chi(0.5, 0.49));
    assert!((chi(2.0, 0.49) - 0.196_2).abs() < 1e-4, "{}", chi(2.0, 0.49));
    assert_eq!(chi(0.1, 0.49), 1.0);
}

#[test]
fn a_pinned_strut_and_a_beam_column_by_hand() {
    // a 9 m strut of A = 100 cm², I_min = 2000 cm⁴, S235: N_cr = π²·2e11·2e-5/81 = 487.4 kN,
    // λ̄ = √(0.01·235e6/487.4e3) = 2.196, Φ = 3.400, χ(c) = 0.1668, N_b,Rd = 392.0 kN
    let (l, nb) = buckling_resistance(0.01, 2e-5, 2e11, 9.0, 235e6, 0.49);
    let ncr = std::f64::consts::PI.powi(2) * 2e11 * 2e-5 / 81.0;
    assert!(rel(l, (0.01 * 235e6 / ncr).sqrt()) < 1e-12);
    assert!(rel(nb, chi(l, 0.49) * 0.01 * 235e6) < 1e-12 && (nb - 392.0e3).abs() < 0.1e3, "{nb}");
    // 300 kN of compression and 50 MPa of bending: 300/392 + 50/235; in tension only yield counts
    let (u, g) = utilisation(-300e3, 50e6, 0.01, nb, 235e6);
    assert!(rel(u, 300e3 / nb + 50.0 / 235.0) < 1e-12 && g == Governing::Buckling);
    let (u, g) = utilisation(300e3, 50e6, 0.01, nb, 235e6);
    assert!(rel(u, (30e6 + 50e6) / 235e6) < 1e-12 && g == Governing::Yield);
}

#[test]
fn two_simply_supported_girders_under_their_weight_and_one_axle() {
    // two girders 1.5 m apart under the two rails, 9 m, ten elements each, tied at the supports
    let mut t = String::from(
        "vbi-frame,1\nname,two girders\nmaterial,steel,E=2e11,nu=0.3,rho=7850\n\
         section,g,ishape,b=0.30,h=0.60,tf=0.020,tw=0.012\nsection,x,ishape,b=0.20,h=0.40,tf=0.012,tw=0.008\n\
         group,main,material=steel\ngroup,cross,material=steel,density=1\n",
    );
    for (s, y) in [("l", 0.75), ("r", -0.75)] {
        t += &format!("node,{s}0,0,{y},0\nnode,{s}1,9,{y},0\nmember,G{s},{s}0,{s}1,section=g,group=main,divide=10\n");
    }
    t += "member,X0,l0,r0,section=x,group=cross\nmember,X1,l1,r1,section=x,group=cross\n\
          support,l0,dofs=ux;uy;uz;rx\nsupport,r0,dofs=ux;uy;uz;rx\nsupport,l1,dofs=uy;uz;rx\nsupport,r1,dofs=uy;uz;rx\n\
          rail,left,y=0.75,z=0\nrail,right,y=-0.75,z=0\n";
    let fr = Frame::new(FrameSpec::parse(&t, "girders.frame").unwrap()).unwrap();
    let p = 200e3;
    let opt = DesignOptions::default();
    let checks = service_check(&fr, &[(0.0, p)], &opt).unwrap();
    let gl = checks.iter().find(|c| c.member == "Gl").unwrap();
    // each girder: M = (P/2)·L/4 + wL²/8 at midspan (the weight lumped at the nodes gives wL²/8
    // exactly), σ = M·(h/2)/I_y
    let sec = &fr.model.sections[0];
    let w = 7850.0 * sec.a * 9.81;
    let m = 0.5 * p * 9.0 / 4.0 + w * 81.0 / 8.0;
    let sigma = m * 0.30 / sec.iy;
    assert!(rel(gl.stress, sigma) < 1e-6, "{} vs {sigma}", gl.stress);
    // its plates are within the class 3 limits: web 560/12 = 46.7 of 124, flange outstand
    // 144/20 = 7.2 of 14 (0.51, more than the stress's σ/f_y: the plates govern)
    let plate = vbi_frame::design::plate_slenderness(&sec.shape, 235e6);
    assert!(rel(plate, (0.56 / 0.012 / 124.0f64).max(0.144 / 0.020 / 14.0)) < 1e-12, "{plate}");
    assert!(sigma / 235e6 < plate && rel(gl.utilisation, plate) < 1e-12 && gl.governing == Governing::Plate, "{gl:?}");
    let thin = sec.scaled(0.2, 1.0);
    assert!(rel(vbi_frame::design::plate_slenderness(&thin.shape, 235e6), (0.30 - 0.0024) / 2.0 / 0.004 / 14.0) < 1e-9);
    // second moments raised beyond the plates' (a racking factor: gussets, knee braces) leave the
    // plates and their check as they were, also when the plates are scaled afterwards; the check
    // is continuous across a factor of 1 (it once vanished for any factor but 1)
    let bent = sec.with_bending(1.0 + 1e-12);
    assert!(matches!(bent.shape, vbi_frame::model::Shape::Generic { .. }) && rel(bent.iy, sec.iy) < 1e-11);
    assert_eq!(vbi_frame::design::plate_slenderness(bent.plate_shape(), 235e6), plate);
    let bent_thin = sec.with_bending(3.0).scaled(0.2, 1.0);
    assert!(rel(vbi_frame::design::plate_slenderness(bent_thin.plate_shape(), 235e6), (0.30 - 0.0024) / 2.0 / 0.004 / 14.0) < 1e-9);
    // written and read back, a raised section keeps its plates (as `ishape,…,bending=3`) and the
    // same service check; raised after scaling too (the order a reconstruction applies)
    let mut raised = fr.model.clone();
    raised.sections[0] = sec.scaled(0.9, 1.1).with_bending(3.0);
    let text = raised.to_text();
    assert!(text.contains("section,g,ishape,") && text.contains(",bending=3"), "{text}");
    let back = FrameSpec::parse(&text, "raised.frame").unwrap();
    let (a, b) = (&back.sections[0], &raised.sections[0]);
    assert_eq!((a.plates, a.a, a.j, &a.fibres), (b.plates, b.a, b.j, &b.fibres));
    assert!(rel(a.iy, b.iy) < 1e-15 && rel(a.iz, b.iz) < 1e-15, "{a:?} {b:?}");
    let u = |m: FrameSpec| service_check(&Frame::new(m).unwrap(), &[(0.0, p)], &opt).unwrap();
    let (ua, ub) = (u(back), u(raised.clone()));
    assert!(ua.iter().zip(&ub).all(|(x, y)| rel(x.utilisation, y.utilisation) < 1e-12 && x.governing == y.governing));
    // a section raised and then scaled is no longer its plates' (thin-walled laws): generic, as before
    raised.sections[0] = sec.with_bending(3.0).scaled(0.9, 1.1);
    assert!(raised.to_text().contains("section,g,generic,"));
    assert!(gl.compression < 1e-3 * p, "no axial force in a simply supported girder: {}", gl.compression);
    // bad settings are refused by name
    let e = service_check(&fr, &[(0.0, p)], &DesignOptions { fy: f64::NAN, ..opt }).unwrap_err().to_string();
    assert!(e.contains("fy"), "{e}");
}
