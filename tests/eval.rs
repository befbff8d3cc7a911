//! Evaluation tools: the reference renderer against closed forms, and the
//! `texrast bench --quick --out` sweep end to end.

use std::sync::Arc;

use glam::{DVec2, DVec3, DVec4, Vec2, Vec3};
use scenes::{Camera, Material, Mesh, Scene, Vertex};
use texrast::reference::integrate::Scratch;
use texrast::reference::{integrator, render_reference, PixelFilter, ReferenceOptions};

/// A camera at the origin looking down −z (fov 60°, aspect w/h).
fn camera(w: u32, h: u32) -> Camera {
    Camera::look_at_perspective(
        DVec3::ZERO,
        DVec3::NEG_Z,
        DVec3::Y,
        60.0,
        f64::from(w) / f64::from(h),
        0.1,
        100.0,
    )
}

/// One triangle at z = −1 (counter-clockwise as seen), a `tex_w x tex_h` texture.
fn triangle_scene(w: u32, h: u32, tri: [[f32; 2]; 3], texture: texunit::Texture) -> Scene {
    let vertices = tri
        .iter()
        .map(|p| Vertex {
            position: Vec3::new(p[0], p[1], -1.0),
            uv: Vec2::new(p[0], p[1]),
        })
        .collect();
    Scene {
        name: "test".into(),
        width: w,
        height: h,
        clear_rgba8: [0, 0, 0, 255],
        camera: camera(w, h),
        meshes: vec![Mesh {
            name: "tri".into(),
            vertices,
            indices: vec![0, 1, 2],
            material: 0,
        }],
        materials: vec![Material::new("m", Arc::new(texture))],
        render: scenes::SceneRender::default(),
    }
}

fn quiet(_: u64, _: u64) {}

#[test]
fn constant_texture_gives_the_constant_everywhere_it_covers() {
    let c = [200u8, 100, 50, 255];
    let tex = texunit::Texture::from_fn(4, 4, |_, _| c).unwrap();
    // A triangle far bigger than the view: every pixel is covered.
    let scene = triangle_scene(48, 27, [[-50.0, -50.0], [50.0, -50.0], [0.0, 50.0]], tex);
    for filter in [PixelFilter::Box, PixelFilter::Gaussian] {
        let opts = ReferenceOptions {
            filter,
            spp: 4,
            ..ReferenceOptions::default()
        };
        let r = render_reference(&scene, &opts, &quiet).unwrap();
        let want = c.map(|b| f32::from(b) / 255.0);
        for p in &r.pixels {
            for k in 0..4 {
                assert!((p[k] - want[k]).abs() < 1e-6, "{p:?} vs {want:?}");
            }
        }
        assert!(r.convergence.max < 1e-3);
    }
}

/// A scene with an sRGB texture renders to an sRGB target: the reference integrates
/// in linear light and stores the encoded values, so a constant texture and the clear
/// colour come back as their own bytes, and an edge pixel half covered by white on
/// black is the encoded *linear* average (not 127.5/255).
#[test]
fn srgb_targets_are_integrated_in_linear_light_and_stored_encoded() {
    let c = [200u8, 100, 50, 255];
    let srgb = |c: [u8; 4]| {
        let bytes = (0..16).flat_map(|_| c).collect();
        texunit::Texture::from_rgba8_as(4, 4, bytes, texunit::Format::Rgba8Srgb).unwrap()
    };
    let scene = triangle_scene(
        48,
        27,
        [[-50.0, -50.0], [50.0, -50.0], [0.0, 50.0]],
        srgb(c),
    );
    let r = render_reference(&scene, &ReferenceOptions::default(), &quiet).unwrap();
    for p in &r.pixels {
        for k in 0..4 {
            assert!((p[k] * 255.0 - f32::from(c[k])).abs() < 1e-3, "{p:?}");
        }
    }
    assert_eq!(&r.to_rgba8()[..4], &c);
    // White left of the plane x = x_edge, the clear colour (black) right of it; x_edge
    // projects to the middle of pixel column 23 (half a pixel left of the centre).
    let half_width = (30f64.to_radians().tan() * 48.0 / 27.0) as f32;
    let x_edge = -0.5 * (2.0 * half_width / 48.0);
    let half = triangle_scene(
        48,
        27,
        [[-50.0, -50.0], [x_edge, -50.0], [x_edge, 50.0]],
        srgb([255; 4]),
    );
    let r = render_reference(&half, &ReferenceOptions::default(), &quiet).unwrap();
    let row = 13 * 48;
    let bytes = r.to_rgba8();
    assert_eq!(bytes[4 * (row + 10)], 255);
    assert_eq!(bytes[4 * (row + 40)], 0);
    let linear_half = texunit::format::linear_to_srgb(0.5) as f32;
    let edge = r.pixels[row + 23][0];
    assert!(
        (edge - linear_half).abs() < 0.01,
        "edge pixel {edge}, want the encoded linear half {linear_half} (not 0.5)"
    );
}

