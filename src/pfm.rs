//! Portable float maps (PFM): 32-bit float RGB images, so reference values
//! below one 8-bit level survive. Header `PF\n<w> <h>\n-1.0\n` (negative scale
//! = little-endian), then rows bottom to top, RGB `f32` per pixel.
//! Alpha is not stored (the reference scenes are opaque).

use std::path::Path;

use crate::output::{write_atomic, OutputError};

/// Encodes linear RGBA pixels (row 0 at the top) as PFM bytes.
#[must_use]
pub fn encode(width: u32, height: u32, pixels: &[[f32; 4]]) -> Vec<u8> {
    let mut out = format!("PF\n{width} {height}\n-1.0\n").into_bytes();
    let w = width as usize;
    for row in (0..height as usize).rev() {
        for p in pixels.iter().skip(row * w).take(w) {
            for c in &p[..3] {
                out.extend_from_slice(&c.to_le_bytes());
            }
        }
    }
    out
}

/// Writes a PFM file atomically.
///
/// # Errors
/// [`OutputError`] when the file cannot be written.
pub fn write(path: &Path, width: u32, height: u32, pixels: &[[f32; 4]]) -> Result<(), OutputError> {
    write_atomic(path, &encode(width, height, pixels))
}

/// Why a PFM could not be read.
#[derive(Debug, thiserror::Error)]
pub enum PfmError {
    /// Not a colour PFM, or a malformed header.
    #[error("not a PF (colour float map) file: {0}")]
    Header(String),
    /// Fewer bytes than the header promises.
    #[error("truncated: {got} bytes of pixel data, expected {expected}")]
    Truncated {
        /// Present.
        got: usize,
        /// Needed.
        expected: usize,
    },
}

/// Decodes PFM bytes to `(width, height, RGBA pixels with alpha 1, row 0 at the top)`.
///
/// # Errors
/// [`PfmError`] for a malformed file.
pub fn decode(bytes: &[u8]) -> Result<(u32, u32, Vec<[f32; 4]>), PfmError> {
    // Three whitespace-terminated tokens after the magic.
    let mut pos = 0;
    let mut token = || -> Result<String, PfmError> {
        while pos < bytes.len() && bytes[pos].is_ascii_whitespace() {
            pos += 1;
        }
        let start = pos;
        while pos < bytes.len() && !bytes[pos].is_ascii_whitespace() {
            pos += 1;
        }
        if start == pos || pos >= bytes.len() {
            return Err(PfmError::Header("unexpected end of header".into()));
        }
        Ok(String::from_utf8_lossy(&bytes[start..pos]).into_owned())
    };
    let magic = token()?;
    if magic != "PF" {
        return Err(PfmError::Header(format!("magic {magic:?}")));
    }
    let parse = |s: String| {
        s.parse::<u32>()
            .map_err(|_| PfmError::Header(format!("size {s:?}")))
    };
    let w = parse(token()?)?;
    let h = parse(token()?)?;
    let scale: f32 = {
        let s = token()?;
        s.parse()
            .map_err(|_| PfmError::Header(format!("scale {s:?}")))?
    };
    if w == 0 || h == 0 || w > 1 << 15 || h > 1 << 15 || scale == 0.0 || !scale.is_finite() {
        return Err(PfmError::Header(format!("{w}x{h}, scale {scale}")));
    }
    let data = &bytes[pos + 1..];
    let expected = w as usize * h as usize * 12;
    if data.len() < expected {
        return Err(PfmError::Truncated {
            got: data.len(),
            expected,
        });
    }
    let little = scale < 0.0;
    let f = |b: &[u8]| {
        let a = [b[0], b[1], b[2], b[3]];
        if little {
            f32::from_le_bytes(a)
        } else {
            f32::from_be_bytes(a)
        }
    };
    let (wu, hu) = (w as usize, h as usize);
    let mut px = vec![[0.0, 0.0, 0.0, 1.0]; wu * hu];
    for (k, chunk) in data[..expected].chunks_exact(12).enumerate() {
        let (row, col) = (k / wu, k % wu);
        px[(hu - 1 - row) * wu + col] = [f(&chunk[0..4]), f(&chunk[4..8]), f(&chunk[8..12]), 1.0];
    }
    Ok((w, h, px))
}

/// Reads a PFM file.
///
/// # Errors
/// I/O or format errors, as text.
pub fn read(path: &Path) -> Result<(u32, u32, Vec<[f32; 4]>), String> {
    let bytes = std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    decode(&bytes).map_err(|e| format!("{}: {e}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_keeps_rows_upright() {
        let px = vec![
            [0.1, 0.2, 0.3, 1.0],
            [0.4, 0.5, 0.6, 1.0],
            [0.7, 0.8, 0.9, 1.0],
            [1.5, -1.0, 0.0, 1.0],
        ];
        let b = encode(2, 2, &px);
        let (w, h, back) = decode(&b).unwrap();
        assert_eq!((w, h), (2, 2));
        assert_eq!(back, px);
        assert!(decode(&b[..b.len() - 1]).is_err());
        assert!(decode(b"P6\n1 1\n255\n").is_err());
        assert!(decode(b"PF\n0 1\n-1.0\n").is_err());
        assert!(decode(b"").is_err());
    }
}
