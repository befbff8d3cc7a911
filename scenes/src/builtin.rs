//! The two reference scenes of the peer benchmark, reproduced exactly.
//!
//! Every constant below is copied from the top of `shared/peers/llvmpipe_bench.py`
//! (functions `make_plane`, `make_sphere`, `look_at`, `perspective`, `scene_mvp`) and
//! the "Scene specification" section of `shared/peers/README.md`. Nothing here reads
//! those files.

use std::sync::Arc;

use glam::{DVec3, Vec2, Vec3};

use crate::scene::{check_size, Camera, Material, Mesh, Scene, Vertex};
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
];

/// The built-in scenes: `(name, one-line description)`.
pub fn builtin_names() -> &'static [(&'static str, &'static str)] {
    NAMES
}

/// Builds a built-in scene at `width` x `height` (the camera's aspect is
/// `width / height`; the peer uses 1920x1080). `"mesh"` (the peer's name) is accepted as
/// an alias of `"sphere"`.
pub fn builtin(name: &str, width: u32, height: u32) -> Result<Scene, SceneError> {
    let (scene_name, mesh, eye, target) = match name {
        "plane" => ("plane", plane_mesh(), PLANE_EYE, PLANE_TARGET),
        "sphere" | "mesh" => ("sphere", sphere_mesh(), SPHERE_EYE, SPHERE_TARGET),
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
    })
}

/// The material of both built-in scenes: the checker, REPEAT in u and v.
pub fn checker_material() -> Material {
    Material {
        name: "checker".to_string(),
        texture: Arc::new(checker_texture()),
        wrap: texunit::Wrap::Repeat,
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
    let mut vertices = Vec::with_capacity(((SPHERE_SLICES + 1) * (SPHERE_STACKS + 1)) as usize);
    for j in 0..=SPHERE_STACKS {
        // Same operation order as the Python: math.pi * j / SPHERE_STACKS.
        let theta = std::f64::consts::PI * f64::from(j) / f64::from(SPHERE_STACKS);
        for i in 0..=SPHERE_SLICES {
            let phi = 2.0 * std::f64::consts::PI * f64::from(i) / f64::from(SPHERE_SLICES);
            let x = -SPHERE_RADIUS * theta.sin() * phi.sin();
            let y = SPHERE_RADIUS * theta.cos();
            let z = -SPHERE_RADIUS * theta.sin() * phi.cos();
            let u = SPHERE_U_REPEAT * f64::from(i) / f64::from(SPHERE_SLICES);
            let v = SPHERE_V_REPEAT * f64::from(j) / f64::from(SPHERE_STACKS);
            vertices.push(Vertex {
                position: Vec3::new(x as f32, y as f32, z as f32),
                uv: Vec2::new(u as f32, v as f32),
            });
        }
    }
    let vid = |i: u32, j: u32| j * (SPHERE_SLICES + 1) + i;
    let mut indices = Vec::with_capacity((SPHERE_SLICES * (2 * SPHERE_STACKS - 2) * 3) as usize);
    for j in 0..SPHERE_STACKS {
        for i in 0..SPHERE_SLICES {
            let (a, b, c, d) = (vid(i, j), vid(i, j + 1), vid(i + 1, j + 1), vid(i + 1, j));
            if j != SPHERE_STACKS - 1 {
                // (a,b,c) is degenerate at the south pole
                indices.extend_from_slice(&[a, b, c]);
            }
            if j != 0 {
                // (a,c,d) is degenerate at the north pole
                indices.extend_from_slice(&[a, c, d]);
            }
        }
    }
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
        for (name, _) in builtin_names() {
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
            assert!(dbg.contains("1024x1024") && dbg.len() < 200, "{dbg}");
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
                assert_eq!(known, vec!["plane".to_string(), "sphere".to_string()]);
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
        assert_eq!(names.len(), 2);
        assert_eq!(names[0].0, "plane");
        assert_eq!(names[1].0, "sphere");
        assert!(names
            .iter()
            .all(|(_, d)| !d.is_empty() && !d.contains('\n')));
    }
}
