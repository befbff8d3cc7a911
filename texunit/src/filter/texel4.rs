//! Nearest and bilinear taps on any level, format and wrap mode, four lanes at once:
//! the building block of the mipmapped and anisotropic filters.
//!
//! UNORM8 levels blend integer weights with the raw bytes (every product and partial
//! sum below `2^24`, exact in `f32`, one final division), as the level-0 kernels do, so
//! a bilinear tap here is bit-identical to [`BilinearKernel`](crate::BilinearKernel).
//! sRGB and float levels blend decoded linear values in lerp form
//! (`a + alpha (b - a)`), which returns a constant exactly.

use glam::{IVec4, Mat4, Vec4};

use crate::address::{Axis, BORDER};
use crate::counters::Counters;
use crate::filter::bilinear::taps4;
use crate::format::Format;
use crate::lanes::{floor4, for_live_lanes, wrap4};
use crate::level::Level;
use crate::sampler::Sampler;
use crate::texture::Texture;
use crate::unorm::{texel_to_vec4_raw, UNORM8_SCALE};

#[cfg(all(
    target_arch = "x86_64",
    target_feature = "avx2",
    target_feature = "fma"
))]
#[path = "texel4_avx2.rs"]
mod avx2;
#[cfg(all(
    target_arch = "x86_64",
    target_feature = "avx2",
    target_feature = "fma"
))]
pub(crate) use avx2::{
    gather_pairs, interleave, row_sums, row_weights, FastAxis, FastLevel, FastSampler,
};

/// Whether the level-0 kernels' byte fast path applies: UNORM8 data and wrap modes
/// that never read the border.
#[inline]
#[must_use]
pub(crate) fn fast_path(tex: &Texture, sampler: &Sampler) -> bool {
    tex.format() == Format::Rgba8Unorm && !sampler.uses_border()
}

/// One level prepared for four-lane taps: the level lookup and, once per quad (shared by
/// every probe of the quad), whether it takes the AVX2 taps. Small on purpose: it is
/// built per quad, so everything derivable from the level is read from it on use.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LevelView<'a> {
    /// The level.
    pub(crate) lvl: &'a Level,
    /// Its index (for the counters).
    pub(crate) li: u32,
    /// The level prepared for the AVX2 taps, when they apply to it and the sampler.
    #[cfg(all(
        target_arch = "x86_64",
        target_feature = "avx2",
        target_feature = "fma"
    ))]
    fast: Option<avx2::FastLevel<'a>>,
}

impl<'a> LevelView<'a> {
    /// Level `li` of `tex` (built on first use), sampled with `p`'s sampler.
    #[inline(always)]
    pub(crate) fn new(tex: &'a Texture, li: u32, p: &TapParams) -> Self {
        Self::of(tex.level(li), li, p)
    }

    /// `lvl`, counted as level `li`, sampled with `p`'s sampler (its wraps and border
    /// decide, once, whether the level takes the AVX2 taps).
    #[inline(always)]
    pub(crate) fn of(lvl: &'a Level, li: u32, p: &TapParams) -> Self {
        #[cfg(not(all(
            target_arch = "x86_64",
            target_feature = "avx2",
            target_feature = "fma"
        )))]
        let _ = p;
        Self {
            lvl,
            li,
            #[cfg(all(
                target_arch = "x86_64",
                target_feature = "avx2",
                target_feature = "fma"
            ))]
            fast: p
                .fast
                .as_ref()
                .and_then(|k| avx2::FastLevel::new(lvl.bytes_unorm8()?, lvl, k)),
        }
    }

    /// The level prepared for the AVX2 taps, when they apply to it and the sampler.
    #[cfg(all(
        target_arch = "x86_64",
        target_feature = "avx2",
        target_feature = "fma"
    ))]
    #[inline(always)]
    pub(crate) fn fast(&self) -> Option<&avx2::FastLevel<'a>> {
        self.fast.as_ref()
    }

    /// The `s` axis.
    #[inline(always)]
    pub(crate) fn ax(&self) -> Axis {
        self.lvl.axis_s()
    }

    /// The `t` axis.
    #[inline(always)]
    pub(crate) fn ay(&self) -> Axis {
        self.lvl.axis_t()
    }

    /// The bytes of a UNORM8 level, four per texel, row-major (`None` for the other
    /// formats).
    #[inline(always)]
    pub(crate) fn unorm(&self) -> Option<&'a [u8]> {
        self.lvl.bytes_unorm8()
    }

    /// Raw UNORM8 texel `(x, y)` (both in range) as `0..=255` values.
    #[inline(always)]
    fn raw(texels: &[u8], w: u32, x: u32, y: u32) -> Vec4 {
        texel_to_vec4_raw(texel_at(texels, w, x, y))
    }
}

