//! 1-D reconstruction kernels: box, tent, Gaussian, Mitchell–Netravali and
//! Lanczos.
//!
//! This is the one implementation of these kernels in the workspace. The
//! rasterizer's resolve stage (supersample → pixel) and the texture unit's mip
//! downsampling both evaluate them through [`Kernel1d::eval`] and normalise
//! per output sample with [`Kernel1d::normalized_weights`].
//!
//! # Units
//!
//! Every distance `x` is measured in units of the **output** sample spacing:
//! `x = 1` is one output pixel (resolve) or one texel of the coarser level
//! (downsampling). A caller that reduces by a factor `f` evaluates the kernel
//! at `(source_position − output_centre) / f`, in output units.
//!
//! # 2-D use
//!
//! All kernels are used as a tensor product `k(x)·k(y)`, which makes every
//! 2-D filter built from them separable: filter rows, then columns.
//!
//! # Normalisation
//!
//! Box, tent, Gaussian (before truncation) and Mitchell–Netravali integrate to
//! 1 over the real line. Lanczos does not exactly; it is *interpolating*
//! (`k(0) = 1`, `k(n) = 0` at the other integers). Callers must therefore
//! normalise the weights of the taps they actually use, which
//! [`Kernel1d::normalized_weights`] does.

use core::f64::consts::PI;
use core::fmt;

/// Largest accepted support radius of a box, tent or Gaussian kernel, in
/// output samples. A resolve at K = 8 with this radius gathers
/// `2·16·8 = 256` samples per axis per output pixel, which is the most we
/// want to spend; wider filters are rejected by [`Kernel1d::validate`].
pub const MAX_RADIUS: f32 = 16.0;

/// Smallest accepted Gaussian σ, in output samples. The nearest sample of a
/// resolve is at most 1/2 output pixel away and usually 1/16 or more; below
/// σ = 1/64 its weight `exp(−x²/2σ²)` underflows, leaving nothing to
/// normalise.
pub const MIN_SIGMA: f32 = 1.0 / 64.0;

/// Largest accepted Lanczos parameter `a` (support radius `a`).
pub const MAX_LANCZOS_A: u32 = 8;

/// Largest accepted `|B|` and `|C|` of a Mitchell–Netravali kernel. The
/// useful range is `[0, 1]`; the bound only keeps the cubic's coefficients
/// (at most `48·|C| + 12·|B|`) far from f32 overflow.
pub const MAX_MITCHELL_PARAM: f32 = 16.0;

/// Smallest raw weight sum that [`Kernel1d::normalized_weights`] accepts.
/// Below it, dividing by the sum would amplify rounding into the result.
pub const MIN_WEIGHT_SUM: f64 = 1e-6;

/// Errors from [`Kernel1d::validate`] and [`Kernel1d::normalized_weights`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum KernelError {
    /// A radius is not finite, not positive, or above [`MAX_RADIUS`].
    #[error("filter radius {0} must be finite, > 0 and <= {MAX_RADIUS}")]
    Radius(f32),
    /// The Gaussian's standard deviation is not finite or below [`MIN_SIGMA`].
    #[error("Gaussian sigma {0} must be finite and >= {MIN_SIGMA}")]
    Sigma(f32),
    /// A Mitchell–Netravali parameter is not finite or out of range.
    #[error(
        "Mitchell-Netravali {name} = {value} must be finite with |{name}| <= {MAX_MITCHELL_PARAM}"
    )]
    Mitchell {
        /// `"B"` or `"C"`.
        name: &'static str,
        /// The rejected value.
        value: f32,
    },
    /// The Lanczos parameter is outside `1..=MAX_LANCZOS_A`.
    #[error("Lanczos a = {0} must be in 1..={MAX_LANCZOS_A}")]
    LanczosA(u32),
    /// Offsets and output slices have different lengths.
    #[error("{offsets} tap offsets but {out} output weights")]
    LengthMismatch {
        /// Number of offsets.
        offsets: usize,
        /// Length of the output slice.
        out: usize,
    },
    /// The taps' raw weights sum to (almost) zero, a negative or a non-finite
    /// value, so they cannot be normalised.
    #[error("tap weights sum to {0}, which cannot be normalised")]
    DegenerateWeights(f64),
}

