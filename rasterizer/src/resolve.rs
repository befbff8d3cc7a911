//! The resolve: reconstruct output pixels from a sample buffer with a 1-D
//! reconstruction kernel ([`texunit::kernel::Kernel1d`]) used as a tensor
//! product `k(x)·k(y)`.
//!
//! * Supersampled grids ([`resolve_grid`]) are filtered separably: per output
//!   row, the vertical taps are summed straight from the sample bytes into one
//!   f32 row, then the horizontal taps reduce that row to output pixels. Sample `s` of an axis sits at `s + ½` sample units and output
//!   pixel `o` at `(o + ½)·K`, so a tap's distance is `(s + ½)/K − (o + ½)`
//!   output pixels. Jittered samples are weighted by their stratum, not their
//!   displaced position: that keeps the filter separable and periodic.
//! * MSAA buffers ([`resolve_pixels`]) have N samples per pixel at fixed
//!   offsets; each output pixel gathers the samples of every neighbour pixel
//!   within the kernel's support with weights `k(dx + ox)·k(dy + oy)`.
//!
//! Filters wider than a pixel gather from neighbouring pixels. Taps outside the
//! image are dropped and the weights of the remaining ones are normalised per
//! output pixel, so a constant image stays constant under every filter.
//! Negative lobes (Mitchell with C > 0, Lanczos) can overshoot: the *output* is
//! clamped to [0, 1], never the weights.
//!
//! Colour: the target is linear UNORM, so samples are filtered as stored by
//! default ([`Encoding::Linear`]). For an sRGB-encoded target
//! ([`Encoding::Srgb`]) samples are decoded to linear light, filtered, and
//! encoded again; alpha is always linear.

use glam::Vec4;
use rayon::prelude::*;
use texunit::kernel::{Kernel1d, KernelError};

use crate::sample_buffer::SampleBuffer;
use crate::shader::to_rgba8;
use crate::target::Target;

#[path = "resolve_fixed.rs"]
mod fixed;

pub(crate) use fixed::KnownTiles;

/// How sample bytes encode colour.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Encoding {
    /// Linear UNORM: `byte / 255` (today's target).
    #[default]
    Linear,
    /// sRGB-encoded RGB (IEC 61966-2-1), linear alpha.
    Srgb,
}

/// Invalid resolve input.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ResolveError {
    /// The kernel's parameters are invalid.
    #[error(transparent)]
    Kernel(#[from] KernelError),
    /// The sample buffer does not have the shape the resolve needs.
    #[error("sample buffer {width}x{height}x{samples} does not fit a {out_w}x{out_h} output")]
    Shape {
        /// Buffer width (cells).
        width: u32,
        /// Buffer height (cells).
        height: u32,
        /// Samples per cell.
        samples: usize,
        /// Requested output width.
        out_w: u32,
        /// Requested output height.
        out_h: u32,
    },
}

/// The sRGB transfer function, encoded → linear.
#[must_use]
pub fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.040_45 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// The sRGB transfer function, linear → encoded (input clamped to [0, 1]).
#[must_use]
pub fn linear_to_srgb(l: f32) -> f32 {
    let l = l.clamp(0.0, 1.0);
    if l <= 0.003_130_8 {
        12.92 * l
    } else {
        1.055 * l.powf(1.0 / 2.4) - 0.055
    }
}

/// Byte → filter-space value, one table per channel kind.
struct Decode {
    rgb: [f32; 256],
    alpha: [f32; 256],
    encoding: Encoding,
}

impl Decode {
    fn new(encoding: Encoding) -> Self {
        let alpha = std::array::from_fn(|i| i as f32 / 255.0);
        let rgb = match encoding {
            Encoding::Linear => alpha,
            Encoding::Srgb => std::array::from_fn(|i| srgb_to_linear(i as f32 / 255.0)),
        };
        Self {
            rgb,
            alpha,
            encoding,
        }
    }

    #[inline]
    fn get(&self, p: [u8; 4]) -> Vec4 {
        Vec4::new(
            self.rgb[p[0] as usize],
            self.rgb[p[1] as usize],
            self.rgb[p[2] as usize],
            self.alpha[p[3] as usize],
        )
    }

    /// Filter-space value → byte: clamped to [0, 1], rounded to nearest.
    #[inline]
    fn put(&self, v: Vec4) -> [u8; 4] {
        match self.encoding {
            Encoding::Linear => to_rgba8(v),
            Encoding::Srgb => {
                let nan0 = |x: f32| if x.is_nan() { 0.0 } else { x };
                to_rgba8(Vec4::new(
                    linear_to_srgb(nan0(v.x)),
                    linear_to_srgb(nan0(v.y)),
                    linear_to_srgb(nan0(v.z)),
                    v.w,
                ))
            }
        }
    }
}

/// The taps of every output position along one axis: output `o` reads
/// samples `start[o]..start[o] + len[o]` with weights
/// `weights[offset[o]..offset[o] + len[o]]` (normalised, summing to 1;
/// outputs with the same window share one copy).
///
/// A padded copy gives every output the same tap count (the largest), with
/// zero weights where an output has fewer taps, so the hot loop has one trip
/// count: `padded_start[o]..padded_start[o] + width` with
/// `padded[o·width..(o + 1)·width]`.
#[derive(Debug, Clone, PartialEq)]
pub struct AxisTaps {
    start: Vec<usize>,
    len: Vec<usize>,
    offset: Vec<usize>,
    weights: Vec<f32>,
    width: usize,
    padded_start: Vec<usize>,
    padded: Vec<f32>,
}

impl AxisTaps {
    /// Taps for `n_out` outputs over `n_out · k` samples.
    ///
    /// # Errors
    /// [`KernelError`] if the kernel is invalid or some output has no tap
    /// with a positive weight sum (cannot happen for a valid kernel: the
    /// nearest sample is always within 1/2 output pixel, inside every
    /// kernel's support, and every kernel is positive near 0).
    pub fn new(kernel: &Kernel1d, k: u32, n_out: u32) -> Result<Self, KernelError> {
        kernel.validate()?;
        let kf = f64::from(k);
        let n_in = i64::from(n_out) * i64::from(k);
        let r = f64::from(kernel.radius());
        let mut taps = Self {
            start: Vec::with_capacity(n_out as usize),
            len: Vec::with_capacity(n_out as usize),
            offset: Vec::with_capacity(n_out as usize),
            weights: Vec::new(),
            width: 0,
            padded_start: Vec::with_capacity(n_out as usize),
            padded: Vec::new(),
        };
        let mut dist = Vec::new();
        let mut w = Vec::new();
        // The previous output's window relative to its first sample: an
        // output with the same window has bit-identical distances (`s + ½ −
        // centre` is exact), so the same weights, without evaluating the
        // kernel again (every interior output).
        let mut prev: Option<(f64, i64, usize, usize)> = None;
        for o in 0..n_out {
            let centre = (f64::from(o) + 0.5) * kf;
            let lo = ((centre - r * kf - 0.5).floor() as i64).max(0);
            let hi = ((centre + r * kf - 0.5).ceil() as i64).min(n_in - 1);
            let rel = lo as f64 + 0.5 - centre;
            if let Some((p_rel, p_len, first, count)) = prev {
                if p_rel == rel && p_len == hi - lo {
                    let off = taps.offset[o as usize - 1];
                    taps.start.push(lo as usize + first);
                    taps.len.push(count);
                    taps.offset.push(off);
                    continue;
                }
            }
            dist.clear();
            dist.extend((lo..=hi).map(|s| ((s as f64 + 0.5 - centre) / kf) as f32));
            w.clear();
            w.resize(dist.len(), 0.0);
            kernel.normalized_weights(&dist, &mut w)?;
            // Trim exact zeros at both ends (the half-open box's edge, the
            // kernel's support boundary).
            let first = w.iter().position(|&v| v != 0.0).unwrap_or(0);
            let last = w.iter().rposition(|&v| v != 0.0).unwrap_or(0);
            taps.start.push(lo as usize + first);
            taps.len.push(last + 1 - first);
            taps.offset.push(taps.weights.len());
            taps.weights.extend_from_slice(&w[first..=last]);
            prev = Some((rel, hi - lo, first, last + 1 - first));
        }
        // Pad to the widest output; shift a window that would run past the
        // last sample back (len ≤ n_in, so the widest fits).
        let width = taps.len.iter().copied().max().unwrap_or(0);
        taps.width = width;
        let (mut padded_start, mut padded) = (Vec::new(), Vec::new());
        for o in 0..n_out as usize {
            let (s, w) = taps.taps(o);
            let s0 = s.min(n_in as usize - width);
            padded_start.push(s0);
            let lead = s - s0;
            padded.extend(std::iter::repeat_n(0.0, lead));
            padded.extend_from_slice(w);
            padded.extend(std::iter::repeat_n(0.0, width - lead - w.len()));
        }
        taps.padded_start = padded_start;
        taps.padded = padded;
        Ok(taps)
    }

    /// The padded taps of output `o`: first sample and [`Self::width`]
    /// weights (zeros included).
    #[inline]
    #[must_use]
    pub fn padded(&self, o: usize) -> (usize, &[f32]) {
        let w = self.width;
        (self.padded_start[o], &self.padded[o * w..(o + 1) * w])
    }

    /// Taps per output in the padded form.
    #[must_use]
    pub fn width(&self) -> usize {
        self.width
    }

    /// Number of outputs.
    #[must_use]
    pub fn outputs(&self) -> usize {
        self.start.len()
    }

    /// First sample and weights of output `o`.
    #[must_use]
    pub fn taps(&self, o: usize) -> (usize, &[f32]) {
        let off = self.offset[o];
        (self.start[o], &self.weights[off..off + self.len[o]])
    }

    /// Total taps over all outputs (work per row or column).
    #[must_use]
    pub fn total(&self) -> usize {
        self.len.iter().sum()
    }
}

/// Per-frame choice of how sample bytes are turned into filter-space values
/// (monomorphised: no per-sample branch).
trait RowDecode: Sync {
    /// The vertical pass: value `i` of the flattened RGBA rows gets
    /// `Σ_j w[j] · value(rows[j][i])`, summed in the order `j = 0, 1, …`, and
    /// is stored in `planes` in [`Planes`] order (every row at least
    /// `4 · planes.samples()` bytes long).
    fn vertical(&self, planes: &mut Planes, rows: &[&[u8]], w: &[f32]);

    /// [`Self::vertical`] for two output rows at once, `a` with taps
    /// `rows[..wa.len()]`, `b` with `rows[db..db + wb.len()]` (`db ≤ rows.len()
    /// − wb.len()`, `wa.len() ≤ db + wb.len()`): each shared row is decoded once
    /// for both. Every value's sum is the same as [`Self::vertical`]'s.
    fn vertical2(
        &self,
        pa: &mut Planes,
        pb: &mut Planes,
        rows: &[&[u8]],
        wa: &[f32],
        wb: &[f32],
        db: usize,
    );

