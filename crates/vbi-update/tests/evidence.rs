//! The evidence reader (every row kind; bad rows named by file, line and field) and the
//! reconstruction's identifiability on a case where one parameter is known to be unobservable.
use std::path::PathBuf;
use vbi_update::evidence::{Assumptions, At, Evidence, Kind, Quantity};
use vbi_update::reconstruct::{self, Options};

fn parse(text: &str) -> Result<Evidence, vbi_update::UpdateError> {
    Evidence::parse(text, "e.evidence", |f| Ok((vbi_update::measured::pontelagoscuro(), PathBuf::from(f))))
}

#[test]
fn every_row_kind_is_read_with_its_unit_kind_and_assumptions() {
    let e = parse(
        "vbi-evidence,1\nname,test\n\
         modes,m.csv,kind=measurement,source=a test\n\
         frequency,torsional:1,5.766,sigma=0.1,kind=model,assumptions=steel-only+hinged,source=table\n\
         static,x_load=10,load=1e5,x=12,deflection=1.6e-3,at=chords,sigma=5e-5,kind=measurement,source=load test\n\
         mass,225.2,unit=t,sigma=4.5,kind=model,source=reactions\n",
    )
    .unwrap();
    assert_eq!(e.name, "test");
    assert_eq!(e.modes.as_ref().unwrap().kind, Kind::Measurement);
    assert_eq!(e.items.len(), 3);
    let f = &e.items[0];
    assert!(matches!(f.quantity, Quantity::Frequency { n: 1, hz, .. } if hz == 5.766));
    assert_eq!(f.assumptions, Assumptions { steel_only: true, hinged: true, roller: false });
    assert_eq!((f.kind, f.line), (Kind::Model, 4));
    assert!(matches!(e.items[1].quantity, Quantity::Static { at: At::Chords, x: 12.0, .. }));
    assert_eq!(e.items[1].assumptions, Assumptions::default());
    let r =
        parse("vbi-evidence,1\nstatic,x_load=1,load=1e5,x=1,deflection=1e-3,sigma=1e-5,kind=model,assumptions=roller,source=x\n").unwrap();
    assert_eq!(r.items[0].assumptions, Assumptions { roller: true, ..Assumptions::default() });
    assert_eq!(r.items[0].assumptions.label(), "hinge at the first end, roller at the far end");
    // masses in t and as a weight in kN (g = 9.81, the seed's)
    assert!(matches!(e.items[2].quantity, Quantity::Mass { kg } if (kg - 225_200.0).abs() < 1e-6));
    assert!((e.items[2].sigma - 4500.0).abs() < 1e-9);
    let w = parse("vbi-evidence,1\nmass,2208.96,unit=kN,sigma=44,kind=model,source=x\n").unwrap();
    assert!(matches!(w.items[0].quantity, Quantity::Mass { kg } if (kg - 2208.96e3 / 9.81).abs() < 1e-6));
    // the shipped set
    let p = vbi_update::evidence::pontelagoscuro();
    assert_eq!(p.items.len(), 6);
    assert!(p.items.iter().all(|i| i.kind == Kind::Model) && p.modes.unwrap().kind == Kind::Measurement);
}

