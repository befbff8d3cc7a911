//! Texel-cache geometry: capacity, line size, associativity, and its CLI form
//! `SIZE,LINE,WAYS`.

use core::fmt;
use core::str::FromStr;

/// Smallest line: one RGBA32F texel (16 bytes), the largest texel format.
pub const MIN_LINE_BYTES: u32 = 16;
/// Largest line, in bytes.
pub const MAX_LINE_BYTES: u32 = 4096;
/// Largest capacity, in bytes (64 MiB: far past any L1 or L2 texture cache).
pub const MAX_SIZE_BYTES: u32 = 64 << 20;
/// Most ways. A fully associative cache (ways = lines) must stay within this,
/// since true LRU costs O(ways) per access.
pub const MAX_WAYS: u32 = 1024;

/// Geometry of a set-associative texel cache.
///
/// Valid configurations ([`new`](Self::new), [`FromStr`]) have a power-of-two
/// `line_bytes` in `MIN_LINE_BYTES..=MAX_LINE_BYTES`, `1 <= ways <= MAX_WAYS`,
/// `size_bytes <= MAX_SIZE_BYTES`, and `size_bytes = sets * ways * line_bytes`
/// with a power-of-two number of sets. So the size is a power of two whenever
/// the ways are; other way counts work with a matching size (`12K,64,3`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct CacheConfig {
    /// Capacity in bytes.
    pub size_bytes: u32,
    /// Line (block) size in bytes: the unit of transfer from memory.
    pub line_bytes: u32,
    /// Associativity: lines per set.
    pub ways: u32,
}

impl Default for CacheConfig {
    /// 16 KiB, 64-byte lines, 4 ways: a per-core L1 texture cache.
    ///
    /// 16 KiB is the largest working set Hakura & Gupta (ISCA 1997) measured for
    /// texture mapping, and sits at the size of current GPU L1 texture caches
    /// per core; 64-byte lines hold exactly one 4x4 RGBA8 block of the blocked
    /// layout (and are the CPU line size); 4 ways absorb the conflicts between
    /// the two levels of a trilinear lookup and texture rows a power of two
    /// apart, which a direct-mapped cache of this size would thrash on.
    fn default() -> Self {
        Self {
            size_bytes: 16 << 10,
            line_bytes: 64,
            ways: 4,
        }
    }
}

/// Which part of `SIZE,LINE,WAYS` an error is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ConfigPart {
    /// The capacity (`SIZE`).
    Size,
    /// The line size (`LINE`).
    Line,
    /// The associativity (`WAYS`).
    Ways,
}

impl fmt::Display for ConfigPart {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Size => "cache size",
            Self::Line => "line size",
            Self::Ways => "ways",
        })
    }
}

/// An invalid cache configuration; the message names the part at fault.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum CacheConfigError {
    /// Not three comma-separated fields.
    #[error("cache config {0:?}: expected SIZE,LINE,WAYS (e.g. 16K,64,4)")]
    Syntax(String),
    /// A field is not a number (with optional K/M suffix, or `full` for ways).
    #[error("{part} {text:?} is not a number (use e.g. 16384, 16K or 1M{extra})", extra = if *part == ConfigPart::Ways { "; or full" } else { "" })]
    NotANumber {
        /// The field.
        part: ConfigPart,
        /// Its text.
        text: String,
    },
    /// The line size is not a power of two.
    #[error("{part} {value} is not a power of two")]
    NotPowerOfTwo {
        /// The field.
        part: ConfigPart,
        /// Its value in bytes.
        value: u64,
    },
    /// A field is outside its limits.
    #[error("{part} {value} is outside {min}..={max}")]
    OutOfRange {
        /// The field.
        part: ConfigPart,
        /// Its value.
        value: u64,
        /// Smallest allowed.
        min: u64,
        /// Largest allowed.
        max: u64,
    },
    /// `size < line * ways`: not even one set.
    #[error("cache size {size} is smaller than one set (line size {line} x {ways} ways)")]
    SmallerThanOneSet {
        /// Capacity.
        size: u32,
        /// Line size.
        line: u32,
        /// Ways.
        ways: u32,
    },
    /// `size / (line * ways)` is not a whole power of two.
    #[error(
        "cache size {size} is not a power-of-two number of sets of line size {line} x {ways} ways"
    )]
    SetsNotPowerOfTwo {
        /// Capacity.
        size: u32,
        /// Line size.
        line: u32,
        /// Ways.
        ways: u32,
    },
}

