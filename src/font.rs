//! A 5x7 bitmap font for printable ASCII, drawn for texrast (no system fonts).
//!
//! Each glyph is a 5-pixel-wide, 9-row cell: rows 0..7 hold capitals, digits
//! and ascenders (cap height 7), the baseline is under row 6, and rows 7..9
//! hold descenders (`g j p q y , ; _`). Text advances [`ADVANCE`] pixels per
//! character (one blank column between glyphs) and [`LINE_HEIGHT`] per line,
//! both times the integer scale. Characters outside `' '..='~'` draw as
//! [`REPLACEMENT`], a hollow box.

/// Glyph width in pixels.
pub const GLYPH_WIDTH: u32 = 5;
/// Glyph cell height in pixels (cap height plus descender).
pub const GLYPH_HEIGHT: u32 = 9;
/// Height of capitals and digits (rows above the baseline).
pub const CAP_HEIGHT: u32 = 7;
/// Horizontal advance per character.
pub const ADVANCE: u32 = GLYPH_WIDTH + 1;
/// Vertical advance per line.
pub const LINE_HEIGHT: u32 = GLYPH_HEIGHT + 1;

/// One glyph: a row mask per cell row, bit 4 = leftmost column.
pub type Glyph = [u8; GLYPH_HEIGHT as usize];

/// The glyph drawn for characters the font lacks: a hollow box.
pub const REPLACEMENT: Glyph = parse(b"##### #...# #...# #...# #...# #...# #####");

