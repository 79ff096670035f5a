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
    RegularGrid::new(&GridSpec::regular(axes, 1.0)).unwrap()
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
                def_grad: f,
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

/// A tartan grid with unequal cells on every axis: geometric growth (golden ratio) around an
/// off-centre area of interest, linear growth on y, different cells per axis.
fn tartan_grid<D: Dim>() -> RegularGrid<D> {
    use crate::model::{AoiRange, AreaOfInterest, Border, CellGrowth};
    let mut axes: Vec<AxisSpec> = (0..D::N).map(|_| AxisSpec::tartan(0.0, 30.0)).collect();
    axes[1].style = Some(CellGrowth::Linear);
    axes[1].ratio = Some(1.4);
    let ranges = [(8.0, 14.0, 6), (10.0, 13.0, 4), (12.0, 15.0, 2)];
    let area = AreaOfInterest {
        axes: (0..D::N)
            .map(|a| AoiRange {
                start: ranges[a].0,
                end: ranges[a].1,
                cells: ranges[a].2,
            })
            .collect(),
    };
    let spec = GridSpec {
        areas: vec![area],
        border: Border {
            min: [2, 0, 1],
            max: [1, 3, 0],
        },
        ..GridSpec::regular(axes, 1.0)
    };
    RegularGrid::new(&spec).unwrap()
}

/// Particle positions in every interior cell of a tartan grid, at a few fractions of the cell.
fn tartan_samples<D: Dim>(g: &RegularGrid<D>) -> Vec<D::Vector> {
    let fractions = [0.02, 0.3, 0.5, 0.77, 0.98];
    let mut out = Vec::new();
    for cell in 0..g.cell_count() {
        let idx = g.cell_indices(cell);
        if g.is_edge_cell(&idx) {
            continue;
        }
        let f = fractions[cell % fractions.len()];
        let mut x = D::Vector::default();
        for a in 0..D::N {
            let fa = fractions[(cell / 3 + 2 * a) % fractions.len()];
            let (lo, hi) = (g.axis_nodes[a][idx[a]], g.axis_nodes[a][idx[a] + 1]);
            x[a] = lo + if a == 0 { f } else { fa } * (hi - lo);
        }
        out.push(x);
    }
    out
}

fn tartan_shape<D: Dim>(
    g: &RegularGrid<D>,
    x: &D::Vector,
    half: &D::Vector,
) -> (Vec<u32>, Vec<f64>, Vec<D::Vector>) {
    let stride = ShapeFunction::UGimp.nodes_per_axis().pow(D::N as u32);
    let mut nodes = vec![0u32; stride];
    let mut s = vec![0.0; stride];
    let mut gr = vec![D::Vector::default(); stride];
    let f = crate::particles::IDENTITY9;
    let domain = ParticleDomain {
        position: x,
        cell: g.cell_number(&g.cell_of(x).unwrap()),
        half_size: half,
        def_grad: f,
    };
    let count = particle_shape::<D>(
        ShapeFunction::UGimp.into(),
        g,
        &domain,
        &mut nodes,
        &mut s,
        &mut gr,
    )
    .expect("uGIMP has no domain nodes");
    nodes.truncate(count);
    s.truncate(count);
    gr.truncate(count);
    (nodes, s, gr)
}

fn check_tartan_gimp<D: Dim>() {
    let mut g = tartan_grid::<D>();
    if let Some(t) = &mut g.tartan {
        t.z_gradient_uses_y_size = false;
    }
    let mut checked = 0;
    for x in tartan_samples(&g) {
        let idx = g.cell_of(&x).unwrap();
        // Physical half-sizes of 2 and 3 points per side of a few cell widths.
        for n in [2.0, 3.0] {
            let mut half = D::Vector::default();
            for a in 0..D::N {
                half[a] = 0.5 * g.cell_size(a, idx[a]) / n;
            }
            if !g.particle_fits(&idx, &half) {
                continue;
            }
            checked += 1;
            let (nodes, s, gr) = tartan_shape(&g, &x, &half);
            let sum: f64 = s.iter().sum();
            assert!((sum - 1.0).abs() < 1e-12, "x = {x:?}: ΣS = {sum}");
            assert!(s.iter().all(|&w| w >= 0.0));
            let b: Vec<f64> = (0..D::N).map(|a| 0.7 + 1.3 * a as f64).collect();
            let field = |node: u32| {
                let xi = g.node_position(node as usize);
                2.0 + (0..D::N).map(|a| b[a] * xi[a]).sum::<f64>()
            };
            let u: f64 = nodes.iter().zip(&s).map(|(&i, w)| w * field(i)).sum();
            let exact = 2.0 + (0..D::N).map(|a| b[a] * x[a]).sum::<f64>();
            assert!(
                (u - exact).abs() < 1e-10,
                "x = {x:?}: u = {u}, exact {exact}"
            );
            for a in 0..D::N {
                let gsum: f64 = gr.iter().map(|v| v[a]).sum();
                assert!(gsum.abs() < 1e-10, "x = {x:?}: ΣG_{a} = {gsum}");
                let du: f64 = nodes.iter().zip(&gr).map(|(&i, v)| v[a] * field(i)).sum();
                assert!(
                    (du - b[a]).abs() < 1e-10,
                    "x = {x:?}: ∂u/∂x_{a} = {du}, exact {}",
                    b[a]
                );
            }
        }
    }
    assert!(checked > 100, "only {checked} samples fit");
}

