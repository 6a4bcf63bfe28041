//! The 3D frame element against closed forms: cantilever and simply supported beams in both planes,
//! torsion and axial modes, a Timoshenko beam, a portal frame against slope-deflection, rigid-body
//! motions free of force, sparse Lanczos against the dense solver, bad input.
use std::f64::consts::PI;
use vbi_frame::{Frame, FrameError, FrameSpec};

const E: f64 = 2.0e11;
const NU: f64 = 0.25;
const RHO: f64 = 7850.0;
// a generic section with distinct inertias so the two bending planes separate
const A: f64 = 0.01;
const IY: f64 = 4.0e-4;
const IZ: f64 = 1.0e-4;
const J: f64 = 2.0e-4;
// simply supported runs: the Timoshenko element with the Euler–Bernoulli consistent mass converges as
// O((nπh/L)²): 2.2e-5 at n = 2 with 48 elements, a quarter of that with 96
const NE: usize = 96;

fn beam(l: f64, n: usize, supports: &str, extra: &str) -> String {
    let mut s = format!(
        "vbi-frame,1\nname,test beam\n{extra}\nmaterial,steel,E={E},nu={NU},rho={RHO}\nsection,s,generic,A={A},Iy={IY},Iz={IZ},J={J},Asy=0.004,Asz=0.005\ngroup,g,material=steel\n"
    );
    s += "node,a,0,0,0\n";
    s += &format!("node,b,{l},0,0\n");
    s += &format!("member,m,a,b,section=s,group=g,divide={n}\n");
    s += supports;
    s
}