/// Texel `(x, y)` of UNORM8 bytes `w` texels wide (`x < w`, `y` in range). The texel
/// index is computed in `u32` (below `2^30` for sizes up to
/// [`MAX_TEXTURE_SIZE`](crate::texture::MAX_TEXTURE_SIZE), so it never wraps), which
/// lets the compiler see the byte offset cannot overflow: one bounds check per texel.
#[inline(always)]
pub(crate) fn texel_at(bytes: &[u8], w: u32, x: u32, y: u32) -> [u8; 4] {
    let i = y.wrapping_mul(w).wrapping_add(x) as usize * 4;
    let b = &bytes[i..i + 4];
    [b[0], b[1], b[2], b[3]]
}

/// The sampler constants of the tap arithmetic, derived once per quad (before its
/// levels, which share them).
#[derive(Clone, Copy, Debug)]
pub(crate) struct TapParams {
    /// Sub-texel bits of the linear weights.
    pub(crate) bits: u32,
    /// `2^bits`.
    one: f32,
    /// The border colour, linear.
    border: Vec4,
    /// Whether a wrap mode can address the border (else no index is [`BORDER`]).
    pub(crate) uses_border: bool,
    /// The sampler's part of the AVX2 taps' decision: its wraps and constants, `None`
    /// when it uses the border (then no level takes them).
    #[cfg(all(
        target_arch = "x86_64",
        target_feature = "avx2",
        target_feature = "fma"
    ))]
    fast: Option<avx2::FastSampler>,
}

impl TapParams {
    /// The sampler's part of the AVX2 taps, when it takes them.
    #[cfg(all(
        target_arch = "x86_64",
        target_feature = "avx2",
        target_feature = "fma"
    ))]
    #[inline(always)]
    pub(crate) fn fast(&self) -> Option<&avx2::FastSampler> {
        self.fast.as_ref()
    }

    #[inline(always)]
    pub(crate) fn new(sampler: &Sampler) -> Self {
        let bits = u32::from(sampler.effective_sub_texel_bits());
        let uses_border = sampler.uses_border();
        Self {
            bits,
            one: (1u32 << bits) as f32,
            // Read only when a wrap mode can address the border.
            border: if uses_border {
                Vec4::from(sampler.border.rgba())
            } else {
                Vec4::ZERO
            },
            uses_border,
            #[cfg(all(
                target_arch = "x86_64",
                target_feature = "avx2",
                target_feature = "fma"
            ))]
            fast: (!uses_border)
                .then(|| avx2::FastSampler::new((sampler.wrap_s, sampler.wrap_t), bits))
                .flatten(),
        }
    }
}

/// The colours of a quad's four lanes: `lane[i]` is R, G, B, A of lane `i`. The taps'
/// blends and the filters' sums are element-wise, so the layout does not change a value;
/// lane-major is what the AVX2 taps produce and what the lookups return. Dead lanes hold
/// unspecified finite values until [`Quad4::to_lanes`] zeroes them.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Quad4 {
    pub(crate) lane: [Vec4; 4],
}

impl Quad4 {
    /// From channel-major colours: `ch[k]` holds channel `k` of lanes `0..4` (a
    /// transpose).
    #[inline(always)]
    pub(crate) fn from_channels(ch: [Vec4; 4]) -> Self {
        let t = Mat4::from_cols(ch[0], ch[1], ch[2], ch[3]).transpose();
        Self {
            lane: [t.x_axis, t.y_axis, t.z_axis, t.w_axis],
        }
    }

    /// Per-lane colours, zero for the lanes outside `mask`.
    #[inline(always)]
    pub(crate) fn to_lanes(self, mask: u8) -> [Vec4; 4] {
        for_live_lanes(mask, |i| self.lane[i])
    }

    /// `a + (b - a) w` per element (lerp form: a constant stays exact).
    #[inline(always)]
    pub(crate) fn lerp(a: Self, b: Self, w: f32) -> Self {
        let mut lane = a.lane;
        for (c, b) in lane.iter_mut().zip(b.lane) {
            *c = *c + (b - *c) * w;
        }
        Self { lane }
    }
}

