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

/// A unit with its SI base exponents (kg, m, s, rad), when integer exponents can express it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unit {
    /// Name.
    pub name: &'static str,
    /// Exponents of kg, m, s, rad for `<BaseUnit>`; `None`: declared by name only.
    pub base: Option<(i32, i32, i32, i32)>,
}

/// Units known to the export layer.
pub const UNITS: &[Unit] = &[
    Unit { name: "m", base: Some((0, 1, 0, 0)) },
    Unit { name: "m/s", base: Some((0, 1, -1, 0)) },
    Unit { name: "m/s2", base: Some((0, 1, -2, 0)) },
    Unit { name: "N", base: Some((1, 1, -2, 0)) },
    Unit { name: "N.m", base: Some((1, 2, -2, 0)) },
    Unit { name: "rad", base: Some((0, 0, 0, 1)) },
    Unit { name: "rad/s", base: Some((0, 0, -1, 1)) },
    Unit { name: "rad/s2", base: Some((0, 0, -2, 1)) },
    Unit { name: "s", base: Some((0, 0, 1, 0)) },
    Unit { name: "kg", base: Some((1, 0, 0, 0)) },
    // modal coordinates of mass-normalised modes: m·kg^½. FMI 2.0 BaseUnit exponents are
    // integers, so this unit cannot be expressed by one; it is declared by name only.
    Unit { name: "m.kg0.5", base: None },
    Unit { name: "1", base: Some((0, 0, 0, 0)) },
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
        let mut w = Xml(Writer::new_with_indent(Vec::new(), b' ', 2));
        w.ev(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)));
        let tool = concat!("vbi-fmi-export ", env!("CARGO_PKG_VERSION"));
        w.start(
            "fmiModelDescription",
            &[
                ("fmiVersion", "2.0"),
                ("modelName", &self.model_name),
                ("guid", guid),
                ("description", &self.description),
                ("generationTool", tool),
                ("variableNamingConvention", "structured"),
                ("numberOfEventIndicators", "0"),
            ],
        );
        w.empty(
            "CoSimulation",
            &[
                ("modelIdentifier", &self.model_identifier),
                ("needsExecutionTool", "false"),
                ("canHandleVariableCommunicationStepSize", "true"),
                ("canInterpolateInputs", "false"),
                ("maxOutputDerivativeOrder", "0"),
                ("canRunAsynchronuously", "false"),
                ("canBeInstantiatedOnlyOncePerProcess", "false"),
                ("canNotUseMemoryManagementFunctions", "true"),
                ("canGetAndSetFMUstate", "true"),
                ("canSerializeFMUstate", "true"),
                ("providesDirectionalDerivative", "false"),
            ],
        );
        self.write_units(&mut w);
        w.start("LogCategories", &[]);
        for (n, d) in LOG_CATEGORIES {
            w.empty("Category", &[("name", n), ("description", d)]);
        }
        w.end("LogCategories");
        let (t0, t1, h) = self.default_experiment;
        w.empty("DefaultExperiment", &[("startTime", &fmt(t0)), ("stopTime", &fmt(t1)), ("stepSize", &fmt(h))]);
        w.start("ModelVariables", &[]);
        for v in &self.variables {
            write_variable(&mut w, v);
        }
        w.end("ModelVariables");
        self.write_structure(&mut w);
        w.end("fmiModelDescription");
        String::from_utf8(w.0.into_inner()).expect("quick-xml writes UTF-8")
    }

    /// `UnitDefinitions`: the units used, each with its `BaseUnit` when it has one.
    fn write_units(&self, w: &mut Xml) {
        let used: Vec<&Unit> = UNITS.iter().filter(|u| self.variables.iter().any(|v| v.unit == Some(u.name))).collect();
        if used.is_empty() {
            return;
        }
        w.start("UnitDefinitions", &[]);
        for u in used {
            w.start("Unit", &[("name", u.name)]);
            if let Some((kg, m, s, rad)) = u.base {
                let exps: Vec<(&str, String)> = [("kg", kg), ("m", m), ("s", s), ("rad", rad)]
                    .into_iter()
                    .filter(|(_, x)| *x != 0)
                    .map(|(k, x)| (k, x.to_string()))
                    .collect();
                let attrs: Vec<(&str, &str)> = exps.iter().map(|(k, x)| (*k, x.as_str())).collect();
                w.empty("BaseUnit", &attrs);
            }
            w.end("Unit");
        }
        w.end("UnitDefinitions");
    }

    /// `ModelStructure`: every output (no direct feedthrough) and the initial unknowns.
    fn write_structure(&self, w: &mut Xml) {
        w.start("ModelStructure", &[]);
        let index_of = |c: Causality| -> Vec<usize> {
            self.variables.iter().enumerate().filter(|(_, v)| v.causality == c).map(|(i, _)| i + 1).collect()
        };
        let (outs, calc) = (index_of(Causality::Output), index_of(Causality::CalculatedParameter));
        if !outs.is_empty() {
            w.start("Outputs", &[]);
            for i in &outs {
                w.empty("Unknown", &[("index", &i.to_string()), ("dependencies", "")]);
            }
            w.end("Outputs");
            w.start("InitialUnknowns", &[]);
            let mut all: Vec<usize> = outs.iter().chain(&calc).copied().collect();
            all.sort_unstable();
            for i in &all {
                w.empty("Unknown", &[("index", &i.to_string())]);
            }
            w.end("InitialUnknowns");
        }
        w.end("ModelStructure");
    }
}

/// The XML writer with the few element shapes a model description needs.
struct Xml(Writer<Vec<u8>>);

impl Xml {
    fn ev(&mut self, e: Event) {
        self.0.write_event(e).expect("writing to a Vec cannot fail");
    }
    fn element<'a>(name: &'a str, attrs: &[(&str, &str)]) -> BytesStart<'a> {
        let mut e = BytesStart::new(name);
        for a in attrs {
            e.push_attribute(*a);
        }
        e
    }
    fn start(&mut self, name: &str, attrs: &[(&str, &str)]) {
        self.ev(Event::Start(Self::element(name, attrs)));
    }
    fn empty(&mut self, name: &str, attrs: &[(&str, &str)]) {
        self.ev(Event::Empty(Self::element(name, attrs)));
    }
    fn end(&mut self, name: &str) {
        self.ev(Event::End(BytesEnd::new(name)));
    }
}

fn write_variable(w: &mut Xml, v: &RealVariable) {
    let vr = v.vr.to_string();
    let mut attrs: Vec<(&str, &str)> = vec![("name", &v.name), ("valueReference", &vr)];
    if !v.description.is_empty() {
        attrs.push(("description", &v.description));
    }
    attrs.extend_from_slice(match v.causality {
        Causality::Parameter => &[("causality", "parameter"), ("variability", "fixed"), ("initial", "exact")][..],
        Causality::Input => &[("causality", "input"), ("variability", "continuous")][..],
        Causality::Output => &[("causality", "output"), ("variability", "continuous")][..],
        Causality::CalculatedParameter => &[("causality", "calculatedParameter"), ("variability", "fixed"), ("initial", "calculated")][..],
    });
    w.start("ScalarVariable", &attrs);
    let start = fmt(v.start.unwrap_or(0.0));
    let mut real: Vec<(&str, &str)> = Vec::new();
    if let Some(u) = v.unit {
        real.push(("unit", u));
    }
    if matches!(v.causality, Causality::Parameter | Causality::Input) {
        real.push(("start", &start));
    }
    w.empty("Real", &real);
    w.end("ScalarVariable");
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
