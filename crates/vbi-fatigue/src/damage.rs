//! Palmgren–Miner damage, traffic mixes and the remaining fatigue life.
//!
//! * Damage of one passage: `D = Σᵢ nᵢ / Nᵢ` over its counted cycles (Miner; `Nᵢ = ∞` → 0).
//! * A traffic mix runs train `k` `n_k` times a day: `D_day = Σ_k n_k D_k`, `D_year = 365 D_day`.
//! * Over a service life of `T` years `D_T = T D_year`; the seed assumes the same traffic for the
//!   past (65 years since construction) and the future.
//! * Remaining fatigue life (seed eq. 9.6, second of that number): `RFL = (1 − D_past)/D_year`
//!   years; `0` when `D_past ≥ 1`; `∞` when `D_year = 0`.
use crate::error::{FatigueError, Result};
use crate::rainflow::Cycle;
use crate::sn::SnCurve;

/// Miner's damage of a set of cycles on a curve, stresses shifted by a constant `dead` stress
/// (MPa) for the stress ratio (the ranges do not change).
pub fn miner(cycles: &[Cycle], curve: &dyn SnCurve, dead: f64) -> f64 {
    cycles
        .iter()
        .map(|c| {
            let n = curve.cycles_to_failure(c.range, dead + c.min(), dead + c.max());
            if n.is_finite() {
                c.count / n
            } else {
                0.0
            }
        })
        .sum()
}

/// A traffic mix: trains and how many times each runs a day.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TrafficMix {
    /// Name.
    pub name: String,
    /// `(train, trains per day)`.
    pub trains: Vec<(String, f64)>,
}

/// The most trains of one type a day: a double-track line at capacity runs a train every two
/// minutes each way (1 440 a day); 10⁴ is beyond any railway.
pub const MAX_PER_DAY: f64 = 1e4;

impl TrafficMix {
    /// A checked mix: every count finite, ≥ 0 and at most [`MAX_PER_DAY`].
    pub fn new(name: &str, trains: Vec<(String, f64)>) -> Result<Self> {
        if let Some((t, n)) = trains.iter().find(|(_, n)| !(n.is_finite() && (0.0..=MAX_PER_DAY).contains(n))) {
            return Err(FatigueError::NegativeCount { mix: name.into(), train: t.clone(), count: *n });
        }
        Ok(Self { name: name.into(), trains })
    }

    /// EN 1991-2 Table D.1, the standard mix: EC1 types 1–8 at 12, 12, 5, 5, 7, 12, 8, 6 a day.
    pub fn standard() -> Self {
        let n = [12.0, 12.0, 5.0, 5.0, 7.0, 12.0, 8.0, 6.0];
        Self {
            name: "standard (EN 1991-2 Table D.1)".into(),
            trains: n.iter().enumerate().map(|(k, n)| (format!("ec1-{}", k + 1), *n)).collect(),
        }
    }

    /// EN 1991-2 Table D.2, the heavy mix with 25 t axles: types 5, 6, 11, 12 at 6, 13, 16, 16 a
    /// day (as REFERENCE §3 gives it, marked there as not verified against the standard).
    pub fn heavy() -> Self {
        let t = [(5, 6.0), (6, 13.0), (11, 16.0), (12, 16.0)];
        Self { name: "heavy, 25 t axles (EN 1991-2 Table D.2)".into(), trains: t.iter().map(|(k, n)| (format!("ec1-{k}"), *n)).collect() }
    }

    /// The seed's grouping (ch. 9) of the standard mix into its trains A–D: A ← types 1, 2
    /// (24 a day), B ← 3, 4 (10), C ← 5, 6 (19), D ← 7, 8 (14); the trains are `train-a` … `train-d`
    /// of `vbi_core::train` (EC1 type 2 at 160 km/h, the ETR500Y at 250 km/h, type 5 at 80 km/h,
    /// type 7 at 120 km/h).
    pub fn seed_abcd() -> Self {
        let t = [("train-a", 24.0), ("train-b", 10.0), ("train-c", 19.0), ("train-d", 14.0)];
        Self { name: "the seed's trains A-D (standard mix grouped)".into(), trains: t.iter().map(|(k, n)| (k.to_string(), *n)).collect() }
    }

