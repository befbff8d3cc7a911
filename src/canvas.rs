//! A small RGBA8 raster canvas: filled rectangles, antialiased lines and
//! points, and text in the built-in [`font`]. Used for heatmap
//! legends now and plots later; independent of any installed font.
//!
//! Coordinates are pixels, `(0, 0)` the top-left corner; pixel `(x, y)` covers
//! `[x, x + 1) x [y, y + 1)`, so its centre is `(x + 0.5, y + 0.5)`. Everything
//! is clipped to the canvas; drawing never panics. Colours are straight
//! (non-premultiplied) sRGB RGBA8, composited with "over" in sRGB space.

use image::{Rgba, RgbaImage};

use crate::font;

/// Most pixels a canvas may have (2^28: 1 GiB of RGBA8).
pub const MAX_PIXELS: u64 = 1 << 28;

/// Errors creating a [`Canvas`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum CanvasError {
    /// Width or height is zero, or the canvas has more than [`MAX_PIXELS`].
    #[error("canvas size {width}x{height} is empty or exceeds {MAX_PIXELS} pixels")]
    BadSize {
        /// Requested width.
        width: u32,
        /// Requested height.
        height: u32,
    },
}

/// An RGBA8 image to draw on.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Canvas {
    image: RgbaImage,
}

/// Composites `src` with coverage `cov` (in `[0, 1]`) over `dst`.
#[must_use]
pub fn blend(dst: Rgba<u8>, src: Rgba<u8>, cov: f32) -> Rgba<u8> {
    let a = (f32::from(src[3]) / 255.0) * cov.clamp(0.0, 1.0);
    if a <= 0.0 {
        return dst;
    }
    let da = f32::from(dst[3]) / 255.0;
    let out_a = a + da * (1.0 - a);
    let mut out = [0u8; 4];
    for (c, o) in out.iter_mut().enumerate().take(3) {
        let v = (f32::from(src[c]) * a + f32::from(dst[c]) * da * (1.0 - a)) / out_a;
        *o = to_u8(v);
    }
    out[3] = to_u8(out_a * 255.0);
    Rgba(out)
}

/// Rounds and clamps to `0..=255`.
#[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
fn to_u8(v: f32) -> u8 {
    v.round().clamp(0.0, 255.0) as u8
}

/// Clamps a float pixel coordinate range to `0..limit` as integers.
#[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
fn span(lo: f32, hi: f32, limit: u32) -> core::ops::Range<u32> {
    let l = lo.floor().clamp(0.0, limit as f32) as u32;
    let h = hi.ceil().clamp(0.0, limit as f32) as u32;
    l..h.max(l)
}

impl Canvas {
    /// A `width x height` canvas filled with `background`.
    ///
    /// # Errors
    /// A zero dimension or more than [`MAX_PIXELS`] pixels.
    pub fn new(width: u32, height: u32, background: Rgba<u8>) -> Result<Self, CanvasError> {
        if width == 0 || height == 0 || u64::from(width) * u64::from(height) > MAX_PIXELS {
            return Err(CanvasError::BadSize { width, height });
        }
        Ok(Self {
            image: RgbaImage::from_pixel(width, height, background),
        })
    }

    /// Width in pixels.
    #[must_use]
    pub fn width(&self) -> u32 {
        self.image.width()
    }

    /// Height in pixels.
    #[must_use]
    pub fn height(&self) -> u32 {
        self.image.height()
    }

    /// The image drawn so far.
    #[must_use]
    pub const fn image(&self) -> &RgbaImage {
        &self.image
    }

    /// Consumes the canvas, returning its image.
    #[must_use]
    pub fn into_image(self) -> RgbaImage {
        self.image
    }

    /// The pixel at `(x, y)`, `None` outside.
    #[must_use]
    pub fn pixel(&self, x: u32, y: u32) -> Option<Rgba<u8>> {
        self.image.get_pixel_checked(x, y).copied()
    }

    /// Sets pixel `(x, y)` (ignored outside).
    pub fn set(&mut self, x: i64, y: i64, c: Rgba<u8>) {
        if let (Ok(x), Ok(y)) = (u32::try_from(x), u32::try_from(y)) {
            if let Some(p) = self.image.get_pixel_mut_checked(x, y) {
                *p = c;
            }
        }
    }

