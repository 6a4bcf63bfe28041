//! Time-domain solvers: moving loads and the monolithic coupled reference (seed eq. 4.20).
//!
//! Both work on a [`Bridge`]: either the FE model in real coordinates ([`FeBridge`]) or the modal
//! model ([`ModalBridge`], `M = I`, `C = diag 2νΩ`, `K = diag Ω²`). For a unit force at x the bridge
//! gets the load vector `y(x)` (Hermite nodal loads, or the mode shapes φ(x)), and by reciprocity
//! the rail deflection there is `yᵀ V_b`.
//!
//! ## Monolithic system
//! With the vehicle formulation of [`crate::vehicle`] and `yᵢ = y(xᵢ(t))`,
//! ```text
//!  ⎡M_b + Σ m_w yᵢyᵢᵀ   0 ⎤ ⎡V̈_b⎤   ⎡C_b + Σₛ cₛ yᵢyᵢᵀ   −Σₛ cₛ yᵢgₛᵀ⎤ ⎡V̇_b⎤   ⎡K_b + …   −Σₛ kₛ yᵢgₛᵀ⎤ ⎡V_b⎤   ⎡Σ yᵢQᵢ⎤
//!  ⎣0                 M_v ⎦ ⎣ ü ⎦ + ⎣−Σₛ cₛ gₛyᵢᵀ          C_v       ⎦ ⎣ u̇ ⎦ + ⎣−Σₛ kₛ gₛyᵢᵀ    K_v     ⎦ ⎣ u ⎦ = ⎣  0   ⎦
//! ```
//! — symmetric, time-varying. It is integrated with Newmark in acceleration form (see
//! [`crate::newmark`]), the matrices evaluated at the end of each step, and solved by Cholesky
//! every step. The converged partitioned (co-simulation) scheme with end-of-step coupling solves
//! exactly these equations, which makes this the yardstick for the master.
//!
//! Axle i is at `xᵢ(t) = x₀ + v t − offsetᵢ`; off the bridge its rail is rigid (`yᵢ = 0`).
//!
//! ## Spatial vehicles
//! With rail components (vertical, lateral, roll: [`LinearVehicle::components`] = 3) each
//! component c has its own load vector `y_c(x)` ([`Bridge::y_component`]; the modal model's lateral
//! and roll rows), a spring's rail end is `ỹₛ = Σ_c r_c y_c` (its rail weights r), the wheelset's
//! inertia adds `Σ_cd M_cd y_c y_dᵀ` with M its inertia in the track's coordinates
//! (`Contact::rail_mass`), and the same blocks as above follow with
//! ỹₛ in place of yᵢ — still symmetric. A bridge without lateral rows gives `y₁ = y₂ = 0`: the
//! vehicle runs on a laterally rigid track.
use crate::error::{invalid, positive, CoreError, Result};
use crate::newmark::NewmarkParams;
use crate::track::Profile;
use crate::vehicle::LinearVehicle;
use faer::linalg::solvers::Solve;
use faer::{Col, Mat, MatRef, Side};
use vbi_fe::beam::AssembledBeam;
use vbi_fe::modal::ModalModel;

/// A bridge operator: matrices and load vectors.
pub trait Bridge {
    /// Number of DOFs.
    fn n(&self) -> usize;
    /// Mass matrix.
    fn m(&self) -> MatRef<'_, f64>;
    /// Damping matrix.
    fn c(&self) -> MatRef<'_, f64>;
    /// Stiffness matrix.
    fn k(&self) -> MatRef<'_, f64>;
    /// Load vector of a unit downward force at x (sparse; empty off the bridge).
    fn y(&self, x: f64, out: &mut Vec<(usize, f64)>);
    /// Span endpoints (m).
    fn range(&self) -> (f64, f64);
    /// Load vector of component `c` (0 vertical = [`Bridge::y`], 1 lateral force, 2 roll moment) at
    /// x; the default has no lateral or roll freedom (empty).
    fn y_component(&self, x: f64, c: usize, out: &mut Vec<(usize, f64)>) {
        if c == 0 {
            self.y(x, out)
        } else {
            out.clear()
        }
    }
    /// Load vector at the observation point (m): used for the recorded deflection.
    fn observe(&self, x: f64) -> Vec<(usize, f64)> {
        let mut v = Vec::new();
        self.y(x, &mut v);
        v
    }
}

