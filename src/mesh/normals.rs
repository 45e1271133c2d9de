//! Vertex normals from triangle geometry: weighted sums of face normals, split at creases.

use std::collections::HashMap;

use glam::DVec3;
use serde::Deserialize;

use super::Mesh;

/// Face normals shorter than this (before normalising) belong to degenerate triangles.
const DEGENERATE_CROSS: f64 = 1e-20;
/// A weighted sum of unit normals shorter than this has no meaningful direction (opposite
/// faces cancel).
const CANCELLED_SUM: f64 = 1e-6;
/// The normal given to a vertex that no usable triangle touches: an arbitrary but unit and
/// deterministic choice, so shading stays finite rather than NaN.
const FALLBACK: [f32; 3] = [0.0, 0.0, 1.0];

/// How much each face's unit normal counts in the normal of a vertex it touches.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Weighting {
    /// Once per face, whatever its size: the seeds' normalised sum of face normals.
    #[default]
    Uniform,
    /// By the face's area (the sum of the unnormalised cross products).
    Area,
    /// By the face's angle at the vertex (Thürmer & Wüthrich 1998), so the result does not
    /// depend on how a flat region happens to be triangulated.
    Angle,
}

/// Where a mesh's normals come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum NormalSource {
    /// The mesh's own: an OBJ file's normals where it has them (else generated), a procedural
    /// shape's exact ones.
    #[default]
    File,
    /// Always generated from the triangles.
    Generate,
}

/// How a mesh gets its vertex normals.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct NormalOptions {
    pub source: NormalSource,
    pub weighting: Weighting,
    /// Faces whose normals differ by this angle or more, in degrees, do not smooth into each
    /// other across their shared edge; `None` smooths everywhere.
    pub crease_deg: Option<f64>,
    /// Whether vertices with identical coordinates are one point when averaging; `None` takes
    /// the mesh kind's default ([`NormalOptions::generation`]).
    pub weld: Option<bool>,
}

/// Welding where the scene does not say: an OBJ file's vertex indices are its topology (two
/// `v` lines are two vertices, as in GL, Blender and the peers), while a procedural shape's
/// repeated vertices are only its generator's seams.
pub const OBJ_WELD_DEFAULT: bool = false;
/// See [`OBJ_WELD_DEFAULT`].
pub const SHAPE_WELD_DEFAULT: bool = true;

impl NormalOptions {
    /// Whether generating changes anything over the default (uniform weighting, no crease, the
    /// mesh's own welding).
    pub fn is_custom_generation(&self) -> bool {
        self.weighting != Weighting::default() || self.crease_deg.is_some() || self.weld.is_some()
    }

    /// What generating does: this weighting and crease, welded as `weld` says or, where it
    /// says nothing, as `weld_default` (the mesh kind's: [`OBJ_WELD_DEFAULT`],
    /// [`SHAPE_WELD_DEFAULT`]).
    pub fn generation(&self, weld_default: bool) -> Generation {
        Generation {
            weighting: self.weighting,
            crease_deg: self.crease_deg,
            weld: self.weld.unwrap_or(weld_default),
        }
    }

    /// `mesh`, whose own normals are exact (a procedural shape's), with normals generated from
    /// its triangles where the source is [`NormalSource::Generate`] (welded unless `weld` is
    /// false).
    pub fn apply(&self, mesh: Mesh) -> Mesh {
        match self.source {
            NormalSource::File => mesh,
            NormalSource::Generate => {
                let generation = self.generation(SHAPE_WELD_DEFAULT);
                generate_normals(&mesh.positions, &mesh.indices, &[], &generation)
            }
        }
    }
}

/// What [`generate_normals`] does: the weighting, the crease and whether equal coordinates are
/// one point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Generation {
    pub weighting: Weighting,
    pub crease_deg: Option<f64>,
    pub weld: bool,
}

impl Default for Generation {
    /// Uniform weighting, smooth everywhere, welded.
    fn default() -> Self {
        Generation {
            weighting: Weighting::Uniform,
            crease_deg: None,
            weld: true,
        }
    }
}

