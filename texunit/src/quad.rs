//! The texture unit's entry points: implicit LOD (a 2x2 quad of coordinates, finite-
//! difference derivatives), explicit gradients, explicit LOD.

use glam::Vec4;

use crate::bound::BoundSampler;
use crate::counters::Counters;
use crate::filter::{
    AnisoKernel, BilinearKernel, EwaKernel, FelineKernel, Footprint, MipmapKernel, NearestKernel,
    QuadKernel,
};
use crate::lod::Jacobian;
use crate::sampler::{Pipeline, Sampler};
use crate::texture::Texture;

/// Lane index of the top-left pixel of a quad.
pub const LANE_TL: usize = 0;
/// Lane index of the top-right pixel of a quad.
pub const LANE_TR: usize = 1;
/// Lane index of the bottom-left pixel of a quad.
pub const LANE_BL: usize = 2;
/// Lane index of the bottom-right pixel of a quad.
pub const LANE_BR: usize = 3;
/// Mask with all four lanes live.
pub const ALL_LANES: u8 = 0b1111;

/// Normalized texture coordinates of a 2x2 quad.
///
/// Lanes: `0` = top-left, `1` = top-right, `2` = bottom-left,
/// `3` = bottom-right. Helper (dead) lanes still carry coordinates: they feed
/// the derivatives.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct QuadCoords {
    /// `s` per lane.
    pub s: [f32; 4],
    /// `t` per lane.
    pub t: [f32; 4],
}

impl QuadCoords {
    /// Coordinates from per-lane `s` and `t`.
    #[inline]
    #[must_use]
    pub const fn new(s: [f32; 4], t: [f32; 4]) -> Self {
        Self { s, t }
    }

    /// All four lanes at `(s, t)` (zero derivatives).
    #[inline]
    #[must_use]
    pub const fn splat(s: f32, t: f32) -> Self {
        Self {
            s: [s; 4],
            t: [t; 4],
        }
    }
}

/// Samples the live lanes of a quad with pipeline `K` (implicit LOD from the quad's
/// coarse derivatives, taken on the base level).
///
/// Bit `i` of `mask` marks lane `i` live (bits above 3 are ignored); dead lanes
/// return [`Vec4::ZERO`] but their coordinates still feed the derivatives. The caller
/// picks `K` once per draw from [`Sampler::pipeline`]; [`sample_quad`] does that
/// per call. Counts one lookup per live lane. Binds the sampler on every call: a
/// renderer binds once per draw ([`BoundSampler::new`]) and calls
/// [`BoundSampler::sample_quad`], which gives the same results.
#[inline]
pub fn sample_quad_with<K: QuadKernel, C: Counters>(
    tex: &Texture,
    sampler: &Sampler,
    q: &QuadCoords,
    mask: u8,
    counters: &mut C,
) -> [Vec4; 4] {
    BoundSampler::new(tex, sampler).sample_quad::<K, C>(q, mask, counters)
}

/// The coarse Jacobian of `q` in base-level texels (what the LOD is computed from).
#[inline]
#[must_use]
pub fn quad_jacobian(tex: &Texture, sampler: &Sampler, q: &QuadCoords) -> Jacobian {
    let base = tex.level(sampler.base_level);
    Jacobian::coarse(q, base.axis_s().size_f32(), base.axis_t().size_f32())
}

/// Runs `f` with the kernel type of `pipeline`.
macro_rules! dispatch {
    ($pipeline:expr, $k:ident => $body:expr) => {
        match $pipeline {
            Pipeline::Nearest => {
                type $k = NearestKernel;
                $body
            }
            Pipeline::Bilinear => {
                type $k = BilinearKernel;
                $body
            }
            Pipeline::Mipmapped => {
                type $k = MipmapKernel;
                $body
            }
            Pipeline::Aniso => {
                type $k = AnisoKernel;
                $body
            }
            Pipeline::Feline => {
                type $k = FelineKernel;
                $body
            }
            Pipeline::Ewa => {
                type $k = EwaKernel;
                $body
            }
        }
    };
}

