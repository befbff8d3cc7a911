//! `texrast info SCENE`: what a scene holds (triangles, textures, sizes, mip levels) and
//! which pipeline features it needs, as text or JSON.

use std::fmt::Write;

use glam::{DMat4, DVec2, DVec3, DVec4};
use serde::Serialize;

use scenes::{Material, Mesh, Scene};

/// Everything `texrast info` reports.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct SceneInfo {
    /// Scene name.
    pub name: String,
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Triangles over all meshes.
    pub triangles: usize,
    /// Vertices over all meshes.
    pub vertices: usize,
    /// Camera position.
    pub eye: [f64; 3],
    /// The meshes.
    pub meshes: Vec<MeshInfo>,
    /// The materials.
    pub materials: Vec<MaterialInfo>,
    /// What the scene needs from the pipeline.
    pub needs: Needs,
}

/// One mesh.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct MeshInfo {
    /// Name.
    pub name: String,
    /// Triangles.
    pub triangles: usize,
    /// Vertices.
    pub vertices: usize,
    /// Material name.
    pub material: String,
}

/// One material.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct MaterialInfo {
    /// Name.
    pub name: String,
    /// `image FILE`, `procedural KIND` or `built-in`.
    pub source: String,
    /// Texture width.
    pub width: u32,
    /// Texture height.
    pub height: u32,
    /// Mip levels of a full pyramid: `floor(log2(max(w, h))) + 1`.
    pub mip_levels: u32,
    /// `srgb` or `linear`.
    pub color_space: String,
    /// Wrap mode across columns.
    pub wrap_s: String,
    /// Wrap mode down rows.
    pub wrap_t: String,
    /// Filter the material's sampler asks for (`None`: not set).
    pub filter: Option<String>,
}

/// Pipeline features the scene needs.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Needs {
    /// Some visible surface is minified (more than one texel per pixel), estimated at
    /// sample points of every triangle; `None` when no sample point was in view.
    pub minification: Option<bool>,
    /// Largest texel-per-pixel ratio seen (square root of the area ratio).
    pub max_texels_per_pixel: Option<f64>,
    /// Some texture is procedural (its exact signal is known).
    pub procedural: bool,
    /// Some texture is sRGB-encoded.
    pub srgb: bool,
    /// The requested filter reads mip levels.
    pub mipmaps: bool,
    /// Supersampling or multisampling is requested.
    pub antialiasing: bool,
}

/// Mip levels of a full pyramid over a `w` x `h` texture.
#[must_use]
pub fn mip_levels(w: u32, h: u32) -> u32 {
    w.max(h).max(1).ilog2() + 1
}

fn material_info(m: &Material) -> MaterialInfo {
    let (w, h) = (m.texture.width(), m.texture.height());
    let source = match (&m.source, &m.procedural) {
        (Some(p), _) => format!("image {}", p.display()),
        (None, Some(p)) => format!("procedural {}", p.kind()),
        (None, None) => "built-in".to_string(),
    };
    MaterialInfo {
        name: m.name.clone(),
        source,
        width: w,
        height: h,
        mip_levels: mip_levels(w, h),
        color_space: m.color_space.name().to_string(),
        wrap_s: m.sampler.wrap_s().name().to_string(),
        wrap_t: m.sampler.wrap_t().name().to_string(),
        filter: m.sampler.filter.map(|f| f.name().to_string()),
    }
}

/// Projects `p` to pixel coordinates, if it is in front of the camera and inside the
/// view.
fn to_pixels(vp: &DMat4, p: DVec3, w: f64, h: f64) -> Option<DVec2> {
    let q = *vp * DVec4::new(p.x, p.y, p.z, 1.0);
    if q.w <= 0.0 || !q.is_finite() {
        return None;
    }
    let n = q.truncate() / q.w;
    if n.x.abs() > 1.0 || n.y.abs() > 1.0 || n.z.abs() > 1.0 {
        return None;
    }
    Some(DVec2::new((n.x + 1.0) * w * 0.5, (1.0 - n.y) * h * 0.5))
}

