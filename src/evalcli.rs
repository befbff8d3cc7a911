//! Command-line front ends of the evaluation tools (`texrast reference`, the
//! metrics of `texrast compare`, the `texrast bench --out` sweep), kept out of
//! `main.rs` so the binary only wires them in.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};

use crate::output::write_png;
use crate::reference::{render_reference, PixelFilter, Reference, ReferenceOptions, DEFAULT_SPP};

/// Loads a built-in scene or an OBJ file.
///
/// # Errors
/// Unknown scene, unreadable OBJ.
pub fn load_scene(name: &str, width: u32, height: u32) -> Result<scenes::Scene> {
    let p = Path::new(name);
    if p.extension().is_some_and(|e| e.eq_ignore_ascii_case("obj")) {
        Ok(scenes::obj_scene(p, width, height)?)
    } else {
        Ok(scenes::builtin(name, width, height)?)
    }
}

/// `texrast reference` options.
#[derive(Args, Debug, Clone)]
pub struct ReferenceArgs {
    /// Built-in scene name or a path to an .obj mesh.
    #[arg(long, default_value = "plane")]
    pub scene: String,
    /// Image width in pixels.
    #[arg(long, default_value_t = 1920, value_parser = clap::value_parser!(u32).range(1..=16384))]
    pub width: u32,
    /// Image height in pixels.
    #[arg(long, default_value_t = 1080, value_parser = clap::value_parser!(u32).range(1..=16384))]
    pub height: u32,
    /// Pixel filter: box (the pixel square) or gaussian (σ 0.5 px, truncated at 1.5 px).
    #[arg(long, value_enum, default_value_t = PixelFilter::Box)]
    pub pixel_filter: PixelFilter,
    /// Minimum strata per pixel and estimate (more are added where the footprint
    /// spans many texture cells).
    #[arg(long, default_value_t = DEFAULT_SPP)]
    pub spp: u32,
    /// Threads (default: all cores).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub threads: Option<u32>,
    /// Output PNG (8-bit); the float image goes next to it with extension .pfm.
    #[arg(long, default_value = "reference.png")]
    pub out: PathBuf,
    /// Hide the progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Also write the two independent estimates (`.a.pfm`, `.b.pfm` next to --out).
    #[arg(long)]
    pub halves: bool,
}

/// A rayon pool of `threads` (default: all cores).
///
/// # Errors
/// When the threads cannot start.
pub fn pool(threads: Option<u32>) -> Result<rayon::ThreadPool> {
    let n = threads.map_or_else(
        || std::thread::available_parallelism().map_or(1, usize::from),
        |t| t as usize,
    );
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build()
        .context("cannot start the worker threads")
}

/// A progress bar over `len` steps (hidden when `quiet` or not a terminal).
#[must_use]
pub fn progress_bar(len: u64, what: &str, quiet: bool) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let pb = ProgressBar::new(len);
    if let Ok(style) = ProgressStyle::with_template(
        "{msg:>12} [{elapsed_precise}] {wide_bar} {pos}/{len} (eta {eta})",
    ) {
        pb.set_style(style);
    }
    pb.set_message(what.to_owned());
    pb
}

/// The float image path next to a PNG path.
#[must_use]
pub fn pfm_path(png: &Path) -> PathBuf {
    png.with_extension("pfm")
}

/// Renders a reference with a progress bar.
///
/// # Errors
/// Scene or option errors.
pub fn reference_image(
    scene: &scenes::Scene,
    opts: &ReferenceOptions,
    threads: Option<u32>,
    quiet: bool,
) -> Result<Reference> {
    let pool = pool(threads)?;
    let pb = progress_bar(0, "reference", quiet);
    let r = pool.install(|| {
        render_reference(scene, opts, &|done, total| {
            pb.set_length(total);
            pb.set_position(done);
        })
    })?;
    pb.finish_and_clear();
    Ok(r)
}