    /// One sample in filter space (before [`Self::finish`]'s scaling).
    fn get(&self, p: [u8; 4]) -> Vec4;

    /// Filter-space RGBA → output bytes (clamped, rounded).
    fn finish(&self, v: Vec4) -> [u8; 4];

    /// [`Self::finish`] for [`GROUP`] pixels.
    #[inline]
    fn finish_group(&self, sum: &[f32; 4 * GROUP], out: &mut [[u8; 4]]) {
        for (o, v) in out.iter_mut().zip(sum.chunks_exact(4)) {
            *o = self.finish(Vec4::from_slice(v));
        }
    }
}

/// One vertically filtered row of `K·W` RGBA samples, stored phase-major:
/// plane `φ < K` holds samples `φ, φ + K, φ + 2K, …` (W each). An output
/// pixel's `t`-th horizontal tap is then at the same plane index in every
/// plane for `W` consecutive output pixels, so `GROUP` neighbouring outputs
/// read one contiguous run per tap.
struct Planes {
    k: usize,
    w: usize,
    v: Vec<f32>,
}

impl Planes {
    fn new(k: usize, w: usize) -> Self {
        Self {
            k,
            w,
            v: vec![0.0; 4 * k * w],
        }
    }

    /// Another row of the same shape.
    fn clone_empty(&self) -> Self {
        Self::new(self.k, self.w)
    }

    /// Samples per row (`K·W`).
    fn samples(&self) -> usize {
        self.k * self.w
    }

    /// Offset of sample `n`'s RGBA in `v`.
    #[inline]
    fn at(&self, n: usize) -> usize {
        4 * ((n % self.k) * self.w + n / self.k)
    }

    /// Stores the RGBA values of samples `n0..n0 + B/4` (`n0` a multiple of
    /// `B/4`); `(phase, idx)` is sample `n0`'s place, advanced past the block.
    #[inline(always)]
    fn store<const B: usize>(
        &mut self,
        n0: usize,
        sum: &[f32; B],
        phase: &mut usize,
        idx: &mut usize,
    ) {
        match self.k {
            1 => self.store_k::<1, B>(n0, sum),
            2 => self.store_k::<2, B>(n0, sum),
            4 => self.store_k::<4, B>(n0, sum),
            8 => self.store_k::<8, B>(n0, sum),
            _ => {
                for v in sum.chunks_exact(4) {
                    let d = 4 * (*phase * self.w + *idx);
                    self.v[d..d + 4].copy_from_slice(v);
                    *phase += 1;
                    if *phase == self.k {
                        *phase = 0;
                        *idx += 1;
                    }
                }
                return;
            }
        }
        // K divides the block's sample count: the next block starts at phase 0.
        *phase = 0;
        *idx = (n0 + B / 4) / self.k;
    }

    /// [`Self::store`] for K dividing `B/4`: each plane gets `B/(4K)`
    /// consecutive samples.
    #[inline(always)]
    fn store_k<const K: usize, const B: usize>(&mut self, n0: usize, sum: &[f32; B]) {
        let per = B / 4 / K;
        let idx0 = n0 / K;
        for phase in 0..K {
            let at = 4 * (phase * self.w + idx0);
            let dst = &mut self.v[at..at + 4 * per];
            for (i, d) in dst.chunks_exact_mut(4).enumerate() {
                let q = 4 * (i * K + phase);
                d.copy_from_slice(&sum[q..q + 4]);
            }
        }
    }
}

/// Values per block of the vertical pass: 64 f32 sums are eight AVX2
/// registers, which stay in registers while every row's tap is added.
const BLOCK: usize = 64;

/// The vertical pass, blocked: for each run of [`BLOCK`] values, all taps are
/// summed in registers and the result is stored once (instead of one load and
/// store per tap). `step(sum, byte, channel, w)` adds one tap; the order of
/// the taps per value is `rows`' order, whatever the blocking.
#[inline(always)]
fn vertical_blocked(
    planes: &mut Planes,
    rows: &[&[u8]],
    w: &[f32],
    step: impl Fn(f32, u8, usize, f32) -> f32,
) {
    let n = 4 * planes.samples();
    // Sample `n` of the block: plane `phase`, index `idx`, stepped without
    // a division per sample.
    let (mut phase, mut idx) = (0, 0);
    for at in (0..n - n % BLOCK).step_by(BLOCK) {
        let mut sum = [0f32; BLOCK];
        for (row, &wj) in rows.iter().zip(w) {
            let src: &[u8; BLOCK] = row[at..at + BLOCK].try_into().expect("block");
            for (i, (s, &v)) in sum.iter_mut().zip(src).enumerate() {
                *s = step(*s, v, i % 4, wj);
            }
        }
        planes.store(at / 4, &sum, &mut phase, &mut idx);
    }
    for i in n - n % BLOCK..n {
        let mut s = 0.0;
        for (row, &wj) in rows.iter().zip(w) {
            s = step(s, row[i], i % 4, wj);
        }
        let d = planes.at(i / 4) + i % 4;
        planes.v[d] = s;
    }
}

/// Values per block of [`vertical_pair`]: 2 × 32 f32 sums, eight AVX2
/// registers.
const BLOCK2: usize = 32;

/// [`vertical_blocked`] for two output rows sharing sample rows (see
/// [`RowDecode::vertical2`]): `value(byte, channel)` decodes a shared row's
/// block once, `tap(sum, value, w)` adds it to each row that uses it, in row
/// order.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn vertical_pair(
    pa: &mut Planes,
    pb: &mut Planes,
    rows: &[&[u8]],
    wa: &[f32],
    wb: &[f32],
    db: usize,
    value: impl Fn(u8, usize) -> f32,
    tap: impl Fn(f32, f32, f32) -> f32,
) {
    let n = 4 * pa.samples();
    let (la, lb) = (wa.len(), wb.len());
    // Rows of a only, of both, of b only (a row between the two, if the
    // ranges do not meet, is used by neither).
    let only_a = 0..la.min(db);
    let both = db..la.max(db);
    let only_b = la.max(db)..db + lb;
    // Each phase as zipped slices: no index checks per row.
    let a_rows = rows[only_a.clone()].iter().zip(&wa[only_a]);
    let ab_rows = rows[both.clone()]
        .iter()
        .zip(&wa[both.clone()])
        .zip(&wb[both.start - db..both.end - db]);
    let b_rows = rows[only_b.clone()]
        .iter()
        .zip(&wb[only_b.start - db..only_b.end - db]);
    let (mut phase, mut idx) = (0, 0);
    for at in (0..n - n % BLOCK2).step_by(BLOCK2) {
        let (mut sa, mut sb) = ([0f32; BLOCK2], [0f32; BLOCK2]);
        let block = |row: &[u8]| -> [f32; BLOCK2] {
            let src: &[u8; BLOCK2] = row[at..at + BLOCK2].try_into().expect("block");
            std::array::from_fn(|i| value(src[i], i % 4))
        };
        for (row, &w0) in a_rows.clone() {
            let v = block(row);
            for (s, &x) in sa.iter_mut().zip(&v) {
                *s = tap(*s, x, w0);
            }
        }
        for ((row, &w0), &w1) in ab_rows.clone() {
            let v = block(row);
            for ((s0, s1), &x) in sa.iter_mut().zip(sb.iter_mut()).zip(&v) {
                *s0 = tap(*s0, x, w0);
                *s1 = tap(*s1, x, w1);
            }
        }
        for (row, &w1) in b_rows.clone() {
            let v = block(row);
            for (s, &x) in sb.iter_mut().zip(&v) {
                *s = tap(*s, x, w1);
            }
        }
        let (mut ph, mut ix) = (phase, idx);
        pa.store(at / 4, &sa, &mut ph, &mut ix);
        pb.store(at / 4, &sb, &mut phase, &mut idx);
    }
    for i in n - n % BLOCK2..n {
        let (mut s0, mut s1) = (0.0, 0.0);
        for (row, &wj) in rows.iter().zip(wa) {
            s0 = tap(s0, value(row[i], i % 4), wj);
        }
        for (row, &wj) in rows[db..].iter().zip(wb) {
            s1 = tap(s1, value(row[i], i % 4), wj);
        }
        let d = pa.at(i / 4) + i % 4;
        pa.v[d] = s0;
        pb.v[d] = s1;
    }
}

/// Linear UNORM: accumulate the bytes themselves and divide by 255 once at
/// the end (the loop is a plain multiply-add that the compiler vectorises).
struct LinearBytes;

impl RowDecode for LinearBytes {
    #[inline]
    fn get(&self, p: [u8; 4]) -> Vec4 {
        Vec4::new(
            f32::from(p[0]),
            f32::from(p[1]),
            f32::from(p[2]),
            f32::from(p[3]),
        )
    }

    /// One fused multiply-add per tap and value (a single instruction on the
    /// x86-64-v3 target); the result is the same on every thread.
    #[inline]
    fn vertical(&self, planes: &mut Planes, rows: &[&[u8]], w: &[f32]) {
        vertical_blocked(planes, rows, w, |s, b, _, wj| f32::from(b).mul_add(wj, s));
    }

    #[inline]
    fn vertical2(
        &self,
        pa: &mut Planes,
        pb: &mut Planes,
        rows: &[&[u8]],
        wa: &[f32],
        wb: &[f32],
        db: usize,
    ) {
        vertical_pair(
            pa,
            pb,
            rows,
            wa,
            wb,
            db,
            |b, _| f32::from(b),
            |s, v, wj| v.mul_add(wj, s),
        );
    }

    #[inline]
    fn finish(&self, v: Vec4) -> [u8; 4] {
        to_rgba8(v / 255.0)
    }

    /// [`to_rgba8`]`(v / 255)` lane by lane, the same operations in the same
    /// order (NaN → 0, clamp, `· 255 + 2²³`, low byte), so the compiler can
    /// use 8-wide instructions across pixels.
    #[inline]
    fn finish_group(&self, sum: &[f32; 4 * GROUP], out: &mut [[u8; 4]]) {
        let bytes: [u8; 4 * GROUP] = std::array::from_fn(|i| {
            let c = sum[i] / 255.0;
            let c = if c.is_nan() { 0.0 } else { c };
            (c.clamp(0.0, 1.0) * 255.0 + 8_388_608.0).to_bits() as u8
        });
        for (o, b) in out.iter_mut().zip(bytes.chunks_exact(4)) {
            o.copy_from_slice(b);
        }
    }
}

/// Linear UNORM with 16-bit fixed-point vertical taps: samples are widened
/// to `byte · 2⁶` and each tap is one rounded high multiply by the weight in
/// Q15 (`vpmulhw`: 16 products per instruction instead of 8 f32 FMAs), the
/// sums kept in i16 (see [`LinearI16::fits`]), then scaled back to f32 for
/// the horizontal pass ([`LinearBytes`]'s). Each product is floored to 1/64
/// of a level and the sum starts at half a unit per tap, so a constant row's
/// error is at most `taps/128` level (0.19 for Lanczos-3 at 4x4, 0.38 at
/// 8x8: a constant image stays constant); with the Q15 weights' rounding a
/// value is within `taps/128 + taps/257` level of the f32 sum (0.28 for
/// Lanczos-3 at 4x4), so the output is within one level of [`LinearBytes`]'s.
struct LinearI16;

