//! Train geometry and static loads.
//!
//! A [`Train`] is a list of axles (offset behind the front buffer in m, static load in N) grouped
//! into vehicles, plus a nominal speed. Built-in catalogue ([`Train::catalogue`]):
//! * `ec1-1` … `ec1-12`: EN 1991-2 Annex D fatigue trains, axle by axle (project copy of
//!   `crates/vbi-core/data/ec1_fatigue_trains.csv`, from `shared/data`), at the seed's speeds;
//! * `hslm-a1` … `hslm-a10`: EN 1991-2 Annex E (power cars with axles at 0, 3, 14, 17 m; 3.525 m to
//!   the end coach's outer bogie; N intermediate coaches; N+1 articulation bogies at spacing D;
//!   2N + 14 axles). The centre spacing between an end coach's outer bogie and the first
//!   articulation bogie is taken as D (an assumption: the annex's figure is not in our data);
//! * `etr500y`: 2 locomotives of 19.7 m and 8 cars of 26.1 m, axle loads 176.4 / 112.9 kN
//!   (seed §8.2). Bogie wheelbase 2q₀ = 3.0 m (Table 8.1); bogie pivot spacing 11.0 m for the
//!   locomotive and 19.0 m for a car (assumed: not given by the seed).
//!
//! ## User train files
//! CSV with the header `train_type,description,speed_kmh,vehicle,vehicle_kind,axle,position_m,load_kN`
//! (the same layout as the EC1 data), one row per axle, axles in running order. `position_m` is the
//! distance from the train's front buffer, strictly increasing, at most 5 000 m; `load_kN ≥ 0`; `0 < speed_kmh ≤ 1000`;
//! `vehicle` is an integer that groups axles into vehicles (non-decreasing); `vehicle_kind` is free
//! text that selects the suspension data (see [`VehicleRole::from_kind`]). Errors name the file, the
//! line and the field.
//!
//! ## Bogies
//! [`Train::bogies`] groups axles: inside a vehicle, consecutive axles closer than
//! [`BOGIE_MAX_WHEELBASE`] form one bogie (2 or 3 axles); a lone axle is a wheelset hung directly
//! under the body (two-axle wagons, types 6, 8, 12). Two lone axles at the facing ends of two
//! consecutive vehicles, closer than the same limit, form one **shared (articulation) bogie** (type
//! 4, HSLM).
use crate::error::{CoreError, FileError, Result};
use crate::G;

/// Largest axle spacing (m) inside one bogie. EC1 and HSLM bogies have wheelbases ≤ 3.5 m; the
/// smallest spacing between axles of different bogies in the catalogue is larger.
pub const BOGIE_MAX_WHEELBASE: f64 = 3.6;

/// Which suspension data a vehicle takes (seed §7.3: locomotive data for locomotives and power cars
/// and for every freight wagon; passenger-car data for coaches).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VehicleRole {
    /// Locomotive, power car or motor car.
    Locomotive,
    /// Passenger coach, trailer, unit car.
    PassengerCar,
    /// Freight wagon (takes locomotive data, seed §7.3).
    FreightWagon,
}

impl VehicleRole {
    /// Role from a vehicle kind text: contains `loco`, `power` or `motor` → locomotive; `wagon` →
    /// freight wagon; anything else → passenger car.
    pub fn from_kind(kind: &str) -> Self {
        let k = kind.to_ascii_lowercase();
        if k.contains("loco") || k.contains("power") || k.contains("motor") {
            VehicleRole::Locomotive
        } else if k.contains("wagon") {
            VehicleRole::FreightWagon
        } else {
            VehicleRole::PassengerCar
        }
    }
}

/// One axle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Axle {
    /// Distance behind the train's front buffer (m).
    pub offset: f64,
    /// Static axle load (N).
    pub load: f64,
    /// Vehicle index.
    pub vehicle: usize,
}

/// One vehicle of a train.
#[derive(Debug, Clone, PartialEq)]
pub struct Vehicle {
    /// Kind text as in the data.
    pub kind: String,
    /// Role (selects suspension data).
    pub role: VehicleRole,
}

