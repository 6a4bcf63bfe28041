//! Modal analysis of a frame model and what is derived from the modes: classification, sensor
//! shapes, the modal bridge model for the co-simulation, and member stress modes.
//!
//! ## Axes and signs
//! Model axes: x along the track, y lateral, z **up**. The co-simulation's vertical convention is
//! **downward positive** (`vbi-fe`), so exported vertical shapes are `−u_z`.
//!
//! ## Classification
//! At every cross-section (nodes grouped by x to 1 mm) the mode's nodal translations are fitted in
//! mass-weighted least squares (node masses from the diagonal of M) by a rigid section motion —
//! lateral v, vertical w and rotation θ about the x axis through the section's centre of mass:
//! u_y = v − θ(z − z_c), u_z = w + θ(y − y_c). The kinetic-energy shares of that motion,
//! Σ m_s v², Σ m_s w² and Σ J_s θ² (m_s the section's mass, J_s its polar moment about the centre),
//! name the mode lateral, vertical or torsional by the largest share; the shares are reported.
//!
//! ## The modal bridge model (2D contract)
//! Stations are the x of the nodes on the two rails (they must match rail to rail); the vertical
//! shape is the mean of the two rails, `φ(x) = −(u_z,left + u_z,right)/2`: exact for the
//! contact force of a vehicle centred on the track, which splits half to each rail. Linear
//! interpolation between stations. Output points: sensors (their own direction and sign) and
//! `midspan` (the track centre at mid-length, vertical downward, as the beams' output point).
//!
//! ## Stress modes
//! The normal stress at a fibre point of a member is linear in the nodal displacements
//! ([`crate::element::normal_stress`]); evaluated on each mass-normalised mode it gives the stress
//! mode σⱼ (Pa per unit modal coordinate), and `σ(t) = Σⱼ σⱼ qⱼ(t)`.
use crate::assemble::{assemble, Mesh, System};
use crate::element;
use crate::error::{FrameError, Result};
use crate::lanczos;
use crate::model::FrameSpec;
use faer::Mat;
pub use vbi_fe::eigen::Modes;

/// Mode type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModeKind {
    /// Dominantly lateral.
    Lateral,
    /// Dominantly vertical.
    Vertical,
    /// Dominantly torsional.
    Torsional,
}

impl std::fmt::Display for ModeKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            ModeKind::Lateral => "lateral",
            ModeKind::Vertical => "vertical",
            ModeKind::Torsional => "torsional",
        })
    }
}

/// Classification of one mode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Classification {
    /// Kind by the largest share.
    pub kind: ModeKind,
    /// Shares (lateral, vertical, torsional), summing to 1.
    pub shares: [f64; 3],
    /// The part of the mode's translational mass-weighted motion that the cross-sections' rigid
    /// motion (lateral, vertical, twist per station) carries: near 1 for a global mode of the
    /// bridge, small for a local one (a stringer twisting, a bar vibrating between its ends).
    pub global: f64,
}

/// A stress recovery point of a check member.
#[derive(Debug, Clone, PartialEq)]
pub struct StressPoint {
    /// `<check>.<station>.<fibre>` (station 0..points−1 from node i, fibre 0..).
    pub name: String,
    /// The check's name.
    pub check: String,
    /// Index of the check in the model.
    pub check_index: usize,
    /// ξ along the member (0 at node i).
    pub xi: f64,
    /// Fibre (local y, local z) in m.
    pub fibre: (f64, f64),
    /// Stress per unit modal coordinate for each mode (Pa).
    pub sigma: Vec<f64>,
}

/// A model with its assembled system.
#[derive(Debug, Clone)]
pub struct Frame {
    /// The description.
    pub model: FrameSpec,
    /// K, M and the mesh.
    pub system: System,
}

impl Frame {
    /// Mesh and assemble.
    pub fn new(model: FrameSpec) -> Result<Self> {
        model.check_budget()?;
        let system = assemble(&model)?;
        Ok(Frame { model, system })
    }

