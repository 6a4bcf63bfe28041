//! The 6-DOF-per-node 3D beam element (12 × 12), from first principles.
//!
//! Local DOFs per node: `(u, v, w, θx, θy, θz)` with u along the member, v along local y, w along
//! local z; right-handed rotations. Node i's DOFs are 0..6, node j's 6..12.
//!
//! **Stiffness.** Axial `EA/L·[1 −1; −1 1]` on (u₁, u₂); torsion `GJ/L·[1 −1; −1 1]` on (θx₁, θx₂).
//! Bending in the x–y plane (v, θz = dv/dx) with `I_z`, and in the x–z plane (w, θy = −dw/dx) with
//! `I_y`. For a Timoshenko element the exact two-node solution of the homogeneous Timoshenko
//! equations (cubic deflection, shear strain constant) gives, with `Φ = 12EI/(κGA L²)` (`κA` the shear
//! area), in the x–y plane
//! ```text
//!            EI_z      ⎡ 12    6L        −12   6L       ⎤
//! K_b = ───────────── ⎢ 6L   (4+Φ)L²   −6L   (2−Φ)L²  ⎥   on (v₁, θz₁, v₂, θz₂)
//!       (1+Φ) L³       ⎢ −12  −6L        12   −6L      ⎥
//!                      ⎣ 6L   (2−Φ)L²   −6L   (4+Φ)L²  ⎦
//! ```
//! and Φ = 0 is Euler–Bernoulli. In the x–z plane the coupling terms change sign (θy = −dw/dx).
//! Derivation: the deflection satisfies v'''' = 0 with v' − θ = γ, EI θ' = M, κGA γ = V; imposing unit
//! end displacements and rotations gives the columns above.
//!
//! **Mass.** Consistent: linear shape functions for u and θx (`ρAL/6·[2 1; 1 2]`, torsion with the
//! polar inertia `ρ(I_y + I_z)`), cubic Hermite for bending (`ρAL/420·[156 22L 54 −13L; …]`); the shear
//! correction of the mass is neglected (it is second order in h/L). Lumped: HRZ — the diagonal of the
//! consistent matrix scaled so that each translation carries the element mass ρAL and each torsion
//! the polar inertia; the bending rotations keep their (small, positive) scaled diagonal terms so
//! that M stays positive definite. Non-structural mass per metre adds to the translational terms only.
//!
//! **Transformation.** `R` has the local axes as rows; `K_global = Tᵀ K_local T` with T = diag(R, R, R, R).
//!
//! **Stresses.** With the element end forces `f = K_local d` (forces on the element), the internal
//! forces at ξ = s/L are N = f₆ (= −f₀), M_y(ξ) = −f₄(1−ξ) + f₁₀ξ, M_z(ξ) = −f₅(1−ξ) + f₁₁ξ (exact for a
//! member without span loads), and the normal stress at fibre (y, z) is
//! `σ = N/A + M_y z/I_y − M_z y/I_z` (tension positive).
//!
//! **Semi-rigid ends (joint fixity).** A riveted gusset joint is neither a pin nor a rigid joint.
//! Each bending rotation at a member end may be connected to its node through a rotational spring
//! of stiffness k instead of rigidly: the element's own end rotation becomes an internal DOF θ′,
//! tied to the node's rotation θ by the energy ½k(θ − θ′)². With the external DOFs `e` and the
//! internal ones `i` the augmented stiffness is `[K_ee K_ei; K_ie K_ii]`, and the internal DOFs,
//! which carry no load, are condensed statically: `K_c = K_ee − K_ei K_ii⁻¹ K_ie`, exact for the
//! statics. The mass is reduced with the same transformation `T = [I; −K_ii⁻¹ K_ie]`,
//! `M_c = Tᵀ M_aug T` (Guyan within the element; the internal rotations' own inertia is tiny).
//! k = 0 is a full release (a pin in that plane), k = ∞ the rigid joint (no condensation). The
//! end forces `K_c d` are the member's end forces (the spring passes the end moment on), so the
//! stress recovery of the module needs nothing else. The engineer's measure is the **fixity
//! factor** `r = 1/(1 + 3EI/(kL))` of the member of length L (Monforton & Wu, 1963): 0 pinned,
//! 1 rigid, `k = 3EI·r/(L(1 − r))`; [`crate::assemble`] converts.
use crate::model::{Section, Theory};