/// The FE bridge in real coordinates.
#[derive(Debug, Clone)]
pub struct FeBridge {
    /// Assembled beam (its faer matrices, and the load vectors).
    pub beam: AssembledBeam,
    c: Mat<f64>,
}

impl FeBridge {
    /// The beam with damping matrix `c` (e.g. Rayleigh, [`vbi_fe::damping::Rayleigh::matrix`]).
    pub fn new(beam: AssembledBeam, c: &Mat<f64>) -> Self {
        Self { beam, c: c.clone() }
    }
}

impl Bridge for FeBridge {
    fn n(&self) -> usize {
        self.beam.n_dof()
    }
    fn m(&self) -> MatRef<'_, f64> {
        self.beam.m.as_ref()
    }
    fn c(&self) -> MatRef<'_, f64> {
        self.c.as_ref()
    }
    fn k(&self) -> MatRef<'_, f64> {
        self.beam.k.as_ref()
    }
    fn y(&self, x: f64, out: &mut Vec<(usize, f64)>) {
        out.clear();
        out.extend(self.beam.load_vector(x));
    }
    fn range(&self) -> (f64, f64) {
        (0.0, self.beam.span())
    }
}

/// The modal bridge.
#[derive(Debug, Clone)]
pub struct ModalBridge {
    /// Model.
    pub model: ModalModel,
    m: Mat<f64>,
    c: Mat<f64>,
    k: Mat<f64>,
    buf: std::cell::RefCell<Vec<f64>>,
}

impl ModalBridge {
    /// Wrap a modal model.
    pub fn new(model: ModalModel) -> Self {
        let n = model.n_modes();
        let m = Mat::identity(n, n);
        let c = Mat::from_fn(n, n, |i, j| if i == j { 2.0 * model.zeta[i] * model.omega[i] } else { 0.0 });
        let k = Mat::from_fn(n, n, |i, j| if i == j { model.omega[i].powi(2) } else { 0.0 });
        Self { buf: std::cell::RefCell::new(vec![0.0; n]), model, m, c, k }
    }
}

impl Bridge for ModalBridge {
    fn n(&self) -> usize {
        self.model.n_modes()
    }
    fn m(&self) -> MatRef<'_, f64> {
        self.m.as_ref()
    }
    fn c(&self) -> MatRef<'_, f64> {
        self.c.as_ref()
    }
    fn k(&self) -> MatRef<'_, f64> {
        self.k.as_ref()
    }
    fn y(&self, x: f64, out: &mut Vec<(usize, f64)>) {
        out.clear();
        let mut b = self.buf.borrow_mut();
        if self.model.shape_at(x, &mut b) {
            out.extend(b.iter().copied().enumerate());
        }
    }
    fn range(&self) -> (f64, f64) {
        self.model.track_range()
    }
    fn y_component(&self, x: f64, c: usize, out: &mut Vec<(usize, f64)>) {
        out.clear();
        let mut b = self.buf.borrow_mut();
        if self.model.component_at(x, c, &mut b) {
            out.extend(b.iter().copied().enumerate());
        }
    }
}

/// Crossing parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Crossing {
    /// Speed (m/s).
    pub speed: f64,
    /// Position of the first axle at t = 0 (m); negative = before the bridge.
    pub x0: f64,
    /// Time step (s).
    pub dt: f64,
    /// End time (s).
    pub t_end: f64,
    /// Newmark parameters.
    pub newmark: NewmarkParams,
}

