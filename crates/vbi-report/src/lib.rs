//! # vbi-report: what every command writes
//!
//! Charts ([`charts`]: line plots, histograms, bar charts; [`panels`]: a spectrum beside its
//! shares, small multiples; [`heatmap`]: MAC matrices), line
//! drawings of a structure to scale coloured by a value ([`drawing`]), all SVG
//! without font or system dependencies, CSV tables ([`table`]), Markdown to a self-contained HTML
//! page ([`html`]) and its PDF through a headless Chromium ([`pdf`]),
//! and files written atomically ([`write_atomic`]: to a temporary name unique to the process and
//! the call, then renamed, so that after a failure no output is left looking complete and two runs
//! writing the same file never write into each other's temporary). Nothing here knows of FMI, of
//! the master or of the physics: a fatigue report draws its SVGs with this crate as the
//! co-simulation does.
//!
//! **Outputs a run owns.** A command that writes into a directory first *claims* it
//! ([`claim_output_dir`]): the files the previous claim recorded in the directory's manifest
//! (`.vbi-outputs`: size, modification time and relative path, a line each) are removed if they
//! are still as that run wrote them, and every file written under the directory from then on is
//! recorded there. So a run never leaves an earlier run's plots beside
//! its own results looking current, and it never deletes a file it did not write or that was
//! changed since (a user's notes, an edited scenario.toml stay). Claim only after every input has been validated: a run refused
//! on its inputs then leaves the directory as it was. A claim holds an exclusive lock on the
//! directory (`.vbi-outputs.lock`, `flock`) until the process ends: a second run into the same
//! directory waits for the first (saying so) instead of removing its files under it; runs into
//! different directories, sharing a cache, run side by side.
#![deny(missing_docs)]

pub mod charts;
pub mod drawing;
pub mod heatmap;
pub mod html;
pub mod panels;
pub mod pdf;
pub mod table;

use std::io::Write;
use std::path::{Path, PathBuf};

/// A file could not be written.
#[derive(Debug, thiserror::Error)]
#[error("{path}: {source}")]
pub struct WriteError {
    /// The path.
    pub path: PathBuf,
    /// The cause.
    pub source: std::io::Error,
}

/// The manifest of the files a claimed directory's run wrote.
pub const MANIFEST: &str = ".vbi-outputs";

/// The lock file of a claimed directory.
pub const LOCK: &str = ".vbi-outputs.lock";

/// The directories claimed by this process: (canonical path, its manifest, its lock).
static CLAIMED: std::sync::Mutex<Vec<(PathBuf, std::fs::File, std::fs::File)>> = std::sync::Mutex::new(Vec::new());

/// Size and modification time (ns since the epoch) of a regular file: what the manifest
/// remembers of a file a run wrote.
fn fingerprint(p: &Path) -> Option<(u64, u128)> {
    let m = std::fs::symlink_metadata(p).ok().filter(|m| m.file_type().is_file())?;
    let t = m.modified().ok()?.duration_since(std::time::UNIX_EPOCH).ok()?.as_nanos();
    Some((m.len(), t))
}

/// A path in a manifest that stays inside its directory (relative, no `..`).
fn contained(rel: &Path) -> bool {
    rel.components().all(|c| matches!(c, std::path::Component::Normal(_)))
}

/// Claim `dir` for this run (see the crate docs): create it, wait for its lock, remove the files
/// the previous run's manifest lists, and record every file written under it from now on. A
/// second claim of the same directory by the same process changes nothing.
pub fn claim_output_dir(dir: &Path) -> Result<(), WriteError> {
    claim_output_dir_keeping(dir, &[])
}

