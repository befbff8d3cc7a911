//! The join between the rasterizer and the texture unit: one frame of a scene.

use std::sync::atomic::AtomicUsize;
use std::sync::Arc;
use std::time::{Duration, Instant};

use rasterizer::aa::{AaMode, AaSettings};
use rasterizer::{ClipVertex, CullMode, Draw, FrameStats, PlaneArithmetic, RenderSettings, Target};
use scenes::Scene;
use texunit::cache::{mip_chain, AddressSpace, CacheConfig, CacheStats, Layout, TexelMemory};
use texunit::{
    AnisoKernel, AnisoMethod, BilinearKernel, BoundSampler, EwaKernel, FelineKernel, FetchCounters,
    LodFormula, MipFilter, MipmapKernel, NearestKernel, NoCounters, Pipeline, QuadKernel, Sampler,
    Texture, Wrap,
};

use crate::shade::{CacheLocal, HeatKind, HeatLocal, Local, ShaderCtx, TexShader};

/// Texture filters the renderer offers (each a sampler preset; the other sampler
/// options refine it).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum FilterChoice {
    /// Nearest texel of level 0 (1 fetch per lookup).
    Nearest,
    /// Bilinear blend of 4 level-0 texels.
    Bilinear,
    /// Bilinear on the two nearest mip levels, blended (8 fetches).
    Trilinear,
    /// Spec-style anisotropic: up to `--max-aniso` trilinear probes, box weights.
    Aniso,
    /// Feline: up to `--max-aniso` trilinear probes on the ellipse's major axis,
    /// Gaussian weights.
    Feline,
    /// Elliptical weighted average over every texel in the footprint (the reference).
    Ewa,
}

impl FilterChoice {
    /// Name as used on the command line and in the stats.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Nearest => "nearest",
            Self::Bilinear => "bilinear",
            Self::Trilinear => "trilinear",
            Self::Aniso => "aniso",
            Self::Feline => "feline",
            Self::Ewa => "ewa",
        }
    }

    /// The sampler of this preset with `wrap` on both axes and `opts`' refinements.
    #[must_use]
    pub fn sampler(self, wrap: Wrap, opts: &RenderOptions) -> Sampler {
        let s = match self {
            Self::Nearest => Sampler::nearest(wrap),
            Self::Bilinear => Sampler::bilinear(wrap),
            Self::Trilinear => Sampler::trilinear(wrap),
            Self::Aniso => Sampler::anisotropic(wrap, AnisoMethod::Spec, opts.max_aniso),
            Self::Feline => Sampler::anisotropic(wrap, AnisoMethod::Feline, opts.max_aniso),
            Self::Ewa => Sampler::anisotropic(wrap, AnisoMethod::Ewa, opts.max_aniso),
        };
        Sampler {
            lod_formula: opts.lod,
            lod_bias: opts.lod_bias,
            ..s
        }
    }
}

/// How to render a frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderOptions {
    /// Texture filter for every material.
    pub filter: FilterChoice,
    /// Anisotropy limit of `aniso`, `feline` and `ewa`.
    pub max_aniso: f32,
    /// LOD formula.
    pub lod: LodFormula,
    /// LOD bias.
    pub lod_bias: f32,
    /// Wrap mode for every material (`None`: each material's own).
    pub wrap: Option<Wrap>,
    /// Mip downsampling filter (`None`: each texture's own, box by default).
    pub mip_filter: Option<MipFilter>,
    /// Count texture lookups and texel fetches (off: the counters are compiled out).
    pub counters: bool,
    /// Run the texel-cache model with this geometry (implies `counters`).
    pub cache: Option<CacheConfig>,
    /// Texel layout in memory for the cache model.
    pub layout: Layout,
    /// Record per-pixel values for a heatmap (implies `counters` and the cache model,
    /// with the default geometry unless `cache` is set).
    pub heatmap: Option<HeatKind>,
    /// Face culling.
    pub cull: CullMode,
    /// The arithmetic of the attribute planes (GL's `f32` by default).
    pub planes: PlaneArithmetic,
    /// Anti-aliasing: supersampling or MSAA and the resolve (off by default).
    pub aa: AaSettings,
}

