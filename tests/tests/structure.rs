//! The code's shape, checked: no import loop between the modules of a crate, and no function
//! longer than [`MAX_FUNCTION_LINES`] lines.
//!
//! **Import loops.** Per crate, every file is a module; a path `crate::a::b::…` or `super::…` in
//! code (not comments) is an edge to the longest module it names. Edges between a module and its
//! own ancestor or descendant are the module tree itself and do not count; among the rest, any
//! cycle is a loop: the shared type belongs in a module below both.
//!
//! **Function length.** rustfmt'ed code: a `fn` at indentation k ends at the first line that is
//! k spaces and `}`; from signature to that line at most [`MAX_FUNCTION_LINES`].
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The longest function allowed (lines, signature to closing brace).
const MAX_FUNCTION_LINES: usize = 80;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Every crate's source directory.
fn source_dirs() -> Vec<PathBuf> {
    let r = root();
    let mut dirs = vec![r.join("harness/src"), r.join("tests/src")];
    for group in ["crates", "fmus"] {
        for e in std::fs::read_dir(r.join(group)).unwrap().flatten() {
            let src = e.path().join("src");
            if src.is_dir() {
                dirs.push(src);
            }
        }
    }
    dirs.sort();
    dirs
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let p = e.path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The module path of a file (`abi/instance.rs` → `abi::instance`; lib.rs, main.rs → root).
fn module_of(src: &Path, file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(src).unwrap().with_extension("");
    let mut parts: Vec<String> = rel.components().map(|c| c.as_os_str().to_string_lossy().into_owned()).collect();
    if matches!(parts.last().map(String::as_str), Some("mod" | "lib" | "main")) {
        parts.pop();
    }
    parts
}

/// The code of a file without comment lines.
fn code(file: &Path) -> String {
    std::fs::read_to_string(file).unwrap().lines().filter(|l| !l.trim_start().starts_with("//")).collect::<Vec<_>>().join("\n")
}

/// The paths after `crate::` / `super::` in the code, with grouped imports expanded one level.
fn paths(code: &str, module: &[String]) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    let bytes: Vec<char> = code.chars().collect();
    let ident = |c: char| c.is_alphanumeric() || c == '_';
    let mut i = 0;
    while i < bytes.len() {
        let rest: String = bytes[i..bytes.len().min(i + 7)].iter().collect();
        let (base, skip) = if rest.starts_with("crate::") && (i == 0 || !ident(bytes[i - 1])) {
            (vec![], 7)
        } else if rest.starts_with("super::") && (i == 0 || !ident(bytes[i - 1])) {
            // `super::super::…` climbs once per `super`
            let mut up = 1;
            while bytes.get(i + 7 * up..).is_some_and(|r| r.iter().take(7).collect::<String>() == "super::") {
                up += 1;
            }
            (module[..module.len().saturating_sub(up)].to_vec(), 7 * up)
        } else {
            i += 1;
            continue;
        };
        i += skip;
        let mut path = base;
        loop {
            let start = i;
            while i < bytes.len() && ident(bytes[i]) {
                i += 1;
            }
            if i > start {
                path.push(bytes[start..i].iter().collect());
            }
            if i + 1 < bytes.len() && bytes[i] == ':' && bytes[i + 1] == ':' {
                i += 2;
                if i < bytes.len() && bytes[i] == '{' {
                    // a group: each member's first segment
                    let end = (i..bytes.len()).find(|&k| bytes[k] == '}').unwrap_or(bytes.len());
                    let group: String = bytes[i + 1..end].iter().collect();
                    for m in group.split(',') {
                        let first: String = m.trim().chars().take_while(|c| ident(*c)).collect();
                        if !first.is_empty() {
                            let mut p = path.clone();
                            p.push(first);
                            out.push(p);
                        }
                    }
                    i = end;
                    path.clear();
                    break;
                }
                continue;
            }
            break;
        }
        if !path.is_empty() {
            out.push(path);
        }
    }
    out
}

#[test]
fn no_import_loop_inside_a_crate() {
    let mut loops = Vec::new();
    for src in source_dirs() {
        let mut files = Vec::new();
        rust_files(&src, &mut files);
        let modules: BTreeSet<Vec<String>> = files.iter().map(|f| module_of(&src, f)).collect();
        let mut edges: BTreeMap<Vec<String>, BTreeSet<Vec<String>>> = BTreeMap::new();
        for f in &files {
            let m = module_of(&src, f);
            for p in paths(&code(f), &m) {
                let Some(target) = (1..=p.len()).rev().map(|k| p[..k].to_vec()).find(|q| modules.contains(q)) else { continue };
                let related = target.starts_with(&m) || m.starts_with(&target);
                if !related {
                    edges.entry(m.clone()).or_default().insert(target);
                }
            }
        }
        // a cycle: a path back to where it started (depth-first from every module)
        for start in edges.keys() {
            let mut stack = vec![(start.clone(), vec![start.clone()])];
            let mut seen = BTreeSet::new();
            while let Some((m, trail)) = stack.pop() {
                for t in edges.get(&m).into_iter().flatten() {
                    if t == start {
                        let names: Vec<String> = trail.iter().chain([t]).map(|q| q.join("::")).collect();
                        loops.push(format!("{}: {}", src.display(), names.join(" → ")));
                    } else if seen.insert(t.clone()) {
                        let mut tr = trail.clone();
                        tr.push(t.clone());
                        stack.push((t.clone(), tr));
                    }
                }
            }
        }
    }
    loops.sort();
    loops.dedup();
    assert!(loops.is_empty(), "import loops:\n{}", loops.join("\n"));
}

#[test]
fn no_function_longer_than_the_limit() {
    let mut long = Vec::new();
    // every crate's sources, its tests, benches and examples, and the end-to-end tests
    let extra = source_dirs()
        .iter()
        .filter_map(|d| d.parent())
        .flat_map(|c| ["tests", "benches", "examples"].map(|x| c.join(x)))
        .collect::<Vec<_>>();
    for src in source_dirs().into_iter().chain(extra).filter(|d| d.is_dir()) {
        let mut files = Vec::new();
        rust_files(&src, &mut files);
        for f in files {
            let text = std::fs::read_to_string(&f).unwrap();
            let lines: Vec<&str> = text.lines().collect();
            for (i, l) in lines.iter().enumerate() {
                let t = l.trim_start();
                // qualifiers before `fn`: pub, pub(…), const, async, unsafe, extern "C"
                let mut q = t;
                loop {
                    let before = q;
                    for p in ["pub ", "const ", "async ", "unsafe ", "extern \"C\" "] {
                        q = q.strip_prefix(p).unwrap_or(q);
                    }
                    if q.starts_with("pub(") {
                        q = q.split_once(") ").map_or(q, |(_, r)| r);
                    }
                    if q == before {
                        break;
                    }
                }
                let is_fn = q.starts_with("fn ");
                if !is_fn || t.ends_with(';') || (t.contains('{') && t.ends_with('}')) {
                    continue;
                }
                let close = format!("{}}}", &l[..l.len() - t.len()]);
                let end = (i..lines.len()).find(|&k| lines[k] == close).unwrap_or(lines.len() - 1);
                if end - i + 1 > MAX_FUNCTION_LINES {
                    long.push(format!("{}:{}: {} lines", f.strip_prefix(root()).unwrap_or(&f).display(), i + 1, end - i + 1));
                }
            }
        }
    }
    assert!(long.is_empty(), "functions longer than {MAX_FUNCTION_LINES} lines:\n{}", long.join("\n"));
}
