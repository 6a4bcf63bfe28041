//! Writing `.fmu` archives: `modelDescription.xml` (from the [`ModelDescription`]),
//! `binaries/linux64/<modelIdentifier>.so`, and `resources/`. Zip entries use forward slashes.
use crate::ModelDescription;
use std::io::Write;
use std::path::Path;

/// Errors of the packager.
#[derive(Debug, thiserror::Error)]
pub enum PackageError {
    /// I/O on a named path.
    #[error("{path}: {source}")]
    Io {
        /// Path.
        path: String,
        /// Cause.
        source: std::io::Error,
    },
    /// Zip writing.
    #[error("zip: {0}")]
    Zip(#[from] zip::result::ZipError),
}

/// Write an FMU to `out` (written to a temporary file in the same directory, then renamed).
pub fn write_fmu(out: &Path, desc: &ModelDescription, shared_lib: &Path, resources: &[(String, Vec<u8>)]) -> Result<(), PackageError> {
    let io = |p: &Path| {
        let p = p.display().to_string();
        move |source| PackageError::Io { path: p, source }
    };
    let lib = std::fs::read(shared_lib).map_err(io(shared_lib))?;
    if let Some(dir) = out.parent() {
        if !dir.as_os_str().is_empty() {
            std::fs::create_dir_all(dir).map_err(io(dir))?;
        }
    }
    let tmp = out.with_extension("fmu.part");
    {
        let f = std::fs::File::create(&tmp).map_err(io(&tmp))?;
        let mut z = zip::ZipWriter::new(f);
        let opt = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated).unix_permissions(0o644);
        z.start_file("modelDescription.xml", opt)?;
        z.write_all(desc.to_xml().as_bytes()).map_err(io(out))?;
        z.add_directory("binaries/", opt)?;
        z.add_directory("binaries/linux64/", opt)?;
        z.start_file(format!("binaries/linux64/{}.so", desc.model_identifier), opt.unix_permissions(0o755))?;
        z.write_all(&lib).map_err(io(out))?;
        z.add_directory("resources/", opt)?;
        for (name, data) in resources {
            z.start_file(format!("resources/{name}"), opt)?;
            z.write_all(data).map_err(io(out))?;
        }
        z.finish()?;
    }
    std::fs::rename(&tmp, out).map_err(io(out))?;
    Ok(())
}
