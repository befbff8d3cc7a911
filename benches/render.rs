//! Criterion benchmark: full 1920x1080 frames of the peer scenes, nearest and bilinear,
//! on a 2-thread pool (the peer llvmpipe numbers are for 2 threads).
//!
//! `cargo bench --bench render`. For a side-by-side ratio with Mesa llvmpipe measured
//! in the same sitting, use `scripts/peer-bench.sh` instead.

use criterion::{criterion_group, criterion_main, Criterion};
use texrast::render::{render_scene, FilterChoice, RenderOptions};

fn frames(c: &mut Criterion) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .expect("thread pool");
    let mut group = c.benchmark_group("frame_1920x1080_2threads");
    group.sample_size(20);
    for name in ["plane", "sphere"] {
        let scene = scenes::builtin(name, 1920, 1080).expect("built-in scene");
        for filter in [
            FilterChoice::Nearest,
            FilterChoice::Bilinear,
            FilterChoice::Trilinear,
            FilterChoice::Aniso,
            FilterChoice::Feline,
        ] {
            let opts = RenderOptions {
                filter,
                ..RenderOptions::default()
            };
            group.bench_function(format!("{name}/{}", filter.name()), |b| {
                b.iter(|| pool.install(|| render_scene(&scene, &opts).expect("render")));
            });
        }
    }
    group.finish();
}

criterion_group!(benches, frames);
criterion_main!(benches);