    /// Composites `c` over pixel `(x, y)` with coverage `cov` (ignored outside).
    pub fn blend_pixel(&mut self, x: u32, y: u32, c: Rgba<u8>, cov: f32) {
        if let Some(p) = self.image.get_pixel_mut_checked(x, y) {
            *p = blend(*p, c, cov);
        }
    }

    /// Fills the `w x h` rectangle with top-left `(x, y)` with `c` (replacing,
    /// not blending), clipped.
    pub fn fill_rect(&mut self, x: i64, y: i64, w: u32, h: u32, c: Rgba<u8>) {
        let clip = |v: i64, limit: u32| u32::try_from(v.clamp(0, i64::from(limit))).unwrap_or(0);
        let (x0, x1) = (
            clip(x, self.width()),
            clip(x.saturating_add(i64::from(w)), self.width()),
        );
        let (y0, y1) = (
            clip(y, self.height()),
            clip(y.saturating_add(i64::from(h)), self.height()),
        );
        for yy in y0..y1 {
            for xx in x0..x1 {
                self.image.put_pixel(xx, yy, c);
            }
        }
    }

    /// Copies `src` with its top-left corner at `(x, y)`, clipped.
    pub fn blit(&mut self, x: i64, y: i64, src: &RgbaImage) {
        for (sx, sy, p) in src.enumerate_pixels() {
            self.set(x + i64::from(sx), y + i64::from(sy), *p);
        }
    }

