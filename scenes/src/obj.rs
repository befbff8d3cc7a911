//! Wavefront OBJ loading (through `tobj`) and a scene around a loaded mesh.

use std::path::Path;

use glam::{DVec3, Vec2, Vec3};

use crate::builtin::CLEAR_RGBA8;
use crate::scene::{check_size, Camera, Mesh, Scene, Vertex};
use crate::uv_projection::UvProjection;
use crate::SceneError;

/// Vertical field of view of [`obj_scene`]'s camera, degrees.
pub const OBJ_FOVY_DEG: f64 = 60.0;
/// Elevation of [`obj_scene`]'s camera above the box centre, degrees (seen from +z).
pub const OBJ_ELEVATION_DEG: f64 = 20.0;

/// What [`parse_obj`] returns: the meshes, the MTL materials they refer to, and for
/// each mesh the index of its material in `materials` (`None`: no `usemtl`, or a name
/// the material libraries do not define).
#[derive(Clone, Debug, Default)]
pub struct ObjData {
    /// The meshes; their [`Mesh::material`] is 0 (the caller assigns materials).
    pub meshes: Vec<Mesh>,
    /// The materials of the file's `mtllib`s.
    pub materials: Vec<ObjMaterial>,
    /// Per mesh: index into `materials`.
    pub mesh_materials: Vec<Option<usize>>,
}

/// The part of an MTL material texrast uses.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjMaterial {
    /// `newmtl` name.
    pub name: String,
    /// `map_Kd`, as written in the MTL file (relative to the OBJ file's folder).
    pub diffuse_map: Option<String>,
    /// `Kd`.
    pub diffuse: Option<[f32; 3]>,
}

/// Loads every object/group of an OBJ file as a triangle mesh (polygons are fanned
/// into triangles, each distinct `v/vt/vn` triple becomes one vertex).
///
/// The OBJ `vt` v coordinate is flipped once here, `uv.y = 1 - v`: OBJ puts v = 0 at the
/// bottom of the image, while texrast's t = 0 is texel row 0 (the top row of an image file).
/// Materials (`mtllib`/`usemtl`) are ignored: every mesh gets material 0.
///
/// Errors: the file cannot be read ([`SceneError::Io`]); it does not parse, a face index
/// is out of range, or it has no triangle faces ([`SceneError::Obj`]); a mesh lacks `vt` on
/// some face vertex ([`SceneError::MissingUvs`]); a position or uv is NaN/infinite
/// ([`SceneError::InvalidMesh`]).
pub fn load_obj(path: &Path) -> Result<Vec<Mesh>, SceneError> {
    let bytes = read(path)?;
    parse_obj(&bytes, path, None, |_| Ok(Default::default())).map(|d| d.meshes)
}

/// Loads an OBJ file and the MTL files it names (`mtllib`, relative to the OBJ file's
/// folder). Meshes without texture coordinates get them from `projection` when it is
/// given, and are an error ([`SceneError::MissingUvs`]) otherwise. A missing or broken
/// MTL file is an error naming it.
pub fn load_obj_with_materials(
    path: &Path,
    projection: Option<UvProjection>,
) -> Result<ObjData, SceneError> {
    let bytes = read(path)?;
    let dir = path.parent().unwrap_or(Path::new("")).to_path_buf();
    parse_obj(&bytes, path, projection, |mtl| {
        let file = dir.join(mtl);
        match std::fs::read(&file) {
            Ok(b) => Ok(b),
            Err(e) => Err(format!(
                "cannot read material library {}: {e}",
                file.display()
            )),
        }
    })
}