/// Fractional bits of a sample in [`LinearI16`]'s vertical sums.
const I16_SAMPLE_BITS: u32 = 6;

impl LinearI16 {
    /// Whether every output row's weights can be summed in i16: each weight
    /// below 1 in magnitude (Q15), and `Σ|w| · 255 · 2⁶` plus the bias and
    /// the roundings below 2¹⁵.
    fn fits(ty: &AxisTaps) -> bool {
        (0..ty.outputs()).all(|o| {
            let w = ty.taps(o).1;
            let abs: f64 = w.iter().map(|&v| f64::from(v).abs()).sum();
            w.iter().all(|&v| v.abs() < 0.999)
                && abs * 255.0 * f64::from(1u32 << I16_SAMPLE_BITS) + w.len() as f64 + 1.0
                    < 32_767.0
        })
    }

    /// Whether the linear grid resolve takes the fixed-point pass: when the
    /// weights [`fit`](Self::fits) and the filter is wider than a pixel (for
    /// the box of radius ½, which reads each sample row once, the f32 pass
    /// measured faster).
    fn used(ty: &AxisTaps, k: u32) -> bool {
        ty.width() > k as usize && Self::fits(ty)
    }

    /// `w` in Q15, rounded to nearest, the rounding residual added to the
    /// largest weight so that they sum to exactly 2¹⁵ (a constant row sums
    /// to exactly its value, up to the products' floors).
    fn q15(w: &[f32], out: &mut Vec<i16>) {
        let q: Vec<i32> = w
            .iter()
            .map(|&v| (f64::from(v) * 32_768.0).round() as i32)
            .collect();
        let residual = 32_768 - q.iter().sum::<i32>();
        let big = (0..q.len()).max_by_key(|&i| q[i].abs()).unwrap_or(0);
        out.clear();
        out.extend(q.iter().enumerate().map(|(i, &v)| {
            let v = if i == big { v + residual } else { v };
            i16::try_from(v).expect("|w| < 1 (checked by fits)")
        }));
    }
}

/// One [`LinearI16`] tap: `s + ⌊a · w / 2¹⁶⌋` (`vpmulhw`).
#[inline(always)]
fn tap_i16(s: i16, a: i16, w: i16) -> i16 {
    s.wrapping_add(((i32::from(a) * i32::from(w)) >> 16) as i16)
}

/// A sample byte as [`LinearI16`]'s fixed-point value.
#[inline(always)]
fn widen_i16(b: u8) -> i16 {
    i16::from(b) << (I16_SAMPLE_BITS + 1)
}

/// Half a unit per tap whose products are floored (weights not a multiple
/// of 2⁹ in Q15; with them every `byte · 2⁷ · w / 2¹⁶` is exact, e.g. the
/// box's): the expected floor error of a sum, added up front.
fn bias_i16(w: &[i16]) -> i16 {
    (w.iter().filter(|&&v| v % (1 << 9) != 0).count() / 2) as i16
}

/// i16 sums per block of the [`LinearI16`] passes: four AVX2 registers per
/// output row.
const BLOCK16: usize = 64;

/// [`vertical_pair`] for [`LinearI16`] (`wb` empty: one row only).
fn vertical_pair_i16(
    pa: &mut Planes,
    pb: Option<&mut Planes>,
    rows: &[&[u8]],
    wa: &[i16],
    wb: &[i16],
    db: usize,
) {
    let n = 4 * pa.samples();
    let (la, lb) = (wa.len(), wb.len());
    let two = pb.is_some();
    // Rows of a only, of both, of b only, as in [`vertical_pair`].
    let (only_a, both, only_b, db) = if two {
        (0..la.min(db), db..la.max(db), la.max(db)..db + lb, db)
    } else {
        (0..la, 0..0, 0..0, 0)
    };
    let scale = 1.0 / (1u32 << I16_SAMPLE_BITS) as f32;
    let (bias_a, bias_b) = (bias_i16(wa), bias_i16(wb));
    let mut pb = pb;
    let (mut phase, mut idx) = (0, 0);
    for at in (0..n - n % BLOCK16).step_by(BLOCK16) {
        // Each inexact product is floored (−½ unit on average): start at
        // +½ unit per such tap.
        let (mut sa, mut sb) = ([bias_a; BLOCK16], [bias_b; BLOCK16]);
        let block = |row: &[u8]| -> [i16; BLOCK16] {
            let src: &[u8; BLOCK16] = row[at..at + BLOCK16].try_into().expect("block");
            src.map(widen_i16)
        };
        for (row, &w0) in rows[only_a.clone()].iter().zip(&wa[only_a.clone()]) {
            let v = block(row);
            for (s, &x) in sa.iter_mut().zip(&v) {
                *s = tap_i16(*s, x, w0);
            }
        }
        for ((row, &w0), &w1) in rows[both.clone()]
            .iter()
            .zip(&wa[both.clone()])
            .zip(&wb[both.start - db..])
        {
            let v = block(row);
            for ((s0, s1), &x) in sa.iter_mut().zip(sb.iter_mut()).zip(&v) {
                *s0 = tap_i16(*s0, x, w0);
                *s1 = tap_i16(*s1, x, w1);
            }
        }
        for (row, &w1) in rows[only_b.clone()].iter().zip(&wb[only_b.start - db..]) {
            let v = block(row);
            for (s, &x) in sb.iter_mut().zip(&v) {
                *s = tap_i16(*s, x, w1);
            }
        }
        let fa: [f32; BLOCK16] = sa.map(|v| f32::from(v) * scale);
        let (mut ph, mut ix) = (phase, idx);
        pa.store(at / 4, &fa, &mut ph, &mut ix);
        if let Some(pb) = pb.as_deref_mut() {
            let fb: [f32; BLOCK16] = sb.map(|v| f32::from(v) * scale);
            pb.store(at / 4, &fb, &mut phase, &mut idx);
        } else {
            (phase, idx) = (ph, ix);
        }
    }
    for i in n - n % BLOCK16..n {
        let (mut s0, mut s1) = (bias_a, bias_b);
        for (row, &wj) in rows.iter().zip(wa) {
            s0 = tap_i16(s0, widen_i16(row[i]), wj);
        }
        let d = pa.at(i / 4) + i % 4;
        pa.v[d] = f32::from(s0) * scale;
        if let Some(pb) = pb.as_deref_mut() {
            for (row, &wj) in rows[db..].iter().zip(wb) {
                s1 = tap_i16(s1, widen_i16(row[i]), wj);
            }
            pb.v[d] = f32::from(s1) * scale;
        }
    }
}

impl RowDecode for LinearI16 {
    #[inline]
    fn get(&self, p: [u8; 4]) -> Vec4 {
        LinearBytes.get(p)
    }

    fn vertical(&self, planes: &mut Planes, rows: &[&[u8]], w: &[f32]) {
        let mut q = Vec::new();
        Self::q15(w, &mut q);
        vertical_pair_i16(planes, None, rows, &q, &[], 0);
    }

    fn vertical2(
        &self,
        pa: &mut Planes,
        pb: &mut Planes,
        rows: &[&[u8]],
        wa: &[f32],
        wb: &[f32],
        db: usize,
    ) {
        let (mut qa, mut qb) = (Vec::new(), Vec::new());
        Self::q15(wa, &mut qa);
        Self::q15(wb, &mut qb);
        vertical_pair_i16(pa, Some(pb), rows, &qa, &qb, db);
    }

    #[inline]
    fn finish(&self, v: Vec4) -> [u8; 4] {
        LinearBytes.finish(v)
    }

    #[inline]
    fn finish_group(&self, sum: &[f32; 4 * GROUP], out: &mut [[u8; 4]]) {
        LinearBytes.finish_group(sum, out);
    }
}

/// sRGB: decode through per-channel tables (alpha linear), encode at the end.
struct SrgbBytes(Decode);

impl RowDecode for SrgbBytes {
    #[inline]
    fn get(&self, p: [u8; 4]) -> Vec4 {
        self.0.get(p)
    }

    #[inline]
    fn vertical(&self, planes: &mut Planes, rows: &[&[u8]], w: &[f32]) {
        let (rgb, alpha) = (&self.0.rgb, &self.0.alpha);
        vertical_blocked(planes, rows, w, |s, b, c, wj| {
            s + wj
                * if c == 3 {
                    alpha[b as usize]
                } else {
                    rgb[b as usize]
                }
        });
    }

    #[inline]
    fn vertical2(
        &self,
        pa: &mut Planes,
        pb: &mut Planes,
        rows: &[&[u8]],
        wa: &[f32],
        wb: &[f32],
        db: usize,
    ) {
        let (rgb, alpha) = (&self.0.rgb, &self.0.alpha);
        vertical_pair(
            pa,
            pb,
            rows,
            wa,
            wb,
            db,
            |b, c| {
                if c == 3 {
                    alpha[b as usize]
                } else {
                    rgb[b as usize]
                }
            },
            |s, v, wj| s + wj * v,
        );
    }

    #[inline]
    fn finish(&self, v: Vec4) -> [u8; 4] {
        self.0.put(v)
    }
}

/// Resolves a K×K-supersampled grid (`samples = 1`, `K·out_w × K·out_h`
/// cells) to `out_w × out_h` pixels, separably.
///
/// Per output row, the vertical taps are summed first, straight from the
/// sample bytes into one f32 row of `K·out_w` RGBA values, then the
/// horizontal taps reduce that row to `out_w` pixels. Consecutive output rows
/// share most of their sample rows, so a task takes several rows and the
/// shared rows stay in cache: the sample buffer is read from memory about
/// once. The hot loops (see [`vertical_pair`], [`RowPlan`]) keep their sums
/// in registers, decode a sample row once for two output rows, and filter 16
/// interior pixels per horizontal tap. For a linear target and a filter wider
/// than a pixel the vertical taps are summed in 16-bit fixed point
/// (`LinearI16`): within one level of the f32 sums, constant images exact. On an
/// AVX2 CPU with K even, filters wider than the tent take the two-pass fixed-point
/// resolve of `resolve_fixed.rs` instead (horizontal first, exact integer sums; the
/// same bounds).
/// Otherwise each value sums its taps in tap order with the same operations,
/// the same bit for bit as a plain per-row, per-pixel loop. Either way the
/// output is the same on any number of threads.
///
/// # Errors
/// [`ResolveError`] for an invalid kernel or a buffer of the wrong shape.
pub fn resolve_grid(
    buf: &SampleBuffer,
    k: u32,
    out_w: u32,
    out_h: u32,
    kernel: &Kernel1d,
    encoding: Encoding,
) -> Result<Target, ResolveError> {
    if buf.samples() != 1
        || k == 0
        || u64::from(buf.width()) != u64::from(out_w) * u64::from(k)
        || u64::from(buf.height()) != u64::from(out_h) * u64::from(k)
    {
        return Err(ResolveError::Shape {
            width: buf.width(),
            height: buf.height(),
            samples: buf.samples(),
            out_w,
            out_h,
        });
    }
    let tx = AxisTaps::new(kernel, k, out_w)?;
    let ty = AxisTaps::new(kernel, k, out_h)?;
    let two_pass = encoding == Encoding::Linear && fixed::available(&tx, &ty, k);
    let pixels = match encoding {
        _ if two_pass => fixed::resolve(buf, k as usize, &tx, &ty).expect("AVX2 detected"),
        Encoding::Linear if LinearI16::used(&ty, k) => {
            grid_rows(buf, k, out_w, out_h, &tx, &ty, &LinearI16)
        }
        Encoding::Linear => grid_rows(buf, k, out_w, out_h, &tx, &ty, &LinearBytes),
        Encoding::Srgb => grid_rows(
            buf,
            k,
            out_w,
            out_h,
            &tx,
            &ty,
            &SrgbBytes(Decode::new(Encoding::Srgb)),
        ),
    };
    Ok(Target::from_pixels(out_w, out_h, pixels))
}

