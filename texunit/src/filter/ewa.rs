//! Elliptical weighted average (Greene & Heckbert 1986, Heckbert 1989): every texel
//! whose centre lies inside the footprint ellipse, weighted by a Gaussian of its
//! elliptical radius, on the level(s) chosen from the ellipse's minor axis: the
//! quality reference of the texture unit.
//!
//! Per quad, from the Jacobian's ellipse (semi-axes `a >= b`, base-level texels, the
//! image of the unit pixel disc):
//! 1. eccentricity clamp: `b = max(b, a / max_aniso)` (lengthens the minor axis, i.e.
//!    blurs, never shortens the major one);
//! 2. `lambda = log2(b)` (plus bias, clamped), levels by the sampler's mipmap mode
//!    (two levels blended for `LINEAR`);
//! 3. per level, the ellipse in that level's texels, convolved with a small
//!    reconstruction Gaussian (Heckbert's "higher quality" variant adds `I` to the
//!    covariance; we add [`RECONSTRUCTION`]` · I`, enough for the ellipse to always
//!    hold a texel centre, and much less blur on the minor axis);
//! 4. per lane, texels `(i, j)` with elliptical radius `r^2 = Q(i + 1/2 - u, j + 1/2 - v)
//!    < E^2` (`E` = [`EXTENT`] = 1.5: the Gaussian σ = 1/2 pixel cut at 3 σ) weigh
//!    `W(r^2) = (exp(-2 r^2) - exp(-2 E^2)) / (1 - exp(-2 E^2))`, from a
//!    [`WEIGHT_TABLE_SIZE`]-entry table; the result is `sum W texel / sum W`.
//!
//! The texel loop visits only the texels inside the ellipse: one chord per texel row,
//! or per column when the ellipse is taller than wide (fewer chords), its ends solved
//! in closed form (one square root per chord); along a chord `r^2` is stepped by
//! forward differences and indexes a padded weight table without a branch or a
//! saturating cast. Sums are `f32`, of `W (texel - r)` with `r` a texel of the
//! footprint, so a footprint of equal texels is returned exactly. For RGBA8 UNORM with
//! `Repeat` on both axes (the built-in scenes) a chord is one or more in-range runs of
//! one texel line read by byte offset, with no per-texel addressing. The results
//! equal the bounding-box loop with `f64` sums up to rounding (a test keeps every
//! lane within 2e-3 and 99 % within 1e-5; on `plane` 99.99 % of the pixels are
//! identical and none differs by more than 1/255).
//!
//! Built for AVX2 and FMA (the default x86-64-v3 target), that path runs a quad's four
//! pixels side by side on power-of-two levels (`ewa_avx2.rs`: two chords of each
//! pixel, one texel of each chord per step, texels and weights gathered, the same
//! chord ends, texels and weights as the portable loop, scanning the same way); other
//! levels and builds take the portable loop. Against it, on random footprints: 79 %
//! of lanes identical and all within 9.6e-7 (`f32` sums in another order).
//!
//! Cost: each texel read is counted as a fetch; the bilinear unit is charged one tap
//! per four texels of a lane's loop (as a hardware EWA built on a bilinear engine
//! would pair them).
//!
//! The texel loop is bounded: the ellipse's bounding box is clamped to
//! [`MAX_RADIUS`] texels per side (reached only when the LOD clamps stop the level
//! from following the footprint, e.g. `max_lod = 0` under strong minification).

use std::sync::OnceLock;

use glam::Vec4;

use crate::address::{Axis, BORDER};
use crate::bound::BoundSampler;
use crate::counters::Counters;
use crate::filter::mipmap::{levels_for, MipmapKernel};
use crate::filter::{Footprint, QuadKernel};
use crate::format::Format;
use crate::lanes::for_live_lanes;
use crate::level::{Level, Texels};
use crate::lod::Jacobian;
use crate::sampler::{Pipeline, Sampler, Wrap};
use crate::texture::Texture;
use crate::unorm::texel_to_vec4_raw;

#[cfg(all(
    target_arch = "x86_64",
    target_feature = "avx2",
    target_feature = "fma"
))]
#[path = "ewa_avx2.rs"]
mod avx2;

/// Whether the RGBA8 `Repeat` chords take the AVX2 quad loop (`ewa_avx2.rs`, eight
/// chords per step: two of each of the quad's pixels): when the build enables AVX2 and
/// FMA.
const SIMD: bool = cfg!(all(
    target_arch = "x86_64",
    target_feature = "avx2",
    target_feature = "fma"
));

/// The EWA kernel ([`Pipeline::Ewa`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct EwaKernel;

/// Entries of the Gaussian weight table, indexed by `floor(r^2 / EXTENT^2 * size)`.
pub const WEIGHT_TABLE_SIZE: usize = 256;

/// Where the Gaussian is cut, in elliptical radii (1 = the image of one pixel step):
/// the weight `exp(-2 r^2)` is a Gaussian of standard deviation 1/2 pixel, cut at
/// `r = 1.5`, i.e. 3 σ: the pixel filter of a Gaussian-filtered ground truth
/// (σ = 0.5 px truncated at 1.5 px). Heckbert's and pbrt's cut at `r = 1` (2 σ) drops
/// 14 % of the Gaussian's mass: on `plane` against that ground truth it measured
/// 32.8 dB, against 35.0 dB with this cut (38.8 dB with [`RECONSTRUCTION`] = 1/4
/// instead of Heckbert's 1, 40.2 dB with today's 1/3).
pub const EXTENT: f32 = 1.5;

/// The reconstruction filter's covariance added to the footprint's, in squared
/// elliptical radii of the level's texels (Heckbert's "higher quality" EWA adds 1).
/// The weight `exp(-2 r^2)` turns a covariance `c` into a Gaussian of variance `c / 4`
/// texels², so `1/3` gives `1/12`: the variance of a unit box, i.e. the texel taken as
/// the square it covers — the signal a texture's texels stand for, and the one the
/// ground truth integrates. (Measured on `plane` against the Gaussian ground truth,
/// rows 494–1079: 38.80 dB with Heckbert-style `1/4`-variance `1/16`, 40.16 dB with
/// `1/3`; the near, magnified rows gain most, they were too sharp.) With the cut at
/// [`EXTENT`], any ellipse reaches at least `EXTENT * sqrt(RECONSTRUCTION)` texels
/// from its centre, and since every point is within `sqrt(1/2)` of a texel centre,
/// `RECONSTRUCTION >= 1/2 / EXTENT^2` guarantees a non-empty loop.
pub const RECONSTRUCTION: f64 = 1.0 / 3.0;

/// `EXTENT^2`: texels with `Q < EXTENT2` are inside.
const EXTENT2: f32 = EXTENT * EXTENT;

/// Half-width limit of the texel loop's bounding box, texels per side.
pub const MAX_RADIUS: f32 = 64.0;

