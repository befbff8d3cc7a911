//! Built-in primitives (plane, quad, UV sphere, cube, torus) and the model transform
//! that places them (and OBJ meshes) in the world. Transforms are baked into the vertex
//! positions: the renderer's model matrix stays the identity.
//!
//! Every primitive is counter-clockwise seen from outside (or from its front side), and
//! its texture coordinates run 0..`uv_scale` (t = 0 is texel row 0, the top of an image).

use std::f64::consts::PI;

use glam::{DMat4, DQuat, DVec3, Vec2, Vec3};
use serde::Deserialize;

use crate::scene::{Mesh, Vertex};

/// Most segments a sphere or torus may have along one direction.
pub const MAX_SEGMENTS: u32 = 4096;

/// Scale: one factor or one per axis.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(untagged, expecting = "a scale: a number or [x, y, z]")]
pub enum Scale {
    /// Same factor on every axis.
    Uniform(f64),
    /// Per-axis factors.
    Axes([f64; 3]),
}

/// Model transform: `p' = T · Rz · Ry · Rx · S · p` (scale, then rotate about x, y and z,
/// then translate).
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Transform {
    /// Translation.
    #[serde(default)]
    pub translate: [f64; 3],
    /// Rotation angles about x, y and z, degrees (applied in that order).
    #[serde(default)]
    pub rotate: [f64; 3],
    /// Scale.
    #[serde(default = "Transform::unit_scale")]
    pub scale: Scale,
}

impl Default for Transform {
    fn default() -> Self {
        Self {
            translate: [0.0; 3],
            rotate: [0.0; 3],
            scale: Self::unit_scale(),
        }
    }
}

impl Transform {
    fn unit_scale() -> Scale {
        Scale::Uniform(1.0)
    }

    /// Whether this is the identity (nothing to apply).
    #[must_use]
    pub fn is_identity(&self) -> bool {
        *self == Self::default()
    }

    /// Checks that every number is finite and every scale factor non-zero.
    ///
    /// # Errors
    /// A message naming the bad part.
    pub fn validate(&self) -> Result<(), String> {
        let scale = match self.scale {
            Scale::Uniform(s) => [s; 3],
            Scale::Axes(a) => a,
        };
        if !self.translate.iter().all(|x| x.is_finite()) {
            return Err(format!(
                "transform.translate {:?} must be finite",
                self.translate
            ));
        }
        if !self.rotate.iter().all(|x| x.is_finite()) {
            return Err(format!("transform.rotate {:?} must be finite", self.rotate));
        }
        if !scale.iter().all(|x| x.is_finite() && *x != 0.0) {
            return Err(format!(
                "transform.scale {scale:?} must be finite and non-zero"
            ));
        }
        Ok(())
    }

    /// The matrix.
    #[must_use]
    pub fn matrix(&self) -> DMat4 {
        let scale = match self.scale {
            Scale::Uniform(s) => DVec3::splat(s),
            Scale::Axes(a) => DVec3::from_array(a),
        };
        let [rx, ry, rz] = self.rotate.map(f64::to_radians);
        let rot =
            DQuat::from_rotation_z(rz) * DQuat::from_rotation_y(ry) * DQuat::from_rotation_x(rx);
        DMat4::from_scale_rotation_translation(scale, rot, DVec3::from_array(self.translate))
    }

    /// Applies the transform to every position of `mesh` (in f64, rounded to f32). A
    /// mirroring transform (negative determinant) also reverses the triangles so that
    /// front faces stay counter-clockwise.
    pub fn apply(&self, mesh: &mut Mesh) {
        if self.is_identity() {
            return;
        }
        let m = self.matrix();
        for v in &mut mesh.vertices {
            v.position = m.transform_point3(v.position.as_dvec3()).as_vec3();
        }
        if m.determinant() < 0.0 {
            for t in mesh.indices.chunks_exact_mut(3) {
                t.swap(1, 2);
            }
        }
    }
}

fn default_uv_scale() -> [f32; 2] {
    [1.0, 1.0]
}

/// A ground plane in y = 0, centred at the origin, facing +y; t grows toward -z.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlaneSpec {
    /// Extent in x and z.
    #[serde(default = "PlaneSpec::default_size")]
    pub size: [f32; 2],
    /// Texture repeats across the plane, in s and t.
    #[serde(default = "default_uv_scale")]
    pub uv_scale: [f32; 2],
}

