//! Texture-unit statistics, compiled out unless asked for.
//!
//! Kernels and [`sample_quad`](crate::sample_quad) are generic over
//! [`Counters`]; with [`NoCounters`] every call is an empty inline function and
//! disappears. Render threads keep one counter set each and
//! [`merge`](Counters::merge) them at the end.

/// Sink for texture-unit statistics.
pub trait Counters: Default + Send {
    /// Adds `n` texture lookups (one per live lane sampled).
    fn add_lookups(&mut self, n: u64);
    /// Adds `n` texel fetches (texels read from the texture).
    fn add_texel_fetches(&mut self, n: u64);
    /// Adds the counts of `other` into `self`.
    fn merge(&mut self, other: &Self);
}

/// Counters that count nothing; zero-sized, all methods compile to nothing.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct NoCounters;

impl Counters for NoCounters {
    #[inline(always)]
    fn add_lookups(&mut self, _n: u64) {}

    #[inline(always)]
    fn add_texel_fetches(&mut self, _n: u64) {}

    #[inline(always)]
    fn merge(&mut self, _other: &Self) {}
}

/// Counts lookups and texel fetches (saturating at `u64::MAX`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct FetchCounters {
    /// Texture lookups: one per live lane sampled.
    pub lookups: u64,
    /// Texel fetches: `Kernel::FETCHES` per lookup (1 nearest, 4 bilinear).
    pub texel_fetches: u64,
}

impl FetchCounters {
    /// Average texel fetches per lookup, `None` before the first lookup.
    #[inline]
    #[must_use]
    pub fn fetches_per_lookup(&self) -> Option<f64> {
        (self.lookups != 0).then(|| self.texel_fetches as f64 / self.lookups as f64)
    }
}

impl Counters for FetchCounters {
    #[inline]
    fn add_lookups(&mut self, n: u64) {
        self.lookups = self.lookups.saturating_add(n);
    }

    #[inline]
    fn add_texel_fetches(&mut self, n: u64) {
        self.texel_fetches = self.texel_fetches.saturating_add(n);
    }

    #[inline]
    fn merge(&mut self, other: &Self) {
        self.add_lookups(other.lookups);
        self.add_texel_fetches(other.texel_fetches);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_counters_is_zero_sized() {
        assert_eq!(core::mem::size_of::<NoCounters>(), 0);
        let mut c = NoCounters;
        c.add_lookups(5);
        c.add_texel_fetches(7);
        c.merge(&NoCounters);
        assert_eq!(c, NoCounters);
    }

    #[test]
    fn fetch_counters_add_and_merge() {
        let mut a = FetchCounters::default();
        assert_eq!(
            a,
            FetchCounters {
                lookups: 0,
                texel_fetches: 0
            }
        );
        assert_eq!(a.fetches_per_lookup(), None);
        a.add_lookups(3);
        a.add_texel_fetches(12);
        a.add_lookups(1);
        assert_eq!(
            a,
            FetchCounters {
                lookups: 4,
                texel_fetches: 12
            }
        );
        assert_eq!(a.fetches_per_lookup(), Some(3.0));

        let mut b = FetchCounters {
            lookups: 10,
            texel_fetches: 40,
        };
        b.merge(&a);
        assert_eq!(
            b,
            FetchCounters {
                lookups: 14,
                texel_fetches: 52
            }
        );
    }

    #[test]
    fn fetch_counters_saturate() {
        let mut a = FetchCounters {
            lookups: u64::MAX - 1,
            texel_fetches: u64::MAX,
        };
        a.add_lookups(5);
        a.add_texel_fetches(1);
        a.merge(&FetchCounters {
            lookups: 1,
            texel_fetches: 1,
        });
        assert_eq!(
            a,
            FetchCounters {
                lookups: u64::MAX,
                texel_fetches: u64::MAX
            }
        );
    }
}
