//! Progress of long work on stderr: a bar on a terminal, and where stderr is not a
//! terminal (redirected, CI) a plain line at a modest interval (what, done / planned,
//! elapsed, eta); nothing at all under `--quiet`; to a hook instead where an embedding
//! (the Python package) set one.

use indicatif::{
    HumanDuration, ProgressBar, ProgressDrawTarget, ProgressState, ProgressStyle, TermLike,
};
use std::io::IsTerminal;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

static QUIET: AtomicBool = AtomicBool::new(false);

/// A receiver of progress in place of stderr: (what, done, planned; 0 planned for work of
/// unknown length), called at most a few times a second per bar.
pub type Hook = std::sync::Arc<dyn Fn(&str, u64, u64) + Send + Sync>;

static HOOK: Mutex<Option<Hook>> = Mutex::new(None);

/// Send all progress to `hook` (None: back to stderr) for the whole process.
pub fn set_hook(hook: Option<Hook>) {
    *HOOK.lock().unwrap() = hook;
}

fn hook() -> Option<Hook> {
    HOOK.lock().unwrap().clone()
}

/// Field separator of the hook's template (a control character no message holds).
const SEP: char = '\u{1f}';

/// Seconds between a bar's hook calls (its last step always goes through).
const HOOK_INTERVAL_S: f64 = 0.25;

/// A "terminal" that parses the hook template's line and hands its fields to the hook.
struct HookLines(Hook, Mutex<Option<Instant>>);

impl std::fmt::Debug for HookLines {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("HookLines")
    }
}

impl TermLike for HookLines {
    fn width(&self) -> u16 {
        160
    }
    fn move_cursor_up(&self, _: usize) -> std::io::Result<()> {
        Ok(())
    }
    fn move_cursor_down(&self, _: usize) -> std::io::Result<()> {
        Ok(())
    }
    fn move_cursor_right(&self, _: usize) -> std::io::Result<()> {
        Ok(())
    }
    fn move_cursor_left(&self, _: usize) -> std::io::Result<()> {
        Ok(())
    }
    fn write_line(&self, s: &str) -> std::io::Result<()> {
        self.write_str(s)
    }
    fn write_str(&self, s: &str) -> std::io::Result<()> {
        let f: Vec<&str> = s.trim().split(SEP).collect();
        if let [what, done, planned] = f[..] {
            let n = |v: &str| v.trim().parse::<u64>().unwrap_or(0);
            let (done, planned) = (n(done), n(planned));
            let mut last = self.1.lock().unwrap();
            let due = last.is_none_or(|t| t.elapsed().as_secs_f64() >= HOOK_INTERVAL_S);
            if due || (planned > 0 && done >= planned) {
                (self.0)(what.trim(), done, planned);
                *last = Some(Instant::now());
            }
        }
        Ok(())
    }
    fn clear_line(&self) -> std::io::Result<()> {
        Ok(())
    }
    fn flush(&self) -> std::io::Result<()> {
        Ok(())
    }
}

/// Seconds between plain progress lines (env `ROCKFIT_PROGRESS_INTERVAL_S` overrides).
pub const LINE_INTERVAL_S: f64 = 20.0;

/// Switch progress off for the whole process (`--quiet`).
pub fn set_quiet(quiet: bool) {
    QUIET.store(quiet, Ordering::SeqCst);
}

/// Whether progress is reported at all (false only under `--quiet`).
pub fn enabled() -> bool {
    !QUIET.load(Ordering::SeqCst)
}

/// Whether progress is drawn as a live bar (stderr is a terminal and `CI` is unset).
pub fn live() -> bool {
    std::io::stderr().is_terminal() && std::env::var_os("CI").is_none()
}

fn interval() -> Duration {
    let s = std::env::var("ROCKFIT_PROGRESS_INTERVAL_S")
        .ok()
        .and_then(|v| v.parse::<f64>().ok())
        .filter(|v| v.is_finite() && *v >= 0.0)
        .unwrap_or(LINE_INTERVAL_S);
    Duration::from_secs_f64(s)
}

/// A "terminal" that prints a bar's state as one plain stderr line at most every
/// `every`: what a log file or CI can show.
#[derive(Debug)]
struct PlainLines {
    every: Duration,
    last: Mutex<Option<Instant>>,
}

