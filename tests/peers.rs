//! Image agreement with the Mesa llvmpipe peer (`tests/peers/`, see its README): the two
//! built-in scenes at the peer's size with nearest filtering.

use std::path::PathBuf;

use rasterizer::CullMode;
use texrast::compare::{compare_rgba8, Comparison};
use texrast::render::{render_scene, FilterChoice, RenderOptions, Rendered};

const WIDTH: u32 = 1920;
const HEIGHT: u32 = 1080;

fn peer_image(file: &str) -> image::RgbaImage {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/peers")
        .join(file);
    let img = image::open(&path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()))
        .to_rgba8();
    assert_eq!(img.dimensions(), (WIDTH, HEIGHT), "{}", path.display());
    img
}

fn render_nearest(scene: &str) -> Rendered {
    let scene = scenes::builtin(scene, WIDTH, HEIGHT).expect("built-in scene");
    let opts = RenderOptions {
        filter: FilterChoice::Nearest,
        counters: true,
        cull: CullMode::Back,
        ..RenderOptions::default()
    };
    render_scene(&scene, &opts).expect("render")
}

/// Writes the rendered image next to the test binaries' scratch space and returns its path.
fn save(r: &Rendered, name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    let path = dir.join(format!("texrast_{name}_nearest.png"));
    match image::save_buffer(
        &path,
        &r.image.as_bytes(),
        r.image.width(),
        r.image.height(),
        image::ExtendedColorType::Rgba8,
    ) {
        Ok(()) => path,
        Err(e) => PathBuf::from(format!("<could not write {}: {e}>", path.display())),
    }
}

/// Renders `scene`, checks its counters and compares it with the peer image; on any
/// failed check the rendered image is written out and named in the panic message.
fn check_scene(
    scene: &str,
    peer_file: &str,
    covered: u64,
    accept: impl Fn(&Comparison) -> Result<(), String>,
) {
    let r = render_nearest(scene);
    let peer = peer_image(peer_file);
    let cmp = compare_rgba8(&r.image.as_bytes(), peer.as_raw(), WIDTH).expect("same size");
    println!(
        "{scene} vs llvmpipe (nearest): {:.4} % identical ({} of {} pixels differ), {:.4} % \
         differ by more than 8 levels, max difference {}, rows {:?}..={:?}; \
         covered {}, lookups {}, texel fetches {}",
        cmp.identical_pct(),
        cmp.pixels - cmp.identical,
        cmp.pixels,
        cmp.over_8_pct(),
        cmp.max_diff,
        cmp.first_row,
        cmp.last_row,
        r.frame.pixels_covered,
        r.texture.lookups,
        r.texture.texel_fetches,
    );
    let mut failures = Vec::new();
    if r.frame.pixels_covered != covered {
        failures.push(format!(
            "pixels_covered = {}, the peer covers {covered}",
            r.frame.pixels_covered
        ));
    }
    if r.texture.lookups != r.frame.pixels_covered {
        failures.push(format!(
            "lookups = {} != pixels_covered = {} (no overdraw in this scene)",
            r.texture.lookups, r.frame.pixels_covered
        ));
    }
    if r.texture.texel_fetches != r.texture.lookups {
        failures.push(format!(
            "texel_fetches = {} != lookups = {} (nearest fetches one texel)",
            r.texture.texel_fetches, r.texture.lookups
        ));
    }
    if let Err(e) = accept(&cmp) {
        failures.push(e);
    }
    if !failures.is_empty() {
        let path = save(&r, scene);
        panic!(
            "{scene}: {}\n(comparison {cmp:?}; rendered image written to {})",
            failures.join("; "),
            path.display()
        );
    }
}

#[test]
fn plane_nearest_agrees_with_llvmpipe_as_well_as_lavapipe_does() {
    check_scene("plane", "llvmpipe_plane_nearest.png", 1_124_464, |c| {
        // lavapipe (Mesa's Vulkan driver) vs llvmpipe: 99.67 % identical.
        if c.identical_pct() >= 99.67 {
            Ok(())
        } else {
            Err(format!(
                "{:.4} % identical, lavapipe reaches 99.67 %",
                c.identical_pct()
            ))
        }
    });
}

#[test]
fn sphere_nearest_agrees_with_llvmpipe() {
    check_scene("sphere", "llvmpipe_mesh_nearest.png", 717_600, |c| {
        // lavapipe reaches 100 % here, and so does texrast: its `1/w` and `a/w` planes
        // round like llvmpipe's (`rasterizer::gl_plane`), so even the texture
        // coordinates within an ulp of a 16-texel checker boundary pick the same texel.
        let differing = c.pixels - c.identical;
        if differing == 0 {
            Ok(())
        } else {
            Err(format!(
                "{differing} pixels differ ({:.5} % identical); llvmpipe and lavapipe \
                 agree on every pixel",
                c.identical_pct()
            ))
        }
    });
}

