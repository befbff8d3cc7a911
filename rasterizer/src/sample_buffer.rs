//! The sample buffer: per-sample RGBA8 colours of a frame before the resolve.
//!
//! Layout: cell-major, row 0 first, and inside a cell its samples in order:
//! sample `s` of cell `(x, y)` is at `(y·width + x)·samples + s`. For
//! supersampling a cell is one stratum of the K×K grid (`samples = 1`,
//! `width = K·W`); for MSAA a cell is a pixel holding N samples.
//!
//! Samples are stored as RGBA8, like the target: 4 bytes a sample keeps an
//! 8x8-supersampled 1920x1080 frame at 0.53 GB (f32 RGBA would be 2.1 GB), and
//! the shader's output is quantised exactly as in a frame without AA, which is
//! what makes SSAA 1 with a box filter bit-identical to no SSAA.

/// Per-sample colours of one frame.
#[derive(Clone, PartialEq, Eq)]
pub struct SampleBuffer {
    width: u32,
    height: u32,
    samples: usize,
    data: Vec<[u8; 4]>,
}

impl std::fmt::Debug for SampleBuffer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SampleBuffer")
            .field("width", &self.width)
            .field("height", &self.height)
            .field("samples", &self.samples)
            .finish_non_exhaustive()
    }
}

impl SampleBuffer {
    /// Wraps `data` (length `width · height · samples`), `None` if it does
    /// not match or `samples` is 0.
    #[must_use]
    pub fn from_vec(width: u32, height: u32, samples: usize, data: Vec<[u8; 4]>) -> Option<Self> {
        (samples > 0 && data.len() == width as usize * height as usize * samples).then_some(Self {
            width,
            height,
            samples,
            data,
        })
    }

    /// A buffer with every sample set to `c`.
    #[must_use]
    pub fn filled(width: u32, height: u32, samples: usize, c: [u8; 4]) -> Self {
        Self {
            width,
            height,
            samples: samples.max(1),
            data: vec![c; width as usize * height as usize * samples.max(1)],
        }
    }

    /// Cells per row.
    #[must_use]
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Cell rows.
    #[must_use]
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Samples per cell.
    #[must_use]
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// All samples, in the layout described in the module docs.
    #[must_use]
    pub fn data(&self) -> &[[u8; 4]] {
        &self.data
    }

    /// Mutable samples.
    pub fn data_mut(&mut self) -> &mut [[u8; 4]] {
        &mut self.data
    }

    /// One row of cells (`width · samples` samples).
    #[inline]
    #[must_use]
    pub fn row(&self, y: u32) -> &[[u8; 4]] {
        let n = self.width as usize * self.samples;
        &self.data[y as usize * n..(y as usize + 1) * n]
    }
}