/// Output rows per task: consecutive rows reuse each other's sample rows.
const ROWS_PER_TASK: usize = 8;

fn grid_rows<D: RowDecode>(
    buf: &SampleBuffer,
    k: u32,
    out_w: u32,
    out_h: u32,
    tx: &AxisTaps,
    ty: &AxisTaps,
    decode: &D,
) -> Vec<[u8; 4]> {
    let w = out_w as usize;
    let plan = RowPlan::new(tx, k as usize);
    let mut pixels = vec![[0u8; 4]; w * out_h as usize];
    pixels
        .par_chunks_mut(w * ROWS_PER_TASK)
        .enumerate()
        .for_each_init(
            || {
                let p = Planes::new(k as usize, w);
                (p.clone_empty(), p)
            },
            |(pa, pb), (ci, out)| {
                let row = |r: usize| buf.row(r as u32).as_flattened();
                rows_piece(&row, &plan, ty, decode, ci * ROWS_PER_TASK, out, pa, pb);
            },
        );
    pixels
}

/// The vertical-first resolve of the output rows `y0..` that `out` holds (whole rows
/// of `W` pixels), the sample rows read through `row`: two rows at a time from a
/// pair's shared sample rows, then one. Every output value is the same whatever `y0`
/// and the number of rows (the contract of [`RowDecode::vertical2`]), so any split of
/// the image into pieces gives the same image.
#[allow(clippy::too_many_arguments)]
fn rows_piece<'r, D: RowDecode>(
    row: &dyn Fn(usize) -> &'r [u8],
    plan: &RowPlan<'_>,
    ty: &AxisTaps,
    decode: &D,
    y0: usize,
    out: &mut [[u8; 4]],
    pa: &mut Planes,
    pb: &mut Planes,
) {
    let w = pa.w;
    if out.is_empty() || w == 0 {
        return;
    }
    // At most the widest vertical window of two rows: allocated once per piece.
    let mut rows: Vec<&[u8]> = Vec::with_capacity(2 * ty.width() + 2 * pa.k);
    let last = y0 + out.len() / w - 1;
    let mut pairs = out.chunks_exact_mut(2 * w);
    for (j, two) in pairs.by_ref().enumerate() {
        let o = y0 + 2 * j;
        let ((sa, wa), (sb, wb)) = (ty.taps(o), ty.taps(o + 1));
        let (oa, ob) = two.split_at_mut(w);
        rows.clear();
        // Two rows at once only when they share sample rows (not, e.g., the box of
        // radius ½): otherwise the single-row pass, with its larger blocks, is faster.
        if sb >= sa && sb + wb.len() >= sa + wa.len() && sb < sa + wa.len() {
            rows.extend((sa..sb + wb.len()).map(row));
            decode.vertical2(pa, pb, &rows, wa, wb, sb - sa);
        } else {
            rows.extend((sa..sa + wa.len()).map(row));
            decode.vertical(pa, &rows, wa);
            rows.clear();
            rows.extend((sb..sb + wb.len()).map(row));
            decode.vertical(pb, &rows, wb);
        }
        plan.horizontal(pa, oa, decode);
        plan.horizontal(pb, ob, decode);
    }
    for orow in pairs.into_remainder().chunks_exact_mut(w) {
        let (s, wy) = ty.taps(last);
        rows.clear();
        rows.extend((s..s + wy.len()).map(row));
        decode.vertical(pa, &rows, wy);
        plan.horizontal(pa, orow, decode);
    }
}

/// The grid resolve prepared once per frame for the fused render-and-resolve
/// ([`crate::fused`]): the same choice of pass as [`resolve_grid`] (same taps, same
/// arithmetic), run on pieces of the image as their sample rows become available.
///
/// Two shapes: the fixed-point two-pass resolve ([`GridPlan::two_pass`]: a horizontal
/// pass per pair of sample rows, then a vertical pass per output row over the
/// filtered pairs) and the vertical-first passes (per piece of output rows, straight
/// from the sample rows).
pub(crate) struct GridPlan<'a> {
    k: usize,
    w: usize,
    h: usize,
    ty: &'a AxisTaps,
    kind: PlanKind<'a>,
}

enum PlanKind<'a> {
    /// Boxed: the taps' bookkeeping (built once a frame).
    Fixed(Box<fixed::Plan>),
    Rows(RowPlan<'a>, RowsDecode),
}

enum RowsDecode {
    I16,
    Bytes,
    /// Boxed: the two 1 KiB decode tables.
    Srgb(Box<SrgbBytes>),
}

/// Per-thread scratch of [`GridPlan`]'s passes, allocated once per frame and thread.
pub(crate) struct GridScratch {
    row16: Vec<i16>,
    pa: Planes,
    pb: Planes,
}

/// The taps of both axes of a grid resolve (see [`GridPlan::new`]).
pub(crate) struct GridTaps {
    tx: AxisTaps,
    ty: AxisTaps,
}

impl GridTaps {
    /// Taps of a `K·out_w × K·out_h` grid resolved to `out_w × out_h`.
    ///
    /// # Errors
    /// [`ResolveError`] for an invalid kernel or K = 0.
    pub(crate) fn new(
        kernel: &Kernel1d,
        k: u32,
        out_w: u32,
        out_h: u32,
    ) -> Result<Self, ResolveError> {
        if k == 0 {
            return Err(ResolveError::Shape {
                width: 0,
                height: 0,
                samples: 1,
                out_w,
                out_h,
            });
        }
        Ok(Self {
            tx: AxisTaps::new(kernel, k, out_w)?,
            ty: AxisTaps::new(kernel, k, out_h)?,
        })
    }
}

impl<'a> GridPlan<'a> {
    /// The plan [`resolve_grid`] would follow for these taps and encoding.
    pub(crate) fn new(taps: &'a GridTaps, k: u32, encoding: Encoding) -> Self {
        let (tx, ty) = (&taps.tx, &taps.ty);
        let two_pass = encoding == Encoding::Linear && fixed::available(tx, ty, k);
        let rows = |d| PlanKind::Rows(RowPlan::new(tx, k as usize), d);
        let kind = match encoding {
            _ if two_pass => match fixed::Plan::new(tx, ty, k as usize) {
                Some(p) => PlanKind::Fixed(Box::new(p)),
                None => rows(RowsDecode::I16),
            },
            Encoding::Linear if LinearI16::used(ty, k) => rows(RowsDecode::I16),
            Encoding::Linear => rows(RowsDecode::Bytes),
            Encoding::Srgb => rows(RowsDecode::Srgb(Box::new(SrgbBytes(Decode::new(
                Encoding::Srgb,
            ))))),
        };
        Self {
            k: k as usize,
            w: tx.outputs(),
            h: ty.outputs(),
            ty,
            kind,
        }
    }

    /// Output size.
    pub(crate) fn size(&self) -> (usize, usize) {
        (self.w, self.h)
    }

    /// Whether this is the two-pass (horizontal-first) resolve.
    pub(crate) fn two_pass(&self) -> bool {
        matches!(self.kind, PlanKind::Fixed(_))
    }

    /// Values of one filtered row pair (two-pass only).
    pub(crate) fn pair_len(&self) -> usize {
        match &self.kind {
            PlanKind::Fixed(p) => p.pair_len(),
            PlanKind::Rows(..) => 0,
        }
    }

    /// The sample rows output row `y` reads (vertical-first), or the row pairs
    /// (two-pass).
    pub(crate) fn reads(&self, y: usize) -> std::ops::Range<usize> {
        match &self.kind {
            PlanKind::Fixed(p) => p.pairs(y),
            PlanKind::Rows(..) => {
                let (s, w) = self.ty.taps(y);
                s..s + w.len()
            }
        }
    }

    /// Fresh scratch for one thread.
    pub(crate) fn scratch(&self) -> GridScratch {
        let (row16, planes) = match &self.kind {
            PlanKind::Fixed(p) => (p.scratch(), 0),
            PlanKind::Rows(..) => (0, self.w),
        };
        let p = Planes::new(self.k, planes);
        GridScratch {
            row16: vec![0; row16],
            pa: p.clone_empty(),
            pb: p,
        }
    }

    /// Two-pass: the horizontal pass of the sample rows `rows` (a pair `2m`, `2m + 1`)
    /// into `dst` ([`Self::pair_len`] values), prefetching the next pair `ahead`.
    pub(crate) fn horizontal(
        &self,
        rows: [&[u8]; 2],
        ahead: Option<[&[u8]; 2]>,
        known: fixed::KnownTiles<'_>,
        scratch: &mut GridScratch,
        dst: &mut [i32],
    ) {
        if let PlanKind::Fixed(p) = &self.kind {
            p.horizontal(rows, ahead, known, &mut scratch.row16, dst);
        } else {
            debug_assert!(false, "horizontal pass on a vertical-first plan");
        }
    }

    /// Two-pass: output row `y` from its filtered pairs (`pair(m)` for `m` in
    /// [`Self::reads`]`(y)`).
    pub(crate) fn vertical<'p>(
        &self,
        y: usize,
        pair: &dyn Fn(usize) -> &'p [i32],
        orow: &mut [[u8; 4]],
    ) {
        if let PlanKind::Fixed(p) = &self.kind {
            p.vertical(y, pair, orow);
        } else {
            debug_assert!(false, "two-pass vertical pass on a vertical-first plan");
        }
    }

    /// Vertical-first: the output rows `y0..` that `out` holds, from the sample rows
    /// `row(r)` (bytes).
    pub(crate) fn rows<'r>(
        &self,
        row: &dyn Fn(usize) -> &'r [u8],
        y0: usize,
        out: &mut [[u8; 4]],
        scratch: &mut GridScratch,
    ) {
        let GridScratch { pa, pb, .. } = scratch;
        if let PlanKind::Rows(plan, d) = &self.kind {
            match d {
                RowsDecode::I16 => rows_piece(row, plan, self.ty, &LinearI16, y0, out, pa, pb),
                RowsDecode::Bytes => rows_piece(row, plan, self.ty, &LinearBytes, y0, out, pa, pb),
                RowsDecode::Srgb(s) => rows_piece(row, plan, self.ty, &**s, y0, out, pa, pb),
            }
        } else {
            debug_assert!(false, "vertical-first rows on a two-pass plan");
        }
    }
}

