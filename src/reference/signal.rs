//! The texture as a continuous signal: what the reference integrates.
//!
//! * A texture that is constant over aligned `k x k` texel blocks (`k ≥ 2`,
//!   dividing both sides; the peer checker has `k = 16`) is piecewise constant:
//!   its continuous signal is the nearest texel of level 0 at continuous `uv`,
//!   under the material's wrap mode. Its integral over any polygon in texture
//!   space is computed exactly, by clipping the polygon against the block grid.
//! * A procedural texture (the zone plate, stripes, curves, a checker whose squares
//!   do not fall on texel blocks) is its function ([`Procedural::eval`]) at `uv`
//!   mapped into `[0, 1]²` by the wrap mode in continuous coordinates: the signal the
//!   texture's texels sample, not their reconstruction. It can only be point-sampled.
//! * Any other texture is reconstructed at magnification only: bilinear on
//!   level 0 with exact (`f64`) weights. It can only be point-sampled.
//!
//! [`Signal`] is the one place that decides how `uv` becomes a colour.

use std::sync::Arc;

use glam::{DVec2, DVec4};
use scenes::Procedural;
use texunit::address::{wrap, BORDER};
use texunit::format::srgb_to_linear;
use texunit::{BorderColor, Format, Texture, Wrap};

/// Most grid cells one exact polygon integral may visit (the cells the
/// polygon touches, row by row, not its bounding box); bigger footprints are
/// point-sampled by the caller.
pub const MAX_CELLS: i64 = 512;

#[derive(Clone, Debug, PartialEq)]
enum Kind {
    /// Piecewise constant over `k x k` blocks.
    Cells(u32),
    /// Bilinear reconstruction of level 0.
    Bilinear,
    /// The procedural function the texture was sampled from (`srgb`: its RGB is
    /// sRGB-encoded, as the texture's format says, and is decoded to linear).
    Procedural { f: Box<Procedural>, srgb: bool },
}

/// A material's texture as a function of continuous `uv`.
#[derive(Clone, Debug)]
pub struct Signal {
    tex: Arc<Texture>,
    wrap: Wrap,
    border: DVec4,
    kind: Kind,
    /// Grid cells (blocks, or texels for bilinear) per unit of `uv`.
    scale: DVec2,
}

/// A convex polygon with room for a quad clipped by four half-planes.
#[derive(Clone, Copy, Debug)]
struct Poly {
    v: [DVec2; 12],
    n: usize,
}

impl Poly {
    fn area2(&self) -> f64 {
        let mut a = 0.0;
        for i in 0..self.n {
            let (p, q) = (self.v[i], self.v[(i + 1) % self.n]);
            a += p.x * q.y - q.x * p.y;
        }
        a
    }

    /// Twice the area times the centroid (so the centroid is this / area2).
    fn moment2(&self) -> DVec2 {
        let mut m = DVec2::ZERO;
        for i in 0..self.n {
            let (p, q) = (self.v[i], self.v[(i + 1) % self.n]);
            m += (p + q) * (p.x * q.y - q.x * p.y);
        }
        m / 3.0
    }

    /// Keeps the part with `s·coord(axis) ≥ s·c`.
    fn clip(&self, axis: usize, c: f64, s: f64) -> Poly {
        let mut out = Poly {
            v: [DVec2::ZERO; 12],
            n: 0,
        };
        for i in 0..self.n {
            let (p, q) = (self.v[i], self.v[(i + 1) % self.n]);
            let (dp, dq) = (s * (p[axis] - c), s * (q[axis] - c));
            if dp >= 0.0 && out.n < 12 {
                out.v[out.n] = p;
                out.n += 1;
            }
            if (dp >= 0.0) != (dq >= 0.0) && out.n < 12 {
                let t = dp / (dp - dq);
                let mut x = p + (q - p) * t;
                x[axis] = c;
                out.v[out.n] = x;
                out.n += 1;
            }
        }
        out
    }

    fn span(&self, axis: usize) -> (f64, f64) {
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for p in &self.v[..self.n] {
            lo = lo.min(p[axis]);
            hi = hi.max(p[axis]);
        }
        (lo, hi)
    }
}

