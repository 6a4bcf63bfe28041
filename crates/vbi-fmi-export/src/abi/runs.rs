//! Runs of consecutive value references of one causality: how fmi2Get/SetReal split a call's
//! value references, and the cache of that split kept while an importer passes the same list.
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
    pub(crate) fn update(&mut self, vrs: &[u32], run_end: &[u32]) {
        if self.vrs[..] != *vrs {
            split_runs(vrs, run_end, &mut self.runs);
            self.vrs.clear();
            self.vrs.extend_from_slice(vrs);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::description::Causality;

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
