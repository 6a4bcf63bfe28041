//! Meshing (member division), DOF numbering, sparse assembly of K and M, supports by elimination.
//!
//! Every node has six DOFs (ux, uy, uz, rx, ry, rz) in global axes; DOFs fixed by supports are
//! removed, springs add to the diagonal of K, point masses to the diagonal of M. K and M are stored
//! as full symmetric compressed-column matrices (faer sparse) over the free DOFs.
//!
//! **Warping torsion of open sections.** The element has St-Venant torsion only (six DOFs per
//! node, no warping DOF). An open section (a stringer's double T) resists twisting mostly by the
//! bending of its flanges: a member of length L between torsional restraints (the floor beams),
//! twisted in one half-wave θ = θ₀ sin(πx/L) with the ends free to warp (fork supports), stores
//! the energy of `GJ + π²E·I_w/L²` per unit of (θ′)² — Vlasov's result, exact for that first
//! shape. Each member therefore gets the equivalent constant `J_eq = J + π²E·I_w/(G·L²)` over its
//! length. It is exact for the member's first torsional half-wave (its lowest local torsion mode,
//! the one that otherwise appears as a cluster of spurious modes) and errs on the soft side for
//! shorter twist waves; closed sections (I_w = 0) are unchanged. Without it the 4.95 m stringers
//! of a 600 mm double T twist at ≈ 11 Hz, one mode per bay and stringer; with it at ≈ 2.2× that.
use crate::element::{self, Props, M12};
use crate::error::{FrameError, Result};
use crate::model::{dist, FrameSpec, MassKind};
use faer::sparse::{SparseColMat, Triplet};

/// One finite element of the mesh.
#[derive(Debug, Clone)]
pub struct Element {
    /// The member it belongs to.
    pub member: usize,
    /// Position within the member (0 at node i).
    pub sub: usize,
    /// Mesh node indices.
    pub nodes: [usize; 2],
    /// Rotation (rows = local axes).
    pub rot: [[f64; 3]; 3],
    /// Properties.
    pub props: Props,
    /// Length (m).
    pub l: f64,
    /// Rotational springs (N m/rad) between the element's bending rotations
    /// [`element::END_ROTATIONS`] and its nodes: the joint fixity of the member's ends
    /// (`f64::INFINITY` rigid, the default and every interior element).
    pub ends: [f64; 4],
    /// Local stiffness, end springs condensed: formed once, read by assembly and by every stress
    /// recovery (a hot path of the direct FE runs).
    kl: M12,
}

impl Element {
    fn new(member: usize, sub: usize, nodes: [usize; 2], rot: [[f64; 3]; 3], props: Props, l: f64, ends: [f64; 4]) -> Self {
        let k = element::local_stiffness(&props, l);
        let kl = if ends.iter().all(|s| s.is_infinite()) { k } else { element::with_end_springs(&k, &k, &ends).0 };
        Element { member, sub, nodes, rot, props, l, ends, kl }
    }

    /// Local stiffness, end springs condensed ([`element::with_end_springs`]).
    pub fn local_stiffness(&self) -> &M12 {
        &self.kl
    }

    /// Local mass of the given kind, end springs condensed.
    pub fn local_mass(&self, kind: MassKind) -> M12 {
        let m = match kind {
            MassKind::Consistent => element::local_consistent_mass(&self.props, self.l),
            MassKind::Lumped => element::local_lumped_mass(&self.props, self.l),
        };
        if self.ends.iter().all(|s| s.is_infinite()) {
            return m;
        }
        element::with_end_springs(&element::local_stiffness(&self.props, self.l), &m, &self.ends).1
    }
}

/// The end springs of the `sub`-th of `n` elements of a member (fixity of its group, see
/// [`crate::model`]): the in-plane bending rotation is the one about the local axis (y or z)
/// nearer to the plane's normal.
fn end_springs(rot: &[[f64; 3]; 3], props: &Props, fixity: [f64; 2], normal: usize, member_l: f64, sub: usize, n: usize) -> [f64; 4] {
    let mut ends = [f64::INFINITY; 4];
    if fixity == [1.0; 2] {
        return ends;
    }
    // slot 0 = θy, 1 = θz; which of them bends in the plane
    let in_plane = if rot[1][normal].abs() >= rot[2][normal].abs() { 0 } else { 1 };
    let ei = [props.e * props.iy, props.e * props.iz];
    for axis in 0..2 {
        let r = if axis == in_plane { fixity[0] } else { fixity[1] };
        let k = element::fixity_spring(r, ei[axis], member_l);
        if sub == 0 {
            ends[axis] = k;
        }
        if sub + 1 == n {
            ends[2 + axis] = k;
        }
    }
    ends
}