    /// A mix file (`vbi-mix,1`; `name,<text>`; one `train,<name>,<trains per day>` row per train;
    /// `#` comments). Errors name the file, the line and the field; a negative or non-finite count
    /// and a train given twice are refused (whether a train exists is the caller's to check).
    pub fn parse(text: &str, file: &str) -> Result<Self> {
        Self::parse_with(text, file, |_| Ok(()))
    }

    /// [`TrafficMix::parse`], each train checked by `known` on its line (`Err(why)`: an unknown
    /// train, named by file, line and field). Names are compared without case: `EC1-5` and
    /// `ec1-5` are the same train, given twice.
    #[deny(clippy::indexing_slicing)]
    pub fn parse_with(text: &str, file: &str, known: impl Fn(&str) -> std::result::Result<(), String>) -> Result<Self> {
        let err = |line: usize, field: &str, reason: String| FatigueError::File { file: file.into(), line, field: field.into(), reason };
        let mut name = file.to_string();
        let mut trains: Vec<(String, f64)> = Vec::new();
        let mut lines: Vec<usize> = Vec::new();
        let mut header = false;
        for (ln, _, f) in vbi_io::fields::rows(text) {
            if !header {
                if f != ["vbi-mix", "1"] {
                    return Err(err(ln, "header", "the first line must be 'vbi-mix,1'".into()));
                }
                header = true;
                continue;
            }
            match f.first().copied().unwrap_or("") {
                "name" => name = f.get(1..).unwrap_or_default().join(", "),
                "train" => {
                    let [_, t, count] = f[..] else {
                        return Err(err(ln, "train", "expected train,<name>,<trains per day>".into()));
                    };
                    let n: f64 = count.parse().map_err(|_| err(ln, "per_day", format!("'{count}' is not a number")))?;
                    if !(n.is_finite() && (0.0..=MAX_PER_DAY).contains(&n)) {
                        return Err(err(
                            ln,
                            "per_day",
                            format!("{count} trains a day of '{t}' (must be finite, >= 0 and at most {MAX_PER_DAY:e})"),
                        ));
                    }
                    if let Some(k) = trains.iter().position(|(p, _)| p.eq_ignore_ascii_case(t)) {
                        let first = lines.get(k).copied().unwrap_or(0);
                        return Err(err(ln, "name", format!("train '{t}' given twice (first on line {first})")));
                    }
                    known(t).map_err(|why| err(ln, "name", why))?;
                    trains.push((t.to_string(), n));
                    lines.push(ln);
                }
                o => return Err(err(ln, "keyword", format!("unknown row '{o}' (name, train)"))),
            }
        }
        if !header {
            return Err(err(1, "header", "empty file: the first line must be 'vbi-mix,1'".into()));
        }
        if trains.is_empty() {
            return Err(err(0, "train", "no train rows".into()));
        }
        Self::new(&name, trains)
    }

    /// Trains per day in all.
    pub fn per_day(&self) -> f64 {
        self.trains.iter().map(|t| t.1).sum()
    }

    /// Damage per day from each train's damage per passage.
    pub fn damage_per_day(&self, per_passage: &[(String, f64)]) -> Result<f64> {
        self.trains
            .iter()
            .map(|(t, n)| match per_passage.iter().find(|(name, _)| name == t) {
                Some((_, d)) => Ok(n * d),
                None => Err(FatigueError::UnknownTrain {
                    mix: self.name.clone(),
                    train: t.clone(),
                    known: per_passage.iter().map(|p| p.0.as_str()).collect::<Vec<_>>().join(", "),
                }),
            })
            .sum()
    }
}

/// Damage over the years and the remaining life of one point.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Life {
    /// Damage per year.
    pub per_year: f64,
    /// Damage over the service life.
    pub service: f64,
    /// Damage over the past years.
    pub past: f64,
    /// Remaining fatigue life (years); `f64::INFINITY` when nothing damages.
    pub remaining_years: f64,
}

/// Days in a year of traffic.
pub const DAYS_PER_YEAR: f64 = 365.0;

