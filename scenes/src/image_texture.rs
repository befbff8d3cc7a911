//! Image-file textures: PNG files decoded to RGBA8 through the `image` crate.

use std::io::Cursor;
use std::path::Path;

use crate::SceneError;

/// Largest accepted image texture side, in pixels. Checked from the file header, before
/// any pixel is decoded (8192² RGBA8 is 256 MiB).
pub const MAX_IMAGE_SIDE: u32 = 8192;

/// Reads and decodes an image file (PNG) to an RGBA8 texture, row 0 = the image's top
/// row (t = 0).
///
/// # Errors
/// [`SceneError::Io`] (cannot read), [`SceneError::TextureFile`] (not a PNG, corrupt),
/// [`SceneError::TextureTooLarge`] (a side above [`MAX_IMAGE_SIDE`]).
pub fn load_image_texture(path: &Path) -> Result<texunit::Texture, SceneError> {
    let bytes = std::fs::read(path).map_err(|source| SceneError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    decode_image_texture(&bytes, path)
}

/// Decodes image bytes (PNG); `path` only names the file in errors. See
/// [`load_image_texture`].
///
/// # Errors
/// As [`load_image_texture`], without the I/O case.
pub fn decode_image_texture(bytes: &[u8], path: &Path) -> Result<texunit::Texture, SceneError> {
    let bad = |message: String| SceneError::TextureFile {
        path: path.to_path_buf(),
        message,
    };
    let reader = || {
        image::ImageReader::new(Cursor::new(bytes))
            .with_guessed_format()
            .map_err(|e| bad(e.to_string()))
    };
    let probe = reader()?;
    if probe.format().is_none() {
        return Err(bad("not a PNG image".to_string()));
    }
    let (width, height) = probe
        .into_dimensions()
        .map_err(|e| bad(one_line(&e.to_string())))?;
    if width > MAX_IMAGE_SIDE || height > MAX_IMAGE_SIDE {
        return Err(SceneError::TextureTooLarge {
            path: path.to_path_buf(),
            width,
            height,
            max: MAX_IMAGE_SIDE,
        });
    }
    let image = reader()?
        .decode()
        .map_err(|e| bad(one_line(&e.to_string())))?
        .into_rgba8();
    let (w, h) = image.dimensions();
    Ok(texunit::Texture::from_rgba8(w, h, image.into_raw())?)
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::ImageEncoder;

    fn png(width: u32, height: u32) -> Vec<u8> {
        let px: Vec<u8> = (0..width * height * 4).map(|i| (i % 251) as u8).collect();
        let mut out = Vec::new();
        image::codecs::png::PngEncoder::new(&mut out)
            .write_image(&px, width, height, image::ExtendedColorType::Rgba8)
            .unwrap();
        out
    }

    #[test]
    fn png_decodes_row_0_first() {
        let t = decode_image_texture(&png(3, 2), Path::new("a.png")).unwrap();
        assert_eq!((t.width(), t.height()), (3, 2));
        assert_eq!(t.texel(0, 0), [0, 1, 2, 3]);
        assert_eq!(t.texel(0, 1), [12, 13, 14, 15]);
    }

    #[test]
    fn corrupt_and_foreign_files_are_named_errors() {
        let mut broken = png(8, 8);
        broken.truncate(broken.len() / 2);
        for (bytes, word) in [
            (broken, ""),
            (b"GIF89a not really".to_vec(), ""),
            (b"hello".to_vec(), "not a PNG"),
            (Vec::new(), "not a PNG"),
        ] {
            match decode_image_texture(&bytes, Path::new("dir/t.png")) {
                Err(e @ SceneError::TextureFile { .. }) => {
                    let m = e.to_string();
                    assert!(m.contains("dir/t.png") && m.contains(word), "{m}");
                    assert!(!m.contains('\n'), "{m}");
                }
                other => panic!("expected TextureFile, got {other:?}"),
            }
        }
    }

    #[test]
    fn oversized_images_are_refused_before_decoding() {
        // A valid PNG header claiming 9000 x 4 pixels; the pixel data is never read.
        let mut bytes = png(9000, 4);
        bytes.truncate(64);
        match decode_image_texture(&bytes, Path::new("big.png")) {
            Err(SceneError::TextureTooLarge {
                width, height, max, ..
            }) => {
                assert_eq!((width, height, max), (9000, 4, MAX_IMAGE_SIDE));
            }
            other => panic!("expected TextureTooLarge, got {other:?}"),
        }
    }

    #[test]
    fn missing_file_is_io() {
        assert!(matches!(
            load_image_texture(Path::new("/nonexistent/x.png")),
            Err(SceneError::Io { .. })
        ));
    }
}
