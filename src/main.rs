//! The `texrast` command line.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::parser::ValueSource;
use clap::{ArgMatches, Args, CommandFactory, FromArgMatches, Parser, Subcommand, ValueEnum};
use rasterizer::{CullMode, PlaneArithmetic};
use scenes::SizeOverride;
use texrast::aa_args::AaArgs;
use texrast::bench::bench_one;
use texrast::exit::RenderFailure;
use texrast::heatmap::{heatmap, Scale};
use texrast::output::{check_destination, write_atomic, write_png};
use texrast::render::render_scene_with_progress;
use texrast::render::{FilterChoice, RenderOptions};
use texrast::report::Stats;
use texrast::scene_load::{
    apply_scene_aa, apply_scene_sampler, cull_mode, filter_choice, load_scene, scene_filter,
    unapplied_settings,
};
use texrast::shade::HeatKind;
use texunit::cache::{CacheConfig, Layout};
use texunit::{LodFormula, MipFilter, Wrap};

/// texrast: render textured meshes on the CPU through an emulated GPU texture unit.
///
/// Without a subcommand, `texrast` renders (same options as `texrast render`).
/// Exit codes: 0 success, 1 failure while rendering, 2 bad input or usage.
#[derive(Parser, Debug)]
#[command(version, args_conflicts_with_subcommands = true)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    #[command(flatten)]
    render: RenderArgs,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Render a scene to a PNG (the default).
    Render(RenderArgs),
    /// List the built-in scenes.
    Scenes,
    /// Describe a scene: triangles, textures, sizes, mip levels, needed features.
    Info(InfoArgs),
    /// Time renders of built-in scenes (median of repeated frames).
    Bench(BenchArgs),
    /// Render the ground-truth image of a scene (ray-traced, texture integrated
    /// over each pixel), with its measured convergence.
    Reference(texrast::evalcli::ReferenceArgs),
    /// Compare two PNGs of the same size pixel by pixel.
    Compare {
        /// First image.
        a: PathBuf,
        /// Second image.
        b: PathBuf,
        /// Also list up to this many differing pixels.
        #[arg(long, default_value_t = 0)]
        list: usize,
        #[command(flatten)]
        metrics: texrast::evalcli::MetricsArgs,
    },
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum Planes {
    /// The f32 setup and interpolation of a GL CPU rasterizer (Mesa's llvmpipe): texture
    /// coordinates round as there.
    Gl,
    /// The exact plane through the vertices (f64), rounded once per quad corner; the
    /// same for any vertex order.
    Exact,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum Cull {
    /// Discard faces clockwise on screen.
    Back,
    /// Discard faces counter-clockwise on screen.
    Front,
    /// Draw both faces.
    None,
}

#[derive(Args, Debug)]
struct InfoArgs {
    /// Built-in scene name, a TOML scene file (.toml) or an OBJ mesh (.obj).
    scene: String,
    /// Image width in pixels [default: the scene file's render.width, else 1920].
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=16384))]
    width: Option<u32>,
    /// Image height in pixels [default: the scene file's render.height, else 1080].
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=16384))]
    height: Option<u32>,
    /// Print the report as JSON on stdout.
    #[arg(long)]
    json: bool,
}

