//! Bilinear filtering: weighted blend of the 2x2 texels around
//! `(u - 0.5, v - 0.5)`, four texel fetches.

use glam::Vec4;

use crate::address::Axis;
use crate::counters::Counters;
use crate::filter::taps::linear_taps;
use crate::filter::texel4::{fast_path, linear4, linear4_quad, LevelView, TapParams};
use crate::filter::Kernel;
use crate::lanes::{floor4, floor_fast, wrap4};
use crate::sampler::{clamp_sub_texel_bits, Filter, Sampler, Wrap};
use crate::texture::Texture;
use crate::unorm::{texel_to_vec4_raw, UNORM8_SCALE};

/// Bilinear kernel (Vulkan `VK_FILTER_LINEAR` at level 0), 4 fetches per lookup.
///
/// With `i0 = floor(u - 0.5)`, `alpha = floor(frac(u - 0.5) * 2^bits) / 2^bits`
/// (same for `v`, `j0`, `beta`) the result is
/// `sum (w_i * w_j * texel(i, j)) / 255` with weights `(1 - alpha, alpha)` and
/// `(1 - beta, beta)` on `i0, i0 + 1` and `j0, j0 + 1` (wrapped per axis).
///
/// # Exactness
///
/// Weights are kept as integers (`0..=2^bits`, `bits <= 8`), so every product
/// and partial sum is an integer below `2^24` and exact in `f32`; the single
/// final division makes the result the correctly rounded value of the exact
/// weighted average. In particular a constant texture, or a texel centre,
/// gives exactly `byte as f32 / 255.0`, and the weights sum to exactly 1.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct BilinearKernel;

impl Kernel for BilinearKernel {
    const FETCHES: u64 = 4;
    const FILTER: Filter = Filter::Linear;

    #[inline]
    fn sample(
        tex: &Texture,
        wrap_s: Wrap,
        wrap_t: Wrap,
        sub_texel_bits: u8,
        s: f32,
        t: f32,
    ) -> Vec4 {
        let bits = clamp_sub_texel_bits(sub_texel_bits);
        let one = 1u32 << bits;
        let (axis_s, axis_t) = (tex.axis_s(), tex.axis_t());

        let tu = linear_taps(s * axis_s.size_f32(), bits);
        let tv = linear_taps(t * axis_t.size_f32(), bits);
        let x0 = axis_s.wrap(wrap_s, tu.i0);
        let x1 = axis_s.wrap(wrap_s, tu.i0.saturating_add(1));
        let y0 = axis_t.wrap(wrap_t, tv.i0);
        let y1 = axis_t.wrap(wrap_t, tv.i0.saturating_add(1));

        // Integer-valued weights; a0 + a1 == b0 + b1 == 2^bits.
        let (a0, a1) = ((one - tu.alpha) as f32, tu.alpha as f32);
        let (b0, b1) = ((one - tv.alpha) as f32, tv.alpha as f32);

        let row0 =
            texel_to_vec4_raw(tex.fetch(x0, y0)) * a0 + texel_to_vec4_raw(tex.fetch(x1, y0)) * a1;
        let row1 =
            texel_to_vec4_raw(tex.fetch(x0, y1)) * a0 + texel_to_vec4_raw(tex.fetch(x1, y1)) * a1;
        let sum = row0 * b0 + row1 * b1;
        // 255 * 2^(2 bits) <= 255 * 2^16 is exact.
        sum / (UNORM8_SCALE * (one * one) as f32)
    }

    #[inline]
    fn sample4<C: Counters>(
        tex: &Texture,
        sampler: &Sampler,
        s: [f32; 4],
        t: [f32; 4],
        mask: u8,
        counters: &mut C,
    ) -> [Vec4; 4] {
        if !fast_path(tex, sampler) {
            return linear4(tex.base(), 0, sampler, s.into(), t.into(), mask, counters);
        }
        // The four-lane UNORM8 taps: the same exact integer sums and one division
        // per channel, so bit-identical to the per-lane `row0 b0 + row1 b1` blend.
        let p = TapParams::new(sampler);
        linear4_quad(
            &LevelView::of(tex.base(), 0, &p),
            &p,
            sampler,
            (Vec4::from(s), Vec4::from(t), mask),
            counters,
        )
        .to_lanes(mask)
    }
}