/// Area of the unit pixel square at `(x, y)` on the side `n·p ≥ d` of a line.
fn half_plane_area(x: f64, y: f64, n: DVec2, d: f64) -> f64 {
    let mut poly = vec![
        DVec2::new(x, y),
        DVec2::new(x + 1.0, y),
        DVec2::new(x + 1.0, y + 1.0),
        DVec2::new(x, y + 1.0),
    ];
    let mut out = Vec::new();
    for i in 0..poly.len() {
        let (p, q) = (poly[i], poly[(i + 1) % poly.len()]);
        let (fp, fq) = (n.dot(p) - d, n.dot(q) - d);
        if fp >= 0.0 {
            out.push(p);
        }
        if (fp >= 0.0) != (fq >= 0.0) {
            out.push(p + (q - p) * (fp / (fp - fq)));
        }
    }
    poly = out;
    let mut a = 0.0;
    for i in 0..poly.len() {
        let (p, q) = (poly[i], poly[(i + 1) % poly.len()]);
        a += p.x * q.y - q.x * p.y;
    }
    (a / 2.0).abs()
}

#[test]
fn half_plane_edge_has_the_exact_box_coverage() {
    let (w, h) = (96u32, 54u32);
    let white = texunit::Texture::from_fn(4, 4, |_, _| [255; 4]).unwrap();
    // The edge P→Q crosses the view; the triangle's other edges stay outside it.
    let (p, q) = ([-0.3f32, -2.0], [0.2f32, 2.0]);
    let scene = triangle_scene(w, h, [p, q, [-5.0, 0.0]], white);
    let r = render_reference(&scene, &ReferenceOptions::default(), &quiet).unwrap();
    // The edge's image: project P and Q (f64).
    let vp = scene.camera.view_proj();
    let img = |v: [f32; 2]| {
        let c = vp * DVec4::new(f64::from(v[0]), f64::from(v[1]), -1.0, 1.0);
        DVec2::new(
            (c.x / c.w + 1.0) * f64::from(w) / 2.0,
            (1.0 - c.y / c.w) * f64::from(h) / 2.0,
        )
    };
    let (a, b) = (img(p), img(q));
    let dir = b - a;
    // The covered side holds the left image border (x = 0), which lies inside
    // the triangle: orient the normal towards it.
    let mut n = DVec2::new(-dir.y, dir.x);
    if n.dot(DVec2::new(0.0, f64::from(h) / 2.0)) < n.dot(a) {
        n = -n;
    }
    let d = n.dot(a);
    let (mut worst, mut sum, mut edge_px) = (0.0f64, 0.0, 0);
    for y in 0..h {
        for x in 0..w {
            let exact = half_plane_area(f64::from(x), f64::from(y), n, d);
            let got = f64::from(r.pixels[(y * w + x) as usize][0]);
            let err = (got - exact).abs();
            worst = worst.max(err);
            sum += err;
            if exact > 0.0 && exact < 1.0 {
                edge_px += 1;
            }
        }
    }
    eprintln!(
        "half-plane: {edge_px} edge pixels, worst {:.3} levels, mean {:.4}",
        worst * 255.0,
        sum / f64::from(w * h) * 255.0
    );
    assert!(edge_px > 40, "the edge crosses {edge_px} pixels");
    // Edge strata are point-sampled (8 x 8 jittered points in 1/8-pixel strata):
    // the coverage error stays well under one 8-bit level.
    assert!(worst * 255.0 < 1.0, "worst {:.3} levels", worst * 255.0);
    assert!(
        sum / f64::from(w * h) * 255.0 < 0.05,
        "mean {}",
        sum / f64::from(w * h) * 255.0
    );
}

