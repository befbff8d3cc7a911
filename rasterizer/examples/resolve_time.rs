//! Times the SSAA resolve alone on a synthetic 1920x1080 frame:
//! `cargo run --release -p rasterizer --example resolve_time [K]`.
use rasterizer::resolve::{resolve_grid, Encoding};
use rasterizer::sample_buffer::SampleBuffer;
use texunit::kernel::Kernel1d;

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
        let mut best = f64::MAX;
        for _ in 0..5 {
            let t = std::time::Instant::now();
            let img = pool.install(|| resolve_grid(&buf, k, w, h, &kernel, Encoding::Linear));
            best = best.min(t.elapsed().as_secs_f64() * 1e3);
            drop(img);
        }
        println!("K={k} {kernel}: {best:.2} ms");
    }
}