impl CacheConfig {
    /// A validated configuration.
    ///
    /// # Errors
    /// See the type's docs for the rules; the error names the field at fault.
    pub fn new(size_bytes: u32, line_bytes: u32, ways: u32) -> Result<Self, CacheConfigError> {
        use CacheConfigError as E;
        let range = |part, value: u32, min: u32, max: u32| {
            if (min..=max).contains(&value) {
                Ok(())
            } else {
                Err(E::OutOfRange {
                    part,
                    value: u64::from(value),
                    min: u64::from(min),
                    max: u64::from(max),
                })
            }
        };
        let pow2 = |part, value: u32| {
            if value.is_power_of_two() {
                Ok(())
            } else {
                Err(E::NotPowerOfTwo {
                    part,
                    value: u64::from(value),
                })
            }
        };
        range(ConfigPart::Size, size_bytes, 1, MAX_SIZE_BYTES)?;
        range(ConfigPart::Line, line_bytes, MIN_LINE_BYTES, MAX_LINE_BYTES)?;
        pow2(ConfigPart::Line, line_bytes)?;
        range(ConfigPart::Ways, ways, 1, MAX_WAYS)?;
        let set_bytes = u64::from(line_bytes) * u64::from(ways);
        if u64::from(size_bytes) < set_bytes {
            return Err(E::SmallerThanOneSet {
                size: size_bytes,
                line: line_bytes,
                ways,
            });
        }
        let sets = u64::from(size_bytes) / set_bytes;
        if sets * set_bytes != u64::from(size_bytes) || !sets.is_power_of_two() {
            return Err(E::SetsNotPowerOfTwo {
                size: size_bytes,
                line: line_bytes,
                ways,
            });
        }
        Ok(Self {
            size_bytes,
            line_bytes,
            ways,
        })
    }

    /// A validated fully associative configuration (one set).
    ///
    /// # Errors
    /// As [`new`](Self::new); in particular `size / line` must be at most
    /// [`MAX_WAYS`].
    pub fn fully_associative(size_bytes: u32, line_bytes: u32) -> Result<Self, CacheConfigError> {
        let ways = size_bytes.checked_div(line_bytes).unwrap_or(0);
        Self::new(size_bytes, line_bytes, ways.max(1))
    }

    /// Number of lines (`size / line`).
    #[must_use]
    pub const fn lines(&self) -> u32 {
        self.size_bytes / self.line_bytes
    }

    /// Number of sets (`lines / ways`, a power of two for a valid config).
    #[must_use]
    pub const fn sets(&self) -> u32 {
        self.lines() / self.ways
    }
}

impl fmt::Display for CacheConfig {
    /// The CLI form, with a `K`/`M` suffix where exact: `16K,64,4`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = self.size_bytes;
        if s >= 1 << 20 && s % (1 << 20) == 0 {
            write!(f, "{}M", s >> 20)?;
        } else if s >= 1 << 10 && s % (1 << 10) == 0 {
            write!(f, "{}K", s >> 10)?;
        } else {
            write!(f, "{s}")?;
        }
        write!(f, ",{},{}", self.line_bytes, self.ways)
    }
}

/// Parses `123`, `16K`, `1M` (case-insensitive suffix, powers of 1024).
fn parse_bytes(part: ConfigPart, text: &str) -> Result<u32, CacheConfigError> {
    let t = text.trim();
    let (digits, mult) = match t.as_bytes().last() {
        Some(b'k' | b'K') => (&t[..t.len() - 1], 1u64 << 10),
        Some(b'm' | b'M') => (&t[..t.len() - 1], 1u64 << 20),
        _ => (t, 1),
    };
    let bad = || CacheConfigError::NotANumber {
        part,
        text: text.to_owned(),
    };
    if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
        return Err(bad());
    }
    // Only digits remain, so parsing fails on overflow alone: saturate.
    let v = digits
        .parse::<u64>()
        .unwrap_or(u64::MAX)
        .saturating_mul(mult);
    u32::try_from(v).map_err(|_| CacheConfigError::OutOfRange {
        part,
        value: v,
        min: 1,
        max: u64::from(if part == ConfigPart::Line {
            MAX_LINE_BYTES
        } else {
            MAX_SIZE_BYTES
        }),
    })
}

impl FromStr for CacheConfig {
    type Err = CacheConfigError;