fn block_size(tex: &Texture) -> Option<u32> {
    let l = tex.base();
    let (w, h) = (l.width(), l.height());
    [64u32, 32, 16, 8, 4, 2].into_iter().find(|&k| {
        w % k == 0
            && h % k == 0
            && (0..h).all(|y| {
                (0..w).all(|x| l.texel_linear(x, y) == l.texel_linear(x - x % k, y - y % k))
            })
    })
}

impl Signal {
    /// The signal of `tex` sampled with `wrap` (border colour transparent black,
    /// the samplers' default).
    #[must_use]
    pub fn new(tex: Arc<Texture>, wrap: Wrap) -> Self {
        Self::of_material(tex, wrap, None)
    }

    /// The signal of a material whose texture `tex` was sampled from the procedural
    /// function `f` (when it has one): the function itself, except a checker whose
    /// texture is constant over texel blocks, which keeps the exact block integrals
    /// (the block grid is then the checker's own square grid).
    #[must_use]
    pub fn of_material(tex: Arc<Texture>, wrap: Wrap, f: Option<&Procedural>) -> Self {
        let kind = match (f, block_size(&tex)) {
            (Some(Procedural::Checker(_)) | None, Some(k)) => Kind::Cells(k),
            (Some(f), _) => Kind::Procedural {
                f: Box::new(f.clone()),
                srgb: tex.format() == Format::Rgba8Srgb,
            },
            (None, None) => Kind::Bilinear,
        };
        Self::of_kind(tex, wrap, kind)
    }

    fn of_kind(tex: Arc<Texture>, wrap: Wrap, kind: Kind) -> Self {
        let k = match kind {
            Kind::Cells(k) => f64::from(k),
            Kind::Bilinear | Kind::Procedural { .. } => 1.0,
        };
        let scale = DVec2::new(f64::from(tex.width()) / k, f64::from(tex.height()) / k);
        let b = BorderColor::default().rgba();
        Self {
            tex,
            wrap,
            border: DVec4::new(b[0].into(), b[1].into(), b[2].into(), b[3].into()),
            kind,
            scale,
        }
    }

    /// Whether [`Signal::integrate`] can integrate exactly.
    #[must_use]
    pub fn piecewise_constant(&self) -> bool {
        matches!(self.kind, Kind::Cells(_))
    }

    /// Grid cells per unit of `uv` (blocks for piecewise-constant textures,
    /// texels otherwise): the unit footprints are measured in.
    #[must_use]
    pub fn cells_per_uv(&self) -> DVec2 {
        self.scale
    }

    /// Level-0 texel `(x, y)` after wrapping (border colour outside).
    fn texel(&self, x: i64, y: i64) -> DVec4 {
        let (w, h) = (self.tex.width(), self.tex.height());
        let (xx, yy) = (wrap(self.wrap, x, w), wrap(self.wrap, y, h));
        if xx == BORDER || yy == BORDER || xx >= w || yy >= h {
            return self.border;
        }
        self.tex.base().texel_linear(xx, yy).as_dvec4()
    }

    /// Colour of grid cell `(i, j)` of a piecewise-constant texture.
    fn cell(&self, i: i64, j: i64, k: u32) -> DVec4 {
        let k = i64::from(k);
        self.texel(i.saturating_mul(k), j.saturating_mul(k))
    }

    /// The signal at `uv` (linear RGBA).
    #[must_use]
    pub fn eval(&self, uv: DVec2) -> DVec4 {
        if !uv.is_finite() {
            return DVec4::ZERO;
        }
        let (w, h) = (f64::from(self.tex.width()), f64::from(self.tex.height()));
        match &self.kind {
            Kind::Procedural { f, srgb } => {
                let (Some(s), Some(t)) = (
                    continuous_wrap(self.wrap, uv.x, w),
                    continuous_wrap(self.wrap, uv.y, h),
                ) else {
                    return self.border;
                };
                let c = f.eval(s, t).map(f64::from);
                if *srgb {
                    DVec4::new(
                        srgb_to_linear(c[0]),
                        srgb_to_linear(c[1]),
                        srgb_to_linear(c[2]),
                        c[3],
                    )
                } else {
                    DVec4::from_array(c)
                }
            }
            Kind::Cells(_) => {
                let (x, y) = ((uv.x * w).floor(), (uv.y * h).floor());
                self.texel(sat(x), sat(y))
            }
            Kind::Bilinear => {
                let (x, y) = (uv.x * w - 0.5, uv.y * h - 0.5);
                let (x0, y0) = (x.floor(), y.floor());
                let (a, b) = (x - x0, y - y0);
                let (i, j) = (sat(x0), sat(y0));
                let t = |di: i64, dj: i64| self.texel(i.saturating_add(di), j.saturating_add(dj));
                (t(0, 0) * (1.0 - a) + t(1, 0) * a) * (1.0 - b)
                    + (t(0, 1) * (1.0 - a) + t(1, 1) * a) * b
            }
        }
    }

