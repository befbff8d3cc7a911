//! The AVX2 form of the EWA chord loop of [`ewa`](super::ewa) for RGBA8 UNORM levels
//! with `Repeat` on both axes, both a power of two: the four pixels of a quad side by
//! side, two chords of each per batch, one texel of each chord per step.
//!
//! Eight texels of one chord per step would leave most lanes idle: the chords of the
//! ellipses a scene produces are short (on `tu_time`'s plane 6.8 texels on average,
//! most of them 3 to 8), and per-chord work (its ends, a square root, the run split
//! at the wrap) would stay scalar. Across chords instead, lane `2p + e` takes pixel
//! `p`'s lines `y0 + e, y0 + e + 2, ...` across the scan axis. The pixels share the
//! quad's conic, so the chords of one batch, at the same offsets from their centres,
//! are about equally long, and a batch costs as many steps as its longest chord:
//! measured on `tu_time`'s plane, this takes 25 % less time than eight consecutive
//! chords of one pixel per batch, pixel after pixel (whose last batch ran mostly
//! empty, and whose setup and reductions were per pixel).
//! - The chord ends, the texel count and the forward differences of `q` are the
//!   portable `for_each_span`'s `f32` operations in the same order (no FMA
//!   contraction), lane by lane: the same texels and the same weights.
//! - The level is read with its scan axis contiguous: row-major to scan rows, its
//!   column-major copy ([`Level::columns`](crate::level::Level::columns), made once)
//!   to scan columns, as most footprints of a receding plane need (95.5 % of the
//!   `plane` scene's pixel-levels); a level too large for a copy is read a row apart
//!   down its columns, by gathers only.
//! - Steps go in blocks of up to eight. Where every live lane's next eight texels lie
//!   before the end of its line (and the block has at least four steps), each lane's
//!   eight are read with one 32-byte load and the 8 x 8 block transposed into one
//!   vector per step; else each step reads each lane's texel `pos + i` (wrapped by a
//!   mask: power-of-two axes) with one masked gather (lanes whose chord has ended are
//!   not read). The texels of a step are the same either way. Measured against
//!   gathers only (`texrast bench`, 2 threads, EWA 16): `plane` 103.9 → 99.7 ms,
//!   `sphere` 47.4 → 44.1 ms; the weight gather below is then the loop's largest
//!   cost.
//! - Per step, each lane's weight is gathered from the padded table at `round(q) mod
//!   PADDED` (the index masked to the table, so every gather is in bounds whatever
//!   `q` is) and zeroed on the ended lanes, `q` and `dq` stepped as in the portable
//!   loop.
//! - `sum W (texel - r)` and `sum W` accumulate in vectors for the whole quad (texels
//!   split into one vector per channel, no shuffles; `r` per lane, its pixel's), and
//!   each pixel's two lanes are added once at the end.
//!
//! The sums are the portable loop's in another order, so results differ by `f32`
//! summation rounding only (the tests in `ewa.rs` bound it); a footprint of equal
//! texels still sums exact zeros and comes back exactly. The counters are fed by the
//! caller, from the portable chord enumeration.
//!
//! Compiled when the build enables AVX2 and FMA (`.cargo/config.toml` targets
//! x86-64-v3); other builds use the portable loop only.
#![allow(unsafe_code)]

use core::arch::x86_64::*;

use glam::Vec4;

use super::{Chords, MAGIC, PADDED, PAD_OFFSET};
use crate::address::Axis;

/// The running sums of one lane per vector lane: `sum W (texel - r)` per channel
/// (`r, g, b, a`) and `sum W`.
#[derive(Clone, Copy)]
struct Acc8 {
    acc: [__m256; 4],
    w: __m256,
    /// The reference texel `r`, one channel per vector.
    r: [__m256; 4],
}

