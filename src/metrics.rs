//! Image-quality metrics between a reference and a test image: RMSE, PSNR,
//! mean and 99th-percentile absolute error, SSIM and FLIP, over the whole frame
//! or a rectangular region.
//!
//! Images are RGB in 8-bit level units (`0.0..=255.0`, floats so a float
//! reference keeps its sub-level precision); alpha is ignored. Errors are taken
//! over every R, G and B value of the region's pixels.
//!
//! * **RMSE** `= sqrt(mean((a − b)²))`; **PSNR** `= 20 log10(255 / RMSE)` dB,
//!   infinite for identical images.
//! * **SSIM** (Wang, Bovik, Sheikh, Simoncelli 2004): per channel, local means,
//!   variances and covariance under a Gaussian window (σ = 1.5 px, truncated
//!   at 5 px: 11 x 11, renormalised where it leaves the image),
//!   `SSIM = (2 μa μb + C1)(2 σab + C2) / ((μa² + μb² + C1)(σa² + σb² + C2))`
//!   with `C1 = (0.01·255)²`, `C2 = (0.03·255)²`; the mean over the region's
//!   pixels and the three channels.
//! * **FLIP** (NVIDIA's perceptual difference, through the `nv-flip` crate, at
//!   its default 67 pixels per degree): both images rounded to RGB8 and read
//!   as sRGB, the mean of the per-pixel FLIP error over the region.

use serde::{Serialize, Serializer};

/// An RGB image in 8-bit level units.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    /// Width.
    pub width: u32,
    /// Height.
    pub height: u32,
    /// Row-major, row 0 at the top.
    pub rgb: Vec<[f32; 3]>,
}

impl Image {
    /// From RGBA8 bytes.
    #[must_use]
    pub fn from_rgba8(width: u32, height: u32, bytes: &[u8]) -> Self {
        Self {
            width,
            height,
            rgb: bytes
                .chunks_exact(4)
                .map(|p| [p[0], p[1], p[2]].map(f32::from))
                .collect(),
        }
    }

    /// From linear RGBA floats in `[0, 1]` (scaled to levels, not rounded).
    #[must_use]
    pub fn from_unit_floats(width: u32, height: u32, px: &[[f32; 4]]) -> Self {
        Self {
            width,
            height,
            rgb: px
                .iter()
                .map(|p| [p[0], p[1], p[2]].map(|v| v * 255.0))
                .collect(),
        }
    }

    /// Rounded to RGB8 (clamped).
    #[must_use]
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    pub fn to_rgb8(&self) -> Vec<u8> {
        self.rgb
            .iter()
            .flat_map(|p| {
                p.map(|v| {
                    if v.is_nan() {
                        0
                    } else {
                        v.round().clamp(0.0, 255.0) as u8
                    }
                })
            })
            .collect()
    }
}

/// A pixel rectangle `[x0, x1) x [y0, y1)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Region {
    /// First column.
    pub x0: u32,
    /// First row.
    pub y0: u32,
    /// One past the last column.
    pub x1: u32,
    /// One past the last row.
    pub y1: u32,
}

impl Region {
    /// The whole `width x height` frame.
    #[must_use]
    pub fn full(width: u32, height: u32) -> Self {
        Self {
            x0: 0,
            y0: 0,
            x1: width,
            y1: height,
        }
    }

    fn pixels(&self) -> u64 {
        u64::from(self.x1 - self.x0) * u64::from(self.y1 - self.y0)
    }

    fn contains(&self, x: u32, y: u32) -> bool {
        (self.x0..self.x1).contains(&x) && (self.y0..self.y1).contains(&y)
    }
}

impl std::str::FromStr for Region {
    type Err = String;

    /// `x0,y0,x1,y1` (x1, y1 exclusive).
    fn from_str(s: &str) -> Result<Self, String> {
        let v: Vec<u32> = s
            .split(',')
            .map(|p| p.trim().parse::<u32>())
            .collect::<Result<_, _>>()
            .map_err(|e| format!("region {s:?}: {e} (expected x0,y0,x1,y1)"))?;
        match v[..] {
            [x0, y0, x1, y1] if x0 < x1 && y0 < y1 => Ok(Self { x0, y0, x1, y1 }),
            [_, _, _, _] => Err(format!("region {s:?} is empty (needs x0 < x1 and y0 < y1)")),
            _ => Err(format!("region {s:?}: expected four numbers x0,y0,x1,y1")),
        }
    }
}

