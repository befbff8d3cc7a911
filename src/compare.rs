//! Pixel-exact image comparison, the way the peer harness reports it.

use serde::Serialize;

/// How two RGBA8 images of the same size differ.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Comparison {
    /// Pixels compared.
    pub pixels: u64,
    /// Pixels identical in all four channels.
    pub identical: u64,
    /// Pixels where some channel differs by more than 8 levels.
    pub over_8: u64,
    /// Largest channel difference.
    pub max_diff: u8,
    /// First row with a differing pixel (if any).
    pub first_row: Option<u32>,
    /// Last row with a differing pixel (if any).
    pub last_row: Option<u32>,
}

impl Comparison {
    /// Share of identical pixels, in percent.
    #[must_use]
    pub fn identical_pct(&self) -> f64 {
        100.0 * self.identical as f64 / self.pixels.max(1) as f64
    }

    /// Share of pixels differing by more than 8 levels, in percent.
    #[must_use]
    pub fn over_8_pct(&self) -> f64 {
        100.0 * self.over_8 as f64 / self.pixels.max(1) as f64
    }
}

/// Compares two RGBA8 buffers of `width`-pixel rows. `None` when the sizes differ.
#[must_use]
pub fn compare_rgba8(a: &[u8], b: &[u8], width: u32) -> Option<Comparison> {
    if a.len() != b.len() || a.len() % 4 != 0 || width == 0 {
        return None;
    }
    let mut c = Comparison {
        pixels: (a.len() / 4) as u64,
        ..Comparison::default()
    };
    for (i, (p, q)) in a.chunks_exact(4).zip(b.chunks_exact(4)).enumerate() {
        let d = p
            .iter()
            .zip(q)
            .map(|(x, y)| x.abs_diff(*y))
            .max()
            .unwrap_or(0);
        if d == 0 {
            c.identical += 1;
            continue;
        }
        let row = (i / width as usize) as u32;
        c.first_row.get_or_insert(row);
        c.last_row = Some(row);
        c.max_diff = c.max_diff.max(d);
        if d > 8 {
            c.over_8 += 1;
        }
    }
    Some(c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_identical_and_large_differences() {
        let a = [0u8, 0, 0, 255, 10, 10, 10, 255, 100, 0, 0, 255, 7, 7, 7, 7];
        let b = [0u8, 0, 0, 255, 19, 10, 10, 255, 108, 0, 0, 255, 7, 7, 7, 7];
        let c = compare_rgba8(&a, &b, 2).unwrap();
        assert_eq!((c.pixels, c.identical, c.over_8, c.max_diff), (4, 2, 1, 9));
        assert_eq!((c.first_row, c.last_row), (Some(0), Some(1)));
        assert_eq!(compare_rgba8(&a, &b[..8], 2), None);
    }
}
