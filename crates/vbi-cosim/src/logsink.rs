//! Collects the messages FMUs send through the FMI logger (routed by the `fmi` crate to `log`),
//! so that a failing call can be reported with the FMU's own explanation.
use std::sync::Mutex;

struct Sink {
    verbose: bool,
}

static MESSAGES: Mutex<Vec<String>> = Mutex::new(Vec::new());

impl log::Log for Sink {
    fn enabled(&self, m: &log::Metadata) -> bool {
        m.level() <= log::Level::Info
    }
    fn log(&self, r: &log::Record) {
        if r.level() <= log::Level::Warn || (self.verbose && r.level() <= log::Level::Info) {
            let msg = format!("[{}] {}", r.target(), r.args());
            if r.level() <= log::Level::Warn {
                let mut m = MESSAGES.lock().unwrap_or_else(|e| e.into_inner());
                m.push(msg.clone());
                let n = m.len();
                if n > 200 {
                    m.drain(0..n - 100);
                }
            }
            if self.verbose {
                eprintln!("{msg}");
            }
        }
    }
    fn flush(&self) {}
}

/// Install the sink (once).
pub fn init(verbose: bool) {
    let _ = log::set_boxed_logger(Box::new(Sink { verbose }));
    log::set_max_level(log::LevelFilter::Info);
}

/// Take the messages logged since the last call.
pub fn take() -> Vec<String> {
    std::mem::take(&mut *MESSAGES.lock().unwrap_or_else(|e| e.into_inner()))
}
