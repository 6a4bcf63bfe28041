//! A PDF of a report page, printed by a headless Chromium (its print CSS gives the A4 pages).
//!
//! The browser is looked for as `VBI_CHROMIUM` (a path), then `chromium-headless-shell`,
//! `chromium`, `chromium-browser`, `google-chrome` on the `PATH`; [`find_browser`] tells a caller
//! before any work whether a PDF can be made. Printing runs the browser on the page's file with
//! no network use (the page is self-contained) in a profile directory of its own, and gives up
//! after [`TIMEOUT`].
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// How long a print may take.
pub const TIMEOUT: Duration = Duration::from_secs(120);

/// The browsers looked for, in order.
pub const BROWSERS: [&str; 4] = ["chromium-headless-shell", "chromium", "chromium-browser", "google-chrome"];

/// Why no PDF was made.
#[derive(Debug, thiserror::Error)]
pub enum PdfError {
    /// No browser.
    #[error("--pdf needs a headless Chromium: none of {} is on the PATH and VBI_CHROMIUM is not set (Debian: apt install chromium-headless-shell)", BROWSERS.join(", "))]
    NoBrowser,
    /// The browser failed.
    #[error("{browser} could not print {page} to PDF: {reason}")]
    Failed {
        /// The browser.
        browser: PathBuf,
        /// The page.
        page: PathBuf,
        /// What happened.
        reason: String,
    },
}

/// The browser to print with (module docs), if any.
pub fn find_browser() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("VBI_CHROMIUM").map(PathBuf::from) {
        return p.is_file().then_some(p);
    }
    let path = std::env::var_os("PATH")?;
    BROWSERS.iter().find_map(|b| std::env::split_paths(&path).map(|d| d.join(b)).find(|p| p.is_file()))
}

/// Print `html` (a file) to `pdf` (written to a temporary name beside it, then renamed; recorded
/// as an output of a claimed directory).
pub fn print(html: &Path, pdf: &Path) -> Result<(), PdfError> {
    let browser = find_browser().ok_or(PdfError::NoBrowser)?;
    let fail = |reason: String| PdfError::Failed { browser: browser.clone(), page: html.to_path_buf(), reason };
    let page = html.canonicalize().map_err(|e| fail(e.to_string()))?;
    let tmp =
        pdf.with_file_name(format!(".{}.{}.part", pdf.file_name().map(|s| s.to_string_lossy()).unwrap_or_default(), std::process::id()));
    let profile = std::env::temp_dir().join(format!("vbi-pdf-profile-{}", std::process::id()));
    std::fs::create_dir_all(&profile).map_err(|e| fail(e.to_string()))?;
    // the browser's messages to a file (a pipe left undrained could fill and stall it)
    let log = profile.join("stderr.log");
    let log_file = std::fs::File::create(&log).map_err(|e| fail(e.to_string()))?;
    use std::os::unix::process::CommandExt;
    // its own process group: the Debian command is a script that starts the browser, and a
    // timeout must end both
    let mut child = std::process::Command::new(&browser)
        .process_group(0)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--no-first-run",
            "--no-pdf-header-footer",
            "--run-all-compositor-stages-before-draw",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg(format!("--print-to-pdf={}", tmp.display()))
        .arg(format!("file://{}", page.display()))
        .stdin(std::process::Stdio::null())
        .stdout(std::process::Stdio::null())
        .stderr(log_file)
        .spawn()
        .map_err(|e| fail(e.to_string()))?;
    let t0 = Instant::now();
    let status = loop {
        match child.try_wait().map_err(|e| fail(e.to_string()))? {
            Some(s) => break s,
            None if t0.elapsed() > TIMEOUT => {
                let _ = std::process::Command::new("kill").args(["-KILL", "--", &format!("-{}", child.id())]).status();
                let _ = child.kill();
                let _ = child.wait();
                let _ = std::fs::remove_dir_all(&profile);
                let _ = std::fs::remove_file(&tmp);
                return Err(fail(format!("no PDF after {} s", TIMEOUT.as_secs())));
            }
            None => std::thread::sleep(Duration::from_millis(50)),
        }
    };
    let err = std::fs::read_to_string(&log).unwrap_or_default();
    let _ = std::fs::remove_dir_all(&profile);
    let ok = std::fs::read(&tmp).is_ok_and(|b| b.starts_with(b"%PDF"));
    if !status.success() || !ok {
        let _ = std::fs::remove_file(&tmp);
        let last = err.lines().rev().find(|l| !l.trim().is_empty()).unwrap_or("").to_string();
        return Err(fail(format!("exit {status}, no PDF written{}", if last.is_empty() { String::new() } else { format!(": {last}") })));
    }
    std::fs::rename(&tmp, pdf).map_err(|e| fail(e.to_string()))?;
    crate::record_output(pdf);
    Ok(())
}