impl Crossing {
    /// A crossing from x₀ until the last axle (`last_offset` behind the first) has passed
    /// `span_end`, plus `free_s` seconds of free vibration.
    pub fn until_clear(speed: f64, x0: f64, dt: f64, span_end: f64, last_offset: f64, free_s: f64) -> Self {
        let t_end = (span_end + last_offset - x0) / speed + free_s;
        Self { speed, x0, dt, t_end, newmark: NewmarkParams::default() }
    }

    fn validate(&self) -> Result<()> {
        positive("speed", self.speed)?;
        positive("dt", self.dt)?;
        positive("t_end", self.t_end)?;
        if !self.x0.is_finite() {
            return Err(invalid("x0", self.x0, "must be finite"));
        }
        NewmarkParams::new(self.newmark.beta, self.newmark.gamma)?;
        Ok(())
    }

    /// Number of steps.
    pub fn n_steps(&self) -> usize {
        (self.t_end / self.dt - 1e-9).ceil() as usize
    }
}

/// What a passage adds to a [`Crossing`]: the track profile and what to record.
#[derive(Debug, Clone, PartialEq)]
pub struct Passage {
    /// Rail profile the wheels follow ([`crate::track`]); `Profile::None` reproduces [`monolithic`]
    /// bit for bit.
    pub irregularity: Profile,
    /// Record the bridge DOFs and their accelerations at every step ([`Response::bridge_x`],
    /// [`Response::bridge_a`]), from which any channel along the bridge can be formed.
    pub record_bridge: bool,
    /// Initial bridge displacement (its DOFs: modal coordinates for a modal bridge), at rest;
    /// empty = from rest at zero (e.g. the seed's 0.6 × mode 1 start of §8).
    pub initial_bridge: Vec<f64>,
}

impl Default for Passage {
    fn default() -> Self {
        Self { irregularity: Profile::None, record_bridge: false, initial_bridge: vec![] }
    }
}

/// Recorded response.
#[derive(Debug, Clone, Default)]
pub struct Response {
    /// Time (s).
    pub time: Vec<f64>,
    /// Deflection at the observation point (m, downward).
    pub w_obs: Vec<f64>,
    /// Acceleration at the observation point (m/s²).
    pub a_obs: Vec<f64>,
    /// Contact force of every axle per step (N), `force[step][axle]`.
    pub force: Vec<Vec<f64>>,
    /// Spatial vehicles: lateral contact force (N, on the rail, positive right) per step and axle.
    pub lateral_force: Vec<Vec<f64>>,
    /// Spatial vehicles: roll moment on the rail (N m, about +x) per step and axle.
    pub roll_moment: Vec<Vec<f64>>,
    /// Vehicle DOF displacements per step.
    pub u: Vec<Vec<f64>>,
    /// Vehicle DOF accelerations per step.
    pub ua: Vec<Vec<f64>>,
    /// Final bridge DOFs (modal coordinates or nodal DOFs).
    pub bridge_final: Vec<f64>,
    /// Bridge DOFs per step (with [`Passage::record_bridge`]).
    pub bridge_x: Vec<Vec<f64>>,
    /// Bridge DOF accelerations per step (with [`Passage::record_bridge`]).
    pub bridge_a: Vec<Vec<f64>>,
}

impl Response {
    /// Largest downward deflection at the observation point (m).
    pub fn max_w(&self) -> f64 {
        self.w_obs.iter().copied().fold(f64::NEG_INFINITY, f64::max)
    }
}

/// The coupled system of [`monolithic`]: the constant parts and the per-step assembly.
struct Coupled<'a> {
    bridge: &'a dyn Bridge,
    veh: &'a LinearVehicle,
    cr: &'a Crossing,
    nb: usize,
    moving_load: bool,
    m0: Mat<f64>,
    c0: Mat<f64>,
    k0: Mat<f64>,
    /// Load vectors y(xᵢ) of the contacts at the current time.
    ys: Vec<Vec<(usize, f64)>>,
    /// Spatial vehicles: the lateral and roll load vectors of the contacts.
    ys_lat: Vec<[Vec<(usize, f64)>; 2]>,
    /// Observation vector.
    obs: Vec<(usize, f64)>,
    passage: &'a Passage,
}

