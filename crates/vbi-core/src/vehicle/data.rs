//! Vehicle data per kind: the planar suspension and mass data (seed Table 7.2) and the spatial
//! ones of the 27-DOF model, the ETR500Y and freight-wagon defaults, and vehicle data files.
use crate::error::{invalid, Result};
use crate::train::VehicleRole;

/// Suspension and mass data of one vehicle class (seed Table 7.2: per axle / per bogie).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SuspensionData {
    /// Bogie mass M₁ (kg).
    pub bogie_mass: f64,
    /// Wheelset mass M_W (kg).
    pub wheel_mass: f64,
    /// Primary vertical stiffness K_V per axle (N/m).
    pub kp: f64,
    /// Primary vertical damping C_V per axle (N·s/m).
    pub cp: f64,
    /// Secondary vertical stiffness K_VV per bogie (N/m).
    pub ks: f64,
    /// Secondary vertical damping C_VV per bogie (N·s/m).
    pub cs: f64,
    /// Body pitch radius of gyration squared (m²), used by [`crate::vehicle::TwoDof`] and the spatial model.
    pub pitch_gyration_sq: f64,
    /// What the spatial (27-DOF) model needs besides (`[<kind>.lateral]` in a vehicle data file;
    /// absent: that kind cannot be modelled in 3D).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lateral: Option<LateralData>,
}

impl SuspensionData {
    /// ETR500Y locomotive (Table 7.2; r² from Table 8.1).
    pub const ETR500Y_LOCOMOTIVE: Self = Self {
        bogie_mass: 3896.0,
        wheel_mass: 2059.0,
        kp: 1_792_200.0,
        cp: 15_250.0,
        ks: 472_060.0,
        cs: 36_250.0,
        pitch_gyration_sq: 1_643_086.0 / 55_976.0,
        lateral: Some(LateralData::ETR500Y_LOCOMOTIVE),
    };
    /// ETR500Y passenger car.
    pub const ETR500Y_CAR: Self = Self {
        bogie_mass: 2760.0,
        wheel_mass: 1583.0,
        kp: 808_740.0,
        cp: 7_500.0,
        ks: 180_554.0,
        cs: 16_250.0,
        pitch_gyration_sq: 1_821_521.0 / 34_231.0,
        lateral: Some(LateralData::ETR500Y_CAR),
    };

    /// A typical four-axle freight wagon on two Y25 bogies (22.5 t axles): the bogie frame with
    /// its bolster ≈ 2.0 t, a wheelset ≈ 1.35 t; primary springs (two nests per axle, laden
    /// stage) ≈ 1.2 MN/m each, so 2.4 MN/m per axle, damped by Lenoir friction dampers taken as an
    /// equivalent linear 30 kN·s/m per axle; no secondary suspension — the body rests on the
    /// centre bowl and side bearers, taken as a stiff 50 MN/m per bogie with 100 kN·s/m; body
    /// pitch radius of gyration² = L²/12 for a 16 m body. Values of the order given for Y25
    /// bogies in S. Iwnicki (ed.), *Handbook of Railway Vehicle Dynamics*, CRC 2006 (freight
    /// bogie chapter) and UIC leaflet 510-2 (wheelsets) — cited from memory, not checked against
    /// the sources: a documented typical set, not measured data.
    pub const FREIGHT_WAGON: Self = Self {
        bogie_mass: 2000.0,
        wheel_mass: 1350.0,
        kp: 2_400_000.0,
        cp: 30_000.0,
        ks: 50_000_000.0,
        cs: 100_000.0,
        pitch_gyration_sq: 16.0 * 16.0 / 12.0,
        lateral: Some(LateralData::FREIGHT_WAGON),
    };

    /// Scale stiffness and damping (the seed's "doubled suspension" case uses 2).
    pub fn scaled(mut self, factor: f64) -> Self {
        self.kp *= factor;
        self.cp *= factor;
        self.ks *= factor;
        self.cs *= factor;
        if let Some(l) = &mut self.lateral {
            l.kpy *= factor;
            l.cpy *= factor;
            l.ksy *= factor;
            l.csy *= factor;
        }
        self
    }

    pub(crate) fn validate(&self, what: &str) -> Result<()> {
        for (f, v) in [
            ("bogie_mass", self.bogie_mass),
            ("wheel_mass", self.wheel_mass),
            ("kp", self.kp),
            ("cp", self.cp),
            ("ks", self.ks),
            ("cs", self.cs),
            ("pitch_gyration_sq", self.pitch_gyration_sq),
        ] {
            crate::error::non_negative(&format!("{what}.{f}"), v)?;
        }
        if let Some(l) = &self.lateral {
            if let Some((f, v, rule)) = l.first_invalid() {
                return Err(invalid(format!("{what}.lateral.{f}"), v, rule));
            }
        }
        Ok(())
    }
}

