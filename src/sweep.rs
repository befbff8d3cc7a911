//! `texrast bench --scene S --out DIR`: every filter and setting of the
//! renderer on one scene, timed and scored against the reference.
//!
//! For each [`Config`]: warm-up renders, then the median time of `repeats`
//! timed renders (counters compiled out, as `texrast bench` times them); one
//! more render with the texture counters and the cache model (default 16 KiB /
//! 64 B / 4 ways, blocked layout) gives fetches, misses, bytes and modelled TU
//! cycles per covered pixel; its image (identical to the timed ones: counting
//! does not change results) is scored with every [`crate::metrics`] metric.
//! Results go to `results.csv`, `results.json` and the plot
//! `time_vs_error.png` ([`crate::plot`]).
//!
//! The configuration list is data ([`configs`]): a new setting (supersampling,
//! MSAA, resolve filters) is a new [`Variant`] plus its lines in
//! [`Config::apply`] and [`configs`].

use std::time::Duration;

use serde::Serialize;
use texunit::cache::CacheConfig;
use texunit::LodFormula;

use crate::bench::median_ms;
use crate::metrics::{metrics, Image, Metrics, Region};
use crate::render::{render_scene, FilterChoice, RenderError, RenderOptions};

/// Settings beyond the texture filter: anti-aliasing.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Variant {
    /// One sample per pixel.
    Plain,
    /// K×K supersampling on a grid jittered by `jitter` (1 = stratified), resolved
    /// with `resolve` (`box` or `mitchell`: B = C = 1/3).
    Ssaa {
        /// Samples per axis.
        k: u32,
        /// Jitter in [0, 1].
        jitter: f32,
        /// Resolve filter name.
        resolve: &'static str,
    },
    /// N-sample MSAA at the standard positions, resolved with `resolve`.
    Msaa {
        /// Samples per pixel.
        n: u32,
        /// Resolve filter name.
        resolve: &'static str,
    },
}

/// The resolve kernel of a sweep resolve name.
fn resolve_kernel(name: &str) -> texunit::Kernel1d {
    match name {
        "mitchell" => texunit::Kernel1d::mitchell_default(),
        _ => texunit::Kernel1d::Box { radius: 0.5 },
    }
}

/// One point of the sweep.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Config {
    /// Short label for the plot and tables (e.g. `aniso-8`, `trilinear/exact`).
    pub label: String,
    /// Family, for colours in the plot.
    pub group: &'static str,
    /// Texture filter.
    pub filter: FilterChoice,
    /// Anisotropy limit.
    pub max_aniso: f32,
    /// LOD formula.
    #[serde(serialize_with = "lod_name")]
    pub lod: LodFormula,
    /// Other settings.
    pub variant: Variant,
}

fn lod_name<S: serde::Serializer>(l: &LodFormula, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(lod_str(*l))
}

/// CLI name of a LOD formula.
#[must_use]
pub fn lod_str(l: LodFormula) -> &'static str {
    match l {
        LodFormula::Exact => "exact",
        LodFormula::Length => "length",
        LodFormula::MaxAbs => "max-abs",
    }
}

impl Config {
    fn new(filter: FilterChoice, max_aniso: f32, lod: LodFormula) -> Self {
        let (label, group) = match filter {
            FilterChoice::Nearest => ("nearest".to_owned(), "nearest"),
            FilterChoice::Bilinear => ("bilinear".to_owned(), "bilinear"),
            FilterChoice::Trilinear => ("trilinear".to_owned(), "trilinear"),
            FilterChoice::Aniso => (format!("aniso-{max_aniso}"), "aniso"),
            FilterChoice::Feline => (format!("feline-{max_aniso}"), "feline"),
            FilterChoice::Ewa => (format!("ewa-{max_aniso}"), "ewa"),
        };
        let uses_lod = !matches!(filter, FilterChoice::Nearest | FilterChoice::Bilinear);
        let label = if uses_lod && lod != LodFormula::Length {
            format!("{label}/{}", lod_str(lod))
        } else {
            label
        };
        Self {
            label,
            group,
            filter,
            max_aniso,
            lod,
            variant: Variant::Plain,
        }
    }

