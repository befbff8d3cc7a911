//! Anti-aliasing oracles: supersampling, sample patterns, MSAA and the resolve,
//! through the public APIs (`rasterizer::aa::render_aa`, `texrast::render`).
//!
//! Expectations come from closed forms and independent references:
//!
//! * exact area coverage of a triangle over a pixel square (polygon clipping in
//!   f64), with the worst-case error of K×K stratified samples: a straight edge
//!   crosses at most `2K − 1` of the K×K strata of a pixel, each wrong by at most
//!   `1/K²`, so a pixel crossed by `e` edges is within `e·(2K − 1)/K²`;
//! * tiny-skia's anti-aliased fill of the same triangle;
//! * MSAA coverage counted at the standard sample positions in f64.

use std::sync::atomic::AtomicUsize;

use glam::{DVec2, Vec4};
use rasterizer::aa::{render_aa, render_ssaa_samples, AaMode, AaSettings};
use rasterizer::positions::{MsaaOffsets, SamplePattern};
use rasterizer::resolve::Encoding;
use rasterizer::{
    ClipVertex, CullMode, Draw, PlaneArithmetic, Quad, QuadShader, RenderSettings, Target,
};
use texrast::render::{render_scene, render_scene_with_progress, RenderOptions};
use texunit::kernel::Kernel1d;

// ---------------------------------------------------------------------------------------
// Shaders and helpers
// ---------------------------------------------------------------------------------------

/// A constant colour; counts the live lanes it shades.
struct Flat(Vec4);

impl<const N: usize> QuadShader<N> for Flat {
    type Local = u64;

    fn shade(&self, q: &Quad<N>, local: &mut u64) -> [Vec4; 4] {
        *local += u64::from(q.mask.count_ones());
        [self.0; 4]
    }

    fn merge(total: &mut u64, part: u64) {
        *total += part;
    }
}

/// Colour from the two attributes (exercises interpolation at displaced samples).
struct Uv;

impl QuadShader<2> for Uv {
    type Local = ();

    fn shade(&self, q: &Quad<2>, _: &mut ()) -> [Vec4; 4] {
        std::array::from_fn(|l| {
            let (s, t) = (q.attrs[0][l], q.attrs[1][l]);
            Vec4::new((s * 7.3).fract(), (t * 5.1).fract(), s * t, 1.0)
        })
    }

    fn merge(_: &mut (), _: ()) {}
}

fn settings(width: u32, height: u32) -> RenderSettings {
    RenderSettings {
        width,
        height,
        clear: [0, 0, 0, 255],
        clear_depth: 1.0,
        cull: CullMode::None,
        planes: PlaneArithmetic::Gl,
    }
}

/// A clip-space vertex at pixel position `p` of a `w × h` image (depth 0, w = 1).
fn at<const N: usize>(p: DVec2, w: u32, h: u32, attrs: [f32; N]) -> ClipVertex<N> {
    ClipVertex {
        pos: Vec4::new(
            (p.x / f64::from(w) * 2.0 - 1.0) as f32,
            (1.0 - p.y / f64::from(h) * 2.0) as f32,
            0.0,
            1.0,
        ),
        attrs,
    }
}

fn aa(mode: AaMode, pattern: SamplePattern, kernel: Kernel1d) -> AaSettings {
    AaSettings {
        mode,
        pattern,
        seed: 7,
        kernel,
        encoding: Encoding::Linear,
    }
}

fn kernels() -> [Kernel1d; 6] {
    [
        Kernel1d::Box { radius: 0.5 },
        Kernel1d::Tent { radius: 1.0 },
        Kernel1d::Gaussian {
            sigma: 0.5,
            radius: 1.5,
        },
        Kernel1d::mitchell_default(),
        Kernel1d::catmull_rom(),
        Kernel1d::Lanczos { a: 3 },
    ]
}

fn patterns() -> [SamplePattern; 5] {
    [
        SamplePattern::Grid { jitter: 0.0 },
        SamplePattern::Grid { jitter: 0.5 },
        SamplePattern::Grid { jitter: 1.0 },
        SamplePattern::Rotated,
        SamplePattern::Sobol,
    ]
}

