//! Procedural shapes with exact analytic normals, counter-clockwise seen from outside.
//!
//! Tessellation counts are clamped to a sane minimum (below it the shape degenerates) and to
//! `MAX_TESSELLATION` (so vertex counts stay well inside `u32` indices). Sizes and radii are
//! used by magnitude: their sign is ignored, so normals always agree with the geometry.

use std::f64::consts::{PI, TAU};

use super::Mesh;

/// The most segments, rings, sides or divisions any shape takes.
pub const MAX_TESSELLATION: u32 = 4096;

/// A procedural shape and its tessellation, as a scene names it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    Sphere {
        segments: u32,
        rings: u32,
    },
    Torus {
        major_radius: f64,
        minor_radius: f64,
        segments: u32,
        sides: u32,
    },
    Plane {
        size: f64,
        divisions: u32,
    },
    Cube {
        size: f64,
    },
}

impl Shape {
    /// The vertices and triangles `mesh` makes, known before making it (for memory budgets).
    pub fn counts(&self) -> (u64, u64) {
        let t = |n: u32, min: u32| u64::from(clamp(n, min));
        match *self {
            Shape::Sphere { segments, rings } => {
                let (s, r) = (t(segments, 3), t(rings, 2));
                (s * (r - 1) + 2, 2 * s * (r - 1))
            }
            Shape::Torus {
                segments, sides, ..
            } => {
                let (s, k) = (t(segments, 3), t(sides, 3));
                (s * k, 2 * s * k)
            }
            Shape::Plane { divisions, .. } => {
                let d = t(divisions, 1);
                ((d + 1) * (d + 1), 2 * d * d)
            }
            Shape::Cube { .. } => (24, 12),
        }
    }

    pub fn mesh(&self) -> Mesh {
        match *self {
            Shape::Sphere { segments, rings } => sphere(segments, rings),
            Shape::Torus {
                major_radius,
                minor_radius,
                segments,
                sides,
            } => torus(major_radius, minor_radius, segments, sides),
            Shape::Plane { size, divisions } => plane(size, divisions),
            Shape::Cube { size } => cube(size),
        }
    }
}

fn clamp(n: u32, min: u32) -> u32 {
    n.clamp(min, MAX_TESSELLATION)
}

/// Accumulates vertices in f64 and stores them as f32.
#[derive(Default)]
struct Builder {
    mesh: Mesh,
}

impl Builder {
    fn vertex(&mut self, p: [f64; 3], n: [f64; 3]) -> u32 {
        let index = self.mesh.positions.len() as u32;
        self.mesh.positions.push(p.map(|c| c as f32));
        self.mesh.normals.push(n.map(|c| c as f32));
        index
    }

    fn triangle(&mut self, a: u32, b: u32, c: u32) {
        self.mesh.indices.extend([a, b, c]);
    }

    /// Two triangles for the quad a, b, c, d, given counter-clockwise.
    fn quad(&mut self, a: u32, b: u32, c: u32, d: u32) {
        self.triangle(a, b, c);
        self.triangle(a, c, d);
    }
}

/// A unit-radius UV sphere centred at the origin with its poles on ±y: `segments` slices around
/// y (≥ 3) and `rings` bands from pole to pole (≥ 2). Each pole is one vertex with one triangle
/// per segment, so no triangle has zero area. `2 * segments * (rings - 1)` triangles.
pub fn sphere(segments: u32, rings: u32) -> Mesh {
    let (segments, rings) = (clamp(segments, 3), clamp(rings, 2));
    let mut b = Builder::default();
    let north = b.vertex([0.0, 1.0, 0.0], [0.0, 1.0, 0.0]);
    // Interior rings 1..rings, each `segments` vertices; phi grows eastward (seen from +y,
    // clockwise), so "east then north" is counter-clockwise seen from outside.
    for i in 1..rings {
        let theta = PI * f64::from(i) / f64::from(rings);
        for j in 0..segments {
            let phi = TAU * f64::from(j) / f64::from(segments);
            let p = [
                theta.sin() * phi.cos(),
                theta.cos(),
                -theta.sin() * phi.sin(),
            ];
            b.vertex(p, p);
        }
    }
    let south = b.vertex([0.0, -1.0, 0.0], [0.0, -1.0, 0.0]);
    let at = |ring: u32, seg: u32| 1 + (ring - 1) * segments + seg % segments;
    for j in 0..segments {
        b.triangle(at(1, j), at(1, j + 1), north);
        for i in 1..rings - 1 {
            // Ring i is north of ring i + 1.
            b.quad(at(i + 1, j), at(i + 1, j + 1), at(i, j + 1), at(i, j));
        }
        b.triangle(south, at(rings - 1, j + 1), at(rings - 1, j));
    }
    b.mesh
}