    /// This configuration with anti-aliasing `variant` (label and group follow).
    fn with_variant(mut self, variant: Variant) -> Self {
        match variant {
            Variant::Plain => {}
            Variant::Ssaa { k, jitter, resolve } => {
                self.label = format!("{}+ssaa{k}j{jitter}/{resolve}", self.label);
                self.group = "ssaa";
            }
            Variant::Msaa { n, resolve } => {
                self.label = format!("{}+msaa{n}/{resolve}", self.label);
                self.group = "msaa";
            }
        }
        self.variant = variant;
        self
    }

    /// The render options of this configuration.
    #[must_use]
    pub fn apply(&self, base: &RenderOptions) -> RenderOptions {
        let o = RenderOptions {
            filter: self.filter,
            max_aniso: self.max_aniso,
            lod: self.lod,
            ..*base
        };
        use rasterizer::aa::{AaMode, AaSettings};
        use rasterizer::positions::SamplePattern;
        let aa = |mode, pattern, resolve: &str| AaSettings {
            mode,
            pattern,
            seed: 1,
            kernel: resolve_kernel(resolve),
            ..AaSettings::default()
        };
        match self.variant {
            Variant::Plain => o,
            Variant::Ssaa { k, jitter, resolve } => RenderOptions {
                aa: aa(AaMode::Ssaa { k }, SamplePattern::Grid { jitter }, resolve),
                ..o
            },
            Variant::Msaa { n, resolve } => RenderOptions {
                aa: aa(
                    AaMode::Msaa { n },
                    SamplePattern::Grid { jitter: 0.0 },
                    resolve,
                ),
                ..o
            },
        }
    }
}

/// The configurations of the sweep: every filter (aniso and Feline at 2, 4,
/// 8, 16; EWA at 16) with the default LOD formula (`length`), and the other
/// two formulas for the filters that use a LOD. `quick` keeps 4 and 16 only.
#[must_use]
pub fn configs(quick: bool) -> Vec<Config> {
    use FilterChoice as F;
    let len = LodFormula::Length;
    let levels: &[f32] = if quick {
        &[4.0, 16.0]
    } else {
        &[2.0, 4.0, 8.0, 16.0]
    };
    let mut v = vec![
        Config::new(F::Nearest, 1.0, len),
        Config::new(F::Bilinear, 1.0, len),
        Config::new(F::Trilinear, 1.0, len),
    ];
    for &a in levels {
        v.push(Config::new(F::Aniso, a, len));
    }
    for &a in levels {
        v.push(Config::new(F::Feline, a, len));
    }
    v.push(Config::new(F::Ewa, 16.0, len));
    // Anti-aliasing on top of trilinear: SSAA 2 and 4, stratified (jitter 1), box and
    // Mitchell resolves, and MSAA 4 (full sweep only: SSAA 4 is 16 samples a pixel).
    let ssaa: &[u32] = if quick { &[2] } else { &[2, 4] };
    for &k in ssaa {
        for resolve in ["box", "mitchell"] {
            v.push(
                Config::new(F::Trilinear, 1.0, len).with_variant(Variant::Ssaa {
                    k,
                    jitter: 1.0,
                    resolve,
                }),
            );
        }
    }
    if !quick {
        v.push(
            Config::new(F::Trilinear, 1.0, len).with_variant(Variant::Msaa {
                n: 4,
                resolve: "box",
            }),
        );
    }
    for lod in [LodFormula::Exact, LodFormula::MaxAbs] {
        for (f, a) in [(F::Trilinear, 1.0), (F::Aniso, 16.0), (F::Feline, 16.0)] {
            v.push(Config::new(f, a, lod));
        }
        if !quick {
            v.push(Config::new(F::Ewa, 16.0, lod));
        }
    }
    v
}

