//! A progress indicator on stderr for long runs: `\rosc-sim:  42.0 % (t = 4.20 s of 10.00 s)`.
//!
//! It appears only once a run has taken [`SHOW_AFTER`] of wall time, is redrawn at most every
//! [`REDRAW_EVERY`], and is off when stderr is not a terminal ([`ProgressMode::Auto`]) or when
//! disabled. The wall clock only decides what is printed, never what is simulated, so it does
//! not affect determinism.

use std::io::{IsTerminal, Write};
use std::time::{Duration, Instant};

/// Wall time after which the indicator appears.
pub const SHOW_AFTER: Duration = Duration::from_secs(2);
/// Minimum wall time between redraws.
pub const REDRAW_EVERY: Duration = Duration::from_millis(250);
/// The clock is read once every this many updates (reading it costs tens of ns).
const CLOCK_EVERY: u32 = 256;

/// When to show the indicator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ProgressMode {
    /// Only when stderr is a terminal.
    #[default]
    Auto,
    /// Never.
    Off,
    /// Even when stderr is not a terminal (e.g. to a log file).
    Always,
}

/// The indicator of one run.
#[derive(Debug)]
pub struct Progress {
    enabled: bool,
    total: f64,
    start: Instant,
    last_draw: Option<Instant>,
    calls: u32,
}

impl Progress {
    /// An indicator for a run of `total` simulated seconds.
    pub fn new(mode: ProgressMode, total: f64) -> Self {
        let enabled = match mode {
            ProgressMode::Auto => std::io::stderr().is_terminal(),
            ProgressMode::Off => false,
            ProgressMode::Always => true,
        };
        Self {
            enabled: enabled && total > 0.0,
            total,
            start: Instant::now(),
            last_draw: None,
            calls: 0,
        }
    }

    /// Whether anything was printed so far.
    pub fn shown(&self) -> bool {
        self.last_draw.is_some()
    }

    /// Reports that `elapsed` simulated seconds of the run are done.
    #[inline]
    pub fn update(&mut self, elapsed: f64) {
        if !self.enabled {
            return;
        }
        self.calls = self.calls.wrapping_add(1);
        if !self.calls.is_multiple_of(CLOCK_EVERY) {
            return;
        }
        let now = Instant::now();
        let due = match self.last_draw {
            None => now.duration_since(self.start) >= SHOW_AFTER,
            Some(last) => now.duration_since(last) >= REDRAW_EVERY,
        };
        if due {
            self.draw(elapsed, "");
            self.last_draw = Some(now);
        }
    }

    /// Ends the run: completes the line if the indicator was shown.
    pub fn finish(&mut self) {
        if self.enabled && self.shown() {
            let wall = self.start.elapsed().as_secs_f64();
            self.draw(self.total, &format!(", {wall:.1} s wall\n"));
            self.enabled = false;
        }
    }

    fn draw(&self, elapsed: f64, suffix: &str) {
        let pct = 100.0 * (elapsed / self.total).clamp(0.0, 1.0);
        let mut err = std::io::stderr().lock();
        let _ = write!(
            err,
            "\rosc-sim: {pct:5.1} % (t = {elapsed:.2} s of {:.2} s){suffix}",
            self.total
        );
        let _ = err.flush();
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        // A run that stopped on an error still ends its line.
        if self.enabled && self.shown() {
            let _ = writeln!(std::io::stderr());
        }
    }
}