/// Glyph art for `' '..='~'` in order: rows separated by spaces, `#` = ink,
/// `.` = blank; missing trailing rows are blank.
#[rustfmt::skip]
const ART: [&[u8]; 95] = [
    b"",                                                         // ' '
    b"..#.. ..#.. ..#.. ..#.. ..#.. ..... ..#..",                // !
    b".#.#. .#.#.",                                              // "
    b".#.#. .#.#. ##### .#.#. ##### .#.#. .#.#.",                // #
    b"..#.. .#### #.#.. .###. ..#.# ####. ..#..",                // $
    b"##..# ##..# ...#. ..#.. .#... #..## #..##",                // %
    b".##.. #..#. #.#.. .#... #.#.# #..#. .##.#",                // &
    b"..#.. ..#..",                                              // '
    b"...#. ..#.. .#... .#... .#... ..#.. ...#.",                // (
    b".#... ..#.. ...#. ...#. ...#. ..#.. .#...",                // )
    b"..... ..#.. #.#.# .###. #.#.# ..#.. .....",                // *
    b"..... ..#.. ..#.. ##### ..#.. ..#.. .....",                // +
    b"..... ..... ..... ..... ..... ..##. ..##. ...#. ..#..",    // ,
    b"..... ..... ..... ##### ..... ..... .....",                // -
    b"..... ..... ..... ..... ..... .##.. .##..",                // .
    b"....# ....# ...#. ..#.. .#... #.... #....",                // /
    b".###. #...# #..## #.#.# ##..# #...# .###.",                // 0
    b"..#.. .##.. ..#.. ..#.. ..#.. ..#.. .###.",                // 1
    b".###. #...# ....# ...#. ..#.. .#... #####",                // 2
    b"##### ...#. ..#.. ...#. ....# #...# .###.",                // 3
    b"...#. ..##. .#.#. #..#. ##### ...#. ...#.",                // 4
    b"##### #.... ####. ....# ....# #...# .###.",                // 5
    b"..##. .#... #.... ####. #...# #...# .###.",                // 6
    b"##### ....# ...#. ..#.. .#... .#... .#...",                // 7
    b".###. #...# #...# .###. #...# #...# .###.",                // 8
    b".###. #...# #...# .#### ....# ...#. .##..",                // 9
    b"..... .##.. .##.. ..... .##.. .##.. .....",                // :
    b"..... .##.. .##.. ..... .##.. .##.. ..#.. .#...",          // ;
    b"...#. ..#.. .#... #.... .#... ..#.. ...#.",                // <
    b"..... ..... ##### ..... ##### ..... .....",                // =
    b".#... ..#.. ...#. ....# ...#. ..#.. .#...",                // >
    b".###. #...# ....# ...#. ..#.. ..... ..#..",                // ?
    b".###. #...# #.### #.#.# #.### #.... .####",                // @
    b".###. #...# #...# ##### #...# #...# #...#",                // A
    b"####. #...# #...# ####. #...# #...# ####.",                // B
    b".###. #...# #.... #.... #.... #...# .###.",                // C
    b"###.. #..#. #...# #...# #...# #..#. ###..",                // D
    b"##### #.... #.... ####. #.... #.... #####",                // E
    b"##### #.... #.... ####. #.... #.... #....",                // F
    b".###. #...# #.... #.### #...# #...# .####",                // G
    b"#...# #...# #...# ##### #...# #...# #...#",                // H
    b".###. ..#.. ..#.. ..#.. ..#.. ..#.. .###.",                // I
    b"..### ...#. ...#. ...#. ...#. #..#. .##..",                // J
    b"#...# #..#. #.#.. ##... #.#.. #..#. #...#",                // K
    b"#.... #.... #.... #.... #.... #.... #####",                // L
    b"#...# ##.## #.#.# #.#.# #...# #...# #...#",                // M
    b"#...# #...# ##..# #.#.# #..## #...# #...#",                // N
    b".###. #...# #...# #...# #...# #...# .###.",                // O
    b"####. #...# #...# ####. #.... #.... #....",                // P
    b".###. #...# #...# #...# #.#.# #..#. .##.#",                // Q
    b"####. #...# #...# ####. #.#.. #..#. #...#",                // R
    b".#### #.... #.... .###. ....# ....# ####.",                // S
    b"##### ..#.. ..#.. ..#.. ..#.. ..#.. ..#..",                // T
    b"#...# #...# #...# #...# #...# #...# .###.",                // U
    b"#...# #...# #...# #...# #...# .#.#. ..#..",                // V
    b"#...# #...# #...# #.#.# #.#.# #.#.# .#.#.",                // W
    b"#...# #...# .#.#. ..#.. .#.#. #...# #...#",                // X
    b"#...# #...# .#.#. ..#.. ..#.. ..#.. ..#..",                // Y
    b"##### ....# ...#. ..#.. .#... #.... #####",                // Z
    b".###. .#... .#... .#... .#... .#... .###.",                // [
    b"#.... #.... .#... ..#.. ...#. ....# ....#",                // backslash
    b".###. ...#. ...#. ...#. ...#. ...#. .###.",                // ]
    b"..#.. .#.#. #...#",                                        // ^
    b"..... ..... ..... ..... ..... ..... ..... #####",          // _
    b".#... ..#..",                                              // `
    b"..... ..... .###. ....# .#### #...# .####",                // a
    b"#.... #.... ####. #...# #...# #...# ####.",                // b
    b"..... ..... .###. #.... #.... #...# .###.",                // c
    b"....# ....# .#### #...# #...# #...# .####",                // d
    b"..... ..... .###. #...# ##### #.... .###.",                // e
    b"..##. .#..# .#... ###.. .#... .#... .#...",                // f
    b"..... ..... .#### #...# #...# #...# .#### ....# .###.",    // g
    b"#.... #.... #.##. ##..# #...# #...# #...#",                // h
    b"..#.. ..... .##.. ..#.. ..#.. ..#.. .###.",                // i
    b"...#. ..... ..##. ...#. ...#. ...#. ...#. #..#. .##..",    // j
    b"#.... #.... #..#. #.#.. ##... #.#.. #..#.",                // k
    b".##.. ..#.. ..#.. ..#.. ..#.. ..#.. .###.",                // l
    b"..... ..... ##.#. #.#.# #.#.# #.#.# #.#.#",                // m
    b"..... ..... #.##. ##..# #...# #...# #...#",                // n
    b"..... ..... .###. #...# #...# #...# .###.",                // o
    b"..... ..... ####. #...# #...# #...# ####. #.... #....",    // p
    b"..... ..... .#### #...# #...# #...# .#### ....# ....#",    // q
    b"..... ..... #.##. ##..# #.... #.... #....",                // r
    b"..... ..... .#### #.... .###. ....# ####.",                // s
    b".#... .#... ###.. .#... .#... .#..# ..##.",                // t
    b"..... ..... #...# #...# #...# #..## .##.#",                // u
    b"..... ..... #...# #...# #...# .#.#. ..#..",                // v
    b"..... ..... #...# #...# #.#.# #.#.# .#.#.",                // w
    b"..... ..... #...# .#.#. ..#.. .#.#. #...#",                // x
    b"..... ..... #...# #...# #...# #...# .#### ....# .###.",    // y
    b"..... ..... ##### ...#. ..#.. .#... #####",                // z
    b"...## ..#.. ..#.. .#... ..#.. ..#.. ...##",                // {
    b"..#.. ..#.. ..#.. ..#.. ..#.. ..#.. ..#..",                // |
    b"##... ..#.. ..#.. ...#. ..#.. ..#.. ##...",                // }
    b"..... ..... .#... #.#.# ...#. ..... .....",                // ~
];

