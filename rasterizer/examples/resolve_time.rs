//! Times the resolve alone on a synthetic 1920x1080 frame, SSAA K×K and MSAA 4:
//! `cargo run --release -p rasterizer --example resolve_time [K] [FILTER] [--once]`.
//!
//! Prints wall time on 2 threads and the CPU time of the same work on one thread
//! (from `/proc/thread-self/schedstat`, so it does not grow when other processes
//! share the cores). `FILTER` (box, tent, gaussian, mitchell, catmull-rom,
//! lanczos; anything else: none) times one filter only. `--once` (`--once-msaa`)
//! runs the SSAA (MSAA 4) resolve once on noise and prints a hash of the output
//! instead of times: equal hashes before and after a change mean identical
//! images, and the instruction count of one resolve under callgrind is that of
//! `resolve_time K FILTER --once` minus that of `resolve_time K none --once`.
use rasterizer::positions::MsaaOffsets;
use rasterizer::resolve::{resolve_grid, resolve_pixels, Encoding};
use rasterizer::sample_buffer::SampleBuffer;
use texunit::kernel::Kernel1d;

/// Nanoseconds this thread has run on a CPU.
fn cpu_ns() -> u64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse().ok())
        .unwrap_or(0)
}

fn best<T: Send>(pool: &rayon::ThreadPool, f: impl Fn() -> T + Sync) -> (f64, f64) {
    let (mut wall, mut cpu) = (f64::MAX, f64::MAX);
    for _ in 0..5 {
        let t = std::time::Instant::now();
        drop(pool.install(&f));
        wall = wall.min(t.elapsed().as_secs_f64() * 1e3);
    }
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("pool");
    for _ in 0..3 {
        let ns = one.install(|| {
            let c = cpu_ns();
            drop(f());
            cpu_ns() - c
        });
        cpu = cpu.min(ns as f64 / 1e6);
    }
    (wall, cpu)
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let msaa_once = args.iter().any(|a| a == "--once-msaa");
    let once = msaa_once || args.iter().any(|a| a == "--once");
    let mut pos = args.iter().filter(|a| !a.starts_with("--"));
    let k: u32 = pos.next().and_then(|a| a.parse().ok()).unwrap_or(4);
    let only = pos.next().cloned();
    let (w, h) = (1920u32, 1080u32);
    let n = (w * k) as usize * (h * k) as usize;
    // Timing: a smooth pattern; `--once`: noise (every output byte depends on
    // every tap, so equal hashes mean the arithmetic is the same).
    let noise = |i: usize| {
        let v = rasterizer::hash::mix64(i as u64).to_le_bytes();
        [v[0], v[1], v[2], v[3]]
    };
    let data = (0..n)
        .map(|i| {
            if once {
                noise(i)
            } else {
                [(i % 251) as u8, (i % 13) as u8, 7, 255]
            }
        })
        .collect();
    let buf = SampleBuffer::from_vec(w * k, h * k, 1, data).expect("shape");
    let msaa = MsaaOffsets::standard(4).expect("msaa 4");
    let mbuf = if once {
        let m = (w * h * 4) as usize;
        SampleBuffer::from_vec(w, h, 4, (0..m).map(noise).collect()).expect("shape")
    } else {
        SampleBuffer::filled(w, h, 4, [9, 99, 199, 255])
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .expect("pool");
    for (name, kernel) in [
        ("box", Kernel1d::Box { radius: 0.5 }),
        ("tent", Kernel1d::Tent { radius: 1.0 }),
        (
            "gaussian",
            Kernel1d::Gaussian {
                sigma: 0.5,
                radius: 1.5,
            },
        ),
        ("mitchell", Kernel1d::mitchell_default()),
        ("catmull-rom", Kernel1d::catmull_rom()),
        ("lanczos", Kernel1d::Lanczos { a: 3 }),
    ] {
        if only.as_deref().is_some_and(|o| o != name) {
            continue;
        }
        if once {
            let (s, m) = if msaa_once {
                let m = resolve_pixels(&mbuf, msaa.as_slice(), &kernel, Encoding::Linear);
                ("MSAA 4", m.expect("msaa"))
            } else {
                let s = resolve_grid(&buf, k, w, h, &kernel, Encoding::Linear);
                ("SSAA", s.expect("grid"))
            };
            // FNV-1a of the output bytes: equal hashes = identical images.
            let hash = |t: &rasterizer::target::Target| {
                t.pixels()
                    .iter()
                    .flatten()
                    .fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
                        (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3)
                    })
            };
            println!("{kernel}: {s} {k}: output hash {:016x}", hash(&m));
            continue;
        }
        let (sw, sc) = best(&pool, || {
            resolve_grid(&buf, k, w, h, &kernel, Encoding::Linear)
        });
        let (mw, mc) = best(&pool, || {
            resolve_pixels(&mbuf, msaa.as_slice(), &kernel, Encoding::Linear)
        });
        println!(
            "{kernel}: SSAA {k}x{k} {sw:.1} ms wall (2 threads), {sc:.1} ms CPU; \
             MSAA 4 {mw:.1} ms wall, {mc:.1} ms CPU"
        );
    }
}
