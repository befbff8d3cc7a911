//! The probe line of the anisotropic filters (spec-style and Feline) on UNORM8 levels
//! with bilinear taps, summed per level as exact integers.
//!
//! A bilinear tap of a UNORM8 level is, per channel, the exact integer
//! `R = (t00 (2^b - α) + t10 α)(2^b - β) + (t01 (2^b - α) + t11 α) β` (`b` sub-texel
//! bits, `α`, `β` the integer weights, see [`texel4`](super::texel4)), at most
//! `255 · 2^2b`; an isotropic tap returns `R / (255 · 2^2b)`. A line of `N` probes at
//! distances `d_k` along `dir`, weighted `w_k` symmetrically (`w_k = w_{N-1-k}`: the box
//! weights of spec-style aniso, Feline's Gaussian), is here, per level, lane and
//! channel,
//!
//! `S = Σ_{j < N/2} w_j (R_j + R_{N-1-j})  [ + w_m R_m,  m = (N-1)/2, for odd N ]`
//!
//! in `f64` and in that order, `v = S / (255 · 2^2b · total)` (`total`: the caller's sum
//! of the weights), and the lookup `v_lo + (v_hi - v_lo) w_hi` for two levels (else
//! `v_lo`), rounded to `f32` once. Summing the probes' `f32` colours instead costs per
//! probe and level a division, a level blend, a rounding and four conversions to `f64`.
//! The AVX2 loop (`line_avx2.rs`) takes the pair `(j, N-1-j)`, whose weights are equal,
//! in one pass of eight lanes, and with box weights adds in `i32`: every partial sum
//! is an integer at most `64 · 255 · 2^16 < 2^31` (at most
//! [`MAX_ANISOTROPY`](crate::sampler::MAX_ANISOTROPY) probes), which the `f64` sum of
//! the same integers holds exactly too, so both give the same `S`.
//!
//! A constant texture comes back exactly: every `R` is `c · 2^2b` for the byte `c`, so
//! `v` is `c / 255` within a few `f64` rounding steps; `c / 255` repeats its binary
//! digits with period 8 and lies nowhere near a midpoint of two `f32` values, so the
//! `f32` rounding gives the isotropic tap's `c / 255` (tested for every byte).
//!
//! The counters see the probes in probe order, each level's tap per live lane and then
//! its texels, exactly as the isotropic taps count them; the texels' addresses come
//! from the portable addressing, computed only for counters that read them
//! ([`Counters::ADDRESSES`]: the cache model, not the fetch counts).

use glam::{DVec4, Vec2, Vec4};

use crate::counters::Counters;
use crate::filter::bilinear::taps4;
use crate::filter::texel4::{texel_at, LevelView, TapParams};
use crate::lanes::for_live_lanes;
use crate::sampler::{Sampler, MAX_ANISOTROPY, MAX_SUB_TEXEL_BITS};
use crate::unorm::UNORM8_SCALE;

#[cfg(all(
    target_arch = "x86_64",
    target_feature = "avx2",
    target_feature = "fma"
))]
#[path = "line_avx2.rs"]
mod avx2;

/// The most probes a line takes: one per unit of [`MAX_ANISOTROPY`], the limit of both
/// anisotropic filters' probe counts.
pub(crate) const MAX_PROBES: usize = MAX_ANISOTROPY as usize;

// The AVX2 loop's box-weight sums in `i32` (module docs): `MAX_PROBES` taps of at most
// `255 · 2^2b` each, `b` at most `MAX_SUB_TEXEL_BITS`.
const _: () = assert!(MAX_PROBES as u64 * 255 * (1 << (2 * MAX_SUB_TEXEL_BITS)) < 1 << 31);

/// The probes of one line: distances along the line's direction, in probe order, and
/// weights symmetric about the middle.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Probes<'p> {
    /// `d_k`, one per probe (at least one).
    pub(crate) d: &'p [f32],
    /// `w_k` (as many as `d`, `w[k] == w[len - 1 - k]`), or `None` for box weights
    /// (every `w_k` one).
    pub(crate) w: Option<&'p [f64]>,
    /// The sum of the weights (`N` for box weights).
    pub(crate) total: f64,
}