/// The plane scene's ground is y = 0 with u = (x + 500)/5, v = −z/5; the
/// checker texel is [`scenes::checker::checker_texel`] with repeat wrap. This
/// integrates pixel `(c, r)` on a regular `k x k` grid of rays, intersected with
/// y = 0 directly (no BVH, no polygon clipping).
fn brute_force_plane_pixel(scene: &Scene, c: u32, r: u32, k: u32) -> DVec4 {
    let inv = scene.camera.view_proj().inverse();
    let (w, h) = (f64::from(scene.width), f64::from(scene.height));
    let mut acc = DVec4::ZERO;
    for j in 0..k {
        for i in 0..k {
            let x = f64::from(c) + (f64::from(i) + 0.5) / f64::from(k);
            let y = f64::from(r) + (f64::from(j) + 0.5) / f64::from(k);
            let (xn, yn) = (2.0 * x / w - 1.0, 1.0 - 2.0 * y / h);
            let a = inv * DVec4::new(xn, yn, -1.0, 1.0);
            let b = inv * DVec4::new(xn, yn, 1.0, 1.0);
            let (a, b) = (a.truncate() / a.w, b.truncate() / b.w);
            let t = -a.y / (b.y - a.y);
            let g = a + (b - a) * t;
            let (u, v) = ((g.x + 500.0) / 5.0, -g.z / 5.0);
            let tx = ((u * 1024.0).floor() as i64).rem_euclid(1024) as u32;
            let ty = ((v * 1024.0).floor() as i64).rem_euclid(1024) as u32;
            let p = scenes::checker::checker_texel(tx, ty);
            acc += DVec4::from_array(p.map(f64::from)) / 255.0;
        }
    }
    acc / f64::from(k * k)
}

#[test]
fn box_filtered_checker_agrees_with_brute_force_far_from_the_horizon() {
    let scene = scenes::builtin("plane", 1920, 1080).unwrap();
    let it = integrator(&scene, &ReferenceOptions::default()).unwrap();
    let mut s = Scratch::default();
    let mut mixed = 0;
    for (c, r) in [
        (960, 1000),
        (301, 1050),
        (1700, 905),
        (1200, 820),
        (640, 760),
        (1024, 700),
        (100, 1079),
        (1500, 990),
        (880, 950),
        (1910, 870),
        (450, 640),
        (1333, 977),
    ] {
        let [a, b] = it.pixel(c, r, &mut s);
        let want = brute_force_plane_pixel(&scene, c as u32, r as u32, 400);
        let got = (a + b) / 2.0;
        let err = (got - want).abs().max_element() * 255.0;
        eprintln!("checker pixel ({c}, {r}): {err:.3} levels from brute force");
        // The brute-force grid itself is good to about 1/400 of the contrast
        // (255 levels) on an edge: allow 0.75 level.
        assert!(
            err < 0.75,
            "pixel ({c}, {r}): {got} vs {want}: {err:.3} levels"
        );
        let lo = want.min_element();
        if want.x > 0.02 && want.x < 0.98 && lo < 0.98 {
            mixed += 1;
        }
    }
    assert!(mixed >= 1, "no pixel mixed two colours");
}

#[test]
fn reference_is_the_same_on_any_thread_count() {
    let scene = scenes::builtin("plane", 64, 36).unwrap();
    let opts = ReferenceOptions {
        spp: 4,
        filter: PixelFilter::Gaussian,
        ..ReferenceOptions::default()
    };
    let run = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
            .install(|| render_reference(&scene, &opts, &quiet).unwrap())
    };
    let (a, b) = (run(1), run(2));
    assert_eq!(a.pixels, b.pixels);
    assert_eq!(a.halves, b.halves);
}

/// Column `name` of a CSV row, as a number.
fn field(header: &[&str], row: &[&str], name: &str) -> f64 {
    let i = header
        .iter()
        .position(|h| *h == name)
        .unwrap_or_else(|| panic!("no column {name}"));
    row[i]
        .parse()
        .unwrap_or_else(|_| panic!("{name} = {:?}", row[i]))
}

