//! Texture coordinates for meshes that have none: planar or spherical projection.

use glam::{DVec3, Vec2};
use serde::Deserialize;

use crate::scene::Mesh;

/// How to make texture coordinates from positions (scene files: `uv_projection`).
/// Each projection is fitted to the mesh's bounding box, so one texture copy covers it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum UvProjection {
    /// `s` from x, `t` from z (a view from above, +y: `t = 0` at the smallest z).
    PlanarXz,
    /// `s` from x, `t` from y (a view from +z: `t = 0` at the top).
    PlanarXy,
    /// `s` from z, `t` from y (a view from +x: `t = 0` at the top).
    PlanarYz,
    /// Longitude and latitude around the box centre: `s = atan2(x, z)/2π + 1/2`,
    /// `t = acos(y/r)/π` (`t = 0` at the top, +y).
    Spherical,
}

impl UvProjection {
    /// Overwrites the uv of every vertex of `mesh`.
    pub fn apply(self, mesh: &mut Mesh) {
        let Some((lo, hi)) = bounds(mesh) else {
            return;
        };
        let size = (hi - lo).max(DVec3::splat(f64::MIN_POSITIVE));
        let centre = (lo + hi) * 0.5;
        for v in &mut mesh.vertices {
            let p = v.position.as_dvec3();
            let n = (p - lo) / size;
            let (s, t) = match self {
                Self::PlanarXz => (n.x, n.z),
                Self::PlanarXy => (n.x, 1.0 - n.y),
                Self::PlanarYz => (n.z, 1.0 - n.y),
                Self::Spherical => {
                    let d = p - centre;
                    let r = d.length();
                    if r == 0.0 {
                        (0.5, 0.5)
                    } else {
                        let s = d.x.atan2(d.z) / std::f64::consts::TAU + 0.5;
                        let t = (d.y / r).clamp(-1.0, 1.0).acos() / std::f64::consts::PI;
                        (s, t)
                    }
                }
            };
            v.uv = Vec2::new(s as f32, t as f32);
        }
    }
}

fn bounds(mesh: &Mesh) -> Option<(DVec3, DVec3)> {
    let mut it = mesh.vertices.iter().map(|v| v.position.as_dvec3());
    let first = it.next()?;
    Some(it.fold((first, first), |(lo, hi), p| (lo.min(p), hi.max(p))))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Vertex;
    use glam::Vec3;

    fn mesh(points: &[[f32; 3]]) -> Mesh {
        Mesh {
            name: "m".into(),
            vertices: points
                .iter()
                .map(|&p| Vertex {
                    position: Vec3::from_array(p),
                    uv: Vec2::splat(9.0),
                })
                .collect(),
            indices: vec![0, 1, 2],
            material: 0,
        }
    }

    #[test]
    fn planar_maps_the_box_to_the_unit_square() {
        let mut m = mesh(&[[-2.0, 0.0, 1.0], [2.0, 0.0, 1.0], [2.0, 4.0, 1.0]]);
        UvProjection::PlanarXy.apply(&mut m);
        let uv: Vec<Vec2> = m.vertices.iter().map(|v| v.uv).collect();
        assert_eq!(
            uv,
            [
                Vec2::new(0.0, 1.0),
                Vec2::new(1.0, 1.0),
                Vec2::new(1.0, 0.0)
            ]
        );
        // A flat box axis does not divide by zero.
        UvProjection::PlanarXz.apply(&mut m);
        assert!(m.vertices.iter().all(|v| v.uv.is_finite()));
    }

    #[test]
    fn spherical_is_longitude_latitude() {
        let mut m = mesh(&[
            [0.0, 1.0, 0.0],
            [0.0, -1.0, 0.0],
            [0.0, 0.0, 1.0],
            [1.0, 0.0, 0.0],
            [-1.0, 0.0, 0.0],
            [0.0, 0.0, -1.0],
        ]);
        UvProjection::Spherical.apply(&mut m);
        let uv: Vec<Vec2> = m.vertices.iter().map(|v| v.uv).collect();
        assert!((uv[0].y - 0.0).abs() < 1e-6 && (uv[1].y - 1.0).abs() < 1e-6);
        assert!((uv[2] - Vec2::new(0.5, 0.5)).length() < 1e-6);
        assert!((uv[3] - Vec2::new(0.75, 0.5)).length() < 1e-6);
        assert!((uv[4] - Vec2::new(0.25, 0.5)).length() < 1e-6);
    }
}