/// The UNORM8 texels `(x[i], y[i])` of the four lanes (all in range), as `u32`s.
#[inline(always)]
fn gather4(texels: &[u8], w: u32, x: [u32; 4], y: [u32; 4]) -> [u32; 4] {
    let at = |i: usize| u32::from_le_bytes(texel_at(texels, w, x[i], y[i]));
    [at(0), at(1), at(2), at(3)]
}

/// Four packed RGBA8 texels as channel-major raw values (`0..=255`).
#[inline(always)]
fn channels4(t: [u32; 4]) -> [Vec4; 4] {
    let v = IVec4::from_array(t.map(|x| x as i32));
    let m = IVec4::splat(0xff);
    let (v8, v16, v24): (IVec4, IVec4, IVec4) = (v >> 8i32, v >> 16i32, v >> 24i32);
    [
        (v & m).as_vec4(),
        (v8 & m).as_vec4(),
        (v16 & m).as_vec4(),
        (v24 & m).as_vec4(),
    ]
}

/// Texel `(x, y)` of `lvl` (level index `li`) as linear RGBA, or the border colour when
/// either index is [`BORDER`]; counted.
#[inline]
fn fetch_linear<C: Counters>(
    lvl: &Level,
    li: u32,
    x: u32,
    y: u32,
    border: Vec4,
    c: &mut C,
) -> Vec4 {
    if x == BORDER || y == BORDER {
        c.border(1);
        border
    } else {
        c.texel(li, x, y);
        lvl.texel_linear(x, y)
    }
}

/// Nearest taps of four lanes at normalized `(s, t)` on level `lvl` (index `li`).
#[inline]
pub(crate) fn nearest4<C: Counters>(
    lvl: &Level,
    li: u32,
    sampler: &Sampler,
    s: Vec4,
    t: Vec4,
    mask: u8,
    c: &mut C,
) -> [Vec4; 4] {
    let p = TapParams::new(sampler);
    nearest4v(&LevelView::of(lvl, li, &p), &p, sampler, (s, t, mask), c)
}

/// [`nearest4`] on a prepared level.
#[inline]
pub(crate) fn nearest4v<C: Counters>(
    v: &LevelView<'_>,
    p: &TapParams,
    sampler: &Sampler,
    lanes: (Vec4, Vec4, u8),
    c: &mut C,
) -> [Vec4; 4] {
    nearest4_quad(v, p, sampler, lanes, c).to_lanes(lanes.2)
}

/// [`nearest4`] on a prepared level (dead lanes unspecified).
#[inline]
pub(crate) fn nearest4_quad<C: Counters>(
    v: &LevelView<'_>,
    p: &TapParams,
    sampler: &Sampler,
    (s, t, mask): (Vec4, Vec4, u8),
    c: &mut C,
) -> Quad4 {
    let (ax, ay, li) = (v.ax(), v.ay(), v.li);
    // `fast` exists only for UNORM8 levels without border.
    #[cfg(all(
        target_arch = "x86_64",
        target_feature = "avx2",
        target_feature = "fma"
    ))]
    if let Some((soa, idx)) = v.fast.as_ref().and_then(|f| f.nearest4(s, t)) {
        count_taps(c, li, mask, &idx, false);
        return soa;
    }
    let x = wrap4(ax, sampler.wrap_s, floor4(s * ax.size_f32()));
    let y = wrap4(ay, sampler.wrap_t, floor4(t * ay.size_f32()));
    match v.unorm() {
        Some(texels) if !p.uses_border => {
            for i in 0..4 {
                if mask >> i & 1 == 1 {
                    c.texel(li, x[i], y[i]);
                }
            }
            // Dead lanes are read too (their wrapped indices are in range), not counted.
            let t = channels4(gather4(texels, ax.size(), x, y));
            Quad4::from_channels(t.map(|t| t / UNORM8_SCALE))
        }
        _ => Quad4 {
            lane: for_live_lanes(mask, |i| fetch_linear(v.lvl, li, x[i], y[i], p.border, c)),
        },
    }
}

/// Bilinear taps of four lanes at normalized `(s, t)` on level `lvl` (index `li`).
#[inline]
pub(crate) fn linear4<C: Counters>(
    lvl: &Level,
    li: u32,
    sampler: &Sampler,
    s: Vec4,
    t: Vec4,
    mask: u8,
    c: &mut C,
) -> [Vec4; 4] {
    let p = TapParams::new(sampler);
    linear4v(&LevelView::of(lvl, li, &p), &p, sampler, (s, t, mask), c)
}

