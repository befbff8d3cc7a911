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

/// One timed anti-aliasing configuration.
#[derive(Clone, Debug, Serialize)]
pub struct AaBenchRow {
    /// Scene name.
    pub scene: String,
    /// Texture filter.
    pub filter: FilterChoice,
    /// Mode, pattern and resolve filter, e.g. `ssaa4/grid/mitchell`.
    pub aa: String,
    /// Render threads.
    pub threads: usize,
    /// Median whole-frame time (samples + resolve), milliseconds.
    pub median_ms: f64,
    /// Median resolve time, milliseconds.
    pub resolve_median_ms: f64,
    /// `resolve_median_ms / median_ms`, percent.
    pub resolve_pct: f64,
    /// Timed frames.
    pub frames: usize,
    /// Texture lookups of one frame (K² per covered pixel for SSAA K).
    pub lookups: u64,
}

/// Renders `scene` with anti-aliasing `aa` (and texture counters on for one
/// extra frame, to report lookups) and reports median frame and resolve times.
///
/// # Errors
/// When the scene cannot be rendered with these settings.
pub fn bench_aa(
    scene: &scenes::Scene,
    filter: FilterChoice,
    aa: rasterizer::aa::AaSettings,
    threads: usize,
    warmup: usize,
    frames: usize,
) -> Result<AaBenchRow, crate::render::RenderError> {
    let opts = RenderOptions {
        filter,
        aa,
        ..RenderOptions::default()
    };
    for _ in 0..warmup {
        render_scene(scene, &opts)?;
    }
    let (mut times, mut resolves) = (Vec::new(), Vec::new());
    for _ in 0..frames.max(1) {
        let r = render_scene(scene, &opts)?;
        times.push(r.time);
        resolves.push(r.resolve_time);
    }
    let lookups = render_scene(
        scene,
        &RenderOptions {
            counters: true,
            ..opts
        },
    )?
    .texture
    .lookups;
    let frame_ms = median_ms(&mut times);
    let resolve_median_ms = median_ms(&mut resolves);
    Ok(AaBenchRow {
        scene: scene.name.clone(),
        filter,
        aa: crate::aa_args::AaArgs::label(&aa),
        threads,
        median_ms: frame_ms,
        resolve_median_ms,
        resolve_pct: 100.0 * resolve_median_ms / frame_ms,
        frames: times.len(),
        lookups,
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
