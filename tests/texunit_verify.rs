//! The texture unit in isolation (issue 3, "Tests that must exist and pass"):
//!
//! - randomized dEQP-style runs: ≥ 100,000 lookups per (mag, min, mipmap mode)
//!   combination through the public entry points, wraps, formats, sizes, LOD
//!   parameters and derivatives drawn at random, every result checked by
//!   [`texunit::verify::Verifier`]; hull checks for the anisotropic filters;
//! - negative tests: deliberately wrong results must be rejected;
//! - closed forms: LOD doubling, mag/min selection, level clamps, wrap boundaries,
//!   constant textures, weights summing to 1, exact fetch counts, lazy levels;
//! - the box pyramid against Mesa's rule bit for bit, and unshifted NPOT pyramids.

use glam::Vec4;
use texunit::verify::{Lookup, LookupLod, Precision, Verifier};
use texunit::{
    sample_grad, sample_lod, sample_quad, AnisoMethod, BorderColor, FetchCounters, Filter, Format,
    LodFormula, MipmapMode, NoCounters, Pipeline, QuadCoords, Sampler, Texture, Wrap,
};

// ---------------------------------------------------------------------------------
// Deterministic randomness
// ---------------------------------------------------------------------------------

/// xorshift64* (Vigna): small, fast, deterministic.
struct Rng(u64);

