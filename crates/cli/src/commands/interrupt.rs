//! SIGINT / SIGTERM as a flag the run loops poll between steps and between runs.
//!
//! The first signal only sets the flag: the loops stop, open MCAP writers are finished, the
//! results gathered so far are written, and the process exits with `128 + signal` (130 for
//! SIGINT, 143 for SIGTERM). A second signal of either kind exits at once with that code.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use anyhow::Context;
use signal_hook::consts::{SIGINT, SIGTERM};

/// The shared interrupt flag.
#[derive(Debug, Clone)]
pub struct Interrupt {
    /// The number of the last signal received, 0 while none.
    signal: Arc<AtomicUsize>,
}

impl Interrupt {
    /// Installs the SIGINT and SIGTERM handlers.
    pub fn install() -> anyhow::Result<Interrupt> {
        let signal = Arc::new(AtomicUsize::new(0));
        let second = Arc::new(AtomicBool::new(false));
        for sig in [SIGINT, SIGTERM] {
            // registered first, so it sees `second` as it was before this signal set it
            let code = 128 + sig;
            signal_hook::flag::register_conditional_shutdown(sig, code, Arc::clone(&second))
                .context("installing the second-signal handler")?;
            signal_hook::flag::register(sig, Arc::clone(&second))
                .context("installing the signal handler")?;
            // `sig` is a small positive signal number
            let value = usize::try_from(sig).unwrap_or(usize::MAX);
            signal_hook::flag::register_usize(sig, Arc::clone(&signal), value)
                .context("installing the signal handler")?;
        }
        Ok(Interrupt { signal })
    }

    /// Whether a signal has arrived.
    pub fn is_raised(&self) -> bool {
        self.signal.load(Ordering::Relaxed) != 0
    }

    /// Exit code for the signal received: `128 + signal`, or `None` while none arrived.
    pub fn exit_code(&self) -> Option<u8> {
        match self.signal.load(Ordering::Relaxed) {
            0 => None,
            sig => Some(u8::try_from(128 + sig).unwrap_or(u8::MAX)),
        }
    }
}
