//! The `key=value` fields of one line of the project's comma-separated data files (frame
//! descriptions, evidence sets), read with the errors every reader owes its user: the file, the
//! line and the field, a key given twice, a value that is not a finite number, a key nobody reads
//! ([`Fields::finish`]).

/// A data file that could not be parsed or failed validation. Shown as `file:line: field 'f':
/// reason`, or `file: field 'f': reason` when the whole file is concerned (line 0: a row that is
/// missing, two rows that disagree).
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
#[error("{file}{}: field '{field}': {reason}", if *line > 0 { format!(":{line}") } else { String::new() })]
pub struct FileError {
    /// The file (path or built-in name).
    pub file: String,
    /// 1-based line number (0 if the whole file is concerned).
    pub line: usize,
    /// The column / field name.
    pub field: String,
    /// What went wrong.
    pub reason: String,
}

impl FileError {
    /// The error of `field` on `line` of `file`.
    pub fn new(file: &str, line: usize, field: &str, reason: impl Into<String>) -> Self {
        FileError { file: file.into(), line, field: field.into(), reason: reason.into() }
    }
}

/// The data rows of a comma-separated text: `(1-based line, the row without its comment, its
/// comma-separated items trimmed)`, skipping blank and comment-only lines (`#` starts a comment).
pub fn rows(text: &str) -> impl Iterator<Item = (usize, &str, Vec<&str>)> {
    text.lines().enumerate().filter_map(|(i, raw)| {
        let body = raw.split('#').next().unwrap_or("").trim();
        (!body.is_empty()).then(|| (i + 1, body, body.split(',').map(str::trim).collect()))
    })
}

/// A finite number, or the error naming the field.
pub fn number(file: &str, line: usize, field: &str, v: &str) -> Result<f64, FileError> {
    let x: f64 = v.parse().map_err(|_| FileError::new(file, line, field, format!("'{v}' is not a number")))?;
    if x.is_finite() {
        Ok(x)
    } else {
        Err(FileError::new(file, line, field, format!("{v} is not finite")))
    }
}

/// The `key=value` items of one line, each marked when read.
pub struct Fields<'a> {
    file: &'a str,
    line: usize,
    kv: Vec<(&'a str, &'a str, bool)>,
}

impl<'a> Fields<'a> {
    /// The items of `line` of `file`; an item without `=` or a key given twice is refused.
    pub fn new(file: &'a str, line: usize, items: &[&'a str]) -> Result<Self, FileError> {
        let mut kv: Vec<(&str, &str, bool)> = Vec::with_capacity(items.len());
        for it in items {
            let Some((k, v)) = it.split_once('=') else {
                return Err(FileError::new(file, line, it.trim(), "expected key=value"));
            };
            let (k, v) = (k.trim(), v.trim());
            if kv.iter().any(|(kk, _, _)| *kk == k) {
                return Err(FileError::new(file, line, k, "given twice"));
            }
            kv.push((k, v, false));
        }
        Ok(Fields { file, line, kv })
    }
    /// The file.
    pub fn file(&self) -> &'a str {
        self.file
    }
    /// The line.
    pub fn line(&self) -> usize {
        self.line
    }
    /// An error of `field` on this line.
    pub fn err(&self, field: &str, reason: impl Into<String>) -> FileError {
        FileError::new(self.file, self.line, field, reason)
    }
    /// The value of `key`, if given.
    pub fn get(&mut self, key: &str) -> Option<&'a str> {
        let e = self.kv.iter_mut().find(|(k, _, _)| *k == key)?;
        e.2 = true;
        Some(e.1)
    }
    /// The value of `key`, which must be given.
    pub fn req(&mut self, key: &str) -> Result<&'a str, FileError> {
        self.get(key).ok_or_else(|| self.err(key, "missing"))
    }
    /// A finite number, if given.
    pub fn num(&mut self, key: &str) -> Result<Option<f64>, FileError> {
        self.get(key).map(|v| number(self.file, self.line, key, v)).transpose()
    }
    /// A finite number, which must be given.
    pub fn req_num(&mut self, key: &str) -> Result<f64, FileError> {
        self.num(key)?.ok_or_else(|| self.err(key, "missing"))
    }
    /// A number > 0, which must be given.
    pub fn positive(&mut self, key: &str) -> Result<f64, FileError> {
        let x = self.req_num(key)?;
        if x > 0.0 {
            Ok(x)
        } else {
            Err(self.err(key, format!("{x} must be > 0")))
        }
    }
    /// A number > 0, if given.
    pub fn opt_positive(&mut self, key: &str) -> Result<Option<f64>, FileError> {
        match self.num(key)? {
            Some(x) if x <= 0.0 => Err(self.err(key, format!("{x} must be > 0"))),
            o => Ok(o),
        }
    }
    /// Refuse a key nobody read.
    pub fn finish(&self) -> Result<(), FileError> {
        match self.kv.iter().find(|(_, _, used)| !used) {
            Some((k, _, _)) => Err(self.err(k, "unknown field")),
            None => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_are_read_once_each_and_refused_by_line_and_field() {
        let mut f = Fields::new("a.txt", 3, &["x=1.5", " y = -2 ", "name=s"]).unwrap();
        assert_eq!(f.req_num("x").unwrap(), 1.5);
        assert_eq!(f.num("y").unwrap(), Some(-2.0));
        assert_eq!(f.num("z").unwrap(), None);
        assert_eq!(f.finish().unwrap_err().to_string(), "a.txt:3: field 'name': unknown field");
        assert_eq!(f.get("name"), Some("s"));
        assert!(f.finish().is_ok());
        assert_eq!(f.positive("y").unwrap_err().to_string(), "a.txt:3: field 'y': -2 must be > 0");
        assert_eq!(f.req("w").unwrap_err().to_string(), "a.txt:3: field 'w': missing");
        let e = |items: &[&str]| Fields::new("a.txt", 4, items).err().unwrap().to_string();
        assert_eq!(e(&["x=1", "x=2"]), "a.txt:4: field 'x': given twice");
        assert_eq!(e(&["x"]), "a.txt:4: field 'x': expected key=value");
        let mut g = Fields::new("a.txt", 5, &["v=inf", "w=abc"]).unwrap();
        assert_eq!(g.num("v").unwrap_err().to_string(), "a.txt:5: field 'v': inf is not finite");
        assert_eq!(g.num("w").unwrap_err().to_string(), "a.txt:5: field 'w': 'abc' is not a number");
        assert_eq!(FileError::new("b", 0, "f", "r").to_string(), "b: field 'f': r");
        let r: Vec<(usize, &str, Vec<&str>)> = rows("a, b # c\n\n  # only a comment\nd,e=1 ").collect();
        assert_eq!(r, vec![(1, "a, b", vec!["a", "b"]), (4, "d,e=1", vec!["d", "e=1"])]);
    }
}
