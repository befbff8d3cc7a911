//! Texel-cache statistics, mergeable across render threads.

/// What a [`TexelCache`](super::TexelCache) saw. All counts saturate at `u64::MAX`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct CacheStats {
    /// Texel accesses (one per texel fetch).
    pub accesses: u64,
    /// Accesses whose line was resident.
    pub hits: u64,
    /// Accesses that had to fetch their line (`accesses - hits`).
    pub misses: u64,
    /// Bytes read from memory: misses × line size.
    pub bytes_from_memory: u64,
    /// Compulsory misses: first touches of a line by this cache (its distinct
    /// lines), when the cache tracks lines
    /// ([`with_line_tracking`](super::TexelCache::with_line_tracking)), else
    /// `None`. Summed by [`merge`](Self::merge): a line two threads touch counts
    /// twice, as two L1 caches each fetch it once.
    pub distinct_lines: Option<u64>,
}

impl CacheStats {
    /// Adds the counts of `other` (another thread's cache) into `self`.
    /// `distinct_lines` stays `Some` only if both track lines.
    pub fn merge(&mut self, other: &Self) {
        self.accesses = self.accesses.saturating_add(other.accesses);
        self.hits = self.hits.saturating_add(other.hits);
        self.misses = self.misses.saturating_add(other.misses);
        self.bytes_from_memory = self
            .bytes_from_memory
            .saturating_add(other.bytes_from_memory);
        self.distinct_lines = match (self.distinct_lines, other.distinct_lines) {
            (Some(a), Some(b)) => Some(a.saturating_add(b)),
            _ => None,
        };
    }

    /// `hits / accesses`, `None` before the first access.
    #[must_use]
    pub fn hit_rate(&self) -> Option<f64> {
        (self.accesses != 0).then(|| self.hits as f64 / self.accesses as f64)
    }

    /// `misses / accesses`, `None` before the first access.
    #[must_use]
    pub fn miss_rate(&self) -> Option<f64> {
        (self.accesses != 0).then(|| self.misses as f64 / self.accesses as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn merge_adds_and_keeps_tracking_only_if_both_track() {
        let a = CacheStats {
            accesses: 10,
            hits: 7,
            misses: 3,
            bytes_from_memory: 192,
            distinct_lines: Some(2),
        };
        let mut m = a;
        m.merge(&a);
        assert_eq!(
            m,
            CacheStats {
                accesses: 20,
                hits: 14,
                misses: 6,
                bytes_from_memory: 384,
                distinct_lines: Some(4)
            }
        );
        m.merge(&CacheStats::default());
        assert_eq!(m.distinct_lines, None);
        assert_eq!(m.accesses, 20);
        assert_eq!(a.hit_rate(), Some(0.7));
        assert_eq!(a.miss_rate(), Some(0.3));
        assert_eq!(CacheStats::default().hit_rate(), None);
        let mut s = CacheStats {
            accesses: u64::MAX,
            ..a
        };
        s.merge(&a);
        assert_eq!(s.accesses, u64::MAX);
    }
}