impl Probes<'_> {
    /// Probe `k`'s weight.
    #[inline(always)]
    pub(crate) fn weight(&self, k: usize) -> f64 {
        self.w.map_or(1.0, |w| w[k])
    }
}

/// The levels of a line: `lo`, and `hi` with its blend weight when two levels blend.
pub(crate) type LineLevels<'b, 'a> = (&'b LevelView<'a>, Option<(&'b LevelView<'a>, f32)>);

/// The line of `probes` from `(s, t)` along `dir` with bilinear taps on `levels` (module
/// docs); dead lanes zero. `None` when the levels are not UNORM8 or a wrap mode reads
/// the border: the caller sums the probes' colours then.
#[inline]
pub(crate) fn unorm8_line<C: Counters>(
    p: &TapParams,
    (lo, hi): LineLevels<'_, '_>,
    sampler: &Sampler,
    (s, t, mask): (Vec4, Vec4, u8),
    dir: Vec2,
    probes: &Probes<'_>,
    c: &mut C,
) -> Option<[Vec4; 4]> {
    if p.uses_border || lo.unorm().is_none() {
        return None;
    }
    debug_assert!(!probes.d.is_empty() && probes.w.is_none_or(|w| w.len() == probes.d.len()));
    debug_assert!(probes
        .w
        .is_none_or(|w| w.iter().zip(w.iter().rev()).all(|(a, b)| a == b)));
    match hi {
        None => count(c, [lo], p, sampler, (s, t, mask), dir, probes.d),
        Some((h, _)) => count(c, [lo, h], p, sampler, (s, t, mask), dir, probes.d),
    }
    let st = scale_total(p, probes.total);
    #[cfg(all(
        target_arch = "x86_64",
        target_feature = "avx2",
        target_feature = "fma"
    ))]
    if let Some(fs) = p.fast() {
        let out = match hi {
            None => lo
                .fast()
                .and_then(|l| avx2::line([l], fs, (s, t), dir, probes, st, 0.0)),
            Some((h, hw)) => lo
                .fast()
                .zip(h.fast())
                .and_then(|(l, h)| avx2::line([l, h], fs, (s, t), dir, probes, st, hw)),
        };
        if let Some(out) = out {
            return Some(for_live_lanes(mask, |i| out[i]));
        }
    }
    Some(portable_line(
        p,
        (lo, hi),
        sampler,
        (s, t, mask),
        dir,
        probes,
        st,
    ))
}

/// `255 · 2^2b · total`: what the sums `S` are divided by (module docs).
#[inline(always)]
fn scale_total(p: &TapParams, total: f64) -> f64 {
    f64::from(UNORM8_SCALE) * f64::from(1u32 << (2 * p.bits)) * total
}

/// [`unorm8_line`] without the AVX2 loop (`st` = [`scale_total`]): the reference
/// the AVX2 loop is tested against, and the path for what it does not cover (wraps
/// other than `Repeat` on a power of two and `ClampToEdge`, coordinates outside its
/// range). Not counted. Needs UNORM8 levels.
#[inline(never)]
pub(crate) fn portable_line(
    p: &TapParams,
    (lo, hi): LineLevels<'_, '_>,
    sampler: &Sampler,
    (s, t, mask): (Vec4, Vec4, u8),
    dir: Vec2,
    probes: &Probes<'_>,
    st: f64,
) -> [Vec4; 4] {
    let v_lo = sums(lo, p, sampler, (s, t), dir, probes).map(|v| v / st);
    let out = match hi {
        None => v_lo,
        Some((h, hw)) => {
            let v_hi = sums(h, p, sampler, (s, t), dir, probes).map(|v| v / st);
            let w = f64::from(hw);
            core::array::from_fn(|i| v_lo[i] + (v_hi[i] - v_lo[i]) * w)
        }
    };
    for_live_lanes(mask, |i| out[i].as_vec4())
}

