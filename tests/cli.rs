//! The command line, run as a user runs it (the built binary): scene files, overrides,
//! `info`, `--json`, `--quiet`, help, and every kind of bad input (one line naming the
//! culprit, exit code 2, no output file).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::atomic::{AtomicUsize, Ordering};

fn texrast(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_texrast"))
        .args(args)
        .output()
        .expect("run texrast")
}

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/examples")
}

/// A fresh folder for one test, removed on drop.
struct Dir(PathBuf);

impl Dir {
    fn new() -> Dir {
        static N: AtomicUsize = AtomicUsize::new(0);
        let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!(
            "cli-{}-{}",
            std::process::id(),
            N.fetch_add(1, Ordering::Relaxed)
        ));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        Dir(d)
    }

    fn path(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }

    fn write(&self, name: &str, bytes: impl AsRef<[u8]>) -> String {
        let p = self.path(name);
        std::fs::write(&p, bytes).unwrap();
        p.to_string_lossy().into_owned()
    }

    /// Names of the files in the folder.
    fn files(&self) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(&self.0)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }
}

impl Drop for Dir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Renders `scene` into `dir/out.png` with `extra` flags and checks the failure: exit
/// code 2, one stderr line that contains every word of `culprit`, no output file.
fn assert_bad_input(dir: &Dir, scene: &str, extra: &[&str], culprit: &[&str]) {
    let out = dir.path("out.png");
    let out_s = out.to_string_lossy().into_owned();
    let mut args = vec!["render", "--scene", scene, "--height", "16"];
    if !extra.contains(&"--width") {
        args.extend_from_slice(&["--width", "32"]);
    }
    args.extend_from_slice(extra);
    args.extend_from_slice(&["--out", &out_s]);
    let o = texrast(&args);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    assert_eq!(
        err.trim_end().lines().count(),
        1,
        "{args:?}: not one line: {err}"
    );
    assert!(err.starts_with("texrast: error: "), "{err}");
    for w in culprit {
        assert!(err.contains(w), "{args:?}: {err:?} does not name {w:?}");
    }
    assert!(!out.exists(), "{args:?} left {}", out.display());
    assert!(
        dir.files().iter().all(|f| !f.ends_with(".tmp")),
        "temporary file left: {:?}",
        dir.files()
    );
}

const TRI: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n";

#[test]
fn bad_scene_files() {
    let d = Dir::new();
    let missing = d.path("missing.toml").to_string_lossy().into_owned();
    assert_bad_input(&d, &missing, &[], &["missing.toml", "cannot read"]);
    let syntax = d.write("syntax.toml", "name = \"s\"\n[render\nwidth = 3\n");
    assert_bad_input(&d, &syntax, &[], &["syntax.toml:2:"]);
    let unknown = d.write("unknown.toml", "[[meshes]]\ncube = {}\ncolour = 1\n");
    assert_bad_input(
        &d,
        &unknown,
        &[],
        &["unknown.toml:3:1", "colour", "material", "transform"],
    );
    let nan = d.write(
        "nan.toml",
        "[camera]\neye = [0, 0, 3]\ntarget = [nan, 0, 0]\n[[meshes]]\ncube = {}\n",
    );
    assert_bad_input(&d, &nan, &[], &["nan.toml", "camera", "target", "NaN"]);
    // Settings of other stages, validated by the scene loader.
    let ssaa = d.write("ssaa.toml", "[render]\nssaa = 0\n[[meshes]]\ncube = {}\n");
    assert_bad_input(&d, &ssaa, &[], &["ssaa.toml", "render.ssaa = 0"]);
    let aniso = d.write(
        "aniso.toml",
        "[materials.m]\nprocedural = { kind = \"checker\" }\nsampler = { max_aniso = 0 }\n\
         [[meshes]]\ncube = {}\nmaterial = \"m\"\n",
    );
    assert_bad_input(
        &d,
        &aniso,
        &[],
        &["aniso.toml", "materials.m", "max_aniso = 0"],
    );
}

