//! fmi2Get/SetReal (split into runs of consecutive value references of one causality) and the
//! Integer/Boolean/String variants (this layer exposes real variables only).
use super::instance::Instance;
use super::{slice, slice_mut, with, Life, OK};
use crate::description::Causality;
use crate::sys::*;
use crate::Model;

/// A run of consecutive value references of one causality in a Get/SetReal call: position in the
/// call's arrays, first value reference, length.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Run {
    pub(crate) at: usize,
    pub(crate) first: u32,
    pub(crate) len: usize,
}

/// Split `vrs` into maximal runs of consecutive value references of one causality (an unknown
/// value reference is a run of its own).
pub(crate) fn split_runs(vrs: &[u32], run_end: &[u32], out: &mut Vec<Run>) {
    out.clear();
    let mut at = 0;
    while at < vrs.len() {
        let first = vrs[at];
        let end = run_end.get(first as usize).copied().unwrap_or(first.saturating_add(1));
        let lim = ((end - first) as usize).min(vrs.len() - at);
        let seg = &vrs[at..at + lim];
        let next = |j: usize| first.wrapping_add(j as u32);
        let mut len = 1;
        // eight at a time (vectorises), then one by one
        while len + 8 <= lim && (0..8).fold(true, |ok, j| ok & (seg[len + j] == next(len + j))) {
            len += 8;
        }
        while len < lim && seg[len] == next(len) {
            len += 1;
        }
        out.push(Run { at, first, len });
        at += len;
    }
}

/// The runs of one value-reference list, kept while the importer passes the same list again.
#[derive(Debug, Default)]
pub(crate) struct RunCache {
    vrs: Vec<u32>,
    pub(crate) runs: Vec<Run>,
}

impl RunCache {
    fn update(&mut self, vrs: &[u32], run_end: &[u32]) {
        if self.vrs[..] != *vrs {
            split_runs(vrs, run_end, &mut self.runs);
            self.vrs.clear();
            self.vrs.extend_from_slice(vrs);
        }
    }
}

/// True if no value is NaN or ±Inf. `x − x` is 0 for a finite x and NaN otherwise, and NaN
/// survives any sum: eight independent sums over the slice vectorise, with no early exit. The one
/// finiteness check of the project's FMUs and master.
#[allow(clippy::eq_op)] // x − x on purpose
pub fn all_finite(v: &[f64]) -> bool {
    let mut acc = [0.0f64; 8];
    let mut chunks = v.chunks_exact(8);
    for c in &mut chunks {
        for k in 0..8 {
            acc[k] += c[k] - c[k];
        }
    }
    let mut s = chunks.remainder().iter().fold(0.0, |s, x| s + (x - x));
    for a in acc {
        s += a;
    }
    s == 0.0
}

/// `fmi2GetReal`.
pub unsafe fn get_real<M: Model>(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *mut f64) -> fmi2Status {
    // SAFETY: FMI contract: `vr` and `v` are NULL (detected) or valid for n elements.
    let (vrs, out) = unsafe { (slice(vr, n), slice_mut(v, n)) };
    let body = |i: &mut Instance<M>| {
        if let Err(s) = i.require("fmi2GetReal", &[Life::Initialization, Life::StepComplete, Life::StepFailed, Life::Terminated]) {
            return s;
        }
        match (vrs, out) {
            (Some(vrs), Some(out)) => get_real_body(i, vrs, out),
            _ => i.error("fmi2GetReal: NULL value-reference or value array"),
        }
    };
    // SAFETY: FMI contract for `c` (the body is safe code).
    unsafe { with::<M>(c, "fmi2GetReal", body) }
}

fn get_real_body<M: Model>(i: &mut Instance<M>, vrs: &[u32], out: &mut [f64]) -> fmi2Status {
    if vrs.is_empty() {
        return OK;
    }
    let nvars = i.kinds.len();
    let mut cache = std::mem::take(&mut i.get_runs);
    cache.update(vrs, &i.run_end);
    let known = |r: u32| i.kinds.get(r as usize).is_some_and(|k| k.is_some());
    if let Some(bad) = cache.runs.iter().find(|run| !known(run.first)) {
        let r = bad.first;
        i.get_runs = cache;
        return i.error(&format!("fmi2GetReal: unknown value reference {r} (this FMU has 0..{})", nvars.saturating_sub(1)));
    }
    for run in &cache.runs {
        i.model.get_real_range(run.first, &mut out[run.at..run.at + run.len]);
    }
    i.get_runs = cache;
    // outputs checked after the step need no second scan; otherwise a branch-free scan first,
    // the position only on failure
    if !i.outputs_verified && !all_finite(out) {
        let k = out.iter().position(|x| !x.is_finite()).unwrap_or_default();
        return i.error(&format!("fmi2GetReal: '{}' is {} (the last step failed; restore a state or reset)", i.var_name(vrs[k]), out[k]));
    }
    OK
}

/// `fmi2SetReal`.
pub unsafe fn set_real<M: Model>(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *const f64) -> fmi2Status {
    // SAFETY: FMI contract: `vr` and `v` are NULL (detected) or valid for n elements.
    let (vrs, vals) = unsafe { (slice(vr, n), slice(v, n)) };
    let body = |i: &mut Instance<M>| {
        if let Err(s) = i.require("fmi2SetReal", &[Life::Instantiated, Life::Initialization, Life::StepComplete]) {
            return s;
        }
        match (vrs, vals) {
            (Some(vrs), Some(vals)) => set_real_body(i, vrs, vals),
            _ => i.error("fmi2SetReal: NULL value-reference or value array"),
        }
    };
    // SAFETY: FMI contract for `c` (the body is safe code).
    unsafe { with::<M>(c, "fmi2SetReal", body) }
}