/// An RGBA8 UNORM level with `Repeat` on both axes, both a power of two, prepared for
/// [`Level8::quad`]: texel `(p, l)` (position `p` along the scan axis, line `l` across
/// it) at byte `(p << stride_shift) + (l << line_shift)`. The scan axis is contiguous
/// (`stride_shift` 2) for rows, and for columns read from the level's column-major
/// copy; columns of a level too large for the copy are read a row apart.
#[derive(Clone, Copy)]
pub(super) struct Level8<'a> {
    bytes: &'a [u8],
    stride_shift: u32,
    line_shift: u32,
    along_mask: i32,
    across_mask: i32,
}

impl<'a> Level8<'a> {
    /// The level of `bytes` scanned along `along` (texels `stride` bytes apart) with
    /// lines `line_stride` bytes apart across `across`; `None` unless both axes and
    /// both strides are powers of two and every texel lies in `bytes` with byte
    /// offsets below `2^31`.
    pub(super) fn new(
        bytes: &'a [u8],
        (stride, line_stride): (usize, usize),
        along: Axis,
        across: Axis,
    ) -> Option<Self> {
        let (na, nc) = (along.size() as usize, across.size() as usize);
        let last = (na - 1) * stride + (nc - 1) * line_stride + 4;
        (along.is_pot()
            && across.is_pot()
            && stride.is_power_of_two()
            && line_stride.is_power_of_two()
            && last <= bytes.len()
            && bytes.len() <= i32::MAX as usize)
            .then_some(Self {
                bytes,
                stride_shift: stride.trailing_zeros(),
                line_shift: line_stride.trailing_zeros(),
                along_mask: na as i32 - 1,
                across_mask: nc as i32 - 1,
            })
    }

    /// The chord loop of the four pixels of a quad, eight chords at a time: lane
    /// `2p + e` takes pixel `p`'s lines `y0 + e, y0 + e + 2, ...` (its texels in
    /// `px[p]`), one texel of each chord per iteration. The chord ends and the forward
    /// differences of `q` are `for_each_span`'s, with the same `f32` operations in the
    /// same order per lane (so the same texels and weights). `form` is the conic times
    /// `BIN_SCALE`. Returns per pixel `(sum W (texel - r), sum W, texels)`; a dead
    /// pixel (no lines) gets zeros.
    ///
    /// The pixels share the conic, so lines at the same offset from their centres
    /// hold chords of about the same length: side by side in one batch, a quad needs
    /// fewer steps than its pixels one after another (whose last batch of eight lines
    /// ran mostly empty), and its per-pixel setup and reductions are done once.
    #[inline(always)]
    pub(super) fn quad(
        &self,
        table: &[f32; PADDED],
        form: (f32, f32, f32),
        ch: &Chords,
        px: &[Pixel; 4],
    ) -> [(Vec4, f32, u32); 4] {
        // Per call, not per step: a contiguous scan axis takes blocks and a constant
        // shift (a shift by a register count measured 2-5 % slower on `plane`).
        if self.stride_shift == 2 {
            self.quad_with::<true>(table, form, ch, px)
        } else {
            self.quad_with::<false>(table, form, ch, px)
        }
    }

