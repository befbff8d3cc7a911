//! Colour values in scene files: `[r, g, b]` / `[r, g, b, a]` with components in
//! [0, 1], or a hex string `"#rrggbb"` / `"#rrggbbaa"`.

use serde::Deserialize;

/// An RGBA colour, components in [0, 1] (alpha 1 when not given).
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(try_from = "ColorRepr")]
pub struct Rgba(pub [f32; 4]);

#[derive(Deserialize)]
#[serde(
    untagged,
    expecting = "a colour: [r, g, b] or [r, g, b, a] with components in 0..1, or \"#rrggbb\" / \"#rrggbbaa\""
)]
enum ColorRepr {
    Hex(String),
    List(Vec<f64>),
}

impl TryFrom<ColorRepr> for Rgba {
    type Error = String;

    fn try_from(r: ColorRepr) -> Result<Self, String> {
        match r {
            ColorRepr::Hex(s) => Rgba::parse_hex(&s),
            ColorRepr::List(v) => Rgba::from_list(&v),
        }
    }
}

impl Rgba {
    /// From bytes (`byte / 255`).
    #[must_use]
    pub fn from_rgba8(c: [u8; 4]) -> Self {
        Self(c.map(|b| f32::from(b) / 255.0))
    }

    /// `"#rrggbb"` or `"#rrggbbaa"`.
    ///
    /// # Errors
    /// A message saying what the string should look like.
    pub fn parse_hex(s: &str) -> Result<Self, String> {
        let bad = || format!("{s:?} is not a colour (expected \"#rrggbb\" or \"#rrggbbaa\")");
        let hex = s.strip_prefix('#').ok_or_else(bad)?;
        if !(hex.len() == 6 || hex.len() == 8) || !hex.bytes().all(|b| b.is_ascii_hexdigit()) {
            return Err(bad());
        }
        let byte = |k: usize| u8::from_str_radix(&hex[2 * k..2 * k + 2], 16).map_err(|_| bad());
        let a = if hex.len() == 8 { byte(3)? } else { 255 };
        Ok(Self::from_rgba8([byte(0)?, byte(1)?, byte(2)?, a]))
    }

    /// Three or four components in [0, 1].
    ///
    /// # Errors
    /// A message naming the wrong count or value.
    pub fn from_list(v: &[f64]) -> Result<Self, String> {
        if !(v.len() == 3 || v.len() == 4) {
            return Err(format!(
                "a colour has 3 or 4 components (r, g, b[, a]), found {}",
                v.len()
            ));
        }
        if let Some(x) = v.iter().find(|x| !(0.0..=1.0).contains(*x)) {
            return Err(format!(
                "colour component {x} is outside 0..1 (components are fractions, not bytes)"
            ));
        }
        let a = v.get(3).copied().unwrap_or(1.0);
        Ok(Self([v[0] as f32, v[1] as f32, v[2] as f32, a as f32]))
    }

    /// Rounded to bytes (`round(x · 255)`).
    #[must_use]
    pub fn to_rgba8(self) -> [u8; 4] {
        self.0.map(unit_to_byte)
    }
}

/// `round(x · 255)` for `x` in [0, 1] (clamped; NaN gives 0).
#[must_use]
pub fn unit_to_byte(x: f32) -> u8 {
    if x.is_nan() {
        return 0;
    }
    (x.clamp(0.0, 1.0) * 255.0).round() as u8
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Deserialize)]
    struct T {
        c: Rgba,
    }

    fn parse(v: &str) -> Result<Rgba, String> {
        toml::from_str::<T>(&format!("c = {v}"))
            .map(|t| t.c)
            .map_err(|e| e.message().to_string())
    }

    #[test]
    fn forms() {
        assert_eq!(parse("[1, 0, 0.5]").unwrap().0, [1.0, 0.0, 0.5, 1.0]);
        assert_eq!(parse("[0, 0, 0, 0]").unwrap().0, [0.0; 4]);
        assert_eq!(
            parse("\"#4080c0\"").unwrap().to_rgba8(),
            [0x40, 0x80, 0xc0, 255]
        );
        assert_eq!(parse("\"#01020304\"").unwrap().to_rgba8(), [1, 2, 3, 4]);
        for b in 0..=255u8 {
            assert_eq!(Rgba::from_rgba8([b; 4]).to_rgba8(), [b; 4]);
        }
    }

    #[test]
    fn errors_say_what_is_expected() {
        assert!(parse("[1, 0]").unwrap_err().contains("3 or 4"));
        assert!(parse("[255, 0, 0]").unwrap_err().contains("outside 0..1"));
        assert!(parse("\"red\"").unwrap_err().contains("#rrggbb"));
        assert!(parse("\"#12345\"").unwrap_err().contains("#rrggbb"));
        assert!(parse("7").unwrap_err().contains("a colour"));
        assert!(parse("[nan, 0, 0]").is_err());
    }
}