fn read(path: &Path) -> Result<Vec<u8>, SceneError> {
    std::fs::read(path).map_err(|source| SceneError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Parses OBJ text. `path` names the file in messages; `mtl` returns the bytes of a
/// material library named by `mtllib` (or a message why it cannot). See
/// [`load_obj_with_materials`].
pub fn parse_obj(
    bytes: &[u8],
    path: &Path,
    projection: Option<UvProjection>,
    mtl: impl FnMut(&Path) -> Result<Vec<u8>, String>,
) -> Result<ObjData, SceneError> {
    let obj_err = |message: String| SceneError::Obj {
        path: path.to_path_buf(),
        message,
    };
    let text = std::str::from_utf8(bytes).map_err(|e| obj_err(format!("not UTF-8 text ({e})")))?;
    // tobj does its own bounds checks, but some out-of-range relative or huge indices
    // overflow its index arithmetic (a panic in debug builds): check every face first,
    // with line numbers.
    check_face_indices(text).map_err(obj_err)?;

    let options = tobj::LoadOptions {
        single_index: true,
        triangulate: true,
        ignore_points: true,
        ignore_lines: true,
    };
    let mut reader = std::io::Cursor::new(text.as_bytes());
    // tobj's material loader is a `Fn`: keep the caller's loader and the first failure
    // in cells.
    let mtl = std::cell::RefCell::new(mtl);
    let mtl_error: std::cell::RefCell<Option<String>> = std::cell::RefCell::new(None);
    let loaded = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        tobj::load_obj_buf(&mut reader, &options, |name| {
            let bytes = (mtl.borrow_mut())(name);
            let mut first = mtl_error.borrow_mut();
            match bytes {
                Ok(b) => tobj::load_mtl_buf(&mut std::io::Cursor::new(b)).inspect_err(|e| {
                    first.get_or_insert(format!("material library {}: {e}", name.display()));
                }),
                Err(message) => {
                    first.get_or_insert(message);
                    Err(tobj::LoadError::OpenFileFailed)
                }
            }
        })
    }))
    .map_err(|_| obj_err("the OBJ parser failed on this file".to_string()))?;
    let (models, materials) = loaded.map_err(|e| obj_err(e.to_string()))?;
    if let Some(message) = mtl_error.into_inner() {
        return Err(obj_err(message));
    }
    let materials: Vec<ObjMaterial> = materials
        .unwrap_or_default()
        .into_iter()
        .map(|m| ObjMaterial {
            name: m.name,
            diffuse_map: m.diffuse_texture,
            diffuse: m.diffuse,
        })
        .collect();

    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "mesh".to_string());
    let mut data = ObjData::default();
    for (k, model) in models.into_iter().enumerate() {
        let m = model.mesh;
        if m.indices.is_empty() {
            continue; // e.g. a group with only points or lines, or only vertex data
        }
        let name = if model.name.is_empty() || model.name == "unnamed_object" {
            format!("{stem}#{k}")
        } else {
            model.name
        };
        let n = m.positions.len() / 3;
        let has_uvs = !m.texcoords.is_empty() && m.texcoords.len() == 2 * n;
        let positions = m
            .positions
            .chunks_exact(3)
            .map(|p| Vec3::new(p[0], p[1], p[2]));
        let vertices: Vec<Vertex> = if has_uvs {
            positions
                .zip(m.texcoords.chunks_exact(2))
                .map(|(position, t)| Vertex {
                    position,
                    uv: Vec2::new(t[0], 1.0 - t[1]),
                })
                .collect()
        } else if projection.is_some() {
            positions
                .map(|position| Vertex {
                    position,
                    uv: Vec2::ZERO,
                })
                .collect()
        } else {
            return Err(SceneError::MissingUvs {
                path: path.to_path_buf(),
                mesh: name,
            });
        };
        let mut mesh = Mesh {
            name,
            vertices,
            indices: m.indices,
            material: 0,
        };
        mesh.validate(path)?;
        if let (false, Some(p)) = (has_uvs, projection) {
            p.apply(&mut mesh);
        }
        data.meshes.push(mesh);
        data.mesh_materials
            .push(m.material_id.filter(|&i| i < materials.len()));
    }
    if data.meshes.is_empty() {
        return Err(obj_err(
            "no triangle faces (`f` lines with 3 or more vertices)".to_string(),
        ));
    }
    data.materials = materials;
    Ok(data)
}