/// [`claim_output_dir`] that never removes `inputs` (the files the run reads: a scenario an
/// earlier run wrote there, its FMUs), even where an earlier run's manifest lists them.
pub fn claim_output_dir_keeping(dir: &Path, inputs: &[&Path]) -> Result<(), WriteError> {
    let keep: Vec<PathBuf> = inputs.iter().filter_map(|p| p.canonicalize().ok()).collect();
    let err = |p: &Path| {
        let p = p.to_path_buf();
        move |source| WriteError { path: p, source }
    };
    std::fs::create_dir_all(dir).map_err(err(dir))?;
    let canon = dir.canonicalize().map_err(err(dir))?;
    let mut claimed = CLAIMED.lock().unwrap_or_else(|p| p.into_inner());
    let lock_path = canon.join(LOCK);
    if claimed.iter().any(|(d, _, _)| d == &canon) {
        // claimed already by this run: what it wrote since stays
        return Ok(());
    }
    let lock = std::fs::OpenOptions::new().create(true).truncate(false).write(true).open(&lock_path).map_err(err(&lock_path))?;
    if lock.try_lock().is_err() {
        eprintln!("waiting for another run writing into {} to finish", dir.display());
        lock.lock().map_err(err(&lock_path))?;
    }
    let manifest = canon.join(MANIFEST);
    if let Ok(text) = std::fs::read_to_string(&manifest) {
        for line in text.lines() {
            // `<size> <mtime ns> <path>`: a file changed since the run wrote it (edited, replaced,
            // now someone's input) is not the run's any more and stays
            let mut parts = line.splitn(3, ' ');
            let (Some(size), Some(mtime), Some(rel)) = (parts.next(), parts.next(), parts.next()) else { continue };
            let (rel, p) = (Path::new(rel), canon.join(rel));
            let input = p.canonicalize().is_ok_and(|c| keep.contains(&c));
            if contained(rel) && !input && fingerprint(&p).is_some_and(|(s, m)| s.to_string() == size && m.to_string() == mtime) {
                let _ = std::fs::remove_file(p);
            }
        }
    }
    let f = std::fs::File::create(&manifest).map_err(err(&manifest))?;
    claimed.push((canon, f, lock));
    Ok(())
}

/// End this process's claim of `dir` (its lock is released; a later claim starts a new run).
/// A command-line run need not call it: the claim ends with the process.
pub fn release_output_dir(dir: &Path) {
    let Ok(canon) = dir.canonicalize() else { return };
    CLAIMED.lock().unwrap_or_else(|p| p.into_inner()).retain(|(d, _, _)| d != &canon);
}

/// Record `path` (just written) in the manifest of the claimed directory that holds it, if any.
/// Outputs written by other means (an FMU packager) are recorded with this too.
pub fn record_output(path: &Path) {
    let Some(abs) = path.parent().and_then(|p| p.canonicalize().ok()).and_then(|p| Some(p.join(path.file_name()?))) else {
        return;
    };
    let mut claimed = CLAIMED.lock().unwrap_or_else(|p| p.into_inner());
    if let Some((dir, f, _)) = claimed.iter_mut().filter(|(d, _, _)| abs.starts_with(d)).max_by_key(|(d, _, _)| d.as_os_str().len()) {
        if let (Ok(rel), Some((size, mtime))) = (abs.strip_prefix(&*dir), fingerprint(&abs)) {
            let _ = writeln!(f, "{size} {mtime} {}", rel.display());
        }
    }
}

/// A temporary name beside `path`, unique to this process and call.
fn temporary(path: &Path) -> PathBuf {
    static N: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let n = N.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let name = path.file_name().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    path.with_file_name(format!(".{name}.{}.{n}.part", std::process::id()))
}

/// Write a file atomically: to a unique temporary name beside it (synced), then rename over
/// `path`; recorded in the manifest of a claimed directory ([`claim_output_dir`]).
pub fn write_atomic(path: &Path, data: &[u8]) -> Result<(), WriteError> {
    write_unowned(path, data)?;
    record_output(path);
    Ok(())
}

