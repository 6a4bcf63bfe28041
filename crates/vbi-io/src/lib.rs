//! # Reading untrusted input within a budget
//!
//! Every file the tool reads comes from a user, and a user's file can be anything: a FIFO or
//! `/dev/zero` that never ends, a 50 GB log given by mistake, or a 20-line file that asks for
//! 10¹¹ channels. The readers of all crates go through this one, the smallest crate of the
//! workspace (no physics, nothing of ours below it), so that the class of failure is closed at
//! one place:
//!
//! * [`read_text`] opens **regular files only** (a device, FIFO, socket or directory is refused
//!   before a byte is read) and refuses a file larger than its limit before reading it; the read
//!   itself is bounded too (`take`), so a file that grows while it is read cannot run away.
//! * [`Budget`] checks a request (channels, samples, DOFs, time steps) **before** anything is
//!   allocated and says what it would cost: "1.0e12 time steps × 96 channels × 8 B ≈ 768 GB; the
//!   limit is 1.0e8 time steps; pass --max-steps to raise it".
//! * [`toml_line`] turns a TOML parser's byte span into the 1-based line a user sees (the
//!   line of the first offending byte, so that an error at the start of line 3 is on line 3).
//!
//! The limits are set by the physics of the tool's problems, with a wide margin: a railway bridge
//! has at most a few hundred spans of a few metres of mesh; a train at most a few hundred axles; a
//! passage lasts minutes. A request beyond them is far more likely a typo than a model.
#![deny(clippy::indexing_slicing)]
pub mod cache;
pub mod fields;

use std::io::Read;
use std::path::Path;

/// The largest text file read by default (bytes): 256 MiB, two orders above the largest data
/// the tool ships (a 10⁷-sample stress history is ≈ 200 MB of CSV, the limit's order).
pub const MAX_TEXT_BYTES: u64 = 256 << 20;

/// A file that cannot be read.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum ReadError {
    /// Not there, no permission, not UTF-8, an I/O error.
    #[error("{path}: {reason}")]
    Io {
        /// The path as given.
        path: String,
        /// The cause.
        reason: String,
    },
    /// A device, FIFO, socket or directory.
    #[error("{path}: not a regular file ({kind}); data must be a regular file")]
    NotRegular {
        /// The path as given.
        path: String,
        /// What it is.
        kind: &'static str,
    },
    /// Larger than the limit.
    #[error("{path}: {size} bytes is more than the limit of {limit} bytes for this kind of file")]
    TooLarge {
        /// The path as given.
        path: String,
        /// Its size (bytes; at least, if it grew while being read).
        size: u64,
        /// The limit.
        limit: u64,
    },
}

fn kind_of(ft: std::fs::FileType) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    if ft.is_dir() {
        "a directory"
    } else if ft.is_char_device() {
        "a character device"
    } else if ft.is_block_device() {
        "a block device"
    } else if ft.is_fifo() {
        "a FIFO"
    } else if ft.is_socket() {
        "a socket"
    } else {
        "not a file"
    }
}

/// Read a regular file of at most `limit` bytes as UTF-8 text.
pub fn read_text(path: &Path, limit: u64) -> Result<String, ReadError> {
    let bytes = read_bytes(path, limit)?;
    String::from_utf8(bytes).map_err(|e| ReadError::Io {
        path: path.display().to_string(),
        reason: format!("not UTF-8 text (byte {} is invalid)", e.utf8_error().valid_up_to() + 1),
    })
}

/// Read a regular file of at most `limit` bytes.
pub fn read_bytes(path: &Path, limit: u64) -> Result<Vec<u8>, ReadError> {
    let name = path.display().to_string();
    let io = |e: std::io::Error| ReadError::Io { path: name.clone(), reason: e.to_string() };
    // the type of what the path names, following links, before opening it: opening a FIFO blocks
    let meta = std::fs::metadata(path).map_err(io)?;
    if !meta.file_type().is_file() {
        return Err(ReadError::NotRegular { path: name, kind: kind_of(meta.file_type()) });
    }
    if meta.len() > limit {
        return Err(ReadError::TooLarge { path: name, size: meta.len(), limit });
    }
    // non-blocking: should the path have been swapped for a FIFO since, open() returns at once
    // (and the check below refuses it); on a regular file the flag changes nothing
    let f = {
        use std::os::unix::fs::OpenOptionsExt;
        const O_NONBLOCK: i32 = 0o4000; // Linux
        std::fs::OpenOptions::new().read(true).custom_flags(O_NONBLOCK).open(path).map_err(io)?
    };
    // the opened file is checked again (the path may have been swapped in between)
    let meta = f.metadata().map_err(io)?;
    if !meta.file_type().is_file() {
        return Err(ReadError::NotRegular { path: name, kind: kind_of(meta.file_type()) });
    }
    let mut out = Vec::with_capacity(usize::try_from(meta.len().min(limit)).unwrap_or(0));
    f.take(limit.saturating_add(1)).read_to_end(&mut out).map_err(io)?;
    if out.len() as u64 > limit {
        return Err(ReadError::TooLarge { path: name, size: out.len() as u64, limit });
    }
    Ok(out)
}