/// [`linear4`] on a prepared level.
#[inline]
pub(crate) fn linear4v<C: Counters>(
    v: &LevelView<'_>,
    p: &TapParams,
    sampler: &Sampler,
    lanes: (Vec4, Vec4, u8),
    c: &mut C,
) -> [Vec4; 4] {
    linear4_quad(v, p, sampler, lanes, c).to_lanes(lanes.2)
}

/// [`linear4`] on a prepared level (dead lanes unspecified).
///
/// UNORM8: the integer weights `(2^bits - alpha) alpha` etc. and the raw bytes give
/// products and partial sums that are integers below `2^24`, exact in `f32` in any
/// order (fused or not), so the one final division rounds the exact weighted sum: the
/// same value as the level-0 kernel's `row0 b0 + row1 b1`.
#[inline(always)]
pub(crate) fn linear4_quad<C: Counters>(
    v: &LevelView<'_>,
    p: &TapParams,
    sampler: &Sampler,
    (s, t, mask): (Vec4, Vec4, u8),
    c: &mut C,
) -> Quad4 {
    #[cfg(all(
        target_arch = "x86_64",
        target_feature = "avx2",
        target_feature = "fma"
    ))]
    if let Some((soa, idx)) = v
        .fast
        .as_ref()
        .zip(p.fast.as_ref())
        .and_then(|(f, k)| f.linear4(k, s, t))
    {
        count_taps(c, v.li, mask, &idx, true);
        return soa;
    }
    linear4_outlined(v, p, sampler, (s, t, mask), c)
}

/// [`linear4_portable`] as a call: the paths the AVX2 taps do not take (other formats,
/// border wraps, coordinates out of their range) stay out of the loops that inline the
/// AVX2 taps (the anisotropic probe loops, when they took these taps, were 28 KB of code
/// each with it inlined).
#[inline(never)]
fn linear4_outlined<C: Counters>(
    v: &LevelView<'_>,
    p: &TapParams,
    sampler: &Sampler,
    lanes: (Vec4, Vec4, u8),
    c: &mut C,
) -> Quad4 {
    linear4_portable(v, p, sampler, lanes, c)
}

/// The bilinear taps of two levels at the same lanes (the two levels of a trilinear
/// probe), counted as two taps, `lo` then `hi`, exactly as two [`linear4_quad`] calls
/// count them; with one addressing pass for both where both take the AVX2 taps.
#[inline(always)]
pub(crate) fn linear4x2_quad<C: Counters>(
    lo: &LevelView<'_>,
    hi: &LevelView<'_>,
    p: &TapParams,
    sampler: &Sampler,
    lanes: (Vec4, Vec4, u8),
    c: &mut C,
) -> [Quad4; 2] {
    #[cfg(all(
        target_arch = "x86_64",
        target_feature = "avx2",
        target_feature = "fma"
    ))]
    if let (Some(fl), Some(fh), Some(k)) = (lo.fast.as_ref(), hi.fast.as_ref(), p.fast.as_ref()) {
        if let Some((q, idx)) = avx2::linear4x2(fl, fh, k, lanes.0, lanes.1) {
            count_trilinear_taps(c, (lo, hi), lanes.2, &idx);
            return q;
        }
    }
    linear4x2_outlined(lo, hi, p, sampler, lanes, c)
}

/// [`linear4x2_quad`] of two quads, each on its own two levels (`levels[q]`), quad
/// `0` first: the same values and counts as two calls; on the AVX2 taps the two quads'
/// work runs in one straight sequence so that their dependency chains overlap.
#[inline(always)]
pub(crate) fn linear4x2_quad_pair<C: Counters>(
    levels: [(&LevelView<'_>, &LevelView<'_>); 2],
    p: &TapParams,
    sampler: &Sampler,
    lanes: [(Vec4, Vec4, u8); 2],
    c: &mut C,
) -> [[Quad4; 2]; 2] {
    #[cfg(all(
        target_arch = "x86_64",
        target_feature = "avx2",
        target_feature = "fma"
    ))]
    if let (Some(al), Some(ah), Some(bl), Some(bh), Some(k)) = (
        levels[0].0.fast.as_ref(),
        levels[0].1.fast.as_ref(),
        levels[1].0.fast.as_ref(),
        levels[1].1.fast.as_ref(),
        p.fast.as_ref(),
    ) {
        if let Some((q, idx)) = avx2::linear4x2_pair(
            [(al, ah), (bl, bh)],
            k,
            [lanes[0].0, lanes[1].0],
            [lanes[0].1, lanes[1].1],
        ) {
            for ((&lvl, idx), l) in levels.iter().zip(&idx).zip(&lanes) {
                count_trilinear_taps(c, lvl, l.2, idx);
            }
            return q;
        }
    }
    let first = linear4x2_quad(levels[0].0, levels[0].1, p, sampler, lanes[0], c);
    [
        first,
        linear4x2_quad(levels[1].0, levels[1].1, p, sampler, lanes[1], c),
    ]
}

