//! Axisymmetric shape functions: S_ip, ∇S_ip = (∂/∂r, ∂/∂z) and the hoop factor (N/r)_ip that
//! gives the hoop strain rate Σ_i v_r,i (N/r)_ip and the hoop force −m_p σ̃_θθ (N/r)_ip.
//!
//! * Classic: the bilinear functions and (N/r)_ip = N_i(x_p)/r_p.
//! * Axisymmetric uGIMP: the radial factor is the r-weighted average of the hat function over
//!   the particle [r_p − l_r, r_p + l_r], S_r = ∫N_i r dr / ∫r dr, and the hoop factor is
//!   ∫N_i dr / ∫r dr, so that Σ_i S_ip = 1 and Σ_i r_i (N/r)_ip = 1 exactly; the z factor is
//!   planar uGIMP. The closed forms per range of x = ξ_p − ξ_i follow
//!   `nairnmpm-behaviour-cpdi-axisym-tartan.md` §3.3 (node lines at r = n h_r).
//!
//! Nairn & Guilkey, "Axisymmetric form of the generalized interpolation material point method",
//! IJNME 101, 127–147 (2015).

use super::{natural_coordinates, AxisWeights, ParticleDomain, CANDIDATES};
use crate::dim::Dim;
use crate::grid::RegularGrid;
use crate::model::ShapeFunction;

/// Radial factor S_r, its ξ-derivative and the hoop factor T (in natural units) of the node at
/// r = n h_r for a particle at natural distance `xp` = ξ_p − ξ_i with half-width ℓ, or `None`
/// outside the support.
pub fn radial_ugimp(xp: f64, n: i64, ell: f64) -> Option<(f64, f64, f64)> {
    let (q2, q3) = (2.0 - ell, 2.0 + ell);
    if xp.abs() >= q3 || n < 0 {
        return None;
    }
    let d = 2.0 * n as f64 + xp;
    Some(if xp < -q2 {
        if n == 1 {
            ((q3 + xp) / 3.0, 0.5, 0.5)
        } else {
            let a = (q3 + xp) / (4.0 * ell);
            (
                2.0 * ell * a * a * (1.0 - (2.0 * (1.0 - ell) + xp) / (3.0 * d)),
                a * (1.0 - (q2 + xp) / (2.0 * d)),
                2.0 * ell * a * a / d,
            )
        }
    } else if xp <= -ell {
        (
            (2.0 + xp) / 2.0 + ell * ell / (6.0 * d),
            0.5,
            (2.0 + xp) / (2.0 * d),
        )
    } else if xp < ell {
        if n == 0 {
            ((3.0 - ell - xp) / 3.0, -0.5, 2.0 / (xp + ell) - 0.5)
        } else {
            let base = ((4.0 - ell) * ell - xp * xp) / (4.0 * ell);
            (
                base + xp * (xp * xp - 3.0 * ell * ell) / (12.0 * ell * d),
                -xp / (2.0 * ell) - (ell * ell - xp * xp) / (4.0 * ell * d),
                base / d,
            )
        }
    } else if xp <= q2 {
        (
            (2.0 - xp) / 2.0 - ell * ell / (6.0 * d),
            -0.5,
            (2.0 - xp) / (2.0 * d),
        )
    } else {
        let a = (q3 - xp) / (4.0 * ell);
        (
            2.0 * ell * a * a * (1.0 + (2.0 * (1.0 - ell) - xp) / (3.0 * d)),
            -a * (1.0 + (q2 - xp) / (2.0 * d)),
            2.0 * ell * a * a / d,
        )
    })
}

/// One particle's nodes, S, G and hoop factors in an axisymmetric analysis (2D only); returns
/// the node count.
pub fn particle_shape<D: Dim>(
    shape: ShapeFunction,
    grid: &RegularGrid<D>,
    particle: &ParticleDomain<'_, D>,
    nodes: &mut [u32],
    s_out: &mut [f64],
    g_out: &mut [D::Vector],
    hoop_out: &mut [f64],
) -> usize {
    // Axisymmetric grids are regular (tartan grids are rejected there).
    let (idx, xi, ell) = natural_coordinates(grid, particle);
    let (hr, hz) = (grid.h[0], grid.h[1]);
    // Radial weights with their hoop factors, and the planar z weights.
    let mut radial = AxisWeights::default();
    let mut hoop = [0.0; 4];
    let axial = shape.axis_weights(xi[1], ell[1]);
    match shape {
        ShapeFunction::Classic => {
            radial = shape.axis_weights(xi[0], ell[0]);
            let centre = grid.min[0] + (idx[0] as f64 + 0.5) * hr;
            let r_p = centre + 0.5 * xi[0] * hr;
            for (h, s) in hoop.iter_mut().zip(&radial.s).take(radial.count) {
                *h = s / r_p;
            }
        }
        _ => {
            for &(node_xi, off) in &CANDIDATES {
                let r_i = grid.min[0] + (idx[0] as isize + off) as f64 * hr;
                let n = (r_i / hr).round() as i64;
                if let Some((s, ds, t)) = radial_ugimp(xi[0] - node_xi, n, ell[0]) {
                    hoop[radial.count] = t * 2.0 / hr;
                    radial.push(off, s, ds);
                }
            }
        }
    }
    let base = grid.node_number(&idx) as isize;
    let mut k = 0;
    // The indices run over the offsets, weights, derivatives and hoop factors together.
    #[allow(clippy::needless_range_loop)]
    for iz in 0..axial.count {
        let oz = axial.offset[iz] * grid.node_stride[1] as isize;
        for ir in 0..radial.count {
            nodes[k] = (base + radial.offset[ir] + oz) as u32;
            s_out[k] = radial.s[ir] * axial.s[iz];
            let mut g = D::Vector::default();
            g[0] = radial.ds[ir] * 2.0 / hr * axial.s[iz];
            g[1] = radial.s[ir] * axial.ds[iz] * 2.0 / hz;
            g_out[k] = g;
            hoop_out[k] = hoop[ir] * axial.s[iz];
            k += 1;
        }
    }
    k
}

