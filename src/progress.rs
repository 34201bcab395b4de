//! Progress bars for long work: shown on a terminal, silent in CI or when
//! stderr is redirected.

use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;

/// Whether progress should be drawn (stderr is a terminal and `CI` is unset).
pub fn enabled() -> bool {
    std::io::stderr().is_terminal() && std::env::var_os("CI").is_none()
}

/// A bar of `len` steps labelled `msg`; hidden where [`enabled`] is false.
pub fn bar(len: u64, msg: &str) -> ProgressBar {
    if !enabled() {
        return ProgressBar::hidden();
    }
    let pb = ProgressBar::new(len);
    pb.set_style(
        ProgressStyle::with_template(
            "{msg:>14} [{bar:40}] {pos}/{len} {elapsed_precise} eta {eta}",
        )
        .unwrap()
        .progress_chars("=> "),
    );
    pb.set_message(msg.to_string());
    pb
}
