//! Capture of the FMUs' log messages.
//!
//! The `fmi` crate gives every instance the same C logger (from `fmi-sys`), which formats the
//! message and forwards it to the `log` crate's global logger as a record whose *target* is the
//! instance name (and module path `"logger"`); the FMU's log category is dropped on the way, and
//! fmi2Error and fmi2Fatal both arrive as `log::Level::Error`. Without a global logger the
//! messages are lost.
//!
//! [`install`] sets a small global logger that routes those records to a per-thread buffer,
//! keyed by instance name, so that [`crate::FmuSlave`] can attach the FMU's own explanation to
//! the error of the call that failed. FMI 2.0 instances are called from one thread at a time and
//! our slaves are `!Send`, so the FMU logs on the thread of the slave that called it.
//! If the application already installed another logger, that logger gets the records instead and
//! errors carry no FMU message.

use std::cell::{Cell, RefCell};
use std::collections::HashMap;
use std::sync::OnceLock;

/// The status an FMU passed to its logger, as far as the `fmi` crate keeps it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LogStatus {
    Ok,
    Warning,
    Discard,
    /// fmi2Error or fmi2Fatal (the `fmi` crate maps both to the same level).
    ErrorOrFatal,
}

impl std::fmt::Display for LogStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            LogStatus::Ok => "info",
            LogStatus::Warning => "warning",
            LogStatus::Discard => "discard",
            LogStatus::ErrorOrFatal => "error",
        })
    }
}

/// One message an FMU instance logged.
#[derive(Clone, Debug, PartialEq)]
pub struct FmuLogRecord {
    pub status: LogStatus,
    pub message: String,
}

struct Sink {
    pending: Vec<FmuLogRecord>,
    echo: bool,
}

thread_local! {
    static SINKS: RefCell<HashMap<String, Sink>> = RefCell::new(HashMap::new());
    /// How many records were routed to a pending buffer on this thread, ever: a slave whose last
    /// look saw the same count has nothing to drain (the hot path skips the map lookup).
    static ROUTED: Cell<u64> = const { Cell::new(0) };
}

/// The number of records routed to pending buffers on this thread so far.
#[inline]
pub(crate) fn routed_count() -> u64 {
    ROUTED.with(Cell::get)
}

/// Most messages kept per pending buffer (a slave drains it after every call).
const MAX_PENDING: usize = 1024;

struct CaptureLogger;

static LOGGER: CaptureLogger = CaptureLogger;
static INSTALLED: OnceLock<bool> = OnceLock::new();

impl log::Log for CaptureLogger {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }

    fn log(&self, record: &log::Record) {
        // This runs inside the FMU's logger callback (an `extern "C"` frame): it must not panic.
        if record.module_path() == Some("logger") {
            let status = match record.level() {
                log::Level::Error => LogStatus::ErrorOrFatal,
                log::Level::Warn => LogStatus::Warning,
                log::Level::Trace => LogStatus::Discard,
                _ => LogStatus::Ok,
            };
            let instance = record.target();
            let message = record.args().to_string();
            let routed = SINKS
                .try_with(|s| {
                    let Ok(mut sinks) = s.try_borrow_mut() else { return false };
                    let Some(sink) = sinks.get_mut(instance) else { return false };
                    if sink.echo {
                        eprintln!("[{instance}] {status}: {message}");
                    }
                    if sink.pending.len() < MAX_PENDING {
                        sink.pending.push(FmuLogRecord { status, message: message.clone() });
                        let _ = ROUTED.try_with(|n| n.set(n.get().wrapping_add(1)));
                    }
                    true
                })
                .unwrap_or(false);
            if !routed {
                eprintln!("[{instance}] {status}: {message}");
            }
        } else if record.level() <= log::Level::Warn {
            eprintln!("{} {}: {}", record.level(), record.target(), record.args());
        }
    }

    fn flush(&self) {}
}

/// Install the capturing logger as the process's `log` logger (once). Returns whether it is the
/// active logger (false if the application installed another one first).
pub fn install() -> bool {
    *INSTALLED.get_or_init(|| {
        let ok = log::set_logger(&LOGGER).is_ok();
        if ok && log::max_level() == log::LevelFilter::Off {
            // The FMU records bypass the level filter; this only lets the importer's own
            // warnings and errors through.
            log::set_max_level(log::LevelFilter::Warn);
        }
        ok
    })
}

/// Start capturing the messages of `instance` on this thread. Fails if a live slave of this
/// thread already uses the name (their messages could not be told apart).
pub(crate) fn register(instance: &str, echo: bool) -> Result<(), ()> {
    SINKS.with(|s| {
        let mut sinks = s.borrow_mut();
        if sinks.contains_key(instance) {
            return Err(());
        }
        sinks.insert(instance.to_string(), Sink { pending: Vec::new(), echo });
        Ok(())
    })
}

pub(crate) fn unregister(instance: &str) {
    let _ = SINKS.try_with(|s| {
        if let Ok(mut sinks) = s.try_borrow_mut() {
            sinks.remove(instance);
        }
    });
}

/// Move the messages `instance` logged since the last call into `out`.
#[inline]
pub(crate) fn drain_into(instance: &str, out: &mut Vec<FmuLogRecord>) {
    SINKS.with(|s| {
        if let Some(sink) = s.borrow_mut().get_mut(instance) {
            if !sink.pending.is_empty() {
                out.append(&mut sink.pending);
            }
        }
    })
}

pub(crate) fn set_echo(instance: &str, echo: bool) {
    SINKS.with(|s| {
        if let Some(sink) = s.borrow_mut().get_mut(instance) {
            sink.echo = echo;
        }
    })
}