/// One unit normal per position, smooth everywhere with uniform weighting and welded: the
/// normals of [`generate_normals`] with [`Generation::default`] (which keeps positions and
/// indices as they are).
pub fn vertex_normals(positions: &[[f32; 3]], indices: &[u32]) -> Vec<[f32; 3]> {
    generate_normals(positions, indices, &[], &Generation::default()).normals
}

/// Vertex normals for a triangle mesh: at each vertex, the normalised weighted sum of the unit
/// normals of the faces around it. Faces are counter-clockwise seen from outside, their normal
/// being `cross(p1 - p0, p2 - p0)`.
///
/// `polygon` gives, per triangle, the polygon it was cut from: consecutive triangles with the
/// same number are one polygon (an OBJ quad is two). Uniform weighting counts each polygon
/// once at each of its vertices, with its unit normal (the normalised sum of its triangles'
/// cross products, Newell's normal for a fan); area and angle weighting do not depend on the
/// cut anyway. Empty: every triangle is a polygon of its own.
///
/// With `weld`, vertices with exactly the same coordinates are one point (loaders split vertices
/// at texture seams, and some files repeat them at patch seams; treating the copies apart shows
/// the seam); without it, the vertex indices alone say which faces meet. With `crease_deg`, the
/// faces around a point fall into smooth groups: two faces sharing an edge there are in one
/// group when their normals differ by less than `crease_deg`. Each group gets its own vertex:
/// the first group to use an input vertex keeps it, others get copies appended after the input
/// positions. Without a crease nothing is split and positions and indices come back as given.
///
/// Degenerate triangles (zero area or non-finite) add nothing to any normal and split nothing;
/// their corners take the normal of a usable face's group at the same point. A vertex with no
/// usable face, or whose face normals cancel, gets `[0, 0, 1]`. Triangles with an index out of
/// range are dropped.
pub fn generate_normals(
    positions: &[[f32; 3]],
    indices: &[u32],
    polygon: &[u32],
    generation: &Generation,
) -> Mesh {
    let n = positions.len();
    // A `polygon` of the wrong length says nothing usable: every triangle its own polygon.
    let polygon_of = |t: usize| {
        if polygon.len() == indices.len() / 3 {
            polygon[t]
        } else {
            t as u32
        }
    };
    let (indices, polygon): (Vec<u32>, Vec<u32>) = indices
        .chunks_exact(3)
        .enumerate()
        .filter(|(_, t)| t.iter().all(|&i| (i as usize) < n))
        .flat_map(|(t, tri)| tri.iter().map(move |&i| (i, polygon_of(t))))
        .unzip();
    let at = |c: usize| DVec3::from(positions[indices[c] as usize].map(f64::from));
    let faces: Vec<Option<Face>> = (0..indices.len() / 3)
        .map(|t| Face::new([at(3 * t), at(3 * t + 1), at(3 * t + 2)]))
        .collect();
    let (point, points) = if generation.weld {
        let (weld, points) = weld(positions);
        (indices.iter().map(|&v| weld[v as usize]).collect(), points)
    } else {
        (indices.clone(), n)
    };
    let (group, group_count) = match generation.crease_deg {
        None => (point, points),
        Some(deg) => crease_groups(&point, points, &faces, deg.to_radians().cos()),
    };

    let mut sums = vec![DVec3::ZERO; group_count];
    let mut add = |g: u32, w: f64, n: DVec3| sums[g as usize] += w * n;
    // Triangles in polygons: runs of equal numbers (one corner of `polygon` per index).
    let triangles: Vec<usize> = (0..faces.len()).collect();
    for run in triangles.chunk_by(|&a, &b| polygon[3 * a] == polygon[3 * b]) {
        match generation.weighting {
            Weighting::Uniform => {
                // The polygon's unit normal, once at each of its vertex groups.
                let usable = || {
                    run.iter()
                        .filter_map(|&t| faces[t].as_ref().map(|f| (t, f)))
                };
                let mut area = DVec3::ZERO;
                for (_, f) in usable() {
                    area += f.cross_len * f.unit;
                }
                let len = area.length();
                let unit = match run {
                    [t] => faces[*t].as_ref().map(|f| f.unit),
                    _ => (len > DEGENERATE_CROSS).then(|| area / len),
                };
                let Some(unit) = unit else { continue };
                let mut seen: Vec<u32> = Vec::new();
                for (t, _) in usable() {
                    for &g in &group[3 * t..3 * t + 3] {
                        if !seen.contains(&g) {
                            seen.push(g);
                            add(g, 1.0, unit);
                        }
                    }
                }
            }
            Weighting::Area | Weighting::Angle => {
                for &t in run {
                    let Some(face) = &faces[t] else { continue };
                    let weights = if generation.weighting == Weighting::Area {
                        [face.cross_len; 3]
                    } else {
                        let p = [at(3 * t), at(3 * t + 1), at(3 * t + 2)];
                        let (a0, a1) = (angle(p[0], p[1], p[2]), angle(p[1], p[2], p[0]));
                        [a0, a1, std::f64::consts::PI - a0 - a1]
                    };
                    for (k, w) in weights.into_iter().enumerate() {
                        add(group[3 * t + k], w, face.unit);
                    }
                }
            }
        }
    }
    let normals: Vec<[f32; 3]> = sums.into_iter().map(unit_or_fallback).collect();

    // Each input vertex keeps its slot for the first group that uses it; a vertex used by
    // several groups gets one copy per further group.
    let mut out = Mesh {
        positions: positions.to_vec(),
        normals: vec![FALLBACK; n],
        indices: Vec::with_capacity(indices.len()),
    };
    let mut owner = vec![u32::MAX; n];
    let mut copies: HashMap<(u32, u32), u32> = HashMap::new();
    for (&v, &g) in indices.iter().zip(&group) {
        let slot = &mut owner[v as usize];
        let id = if *slot == u32::MAX || *slot == g {
            *slot = g;
            out.normals[v as usize] = normals[g as usize];
            v
        } else {
            *copies.entry((v, g)).or_insert_with(|| {
                out.positions.push(positions[v as usize]);
                out.normals.push(normals[g as usize]);
                (out.positions.len() - 1) as u32
            })
        };
        out.indices.push(id);
    }
    out
}

