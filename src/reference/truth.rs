//! The ground-truth image in f64: every pixel box-filtered over an n×n grid of rays, each ray
//! shaded exactly where it meets the scene.
//!
//! Spheres, tori and planes with a known shape are intersected exactly, with their exact
//! normals; every other draw (OBJ meshes, cubes) through a BVH over its triangles, shaded with
//! the barycentric-interpolated position and renormalised normal: Phong shading evaluated
//! exactly, which isolates the shading error of a GPU image from its rasterisation.

use glam::DVec3;
use rayon::prelude::*;

use super::analytic::{AnalyticDraw, SurfaceHit};
use super::bvh::Hit;
use super::raycast::Reference;
use crate::eye::EyeScene;
use crate::frame::Frame;
use crate::shading::{Cull, Evaluation, Interpolation};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TruthOptions {
    /// n for an n×n grid of subsamples per pixel; 0 is taken as 1.
    pub samples_per_axis: u32,
}

impl Default for TruthOptions {
    fn default() -> Self {
        TruthOptions {
            samples_per_axis: 4,
        }
    }
}

/// The truth image, row-major from the top-left.
#[derive(Debug, Clone, PartialEq)]
pub struct Truth {
    pub width: u32,
    pub height: u32,
    /// The mean color of the pixel's subsamples, background included where they miss.
    pub color: Vec<[f64; 3]>,
    /// The share of the pixel's subsamples that hit an object.
    pub coverage: Vec<f32>,
}

impl Truth {
    fn index(&self, x: u32, y: u32) -> usize {
        (y * self.width + x) as usize
    }

    /// Every subsample of the pixel hit an object.
    pub fn interior(&self, x: u32, y: u32) -> bool {
        self.coverage[self.index(x, y)] == 1.0
    }

    /// Some but not all subsamples of the pixel hit an object.
    pub fn silhouette(&self, x: u32, y: u32) -> bool {
        let c = self.coverage[self.index(x, y)];
        c > 0.0 && c < 1.0
    }

    /// As a float RGBA frame, alpha = coverage.
    pub fn to_frame(&self) -> Frame {
        let pixels = self
            .color
            .iter()
            .zip(&self.coverage)
            .map(|(c, &a)| [c[0] as f32, c[1] as f32, c[2] as f32, a])
            .collect();
        Frame {
            width: self.width,
            height: self.height,
            pixels,
            timings: Default::default(),
        }
    }
}

/// Rows are computed in parallel, each pixel by one thread in a fixed order, so the image is
/// the same whatever the thread count.
pub fn render_truth(scene: &EyeScene, options: &TruthOptions) -> Truth {
    let tracer = Tracer::new(scene);
    let n = options.samples_per_axis.max(1);
    let (w, h) = (scene.width as usize, scene.height as usize);
    let mut color = vec![[0.0; 3]; w * h];
    let mut coverage = vec![0.0f32; w * h];
    color
        .par_chunks_mut(w)
        .zip(coverage.par_chunks_mut(w))
        .enumerate()
        .for_each(|(y, (color_row, coverage_row))| {
            for (x, (c, a)) in color_row.iter_mut().zip(coverage_row).enumerate() {
                let (sum, hits) = tracer.pixel(x as f64, y as f64, n);
                let count = f64::from(n * n);
                // Background by its share, so an empty pixel is the background exactly.
                let missed = f64::from(n * n - hits) / count;
                *c = (sum / count + scene.background * missed).to_array();
                *a = (f64::from(hits) / count) as f32;
            }
        });
    Truth {
        width: scene.width,
        height: scene.height,
        color,
        coverage,
    }
}

/// What a subsample ray met first.
enum Nearest {
    Mesh(Hit),
    Surface(SurfaceHit),
}

impl Nearest {
    /// The order of hits: by distance, then draw.
    fn key(&self) -> (f64, usize) {
        match self {
            Nearest::Mesh(h) => (h.distance, h.draw),
            Nearest::Surface(s) => (s.distance, s.draw),
        }
    }
}

struct Tracer<'a> {
    scene: &'a EyeScene<'a>,
    /// Ray queries over the draws without an exact form only.
    meshes: Reference<'a>,
    surfaces: Vec<AnalyticDraw>,
}

impl<'a> Tracer<'a> {
    fn new(scene: &'a EyeScene<'a>) -> Self {
        let surfaces: Vec<AnalyticDraw> = scene
            .draws
            .iter()
            .enumerate()
            .filter_map(|(i, d)| AnalyticDraw::new(i, d))
            .collect();
        let meshes = Reference::over(scene, |i| surfaces.iter().all(|s| s.draw != i));
        Tracer {
            scene,
            meshes,
            surfaces,
        }
    }

    /// The sum of the colors of the n×n subsamples of pixel (px, py) that hit, and their count.
    fn pixel(&self, px: f64, py: f64, n: u32) -> (DVec3, u32) {
        let mut sum = DVec3::ZERO;
        let mut hits = 0;
        for j in 0..n {
            for i in 0..n {
                let x = px + (f64::from(i) + 0.5) / f64::from(n);
                let y = py + (f64::from(j) + 0.5) / f64::from(n);
                if let Some(c) = self.sample(x, y) {
                    sum += c;
                    hits += 1;
                }
            }
        }
        (sum, hits)
    }

    /// The exact color where the ray through image point (x, y) meets the scene.
    fn sample(&self, x: f64, y: f64) -> Option<DVec3> {
        let ray = self.meshes.ray(x, y);
        let dir = ray.dir;
        let mut best = self.meshes.nearest(&ray).map(Nearest::Mesh);
        // The exact surfaces' normals point outward, as their meshes' windings do: a normal
        // turned away from the eye marks the side the rasteriser sees as the back.
        let cull = self.scene.model.cull == Cull::Back;
        for surface in &self.surfaces {
            let Some(hit) = surface.nearest(ray.origin, dir, |t, n| {
                self.meshes.in_depth_range(&ray, t) && !(cull && n.dot(dir) > 0.0)
            }) else {
                continue;
            };
            // Nearest wins; on a tie the lower draw, as in the mesh queries.
            if best
                .as_ref()
                .is_none_or(|b| (hit.distance, hit.draw) < b.key())
            {
                best = Some(Nearest::Surface(hit));
            }
        }
        match best? {
            Nearest::Mesh(hit) => Some(self.meshes.shade_with(
                &hit,
                Evaluation::PerFragment,
                Interpolation::Perspective,
            )),
            Nearest::Surface(hit) => {
                let draw = &self.scene.draws[hit.draw];
                let p = ray.origin + dir * hit.distance;
                let lighting = self.meshes.lighting();
                let from_behind = hit.normal.dot(dir) > 0.0;
                let n = if self.scene.model.two_sided && from_behind {
                    -hit.normal
                } else {
                    hit.normal
                };
                Some(lighting.illuminate(p, n, lighting.view(p), &draw.material))
            }
        }
    }
}
