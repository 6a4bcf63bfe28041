//! The model description: one Rust value from which both `modelDescription.xml` and the GUID that
//! the binary checks are generated.
//!
//! The XML follows the FMI 2.0 schema's fixed child order (CoSimulation, UnitDefinitions,
//! LogCategories, DefaultExperiment, ModelVariables, ModelStructure). Rules applied (REFERENCE §1):
//! inputs carry `start` and no `initial`; outputs carry no `start`; parameters are
//! `variability="fixed"`, `initial="exact"` with a start; every unit used is defined; ModelStructure
//! indices are 1-based positions in ModelVariables; outputs list `dependencies=""` (no direct
//! feedthrough: an output changes only through fmi2DoStep).
//!
//! The GUID is a 128-bit FNV-1a hash of the XML written with an empty GUID, formatted as a UUID:
//! any change of variables, units, names or defaults changes it.
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, Event};
use quick_xml::Writer;

/// Causality of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    /// Fixed parameter, set before initialization.
    Parameter,
    /// Input, set before each step.
    Input,
    /// Output, read after each step.
    Output,
    /// A constant computed from the resources (e.g. the track's extent); read-only.
    CalculatedParameter,
}

/// A real scalar variable.
#[derive(Debug, Clone, PartialEq)]
pub struct RealVariable {
    /// Structured name, e.g. `contact[3].Fz`.
    pub name: String,
    /// Value reference.
    pub vr: u32,
    /// Causality.
    pub causality: Causality,
    /// Start value (parameters and inputs).
    pub start: Option<f64>,
    /// Unit name (must be in the unit table).
    pub unit: Option<&'static str>,
    /// Human description.
    pub description: String,
}

/// A unit with SI base exponents (kg, m, s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unit {
    /// Name.
    pub name: &'static str,
    /// kg exponent.
    pub kg: i32,
    /// m exponent.
    pub m: i32,
    /// s exponent.
    pub s: i32,
}

/// Units known to the export layer.
pub const UNITS: &[Unit] = &[
    Unit { name: "m", kg: 0, m: 1, s: 0 },
    Unit { name: "m/s", kg: 0, m: 1, s: -1 },
    Unit { name: "m/s2", kg: 0, m: 1, s: -2 },
    Unit { name: "N", kg: 1, m: 1, s: -2 },
    Unit { name: "s", kg: 0, m: 0, s: 1 },
    Unit { name: "kg", kg: 1, m: 0, s: 0 },
    Unit { name: "m.kg0.5", kg: 1, m: 1, s: 0 },
    Unit { name: "1", kg: 0, m: 0, s: 0 },
];

/// Log categories declared and used.
pub const LOG_CATEGORIES: &[(&str, &str)] =
    &[("logStatusError", "Errors"), ("logStatusWarning", "Warnings"), ("logInfo", "Life cycle and step information")];

/// The full description of one FMU.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelDescription {
    /// modelName.
    pub model_name: String,
    /// modelIdentifier (shared-library name).
    pub model_identifier: String,
    /// Description text.
    pub description: String,
    /// DefaultExperiment: start, stop, step.
    pub default_experiment: (f64, f64, f64),
    /// Variables (value references must be unique).
    pub variables: Vec<RealVariable>,
}

impl ModelDescription {
    /// New, empty.
    pub fn new(model_name: &str, model_identifier: &str, description: &str) -> Self {
        Self {
            model_name: model_name.into(),
            model_identifier: model_identifier.into(),
            description: description.into(),
            default_experiment: (0.0, 1.0, 1e-3),
            variables: vec![],
        }
    }

    /// Append a variable with the next value reference; returns it.
    pub fn add(&mut self, name: String, causality: Causality, start: Option<f64>, unit: Option<&'static str>, description: &str) -> u32 {
        let vr = self.variables.len() as u32;
        self.variables.push(RealVariable { name, vr, causality, start, unit, description: description.into() });
        vr
    }

    /// Variable by value reference (value references are positions).
    pub fn variable(&self, vr: u32) -> Option<&RealVariable> {
        self.variables.get(vr as usize).filter(|v| v.vr == vr)
    }

    /// The start value of every variable, indexed by value reference (0 where it has none).
    pub fn start_values(&self) -> Vec<f64> {
        let mut v = vec![0.0; self.variables.iter().map(|x| x.vr as usize + 1).max().unwrap_or(0)];
        for x in &self.variables {
            v[x.vr as usize] = x.start.unwrap_or(0.0);
        }
        v
    }