impl TermLike for PlainLines {
    fn width(&self) -> u16 {
        160
    }
    fn move_cursor_up(&self, _: usize) -> std::io::Result<()> {
        Ok(())
    }
    fn move_cursor_down(&self, _: usize) -> std::io::Result<()> {
        Ok(())
    }
    fn move_cursor_right(&self, _: usize) -> std::io::Result<()> {
        Ok(())
    }
    fn move_cursor_left(&self, _: usize) -> std::io::Result<()> {
        Ok(())
    }
    fn write_line(&self, s: &str) -> std::io::Result<()> {
        self.write_str(s)
    }
    fn write_str(&self, s: &str) -> std::io::Result<()> {
        let s = s.trim();
        if s.is_empty() {
            return Ok(());
        }
        let mut last = self.last.lock().unwrap();
        if last.is_none_or(|t| t.elapsed() >= self.every) {
            eprintln!("progress: {s}");
            *last = Some(Instant::now());
        }
        Ok(())
    }
    fn clear_line(&self) -> std::io::Result<()> {
        Ok(())
    }
    fn flush(&self) -> std::io::Result<()> {
        Ok(())
    }
}

/// Time left at the average pace so far, seconds; None before the first step. indicatif's
/// own `{eta}` follows the recent rate, which for a few steps of minutes each swings to
/// hours or years between steps ("eta 8070y" a second after a slow step).
pub fn eta_s(elapsed_s: f64, pos: u64, len: u64) -> Option<f64> {
    (pos > 0).then(|| elapsed_s / pos as f64 * len.saturating_sub(pos) as f64)
}

fn eta_key(state: &ProgressState, w: &mut dyn std::fmt::Write) {
    let len = state.len().unwrap_or(0);
    let _ = match eta_s(state.elapsed().as_secs_f64(), state.pos(), len) {
        Some(s) => write!(w, "{:#}", HumanDuration(Duration::from_secs_f64(s))),
        None => write!(w, "?"),
    };
}

/// A bar of `len` steps labelled `msg`: live on a terminal, plain lines elsewhere,
/// hidden under `--quiet`.
pub fn bar(len: u64, msg: &str) -> ProgressBar {
    if !enabled() {
        return ProgressBar::hidden();
    }
    if let Some(h) = hook() {
        let pb = ProgressBar::with_draw_target(
            Some(len),
            ProgressDrawTarget::term_like_with_hz(Box::new(HookLines(h, Mutex::new(None))), 4),
        );
        pb.set_style(
            ProgressStyle::with_template(&format!("{{msg}}{SEP}{{pos}}{SEP}{{len}}")).unwrap(),
        );
        pb.set_message(msg.to_string());
        return pb;
    }
    if live() {
        let pb = ProgressBar::new(len);
        pb.set_style(
            ProgressStyle::with_template(
                "{msg:>14} [{bar:40}] {pos}/{len} {elapsed_precise} eta {eta_avg}",
            )
            .unwrap()
            .with_key("eta_avg", eta_key)
            .progress_chars("=> "),
        );
        pb.set_message(msg.to_string());
        return pb;
    }
    let term = PlainLines {
        every: interval(),
        last: Mutex::new(None),
    };
    let pb = ProgressBar::with_draw_target(
        Some(len),
        ProgressDrawTarget::term_like_with_hz(Box::new(term), 2),
    );
    pb.set_style(
        ProgressStyle::with_template("{msg} {pos}/{len} done, {elapsed} elapsed, eta {eta_avg}")
            .unwrap()
            .with_key("eta_avg", eta_key),
    );
    pb.set_message(msg.to_string());
    // Ticks redraw, so a stage with rare steps still prints its elapsed time each interval.
    pb.enable_steady_tick(Duration::from_secs(1));
    pb
}

/// A spinner for work of unknown length (`msg` says what and the estimate), ticking on
/// its own so a long silent step still shows it is alive.
pub fn spinner(msg: &str) -> ProgressBar {
    let pb = bar(0, msg);
    if pb.is_hidden() || hook().is_some() {
        return pb;
    }
    pb.set_length(0);
    pb.set_style(
        ProgressStyle::with_template(if live() {
            "{spinner} {msg} {elapsed_precise}"
        } else {
            "{msg}, {elapsed} elapsed"
        })
        .unwrap(),
    );
    pb.enable_steady_tick(Duration::from_millis(250));
    pb
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eta_is_the_average_pace_and_unknown_before_the_first_step() {
        assert_eq!(eta_s(30.0, 0, 5), None);
        assert_eq!(eta_s(240.0, 3, 5), Some(160.0));
        assert_eq!(eta_s(240.0, 5, 5), Some(0.0));
        assert_eq!(eta_s(240.0, 7, 5), Some(0.0));
    }
}