/// Why metrics could not be computed.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum MetricsError {
    /// The images differ in size.
    #[error("sizes differ: {0}x{1} vs {2}x{3}")]
    Size(u32, u32, u32, u32),
    /// The region leaves the image.
    #[error("region {0:?} is not inside the {1}x{2} image")]
    Region(Region, u32, u32),
    /// An image buffer does not match its size.
    #[error("an image has {0} pixels, expected {1}")]
    Buffer(usize, u64),
}

fn finite_or_inf<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
    if v.is_finite() {
        s.serialize_f64(*v)
    } else {
        s.serialize_str("inf")
    }
}

/// The metrics of a test image against a reference.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Metrics {
    /// Region measured.
    pub region: Region,
    /// Root-mean-square error, levels.
    pub rmse: f64,
    /// Peak signal-to-noise ratio, dB (`"inf"` in JSON for identical images).
    #[serde(serialize_with = "finite_or_inf")]
    pub psnr: f64,
    /// Mean absolute error, levels.
    pub mean_abs: f64,
    /// 99th percentile of the absolute error, levels.
    pub p99_abs: f64,
    /// Largest absolute error, levels.
    pub max_abs: f64,
    /// Mean SSIM (1 = identical).
    pub ssim: f64,
    /// Mean FLIP error (0 = identical).
    pub flip: f64,
}

/// PSNR in dB for an RMSE in levels (peak 255).
#[must_use]
pub fn psnr(rmse: f64) -> f64 {
    if rmse <= 0.0 {
        f64::INFINITY
    } else {
        20.0 * (255.0 / rmse).log10()
    }
}

fn check(a: &Image, b: &Image, region: Region) -> Result<(), MetricsError> {
    if (a.width, a.height) != (b.width, b.height) {
        return Err(MetricsError::Size(a.width, a.height, b.width, b.height));
    }
    for im in [a, b] {
        let n = u64::from(im.width) * u64::from(im.height);
        if im.rgb.len() as u64 != n {
            return Err(MetricsError::Buffer(im.rgb.len(), n));
        }
    }
    if region.x1 > a.width
        || region.y1 > a.height
        || region.x0 >= region.x1
        || region.y0 >= region.y1
    {
        return Err(MetricsError::Region(region, a.width, a.height));
    }
    Ok(())
}

/// Per-pixel mean absolute error over R, G, B in levels; NaN outside `region`
/// (for [`crate::heatmap::heatmap`]).
///
/// # Errors
/// Mismatched sizes or a region outside the image.
pub fn error_map(a: &Image, b: &Image, region: Region) -> Result<Vec<f32>, MetricsError> {
    check(a, b, region)?;
    let w = a.width as usize;
    Ok(a.rgb
        .iter()
        .zip(&b.rgb)
        .enumerate()
        .map(|(i, (p, q))| {
            let (x, y) = ((i % w) as u32, (i / w) as u32);
            if region.contains(x, y) {
                (0..3).map(|c| (p[c] - q[c]).abs()).sum::<f32>() / 3.0
            } else {
                f32::NAN
            }
        })
        .collect())
}

/// All metrics of `test` against `reference` over `region`.
///
/// # Errors
/// Mismatched sizes or a region outside the image.
pub fn metrics(reference: &Image, test: &Image, region: Region) -> Result<Metrics, MetricsError> {
    check(reference, test, region)?;
    let w = reference.width as usize;
    let mut abs = Vec::with_capacity(region.pixels() as usize * 3);
    let mut sq = 0.0f64;
    for y in region.y0..region.y1 {
        let row = y as usize * w;
        for x in region.x0 as usize..region.x1 as usize {
            let (p, q) = (reference.rgb[row + x], test.rgb[row + x]);
            for c in 0..3 {
                let d = f64::from(p[c]) - f64::from(q[c]);
                sq += d * d;
                abs.push(d.abs());
            }
        }
    }
    let n = abs.len().max(1) as f64;
    let rmse = (sq / n).sqrt();
    let mean_abs = abs.iter().sum::<f64>() / n;
    let max_abs = abs.iter().copied().fold(0.0, f64::max);
    let k = ((0.99 * abs.len() as f64).ceil() as usize).clamp(1, abs.len().max(1)) - 1;
    let p99_abs = if abs.is_empty() {
        0.0
    } else {
        *abs.select_nth_unstable_by(k, f64::total_cmp).1
    };
    Ok(Metrics {
        region,
        rmse,
        psnr: psnr(rmse),
        mean_abs,
        p99_abs,
        max_abs,
        ssim: ssim(reference, test, region),
        flip: flip(reference, test, region),
    })
}