/// `W(r^2) = (exp(-2 r^2) - exp(-2 E^2)) / (1 - exp(-2 E^2))`, `E` = [`EXTENT`], at the
/// centre of each table bin: `1` at the centre, `0` at the cut.
#[must_use]
pub fn weight_table() -> &'static [f32; WEIGHT_TABLE_SIZE] {
    static T: OnceLock<[f32; WEIGHT_TABLE_SIZE]> = OnceLock::new();
    T.get_or_init(|| {
        let e2 = f64::from(EXTENT2);
        let edge = (-2.0 * e2).exp();
        core::array::from_fn(|i| {
            let r2 = (i as f64 + 0.5) / WEIGHT_TABLE_SIZE as f64 * e2;
            (((-2.0 * r2).exp() - edge) / (1.0 - edge)) as f32
        })
    })
}

/// The conic of one level: `Q(x, y) = A x^2 + B x y + C y^2`, inside for `Q < EXTENT^2`, its
/// bounding box half-widths and its chords along each texel axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Conic {
    /// Coefficient of `x^2`.
    pub a: f32,
    /// Coefficient of `x y`.
    pub b: f32,
    /// Coefficient of `y^2`.
    pub c: f32,
    /// Bounding-box half-width along x, texels.
    pub du: f32,
    /// Bounding-box half-width along y, texels.
    pub dv: f32,
    /// Chords along x (one per texel row).
    pub rows: Chords,
    /// Chords along y (one per texel column).
    pub cols: Chords,
}

/// The chords of an ellipse `Q < EXTENT^2` along one axis: at distance `h` across
/// that axis from the centre, the chord is centred at `slope · h` and its half-length
/// is `sqrt(hw0 - hw1 · h^2)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Chords {
    /// Offset of the chord's centre per unit of `h`.
    pub slope: f32,
    /// Squared half-length at `h = 0`.
    pub hw0: f32,
    /// Decrease of the squared half-length per `h^2`.
    pub hw1: f32,
}

/// The EWA parameters of one quad: the clamped ellipse and `lambda` before bias.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EwaPlan {
    /// Covariance of the (clamped) footprint in base-level texels: `[xx, xy, yy]`.
    pub cov: [f64; 3],
    /// `log2` of the clamped minor semi-axis.
    pub lambda_base: f32,
}

/// Steps 1–2 of the module docs.
#[must_use]
pub fn ewa_plan(j: &Jacobian, max_aniso: f32) -> EwaPlan {
    let e = j.ellipse();
    let a = f64::from(e.major);
    let b = f64::from(e.minor).max(a / f64::from(max_aniso.max(1.0)));
    let (cx, cy) = (f64::from(e.dir.x), f64::from(e.dir.y));
    // R diag(a², b²) Rᵀ with R's first column the major direction.
    let (a2, b2) = (a * a, b * b);
    let cov = [
        a2 * cx * cx + b2 * cy * cy,
        (a2 - b2) * cx * cy,
        a2 * cy * cy + b2 * cx * cx,
    ];
    EwaPlan {
        cov: if cov.iter().all(|v| v.is_finite()) {
            cov
        } else {
            [0.0; 3]
        },
        lambda_base: crate::lod::log2_f32(b as f32),
    }
}

/// Step 3: the conic of the plan on a level scaled by `(sx, sy)` from the base level.
#[must_use]
pub fn level_conic(plan: &EwaPlan, sx: f64, sy: f64) -> Conic {
    let xx = plan.cov[0] * sx * sx + RECONSTRUCTION;
    let xy = plan.cov[1] * sx * sy;
    let yy = plan.cov[2] * sy * sy + RECONSTRUCTION;
    let det = (xx * yy - xy * xy).max(1e-12);
    let e2 = f64::from(EXTENT2);
    // `Q(x, y) < E^2` at fixed `y`: `x` in `(xy / yy) y ± sqrt((det / yy) (E^2 - y^2 / yy))`
    // (and symmetrically at fixed `x`).
    let chords = |across: f64| Chords {
        slope: (xy / across) as f32,
        hw0: (det / across * e2) as f32,
        hw1: (det / (across * across)) as f32,
    };
    Conic {
        a: (yy / det) as f32,
        b: (-2.0 * xy / det) as f32,
        c: (xx / det) as f32,
        du: (xx.sqrt() as f32 * EXTENT).min(MAX_RADIUS),
        dv: (yy.sqrt() as f32 * EXTENT).min(MAX_RADIUS),
        rows: chords(yy),
        cols: chords(xx),
    }
}

/// `Q · BIN_SCALE` is the weight-table bin.
const BIN_SCALE: f32 = WEIGHT_TABLE_SIZE as f32 / EXTENT2;

/// One chord of the ellipse for one lane, in texels relative to the lane's base texel
/// (`floor` of its centre): texels `pos .. pos + n` along the scan axis on line `line`
/// across it. `q` is `Q · BIN_SCALE + PAD_OFFSET` at the first texel, stepped by
/// forward differences (`q += dq; dq += ddq` per texel).
#[derive(Clone, Copy, Debug)]
struct Span {
    line: i32,
    pos: i32,
    n: u32,
    q: f32,
    dq: f32,
    ddq: f32,
}

/// Calls `f` with each non-empty chord of the ellipse `Q(x, y) = a x^2 + b x y + c y^2 <
/// EXTENT^2` (`x` along the scan axis, `y` across it) centred at `(fx, fy)` (in
/// `[0, 1)`: the fraction of the centre relative to the base texel, texel centres at
/// integers), clipped to the bounding box `(dx, dy)`: the texels of testing `Q <
/// EXTENT^2` over the whole box (up to `f32` rounding of texels on the cut, which
/// then get weight zero).
///
/// Per chord, its ends are solved in closed form (one square root).
#[inline(always)]
fn for_each_span(
    (a, b, c): (f32, f32, f32),
    ch: &Chords,
    (fx, fy): (f32, f32),
    (dx, dy): (f32, f32),
    mut f: impl FnMut(Span),
) {
    let (a, b, c) = (a * BIN_SCALE, b * BIN_SCALE, c * BIN_SCALE);
    let ddq = 2.0 * a;
    let (bx0, bx1) = ((fx - dx).ceil(), (fx + dx).floor());
    let (y0, y1) = (small_int((fy - dy).ceil()), small_int((fy + dy).floor()));
    for j in y0..=y1 {
        let h = j as f32 - fy;
        let t = ch.hw0 - ch.hw1 * h * h;
        let hw = if t > 0.0 { t } else { 0.0 }.sqrt();
        let xc = fx + ch.slope * h;
        let (c0, c1) = ((xc - hw).ceil(), (xc + hw).floor());
        // A NaN chord fails the comparisons: the box bounds win.
        let x0 = if c0 > bx0 { c0 } else { bx0 };
        let x1 = if c1 < bx1 { c1 } else { bx1 };
        if x0 <= x1 {
            let d0 = x0 - fx;
            let pos = small_int(x0);
            f(Span {
                line: j,
                pos,
                n: (small_int(x1) - pos + 1) as u32,
                q: (a * d0 + b * h) * d0 + c * h * h + PAD_OFFSET,
                dq: a * (2.0 * d0 + 1.0) + b * h,
                ddq,
            });
        }
    }
}

