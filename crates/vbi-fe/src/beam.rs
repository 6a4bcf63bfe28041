//! 2D Euler–Bernoulli beam finite elements.
//!
//! ## Element (length `L`, bending stiffness `EI`, mass per length `m`)
//! DOFs `(w₁, θ₁, w₂, θ₂)` with `θ = dw/dx`, `w` positive downward. The cubic Hermite interpolation
//! `w(ξ) = N₁w₁ + N₂θ₁ + N₃w₂ + N₄θ₂` (see [`crate::shape`]) in the strain energy
//! `½∫EI w''² dx` gives
//!
//! ```text
//!          EI  ⎡ 12    6L   -12    6L ⎤               mL  ⎡ 156   22L    54   -13L ⎤
//!   Kₑ = ───── ⎢ 6L   4L²   -6L   2L² ⎥        Mₑ = ───── ⎢ 22L   4L²   13L   -3L² ⎥
//!          L³  ⎢-12   -6L    12   -6L ⎥               420 ⎢  54   13L   156   -22L ⎥
//!              ⎣ 6L   2L²   -6L   4L² ⎦                   ⎣-13L  -3L²  -22L    4L² ⎦
//! ```
//! (consistent mass from the kinetic energy `½∫m ẇ² dx` with the same functions). The lumped option
//! is HRZ lumping (diagonal of the consistent matrix scaled so that the translational terms carry
//! the element mass): `mL/2` on each `w`, `mL³/78` on each `θ` — diagonal and positive definite.
//!
//! ## Supports
//! A [`Support`] at a node removes DOFs (hinge/roller: `w = 0`; clamped: `w = θ = 0`) or adds
//! springs to the diagonal of `K` (translational `k_v` in N/m on `w`, rotational `k_r` in N·m/rad on
//! `θ`). In a plane bending model a hinge and a roller are the same constraint (axial motion is not
//! modelled); both names exist so that input files read like the structure.
//!
//! Constrained DOFs are eliminated; [`AssembledBeam`] holds the reduced matrices and the map from
//! global DOF numbers to reduced ones.
use crate::error::{invalid, non_negative, positive, Result};
use crate::shape;
use faer::Mat;

/// One beam element.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Element {
    /// Length (m).
    pub length: f64,
    /// Bending stiffness EI (N·m²).
    pub ei: f64,
    /// Mass per unit length (kg/m).
    pub mass_per_length: f64,
}

/// Boundary condition at a node.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SupportKind {
    /// Pinned: w = 0, rotation free.
    Hinge,
    /// Roller: w = 0 (identical to a hinge in plane bending).
    Roller,
    /// Clamped: w = 0 and θ = 0.
    Clamped,
    /// Elastic support: translational spring `kv` (N/m) and rotational spring `kr` (N·m/rad).
    Spring {
        /// Translational stiffness (N/m), 0 = none.
        kv: f64,
        /// Rotational stiffness (N·m/rad), 0 = none.
        kr: f64,
    },
}

/// A support at a node.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Support {
    /// Node index (0 = left end).
    pub node: usize,
    /// What kind.
    pub kind: SupportKind,
}

/// A concentrated mass at a node.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointMass {
    /// Node index.
    pub node: usize,
    /// Mass (kg), acting on w.
    pub mass: f64,
    /// Rotary inertia (kg·m²), acting on θ.
    pub rotary_inertia: f64,
}

/// Mass matrix formulation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MassFormulation {
    /// Consistent mass (default).
    #[default]
    Consistent,
    /// HRZ-lumped diagonal mass.
    Lumped,
}

/// A beam model: elements in sequence from x = 0, supports and point masses.
#[derive(Debug, Clone, PartialEq)]
pub struct BeamModel {
    /// Elements from left to right.
    pub elements: Vec<Element>,
    /// Supports.
    pub supports: Vec<Support>,
    /// Point masses.
    pub point_masses: Vec<PointMass>,
    /// Mass formulation.
    pub mass: MassFormulation,
}

/// The most elements of a 2D beam: its matrices are dense (the eigensolver's work grows as n³);
/// 2 000 elements are 4 000 DOFs, 128 MB a matrix, while the beams of the project need 20–100.
pub const MAX_ELEMENTS: usize = 2_000;