    /// Value reference by name.
    pub fn vr_of(&self, name: &str) -> Option<u32> {
        self.variables.iter().find(|v| v.name == name).map(|v| v.vr)
    }

    /// The GUID (see module docs).
    pub fn guid(&self) -> String {
        let xml = self.xml_with_guid("");
        let (a, b) = fnv128(xml.as_bytes());
        format!(
            "{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}",
            (a >> 32) as u32,
            (a >> 16) as u16,
            a as u16,
            (b >> 48) as u16,
            b & 0xffff_ffff_ffff
        )
    }

    /// The complete `modelDescription.xml`.
    pub fn to_xml(&self) -> String {
        self.xml_with_guid(&self.guid())
    }

    fn xml_with_guid(&self, guid: &str) -> String {
        let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
        let ev = |w: &mut Writer<Vec<u8>>, e: Event| w.write_event(e).expect("writing to a Vec cannot fail");
        ev(&mut w, Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)));
        let mut root = BytesStart::new("fmiModelDescription");
        root.push_attribute(("fmiVersion", "2.0"));
        root.push_attribute(("modelName", self.model_name.as_str()));
        root.push_attribute(("guid", guid));
        root.push_attribute(("description", self.description.as_str()));
        root.push_attribute(("generationTool", concat!("vbi fmi-export ", env!("CARGO_PKG_VERSION"))));
        root.push_attribute(("variableNamingConvention", "structured"));
        root.push_attribute(("numberOfEventIndicators", "0"));
        ev(&mut w, Event::Start(root));
        let mut cs = BytesStart::new("CoSimulation");
        cs.push_attribute(("modelIdentifier", self.model_identifier.as_str()));
        cs.push_attribute(("needsExecutionTool", "false"));
        cs.push_attribute(("canHandleVariableCommunicationStepSize", "true"));
        cs.push_attribute(("canInterpolateInputs", "false"));
        cs.push_attribute(("maxOutputDerivativeOrder", "0"));
        cs.push_attribute(("canRunAsynchronuously", "false"));
        cs.push_attribute(("canBeInstantiatedOnlyOncePerProcess", "false"));
        cs.push_attribute(("canNotUseMemoryManagementFunctions", "true"));
        cs.push_attribute(("canGetAndSetFMUstate", "true"));
        cs.push_attribute(("canSerializeFMUstate", "true"));
        cs.push_attribute(("providesDirectionalDerivative", "false"));
        ev(&mut w, Event::Empty(cs));
        // units actually used
        let used: Vec<&Unit> = UNITS.iter().filter(|u| self.variables.iter().any(|v| v.unit == Some(u.name))).collect();
        if !used.is_empty() {
            ev(&mut w, Event::Start(BytesStart::new("UnitDefinitions")));
            for u in used {
                let mut e = BytesStart::new("Unit");
                e.push_attribute(("name", u.name));
                ev(&mut w, Event::Start(e));
                let mut b = BytesStart::new("BaseUnit");
                for (k, x) in [("kg", u.kg), ("m", u.m), ("s", u.s)] {
                    if x != 0 {
                        b.push_attribute((k, x.to_string().as_str()));
                    }
                }
                ev(&mut w, Event::Empty(b));
                ev(&mut w, Event::End(BytesEnd::new("Unit")));
            }
            ev(&mut w, Event::End(BytesEnd::new("UnitDefinitions")));
        }
        ev(&mut w, Event::Start(BytesStart::new("LogCategories")));
        for (n, d) in LOG_CATEGORIES {
            let mut e = BytesStart::new("Category");
            e.push_attribute(("name", *n));
            e.push_attribute(("description", *d));
            ev(&mut w, Event::Empty(e));
        }
        ev(&mut w, Event::End(BytesEnd::new("LogCategories")));
        let mut de = BytesStart::new("DefaultExperiment");
        de.push_attribute(("startTime", fmt(self.default_experiment.0).as_str()));
        de.push_attribute(("stopTime", fmt(self.default_experiment.1).as_str()));
        de.push_attribute(("stepSize", fmt(self.default_experiment.2).as_str()));
        ev(&mut w, Event::Empty(de));
        ev(&mut w, Event::Start(BytesStart::new("ModelVariables")));
        for v in &self.variables {
            let mut e = BytesStart::new("ScalarVariable");
            e.push_attribute(("name", v.name.as_str()));
            e.push_attribute(("valueReference", v.vr.to_string().as_str()));
            if !v.description.is_empty() {
                e.push_attribute(("description", v.description.as_str()));
            }
            match v.causality {
                Causality::Parameter => {
                    e.push_attribute(("causality", "parameter"));
                    e.push_attribute(("variability", "fixed"));
                    e.push_attribute(("initial", "exact"));
                }
                Causality::Input => {
                    e.push_attribute(("causality", "input"));
                    e.push_attribute(("variability", "continuous"));
                }
                Causality::Output => {
                    e.push_attribute(("causality", "output"));
                    e.push_attribute(("variability", "continuous"));
                }
                Causality::CalculatedParameter => {
                    e.push_attribute(("causality", "calculatedParameter"));
                    e.push_attribute(("variability", "fixed"));
                    e.push_attribute(("initial", "calculated"));
                }
            }
            ev(&mut w, Event::Start(e));
            let mut r = BytesStart::new("Real");
            if let Some(u) = v.unit {
                r.push_attribute(("unit", u));
            }
            if matches!(v.causality, Causality::Parameter | Causality::Input) {
                r.push_attribute(("start", fmt(v.start.unwrap_or(0.0)).as_str()));
            }
            ev(&mut w, Event::Empty(r));
            ev(&mut w, Event::End(BytesEnd::new("ScalarVariable")));
        }
        ev(&mut w, Event::End(BytesEnd::new("ModelVariables")));
        ev(&mut w, Event::Start(BytesStart::new("ModelStructure")));
        let outs: Vec<usize> =
            self.variables.iter().enumerate().filter(|(_, v)| v.causality == Causality::Output).map(|(i, _)| i + 1).collect();
        let calc: Vec<usize> =
            self.variables.iter().enumerate().filter(|(_, v)| v.causality == Causality::CalculatedParameter).map(|(i, _)| i + 1).collect();
        if !outs.is_empty() {
            ev(&mut w, Event::Start(BytesStart::new("Outputs")));
            for i in &outs {
                let mut u = BytesStart::new("Unknown");
                u.push_attribute(("index", i.to_string().as_str()));
                u.push_attribute(("dependencies", ""));
                ev(&mut w, Event::Empty(u));
            }
            ev(&mut w, Event::End(BytesEnd::new("Outputs")));
            ev(&mut w, Event::Start(BytesStart::new("InitialUnknowns")));
            let mut all: Vec<usize> = outs.iter().chain(&calc).copied().collect();
            all.sort_unstable();
            for i in &all {
                let mut u = BytesStart::new("Unknown");
                u.push_attribute(("index", i.to_string().as_str()));
                ev(&mut w, Event::Empty(u));
            }
            ev(&mut w, Event::End(BytesEnd::new("InitialUnknowns")));
        }
        ev(&mut w, Event::End(BytesEnd::new("ModelStructure")));
        ev(&mut w, Event::End(BytesEnd::new("fmiModelDescription")));
        String::from_utf8(w.into_inner()).expect("quick-xml writes UTF-8")
    }
}