/// Suspension and mass data for a whole train, by vehicle kind: the **vehicle data file**
/// (`vbi-fmu vehicle --vehicles V.toml`, `vbi assess --vehicles V.toml`), TOML:
///
/// ```toml
/// [locomotive]            # locomotives
/// bogie_mass = 3896.0     # kg, one bogie frame (M₁)
/// wheel_mass = 2059.0     # kg, one wheelset (M_W, unsprung)
/// kp = 1792200.0          # N/m, primary vertical stiffness per axle (K_V)
/// cp = 15250.0            # N·s/m, primary vertical damping per axle (C_V)
/// ks = 472060.0           # N/m, secondary vertical stiffness per bogie (K_VV)
/// cs = 36250.0            # N·s/m, secondary vertical damping per bogie (C_VV)
/// pitch_gyration_sq = 29.35   # m², body pitch radius of gyration squared (2dof, 27dof)
/// [locomotive.lateral]    # optional: what the 27dof model needs besides
/// roll_gyration_sq = 0.953    # m², body I_x/M
/// yaw_gyration_sq = 29.13     # m², body I_z/M
/// bogie_inertia = [3115.0, 3534.6, 8107.0]   # kg m², bogie roll, pitch, yaw
/// wheel_roll_inertia = 1164.0 # kg m²
/// kpy = 165642.0          # N/m, primary lateral stiffness per axle (both sides)
/// cpy = 0.0               # N·s/m, primary lateral damping per axle
/// ksy = 146070.0          # N/m, secondary lateral stiffness per bogie
/// csy = 9250.0            # N·s/m, secondary lateral damping per bogie
/// primary_half_gauge = 1.0     # m, lateral half spacing of the primary springs
/// secondary_half_gauge = 1.0   # m, of the secondary springs
/// axle_height = 0.45      # m above the rail (wheel radius); bogie_height, secondary_height,
/// bogie_height = 0.6      # body_height: centres of gravity and secondary springs above the rail
/// secondary_height = 0.9
/// body_height = 1.6
/// [car]                   # passenger cars (same fields)
/// [wagon]                 # freight wagons (same fields)
/// ```
/// Every table and every field is required, except the `lateral` tables (a kind without one
/// cannot be modelled with `27dof`); unknown fields are refused; masses and gyration must
/// be > 0, stiffness and damping ≥ 0. The built-in default ([`Suspensions::default`]) is the
/// ETR500Y locomotive and car of seed Table 7.2 and the typical freight wagon
/// [`SuspensionData::FREIGHT_WAGON`]; [`Suspensions::seed`] is the seed's own rule (§7.3: the
/// locomotive's data for freight wagons too), used by the chapter-7 study.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Suspensions {
    /// For locomotives.
    pub locomotive: SuspensionData,
    /// For passenger cars.
    pub car: SuspensionData,
    /// For freight wagons.
    pub wagon: SuspensionData,
}

impl Default for Suspensions {
    fn default() -> Self {
        Self { locomotive: SuspensionData::ETR500Y_LOCOMOTIVE, car: SuspensionData::ETR500Y_CAR, wagon: SuspensionData::FREIGHT_WAGON }
    }
}

impl Suspensions {
    /// The seed's rule (§7.3): ETR500Y locomotive data for locomotives and freight wagons, car
    /// data for passenger cars.
    pub fn seed() -> Self {
        Self { locomotive: SuspensionData::ETR500Y_LOCOMOTIVE, car: SuspensionData::ETR500Y_CAR, wagon: SuspensionData::ETR500Y_LOCOMOTIVE }
    }

    /// Data for a role.
    pub fn for_role(&self, r: VehicleRole) -> &SuspensionData {
        match r {
            VehicleRole::Locomotive => &self.locomotive,
            VehicleRole::FreightWagon => &self.wagon,
            VehicleRole::PassengerCar => &self.car,
        }
    }

    /// All scaled (stiffness and damping).
    pub fn scaled(&self, f: f64) -> Self {
        Self { locomotive: self.locomotive.scaled(f), car: self.car.scaled(f), wagon: self.wagon.scaled(f) }
    }