/// Element properties needed for the matrices.
#[derive(Debug, Clone, Copy)]
pub struct Props {
    /// Young's modulus.
    pub e: f64,
    /// Shear modulus.
    pub g: f64,
    /// Area.
    pub a: f64,
    /// I about local y.
    pub iy: f64,
    /// I about local z.
    pub iz: f64,
    /// Torsion constant.
    pub j: f64,
    /// Φ for bending in x–y (uses Asy).
    pub phi_y: f64,
    /// Φ for bending in x–z (uses Asz).
    pub phi_z: f64,
    /// Mass per length (structural + added).
    pub mu: f64,
    /// Polar mass moment per length ρ(Iy+Iz).
    pub mu_polar: f64,
}

impl Props {
    /// Properties of a section with the given material, density, added mass, theory and length.
    pub fn new(sec: &Section, e: f64, g: f64, rho: f64, added: f64, theory: Theory, l: f64) -> Self {
        let (phi_y, phi_z) = match theory {
            Theory::EulerBernoulli => (0.0, 0.0),
            Theory::Timoshenko => {
                (sec.asy.map_or(0.0, |a| 12.0 * e * sec.iz / (g * a * l * l)), sec.asz.map_or(0.0, |a| 12.0 * e * sec.iy / (g * a * l * l)))
            }
        };
        Props { e, g, a: sec.a, iy: sec.iy, iz: sec.iz, j: sec.j, phi_y, phi_z, mu: rho * sec.a + added, mu_polar: rho * (sec.iy + sec.iz) }
    }
}

/// 12 × 12 matrix, row-major.
pub type M12 = [[f64; 12]; 12];

fn bending(k: &mut M12, d: [usize; 4], ei: f64, l: f64, phi: f64, sgn: f64) {
    let c = ei / ((1.0 + phi) * l * l * l);
    let s = sgn;
    let m = [
        [12.0, s * 6.0 * l, -12.0, s * 6.0 * l],
        [s * 6.0 * l, (4.0 + phi) * l * l, -s * 6.0 * l, (2.0 - phi) * l * l],
        [-12.0, -s * 6.0 * l, 12.0, -s * 6.0 * l],
        [s * 6.0 * l, (2.0 - phi) * l * l, -s * 6.0 * l, (4.0 + phi) * l * l],
    ];
    for r in 0..4 {
        for cc in 0..4 {
            k[d[r]][d[cc]] += c * m[r][cc];
        }
    }
}

/// Local stiffness (see module docs).
pub fn local_stiffness(p: &Props, l: f64) -> M12 {
    let mut k = [[0.0; 12]; 12];
    let ea = p.e * p.a / l;
    let gj = p.g * p.j / l;
    for (i, j, v) in [(0, 0, ea), (0, 6, -ea), (6, 0, -ea), (6, 6, ea), (3, 3, gj), (3, 9, -gj), (9, 3, -gj), (9, 9, gj)] {
        k[i][j] += v;
    }
    bending(&mut k, [1, 5, 7, 11], p.e * p.iz, l, p.phi_y, 1.0);
    bending(&mut k, [2, 4, 8, 10], p.e * p.iy, l, p.phi_z, -1.0);
    k
}