#[test]
fn tartan_gimp_weights_sum_to_one_and_reproduce_linear_fields_on_unequal_cells_in_2d() {
    check_tartan_gimp::<D2>();
}

#[test]
fn tartan_gimp_weights_sum_to_one_and_reproduce_linear_fields_on_unequal_cells_in_3d() {
    check_tartan_gimp::<D3>();
}

#[test]
fn tartan_gimp_divides_the_z_gradient_by_the_y_cell_size_as_nairnmpm() {
    let mut g = tartan_grid::<D3>();
    let x = tartan_samples(&g)[40];
    let idx = g.cell_of(&x).unwrap();
    let (hy, hz) = (g.cell_size(1, idx[1]), g.cell_size(2, idx[2]));
    assert!((hy - hz).abs() > 1e-3 * hz, "the sample needs h_y ≠ h_z");
    let mut half = [0.0; 3];
    for a in 0..3 {
        half[a] = 0.25 * g.cell_size(a, idx[a]);
    }
    let (_, _, nairn) = tartan_shape(&g, &x, &half);
    g.tartan.as_mut().unwrap().z_gradient_uses_y_size = false;
    let (_, _, exact) = tartan_shape(&g, &x, &half);
    for (n, e) in nairn.iter().zip(&exact) {
        assert_eq!(n[0], e[0]);
        assert!((n[2] - e[2] * hz / hy).abs() < 1e-12 * e[2].abs().max(1.0));
    }
}

#[test]
fn tartan_gimp_is_ugimp_between_equal_cells() {
    for ell in [1.0, 0.5, 1.0 / 3.0, 0.2] {
        for k in 0..=100 {
            let xi = -1.0 + 2.0 * k as f64 / 100.0;
            let r = ShapeFunction::UGimp.axis_weights(xi, ell);
            let t = tartan_gimp::axis_weights(xi, ell, 2.0, 2.0);
            assert_eq!(r.count, t.count, "ξ = {xi}, ℓ = {ell}");
            for j in 0..r.count {
                assert_eq!(r.offset[j], t.offset[j]);
                assert!((r.s[j] - t.s[j]).abs() < 1e-14, "ξ = {xi}, ℓ = {ell}");
                assert!((r.ds[j] - t.ds[j]).abs() < 1e-14, "ξ = {xi}, ℓ = {ell}");
            }
        }
    }
}

