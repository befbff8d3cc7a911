//! Kernel downsampling (Mitchell–Netravali, Lanczos, ...): separable, in linear light.

use core::num::NonZeroU32;

use glam::Vec4;

use super::box_filter::encode_level;
use crate::kernel::Kernel1d;
use crate::level::Level;

/// Source taps and normalised weights of every output texel along one axis.
///
/// Output texel `o` is centred at `c = (o + 1/2) * r` in source texels (`r = inp /
/// out`); source texel `i` (centre `i + 1/2`) gets weight `k((i + 1/2 - c) / r)`, the
/// kernel measured in output texels. Taps beyond the edge are clamped to it (edge
/// texels repeat), and the weights of each output texel are normalised to sum 1.
fn axis_taps(inp: u32, out: u32, k: &Kernel1d) -> Vec<(Vec<u32>, Vec<f32>)> {
    if inp == out {
        return (0..out).map(|o| (vec![o], vec![1.0])).collect();
    }
    let r = f64::from(inp) / f64::from(out);
    let reach = f64::from(k.radius()) * r;
    (0..out)
        .map(|o| {
            let c = (f64::from(o) + 0.5) * r;
            let lo = (c - reach - 0.5).floor() as i64;
            let hi = (c + reach - 0.5).ceil() as i64;
            let offsets: Vec<f32> = (lo..=hi)
                .map(|i| ((i as f64 + 0.5 - c) / r) as f32)
                .collect();
            let idx: Vec<u32> = (lo..=hi)
                .map(|i| i.clamp(0, i64::from(inp) - 1) as u32)
                .collect();
            let mut w = vec![0.0; offsets.len()];
            if k.normalized_weights(&offsets, &mut w).is_err() {
                // No tap inside the support (a kernel narrower than the tap spacing):
                // fall back to the nearest source texel.
                w.fill(0.0);
                let nearest = offsets
                    .iter()
                    .enumerate()
                    .min_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
                    .map_or(0, |(i, _)| i);
                w[nearest] = 1.0;
            }
            (idx, w)
        })
        .collect()
}

/// Level `w x h` from `prev` with kernel `k` (see [`MipFilter::Kernel`](super::MipFilter::Kernel)).
#[must_use]
pub fn resample_downsample(prev: &Level, w: NonZeroU32, h: NonZeroU32, k: &Kernel1d) -> Level {
    let (pw, ph) = (prev.width(), prev.height());
    let (ow, oh) = (w.get(), h.get());
    let tx = axis_taps(pw, ow, k);
    let ty = axis_taps(ph, oh, k);
    // Horizontal pass: ow x ph, linear light.
    let mut mid = Vec::with_capacity(ow as usize * ph as usize);
    for y in 0..ph {
        for (idx, wt) in &tx {
            let mut acc = Vec4::ZERO;
            for (&i, &wi) in idx.iter().zip(wt) {
                acc += prev.texel_linear(i, y) * wi;
            }
            mid.push(acc);
        }
    }
    // Vertical pass.
    let mut lin = Vec::with_capacity(ow as usize * oh as usize);
    for (idx, wt) in &ty {
        for x in 0..ow as usize {
            let mut acc = Vec4::ZERO;
            for (&j, &wj) in idx.iter().zip(wt) {
                acc += mid[j as usize * ow as usize + x] * wj;
            }
            lin.push(acc);
        }
    }
    Level::new(w, h, prev.format(), encode_level(&lin, prev.format()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn taps_are_normalised_and_symmetric() {
        for k in [
            Kernel1d::mitchell_default(),
            Kernel1d::Lanczos { a: 3 },
            Kernel1d::catmull_rom(),
        ] {
            for inp in [2u32, 3, 7, 16, 33] {
                let out = inp / 2;
                let taps = axis_taps(inp, out, &k);
                assert_eq!(taps.len(), out as usize);
                for (idx, w) in &taps {
                    let s: f32 = w.iter().sum();
                    assert!((s - 1.0).abs() < 1e-5, "{k:?} {inp}: {s}");
                    assert!(idx.iter().all(|&i| i < inp));
                }
            }
            // 16 -> 8: output 0's weights mirror output 7's (edge clamping is symmetric).
            let taps = axis_taps(16, 8, &k);
            let (w0, w7) = (&taps[0].1, &taps[7].1);
            assert_eq!(w0.len(), w7.len());
            for (a, b) in w0.iter().zip(w7.iter().rev()) {
                assert!((a - b).abs() < 1e-6);
            }
        }
    }
}
