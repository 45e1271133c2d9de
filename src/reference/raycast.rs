//! Ray casting the eye-space meshes in f64, and evaluating each shading mode at a hit exactly as
//! its pipeline would: the reference that the GPU images are checked against.

use glam::{DMat4, DVec3, DVec4};

use super::bvh::{Bvh, Hit, Triangle};
use super::lighting::{unit_or, Lighting};
use super::{criterion, quadratic};
use crate::eye::{EyeDraw, EyeScene};
use crate::frame::Frame;
use crate::shading::{Cull, Evaluation, FlatMethod, Interpolation, ShadingMode};
use rayon::prelude::*;
use std::sync::OnceLock;

/// One mesh in eye space: vertex positions and unit normals.
struct EyeMesh {
    positions: Vec<DVec3>,
    normals: Vec<DVec3>,
}

impl EyeMesh {
    fn new(draw: &EyeDraw) -> Self {
        let positions = draw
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
        EyeMesh { positions, normals }
    }
}

/// An eye-space ray: `origin + t·dir`, `dir` unit length.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ray {
    pub origin: DVec3,
    pub dir: DVec3,
}

pub struct Reference<'a> {
    scene: &'a EyeScene<'a>,
    meshes: Vec<EyeMesh>,
    /// Over the triangles of the draws that ray queries see.
    bvh: Bvh,
    inverse_projection: DMat4,
    near: f64,
    far: f64,
    /// The adaptive criterion's bound per draw and triangle, made when first asked for.
    bounds: OnceLock<Vec<Vec<f64>>>,
}

impl<'a> Reference<'a> {
    pub fn new(scene: &'a EyeScene<'a>) -> Self {
        Self::over(scene, |_| true)
    }

    /// A reference whose ray queries see only the meshes of the draws (by index) that `include`
    /// picks (the truth leaves out the draws it intersects exactly); shading works for all.
    pub(super) fn over(scene: &'a EyeScene<'a>, include: impl Fn(usize) -> bool) -> Self {
        let inverse_projection = scene.projection.inverse();
        // Depth range in eye space, recovered from the projection (reversed Z: z_ndc 1 at near, 0 at far).
        let unproject_z = |z: f64| -inverse_projection.project_point3(DVec3::new(0.0, 0.0, z)).z;
        let meshes: Vec<EyeMesh> = scene.draws.iter().map(EyeMesh::new).collect();
        let triangles = scene
            .draws
            .iter()
            .zip(&meshes)
            .enumerate()
            .filter(|&(d, _)| include(d))
            .flat_map(|(d, (draw, mesh))| {
                (0..draw.mesh.triangle_count()).map(move |t| Triangle {
                    draw: d,
                    index: t,
                    corners: draw.mesh.triangle(t).map(|i| mesh.positions[i]),
                })
            })
            .collect();
        Reference {
            scene,
            meshes,
            bvh: Bvh::new(triangles),
            inverse_projection,
            // Reversed Z: depth 1 is the near plane, 0 the far plane.
            near: unproject_z(1.0),
            far: unproject_z(0.0),
            bounds: OnceLock::new(),
        }
    }

    /// Whether the point at `distance` along the eye ray lies inside the depth range.
    pub(super) fn in_depth_range(&self, ray: &Ray, distance: f64) -> bool {
        let depth = -(ray.origin.z + distance * ray.dir.z);
        depth >= self.near && depth <= self.far
    }

