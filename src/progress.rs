//! How long library work reports its progress without the library knowing about terminals:
//! the command line implements [`Progress`] with indicatif bars, a Python caller or a cluster
//! job with its own logger, and [`Silent`] ignores it.
//!
//! Work is counted in units the caller names in [`Progress::start`] (pixels, frames, images,
//! pairs); calls may come from any worker thread, so implementations are `Sync`.

/// A receiver of progress reports. Every method has a do-nothing default.
pub trait Progress: Sync {
    /// A new stage begins: `total` units of work, described by `label` (e.g. `"frames"`).
    fn start(&self, _total: u64, _label: &str) {}
    /// `n` more units of the current stage are done.
    fn advance(&self, _n: u64) {}
    /// The current stage is over.
    fn finish(&self) {}
}

/// Ignores every report.
#[derive(Clone, Copy, Debug, Default)]
pub struct Silent;

impl Progress for Silent {}

/// A closure receives the finished units (`advance`) and nothing else, so `&|n| bar.inc(n)`
/// is a progress receiver.
impl<F: Fn(u64) + Sync> Progress for F {
    fn advance(&self, n: u64) {
        self(n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicU64, Ordering};

    #[test]
    fn a_closure_counts_advances_and_silent_ignores_them() {
        let done = AtomicU64::new(0);
        let count = |n: u64| {
            done.fetch_add(n, Ordering::Relaxed);
        };
        let receiver: &dyn Progress = &count;
        receiver.start(10, "pixels");
        receiver.advance(3);
        receiver.advance(4);
        receiver.finish();
        Silent.advance(5);
        assert_eq!(done.load(Ordering::Relaxed), 7);
    }
}
