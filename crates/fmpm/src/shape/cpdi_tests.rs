//! CPDI families (lCPDI, qCPDI, B2CPDI), undeformed and deformed (stretch, shear, rotation),
//! in 2D and 3D: weights sum to one, gradients sum to zero, linear fields are reproduced with
//! their gradients, each node is listed once; the weights are the element integrals of the
//! domain map; lCPDI with F = I against uGIMP; CPDIrcrit truncation; domains leaving the grid.

use super::cpdi::{self, SemiSides};
use super::*;
use crate::dim::{D2, D3};
use crate::model::{AxisSpec, GridSpec};
use crate::particles::IDENTITY9;

/// A 10-cell grid per axis with unequal cell sizes (1, 1.25, 1.5), so axis mix-ups show.
fn grid<D: Dim>() -> RegularGrid<D> {
    let axes = (0..D::N)
        .map(|a| AxisSpec::with_cell_size(0.0, 10.0, 1.0 + 0.25 * a as f64))
        .collect();
    RegularGrid::new(&GridSpec::regular(axes, 1.0)).unwrap()
}

type Shape<D> = (Vec<u32>, Vec<f64>, Vec<<D as Dim>::Vector>);

/// One particle's shape functions at `x` (cell units from the user minimum) with half-sizes
/// `half` (cell units) and deformation gradient `f`.
fn shape_of<D: Dim>(
    options: ShapeOptions,
    g: &RegularGrid<D>,
    x_cells: [f64; 3],
    half_cells: [f64; 3],
    f: &[f64; 9],
) -> Result<Shape<D>, DomainNodeOutside> {
    let mut x = D::Vector::default();
    let mut half = D::Vector::default();
    for a in 0..D::N {
        x[a] = g.user_min[a] + x_cells[a] * g.h[a];
        half[a] = half_cells[a] * g.h[a];
    }
    let stride = options.family.stride(D::N);
    let (mut nodes, mut s, mut gr) = (
        vec![0u32; stride],
        vec![0.0; stride],
        vec![D::Vector::default(); stride],
    );
    let cell = g.cell_number(&g.cell_of(&x).expect("sample inside the grid"));
    let domain = ParticleDomain {
        position: &x,
        cell,
        half_size: &half,
        def_grad: *f,
    };
    let k = particle_shape::<D>(options, g, &domain, &mut nodes, &mut s, &mut gr)?;
    nodes.truncate(k);
    s.truncate(k);
    gr.truncate(k);
    Ok((nodes, s, gr))
}

fn matmul(a: &[f64; 9], b: &[f64; 9]) -> [f64; 9] {
    let mut c = [0.0; 9];
    for i in 0..3 {
        for j in 0..3 {
            c[3 * i + j] = (0..3).map(|k| a[3 * i + k] * b[3 * k + j]).sum();
        }
    }
    c
}

/// Rotation by `angle` about the unit axis `n` (Rodrigues).
fn rotation(n: [f64; 3], angle: f64) -> [f64; 9] {
    let (s, c) = angle.sin_cos();
    let [x, y, z] = n;
    [
        c + x * x * (1.0 - c),
        x * y * (1.0 - c) - z * s,
        x * z * (1.0 - c) + y * s,
        y * x * (1.0 - c) + z * s,
        c + y * y * (1.0 - c),
        y * z * (1.0 - c) - x * s,
        z * x * (1.0 - c) - y * s,
        z * y * (1.0 - c) + x * s,
        c + z * z * (1.0 - c),
    ]
}

/// Deformation gradients: identity, stretch, simple shear, rotation, and all of them at once
/// (2D cases keep the z row and column of the identity).
fn deformations<D: Dim>() -> Vec<(&'static str, [f64; 9])> {
    let stretch = [1.6, 0.0, 0.0, 0.0, 0.7, 0.0, 0.0, 0.0, 1.2];
    let shear = [1.0, 0.8, 0.3, 0.0, 1.0, -0.4, 0.0, 0.0, 1.0];
    let axis = if D::N == 3 {
        let k = 1.0 / 3f64.sqrt();
        [k, k, k]
    } else {
        [0.0, 0.0, 1.0]
    };
    let rot = rotation(axis, 0.61);
    let mut all = vec![
        ("identity", IDENTITY9),
        ("stretch", stretch),
        ("shear", shear),
        ("rotation", rot),
        (
            "rotated sheared stretch",
            matmul(&rot, &matmul(&stretch, &shear)),
        ),
        (
            "large stretch",
            matmul(&rot, &[2.5, 0.0, 0.0, 0.0, 0.5, 0.0, 0.0, 0.0, 1.5]),
        ),
    ];
    if D::N == 2 {
        for (_, f) in &mut all {
            f[2] = 0.0;
            f[5] = 0.0;
            f[6] = 0.0;
            f[7] = 0.0;
            f[8] = 1.0;
        }
    }
    all
}

