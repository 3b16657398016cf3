//! Ctrl-C (SIGINT) and SIGTERM: a run stops cleanly instead of dying where it stands.
//!
//! [`install`] registers, once per process, handlers that do nothing but record which signal
//! arrived (one atomic store: all that is safe inside a signal handler). The long loops of a
//! run (the live orchestrator, the one-process stream, the planning) poll [`check`] and return
//! the typed [`Interrupted`] error; everything on the way out is ordinary returning and
//! unwinding: the staging folder's `Drop`, the recorder closing its file, the removal of the
//! run's shared-memory files. `main` maps [`Interrupted`] to the shell's exit status for a
//! signal (128 + its number: 130 for SIGINT, 143 for SIGTERM).
//!
//! The handlers are those of the `signal-hook` crate's `flag` module, which does the
//! `sigaction` bookkeeping (and its async-signal safety) for us, without `unsafe` here. Only
//! `aris run` and the stage processes install them: every other command keeps the default,
//! dying at once.

use std::sync::Arc;
use std::sync::OnceLock;
use std::sync::atomic::{AtomicUsize, Ordering};

use signal_hook::consts::{SIGINT, SIGTERM};

/// A signal that asks a run to stop.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Signal {
    /// SIGINT: Ctrl-C at the terminal (to the whole process group).
    Int,
    /// SIGTERM: `kill`, a service manager or a batch scheduler.
    Term,
}

impl Signal {
    /// The signal's name, as `kill -l` spells it with the `SIG` prefix.
    pub fn name(self) -> &'static str {
        match self {
            Signal::Int => "SIGINT",
            Signal::Term => "SIGTERM",
        }
    }

    /// The exit status of a process ended by this signal, as the shell reports it.
    pub fn exit_code(self) -> u8 {
        128 + self.number() as u8
    }

    fn number(self) -> i32 {
        match self {
            Signal::Int => SIGINT,
            Signal::Term => SIGTERM,
        }
    }
}

/// The run was stopped by a signal; `note` says what was kept (`; what was recorded ...`).
#[derive(Debug)]
pub struct Interrupted {
    /// Which signal.
    pub signal: Signal,
    note: String,
}

impl Interrupted {
    /// The same, saying what was kept (appended to the message as it is).
    pub fn with_note(self, note: String) -> Self {
        Interrupted { note, ..self }
    }
}

impl std::fmt::Display for Interrupted {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "interrupted ({}){}", self.signal.name(), self.note)
    }
}

impl std::error::Error for Interrupted {}

/// The number of the latest signal received, 0 before any.
static RECEIVED: OnceLock<Arc<AtomicUsize>> = OnceLock::new();

/// Catch SIGINT and SIGTERM from now on (only noting them; see the module's text). Calling
/// it again does nothing.
pub fn install() -> std::io::Result<()> {
    if RECEIVED.get().is_some() {
        return Ok(());
    }
    let flag = Arc::new(AtomicUsize::new(0));
    for signal in [SIGINT, SIGTERM] {
        signal_hook::flag::register_usize(signal, Arc::clone(&flag), signal as usize)?;
    }
    RECEIVED.set(flag).ok();
    Ok(())
}

/// The signal received since [`install`], if any.
pub fn received() -> Option<Signal> {
    let n = RECEIVED.get()?.load(Ordering::Relaxed) as i32;
    match n {
        SIGINT => Some(Signal::Int),
        SIGTERM => Some(Signal::Term),
        _ => None,
    }
}

/// `Err(Interrupted)` once a signal has been received.
pub fn check() -> Result<(), Interrupted> {
    match received() {
        Some(signal) => Err(Interrupted {
            signal,
            note: String::new(),
        }),
        None => Ok(()),
    }
}

/// [`check`] as the `pipeline` crate's stop check ([`pipeline::Stop`]): planning ends with
/// [`Interrupted`] once a signal has been received.
pub fn stop() -> anyhow::Result<()> {
    Ok(check()?)
}

/// End this process as `signal` would have, had it not been caught (for a stage process
/// that has released its resources: its parent sees the signal, as before).
pub fn die_of(signal: Signal) -> ! {
    signal_hook::low_level::emulate_default_handler(signal.number()).ok();
    std::process::exit(i32::from(signal.exit_code()))
}
