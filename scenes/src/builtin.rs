//! The two reference scenes of the peer benchmark, reproduced exactly.
//!
//! Every constant below is copied from the top of `shared/peers/llvmpipe_bench.py`
//! (functions `make_plane`, `make_sphere`, `look_at`, `perspective`, `scene_mvp`) and
//! the "Scene specification" section of `shared/peers/README.md`. Nothing here reads
//! those files.

use std::path::PathBuf;
use std::sync::Arc;

use glam::{DVec3, Vec2, Vec3};

use crate::color::Rgba;
use crate::primitive::uv_sphere;
use crate::procedural::{Checker, Procedural, Solid};
use crate::scene::{check_size, Camera, Material, Mesh, Scene, Vertex};
use crate::scene_file::{parse_scene, Files, SizeOverride};
use crate::settings::SceneRender;
use crate::{checker_texture, SceneError};

/// Vertical field of view, degrees (peer `FOVY_DEG`).
pub const FOVY_DEG: f64 = 60.0;
/// Near plane (peer `NEAR`).
pub const NEAR: f64 = 0.1;
/// Far plane (peer `FAR`).
pub const FAR: f64 = 1000.0;
/// Clear colour, RGBA8 bytes (peer `CLEAR_RGBA8`).
pub const CLEAR_RGBA8: [u8; 4] = [64, 128, 192, 255];
/// The peer's image size (`WIDTH`, `HEIGHT`).
pub const DEFAULT_WIDTH: u32 = 1920;
/// The peer's image size (`WIDTH`, `HEIGHT`).
pub const DEFAULT_HEIGHT: u32 = 1080;
/// Up vector of both cameras (peer `UP`).
pub const UP: [f64; 3] = [0.0, 1.0, 0.0];

/// Plane: x range (peer `PLANE_X`).
pub const PLANE_X: (f32, f32) = (-500.0, 500.0);
/// Plane: z range, near edge first (peer `PLANE_Z`).
pub const PLANE_Z: (f32, f32) = (0.0, -1000.0);
/// Plane: the texture repeats this many times in u and in v (peer `PLANE_UV_SCALE`).
pub const PLANE_UV_SCALE: f32 = 200.0;
/// Plane camera eye (peer `PLANE_EYE`).
pub const PLANE_EYE: [f64; 3] = [0.0, 1.0, 0.0];
/// Plane camera target (peer `PLANE_TARGET`).
pub const PLANE_TARGET: [f64; 3] = [0.0, 0.0, -20.0];

/// Sphere radius (peer `SPHERE_RADIUS`).
pub const SPHERE_RADIUS: f64 = 1.0;
/// Longitude segments around the y axis (peer `SPHERE_SLICES`).
pub const SPHERE_SLICES: u32 = 64;
/// Latitude segments, pole to pole (peer `SPHERE_STACKS`).
pub const SPHERE_STACKS: u32 = 32;
/// u runs 0..4 around the sphere (peer `SPHERE_U_REPEAT`).
pub const SPHERE_U_REPEAT: f64 = 4.0;
/// v runs 0..2 from the north pole to the south pole (peer `SPHERE_V_REPEAT`).
pub const SPHERE_V_REPEAT: f64 = 2.0;
/// Sphere camera eye (peer `MESH_EYE`).
pub const SPHERE_EYE: [f64; 3] = [0.0, 1.1, 1.9];
/// Sphere camera target (peer `MESH_TARGET`).
pub const SPHERE_TARGET: [f64; 3] = [0.0, 0.0, 0.0];

