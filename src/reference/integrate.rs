//! The pixel integrator: adaptive stratified supersampling of one pixel's
//! square, each stratum integrated exactly where it can be.
//!
//! For a pixel `q`, nine probe rays (corners, edge midpoints, centre) measure
//! how many texture cells its footprint spans along each screen axis; the pixel
//! is then cut into `nx x ny` strata (at least `n_min` per axis, at most
//! [`N_MAX`], about [`TARGET_CELLS`] cells per stratum and axis). The rays
//! through the stratum corners (a shared `(nx+1) x (ny+1)` grid) decide each
//! stratum:
//!
//! * all four corners on the same triangle: the stratum lies inside it (a
//!   convex projected triangle holding four corners holds their square), and a
//!   planar triangle maps the square projectively onto the quadrilateral of the
//!   corners' texture coordinates; the texture's exact average over that quad
//!   ([`Signal::integrate`]) is the stratum's value. The one approximation is
//!   that the screen-to-texture density is taken as uniform over the stratum.
//! * all four corners miss: background.
//! * otherwise (a geometric edge crosses it, the texture is not piecewise
//!   constant, or the quad spans more than [`super::signal::MAX_CELLS`] cells):
//!   `m x m` jittered point samples, each its own nearest hit.
//!
//! Every stratum (and sub-sample) is weighted by the filter's exact integral
//! over it. Two estimates are made with different grids (`n` and `n + 1` per
//! axis) and independent jitter; their difference measures convergence.
//! Jitter comes from a hash of (estimate, pixel, stratum, sample): results do
//! not depend on scheduling or thread count.

use glam::{DVec2, DVec4};

use super::bvh::{Bvh, Hit};
use super::camera::RayGen;
use super::filter::PixelFilter;
use super::signal::Signal;

/// Most strata per pixel and axis.
pub const N_MAX: u32 = 128;
/// Aim for at most about this many texture cells per stratum and axis (exact
/// integration costs the cells a stratum touches plus its perimeter, so strata
/// may be large; their number is what bounds the density approximation).
pub const TARGET_CELLS: f64 = 8.0;
/// Largest mismatch (texture cells) between a corner's `uv` and the one the
/// neighbouring triangle's plane extrapolates, for a mesh edge to count as
/// continuous.
pub const UV_TOLERANCE: f64 = 0.05;
/// Point samples per axis in a stratum that a geometric edge crosses.
pub const M_EDGE: u32 = 8;
/// Point samples per axis in a stratum whose texture cannot be integrated.
pub const M_TEXTURE: u32 = 4;

/// What one support pixel adds to the 3x3 pixels around it, per estimate:
/// filter-weighted colour sums and weights, index `(dy + 1) * 3 + (dx + 1)`.
#[derive(Clone, Copy, Debug, Default)]
pub struct Contribution {
    /// Weighted colour sums.
    pub sum: [[DVec4; 9]; 2],
    /// Weights.
    pub weight: [[f64; 9]; 2],
    /// Strata integrated exactly / point-sampled (both estimates).
    pub exact: u32,
    /// Strata point-sampled.
    pub sampled: u32,
}

/// Per-thread scratch (reused: no allocation per pixel once warm).
#[derive(Debug, Default)]
pub struct Scratch {
    hits: Vec<Option<Hit>>,
    wx: Vec<[f64; 3]>,
    wy: Vec<[f64; 3]>,
}

/// Everything the integrator needs, shared by all threads.
#[derive(Debug)]
pub struct Integrator {
    pub(super) rays: RayGen,
    pub(super) bvh: Bvh,
    pub(super) signals: Vec<Signal>,
    pub(super) background: DVec4,
    /// The scene renders to an sRGB target: everything is integrated in linear light
    /// and the estimates are encoded at the end, as the renderer's resolve does.
    pub(super) srgb: bool,
    pub(super) filter: PixelFilter,
    pub(super) n_min: u32,
}

