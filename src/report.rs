//! The stats JSON written by `texrast render --stats PATH`.

use serde::Serialize;

use crate::render::Rendered;

/// Everything a frame reports, flat, as written to the stats file.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Stats {
    /// Scene name.
    pub scene: String,
    /// Target width.
    pub width: u32,
    /// Target height.
    pub height: u32,
    /// Texture filter.
    pub filter: String,
    /// Render threads.
    pub threads: usize,
    /// Rendering time in milliseconds (no scene loading, no PNG encoding).
    pub time_ms: f64,
    /// Triangles submitted.
    pub triangles_in: u64,
    /// Back-facing (per the cull mode) or zero-area triangles.
    pub triangles_culled: u64,
    /// Triangles that crossed a clip plane and were clipped.
    pub triangles_clipped: u64,
    /// Triangles entirely outside the view volume.
    pub triangles_outside: u64,
    /// Triangles dropped for non-finite vertices.
    pub triangles_invalid: u64,
    /// Triangles covering no pixel centre, skipped at setup.
    pub triangles_empty: u64,
    /// Triangles (after clipping) that reached the rasterizer.
    pub triangles_rasterized: u64,
    /// 2x2 quads shaded.
    pub quads: u64,
    /// Pixels whose centre is covered.
    pub pixels_covered: u64,
    /// Covered pixels that passed the depth test.
    pub pixels_written: u64,
    /// Helper lanes shaded for derivatives only.
    pub helper_pixels: u64,
    /// Fully covered 16x16 blocks (no per-pixel edge tests).
    pub blocks_full: u64,
    /// Texture lookups (live lanes sampled).
    pub lookups: u64,
    /// Texel fetches (texels read from memory, all levels).
    pub texel_fetches: u64,
    /// Isotropic probes (1 per lookup for nearest/bilinear/trilinear, N for aniso/Feline).
    pub probes: u64,
    /// Bilinear-unit operations (trilinear = 2 per probe; EWA = 1 per 4 texels).
    pub taps: u64,
    /// Border-colour texels (not memory reads).
    pub border_texels: u64,
    /// Texel fetches per covered pixel.
    pub fetches_per_pixel: f64,
    /// Texel fetches per mip level (level 0 first; trailing empty levels dropped).
    pub fetches_per_level: Vec<u64>,
    /// Mip levels built over the scene's textures (level 0 included).
    pub levels_built: u32,
    /// Cache-model hits (0 when the model was off).
    pub cache_hits: u64,
    /// Cache-model misses (0 when the model was off).
    pub cache_misses: u64,
    /// Bytes read from memory by the cache model (misses × line size).
    pub bytes_from_memory: u64,
    /// Bytes from memory per covered pixel.
    pub bytes_per_pixel: f64,
    /// Modelled texture-unit cycles: one per tap (a bilinear unit doing one footprint
    /// per clock, misses hidden by prefetching).
    pub tu_cycles: u64,
    /// Anti-aliasing mode, pattern and resolve filter (`off`, `ssaa4/grid/box`,
    /// `msaa4/mitchell`, ...); [`Stats::new`] says `off`, the caller fills it in.
    pub aa: String,
    /// Time spent in the anti-aliasing resolve (0 without AA): for MSAA part of
    /// `time_ms`; for SSAA, where the resolve runs in tasks beside the tiles (fused),
    /// the time inside its tasks summed over the threads, not a part of the wall time.
    /// With AA, `pixels_covered`, `pixels_written` count samples.
    pub resolve_ms: f64,
}

impl Stats {
    /// The stats of a rendered frame.
    #[must_use]
    pub fn new(scene: &str, filter: &str, threads: usize, r: &Rendered) -> Self {
        let f = &r.frame;
        Self {
            scene: scene.to_owned(),
            width: r.image.width(),
            height: r.image.height(),
            filter: filter.to_owned(),
            threads,
            time_ms: r.time.as_secs_f64() * 1e3,
            triangles_in: f.triangles_in,
            triangles_culled: f.triangles_culled,
            triangles_clipped: f.triangles_clipped,
            triangles_outside: f.triangles_outside,
            triangles_invalid: f.triangles_invalid,
            triangles_empty: f.triangles_empty,
            triangles_rasterized: f.triangles_rasterized,
            quads: f.quads,
            pixels_covered: f.pixels_covered,
            pixels_written: f.pixels_written,
            helper_pixels: f.helper_pixels,
            blocks_full: f.blocks_full,
            lookups: r.texture.lookups,
            texel_fetches: r.texture.texel_fetches,
            probes: r.texture.probes,
            taps: r.texture.taps,
            border_texels: r.texture.border_texels,
            fetches_per_pixel: if f.pixels_covered == 0 {
                0.0
            } else {
                r.texture.texel_fetches as f64 / f.pixels_covered as f64
            },
            fetches_per_level: {
                let n = r
                    .texture
                    .per_level
                    .iter()
                    .rposition(|&c| c != 0)
                    .map_or(0, |i| i + 1);
                r.texture.per_level[..n].to_vec()
            },
            levels_built: r.levels_built,
            cache_hits: r.cache.map_or(0, |c| c.hits),
            cache_misses: r.cache.map_or(0, |c| c.misses),
            bytes_from_memory: r.cache.map_or(0, |c| c.bytes_from_memory),
            bytes_per_pixel: match (r.cache, f.pixels_covered) {
                (Some(c), n) if n > 0 => c.bytes_from_memory as f64 / n as f64,
                _ => 0.0,
            },
            tu_cycles: r.texture.taps,
            aa: "off".to_owned(),
            resolve_ms: r.resolve_time.as_secs_f64() * 1e3,
        }
    }
}