const NAMES: &[(&str, &str)] = &[
    (
        "plane",
        "ground quad 1000x1000 at y=0, texture repeated 200x, camera 1 unit above looking to the horizon (peer scene \"plane\")",
    ),
    (
        "sphere",
        "UV sphere, 64x32 segments, 3968 triangles, seen from above the equator (peer scene \"mesh\")",
    ),
    (
        "zoneplate",
        "radial chirp cos(k r²) (procedural, exact) on a plane seen at an angle: every frequency in one image",
    ),
    (
        "jaggies",
        "black slivers and edges at shallow slopes on white: the jagged boundaries of edge aliasing",
    ),
    (
        "moire",
        "fine stripes and an in-plane tilted checker on a ground plane: Moire patterns under regular sampling",
    ),
    (
        "curves",
        "thin curved lines on a plane at a grazing angle (the Feline paper's test): trilinear blurs them",
    ),
    (
        "knot",
        "textured OBJ mesh from scenes/assets (torus knot, 4800 triangles, map_Kd PNG + Kd base plate)",
    ),
];

/// Built-in scenes described by TOML files compiled into the program, with the files
/// they name (paths as written, relative to `scenes/builtin/`).
const TOML_SCENES: &[(&str, &str)] = &[
    ("zoneplate", include_str!("../builtin/zoneplate.toml")),
    ("moire", include_str!("../builtin/moire.toml")),
    ("curves", include_str!("../builtin/curves.toml")),
    ("knot", include_str!("../builtin/knot.toml")),
];

const EMBEDDED_FILES: &[(&str, &[u8])] = &[
    ("../assets/knot.obj", include_bytes!("../assets/knot.obj")),
    ("../assets/knot.mtl", include_bytes!("../assets/knot.mtl")),
    ("../assets/knot.png", include_bytes!("../assets/knot.png")),
];

/// The built-in scenes: `(name, one-line description)`.
pub fn builtin_names() -> &'static [(&'static str, &'static str)] {
    NAMES
}

/// Builds a built-in scene at `width` x `height` (the camera's aspect is
/// `width / height`; the peer uses 1920x1080). `"mesh"` (the peer's name) is accepted as
/// an alias of `"sphere"`.
pub fn builtin(name: &str, width: u32, height: u32) -> Result<Scene, SceneError> {
    if let Some((_, text)) = TOML_SCENES.iter().find(|(n, _)| *n == name) {
        let path = PathBuf::from(format!("<built-in {name}>"));
        return parse_scene(
            text,
            &path,
            name,
            Files::Embedded(EMBEDDED_FILES),
            SizeOverride {
                width: Some(width),
                height: Some(height),
            },
        );
    }
    let (scene_name, mesh, eye, target) = match name {
        "plane" => ("plane", plane_mesh(), PLANE_EYE, PLANE_TARGET),
        "sphere" | "mesh" => ("sphere", sphere_mesh(), SPHERE_EYE, SPHERE_TARGET),
        "jaggies" => return jaggies(width, height),
        _ => {
            return Err(SceneError::UnknownScene {
                name: name.to_string(),
                known: NAMES.iter().map(|(n, _)| n.to_string()).collect(),
            })
        }
    };
    check_size(width, height)?;
    // Peer: perspective(FOVY_DEG, WIDTH / HEIGHT, NEAR, FAR) with Python's true division.
    let aspect = f64::from(width) / f64::from(height);
    let camera = Camera::look_at_perspective(
        DVec3::from_array(eye),
        DVec3::from_array(target),
        DVec3::from_array(UP),
        FOVY_DEG,
        aspect,
        NEAR,
        FAR,
    );
    Ok(Scene {
        name: scene_name.to_string(),
        width,
        height,
        clear_rgba8: CLEAR_RGBA8,
        camera,
        meshes: vec![mesh],
        materials: vec![checker_material()],
        render: SceneRender::default(),
    })
}