/// A rectangle in z = 0, centred at the origin, facing +z; t = 0 along its top edge.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QuadSpec {
    /// Extent in x and y.
    #[serde(default = "PlaneSpec::default_size")]
    pub size: [f32; 2],
    /// Texture repeats, in s and t.
    #[serde(default = "default_uv_scale")]
    pub uv_scale: [f32; 2],
}

/// A UV sphere around the origin (the peer sphere's layout: poles on the y axis, seam
/// column duplicated, `s` around, `t` from the north pole).
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SphereSpec {
    /// Radius.
    #[serde(default = "one")]
    pub radius: f64,
    /// Segments around the y axis (≥ 3).
    #[serde(default = "SphereSpec::default_slices")]
    pub slices: u32,
    /// Segments from pole to pole (≥ 2).
    #[serde(default = "SphereSpec::default_stacks")]
    pub stacks: u32,
    /// Texture repeats around and from pole to pole.
    #[serde(default = "default_uv_scale")]
    pub uv_scale: [f32; 2],
}

/// An axis-aligned cube centred at the origin; every face carries one texture copy
/// (times `uv_scale`), upright for the side faces.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CubeSpec {
    /// Edge length.
    #[serde(default = "one")]
    pub size: f64,
    /// Texture repeats per face.
    #[serde(default = "default_uv_scale")]
    pub uv_scale: [f32; 2],
}

/// A torus around the y axis.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TorusSpec {
    /// Distance from the centre to the middle of the tube.
    #[serde(default = "one")]
    pub major_radius: f64,
    /// Tube radius.
    #[serde(default = "TorusSpec::default_minor")]
    pub minor_radius: f64,
    /// Segments around the y axis (≥ 3).
    #[serde(default = "TorusSpec::default_rings")]
    pub rings: u32,
    /// Segments around the tube (≥ 3).
    #[serde(default = "TorusSpec::default_sides")]
    pub sides: u32,
    /// Texture repeats around the y axis and around the tube.
    #[serde(default = "default_uv_scale")]
    pub uv_scale: [f32; 2],
}

fn one() -> f64 {
    1.0
}

impl PlaneSpec {
    fn default_size() -> [f32; 2] {
        [2.0, 2.0]
    }
}

impl SphereSpec {
    fn default_slices() -> u32 {
        64
    }
    fn default_stacks() -> u32 {
        32
    }
}

impl TorusSpec {
    fn default_minor() -> f64 {
        0.25
    }
    fn default_rings() -> u32 {
        64
    }
    fn default_sides() -> u32 {
        24
    }
}

fn positive(name: &str, v: f64) -> Result<(), String> {
    if v > 0.0 && v.is_finite() {
        Ok(())
    } else {
        Err(format!("{name} = {v} must be a finite number > 0"))
    }
}

fn finite_uv(uv: [f32; 2]) -> Result<(), String> {
    if uv.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(format!("uv_scale {uv:?} must be finite"))
    }
}

fn segments(name: &str, v: u32, min: u32) -> Result<(), String> {
    if (min..=MAX_SEGMENTS).contains(&v) {
        Ok(())
    } else {
        Err(format!(
            "{name} = {v} must be between {min} and {MAX_SEGMENTS}"
        ))
    }
}

/// A primitive with its parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Primitive {
    /// Ground plane.
    Plane(PlaneSpec),
    /// Upright rectangle.
    Quad(QuadSpec),
    /// UV sphere.
    Sphere(SphereSpec),
    /// Cube.
    Cube(CubeSpec),
    /// Torus.
    Torus(TorusSpec),
}

