//! Sample positions: where inside a pixel the scene is sampled.
//!
//! Two families share one interface, [`SampleOffsets`]: per *target pixel*
//! (a cell of the grid the rasterizer walks), a list of sample offsets from the
//! cell's centre, in 1/256 of a cell ([`crate::fixed::SUBPIXEL_ONE`] units, the
//! rasterizer's sub-pixel precision).
//!
//! * Supersampling renders the K×K sample grid itself as the target, so a cell
//!   is one *stratum* of an output pixel and holds one sample. [`GridOffsets`]
//!   places it: at the stratum centre (regular grid), jittered by `J` of the
//!   stratum (`J = 1` is stratified sampling), on a rotated grid, or on a
//!   scrambled (0,2)-sequence.
//! * MSAA keeps the pixel grid and gives each cell N samples at the standard
//!   Vulkan / Direct3D positions ([`MsaaOffsets`]).
//!
//! Every offset lies in `[-128, 127]` per axis, so a sample never leaves its
//! cell (a stratum keeps exactly one sample). Random numbers come from
//! [`crate::hash::hash_sample`] of (output pixel, sample index, seed).

use crate::fixed::SUBPIXEL_HALF;
use crate::hash::{hash_sample, split};

/// Largest supersampling factor K (K×K samples per pixel).
pub const MAX_SSAA: u32 = 8;

/// Most samples per target cell (MSAA 8).
pub const MAX_CELL_SAMPLES: usize = 8;

/// Largest `|offset|` of a sample from its cell centre, per axis, sub-pixel
/// units: half a cell. Offsets are in `[-MAX_OFFSET, MAX_OFFSET - 1]`.
pub const MAX_OFFSET: i64 = SUBPIXEL_HALF;

/// Where the sample of each stratum goes (supersampling).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SamplePattern {
    /// A regular K×K grid, each sample displaced by a uniform random offset of
    /// up to `jitter / 2` of a stratum per axis: 0 is the regular grid, 1 is
    /// stratified sampling (uniform inside each stratum).
    Grid {
        /// Jitter amount J in `[0, 1]`.
        jitter: f32,
    },
    /// The rotated grid generalised to K×K: the sample of stratum `(i, j)`
    /// (column, row) sits at `((j + ½)/K, (i + ½)/K)` inside it, so every one of
    /// the K² sub-columns and sub-rows of the pixel holds exactly one sample
    /// (N-rooks). K = 2 is the classic 4-sample rotated grid. Deterministic.
    Rotated,
    /// A (0,2)-sequence in base 2 (van der Corput × Sobol'), randomised per
    /// pixel by a digital shift (XOR) from the hash: every elementary interval
    /// of area 1/K² holds one sample. K must be a power of two.
    Sobol,
}

impl SamplePattern {
    /// Short name (`grid`, `rotated`, `sobol`).
    #[must_use]
    pub fn name(&self) -> &'static str {
        match self {
            Self::Grid { .. } => "grid",
            Self::Rotated => "rotated",
            Self::Sobol => "sobol",
        }
    }
}

/// Sample offsets per target cell, chosen once per frame.
pub trait SampleOffsets: Sync {
    /// Samples per cell, 1..=[`MAX_CELL_SAMPLES`].
    fn count(&self) -> usize;

    /// The offsets `[dx, dy]` (sub-pixel units, from the cell centre) of the
    /// samples of cell `(cx, cy)`; only the first [`Self::count`] are written.
    fn offsets(&self, cx: u32, cy: u32, out: &mut [[i64; 2]; MAX_CELL_SAMPLES]);

    /// Largest `|dx|` or `|dy|` this pattern produces (bounds the dilation of
    /// the triangles for conservative rasterization).
    fn max_offset(&self) -> i64;
}

/// Supersampling positions: one sample per cell of the K×K-refined grid.
#[derive(Clone, Debug)]
pub struct GridOffsets {
    k: u32,
    seed: u64,
    kind: GridKind,
}

#[derive(Clone, Debug)]
enum GridKind {
    /// `jitter · 2^16`, an integer so the offset is exact integer arithmetic.
    Jitter(u64),
    /// Offsets per stratum `(j·K + i)`, fixed for every pixel.
    Table(Vec<[i64; 2]>),
    /// `log2 K` and the unshifted net: the point of stratum `(b·K + a)`.
    Sobol(u32, Vec<[u32; 2]>),
}