/// Output pixels per group of the horizontal pass: 16 RGBA sums are eight
/// AVX2 registers, independent chains of multiply-adds that the CPU overlaps.
const GROUP: usize = 16;

/// The horizontal pass over a [`Planes`] row.
///
/// Interior outputs all have the same taps (the same kernel phase, nothing
/// cut at the image edge): output `x`'s tap `i` is sample `x·K + d_i`, which
/// is plane `d_i mod K` at index `x + ⌊d_i / K⌋`. For [`GROUP`] consecutive
/// interior outputs each tap is one contiguous run of RGBA values times one
/// weight. The other outputs (near the edges) take their own padded taps.
/// Either way every output sums its taps in tap order, as a per-pixel loop
/// would.
struct RowPlan<'a> {
    tx: &'a AxisTaps,
    /// Interior outputs `fast.0..fast.1` (possibly empty).
    fast: (usize, usize),
    /// Per tap: plane offset in RGBA units relative to output `x`
    /// (`plane·W + ⌊d_i / K⌋`), and the weight.
    taps: Vec<(isize, f32)>,
}

impl<'a> RowPlan<'a> {
    fn new(tx: &'a AxisTaps, k: usize) -> Self {
        let n = tx.outputs();
        if n == 0 {
            return Self {
                tx,
                fast: (0, 0),
                taps: Vec::new(),
            };
        }
        let mid = n / 2;
        let (s_mid, w_mid) = tx.padded(mid);
        // d_i = s_mid + i − mid·K, the same for every output that is regular
        // (bit-identical weights, start at x·K + d_0).
        let d0 = s_mid as isize - (mid * k) as isize;
        let regular = |x: usize| {
            let (s, wx) = tx.padded(x);
            (x * k) as isize + d0 == s as isize
                && wx
                    .iter()
                    .zip(w_mid)
                    .all(|(a, b)| a.to_bits() == b.to_bits())
        };
        let (mut a, mut b) = (mid, mid);
        if n > 0 && regular(mid) {
            b = mid + 1;
            while a > 0 && regular(a - 1) {
                a -= 1;
            }
            while b < n && regular(b) {
                b += 1;
            }
        }
        let w = n as isize;
        let taps = w_mid
            .iter()
            .enumerate()
            .map(|(i, &wi)| {
                let d = d0 + i as isize;
                (d.rem_euclid(k as isize) * w + d.div_euclid(k as isize), wi)
            })
            .collect();
        Self {
            tx,
            fast: (a, b),
            taps,
        }
    }

    /// Filters one row: `orow[x]` from `planes`.
    fn horizontal<D: RowDecode>(&self, planes: &Planes, orow: &mut [[u8; 4]], decode: &D) {
        let (a, b) = self.fast;
        let groups = (b - a) / GROUP;
        let fast_end = a + groups * GROUP;
        for g in 0..groups {
            let x0 = a + g * GROUP;
            let mut sum = [0f32; 4 * GROUP];
            for &(rel, wi) in &self.taps {
                let at = 4 * (rel + x0 as isize) as usize;
                let src: &[f32; 4 * GROUP] =
                    planes.v[at..at + 4 * GROUP].try_into().expect("group");
                for (s, &v) in sum.iter_mut().zip(src) {
                    *s = v.mul_add(wi, *s);
                }
            }
            decode.finish_group(&sum, &mut orow[x0..x0 + GROUP]);
        }
        let t = self.tx.width();
        for x in (0..a).chain(fast_end..orow.len()) {
            let (sx, wx) = self.tx.padded(x);
            let mut sum = Vec4::ZERO;
            for (i, &wi) in wx.iter().enumerate().take(t) {
                let at = planes.at(sx + i);
                sum = Vec4::from_slice(&planes.v[at..at + 4]).mul_add(Vec4::splat(wi), sum);
            }
            orow[x] = decode.finish(sum);
        }
    }
}

/// The 1-D taps of one MSAA sample index along one axis: the sample at
/// offset `o` of pixel `p + d` is `d + o` pixels from pixel `p`'s centre, so
/// its weight is `k(d + o)` for `d` in `first..first + w.len()`.
#[derive(Clone, Debug, PartialEq)]
struct PlaneTaps {
    first: i64,
    w: Vec<f32>,
}

impl PlaneTaps {
    fn new(kernel: &Kernel1d, offset: i64) -> Self {
        let o = offset as f64 / 256.0;
        let reach = (f64::from(kernel.radius()) + 1.0).ceil() as i64;
        let all: Vec<(i64, f64)> = (-reach..=reach)
            .map(|d| (d, kernel.eval_f64(d as f64 + o)))
            .filter(|&(_, w)| w != 0.0)
            .collect();
        Self {
            first: all.first().map_or(0, |t| t.0),
            w: all.iter().map(|t| t.1 as f32).collect(),
        }
    }

    /// Taps `d` with `0 ≤ p + d < n`: their index range into `w`.
    #[inline]
    fn valid(&self, p: i64, n: i64) -> std::ops::Range<usize> {
        let lo = (-p - self.first).clamp(0, self.w.len() as i64) as usize;
        let hi = (n - p - self.first).clamp(0, self.w.len() as i64) as usize;
        lo..hi.max(lo)
    }
}

/// Resolves a buffer of `out_w × out_h` pixels with N samples each at
/// `offsets` (sub-pixel units from the pixel centre, the same in every pixel).
///
/// The weight of sample `s` of pixel `(x + dx, y + dy)` for output pixel
/// `(x, y)` is `k(dx + ox_s)·k(dy + oy_s)`. For a fixed `s` the samples form
/// a regular grid (the pixel grid shifted by the offset), so the sum splits
/// into N separable passes: per output row and sample index, a vertical pass
/// into one f32 row, then a horizontal pass. Weights outside the image are
/// dropped and the sum is divided by the remaining weight,
/// `Σ_s (Σ_valid dx k)(Σ_valid dy k)`, per output pixel.
///
/// # Errors
/// [`ResolveError`] for an invalid kernel or a buffer of the wrong shape.
pub fn resolve_pixels(
    buf: &SampleBuffer,
    offsets: &[[i64; 2]],
    kernel: &Kernel1d,
    encoding: Encoding,
) -> Result<Target, ResolveError> {
    kernel.validate()?;
    let (out_w, out_h) = (buf.width(), buf.height());
    if buf.samples() != offsets.len() || offsets.is_empty() {
        return Err(ResolveError::Shape {
            width: out_w,
            height: out_h,
            samples: buf.samples(),
            out_w,
            out_h,
        });
    }
    let tx: Vec<PlaneTaps> = offsets
        .iter()
        .map(|o| PlaneTaps::new(kernel, o[0]))
        .collect();
    let ty: Vec<PlaneTaps> = offsets
        .iter()
        .map(|o| PlaneTaps::new(kernel, o[1]))
        .collect();
    // An interior pixel's total weight; zero means the kernel misses every
    // sample (e.g. a box narrower than the sample pattern): an error, not NaN.
    let interior: f64 = tx
        .iter()
        .zip(&ty)
        .map(|(a, b)| {
            let sa: f64 = a.w.iter().map(|&v| f64::from(v)).sum();
            let sb: f64 = b.w.iter().map(|&v| f64::from(v)).sum();
            sa * sb
        })
        .sum();
    if !interior.is_finite() || interior <= texunit::kernel::MIN_WEIGHT_SUM {
        return Err(KernelError::DegenerateWeights(interior).into());
    }
    // A kernel that reaches only the pixel's own samples (the box of radius
    // 1/2: every offset is within 1/2 px, no neighbour's is): a weighted mean
    // of N samples per pixel, what a GPU's MSAA resolve does.
    let own_only = tx.iter().chain(&ty).all(|t| t.first == 0 && t.w.len() == 1);
    let pixels = match (encoding, own_only) {
        (Encoding::Linear, true) => msaa_own(buf, &tx, &ty, &LinearBytes),
        (Encoding::Linear, false) => msaa_rows(buf, &tx, &ty, &LinearBytes),
        (Encoding::Srgb, true) => msaa_own(buf, &tx, &ty, &SrgbBytes(Decode::new(Encoding::Srgb))),
        (Encoding::Srgb, false) => {
            msaa_rows(buf, &tx, &ty, &SrgbBytes(Decode::new(Encoding::Srgb)))
        }
    };
    Ok(Target::from_pixels(out_w, out_h, pixels))
}

/// MSAA resolve when every weight is on the pixel's own samples.
fn msaa_own<D: RowDecode>(
    buf: &SampleBuffer,
    tx: &[PlaneTaps],
    ty: &[PlaneTaps],
    decode: &D,
) -> Vec<[u8; 4]> {
    let n = buf.samples();
    let raw: Vec<f64> = tx
        .iter()
        .zip(ty)
        .map(|(a, b)| f64::from(a.w[0]) * f64::from(b.w[0]))
        .collect();
    let total: f64 = raw.iter().sum();
    let ws: Vec<f32> = raw.iter().map(|&v| (v / total) as f32).collect();
    let w = buf.width() as usize;
    let mut pixels = vec![[0u8; 4]; w * buf.height() as usize];
    pixels.par_chunks_mut(w).enumerate().for_each(|(y, orow)| {
        for (o, cell) in orow.iter_mut().zip(buf.row(y as u32).chunks_exact(n)) {
            let mut sum = Vec4::ZERO;
            for (&p, &k) in cell.iter().zip(&ws) {
                sum = decode.get(p).mul_add(Vec4::splat(k), sum);
            }
            *o = decode.finish(sum);
        }
    });
    pixels
}