    /// [`Level8::quad`]; `CONTIGUOUS`: `stride_shift` is 2.
    #[inline(always)]
    fn quad_with<const CONTIGUOUS: bool>(
        &self,
        table: &[f32; PADDED],
        (a, b, c): (f32, f32, f32),
        ch: &Chords,
        px: &[Pixel; 4],
    ) -> [(Vec4, f32, u32); 4] {
        // Lines per lane: `ceil(lines / 2)` batches for the pixel with the most.
        let batches = px
            .iter()
            .map(|p| (p.ys.1.saturating_sub(p.ys.0).saturating_add(2)).max(0) / 2)
            .max()
            .unwrap_or(0);
        // SAFETY: the build enables AVX2 and FMA (this module's `cfg`). Memory (the
        // table's gathers are argued at `Walk::step`): the texel gathers' byte offsets are `(p << stride_shift) + (l <<
        // line_shift)` with `p`, `l` masked to the axes' sizes, at most the last
        // texel's offset, which `Level8::new` checked lies in `bytes` with its 4 bytes
        // (below `2^31`, so the `i32` offsets are exact). Blocks are used only on a
        // contiguous scan axis (`stride_shift` 2) of at least eight texels (`blocks`):
        // a block's 32-byte load starts at such an offset with `p + 8 <= size`, so it
        // ends at the end of texel `size - 1` of line `l` at the latest, inside `bytes`
        // too; a dead lane's load starts at offset 0, and `bytes` holds at least the
        // eight texels of a line then. The stores write local arrays.
        unsafe {
            let spread_ps = |f: fn(&Pixel) -> f32| {
                let v = [f(&px[0]), f(&px[1]), f(&px[2]), f(&px[3])];
                _mm256_setr_ps(v[0], v[0], v[1], v[1], v[2], v[2], v[3], v[3])
            };
            let spread_i = |f: fn(&Pixel) -> i32| {
                let v = [f(&px[0]), f(&px[1]), f(&px[2]), f(&px[3])];
                _mm256_setr_epi32(v[0], v[0], v[1], v[1], v[2], v[2], v[3], v[3])
            };
            let mut acc = Acc8 {
                acc: [_mm256_setzero_ps(); 4],
                w: _mm256_setzero_ps(),
                r: [
                    spread_ps(|p| p.r.x),
                    spread_ps(|p| p.r.y),
                    spread_ps(|p| p.r.z),
                    spread_ps(|p| p.r.w),
                ],
            };
            let zero = _mm256_setzero_ps();
            let along_mask = _mm256_set1_epi32(self.along_mask);
            let across_mask = _mm256_set1_epi32(self.across_mask);
            // Blocks of eight steps load each lane's eight texels at once where its
            // line holds them (below); a line of fewer than eight never does.
            let blocks = CONTIGUOUS && self.along_mask >= 7;
            let stride_shift = _mm_cvtsi32_si128(self.stride_shift as i32);
            let offset = |line_off: __m256i, p: __m256i| {
                _mm256_add_epi32(
                    line_off,
                    if CONTIGUOUS {
                        _mm256_slli_epi32::<2>(p)
                    } else {
                        _mm256_sll_epi32(p, stride_shift)
                    },
                )
            };
            let size_v = _mm256_set1_epi32(self.along_mask + 1);
            let seven = _mm256_set1_epi32(7);
            let line_shift = _mm_cvtsi32_si128(self.line_shift as i32);
            let one_i = _mm256_set1_epi32(1);
            let (va, vb, vc) = (_mm256_set1_ps(a), _mm256_set1_ps(b), _mm256_set1_ps(c));
            let ddq = _mm256_set1_ps(2.0 * a);
            let (vfx, vfy) = (spread_ps(|p| p.frac.0), spread_ps(|p| p.frac.1));
            let (vbx0, vbx1) = (spread_ps(|p| p.bx.0), spread_ps(|p| p.bx.1));
            let (base_along, base_across) =
                (spread_i(|p| p.base.0 as i32), spread_i(|p| p.base.1 as i32));
            let first = _mm256_add_epi32(
                spread_i(|p| p.ys.0),
                _mm256_setr_epi32(0, 1, 0, 1, 0, 1, 0, 1),
            );
            // `j <= y1` as `y1 + 1 > j` (the lines are within `MAX_RADIUS + 1` of 0).
            let end = _mm256_add_epi32(spread_i(|p| p.ys.1), one_i);
            let (hw0, hw1, slope) = (
                _mm256_set1_ps(ch.hw0),
                _mm256_set1_ps(ch.hw1),
                _mm256_set1_ps(ch.slope),
            );
            let pad = _mm256_set1_ps(PAD_OFFSET);
            let one = _mm256_set1_ps(1.0);
            let two = _mm256_set1_ps(2.0);
            let mut total_n = _mm256_setzero_si256();
            for bi in 0..batches {
                let j = _mm256_add_epi32(first, _mm256_set1_epi32(2 * bi));
                let live_chord = _mm256_cmpgt_epi32(end, j);
                let h = _mm256_sub_ps(_mm256_cvtepi32_ps(j), vfy);
                let t = _mm256_sub_ps(hw0, _mm256_mul_ps(_mm256_mul_ps(hw1, h), h));
                // `max` returns its second operand on NaN, as the portable `t > 0`.
                let hw = _mm256_sqrt_ps(_mm256_max_ps(t, zero));
                let xc = _mm256_add_ps(vfx, _mm256_mul_ps(slope, h));
                let c0 = _mm256_ceil_ps(_mm256_sub_ps(xc, hw));
                let c1 = _mm256_floor_ps(_mm256_add_ps(xc, hw));
                // A NaN chord end loses to the box bound (the second operand).
                let x0 = _mm256_max_ps(c0, vbx0);
                let x1 = _mm256_min_ps(c1, vbx1);
                let (p0, p1) = (_mm256_cvttps_epi32(x0), _mm256_cvttps_epi32(x1));
                let n = _mm256_and_si256(
                    _mm256_max_epi32(
                        _mm256_add_epi32(_mm256_sub_epi32(p1, p0), one_i),
                        _mm256_setzero_si256(),
                    ),
                    live_chord,
                );
                total_n = _mm256_add_epi32(total_n, n);
                let d0 = _mm256_sub_ps(x0, vfx);
                let bh = _mm256_mul_ps(vb, h);
                let q = _mm256_add_ps(
                    _mm256_add_ps(
                        _mm256_mul_ps(_mm256_add_ps(_mm256_mul_ps(va, d0), bh), d0),
                        _mm256_mul_ps(_mm256_mul_ps(vc, h), h),
                    ),
                    pad,
                );
                let dq = _mm256_add_ps(
                    _mm256_mul_ps(va, _mm256_add_ps(_mm256_mul_ps(two, d0), one)),
                    bh,
                );
                let mut pos = _mm256_add_epi32(p0, base_along);
                let line = _mm256_and_si256(_mm256_add_epi32(j, base_across), across_mask);
                let line_off = _mm256_sll_epi32(line, line_shift);
                let mut ns = [0i32; 8];
                _mm256_storeu_si256(ns.as_mut_ptr().cast(), n);
                let steps = ns.iter().copied().max().unwrap_or(0);
                let mut walk = Walk { q, dq, left: n };
                let mut done = 0;
                while done < steps {
                    let k = (steps - done).min(8);
                    done += k;
                    let live = walk.live();
                    let p = _mm256_and_si256(pos, along_mask);
                    let off = offset(line_off, p);
                    // Every live lane's texels `p .. p + 8` inside its line (`p + 7 <
                    // size`): one 32-byte load per lane, transposed to one vector per
                    // step (lane `l` of vector `i`: lane `l`'s texel `p + i`). Dead lanes
                    // read the level's first eight texels, weighted zero.
                    let fits = _mm256_or_si256(
                        _mm256_cmpgt_epi32(size_v, _mm256_add_epi32(p, seven)),
                        _mm256_andnot_si256(live, _mm256_set1_epi32(-1)),
                    );
                    if blocks && k >= 4 && _mm256_movemask_epi8(fits) == -1 {
                        let mut offs = [0i32; 8];
                        _mm256_storeu_si256(offs.as_mut_ptr().cast(), _mm256_and_si256(off, live));
                        let texels = transpose8(offs.map(|o| {
                            _mm256_loadu_si256(self.bytes.as_ptr().add(o as usize).cast())
                        }));
                        for t in &texels[..k as usize] {
                            walk.step(&mut acc, table, *t, ddq);
                        }
                        pos = _mm256_add_epi32(pos, _mm256_set1_epi32(k));
                        continue;
                    }
                    for _ in 0..k {
                        let p = _mm256_and_si256(pos, along_mask);
                        let texels = _mm256_mask_i32gather_epi32::<1>(
                            _mm256_setzero_si256(),
                            self.bytes.as_ptr().cast(),
                            offset(line_off, p),
                            walk.live(),
                        );
                        walk.step(&mut acc, table, texels, ddq);
                        pos = _mm256_add_epi32(pos, one_i);
                    }
                }
            }
            let lanes = |v: __m256| {
                let mut x = [0.0f32; 8];
                _mm256_storeu_ps(x.as_mut_ptr(), v);
                x
            };
            let [r, g, b, a] = acc.acc.map(lanes);
            let w = lanes(acc.w);
            let mut ns = [0u32; 8];
            _mm256_storeu_si256(ns.as_mut_ptr().cast(), total_n);
            core::array::from_fn(|p| {
                let (l0, l1) = (2 * p, 2 * p + 1);
                (
                    Vec4::new(r[l0] + r[l1], g[l0] + g[l1], b[l0] + b[l1], a[l0] + a[l1]),
                    w[l0] + w[l1],
                    ns[l0] + ns[l1],
                )
            })
        }
    }
}