    /// The mesh.
    pub fn mesh(&self) -> &Mesh {
        &self.system.mesh
    }

    fn translational_dofs(&self) -> Vec<usize> {
        let m = self.mesh();
        m.global_of.iter().enumerate().filter(|(_, g)| *g % 6 < 3).map(|(i, _)| i).collect()
    }

    /// The lowest `n` modes by shift-invert Lanczos; a singular structure (a mode below 1 mHz) is
    /// an error naming the node that moves most in it.
    pub fn modes(&self, n: usize) -> Result<Modes> {
        self.modes_with(&lanczos::Options::new(n))
    }

    /// Every mode up to `cutoff_hz` (at least two, at most `max`): Lanczos for a growing number of
    /// modes until the last one found lies above the cut-off, then the set cut there. The first
    /// count is the Sturm count below the cut-off plus one ([`lanczos::count_below`]), so one run
    /// usually suffices; the loop checks it all the same. The modal
    /// set of a stress chain is chosen this way — by the frequencies the loads can excite and the
    /// convergence of the stresses (`vbi_frame::stress::STRESS_CUTOFF_HZ`), not by a count that
    /// may fall inside a cluster of local modes.
    pub fn modes_below(&self, cutoff_hz: f64, max: usize) -> Result<Modes> {
        if !(cutoff_hz.is_finite() && cutoff_hz > 0.0) || max < 2 {
            return Err(FrameError::Invalid {
                field: "cutoff_hz".into(),
                value: cutoff_hz.to_string(),
                reason: "must be a positive frequency, with at least two modes allowed".into(),
            });
        }
        let wc = 2.0 * std::f64::consts::PI * cutoff_hz;
        // a Sturm count of the modes up to the cut-off makes the first guess (one more, so that
        // the last mode found lies above it); without one, 40 and the density ladder below
        let counted = lanczos::count_below(&self.system.k, &self.system.m, wc * wc * (1.0 + 1e-9));
        let mut n = counted.map_or(40, |c| c + 1).min(max).max(2);
        loop {
            let md = self.modes(n)?;
            let above = md.omega.last().is_some_and(|w| *w > wc);
            if above || n == max || md.len() < n {
                let keep = md.omega.iter().filter(|w| **w <= wc).count().max(2).min(md.len());
                return Ok(md.truncate(keep));
            }
            // the next count from the mean modal density so far (n ∝ f), with a 30 % margin for
            // clusters of local modes; at least half as many again
            let w_last = md.omega.last().copied().unwrap_or(wc).max(1e-9);
            let guess = (n as f64 * (wc / w_last) * 1.3).ceil() as usize;
            n = guess.max(n * 3 / 2).min(max);
        }
    }

    /// [`Frame::modes`] with explicit solver options (e.g. a single run, `max_runs = 1`, where only
    /// well-separated global modes matter and speed does, as in a calibration loop).
    pub fn modes_with(&self, opts: &lanczos::Options) -> Result<Modes> {
        let opts = opts.clone();
        let md = lanczos::lowest_modes(&self.system.k, &self.system.m, &opts, &self.translational_dofs())?;
        self.check_singular(&md)?;
        Ok(md)
    }