/// The two taps of [`linear4x2_quad`] one level at a time (where the shared AVX2
/// addressing does not apply), as a call: see [`linear4_outlined`].
#[inline(never)]
fn linear4x2_outlined<C: Counters>(
    lo: &LevelView<'_>,
    hi: &LevelView<'_>,
    p: &TapParams,
    sampler: &Sampler,
    lanes: (Vec4, Vec4, u8),
    c: &mut C,
) -> [Quad4; 2] {
    let live = u64::from(lanes.2.count_ones());
    c.taps(live);
    let a = linear4_quad(lo, p, sampler, lanes, c);
    c.taps(live);
    let b = linear4_quad(hi, p, sampler, lanes, c);
    [a, b]
}

/// Counts a trilinear probe's two level taps of the AVX2 path (`idx`: per level), in
/// the order the portable path counts them: per level one tap per live lane, then its
/// texels.
#[cfg(all(
    target_arch = "x86_64",
    target_feature = "avx2",
    target_feature = "fma"
))]
#[inline(always)]
fn count_trilinear_taps<C: Counters>(
    c: &mut C,
    (lo, hi): (&LevelView<'_>, &LevelView<'_>),
    mask: u8,
    idx: &[avx2::TapIndices; 2],
) {
    let live = u64::from(mask.count_ones());
    c.taps(live);
    count_taps(c, lo.li, mask, &idx[0], true);
    c.taps(live);
    count_taps(c, hi.li, mask, &idx[1], true);
}

/// Counts the texels of a tap per live lane, in the order of the per-lane reference
/// blend (`(x0, y0), (x1, y0), (x0, y1), (x1, y1)`; nearest: one texel).
#[cfg(all(
    target_arch = "x86_64",
    target_feature = "avx2",
    target_feature = "fma"
))]
#[inline(always)]
fn count_taps<C: Counters>(c: &mut C, li: u32, mask: u8, idx: &avx2::TapIndices, bilinear: bool) {
    let (x, y) = idx.lanes();
    let order: &[(usize, usize)] = if bilinear {
        &[(0, 0), (1, 0), (0, 1), (1, 1)]
    } else {
        &[(0, 0)]
    };
    for i in 0..4 {
        if mask >> i & 1 == 1 {
            for &(xs, ys) in order {
                c.texel(li, x[xs][i], y[ys][i]);
            }
        }
    }
}

