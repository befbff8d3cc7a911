//! Rasterizer oracles, through the public API (`rasterizer::render`) and across crates.
//!
//! Every expectation is derived from the documented conventions (see `rasterizer::setup`),
//! independently of the implementation:
//!
//! * row 0 is the top row, pixel `(c, r)` has its centre at `(c + 0.5, r + 0.5)`,
//!   `x_img = (x_ndc + 1)·W/2`, `y_img = (1 − y_ndc)·H/2`;
//! * vertices are snapped to 1/256 px (round-half-even of the f32 GL window coordinate
//!   minus GL's half-pixel offset), see [`snapped`];
//! * the fill rule is top-left in the upright image; the depth test is LESS.
//!
//! Coverage is observed with a recording shader ([`Recorder`]) that logs every lane of
//! every shaded quad: its pixel, whether it is live, its attributes and its depth.

use std::cmp::Ordering;
use std::collections::HashMap;

use glam::{DMat4, DVec2, DVec3, DVec4, Vec4};
use proptest::prelude::*;
use rasterizer::frame::Frame;
use rasterizer::{
    ClipVertex, CullMode, Derivatives, Draw, PlaneArithmetic, Quad, QuadShader, RenderSettings,
    Target,
};
use texrast::render::{render_scene, render_scene_into, FilterChoice, RenderOptions, Rendered};

// ---------------------------------------------------------------------------------------
// Recording shader and render helpers
// ---------------------------------------------------------------------------------------

/// One lane of one shaded quad.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Lane<const N: usize> {
    x: u32,
    y: u32,
    draw: u32,
    live: bool,
    attrs: [f32; N],
    depth: f32,
}

/// Logs every lane it shades; the colour encodes the draw number.
#[derive(Debug)]
struct Recorder {
    draw: u32,
}

fn id_colour(draw: u32) -> Vec4 {
    let id = draw + 1;
    Vec4::new(
        (id & 255) as f32 / 255.0,
        ((id >> 8) & 255) as f32 / 255.0,
        0.0,
        1.0,
    )
}

impl<const N: usize> QuadShader<N> for Recorder {
    type Local = Vec<Lane<N>>;

    fn shade(&self, q: &Quad<N>, local: &mut Vec<Lane<N>>) -> [Vec4; 4] {
        assert!(
            q.x % 2 == 0 && q.y % 2 == 0,
            "quad at odd ({}, {})",
            q.x,
            q.y
        );
        assert!(q.mask != 0 && q.mask < 16, "mask {:#b}", q.mask);
        for lane in 0..4u32 {
            local.push(Lane {
                x: q.x + lane % 2,
                y: q.y + lane / 2,
                draw: self.draw,
                live: q.mask >> lane & 1 == 1,
                attrs: std::array::from_fn(|k| q.attrs[k][lane as usize]),
                depth: q.depth[lane as usize],
            });
        }
        [id_colour(self.draw); 4]
    }

    fn merge(total: &mut Vec<Lane<N>>, part: Vec<Lane<N>>) {
        total.extend(part);
    }
}

/// Settings for coverage tests: black clear, a clear depth no fragment can fail against.
fn settings(width: u32, height: u32, cull: CullMode) -> RenderSettings {
    RenderSettings {
        width,
        height,
        clear: [0, 0, 0, 0],
        clear_depth: 2.0,
        cull,
        planes: PlaneArithmetic::Gl,
    }
}

/// [`settings`] with the given plane arithmetic.
fn settings_with(
    width: u32,
    height: u32,
    cull: CullMode,
    planes: PlaneArithmetic,
) -> RenderSettings {
    RenderSettings {
        planes,
        ..settings(width, height, cull)
    }
}

/// Renders indexed draws with one [`Recorder`] per draw (draw `d` records `draw = d`).
fn run<const N: usize>(
    settings: &RenderSettings,
    draws: &[(&[ClipVertex<N>], &[u32])],
) -> Frame<Vec<Lane<N>>> {
    let shaders: Vec<Recorder> = (0..draws.len())
        .map(|d| Recorder { draw: d as u32 })
        .collect();
    let draws: Vec<Draw<'_, Recorder, N>> = draws
        .iter()
        .zip(&shaders)
        .map(|(&(vertices, indices), shader)| Draw {
            vertices,
            indices,
            shader,
        })
        .collect();
    rasterizer::render(settings, &draws).expect("valid frame")
}

/// Renders unindexed triangles, one draw per triangle.
fn run_tris<const N: usize>(
    settings: &RenderSettings,
    tris: &[[ClipVertex<N>; 3]],
) -> Frame<Vec<Lane<N>>> {
    let idx = [0u32, 1, 2];
    let draws: Vec<(&[ClipVertex<N>], &[u32])> = tris.iter().map(|t| (&t[..], &idx[..])).collect();
    run(settings, &draws)
}

/// Live hits per pixel, row-major.
fn hits<const N: usize>(lanes: &[Lane<N>], width: u32, height: u32) -> Vec<u32> {
    let mut h = vec![0u32; (width * height) as usize];
    for l in lanes.iter().filter(|l| l.live) {
        assert!(
            l.x < width && l.y < height,
            "live lane ({}, {}) outside the {width}x{height} target",
            l.x,
            l.y
        );
        h[(l.y * width + l.x) as usize] += 1;
    }
    h
}

/// Which draw covered each pixel (`None`: no draw). Panics on a pixel hit twice.
fn owners<const N: usize>(lanes: &[Lane<N>], width: u32, height: u32) -> Vec<Option<u32>> {
    let mut o = vec![None; (width * height) as usize];
    for l in lanes.iter().filter(|l| l.live) {
        let slot = &mut o[(l.y * width + l.x) as usize];
        assert!(
            slot.is_none(),
            "pixel ({}, {}) covered by draws {:?} and {}",
            l.x,
            l.y,
            slot,
            l.draw
        );
        *slot = Some(l.draw);
    }
    o
}

fn vertex<const N: usize>(pos: Vec4, attrs: [f32; N]) -> ClipVertex<N> {
    ClipVertex { pos, attrs }
}

/// Clip-space position of the upright window point `(x, y)` (pixels) with NDC depth `z`
/// and homogeneous coordinate `w`.
fn clip_at(x: f64, y: f64, z: f64, w: f64, width: u32, height: u32) -> Vec4 {
    let xn = 2.0 * x / f64::from(width) - 1.0;
    let yn = 1.0 - 2.0 * y / f64::from(height);
    Vec4::new((xn * w) as f32, (yn * w) as f32, (z * w) as f32, w as f32)
}

/// Where the documented conventions put a clip-space vertex (inside the guard band):
/// GL window coordinates in f32 (`x_ndc·W/2 + W/2`, one fused multiply-add), snapped to
/// 1/256 px with round-half-even after subtracting GL's half-pixel offset, then flipped to
/// the upright frame. Upright pixels; pixel centres at `k + 0.5`.
fn snapped(p: Vec4, width: u32, height: u32) -> DVec2 {
    let (hw, hh) = (width as f32 * 0.5, height as f32 * 0.5);
    let rhw = 1.0 / p.w;
    let xw = (p.x * rhw).mul_add(hw, hw);
    let yw = (p.y * rhw).mul_add(hh, hh);
    let snap = |v: f32| (f64::from(v - 0.5) * 256.0).round_ties_even();
    DVec2::new(
        (snap(xw) + 128.0) / 256.0,
        (f64::from(height) * 256.0 - 128.0 - snap(yw)) / 256.0,
    )
}

/// The exact (unsnapped, f64) upright window position of a clip-space vertex.
fn exact_window(p: Vec4, width: u32, height: u32) -> DVec2 {
    let (x, y, w) = (f64::from(p.x), f64::from(p.y), f64::from(p.w));
    DVec2::new(
        (x / w + 1.0) * f64::from(width) / 2.0,
        (1.0 - y / w) * f64::from(height) / 2.0,
    )
}

fn cross(o: DVec2, a: DVec2, b: DVec2) -> f64 {
    (a - o).perp_dot(b - o)
}