    /// The lowest `n` modes by a dense solver (for checks on small models): the same shifted
    /// inverse problem as Lanczos, `(K − σM)⁻¹M φ = θ φ`, reduced with the dense Cholesky factor
    /// `K − σM = LLᵀ` to the standard symmetric `L⁻¹ M L⁻ᵀ y = θ y` and solved completely by faer's
    /// dense self-adjoint eigensolver; `λ = σ + 1/θ`, `φ = L⁻ᵀ y` M-normalised. (Reducing with the
    /// Cholesky factor of M instead, as `vbi_fe::eigen` does for beams, loses the lowest modes of a
    /// frame whose stiffness-to-mass ratios span 10¹³: the absolute error ε·λ_max swamps λ₁.)
    pub fn dense_modes(&self, n: usize) -> Result<Modes> {
        let k = crate::assemble::to_dense(&self.system.k);
        let m = crate::assemble::to_dense(&self.system.m);
        let sigma = lanczos::Options::new(n).shift;
        let a = &k - &m * faer::Scale(sigma);
        let la = |e: String| FrameError::LinearAlgebra { what: "dense check".into(), reason: e };
        let llt = a.llt(faer::Side::Lower).map_err(|e| la(format!("Cholesky of K − σM: {e:?}")))?;
        let l = llt.L();
        let mut x = m.clone();
        l.solve_lower_triangular_in_place(x.as_mut());
        let mut b = x.transpose().to_owned();
        l.solve_lower_triangular_in_place(b.as_mut());
        let nn = b.nrows();
        let b = Mat::from_fn(nn, nn, |i, j| 0.5 * (b[(i, j)] + b[(j, i)]));
        let evd = b.self_adjoint_eigen(faer::Side::Lower).map_err(|e| la(format!("{e:?}")))?;
        let s = evd.S();
        let mut y = evd.U().to_owned();
        l.transpose().solve_upper_triangular_in_place(y.as_mut());
        let n = n.min(nn);
        // largest θ = lowest λ; eigenvalues come in non-decreasing order
        let cand = self.translational_dofs();
        let mut omega = Vec::with_capacity(n);
        let mut shapes = Mat::zeros(nn, n);
        for c in 0..n {
            let src = nn - 1 - c;
            let lam = sigma + 1.0 / s[src];
            omega.push(lam.max(0.0).sqrt());
            let v = y.col(src).to_owned();
            let mv = &m * &v;
            let nrm = (0..nn).map(|i| v[i] * mv[i]).sum::<f64>().sqrt();
            let vv: Vec<f64> = (0..nn).map(|i| v[i]).collect();
            let sg = lanczos::sign(&vv, &cand);
            for i in 0..nn {
                shapes[(i, c)] = sg * v[i] / nrm;
            }
        }
        let md = Modes { omega, shapes, steps: 0 };
        self.check_singular(&md)?;
        Ok(md)
    }

    fn check_singular(&self, md: &Modes) -> Result<()> {
        if md.is_empty() {
            return Ok(());
        }
        let f1 = md.omega[0] / (2.0 * std::f64::consts::PI);
        if f1 < 1e-3 {
            let mesh = self.mesh();
            let (mut best, mut at) = (0.0, 0);
            for (i, &g) in mesh.global_of.iter().enumerate() {
                if g % 6 < 3 && md.shapes[(i, 0)].abs() > best {
                    best = md.shapes[(i, 0)].abs();
                    at = g / 6;
                }
            }
            return Err(FrameError::Singular {
                file: self.model.file.clone(),
                reason: format!(
                    "the lowest mode has f = {f1:.2e} Hz (a rigid-body motion); node '{}' moves most in it — add or fix supports",
                    mesh.names[at]
                ),
            });
        }
        Ok(())
    }

    /// Static displacements (global vector, six per mesh node, fixed DOFs zero) under nodal loads
    /// `(node, dof 0..6, value)`; a singular K is an error.
    pub fn static_displacements(&self, loads: &[(usize, usize, f64)]) -> Result<Vec<f64>> {
        use faer::linalg::solvers::Solve;
        let mesh = self.mesh();
        let n = mesh.n_free();
        let mut rhs = Mat::<f64>::zeros(n, 1);
        for &(node, d, v) in loads {
            if let Some(f) = mesh.dof(node, d) {
                rhs[(f, 0)] += v;
            }
        }
        let llt = self
            .system
            .k
            .sp_cholesky(faer::Side::Lower)
            .map_err(|e| FrameError::Singular { file: self.model.file.clone(), reason: format!("K is not positive definite ({e:?})") })?;
        llt.solve_in_place(rhs.as_mut());
        let free: Vec<f64> = (0..n).map(|i| rhs[(i, 0)]).collect();
        if free.iter().any(|v| !v.is_finite()) {
            return Err(FrameError::Singular { file: self.model.file.clone(), reason: "static solution not finite".into() });
        }
        Ok(mesh.expand(&free))
    }

