//! Every undeformed family, in both dimensions: weights sum to one, gradients sum to zero, linear fields
//! are reproduced with their gradients, and the 1D derivative matches a finite difference.

use super::*;
use crate::dim::{D2, D3};
use crate::model::{AxisSpec, GridSpec};

const FAMILIES: [ShapeFunction; 4] = [
    ShapeFunction::Classic,
    ShapeFunction::UGimp,
    ShapeFunction::B2Spline,
    ShapeFunction::B2Gimp,
];

fn grid<D: Dim>() -> RegularGrid<D> {
    let axes = (0..D::N)
        .map(|a| AxisSpec::with_cell_size(0.0, 10.0, 1.0 + 0.25 * a as f64))
        .collect();
    RegularGrid::new(&GridSpec {
        axes,
        thickness: 1.0,
    })
    .unwrap()
}

/// Sample positions well inside the grid, including points near nodes and cell edges.
fn samples<D: Dim>(g: &RegularGrid<D>) -> Vec<D::Vector> {
    let fractions = [0.01, 0.25, 0.5, 0.74, 0.99, 0.375];
    let mut out = Vec::new();
    for (k, f) in fractions.iter().enumerate() {
        let mut x = D::Vector::default();
        for a in 0..D::N {
            let fa = fractions[(k + 2 * a) % fractions.len()];
            x[a] = g.user_min[a] + (4.0 + if a == 0 { *f } else { fa }) * g.h[a];
        }
        out.push(x);
    }
    out
}

fn check_family<D: Dim>(shape: ShapeFunction) {
    let g = grid::<D>();
    let stride = shape.stride(D::N);
    for n in [1usize, 2, 3] {
        for x in samples(&g) {
            let mut half = D::Vector::default();
            for a in 0..D::N {
                half[a] = 0.5 * g.h[a] / n as f64;
            }
            let cell = g.cell_number(&g.cell_of(&x).unwrap());
            let mut nodes = vec![0u32; stride];
            let mut s = vec![0.0; stride];
            let mut gr = vec![D::Vector::default(); stride];
            let f = crate::particles::IDENTITY9;
            let domain = ParticleDomain {
                position: &x,
                cell,
                half_size: &half,
                def_grad: &f,
            };
            let count = particle_shape::<D>(shape.into(), &g, &domain, &mut nodes, &mut s, &mut gr)
                .unwrap();
            let sum: f64 = s[..count].iter().sum();
            assert!((sum - 1.0).abs() < 1e-12, "{shape:?} n={n}: ΣS = {sum}");
            // A linear field u = c + b·x is reproduced, and so is its gradient b.
            let b: Vec<f64> = (0..D::N).map(|a| 0.7 + 1.3 * a as f64).collect();
            let field = |node: u32| {
                let xi = g.node_position(node as usize);
                2.0 + (0..D::N).map(|a| b[a] * xi[a]).sum::<f64>()
            };
            let u: f64 = (0..count).map(|k| s[k] * field(nodes[k])).sum();
            let exact = 2.0 + (0..D::N).map(|a| b[a] * x[a]).sum::<f64>();
            assert!(
                (u - exact).abs() < 1e-10,
                "{shape:?}: u = {u}, exact {exact}"
            );
            for a in 0..D::N {
                let gsum: f64 = (0..count).map(|k| gr[k][a]).sum();
                assert!(gsum.abs() < 1e-10, "{shape:?}: ΣG_{a} = {gsum}");
                let du: f64 = (0..count).map(|k| gr[k][a] * field(nodes[k])).sum();
                assert!(
                    (du - b[a]).abs() < 1e-10,
                    "{shape:?}: ∂u/∂x_{a} = {du}, exact {}",
                    b[a]
                );
            }
        }
    }
}

macro_rules! dim_tests {
    ($($name:ident: $shape:expr),* $(,)?) => {$(
        mod $name {
            use super::*;
            #[test]
            fn weights_sum_to_one_and_reproduce_linear_fields_in_2d() { check_family::<D2>($shape) }
            #[test]
            fn weights_sum_to_one_and_reproduce_linear_fields_in_3d() { check_family::<D3>($shape) }
        }
    )*};
}

dim_tests! {
    classic_family: ShapeFunction::Classic,
    ugimp_family: ShapeFunction::UGimp,
    b2spline_family: ShapeFunction::B2Spline,
    b2gimp_family: ShapeFunction::B2Gimp,
}

#[test]
fn one_dimensional_derivatives_match_finite_differences() {
    for shape in FAMILIES {
        for ell in [1.0, 0.5, 1.0 / 3.0] {
            for k in 0..200 {
                let xi = -0.995 + 1.99 * k as f64 / 199.0;
                let w = shape.axis_weights(xi, ell);
                let h = 1e-6;
                let (wp, wm) = (
                    shape.axis_weights(xi + h, ell),
                    shape.axis_weights(xi - h, ell),
                );
                for j in 0..w.count {
                    let find = |ww: &AxisWeights| {
                        (0..ww.count)
                            .find(|&q| ww.offset[q] == w.offset[j])
                            .map_or(0.0, |q| ww.s[q])
                    };
                    let fd = (find(&wp) - find(&wm)) / (2.0 * h);
                    assert!(
                        (fd - w.ds[j]).abs() < 1e-5,
                        "{shape:?} ℓ={ell} ξ={xi} node {}: ds = {}, finite difference {fd}",
                        w.offset[j],
                        w.ds[j]
                    );
                }
            }
        }
    }
}

#[test]
fn b2gimp_is_the_particle_average_of_the_b2_spline() {
    // s(t) = (1/2ℓ)∫ N_B2, checked by midpoint quadrature of the B2 spline itself.
    let ell = 0.5;
    for k in 0..50 {
        let t = -3.4 + 6.8 * k as f64 / 49.0;
        let m = 2000;
        let avg: f64 = (0..m)
            .map(|q| {
                let u = t - ell + (q as f64 + 0.5) * 2.0 * ell / m as f64;
                b2spline::weight(u).map_or(0.0, |w| w.0)
            })
            .sum::<f64>()
            / m as f64;
        let s = b2gimp::weight(t, ell).map_or(0.0, |w| w.0);
        assert!((s - avg).abs() < 1e-6, "t = {t}: B2GIMP {s}, average {avg}");
    }
}

#[test]
fn ugimp_is_the_particle_average_of_the_linear_hat() {
    let ell = 0.5;
    for k in 0..50 {
        let t = -2.4 + 4.8 * k as f64 / 49.0;
        let m = 2000;
        let avg: f64 = (0..m)
            .map(|q| {
                let u = t - ell + (q as f64 + 0.5) * 2.0 * ell / m as f64;
                (1.0 - u.abs() / 2.0).max(0.0)
            })
            .sum::<f64>()
            / m as f64;
        let s = ugimp::weight(t, ell).map_or(0.0, |w| w.0);
        assert!((s - avg).abs() < 1e-6, "t = {t}: uGIMP {s}, average {avg}");
    }
}
