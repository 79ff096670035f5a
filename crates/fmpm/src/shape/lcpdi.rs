//! lCPDI: the corners of the deformed particle domain and their weights (also used by B2CPDI).
//!
//! The domain x_p + ξ_1 r_1 + ξ_2 r_2 (+ ξ_3 r_3), ξ ∈ [−1, 1]^D, is one bilinear (trilinear)
//! element whose corner functions M_c = Π_a (1 + s_a ξ_a)/2 interpolate the grid functions.
//! Integrating them over the parallelogram (parallelepiped), with J = [r_1 r_2 (r_3)]:
//!
//! * 2D: corners x_c = x_p + s_1 r_1 + s_2 r_2 with (s_1, s_2) = (−,−), (+,−), (+,+), (−,+);
//!   w_c = ¼ and g_c = J^−T (s_1, s_2)/4 = [s_1 (r_2y, −r_2x) + s_2 (−r_1y, r_1x)] / A,
//!   A = 4 (r_1x r_2y − r_1y r_2x) (the domain area).
//! * 3D: the same four with s_3 = −, then with s_3 = +; w_c = ⅛ and
//!   g_c = J^−T (s_1, s_2, s_3)/8 = [s_1 (r_2 × r_3) + s_2 (r_3 × r_1) + s_3 (r_1 × r_2)] / V,
//!   V = 8 r_1 · (r_2 × r_3).
//!
//! Sadeghirad, Brannon & Burghardt, "A convected particle domain interpolation technique to
//! extend applicability of the material point method for problems involving massive
//! deformations", IJNME 86, 1435–1456 (2011);
//! `nairnmpm-behaviour-cpdi-axisym-tartan.md` §1.4, §1.6.

use super::cpdi::{DomainNodes, SemiSides};

/// Corner signs (s_1, s_2) in NairnMPM's order: counter-clockwise from bottom-left.
pub(crate) const SIGNS_2D: [[f64; 2]; 4] = [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]];

/// The four corners of a 2D domain with w_c and g_c.
#[inline]
pub(crate) fn domain_nodes_2d(x_p: &[f64; 3], r: &SemiSides, out: &mut DomainNodes) {
    let [r1, r2, _] = r;
    let area = 4.0 * (r1[0] * r2[1] - r1[1] * r2[0]);
    for [s1, s2] in SIGNS_2D {
        let x = [
            x_p[0] + s1 * r1[0] + s2 * r2[0],
            x_p[1] + s1 * r1[1] + s2 * r2[1],
            0.0,
        ];
        let g = [
            (s1 * r2[1] - s2 * r1[1]) / area,
            (-s1 * r2[0] + s2 * r1[0]) / area,
            0.0,
        ];
        out.push(x, 0.25, g);
    }
}

/// The four corners of an axisymmetric domain (x = r, y = z) with the r-weighted weights of
/// spec §1.6: with δ_c = s_1 r_1x + s_2 r_2x, β = r_1x r_1y − r_2x r_2y and r_p the particle's
/// radius, w_c = ¼(1 + δ_c/(3 r_p)), g_c,r = (s_1 r_2y − s_2 r_1y)/A − s_1 s_2 β/(3 r_p A),
/// g_c,z = 4 w_c (−s_1 r_2x + s_2 r_1x)/A and the hoop weight z_c = 1/(4 r_p). (Nairn &
/// Guilkey, IJNME 101, 127–147 (2015).)
#[inline]
pub(crate) fn domain_nodes_axisymmetric(x_p: &[f64; 3], r: &SemiSides, out: &mut DomainNodes) {
    let [r1, r2, _] = r;
    let area = 4.0 * (r1[0] * r2[1] - r1[1] * r2[0]);
    let r_p = x_p[0];
    let beta = r1[0] * r1[1] - r2[0] * r2[1];
    for [s1, s2] in SIGNS_2D {
        let x = [
            x_p[0] + s1 * r1[0] + s2 * r2[0],
            x_p[1] + s1 * r1[1] + s2 * r2[1],
            0.0,
        ];
        let delta = s1 * r1[0] + s2 * r2[0];
        let w = 0.25 * (1.0 + delta / (3.0 * r_p));
        let g = [
            (s1 * r2[1] - s2 * r1[1]) / area - s1 * s2 * beta / (3.0 * r_p * area),
            4.0 * w * (-s1 * r2[0] + s2 * r1[0]) / area,
            0.0,
        ];
        out.push(x, w, g);
        out.z[out.count - 1] = 0.25 / r_p;
    }
}

fn cross(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// The eight corners of a 3D domain with w_c and g_c.
#[inline]
pub(crate) fn domain_nodes_3d(x_p: &[f64; 3], r: &SemiSides, out: &mut DomainNodes) {
    let [r1, r2, r3] = r;
    let (c23, c31, c12) = (cross(r2, r3), cross(r3, r1), cross(r1, r2));
    let volume = 8.0 * (r1[0] * c23[0] + r1[1] * c23[1] + r1[2] * c23[2]);
    for s3 in [-1.0, 1.0] {
        for [s1, s2] in SIGNS_2D {
            let mut x = [0.0; 3];
            let mut g = [0.0; 3];
            for k in 0..3 {
                x[k] = x_p[k] + s1 * r1[k] + s2 * r2[k] + s3 * r3[k];
                g[k] = (s1 * c23[k] + s2 * c31[k] + s3 * c12[k]) / volume;
            }
            out.push(x, 0.125, g);
        }
    }
}

#[cfg(test)]
mod axisymmetric_tests {
    use super::*;

    #[test]
    fn axisymmetric_weights_sum_to_one_and_reproduce_linear_fields() {
        // A sheared, stretched domain at r_p = 1.7.
        let x_p = [1.7, 0.4, 0.0];
        let r: SemiSides = [[0.3, 0.05, 0.0], [-0.04, 0.2, 0.0], [0.0; 3]];
        let mut dn = DomainNodes::default();
        domain_nodes_axisymmetric(&x_p, &r, &mut dn);
        let w: f64 = dn.w[..4].iter().sum();
        assert!((w - 1.0).abs() < 1e-14, "Σw = {w}");
        // The hoop identity: Σ_c z_c r_c = 1 (v_r = r gives the hoop rate v_r/r = 1).
        let hoop: f64 = (0..4).map(|c| dn.z[c] * dn.x[c][0]).sum();
        assert!((hoop - 1.0).abs() < 1e-14, "Σ z_c r_c = {hoop}");
        // Gradient weights reproduce a linear field's gradient: Σ_c g_c ⊗ x_c = I.
        for a in 0..2 {
            for b in 0..2 {
                let m: f64 = (0..4).map(|c| dn.g[c][a] * dn.x[c][b]).sum();
                let want = if a == b { 1.0 } else { 0.0 };
                assert!((m - want).abs() < 1e-12, "Σ g_{a} x_{b} = {m}");
            }
        }
    }
}