fn fmt(x: f64) -> String {
    // shortest representation that round-trips
    format!("{x:?}")
}

/// The standard 64-bit FNV-1a offset basis.
pub const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;

/// A second offset basis, for the upper half of [`fnv128`].
const FNV_OFFSET_2: u64 = 0x6c62_272e_07bb_0142;

/// 128-bit FNV-1a as two 64-bit halves with different offset bases.
pub fn fnv128(data: &[u8]) -> (u64, u64) {
    (fnv64(data, FNV_OFFSET), fnv64(data, FNV_OFFSET_2))
}

/// 64-bit FNV-1a with a given offset basis.
pub fn fnv64(data: &[u8], basis: u64) -> u64 {
    let mut h = basis;
    for b in data {
        h ^= *b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn xml_is_well_formed_and_guid_tracks_content() {
        let mut d = ModelDescription::new("m", "m", "test");
        d.add("speed".into(), Causality::Parameter, Some(10.0), Some("m/s"), "speed");
        d.add("contact[1].z".into(), Causality::Input, Some(0.0), Some("m"), "");
        d.add("contact[1].Fz".into(), Causality::Output, None, Some("N"), "");
        let xml = d.to_xml();
        let mut r = quick_xml::Reader::from_str(&xml);
        loop {
            match r.read_event() {
                Ok(quick_xml::events::Event::Eof) => break,
                Ok(_) => {}
                Err(e) => panic!("{e}"),
            }
        }
        assert!(xml.contains(&d.guid()));
        assert!(xml.contains(r#"<Unknown index="3" dependencies=""/>"#));
        let g = d.guid();
        d.variables[0].start = Some(11.0);
        assert_ne!(g, d.guid());
    }
}