#[derive(Args, Debug)]
struct RenderArgs {
    /// Built-in scene name (`texrast scenes` lists them), a TOML scene file (.toml) or
    /// an OBJ mesh (.obj).
    #[arg(long, default_value = "plane")]
    scene: String,
    /// Image width in pixels (given: wins over a scene file's render.width).
    #[arg(long, default_value_t = 1920, value_parser = clap::value_parser!(u32).range(1..=16384))]
    width: u32,
    /// Image height in pixels (given: wins over a scene file's render.height).
    #[arg(long, default_value_t = 1080, value_parser = clap::value_parser!(u32).range(1..=16384))]
    height: u32,
    /// Texture filter (given: wins over the scene's filter). The default, Feline at
    /// --max-aniso 16, has the best error per cost against the Gaussian-filtered ground
    /// truth of `plane`: 35.4 dB PSNR (FLIP 0.044) at 12.6 modelled texture-unit cycles
    /// per pixel; only EWA is better (40.2 dB, FLIP 0.023), at 23.4 cycles and about 2.6x
    /// the time (`texrast bench`, 2 threads: 100.7 against 38.5 ms).
    #[arg(long, value_enum, default_value_t = FilterChoice::Feline)]
    filter: FilterChoice,
    #[command(flatten)]
    tex: TexArgs,
    /// Render threads (default: all cores).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    threads: Option<u32>,
    /// Face culling (given: wins over the scene's render.cull).
    #[arg(long, value_enum, default_value_t = Cull::Back)]
    cull: Cull,
    /// The arithmetic of the attribute planes.
    #[arg(long, value_enum, default_value_t = Planes::Gl)]
    planes: Planes,
    /// Output PNG.
    #[arg(long, default_value = "texrast.png")]
    out: PathBuf,
    /// Write a false-colour heatmap of this per-pixel quantity (with a legend) to
    /// --heatmap-out; turns the counters and the cache model on.
    #[arg(long, value_enum)]
    heatmap: Option<HeatKind>,
    /// Where --heatmap writes its PNG.
    #[arg(long, default_value = "heatmap.png")]
    heatmap_out: PathBuf,
    /// Also write the frame's statistics as JSON (turns the texture counters on).
    #[arg(long)]
    stats: Option<PathBuf>,
    /// Print nothing on success (no summary line, no warnings).
    #[arg(long)]
    quiet: bool,
    /// Print the frame's statistics as JSON on stdout instead of the summary line
    /// (turns the texture counters on).
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    aa: AaArgs,
}

/// Texture-unit options shared by `render` and `bench`.
#[derive(Args, Debug, Clone)]
struct TexArgs {
    /// Anisotropy limit of the aniso, feline and ewa filters (1 = isotropic).
    #[arg(long, default_value_t = 16.0, value_parser = parse_aniso)]
    max_aniso: f32,
    /// LOD formula: exact (footprint ellipse axes), length (|(du, dv)| per screen axis) or
    /// max-abs (largest |derivative| per screen axis, like llvmpipe).
    #[arg(long, value_enum, default_value_t = LodArg::Length)]
    lod: LodArg,
    /// LOD bias (added to lambda; clamped to ±16).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true, value_parser = parse_finite)]
    lod_bias: f32,
    /// Wrap mode for every material (default: each material's own, repeat for the built-ins).
    #[arg(long, value_enum)]
    wrap: Option<WrapArg>,
    /// Mip downsampling filter (box = Mesa's glGenerateMipmap for 8-bit data).
    #[arg(long, value_enum, default_value_t = MipArg::Box)]
    mip_filter: MipArg,
    /// Run the texel-cache model: SIZE,LINE,WAYS (e.g. 16K,64,4; WAYS `full` or 0 =
    /// fully associative). One cache per 64x64 tile, cold at the tile's start.
    #[arg(long, value_name = "SIZE,LINE,WAYS")]
    cache: Option<CacheConfig>,
    /// Texel layout in memory for the cache model: linear (row-major), blocked (4x4
    /// texel blocks) or morton (Z-order).
    #[arg(long, default_value = "blocked")]
    layout: Layout,
}

impl TexArgs {
    fn apply(&self, opts: &mut RenderOptions) {
        opts.max_aniso = self.max_aniso;
        opts.lod = match self.lod {
            LodArg::Exact => LodFormula::Exact,
            LodArg::Length => LodFormula::Length,
            LodArg::MaxAbs => LodFormula::MaxAbs,
        };
        opts.lod_bias = self.lod_bias;
        opts.wrap = self.wrap.map(|w| match w {
            WrapArg::Repeat => Wrap::Repeat,
            WrapArg::MirroredRepeat => Wrap::MirroredRepeat,
            WrapArg::ClampToEdge => Wrap::ClampToEdge,
            WrapArg::ClampToBorder => Wrap::ClampToBorder,
            WrapArg::MirrorClampToEdge => Wrap::MirrorClampToEdge,
        });
        opts.cache = self.cache;
        opts.layout = self.layout;
        opts.mip_filter = match self.mip_filter {
            MipArg::Box => None,
            MipArg::Mitchell => Some(MipFilter::mitchell()),
            MipArg::Lanczos => Some(MipFilter::lanczos()),
        };
    }
}