/// `jaggies`: in the z = 0 plane, seen head-on from +z (the view spans about
/// 3.2 x 1.8 units at 16:9): a fan of 24 slivers 0.35° wide from the lower-left corner,
/// a large triangle with a nearly horizontal and a nearly vertical edge, and a thin bar
/// rising 1 unit in 17. Solid black on white.
fn jaggies(width: u32, height: u32) -> Result<Scene, SceneError> {
    check_size(width, height)?;
    let mut vertices = Vec::new();
    let mut indices = Vec::new();
    let mut tri = |a: [f64; 2], b: [f64; 2], c: [f64; 2]| {
        let base = vertices.len() as u32;
        for p in [a, b, c] {
            vertices.push(Vertex {
                position: Vec3::new(p[0] as f32, p[1] as f32, 0.0),
                uv: Vec2::splat(0.5),
            });
        }
        indices.extend_from_slice(&[base, base + 1, base + 2]);
    };
    let centre = [-1.5, -0.8];
    for k in 0..24 {
        let angle = (2.0 + f64::from(k) * 3.6_f64).to_radians();
        let half = 0.175_f64.to_radians();
        let len = 2.3;
        let ray = |a: f64| [centre[0] + len * a.cos(), centre[1] + len * a.sin()];
        tri(centre, ray(angle - half), ray(angle + half));
    }
    tri([0.2, 0.1], [1.55, 0.15], [0.25, 0.85]);
    let (x0, x1, y0, slope, thick) = (0.2, 1.55, -0.5, 1.0 / 17.0, 0.012);
    let y1 = y0 + (x1 - x0) * slope;
    tri([x0, y0], [x1, y1], [x1, y1 + thick]);
    tri([x0, y0], [x1, y1 + thick], [x0, y0 + thick]);
    let aspect = f64::from(width) / f64::from(height);
    let eye_z = 0.9 / 30f64.to_radians().tan();
    let camera = Camera::look_at_perspective(
        DVec3::new(0.0, 0.0, eye_z),
        DVec3::ZERO,
        DVec3::Y,
        60.0,
        aspect,
        0.1,
        10.0,
    );
    let black = Procedural::Solid(Solid {
        color: Rgba([0.0, 0.0, 0.0, 1.0]),
    });
    let texture = black.texture(1, 1)?;
    Ok(Scene {
        name: "jaggies".to_string(),
        width,
        height,
        clear_rgba8: [255, 255, 255, 255],
        camera,
        meshes: vec![Mesh {
            name: "slivers".to_string(),
            vertices,
            indices,
            material: 0,
        }],
        materials: vec![Material {
            procedural: Some(black),
            ..Material::new("black", Arc::new(texture))
        }],
        render: SceneRender::default(),
    })
}

/// The material of both built-in scenes: the checker, REPEAT in u and v.
pub fn checker_material() -> Material {
    Material {
        procedural: Some(Procedural::Checker(Checker::peer())),
        ..Material::new("checker", Arc::new(checker_texture()))
    }
}

/// The peer's `make_plane`: 4 vertices, triangles (0,1,2), (0,2,3), CCW seen from +y.
pub fn plane_mesh() -> Mesh {
    let (x0, x1) = PLANE_X;
    let (z0, z1) = PLANE_Z;
    let s = PLANE_UV_SCALE;
    let v = |x: f32, z: f32, u: f32, t: f32| Vertex {
        position: Vec3::new(x, 0.0, z),
        uv: Vec2::new(u, t),
    };
    Mesh {
        name: "plane".to_string(),
        vertices: vec![
            v(x0, z0, 0.0, 0.0),
            v(x1, z0, s, 0.0),
            v(x1, z1, s, s),
            v(x0, z1, 0.0, s),
        ],
        indices: vec![0, 1, 2, 0, 2, 3],
        material: 0,
    }
}