/// A torus centred at the origin in the xz plane, its axis y: `segments` steps around the axis
/// and `sides` around the tube (each ≥ 3). `2 * segments * sides` triangles.
pub fn torus(major_radius: f64, minor_radius: f64, segments: u32, sides: u32) -> Mesh {
    let (segments, sides) = (clamp(segments, 3), clamp(sides, 3));
    let (major, minor) = (major_radius.abs(), minor_radius.abs());
    let mut b = Builder::default();
    for i in 0..segments {
        let u = TAU * f64::from(i) / f64::from(segments);
        // The tube's outward direction in the xz plane at this step.
        let (ox, oz) = (u.cos(), -u.sin());
        for j in 0..sides {
            let v = TAU * f64::from(j) / f64::from(sides);
            let n = [v.cos() * ox, v.sin(), v.cos() * oz];
            let p = [
                major * ox + minor * n[0],
                minor * n[1],
                major * oz + minor * n[2],
            ];
            b.vertex(p, n);
        }
    }
    let at = |i: u32, j: u32| (i % segments) * sides + j % sides;
    for i in 0..segments {
        for j in 0..sides {
            // d/du × d/dv points out of the tube.
            b.quad(at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
        }
    }
    b.mesh
}

/// A square of side `size` in the xz plane at y = 0, centred, facing +y, cut into
/// `divisions × divisions` cells (≥ 1) of two triangles each.
pub fn plane(size: f64, divisions: u32) -> Mesh {
    let d = clamp(divisions, 1);
    let size = size.abs();
    let mut b = Builder::default();
    for i in 0..=d {
        let x = size * (f64::from(i) / f64::from(d) - 0.5);
        for j in 0..=d {
            let z = size * (f64::from(j) / f64::from(d) - 0.5);
            b.vertex([x, 0.0, z], [0.0, 1.0, 0.0]);
        }
    }
    let at = |i: u32, j: u32| i * (d + 1) + j;
    for i in 0..d {
        for j in 0..d {
            // +z then +x is counter-clockwise seen from +y (z × x = y).
            b.quad(at(i, j), at(i, j + 1), at(i + 1, j + 1), at(i + 1, j));
        }
    }
    b.mesh
}

/// An axis-aligned cube of side `size`, centred: 24 vertices (4 per face, so each face has its
/// own flat normal) and 12 triangles.
pub fn cube(size: f64) -> Mesh {
    let h = size.abs() / 2.0;
    // (normal, u, v) with u × v = normal, so a, a+u, a+u+v, a+v runs counter-clockwise.
    let faces: [[[f64; 3]; 3]; 6] = [
        [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        [[-1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]],
        [[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]],
        [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
        [[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
        [[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]],
    ];
    let mut b = Builder::default();
    for [n, u, v] in faces {
        let corner = |su: f64, sv: f64| [0, 1, 2].map(|k| h * (n[k] + su * u[k] + sv * v[k]));
        let a = b.vertex(corner(-1.0, -1.0), n);
        b.vertex(corner(1.0, -1.0), n);
        b.vertex(corner(1.0, 1.0), n);
        b.vertex(corner(-1.0, 1.0), n);
        b.quad(a, a + 1, a + 2, a + 3);
    }
    b.mesh
}

#[cfg(test)]
mod tests {
    use glam::Vec3;

    use super::*;

    fn len(a: [f32; 3]) -> f32 {
        Vec3::from(a).length()
    }

    /// Unit normals, valid indices, and every triangle wound the way its normals face.
    fn check(mesh: &Mesh) {
        assert_eq!(mesh.positions.len(), mesh.normals.len());
        assert_eq!(mesh.indices.len() % 3, 0);
        for n in &mesh.normals {
            assert!((len(*n) - 1.0).abs() < 1e-6, "normal {n:?} is not unit");
        }
        for t in 0..mesh.triangle_count() {
            let [a, b, c] = mesh.triangle(t);
            assert!(c < mesh.positions.len());
            let p = |i: usize| Vec3::from(mesh.positions[i]).as_dvec3();
            let n = |i: usize| Vec3::from(mesh.normals[i]);
            let face = (p(b) - p(a)).cross(p(c) - p(a));
            let avg = (n(a) + n(b) + n(c)).as_dvec3();
            let area2 = face.length();
            let dot = face.dot(avg);
            assert!(area2 > 1e-12, "triangle {t} is degenerate");
            // The face must lie well inside the hemisphere of its normals, not just barely.
            assert!(dot > 0.5 * area2, "triangle {t} winds against its normals");
        }
    }

    #[test]
    fn sphere_is_unit_and_outward() {
        for (segments, rings) in [(3, 2), (16, 8), (7, 5)] {
            let m = sphere(segments, rings);
            check(&m);
            assert_eq!(m.triangle_count() as u32, 2 * segments * (rings - 1));
            assert_eq!(m.positions.len() as u32, (rings - 1) * segments + 2);
            for (p, n) in m.positions.iter().zip(&m.normals) {
                assert!((len(*p) - 1.0).abs() < 1e-6);
                assert_eq!(p, n, "a unit sphere's normal is its position");
            }
        }
    }

    #[test]
    fn tessellation_is_clamped() {
        assert_eq!(sphere(0, 0).triangle_count(), 2 * 3);
        assert_eq!(torus(1.0, 0.25, 1, 1).triangle_count(), 2 * 3 * 3);
        assert_eq!(plane(1.0, 0).triangle_count(), 2);
    }

    #[test]
    fn torus_normals_are_exact() {
        let (major, minor) = (1.0, 0.25);
        let m = torus(major, minor, 24, 12);
        check(&m);
        assert_eq!(m.triangle_count(), 2 * 24 * 12);
        for (p, n) in m.positions.iter().zip(&m.normals) {
            // The nearest point of the tube's core circle, plus minor * n, is the position.
            let r = (p[0] * p[0] + p[2] * p[2]).sqrt();
            let core = [p[0] / r * major as f32, 0.0, p[2] / r * major as f32];
            let expect = [0, 1, 2].map(|k| core[k] + minor as f32 * n[k]);
            assert!(
                (Vec3::from(*p) - Vec3::from(expect)).length() < 1e-5,
                "{p:?} vs {expect:?}"
            );
        }
    }

    #[test]
    fn plane_faces_up() {
        let m = plane(2.0, 3);
        check(&m);
        assert_eq!(m.triangle_count(), 2 * 3 * 3);
        assert_eq!(m.positions.len(), 16);
        assert!(m.normals.iter().all(|n| *n == [0.0, 1.0, 0.0]));
        assert!(m.positions.iter().all(|p| p[1] == 0.0));
        assert!(m
            .positions
            .iter()
            .all(|p| p[0].abs() <= 1.0 && p[2].abs() <= 1.0));
        assert!(m.positions.contains(&[-1.0, 0.0, -1.0]) && m.positions.contains(&[1.0, 0.0, 1.0]));
    }

    #[test]
    fn cube_has_flat_outward_faces() {
        let m = cube(2.0);
        check(&m);
        assert_eq!(m.positions.len(), 24);
        assert_eq!(m.triangle_count(), 12);
        for (p, n) in m.positions.iter().zip(&m.normals) {
            assert!(p.iter().all(|c| c.abs() == 1.0));
            // The face normal picks out the axis on which the corner lies at ±1.
            let axis = (0..3).find(|&k| n[k] != 0.0).unwrap_or(0);
            assert_eq!(p[axis], n[axis]);
        }
    }

    #[test]
    fn shape_enum_builds_the_same_meshes() {
        assert_eq!(
            Shape::Sphere {
                segments: 8,
                rings: 4
            }
            .mesh(),
            sphere(8, 4)
        );
        assert_eq!(Shape::Cube { size: 1.5 }.mesh(), cube(1.5));
        for shape in [
            Shape::Sphere {
                segments: 7,
                rings: 4,
            },
            Shape::Sphere {
                segments: 1,
                rings: 0,
            },
            Shape::Torus {
                major_radius: 1.0,
                minor_radius: 0.2,
                segments: 5,
                sides: 3,
            },
            Shape::Plane {
                size: 2.0,
                divisions: 3,
            },
            Shape::Cube { size: 1.0 },
        ] {
            let m = shape.mesh();
            let counts = (m.positions.len() as u64, m.triangle_count() as u64);
            assert_eq!(shape.counts(), counts, "{shape:?}");
        }
        assert_eq!(
            Shape::Plane {
                size: 3.0,
                divisions: 2
            }
            .mesh(),
            plane(3.0, 2)
        );
        let t = Shape::Torus {
            major_radius: 1.0,
            minor_radius: 0.3,
            segments: 9,
            sides: 5,
        };
        assert_eq!(t.mesh(), torus(1.0, 0.3, 9, 5));
    }
}
