//! The `texrast` command line.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::{Args, Parser, Subcommand, ValueEnum};
use rasterizer::CullMode;
use texrast::aa_args::AaArgs;
use texrast::bench::bench_one;
use texrast::output::{write_atomic, write_png};
use texrast::render::{render_scene_with_progress, FilterChoice, RenderOptions};
use texrast::report::Stats;

/// texrast: render textured meshes on the CPU through an emulated GPU texture unit.
///
/// Without a subcommand, `texrast` renders (same options as `texrast render`).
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
    /// Time renders of built-in scenes (median of repeated frames).
    Bench(BenchArgs),
    /// Compare two PNGs of the same size pixel by pixel.
    Compare {
        /// First image.
        a: PathBuf,
        /// Second image.
        b: PathBuf,
        /// Also list up to this many differing pixels.
        #[arg(long, default_value_t = 0)]
        list: usize,
    },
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
struct RenderArgs {
    /// Built-in scene name (`texrast scenes` lists them) or a path to an .obj mesh.
    #[arg(long, default_value = "plane")]
    scene: String,
    /// Image width in pixels.
    #[arg(long, default_value_t = 1920, value_parser = clap::value_parser!(u32).range(1..=16384))]
    width: u32,
    /// Image height in pixels.
    #[arg(long, default_value_t = 1080, value_parser = clap::value_parser!(u32).range(1..=16384))]
    height: u32,
    /// Texture filter.
    #[arg(long, value_enum, default_value_t = FilterChoice::Bilinear)]
    filter: FilterChoice,
    /// Render threads (default: all cores).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    threads: Option<u32>,
    /// Face culling.
    #[arg(long, value_enum, default_value_t = Cull::Back)]
    cull: Cull,
    /// Output PNG.
    #[arg(long, default_value = "texrast.png")]
    out: PathBuf,
    /// Also write the frame's statistics as JSON (turns the texture counters on).
    #[arg(long)]
    stats: Option<PathBuf>,
    #[command(flatten)]
    aa: AaArgs,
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

fn load_scene(name: &str, width: u32, height: u32) -> Result<scenes::Scene> {
    if std::path::Path::new(name)
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("obj"))
    {
        Ok(scenes::obj_scene(
            std::path::Path::new(name),
            width,
            height,
        )?)
    } else {
        Ok(scenes::builtin(name, width, height)?)
    }
}

fn render(a: &RenderArgs) -> Result<()> {
    let scene = load_scene(&a.scene, a.width, a.height)?;
    let pool = pool(a.threads)?;
    let cull = match a.cull {
        Cull::Back => CullMode::Back,
        Cull::Front => CullMode::Front,
        Cull::None => CullMode::None,
    };
    let opts = RenderOptions {
        filter: a.filter,
        counters: a.stats.is_some(),
        cull,
        aa: a.aa.settings()?,
    };
    let tiles = opts.aa.tiles(scene.width, scene.height);
    let show = opts.aa.mode != rasterizer::aa::AaMode::Off;
    let r = pool.install(|| {
        texrast::progress::with_progress(tiles, show, |p| {
            render_scene_with_progress(&scene, &opts, Some(p))
        })
    })?;
    write_png(
        &a.out,
        r.image.width(),
        r.image.height(),
        &r.image.as_bytes(),
    )?;
    let mut stats = Stats::new(&scene.name, a.filter.name(), pool.current_num_threads(), &r);
    stats.aa = AaArgs::label(&opts.aa);
    if let Some(path) = &a.stats {
        let json = serde_json::to_vec_pretty(&stats).context("cannot encode the stats")?;
        write_atomic(path, &json)?;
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
            AaArgs::label(&opts.aa),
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
    let pool = pool(Some(a.threads))?;
    let mut rows = Vec::new();
    println!("| scene | filter | threads | median ms | min-max ms | frames | covered |");
    println!("|---|---|---|---|---|---|---|");
    for name in &a.scenes {
        let scene = load_scene(name, a.width, a.height)?;
        for &filter in &a.filters {
            let row = pool.install(|| {
                bench_one(
                    &scene,
                    filter,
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
    println!("| scene | anti-aliasing | frame ms | resolve ms | resolve % | lookups |");
    println!("|---|---|---|---|---|---|");
    for name in &a.scenes {
        let scene = load_scene(name, a.width, a.height)?;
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
                "| {} | {} | {:.1} | {:.1} | {:.1} | {} |",
                row.scene,
                row.aa,
                row.median_ms,
                row.resolve_median_ms,
                row.resolve_pct,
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

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        None => render(&cli.render),
        Some(Command::Render(a)) => render(a),
        Some(Command::Scenes) => {
            for (name, what) in scenes::builtin_names() {
                println!("{name:10} {what}");
            }
            Ok(())
        }
        Some(Command::Bench(a)) => bench(a),
        Some(Command::Compare { a, b, list }) => compare(a, b, *list),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("texrast: error: {e:#}");
            ExitCode::from(2)
        }
    }
}