impl Default for RenderOptions {
    fn default() -> Self {
        Self {
            filter: FilterChoice::Bilinear,
            max_aniso: 16.0,
            lod: LodFormula::Length,
            lod_bias: 0.0,
            wrap: None,
            mip_filter: None,
            counters: false,
            cache: None,
            layout: Layout::Blocked,
            heatmap: None,
            cull: CullMode::Back,
            planes: PlaneArithmetic::Gl,
            aa: AaSettings::default(),
        }
    }
}

/// A rendered frame and what it cost.
#[derive(Debug)]
pub struct Rendered {
    /// The image.
    pub image: Target,
    /// Rasterizer counters.
    pub frame: FrameStats,
    /// Texture-unit counters (zero when counting was off).
    pub texture: FetchCounters,
    /// Mip levels built so far over the scene's textures (level 0 included).
    pub levels_built: u32,
    /// The cache model's statistics, when it ran.
    pub cache: Option<CacheStats>,
    /// Heatmap values per pixel (row-major, NaN where nothing was shaded), when asked.
    pub heat: Option<Vec<f32>>,
    /// Wall time of the frame: transform, clip, setup, binning, rasterization and
    /// shading. Excludes scene loading and image encoding.
    pub time: Duration,
    /// Time spent resolving anti-aliasing samples (zero without AA). With the fused
    /// SSAA pipeline (`fused`) the resolve overlaps the rendering: this is the time
    /// inside resolve tasks summed over threads (see [`rasterizer::aa::AaFrame`]);
    /// otherwise (MSAA) the resolve's wall time, a part of `time`.
    pub resolve_time: Duration,
    /// Time spent rendering the samples: fused SSAA, the set-up's wall time plus the
    /// time inside tile tasks summed over threads; otherwise the wall time before the
    /// resolve.
    pub render_time: Duration,
    /// Whether samples and resolve ran fused (SSAA): then `render_time +
    /// resolve_time` is the frame's busy time over all threads.
    pub fused: bool,
}

