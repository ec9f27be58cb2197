//! Ctrl-C and SIGTERM: a run stops between batches and leaves consistent outputs.
//!
//! The first SIGINT or SIGTERM only raises a flag. The run finishes the batch it is
//! writing (so spectra.csv, records.csv and the per-record files hold the same records),
//! commits its files, says it was interrupted and exits 128 + the signal (130 for SIGINT,
//! 143 for SIGTERM), the shell convention. A second signal ends the process at once, for
//! a user who does not want to wait for the batch. Schedulers send SIGTERM before SIGKILL
//! (Slurm waits KillWait, 30 s by default), which is why the batch in hand is finished
//! rather than a record.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// Whether (and by which signal) the run was asked to stop. Cloning shares the flag.
#[derive(Debug, Clone, Default)]
pub struct Interrupt {
    signal: Arc<AtomicUsize>,
}

impl Interrupt {
    /// A flag nothing raises but [`Interrupt::raise`]: for library callers and tests.
    pub fn none() -> Self {
        Self::default()
    }

    /// Install the SIGINT/SIGTERM handlers (Unix; elsewhere a flag nothing raises).
    pub fn install() -> std::io::Result<Self> {
        let me = Self::default();
        #[cfg(unix)]
        {
            use signal_hook::consts::{SIGINT, SIGTERM};
            use signal_hook::flag;
            let armed = Arc::new(AtomicBool::new(false));
            for sig in [SIGINT, SIGTERM] {
                // Order matters: the shutdown is checked before the flag is armed, so the
                // first signal arms it and only a second one exits.
                flag::register_conditional_shutdown(sig, 128 + sig, Arc::clone(&armed))?;
                flag::register(sig, Arc::clone(&armed))?;
                flag::register_usize(sig, Arc::clone(&me.signal), sig as usize)?;
            }
        }
        Ok(me)
    }

    /// Raise the flag as signal `sig` would.
    pub fn raise(&self, sig: i32) {
        self.signal.store(sig as usize, Ordering::SeqCst);
    }

    /// The signal that asked the run to stop, if one did.
    pub fn signal(&self) -> Option<i32> {
        match self.signal.load(Ordering::SeqCst) {
            0 => None,
            s => Some(s as i32),
        }
    }

    pub fn raised(&self) -> bool {
        self.signal().is_some()
    }
}

/// The exit code after signal `sig`: 128 + its number (130 SIGINT, 143 SIGTERM).
pub fn exit_code(sig: i32) -> u8 {
    (128 + sig).clamp(0, 255) as u8
}

/// A signal's usual name for messages.
pub fn signal_name(sig: i32) -> String {
    match sig {
        2 => "SIGINT (Ctrl-C)".into(),
        15 => "SIGTERM".into(),
        s => format!("signal {s}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn raised_flag_is_shared_and_maps_to_shell_codes() {
        let a = Interrupt::none();
        let b = a.clone();
        assert!(!b.raised());
        a.raise(15);
        assert_eq!(b.signal(), Some(15));
        assert_eq!(exit_code(2), 130);
        assert_eq!(exit_code(15), 143);
    }
}
