//! The resolve: reconstruct output pixels from a sample buffer with a 1-D
//! reconstruction kernel ([`texunit::kernel::Kernel1d`]) used as a tensor
//! product `k(x)·k(y)`.
//!
//! * Supersampled grids ([`resolve_grid`]) are filtered separably: each sample
//!   row is filtered horizontally into f32, then output rows combine those
//!   vertically. Sample `s` of an axis sits at `s + ½` sample units and output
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
/// `weights[offset[o]..offset[o] + len[o]]` (normalised, summing to 1).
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
        for o in 0..n_out {
            let centre = (f64::from(o) + 0.5) * kf;
            let lo = ((centre - r * kf - 0.5).floor() as i64).max(0);
            let hi = ((centre + r * kf - 0.5).ceil() as i64).min(n_in - 1);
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
        self.weights.len()
    }
}

/// Per-frame choice of how sample bytes are turned into filter-space values
/// (monomorphised: no per-sample branch).
trait RowDecode: Sync {
    /// `acc[i] += w · value(bytes[i])` for a flattened RGBA row.
    fn add_row(&self, acc: &mut [f32], bytes: &[u8], w: f32);

    /// One sample in filter space (before [`Self::finish`]'s scaling).
    fn get(&self, p: [u8; 4]) -> Vec4;

    /// Four rows at once (one pass over `acc` instead of four).
    fn add_rows4(&self, acc: &mut [f32], rows: [&[u8]; 4], w: [f32; 4]) {
        for (r, wi) in rows.into_iter().zip(w) {
            self.add_row(acc, r, wi);
        }
    }
    /// Filter-space RGBA → output bytes (clamped, rounded).
    fn finish(&self, v: Vec4) -> [u8; 4];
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

    #[inline]
    fn add_row(&self, acc: &mut [f32], bytes: &[u8], w: f32) {
        // One fused multiply-add per value (a single instruction on the
        // x86-64-v3 target); the result is the same on every thread.
        for (a, &b) in acc.iter_mut().zip(bytes) {
            *a = f32::from(b).mul_add(w, *a);
        }
    }

    /// The vertical pass is bound by loads and stores of `acc`: taking four
    /// rows per pass cuts that traffic by four (the sum order per value stays
    /// fixed, so results do not depend on threads).
    #[inline]
    fn add_rows4(&self, acc: &mut [f32], rows: [&[u8]; 4], w: [f32; 4]) {
        let n = acc.len();
        let (r0, r1, r2, r3) = (&rows[0][..n], &rows[1][..n], &rows[2][..n], &rows[3][..n]);
        for i in 0..n {
            let mut a = acc[i];
            a = f32::from(r0[i]).mul_add(w[0], a);
            a = f32::from(r1[i]).mul_add(w[1], a);
            a = f32::from(r2[i]).mul_add(w[2], a);
            a = f32::from(r3[i]).mul_add(w[3], a);
            acc[i] = a;
        }
    }

