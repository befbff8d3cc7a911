//! The texture unit's entry point: one lookup per live lane of a 2x2 quad.

use glam::Vec4;

use crate::counters::Counters;
use crate::filter::{BilinearKernel, Kernel, NearestKernel};
use crate::lod::QuadDerivatives;
use crate::sampler::{Filter, Sampler};
use crate::texture::Texture;

/// Lane index of the top-left pixel of a quad.
pub const LANE_TL: usize = 0;
/// Lane index of the top-right pixel of a quad.
pub const LANE_TR: usize = 1;
/// Lane index of the bottom-left pixel of a quad.
pub const LANE_BL: usize = 2;
/// Lane index of the bottom-right pixel of a quad.
pub const LANE_BR: usize = 3;
/// Mask with all four lanes live.
pub const ALL_LANES: u8 = 0b1111;

/// Normalized texture coordinates of a 2x2 quad.
///
/// Lanes: `0` = top-left, `1` = top-right, `2` = bottom-left,
/// `3` = bottom-right. Helper (dead) lanes still carry coordinates: they feed
/// the derivatives.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct QuadCoords {
    /// `s` per lane.
    pub s: [f32; 4],
    /// `t` per lane.
    pub t: [f32; 4],
}

impl QuadCoords {
    /// Coordinates from per-lane `s` and `t`.
    #[inline]
    #[must_use]
    pub const fn new(s: [f32; 4], t: [f32; 4]) -> Self {
        Self { s, t }
    }

    /// All four lanes at `(s, t)` (zero derivatives).
    #[inline]
    #[must_use]
    pub const fn splat(s: f32, t: f32) -> Self {
        Self {
            s: [s; 4],
            t: [t; 4],
        }
    }
}

/// Samples the live lanes of a quad with kernel `K` for both magnification and
/// minification.
///
/// Bit `i` of `mask` marks lane `i` live (bits above 3 are ignored); dead lanes
/// return [`Vec4::ZERO`]. The sampler's filters are not consulted: the caller
/// picks `K` once per draw when `mag_filter == min_filter` (see
/// [`Sampler::uniform_filter`]), so no LOD is computed. Counts one lookup per
/// live lane and `K::FETCHES` texel fetches per lookup.
#[inline]
pub fn sample_quad_with<K: Kernel, C: Counters>(
    tex: &Texture,
    sampler: &Sampler,
    q: &QuadCoords,
    mask: u8,
    counters: &mut C,
) -> [Vec4; 4] {
    let mask = mask & ALL_LANES;
    let live = u64::from(mask.count_ones());
    counters.add_lookups(live);
    counters.add_texel_fetches(live * K::FETCHES);

    K::sample4(tex, sampler, q.s, q.t, mask)
}

/// The filter `sample_quad` uses for quad `q`.
///
/// `mag_filter == min_filter` returns it without computing the LOD; otherwise
/// `lambda` from the coarse derivatives (all four lanes, live or not) picks
/// `mag_filter` for `lambda <= 0` and `min_filter` for `lambda > 0`.
#[inline]
#[must_use]
pub fn select_filter(tex: &Texture, sampler: &Sampler, q: &QuadCoords) -> Filter {
    match sampler.uniform_filter() {
        Some(filter) => filter,
        None if QuadDerivatives::for_texture(q, tex).is_minified() => sampler.min_filter,
        None => sampler.mag_filter,
    }
}

