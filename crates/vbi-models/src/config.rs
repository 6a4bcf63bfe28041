//! Tiny `key,value` configuration files in FMU resources, validated with file/line/field messages.
use std::collections::BTreeMap;

/// Parsed key/value pairs with their line numbers.
#[derive(Debug, Clone, Default)]
pub struct Config {
    file: String,
    entries: BTreeMap<String, (usize, String)>,
}

impl Config {
    /// Parse `key,value` lines (`#` comments).
    pub fn parse(text: &str, file: &str) -> Result<Self, String> {
        let mut entries = BTreeMap::new();
        for (i, raw) in text.lines().enumerate() {
            let line = raw.split('#').next().unwrap_or("").trim();
            if line.is_empty() {
                continue;
            }
            let Some((k, v)) = line.split_once(',') else {
                return Err(format!("{file}:{}: expected 'key,value', found '{line}'", i + 1));
            };
            if entries.insert(k.trim().to_string(), (i + 1, v.trim().to_string())).is_some() {
                return Err(format!("{file}:{}: field '{}' given twice", i + 1, k.trim()));
            }
        }
        Ok(Self { file: file.into(), entries })
    }

    /// A string field.
    pub fn str(&self, key: &str) -> Option<&str> {
        self.entries.get(key).map(|(_, v)| v.as_str())
    }

    /// A number field with a check.
    pub fn num(&self, key: &str, default: f64, ok: impl Fn(f64) -> bool, rule: &str) -> Result<f64, String> {
        match self.entries.get(key) {
            None => Ok(default),
            Some((line, v)) => {
                let x: f64 = v.parse().map_err(|_| format!("{}:{line}: field '{key}': '{v}' is not a number", self.file))?;
                if x.is_finite() && ok(x) {
                    Ok(x)
                } else {
                    Err(format!("{}:{line}: field '{key}': {x} {rule}", self.file))
                }
            }
        }
    }

    /// Reject unknown keys.
    pub fn only(&self, keys: &[&str]) -> Result<(), String> {
        for (k, (line, _)) in &self.entries {
            if !keys.contains(&k.as_str()) {
                return Err(format!("{}:{line}: unknown field '{k}' (known: {})", self.file, keys.join(", ")));
            }
        }
        Ok(())
    }
}

/// Read a resource file, with the path in the error.
pub fn read(dir: Option<&std::path::Path>, name: &str) -> Result<(String, String), String> {
    let dir = dir.ok_or_else(|| format!("no resource location given; this FMU needs resources/{name}"))?;
    let p = dir.join(name);
    let s = std::fs::read_to_string(&p).map_err(|e| format!("{}: {e}", p.display()))?;
    Ok((s, p.display().to_string()))
}