impl Primitive {
    /// The primitive's name as written in scene files.
    #[must_use]
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Plane(_) => "plane",
            Self::Quad(_) => "quad",
            Self::Sphere(_) => "sphere",
            Self::Cube(_) => "cube",
            Self::Torus(_) => "torus",
        }
    }

    /// Checks the parameters.
    ///
    /// # Errors
    /// A message naming the bad parameter and its range.
    pub fn validate(&self) -> Result<(), String> {
        match self {
            Self::Plane(PlaneSpec { size, uv_scale }) | Self::Quad(QuadSpec { size, uv_scale }) => {
                positive("size[0]", f64::from(size[0]))?;
                positive("size[1]", f64::from(size[1]))?;
                finite_uv(*uv_scale)
            }
            Self::Sphere(s) => {
                positive("radius", s.radius)?;
                segments("slices", s.slices, 3)?;
                segments("stacks", s.stacks, 2)?;
                finite_uv(s.uv_scale)
            }
            Self::Cube(c) => {
                positive("size", c.size)?;
                finite_uv(c.uv_scale)
            }
            Self::Torus(t) => {
                positive("major_radius", t.major_radius)?;
                positive("minor_radius", t.minor_radius)?;
                segments("rings", t.rings, 3)?;
                segments("sides", t.sides, 3)?;
                finite_uv(t.uv_scale)
            }
        }
    }

    /// The mesh (material 0), named `name`. Call [`Primitive::validate`] first: segment
    /// counts outside the checked range make huge meshes.
    #[must_use]
    pub fn mesh(&self, name: &str) -> Mesh {
        let (vertices, indices) = match *self {
            Self::Plane(p) => plane(p),
            Self::Quad(q) => quad(q),
            Self::Sphere(s) => uv_sphere(
                s.radius,
                s.slices,
                s.stacks,
                f64::from(s.uv_scale[0]),
                f64::from(s.uv_scale[1]),
            ),
            Self::Cube(c) => cube(c),
            Self::Torus(t) => torus(t),
        };
        Mesh {
            name: name.to_string(),
            vertices,
            indices,
            material: 0,
        }
    }
}

fn vertex(p: Vec3, u: f32, v: f32) -> Vertex {
    Vertex {
        position: p,
        uv: Vec2::new(u, v),
    }
}

fn plane(p: PlaneSpec) -> (Vec<Vertex>, Vec<u32>) {
    let (hx, hz) = (p.size[0] * 0.5, p.size[1] * 0.5);
    let [su, sv] = p.uv_scale;
    (
        vec![
            vertex(Vec3::new(-hx, 0.0, hz), 0.0, 0.0),
            vertex(Vec3::new(hx, 0.0, hz), su, 0.0),
            vertex(Vec3::new(hx, 0.0, -hz), su, sv),
            vertex(Vec3::new(-hx, 0.0, -hz), 0.0, sv),
        ],
        vec![0, 1, 2, 0, 2, 3],
    )
}

fn quad(q: QuadSpec) -> (Vec<Vertex>, Vec<u32>) {
    let (hx, hy) = (q.size[0] * 0.5, q.size[1] * 0.5);
    let [su, sv] = q.uv_scale;
    (
        vec![
            vertex(Vec3::new(-hx, -hy, 0.0), 0.0, sv),
            vertex(Vec3::new(hx, -hy, 0.0), su, sv),
            vertex(Vec3::new(hx, hy, 0.0), su, 0.0),
            vertex(Vec3::new(-hx, hy, 0.0), 0.0, 0.0),
        ],
        vec![0, 1, 2, 0, 2, 3],
    )
}

/// The peer's sphere construction, generalised: a `(slices + 1) x (stacks + 1)` vertex
/// grid (seam column and pole rows duplicated), vertex `(i, j)` at index
/// `j (slices + 1) + i`, positions computed in f64 and rounded to f32;
/// `s = u_repeat · i / slices`, `t = v_repeat · j / stacks`. The triangles at the poles
/// that would be degenerate are left out.
#[must_use]
pub fn uv_sphere(
    radius: f64,
    slices: u32,
    stacks: u32,
    u_repeat: f64,
    v_repeat: f64,
) -> (Vec<Vertex>, Vec<u32>) {
    let mut vertices = Vec::with_capacity(((slices + 1) * (stacks + 1)) as usize);
    for j in 0..=stacks {
        // Same operation order as the peer's Python: math.pi * j / stacks.
        let theta = PI * f64::from(j) / f64::from(stacks);
        for i in 0..=slices {
            let phi = 2.0 * PI * f64::from(i) / f64::from(slices);
            let x = -radius * theta.sin() * phi.sin();
            let y = radius * theta.cos();
            let z = -radius * theta.sin() * phi.cos();
            let u = u_repeat * f64::from(i) / f64::from(slices);
            let v = v_repeat * f64::from(j) / f64::from(stacks);
            vertices.push(Vertex {
                position: Vec3::new(x as f32, y as f32, z as f32),
                uv: Vec2::new(u as f32, v as f32),
            });
        }
    }
    let vid = |i: u32, j: u32| j * (slices + 1) + i;
    let mut indices = Vec::with_capacity((slices * (2 * stacks - 2) * 3) as usize);
    for j in 0..stacks {
        for i in 0..slices {
            let (a, b, c, d) = (vid(i, j), vid(i, j + 1), vid(i + 1, j + 1), vid(i + 1, j));
            if j != stacks - 1 {
                // (a,b,c) is degenerate at the south pole
                indices.extend_from_slice(&[a, b, c]);
            }
            if j != 0 {
                // (a,c,d) is degenerate at the north pole
                indices.extend_from_slice(&[a, c, d]);
            }
        }
    }
    (vertices, indices)
}