/// The peer's `make_sphere`: a 65x33 vertex grid (seam column and pole rows duplicated),
/// vertex `(i, j)` at index `j * 65 + i`, computed in f64 and rounded to f32 as numpy does.
pub fn sphere_mesh() -> Mesh {
    let (vertices, indices) = uv_sphere(
        SPHERE_RADIUS,
        SPHERE_SLICES,
        SPHERE_STACKS,
        SPHERE_U_REPEAT,
        SPHERE_V_REPEAT,
    );
    Mesh {
        name: "sphere".to_string(),
        vertices,
        indices,
        material: 0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{DVec4, Mat4};
    use sha2::{Digest, Sha256};
    use std::path::Path;

    /// The bytes the peer uploads: `verts.tobytes()` (x, y, z, u, v as little-endian f32).
    fn vertex_bytes(m: &Mesh) -> Vec<u8> {
        let mut out = Vec::new();
        for v in &m.vertices {
            for f in [v.position.x, v.position.y, v.position.z, v.uv.x, v.uv.y] {
                out.extend_from_slice(&f.to_le_bytes());
            }
        }
        out
    }

    fn index_bytes(m: &Mesh) -> Vec<u8> {
        m.indices.iter().flat_map(|i| i.to_le_bytes()).collect()
    }

    fn hex(bytes: &[u8]) -> String {
        Sha256::digest(bytes)
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect()
    }

    fn assert_rows(m: Mat4, rows: &[[f32; 4]; 4]) {
        for (r, row) in rows.iter().enumerate() {
            let got = m.row(r).to_array();
            for c in 0..4 {
                assert!(
                    (got[c] - row[c]).abs() <= 1e-6,
                    "P·V[{r}][{c}] = {} expected {}",
                    got[c],
                    row[c]
                );
            }
        }
    }

    #[test]
    fn plane_geometry_is_the_peers() {
        let s = builtin("plane", 1920, 1080).unwrap();
        assert_eq!(s.name, "plane");
        assert_eq!(s.meshes.len(), 1);
        let m = &s.meshes[0];
        assert_eq!(m.vertices.len(), 4);
        assert_eq!(m.triangle_count(), 2);
        let want = [
            (-500.0, 0.0, 0.0, 0.0, 0.0),
            (500.0, 0.0, 0.0, 200.0, 0.0),
            (500.0, 0.0, -1000.0, 200.0, 200.0),
            (-500.0, 0.0, -1000.0, 0.0, 200.0),
        ];
        for (v, w) in m.vertices.iter().zip(want) {
            assert_eq!(v.position, Vec3::new(w.0, w.1, w.2));
            assert_eq!(v.uv, Vec2::new(w.3, w.4));
        }
        assert_eq!(m.indices, vec![0, 1, 2, 0, 2, 3]);
        // CCW seen from +y (from the camera): normals point up.
        for [a, b, c] in m.triangles() {
            let (a, b, c) = (
                m.vertices[a as usize].position,
                m.vertices[b as usize].position,
                m.vertices[c as usize].position,
            );
            assert!((b - a).cross(c - a).y > 0.0);
        }
        // The same bytes as the peer's verts.tobytes() / idx.tobytes() (hashes computed
        // from the peer's make_plane formulas with CPython's struct.pack('<5f', ...)).
        assert_eq!(
            hex(&vertex_bytes(m)),
            "7cb9c023610ab5ed0f511726c4b79aee96b0eab87721bcc6138b212c6945b660"
        );
        assert_eq!(
            hex(&index_bytes(m)),
            "fe78c65211dd0b56a97024fb61111e686ef1fe054aa132ba58e2891ac496f1ee"
        );
    }

    #[test]
    fn plane_matrix_is_the_peers() {
        let s = builtin("plane", 1920, 1080).unwrap();
        // P·V printed in shared/peers/README.md, row-major.
        assert_rows(
            s.camera.view_proj_f32(),
            &[
                [0.9742786, 0.0, 0.0, 0.0],
                [0.0, 1.7298898, -0.0864945, -1.7298898],
                [0.0, -0.0499476, -0.9989521, -0.1500724],
                [0.0, -0.0499376, -0.9987523, 0.0499376],
            ],
        );
        // Landmark from the README: ground point (0,0,-10) lands at image (960, 586.53).
        let p = s.camera.view_proj() * DVec4::new(0.0, 0.0, -10.0, 1.0);
        let (x, y) = (p.x / p.w, p.y / p.w);
        assert!(((x + 1.0) * 960.0 - 960.0).abs() < 1e-6);
        assert!(((1.0 - y) * 540.0 - 586.53).abs() < 0.01);
        assert!((s.camera.eye() - DVec3::new(0.0, 1.0, 0.0)).length() < 1e-12);
    }

    #[test]
    fn sphere_geometry_is_the_peers() {
        let s = builtin("sphere", 1920, 1080).unwrap();
        assert_eq!(s.name, "sphere");
        let m = &s.meshes[0];
        assert_eq!(m.vertices.len(), 2145);
        assert_eq!(m.triangle_count(), 3968);
        // Bit-exact against the peer's float32 arrays (hashes of the bytes computed by
        // the peer's make_sphere formulas in CPython, f64 math then struct.pack('<5f')).
        assert_eq!(
            hex(&vertex_bytes(m)),
            "f111fb20b5c56d3e3473cc9131ac820ecf79dceb4424938c4c7818883f71a7c4"
        );
        assert_eq!(
            hex(&index_bytes(m)),
            "db8b87e0970c74f21c9a39115795f5a6f9032414a7737d417f8e5cbf1a30b24f"
        );
        // Spot values from the same computation.
        let v = m.vertices[66]; // (i, j) = (1, 1)
        assert_eq!(
            v.position,
            Vec3::new(-0.009_607_36, 0.995_184_7, -0.097_545_16)
        );
        assert_eq!(v.uv, Vec2::new(0.0625, 0.0625));
        assert_eq!(m.vertices[0].position, Vec3::new(-0.0, 1.0, -0.0));
        assert!(m.vertices[0].position.x.is_sign_negative());
    }

    #[test]
    fn sphere_grid_positions_and_uvs() {
        let m = sphere_mesh();
        for j in 0..=32u32 {
            for i in 0..=64u32 {
                let v = m.vertices[(j * 65 + i) as usize];
                let t = std::f64::consts::PI * f64::from(j) / 32.0;
                let p = 2.0 * std::f64::consts::PI * f64::from(i) / 64.0;
                let want = DVec3::new(-t.sin() * p.sin(), t.cos(), -t.sin() * p.cos());
                assert!((v.position.as_dvec3() - want).length() < 1e-7);
                assert!((v.position.length() - 1.0).abs() < 1e-6);
                assert_eq!(
                    v.uv,
                    Vec2::new(4.0 * i as f32 / 64.0, 2.0 * j as f32 / 32.0)
                );
            }
        }
        let (lo, hi) = m.vertices.iter().fold(
            (Vec2::splat(f32::MAX), Vec2::splat(f32::MIN)),
            |(lo, hi), v| (lo.min(v.uv), hi.max(v.uv)),
        );
        assert_eq!((lo, hi), (Vec2::ZERO, Vec2::new(4.0, 2.0)));
        // The meridian facing the camera (+z) is u = 2 (phi = pi), at vertex i = 32.
        let eq = m.vertices[(16 * 65 + 32) as usize];
        assert!(eq.position.z > 0.99 && eq.uv.x == 2.0);
    }

    #[test]
    fn sphere_triangles_ccw_from_outside_and_in_order() {
        let m = sphere_mesh();
        let mut n = 0;
        for [a, b, c] in m.triangles() {
            let p = |k: u32| m.vertices[k as usize].position.as_dvec3();
            let (a, b, c) = (p(a), p(b), p(c));
            let normal = (b - a).cross(c - a);
            let centroid = (a + b + c) / 3.0;
            assert!(
                normal.dot(centroid) > 0.0,
                "triangle {n} not CCW from outside"
            );
            n += 1;
        }
        assert_eq!(n, 3968);
        // First triangles: j = 0 emits only (a,b,c); j = 1 starts with (a,b,c), (a,c,d).
        assert_eq!(&m.indices[..3], &[0, 65, 66]);
        assert_eq!(&m.indices[3..6], &[1, 66, 67]);
        let j1 = 64 * 3;
        assert_eq!(&m.indices[j1..j1 + 6], &[65, 130, 131, 65, 131, 66]);
        // Last triangle: j = 31, i = 63 emits only (a,c,d).
        let a = 31 * 65 + 63;
        assert_eq!(&m.indices[m.indices.len() - 3..], &[a, a + 65 + 1, a + 1]);
        assert!(m.validate(Path::new("")).is_ok());
    }

    #[test]
    fn sphere_matrix_is_the_peers() {
        let s = builtin("sphere", 1920, 1080).unwrap();
        assert_rows(
            s.camera.view_proj_f32(),
            &[
                [0.9742786, 0.0, 0.0, 0.0],
                [0.0, 1.4989623, -0.8678203, 0.0],
                [0.0, -0.5011365, -0.8655994, 1.995869],
                [0.0, -0.5010363, -0.8654263, 2.1954498],
            ],
        );
        // Landmarks: the centre projects to the image centre, the north pole to y = 62.29.
        let vp = s.camera.view_proj();
        let c = vp * DVec4::new(0.0, 0.0, 0.0, 1.0);
        assert!((c.x / c.w).abs() < 1e-12 && (c.y / c.w).abs() < 1e-12);
        let n = vp * DVec4::new(0.0, 1.0, 0.0, 1.0);
        assert!(((1.0 - n.y / n.w) * 540.0 - 62.29).abs() < 0.01);
    }

    #[test]
    fn both_scenes_share_settings() {
        for name in ["plane", "sphere"] {
            let s = builtin(name, 1920, 1080).unwrap();
            assert_eq!((s.width, s.height), (1920, 1080));
            assert_eq!(s.clear_rgba8, [64, 128, 192, 255]);
            assert_eq!(s.materials.len(), 1);
            let mat = &s.materials[0];
            assert!(matches!(mat.wrap, texunit::Wrap::Repeat));
            assert_eq!((mat.texture.width(), mat.texture.height()), (1024, 1024));
            assert_eq!(hex(mat.texture.as_bytes()), crate::checker::CHECKER_SHA256);
            assert!(s.meshes.iter().all(|m| m.material == 0));
            assert!(s.validate().is_ok());
            let p = s.camera.proj;
            assert!((p.x_axis.x - 0.9742786).abs() < 1e-7);
            // Debug output names the texture size but never dumps texels.
            let dbg = format!("{mat:?}");
            assert!(dbg.contains("1024x1024") && dbg.len() < 600, "{dbg}");
        }
    }

    #[test]
    fn aspect_follows_the_size() {
        let s = builtin("plane", 800, 800).unwrap();
        assert!((s.camera.proj.x_axis.x - s.camera.proj.y_axis.y).abs() < 1e-12);
        let s = builtin("sphere", 1000, 500).unwrap();
        assert!((s.camera.proj.x_axis.x * 2.0 - s.camera.proj.y_axis.y).abs() < 1e-12);
        let alias = builtin("mesh", 1920, 1080).unwrap();
        assert_eq!(alias.name, "sphere");
        assert_eq!(alias.meshes, builtin("sphere", 1920, 1080).unwrap().meshes);
    }

    #[test]
    fn unknown_scene_lists_known_names() {
        match builtin("teapot", 640, 480) {
            Err(SceneError::UnknownScene { name, known }) => {
                assert_eq!(name, "teapot");
                assert_eq!(
                    known,
                    NAMES.iter().map(|(n, _)| n.to_string()).collect::<Vec<_>>()
                );
            }
            other => panic!("expected UnknownScene, got {other:?}"),
        }
        let msg = builtin("teapot", 640, 480).unwrap_err().to_string();
        assert!(msg.contains("teapot") && msg.contains("plane") && msg.contains("sphere"));
    }

    #[test]
    fn bad_sizes_are_rejected() {
        for (w, h) in [(0, 1080), (1920, 0), (16385, 100), (100, 20000)] {
            assert!(matches!(
                builtin("plane", w, h),
                Err(SceneError::BadSize { width, height }) if (width, height) == (w, h)
            ));
        }
        assert!(builtin("plane", 16384, 1).is_ok());
    }

    #[test]
    fn names_have_descriptions() {
        let names = builtin_names();
        let list: Vec<&str> = names.iter().map(|(n, _)| *n).collect();
        assert_eq!(
            list,
            [
                "plane",
                "sphere",
                "zoneplate",
                "jaggies",
                "moire",
                "curves",
                "knot"
            ]
        );
        assert!(names
            .iter()
            .all(|(_, d)| !d.is_empty() && !d.contains('\n')));
    }

    /// Fraction of the vertices that land inside the view (in front of the camera, NDC
    /// x and y within ±1).
    fn visible_fraction(s: &Scene) -> f64 {
        let vp = s.camera.view_proj();
        let (mut inside, mut n) = (0usize, 0usize);
        for m in &s.meshes {
            for v in &m.vertices {
                let p = v.position.as_dvec3();
                let q = vp * DVec4::new(p.x, p.y, p.z, 1.0);
                n += 1;
                if q.w > 0.0 && (q.x / q.w).abs() <= 1.0 && (q.y / q.w).abs() <= 1.0 {
                    inside += 1;
                }
            }
        }
        inside as f64 / n as f64
    }

    #[test]
    fn every_builtin_builds_and_is_in_view() {
        for (name, _) in builtin_names() {
            let s = builtin(name, 640, 360).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(s.name, *name);
            assert_eq!((s.width, s.height), (640, 360));
            assert!(s.validate().is_ok(), "{name}");
            assert!(s.triangle_count() > 0, "{name}");
            assert!(
                visible_fraction(&s) > 0.2,
                "{name}: {}",
                visible_fraction(&s)
            );
        }
    }

    #[test]
    fn aliasing_scenes_use_exact_procedural_textures() {
        let z = builtin("zoneplate", 640, 360).unwrap();
        let m = &z.materials[z.meshes[0].material];
        let p = m.procedural.as_ref().unwrap();
        assert!(matches!(p, Procedural::ZonePlate(_)));
        assert_eq!(m.texture.width(), 1024);
        // The rasterised texture is the continuous signal at texel centres.
        let c = crate::color::unit_to_byte;
        assert_eq!(
            m.texture.texel(700, 300),
            p.eval(700.5 / 1024.0, 300.5 / 1024.0).map(c)
        );
        let moire = builtin("moire", 640, 360).unwrap();
        let kinds: Vec<&str> = moire
            .meshes
            .iter()
            .map(|mesh| {
                moire.materials[mesh.material]
                    .procedural
                    .as_ref()
                    .unwrap()
                    .kind()
            })
            .collect();
        assert_eq!(kinds, ["stripes", "checker"]);
        let curves = builtin("curves", 640, 360).unwrap();
        assert_eq!(
            curves.materials[0]
                .procedural
                .as_ref()
                .map(Procedural::kind),
            Some("curves")
        );
        // jaggies: thin triangles (area / longest edge² small) and white background.
        let j = builtin("jaggies", 640, 360).unwrap();
        assert_eq!(j.clear_rgba8, [255; 4]);
        let m = &j.meshes[0];
        let thin = m
            .triangles()
            .filter(|[a, b, c]| {
                let p = |k: u32| m.vertices[k as usize].position;
                let (a, b, c) = (p(*a), p(*b), p(*c));
                let area = (b - a).cross(c - a).length() * 0.5;
                let longest = (b - a).length().max((c - b).length()).max((a - c).length());
                area / (longest * longest) < 0.01
            })
            .count();
        assert!(thin >= 24, "{thin}");
    }

    #[test]
    fn knot_is_a_textured_obj_with_two_materials() {
        let s = builtin("knot", 640, 360).unwrap();
        assert_eq!(s.meshes.len(), 2);
        assert_eq!(s.meshes[0].name, "knot");
        assert_eq!(s.meshes[0].triangle_count(), 4800);
        assert!(s.triangle_count() > 4000);
        let knot = &s.materials[s.meshes[0].material];
        assert_eq!(knot.name, "knot");
        assert_eq!(knot.color_space, crate::ColorSpace::Srgb);
        assert_eq!(knot.texture.format(), texunit::Format::Rgba8Srgb);
        assert_eq!((knot.texture.width(), knot.texture.height()), (256, 128));
        assert_eq!(
            knot.texture.texel(3, 40),
            crate::knot_asset::knot_texel(3, 40)
        );
        let base = &s.materials[s.meshes[1].material];
        assert_eq!(base.name, "base");
        assert_eq!(base.texture.texel(0, 0), [89, 84, 77, 255]);
        // v was flipped once: the OBJ writes vt v = 1 - t.
        let v = s.meshes[0]
            .vertices
            .iter()
            .map(|v| v.uv.y)
            .fold(0.0, f32::max);
        assert!((v - 1.0).abs() < 1e-6);
        // The same scene file loads from disk, with the same result.
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("builtin/knot.toml");
        let disk = crate::load_scene_file(
            &dir,
            SizeOverride {
                width: Some(640),
                height: Some(360),
            },
        )
        .unwrap();
        assert_eq!(disk.meshes, s.meshes);
        assert!(disk.materials[0].texture == knot.texture);
    }

    #[test]
    fn committed_knot_assets_are_the_generators_output() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets");
        let read = |f: &str| std::fs::read(dir.join(f)).unwrap();
        assert!(read("knot.obj") == crate::knot_asset::knot_obj().into_bytes());
        assert!(read("knot.mtl") == crate::knot_asset::knot_mtl().into_bytes());
        let png = image::load_from_memory(&read("knot.png"))
            .unwrap()
            .to_rgba8();
        let (w, h) = crate::knot_asset::KNOT_TEXTURE;
        assert_eq!(png.dimensions(), (w, h));
        for (x, y, p) in png.enumerate_pixels() {
            assert_eq!(p.0, crate::knot_asset::knot_texel(x, y));
        }
        let total: u64 = ["knot.obj", "knot.mtl", "knot.png"]
            .iter()
            .map(|f| read(f).len() as u64)
            .sum();
        assert!(total < 1 << 20, "assets are {total} bytes");
        // The tube faces outward: each triangle's normal points away from the centre line.
        let s = builtin("knot", 64, 64).unwrap();
        let m = &s.meshes[0];
        let line: Vec<DVec3> = (0..2000)
            .map(|k| {
                let a = std::f64::consts::TAU * f64::from(k) / 2000.0;
                let r = 2.0 + (3.0 * a).cos();
                DVec3::new(r * (2.0 * a).cos(), (3.0 * a).sin(), r * (2.0 * a).sin())
            })
            .collect();
        for [a, b, c] in m.triangles() {
            let p = |k: u32| m.vertices[k as usize].position.as_dvec3();
            let (a, b, c) = (p(a), p(b), p(c));
            let centroid = (a + b + c) / 3.0;
            let near = line
                .iter()
                .min_by(|x, y| {
                    (**x - centroid)
                        .length_squared()
                        .total_cmp(&(**y - centroid).length_squared())
                })
                .unwrap();
            assert!((b - a).cross(c - a).dot(centroid - *near) > 0.0);
        }
    }
}
