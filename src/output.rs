//! Writing output files without ever leaving a partial one: write a temporary file in
//! the destination folder, then rename it over the destination.

use std::io::Write;
use std::path::{Path, PathBuf};

/// Why an output file could not be written.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The file system refused.
    #[error("cannot write {path}")]
    Io {
        /// Destination.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// The destination's folder does not exist (or is not a folder).
    #[error("cannot write {path}: folder {folder} does not exist")]
    MissingFolder {
        /// Destination.
        path: PathBuf,
        /// Its folder.
        folder: PathBuf,
    },
    /// PNG encoding failed.
    #[error("cannot encode {path}")]
    Encode {
        /// Destination.
        path: PathBuf,
        /// Cause.
        source: image::ImageError,
    },
}

fn temp_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.{}.tmp", std::process::id()))
}

/// Checks, before any work is done, that `path` can be created: its folder exists.
///
/// # Errors
/// [`OutputError::MissingFolder`].
pub fn check_destination(path: &Path) -> Result<(), OutputError> {
    let folder = match path.parent() {
        Some(f) if !f.as_os_str().is_empty() => f,
        _ => return Ok(()), // the current folder
    };
    if folder.is_dir() {
        Ok(())
    } else {
        Err(OutputError::MissingFolder {
            path: path.to_owned(),
            folder: folder.to_owned(),
        })
    }
}

/// Writes `bytes` to `path` atomically.
///
/// # Errors
/// [`OutputError::Io`] when the folder is missing or not writable.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    let tmp = temp_path(path);
    let io = |source| OutputError::Io {
        path: path.to_owned(),
        source,
    };
    let result = std::fs::File::create(&tmp)
        .and_then(|mut f| f.write_all(bytes).and_then(|()| f.sync_all()))
        .and_then(|()| std::fs::rename(&tmp, path));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(io)
}

/// Encodes an RGBA8 image as PNG and writes it atomically.
///
/// # Errors
/// [`OutputError`] when encoding or writing fails.
pub fn write_png(path: &Path, width: u32, height: u32, rgba: &[u8]) -> Result<(), OutputError> {
    use image::ImageEncoder;
    let mut png = Vec::new();
    image::codecs::png::PngEncoder::new(&mut png)
        .write_image(rgba, width, height, image::ExtendedColorType::Rgba8)
        .map_err(|source| OutputError::Encode {
            path: path.to_owned(),
            source,
        })?;
    write_atomic(path, &png)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn missing_folder_fails_without_leaving_files() {
        let dir = std::env::temp_dir().join(format!("texrast-out-{}", std::process::id()));
        let path = dir.join("nope").join("x.png");
        assert!(matches!(
            write_png(&path, 1, 1, &[1, 2, 3, 4]),
            Err(OutputError::Io { .. })
        ));
        assert!(!path.exists());
    }

    #[test]
    fn destination_check_names_the_missing_folder() {
        let path = std::env::temp_dir()
            .join("texrast-no-such-dir")
            .join("x.png");
        let e = check_destination(&path).unwrap_err().to_string();
        assert!(
            e.contains("texrast-no-such-dir") && e.contains("does not exist"),
            "{e}"
        );
        assert!(check_destination(Path::new("x.png")).is_ok());
        assert!(check_destination(&std::env::temp_dir().join("x.png")).is_ok());
    }

    #[test]
    fn png_round_trips() {
        let dir = std::env::temp_dir();
        let path = dir.join(format!("texrast-rt-{}.png", std::process::id()));
        let px = [10u8, 20, 30, 255, 40, 50, 60, 255];
        write_png(&path, 2, 1, &px).unwrap();
        let img = image::open(&path).unwrap().to_rgba8();
        assert_eq!(img.as_raw().as_slice(), &px);
        assert!(!temp_path(&path).exists());
        std::fs::remove_file(&path).unwrap();
    }
}