/// A request beyond a budget: what was asked, what it would cost, the limit, how to raise it.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
#[error("{request}; the limit is {limit}{raise}")]
pub struct BudgetError {
    /// The request and its cost, in words ("1.0e12 time steps × 96 channels × 8 B ≈ 768 GB").
    pub request: String,
    /// The limit, in words.
    pub limit: String,
    /// "; pass --max-steps to raise it", or empty where no option raises it.
    pub raise: String,
}

/// A limit on a count (channels, samples, DOFs, steps), checked before allocating.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Budget {
    /// What is counted, plural ("time steps", "channels").
    pub what: &'static str,
    /// The largest count allowed.
    pub limit: f64,
    /// The option that raises it, if any ("--max-steps").
    pub raise: Option<&'static str>,
}

impl Budget {
    /// A budget of `limit` `what`s.
    pub const fn new(what: &'static str, limit: f64) -> Self {
        Budget { what, limit, raise: None }
    }

    /// The same budget, raised by `option`.
    pub const fn raised_by(self, option: &'static str) -> Self {
        Budget { raise: Some(option), ..self }
    }

    /// The same budget with another limit (an option's value).
    pub fn with_limit(self, limit: f64) -> Self {
        Budget { limit, ..self }
    }

    /// Check `count` of them, each `bytes_each` bytes (0: no memory estimate). A count that is not
    /// finite or negative (a NaN from a division) is over every budget.
    pub fn check(&self, count: f64, bytes_each: f64) -> Result<usize, BudgetError> {
        self.check_times(count, &[], bytes_each)
    }

    /// Check `count` items each carrying `factors` (name, value) — e.g. `[("channels", 96.0)]` — of
    /// `bytes_each` bytes: the message gives the product.
    pub fn check_times(&self, count: f64, factors: &[(&str, f64)], bytes_each: f64) -> Result<usize, BudgetError> {
        if count.is_finite() && count >= 0.0 && count <= self.limit {
            return Ok(count as usize);
        }
        let mut request = format!("{} {}", sci(count), self.what);
        let mut total = count;
        for (name, v) in factors {
            request += &format!(" × {} {name}", sci(*v));
            total *= v;
        }
        if bytes_each > 0.0 {
            request += &format!(" × {bytes_each} B ≈ {}", bytes(total * bytes_each));
        }
        Err(BudgetError {
            request,
            limit: format!("{} {}", sci(self.limit), self.what),
            raise: self.raise.map(|o| format!("; pass {o} to raise it")).unwrap_or_default(),
        })
    }
}

fn sci(x: f64) -> String {
    if x.is_finite() && x.abs() < 1e5 && x.fract() == 0.0 {
        format!("{x}")
    } else {
        format!("{x:.1e}")
    }
}

/// A byte count in words (B, kB, MB, GB, TB, PB; powers of 1000).
pub fn bytes(b: f64) -> String {
    if !b.is_finite() {
        return "an unbounded amount of memory".into();
    }
    let units = ["B", "kB", "MB", "GB", "TB", "PB", "EB"];
    let mut v = b;
    let mut u = 0;
    while v >= 1000.0 && u + 1 < units.len() {
        v /= 1000.0;
        u += 1;
    }
    let unit = units.get(u).copied().unwrap_or("B");
    if u + 1 == units.len() && v >= 1000.0 {
        format!("{v:.1e} {unit}")
    } else {
        format!("{v:.0} {unit}")
    }
}

/// The 1-based line of byte `offset` in `text` (the line on which that byte sits).
pub fn line_of_offset(text: &str, offset: usize) -> usize {
    let end = offset.min(text.len());
    text.as_bytes().get(..end).map_or(0, |b| b.iter().filter(|&&c| c == b'\n').count()) + 1
}

