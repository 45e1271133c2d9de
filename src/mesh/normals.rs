//! Smooth vertex normals from triangle geometry.

/// Face normals shorter than this (before normalising) belong to degenerate triangles.
const DEGENERATE_CROSS: f64 = 1e-20;
/// A sum of unit normals shorter than this has no meaningful direction (opposite faces cancel).
const CANCELLED_SUM: f64 = 1e-6;
/// The normal given to a vertex that no usable triangle touches: an arbitrary but unit and
/// deterministic choice, so shading stays finite rather than NaN.
const FALLBACK: [f32; 3] = [0.0, 0.0, 1.0];

/// One unit normal per position: the normalised sum of the unit face normals of the triangles
/// that use it, so each face counts the same whatever its area. Faces are counter-clockwise
/// seen from outside, their normal being `cross(p1 - p0, p2 - p0)`.
///
/// Degenerate triangles (zero area or non-finite) and triangles with an index out of range are
/// skipped. A vertex left with no usable face, or whose face normals cancel, gets `[0, 0, 1]`.
pub fn vertex_normals(positions: &[[f32; 3]], indices: &[u32]) -> Vec<[f32; 3]> {
    let mut sums = vec![[0.0f64; 3]; positions.len()];
    for tri in indices.chunks_exact(3) {
        let corner = |k: usize| positions.get(tri[k] as usize).map(|p| p.map(f64::from));
        let (Some(p0), Some(p1), Some(p2)) = (corner(0), corner(1), corner(2)) else {
            continue;
        };
        let n = cross(sub(p1, p0), sub(p2, p0));
        let len = length(n);
        if !len.is_finite() || len <= DEGENERATE_CROSS {
            continue;
        }
        for &i in tri {
            let s = &mut sums[i as usize];
            for axis in 0..3 {
                s[axis] += n[axis] / len;
            }
        }
    }
    sums.into_iter()
        .map(|s| {
            let len = length(s);
            if len > CANCELLED_SUM {
                s.map(|c| (c / len) as f32)
            } else {
                FALLBACK
            }
        })
        .collect()
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn length(a: [f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: [f32; 3], b: [f32; 3]) -> bool {
        (0..3).all(|i| (a[i] - b[i]).abs() < 1e-6)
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
        let mut p = Vec::new();
        for i in 0..8 {
            let c = |bit: u32| if i & bit != 0 { 1.0 } else { -1.0 };
            p.push([c(1), c(2), c(4)]);
        }
        // Each face as a quad, counter-clockwise seen from outside.
        let quads = [
            [0, 4, 6, 2], // -x
            [1, 3, 7, 5], // +x
            [0, 1, 5, 4], // -y
            [2, 6, 7, 3], // +y
            [0, 2, 3, 1], // -z
            [4, 5, 7, 6], // +z
        ];
        let indices: Vec<u32> = quads
            .iter()
            .flat_map(|q| [q[0], q[1], q[2], q[0], q[2], q[3]])
            .collect();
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
}