    /// An antialiased line segment from `(x0, y0)` to `(x1, y1)` of the given
    /// `width` (round caps), coverage from each pixel centre's distance to the
    /// segment. Non-finite input draws nothing.
    pub fn line(&mut self, x0: f32, y0: f32, x1: f32, y1: f32, width: f32, c: Rgba<u8>) {
        if ![x0, y0, x1, y1, width].iter().all(|v| v.is_finite()) || width <= 0.0 {
            return;
        }
        let r = width / 2.0;
        let (dx, dy) = (x1 - x0, y1 - y0);
        let len2 = dx * dx + dy * dy;
        // Walk the pixels along the major axis; at each, the minor-axis span
        // the stroke can reach.
        let steep = dy.abs() > dx.abs();
        let (a0, a1) = if steep {
            (y0.min(y1), y0.max(y1))
        } else {
            (x0.min(x1), x0.max(x1))
        };
        let (w, h) = (self.width(), self.height());
        let major_limit = if steep { h } else { w };
        let minor_limit = if steep { w } else { h };
        for m in span(a0 - r - 1.0, a1 + r + 1.0, major_limit) {
            let mc = m as f32 + 0.5;
            // Minor coordinate of the centre line at this major coordinate.
            let t = if steep {
                if dy == 0.0 {
                    0.0
                } else {
                    (mc - y0) / dy
                }
            } else if dx == 0.0 {
                0.0
            } else {
                (mc - x0) / dx
            };
            let t = t.clamp(0.0, 1.0);
            let centre = if steep { x0 + dx * t } else { y0 + dy * t };
            for n in span(centre - r - 1.5, centre + r + 1.5, minor_limit) {
                let (px, py) = if steep { (n, m) } else { (m, n) };
                let (cx, cy) = (px as f32 + 0.5, py as f32 + 0.5);
                let s = if len2 > 0.0 {
                    (((cx - x0) * dx + (cy - y0) * dy) / len2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                let (ex, ey) = (cx - (x0 + dx * s), cy - (y0 + dy * s));
                let d = (ex * ex + ey * ey).sqrt();
                let cov = (r + 0.5 - d).clamp(0.0, 1.0);
                if cov > 0.0 {
                    self.blend_pixel(px, py, c, cov);
                }
            }
        }
    }

    /// An antialiased filled disc of `radius` centred at `(cx, cy)`.
    /// Non-finite input draws nothing.
    pub fn point(&mut self, cx: f32, cy: f32, radius: f32, c: Rgba<u8>) {
        if ![cx, cy, radius].iter().all(|v| v.is_finite()) || radius <= 0.0 {
            return;
        }
        for y in span(cy - radius - 1.0, cy + radius + 1.0, self.height()) {
            for x in span(cx - radius - 1.0, cx + radius + 1.0, self.width()) {
                let (ex, ey) = (x as f32 + 0.5 - cx, y as f32 + 0.5 - cy);
                let cov = (radius + 0.5 - (ex * ex + ey * ey).sqrt()).clamp(0.0, 1.0);
                if cov > 0.0 {
                    self.blend_pixel(x, y, c, cov);
                }
            }
        }
    }

    /// Draws `text` with the top-left of its first glyph cell at `(x, y)`, each
    /// font pixel a `scale x scale` square (scale 0 draws nothing). `\n` starts
    /// a new line. Returns the width of the widest line drawn, in pixels.
    pub fn text(&mut self, x: i64, y: i64, text: &str, scale: u32, c: Rgba<u8>) -> u32 {
        let s = i64::from(scale);
        let mut widest = 0;
        for (row, line) in text.split('\n').enumerate() {
            let ly = y.saturating_add(
                i64::try_from(row)
                    .unwrap_or(i64::MAX / 2)
                    .saturating_mul(i64::from(font::LINE_HEIGHT) * s),
            );
            for (col, ch) in line.chars().enumerate() {
                let gx = x.saturating_add(
                    i64::try_from(col)
                        .unwrap_or(i64::MAX / 2)
                        .saturating_mul(i64::from(font::ADVANCE) * s),
                );
                if gx >= i64::from(self.width()) {
                    break;
                }
                let g = font::glyph(ch);
                for gy in 0..font::GLYPH_HEIGHT {
                    for gxx in 0..font::GLYPH_WIDTH {
                        if font::ink(g, gxx, gy) {
                            self.fill_rect(
                                gx + i64::from(gxx) * s,
                                ly + i64::from(gy) * s,
                                scale,
                                scale,
                                c,
                            );
                        }
                    }
                }
            }
            widest = widest.max(font::text_width(line, scale));
        }
        widest
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const BLACK: Rgba<u8> = Rgba([0, 0, 0, 255]);
    const WHITE: Rgba<u8> = Rgba([255, 255, 255, 255]);

    fn ink(c: &Canvas) -> usize {
        c.image().pixels().filter(|p| **p != BLACK).count()
    }

    #[test]
    fn bad_sizes_are_errors() {
        assert!(Canvas::new(0, 5, BLACK).is_err());
        assert!(Canvas::new(1 << 16, 1 << 13, BLACK).is_err());
        assert_eq!(
            Canvas::new(0, 5, BLACK).unwrap_err().to_string(),
            "canvas size 0x5 is empty or exceeds 268435456 pixels"
        );
    }

    #[test]
    fn fill_rect_clips() {
        let mut c = Canvas::new(8, 6, BLACK).unwrap();
        c.fill_rect(-2, -2, 4, 4, WHITE);
        assert_eq!(ink(&c), 4);
        c.fill_rect(6, 4, 100, 100, WHITE);
        assert_eq!(ink(&c), 8);
        c.fill_rect(i64::MAX, i64::MIN, u32::MAX, u32::MAX, WHITE);
        c.fill_rect(i64::MIN, i64::MIN, u32::MAX, u32::MAX, WHITE);
        assert_eq!(ink(&c), 8);
        c.fill_rect(-10, -10, u32::MAX, u32::MAX, WHITE);
        assert_eq!(ink(&c), 48);
    }

    #[test]
    fn blend_over() {
        assert_eq!(blend(BLACK, WHITE, 1.0), WHITE);
        assert_eq!(blend(BLACK, WHITE, 0.0), BLACK);
        assert_eq!(blend(BLACK, WHITE, 0.5), Rgba([128, 128, 128, 255]));
        assert_eq!(blend(BLACK, Rgba([255, 255, 255, 0]), 1.0), BLACK);
        assert_eq!(
            blend(Rgba([9, 9, 9, 0]), Rgba([200, 0, 0, 255]), 1.0),
            Rgba([200, 0, 0, 255])
        );
    }

    #[test]
    fn horizontal_line_covers_its_pixels() {
        let mut c = Canvas::new(10, 5, BLACK).unwrap();
        // Centre line y = 2.5, width 1: exactly row 2, columns 2..=7 fully
        // (the round caps, radius 0.5, reach no further pixel centre).
        c.line(2.5, 2.5, 7.5, 2.5, 1.0, WHITE);
        for x in 2..=7 {
            assert_eq!(c.pixel(x, 2), Some(WHITE), "x = {x}");
        }
        assert_eq!(c.pixel(5, 1), Some(BLACK));
        assert_eq!(c.pixel(5, 3), Some(BLACK));
        assert_eq!(c.pixel(0, 2), Some(BLACK));
        assert_eq!(c.pixel(9, 2), Some(BLACK));
    }

    #[test]
    fn diagonal_and_steep_lines_are_connected() {
        for (x0, y0, x1, y1) in [
            (0.5, 0.5, 19.5, 19.5),
            (3.5, 0.5, 5.5, 19.5),
            (19.5, 2.5, 0.5, 8.5),
        ] {
            let mut c = Canvas::new(20, 20, BLACK).unwrap();
            c.line(x0, y0, x1, y1, 1.0, WHITE);
            let steep = (y1 - y0).abs() > (x1 - x0).abs();
            // Every row (steep) or column (shallow) the segment spans has ink.
            let (lo, hi) = if steep {
                (y0.min(y1), y0.max(y1))
            } else {
                (x0.min(x1), x0.max(x1))
            };
            #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
            for m in (lo as u32)..=(hi as u32) {
                let any = (0..20).any(|n| {
                    let (x, y) = if steep { (n, m) } else { (m, n) };
                    c.pixel(x, y) != Some(BLACK)
                });
                assert!(any, "gap at {m} in {x0},{y0} -> {x1},{y1}");
            }
        }
    }

    #[test]
    fn degenerate_inputs_do_not_panic() {
        let mut c = Canvas::new(4, 4, BLACK).unwrap();
        c.line(f32::NAN, 0.0, 1.0, 1.0, 1.0, WHITE);
        c.line(0.0, 0.0, 1.0, 1.0, -1.0, WHITE);
        c.point(f32::INFINITY, 0.0, 1.0, WHITE);
        assert_eq!(ink(&c), 0);
        c.line(-1e30, -1e30, 1e30, 1e30, 1.0, WHITE);
        c.line(1.5, 1.5, 1.5, 1.5, 2.0, WHITE); // a dot
        c.point(1e30, 1e30, 1e30, WHITE);
        assert!(ink(&c) > 0);
    }

    #[test]
    fn point_is_a_disc() {
        let mut c = Canvas::new(11, 11, BLACK).unwrap();
        c.point(5.5, 5.5, 3.0, WHITE);
        assert_eq!(c.pixel(5, 5), Some(WHITE));
        // Centre distance 3 = radius: coverage 0.5; distance 4: none.
        assert_eq!(c.pixel(5, 2), Some(Rgba([128, 128, 128, 255])));
        assert_eq!(c.pixel(5, 1), Some(BLACK));
        assert_eq!(c.pixel(0, 0), Some(BLACK));
        assert_eq!(c.pixel(10, 5), Some(BLACK));
    }

    #[test]
    fn text_draws_font_pixels_scaled() {
        let mut c = Canvas::new(40, 30, BLACK).unwrap();
        let w = c.text(1, 1, "1-", 2, WHITE);
        assert_eq!(w, 2 * 11);
        // '1' stem: font column 2 → canvas columns 1 + 4..1 + 6, rows 1..15.
        assert_eq!(c.pixel(5, 1), Some(WHITE));
        assert_eq!(c.pixel(6, 14), Some(WHITE));
        assert_eq!(c.pixel(1, 1), Some(BLACK));
        // '-' row 3, starting at x = 1 + 12.
        assert_eq!(c.pixel(13, 1 + 6), Some(WHITE));
        let glyph_ink: u32 = [font::glyph('1'), font::glyph('-')]
            .iter()
            .map(|g| g.iter().map(|r| r.count_ones()).sum::<u32>())
            .sum();
        assert_eq!(ink(&c), usize::try_from(glyph_ink * 4).unwrap());
        // Two lines, clipped text, scale 0.
        let mut d = Canvas::new(8, 8, BLACK).unwrap();
        assert_eq!(d.text(-3, -3, "ab\ncdefgh", 1, WHITE), 35);
        assert_eq!(d.text(0, 0, "x", 0, WHITE), 0);
    }
}
