//! Track irregularities: a vertical rail profile `r(x)` that the wheels follow on top of the rail's
//! deflection.
//!
//! ## Where it enters (the wheel–rail contact law)
//! The wheelset under axle i rides on the deflected rail *plus* the profile (positive downward, a
//! dip is `r > 0`): `z_w,i = zᵢ + r(xᵢ)`, and with `xᵢ = x₀ + v t − offsetᵢ` its velocity and
//! acceleration are `ż_w,i = vzᵢ + v r′(xᵢ)`, `z̈_w,i = azᵢ + v² r″(xᵢ)`. So everywhere the vehicle
//! formulation uses `(zᵢ, vzᵢ, azᵢ)` ([`crate::vehicle`]) it uses these wheel values instead:
//! contact force `Fᵢ = Qᵢ − m_w z̈_w + Σₛ [kₛ(gₛᵀu − z_w) + cₛ(gₛᵀu̇ − ż_w)]`, vehicle load
//! `Σₛ gₛ(kₛ z_w + cₛ ż_w)`. In the monolithic system the rail terms stay in the matrices and the
//! profile adds known loads (`vbi_core::solve`). With `r ≡ 0` nothing changes, bit for bit (the
//! code path is skipped).
//!
//! ## Profiles
//! * [`Profile::Dips`]: periodic dipped rail joints — at `x = first + k·spacing` a dip of depth
//!   `depth` over a length `width`, shaped `r = depth/2 (1 − cos 2πs/width)` for `0 ≤ s ≤ width`
//!   (C¹; the curvature jumps at the ends, as at a real joint);
//! * [`Profile::Dip`]: one such dip;
//! * [`Profile::SmoothDip`], [`Profile::SmoothDips`]: dips shaped `r = depth sin⁴(πs/width)`,
//!   whose curvature is continuous (zero at both ends): a passage's response moves smoothly with
//!   their position, where a curvature jump's reaches a time-stepped model at the next step (the
//!   explain loop's track effects fit their position with these);
//! * [`Profile::Random`]: a stationary random profile synthesised from a one-sided PSD (German
//!   vertical spectrum, REFERENCE §5): `r(x) = Σₖ √(2 S(Ωₖ) ΔΩ) cos(Ωₖ x + φₖ)` on a grid of
//!   wavenumbers in `[Ω_min, Ω_max]` with phases from a seeded generator (its variance equals
//!   `∫ S dΩ` over the band);
//! * [`Profile::Sampled`]: a measured profile from a table `(xᵢ, rᵢ)`, interpolated by the cubic
//!   spline with zero end slopes (clamped): it passes through every sample, r′ and r″ are
//!   continuous inside the table, and outside it `r` holds the end value — C¹ across the ends, so
//!   no wheel sees a velocity jump where the table stops (the curvature jumps there, as at a dip's
//!   edge). The second derivatives `Mᵢ` solve the tridiagonal system
//!   `hᵢ₋₁Mᵢ₋₁ + 2(hᵢ₋₁+hᵢ)Mᵢ + hᵢMᵢ₊₁ = 6(Δᵢ − Δᵢ₋₁)`, `Δᵢ = (rᵢ₊₁−rᵢ)/hᵢ`, with
//!   `2h₀M₀ + h₀M₁ = 6Δ₀` and `hₙ₋₁Mₙ₋₁ + 2hₙ₋₁Mₙ = −6Δₙ₋₁` (r′ = 0 at both ends);
//! * [`Profile::Sum`]: the sum of profiles.
use crate::error::{invalid, positive, Result};