/// `texrast reference`.
///
/// # Errors
/// Scene, option or output errors.
pub fn run_reference(a: &ReferenceArgs) -> Result<()> {
    let scene = load_scene(&a.scene, a.width, a.height)?;
    let opts = ReferenceOptions {
        filter: a.pixel_filter,
        spp: a.spp,
        ..ReferenceOptions::default()
    };
    let r = reference_image(&scene, &opts, a.threads, a.quiet)?;
    let pfm = pfm_path(&a.out);
    crate::pfm::write(&pfm, r.width, r.height, &r.pixels)?;
    write_png(&a.out, r.width, r.height, &r.to_rgba8())?;
    if a.halves {
        for (h, ext) in r.halves.iter().zip(["a.pfm", "b.pfm"]) {
            crate::pfm::write(&a.out.with_extension(ext), r.width, r.height, h)?;
        }
    }
    let c = r.convergence;
    println!(
        "texrast reference: {} {}x{} {} filter: {:.1} s; convergence (two estimates, 8-bit levels): \
         max {:.3}, 99.9th pct {:.3}, 99th pct {:.3}, mean {:.4}, {:.4} % over 0.5; strata exact {} / sampled {} -> {} + {}",
        scene.name,
        r.width,
        r.height,
        a.pixel_filter.name(),
        r.time.as_secs_f64(),
        c.max,
        c.p999,
        c.p99,
        c.mean,
        100.0 * c.over_half,
        r.strata_exact,
        r.strata_sampled,
        a.out.display(),
        pfm.display()
    );
    Ok(())
}

