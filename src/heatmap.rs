//! False-colour heatmaps of per-pixel values (LOD, anisotropy, texel fetches,
//! cache misses) with a legend: the [`colormap`](crate::colormap) ramp, the
//! value range and ticks, and a title, drawn with the built-in font.
//!
//! The output is the `width x height` value image at the top-left, with a legend
//! strip below it; if the legend needs more width than the image (tiny images),
//! the output is widened and the area right of the image is legend background.

use core::fmt;
use core::str::FromStr;

use image::{Rgba, RgbaImage};

use crate::canvas::{Canvas, CanvasError};
use crate::colormap::{colormap, NO_VALUE};
use crate::font;

/// Legend background.
pub const LEGEND_BACKGROUND: Rgba<u8> = Rgba([16, 16, 16, 255]);
/// Legend text and tick colour.
pub const LEGEND_INK: Rgba<u8> = Rgba([235, 235, 235, 255]);

/// How values map to the colour ramp.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Scale {
    /// `t = (v - min) / (max - min)`.
    #[default]
    Linear,
    /// `t = (log2 v - log2 min) / (log2 max - log2 min)` over the positive
    /// values; values `<= 0` are drawn at the low end of the ramp.
    Log2,
}

impl Scale {
    /// The CLI name (`linear`, `log2`).
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::Linear => "linear",
            Self::Log2 => "log2",
        }
    }
}

impl fmt::Display for Scale {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// An unknown scale name.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown heatmap scale {0:?} (expected linear or log2)")]
pub struct ScaleParseError(pub String);

impl FromStr for Scale {
    type Err = ScaleParseError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "linear" => Ok(Self::Linear),
            "log2" | "log" => Ok(Self::Log2),
            _ => Err(ScaleParseError(s.to_owned())),
        }
    }
}

/// Errors making a heatmap.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum HeatmapError {
    /// `values.len() != width * height`.
    #[error("heatmap of {width}x{height} needs {expected} values, got {got}")]
    SizeMismatch {
        /// Requested width.
        width: u32,
        /// Requested height.
        height: u32,
        /// `width * height`.
        expected: u64,
        /// `values.len()`.
        got: usize,
    },
    /// Width or height is zero.
    #[error("heatmap size {width}x{height} is empty")]
    Empty {
        /// Requested width.
        width: u32,
        /// Requested height.
        height: u32,
    },
    /// The output image would be too large.
    #[error(transparent)]
    Canvas(#[from] CanvasError),
}

/// The value range the ramp spans: `(min, max)` over the finite values (for
/// [`Scale::Log2`], the finite positive ones); `None` if there are none.
#[must_use]
pub fn value_range(values: &[f32], scale: Scale) -> Option<(f32, f32)> {
    values
        .iter()
        .copied()
        .filter(|v| v.is_finite() && (scale == Scale::Linear || *v > 0.0))
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

/// Maps a value to `t ∈ [0, 1]` for the range; `None` for no value (non-finite).
/// A degenerate range (`min == max`) maps every value to `0.5`.
#[must_use]
pub fn normalise(v: f32, range: (f32, f32), scale: Scale) -> Option<f32> {
    if !v.is_finite() {
        return None;
    }
    let f = |x: f32| match scale {
        Scale::Linear => f64::from(x),
        Scale::Log2 => f64::from(x).log2(),
    };
    if scale == Scale::Log2 && v <= 0.0 {
        return Some(0.0);
    }
    let (lo, hi) = (f(range.0), f(range.1));
    let span = hi - lo;
    if span.is_finite() && span > 0.0 {
        #[allow(clippy::cast_possible_truncation)]
        Some((((f(v) - lo) / span).clamp(0.0, 1.0)) as f32)
    } else {
        Some(0.5)
    }
}

/// The value at ramp position `t` (inverse of [`normalise`]).
fn value_at(t: f32, range: (f32, f32), scale: Scale) -> f32 {
    let (lo, hi) = (f64::from(range.0), f64::from(range.1));
    let t = f64::from(t);
    let v = match scale {
        Scale::Linear => lo + (hi - lo) * t,
        Scale::Log2 => (lo.log2() + (hi.log2() - lo.log2()) * t).exp2(),
    };
    #[allow(clippy::cast_possible_truncation)]
    let v = v as f32;
    v
}

/// Short label for a value: up to 4 significant digits, trailing zeros trimmed,
/// exponent notation beyond `1e5` and below `1e-3`.
#[must_use]
pub fn format_value(v: f32) -> String {
    if v == 0.0 {
        return "0".into();
    }
    if !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if !(1e-3..1e5).contains(&a) {
        return format!("{v:.2e}");
    }
    #[allow(clippy::cast_possible_truncation)]
    let digits = (3 - a.log10().floor() as i32).clamp(0, 4);
    let s = format!("{v:.*}", usize::try_from(digits).unwrap_or(0));
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        s
    }
}

