//! Progress bars on standard error for long work (many frames, large reads): drawn only when
//! asked for and when standard error is a terminal, so pipes, files and tests see nothing.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;

fn visible(enabled: bool) -> bool {
    enabled && std::io::stderr().is_terminal()
}

/// A counter of analysed frames (the total is unknown while a dump is streamed).
pub fn frames(enabled: bool) -> ProgressBar {
    if !visible(enabled) {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr());
    if let Ok(style) = ProgressStyle::with_template("{spinner} {pos} frames analysed ({elapsed})") {
        bar.set_style(style);
    }
    bar
}

/// A spinner with a message, for one long step (a network solve, a large read).
pub fn spinner(enabled: bool, message: &str) -> ProgressBar {
    if !visible(enabled) {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr());
    if let Ok(style) = ProgressStyle::with_template("{spinner} {msg} ({elapsed})") {
        bar.set_style(style);
    }
    bar.set_message(message.to_string());
    bar.enable_steady_tick(std::time::Duration::from_millis(120));
    bar
}