/// A symmetric 1-D reconstruction kernel (closed set; pick one per draw).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kernel1d {
    /// `1/(2r)` on `[−r, r)`, else 0. Half-open, so with `r = 1/2` every
    /// point belongs to exactly one unit cell.
    Box {
        /// Half-width `r`.
        radius: f32,
    },
    /// `(1 − |x|/r)/r` for `|x| < r`, else 0 (a triangle of area 1).
    Tent {
        /// Half-width `r`.
        radius: f32,
    },
    /// `exp(−x²/(2σ²)) / (σ√(2π))` for `|x| < r`, else 0 (truncated).
    Gaussian {
        /// Standard deviation σ.
        sigma: f32,
        /// Truncation radius `r` (3σ keeps 99.73 % of the mass).
        radius: f32,
    },
    /// The Mitchell–Netravali (1988) cubic with parameters B and C, radius 2.
    Mitchell {
        /// B (blur); 1/3 in the paper's recommendation.
        b: f32,
        /// C (ringing); 1/3 in the paper's recommendation.
        c: f32,
    },
    /// `sinc(x)·sinc(x/a)` for `|x| < a`, else 0, with
    /// `sinc(x) = sin(πx)/(πx)`.
    Lanczos {
        /// Lobes per side; also the radius.
        a: u32,
    },
}

impl Kernel1d {
    /// Catmull–Rom: the Mitchell–Netravali cubic with B = 0, C = 1/2.
    #[must_use]
    pub const fn catmull_rom() -> Self {
        Self::Mitchell { b: 0.0, c: 0.5 }
    }

    /// Mitchell–Netravali with the paper's recommended B = C = 1/3.
    #[must_use]
    pub const fn mitchell_default() -> Self {
        Self::Mitchell {
            b: 1.0 / 3.0,
            c: 1.0 / 3.0,
        }
    }

    /// Support radius: `eval(x) = 0` for every `|x| ≥ radius()`.
    #[must_use]
    pub fn radius(&self) -> f32 {
        match *self {
            Self::Box { radius } | Self::Tent { radius } | Self::Gaussian { radius, .. } => radius,
            Self::Mitchell { .. } => 2.0,
            // `a` is at most MAX_LANCZOS_A after validation; exact in f32.
            #[allow(clippy::cast_precision_loss)]
            Self::Lanczos { a } => a as f32,
        }
    }