/// How a configuration did.
#[derive(Clone, Debug, Serialize)]
pub struct SweepRow {
    /// The configuration.
    #[serde(flatten)]
    pub config: Config,
    /// Median render time, ms.
    pub median_ms: f64,
    /// Fastest timed render, ms.
    pub min_ms: f64,
    /// Timed renders.
    pub repeats: usize,
    /// Covered pixels.
    pub pixels_covered: u64,
    /// Texel fetches per covered pixel.
    pub fetches_per_pixel: f64,
    /// Cache-model misses per covered pixel.
    pub misses_per_pixel: f64,
    /// Bytes from memory per covered pixel (misses × line size).
    pub bytes_per_pixel: f64,
    /// Modelled texture-unit cycles per covered pixel.
    pub tu_cycles_per_pixel: f64,
    /// Error against the reference.
    pub metrics: Metrics,
}

/// Sweep settings.
#[derive(Clone, Debug)]
pub struct SweepOptions {
    /// Untimed renders before timing.
    pub warmup: usize,
    /// Timed renders (median taken).
    pub repeats: usize,
    /// Region scored.
    pub region: Option<Region>,
    /// Base render options (threads come from the current pool).
    pub base: RenderOptions,
}

fn per_px(x: u64, px: u64) -> f64 {
    if px == 0 {
        0.0
    } else {
        x as f64 / px as f64
    }
}

/// Runs one configuration on the current rayon pool.
///
/// # Errors
/// Render or metric errors.
pub fn run_config(
    scene: &scenes::Scene,
    reference: &Image,
    config: &Config,
    o: &SweepOptions,
) -> Result<SweepRow, SweepError> {
    let opts = config.apply(&o.base);
    for _ in 0..o.warmup {
        render_scene(scene, &opts)?;
    }
    let mut times: Vec<Duration> = Vec::with_capacity(o.repeats.max(1));
    for _ in 0..o.repeats.max(1) {
        times.push(render_scene(scene, &opts)?.time);
    }
    let min_ms = times.iter().min().map_or(0.0, |d| d.as_secs_f64() * 1e3);
    let counted = RenderOptions {
        counters: true,
        cache: Some(CacheConfig::default()),
        ..opts
    };
    let r = render_scene(scene, &counted)?;
    let px = r.frame.pixels_covered;
    let img = Image::from_rgba8(r.image.width(), r.image.height(), &r.image.as_bytes());
    let region = o.region.unwrap_or(Region::full(img.width, img.height));
    let m = metrics(reference, &img, region)?;
    Ok(SweepRow {
        config: config.clone(),
        median_ms: median_ms(&mut times),
        min_ms,
        repeats: times.len(),
        pixels_covered: px,
        fetches_per_pixel: per_px(r.texture.texel_fetches, px),
        misses_per_pixel: per_px(r.cache.map_or(0, |c| c.misses), px),
        bytes_per_pixel: per_px(r.cache.map_or(0, |c| c.bytes_from_memory), px),
        tu_cycles_per_pixel: per_px(r.texture.taps, px),
        metrics: m,
    })
}

/// Why the sweep failed.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// A render failed.
    #[error(transparent)]
    Render(#[from] RenderError),
    /// Scoring failed (size mismatch with the reference, bad region).
    #[error(transparent)]
    Metrics(#[from] crate::metrics::MetricsError),
}

/// The CSV of the rows (header first).
#[must_use]
pub fn to_csv(rows: &[SweepRow]) -> String {
    let mut s = String::from(
        "label,group,filter,max_aniso,lod,variant,median_ms,min_ms,repeats,pixels_covered,\
         fetches_per_pixel,misses_per_pixel,bytes_per_pixel,tu_cycles_per_pixel,\
         rmse,psnr,mean_abs,p99_abs,max_abs,ssim,flip\n",
    );
    for r in rows {
        let m = &r.metrics;
        s.push_str(&format!(
            "{},{},{},{},{},{},{:.4},{:.4},{},{},{:.4},{:.4},{:.3},{:.4},{:.5},{:.4},{:.5},{:.4},{:.4},{:.6},{:.6}\n",
            r.config.label,
            r.config.group,
            r.config.filter.name(),
            r.config.max_aniso,
            lod_str(r.config.lod),
            "plain",
            r.median_ms,
            r.min_ms,
            r.repeats,
            r.pixels_covered,
            r.fetches_per_pixel,
            r.misses_per_pixel,
            r.bytes_per_pixel,
            r.tu_cycles_per_pixel,
            m.rmse,
            m.psnr,
            m.mean_abs,
            m.p99_abs,
            m.max_abs,
            m.ssim,
            m.flip
        ));
    }
    s
}

/// An external point for the plot (`--peers FILE.csv`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PeerPoint {
    /// Label.
    pub label: String,
    /// Time, ms.
    pub time_ms: f64,
    /// Metric values by name (`psnr`, `rmse`, `ssim`, `flip`, ...).
    pub values: Vec<(String, f64)>,
}