impl<'a> Coupled<'a> {
    fn new(bridge: &'a dyn Bridge, veh: &'a LinearVehicle, cr: &'a Crossing, x_obs: f64, passage: &'a Passage) -> Self {
        let (nb, nv) = (bridge.n(), veh.n_dof());
        let n = nb + nv;
        // the vehicle's (nalgebra) matrices are copied once, into the coupled faer system
        let block = |b: MatRef<'_, f64>, v: &nalgebra::DMatrix<f64>| {
            let mut m = Mat::zeros(n, n);
            m.submatrix_mut(0, 0, nb, nb).copy_from(b);
            for j in 0..nv {
                for i in 0..nv {
                    m[(nb + i, nb + j)] = v[(i, j)];
                }
            }
            m
        };
        Self {
            bridge,
            veh,
            cr,
            nb,
            moving_load: veh.is_moving_load(),
            m0: block(bridge.m(), &veh.m),
            c0: block(bridge.c(), &veh.c),
            k0: block(bridge.k(), &veh.k),
            ys: vec![Vec::new(); veh.contacts.len()],
            ys_lat: vec![[Vec::new(), Vec::new()]; if veh.components > 1 { veh.contacts.len() } else { 0 }],
            obs: bridge.observe(x_obs),
            passage,
        }
    }

    /// The profile at contact i at time t: `(r, v r′, v² r″)` (wheel displacement, velocity and
    /// acceleration over the rail's).
    fn profile(&self, i: usize, t: f64) -> (f64, f64, f64) {
        let v = self.cr.speed;
        let (r, d, dd) = self.passage.irregularity.eval(self.cr.x0 + v * t - self.veh.contacts[i].offset);
        (r, v * d, v * v * dd)
    }

    /// The loads the profile adds (see [`crate::track`]): on the bridge through contact i, and on
    /// the vehicle DOFs through its springs.
    fn profile_loads(&self, t: f64, p: &mut Col<f64>) {
        for (i, ct) in self.veh.contacts.iter().enumerate() {
            let (r, vr, ar) = self.profile(i, t);
            let mut fb = -ct.wheel_mass * ar;
            for s in &ct.springs {
                let f = s.k * r + s.c * vr;
                fb -= f;
                for &(d, wd) in &s.g {
                    p[self.nb + d] += wd * f;
                }
            }
            for &(a, wa) in &self.ys[i] {
                p[a] += wa * fb;
            }
        }
    }

    /// The load vector of component c (0 vertical, 1 lateral, 2 roll) of contact i.
    fn component(&self, i: usize, c: usize) -> &[(usize, f64)] {
        if c == 0 {
            &self.ys[i]
        } else {
            &self.ys_lat[i][c - 1]
        }
    }

    /// A spring's rail end ỹₛ = Σ_c r_c y_c(xᵢ) (spatial vehicles), dense over the bridge DOFs.
    fn spring_vector(&self, i: usize, s: &crate::vehicle::ContactSpring) -> Vec<(usize, f64)> {
        let mut d = vec![0.0; self.nb];
        for (c, r) in s.rail.iter().enumerate().filter(|(_, r)| **r != 0.0) {
            for &(a, w) in self.component(i, c) {
                d[a] += r * w;
            }
        }
        d.into_iter().enumerate().filter(|(_, w)| *w != 0.0).collect()
    }

    /// [`Self::assemble`] for a spatial vehicle (module docs).
    fn assemble_spatial(&mut self, t: f64, mm: &mut Mat<f64>, cc: &mut Mat<f64>, kk: &mut Mat<f64>, p: &mut Col<f64>) {
        p.fill(0.0);
        let nb = self.nb;
        for (i, ct) in self.veh.contacts.iter().enumerate() {
            let x = self.cr.x0 + self.cr.speed * t - ct.offset;
            self.bridge.y(x, &mut self.ys[i]);
            for c in 1..3 {
                self.bridge.y_component(x, c, &mut self.ys_lat[i][c - 1]);
            }
            for &(a, wa) in &self.ys[i] {
                p[a] += wa * ct.static_load;
            }
            let mw = ct.rail_mass();
            for (c, row) in mw.iter().enumerate() {
                for (d, m) in row.iter().enumerate().filter(|(_, m)| **m != 0.0) {
                    for &(a, wa) in self.component(i, c) {
                        for &(b, wb) in self.component(i, d) {
                            mm[(a, b)] += m * wa * wb;
                        }
                    }
                }
            }
            for s in &ct.springs {
                stamp_spring(nb, &self.spring_vector(i, s), s, cc, kk);
            }
        }
        if !self.passage.irregularity.is_none() {
            // the vertical profile r under each wheel: ỹₛ-weighted like the rail's own motion
            for (i, ct) in self.veh.contacts.iter().enumerate() {
                let (r, vr, ar) = self.profile(i, t);
                let mut fb = [-ct.wheel_mass * ar, 0.0, 0.0];
                for s in &ct.springs {
                    let f = s.k * s.rail[0] * r + s.c * s.rail[0] * vr;
                    for c in 0..3 {
                        fb[c] -= s.rail[c] * f;
                    }
                    for &(d, wd) in &s.g {
                        p[self.nb + d] += wd * f;
                    }
                }
                for (c, f) in fb.iter().enumerate() {
                    for &(a, wa) in self.component(i, c) {
                        p[a] += wa * f;
                    }
                }
            }
        }
    }

    /// Add the time-varying contact terms at time t to `mm`, `cc`, `kk` and set the load `p`.
    fn assemble(&mut self, t: f64, mm: &mut Mat<f64>, cc: &mut Mat<f64>, kk: &mut Mat<f64>, p: &mut Col<f64>) {
        if self.veh.components > 1 {
            return self.assemble_spatial(t, mm, cc, kk, p);
        }
        p.fill(0.0);
        let nb = self.nb;
        for (i, ct) in self.veh.contacts.iter().enumerate() {
            let x = self.cr.x0 + self.cr.speed * t - ct.offset;
            self.bridge.y(x, &mut self.ys[i]);
            let y = &self.ys[i];
            for &(a, wa) in y {
                p[a] += wa * ct.static_load;
            }
            if self.moving_load || y.is_empty() {
                continue;
            }
            for &(a, wa) in y {
                for &(b, wb) in y {
                    mm[(a, b)] += ct.wheel_mass * wa * wb;
                }
            }
            for s in &ct.springs {
                stamp_spring(nb, y, s, cc, kk);
            }
        }
        if !self.moving_load && !self.passage.irregularity.is_none() {
            self.profile_loads(t, p);
        }
    }

    /// Record the response at time t.
    fn record(&self, t: f64, x: &Col<f64>, v: &Col<f64>, a: &Col<f64>, out: &mut Response) {
        let nb = self.nb;
        out.time.push(t);
        out.w_obs.push(self.obs.iter().map(|&(i, w)| w * x[i]).sum());
        out.a_obs.push(self.obs.iter().map(|&(i, w)| w * a[i]).sum());
        let (u, ud) = (&slice(x)[nb..], &slice(v)[nb..]);
        let rough = !self.passage.irregularity.is_none();
        if self.veh.components > 1 {
            let dot = |y: &[(usize, f64)], s: &Col<f64>| y.iter().map(|&(j, w)| w * s[j]).sum::<f64>();
            let (mut fz, mut fy, mut mx) = (vec![], vec![], vec![]);
            for i in 0..self.ys.len() {
                let comps = [0, 1, 2].map(|c| self.component(i, c));
                let mut w = comps.map(|y| dot(y, x));
                let mut wd = comps.map(|y| dot(y, v));
                let mut wa = comps.map(|y| dot(y, a));
                if rough {
                    let (r, vr, ar) = self.profile(i, t);
                    (w[0], wd[0], wa[0]) = (w[0] + r, wd[0] + vr, wa[0] + ar);
                }
                let f = self.veh.rail_forces(i, u, ud, w, wd, wa);
                fz.push(f[0]);
                fy.push(f[1]);
                mx.push(f[2]);
            }
            out.force.push(fz);
            out.lateral_force.push(fy);
            out.roll_moment.push(mx);
        }
        if self.veh.components == 1 {
            let f: Vec<f64> = (0..self.ys.len())
                .map(|i| {
                    let y = &self.ys[i];
                    let z: f64 = y.iter().map(|&(j, w)| w * x[j]).sum();
                    let vz: f64 = y.iter().map(|&(j, w)| w * v[j]).sum();
                    let az: f64 = y.iter().map(|&(j, w)| w * a[j]).sum();
                    if rough {
                        let (r, vr, ar) = self.profile(i, t);
                        self.veh.contact_force(i, u, ud, z + r, vz + vr, az + ar)
                    } else {
                        self.veh.contact_force(i, u, ud, z, vz, az)
                    }
                })
                .collect();
            out.force.push(f);
        }
        out.u.push(u.to_vec());
        out.ua.push(slice(a)[nb..].to_vec());
        if self.passage.record_bridge {
            out.bridge_x.push(slice(x)[..nb].to_vec());
            out.bridge_a.push(slice(a)[..nb].to_vec());
        }
    }
}