/// Checks every `f` line: at least 3 vertices, each `v`, `v/vt`, `v//vn` or `v/vt/vn` with
/// 1-based (or negative, relative) indices that refer to data defined above the line.
fn check_face_indices(text: &str) -> Result<(), String> {
    let (mut nv, mut nvt, mut nvn) = (0usize, 0usize, 0usize);
    for (lineno, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => nv += 1,
            Some("vt") => nvt += 1,
            Some("vn") => nvn += 1,
            Some("f") => {
                let line_no = lineno + 1;
                let mut count = 0;
                for word in words {
                    count += 1;
                    let parts: Vec<&str> = word.split('/').collect();
                    if parts.len() > 3 || parts[0].is_empty() {
                        return Err(format!("line {line_no}: bad face vertex {word:?}"));
                    }
                    let kinds = [
                        ("position", nv),
                        ("texture coordinate", nvt),
                        ("normal", nvn),
                    ];
                    for (part, (kind, have)) in parts.iter().zip(kinds) {
                        if part.is_empty() {
                            continue;
                        }
                        let idx: i64 = part.parse().map_err(|_| {
                            format!("line {line_no}: bad face index {part:?} in {word:?}")
                        })?;
                        let ok = match idx {
                            0 => false,
                            i if i > 0 => (i as u64) <= have as u64,
                            i => i.unsigned_abs() <= have as u64,
                        };
                        if !ok {
                            return Err(format!(
                                "line {line_no}: face {kind} index {idx} is out of range \
                                 ({have} {kind}s defined before this line)"
                            ));
                        }
                    }
                }
                if count < 3 {
                    return Err(format!(
                        "line {line_no}: a face needs at least 3 vertices, found {count}"
                    ));
                }
            }
            _ => {}
        }
    }
    Ok(())
}

/// A scene around the meshes of an OBJ file: the camera looks at the centre of the
/// bounding box from +z, [`OBJ_ELEVATION_DEG`] above, far enough for the box's bounding
/// sphere to fit the view (fovy [`OBJ_FOVY_DEG`], aspect `width / height`), near/far
/// planes from the box. Texture: [`checker_texture`] with REPEAT; clear colour
/// (64, 128, 192, 255).
pub fn obj_scene(path: &Path, width: u32, height: u32) -> Result<Scene, SceneError> {
    check_size(width, height)?;
    let meshes = load_obj(path)?;
    let aspect = f64::from(width) / f64::from(height);
    let camera = fit_camera(&meshes, aspect).ok_or_else(|| SceneError::InvalidMesh {
        path: path.to_path_buf(),
        mesh: meshes[0].name.clone(),
        message: "bounding box is too large to frame".to_string(),
    })?;
    let name = path
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| path.display().to_string());
    Ok(Scene {
        name,
        width,
        height,
        clear_rgba8: CLEAR_RGBA8,
        camera,
        meshes,
        materials: vec![crate::builtin::checker_material()],
        render: crate::settings::SceneRender::default(),
    })
}

/// Bounding box (min, max) over the vertices that triangles use, in f64.
pub fn bounding_box(meshes: &[Mesh]) -> Option<(DVec3, DVec3)> {
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    let mut any = false;
    for m in meshes {
        for &i in &m.indices {
            let p = m.vertices.get(i as usize)?.position.as_dvec3();
            lo = lo.min(p);
            hi = hi.max(p);
            any = true;
        }
    }
    any.then_some((lo, hi))
}