/// The sums `S` of one level, per lane (module docs).
fn sums(
    v: &LevelView<'_>,
    p: &TapParams,
    sampler: &Sampler,
    (s, t): (Vec4, Vec4),
    dir: Vec2,
    probes: &Probes<'_>,
) -> [DVec4; 4] {
    let texels = v.unorm().expect("a UNORM8 level");
    let d = probes.d;
    let n = d.len();
    let tap = |k: usize| blend((v, texels), p, sampler, s + d[k] * dir.x, t + d[k] * dir.y);
    let mut acc = [DVec4::ZERO; 4];
    for j in 0..n / 2 {
        let (a, b) = (tap(j), tap(n - 1 - j));
        let w = probes.weight(j);
        for (i, acc) in acc.iter_mut().enumerate() {
            let pair = DVec4::from_array(core::array::from_fn(|ch| f64::from(a[i][ch] + b[i][ch])));
            *acc += pair * w;
        }
    }
    if n % 2 == 1 {
        let m = n / 2;
        let r = tap(m);
        let w = probes.weight(m);
        for (acc, r) in acc.iter_mut().zip(r) {
            *acc += DVec4::from_array(r.map(f64::from)) * w;
        }
    }
    acc
}

/// The exact bilinear integers `R` of four lanes at `(s, t)` on UNORM8 level `v` (its
/// bytes `texels`), `[lane][channel]` (dead lanes too: their wrapped indices are in
/// range).
#[inline]
fn blend(
    (v, texels): (&LevelView<'_>, &[u8]),
    p: &TapParams,
    sampler: &Sampler,
    s: Vec4,
    t: Vec4,
) -> [[u32; 4]; 4] {
    let (ax, ay) = (v.ax(), v.ay());
    let (x0, x1, a) = taps4(ax, sampler.wrap_s, s, p.bits);
    let (y0, y1, b) = taps4(ay, sampler.wrap_t, t, p.bits);
    let one = 1u32 << p.bits;
    let w = ax.size();
    core::array::from_fn(|i| {
        // Integer-valued weights in `[0, 2^bits)`.
        let (a1, b1) = (a[i] as u32, b[i] as u32);
        let (a0, b0) = (one - a1, one - b1);
        let (t00, t10) = (
            texel_at(texels, w, x0[i], y0[i]),
            texel_at(texels, w, x1[i], y0[i]),
        );
        let (t01, t11) = (
            texel_at(texels, w, x0[i], y1[i]),
            texel_at(texels, w, x1[i], y1[i]),
        );
        core::array::from_fn(|ch| {
            let row0 = u32::from(t00[ch]) * a0 + u32::from(t10[ch]) * a1;
            let row1 = u32::from(t01[ch]) * a0 + u32::from(t11[ch]) * a1;
            row0 * b0 + row1 * b1
        })
    })
}

/// Counts the line's taps and texels in probe order (module docs).
#[inline]
fn count<C: Counters, const L: usize>(
    c: &mut C,
    levels: [&LevelView<'_>; L],
    p: &TapParams,
    sampler: &Sampler,
    (s, t, mask): (Vec4, Vec4, u8),
    dir: Vec2,
    d: &[f32],
) {
    let live = u64::from(mask.count_ones());
    for &dk in d {
        let (sk, tk) = (s + dk * dir.x, t + dk * dir.y);
        for v in levels {
            c.taps(live);
            if C::TEXELS && !C::ADDRESSES {
                c.texels(v.li, 4 * live);
            } else if C::TEXELS {
                let (x0, x1, _) = taps4(v.ax(), sampler.wrap_s, sk, p.bits);
                let (y0, y1, _) = taps4(v.ay(), sampler.wrap_t, tk, p.bits);
                for i in (0..4).filter(|i| mask >> i & 1 == 1) {
                    c.texel(v.li, x0[i], y0[i]);
                    c.texel(v.li, x1[i], y0[i]);
                    c.texel(v.li, x0[i], y1[i]);
                    c.texel(v.li, x1[i], y1[i]);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bound::BoundSampler;
    use crate::counters::{FetchCounters, Log};
    use crate::filter::mipmap::{levels_for, LevelTaps};
    use crate::sampler::Wrap;
    use crate::test_rng::xorshift32;
    use crate::texture::Texture;

    /// A random line's probes, owned: see [`random_probes`].
    struct ProbeSet {
        d: Vec<f32>,
        w: Option<Vec<f64>>,
        total: f64,
    }

    impl ProbeSet {
        fn probes(&self) -> Probes<'_> {
            Probes {
                d: &self.d,
                w: self.w.as_deref(),
                total: self.total,
            }
        }
    }

    /// `n` probe distances within `±spread / 2` and symmetric weights (`None`: box), with
    /// their total in probe order.
    fn random_probes(
        next: &mut impl FnMut() -> f32,
        n: usize,
        spread: f32,
        gaussian: bool,
    ) -> ProbeSet {
        let d: Vec<f32> = (0..n).map(|_| (next() - 0.5) * spread).collect();
        let w = gaussian.then(|| {
            let mut w: Vec<f64> = (0..n).map(|_| f64::from(next()) + 0.1).collect();
            for k in 0..n / 2 {
                w[n - 1 - k] = w[k];
            }
            w
        });
        let total = w.as_ref().map_or(n as f64, |w| w.iter().sum());
        ProbeSet { d, w, total }
    }

    /// Four lanes' coordinates within `±scale / 2`, at a scale of 2, 40, 3e4, 1e5 or 3e6
    /// (in, at the edge of, and far outside the AVX2 addressing's exact range, which
    /// ends at `|s| · size` = `2^21` for 8 sub-texel bits: 64-texel levels at `s` ~ 3e4).
    fn lanes(next: &mut impl FnMut() -> f32) -> (Vec4, Vec4) {
        let scale = [2.0f32, 2.0, 40.0, 3e4, 1e5, 3e6][(next() * 5.99) as usize];
        let mut coord = || Vec4::from_array(core::array::from_fn(|_| (next() - 0.5) * scale));
        (coord(), coord())
    }

    /// The AVX2 loop against the portable line, bit for bit: power-of-two and other
    /// sizes, every wrap without border, 1 to 64 probes with box and symmetric weights,
    /// one level and two blended, 8 and 5 sub-texel bits.
    #[cfg(all(
        target_arch = "x86_64",
        target_feature = "avx2",
        target_feature = "fma"
    ))]
    #[test]
    fn simd_lines_match_the_portable_line() {
        let mut bits = xorshift32(0x1b87_3593);
        let mut next = move || bits() as f32 / u32::MAX as f32;
        let (mut simd, mut fallback) = (0, 0);
        for (w, h) in [(64, 64), (128, 32), (37, 23), (1, 1), (2, 8)] {
            let tex = Texture::test_pattern(w, h);
            for wrap in [
                Wrap::Repeat,
                Wrap::ClampToEdge,
                Wrap::MirroredRepeat,
                Wrap::MirrorClampToEdge,
            ] {
                for sub_texel_bits in [8, 5] {
                    let smp = Sampler {
                        sub_texel_bits,
                        wrap_t: Wrap::Repeat,
                        ..Sampler::trilinear(wrap)
                    };
                    let bs = BoundSampler::new(&tex, &smp);
                    let p = bs.params();
                    for i in 0..600 {
                        let li = (next() * tex.level_count() as f32) as u32;
                        let (mut lo, mut hi) = (
                            bs.view(li.min(tex.level_count() - 1)),
                            bs.view((li + 1).min(tex.level_count() - 1)),
                        );
                        // Now and then the second level the finer one (range-checked
                        // then).
                        if i % 5 == 0 {
                            (lo, hi) = (hi, lo);
                        }
                        let levels = (lo, (i % 3 != 0).then_some((hi, next())));
                        let n = i % 64 + 1;
                        let set = random_probes(&mut next, n, 0.5, i % 2 == 0);
                        let line = set.probes();
                        let (s, t) = lanes(&mut next);
                        let dir = Vec2::new(next() - 0.5, next() - 0.5);
                        let st = scale_total(p, set.total);
                        let want = portable_line(p, levels, &smp, (s, t, 0b1111), dir, &line, st);
                        let (Some(fs), Some(fl), Some(fh)) = (p.fast(), lo.fast(), hi.fast())
                        else {
                            fallback += 1;
                            continue;
                        };
                        let got = match levels.1 {
                            None => avx2::line([fl], fs, (s, t), dir, &line, st, 0.0),
                            Some((_, hw)) => avx2::line([fl, fh], fs, (s, t), dir, &line, st, hw),
                        };
                        let Some(got) = got else {
                            fallback += 1;
                            continue;
                        };
                        let bits = |v: [Vec4; 4]| v.map(|c| c.to_array().map(f32::to_bits));
                        assert_eq!(
                            bits(got),
                            bits(want),
                            "{w}x{h} {wrap:?} {i} {s} {t} {dir} {:?}",
                            set.d
                        );
                        simd += 1;
                    }
                }
            }
        }
        // Both the AVX2 loop and its fallbacks ran, many times each.
        assert!(simd > 7000 && fallback > 7000, "{simd} {fallback}");
    }

    /// A constant texture comes back exactly, for every byte value, box and Gaussian
    /// weights, one level and two blended.
    #[test]
    fn constant_textures_come_back_exactly() {
        let mut bits = xorshift32(0x6c07_8965);
        let mut next = move || bits() as f32 / u32::MAX as f32;
        for c in 0..=255u8 {
            let texel = [c, 255 - c, c / 3, c | 1];
            let tex = Texture::from_fn(16, 16, |_, _| texel).unwrap();
            let want = Vec4::from_array(texel.map(|b| f32::from(b) / UNORM8_SCALE));
            let smp = Sampler::trilinear(Wrap::Repeat);
            let bs = BoundSampler::new(&tex, &smp);
            for i in 0..24 {
                let n = i % 12 + 1;
                let taps = LevelTaps::new(&bs, levels_for(&bs, next() * 4.0));
                let set = random_probes(&mut next, n, 0.4, i % 2 == 1);
                let line = set.probes();
                let (s, t) = lanes(&mut next);
                let dir = Vec2::new(next() - 0.5, next() - 0.5);
                let got = taps.sample_line(&smp, (s, t, 0b1111), dir, &line, &mut Log::default());
                assert_eq!(got, [want; 4], "byte {c}, {n} probes");
            }
        }
    }

    /// Against the probes' `f32` colours summed in `f64` (the path of the other formats):
    /// within `4e-7` per channel, the roundings that summing the integers skips; the
    /// same counts and texel reads in the same order, and the same fetch counts (which
    /// skip the addressing); dead lanes zero.
    #[test]
    fn lines_match_their_probes_summed_one_at_a_time() {
        let mut bits = xorshift32(0x3c6e_f372);
        let mut next = move || bits() as f32 / u32::MAX as f32;
        let mut worst = 0.0f32;
        for (w, h) in [(64, 64), (37, 23)] {
            let tex = Texture::test_pattern(w, h);
            for wrap in [Wrap::Repeat, Wrap::ClampToEdge, Wrap::MirroredRepeat] {
                let smp = Sampler::trilinear(wrap);
                let bs = BoundSampler::new(&tex, &smp);
                for i in 0..500 {
                    let taps = LevelTaps::new(&bs, levels_for(&bs, next() * 7.0 - 0.5));
                    let n = i % 16 + 1;
                    let set = random_probes(&mut next, n, 0.3, i % 2 == 0);
                    let line = set.probes();
                    let (s, t) = (
                        Vec4::from_array(core::array::from_fn(|_| next() * 3.0 - 1.0)),
                        Vec4::from_array(core::array::from_fn(|_| next() * 3.0 - 1.0)),
                    );
                    let dir = Vec2::new(next() - 0.5, next() - 0.5);
                    let mask = (i % 15 + 1) as u8;
                    let (mut one, mut two) = (Log::default(), Log::default());
                    let got = taps.sample_line(&smp, (s, t, mask), dir, &line, &mut two);
                    let want = taps.probes_one_at_a_time(&smp, (s, t, mask), dir, &line, &mut one);
                    for (lane, (g, w)) in got.iter().zip(want).enumerate() {
                        if mask >> lane & 1 == 0 {
                            assert_eq!(*g, Vec4::ZERO);
                        }
                        worst = worst.max((*g - w).abs().max_element());
                    }
                    assert_eq!(one, two, "{w}x{h} {wrap:?} {i}");
                    // The fetch counts (which skip the addressing) agree too.
                    let (mut one, mut two) = (FetchCounters::default(), FetchCounters::default());
                    taps.sample_line(&smp, (s, t, mask), dir, &line, &mut two);
                    taps.probes_one_at_a_time(&smp, (s, t, mask), dir, &line, &mut one);
                    assert_eq!(one, two, "{w}x{h} {wrap:?} {i}");
                    // Every mask has a live lane.
                    assert!(two.texel_fetches > 0);
                }
            }
        }
        assert!(worst <= 4e-7, "{worst}");
    }
}
