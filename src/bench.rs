//! `texrast bench`: times full renders of the built-in scenes, median of repeats.
//!
//! The machine is shared and noisy: compare ratios measured in one sitting (see
//! `scripts/peer-bench.sh`, which runs Mesa llvmpipe's harness right before this).

use std::time::Duration;

use serde::Serialize;

use crate::render::{render_scene, render_scene_into, FilterChoice, RenderOptions};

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
    // Each frame renders into the previous frame's image, as a renderer presenting
    // frame after frame does (and as the llvmpipe peer's harness does): the frames
    // allocate and clear no image.
    let mut image = None;
    let mut frame = || -> Result<_, crate::render::RenderError> {
        let r = match image.take() {
            Some(t) => render_scene_into(scene, opts, t)?,
            None => render_scene(scene, opts)?,
        };
        let out = (r.frame.pixels_covered, r.time);
        image = Some(r.image);
        Ok(out)
    };
    let mut covered = 0;
    for _ in 0..warmup {
        covered = frame()?.0;
    }
    let mut times = Vec::with_capacity(frames.max(1));
    for _ in 0..frames.max(1) {
        let (c, t) = frame()?;
        covered = c;
        times.push(t);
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
///
/// What the resolve costs is measured two ways (the README's "Anti-aliasing
/// performance" section quotes both):
///
/// * **Share of the work** (`resolve_pct`). SSAA renders and resolves fused, band by
///   band, so the resolve has no wall-clock interval of its own: every task times
///   itself and the frame's busy time is the serial set-up plus the time inside all
///   tile and resolve tasks, summed over threads; `resolve_pct` is the median over the
///   frames of `resolve / busy`. Idle time (a thread waiting at the end of a band) is
///   in neither. MSAA resolves after rendering: there it is the resolve's wall time
///   over the frame's, as before.
/// * **A/B** (`ab_pct`). Each timed frame is followed by the same frame with the
///   resolve left out ([`crate::render::render_scene_without_resolve`]: same bands,
///   same ring); `ab_pct = (frame − render-only) / frame` of the medians, which also
///   counts what the resolve costs the rendering (cache, bandwidth, idle at the
///   bands' ends). Noisy: the difference of two noisy medians.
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
    /// Median whole-frame wall time (samples + resolve), milliseconds.
    pub median_ms: f64,
    /// Median resolve time, milliseconds: fused SSAA, the time inside resolve tasks
    /// summed over threads; MSAA, the resolve's wall time.
    pub resolve_median_ms: f64,
    /// Median busy time of the frame, summed over threads (fused SSAA; MSAA: the
    /// frame's wall time), milliseconds.
    pub busy_median_ms: f64,
    /// The resolve's share of the frame's work, percent (see the type's doc).
    pub resolve_pct: f64,
    /// Median wall time of the same frame without the resolve, milliseconds.
    pub render_only_ms: f64,
    /// `(median_ms − render_only_ms) / median_ms`, percent.
    pub ab_pct: f64,
    /// Whether the frame ran fused.
    pub fused: bool,
    /// Timed frames (each with and without the resolve).
    pub frames: usize,
    /// Texture lookups of one frame (K² per covered pixel for SSAA K).
    pub lookups: u64,
}

/// Renders `scene` with anti-aliasing `aa`, interleaving each timed frame with the
/// same frame without the resolve, (and texture counters on for one extra frame, to
/// report lookups) and reports the medians of [`AaBenchRow`].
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
        crate::render::render_scene_without_resolve(scene, &opts)?;
    }
    let (mut times, mut resolves, mut busy, mut bare) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut shares = Vec::new();
    let mut fused = false;
    for _ in 0..frames.max(1) {
        let r = render_scene(scene, &opts)?;
        fused = r.fused;
        let b = if r.fused {
            r.render_time + r.resolve_time
        } else {
            r.time
        };
        times.push(r.time);
        resolves.push(r.resolve_time);
        busy.push(b);
        shares.push(r.resolve_time.as_secs_f64() / b.as_secs_f64().max(1e-12));
        bare.push(crate::render::render_scene_without_resolve(scene, &opts)?.time);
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
    let render_only_ms = median_ms(&mut bare);
    shares.sort_by(f64::total_cmp);
    let n = shares.len();
    let share = if n % 2 == 1 {
        shares[n / 2]
    } else {
        (shares[n / 2 - 1] + shares[n / 2]) / 2.0
    };
    Ok(AaBenchRow {
        scene: scene.name.clone(),
        filter,
        aa: crate::aa_args::AaArgs::label(&aa),
        threads,
        median_ms: frame_ms,
        resolve_median_ms: median_ms(&mut resolves),
        busy_median_ms: median_ms(&mut busy),
        resolve_pct: 100.0 * share,
        render_only_ms,
        ab_pct: 100.0 * (frame_ms - render_only_ms) / frame_ms,
        fused,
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
