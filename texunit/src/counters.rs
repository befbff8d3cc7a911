//! Texture-unit statistics, compiled out unless asked for.
//!
//! Filters are generic over [`Counters`]; with [`NoCounters`] every hook is an empty
//! inline function and disappears. Render tasks keep one counter set each and
//! [`merge`](FetchCounters::merge) them at the end (sums of integers, so totals do not
//! depend on the thread count).
//!
//! What is counted:
//! - a *lookup* is one texture sample of one live pixel (what the shader asked for);
//! - a *probe* is one isotropic (bilinear/trilinear/nearest) lookup inside a filter:
//!   1 per lookup for the isotropic filters, `N` for the anisotropic probe filters, the
//!   texels read for EWA;
//! - a *tap* is one operation of the bilinear unit: one nearest or bilinear footprint
//!   on one level (trilinear = 2 taps), or four texels of an EWA loop; the throughput
//!   model charges one clock per tap;
//! - a *texel fetch* is one texel read from memory, per level, after wrapping; a
//!   border-colour texel is not a memory read and is counted separately.

/// Levels tracked per level in [`FetchCounters::per_level`] (a 32768² texture has 16).
pub const COUNTED_LEVELS: usize = 16;

/// Sink for texture-unit statistics.
pub trait Counters {
    /// Whether [`Counters::texel`] records anything: a filter whose texel
    /// enumeration for the counters is separate from its reads skips it when not.
    const TEXELS: bool = true;
    /// Whether [`Counters::texel`] reads its `(x, y)` (the cache model does, the fetch
    /// counts do not): a filter whose counted texels come from a separate addressing
    /// pass skips that pass when not, and calls [`Counters::texels`].
    const ADDRESSES: bool = true;
    /// Adds `n` lookups.
    fn lookups(&mut self, n: u64);
    /// Adds `n` probes.
    fn probes(&mut self, n: u64);
    /// Adds `n` taps.
    fn taps(&mut self, n: u64);
    /// One texel of `level` read from memory at `(x, y)` (in range).
    fn texel(&mut self, level: u32, x: u32, y: u32);
    /// `n` texels of `level` read from memory, addresses not given: what filters call
    /// instead of [`Counters::texel`] when [`Counters::ADDRESSES`] is false.
    #[inline]
    fn texels(&mut self, level: u32, n: u64) {
        for _ in 0..n {
            self.texel(level, 0, 0);
        }
    }
    /// `n` border-colour texels read (no memory access).
    fn border(&mut self, n: u64);
}

/// Counters that count nothing; zero-sized, all methods compile to nothing.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct NoCounters;

impl Counters for NoCounters {
    const TEXELS: bool = false;
    const ADDRESSES: bool = false;
    #[inline(always)]
    fn lookups(&mut self, _n: u64) {}
    #[inline(always)]
    fn probes(&mut self, _n: u64) {}
    #[inline(always)]
    fn taps(&mut self, _n: u64) {}
    #[inline(always)]
    fn texel(&mut self, _level: u32, _x: u32, _y: u32) {}
    #[inline(always)]
    fn texels(&mut self, _level: u32, _n: u64) {}
    #[inline(always)]
    fn border(&mut self, _n: u64) {}
}

/// Counts lookups, probes, taps and texel fetches per level (saturating).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct FetchCounters {
    /// Texture lookups: one per live lane sampled.
    pub lookups: u64,
    /// Isotropic probes.
    pub probes: u64,
    /// Nearest/bilinear footprints.
    pub taps: u64,
    /// Texels read from memory (all levels).
    pub texel_fetches: u64,
    /// Border-colour texels (not memory reads).
    pub border_texels: u64,
    /// Texels read from memory per level (the last entry also holds deeper levels).
    pub per_level: [u64; COUNTED_LEVELS],
}

impl FetchCounters {
    /// Average texel fetches per lookup, `None` before the first lookup.
    #[inline]
    #[must_use]
    pub fn fetches_per_lookup(&self) -> Option<f64> {
        (self.lookups != 0).then(|| self.texel_fetches as f64 / self.lookups as f64)
    }

    /// Adds the counts of `other` into `self`.
    pub fn merge(&mut self, other: &Self) {
        self.lookups = self.lookups.saturating_add(other.lookups);
        self.probes = self.probes.saturating_add(other.probes);
        self.taps = self.taps.saturating_add(other.taps);
        self.texel_fetches = self.texel_fetches.saturating_add(other.texel_fetches);
        self.border_texels = self.border_texels.saturating_add(other.border_texels);
        for (a, b) in self.per_level.iter_mut().zip(other.per_level) {
            *a = a.saturating_add(b);
        }
    }