/// Sample positions (cell units from the user minimum), including cell edges and nodes.
fn samples<D: Dim>() -> Vec<[f64; 3]> {
    let fractions = [0.0, 0.01, 0.25, 0.5, 0.74, 0.99, 0.375];
    (0..fractions.len())
        .map(|k| {
            let mut x = [0.0; 3];
            for (a, x_a) in x.iter_mut().enumerate().take(D::N) {
                *x_a = 4.0 + fractions[(k + 2 * a) % fractions.len()];
            }
            x
        })
        .collect()
}

fn check_family<D: Dim>(options: ShapeOptions) {
    let g = grid::<D>();
    let b: Vec<f64> = (0..D::N).map(|a| 0.7 - 1.3 * a as f64).collect();
    let field = |node: u32| {
        let x = g.node_position(node as usize);
        2.0 + (0..D::N).map(|a| b[a] * x[a]).sum::<f64>()
    };
    for n in [1.0, 2.0, 3.0] {
        for (name, f) in deformations::<D>() {
            for x_cells in samples::<D>() {
                let what = format!("{options:?}, {name}, n = {n}, x = {x_cells:?}");
                let (nodes, s, gr) = shape_of::<D>(options, &g, x_cells, [0.5 / n; 3], &f)
                    .unwrap_or_else(|_| panic!("{what}: the domain left the grid"));
                let mut sorted = nodes.clone();
                sorted.sort_unstable();
                sorted.dedup();
                assert_eq!(sorted.len(), nodes.len(), "{what}: a node is listed twice");
                assert!(s.iter().all(|&s| s >= 0.0), "{what}: negative S");
                let sum: f64 = s.iter().sum();
                assert!((sum - 1.0).abs() < 1e-12, "{what}: ΣS = {sum}");
                let mut x = D::Vector::default();
                for a in 0..D::N {
                    x[a] = g.user_min[a] + x_cells[a] * g.h[a];
                }
                let u: f64 = nodes.iter().zip(&s).map(|(&i, s)| s * field(i)).sum();
                let exact = 2.0 + (0..D::N).map(|a| b[a] * x[a]).sum::<f64>();
                assert!((u - exact).abs() < 1e-10, "{what}: u = {u}, exact {exact}");
                for a in 0..D::N {
                    let gsum: f64 = gr.iter().map(|g| g[a]).sum();
                    assert!(gsum.abs() < 1e-10, "{what}: ΣG_{a} = {gsum}");
                    let du: f64 = nodes.iter().zip(&gr).map(|(&i, g)| g[a] * field(i)).sum();
                    assert!(
                        (du - b[a]).abs() < 1e-10,
                        "{what}: ∂u/∂x_{a} = {du}, exact {}",
                        b[a]
                    );
                }
            }
        }
    }
}

fn plain(family: ShapeFunction) -> ShapeOptions {
    family.into()
}

fn truncated(family: ShapeFunction) -> ShapeOptions {
    ShapeOptions {
        family,
        cpdi_rcrit: Some(0.45),
    }
}

macro_rules! cpdi_family_tests {
    ($($name:ident: $dim:ty, $options:expr),* $(,)?) => {$(
        #[test]
        fn $name() { check_family::<$dim>($options) }
    )*};
}