/// Life from the damage per day: service and past years (the seed: 100 and 65). Each must be
/// finite and ≥ 0 (a NaN would be written into every result).
pub fn life(per_day: f64, service_years: f64, past_years: f64) -> Result<Life> {
    for (name, v) in [("damage per day", per_day), ("service years", service_years), ("past years", past_years)] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(FatigueError::Invalid { name: name.into(), value: v, reason: "must be finite and >= 0".into() });
        }
    }
    let per_year = DAYS_PER_YEAR * per_day;
    let past = past_years * per_year;
    let remaining_years = if past >= 1.0 {
        0.0
    } else if per_year > 0.0 {
        (1.0 - past) / per_year
    } else {
        f64::INFINITY
    };
    Ok(Life { per_year, service: service_years * per_year, past, remaining_years })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rainflow::{count, Residue};
    use crate::sn::{Ec3, Factors};

    #[test]
    fn miner_life_and_bad_mixes() {
        // 10⁶ cycles of 71 MPa on category 71: D = 0.5
        let c = vec![Cycle { range: 71.0, mean: 0.0, count: 1e6, start: 0, end: 1 }];
        let ec3 = Ec3::category(71.0, Factors::default()).unwrap();
        assert!((miner(&c, &ec3, 0.0) - 0.5).abs() < 1e-12);
        // below the cut-off: nothing
        let small = count("s", &[0.0, 20.0, 0.0, 20.0, 0.0], Residue::Half).unwrap();
        assert_eq!(miner(&small, &ec3, 0.0), 0.0);
        let l = life(1e-5, 100.0, 65.0).unwrap();
        assert!((l.per_year - 3.65e-3).abs() < 1e-15 && (l.service - 0.365).abs() < 1e-12);
        assert!((l.remaining_years - (1.0 - 65.0 * 3.65e-3) / 3.65e-3).abs() < 1e-9);
        assert_eq!(life(1.0, 100.0, 65.0).unwrap().remaining_years, 0.0);
        assert_eq!(life(0.0, 100.0, 65.0).unwrap().remaining_years, f64::INFINITY);
        for (d, s, p) in [(f64::NAN, 100.0, 65.0), (1e-5, f64::NAN, 65.0), (1e-5, 100.0, -1.0), (1e-5, f64::INFINITY, 0.0)] {
            assert!(matches!(life(d, s, p), Err(FatigueError::Invalid { .. })), "{d} {s} {p}");
        }
        let m = TrafficMix::standard();
        assert_eq!(m.per_day(), 67.0);
        assert!(matches!(TrafficMix::new("mine", vec![("ec1-1".into(), -2.0)]), Err(FatigueError::NegativeCount { .. })));
        let e = m.damage_per_day(&[("ec1-1".into(), 1e-6)]).unwrap_err();
        assert!(e.to_string().contains("unknown train 'ec1-2'"), "{e}");
        assert!(matches!(TrafficMix::new("mine", vec![("ec1-1".into(), 1e308)]), Err(FatigueError::NegativeCount { .. })));
    }

    #[test]
    fn mix_files_name_the_line_of_a_repeated_unknown_or_absurd_train() {
        let e = |t: &str| {
            TrafficMix::parse_with(t, "m.mix", |n| {
                if n.starts_with("ec1") || n.starts_with("EC1") {
                    Ok(())
                } else {
                    Err(format!("unknown train '{n}'"))
                }
            })
            .unwrap_err()
            .to_string()
        };
        assert_eq!(e("vbi-mix,1\ntrain,ec1-5,3\ntrain,EC1-5,2\n"), "m.mix:3: field 'name': train 'EC1-5' given twice (first on line 2)");
        assert_eq!(e("vbi-mix,1\n\ntrain,tgv,3\n"), "m.mix:3: field 'name': unknown train 'tgv'");
        assert_eq!(
            e("vbi-mix,1\ntrain,ec1-1,1e308\n"),
            "m.mix:2: field 'per_day': 1e308 trains a day of 'ec1-1' (must be finite, >= 0 and at most 1e4)"
        );
        assert_eq!(e(""), "m.mix:1: field 'header': empty file: the first line must be 'vbi-mix,1'");
        assert_eq!(e("vbi-mix,1\ntrain\n"), "m.mix:2: field 'train': expected train,<name>,<trains per day>");
    }
}