#[test]
fn tartan_gimp_is_the_particle_average_of_hats_on_unequal_cells() {
    // Own cell [−1, 1] (natural units), left cell of natural width d0, right of d2. The hat of
    // each node is 1 there and 0 at its neighbours; S is its mean over [ξ − ℓ, ξ + ℓ], and
    // dS/dξ = (N(ξ + ℓ) − N(ξ − ℓ))/(2ℓ).
    for (d0, d2) in [(1.3, 3.1), (3.2, 1.2), (2.0, 2.0)] {
        let nodes = [-1.0 - d0, -1.0, 1.0, 1.0 + d2];
        let hat = |j: usize, u: f64| -> f64 {
            let x = nodes[j];
            let (l, r) = (
                if j > 0 {
                    nodes[j - 1]
                } else {
                    f64::NEG_INFINITY
                },
                if j < 3 { nodes[j + 1] } else { f64::INFINITY },
            );
            if u <= x && u > l {
                (u - l) / (x - l)
            } else if u > x && u < r {
                (r - u) / (r - x)
            } else {
                0.0
            }
        };
        for ell in [0.6, 0.5, 0.25] {
            for k in 0..=40 {
                let xi = -1.0 + 2.0 * k as f64 / 40.0;
                let w = tartan_gimp::axis_weights(xi, ell, d0, d2);
                for j in 0..4 {
                    let m = 4000;
                    let avg = (0..m)
                        .map(|q| hat(j, xi - ell + (q as f64 + 0.5) * 2.0 * ell / m as f64))
                        .sum::<f64>()
                        / m as f64;
                    let slope = (hat(j, xi + ell) - hat(j, xi - ell)) / (2.0 * ell);
                    let off = j as isize - 1;
                    let (s, ds) = (0..w.count)
                        .find(|&q| w.offset[q] == off)
                        .map_or((0.0, 0.0), |q| (w.s[q], w.ds[q]));
                    assert!(
                        (s - avg).abs() < 1e-6,
                        "d0 {d0} d2 {d2} ℓ {ell} ξ {xi} node {off}: S {s}, average {avg}"
                    );
                    assert!(
                        (ds - slope).abs() < 1e-9,
                        "d0 {d0} d2 {d2} ℓ {ell} ξ {xi} node {off}: dS {ds}, exact {slope}"
                    );
                }
            }
        }
    }
}

/// The per-particle rule of "Reset Elements" for one position: the cell number when the
/// particle lies in an interior cell (and at x > 0 with `positive_x`).
fn interior_cell<D: Dim>(g: &RegularGrid<D>, x: &D::Vector, positive_x: bool) -> Option<u32> {
    g.regular_cell_of(x)
        .filter(|c| !(g.is_edge_cell(c) || (positive_x && x[0] <= 0.0)))
        .map(|c| g.cell_number(&c) as u32)
}

fn check_interior_cells<D: Dim>() {
    // Interior cells on both sides of x = 0, for the x > 0 rule.
    let axes = (0..D::N)
        .map(|a| AxisSpec::with_cell_size(-5.0, 5.0, 1.0 + 0.25 * a as f64))
        .collect();
    let g = RegularGrid::<D>::new(&GridSpec::regular(axes, 1.0)).unwrap();
    // Coordinates from below the grid to beyond it, through the border ring, exact cell edges
    // (node coordinates) and the grid's ends.
    let along = |a: usize, k: usize| {
        let (lo, hi) = (g.min[a], g.max[a]);
        match k % 9 {
            0 => lo - 0.5 * g.h[a],
            1 => lo,
            2 => lo + 0.5 * g.h[a],
            3 => hi,
            4 => hi + 0.1,
            5 => lo + 2.0 * g.h[a],
            // Interior, on both sides of 0.
            6 => 0.3 * g.h[a],
            7 => 2.2 * g.h[a],
            _ => -1.7 * g.h[a],
        }
    };
    let mut batches = 0;
    for positive_x in [false, true] {
        for group in 0..400 {
            let positions: Vec<D::Vector> = (0..BATCH)
                .map(|i| {
                    let mut x = D::Vector::default();
                    for a in 0..D::N {
                        // Most groups all-interior, some with one particle elsewhere.
                        let k = if group % 4 == 0 {
                            group * 7 + i * 3 + a
                        } else {
                            6 + i % 2
                        };
                        x[a] = along(a, k);
                    }
                    // One particle at x ≤ 0, in the last cell or in the first.
                    match (group % 5, i) {
                        (1, 3) if positive_x => x[0] = -0.25 * g.h[0],
                        (2, 5) => x[D::N - 1] = along(D::N - 1, 3),
                        (3, 6) => x[0] = along(0, 2),
                        _ => {}
                    }
                    x
                })
                .collect();
            let each: Vec<Option<u32>> = positions
                .iter()
                .map(|x| interior_cell(&g, x, positive_x))
                .collect();
            let expected = each.iter().all(Option::is_some).then(|| {
                let numbers: Vec<u32> = each.iter().map(|c| c.unwrap()).collect();
                <[u32; BATCH]>::try_from(numbers).unwrap()
            });
            batches += usize::from(expected.is_some());
            assert_eq!(interior_cells_batch(&g, &positions, positive_x), expected);
        }
    }
    // Both outcomes occur.
    assert!(batches > 100 && batches < 800, "{batches} groups inside");
}

#[test]
fn batched_interior_cells_match_the_per_particle_lookup() {
    check_interior_cells::<D2>();
    check_interior_cells::<D3>();
}