#[test]
fn bad_rows_are_named_by_file_line_and_field() {
    let cases = [
        ("vbi-evidence,2\n", 1, "header"),
        ("vbi-evidence,1\nmass,225,sigma=4,kind=model,source=x\n", 2, "unit"),
        ("vbi-evidence,1\nmass,225,unit=lb,sigma=4,kind=model,source=x\n", 2, "unit"),
        ("vbi-evidence,1\nmass,225,unit=t,kind=model,source=x\n", 2, "sigma"),
        ("vbi-evidence,1\nmass,225,unit=t,sigma=4,source=x\n", 2, "kind"),
        ("vbi-evidence,1\nmass,225,unit=t,sigma=4,kind=guess,source=x\n", 2, "kind"),
        ("vbi-evidence,1\nmass,225,unit=t,sigma=4,kind=model\n", 2, "source"),
        ("vbi-evidence,1\nmass,225,unit=t,sigma=-4,kind=model,source=x\n", 2, "sigma"),
        ("vbi-evidence,1\nfrequency,sideways:1,3,sigma=0.1,kind=model,source=x\n", 2, "mode"),
        ("vbi-evidence,1\nfrequency,lateral:0,3,sigma=0.1,kind=model,source=x\n", 2, "mode"),
        ("vbi-evidence,1\nfrequency,lateral:1,abc,sigma=0.1,kind=model,source=x\n", 2, "frequency"),
        ("vbi-evidence,1\nfrequency,lateral:1,3,sigma=0.1,kind=model,assumptions=cold,source=x\n", 2, "assumptions"),
        ("vbi-evidence,1\nfrequency,lateral:1,3,sigma=0.1,kind=model,assumptions=hinged+roller,source=x\n", 2, "assumptions"),
        ("vbi-evidence,1\nfrequency,lateral:1,3,sigma=0.1,kind=model,colour=red,source=x\n", 2, "colour"),
        ("vbi-evidence,1\nstatic,x_load=1,load=1e5,x=1,deflection=1e-3,at=deck,sigma=1e-5,kind=model,source=x\n", 2, "at"),
        ("vbi-evidence,1\nstatic,x_load=1,x=1,deflection=1e-3,sigma=1e-5,kind=model,source=x\n", 2, "load"),
        ("vbi-evidence,1\nwind,3\n", 2, "kind"),
        (
            "vbi-evidence,1\nfrequency,lateral:1,3,sigma=0.1,kind=model,source=x\n# a second claim of the same mode\nfrequency,lateral:1,3.2,sigma=0.1,kind=model,source=y\n",
            4,
            "frequency",
        ),
        ("vbi-evidence,1\nmass,225,unit=t,sigma=4,kind=model,source=x\nmass,220,unit=t,sigma=4,kind=model,source=y\n", 3, "mass"),
        ("vbi-evidence,1\nname,nothing\n", 0, "items"),
    ];
    for (text, line, field) in cases {
        let e = parse(text).unwrap_err().to_string();
        let at = if line == 0 { "e.evidence: ".to_string() } else { format!("e.evidence:{line}") };
        assert!(e.contains(&at) && e.contains(&format!("'{field}'")), "{text:?}: {e}");
    }
    // a duplicate names the first line too
    let e =
        parse("vbi-evidence,1\nmass,225,unit=t,sigma=4,kind=model,source=x\nmass,220,unit=t,sigma=4,kind=model,source=y\n").unwrap_err();
    assert!(e.to_string().contains("line 2"), "{e}");
    // a static test off the structure
    let e = parse("vbi-evidence,1\nstatic,x_load=70,load=1e5,x=29.7,deflection=1e-3,sigma=1e-5,kind=model,source=x\n").unwrap();
    let err = e.check_span(0.0, 59.4).unwrap_err().to_string();
    assert!(err.contains("e.evidence:2") && err.contains("x_load") && err.contains("off the structure"), "{err}");
}

/// Two girders under the rails, 12 m, tied by end cross-beams; the cross-beams' section is
/// varied too, but nothing in the evidence (a static deflection at midspan, a mass) sees it.
const GIRDERS: &str = "vbi-frame,1\nname,two girders\nmaterial,steel,E=2e11,nu=0.3,rho=7850\n\
    section,g,ishape,b=0.30,h=0.80,tf=0.020,tw=0.012\nsection,x,ishape,b=0.20,h=0.40,tf=0.012,tw=0.008\n\
    group,main,material=steel\ngroup,cross,material=steel,density=1\n\
    node,l0,0,0.75,0\nnode,l1,12,0.75,0\nnode,r0,0,-0.75,0\nnode,r1,12,-0.75,0\n\
    member,Gl,l0,l1,section=g,group=main,divide=8\nmember,Gr,r0,r1,section=g,group=main,divide=8\n\
    member,X0,l0,r0,section=x,group=cross\nmember,X1,l1,r1,section=x,group=cross\n\
    support,l0,dofs=ux;uy;uz;rx\nsupport,r0,dofs=ux;uy;uz;rx\nsupport,l1,dofs=uy;uz;rx\nsupport,r1,dofs=uy;uz;rx\n\
    rail,left,y=0.75,z=0\nrail,right,y=-0.75,z=0\n\
    vary,thickness,section=g,sigma=0.5,range=4\nvary,thickness,section=x,sigma=0.5,range=4\n";

