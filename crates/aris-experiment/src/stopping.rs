//! Whether a stop request can wait: while a training loop runs, a stop (Ctrl-C, SIGTERM) sets
//! the flag it polls, and it checkpoints before it returns; before one runs (building
//! references, planners, hover-rate maps, environments and networks) there is nothing to save,
//! and a program exits at once. Every file the crate writes is written whole or not at all
//! (`tables::write_atomic`), so an exit between loops loses only work not yet saved.

use std::sync::atomic::{AtomicUsize, Ordering};

static POLLING: AtomicUsize = AtomicUsize::new(0);

/// Held by a training loop from the end of its set-up until it has saved its runs: while one
/// lives, [`polled`] is true.
#[derive(Debug)]
pub struct Polling(());

impl Polling {
    /// Marks a loop that polls the stop flag from now on.
    pub fn start() -> Self {
        POLLING.fetch_add(1, Ordering::SeqCst);
        Polling(())
    }
}

impl Drop for Polling {
    fn drop(&mut self) {
        POLLING.fetch_sub(1, Ordering::SeqCst);
    }
}

/// Whether some training loop of this process polls the stop flag now (and will save before
/// it stops); when false, a stop request has nothing to wait for.
pub fn polled() -> bool {
    POLLING.load(Ordering::SeqCst) > 0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_loop_is_polled_while_its_guard_lives() {
        // (Other tests' loops may run beside this one, so only the held state is certain.)
        let _a = Polling::start();
        let b = Polling::start();
        drop(b);
        assert!(polled());
    }
}
