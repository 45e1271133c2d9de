//! Quadratic normal interpolation (van Overveld & Wyvill 1997, "Phong normal interpolation
//! revisited"; the mid-edge construction of PN triangles, Vlachos et al. 2001), in f64: the
//! twin of glsl/quadratic.vert and quadratic.frag, line for line.
//!
//! Per triangle, corner normals n200 = N1, n020 = N2, n002 = N3 and mid-edge vectors
//! h110 = N1 + N2 − v12·(P2 − P1), v12 = 2 (P2 − P1)·(N1 + N2) / |P2 − P1|² (and h011, h101);
//! at barycentrics (w, u, v) of corners 1, 2, 3:
//! N = n200 w² + n020 u² + n002 v² + h110 w u + h011 u v + h101 w v, renormalised.
//!
//! Unlike PN triangles, the mid-edge vectors are not normalised. The factor 2 in v12 makes the
//! field's normal at an edge's midpoint, (N1 + N2 + h110)/4, perpendicular to the edge, as a
//! curve's is where its tangent is parallel to the chord; normalising h110 (length |N1 + N2|)
//! halves its weight and undoes that. Unnormalised, the field is linear interpolation plus a
//! correction along each edge, N = Σ bᵢNᵢ − Σ bᵢbⱼ vᵢⱼ(Pⱼ − Pᵢ), which vanishes where the two
//! normals are symmetric about the edge: on a sphere it is Phong's field exactly. The tests
//! below measure both choices.

use glam::DVec3;

/// The mid-edge vector of edge i–j: Ni + Nj mirrored in the plane normal to the edge, which is
/// Ni + Nj − v·(Pj − Pi) with v = 2 (Pj − Pi)·(Ni + Nj) / |Pj − Pi|².
pub fn mid_edge(pi: DVec3, pj: DVec3, ni: DVec3, nj: DVec3) -> DVec3 {
    let s = ni + nj;
    let e = pj - pi;
    let len = e.length();
    // A zero-length edge has no direction to mirror in: keep the plain sum. (Ni = −Nj gives
    // h = 0: the edge adds nothing, and nothing here divides by |h|.)
    if len == 0.0 {
        return s;
    }
    let d = e / len;
    s - 2.0 * s.dot(d) * d
}

/// One triangle's normal field: n200, n020, n002, then h110, h011, h101.
#[derive(Debug, Clone, Copy)]
pub struct Field([DVec3; 6]);

impl Field {
    /// From the corners' positions and unit normals.
    pub fn new(p: [DVec3; 3], n: [DVec3; 3]) -> Field {
        Field([
            n[0],
            n[1],
            n[2],
            mid_edge(p[0], p[1], n[0], n[1]),
            mid_edge(p[1], p[2], n[1], n[2]),
            mid_edge(p[2], p[0], n[2], n[0]),
        ])
    }

    /// The field's (unnormalised) value at barycentrics `b` (of corners 1, 2, 3).
    pub fn value(&self, b: [f64; 3]) -> DVec3 {
        let f = &self.0;
        f[0] * (b[0] * b[0])
            + f[1] * (b[1] * b[1])
            + f[2] * (b[2] * b[2])
            + f[3] * (b[0] * b[1])
            + f[4] * (b[1] * b[2])
            + f[5] * (b[2] * b[0])
    }

