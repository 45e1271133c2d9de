//! Ray casting the eye-space meshes in f64, and evaluating each shading mode at a hit exactly as
//! its pipeline would: the reference that the GPU images are checked against.

use glam::{DMat4, DVec3, DVec4};

use super::lighting::Lighting;
use crate::eye::{EyeDraw, EyeScene};
use crate::frame::Frame;
use crate::shading::{FlatMethod, ShadingMode};

/// One mesh in eye space: vertex positions and unit normals, plus a bounding sphere to skip it fast.
struct EyeMesh {
    positions: Vec<DVec3>,
    normals: Vec<DVec3>,
    center: DVec3,
    radius: f64,
}

impl EyeMesh {
    fn new(draw: &EyeDraw) -> Self {
        let positions: Vec<DVec3> = draw
            .mesh
            .positions
            .iter()
            .map(|p| {
                draw.model_view
                    .transform_point3(DVec3::from_array(p.map(f64::from)))
            })
            .collect();
        let normals = draw
            .mesh
            .normals
            .iter()
            .map(|n| (draw.normal_matrix * DVec3::from_array(n.map(f64::from))).normalize())
            .collect();
        let (lo, hi) = positions
            .iter()
            .fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(*p), hi.max(*p))
            });
        let center = (lo + hi) * 0.5;
        let radius = positions
            .iter()
            .map(|p| p.distance(center))
            .fold(0.0, f64::max);
        EyeMesh {
            positions,
            normals,
            center,
            radius,
        }
    }
}

/// Where a ray met the scene: which draw and triangle, and the barycentric weights of its corners.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    pub draw: usize,
    pub triangle: usize,
    pub barycentric: [f64; 3],
    /// Distance along the unit ray from the eye.
    pub distance: f64,
}

pub struct Reference<'a> {
    scene: &'a EyeScene<'a>,
    meshes: Vec<EyeMesh>,
    inverse_projection: DMat4,
    near: f64,
    far: f64,
}

impl<'a> Reference<'a> {
    pub fn new(scene: &'a EyeScene<'a>) -> Self {
        let inverse_projection = scene.projection.inverse();
        // Depth range in eye space, recovered from the projection (z_ndc 0 at near, 1 at far).
        let unproject_z = |z: f64| -inverse_projection.project_point3(DVec3::new(0.0, 0.0, z)).z;
        Reference {
            scene,
            meshes: scene.draws.iter().map(EyeMesh::new).collect(),
            inverse_projection,
            near: unproject_z(0.0),
            far: unproject_z(1.0),
        }
    }