#[cfg(test)]
mod tests {
    use super::*;

    /// r-weighted averages by quadrature: S_r = ∫N r / ∫r, T·(2/h) = ∫N / ∫r (h = 1 here, so
    /// natural units are 2 per cell and r = n + xp/2 in cell units).
    fn quadrature(xp: f64, n: i64, ell: f64) -> (f64, f64) {
        let m = 4000;
        let (mut s, mut t, mut w) = (0.0, 0.0, 0.0);
        for q in 0..m {
            let u = xp - ell + (q as f64 + 0.5) * 2.0 * ell / m as f64; // natural distance
            let r = n as f64 + u / 2.0;
            if r <= 0.0 {
                continue;
            }
            let hat = (1.0 - u.abs() / 2.0).max(0.0);
            s += hat * r;
            t += hat;
            w += r;
        }
        (s / w, t / w)
    }

    #[test]
    fn radial_ugimp_matches_the_r_weighted_average_of_the_hat() {
        for ell in [0.5, 1.0 / 3.0] {
            for n in [1i64, 2, 3, 7] {
                for k in 0..60 {
                    let xp = -2.4 + 4.8 * k as f64 / 59.0;
                    // Skip domains that reach below the axis (the n = 0/1 branches cover them).
                    if n as f64 + (xp - ell) / 2.0 < 0.0 {
                        continue;
                    }
                    let (s_q, t_q) = quadrature(xp, n, ell);
                    let (s, _, t) = radial_ugimp(xp, n, ell).unwrap_or((0.0, 0.0, 0.0));
                    assert!(
                        (s - s_q).abs() < 1e-5,
                        "ℓ={ell} n={n} x={xp}: S {s} vs {s_q}"
                    );
                    assert!(
                        (2.0 * t - t_q).abs() < 1e-5,
                        "ℓ={ell} n={n} x={xp}: T {t} vs {t_q}"
                    );
                }
            }
        }
    }

    #[test]
    fn weights_sum_to_one_and_reproduce_the_hoop_rate_of_a_radial_expansion() {
        use crate::dim::D2;
        use crate::model::{AxisSpec, GridSpec};
        let grid: RegularGrid<D2> = RegularGrid::new(&GridSpec::regular(
            vec![
                AxisSpec::with_cell_size(0.0, 10.0, 1.0),
                AxisSpec::with_cell_size(0.0, 4.0, 1.0),
            ],
            1.0,
        ))
        .unwrap();
        for shape in [ShapeFunction::Classic, ShapeFunction::UGimp] {
            for r in [0.25, 0.5, 0.8, 1.25, 1.9, 3.3, 6.75] {
                let x = [r, 2.3];
                let half = [0.25, 0.25];
                let f = crate::particles::IDENTITY9;
                let domain = ParticleDomain {
                    position: &x,
                    cell: 0,
                    half_size: &half,
                    def_grad: f,
                };
                let (mut nodes, mut s, mut g, mut hoop) =
                    ([0u32; 9], [0.0; 9], [[0.0; 2]; 9], [0.0; 9]);
                let n = particle_shape::<D2>(
                    shape, &grid, &domain, &mut nodes, &mut s, &mut g, &mut hoop,
                );
                let sum: f64 = s[..n].iter().sum();
                assert!((sum - 1.0).abs() < 1e-12, "{shape:?} r={r}: ΣS = {sum}");
                let gsum: f64 = g[..n].iter().map(|v| v[0]).sum();
                assert!(gsum.abs() < 1e-12, "{shape:?} r={r}: Σ∂S/∂r = {gsum}");
                // v_r = r at every node gives the hoop rate v_r/r = 1.
                let rate: f64 = (0..n)
                    .map(|k| grid.node_position(nodes[k] as usize)[0] * hoop[k])
                    .sum();
                assert!(
                    (rate - 1.0).abs() < 1e-12,
                    "{shape:?} r={r}: Σ r_i (N/r) = {rate}"
                );
            }
        }
    }
}
