//! Procedural textures: each is a continuous signal [`Procedural::eval`] over texture
//! coordinates (s, t) and can be rasterised to an RGBA8 texture at any resolution
//! ([`Procedural::texture`], texel = the signal at the texel centre, rounded to bytes).
//!
//! The continuous form is the exact value a ground-truth renderer integrates; the
//! rasterised form is what the texture unit filters. Coordinates are the texture unit's:
//! s across columns, t down rows, one texture copy per unit square. Every signal is
//! defined on the whole plane, not only on [0, 1)².

use std::f64::consts::PI;

use serde::Deserialize;

use crate::checker::{CHECKER_PALETTE, CHECKER_SIZE, CHECKER_SQUARE, CHECKER_WHITE};
use crate::color::{unit_to_byte, Rgba};

/// A procedural texture with its parameters. In a scene file:
/// `procedural = { kind = "zone-plate", k = 1600 }`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Procedural {
    /// Squares, optionally rotated in the plane.
    Checker(Checker),
    /// The radial chirp `0.5 + 0.5 cos(k r²)`.
    ZonePlate(ZonePlate),
    /// Parallel stripes, optionally rotated.
    Stripes(Stripes),
    /// Thin concentric arcs (curved lines).
    Curves(Curves),
    /// One colour everywhere.
    Solid(Solid),
}

/// Checker: square `(i, j) = (⌊s'·squares⌋, ⌊t'·squares⌋)` of the pattern rotated by
/// `angle` degrees about (0.5, 0.5); `even` where `i + j` is even, otherwise
/// `palette[(⌊i/2⌋ + 3⌊j/2⌋) mod palette.len()]` (the peer checker's rule; a one-colour
/// palette gives a plain two-colour checker).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Checker {
    /// Squares per texture side (per unit of s or t).
    #[serde(default = "Checker::default_squares")]
    pub squares: f64,
    /// In-plane rotation, degrees, counter-clockwise in (s, t).
    #[serde(default)]
    pub angle: f64,
    /// Colour of the even squares.
    #[serde(default = "white")]
    pub even: Rgba,
    /// Colours of the odd squares.
    #[serde(default = "black_palette")]
    pub palette: Vec<Rgba>,
}

/// Zone plate: `mix(low, high, 0.5 + 0.5 cos(k r²))`, `r` the distance from `centre` in
/// texture units. Its local frequency at radius r is `k r / π` cycles per unit.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ZonePlate {
    /// Chirp rate in radians per squared texture unit.
    #[serde(default = "ZonePlate::default_k")]
    pub k: f64,
    /// Centre in (s, t).
    #[serde(default = "half")]
    pub centre: [f64; 2],
    /// Colour where the cosine is 1.
    #[serde(default = "white")]
    pub high: Rgba,
    /// Colour where the cosine is -1.
    #[serde(default = "black")]
    pub low: Rgba,
}

/// Stripes: `a` where `frac(x / period) < duty`, else `b`, with `x` the coordinate along
/// the direction `angle` degrees from the s axis, measured from (0.5, 0.5).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Stripes {
    /// Stripe period in texture units.
    #[serde(default = "Stripes::default_period")]
    pub period: f64,
    /// Direction across the stripes, degrees from the s axis.
    #[serde(default)]
    pub angle: f64,
    /// Fraction of each period painted `a` (0..1).
    #[serde(default = "half_scalar")]
    pub duty: f64,
    /// First colour.
    #[serde(default = "white")]
    pub a: Rgba,
    /// Second colour.
    #[serde(default = "black")]
    pub b: Rgba,
}

/// Curves: circles around `centre`, one every `spacing` in radius, each `width` wide,
/// in `line` colour on `background`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Curves {
    /// Distance between neighbouring circles, texture units.
    #[serde(default = "Curves::default_spacing")]
    pub spacing: f64,
    /// Line width, texture units.
    #[serde(default = "Curves::default_width")]
    pub width: f64,
    /// Centre of the circles in (s, t); outside the unit square by default, so the
    /// texture holds gently curved arcs.
    #[serde(default = "Curves::default_centre")]
    pub centre: [f64; 2],
    /// Line colour.
    #[serde(default = "black")]
    pub line: Rgba,
    /// Background colour.
    #[serde(default = "white")]
    pub background: Rgba,
}

