//! Stop requests: SIGINT (Ctrl-C) and SIGTERM (what Slurm, `timeout` and `kill` send) are
//! handled alike. The first raises a flag that the running command polls at its next safe
//! point (a generation, an episode, a frame), so that it keeps what is complete, closes its
//! recording and says how to continue; it then exits with 128 + the signal's number (130,
//! 143). A second signal quits at once with that status.

use std::sync::atomic::{AtomicBool, AtomicI32, Ordering};
use std::sync::Arc;

use anyhow::Context;
use signal_hook::consts::{SIGINT, SIGTERM};
use signal_hook::iterator::Signals;

/// The stop flag of a long-running command and the signal that raised it.
#[derive(Debug, Clone)]
pub struct StopRequests {
    cancel: Arc<AtomicBool>,
    signal: Arc<AtomicI32>,
}

impl StopRequests {
    /// Starts listening for SIGINT and SIGTERM. On the first, prints `"<signal>: {first}"`
    /// (what the command does now) and raises the flag.
    pub fn install(first: &'static str) -> anyhow::Result<Self> {
        let cancel = Arc::new(AtomicBool::new(false));
        let signal = Arc::new(AtomicI32::new(0));
        let mut signals =
            Signals::new([SIGINT, SIGTERM]).context("cannot install the SIGINT/SIGTERM handler")?;
        let (flag, received) = (Arc::clone(&cancel), Arc::clone(&signal));
        std::thread::Builder::new()
            .name("spikewalk-signals".into())
            .spawn(move || {
                for number in signals.forever() {
                    if flag.swap(true, Ordering::SeqCst) {
                        eprintln!("\n{}: quitting at once", name(number));
                        std::process::exit(128 + number);
                    }
                    received.store(number, Ordering::SeqCst);
                    eprintln!(
                        "\n{}: {first} (send it again to quit at once)",
                        name(number)
                    );
                }
            })
            .context("cannot start the signal-handling thread")?;
        Ok(Self { cancel, signal })
    }

    /// The flag the library polls.
    pub fn flag(&self) -> Arc<AtomicBool> {
        Arc::clone(&self.cancel)
    }

    /// The exit status of a command stopped by this request: 128 + the signal's number
    /// (130 when no signal is recorded, as for Ctrl-C).
    pub fn exit_status(&self) -> u8 {
        match self.signal.load(Ordering::SeqCst) {
            0 => 128 + SIGINT as u8,
            number => (128 + number) as u8,
        }
    }

    /// An [`super::Interrupted`] error with `message` and this request's exit status.
    pub fn interrupted(&self, message: String) -> anyhow::Error {
        super::Interrupted {
            message,
            status: self.exit_status(),
        }
        .into()
    }
}

/// How a user knows the signal: Ctrl-C for SIGINT.
fn name(number: i32) -> &'static str {
    match number {
        SIGINT => "Ctrl-C",
        SIGTERM => "SIGTERM",
        _ => "signal",
    }
}