/// Renders one white triangle (pixel coordinates) on black.
fn white_triangle(tri: [DVec2; 3], w: u32, h: u32, aa: &AaSettings) -> (Target, u64) {
    let v: Vec<ClipVertex<0>> = tri.iter().map(|&p| at(p, w, h, [])).collect();
    let shader = Flat(Vec4::ONE);
    let draws = [Draw {
        vertices: &v,
        indices: &[0, 1, 2],
        shader: &shader,
    }];
    let f = render_aa(&settings(w, h), aa, None, &draws).expect("frame");
    (f.frame.image, f.frame.shader)
}

/// Area of `tri ∩ [x, x+1] × [y, y+1]` (Sutherland–Hodgman, f64).
fn pixel_area(tri: [DVec2; 3], x: f64, y: f64) -> f64 {
    let mut poly: Vec<DVec2> = tri.to_vec();
    // Keep the half-plane n·p ≤ d for each side of the square.
    for (n, d) in [
        (DVec2::new(-1.0, 0.0), -x),
        (DVec2::new(1.0, 0.0), x + 1.0),
        (DVec2::new(0.0, -1.0), -y),
        (DVec2::new(0.0, 1.0), y + 1.0),
    ] {
        let mut out = Vec::new();
        for i in 0..poly.len() {
            let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
            let (da, db) = (n.dot(a) - d, n.dot(b) - d);
            if da <= 0.0 {
                out.push(a);
            }
            if (da < 0.0) != (db < 0.0) && da != db {
                out.push(a + (b - a) * (da / (da - db)));
            }
        }
        poly = out;
        if poly.is_empty() {
            return 0.0;
        }
    }
    let mut s = 0.0;
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
        s += a.x * b.y - b.x * a.y;
    }
    (s / 2.0).abs()
}

/// Whether segment `a → b` meets the open pixel square at `(x, y)`.
fn edge_crosses_pixel(a: DVec2, b: DVec2, x: f64, y: f64) -> bool {
    // The segment crosses the square iff the square's corners are not all on one
    // side of its line and the bounding boxes overlap.
    let (lo, hi) = (a.min(b), a.max(b));
    if hi.x <= x || lo.x >= x + 1.0 || hi.y <= y || lo.y >= y + 1.0 {
        return false;
    }
    let d = b - a;
    let side = |p: DVec2| (d.x * (p.y - a.y) - d.y * (p.x - a.x)).signum();
    let c = [
        side(DVec2::new(x, y)),
        side(DVec2::new(x + 1.0, y)),
        side(DVec2::new(x, y + 1.0)),
        side(DVec2::new(x + 1.0, y + 1.0)),
    ];
    c.iter().any(|&s| s > 0.0) && c.iter().any(|&s| s < 0.0)
}

/// tiny-skia's anti-aliased coverage of the triangle, per pixel, in [0, 1].
fn skia_coverage(tri: [DVec2; 3], w: u32, h: u32) -> Vec<f64> {
    let mut pm = tiny_skia::Pixmap::new(w, h).expect("pixmap");
    let mut pb = tiny_skia::PathBuilder::new();
    pb.move_to(tri[0].x as f32, tri[0].y as f32);
    pb.line_to(tri[1].x as f32, tri[1].y as f32);
    pb.line_to(tri[2].x as f32, tri[2].y as f32);
    pb.close();
    let path = pb.finish().expect("path");
    let mut paint = tiny_skia::Paint::default();
    paint.set_color_rgba8(255, 255, 255, 255);
    paint.anti_alias = true;
    pm.fill_path(
        &path,
        &paint,
        tiny_skia::FillRule::Winding,
        tiny_skia::Transform::identity(),
        None,
    );
    pm.pixels()
        .iter()
        .map(|p| f64::from(p.alpha()) / 255.0)
        .collect()
}

// ---------------------------------------------------------------------------------------
// Constant images
// ---------------------------------------------------------------------------------------