/// Add a contact spring's blocks to C and K: `c yyᵀ` and `−c y gᵀ` (and its transpose) for its
/// rail end's load vector y (bridge DOFs) and its vehicle point g (DOFs from `nb` on); K likewise.
fn stamp_spring(nb: usize, y: &[(usize, f64)], s: &crate::vehicle::ContactSpring, cc: &mut Mat<f64>, kk: &mut Mat<f64>) {
    for &(a, wa) in y {
        for &(b, wb) in y {
            cc[(a, b)] += s.c * wa * wb;
            kk[(a, b)] += s.k * wa * wb;
        }
        for &(d, wd) in &s.g {
            let (ia, id) = (a, nb + d);
            cc[(ia, id)] -= s.c * wa * wd;
            cc[(id, ia)] -= s.c * wa * wd;
            kk[(ia, id)] -= s.k * wa * wd;
            kk[(id, ia)] -= s.k * wa * wd;
        }
    }
}

/// Solve the coupled bridge + vehicle system monolithically (see module docs). `x_obs` is the
/// observation point (m). For pure moving loads the effective matrix is constant and is
/// factorised once.
pub fn monolithic(bridge: &dyn Bridge, veh: &LinearVehicle, cr: &Crossing, x_obs: f64) -> Result<Response> {
    monolithic_passage(bridge, veh, cr, x_obs, &Passage::default())
}

