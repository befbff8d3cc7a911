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
        // lavapipe reaches 100 % here; texrast is a known few pixels short: 11 of
        // 2,073,600 differ, all on 16-texel checker-square boundaries where the exact
        // texture coordinate is within one f32 ulp of the boundary. Allow that much, no
        // more.
        let differing = c.pixels - c.identical;
        if differing <= 16 && c.identical_pct() >= 99.999 {
            Ok(())
        } else {
            Err(format!(
                "{differing} pixels differ ({:.5} % identical); known shortfall is <= 16, \
                 lavapipe reaches 100 %",
                c.identical_pct()
            ))
        }
    });
}