/// An integer-valued `x` with `|x| < 2^22` as `i32` (adding `1.5 · 2^23` puts it in
/// the low mantissa bits; cheaper than a saturating cast). The loop's bounds are
/// within [`MAX_RADIUS`] + 1 of 0.
#[inline(always)]
fn small_int(x: f32) -> i32 {
    const M: f32 = 12_582_912.0;
    (x + M).to_bits() as i32 - M.to_bits() as i32
}

/// [`weight_table`] padded for a branch-free lookup from `p = Q · BIN_SCALE +
/// PAD_OFFSET`: entry `round(p) mod PADDED` (the rounding done by adding [`MAGIC`])
/// is bin `floor(Q · BIN_SCALE)` inside the cut, bin 0 a little below 0 and zero at
/// and beyond the cut (a texel the chord's rounding let in), and in bounds for any
/// `p`.
fn padded_table() -> &'static [f32; PADDED] {
    static T: OnceLock<[f32; PADDED]> = OnceLock::new();
    T.get_or_init(|| {
        let t = weight_table();
        core::array::from_fn(|i| match i.checked_sub(PADDED / 2) {
            None => t[0],
            Some(b) => t.get(b).copied().unwrap_or(0.0),
        })
    })
}

/// Entries of [`padded_table`].
const PADDED: usize = 1024;

/// `Q · BIN_SCALE + PAD_OFFSET` rounds to `floor(Q · BIN_SCALE) + PADDED / 2`.
const PAD_OFFSET: f32 = (PADDED / 2) as f32 - 0.5;

/// `2^23`: adding it to a value in `[0, 2^23)` rounds the value to an integer held in
/// the low mantissa bits.
const MAGIC: f32 = 8_388_608.0;

/// The weight of `p = Q · BIN_SCALE + PAD_OFFSET`.
#[inline(always)]
fn weight(table: &[f32; PADDED], p: f32) -> f32 {
    table[((p + MAGIC).to_bits() as usize) & (PADDED - 1)]
}

/// The running sums of one lane: `sum W (texel - r)`, `sum W`, texels read and the
/// first texel `r` (the differences make a footprint of equal texels exact: the sum
/// is exactly zero).
#[derive(Clone, Copy, Debug, Default)]
struct Sums {
    acc: Vec4,
    total: f32,
    n: u64,
    r: Option<Vec4>,
}

/// Where a lane's texels come from: RGBA8 UNORM bytes (raw `0..=255` values, read by
/// offset) or any format through [`Level::texel_linear`].
#[derive(Clone, Copy)]
enum Source<'a> {
    Unorm8(&'a [u8]),
    Linear,
}

/// The scan of one lane on one level: along rows (`x`) or columns (`y`), whichever
/// has the fewer chords.
#[derive(Clone, Copy)]
struct Scan {
    /// Scanning columns: the scan axis is `t`.
    cols: bool,
    /// Byte strides of one texel along and across the scan axis.
    stride: (usize, usize),
}

impl Scan {
    /// Texel `(x, y)` of position `p` on line `l`.
    #[inline(always)]
    fn texel(self, p: u32, l: u32) -> (u32, u32) {
        if self.cols {
            (l, p)
        } else {
            (p, l)
        }
    }
}

/// Step 4 on one level for one lane centred at texel-space `(u, v)`: the [`Sums`].
/// Texel values are raw (bytes for [`Source::Unorm8`]); `border` in the same units.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn ewa_lane<C: Counters>(
    lvl: &Level,
    src: Source<'_>,
    (wrap_s, wrap_t): (Wrap, Wrap),
    table: &[f32; PADDED],
    k: &Conic,
    li: u32,
    (u, v): (f32, f32),
    border: Vec4,
    c: &mut C,
) -> Sums {
    let mut sums = Sums::default();
    // Texel centres at i + 1/2: shift so they sit at integers.
    let (u, v) = (u - 0.5, v - 0.5);
    if !(u.is_finite() && v.is_finite()) {
        return sums;
    }
    let (fu, fv) = (u.floor(), v.floor());
    // Exact: a float minus its floor.
    let (uf, vf) = (u - fu, v - fv);
    let (ui, vi) = (fu as i64, fv as i64);
    let width = lvl.width() as usize;
    let (scan, along, across, wraps, base, ch, form, frac, bbox) = if k.dv > k.du {
        (
            Scan {
                cols: true,
                stride: (width * 4, 4),
            },
            lvl.axis_t(),
            lvl.axis_s(),
            (wrap_t, wrap_s),
            (vi, ui),
            &k.cols,
            (k.c, k.b, k.a),
            (vf, uf),
            (k.dv, k.du),
        )
    } else {
        (
            Scan {
                cols: false,
                stride: (4, width * 4),
            },
            lvl.axis_s(),
            lvl.axis_t(),
            (wrap_s, wrap_t),
            (ui, vi),
            &k.rows,
            (k.a, k.b, k.c),
            (uf, vf),
            (k.du, k.dv),
        )
    };
    let size = along.size();
    for_each_span(form, ch, frac, bbox, |sp| {
        let line = across.wrap(wraps.1, base.1.saturating_add(i64::from(sp.line)));
        let pos = base.0.saturating_add(i64::from(sp.pos));
        let (mut q, mut dq) = (sp.q, sp.dq);
        sums.n += u64::from(sp.n);
        let in_range = pos >= 0 && pos + i64::from(sp.n) <= i64::from(size);
        match src {
            // Every wrap mode is the identity inside the level; `Repeat` splits a chord
            // into in-range runs.
            Source::Unorm8(bytes) if line != BORDER && (in_range || wraps.0 == Wrap::Repeat) => {
                let mut p = along.wrap(Wrap::Repeat, pos);
                let mut left = sp.n;
                let (mut acc, mut total) = (Vec4::ZERO, 0.0f32);
                let r = *sums.r.get_or_insert_with(|| {
                    let o = p as usize * scan.stride.0 + line as usize * scan.stride.1;
                    texel_to_vec4_raw([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]])
                });
                while left > 0 {
                    let m = left.min(size - p);
                    let mut o = p as usize * scan.stride.0 + line as usize * scan.stride.1;
                    for i in 0..m {
                        let px = &bytes[o..o + 4];
                        let w = weight(table, q);
                        acc += (texel_to_vec4_raw([px[0], px[1], px[2], px[3]]) - r) * w;
                        total += w;
                        q += dq;
                        dq += sp.ddq;
                        o += scan.stride.0;
                        let (x, y) = scan.texel(p + i, line);
                        c.texel(li, x, y);
                    }
                    left -= m;
                    p = 0;
                }
                sums.acc += acc;
                sums.total += total;
            }
            _ => {
                let (mut acc, mut total) = (Vec4::ZERO, 0.0f32);
                for i in pos..pos + i64::from(sp.n) {
                    let w = weight(table, q);
                    let p = along.wrap(wraps.0, i);
                    let t = if p == BORDER || line == BORDER {
                        c.border(1);
                        border
                    } else {
                        let (x, y) = scan.texel(p, line);
                        c.texel(li, x, y);
                        match src {
                            Source::Unorm8(bytes) => {
                                texel_to_vec4_raw(Level::fetch_bytes(bytes, width as u32, x, y))
                            }
                            Source::Linear => lvl.texel_linear(x, y),
                        }
                    };
                    let r = *sums.r.get_or_insert(t);
                    acc += (t - r) * w;
                    total += w;
                    q += dq;
                    dq += sp.ddq;
                }
                sums.acc += acc;
                sums.total += total;
            }
        }
    });
    sums
}