/// Invalid sample-position settings.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PatternError {
    /// K outside `1..=MAX_SSAA`.
    #[error("supersampling factor {0} must be in 1..={MAX_SSAA}")]
    Factor(u32),
    /// Jitter not in `[0, 1]` (or NaN).
    #[error("jitter {0} must be in [0, 1]")]
    Jitter(f32),
    /// The (0,2)-sequence needs K = 1, 2, 4 or 8.
    #[error("the sobol pattern needs a power-of-two supersampling factor (1, 2, 4, 8), not {0}")]
    SobolFactor(u32),
}

impl GridOffsets {
    /// Positions for K×K supersampling.
    ///
    /// # Errors
    /// [`PatternError`] for K outside 1..=8, jitter outside [0, 1], or the
    /// Sobol pattern with K not a power of two.
    pub fn new(k: u32, pattern: SamplePattern, seed: u64) -> Result<Self, PatternError> {
        if !(1..=MAX_SSAA).contains(&k) {
            return Err(PatternError::Factor(k));
        }
        let kind = match pattern {
            SamplePattern::Grid { jitter } => {
                if !(0.0..=1.0).contains(&jitter) {
                    return Err(PatternError::Jitter(jitter));
                }
                // Exact for J with at most 16 fraction bits; others round to
                // the nearest 2^-16, far below the 1/256 offset resolution.
                GridKind::Jitter((f64::from(jitter) * 65536.0).round() as u64)
            }
            SamplePattern::Rotated => {
                let kf = f64::from(k);
                let table = (0..k * k)
                    .map(|s| {
                        let (i, j) = (f64::from(s % k), f64::from(s / k));
                        let off = |t: f64| (((t + 0.5) / kf - 0.5) * 256.0).round() as i64;
                        [off(j), off(i)]
                    })
                    .collect();
                GridKind::Table(table)
            }
            SamplePattern::Sobol => {
                if !k.is_power_of_two() {
                    return Err(PatternError::SobolFactor(k));
                }
                let m = k.trailing_zeros();
                let mut table = vec![[0u32; 2]; (k * k) as usize];
                for i in 0..k * k {
                    let p = sobol02(i);
                    let (a, b) = (stratum(p[0], m), stratum(p[1], m));
                    table[(b * k + a) as usize] = p;
                }
                GridKind::Sobol(m, table)
            }
        };
        Ok(Self { k, seed, kind })
    }

    /// The supersampling factor K.
    #[must_use]
    pub fn factor(&self) -> u32 {
        self.k
    }

    /// Whether every sample sits at its stratum centre (jitter 0): the frame
    /// then takes the regular rasterization path.
    #[must_use]
    pub fn is_regular(&self) -> bool {
        matches!(self.kind, GridKind::Jitter(0))
    }

    /// The offset of the sample in grid cell `(sx, sy)` from the cell centre,
    /// in sub-pixel units of the grid, each in `[-128, 127]`.
    #[inline]
    #[must_use]
    pub fn offset(&self, sx: u32, sy: u32) -> [i64; 2] {
        let k = self.k;
        let (px, py) = (sx / k, sy / k);
        let (a, b) = (sx % k, sy % k);
        let index = b * k + a;
        match &self.kind {
            GridKind::Jitter(j) => {
                let (ux, uy) = split(hash_sample(px, py, index, self.seed));
                // u·J·256 − J·128 with u = ux/2^32 and J = j/2^16, floored:
                // in [−128, 127] because u < 1 and J ≤ 1.
                let off = |u: u32| {
                    let scaled = (u64::from(u) * j) >> 40; // u·J·2^8, floor
                                                           // J slightly below 1 could reach 128 (the next stratum's
                                                           // edge): clamp to keep the sample inside its own stratum.
                    (scaled as i64 - ((j * 128) >> 16) as i64).min(MAX_OFFSET - 1)
                };
                [off(ux), off(uy)]
            }
            GridKind::Table(t) => t[index as usize],
            GridKind::Sobol(m, table) => {
                let (hx, hy) = split(hash_sample(px, py, u32::MAX, self.seed));
                // The shifted net's point in stratum (a, b) is the unshifted
                // point of stratum (a ^ top(hx), b ^ top(hy)), shifted.
                let (ta, tb) = (stratum(hx, *m), stratum(hy, *m));
                let p = table[((b ^ tb) * k + (a ^ ta)) as usize];
                let (x, y) = (p[0] ^ hx, p[1] ^ hy);
                debug_assert_eq!((stratum(x, *m), stratum(y, *m)), (a, b));
                let frac = |v: u32| ((u64::from(v) << m) as u32 >> 24) as i64 - 128;
                [frac(x), frac(y)]
            }
        }
    }