/// The largest texels-per-pixel ratio at a 4x4 barycentric grid of points inside every
/// triangle: a tiny copy of the triangle around the point is projected and its pixel
/// area compared with its texel area.
fn max_texels_per_pixel(scene: &Scene) -> Option<f64> {
    let vp = scene.camera.view_proj();
    let (w, h) = (f64::from(scene.width), f64::from(scene.height));
    let mut best: Option<f64> = None;
    for mesh in &scene.meshes {
        let tex = &scene.materials[mesh.material].texture;
        let texels = f64::from(tex.width()) * f64::from(tex.height());
        for tri in mesh.triangles() {
            sample_triangle(mesh, tri, |p, q, r, uv_area| {
                let (Some(a), Some(b), Some(c)) = (
                    to_pixels(&vp, p, w, h),
                    to_pixels(&vp, q, w, h),
                    to_pixels(&vp, r, w, h),
                ) else {
                    return;
                };
                let px = ((b - a).perp_dot(c - a)).abs();
                if px > 0.0 {
                    let ratio = (uv_area * texels / px).sqrt();
                    best = Some(best.map_or(ratio, |b: f64| b.max(ratio)));
                }
            });
        }
    }
    best
}

/// Calls `f(p, q, r, uv_area)` for a tiny triangle (1/1000 of the size, same shape)
/// around each of 16 points inside triangle `tri`; both areas are doubled areas.
fn sample_triangle(mesh: &Mesh, tri: [u32; 3], mut f: impl FnMut(DVec3, DVec3, DVec3, f64)) {
    let v = tri.map(|i| mesh.vertices[i as usize]);
    let p = v.map(|v| v.position.as_dvec3());
    let t = v.map(|v| v.uv.as_dvec2());
    let scale = 1e-3;
    let uv_area = ((t[1] - t[0]).perp_dot(t[2] - t[0])).abs() * scale * scale;
    if uv_area == 0.0 || !uv_area.is_finite() {
        return;
    }
    for i in 0..4 {
        for j in 0..4 - i {
            let (b1, b2) = ((f64::from(i) + 0.5) / 4.5, (f64::from(j) + 0.5) / 4.5);
            let c = p[0] + (p[1] - p[0]) * b1 + (p[2] - p[0]) * b2;
            let shrink = |x: DVec3| c + (x - c) * scale;
            f(shrink(p[0]), shrink(p[1]), shrink(p[2]), uv_area);
        }
    }
}

/// Gathers the information about `scene`.
#[must_use]
pub fn scene_info(scene: &Scene) -> SceneInfo {
    let texels = max_texels_per_pixel(scene);
    let filter = crate::scene_load::scene_filter(scene);
    let r = &scene.render;
    SceneInfo {
        name: scene.name.clone(),
        width: scene.width,
        height: scene.height,
        triangles: scene.triangle_count(),
        vertices: scene.vertex_count(),
        eye: scene.camera.eye().to_array(),
        meshes: scene
            .meshes
            .iter()
            .map(|m| MeshInfo {
                name: m.name.clone(),
                triangles: m.triangle_count(),
                vertices: m.vertices.len(),
                material: scene.materials[m.material].name.clone(),
            })
            .collect(),
        materials: scene.materials.iter().map(material_info).collect(),
        needs: Needs {
            minification: texels.map(|t| t > 1.0),
            max_texels_per_pixel: texels,
            procedural: scene.materials.iter().any(|m| m.procedural.is_some()),
            srgb: scene
                .materials
                .iter()
                .any(|m| m.color_space == scenes::ColorSpace::Srgb),
            mipmaps: filter.is_some_and(scenes::FilterMode::uses_mipmaps),
            antialiasing: r.ssaa.is_some_and(|k| k > 1) || r.msaa.is_some_and(|k| k > 1),
        },
    }
}