/// [`write_atomic`] without recording the file as a run's output: for what outlives the run
/// that wrote it (a shared cache, even when it sits inside a claimed directory).
pub fn write_unowned(path: &Path, data: &[u8]) -> Result<(), WriteError> {
    let tmp = temporary(path);
    let err = |p: &Path| {
        let p = p.to_path_buf();
        move |source| WriteError { path: p, source }
    };
    {
        let mut f = std::fs::File::create(&tmp).map_err(err(&tmp))?;
        f.write_all(data).map_err(err(&tmp))?;
        f.sync_all().map_err(err(&tmp))?;
    }
    if let Err(e) = std::fs::rename(&tmp, path) {
        let _ = std::fs::remove_file(&tmp);
        return Err(err(path)(e));
    }
    Ok(())
}

/// A file name from a variable name (`bridge.contact[1].Fz` → `bridge_contact_1__Fz`).
pub fn file_stem(name: &str) -> String {
    name.replace(['[', ']'], "_").replace('.', "_")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("vbi-report-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    #[test]
    fn a_claim_removes_what_the_previous_run_wrote_and_nothing_else() {
        let d = scratch("claim");
        claim_output_dir(&d).unwrap();
        std::fs::create_dir_all(d.join("plots")).unwrap();
        write_atomic(&d.join("old.svg"), b"old").unwrap();
        write_atomic(&d.join("plots/old2.svg"), b"old").unwrap();
        write_atomic(&d.join("kept.csv"), b"v1").unwrap();
        std::fs::write(d.join("notes.txt"), b"the user's").unwrap();
        // the next run writes kept.csv again, not the plots
        release_output_dir(&d);
        claim_output_dir(&d).unwrap();
        write_atomic(&d.join("kept.csv"), b"v2").unwrap();
        assert!(!d.join("old.svg").exists() && !d.join("plots/old2.svg").exists());
        assert_eq!(std::fs::read(d.join("kept.csv")).unwrap(), b"v2");
        assert_eq!(std::fs::read(d.join("notes.txt")).unwrap(), b"the user's", "a file the run did not write stays");
        let manifest = std::fs::read_to_string(d.join(MANIFEST)).unwrap();
        assert_eq!(manifest.lines().map(|l| l.splitn(3, ' ').nth(2).unwrap()).collect::<Vec<_>>(), ["kept.csv"]);
        // claimed again by the same run: nothing is removed
        claim_output_dir(&d).unwrap();
        assert!(d.join("kept.csv").exists());
        // a manifest entry that leaves the directory is never followed
        // a file the run wrote and the user then edited is the user's
        std::thread::sleep(std::time::Duration::from_millis(20));
        std::fs::write(d.join("kept.csv"), b"edited by hand").unwrap();
        release_output_dir(&d);
        claim_output_dir(&d).unwrap();
        assert_eq!(std::fs::read(d.join("kept.csv")).unwrap(), b"edited by hand");
        let outside = d.parent().unwrap().join("outside.txt");
        std::fs::write(&outside, b"x").unwrap();
        let (s, m) = fingerprint(&outside).unwrap();
        std::fs::write(d.join(MANIFEST), format!("{s} {m} ../outside.txt\n{s} {m} {}\n", outside.display())).unwrap();
        release_output_dir(&d);
        claim_output_dir(&d).unwrap();
        assert!(outside.exists());
        let _ = std::fs::remove_file(outside);
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn concurrent_writers_of_one_file_never_collide() {
        let d = scratch("race");
        std::fs::create_dir_all(&d).unwrap();
        let p = d.join("x.bin");
        std::thread::scope(|s| {
            for k in 0..8u8 {
                let p = &p;
                s.spawn(move || {
                    for _ in 0..50 {
                        write_atomic(p, &[k; 4096]).unwrap();
                    }
                });
            }
        });
        let b = std::fs::read(&p).unwrap();
        assert!(b.len() == 4096 && b.iter().all(|&x| x == b[0]), "one writer's whole file");
        let left: Vec<_> = std::fs::read_dir(&d).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(left.len(), 1, "no temporary left: {left:?}");
        let _ = std::fs::remove_dir_all(&d);
    }
}