/// The meshed structure with its DOF map.
#[derive(Debug, Clone)]
pub struct Mesh {
    /// Node coordinates (model nodes first, then the division nodes).
    pub coords: Vec<[f64; 3]>,
    /// Node names (`<member>@k` for division nodes).
    pub names: Vec<String>,
    /// Elements.
    pub elements: Vec<Element>,
    /// Elements of each member, from node i to node j.
    pub member_elements: Vec<Vec<usize>>,
    /// Global DOF (6·node + d) → free DOF index.
    pub free_of: Vec<Option<usize>>,
    /// Free DOF index → global DOF.
    pub global_of: Vec<usize>,
}

impl Mesh {
    /// Number of free DOFs.
    pub fn n_free(&self) -> usize {
        self.global_of.len()
    }

    /// Free DOF of (node, d), if not fixed.
    pub fn dof(&self, node: usize, d: usize) -> Option<usize> {
        self.free_of[6 * node + d]
    }

    /// Global displacement vector (6 per node, fixed DOFs zero) from a free-DOF vector.
    pub fn expand(&self, free: &[f64]) -> Vec<f64> {
        let mut g = vec![0.0; self.free_of.len()];
        for (i, &gi) in self.global_of.iter().enumerate() {
            g[gi] = free[i];
        }
        g
    }
}

/// The assembled system.
#[derive(Debug, Clone)]
pub struct System {
    /// Mesh and DOF map.
    pub mesh: Mesh,
    /// Stiffness over the free DOFs.
    pub k: SparseColMat<usize, f64>,
    /// Mass over the free DOFs.
    pub m: SparseColMat<usize, f64>,
}

/// Mesh a model: divide members, compute element rotations and properties.
pub fn mesh(model: &FrameSpec) -> Result<Mesh> {
    let mut coords: Vec<[f64; 3]> = model.nodes.iter().map(|n| n.x).collect();
    let mut names: Vec<String> = model.nodes.iter().map(|n| n.name.clone()).collect();
    let mut elements = Vec::new();
    let mut member_elements = Vec::with_capacity(model.members.len());
    for (mi, mb) in model.members.iter().enumerate() {
        let (a, b) = (model.nodes[mb.nodes[0]].x, model.nodes[mb.nodes[1]].x);
        let rot = element::rotation(a, b, mb.reference).ok_or_else(|| FrameError::Member {
            file: model.file.clone(),
            member: mb.name.clone(),
            reason: format!(
                "orientation reference {:?} is parallel to the member (line {})",
                mb.reference.unwrap_or([0.0, 0.0, 1.0]),
                mb.line
            ),
        })?;
        let l = dist(a, b) / mb.divide as f64;
        let sec = &model.sections[mb.section];
        let g = &model.groups[mb.group];
        let mat = &model.materials[g.material];
        let mut props = Props::new(sec, mat.e * g.stiffness, mat.g * g.stiffness, g.density, g.added_mass, model.theory, l);
        // warping torsion of an open section as the equivalent St-Venant constant over the
        // member (module docs)
        let lm = dist(a, b);
        props.j += std::f64::consts::PI.powi(2) * mat.e * sec.iw / (mat.g * lm * lm);
        let mut chain = vec![mb.nodes[0]];
        for k in 1..mb.divide {
            let t = k as f64 / mb.divide as f64;
            coords.push([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), a[2] + t * (b[2] - a[2])]);
            names.push(format!("{}@{k}", mb.name));
            chain.push(coords.len() - 1);
        }
        chain.push(mb.nodes[1]);
        let mut list = Vec::with_capacity(mb.divide);
        for s in 0..mb.divide {
            list.push(elements.len());
            let ends = end_springs(&rot, &props, g.fixity, g.plane_normal, lm, s, mb.divide);
            elements.push(Element::new(mi, s, [chain[s], chain[s + 1]], rot, props, l, ends));
        }
        member_elements.push(list);
    }
    let n = coords.len();
    let mut fixed = vec![false; 6 * n];
    for s in &model.supports {
        for d in 0..6 {
            fixed[6 * s.node + d] |= s.fixed[d];
        }
    }
    let mut free_of = vec![None; 6 * n];
    let mut global_of = Vec::new();
    for (g, f) in fixed.iter().enumerate() {
        if !f {
            free_of[g] = Some(global_of.len());
            global_of.push(g);
        }
    }
    Ok(Mesh { coords, names, elements, member_elements, free_of, global_of })
}

fn scatter(t: &mut Vec<Triplet<usize, usize, f64>>, mesh: &Mesh, e: &Element, a: &M12) {
    let mut map = [None; 12];
    for (k, slot) in map.iter_mut().enumerate() {
        *slot = mesh.free_of[6 * e.nodes[k / 6] + k % 6];
    }
    for i in 0..12 {
        let Some(fi) = map[i] else { continue };
        for j in 0..12 {
            let Some(fj) = map[j] else { continue };
            if a[i][j] != 0.0 {
                t.push(Triplet::new(fi, fj, a[i][j]));
            }
        }
    }
}