    pub(super) fn lighting(&self) -> Lighting<'_> {
        Lighting::of(self.scene)
    }

    /// The eye ray through image point (x, y) in pixels (0,0 = top-left corner; pixel centers
    /// are at +0.5): from the eye, or, for an orthographic camera, from the plane z = 0 along −z.
    pub fn ray(&self, x: f64, y: f64) -> Ray {
        let ndc_x = 2.0 * x / self.scene.width as f64 - 1.0;
        let ndc_y = 2.0 * y / self.scene.height as f64 - 1.0;
        let p = self.inverse_projection * DVec4::new(ndc_x, ndc_y, 0.5, 1.0);
        let p = p.truncate() / p.w;
        if self.scene.orthographic {
            Ray {
                origin: DVec3::new(p.x, p.y, 0.0),
                dir: DVec3::NEG_Z,
            }
        } else {
            Ray {
                origin: DVec3::ZERO,
                dir: p.normalize(),
            }
        }
    }

    /// The nearest triangle that the ray through (x, y) meets inside the depth range.
    pub fn hit(&self, x: f64, y: f64) -> Option<Hit> {
        self.nearest(&self.ray(x, y))
    }

    /// The nearest triangle that `ray` meets inside the depth range; on equal distances the
    /// lowest draw, then triangle, wins.
    pub(super) fn nearest(&self, ray: &Ray) -> Option<Hit> {
        let cull = self.scene.model.cull == Cull::Back;
        self.bvh.nearest(ray.origin, ray.dir, |h| {
            self.in_depth_range(ray, h.distance) && !(cull && self.seen_from_behind(h))
        })
    }

    /// Whether the eye sees the hit triangle's back: its corners run clockwise on screen,
    /// which is how the rasteriser decides (gl_FrontFacing, back-face culling).
    pub(super) fn seen_from_behind(&self, hit: &Hit) -> bool {
        let mesh = &self.meshes[hit.draw];
        let [p0, p1, p2] = self.scene.draws[hit.draw]
            .mesh
            .triangle(hit.triangle)
            .map(|i| mesh.positions[i]);
        // The direction the eye looks in at p0.
        let look = if self.scene.orthographic {
            DVec3::NEG_Z
        } else {
            p0
        };
        (p1 - p0).cross(p2 - p0).dot(look) > 0.0
    }

    /// The color that `mode` gives at `hit`, unquantised, interpolated as the scene says.
    pub fn shade(&self, hit: &Hit, mode: ShadingMode) -> DVec3 {
        self.shade_with(hit, mode.spec().evaluation, self.scene.model.interpolation)
    }

    /// As `shade`, for a mode's `evaluation`, with the varyings interpolated as `interpolation`
    /// says (the truth is per fragment and always perspective-correct).
    pub(super) fn shade_with(
        &self,
        hit: &Hit,
        evaluation: Evaluation,
        interpolation: Interpolation,
    ) -> DVec3 {
        let draw = &self.scene.draws[hit.draw];
        let mesh = &self.meshes[hit.draw];
        let corners = draw.mesh.triangle(hit.triangle);
        let [p0, p1, p2] = corners.map(|i| mesh.positions[i]);
        let lighting = self.lighting();
        // Two-sided lighting reverses every normal of a triangle seen from behind.
        let side = if self.scene.model.two_sided && self.seen_from_behind(hit) {
            -1.0
        } else {
            1.0
        };
        let vertex_color = |i: usize| {
            let p = mesh.positions[i];
            lighting.illuminate(p, side * mesh.normals[i], lighting.view(p), &draw.material)
        };
        let b = match interpolation {
            Interpolation::Perspective => hit.barycentric,
            Interpolation::ScreenLinear => {
                screen_linear(hit.barycentric, [p0, p1, p2], &self.scene.projection)
            }
        };
        match evaluation {
            Evaluation::PerFragment => {
                let p = p0 * b[0] + p1 * b[1] + p2 * b[2];
                let v = lighting.view(p);
                let sum = corners
                    .iter()
                    .zip(b)
                    .map(|(&i, w)| mesh.normals[i] * w)
                    .sum::<DVec3>();
                lighting.illuminate(p, side * unit_or(sum, v), v, &draw.material)
            }
            Evaluation::EyeNormal => {
                // The normal Phong lights, before two-sided lighting turns it, as a color.
                let p = p0 * b[0] + p1 * b[1] + p2 * b[2];
                let sum = corners
                    .iter()
                    .zip(b)
                    .map(|(&i, w)| mesh.normals[i] * w)
                    .sum::<DVec3>();
                unit_or(sum, lighting.view(p)) * 0.5 + DVec3::splat(0.5)
            }
            Evaluation::QuadraticField => {
                let p = p0 * b[0] + p1 * b[1] + p2 * b[2];
                let field = quadratic::Field::new([p0, p1, p2], corners.map(|i| mesh.normals[i]));
                let v = lighting.view(p);
                lighting.illuminate(p, side * unit_or(field.value(b), v), v, &draw.material)
            }
            Evaluation::PerVertex => corners
                .iter()
                .zip(b)
                .map(|(&i, w)| vertex_color(i) * w)
                .sum(),
            Evaluation::Sorted => {
                // Per vertex where the criterion's bound is within the tolerance, as the GPU's
                // compute pass sorts it; else per fragment.
                let per_vertex = self.gouraud_error_bounds()[hit.draw][hit.triangle]
                    <= self.scene.adaptive_tolerance / 255.0;
                let evaluation = if per_vertex {
                    Evaluation::PerVertex
                } else {
                    Evaluation::PerFragment
                };
                self.shade_with(hit, evaluation, interpolation)
            }
            Evaluation::PerTriangle => match self.scene.model.flat_method {
                FlatMethod::VertexAverage => {
                    corners.iter().map(|&i| vertex_color(i)).sum::<DVec3>() / 3.0
                }
                FlatMethod::Centroid => {
                    let c = (p0 + p1 + p2) / 3.0;
                    // Face normal in object space, turned to agree with the vertex normals,
                    // then through the normal matrix (as flat.comp).
                    let object = |v: [f32; 3]| DVec3::from_array(v.map(f64::from));
                    let [o0, o1, o2] = corners.map(|i| object(draw.mesh.positions[i]));
                    let mut face = (o1 - o0).cross(o2 - o0);
                    let vertex_sum: DVec3 =
                        corners.iter().map(|&i| object(draw.mesh.normals[i])).sum();
                    if face.dot(vertex_sum) < 0.0 {
                        face = -face;
                    }
                    let v = lighting.view(c);
                    let n = unit_or(side * (draw.normal_matrix * face), v);
                    lighting.illuminate(c, n, v, &draw.material)
                }
            },
        }
    }

    /// The adaptive criterion's bound on |Gouraud − Phong| (color units) for every triangle,
    /// by draw: what the GPU's classification pass computes in f32.
    pub fn gouraud_error_bounds(&self) -> &[Vec<f64>] {
        self.bounds.get_or_init(|| {
            let lighting = self.lighting();
            (0..self.scene.draws.len())
                .map(|d| {
                    let draw = &self.scene.draws[d];
                    let mesh = &self.meshes[d];
                    (0..draw.mesh.triangle_count())
                        .into_par_iter()
                        .map(|t| {
                            let corners = draw.mesh.triangle(t);
                            let behind = self.scene.model.two_sided
                                && self.seen_from_behind(&Hit {
                                    draw: d,
                                    triangle: t,
                                    barycentric: [1.0 / 3.0; 3],
                                    distance: 0.0,
                                });
                            let side = if behind { -1.0 } else { 1.0 };
                            criterion::gouraud_error_bound(
                                &lighting,
                                corners.map(|i| mesh.positions[i]),
                                corners.map(|i| side * mesh.normals[i]),
                                &draw.material,
                            )
                        })
                        .collect()
                })
                .collect()
        })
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

/// The barycentrics that screen-linear interpolation uses at the point with perspective-correct
/// (ray-hit) barycentrics `b` on the eye-space triangle `corners`: the 2D barycentrics of that
/// point's projection in the projected triangle. The rasteriser's perspective-correct value is
/// Σ(βᵢaᵢ/wᵢ) / Σ(βᵢ/wᵢ) for 2D barycentrics β and clip-space wᵢ; with aᵢ the corner indicators
/// that says bᵢ ∝ βᵢ/wᵢ, so βᵢ = bᵢwᵢ / Σ bⱼwⱼ.
fn screen_linear(b: [f64; 3], corners: [DVec3; 3], projection: &DMat4) -> [f64; 3] {
    let w = corners.map(|p| (*projection * p.extend(1.0)).w);
    let sum: f64 = (0..3).map(|i| b[i] * w[i]).sum();
    std::array::from_fn(|i| b[i] * w[i] / sum)
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;
    use crate::reference::bvh::intersect;

    /// The ray caster as it was before the BVH: every draw, every triangle, in order.
    fn linear_hit(r: &Reference, x: f64, y: f64) -> Option<Hit> {
        let ray = r.ray(x, y);
        let dir = ray.dir;
        let mut best: Option<Hit> = None;
        for (d, (mesh, draw)) in r.meshes.iter().zip(&r.scene.draws).enumerate() {
            for t in 0..draw.mesh.triangle_count() {
                let corners = draw.mesh.triangle(t).map(|i| mesh.positions[i]);
                let Some((dist, b1, b2)) = intersect(ray.origin, dir, corners) else {
                    continue;
                };
                let depth = dist * -dir.z;
                if depth < r.near || depth > r.far || best.is_some_and(|b| b.distance <= dist) {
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

    #[test]
    fn screen_linear_barycentrics_are_those_of_the_projected_triangle() {
        let projection = DMat4::perspective_rh(0.8, 1.3, 0.1, 100.0);
        let corners = [
            DVec3::new(-1.0, -0.5, -2.0),
            DVec3::new(2.0, 0.0, -9.0),
            DVec3::new(0.0, 1.5, -4.0),
        ];
        let b = [0.2, 0.5, 0.3];
        let point = corners[0] * b[0] + corners[1] * b[1] + corners[2] * b[2];
        let s = screen_linear(b, corners, &projection);
        // The same screen point, from the projected corners.
        let ndc = |p: DVec3| projection.project_point3(p).truncate();
        let [a, c, d] = corners.map(ndc);
        let screen = a * s[0] + c * s[1] + d * s[2];
        assert!(
            (screen - ndc(point)).length() < 1e-12,
            "{screen} vs {}",
            ndc(point)
        );
        assert!((s.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        // Strong perspective squeezes the far part on screen: its corner's share grows.
        assert!(s[1] > b[1] + 0.1, "{s:?}");
    }

    #[test]
    fn bvh_hits_equal_the_linear_scan() {
        // Overlapping shapes, one cut by the far plane, one crossing the near plane.
        let text = r#"
[image]
width = 64
height = 48
[camera]
eye = [0.0, 1.0, 4.0]
target = [0.0, 0.0, 0.0]
near = 1.5
far = 6.0
[[objects]]
shape = { kind = "sphere", segments = 24, rings = 12 }
[[objects]]
shape = { kind = "torus", major_radius = 1.2, minor_radius = 0.3 }
rotate_deg = [60.0, 0.0, 0.0]
[[objects]]
shape = { kind = "plane", size = 12.0, divisions = 3 }
translate = [0.0, -0.8, 0.0]
[[objects]]
shape = { kind = "cube", size = 0.8 }
translate = [1.0, 0.5, 2.0]
"#;
        let scene = crate::scene::parse(text, Path::new("t.toml"), Path::new(".")).expect("parses");
        let eye = EyeScene::new(&scene);
        let r = Reference::new(&eye);
        let mut hits = 0;
        for y in 0..48 {
            for x in 0..64 {
                let (fx, fy) = (x as f64 + 0.5, y as f64 + 0.5);
                let h = r.hit(fx, fy);
                assert_eq!(h, linear_hit(&r, fx, fy), "pixel {x}, {y}");
                hits += usize::from(h.is_some());
            }
        }
        assert!(hits > 1000, "{hits}");
    }
}
