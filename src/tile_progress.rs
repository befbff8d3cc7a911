//! The per-tile progress bar of long (anti-aliased) renders: shown on a terminal once a render has
//! taken more than a second, hidden otherwise (and never drawn into pipes or
//! CI logs). It only reads a tile counter, so it cannot change the image.

use std::io::IsTerminal;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// How long a render runs before the bar appears.
pub const SHOW_AFTER: Duration = Duration::from_secs(1);

/// Runs `f` with a tile counter; if `show` and stderr is a terminal and `f`
/// is still running after [`SHOW_AFTER`], draws a bar of `total` tiles.
pub fn with_progress<T>(total: usize, show: bool, f: impl FnOnce(&AtomicUsize) -> T) -> T {
    let counter = AtomicUsize::new(0);
    if !show || !std::io::stderr().is_terminal() {
        return f(&counter);
    }
    let done = AtomicBool::new(false);
    std::thread::scope(|s| {
        s.spawn(|| {
            let start = Instant::now();
            while start.elapsed() < SHOW_AFTER {
                if done.load(Ordering::Relaxed) {
                    return;
                }
                std::thread::sleep(Duration::from_millis(20));
            }
            let bar =
                ProgressBar::with_draw_target(Some(total as u64), ProgressDrawTarget::stderr());
            if let Ok(style) =
                ProgressStyle::with_template("{elapsed:>4} [{bar:40}] {pos}/{len} tiles {msg}")
            {
                bar.set_style(style.progress_chars("=> "));
            }
            while !done.load(Ordering::Relaxed) {
                let n = counter.load(Ordering::Relaxed);
                bar.set_position(n as u64);
                if n >= total {
                    bar.set_message("resolving");
                }
                std::thread::sleep(Duration::from_millis(100));
            }
            bar.finish_and_clear();
        });
        let r = f(&counter);
        done.store(true, Ordering::Relaxed);
        r
    })
}
