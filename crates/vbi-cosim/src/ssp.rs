//! A scenario as an SSP 1.0 package (`.ssp`), the format OMSimulator, libcosim and commercial
//! tools read: `SystemStructure.ssd` at the archive root and the FMUs under `resources/`.
//!
//! The system description holds one `ssd:Component` per FMU instance (`source =
//! "resources/<instance>.fmu"`), its `ssd:Connectors` (every connected variable with its kind and
//! `ssc:Real` type), one `ssd:ParameterBinding` with the scenario's parameter values inline
//! (`ssv:ParameterSet`), the `ssd:Connections` of the scenario (by name and the explicit ones,
//! [`crate::connect`]), and `ssd:DefaultExperiment` with the start and stop time. The Open
//! Simulation Platform annotation `osp:FixedStepAlgorithm baseStepSize` carries the communication
//! step (libcosim needs it).
//!
//! What the package does **not** carry is the strong coupling: SSP describes the data flow, not the
//! iteration. A third-party master runs it with its own (non-iterative, Jacobi) algorithm; see
//! `docs/interface.md` for what that costs and what a master must do to match `vbi run`'s strong
//! scheme. Written atomically; an existing path is refused ([`CosimError::Exists`]).
use crate::error::{CosimError, Result};
use crate::fmu::{Interface, Vars};
use crate::scenario::Scenario;
use fmi::fmi2::schema::Causality;
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, Event};
use quick_xml::Writer;
use std::io::Write;
use std::path::Path;

const NS: [(&str, &str); 4] = [
    ("xmlns:ssd", "http://ssp-standard.org/SSP1/SystemStructureDescription"),
    ("xmlns:ssc", "http://ssp-standard.org/SSP1/SystemStructureCommon"),
    ("xmlns:ssv", "http://ssp-standard.org/SSP1/SystemStructureParameterValues"),
    ("xmlns:osp", "http://opensimulationplatform.com/SSP/OSPAnnotations"),
];

/// An XML writer whose errors are [`CosimError`]s.
struct Xml(Writer<Vec<u8>>);

impl Xml {
    fn ev(&mut self, e: Event) -> Result<()> {
        self.0.write_event(e).map_err(|e| CosimError::io("SystemStructure.ssd", std::io::Error::other(e)))
    }
    fn tag<'a>(name: &'a str, attrs: &[(&str, &str)]) -> BytesStart<'a> {
        let mut e = BytesStart::new(name);
        for a in attrs {
            e.push_attribute(*a);
        }
        e
    }
    fn start(&mut self, name: &str, attrs: &[(&str, &str)]) -> Result<()> {
        self.ev(Event::Start(Self::tag(name, attrs)))
    }
    fn empty(&mut self, name: &str, attrs: &[(&str, &str)]) -> Result<()> {
        self.ev(Event::Empty(Self::tag(name, attrs)))
    }
    fn end(&mut self, names: &[&str]) -> Result<()> {
        names.iter().try_for_each(|n| self.ev(Event::End(BytesEnd::new(*n))))
    }
}

/// The variable part of `<instance>.<variable>`.
fn var(name: &str) -> &str {
    name.split_once('.').map(|x| x.1).unwrap_or(name)
}

/// The text of `SystemStructure.ssd` for a scenario whose FMUs have the given interfaces.
pub fn system_structure(sc: &Scenario, ifaces: &[Interface], system_name: &str) -> Result<String> {
    let links = crate::connect::links(sc, ifaces)?;
    let mut w = Xml(Writer::new_with_indent(Vec::new(), b' ', 2));
    w.ev(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))?;
    let tool = concat!("vbi ", env!("CARGO_PKG_VERSION"));
    let mut root: Vec<(&str, &str)> = NS.to_vec();
    root.extend([("version", "1.0"), ("name", system_name), ("generationTool", tool)]);
    w.start("ssd:SystemStructureDescription", &root)?;
    w.start("ssd:System", &[("name", system_name)])?;
    w.start("ssd:Elements", &[])?;
    for (i, (f, iface)) in sc.fmu.iter().zip(ifaces).enumerate() {
        component(&mut w, i, f, iface, &links)?;
    }
    w.end(&["ssd:Elements"])?;
    w.start("ssd:Connections", &[])?;
    for l in &links {
        let attrs = [
            ("startElement", sc.fmu[l.src].name.as_str()),
            ("startConnector", var(&l.name)),
            ("endElement", sc.fmu[l.dst].name.as_str()),
            ("endConnector", var(&l.dst_name)),
        ];
        w.empty("ssd:Connection", &attrs)?;
    }
    w.end(&["ssd:Connections", "ssd:System"])?;
    let (start, stop, step) = (format!("{:?}", sc.time.start), sc.time.end.map(|e| format!("{e:?}")), format!("{:?}", sc.time.step));
    let mut de = vec![("startTime", start.as_str())];
    if let Some(s) = &stop {
        de.push(("stopTime", s.as_str()));
    }
    w.start("ssd:DefaultExperiment", &de)?;
    w.start("ssd:Annotations", &[])?;
    w.start("ssc:Annotation", &[("type", "com.opensimulationplatform")])?;
    w.start("osp:Algorithm", &[])?;
    w.empty("osp:FixedStepAlgorithm", &[("baseStepSize", &step)])?;
    w.end(&["osp:Algorithm", "ssc:Annotation", "ssd:Annotations", "ssd:DefaultExperiment", "ssd:SystemStructureDescription"])?;
    String::from_utf8(w.0.into_inner()).map_err(|e| CosimError::io("SystemStructure.ssd", std::io::Error::other(e)))
}