/// An owned faer column as a slice (owned columns are contiguous).
fn slice(c: &Col<f64>) -> &[f64] {
    c.try_as_col_major().expect("an owned column is contiguous").as_slice()
}

/// A factorised dense matrix: Cholesky when it is SPD (the coupled system always is, module
/// docs), LU with partial pivoting otherwise.
enum Dense {
    Llt(faer::linalg::solvers::Llt<f64>),
    Lu(faer::linalg::solvers::PartialPivLu<f64>),
}

impl Dense {
    fn new(a: MatRef<'_, f64>, what: &str) -> Result<Self> {
        if let Ok(l) = a.llt(Side::Lower) {
            return Ok(Dense::Llt(l));
        }
        let lu = a.partial_piv_lu();
        // a zero pivot shows as a non-finite solution: test on a vector of ones
        let mut probe = Col::<f64>::from_fn(a.nrows(), |_| 1.0);
        lu.solve_in_place(probe.as_mut());
        if probe.iter().all(|v| v.is_finite()) {
            Ok(Dense::Lu(lu))
        } else {
            Err(CoreError::LinearAlgebra { what: what.into(), reason: "singular matrix".into() })
        }
    }

    fn solve_in_place(&self, b: &mut Col<f64>) {
        match self {
            Dense::Llt(l) => l.solve_in_place(b.as_mut()),
            Dense::Lu(l) => l.solve_in_place(b.as_mut()),
        }
    }
}