fn parse_aniso(s: &str) -> Result<f32, String> {
    let v: f32 = s.parse().map_err(|e| format!("{e}"))?;
    if !(1.0..=texunit::sampler::MAX_ANISOTROPY).contains(&v) {
        return Err(format!(
            "must be between 1 and {}",
            texunit::sampler::MAX_ANISOTROPY
        ));
    }
    Ok(v)
}

fn parse_finite(s: &str) -> Result<f32, String> {
    let v: f32 = s.parse().map_err(|e| format!("{e}"))?;
    if !v.is_finite() {
        return Err("must be a finite number".into());
    }
    Ok(v)
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum LodArg {
    Exact,
    Length,
    MaxAbs,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum WrapArg {
    Repeat,
    MirroredRepeat,
    ClampToEdge,
    ClampToBorder,
    MirrorClampToEdge,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum MipArg {
    Box,
    Mitchell,
    Lanczos,
}

#[derive(Args, Debug)]
struct BenchArgs {
    /// Scenes to time.
    #[arg(long, value_delimiter = ',', default_value = "plane,sphere")]
    scenes: Vec<String>,
    /// Filters to time.
    #[arg(
        long,
        value_enum,
        value_delimiter = ',',
        default_value = "nearest,bilinear"
    )]
    filters: Vec<FilterChoice>,
    /// Render threads.
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u32).range(1..=1024))]
    threads: u32,
    /// Timed frames per configuration.
    #[arg(long, default_value_t = 30, value_parser = clap::value_parser!(u32).range(1..=100000))]
    frames: u32,
    /// Untimed warm-up frames per configuration.
    #[arg(long, default_value_t = 5)]
    warmup: u32,
    /// Image width.
    #[arg(long, default_value_t = 1920, value_parser = clap::value_parser!(u32).range(1..=16384))]
    width: u32,
    /// Image height.
    #[arg(long, default_value_t = 1080, value_parser = clap::value_parser!(u32).range(1..=16384))]
    height: u32,
    /// Write the rows as JSON here.
    #[arg(long)]
    json: Option<PathBuf>,
    #[command(flatten)]
    tex: TexArgs,
    /// Also time anti-aliasing modes (`ssaaK`, `msaaN`), each with every
    /// `--resolves` filter, e.g. `--aa ssaa2,ssaa4,ssaa8,msaa4`.
    #[arg(long, value_delimiter = ',')]
    aa: Vec<String>,
    /// Resolve filters for the `--aa` rows.
    #[arg(
        long,
        value_enum,
        value_delimiter = ',',
        default_value = "box,tent,gaussian,mitchell,catmull-rom,lanczos"
    )]
    resolves: Vec<texrast::aa_args::ResolveArg>,
    /// Texture filter of the `--aa` rows.
    #[arg(long, value_enum, default_value_t = FilterChoice::Bilinear)]
    aa_filter: FilterChoice,
    /// Timed frames per `--aa` row.
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..=100000))]
    aa_frames: u32,
    /// Write the `--aa` rows as JSON here.
    #[arg(long)]
    aa_json: Option<PathBuf>,
    #[command(flatten)]
    sweep: texrast::evalcli::SweepArgs,
}

/// `ssaa4` / `msaa8` → the options of that mode with resolve filter `resolve`.
fn aa_mode(name: &str, resolve: texrast::aa_args::ResolveArg) -> Result<AaArgs> {
    let bad = || anyhow::anyhow!("--aa {name:?}: expected ssaaK (K = 1..8) or msaaN (N = 2, 4, 8)");
    let mut a = AaArgs::off();
    a.resolve = resolve;
    if let Some(k) = name.strip_prefix("ssaa") {
        a.ssaa = Some(k.parse().map_err(|_| bad())?);
    } else if let Some(n) = name.strip_prefix("msaa") {
        a.msaa = Some(n.parse().map_err(|_| bad())?);
    } else {
        return Err(bad());
    }
    Ok(a)
}