fn msaa_rows<D: RowDecode>(
    buf: &SampleBuffer,
    tx: &[PlaneTaps],
    ty: &[PlaneTaps],
    decode: &D,
) -> Vec<[u8; 4]> {
    let (w, n) = (buf.width() as usize, buf.samples());
    let (wi, hi) = (i64::from(buf.width()), i64::from(buf.height()));
    let mut pixels = vec![[0u8; 4]; w * buf.height() as usize];
    // The rows and columns any output pixel's taps reach, relative to it.
    let span = |t: &[PlaneTaps]| {
        t.iter().fold((i64::MAX, i64::MIN), |(lo, hi), t| {
            (lo.min(t.first), hi.max(t.first + t.w.len() as i64 - 1))
        })
    };
    let (reach_x, reach_y) = (span(tx), span(ty));
    pixels.par_chunks_mut(w).enumerate().for_each_init(
        || {
            let z = vec![Vec4::ZERO; w];
            (z.clone(), z, vec![0f32; w], Vec::new())
        },
        |(v, acc, wsum, spans), (y, orow)| {
            let y = y as i64;
            let rows = (y + reach_y.0).max(0)..(y + reach_y.1 + 1).min(hi);
            // Chunks of outputs whose taps all read one colour (a background) are
            // that colour: the sums below give `c` for every constant window (tested
            // for all 256 levels). The others, merged into spans, are summed.
            spans.clear();
            for x0 in (0..w).step_by(MSAA_CHUNK) {
                let x1 = (x0 + MSAA_CHUNK).min(w);
                let c0 = (x0 as i64 + reach_x.0).clamp(0, wi);
                let c1 = (x1 as i64 + reach_x.1).clamp(c0, wi);
                let (c0, c1) = (c0 as usize, c1 as usize);
                match uniform_block(buf, rows.clone(), c0 * n..c1 * n) {
                    Some(c) => orow[x0..x1].fill(c),
                    None => match spans.last_mut() {
                        Some((_, end)) if *end == x0 => *end = x1,
                        _ => spans.push((x0, x1)),
                    },
                }
            }
            if spans.is_empty() {
                return;
            }
            acc.fill(Vec4::ZERO);
            wsum.fill(0.0);
            for s in 0..n {
                let (px, py) = (&tx[s], &ty[s]);
                let len = px.w.len() as i64;
                // The columns of `v` a span's outputs read.
                let cols = |&(xa, xb): &(usize, usize)| {
                    let ca = (xa as i64 + px.first).clamp(0, wi);
                    let cb = (xb as i64 + px.first + len - 1).clamp(ca, wi);
                    ca as usize..cb as usize
                };
                // Vertical: v[x] = Σ_dy k(dy + oy)·sample(x, y + dy, s).
                for sp in spans.iter() {
                    v[cols(sp)].fill(Vec4::ZERO);
                }
                let mut wy = 0.0;
                for j in py.valid(y, hi) {
                    let row = buf.row((y + py.first + j as i64) as u32);
                    let kw = py.w[j];
                    wy += kw;
                    for sp in spans.iter() {
                        let c = cols(sp);
                        let cells = row[c.start * n..c.end * n].chunks_exact(n);
                        for (vx, cell) in v[c].iter_mut().zip(cells) {
                            *vx = decode.get(cell[s]).mul_add(Vec4::splat(kw), *vx);
                        }
                    }
                }
                // Horizontal: acc[x] += Σ_dx k(dx + ox)·v[x + dx]. Interior
                // outputs (every tap inside the row) skip the range clamps.
                let (lo, hi_x) = (
                    (-px.first).clamp(0, wi),
                    (wi - px.first - len + 1).clamp(0, wi),
                );
                let full: f32 = px.w.iter().sum();
                let hi_x = hi_x.max(lo);
                for &(xa, xb) in spans.iter() {
                    let (xa, xb) = (xa as i64, xb as i64);
                    for x in (xa..xb.min(lo)).chain(xa.max(hi_x)..xb) {
                        let base = (x + px.first) as usize;
                        let (mut sum, mut wx) = (Vec4::ZERO, 0.0);
                        for i in px.valid(x, wi) {
                            sum = v[base + i].mul_add(Vec4::splat(px.w[i]), sum);
                            wx += px.w[i];
                        }
                        acc[x as usize] += sum;
                        wsum[x as usize] += wx * wy;
                    }
                    for x in xa.max(lo)..xb.min(hi_x) {
                        let base = (x + px.first) as usize;
                        let mut sum = Vec4::ZERO;
                        for (&vv, &k) in v[base..base + px.w.len()].iter().zip(&px.w) {
                            sum = vv.mul_add(Vec4::splat(k), sum);
                        }
                        acc[x as usize] += sum;
                        wsum[x as usize] += full * wy;
                    }
                }
            }
            // Interior sums are > 0 (checked above); a border pixel keeps at
            // least its own samples' weights, so this is a guard, not a path.
            for &(xa, xb) in spans.iter() {
                for x in xa..xb {
                    let (a, ws) = (acc[x], wsum[x]);
                    orow[x] = decode.finish(if ws > 0.0 { a / ws } else { Vec4::ZERO });
                }
            }
        },
    );
    pixels
}

/// Outputs per chunk of the MSAA resolve's background test.
const MSAA_CHUNK: usize = 64;