/// A bogie (group of axles sharing a frame) or a lone wheelset.
#[derive(Debug, Clone, PartialEq)]
pub struct Bogie {
    /// Axle indices.
    pub axles: Vec<usize>,
    /// The vehicles whose bodies rest on it (two for an articulation bogie).
    pub vehicles: Vec<usize>,
}

impl Bogie {
    /// True for a lone wheelset hung directly under a body.
    pub fn is_lone_wheelset(&self) -> bool {
        self.axles.len() == 1
    }
}

/// A train.
#[derive(Debug, Clone, PartialEq)]
pub struct Train {
    /// Name.
    pub name: String,
    /// Nominal speed (m/s).
    pub speed: f64,
    /// Axles in running order.
    pub axles: Vec<Axle>,
    /// Vehicles.
    pub vehicles: Vec<Vehicle>,
    /// Overall length (m) between buffers.
    pub length: f64,
    /// Known body masses per vehicle (kg), when the data give them (ETR500Y); otherwise derived.
    pub body_mass: Option<Vec<f64>>,
}

/// Overall lengths (m) of EC1 fatigue trains 1–12 as EN 1991-2 Annex D states them (REFERENCE §3);
/// the axle data give positions from the front buffer only, not the rear overhang.
pub const EC1_LENGTH: [f64; 12] = [262.10, 281.10, 385.52, 237.60, 270.30, 333.10, 196.50, 212.50, 134.80, 129.60, 198.50, 212.50];

fn t_num(name: &str) -> usize {
    name.trim_start_matches("ec1-").parse().unwrap_or(1)
}

const EC1_CSV: &str = include_str!("../data/ec1_fatigue_trains.csv");

/// The required columns of a train CSV file, in the order [`CsvRow::parse`] reads them.
const CSV_COLUMNS: [&str; 8] = ["train_type", "description", "speed_kmh", "vehicle", "vehicle_kind", "axle", "position_m", "load_kN"];

fn file_error(file: &str, line: usize, field: &str, reason: String) -> CoreError {
    CoreError::from(FileError { file: file.into(), line, field: field.into(), reason })
}

/// One validated row of a train CSV file.
struct CsvRow {
    line: usize,
    train_type: String,
    description: String,
    speed_kmh: f64,
    vehicle: i64,
    kind: String,
    position: f64,
    load_kn: f64,
    body_mass: Option<f64>,
}

/// The longest train (m): the longest freight trains run are 3–4 km; beyond this an axle
/// position is a typo (and would ask the track scan and the runs for a bridge's worth of work per
/// metre).
pub const MAX_TRAIN_LENGTH: f64 = 5000.0;

/// The fastest train (km/h): the rail speed record is 574.8 km/h.
pub const MAX_SPEED_KMH: f64 = 1000.0;

impl CsvRow {
    #[deny(clippy::indexing_slicing)]
    fn parse(rec: &csv::StringRecord, idx: &[usize], body_col: Option<usize>, file: &str) -> Result<Self> {
        let line = rec.position().map(|p| p.line() as usize).unwrap_or(0);
        let ferr = |field: &str, reason: String| file_error(file, line, field, reason);
        let get = |k: usize| idx.get(k).and_then(|&i| rec.get(i)).unwrap_or("");
        let num = |k: usize| -> Result<f64> {
            let (s, column) = (get(k), CSV_COLUMNS.get(k).copied().unwrap_or("column"));
            let v: f64 = s.parse().map_err(|_| ferr(column, format!("'{s}' is not a number")))?;
            if !v.is_finite() {
                return Err(ferr(column, format!("{v} is not finite")));
            }
            Ok(v)
        };
        let speed_kmh = num(2)?;
        if !(speed_kmh > 0.0 && speed_kmh <= MAX_SPEED_KMH) {
            return Err(ferr("speed_kmh", format!("{speed_kmh} must be > 0 and at most {MAX_SPEED_KMH} km/h")));
        }
        let vehicle: i64 = get(3).parse().map_err(|_| ferr("vehicle", format!("'{}' is not an integer", get(3))))?;
        let (position, load_kn) = (num(6)?, num(7)?);
        if !(0.0..=MAX_TRAIN_LENGTH).contains(&position) {
            return Err(ferr("position_m", format!("{position} m: an axle lies 0 to {MAX_TRAIN_LENGTH} m behind the train's front")));
        }
        if load_kn < 0.0 {
            return Err(ferr("load_kN", format!("{load_kn} is negative")));
        }
        let body_mass = match body_col.map(|bc| rec.get(bc).unwrap_or("")).filter(|s| !s.is_empty()) {
            None => None,
            Some(sv) => {
                let m: f64 = sv.parse().map_err(|_| ferr("body_mass_kg", format!("'{sv}' is not a number")))?;
                if !(m.is_finite() && m > 0.0) {
                    return Err(ferr("body_mass_kg", format!("{m} must be > 0")));
                }
                Some(m)
            }
        };
        Ok(Self {
            line,
            train_type: get(0).to_string(),
            description: get(1).to_string(),
            speed_kmh,
            vehicle,
            kind: get(4).to_string(),
            position,
            load_kn,
            body_mass,
        })
    }