/// A vertical rail profile (m, positive downward) along the track.
#[derive(Debug, Clone, PartialEq)]
pub enum Profile {
    /// No irregularity.
    None,
    /// Periodic dipped joints.
    Dips {
        /// Abscissa of the first joint (m).
        first: f64,
        /// Joint spacing (m).
        spacing: f64,
        /// Dip depth (m, positive = down).
        depth: f64,
        /// Length of each dip (m).
        width: f64,
    },
    /// One dip.
    Dip {
        /// Where it starts (m).
        at: f64,
        /// Depth (m).
        depth: f64,
        /// Length (m).
        width: f64,
    },
    /// One dip with continuous curvature, `r = depth sin⁴(πs/width)` for `0 ≤ s ≤ width`.
    SmoothDip {
        /// Where it starts (m).
        at: f64,
        /// Depth (m).
        depth: f64,
        /// Length (m).
        width: f64,
    },
    /// Periodic dips with continuous curvature, each as [`Profile::SmoothDip`].
    SmoothDips {
        /// Abscissa of the first dip's start (m).
        first: f64,
        /// Spacing (m).
        spacing: f64,
        /// Depth (m, positive = down).
        depth: f64,
        /// Length of each dip (m).
        width: f64,
    },
    /// Random profile: amplitudes and phases of cosines `(Ω, amplitude, phase)`.
    Random(Vec<(f64, f64, f64)>),
    /// Sum of profiles.
    Sum(Vec<Profile>),
    /// A profile seen from the other end, `r(about − x)`: what a train running from `about`
    /// towards 0 meets, in a frame where it runs from 0 upwards.
    Mirrored {
        /// The abscissa the frame turns about (m): the far end of the bridge.
        about: f64,
        /// The profile in the declared frame.
        inner: Box<Profile>,
    },
    /// A sampled profile: abscissae (strictly increasing), values, and the clamped spline's
    /// second derivatives ([`Profile::sampled`] builds it).
    Sampled {
        /// Abscissae (m).
        x: Vec<f64>,
        /// Values (m, positive downward).
        r: Vec<f64>,
        /// Second derivatives at the samples (1/m).
        m: Vec<f64>,
    },
}

/// The German vertical track spectrum (REFERENCE §5), one-sided, in m²/(rad/m):
/// `S(Ω) = A_v Ω_c² / ((Ω² + Ω_r²)(Ω² + Ω_c²))`; `A_v` = 4.032e-7 (low) or 1.080e-6 (high) m·rad.
pub fn german_psd(omega: f64, a_v: f64) -> f64 {
    const OMEGA_C: f64 = 0.8246;
    const OMEGA_R: f64 = 0.0206;
    a_v * OMEGA_C * OMEGA_C / ((omega * omega + OMEGA_R * OMEGA_R) * (omega * omega + OMEGA_C * OMEGA_C))
}

/// A reproducible generator (SplitMix64) for the random phases.
#[derive(Debug, Clone)]
pub struct SplitMix(u64);

impl SplitMix {
    /// Seeded.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }
    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The most cosines of a random profile: with `n` cosines over `[l_min, l_max]` the profile
/// repeats every `n·l_min·l_max/(l_max − l_min)` m, so 10⁵ cosines at `l_min` = 1 m make a
/// profile that does not repeat over 100 km of track, beyond any passage; each costs one cosine
/// per axle and time step.
pub const MAX_COSINES: usize = 100_000;

impl Profile {
    /// Periodic dipped joints (checked).
    pub fn dips(first: f64, spacing: f64, depth: f64, width: f64) -> Result<Self> {
        positive("irregularity.spacing", spacing)?;
        positive("irregularity.width", width)?;
        if width > spacing {
            return Err(invalid("irregularity.width", width, format!("must not exceed the spacing {spacing} m")));
        }
        if !(first.is_finite() && depth.is_finite()) {
            return Err(invalid("irregularity.depth", depth, "first and depth must be finite"));
        }
        Ok(Profile::Dips { first, spacing, depth, width })
    }

    /// A random profile from the German PSD (`a_v`) over wavelengths `[l_min, l_max]` (m), `n`
    /// cosines (1 to [`MAX_COSINES`]), phases from `seed`.
    pub fn random_german(a_v: f64, l_min: f64, l_max: f64, n: usize, seed: u64) -> Result<Self> {
        positive("irregularity.a_v", a_v)?;
        positive("irregularity.l_min", l_min)?;
        if l_max.is_nan() || l_max <= l_min {
            return Err(invalid("irregularity.l_max", l_max, format!("must exceed l_min = {l_min}")));
        }
        if n == 0 || n > MAX_COSINES {
            return Err(invalid("irregularity.n", n as f64, format!("must be 1 to {MAX_COSINES} cosines")));
        }
        let (w0, w1) = (2.0 * std::f64::consts::PI / l_max, 2.0 * std::f64::consts::PI / l_min);
        let dw = (w1 - w0) / n as f64;
        let mut rng = SplitMix::new(seed);
        let terms = (0..n)
            .map(|k| {
                let w = w0 + (k as f64 + 0.5) * dw;
                (w, (2.0 * german_psd(w, a_v) * dw).sqrt(), 2.0 * std::f64::consts::PI * rng.uniform())
            })
            .collect();
        Ok(Profile::Random(terms))
    }