    /// A short lowercase name (`box`, `tent`, `gaussian`, `mitchell`,
    /// `lanczos`).
    #[must_use]
    pub fn name(&self) -> &'static str {
        match self {
            Self::Box { .. } => "box",
            Self::Tent { .. } => "tent",
            Self::Gaussian { .. } => "gaussian",
            Self::Mitchell { .. } => "mitchell",
            Self::Lanczos { .. } => "lanczos",
        }
    }

    /// Whether the kernel takes negative values somewhere (so a filtered
    /// result can leave the range of its inputs and must be clamped).
    #[must_use]
    pub fn has_negative_lobes(&self) -> bool {
        match *self {
            Self::Box { .. } | Self::Tent { .. } | Self::Gaussian { .. } => false,
            Self::Lanczos { a } => a > 1,
            // Sampled instead of solved: 64 points per unit interval are
            // plenty for a cubic with at most two turning points per branch.
            Self::Mitchell { .. } => (0..=128).any(|i| self.eval(i as f32 / 64.0) < 0.0),
        }
    }

    /// Checks the parameters; every other method assumes they passed.
    ///
    /// # Errors
    ///
    /// A [`KernelError`] naming the first bad parameter.
    pub fn validate(&self) -> Result<(), KernelError> {
        let radius_ok = |r: f32| r.is_finite() && r > 0.0 && r <= MAX_RADIUS;
        match *self {
            Self::Box { radius } | Self::Tent { radius } => {
                if !radius_ok(radius) {
                    return Err(KernelError::Radius(radius));
                }
            }
            Self::Gaussian { sigma, radius } => {
                if !(sigma.is_finite() && sigma >= MIN_SIGMA) {
                    return Err(KernelError::Sigma(sigma));
                }
                if !radius_ok(radius) {
                    return Err(KernelError::Radius(radius));
                }
            }
            Self::Mitchell { b, c } => {
                for (name, value) in [("B", b), ("C", c)] {
                    if !(value.is_finite() && value.abs() <= MAX_MITCHELL_PARAM) {
                        return Err(KernelError::Mitchell { name, value });
                    }
                }
            }
            Self::Lanczos { a } => {
                if !(1..=MAX_LANCZOS_A).contains(&a) {
                    return Err(KernelError::LanczosA(a));
                }
            }
        }
        Ok(())
    }

    /// The kernel's value at `x` (in output samples). NaN gives 0.
    #[must_use]
    pub fn eval(&self, x: f32) -> f32 {
        // f32 results computed through f64 so that the closed forms hold to
        // f32 rounding for every kernel.
        #[allow(clippy::cast_possible_truncation)]
        let v = self.eval_f64(f64::from(x)) as f32;
        v
    }

    /// [`Self::eval`] in f64.
    #[must_use]
    pub fn eval_f64(&self, x: f64) -> f64 {
        let ax = x.abs();
        if ax.is_nan() {
            return 0.0;
        }
        match *self {
            Self::Box { radius } => {
                let r = f64::from(radius);
                if x >= -r && x < r {
                    0.5 / r
                } else {
                    0.0
                }
            }
            Self::Tent { radius } => {
                let r = f64::from(radius);
                if ax < r {
                    (1.0 - ax / r) / r
                } else {
                    0.0
                }
            }
            Self::Gaussian { sigma, radius } => {
                let (s, r) = (f64::from(sigma), f64::from(radius));
                if ax < r {
                    (-(x * x) / (2.0 * s * s)).exp() / (s * (2.0 * PI).sqrt())
                } else {
                    0.0
                }
            }
            Self::Mitchell { b, c } => mitchell(f64::from(b), f64::from(c), ax),
            Self::Lanczos { a } => {
                let a = f64::from(a);
                if ax < a {
                    sinc(x) * sinc(x / a)
                } else {
                    0.0
                }
            }
        }
    }

    /// Writes the weights of taps at `offsets` (distances from the output
    /// sample, in output units) into `out`, normalised to sum to 1.
    ///
    /// The raw sum is accumulated in f64, so the normalised weights sum to 1
    /// within f32 rounding. Weights may be negative (Mitchell with C > 0,
    /// Lanczos); the caller clamps the filtered *result*, never the weights.
    ///
    /// # Errors
    ///
    /// [`KernelError::LengthMismatch`] if the slices differ in length, and
    /// [`KernelError::DegenerateWeights`] (with `out` zeroed) if the raw sum
    /// is not above [`MIN_WEIGHT_SUM`] (e.g. no tap inside the support).
    pub fn normalized_weights(&self, offsets: &[f32], out: &mut [f32]) -> Result<(), KernelError> {
        if offsets.len() != out.len() {
            return Err(KernelError::LengthMismatch {
                offsets: offsets.len(),
                out: out.len(),
            });
        }
        let mut sum = 0.0f64;
        for &x in offsets {
            sum += self.eval_f64(f64::from(x));
        }
        // `is_finite` also rejects NaN.
        if !sum.is_finite() || sum <= MIN_WEIGHT_SUM {
            out.fill(0.0);
            return Err(KernelError::DegenerateWeights(sum));
        }
        for (w, &x) in out.iter_mut().zip(offsets) {
            #[allow(clippy::cast_possible_truncation)]
            let v = (self.eval_f64(f64::from(x)) / sum) as f32;
            *w = v;
        }
        Ok(())
    }
}

impl fmt::Display for Kernel1d {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::Box { radius } => write!(f, "box(r={radius})"),
            Self::Tent { radius } => write!(f, "tent(r={radius})"),
            Self::Gaussian { sigma, radius } => write!(f, "gaussian(sigma={sigma}, r={radius})"),
            Self::Mitchell { b, c } => write!(f, "mitchell(B={b}, C={c})"),
            Self::Lanczos { a } => write!(f, "lanczos(a={a})"),
        }
    }
}