fn cube(c: CubeSpec) -> (Vec<Vertex>, Vec<u32>) {
    let h = c.size * 0.5;
    let [su, sv] = c.uv_scale;
    // (outward normal, up); right = up × normal, so right × up = normal.
    let faces = [
        (DVec3::X, DVec3::Y),
        (DVec3::NEG_X, DVec3::Y),
        (DVec3::Z, DVec3::Y),
        (DVec3::NEG_Z, DVec3::Y),
        (DVec3::Y, DVec3::NEG_Z),
        (DVec3::NEG_Y, DVec3::Z),
    ];
    let mut vertices = Vec::with_capacity(24);
    let mut indices = Vec::with_capacity(36);
    for (n, up) in faces {
        let r = up.cross(n);
        let base = vertices.len() as u32;
        for (dr, du, s, t) in [
            (-1.0, -1.0, 0.0, sv),
            (1.0, -1.0, su, sv),
            (1.0, 1.0, su, 0.0),
            (-1.0, 1.0, 0.0, 0.0),
        ] {
            let p = (n + r * dr + up * du) * h;
            vertices.push(vertex(p.as_vec3(), s, t));
        }
        indices.extend_from_slice(&[base, base + 1, base + 2, base, base + 2, base + 3]);
    }
    (vertices, indices)
}