fn set_real_body<M: Model>(i: &mut Instance<M>, vrs: &[u32], vals: &[f64]) -> fmi2Status {
    if vrs.is_empty() {
        return OK;
    }
    let mut cache = std::mem::take(&mut i.set_runs);
    cache.update(vrs, &i.run_end);
    // validate everything first: a rejected call changes nothing
    let status = validate_set(i, &cache.runs, vrs, vals).and_then(|()| {
        i.outputs_verified = false;
        for run in &cache.runs {
            if let Err(e) = i.model.set_real_range(run.first, &vals[run.at..run.at + run.len]) {
                return Err(i.error(&format!("fmi2SetReal: {e}")));
            }
        }
        Ok(OK)
    });
    i.set_runs = cache;
    status.unwrap_or_else(|s| s)
}

/// Check a SetReal call before anything is applied: causality, finiteness, and the model's own
/// parameter checks.
fn validate_set<M: Model>(i: &Instance<M>, runs: &[Run], vrs: &[u32], vals: &[f64]) -> Result<(), fmi2Status> {
    // fast path: runs of finite inputs (what a master sends in every iteration)
    let input = |run: &Run| i.kinds.get(run.first as usize) == Some(&Some(Causality::Input));
    if runs.iter().all(|run| input(run) && all_finite(&vals[run.at..run.at + run.len])) {
        return Ok(());
    }
    let after_init = i.life == Life::StepComplete;
    let ok = |k: Option<Causality>| matches!(k, Some(Causality::Input)) || (matches!(k, Some(Causality::Parameter)) && !after_init);
    for (&r, &x) in vrs.iter().zip(vals) {
        let kind = i.kinds.get(r as usize).copied().flatten();
        if x.is_finite() && ok(kind) {
            continue;
        }
        let name = i.var_name(r);
        let msg = match kind {
            None => format!("fmi2SetReal: unknown value reference {r} (this FMU has 0..{})", i.kinds.len().saturating_sub(1)),
            Some(Causality::Output) => format!("fmi2SetReal: '{name}' (vr {r}) is an output and cannot be set"),
            Some(Causality::CalculatedParameter) => format!("fmi2SetReal: '{name}' (vr {r}) is a calculated parameter and cannot be set"),
            Some(Causality::Parameter) if after_init => format!("fmi2SetReal: parameter '{name}' is fixed after initialization"),
            _ => format!("fmi2SetReal: value {x} for '{name}' (vr {r}) is not finite"),
        };
        return Err(i.error(&msg));
    }
    // model-specific checks of parameters
    for (&r, &x) in vrs.iter().zip(vals) {
        if matches!(i.kinds[r as usize], Some(Causality::Parameter)) {
            if let Err(e) = i.model.check_real(r, x) {
                return Err(i.error(&format!("fmi2SetReal: {e}")));
            }
        }
    }
    Ok(())
}

/// Get/Set Integer/Boolean/String: this layer exposes only real variables.
pub unsafe fn no_variables_of_type<M: Model>(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    n: usize,
    call: &str,
    ty: &str,
) -> fmi2Status {
    let body = |i: &mut Instance<M>| if n == 0 { OK } else { i.error(&format!("{call}: this FMU has no {ty} variables")) };
    // SAFETY: FMI contract for `c` (the body is safe code).
    unsafe { with::<M>(c, call, body) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn all_finite_finds_any_nan_or_inf() {
        for n in [0, 1, 7, 8, 9, 33] {
            let v: Vec<f64> = (0..n).map(|i| (i as f64 - 3.0) * 1e300).collect();
            assert!(all_finite(&v));
            for k in 0..n {
                for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                    let mut w = v.clone();
                    w[k] = bad;
                    assert!(!all_finite(&w), "n = {n}, k = {k}, {bad}");
                }
            }
        }
    }

    #[test]
    fn runs_split_at_gaps_and_causality_changes() {
        // causality runs: [0, 3) [3, 10) [10, 20)
        let kinds: Vec<Option<Causality>> = (0..20)
            .map(|r| {
                Some(if r < 3 {
                    Causality::Parameter
                } else if r < 10 {
                    Causality::Input
                } else {
                    Causality::Output
                })
            })
            .collect();
        let mut run_end = vec![0u32; 20];
        for r in (0..20).rev() {
            run_end[r] = if r + 1 < 20 && kinds[r + 1] == kinds[r] { run_end[r + 1] } else { r as u32 + 1 };
        }
        let vrs: Vec<u32> = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 5, 6, 25, 26].to_vec();
        let mut runs = Vec::new();
        split_runs(&vrs, &run_end, &mut runs);
        let got: Vec<(usize, u32, usize)> = runs.iter().map(|r| (r.at, r.first, r.len)).collect();
        assert_eq!(got, vec![(0, 1, 2), (2, 3, 7), (9, 10, 10), (19, 5, 2), (21, 25, 1), (22, 26, 1)]);
    }
}
