//! The progress of a training job in epochs: a bar on a terminal, a line per
//! checkpoint in a log.

use crate::error::{Error, Result};
use indicatif::{ProgressBar, ProgressState, ProgressStyle};
use std::borrow::Cow;
use std::time::Duration;

/// A progress bar over epochs that may start part-way (a resumed run or campaign).
///
/// Its ETA is the mean pace of this process: indicatif's own estimator takes the
/// starting position for epochs just trained and, when an epoch takes seconds, shows a
/// few seconds left for minutes (measured: "1 second left" with 2090 nav epochs to go).
pub(crate) struct EpochBar {
    bar: ProgressBar,
    start: u64,
}

/// The time left at the mean pace since `elapsed` began at epoch `start`; none before
/// the first epoch.
fn eta(elapsed: Duration, start: u64, position: u64, total: u64) -> Option<Duration> {
    let trained = position.checked_sub(start).filter(|&n| n > 0)?;
    Some(elapsed.mul_f64(total.saturating_sub(position) as f64 / trained as f64))
}

/// `d` as hours:minutes:seconds, in the bar and in the log alike: whole units
/// (indicatif's `HumanDuration`) said "3 hours" for 2 h 36 min.
fn clock(d: Duration) -> String {
    let s = d.as_secs();
    format!("{:02}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60)
}

impl EpochBar {
    /// A bar at `done` of `total` epochs; `what` names them ("epochs of the campaign").
    pub(crate) fn new(total: u64, done: u64, what: &str) -> Result<Self> {
        let template = format!("{{prefix}} {{bar:30}} {{pos}}/{{len}} {what}  {{msg}}  [{{elapsed_precise}} < {{eta_measured}}]");
        let style = ProgressStyle::with_template(&template).map_err(|e| Error::Invalid(e.to_string()))?.with_key(
            "eta_measured",
            move |state: &ProgressState, out: &mut dyn std::fmt::Write| {
                let _ = match eta(state.elapsed(), done, state.pos(), state.len().unwrap_or(0)) {
                    Some(left) => out.write_str(&clock(left)),
                    None => out.write_str("--:--:--"),
                };
            },
        );
        let bar = ProgressBar::new(total).with_position(done).with_style(style);
        Ok(EpochBar { bar, start: done })
    }

    /// Names what is training now (a campaign's run).
    pub(crate) fn set_prefix(&self, prefix: impl Into<Cow<'static, str>>) {
        self.bar.set_prefix(prefix);
    }

    pub(crate) fn set_message(&self, message: impl Into<Cow<'static, str>>) {
        self.bar.set_message(message);
    }

    /// One more epoch trained.
    pub(crate) fn inc(&self) {
        self.bar.inc(1);
    }

    /// Stops drawing, the bar left where it stands (short of the end after `--stop-after`).
    pub(crate) fn finish(&self) {
        self.bar.abandon();
    }

    /// Writes `line` to stderr when the bar is hidden (stderr not a terminal: `nohup`, a
    /// cluster job), so that a log shows progress before the end.
    pub(crate) fn log(&self, line: &str) {
        if self.bar.is_hidden() {
            let prefix = self.bar.prefix();
            let who = if prefix.is_empty() { String::new() } else { format!("{prefix}: ") };
            let (position, total) = (self.bar.position(), self.bar.length().unwrap_or(0));
            let elapsed = self.bar.elapsed();
            let left = eta(elapsed, self.start, position, total).map_or("unknown".into(), |d| format!("about {}", clock(d)));
            eprintln!("{who}{line} [{position}/{total} epochs, {} elapsed, {left} left]", clock(elapsed));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eta_is_the_pace_of_the_epochs_this_process_trained() {
        // Resumed at 3900 of 6000: 100 epochs in 50 s leave 2000 epochs, 1000 s.
        assert_eq!(eta(Duration::from_secs(50), 3900, 4000, 6000), Some(Duration::from_secs(1000)));
        assert_eq!(eta(Duration::from_secs(50), 0, 6000, 6000), Some(Duration::ZERO));
        // Nothing trained yet: no pace to go by.
        assert_eq!(eta(Duration::from_secs(50), 3900, 3900, 6000), None);
    }

    #[test]
    fn clock_keeps_minutes_and_seconds_past_the_hour() {
        assert_eq!(clock(Duration::from_secs(2 * 3600 + 36 * 60 + 5)), "02:36:05");
        assert_eq!(clock(Duration::from_millis(59_999)), "00:00:59");
        assert_eq!(clock(Duration::from_secs(100 * 3600)), "100:00:00");
    }
}
