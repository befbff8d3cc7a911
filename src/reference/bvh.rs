//! The scene's triangles in world space (`f64`) under a small bounding-volume
//! hierarchy, and the nearest ray–triangle hit (Möller–Trumbore).
//!
//! Culling follows the renderer's [`CullMode`]: a triangle is front-facing when
//! its geometric normal `(b − a) × (c − a)` points against the ray, which for
//! the scenes' look-at + perspective cameras is the same as counter-clockwise
//! in the upright image. Degenerate (zero-area) and non-finite triangles are
//! dropped, as the rasterizer culls or drops them.

use glam::{DVec2, DVec3};
use rasterizer::CullMode;
use scenes::Scene;

use super::camera::Ray;

/// One triangle, ready for intersection.
#[derive(Clone, Copy, Debug)]
pub struct Tri {
    a: DVec3,
    e1: DVec3,
    e2: DVec3,
    uv: [DVec2; 3],
    /// Index into the scene's materials.
    pub material: usize,
}

/// A ray hit: triangle index, ray parameter and texture coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Index of the triangle in [`Bvh::tris`] order.
    pub tri: u32,
    /// Ray parameter (0 = near plane, 1 = far plane).
    pub t: f64,
    /// Interpolated texture coordinates (perspective-correct: barycentrics of the
    /// world-space hit point).
    pub uv: DVec2,
    /// Material index.
    pub material: usize,
}

#[derive(Clone, Copy, Debug)]
struct Node {
    lo: DVec3,
    hi: DVec3,
    /// Leaf: first triangle; inner: right child (left child is the next node).
    start: u32,
    /// Leaf: triangle count (> 0); inner: 0.
    count: u32,
}

/// Triangles plus their hierarchy.
#[derive(Clone, Debug)]
pub struct Bvh {
    tris: Vec<Tri>,
    nodes: Vec<Node>,
    cull: CullMode,
}

const LEAF: usize = 4;

impl Bvh {
    /// Collects every valid triangle of `scene` (indices and materials already
    /// validated by the caller).
    #[must_use]
    pub fn new(scene: &Scene, cull: CullMode) -> Self {
        let mut tris = Vec::new();
        for m in &scene.meshes {
            for [i, j, k] in m.triangles() {
                let get = |i: u32| m.vertices.get(i as usize);
                let (Some(a), Some(b), Some(c)) = (get(i), get(j), get(k)) else {
                    continue;
                };
                let p = [a, b, c].map(|v| v.position.as_dvec3());
                if !p.iter().all(|v| v.is_finite()) {
                    continue;
                }
                let (e1, e2) = (p[1] - p[0], p[2] - p[0]);
                if e1.cross(e2).length_squared() == 0.0 {
                    continue;
                }
                tris.push(Tri {
                    a: p[0],
                    e1,
                    e2,
                    uv: [a, b, c].map(|v| v.uv.as_dvec2()),
                    material: m.material,
                });
            }
        }
        let mut bvh = Self {
            tris,
            nodes: Vec::new(),
            cull,
        };
        if !bvh.tris.is_empty() {
            let n = bvh.tris.len();
            bvh.build(0, n);
        }
        bvh
    }

    fn bounds(t: &Tri) -> (DVec3, DVec3) {
        let (b, c) = (t.a + t.e1, t.a + t.e2);
        (t.a.min(b).min(c), t.a.max(b).max(c))
    }

    /// Builds the subtree over `tris[start..end]`, returns its node index.
    fn build(&mut self, start: usize, end: usize) -> usize {
        let (mut lo, mut hi) = (DVec3::INFINITY, DVec3::NEG_INFINITY);
        let (mut clo, mut chi) = (DVec3::INFINITY, DVec3::NEG_INFINITY);
        for t in &self.tris[start..end] {
            let (a, b) = Self::bounds(t);
            lo = lo.min(a);
            hi = hi.max(b);
            let c = (a + b) * 0.5;
            clo = clo.min(c);
            chi = chi.max(c);
        }
        let idx = self.nodes.len();
        self.nodes.push(Node {
            lo,
            hi,
            start: start as u32,
            count: (end - start) as u32,
        });
        if end - start <= LEAF {
            return idx;
        }
        // Median split on the widest axis of the centroids.
        let ext = chi - clo;
        let axis = if ext.x >= ext.y && ext.x >= ext.z {
            0
        } else if ext.y >= ext.z {
            1
        } else {
            2
        };
        let key = |t: &Tri| {
            let (a, b) = Self::bounds(t);
            (a + b)[axis]
        };
        let mid = (start + end) / 2;
        self.tris[start..end].select_nth_unstable_by(mid - start, |x, y| key(x).total_cmp(&key(y)));
        self.build(start, mid);
        let right = self.build(mid, end);
        self.nodes[idx].start = right as u32;
        self.nodes[idx].count = 0;
        idx
    }

    /// Number of triangles kept.
    #[must_use]
    pub fn len(&self) -> usize {
        self.tris.len()
    }