#[test]
fn a_constant_image_stays_constant_under_every_filter_and_pattern() {
    // Two triangles covering the whole 37x23 image: every sample is covered exactly
    // once (watertight shared diagonal), so every sample is the flat colour.
    let (w, h) = (37, 23);
    let quad = [
        DVec2::new(-3.0, -2.0),
        DVec2::new(40.0, -2.0),
        DVec2::new(40.0, 25.0),
        DVec2::new(-3.0, 25.0),
    ];
    let v: Vec<ClipVertex<0>> = quad.iter().map(|&p| at(p, w, h, [])).collect();
    let colour = Vec4::new(0.2, 0.6, 0.9, 1.0);
    let want = [51, 153, 230, 255];
    let shader = Flat(colour);
    let draws = [Draw {
        vertices: &v,
        indices: &[0, 1, 2, 0, 2, 3],
        shader: &shader,
    }];
    let check = |s: &AaSettings| {
        let f = render_aa(&settings(w, h), s, None, &draws).expect("frame");
        let spp = u64::from(s.samples_per_pixel());
        assert_eq!(
            f.frame.stats.pixels_written,
            spp * u64::from(w * h),
            "{s:?}"
        );
        assert!(
            f.frame.image.pixels().iter().all(|&p| p == want),
            "{s:?}: {:?}",
            f.frame.image.pixels().iter().find(|&&p| p != want)
        );
    };
    for kernel in kernels() {
        for pattern in patterns() {
            for k in [1, 2, 3, 4] {
                if matches!(pattern, SamplePattern::Sobol) && k == 3 {
                    continue;
                }
                check(&aa(AaMode::Ssaa { k }, pattern, kernel));
            }
        }
        for n in [2, 4, 8] {
            check(&aa(
                AaMode::Msaa { n },
                SamplePattern::Grid { jitter: 0.0 },
                kernel,
            ));
        }
    }
}

// ---------------------------------------------------------------------------------------
// Edge coverage against exact areas and tiny-skia
// ---------------------------------------------------------------------------------------

/// Checks one triangle's resolved box-filter coverage against the exact area
/// (within the stratified bound) and against tiny-skia; returns the largest error.
fn check_coverage(tri: [DVec2; 3], k: u32, pattern: SamplePattern) -> f64 {
    let (w, h) = (48u32, 40u32);
    let s = aa(AaMode::Ssaa { k }, pattern, Kernel1d::Box { radius: 0.5 });
    let (img, _) = white_triangle(tri, w, h, &s);
    let skia = skia_coverage(tri, w, h);
    let kf = f64::from(k);
    let per_edge = (2.0 * kf - 1.0) / (kf * kf);
    // Output rounding (1/2 level) plus vertex snapping (1/256 sample per vertex,
    // moving an edge by < 1/(256K) px, over a pixel of width < √2): 1/255 covers both.
    let slack = 1.0 / 255.0;
    let mut worst: f64 = 0.0;
    for y in 0..h {
        for x in 0..w {
            let (fx, fy) = (f64::from(x), f64::from(y));
            let exact = pixel_area(tri, fx, fy);
            let edges = (0..3)
                .filter(|&i| edge_crosses_pixel(tri[i], tri[(i + 1) % 3], fx, fy))
                .count() as f64;
            let bound = (edges * per_edge).min(1.0) + slack;
            let got = f64::from(img.pixel(x, y)[0]) / 255.0;
            let err = (got - exact).abs();
            worst = worst.max(err);
            assert!(
                err <= bound,
                "{pattern:?} K={k} tri {tri:?} pixel ({x}, {y}): {got} vs exact {exact}, bound {bound}"
            );
            // tiny-skia's own AA is within 1/4 of the area per crossing edge here
            // (observed: at most 0.21, at the tips of the thin wedges, where two
            // edges cross a pixel); our result must agree with it to the sum of
            // both bounds.
            let sk = skia[(y * w + x) as usize];
            assert!(
                (sk - exact).abs() <= edges * 0.25 + slack,
                "tiny-skia at ({x}, {y}): {sk} vs {exact}"
            );
            assert!((got - sk).abs() <= bound + edges * 0.25 + slack);
        }
    }
    worst
}

#[test]
fn half_planes_and_thin_triangles_match_exact_area_coverage() {
    let c = DVec2::new(24.3, 19.7);
    let mut worst = [0.0f64; 2];
    for i in 0..24 {
        let theta = f64::from(i) * 7.3_f64.to_radians() + 0.05;
        let d = DVec2::new(theta.cos(), theta.sin());
        let n = d.perp();
        // Half-plane: one edge through the image, the rest far outside it.
        let half = [c - d * 200.0, c + d * 200.0, c + d * 0.0 + n * 300.0];
        // Thin wedge: 40 px long, from 1.3 px wide to a point.
        let thin = [c - d * 20.0, c + d * 20.0, c - d * 20.0 + n * 1.3];
        for (ki, k) in [2u32, 4].into_iter().enumerate() {
            for pattern in patterns() {
                for tri in [half, thin] {
                    let e = check_coverage(tri, k, pattern);
                    worst[ki] = worst[ki].max(e);
                }
            }
        }
    }
    // Observed (all patterns, 48 triangles): about 0.63 at K = 2 and 0.25 at K = 4.
    // More samples per pixel must shrink the worst error.
    assert!(worst[1] < worst[0], "{worst:?}");
    assert!(worst[1] <= 7.0 / 16.0, "{worst:?}");
}