/// A usable triangle: its unit normal and the length of its cross product (twice its area).
struct Face {
    unit: DVec3,
    cross_len: f64,
}

impl Face {
    fn new(p: [DVec3; 3]) -> Option<Face> {
        let n = (p[1] - p[0]).cross(p[2] - p[0]);
        let len = n.length();
        if !len.is_finite() || len <= DEGENERATE_CROSS {
            return None;
        }
        Some(Face {
            unit: n / len,
            cross_len: len,
        })
    }
}

/// The angle at `p` of the triangle `p`, `q`, `r`, in radians. atan2 stays accurate near 0
/// and π, where acos of the dot product does not.
fn angle(p: DVec3, q: DVec3, r: DVec3) -> f64 {
    let (e1, e2) = (q - p, r - p);
    e1.cross(e2).length().atan2(e1.dot(e2))
}

/// One id per position, equal for positions with the same coordinates (−0 equals +0), and
/// the number of distinct ids.
fn weld(positions: &[[f32; 3]]) -> (Vec<u32>, usize) {
    let mut ids: HashMap<[u32; 3], u32> = HashMap::with_capacity(positions.len());
    let weld = positions
        .iter()
        .map(|p| {
            let next = ids.len() as u32;
            *ids.entry(p.map(|c| (c + 0.0).to_bits())).or_insert(next)
        })
        .collect();
    (weld, ids.len())
}

