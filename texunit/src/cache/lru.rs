//! The set-associative, true-LRU texel cache.

use super::config::CacheConfig;
use super::stats::CacheStats;

/// Tag of an empty way (no line address reaches it: lines are ≥ 16 bytes, so a
/// line number is at most `u64::MAX >> 4`).
const EMPTY: u64 = u64::MAX;

/// Most lines [`TexelCache::with_line_tracking`] keeps a bit for (2^28 lines =
/// 32 MiB of bitmap; 16 GiB of texture at 64-byte lines).
pub const MAX_TRACKED_LINES: u64 = 1 << 28;

/// A set-associative cache of texel lines with true LRU replacement; one per
/// render thread, like a per-core L1.
///
/// Each set is a small array of line numbers ordered from most to least
/// recently used; an access searches it (O(ways)) and moves the line to the
/// front, a miss drops the last entry. The set of a line is its low bits
/// (`line mod sets`). Only tags are modelled, no data.
#[derive(Clone, Debug)]
pub struct TexelCache {
    config: CacheConfig,
    line_shift: u32,
    set_mask: u64,
    ways: usize,
    /// `sets * ways` line numbers, set by set, each set MRU first.
    tags: Vec<u64>,
    stats: CacheStats,
    /// One bit per line of the address space, set on first touch.
    seen: Option<Vec<u64>>,
}

impl TexelCache {
    /// An empty cache of the given geometry (a valid [`CacheConfig`]).
    #[must_use]
    pub fn new(config: CacheConfig) -> Self {
        let line = config.line_bytes.max(1);
        let ways = config.ways.max(1);
        let sets = (config.size_bytes / line / ways).max(1);
        // Valid configs have power-of-two sets; round down defensively so the
        // mask is always one.
        let sets = 1u64 << (31 - sets.leading_zeros());
        let ways = usize::try_from(ways).unwrap_or(1);
        let slots = usize::try_from(sets).unwrap_or(1).saturating_mul(ways);
        Self {
            config,
            line_shift: line.trailing_zeros(),
            set_mask: sets - 1,
            ways,
            tags: vec![EMPTY; slots],
            stats: CacheStats::default(),
            seen: None,
        }
    }

    /// Like [`new`](Self::new), and also counts distinct lines
    /// ([`CacheStats::distinct_lines`]) for addresses below `memory_bytes`
    /// (e.g. [`AddressSpace::end`](super::AddressSpace::end)), with one bit per
    /// line (at most [`MAX_TRACKED_LINES`]; lines past that are not counted).
    #[must_use]
    pub fn with_line_tracking(config: CacheConfig, memory_bytes: u64) -> Self {
        let mut cache = Self::new(config);
        let lines = (memory_bytes >> cache.line_shift)
            .saturating_add(1)
            .min(MAX_TRACKED_LINES);
        let words = usize::try_from(lines.div_ceil(64)).unwrap_or(0);
        cache.seen = Some(vec![0; words]);
        cache.stats.distinct_lines = Some(0);
        cache
    }

    /// The geometry.
    #[must_use]
    pub const fn config(&self) -> &CacheConfig {
        &self.config
    }

    /// Statistics since creation or the last [`reset_stats`](Self::reset_stats).
    #[must_use]
    pub const fn stats(&self) -> &CacheStats {
        &self.stats
    }

    /// Zeroes the statistics (keeps the contents and the distinct-line bitmap).
    pub fn reset_stats(&mut self) {
        let tracking = self.seen.is_some();
        self.stats = CacheStats {
            distinct_lines: tracking.then_some(0),
            ..CacheStats::default()
        };
    }

    /// Empties the cache (statistics and the distinct-line bitmap stay).
    pub fn invalidate(&mut self) {
        self.tags.fill(EMPTY);
    }

    /// The line number of a byte address.
    #[inline]
    #[must_use]
    pub const fn line_of(&self, addr: u64) -> u64 {
        addr >> self.line_shift
    }

    /// Accesses the texel at byte address `addr`; returns whether it hit.
    ///
    /// Allocation-free, O(ways).
    #[inline]
    pub fn access(&mut self, addr: u64) -> bool {
        let line = addr >> self.line_shift;
        // The set index is below sets, so the slice is in bounds; `get_mut`
        // keeps the path panic-free regardless.
        let start = usize::try_from(line & self.set_mask).unwrap_or(0) * self.ways;
        let Some(set) = self.tags.get_mut(start..start + self.ways) else {
            return false;
        };
        self.stats.accesses = self.stats.accesses.saturating_add(1);
        if let Some(i) = set.iter().position(|&t| t == line) {
            set[..=i].rotate_right(1);
            self.stats.hits = self.stats.hits.saturating_add(1);
            return true;
        }
        set.rotate_right(1);
        set[0] = line;
        self.stats.misses = self.stats.misses.saturating_add(1);
        self.stats.bytes_from_memory = self
            .stats
            .bytes_from_memory
            .saturating_add(u64::from(self.config.line_bytes));
        if let Some(seen) = &mut self.seen {
            let word = usize::try_from(line >> 6).unwrap_or(usize::MAX);
            if let Some(w) = seen.get_mut(word) {
                let bit = 1u64 << (line & 63);
                if *w & bit == 0 {
                    *w |= bit;
                    if let Some(d) = &mut self.stats.distinct_lines {
                        *d = d.saturating_add(1);
                    }
                }
            }
        }
        false
    }

