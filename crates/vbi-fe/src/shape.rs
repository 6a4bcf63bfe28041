//! Hermite shape functions and equivalent nodal loads of a point force.
//!
//! On an element of length `L` with local coordinate `ξ = a/L ∈ [0, 1]` (a = distance from the left
//! node, b = L − a), the deflection is `w = N₁w₁ + N₂θ₁ + N₃w₂ + N₄θ₂` with `θ = dw/dx`:
//!
//! ```text
//!   N₁ = 1 − 3ξ² + 2ξ³        N₂ = L (ξ − 2ξ² + ξ³)
//!   N₃ = 3ξ² − 2ξ³            N₄ = L (−ξ² + ξ³)
//! ```
//!
//! These are the cubics with unit value / unit slope at one end and zero value and slope at the
//! other. The seed's eqs. 4.16–4.19 print the rotational ones garbled (4.18 has a spurious `−x` and a
//! wrong power of L, and a sign convention with θ = −dw/dx); the above follow from the definition.
//!
//! The work-equivalent nodal loads of a force `P` at `a` are `P·Nᵢ`:
//! `V_A = P b²(L + 2a)/L³`, `M_A = P a b²/L²`, `V_B = P a²(L + 2b)/L³`, `M_B = −P a² b/L²`
//! (the seed's eqs. 3.1/3.3 print `+ (1 + 2a/L)` where a product is meant). `V_A + V_B = P` and the
//! moments balance: `M_A + M_B + V_B L = P a`.

/// The four Hermite functions at `xi ∈ [0,1]` on an element of length `l`.
pub fn hermite(xi: f64, l: f64) -> [f64; 4] {
    let x2 = xi * xi;
    let x3 = x2 * xi;
    [1.0 - 3.0 * x2 + 2.0 * x3, l * (xi - 2.0 * x2 + x3), 3.0 * x2 - 2.0 * x3, l * (-x2 + x3)]
}

/// First derivative d/dx of the Hermite functions (slope interpolation).
pub fn hermite_dx(xi: f64, l: f64) -> [f64; 4] {
    let x2 = xi * xi;
    [(-6.0 * xi + 6.0 * x2) / l, 1.0 - 4.0 * xi + 3.0 * x2, (6.0 * xi - 6.0 * x2) / l, -2.0 * xi + 3.0 * x2]
}

/// Second derivative d²/dx² of the Hermite functions (curvature, linear in an element).
pub fn hermite_dxx(xi: f64, l: f64) -> [f64; 4] {
    [(-6.0 + 12.0 * xi) / (l * l), (-4.0 + 6.0 * xi) / l, (6.0 - 12.0 * xi) / (l * l), (-2.0 + 6.0 * xi) / l]
}

/// Equivalent nodal loads `[V_A, M_A, V_B, M_B]` of a force `p` at distance `a` from the left node
/// of an element of length `l`.
pub fn nodal_loads(p: f64, a: f64, l: f64) -> [f64; 4] {
    let n = hermite(a / l, l);
    [p * n[0], p * n[1], p * n[2], p * n[3]]
}

/// Locate `x` on a sorted list of node abscissae: `(element, ξ, element length)`, or `None` when
/// `x` is outside `[x₀, x_last]` (or not finite). A point exactly on an interior node belongs to
/// the element on its right (the result is the same either way, the functions being continuous).
pub fn locate(nodes: &[f64], x: f64) -> Option<(usize, f64, f64)> {
    let n = nodes.len();
    if n < 2 || !x.is_finite() || x < nodes[0] || x > nodes[n - 1] {
        return None;
    }
    // partition_point: first node strictly greater than x
    let j = nodes.partition_point(|&v| v <= x);
    let e = if j >= n { n - 2 } else { j.saturating_sub(1) };
    let l = nodes[e + 1] - nodes[e];
    let xi = ((x - nodes[e]) / l).clamp(0.0, 1.0);
    Some((e, xi, l))
}

/// [`locate`] starting from a guess `hint` of the element (e.g. where the same point was a moment
/// ago): O(1) when the guess is right, and always the same result as [`locate`]. `hint` is
/// updated to the element found.
pub fn locate_near(nodes: &[f64], x: f64, hint: &mut usize) -> Option<(usize, f64, f64)> {
    let n = nodes.len();
    let e = *hint;
    // the element locate() would choose: nodes[e] <= x < nodes[e+1], or x on the last node
    if e + 1 < n && nodes[e] <= x && (x < nodes[e + 1] || (e + 2 == n && x <= nodes[e + 1])) {
        let l = nodes[e + 1] - nodes[e];
        return Some((e, ((x - nodes[e]) / l).clamp(0.0, 1.0), l));
    }
    let r = locate(nodes, x);
    if let Some((e, _, _)) = r {
        *hint = e;
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn locate_near_equals_locate_for_any_hint() {
        let nodes = [0.0, 1.5, 2.0, 4.0, 7.25];
        let xs = [-1.0, 0.0, 0.3, 1.5, 1.7, 2.0, 3.999, 4.0, 5.0, 7.25, 7.3, f64::NAN];
        for &x in &xs {
            for h0 in 0..6 {
                let mut h = h0;
                let (a, b) = (locate(&nodes, x), locate_near(&nodes, x, &mut h));
                assert_eq!(format!("{a:?}"), format!("{b:?}"), "x = {x}, hint {h0}");
            }
        }
    }

    #[test]
    fn nodal_loads_match_corrected_closed_forms() {
        let (p, l) = (1000.0, 4.0);
        for a in [0.0, 0.3, 1.0, 2.0, 3.7, 4.0] {
            let b = l - a;
            let [va, ma, vb, mb] = nodal_loads(p, a, l);
            assert!((va - p * b * b * (l + 2.0 * a) / l.powi(3)).abs() < 1e-9);
            assert!((ma - p * a * b * b / (l * l)).abs() < 1e-9);
            assert!((vb - p * a * a * (l + 2.0 * b) / l.powi(3)).abs() < 1e-9);
            assert!((mb + p * a * a * b / (l * l)).abs() < 1e-9);
            // equilibrium of forces and of moments about the left node
            assert!((va + vb - p).abs() < 1e-9);
            assert!((ma + mb + vb * l - p * a).abs() < 1e-9);
        }
    }

    #[test]
    fn hermite_derivative_is_consistent() {
        let l = 2.5;
        for xi in [0.1, 0.4, 0.77] {
            let h = 1e-6;
            let d = hermite_dx(xi, l);
            let (p, m) = (hermite(xi + h, l), hermite(xi - h, l));
            for i in 0..4 {
                let fd = (p[i] - m[i]) / (2.0 * h * l);
                assert!((fd - d[i]).abs() < 1e-6, "{i}: {fd} vs {}", d[i]);
            }
        }
    }

    #[test]
    fn locate_finds_elements() {
        let nodes = [0.0, 1.0, 2.0, 4.0];
        assert_eq!(locate(&nodes, -0.1), None);
        assert_eq!(locate(&nodes, 4.1), None);
        assert_eq!(locate(&nodes, f64::NAN), None);
        assert_eq!(locate(&nodes, 0.0), Some((0, 0.0, 1.0)));
        assert_eq!(locate(&nodes, 1.5), Some((1, 0.5, 1.0)));
        assert_eq!(locate(&nodes, 4.0), Some((2, 1.0, 2.0)));
        assert_eq!(locate(&nodes, 3.0), Some((2, 0.5, 2.0)));
    }
}