/// The smooth group of every corner (3 per triangle, `point` giving each corner's welded
/// point, of `points`) and the number of groups. Corners at one point are in one group when
/// their faces are joined by a chain of edges at that point across which the normals differ
/// by less than the crease angle (`cos_crease` its cosine).
fn crease_groups(
    point: &[u32],
    points: usize,
    faces: &[Option<Face>],
    cos_crease: f64,
) -> (Vec<u32>, usize) {
    // The corners at each point, `fan[start[p]..start[p + 1]]`, by a counting sort.
    let mut start = vec![0usize; points + 1];
    for &p in point {
        start[p as usize + 1] += 1;
    }
    for p in 0..points {
        start[p + 1] += start[p];
    }
    let mut next = start.clone();
    let mut fan = vec![0usize; point.len()];
    for (c, &p) in point.iter().enumerate() {
        fan[next[p as usize]] = c;
        next[p as usize] += 1;
    }

    let mut sets = UnionFind::new(point.len());
    let unit = |c: usize| faces[c / 3].as_ref().map(|f| f.unit);
    // One fan's edges: (the point at the edge's other end, the corner), sorted so that the
    // faces sharing an edge lie together.
    let mut edges: Vec<(u32, usize)> = Vec::new();
    for p in 0..points {
        let corners = &fan[start[p]..start[p + 1]];
        edges.clear();
        for &c in corners.iter().filter(|&&c| unit(c).is_some()) {
            let (first, k) = (c - c % 3, c % 3);
            // A usable face has three distinct points (equal ones give zero area).
            edges.push((point[first + (k + 1) % 3], c));
            edges.push((point[first + (k + 2) % 3], c));
        }
        edges.sort_unstable();
        for run in edges.chunk_by(|x, y| x.0 == y.0) {
            // Two faces on a manifold edge; every pair where more meet (non-manifold).
            for (i, &(_, a)) in run.iter().enumerate() {
                for &(_, b) in &run[i + 1..] {
                    if let (Some(na), Some(nb)) = (unit(a), unit(b)) {
                        if na.dot(nb) > cos_crease {
                            sets.union(a, b);
                        }
                    }
                }
            }
        }
        // A degenerate face's corner joins the first usable corner here (or, where there is
        // none, the first corner), so it takes a neighbour's normal.
        let anchor = corners.iter().find(|&&c| unit(c).is_some());
        if let Some(&anchor) = anchor.or(corners.first()) {
            for &c in corners.iter().filter(|&&c| unit(c).is_none()) {
                sets.union(anchor, c);
            }
        }
    }
    // Number the sets in the order their first corner appears.
    let mut id = vec![u32::MAX; point.len()];
    let mut count = 0;
    let group = (0..point.len())
        .map(|c| {
            let root = sets.find(c);
            if id[root] == u32::MAX {
                id[root] = count;
                count += 1;
            }
            id[root]
        })
        .collect();
    (group, count as usize)
}

/// Disjoint sets of corners, with path halving.
struct UnionFind {
    parent: Vec<u32>,
}

impl UnionFind {
    fn new(n: usize) -> Self {
        UnionFind {
            parent: (0..n as u32).collect(),
        }
    }

    fn find(&mut self, mut x: usize) -> usize {
        while self.parent[x] as usize != x {
            let grandparent = self.parent[self.parent[x] as usize];
            self.parent[x] = grandparent;
            x = grandparent as usize;
        }
        x
    }

    fn union(&mut self, a: usize, b: usize) {
        let (a, b) = (self.find(a), self.find(b));
        // Either root would do: groups are numbered by their first corner afterwards.
        let (low, high) = (a.min(b), a.max(b));
        self.parent[high] = low as u32;
    }
}