/// `base + rel` wrapped by `Repeat` on `axis` (`base` already in range).
#[inline(always)]
fn repeat_rel(axis: Axis, base: u32, rel: i32) -> u32 {
    let i = base as i32 + rel;
    if axis.is_pot() {
        i as u32 & (axis.size() - 1)
    } else {
        i.rem_euclid(axis.size() as i32) as u32
    }
}

/// The scan of [`ewa_lane_repeat8`], fixed per quad and level: along rows or (when the
/// ellipse is taller than wide, so that there are fewer chords) along columns.
#[derive(Clone, Copy)]
struct RepeatScan<'a> {
    bytes: &'a [u8],
    /// Bytes per texel row.
    row: usize,
    /// The scan axis and the axis across it.
    along: Axis,
    across: Axis,
    chords: Chords,
    /// The conic with `x` along the scan axis.
    form: (f32, f32, f32),
    /// Bounding-box half-widths along and across the scan axis.
    bbox: (f32, f32),
    /// The level prepared for the AVX2 chord loop, when it applies.
    #[cfg(all(
        target_arch = "x86_64",
        target_feature = "avx2",
        target_feature = "fma"
    ))]
    fast: Option<avx2::Level8<'a>>,
}

/// Where one lane's chords start on a [`RepeatScan`]: its centre relative to its base
/// texel (the floor of the centre, wrapped) and the reference texel `r`.
#[derive(Clone, Copy, Debug)]
struct Origin {
    /// The centre's fraction in `[0, 1)` along and across the scan axis.
    frac: (f32, f32),
    /// The base texel (wrapped), along and across the scan axis.
    base: (u32, u32),
    /// The texel nearest the centre (raw values).
    r: Vec4,
}

impl RepeatScan<'_> {
    /// The [`Origin`] of a lane centred at texel-space `(u, v)`; `None` when not finite.
    #[inline(always)]
    fn origin<const COLS: bool>(&self, (u, v): (f32, f32)) -> Option<Origin> {
        // Texel centres at i + 1/2: shift so they sit at integers.
        let (u, v) = (u - 0.5, v - 0.5);
        if !(u.is_finite() && v.is_finite()) {
            return None;
        }
        let (u, v) = if COLS { (v, u) } else { (u, v) };
        let (fu, fv) = (u.floor(), v.floor());
        let frac = (u - fu, v - fv);
        let base = (
            self.along.wrap(Wrap::Repeat, fu as i64),
            self.across.wrap(Wrap::Repeat, fv as i64),
        );
        let r = self.texel::<COLS>(
            repeat_rel(self.along, base.0, i32::from(frac.0 >= 0.5)),
            repeat_rel(self.across, base.1, i32::from(frac.1 >= 0.5)),
        );
        Some(Origin { frac, base, r })
    }

    /// Texel `p` along the scan axis on line `l` across it (raw values).
    #[inline(always)]
    fn texel<const COLS: bool>(&self, p: u32, l: u32) -> Vec4 {
        let (stride, line_stride) = if COLS { (self.row, 4) } else { (4, self.row) };
        let o = p as usize * stride + l as usize * line_stride;
        let b = self.bytes;
        texel_to_vec4_raw([b[o], b[o + 1], b[o + 2], b[o + 3]])
    }
}

/// [`ewa_lane`] for an RGBA8 UNORM level with `Repeat` on both axes (the common
/// case): no border, every chord one or more in-range runs of one texel line,
/// addressed by byte offset; `COLS`: scanning columns. The reference texel `r` is the
/// texel nearest the centre, always inside the ellipse (its centre is within
/// `sqrt(1/2)` of the centre and the ellipse reaches at least `0.87` texels from it,
/// see [`RECONSTRUCTION`]).
#[inline(always)]
fn ewa_lane_repeat8<const COLS: bool, C: Counters>(
    sc: &RepeatScan<'_>,
    table: &[f32; PADDED],
    li: u32,
    (u, v): (f32, f32),
    c: &mut C,
) -> Sums {
    let mut sums = Sums::default();
    let Some(Origin {
        frac: (uf, vf),
        base,
        r,
    }) = sc.origin::<COLS>((u, v))
    else {
        return sums;
    };
    let (along, across) = (sc.along, sc.across);
    let stride = if COLS { sc.row } else { 4 };
    let line_stride = if COLS { 4 } else { sc.row };
    let bytes = sc.bytes;
    let size = along.size();
    let (mut acc, mut total, mut n) = (Vec4::ZERO, 0.0f32, 0u32);
    for_each_span(sc.form, &sc.chords, (uf, vf), sc.bbox, |sp| {
        let line = repeat_rel(across, base.1, sp.line);
        let mut p = repeat_rel(along, base.0, sp.pos);
        let (mut q, mut dq) = (sp.q, sp.dq);
        n += sp.n;
        let line_off = line as usize * line_stride;
        let mut left = sp.n;
        loop {
            let m = left.min(size - p);
            let o = line_off + p as usize * stride;
            if COLS {
                for i in 0..m as usize {
                    let o = o + i * stride;
                    let px = &bytes[o..o + 4];
                    let w = weight(table, q);
                    acc += (texel_to_vec4_raw([px[0], px[1], px[2], px[3]]) - r) * w;
                    total += w;
                    q += dq;
                    dq += sp.ddq;
                    c.texel(li, line, p + i as u32);
                }
            } else {
                let run = &bytes[o..o + m as usize * 4];
                for (i, px) in run.chunks_exact(4).enumerate() {
                    let w = weight(table, q);
                    acc += (texel_to_vec4_raw([px[0], px[1], px[2], px[3]]) - r) * w;
                    total += w;
                    q += dq;
                    dq += sp.ddq;
                    c.texel(li, p + i as u32, line);
                }
            }
            left -= m;
            if left == 0 {
                break;
            }
            p = 0;
        }
    });
    sums.acc = acc;
    sums.total = total;
    sums.n = u64::from(n);
    sums.r = Some(r);
    sums
}

