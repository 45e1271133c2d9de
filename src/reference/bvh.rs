//! A bounding volume hierarchy over eye-space triangles, for nearest-hit ray queries in f64.
//!
//! Built by splitting at the median centroid along the longest axis of the centroids' bounds,
//! down to leaves of at most `LEAF_SIZE` triangles. Median splits halve the triangle count at
//! every level, so the build is O(n log n) and the depth is at most log2(n) + 1.
//!
//! The query returns exactly what testing every triangle in order would: the accepted hit with
//! the least distance, ties going to the lowest (draw, triangle). Boxes are padded a little so
//! that rounding in the slab test never culls a triangle that Möller–Trumbore would hit.

use glam::DVec3;

const LEAF_SIZE: usize = 4;

/// Deeper than any tree of fewer than 2^63 triangles can be (see the module comment).
const MAX_DEPTH: usize = 64;

/// One triangle to index: where it came from and its corners in eye space.
#[derive(Debug, Clone, Copy)]
pub struct Triangle {
    pub draw: usize,
    pub index: usize,
    pub corners: [DVec3; 3],
}

impl Triangle {
    fn centroid(&self) -> DVec3 {
        (self.corners[0] + self.corners[1] + self.corners[2]) / 3.0
    }
}

/// Where a ray met a triangle: which draw and triangle, and the barycentric weights of its corners.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    pub draw: usize,
    pub triangle: usize,
    pub barycentric: [f64; 3],
    /// Distance along the unit ray from its origin.
    pub distance: f64,
}

#[derive(Debug, Clone, Copy)]
struct Aabb {
    lo: DVec3,
    hi: DVec3,
}

impl Aabb {
    const EMPTY: Aabb = Aabb {
        lo: DVec3::INFINITY,
        hi: DVec3::NEG_INFINITY,
    };

    fn grow(self, p: DVec3) -> Aabb {
        Aabb {
            lo: self.lo.min(p),
            hi: self.hi.max(p),
        }
    }

    /// Widened by a part in 1e9 of its size and position: far above the rounding of the slab
    /// test and of Möller–Trumbore, far below anything that costs time.
    fn padded(self) -> Aabb {
        let scale =
            (self.hi - self.lo).max_element() + self.lo.abs().max(self.hi.abs()).max_element();
        let pad = DVec3::splat(1e-9 * scale + f64::MIN_POSITIVE);
        Aabb {
            lo: self.lo - pad,
            hi: self.hi + pad,
        }
    }

    /// Where the ray enters the box, if it meets it at a distance ≥ 0. A zero direction
    /// component gives ±inf slabs; the one NaN case (origin exactly on a padded face, ray in
    /// its plane) reads as a miss, which is right because padding keeps every triangle off
    /// the faces.
    fn entry(&self, origin: DVec3, inv_dir: DVec3) -> Option<f64> {
        let t1 = (self.lo - origin) * inv_dir;
        let t2 = (self.hi - origin) * inv_dir;
        let enter = t1.min(t2).max_element().max(0.0);
        let exit = t1.max(t2).min_element();
        (enter <= exit).then_some(enter)
    }
}

/// Indices are u32: a scene runs out of memory long before 2^32 triangles.
#[derive(Debug, Clone, Copy)]
struct Node {
    bounds: Aabb,
    /// Leaf: the first of `count` triangles. Inner (`count == 0`): the second child; the first
    /// child is the next node.
    first: u32,
    count: u32,
}

#[derive(Debug, Clone, Default)]
pub struct Bvh {
    nodes: Vec<Node>,
    /// Reordered so each leaf's triangles are contiguous.
    triangles: Vec<Triangle>,
}

impl Bvh {
    pub fn new(triangles: Vec<Triangle>) -> Self {
        let mut bvh = Bvh {
            nodes: Vec::with_capacity(2 * triangles.len() / LEAF_SIZE + 1),
            triangles,
        };
        if !bvh.triangles.is_empty() {
            let centroids: Vec<DVec3> = bvh.triangles.iter().map(Triangle::centroid).collect();
            let mut order: Vec<usize> = (0..bvh.triangles.len()).collect();
            bvh.build(&mut order, 0, &centroids);
            bvh.triangles = order.iter().map(|&i| bvh.triangles[i]).collect();
        }
        bvh
    }