fn dist_to_segment(p: DVec2, a: DVec2, b: DVec2) -> f64 {
    let ab = b - a;
    let len2 = ab.length_squared();
    let t = if len2 > 0.0 {
        ((p - a).dot(ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + ab * t - p).length()
}

/// Distance from `p` to the infinite line through `a` and `b`.
fn dist_to_line(p: DVec2, a: DVec2, b: DVec2) -> f64 {
    cross(a, b, p).abs() / (b - a).length()
}

/// Crossing-number point-in-polygon test against a set of boundary segments.
fn inside_boundary(p: DVec2, edges: &[(DVec2, DVec2)]) -> bool {
    let mut inside = false;
    for &(a, b) in edges {
        if (a.y > p.y) != (b.y > p.y) {
            let x = a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y);
            if x > p.x {
                inside = !inside;
            }
        }
    }
    inside
}

fn centre(c: u32, r: u32) -> DVec2 {
    DVec2::new(f64::from(c) + 0.5, f64::from(r) + 0.5)
}

// ---------------------------------------------------------------------------------------
// 1. Watertightness
// ---------------------------------------------------------------------------------------

/// A mesh point: upright window position (pixels) and the clip `w` it is lifted to.
#[derive(Clone, Copy, Debug)]
struct Pt {
    x: f64,
    y: f64,
    w: f64,
    /// Far beyond the guard band: the clipper must cut the triangles using it.
    far: bool,
}

#[derive(Clone, Debug)]
enum Topo {
    /// Triangles given directly (grids).
    Fixed(Vec<[usize; 3]>),
    /// A fan around point 0 through the other points, sorted by angle after snapping.
    Fan,
    /// Convex hull of all points, triangulated as a fan from one hull vertex.
    HullFan,
    /// Convex hull of all points, triangulated as a zig-zag strip.
    HullStrip,
}

#[derive(Clone, Debug)]
struct MeshCase {
    width: u32,
    height: u32,
    pts: Vec<Pt>,
    topo: Topo,
    /// Per triangle: rotation (`% 3`) and reversal (`/ 3 % 2`) of its vertex order.
    order: Vec<u8>,
}

/// Where the rasterizer puts each point: snapped inside the guard band, exact beyond it.
fn oracle_positions(case: &MeshCase, clip: &[Vec4]) -> Vec<DVec2> {
    case.pts
        .iter()
        .zip(clip)
        .map(|(p, &c)| {
            if p.far {
                exact_window(c, case.width, case.height)
            } else {
                snapped(c, case.width, case.height)
            }
        })
        .collect()
}

/// Strict convex hull (collinear points dropped), consistently oriented (`cross > 0`).
fn convex_hull(pos: &[DVec2]) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..pos.len()).collect();
    idx.sort_by(|&a, &b| {
        (pos[a].x, pos[a].y)
            .partial_cmp(&(pos[b].x, pos[b].y))
            .unwrap()
    });
    idx.dedup_by(|a, b| pos[*a] == pos[*b]);
    if idx.len() < 3 {
        return idx;
    }
    let mut hull: Vec<usize> = Vec::new();
    for pass in 0..2 {
        let start = hull.len();
        let seq: Vec<usize> = if pass == 0 {
            idx.clone()
        } else {
            idx.iter().rev().copied().collect()
        };
        for &i in &seq {
            while hull.len() >= start + 2
                && cross(pos[hull[hull.len() - 2]], pos[hull[hull.len() - 1]], pos[i]) <= 0.0
            {
                hull.pop();
            }
            hull.push(i);
        }
        hull.pop();
    }
    hull
}

/// Sorts directions by angle in `[0, 2π)` exactly (half-plane, then cross product).
fn angle_cmp(u: DVec2, v: DVec2) -> Ordering {
    let half = |d: DVec2| u8::from(!(d.y > 0.0 || (d.y == 0.0 && d.x > 0.0)));
    half(u).cmp(&half(v)).then_with(|| {
        let c = u.perp_dot(v);
        if c > 0.0 {
            Ordering::Less
        } else if c < 0.0 {
            Ordering::Greater
        } else {
            Ordering::Equal
        }
    })
}

fn triangulate(case: &MeshCase, pos: &[DVec2]) -> Vec<[usize; 3]> {
    match &case.topo {
        Topo::Fixed(t) => t.clone(),
        Topo::Fan => {
            let c = pos[0];
            let mut rim: Vec<usize> = (1..pos.len()).filter(|&i| pos[i] != c).collect();
            rim.sort_by(|&a, &b| angle_cmp(pos[a] - c, pos[b] - c));
            // One rim point per direction (collinear neighbours would form T-junctions).
            rim.dedup_by(|a, b| {
                let (u, v) = (pos[*a] - c, pos[*b] - c);
                u.perp_dot(v) == 0.0 && u.dot(v) > 0.0
            });
            let n = rim.len();
            let mut tris = Vec::new();
            for k in 0..n {
                let (a, b) = (rim[k], rim[(k + 1) % n]);
                // Skip the gap of an open fan (angle >= π) and the wrap of a 2-point rim.
                if n >= 2 && a != b && cross(c, pos[a], pos[b]) > 0.0 {
                    tris.push([0, a, b]);
                }
            }
            if n == 2 && tris.len() == 2 {
                tris.pop();
            }
            tris
        }
        Topo::HullFan | Topo::HullStrip => {
            let h = convex_hull(pos);
            let m = h.len();
            if m < 3 {
                return Vec::new();
            }
            let mut seq: Vec<[usize; 3]> = Vec::new();
            if matches!(case.topo, Topo::HullFan) {
                for k in 1..m - 1 {
                    seq.push([0, k, k + 1]);
                }
            } else {
                let mut order = vec![0usize];
                let (mut lo, mut hi) = (1usize, m - 1);
                let mut take_lo = true;
                while lo <= hi {
                    if take_lo {
                        order.push(lo);
                        lo += 1;
                    } else {
                        order.push(hi);
                        hi -= 1;
                    }
                    take_lo = !take_lo;
                }
                for w in order.windows(3) {
                    let mut t = [w[0], w[1], w[2]];
                    // Hull order keeps every triangle of a convex polygon positively wound.
                    t.sort_unstable();
                    seq.push(t);
                }
            }
            seq.into_iter().map(|t| t.map(|k| h[k])).collect()
        }
    }
}

/// Renders `case` with one depth per triangle (decreasing, so every covered pixel is
/// live) and checks that each pixel is hit at most once, exactly once when its centre is
/// inside the union of the triangles and zero times when outside (pixel centres within
/// 1e-3 px of the union's boundary are not classified).
fn check_watertight(case: &MeshCase) -> Result<(), TestCaseError> {
    let (width, height) = (case.width, case.height);
    let clip: Vec<Vec4> = case
        .pts
        .iter()
        .map(|p| clip_at(p.x, p.y, 0.0, p.w, width, height))
        .collect();
    let pos = oracle_positions(case, &clip);
    let tris = triangulate(case, &pos);
    // The generators build proper triangulations: consistently wound, no fold-over.
    let sign: Vec<f64> = tris
        .iter()
        .map(|t| cross(pos[t[0]], pos[t[1]], pos[t[2]]))
        .collect();
    prop_assert!(
        sign.iter().all(|&s| s > 0.0) || sign.iter().all(|&s| s < 0.0),
        "generator produced a folded mesh: {sign:?}"
    );

    let n = tris.len();
    let verts: Vec<[ClipVertex<0>; 3]> = tris
        .iter()
        .enumerate()
        .map(|(i, t)| {
            let z = 0.9 - 1.6 * (i as f64 + 1.0) / (n as f64 + 1.0);
            let o = case.order[i % case.order.len()];
            let r = usize::from(o % 3);
            let mut k = [t[r], t[(r + 1) % 3], t[(r + 2) % 3]];
            if o / 3 % 2 == 1 {
                k.swap(1, 2);
            }
            k.map(|j| {
                let c = clip[j];
                vertex(Vec4::new(c.x, c.y, z as f32 * c.w, c.w), [])
            })
        })
        .collect();
    let flat: Vec<ClipVertex<0>> = verts.iter().flatten().copied().collect();
    let indices: Vec<u32> = (0..flat.len() as u32).collect();
    let frame = run(
        &settings(width, height, CullMode::None),
        &[(&flat, &indices)],
    );
    let h = hits(&frame.shader, width, height);

    let mut edge_count: HashMap<(usize, usize), u32> = HashMap::new();
    for t in &tris {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            *edge_count.entry((a.min(b), a.max(b))).or_default() += 1;
        }
    }
    let boundary: Vec<(DVec2, DVec2)> = edge_count
        .iter()
        .filter(|(_, &c)| c == 1)
        .map(|(&(a, b), _)| (pos[a], pos[b]))
        .collect();

    let mut inside = 0u64;
    for r in 0..height {
        for c in 0..width {
            let got = h[(r * width + c) as usize];
            prop_assert!(got <= 1, "pixel ({c}, {r}) hit {got} times");
            let p = centre(c, r);
            if boundary
                .iter()
                .any(|&(a, b)| dist_to_segment(p, a, b) <= 1e-3)
            {
                continue;
            }
            let expected = u32::from(inside_boundary(p, &boundary));
            inside += u64::from(expected);
            prop_assert_eq!(
                got,
                expected,
                "pixel ({}, {}) (centre {:?}) hit {} times, expected {}",
                c,
                r,
                p,
                got,
                expected
            );
        }
    }
    let total: u64 = h.iter().map(|&x| u64::from(x)).sum();
    prop_assert_eq!(frame.stats.triangles_in, n as u64);
    prop_assert_eq!(frame.stats.pixels_covered, total);
    prop_assert_eq!(frame.stats.pixels_written, total);
    prop_assert!(total >= inside);
    Ok(())
}

fn quantize(v: f64, on: bool) -> f64 {
    if on {
        (v * 2.0).round() / 2.0
    } else {
        v
    }
}

const W_CHOICES: [f64; 4] = [1.0, 0.37, 2.5, 16.0];