// ---------------------------------------------------------------------------------------
// Regular grid, jitter, determinism
// ---------------------------------------------------------------------------------------

#[test]
fn ssaa1_with_box_equals_no_ssaa_and_counts_lookups() {
    let scene = scenes::builtin("plane", 160, 90).expect("scene");
    let base = RenderOptions {
        counters: true,
        ..RenderOptions::default()
    };
    let plain = render_scene(&scene, &base).expect("render");
    let mut opts = base;
    opts.aa = aa(
        AaMode::Ssaa { k: 1 },
        SamplePattern::Grid { jitter: 0.0 },
        Kernel1d::Box { radius: 0.5 },
    );
    let one = render_scene(&scene, &opts).expect("render");
    assert_eq!(plain.image, one.image);
    assert_eq!(plain.texture, one.texture);
    // K×K samples: every written sample is one texture lookup.
    for k in [2, 3] {
        opts.aa.mode = AaMode::Ssaa { k };
        let r = render_scene(&scene, &opts).expect("render");
        assert_eq!(r.texture.lookups, r.frame.pixels_written);
        let ratio = r.texture.lookups as f64 / plain.texture.lookups as f64;
        let k2 = f64::from(k * k);
        assert!((ratio - k2).abs() < 0.02 * k2, "K={k}: {ratio}");
    }
}

#[test]
fn jitter_zero_on_the_displaced_path_is_the_regular_grid() {
    // The same frame through the regular rasterizer and through the multisample
    // path with all offsets zero: identical samples, bit for bit.
    let (w, h) = (50, 34);
    let pts = [
        (DVec2::new(-5.0, 3.0), [0.0, 0.0]),
        (DVec2::new(44.7, -2.2), [1.0, 0.1]),
        (DVec2::new(30.1, 40.0), [0.4, 1.0]),
        (DVec2::new(3.3, 28.9), [0.0, 0.9]),
        (DVec2::new(20.5, 1.25), [0.7, 0.2]),
    ];
    let v: Vec<ClipVertex<2>> = pts.iter().map(|&(p, a)| at(p, w, h, a)).collect();
    let draws = [Draw {
        vertices: &v,
        indices: &[0, 1, 2, 0, 2, 3, 1, 4, 2],
        shader: &Uv,
    }];
    for k in [1, 2, 3] {
        let grid = SamplePattern::Grid { jitter: 0.0 };
        let (a, sa) = render_ssaa_samples(&settings(w, h), k, grid, 0, false, &draws).unwrap();
        let (b, sb) = render_ssaa_samples(&settings(w, h), k, grid, 0, true, &draws).unwrap();
        assert_eq!(a, b, "K={k}");
        assert_eq!(sa.pixels_written, sb.pixels_written);
        // Jitter 1 moves samples: the images differ along edges and in the texture.
        let j1 = SamplePattern::Grid { jitter: 1.0 };
        let (c, _) = render_ssaa_samples(&settings(w, h), k, j1, 0, false, &draws).unwrap();
        assert_ne!(a, c);
    }
}

#[test]
fn stratified_samples_cover_every_stratum_once() {
    // A full-screen pair of triangles at K = 4, J = 1: each of the 16 samples of
    // every pixel is covered exactly once (none lost at the shared edge, none twice).
    let (w, h) = (30, 20);
    let quad = [
        DVec2::new(-1.0, -1.0),
        DVec2::new(31.0, -1.0),
        DVec2::new(31.0, 21.0),
        DVec2::new(-1.0, 21.0),
    ];
    let v: Vec<ClipVertex<0>> = quad.iter().map(|&p| at(p, w, h, [])).collect();
    let shader = Flat(Vec4::ONE);
    let draws = [Draw {
        vertices: &v,
        indices: &[0, 1, 2, 0, 2, 3],
        shader: &shader,
    }];
    for pattern in patterns() {
        let s = aa(
            AaMode::Ssaa { k: 4 },
            pattern,
            Kernel1d::Box { radius: 0.5 },
        );
        let f = render_aa(&settings(w, h), &s, None, &draws).unwrap();
        assert_eq!(f.frame.stats.pixels_covered, 16 * u64::from(w * h));
        assert_eq!(
            f.frame.shader,
            16 * u64::from(w * h),
            "one shade per sample"
        );
    }
}