fn hash(mut x: u64) -> u64 {
    // splitmix64 finaliser.
    x = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    x = (x ^ (x >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    x ^ (x >> 31)
}

/// Two uniform numbers in `[0, 1)` for a sample key.
fn jitter(key: [u64; 5]) -> (f64, f64) {
    let h = key.iter().fold(0x5eed, |h, &k| hash(h ^ k));
    let a = (h >> 11) as f64 / (1u64 << 53) as f64;
    let b = (hash(h) >> 11) as f64 / (1u64 << 53) as f64;
    (a, b)
}

/// Adds colour `v` with weights `scale · wx[dx] · wy[dy]` to the 3x3 target pixels.
fn add(out: &mut Contribution, e: usize, v: DVec4, wx: &[f64; 3], wy: &[f64; 3], scale: f64) {
    for (dy, wyv) in wy.iter().enumerate() {
        for (dx, wxv) in wx.iter().enumerate() {
            let w = wxv * wyv * scale;
            out.sum[e][dy * 3 + dx] += v * w;
            out.weight[e][dy * 3 + dx] += w;
        }
    }
}

/// Whether four corner hits may see one continuous surface: all on one
/// material (the `uv` check [`Integrator::same_uv_map`] decides the rest).
fn continuous(h: &[Hit; 4]) -> bool {
    h.iter().all(|x| x.material == h[0].material)
}

#[allow(clippy::cast_sign_loss)]
fn key(v: i64) -> u64 {
    v as u64
}

impl Integrator {
    fn hit(&self, x: f64, y: f64) -> Option<Hit> {
        self.rays.ray(x, y).and_then(|r| self.bvh.intersect(&r))
    }

    fn shade(&self, h: Option<Hit>) -> DVec4 {
        match h {
            Some(h) => self.signals[h.material].eval(h.uv),
            None => self.background,
        }
    }

    /// Cells spanned per pixel along x and y, from nine probe rays, and the
    /// triangle all nine hit, if they do.
    #[allow(clippy::needless_range_loop)]
    fn footprint(&self, qx: i64, qy: i64) -> (f64, f64, Option<Hit>) {
        let mut uv = [[None; 3]; 3];
        let mut first: Option<Hit> = None;
        let mut same = true;
        for (j, row) in uv.iter_mut().enumerate() {
            for (i, p) in row.iter_mut().enumerate() {
                let h = self.hit(qx as f64 + 0.5 * i as f64, qy as f64 + 0.5 * j as f64);
                match (h, first) {
                    (None, _) => same = false,
                    (Some(h), None) => first = Some(h),
                    (Some(h), Some(f)) => same &= h.tri == f.tri,
                }
                *p = h.map(|h| h.uv * self.signals[h.material].cells_per_uv());
            }
        }
        let span = |a: Option<DVec2>, b: Option<DVec2>| match (a, b) {
            (Some(a), Some(b)) => 2.0 * (b - a).abs().max_element(),
            _ => 0.0,
        };
        let (mut ex, mut ey) = (0.0f64, 0.0f64);
        for k in 0..3 {
            for l in 0..2 {
                ex = ex.max(span(uv[k][l], uv[k][l + 1]));
                ey = ey.max(span(uv[l][k], uv[l + 1][k]));
            }
        }
        (ex, ey, first.filter(|_| same))
    }

    fn strata(&self, extent: f64) -> u32 {
        let n = (extent / TARGET_CELLS).ceil();
        if n.is_finite() && n > f64::from(self.n_min) {
            #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
            let n = n.min(f64::from(N_MAX)) as u32;
            n
        } else {
            self.n_min
        }
    }

    /// Integrates support pixel `(qx, qy)` for both estimates.
    pub fn contribution(&self, qx: i64, qy: i64, s: &mut Scratch) -> Contribution {
        let mut out = Contribution::default();
        let (ex, ey, inside) = self.footprint(qx, qy);
        let (bx, by) = (self.strata(ex), self.strata(ey));
        for e in 0..2usize {
            let (nx, ny) = (bx + e as u32, by + e as u32);
            self.estimate(qx, qy, (nx, ny), inside, e, s, &mut out);
        }
        out
    }

    /// Both estimates of pixel `(x, y)` by itself (its support pixels' share of
    /// it), linear RGBA: what [`super::render_reference`] assembles for every
    /// pixel, for checking single pixels.
    pub fn pixel(&self, x: i64, y: i64, s: &mut Scratch) -> [DVec4; 2] {
        let reach = self.filter.reach();
        let mut sum = [DVec4::ZERO; 2];
        let mut weight = [0.0; 2];
        for dy in -reach..=reach {
            for dx in -reach..=reach {
                // Support pixel q = p − d sees p at offset +d.
                let c = self.contribution(x - dx, y - dy, s);
                let k = ((dy + 1) * 3 + dx + 1) as usize;
                for e in 0..2 {
                    sum[e] += c.sum[e][k];
                    weight[e] += c.weight[e][k];
                }
            }
        }
        [0, 1].map(|e| {
            if weight[e] > 0.0 {
                sum[e] / weight[e]
            } else {
                self.background
            }
        })
    }

    /// Whether corners on other triangles than the first corner's get (nearly)
    /// the texture coordinates the first triangle's plane extrapolates there: a
    /// mesh edge with a continuous `uv` map. Fails at `uv` seams (such as the
    /// duplicated pole vertices of a UV sphere), which are then point-sampled.
    fn same_uv_map(
        &self,
        h: &[Hit; 4],
        fx: f64,
        fy: f64,
        (i, j): (usize, usize),
        (nxf, nyf): (f64, f64),
    ) -> bool {
        if h.iter().all(|x| x.tri == h[0].tri) {
            return true;
        }
        let cells = self.signals[h[0].material].cells_per_uv();
        let corners = [(0, 0), (1, 0), (1, 1), (0, 1)];
        h.iter().zip(corners).all(|(x, (di, dj))| {
            if x.tri == h[0].tri {
                return true;
            }
            let px = fx + (i + di) as f64 / nxf;
            let py = fy + (j + dj) as f64 / nyf;
            self.rays
                .ray(px, py)
                .and_then(|r| self.bvh.uv_on_plane(h[0].tri, &r))
                .is_some_and(|uv| ((uv - x.uv) * cells).abs().max_element() < UV_TOLERANCE)
        })
    }

    /// Filter weights of `[a, b]` (offsets within pixel `q`) for the pixels
    /// `q − 1`, `q`, `q + 1` along one axis.
    fn w3(&self, a: f64, b: f64) -> [f64; 3] {
        // Relative to the centre of pixel q + d: a − 0.5 − d.
        let f = self.filter;
        [-1.0, 0.0, 1.0].map(|d| f.weight1d(a - 0.5 - d, b - 0.5 - d))
    }

    /// The hit at image point `(x, y)`. With `inside` (a pixel whose corners
    /// all hit that triangle) every point of the pixel is on it: only its plane
    /// is intersected.
    fn hit_in(&self, x: f64, y: f64, inside: Option<Hit>) -> Option<Hit> {
        match inside {
            Some(t) => {
                let r = self.rays.ray(x, y)?;
                let uv = self.bvh.uv_on_plane(t.tri, &r)?;
                Some(Hit { uv, ..t })
            }
            None => self.hit(x, y),
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn estimate(
        &self,
        qx: i64,
        qy: i64,
        (nx, ny): (u32, u32),
        inside: Option<Hit>,
        e: usize,
        s: &mut Scratch,
        out: &mut Contribution,
    ) {
        let (fx, fy) = (qx as f64, qy as f64);
        let (nxf, nyf) = (f64::from(nx), f64::from(ny));
        let stride = nx as usize + 1;
        s.hits.clear();
        for j in 0..=ny {
            for i in 0..=nx {
                let h = self.hit_in(fx + f64::from(i) / nxf, fy + f64::from(j) / nyf, inside);
                s.hits.push(h);
            }
        }
        s.wx.clear();
        s.wx.extend((0..nx).map(|i| self.w3(f64::from(i) / nxf, f64::from(i + 1) / nxf)));
        s.wy.clear();
        s.wy.extend((0..ny).map(|j| self.w3(f64::from(j) / nyf, f64::from(j + 1) / nyf)));
        let seed = [e as u64, key(qx), key(qy)];
        for j in 0..ny as usize {
            for i in 0..nx as usize {
                let c = [
                    s.hits[j * stride + i],
                    s.hits[j * stride + i + 1],
                    s.hits[(j + 1) * stride + i + 1],
                    s.hits[(j + 1) * stride + i],
                ];
                let (wx, wy) = (s.wx[i], s.wy[j]);
                let done = match c {
                    [None, None, None, None] => {
                        add(out, e, self.background, &wx, &wy, 1.0);
                        true
                    }
                    [Some(a), Some(b), Some(cc), Some(d)]
                        if continuous(&[a, b, cc, d])
                            && self.same_uv_map(&[a, b, cc, d], fx, fy, (i, j), (nxf, nyf)) =>
                    {
                        let quad = [a.uv, b.uv, cc.uv, d.uv];
                        let sig = &self.signals[a.material];
                        if self.filter == PixelFilter::Box {
                            sig.integrate(&quad)
                                .map(|v| add(out, e, v, &wx, &wy, 1.0))
                                .is_some()
                        } else {
                            // Each constant piece is weighted at its centroid (exact for a
                            // weight linear over the piece); a stratum of one piece takes
                            // the filter's exact integral over the stratum.
                            let ex = ((b.uv - a.uv) + (cc.uv - d.uv)) / 2.0;
                            let ey = ((d.uv - a.uv) + (cc.uv - b.uv)) / 2.0;
                            let det = ex.perp_dot(ey);
                            let mid = (a.uv + b.uv + cc.uv + d.uv) / 4.0;
                            let area = 1.0 / (nxf * nyf);
                            let f = self.filter;
                            sig.pieces(&quad, |v, frac, cen| {
                                if frac >= 1.0 || det == 0.0 || !det.is_finite() {
                                    add(out, e, v, &wx, &wy, frac);
                                    return;
                                }
                                let r = cen - mid;
                                let lx = (0.5 + r.perp_dot(ey) / det).clamp(0.0, 1.0);
                                let ly = (0.5 + ex.perp_dot(r) / det).clamp(0.0, 1.0);
                                let x = (i as f64 + lx) / nxf;
                                let y = (j as f64 + ly) / nyf;
                                let gx = [-1.0, 0.0, 1.0].map(|dd| f.density1d(x - 0.5 - dd));
                                let gy = [-1.0, 0.0, 1.0].map(|dd| f.density1d(y - 0.5 - dd));
                                add(out, e, v, &gx, &gy, frac * area);
                            })
                        }
                    }
                    _ => false,
                };
                if done {
                    out.exact += 1;
                    continue;
                }
                out.sampled += 1;
                let edge = !(c.iter().all(Option::is_some)
                    && c.iter().all(|h| h.map(|h| h.tri) == c[0].map(|h| h.tri)));
                let m = if edge { M_EDGE } else { M_TEXTURE };
                let mf = f64::from(m);
                let stratum = (j * stride + i) as u64;
                for b in 0..m {
                    for a in 0..m {
                        let (ja, jb) =
                            jitter([seed[0], seed[1], seed[2], stratum, u64::from(b * m + a)]);
                        let x0 = (i as f64 + f64::from(a) / mf) / nxf;
                        let x1 = (i as f64 + f64::from(a + 1) / mf) / nxf;
                        let y0 = (j as f64 + f64::from(b) / mf) / nyf;
                        let y1 = (j as f64 + f64::from(b + 1) / mf) / nyf;
                        let x = x0 + (x1 - x0) * ja;
                        let y = y0 + (y1 - y0) * jb;
                        let v = self.shade(self.hit_in(fx + x, fy + y, inside));
                        add(out, e, v, &self.w3(x0, x1), &self.w3(y0, y1), 1.0);
                    }
                }
            }
        }
    }
}