/// Why a frame could not be rendered.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// The rasterizer rejected the input.
    #[error(transparent)]
    Frame(#[from] rasterizer::FrameError),
    /// A texture does not fit the cache model's address space.
    #[error(transparent)]
    Memory(#[from] texunit::cache::MemoryError),
    /// Invalid anti-aliasing settings or a sample grid over the budget.
    #[error(transparent)]
    Aa(#[from] rasterizer::aa::AaError),
    /// Heatmaps are per pixel of the final image; with anti-aliasing a pixel is many
    /// samples.
    #[error("--heatmap cannot be combined with --ssaa or --msaa")]
    HeatmapWithAa,
    /// A mesh names a material the scene does not have.
    #[error("mesh {mesh:?} uses material {material}, but the scene has {count}")]
    Material {
        /// Mesh name.
        mesh: String,
        /// Material index.
        material: usize,
        /// Materials in the scene.
        count: usize,
    },
}

/// Renders one frame of `scene` on the current rayon pool.
///
/// # Errors
/// [`RenderError`] when the scene's size, indices or materials are invalid.
pub fn render_scene(scene: &Scene, opts: &RenderOptions) -> Result<Rendered, RenderError> {
    render_scene_with_progress(scene, opts, None)
}

/// [`render_scene`], adding 1 to `progress` per finished tile (see
/// [`AaSettings::tiles`] for the total).
///
/// # Errors
/// As [`render_scene`].
pub fn render_scene_with_progress(
    scene: &Scene,
    opts: &RenderOptions,
    progress: Option<&AtomicUsize>,
) -> Result<Rendered, RenderError> {
    render_scene_impl(scene, opts, progress, true, None)
}

/// [`render_scene`] into the memory of `target` (e.g. the previous frame's image,
/// as `texrast bench` does from frame to frame): the frame allocates and clears no
/// image of its own. The result is the same as [`render_scene`]'s. With
/// anti-aliasing the target is not used (the resolve makes its own).
///
/// # Errors
/// As [`render_scene`].
pub fn render_scene_into(
    scene: &Scene,
    opts: &RenderOptions,
    target: Target,
) -> Result<Rendered, RenderError> {
    render_scene_impl(scene, opts, None, true, Some(target))
}

/// [`render_scene`] with the anti-aliasing resolve left out
/// ([`rasterizer::aa::render_aa_without_resolve`]): for timing what the resolve
/// adds to a frame (`texrast bench --aa`). The image is blank with AA on.
///
/// # Errors
/// As [`render_scene`].
pub fn render_scene_without_resolve(
    scene: &Scene,
    opts: &RenderOptions,
) -> Result<Rendered, RenderError> {
    render_scene_impl(scene, opts, None, false, None)
}

fn render_scene_impl(
    scene: &Scene,
    opts: &RenderOptions,
    progress: Option<&AtomicUsize>,
    resolve: bool,
    target: Option<Target>,
) -> Result<Rendered, RenderError> {
    for m in &scene.meshes {
        if m.material >= scene.materials.len() {
            return Err(RenderError::Material {
                mesh: m.name.clone(),
                material: m.material,
                count: scene.materials.len(),
            });
        }
    }
    if opts.heatmap.is_some() && opts.aa.mode != AaMode::Off {
        return Err(RenderError::HeatmapWithAa);
    }
    // Materials with the frame's filter, wrap and mip filter applied.
    let textures: Vec<Arc<Texture>> = scene
        .materials
        .iter()
        .map(|m| match opts.mip_filter {
            Some(f) if f != m.texture.mip_filter() => {
                Arc::new(Texture::clone(&m.texture).with_mip_filter(f))
            }
            _ => Arc::clone(&m.texture),
        })
        .collect();
    let samplers: Vec<Sampler> = scene
        .materials
        .iter()
        .map(|m| material_sampler(m, opts))
        .collect();
    // The pipeline and the counters are chosen once per frame; each combination is its
    // own monomorphised pipeline. All materials share the filter preset, so they share
    // the pipeline unless their wraps differ between fast and general paths: then the
    // general one (which handles every sampler) runs for all.
    let pipeline = samplers
        .iter()
        .map(Sampler::pipeline)
        .reduce(|a, b| if a == b { a } else { Pipeline::Mipmapped })
        .unwrap_or(Pipeline::Bilinear);
    // Every texture gets its own range of one address space, its whole mip chain
    // placed up front (levels have addresses before they are built).
    let mut space = AddressSpace::new();
    let memories = textures
        .iter()
        .map(|t| {
            space.place(
                &mip_chain(t.width(), t.height()),
                t.format().bytes_per_texel(),
                opts.layout,
            )
        })
        .collect::<Result<Vec<TexelMemory>, _>>()?;
    // A scene with sRGB textures renders to an sRGB target: colours are encoded on
    // output, and the AA resolve filters in linear light.
    let srgb = scene.srgb_target();
    let mut aa_opts = *opts;
    if srgb {
        aa_opts.aa.encoding = rasterizer::resolve::Encoding::Srgb;
    }
    let opts = &aa_opts;
    let job = Job {
        srgb,
        resolve,
        scene,
        opts,
        textures: &textures,
        samplers: &samplers,
        memories: &memories,
    };
    let mut r = if opts.heatmap.is_some() {
        dispatch::<HeatLocal>(pipeline, &job, progress, target)?
    } else if opts.cache.is_some() {
        dispatch::<CacheLocal>(pipeline, &job, progress, target)?
    } else if opts.counters {
        dispatch::<FetchCounters>(pipeline, &job, progress, target)?
    } else {
        dispatch::<NoCounters>(pipeline, &job, progress, target)?
    };
    r.levels_built = textures.iter().map(|t| t.levels_built()).sum();
    Ok(r)
}

/// The sampler of material `m`: the frame's filter preset and texture options, refined
/// by the material's own per-axis wraps, border colour, LOD clamps, base level and
/// precision bits (a `--wrap` flag wins over the material's wraps).
fn material_sampler(m: &scenes::Material, opts: &RenderOptions) -> Sampler {
    let st = &m.sampler;
    let mut s = opts.filter.sampler(opts.wrap.unwrap_or(m.wrap), opts);
    if opts.wrap.is_none() {
        s.wrap_s = st.wrap_s().to_texunit();
        s.wrap_t = st.wrap_t().to_texunit();
    }
    if let Some(c) = st.border_color {
        s.border = texunit::BorderColor::Custom(c.rgba());
    }
    if let Some(v) = st.min_lod {
        s.min_lod = v;
    }
    if let Some(v) = st.max_lod {
        s.max_lod = v;
    }
    if let Some(v) = st.base_level {
        s.base_level = v;
    }
    if let Some(v) = st.sub_texel_bits {
        s.sub_texel_bits = v;
    }
    if let Some(v) = st.mipmap_bits {
        s.mipmap_bits = v;
    }
    s
}

/// What one frame renders.
struct Job<'a> {
    scene: &'a Scene,
    opts: &'a RenderOptions,
    textures: &'a [Arc<Texture>],
    samplers: &'a [Sampler],
    memories: &'a [TexelMemory],
    /// The target is sRGB (some material has an sRGB texture).
    srgb: bool,
    /// Resolve the anti-aliasing samples (off only to time the frame without it).
    resolve: bool,
}

fn dispatch<C: Local>(
    pipeline: Pipeline,
    job: &Job<'_>,
    progress: Option<&AtomicUsize>,
    target: Option<Target>,
) -> Result<Rendered, RenderError> {
    match pipeline {
        Pipeline::Nearest => run::<NearestKernel, C>(job, progress, target),
        Pipeline::Bilinear => run::<BilinearKernel, C>(job, progress, target),
        Pipeline::Mipmapped => run::<MipmapKernel, C>(job, progress, target),
        Pipeline::Aniso => run::<AnisoKernel, C>(job, progress, target),
        Pipeline::Feline => run::<FelineKernel, C>(job, progress, target),
        Pipeline::Ewa => run::<EwaKernel, C>(job, progress, target),
    }
}

fn run<K: QuadKernel, C: Local>(
    job: &Job<'_>,
    progress: Option<&AtomicUsize>,
    target: Option<Target>,
) -> Result<Rendered, RenderError> {
    let (scene, opts) = (job.scene, job.opts);
    let start = Instant::now();
    let mvp = scene.camera.view_proj_f32();
    let clip: Vec<Vec<ClipVertex<2>>> = scene
        .meshes
        .iter()
        .map(|m| {
            rasterizer::transform(
                &mvp,
                m.vertices.iter().map(|v| v.position),
                m.vertices.iter().map(|v| v.uv.to_array()),
            )
        })
        .collect();
    let shaders: Vec<TexShader<'_, K, C>> = scene
        .meshes
        .iter()
        .map(|m| {
            TexShader::new(ShaderCtx {
                bound: BoundSampler::new(&job.textures[m.material], &job.samplers[m.material]),
                memory: &job.memories[m.material],
                cache: opts.cache.unwrap_or_default(),
                heat: opts.heatmap,
                width: scene.width,
                srgb: job.srgb,
            })
        })
        .collect();
    let draws: Vec<Draw<'_, TexShader<'_, K, C>, 2>> = scene
        .meshes
        .iter()
        .zip(&clip)
        .zip(&shaders)
        .map(|((m, v), s)| Draw {
            vertices: v,
            indices: &m.indices,
            shader: s,
        })
        .collect();
    let settings = RenderSettings {
        width: scene.width,
        height: scene.height,
        clear: scene.clear_rgba8,
        clear_depth: 1.0,
        cull: opts.cull,
        planes: opts.planes,
    };
    let (mut frame, resolve_time, render_time, fused) = if opts.aa.mode == AaMode::Off {
        let f = rasterizer::frame::render_into(&settings, target, progress, &draws)?;
        (f, Duration::ZERO, start.elapsed(), false)
    } else {
        // Transform and shader set-up before the AA pipeline: serial, busy time.
        let pre = start.elapsed();
        let f = if job.resolve {
            rasterizer::aa::render_aa(&settings, &opts.aa, progress, &draws)?
        } else {
            rasterizer::aa::render_aa_without_resolve(&settings, &opts.aa, progress, &draws)?
        };
        (f.frame, f.resolve_time, pre + f.render_time, f.fused)
    };
    let time = start.elapsed();
    let heat = opts.heatmap.map(|_| {
        let mut v = vec![f32::NAN; scene.width as usize * scene.height as usize];
        for (i, x) in frame.shader.take_heat() {
            if let Some(slot) = v.get_mut(i as usize) {
                *slot = x;
            }
        }
        v
    });
    Ok(Rendered {
        image: frame.image,
        frame: frame.stats,
        texture: frame.shader.fetch_counters(),
        levels_built: 0,
        cache: frame.shader.cache_stats(),
        heat,
        time,
        resolve_time,
        render_time,
        fused,
    })
}