    /// Append to the trains read so far (a new train when the type changes).
    fn add_to(self, out: &mut Vec<(String, Train, Vec<i64>)>, file: &str) -> Result<()> {
        let ferr = |field: &str, reason: String| file_error(file, self.line, field, reason);
        let tt = &self.train_type;
        if out.last().map(|(k, _, _)| k != tt).unwrap_or(true) {
            if out.iter().any(|(k, _, _)| k == tt) {
                return Err(ferr("train_type", format!("rows of train '{tt}' are not contiguous")));
            }
            let name = format!("{} ({})", tt, self.description);
            let t = Train { name, speed: self.speed_kmh / 3.6, axles: vec![], vehicles: vec![], length: 0.0, body_mass: None };
            out.push((tt.clone(), t, vec![]));
        }
        let (_, t, vids) = out.last_mut().expect("pushed");
        if (t.speed - self.speed_kmh / 3.6).abs() > 1e-9 {
            return Err(ferr("speed_kmh", format!("{} differs from the train's first row", self.speed_kmh)));
        }
        if let Some(last) = t.axles.last() {
            if self.position <= last.offset {
                let why =
                    format!("{} m overlaps or precedes the previous axle at {} m (positions must increase)", self.position, last.offset);
                return Err(ferr("position_m", why));
            }
        }
        if vids.last().map(|l| self.vehicle < *l).unwrap_or(false) {
            return Err(ferr("vehicle", format!("{} decreases", self.vehicle)));
        }
        if vids.last() != Some(&self.vehicle) {
            vids.push(self.vehicle);
            t.vehicles.push(Vehicle { kind: self.kind.clone(), role: VehicleRole::from_kind(&self.kind) });
            if let Some(m) = self.body_mass {
                let bm = t.body_mass.get_or_insert_with(Vec::new);
                bm.resize(t.vehicles.len() - 1, f64::NAN);
                bm.push(m);
            }
        }
        let vi = t.vehicles.len() - 1;
        t.axles.push(Axle { offset: self.position, load: self.load_kn * 1e3, vehicle: vi });
        Ok(())
    }
}

impl Train {
    /// Names of the built-in trains.
    pub fn catalogue_names() -> Vec<String> {
        let mut v: Vec<String> = (1..=12).map(|i| format!("ec1-{i}")).collect();
        v.extend((1..=10).map(|i| format!("hslm-a{i}")));
        v.push("etr500y".into());
        v.extend(["train-a", "train-b", "train-c", "train-d"].map(String::from));
        v
    }