/// Samples the live lanes of a quad with the sampler's pipeline (implicit LOD).
///
/// Same as [`sample_quad_with`] with `K` chosen from [`Sampler::pipeline`] on every
/// call; renderers should choose once per draw instead.
#[inline]
pub fn sample_quad<C: Counters>(
    tex: &Texture,
    sampler: &Sampler,
    q: &QuadCoords,
    mask: u8,
    counters: &mut C,
) -> [Vec4; 4] {
    dispatch!(sampler.pipeline(), K => sample_quad_with::<K, C>(tex, sampler, q, mask, counters))
}

/// One lookup at `(s, t)` with explicit gradients `ddx = d(s, t)/dx`, `ddy = d(s, t)/dy`
/// (normalized coordinates per pixel).
#[inline]
pub fn sample_grad<C: Counters>(
    tex: &Texture,
    sampler: &Sampler,
    s: f32,
    t: f32,
    ddx: [f32; 2],
    ddy: [f32; 2],
    counters: &mut C,
) -> Vec4 {
    let bs = BoundSampler::new(tex, sampler);
    counters.lookups(1);
    let fp = Footprint::Jacobian(bs.gradient_jacobian(ddx, ddy));
    dispatch!(sampler.pipeline(), K => K::sample4(&bs, Vec4::splat(s), Vec4::splat(t), &fp, 1, counters)[0])
}

/// One lookup at `(s, t)` with an explicit LOD (`lambda_base`; the sampler's bias and
/// clamps still apply; derivatives are zero, so anisotropic samplers filter
/// isotropically). Level-0 pipelines ignore the LOD, as their sampler has no mipmaps.
#[inline]
pub fn sample_lod<C: Counters>(
    tex: &Texture,
    sampler: &Sampler,
    s: f32,
    t: f32,
    lod: f32,
    counters: &mut C,
) -> Vec4 {
    counters.lookups(1);
    let fp = Footprint::Lod(lod);
    let bs = BoundSampler::new(tex, sampler);
    dispatch!(sampler.pipeline(), K => K::sample4(&bs, Vec4::splat(s), Vec4::splat(t), &fp, 1, counters)[0])
}

/// What the texture unit decides for one quad's footprint (for heatmaps and studies).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FootprintInfo {
    /// The final LOD `lambda` (bias and clamps applied) the pipeline samples at.
    pub lambda: f32,
    /// The footprint ellipse's eccentricity `major / minor` (1 when circular; `inf`
    /// for a degenerate footprint).
    pub eccentricity: f32,
    /// Isotropic probes per lookup the pipeline takes (1 for the isotropic pipelines;
    /// for EWA, 1: its texels are counted as taps).
    pub probes: u32,
}

/// The footprint decisions of `sampler`'s pipeline for quad `q` (implicit LOD).
#[must_use]
pub fn quad_footprint(tex: &Texture, sampler: &Sampler, q: &QuadCoords) -> FootprintInfo {
    use crate::lod::{anisotropy, final_lod};
    let j = quad_jacobian(tex, sampler, q);
    let e = j.ellipse();
    let eccentricity = if e.minor > 0.0 {
        e.major / e.minor
    } else if e.major > 0.0 {
        f32::INFINITY
    } else {
        1.0
    };
    let max_aniso = sampler.effective_max_anisotropy();
    let (lambda_base, probes) = match sampler.pipeline() {
        Pipeline::Nearest | Pipeline::Bilinear | Pipeline::Mipmapped => {
            (j.lambda(sampler.lod_formula), 1)
        }
        Pipeline::Aniso => {
            let a = anisotropy(&j, sampler.lod_formula, max_aniso);
            (a.lambda_base, a.probes)
        }
        Pipeline::Feline => {
            let p = crate::filter::feline_plan(&j, max_aniso);
            (p.lambda_base, p.probes)
        }
        Pipeline::Ewa => (crate::filter::ewa_plan(&j, max_aniso).lambda_base, 1),
    };
    FootprintInfo {
        lambda: final_lod(lambda_base, sampler),
        eccentricity,
        probes,
    }
}