/// The one value every cell `cells` of `rows` has, if there is one (a background).
fn uniform_block(
    buf: &SampleBuffer,
    rows: std::ops::Range<i64>,
    cells: std::ops::Range<usize>,
) -> Option<[u8; 4]> {
    let mut rows = rows.map(|r| &buf.row(r as u32)[cells.clone()]);
    let first = rows.next()?;
    let c = *first.first()?;
    // Whole blocks compared without an early exit (vectorised), a block at a time.
    let same = |r: &[[u8; 4]]| {
        r.chunks(64)
            .all(|b| b.iter().fold(true, |a, &p| a & (p == c)))
    };
    (same(first) && rows.all(same)).then_some(c)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// The resolve filters the tests run (the fused pipeline's tests too).
    pub(crate) fn kernels() -> Vec<Kernel1d> {
        vec![
            Kernel1d::Box { radius: 0.5 },
            Kernel1d::Box { radius: 1.25 },
            Kernel1d::Tent { radius: 1.0 },
            Kernel1d::Gaussian {
                sigma: 0.5,
                radius: 1.5,
            },
            Kernel1d::mitchell_default(),
            Kernel1d::catmull_rom(),
            Kernel1d::Lanczos { a: 3 },
        ]
    }

    /// A deterministic pseudo-random sample buffer.
    fn noise(w: u32, h: u32, m: usize) -> SampleBuffer {
        let data = (0..w as usize * h as usize * m)
            .map(|i| {
                let v = crate::hash::mix64(i as u64).to_le_bytes();
                [v[0], v[1], v[2], v[3]]
            })
            .collect();
        SampleBuffer::from_vec(w, h, m, data).unwrap()
    }

    #[test]
    fn constant_stays_constant_under_every_filter() {
        for kernel in kernels() {
            for k in [1, 2, 3, 4] {
                for enc in [Encoding::Linear, Encoding::Srgb] {
                    let c = [200, 13, 77, 255];
                    let buf = SampleBuffer::filled(11 * k, 7 * k, 1, c);
                    let t = resolve_grid(&buf, k, 11, 7, &kernel, enc).unwrap();
                    assert!(t.pixels().iter().all(|&p| p == c), "{kernel} K={k}");
                }
            }
            for n in [2, 4, 8] {
                let offs = crate::positions::MsaaOffsets::standard(n).unwrap();
                let buf = SampleBuffer::filled(9, 5, n as usize, [1, 128, 254, 7]);
                let t = resolve_pixels(&buf, offs.as_slice(), &kernel, Encoding::Linear).unwrap();
                assert!(
                    t.pixels().iter().all(|&p| p == [1, 128, 254, 7]),
                    "{kernel}"
                );
            }
        }
    }

    #[test]
    fn msaa_constant_windows_give_their_level_and_uniform_chunks_match() {
        // One column of noise keeps every output off the uniform-chunk shortcut (40
        // wide: one chunk a row), so the f32 sums run; every pixel whose taps all read level `c` must come out `c`,
        // for all 256 levels, both encodings, 2/4/8 samples, every filter: what the
        // shortcut writes without summing.
        let noise = noise(40, 6, 8);
        for n in [2usize, 4, 8] {
            let offs = crate::positions::MsaaOffsets::standard(n as u32).unwrap();
            for kernel in kernels() {
                for enc in [Encoding::Linear, Encoding::Srgb] {
                    for c in 0..=255u8 {
                        let p = [c, 255 - c, c / 3, c.wrapping_mul(7)];
                        let mut data = vec![p; 40 * 6 * n];
                        for y in 0..6 {
                            for s in 0..n {
                                data[(y * 40) * n + s] = noise.row(y as u32)[s];
                            }
                        }
                        let buf = SampleBuffer::from_vec(40, 6, n, data).unwrap();
                        let t = resolve_pixels(&buf, offs.as_slice(), &kernel, enc).unwrap();
                        for (i, &q) in t.pixels().iter().enumerate() {
                            if i % 40 >= 10 {
                                assert_eq!(q, p, "{kernel} {enc:?} n={n} c={c} pixel {i}");
                            }
                        }
                    }
                }
                // Background around a noise band (rows 12..15) and a noise blob
                // (rows 20..23, column 63, the last of a chunk, and columns 150..160),
                // 200 wide (four chunks of the background test), against the same
                // buffer with noise in every chunk's middle column of every row (so
                // nothing takes the shortcut): away from those columns the outputs
                // must be equal.
                let (bw, bh) = (200usize, 30usize);
                let bg = [9u8, 99, 199, 255];
                let mut banded = vec![bg; bw * bh * n];
                let nz = |x: usize, y: usize| noise.row((y % 6) as u32)[x % (40 * 8)];
                for y in 0..bh {
                    for x in 0..bw * n {
                        let px = x / n;
                        let blob = px == 63 || (150..160).contains(&px);
                        if (12..15).contains(&y) || ((20..23).contains(&y) && blob) {
                            banded[y * bw * n + x] = nz(x, y);
                        }
                    }
                }
                let mut marked = banded.clone();
                for y in 0..bh {
                    for x in (MSAA_CHUNK / 2..bw).step_by(MSAA_CHUNK) {
                        marked[(y * bw + x) * n] = nz(x + 1, y);
                    }
                }
                for enc in [Encoding::Linear, Encoding::Srgb] {
                    let [a, b] = [&banded, &marked].map(|d| {
                        let buf =
                            SampleBuffer::from_vec(bw as u32, bh as u32, n, d.clone()).unwrap();
                        resolve_pixels(&buf, offs.as_slice(), &kernel, enc).unwrap()
                    });
                    for (i, (p, q)) in a.pixels().iter().zip(b.pixels()).enumerate() {
                        let off = (i % bw % MSAA_CHUNK).abs_diff(MSAA_CHUNK / 2);
                        if off > 12 {
                            assert_eq!(p, q, "{kernel} {enc:?} n={n} pixel {i}");
                        }
                    }
                    assert!(a.pixels()[..bw].iter().all(|&q| q == bg));
                    assert!(a.pixels()[13 * bw..14 * bw].iter().any(|&q| q != bg));
                    assert!(a.pixels()[21 * bw + 150..21 * bw + 160]
                        .iter()
                        .any(|&q| q != bg));
                    assert!(a.pixels()[21 * bw + 20..21 * bw + 40]
                        .iter()
                        .all(|&q| q == bg));
                }
            }
        }
    }

    #[test]
    fn taps_are_normalised_and_symmetric() {
        for kernel in kernels() {
            for k in 1..=8 {
                let t = AxisTaps::new(&kernel, k, 40).unwrap();
                for o in 0..40 {
                    let (s, w) = t.taps(o);
                    let sum: f64 = w.iter().map(|&v| f64::from(v)).sum();
                    assert!((sum - 1.0).abs() < 1e-5, "{kernel} K={k} o={o}");
                    // Interior outputs: taps mirror around the output centre.
                    if (5..35).contains(&o) {
                        let mid = (o as f64 + 0.5) * f64::from(k);
                        let lo = s as f64 + 0.5;
                        let hi = (s + w.len() - 1) as f64 + 0.5;
                        if !matches!(kernel, Kernel1d::Box { .. }) {
                            assert!((mid - lo - (hi - mid)).abs() < 1e-9, "{kernel} K={k}");
                            for i in 0..w.len() {
                                assert!((w[i] - w[w.len() - 1 - i]).abs() < 1e-6);
                            }
                        }
                    }
                }
            }
        }
        // Padded taps are the same weights at the same samples.
        let t = AxisTaps::new(&Kernel1d::mitchell_default(), 3, 10).unwrap();
        assert_eq!(t.width(), (0..10).map(|o| t.taps(o).1.len()).max().unwrap());
        for o in 0..10 {
            let (s, w) = t.taps(o);
            let (ps, pw) = t.padded(o);
            assert!(ps + pw.len() <= 30);
            for (i, &v) in pw.iter().enumerate() {
                let j = (ps + i).wrapping_sub(s);
                assert_eq!(v, w.get(j).copied().unwrap_or(0.0), "o={o} i={i}");
            }
        }
        // The box of radius 1/2 averages exactly the K samples of the pixel.
        let t = AxisTaps::new(&Kernel1d::Box { radius: 0.5 }, 4, 3).unwrap();
        assert_eq!(t.taps(1), (4, &[0.25f32; 4][..]));
        assert_eq!(t.total(), 12);
    }

    /// The plain separable loop the blocked grid resolve must reproduce bit
    /// for bit: per output row, each value's vertical taps in order, then
    /// each pixel's padded horizontal taps in order.
    fn naive_grid(
        buf: &SampleBuffer,
        k: u32,
        w: u32,
        h: u32,
        kernel: &Kernel1d,
        enc: Encoding,
    ) -> Vec<[u8; 4]> {
        let (tx, ty) = (
            AxisTaps::new(kernel, k, w).unwrap(),
            AxisTaps::new(kernel, k, h).unwrap(),
        );
        let dec = Decode::new(enc);
        let value = |b: u8, c: usize| {
            if c == 3 {
                dec.alpha[b as usize]
            } else {
                dec.rgb[b as usize]
            }
        };
        let mut out = Vec::new();
        for y in 0..h as usize {
            let (s, wy) = ty.taps(y);
            let acc: Vec<f32> = (0..4 * buf.width() as usize)
                .map(|i| {
                    wy.iter().enumerate().fold(0.0, |a: f32, (j, &wj)| {
                        let b = buf.row((s + j) as u32).as_flattened()[i];
                        match enc {
                            Encoding::Linear => f32::from(b).mul_add(wj, a),
                            Encoding::Srgb => a + wj * value(b, i % 4),
                        }
                    })
                })
                .collect();
            for x in 0..w as usize {
                let (sx, wx) = tx.padded(x);
                let mut sum = Vec4::ZERO;
                for (i, &wi) in wx.iter().enumerate() {
                    let c = &acc[4 * (sx + i)..4 * (sx + i) + 4];
                    sum = Vec4::from_slice(c).mul_add(Vec4::splat(wi), sum);
                }
                out.push(match enc {
                    Encoding::Linear => to_rgba8(sum / 255.0),
                    Encoding::Srgb => dec.put(sum),
                });
            }
        }
        out
    }

    #[test]
    fn blocked_grid_resolve_is_bit_identical_to_the_plain_loop() {
        // Widths with and without whole blocks and pixel groups, K with and
        // without a fast plane store, odd output-row counts (a lone last row).
        for (w, h, k) in [
            (37u32, 9u32, 2u32),
            (40, 7, 3),
            (21, 5, 4),
            (9, 6, 8),
            (3, 3, 1),
        ] {
            let buf = noise(w * k, h * k, 1);
            for kernel in kernels() {
                for enc in [Encoding::Linear, Encoding::Srgb] {
                    let t = resolve_grid(&buf, k, w, h, &kernel, enc).unwrap();
                    let want = naive_grid(&buf, k, w, h, &kernel, enc);
                    let tx = AxisTaps::new(&kernel, k, w).unwrap();
                    let ty = AxisTaps::new(&kernel, k, h).unwrap();
                    let fixed_point = LinearI16::used(&ty, k) || fixed::available(&tx, &ty, k);
                    if enc == Encoding::Linear && fixed_point {
                        // A fixed-point pass: within one level.
                        assert!(
                            max_diff(t.pixels(), &want) <= 1,
                            "{kernel} {w}x{h} K={k} {enc:?}"
                        );
                    } else {
                        assert!(
                            t.pixels() == want.as_slice(),
                            "{kernel} {w}x{h} K={k} {enc:?}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn two_pass_fixed_point_is_bit_identical_to_its_scalar_model() {
        // Widths with and without whole pixel groups and 16-pixel output runs, one and
        // several chunks of the horizontal pass, tiny images whose windows do not fit
        // a row, K = 2, 4, 8; every filter that takes the path (all of them on an AVX2
        // CPU), plus Gaussians and Lanczos-4 for every interior window of 1 to 8
        // vectors at K = 4 and 8 (the unrolled forms) and wider ones (the loop form);
        // every SIMD form the CPU has.
        let mut filters = kernels();
        filters.extend(
            [0.75f32, 1.25, 1.75, 2.25, 2.75, 3.25, 4.25].map(|r| Kernel1d::Gaussian {
                sigma: r / 3.0,
                radius: r,
            }),
        );
        filters.push(Kernel1d::Lanczos { a: 4 });
        let mut taken = 0;
        let shapes = [
            (37u32, 9u32, 2u32),
            (40, 7, 4),
            (21, 5, 4),
            (9, 6, 8),
            (3, 3, 2),
            (1, 2, 4),
            (70, 19, 4),
            (150, 5, 4),
            (133, 4, 8),
        ];
        let mut vectors = std::collections::BTreeSet::new();
        for (w, h, k) in shapes {
            let buf = noise(w * k, h * k, 1);
            for kernel in &filters {
                let kernel = *kernel;
                let tx = AxisTaps::new(&kernel, k, w).unwrap();
                let ty = AxisTaps::new(&kernel, k, h).unwrap();
                if !fixed::applies(&tx, &ty, k) {
                    continue;
                }
                taken += 1;
                let want = fixed::model(&buf, k as usize, &tx, &ty);
                vectors.insert((k, fixed::interior_vectors(&tx, k as usize)));
                for cpu in fixed::Cpu::forms() {
                    let t = fixed::resolve_on(cpu, &buf, k as usize, &tx, &ty);
                    assert!(t == want, "{kernel} {w}x{h} K={k} {cpu:?}");
                }
                if fixed::available(&tx, &ty, k) {
                    let t = resolve_grid(&buf, k, w, h, &kernel, Encoding::Linear).unwrap();
                    assert!(t.pixels() == want.as_slice(), "{kernel} {w}x{h} K={k}");
                }
            }
        }
        if std::arch::is_x86_feature_detected!("avx2") {
            assert_eq!(taken, shapes.len() * filters.len());
            let want: std::collections::BTreeSet<_> = (1..=9)
                .map(|v| (4, v))
                .chain((2..=9).map(|v| (8, v)))
                .collect();
            assert!(want.is_subset(&vectors), "{vectors:?}");
        }
    }

    #[test]
    fn two_pass_uniform_chunks_match_the_scalar_model() {
        // A flat background with noise in a few rectangles and single samples off by
        // one level (first, middle and last samples of chunk spans, one channel each):
        // chunks whose spans are one colour take the shortcut, the rest are filtered,
        // and every output must equal the model's.
        let bg = [64u8, 128, 192, 255];
        for (w, h, k) in [(300u32, 12u32, 4u32), (150, 6, 8), (90, 8, 2)] {
            let (gw, gh) = (w * k, h * k);
            let noise = noise(gw, gh, 1);
            let mut data = vec![bg; (gw * gh) as usize];
            let rects = [
                (0.1, 0.3, 0.2, 0.5),
                (0.55, 0.6, 0.0, 1.0),
                (0.9, 1.0, 0.7, 0.8),
            ];
            for (x0, x1, y0, y1) in rects {
                let span = |a: f32, b: f32, n: u32| (a * n as f32) as u32..(b * n as f32) as u32;
                for y in span(y0, y1, gh) {
                    for x in span(x0, x1, gw) {
                        data[(y * gw + x) as usize] = noise.row(y)[x as usize];
                    }
                }
            }
            for (i, x) in [0, 1, 255, 256, 257, 611, 1023, gw - 1]
                .into_iter()
                .enumerate()
            {
                let y = (3 * i as u32 + 1) % gh;
                data[(y * gw + x.min(gw - 1)) as usize][i % 4] ^= 1;
            }
            let buf = SampleBuffer::from_vec(gw, gh, 1, data).unwrap();
            for kernel in kernels() {
                let tx = AxisTaps::new(&kernel, k, w).unwrap();
                let ty = AxisTaps::new(&kernel, k, h).unwrap();
                if !fixed::applies(&tx, &ty, k) {
                    continue;
                }
                let want = fixed::model(&buf, k as usize, &tx, &ty);
                for cpu in fixed::Cpu::forms() {
                    let t = fixed::resolve_on(cpu, &buf, k as usize, &tx, &ty);
                    assert!(t == want, "{kernel} {w}x{h} K={k} {cpu:?}");
                }
            }
        }
    }

    #[test]
    fn every_constant_level_stays_constant_under_the_fixed_point_passes() {
        for k in [2u32, 3, 4, 8] {
            for kernel in kernels() {
                for c in 0..=255u8 {
                    let p = [c, 255 - c, c / 3, c.wrapping_mul(7)];
                    let buf = SampleBuffer::filled(13 * k, 9 * k, 1, p);
                    let t = resolve_grid(&buf, k, 13, 9, &kernel, Encoding::Linear).unwrap();
                    assert!(t.pixels().iter().all(|&q| q == p), "{kernel} K={k} c={c}");
                }
            }
        }
    }

    /// Largest per-channel difference between two images.
    fn max_diff(a: &[[u8; 4]], b: &[[u8; 4]]) -> u8 {
        assert_eq!(a.len(), b.len());
        a.iter()
            .flatten()
            .zip(b.iter().flatten())
            .map(|(x, y)| x.abs_diff(*y))
            .max()
            .unwrap_or(0)
    }

    #[test]
    fn fixed_point_vertical_pass_is_within_one_level_of_the_f32_sums() {
        // Noise (every output depends on every tap's rounding) against the
        // f32 loop of the previous resolve, for every filter and K = 2, 3, 4,
        // 8; the i16 path must be the one taken for the wide filters.
        let mut worst = 0;
        for k in [2u32, 3, 4, 8] {
            let (w, h) = (48u32, 20u32);
            let buf = noise(w * k, h * k, 1);
            for kernel in kernels() {
                let ty = AxisTaps::new(&kernel, k, h).unwrap();
                if matches!(kernel, Kernel1d::Lanczos { .. } | Kernel1d::Mitchell { .. }) {
                    assert!(LinearI16::used(&ty, k), "{kernel} K={k}");
                }
                let t = resolve_grid(&buf, k, w, h, &kernel, Encoding::Linear).unwrap();
                let want = naive_grid(&buf, k, w, h, &kernel, Encoding::Linear);
                let d = max_diff(t.pixels(), &want);
                assert!(d <= 1, "{kernel} K={k}: {d}");
                worst = worst.max(d);
            }
            // Constant images of every level stay exactly constant.
            for kernel in kernels() {
                for c in [0u8, 1, 127, 128, 254, 255] {
                    let buf = SampleBuffer::filled(13 * k, 9 * k, 1, [c, 255 - c, c / 3, 255]);
                    let t = resolve_grid(&buf, k, 13, 9, &kernel, Encoding::Linear).unwrap();
                    assert!(
                        t.pixels().iter().all(|&p| p == [c, 255 - c, c / 3, 255]),
                        "{kernel} K={k} c={c}"
                    );
                }
            }
        }
        assert!(worst <= 1);
    }

    /// The same comparison at full size (`cargo test --release -p rasterizer
    /// -- --ignored full_size --nocapture`): prints the largest difference and
    /// the share of bytes that differ, per filter and K.
    #[test]
    #[ignore = "slow: full-size resolves against the f32 loop"]
    fn full_size_fixed_point_difference() {
        for k in [2u32, 4] {
            let (w, h) = (1920u32, 1080u32);
            let buf = noise(w * k, h * k, 1);
            for kernel in kernels() {
                let t = resolve_grid(&buf, k, w, h, &kernel, Encoding::Linear).unwrap();
                let want = naive_grid(&buf, k, w, h, &kernel, Encoding::Linear);
                let d = max_diff(t.pixels(), &want);
                let n = t
                    .pixels()
                    .iter()
                    .flatten()
                    .zip(want.iter().flatten())
                    .filter(|(a, b)| a != b)
                    .count();
                println!(
                    "{kernel} K={k}: max diff {d}, {:.3} % of bytes differ",
                    100.0 * n as f64 / (4 * w * h) as f64
                );
                assert!(d <= 1);
            }
        }
    }

    #[test]
    fn separable_grid_resolve_matches_a_direct_2d_sum() {
        let (w, h, k) = (9u32, 6u32, 3u32);
        let buf = noise(w * k, h * k, 1);
        for kernel in kernels() {
            let t = resolve_grid(&buf, k, w, h, &kernel, Encoding::Linear).unwrap();
            let (tx, ty) = (
                AxisTaps::new(&kernel, k, w).unwrap(),
                AxisTaps::new(&kernel, k, h).unwrap(),
            );
            for y in 0..h as usize {
                for x in 0..w as usize {
                    let (sx, wx) = tx.taps(x);
                    let (sy, wy) = ty.taps(y);
                    let mut v = [0f64; 4];
                    for (j, &b) in wy.iter().enumerate() {
                        for (i, &a) in wx.iter().enumerate() {
                            let p = buf.row((sy + j) as u32)[sx + i];
                            for c in 0..4 {
                                v[c] += f64::from(a) * f64::from(b) * f64::from(p[c]) / 255.0;
                            }
                        }
                    }
                    let want = v.map(|c| (c.clamp(0.0, 1.0) * 255.0).round());
                    let got = t.pixel(x as u32, y as u32);
                    for c in 0..4 {
                        assert!((f64::from(got[c]) - want[c]).abs() <= 1.0, "{kernel}");
                    }
                }
            }
        }
    }

    #[test]
    fn k1_box_is_the_identity_and_box_k_is_the_mean() {
        let buf = noise(13, 8, 1);
        let t = resolve_grid(
            &buf,
            1,
            13,
            8,
            &Kernel1d::Box { radius: 0.5 },
            Encoding::Linear,
        )
        .unwrap();
        assert_eq!(t.pixels(), buf.data());
        let buf = noise(8, 8, 1);
        let t = resolve_grid(
            &buf,
            4,
            2,
            2,
            &Kernel1d::Box { radius: 0.5 },
            Encoding::Linear,
        )
        .unwrap();
        for (oy, ox) in [(0u32, 0u32), (1, 1)] {
            let mut s = [0u32; 4];
            for y in 0..4 {
                for x in 0..4 {
                    let p = buf.row(oy * 4 + y)[(ox * 4 + x) as usize];
                    for c in 0..4 {
                        s[c] += u32::from(p[c]);
                    }
                }
            }
            let want = s.map(|v| (f64::from(v) / 16.0).round_ties_even() as u8);
            let got = t.pixel(ox, oy);
            for c in 0..4 {
                assert!(got[c].abs_diff(want[c]) <= 1, "{got:?} {want:?}");
            }
        }
    }

    #[test]
    fn negative_lobes_clamp_the_output() {
        // K = 2, black left half, white right half. Output pixel 2 sees white
        // samples only at 1.75 and beyond, where Catmull-Rom is negative: the
        // raw result is below 0 and must clamp to 0; pixel 5 overshoots 1.
        let k = Kernel1d::catmull_rom();
        assert!(k.eval(1.75) < 0.0 && k.eval(2.25) == 0.0);
        let mut buf = SampleBuffer::filled(16, 16, 1, [0, 0, 0, 255]);
        for y in 0..16 {
            for x in 8..16 {
                buf.data_mut()[y * 16 + x] = [255; 4];
            }
        }
        let taps = AxisTaps::new(&k, 2, 8).unwrap();
        let (s, w) = taps.taps(2);
        let raw: f32 = w
            .iter()
            .enumerate()
            .filter(|(i, _)| s + i >= 8)
            .map(|(_, &v)| v)
            .sum();
        assert!(raw < 0.0, "{raw}");
        let t = resolve_grid(&buf, 2, 8, 8, &k, Encoding::Linear).unwrap();
        assert_eq!(t.pixel(2, 4)[0], 0);
        assert_eq!(t.pixel(5, 4)[0], 255);
        assert_eq!(t.pixel(0, 4), [0, 0, 0, 255]);
    }

    #[test]
    fn srgb_round_trip_and_linear_light_average() {
        for b in 0..=255u8 {
            let c = f32::from(b) / 255.0;
            let back = (linear_to_srgb(srgb_to_linear(c)) * 255.0).round() as u8;
            assert_eq!(back, b);
        }
        // Half black, half white: linear light gives 0.5 linear = 188 in sRGB.
        let mut buf = SampleBuffer::filled(2, 2, 1, [0, 0, 0, 255]);
        buf.data_mut()[1] = [255; 4];
        buf.data_mut()[3] = [255; 4];
        let box_ = Kernel1d::Box { radius: 0.5 };
        let lin = resolve_grid(&buf, 2, 1, 1, &box_, Encoding::Linear).unwrap();
        let srgb = resolve_grid(&buf, 2, 1, 1, &box_, Encoding::Srgb).unwrap();
        assert_eq!(lin.pixel(0, 0)[0], 128);
        assert_eq!(srgb.pixel(0, 0)[0], 188);
        assert_eq!(srgb.pixel(0, 0)[3], 255);
    }

    #[test]
    fn msaa_resolve_matches_a_direct_gather() {
        let buf = noise(10, 7, 4);
        let offs = crate::positions::MsaaOffsets::standard(4).unwrap();
        for kernel in kernels() {
            let t = resolve_pixels(&buf, offs.as_slice(), &kernel, Encoding::Linear).unwrap();
            for y in 0..7i64 {
                for x in 0..10i64 {
                    let (mut v, mut ws) = ([0f64; 4], 0.0);
                    for dy in -4..=4i64 {
                        for dx in -4..=4i64 {
                            let (nx, ny) = (x + dx, y + dy);
                            if !(0..10).contains(&nx) || !(0..7).contains(&ny) {
                                continue;
                            }
                            for (s, o) in offs.as_slice().iter().enumerate() {
                                let wgt = kernel.eval_f64(dx as f64 + o[0] as f64 / 256.0)
                                    * kernel.eval_f64(dy as f64 + o[1] as f64 / 256.0);
                                let p = buf.data()[(ny as usize * 10 + nx as usize) * 4 + s];
                                for c in 0..4 {
                                    v[c] += wgt * f64::from(p[c]) / 255.0;
                                }
                                ws += wgt;
                            }
                        }
                    }
                    let got = t.pixel(x as u32, y as u32);
                    for c in 0..4 {
                        let want = ((v[c] / ws).clamp(0.0, 1.0) * 255.0).round();
                        assert!(
                            (f64::from(got[c]) - want).abs() <= 1.0,
                            "{kernel} ({x},{y})"
                        );
                    }
                }
            }
        }
        // With the box, each pixel is the mean of its own samples.
        let t = resolve_pixels(
            &buf,
            offs.as_slice(),
            &Kernel1d::Box { radius: 0.5 },
            Encoding::Linear,
        )
        .unwrap();
        let own: u32 = (0..4).map(|s| u32::from(buf.data()[s][0])).sum();
        assert!(u32::from(t.pixel(0, 0)[0]).abs_diff((own + 2) / 4) <= 1);
    }

    #[test]
    fn shape_errors() {
        let buf = SampleBuffer::filled(8, 8, 1, [0; 4]);
        let b = Kernel1d::Box { radius: 0.5 };
        assert!(resolve_grid(&buf, 3, 2, 2, &b, Encoding::Linear).is_err());
        assert!(resolve_pixels(&buf, &[[0, 0], [1, 1]], &b, Encoding::Linear).is_err());
        // A box narrower than MSAA 4's pattern misses every sample.
        let offs = crate::positions::MsaaOffsets::standard(4).unwrap();
        let ms = SampleBuffer::filled(4, 4, 4, [9; 4]);
        let narrow = Kernel1d::Box { radius: 0.1 };
        assert!(matches!(
            resolve_pixels(&ms, offs.as_slice(), &narrow, Encoding::Linear),
            Err(ResolveError::Kernel(KernelError::DegenerateWeights(_)))
        ));
        assert!(matches!(
            resolve_grid(
                &SampleBuffer::filled(4, 4, 1, [9; 4]),
                2,
                2,
                2,
                &narrow,
                Encoding::Linear
            ),
            Err(ResolveError::Kernel(KernelError::DegenerateWeights(_)))
        ));
        let bad = Kernel1d::Box { radius: -1.0 };
        assert!(matches!(
            resolve_grid(&buf, 4, 2, 2, &bad, Encoding::Linear),
            Err(ResolveError::Kernel(_))
        ));
    }
}