#[test]
fn a_roller_frees_the_far_ends_supports_along_the_span_and_drops_their_springs_there() {
    let text = format!("{GIRDERS}spring,l1,dof=ux,k=1e7\nspring,l1,dof=uy,k=1e8\nspring,l0,dof=ux,k=1e9\n");
    let base = vbi_frame::FrameSpec::parse(&text, "girders.frame").unwrap();
    let m = reconstruct::variant(&base, Assumptions { roller: true, ..Assumptions::default() });
    for s in &m.supports {
        let far = base.nodes[s.node].x[0] > 6.0;
        assert_eq!(&s.fixed[..3], &[!far, true, true], "{}", base.nodes[s.node].name);
        // the rotations as the file says
        assert_eq!(s.fixed[3..], base.supports.iter().find(|b| b.node == s.node).unwrap().fixed[3..]);
    }
    // the far end's spring along the span goes; the others stay (on fixed freedoms they carry nothing)
    let kept: Vec<(String, usize)> = m.springs.iter().map(|s| (base.nodes[s.node].name.clone(), s.dof)).collect();
    assert_eq!(kept, [("l1".to_string(), 1), ("l0".to_string(), 0)]);
    // its deflection under a midspan load: the girders' axes are at the bearings, so freeing the
    // far end along the span changes nothing in bending (no arch action) — the same as hinged
    let w = |a: Assumptions| {
        let fr = vbi_frame::Frame::new(reconstruct::variant(&base, a)).unwrap();
        reconstruct::static_deflection(&fr, 6.0, 1e5, 6.0, At::Track).unwrap()
    };
    let (r, h) = (w(Assumptions { roller: true, ..Assumptions::default() }), w(Assumptions { hinged: true, ..Assumptions::default() }));
    assert!((r / h - 1.0).abs() < 1e-9, "roller {r} hinged {h}");
    // a truss on bearings below its axis: the two hinges tie the lower chord. Compliance under a
    // load (w = Fᵀ K⁻¹ F) can only rise as constraints are freed, and the constraint sets nest:
    // two hinges ⊃ the roller ⊃ the file's own (a roller too, with one girder's bearings free
    // across, which the floor beams' bending spreads a little)
    let pratt = vbi_frame::FrameSpec::parse(include_str!("data/pratt-30m.frame"), "pratt-30m.frame").unwrap();
    let w =
        |m: vbi_frame::FrameSpec| reconstruct::static_deflection(&vbi_frame::Frame::new(m).unwrap(), 15.0, 1e5, 15.0, At::Track).unwrap();
    let own = w(pratt.clone());
    let r = w(reconstruct::variant(&pratt, Assumptions { roller: true, ..Assumptions::default() }));
    let h = w(reconstruct::variant(&pratt, Assumptions { hinged: true, ..Assumptions::default() }));
    // (+12 % here: the tie is no rounding effect)
    assert!(h < r && r <= own && r > 1.05 * h, "own {own} roller {r} hinged {h}");
}