fn frame(text: &str) -> Frame {
    Frame::new(FrameSpec::parse(text, "test.frame").unwrap()).unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Frequencies of the lowest `n` modes whose classification by DOF family is `dir` (1 = lateral y,
/// 2 = vertical z, 3 = torsion, 0 = axial): the family with the largest share of the mode.
fn family_freqs(fr: &Frame, md: &vbi_frame::Modes, fam: usize) -> Vec<f64> {
    let mesh = fr.mesh();
    let f = md.frequencies_hz();
    (0..md.len())
        .filter(|&j| {
            let mut e = [0.0; 4];
            for (i, &g) in mesh.global_of.iter().enumerate() {
                let d = g % 6;
                let k = match d {
                    0 => 0,
                    1 => 1,
                    2 => 2,
                    3 => 3,
                    _ => continue,
                };
                e[k] += md.shapes[(i, j)].powi(2) * if k == 3 { 1e4 } else { 1.0 };
            }
            (0..4).max_by(|&a, &b| e[a].total_cmp(&e[b])).unwrap() == fam
        })
        .map(|j| f[j])
        .collect()
}

#[test]
fn cantilever_in_both_planes_torsion_and_axial() {
    let l = 10.0;
    // 40 elements: the cubic element's frequency error for mode 1 is ~(h/L)^4 ≈ 4e-7
    let fr = frame(&beam(l, 40, "support,a,fixed\n", ""));
    let md = fr.modes(12).unwrap();
    let mu = RHO * A;
    let beta = [1.875104068711961, 4.694091132974175];
    let g = E / (2.0 * (1.0 + NU));
    for (fam, i) in [(1usize, IZ), (2, IY)] {
        let got = family_freqs(&fr, &md, fam);
        for (n, b) in beta.iter().enumerate() {
            let exact = b * b / (2.0 * PI * l * l) * (E * i / mu).sqrt();
            assert!(rel(got[n], exact) < 2e-5, "plane {fam} mode {n}: {} vs {exact}", got[n]);
        }
    }
    // torsion: f = (2n−1)/(4L) √(GJ/ρI_p); the consistent linear element's error is (πh/2L)²/12 ≈ 1.3e-4 for mode 1
    let ip = IY + IZ;
    let tor = family_freqs(&fr, &md, 3);
    let exact = 1.0 / (4.0 * l) * (g * J / (RHO * ip)).sqrt();
    assert!(rel(tor[0], exact) < 3e-4, "torsion {} vs {exact}", tor[0]);
    // axial: f = 1/(4L) √(E/ρ) = 126 Hz, beyond the 12 lowest modes: check with more modes
    let md = fr.modes(30).unwrap();
    let ax = family_freqs(&fr, &md, 0);
    let exact = 1.0 / (4.0 * l) * (E / RHO).sqrt();
    assert!(rel(ax[0], exact) < 3e-4, "axial {} vs {exact}", ax[0]);
}

#[test]
fn simply_supported_euler_bernoulli_and_timoshenko() {
    let l = 12.0;
    let sup = "support,a,dofs=ux;uy;uz;rx\nsupport,b,dofs=uy;uz;rx\n";
    let mu = RHO * A;
    let g = E / (2.0 * (1.0 + NU));
    for (extra, timo) in [("", false), ("element,timoshenko", true)] {
        let fr = frame(&beam(l, NE, sup, extra));
        let md = fr.modes(8).unwrap();
        for (fam, i, asx) in [(1usize, IZ, 0.004), (2, IY, 0.005)] {
            let got = family_freqs(&fr, &md, fam);
            for n in 1..=2 {
                let k = n as f64 * PI / l;
                let mut w2 = E * i * k.powi(4) / mu;
                if timo {
                    // bending and shear compliance in series (no rotary inertia in the mass)
                    w2 /= 1.0 + E * i * k * k / (g * asx);
                }
                let exact = w2.sqrt() / (2.0 * PI);
                assert!(rel(got[n - 1], exact) < 2e-5, "timoshenko={timo} plane {fam} n={n}: {} vs {exact}", got[n - 1]);
            }
        }
    }
}

#[test]
fn portal_frame_sway_stiffness_matches_slope_deflection() {
    // fixed bases, rigid joints; columns h, beam b; large A so axial strain is negligible: its share of the sway is ~ I/(A h²) ≈ 6e-8
    let (h, b, ic, ib) = (4.0, 6.0, 1e-4, 3e-4);
    let text = format!(
        "vbi-frame,1\nmaterial,steel,E={E},nu={NU},rho={RHO}\nsection,c,generic,A=100.0,Iy={ic},Iz={ic},J=1e-4\nsection,bm,generic,A=100.0,Iy={ib},Iz={ib},J=1e-4\ngroup,g,material=steel\n\
         node,1,0,0,0\nnode,2,0,0,{h}\nnode,3,{b},0,{h}\nnode,4,{b},0,0\n\
         member,c1,1,2,section=c,group=g\nmember,bb,2,3,section=bm,group=g\nmember,c2,4,3,section=c,group=g\n\
         support,1,fixed\nsupport,4,fixed\n"
    );
    let fr = frame(&text);
    let hforce = 1000.0;
    let u = fr.static_displacements(&[(1, 0, hforce)]).unwrap();
    let sway = 0.5 * (u[6] + u[12]);
    let (c, g) = (E * ic / h, E * ib / b);
    let k = c / (h * h) * (24.0 - 72.0 * c / (4.0 * c + 6.0 * g));
    assert!(rel(hforce / sway, k) < 1e-5, "portal stiffness {} vs {k}", hforce / sway);
}

#[test]
fn rigid_body_motions_produce_no_force() {
    // a skew space frame held by one spring: K u_rigid is zero except at the spring
    let text = format!(
        "vbi-frame,1\nelement,timoshenko\nmaterial,steel,E={E},nu={NU},rho={RHO}\nsection,s,box,b=0.3,h=0.5,tf=0.02,tw=0.015\ngroup,g,material=steel\n\
         node,1,0,0,0\nnode,2,3,1,0.5\nnode,3,4,-2,3\nnode,4,1,1,4\n\
         member,a,1,2,section=s,group=g,divide=2\nmember,b,2,3,section=s,group=g\nmember,c,3,4,section=s,group=g,ref=1:1:0\nmember,d,4,1,section=s,group=g,divide=3\n\
         spring,1,dof=ux,k=1e6\n"
    );
    let fr = frame(&text);
    let mesh = fr.mesh();
    let n = mesh.n_free();
    let kd = vbi_frame::assemble::to_dense(&fr.system.k);
    let scale = (0..n).map(|i| kd[(i, i)]).fold(0.0f64, f64::max);
    // translation along (1, 2, 3) and rotation about the axis (0.3, −1, 0.5) through (1, 2, −1)
    let t = [1.0, 2.0, 3.0];
    let w = [0.3, -1.0, 0.5];
    let p0 = [1.0, 2.0, -1.0];
    for motion in 0..2 {
        let mut u = vec![0.0; n];
        for (node, c) in mesh.coords.iter().enumerate() {
            let r = [c[0] - p0[0], c[1] - p0[1], c[2] - p0[2]];
            let (tr, rot) = if motion == 0 {
                (t, [0.0; 3])
            } else {
                ([w[1] * r[2] - w[2] * r[1], w[2] * r[0] - w[0] * r[2], w[0] * r[1] - w[1] * r[0]], w)
            };
            for d in 0..6 {
                if let Some(f) = mesh.dof(node, d) {
                    u[f] = if d < 3 { tr[d] } else { rot[d - 3] };
                }
            }
        }
        let spring = mesh.dof(0, 0).unwrap();
        for i in 0..n {
            let f: f64 = (0..n).map(|j| kd[(i, j)] * u[j]).sum();
            let f = if i == spring { f - 1e6 * u[i] } else { f };
            assert!(f.abs() < 1e-9 * scale, "motion {motion}: force {f} at free dof {i}");
        }
    }
    // K and M symmetric
    let md = vbi_frame::assemble::to_dense(&fr.system.m);
    for i in 0..n {
        for j in 0..n {
            assert!((kd[(i, j)] - kd[(j, i)]).abs() <= 1e-9 * scale);
            assert!((md[(i, j)] - md[(j, i)]).abs() <= 1e-12 * md[(i, i)].abs().max(1.0));
        }
    }
}

/// A pyramid of boxes on a rectangle (hinge, roller and two vertical supports), a point mass at
/// its apex, with the `mass` matrix ("consistent" or "lumped").
fn pyramid(mass: &str) -> Frame {
    frame(&format!(
        "vbi-frame,1\nmass_matrix,{mass}\nmaterial,steel,E={E},nu={NU},rho={RHO}\nsection,s,box,b=0.3,h=0.5,tf=0.02,tw=0.015\ngroup,g,material=steel,added_mass=150\n\
         node,1,0,0,0\nnode,2,8,0,0\nnode,3,8,3,0\nnode,4,0,3,0\nnode,5,4,1.5,3\n\
         member,a,1,2,section=s,group=g,divide=6\nmember,b,2,3,section=s,group=g,divide=3\nmember,c,3,4,section=s,group=g,divide=6\nmember,d,4,1,section=s,group=g,divide=3\n\
         member,e,1,5,section=s,group=g,divide=4\nmember,f,2,5,section=s,group=g,divide=4\nmember,g,3,5,section=s,group=g,divide=4\nmember,h,4,5,section=s,group=g,divide=4\n\
         support,1,hinge\nsupport,2,roller-x\nsupport,3,dofs=uz\nsupport,4,dofs=uz\nmass,5,m=500,Ixx=10\n"
    ))
}

#[test]
fn lanczos_equals_the_dense_solver_with_both_mass_matrices() {
    for mass in ["consistent", "lumped"] {
        let fr = pyramid(mass);
        let sp = fr.modes(10).unwrap();
        let de = fr.dense_modes(10).unwrap();
        for j in 0..10 {
            assert!(rel(sp.omega[j], de.omega[j]) < 1e-8, "{mass} mode {j}: {} vs {}", sp.omega[j], de.omega[j]);
            let a: Vec<f64> = (0..sp.shapes.nrows()).map(|i| sp.shapes[(i, j)]).collect();
            let b: Vec<f64> = (0..de.shapes.nrows()).map(|i| de.shapes[(i, j)]).collect();
            let m = vbi_frame::modes::mac(&a, &b);
            assert!(m > 0.9999, "{mass} mode {j}: MAC {m}");
        }
    }
}

/// The Sturm count (negative pivots of K − σM) equals the number of the dense solver's
/// eigenvalues below σ, at shifts between every pair of them, and `modes_below` built on it
/// returns exactly the modes up to the cut-off.
#[test]
fn the_sturm_count_equals_the_dense_eigenvalues_below_every_shift() {
    for mass in ["consistent", "lumped"] {
        let fr = pyramid(mass);
        let de = fr.dense_modes(30).unwrap();
        let lam: Vec<f64> = de.omega.iter().map(|w| w * w).collect();
        for j in 0..lam.len() - 1 {
            if rel(lam[j], lam[j + 1]) < 1e-6 {
                continue; // a repeated pair: no shift strictly between them
            }
            let sigma = (lam[j] * lam[j + 1]).sqrt();
            let below = lam.iter().filter(|l| **l < sigma).count();
            assert_eq!(vbi_frame::lanczos::count_below(&fr.system.k, &fr.system.m, sigma), Some(below), "{mass}, σ = {sigma}");
        }
        let cut = (lam[11] * lam[12]).sqrt().sqrt() / (2.0 * std::f64::consts::PI);
        let md = fr.modes_below(cut, 100).unwrap();
        assert_eq!(md.len(), 12, "{mass}: modes below {cut} Hz");
        for j in 0..12 {
            assert!(rel(md.omega[j], de.omega[j]) < 1e-8, "{mass} mode {j}: {} vs {}", md.omega[j], de.omega[j]);
        }
    }
}

fn err(text: &str) -> FrameError {
    match FrameSpec::parse(text, "bad.frame").and_then(Frame::new) {
        Ok(fr) => fr.modes(3).expect_err("bad input accepted"),
        Err(e) => e,
    }
}

const HEAD: &str =
    "vbi-frame,1\nmaterial,steel,E=2e11,nu=0.25,rho=7850\nsection,s,generic,A=0.01,Iy=1e-4,Iz=1e-4,J=1e-4\ngroup,g,material=steel\n";

#[test]
fn bad_input_is_rejected_naming_the_node_member_or_field() {
    let e = err(&format!("{HEAD}node,a,0,0,0\nnode,b,5,0,0\nnode,lost,2,2,2\nmember,m,a,b,section=s,group=g\nsupport,a,fixed\n"));
    assert!(matches!(&e, FrameError::Node { node, .. } if node == "lost"), "{e}");
    assert!(e.to_string().contains("dangling"), "{e}");

    let e = err(&format!("{HEAD}node,a,0,0,0\nnode,b,0,0,0\nmember,short,a,b,section=s,group=g\nsupport,a,fixed\n"));
    assert!(matches!(&e, FrameError::Member { member, .. } if member == "short"), "{e}");
    assert!(e.to_string().contains("zero length"), "{e}");

    // a beam on one hinge: free to spin about the hinge
    let e = err(&format!("{HEAD}node,a,0,0,0\nnode,b,5,0,0\nmember,m,a,b,section=s,group=g,divide=4\nsupport,a,hinge\n"));
    assert!(matches!(e, FrameError::Singular { .. }), "{e}");
    assert!(e.to_string().contains("node"), "{e}");

    let e = err("vbi-frame,1\nmaterial,steel,E=2e11,nu=0.25,rho=7850\nsection,s,generic,A=0.01,Iy=-1e-4,Iz=1e-4,J=1e-4\n");
    let s = e.to_string();
    assert!(s.contains("bad.frame:3") && s.contains("Iy"), "{s}");
    let e = err("vbi-frame,1\nmaterial,steel,E=2e11,nu=0.25,rho=7850\nsection,s,box,b=0.3,h=0,tf=0.01,tw=0.01\n");
    assert!(e.to_string().contains("bad.frame:3") && e.to_string().contains("'h'"), "{e}");
    // a fatigue check on a section without fibre points: its bending could not be recovered
    let e = err(&format!("{HEAD}node,a,0,0,0\nnode,b,5,0,0\nmember,m,a,b,section=s,group=g\nsupport,a,fixed\ncheck,c,member=m\n"));
    assert!(e.to_string().contains("bad.frame:9") && e.to_string().contains("no fibre points"), "{e}");
    let e = err(&format!("{HEAD}node,a,0,0,0\nnode,b,5,0,0\nmember,m,a,b,section=s,group=g,ref=1:x:0\n"));
    assert!(e.to_string().contains("bad.frame:7") && e.to_string().contains("'ref'"), "{e}");
    let e = err(&format!("{HEAD}node,a,0,0,0\nnode,b,5,0,0\nmember,m,a,c,section=s,group=g\n"));
    assert!(e.to_string().contains("bad.frame:7") && e.to_string().contains("unknown node 'c'"), "{e}");
}

#[test]
fn rails_that_do_not_match_are_refused_for_the_track_model() {
    // two stringers as rails, divided differently: their nodes are not at the same x
    let text = format!(
        "{HEAD}node,a,0,0.75,0\nnode,b,10,0.75,0\nnode,c,0,-0.75,0\nnode,d,10,-0.75,0\n\
         member,l,a,b,section=s,group=g,divide=4\nmember,r,c,d,section=s,group=g,divide=5\nmember,x0,a,c,section=s,group=g\nmember,x1,b,d,section=s,group=g\n\
         support,a,hinge\nsupport,c,hinge\nsupport,b,roller-x\nsupport,d,roller-x\nrail,left,y=0.75,z=0\nrail,right,y=-0.75,z=0\n"
    );
    let fr = Frame::new(FrameSpec::parse(&text, "rails.frame").unwrap()).unwrap();
    let e = fr.checked_rails().unwrap_err().to_string();
    assert!(e.contains("rails.frame") && e.contains("same x"), "{e}");
    let md = fr.modes(2).unwrap();
    assert!(fr.modal_model(&md, &[0.01, 0.01], None).is_err());
    assert!(vbi_frame::stress::StressRecovery::new(&fr, &md).is_err());
}

#[test]
fn a_scaled_section_is_its_scaled_plates_and_a_generic_one_follows_the_thin_walled_laws() {
    let text = "vbi-frame,1\nname,s\nmaterial,steel,E=2e11,nu=0.3,rho=7850\n\
        section,bx,box,b=0.50,h=0.60,tf=0.012,tw=0.010\n\
        section,it,ishape,b=0.30,h=0.90,tf=0.020,tw=0.012\n\
        section,go,generic,A=0.01,Iy=2e-4,Iz=1e-4,J=3e-7,Asy=0.004,Asz=0.005,ymax=0.2,zmax=0.3,wall=open\n\
        section,gc,generic,A=0.01,Iy=2e-4,Iz=1e-4,J=3e-4\n";
    let tail = "group,g,material=steel\nnode,a,0,0,0\nnode,b,1,0,0\nmember,m,a,b,section=bx,group=g\nsupport,a,fixed\n";
    let spec = FrameSpec::parse(&format!("{text}{tail}"), "s.frame").unwrap();
    let (bx, it, go, gc) = (&spec.sections[0], &spec.sections[1], &spec.sections[2], &spec.sections[3]);
    // the identity changes nothing
    for s in [bx, it, go, gc] {
        assert_eq!(&s.scaled(1.0, 1.0), s);
    }
    // a box with every plate 1.3× thicker and 1.1× wider, against the box written out
    let written =
        FrameSpec::parse(&format!("{}section,bx2,box,b={},h={},tf={},tw={}\n{tail}", text, 0.55, 0.66, 0.012 * 1.3, 0.013), "t.frame")
            .unwrap();
    let (a, b) = (bx.scaled(1.3, 1.1), &written.sections[4]);
    for (x, y) in [(a.a, b.a), (a.iy, b.iy), (a.iz, b.iz), (a.j, b.j)] {
        assert!(rel(x, y) < 1e-12, "{x} {y}");
    }
    // the thin box's exact scaling approaches the thin-walled law t·w (area) and t·w³ (I): the
    // difference is of the order of t/b = 2 %
    let t = bx.scaled(1.3, 1.1);
    assert!(rel(t.a / bx.a, 1.3 * 1.1) < 0.03 && rel(t.iy / bx.iy, 1.3 * 1.1f64.powi(3)) < 0.03);
    // generic sections: the laws exactly; J by the wall
    let (o, c) = (go.scaled(2.0, 1.5), gc.scaled(2.0, 1.5));
    assert!(rel(o.a, 0.01 * 3.0) < 1e-15 && rel(o.iy, 2e-4 * 2.0 * 3.375) < 1e-15 && rel(o.iz, 1e-4 * 6.75) < 1e-15);
    assert!(rel(o.j, 3e-7 * 8.0 * 1.5) < 1e-15, "open: J ∝ t³w");
    assert!(rel(c.j, 3e-4 * 2.0 * 3.375) < 1e-15, "closed: J ∝ tw³");
    assert!(rel(o.fibres[0].1, 0.45) < 1e-15 && rel(o.asz.unwrap(), 0.015) < 1e-15);
    // written and read back, a scaled section is the same section
    let mut s2 = spec.clone();
    s2.sections = vec![bx.scaled(1.3, 1.1), it.scaled(0.8, 1.2), go.scaled(2.0, 1.5), gc.clone()];
    let back = FrameSpec::parse(&s2.to_text(), "back.frame").unwrap();
    for (x, y) in back.sections.iter().zip(&s2.sections) {
        assert!(rel(x.a, y.a) < 1e-12 && rel(x.iy, y.iy) < 1e-12 && rel(x.j, y.j) < 1e-12, "{x:?} {y:?}");
        assert_eq!(std::mem::discriminant(&x.shape), std::mem::discriminant(&y.shape));
    }
    let e =
        FrameSpec::parse(&format!("{text}section,bad,generic,A=1,Iy=1,Iz=1,J=1,wall=porous\n{tail}"), "w.frame").unwrap_err().to_string();
    assert!(e.contains("w.frame") && e.contains("w.frame:8") && e.contains("wall"), "{e}");
}

#[test]
fn vary_lines_are_read_written_back_and_refused_by_line_and_field() {
    let head = "vbi-frame,1\nname,v\nmaterial,steel,E=2e11,nu=0.3,rho=7850\nsection,s,ishape,b=0.3,h=0.6,tf=0.02,tw=0.01\n\
        group,g,material=steel\nnode,a,0,0,0\nnode,b,4,0,0\nmember,m,a,b,section=s,group=g\nsupport,a,fixed\n";
    let good = format!(
        "{head}vary,thickness,section=s,sigma=0.5,range=4\nvary,bending,section=s,sigma=1,range=10,min=1\n\
         vary,added_mass,group=g,mean=100,sigma=50,max=500\nvary,spring,node=b,dof=uz,mean=8,sigma=1,min=6,max=11\n"
    );
    let m = FrameSpec::parse(&good, "v.frame").unwrap();
    assert_eq!(m.vary.len(), 4);
    assert!((m.vary[0].lo + 4f64.ln()).abs() < 1e-15 && (m.vary[1].lo).abs() < 1e-15);
    assert_eq!((m.vary[2].mean, m.vary[2].lo, m.vary[2].hi), (100.0, 0.0, 500.0));
    let back = FrameSpec::parse(&m.to_text(), "back.frame").unwrap();
    for (x, y) in back.vary.iter().zip(&m.vary) {
        assert_eq!(x.what, y.what);
        assert!((x.lo - y.lo).abs() < 1e-12 && (x.hi - y.hi).abs() < 1e-12 && x.sigma == y.sigma && x.mean == y.mean);
    }
    for (line, field) in [
        ("vary,thickness,section=t,sigma=0.5,range=4", "section"),
        ("vary,thickness,section=s,sigma=0.5,range=0.5", "range"),
        ("vary,thickness,section=s,range=4", "sigma"),
        ("vary,width,section=s,sigma=0.2,range=2,min=1.5", "min"),
        ("vary,added_mass,group=h,sigma=5,max=10", "group"),
        ("vary,added_mass,group=g,mean=20,sigma=5,max=10", "max"),
        ("vary,spring,node=b,dof=uw,mean=8,sigma=1,min=6,max=11", "dof"),
        ("vary,spring,node=c,dof=uz,mean=8,sigma=1,min=6,max=11", "node"),
        ("vary,spring,node=b,dof=uz,sigma=1,min=6,max=11", "mean"),
        ("vary,colour,section=s,sigma=1,range=2", "vary"),
    ] {
        let e = FrameSpec::parse(&format!("{head}{line}\n"), "v.frame").unwrap_err().to_string();
        assert!(e.contains("v.frame:10") && e.contains(&format!("'{field}'")), "{line}: {e}");
    }
    let e = FrameSpec::parse(
        &format!("{head}vary,thickness,section=s,sigma=0.5,range=4\nvary,thickness,section=s,sigma=0.2,range=2\n"),
        "v.frame",
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("v.frame:11") && e.contains("line 10"), "{e}");
}

/// A beam between two clamped nodes whose member ends are semi-rigid (fixity r), under a central
/// point load: with the end moment M the end rotation of the simply supported beam, θ₀ = PL²/16EI,
/// less that of two equal end moments, ML/2EI, equals the spring's rotation M/k, so
/// M = θ₀/(1/k + L/2EI) with 1/k = (1/r − 1)L/3EI, and the deflection is PL³/48EI − ML²/8EI
/// (exact for cubic elements with the load at a node).
fn semi_rigid_midspan(p: f64, l: f64, ei: f64, r: f64) -> f64 {
    let theta0 = p * l * l / (16.0 * ei);
    let flex = if r > 0.0 { (1.0 / r - 1.0) * l / (3.0 * ei) } else { f64::INFINITY };
    let m = if flex.is_finite() { theta0 / (flex + l / (2.0 * ei)) } else { 0.0 };
    p * l.powi(3) / (48.0 * ei) - m * l * l / (8.0 * ei)
}

#[test]
fn semi_rigid_joints_match_the_closed_form_in_and_out_of_plane() {
    let (l, p) = (8.0, 1.0e4);
    for (r_in, r_out) in [(1.0, 1.0), (0.0, 0.0), (0.3, 0.7), (0.85, 0.05)] {
        let mut text = beam(l, 4, "support,a,fixed\nsupport,b,fixed\n", "");
        text = text.replace("group,g,material=steel", &format!("group,g,material=steel,fixity_in={r_in},fixity_out={r_out}"));
        let fr = frame(&text);
        let mid = fr.mesh().names.iter().position(|n| n == "m@2").unwrap();
        let u = fr.static_displacements(&[(mid, 2, -p), (mid, 1, p)]).unwrap();
        // the xz plane's normal is y: in-plane bending is about local y (I_y, vertical), out of it about z
        let (w, v) = (-u[6 * mid + 2], u[6 * mid + 1]);
        let (w0, v0) = (semi_rigid_midspan(p, l, E * IY, r_in), semi_rigid_midspan(p, l, E * IZ, r_out));
        assert!(rel(w, w0) < 1e-9, "in plane r={r_in}: {w} vs {w0}");
        assert!(rel(v, v0) < 1e-9, "out of plane r={r_out}: {v} vs {v0}");
    }
    // the released beam between clamped nodes vibrates as a simply supported one (the element's
    // internal rotations are condensed statically, which costs an O(h²) error at the end elements)
    let mut text = beam(l, NE, "support,a,fixed\nsupport,b,fixed\n", "");
    text = text.replace("group,g,material=steel", "group,g,material=steel,fixity=0");
    let fr = frame(&text);
    let md = fr.modes(4).unwrap();
    let exact = PI / (2.0 * l * l) * (E * IZ / (RHO * A)).sqrt();
    let got = family_freqs(&fr, &md, 1)[0];
    assert!(rel(got, exact) < 1e-4, "pinned-pinned lateral: {got} vs {exact}");
}

#[test]
fn fixity_lines_are_read_written_back_and_refused_by_line_and_field() {
    let head = "vbi-frame,1\nname,v\nmaterial,steel,E=2e11,nu=0.3,rho=7850\nsection,s,ishape,b=0.3,h=0.6,tf=0.02,tw=0.01\n";
    let tail = "node,a,0,0,0\nnode,b,4,0,0\nmember,m,a,b,section=s,group=g\nsupport,a,fixed\n";
    let good =
        format!("{head}group,g,material=steel,fixity_in=0.4,fixity_out=0.9,plane=xy\n{tail}vary,fixity_in,group=g,sigma=0.2,min=0,max=1\n");
    let m = FrameSpec::parse(&good, "f.frame").unwrap();
    assert_eq!((m.groups[0].fixity, m.groups[0].plane_normal), ([0.4, 0.9], 2));
    assert_eq!((m.vary[0].mean, m.vary[0].lo, m.vary[0].hi), (0.4, 0.0, 1.0));
    let back = FrameSpec::parse(&m.to_text(), "back.frame").unwrap();
    assert_eq!(back.groups, m.groups);
    assert_eq!(back.vary[0].what, m.vary[0].what);
    for (group, vary, field) in [
        ("group,g,material=steel,fixity=1.2", "", "fixity_in"),
        ("group,g,material=steel,fixity=0.5,fixity_out=0.2", "", "fixity_out"),
        ("group,g,material=steel,plane=xx", "", "plane"),
        ("group,g,material=steel", "vary,fixity,group=g,sigma=0.2,min=0,max=1.5", "max"),
        ("group,g,material=steel", "vary,fixity_out,group=h,sigma=0.2,min=0,max=1", "group"),
    ] {
        let e = FrameSpec::parse(&format!("{head}{group}\n{tail}{vary}\n"), "f.frame").unwrap_err().to_string();
        let line = if vary.is_empty() { 5 } else { 10 };
        assert!(e.contains(&format!("f.frame:{line}")) && e.contains(&format!("'{field}'")), "{group} {vary}: {e}");
    }
}