/// [`ewa_lane_repeat8`] of a quad's live lanes at once on the AVX2 chord loop
/// ([`avx2::Level8::quad`]), the level's RGBA8 `Repeat` scan `sc` prepared for it as
/// `l8`; `(s, t, mask)` the quad, `(w, h)` the level's size. The counters see each
/// lane's texels in the portable loop's order (its chords, from the same chord ends),
/// lane by lane, when the counters record texels ([`Counters::TEXELS`]); counters that
/// read no addresses ([`Counters::ADDRESSES`]) get each lane's count in one call.
#[cfg(all(
    target_arch = "x86_64",
    target_feature = "avx2",
    target_feature = "fma"
))]
fn ewa_quad_repeat8<const COLS: bool, C: Counters>(
    sc: &RepeatScan<'_>,
    l8: &avx2::Level8<'_>,
    table: &[f32; PADDED],
    li: u32,
    (s, t, mask): ([f32; 4], [f32; 4], u8),
    (w, h): (f32, f32),
    c: &mut C,
) -> [Vec4; 4] {
    let (along, across) = (sc.along, sc.across);
    let (dx, dy) = sc.bbox;
    let mut px = [avx2::Pixel::DEAD; 4];
    let mut live = [false; 4];
    for i in 0..4 {
        if mask & (1 << i) == 0 {
            continue;
        }
        let Some(Origin { frac, base, r }) = sc.origin::<COLS>((s[i] * w, t[i] * h)) else {
            continue;
        };
        let (uf, vf) = frac;
        px[i] = avx2::Pixel {
            frac,
            bx: ((uf - dx).ceil(), (uf + dx).floor()),
            ys: (small_int((vf - dy).ceil()), small_int((vf + dy).floor())),
            base,
            r,
        };
        live[i] = true;
    }
    let (a, b, cc) = sc.form;
    let sums = l8.quad(
        table,
        (a * BIN_SCALE, b * BIN_SCALE, cc * BIN_SCALE),
        &sc.chords,
        &px,
    );
    core::array::from_fn(|i| {
        if !live[i] {
            return Vec4::ZERO;
        }
        let p = &px[i];
        let (acc, total, n) = sums[i];
        if C::TEXELS && !C::ADDRESSES {
            // The same chords' texel count, without their addresses.
            c.texels(li, u64::from(n));
        } else if C::TEXELS {
            for_each_span(sc.form, &sc.chords, p.frac, sc.bbox, |sp| {
                let line = repeat_rel(across, p.base.1, sp.line);
                for k in 0..sp.n as i32 {
                    let pos = repeat_rel(along, p.base.0, sp.pos.wrapping_add(k));
                    let (x, y) = if COLS { (line, pos) } else { (pos, line) };
                    c.texel(li, x, y);
                }
            });
        }
        // The bilinear unit takes four texels per operation.
        c.taps(u64::from(n).div_ceil(4));
        if total > 0.0 {
            (p.r + acc / total) / 255.0
        } else {
            Vec4::ZERO
        }
    })
}

/// EWA of four lanes on level `li`; `SIMD`: the RGBA8 `Repeat` chords of
/// power-of-two levels take the AVX2 quad loop (where the build has it).
fn ewa_level4<const SIMD: bool, C: Counters>(
    tex: &Texture,
    sampler: &Sampler,
    plan: &EwaPlan,
    li: u32,
    (s, t, mask): (Vec4, Vec4, u8),
    c: &mut C,
) -> [Vec4; 4] {
    let base = tex.level(sampler.base_level);
    let lvl = tex.level(li);
    let sx = f64::from(lvl.width()) / f64::from(base.width());
    let sy = f64::from(lvl.height()) / f64::from(base.height());
    let k = level_conic(plan, sx, sy);
    let (w, h) = (lvl.axis_s().size_f32(), lvl.axis_t().size_f32());
    let border = Vec4::from(sampler.border.rgba());
    let wrap = (sampler.wrap_s, sampler.wrap_t);
    // Raw values to linear: a division, as `texel_to_vec4_raw(t) / 255` (bit-exact for
    // a footprint of equal texels).
    let (src, unit, border) = match (lvl.texels(), lvl.format()) {
        (Texels::Bytes(bytes), Format::Rgba8Unorm) => {
            (Source::Unorm8(bytes), 255.0, border * 255.0)
        }
        _ => (Source::Linear, 1.0, border),
    };
    let table = padded_table();
    // Both loops scan along the longer axis: the fewer chords.
    let cols = k.dv > k.du;
    let scan = match src {
        Source::Unorm8(bytes) if wrap == (Wrap::Repeat, Wrap::Repeat) => {
            let (ax, ay) = (lvl.axis_s(), lvl.axis_t());
            let row = lvl.width() as usize * 4;
            // Chords run along `along` (rows: s; columns: t), stepping across the other.
            let (along, across, chords, form, bbox) = if cols {
                (ay, ax, k.cols, (k.c, k.b, k.a), (k.dv, k.du))
            } else {
                (ax, ay, k.rows, (k.a, k.b, k.c), (k.du, k.dv))
            };
            Some(RepeatScan {
                bytes,
                row,
                along,
                across,
                chords,
                form,
                bbox,
                #[cfg(all(
                    target_arch = "x86_64",
                    target_feature = "avx2",
                    target_feature = "fma"
                ))]
                // Power-of-two axes (which `Level8::new` requires) checked first, so a
                // column copy is made only for a level the loop takes.
                fast: if !(SIMD && along.is_pot() && across.is_pot()) {
                    None
                } else if cols {
                    // Columns from the column-major copy, contiguous; a row apart in
                    // the texels of a level too large for one.
                    match lvl.columns() {
                        Some(b) => avx2::Level8::new(b, (4, 4 * ay.size() as usize), along, across),
                        None => avx2::Level8::new(bytes, (row, 4), along, across),
                    }
                } else {
                    avx2::Level8::new(bytes, (4, row), along, across)
                },
            })
        }
        _ => None,
    };
    let (s, t) = (s.to_array(), t.to_array());
    #[cfg(all(
        target_arch = "x86_64",
        target_feature = "avx2",
        target_feature = "fma"
    ))]
    if let Some((sc, l8)) = scan.as_ref().and_then(|sc| Some((sc, sc.fast.as_ref()?))) {
        let quad = (s, t, mask);
        return if cols {
            ewa_quad_repeat8::<true, C>(sc, l8, table, li, quad, (w, h), c)
        } else {
            ewa_quad_repeat8::<false, C>(sc, l8, table, li, quad, (w, h), c)
        };
    }
    for_live_lanes(mask, |i| {
        let uv = (s[i] * w, t[i] * h);
        let sums = match (src, &scan) {
            (_, Some(sc)) if cols => ewa_lane_repeat8::<true, C>(sc, table, li, uv, c),
            (_, Some(sc)) => ewa_lane_repeat8::<false, C>(sc, table, li, uv, c),
            _ => ewa_lane(lvl, src, wrap, table, &k, li, uv, border, c),
        };
        // The bilinear unit takes four texels per operation.
        c.taps(sums.n.div_ceil(4));
        match sums.r {
            Some(r) if sums.total > 0.0 => (r + sums.acc / sums.total) / unit,
            _ => Vec4::ZERO,
        }
    })
}