    /// The number of levels that had at least one texel read.
    #[must_use]
    pub fn levels_touched(&self) -> u32 {
        self.per_level.iter().filter(|&&n| n != 0).count() as u32
    }
}

impl Counters for FetchCounters {
    const ADDRESSES: bool = false;
    #[inline]
    fn lookups(&mut self, n: u64) {
        self.lookups = self.lookups.saturating_add(n);
    }
    #[inline]
    fn probes(&mut self, n: u64) {
        self.probes = self.probes.saturating_add(n);
    }
    #[inline]
    fn taps(&mut self, n: u64) {
        self.taps = self.taps.saturating_add(n);
    }
    #[inline]
    fn texel(&mut self, level: u32, _x: u32, _y: u32) {
        self.texels(level, 1);
    }
    #[inline]
    fn texels(&mut self, level: u32, n: u64) {
        self.texel_fetches = self.texel_fetches.saturating_add(n);
        let i = (level as usize).min(COUNTED_LEVELS - 1);
        self.per_level[i] = self.per_level[i].saturating_add(n);
    }
    #[inline]
    fn border(&mut self, n: u64) {
        self.border_texels = self.border_texels.saturating_add(n);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_counters_is_zero_sized() {
        assert_eq!(core::mem::size_of::<NoCounters>(), 0);
    }

    #[test]
    fn fetch_counters_add_and_merge() {
        let mut a = FetchCounters::default();
        assert_eq!(a.fetches_per_lookup(), None);
        a.lookups(3);
        a.probes(3);
        a.taps(6);
        for i in 0..12 {
            a.texel(i % 2, 0, 0);
        }
        a.texel(40, 1, 1);
        a.border(2);
        assert_eq!(a.lookups, 3);
        assert_eq!(a.texel_fetches, 13);
        assert_eq!(a.per_level[0], 6);
        assert_eq!(a.per_level[1], 6);
        assert_eq!(a.per_level[COUNTED_LEVELS - 1], 1);
        assert_eq!(a.levels_touched(), 3);
        assert_eq!(a.fetches_per_lookup(), Some(13.0 / 3.0));
        let mut b = a;
        b.merge(&a);
        assert_eq!(b.lookups, 6);
        assert_eq!(b.texel_fetches, 26);
        assert_eq!(b.border_texels, 4);
        assert_eq!(b.per_level[1], 12);
    }

    #[test]
    fn fetch_counters_saturate() {
        let mut a = FetchCounters {
            lookups: u64::MAX - 1,
            texel_fetches: u64::MAX,
            ..FetchCounters::default()
        };
        a.lookups(5);
        a.texel(0, 0, 0);
        assert_eq!(a.lookups, u64::MAX);
        assert_eq!(a.texel_fetches, u64::MAX);
    }
}

/// A counter that records every call, for tests that compare two paths' counts and
/// the order of their texel reads (what the cache model consumes).
#[cfg(test)]
#[derive(Default, Debug, PartialEq)]
pub(crate) struct Log(pub(crate) Vec<(u8, u64, u32, u32)>);

#[cfg(test)]
impl Log {
    /// The texel and border reads, in order.
    pub(crate) fn memory(&self) -> Vec<(u8, u64, u32, u32)> {
        self.0.iter().copied().filter(|e| e.0 >= 3).collect()
    }

    /// The lookups, probes and taps counted.
    pub(crate) fn sums(&self) -> [u64; 3] {
        core::array::from_fn(|k| {
            self.0
                .iter()
                .filter(|e| usize::from(e.0) == k)
                .map(|e| e.1)
                .sum()
        })
    }
}

#[cfg(test)]
impl Counters for Log {
    fn lookups(&mut self, n: u64) {
        self.0.push((0, n, 0, 0));
    }
    fn probes(&mut self, n: u64) {
        self.0.push((1, n, 0, 0));
    }
    fn taps(&mut self, n: u64) {
        self.0.push((2, n, 0, 0));
    }
    fn texel(&mut self, level: u32, x: u32, y: u32) {
        self.0.push((3, u64::from(level), x, y));
    }
    fn border(&mut self, n: u64) {
        self.0.push((4, n, 0, 0));
    }
}