/// Layout of the legend strip at a text scale.
struct Legend {
    s: u32,
    pad: u32,
    bar_h: u32,
    tick: u32,
}

impl Legend {
    fn new(image_width: u32) -> Self {
        let s = if image_width >= 800 { 2 } else { 1 };
        Self {
            s,
            pad: 4 * s,
            bar_h: 10 * s,
            tick: 3 * s,
        }
    }

    /// Strip height: title, bar, ticks, labels.
    fn height(&self) -> u32 {
        let text = font::LINE_HEIGHT * self.s;
        self.pad + text + self.pad + self.bar_h + self.tick + self.s + text + self.pad
    }
}

/// A false-colour image of `values` (row-major, `width x height`, row 0 at the
/// top) with a legend strip below: `title` (plus the scale for log2), a colour
/// bar, ticks at 0, ¼, ½, ¾ and 1 of the bar, and the values at its ends and
/// middle. NaN and infinite values draw as [`NO_VALUE`] grey.
///
/// # Errors
/// `values` is not `width * height` long, or the image is empty or too large.
pub fn heatmap(
    values: &[f32],
    width: u32,
    height: u32,
    scale: Scale,
    title: &str,
) -> Result<RgbaImage, HeatmapError> {
    let expected = u64::from(width) * u64::from(height);
    if u64::try_from(values.len()).ok() != Some(expected) {
        return Err(HeatmapError::SizeMismatch {
            width,
            height,
            expected,
            got: values.len(),
        });
    }
    if width == 0 || height == 0 {
        return Err(HeatmapError::Empty { width, height });
    }
    let range = value_range(values, scale);
    let legend = Legend::new(width);
    let s = legend.s;
    let title = match scale {
        Scale::Linear => title.to_owned(),
        Scale::Log2 => format!("{title} (log2 scale)"),
    };
    let labels: Vec<(f32, String)> = match range {
        None => vec![(0.0, "no values".to_owned())],
        Some((lo, hi)) if lo == hi => vec![(0.5, format_value(lo))],
        Some(r) => [0.0, 0.5, 1.0]
            .into_iter()
            .map(|t| (t, format_value(value_at(t, r, scale))))
            .collect(),
    };
    let labels_w: u32 = labels
        .iter()
        .map(|(_, l)| font::text_width(l, s) + 4 * s)
        .sum();
    let min_w = (font::text_width(&title, s).max(labels_w) + 2 * legend.pad).max(32 * s);
    let out_w = width.max(min_w);
    let mut canvas = Canvas::new(
        out_w,
        height.saturating_add(legend.height()),
        LEGEND_BACKGROUND,
    )?;

    // The values.
    let w = usize::try_from(width).unwrap_or(usize::MAX);
    for (i, &v) in values.iter().enumerate() {
        let c = match range.and_then(|r| normalise(v, r, scale)) {
            Some(t) => colormap(t),
            None if v.is_finite() => colormap(0.0), // log2 with no positive value
            None => NO_VALUE,
        };
        let (x, y) = (i % w, i / w);
        canvas.set(
            i64::try_from(x).unwrap_or(-1),
            i64::try_from(y).unwrap_or(-1),
            c,
        );
    }

    // Title.
    let mut y = i64::from(height + legend.pad);
    canvas.text(i64::from(legend.pad), y, &title, s, LEGEND_INK);
    y += i64::from(font::LINE_HEIGHT * s + legend.pad);

    // Colour bar from x0 to x1 (inclusive).
    let x0 = legend.pad;
    let x1 = out_w - 1 - legend.pad;
    let bar_w = x1 - x0;
    for x in x0..=x1 {
        let t = if bar_w == 0 {
            0.0
        } else {
            (x - x0) as f32 / bar_w as f32
        };
        canvas.fill_rect(i64::from(x), y, 1, legend.bar_h, colormap(t));
    }
    y += i64::from(legend.bar_h);
    let tick_x = |t: f32| {
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        let dx = (t * bar_w as f32).round() as u32;
        i64::from(x0 + dx.min(bar_w))
    };
    if range.is_some() {
        for t in [0.0, 0.25, 0.5, 0.75, 1.0] {
            canvas.fill_rect(tick_x(t) - i64::from(s / 2), y, s, legend.tick, LEGEND_INK);
        }
    }
    y += i64::from(legend.tick + s);

    // Labels: left-aligned at the left end, right-aligned at the right end,
    // centred in between; one that would overlap the previous is skipped.
    let mut free_from = i64::MIN;
    for (t, text) in &labels {
        let w = i64::from(font::text_width(text, s));
        let cx = tick_x(*t);
        let lx = if *t == 0.0 {
            cx
        } else if *t == 1.0 {
            cx - w + 1
        } else {
            cx - w / 2
        };
        let lx = lx.clamp(0, i64::from(out_w).saturating_sub(w));
        if lx >= free_from {
            canvas.text(lx, y, text, s, LEGEND_INK);
            free_from = lx + w + i64::from(4 * s);
        }
    }
    Ok(canvas.into_image())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pixels_of(img: &RgbaImage, c: Rgba<u8>) -> usize {
        img.pixels().filter(|p| **p == c).count()
    }

    #[test]
    fn min_and_max_get_the_ramp_ends_and_nan_is_grey() {
        let values = [1.0, 2.0, f32::NAN, 5.0, 3.0, f32::INFINITY];
        let img = heatmap(&values, 3, 2, Scale::Linear, "lod").unwrap();
        assert_eq!(img.get_pixel(0, 0), &colormap(0.0));
        assert_eq!(img.get_pixel(0, 1), &colormap(1.0));
        assert_eq!(img.get_pixel(1, 0), &colormap(0.25));
        assert_eq!(img.get_pixel(2, 0), &NO_VALUE);
        assert_eq!(img.get_pixel(2, 1), &NO_VALUE);
        assert_eq!(img.get_pixel(1, 1), &colormap(0.5));
    }

    #[test]
    fn legend_is_appended_with_text() {
        let (w, h) = (200, 50);
        let values: Vec<f32> = (0..w * h).map(|i| (i % w) as f32).collect();
        let img = heatmap(&values, w, h, Scale::Linear, "texel fetches per pixel").unwrap();
        assert_eq!(img.width(), w);
        assert!(img.height() > h);
        let legend = image::imageops::crop_imm(&img, 0, h, w, img.height() - h).to_image();
        // Text and ticks drawn in the legend ink; the bar spans the ramp.
        assert!(pixels_of(&legend, LEGEND_INK) > 100);
        assert!(pixels_of(&legend, colormap(0.0)) >= 1);
        assert!(pixels_of(&legend, colormap(1.0)) >= 1);
        // Labels "0", "99.5" and "199" appear: text ink in the bottom row band.
        let labels_top = img.height() - 4 - font::LINE_HEIGHT;
        let label_ink = (labels_top..img.height())
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .filter(|&(x, y)| img.get_pixel(x, y) == &LEGEND_INK)
            .count();
        let want: u32 = "099.5199"
            .chars()
            .map(|c| font::glyph(c).iter().map(|r| r.count_ones()).sum::<u32>())
            .sum();
        assert_eq!(label_ink, usize::try_from(want).unwrap());
    }

    #[test]
    fn tiny_images_get_a_wider_legend() {
        let img = heatmap(&[0.5], 1, 1, Scale::Linear, "misses").unwrap();
        assert!(img.width() > 1 && img.height() > 1);
        assert_eq!(img.get_pixel(0, 0), &colormap(0.5));
        assert_eq!(img.get_pixel(1, 0), &LEGEND_BACKGROUND);
    }

    #[test]
    fn constant_and_empty_inputs_work() {
        let img = heatmap(&[7.0; 12], 4, 3, Scale::Linear, "c").unwrap();
        assert!(img.pixels().all(|p| p[3] == 255));
        for y in 0..3 {
            for x in 0..4 {
                assert_eq!(img.get_pixel(x, y), &colormap(0.5));
            }
        }
        let img = heatmap(&[f32::NAN; 4], 2, 2, Scale::Log2, "none").unwrap();
        assert_eq!(img.get_pixel(1, 1), &NO_VALUE);
        let img = heatmap(&[0.0, -1.0, 0.0, 0.0], 2, 2, Scale::Log2, "zeros").unwrap();
        assert_eq!(img.get_pixel(1, 0), &colormap(0.0));
        assert_eq!(
            heatmap(&[], 0, 3, Scale::Linear, ""),
            Err(HeatmapError::Empty {
                width: 0,
                height: 3
            })
        );
        assert_eq!(
            heatmap(&[1.0; 3], 2, 2, Scale::Linear, "x")
                .unwrap_err()
                .to_string(),
            "heatmap of 2x2 needs 4 values, got 3"
        );
        let extreme = [f32::MAX, -f32::MAX, f32::MIN_POSITIVE, 0.0];
        let img = heatmap(&extreme, 2, 2, Scale::Linear, "x").unwrap();
        assert_eq!(img.get_pixel(0, 0), &colormap(1.0));
        assert_eq!(img.get_pixel(1, 0), &colormap(0.0));
        let img = heatmap(&extreme, 2, 2, Scale::Log2, "x").unwrap();
        assert_eq!(img.get_pixel(0, 0), &colormap(1.0));
        assert_eq!(img.get_pixel(0, 1), &colormap(0.0));
    }

    #[test]
    fn log2_scale_spaces_powers_of_two_evenly() {
        let values = [1.0, 2.0, 4.0, 16.0, 0.0];
        let img = heatmap(&values, 5, 1, Scale::Log2, "fetches").unwrap();
        assert_eq!(img.get_pixel(0, 0), &colormap(0.0));
        assert_eq!(img.get_pixel(1, 0), &colormap(0.25));
        assert_eq!(img.get_pixel(2, 0), &colormap(0.5));
        assert_eq!(img.get_pixel(3, 0), &colormap(1.0));
        assert_eq!(img.get_pixel(4, 0), &colormap(0.0));
        assert_eq!(value_range(&values, Scale::Log2), Some((1.0, 16.0)));
        assert_eq!(value_range(&values, Scale::Linear), Some((0.0, 16.0)));
    }

    #[test]
    fn value_labels() {
        assert_eq!(format_value(0.0), "0");
        assert_eq!(format_value(199.0), "199");
        assert_eq!(format_value(99.5), "99.5");
        assert_eq!(format_value(-1.25), "-1.25");
        assert_eq!(format_value(0.0123), "0.0123");
        assert_eq!(format_value(12345.0), "12345");
        assert_eq!(format_value(123_456.0), "1.23e5");
        assert_eq!(format_value(0.000_25), "2.50e-4");
        assert_eq!(format_value(f32::NAN), "NaN");
    }

    #[test]
    fn scale_names_parse() {
        assert_eq!("log2".parse::<Scale>(), Ok(Scale::Log2));
        assert_eq!("Linear".parse::<Scale>(), Ok(Scale::Linear));
        assert_eq!(Scale::Log2.to_string(), "log2");
        assert!("cubic".parse::<Scale>().is_err());
    }
}