fn bending_mass(m: &mut M12, d: [usize; 4], mu: f64, l: f64, sgn: f64) {
    let c = mu * l / 420.0;
    let s = sgn;
    let b = [
        [156.0, s * 22.0 * l, 54.0, -s * 13.0 * l],
        [s * 22.0 * l, 4.0 * l * l, s * 13.0 * l, -3.0 * l * l],
        [54.0, s * 13.0 * l, 156.0, -s * 22.0 * l],
        [-s * 13.0 * l, -3.0 * l * l, -s * 22.0 * l, 4.0 * l * l],
    ];
    for r in 0..4 {
        for cc in 0..4 {
            m[d[r]][d[cc]] += c * b[r][cc];
        }
    }
}

/// Local consistent mass (see module docs).
pub fn local_consistent_mass(p: &Props, l: f64) -> M12 {
    let mut m = [[0.0; 12]; 12];
    let ma = p.mu * l / 6.0;
    let mt = p.mu_polar * l / 6.0;
    for (i, j, v) in
        [(0, 0, 2.0 * ma), (0, 6, ma), (6, 0, ma), (6, 6, 2.0 * ma), (3, 3, 2.0 * mt), (3, 9, mt), (9, 3, mt), (9, 9, 2.0 * mt)]
    {
        m[i][j] += v;
    }
    bending_mass(&mut m, [1, 5, 7, 11], p.mu, l, 1.0);
    bending_mass(&mut m, [2, 4, 8, 10], p.mu, l, -1.0);
    m
}

/// Local HRZ-lumped mass (see module docs).
pub fn local_lumped_mass(p: &Props, l: f64) -> M12 {
    let c = local_consistent_mass(p, l);
    let mut m = [[0.0; 12]; 12];
    let total = p.mu * l;
    // translations: each direction's diagonal sums to the element mass
    for dirs in [[0usize, 6], [1, 7], [2, 8]] {
        let s: f64 = dirs.iter().map(|&i| c[i][i]).sum();
        for &i in &dirs {
            m[i][i] = c[i][i] * total / s;
        }
    }
    // torsion: polar inertia
    let st = c[3][3] + c[9][9];
    for i in [3, 9] {
        m[i][i] = if st > 0.0 { c[i][i] * p.mu_polar * l / st } else { 0.0 };
    }
    // bending rotations: same scale as the matching translations (HRZ)
    let (dv, dw) = (c[1][1] + c[7][7], c[2][2] + c[8][8]);
    let sv = if dv > 0.0 { total / dv } else { 0.0 };
    let sw = if dw > 0.0 { total / dw } else { 0.0 };
    for i in [5, 11] {
        m[i][i] = c[i][i] * sv;
    }
    for i in [4, 10] {
        m[i][i] = c[i][i] * sw;
    }
    m
}

/// The local bending rotation DOFs that may be released: θy, θz at node i, then at node j.
pub const END_ROTATIONS: [usize; 4] = [4, 5, 10, 11];

/// Condense rotational end springs (module docs): `springs[k]` (N m/rad) connects DOF
/// [`END_ROTATIONS`]`[k]` to the element, `f64::INFINITY` meaning rigid. Returns the condensed
/// stiffness and mass; the inputs unchanged when every end is rigid.
pub fn with_end_springs(k: &M12, m: &M12, springs: &[f64; 4]) -> (M12, M12) {
    let released: Vec<(usize, f64)> =
        END_ROTATIONS.iter().zip(springs).filter(|(_, s)| s.is_finite()).map(|(&d, &s)| (d, s.max(0.0))).collect();
    if released.is_empty() {
        return (*k, *m);
    }
    let n = released.len();
    // index of each element DOF in the augmented system (12 + n)
    let mut at: [usize; 12] = std::array::from_fn(|i| i);
    for (j, &(d, _)) in released.iter().enumerate() {
        at[d] = 12 + j;
    }
    let size = 12 + n;
    let mut ka = vec![vec![0.0; size]; size];
    let mut ma = vec![vec![0.0; size]; size];
    for a in 0..12 {
        for b in 0..12 {
            ka[at[a]][at[b]] += k[a][b];
            ma[at[a]][at[b]] += m[a][b];
        }
    }
    for (j, &(d, s)) in released.iter().enumerate() {
        let q = 12 + j;
        ka[d][d] += s;
        ka[q][q] += s;
        ka[d][q] -= s;
        ka[q][d] -= s;
    }
    let g = condensation(&ka, n);
    // T = [I; G]: A_c = Tᵀ A_aug T
    let reduce = |a: &Vec<Vec<f64>>| {
        let mut at_ = [[0.0; 12]; 12];
        for r in 0..12 {
            for c in 0..12 {
                let mut v = a[r][c];
                for q in 0..n {
                    v += a[r][12 + q] * g[q][c] + g[q][r] * a[12 + q][c];
                    for s in 0..n {
                        v += g[q][r] * a[12 + q][12 + s] * g[s][c];
                    }
                }
                at_[r][c] = v;
            }
        }
        // symmetric by construction; remove round-off asymmetry
        for r in 0..12 {
            for c in r + 1..12 {
                let v = 0.5 * (at_[r][c] + at_[c][r]);
                at_[r][c] = v;
                at_[c][r] = v;
            }
        }
        at_
    };
    (reduce(&ka), reduce(&ma))
}

