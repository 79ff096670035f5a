//! qCPDI: the 9 nodes of a biquadratic (9-node Lagrange) map of the deformed 2D particle
//! domain, with weights integrated exactly over the parallelogram (2D only).
//!
//! With M_c(ξ, η) = L_i(ξ) L_j(η), L_−1 = ξ(ξ − 1)/2, L_0 = 1 − ξ², L_1 = ξ(ξ + 1)/2, and
//! J = [r_1 r_2], A = 4 det J:
//!
//! * corners x_p + s_1 r_1 + s_2 r_2 (order (−,−), (+,−), (+,+), (−,+)): w = 1/36,
//!   g = J^−T (s_1, s_2)/12 = [s_1 (r_2y, −r_2x) + s_2 (−r_1y, r_1x)] / (3A);
//! * edge midpoints, in the order x_p − r_2, x_p + r_1, x_p + r_2, x_p − r_1: w = 1/9 and
//!   g = (4/(3A)) (r_1y, −r_1x), (4/(3A)) (r_2y, −r_2x), −(4/(3A)) (r_1y, −r_1x),
//!   −(4/(3A)) (r_2y, −r_2x);
//! * the centre x_p: w = 4/9, g = 0.
//!
//! NairnMPM rejects qCPDI in 3D and in axisymmetric analyses.
//!
//! Sadeghirad, Brannon & Guilkey, "Second-order convected particle domain interpolation (CPDI2)
//! with enrichment for weak discontinuities at material interfaces", IJNME 95, 928–952 (2013);
//! `nairnmpm-behaviour-cpdi-axisym-tartan.md` §1.4, §1.6.

use super::cpdi::{DomainNodes, SemiSides};
use super::lcpdi::SIGNS_2D;

/// The nine domain nodes of a 2D domain with w_c and g_c.
#[inline]
pub(crate) fn domain_nodes(x_p: &[f64; 3], r: &SemiSides, out: &mut DomainNodes) {
    let [r1, r2, _] = r;
    let area = 4.0 * (r1[0] * r2[1] - r1[1] * r2[0]);
    let at = |s1: f64, s2: f64| {
        [
            x_p[0] + s1 * r1[0] + s2 * r2[0],
            x_p[1] + s1 * r1[1] + s2 * r2[1],
            0.0,
        ]
    };
    let third = 1.0 / (3.0 * area);
    for [s1, s2] in SIGNS_2D {
        let g = [
            (s1 * r2[1] - s2 * r1[1]) * third,
            (-s1 * r2[0] + s2 * r1[0]) * third,
            0.0,
        ];
        out.push(at(s1, s2), 1.0 / 36.0, g);
    }
    let e = 4.0 * third;
    out.push(at(0.0, -1.0), 1.0 / 9.0, [e * r1[1], -e * r1[0], 0.0]);
    out.push(at(1.0, 0.0), 1.0 / 9.0, [e * r2[1], -e * r2[0], 0.0]);
    out.push(at(0.0, 1.0), 1.0 / 9.0, [-e * r1[1], e * r1[0], 0.0]);
    out.push(at(-1.0, 0.0), 1.0 / 9.0, [-e * r2[1], e * r2[0], 0.0]);
    out.push(*x_p, 4.0 / 9.0, [0.0; 3]);
}
