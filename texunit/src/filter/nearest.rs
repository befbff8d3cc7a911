//! Nearest filtering: `i = floor(u)`, `j = floor(v)`, one texel fetch.

use glam::Vec4;

use crate::address::{floor_to_i64, Axis};
use crate::counters::Counters;
use crate::filter::texel4::{fast_path, nearest4};
use crate::filter::Kernel;
use crate::lanes::{floor4, for_live_lanes, wrap4};
use crate::level::Level;
use crate::sampler::{Filter, Sampler, Wrap};
use crate::texture::Texture;
use crate::unorm::texel_to_vec4;

/// Nearest-texel kernel (Vulkan `VK_FILTER_NEAREST`), 1 fetch per lookup.
///
/// The result is exactly `byte as f32 / 255.0` per channel.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct NearestKernel;

/// The wrapped nearest texel index along `axis` for normalized coordinate `s`:
/// `wrap(floor(s * size))`. NaN addresses like `0.0`.
#[inline]
#[must_use]
pub fn nearest_index(axis: Axis, wrap: Wrap, s: f32) -> u32 {
    axis.wrap(wrap, floor_to_i64(s * axis.size_f32()))
}

impl Kernel for NearestKernel {
    const FETCHES: u64 = 1;
    const FILTER: Filter = Filter::Nearest;

