//! Fixed-point conventions and the numeric budget of the rasterizer.
//!
//! Window coordinates are snapped to 24.8 fixed point ([`SUBPIXEL_BITS`] = 8) and all
//! coverage arithmetic is done on integers, so coverage is exact and independent of
//! the order in which vertices or triangles arrive.
//!
//! # Budget
//!
//! * Every snapped coordinate lies in `[-MAX_COORD_PX, MAX_COORD_PX]` pixels, i.e.
//!   `|X| <= 2^21 · 2^8 = 2^29` sub-pixel units. The clipper's guard band guarantees
//!   this (see [`guard_band_ndc`]).
//! * Edge deltas `A = y_a - y_b`, `B = x_b - x_a` satisfy `|A|, |B| <= 2^30`.
//! * The edge constant `C = -(A·x_a + B·y_a)` is bounded by `2 · 2^30 · 2^29 = 2^60`.
//! * Pixel centres lie inside the target, `|p| <= MAX_TARGET_SIZE · 2^8 = 2^22`, so an
//!   edge value `A·p_x + B·p_y + C` is bounded by `2·2^30·2^22 + 2^60 < 2^61`: it fits an
//!   `i64` with two bits to spare. Twice the signed area, `A·(x_c - x_a) + B·(y_c - y_a)`,
//!   is bounded by `2 · 2^30 · 2^30 = 2^61`, also inside `i64`.
//!
//! The per-pixel step of an edge in x is `A · 2^8`, bounded by `2^38`; stepping across a
//! whole target (`2^14` pixels) adds at most `2^52`, again far inside `i64`.

/// Number of fractional bits of a snapped window coordinate.
pub const SUBPIXEL_BITS: u32 = 8;
/// One pixel in sub-pixel units.
pub const SUBPIXEL_ONE: i64 = 1 << SUBPIXEL_BITS;
/// Half a pixel in sub-pixel units: pixel centres sit at `k · ONE + HALF`.
pub const SUBPIXEL_HALF: i64 = SUBPIXEL_ONE / 2;

/// Largest target side the budget above allows (`2^14`).
pub const MAX_TARGET_SIZE: u32 = 1 << 14;

/// Largest magnitude of a window coordinate after clipping, in pixels (`2^21`).
///
/// Derivation: the edge-value bound `< 2^61` above needs `|X| <= 2^29` sub-pixel units.
pub const MAX_COORD_PX: f64 = (1u64 << 21) as f64;

/// Largest magnitude of a snapped coordinate, in sub-pixel units (`2^29`).
pub const MAX_COORD_FIXED: i64 = 1 << 29;

/// The guard band in NDC for a viewport extent of `size` pixels: a clip-space point
/// with `|x| <= g·w` maps to a window coordinate of magnitude at most
/// `(1 + g) · size / 2 <= MAX_COORD_PX - 1` (one pixel of margin for rounding).
#[inline]
#[must_use]
pub fn guard_band_ndc(size: u32) -> f32 {
    let half = f64::from(size.max(1)) / 2.0;
    // (1 + g)·half <= MAX_COORD_PX - 1  ⇔  g <= (MAX_COORD_PX - 1)/half - 1.
    // Rounded down to f32 so that the f32 comparison never admits more than that.
    let g = (MAX_COORD_PX - 1.0) / half - 1.0;
    let gf = g as f32;
    if f64::from(gf) > g {
        f32::from_bits(gf.to_bits() - 1)
    } else {
        gf
    }
}

/// Snaps a window coordinate (pixels) to 24.8 fixed point, rounding to nearest with
/// ties to even (what SSE's `cvtps2dq` does in an OpenGL implementation's setup).
///
/// The caller guarantees `|x| <= MAX_COORD_PX` (the clipper does); this is checked in
/// debug builds.
#[inline]
#[must_use]
pub fn snap(x: f64) -> i64 {
    debug_assert!(
        x.is_finite() && x.abs() <= MAX_COORD_PX,
        "coordinate {x} outside the guard band"
    );
    (x * SUBPIXEL_ONE as f64).round_ties_even() as i64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn guard_band_keeps_coordinates_inside_the_budget() {
        for size in [1, 2, 3, 640, 1080, 1920, 4095, MAX_TARGET_SIZE] {
            let g = f64::from(guard_band_ndc(size));
            let far = (1.0 + g) * f64::from(size) / 2.0;
            assert!(far <= MAX_COORD_PX - 1.0, "size {size}: {far}");
            assert!(snap(far).abs() <= MAX_COORD_FIXED);
            assert!(g > 1.0, "the guard band must contain the viewport");
        }
    }

    #[test]
    fn snap_rounds_to_nearest_subpixel() {
        assert_eq!(snap(0.0), 0);
        assert_eq!(snap(1.0), 256);
        assert_eq!(snap(0.5 / 256.0 + 1e-9), 1);
        assert_eq!(snap(-1.0 / 256.0), -1);
        assert_eq!(snap(10.25), 2624);
    }

    #[test]
    fn worst_case_edge_value_fits_i64() {
        let c = i128::from(MAX_COORD_FIXED);
        let d = 2 * c; // |A|, |B|
        let p = i128::from(MAX_TARGET_SIZE) * i128::from(SUBPIXEL_ONE);
        let edge = 2 * d * (p + c);
        assert!(edge < i128::from(i64::MAX) / 2, "{edge}");
        assert!(2 * d * d <= i128::from(i64::MAX) / 2);
    }
}
