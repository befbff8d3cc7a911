//! A false-colour ramp for heatmaps: deep indigo → blue → teal → green →
//! yellow → cream, with luma rising strictly along it, so the order of values
//! survives greyscale printing and colour-vision deficiencies.
//!
//! The ramp is piecewise linear (in sRGB) through twelve evenly spaced control
//! points, chosen for texrast. It has no red end on purpose: every hue past
//! yellow towards red is darker than yellow, which would break monotone luma.

use image::Rgba;

/// Control points, evenly spaced over `t ∈ [0, 1]`; their luma
/// (0.2126 R + 0.7152 G + 0.0722 B) rises 17, 38, 62, 90, 113, 130, 148, 167,
/// 187, 203, 221, 243.
const RAMP: [[u8; 3]; 12] = [
    [20, 12, 60],
    [38, 30, 120],
    [30, 60, 175],
    [20, 100, 200],
    [15, 135, 190],
    [20, 160, 160],
    [50, 180, 120],
    [100, 196, 80],
    [160, 208, 55],
    [215, 215, 50],
    [250, 225, 90],
    [255, 245, 190],
];

/// Colour of pixels without a value (NaN): dark neutral grey, unlike any ramp
/// colour (the ramp's darkest point is saturated indigo).
pub const NO_VALUE: Rgba<u8> = Rgba([64, 64, 64, 255]);

/// The ramp colour at `t`, clamped to `[0, 1]` (NaN gives [`NO_VALUE`]).
/// `colormap(0.0)` and `colormap(1.0)` are exactly the end points.
#[must_use]
pub fn colormap(t: f32) -> Rgba<u8> {
    if t.is_nan() {
        return NO_VALUE;
    }
    let segments = (RAMP.len() - 1) as f32;
    let x = t.clamp(0.0, 1.0) * segments;
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let k = (x.floor() as usize).min(RAMP.len() - 2);
    let f = x - k as f32;
    let (a, b) = (RAMP[k], RAMP[k + 1]);
    let mut out = [0, 0, 0, 255];
    for c in 0..3 {
        let v = f32::from(a[c]) + (f32::from(b[c]) - f32::from(a[c])) * f;
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        {
            out[c] = v.round().clamp(0.0, 255.0) as u8;
        }
    }
    Rgba(out)
}

/// Luma of an sRGB colour (Rec. 709 weights on the encoded values).
#[must_use]
pub fn luma(c: Rgba<u8>) -> f32 {
    0.2126 * f32::from(c[0]) + 0.7152 * f32::from(c[1]) + 0.0722 * f32::from(c[2])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ends_are_exact_and_input_clamps() {
        assert_eq!(colormap(0.0), Rgba([20, 12, 60, 255]));
        assert_eq!(colormap(1.0), Rgba([255, 245, 190, 255]));
        assert_eq!(colormap(-5.0), colormap(0.0));
        assert_eq!(colormap(f32::INFINITY), colormap(1.0));
        assert_eq!(colormap(f32::NEG_INFINITY), colormap(0.0));
        assert_eq!(colormap(f32::NAN), NO_VALUE);
        // Control point 6 of 11.
        assert_eq!(colormap(6.0 / 11.0), Rgba([50, 180, 120, 255]));
    }

    #[test]
    fn luma_rises_strictly_over_256_steps() {
        let mut prev = f32::NEG_INFINITY;
        for i in 0..256u16 {
            let c = colormap(f32::from(i) / 255.0);
            let l = luma(c);
            assert!(l > prev, "step {i}: {c:?} luma {l} <= {prev}");
            prev = l;
        }
        assert!(luma(colormap(1.0)) - luma(colormap(0.0)) > 200.0);
    }

    #[test]
    fn no_value_grey_is_not_on_the_ramp() {
        for i in 0..=1000u16 {
            let c = colormap(f32::from(i) / 1000.0);
            let d: i32 = (0..3)
                .map(|k| (i32::from(c[k]) - i32::from(NO_VALUE[k])).abs())
                .sum();
            assert!(
                d > 40,
                "t = {}: {c:?} too close to the no-value grey",
                f32::from(i) / 1000.0
            );
        }
    }
}
