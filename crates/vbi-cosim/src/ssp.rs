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

/// The text of `SystemStructure.ssd` for a scenario whose FMUs have the given interfaces.
pub fn system_structure(sc: &Scenario, ifaces: &[Interface], system_name: &str) -> Result<String> {
    let links = crate::connect::links(sc, ifaces)?;
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    let mut ev = |e: Event| w.write_event(e).map_err(|e| CosimError::io("SystemStructure.ssd", std::io::Error::other(e)));
    ev(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))?;
    let mut root = BytesStart::new("ssd:SystemStructureDescription");
    for (k, v) in NS {
        root.push_attribute((k, v));
    }
    root.push_attribute(("version", "1.0"));
    root.push_attribute(("name", system_name));
    root.push_attribute(("generationTool", concat!("vbi ", env!("CARGO_PKG_VERSION"))));
    ev(Event::Start(root))?;
    ev(Event::Start(BytesStart::new("ssd:System").with_attributes([("name", system_name)])))?;
    ev(Event::Start(BytesStart::new("ssd:Elements")))?;
    for (i, (f, iface)) in sc.fmu.iter().zip(ifaces).enumerate() {
        let source = format!("resources/{}.fmu", f.name);
        ev(Event::Start(BytesStart::new("ssd:Component").with_attributes([
            ("name", f.name.as_str()),
            ("type", "application/x-fmu-sharedlibrary"),
            ("source", source.as_str()),
        ])))?;
        // connectors: every variable of this instance that a link uses
        let mut used: Vec<(&str, &str)> = Vec::new();
        for l in &links {
            for (inst, name, kind) in [(l.src, &l.name, "output"), (l.dst, &l.dst_name, "input")] {
                let var = name.split_once('.').map(|x| x.1).unwrap_or(name);
                if inst == i && !used.iter().any(|(v, _)| *v == var) {
                    used.push((var, kind));
                }
            }
        }
        ev(Event::Start(BytesStart::new("ssd:Connectors")))?;
        for (var, kind) in &used {
            ev(Event::Start(BytesStart::new("ssd:Connector").with_attributes([("name", *var), ("kind", *kind)])))?;
            ev(Event::Empty(BytesStart::new("ssc:Real")))?;
            ev(Event::End(BytesEnd::new("ssd:Connector")))?;
        }
        ev(Event::End(BytesEnd::new("ssd:Connectors")))?;
        if !f.parameters.is_empty() {
            for k in f.parameters.keys() {
                if !iface.var(k).is_some_and(|v| v.causality == Causality::Parameter) {
                    return Err(CosimError::UnknownVariable {
                        context: format!("fmu '{}' parameters", f.name),
                        instance: f.name.clone(),
                        variable: k.clone(),
                        wanted: "parameter",
                    });
                }
            }
            ev(Event::Start(BytesStart::new("ssd:ParameterBindings")))?;
            ev(Event::Start(BytesStart::new("ssd:ParameterBinding")))?;
            ev(Event::Start(BytesStart::new("ssd:ParameterValues")))?;
            let set = format!("{}_parameters", f.name);
            ev(Event::Start(BytesStart::new("ssv:ParameterSet").with_attributes([("version", "1.0"), ("name", set.as_str())])))?;
            ev(Event::Start(BytesStart::new("ssv:Parameters")))?;
            for (k, v) in &f.parameters {
                ev(Event::Start(BytesStart::new("ssv:Parameter").with_attributes([("name", k.as_str())])))?;
                let value = format!("{v:?}");
                ev(Event::Empty(BytesStart::new("ssv:Real").with_attributes([("value", value.as_str())])))?;
                ev(Event::End(BytesEnd::new("ssv:Parameter")))?;
            }
            for end in ["ssv:Parameters", "ssv:ParameterSet", "ssd:ParameterValues", "ssd:ParameterBinding", "ssd:ParameterBindings"] {
                ev(Event::End(BytesEnd::new(end)))?;
            }
        }
        ev(Event::End(BytesEnd::new("ssd:Component")))?;
    }
    ev(Event::End(BytesEnd::new("ssd:Elements")))?;
    ev(Event::Start(BytesStart::new("ssd:Connections")))?;
    for l in &links {
        let var = |n: &str| n.split_once('.').map(|x| x.1.to_string()).unwrap_or_default();
        let (sv, dv) = (var(&l.name), var(&l.dst_name));
        ev(Event::Empty(BytesStart::new("ssd:Connection").with_attributes([
            ("startElement", sc.fmu[l.src].name.as_str()),
            ("startConnector", sv.as_str()),
            ("endElement", sc.fmu[l.dst].name.as_str()),
            ("endConnector", dv.as_str()),
        ])))?;
    }
    ev(Event::End(BytesEnd::new("ssd:Connections")))?;
    ev(Event::End(BytesEnd::new("ssd:System")))?;
    let start = format!("{:?}", sc.time.start);
    let mut de = BytesStart::new("ssd:DefaultExperiment").with_attributes([("startTime", start.as_str())]);
    let stop = sc.time.end.map(|e| format!("{e:?}"));
    if let Some(s) = &stop {
        de.push_attribute(("stopTime", s.as_str()));
    }
    ev(Event::Start(de))?;
    ev(Event::Start(BytesStart::new("ssd:Annotations")))?;
    ev(Event::Start(BytesStart::new("ssc:Annotation").with_attributes([("type", "com.opensimulationplatform")])))?;
    ev(Event::Start(BytesStart::new("osp:Algorithm")))?;
    let step = format!("{:?}", sc.time.step);
    ev(Event::Empty(BytesStart::new("osp:FixedStepAlgorithm").with_attributes([("baseStepSize", step.as_str())])))?;
    for end in ["osp:Algorithm", "ssc:Annotation", "ssd:Annotations", "ssd:DefaultExperiment", "ssd:SystemStructureDescription"] {
        ev(Event::End(BytesEnd::new(end)))?;
    }
    String::from_utf8(w.into_inner()).map_err(|e| CosimError::io("SystemStructure.ssd", std::io::Error::other(e)))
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