/// The line of a TOML parse error (1 when the parser gives no position) and its message without
/// the parser's own rendering of the position.
pub fn toml_line(text: &str, e: &toml::de::Error) -> (usize, String) {
    let line = e.span().map_or(1, |s| line_of_offset(text, s.start));
    (line, e.message().trim().to_string())
}

/// Parse TOML text into `T`; an error gives the line (see [`toml_line`]) and the key path the
/// parser names when it has one (`field`, else "toml").
pub fn parse_toml<T: serde::de::DeserializeOwned>(text: &str) -> Result<T, (usize, String, String)> {
    toml::from_str(text).map_err(|e| {
        let (line, msg) = toml_line(text, &e);
        (line, field_of(text, &e), msg)
    })
}

/// A located message: `file:line: field 'f': reason` (`file: field 'f': reason` for line 0, a
/// fault of the whole file) — the form of every file error of the project.
pub fn located(file: &str, line: usize, field: &str, reason: &str) -> String {
    if line > 0 {
        format!("{file}:{line}: field '{field}': {reason}")
    } else {
        format!("{file}: field '{field}': {reason}")
    }
}

/// The line of a dotted key (`time.end`, `fmu[1].name`, `beam.span`) in TOML text: the line of
/// the key inside its table (`[time]`, the second `[[fmu]]`, …), else that table's header line,
/// else 0. Good enough for the flat files of the project (no inline tables spanning lines).
pub fn toml_key_line(text: &str, dotted: &str) -> usize {
    let parts: Vec<&str> = dotted.split('.').collect();
    let Some((key, tables)) = parts.split_last() else { return 0 };
    let key = key.split('[').next().unwrap_or(key);
    // the wanted table's name without indices (`fmu.parameters`), and the array of tables an
    // index selects (`fmu`, instance 1) — sub-tables belong to the last instance above them
    let (mut want, mut array): (Vec<&str>, Option<(String, usize)>) = (Vec::new(), None);
    for t in tables {
        let (name, i) = match t.split_once('[') {
            Some((n, rest)) => (n, rest.trim_end_matches(']').parse::<usize>().ok()),
            None => (*t, None),
        };
        want.push(name);
        if let Some(i) = i {
            array = Some((want.join("."), i));
        }
    }
    let want = want.join(".");
    let mut instance: Option<usize> = None;
    let (mut in_wanted, mut header) = (want.is_empty(), 0usize);
    for (i, l) in text.lines().enumerate() {
        let t = l.split('#').next().unwrap_or("").trim();
        let table = if let Some(h) = t.strip_prefix("[[").and_then(|r| r.strip_suffix("]]")) {
            let h = h.trim();
            if array.as_ref().is_some_and(|(a, _)| a == h) {
                instance = Some(instance.map_or(0, |k| k + 1));
            }
            Some(h)
        } else {
            t.strip_prefix('[').and_then(|r| r.strip_suffix(']')).map(str::trim)
        };
        if let Some(h) = table {
            in_wanted = h == want && array.as_ref().is_none_or(|(_, k)| instance == Some(*k));
            if in_wanted {
                header = i + 1;
            }
        } else if in_wanted && t.split('=').next().map(|k| k.trim().trim_matches('"')) == Some(key) {
            return i + 1;
        }
    }
    header
}

/// The key at the error's position (the text before `=` on that line), else "toml".
fn field_of(text: &str, e: &toml::de::Error) -> String {
    let Some(s) = e.span() else { return "toml".into() };
    let line = line_of_offset(text, s.start);
    let l = text.lines().nth(line.saturating_sub(1)).unwrap_or("");
    match l.split_once('=') {
        Some((k, _)) if !k.trim().is_empty() && !k.trim().starts_with('[') => k.trim().trim_matches('"').to_string(),
        _ => {
            let t = l.trim();
            if t.starts_with('[') {
                t.trim_matches(|c| c == '[' || c == ']').trim().to_string()
            } else {
                "toml".into()
            }
        }
    }
}

#[cfg(test)]
#[allow(clippy::indexing_slicing)]
mod tests {
    use super::*;