    /// Translation (global direction `dir`) of mesh node `node` in mode `j`.
    pub fn displacement(&self, md: &Modes, j: usize, node: usize, dir: usize) -> f64 {
        self.mesh().dof(node, dir).map_or(0.0, |f| md.shapes[(f, j)])
    }

    /// Translational mass of each mesh node: the mean M diagonal over its free translations.
    fn node_masses(&self) -> Vec<f64> {
        let mesh = self.mesh();
        let (cp, ri, v) = (self.system.m.symbolic().col_ptr(), self.system.m.symbolic().row_idx(), self.system.m.val());
        (0..mesh.coords.len())
            .map(|node| {
                let (mut s, mut c) = (0.0, 0);
                for d in 0..3 {
                    if let Some(f) = mesh.dof(node, d) {
                        s += (cp[f]..cp[f + 1]).filter(|&q| ri[q] == f).map(|q| v[q]).sum::<f64>();
                        c += 1;
                    }
                }
                if c > 0 {
                    s / c as f64
                } else {
                    0.0
                }
            })
            .collect()
    }

    /// Classify each mode (see module docs).
    pub fn classify(&self, md: &Modes) -> Vec<Classification> {
        let mesh = self.mesh();
        let mass = self.node_masses();
        let mut stations: std::collections::BTreeMap<i64, Vec<usize>> = std::collections::BTreeMap::new();
        for (i, c) in mesh.coords.iter().enumerate() {
            stations.entry((c[0] * 1000.0).round() as i64).or_default().push(i);
        }
        (0..md.len())
            .map(|j| {
                let mut e = [0.0f64; 3];
                for nodes in stations.values() {
                    let ms: f64 = nodes.iter().map(|&i| mass[i]).sum();
                    if ms <= 0.0 {
                        continue;
                    }
                    let yc = nodes.iter().map(|&i| mass[i] * mesh.coords[i][1]).sum::<f64>() / ms;
                    let zc = nodes.iter().map(|&i| mass[i] * mesh.coords[i][2]).sum::<f64>() / ms;
                    // mass-weighted normal equations for (v, w, θ)
                    let mut a = [[0.0f64; 3]; 3];
                    let mut b = [0.0f64; 3];
                    for &i in nodes {
                        let (dy, dz) = (mesh.coords[i][1] - yc, mesh.coords[i][2] - zc);
                        let uy = self.displacement(md, j, i, 1);
                        let uz = self.displacement(md, j, i, 2);
                        // rows: uy = v − θ dz ; uz = w + θ dy
                        for (row, val) in [([1.0, 0.0, -dz], uy), ([0.0, 1.0, dy], uz)] {
                            for r in 0..3 {
                                b[r] += mass[i] * row[r] * val;
                                for c in 0..3 {
                                    a[r][c] += mass[i] * row[r] * row[c];
                                }
                            }
                        }
                    }
                    let jp: f64 =
                        nodes.iter().map(|&i| mass[i] * ((mesh.coords[i][1] - yc).powi(2) + (mesh.coords[i][2] - zc).powi(2))).sum();
                    let sol = solve3(a, b).unwrap_or([b[0] / ms, b[1] / ms, 0.0]);
                    e[0] += ms * sol[0] * sol[0];
                    e[1] += ms * sol[1] * sol[1];
                    e[2] += jp * sol[2] * sol[2];
                }
                let t = (e[0] + e[1] + e[2]).max(1e-300);
                let shares = [e[0] / t, e[1] / t, e[2] / t];
                let k = (0..3).max_by(|&a, &b| shares[a].total_cmp(&shares[b])).unwrap_or(0);
                let kind = [ModeKind::Lateral, ModeKind::Vertical, ModeKind::Torsional][k];
                // the whole translational motion Σ mᵢ|uᵢ|² (lateral and vertical) of the mode
                let all: f64 = (0..mesh.coords.len())
                    .map(|i| mass[i] * (self.displacement(md, j, i, 1).powi(2) + self.displacement(md, j, i, 2).powi(2)))
                    .sum();
                Classification { kind, shares, global: (t / all.max(1e-300)).min(1.0) }
            })
            .collect()
    }