#[test]
fn bad_obj_files() {
    let d = Dir::new();
    for (name, text, words) in [
        (
            "range.obj",
            format!("{TRI}f 1/1 2/2 9/3\n"),
            &["range.obj", "line 7", "out of range"][..],
        ),
        (
            "nan.obj",
            "v 0 0 0\nv nan 1 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/1\n".to_string(),
            &["nan.obj", "non-finite"],
        ),
        (
            "nofaces.obj",
            TRI.to_string(),
            &["nofaces.obj", "no triangle faces"],
        ),
        (
            "nouv.obj",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n".to_string(),
            &["nouv.obj", "texture coordinates"],
        ),
    ] {
        let p = d.write(name, text);
        // Directly, and through a scene file.
        assert_bad_input(&d, &p, &[], words);
        let scene = d.write(
            &format!("{name}.toml"),
            format!("[[meshes]]\nobj = \"{name}\"\n"),
        );
        assert_bad_input(&d, &scene, &[], words);
    }
}

fn png(width: u32, height: u32) -> Vec<u8> {
    use image::ImageEncoder;
    let px = vec![200u8; (width * height * 4) as usize];
    let mut out = Vec::new();
    image::codecs::png::PngEncoder::new(&mut out)
        .write_image(&px, width, height, image::ExtendedColorType::Rgba8)
        .unwrap();
    out
}

#[test]
fn bad_textures() {
    let d = Dir::new();
    let scene = |img: &str| {
        format!("[materials.m]\nimage = \"{img}\"\n[[meshes]]\ncube = {{}}\nmaterial = \"m\"\n")
    };
    let missing = d.write("t1.toml", scene("absent.png"));
    assert_bad_input(&d, &missing, &[], &["absent.png"]);
    d.write(
        "corrupt.png",
        b"\x89PNG\r\n\x1a\n\x00\x00\x00\x0dIHDRgarbage",
    );
    let corrupt = d.write("t2.toml", scene("corrupt.png"));
    assert_bad_input(&d, &corrupt, &[], &["corrupt.png", "cannot decode"]);
    let mut big = png(8193, 2);
    big.truncate(120); // the header is enough: the size is refused before decoding
    d.write("big.png", big);
    let big = d.write("t3.toml", scene("big.png"));
    assert_bad_input(&d, &big, &[], &["big.png", "8193x2", "8192"]);
}