#[test]
fn output_is_identical_for_any_thread_count_and_run() {
    let scene = scenes::builtin("plane", 200, 120).expect("scene");
    let configs = [
        aa(
            AaMode::Ssaa { k: 3 },
            SamplePattern::Grid { jitter: 1.0 },
            Kernel1d::mitchell_default(),
        ),
        aa(
            AaMode::Ssaa { k: 4 },
            SamplePattern::Sobol,
            Kernel1d::Lanczos { a: 3 },
        ),
        aa(
            AaMode::Ssaa { k: 2 },
            SamplePattern::Rotated,
            Kernel1d::Tent { radius: 1.0 },
        ),
        aa(
            AaMode::Msaa { n: 4 },
            SamplePattern::Grid { jitter: 0.0 },
            Kernel1d::Gaussian {
                sigma: 0.5,
                radius: 1.5,
            },
        ),
    ];
    for s in configs {
        let opts = RenderOptions {
            aa: s,
            counters: true,
            ..RenderOptions::default()
        };
        let mut first: Option<(Target, u64)> = None;
        for threads in [1, 2, 3, 1] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let r = pool.install(|| render_scene(&scene, &opts)).unwrap();
            match &first {
                None => first = Some((r.image, r.texture.lookups)),
                Some((img, lookups)) => {
                    assert!(*img == r.image, "{s:?} on {threads} threads");
                    assert_eq!(*lookups, r.texture.lookups);
                }
            }
        }
    }
}

#[test]
fn seeds_change_jittered_images_only() {
    let scene = scenes::builtin("plane", 96, 64).expect("scene");
    let mut opts = RenderOptions {
        aa: aa(
            AaMode::Ssaa { k: 2 },
            SamplePattern::Grid { jitter: 1.0 },
            Kernel1d::Box { radius: 0.5 },
        ),
        ..RenderOptions::default()
    };
    let a = render_scene(&scene, &opts).unwrap().image;
    opts.aa.seed = 8;
    let b = render_scene(&scene, &opts).unwrap().image;
    assert_ne!(a, b);
    opts.aa.pattern = SamplePattern::Rotated;
    let c = render_scene(&scene, &opts).unwrap().image;
    opts.aa.seed = 9;
    let d = render_scene(&scene, &opts).unwrap().image;
    assert_eq!(c, d, "the rotated grid has no random component");
}

// ---------------------------------------------------------------------------------------
// MSAA
// ---------------------------------------------------------------------------------------

#[test]
fn msaa_shades_interior_pixels_once() {
    // One triangle much larger than the 40x30 viewport: every pixel is interior.
    let (w, h) = (40, 30);
    let tri = [
        DVec2::new(-100.0, -100.0),
        DVec2::new(300.0, -100.0),
        DVec2::new(-100.0, 300.0),
    ];
    for n in [2, 4, 8] {
        let s = aa(
            AaMode::Msaa { n },
            SamplePattern::Grid { jitter: 0.0 },
            Kernel1d::Box { radius: 0.5 },
        );
        let (img, shaded) = white_triangle(tri, w, h, &s);
        assert_eq!(shaded, u64::from(w * h), "N={n}: one shade per pixel");
        assert!(img.pixels().iter().all(|&p| p == [255; 4]));
    }
    // SSAA shades every sample instead.
    let s = aa(
        AaMode::Ssaa { k: 3 },
        SamplePattern::Grid { jitter: 0.0 },
        Kernel1d::Box { radius: 0.5 },
    );
    assert_eq!(white_triangle(tri, w, h, &s).1, 9 * u64::from(w * h));
}