    /// Appends the subtree over `order` (which starts at `offset` in the final triangle order).
    fn build(&mut self, order: &mut [usize], offset: usize, centroids: &[DVec3]) {
        let bounds = order
            .iter()
            .flat_map(|&i| self.triangles[i].corners)
            .fold(Aabb::EMPTY, Aabb::grow)
            .padded();
        let node = self.nodes.len();
        self.nodes.push(Node {
            bounds,
            first: offset as u32,
            count: order.len() as u32,
        });
        if order.len() <= LEAF_SIZE {
            return;
        }
        let spread = order
            .iter()
            .map(|&i| centroids[i])
            .fold(Aabb::EMPTY, Aabb::grow);
        let axis = (spread.hi - spread.lo).max_position();
        let mid = order.len() / 2;
        // Index as tie-break: a total order, so the tree does not depend on the sort's whims.
        order.select_nth_unstable_by(mid, |&a, &b| {
            centroids[a][axis]
                .total_cmp(&centroids[b][axis])
                .then(a.cmp(&b))
        });
        let (left, right) = order.split_at_mut(mid);
        self.build(left, offset, centroids);
        let second = self.nodes.len() as u32;
        self.build(right, offset + mid, centroids);
        self.nodes[node].first = second;
        self.nodes[node].count = 0;
    }

    /// The nearest hit along the unit ray `origin + t·dir` among those `accept` allows (e.g.
    /// a depth range): the same hit that trying every triangle in order would pick.
    pub fn nearest(&self, origin: DVec3, dir: DVec3, accept: impl Fn(&Hit) -> bool) -> Option<Hit> {
        let inv_dir = dir.recip();
        self.nodes.first()?.bounds.entry(origin, inv_dir)?;
        let mut best: Option<Hit> = None;
        // Each pushed node is the sibling of one on the current path, so `top` < the depth.
        let mut stack = [0u32; MAX_DEPTH];
        let mut top = 0;
        let mut node = 0usize;
        loop {
            let n = &self.nodes[node];
            if n.count > 0 {
                let first = n.first as usize;
                for tri in &self.triangles[first..first + n.count as usize] {
                    let Some((distance, b1, b2)) = intersect(origin, dir, tri.corners) else {
                        continue;
                    };
                    let hit = Hit {
                        draw: tri.draw,
                        triangle: tri.index,
                        barycentric: [1.0 - b1 - b2, b1, b2],
                        distance,
                    };
                    if better(&hit, best.as_ref()) && accept(&hit) {
                        best = Some(hit);
                    }
                }
            } else {
                // Visit the nearer child first; push the farther one. Boxes entered beyond the
                // best hit so far are skipped (strictly beyond: an equal distance may still
                // win its tie).
                let limit = best.map_or(f64::INFINITY, |b| b.distance);
                let (a, b) = (node + 1, n.first as usize);
                let ta = self.nodes[a]
                    .bounds
                    .entry(origin, inv_dir)
                    .filter(|&t| t <= limit);
                let tb = self.nodes[b]
                    .bounds
                    .entry(origin, inv_dir)
                    .filter(|&t| t <= limit);
                let next = match (ta, tb) {
                    (Some(ta), Some(tb)) => {
                        let (near, far) = if ta <= tb { (a, b) } else { (b, a) };
                        stack[top] = far as u32;
                        top += 1;
                        Some(near)
                    }
                    (Some(_), None) => Some(a),
                    (None, Some(_)) => Some(b),
                    (None, None) => None,
                };
                if let Some(next) = next {
                    node = next;
                    continue;
                }
            }
            // Pop until a node that can still hold a nearer hit.
            loop {
                if top == 0 {
                    return best;
                }
                top -= 1;
                let candidate = stack[top] as usize;
                let limit = best.map_or(f64::INFINITY, |b| b.distance);
                if self.nodes[candidate]
                    .bounds
                    .entry(origin, inv_dir)
                    .is_some_and(|t| t <= limit)
                {
                    node = candidate;
                    break;
                }
            }
        }
    }

    /// Every triangle in its original order, tried one by one: what `nearest` must equal.
    #[cfg(test)]
    fn brute_force(&self, origin: DVec3, dir: DVec3) -> Option<Hit> {
        let mut sorted = self.triangles.clone();
        sorted.sort_by_key(|t| (t.draw, t.index));
        let mut best: Option<Hit> = None;
        for tri in &sorted {
            if let Some((distance, b1, b2)) = intersect(origin, dir, tri.corners) {
                if best.is_none_or(|b| distance < b.distance) {
                    best = Some(Hit {
                        draw: tri.draw,
                        triangle: tri.index,
                        barycentric: [1.0 - b1 - b2, b1, b2],
                        distance,
                    });
                }
            }
        }
        best
    }
}