    /// A built-in train by name (case-insensitive).
    pub fn catalogue(name: &str) -> Result<Self> {
        let n = name.to_ascii_lowercase();
        if let Some(t) = n.strip_prefix("ec1-") {
            let all = Self::parse_csv(EC1_CSV, "vbi-core/data/ec1_fatigue_trains.csv")?;
            let mut t = all.into_iter().find(|(k, _)| k == t).map(|(_, t)| t).ok_or_else(|| unknown(name))?;
            t.name = n.clone();
            let k: usize = t_num(&n);
            t.length = EC1_LENGTH[k - 1];
            return Ok(t);
        }
        if let Some(k) = n.strip_prefix("hslm-a") {
            let k: usize = k.parse().map_err(|_| unknown(name))?;
            return hslm(k).ok_or_else(|| unknown(name));
        }
        if n == "etr500y" {
            return Ok(etr500y());
        }
        // the seed's trains A–D (ch. 8–9; its figures of A, C, D are lost): each the EC1 type the
        // seed's traffic grouping puts first under it, at the speed its crossing times suggest
        let abcd = |base: &str, kmh: f64| -> Result<Self> {
            let mut t = Self::catalogue(base)?;
            t.name = n.clone();
            t.speed = kmh / 3.6;
            Ok(t)
        };
        match n.as_str() {
            "train-a" => abcd("ec1-2", 160.0),
            "train-b" => abcd("etr500y", 250.0),
            "train-c" => abcd("ec1-5", 80.0),
            "train-d" => abcd("ec1-7", 120.0),
            _ => Err(unknown(name)),
        }
    }

    /// Load a user train file (first train in it).
    pub fn from_file(path: &std::path::Path) -> Result<Self> {
        let file = path.display().to_string();
        let text = vbi_io::read_text(path, vbi_io::MAX_TEXT_BYTES)
            .map_err(|e| CoreError::from(FileError { file: file.clone(), line: 0, field: "file".into(), reason: e.to_string() }))?;
        let mut all = Self::parse_csv(&text, &file)?;
        if all.is_empty() {
            return Err(CoreError::from(FileError { file, line: 1, field: "axles".into(), reason: "no axles".into() }));
        }
        Ok(all.remove(0).1)
    }

    /// Parse the CSV layout (see module docs) into (train_type, Train) pairs, in file order.
    #[deny(clippy::indexing_slicing)]
    pub fn parse_csv(text: &str, file: &str) -> Result<Vec<(String, Train)>> {
        let ferr = |line: usize, field: &str, reason: String| file_error(file, line, field, reason);
        let mut rdr = csv::ReaderBuilder::new().comment(Some(b'#')).trim(csv::Trim::All).from_reader(text.as_bytes());
        let headers = rdr.headers().map_err(|e| ferr(1, "header", e.to_string()))?.clone();
        let idx: Vec<usize> = CSV_COLUMNS
            .iter()
            .map(|w| {
                headers
                    .iter()
                    .position(|h| h == *w)
                    .ok_or_else(|| ferr(1, w, format!("missing column '{w}' (have: {})", headers.iter().collect::<Vec<_>>().join(","))))
            })
            .collect::<Result<_>>()?;
        let body_col = headers.iter().position(|h| h == "body_mass_kg");
        let mut out: Vec<(String, Train, Vec<i64>)> = Vec::new();
        for rec in rdr.records() {
            let rec = rec.map_err(|e| ferr(e.position().map(|p| p.line() as usize).unwrap_or(0), "row", e.to_string()))?;
            let row = CsvRow::parse(&rec, &idx, body_col, file)?;
            row.add_to(&mut out, file)?;
        }
        Ok(out
            .into_iter()
            .map(|(k, mut t, _)| {
                // overall length: the front overhang is repeated behind the last axle
                t.length = t.axles.last().map(|a| a.offset).unwrap_or(0.0) + t.axles.first().map(|a| a.offset).unwrap_or(0.0);
                (k, t)
            })
            .collect())
    }

    /// Write in the CSV layout (with the optional `body_mass_kg` column when body masses are known).
    pub fn to_csv(&self, train_type: &str) -> String {
        use std::fmt::Write;
        let mut s = String::from("train_type,description,speed_kmh,vehicle,vehicle_kind,axle,position_m,load_kN,body_mass_kg\n");
        let desc = self.name.replace([',', '"'], " ");
        for (i, a) in self.axles.iter().enumerate() {
            let bm = self
                .body_mass
                .as_ref()
                .and_then(|b| b.get(a.vehicle))
                .filter(|m| m.is_finite())
                .map(|m| format!("{m:?}"))
                .unwrap_or_default();
            let _ = writeln!(
                s,
                "{},{},{:?},{},{},{},{:?},{:?},{}",
                train_type,
                desc,
                self.speed * 3.6,
                a.vehicle + 1,
                self.vehicles[a.vehicle].kind.replace(',', " "),
                i + 1,
                a.offset,
                a.load / 1e3,
                bm
            );
        }
        s
    }