impl QuadKernel for EwaKernel {
    const PIPELINE: Pipeline = Pipeline::Ewa;

    fn sample4<C: Counters>(
        bs: &BoundSampler<'_>,
        s: Vec4,
        t: Vec4,
        fp: &Footprint,
        mask: u8,
        c: &mut C,
    ) -> [Vec4; 4] {
        sample4_with::<SIMD, C>(bs, s, t, fp, mask, c)
    }
}

/// [`EwaKernel::sample4`]; `SIMD`: the RGBA8 `Repeat` chords take the AVX2 loop (where
/// the build has it), else the portable one.
#[inline(always)]
fn sample4_with<const SIMD: bool, C: Counters>(
    bs: &BoundSampler<'_>,
    s: Vec4,
    t: Vec4,
    fp: &Footprint,
    mask: u8,
    c: &mut C,
) -> [Vec4; 4] {
    let (tex, sampler) = (bs.texture(), bs.sampler());
    let Footprint::Jacobian(j) = fp else {
        return MipmapKernel::sample4(bs, s, t, fp, mask, c);
    };
    c.probes(u64::from(mask.count_ones()));
    let plan = ewa_plan(j, sampler.effective_max_anisotropy());
    let choice = levels_for(bs, plan.lambda_base);
    let a = ewa_level4::<SIMD, C>(tex, sampler, &plan, choice.lo, (s, t, mask), c);
    if !choice.blends() {
        return a;
    }
    let b = ewa_level4::<SIMD, C>(tex, sampler, &plan, choice.hi, (s, t, mask), c);
    let w = choice.hi_weight();
    for_live_lanes(mask, |i| a[i] + (b[i] - a[i]) * w)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec4;

    /// The texel loop before row spans (kept as the reference of the fast path): the
    /// whole bounding box, `Q` evaluated per texel, `f64` sums.
    fn reference_lane(
        lvl: &Level,
        sampler: &Sampler,
        k: &Conic,
        u: f32,
        v: f32,
        mut fetch: impl FnMut(u32, u32) -> Vec4,
    ) -> (DVec4, f64, u64) {
        let table = weight_table();
        let (ax, ay) = (lvl.axis_s(), lvl.axis_t());
        let (u, v) = (u - 0.5, v - 0.5);
        if !(u.is_finite() && v.is_finite()) {
            return (DVec4::ZERO, 0.0, 0);
        }
        let (x0, x1) = ((u - k.du).ceil() as i64, (u + k.du).floor() as i64);
        let (y0, y1) = ((v - k.dv).ceil() as i64, (v + k.dv).floor() as i64);
        let mut acc = DVec4::ZERO;
        let mut total = 0.0f64;
        let mut n = 0;
        for y in y0..=y1 {
            let dy = (y as f64 - f64::from(v)) as f32;
            let ty = ay.wrap(sampler.wrap_t, y);
            for x in x0..=x1 {
                let dx = (x as f64 - f64::from(u)) as f32;
                let q = k.a * dx * dx + k.b * dx * dy + k.c * dy * dy;
                if q < EXTENT2 {
                    let bin = (q * (WEIGHT_TABLE_SIZE as f32 / EXTENT2)) as usize;
                    let w = table[bin.min(WEIGHT_TABLE_SIZE - 1)];
                    let tx = ax.wrap(sampler.wrap_s, x);
                    acc += fetch(tx, ty).as_dvec4() * f64::from(w);
                    total += f64::from(w);
                    n += 1;
                }
            }
        }
        (acc, total, n)
    }

    /// [`EwaKernel::sample4`] on the reference loop, with the texels read.
    fn reference_sample4(
        tex: &Texture,
        sampler: &Sampler,
        s: Vec4,
        t: Vec4,
        j: &Jacobian,
        mask: u8,
    ) -> ([Vec4; 4], u64) {
        let plan = ewa_plan(j, sampler.effective_max_anisotropy());
        let choice = crate::lod::select_levels(
            crate::lod::final_lod(plan.lambda_base, sampler),
            sampler,
            tex.level_count(),
        );
        let mut fetched = 0;
        let mut level = |li: u32| {
            let base = tex.level(sampler.base_level);
            let lvl = tex.level(li);
            let sx = f64::from(lvl.width()) / f64::from(base.width());
            let sy = f64::from(lvl.height()) / f64::from(base.height());
            let k = level_conic(&plan, sx, sy);
            let (w, h) = (lvl.axis_s().size_f32(), lvl.axis_t().size_f32());
            let border = Vec4::from(sampler.border.rgba());
            for_live_lanes(mask, |i| {
                let (u, v) = (s[i] * w, t[i] * h);
                let (acc, total, n) = reference_lane(lvl, sampler, &k, u, v, |x, y| {
                    if x == BORDER || y == BORDER {
                        border
                    } else {
                        lvl.texel_linear(x, y)
                    }
                });
                fetched += n;
                if total > 0.0 {
                    (acc / total).as_vec4()
                } else {
                    Vec4::ZERO
                }
            })
        };
        let a = level(choice.lo);
        if !choice.blends() {
            return (a, fetched);
        }
        let b = level(choice.hi);
        let w = choice.hi_weight();
        (for_live_lanes(mask, |i| a[i] + (b[i] - a[i]) * w), fetched)
    }

    /// A small xorshift generator (tests only).
    struct Rng(u64);

    impl Rng {
        fn next(&mut self) -> f64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
        fn range(&mut self, lo: f64, hi: f64) -> f32 {
            (lo + (hi - lo) * self.next()) as f32
        }
    }

    /// The row-span loop reads the reference's texels (up to texels on the cut) and
    /// returns its results: on random footprints (all wrap modes, UNORM8 and float
    /// textures, anisotropy up to the limit and beyond), every lane within 2e-3 of
    /// the reference (a texel on the cut or on a weight-bin boundary moved by
    /// rounding) and 99 % of lanes within 1e-5; texel counts equal to within 0.1 %.
    #[test]
    fn row_spans_match_the_bounding_box_reference() {
        use crate::counters::FetchCounters;
        use crate::sampler::{AnisoMethod, BorderColor, Wrap};
        let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
        let textures = [
            Texture::from_fn(256, 256, noise(1)).unwrap(),
            Texture::from_fn(100, 37, noise(2)).unwrap(),
            Texture::from_rgba8_as(
                64,
                32,
                (0..64 * 32 * 4).map(|i| (i * 7919 % 256) as u8).collect(),
                Format::Rgba8Srgb,
            )
            .unwrap(),
            Texture::from_rgba32f(
                64,
                64,
                (0..64 * 64 * 4)
                    .map(|i| ((i * 7919) % 1000) as f32 / 500.0 - 0.5)
                    .collect(),
            )
            .unwrap(),
        ];
        let modes = [
            Wrap::Repeat,
            Wrap::MirroredRepeat,
            Wrap::ClampToEdge,
            Wrap::ClampToBorder,
            Wrap::MirrorClampToEdge,
        ];
        let (mut lanes, mut close, mut worst) = (0u64, 0u64, 0.0f32);
        let (mut fast_n, mut ref_n) = (0u64, 0u64);
        for i in 0..20_000u32 {
            let tex = &textures[i as usize % textures.len()];
            let mut smp = Sampler::anisotropic(
                modes[(i / 3) as usize % modes.len()],
                AnisoMethod::Ewa,
                [1.0, 4.0, 16.0, 64.0][(i / 15) as usize % 4],
            );
            smp.border = BorderColor::Custom([0.25, 0.5, 0.75, 1.0]);
            let (j, s, t) = random_footprint(&mut rng, tex);
            let mut cnt = FetchCounters::default();
            let fast = EwaKernel::sample4(
                &BoundSampler::new(tex, &smp),
                s,
                t,
                &Footprint::Jacobian(j),
                0b1111,
                &mut cnt,
            );
            let (want, n) = reference_sample4(tex, &smp, s, t, &j, 0b1111);
            fast_n += cnt.texel_fetches + cnt.border_texels;
            ref_n += n;
            for (a, b) in fast.iter().zip(&want) {
                let d = (*a - *b).abs().max_element();
                lanes += 1;
                close += u64::from(d <= 1e-5);
                worst = worst.max(d);
            }
        }
        assert!(worst <= 2e-3, "worst lane {worst}");
        assert!(
            close * 100 >= lanes * 99,
            "{close} of {lanes} lanes within 1e-5"
        );
        let rel = (fast_n as f64 - ref_n as f64).abs() / ref_n as f64;
        assert!(rel < 1e-3, "texels {fast_n} vs {ref_n}");
    }

    /// A random footprint on `tex`: from 1/8 texel to 200 texels per pixel, anisotropy up
    /// to 128, any direction, centred anywhere in `[-3, 4)²`; its Jacobian and the four
    /// lanes' `(s, t)` that give it as coarse derivatives.
    fn random_footprint(rng: &mut Rng, tex: &Texture) -> (Jacobian, Vec4, Vec4) {
        let (w, h) = (tex.width() as f64, tex.height() as f64);
        let scale = 2.0f64.powf(f64::from(rng.range(-3.0, 7.6)));
        let ang = f64::from(rng.range(0.0, 6.3));
        let aniso = 2.0f64.powf(f64::from(rng.range(0.0, 7.0)));
        let (c, s_) = (ang.cos(), ang.sin());
        let j = Jacobian {
            ux: (scale * aniso * c) as f32,
            vx: (scale * aniso * s_) as f32,
            uy: (-scale * s_) as f32,
            vy: (scale * c) as f32,
        };
        let s0 = f64::from(rng.range(-3.0, 4.0));
        let t0 = f64::from(rng.range(-3.0, 4.0));
        let s = Vec4::from_array(core::array::from_fn(|k| {
            (s0 + f64::from(j.ux) * (k & 1) as f64 / w + f64::from(j.uy) * (k >> 1) as f64 / w)
                as f32
        }));
        let t = Vec4::from_array(core::array::from_fn(|k| {
            (t0 + f64::from(j.vx) * (k & 1) as f64 / h + f64::from(j.vy) * (k >> 1) as f64 / h)
                as f32
        }));
        (j, s, t)
    }

    /// Hashed RGBA8 noise of `seed` at texel `(x, y)` (for [`Texture::from_fn`]).
    fn noise(seed: u32) -> impl Fn(u32, u32) -> [u8; 4] {
        move |x: u32, y: u32| {
            let h = (x.wrapping_mul(73_856_093) ^ y.wrapping_mul(19_349_663) ^ seed)
                .wrapping_mul(2_654_435_761);
            h.to_le_bytes()
        }
    }

    /// Random footprints of the RGBA8 `Repeat` fast path: power-of-two levels (the
    /// AVX2 chord loop where the build has it) and not (the portable loop either way).
    fn repeat8_cases(mut f: impl FnMut(&Texture, &Sampler, Vec4, Vec4, &Jacobian)) {
        use crate::sampler::AnisoMethod;
        let mut rng = Rng(0x2545_F491_4F6C_DD1D);
        let textures = [
            Texture::from_fn(256, 256, noise(3)).unwrap(),
            Texture::from_fn(64, 16, noise(4)).unwrap(),
            Texture::from_fn(8, 4, noise(5)).unwrap(),
            Texture::from_fn(100, 36, noise(6)).unwrap(),
        ];
        for i in 0..20_000u32 {
            let tex = &textures[i as usize % textures.len()];
            let smp = Sampler::anisotropic(
                Wrap::Repeat,
                AnisoMethod::Ewa,
                [1.0, 4.0, 16.0, 64.0][(i / 7) as usize % 4],
            );
            let (j, s, t) = random_footprint(&mut rng, tex);
            f(tex, &smp, s, t, &j);
        }
    }

    /// The AVX2 quad loop against the portable loop on the same footprints: the same
    /// texels (equal counters) and weights, the sums in another order: every lane
    /// within 2e-6 (measured 9.5e-7), 70 % identical (measured 79 %).
    #[test]
    fn simd_chords_match_the_portable_loop() {
        use crate::counters::FetchCounters;
        let (mut lanes, mut exact, mut worst) = (0u64, 0u64, 0.0f32);
        repeat8_cases(|tex, smp, s, t, j| {
            let fp = Footprint::Jacobian(*j);
            let bs = BoundSampler::new(tex, smp);
            let (mut c1, mut c2) = (FetchCounters::default(), FetchCounters::default());
            let a = sample4_with::<true, _>(&bs, s, t, &fp, 0b1111, &mut c1);
            let b = sample4_with::<false, _>(&bs, s, t, &fp, 0b1111, &mut c2);
            assert_eq!(c1, c2);
            for (x, y) in a.iter().zip(&b) {
                let d = (*x - *y).abs().max_element();
                lanes += 1;
                exact += u64::from(d == 0.0);
                worst = worst.max(d);
            }
        });
        eprintln!("worst {worst:e}, {exact} of {lanes} exact");
        assert!(worst <= 2e-6, "worst lane {worst}");
        assert!(exact * 10 >= lanes * 7, "{exact} of {lanes} lanes exact");
    }

    /// The AVX2 quad loop takes each lane on its own: against the whole quad, a
    /// masked-off or non-finite lane comes back zero and leaves the others
    /// bit-identical. And the counters see the portable loop's texels, taps and order
    /// (scanning in the same direction), lane by lane; the fetch counts are the
    /// portable loop's too.
    #[test]
    fn simd_quad_lanes_are_independent_and_counted_in_order() {
        use crate::counters::{FetchCounters, Log, NoCounters};
        let (mut k, mut zeroed) = (0u32, 0u32);
        repeat8_cases(|tex, smp, s, t, j| {
            k += 1;
            if k % 4 != 0 {
                return;
            }
            let fp = Footprint::Jacobian(*j);
            let bs = BoundSampler::new(tex, smp);
            let (mut simd, mut port) = (Log::default(), Log::default());
            let full = sample4_with::<true, _>(&bs, s, t, &fp, 0b1111, &mut simd);
            let _ = sample4_with::<false, _>(&bs, s, t, &fp, 0b1111, &mut port);
            assert_eq!(simd.0, port.0, "case {k}");
            // The fetch counts, which the AVX2 loop adds per lane without addresses.
            let (mut simd, mut port) = (FetchCounters::default(), FetchCounters::default());
            let _ = sample4_with::<true, _>(&bs, s, t, &fp, 0b1111, &mut simd);
            let _ = sample4_with::<false, _>(&bs, s, t, &fp, 0b1111, &mut port);
            assert_eq!(simd, port, "case {k}");
            assert!(simd.texel_fetches > 0, "case {k}");
            let mask = (k / 4 % 15 + 1) as u8;
            let bad = (k / 60 % 4) as usize;
            let mut s2 = s.to_array();
            s2[bad] = [f32::NAN, f32::INFINITY][(k / 240 % 2) as usize];
            let got =
                sample4_with::<true, _>(&bs, Vec4::from_array(s2), t, &fp, mask, &mut NoCounters);
            for i in 0..4 {
                let want = if mask & (1 << i) == 0 || i == bad {
                    zeroed += 1;
                    Vec4::ZERO
                } else {
                    full[i]
                };
                let bits = |v: Vec4| v.to_array().map(f32::to_bits);
                assert_eq!(bits(got[i]), bits(want), "case {k} lane {i} mask {mask:b}");
            }
        });
        assert!(zeroed > 5000, "{zeroed}");
    }

    /// A constant texture comes back exactly on both loops, at any footprint.
    #[test]
    fn constant_textures_are_exact_on_both_loops() {
        use crate::counters::NoCounters;
        let texel = [201u8, 7, 0, 255];
        let want = texel_to_vec4_raw(texel) / 255.0;
        let flat = [
            Texture::from_fn(256, 256, |_, _| texel).unwrap(),
            Texture::from_fn(16, 8, |_, _| texel).unwrap(),
        ];
        let mut k = 0u32;
        repeat8_cases(|_, smp, s, t, j| {
            k += 1;
            let tex = &flat[k as usize % 2];
            let fp = Footprint::Jacobian(*j);
            let bs = BoundSampler::new(tex, smp);
            let a = sample4_with::<true, _>(&bs, s, t, &fp, 0b1111, &mut NoCounters);
            let b = sample4_with::<false, _>(&bs, s, t, &fp, 0b1111, &mut NoCounters);
            assert_eq!(a, [want; 4]);
            assert_eq!(b, [want; 4]);
        });
    }

    #[test]
    fn weight_table_is_a_normalised_gaussian() {
        let t = weight_table();
        assert!((t[0] - 1.0).abs() < 0.01 && t[0] < 1.0);
        assert!(t[WEIGHT_TABLE_SIZE - 1] > 0.0 && t[WEIGHT_TABLE_SIZE - 1] < 0.005);
        assert!(t.windows(2).all(|w| w[0] > w[1]));
        // Bin 128's centre is r² = (128.5 / 256) · 2.25; the weight is normalised to the
        // cut at r² = 2.25.
        let r2 = 128.5 / 256.0 * 2.25;
        let edge = (-2.0f64 * 2.25).exp();
        let want = ((-2.0f64 * r2).exp() - edge) / (1.0 - edge);
        assert!((f64::from(t[128]) - want).abs() < 1e-7);
    }

    #[test]
    fn plan_and_conic_closed_forms() {
        // Axis-aligned 8 x 1 footprint, limit 16: cov diag(64, 1), lambda 0.
        let p = ewa_plan(
            &Jacobian {
                ux: 8.0,
                vx: 0.0,
                uy: 0.0,
                vy: 1.0,
            },
            16.0,
        );
        assert!(
            (p.cov[0] - 64.0).abs() < 1e-9
                && p.cov[1].abs() < 1e-9
                && (p.cov[2] - 1.0).abs() < 1e-9
        );
        assert_eq!(p.lambda_base, 0.0);
        // Limit 4: minor raised to 2, lambda 1.
        let p = ewa_plan(
            &Jacobian {
                ux: 8.0,
                vx: 0.0,
                uy: 0.0,
                vy: 1.0,
            },
            4.0,
        );
        assert!((p.cov[2] - 4.0).abs() < 1e-9);
        assert_eq!(p.lambda_base, 1.0);
        // Conic at level 1 (scale 1/2): cov diag(16 + 1/3, 1 + 1/3) -> A = 3/49, C = 3/4;
        // the box reaches 1.5 radii.
        let k = level_conic(&p, 0.5, 0.5);
        assert!((k.a - 3.0 / 49.0).abs() < 1e-7 && k.b.abs() < 1e-7 && (k.c - 0.75).abs() < 1e-7);
        assert!((k.du - 1.5 * (49.0f32 / 3.0).sqrt()).abs() < 1e-5);
        assert!((k.dv - 1.5 * (4.0f32 / 3.0).sqrt()).abs() < 1e-5);
        // Zero Jacobian: the reconstruction filter alone, radius sqrt(1/3) texel, cut at
        // 1.5 sqrt(1/3) = 0.87 texel: every point is within sqrt(1/2) < 0.87 of a texel
        // centre.
        let p = ewa_plan(&Jacobian::default(), 16.0);
        let k = level_conic(&p, 1.0, 1.0);
        assert!((k.a - 3.0).abs() < 1e-6 && k.b == 0.0 && (k.c - 3.0).abs() < 1e-6);
        assert!(EXTENT * (RECONSTRUCTION as f32).sqrt() > 0.5f32.sqrt());
    }
}