/// SSIM window: Gaussian σ = 1.5 px, radius 5.
const SSIM_RADIUS: usize = 5;
const SSIM_SIGMA: f64 = 1.5;

/// Mean SSIM over `region` (sizes already checked).
fn ssim(a: &Image, b: &Image, region: Region) -> f64 {
    let (w, h) = (a.width as usize, a.height as usize);
    let r = SSIM_RADIUS;
    let g: Vec<f64> = (0..=2 * r)
        .map(|i| {
            let d = i as f64 - r as f64;
            (-d * d / (2.0 * SSIM_SIGMA * SSIM_SIGMA)).exp()
        })
        .collect();
    // Rows the windows of the region's pixels read.
    let ry0 = (region.y0 as usize).saturating_sub(r);
    let ry1 = (region.y1 as usize + r).min(h);
    let rows = ry1 - ry0;
    let (c1, c2) = ((0.01f64 * 255.0).powi(2), (0.03f64 * 255.0).powi(2));
    let mut total = 0.0;
    let mut count = 0u64;
    // Horizontal pass into 5 maps (a, b, a², b², ab) + window weight, then
    // vertical pass at the region's pixels.
    let mut hmap = vec![[0.0f64; 6]; rows * w];
    for ch in 0..3 {
        for y in 0..rows {
            for x in 0..w {
                let mut acc = [0.0f64; 6];
                for (k, gk) in g.iter().enumerate() {
                    let xx = x as isize + k as isize - r as isize;
                    if xx < 0 || xx >= w as isize {
                        continue;
                    }
                    let i = (ry0 + y) * w + xx as usize;
                    let (p, q) = (f64::from(a.rgb[i][ch]), f64::from(b.rgb[i][ch]));
                    acc[0] += gk * p;
                    acc[1] += gk * q;
                    acc[2] += gk * p * p;
                    acc[3] += gk * q * q;
                    acc[4] += gk * p * q;
                    acc[5] += gk;
                }
                hmap[y * w + x] = acc;
            }
        }
        for y in region.y0 as usize..region.y1 as usize {
            for x in region.x0 as usize..region.x1 as usize {
                let mut acc = [0.0f64; 6];
                for (k, gk) in g.iter().enumerate() {
                    let yy = y as isize + k as isize - r as isize;
                    if yy < ry0 as isize || yy >= ry1 as isize {
                        continue;
                    }
                    let m = &hmap[(yy as usize - ry0) * w + x];
                    for (s, v) in acc.iter_mut().zip(m) {
                        *s += gk * v;
                    }
                }
                let wsum = acc[5];
                let (ma, mb) = (acc[0] / wsum, acc[1] / wsum);
                let va = (acc[2] / wsum - ma * ma).max(0.0);
                let vb = (acc[3] / wsum - mb * mb).max(0.0);
                let cov = acc[4] / wsum - ma * mb;
                let s = ((2.0 * ma * mb + c1) * (2.0 * cov + c2))
                    / ((ma * ma + mb * mb + c1) * (va + vb + c2));
                total += s;
                count += 1;
            }
        }
    }
    if count == 0 {
        1.0
    } else {
        total / count as f64
    }
}