/// Grids of jittered quads, each split along a random diagonal. Jitter stays below a
/// quarter cell, which keeps every quad strictly convex (either diagonal is valid).
fn grid_case() -> impl Strategy<Value = MeshCase> {
    (
        64u32..=200,
        64u32..=150,
        1usize..=9,
        1usize..=9,
        any::<bool>(),
    )
        .prop_flat_map(|(w, h, nx, ny, quant)| {
            let nv = (nx + 1) * (ny + 1);
            (
                Just((w, h, nx, ny, quant)),
                (-0.6f64..0.6, -0.6f64..0.6, 0.1f64..1.7, 0.1f64..1.7),
                prop::collection::vec((-1.0f64..1.0, -1.0f64..1.0, 0usize..4), nv),
                prop::collection::vec(any::<bool>(), nx * ny),
                prop::collection::vec(0u8..6, 1..64),
            )
        })
        .prop_map(
            |((w, h, nx, ny, quant), (ox, oy, ex, ey), jit, diag, order)| {
                let min_cell = if quant { 6.0 } else { 3.0 };
                let cw = (ex * f64::from(w) / nx as f64).max(min_cell);
                let ch = (ey * f64::from(h) / ny as f64).max(min_cell);
                let amp = if quant { 0.15 } else { 0.24 };
                let (x0, y0) = (ox * f64::from(w), oy * f64::from(h));
                let mut pts = Vec::new();
                for j in 0..=ny {
                    for i in 0..=nx {
                        let (jx, jy, wc) = jit[j * (nx + 1) + i];
                        pts.push(Pt {
                            x: quantize(x0 + (i as f64 + amp * jx) * cw, quant),
                            y: quantize(y0 + (j as f64 + amp * jy) * ch, quant),
                            w: W_CHOICES[wc],
                            far: false,
                        });
                    }
                }
                let v = |i: usize, j: usize| j * (nx + 1) + i;
                let mut tris = Vec::new();
                for j in 0..ny {
                    for i in 0..nx {
                        let (a, b, c, d) = (v(i, j), v(i + 1, j), v(i + 1, j + 1), v(i, j + 1));
                        if diag[j * nx + i] {
                            tris.push([a, b, c]);
                            tris.push([a, c, d]);
                        } else {
                            tris.push([a, b, d]);
                            tris.push([b, c, d]);
                        }
                    }
                }
                MeshCase {
                    width: w,
                    height: h,
                    pts,
                    topo: Topo::Fixed(tris),
                    order,
                }
            },
        )
}

/// Fans around a centre with random angles; a share of the rim points follow their
/// predecessor at a tiny angle (1e-7..1e-2 rad), giving slivers.
fn fan_case() -> impl Strategy<Value = MeshCase> {
    (
        64u32..=200,
        64u32..=150,
        (-0.25f64..1.25, -0.25f64..1.25, 0.02f64..1.5),
        prop::collection::vec(
            (
                0.0f64..std::f64::consts::TAU,
                0.3f64..1.0,
                any::<bool>(),
                -7.0f64..-2.0,
                0usize..4,
            ),
            2..40,
        ),
        any::<bool>(),
        prop::collection::vec(0u8..6, 1..64),
    )
        .prop_map(|(w, h, (cx, cy, rf), rim, quant, order)| {
            let (fw, fh) = (f64::from(w), f64::from(h));
            let (cx, cy) = (cx * fw, cy * fh);
            let radius = (rf * fw.max(fh)).max(4.0);
            let mut pts = vec![Pt {
                x: quantize(cx, quant),
                y: quantize(cy, quant),
                w: 1.0,
                far: false,
            }];
            let mut prev = 0.0;
            for (k, &(a, r, sliver, e, wc)) in rim.iter().enumerate() {
                let angle = if sliver && k > 0 {
                    prev + 10f64.powf(e)
                } else {
                    a
                };
                prev = angle;
                pts.push(Pt {
                    x: quantize(cx + radius * r * angle.cos(), quant),
                    y: quantize(cy + radius * r * angle.sin(), quant),
                    w: W_CHOICES[wc],
                    far: false,
                });
            }
            MeshCase {
                width: w,
                height: h,
                pts,
                topo: Topo::Fan,
                order,
            }
        })
}

