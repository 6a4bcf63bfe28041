//! Tiny `key,value` configuration files in FMU resources, validated with file/line/field messages.
use crate::error::{ModelError, Result};
use std::collections::BTreeMap;
use vbi_fe::FileError;

/// Parsed key/value pairs with their line numbers.
#[derive(Debug, Clone, Default)]
pub struct Config {
    file: String,
    entries: BTreeMap<String, (usize, String)>,
}

fn file_error(file: &str, line: usize, field: &str, reason: String) -> ModelError {
    ModelError::Config(FileError { file: file.into(), line, field: field.into(), reason })
}

impl Config {
    /// Parse `key,value` lines (`#` comments).
    pub fn parse(text: &str, file: &str) -> Result<Self> {
        let mut entries = BTreeMap::new();
        for (i, raw) in text.lines().enumerate() {
            let line = raw.split('#').next().unwrap_or("").trim();
            if line.is_empty() {
                continue;
            }
            let Some((k, v)) = line.split_once(',') else {
                return Err(file_error(file, i + 1, "-", format!("expected 'key,value', found '{line}'")));
            };
            if entries.insert(k.trim().to_string(), (i + 1, v.trim().to_string())).is_some() {
                return Err(file_error(file, i + 1, k.trim(), "given twice".into()));
            }
        }
        Ok(Self { file: file.into(), entries })
    }

    /// A string field.
    pub fn str(&self, key: &str) -> Option<&str> {
        self.entries.get(key).map(|(_, v)| v.as_str())
    }

    /// A number field with a check.
    pub fn num(&self, key: &str, default: f64, ok: impl Fn(f64) -> bool, rule: &str) -> Result<f64> {
        match self.entries.get(key) {
            None => Ok(default),
            Some((line, v)) => {
                let x: f64 = v.parse().map_err(|_| file_error(&self.file, *line, key, format!("'{v}' is not a number")))?;
                if x.is_finite() && ok(x) {
                    Ok(x)
                } else {
                    Err(file_error(&self.file, *line, key, format!("{x} {rule}")))
                }
            }
        }
    }

    /// A field parsed with `FromStr` (e.g. an enum), or `default` when absent.
    pub fn parse_field<T: std::str::FromStr>(&self, key: &str, default: T) -> Result<T>
    where
        T::Err: std::fmt::Display,
    {
        match self.entries.get(key) {
            None => Ok(default),
            Some((line, v)) => v.parse().map_err(|e: T::Err| file_error(&self.file, *line, key, e.to_string())),
        }
    }

    /// Reject unknown keys.
    pub fn only(&self, keys: &[&str]) -> Result<()> {
        for (k, (line, _)) in &self.entries {
            if !keys.contains(&k.as_str()) {
                return Err(file_error(&self.file, *line, k, format!("unknown field (known: {})", keys.join(", "))));
            }
        }
        Ok(())
    }
}

/// Read a resource file, with the path in the error.
pub fn read(dir: Option<&std::path::Path>, name: &str) -> Result<(String, String)> {
    let dir = dir.ok_or_else(|| ModelError::Resource {
        name: name.into(),
        reason: format!("no resource location given; this FMU needs resources/{name}"),
    })?;
    let p = dir.join(name);
    let s = vbi_io::read_text(&p, vbi_io::MAX_TEXT_BYTES)
        .map_err(|e| ModelError::Resource { name: p.display().to_string(), reason: e.to_string() })?;
    Ok((s, p.display().to_string()))
}