/// Metric options of `texrast compare`.
#[derive(Args, Debug, Clone, Default)]
pub struct MetricsArgs {
    /// Measure only this pixel rectangle: x0,y0,x1,y1 (x1, y1 exclusive).
    #[arg(long)]
    pub region: Option<crate::metrics::Region>,
    /// Write an error heatmap (mean |difference| over R, G, B per pixel) here.
    #[arg(long)]
    pub heatmap: Option<PathBuf>,
    /// Print everything as one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Loads a PNG (any format the image crate reads) or a PFM as RGB levels; the
/// RGBA8 bytes too when the file is 8-bit.
///
/// # Errors
/// Unreadable or malformed files.
pub fn load_image(p: &Path) -> Result<(crate::metrics::Image, Option<Vec<u8>>)> {
    if p.extension().is_some_and(|e| e.eq_ignore_ascii_case("pfm")) {
        let (w, h, px) = crate::pfm::read(p).map_err(anyhow::Error::msg)?;
        return Ok((crate::metrics::Image::from_unit_floats(w, h, &px), None));
    }
    let img = image::open(p)
        .with_context(|| format!("cannot read {}", p.display()))?
        .to_rgba8();
    let (w, h) = img.dimensions();
    let bytes = img.into_raw();
    Ok((crate::metrics::Image::from_rgba8(w, h, &bytes), Some(bytes)))
}

/// The metrics part of `texrast compare A B` (A is taken as the reference).
///
/// # Errors
/// Unreadable images, mismatched sizes, a bad region, unwritable heatmap.
pub fn run_metrics(a: &Path, b: &Path, m: &MetricsArgs) -> Result<()> {
    use crate::metrics::{error_map, metrics, Region};
    let ((ia, ba), (ib, bb)) = (load_image(a)?, load_image(b)?);
    let region = m.region.unwrap_or(Region::full(ia.width, ia.height));
    let r = metrics(&ia, &ib, region)?;
    if let Some(path) = &m.heatmap {
        let values = error_map(&ia, &ib, region)?;
        let img = crate::heatmap::heatmap(
            &values,
            ia.width,
            ia.height,
            crate::heatmap::Scale::Linear,
            "mean |error|, 8-bit levels",
        )
        .context("cannot draw the heatmap")?;
        write_png(path, img.width(), img.height(), img.as_raw())?;
    }
    if m.json {
        let exact = match (ba, bb) {
            (Some(x), Some(y)) => crate::compare::compare_rgba8(&x, &y, ia.width),
            _ => None,
        };
        let out = serde_json::json!({ "a": a, "b": b, "metrics": r, "exact": exact });
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        println!(
            "region {},{},{},{}: RMSE {:.4}, PSNR {:.2} dB, mean |err| {:.4}, p99 |err| {:.3}, max |err| {:.3} (levels), SSIM {:.5}, FLIP {:.5}",
            region.x0, region.y0, region.x1, region.y1, r.rmse, r.psnr, r.mean_abs, r.p99_abs, r.max_abs, r.ssim, r.flip
        );
    }
    Ok(())
}

/// Sweep options of `texrast bench` (the sweep runs when `--out` is given).
#[derive(Args, Debug, Clone, Default)]
pub struct SweepArgs {
    /// Sweep mode: render this scene with every configuration and write
    /// results.csv, results.json and time_vs_error.png into --out.
    #[arg(long)]
    pub scene: Option<String>,
    /// Output folder of the sweep (created if missing).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Small and fast: 480x270, fewer configurations and repeats, a coarser
    /// reference (for tests and smoke runs).
    #[arg(long)]
    pub quick: bool,
    /// External points for the chart: CSV with label,time_ms and metric columns.
    #[arg(long)]
    pub peers: Option<PathBuf>,
    /// Use this float reference (.pfm, same size) instead of rendering one.
    #[arg(long)]
    pub reference: Option<PathBuf>,
    /// Pixel filter of the reference the sweep renders.
    #[arg(long, value_enum, default_value_t = PixelFilter::Box)]
    pub pixel_filter: PixelFilter,
    /// Metric on the chart's y axis: psnr, rmse, mean_abs, p99_abs, ssim or flip.
    #[arg(long, default_value = "psnr")]
    pub metric: String,
    /// Score only this rectangle: x0,y0,x1,y1 (x1, y1 exclusive).
    #[arg(long)]
    pub region: Option<crate::metrics::Region>,
    /// Timed renders per configuration in the sweep (median reported).
    #[arg(long, default_value_t = 9, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub repeats: u32,
}

/// Sizes, threads and base options the sweep takes from `texrast bench`.
#[derive(Clone, Copy, Debug)]
pub struct SweepBase {
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Threads.
    pub threads: u32,
    /// Warm-up renders per configuration.
    pub warmup: u32,
    /// Renderer options (texture-unit flags of the command line).
    pub opts: crate::render::RenderOptions,
}

/// `texrast bench --scene S --out DIR`.
///
/// # Errors
/// Bad options, scene, render, metric or output errors.
pub fn run_sweep(a: &SweepArgs, base: &SweepBase) -> Result<()> {
    use crate::sweep::{configs, metric_value, parse_peers, run_config, to_csv, SweepOptions};
    let Some(dir) = &a.out else {
        anyhow::bail!("the sweep needs --out DIR");
    };
    let name = a.scene.as_deref().unwrap_or("plane");
    let higher = match a.metric.as_str() {
        "psnr" | "ssim" => true,
        "rmse" | "mean_abs" | "p99_abs" | "max_abs" | "flip" => false,
        m => anyhow::bail!(
            "unknown --metric {m:?} (psnr, rmse, mean_abs, p99_abs, max_abs, ssim, flip)"
        ),
    };
    let peers = match &a.peers {
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .with_context(|| format!("cannot read {}", p.display()))?;
            parse_peers(&text).map_err(anyhow::Error::msg)?
        }
        None => Vec::new(),
    };
    let (w, h) = if a.quick {
        (480, 270)
    } else {
        (base.width, base.height)
    };
    let scene = load_scene(name, w, h)?;
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let quiet = false;
    // The reference.
    let (reference, ref_note) = if let Some(p) = &a.reference {
        let (rw, rh, px) = crate::pfm::read(p).map_err(anyhow::Error::msg)?;
        if (rw, rh) != (w, h) {
            anyhow::bail!(
                "reference {} is {rw}x{rh}, the sweep renders {w}x{h}",
                p.display()
            );
        }
        (
            crate::metrics::Image::from_unit_floats(rw, rh, &px),
            format!("{}", p.display()),
        )
    } else {
        let opts = ReferenceOptions {
            filter: a.pixel_filter,
            spp: if a.quick { 16 } else { DEFAULT_SPP },
            ..ReferenceOptions::default()
        };
        let r = reference_image(&scene, &opts, Some(base.threads), quiet)?;
        crate::pfm::write(&dir.join("reference.pfm"), r.width, r.height, &r.pixels)?;
        write_png(&dir.join("reference.png"), r.width, r.height, &r.to_rgba8())?;
        eprintln!(
            "reference: {:.1} s, convergence 99.9th pct {:.3} levels (max {:.3})",
            r.time.as_secs_f64(),
            r.convergence.p999,
            r.convergence.max
        );
        (
            crate::metrics::Image::from_unit_floats(r.width, r.height, &r.pixels),
            format!(
                "rendered ({} filter, spp {})",
                a.pixel_filter.name(),
                opts.spp
            ),
        )
    };
    let list = configs(a.quick);
    let so = SweepOptions {
        warmup: if a.quick { 1 } else { base.warmup as usize },
        repeats: if a.quick { 3 } else { a.repeats as usize },
        region: a.region,
        base: base.opts,
    };
    let pool = pool(Some(base.threads))?;
    let pb = progress_bar(list.len() as u64, "sweep", quiet);
    let mut rows = Vec::with_capacity(list.len());
    for c in &list {
        pb.set_message(c.label.clone());
        rows.push(pool.install(|| run_config(&scene, &reference, c, &so))?);
        pb.inc(1);
    }
    pb.finish_and_clear();
    // Outputs.
    crate::output::write_atomic(&dir.join("results.csv"), to_csv(&rows).as_bytes())?;
    let json = serde_json::json!({
        "scene": scene.name,
        "width": w,
        "height": h,
        "threads": base.threads,
        "warmup": so.warmup,
        "repeats": so.repeats,
        "reference": ref_note,
        "region": a.region,
        "rows": rows,
        "peers": peers,
    });
    crate::output::write_atomic(
        &dir.join("results.json"),
        &serde_json::to_vec_pretty(&json)?,
    )?;
    let mut points: Vec<crate::plot::Point> = rows
        .iter()
        .filter_map(|r| {
            Some(crate::plot::Point {
                label: r.config.label.clone(),
                time_ms: r.median_ms,
                value: metric_value(&r.metrics, &a.metric)?,
                group: r.config.group.to_owned(),
                peer: false,
            })
        })
        .collect();
    for p in &peers {
        if let Some(v) = p.values.iter().find(|(n, _)| *n == a.metric) {
            points.push(crate::plot::Point {
                label: p.label.clone(),
                time_ms: p.time_ms,
                value: v.1,
                group: "peer".into(),
                peer: true,
            });
        }
    }
    let region = a.region.map_or_else(
        || "whole frame".to_owned(),
        |r| format!("region {},{},{},{}", r.x0, r.y0, r.x1, r.y1),
    );
    let spec = crate::plot::PlotSpec {
        title: format!(
            "texrast {} {w}x{h}, {} threads: time vs {} ({region})",
            scene.name, base.threads, a.metric
        ),
        y_label: format!("{} vs reference ({})", a.metric, a.pixel_filter.name()),
        higher_is_better: higher,
    };
    let img = crate::plot::plot(&points, &spec).context("cannot draw the chart")?;
    write_png(
        &dir.join("time_vs_error.png"),
        img.width(),
        img.height(),
        img.as_raw(),
    )?;
    println!("| config | median ms | fetches/px | misses/px | TU cycles/px | RMSE | PSNR dB | SSIM | FLIP |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for r in &rows {
        let m = &r.metrics;
        println!(
            "| {} | {:.2} | {:.2} | {:.3} | {:.2} | {:.3} | {:.2} | {:.4} | {:.4} |",
            r.config.label,
            r.median_ms,
            r.fetches_per_pixel,
            r.misses_per_pixel,
            r.tu_cycles_per_pixel,
            m.rmse,
            m.psnr,
            m.ssim,
            m.flip
        );
    }
    println!("-> {}", dir.display());
    Ok(())
}
