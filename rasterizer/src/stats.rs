//! Frame statistics: what the rasterizer did (and skipped).

/// Counters of one frame. All are exact integers, independent of the thread count.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FrameStats {
    /// Triangles submitted.
    pub triangles_in: u64,
    /// Triangles removed by face culling or with zero area after snapping.
    pub triangles_culled: u64,
    /// Triangles that crossed a clip plane (near, far, `w > 0`, or the guard band) and
    /// were replaced by their clipped polygon.
    pub triangles_clipped: u64,
    /// Triangles entirely outside the clip volume.
    pub triangles_outside: u64,
    /// Triangles dropped because a vertex was not finite (NaN or infinite).
    pub triangles_invalid: u64,
    /// Triangles (after clipping) whose snapped bounding box holds no pixel centre of
    /// the viewport: skipped at setup.
    pub triangles_empty: u64,
    /// Triangles (after clipping) that reached the rasterizer.
    pub triangles_rasterized: u64,
    /// Bin entries (triangle × tile pairs).
    pub bin_entries: u64,
    /// 2x2 quads shaded.
    pub quads: u64,
    /// Pixels whose centre is covered (before the depth test).
    pub pixels_covered: u64,
    /// Covered pixels that passed the depth test and were written.
    pub pixels_written: u64,
    /// Lanes of shaded quads that were not written (helpers for derivatives).
    pub helper_pixels: u64,
    /// 16x16 blocks rasterized without any per-pixel edge test (fully covered).
    pub blocks_full: u64,
}

impl FrameStats {
    /// Adds the per-tile counters of `o` into `self`.
    pub fn add_tile(&mut self, o: &FrameStats) {
        self.quads += o.quads;
        self.pixels_covered += o.pixels_covered;
        self.pixels_written += o.pixels_written;
        self.helper_pixels += o.helper_pixels;
        self.blocks_full += o.blocks_full;
    }
}
