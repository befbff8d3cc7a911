//! The 2x2 pixel quad: the unit of shading, and its finite-difference derivatives.
//!
//! Lane order is Vulkan's: 0 = top-left, 1 = top-right (right of 0), 2 = bottom-left
//! (below 0), 3 = bottom-right. A partly covered quad is still shaded at all four lanes
//! (the uncovered ones are *helper* lanes) so that derivatives exist everywhere.

/// Lane index of the top-left pixel.
pub const TL: usize = 0;
/// Lane index of the top-right pixel.
pub const TR: usize = 1;
/// Lane index of the bottom-left pixel.
pub const BL: usize = 2;
/// Lane index of the bottom-right pixel.
pub const BR: usize = 3;

/// One 2x2 quad handed to the shader.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quad<const N: usize> {
    /// Column of the top-left pixel (always even).
    pub x: u32,
    /// Row of the top-left pixel (always even).
    pub y: u32,
    /// Live lanes: covered and passing the depth test (bit `i` = lane `i`).
    pub mask: u8,
    /// Perspective-correct attributes, `attrs[k][lane]`, for all four lanes (helpers too).
    pub attrs: [[f32; 4]; N],
    /// Window depth per lane.
    pub depth: [f32; 4],
}

/// How `dPdx`/`dPdy` are formed inside a quad (Vulkan "Derivative Operations").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Derivatives {
    /// One pair per quad, from the top-left lane: `dx = P1 - P0`, `dy = P2 - P0` for
    /// every lane (what GPUs' texture units use by default).
    #[default]
    Coarse,
    /// Per row and per column: `dx = P1 - P0` in the top row and `P3 - P2` in the
    /// bottom row; `dy = P2 - P0` in the left column and `P3 - P1` in the right one.
    Fine,
}

impl Derivatives {
    /// `dP/dx` of a per-lane value, for all four lanes.
    #[inline]
    #[must_use]
    pub fn ddx(self, p: [f32; 4]) -> [f32; 4] {
        match self {
            Self::Coarse => [p[TR] - p[TL]; 4],
            Self::Fine => {
                let (top, bottom) = (p[TR] - p[TL], p[BR] - p[BL]);
                [top, top, bottom, bottom]
            }
        }
    }

    /// `dP/dy` of a per-lane value, for all four lanes.
    #[inline]
    #[must_use]
    pub fn ddy(self, p: [f32; 4]) -> [f32; 4] {
        match self {
            Self::Coarse => [p[BL] - p[TL]; 4],
            Self::Fine => {
                let (left, right) = (p[BL] - p[TL], p[BR] - p[TR]);
                [left, right, left, right]
            }
        }
    }
}

/// The 4-bit quad mask of the quad at `(qx, qy)` (0..2 each) inside a 4x4 block mask
/// whose bit `4·row + column` is the pixel at (column, row).
#[inline]
#[must_use]
pub fn quad_mask(block: u16, qx: u32, qy: u32) -> u8 {
    let s = 8 * qy + 2 * qx;
    let top = (block >> s) & 0b11;
    let bottom = (block >> (s + 4)) & 0b11;
    (top | (bottom << 2)) as u8
}

#[cfg(test)]
mod tests {
    use super::*;

    // P = x² + 10·y² sampled at a quad whose TL is at (1, 2): lanes (1,2) (2,2) (1,3) (2,3).
    const P: [f32; 4] = [41.0, 44.0, 91.0, 94.0];

    #[test]
    fn coarse_uses_the_top_left_pair_everywhere() {
        assert_eq!(Derivatives::Coarse.ddx(P), [3.0; 4]);
        assert_eq!(Derivatives::Coarse.ddy(P), [50.0; 4]);
    }

    #[test]
    fn fine_uses_rows_and_columns() {
        // d(x²)/dx by forward difference from x=1 is 3 in both rows here, so use an
        // asymmetric value instead.
        let q = [1.0, 2.0, 10.0, 30.0];
        assert_eq!(Derivatives::Fine.ddx(q), [1.0, 1.0, 20.0, 20.0]);
        assert_eq!(Derivatives::Fine.ddy(q), [9.0, 28.0, 9.0, 28.0]);
        assert_eq!(Derivatives::Fine.ddx(P), [3.0; 4]);
    }

    #[test]
    fn quad_masks_follow_lane_order() {
        // Pixels (0,0), (1,1) of the block → quad (0,0) lanes TL and BR.
        assert_eq!(quad_mask(0b0000_0000_0010_0001, 0, 0), 0b1001);
        // Pixel (3,3) → quad (1,1), lane BR.
        assert_eq!(quad_mask(1 << 15, 1, 1), 0b1000);
        // Pixel (2,1) → quad (1,0), lane BL.
        assert_eq!(quad_mask(1 << 6, 1, 0), 0b0100);
        assert_eq!(quad_mask(0xFFFF, 1, 0), 0b1111);
    }
}