#[test]
fn a_parameter_nothing_sees_is_reported_as_not_fixed_and_the_truth_is_recovered() {
    let base = vbi_frame::FrameSpec::parse(GIRDERS, "girders.frame").unwrap();
    let params = reconstruct::params_of(&base).unwrap();
    // the truth: girders 1.3× thicker; the evidence made from it with 1 % uncertainty
    let truth = reconstruct::apply(&base, &params, &[1.3f64.ln(), 0.0]);
    let fr = vbi_frame::Frame::new(truth.clone()).unwrap();
    let w = reconstruct::static_deflection(&fr, 6.0, 1e5, 6.0, At::Track).unwrap();
    let text = format!(
        "vbi-evidence,1\nstatic,x_load=6,load=1e5,x=6,deflection={w},sigma={},kind=measurement,source=synthetic\nmass,{},unit=kg,sigma={},kind=measurement,source=synthetic\n",
        0.01 * w,
        truth.total_mass(),
        0.01 * truth.total_mass()
    );
    let ev = parse(&text).unwrap();
    let rec = reconstruct::reconstruct(&base, &params, &ev, &Options::default()).unwrap();
    assert!(matches!(rec.convergence, reconstruct::Convergence::Converged { .. }), "{:?}", rec.convergence);
    // the girders are found (the prior pulls by less than the evidence's 1 %)...
    let found = rec.x[0].exp();
    assert!((found - 1.3).abs() < 0.02, "{found}");
    assert!(rec.identifiability.params[0].ratio < 0.1, "{:?}", rec.identifiability.params[0]);
    // ...and the cross-beams, which carry nothing and weigh nothing (density 1), stay the prior's
    let x = &rec.identifiability.params[1];
    assert!(x.ratio > 0.99 && x.verdict.starts_with("not fixed"), "{x:?}");
    assert!(rec.x[1].abs() < 1e-6, "{}", rec.x[1]);
    assert_eq!(rec.identifiability.determined.len(), 1);
}

/// Evidence from a truth: static deflections at the quarter points and midspan, and the mass (1 %).
fn synthetic(truth: &vbi_frame::FrameSpec) -> Evidence {
    let fr = vbi_frame::Frame::new(truth.clone()).unwrap();
    let mut text = String::from("vbi-evidence,1\n");
    for x in [3.0, 6.0, 9.0] {
        let w = reconstruct::static_deflection(&fr, x, 1e5, x, At::Track).unwrap();
        text += &format!("static,x_load={x},load=1e5,x={x},deflection={w},sigma={},kind=measurement,source=synthetic\n", 0.01 * w);
    }
    text += &format!("mass,{},unit=kg,sigma={},kind=measurement,source=synthetic\n", truth.total_mass(), 0.01 * truth.total_mass());
    parse(&text).unwrap()
}

#[test]
fn the_staged_loop_adds_an_effect_only_where_the_evidence_needs_it() {
    let text = format!("{GIRDERS}vary,spring,node=l1+r1,dof=uz,mean=8,sigma=1,min=5,max=11,effect=soft-bearing\n");
    let base = vbi_frame::FrameSpec::parse(&text, "girders.frame").unwrap();
    let params = reconstruct::params_of(&base).unwrap();
    assert_eq!(params[2].effect.as_deref(), Some("soft-bearing"));
    // truth A: girders 1.3× thicker, bearings rigid — nothing to add
    let truth_a = reconstruct::apply(&base, &params[..2], &[1.3f64.ln(), 0.0]);
    let st = reconstruct::reconstruct_staged(&base, &params, &synthetic(&truth_a), &Options::default()).unwrap();
    assert_eq!(st.not_added, vec!["soft-bearing".to_string()], "{:?}", st.stages);
    assert!((st.result.x[0].exp() - 1.3).abs() < 0.02 && st.result.params.len() == 2);
    // truth B: and the far bearings on springs of 10^7 N/m — the base cannot bend that way
    let truth_b = reconstruct::apply(&base, &params, &[1.3f64.ln(), 0.0, 7.0]);
    let st = reconstruct::reconstruct_staged(&base, &params, &synthetic(&truth_b), &Options::default()).unwrap();
    assert_eq!(st.stages[1].added.as_deref(), Some("soft-bearing"), "{:?}", st.stages);
    let k = st.result.x[2];
    assert!((k - 7.0).abs() < 0.05 && (st.result.x[0].exp() - 1.3).abs() < 0.02, "log10 k {k}, thickness {}", st.result.x[0].exp());
}