    /// The average of the signal over the quadrilateral `q` (texture coordinates,
    /// convex, either orientation), exactly. `None` when the texture is not
    /// piecewise constant or the quad touches more than [`MAX_CELLS`] cells.
    #[must_use]
    pub fn integrate(&self, q: &[DVec2; 4]) -> Option<DVec4> {
        let mut acc = DVec4::ZERO;
        self.pieces(q, |c, frac, _| acc += c * frac).then_some(acc)
    }

    /// Splits the quadrilateral `q` into its pieces of constant colour and calls
    /// `f(colour, share of the quad's area, centroid in uv)` for each; returns
    /// `false` (having called `f` for nothing) when [`Signal::integrate`] would
    /// return `None`.
    pub fn pieces(&self, q: &[DVec2; 4], mut f: impl FnMut(DVec4, f64, DVec2)) -> bool {
        let Kind::Cells(k) = self.kind else {
            return false;
        };

        let mut p = Poly {
            v: [DVec2::ZERO; 12],
            n: 4,
        };
        for (d, s) in p.v.iter_mut().zip(q) {
            *d = *s * self.scale;
        }
        let (x0, x1) = p.span(0);
        let (y0, y1) = p.span(1);
        if !(x0.is_finite() && x1.is_finite() && y0.is_finite() && y1.is_finite()) {
            return false;
        }
        let (i0, i1) = (x0.floor(), x1.ceil().max(x0.floor() + 1.0));
        let (j0, j1) = (y0.floor(), y1.ceil().max(y0.floor() + 1.0));
        if j1 - j0 > MAX_CELLS as f64 || i1 - i0 > MAX_CELLS as f64 {
            return false;
        }
        let (i0, i1, j0, j1) = (sat(i0), sat(i1), sat(j0), sat(j1));
        let centre = (q[0] + q[1] + q[2] + q[3]) / 4.0;
        if i1 - i0 == 1 && j1 - j0 == 1 {
            f(self.cell(i0, j0, k), 1.0, centre);
            return true;
        }
        let total = p.area2();
        if total.abs() < 1e-300 {
            return false;
        }
        // First pass: count the cells (bounded work), then integrate.
        let mut visited = 0;
        for j in j0..j1 {
            let row = p.clip(1, j as f64, 1.0).clip(1, (j + 1) as f64, -1.0);
            if row.n < 3 {
                continue;
            }
            let (rx0, rx1) = row.span(0);
            visited += sat(rx1.ceil()).min(i1) - sat(rx0.floor()).max(i0);
            if visited > MAX_CELLS {
                return false;
            }
        }
        for j in j0..j1 {
            let row = p.clip(1, j as f64, 1.0).clip(1, (j + 1) as f64, -1.0);
            if row.n < 3 {
                continue;
            }
            let (rx0, rx1) = row.span(0);
            for i in sat(rx0.floor()).max(i0)..sat(rx1.ceil()).min(i1) {
                let c = row.clip(0, i as f64, 1.0).clip(0, (i + 1) as f64, -1.0);
                if c.n >= 3 {
                    let a = c.area2();
                    if a != 0.0 {
                        f(self.cell(i, j, k), a / total, c.moment2() / a / self.scale);
                    }
                }
            }
        }
        true
    }
}