/// Whether `hit` beats `best` in the order of a linear scan: nearer, or as near and earlier.
fn better(hit: &Hit, best: Option<&Hit>) -> bool {
    best.is_none_or(|b| {
        hit.distance < b.distance
            || (hit.distance == b.distance && (hit.draw, hit.triangle) < (b.draw, b.triangle))
    })
}

/// The ray `origin + t·dir` against a triangle: (t, b1, b2) with t > 0, two-sided, watertight
/// (Woop, Benthin & Wald 2013). The corners are sheared into the ray's frame, where each edge
/// function depends on that edge's two corners alone, so the two triangles sharing an edge
/// compute the same value with opposite signs, and a ray exactly on the edge hits both (the
/// caller's tie-break picks one) instead of slipping between them by a rounding error, as
/// Möller–Trumbore's test could.
pub fn intersect(origin: DVec3, dir: DVec3, [p0, p1, p2]: [DVec3; 3]) -> Option<(f64, f64, f64)> {
    // kz: the ray's largest axis; kx, ky the others, swapped to keep the winding.
    let abs = dir.abs();
    let kz = if abs.x >= abs.y && abs.x >= abs.z {
        0
    } else if abs.y >= abs.z {
        1
    } else {
        2
    };
    let (mut kx, mut ky) = ((kz + 1) % 3, (kz + 2) % 3);
    if dir[kz] < 0.0 {
        std::mem::swap(&mut kx, &mut ky);
    }
    let (sx, sy, sz) = (dir[kx] / dir[kz], dir[ky] / dir[kz], 1.0 / dir[kz]);
    let shear = |p: DVec3| {
        let a = p - origin;
        (a[kx] - sx * a[kz], a[ky] - sy * a[kz], sz * a[kz])
    };
    let (ax, ay, az) = shear(p0);
    let (bx, by, bz) = shear(p1);
    let (cx, cy, cz) = shear(p2);
    // Edge functions: u is p0's weight (the edge p1 p2), v p1's, w p2's.
    let u = cx * by - cy * bx;
    let v = ax * cy - ay * cx;
    let w = bx * ay - by * ax;
    if (u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0) {
        return None;
    }
    let det = u + v + w;
    if det == 0.0 {
        return None; // the ray is parallel to the triangle, or the triangle has no area
    }
    let t = (u * az + v * bz + w * cz) / det;
    (t > 0.0).then_some((t, v / det, w / det))
}

#[cfg(test)]
mod tests {
    use std::path::Path;
    use std::time::Instant;

    use super::*;
    use crate::mesh::{load_obj, torus, Mesh};

    /// A small deterministic generator (xorshift64*), so the tests need no crate.
    struct Rng(u64);

    impl Rng {
        fn unit(&mut self) -> f64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
        }