fn pool(threads: Option<u32>) -> Result<rayon::ThreadPool> {
    let n = threads.map_or_else(
        || std::thread::available_parallelism().map_or(1, usize::from),
        |t| t as usize,
    );
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build()
        .context("cannot start the render threads")
}

fn render(a: &RenderArgs, m: &ArgMatches) -> Result<()> {
    // Only flags the user typed override the scene file.
    let given = |id: &str| m.value_source(id) == Some(ValueSource::CommandLine);
    check_destination(&a.out)?;
    if let Some(path) = &a.stats {
        check_destination(path)?;
    }
    if a.heatmap.is_some() {
        check_destination(&a.heatmap_out)?;
    }
    let size = SizeOverride {
        width: given("width").then_some(a.width),
        height: given("height").then_some(a.height),
    };
    let progress = texrast::progress::Progress::start(!a.quiet && !a.json);
    progress.stage("loading the scene");
    let scene = load_scene(&a.scene, size)?;
    let pool = pool(a.threads)?;
    let flag_cull = match a.cull {
        Cull::Back => CullMode::Back,
        Cull::Front => CullMode::Front,
        Cull::None => CullMode::None,
    };
    let cull = match scene.render.cull {
        Some(c) if !given("cull") => cull_mode(c),
        _ => flag_cull,
    };
    let filter = match scene_filter(&scene).map(filter_choice) {
        Some(f) if !given("filter") => f,
        _ => a.filter,
    };
    if !a.quiet {
        for w in unapplied_settings(&scene) {
            progress.warn(&format!("texrast: warning: {w}"));
        }
    }
    let mut opts = RenderOptions {
        filter,
        counters: a.stats.is_some() || a.json,
        cull,
        planes: match a.planes {
            Planes::Gl => PlaneArithmetic::Gl,
            Planes::Exact => PlaneArithmetic::Exact,
        },
        aa: apply_scene_aa(&scene, a.aa.clone(), given).settings()?,
        ..RenderOptions::default()
    };
    a.tex.apply(&mut opts);
    apply_scene_sampler(&scene, &mut opts, given);
    // The supersampled grid must fit the fixed-point budget: bad input, not a failure.
    if let rasterizer::aa::AaMode::Ssaa { k } = opts.aa.mode {
        let max = rasterizer::fixed::MAX_TARGET_SIZE;
        if u64::from(scene.width) * u64::from(k) > u64::from(max)
            || u64::from(scene.height) * u64::from(k) > u64::from(max)
        {
            anyhow::bail!(
                "--ssaa {k}: a {}x{} image needs a {}x{} sample grid, over {max} per side \
                 (at most {} pixels per side at this factor)",
                scene.width,
                scene.height,
                u64::from(scene.width) * u64::from(k),
                u64::from(scene.height) * u64::from(k),
                max / k
            );
        }
    }
    opts.heatmap = a.heatmap;
    progress.stage("rendering");
    // A render that takes more than a second shows a per-tile progress bar in place of
    // the spinner (on a terminal only; see `tile_progress`).
    let tiles = opts.aa.tiles(scene.width, scene.height);
    let show_tiles = !a.quiet && !a.json && std::io::IsTerminal::is_terminal(&std::io::stderr());
    let render = || {
        pool.install(|| {
            texrast::tile_progress::with_progress(tiles, show_tiles, |p| {
                render_scene_with_progress(&scene, &opts, Some(p))
            })
        })
    };
    let r = if show_tiles {
        progress.suspend(render)
    } else {
        render()
    }
    .map_err(|e| RenderFailure(e.into()))?;
    progress.stage("writing the PNG");
    if let (Some(kind), Some(values)) = (a.heatmap, &r.heat) {
        let scale = match kind {
            HeatKind::Lod | HeatKind::Misses => Scale::Linear,
            HeatKind::Aniso | HeatKind::Fetches => Scale::Log2,
        };
        let img = heatmap(
            values,
            r.image.width(),
            r.image.height(),
            scale,
            kind.title(),
        )
        .context("cannot draw the heatmap")?;
        write_png(&a.heatmap_out, img.width(), img.height(), img.as_raw())?;
    }
    write_png(
        &a.out,
        r.image.width(),
        r.image.height(),
        &r.image.as_bytes(),
    )?;
    let mut stats = Stats::new(&scene.name, filter.name(), pool.current_num_threads(), &r);
    stats.aa = AaArgs::label(&opts.aa);
    if let Some(path) = &a.stats {
        let json = serde_json::to_vec_pretty(&stats).context("cannot encode the stats")?;
        write_atomic(path, &json)?;
    }
    drop(progress);
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&stats).context("cannot encode the stats")?
        );
        return Ok(());
    }
    if a.quiet {
        return Ok(());
    }
    if opts.aa.mode == rasterizer::aa::AaMode::Off {
        println!(
            "texrast: {} {}x{} {} on {} threads: {:.2} ms, {} pixels covered, {} quads -> {}",
            scene.name,
            stats.width,
            stats.height,
            stats.filter,
            stats.threads,
            stats.time_ms,
            stats.pixels_covered,
            stats.quads,
            a.out.display()
        );
    } else {
        println!(
            "texrast: {} {}x{} {} {} on {} threads: {:.2} ms (resolve {:.2} ms), {} samples covered, {} quads -> {}",
            scene.name,
            stats.width,
            stats.height,
            stats.filter,
            stats.aa,
            stats.threads,
            stats.time_ms,
            stats.resolve_ms,
            stats.pixels_covered,
            stats.quads,
            a.out.display()
        );
    }
    Ok(())
}