#[test]
fn bad_flags_and_outputs() {
    let d = Dir::new();
    assert_bad_input(&d, "plane", &["--width", "0"], &["--width", "'0'"]);
    assert_bad_input(&d, "plane", &["--width", "100000"], &["--width", "100000"]);
    assert_bad_input(&d, "plane", &["--filter", "sharp"], &["--filter", "sharp"]);
    assert_bad_input(&d, "plane", &["--ssaa", "0"], &["supersampling factor 0"]);
    assert_bad_input(&d, "plane", &["--max-aniso", "0"], &["--max-aniso", "'0'"]);
    assert_bad_input(&d, "plane", &["--cache", "16K,48,4"], &["--cache", "48"]);
    assert_bad_input(&d, "nonesuch", &[], &["nonesuch", "plane", "zoneplate"]);
    // An output path in a folder that does not exist: checked before rendering.
    let out = d.path("no/such/dir/x.png");
    let o = texrast(&[
        "render",
        "--scene",
        "plane",
        "--width",
        "32",
        "--height",
        "16",
        "--out",
        &out.to_string_lossy(),
    ]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(
        err.contains("no/such/dir") && err.contains("does not exist"),
        "{err}"
    );
    assert!(!out.exists());
    // Same for --stats.
    let o = texrast(&[
        "render",
        "--scene",
        "plane",
        "--width",
        "32",
        "--height",
        "16",
        "--out",
        &d.path("ok.png").to_string_lossy(),
        "--stats",
        &d.path("gone/s.json").to_string_lossy(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(!d.path("ok.png").exists());
    // An unknown subcommand or flag is a usage error: exit 2, one line.
    let o = texrast(&["render", "--no-such-flag"]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(stderr(&o).trim_end().lines().count(), 1, "{}", stderr(&o));
}

#[test]
fn scene_file_renders_and_flags_override_it() {
    let d = Dir::new();
    let out = d.path("look.png");
    let scene = examples().join("camera-look-at.toml");
    // The file says 800x600; only the height is given on the command line.
    let o = texrast(&[
        "render",
        "--scene",
        &scene.to_string_lossy(),
        "--height",
        "60",
        "--out",
        &out.to_string_lossy(),
        "--quiet",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        o.stdout.is_empty() && o.stderr.is_empty(),
        "--quiet printed something"
    );
    let img = image::open(&out).unwrap().to_rgba8();
    assert_eq!(img.dimensions(), (800, 60));
    // The background colour of the file is used.
    assert_eq!(img.get_pixel(0, 0).0, [26, 26, 38, 255]);
    assert_eq!(d.files(), ["look.png"]);
}

#[test]
fn json_prints_the_stats_on_stdout() {
    let d = Dir::new();
    let out = d.path("k.png");
    let o = texrast(&[
        "render",
        "--scene",
        "knot",
        "--width",
        "160",
        "--height",
        "90",
        "--json",
        "--filter",
        "nearest",
        "--out",
        &out.to_string_lossy(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("stdout is JSON");
    assert_eq!(v["scene"], "knot");
    assert_eq!(v["width"], 160);
    assert_eq!(v["filter"], "nearest");
    assert_eq!(v["triangles_in"], 4802);
    assert!(
        v["lookups"].as_u64().unwrap() > 0,
        "counters are on with --json"
    );
    assert!(out.exists());
}

#[test]
fn scenes_lists_every_builtin_with_a_description() {
    let o = texrast(&["scenes"]);
    assert_eq!(o.status.code(), Some(0));
    let text = String::from_utf8(o.stdout).unwrap();
    for name in [
        "plane",
        "sphere",
        "zoneplate",
        "jaggies",
        "moire",
        "curves",
        "knot",
    ] {
        let line = text
            .lines()
            .find(|l| l.split_whitespace().next() == Some(name))
            .unwrap_or_else(|| panic!("{name} not listed:\n{text}"));
        assert!(line.len() > name.len() + 20, "{line}");
    }
}

#[test]
fn info_reports_triangles_textures_and_needs() {
    let o = texrast(&["info", "knot"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(text.contains("4802 triangles"), "{text}");
    assert!(
        text.contains("256x128 texels, 9 mip levels, srgb"),
        "{text}"
    );
    assert!(text.contains("sRGB decode yes"), "{text}");
    let scene = examples().join("render-settings.toml");
    let o = texrast(&["info", &scene.to_string_lossy(), "--json", "--width", "100"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["width"], 100);
    assert_eq!(v["height"], 540);
    assert_eq!(v["needs"]["mipmaps"], true, "trilinear reads mip levels");
    assert_eq!(v["needs"]["antialiasing"], true);
    assert_eq!(v["materials"][0]["mip_levels"], 11);
    let o = texrast(&["info", "nope.toml"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn help_explains_every_option_with_its_default() {
    let o = texrast(&["--help"]);
    assert_eq!(o.status.code(), Some(0));
    let o = texrast(&["render", "--help"]);
    assert_eq!(o.status.code(), Some(0));
    let text = String::from_utf8(o.stdout).unwrap();
    for (flag, default) in [
        ("--scene", "[default: plane]"),
        ("--width", "[default: 1920]"),
        ("--height", "[default: 1080]"),
        ("--filter", "[default: feline]"),
        ("--cull", "[default: back]"),
        ("--out", "[default: texrast.png]"),
    ] {
        let at = text.find(flag).unwrap_or_else(|| panic!("{flag} missing"));
        let rest = &text[at..];
        let next = rest[2..].find("\n  -").map_or(rest.len(), |k| k + 2);
        assert!(rest[..next].contains(default), "{flag}: {}", &rest[..next]);
    }
    for flag in ["--threads", "--stats", "--quiet", "--json"] {
        assert!(text.contains(flag), "{flag} missing");
    }
    let o = texrast(&["info", "--help"]);
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(
        text.contains("--json") && text.contains("render.width"),
        "{text}"
    );
}

#[test]
fn scene_settings_apply_unless_the_flag_is_typed() {
    let d = Dir::new();
    let scene = d.write(
        "s.toml",
        "[render]\nwidth = 48\nheight = 32\nfilter = \"nearest\"\ncull = \"none\"\n\
         [[meshes]]\nplane = {}\n",
    );
    let run = |extra: &[&str]| -> serde_json::Value {
        let out = d.path("o.png");
        let mut args = vec!["render", "--scene", &scene, "--json"];
        args.extend_from_slice(extra);
        let out_s = out.to_string_lossy().into_owned();
        args.extend_from_slice(&["--out", &out_s]);
        let o = texrast(&args);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        serde_json::from_slice(&o.stdout).unwrap()
    };
    let v = run(&[]);
    assert_eq!(v["filter"], "nearest");
    assert_eq!(
        (v["width"].as_u64(), v["height"].as_u64()),
        (Some(48), Some(32))
    );
    let v = run(&["--filter", "bilinear", "--width", "20"]);
    assert_eq!(v["filter"], "bilinear");
    assert_eq!(
        (v["width"].as_u64(), v["height"].as_u64()),
        (Some(20), Some(32))
    );
    // The default of --filter (feline) does not count as typed.
    let v = run(&["--cull", "back"]);
    assert_eq!(v["filter"], "nearest");
}

#[test]
fn scene_anti_aliasing_applies_and_a_typed_mode_replaces_it() {
    let d = Dir::new();
    // The file sets every resolve parameter; only the chosen filter's apply.
    let scene = d.write(
        "aa.toml",
        "[render]\nwidth = 48\nheight = 32\nssaa = 2\njitter = 1.0\nseed = 7\nmsaa = 1\n\
         resolve = \"mitchell\"\nfilter_radius = 2.0\nmitchell_b = 0.5\nmitchell_c = 0.25\n\
         lanczos_a = 2\n[[meshes]]\nplane = {}\n",
    );
    let run = |extra: &[&str]| -> serde_json::Value {
        let out = d.path("o.png");
        let out_s = out.to_string_lossy().into_owned();
        let mut args = vec!["render", "--scene", &scene, "--json", "--out", &out_s];
        args.extend_from_slice(extra);
        let o = texrast(&args);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        serde_json::from_slice(&o.stdout).unwrap()
    };
    let v = run(&[]);
    let aa = v["aa"].as_str().unwrap_or_default().to_owned();
    assert!(
        aa.starts_with("ssaa2/") && aa.ends_with("/mitchell"),
        "{aa}"
    );
    // Typed MSAA replaces the file's SSAA (and its jitter).
    let v = run(&["--msaa", "4"]);
    assert_eq!(v["aa"], "msaa4/mitchell");
    // A typed resolve replaces the file's, and the file's Mitchell parameters drop out.
    let v = run(&["--resolve", "lanczos"]);
    let aa = v["aa"].as_str().unwrap_or_default().to_owned();
    assert!(aa.starts_with("ssaa2/") && aa.contains("lanczos"), "{aa}");
}

#[test]
fn per_material_sampler_settings_reach_the_texture_unit() {
    // A plane whose uv runs 0..3 (uv_scale), clamped to the border on both axes: the
    // texture (a solid colour) covers a third of each axis, the rest is the border.
    let d = Dir::new();
    let scene = d.write(
        "border.toml",
        "[render]\nwidth = 96\nheight = 96\ncull = \"none\"\n\
         [camera]\neye = [0.0, 0.0, 3.0]\ntarget = [0.0, 0.0, 0.0]\nfov_y = 60.0\n\
         [materials.m]\nprocedural = { kind = \"solid\", color = [1.0, 0.0, 0.0, 1.0] }\n\
         [materials.m.sampler]\nfilter = \"nearest\"\nwrap = \"clamp-to-border\"\n\
         border_color = \"opaque-white\"\n\
         [[meshes]]\nplane = { size = [4.0, 4.0], uv_scale = [3.0, 3.0] }\nmaterial = \"m\"\n\
         transform = { rotate = [90.0, 0.0, 0.0] }\n",
    );
    let out = d.path("b.png");
    let o = texrast(&["render", "--scene", &scene, "--out", &out.to_string_lossy()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(!stderr(&o).contains("not applied"), "{}", stderr(&o));
    let img = image::open(&out).unwrap().to_rgba8();
    let red = img.pixels().filter(|p| p.0 == [255, 0, 0, 255]).count();
    let white = img.pixels().filter(|p| p.0 == [255, 255, 255, 255]).count();
    assert!(red > 0 && white > 2 * red, "red {red}, white {white}");
}