    fn lighting(&self) -> Lighting<'_> {
        Lighting {
            global_ambient: self.scene.global_ambient,
            lights: &self.scene.lights,
            specular: self.scene.specular,
        }
    }

    /// The unit ray direction from the eye through image point (x, y) in pixels (0,0 = top-left
    /// corner; pixel centers are at +0.5).
    pub fn ray(&self, x: f64, y: f64) -> DVec3 {
        let ndc_x = 2.0 * x / self.scene.width as f64 - 1.0;
        let ndc_y = 2.0 * y / self.scene.height as f64 - 1.0;
        let p = self.inverse_projection * DVec4::new(ndc_x, ndc_y, 0.5, 1.0);
        (p.truncate() / p.w).normalize()
    }

    /// The nearest triangle that the ray through (x, y) meets inside the depth range.
    pub fn hit(&self, x: f64, y: f64) -> Option<Hit> {
        let dir = self.ray(x, y);
        let mut best: Option<Hit> = None;
        for (d, (mesh, draw)) in self.meshes.iter().zip(&self.scene.draws).enumerate() {
            // Skip meshes whose bounding sphere the ray misses.
            let along = mesh.center.dot(dir);
            if (mesh.center - along * dir).length() > mesh.radius * (1.0 + 1e-9) + 1e-12 {
                continue;
            }
            for t in 0..draw.mesh.triangle_count() {
                let [i0, i1, i2] = draw.mesh.triangle(t);
                let Some((dist, b1, b2)) = intersect(
                    dir,
                    mesh.positions[i0],
                    mesh.positions[i1],
                    mesh.positions[i2],
                ) else {
                    continue;
                };
                let depth = dist * -dir.z;
                if depth < self.near || depth > self.far || best.is_some_and(|b| b.distance <= dist)
                {
                    continue;
                }
                best = Some(Hit {
                    draw: d,
                    triangle: t,
                    barycentric: [1.0 - b1 - b2, b1, b2],
                    distance: dist,
                });
            }
        }
        best
    }

    /// The color that `mode` gives at `hit`, unquantised.
    pub fn shade(&self, hit: &Hit, mode: ShadingMode) -> DVec3 {
        let draw = &self.scene.draws[hit.draw];
        let mesh = &self.meshes[hit.draw];
        let corners = draw.mesh.triangle(hit.triangle);
        let [p0, p1, p2] = corners.map(|i| mesh.positions[i]);
        let lighting = self.lighting();
        let vertex_color = |i: usize| {
            let p = mesh.positions[i];
            lighting.illuminate(p, mesh.normals[i], (-p).normalize(), &draw.material)
        };
        let b = hit.barycentric;
        match mode {
            ShadingMode::Phong => {
                let p = p0 * b[0] + p1 * b[1] + p2 * b[2];
                let n = corners
                    .iter()
                    .zip(b)
                    .map(|(&i, w)| mesh.normals[i] * w)
                    .sum::<DVec3>()
                    .normalize();
                lighting.illuminate(p, n, (-p).normalize(), &draw.material)
            }
            ShadingMode::Gouraud => corners
                .iter()
                .zip(b)
                .map(|(&i, w)| vertex_color(i) * w)
                .sum(),
            ShadingMode::Flat => match self.scene.flat_method {
                FlatMethod::VertexAverage => {
                    corners.iter().map(|&i| vertex_color(i)).sum::<DVec3>() / 3.0
                }
                FlatMethod::Centroid => {
                    let c = (p0 + p1 + p2) / 3.0;
                    // Face normal in object space, then through the normal matrix (as flat.vert).
                    let [o0, o1, o2] =
                        corners.map(|i| DVec3::from_array(draw.mesh.positions[i].map(f64::from)));
                    let n = (draw.normal_matrix * (o1 - o0).cross(o2 - o0)).normalize();
                    lighting.illuminate(c, n, (-c).normalize(), &draw.material)
                }
            },
        }
    }

    /// A whole image in `mode`, sampled at pixel centers, background where nothing is hit.
    /// Brute force: fine for test-sized images, slow for large ones.
    pub fn frame(&self, mode: ShadingMode) -> Frame {
        let bg = self.scene.background.as_vec3();
        let (w, h) = (self.scene.width, self.scene.height);
        let pixels = (0..h)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .map(|(x, y)| match self.pixel(x, y, mode) {
                Some(c) => [c.x as f32, c.y as f32, c.z as f32, 1.0],
                None => [bg.x, bg.y, bg.z, 0.0],
            })
            .collect();
        Frame {
            width: w,
            height: h,
            pixels,
            timings: Default::default(),
        }
    }

    /// The reference color of the pixel center (px, py), or None where no object covers it.
    pub fn pixel(&self, px: u32, py: u32, mode: ShadingMode) -> Option<DVec3> {
        self.hit(px as f64 + 0.5, py as f64 + 0.5)
            .map(|h| self.shade(&h, mode))
    }
}

/// Möller–Trumbore for a ray from the origin along unit `dir`: (distance, b1, b2), two-sided.
fn intersect(dir: DVec3, p0: DVec3, p1: DVec3, p2: DVec3) -> Option<(f64, f64, f64)> {
    let e1 = p1 - p0;
    let e2 = p2 - p0;
    let h = dir.cross(e2);
    let det = e1.dot(h);
    if det.abs() < 1e-300 {
        return None; // the ray is parallel to the triangle, or the triangle has no area
    }
    let inv = 1.0 / det;
    let s = -p0;
    let b1 = s.dot(h) * inv;
    if !(0.0..=1.0).contains(&b1) {
        return None;
    }
    let q = s.cross(e1);
    let b2 = dir.dot(q) * inv;
    if b2 < 0.0 || b1 + b2 > 1.0 {
        return None;
    }
    let dist = e2.dot(q) * inv;
    (dist > 0.0).then_some((dist, b1, b2))
}