    /// Parse and validate a vehicle data file (see the type's docs); errors name the file, the
    /// line and the field.
    #[deny(clippy::indexing_slicing)]
    pub fn parse(text: &str, file: &str) -> Result<Self> {
        let s: Suspensions = vbi_io::parse_toml(text).map_err(|(line, field, msg)| crate::error::file_error(file, line, &field, msg))?;
        for (kind, d) in [("locomotive", &s.locomotive), ("car", &s.car), ("wagon", &s.wagon)] {
            for (f, v, strict) in [
                ("bogie_mass", d.bogie_mass, true),
                ("wheel_mass", d.wheel_mass, true),
                ("kp", d.kp, false),
                ("cp", d.cp, false),
                ("ks", d.ks, false),
                ("cs", d.cs, false),
                ("pitch_gyration_sq", d.pitch_gyration_sq, true),
            ] {
                let ok = v.is_finite() && if strict { v > 0.0 } else { v >= 0.0 };
                if !ok {
                    let line = line_of(text, kind, f);
                    return Err(crate::error::file_error(
                        file,
                        line,
                        &format!("{kind}.{f}"),
                        format!("{v} must be {}", if strict { "> 0" } else { ">= 0" }),
                    ));
                }
            }
            if let Some((f, v, rule)) = d.lateral.as_ref().and_then(|l| l.first_invalid()) {
                let key = f.split('[').next().unwrap_or(&f);
                let line = line_of(text, &format!("{kind}.lateral"), key);
                return Err(crate::error::file_error(file, line, &format!("{kind}.lateral.{f}"), format!("{v} {rule}")));
            }
        }
        Ok(s)
    }

    /// Read a vehicle data file.
    pub fn load(path: &std::path::Path) -> Result<Self> {
        let file = path.display().to_string();
        let text =
            vbi_io::read_text(path, vbi_io::MAX_TEXT_BYTES).map_err(|e| crate::error::file_error(&file, 0, "file", e.to_string()))?;
        Self::parse(&text, &file)
    }

    /// The data as a vehicle data file (parses back to the same values).
    pub fn to_text(&self) -> String {
        toml::to_string(self).unwrap_or_default()
    }
}

/// The line of `key` inside table `[table]` (0 when not found).
fn line_of(text: &str, table: &str, key: &str) -> usize {
    let mut inside = false;
    for (i, l) in text.lines().enumerate() {
        let t = l.trim();
        if t.starts_with('[') {
            inside = t.trim_start_matches('[').trim_end_matches(']').trim() == table;
        } else if inside && t.split('=').next().map(str::trim) == Some(key) {
            return i + 1;
        }
    }
    0
}

/// The spatial data of one vehicle kind, beside its planar [`crate::vehicle::SuspensionData`]
/// (`[<kind>.lateral]` in a vehicle data file). Stiffness and damping per axle (primary) and per
/// bogie (secondary), both sides together, like the planar data; heights above the rail.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LateralData {
    /// Body roll radius of gyration squared, I_x/M (m²).
    pub roll_gyration_sq: f64,
    /// Body yaw radius of gyration squared, I_z/M (m²).
    pub yaw_gyration_sq: f64,
    /// Bogie frame inertias about x, y, z (roll, pitch, yaw; kg m²).
    pub bogie_inertia: [f64; 3],
    /// Wheelset roll inertia (kg m²).
    pub wheel_roll_inertia: f64,
    /// Primary lateral stiffness per axle (N/m).
    pub kpy: f64,
    /// Primary lateral damping per axle (N·s/m).
    pub cpy: f64,
    /// Secondary lateral stiffness per bogie (N/m).
    pub ksy: f64,
    /// Secondary lateral damping per bogie (N·s/m).
    pub csy: f64,
    /// Lateral half spacing of the primary springs (m).
    pub primary_half_gauge: f64,
    /// Lateral half spacing of the secondary springs (m).
    pub secondary_half_gauge: f64,
    /// Height of the axles (wheel radius) above the rail (m).
    pub axle_height: f64,
    /// Height of a bogie's centre of gravity above the rail (m).
    pub bogie_height: f64,
    /// Height of the secondary springs above the rail (m).
    pub secondary_height: f64,
    /// Height of the body's centre of gravity above the rail (m).
    pub body_height: f64,
}