impl BeamModel {
    /// A uniform beam of `n` equal elements, without supports.
    pub fn uniform(span: f64, n: usize, ei: f64, mass_per_length: f64) -> Result<Self> {
        positive("span", span)?;
        positive("EI", ei)?;
        positive("mass_per_length", mass_per_length)?;
        if n == 0 || n > MAX_ELEMENTS {
            return Err(invalid("elements", n, format!("must be 1 to {MAX_ELEMENTS} (the dense eigensolver's matrices grow as (2n)²)")));
        }
        let e = Element { length: span / n as f64, ei, mass_per_length };
        Ok(Self { elements: vec![e; n], supports: vec![], point_masses: vec![], mass: MassFormulation::Consistent })
    }

    /// A uniform simply supported beam (hinge at x = 0, roller at x = L).
    pub fn simply_supported(span: f64, n: usize, ei: f64, mass_per_length: f64) -> Result<Self> {
        let mut b = Self::uniform(span, n, ei, mass_per_length)?;
        b.supports = vec![Support { node: 0, kind: SupportKind::Hinge }, Support { node: n, kind: SupportKind::Roller }];
        Ok(b)
    }

    /// Number of nodes.
    pub fn n_nodes(&self) -> usize {
        self.elements.len() + 1
    }

    /// Total length (m).
    pub fn span(&self) -> f64 {
        self.elements.iter().map(|e| e.length).sum()
    }

    /// Node abscissae (m).
    pub fn node_x(&self) -> Vec<f64> {
        let mut x = Vec::with_capacity(self.n_nodes());
        let mut s = 0.0;
        x.push(0.0);
        for e in &self.elements {
            s += e.length;
            x.push(s);
        }
        x
    }

    /// Check every parameter.
    pub fn validate(&self) -> Result<()> {
        if self.elements.is_empty() {
            return Err(invalid("elements", 0, "must be at least 1"));
        }
        for (i, e) in self.elements.iter().enumerate() {
            positive(&format!("elements[{i}].length"), e.length)?;
            positive(&format!("elements[{i}].EI"), e.ei)?;
            positive(&format!("elements[{i}].mass_per_length"), e.mass_per_length)?;
        }
        let nn = self.n_nodes();
        for (i, s) in self.supports.iter().enumerate() {
            if s.node >= nn {
                return Err(invalid(format!("supports[{i}].node"), s.node, format!("beam has nodes 0..{}", nn - 1)));
            }
            if let SupportKind::Spring { kv, kr } = s.kind {
                non_negative(&format!("supports[{i}].kv"), kv)?;
                non_negative(&format!("supports[{i}].kr"), kr)?;
            }
        }
        for (i, p) in self.point_masses.iter().enumerate() {
            if p.node >= nn {
                return Err(invalid(format!("point_masses[{i}].node"), p.node, format!("beam has nodes 0..{}", nn - 1)));
            }
            non_negative(&format!("point_masses[{i}].mass"), p.mass)?;
            non_negative(&format!("point_masses[{i}].rotary_inertia"), p.rotary_inertia)?;
        }
        Ok(())
    }

    /// Assemble and reduce.
    pub fn assemble(&self) -> Result<AssembledBeam> {
        self.validate()?;
        let nd = 2 * self.n_nodes();
        let mut k = Mat::<f64>::zeros(nd, nd);
        let mut m = Mat::<f64>::zeros(nd, nd);
        for (e, el) in self.elements.iter().enumerate() {
            let ke = element_stiffness(el);
            let me = match self.mass {
                MassFormulation::Consistent => element_mass_consistent(el),
                MassFormulation::Lumped => element_mass_lumped(el),
            };
            for a in 0..4 {
                for b in 0..4 {
                    k[(2 * e + a, 2 * e + b)] += ke[a][b];
                    m[(2 * e + a, 2 * e + b)] += me[a][b];
                }
            }
        }
        let mut fixed = vec![false; nd];
        for s in &self.supports {
            match s.kind {
                SupportKind::Hinge | SupportKind::Roller => fixed[2 * s.node] = true,
                SupportKind::Clamped => {
                    fixed[2 * s.node] = true;
                    fixed[2 * s.node + 1] = true;
                }
                SupportKind::Spring { kv, kr } => {
                    k[(2 * s.node, 2 * s.node)] += kv;
                    k[(2 * s.node + 1, 2 * s.node + 1)] += kr;
                }
            }
        }
        for p in &self.point_masses {
            m[(2 * p.node, 2 * p.node)] += p.mass;
            m[(2 * p.node + 1, 2 * p.node + 1)] += p.rotary_inertia;
        }
        let mut map = vec![None; nd];
        let mut free = Vec::new();
        for (g, f) in fixed.iter().enumerate() {
            if !f {
                map[g] = Some(free.len());
                free.push(g);
            }
        }
        let nf = free.len();
        let kr = Mat::from_fn(nf, nf, |i, j| k[(free[i], free[j])]);
        let mr = Mat::from_fn(nf, nf, |i, j| m[(free[i], free[j])]);
        Ok(AssembledBeam { k: kr, m: mr, map, node_x: self.node_x() })
    }
}