fn bench(a: &BenchArgs) -> Result<()> {
    if a.sweep.out.is_some() || a.sweep.scene.is_some() {
        let mut opts = RenderOptions::default();
        a.tex.apply(&mut opts);
        let base = texrast::evalcli::SweepBase {
            width: a.width,
            height: a.height,
            threads: a.threads,
            warmup: a.warmup,
            opts,
        };
        return texrast::evalcli::run_sweep(&a.sweep, &base);
    }
    let pool = pool(Some(a.threads))?;
    let mut rows = Vec::new();
    println!("| scene | filter | threads | median ms | min-max ms | frames | covered |");
    println!("|---|---|---|---|---|---|---|");
    for name in &a.scenes {
        let size = SizeOverride {
            width: Some(a.width),
            height: Some(a.height),
        };
        let scene = load_scene(name, size)?;
        for &filter in &a.filters {
            let row = pool.install(|| {
                let mut opts = RenderOptions {
                    filter,
                    ..RenderOptions::default()
                };
                a.tex.apply(&mut opts);
                bench_one(
                    &scene,
                    &opts,
                    a.threads as usize,
                    a.warmup as usize,
                    a.frames as usize,
                )
            })?;
            println!(
                "| {} | {} | {} | {:.2} | {:.2}-{:.2} | {} | {} |",
                row.scene,
                filter.name(),
                row.threads,
                row.median_ms,
                row.min_ms,
                row.max_ms,
                row.frames,
                row.pixels_covered
            );
            rows.push(row);
        }
    }
    if let Some(path) = &a.json {
        write_atomic(
            path,
            &serde_json::to_vec_pretty(&rows).context("cannot encode the results")?,
        )?;
    }
    if a.aa.is_empty() {
        return Ok(());
    }
    // Validate every mode before the (long) run.
    let mut modes = Vec::new();
    for name in &a.aa {
        for &r in &a.resolves {
            modes.push(aa_mode(name, r)?.settings()?);
        }
    }
    let mut aa_rows = Vec::new();
    println!();
    // Columns: see `texrast::bench::AaBenchRow` (resolve ms and busy ms are summed
    // over threads for fused SSAA; resolve % is of the busy time; A/B % compares the
    // frame with the same frame without the resolve).
    println!(
        "| scene | anti-aliasing | frame ms | no-resolve ms | resolve ms | busy ms | resolve % | A/B % | lookups |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for name in &a.scenes {
        let size = SizeOverride {
            width: Some(a.width),
            height: Some(a.height),
        };
        let scene = load_scene(name, size)?;
        for &m in &modes {
            let row = pool.install(|| {
                texrast::bench::bench_aa(
                    &scene,
                    a.aa_filter,
                    m,
                    a.threads as usize,
                    1,
                    a.aa_frames as usize,
                )
            })?;
            println!(
                "| {} | {} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {} |",
                row.scene,
                row.aa,
                row.median_ms,
                row.render_only_ms,
                row.resolve_median_ms,
                row.busy_median_ms,
                row.resolve_pct,
                row.ab_pct,
                row.lookups
            );
            aa_rows.push(row);
        }
    }
    if let Some(path) = &a.aa_json {
        write_atomic(
            path,
            &serde_json::to_vec_pretty(&aa_rows).context("cannot encode the results")?,
        )?;
    }
    Ok(())
}