    /// Sensor rows: `out[sensor][mode]` (signed, as the sensor reads).
    pub fn sensor_shapes(&self, md: &Modes) -> Vec<Vec<f64>> {
        self.model.sensors.iter().map(|s| (0..md.len()).map(|j| s.sign * self.displacement(md, j, s.node, s.dir)).collect()).collect()
    }

    /// The two rails' nodes, checked for the track model: exactly two rail lines, at least two
    /// nodes each, at the same x on both, strictly increasing (no two nodes at one x).
    pub fn checked_rails(&self) -> Result<Vec<Vec<(f64, usize)>>> {
        let file = &self.model.file;
        let mesh = self.mesh();
        let rails: Vec<Vec<(f64, usize)>> = self
            .model
            .rails
            .iter()
            .map(|r| {
                let mut v: Vec<(f64, usize)> = mesh
                    .coords
                    .iter()
                    .enumerate()
                    .filter(|(_, c)| (c[1] - r.y).abs() < 1e-6 && (c[2] - r.z).abs() < 1e-6)
                    .map(|(i, c)| (c[0], i))
                    .collect();
                v.sort_by(|a, b| a.0.total_cmp(&b.0));
                v
            })
            .collect();
        if rails.len() != 2 {
            return Err(FrameError::Invalid {
                field: "rail".into(),
                value: rails.len().to_string(),
                reason: format!("{file}: the track model needs exactly two rail lines"),
            });
        }
        for (r, nodes) in rails.iter().enumerate() {
            if let Some(w) = nodes.windows(2).find(|w| w[1].0 - w[0].0 < 1e-9) {
                return Err(FrameError::Node {
                    file: file.clone(),
                    node: mesh.names[w[1].1].clone(),
                    reason: format!(
                        "a second node of rail '{}' at x = {} (node '{}')",
                        self.model.rails[r].name, w[1].0, mesh.names[w[0].1]
                    ),
                });
            }
        }
        if rails[0].len() < 2 || rails[0].len() != rails[1].len() || rails[0].iter().zip(&rails[1]).any(|(a, b)| (a.0 - b.0).abs() > 1e-6) {
            return Err(FrameError::Invalid {
                field: "rail".into(),
                value: format!("{} / {} nodes", rails[0].len(), rails[1].len()),
                reason: format!("{file}: the two rails need nodes at the same x (at least two)"),
            });
        }
        Ok(rails)
    }

    /// The track model of the 2D contract from checked rails: stations (m from the first rail
    /// node) and `phi[station][mode]`, the mean of the two rails' vertical displacement, downward.
    pub fn track_shapes(&self, md: &Modes, rails: &[Vec<(f64, usize)>]) -> (Vec<f64>, Vec<Vec<f64>>) {
        let x0 = rails[0][0].0;
        let stations = rails[0].iter().map(|(x, _)| x - x0).collect();
        let phi = rails[0]
            .iter()
            .zip(&rails[1])
            .map(|(l, r)| (0..md.len()).map(|j| -0.5 * (self.displacement(md, j, l.1, 2) + self.displacement(md, j, r.1, 2))).collect())
            .collect();
        (stations, phi)
    }

    /// The stress points of every check member with their stress modes (see module docs).
    pub fn stress_points(&self, md: &Modes) -> Vec<StressPoint> {
        let mut out = self.check_points();
        let mesh = self.mesh();
        let mut u = vec![0.0; mesh.coords.len() * 6];
        for j in 0..md.len() {
            for (g, slot) in u.iter_mut().enumerate() {
                *slot = mesh.free_of[g].map_or(0.0, |f| md.shapes[(f, j)]);
            }
            for p in out.iter_mut() {
                let s = self.stress_at(p, &u);
                p.sigma.push(s);
            }
        }
        out
    }

