//! `texrast bench`: times full renders of the built-in scenes, median of repeats.
//!
//! The machine is shared and noisy: compare ratios measured in one sitting (see
//! `scripts/peer-bench.sh`, which runs Mesa llvmpipe's harness right before this).

use std::time::Duration;

use serde::Serialize;

use crate::render::{render_scene, FilterChoice, RenderOptions};

/// One timed configuration.
#[derive(Clone, Debug, Serialize)]
pub struct BenchRow {
    /// Scene name.
    pub scene: String,
    /// Filter.
    pub filter: FilterChoice,
    /// Render threads.
    pub threads: usize,
    /// Median frame time in milliseconds.
    pub median_ms: f64,
    /// Fastest frame.
    pub min_ms: f64,
    /// Slowest frame.
    pub max_ms: f64,
    /// Timed frames.
    pub frames: usize,
    /// Covered pixels (a check that the scene is the expected one).
    pub pixels_covered: u64,
}

/// Median of a non-empty list of durations, in milliseconds.
#[must_use]
pub fn median_ms(times: &mut [Duration]) -> f64 {
    times.sort();
    let n = times.len();
    let mid = if n % 2 == 1 {
        times[n / 2]
    } else {
        (times[n / 2 - 1] + times[n / 2]) / 2
    };
    mid.as_secs_f64() * 1e3
}

/// Renders `scene` `warmup + frames` times with `opts` on the current rayon pool
/// and reports the median of the timed frames.
///
/// # Errors
/// When the scene cannot be rendered.
pub fn bench_one(
    scene: &scenes::Scene,
    opts: &RenderOptions,
    threads: usize,
    warmup: usize,
    frames: usize,
) -> Result<BenchRow, crate::render::RenderError> {
    let filter = opts.filter;
    let mut covered = 0;
    for _ in 0..warmup {
        covered = render_scene(scene, opts)?.frame.pixels_covered;
    }
    let mut times = Vec::with_capacity(frames.max(1));
    for _ in 0..frames.max(1) {
        let r = render_scene(scene, opts)?;
        covered = r.frame.pixels_covered;
        times.push(r.time);
    }
    let min_ms = times.iter().min().map_or(0.0, |d| d.as_secs_f64() * 1e3);
    let max_ms = times.iter().max().map_or(0.0, |d| d.as_secs_f64() * 1e3);
    Ok(BenchRow {
        scene: scene.name.clone(),
        filter,
        threads,
        median_ms: median_ms(&mut times),
        min_ms,
        max_ms,
        frames: times.len(),
        pixels_covered: covered,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_of_odd_and_even_lists() {
        let ms = Duration::from_millis;
        assert_eq!(median_ms(&mut [ms(5), ms(1), ms(3)]), 3.0);
        assert_eq!(median_ms(&mut [ms(4), ms(1), ms(3), ms(2)]), 2.5);
    }
}