/// One colour.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Solid {
    /// The colour.
    pub color: Rgba,
}

fn white() -> Rgba {
    Rgba([1.0; 4])
}
fn black() -> Rgba {
    Rgba([0.0, 0.0, 0.0, 1.0])
}
fn black_palette() -> Vec<Rgba> {
    vec![black()]
}
fn half() -> [f64; 2] {
    [0.5, 0.5]
}
fn half_scalar() -> f64 {
    0.5
}

impl Checker {
    fn default_squares() -> f64 {
        8.0
    }

    /// The peer benchmark's checker: 64 squares per side, white and an 8-colour palette.
    /// Rasterised at 1024² it is bit-identical to [`crate::checker_texture`].
    #[must_use]
    pub fn peer() -> Self {
        Self {
            squares: f64::from(CHECKER_SIZE / CHECKER_SQUARE),
            angle: 0.0,
            even: Rgba::from_rgba8(CHECKER_WHITE),
            palette: CHECKER_PALETTE
                .iter()
                .map(|&c| Rgba::from_rgba8(c))
                .collect(),
        }
    }
}

impl ZonePlate {
    /// 512π: at the edge midpoints of a 1024² texture (r = 0.5) one cycle spans 4 texels.
    fn default_k() -> f64 {
        512.0 * PI
    }
}

impl Stripes {
    fn default_period() -> f64 {
        1.0 / 32.0
    }
}

impl Curves {
    fn default_spacing() -> f64 {
        1.0 / 24.0
    }
    fn default_width() -> f64 {
        1.0 / 256.0
    }
    fn default_centre() -> [f64; 2] {
        [0.5, 1.75]
    }
}

fn mix(a: [f32; 4], b: [f32; 4], w: f64) -> [f32; 4] {
    let w = w as f32;
    [0, 1, 2, 3].map(|k| a[k] + (b[k] - a[k]) * w)
}

/// (s, t) rotated by `-angle` degrees about (0.5, 0.5): the pattern turns by `+angle`.
fn rotate(s: f64, t: f64, angle_deg: f64) -> (f64, f64) {
    if angle_deg == 0.0 {
        return (s, t);
    }
    let (sin, cos) = angle_deg.to_radians().sin_cos();
    let (x, y) = (s - 0.5, t - 0.5);
    (x * cos + y * sin + 0.5, -x * sin + y * cos + 0.5)
}