fn yes(b: bool) -> &'static str {
    if b {
        "yes"
    } else {
        "no"
    }
}

/// The report as text, one fact per line.
#[must_use]
pub fn to_text(i: &SceneInfo) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "scene {}: {}x{}, {} meshes, {} triangles, {} vertices, eye at ({:.3}, {:.3}, {:.3})",
        i.name,
        i.width,
        i.height,
        i.meshes.len(),
        i.triangles,
        i.vertices,
        i.eye[0],
        i.eye[1],
        i.eye[2]
    );
    for m in &i.meshes {
        let _ = writeln!(
            s,
            "  mesh {}: {} triangles, {} vertices, material {}",
            m.name, m.triangles, m.vertices, m.material
        );
    }
    for m in &i.materials {
        let _ = writeln!(
            s,
            "  material {}: {}, {}x{} texels, {} mip levels, {}, wrap {}/{}{}",
            m.name,
            m.source,
            m.width,
            m.height,
            m.mip_levels,
            m.color_space,
            m.wrap_s,
            m.wrap_t,
            m.filter
                .as_ref()
                .map_or(String::new(), |f| format!(", filter {f}"))
        );
    }
    let n = &i.needs;
    let minification = match (n.minification, n.max_texels_per_pixel) {
        (Some(m), Some(t)) => format!("{} (up to {t:.1} texels per pixel)", yes(m)),
        _ => "unknown (no textured surface in view)".to_string(),
    };
    let _ = writeln!(
        s,
        "  needs: minification {minification}, procedural textures {}, sRGB decode {}, mipmaps {}, anti-aliasing {}",
        yes(n.procedural),
        yes(n.srgb),
        yes(n.mipmaps),
        yes(n.antialiasing)
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mip_level_counts() {
        assert_eq!(mip_levels(1, 1), 1);
        assert_eq!(mip_levels(1024, 1024), 11);
        assert_eq!(mip_levels(256, 128), 9);
        assert_eq!(mip_levels(5, 3), 3);
    }

    #[test]
    fn peer_plane_is_minified_and_procedural() {
        let s = scenes::builtin("plane", 640, 360).unwrap();
        let i = scene_info(&s);
        assert_eq!(i.triangles, 2);
        assert_eq!(i.materials[0].mip_levels, 11);
        assert_eq!(i.needs.minification, Some(true));
        assert!(i.needs.procedural && !i.needs.srgb && !i.needs.antialiasing);
        let text = to_text(&i);
        assert!(
            text.contains("minification yes") && text.contains("11 mip levels"),
            "{text}"
        );
    }

    #[test]
    fn a_close_up_is_not_minified() {
        // A 2x2 quad facing the camera with a 4x4 texture: about 60 pixels per texel.
        let mesh = scenes::primitive::Primitive::Quad(scenes::primitive::QuadSpec {
            size: [2.0, 2.0],
            uv_scale: [1.0, 1.0],
        })
        .mesh("q");
        let texture = texunit::Texture::from_fn(4, 4, |x, y| [x as u8, y as u8, 0, 255]).unwrap();
        let scene = Scene {
            name: "close".into(),
            width: 640,
            height: 360,
            clear_rgba8: [0; 4],
            camera: scenes::Camera::look_at_perspective(
                DVec3::new(0.0, 0.0, 3.0),
                DVec3::ZERO,
                DVec3::Y,
                60.0,
                640.0 / 360.0,
                0.1,
                10.0,
            ),
            meshes: vec![mesh],
            materials: vec![Material::new("m", std::sync::Arc::new(texture))],
            render: scenes::SceneRender::default(),
        };
        let i = scene_info(&scene);
        assert_eq!(i.needs.minification, Some(false), "{:?}", i.needs);
        let t = i.needs.max_texels_per_pixel.unwrap();
        assert!(t > 0.01 && t < 0.05, "{t}");
        assert!(!i.needs.procedural);
    }
}
