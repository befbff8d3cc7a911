//! The box downsampling filter (the default, and Mesa's `glGenerateMipmap`).

use core::num::NonZeroU32;

use glam::Vec4;

use crate::format::{encode_srgb8, Format};
use crate::level::{Level, Texels};
use crate::unorm::encode_unorm8;

/// Mesa's 8-bit 2x2 average: `h(h(a, b), h(c, d))`, `h(p, q) = (p + q + 1) >> 1`
/// (measured bit for bit against llvmpipe; the symmetric `(a + b + c + d + 2) >> 2`
/// differs by up to 2 from level 6 on).
#[inline]
#[must_use]
pub const fn mesa_average(a: u8, b: u8, c: u8, d: u8) -> u8 {
    const fn h(p: u8, q: u8) -> u8 {
        ((p as u16 + q as u16 + 1) >> 1) as u8
    }
    h(h(a, b), h(c, d))
}

/// The source texels and weights along one axis for output texel `o` of a level
/// `out` texels wide made from `inp` texels: the exact overlap of the output texel's
/// footprint `[o, o + 1) * inp / out` with each source texel.
///
/// `inp == 2 out` gives the two texels `2o, 2o + 1` with weight 1/2; `inp == 1`
/// gives texel 0; odd `inp` gives three texels.
fn box_taps(o: u32, inp: u32, out: u32) -> ([u32; 3], [f64; 3], usize) {
    if inp == 1 {
        return ([0; 3], [1.0, 0.0, 0.0], 1);
    }
    let scale = f64::from(inp) / f64::from(out);
    let (lo, hi) = (f64::from(o) * scale, f64::from(o + 1) * scale);
    let mut idx = [0; 3];
    let mut w = [0.0; 3];
    let mut n = 0;
    let mut i = lo.floor() as u32;
    while f64::from(i) < hi && n < 3 {
        let overlap = hi.min(f64::from(i + 1)) - lo.max(f64::from(i));
        if overlap > 0.0 {
            idx[n] = i.min(inp - 1);
            w[n] = overlap / scale;
            n += 1;
        }
        i += 1;
    }
    (idx, w, n)
}

/// Level `w x h` from `prev` with the box filter (see [`MipFilter::Box`](super::MipFilter::Box)).
#[must_use]
pub fn box_downsample(prev: &Level, w: NonZeroU32, h: NonZeroU32) -> Level {
    let (pw, ph) = (prev.width(), prev.height());
    let (ow, oh) = (w.get(), h.get());
    let mesa = prev.format() == Format::Rgba8Unorm
        && (pw == 1 || pw == 2 * ow)
        && (ph == 1 || ph == 2 * oh);
    let n = ow as usize * oh as usize * 4;
    let texels = match (prev.texels(), mesa) {
        (Texels::Bytes(src), true) => {
            let mut out = Vec::with_capacity(n);
            for y in 0..oh {
                let (y0, y1) = if ph == 1 { (0, 0) } else { (2 * y, 2 * y + 1) };
                for x in 0..ow {
                    let (x0, x1) = if pw == 1 { (0, 0) } else { (2 * x, 2 * x + 1) };
                    let a = Level::fetch_bytes(src, pw, x0, y0);
                    let b = Level::fetch_bytes(src, pw, x1, y0);
                    let c = Level::fetch_bytes(src, pw, x0, y1);
                    let d = Level::fetch_bytes(src, pw, x1, y1);
                    for ch in 0..4 {
                        out.push(mesa_average(a[ch], b[ch], c[ch], d[ch]));
                    }
                }
            }
            Texels::Bytes(out.into_boxed_slice())
        }
        _ => {
            // Exact area weights in f64, in linear light.
            let mut lin = Vec::with_capacity(n);
            for y in 0..oh {
                let (yi, yw, yn) = box_taps(y, ph, oh);
                for x in 0..ow {
                    let (xi, xw, xn) = box_taps(x, pw, ow);
                    let mut acc = glam::DVec4::ZERO;
                    for j in 0..yn {
                        for i in 0..xn {
                            let t = prev.texel_linear(xi[i], yi[j]).as_dvec4();
                            acc += t * (xw[i] * yw[j]);
                        }
                    }
                    lin.push(acc.as_vec4());
                }
            }
            encode_level(&lin, prev.format())
        }
    };
    Level::new(w, h, prev.format(), texels)
}

/// Stores linear texels in `format` (8-bit: rounded to nearest, clamped).
pub(crate) fn encode_level(lin: &[Vec4], format: Format) -> Texels {
    match format {
        Format::Rgba8Unorm => Texels::Bytes(
            lin.iter()
                .flat_map(|c| c.to_array().map(encode_unorm8))
                .collect(),
        ),
        Format::Rgba8Srgb => Texels::Bytes(
            lin.iter()
                .flat_map(|c| {
                    [
                        encode_srgb8(c.x),
                        encode_srgb8(c.y),
                        encode_srgb8(c.z),
                        encode_unorm8(c.w),
                    ]
                })
                .collect(),
        ),
        Format::Rgba32Float => Texels::Floats(lin.iter().flat_map(|c| c.to_array()).collect()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mesa_average_closed_forms() {
        assert_eq!(mesa_average(0, 0, 0, 0), 0);
        assert_eq!(mesa_average(255, 255, 255, 255), 255);
        // h(0, 1) = 1, h(0, 0) = 0, h(1, 0) = 1: biased up, unlike (0+1+0+0+2)>>2 = 0.
        assert_eq!(mesa_average(0, 1, 0, 0), 1);
        assert_eq!(mesa_average(10, 20, 30, 40), 25);
        // h(1, 2) = 2, h(3, 4) = 4, h(2, 4) = 3.
        assert_eq!(mesa_average(1, 2, 3, 4), 3);
        // h(0, 0) = 0, h(0, 1) = 1, h(0, 1) = 1, where (0 + 0 + 0 + 1 + 2) >> 2 = 0.
        assert_eq!(mesa_average(0, 0, 0, 1), 1);
    }

    #[test]
    fn box_taps_cover_exactly_once() {
        for inp in 1..40u32 {
            let out = (inp / 2).max(1);
            let mut total = vec![0.0f64; inp as usize];
            for o in 0..out {
                let (idx, w, n) = box_taps(o, inp, out);
                let s: f64 = w[..n].iter().sum();
                assert!((s - 1.0).abs() < 1e-12, "inp {inp} o {o}: {s}");
                for k in 0..n {
                    total[idx[k] as usize] += w[k] * f64::from(inp) / f64::from(out);
                }
            }
            if inp > 1 {
                // Every source texel contributes exactly its area once.
                for (i, t) in total.iter().enumerate() {
                    assert!((t - 1.0).abs() < 1e-12, "inp {inp} texel {i}: {t}");
                }
            }
        }
        // 5 -> 2: [0, 2.5) and [2.5, 5): weights 0.4 0.4 0.2 / 0.2 0.4 0.4.
        let (idx, w, n) = box_taps(0, 5, 2);
        assert_eq!((n, idx), (3, [0, 1, 2]));
        assert!((w[0] - 0.4).abs() < 1e-12 && (w[2] - 0.2).abs() < 1e-12);
        let (idx, w, n) = box_taps(1, 5, 2);
        assert_eq!((n, idx), (3, [2, 3, 4]));
        assert!((w[0] - 0.2).abs() < 1e-12 && (w[1] - 0.4).abs() < 1e-12);
    }
}
