//! Times the texture unit alone: every 2x2 quad of a 1920x1080 view of a textured
//! ground plane (rows below a horizon, perspective-correct coordinates computed in
//! closed form, no rasterizer) sampled with one filter, one thread, no counters.
//!
//! `cargo run --release -p texunit --example tu_time [filters] [runs]` (texture size
//! 1024, or `TU_SIZE`; texture coordinates centred on 0, or shifted by `TU_OFFSET`
//! repeats as the peer `plane` scene's are (about 100: `|u · size|` beyond the 32,768
//! texels where `f32` fixed-point arithmetic stops being exact); quads in pairs where
//! the kernel overlaps them, as the renderer
//! issues them (`BoundSampler::sample_quad_pair`), or one at a time with
//! `TU_SINGLE=1`), e.g.
//! `... tu_time trilinear,aniso,feline 9`. Prints, per filter, the median and minimum
//! CPU time of a pass (the thread's own CPU time where Linux reports it, else wall
//! time), nanoseconds per quad, and the probes and texel fetches per lookup
//! (from one extra pass with counters).

use std::time::Instant;

/// This thread's CPU time in nanoseconds (`/proc/thread-self/schedstat`, Linux), so
/// that passes are timed by the CPU they used even on a shared machine; `None`
/// elsewhere (wall time is used then).
fn cpu_ns() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    s.split_whitespace().next()?.parse().ok()
}

use texunit::filter::{
    AnisoKernel, BilinearKernel, EwaKernel, FelineKernel, MipmapKernel, NearestKernel, QuadKernel,
};
use texunit::quad::{QuadCoords, ALL_LANES};
use texunit::sampler::{AnisoMethod, Sampler, Wrap};
use texunit::{BoundSampler, FetchCounters, NoCounters, Texture};

const W: u32 = 1920;
const H: u32 = 1080;
/// The horizon row; rows below it see the ground.
const HORIZON: f32 = 494.0;
/// Focal length in pixels, camera height and texture repeats per world unit.
const FOCAL: f32 = 1000.0;
const HEIGHT: f32 = 1.0;
const REPEAT: f32 = 2.0;

/// The quads of the ground, with their four lanes' texture coordinates (shifted by
/// `offset` repeats).
fn quads(offset: f32) -> Vec<QuadCoords> {
    let uv = |x: f32, y: f32| {
        let z = HEIGHT * FOCAL / (y - HORIZON);
        let wx = (x - W as f32 / 2.0) * z / FOCAL;
        (wx * REPEAT / 8.0 + offset, z * REPEAT / 8.0 + offset)
    };
    let mut out = Vec::new();
    for qy in (((HORIZON as u32) + 2)..H).step_by(2) {
        for qx in (0..W).step_by(2) {
            let mut s = [0.0; 4];
            let mut t = [0.0; 4];
            for (i, (dx, dy)) in [(0, 0), (1, 0), (0, 1), (1, 1)].into_iter().enumerate() {
                let (u, v) = uv(qx as f32 + dx as f32 + 0.5, qy as f32 + dy as f32 + 0.5);
                s[i] = u;
                t[i] = v;
            }
            out.push(QuadCoords::new(s, t));
        }
    }
    out
}

/// Whether `TU_SINGLE` asks for one quad per call instead of pairs (read once, not
/// per pass).
fn single() -> bool {
    static SINGLE: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *SINGLE.get_or_init(|| std::env::var_os("TU_SINGLE").is_some())
}

/// One pass over `quads` with kernel `K`; returns a checksum so the work is kept.
/// Never inlined: callgrind counts its instructions by name (`--toggle-collect`).
#[inline(never)]
fn pass<K: QuadKernel>(tex: &Texture, smp: &Sampler, quads: &[QuadCoords]) -> f32 {
    // One loop per monomorphized function: with both loops in one, the compiler laid
    // the one-at-a-time loop out worse (nearest measured 30 % slower).
    if single() || !K::PAIRS {
        pass_one::<K, false>(tex, smp, quads)
    } else {
        pass_one::<K, true>(tex, smp, quads)
    }
}