pub(crate) fn fit_camera(meshes: &[Mesh], aspect: f64) -> Option<Camera> {
    let (lo, hi) = bounding_box(meshes)?;
    let centre = (lo + hi) * 0.5;
    let mut radius = (hi - lo).length() * 0.5;
    if !radius.is_finite() || !centre.is_finite() {
        return None;
    }
    if radius <= 0.0 {
        // A single point: any small sphere around it.
        radius = (centre.abs().max_element() * 1e-3).max(1e-3);
    }
    let half_fovy = OBJ_FOVY_DEG.to_radians() * 0.5;
    let half_fovx = (half_fovy.tan() * aspect).atan();
    let half = half_fovy.min(half_fovx);
    // 5 % margin around the bounding sphere.
    let distance = radius / half.sin() * 1.05;
    let elev = OBJ_ELEVATION_DEG.to_radians();
    let dir = DVec3::new(0.0, elev.sin(), elev.cos());
    let eye = centre + dir * distance;
    let near = ((distance - radius) * 0.5).max(distance * 1e-4);
    let far = (distance + radius) * 1.5;
    if !eye.is_finite() || !far.is_finite() {
        return None;
    }
    Some(Camera::look_at_perspective(
        eye,
        centre,
        DVec3::Y,
        OBJ_FOVY_DEG,
        aspect,
        near,
        far,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec4;
    use std::sync::atomic::{AtomicUsize, Ordering};

    /// A fresh directory under the system temp dir, removed on drop.
    struct TempDir(std::path::PathBuf);

    impl TempDir {
        fn new(tag: &str) -> TempDir {
            static N: AtomicUsize = AtomicUsize::new(0);
            let dir = std::env::temp_dir().join(format!(
                "texrast-scenes-{}-{}-{}",
                std::process::id(),
                tag,
                N.fetch_add(1, Ordering::Relaxed)
            ));
            std::fs::create_dir_all(&dir).unwrap();
            TempDir(dir)
        }

        fn write(&self, name: &str, text: &str) -> std::path::PathBuf {
            let p = self.0.join(name);
            std::fs::write(&p, text).unwrap();
            p
        }
    }

    impl Drop for TempDir {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }

    const QUAD: &str = "\
# unit quad in the z = 0 plane, facing +z
o quad
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
vt 0 0
vt 1 0
vt 1 1
vt 0 1
f 1/1 2/2 3/3 4/4
";

    fn load_text(tag: &str, text: &str) -> Result<Vec<Mesh>, SceneError> {
        let dir = TempDir::new(tag);
        let p = dir.write("m.obj", text);
        load_obj(&p)
    }

    #[test]
    fn quad_loads_with_v_flipped_once() {
        let meshes = load_text("quad", QUAD).unwrap();
        assert_eq!(meshes.len(), 1);
        let m = &meshes[0];
        assert_eq!(m.name, "quad");
        assert_eq!(m.material, 0);
        assert_eq!(m.vertices.len(), 4);
        assert_eq!(m.triangle_count(), 2);
        assert_eq!(m.indices, vec![0, 1, 2, 0, 2, 3]);
        // vt 0 0 (bottom-left of the image in OBJ) -> uv (0, 1) (the last texel row).
        assert_eq!(m.vertices[0].position, Vec3::ZERO);
        assert_eq!(m.vertices[0].uv, Vec2::new(0.0, 1.0));
        assert_eq!(m.vertices[1].uv, Vec2::new(1.0, 1.0));
        assert_eq!(m.vertices[2].uv, Vec2::new(1.0, 0.0));
        assert_eq!(m.vertices[3].uv, Vec2::new(0.0, 0.0));
        // Winding kept: CCW seen from +z.
        for [a, b, c] in m.triangles() {
            let p = |k: u32| m.vertices[k as usize].position;
            assert!((p(b) - p(a)).cross(p(c) - p(a)).z > 0.0);
        }
    }

    #[test]
    fn missing_uvs_is_an_error() {
        let text = "o bare\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
        match load_text("nouv", text) {
            Err(SceneError::MissingUvs { path, mesh }) => {
                assert_eq!(mesh, "bare");
                assert!(path.ends_with("m.obj"));
            }
            other => panic!("expected MissingUvs, got {other:?}"),
        }
        // Some face vertices with vt, some without.
        let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2 3\n";
        assert!(matches!(
            load_text("partuv", text),
            Err(SceneError::MissingUvs { .. })
        ));
    }

    #[test]
    fn missing_file_is_io_error_with_path() {
        let dir = TempDir::new("missing");
        let p = dir.0.join("does-not-exist.obj");
        let e = load_obj(&p).unwrap_err();
        assert!(
            matches!(&e, SceneError::Io { path, .. } if path == &p),
            "{e:?}"
        );
        assert!(e.to_string().contains("does-not-exist.obj"), "{e}");
        assert!(std::error::Error::source(&e).is_some());
        assert!(matches!(obj_scene(&p, 64, 64), Err(SceneError::Io { .. })));
    }

    #[test]
    fn out_of_range_indices_are_errors_not_panics() {
        let head = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nvn 0 0 1\n";
        let cases = [
            "f 1/1 2/2 9/3\n",                       // position past the end
            "f 1/1 2/2 3/7\n",                       // texcoord past the end
            "f 1/1/1 2/2/2 3/3/3\n",                 // normal past the end
            "f 0/1 1/2 2/3\n",                       // OBJ indices start at 1
            "f -4/1 2/2 3/3\n",                      // relative, before the first vertex
            "f 1/-100 2/2 3/3\n",                    // relative texcoord far out
            "f 1/9223372036854775807 2/2 3/3\n",     // huge
            "f 1/99999999999999999999999 2/2 3/3\n", // not an integer
            "f 1/1 2/2\n",                           // too few vertices
            "f 1/1/1/1 2/2 3/3\n",                   // too many slashes
        ];
        for case in cases {
            let text = format!("{head}{case}");
            match load_text("oob", &text) {
                Err(SceneError::Obj { path, message }) => {
                    assert!(path.ends_with("m.obj"));
                    assert!(message.contains("line 8"), "{case:?}: {message}");
                }
                other => panic!("{case:?}: expected an Obj error, got {other:?}"),
            }
        }
        // Indices defined only *after* the face are out of range too.
        let text = "v 0 0 0\nvt 0 0\nf 1/1 2/1 3/1\nv 1 0 0\nv 0 1 0\n";
        assert!(matches!(
            load_text("late", text),
            Err(SceneError::Obj { .. })
        ));
    }

    #[test]
    fn relative_indices_work() {
        let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf -3/-3 -2/-2 -1/-1\n";
        let m = &load_text("rel", text).unwrap()[0];
        assert_eq!(m.triangle_count(), 1);
        assert_eq!(m.vertices[1].position, Vec3::X);
        assert_eq!(m.vertices[2].uv, Vec2::new(0.0, 0.0));
    }

    #[test]
    fn polygon_is_triangulated_as_a_fan() {
        let text = "\
o penta
v 1 0 0
v 0.309 0.951 0
v -0.809 0.588 0
v -0.809 -0.588 0
v 0.309 -0.951 0
vt 0 0
f 1/1 2/1 3/1 4/1 5/1
";
        let m = &load_text("poly", text).unwrap()[0];
        assert_eq!(m.vertices.len(), 5);
        assert_eq!(m.indices, vec![0, 1, 2, 0, 2, 3, 0, 3, 4]);
        assert!(m.vertices.iter().all(|v| v.uv == Vec2::new(0.0, 1.0)));
    }

    #[test]
    fn non_finite_positions_are_rejected() {
        for bad in ["nan", "inf", "-inf"] {
            let text = format!("v 0 0 0\nv 1 {bad} 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/1\n");
            match load_text("nan", &text) {
                Err(SceneError::InvalidMesh { message, .. }) => {
                    assert!(message.contains("non-finite"), "{message}")
                }
                other => panic!("{bad}: expected InvalidMesh, got {other:?}"),
            }
        }
    }

    #[test]
    fn files_without_triangles_are_errors() {
        for text in [
            "",
            "# nothing\n",
            "v 0 0 0\nv 1 0 0\nvt 0 0\n",
            "v 0 0 0\nv 1 0 0\nvt 0 0\nl 1 2\n",
        ] {
            assert!(
                matches!(load_text("empty", text), Err(SceneError::Obj { .. })),
                "{text:?}"
            );
        }
        // Garbage and bytes that are not UTF-8.
        assert!(matches!(
            load_text("junk", "v 1 x 2\n"),
            Err(SceneError::Obj { .. })
        ));
        let dir = TempDir::new("binary");
        let p = dir.0.join("b.obj");
        std::fs::write(&p, [0xff, 0xfe, 0x00, 0x41]).unwrap();
        assert!(matches!(load_obj(&p), Err(SceneError::Obj { .. })));
    }

    #[test]
    fn several_objects_become_several_meshes() {
        let text = format!("{QUAD}o tri\nv 5 5 5\nvt 0.5 0.25\nf 1/1 2/2 -1/-1\n");
        let meshes = load_text("multi", &text).unwrap();
        let names: Vec<&str> = meshes.iter().map(|m| m.name.as_str()).collect();
        assert_eq!(names, ["quad", "tri"]);
        assert_eq!(meshes[1].triangle_count(), 1);
        assert_eq!(meshes[1].vertices[2].position, Vec3::splat(5.0));
        assert_eq!(meshes[1].vertices[2].uv, Vec2::new(0.5, 0.75));
        // An unnamed object gets the file stem.
        let m = load_text(
            "unnamed",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/1\n",
        )
        .unwrap();
        assert!(m[0].name.starts_with('m'), "{}", m[0].name);
    }

    #[test]
    fn obj_scene_frames_the_mesh() {
        let dir = TempDir::new("scene");
        // A box-ish mesh away from the origin: the quad scaled and moved.
        let text = "\
o slab
v 10 -2 -3
v 14 -2 -3
v 14 6 -3
v 10 6 -3
v 10 -2 1
v 14 6 1
vt 0 0
vt 1 0
vt 1 1
vt 0 1
f 1/1 2/2 3/3 4/4
f 5/1 2/2 6/3
";
        let p = dir.write("slab.obj", text);
        let s = obj_scene(&p, 800, 600).unwrap();
        assert_eq!(s.name, "slab.obj");
        assert_eq!((s.width, s.height), (800, 600));
        assert_eq!(s.clear_rgba8, [64, 128, 192, 255]);
        assert_eq!(s.materials.len(), 1);
        assert!(matches!(s.materials[0].wrap, texunit::Wrap::Repeat));
        assert_eq!(s.materials[0].texture.width(), 1024);
        assert!(s.validate().is_ok());
        assert_eq!(s.triangle_count(), 3);
        // Every bounding box corner is inside the view volume, not too small on screen.
        let (lo, hi) = bounding_box(&s.meshes).unwrap();
        assert_eq!(
            (lo, hi),
            (DVec3::new(10.0, -2.0, -3.0), DVec3::new(14.0, 6.0, 1.0))
        );
        let vp = s.camera.view_proj();
        let mut max_extent: f64 = 0.0;
        for k in 0..8 {
            let c = DVec3::new(
                if k & 1 == 0 { lo.x } else { hi.x },
                if k & 2 == 0 { lo.y } else { hi.y },
                if k & 4 == 0 { lo.z } else { hi.z },
            );
            let q = vp * DVec4::new(c.x, c.y, c.z, 1.0);
            assert!(q.w > 0.0);
            let n = q.truncate() / q.w;
            assert!(n.abs().max_element() < 1.0, "corner {c} -> {n}");
            max_extent = max_extent.max(n.x.abs()).max(n.y.abs());
        }
        assert!(max_extent > 0.4, "mesh too small on screen: {max_extent}");
        // Seen from +z and above.
        let eye = s.camera.eye();
        let centre = (lo + hi) * 0.5;
        assert!(eye.z > centre.z && eye.y > centre.y);
        assert!((eye.x - centre.x).abs() < 1e-9);
        // Sizes are checked.
        assert!(matches!(
            obj_scene(&p, 0, 600),
            Err(SceneError::BadSize { .. })
        ));
        assert!(matches!(
            obj_scene(&p, 800, 16385),
            Err(SceneError::BadSize { .. })
        ));
    }

    #[test]
    fn obj_scene_handles_a_degenerate_point_mesh() {
        let dir = TempDir::new("point");
        let p = dir.write("pt.obj", "v 1 2 3\nvt 0 0\nf 1/1 1/1 1/1\n");
        let s = obj_scene(&p, 64, 64).unwrap();
        let q = s.camera.view_proj() * DVec4::new(1.0, 2.0, 3.0, 1.0);
        assert!(q.w > 0.0 && (q.z / q.w).abs() < 1.0);
        assert!(s.camera.view.is_finite() && s.camera.proj.is_finite());
    }
}