/// Random points in and around the viewport, triangulated (fan or strip) over their
/// convex hull; optionally one point 5e6..1e7 px away, beyond the guard band. Half of the
/// point sets lie on an ellipse, so that the hull keeps (nearly) all of them and the fan
/// and strip are made of long slivers.
fn hull_case() -> impl Strategy<Value = MeshCase> {
    (
        64u32..=200,
        64u32..=150,
        prop::collection::vec((-0.3f64..1.3, -0.3f64..1.3, 0usize..4), 3..40),
        prop::option::weighted(0.3, (0.0f64..std::f64::consts::TAU, 5e6f64..1e7)),
        (any::<bool>(), any::<bool>(), any::<bool>()),
        prop::collection::vec(0u8..6, 1..64),
    )
        .prop_map(|(w, h, raw, far, (strip, quant, ellipse), order)| {
            let (fw, fh) = (f64::from(w), f64::from(h));
            let place = |x: f64, y: f64| {
                if ellipse {
                    // x picks the angle, y the ellipse's size (same for every point: the
                    // first point's y).
                    let a = (x + 0.3) / 1.6 * std::f64::consts::TAU;
                    let s = 0.2 + (raw[0].1 + 0.3) / 1.6 * 0.6;
                    (fw * (0.5 + s * a.cos()), fh * (0.5 + 0.8 * s * a.sin()))
                } else {
                    (x * fw, y * fh)
                }
            };
            let mut pts: Vec<Pt> = raw
                .iter()
                .map(|&(x, y, wc)| {
                    let (x, y) = place(x, y);
                    Pt {
                        x: quantize(x, quant),
                        y: quantize(y, quant),
                        w: W_CHOICES[wc],
                        far: false,
                    }
                })
                .collect();
            if let Some((a, d)) = far {
                pts.push(Pt {
                    x: fw / 2.0 + d * a.cos(),
                    y: fh / 2.0 + d * a.sin(),
                    w: 1.0,
                    far: true,
                });
            }
            MeshCase {
                width: w,
                height: h,
                pts,
                topo: if strip {
                    Topo::HullStrip
                } else {
                    Topo::HullFan
                },
                order,
            }
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn watertight_jittered_grids(case in grid_case()) {
        check_watertight(&case)?;
    }

    #[test]
    fn watertight_fans_with_slivers(case in fan_case()) {
        check_watertight(&case)?;
    }

    #[test]
    fn watertight_convex_point_sets(case in hull_case()) {
        check_watertight(&case)?;
    }
}

/// A fan of 64 slivers around a pixel centre (every triangle shares the centre vertex and
/// the top-left rule must hand the centre pixel to exactly one of them).
#[test]
fn watertight_fan_around_a_pixel_centre() {
    let pts: Vec<Pt> = std::iter::once((40.5, 30.5))
        .chain((0..64).map(|k| {
            // Uneven angles, some gaps tiny.
            let a =
                f64::from(k) * std::f64::consts::TAU / 64.0 + if k % 3 == 0 { 0.0 } else { 1e-4 };
            (40.5 + 25.0 * a.cos(), 30.5 + 25.0 * a.sin())
        }))
        .map(|(x, y)| Pt {
            x,
            y,
            w: 1.0,
            far: false,
        })
        .collect();
    let case = MeshCase {
        width: 80,
        height: 64,
        pts,
        topo: Topo::Fan,
        order: vec![0, 4, 2, 3, 1, 5, 2],
    };
    check_watertight(&case).unwrap();
}

// ---------------------------------------------------------------------------------------
// 2. Top-left fill rule
// ---------------------------------------------------------------------------------------

/// A vertex at upright pixel position `(x, y)` on a `size`×`size` target (`size` a power
/// of two, so half-pixel positions are exact all the way through the viewport transform).
fn px<const N: usize>(x: f64, y: f64, z: f64, size: u32, attrs: [f32; N]) -> ClipVertex<N> {
    vertex(clip_at(x, y, z, 1.0, size, size), attrs)
}

/// The six vertex orders of a triangle (three rotations, both windings).
fn orders<T: Copy>(t: [T; 3]) -> [[T; 3]; 6] {
    let [a, b, c] = t;
    [
        [a, b, c],
        [b, c, a],
        [c, a, b],
        [a, c, b],
        [c, b, a],
        [b, a, c],
    ]
}

/// Renders two triangles (draws 0 and 1) in every vertex order and checks the owner of
/// every pixel against `expected(c, r)`.
fn check_owners(
    size: u32,
    t0: [(f64, f64); 3],
    t1: [(f64, f64); 3],
    expected: impl Fn(i64, i64) -> Option<u32>,
) {
    let mk = |t: [(f64, f64); 3], z: f64| t.map(|(x, y)| px::<0>(x, y, z, size, []));
    for (o0, o1) in orders(mk(t0, 0.5)).iter().zip(orders(mk(t1, 0.25))) {
        let frame = run_tris(&settings(size, size, CullMode::None), &[*o0, o1]);
        let own = owners(&frame.shader, size, size);
        for r in 0..size {
            for c in 0..size {
                assert_eq!(
                    own[(r * size + c) as usize],
                    expected(i64::from(c), i64::from(r)),
                    "pixel ({c}, {r}), triangles {t0:?} / {t1:?}"
                );
            }
        }
        // The image agrees with the shader's view of coverage.
        for r in 0..size {
            for c in 0..size {
                let want = match expected(i64::from(c), i64::from(r)) {
                    Some(d) => rasterizer::shader::to_rgba8(id_colour(d)),
                    None => [0; 4],
                };
                assert_eq!(frame.image.pixel(c, r), want, "image pixel ({c}, {r})");
            }
        }
    }
}

/// Corners `(x0, y0, x1, y1)` of the square `[a+0.5, a+n+0.5] × [b+0.5, b+n+0.5]`,
/// whose edges run through pixel centres.
fn square_corners(a: i32, b: i32, n: i32) -> (f64, f64, f64, f64) {
    let (a, b, n) = (f64::from(a), f64::from(b), f64::from(n));
    (a + 0.5, b + 0.5, a + n + 0.5, b + n + 0.5)
}

/// Square-local pixel coordinates `(c − a, r − b)`, `None` outside the `n`×`n` pixels
/// whose centres lie on or inside the square.
fn square_local(c: i64, r: i64, a: i64, b: i64, n: i64) -> Option<(i64, i64)> {
    let (i, j) = (c - a, r - b);
    (i >= 0 && j >= 0 && i < n && j < n).then_some((i, j))
}

/// A square with corners on pixel centres, split along its anti-diagonal (which runs
/// through pixel centres). Square `[a+0.5, a+n+0.5] × [b+0.5, b+n+0.5]`; local pixel
/// coordinates `i = c − a`, `j = r − b`.
///
/// * T0 = upper-left half: top edge and left edge included, the anti-diagonal is its
///   bottom-right edge (excluded): owns `i, j >= 0, i + j < n`.
/// * T1 = lower-right half: bottom and right edges excluded, the anti-diagonal is its
///   top-left edge (included): owns `i, j <= n − 1, i + j >= n`.
#[test]
fn fill_rule_square_split_along_the_anti_diagonal() {
    for (size, a, b, n) in [
        (64, 0, 0, 4),
        (128, 61, 62, 5),
        (128, 120, 3, 10),
        (64, 7, 50, 14),
    ] {
        let (x0, y0, x1, y1) = square_corners(a, b, n);
        let t0 = [(x0, y0), (x1, y0), (x0, y1)];
        let t1 = [(x1, y1), (x0, y1), (x1, y0)];
        let (a, b, n) = (i64::from(a), i64::from(b), i64::from(n));
        check_owners(size, t0, t1, |c, r| {
            let (i, j) = square_local(c, r, a, b, n)?;
            if i + j < n {
                Some(0)
            } else {
                Some(1)
            }
        });
    }
}

/// The same square split along its main diagonal `x − x0 = y − y0`.
///
/// * T0 = upper-right half: the diagonal is its left edge (included): owns `0 <= j <= i <= n − 1`.
/// * T1 = lower-left half: the diagonal is its right edge (excluded): owns `0 <= i < j <= n − 1`.
#[test]
fn fill_rule_square_split_along_the_main_diagonal() {
    for (size, a, b, n) in [
        (64, 0, 0, 4),
        (128, 61, 62, 5),
        (128, 3, 120, 10),
        (64, 50, 7, 14),
    ] {
        let (x0, y0, x1, y1) = square_corners(a, b, n);
        let t0 = [(x0, y0), (x1, y0), (x1, y1)];
        let t1 = [(x0, y0), (x1, y1), (x0, y1)];
        let (a, b, n) = (i64::from(a), i64::from(b), i64::from(n));
        check_owners(size, t0, t1, |c, r| {
            let (i, j) = square_local(c, r, a, b, n)?;
            if j <= i {
                Some(0)
            } else {
                Some(1)
            }
        });
    }
}

/// A shared edge of slope 1/2 through the pixel centres (2.5, 1.5), (4.5, 2.5), (6.5, 3.5):
/// U (above the edge) has it as a left edge and owns those centres; L (below) does not.
#[test]
fn fill_rule_sloped_shared_edge_through_centres() {
    let u = [(0.5, 0.5), (8.5, 0.5), (8.5, 4.5)];
    let l = [(0.5, 0.5), (8.5, 4.5), (0.5, 4.5)];
    check_owners(64, u, l, |c, r| {
        // Centre (c + 0.5, r + 0.5); the edge is y − 0.5 = (x − 0.5)/2, i.e. 2r = c.
        if !(0..8).contains(&c) || !(0..4).contains(&r) {
            None
        } else if 2 * r <= c {
            Some(0)
        } else {
            Some(1)
        }
    });
}

/// Rectangles whose boundary runs through pixel centres: top and left boundary centres
/// are inside, bottom and right ones outside. 1/256 px shifts move the boundary off the
/// centres and flip exactly the predicted rows and columns.
#[test]
fn fill_rule_rectangle_boundary_centres() {
    let e = 1.0 / 256.0;
    // (x0, y0, x1, y1) → covered columns c0..=c1, rows r0..=r1
    type Case = ((f64, f64, f64, f64), (i64, i64, i64, i64));
    let cases: [Case; 4] = [
        ((10.5, 20.5, 17.5, 23.5), (10, 16, 20, 22)),
        // Left edge right of centre 10.5 (col 10 out), right edge right of 17.5 (col 17 in),
        // top above 20.5 (row 20 in, strictly), bottom above 23.5 (row 23 out).
        ((10.5 + e, 20.5 - e, 17.5 + e, 23.5 - e), (11, 17, 20, 22)),
        ((10.5 - e, 20.5 + e, 17.5 - e, 23.5 + e), (10, 16, 21, 23)),
        // Covering the whole 64x64 target exactly: centres 0.5 and 63.5 on the boundary.
        ((0.5, 0.5, 63.5, 63.5), (0, 62, 0, 62)),
    ];
    for ((x0, y0, x1, y1), (c0, c1, r0, r1)) in cases {
        let quad = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)];
        for split in [[0u32, 1, 2, 0, 2, 3], [0, 1, 3, 1, 2, 3]] {
            for reverse in [false, true] {
                let verts: Vec<ClipVertex<0>> =
                    quad.iter().map(|&(x, y)| px(x, y, 0.5, 64, [])).collect();
                let mut idx = split.to_vec();
                if reverse {
                    idx.swap(1, 2);
                    idx.swap(4, 5);
                }
                let frame = run(&settings(64, 64, CullMode::None), &[(&verts, &idx)]);
                let h = hits(&frame.shader, 64, 64);
                for r in 0..64i64 {
                    for c in 0..64i64 {
                        let want = u32::from((c0..=c1).contains(&c) && (r0..=r1).contains(&r));
                        assert_eq!(
                            h[(r * 64 + c) as usize],
                            want,
                            "pixel ({c}, {r}), rectangle {:?}, split {split:?}",
                            (x0, y0, x1, y1)
                        );
                    }
                }
            }
        }
    }
}

/// Independent statement of the fill rule on exact (1/256 px) positions: a centre is
/// covered when it is strictly inside, or on an edge that is a *top* edge (horizontal,
/// triangle below it) or a *left* edge (not horizontal, triangle to its right), for every
/// edge it lies on.
fn reference_covers(t: [DVec2; 3], p: DVec2) -> bool {
    let fx = |v: DVec2| ((v.x * 256.0) as i128, (v.y * 256.0) as i128);
    let [a, b, c] = t.map(fx);
    let p = fx(p);
    let cr = |o: (i128, i128), u: (i128, i128), v: (i128, i128)| {
        (u.0 - o.0) * (v.1 - o.1) - (u.1 - o.1) * (v.0 - o.0)
    };
    if cr(a, b, c) == 0 {
        return false;
    }
    for (e0, e1, opp) in [(a, b, c), (b, c, a), (c, a, b)] {
        let sp = cr(e0, e1, p).signum();
        let so = cr(e0, e1, opp).signum();
        if sp == so {
            continue;
        }
        if sp != 0 {
            return false;
        }
        let top = e0.1 == e1.1 && opp.1 > e0.1;
        // Triangle to the right of a non-horizontal edge: the opposite vertex lies right
        // of the edge's line at the vertex's height.
        let left = e0.1 != e1.1
            && ((opp.0 - e0.0) * (e1.1 - e0.1) - (opp.1 - e0.1) * (e1.0 - e0.0))
                * (e1.1 - e0.1).signum()
                > 0;
        if !(top || left) {
            return false;
        }
    }
    true
}

fn coord(size: u32, half_grid: bool) -> impl Strategy<Value = f64> + Clone {
    let lim = f64::from(size);
    (-0.3 * lim..1.3 * lim).prop_map(move |v| {
        if half_grid {
            (v * 2.0).round() / 2.0
        } else {
            v
        }
    })
}