/// Samples the live lanes of a quad with the sampler's filters.
///
/// Picks magnification or minification per quad with [`select_filter`], then
/// behaves as [`sample_quad_with`] with the matching kernel (same masking,
/// zeroed dead lanes and counting). For draws with
/// `mag_filter == min_filter`, calling [`sample_quad_with`] directly avoids
/// the per-quad dispatch.
#[inline]
pub fn sample_quad<C: Counters>(
    tex: &Texture,
    sampler: &Sampler,
    q: &QuadCoords,
    mask: u8,
    counters: &mut C,
) -> [Vec4; 4] {
    match select_filter(tex, sampler, q) {
        Filter::Nearest => sample_quad_with::<NearestKernel, C>(tex, sampler, q, mask, counters),
        Filter::Linear => sample_quad_with::<BilinearKernel, C>(tex, sampler, q, mask, counters),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::counters::{FetchCounters, NoCounters};
    use crate::sampler::Wrap;

    fn tex() -> Texture {
        Texture::from_fn(8, 8, |x, y| {
            [(x * 32) as u8, (y * 32) as u8, ((x ^ y) * 16) as u8, 255]
        })
        .unwrap()
    }

    /// Quad at (s0, t0) with a footprint of `d` texels per pixel in x and y.
    fn quad(s0: f32, t0: f32, d: f32) -> QuadCoords {
        let (ds, dt) = (d / 8.0, d / 8.0);
        QuadCoords::new([s0, s0 + ds, s0, s0 + ds], [t0, t0, t0 + dt, t0 + dt])
    }

    fn expected<K: Kernel>(
        tex: &Texture,
        sampler: &Sampler,
        q: &QuadCoords,
        mask: u8,
    ) -> [Vec4; 4] {
        core::array::from_fn(|i| {
            if mask & (1 << i) != 0 {
                K::sample(
                    tex,
                    sampler.wrap_s,
                    sampler.wrap_t,
                    sampler.sub_texel_bits,
                    q.s[i],
                    q.t[i],
                )
            } else {
                Vec4::ZERO
            }
        })
    }

    #[test]
    fn fetch_counts_are_exact() {
        let tex = tex();
        let q = quad(0.1, 0.2, 0.7);
        for (mask, lanes) in [
            (0b1111u8, 4u64),
            (0b0101, 2),
            (0b1000, 1),
            (0, 0),
            (0b1111_0000, 0),
            (0xff, 4),
        ] {
            let mut c = FetchCounters::default();
            let s = Sampler::nearest(Wrap::Repeat);
            let _ = sample_quad_with::<NearestKernel, _>(&tex, &s, &q, mask, &mut c);
            assert_eq!(
                c,
                FetchCounters {
                    lookups: lanes,
                    texel_fetches: lanes
                }
            );

            let mut c = FetchCounters::default();
            let s = Sampler::bilinear(Wrap::Repeat);
            let _ = sample_quad_with::<BilinearKernel, _>(&tex, &s, &q, mask, &mut c);
            assert_eq!(
                c,
                FetchCounters {
                    lookups: lanes,
                    texel_fetches: 4 * lanes
                }
            );

            let mut c = FetchCounters::default();
            let _ = sample_quad(&tex, &s, &q, mask, &mut c);
            assert_eq!(
                c,
                FetchCounters {
                    lookups: lanes,
                    texel_fetches: 4 * lanes
                }
            );
        }
    }

    #[test]
    fn counts_accumulate_over_quads() {
        let tex = tex();
        let s = Sampler::bilinear(Wrap::ClampToEdge);
        let mut c = FetchCounters::default();
        for i in 0..10 {
            let q = quad(i as f32 * 0.05, 0.3, 0.5);
            let _ = sample_quad(&tex, &s, &q, 0b0111, &mut c);
        }
        assert_eq!(
            c,
            FetchCounters {
                lookups: 30,
                texel_fetches: 120
            }
        );
    }

    #[test]
    fn live_lanes_sampled_dead_lanes_zero() {
        let tex = tex();
        let q = QuadCoords::new([0.05, 0.3, 0.55, 0.8], [0.9, 0.6, 0.35, 0.1]);
        for s in [
            Sampler::nearest(Wrap::Repeat),
            Sampler::bilinear(Wrap::ClampToEdge),
        ] {
            for mask in 0..16u8 {
                let got = match s.uniform_filter() {
                    Some(Filter::Nearest) => {
                        let want = expected::<NearestKernel>(&tex, &s, &q, mask);
                        assert_eq!(
                            sample_quad_with::<NearestKernel, _>(
                                &tex,
                                &s,
                                &q,
                                mask,
                                &mut NoCounters
                            ),
                            want
                        );
                        want
                    }
                    _ => {
                        let want = expected::<BilinearKernel>(&tex, &s, &q, mask);
                        assert_eq!(
                            sample_quad_with::<BilinearKernel, _>(
                                &tex,
                                &s,
                                &q,
                                mask,
                                &mut NoCounters
                            ),
                            want
                        );
                        want
                    }
                };
                assert_eq!(sample_quad(&tex, &s, &q, mask, &mut NoCounters), got);
                for (lane, v) in got.iter().enumerate() {
                    if mask & (1 << lane) == 0 {
                        assert_eq!(*v, Vec4::ZERO);
                    } else {
                        assert_eq!(v.w, 1.0);
                    }
                }
            }
        }
        // Nearest lane values are the texels under each lane.
        let s = Sampler::nearest(Wrap::Repeat);
        let got = sample_quad_with::<NearestKernel, _>(&tex, &s, &q, ALL_LANES, &mut NoCounters);
        let texels = [(0, 7), (2, 4), (4, 2), (6, 0)];
        for (lane, (x, y)) in texels.into_iter().enumerate() {
            assert_eq!(got[lane], crate::unorm::texel_to_vec4(tex.texel(x, y)));
        }
    }

    #[test]
    fn mixed_filters_choose_mag_below_one_texel_per_pixel() {
        let tex = tex();
        let s = Sampler::default().with_filters(Filter::Nearest, Filter::Linear);
        for d in [0.0f32, 0.25, 0.5, 0.99, 1.0] {
            let q = quad(0.25, 0.375, d);
            assert_eq!(select_filter(&tex, &s, &q), Filter::Nearest, "d = {d}");
            let mut c = FetchCounters::default();
            let got = sample_quad(&tex, &s, &q, ALL_LANES, &mut c);
            assert_eq!(got, expected::<NearestKernel>(&tex, &s, &q, ALL_LANES));
            assert_eq!(
                c,
                FetchCounters {
                    lookups: 4,
                    texel_fetches: 4
                }
            );
        }
    }

    #[test]
    fn mixed_filters_choose_min_above_one_texel_per_pixel() {
        let tex = tex();
        let s = Sampler::default().with_filters(Filter::Nearest, Filter::Linear);
        for d in [1.01f32, 2.0, 4.0, 100.0] {
            let q = quad(0.25, 0.375, d);
            assert_eq!(select_filter(&tex, &s, &q), Filter::Linear, "d = {d}");
            let mut c = FetchCounters::default();
            let got = sample_quad(&tex, &s, &q, ALL_LANES, &mut c);
            assert_eq!(got, expected::<BilinearKernel>(&tex, &s, &q, ALL_LANES));
            assert_eq!(
                c,
                FetchCounters {
                    lookups: 4,
                    texel_fetches: 16
                }
            );
        }
        // Reverse assignment: mag = Linear, min = Nearest.
        let s = Sampler::default().with_filters(Filter::Linear, Filter::Nearest);
        assert_eq!(
            select_filter(&tex, &s, &quad(0.25, 0.375, 0.5)),
            Filter::Linear
        );
        assert_eq!(
            select_filter(&tex, &s, &quad(0.25, 0.375, 2.0)),
            Filter::Nearest
        );
    }

    #[test]
    fn lod_uses_helper_lanes_and_both_directions() {
        let tex = tex();
        let s = Sampler::default().with_filters(Filter::Nearest, Filter::Linear);
        // Only lane 0 live, but the footprint (from helper lanes) is 3 texels/pixel in y.
        let q = QuadCoords::new([0.5; 4], [0.5, 0.5, 0.5 + 3.0 / 8.0, 0.5 + 3.0 / 8.0]);
        let mut c = FetchCounters::default();
        let got = sample_quad(&tex, &s, &q, 0b0001, &mut c);
        assert_eq!(
            c,
            FetchCounters {
                lookups: 1,
                texel_fetches: 4
            }
        );
        assert_eq!(
            got[0],
            BilinearKernel::sample(&tex, Wrap::Repeat, Wrap::Repeat, 8, 0.5, 0.5)
        );
        assert_eq!(&got[1..], &[Vec4::ZERO; 3]);
        // Diagonal 0.8 texels in u and v per pixel: rho = 1.13 -> minified.
        let q = QuadCoords::new([0.5, 0.6, 0.5, 0.6], [0.5, 0.6, 0.5, 0.6]);
        assert_eq!(select_filter(&tex, &s, &q), Filter::Linear);
    }

    #[test]
    fn uniform_filter_skips_lod() {
        let tex = tex();
        // Would be minified, but mag == min: the quad is sampled with that filter.
        let q = quad(0.25, 0.375, 5.0);
        let s = Sampler::nearest(Wrap::Repeat);
        assert_eq!(select_filter(&tex, &s, &q), Filter::Nearest);
        // Even NaN coordinates are fine.
        let q = QuadCoords::splat(f32::NAN, f32::NAN);
        let mut c = FetchCounters::default();
        let got = sample_quad(&tex, &Sampler::default(), &q, ALL_LANES, &mut c);
        let at0 = BilinearKernel::sample(&tex, Wrap::Repeat, Wrap::Repeat, 8, 0.0, 0.0);
        assert_eq!(got, [at0; 4]);
        let mixed = Sampler::default().with_filters(Filter::Nearest, Filter::Linear);
        assert_eq!(select_filter(&tex, &mixed, &q), Filter::Nearest);
    }
}