/// `G = −K_ii⁻¹ K_ie` (n × 12) of an augmented matrix whose last `n` DOFs are internal, by
/// Gauss–Jordan with partial pivoting on the small SPD block.
fn condensation(ka: &[Vec<f64>], n: usize) -> Vec<Vec<f64>> {
    let mut kii: Vec<Vec<f64>> = (0..n).map(|r| (0..n).map(|c| ka[12 + r][12 + c]).collect()).collect();
    let mut g: Vec<Vec<f64>> = (0..n).map(|r| (0..12).map(|c| -ka[12 + r][c]).collect()).collect();
    for p in 0..n {
        let piv = (p..n).max_by(|&a, &b| kii[a][p].abs().total_cmp(&kii[b][p].abs())).unwrap_or(p);
        kii.swap(p, piv);
        g.swap(p, piv);
        let d = kii[p][p];
        for c in 0..n {
            kii[p][c] /= d;
        }
        for c in 0..12 {
            g[p][c] /= d;
        }
        for r in 0..n {
            if r != p {
                let f = kii[r][p];
                for c in 0..n {
                    kii[r][c] -= f * kii[p][c];
                }
                for c in 0..12 {
                    g[r][c] -= f * g[p][c];
                }
            }
        }
    }
    g
}

/// Rotational spring (N m/rad) of a fixity factor `r` (module docs) for a member of bending
/// stiffness `ei` and length `l`: ∞ for r ≥ 1, 0 for r ≤ 0.
pub fn fixity_spring(r: f64, ei: f64, l: f64) -> f64 {
    if r >= 1.0 {
        f64::INFINITY
    } else if r <= 0.0 {
        0.0
    } else {
        3.0 * ei * r / (l * (1.0 - r))
    }
}

/// Rotation matrix (rows = local axes in global coordinates) of a member from `a` to `b` with an
/// optional reference vector (see [`crate::model`]). Returns `None` when the reference is parallel
/// to the member.
pub fn rotation(a: [f64; 3], b: [f64; 3], reference: Option<[f64; 3]>) -> Option<[[f64; 3]; 3]> {
    let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let l = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
    let ex = [d[0] / l, d[1] / l, d[2] / l];
    let r = reference.unwrap_or(if ex[2].abs() > 0.999 { [1.0, 0.0, 0.0] } else { [0.0, 0.0, 1.0] });
    let rn = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
    let dot = (r[0] * ex[0] + r[1] * ex[1] + r[2] * ex[2]) / rn;
    let mut ez = [r[0] / rn - dot * ex[0], r[1] / rn - dot * ex[1], r[2] / rn - dot * ex[2]];
    let nz = (ez[0] * ez[0] + ez[1] * ez[1] + ez[2] * ez[2]).sqrt();
    if nz < 1e-6 {
        return None;
    }
    for c in &mut ez {
        *c /= nz;
    }
    // ey = ez × ex
    let ey = [ez[1] * ex[2] - ez[2] * ex[1], ez[2] * ex[0] - ez[0] * ex[2], ez[0] * ex[1] - ez[1] * ex[0]];
    Some([ex, ey, ez])
}