#[test]
fn a_fit_out_of_iterations_is_reported_as_not_converged() {
    // the girders' truth 1.3× thicker, from the prior's 1×: one iteration does not converge (the
    // default budget does, below), and the result says so instead of presenting where it stopped
    // as a calibration
    let base = vbi_frame::FrameSpec::parse(GIRDERS, "girders.frame").unwrap();
    let params = reconstruct::params_of(&base).unwrap();
    let truth = reconstruct::apply(&base, &params, &[1.3f64.ln(), 0.0]);
    let opt = Options { max_iterations: 1, ..Options::default() };
    let rec = reconstruct::reconstruct(&base, &params, &synthetic(&truth), &opt).unwrap();
    assert!(matches!(rec.convergence, reconstruct::Convergence::MaxIterations { .. }), "{:?}", rec.convergence);
    let md = reconstruct::markdown(&rec, &synthetic(&truth), "girders", 0.0, None);
    assert!(md.contains("**not converged**"), "{md}");
    // with its budget the same fit converges, and says so
    let rec = reconstruct::reconstruct(&base, &params, &synthetic(&truth), &Options::default()).unwrap();
    assert!(matches!(rec.convergence, reconstruct::Convergence::Converged { .. }), "{:?}", rec.convergence);
    assert!(reconstruct::markdown(&rec, &synthetic(&truth), "girders", 0.0, None).contains("converged in"));
}

#[test]
fn an_items_tension_is_the_exact_cost_of_meeting_it_on_a_linear_problem() {
    use vbi_update::tension::{self, Linearised};
    // two measurements of one parameter z (σ 1) at 3 and −1 and its prior N(0, 1): the optimum is
    // z = 2/3; bringing the first within 1 σ (z = 2) costs the second 9 − 25/9 = 56/9 and the
    // prior 4 − 4/9 = 32/9, and gains the first 49/9 − 1 = 40/9; its leverage is 1/3
    let j = faer::Mat::<f64>::from_fn(3, 1, |_, _| 1.0);
    let z = 2.0 / 3.0;
    let r = [z - 3.0, z + 1.0, z];
    let groups = ["a", "b", "prior"].map(String::from);
    let params = ["z".to_string()];
    let lin = Linearised { j: &j, r: &r, groups: &groups, params: &params, room: &[(-10.0, 10.0)] };
    let t = tension::tension(&lin, 0, -1.0).unwrap().unwrap();
    let near = |a: f64, b: f64| (a - b).abs() < 1e-12;
    assert!(near(t.cost, 88.0 / 9.0) && near(t.gain, 40.0 / 9.0) && near(t.leverage, 1.0 / 3.0), "{t:?}");
    assert_eq!(t.gives.iter().map(|g| g.0.as_str()).collect::<Vec<_>>(), ["b", "prior"]);
    assert!(near(t.gives[0].1, 56.0 / 9.0) && near(t.moves[0].1, 4.0 / 3.0), "{t:?}");
    // held at its upper bound, z cannot rise: nothing brings the first item closer (an infinite
    // cost in the list), while the second, which needs z lower, still can be
    let held = Linearised { room: &[(-10.0, 0.0)], ..lin };
    assert!(tension::tension(&held, 0, -1.0).unwrap().is_none());
    let all = tension::tensions(&held, &[0, 1]).unwrap();
    assert_eq!(all.len(), 2);
    assert!(all[0].cost.is_infinite() && all[0].item == "a" && all[1].item == "b" && all[1].cost.is_finite(), "{all:?}");
    // an item within its uncertainty has no tension; a row that is not there is an error, not a panic
    assert!(tension::tensions(&lin, &[2]).unwrap().is_empty());
    assert!(tension::tension(&lin, 3, 1.0).unwrap_err().to_string().contains("row 3 of 3"));
    assert!(tension::tensions(&lin, &[7]).is_err());
}

