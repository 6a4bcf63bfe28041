// Shared by the build scripts of vbi-models, the harness and the tests (`include!`d): the
// identity of a set of source trees, so that a program can tell that a library or a binary it
// loads at run time was built from the same sources as itself (cargo does not rebuild a cdylib or
// a binary that a test or another package only loads, so after an edit they may be stale).
//
// FNV-1a 64 over every regular file under the given paths (relative to the workspace root),
// in sorted order, each as its relative path, a 0 byte, its contents, a 0 byte; `target`
// directories and hidden entries skipped. Cargo is told to re-run the script when any of them
// changes.

fn source_id(root: &std::path::Path, paths: &[&str]) -> u64 {
    fn walk(dir: &std::path::Path, out: &mut Vec<std::path::PathBuf>) {
        let Ok(entries) = std::fs::read_dir(dir) else { return };
        for e in entries.flatten() {
            let p = e.path();
            let name = e.file_name().to_string_lossy().into_owned();
            if name.starts_with('.') || name == "target" {
                continue;
            }
            match e.file_type() {
                Ok(t) if t.is_dir() => walk(&p, out),
                Ok(t) if t.is_file() => out.push(p),
                _ => {}
            }
        }
    }
    let mut files = Vec::new();
    for rel in paths {
        let p = root.join(rel);
        println!("cargo:rerun-if-changed={}", p.display());
        if p.is_dir() {
            walk(&p, &mut files);
        } else if p.is_file() {
            files.push(p);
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

/// What the FMU libraries are built from.
#[allow(dead_code)]
const FMU_SOURCES: &[&str] = &[
    "Cargo.lock",
    "crates/vbi-io",
    "crates/vbi-fe",
    "crates/vbi-core",
    "crates/vbi-models",
    "crates/vbi-fmi-export",
    "fmus/bridge",
    "fmus/vehicle",
];

/// What the `vbi` binary is built from.
#[allow(dead_code)]
const VBI_SOURCES: &[&str] = &["Cargo.lock", "crates", "fmus", "harness"];