fn unit_or_fallback(s: DVec3) -> [f32; 3] {
    let len = s.length();
    if len > CANCELLED_SUM {
        (s / len).as_vec3().to_array()
    } else {
        FALLBACK
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::sphere;

    /// Welded, each triangle its own polygon.
    fn generate(
        positions: &[[f32; 3]],
        indices: &[u32],
        weighting: Weighting,
        crease_deg: Option<f64>,
    ) -> Mesh {
        let generation = Generation {
            weighting,
            crease_deg,
            weld: true,
        };
        generate_normals(positions, indices, &[], &generation)
    }

    fn close(a: [f32; 3], b: [f32; 3]) -> bool {
        (0..3).all(|i| (a[i] - b[i]).abs() < 1e-6)
    }

    fn normalized(v: impl Into<DVec3>) -> [f32; 3] {
        let v = v.into();
        (v / v.length()).as_vec3().to_array()
    }

    /// A cube of 8 shared corners at ±1, each face two triangles, counter-clockwise outside.
    fn cube() -> (Vec<[f32; 3]>, Vec<u32>) {
        let corner = |i: u32| {
            let c = |bit: u32| if i & bit != 0 { 1.0 } else { -1.0 };
            [c(1), c(2), c(4)]
        };
        let quads = [
            [0, 4, 6, 2], // -x
            [1, 3, 7, 5], // +x
            [0, 1, 5, 4], // -y
            [2, 6, 7, 3], // +y
            [0, 2, 3, 1], // -z
            [4, 5, 7, 6], // +z
        ];
        let indices = quads
            .iter()
            .flat_map(|q| [q[0], q[1], q[2], q[0], q[2], q[3]])
            .collect();
        ((0..8).map(corner).collect(), indices)
    }

    /// The unit normal of triangle `t` of `mesh`, from its positions.
    fn face_normal(mesh: &Mesh, t: usize) -> [f32; 3] {
        let p = mesh
            .triangle(t)
            .map(|i| DVec3::from(mesh.positions[i].map(f64::from)));
        normalized((p[1] - p[0]).cross(p[2] - p[0]))
    }

    #[test]
    fn single_triangle_faces_its_winding() {
        let p = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        let n = vertex_normals(&p, &[0, 1, 2]);
        assert!(n.iter().all(|&v| close(v, [0.0, 0.0, 1.0])));
        let n = vertex_normals(&p, &[0, 2, 1]);
        assert!(n.iter().all(|&v| close(v, [0.0, 0.0, -1.0])));
    }

    #[test]
    fn closed_cube_normals_point_outward() {
        // 8 shared corners, so each corner averages three faces (some through two triangles):
        // the normal must point into the corner's own octant.
        let (p, indices) = cube();
        let n = vertex_normals(&p, &indices);
        for (pos, normal) in p.iter().zip(&n) {
            let len = normal.iter().map(|c| c * c).sum::<f32>().sqrt();
            assert!((len - 1.0).abs() < 1e-6, "{normal:?} is not unit");
            assert!(
                (0..3).all(|i| normal[i] * pos[i] > 0.1),
                "{pos:?} -> {normal:?}"
            );
        }
    }

    #[test]
    fn degenerate_triangles_are_skipped() {
        let p = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [2.0, 0.0, 0.0], // collinear with 0 and 1
            [f32::NAN, 0.0, 0.0],
        ];
        // A good triangle, a zero-area one, a repeated-vertex one, a NaN one, an out-of-range one.
        let indices = [0, 1, 2, 0, 1, 3, 1, 1, 2, 0, 4, 2, 0, 1, 9];
        let n = vertex_normals(&p, &indices);
        for v in [0, 1, 2] {
            assert!(close(n[v], [0.0, 0.0, 1.0]));
        }
        // Vertices 3 and 4 touch only skipped faces.
        assert_eq!(n[3], FALLBACK);
        assert_eq!(n[4], FALLBACK);

        // With a crease too; the out-of-range triangle is dropped, the rest kept.
        let m = generate(&p, &indices, Weighting::Angle, Some(30.0));
        assert_eq!(m.indices, indices[..12]);
        assert_eq!(m.positions.len(), 5);
        for v in [0, 1, 2] {
            assert!(close(m.normals[v], [0.0, 0.0, 1.0]));
        }
        assert_eq!(m.normals[3], FALLBACK);
    }

    #[test]
    fn cancelling_and_unused_vertices_get_the_fallback() {
        let p = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [5.0, 5.0, 5.0],
        ];
        // The same triangle both ways round: its normals cancel.
        let n = vertex_normals(&p, &[0, 1, 2, 0, 2, 1]);
        assert_eq!(n, vec![FALLBACK; 4]);
    }

    #[test]
    fn weightings_on_a_fan() {
        // Two faces at the origin: A in z = 0 (normal +z, angle 90° there, |cross| 1) and
        // B in x = 0 (normal +x, angle 45° there, |cross| 4).
        let p = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 2.0, 0.0],
            [0.0, 2.0, 2.0],
        ];
        let indices = [0, 1, 2, 0, 3, 4];
        let at_origin = |w| generate(&p, &indices, w, None).normals[0];
        let uniform = at_origin(Weighting::Uniform);
        let area = at_origin(Weighting::Area);
        let angle = at_origin(Weighting::Angle);
        assert!(close(uniform, normalized([1.0, 0.0, 1.0])), "{uniform:?}");
        assert!(close(area, normalized([4.0, 0.0, 1.0])), "{area:?}");
        // π/4 for B, π/2 for A.
        assert!(close(angle, normalized([1.0, 0.0, 2.0])), "{angle:?}");
    }

    #[test]
    fn cube_splits_at_a_crease() {
        let (p, indices) = cube();
        for weighting in [Weighting::Uniform, Weighting::Area, Weighting::Angle] {
            let m = generate(&p, &indices, weighting, Some(30.0));
            assert_eq!(m.positions.len(), 24, "{weighting:?}: 8 corners × 3 faces");
            assert_eq!(m.indices.len(), indices.len());
            for t in 0..m.triangle_count() {
                let face = face_normal(&m, t);
                assert!(face.iter().map(|c| c.abs()).sum::<f32>() == 1.0);
                for v in m.triangle(t) {
                    assert_eq!(m.normals[v], face, "{weighting:?}: triangle {t}");
                }
            }
        }
    }

    #[test]
    fn cube_without_crease_keeps_its_corners() {
        // Two triangles of a face meet at two of its corners: only angle weighting counts the
        // face the same at all four (90° each), giving the exact diagonal.
        let (p, indices) = cube();
        let m = generate(&p, &indices, Weighting::Angle, None);
        assert_eq!(m.positions, p);
        assert_eq!(m.indices, indices);
        for (pos, n) in p.iter().zip(&m.normals) {
            let diagonal = normalized(pos.map(f64::from));
            assert!(close(*n, diagonal), "{pos:?} -> {n:?}");
        }
        let uniform = generate(&p, &indices, Weighting::Uniform, None).normals;
        let off = p
            .iter()
            .zip(&uniform)
            .filter(|(pos, n)| !close(**n, normalized(pos.map(f64::from))));
        assert!(
            off.count() > 0,
            "uniform weighting counts triangles where it is not told the polygons"
        );
    }

    #[test]
    fn uniform_weighting_counts_each_quad_once() {
        // Told that triangles 2q and 2q + 1 are quad q, every corner sums its three faces'
        // normals once each, e.g. (1, 1, 1) at (1, 1, 1): the exact diagonal, 1/√3 per axis.
        let (p, indices) = cube();
        let quads: Vec<u32> = (0..12).map(|t| t / 2).collect();
        let generation = Generation::default();
        let m = generate_normals(&p, &indices, &quads, &generation);
        for (pos, n) in p.iter().zip(&m.normals) {
            let diagonal = pos.map(|c| c / 3f32.sqrt());
            assert!(close(*n, diagonal), "{pos:?} -> {n:?}");
        }
        // A polygon list of the wrong length is ignored: each triangle counts.
        let ignored = generate_normals(&p, &indices, &quads[1..], &generation);
        assert_eq!(ignored.normals, vertex_normals(&p, &indices));
    }

    #[test]
    fn without_weld_equal_coordinates_stay_apart() {
        // Two triangles sharing the coordinates of an edge under other vertex numbers, folded
        // 90°: A = (0, 1, 2) with normal +z, B = (3, 4, 5) with normal +x. Unwelded, each
        // vertex has one face; welded, the edge's copies get (1, 0, 1)/√2.
        let p = [
            [0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [-1.0, 0.0, 0.0],
            [0.0, 0.0, 0.0],
            [0.0, 0.0, -1.0],
            [0.0, 1.0, 0.0],
        ];
        let indices = [0, 1, 2, 3, 4, 5];
        let apart = Generation {
            weld: false,
            ..Generation::default()
        };
        let m = generate_normals(&p, &indices, &[], &apart);
        for v in 0..3 {
            assert!(
                close(m.normals[v], [0.0, 0.0, 1.0]),
                "{v}: {:?}",
                m.normals[v]
            );
            assert!(close(m.normals[v + 3], [1.0, 0.0, 0.0]), "{}", v + 3);
        }
        let h = normalized([1.0, 0.0, 1.0]);
        let welded = vertex_normals(&p, &indices);
        for v in [0, 1, 3, 5] {
            assert!(close(welded[v], h), "{v}: {:?}", welded[v]);
        }
    }

    #[test]
    fn smooth_sphere_is_not_split() {
        // 32 × 16: neighbouring faces differ by at most ~12°.
        let s = sphere(32, 16);
        for weighting in [Weighting::Uniform, Weighting::Area, Weighting::Angle] {
            let m = generate(&s.positions, &s.indices, weighting, Some(30.0));
            assert_eq!(m.positions.len(), s.positions.len(), "{weighting:?}");
            assert_eq!(m.indices, s.indices);
            let smooth = generate(&s.positions, &s.indices, weighting, None);
            assert_eq!(m.normals, smooth.normals);
            // Close to the exact normals (the generated ones lean by at most ~1°).
            for (n, exact) in m.normals.iter().zip(&s.normals) {
                let cos: f32 = (0..3).map(|i| n[i] * exact[i]).sum();
                assert!(cos > 0.999, "{weighting:?}: {n:?} vs {exact:?}");
            }
        }
    }

    #[test]
    fn duplicated_coordinates_are_welded() {
        // Two faces sharing an edge, each with its own copies of the edge's two vertices (as a
        // loader leaves a texture seam): a gentle fold of 10°, then a sharp one of 90°.
        for (fold_deg, crease_splits) in [(10.0f64, false), (90.0, true)] {
            let (s, c) = (
                fold_deg.to_radians().sin() as f32,
                fold_deg.to_radians().cos() as f32,
            );
            let p = [
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.5, 1.0, 0.0], // face A in z = 0
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.5, -c, s], // face B, folded about the x axis
            ];
            let indices = [0, 1, 2, 4, 3, 5];
            let a = [0.0, 0.0, 1.0];
            let b = normalized([0.0, f64::from(s), f64::from(c)]);
            let average = normalized([0.0, f64::from(s), 1.0 + f64::from(c)]);

            let smooth = generate(&p, &indices, Weighting::Uniform, None);
            for v in [0, 1, 3, 4] {
                assert!(close(smooth.normals[v], average), "{fold_deg}°: vertex {v}");
            }
            let m = generate(&p, &indices, Weighting::Uniform, Some(30.0));
            assert_eq!(m.positions.len(), 6, "copies already exist; nothing to add");
            let (expect_a, expect_b) = if crease_splits {
                (a, b)
            } else {
                (average, average)
            };
            for v in [0, 1] {
                assert!(close(m.normals[v], expect_a), "{fold_deg}°: vertex {v}");
            }
            for v in [3, 4] {
                assert!(close(m.normals[v], expect_b), "{fold_deg}°: vertex {v}");
            }
        }
    }

    #[test]
    fn faces_meeting_at_one_point_only_stay_apart() {
        // Two triangles touching at a vertex, sharing no edge, in one plane: with a crease they
        // are two fans (two vertices); without one, one smooth vertex.
        let p = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [-1.0, 0.0, 0.0],
            [0.0, -1.0, 0.0],
        ];
        let indices = [0, 1, 2, 0, 3, 4];
        assert_eq!(
            generate(&p, &indices, Weighting::Uniform, None)
                .positions
                .len(),
            5
        );
        let m = generate(&p, &indices, Weighting::Uniform, Some(30.0));
        assert_eq!(m.positions.len(), 6);
        assert_eq!(m.indices, [0, 1, 2, 5, 3, 4]);
        assert!(m.normals.iter().all(|&n| close(n, [0.0, 0.0, 1.0])));
    }
}
