//! Times the resolve alone on a synthetic 1920x1080 frame, SSAA K×K and MSAA 4:
//! `cargo run --release -p rasterizer --example resolve_time [K]`.
//!
//! Prints wall time on 2 threads and the CPU time of the same work on one thread
//! (from `/proc/thread-self/schedstat`, so it does not grow when other processes
//! share the cores).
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
    let k: u32 = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(4);
    let (w, h) = (1920u32, 1080u32);
    let n = (w * k) as usize * (h * k) as usize;
    let data = (0..n)
        .map(|i| [(i % 251) as u8, (i % 13) as u8, 7, 255])
        .collect();
    let buf = SampleBuffer::from_vec(w * k, h * k, 1, data).expect("shape");
    let msaa = MsaaOffsets::standard(4).expect("msaa 4");
    let mbuf = SampleBuffer::filled(w, h, 4, [9, 99, 199, 255]);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .expect("pool");
    for kernel in [
        Kernel1d::Box { radius: 0.5 },
        Kernel1d::Tent { radius: 1.0 },
        Kernel1d::Gaussian {
            sigma: 0.5,
            radius: 1.5,
        },
        Kernel1d::mitchell_default(),
        Kernel1d::Lanczos { a: 3 },
    ] {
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