impl Rng {
    fn new(seed: u64) -> Self {
        Self(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    /// Uniform in `[0, 1)`.
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in `[lo, hi)`.
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
    /// Uniform in `0..n`.
    fn below(&mut self, n: u64) -> u64 {
        self.next() % n.max(1)
    }
    fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }
    fn pick<T: Copy>(&mut self, v: &[T]) -> T {
        v[self.below(v.len() as u64) as usize]
    }
}

const WRAPS: [Wrap; 5] = [
    Wrap::Repeat,
    Wrap::MirroredRepeat,
    Wrap::ClampToEdge,
    Wrap::ClampToBorder,
    Wrap::MirrorClampToEdge,
];
const FILTERS: [Filter; 2] = [Filter::Nearest, Filter::Linear];
const MIPS: [MipmapMode; 3] = [MipmapMode::None, MipmapMode::Nearest, MipmapMode::Linear];
const FORMATS: [Format; 3] = [Format::Rgba8Unorm, Format::Rgba8Srgb, Format::Rgba32Float];
const FORMULAS: [LodFormula; 3] = [LodFormula::Length, LodFormula::MaxAbs, LodFormula::Exact];

/// A random-noise texture of `format` (floats in `[-2, 3]`, so values above 1 and
/// below 0 are exercised).
fn noise_texture(w: u32, h: u32, format: Format, rng: &mut Rng) -> Texture {
    let n = (w * h * 4) as usize;
    match format {
        Format::Rgba32Float => {
            let v = (0..n).map(|_| rng.range(-2.0, 3.0) as f32).collect();
            Texture::from_rgba32f(w, h, v).unwrap()
        }
        f => {
            let v = (0..n).map(|_| rng.below(256) as u8).collect();
            Texture::from_rgba8_as(w, h, v, f).unwrap()
        }
    }
}

/// POT, NPOT, odd, 1-wide and 1-high sizes.
const SIZES: [(u32, u32); 9] = [
    (64, 64),
    (37, 23),
    (300, 5),
    (1, 1),
    (7, 1),
    (1, 9),
    (128, 32),
    (17, 17),
    (100, 60),
];

fn texture_pool(rng: &mut Rng) -> Vec<Texture> {
    let mut v = Vec::new();
    for &(w, h) in &SIZES {
        for f in FORMATS {
            v.push(noise_texture(w, h, f, rng));
        }
    }
    v
}

/// A random normalized coordinate: mostly in or near `[0, 1]`, some exactly on texel
/// edges and centres of some level, some huge (up to `±1e6`).
fn coordinate(rng: &mut Rng, size: u32) -> f32 {
    match rng.below(10) {
        0..=3 => rng.unit() as f32,
        4 | 5 => rng.range(-3.0, 4.0) as f32,
        6 => {
            // A texel edge of level `n`, or one float step beside it.
            let n = (size >> rng.below(4)).max(1);
            let k = rng.below(u64::from(n) + 5) as f32 - 2.0;
            let s = k / n as f32;
            match rng.below(3) {
                0 => s,
                1 => f32::from_bits(s.to_bits().wrapping_add(1)),
                _ => s - f32::EPSILON * s.abs().max(1e-3),
            }
        }
        7 => {
            let n = size.max(1) as f32;
            (rng.below(u64::from(size) + 2) as f32 - 1.0 + 0.5) / n
        }
        _ => (rng.range(-1.0, 1.0) * 10f64.powf(rng.range(0.0, 6.0))) as f32,
    }
}

/// Gradients with `lambda` in `[-20, 40]` (texels of a `w x h` base level), random
/// direction and anisotropy, sometimes degenerate.
fn gradients(rng: &mut Rng, w: u32, h: u32) -> ([f32; 2], [f32; 2]) {
    let (w, h) = (f64::from(w), f64::from(h));
    match rng.below(20) {
        0 => return ([0.0; 2], [0.0; 2]),
        1 => {
            let r = 2f64.powf(rng.range(-20.0, 40.0));
            return ([(r / w) as f32, 0.0], [0.0, 0.0]);
        }
        _ => {}
    }
    let rho = 2f64.powf(rng.range(-20.0, 40.0));
    let minor = rho / 2f64.powf(rng.range(0.0, 5.0));
    let (a, b) = (rng.range(0.0, 6.3), rng.range(0.0, 6.3));
    let ddx = [rho * a.cos() / w, rho * a.sin() / h];
    let ddy = [minor * b.cos() / w, minor * b.sin() / h];
    let m = |v: [f64; 2]| v.map(|x| x as f32);
    if rng.chance(0.5) {
        (m(ddx), m(ddy))
    } else {
        (m(ddy), m(ddx))
    }
}

/// A random sampler of the given filters and mipmap mode.
fn random_sampler(
    rng: &mut Rng,
    mag: Filter,
    min: Filter,
    mip: MipmapMode,
    levels: u32,
) -> Sampler {
    let mut s = Sampler::with_filter(Filter::Nearest, Wrap::Repeat).with_filters(mag, min);
    s.mipmap_mode = mip;
    s.wrap_s = rng.pick(&WRAPS);
    s.wrap_t = if rng.chance(0.7) {
        s.wrap_s
    } else {
        rng.pick(&WRAPS)
    };
    s.border = match rng.below(4) {
        0 => BorderColor::TransparentBlack,
        1 => BorderColor::OpaqueBlack,
        2 => BorderColor::OpaqueWhite,
        _ => BorderColor::Custom([0.2, 0.9, 0.4, 0.6]),
    };
    if rng.chance(0.3) {
        s.lod_bias = rng.range(-20.0, 20.0) as f32;
    }
    if rng.chance(0.3) {
        s.min_lod = rng.range(-2.0, 8.0) as f32;
    }
    if rng.chance(0.3) {
        s.max_lod = rng.range(-1.0, 10.0) as f32;
    }
    if rng.chance(0.3) {
        s.base_level = rng.below(u64::from(levels) + 1) as u32;
    }
    s.lod_formula = rng.pick(&FORMULAS);
    if rng.chance(0.2) {
        s.sub_texel_bits = rng.below(10) as u8;
    }
    if rng.chance(0.2) {
        s.mipmap_bits = rng.below(10) as u8;
    }
    s
}

/// Runs `n` random lookups with `(mag, min, mip)` and checks each; returns the
/// number of lookups verified.
fn run_combination(mag: Filter, min: Filter, mip: MipmapMode, n: usize, seed: u64) -> usize {
    let mut rng = Rng::new(seed);
    let pool = texture_pool(&mut rng);
    let mut verifiers: Vec<Verifier<'_>> = pool
        .iter()
        .map(|t| Verifier::new(t, Sampler::default(), Precision::strict()))
        .collect();
    let mut failures = Vec::new();
    let mut checked = 0usize;
    let mut lookups = 0usize;
    let (mut perturbed, mut rejected) = (0usize, 0usize);
    while lookups < n {
        let ti = rng.below(pool.len() as u64) as usize;
        let tex = &pool[ti];
        let smp = random_sampler(&mut rng, mag, min, mip, tex.level_count());
        let v = &mut verifiers[ti];
        v.set_sampler(smp);
        let precision = if lookups % 4 == 0 {
            Precision::conformance()
        } else {
            Precision::strict()
        };
        v.set_precision(precision);
        let base = tex.level(smp.base_level);
        let (bw, bh) = (base.width(), base.height());
        let s = coordinate(&mut rng, tex.width());
        let t = coordinate(&mut rng, tex.height());
        let delta = if tex.format() == Format::Rgba32Float {
            1e-3
        } else {
            3.0 / 255.0
        };
        let channel = rng.below(4) as usize;
        let sign = if rng.chance(0.5) { 1.0 } else { -1.0 };
        let mut check = |lookup: Lookup, r: Vec4, v: &mut Verifier<'_>| {
            checked += 1;
            if let Err(e) = v.verify(&lookup, r.to_array()) {
                if failures.len() < 8 {
                    failures.push(format!("{tex:?} {smp:?} {precision:?} {lookup:?}: {e}"));
                }
            }
            // Sensitivity: the same result with one channel off by 3/255 (1e-3 for
            // floats, relative to max(1, |r|)).
            if precision == Precision::strict() {
                let mut wrong = r.to_array();
                wrong[channel] += sign * delta * wrong[channel].abs().max(1.0);
                perturbed += 1;
                if v.verify(&lookup, wrong).is_err() {
                    rejected += 1;
                }
            }
        };
        match rng.below(3) {
            0 => {
                let (ddx, ddy) = gradients(&mut rng, bw, bh);
                let r = sample_grad(tex, &smp, s, t, ddx, ddy, &mut NoCounters);
                check(
                    Lookup {
                        s,
                        t,
                        lod: LookupLod::Gradients { ddx, ddy },
                    },
                    r,
                    v,
                );
                lookups += 1;
            }
            1 => {
                let lod = match rng.below(4) {
                    0 => rng.range(-20.0, 40.0).round() as f32,
                    1 => rng.range(-20.0, 40.0).round() as f32 + 0.5,
                    _ => rng.range(-20.0, 40.0) as f32,
                };
                let r = sample_lod(tex, &smp, s, t, lod, &mut NoCounters);
                check(
                    Lookup {
                        s,
                        t,
                        lod: LookupLod::Explicit(lod),
                    },
                    r,
                    v,
                );
                lookups += 1;
            }
            _ => {
                let (ddx, ddy) = gradients(&mut rng, bw, bh);
                let q = QuadCoords::new(
                    [s, s + ddx[0], s + ddy[0], s + ddx[0] + ddy[0]],
                    [t, t + ddx[1], t + ddy[1], t + ddx[1] + ddy[1]],
                );
                // The derivatives the unit sees: coarse, from lanes TL, TR, BL.
                let grad = LookupLod::Gradients {
                    ddx: [q.s[1] - q.s[0], q.t[1] - q.t[0]],
                    ddy: [q.s[2] - q.s[0], q.t[2] - q.t[0]],
                };
                let mask = (rng.below(15) + 1) as u8;
                let r = sample_quad(tex, &smp, &q, mask, &mut NoCounters);
                for (lane, &rl) in r.iter().enumerate() {
                    if mask >> lane & 1 == 1 {
                        let l = Lookup {
                            s: q.s[lane],
                            t: q.t[lane],
                            lod: grad,
                        };
                        check(l, rl, v);
                        lookups += 1;
                    } else {
                        assert_eq!(rl, Vec4::ZERO, "dead lane");
                    }
                }
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{mag:?}/{min:?}/{mip:?}: {} failures, first:\n{}",
        failures.len(),
        failures.join("\n")
    );
    let rate = rejected as f64 / perturbed as f64;
    println!("{mag:?}/{min:?}/{mip:?}: {checked} lookups verified, {:.1} % of perturbed results rejected", 100.0 * rate);
    // The bounds are tight: most results off by 3/255 in one channel are caught (the
    // rest are lookups whose f32 coordinates cannot locate a texel, or saturated
    // channels of 1x1 textures).
    assert!(
        rate > 0.7,
        "{mag:?}/{min:?}/{mip:?}: only {:.1} % rejected",
        100.0 * rate
    );
    checked
}

/// ≥ 100,000 random lookups per (mag, min, mipmap mode), wraps per lookup.
#[test]
fn random_lookups_lie_within_the_conformance_bounds() {
    let mut seed = 1;
    for mag in FILTERS {
        for min in FILTERS {
            for mip in MIPS {
                let n = run_combination(mag, min, mip, 100_000, seed);
                assert!(n >= 100_000);
                seed += 1;
            }
        }
    }
}

/// Anisotropic pipelines: no spec interval; every result must lie in the hull of the
/// texels of the allowed levels, and with an explicit LOD (isotropic) within the full
/// bounds.
#[test]
fn anisotropic_results_lie_in_the_texel_hull() {
    let mut rng = Rng::new(99);
    let pool = texture_pool(&mut rng);
    let mut verifiers: Vec<Verifier<'_>> = pool
        .iter()
        .map(|t| Verifier::new(t, Sampler::default(), Precision::strict()))
        .collect();
    for (method, n) in [
        (AnisoMethod::Spec, 100_000),
        (AnisoMethod::Feline, 100_000),
        (AnisoMethod::Ewa, 30_000),
    ] {
        let mut failures = Vec::new();
        for i in 0..n {
            let ti = rng.below(pool.len() as u64) as usize;
            let tex = &pool[ti];
            let mip = rng.pick(&MIPS);
            let (mag, min) = (rng.pick(&FILTERS), rng.pick(&FILTERS));
            let mut smp = random_sampler(&mut rng, mag, min, mip, tex.level_count());
            smp.aniso = method;
            smp.max_anisotropy = rng.range(1.5, 16.0) as f32;
            if method == AnisoMethod::Ewa {
                // EWA's cost grows with the footprint when the LOD clamps stop the level
                // from following it; keep those cases but not too many.
                if rng.chance(0.8) {
                    smp.max_lod = 1000.0;
                }
            }
            let expected = match method {
                AnisoMethod::Spec => Pipeline::Aniso,
                AnisoMethod::Feline => Pipeline::Feline,
                AnisoMethod::Ewa => Pipeline::Ewa,
            };
            assert_eq!(smp.pipeline(), expected);
            let v = &mut verifiers[ti];
            v.set_sampler(smp);
            let base = tex.level(smp.base_level);
            let s = coordinate(&mut rng, tex.width());
            let t = coordinate(&mut rng, tex.height());
            let res = if i % 5 == 0 {
                // Explicit LOD: the isotropic path, full bounds.
                let lod = rng.range(-20.0, 40.0) as f32;
                let r = sample_lod(tex, &smp, s, t, lod, &mut NoCounters);
                let l = Lookup {
                    s,
                    t,
                    lod: LookupLod::Explicit(lod),
                };
                v.verify(&l, r.to_array()).map(|()| r)
            } else {
                let (ddx, ddy) = gradients(&mut rng, base.width(), base.height());
                let r = if i % 2 == 0 {
                    sample_grad(tex, &smp, s, t, ddx, ddy, &mut NoCounters)
                } else {
                    let q = QuadCoords::new(
                        [s, s + ddx[0], s + ddy[0], s + ddx[0] + ddy[0]],
                        [t, t + ddx[1], t + ddy[1], t + ddx[1] + ddy[1]],
                    );
                    sample_quad(tex, &smp, &q, 0b0001, &mut NoCounters)[0]
                };
                v.verify_hull(r.to_array()).map(|()| r)
            };
            if let Err(e) = res {
                if failures.len() < 8 {
                    failures.push(format!("{tex:?} {smp:?} s {s} t {t}: {e}"));
                }
            }
        }
        assert!(failures.is_empty(), "{method:?}:\n{}", failures.join("\n"));
    }
}

#[test]
fn hull_check_rejects_values_outside_the_texels() {
    // Texels in [40, 200]; the border (white) only counts with a border wrap.
    let tex = Texture::from_fn(16, 16, |x, y| {
        [40 + (x * 10) as u8, 200 - (y * 10) as u8, 40, 200]
    })
    .unwrap();
    let smp = Sampler::anisotropic(Wrap::Repeat, AnisoMethod::Feline, 8.0);
    let mut v = Verifier::new(&tex, smp, Precision::strict());
    let inside = [100.0 / 255.0, 150.0 / 255.0, 40.0 / 255.0, 200.0 / 255.0];
    assert!(v.verify_hull(inside).is_ok());
    for (c, val) in [
        (0, 30.0 / 255.0),
        (1, 210.0 / 255.0),
        (2, 43.0 / 255.0),
        (3, 1.0),
    ] {
        let mut r = inside;
        r[c] = val;
        assert!(v.verify_hull(r).is_err(), "channel {c} = {val}");
    }
    v.set_sampler(Sampler {
        border: BorderColor::OpaqueWhite,
        ..Sampler::anisotropic(Wrap::ClampToBorder, AnisoMethod::Feline, 8.0)
    });
    let mut r = inside;
    r[3] = 1.0;
    assert!(v.verify_hull(r).is_ok());
    // No mipmaps: the base level only; max_lod 0 keeps the sampler at the base too.
    let (lo, hi) = v.allowed_levels();
    assert_eq!((lo, hi), (0, 4));
    v.set_sampler(Sampler {
        max_lod: 0.0,
        ..smp
    });
    assert_eq!(v.allowed_levels(), (0, 0));
    v.set_sampler(Sampler {
        min_lod: 2.5,
        ..smp
    });
    assert_eq!(v.allowed_levels(), (2, 4));
}

// ---------------------------------------------------------------------------------
// Negative tests: wrong results through the real entry points are rejected
// ---------------------------------------------------------------------------------

fn unorm(b: [u8; 4]) -> [f32; 4] {
    b.map(|v| f32::from(v) / 255.0)
}

fn max_diff(a: [f32; 4], b: [f32; 4]) -> f32 {
    (0..4).map(|c| (a[c] - b[c]).abs()).fold(0.0, f32::max)
}

/// Wrong results farther than this from the right one must be rejected: the
/// admissible box of a lookup on a noise texture is at most about 3/255 wide
/// (coordinate error `2^-16 + 2^-8` texels, fraction error `2^-8`, threshold 1/255).
const FAR: f32 = 6.0 / 255.0;

#[test]
fn off_by_one_texel_is_rejected() {
    let mut rng = Rng::new(5);
    let tex = noise_texture(64, 48, Format::Rgba8Unorm, &mut rng);
    let smp = Sampler::nearest(Wrap::Repeat);
    let mut v = Verifier::new(&tex, smp, Precision::strict());
    let mut rejected = 0;
    for _ in 0..2000 {
        let (x, y) = (rng.below(64) as u32, rng.below(48) as u32);
        let s = (x as f32 + rng.range(0.05, 0.95) as f32) / 64.0;
        let t = (y as f32 + rng.range(0.05, 0.95) as f32) / 48.0;
        let r = sample_lod(&tex, &smp, s, t, 0.0, &mut NoCounters).to_array();
        let l = Lookup {
            s,
            t,
            lod: LookupLod::Explicit(0.0),
        };
        assert!(v.verify(&l, r).is_ok());
        assert_eq!(r, unorm(tex.texel(x, y)));
        for (dx, dy) in [(1, 0), (63, 0), (0, 1), (0, 47)] {
            let wrong = unorm(tex.texel((x + dx) % 64, (y + dy) % 48));
            if max_diff(wrong, r) > FAR {
                assert!(v.verify(&l, wrong).is_err());
                rejected += 1;
            }
        }
    }
    assert!(rejected > 7000, "{rejected}");
}

#[test]
fn wrong_level_is_rejected() {
    let mut rng = Rng::new(6);
    let tex = noise_texture(128, 128, Format::Rgba8Unorm, &mut rng);
    let mut rejected = 0;
    for mip in [MipmapMode::Nearest, MipmapMode::Linear] {
        let smp = Sampler {
            mipmap_mode: mip,
            ..Sampler::bilinear(Wrap::Repeat)
        };
        let mut v = Verifier::new(&tex, smp, Precision::strict());
        for _ in 0..1000 {
            let (s, t) = (rng.unit() as f32, rng.unit() as f32);
            // Away from the half-integers, where both nearest-mip roundings are allowed.
            let lod = (rng.below(4) as f64 + rng.pick(&[0.1, 0.6]) + rng.range(0.0, 0.3)) as f32;
            let l = Lookup {
                s,
                t,
                lod: LookupLod::Explicit(lod),
            };
            let r = sample_lod(&tex, &smp, s, t, lod, &mut NoCounters).to_array();
            assert!(v.verify(&l, r).is_ok());
            for wrong_lod in [lod + 1.0, lod - 1.0] {
                let wrong = sample_lod(&tex, &smp, s, t, wrong_lod, &mut NoCounters).to_array();
                if max_diff(wrong, r) > FAR {
                    assert!(
                        v.verify(&l, wrong).is_err(),
                        "{mip:?} lod {lod} vs {wrong_lod}"
                    );
                    rejected += 1;
                }
            }
        }
    }
    assert!(rejected > 2000, "{rejected}");
}

#[test]
fn wrong_wrap_is_rejected() {
    let mut rng = Rng::new(7);
    let tex = noise_texture(16, 16, Format::Rgba8Unorm, &mut rng);
    let mut rejected = 0;
    for filter in FILTERS {
        for right in WRAPS {
            for wrong in WRAPS {
                if right == wrong {
                    continue;
                }
                let smp = Sampler::with_filter(filter, right);
                let bad = Sampler::with_filter(filter, wrong);
                let mut v = Verifier::new(&tex, smp, Precision::strict());
                for _ in 0..200 {
                    // Outside [0, 1], where the wrap modes differ.
                    let s = rng.range(-2.0, 3.0) as f32;
                    let t = rng.range(0.05, 0.95) as f32;
                    let l = Lookup {
                        s,
                        t,
                        lod: LookupLod::Explicit(0.0),
                    };
                    let r = sample_lod(&tex, &smp, s, t, 0.0, &mut NoCounters).to_array();
                    assert!(v.verify(&l, r).is_ok());
                    let w = sample_lod(&tex, &bad, s, t, 0.0, &mut NoCounters).to_array();
                    if max_diff(w, r) > FAR {
                        assert!(
                            v.verify(&l, w).is_err(),
                            "{filter:?} {right:?} vs {wrong:?} at {s}"
                        );
                        rejected += 1;
                    }
                }
            }
        }
    }
    assert!(rejected > 3000, "{rejected}");
}

#[test]
fn swapped_weights_are_rejected() {
    let mut rng = Rng::new(8);
    let tex = noise_texture(32, 32, Format::Rgba8Unorm, &mut rng);
    let smp = Sampler::bilinear(Wrap::Repeat);
    let mut v = Verifier::new(&tex, smp, Precision::strict());
    let mut rejected = 0;
    for _ in 0..2000 {
        let (x, y) = (rng.below(31) as u32, rng.below(32) as u32);
        let a = rng.range(0.1, 0.4) as f32;
        // u = x + 0.5 + a on the centre row y: texels x, x + 1 with weights 1 - a, a.
        let s = (x as f32 + 0.5 + a) / 32.0;
        let t = (y as f32 + 0.5) / 32.0;
        let l = Lookup {
            s,
            t,
            lod: LookupLod::Explicit(0.0),
        };
        let r = sample_lod(&tex, &smp, s, t, 0.0, &mut NoCounters).to_array();
        assert!(v.verify(&l, r).is_ok());
        let (t0, t1) = (unorm(tex.texel(x, y)), unorm(tex.texel(x + 1, y)));
        let swapped: [f32; 4] = core::array::from_fn(|c| a * t0[c] + (1.0 - a) * t1[c]);
        if max_diff(swapped, r) > FAR {
            assert!(v.verify(&l, swapped).is_err());
            rejected += 1;
        }
    }
    assert!(rejected > 1000, "{rejected}");
}

#[test]
fn one_channel_off_by_3_is_rejected() {
    let mut rng = Rng::new(9);
    let tex = noise_texture(32, 32, Format::Rgba8Unorm, &mut rng);
    for smp in [
        Sampler::nearest(Wrap::Repeat),
        Sampler::bilinear(Wrap::MirroredRepeat),
        // min_lod below -1 (the default 0 would clamp lambda to the mag/min switch,
        // where the verifier also admits a 1/256 blend with level 1).
        Sampler {
            min_lod: -4.0,
            ..Sampler::trilinear(Wrap::ClampToEdge)
        },
    ] {
        let mut v = Verifier::new(&tex, smp, Precision::strict());
        for _ in 0..500 {
            // Texel centres of level 0, magnified: the admissible box is at most 1/256
            // wide, so 3/255 is out.
            let (x, y) = (rng.below(32) as f32, rng.below(32) as f32);
            let (s, t) = ((x + 0.5) / 32.0, (y + 0.5) / 32.0);
            let l = Lookup {
                s,
                t,
                lod: LookupLod::Explicit(-1.0),
            };
            let r = sample_lod(&tex, &smp, s, t, -1.0, &mut NoCounters).to_array();
            assert!(v.verify(&l, r).is_ok());
            for c in 0..4 {
                for d in [3.0 / 255.0, -3.0 / 255.0] {
                    let mut w = r;
                    w[c] += d;
                    let e = v.verify(&l, w);
                    assert!(e.is_err(), "{smp:?} channel {c} {d} {r:?} {s} {t}");
                }
                let mut ok = r;
                ok[c] += 1.0 / 255.0;
                assert!(v.verify(&l, ok).is_ok(), "one step is within the threshold");
            }
        }
    }
}

// ---------------------------------------------------------------------------------
// Closed forms
// ---------------------------------------------------------------------------------

/// Texel fetches per level of one lookup.
fn grad_counts(
    tex: &Texture,
    smp: &Sampler,
    s: f32,
    t: f32,
    ddx: [f32; 2],
    ddy: [f32; 2],
) -> FetchCounters {
    let mut c = FetchCounters::default();
    let _ = sample_grad(tex, smp, s, t, ddx, ddy, &mut c);
    c
}

fn lod_counts(tex: &Texture, smp: &Sampler, lod: f32) -> FetchCounters {
    let mut c = FetchCounters::default();
    let _ = sample_lod(tex, smp, 0.37, 0.61, lod, &mut c);
    c
}

/// The levels read and their fetch counts, `(level, fetches)`.
fn levels_read(c: &FetchCounters) -> Vec<(usize, u64)> {
    c.per_level
        .iter()
        .enumerate()
        .filter(|(_, &n)| n != 0)
        .map(|(l, &n)| (l, n))
        .collect()
}

/// `rho` of `formula` in f64, computed here independently.
fn rho(formula: LodFormula, j: [f64; 4]) -> f64 {
    let [ux, vx, uy, vy] = j;
    match formula {
        LodFormula::Length => ux.hypot(vx).max(uy.hypot(vy)),
        LodFormula::MaxAbs => ux.abs().max(vx.abs()).max(uy.abs()).max(vy.abs()),
        LodFormula::Exact => {
            let (p, r, q) = (ux * ux + uy * uy, vx * vx + vy * vy, ux * vx + uy * vy);
            (0.5 * (p + r + ((p - r) * (p - r) + 4.0 * q * q).sqrt())).sqrt()
        }
    }
}

#[test]
fn lod_doubles_with_a_uv_scale_of_2() {
    let mut rng = Rng::new(10);
    let tex = noise_texture(256, 256, Format::Rgba8Unorm, &mut rng);
    for formula in FORMULAS {
        let smp = Sampler {
            lod_formula: formula,
            ..Sampler::trilinear(Wrap::Repeat)
        };
        for _ in 0..300 {
            // A random Jacobian scaled so that lambda = k + f, f in [0.1, 0.9].
            let mut j = [0.0f64; 4].map(|_| rng.range(-1.0, 1.0));
            let k = rng.below(6) as f64;
            let target = k + rng.range(0.1, 0.9);
            let scale = target.exp2() / rho(formula, j);
            j = j.map(|x| x * scale);
            let ddx = [(j[0] / 256.0) as f32, (j[1] / 256.0) as f32];
            let ddy = [(j[2] / 256.0) as f32, (j[3] / 256.0) as f32];
            let k = k as usize;
            let c1 = grad_counts(&tex, &smp, 0.3, 0.7, ddx, ddy);
            assert_eq!(levels_read(&c1), [(k, 4), (k + 1, 4)], "{formula:?} {j:?}");
            let c2 = grad_counts(
                &tex,
                &smp,
                0.3,
                0.7,
                ddx.map(|x| 2.0 * x),
                ddy.map(|x| 2.0 * x),
            );
            assert_eq!(
                levels_read(&c2),
                [(k + 1, 4), (k + 2, 4)],
                "{formula:?} {j:?}"
            );
            // Implicit LOD: the quad's coordinates scaled by 2.
            let q = QuadCoords::new(
                [0.3, 0.3 + ddx[0], 0.3 + ddy[0], 0.3 + ddx[0] + ddy[0]],
                [0.7, 0.7 + ddx[1], 0.7 + ddy[1], 0.7 + ddx[1] + ddy[1]],
            );
            let q2 = QuadCoords::new(q.s.map(|x| 2.0 * x), q.t.map(|x| 2.0 * x));
            let mut c = FetchCounters::default();
            let _ = sample_quad(&tex, &smp, &q2, 0b0001, &mut c);
            assert_eq!(
                levels_read(&c),
                [(k + 1, 4), (k + 2, 4)],
                "{formula:?} quad"
            );
        }
    }
    // Integer lambda: one level; doubled: the next one.
    let smp = Sampler::trilinear(Wrap::Repeat);
    let c = grad_counts(&tex, &smp, 0.5, 0.5, [4.0 / 256.0, 0.0], [0.0, 1.0 / 256.0]);
    assert_eq!(levels_read(&c), [(2, 4)]);
    let c = grad_counts(&tex, &smp, 0.5, 0.5, [8.0 / 256.0, 0.0], [0.0, 2.0 / 256.0]);
    assert_eq!(levels_read(&c), [(3, 4)]);
    // The blend fraction through a value: a 1-texel float checker, level 0 in {0, 1},
    // levels 1.. all 0.5. lambda = 0.25 at a white texel: 0.75 * 1 + 0.25 * 0.5.
    let checker: Vec<f32> = (0..64 * 64)
        .flat_map(|i| {
            let v = ((i % 64 + i / 64) % 2) as f32;
            [v, v, v, 1.0]
        })
        .collect();
    let ck = Texture::from_rgba32f(64, 64, checker).unwrap();
    let d = 0.25f32.exp2() / 64.0;
    let r = sample_grad(
        &ck,
        &smp,
        1.5 / 64.0,
        0.5 / 64.0,
        [d, 0.0],
        [0.0, d],
        &mut NoCounters,
    );
    assert!((r.x - 0.875).abs() < 1.0 / 256.0, "{r}");
}

#[test]
fn magnification_picks_the_mag_filter_and_minification_the_min_filter() {
    let mut rng = Rng::new(11);
    let tex = noise_texture(64, 64, Format::Rgba8Unorm, &mut rng);
    for mip in MIPS {
        let nl = Sampler {
            mipmap_mode: mip,
            ..Sampler::nearest(Wrap::Repeat).with_filters(Filter::Nearest, Filter::Linear)
        };
        let ln = Sampler {
            mipmap_mode: mip,
            ..Sampler::nearest(Wrap::Repeat).with_filters(Filter::Linear, Filter::Nearest)
        };
        for lod in [-5.0, -0.5, 0.0] {
            // Magnified (lambda <= 0): the mag filter on level 0.
            assert_eq!(
                levels_read(&lod_counts(&tex, &nl, lod)),
                [(0, 1)],
                "{mip:?} {lod}"
            );
            assert_eq!(
                levels_read(&lod_counts(&tex, &ln, lod)),
                [(0, 4)],
                "{mip:?} {lod}"
            );
        }
        // Minified: the min filter. lambda = 1: one level for every mode.
        let want_level = if mip == MipmapMode::None { 0 } else { 1 };
        assert_eq!(levels_read(&lod_counts(&tex, &nl, 1.0)), [(want_level, 4)]);
        assert_eq!(levels_read(&lod_counts(&tex, &ln, 1.0)), [(want_level, 1)]);
        // Just above 0.
        let c = lod_counts(&tex, &nl, 1e-3);
        assert_eq!(c.texel_fetches, 4, "{mip:?}");
    }
    // Through gradients: 0.5 texel per pixel magnifies, 2 minifies.
    let smp = Sampler::nearest(Wrap::Repeat).with_filters(Filter::Nearest, Filter::Linear);
    let half = 0.5 / 64.0;
    assert_eq!(
        grad_counts(&tex, &smp, 0.3, 0.3, [half, 0.0], [0.0, half]).texel_fetches,
        1
    );
    let two = 2.0 / 64.0;
    assert_eq!(
        grad_counts(&tex, &smp, 0.3, 0.3, [two, 0.0], [0.0, two]).texel_fetches,
        4
    );
    // The values: magnified nearest returns a texel exactly.
    let r = sample_lod(&tex, &smp, 10.3 / 64.0, 20.8 / 64.0, -1.0, &mut NoCounters);
    assert_eq!(r.to_array(), unorm(tex.texel(10, 20)));
}

#[test]
fn level_clamps() {
    let mut rng = Rng::new(12);
    let tex = noise_texture(64, 64, Format::Rgba8Unorm, &mut rng); // levels 0..=6
    let tri = Sampler::trilinear(Wrap::Repeat);
    let with = |f: &dyn Fn(&mut Sampler)| {
        let mut s = tri;
        f(&mut s);
        s
    };
    // min_lod raises lambda (and so selects the min filter).
    let s = with(&|s| s.min_lod = 2.0);
    assert_eq!(levels_read(&lod_counts(&tex, &s, 0.5)), [(2, 4)]);
    assert_eq!(levels_read(&lod_counts(&tex, &s, -10.0)), [(2, 4)]);
    let s = with(&|s| s.min_lod = 2.5);
    assert_eq!(levels_read(&lod_counts(&tex, &s, 0.5)), [(2, 4), (3, 4)]);
    // max_lod caps it.
    let s = with(&|s| s.max_lod = 1.5);
    assert_eq!(levels_read(&lod_counts(&tex, &s, 5.0)), [(1, 4), (2, 4)]);
    let s = with(&|s| s.max_lod = 0.0);
    assert_eq!(levels_read(&lod_counts(&tex, &s, 5.0)), [(0, 4)]);
    // min_lod above max_lod: max is raised to min.
    let s = with(&|s| {
        s.min_lod = 3.0;
        s.max_lod = 1.0;
    });
    assert_eq!(levels_read(&lod_counts(&tex, &s, 0.0)), [(3, 4)]);
    // The base level shifts the pyramid and the derivatives' scale.
    let s = with(&|s| s.base_level = 2);
    assert_eq!(levels_read(&lod_counts(&tex, &s, 1.25)), [(3, 4), (4, 4)]);
    assert_eq!(levels_read(&lod_counts(&tex, &s, -1.0)), [(2, 4)]);
    // 4 texels per pixel of level 2 (16 wide): lambda 2 -> level 4.
    let c = grad_counts(&tex, &s, 0.5, 0.5, [4.0 / 16.0, 0.0], [0.0, 0.0]);
    assert_eq!(levels_read(&c), [(4, 4)]);
    // Beyond the last level: the last level alone.
    assert_eq!(levels_read(&lod_counts(&tex, &tri, 30.0)), [(6, 4)]);
    assert_eq!(levels_read(&lod_counts(&tex, &tri, 5.5)), [(5, 4), (6, 4)]);
    assert_eq!(levels_read(&lod_counts(&tex, &tri, 6.0)), [(6, 4)]);
    // A base level beyond the last clamps to the last.
    let s = with(&|s| s.base_level = 100);
    assert_eq!(levels_read(&lod_counts(&tex, &s, -1.0)), [(6, 4)]);
    assert_eq!(levels_read(&lod_counts(&tex, &s, 3.0)), [(6, 4)]);
    // The bias is clamped to +-16: -14 + 16 = 2.
    let s = with(&|s| s.lod_bias = 100.0);
    assert_eq!(levels_read(&lod_counts(&tex, &s, -14.0)), [(2, 4)]);
    let s = with(&|s| s.lod_bias = -100.0);
    assert_eq!(levels_read(&lod_counts(&tex, &s, 18.5)), [(2, 4), (3, 4)]);
    // Nearest mipmapping rounds with ceil(d + 1/2) - 1: 1.5 -> 1, just above -> 2.
    let s = with(&|s| s.mipmap_mode = MipmapMode::Nearest);
    assert_eq!(levels_read(&lod_counts(&tex, &s, 1.5)), [(1, 4)]);
    assert_eq!(levels_read(&lod_counts(&tex, &s, 1.501)), [(2, 4)]);
    assert_eq!(levels_read(&lod_counts(&tex, &s, 0.49)), [(0, 4)]);
    // No mipmaps: the base level whatever lambda.
    let s = with(&|s| s.mipmap_mode = MipmapMode::None);
    assert_eq!(levels_read(&lod_counts(&tex, &s, 4.0)), [(0, 4)]);
    // mipmap_bits: 2 bits keep lambda 1.2 on level 1 only (0.2 truncates to 0).
    let s = with(&|s| s.mipmap_bits = 2);
    assert_eq!(levels_read(&lod_counts(&tex, &s, 1.2)), [(1, 4)]);
    assert_eq!(levels_read(&lod_counts(&tex, &s, 1.3)), [(1, 4), (2, 4)]);
}

#[test]
fn wrap_formulas_at_the_boundaries() {
    let row = [10u8, 60, 110, 160, 210];
    let tex = Texture::from_fn(5, 1, |x, _| {
        [row[x as usize], 255 - row[x as usize], 7, 255]
    })
    .unwrap();
    let texel = |i: usize| unorm([row[i], 255 - row[i], 7, 255]);
    let white = [1.0f32; 4];
    let eps = 1e-6f32;
    let below_one = f32::from_bits(1.0f32.to_bits() - 1);
    // (s, expected index per mode: Repeat, MirroredRepeat, ClampToEdge, ClampToBorder,
    // MirrorClampToEdge); None is the border.
    let nearest: [(f32, [Option<usize>; 5]); 8] = [
        (-eps, [Some(4), Some(0), Some(0), None, Some(0)]),
        (0.0, [Some(0); 5]),
        (eps, [Some(0); 5]),
        (below_one, [Some(4); 5]),
        (1.0, [Some(0), Some(4), Some(4), None, Some(4)]),
        (1.0 + eps, [Some(0), Some(4), Some(4), None, Some(4)]),
        (-0.5, [Some(2), Some(2), Some(0), None, Some(2)]),
        (2.0, [Some(0), Some(0), Some(4), None, Some(4)]),
    ];
    for (s, want) in nearest {
        for (m, mode) in WRAPS.iter().enumerate() {
            let smp = Sampler {
                border: BorderColor::OpaqueWhite,
                ..Sampler::nearest(*mode)
            };
            let r = sample_lod(&tex, &smp, s, 0.5, 0.0, &mut NoCounters).to_array();
            let w = want[m].map_or(white, texel);
            assert_eq!(r, w, "nearest {mode:?} s = {s}");
            let g = sample_grad(&tex, &smp, s, 0.5, [0.0; 2], [0.0; 2], &mut NoCounters).to_array();
            assert_eq!(g, w, "nearest grad {mode:?} s = {s}");
        }
    }
    // Bilinear at s = 0 and s = 1 (u on a texel edge): halfway between texels -1, 0
    // and 4, 5 after wrapping. t = 0.5 is the row's centre (the second row has weight 0).
    let avg = |a: [f32; 4], b: [f32; 4]| -> [f32; 4] {
        core::array::from_fn(|c| ((a[c] * 255.0).round() + (b[c] * 255.0).round()) / 510.0)
    };
    let bilinear: [(f32, [[f32; 4]; 5]); 2] = [
        (
            0.0,
            [
                avg(texel(4), texel(0)),
                texel(0),
                texel(0),
                avg(white, texel(0)),
                texel(0),
            ],
        ),
        (
            1.0,
            [
                avg(texel(4), texel(0)),
                texel(4),
                texel(4),
                avg(texel(4), white),
                texel(4),
            ],
        ),
    ];
    for (s, want) in bilinear {
        for (m, mode) in WRAPS.iter().enumerate() {
            let smp = Sampler {
                border: BorderColor::OpaqueWhite,
                ..Sampler::bilinear(*mode)
            };
            let r = sample_lod(&tex, &smp, s, 0.5, 0.0, &mut NoCounters).to_array();
            assert!(
                max_diff(r, want[m]) < 1e-6,
                "bilinear {mode:?} s = {s}: {r:?} vs {:?}",
                want[m]
            );
        }
    }
}

/// A constant texture of each format and the constant's linear value.
fn constants() -> Vec<(Texture, [f32; 4])> {
    let b = [200u8, 13, 77, 255];
    let unorm_c = unorm(b);
    let srgb = |v: u8| texunit::format::srgb_to_linear(f64::from(v) / 255.0) as f32;
    let srgb_c = [srgb(b[0]), srgb(b[1]), srgb(b[2]), f32::from(b[3]) / 255.0];
    let f = [0.3f32, -1.5, 2.25, 1.0];
    let bytes = |w: u32, h: u32| (0..w * h).flat_map(|_| b).collect::<Vec<u8>>();
    let mut v = Vec::new();
    for (w, h) in [(37u32, 23u32), (64, 64), (1, 1)] {
        v.push((Texture::from_rgba8(w, h, bytes(w, h)).unwrap(), unorm_c));
        v.push((
            Texture::from_rgba8_as(w, h, bytes(w, h), Format::Rgba8Srgb).unwrap(),
            srgb_c,
        ));
        let fl = (0..w * h).flat_map(|_| f).collect();
        v.push((Texture::from_rgba32f(w, h, fl).unwrap(), f));
    }
    v
}

/// One sampler per pipeline (and the mixed mag/min and mipmap combinations).
fn all_pipelines(wrap: Wrap) -> Vec<Sampler> {
    let mut v = vec![Sampler::nearest(wrap), Sampler::bilinear(wrap)];
    for mag in FILTERS {
        for min in FILTERS {
            for mip in MIPS {
                v.push(Sampler {
                    mipmap_mode: mip,
                    ..Sampler::with_filter(mag, wrap).with_filters(mag, min)
                });
            }
        }
    }
    for m in [AnisoMethod::Spec, AnisoMethod::Feline, AnisoMethod::Ewa] {
        v.push(Sampler::anisotropic(wrap, m, 16.0));
        v.push(Sampler {
            mipmap_mode: MipmapMode::Nearest,
            ..Sampler::anisotropic(wrap, m, 4.0)
        });
    }
    v
}

#[test]
fn every_pipeline_preserves_a_constant_texture_exactly() {
    let mut rng = Rng::new(13);
    let mut seen = Vec::new();
    for (tex, c) in constants() {
        for wrap in [
            Wrap::Repeat,
            Wrap::ClampToEdge,
            Wrap::MirroredRepeat,
            Wrap::MirrorClampToEdge,
        ] {
            for smp in all_pipelines(wrap) {
                if !seen.contains(&smp.pipeline()) {
                    seen.push(smp.pipeline());
                }
                for _ in 0..60 {
                    let s = coordinate(&mut rng, tex.width());
                    let t = coordinate(&mut rng, tex.height());
                    let (ddx, ddy) = gradients(&mut rng, tex.width(), tex.height());
                    let (ddx, ddy) = if smp.pipeline() == Pipeline::Ewa {
                        // Keep EWA's texel loop small: lambda <= 8.
                        let k = ddx.iter().chain(&ddy).fold(0.0f32, |m, x| m.max(x.abs()));
                        let lim = 256.0 / tex.width().max(tex.height()) as f32;
                        if k > lim {
                            (ddx.map(|x| x * lim / k), ddy.map(|x| x * lim / k))
                        } else {
                            (ddx, ddy)
                        }
                    } else {
                        (ddx, ddy)
                    };
                    let r = sample_grad(&tex, &smp, s, t, ddx, ddy, &mut NoCounters);
                    assert_eq!(
                        r.to_array(),
                        c,
                        "{tex:?} {smp:?} s {s} t {t} {ddx:?} {ddy:?}"
                    );
                    let lod = rng.range(-20.0, 40.0) as f32;
                    let r = sample_lod(&tex, &smp, s, t, lod, &mut NoCounters);
                    assert_eq!(r.to_array(), c, "{tex:?} {smp:?} lod {lod}");
                }
            }
        }
    }
    for p in [
        Pipeline::Nearest,
        Pipeline::Bilinear,
        Pipeline::Mipmapped,
        Pipeline::Aniso,
        Pipeline::Feline,
        Pipeline::Ewa,
    ] {
        assert!(seen.contains(&p), "{p:?} not exercised");
    }
    // A border equal to the constant keeps it too.
    let f = [0.3f32, -1.5, 2.25, 1.0];
    let tex = Texture::from_rgba32f(5, 7, (0..35).flat_map(|_| f).collect()).unwrap();
    let white = Texture::from_rgba8(5, 7, vec![255; 5 * 7 * 4]).unwrap();
    for (tex, border, c) in [
        (tex, BorderColor::Custom(f), f),
        (white, BorderColor::OpaqueWhite, [1.0; 4]),
    ] {
        for smp in all_pipelines(Wrap::ClampToBorder) {
            let smp = Sampler { border, ..smp };
            for _ in 0..200 {
                let (s, t) = (rng.range(-1.0, 2.0) as f32, rng.range(-1.0, 2.0) as f32);
                let d = (rng.range(-3.0, 6.0).exp2() / 5.0) as f32;
                let r = sample_grad(
                    &tex,
                    &smp,
                    s,
                    t,
                    [d, 0.3 * d],
                    [-0.2 * d, d],
                    &mut NoCounters,
                );
                assert_eq!(r.to_array(), c, "{smp:?} s {s} t {t}");
            }
        }
    }
}

#[test]
fn weights_sum_to_one_a_linear_ramp_is_reproduced() {
    // R = s, B = t at texel centres (float, so every box level is the same ramp),
    // G constant: every filter with normalised symmetric weights returns R = s, B = t
    // (nearest: within half a texel of the level used), G exactly.
    let (w, h) = (256u32, 128u32);
    let data: Vec<f32> = (0..w * h)
        .flat_map(|i| {
            let (x, y) = (i % w, i / w);
            [
                (x as f32 + 0.5) / w as f32,
                0.5,
                (y as f32 + 0.5) / h as f32,
                1.0,
            ]
        })
        .collect();
    let tex = Texture::from_rgba32f(w, h, data).unwrap();
    let mut rng = Rng::new(14);
    for smp in all_pipelines(Wrap::ClampToEdge) {
        for _ in 0..300 {
            let (s, t) = (rng.range(0.35, 0.65) as f32, rng.range(0.35, 0.65) as f32);
            let lambda = rng.range(-2.0, 2.0);
            let aniso = rng.range(1.0, 4.0);
            let a = rng.range(0.0, 6.3);
            let major = lambda.exp2() * aniso;
            let ddx = [
                (major * a.cos() / f64::from(w)) as f32,
                (major * a.sin() / f64::from(h)) as f32,
            ];
            let m = lambda.exp2();
            let ddy = [
                (-m * a.sin() / f64::from(w)) as f32,
                (m * a.cos() / f64::from(h)) as f32,
            ];
            let r = sample_grad(&tex, &smp, s, t, ddx, ddy, &mut NoCounters);
            assert_eq!(r.y, 0.5, "{smp:?}");
            assert_eq!(r.w, 1.0, "{smp:?}");
            // The coarsest level the footprint may reach (nearest rounds up, Feline/EWA
            // lengthen the minor axis up to major / max_aniso): texel size there.
            let texel = (lambda + aniso.log2() + 1.0).ceil().max(0.0).exp2();
            let nearest = smp.min_filter == Filter::Nearest || smp.mag_filter == Filter::Nearest;
            let tol_s = if nearest { texel / f64::from(w) } else { 1e-3 } + 2e-5;
            let tol_t = if nearest { texel / f64::from(h) } else { 1e-3 } + 2e-5;
            let tol_ewa = if smp.pipeline() == Pipeline::Ewa {
                0.5 * texel
            } else {
                0.0
            };
            assert!(
                f64::from((r.x - s).abs()) <= tol_s + tol_ewa / f64::from(w),
                "{smp:?} s {s}: R {} (lambda {lambda})",
                r.x
            );
            assert!(
                f64::from((r.z - t).abs()) <= tol_t + tol_ewa / f64::from(h),
                "{smp:?} t {t}: B {} (lambda {lambda})",
                r.z
            );
        }
    }
}

#[test]
fn fetch_counts_are_exact() {
    let mut rng = Rng::new(15);
    let tex = noise_texture(256, 256, Format::Rgba8Unorm, &mut rng);
    let t = |x: f32| x / 256.0;
    let iso = |texels: f32| ([t(texels), 0.0], [0.0, t(texels)]);
    let counts = |smp: &Sampler, (ddx, ddy): ([f32; 2], [f32; 2])| {
        grad_counts(&tex, smp, 0.43, 0.57, ddx, ddy)
    };
    // (fetches, taps, probes) of one lookup.
    let ftp = |c: &FetchCounters| (c.texel_fetches, c.taps, c.probes, c.lookups);

    // Level-0 pipelines: nearest 1, bilinear 4, whatever the footprint.
    for d in [0.25, 1.0, 64.0] {
        assert_eq!(
            ftp(&counts(&Sampler::nearest(Wrap::Repeat), iso(d))),
            (1, 1, 1, 1)
        );
        assert_eq!(
            ftp(&counts(&Sampler::bilinear(Wrap::ClampToEdge), iso(d))),
            (4, 1, 1, 1)
        );
    }
    // Quads: per live lane.
    let q = QuadCoords::new([0.1, 0.2, 0.1, 0.2], [0.3, 0.3, 0.4, 0.4]);
    for (mask, lanes) in [(0b1111u8, 4u64), (0b0101, 2), (0b1000, 1)] {
        let mut c = FetchCounters::default();
        let _ = sample_quad(&tex, &Sampler::bilinear(Wrap::Repeat), &q, mask, &mut c);
        assert_eq!(ftp(&c), (4 * lanes, lanes, lanes, lanes));
        let mut c = FetchCounters::default();
        let _ = sample_quad(&tex, &Sampler::nearest(Wrap::Repeat), &q, mask, &mut c);
        assert_eq!(ftp(&c), (lanes, lanes, lanes, lanes));
    }

    // Trilinear: 8, except where one level is read: magnified, integer lambda, the
    // last level.
    let tri = Sampler::trilinear(Wrap::Repeat);
    assert_eq!(ftp(&counts(&tri, iso(2.25f32.exp2()))), (8, 2, 1, 1));
    assert_eq!(
        levels_read(&counts(&tri, iso(2.25f32.exp2()))),
        [(2, 4), (3, 4)]
    );
    assert_eq!(ftp(&counts(&tri, iso(0.5))), (4, 1, 1, 1));
    assert_eq!(ftp(&counts(&tri, iso(8.0))), (4, 1, 1, 1));
    assert_eq!(levels_read(&counts(&tri, iso(1e6))), [(8, 4)]);
    // Nearest filter with linear mip: 1 per level; nearest mip: one level.
    let nl = Sampler {
        mipmap_mode: MipmapMode::Linear,
        ..Sampler::nearest(Wrap::Repeat)
    };
    assert_eq!(ftp(&counts(&nl, iso(2.25f32.exp2()))), (2, 2, 1, 1));
    let ln = Sampler {
        mipmap_mode: MipmapMode::Nearest,
        ..Sampler::bilinear(Wrap::Repeat)
    };
    assert_eq!(ftp(&counts(&ln, iso(2.25f32.exp2()))), (4, 1, 1, 1));

    // Spec aniso: N = ceil(eta) trilinear probes, 8 fetches each.
    let axis = |major: f32, minor: f32| ([t(major), 0.0], [0.0, t(minor)]);
    let spec = |m: f32| Sampler::anisotropic(Wrap::Repeat, AnisoMethod::Spec, m);
    // 12 x 2.5: eta 4.8, N = 5, lambda = log2(2.5).
    assert_eq!(ftp(&counts(&spec(16.0), axis(12.0, 2.5))), (40, 10, 5, 1));
    assert_eq!(
        levels_read(&counts(&spec(16.0), axis(12.0, 2.5))),
        [(1, 20), (2, 20)]
    );
    // Limit 2: N = 2, lambda = log2(6).
    assert_eq!(ftp(&counts(&spec(2.0), axis(12.0, 2.5))), (16, 4, 2, 1));
    // 16 x 4: N = 4 at the integer lambda 2: 4 per probe.
    assert_eq!(ftp(&counts(&spec(16.0), axis(16.0, 4.0))), (16, 4, 4, 1));
    // Random axis-aligned footprints, major along x or y.
    for _ in 0..300 {
        let major = rng.range(16.0, 40.0) as f32;
        let minor = major / rng.range(1.0, 20.0) as f32;
        let max_aniso = rng.range(1.5, 16.0) as f32;
        let eta = (major / minor).min(max_aniso);
        let n = eta.ceil() as u64;
        let lambda = (major / eta).log2();
        // Skip fractions that quantise to 0 (one level read) or nearly 1.
        let f = lambda - lambda.floor();
        if !(2.0 / 256.0..=1.0 - 1e-3).contains(&f) {
            continue;
        }
        let (ddx, ddy) = axis(major, minor);
        let (ddx, ddy) = if rng.chance(0.5) {
            (ddx, ddy)
        } else {
            ([0.0, t(minor)], [t(major), 0.0])
        };
        let c = counts(&spec(max_aniso), (ddx, ddy));
        assert_eq!(
            ftp(&c),
            (8 * n, 2 * n, n, 1),
            "{major} x {minor} limit {max_aniso}"
        );
    }

    // Feline: N = round(2a/b - 1) capped by max aniso, 8 per probe.
    let feline = |m: f32| Sampler::anisotropic(Wrap::Repeat, AnisoMethod::Feline, m);
    // 12 x 2.5: 2a/b - 1 = 8.6 -> 9 probes at lambda log2(2.5).
    assert_eq!(ftp(&counts(&feline(16.0), axis(12.0, 2.5))), (72, 18, 9, 1));
    // Limit 4: 4 probes, b lengthened to 2a/(N+1) = 4.8, lambda log2(4.8).
    assert_eq!(ftp(&counts(&feline(4.0), axis(12.0, 2.5))), (32, 8, 4, 1));
    assert_eq!(
        levels_read(&counts(&feline(4.0), axis(12.0, 2.5))),
        [(2, 16), (3, 16)]
    );
    for _ in 0..300 {
        let a = rng.range(2.0, 40.0) as f32;
        let b = a / rng.range(1.0, 20.0) as f32;
        let b = b.max(1.0);
        let max_aniso = rng.range(1.0, 16.0) as f32;
        let wanted = 2.0 * a / b - 1.0;
        let n = (wanted.round() as u32).clamp(1, max_aniso as u32);
        let b_used = if (n as f32) < wanted {
            2.0 * a / (n + 1) as f32
        } else {
            b
        };
        let lambda = b_used.log2();
        let f = lambda - lambda.floor();
        if !(2.0 / 256.0..=1.0 - 1e-3).contains(&f) || (wanted - wanted.floor() - 0.5).abs() < 1e-3
        {
            continue;
        }
        let c = counts(&feline(max_aniso.max(1.0001)), axis(a, b));
        let n = u64::from(n);
        assert_eq!(ftp(&c), (8 * n, 2 * n, n, 1), "{a} x {b} limit {max_aniso}");
    }

    // EWA with a zero footprint at a texel centre: the reconstruction disc holds one
    // texel, returned exactly.
    let ewa = Sampler::anisotropic(Wrap::Repeat, AnisoMethod::Ewa, 16.0);
    let mut c = FetchCounters::default();
    let r = sample_grad(
        &tex,
        &ewa,
        10.5 / 256.0,
        20.5 / 256.0,
        [0.0; 2],
        [0.0; 2],
        &mut c,
    );
    assert_eq!((c.texel_fetches, c.probes), (1, 1));
    assert_eq!(r.to_array(), unorm(tex.texel(10, 20)));

    // Border texels are not fetches.
    let small = noise_texture(4, 4, Format::Rgba8Unorm, &mut rng);
    let border = Sampler::bilinear(Wrap::ClampToBorder);
    let mut c = FetchCounters::default();
    let _ = sample_lod(&small, &border, -0.5, 0.5, 0.0, &mut c);
    assert_eq!((c.texel_fetches, c.border_texels), (0, 4));
    let mut c = FetchCounters::default();
    // u = 0: texels -1 (border) and 0; v = 2.5: rows 2 (and 3 with weight 0).
    let _ = sample_lod(&small, &border, 0.0, 0.625, 0.0, &mut c);
    assert_eq!((c.texel_fetches, c.border_texels), (2, 2));
    let mut c = FetchCounters::default();
    let _ = sample_lod(
        &small,
        &Sampler::nearest(Wrap::ClampToBorder),
        1.5,
        0.5,
        0.0,
        &mut c,
    );
    assert_eq!((c.texel_fetches, c.border_texels), (0, 1));
}

#[test]
fn levels_are_built_lazily() {
    let mut rng = Rng::new(16);
    let fresh = |rng: &mut Rng| noise_texture(256, 256, Format::Rgba8Unorm, rng);
    let tri = Sampler::trilinear(Wrap::Repeat);
    let d = |texels: f32| texels / 256.0;
    // Magnified: nothing built.
    let tex = fresh(&mut rng);
    assert_eq!(tex.levels_built(), 1);
    let _ = sample_grad(
        &tex,
        &tri,
        0.5,
        0.5,
        [d(0.5), 0.0],
        [0.0, d(0.5)],
        &mut NoCounters,
    );
    assert_eq!(tex.levels_built(), 1);
    // lambda = 2.5 trilinear: levels 2 and 3, so 1..=3 are built.
    let x = d(2.5f32.exp2());
    let _ = sample_grad(&tex, &tri, 0.5, 0.5, [x, 0.0], [0.0, x], &mut NoCounters);
    assert_eq!(tex.levels_built(), 4);
    let _ = sample_grad(&tex, &tri, 0.1, 0.9, [x, 0.0], [0.0, x], &mut NoCounters);
    assert_eq!(tex.levels_built(), 4);
    // Integer lambda 5 reads level 5 only (6 is not built).
    let _ = sample_lod(&tex, &tri, 0.5, 0.5, 5.0, &mut NoCounters);
    assert_eq!(tex.levels_built(), 6);
    // No mipmaps: never built, however minified.
    let tex = fresh(&mut rng);
    for smp in [
        Sampler::bilinear(Wrap::Repeat),
        Sampler::nearest(Wrap::MirroredRepeat),
    ] {
        let _ = sample_grad(
            &tex,
            &smp,
            0.5,
            0.5,
            [1.0, 0.0],
            [0.0, 1.0],
            &mut NoCounters,
        );
        let _ = sample_lod(&tex, &smp, 0.5, 0.5, 7.0, &mut NoCounters);
    }
    assert_eq!(tex.levels_built(), 1);
    // A quad minified to lambda 5.5: up to level 6.
    let x = d(5.5f32.exp2());
    let q = QuadCoords::new([0.2, 0.2 + x, 0.2, 0.2 + x], [0.3, 0.3, 0.3 + x, 0.3 + x]);
    let _ = sample_quad(&tex, &tri, &q, 0b1111, &mut NoCounters);
    assert_eq!(tex.levels_built(), 7);
    // The last level.
    let _ = sample_lod(&tex, &tri, 0.5, 0.5, 100.0, &mut NoCounters);
    assert_eq!(tex.levels_built(), tex.level_count());
}

// ---------------------------------------------------------------------------------
// Pyramids
// ---------------------------------------------------------------------------------

/// Mesa's glGenerateMipmap rule, computed here: `h(h(a, b), h(c, d))` with
/// `h(p, q) = (p + q + 1) >> 1`, `a, b` from row `2y`, `c, d` from row `2y + 1`; an axis
/// of one texel reuses its texel.
fn mesa_next(prev: &[u8], w: u32, h: u32) -> (Vec<u8>, u32, u32) {
    let (nw, nh) = ((w / 2).max(1), (h / 2).max(1));
    let hh = |p: u8, q: u8| ((u16::from(p) + u16::from(q) + 1) >> 1) as u8;
    let at = |x: u32, y: u32, c: usize| prev[((y * w + x) * 4) as usize + c];
    let mut out = Vec::with_capacity((nw * nh * 4) as usize);
    for y in 0..nh {
        let (y0, y1) = if h == 1 { (0, 0) } else { (2 * y, 2 * y + 1) };
        for x in 0..nw {
            let (x0, x1) = if w == 1 { (0, 0) } else { (2 * x, 2 * x + 1) };
            for c in 0..4 {
                out.push(hh(
                    hh(at(x0, y0, c), at(x1, y0, c)),
                    hh(at(x0, y1, c), at(x1, y1, c)),
                ));
            }
        }
    }
    (out, nw, nh)
}

fn assert_mesa_pyramid(tex: &Texture) {
    let (mut data, mut w, mut h) = (tex.as_bytes().to_vec(), tex.width(), tex.height());
    for n in 1..tex.level_count() {
        (data, w, h) = mesa_next(&data, w, h);
        let lvl = tex.level(n);
        assert_eq!((lvl.width(), lvl.height()), (w, h), "level {n} size");
        assert!(
            lvl.bytes() == Some(&data[..]),
            "{tex:?}: level {n} differs from Mesa's rule"
        );
    }
    assert_eq!((w, h), (1, 1));
}

#[test]
fn box_pyramid_matches_mesa_bit_for_bit() {
    let checker = scenes::checker_texture();
    assert_eq!(checker.level_count(), 11);
    assert_mesa_pyramid(&checker);
    let mut rng = Rng::new(17);
    for (w, h) in [
        (2, 2),
        (16, 16),
        (256, 256),
        (64, 8),
        (8, 64),
        (1, 32),
        (128, 1),
        (512, 2),
    ] {
        let tex = noise_texture(w, h, Format::Rgba8Unorm, &mut rng);
        assert_mesa_pyramid(&tex);
    }
    // The rule differs from the symmetric box `(a + b + c + d + 2) >> 2` at the
    // checker's level 6 (so the test can tell them apart).
    let sym = |a: u8, b: u8, c: u8, d: u8| {
        ((u16::from(a) + u16::from(b) + u16::from(c) + u16::from(d) + 2) >> 2) as u8
    };
    let lvl6: Vec<u8> = checker.level(6).bytes().unwrap().to_vec();
    let l5 = checker.level(5);
    let b5 = l5.bytes().unwrap();
    let w5 = l5.width();
    let at = |x: u32, y: u32, c: usize| b5[((y * w5 + x) * 4) as usize + c];
    let differs = (0..lvl6.len()).any(|i| {
        let (p, c) = ((i / 4) as u32, i % 4);
        let (x, y) = (p % (w5 / 2), p / (w5 / 2));
        sym(
            at(2 * x, 2 * y, c),
            at(2 * x + 1, 2 * y, c),
            at(2 * x, 2 * y + 1, c),
            at(2 * x + 1, 2 * y + 1, c),
        ) != lvl6[i]
    });
    assert!(
        differs,
        "level 6 of the checker is where Mesa's rule and the symmetric box part"
    );
}

/// How far the box pyramid of a linear ramp `(x + 1/2) / w0` may depart from the
/// centred ramp at level `n`.
///
/// Halving an odd axis `m = 2k + 1` to `k` texels weighs source texels `2o, 2o+1, 2o+2`
/// by their overlaps `((k - o), k, (o + 1)) / m`; their centroid is
/// `((4o + 2)(k + 1) + 1/2) / m`, off the footprint centre `(o + 1/2) m / k` by
/// `(k - 2o - 1) / (2 k m)`, at most `1/20` of a source texel (at `k = 2`, `o = 0`), and
/// zero on average (the level is not shifted, its edge texels are pulled inwards).
/// On a ramp of slope `1 / w_j` per texel that is at most `0.05 / w_j` per odd halving;
/// even halvings are exactly centred; errors already present are averaged, not grown.
fn odd_box_bound(w0: u32, n: u32) -> f32 {
    let (mut e, mut w) = (0.0, w0);
    for _ in 0..n {
        if w % 2 == 1 && w > 1 {
            e += 0.05 / w as f32;
        }
        w = (w / 2).max(1);
    }
    e
}

#[test]
fn npot_pyramids_halve_with_floor_and_are_not_shifted() {
    for (w, h) in [
        (300u32, 5u32),
        (37, 23),
        (7, 1),
        (1, 9),
        (5, 5),
        (13, 6),
        (1000, 3),
    ] {
        // Float: R = (x + 1/2) / w, G = (y + 1/2) / h, so every level must hold the
        // same linear function of its own texel centres.
        let data: Vec<f32> = (0..w * h)
            .flat_map(|i| {
                let (x, y) = (i % w, i / w);
                [
                    (x as f32 + 0.5) / w as f32,
                    (y as f32 + 0.5) / h as f32,
                    0.25,
                    1.0,
                ]
            })
            .collect();
        let tex = Texture::from_rgba32f(w, h, data).unwrap();
        let levels = 32 - w.max(h).leading_zeros();
        assert_eq!(tex.level_count(), levels, "{w}x{h}");
        for n in 0..levels {
            let lvl = tex.level(n);
            let (lw, lh) = ((w >> n).max(1), (h >> n).max(1));
            assert_eq!((lvl.width(), lvl.height()), (lw, lh), "{w}x{h} level {n}");
            let f = lvl.floats().unwrap();
            for y in 0..lh {
                for x in 0..lw {
                    let i = ((y * lw + x) * 4) as usize;
                    let (rx, ry) = ((x as f32 + 0.5) / lw as f32, (y as f32 + 0.5) / lh as f32);
                    let (ex, ey) = (odd_box_bound(w, n) + 1e-5, odd_box_bound(h, n) + 1e-5);
                    assert!(
                        (f[i] - rx).abs() <= ex,
                        "{w}x{h} level {n} ({x}, {y}): R {} vs {rx}",
                        f[i]
                    );
                    assert!(
                        (f[i + 1] - ry).abs() <= ey,
                        "{w}x{h} level {n} ({x}, {y}): G {} vs {ry}",
                        f[i + 1]
                    );
                    assert_eq!(&f[i + 2..i + 4], &[0.25, 1.0]);
                }
            }
        }
        assert_eq!(
            (
                tex.level(levels - 1).width(),
                tex.level(levels - 1).height()
            ),
            (1, 1)
        );
        // UNORM8: the same ramps within rounding (each level may add half a step of
        // rounding and Mesa's rule up to 3/4 of a step of upward bias) and the odd-box
        // bound.
        let tex = Texture::from_fn(w, h, |x, y| {
            [
                (255.0 * (x as f32 + 0.5) / w as f32).round() as u8,
                (255.0 * (y as f32 + 0.5) / h as f32).round() as u8,
                9,
                255,
            ]
        })
        .unwrap();
        for n in 0..levels {
            let lvl = tex.level(n);
            let (lw, lh) = (lvl.width(), lvl.height());
            let b = lvl.bytes().unwrap();
            let tol = 0.5 + 1.25 * n as f32;
            for y in 0..lh {
                for x in 0..lw {
                    let i = ((y * lw + x) * 4) as usize;
                    let rx = 255.0 * (x as f32 + 0.5) / lw as f32;
                    let ry = 255.0 * (y as f32 + 0.5) / lh as f32;
                    let (tx, ty) = (
                        tol + 255.0 * odd_box_bound(w, n),
                        tol + 255.0 * odd_box_bound(h, n),
                    );
                    assert!(
                        (f32::from(b[i]) - rx).abs() <= tx,
                        "{w}x{h} level {n} ({x}, {y}): R {} vs {rx}",
                        b[i]
                    );
                    assert!(
                        (f32::from(b[i + 1]) - ry).abs() <= ty,
                        "{w}x{h} level {n} ({x}, {y}): G {} vs {ry}",
                        b[i + 1]
                    );
                    assert_eq!(&b[i + 2..i + 4], &[9, 255]);
                }
            }
        }
    }
}

// ---------------------------------------------------------------------------------
// The verifier's own rules
// ---------------------------------------------------------------------------------

#[test]
fn both_nearest_mip_roundings_and_both_filter_branches_are_admissible() {
    let mut rng = Rng::new(18);
    let tex = noise_texture(64, 64, Format::Rgba8Unorm, &mut rng);
    let near = Sampler {
        mipmap_mode: MipmapMode::Nearest,
        ..Sampler::bilinear(Wrap::Repeat)
    };
    let mut v = Verifier::new(&tex, near, Precision::strict());
    let mut distinct = 0;
    for _ in 0..300 {
        let (s, t) = (rng.unit() as f32, rng.unit() as f32);
        // d' = 1.5: level 1 (ceil(d' + 1/2) - 1) and level 2 (floor(d' + 1/2)) both pass.
        let l = Lookup {
            s,
            t,
            lod: LookupLod::Explicit(1.5),
        };
        let at1 = sample_lod(&tex, &near, s, t, 1.2, &mut NoCounters).to_array();
        let at2 = sample_lod(&tex, &near, s, t, 1.8, &mut NoCounters).to_array();
        assert!(v.verify(&l, at1).is_ok() && v.verify(&l, at2).is_ok());
        // d' = 1.2: only level 1.
        let l = Lookup {
            s,
            t,
            lod: LookupLod::Explicit(1.2),
        };
        if max_diff(at1, at2) > FAR {
            assert!(v.verify(&l, at2).is_err());
            distinct += 1;
        }
    }
    assert!(distinct > 200);
    // lambda = 0: magnified (mag filter) or minified (min filter) both pass; at
    // lambda = 0.5 only the min filter.
    let smp = Sampler {
        min_lod: -10.0,
        ..Sampler::nearest(Wrap::Repeat).with_filters(Filter::Nearest, Filter::Linear)
    };
    v.set_sampler(smp);
    let mut distinct = 0;
    for _ in 0..300 {
        let (s, t) = (rng.unit() as f32, rng.unit() as f32);
        let mag = sample_lod(&tex, &smp, s, t, -1.0, &mut NoCounters).to_array();
        let min = sample_lod(&tex, &smp, s, t, 1e-3, &mut NoCounters).to_array();
        let l = Lookup {
            s,
            t,
            lod: LookupLod::Explicit(0.0),
        };
        assert!(v.verify(&l, mag).is_ok() && v.verify(&l, min).is_ok());
        let l = Lookup {
            s,
            t,
            lod: LookupLod::Explicit(0.5),
        };
        if max_diff(mag, min) > FAR {
            assert!(v.verify(&l, mag).is_err());
            let l = Lookup {
                s,
                t,
                lod: LookupLod::Explicit(-0.5),
            };
            assert!(v.verify(&l, min).is_err());
            distinct += 1;
        }
    }
    assert!(distinct > 200);
}

#[test]
fn spec_lod_model_accepts_every_formula_and_the_formula_model_tells_them_apart() {
    let mut rng = Rng::new(19);
    let tex = noise_texture(256, 256, Format::Rgba8Unorm, &mut rng);
    let spec = Precision::conformance();
    let mut told_apart = 0;
    for _ in 0..3000 {
        let made = rng.pick(&FORMULAS);
        let checked = rng.pick(&FORMULAS);
        let smp = Sampler {
            lod_formula: made,
            ..Sampler::trilinear(Wrap::Repeat)
        };
        let (s, t) = (rng.unit() as f32, rng.unit() as f32);
        // Rotated, anisotropic footprints, where the formulas differ most.
        let (rho, a) = (2f64.powf(rng.range(0.5, 6.0)), rng.range(0.0, 6.3));
        let minor = rho / rng.range(1.0, 4.0);
        let ddx = [
            (rho * a.cos() / 256.0) as f32,
            (rho * a.sin() / 256.0) as f32,
        ];
        let ddy = [
            (-minor * a.sin() / 256.0) as f32,
            (minor * a.cos() / 256.0) as f32,
        ];
        let r = sample_grad(&tex, &smp, s, t, ddx, ddy, &mut NoCounters).to_array();
        let l = Lookup {
            s,
            t,
            lod: LookupLod::Gradients { ddx, ddy },
        };
        let other = Sampler {
            lod_formula: checked,
            ..smp
        };
        let mut v = Verifier::new(&tex, other, spec);
        assert!(
            v.verify(&l, r).is_ok(),
            "{made:?} result under the spec range"
        );
        v.set_precision(Precision::strict());
        if v.verify(&l, r).is_err() {
            assert_ne!(made, checked);
            told_apart += 1;
        }
    }
    assert!(told_apart > 300, "{told_apart}");
}

/// An `f32` from a mix of ordinary, extreme and non-finite values.
fn wild(rng: &mut Rng) -> f32 {
    match rng.below(8) {
        0 => f32::NAN,
        1 => {
            if rng.chance(0.5) {
                f32::INFINITY
            } else {
                f32::NEG_INFINITY
            }
        }
        2 => f32::from_bits(rng.next() as u32),
        3 => {
            if rng.chance(0.5) {
                f32::MAX
            } else {
                -f32::MIN_POSITIVE
            }
        }
        4 => 0.0,
        _ => rng.range(-4.0, 4.0) as f32,
    }
}

#[test]
fn no_input_panics_the_unit_or_the_verifier() {
    let mut rng = Rng::new(20);
    let pool = texture_pool(&mut rng);
    for i in 0..30_000 {
        let tex = &pool[rng.below(pool.len() as u64) as usize];
        let (mag, min, mip) = (rng.pick(&FILTERS), rng.pick(&FILTERS), rng.pick(&MIPS));
        let mut smp = random_sampler(&mut rng, mag, min, mip, 20);
        if rng.chance(0.5) {
            smp.lod_bias = wild(&mut rng);
            smp.min_lod = wild(&mut rng);
            smp.max_lod = wild(&mut rng);
            smp.base_level = rng.pick(&[0, 1, 5, u32::MAX]);
            smp.sub_texel_bits = rng.pick(&[0, 8, 9, 255]);
            smp.mipmap_bits = rng.pick(&[0, 8, 9, 255]);
            smp.border = BorderColor::Custom([wild(&mut rng), 0.5, 2.0, -1.0]);
        }
        if rng.chance(0.5) {
            smp.max_anisotropy = if rng.chance(0.3) {
                wild(&mut rng)
            } else {
                rng.range(1.0, 100.0) as f32
            };
            smp.aniso = rng.pick(&[AnisoMethod::Spec, AnisoMethod::Feline, AnisoMethod::Ewa]);
            // Keep EWA's loop bounded in time: its box is capped, but not its count.
            if smp.aniso == AnisoMethod::Ewa && i % 4 != 0 {
                smp.max_anisotropy = 1.0;
            }
        }
        let (s, t) = (wild(&mut rng), wild(&mut rng));
        let ddx = [wild(&mut rng), wild(&mut rng)];
        let ddy = [wild(&mut rng), wild(&mut rng)];
        let lod = wild(&mut rng);
        let mut c = FetchCounters::default();
        let r1 = sample_grad(tex, &smp, s, t, ddx, ddy, &mut c);
        let r2 = sample_lod(tex, &smp, s, t, lod, &mut c);
        let q = QuadCoords::new(
            [s, ddx[0], ddy[0], wild(&mut rng)],
            [t, ddx[1], ddy[1], wild(&mut rng)],
        );
        let _ = sample_quad(tex, &smp, &q, 0b1111, &mut c);
        let mut v = Verifier::new(tex, smp, Precision::strict());
        let _ = v.verify(
            &Lookup {
                s,
                t,
                lod: LookupLod::Gradients { ddx, ddy },
            },
            r1.to_array(),
        );
        let _ = v.verify(
            &Lookup {
                s,
                t,
                lod: LookupLod::Explicit(lod),
            },
            r2.to_array(),
        );
        let _ = v.verify_hull(r1.to_array());
    }
}
