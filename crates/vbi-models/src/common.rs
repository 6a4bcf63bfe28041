//! What the bridge and the train model share besides sub-stepping ([`crate::substep`]): the
//! header of their state payloads and reading a run of the variable table.
use vbi_fmi_export::{StateError, StateReader, StateWriter};

/// Write the payload header: layout version and the initialized flag.
pub(crate) fn write_header(w: &mut StateWriter, version: u32, initialized: bool) {
    w.u32(version);
    w.u32(initialized as u32);
}

/// Read the payload header written by [`write_header`]: checks the version, returns the
/// initialized flag.
pub(crate) fn read_header(r: &mut StateReader, model: &'static str, version: u32) -> Result<bool, StateError> {
    let found = r.u32()?;
    if found != version {
        return Err(StateError::Version { model, found, expected: version });
    }
    match r.u32()? {
        0 => Ok(false),
        1 => Ok(true),
        v => Err(StateError::Invalid { model, field: "initialized flag", value: v.to_string(), reason: "must be 0 or 1" }),
    }
}

/// Copy the run `first, first + 1, …` of the variable table into `out`.
pub(crate) fn read_range(v: &[f64], first: u32, out: &mut [f64]) {
    let f = first as usize;
    out.copy_from_slice(&v[f..f + out.len()]);
}

/// `(φ·a, φ·b, φ·c)` over the shortest of the four slices, summed in four interleaved lanes
/// (independent chains the compiler can keep in vector registers; one sequential chain per
/// product waits on every addition). The lanes change the order of the additions only: the
/// result differs from the sequential sum by round-off (relative ~1e-16 per term).
pub(crate) fn dot3(phi: &[f64], a: &[f64], b: &[f64], c: &[f64]) -> (f64, f64, f64) {
    let n = phi.len().min(a.len()).min(b.len()).min(c.len());
    let (phi, a, b, c) = (&phi[..n], &a[..n], &b[..n], &c[..n]);
    let (mut sa, mut sb, mut sc) = ([0.0f64; 4], [0.0f64; 4], [0.0f64; 4]);
    let body = n - n % 4;
    for k in (0..body).step_by(4) {
        for l in 0..4 {
            let p = phi[k + l];
            sa[l] += p * a[k + l];
            sb[l] += p * b[k + l];
            sc[l] += p * c[k + l];
        }
    }
    let sum = |s: [f64; 4]| (s[0] + s[1]) + (s[2] + s[3]);
    let (mut ra, mut rb, mut rc) = (sum(sa), sum(sb), sum(sc));
    for k in body..n {
        ra += phi[k] * a[k];
        rb += phi[k] * b[k];
        rc += phi[k] * c[k];
    }
    (ra, rb, rc)
}

#[cfg(test)]
mod dot_tests {
    use super::dot3;

    #[test]
    fn the_interleaved_products_equal_the_sequential_ones_to_round_off() {
        for n in [0usize, 1, 3, 4, 5, 179, 180] {
            let phi: Vec<f64> = (0..n).map(|k| (0.37 * k as f64).sin()).collect();
            let a: Vec<f64> = (0..n).map(|k| 1.0 / (1.0 + k as f64)).collect();
            let b: Vec<f64> = (0..n).map(|k| (k as f64).sqrt() - 3.0).collect();
            let c: Vec<f64> = (0..n).map(|k| (-0.1 * k as f64).exp()).collect();
            let seq = |v: &[f64]| phi.iter().zip(v).map(|(p, x)| p * x).sum::<f64>();
            let scale = |v: &[f64]| phi.iter().zip(v).map(|(p, x)| (p * x).abs()).sum::<f64>();
            let (ra, rb, rc) = dot3(&phi, &a, &b, &c);
            for (r, v) in [(ra, &a), (rb, &b), (rc, &c)] {
                assert!((r - seq(v)).abs() <= 4.0 * f64::EPSILON * n as f64 * scale(v), "n = {n}: {r} against {}", seq(v));
            }
        }
    }
}