    /// The stress points of every check member, without stress modes (empty `sigma`): for static
    /// stresses ([`Frame::stress_at`]).
    pub fn check_points(&self) -> Vec<StressPoint> {
        let mut out = Vec::new();
        for (ci, ch) in self.model.checks.iter().enumerate() {
            let mb = &self.model.members[ch.member];
            let sec = &self.model.sections[mb.section];
            let nf = sec.fibres.len().max(1);
            for st in 0..ch.points {
                let xi = st as f64 / (ch.points - 1) as f64;
                for fi in 0..nf {
                    let fibre = sec.fibres.get(fi).copied().unwrap_or((0.0, 0.0));
                    out.push(StressPoint {
                        name: format!("{}.{st}.{fi}", ch.name),
                        check: ch.name.clone(),
                        check_index: ci,
                        xi,
                        fibre,
                        sigma: Vec::new(),
                    });
                }
            }
        }
        out
    }

    /// Normal stress (Pa) at a stress point for a global displacement vector (six per mesh node).
    pub fn stress_at(&self, p: &StressPoint, u: &[f64]) -> f64 {
        self.member_stress(self.model.checks[p.check_index].member, p.xi, p.fibre, u)
    }

    /// Normal stress (Pa) in member `member` (index into the model's members) at the fraction
    /// `xi` of its length from its first node, at the section fibre `(y, z)` (m, the section's
    /// axes), for a global displacement vector (six per mesh node).
    pub fn member_stress(&self, member: usize, xi: f64, fibre: (f64, f64), u: &[f64]) -> f64 {
        let mesh = self.mesh();
        let mb = &self.model.members[member];
        let sec = &self.model.sections[mb.section];
        let ne = mb.divide;
        let xi = xi.clamp(0.0, 1.0);
        let ei = ((xi * ne as f64).floor() as usize).min(ne - 1);
        let xe = xi * ne as f64 - ei as f64;
        let el = &mesh.elements[mesh.member_elements[member][ei]];
        let mut d = [0.0; 12];
        d[..6].copy_from_slice(&u[6 * el.nodes[0]..6 * el.nodes[0] + 6]);
        d[6..].copy_from_slice(&u[6 * el.nodes[1]..6 * el.nodes[1] + 6]);
        let dl = element::to_local(&d, &el.rot);
        let kl = el.local_stiffness();
        let mut f = [0.0; 12];
        for r in 0..12 {
            f[r] = (0..12).map(|c| kl[r][c] * dl[c]).sum();
        }
        element::normal_stress(&f, sec, xe, fibre.0, fibre.1)
    }

    /// The modal bridge model of the 2D contract (see module docs), with the given damping ratios
    /// (one per mode) and optional frequency override (e.g. measured frequencies, Hz).
    pub fn modal_model(&self, md: &Modes, zeta: &[f64], freq_hz: Option<&[f64]>) -> Result<vbi_fe::modal::ModalModel> {
        let rails = self.checked_rails()?;
        let n = md.len();
        if zeta.len() != n || freq_hz.is_some_and(|f| f.len() != n) {
            return Err(FrameError::Invalid {
                field: "damping".into(),
                value: zeta.len().to_string(),
                reason: format!("one ratio (and frequency) per mode ({n})"),
            });
        }
        let (stations, phi) = self.track_shapes(md, &rails);
        let omega = match freq_hz {
            Some(f) => f.iter().map(|f| 2.0 * std::f64::consts::PI * f).collect(),
            None => md.omega.clone(),
        };
        let mut points: Vec<vbi_fe::modal::OutputPoint> = self
            .model
            .sensors
            .iter()
            .zip(self.sensor_shapes(md))
            .map(|(s, phi)| vbi_fe::modal::OutputPoint { name: s.name.clone(), phi })
            .collect();
        // `midspan`: the track centre at mid-length, vertical (downward), as the beams' point
        let mid = 0.5 * (stations[0] + stations[stations.len() - 1]);
        let i = stations.partition_point(|s| *s <= mid).clamp(1, stations.len() - 1) - 1;
        let t = (mid - stations[i]) / (stations[i + 1] - stations[i]);
        points.push(vbi_fe::modal::OutputPoint {
            name: "midspan".into(),
            phi: (0..n).map(|j| phi[i][j] * (1.0 - t) + phi[i + 1][j] * t).collect(),
        });
        let mm = vbi_fe::modal::ModalModel {
            name: self.model.name.clone(),
            omega,
            zeta: zeta.to_vec(),
            stations,
            phi,
            slope: None,
            points,
            lateral: None,
        };
        mm.validate(&self.model.file)?;
        Ok(mm)
    }