impl LateralData {
    /// ETR500Y locomotive: [`crate::test_models::Car3dData::ETR500Y_LOCOMOTIVE`] and [`crate::test_models::Car3dGeometry::etr500y`]
    /// (per side values doubled).
    pub const ETR500Y_LOCOMOTIVE: Self = Self {
        roll_gyration_sq: 53_366.0 / 55_976.0,
        yaw_gyration_sq: 1_630_520.0 / 55_976.0,
        bogie_inertia: [3115.0, 2504.0 * 3896.0 / 2760.0, 8107.0],
        wheel_roll_inertia: 1164.0,
        kpy: 2.0 * 82_821.0,
        cpy: 0.0,
        ksy: 2.0 * 73_035.0,
        csy: 2.0 * 4625.0,
        primary_half_gauge: 1.0,
        secondary_half_gauge: 1.0,
        axle_height: 0.45,
        bogie_height: 0.60,
        secondary_height: 0.90,
        body_height: 1.60,
    };
    /// ETR500Y passenger car: [`crate::test_models::Car3dData::ETR500Y_CAR`] and [`crate::test_models::Car3dGeometry::etr500y`].
    pub const ETR500Y_CAR: Self = Self {
        roll_gyration_sq: 54_642.0 / 34_231.0,
        yaw_gyration_sq: 1_760_619.0 / 34_231.0,
        bogie_inertia: [2304.0, 2504.0, 4071.0],
        wheel_roll_inertia: 753.0,
        kpy: 2.0 * 82_821.0 * 404_370.0 / 896_100.0,
        cpy: 0.0,
        ksy: 2.0 * 32_054.0,
        csy: 2.0 * 5000.0,
        primary_half_gauge: 1.0,
        secondary_half_gauge: 1.0,
        axle_height: 0.45,
        bogie_height: 0.60,
        secondary_height: 0.90,
        body_height: 1.80,
    };
    /// A typical four-axle freight wagon on Y25 bogies (with
    /// [`crate::vehicle::SuspensionData::FREIGHT_WAGON`]): primary lateral stiffness of the axle
    /// guidance ≈ 1 MN/m per axle box, so 2 MN/m per axle, with an equivalent linear 20 kN·s/m of
    /// the friction damping; the centre bowl and side bearers as a stiff lateral 20 MN/m per
    /// bogie with 50 kN·s/m; body 2.9 m wide and 3 m high: roll gyration² (2.9² + 3²)/12 = 1.45
    /// m², yaw gyration² = 16²/12 m²; bogie frame inertias (roll, pitch, yaw) 1000, 1500, 2000
    /// kg m², wheelset roll inertia 700 kg m²; springs 1.0 m (primary) and 0.9 m (side bearers)
    /// from the centreline, axle 0.46 m, bogie 0.55 m, centre bowl 0.90 m and the laden body's
    /// centre of gravity 1.80 m above the rail. Orders of magnitude for Y25 bogies (Iwnicki, ed.,
    /// *Handbook of Railway Vehicle Dynamics*, CRC 2006), cited from memory and not checked: a
    /// typical set, not measured data.
    pub const FREIGHT_WAGON: Self = Self {
        roll_gyration_sq: (2.9 * 2.9 + 3.0 * 3.0) / 12.0,
        yaw_gyration_sq: 16.0 * 16.0 / 12.0,
        bogie_inertia: [1000.0, 1500.0, 2000.0],
        wheel_roll_inertia: 700.0,
        kpy: 2_000_000.0,
        cpy: 20_000.0,
        ksy: 20_000_000.0,
        csy: 50_000.0,
        primary_half_gauge: 1.0,
        secondary_half_gauge: 0.9,
        axle_height: 0.46,
        bogie_height: 0.55,
        secondary_height: 0.90,
        body_height: 1.80,
    };

    /// The first field out of its range: (name, value, rule).
    pub fn first_invalid(&self) -> Option<(String, f64, &'static str)> {
        let mut pos = vec![
            ("roll_gyration_sq".to_string(), self.roll_gyration_sq),
            ("yaw_gyration_sq".into(), self.yaw_gyration_sq),
            ("wheel_roll_inertia".into(), self.wheel_roll_inertia),
            ("primary_half_gauge".into(), self.primary_half_gauge),
            ("secondary_half_gauge".into(), self.secondary_half_gauge),
            ("axle_height".into(), self.axle_height),
        ];
        for (k, v) in self.bogie_inertia.iter().enumerate() {
            pos.push((format!("bogie_inertia[{k}]"), *v));
        }
        if let Some((f, v)) = pos.into_iter().find(|(_, v)| !(v.is_finite() && *v > 0.0)) {
            return Some((f, v, "must be > 0"));
        }
        let nonneg = [
            ("kpy", self.kpy),
            ("cpy", self.cpy),
            ("ksy", self.ksy),
            ("csy", self.csy),
            ("bogie_height", self.bogie_height),
            ("secondary_height", self.secondary_height),
            ("body_height", self.body_height),
        ];
        nonneg.into_iter().find(|(_, v)| !(v.is_finite() && *v >= 0.0)).map(|(f, v)| (f.to_string(), v, "must be >= 0"))
    }
}
