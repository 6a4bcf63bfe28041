//! fmi2Get/SetReal (split into runs of consecutive value references of one causality) and the
//! Integer/Boolean/String variants (this layer exposes real variables only).
use super::instance::Instance;
use super::runs::Run;
use super::{slice, slice_mut, with, Life, OK};
use crate::description::Causality;
use crate::sys::*;
use crate::ExportedModel;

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
pub unsafe fn get_real<M: ExportedModel>(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *mut f64) -> fmi2Status {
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

fn get_real_body<M: ExportedModel>(i: &mut Instance<M>, vrs: &[u32], out: &mut [f64]) -> fmi2Status {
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
pub unsafe fn set_real<M: ExportedModel>(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *const f64) -> fmi2Status {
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

fn set_real_body<M: ExportedModel>(i: &mut Instance<M>, vrs: &[u32], vals: &[f64]) -> fmi2Status {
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
fn validate_set<M: ExportedModel>(i: &Instance<M>, runs: &[Run], vrs: &[u32], vals: &[f64]) -> Result<(), fmi2Status> {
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
pub unsafe fn no_variables_of_type<M: ExportedModel>(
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
}