fn torus(t: TorusSpec) -> (Vec<Vertex>, Vec<u32>) {
    let (rings, sides) = (t.rings, t.sides);
    let mut vertices = Vec::with_capacity(((rings + 1) * (sides + 1)) as usize);
    // Same parametrisation as the sphere: i around the y axis, j around the tube from
    // its top, so the triangle order below is counter-clockwise from outside.
    for j in 0..=sides {
        let theta = 2.0 * PI * f64::from(j) / f64::from(sides);
        for i in 0..=rings {
            let phi = 2.0 * PI * f64::from(i) / f64::from(rings);
            let dir = DVec3::new(-phi.sin(), 0.0, -phi.cos());
            let p = dir * t.major_radius
                + (dir * theta.sin() + DVec3::Y * theta.cos()) * t.minor_radius;
            let u = f64::from(t.uv_scale[0]) * f64::from(i) / f64::from(rings);
            let v = f64::from(t.uv_scale[1]) * f64::from(j) / f64::from(sides);
            vertices.push(vertex(p.as_vec3(), u as f32, v as f32));
        }
    }
    let vid = |i: u32, j: u32| j * (rings + 1) + i;
    let mut indices = Vec::with_capacity((rings * sides * 6) as usize);
    for j in 0..sides {
        for i in 0..rings {
            let (a, b, c, d) = (vid(i, j), vid(i, j + 1), vid(i + 1, j + 1), vid(i + 1, j));
            indices.extend_from_slice(&[a, b, c, a, c, d]);
        }
    }
    (vertices, indices)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    /// Every triangle's normal points away from `inside(centroid)`.
    fn assert_outward(m: &Mesh, inside: impl Fn(DVec3) -> DVec3) {
        for (k, [a, b, c]) in m.triangles().enumerate() {
            let p = |i: u32| m.vertices[i as usize].position.as_dvec3();
            let (a, b, c) = (p(a), p(b), p(c));
            let n = (b - a).cross(c - a);
            assert!(n.length() > 0.0, "{}: triangle {k} degenerate", m.name);
            let centroid = (a + b + c) / 3.0;
            assert!(
                n.dot(centroid - inside(centroid)) > 0.0,
                "{}: triangle {k} not counter-clockwise from outside",
                m.name
            );
        }
        assert!(m.validate(Path::new("")).is_ok());
    }

    #[test]
    fn closed_primitives_face_outward() {
        let sphere = Primitive::Sphere(SphereSpec {
            radius: 2.0,
            slices: 12,
            stacks: 7,
            uv_scale: [1.0, 1.0],
        });
        let m = sphere.mesh("s");
        assert_eq!(m.vertices.len(), 13 * 8);
        assert_eq!(m.triangle_count(), 12 * (2 * 7 - 2));
        assert!(m
            .vertices
            .iter()
            .all(|v| (v.position.length() - 2.0).abs() < 1e-5));
        assert_outward(&m, |_| DVec3::ZERO);

        let cube = Primitive::Cube(CubeSpec {
            size: 3.0,
            uv_scale: [1.0, 1.0],
        })
        .mesh("c");
        assert_eq!((cube.vertices.len(), cube.triangle_count()), (24, 12));
        assert!(cube
            .vertices
            .iter()
            .all(|v| v.position.abs().max_element() == 1.5));
        assert_outward(&cube, |_| DVec3::ZERO);

        let spec = TorusSpec {
            major_radius: 2.0,
            minor_radius: 0.5,
            rings: 16,
            sides: 8,
            uv_scale: [4.0, 1.0],
        };
        let torus = Primitive::Torus(spec).mesh("t");
        assert_eq!(torus.triangle_count(), 16 * 8 * 2);
        // The inside of the tube: the closest point of the major circle.
        assert_outward(&torus, |c| {
            let h = DVec3::new(c.x, 0.0, c.z).normalize();
            h * 2.0
        });
        let max_u = torus.vertices.iter().map(|v| v.uv.x).fold(0.0, f32::max);
        assert_eq!(max_u, 4.0);
    }

    #[test]
    fn flat_primitives_face_their_side() {
        let p = Primitive::Plane(PlaneSpec {
            size: [4.0, 6.0],
            uv_scale: [2.0, 3.0],
        })
        .mesh("p");
        assert_outward(&p, |c| c - DVec3::Y);
        assert_eq!(p.vertices[2].uv, Vec2::new(2.0, 3.0));
        let q = Primitive::Quad(QuadSpec {
            size: [1.0, 1.0],
            uv_scale: [1.0, 1.0],
        })
        .mesh("q");
        assert_outward(&q, |c| c - DVec3::Z);
        // t = 0 along the top edge.
        assert!(q
            .vertices
            .iter()
            .all(|v| (v.uv.y == 0.0) == (v.position.y > 0.0)));
    }

    #[test]
    fn transform_order_and_mirroring() {
        let t = Transform {
            translate: [1.0, 2.0, 3.0],
            rotate: [0.0, 90.0, 0.0],
            scale: Scale::Uniform(2.0),
        };
        // x axis: scaled to 2, rotated about y to -z, then moved.
        let p = t.matrix().transform_point3(DVec3::X);
        assert!((p - DVec3::new(1.0, 2.0, 1.0)).length() < 1e-12, "{p}");
        let mut cube = Primitive::Cube(CubeSpec {
            size: 1.0,
            uv_scale: [1.0, 1.0],
        })
        .mesh("c");
        let mirror = Transform {
            scale: Scale::Axes([-1.0, 1.0, 1.0]),
            ..Transform::default()
        };
        mirror.apply(&mut cube);
        assert_outward(&cube, |_| DVec3::ZERO);
        assert!(Transform {
            scale: Scale::Uniform(0.0),
            ..Transform::default()
        }
        .validate()
        .is_err());
        let e = Transform {
            rotate: [f64::NAN, 0.0, 0.0],
            ..Transform::default()
        }
        .validate()
        .unwrap_err();
        assert!(e.contains("rotate"), "{e}");
    }

    #[test]
    fn parameters_are_validated() {
        let bad = [
            Primitive::Sphere(SphereSpec {
                radius: 1.0,
                slices: 2,
                stacks: 8,
                uv_scale: [1.0, 1.0],
            }),
            Primitive::Sphere(SphereSpec {
                radius: 1.0,
                slices: 8,
                stacks: 100_000,
                uv_scale: [1.0, 1.0],
            }),
            Primitive::Torus(TorusSpec {
                major_radius: 1.0,
                minor_radius: -0.1,
                rings: 8,
                sides: 8,
                uv_scale: [1.0, 1.0],
            }),
            Primitive::Plane(PlaneSpec {
                size: [0.0, 1.0],
                uv_scale: [1.0, 1.0],
            }),
            Primitive::Cube(CubeSpec {
                size: 1.0,
                uv_scale: [f32::NAN, 1.0],
            }),
        ];
        for p in bad {
            assert!(p.validate().is_err(), "{p:?}");
        }
    }
}