    /// The unquantised position of grid sample `(sx, sy)` inside its output
    /// pixel, in `[0, 1)²` (for tests of the pattern's structure).
    #[must_use]
    pub fn position_in_pixel(&self, sx: u32, sy: u32) -> [f64; 2] {
        let o = self.offset(sx, sy);
        let kf = f64::from(self.k);
        [
            (f64::from(sx % self.k) + 0.5 + o[0] as f64 / 256.0) / kf,
            (f64::from(sy % self.k) + 0.5 + o[1] as f64 / 256.0) / kf,
        ]
    }

    /// The full-precision (0,2)-sequence point of pixel `(px, py)`, stratum
    /// `index` (Sobol pattern only; `None` otherwise), as 32-bit fractions.
    #[must_use]
    pub fn sobol_point(&self, px: u32, py: u32, index: u32) -> Option<[u32; 2]> {
        let GridKind::Sobol(m, table) = &self.kind else {
            return None;
        };
        let k = self.k;
        let (a, b) = (index % k, index / k);
        let (hx, hy) = split(hash_sample(px, py, u32::MAX, self.seed));
        let (ta, tb) = (stratum(hx, *m), stratum(hy, *m));
        let p = table[((b ^ tb) * k + (a ^ ta)) as usize];
        Some([p[0] ^ hx, p[1] ^ hy])
    }
}

impl SampleOffsets for GridOffsets {
    fn count(&self) -> usize {
        1
    }

    #[inline]
    fn offsets(&self, cx: u32, cy: u32, out: &mut [[i64; 2]; MAX_CELL_SAMPLES]) {
        out[0] = self.offset(cx, cy);
    }

    fn max_offset(&self) -> i64 {
        MAX_OFFSET
    }
}

/// The top `m` bits of a 32-bit fraction: its stratum among `2^m`.
#[inline]
fn stratum(v: u32, m: u32) -> u32 {
    if m == 0 {
        0
    } else {
        v >> (32 - m)
    }
}

/// Point `i` of the base-2 (0,2)-sequence: (van der Corput, Sobol' dimension
/// 2), as 32-bit fractions. The first `2^m` points form a (0, m, 2)-net.
#[must_use]
pub fn sobol02(i: u32) -> [u32; 2] {
    let x = i.reverse_bits();
    // Sobol' dimension 2 (primitive polynomial x + 1): direction numbers
    // v_1 = 2^31, v_{k+1} = v_k ^ (v_k >> 1).
    let (mut y, mut v, mut n) = (0u32, 1u32 << 31, i);
    while n != 0 {
        if n & 1 == 1 {
            y ^= v;
        }
        v ^= v >> 1;
        n >>= 1;
    }
    [x, y]
}

/// MSAA sample counts with standard positions.
pub const MSAA_COUNTS: [u32; 3] = [2, 4, 8];

/// The standard sample positions (Vulkan "Standard Sample Locations", the same
/// as Direct3D's), in 1/16 pixel from the pixel's top-left corner, y down.
const STANDARD_2: [[i64; 2]; 2] = [[12, 12], [4, 4]];
const STANDARD_4: [[i64; 2]; 4] = [[6, 2], [14, 6], [2, 10], [10, 14]];
const STANDARD_8: [[i64; 2]; 8] = [
    [9, 5],
    [7, 11],
    [13, 9],
    [5, 3],
    [3, 13],
    [1, 7],
    [11, 15],
    [15, 1],
];

/// MSAA positions: N samples per pixel at the standard locations.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MsaaOffsets {
    n: usize,
    offsets: [[i64; 2]; MAX_CELL_SAMPLES],
}