fn compare(a: &std::path::Path, b: &std::path::Path, list: usize) -> Result<()> {
    let load = |p: &std::path::Path| -> Result<image::RgbaImage> {
        Ok(image::open(p)
            .with_context(|| format!("cannot read {}", p.display()))?
            .to_rgba8())
    };
    let (ia, ib) = (load(a)?, load(b)?);
    if ia.dimensions() != ib.dimensions() {
        anyhow::bail!(
            "sizes differ: {:?} vs {:?}",
            ia.dimensions(),
            ib.dimensions()
        );
    }
    let c = texrast::compare::compare_rgba8(ia.as_raw(), ib.as_raw(), ia.width())
        .context("sizes differ")?;
    println!(
        "identical {:.4} %, >8 levels {:.4} %, max diff {}, differing rows {:?}..{:?}",
        c.identical_pct(),
        c.over_8_pct(),
        c.max_diff,
        c.first_row,
        c.last_row
    );
    let differing = ia
        .enumerate_pixels()
        .zip(ib.pixels())
        .filter(|((_, _, p), q)| p != q);
    for ((x, y, p), q) in differing.take(list) {
        println!("  ({x}, {y}): {:?} vs {:?}", p.0, q.0);
    }
    Ok(())
}

fn info(a: &InfoArgs) -> Result<()> {
    let size = SizeOverride {
        width: a.width,
        height: a.height,
    };
    let scene = load_scene(&a.scene, size)?;
    let info = texrast::info::scene_info(&scene);
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&info).context("cannot encode the report")?
        );
    } else {
        print!("{}", texrast::info::to_text(&info));
    }
    Ok(())
}

fn main() -> ExitCode {
    let matches = match Cli::command().try_get_matches() {
        Ok(m) => m,
        Err(e) => return texrast::exit::clap_exit(&e),
    };
    let cli = match Cli::from_arg_matches(&matches) {
        Ok(c) => c,
        Err(e) => return texrast::exit::clap_exit(&e),
    };
    let result = match &cli.command {
        None => render(&cli.render, &matches),
        Some(Command::Render(a)) => render(a, matches.subcommand().map_or(&matches, |(_, m)| m)),
        Some(Command::Scenes) => {
            for (name, what) in scenes::builtin_names() {
                println!("{name:10} {what}");
            }
            Ok(())
        }
        Some(Command::Info(a)) => info(a),
        Some(Command::Bench(a)) => bench(a),
        Some(Command::Reference(a)) => texrast::evalcli::run_reference(a),
        Some(Command::Compare {
            a,
            b,
            list,
            metrics,
        }) => {
            let pfm = [a, b]
                .iter()
                .any(|p| p.extension().is_some_and(|e| e.eq_ignore_ascii_case("pfm")));
            if metrics.json || pfm {
                texrast::evalcli::run_metrics(a, b, metrics)
            } else {
                compare(a, b, *list).and_then(|()| texrast::evalcli::run_metrics(a, b, metrics))
            }
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => texrast::exit::report(&e),
    }
}