/// One pixel of [`Level8::quad`], relative to its base texel (the floor of its
/// centre, wrapped): the centre's fraction `(fx, fy)` in `[0, 1)` (along, across the
/// scan axis), the bounding box's bounds `(bx0, bx1)` along the scan axis, its lines
/// `y0 ..= y1` across it (none for a dead pixel), the base texel and the reference
/// texel `r` (raw values).
#[derive(Clone, Copy, Debug)]
pub(super) struct Pixel {
    pub(super) frac: (f32, f32),
    pub(super) bx: (f32, f32),
    pub(super) ys: (i32, i32),
    pub(super) base: (u32, u32),
    pub(super) r: Vec4,
}

impl Pixel {
    /// A pixel without lines (masked off, or a non-finite centre).
    pub(super) const DEAD: Self = Self {
        frac: (0.0, 0.0),
        bx: (0.0, 0.0),
        ys: (0, -1),
        base: (0, 0),
        r: Vec4::ZERO,
    };
}

/// Eight lanes' walk along their chords: `q` and `dq` of each lane's next texel (the
/// portable loop's forward differences) and the texels its chord has left.
#[derive(Clone, Copy)]
struct Walk {
    q: __m256,
    dq: __m256,
    left: __m256i,
}

impl Walk {
    /// The lanes whose chord has a texel left.
    #[inline(always)]
    fn live(&self) -> __m256i {
        // SAFETY: the build enables AVX2 and FMA (this module's `cfg`); no memory is
        // touched.
        unsafe { _mm256_cmpgt_epi32(self.left, _mm256_setzero_si256()) }
    }

