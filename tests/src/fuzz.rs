//! # A mutation fuzzer for the file readers, on the stable toolchain
//!
//! `cargo fuzz` needs a nightly compiler, which these machines cannot install; this is the same
//! idea without coverage feedback: start from valid files (the shipped data and small hand-made
//! ones), mutate them the ways a user or an attacker would, run the reader under
//! `catch_unwind`, and check two properties of every outcome:
//!
//! 1. **no panic** (a library must never panic on input), and
//! 2. **every error names the file, the line and the field**: its message starts with the file
//!    name, then either `:<line>` (≥ 1) or, for a fault of the whole file, nothing, and it
//!    names a field (`field '…'`) or the node/member/key it concerns.
//!
//! Mutations, each drawn at random (a deterministic SplitMix stream from the seed):
//! * **structural**: delete a line, repeat it, swap two, truncate the file at any byte, keep only
//!   the first 0–3 lines, repeat the whole file;
//! * **per field** (split at `,` `=` and whitespace): drop the field, repeat it, or replace it with
//!   a degenerate value — empty, `nan`, `inf`, `-inf`, `1e308`, `-1e308`, `1e-320`, `0`, `-0`,
//!   `-1`, `1.5`, `4294967296`, `1e300`, `99999999999`, a word, a NUL, a very long number;
//! * **bytes**: flip a bit, insert a random byte, insert a comma or a quote.
//!
//! A case that fails is reported with the mutated text, so it can become a regression test.
use std::panic::{catch_unwind, AssertUnwindSafe};

/// Degenerate values a field is replaced with.
pub const VALUES: &[&str] = &[
    "",
    "nan",
    "NaN",
    "inf",
    "-inf",
    "1e308",
    "-1e308",
    "1e-320",
    "0",
    "-0",
    "-1",
    "1.5",
    "4294967296",
    "1e300",
    "99999999999",
    "18446744073709551616",
    "x",
    "\u{0}",
    "100000",
    "3",
    "\"",
    "[",
];

/// The deterministic stream of the mutations: the core's SplitMix64 with a bounded draw.
pub struct Rng(vbi_core::track::SplitMix);

impl Rng {
    /// A stream from a seed.
    pub fn new(seed: u64) -> Self {
        Rng(vbi_core::track::SplitMix::new(seed))
    }

    /// A number in `0..n` (0 when n = 0).
    pub fn below(&mut self, n: usize) -> usize {
        if n == 0 {
            0
        } else {
            (self.0.next_u64() % n as u64) as usize
        }
    }
}

fn split_fields(line: &str) -> Vec<(usize, usize)> {
    // (start, end) byte ranges of the fields between separators
    let mut out = Vec::new();
    let mut start = 0;
    for (i, c) in line.char_indices() {
        if c == ',' || c == '=' || c.is_whitespace() {
            if i > start {
                out.push((start, i));
            }
            start = i + c.len_utf8();
        }
    }
    if line.len() > start {
        out.push((start, line.len()));
    }
    out
}

/// A field of one line dropped, repeated or replaced by a hostile value.
fn mutate_field(lines: &[&str], rng: &mut Rng) -> String {
    let mut v: Vec<String> = lines.iter().map(|s| s.to_string()).collect();
    let join = |v: Vec<String>| v.join("\n") + "\n";
    if v.is_empty() {
        return VALUES[rng.below(VALUES.len())].to_string();
    }
    let k = rng.below(v.len());
    let f = split_fields(&v[k]);
    if f.is_empty() {
        return join(v);
    }
    let (a, b) = f[rng.below(f.len())];
    let line = v[k].clone();
    v[k] = match rng.below(4) {
        0 => format!("{}{}", &line[..a], &line[b..]),
        1 => format!("{}{},{}", &line[..b], "", &line[a..]),
        _ => format!("{}{}{}", &line[..a], VALUES[rng.below(VALUES.len())], &line[b..]),
    };
    join(v)
}