fn triangle_on(size: u32) -> impl Strategy<Value = [(f64, f64); 3]> {
    any::<bool>().prop_flat_map(move |half| {
        let p = (coord(size, half), coord(size, half));
        [p.clone(), p.clone(), p]
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    /// Single triangles, vertices often on the half-pixel grid (edges and vertices through
    /// pixel centres): coverage equals the reference rule pixel for pixel.
    #[test]
    fn fill_rule_matches_reference(
        (w, h) in (16u32..=96, 16u32..=96),
        t in triangle_on(96),
        cull_none in any::<bool>(),
    ) {
        let tri = t.map(|(x, y)| vertex::<0>(clip_at(x, y, 0.0, 1.0, w, h), []));
        let snapped_t = tri.map(|v| snapped(v.pos, w, h));
        let area = cross(snapped_t[0], snapped_t[1], snapped_t[2]);
        // Both windings with cull None; with Back, use the winding that is kept.
        let cull = if cull_none { CullMode::None } else { CullMode::Back };
        let tri = if !cull_none && area > 0.0 { [tri[0], tri[2], tri[1]] } else { tri };
        let frame = run_tris(&settings(w, h, cull), &[tri]);
        let got = hits(&frame.shader, w, h);
        for r in 0..h {
            for c in 0..w {
                let want = u32::from(reference_covers(snapped_t, centre(c, r)));
                prop_assert_eq!(got[(r * w + c) as usize], want, "pixel ({}, {})", c, r);
            }
        }
    }
}

// ---------------------------------------------------------------------------------------
// 3. Vertex order, winding, culling
// ---------------------------------------------------------------------------------------

fn coverage(frame: &Frame<Vec<Lane<1>>>, w: u32, h: u32) -> Vec<u32> {
    hits(&frame.shader, w, h)
}

/// Attribute of each covered pixel.
fn attr_map(frame: &Frame<Vec<Lane<1>>>, w: u32) -> HashMap<u32, f32> {
    frame
        .shader
        .iter()
        .filter(|l| l.live)
        .map(|l| (l.y * w + l.x, l.attrs[0]))
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn vertex_order_winding_and_culling(
        (w, h) in (32u32..=160, 32u32..=120),
        t in triangle_on(160),
        ws in (0.5f64..4.0, 0.5f64..4.0, 0.5f64..4.0),
    ) {
        let ws = [ws.0, ws.1, ws.2];
        let tri: [ClipVertex<1>; 3] = std::array::from_fn(|k| {
            let (x, y) = t[k];
            vertex(clip_at(x, y, 0.2, ws[k], w, h), [(x * 0.01 + y * 0.003) as f32])
        });
        let s = tri.map(|v| snapped(v.pos, w, h));
        let area = cross(s[0], s[1], s[2]);
        let [a, b, c] = tri;
        let base = run_tris(&settings(w, h, CullMode::None), &[[a, b, c]]);
        let cov = coverage(&base, w, h);
        if area == 0.0 {
            prop_assert!(cov.iter().all(|&x| x == 0));
            prop_assert_eq!(base.stats.triangles_culled, 1);
        }
        // Rotations give the same image and the same coverage, and (up to rounding) the
        // same attributes. The exact `f64` planes round once per quad corner (1e-5
        // relative bounds it); the GL-style `f32` planes (`rasterizer::gl_plane`) round
        // differently per vertex order (extrapolated to pixel (0, 0), then divided by an
        // interpolated 1/w): ~1e-5 relative typically, ~4e-3 on the worst sliver of
        // 20,000 cases, so 1e-2 bounds them.
        for (planes, tol) in [(PlaneArithmetic::Exact, 1e-5), (PlaneArithmetic::Gl, 1e-2)] {
            let s = settings_with(w, h, CullMode::None, planes);
            let base = run_tris(&s, &[[a, b, c]]);
            prop_assert_eq!(&coverage(&base, w, h), &cov);
            let attrs = attr_map(&base, w);
            for rot in [[b, c, a], [c, a, b]] {
                let f = run_tris(&s, &[rot]);
                prop_assert!(f.image == base.image, "rotation changed the image");
                prop_assert_eq!(&coverage(&f, w, h), &cov);
                for (k, v) in attr_map(&f, w) {
                    let r = attrs[&k];
                    prop_assert!((v - r).abs() <= tol * r.abs().max(1.0), "{:?}: attr {} vs {}", planes, v, r);
                }
                prop_assert_eq!(f.stats, base.stats);
            }
        }
        // The other winding covers the same pixels with cull None.
        let rev = run_tris(&settings(w, h, CullMode::None), &[[a, c, b]]);
        prop_assert_eq!(&coverage(&rev, w, h), &cov);
        prop_assert!(rev.image == base.image);
        if area != 0.0 {
            // area > 0 in the y-down frame: clockwise on screen, a back face.
            let (cw, ccw) = if area > 0.0 { ([a, b, c], [a, c, b]) } else { ([a, c, b], [a, b, c]) };
            let drawn = cov.iter().any(|&x| x > 0);
            for (cull, culled, kept) in [(CullMode::Back, cw, ccw), (CullMode::Front, ccw, cw)] {
                let f = run_tris(&settings(w, h, cull), &[culled]);
                prop_assert_eq!(f.stats.triangles_culled, 1);
                prop_assert_eq!(f.stats.triangles_rasterized, 0);
                prop_assert!(f.shader.is_empty());
                prop_assert!(f.image.pixels().iter().all(|p| *p == [0; 4]));
                let f = run_tris(&settings(w, h, cull), &[kept]);
                prop_assert_eq!(f.stats.triangles_culled, 0);
                prop_assert_eq!(&coverage(&f, w, h), &cov);
                prop_assert_eq!(f.stats.pixels_covered > 0, drawn);
            }
        }
    }
}

/// The hand-made case: (0,0) → (8,0) → (0,8) is clockwise in the upright image.
#[test]
fn clockwise_on_screen_is_a_back_face() {
    let v = |x: f64, y: f64| px::<1>(x + 10.0, y + 10.0, 0.0, 64, [0.0]);
    let cw = [v(0.0, 0.0), v(8.0, 0.0), v(0.0, 8.0)];
    let ccw = [cw[0], cw[2], cw[1]];
    let count = |f: &Frame<Vec<Lane<1>>>| hits(&f.shader, 64, 64).iter().sum::<u32>();
    let back = run_tris(&settings(64, 64, CullMode::Back), &[cw, ccw]);
    assert_eq!(back.stats.triangles_culled, 1);
    assert!(
        back.shader.iter().all(|l| l.draw == 1),
        "only the CCW one is drawn"
    );
    let front = run_tris(&settings(64, 64, CullMode::Front), &[cw, ccw]);
    assert_eq!(front.stats.triangles_culled, 1);
    assert!(
        front.shader.iter().all(|l| l.draw == 0),
        "only the CW one is drawn"
    );
    let none_cw = run_tris(&settings(64, 64, CullMode::None), &[cw]);
    let none_ccw = run_tris(&settings(64, 64, CullMode::None), &[ccw]);
    assert_eq!(none_cw.stats.triangles_culled, 0);
    assert_eq!(
        hits(&none_cw.shader, 64, 64),
        hits(&none_ccw.shader, 64, 64)
    );
    // Legs on pixel boundaries, the hypotenuse through centres (excluded: a bottom-right
    // edge): local pixels i + j <= 6, 28 of them.
    assert_eq!(count(&none_cw), 28);
    assert_eq!(count(&back), 28);
    assert_eq!(count(&front), 28);
}

// ---------------------------------------------------------------------------------------
// 4. Clipping
// ---------------------------------------------------------------------------------------

/// A 2e4 x 2e4 ground quad through the camera's feet (two triangles, the shared diagonal
/// in view, two corners behind the camera with w < 0), seen by a perspective camera
/// pitched down by φ. The ground covers exactly the rows below the horizon
/// `y_ndc = tan φ · cot(fovy/2)` (down to the far plane's cut, a hair below it): every
/// row except the one containing the horizon is either fully covered (once) or empty.
#[test]
fn ground_plane_through_the_near_plane_fills_everything_below_the_horizon() {
    let (w, h) = (200u32, 150u32);
    // The quad's edges are at least 7071 away from the eye, beyond the far plane in every
    // direction the camera sees, so the far plane is what cuts the ground near the horizon.
    let (eye_h, pitch, fovy, near, far) = (1.0f64, 0.17f64, 1.0f64, 0.1f64, 2000f64);
    let eye = DVec3::new(0.0, eye_h, 0.0);
    let fwd = DVec3::new(0.0, -pitch.sin(), -pitch.cos());
    let view = DMat4::look_at_rh(eye, eye + fwd, DVec3::Y);
    let proj = DMat4::perspective_rh_gl(fovy, f64::from(w) / f64::from(h), near, far);
    let vp = proj * view;
    let s = 1e4;
    let corner = |k: f64| {
        let a = -80f64.to_radians() + k * std::f64::consts::FRAC_PI_2;
        DVec3::new(s * a.cos(), 0.0, s * a.sin())
    };
    let world: Vec<DVec3> = (0..4).map(|k| corner(f64::from(k))).collect();
    let verts: Vec<ClipVertex<2>> = rasterizer::transform(
        &vp.as_mat4(),
        world.iter().map(|p| p.as_vec3()),
        world.iter().map(|p| [p.x as f32, p.z as f32]),
    );
    assert!(
        verts.iter().any(|v| v.pos.w < 0.0),
        "a corner is behind the camera"
    );
    let frame = run(
        &settings(w, h, CullMode::None),
        &[(&verts, &[0, 1, 2, 0, 2, 3])],
    );
    assert_eq!(frame.stats.triangles_in, 2);
    assert_eq!(frame.stats.triangles_clipped, 2);
    assert_eq!(frame.stats.triangles_invalid, 0);

    let cot = 1.0 / (fovy / 2.0).tan();
    let to_row = |y_ndc: f64| (1.0 - y_ndc) * f64::from(h) / 2.0;
    let horizon = to_row(pitch.tan() * cot);
    let far_cut = to_row((pitch.tan() - eye_h / (far * pitch.cos())) * cot);
    assert!(far_cut > horizon && far_cut - horizon < 0.1);
    let hc = hits(&frame.shader, w, h);
    let mut free_rows = 0;
    for r in 0..h {
        let row = &hc[(r * w) as usize..((r + 1) * w) as usize];
        assert!(row.iter().all(|&x| x <= 1), "row {r} has a pixel hit twice");
        let count: u32 = row.iter().sum();
        let y = f64::from(r) + 0.5;
        if y - 0.5 <= far_cut && y + 0.5 >= horizon {
            free_rows += 1; // the row containing the horizon
        } else if y > far_cut {
            assert_eq!(
                count, w,
                "row {r} (below the horizon at y = {horizon}) has gaps"
            );
        } else {
            assert_eq!(
                count, 0,
                "row {r} (above the horizon at y = {horizon}) is covered"
            );
        }
    }
    assert!(free_rows <= 2);

    // Attributes of live lanes are finite and match the ray/ground intersection, up to
    // the f32 rounding of vertex data at the 1e4 scale (ulp 1e-3), which the clipper's
    // interpolation carries to the new vertices.
    let inv = vp.inverse();
    let mut checked = 0;
    for l in frame.shader.iter().filter(|l| l.live) {
        assert!(l.attrs.iter().all(|a| a.is_finite()), "{l:?}");
        assert!(l.depth.is_finite());
        let y = f64::from(l.y) + 0.5;
        if y < horizon + 10.0 {
            continue;
        }
        let p = ray_plane(&inv, w, h, l.x, l.y, DVec3::ZERO, DVec3::Y).expect("in front");
        for (got, want) in l.attrs.iter().zip([p.x, p.z]) {
            let err = (f64::from(*got) - want).abs();
            assert!(
                err <= 5e-3 + 1e-4 * want.abs(),
                "pixel ({}, {}): {got} vs {want}",
                l.x,
                l.y
            );
        }
        checked += 1;
    }
    assert!(checked > 10_000);
}

/// World point where the ray through the centre of pixel `(x, y)` meets the plane through
/// `origin` with normal `n`; `None` when it does so behind the eye.
fn ray_plane(
    inv_vp: &DMat4,
    w: u32,
    h: u32,
    x: u32,
    y: u32,
    origin: DVec3,
    n: DVec3,
) -> Option<DVec3> {
    let xn = 2.0 * (f64::from(x) + 0.5) / f64::from(w) - 1.0;
    let yn = 1.0 - 2.0 * (f64::from(y) + 0.5) / f64::from(h);
    let unproject = |z: f64| {
        let p = *inv_vp * DVec4::new(xn, yn, z, 1.0);
        p.truncate() / p.w
    };
    let (a, b) = (unproject(-1.0), unproject(1.0));
    let d = b - a;
    let t = n.dot(origin - a) / n.dot(d);
    (t > 0.0).then(|| a + d * t)
}

/// A triangle reaching 1e7 px (far beyond the guard band) is clipped, not dropped, and
/// covers the same pixels as the same triangle clipped by hand at x = 1e5 px (inside the
/// guard band), which also equals the exact coverage of the unclipped triangle.
#[test]
fn far_vertex_is_clipped_not_dropped() {
    let (w, h) = (200u32, 150u32);
    let a = DVec2::new(12.3, 20.7);
    let b = DVec2::new(40.1, 140.4);
    let c = DVec2::new(1.0e7, 3.13e6);
    let v = |p: DVec2| vertex::<1>(clip_at(p.x, p.y, 0.0, 1.0, w, h), [p.x as f32]);
    let (va, vb, vc) = (v(a), v(b), v(c));
    let (sa, sb) = (snapped(va.pos, w, h), snapped(vb.pos, w, h));
    // No pixel centre within 1e-3 px of the long edges, so rounding in the clipper cannot
    // matter: the comparison below must be exact.
    for r in 0..h {
        for col in 0..w {
            let p = centre(col, r);
            assert!(dist_to_line(p, sa, c) > 1e-3 && dist_to_line(p, sb, c) > 1e-3);
        }
    }
    let far = run_tris(&settings(w, h, CullMode::None), &[[va, vb, vc]]);
    assert_eq!(far.stats.triangles_clipped, 1);
    assert_eq!(far.stats.triangles_outside, 0);
    assert_eq!(far.stats.triangles_invalid, 0);
    assert!(far.stats.triangles_rasterized >= 1);
    let x1 = 1.0e5;
    let on = |p: DVec2| p + (c - p) * ((x1 - p.x) / (c.x - p.x));
    let (qa, qb) = (v(on(a)), v(on(b)));
    let hand = run_tris(
        &settings(w, h, CullMode::None),
        &[[va, vb, qb], [va, qb, qa]],
    );
    assert_eq!(hand.stats.triangles_clipped, 0);
    let hf = hits(&far.shader, w, h);
    let hh = hits(&hand.shader, w, h);
    assert_eq!(hf, hh, "far triangle vs hand-clipped pair");
    let mut covered = 0;
    for r in 0..h {
        for col in 0..w {
            let p = centre(col, r);
            let inside = cross(sa, sb, p) * cross(sa, sb, c) > 0.0
                && cross(sb, c, p) * cross(sb, c, sa) > 0.0
                && cross(c, sa, p) * cross(c, sa, sb) > 0.0;
            assert_eq!(
                hf[(r * w + col) as usize],
                u32::from(inside),
                "pixel ({col}, {r})"
            );
            covered += u32::from(inside);
        }
    }
    assert!(covered > 10_000, "{covered}");
    // Attributes (x_img) stay sane across the clipped polygon.
    for l in far.shader.iter().filter(|l| l.live) {
        let want = f64::from(l.x) + 0.5;
        assert!((f64::from(l.attrs[0]) - want).abs() < 1e-2, "{l:?}");
    }
}

/// Non-finite vertices drop their triangle (counted), without a panic; the rest of the
/// draw still renders.
#[test]
fn non_finite_vertices_are_counted_as_invalid() {
    let (w, h) = (64u32, 64u32);
    let ok = |x: f64, y: f64| px::<1>(x, y, 0.0, 64, [1.0]);
    let mut bad = [ok(5.0, 5.0); 6];
    bad[0].pos.x = f32::NAN;
    bad[1].pos.w = f32::INFINITY;
    bad[2].pos.y = f32::NEG_INFINITY;
    bad[3].attrs[0] = f32::NAN;
    bad[4].pos.z = f32::NAN;
    bad[5].attrs[0] = f32::INFINITY;
    let mut tris: Vec<[ClipVertex<1>; 3]> = bad
        .iter()
        .map(|&b| [b, ok(50.0, 5.0), ok(5.0, 50.0)])
        .collect();
    tris.push([ok(2.0, 2.0), ok(2.0, 30.0), ok(30.0, 2.0)]);
    let frame = run_tris(&settings(w, h, CullMode::None), &tris);
    assert_eq!(frame.stats.triangles_in, 7);
    assert_eq!(frame.stats.triangles_invalid, 6);
    assert_eq!(frame.stats.triangles_rasterized, 1);
    assert!(frame.shader.iter().all(|l| l.draw == 6));
    assert!(frame.stats.pixels_covered > 300);
}

/// Triangles through the eye (w = 0), entirely behind it, or crossing it with huge
/// attributes: no panic, and every live lane has finite attributes and depth.
#[test]
fn degenerate_w_stays_finite() {
    let (w, h) = (96u32, 64u32);
    let v = |x: f32, y: f32, z: f32, ww: f32, a: f32| vertex::<2>(Vec4::new(x, y, z, ww), [a, -a]);
    let tris = [
        // A vertex exactly at the eye: x = y = 0, w = 0.
        [
            v(0.0, 0.0, -0.1, 0.0, 1e6),
            v(0.5, 0.2, 0.5, 1.0, 0.0),
            v(-0.3, 0.6, 0.5, 1.0, 3.0),
        ],
        // All behind the eye.
        [
            v(0.1, 0.0, 0.5, -1.0, 0.0),
            v(0.5, 0.2, 0.5, -2.0, 0.0),
            v(-0.3, 0.6, 0.5, -1.5, 0.0),
        ],
        // Two behind, one in front, attributes of 1e30.
        [
            v(0.2, -0.1, 0.3, 0.8, 1e30),
            v(3.0, 1.0, 4.0, -2.0, -1e30),
            v(-2.5, 1.5, 3.0, -3.0, 0.0),
        ],
        // Grazing: w tiny and positive.
        [
            v(1e-30, 0.0, 0.0, 1e-30, 1.0),
            v(0.9, -0.9, 0.2, 1.0, 2.0),
            v(-0.9, -0.9, 0.2, 1.0, 3.0),
        ],
    ];
    let frame = run_tris(&settings(w, h, CullMode::None), &tris);
    assert_eq!(frame.stats.triangles_in, 4);
    assert_eq!(frame.stats.triangles_invalid, 0);
    assert_eq!(frame.stats.triangles_outside, 1);
    assert!(frame.stats.triangles_clipped >= 2);
    let mut live = 0;
    for l in frame.shader.iter().filter(|l| l.live) {
        assert!(
            l.attrs.iter().all(|a| a.is_finite()) && l.depth.is_finite(),
            "{l:?}"
        );
        live += 1;
    }
    assert!(live > 100, "{live}");
}

// ---------------------------------------------------------------------------------------
// 5. Perspective-correct interpolation
// ---------------------------------------------------------------------------------------

/// A tilted quad seen in perspective, attributes = world (x, y, z): every lane (live, and
/// helpers whose pixel ray meets the plane in front of the eye) matches the exact
/// ray/plane intersection to 1e-4; screen-space affine interpolation would be far off.
#[test]
fn perspective_correct_attributes_match_the_ray_plane_intersection() {
    let (w, h) = (160u32, 120u32);
    let eye = DVec3::new(0.4, 1.3, 2.2);
    let view = DMat4::look_at_rh(eye, DVec3::new(0.0, 0.0, -0.5), DVec3::Y);
    let proj =
        DMat4::perspective_rh_gl(50f64.to_radians(), f64::from(w) / f64::from(h), 0.05, 50.0);
    let vp = proj * view;
    let o = DVec3::new(0.0, 0.0, -0.5);
    let (u, v) = (DVec3::new(1.5, 0.3, 0.0), DVec3::new(0.0, 0.2, -1.5));
    let normal = u.cross(v);
    let corners = [o - u - v, o + u - v, o + u + v, o - u + v];
    let clip: Vec<DVec4> = corners.iter().map(|p| vp * p.extend(1.0)).collect();
    let verts: Vec<ClipVertex<3>> = corners
        .iter()
        .zip(&clip)
        .map(|(p, c)| vertex(c.as_vec4(), [p.x as f32, p.y as f32, p.z as f32]))
        .collect();
    // One draw per triangle, so each lane knows its triangle.
    let t0 = [verts[0], verts[1], verts[2]];
    let t1 = [verts[0], verts[2], verts[3]];
    let frame = run_tris(&settings(w, h, CullMode::None), &[t0, t1]);
    assert_eq!(frame.stats.triangles_clipped, 0);
    let inv = vp.inverse();
    let screen: Vec<DVec2> = clip
        .iter()
        .map(|c| {
            DVec2::new(
                (c.x / c.w + 1.0) * f64::from(w) / 2.0,
                (1.0 - c.y / c.w) * f64::from(h) / 2.0,
            )
        })
        .collect();
    let tri_idx = [[0usize, 1, 2], [0, 2, 3]];
    let (mut max_err, mut max_affine, mut live, mut helpers) = (0f64, 0f64, 0, 0);
    for l in frame.shader.iter() {
        let Some(p) = ray_plane(&inv, w, h, l.x, l.y, o, normal) else {
            assert!(!l.live, "{l:?}");
            continue;
        };
        for (k, (&got, want)) in l.attrs.iter().zip([p.x, p.y, p.z]).enumerate() {
            let err = (f64::from(got) - want).abs();
            assert!(
                err <= 1e-4 * want.abs().max(1.0),
                "lane {l:?}: attr {k} = {got}, exact {want}"
            );
            max_err = max_err.max(err);
        }
        if l.live {
            live += 1;
            // Screen-space affine interpolation over the lane's triangle.
            let [i0, i1, i2] = tri_idx[l.draw as usize];
            let q = centre(l.x, l.y);
            let (s0, s1, s2) = (screen[i0], screen[i1], screen[i2]);
            let area = cross(s0, s1, s2);
            let (b1, b2) = (cross(s0, q, s2) / area, cross(s0, s1, q) / area);
            let b0 = 1.0 - b1 - b2;
            let affine = b0 * corners[i0] + b1 * corners[i1] + b2 * corners[i2];
            max_affine = max_affine.max((affine - p).abs().max_element());
        } else {
            helpers += 1;
        }
    }
    assert!(
        live > 3000 && helpers > 50,
        "{live} live, {helpers} helpers"
    );
    assert!(max_err < 1e-4);
    assert!(
        max_affine > 0.05 && max_affine > 1000.0 * max_err,
        "affine interpolation would be off by {max_affine}, perspective-correct by {max_err}"
    );
}

// ---------------------------------------------------------------------------------------
// 6. Determinism across thread counts
// ---------------------------------------------------------------------------------------

#[test]
fn rendering_into_a_used_target_gives_the_same_frame() {
    // The target's old pixels and size must not matter: every pixel is written.
    let plane = scenes::builtin("plane", 300, 200).expect("plane");
    let sphere = scenes::builtin("sphere", 333, 171).expect("sphere");
    let opts = RenderOptions {
        filter: FilterChoice::Trilinear,
        counters: true,
        ..RenderOptions::default()
    };
    let used = render_scene(&plane, &opts).expect("render").image;
    for (scene, target) in [
        (&sphere, used),
        (&plane, Target::new(1000, 3, [7, 8, 9, 10])),
        (&plane, Target::new(1, 1, [1; 4])),
    ] {
        let fresh = render_scene(scene, &opts).expect("render");
        let reused = render_scene_into(scene, &opts, target).expect("render");
        assert_eq!(reused.image, fresh.image, "{}", scene.name);
        assert_eq!(reused.frame, fresh.frame, "{}", scene.name);
        assert_eq!(reused.texture, fresh.texture, "{}", scene.name);
    }
}

#[test]
fn builtin_scenes_are_identical_on_1_2_and_7_threads() {
    for name in ["plane", "sphere"] {
        let scene = scenes::builtin(name, 1920, 1080).expect("built-in scene");
        for filter in [
            FilterChoice::Nearest,
            FilterChoice::Bilinear,
            FilterChoice::Trilinear,
            FilterChoice::Feline,
        ] {
            let opts = RenderOptions {
                filter,
                counters: true,
                cull: CullMode::Back,
                ..RenderOptions::default()
            };
            let runs: Vec<Rendered> = [1, 2, 7]
                .iter()
                .map(|&n| {
                    let pool = rayon::ThreadPoolBuilder::new()
                        .num_threads(n)
                        .build()
                        .expect("thread pool");
                    pool.install(|| render_scene(&scene, &opts))
                        .expect("render")
                })
                .collect();
            let first = &runs[0];
            assert!(first.frame.pixels_written > 100_000);
            assert!(first.texture.lookups > 0);
            for (r, n) in runs[1..].iter().zip([2, 7]) {
                let diff = first
                    .image
                    .pixels()
                    .iter()
                    .zip(r.image.pixels())
                    .position(|(a, b)| a != b);
                assert_eq!(
                    diff, None,
                    "{name} {filter:?}: first differing pixel on {n} threads"
                );
                assert_eq!(
                    r.frame, first.frame,
                    "{name} {filter:?}: stats on {n} threads"
                );
                assert_eq!(
                    r.texture, first.texture,
                    "{name} {filter:?}: counters on {n} threads"
                );
            }
        }
    }
}

// ---------------------------------------------------------------------------------------
// 7. Helper lanes
// ---------------------------------------------------------------------------------------

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Orthographic (constant w), attributes = the vertex's window position: every lane of
    /// every quad, helper or live, carries its own pixel centre, and the quad derivatives
    /// are (1, 0) / (0, 1): exactly with the exact planes, and up to the `f32` rounding of
    /// the GL-style planes (`rasterizer::gl_plane`: a few ulps of the coordinates for most
    /// triangles; the gradients of a near-degenerate sliver carry more, up to ~0.015 px
    /// over 20,000 cases, so 0.05 px bounds it here).
    #[test]
    fn helper_lanes_extrapolate_the_attribute_plane(
        size in prop::sample::select(vec![(64u32, 64u32), (128, 64), (128, 128), (256, 128)]),
        t in prop::collection::vec((-4096i64..40_000, -4096i64..40_000), 3..=3),
        cw in prop::sample::select(vec![1.0f64, 2.0, 0.5]),
    ) {
        let (w, h) = size;
        // Positions on the 1/256 grid, exact through the viewport transform.
        let tri: [ClipVertex<2>; 3] = std::array::from_fn(|k| {
            let (x, y) = (t[k].0 as f64 / 256.0 * f64::from(w) / 128.0, t[k].1 as f64 / 256.0 * f64::from(h) / 128.0);
            vertex(clip_at(x, y, 0.0, cw, w, h), [x as f32, y as f32])
        });
        for (planes, tol) in [(PlaneArithmetic::Exact, 0.0), (PlaneArithmetic::Gl, 0.05)] {
        let frame = run_tris(&settings_with(w, h, CullMode::None, planes), &[tri]);
        let mut by_quad: HashMap<(u32, u32), [Lane<2>; 4]> = HashMap::new();
        let near = |a: f32, b: f32| (a - b).abs() <= tol;
        let near4 = |a: [f32; 4], b: f32| a.iter().all(|&v| near(v, b));
        for l in &frame.shader {
            prop_assert!(near(l.attrs[0], l.x as f32 + 0.5), "{:?}: lane {:?}", planes, l);
            prop_assert!(near(l.attrs[1], l.y as f32 + 0.5), "{:?}: lane {:?}", planes, l);
            let q = by_quad.entry((l.x & !1, l.y & !1)).or_insert([*l; 4]);
            q[((l.y & 1) * 2 + (l.x & 1)) as usize] = *l;
        }
        for q in by_quad.values() {
            for d in [Derivatives::Coarse, Derivatives::Fine] {
                let xs = q.map(|l| l.attrs[0]);
                let ys = q.map(|l| l.attrs[1]);
                prop_assert!(near4(d.ddx(xs), 1.0), "{:?}", d.ddx(xs));
                prop_assert!(near4(d.ddy(xs), 0.0), "{:?}", d.ddy(xs));
                prop_assert!(near4(d.ddx(ys), 0.0), "{:?}", d.ddx(ys));
                prop_assert!(near4(d.ddy(ys), 1.0), "{:?}", d.ddy(ys));
            }
        }
        let helpers = frame.shader.iter().filter(|l| !l.live).count() as u64;
        prop_assert_eq!(helpers, frame.stats.helper_pixels);
        }
    }
}

/// Odd-sized target: quads on the right and bottom edges have helper lanes outside the
/// image; they still carry the extrapolated attribute, and nothing is written there.
#[test]
fn helper_lanes_past_the_image_edge() {
    let (w, h) = (127u32, 93u32);
    let p = |x: f64, y: f64| {
        let c = clip_at(x, y, 0.0, 1.0, w, h);
        let s = exact_window(c, w, h);
        vertex::<2>(c, [s.x as f32, s.y as f32])
    };
    let tri = [p(-20.0, -10.0), p(300.0, 40.0), p(60.0, 250.0)];
    let frame = run_tris(&settings(w, h, CullMode::None), &[tri]);
    let mut outside = 0;
    for l in &frame.shader {
        assert!((l.attrs[0] - (l.x as f32 + 0.5)).abs() < 1e-4, "{l:?}");
        assert!((l.attrs[1] - (l.y as f32 + 0.5)).abs() < 1e-4, "{l:?}");
        if l.x >= w || l.y >= h {
            assert!(!l.live, "{l:?}");
            outside += 1;
        }
    }
    assert!(outside > 0);
    // No live lane outside the target (checked by `hits`), none hit twice, and the
    // bottom-right corner pixel, well inside the triangle, is covered.
    let hc = hits(&frame.shader, w, h);
    assert!(hc.iter().all(|&n| n <= 1));
    assert_eq!(hc[(w * h - 1) as usize], 1);
}

// ---------------------------------------------------------------------------------------
// The texture unit inside a frame: cache model, heatmaps, counters on and off.
// ---------------------------------------------------------------------------------------

fn render_on(threads: usize, scene: &scenes::Scene, opts: &RenderOptions) -> Rendered {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("pool")
        .install(|| render_scene(scene, opts).expect("render"))
}

#[test]
fn blocked_and_morton_layouts_miss_less_than_linear_in_tile_order() {
    let scene = scenes::builtin("plane", 960, 540).expect("plane");
    let mut misses = Vec::new();
    for layout in [
        texunit::cache::Layout::Linear,
        texunit::cache::Layout::Blocked,
        texunit::cache::Layout::Morton,
    ] {
        let opts = RenderOptions {
            filter: FilterChoice::Trilinear,
            cache: Some(texunit::cache::CacheConfig::default()),
            layout,
            ..RenderOptions::default()
        };
        let r = render_on(2, &scene, &opts);
        let c = r.cache.expect("cache stats");
        // Every texel fetch is one cache access.
        assert_eq!(c.accesses, r.texture.texel_fetches);
        assert_eq!(c.hits + c.misses, c.accesses);
        assert_eq!(c.bytes_from_memory, c.misses * 64);
        println!("{layout:?}: {} misses of {} accesses", c.misses, c.accesses);
        misses.push(c.misses);
    }
    // Measured: linear ~3x the misses of blocked and Morton.
    assert!(
        misses[1] * 2 < misses[0],
        "blocked {} vs linear {}",
        misses[1],
        misses[0]
    );
    assert!(
        misses[2] * 2 < misses[0],
        "morton {} vs linear {}",
        misses[2],
        misses[0]
    );
}

#[test]
fn cache_stats_and_heatmaps_do_not_depend_on_the_thread_count_or_change_the_image() {
    let scene = scenes::builtin("sphere", 640, 360).expect("sphere");
    let plain = RenderOptions {
        filter: FilterChoice::Feline,
        ..RenderOptions::default()
    };
    let reference = render_on(1, &scene, &plain);
    for heat in [
        texrast::shade::HeatKind::Fetches,
        texrast::shade::HeatKind::Misses,
        texrast::shade::HeatKind::Lod,
    ] {
        let opts = RenderOptions {
            heatmap: Some(heat),
            ..plain
        };
        let a = render_on(1, &scene, &opts);
        let b = render_on(3, &scene, &opts);
        assert_eq!(
            a.image.pixels(),
            reference.image.pixels(),
            "{heat:?} changed the image"
        );
        assert_eq!(a.image.pixels(), b.image.pixels());
        assert_eq!(a.cache, b.cache);
        assert_eq!(a.texture, b.texture);
        let (ha, hb) = (a.heat.expect("heat"), b.heat.expect("heat"));
        assert!(ha.iter().zip(&hb).all(|(x, y)| x.to_bits() == y.to_bits()));
        // Covered pixels have a value, the clear colour has none.
        let valued = ha.iter().filter(|v| !v.is_nan()).count() as u64;
        assert_eq!(valued, a.frame.pixels_written);
        match heat {
            texrast::shade::HeatKind::Fetches => {
                let sum: f64 = ha
                    .iter()
                    .filter(|v| !v.is_nan())
                    .map(|&v| f64::from(v))
                    .sum();
                assert_eq!(sum as u64, a.texture.texel_fetches);
            }
            texrast::shade::HeatKind::Misses => {
                let sum: f64 = ha
                    .iter()
                    .filter(|v| !v.is_nan())
                    .map(|&v| f64::from(v))
                    .sum();
                assert_eq!(sum as u64, a.cache.expect("cache").misses);
            }
            _ => {}
        }
    }
    // Counting on or off never changes the image.
    let counted = render_on(
        2,
        &scene,
        &RenderOptions {
            counters: true,
            ..plain
        },
    );
    assert_eq!(counted.image.pixels(), reference.image.pixels());
}

/// Colours each pixel by its own position and counts how its quads came: two at a time
/// (`shade_pair`) or alone.
#[derive(Debug)]
struct PositionShader;

/// `(pairs, singles)` of a tile's calls.
#[derive(Default, Debug)]
struct Calls(u64, u64);

fn position_colour(x: u32, y: u32) -> Vec4 {
    Vec4::new(
        (x % 256) as f32 / 255.0,
        (y % 256) as f32 / 255.0,
        ((x / 256) * 16 + y / 256) as f32 / 255.0,
        1.0,
    )
}

impl QuadShader<1> for PositionShader {
    type Local = Calls;
    const PAIRS: bool = true;

    fn shade(&self, q: &Quad<1>, local: &mut Calls) -> [Vec4; 4] {
        local.1 += 1;
        std::array::from_fn(|lane| position_colour(q.x + lane as u32 % 2, q.y + lane as u32 / 2))
    }

    fn shade_pair(&self, quads: [&Quad<1>; 2], local: &mut Calls) -> [[Vec4; 4]; 2] {
        assert!(
            (quads[0].x, quads[0].y) != (quads[1].x, quads[1].y),
            "a pair of one quad"
        );
        let colours = [self.shade(quads[0], local), self.shade(quads[1], local)];
        local.0 += 1;
        local.1 -= 2;
        colours
    }

    fn merge(total: &mut Calls, part: Calls) {
        total.0 += part.0;
        total.1 += part.1;
    }
}

/// The renderer shades a triangle's quads in pairs and writes each pair's colours to
/// the right quads: every covered pixel holds its own colour, over a large triangle,
/// many small ones (partial blocks, odd quads) and an occluding one (depth tests
/// between the pairs' writes).
#[test]
fn quad_pairs_are_shaded_and_written_where_they_belong() {
    let (w, h) = (300u32, 200u32);
    let mut tris = vec![[
        vertex(clip_at(3.3, 2.1, 0.5, 1.0, w, h), [0.0]),
        vertex(clip_at(290.7, 11.9, 0.5, 1.0, w, h), [0.0]),
        vertex(clip_at(40.2, 197.6, 0.5, 1.0, w, h), [0.0]),
    ]];
    // An occluder in front, and a field of small triangles behind and in front.
    tris.push([
        vertex(clip_at(100.0, 50.0, 0.2, 1.0, w, h), [0.0]),
        vertex(clip_at(200.0, 60.0, 0.2, 1.0, w, h), [0.0]),
        vertex(clip_at(150.0, 180.0, 0.2, 1.0, w, h), [0.0]),
    ]);
    for i in 0..60 {
        let (x, y) = (
            f64::from(i % 10) * 29.0 + 5.3,
            f64::from(i / 10) * 31.0 + 4.7,
        );
        let z = if i % 2 == 0 { 0.1 } else { 0.7 };
        tris.push([
            vertex(clip_at(x, y, z, 1.0, w, h), [0.0]),
            vertex(clip_at(x + 9.5, y + 1.25, z, 1.0, w, h), [0.0]),
            vertex(clip_at(x + 2.5, y + 7.75, z, 1.0, w, h), [0.0]),
        ]);
    }
    let idx = [0u32, 1, 2];
    let draws: Vec<Draw<'_, PositionShader, 1>> = tris
        .iter()
        .map(|t| Draw {
            vertices: &t[..],
            indices: &idx[..],
            shader: &PositionShader,
        })
        .collect();
    let s = settings(w, h, CullMode::None);
    let frame = rasterizer::render(&s, &draws).expect("valid frame");
    let mut covered = 0;
    for y in 0..h {
        for x in 0..w {
            let got = frame.image.pixel(x, y);
            if got != s.clear {
                covered += 1;
                assert_eq!(
                    got,
                    rasterizer::shader::to_rgba8(position_colour(x, y)),
                    "({x}, {y})"
                );
            }
        }
    }
    // Overdrawn pixels are written more than once.
    assert!(
        covered > 25_000 && covered <= frame.stats.pixels_written,
        "{covered}"
    );
    let Calls(pairs, singles) = frame.shader;
    assert_eq!(2 * pairs + singles, frame.stats.quads);
    // Odd quads only at the end of a triangle's run in a tile.
    assert!(singles < pairs / 4, "{pairs} pairs, {singles} singles");
}