    /// Accesses the four texels of a bilinear 2x2 footprint in order (each one
    /// access); returns how many hit.
    #[inline]
    pub fn access4(&mut self, addrs: [u64; 4]) -> u32 {
        addrs.into_iter().map(|a| u32::from(self.access(a))).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 2 sets x 2 ways of 64-byte lines: line n maps to set n mod 2.
    fn two_way() -> TexelCache {
        TexelCache::new(CacheConfig::new(256, 64, 2).unwrap())
    }

    #[test]
    fn lru_evicts_least_recently_used_in_a_two_way_set() {
        let mut c = two_way();
        let line = |n: u64| n * 64;
        // Lines 0, 2, 4, ... all map to set 0.
        assert!(!c.access(line(0)));
        assert!(!c.access(line(2)));
        assert!(c.access(line(0) + 60)); // same line, other texel: hit; 0 is MRU
        assert!(!c.access(line(4))); // evicts 2 (LRU), keeps 0
        assert!(c.access(line(0)));
        assert!(!c.access(line(2))); // 2 was evicted; now evicts 4
        assert!(c.access(line(0)));
        assert!(!c.access(line(4)));
        // Set 1 is independent.
        assert!(!c.access(line(1)));
        assert!(c.access(line(0)));
        let s = c.stats();
        assert_eq!(
            (s.accesses, s.hits, s.misses, s.bytes_from_memory),
            (10, 4, 6, 384)
        );
        assert_eq!(s.distinct_lines, None);
    }

    #[test]
    fn sequential_sweep_misses_once_per_line() {
        let cfg = CacheConfig::default();
        let mut c = TexelCache::with_line_tracking(cfg, 1 << 20);
        for a in (0..1u64 << 20).step_by(4) {
            c.access(a);
        }
        let s = c.stats();
        assert_eq!(s.accesses, (1 << 20) / 4);
        assert_eq!(s.misses, (1 << 20) / 64);
        assert_eq!(s.bytes_from_memory, 1 << 20);
        assert_eq!(s.distinct_lines, Some((1 << 20) / 64));
        assert_eq!(s.hits + s.misses, s.accesses);
    }

    #[test]
    fn fitting_working_set_has_only_compulsory_misses() {
        let cfg = CacheConfig::default();
        let mut c = TexelCache::with_line_tracking(cfg, 1 << 16);
        // 16 KiB working set at an offset, swept 10 times with stride 4.
        for _ in 0..10 {
            for a in (4096..4096 + 16384u64).step_by(4) {
                c.access(a);
            }
        }
        let s = c.stats();
        assert_eq!(s.misses, 256);
        assert_eq!(s.distinct_lines, Some(256));
        assert_eq!(s.accesses, 10 * 4096);
    }

    #[test]
    fn cyclic_set_of_ways_plus_one_lines_always_misses() {
        for ways in [1u32, 2, 4, 8] {
            let cfg = CacheConfig::new(64 * 16 * ways, 64, ways).unwrap();
            let mut c = TexelCache::new(cfg);
            let stride = u64::from(cfg.sets()) * 64; // same set every time
            for round in 0..20 {
                for k in 0..=u64::from(ways) {
                    assert!(!c.access(k * stride), "ways {ways} round {round} line {k}");
                }
            }
            // With `ways` lines the same loop hits after the first round.
            c.invalidate();
            c.reset_stats();
            for _ in 0..20 {
                for k in 0..u64::from(ways) {
                    c.access(k * stride);
                }
            }
            assert_eq!(c.stats().misses, u64::from(ways));
        }
    }

    #[test]
    fn fully_associative_has_one_set() {
        let cfg = CacheConfig::fully_associative(1024, 64).unwrap();
        let mut c = TexelCache::new(cfg);
        // 16 lines with any addresses fit.
        for _ in 0..3 {
            for k in 0..16u64 {
                c.access(k * 4096 + 7);
            }
        }
        assert_eq!(c.stats().misses, 16);
    }

    #[test]
    fn access4_counts_each_texel() {
        let mut c = two_way();
        assert_eq!(c.access4([0, 4, 64, 68]), 2);
        assert_eq!(c.access4([0, 4, 64, 68]), 4);
        assert_eq!(c.stats().accesses, 8);
    }

    #[test]
    fn tracking_ignores_lines_past_the_memory_size_and_resets() {
        let mut c = TexelCache::with_line_tracking(CacheConfig::default(), 128);
        c.access(0);
        c.access(u64::MAX); // far past the bitmap: a miss, not counted as distinct
        assert_eq!(c.stats().misses, 2);
        assert_eq!(c.stats().distinct_lines, Some(1));
        c.reset_stats();
        assert_eq!(
            c.stats(),
            &CacheStats {
                distinct_lines: Some(0),
                ..CacheStats::default()
            }
        );
        c.invalidate();
        c.access(0); // a miss again, but not a new line
        assert_eq!(c.stats().distinct_lines, Some(0));
        assert_eq!(c.stats().misses, 1);
    }
}