    /// A sampled profile from a table (see module docs): at least 2 samples, `x` strictly
    /// increasing, all finite.
    pub fn sampled(x: Vec<f64>, r: Vec<f64>) -> Result<Self> {
        let n = x.len();
        if n < 2 || r.len() != n {
            return Err(invalid("sample", n as f64, format!("{n} abscissae and {} values: at least 2 of each, as many", r.len())));
        }
        if let Some(i) = (0..n).find(|&i| !x[i].is_finite() || !r[i].is_finite()) {
            return Err(invalid("sample", x[i], format!("sample {} is not finite", i + 1)));
        }
        if let Some(i) = (1..n).find(|&i| x[i] <= x[i - 1]) {
            return Err(invalid("sample.x", x[i], format!("sample {}: x must increase (previous {})", i + 1, x[i - 1])));
        }
        let h: Vec<f64> = (0..n - 1).map(|i| x[i + 1] - x[i]).collect();
        let d: Vec<f64> = (0..n - 1).map(|i| (r[i + 1] - r[i]) / h[i]).collect();
        // tridiagonal (sub a, diag b, super c) · M = rhs, by the Thomas algorithm
        let (mut a, mut b, mut c, mut rhs) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        b[0] = 2.0 * h[0];
        c[0] = h[0];
        rhs[0] = 6.0 * d[0];
        for i in 1..n - 1 {
            a[i] = h[i - 1];
            b[i] = 2.0 * (h[i - 1] + h[i]);
            c[i] = h[i];
            rhs[i] = 6.0 * (d[i] - d[i - 1]);
        }
        a[n - 1] = h[n - 2];
        b[n - 1] = 2.0 * h[n - 2];
        rhs[n - 1] = -6.0 * d[n - 2];
        for i in 1..n {
            let w = a[i] / b[i - 1];
            b[i] -= w * c[i - 1];
            rhs[i] -= w * rhs[i - 1];
        }
        let mut m = vec![0.0; n];
        m[n - 1] = rhs[n - 1] / b[n - 1];
        for i in (0..n - 1).rev() {
            m[i] = (rhs[i] - c[i] * m[i + 1]) / b[i];
        }
        Ok(Profile::Sampled { x, r, m })
    }

    /// True for the zero profile.
    pub fn is_none(&self) -> bool {
        match self {
            Profile::None => true,
            Profile::Sum(v) => v.iter().all(Profile::is_none),
            Profile::Mirrored { inner, .. } => inner.is_none(),
            _ => false,
        }
    }

    /// `(r, r′, r″)` at x.
    pub fn eval(&self, x: f64) -> (f64, f64, f64) {
        match self {
            Profile::None => (0.0, 0.0, 0.0),
            Profile::Dip { at, depth, width } => dip(x - at, *depth, *width),
            Profile::Dips { first, spacing, depth, width } => {
                let s = x - first;
                if s < 0.0 {
                    return (0.0, 0.0, 0.0);
                }
                dip(s - (s / spacing).floor() * spacing, *depth, *width)
            }
            Profile::SmoothDip { at, depth, width } => smooth_dip(x - at, *depth, *width),
            Profile::SmoothDips { first, spacing, depth, width } => {
                let s = x - first;
                if s < 0.0 {
                    return (0.0, 0.0, 0.0);
                }
                smooth_dip(s - (s / spacing).floor() * spacing, *depth, *width)
            }
            Profile::Random(terms) => terms.iter().fold((0.0, 0.0, 0.0), |(r, d, dd), &(w, a, p)| {
                let (s, c) = (w * x + p).sin_cos();
                (r + a * c, d - a * w * s, dd - a * w * w * c)
            }),
            Profile::Sampled { x: xs, r, m } => {
                let n = xs.len();
                if x <= xs[0] {
                    return (r[0], 0.0, 0.0);
                }
                if x >= xs[n - 1] {
                    return (r[n - 1], 0.0, 0.0);
                }
                let i = xs.partition_point(|v| *v <= x) - 1;
                let h = xs[i + 1] - xs[i];
                let (a, b) = ((xs[i + 1] - x) / h, (x - xs[i]) / h);
                let val = a * r[i] + b * r[i + 1] + ((a * a * a - a) * m[i] + (b * b * b - b) * m[i + 1]) * h * h / 6.0;
                let d = (r[i + 1] - r[i]) / h - (3.0 * a * a - 1.0) / 6.0 * h * m[i] + (3.0 * b * b - 1.0) / 6.0 * h * m[i + 1];
                (val, d, a * m[i] + b * m[i + 1])
            }
            Profile::Sum(v) => v.iter().fold((0.0, 0.0, 0.0), |acc, p| {
                let e = p.eval(x);
                (acc.0 + e.0, acc.1 + e.1, acc.2 + e.2)
            }),
            Profile::Mirrored { about, inner } => {
                let (r, d, dd) = inner.eval(about - x);
                (r, -d, dd)
            }
        }
    }