    /// Total static load (N).
    pub fn total_load(&self) -> f64 {
        self.axles.iter().map(|a| a.load).sum()
    }

    /// Axle indices of each vehicle.
    pub fn vehicle_axles(&self, v: usize) -> Vec<usize> {
        (0..self.axles.len()).filter(|&i| self.axles[i].vehicle == v).collect()
    }

    /// Bogie grouping (see module docs).
    pub fn bogies(&self) -> Vec<Bogie> {
        let mut groups: Vec<Bogie> = Vec::new();
        for v in 0..self.vehicles.len() {
            let ax = self.vehicle_axles(v);
            let mut cur: Vec<usize> = Vec::new();
            for &i in &ax {
                if let Some(&p) = cur.last() {
                    if self.axles[i].offset - self.axles[p].offset > BOGIE_MAX_WHEELBASE {
                        groups.push(Bogie { axles: std::mem::take(&mut cur), vehicles: vec![v] });
                    }
                }
                cur.push(i);
            }
            if !cur.is_empty() {
                groups.push(Bogie { axles: cur, vehicles: vec![v] });
            }
        }
        // merge lone axles at facing ends of consecutive vehicles into articulation bogies
        let mut out: Vec<Bogie> = Vec::new();
        for g in groups {
            if let Some(prev) = out.last_mut() {
                let pv = *prev.vehicles.last().expect("non-empty");
                if prev.axles.len() == 1 && g.axles.len() == 1 && prev.vehicles.len() == 1 && g.vehicles[0] == pv + 1 {
                    let (a, b) = (prev.axles[0], g.axles[0]);
                    let last_of_prev = *self.vehicle_axles(pv).last().expect("non-empty") == a;
                    let first_of_next = self.vehicle_axles(pv + 1)[0] == b;
                    // both vehicles must have at least one further support
                    let supported = self.vehicle_axles(pv).len() > 1 && self.vehicle_axles(pv + 1).len() > 1;
                    if last_of_prev && first_of_next && supported && self.axles[b].offset - self.axles[a].offset <= BOGIE_MAX_WHEELBASE {
                        prev.axles.push(b);
                        prev.vehicles.push(pv + 1);
                        continue;
                    }
                }
            }
            out.push(g);
        }
        out
    }

    /// Static mass (kg) carried by each vehicle's axles (shared bogies split equally).
    pub fn vehicle_static_mass(&self) -> Vec<f64> {
        let mut m = vec![0.0; self.vehicles.len()];
        for b in self.bogies() {
            let w: f64 = b.axles.iter().map(|&i| self.axles[i].load).sum::<f64>() / G;
            for &v in &b.vehicles {
                m[v] += w / b.vehicles.len() as f64;
            }
        }
        m
    }
}

fn unknown(name: &str) -> CoreError {
    CoreError::Unknown {
        kind: "train".into(),
        name: name.into(),
        known: "ec1-1..ec1-12, hslm-a1..hslm-a10, etr500y, train-a..train-d".into(),
    }
}