    #[inline]
    fn finish(&self, v: Vec4) -> [u8; 4] {
        to_rgba8(v / 255.0)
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
    fn add_row(&self, acc: &mut [f32], bytes: &[u8], w: f32) {
        for (a4, b4) in acc.chunks_exact_mut(4).zip(bytes.chunks_exact(4)) {
            a4[0] += w * self.0.rgb[b4[0] as usize];
            a4[1] += w * self.0.rgb[b4[1] as usize];
            a4[2] += w * self.0.rgb[b4[2] as usize];
            a4[3] += w * self.0.alpha[b4[3] as usize];
        }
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
/// sample bytes into one f32 row of `K·out_w` RGBA values (a streaming
/// multiply-add), then the horizontal taps reduce that row to `out_w` pixels.
/// Consecutive output rows share most of their sample rows, so a task takes
/// several rows and the shared rows stay in cache: the sample buffer is read
/// from memory about once.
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
    let pixels = match encoding {
        Encoding::Linear => grid_rows(buf, out_w, out_h, &tx, &ty, &LinearBytes),
        Encoding::Srgb => grid_rows(
            buf,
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
    out_w: u32,
    out_h: u32,
    tx: &AxisTaps,
    ty: &AxisTaps,
    decode: &D,
) -> Vec<[u8; 4]> {
    let w = out_w as usize;
    let sw = buf.width() as usize;
    let mut pixels = vec![[0u8; 4]; w * out_h as usize];
    pixels
        .par_chunks_mut(w * ROWS_PER_TASK)
        .enumerate()
        .for_each_init(
            || vec![0f32; sw * 4],
            |acc, (ci, out)| {
                for (j, orow) in out.chunks_exact_mut(w).enumerate() {
                    let (s, wy) = ty.taps(ci * ROWS_PER_TASK + j);
                    acc.fill(0.0);
                    let row = |i: usize| buf.row((s + i) as u32).as_flattened();
                    let mut quads = wy.chunks_exact(4);
                    for (q, c) in quads.by_ref().enumerate() {
                        let i = 4 * q;
                        let rows = [row(i), row(i + 1), row(i + 2), row(i + 3)];
                        decode.add_rows4(acc, rows, [c[0], c[1], c[2], c[3]]);
                    }
                    let done = wy.len() - quads.remainder().len();
                    for (i, &wi) in quads.remainder().iter().enumerate() {
                        decode.add_row(acc, row(done + i), wi);
                    }
                    let t = tx.width();
                    for (x, o) in orow.iter_mut().enumerate() {
                        let (sx, wx) = tx.padded(x);
                        let src = &acc[4 * sx..4 * (sx + t)];
                        let mut sum = Vec4::ZERO;
                        for (c, &wi) in src.chunks_exact(4).zip(wx) {
                            sum = Vec4::from_slice(c).mul_add(Vec4::splat(wi), sum);
                        }
                        *o = decode.finish(sum);
                    }
                }
            },
        );
    pixels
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
    pixels.par_chunks_mut(w).enumerate().for_each_init(
        || (vec![Vec4::ZERO; w], vec![Vec4::ZERO; w], vec![0f32; w]),
        |(v, acc, wsum), (y, orow)| {
            let y = y as i64;
            acc.fill(Vec4::ZERO);
            wsum.fill(0.0);
            for s in 0..n {
                let (px, py) = (&tx[s], &ty[s]);
                // Vertical: v[x] = Σ_dy k(dy + oy)·sample(x, y + dy, s).
                v.fill(Vec4::ZERO);
                let mut wy = 0.0;
                for j in py.valid(y, hi) {
                    let row = buf.row((y + py.first + j as i64) as u32);
                    let kw = py.w[j];
                    wy += kw;
                    for (vx, cell) in v.iter_mut().zip(row.chunks_exact(n)) {
                        *vx = decode.get(cell[s]).mul_add(Vec4::splat(kw), *vx);
                    }
                }
                // Horizontal: acc[x] += Σ_dx k(dx + ox)·v[x + dx]. Interior
                // outputs (every tap inside the row) skip the range clamps.
                let len = px.w.len() as i64;
                let (lo, hi_x) = (
                    (-px.first).clamp(0, wi),
                    (wi - px.first - len + 1).clamp(0, wi),
                );
                let full: f32 = px.w.iter().sum();
                let hi_x = hi_x.max(lo);
                for x in (0..lo).chain(hi_x..wi) {
                    let base = (x + px.first) as usize;
                    let (mut sum, mut wx) = (Vec4::ZERO, 0.0);
                    for i in px.valid(x, wi) {
                        sum = v[base + i].mul_add(Vec4::splat(px.w[i]), sum);
                        wx += px.w[i];
                    }
                    acc[x as usize] += sum;
                    wsum[x as usize] += wx * wy;
                }
                for x in lo..hi_x {
                    let base = (x + px.first) as usize;
                    let mut sum = Vec4::ZERO;
                    for (&vv, &k) in v[base..base + px.w.len()].iter().zip(&px.w) {
                        sum = vv.mul_add(Vec4::splat(k), sum);
                    }
                    acc[x as usize] += sum;
                    wsum[x as usize] += full * wy;
                }
            }
            // Interior sums are > 0 (checked above); a border pixel keeps at
            // least its own samples' weights, so this is a guard, not a path.
            for ((o, &a), &ws) in orow.iter_mut().zip(acc.iter()).zip(wsum.iter()) {
                *o = decode.finish(if ws > 0.0 { a / ws } else { Vec4::ZERO });
            }
        },
    );
    pixels
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kernels() -> Vec<Kernel1d> {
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