/// `Tᵀ A T` with T = diag(R, R, R, R).
pub fn to_global(a: &M12, r: &[[f64; 3]; 3]) -> M12 {
    // B = A T
    let mut b = [[0.0; 12]; 12];
    for i in 0..12 {
        for blk in 0..4 {
            for c in 0..3 {
                let mut s = 0.0;
                for k in 0..3 {
                    s += a[i][3 * blk + k] * r[k][c];
                }
                b[i][3 * blk + c] = s;
            }
        }
    }
    let mut g = [[0.0; 12]; 12];
    for blk in 0..4 {
        for rr in 0..3 {
            for j in 0..12 {
                let mut s = 0.0;
                for k in 0..3 {
                    s += r[k][rr] * b[3 * blk + k][j];
                }
                g[3 * blk + rr][j] = s;
            }
        }
    }
    g
}

/// Local DOFs from global: d_local = T d_global.
pub fn to_local(d: &[f64; 12], r: &[[f64; 3]; 3]) -> [f64; 12] {
    let mut o = [0.0; 12];
    for blk in 0..4 {
        for i in 0..3 {
            o[3 * blk + i] = (0..3).map(|k| r[i][k] * d[3 * blk + k]).sum();
        }
    }
    o
}

/// Normal stress at (ξ, fibre y, fibre z) from local end forces `f` (see module docs).
pub fn normal_stress(f: &[f64; 12], sec: &Section, xi: f64, y: f64, z: f64) -> f64 {
    let n = f[6];
    let my = -f[4] * (1.0 - xi) + f[10] * xi;
    let mz = -f[5] * (1.0 - xi) + f[11] * xi;
    n / sec.a + my * z / sec.iy - mz * y / sec.iz
}

#[cfg(test)]
mod tests {
    use super::*;

    fn props() -> Props {
        let s = Section {
            name: "s".into(),
            a: 0.01,
            iy: 2e-4,
            iz: 1e-4,
            j: 5e-5,
            iw: 0.0,
            asy: Some(0.004),
            asz: Some(0.006),
            fibres: vec![],
            shape: crate::model::Shape::Generic { wall: crate::model::Wall::Closed },
            plates: None,
        };
        Props::new(&s, 2e11, 8e10, 7850.0, 10.0, Theory::Timoshenko, 2.0)
    }

    /// The six rigid-body motions of an element of length `l` (translations; rotations about
    /// node i: v₂ = Lθz, w₂ = −Lθy) produce no force beyond round-off of `scale`.
    fn assert_rigid_body_modes_free(k: &M12, l: f64, scale: f64) {
        let rigid: [[f64; 12]; 6] = [
            [1., 0., 0., 0., 0., 0., 1., 0., 0., 0., 0., 0.],
            [0., 1., 0., 0., 0., 0., 0., 1., 0., 0., 0., 0.],
            [0., 0., 1., 0., 0., 0., 0., 0., 1., 0., 0., 0.],
            [0., 0., 0., 1., 0., 0., 0., 0., 0., 1., 0., 0.],
            [0., 0., 0., 0., 0., 1., 0., l, 0., 0., 0., 1.],
            [0., 0., 0., 0., 1., 0., 0., 0., -l, 0., 1., 0.],
        ];
        for d in rigid {
            for i in 0..12 {
                let f: f64 = (0..12).map(|j| k[i][j] * d[j]).sum();
                assert!(f.abs() < 1e-6 * scale, "rigid-body force {f} at {i}");
            }
        }
    }

