// Shared by the build scripts of vbi-models, vbi-assess, the harness and the tests (`include!`d):
// the identity of the sources a program is built from, so that it can tell that a library or a
// binary it loads at run time was built from the same sources as itself (cargo does not rebuild a
// cdylib or a binary that a test or another package only loads, so after an edit they may be
// stale).
//
// FNV-1a 64 over the files that make a crate's build — `src/`, `data/`, `build.rs` and
// `Cargo.toml` of each crate named — and the workspace's `Cargo.toml` and `Cargo.lock` (the
// dependencies' versions), in sorted order, each as its relative path, a 0 byte, its contents, a
// 0 byte. A crate's tests, benches and examples are not part of it (editing a test does not make
// the libraries stale); hidden entries and editor leftovers (`~`, `#…#`, `.orig`, `.rej`, `.swp`)
// are skipped. Cargo is told to re-run the script when any of them changes.

fn source_id(root: &std::path::Path, crates: &[&str]) -> u64 {
    fn skipped(name: &str) -> bool {
        name.starts_with('.')
            || name.starts_with('#')
            || name.ends_with('~')
            || [".orig", ".rej", ".swp"].iter().any(|x| name.ends_with(x))
            || name == "target"
    }
    fn walk(dir: &std::path::Path, out: &mut Vec<std::path::PathBuf>) {
        let Ok(entries) = std::fs::read_dir(dir) else { return };
        for e in entries.flatten() {
            if skipped(&e.file_name().to_string_lossy()) {
                continue;
            }
            match e.file_type() {
                Ok(t) if t.is_dir() => walk(&e.path(), out),
                Ok(t) if t.is_file() => out.push(e.path()),
                _ => {}
            }
        }
    }
    let mut paths = vec![root.join("Cargo.toml"), root.join("Cargo.lock")];
    for c in crates {
        for part in ["src", "data", "build.rs", "Cargo.toml"] {
            paths.push(root.join(c).join(part));
        }
    }
    let mut files = Vec::new();
    for p in &paths {
        if p.is_dir() {
            println!("cargo:rerun-if-changed={}", p.display());
            walk(p, &mut files);
        } else if p.is_file() {
            println!("cargo:rerun-if-changed={}", p.display());
            files.push(p.clone());
        }
    }
    files.sort();
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |b: &[u8]| {
        for &x in b {
            h ^= u64::from(x);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    };
    for f in files {
        let rel = f.strip_prefix(root).unwrap_or(&f);
        eat(rel.to_string_lossy().as_bytes());
        eat(&[0]);
        eat(&std::fs::read(&f).unwrap_or_default());
        eat(&[0]);
    }
    h
}

/// Every crate of the workspace under `crates/` and `fmus/`, and the harness (what `vbi` is built
/// from).
#[allow(dead_code)]
fn all_crates(root: &std::path::Path) -> Vec<String> {
    let mut out = vec!["harness".to_string()];
    for group in ["crates", "fmus"] {
        if let Ok(entries) = std::fs::read_dir(root.join(group)) {
            for e in entries.flatten().filter(|e| e.path().join("Cargo.toml").is_file()) {
                out.push(format!("{group}/{}", e.file_name().to_string_lossy()));
            }
        }
    }
    out.sort();
    out
}

/// [`source_id`] over every crate of [`all_crates`] but `except`.
#[allow(dead_code)]
fn workspace_source_id(root: &std::path::Path, except: &[&str]) -> u64 {
    let crates = all_crates(root);
    let crates: Vec<&str> = crates.iter().map(String::as_str).filter(|c| !except.contains(c)).collect();
    source_id(root, &crates)
}

/// What the FMU libraries are built from.
#[allow(dead_code)]
const FMU_SOURCES: &[&str] =
    &["crates/vbi-io", "crates/vbi-fe", "crates/vbi-core", "crates/vbi-models", "crates/vbi-fmi-export", "fmus/bridge", "fmus/vehicle"];