/// Parses a peers CSV: a header with `label`, `time_ms` and metric columns
/// (any of `rmse, psnr, mean_abs, p99_abs, ssim, flip`); `#` lines are comments.
///
/// # Errors
/// A message naming the line.
pub fn parse_peers(text: &str) -> Result<Vec<PeerPoint>, String> {
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let Some((_, header)) = lines.next() else {
        return Ok(Vec::new());
    };
    let cols: Vec<&str> = header.split(',').map(str::trim).collect();
    let find = |n: &str| cols.iter().position(|c| *c == n);
    let (Some(li), Some(ti)) = (find("label"), find("time_ms")) else {
        return Err("peers CSV: the header needs label and time_ms columns".into());
    };
    let mut out = Vec::new();
    for (n, line) in lines {
        let f: Vec<&str> = line.split(',').map(str::trim).collect();
        if f.len() != cols.len() {
            return Err(format!(
                "peers CSV line {}: {} fields, header has {}",
                n + 1,
                f.len(),
                cols.len()
            ));
        }
        let num = |i: usize| {
            f[i].parse::<f64>()
                .ok()
                .filter(|v| !v.is_nan())
                .ok_or_else(|| format!("peers CSV line {}: {:?} is not a number", n + 1, f[i]))
        };
        let time_ms = num(ti)?;
        if time_ms <= 0.0 || !time_ms.is_finite() {
            return Err(format!(
                "peers CSV line {}: time_ms must be positive",
                n + 1
            ));
        }
        let mut values = Vec::new();
        for (i, c) in cols.iter().enumerate() {
            if i != li && i != ti {
                values.push(((*c).to_owned(), num(i)?));
            }
        }
        out.push(PeerPoint {
            label: f[li].to_owned(),
            time_ms,
            values,
        });
    }
    Ok(out)
}

/// A row's value of metric `name`.
#[must_use]
pub fn metric_value(m: &Metrics, name: &str) -> Option<f64> {
    Some(match name {
        "rmse" => m.rmse,
        "psnr" => m.psnr,
        "mean_abs" => m.mean_abs,
        "p99_abs" => m.p99_abs,
        "max_abs" => m.max_abs,
        "ssim" => m.ssim,
        "flip" => m.flip,
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn config_list_covers_every_filter_and_lod() {
        let c = configs(false);
        let labels: Vec<&str> = c.iter().map(|c| c.label.as_str()).collect();
        for l in [
            "nearest",
            "bilinear",
            "trilinear",
            "aniso-2",
            "aniso-16",
            "feline-8",
            "ewa-16",
            "trilinear/exact",
            "feline-16/max-abs",
        ] {
            assert!(labels.contains(&l), "{l} missing from {labels:?}");
        }
        let mut sorted = labels.clone();
        sorted.sort_unstable();
        sorted.dedup();
        assert_eq!(sorted.len(), labels.len(), "duplicate labels");
        assert!(configs(true).len() < c.len());
    }

    #[test]
    fn peers_csv() {
        let p =
            parse_peers("# llvmpipe\nlabel,time_ms,psnr\nllvmpipe nearest,4.34,15.7\n").unwrap();
        assert_eq!(p.len(), 1);
        assert_eq!(p[0].values, vec![("psnr".to_owned(), 15.7)]);
        assert!(parse_peers("label,psnr\nx,1\n").is_err());
        assert!(parse_peers("label,time_ms\nx,abc\n").is_err());
        assert!(parse_peers("label,time_ms\nx,-1\n").is_err());
        assert!(parse_peers("label,time_ms\nx\n").is_err());
    }
}
