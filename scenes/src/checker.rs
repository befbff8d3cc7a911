//! The peer's procedural checker texture (`make_texture` in
//! `shared/peers/llvmpipe_bench.py`, constants copied from the top of that file).

/// Texture edge length in texels (peer `TEX_SIZE`).
pub const CHECKER_SIZE: u32 = 1024;
/// Checker square edge in texels (peer `TEX_SQUARE`).
pub const CHECKER_SQUARE: u32 = 16;
/// Colour of the "even" squares (peer `WHITE`).
pub const CHECKER_WHITE: [u8; 4] = [255, 255, 255, 255];
/// Colours of the "odd" squares (peer `PALETTE`): red, green, blue, yellow, purple, cyan,
/// orange, black.
pub const CHECKER_PALETTE: [[u8; 4]; 8] = [
    [230, 25, 75, 255],
    [60, 180, 75, 255],
    [0, 130, 200, 255],
    [255, 225, 25, 255],
    [145, 30, 180, 255],
    [70, 240, 240, 255],
    [245, 130, 48, 255],
    [0, 0, 0, 255],
];
/// SHA-256 of the texture's 4 MiB of RGBA8 bytes, row 0 first (peer README).
pub const CHECKER_SHA256: &str = "20253f50dcda5afbe3ccf0b8f0c7960673b6027bd3ab1cb43be7cf2dfec28d76";

/// Texel `(x, y)` (x = column, y = row, row 0 = t near 0) of the checker:
/// with `i = x / 16`, `j = y / 16`, white if `i + j` is even, otherwise
/// `palette[((i >> 1) + 3 (j >> 1)) mod 8]`. Defined for any `x, y` (the pattern
/// itself is not periodic with 1024; the texture is its 1024x1024 top-left corner).
pub fn checker_texel(x: u32, y: u32) -> [u8; 4] {
    let i = x / CHECKER_SQUARE;
    let j = y / CHECKER_SQUARE;
    if (i + j) & 1 == 0 {
        CHECKER_WHITE
    } else {
        CHECKER_PALETTE[(((i >> 1) + 3 * (j >> 1)) % 8) as usize]
    }
}

/// The peer's 1024x1024 RGBA8 checker texture (64x64 squares of 16x16 texels).
pub fn checker_texture() -> texunit::Texture {
    texunit::Texture::from_fn(CHECKER_SIZE, CHECKER_SIZE, checker_texel)
        .expect("a 1024x1024 texture is always valid")
}

#[cfg(test)]
mod tests {
    use super::*;
    use sha2::{Digest, Sha256};

    fn hex(bytes: &[u8]) -> String {
        bytes.iter().map(|b| format!("{b:02x}")).collect()
    }

    #[test]
    fn sha256_matches_the_peer_texture() {
        let t = checker_texture();
        assert_eq!((t.width(), t.height()), (1024, 1024));
        assert_eq!(t.as_bytes().len(), 1024 * 1024 * 4);
        assert_eq!(hex(&Sha256::digest(t.as_bytes())), CHECKER_SHA256);
    }

    #[test]
    fn spot_texels() {
        let t = checker_texture();
        let red = [230, 25, 75, 255];
        let white = [255, 255, 255, 255];
        // Square (0,0) is white.
        assert_eq!(t.texel(0, 0), white);
        assert_eq!(t.texel(15, 15), white);
        // Square (1,0): palette[(0 + 0) % 8] = red.
        assert_eq!(t.texel(16, 0), red);
        assert_eq!(t.texel(31, 15), red);
        // Square (0,1): palette[0] red as well; square (1,1) white.
        assert_eq!(t.texel(0, 16), red);
        assert_eq!(t.texel(16, 16), white);
        // Square (1,2): i+j = 3 odd, palette[(0 + 3*1) % 8] = yellow.
        assert_eq!(t.texel(16, 32), [255, 225, 25, 255]);
        // Square (3,0): palette[(1 + 0) % 8] = green.
        assert_eq!(t.texel(48, 0), [60, 180, 75, 255]);
        // Square (2,3): palette[(1 + 3) % 8] = purple.
        assert_eq!(t.texel(32, 48), [145, 30, 180, 255]);
        // Square (63,62): i+j odd, palette[(31 + 93) % 8 = 4] = purple.
        assert_eq!(t.texel(1023, 1000), [145, 30, 180, 255]);
        // Square (63,63): even -> white.
        assert_eq!(t.texel(1023, 1023), white);
        // Black appears: square (13,0): palette[6] orange; (15,0): palette[7] black.
        assert_eq!(t.texel(13 * 16, 0), [245, 130, 48, 255]);
        assert_eq!(t.texel(15 * 16 + 5, 3), [0, 0, 0, 255]);
    }

    #[test]
    fn texture_agrees_with_rule_everywhere_and_is_opaque() {
        let t = checker_texture();
        let bytes = t.as_bytes();
        for y in 0..1024u32 {
            for x in 0..1024u32 {
                let k = ((y * 1024 + x) * 4) as usize;
                assert_eq!(&bytes[k..k + 4], &checker_texel(x, y), "texel ({x},{y})");
            }
        }
        assert!(bytes.chunks_exact(4).all(|p| p[3] == 255));
        // Every palette colour is used.
        for c in CHECKER_PALETTE {
            assert!(bytes.chunks_exact(4).any(|p| p == c), "{c:?} unused");
        }
    }
}