/// HSLM-A`k` (k = 1..10), see module docs.
fn hslm(k: usize) -> Option<Train> {
    const T: [(usize, f64, f64, f64); 10] = [
        (18, 18.0, 2.0, 170.0),
        (17, 19.0, 3.5, 200.0),
        (16, 20.0, 2.0, 180.0),
        (15, 21.0, 3.0, 190.0),
        (14, 22.0, 2.0, 170.0),
        (13, 23.0, 2.0, 180.0),
        (13, 24.0, 2.0, 190.0),
        (12, 25.0, 2.5, 190.0),
        (11, 26.0, 2.0, 210.0),
        (11, 27.0, 2.0, 210.0),
    ];
    let (n, dd, d, p) = *T.get(k.checked_sub(1)?)?;
    let p = p * 1e3;
    let mut axles = Vec::new();
    let mut vehicles = Vec::new();
    let push = |offs: &[f64], v: usize, axles: &mut Vec<Axle>| {
        for o in offs {
            axles.push(Axle { offset: *o, load: p, vehicle: v });
        }
    };
    let x0 = 3.0; // front overhang of the power car (buffer to first axle), assumed
    vehicles.push(Vehicle { kind: "power car".into(), role: VehicleRole::Locomotive });
    push(&[x0, x0 + 3.0, x0 + 14.0, x0 + 17.0], 0, &mut axles);
    // end coach 1: outer bogie, then articulation bogies at spacing D (centre to centre)
    let b0 = x0 + 17.0 + 3.525; // first axle of the end coach's outer bogie
    let c0 = b0 + d / 2.0; // its centre
    vehicles.push(Vehicle { kind: "end coach".into(), role: VehicleRole::PassengerCar });
    push(&[b0, b0 + d], 1, &mut axles);
    // articulation bogie j (j = 0..=n) centred at c0 + (j+1)·D, shared by coach j+1 and j+2
    for j in 0..=n {
        let c = c0 + (j as f64 + 1.0) * dd;
        // first axle belongs to the coach in front, second to the coach behind
        let front_vehicle = 1 + j;
        if vehicles.len() <= front_vehicle + 1 {
            let kind = if j == n { "end coach" } else { "coach" };
            vehicles.push(Vehicle { kind: kind.into(), role: VehicleRole::PassengerCar });
        }
        push(&[c - d / 2.0], front_vehicle, &mut axles);
        push(&[c + d / 2.0], front_vehicle + 1, &mut axles);
    }
    let ve = vehicles.len() - 1; // the rear end coach
    let c_end = c0 + (n as f64 + 2.0) * dd;
    push(&[c_end - d / 2.0, c_end + d / 2.0], ve, &mut axles);
    let r0 = c_end + d / 2.0 + 3.525;
    vehicles.push(Vehicle { kind: "power car".into(), role: VehicleRole::Locomotive });
    let vp = vehicles.len() - 1;
    push(&[r0, r0 + 3.0, r0 + 14.0, r0 + 17.0], vp, &mut axles);
    let length = r0 + 17.0 + x0;
    Some(Train { name: format!("hslm-a{k}"), speed: 300.0 / 3.6, axles, vehicles, length, body_mass: None })
}