    #[test]
    fn devices_fifos_and_directories_are_refused_before_reading() {
        for p in ["/dev/zero", "/dev/null", "/tmp", "/"] {
            let e = read_text(Path::new(p), MAX_TEXT_BYTES).unwrap_err();
            assert!(matches!(e, ReadError::NotRegular { .. }), "{p}: {e}");
            assert!(e.to_string().contains(p), "{e}");
        }
        let dir = std::env::temp_dir().join(format!("vbi-io-fifo-{}", std::process::id()));
        let _ = std::fs::remove_file(&dir);
        let made = std::process::Command::new("mkfifo").arg(&dir).status().is_ok_and(|s| s.success());
        if made {
            // a FIFO with no writer would block open(); it must be refused without opening
            let e = read_text(&dir, MAX_TEXT_BYTES).unwrap_err();
            assert!(e.to_string().contains("FIFO"), "{e}");
            let _ = std::fs::remove_file(&dir);
        }
    }

    #[test]
    fn a_file_over_its_limit_is_refused_with_its_size() {
        let p = std::env::temp_dir().join(format!("vbi-io-big-{}", std::process::id()));
        std::fs::write(&p, vec![b'a'; 1001]).unwrap();
        let e = read_text(&p, 1000).unwrap_err();
        assert_eq!(e, ReadError::TooLarge { path: p.display().to_string(), size: 1001, limit: 1000 });
        assert_eq!(read_text(&p, 1001).unwrap().len(), 1001);
        std::fs::write(&p, [0xff, 0xfe]).unwrap();
        assert!(read_text(&p, 1000).unwrap_err().to_string().contains("not UTF-8"));
        let _ = std::fs::remove_file(&p);
        let e = read_text(Path::new("/nonexistent/x.csv"), 10).unwrap_err();
        assert!(e.to_string().starts_with("/nonexistent/x.csv: "), "{e}");
    }

    #[test]
    fn a_budget_says_what_the_request_would_cost() {
        let b = Budget::new("time steps", 1e8).raised_by("--max-steps");
        assert_eq!(b.check(1e8, 8.0), Ok(100_000_000));
        let e = b.check_times(1e12, &[("channels", 96.0)], 8.0).unwrap_err().to_string();
        assert_eq!(e, "1.0e12 time steps × 96 channels × 8 B ≈ 768 TB; the limit is 1.0e8 time steps; pass --max-steps to raise it");
        assert!(b.check(f64::NAN, 8.0).is_err());
        assert!(b.check(-1.0, 0.0).is_err());
        assert!(b.check(f64::INFINITY, 8.0).unwrap_err().to_string().contains("unbounded"));
        assert_eq!(Budget::new("channels", 10.0).check(11.0, 0.0).unwrap_err().to_string(), "11 channels; the limit is 10 channels");
    }

    #[test]
    fn dotted_keys_are_found_in_their_tables() {
        let t = "[[fmu]]\nname = \"a\"\n[[fmu]]\nname = \"b\"\n[time]\nstep = 0.001\nend = 10\n[beam]\nspan = 3\n";
        assert_eq!(toml_key_line(t, "fmu[0].name"), 2);
        assert_eq!(toml_key_line(t, "fmu[1].name"), 4);
        assert_eq!(toml_key_line(t, "time.end"), 7);
        assert_eq!(toml_key_line(t, "time.start"), 5, "absent key: its table's header");
        assert_eq!(toml_key_line(t, "beam.span"), 9);
        assert_eq!(toml_key_line(t, "coupling.rtol"), 0);
        assert_eq!(toml_key_line("span = 1\n", "span"), 1);
        let two = "[[fmu]]\nname = \"a\"\n[fmu.parameters]\nspeed = 1\n[[fmu]]\nname = \"b\"\n[fmu.parameters]\nspeed = nan\n";
        assert_eq!(toml_key_line(two, "fmu[1].parameters.speed"), 8);
        assert_eq!(toml_key_line(two, "fmu[0].parameters.speed"), 4);
        assert_eq!(located("f", 0, "x", "bad"), "f: field 'x': bad");
        assert_eq!(located("f", 3, "x", "bad"), "f:3: field 'x': bad");
    }

    #[test]
    fn lines_count_from_one_at_the_offending_byte() {
        let t = "a = 1\nb = 2\nc = x\n";
        assert_eq!(line_of_offset(t, 0), 1);
        assert_eq!(line_of_offset(t, 6), 2);
        assert_eq!(line_of_offset(t, 12), 3);
        assert_eq!(line_of_offset(t, 1000), 4);
        #[derive(serde::Deserialize, Debug)]
        #[allow(dead_code)]
        struct S {
            a: i64,
            b: i64,
            c: i64,
        }
        let (line, field, _) = parse_toml::<S>(t).unwrap_err();
        assert_eq!((line, field.as_str()), (3, "c"));
    }
}