    #[test]
    fn symmetric_and_rigid_body_modes_free_of_strain() {
        let p = props();
        let r = rotation([0.0, 0.0, 0.0], [1.2, 0.7, 1.5], None).unwrap();
        let k = to_global(&local_stiffness(&p, 2.0), &r);
        let m = to_global(&local_consistent_mass(&p, 2.0), &r);
        for i in 0..12 {
            for j in 0..12 {
                assert!((k[i][j] - k[j][i]).abs() <= 1e-9 * k[i][i].abs().max(k[j][j].abs()));
                assert!((m[i][j] - m[j][i]).abs() <= 1e-12 * m[i][i].abs().max(1.0));
            }
        }
        // the same rigid-body checks on the local element: translations and rotations about the node i
        let kl = local_stiffness(&p, 2.0);
        let l = 2.0;
        assert_rigid_body_modes_free(&kl, l, kl[1][1]);
    }

    #[test]
    fn lumped_mass_keeps_the_element_mass() {
        let p = props();
        let m = local_lumped_mass(&p, 2.0);
        assert!((m[0][0] + m[6][6] - p.mu * 2.0).abs() < 1e-12 * p.mu);
        assert!((m[2][2] + m[8][8] - p.mu * 2.0).abs() < 1e-12 * p.mu);
        for (i, row) in m.iter().enumerate() {
            assert!(row[i] > 0.0);
        }
        let c = local_consistent_mass(&p, 2.0);
        let total: f64 = [0, 6].iter().flat_map(|&i| [0, 6].map(|j| c[i][j])).sum();
        assert!((total - p.mu * 2.0).abs() < 1e-9);
    }

    #[test]
    fn end_springs_keep_symmetry_rigid_body_modes_and_limits() {
        let p = props();
        let l = 2.0;
        let (k, m) = (local_stiffness(&p, l), local_consistent_mass(&p, l));
        // rigid: unchanged
        let (k1, m1) = with_end_springs(&k, &m, &[f64::INFINITY; 4]);
        assert_eq!(k1, k);
        assert_eq!(m1, m);
        // a very stiff spring tends to the rigid element
        let (k2, _) = with_end_springs(&k, &m, &[1e6 * p.e * p.iy / l; 4]);
        for i in 0..12 {
            for j in 0..12 {
                assert!((k2[i][j] - k[i][j]).abs() <= 1e-5 * k[i][i].abs().max(k[j][j].abs()), "{i},{j}");
            }
        }
        // half-fixed at i in both planes, pinned at j about z only
        let springs = [fixity_spring(0.5, p.e * p.iy, l), fixity_spring(0.5, p.e * p.iz, l), f64::INFINITY, 0.0];
        let (kc, mc) = with_end_springs(&k, &m, &springs);
        assert_rigid_body_modes_free(&kc, l, k[1][1]);
        for i in 0..12 {
            for j in 0..12 {
                assert_eq!(kc[i][j], kc[j][i]);
                assert_eq!(mc[i][j], mc[j][i]);
            }
        }
        // the pinned end carries no moment about z whatever the displacements
        for c in 0..12 {
            assert!(kc[11][c].abs() < 1e-9 * k[1][1], "moment at a pin: {}", kc[11][c]);
        }
        // positive semi-definite: xᵀKx ≥ 0 for a spread of vectors; mass keeps the element mass
        for s in 0..50u32 {
            let x: [f64; 12] = std::array::from_fn(|i| ((i as f64 + 1.0) * (s as f64 + 0.37)).sin());
            let e: f64 = (0..12).map(|i| (0..12).map(|j| x[i] * kc[i][j] * x[j]).sum::<f64>()).sum();
            assert!(e >= -1e-9 * k[1][1]);
        }
        let total: f64 = [0, 6].iter().flat_map(|&i| [0, 6].map(|j| mc[i][j])).sum();
        assert!((total - p.mu * l).abs() < 1e-9);
    }
}