/// Texture coordinate `c` on an axis of `n` texels mapped into `[0, 1]` by `mode`,
/// continuously (`Repeat`: the fraction; mirrored modes: the triangle wave; clamps: to
/// the edge texels' centres, where a texture's clamp stops changing); `None` outside
/// the texture for `ClampToBorder`.
fn continuous_wrap(mode: Wrap, c: f64, n: f64) -> Option<f64> {
    let (lo, hi) = (0.5 / n, 1.0 - 0.5 / n);
    let mirror = |c: f64| {
        let m = c.rem_euclid(2.0);
        if m > 1.0 {
            2.0 - m
        } else {
            m
        }
    };
    match mode {
        Wrap::Repeat => Some(c.rem_euclid(1.0)),
        Wrap::MirroredRepeat => Some(mirror(c)),
        Wrap::ClampToEdge => Some(c.clamp(lo, hi)),
        Wrap::ClampToBorder => (0.0..=1.0).contains(&c).then_some(c),
        Wrap::MirrorClampToEdge => Some(c.abs().clamp(lo, hi)),
    }
}

/// Saturating float → integer (NaN → 0).
#[allow(clippy::cast_possible_truncation)]
fn sat(x: f64) -> i64 {
    x as i64
}

#[cfg(test)]
mod tests {
    use super::*;

    fn checker() -> Signal {
        Signal::new(Arc::new(scenes::checker_texture()), Wrap::Repeat)
    }

    #[test]
    fn the_checker_is_piecewise_constant_in_16_texel_blocks() {
        let s = checker();
        assert!(s.piecewise_constant());
        assert_eq!(s.cells_per_uv(), DVec2::splat(64.0));
        let t = scenes::checker_texture();
        // Point values are the nearest texel, with repeat wrap.
        let px = |x: u32, y: u32| t.base().texel_linear(x, y).as_dvec4();
        assert_eq!(s.eval(DVec2::new(16.5 / 1024.0, 0.2 / 1024.0)), px(16, 0));
        assert_eq!(
            s.eval(DVec2::new(-0.5 / 1024.0, 3.0 + 40.5 / 1024.0)),
            px(1023, 40)
        );
    }

    #[test]
    fn exact_integrals_over_quads() {
        let s = checker();
        // One block in uv; a quad exactly on one block gives its colour.
        let c = 1.0 / 64.0;
        let q = [
            DVec2::ZERO,
            DVec2::new(c, 0.0),
            DVec2::new(c, c),
            DVec2::new(0.0, c),
        ];
        assert_eq!(s.integrate(&q), Some(DVec4::ONE));
        // Two blocks side by side (white, red), clockwise order: the mean.
        let q2 = [
            DVec2::ZERO,
            DVec2::new(0.0, c),
            DVec2::new(2.0 * c, c),
            DVec2::new(2.0 * c, 0.0),
        ];
        let red = DVec4::new(230.0, 25.0, 75.0, 255.0) / 255.0;
        let m = s.integrate(&q2).unwrap();
        assert!(
            (m - (DVec4::ONE + red) / 2.0).abs().max_element() < 1e-6,
            "{m}"
        );
        // A triangle-like sliver (degenerate quad with a repeated vertex) across a
        // block corner: area-weighted by hand. The square [0.5c, 1.5c]² covers
        // blocks (0,0) white, (1,0) red, (0,1) red, (1,1) white a quarter each.
        let h = c / 2.0;
        let sq = [
            DVec2::splat(h),
            DVec2::new(3.0 * h, h),
            DVec2::splat(3.0 * h),
            DVec2::new(h, 3.0 * h),
        ];
        let m = s.integrate(&sq).unwrap();
        assert!(
            (m - (DVec4::ONE + red) / 2.0).abs().max_element() < 1e-6,
            "{m}"
        );
        // Pieces: shares sum to 1, centroids are the blocks' centres here.
        let mut pieces = Vec::new();
        assert!(s.pieces(&sq, |col, frac, cen| pieces.push((col, frac, cen))));
        assert_eq!(pieces.len(), 4);
        assert!((pieces.iter().map(|p| p.1).sum::<f64>() - 1.0).abs() < 1e-12);
        let first = pieces.iter().find(|p| p.2.x < c && p.2.y < c).unwrap();
        assert!((first.2 - DVec2::splat(0.75 * c)).abs().max_element() < 1e-12);
        // Too big a footprint is refused (here 64 x 576 cells).
        let big = [
            DVec2::ZERO,
            DVec2::new(1.0, 0.0),
            DVec2::new(1.0, 9.0),
            DVec2::new(0.0, 9.0),
        ];
        assert_eq!(s.integrate(&big), None);
    }