cpdi_family_tests! {
    lcpdi_weights_sum_to_one_and_reproduce_linear_fields_in_2d: D2, plain(ShapeFunction::LCpdi),
    lcpdi_weights_sum_to_one_and_reproduce_linear_fields_in_3d: D3, plain(ShapeFunction::LCpdi),
    qcpdi_weights_sum_to_one_and_reproduce_linear_fields_in_2d: D2, plain(ShapeFunction::QCpdi),
    b2cpdi_weights_sum_to_one_and_reproduce_linear_fields_in_2d: D2, plain(ShapeFunction::B2Cpdi),
    b2cpdi_weights_sum_to_one_and_reproduce_linear_fields_in_3d: D3, plain(ShapeFunction::B2Cpdi),
    truncated_lcpdi_still_reproduces_linear_fields_in_2d: D2, truncated(ShapeFunction::LCpdi),
    truncated_lcpdi_still_reproduces_linear_fields_in_3d: D3, truncated(ShapeFunction::LCpdi),
    truncated_qcpdi_still_reproduces_linear_fields_in_2d: D2, truncated(ShapeFunction::QCpdi),
    truncated_b2cpdi_still_reproduces_linear_fields_in_2d: D2, truncated(ShapeFunction::B2Cpdi),
    truncated_b2cpdi_still_reproduces_linear_fields_in_3d: D3, truncated(ShapeFunction::B2Cpdi),
}

/// The inverse transpose of the 3×3 (2D: upper 2×2) matrix with columns `r`.
fn inverse_transpose<D: Dim>(r: &SemiSides) -> [[f64; 3]; 3] {
    // J[i][j] = r[j][i]; solve by Gauss–Jordan on [J | I], then transpose.
    let n = D::N;
    let mut m = [[0.0; 6]; 3];
    for i in 0..n {
        for j in 0..n {
            m[i][j] = r[j][i];
        }
        m[i][n + i] = 1.0;
    }
    for col in 0..n {
        let piv = (col..n)
            .max_by(|&a, &b| m[a][col].abs().total_cmp(&m[b][col].abs()))
            .unwrap();
        m.swap(col, piv);
        let d = m[col][col];
        for v in m[col].iter_mut() {
            *v /= d;
        }
        let pivot_row = m[col];
        for (row, m_row) in m.iter_mut().enumerate().take(n) {
            if row != col {
                let f = m_row[col];
                for (v, p) in m_row.iter_mut().zip(pivot_row).take(2 * n) {
                    *v -= f * p;
                }
            }
        }
    }
    let mut out = [[0.0; 3]; 3];
    for i in 0..n {
        for j in 0..n {
            out[i][j] = m[j][n + i];
        }
    }
    out
}

/// 1D element functions on [−1, 1] at node `c` (−1, 0, 1) and their derivatives: linear
/// (nodes ±1) or quadratic Lagrange (nodes −1, 0, 1).
fn element_1d(quadratic: bool, c: f64, xi: f64) -> (f64, f64) {
    if !quadratic {
        (0.5 * (1.0 + c * xi), 0.5 * c)
    } else if c == 0.0 {
        (1.0 - xi * xi, -2.0 * xi)
    } else {
        (0.5 * xi * (xi + c), xi + 0.5 * c)
    }
}

/// w_c = (1/V)∫ M_c dV and g_c = (1/V)∫ ∇M_c dV over the parallelogram (parallelepiped) by
/// 3-point Gauss quadrature (exact here), for the element node at reference coordinates `c`.
fn integrated_weights<D: Dim>(quadratic: bool, c: [f64; 3], r: &SemiSides) -> (f64, [f64; 3]) {
    let gauss = [
        (-(0.6f64.sqrt()), 5.0 / 9.0),
        (0.0, 8.0 / 9.0),
        (0.6f64.sqrt(), 5.0 / 9.0),
    ];
    let jit = inverse_transpose::<D>(r);
    let (mut w, mut dref) = (0.0, [0.0; 3]);
    let nz = if D::N == 3 { 3 } else { 1 };
    for (xi, wx) in gauss {
        for (eta, wy) in gauss {
            for &(zeta, wz) in &gauss[..nz] {
                let (zeta, wz) = if D::N == 3 { (zeta, wz) } else { (0.0, 2.0) };
                let (mx, dx) = element_1d(quadratic, c[0], xi);
                let (my, dy) = element_1d(quadratic, c[1], eta);
                let (mz, dz) = if D::N == 3 {
                    element_1d(quadratic, c[2], zeta)
                } else {
                    (1.0, 0.0)
                };
                let q = wx * wy * wz / 8.0;
                w += q * mx * my * mz;
                dref[0] += q * dx * my * mz;
                dref[1] += q * mx * dy * mz;
                dref[2] += q * mx * my * dz;
            }
        }
    }
    let mut g = [0.0; 3];
    for (i, g_i) in g.iter_mut().enumerate().take(D::N) {
        *g_i = (0..D::N).map(|j| jit[i][j] * dref[j]).sum();
    }
    (w, g)
}