/// The Mitchell–Netravali cubic at `x = |distance| ≥ 0`, exactly as the 1988
/// paper writes it:
///
/// ```text
/// k(x) = 1/6 · (12 − 9B − 6C)x³ + (−18 + 12B + 6C)x² + (6 − 2B)                 x < 1
///        1/6 · (−B − 6C)x³ + (6B + 30C)x² + (−12B − 48C)x + (8B + 24C)           1 ≤ x < 2
///        0                                                                       otherwise
/// ```
#[must_use]
fn mitchell(b: f64, c: f64, x: f64) -> f64 {
    let x2 = x * x;
    let x3 = x2 * x;
    let v = if x < 1.0 {
        (12.0 - 9.0 * b - 6.0 * c) * x3 + (-18.0 + 12.0 * b + 6.0 * c) * x2 + (6.0 - 2.0 * b)
    } else if x < 2.0 {
        (-b - 6.0 * c) * x3
            + (6.0 * b + 30.0 * c) * x2
            + (-12.0 * b - 48.0 * c) * x
            + (8.0 * b + 24.0 * c)
    } else {
        0.0
    };
    v / 6.0
}

/// Normalised sinc, `sin(πx)/(πx)`, with the removable singularity at 0
/// filled by its Taylor series `1 − (πx)²/6` (error `< (πx)⁴/120 < 1e-17`
/// for `|x| < 1e-4`).
#[must_use]
fn sinc(x: f64) -> f64 {
    let px = PI * x;
    if x.abs() < 1e-4 {
        1.0 - px * px / 6.0
    } else {
        px.sin() / px
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const PARAMS: [(f32, f32); 6] = [
        (1.0 / 3.0, 1.0 / 3.0),
        (0.0, 0.5),
        (1.0, 0.0),
        (0.0, 0.0),
        (0.5, 0.25),
        (0.2, 0.7),
    ];

    /// Midpoint-rule integral of `k` over `[lo, hi]` with `n` cells. The
    /// midpoint rule never evaluates at a cell edge, so kernel breakpoints
    /// and truncation jumps placed on edges cost nothing; for smooth pieces
    /// the error is `≤ (hi − lo)·h²·max|k''|/24`.
    fn integral_over(k: &Kernel1d, lo: f64, hi: f64, n: usize) -> f64 {
        let h = (hi - lo) / n as f64;
        (0..n)
            .map(|i| k.eval_f64(lo + (i as f64 + 0.5) * h))
            .sum::<f64>()
            * h
    }

    /// Integral over `[−R, R]`, `R = ⌈radius⌉ + 1`, with 4096 cells per unit,
    /// so integer and half-integer breakpoints fall on cell edges.
    fn integral(k: &Kernel1d) -> f64 {
        let r = f64::from(k.radius()).ceil() + 1.0;
        integral_over(k, -r, r, 8192 * r as usize)
    }

    #[test]
    fn mitchell_matches_closed_forms_at_known_points() {
        // Hand-expanded values of the 1988 cubic:
        //   k(0) = (6 − 2B)/6,  k(1/2) = (3 − B/8 + 3C/4)/6,  k(1) = B/6,
        //   k(3/2) = (B/8 − 3C/4)/6,  k(2) = 0.
        for (b, c) in PARAMS {
            let k = Kernel1d::Mitchell { b, c };
            let (b, c) = (f64::from(b), f64::from(c));
            let cases = [
                (0.0, (6.0 - 2.0 * b) / 6.0),
                (0.5, (3.0 - b / 8.0 + 0.75 * c) / 6.0),
                (1.0, b / 6.0),
                (1.5, (b / 8.0 - 0.75 * c) / 6.0),
                (2.0, 0.0),
                (2.5, 0.0),
            ];
            for (x, want) in cases {
                assert!((k.eval_f64(x) - want).abs() < 1e-12, "B={b} C={c} x={x}");
                assert!((k.eval_f64(-x) - want).abs() < 1e-12, "B={b} C={c} x=-{x}");
            }
        }
    }

    #[test]
    fn catmull_rom_is_b0_c_half_and_interpolates() {
        let k = Kernel1d::catmull_rom();
        assert_eq!(k, Kernel1d::Mitchell { b: 0.0, c: 0.5 });
        // Catmull–Rom's well-known values: 1 at 0, 9/16 at 1/2, 0 at 1,
        // −1/16 at 3/2.
        assert_eq!(k.eval(0.0), 1.0);
        assert_eq!(k.eval(0.5), 0.5625);
        assert_eq!(k.eval(1.0), 0.0);
        assert_eq!(k.eval(1.5), -0.0625);
        assert!(k.has_negative_lobes());
        assert!(!Kernel1d::Mitchell { b: 1.0, c: 0.0 }.has_negative_lobes());
    }

    #[test]
    fn mitchell_is_a_partition_of_unity_and_integrates_to_one() {
        for (b, c) in PARAMS {
            let k = Kernel1d::Mitchell { b, c };
            for i in 0..100 {
                let x = f64::from(i) / 100.0;
                let s: f64 = (-3..=3).map(|n| k.eval_f64(x + f64::from(n))).sum();
                assert!((s - 1.0).abs() < 1e-12, "B={b} C={c} x={x}: {s}");
            }
            assert!((integral(&k) - 1.0).abs() < 1e-9, "B={b} C={c}");
        }
    }

    #[test]
    fn box_tent_integrate_to_one() {
        for r in [0.5f32, 1.0, 1.5, 2.0, 3.25] {
            for k in [Kernel1d::Box { radius: r }, Kernel1d::Tent { radius: r }] {
                // Both are piecewise linear with breakpoints on cell edges,
                // where the midpoint rule is exact up to rounding.
                assert!((integral(&k) - 1.0).abs() < 1e-9, "{k}");
            }
        }
        assert_eq!(Kernel1d::Tent { radius: 2.0 }.eval(1.0), 0.25);
        // Half-open box: −r in, +r out.
        let b = Kernel1d::Box { radius: 0.5 };
        assert_eq!(b.eval(-0.5), 1.0);
        assert_eq!(b.eval(0.5), 0.0);
    }

    #[test]
    fn gaussian_integral_is_erf_of_truncation() {
        // ∫_{−r}^{r} N(0, σ²) = erf(r/(σ√2)); erf(3/√2) = 0.997300203936740,
        // erf(2/√2) = 0.954499736103642.
        for (sigma, m, want) in [
            (0.5f32, 3.0f32, 0.997_300_203_936_740),
            (0.3, 2.0, 0.954_499_736_103_642),
        ] {
            let k = Kernel1d::Gaussian {
                sigma,
                radius: m * sigma,
            };
            // Integrate over exactly the truncated support, whose f32 radius
            // m·σ differs from the real m·σ by < 1 ulp (< 1e-7): with the
            // density < 1 there, the integral moves by < 2e-7.
            let r = f64::from(k.radius());
            assert!(
                (integral_over(&k, -r, r, 100_000) - want).abs() < 1e-6,
                "{k}"
            );
        }
        let k = Kernel1d::Gaussian {
            sigma: 0.5,
            radius: 1.5,
        };
        let peak = 1.0 / (0.5 * (2.0 * PI).sqrt());
        assert!((k.eval_f64(0.0) - peak).abs() < 1e-12);
        assert!((k.eval_f64(0.5) - peak * (-0.5f64).exp()).abs() < 1e-12);
    }

    #[test]
    fn lanczos_interpolates_and_normalises() {
        for a in 1..=4u32 {
            let k = Kernel1d::Lanczos { a };
            assert_eq!(k.eval(0.0), 1.0);
            for n in 1..=a + 1 {
                #[allow(clippy::cast_precision_loss)]
                let x = n as f32;
                assert!(k.eval(x).abs() < 1e-7, "a={a} x={x}");
                assert!(k.eval(-x).abs() < 1e-7, "a={a} x=-{x}");
            }
            // k(1/2) = sinc(1/2)·sinc(1/(2a)) = (2/π)·sin(π/(2a))/(π/(2a)).
            let af = f64::from(a);
            let want = (2.0 / PI) * (PI / (2.0 * af)).sin() / (PI / (2.0 * af));
            assert!((k.eval_f64(0.5) - want).abs() < 1e-12);
            // Normalised weights for 2a integer-spaced taps sum to 1 at any
            // phase; the raw sum stays near 1 (partition of unity only
            // holds approximately for a windowed sinc; a = 1 is the worst,
            // 2·(2/π)² ≈ 0.81 at phase 1/2).
            for phase in [0.0f32, 0.1, 0.25, 0.5, 0.75, 0.9] {
                let offsets: Vec<f32> = (-(a as i32) + 1..=a as i32)
                    .map(|n| n as f32 - phase)
                    .collect();
                let mut w = vec![0.0; offsets.len()];
                k.normalized_weights(&offsets, &mut w).unwrap();
                let s: f64 = w.iter().map(|&v| f64::from(v)).sum();
                assert!((s - 1.0).abs() < 1e-6, "a={a} phase={phase}: {s}");
                let raw: f64 = offsets.iter().map(|&x| k.eval_f64(f64::from(x))).sum();
                let bound = if a == 1 { 0.2 } else { 0.03 };
                assert!((raw - 1.0).abs() < bound, "a={a} phase={phase}: raw {raw}");
            }
        }
    }

    #[test]
    fn every_kernel_is_symmetric_and_zero_outside_its_radius() {
        let kernels = [
            Kernel1d::Box { radius: 0.75 },
            Kernel1d::Tent { radius: 1.5 },
            Kernel1d::Gaussian {
                sigma: 0.4,
                radius: 1.2,
            },
            Kernel1d::mitchell_default(),
            Kernel1d::catmull_rom(),
            Kernel1d::Lanczos { a: 3 },
        ];
        for k in kernels {
            k.validate().unwrap();
            let r = k.radius();
            for i in 1..400 {
                let x = i as f32 / 100.0;
                if x == r {
                    continue; // the half-open box's one asymmetric point
                }
                assert_eq!(k.eval(x), k.eval(-x), "{k} at {x}");
                if x >= r {
                    assert_eq!(k.eval(x), 0.0, "{k} at {x}");
                }
            }
            assert_eq!(k.eval(f32::NAN), 0.0);
            assert_eq!(k.eval(f32::INFINITY), 0.0);
        }
    }

    #[test]
    fn validate_rejects_bad_parameters() {
        let bad = [
            Kernel1d::Box { radius: 0.0 },
            Kernel1d::Box { radius: -1.0 },
            Kernel1d::Tent { radius: f32::NAN },
            Kernel1d::Tent {
                radius: MAX_RADIUS * 2.0,
            },
            Kernel1d::Gaussian {
                sigma: 0.0,
                radius: 1.0,
            },
            Kernel1d::Gaussian {
                sigma: MIN_SIGMA / 2.0,
                radius: 1.0,
            },
            Kernel1d::Gaussian {
                sigma: 1.0,
                radius: f32::INFINITY,
            },
            Kernel1d::Mitchell {
                b: f32::NAN,
                c: 0.0,
            },
            Kernel1d::Mitchell { b: 0.0, c: 1e9 },
            Kernel1d::Lanczos { a: 0 },
            Kernel1d::Lanczos {
                a: MAX_LANCZOS_A + 1,
            },
        ];
        for k in bad {
            assert!(k.validate().is_err(), "{k:?}");
        }
    }

    #[test]
    fn normalized_weights_errors() {
        let k = Kernel1d::Box { radius: 0.5 };
        let mut w = [1.0f32; 2];
        assert_eq!(
            k.normalized_weights(&[0.0], &mut w),
            Err(KernelError::LengthMismatch { offsets: 1, out: 2 })
        );
        assert!(matches!(
            k.normalized_weights(&[3.0, -3.0], &mut w),
            Err(KernelError::DegenerateWeights(_))
        ));
        assert_eq!(w, [0.0, 0.0]);
        k.normalized_weights(&[0.25, -0.25], &mut w).unwrap();
        assert_eq!(w, [0.5, 0.5]);
    }
}