    /// One step: `texels` (lane `l`: its chord's next texel) weighted from `table` at
    /// `round(q) mod PADDED`, zero on the lanes whose chord has ended, added to `acc`;
    /// then `q += dq`, `dq += ddq` and one texel fewer left.
    #[inline(always)]
    fn step(&mut self, acc: &mut Acc8, table: &[f32; PADDED], texels: __m256i, ddq: __m256) {
        // SAFETY: the build enables AVX2 and FMA (this module's `cfg`); the gather's
        // indices are masked to `0..PADDED`, and `table` has `PADDED` entries.
        unsafe {
            let idx = _mm256_and_si256(
                _mm256_castps_si256(_mm256_add_ps(self.q, _mm256_set1_ps(MAGIC))),
                _mm256_set1_epi32(PADDED as i32 - 1),
            );
            let w = _mm256_i32gather_ps::<4>(table.as_ptr(), idx);
            acc.add8(texels, _mm256_and_ps(w, _mm256_castsi256_ps(self.live())));
            self.q = _mm256_add_ps(self.q, self.dq);
            self.dq = _mm256_add_ps(self.dq, ddq);
            self.left = _mm256_sub_epi32(self.left, _mm256_set1_epi32(1));
        }
    }
}

/// The 8 x 8 transpose of 32-bit elements: element `i` of row `l` becomes element `l`
/// of row `i`.
#[inline(always)]
fn transpose8(r: [__m256i; 8]) -> [__m256i; 8] {
    // SAFETY: the build enables AVX2 and FMA (this module's `cfg`); no memory is
    // touched.
    unsafe {
        // Pairs of rows interleaved: per 128-bit half, elements 0, 1 (`lo`), 2, 3 (`hi`).
        let t = [
            _mm256_unpacklo_epi32(r[0], r[1]),
            _mm256_unpackhi_epi32(r[0], r[1]),
            _mm256_unpacklo_epi32(r[2], r[3]),
            _mm256_unpackhi_epi32(r[2], r[3]),
            _mm256_unpacklo_epi32(r[4], r[5]),
            _mm256_unpackhi_epi32(r[4], r[5]),
            _mm256_unpacklo_epi32(r[6], r[7]),
            _mm256_unpackhi_epi32(r[6], r[7]),
        ];
        // Per half, element `i` of four rows: `u[i]` (rows 0-3), `u[4 + i]` (rows 4-7),
        // element `i` in the low half and `i + 4` in the high one.
        let u = [
            _mm256_unpacklo_epi64(t[0], t[2]),
            _mm256_unpackhi_epi64(t[0], t[2]),
            _mm256_unpacklo_epi64(t[1], t[3]),
            _mm256_unpackhi_epi64(t[1], t[3]),
            _mm256_unpacklo_epi64(t[4], t[6]),
            _mm256_unpackhi_epi64(t[4], t[6]),
            _mm256_unpacklo_epi64(t[5], t[7]),
            _mm256_unpackhi_epi64(t[5], t[7]),
        ];
        [
            _mm256_permute2x128_si256::<0x20>(u[0], u[4]),
            _mm256_permute2x128_si256::<0x20>(u[1], u[5]),
            _mm256_permute2x128_si256::<0x20>(u[2], u[6]),
            _mm256_permute2x128_si256::<0x20>(u[3], u[7]),
            _mm256_permute2x128_si256::<0x31>(u[0], u[4]),
            _mm256_permute2x128_si256::<0x31>(u[1], u[5]),
            _mm256_permute2x128_si256::<0x31>(u[2], u[6]),
            _mm256_permute2x128_si256::<0x31>(u[3], u[7]),
        ]
    }
}

impl Acc8 {
    /// Adds eight texels `px` (RGBA8, texel `k` in lane `k`) weighted by `w`, channel
    /// by channel (no shuffles: the weights apply lane for lane).
    #[inline(always)]
    fn add8(&mut self, px: __m256i, w: __m256) {
        // SAFETY: the build enables AVX2 and FMA (this module's `cfg`); no memory is
        // touched.
        unsafe {
            let byte = _mm256_set1_epi32(0xff);
            let channels = [
                _mm256_and_si256(px, byte),
                _mm256_and_si256(_mm256_srli_epi32::<8>(px), byte),
                _mm256_and_si256(_mm256_srli_epi32::<16>(px), byte),
                _mm256_srli_epi32::<24>(px),
            ];
            for (k, ch) in channels.into_iter().enumerate() {
                let d = _mm256_sub_ps(_mm256_cvtepi32_ps(ch), self.r[k]);
                self.acc[k] = _mm256_fmadd_ps(d, w, self.acc[k]);
            }
            self.w = _mm256_add_ps(self.w, w);
        }
    }
}