impl MsaaOffsets {
    /// Standard positions for `n` = 2, 4 or 8 samples; `None` otherwise.
    #[must_use]
    pub fn standard(n: u32) -> Option<Self> {
        let table: &[[i64; 2]] = match n {
            2 => &STANDARD_2,
            4 => &STANDARD_4,
            8 => &STANDARD_8,
            _ => return None,
        };
        let mut offsets = [[0; 2]; MAX_CELL_SAMPLES];
        for (o, p) in offsets.iter_mut().zip(table) {
            // 1/16 from the corner → 1/256 from the centre.
            *o = [p[0] * 16 - SUBPIXEL_HALF, p[1] * 16 - SUBPIXEL_HALF];
        }
        Some(Self {
            n: table.len(),
            offsets,
        })
    }

    /// The offsets from the pixel centre, sub-pixel units.
    #[must_use]
    pub fn as_slice(&self) -> &[[i64; 2]] {
        &self.offsets[..self.n]
    }
}

impl SampleOffsets for MsaaOffsets {
    fn count(&self) -> usize {
        self.n
    }

    #[inline]
    fn offsets(&self, _cx: u32, _cy: u32, out: &mut [[i64; 2]; MAX_CELL_SAMPLES]) {
        *out = self.offsets;
    }

    fn max_offset(&self) -> i64 {
        self.as_slice()
            .iter()
            .flat_map(|o| o.iter())
            .map(|v| v.abs())
            .max()
            .unwrap_or(0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const PATTERNS: [SamplePattern; 5] = [
        SamplePattern::Grid { jitter: 0.0 },
        SamplePattern::Grid { jitter: 0.5 },
        SamplePattern::Grid { jitter: 1.0 },
        SamplePattern::Rotated,
        SamplePattern::Sobol,
    ];

    #[test]
    fn jitter_zero_is_the_regular_grid() {
        for k in 1..=MAX_SSAA {
            let g = GridOffsets::new(k, SamplePattern::Grid { jitter: 0.0 }, 5).unwrap();
            assert!(g.is_regular());
            for sy in 0..3 * k {
                for sx in 0..3 * k {
                    assert_eq!(g.offset(sx, sy), [0, 0]);
                }
            }
        }
    }

    #[test]
    fn every_pattern_keeps_one_sample_in_each_stratum() {
        for k in 1..=MAX_SSAA {
            for p in PATTERNS {
                let Ok(g) = GridOffsets::new(k, p, 11) else {
                    assert!(matches!(p, SamplePattern::Sobol) && !k.is_power_of_two());
                    continue;
                };
                for py in 0..6 {
                    for px in 0..6 {
                        let mut hit = vec![0u32; (k * k) as usize];
                        for s in 0..k * k {
                            let (sx, sy) = (px * k + s % k, py * k + s / k);
                            let o = g.offset(sx, sy);
                            assert!(o.iter().all(|v| (-128..=127).contains(v)), "{p:?} {o:?}");
                            let pos = g.position_in_pixel(sx, sy);
                            let a = (pos[0] * f64::from(k)).floor() as usize;
                            let b = (pos[1] * f64::from(k)).floor() as usize;
                            hit[b * k as usize + a] += 1;
                        }
                        assert!(hit.iter().all(|&n| n == 1), "{p:?} K={k}: {hit:?}");
                    }
                }
            }
        }
    }

    #[test]
    fn stratified_jitter_spreads_uniformly_over_the_stratum() {
        // J = 1: the offset is floor(256·u) − 128 for a uniform u, so all 256
        // sub-positions occur; over 64k samples each bucket of 16 holds about
        // 4096 (a chi-square with 15 degrees of freedom < 50, p < 1e-5).
        let g = GridOffsets::new(4, SamplePattern::Grid { jitter: 1.0 }, 3).unwrap();
        let mut buckets = [0u32; 16];
        let (mut lo, mut hi) = (0, 0);
        for sy in 0..256 {
            for sx in 0..256 {
                let o = g.offset(sx, sy)[0];
                lo = lo.min(o);
                hi = hi.max(o);
                buckets[((o + 128) / 16) as usize] += 1;
            }
        }
        assert_eq!((lo, hi), (-128, 127));
        let e = 65536.0 / 16.0;
        let chi2: f64 = buckets
            .iter()
            .map(|&n| (f64::from(n) - e).powi(2) / e)
            .sum();
        assert!(chi2 < 50.0, "{chi2} {buckets:?}");
        // J = 1/2 stays within a quarter stratum of the centre.
        let g = GridOffsets::new(4, SamplePattern::Grid { jitter: 0.5 }, 3).unwrap();
        for sx in 0..512 {
            let o = g.offset(sx, 7);
            assert!(o.iter().all(|v| (-64..=63).contains(v)), "{o:?}");
        }
    }

    #[test]
    fn rotated_grid_is_n_rooks() {
        for k in 1..=MAX_SSAA {
            let g = GridOffsets::new(k, SamplePattern::Rotated, 0).unwrap();
            let n = (k * k) as usize;
            let (mut cols, mut rows) = (vec![0; n], vec![0; n]);
            for s in 0..k * k {
                let pos = g.position_in_pixel(s % k, s / k);
                cols[(pos[0] * n as f64).floor() as usize] += 1;
                rows[(pos[1] * n as f64).floor() as usize] += 1;
            }
            assert!(cols.iter().chain(&rows).all(|&c| c == 1), "K={k}");
        }
    }

    #[test]
    fn sobol_pixels_are_02_nets() {
        for k in [1u32, 2, 4, 8] {
            let g = GridOffsets::new(k, SamplePattern::Sobol, 42).unwrap();
            let m2 = 2 * k.trailing_zeros();
            for (px, py) in [(0, 0), (5, 9), (1000, 3)] {
                let pts: Vec<[u32; 2]> = (0..k * k)
                    .map(|i| g.sobol_point(px, py, i).unwrap())
                    .collect();
                // Every elementary interval 2^-a × 2^-(m2-a) holds one point.
                for a in 0..=m2 {
                    let mut hit = vec![0u32; 1 << m2];
                    for p in &pts {
                        let (x, y) = (stratum(p[0], a), stratum(p[1], m2 - a));
                        hit[((y << a) | x) as usize] += 1;
                    }
                    assert!(hit.iter().all(|&n| n == 1), "K={k} a={a}");
                }
            }
        }
        assert_eq!(
            GridOffsets::new(3, SamplePattern::Sobol, 0).unwrap_err(),
            PatternError::SobolFactor(3)
        );
    }

    #[test]
    fn seeds_select_different_patterns() {
        let a = GridOffsets::new(4, SamplePattern::Grid { jitter: 1.0 }, 1).unwrap();
        let b = GridOffsets::new(4, SamplePattern::Grid { jitter: 1.0 }, 2).unwrap();
        let same = (0..64)
            .filter(|&s| a.offset(s, 0) == b.offset(s, 0))
            .count();
        assert!(same < 4, "{same}");
    }

    #[test]
    fn bad_settings_are_errors() {
        let grid = SamplePattern::Grid { jitter: 0.0 };
        assert_eq!(
            GridOffsets::new(0, grid, 0).unwrap_err(),
            PatternError::Factor(0)
        );
        assert_eq!(
            GridOffsets::new(9, grid, 0).unwrap_err(),
            PatternError::Factor(9)
        );
        for j in [-0.1, 1.5, f32::NAN] {
            let e = GridOffsets::new(2, SamplePattern::Grid { jitter: j }, 0).unwrap_err();
            assert!(matches!(e, PatternError::Jitter(_)));
        }
    }

    #[test]
    fn msaa_standard_positions() {
        let four = MsaaOffsets::standard(4).unwrap();
        // Direct3D's 4x pattern in 1/16 px from the centre: (−2,−6) (6,−2) (−6,2) (2,6).
        assert_eq!(
            four.as_slice(),
            &[[-32, -96], [96, -32], [-96, 32], [32, 96]]
        );
        assert_eq!(four.max_offset(), 96);
        for n in MSAA_COUNTS {
            let m = MsaaOffsets::standard(n).unwrap();
            assert_eq!(m.count(), n as usize);
            // Centred: the positions average to the pixel centre.
            let sx: i64 = m.as_slice().iter().map(|o| o[0]).sum();
            let sy: i64 = m.as_slice().iter().map(|o| o[1]).sum();
            assert_eq!((sx, sy), (0, 0), "N={n}");
            assert!(m.max_offset() < MAX_OFFSET);
        }
        assert_eq!(MsaaOffsets::standard(8).unwrap().max_offset(), 112);
        assert!(MsaaOffsets::standard(3).is_none());
    }
}
