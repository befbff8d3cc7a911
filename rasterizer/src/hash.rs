//! Counter-based random numbers: a hash of (pixel, sample, seed).
//!
//! Sample jitter must be reproducible and independent of the thread count, so
//! there is no random-number *state*: the value for a sample is a pure function
//! of its pixel, its index inside the pixel, the axis and the seed. The mixer is
//! the 64-bit finaliser of SplitMix64 (multiply-xorshift, a bijection on
//! `u64` with full avalanche), applied after folding each input in.

/// Mixes one 64-bit word (a bijection; every input bit affects every output
/// bit).
#[inline]
#[must_use]
pub const fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A 64-bit hash of pixel `(px, py)`, sample index `sample` and `seed`.
///
/// Each input is added to a distinct odd multiple of the golden-ratio
/// increment and mixed before the next is folded in, so permuting the inputs
/// changes the result.
#[inline]
#[must_use]
pub const fn hash_sample(px: u32, py: u32, sample: u32, seed: u64) -> u64 {
    const GOLDEN: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut h = mix64(seed.wrapping_add(GOLDEN));
    h = mix64(h ^ (px as u64).wrapping_add(GOLDEN.wrapping_mul(3)));
    h = mix64(h ^ (py as u64).wrapping_add(GOLDEN.wrapping_mul(5)));
    mix64(h ^ (sample as u64).wrapping_add(GOLDEN.wrapping_mul(7)))
}

/// Splits a hash into two uniform 32-bit words (x and y).
#[inline]
#[must_use]
pub const fn split(h: u64) -> (u32, u32) {
    (h as u32, (h >> 32) as u32)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mix_is_a_bijection_on_a_sample_and_avalanches() {
        let mut seen: Vec<u64> = (0..4096u64).map(mix64).collect();
        seen.sort_unstable();
        seen.dedup();
        assert_eq!(seen.len(), 4096);
        // Flipping one input bit flips about half of the output bits.
        let mut total = 0u32;
        for bit in 0..64 {
            total += (mix64(12345) ^ mix64(12345 ^ (1 << bit))).count_ones();
        }
        let mean = f64::from(total) / 64.0;
        assert!((24.0..=40.0).contains(&mean), "{mean}");
    }

    #[test]
    fn inputs_are_not_interchangeable() {
        assert_ne!(hash_sample(1, 2, 3, 4), hash_sample(2, 1, 3, 4));
        assert_ne!(hash_sample(1, 2, 3, 4), hash_sample(1, 2, 4, 3));
        assert_ne!(hash_sample(0, 0, 0, 0), hash_sample(0, 0, 0, 1));
        assert_eq!(hash_sample(7, 8, 9, 10), hash_sample(7, 8, 9, 10));
    }

    #[test]
    fn low_bits_are_uniform() {
        // 64 buckets of the low 6 bits over 64k pixels: a chi-square statistic
        // with 63 degrees of freedom stays below 120 (p < 1e-5) for a uniform
        // source; a constant or strided source gives thousands.
        let mut buckets = [0u32; 64];
        for py in 0..256 {
            for px in 0..256 {
                let (x, _) = split(hash_sample(px, py, 0, 99));
                buckets[(x & 63) as usize] += 1;
            }
        }
        let e = 65536.0 / 64.0;
        let chi2: f64 = buckets
            .iter()
            .map(|&n| (f64::from(n) - e).powi(2) / e)
            .sum();
        assert!(chi2 < 120.0, "{chi2}");
    }
}