/// Mesh and assemble (see module docs).
pub fn assemble(model: &FrameSpec) -> Result<System> {
    let mesh = mesh(model)?;
    let n = mesh.n_free();
    if n == 0 {
        return Err(FrameError::Singular { file: model.file.clone(), reason: "every DOF is fixed".into() });
    }
    let mut tk = Vec::with_capacity(mesh.elements.len() * 80);
    let mut tm = Vec::with_capacity(mesh.elements.len() * 60);
    for e in &mesh.elements {
        scatter(&mut tk, &mesh, e, &element::to_global(e.local_stiffness(), &e.rot));
        scatter(&mut tm, &mesh, e, &element::to_global(&e.local_mass(model.mass_kind), &e.rot));
    }
    for s in &model.springs {
        if let Some(f) = mesh.dof(s.node, s.dof) {
            tk.push(Triplet::new(f, f, s.k));
        }
    }
    for p in &model.masses {
        for d in 0..3 {
            if let Some(f) = mesh.dof(p.node, d) {
                tm.push(Triplet::new(f, f, p.m));
            }
            if let Some(f) = mesh.dof(p.node, 3 + d) {
                if p.inertia[d] > 0.0 {
                    tm.push(Triplet::new(f, f, p.inertia[d]));
                }
            }
        }
    }
    let build = |t: &[Triplet<usize, usize, f64>], what: &str| {
        SparseColMat::try_new_from_triplets(n, n, t)
            .map_err(|e| FrameError::LinearAlgebra { what: format!("assembly of {what}"), reason: format!("{e:?}") })
    };
    let k = build(&tk, "K")?;
    let m = build(&tm, "M")?;
    Ok(System { mesh, k, m })
}

/// y = A x for a compressed-column matrix.
pub fn matvec(a: &SparseColMat<usize, f64>, x: &[f64], y: &mut [f64]) {
    y.iter_mut().for_each(|v| *v = 0.0);
    let (cp, ri, v) = (a.symbolic().col_ptr(), a.symbolic().row_idx(), a.val());
    for j in 0..a.ncols() {
        let xj = x[j];
        if xj == 0.0 {
            continue;
        }
        for p in cp[j]..cp[j + 1] {
            y[ri[p]] += v[p] * xj;
        }
    }
}

/// `A + s B` for two compressed-column matrices of equal shape.
pub fn add_scaled(a: &SparseColMat<usize, f64>, b: &SparseColMat<usize, f64>, s: f64) -> Result<SparseColMat<usize, f64>> {
    let n = a.ncols();
    let mut t = Vec::with_capacity(a.val().len() + b.val().len());
    for (mat, f) in [(a, 1.0), (b, s)] {
        let (cp, ri, v) = (mat.symbolic().col_ptr(), mat.symbolic().row_idx(), mat.val());
        for j in 0..n {
            for p in cp[j]..cp[j + 1] {
                t.push(Triplet::new(ri[p], j, f * v[p]));
            }
        }
    }
    SparseColMat::try_new_from_triplets(a.nrows(), n, &t)
        .map_err(|e| FrameError::LinearAlgebra { what: "K − σM".into(), reason: format!("{e:?}") })
}

/// Dense copy (for checks on small models).
pub fn to_dense(a: &SparseColMat<usize, f64>) -> faer::Mat<f64> {
    let mut d = faer::Mat::zeros(a.nrows(), a.ncols());
    let (cp, ri, v) = (a.symbolic().col_ptr(), a.symbolic().row_idx(), a.val());
    for j in 0..a.ncols() {
        for p in cp[j]..cp[j + 1] {
            d[(ri[p], j)] += v[p];
        }
    }
    d
}

/// Write a symmetric matrix (its lower triangle) in Matrix Market coordinate format, readable by
/// `scipy.io.mmread`.
pub fn write_matrix_market(path: &std::path::Path, a: &SparseColMat<usize, f64>) -> Result<()> {
    use std::io::Write;
    let io = |e: std::io::Error| crate::error::file_err(&path.display().to_string(), 0, "file", e.to_string());
    let mut w = std::io::BufWriter::new(std::fs::File::create(path).map_err(io)?);
    let (cp, ri, v) = (a.symbolic().col_ptr(), a.symbolic().row_idx(), a.val());
    let nnz: usize = (0..a.ncols()).map(|j| (cp[j]..cp[j + 1]).filter(|&q| ri[q] >= j).count()).sum();
    writeln!(w, "%%MatrixMarket matrix coordinate real symmetric").map_err(io)?;
    writeln!(w, "{} {} {nnz}", a.nrows(), a.ncols()).map_err(io)?;
    for j in 0..a.ncols() {
        for q in cp[j]..cp[j + 1] {
            if ri[q] >= j {
                writeln!(w, "{} {} {:.17e}", ri[q] + 1, j + 1, v[q]).map_err(io)?;
            }
        }
    }
    w.flush().map_err(io)
}