/// `M + γh C + βh² K`.
fn effective(m: &Mat<f64>, c: &Mat<f64>, k: &Mat<f64>, gh: f64, bh2: f64) -> Mat<f64> {
    Mat::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)] + gh * c[(i, j)] + bh2 * k[(i, j)])
}

/// [`monolithic`] with a track profile and optional recording of the bridge DOFs.
pub fn monolithic_passage(bridge: &dyn Bridge, veh: &LinearVehicle, cr: &Crossing, x_obs: f64, passage: &Passage) -> Result<Response> {
    cr.validate()?;
    let mut sys = Coupled::new(bridge, veh, cr, x_obs, passage);
    let n = sys.m0.nrows();
    let (h, beta, gamma) = (cr.dt, cr.newmark.beta, cr.newmark.gamma);
    let (gh, bh2) = (gamma * h, beta * h * h);
    let const_factor = if sys.moving_load {
        Some(Dense::new(effective(&sys.m0, &sys.c0, &sys.k0, gh, bh2).as_ref(), "moving-load effective matrix")?)
    } else {
        None
    };
    let (mut mm, mut cc, mut kk) = (sys.m0.clone(), sys.c0.clone(), sys.k0.clone());
    let mut p = Col::<f64>::zeros(n);
    sys.assemble(0.0, &mut mm, &mut cc, &mut kk, &mut p);
    let mut x = Col::<f64>::zeros(n);
    if !passage.initial_bridge.is_empty() {
        if passage.initial_bridge.len() != sys.nb || passage.initial_bridge.iter().any(|q| !q.is_finite()) {
            return Err(invalid("initial_bridge", passage.initial_bridge.len(), format!("needs {} finite values", sys.nb)));
        }
        for (i, q) in passage.initial_bridge.iter().enumerate() {
            x[i] = *q;
        }
    }
    let mut v = Col::<f64>::zeros(n);
    // M a₀ = p₀ − K x₀ (at rest)
    let mut a = &p - &kk * &x;
    Dense::new(mm.as_ref(), "initial mass matrix")?.solve_in_place(&mut a);
    let mut out = Response::default();
    sys.record(0.0, &x, &v, &a, &mut out);
    for s in 1..=cr.n_steps() {
        let t = s as f64 * h;
        let xp = &x + &v * h + &a * (h * h * (0.5 - beta));
        let vp = &v + &a * (h * (1.0 - gamma));
        mm.copy_from(&sys.m0);
        cc.copy_from(&sys.c0);
        kk.copy_from(&sys.k0);
        sys.assemble(t, &mut mm, &mut cc, &mut kk, &mut p);
        let mut rhs = &p - &cc * &vp - &kk * &xp;
        match &const_factor {
            Some(f) => f.solve_in_place(&mut rhs),
            None => Dense::new(effective(&mm, &cc, &kk, gh, bh2).as_ref(), "monolithic effective matrix")?.solve_in_place(&mut rhs),
        }
        a = rhs;
        x = xp + &a * bh2;
        v = vp + &a * gh;
        if x.iter().any(|q| !q.is_finite()) {
            return Err(CoreError::NonFinite { what: "monolithic state".into(), time: t });
        }
        sys.record(t, &x, &v, &a, &mut out);
    }
    out.bridge_final = slice(&x)[..sys.nb].to_vec();
    Ok(out)
}