/// Compiles one glyph's art; malformed art is a compile-time error (the table
/// is evaluated in a `const`).
const fn parse(art: &[u8]) -> Glyph {
    let mut g = [0u8; GLYPH_HEIGHT as usize];
    let mut row = 0;
    let mut col = 0;
    let mut i = 0;
    while i < art.len() {
        match art[i] {
            b' ' => {
                assert!(col == GLYPH_WIDTH, "glyph row is not 5 wide");
                row += 1;
                col = 0;
            }
            c => {
                assert!(c == b'#' || c == b'.', "glyph art uses only # and .");
                assert!(
                    row < GLYPH_HEIGHT as usize && col < GLYPH_WIDTH,
                    "glyph too big"
                );
                if c == b'#' {
                    g[row] |= 1 << (GLYPH_WIDTH - 1 - col);
                }
                col += 1;
            }
        }
        i += 1;
    }
    assert!(
        col == 0 || col == GLYPH_WIDTH,
        "last glyph row is not 5 wide"
    );
    g
}

/// The compiled glyph table, `' '` first.
const GLYPHS: [Glyph; 95] = {
    let mut out = [[0u8; GLYPH_HEIGHT as usize]; 95];
    let mut i = 0;
    while i < 95 {
        out[i] = parse(ART[i]);
        i += 1;
    }
    out
};

/// The glyph of `c` ([`REPLACEMENT`] outside printable ASCII).
#[must_use]
pub fn glyph(c: char) -> &'static Glyph {
    let code = u32::from(c);
    if (0x20..=0x7e).contains(&code) {
        usize::try_from(code - 0x20)
            .ok()
            .and_then(|i| GLYPHS.get(i))
            .unwrap_or(&REPLACEMENT)
    } else {
        &REPLACEMENT
    }
}

/// Whether pixel `(x, y)` of glyph `g` is ink (false outside the cell).
#[must_use]
pub fn ink(g: &Glyph, x: u32, y: u32) -> bool {
    x < GLYPH_WIDTH
        && usize::try_from(y)
            .ok()
            .and_then(|r| g.get(r))
            .is_some_and(|row| row & (1 << (GLYPH_WIDTH - 1 - x)) != 0)
}

/// Width in pixels of `text` on one line at integer `scale`: `ADVANCE * scale`
/// per character minus the trailing blank column (0 for empty text).
#[must_use]
pub fn text_width(text: &str, scale: u32) -> u32 {
    let n = u32::try_from(text.chars().count()).unwrap_or(u32::MAX);
    n.saturating_mul(ADVANCE)
        .saturating_sub(1)
        .saturating_mul(scale)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn count(g: &Glyph) -> u32 {
        g.iter().map(|r| r.count_ones()).sum()
    }

    #[test]
    fn every_printable_glyph_is_drawn_and_distinct() {
        assert_eq!(count(glyph(' ')), 0);
        let mut seen = std::collections::HashSet::new();
        for c in '!'..='~' {
            let g = glyph(c);
            assert!(count(g) > 0, "{c:?} is empty");
            assert!(seen.insert(*g), "{c:?} duplicates another glyph");
            assert_ne!(g, &REPLACEMENT, "{c:?}");
        }
    }

    #[test]
    fn only_descender_glyphs_use_rows_below_the_baseline() {
        for c in ' '..='~' {
            let below = glyph(c)[CAP_HEIGHT as usize..].iter().any(|&r| r != 0);
            assert_eq!(below, "gjpqy,;_".contains(c), "{c:?}");
        }
    }

    #[test]
    fn known_pixels() {
        // The '1': stem in column 2 on rows 0..=6, foot 3 wide.
        let one = glyph('1');
        assert!((0..7).all(|y| ink(one, 2, y)));
        assert!(ink(one, 1, 6) && ink(one, 3, 6) && !ink(one, 0, 6));
        assert!(ink(glyph('-'), 0, 3) && !ink(glyph('-'), 0, 2));
        assert!(!ink(one, 5, 0) && !ink(one, 0, 9) && !ink(one, u32::MAX, u32::MAX));
    }

    #[test]
    fn unknown_characters_get_the_box() {
        assert_eq!(glyph('é'), &REPLACEMENT);
        assert_eq!(glyph('\n'), &REPLACEMENT);
        assert_eq!(count(&REPLACEMENT), 5 + 5 + 2 * 5);
    }

    #[test]
    fn widths() {
        assert_eq!(text_width("", 3), 0);
        assert_eq!(text_width("a", 1), 5);
        assert_eq!(text_width("lod", 2), 2 * (3 * 6 - 1));
    }
}