/// [`pass`] with quads in pairs or one at a time.
#[inline(never)]
fn pass_one<K: QuadKernel, const PAIRS: bool>(
    tex: &Texture,
    smp: &Sampler,
    quads: &[QuadCoords],
) -> f32 {
    let mut acc = 0.0;
    // Bound once per pass, as a renderer binds once per draw.
    let bs = BoundSampler::new(tex, smp);
    if PAIRS {
        // Two at a time, as the renderer hands a block's quads over.
        let pairs = quads.chunks_exact(2);
        let odd = pairs.remainder();
        for q in pairs {
            let c = bs.sample_quad_pair::<K, _>([&q[0], &q[1]], [ALL_LANES; 2], &mut NoCounters);
            acc += c[0][0].x + c[0][3].y + c[1][0].x + c[1][3].y;
        }
        for q in odd {
            let c = bs.sample_quad::<K, _>(q, ALL_LANES, &mut NoCounters);
            acc += c[0].x + c[3].y;
        }
        return acc;
    }
    for q in quads {
        let c = bs.sample_quad::<K, _>(q, ALL_LANES, &mut NoCounters);
        acc += c[0].x + c[3].y;
    }
    acc
}

fn time<K: QuadKernel>(
    name: &str,
    tex: &Texture,
    smp: &Sampler,
    quads: &[QuadCoords],
    runs: usize,
) {
    let mut counters = FetchCounters::default();
    let bs = BoundSampler::new(tex, smp);
    for q in quads {
        bs.sample_quad::<K, _>(q, ALL_LANES, &mut counters);
    }
    // The kernel's CPU-time clock ticks in milliseconds: each timed run repeats the
    // pass until it lasts about 250 ms.
    let t0 = Instant::now();
    let mut sink = pass::<K>(tex, smp, quads);
    let reps = (0.25 / t0.elapsed().as_secs_f64().max(1e-6))
        .ceil()
        .clamp(1.0, 100.0) as u32;
    let mut times = Vec::with_capacity(runs);
    for _ in 0..runs {
        let (t0, c0) = (Instant::now(), cpu_ns());
        for _ in 0..reps {
            sink += pass::<K>(tex, smp, quads);
        }
        let wall = t0.elapsed().as_secs_f64() * 1e3;
        let ms = match (c0, cpu_ns()) {
            (Some(a), Some(b)) => (b - a) as f64 * 1e-6,
            _ => wall,
        };
        times.push(ms / f64::from(reps));
    }
    times.sort_by(f64::total_cmp);
    let med = times[runs / 2];
    let lookups = counters.lookups.max(1) as f64;
    println!(
        "{name:<10} median {med:8.2} ms  min {:8.2} ms  {:6.1} ns/quad  probes/lookup {:5.2}  fetches/lookup {:6.2}  (checksum {sink:.1})",
        times[0],
        med * 1e6 / quads.len() as f64,
        counters.probes as f64 / lookups,
        counters.texel_fetches as f64 / lookups,
    );
}

fn main() {
    let mut args = std::env::args().skip(1);
    let filters = args
        .next()
        .unwrap_or_else(|| "nearest,bilinear,trilinear,aniso,feline,ewa".into());
    let runs: usize = args.next().and_then(|r| r.parse().ok()).unwrap_or(7).max(1);
    let size: u32 = std::env::var("TU_SIZE")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1024);
    let tex = Texture::from_fn(size, size, |x, y| {
        let v = if (x / 64 + y / 64) % 2 == 0 { 230 } else { 25 };
        [v, v, ((x ^ y) & 0xff) as u8, 255]
    })
    .expect("a valid size");
    let offset: f32 = std::env::var("TU_OFFSET")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0.0);
    let quads = quads(offset);
    println!(
        "{} quads, {size}x{size} RGBA8 texture, coordinates offset by {offset}, 1 thread, {runs} runs, {}",
        quads.len(),
        if single() {
            "one quad per call"
        } else {
            "quad pairs"
        }
    );
    for f in filters.split(',') {
        let aniso = |m| Sampler::anisotropic(Wrap::Repeat, m, 16.0);
        match f {
            "nearest" => {
                time::<NearestKernel>(f, &tex, &Sampler::nearest(Wrap::Repeat), &quads, runs)
            }
            "bilinear" => {
                time::<BilinearKernel>(f, &tex, &Sampler::bilinear(Wrap::Repeat), &quads, runs)
            }
            "trilinear" => {
                time::<MipmapKernel>(f, &tex, &Sampler::trilinear(Wrap::Repeat), &quads, runs)
            }
            "aniso" => time::<AnisoKernel>(f, &tex, &aniso(AnisoMethod::Spec), &quads, runs),
            "feline" => time::<FelineKernel>(f, &tex, &aniso(AnisoMethod::Feline), &quads, runs),
            "ewa" => time::<EwaKernel>(f, &tex, &aniso(AnisoMethod::Ewa), &quads, runs),
            other => eprintln!("unknown filter {other}"),
        }
    }
}