    #[test]
    fn non_blocky_textures_reconstruct_bilinearly() {
        let t = Texture::from_fn(2, 1, |x, _| [if x == 0 { 0 } else { 255 }, 0, 0, 255]).unwrap();
        let s = Signal::new(Arc::new(t), Wrap::ClampToEdge);
        assert!(!s.piecewise_constant());
        // Texel centres at u = 0.25 and 0.75; halfway between: 0.5.
        let v = s.eval(DVec2::new(0.5, 0.5));
        assert!((v.x - 0.5).abs() < 1e-12 && (v.w - 1.0).abs() < 1e-12);
        assert!((s.eval(DVec2::new(0.625, 0.5)).x - 0.75).abs() < 1e-12);
    }

    fn zone_plate() -> Procedural {
        match scenes::builtin("zoneplate", 64, 36)
            .unwrap()
            .materials
            .first()
            .and_then(|m| m.procedural.clone())
        {
            Some(p @ Procedural::ZonePlate(_)) => p,
            other => panic!("the zoneplate scene's material is {other:?}"),
        }
    }

    #[test]
    fn procedural_textures_are_their_function_under_the_wrap() {
        let f = zone_plate();
        let tex = Arc::new(f.texture(256, 256).unwrap());
        let s = Signal::of_material(tex.clone(), Wrap::Repeat, Some(&f));
        assert!(!s.piecewise_constant());
        assert_eq!(s.integrate(&[DVec2::ZERO; 4]), None);
        let want = |u: f64, v: f64| DVec4::from_array(f.eval(u, v).map(f64::from));
        for (u, v) in [(0.1, 0.2), (0.5, 0.5), (0.9731, 0.0042)] {
            let uv = DVec2::new(u, v);
            assert_eq!(s.eval(uv), want(u, v));
            // Repeat: one period further is the same point of the function.
            assert_eq!(s.eval(uv + DVec2::new(3.0, -2.0)), s.eval(uv));
        }
        // The function differs from the texture's bilinear reconstruction between
        // texel centres (that is the point of using it).
        let bilinear = Signal::new(tex.clone(), Wrap::Repeat);
        let uv = DVec2::new(0.4013, 0.1177);
        assert!((s.eval(uv) - bilinear.eval(uv)).abs().max_element() > 1e-6);
        // Mirrored repeat reflects; clamp to border is the border outside [0, 1];
        // clamp to edge stops at the edge texels' centres.
        let m = Signal::of_material(tex.clone(), Wrap::MirroredRepeat, Some(&f));
        assert_eq!(m.eval(DVec2::new(1.25, 0.3)), want(0.75, 0.3));
        let b = Signal::of_material(tex.clone(), Wrap::ClampToBorder, Some(&f));
        assert_eq!(b.eval(DVec2::new(-0.01, 0.3)), DVec4::ZERO);
        assert_eq!(b.eval(DVec2::new(0.3, 0.3)), want(0.3, 0.3));
        let e = Signal::of_material(tex, Wrap::ClampToEdge, Some(&f));
        assert_eq!(e.eval(DVec2::new(7.0, 0.3)), want(1.0 - 0.5 / 256.0, 0.3));
    }

    #[test]
    fn srgb_procedural_textures_decode_the_function() {
        let f = zone_plate();
        let t = f.texture(32, 32).unwrap();
        let bytes = t.base().bytes().unwrap().to_vec();
        let srgb = Arc::new(Texture::from_rgba8_as(32, 32, bytes, Format::Rgba8Srgb).unwrap());
        let s = Signal::of_material(srgb, Wrap::Repeat, Some(&f));
        let c = f.eval(0.3, 0.6).map(f64::from);
        let v = s.eval(DVec2::new(0.3, 0.6));
        assert_eq!(v.x, srgb_to_linear(c[0]));
        assert_eq!(v.w, c[3]);
    }

    #[test]
    fn the_peer_checker_keeps_its_exact_block_integrals() {
        let scene = scenes::builtin("plane", 64, 36).unwrap();
        let m = &scene.materials[0];
        assert!(m.procedural.is_some());
        let s = Signal::of_material(m.texture.clone(), m.wrap, m.procedural.as_ref());
        assert!(s.piecewise_constant());
        assert_eq!(s.cells_per_uv(), DVec2::splat(64.0));
    }
}