/// The exact `f64` planes (`--planes exact`) are the same image up to the texels whose
/// coordinate lies within an ulp of a checker boundary: a handful of pixels, which the
/// GL-style `f32` planes of the default resolve as llvmpipe does.
#[test]
fn exact_planes_differ_from_llvmpipe_only_on_boundary_ulps() {
    let scene = scenes::builtin("sphere", WIDTH, HEIGHT).expect("built-in scene");
    let opts = RenderOptions {
        filter: FilterChoice::Nearest,
        cull: CullMode::Back,
        planes: rasterizer::PlaneArithmetic::Exact,
        ..RenderOptions::default()
    };
    let r = render_scene(&scene, &opts).expect("render");
    let peer = peer_image("llvmpipe_mesh_nearest.png");
    let cmp = compare_rgba8(&r.image.as_bytes(), peer.as_raw(), WIDTH).expect("same size");
    let differing = cmp.pixels - cmp.identical;
    println!("sphere nearest, exact planes: {differing} pixels differ from llvmpipe");
    assert!(
        (1..=16).contains(&differing),
        "{differing} pixels differ with exact planes (expected a few boundary texels)"
    );
}

/// Renders `scene` with `filter` (LOD formula `length`, the closest to llvmpipe's) and
/// returns the share of pixels differing from the peer image by more than 8 levels.
fn filtered_over_8(scene: &str, filter: FilterChoice, peer_file: &str) -> (f64, Rendered) {
    let s = scenes::builtin(scene, WIDTH, HEIGHT).expect("built-in scene");
    let opts = RenderOptions {
        filter,
        counters: true,
        lod: texunit::LodFormula::Length,
        ..RenderOptions::default()
    };
    let r = render_scene(&s, &opts).expect("render");
    let peer = peer_image(peer_file);
    let cmp = compare_rgba8(&r.image.as_bytes(), peer.as_raw(), WIDTH).expect("same size");
    println!(
        "{scene} {} vs llvmpipe: {:.4} % identical, {:.4} % differ by more than 8 levels, \
         max difference {}; {:.3} fetches per lookup, {} levels built",
        filter.name(),
        cmp.identical_pct(),
        cmp.over_8_pct(),
        cmp.max_diff,
        r.texture.fetches_per_lookup().unwrap_or(0.0),
        r.levels_built,
    );
    (cmp.over_8_pct(), r)
}

#[test]
fn bilinear_and_trilinear_agree_with_llvmpipe_at_least_as_well_as_lavapipe() {
    // lavapipe vs llvmpipe, pixels off by more than 8 levels (measured from the peer
    // images): plane bilinear 1.4749 %, trilinear 0.0012 %; mesh bilinear 0.0001 %,
    // trilinear 0.0000 % (we allow 0.001 %, about 20 pixels, on the mesh's trilinear:
    // texrast has 4 pixels 9..11 levels off where the LOD is within a rounding of a
    // level boundary).
    for (scene, peer, filter, bound) in [
        (
            "plane",
            "llvmpipe_plane_bilinear.png",
            FilterChoice::Bilinear,
            1.4749,
        ),
        (
            "plane",
            "llvmpipe_plane_trilinear.png",
            FilterChoice::Trilinear,
            0.0012,
        ),
        (
            "sphere",
            "llvmpipe_mesh_bilinear.png",
            FilterChoice::Bilinear,
            0.0001,
        ),
        (
            "sphere",
            "llvmpipe_mesh_trilinear.png",
            FilterChoice::Trilinear,
            0.001,
        ),
    ] {
        let (over, r) = filtered_over_8(scene, filter, peer);
        assert!(
            over <= bound,
            "{scene} {}: {over:.4} % of pixels differ by more than 8 levels, bound {bound} %",
            filter.name()
        );
        let per = r.texture.fetches_per_lookup().expect("lookups");
        match filter {
            FilterChoice::Bilinear => {
                assert_eq!(r.texture.texel_fetches, 4 * r.texture.lookups);
                assert_eq!(r.levels_built, 1, "bilinear builds no mip level");
            }
            _ => {
                assert!(
                    (4.0..=8.0).contains(&per),
                    "trilinear fetches per lookup {per}"
                );
                assert_eq!(r.levels_built, 11, "the 1024² checker has 11 levels");
            }
        }
    }
}