/// [`linear4_quad`] without the AVX2 gathers: the reference the AVX2 path is tested
/// against, and the path for every case it does not cover.
#[inline(always)]
pub(crate) fn linear4_portable<C: Counters>(
    v: &LevelView<'_>,
    p: &TapParams,
    sampler: &Sampler,
    (s, t, mask): (Vec4, Vec4, u8),
    c: &mut C,
) -> Quad4 {
    let (ax, ay, li) = (v.ax(), v.ay(), v.li);
    let (x0, x1, a) = taps4(ax, sampler.wrap_s, s, p.bits);
    let (y0, y1, b) = taps4(ay, sampler.wrap_t, t, p.bits);
    let one = p.one;
    let scale = UNORM8_SCALE * one * one;
    if let (Some(texels), false) = (v.unorm(), p.uses_border) {
        // Counted in the order of the per-lane reference blend.
        for i in 0..4 {
            if mask >> i & 1 == 1 {
                c.texel(li, x0[i], y0[i]);
                c.texel(li, x1[i], y0[i]);
                c.texel(li, x0[i], y1[i]);
                c.texel(li, x1[i], y1[i]);
            }
        }
        // Dead lanes are read too (their wrapped indices are in range), not counted.
        let w = ax.size();
        let t00 = channels4(gather4(texels, w, x0, y0));
        let t10 = channels4(gather4(texels, w, x1, y0));
        let t01 = channels4(gather4(texels, w, x0, y1));
        let t11 = channels4(gather4(texels, w, x1, y1));
        let (a1, b1) = (Vec4::from(a), Vec4::from(b));
        let (a0, b0) = (one - a1, one - b1);
        let (w00, w10, w01, w11) = (a0 * b0, a1 * b0, a0 * b1, a1 * b1);
        let mut ch = [Vec4::ZERO; 4];
        for (k, o) in ch.iter_mut().enumerate() {
            // Exact integers: t00 a0 b0 + t10 a1 b0 + t01 a0 b1 + t11 a1 b1.
            let sum = t11[k].mul_add(w11, t01[k].mul_add(w01, t10[k].mul_add(w10, t00[k] * w00)));
            *o = sum / scale;
        }
        return Quad4::from_channels(ch);
    }
    let lane = match v.unorm() {
        Some(texels) => {
            let w = ax.size();
            let raw_border = p.border * UNORM8_SCALE;
            let mut fetch = |x: u32, y: u32| {
                if x == BORDER || y == BORDER {
                    c.border(1);
                    raw_border
                } else {
                    c.texel(li, x, y);
                    LevelView::raw(texels, w, x, y)
                }
            };
            for_live_lanes(mask, |i| {
                let (a1, b1) = (a[i], b[i]);
                let (a0, b0) = (one - a1, one - b1);
                let row0 = fetch(x0[i], y0[i]) * a0 + fetch(x1[i], y0[i]) * a1;
                let row1 = fetch(x0[i], y1[i]) * a0 + fetch(x1[i], y1[i]) * a1;
                (row0 * b0 + row1 * b1) / scale
            })
        }
        None => {
            let (lvl, border) = (v.lvl, p.border);
            let inv = 1.0 / one;
            for_live_lanes(mask, |i| {
                let (fa, fb) = (a[i] * inv, b[i] * inv);
                let t00 = fetch_linear(lvl, li, x0[i], y0[i], border, c);
                let t10 = fetch_linear(lvl, li, x1[i], y0[i], border, c);
                let t01 = fetch_linear(lvl, li, x0[i], y1[i], border, c);
                let t11 = fetch_linear(lvl, li, x1[i], y1[i], border, c);
                let row0 = t00 + (t10 - t00) * fa;
                let row1 = t01 + (t11 - t01) * fa;
                row0 + (row1 - row0) * fb
            })
        }
    };
    Quad4 { lane }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::counters::{FetchCounters, Log};
    use crate::filter::{BilinearKernel, Kernel, NearestKernel};
    use crate::sampler::Wrap;
    use crate::test_rng::xorshift32;

    fn tex() -> Texture {
        Texture::from_fn(8, 4, |x, y| {
            [(x * 30) as u8, (y * 60) as u8, (x ^ y) as u8 * 9, 255]
        })
        .unwrap()
    }

    /// Four lanes' random `(s, t)` within `±scale / 2` for a scale of 2, 40, 3e4 or 3e6
    /// (in and far outside the AVX2 taps' exact range), and a random lane mask.
    fn random_lanes(next: &mut impl FnMut() -> u32) -> (Vec4, Vec4, u8) {
        let scale = [2.0f32, 40.0, 3e4, 3e6][(next() % 4) as usize];
        let mut coord = || {
            Vec4::from_array(core::array::from_fn(|_| {
                (next() as f32 / u32::MAX as f32 - 0.5) * scale
            }))
        };
        let (s, t) = (coord(), coord());
        (s, t, (next() % 16) as u8)
    }

    #[test]
    fn unorm_taps_match_the_level0_kernels_bit_for_bit() {
        let tex = tex();
        let s = Vec4::new(0.01, 0.33, 0.77, -1.3);
        let t = Vec4::new(0.9, 0.12, 0.5, 2.7);
        for wrap in [Wrap::Repeat, Wrap::ClampToEdge] {
            let smp = Sampler::bilinear(wrap);
            let mut c = FetchCounters::default();
            let a = linear4(tex.base(), 0, &smp, s, t, 0b1111, &mut c);
            let b = BilinearKernel::sample4(
                &tex,
                &smp,
                s.into(),
                t.into(),
                0b1111,
                &mut crate::NoCounters,
            );
            assert_eq!(a, b);
            assert_eq!(c.texel_fetches, 16);
            let smp = Sampler::nearest(wrap);
            let a = nearest4(tex.base(), 0, &smp, s, t, 0b1011, &mut c);
            let b = NearestKernel::sample4(
                &tex,
                &smp,
                s.into(),
                t.into(),
                0b1011,
                &mut crate::NoCounters,
            );
            assert_eq!(a, b);
            assert_eq!(c.texel_fetches, 19);
        }
    }

    /// The AVX2 taps (where the build has them) against the portable path and the
    /// scalar level-0 kernels: bit-identical colours and the same counted texels, over
    /// random coordinates (in and far outside the fast path's exact range), sizes
    /// (power of two or not), wraps and sub-texel bits.
    #[test]
    fn vector_taps_equal_the_portable_path_bit_for_bit() {
        let mut next = xorshift32(0x9e37_79b9);
        let sizes = [(16, 8), (7, 5), (1, 1), (64, 1), (3, 32)];
        for_each_case(&sizes, Sampler::bilinear, |tex, smp, p| {
            let view = LevelView::of(tex.base(), 0, p);
            let (wrap, bits) = (smp.wrap_s, smp.sub_texel_bits);
            for _ in 0..2000 {
                let (s, t, mask) = random_lanes(&mut next);
                let (mut c1, mut c2) = (FetchCounters::default(), FetchCounters::default());
                let fast = linear4_quad(&view, p, smp, (s, t, mask), &mut c1);
                let port = linear4_portable(&view, p, smp, (s, t, mask), &mut c2);
                assert_eq!(fast.to_lanes(mask), port.to_lanes(mask), "{s} {t} {wrap:?}");
                assert_eq!(c1, c2);
                let near = nearest4_quad(&view, p, smp, (s, t, mask), &mut c1);
                for i in 0..4 {
                    if mask >> i & 1 == 1 && wrap != Wrap::MirroredRepeat {
                        let want = NearestKernel::sample(tex, wrap, wrap, bits, s[i], t[i]);
                        assert_eq!(near.to_lanes(mask)[i], want, "{} {}", s[i], t[i]);
                    }
                }
                assert_eq!(
                    c1.texel_fetches,
                    c2.texel_fetches + u64::from(mask.count_ones())
                );
            }
        });
    }

    /// The AVX2 taps against the portable path where the fixed-point coordinate
    /// `floor(u · size · 2^(bits+1))` lies just below `±2^k` for `k` in 23..=26, where
    /// subtracting `2^bits` steps into the next binade (the portable `f32` difference
    /// is exact only up to `2^24`; the fast path's range ends there).
    #[test]
    fn taps_at_binade_edges_equal_the_portable_path() {
        let sizes = [(16, 8), (7, 5), (2, 8)];
        let mut compared = 0;
        for_each_case(&sizes, Sampler::bilinear, |tex, smp, p| {
            let view = LevelView::of(tex.base(), 0, p);
            let unit = (2u32 << smp.effective_sub_texel_bits()) as f32;
            for k in 23..=26 {
                for j in 0..700 {
                    for sign in [-1.0f32, 1.0] {
                        let x = sign * ((1u64 << k) as f32 - j as f32);
                        let s = Vec4::splat(x / (tex.width() as f32 * unit));
                        let t = Vec4::splat(x / (tex.height() as f32 * unit));
                        let mask = 0b1111;
                        let (mut c1, mut c2) = (FetchCounters::default(), FetchCounters::default());
                        let fast = linear4_quad(&view, p, smp, (s, t, mask), &mut c1);
                        let port = linear4_portable(&view, p, smp, (s, t, mask), &mut c2);
                        assert_eq!(fast.lane, port.lane, "{s} {t} {smp:?}");
                        assert_eq!(c1, c2);
                        compared += 1;
                    }
                }
            }
        });
        assert!(compared > 100_000, "{compared}");
    }

    /// Runs `f(texture, sampler, its tap constants)` over pattern textures of `sizes`,
    /// the wraps `Repeat`, `ClampToEdge`, `MirroredRepeat` and sub-texel bits 0, 3, 8
    /// of the sampler `base(wrap)`.
    fn for_each_case(
        sizes: &[(u32, u32)],
        base: fn(Wrap) -> Sampler,
        mut f: impl FnMut(&Texture, &Sampler, &TapParams),
    ) {
        for &(w, h) in sizes {
            let tex = Texture::test_pattern(w, h);
            for wrap in [Wrap::Repeat, Wrap::ClampToEdge, Wrap::MirroredRepeat] {
                for bits in [0u8, 3, 8] {
                    let smp = Sampler {
                        sub_texel_bits: bits,
                        ..base(wrap)
                    };
                    f(&tex, &smp, &TapParams::new(&smp));
                }
            }
        }
    }

    /// The fused two-level taps against two single-level taps: bit-identical colours and
    /// the same counter calls in the same order, over random coordinates (in and far
    /// outside the fast path's range), level pairs of power-of-two and other sizes, wraps
    /// and sub-texel bits.
    #[test]
    fn two_level_taps_equal_two_single_level_taps() {
        let mut next = xorshift32(0x2545_f491);
        let sizes = [(16, 8), (7, 5), (64, 2), (3, 32), (2, 2)];
        for_each_case(&sizes, Sampler::trilinear, |tex, smp, p| {
            let wrap = smp.wrap_s;
            let (lo, hi) = (LevelView::new(tex, 0, p), LevelView::new(tex, 1, p));
            for _ in 0..1000 {
                let (s, t, mask) = random_lanes(&mut next);
                let (mut c1, mut c2) = (Log::default(), Log::default());
                let fused = linear4x2_quad(&lo, &hi, p, smp, (s, t, mask), &mut c1);
                c2.taps(u64::from(mask.count_ones()));
                let a = linear4_quad(&lo, p, smp, (s, t, mask), &mut c2);
                c2.taps(u64::from(mask.count_ones()));
                let b = linear4_quad(&hi, p, smp, (s, t, mask), &mut c2);
                assert_eq!(
                    fused[0].to_lanes(mask),
                    a.to_lanes(mask),
                    "{s} {t} {wrap:?}"
                );
                assert_eq!(
                    fused[1].to_lanes(mask),
                    b.to_lanes(mask),
                    "{s} {t} {wrap:?}"
                );
                assert_eq!(c1, c2);
            }
        });
    }

    #[test]
    fn border_texels_read_the_border_colour_and_are_not_fetches() {
        let tex = Texture::from_fn(4, 4, |_, _| [200, 100, 50, 255]).unwrap();
        let smp = Sampler {
            border: crate::sampler::BorderColor::OpaqueWhite,
            ..Sampler::bilinear(Wrap::ClampToBorder)
        };
        let mut c = FetchCounters::default();
        // s = 0: halfway between the border (texel -1) and texel 0.
        let r = linear4(
            tex.base(),
            0,
            &smp,
            Vec4::splat(0.0),
            Vec4::splat(0.625),
            0b0001,
            &mut c,
        );
        let want = (Vec4::new(200.0, 100.0, 50.0, 255.0) + Vec4::splat(255.0)) / 510.0;
        assert!((r[0] - want).abs().max_element() < 1e-6, "{:?}", r[0]);
        assert_eq!((c.texel_fetches, c.border_texels), (2, 2));
        // Nearest far outside: the border.
        let smp = Sampler {
            border: crate::sampler::BorderColor::OpaqueBlack,
            ..Sampler::nearest(Wrap::ClampToBorder)
        };
        let r = nearest4(
            tex.base(),
            0,
            &smp,
            Vec4::splat(-3.0),
            Vec4::splat(0.5),
            0b0001,
            &mut c,
        );
        assert_eq!(r[0], Vec4::new(0.0, 0.0, 0.0, 1.0));
    }

    #[test]
    fn srgb_and_float_levels_decode_and_keep_constants() {
        let bytes = vec![128u8; 4 * 4 * 4];
        let srgb = Texture::from_rgba8_as(4, 4, bytes, Format::Rgba8Srgb).unwrap();
        let lin = crate::format::srgb_decode_table()[128];
        let smp = Sampler::bilinear(Wrap::Repeat);
        let s = Vec4::new(0.1, 0.37, 0.5, 0.93);
        let r = linear4(srgb.base(), 0, &smp, s, s, 0b1111, &mut crate::NoCounters);
        for v in r {
            assert_eq!(v.truncate(), glam::Vec3::splat(lin));
            assert_eq!(v.w, 128.0 / 255.0);
        }
        let f = Texture::from_rgba32f(3, 5, vec![0.3; 3 * 5 * 4]).unwrap();
        let r = linear4(f.base(), 0, &smp, s, s, 0b1111, &mut crate::NoCounters);
        assert_eq!(r, [Vec4::splat(0.3); 4]);
    }
}