    /// This profile seen from the other end ([`Profile::Mirrored`]); the zero profile stays zero.
    pub fn mirrored(&self, about: f64) -> Profile {
        match self {
            p if p.is_none() => Profile::None,
            Profile::Mirrored { about: a, inner } if *a == about => (**inner).clone(),
            p => Profile::Mirrored { about, inner: Box::new(p.clone()) },
        }
    }
}

impl Profile {
    /// Parse a profile file:
    /// ```text
    /// vbi-track,1
    /// dips,first_m,spacing_m,depth_m,width_m       # periodic dipped joints
    /// dip,at_m,depth_m,width_m                     # one dip
    /// german,a_v,l_min_m,l_max_m,n,seed            # random, German vertical spectrum
    /// sample,x_m,r_m                               # a measured profile, one row per sample
    /// ```
    /// The profile is the sum of the rows (`#` starts a comment); consecutive `sample` rows form
    /// one sampled profile ([`Profile::Sampled`]). Errors name file, line, field.
    #[deny(clippy::indexing_slicing)]
    pub fn parse(text: &str, file: &str) -> Result<Self> {
        let err = |line: usize, field: &str, reason: String| row_err(file, line, field, reason);
        let mut parts = Vec::new();
        let mut header = false;
        // the open run of `sample` rows: (first line, x, r)
        let mut run: Option<(usize, Vec<f64>, Vec<f64>)> = None;
        let close = |run: &mut Option<(usize, Vec<f64>, Vec<f64>)>, parts: &mut Vec<Profile>| -> Result<()> {
            if let Some((line, x, r)) = run.take() {
                parts.push(Profile::sampled(x, r).map_err(|e| err(line, "sample", e.to_string()))?);
            }
            Ok(())
        };
        for (i, raw) in text.lines().enumerate() {
            let line = raw.split('#').next().unwrap_or("").trim();
            if line.is_empty() {
                continue;
            }
            let c: Vec<&str> = line.split(',').map(str::trim).collect();
            if !header {
                if c != ["vbi-track", "1"] {
                    return Err(err(i + 1, "format", format!("expected 'vbi-track,1', found '{line}'")));
                }
                header = true;
                continue;
            }
            let (kind, rest) = c.split_first().map_or(("", &[][..]), |(k, r)| (*k, r));
            let nums: Vec<f64> = rest
                .iter()
                .enumerate()
                .map(|(j, v)| {
                    v.parse::<f64>()
                        .ok()
                        .filter(|x| x.is_finite())
                        .ok_or_else(|| err(i + 1, &format!("{kind}[{}]", j + 1), format!("'{v}' is not a finite number")))
                })
                .collect::<Result<_>>()?;
            let count = |n: usize| err(i + 1, kind, format!("{} values, expected {n}", nums.len()));
            if kind == "sample" {
                let [xi, ri] = nums[..] else { return Err(count(2)) };
                let (_, x, r) = run.get_or_insert_with(|| (i + 1, Vec::new(), Vec::new()));
                if let Some(&last) = x.last().filter(|&&l| xi <= l) {
                    return Err(err(i + 1, "sample[1]", format!("x = {xi} must exceed the previous sample's {last}")));
                }
                x.push(xi);
                r.push(ri);
                continue;
            }
            close(&mut run, &mut parts)?;
            let p = profile_row(file, i + 1, kind, &nums)?;
            parts.push(p);
        }
        close(&mut run, &mut parts)?;
        if !header {
            return Err(err(0, "format", "empty file".into()));
        }
        Ok(match parts.len() {
            0 => Profile::None,
            1 => parts.remove(0),
            _ => Profile::Sum(parts),
        })
    }
}

/// An error on `field` of line `line` of a profile file.
fn row_err(file: &str, line: usize, field: &str, reason: String) -> crate::CoreError {
    crate::CoreError::from(crate::error::FileError { file: file.into(), line, field: field.into(), reason })
}

/// A `dips`, `dip` or `german` row of a profile file (see [`Profile::parse`]).
#[deny(clippy::indexing_slicing)]
fn profile_row(file: &str, line: usize, kind: &str, nums: &[f64]) -> Result<Profile> {
    let err = |field: &str, reason: String| row_err(file, line, field, reason);
    let count = |n: usize| err(kind, format!("{} values, expected {n}", nums.len()));
    Ok(match kind {
        "dips" => {
            let [first, spacing, depth, width] = nums[..] else { return Err(count(4)) };
            Profile::dips(first, spacing, depth, width).map_err(|e| err("dips", e.to_string()))?
        }
        "dip" => {
            let [at, depth, width] = nums[..] else { return Err(count(3)) };
            positive("dip.width", width).map_err(|e| err("dip", e.to_string()))?;
            Profile::Dip { at, depth, width }
        }
        "german" => {
            let [a_v, l_min, l_max, n, seed] = nums[..] else { return Err(count(5)) };
            let whole = |k: usize, name: &str, v: f64, max: f64| -> Result<u64> {
                if v.fract() != 0.0 || v < 0.0 || v > max {
                    return Err(err(&format!("german[{}] ({name})", k + 1), format!("{v} must be a whole number from 0 to {max:e}")));
                }
                Ok(v as u64)
            };
            let (n, seed) = (whole(3, "n", n, MAX_COSINES as f64)?, whole(4, "seed", seed, 2f64.powi(53))?);
            Profile::random_german(a_v, l_min, l_max, n as usize, seed).map_err(|e| {
                let k = match &e {
                    crate::CoreError::Invalid(v) if v.field.ends_with("a_v") => "german[1] (a_v)",
                    crate::CoreError::Invalid(v) if v.field.ends_with("l_min") => "german[2] (l_min)",
                    crate::CoreError::Invalid(v) if v.field.ends_with("l_max") => "german[3] (l_max)",
                    _ => "german[4] (n)",
                };
                err(k, e.to_string())
            })?
        }
        o => return Err(err("row", format!("unknown profile '{o}' (dips, dip, german, sample)"))),
    })
}

/// One dip `depth/2 (1 − cos 2πs/width)` for `0 ≤ s ≤ width`, and its derivatives.
fn dip(s: f64, depth: f64, width: f64) -> (f64, f64, f64) {
    if !(0.0..=width).contains(&s) {
        return (0.0, 0.0, 0.0);
    }
    let k = 2.0 * std::f64::consts::PI / width;
    let (sn, cs) = (k * s).sin_cos();
    (0.5 * depth * (1.0 - cs), 0.5 * depth * k * sn, 0.5 * depth * k * k * cs)
}

/// One dip `depth sin⁴(πs/width)` for `0 ≤ s ≤ width`, and its derivatives: r, r′, r″ and r‴
/// vanish at both ends, so a wheel meets no jump in the rail's curvature. A load that jumps
/// reaches a time-stepped model at the first step after it, so a passage's response to a
/// [`Profile::Dip`] moves in steps as the dip moves by less than a step's run of the train; to
/// this one it moves smoothly (what a fit in the dip's position needs: `vbi_update`'s track
/// effects use it).
fn smooth_dip(s: f64, depth: f64, width: f64) -> (f64, f64, f64) {
    if !(0.0..=width).contains(&s) {
        return (0.0, 0.0, 0.0);
    }
    let a = std::f64::consts::PI / width;
    let (sn, cs) = (a * s).sin_cos();
    let (s2, c2) = (sn * sn, cs * cs);
    (depth * s2 * s2, 4.0 * depth * a * s2 * sn * cs, 4.0 * depth * a * a * s2 * (3.0 * c2 - s2))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_smooth_dip_has_its_depth_at_the_middle_and_no_curvature_jump_at_its_ends() {
        let (d, w) = (2e-3, 1.5);
        let p = Profile::SmoothDip { at: 1.0, depth: d, width: w };
        assert!((p.eval(1.0 + 0.5 * w).0 - d).abs() <= 1e-15);
        for x in [1.0, 1.0 + w] {
            for e in [-1e-9, 1e-9] {
                let (r, r1, r2) = p.eval(x + e);
                assert!(r.abs() <= 1e-20 && r1.abs() <= 1e-15 && r2.abs() <= 1e-8, "at {x}{e:+e}: {r} {r1} {r2}");
            }
        }
        // the cosine dip's curvature jumps by depth/2 (2π/width)² there
        let (_, _, c2) = Profile::Dip { at: 1.0, depth: d, width: w }.eval(1.0 + 1e-9);
        assert!((c2 - 0.5 * d * (2.0 * std::f64::consts::PI / w).powi(2)).abs() <= 1e-9);
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let profiles = [
            Profile::dips(1.0, 12.0, 2e-3, 1.2).unwrap(),
            Profile::random_german(1.08e-6, 1.0, 80.0, 200, 7).unwrap(),
            Profile::Sum(vec![Profile::Dip { at: 3.0, depth: 1e-3, width: 2.0 }, Profile::None]),
            Profile::SmoothDips { first: 1.0, spacing: 12.0, depth: 2e-3, width: 1.5 },
            Profile::SmoothDip { at: 3.0, depth: 1e-3, width: 2.0 },
        ];
        for p in &profiles {
            for &x in &[3.3, 13.5, 20.07, 40.9] {
                let h = 1e-5;
                let (r, d, dd) = p.eval(x);
                let (rp, dp, _) = p.eval(x + h);
                let (rm, dm, _) = p.eval(x - h);
                assert!((d - (rp - rm) / (2.0 * h)).abs() <= 1e-6 * (1.0 + d.abs()) + 1e-9, "{p:?} r' at {x}");
                assert!((dd - (dp - dm) / (2.0 * h)).abs() <= 1e-4 * (1.0 + dd.abs()), "{p:?} r'' at {x}");
                assert!(r.is_finite());
            }
        }
    }

    #[test]
    fn random_profile_variance_equals_the_integral_of_the_spectrum() {
        let (a_v, l_min, l_max, n) = (1.08e-6, 1.0, 100.0, 400);
        let p = Profile::random_german(a_v, l_min, l_max, n, 42).unwrap();
        // sample variance over a long stretch against ∫ S dΩ over the band (midpoint rule)
        let m = 200_000;
        let var: f64 = (0..m).map(|k| p.eval(k as f64 * 0.05).0.powi(2)).sum::<f64>() / m as f64;
        let (w0, w1) = (2.0 * std::f64::consts::PI / l_max, 2.0 * std::f64::consts::PI / l_min);
        let dw = (w1 - w0) / n as f64;
        let integral: f64 = (0..n).map(|k| german_psd(w0 + (k as f64 + 0.5) * dw, a_v) * dw).sum();
        assert!((var / integral - 1.0).abs() < 0.05, "variance {var:e} vs ∫S {integral:e}");
        // same seed, same profile
        assert_eq!(p, Profile::random_german(a_v, l_min, l_max, n, 42).unwrap());
    }

    #[test]
    fn profile_files_parse_and_bad_rows_are_named() {
        let p = Profile::parse("vbi-track,1\ndips,1.0,12.0,0.002,1.5\ndip,30,0.001,2\n", "t.track").unwrap();
        assert_eq!(
            p,
            Profile::Sum(vec![Profile::dips(1.0, 12.0, 0.002, 1.5).unwrap(), Profile::Dip { at: 30.0, depth: 0.001, width: 2.0 }])
        );
        let e = Profile::parse("vbi-track,1\ndips,1.0,12.0,x,1.5\n", "t.track").unwrap_err().to_string();
        assert!(e.contains("t.track:2") && e.contains("dips[3]"), "{e}");
        assert!(Profile::parse("vbi-track,1\nbump,1\n", "t").is_err());
        assert!(Profile::parse("vbi-track,1\ndips,0,1,0.001,2\n", "t").is_err(), "width over spacing");
    }

    #[test]
    fn sampled_profiles_interpolate_the_samples_with_continuous_slope_and_curvature() {
        // a dip sampled every 0.1 m: the spline passes through the samples, its derivatives
        // match finite differences inside, and it approaches the analytic dip (h⁴ accuracy)
        let dip = Profile::Dip { at: 2.0, depth: 2e-3, width: 1.5 };
        let xs: Vec<f64> = (0..=60).map(|k| k as f64 * 0.1).collect();
        let p = Profile::sampled(xs.clone(), xs.iter().map(|&x| dip.eval(x).0).collect()).unwrap();
        for &x in &xs {
            assert!((p.eval(x).0 - dip.eval(x).0).abs() < 1e-15);
        }
        for &x in &[2.13, 2.5, 2.77, 3.31] {
            let (r, d, dd) = p.eval(x);
            let (re, de, dde) = dip.eval(x);
            assert!((r - re).abs() < 1e-3 * 2e-3, "r at {x}");
            assert!((d - de).abs() < 2e-2 * de.abs().max(1e-3), "r' at {x}: {d} vs {de}");
            assert!((dd - dde).abs() < 5e-2 * 2e-3 * (2.0 * std::f64::consts::PI / 1.5f64).powi(2), "r'' at {x}: {dd} vs {dde}");
            let h = 1e-5;
            let ((rp, dp, _), (rm, dm, _)) = (p.eval(x + h), p.eval(x - h));
            assert!((d - (rp - rm) / (2.0 * h)).abs() <= 1e-9);
            assert!((dd - (dp - dm) / (2.0 * h)).abs() <= 1e-4 * (1.0 + dd.abs()));
        }
        // slope and curvature continuous across a knot; C¹ into the constant ends
        let (l, r) = (p.eval(2.5 - 1e-9), p.eval(2.5 + 1e-9));
        assert!((l.1 - r.1).abs() < 1e-9 && (l.2 - r.2).abs() < 1e-6);
        let q = Profile::sampled(vec![0.0, 1.0, 2.0], vec![0.0, 1e-3, 0.0]).unwrap();
        assert!(q.eval(1e-12).1.abs() < 1e-9 && q.eval(2.0 - 1e-12).1.abs() < 1e-9, "zero end slopes");
        assert_eq!(q.eval(-3.0), (0.0, 0.0, 0.0));
        // files: consecutive sample rows are one profile; bad samples are named
        let f = Profile::parse("vbi-track,1\nsample,0,0\nsample,1,0.001\nsample,2,0\ndip,5,0.001,1\n", "s.track").unwrap();
        assert_eq!(f, Profile::Sum(vec![q, Profile::Dip { at: 5.0, depth: 1e-3, width: 1.0 }]));
        let e = Profile::parse("vbi-track,1\nsample,0,0\nsample,1,0.001\nsample,1,0\n", "s.track").unwrap_err().to_string();
        assert!(e.contains("s.track:4") && e.contains("sample[1]"), "{e}");
        let e = Profile::parse("vbi-track,1\nsample,0,0\n", "s.track").unwrap_err().to_string();
        assert!(e.contains("s.track:2") && e.contains("sample"), "{e}");
    }

    #[test]
    fn dips_repeat_with_the_spacing_and_bad_input_is_rejected() {
        let p = Profile::dips(0.5, 10.0, 3e-3, 1.0).unwrap();
        assert!((p.eval(1.0).0 - 3e-3).abs() < 1e-15, "the bottom of the first dip");
        assert_eq!(p.eval(11.0), p.eval(1.0));
        assert_eq!(p.eval(0.2), (0.0, 0.0, 0.0));
        assert!(Profile::dips(0.0, 1.0, 1e-3, 2.0).is_err());
        assert!(Profile::dips(0.0, -1.0, 1e-3, 0.5).is_err());
    }
}
