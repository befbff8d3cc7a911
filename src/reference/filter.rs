//! Pixel filters of the reference: the box over the pixel square, or a Gaussian
//! of σ = 0.5 px truncated at 1.5 px on each axis (separable; support = the
//! 3x3 pixels around the centre), normalised by the weight it actually gets.
//!
//! Weights are integrated exactly over each sub-pixel stratum (the Gaussian's
//! integral is a difference of error functions), so strata of any size weigh
//! what the filter puts on them.

/// The pixel reconstruction filter.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum PixelFilter {
    /// Uniform over the pixel square.
    #[default]
    Box,
    /// Gaussian, σ = 0.5 px, truncated at |dx|, |dy| ≤ 1.5 px.
    Gaussian,
}

/// Standard deviation of [`PixelFilter::Gaussian`], pixels.
pub const SIGMA: f64 = 0.5;
/// Truncation radius of [`PixelFilter::Gaussian`] on each axis, pixels.
pub const TRUNCATE: f64 = 1.5;

impl PixelFilter {
    /// Name as on the command line.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Box => "box",
            Self::Gaussian => "gaussian",
        }
    }

    /// How many pixels the support reaches past the centre pixel on each side.
    #[must_use]
    pub fn reach(self) -> i64 {
        match self {
            Self::Box => 0,
            Self::Gaussian => 1,
        }
    }

    /// The 1-D weight density at offset `t` (pixels from the pixel centre):
    /// [`PixelFilter::weight1d`] is its integral.
    #[must_use]
    pub fn density1d(self, t: f64) -> f64 {
        match self {
            Self::Box => {
                if t.abs() <= 0.5 {
                    1.0
                } else {
                    0.0
                }
            }
            Self::Gaussian => {
                if t.abs() > TRUNCATE {
                    0.0
                } else {
                    (-t * t / (2.0 * SIGMA * SIGMA)).exp()
                        / (SIGMA * (2.0 * std::f64::consts::PI).sqrt())
                }
            }
        }
    }

    /// The 1-D weight of the interval `[a, b]` (pixels, relative to the pixel
    /// centre, `a ≤ b`).
    #[must_use]
    pub fn weight1d(self, a: f64, b: f64) -> f64 {
        match self {
            Self::Box => (b.min(0.5) - a.max(-0.5)).max(0.0),
            Self::Gaussian => {
                let (a, b) = (a.max(-TRUNCATE), b.min(TRUNCATE));
                if a >= b {
                    return 0.0;
                }
                let s = SIGMA * std::f64::consts::SQRT_2;
                0.5 * (erf(b / s) - erf(a / s))
            }
        }
    }
}

/// The error function: its Maclaurin series below 2.5, the continued fraction of
/// `erfc` above; accurate to about 1e-15, so filter weights are exact in `f64`.
#[must_use]
pub fn erf(x: f64) -> f64 {
    if x.is_nan() {
        return x;
    }
    let a = x.abs();
    let r = if a < 2.5 {
        // Maclaurin series: erf x = 2/√π Σ (-1)^n x^(2n+1) / (n! (2n+1)).
        let x2 = a * a;
        let mut term = a;
        let mut sum = a;
        let mut n = 0.0;
        while term.abs() > 1e-17 * sum.abs() {
            n += 1.0;
            term *= -x2 / n;
            sum += term / (2.0 * n + 1.0);
            if n > 200.0 {
                break;
            }
        }
        sum * std::f64::consts::FRAC_2_SQRT_PI
    } else if a < 27.0 {
        // Continued fraction for erfc (Lentz), converges fast for a ≥ 2.5.
        let tiny = 1e-300;
        let mut f = a;
        let mut c = a;
        let mut d = 0.0;
        for k in 1..300 {
            let an = f64::from(k) * 0.5;
            d = a + an * d;
            d = if d.abs() < tiny { tiny } else { d };
            c = a + an / c;
            c = if c.abs() < tiny { tiny } else { c };
            d = 1.0 / d;
            let delta = c * d;
            f *= delta;
            if (delta - 1.0).abs() < 1e-16 {
                break;
            }
        }
        1.0 - (-a * a).exp() / (f * std::f64::consts::PI.sqrt())
    } else {
        1.0
    };
    r.copysign(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn erf_known_values() {
        // Tabulated values (Abramowitz & Stegun, table 7.1, and erf(3)).
        for (x, v) in [
            (0.0, 0.0),
            (0.5, 0.520_499_877_813_046_5),
            (1.0, 0.842_700_792_949_714_9),
            (2.0, 0.995_322_265_018_952_7),
            (2.5, 0.999_593_047_982_555),
            (3.0, 0.999_977_909_503_001_4),
        ] {
            assert!((erf(x) - v).abs() < 1e-14, "erf({x}) = {}", erf(x));
            assert!((erf(-x) + v).abs() < 1e-14);
        }
    }

    #[test]
    fn weights_partition_the_support() {
        for f in [PixelFilter::Box, PixelFilter::Gaussian] {
            let r = f.reach() as f64 + 0.5;
            let whole = f.weight1d(-r, r);
            let parts: f64 = (0..30)
                .map(|i| {
                    let a = -r + 2.0 * r * f64::from(i) / 30.0;
                    f.weight1d(a, a + 2.0 * r / 30.0)
                })
                .sum();
            assert!((whole - parts).abs() < 1e-14);
        }
        assert_eq!(PixelFilter::Box.weight1d(-0.5, 0.5), 1.0);
        assert_eq!(PixelFilter::Box.weight1d(0.5, 1.5), 0.0);
        // Gaussian: the centre pixel holds erf(1/√2) = 68.27 % of the 1-D mass.
        let g = PixelFilter::Gaussian;
        assert!((g.weight1d(-0.5, 0.5) - 0.682_689_492_137_085_9).abs() < 1e-14);
        assert!((g.weight1d(-1.5, 1.5) - 0.997_300_203_936_74).abs() < 1e-13);
    }
}