#[test]
fn msaa_edge_pixels_blend_by_coverage() {
    // Vertices on the 1/256 grid snap exactly; coverage of each standard sample is
    // then decided in f64 (exact for these coordinates).
    let (w, h) = (32, 24);
    let q = |x: f64, y: f64| DVec2::new((x * 256.0).round() / 256.0, (y * 256.0).round() / 256.0);
    let tris = [
        [q(2.3, 1.7), q(29.9, 6.1), q(9.4, 22.8)],
        [q(0.6, 20.2), q(31.1, 3.3), q(30.7, 23.4)],
    ];
    for tri in tris {
        for n in [2u32, 4, 8] {
            let s = aa(
                AaMode::Msaa { n },
                SamplePattern::Grid { jitter: 0.0 },
                Kernel1d::Box { radius: 0.5 },
            );
            let (img, shaded) = white_triangle(tri, w, h, &s);
            let offs = MsaaOffsets::standard(n).unwrap();
            let mut lanes_with_coverage = 0;
            for y in 0..h {
                for x in 0..w {
                    let mut m = 0;
                    let mut on_edge = false;
                    for o in offs.as_slice() {
                        let p = DVec2::new(
                            f64::from(x) + 0.5 + o[0] as f64 / 256.0,
                            f64::from(y) + 0.5 + o[1] as f64 / 256.0,
                        );
                        let e: Vec<f64> = (0..3)
                            .map(|i| (tri[(i + 1) % 3] - tri[i]).perp_dot(p - tri[i]))
                            .collect();
                        on_edge |= e.contains(&0.0);
                        if e.iter().all(|&v| v > 0.0) || e.iter().all(|&v| v < 0.0) {
                            m += 1;
                        }
                    }
                    if m > 0 {
                        lanes_with_coverage += 1;
                    }
                    if on_edge {
                        continue;
                    }
                    let want = (255.0 * f64::from(m) / f64::from(n)).round_ties_even() as u8;
                    let got = img.pixel(x, y)[0];
                    assert!(
                        got.abs_diff(want) <= 1,
                        "N={n} ({x}, {y}): {got} vs {want} ({m}/{n})"
                    );
                }
            }
            // Shaded once per pixel with any covered sample.
            assert_eq!(shaded, lanes_with_coverage, "N={n}");
        }
    }
}

// ---------------------------------------------------------------------------------------
// Progress and errors
// ---------------------------------------------------------------------------------------

#[test]
fn progress_counts_every_tile() {
    let scene = scenes::builtin("sphere", 300, 200).expect("scene");
    let opts = RenderOptions {
        aa: aa(
            AaMode::Ssaa { k: 2 },
            SamplePattern::Grid { jitter: 0.0 },
            Kernel1d::Box { radius: 0.5 },
        ),
        ..RenderOptions::default()
    };
    let p = AtomicUsize::new(0);
    render_scene_with_progress(&scene, &opts, Some(&p)).unwrap();
    // 600x400 samples in 64x64 tiles.
    assert_eq!(p.into_inner(), 10 * 7);
    assert_eq!(opts.aa.tiles(300, 200), 70);
}

#[test]
fn the_cli_rejects_bad_aa_options_with_exit_code_2() {
    let exe = env!("CARGO_BIN_EXE_texrast");
    let dir = std::env::temp_dir();
    let out = dir.join(format!("texrast-aa-{}.png", std::process::id()));
    for args in [
        &["--ssaa", "9", "--width", "64", "--height", "32"][..],
        &["--msaa", "3", "--width", "64", "--height", "32"],
        &[
            "--ssaa", "2", "--jitter", "2", "--width", "64", "--height", "32",
        ],
        &["--ssaa", "2", "--resolve", "lanczos", "--lanczos-a", "0"],
        &["--ssaa", "8", "--width", "4096", "--height", "32"],
        &["--resolve", "mitchell", "--width", "64", "--height", "32"],
    ] {
        let o = std::process::Command::new(exe)
            .args(args)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains("texrast: error:"), "{args:?}: {err}");
        assert!(!out.exists(), "no output on error");
    }
    let o = std::process::Command::new(exe)
        .args(["--ssaa", "2", "--jitter", "1", "--resolve", "mitchell"])
        .args(["--width", "64", "--height", "32", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0));
    assert!(out.exists());
    std::fs::remove_file(&out).unwrap();
}

// ---------------------------------------------------------------------------------------
// Fused render-and-resolve
// ---------------------------------------------------------------------------------------

