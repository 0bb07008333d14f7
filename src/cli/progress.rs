//! A progress bar on stderr that appears only for runs longer than a second
//! (and never when stderr is not a terminal).

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::time::{Duration, Instant};

/// Progress over a known amount of work, in `[0, total]`.
pub struct DelayedProgress {
    bar: Option<ProgressBar>,
    started: Instant,
    total: f64,
    label: String,
}

const RESOLUTION: u64 = 1000;

impl DelayedProgress {
    pub fn new(label: &str, total: f64) -> Self {
        Self {
            bar: None,
            started: Instant::now(),
            total,
            label: label.to_string(),
        }
    }

    /// Report `done` of `total`, with a short message.
    pub fn update(&mut self, done: f64, message: impl FnOnce() -> String) {
        if self.bar.is_none() {
            if self.started.elapsed() < Duration::from_secs(1) {
                return;
            }
            let bar = ProgressBar::with_draw_target(Some(RESOLUTION), ProgressDrawTarget::stderr());
            bar.set_style(
                ProgressStyle::with_template("{prefix} [{bar:40}] {percent:>3}% {msg} (eta {eta})")
                    .expect("valid template")
                    .progress_chars("=> "),
            );
            bar.set_prefix(self.label.clone());
            self.bar = Some(bar);
        }
        if let Some(bar) = &self.bar {
            let fraction = if self.total > 0.0 {
                (done / self.total).clamp(0.0, 1.0)
            } else {
                1.0
            };
            bar.set_position((fraction * RESOLUTION as f64) as u64);
            bar.set_message(message());
        }
    }

    pub fn finish(&mut self) {
        if let Some(bar) = self.bar.take() {
            bar.finish_and_clear();
        }
    }
}

impl DelayedProgress {
    /// Report point `index` of a branch of `what` (orbits, points): its
    /// parameter and stability.
    pub fn branch_point(&mut self, what: &str, index: usize, point: &bifur::cont::BranchPoint) {
        let (p, stable) = (point.parameter(), point.analysis.stable);
        self.update(index as f64, || {
            let state = if stable { "stable" } else { "unstable" };
            format!("{} {what}, par = {p:.6}, {state}", index + 1)
        });
    }
}