/// One `ssd:Component`: its connectors (every variable of instance `i` a link uses) and its
/// parameter values.
fn component(w: &mut Xml, i: usize, f: &crate::scenario::FmuEntry, iface: &Interface, links: &[crate::master::Link]) -> Result<()> {
    let source = format!("resources/{}.fmu", f.name);
    w.start("ssd:Component", &[("name", &f.name), ("type", "application/x-fmu-sharedlibrary"), ("source", &source)])?;
    let mut used: Vec<(&str, &str)> = Vec::new();
    for l in links {
        for (inst, name, kind) in [(l.src, &l.name, "output"), (l.dst, &l.dst_name, "input")] {
            if inst == i && !used.iter().any(|(v, _)| *v == var(name)) {
                used.push((var(name), kind));
            }
        }
    }
    w.start("ssd:Connectors", &[])?;
    for (v, kind) in &used {
        w.start("ssd:Connector", &[("name", v), ("kind", kind)])?;
        w.empty("ssc:Real", &[])?;
        w.end(&["ssd:Connector"])?;
    }
    w.end(&["ssd:Connectors"])?;
    if !f.parameters.is_empty() {
        parameters(w, f, iface)?;
    }
    w.end(&["ssd:Component"])
}

/// The component's parameter values, inline (libcosim applies only the first binding of a
/// component, so all go into one).
fn parameters(w: &mut Xml, f: &crate::scenario::FmuEntry, iface: &Interface) -> Result<()> {
    if let Some(k) = f.parameters.keys().find(|k| !iface.var(k).is_some_and(|v| v.causality == Causality::Parameter)) {
        return Err(CosimError::UnknownVariable {
            context: format!("fmu '{}' parameters", f.name),
            instance: f.name.clone(),
            variable: k.clone(),
            wanted: "parameter",
        });
    }
    w.start("ssd:ParameterBindings", &[])?;
    w.start("ssd:ParameterBinding", &[])?;
    w.start("ssd:ParameterValues", &[])?;
    let set = format!("{}_parameters", f.name);
    w.start("ssv:ParameterSet", &[("version", "1.0"), ("name", &set)])?;
    w.start("ssv:Parameters", &[])?;
    for (k, v) in &f.parameters {
        w.start("ssv:Parameter", &[("name", k)])?;
        w.empty("ssv:Real", &[("value", &format!("{v:?}"))])?;
        w.end(&["ssv:Parameter"])?;
    }
    w.end(&["ssv:Parameters", "ssv:ParameterSet", "ssd:ParameterValues", "ssd:ParameterBinding", "ssd:ParameterBindings"])
}

/// Write the scenario as an `.ssp` package at `out` (refused if it exists; written to a temporary
/// file in the same directory, then renamed).
pub fn write_ssp(sc: &Scenario, out: &Path) -> Result<()> {
    if out.exists() {
        return Err(CosimError::Exists { path: out.into() });
    }
    sc.validate()?;
    let ifaces = sc.fmu.iter().map(|f| Interface::read(&f.name, &f.path)).collect::<Result<Vec<_>>>()?;
    let name = out.file_stem().and_then(|s| s.to_str()).unwrap_or("vbi").replace(|c: char| !c.is_ascii_alphanumeric() && c != '_', "_");
    let ssd = system_structure(sc, &ifaces, &name)?;
    let tmp = out.with_extension("ssp.part");
    let io = |e| CosimError::io(&tmp, e);
    let zerr = |e: zip::result::ZipError| CosimError::io(out, std::io::Error::other(e));
    let result = (|| -> Result<()> {
        let f = std::fs::File::create(&tmp).map_err(io)?;
        let mut z = zip::ZipWriter::new(f);
        let opt = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated).unix_permissions(0o644);
        z.start_file("SystemStructure.ssd", opt).map_err(zerr)?;
        z.write_all(ssd.as_bytes()).map_err(io)?;
        for f in &sc.fmu {
            let data = std::fs::read(&f.path).map_err(|e| CosimError::io(&f.path, e))?;
            // FMUs are zip archives already: store them
            let stored =
                zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored).unix_permissions(0o644);
            z.start_file(format!("resources/{}.fmu", f.name), stored).map_err(zerr)?;
            z.write_all(&data).map_err(io)?;
        }
        let f = z.finish().map_err(zerr)?;
        f.sync_all().map_err(io)?;
        Ok(())
    })();
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(e);
    }
    if out.exists() {
        let _ = std::fs::remove_file(&tmp);
        return Err(CosimError::Exists { path: out.into() });
    }
    std::fs::rename(&tmp, out).map_err(|e| CosimError::io(out, e))
}