    /// Whether no triangle was kept.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.tris.is_empty()
    }

    fn slab(n: &Node, o: DVec3, inv: DVec3, tmax: f64) -> bool {
        let t0 = (n.lo - o) * inv;
        let t1 = (n.hi - o) * inv;
        // NaN (0 · inf) compares false and keeps the box: conservative.
        let near = t0.min(t1).max_element().max(0.0);
        let far = t0.max(t1).min_element().min(tmax);
        near <= far || near.is_nan() || far.is_nan()
    }

    fn hit_tri(&self, i: usize, r: &Ray, tmax: f64) -> Option<(f64, f64, f64)> {
        let t = &self.tris[i];
        let p = r.dir.cross(t.e2);
        let det = t.e1.dot(p);
        // det > 0: the normal e1 × e2 points against the ray (front face).
        let keep = match self.cull {
            CullMode::Back => det > 0.0,
            CullMode::Front => det < 0.0,
            CullMode::None => det != 0.0,
        };
        if !keep || !det.is_finite() {
            return None;
        }
        let inv = 1.0 / det;
        let s = r.origin - t.a;
        let b1 = s.dot(p) * inv;
        if !(0.0..=1.0).contains(&b1) {
            return None;
        }
        let q = s.cross(t.e1);
        let b2 = r.dir.dot(q) * inv;
        if b2 < 0.0 || b1 + b2 > 1.0 {
            return None;
        }
        let tt = t.e2.dot(q) * inv;
        (tt >= 0.0 && tt <= tmax).then_some((tt, b1, b2))
    }

    /// The nearest hit with parameter in `[0, 1]`.
    #[must_use]
    pub fn intersect(&self, r: &Ray) -> Option<Hit> {
        if self.nodes.is_empty() {
            return None;
        }
        let inv = DVec3::ONE / r.dir;
        let mut best: Option<(usize, f64, f64, f64)> = None;
        let mut tmax = 1.0;
        let mut stack = [0u32; 64];
        let mut sp = 1;
        while sp > 0 {
            sp -= 1;
            let idx = stack[sp];
            let n = &self.nodes[idx as usize];
            if !Self::slab(n, r.origin, inv, tmax) {
                continue;
            }
            if n.count > 0 {
                for i in n.start as usize..(n.start + n.count) as usize {
                    if let Some((t, b1, b2)) = self.hit_tri(i, r, tmax) {
                        tmax = t;
                        best = Some((i, t, b1, b2));
                    }
                }
            } else if sp + 2 <= stack.len() {
                // Visit the child whose box the ray enters first first (pushed last).
                let (lc, rc) = (idx + 1, n.start);
                let entry = |k: u32| {
                    let c = &self.nodes[k as usize];
                    let t0 = (c.lo - r.origin) * inv;
                    let t1 = (c.hi - r.origin) * inv;
                    t0.min(t1).max_element()
                };
                let (first, second) = if entry(lc) <= entry(rc) {
                    (lc, rc)
                } else {
                    (rc, lc)
                };
                stack[sp] = second;
                stack[sp + 1] = first;
                sp += 2;
            }
        }
        best.map(|(i, t, b1, b2)| {
            let tr = &self.tris[i];
            let uv = tr.uv[0] * (1.0 - b1 - b2) + tr.uv[1] * b1 + tr.uv[2] * b2;
            Hit {
                tri: i as u32,
                t,
                uv,
                material: tr.material,
            }
        })
    }

    /// Texture coordinates where ray `r` meets the plane of triangle `tri`
    /// (extrapolated past its edges); `None` if the ray is parallel to it.
    #[must_use]
    pub fn uv_on_plane(&self, tri: u32, r: &Ray) -> Option<DVec2> {
        let t = self.tris.get(tri as usize)?;
        let p = r.dir.cross(t.e2);
        let det = t.e1.dot(p);
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        let inv = 1.0 / det;
        let s = r.origin - t.a;
        let b1 = s.dot(p) * inv;
        let b2 = r.dir.dot(s.cross(t.e1)) * inv;
        Some(t.uv[0] * (1.0 - b1 - b2) + t.uv[1] * b1 + t.uv[2] * b2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::camera::RayGen;

    #[test]
    fn sphere_hits_agree_with_brute_force() {
        let s = scenes::builtin("sphere", 320, 180).unwrap();
        let bvh = Bvh::new(&s, CullMode::Back);
        assert_eq!(bvh.len(), 3968);
        let g = RayGen::new(&s.camera, 320, 180);
        let mut hits = 0;
        for y in (0..180).step_by(7) {
            for x in (0..320).step_by(7) {
                let r = g.ray(f64::from(x) + 0.5, f64::from(y) + 0.5).unwrap();
                let fast = bvh.intersect(&r);
                let mut slow: Option<(usize, f64)> = None;
                for i in 0..bvh.len() {
                    if let Some((t, _, _)) = bvh.hit_tri(i, &r, 1.0) {
                        if slow.is_none_or(|(_, b)| t < b) {
                            slow = Some((i, t));
                        }
                    }
                }
                assert_eq!(fast.map(|h| h.tri as usize), slow.map(|s| s.0));
                hits += usize::from(fast.is_some());
            }
        }
        assert!(hits > 100, "{hits}");
    }

    #[test]
    fn back_faces_are_culled() {
        let s = scenes::builtin("plane", 64, 36).unwrap();
        let g = RayGen::new(&s.camera, 64, 36);
        let r = g.ray(32.0, 30.0).unwrap();
        assert!(Bvh::new(&s, CullMode::Back).intersect(&r).is_some());
        assert!(Bvh::new(&s, CullMode::Front).intersect(&r).is_none());
        assert!(Bvh::new(&s, CullMode::None).intersect(&r).is_some());
    }
}