#[test]
fn quick_sweep_writes_sane_results() {
    let dir = std::env::temp_dir().join(format!("texrast-sweep-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let peers = dir.with_extension("peers.csv");
    std::fs::write(
        &peers,
        "label,time_ms,psnr,rmse\nllvmpipe trilinear,9.35,23.5,17.0\n",
    )
    .unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_texrast"))
        .args([
            "bench",
            "--scene",
            "plane",
            "--quick",
            "--threads",
            "2",
            "--out",
        ])
        .arg(&dir)
        .arg("--peers")
        .arg(&peers)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for f in [
        "results.csv",
        "results.json",
        "time_vs_error.png",
        "reference.pfm",
        "reference.png",
    ] {
        assert!(dir.join(f).is_file(), "{f} missing");
    }
    let chart = image::open(dir.join("time_vs_error.png"))
        .unwrap()
        .to_rgba8();
    assert_eq!(chart.dimensions(), (1600, 1000));
    let csv = std::fs::read_to_string(dir.join("results.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let row = |label: &str| {
        rows.iter()
            .find(|r| r[0] == label)
            .unwrap_or_else(|| panic!("no row {label}"))
    };
    let rmse = |l: &str| field(&header, row(l), "rmse");
    let fetches = |l: &str| field(&header, row(l), "fetches_per_pixel");
    // Error falls from nearest to bilinear to trilinear on the plane; the
    // anisotropic filters beat trilinear.
    assert!(rmse("nearest") >= rmse("bilinear"), "{csv}");
    assert!(rmse("bilinear") >= rmse("trilinear"), "{csv}");
    assert!(rmse("aniso-16") < rmse("trilinear"), "{csv}");
    // One texel per lookup for nearest, four for bilinear, about eight for trilinear.
    assert_eq!(fetches("nearest"), 1.0);
    assert_eq!(fetches("bilinear"), 4.0);
    assert!((6.0..=8.0).contains(&fetches("trilinear")));
    for r in &rows {
        let t = field(&header, r, "median_ms");
        let psnr = field(&header, r, "psnr");
        let ssim = field(&header, r, "ssim");
        let flip = field(&header, r, "flip");
        assert!(t > 0.0 && t < 10_000.0, "{r:?}");
        assert!((10.0..60.0).contains(&psnr), "{r:?}");
        assert!(
            (0.0..=1.0).contains(&ssim) && (0.0..=1.0).contains(&flip),
            "{r:?}"
        );
        // Anti-aliased rows (`+ssaa…`, `+msaa…`) count covered samples.
        if !r[0].contains('+') {
            assert_eq!(
                field(&header, r, "pixels_covered"),
                field(&header, &rows[0], "pixels_covered")
            );
        }
    }
    // Supersampling trilinear 2x2 (stratified, box resolve) lowers its error, and
    // covers about four samples per pixel (jittered samples move across the edges).
    assert!(rmse("trilinear+ssaa2j1/box") < rmse("trilinear"), "{csv}");
    let samples = field(&header, row("trilinear+ssaa2j1/box"), "pixels_covered");
    let pixels = field(&header, row("trilinear"), "pixels_covered");
    assert!(
        (samples / (4.0 * pixels) - 1.0).abs() < 0.01,
        "{samples} vs {pixels}"
    );
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("results.json")).unwrap()).unwrap();
    assert_eq!(json["rows"].as_array().unwrap().len(), rows.len());
    assert_eq!(json["peers"][0]["label"], "llvmpipe trilinear");
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_file(&peers);
}

#[test]
fn reference_cli_rejects_bad_input_without_output() {
    let dir = std::env::temp_dir();
    let png = dir.join(format!("texrast-ref-bad-{}.png", std::process::id()));
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_texrast"))
        .args(["reference", "--scene", "nosuchscene", "--out"])
        .arg(&png)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(!png.exists());
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_texrast"))
        .args([
            "reference",
            "--spp",
            "0",
            "--width",
            "8",
            "--height",
            "8",
            "--out",
        ])
        .arg(&png)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(!png.exists());
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_texrast"))
        .args([
            "reference",
            "--width",
            "16384",
            "--height",
            "16384",
            "--out",
        ])
        .arg(&png)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("too large"));
    assert!(!png.exists());
}