/// The ETR500Y (seed §8.2), see module docs.
fn etr500y() -> Train {
    let mut axles = Vec::new();
    let mut vehicles = Vec::new();
    let mut body = Vec::new();
    let mut start = 0.0;
    let mut add = |len: f64, pivot: f64, load: f64, kind: &str, role: VehicleRole, mass: f64, start: &mut f64| {
        let v = vehicles.len();
        vehicles.push(Vehicle { kind: kind.into(), role });
        body.push(mass);
        let c1 = *start + (len - pivot) / 2.0;
        for c in [c1, c1 + pivot] {
            for o in [c - 1.5, c + 1.5] {
                axles.push(Axle { offset: o, load: load * 1e3, vehicle: v });
            }
        }
        *start += len;
    };
    add(19.7, 11.0, 176.4, "locomotive", VehicleRole::Locomotive, 55976.0, &mut start);
    for _ in 0..8 {
        add(26.1, 19.0, 112.9, "passenger car", VehicleRole::PassengerCar, 34231.0, &mut start);
    }
    add(19.7, 11.0, 176.4, "locomotive", VehicleRole::Locomotive, 55976.0, &mut start);
    Train { name: "etr500y".into(), speed: 200.0 / 3.6, axles, vehicles, length: start, body_mass: Some(body) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ec1_totals_match_the_standard() {
        // axles, ΣQ (kN), length (m) from EN 1991-2 Annex D (REFERENCE §3)
        let expect = [
            (54, 6630.0, 262.10),
            (44, 5300.0, 281.10),
            (60, 9400.0, 385.52),
            (30, 5100.0, 237.60),
            (96, 21600.0, 270.30),
            (76, 14310.0, 333.10),
            (46, 10350.0, 196.50),
            (46, 10350.0, 212.50),
            (24, 2960.0, 134.80),
            (32, 3600.0, 129.60),
            (46, 11350.0, 198.50),
            (46, 11350.0, 212.50),
        ];
        for (i, (n, q, l)) in expect.iter().enumerate() {
            let t = Train::catalogue(&format!("ec1-{}", i + 1)).unwrap();
            assert_eq!(t.axles.len(), *n, "type {}", i + 1);
            assert!((t.total_load() / 1e3 - q).abs() < 1e-6, "type {}: ΣQ {}", i + 1, t.total_load() / 1e3);
            // the rear overhang implied by the standard's length must be a plausible buffer overhang
            let rear = l - t.axles.last().unwrap().offset;
            assert!((0.5..=5.0).contains(&rear), "type {}: rear overhang {rear} m", i + 1);
        }
    }

    #[test]
    fn bogie_grouping() {
        let t5 = Train::catalogue("ec1-5").unwrap();
        let b = t5.bogies();
        assert_eq!(b.len(), 32);
        assert!(b.iter().all(|g| g.axles.len() == 3 && g.vehicles.len() == 1));
        let t6 = Train::catalogue("ec1-6").unwrap();
        assert!(t6.bogies().iter().any(|g| g.is_lone_wheelset()));
        let t4 = Train::catalogue("ec1-4").unwrap();
        let shared = t4.bogies().iter().filter(|g| g.vehicles.len() == 2).count();
        assert!(shared >= 8, "articulation bogies in type 4: {shared}");
        let t1 = Train::catalogue("ec1-1").unwrap();
        assert!(t1.bogies().iter().all(|g| g.vehicles.len() == 1 && g.axles.len() >= 2));
        let h = Train::catalogue("hslm-a1").unwrap();
        assert_eq!(h.axles.len(), 2 * 18 + 14);
        assert_eq!(h.bogies().iter().filter(|g| g.vehicles.len() == 2).count(), 19);
    }

    #[test]
    fn user_file_validation() {
        let head = "train_type,description,speed_kmh,vehicle,vehicle_kind,axle,position_m,load_kN\n";
        let ok = format!("{head}u,x,100,1,coach,1,2.0,100\nu,x,100,1,coach,2,4.5,100\n");
        let t = Train::parse_csv(&ok, "u.csv").unwrap();
        assert_eq!(t[0].1.axles.len(), 2);
        let overlap = format!("{head}u,x,100,1,coach,1,2.0,100\nu,x,100,1,coach,2,2.0,100\n");
        let e = Train::parse_csv(&overlap, "u.csv").unwrap_err().to_string();
        assert!(e.contains("u.csv:3") && e.contains("position_m"), "{e}");
        let neg = format!("{head}u,x,100,1,coach,1,2.0,-100\n");
        let e = Train::parse_csv(&neg, "u.csv").unwrap_err().to_string();
        assert!(e.contains("u.csv:2") && e.contains("load_kN") && e.contains("-100"), "{e}");
        let bad = format!("{head}u,x,fast,1,coach,1,2.0,100\n");
        assert!(Train::parse_csv(&bad, "u.csv").unwrap_err().to_string().contains("speed_kmh"));
        assert!(Train::catalogue("ec1-13").is_err());
    }

    #[test]
    fn etr500y_axle_loads() {
        let t = Train::catalogue("etr500y").unwrap();
        assert_eq!(t.axles.len(), 40);
        assert!((t.length - (2.0 * 19.7 + 8.0 * 26.1)).abs() < 1e-9);
    }
}

#[cfg(test)]
mod csv_tests {
    use super::*;
    #[test]
    fn csv_round_trip() {
        for n in ["etr500y", "ec1-4", "hslm-a3"] {
            let t = Train::catalogue(n).unwrap();
            let back = Train::parse_csv(&t.to_csv("x"), "mem").unwrap().remove(0).1;
            assert_eq!(back.axles.len(), t.axles.len());
            assert_eq!(back.vehicles, t.vehicles);
            assert_eq!(back.body_mass, t.body_mass);
            for (a, b) in t.axles.iter().zip(&back.axles) {
                assert_eq!(a.offset, b.offset);
                assert!((a.load - b.load).abs() <= 1e-9 * a.load);
            }
            assert!((back.speed - t.speed).abs() < 1e-12);
        }
    }
}