/// One mutation of `text`.
pub fn mutate(text: &str, rng: &mut Rng) -> String {
    let lines: Vec<&str> = text.lines().collect();
    let n = lines.len();
    let join = |v: Vec<String>| v.join("\n") + "\n";
    let owned = || lines.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    match rng.below(12) {
        0 => {
            let mut v = owned();
            if n > 0 {
                v.remove(rng.below(n));
            }
            join(v)
        }
        1 => {
            let mut v = owned();
            if n > 0 {
                let k = rng.below(n);
                let times = 1 + rng.below(3);
                for _ in 0..times {
                    v.insert(k, lines[k].to_string());
                }
            }
            join(v)
        }
        2 => {
            let mut v = owned();
            if n > 1 {
                let (a, b) = (rng.below(n), rng.below(n));
                v.swap(a, b);
            }
            join(v)
        }
        3 => {
            let mut cut = rng.below(text.len() + 1);
            while !text.is_char_boundary(cut) {
                cut -= 1;
            }
            text[..cut].to_string()
        }
        4 => join(owned().into_iter().take(rng.below(4)).collect()),
        5 => format!("{text}{text}"),
        6..=9 => mutate_field(&lines, rng),
        10 => {
            let mut b = text.as_bytes().to_vec();
            if !b.is_empty() {
                let k = rng.below(b.len());
                b[k] ^= 1 << rng.below(8);
            }
            String::from_utf8_lossy(&b).into_owned()
        }
        _ => {
            let mut s = text.to_string();
            let mut at = rng.below(s.len() + 1);
            while !s.is_char_boundary(at) {
                at -= 1;
            }
            let ins = [",", "\"", "=", "#", "\n", "]", "[", ";", "\t"][rng.below(9)];
            s.insert_str(at, ins);
            s
        }
    }
}

/// Whether an error message names the file, the line (or the whole file) and a field.
pub fn names_file_line_field(msg: &str, file: &str) -> bool {
    let Some(rest) = msg.strip_prefix(file) else { return false };
    let located = match rest.strip_prefix(':') {
        Some(r) if r.starts_with(' ') => true,
        Some(r) => {
            let digits: String = r.chars().take_while(|c| c.is_ascii_digit()).collect();
            digits.parse::<usize>().is_ok_and(|l| l >= 1)
        }
        None => false,
    };
    let named = ["field '", "node '", "member '", "key '", "line "].iter().any(|k| msg.contains(k));
    located && named
}

/// What a fuzz run found.
#[derive(Debug, Default)]
pub struct Report {
    /// Cases run.
    pub cases: usize,
    /// Inputs accepted.
    pub accepted: usize,
    /// Inputs refused with a proper message.
    pub refused: usize,
    /// Failures: (what, the input).
    pub failures: Vec<(String, String)>,
}

/// Run `cases` mutations of the `seeds` through `read` (`Err(message)` on a refused input);
/// `files` are the names the reader may blame (a sidecar or the data file it names): each message
/// must start with one of them.
pub fn run(files: &[&str], seeds: &[&str], cases: usize, seed: u64, read: impl Fn(&str) -> Result<(), String>) -> Report {
    let mut rng = Rng::new(seed);
    let mut r = Report::default();
    let mut inputs: Vec<String> = vec![String::new(), "\n".into(), "#\n".into()];
    inputs.extend(seeds.iter().map(|s| s.to_string()));
    let total = cases.max(inputs.len());
    for case in 0..total {
        let text = match inputs.get(case) {
            Some(t) => t.clone(),
            None => {
                // one to three mutations of a seed
                let mut t = seeds.get(rng.below(seeds.len())).map_or(String::new(), |s| s.to_string());
                for _ in 0..1 + rng.below(3) {
                    t = mutate(&t, &mut rng);
                }
                t
            }
        };
        r.cases += 1;
        match catch_unwind(AssertUnwindSafe(|| read(&text))) {
            Ok(Ok(())) => r.accepted += 1,
            Ok(Err(msg)) if files.iter().any(|f| names_file_line_field(&msg, f)) => r.refused += 1,
            Ok(Err(msg)) => r.failures.push((format!("error without file, line and field: {msg}"), text)),
            Err(p) => {
                let what = p.downcast_ref::<String>().cloned().or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()));
                r.failures.push((format!("panic: {}", what.unwrap_or_default()), text));
            }
        }
    }
    r
}

/// Cases per reader: `VBI_FUZZ_CASES`, else `default`.
pub fn cases(default: usize) -> usize {
    std::env::var("VBI_FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_message_check_accepts_located_errors_only() {
        assert!(names_file_line_field("a.csv:3: field 'x': bad", "a.csv"));
        assert!(names_file_line_field("a.csv: field 'x': missing", "a.csv"));
        assert!(!names_file_line_field("a.csv:0: field 'x': bad", "a.csv"));
        assert!(!names_file_line_field("b.csv:3: field 'x': bad", "a.csv"));
        assert!(!names_file_line_field("a.csv:3: bad", "a.csv"));
        assert!(!names_file_line_field("index out of range", "a.csv"));
    }

    #[test]
    fn a_panicking_reader_is_caught_and_reported() {
        let r = run(&["f"], &["a,b\n"], 50, 1, |t| if t.contains(',') { panic!("boom") } else { Err("f:1: field 'a': no".into()) });
        assert!(r.failures.iter().any(|(w, _)| w.contains("boom")));
        assert_eq!(r.cases, 50);
    }
}