#[test]
fn an_items_tension_on_a_frame_agrees_with_the_nonlinear_cost_of_meeting_it() {
    // girders whose deflection says 1.3× thicker and whose mass says 1.25× (σ 1 % each): the fit
    // lies between, each item about 2 σ off; bringing the deflection within 1 σ costs the mass and
    // the prior what the linearised tension says
    let base = vbi_frame::FrameSpec::parse(GIRDERS, "girders.frame").unwrap();
    let params = reconstruct::params_of(&base).unwrap();
    let stiff = reconstruct::apply(&base, &params, &[1.3f64.ln(), 0.0]);
    let heavy = reconstruct::apply(&base, &params, &[1.25f64.ln(), 0.0]);
    let w = reconstruct::static_deflection(&vbi_frame::Frame::new(stiff).unwrap(), 6.0, 1e5, 6.0, At::Track).unwrap();
    let m = heavy.total_mass();
    let text = format!(
        "vbi-evidence,1\nstatic,x_load=6,load=1e5,x=6,deflection={w},sigma={},kind=measurement,source=synthetic\nmass,{m},unit=kg,sigma={},kind=measurement,source=synthetic\n",
        0.01 * w,
        0.01 * m
    );
    let ev = parse(&text).unwrap();
    let opt = Options::default();
    let rec = reconstruct::reconstruct(&base, &params, &ev, &opt).unwrap();
    assert!(matches!(rec.convergence, reconstruct::Convergence::Converged { .. }), "{:?}", rec.convergence);
    let t = rec.tensions.iter().find(|t| t.item.starts_with("deflection")).unwrap_or_else(|| panic!("{:?}", rec.tensions));
    // the nonlinear cost: the girders' thickness where the deflection's residual is the goal (one
    // parameter sees it: bisection), the cross-beams where the fit left them
    let whitened = |x0: f64| {
        let x = [x0, rec.x[1]];
        let p = reconstruct::predict(&base, &params, &x, &ev, &opt).unwrap();
        let z: Vec<f64> = params.iter().zip(&x).map(|(p, x)| (x - p.mean) / p.sigma).collect();
        (reconstruct::evidence_residuals(&p, &ev), z)
    };
    let f = |x0: f64| whitened(x0).0[0] - t.goal;
    let (mut a, mut b) = (rec.x[0], [rec.x[0] - 0.1, rec.x[0] + 0.1].into_iter().find(|&b| f(b) * f(rec.x[0]) < 0.0).unwrap());
    for _ in 0..60 {
        let mid = 0.5 * (a + b);
        if f(mid) * f(a) > 0.0 {
            a = mid;
        } else {
            b = mid;
        }
    }
    let (lo, hi) = (a, b);
    let rest = |(r, z): (Vec<f64>, Vec<f64>)| r[1] * r[1] + z.iter().map(|v| v * v).sum::<f64>();
    let nonlinear = rest(whitened(0.5 * (lo + hi))) - rest(whitened(rec.x[0]));
    assert!((whitened(0.5 * (lo + hi)).0[0] - t.goal).abs() < 1e-6);
    // the deflection goes as 1/thickness, the mass as thickness: over the step (≈ 1 % of thickness)
    // the residuals' linearisation errs by about half the step's relative size, 0.5 %, and their
    // squares by twice that: 2 % of the cost covers it
    assert!((t.cost / nonlinear - 1.0).abs() < 0.02, "linearised {} nonlinear {nonlinear} ({t:?})", t.cost);
    assert!(t.residual.abs() > 1.5 && t.cost > t.gain * 0.5, "{t:?}");
}