    /// `SIZE,LINE,WAYS`: sizes in bytes with optional `K`/`M` (×1024, ×1024²);
    /// `WAYS` a count, or `full` / `0` for fully associative.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let fields: Vec<&str> = s.split(',').collect();
        let [size, line, ways] = fields[..] else {
            return Err(CacheConfigError::Syntax(s.to_owned()));
        };
        let size = parse_bytes(ConfigPart::Size, size)?;
        let line = parse_bytes(ConfigPart::Line, line)?;
        let w = ways.trim();
        if w.eq_ignore_ascii_case("full") || w == "0" {
            return Self::fully_associative(size, line);
        }
        if w.is_empty() || !w.bytes().all(|b| b.is_ascii_digit()) {
            return Err(CacheConfigError::NotANumber {
                part: ConfigPart::Ways,
                text: ways.to_owned(),
            });
        }
        let ways = w.parse::<u32>().unwrap_or(u32::MAX);
        Self::new(size, line, ways)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(s: &str) -> Result<CacheConfig, CacheConfigError> {
        s.parse()
    }

    #[test]
    fn default_is_16k_64_4() {
        let c = CacheConfig::default();
        assert_eq!(CacheConfig::new(16384, 64, 4), Ok(c));
        assert_eq!(c.lines(), 256);
        assert_eq!(c.sets(), 64);
        assert_eq!(c.to_string(), "16K,64,4");
    }

    #[test]
    fn parses_suffixes_and_full() {
        assert_eq!(parse("16K,64,4"), Ok(CacheConfig::default()));
        assert_eq!(parse("16384,64,4"), Ok(CacheConfig::default()));
        assert_eq!(parse(" 16k , 64 , 4 "), Ok(CacheConfig::default()));
        let c = parse("1M,128,8").unwrap();
        assert_eq!(
            (c.size_bytes, c.line_bytes, c.ways, c.sets()),
            (1 << 20, 128, 8, 1024)
        );
        assert_eq!(c.to_string(), "1M,128,8");
        let f = parse("4K,64,full").unwrap();
        assert_eq!((f.ways, f.sets()), (64, 1));
        assert_eq!(parse("4K,64,0"), Ok(f));
        let t = parse("12K,64,3").unwrap();
        assert_eq!(t.sets(), 64);
        assert_eq!(parse("1K,16,1").unwrap().to_string(), "1K,16,1");
    }

    #[test]
    fn errors_name_the_bad_part() {
        let msg = |s: &str| parse(s).unwrap_err().to_string();
        assert_eq!(
            msg("16K,64"),
            "cache config \"16K,64\": expected SIZE,LINE,WAYS (e.g. 16K,64,4)"
        );
        assert_eq!(
            msg("16K,64,4,1"),
            "cache config \"16K,64,4,1\": expected SIZE,LINE,WAYS (e.g. 16K,64,4)"
        );
        assert_eq!(
            msg("16Q,64,4"),
            "cache size \"16Q\" is not a number (use e.g. 16384, 16K or 1M)"
        );
        assert_eq!(
            msg("16K,,4"),
            "line size \"\" is not a number (use e.g. 16384, 16K or 1M)"
        );
        assert_eq!(
            msg("16K,64,-1"),
            "ways \"-1\" is not a number (use e.g. 16384, 16K or 1M; or full)"
        );
        assert_eq!(
            msg("12000,64,4"),
            "cache size 12000 is not a power-of-two number of sets of line size 64 x 4 ways"
        );
        assert_eq!(msg("16K,48,4"), "line size 48 is not a power of two");
        assert_eq!(msg("16K,8,4"), "line size 8 is outside 16..=4096");
        assert_eq!(msg("16K,8K,1"), "line size 8192 is outside 16..=4096");
        assert_eq!(
            msg("128M,64,4"),
            "cache size 134217728 is outside 1..=67108864"
        );
        assert_eq!(
            msg("99999999999999999999,64,4"),
            "cache size 18446744073709551615 is outside 1..=67108864"
        );
        assert_eq!(
            msg("4096M,64,4"),
            "cache size 4294967296 is outside 1..=67108864"
        );
        assert_eq!(msg("0,64,4"), "cache size 0 is outside 1..=67108864");
        assert_eq!(msg("16K,64,2000"), "ways 2000 is outside 1..=1024");
        assert_eq!(
            msg("16K,64,99999999999"),
            "ways 4294967295 is outside 1..=1024"
        );
        assert_eq!(
            msg("128,64,4"),
            "cache size 128 is smaller than one set (line size 64 x 4 ways)"
        );
        assert_eq!(
            msg("16K,64,3"),
            "cache size 16384 is not a power-of-two number of sets of line size 64 x 3 ways"
        );
        assert_eq!(msg("1M,16,full"), "ways 65536 is outside 1..=1024");
        assert_eq!(
            msg("48K,64,4"),
            "cache size 49152 is not a power-of-two number of sets of line size 64 x 4 ways"
        );
        assert_eq!(parse("48K,64,3").map(|c| c.sets()), Ok(256));
    }
}