    /// The lateral and roll track shapes at the rail node pairs (see `vbi_fe::modal`): lateral =
    /// the mean of the two rails' lateral displacement, positive to the right looking in +x
    /// (the vehicles' y; the frame's y points left: ψ = −mean δy), roll = the cross-section's
    /// rotation about +x from the rails' vertical displacements, χ = (δz_a − δz_b)/(y_a − y_b)
    /// (the same axis in the frame's x-y-z-up axes and the vehicles' x-y-right-z-down ones).
    pub fn lateral_shapes(&self, md: &Modes, rails: &[Vec<(f64, usize)>]) -> vbi_fe::modal::Lateral {
        let mesh = self.mesh();
        let (mut y, mut roll) = (Vec::new(), Vec::new());
        for (a, b) in rails[0].iter().zip(&rails[1]) {
            let dy = mesh.coords[a.1][1] - mesh.coords[b.1][1];
            y.push((0..md.len()).map(|j| -0.5 * (self.displacement(md, j, a.1, 1) + self.displacement(md, j, b.1, 1))).collect());
            roll.push((0..md.len()).map(|j| (self.displacement(md, j, a.1, 2) - self.displacement(md, j, b.1, 2)) / dy).collect());
        }
        vbi_fe::modal::Lateral { y, roll }
    }

    /// [`Self::modal_model`] with the lateral and roll rows of a 3D track ([`Self::lateral_shapes`])
    /// and two more output points at mid-length: `midspan_y` (lateral displacement of the track
    /// centre, positive to the right) and `midspan_roll` (roll, rad).
    pub fn modal_model_3d(&self, md: &Modes, zeta: &[f64], freq_hz: Option<&[f64]>) -> Result<vbi_fe::modal::ModalModel> {
        let mut mm = self.modal_model(md, zeta, freq_hz)?;
        let rails = self.checked_rails()?;
        let lat = self.lateral_shapes(md, &rails);
        let (a, b) = mm.track_range();
        mm.lateral = Some(lat);
        let n = mm.n_modes();
        let mut all = vec![0.0; vbi_fe::modal::COMPONENTS_3D * n];
        mm.shapes_at_near(0.5 * (a + b), &mut 0, &mut all);
        for (c, name) in [(1, "midspan_y"), (2, "midspan_roll")] {
            mm.points.push(vbi_fe::modal::OutputPoint { name: name.into(), phi: all[c * n..(c + 1) * n].to_vec() });
        }
        mm.validate(&self.model.file)?;
        Ok(mm)
    }
}

fn solve3(a: [[f64; 3]; 3], b: [f64; 3]) -> Option<[f64; 3]> {
    let det = |m: [[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(a);
    let scale = a.iter().flatten().fold(0.0f64, |s, v| s.max(v.abs())).powi(3);
    if d.abs() <= 1e-12 * scale {
        return None;
    }
    let mut x = [0.0; 3];
    for (c, xc) in x.iter_mut().enumerate() {
        let mut m = a;
        for r in 0..3 {
            m[r][c] = b[r];
        }
        *xc = det(m) / d;
    }
    Some(x)
}

pub use vbi_fe::eigen::mac;