/// The two wrapped taps and the integer weight `alpha` (in units of `2^-bits`) of
/// four lanes along one axis: `i0 = floor(u - 0.5)`, `alpha = frac(u - 0.5)` truncated
/// to `bits`, computed exactly as [`linear_taps`] does (the half-texel offset is
/// applied in units of `2^-(bits+1)`, so `u - 0.5` is never rounded).
#[inline(always)]
pub(crate) fn taps4(axis: Axis, wrap: Wrap, st: Vec4, bits: u32) -> ([u32; 4], [u32; 4], [f32; 4]) {
    let unit = (1u32 << (bits + 1)) as f32;
    let half = (1u32 << bits) as f32;
    // `fixed = floor(x) - 2^bits` is not formed: past 2^24 that difference can fall into
    // the next binade as an odd multiple of its spacing and round. Instead
    // `floor(x) = q · unit + r` (`q = floor(floor(x) / unit)`, `r` in `[0, unit)`), all
    // exact for `|floor(x)| < 2^(25 + bits)` (`q · unit` is a multiple of `unit` below
    // `2^24 · unit`, `r` a small integer), and `fixed = (q - 1) · unit + (r + 2^bits)`
    // when `r < 2^bits`, else `q · unit + (r - 2^bits)`.
    let f = floor4(st * axis.size_f32() * unit);
    let q = floor_fast(f * (1.0 / unit));
    let r = f - q * unit;
    let below = r.cmplt(Vec4::splat(half));
    let i0 = q - Vec4::select(below, Vec4::ONE, Vec4::ZERO);
    let frac = r - half + Vec4::select(below, Vec4::splat(unit), Vec4::ZERO);
    let alpha = floor_fast(frac * 0.5);
    (
        wrap4(axis, wrap, i0),
        wrap4(axis, wrap, i0 + Vec4::ONE),
        alpha.to_array(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::unorm::texel_to_vec4;

    const WRAPS: [Wrap; 2] = [Wrap::Repeat, Wrap::ClampToEdge];

    /// `taps4` against the scalar `linear_taps` (exact, in `i64`) where the fixed-point
    /// coordinate lies near `±2^k`, where `floor(x) - 2^bits` in `f32` would round: the
    /// same wrapped indices and weights, every wrap without border, 0 to 8 bits, up to
    /// the `2^(25 + bits)` of its exact range (beyond the AVX2 taps' `2^(22 + bits)`).
    #[test]
    fn taps4_is_exact_at_binade_edges() {
        for size in [1u32, 4, 7, 1024] {
            let axis = crate::address::Axis::new(core::num::NonZeroU32::new(size).unwrap());
            for bits in 0..=8u32 {
                let unit = (2u32 << bits) as f32;
                for k in 20..=(24 + bits).min(31) {
                    for j in -300i64..300 {
                        for sign in [-1.0f32, 1.0] {
                            let x = sign * ((1i64 << k) + j) as f32;
                            let st = Vec4::splat(x / (size as f32 * unit));
                            for wrap in [Wrap::Repeat, Wrap::ClampToEdge, Wrap::MirroredRepeat] {
                                let (x0, x1, a) = taps4(axis, wrap, st, bits);
                                let t = linear_taps(st.x * axis.size_f32(), bits as u8);
                                let want = (
                                    axis.wrap(wrap, t.i0),
                                    axis.wrap(wrap, t.i0.saturating_add(1)),
                                );
                                assert_eq!((x0[0], x1[0]), want, "{x} {size} {bits} {wrap:?}");
                                assert_eq!(a[0], t.alpha as f32, "{x} {size} {bits}");
                            }
                        }
                    }
                }
            }
        }
    }

    /// Every texel distinct.
    fn tex(w: u32, h: u32) -> Texture {
        Texture::from_fn(w, h, |x, y| {
            [
                (x * 20) as u8,
                (y * 30) as u8,
                (x * 7 + y * 11) as u8,
                255 - x as u8,
            ]
        })
        .unwrap()
    }

    fn sample(tex: &Texture, wrap: Wrap, bits: u8, s: f32, t: f32) -> Vec4 {
        BilinearKernel::sample(tex, wrap, wrap, bits, s, t)
    }

    /// Correctly rounded `(a + b) / 510` per channel: the exact average of two texels.
    fn average(a: [u8; 4], b: [u8; 4]) -> Vec4 {
        Vec4::from_array(core::array::from_fn(|c| {
            (f32::from(a[c]) + f32::from(b[c])) / 510.0
        }))
    }

    #[test]
    fn texel_centres_return_the_texel_exactly() {
        for (w, h) in [(4u32, 4u32), (8, 2), (16, 1), (1, 1)] {
            let tex = tex(w, h);
            for wrap in WRAPS {
                for bits in [0u8, 1, 4, 8] {
                    for y in 0..h {
                        for x in 0..w {
                            let s = (x as f32 + 0.5) / w as f32;
                            let t = (y as f32 + 0.5) / h as f32;
                            let got = sample(&tex, wrap, bits, s, t);
                            assert_eq!(got, texel_to_vec4(tex.texel(x, y)), "({x}, {y}) {wrap:?}");
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn halfway_between_texels_is_the_average() {
        let tex = tex(8, 4);
        let t = 2.5 / 4.0; // row 2 centre
        for wrap in WRAPS {
            for i in 0..7u32 {
                let s = (i + 1) as f32 / 8.0; // the edge between texels i and i + 1
                let want = average(tex.texel(i, 2), tex.texel(i + 1, 2));
                assert_eq!(sample(&tex, wrap, 8, s, t), want, "i = {i}");
            }
        }
        // Vertically too.
        let s = 3.5 / 8.0;
        for j in 0..3u32 {
            let t = (j + 1) as f32 / 4.0;
            let want = average(tex.texel(3, j), tex.texel(3, j + 1));
            assert_eq!(sample(&tex, Wrap::Repeat, 8, s, t), want);
        }
    }

    #[test]
    fn edge_behaviour_at_s_zero() {
        for (w, h) in [(8u32, 4u32), (5, 3)] {
            let tex = tex(w, h);
            let t = 1.5 / h as f32; // row 1 centre (exact enough: only alpha along s matters)
            let row = tex
                .axis_t()
                .wrap(Wrap::Repeat, crate::address::floor_to_i64(t * h as f32));
            assert_eq!(row, 1);
            // Clamp to edge: texel 0 exactly.
            let got = sample(&tex, Wrap::ClampToEdge, 8, 0.0, t);
            assert_eq!(got, texel_to_vec4(tex.texel(0, 1)));
            // Repeat: texels w - 1 and 0 equally.
            let got = BilinearKernel::sample(&tex, Wrap::Repeat, Wrap::ClampToEdge, 8, 0.0, t);
            assert_eq!(got, average(tex.texel(w - 1, 1), tex.texel(0, 1)));
            // Same at s = 1 (the right edge).
            let got = sample(&tex, Wrap::ClampToEdge, 8, 1.0, t);
            assert_eq!(got, texel_to_vec4(tex.texel(w - 1, 1)));
            let got = BilinearKernel::sample(&tex, Wrap::Repeat, Wrap::ClampToEdge, 8, 1.0, t);
            assert_eq!(got, average(tex.texel(w - 1, 1), tex.texel(0, 1)));
        }
    }

    #[test]
    fn corner_blends_four_texels_equally() {
        let tex = tex(4, 4);
        // (s, t) = (0.5, 0.5) is the shared corner of texels (1..=2, 1..=2).
        let got = sample(&tex, Wrap::Repeat, 8, 0.5, 0.5);
        let want = Vec4::from_array(core::array::from_fn(|c| {
            let sum: u32 = [(1, 1), (2, 1), (1, 2), (2, 2)]
                .iter()
                .map(|&(x, y)| u32::from(tex.texel(x, y)[c]))
                .sum();
            sum as f32 / 1020.0
        }));
        assert_eq!(got, want);
        // Repeat corner at the origin mixes the four corner texels.
        let got = sample(&tex, Wrap::Repeat, 8, 0.0, 0.0);
        let want = Vec4::from_array(core::array::from_fn(|c| {
            let sum: u32 = [(3, 3), (0, 3), (3, 0), (0, 0)]
                .iter()
                .map(|&(x, y)| u32::from(tex.texel(x, y)[c]))
                .sum();
            sum as f32 / 1020.0
        }));
        assert_eq!(got, want);
    }

    #[test]
    fn linear_ramp_closed_form() {
        // Texel x holds 10 * x in R; along a row the filter is linear in
        // alpha: R = 10 * (256 * i0 + alpha) / (255 * 256).
        let tex = Texture::from_fn(16, 1, |x, _| [(10 * x) as u8, 0, 0, 255]).unwrap();
        for i0 in 0..15u32 {
            for alpha in 0..256u32 {
                let u = i0 as f32 + 0.5 + alpha as f32 / 256.0;
                let got = sample(&tex, Wrap::ClampToEdge, 8, u / 16.0, 0.5);
                let want = (10 * (256 * i0 + alpha)) as f32 / (255.0 * 256.0);
                assert_eq!(got.x, want, "i0 {i0} alpha {alpha}");
                assert_eq!(got.w, 1.0);
            }
        }
    }

    #[test]
    fn alpha_truncation_with_one_bit() {
        let tex = Texture::from_fn(8, 1, |x, _| [(x * 30) as u8, 0, 0, 255]).unwrap();
        for i in 0..7u32 {
            for (frac, half) in [
                (0.0, false),
                (0.3, false),
                (0.49, false),
                (0.5, true),
                (0.7, true),
                (0.99, true),
            ] {
                let s = (i as f32 + 0.5 + frac) / 8.0;
                let got = sample(&tex, Wrap::Repeat, 1, s, 0.5);
                let want = if half {
                    average(tex.texel(i, 0), tex.texel(i + 1, 0))
                } else {
                    texel_to_vec4(tex.texel(i, 0))
                };
                assert_eq!(got, want, "i {i} frac {frac}");
            }
            // With 0 bits alpha is always 0: nearest of floor(u - 0.5).
            let s = (i as f32 + 0.5 + 0.9) / 8.0;
            assert_eq!(
                sample(&tex, Wrap::Repeat, 0, s, 0.5),
                texel_to_vec4(tex.texel(i, 0))
            );
        }
    }

    #[test]
    fn constant_texture_is_exact_everywhere() {
        let mut rng = 0x2545_f491_4f6c_dd1du64;
        let mut next = move || {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            rng
        };
        for c in [
            [0u8, 0, 0, 0],
            [255, 255, 255, 255],
            [37, 128, 254, 9],
            [1, 3, 77, 200],
        ] {
            let want = texel_to_vec4(c);
            for (w, h) in [(1u32, 1u32), (4, 4), (5, 3), (64, 17)] {
                let tex = Texture::from_fn(w, h, |_, _| c).unwrap();
                for _ in 0..2000 {
                    let r = next();
                    let s = (r as u32) as f32 / 2.0f32.powi(28) - 8.0;
                    let t = (r >> 32) as u32 as f32 / 2.0f32.powi(28) - 8.0;
                    for wrap in WRAPS {
                        for bits in [0u8, 3, 8, 255] {
                            assert_eq!(sample(&tex, wrap, bits, s, t), want, "s {s} t {t}");
                        }
                    }
                }
                for wrap in WRAPS {
                    for s in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY, 1e30, -1e30, 1e6] {
                        assert_eq!(sample(&tex, wrap, 8, s, s), want);
                    }
                }
            }
        }
    }

    #[test]
    fn huge_and_nan_coordinates() {
        for (w, h) in [(8u32, 4u32), (5, 3), (32768, 1)] {
            let tex = tex(w, h);
            for wrap in WRAPS {
                // NaN behaves like 0.0.
                assert_eq!(
                    sample(&tex, wrap, 8, f32::NAN, f32::NAN),
                    sample(&tex, wrap, 8, 0.0, 0.0)
                );
                for s in [
                    1e6f32,
                    -1e6,
                    1e30,
                    -1e30,
                    f32::INFINITY,
                    f32::NEG_INFINITY,
                    f32::MAX,
                ] {
                    let v = sample(&tex, wrap, 8, s, s);
                    assert!(v.is_finite() && v.cmpge(Vec4::ZERO).all() && v.cmple(Vec4::ONE).all());
                }
            }
            // Integer s = ±1e6 repeats exactly to s = 0.
            let at0 = sample(&tex, Wrap::Repeat, 8, 0.0, 0.0);
            assert_eq!(sample(&tex, Wrap::Repeat, 8, 1e6, 1e6), at0);
            assert_eq!(sample(&tex, Wrap::Repeat, 8, -1e6, -1e6), at0);
            // Clamped far away: the corner texels.
            assert_eq!(
                sample(&tex, Wrap::ClampToEdge, 8, -1e6, -1e6),
                texel_to_vec4(tex.texel(0, 0))
            );
            assert_eq!(
                sample(&tex, Wrap::ClampToEdge, 8, 1e6, 1e6),
                texel_to_vec4(tex.texel(w - 1, h - 1))
            );
        }
    }
}
