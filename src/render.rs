//! The join between the rasterizer and the texture unit: one frame of a scene.

use std::marker::PhantomData;
use std::sync::atomic::AtomicUsize;
use std::time::{Duration, Instant};

use glam::Vec4;
use rasterizer::aa::{AaMode, AaSettings};
use rasterizer::{
    ClipVertex, CullMode, Draw, FrameStats, Quad, QuadShader, RenderSettings, Target,
};
use scenes::Scene;
use texunit::{
    BilinearKernel, Counters, FetchCounters, Kernel, NearestKernel, NoCounters, QuadCoords,
    Sampler, Texture,
};

/// Texture filters the renderer offers (level 0 only at this stage).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum FilterChoice {
    /// Nearest texel (1 fetch per lookup).
    Nearest,
    /// Bilinear blend of 4 texels.
    Bilinear,
}

impl FilterChoice {
    /// Name as used on the command line and in the stats.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Nearest => "nearest",
            Self::Bilinear => "bilinear",
        }
    }
}

/// How to render a frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RenderOptions {
    /// Texture filter for every material (used for magnification and minification).
    pub filter: FilterChoice,
    /// Count texture lookups and texel fetches (off: the counters are compiled out).
    pub counters: bool,
    /// Face culling.
    pub cull: CullMode,
    /// Anti-aliasing: supersampling or MSAA and the resolve (off by default).
    pub aa: AaSettings,
}

impl Default for RenderOptions {
    fn default() -> Self {
        Self {
            filter: FilterChoice::Bilinear,
            counters: false,
            cull: CullMode::Back,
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
    /// Wall time of the frame: transform, clip, setup, binning, rasterization and
    /// shading. Excludes scene loading and image encoding.
    pub time: Duration,
    /// The part of `time` spent resolving anti-aliasing samples (zero without AA).
    pub resolve_time: Duration,
}

/// Why a frame could not be rendered.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// The rasterizer rejected the input.
    #[error(transparent)]
    Frame(#[from] rasterizer::FrameError),
    /// Invalid anti-aliasing settings or a sample grid over the budget.
    #[error(transparent)]
    Aa(#[from] rasterizer::aa::AaError),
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

/// The quad shader of a textured mesh: the sampled texel is the colour (no lighting),
/// like the peer scenes' fragment shader `texture(u_tex, v_uv)`.
struct TexShader<'a, K, C> {
    texture: &'a Texture,
    sampler: Sampler,
    kernel: PhantomData<fn() -> (K, C)>,
}

impl<K: Kernel, C: Counters> QuadShader<2> for TexShader<'_, K, C> {
    type Local = C;

    #[inline]
    fn shade(&self, quad: &Quad<2>, local: &mut C) -> [Vec4; 4] {
        let coords = QuadCoords {
            s: quad.attrs[0],
            t: quad.attrs[1],
        };
        texunit::sample_quad_with::<K, C>(self.texture, &self.sampler, &coords, quad.mask, local)
    }

    fn merge(total: &mut C, part: C) {
        total.merge(&part);
    }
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
    for m in &scene.meshes {
        if m.material >= scene.materials.len() {
            return Err(RenderError::Material {
                mesh: m.name.clone(),
                material: m.material,
                count: scene.materials.len(),
            });
        }
    }
    // The filter and the counters are chosen once per frame; each combination is its
    // own monomorphised pipeline.
    match (opts.filter, opts.counters) {
        (FilterChoice::Nearest, false) => {
            run::<NearestKernel, NoCounters>(scene, opts, progress).map(|(r, _)| r)
        }
        (FilterChoice::Bilinear, false) => {
            run::<BilinearKernel, NoCounters>(scene, opts, progress).map(|(r, _)| r)
        }
        (FilterChoice::Nearest, true) => {
            run::<NearestKernel, FetchCounters>(scene, opts, progress).map(with_counts)
        }
        (FilterChoice::Bilinear, true) => {
            run::<BilinearKernel, FetchCounters>(scene, opts, progress).map(with_counts)
        }
    }
}

fn with_counts((mut r, c): (Rendered, FetchCounters)) -> Rendered {
    r.texture = c;
    r
}

fn run<K: Kernel, C: Counters>(
    scene: &Scene,
    opts: &RenderOptions,
    progress: Option<&AtomicUsize>,
) -> Result<(Rendered, C), RenderError> {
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
            let mat = &scene.materials[m.material];
            let filter = match opts.filter {
                FilterChoice::Nearest => Sampler::nearest(mat.wrap),
                FilterChoice::Bilinear => Sampler::bilinear(mat.wrap),
            };
            TexShader {
                texture: &mat.texture,
                sampler: filter,
                kernel: PhantomData,
            }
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
    };
    let (frame, resolve_time) = if opts.aa.mode == AaMode::Off {
        (
            rasterizer::frame::render_with_progress(&settings, progress, &draws)?,
            Duration::ZERO,
        )
    } else {
        let f = rasterizer::aa::render_aa(&settings, &opts.aa, progress, &draws)?;
        (f.frame, f.resolve_time)
    };
    let time = start.elapsed();
    Ok((
        Rendered {
            image: frame.image,
            frame: frame.stats,
            texture: FetchCounters::default(),
            time,
            resolve_time,
        },
        frame.shader,
    ))
}