/// `render_aa` renders SSAA band by band and resolves behind the bands; the image
/// must be byte for byte the unfused one (the whole sample buffer, then
/// `resolve_grid`), with the same counters: seven filters, K = 1, 2, 3, 4, 8, every
/// pattern (the regular grid, jitter 0.5 and 1, rotated, Sobol where K allows), both
/// encodings, odd sizes whose bands do not divide the grid, and 1 or 2 threads.
#[test]
fn fused_ssaa_is_byte_identical_to_render_then_resolve() {
    use rasterizer::resolve::resolve_grid;
    let (w, h) = (53u32, 41u32);
    let tris = [
        [
            DVec2::new(-3.0, 2.5),
            DVec2::new(50.3, 7.9),
            DVec2::new(20.2, 44.0),
        ],
        [
            DVec2::new(10.0, -5.0),
            DVec2::new(56.0, 30.0),
            DVec2::new(3.7, 39.1),
        ],
    ];
    let v: Vec<ClipVertex<2>> = tris
        .iter()
        .flatten()
        .enumerate()
        .map(|(i, &p)| {
            at(
                p,
                w,
                h,
                [(p.x / 17.0) as f32, (p.y / 13.0 + i as f64) as f32],
            )
        })
        .collect();
    let shader = Uv;
    let draws = [Draw {
        vertices: &v,
        indices: &[0, 1, 2, 3, 4, 5],
        shader: &shader,
    }];
    let mut kernels = kernels().to_vec();
    kernels.push(Kernel1d::Box { radius: 4.5 });
    let patterns = [
        SamplePattern::Grid { jitter: 0.0 },
        SamplePattern::Grid { jitter: 0.5 },
        SamplePattern::Grid { jitter: 1.0 },
        SamplePattern::Rotated,
        SamplePattern::Sobol,
    ];
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            for k in [1u32, 2, 3, 4, 8] {
                for &pattern in &patterns {
                    if pattern == SamplePattern::Sobol && !k.is_power_of_two() {
                        continue;
                    }
                    let s = settings(w, h);
                    let (buf, stats) =
                        render_ssaa_samples(&s, k, pattern, 7, false, &draws).unwrap();
                    for kernel in &kernels {
                        for encoding in [Encoding::Linear, Encoding::Srgb] {
                            let a = AaSettings {
                                encoding,
                                ..aa(AaMode::Ssaa { k }, pattern, *kernel)
                            };
                            let want = resolve_grid(&buf, k, w, h, kernel, encoding).unwrap();
                            let f = render_aa(&s, &a, None, &draws).unwrap();
                            assert!(f.fused);
                            assert!(
                                f.frame.image == want,
                                "K {k}, {pattern:?}, {kernel:?}, {encoding:?}, {threads} threads"
                            );
                            assert_eq!(f.frame.stats, stats);
                        }
                    }
                }
            }
        });
    }
}

/// The same on the built-in scenes at 1920x1080-like proportions (small), SSAA 3
/// and 4 with the wide filters: textured, many tiles per band, several bands.
#[test]
fn fused_scenes_match_the_unfused_resolve() {
    use rasterizer::resolve::resolve_grid;
    for name in ["plane", "sphere"] {
        let scene = scenes::builtin(name, 131, 75).expect("scene");
        for (k, kernel) in [
            (4, Kernel1d::Lanczos { a: 3 }),
            (3, Kernel1d::mitchell_default()),
            (2, Kernel1d::Box { radius: 0.5 }),
        ] {
            let a = aa(
                AaMode::Ssaa { k },
                SamplePattern::Grid { jitter: 0.0 },
                kernel,
            );
            let fused = render_scene(
                &scene,
                &RenderOptions {
                    aa: a,
                    ..RenderOptions::default()
                },
            )
            .unwrap();
            // The unfused reference: SSAA 1 settings at K times the size, then the
            // resolve (the regular grid is the ordinary frame at K times the size).
            let big = scenes::builtin(name, 131 * k, 75 * k).expect("scene");
            let samples = render_scene(&big, &RenderOptions::default()).unwrap();
            let buf = rasterizer::sample_buffer::SampleBuffer::from_vec(
                131 * k,
                75 * k,
                1,
                samples.image.into_pixels(),
            )
            .unwrap();
            let want = resolve_grid(&buf, k, 131, 75, &kernel, Encoding::Linear).unwrap();
            assert!(fused.image == want, "{name} K {k} {kernel:?}");
        }
    }
}
