//! Progress reporting for long operations. Library crates never print: they call a
//! [`Progress`] implementation supplied by the caller (the CLI draws it as a progress bar).

/// Receives progress reports. Implementations must be cheap and thread-safe.
pub trait Progress: Sync {
    /// `done` of `total` units of the named stage are complete (`total = 0`: unknown).
    fn report(&self, stage: &str, done: u64, total: u64);
}

/// Discards every report.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoProgress;

impl Progress for NoProgress {
    fn report(&self, _stage: &str, _done: u64, _total: u64) {}
}

impl<F: Fn(&str, u64, u64) + Sync> Progress for F {
    fn report(&self, stage: &str, done: u64, total: u64) {
        self(stage, done, total)
    }
}