        fn in_box(&mut self, lo: DVec3, hi: DVec3) -> DVec3 {
            lo + (hi - lo) * DVec3::new(self.unit(), self.unit(), self.unit())
        }
    }

    /// The mesh placed in front of the eye (at -z), as draw `draw`.
    fn triangles(mesh: &Mesh, draw: usize, offset: DVec3) -> Vec<Triangle> {
        (0..mesh.triangle_count())
            .map(|t| Triangle {
                draw,
                index: t,
                corners: mesh
                    .triangle(t)
                    .map(|i| DVec3::from_array(mesh.positions[i].map(f64::from)) + offset),
            })
            .collect()
    }

    fn bounds(tris: &[Triangle]) -> Aabb {
        tris.iter()
            .flat_map(|t| t.corners)
            .fold(Aabb::EMPTY, Aabb::grow)
    }

    /// Random rays from the eye and from random origins, aimed into (and a bit past) the
    /// bounds: the BVH agrees with the linear scan exactly, and most rays hit something.
    fn agrees_with_brute_force(tris: Vec<Triangle>, rays: usize) {
        let b = bounds(&tris);
        let bvh = Bvh::new(tris);
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        let margin = (b.hi - b.lo) * 0.1;
        let mut hits = 0;
        for k in 0..rays {
            let origin = if k % 2 == 0 {
                DVec3::ZERO
            } else {
                rng.in_box(b.lo - (b.hi - b.lo), b.hi + (b.hi - b.lo))
            };
            let target = rng.in_box(b.lo - margin, b.hi + margin);
            let dir = (target - origin).normalize();
            let fast = bvh.nearest(origin, dir, |_| true);
            assert_eq!(fast, bvh.brute_force(origin, dir), "ray {k}");
            hits += usize::from(fast.is_some());
        }
        assert!(hits > rays / 4, "only {hits} of {rays} rays hit");
    }

    /// Watertight: rays aimed at points on the edge two triangles share (a skewed quad's
    /// diagonal, in general position) never pass between them.
    #[test]
    fn no_ray_slips_between_two_triangles_sharing_an_edge() {
        let q = [
            DVec3::new(-1.3, -0.7, -3.1),
            DVec3::new(1.1, -0.9, -2.6),
            DVec3::new(0.9, 1.2, -3.7),
            DVec3::new(-1.2, 0.8, -3.3),
        ];
        let (first, second) = ([q[0], q[1], q[2]], [q[0], q[2], q[3]]);
        let mut rng = Rng(0x9e3779b97f4a7c15);
        for _ in 0..20_000 {
            let s = rng.unit();
            let on_edge = q[0] + (q[2] - q[0]) * s;
            let origin = DVec3::new(rng.unit() - 0.5, rng.unit() - 0.5, rng.unit());
            let dir = (on_edge - origin).normalize();
            assert!(
                intersect(origin, dir, first).is_some() || intersect(origin, dir, second).is_some(),
                "the ray through {on_edge} from {origin} missed both triangles"
            );
        }
    }

    #[test]
    fn matches_brute_force_on_a_torus_mesh() {
        let mesh = torus(1.0, 0.3, 48, 24);
        let mut tris = triangles(&mesh, 0, DVec3::new(0.2, -0.1, -4.0));
        // A second draw sharing the space, so draw order and ties are exercised too.
        tris.extend(triangles(&mesh, 1, DVec3::new(0.2, -0.1, -4.0)));
        agrees_with_brute_force(tris, 4000);
    }

    #[test]
    fn matches_brute_force_on_the_teapot() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/models/teapot.obj");
        let obj = load_obj(&path).unwrap_or_else(|e| panic!("{e}"));
        let tris: Vec<Triangle> = obj
            .parts
            .iter()
            .enumerate()
            .flat_map(|(d, p)| triangles(&p.mesh, d, DVec3::new(0.0, -1.5, -8.0)))
            .collect();
        agrees_with_brute_force(tris, 1000);
    }

    #[test]
    fn depth_filter_skips_to_the_next_hit() {
        let mesh = torus(1.0, 0.3, 32, 16);
        let bvh = Bvh::new(triangles(&mesh, 0, DVec3::new(0.0, 0.0, -5.0)));
        // Along -z at x = 1, tangent to the tube's core circle: the ray enters the tube near
        // z = -4.17 and leaves it near z = -5.83, with nothing beyond.
        let origin = DVec3::new(1.0, 0.0, 0.0);
        let all = bvh
            .nearest(origin, DVec3::NEG_Z, |_| true)
            .expect("hits the tube");
        let later = bvh
            .nearest(origin, DVec3::NEG_Z, |h| h.distance > all.distance + 0.1)
            .expect("hits the tube's far side");
        assert!(later.distance > all.distance + 0.1 && later.distance < 6.0);
        assert!(bvh.nearest(origin, DVec3::NEG_Z, |_| false).is_none());
    }

    #[test]
    fn empty_and_single_triangle() {
        assert!(Bvh::new(Vec::new())
            .nearest(DVec3::ZERO, DVec3::NEG_Z, |_| true)
            .is_none());
        let tri = Triangle {
            draw: 3,
            index: 7,
            corners: [
                DVec3::new(-1.0, -1.0, -2.0),
                DVec3::new(1.0, -1.0, -2.0),
                DVec3::new(0.0, 1.0, -2.0),
            ],
        };
        let hit = Bvh::new(vec![tri])
            .nearest(DVec3::ZERO, DVec3::NEG_Z, |_| true)
            .expect("hits");
        assert_eq!((hit.draw, hit.triangle), (3, 7));
        assert!((hit.distance - 2.0).abs() < 1e-15);
        // An axis-aligned ray in the triangle's plane never hits, nor yields NaN trouble.
        assert!(Bvh::new(vec![tri])
            .nearest(DVec3::new(-5.0, 0.0, -2.0), DVec3::X, |_| true)
            .is_none());
    }

    #[test]
    fn builds_a_large_mesh_fast() {
        let mesh = torus(1.0, 0.3, 512, 128); // 131k triangles, more than the bunny's 69k
        let tris = triangles(&mesh, 0, DVec3::new(0.0, 0.0, -4.0));
        let start = Instant::now();
        let bvh = Bvh::new(tris);
        eprintln!(
            "BVH over {} triangles built in {:.1} ms",
            bvh.triangles.len(),
            start.elapsed().as_secs_f64() * 1e3
        );
        assert!(bvh.nodes.len() < bvh.triangles.len());
    }
}