    #[inline]
    fn sample(
        tex: &Texture,
        wrap_s: Wrap,
        wrap_t: Wrap,
        _sub_texel_bits: u8,
        s: f32,
        t: f32,
    ) -> Vec4 {
        let x = nearest_index(tex.axis_s(), wrap_s, s);
        let y = nearest_index(tex.axis_t(), wrap_t, t);
        texel_to_vec4(tex.fetch(x, y))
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
        let Some(bytes) = tex.base().bytes().filter(|_| fast_path(tex, sampler)) else {
            return nearest4(tex.base(), 0, sampler, s.into(), t.into(), mask, counters);
        };
        let (ax, ay) = (tex.axis_s(), tex.axis_t());
        let x = wrap4(ax, sampler.wrap_s, floor4(Vec4::from(s) * ax.size_f32()));
        let y = wrap4(ay, sampler.wrap_t, floor4(Vec4::from(t) * ay.size_f32()));
        for_live_lanes(mask, |i| {
            counters.texel(0, x[i], y[i]);
            texel_to_vec4(Level::fetch_bytes(bytes, ax.size(), x[i], y[i]))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::unorm::encode_unorm8;

    const WRAPS: [Wrap; 2] = [Wrap::Repeat, Wrap::ClampToEdge];

    /// Every texel distinct.
    fn tex(w: u32, h: u32) -> Texture {
        Texture::from_fn(w, h, |x, y| {
            [x as u8, y as u8, (x * 31 + y * 17) as u8, 200]
        })
        .unwrap()
    }

    fn sample(tex: &Texture, wrap: Wrap, s: f32, t: f32) -> Vec4 {
        NearestKernel::sample(tex, wrap, wrap, 8, s, t)
    }

    /// The largest float below a positive `x`.
    fn below(x: f32) -> f32 {
        assert!(x > 0.0);
        f32::from_bits(x.to_bits() - 1)
    }

    #[test]
    fn picks_floor_u_exactly_at_texel_boundaries_pot() {
        let tex = tex(8, 4);
        let t = 1.5 / 4.0; // row 1 centre
        for wrap in WRAPS {
            for k in 0..8u32 {
                let s = k as f32 / 8.0;
                assert_eq!(
                    sample(&tex, wrap, s, t),
                    texel_to_vec4(tex.texel(k, 1)),
                    "k {k}"
                );
                if k > 0 {
                    let got = sample(&tex, wrap, below(s), t);
                    assert_eq!(got, texel_to_vec4(tex.texel(k - 1, 1)), "below k {k}");
                }
            }
            // Just below 1.0 is the last texel; 1.0 itself wraps or clamps.
            assert_eq!(
                sample(&tex, wrap, below(1.0), t),
                texel_to_vec4(tex.texel(7, 1))
            );
        }
        assert_eq!(
            sample(&tex, Wrap::Repeat, 1.0, t),
            texel_to_vec4(tex.texel(0, 1))
        );
        assert_eq!(
            sample(&tex, Wrap::ClampToEdge, 1.0, t),
            texel_to_vec4(tex.texel(7, 1))
        );
        // Just below 0.0.
        let s = -f32::from_bits(1);
        assert_eq!(
            sample(&tex, Wrap::Repeat, s, t),
            texel_to_vec4(tex.texel(7, 1))
        );
        assert_eq!(
            sample(&tex, Wrap::ClampToEdge, s, t),
            texel_to_vec4(tex.texel(0, 1))
        );
    }

    #[test]
    fn picks_floor_u_on_npot_axes() {
        for w in [3u32, 5, 7, 12] {
            let tex = tex(w, 3);
            let axis = tex.axis_s();
            for k in 0..w {
                // s chosen so that s * w is exactly k (k / w may round below k).
                let mut s = k as f32 / w as f32;
                while s * w as f32 > k as f32 {
                    s = f32::from_bits(s.to_bits() - 1);
                }
                while s * (w as f32) < k as f32 {
                    s = f32::from_bits(s.to_bits() + 1);
                }
                assert_eq!(s * w as f32, k as f32);
                assert_eq!(nearest_index(axis, Wrap::Repeat, s), k);
                assert_eq!(
                    sample(&tex, Wrap::Repeat, s, 0.5),
                    texel_to_vec4(tex.texel(k, 1))
                );
                if k > 0 {
                    // The largest s whose u = s * w (in f32) is below k.
                    let mut sb = below(s);
                    while sb * w as f32 >= k as f32 {
                        sb = below(sb);
                    }
                    assert_eq!(nearest_index(axis, Wrap::Repeat, sb), k - 1);
                }
            }
        }
    }

    #[test]
    fn rows_follow_t() {
        let tex = tex(4, 4);
        for j in 0..4u32 {
            let t = (j as f32 + 0.25) / 4.0;
            assert_eq!(
                sample(&tex, Wrap::Repeat, 0.6, t),
                texel_to_vec4(tex.texel(2, j))
            );
        }
        assert_eq!(
            sample(&tex, Wrap::Repeat, 0.1, -0.1),
            texel_to_vec4(tex.texel(0, 3))
        );
        assert_eq!(
            sample(&tex, Wrap::ClampToEdge, 0.1, -0.1),
            texel_to_vec4(tex.texel(0, 0))
        );
        assert_eq!(
            sample(&tex, Wrap::ClampToEdge, 0.1, 7.0),
            texel_to_vec4(tex.texel(0, 3))
        );
    }

    #[test]
    fn output_is_exact_and_round_trips() {
        let tex = Texture::from_fn(16, 16, |x, y| {
            let b = (y * 16 + x) as u8;
            [b, 255 - b, b ^ 0x5a, b]
        })
        .unwrap();
        for y in 0..16 {
            for x in 0..16 {
                let v = sample(
                    &tex,
                    Wrap::Repeat,
                    (x as f32 + 0.5) / 16.0,
                    (y as f32 + 0.5) / 16.0,
                );
                let b = tex.texel(x, y);
                assert_eq!(v.to_array(), b.map(|c| f32::from(c) / 255.0));
                assert_eq!([v.x, v.y, v.z, v.w].map(encode_unorm8), b);
            }
        }
    }

    #[test]
    fn separate_wrap_per_axis() {
        let tex = tex(4, 4);
        let v = NearestKernel::sample(&tex, Wrap::Repeat, Wrap::ClampToEdge, 8, -0.1, -0.1);
        assert_eq!(v, texel_to_vec4(tex.texel(3, 0)));
        let v = NearestKernel::sample(&tex, Wrap::ClampToEdge, Wrap::Repeat, 8, -0.1, -0.1);
        assert_eq!(v, texel_to_vec4(tex.texel(0, 3)));
    }

    #[test]
    fn huge_and_nan_coordinates() {
        for (w, h) in [(8u32, 4u32), (5, 3), (32768, 1)] {
            let tex = tex(w, h);
            for wrap in WRAPS {
                // NaN addresses like 0.0.
                assert_eq!(
                    sample(&tex, wrap, f32::NAN, f32::NAN),
                    sample(&tex, wrap, 0.0, 0.0)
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
                    let v = sample(&tex, wrap, s, s);
                    assert!(v.is_finite() && v.cmpge(Vec4::ZERO).all() && v.cmple(Vec4::ONE).all());
                }
            }
            // Integer s = ±1e6: u = ±1e6 * w is an integer multiple of w -> texel 0.
            assert_eq!(
                sample(&tex, Wrap::Repeat, 1e6, 0.0),
                texel_to_vec4(tex.texel(0, 0))
            );
            assert_eq!(
                sample(&tex, Wrap::Repeat, -1e6, 0.0),
                texel_to_vec4(tex.texel(0, 0))
            );
            assert_eq!(
                sample(&tex, Wrap::ClampToEdge, 1e6, 0.0),
                texel_to_vec4(tex.texel(w - 1, 0))
            );
            assert_eq!(
                sample(&tex, Wrap::ClampToEdge, -1e6, 0.0),
                texel_to_vec4(tex.texel(0, 0))
            );
        }
    }

    #[test]
    fn constant_texture_is_exact_everywhere() {
        let c = [37u8, 128, 255, 9];
        let want = texel_to_vec4(c);
        let mut rng = 0x9e37_79b9_7f4a_7c15u64;
        for (w, h) in [(1u32, 1u32), (4, 4), (5, 3), (64, 17)] {
            let tex = Texture::from_fn(w, h, |_, _| c).unwrap();
            for _ in 0..2000 {
                rng ^= rng << 13;
                rng ^= rng >> 7;
                rng ^= rng << 17;
                let s = (rng as u32) as f32 / 2.0f32.powi(28) - 8.0;
                let t = (rng >> 32) as u32 as f32 / 2.0f32.powi(28) - 8.0;
                for wrap in WRAPS {
                    assert_eq!(sample(&tex, wrap, s, t), want);
                }
            }
        }
    }
}