impl Procedural {
    /// The kind's name as written in scene files.
    #[must_use]
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Checker(_) => "checker",
            Self::ZonePlate(_) => "zone-plate",
            Self::Stripes(_) => "stripes",
            Self::Curves(_) => "curves",
            Self::Solid(_) => "solid",
        }
    }

    /// Checks the parameters; the error names the bad one.
    ///
    /// # Errors
    /// A message such as `stripes: period = 0 must be a finite number > 0`.
    pub fn validate(&self) -> Result<(), String> {
        let kind = self.kind();
        let positive = |name: &str, v: f64| {
            if v > 0.0 && v.is_finite() {
                Ok(())
            } else {
                Err(format!("{kind}: {name} = {v} must be a finite number > 0"))
            }
        };
        let finite = |name: &str, v: &[f64]| {
            if v.iter().all(|x| x.is_finite()) {
                Ok(())
            } else {
                Err(format!("{kind}: {name} = {v:?} must be finite"))
            }
        };
        match self {
            Self::Checker(c) => {
                positive("squares", c.squares)?;
                finite("angle", &[c.angle])?;
                if c.palette.is_empty() {
                    return Err("checker: palette needs at least one colour".to_string());
                }
            }
            Self::ZonePlate(z) => {
                positive("k", z.k)?;
                finite("centre", &z.centre)?;
            }
            Self::Stripes(s) => {
                positive("period", s.period)?;
                finite("angle", &[s.angle])?;
                if !(0.0..=1.0).contains(&s.duty) {
                    return Err(format!(
                        "stripes: duty = {} must be between 0 and 1",
                        s.duty
                    ));
                }
            }
            Self::Curves(c) => {
                positive("spacing", c.spacing)?;
                positive("width", c.width)?;
                finite("centre", &c.centre)?;
            }
            Self::Solid(_) => {}
        }
        Ok(())
    }

    /// The exact signal at texture coordinates (s, t): RGBA in [0, 1].
    #[must_use]
    pub fn eval(&self, s: f64, t: f64) -> [f32; 4] {
        match self {
            Self::Checker(c) => {
                let (s, t) = rotate(s, t, c.angle);
                // Saturating casts (NaN -> 0); every step below stays in range even for
                // i, j near i64::MIN or i64::MAX.
                let i = (s * c.squares).floor() as i64;
                let j = (t * c.squares).floor() as i64;
                if (i.rem_euclid(2) + j.rem_euclid(2)) % 2 == 0 {
                    c.even.0
                } else {
                    let n = c.palette.len() as i64;
                    let a = i.div_euclid(2).rem_euclid(n);
                    let b = j.div_euclid(2).rem_euclid(n);
                    c.palette[((a + 3 * b) % n) as usize].0
                }
            }
            Self::ZonePlate(z) => {
                let (x, y) = (s - z.centre[0], t - z.centre[1]);
                let w = 0.5 + 0.5 * (z.k * (x * x + y * y)).cos();
                mix(z.low.0, z.high.0, w)
            }
            Self::Stripes(p) => {
                let (sin, cos) = p.angle.to_radians().sin_cos();
                let x = (s - 0.5) * cos + (t - 0.5) * sin;
                let phase = (x / p.period).rem_euclid(1.0);
                if phase < p.duty {
                    p.a.0
                } else {
                    p.b.0
                }
            }
            Self::Curves(c) => {
                let r = (s - c.centre[0]).hypot(t - c.centre[1]);
                let d = r / c.spacing;
                let off = (d - d.round()).abs() * c.spacing;
                if off <= c.width * 0.5 {
                    c.line.0
                } else {
                    c.background.0
                }
            }
            Self::Solid(c) => c.color.0,
        }
    }

    /// The signal sampled at every texel centre `((x + 0.5)/W, (y + 0.5)/H)` and rounded
    /// to RGBA8.
    ///
    /// # Errors
    /// [`texunit::TextureError`] for a zero or oversized resolution.
    pub fn texture(
        &self,
        width: u32,
        height: u32,
    ) -> Result<texunit::Texture, texunit::TextureError> {
        let (w, h) = (f64::from(width), f64::from(height));
        texunit::Texture::from_fn(width, height, |x, y| {
            let s = (f64::from(x) + 0.5) / w;
            let t = (f64::from(y) + 0.5) / h;
            self.eval(s, t).map(unit_to_byte)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn peer_checker_is_bit_identical_to_the_peer_texture() {
        let p = Procedural::Checker(Checker::peer());
        assert!(p.validate().is_ok());
        let t = p.texture(1024, 1024).unwrap();
        assert!(t == crate::checker_texture());
        // The continuous signal agrees with the texel rule off texel centres too.
        assert_eq!(
            p.eval(16.999 / 1024.0, 0.001),
            Rgba::from_rgba8(crate::checker::checker_texel(16, 0)).0
        );
        assert_eq!(
            p.eval(15.999 / 1024.0, 0.001),
            Rgba::from_rgba8(crate::checker::checker_texel(15, 0)).0
        );
    }

    #[test]
    fn zone_plate_is_the_chirp() {
        let z = ZonePlate {
            k: 1000.0,
            centre: [0.5, 0.5],
            high: white(),
            low: black(),
        };
        let p = Procedural::ZonePlate(z);
        assert_eq!(p.eval(0.5, 0.5), [1.0; 4]);
        // cos(k r²) = -1 at r² = π / k.
        let r = (PI / 1000.0).sqrt();
        let v = p.eval(0.5 + r, 0.5);
        assert!(v[0].abs() < 1e-6 && v[3] == 1.0, "{v:?}");
        // Radially symmetric.
        let a = p.eval(0.5 + 0.1, 0.5);
        let b = p.eval(0.5, 0.5 - 0.1);
        assert!((a[0] - b[0]).abs() < 1e-6);
        // The texture is the signal at texel centres.
        let t = p.texture(64, 64).unwrap();
        let want = p.eval(10.5 / 64.0, 20.5 / 64.0).map(unit_to_byte);
        assert_eq!(t.texel(10, 20), want);
    }

    #[test]
    fn stripes_and_rotation() {
        let s = Procedural::Stripes(Stripes {
            period: 0.1,
            angle: 0.0,
            duty: 0.5,
            a: white(),
            b: black(),
        });
        assert_eq!(s.eval(0.52, 0.3), [1.0; 4]);
        assert_eq!(s.eval(0.57, 0.9), black().0);
        // Constant along t when angle = 0.
        assert_eq!(s.eval(0.57, 0.1), s.eval(0.57, 0.77));
        let r = Procedural::Stripes(Stripes {
            period: 0.1,
            angle: 90.0,
            duty: 0.5,
            a: white(),
            b: black(),
        });
        // At 90° the stripes run along s instead.
        assert_eq!(r.eval(0.1, 0.52), r.eval(0.9, 0.52));
        assert_eq!(r.eval(0.1, 0.52), [1.0; 4]);
        // A checker rotated by 90° is the same checker mirrored: colours still alternate.
        let c = Procedural::Checker(Checker {
            squares: 4.0,
            angle: 30.0,
            even: white(),
            palette: vec![black()],
        });
        assert_ne!(
            c.eval(0.5 + 0.01, 0.5 + 0.01),
            c.eval(0.5 - 0.01, 0.5 + 0.01)
        );
    }

    #[test]
    fn curves_draw_thin_rings() {
        let c = Curves {
            spacing: 0.1,
            width: 0.01,
            centre: [0.0, 0.0],
            line: black(),
            background: white(),
        };
        let p = Procedural::Curves(c);
        assert_eq!(p.eval(0.3, 0.0), black().0);
        assert_eq!(p.eval(0.0, 0.204), black().0);
        assert_eq!(p.eval(0.35, 0.0), white().0);
        // Most of the plane is background: a 1/10 duty cycle.
        let t = p.texture(200, 200).unwrap();
        let dark = t.as_bytes().chunks_exact(4).filter(|p| p[0] == 0).count();
        let frac = dark as f64 / 40000.0;
        assert!((0.05..0.15).contains(&frac), "{frac}");
    }

    #[test]
    fn parameters_are_validated() {
        let bad: &[(&str, &str)] = &[
            ("kind = \"stripes\"\nperiod = 0", "period"),
            ("kind = \"stripes\"\nduty = 2", "duty"),
            ("kind = \"zone-plate\"\nk = -1", "k"),
            ("kind = \"checker\"\npalette = []", "palette"),
            ("kind = \"curves\"\nwidth = nan", "width"),
        ];
        for (text, word) in bad {
            let p: Procedural = toml::from_str(text).unwrap();
            let e = p.validate().unwrap_err();
            assert!(e.contains(word), "{text}: {e}");
        }
        let e = toml::from_str::<Procedural>("kind = \"stripes\"\nperiode = 1")
            .unwrap_err()
            .message()
            .to_string();
        assert!(e.contains("periode") && e.contains("period"), "{e}");
        let e = toml::from_str::<Procedural>("kind = \"plasma\"")
            .unwrap_err()
            .message()
            .to_string();
        assert!(e.contains("plasma") && e.contains("zone-plate"), "{e}");
        // Extreme but valid parameters never panic.
        let huge = Procedural::Checker(Checker {
            squares: 1e300,
            angle: 0.0,
            even: white(),
            palette: vec![black(), white(), black()],
        });
        assert!(huge.validate().is_ok());
        for (s, t) in [(1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (f64::NAN, 0.5)] {
            let _ = huge.eval(s, t);
        }
        let p: Procedural = toml::from_str("kind = \"solid\"\ncolor = [0, 1, 0]").unwrap();
        assert_eq!(p.eval(-3.0, 7.0), [0.0, 1.0, 0.0, 1.0]);
    }
}