/// Mean FLIP error over `region` (sizes already checked).
fn flip(a: &Image, b: &Image, region: Region) -> f64 {
    if a.rgb == b.rgb {
        return 0.0;
    }
    let ia = nv_flip::FlipImageRgb8::with_data(a.width, a.height, &a.to_rgb8());
    let ib = nv_flip::FlipImageRgb8::with_data(b.width, b.height, &b.to_rgb8());
    let map = nv_flip::flip(ia, ib, nv_flip::DEFAULT_PIXELS_PER_DEGREE).to_vec();
    let w = a.width as usize;
    let mut sum = 0.0f64;
    for y in region.y0 as usize..region.y1 as usize {
        for x in region.x0 as usize..region.x1 as usize {
            sum += f64::from(map[y * w + x]);
        }
    }
    sum / region.pixels().max(1) as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    fn noise(w: u32, h: u32, seed: u32) -> Image {
        let mut s = seed.wrapping_mul(2_654_435_761).max(1);
        let mut next = || {
            s ^= s << 13;
            s ^= s >> 17;
            s ^= s << 5;
            (s % 200) as f32 + 20.0
        };
        Image {
            width: w,
            height: h,
            rgb: (0..w * h).map(|_| [next(), next(), next()]).collect(),
        }
    }

    #[test]
    fn identical_images_have_zero_error() {
        let a = noise(40, 30, 1);
        let m = metrics(&a, &a, Region::full(40, 30)).unwrap();
        assert_eq!(
            (m.rmse, m.mean_abs, m.p99_abs, m.max_abs),
            (0.0, 0.0, 0.0, 0.0)
        );
        assert!(m.psnr.is_infinite());
        assert!((m.ssim - 1.0).abs() < 1e-12, "{}", m.ssim);
        assert_eq!(m.flip, 0.0);
        assert!(serde_json::to_string(&m)
            .unwrap()
            .contains("\"psnr\":\"inf\""));
    }

    #[test]
    fn constant_offset_gives_the_closed_form() {
        let a = noise(40, 30, 2);
        let mut b = a.clone();
        for p in &mut b.rgb {
            *p = p.map(|v| v + 5.0);
        }
        let m = metrics(&a, &b, Region::full(40, 30)).unwrap();
        assert!((m.rmse - 5.0).abs() < 1e-9);
        assert!((m.psnr - 20.0 * (255.0f64 / 5.0).log10()).abs() < 1e-9);
        assert!((m.mean_abs - 5.0).abs() < 1e-9 && (m.p99_abs - 5.0).abs() < 1e-9);
        assert!(m.ssim < 1.0 && m.ssim > 0.9, "{}", m.ssim);
        assert!(m.flip > 0.0);
        // Offset only inside a region: the region sees it, the rest does not.
        let mut c = a.clone();
        for y in 10..20 {
            for x in 5..15 {
                c.rgb[y * 40 + x] = c.rgb[y * 40 + x].map(|v| v + 3.0);
            }
        }
        let inside = metrics(&a, &c, "5,10,15,20".parse().unwrap()).unwrap();
        assert!((inside.rmse - 3.0).abs() < 1e-9);
        let outside = metrics(&a, &c, "20,0,40,30".parse().unwrap()).unwrap();
        assert_eq!(outside.rmse, 0.0);
        // Whole frame: 100 of 1200 pixels off by 3: RMSE = 3·sqrt(1/12).
        let all = metrics(&a, &c, Region::full(40, 30)).unwrap();
        assert!((all.rmse - 3.0 * (100.0f64 / 1200.0).sqrt()).abs() < 1e-9);
    }

    #[test]
    fn ssim_of_a_flat_image_against_its_negative_is_low() {
        let a = Image {
            width: 16,
            height: 16,
            rgb: vec![[250.0; 3]; 256],
        };
        let b = Image {
            rgb: vec![[5.0; 3]; 256],
            ..a.clone()
        };
        let m = metrics(&a, &b, Region::full(16, 16)).unwrap();
        // Flat: SSIM = (2 μa μb + C1) / (μa² + μb² + C1).
        let c1 = (0.01f64 * 255.0).powi(2);
        let expect = (2.0 * 250.0 * 5.0 + c1) / (250.0f64 * 250.0 + 25.0 + c1);
        assert!((m.ssim - expect).abs() < 1e-9, "{} vs {expect}", m.ssim);
    }

    #[test]
    fn bad_input_is_an_error() {
        let a = noise(4, 4, 3);
        let b = noise(5, 4, 3);
        assert!(metrics(&a, &b, Region::full(4, 4)).is_err());
        assert!(metrics(&a, &a, Region::full(5, 4)).is_err());
        assert!("1,2,3".parse::<Region>().is_err());
        assert!("3,0,1,4".parse::<Region>().is_err());
        assert!("a,b,c,d".parse::<Region>().is_err());
    }
}