/// Element stiffness matrix (see module docs).
pub fn element_stiffness(e: &Element) -> [[f64; 4]; 4] {
    let l = e.length;
    let c = e.ei / (l * l * l);
    [
        [12.0 * c, 6.0 * l * c, -12.0 * c, 6.0 * l * c],
        [6.0 * l * c, 4.0 * l * l * c, -6.0 * l * c, 2.0 * l * l * c],
        [-12.0 * c, -6.0 * l * c, 12.0 * c, -6.0 * l * c],
        [6.0 * l * c, 2.0 * l * l * c, -6.0 * l * c, 4.0 * l * l * c],
    ]
}

/// Consistent element mass matrix.
pub fn element_mass_consistent(e: &Element) -> [[f64; 4]; 4] {
    let l = e.length;
    let c = e.mass_per_length * l / 420.0;
    [
        [156.0 * c, 22.0 * l * c, 54.0 * c, -13.0 * l * c],
        [22.0 * l * c, 4.0 * l * l * c, 13.0 * l * c, -3.0 * l * l * c],
        [54.0 * c, 13.0 * l * c, 156.0 * c, -22.0 * l * c],
        [-13.0 * l * c, -3.0 * l * l * c, -22.0 * l * c, 4.0 * l * l * c],
    ]
}

/// HRZ-lumped element mass matrix.
pub fn element_mass_lumped(e: &Element) -> [[f64; 4]; 4] {
    let l = e.length;
    let mt = e.mass_per_length * l / 2.0;
    let mr = e.mass_per_length * l * l * l / 78.0;
    [[mt, 0.0, 0.0, 0.0], [0.0, mr, 0.0, 0.0], [0.0, 0.0, mt, 0.0], [0.0, 0.0, 0.0, mr]]
}

/// Reduced (constraints eliminated) beam matrices.
#[derive(Debug, Clone)]
pub struct AssembledBeam {
    /// Reduced stiffness matrix (N/m, N, N·m).
    pub k: Mat<f64>,
    /// Reduced mass matrix.
    pub m: Mat<f64>,
    /// Global DOF (2·node + {0: w, 1: θ}) → reduced index, `None` if constrained.
    pub map: Vec<Option<usize>>,
    /// Node abscissae (m).
    pub node_x: Vec<f64>,
}

impl AssembledBeam {
    /// Number of free DOFs.
    pub fn n_dof(&self) -> usize {
        self.k.nrows()
    }

    /// Span (m).
    pub fn span(&self) -> f64 {
        *self.node_x.last().expect("at least one element")
    }

    /// The vector that maps a unit downward force at `x` to reduced nodal loads (the seed's `yᵢ(t)`);
    /// by reciprocity it also interpolates the deflection at `x` from the nodal DOFs. Returns the
    /// non-zero entries as (reduced index, weight); empty when `x` is off the beam.
    pub fn load_vector(&self, x: f64) -> Vec<(usize, f64)> {
        let mut out = Vec::with_capacity(4);
        if let Some((e, xi, l)) = shape::locate(&self.node_x, x) {
            let n = shape::hermite(xi, l);
            for (a, w) in n.iter().enumerate() {
                if let Some(r) = self.map[2 * e + a] {
                    out.push((r, *w));
                }
            }
        }
        out
    }

    /// Reduced index of the deflection DOF at a node, if free.
    pub fn w_dof(&self, node: usize) -> Option<usize> {
        self.map.get(2 * node).copied().flatten()
    }

    /// Reduced index of the rotation DOF at a node, if free.
    pub fn theta_dof(&self, node: usize) -> Option<usize> {
        self.map.get(2 * node + 1).copied().flatten()
    }
}
