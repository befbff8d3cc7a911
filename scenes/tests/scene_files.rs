//! Scene files end to end: every example under `scenes/examples/` loads and has the
//! feature it shows, and every kind of bad input is a named, one-line error.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use scenes::procedural::Procedural;
use scenes::{load_scene_file, ColorSpace, FilterMode, Scene, SceneError, SizeOverride};

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("examples")
}

fn example(name: &str) -> Scene {
    let p = examples().join(name);
    load_scene_file(&p, SizeOverride::default()).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn every_example_loads() {
    let mut n = 0;
    for entry in std::fs::read_dir(examples()).unwrap() {
        let p = entry.unwrap().path();
        if p.extension().is_some_and(|e| e == "toml") {
            let s = load_scene_file(&p, SizeOverride::default())
                .unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            assert!(s.validate().is_ok(), "{}", p.display());
            assert!(s.triangle_count() > 0, "{}", p.display());
            n += 1;
        }
    }
    assert!(n >= 9, "only {n} examples");
}

#[test]
fn examples_show_their_feature() {
    let s = example("camera-look-at.toml");
    assert_eq!((s.width, s.height), (800, 600));
    assert_eq!(s.clear_rgba8, [26, 26, 38, 255]);
    assert!((s.camera.eye() - glam::DVec3::new(2.0, 1.5, 3.0)).length() < 1e-12);

    let s = example("camera-matrices.toml");
    assert_eq!(s.camera.view.w_axis.z, -3.0);
    assert_eq!(s.camera.proj.z_axis.w, -1.0);

    let s = example("primitives.toml");
    let names: Vec<&str> = s.meshes.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(names, ["plane", "quad", "sphere", "cube", "torus"]);

    let s = example("obj-mtl.toml");
    assert_eq!(s.meshes.len(), 2);
    assert_eq!(s.materials.len(), 2);
    assert_eq!(s.materials[0].color_space, ColorSpace::Srgb);

    let s = example("obj-uv-projection.toml");
    assert_eq!(s.triangle_count(), 8);
    assert!(s.meshes[0]
        .vertices
        .iter()
        .all(|v| (0.0..=1.0).contains(&v.uv.x) && (0.0..=1.0).contains(&v.uv.y)));

    let s = example("image-texture.toml");
    let m = &s.materials[0];
    assert_eq!((m.texture.width(), m.texture.height()), (256, 128));
    assert!(m.source.as_ref().unwrap().ends_with("knot.png"));

    let s = example("procedural.toml");
    let mut kinds: Vec<&str> = s
        .materials
        .iter()
        .map(|m| m.procedural.as_ref().map_or("-", Procedural::kind))
        .collect();
    kinds.sort_unstable();
    assert_eq!(
        kinds,
        ["checker", "curves", "solid", "stripes", "zone-plate"]
    );

    let s = example("sampler.toml");
    let sm = s.materials[0].sampler;
    assert_eq!(sm.filter, Some(FilterMode::Aniso));
    assert_eq!(sm.max_aniso, Some(16.0));
    assert!(sm.lod.is_some() && sm.border_color.is_some() && sm.mip_filter.is_some());
    assert!(sm.lod_bias.is_some() && sm.min_lod.is_some() && sm.max_lod.is_some());
    assert!(sm.base_level.is_some() && sm.sub_texel_bits.is_some() && sm.mipmap_bits.is_some());
    assert_eq!(sm.wrap_t(), scenes::WrapMode::MirroredRepeat);

    let s = example("render-settings.toml");
    let r = s.render;
    assert_eq!((s.width, s.height), (960, 540));
    assert_eq!(r.ssaa, Some(4));
    assert!(r.jitter.is_some() && r.seed.is_some() && r.msaa.is_some() && r.resolve.is_some());
    assert!(r.filter_radius.is_some() && r.gaussian_sigma.is_some() && r.lanczos_a.is_some());
    assert!(r.mitchell_b.is_some() && r.mitchell_c.is_some() && r.cull.is_some());
}

/// A fresh folder under the system temp dir, removed on drop.
struct TempDir(PathBuf);

impl TempDir {
    fn new() -> TempDir {
        static N: AtomicUsize = AtomicUsize::new(0);
        let dir = std::env::temp_dir().join(format!(
            "texrast-scene-files-{}-{}",
            std::process::id(),
            N.fetch_add(1, Ordering::Relaxed)
        ));
        std::fs::create_dir_all(&dir).unwrap();
        TempDir(dir)
    }

    fn write(&self, name: &str, bytes: impl AsRef<[u8]>) -> PathBuf {
        let p = self.0.join(name);
        if let Some(d) = p.parent() {
            std::fs::create_dir_all(d).unwrap();
        }
        std::fs::write(&p, bytes).unwrap();
        p
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn load(p: &Path) -> Result<Scene, SceneError> {
    load_scene_file(p, SizeOverride::default())
}

fn one_line_err(p: &Path) -> (SceneError, String) {
    let e = load(p).unwrap_err();
    let m = e.to_string();
    assert!(!m.contains('\n'), "multi-line: {m}");
    (e, m)
}

const TRI: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n";

#[test]
fn obj_with_mtl_gives_several_meshes_and_materials() {
    let d = TempDir::new();
    d.write(
        "models/two.obj",
        format!(
            "mtllib two.mtl\n{TRI}o a\nusemtl red\nf 1/1 2/2 3/3\no b\nusemtl tex\nf 3/3 2/2 1/1\n"
        ),
    );
    d.write(
        "models/two.mtl",
        "newmtl red\nKd 1 0 0\n\nnewmtl tex\nmap_Kd img/t.png\n",
    );
    let png = {
        use image::ImageEncoder;
        let mut out = Vec::new();
        image::codecs::png::PngEncoder::new(&mut out)
            .write_image(
                &[1, 2, 3, 255, 4, 5, 6, 255],
                2,
                1,
                image::ExtendedColorType::Rgba8,
            )
            .unwrap();
        out
    };
    d.write("models/img/t.png", &png);
    let scene = d.write(
        "scene.toml",
        "[camera]\neye = [0, 0, 3]\ntarget = [0, 0, 0]\n[[meshes]]\nobj = \"models/two.obj\"\n",
    );
    let s = load(&scene).unwrap();
    assert_eq!(s.meshes.len(), 2);
    let mat = |k: usize| &s.materials[s.meshes[k].material];
    assert_eq!(mat(0).name, "red");
    assert_eq!(mat(0).texture.texel(0, 0), [255, 0, 0, 255]);
    assert_eq!(mat(1).name, "tex");
    assert_eq!(mat(1).texture.texel(1, 0), [4, 5, 6, 255]);
    assert_eq!(mat(1).color_space, ColorSpace::Srgb);
    // v flipped once: vt (0, 1) -> t = 0.
    assert_eq!(s.meshes[0].vertices[2].uv, glam::Vec2::new(0.0, 0.0));
}

#[test]
fn bad_input_is_a_named_one_line_error() {
    let d = TempDir::new();
    // Missing scene file.
    let (e, m) = one_line_err(&d.0.join("nope.toml"));
    assert!(
        matches!(e, SceneError::Io { .. }) && m.contains("nope.toml"),
        "{m}"
    );
    // TOML syntax error: line and column.
    let p = d.write("syntax.toml", "name = \"x\"\n\n[[meshes]\ncube = {}\n");
    let (e, m) = one_line_err(&p);
    assert!(matches!(e, SceneError::SceneSyntax { line: 3, .. }), "{m}");
    assert!(m.contains("syntax.toml:3:"), "{m}");
    // Unknown key: named, with the valid ones.
    let p = d.write("unknown.toml", "[[meshes]]\ncube = {}\nmaterail = \"x\"\n");
    let (_, m) = one_line_err(&p);
    assert!(
        m.contains("unknown.toml:3:1") && m.contains("materail"),
        "{m}"
    );
    assert!(
        m.contains("material") && m.contains("transform") && m.contains("uv_projection"),
        "{m}"
    );
    // NaN in a camera.
    let p = d.write(
        "nan.toml",
        "[camera]\neye = [0, nan, 3]\ntarget = [0, 0, 0]\n[[meshes]]\ncube = {}\n",
    );
    let (_, m) = one_line_err(&p);
    assert!(
        m.contains("camera") && m.contains("eye") && m.contains("NaN"),
        "{m}"
    );
    // OBJ: out-of-range index, non-finite number, no faces, no UVs.
    for (name, obj, word) in [
        ("range.obj", format!("{TRI}f 1/1 2/2 7/3\n"), "out of range"),
        (
            "inf.obj",
            "v 0 0 0\nv 1 inf 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/1\n".to_string(),
            "non-finite",
        ),
        ("empty.obj", TRI.to_string(), "no triangle faces"),
        (
            "nouv.obj",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n".to_string(),
            "no texture coordinates",
        ),
    ] {
        d.write(name, obj);
        let p = d.write(
            &format!("{name}.toml"),
            format!("[[meshes]]\nobj = \"{name}\"\n"),
        );
        let (_, m) = one_line_err(&p);
        assert!(m.contains(name) && m.contains(word), "{name}: {m}");
    }
    // Missing MTL file and missing map_Kd texture name the file.
    d.write(
        "m1.obj",
        format!("mtllib gone.mtl\n{TRI}usemtl x\nf 1/1 2/2 3/3\n"),
    );
    let p = d.write("m1.toml", "[[meshes]]\nobj = \"m1.obj\"\n");
    let (_, m) = one_line_err(&p);
    assert!(m.contains("gone.mtl"), "{m}");
    d.write(
        "m2.obj",
        format!("mtllib m2.mtl\n{TRI}usemtl x\nf 1/1 2/2 3/3\n"),
    );
    d.write("m2.mtl", "newmtl x\nmap_Kd missing.png\n");
    let p = d.write("m2.toml", "[[meshes]]\nobj = \"m2.obj\"\n");
    let (_, m) = one_line_err(&p);
    assert!(m.contains("missing.png"), "{m}");
    // Missing, corrupt and oversized image textures.
    let tex = |img: &str| {
        format!("[materials.m]\nimage = \"{img}\"\n[[meshes]]\ncube = {{}}\nmaterial = \"m\"\n")
    };
    let p = d.write("t1.toml", tex("absent.png"));
    let (e, m) = one_line_err(&p);
    assert!(
        matches!(e, SceneError::Io { .. }) && m.contains("absent.png"),
        "{m}"
    );
    d.write("corrupt.png", b"\x89PNG\r\n\x1a\nthis is not a png");
    let p = d.write("t2.toml", tex("corrupt.png"));
    let (e, m) = one_line_err(&p);
    assert!(
        matches!(e, SceneError::TextureFile { .. }) && m.contains("corrupt.png"),
        "{m}"
    );
    let mut big = {
        use image::ImageEncoder;
        let mut out = Vec::new();
        let px = vec![0u8; 9000 * 4];
        image::codecs::png::PngEncoder::new(&mut out)
            .write_image(&px, 9000, 1, image::ExtendedColorType::Rgba8)
            .unwrap();
        out
    };
    big.truncate(100);
    d.write("big.png", &big);
    let p = d.write("t3.toml", tex("big.png"));
    let (e, m) = one_line_err(&p);
    assert!(matches!(e, SceneError::TextureTooLarge { .. }), "{m}");
    assert!(
        m.contains("big.png") && m.contains("9000x1") && m.contains("8192"),
        "{m}"
    );
    // Settings that belong to other stages are validated here too.
    for (key, word) in [("ssaa = 0", "render.ssaa"), ("msaa = 5", "render.msaa")] {
        let p = d.write(
            "r.toml",
            format!("[render]\n{key}\n[[meshes]]\ncube = {{}}\n"),
        );
        let (_, m) = one_line_err(&p);
        assert!(m.contains(word), "{m}");
    }
    let p = d.write(
        "a.toml",
        "[materials.m]\nprocedural = { kind = \"checker\" }\nsampler = { max_aniso = 0 }\n[[meshes]]\ncube = {}\nmaterial = \"m\"\n",
    );
    let (_, m) = one_line_err(&p);
    assert!(m.contains("materials.m") && m.contains("max_aniso"), "{m}");
}

#[test]
fn size_override_wins_per_side() {
    let p = examples().join("camera-look-at.toml");
    let s = load_scene_file(
        &p,
        SizeOverride {
            width: None,
            height: Some(100),
        },
    )
    .unwrap();
    assert_eq!((s.width, s.height), (800, 100));
}