    /// The unit normal at barycentrics `b`.
    #[cfg(test)]
    pub fn normal(&self, b: [f64; 3]) -> DVec3 {
        self.value(b).normalize()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::{Mesh, Shape};

    /// Barycentrics strictly inside a triangle: the grid of step 1/6 without its border.
    fn interior() -> Vec<[f64; 3]> {
        let k = 6;
        let mut out = Vec::new();
        for i in 1..k {
            for j in 1..k - i {
                let (u, v) = (f64::from(i) / f64::from(k), f64::from(j) / f64::from(k));
                out.push([1.0 - u - v, u, v]);
            }
        }
        out
    }

    /// Mean and max angle (degrees) between a field and the true normal at the point of the
    /// surface that `truth` maps each interior point of each triangle to.
    fn angle_error(
        mesh: &Mesh,
        field: impl Fn([DVec3; 3], [DVec3; 3], [f64; 3]) -> DVec3,
        truth: impl Fn(DVec3) -> DVec3,
    ) -> (f64, f64) {
        let v = |a: [f32; 3]| DVec3::from_array(a.map(f64::from));
        let (mut sum, mut max, mut count) = (0.0, 0.0f64, 0);
        for t in 0..mesh.triangle_count() {
            let corners = mesh.triangle(t);
            let p = corners.map(|i| v(mesh.positions[i]));
            let n = corners.map(|i| v(mesh.normals[i]).normalize());
            for b in interior() {
                let point = p[0] * b[0] + p[1] * b[1] + p[2] * b[2];
                let cos = field(p, n, b)
                    .dot(truth(point).normalize())
                    .clamp(-1.0, 1.0);
                let angle = cos.acos().to_degrees();
                sum += angle;
                max = max.max(angle);
                count += 1;
            }
        }
        (sum / f64::from(count), max)
    }

    fn linear(_: [DVec3; 3], n: [DVec3; 3], b: [f64; 3]) -> DVec3 {
        (n[0] * b[0] + n[1] * b[1] + n[2] * b[2]).normalize()
    }

    fn quadratic(p: [DVec3; 3], n: [DVec3; 3], b: [f64; 3]) -> DVec3 {
        Field::new(p, n).normal(b)
    }

    /// PN triangles' weighting, with normalised mid-edge normals: what the tests compare against.
    fn pn_normalised(p: [DVec3; 3], n: [DVec3; 3], b: [f64; 3]) -> DVec3 {
        let Field(mut f) = Field::new(p, n);
        for h in &mut f[3..] {
            *h = h.normalize_or_zero();
        }
        Field(f).normal(b)
    }

    #[test]
    fn mid_edge_is_perpendicular_to_the_edge_at_its_midpoint() {
        let (pi, pj) = (DVec3::ZERO, DVec3::new(1.0, 0.3, 0.0));
        let (ni, nj) = (DVec3::Y, DVec3::new(0.2, 1.0, 0.1).normalize());
        let f = Field::new([pi, pj, DVec3::Z], [ni, nj, DVec3::Y]);
        assert!(f.normal([0.5, 0.5, 0.0]).dot(pj - pi).abs() < 1e-12);
        // Degenerate input stays finite: a zero-length edge, opposite normals.
        assert_eq!(mid_edge(pi, pi, ni, nj), ni + nj);
        assert_eq!(mid_edge(pi, pj, ni, -ni), DVec3::ZERO);
    }

    /// On the torus (R = 1, r = 0.35, `segments` × `segments`/2, exact vertex normals), the
    /// field's error against the true normal at the nearest point of the torus, which is the
    /// direction from the tube's core circle to the point.
    #[test]
    fn quadratic_field_beats_linear_on_a_coarse_torus() {
        let core = |p: DVec3| p - DVec3::new(p.x, 0.0, p.z).normalize();
        // Measured (mean°, max°): 8 segments linear (10.7, 19.3), quadratic (6.7, 14.0),
        // PN-normalised (7.4, 15.2); 16: linear (2.13, 4.48), quadratic (1.27, 2.79), PN (2.05,
        // 4.30); 24: linear (0.91, 1.99), quadratic (0.54, 1.18), PN (1.16, 2.70): the
        // unnormalised field cuts both by about 40 % at every tessellation; PN's falls behind
        // linear from 24 segments.
        for segments in [8, 16, 24] {
            let mesh = Shape::Torus {
                major_radius: 1.0,
                minor_radius: 0.35,
                segments,
                sides: segments / 2,
            }
            .mesh();
            let (lin_mean, lin_max) = angle_error(&mesh, linear, core);
            let (q_mean, q_max) = angle_error(&mesh, quadratic, core);
            let (pn_mean, _) = angle_error(&mesh, pn_normalised, core);
            eprintln!(
                "torus {segments}: linear {lin_mean:.3}° / {lin_max:.3}°, quadratic {q_mean:.3}° / {q_max:.3}°, PN {pn_mean:.3}°"
            );
            assert!(
                q_mean < 0.7 * lin_mean,
                "{segments}: mean {q_mean} vs {lin_mean}"
            );
            assert!(
                q_max < 0.8 * lin_max,
                "{segments}: max {q_max} vs {lin_max}"
            );
            assert!(q_mean < pn_mean, "{segments}: {q_mean} vs PN {pn_mean}");
        }
    }

    /// On a sphere with exact vertex normals, linear interpolation is already exact against the
    /// radial projection normalize(P) of the flat point (Σ bᵢNᵢ = Σ bᵢPᵢ = P); the field keeps
    /// that exactness. PN's normalised weighting does not: measured 1.66° mean, 3.34° max at 8
    /// segments, 0.88° / 1.81° at 16.
    #[test]
    fn quadratic_field_is_exact_on_a_sphere() {
        for segments in [8, 16] {
            let mesh = Shape::Sphere {
                segments,
                rings: segments / 2,
            }
            .mesh();
            let radial = |p: DVec3| p;
            let (lin_mean, _) = angle_error(&mesh, linear, radial);
            let (_, q_max) = angle_error(&mesh, quadratic, radial);
            let (pn_mean, _) = angle_error(&mesh, pn_normalised, radial);
            eprintln!("sphere {segments}: linear {lin_mean:.2e}°, quadratic max {q_max:.2e}°, PN {pn_mean:.3}°");
            // f32 vertices: exact up to their rounding.
            assert!(
                lin_mean < 1e-3 && q_max < 1e-3,
                "{segments}: {lin_mean} {q_max}"
            );
            assert!(pn_mean > 0.5, "{segments}: PN {pn_mean}");
        }
    }
}
