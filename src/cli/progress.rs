//! The command line's progress bars: indicatif bars as the library's
//! [`Progress`](camsim::progress::Progress) receivers, one template per kind of work.

use camsim::progress::Progress;
use indicatif::{ProgressBar, ProgressStyle};

/// `camsim render`: percent of the pixels, elapsed time and estimate.
pub(crate) const PIXELS_TEMPLATE: &str = "{prefix} [{bar:32}] {percent:>3}% {elapsed_precise} eta {eta}";

/// `camsim generate`: frames done of all, rate and estimate.
pub(crate) const FRAMES_TEMPLATE: &str = "{prefix} [{bar:32}] {pos}/{len} frames {per_sec} eta {eta}";

/// `camsim eval`: items (frames or pairs) done of all, elapsed time and estimate.
pub(crate) const ITEMS_TEMPLATE: &str = "{prefix} [{bar:32}] {pos}/{len} {elapsed_precise} eta {eta}";

/// An indicatif bar drawn with a template as a library [`Progress`] receiver: `start`
/// restarts it with a length and a prefix, `advance` moves it, `finish` clears it. Hidden
/// when `quiet`.
pub(crate) struct TerminalBar(ProgressBar);

impl TerminalBar {
    /// A bar on the terminal drawn with `template`, or a hidden one when `quiet`.
    pub(crate) fn new(quiet: bool, template: &str) -> Self {
        let bar = if quiet {
            ProgressBar::hidden()
        } else {
            ProgressBar::new(0)
        };
        bar.set_style(
            ProgressStyle::with_template(template)
                .expect("static template")
                .progress_chars("=> "),
        );
        Self(bar)
    }
}

impl Progress for TerminalBar {
    fn start(&self, total: u64, label: &str) {
        self.0.reset();
        self.0.set_length(total);
        self.0.set_prefix(label.to_string());
    }

    fn advance(&self, n: u64) {
        self.0.inc(n);
    }

    fn finish(&self) {
        self.0.finish_and_clear();
    }
}