fn check_weights_are_element_integrals<D: Dim>(family: ShapeFunction) {
    let quadratic = family == ShapeFunction::QCpdi;
    // Element-node reference coordinates in NairnMPM's order.
    let mut refs: Vec<[f64; 3]> = Vec::new();
    let zs: &[f64] = if D::N == 3 { &[-1.0, 1.0] } else { &[0.0] };
    for &z in zs {
        for [s1, s2] in super::lcpdi::SIGNS_2D {
            refs.push([s1, s2, z]);
        }
    }
    if quadratic {
        refs.extend([
            [0.0, -1.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [-1.0, 0.0, 0.0],
        ]);
        refs.push([0.0; 3]);
    }
    for (name, f) in deformations::<D>() {
        let half = D::from3([0.3, 0.2, 0.25]);
        let r = cpdi::semi_side_vectors::<D>(&half, &f);
        let x_p = D::from3([1.0, -2.0, 0.5]);
        let dn = cpdi::domain_nodes::<D>(family, &x_p, &r, false);
        assert_eq!(dn.count, refs.len(), "{family:?} {name}");
        for (c, xi) in refs.iter().enumerate() {
            let (w, g) = integrated_weights::<D>(quadratic, *xi, &r);
            assert!(
                (dn.w[c] - w).abs() < 1e-13,
                "{family:?} {name} node {c}: w = {}, ∫M/V = {w}",
                dn.w[c]
            );
            for a in 0..D::N {
                let x = x_p[a] + (0..D::N).map(|k| xi[k] * r[k][a]).sum::<f64>();
                assert!(
                    (dn.x[c][a] - x).abs() < 1e-13,
                    "{family:?} {name} node {c}: position"
                );
                assert!(
                    (dn.g[c][a] - g[a]).abs()
                        < 1e-10 * g.iter().map(|v| v.abs()).fold(1.0, f64::max),
                    "{family:?} {name} node {c}: g_{a} = {}, ∫∇M/V = {}",
                    dn.g[c][a],
                    g[a]
                );
            }
        }
    }
}

#[test]
fn lcpdi_weights_are_the_bilinear_element_integrals_in_2d() {
    check_weights_are_element_integrals::<D2>(ShapeFunction::LCpdi);
}

#[test]
fn lcpdi_weights_are_the_trilinear_element_integrals_in_3d() {
    check_weights_are_element_integrals::<D3>(ShapeFunction::LCpdi);
}

#[test]
fn qcpdi_weights_are_the_biquadratic_element_integrals() {
    check_weights_are_element_integrals::<D2>(ShapeFunction::QCpdi);
}

#[test]
fn b2cpdi_uses_the_lcpdi_corners_and_weights() {
    let f = deformations::<D3>()[4].1;
    let r = cpdi::semi_side_vectors::<D3>(&[0.3, 0.2, 0.25], &f);
    let a = cpdi::domain_nodes::<D3>(ShapeFunction::LCpdi, &[1.0, 2.0, 3.0], &r, false);
    let b = cpdi::domain_nodes::<D3>(ShapeFunction::B2Cpdi, &[1.0, 2.0, 3.0], &r, false);
    assert_eq!((a.x, a.w, a.g), (b.x, b.w, b.g));
}

/// S and G as (node → values) maps, for comparing families node by node.
fn by_node<D: Dim>(shape: &Shape<D>) -> std::collections::BTreeMap<u32, (f64, Vec<f64>)> {
    let (nodes, s, g) = shape;
    nodes
        .iter()
        .zip(s)
        .zip(g)
        .map(|((&i, &s), g)| (i, (s, g.as_ref().to_vec())))
        .collect()
}

#[test]
fn lcpdi_with_an_undeformed_domain_inside_one_cell_equals_ugimp() {
    // Both are exact averages of a function that is bilinear over the whole domain.
    let g = grid::<D2>();
    for (x, y) in [(4.5, 4.5), (4.3, 4.7), (4.26, 4.74)] {
        let at = [x, y, 0.0];
        let l = by_node::<D2>(
            &shape_of(plain(ShapeFunction::LCpdi), &g, at, [0.25; 3], &IDENTITY9).unwrap(),
        );
        let u = by_node::<D2>(
            &shape_of(plain(ShapeFunction::UGimp), &g, at, [0.25; 3], &IDENTITY9).unwrap(),
        );
        assert_eq!(
            l.keys().collect::<Vec<_>>(),
            u.keys().collect::<Vec<_>>(),
            "{at:?}"
        );
        for (i, (s, gr)) in &l {
            let (su, gu) = &u[i];
            assert!(
                (s - su).abs() < 1e-14,
                "{at:?} node {i}: lCPDI {s}, uGIMP {su}"
            );
            for a in 0..2 {
                assert!((gr[a] - gu[a]).abs() < 1e-13, "{at:?} node {i}: G_{a}");
            }
        }
    }
}

#[test]
fn lcpdi_with_an_undeformed_domain_across_a_node_line_differs_from_ugimp() {
    // In NairnMPM, lCPDI with F = I is not uGIMP: across a node line the hat function has a
    // kink, and the corner average (N(x−l) + N(x+l))/2 is not the domain average. Particle on
    // the line x = 4 (cell units), l = h/4, y at a cell centre (factor ½ for its two rows):
    // x factors lCPDI {1/8, 3/4, 1/8}, uGIMP {1/16, 7/8, 1/16} for the nodes at x = 3, 4, 5.
    let g = grid::<D2>();
    let at = [4.0, 4.5, 0.0];
    let l = by_node::<D2>(
        &shape_of(plain(ShapeFunction::LCpdi), &g, at, [0.25; 3], &IDENTITY9).unwrap(),
    );
    let u = by_node::<D2>(
        &shape_of(plain(ShapeFunction::UGimp), &g, at, [0.25; 3], &IDENTITY9).unwrap(),
    );
    let x_factor = |i: u32| {
        let x = g.node_position(i as usize)[0] - g.user_min[0];
        (x.round() as i64, 2.0)
    };
    for (map, expect) in [(&l, [0.125, 0.75, 0.125]), (&u, [0.0625, 0.875, 0.0625])] {
        assert_eq!(map.len(), 6);
        for (&i, (s, _)) in map.iter() {
            let (x, two_rows) = x_factor(i);
            let want = expect[(x - 3) as usize] / two_rows;
            assert!(
                (s - want).abs() < 1e-14,
                "node at x = {x}: S = {s}, expected {want}"
            );
        }
    }
    // The x-gradient is the same difference quotient in both; the y-gradient is not.
    for (i, (_, gl)) in &l {
        let gu = &u[i].1;
        assert!((gl[0] - gu[0]).abs() < 1e-13, "node {i}: G_x");
        assert!((gl[1] - gu[1]).abs() > 1e-3, "node {i}: G_y should differ");
    }
}

#[test]
fn a_domain_whose_corners_are_nodes_includes_only_those_nodes() {
    // n = 1 at a cell centre: each corner is a node, where the other three cell functions are
    // exactly 0 and dropped (spec §1.5, values below 1e-15).
    let g = grid::<D2>();
    let (nodes, s, _) = shape_of::<D2>(
        plain(ShapeFunction::LCpdi),
        &g,
        [4.5, 4.5, 0.0],
        [0.5; 3],
        &IDENTITY9,
    )
    .unwrap();
    assert_eq!(nodes.len(), 4);
    assert!(s.iter().all(|&s| (s - 0.25).abs() < 1e-15));
}

#[test]
fn node_counts_stay_within_the_stride_for_huge_domains() {
    // Corners spread over many cells touch all (domain nodes) × (nodes per corner) nodes.
    let g = grid::<D3>();
    let f = [2.9, 0.0, 0.0, 0.0, 2.9, 0.0, 0.0, 0.0, 2.9];
    for family in [ShapeFunction::LCpdi, ShapeFunction::B2Cpdi] {
        let (nodes, _, _) =
            shape_of::<D3>(plain(family), &g, [5.3, 5.4, 5.6], [0.5; 3], &f).unwrap();
        assert_eq!(nodes.len(), family.stride(3), "{family:?}");
    }
    assert_eq!(ShapeFunction::LCpdi.stride(2), 16);
    assert_eq!(ShapeFunction::QCpdi.stride(2), 36);
    assert_eq!(ShapeFunction::B2Cpdi.stride(3), 216);
}

fn length(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

fn combine(r: &SemiSides, s: [f64; 3]) -> [f64; 3] {
    let mut v = [0.0; 3];
    for (k, v_k) in v.iter_mut().enumerate() {
        *v_k = (0..3).map(|a| s[a] * r[a][k]).sum();
    }
    v
}

#[test]
fn truncation_in_2d_shortens_only_the_long_half_diagonal() {
    // r1 = (0.75, 0), r2 = (0.125, 0.25): |r1 + r2| = 0.910 > 0.8, |r1 − r2| = 0.673 < 0.8.
    let f = [3.0, 0.5, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
    let mut r = cpdi::semi_side_vectors::<D2>(&[0.25, 0.25], &f);
    let (a, b) = (combine(&r, [1.0, 1.0, 0.0]), combine(&r, [1.0, -1.0, 0.0]));
    assert!(cpdi::truncate::<D2>(&mut r, 0.8));
    let (a2, b2) = (combine(&r, [1.0, 1.0, 0.0]), combine(&r, [1.0, -1.0, 0.0]));
    for k in 0..2 {
        assert!((a2[k] - a[k] * 0.8 / length(a)).abs() < 1e-15, "a");
        assert!((b2[k] - b[k]).abs() < 1e-15, "b");
    }
    let mut same = r;
    assert!(
        !cpdi::truncate::<D2>(&mut same, 0.95),
        "nothing longer than 0.95 is left"
    );
    assert_eq!(same, r);
}

#[test]
fn truncation_in_3d_rebuilds_the_edges_from_the_clipped_half_diagonals() {
    let g = deformations::<D3>()[5].1;
    let f: Vec<f64> = g.iter().map(|v| 1.4 * v).collect();
    let f: [f64; 9] = f.try_into().unwrap();
    let mut r = cpdi::semi_side_vectors::<D3>(&[0.25, 0.25, 0.25], &f);
    let rho_c = 0.4;
    let clip = |v: [f64; 3]| {
        let l = length(v);
        if l > rho_c {
            v.map(|x| x * rho_c / l)
        } else {
            v
        }
    };
    let a = clip(combine(&r, [1.0, 1.0, 1.0]));
    let b = clip(combine(&r, [1.0, -1.0, 1.0]));
    let c = clip(combine(&r, [-1.0, 1.0, 1.0]));
    let d = clip(combine(&r, [-1.0, -1.0, 1.0]));
    assert!(cpdi::truncate::<D3>(&mut r, rho_c));
    for k in 0..3 {
        assert!((r[0][k] - (a[k] + b[k] - c[k] - d[k]) / 4.0).abs() < 1e-15);
        assert!((r[1][k] - (a[k] - b[k] + c[k] - d[k]) / 4.0).abs() < 1e-15);
        assert!((r[2][k] - (a[k] + b[k] + c[k] + d[k]) / 4.0).abs() < 1e-15);
    }
    // A uniform dilation has four equal half-diagonals: the edges shrink by the same factor.
    let mut r = cpdi::semi_side_vectors::<D3>(
        &[0.25, 0.25, 0.25],
        &[3.0, 0.0, 0.0, 0.0, 3.0, 0.0, 0.0, 0.0, 3.0],
    );
    assert!(cpdi::truncate::<D3>(&mut r, rho_c));
    let factor = rho_c / (0.75 * 3f64.sqrt());
    for (a, r_a) in r.iter().enumerate() {
        for (k, v) in r_a.iter().enumerate() {
            let want = if a == k { 0.75 * factor } else { 0.0 };
            assert!((v - want).abs() < 1e-15);
        }
    }
}

#[test]
fn cpdi_rcrit_gives_the_shape_functions_of_the_truncated_domain() {
    // ρ = 0.8 cells, smallest cell side 1: the same as the untruncated shape functions of the
    // truncated parallelogram, and different from the untruncated ones.
    let g = grid::<D2>();
    let half = [0.25, 0.25, 0.0];
    let f = [3.0, 0.5, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
    let at = [4.4, 4.6, 0.0];
    for family in [
        ShapeFunction::LCpdi,
        ShapeFunction::QCpdi,
        ShapeFunction::B2Cpdi,
    ] {
        let options = ShapeOptions {
            family,
            cpdi_rcrit: Some(0.8),
        };
        let cut = by_node::<D2>(&shape_of(options, &g, at, half, &f).unwrap());
        let full = by_node::<D2>(&shape_of(plain(family), &g, at, half, &f).unwrap());
        // The truncated edges as a deformation gradient of the same half-sizes.
        let mut r = cpdi::semi_side_vectors::<D2>(&[half[0] * g.h[0], half[1] * g.h[1]], &f);
        cpdi::truncate::<D2>(&mut r, 0.8 * g.min_cell_size());
        let mut f2 = IDENTITY9;
        for a in 0..2 {
            for b in 0..2 {
                f2[3 * b + a] = r[a][b] / (half[a] * g.h[a]);
            }
        }
        let same = by_node::<D2>(&shape_of(plain(family), &g, at, half, &f2).unwrap());
        assert_eq!(
            cut.keys().collect::<Vec<_>>(),
            same.keys().collect::<Vec<_>>()
        );
        for (i, (s, gr)) in &cut {
            assert!((s - same[i].0).abs() < 1e-14, "{family:?} node {i}");
            assert!((gr[0] - same[i].1[0]).abs() < 1e-12 && (gr[1] - same[i].1[1]).abs() < 1e-12);
        }
        let differs = full
            .iter()
            .any(|(i, (s, _))| cut.get(i).is_none_or(|c| (c.0 - s).abs() > 1e-3));
        assert!(differs, "{family:?}: truncation changed nothing");
    }
}

#[test]
fn a_corner_outside_the_padded_grid_is_an_error() {
    let g = grid::<D2>();
    // x = 1.2 cells from the user minimum is 2.2 cells from the padded one; a 3-cell stretch
    // puts the left corners outside.
    let f = [12.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
    for family in [
        ShapeFunction::LCpdi,
        ShapeFunction::QCpdi,
        ShapeFunction::B2Cpdi,
    ] {
        let r = shape_of::<D2>(plain(family), &g, [1.2, 5.0, 0.0], [0.25; 3], &f);
        assert_eq!(r.err(), Some(DomainNodeOutside), "{family:?}");
        // Inside, the same stretch is fine.
        assert!(shape_of::<D2>(plain(family), &g, [5.2, 5.0, 0.0], [0.25; 3], &f).is_ok());
    }
}

#[test]
fn b2cpdi_corner_in_the_outer_half_of_a_border_cell_is_an_error() {
    // The particle at 0.1 cells from the user minimum (in the first interior cell), stretched
    // 2.5 times: its left corners are at −0.525 cells, in the outer half of the border cell,
    // where the B2 functions need a node beyond the grid. lCPDI only needs the border cell's
    // own nodes.
    let g = grid::<D2>();
    let f = [2.5, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
    let at = [0.1, 5.0, 0.0];
    assert_eq!(
        shape_of::<D2>(plain(ShapeFunction::B2Cpdi), &g, at, [0.25; 3], &f).err(),
        Some(DomainNodeOutside)
    );
    let (nodes, s, _) = shape_of::<D2>(plain(ShapeFunction::LCpdi), &g, at, [0.25; 3], &f).unwrap();
    assert!((s.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    assert!(nodes.iter().any(|&i| g.node_indices(i as usize)[0] == 0));
}

#[test]
fn buffers_report_the_lowest_particle_whose_domain_left_the_grid() {
    use crate::particles::ParticleSet;
    let g = grid::<D2>();
    let mut pts = ParticleSet::<D2>::default();
    for k in 0..600 {
        let x = [g.user_min[0] + 5.0, g.user_min[1] + 5.0];
        pts.push(crate::particles::NewParticle::<D2> {
            position: x,
            velocity: [0.0; 2],
            mass: 1.0,
            half_size: [0.25, 0.25],
            thickness: 1.0,
            material: 0,
            angle: 0.0,
            cell: g.cell_number(&g.cell_of(&x).unwrap()) as u32,
            temperature: 0.0,
        });
        if k == 417 || k == 555 {
            let last = pts.len() - 1;
            pts.def_grad[last].0[0] = 40.0;
        }
    }
    let mut buffers = ShapeBuffers::<D2>::new(ShapeFunction::LCpdi, &g, pts.len(), false);
    let err = buffers.compute(plain(ShapeFunction::LCpdi), &g, &pts);
    assert_eq!(err, Err(DomainLeftGrid { particle: 417 }));
    assert!(buffers
        .compute(plain(ShapeFunction::UGimp), &g, &pts)
        .is_ok());
}
