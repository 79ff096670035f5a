//! Spatial convergence on a manufactured solution: an axis-aligned displacement wave of 1% and
//! 10% strain, for uGIMP, lCPDI, qCPDI and the B2 families.
//!
//! **Problem.** Plane stress, ν = 0, Type 1 (E = 1 MPa, ρ0 = 1.5 g/cm³, mm-g-s units), a bar
//! −L ≤ X ≤ 2L (L = 64 mm) one cell high, 4 points per cell, symmetry planes at X = −L and
//! X = 2L, USAVG+, FLIP, time step 0.1 h/c. With ν = 0 and v_y = 0 the 2D problem is exactly
//! 1D (every family is a tensor product in y here: the domains stay axis-aligned).
//!
//! **Manufactured solution** (the axis-aligned displacement field of MPM verification, e.g.
//! Wallstedt & Guilkey, "An evaluation of explicit time integration schemes for use with the
//! generalized interpolation material point method", J. Comput. Phys. 227, 9628–9642 (2008)):
//!
//! u(X, t) = A sin(kX) sin(ωt),  k = π/L,  ω = ck,  c = sqrt(E/ρ0),
//!
//! so F = 1 + Ak cos(kX) sin(ωt). Type 1 accumulates dσ̃ = (E/ρ0) L Δt, which in 1D is the
//! Kirchhoff stress τ = ρ0σ̃ = E ln F, and the first Piola stress is P = τ/F. Momentum balance
//! ρ0 ü = ∂P/∂X + ρ0 b then needs the body force
//!
//! b(X, t) = A sin(kX) sin(ωt) c²k² [(1 − ln F)/F² − 1],
//!
//! of order A² (the linear part cancels with ω = ck). u vanishes at X = −L, 0, L, 2L and is odd
//! about each, so the symmetry planes (zero normal velocity and the reflected outer row) are
//! exact. The engine's particle loads are functions of the current position, and b is a function
//! of X, so the test writes F_p = m_p b(X_p, t + Δt/2) into each particle's external force
//! before every step (with no `LoadBC` the load stage leaves that array alone).
//!
//! **Quantity and norm.** e = max over steps of sqrt(mean over the particles with 0 ≤ X_p ≤ L
//! of (u_p − u(X_p, t))²) / A, up to t = 0.44 L/c (ωt = 0.44π, u at 98% of its peak). The middle
//! half-wave is compared, and the run stops before a wave from the ends can reach it: with
//! quadratic B-splines the nodes within 1.5 h of a boundary have one-sided supports, and
//! comparing the whole bar [0, L] between symmetry planes measured orders 0.9–1.3 for B2SPLINE,
//! B2GIMP and B2CPDI (errors 3.5–5 times those of GIMP at h = 4), while GIMP and CPDI kept theirs.
//!
//! **Measured** (h = 4, 2, 1 mm; 16, 32, 64 cells per half-wave):
//! - 1% strain (A k = 0.01): every family at order 1.97–2.02 (lCPDI 1.99, 1.97; uGIMP 2.01,
//!   2.00; B2CPDI 2.00, 2.00).
//! - 10% strain (A k = 0.1; A = 2 cells at h = 1): lCPDI 1.97, 1.97; qCPDI 2.04, 2.00; B2GIMP
//!   2.01, 2.00; B2CPDI 2.01, 2.00. uGIMP falls to 1.47, 0.91 and B2SPLINE to 1.63, 1.06: their
//!   undeformed domains (uGIMP) or point quadrature (B2SPLINE) leave an error that no longer
//!   shrinks like h² once particles cross cells; at h = 1 uGIMP's error is 2.65 times lCPDI's.
//!   At 0.2 h/c the finest CPDI and B2GIMP rates (h = 1 → 0.5) drop to 1.3–1.9: a time-step
//!   error, which is why the step is 0.1 h/c.
//!
//! **Asserted.** Order ≥ 1.8 between successive grids for every family at 1% strain, and for
//! lCPDI, qCPDI, B2GIMP and B2CPDI at 10% strain (the errors that should be second order);
//! at 10% strain uGIMP's error on the finest grid is more than twice lCPDI's; and the coarsest
//! errors are below 6e-3 (a wrong body force or modulus gives errors of order 1).

mod common;

use common::*;
use fmpm::model::{Analysis, AxisSpec, Geometry, GridSpec, Model, ShapeFunction, StrainUpdate};
use fmpm::{Simulation, D2};
use std::f64::consts::PI;

const E: f64 = 1.0e6;
const RHO: f64 = 1.5e-3;
const L: f64 = 64.0;
const CELLS: [f64; 3] = [4.0, 2.0, 1.0];

/// e(h) for one family and strain amplitude A k.
fn error(shape: ShapeFunction, h: f64, strain: f64) -> f64 {
    let c = (E / RHO).sqrt();
    let k = PI / L;
    let a = strain / k;
    let omega = c * k;
    let mut x_axis = AxisSpec::with_cell_size(-L, 2.0 * L, h);
    x_axis.symmetry_min = Some(-L);
    x_axis.symmetry_max = Some(2.0 * L);
    let mut model = Model::new(
        Analysis::PlaneStress,
        GridSpec::regular(vec![x_axis, AxisSpec::with_cell_size(0.0, h, h)], 1.0),
    );
    model.materials.push(linear_elastic("bar", RHO, E, 0.0));
    model.method.shape = shape;
    model.method.strain_update = StrainUpdate::UsavgPlus;
    model.timing.cfl_factor = 0.1;
    let vx = format!("{}*sin({k}*x)", a * omega);
    model.regions.push(body_with_functions(
        0,
        Geometry::Rect {
            min: [-L, 0.0],
            max: [2.0 * L, h],
        },
        [0.0; 3],
        [Some(&vx), None, None],
    ));
    let mut sim = Simulation::<D2>::new(&model).expect("model is valid");

    let x0: Vec<f64> = sim
        .particles
        .initial_position
        .iter()
        .map(|x| x[0])
        .collect();
    let middle: Vec<usize> = (0..x0.len())
        .filter(|&p| (0.0..=L).contains(&x0[p]))
        .collect();
    let exact = |x: f64, t: f64| a * (k * x).sin() * (omega * t).sin();
    let body_force = |x: f64, t: f64| {
        let s = (omega * t).sin();
        let f = 1.0 + a * k * (k * x).cos() * s;
        a * (k * x).sin() * s * c * c * k * k * ((1.0 - f.ln()) / (f * f) - 1.0)
    };
    let steps = (0.44 * L / c / sim.clock.dt).ceil() as usize;
    let mut e = 0.0f64;
    for _ in 0..steps {
        let t_mid = sim.clock.time + 0.5 * sim.clock.dt;
        for (p, &x) in x0.iter().enumerate() {
            sim.particles.external_force[p][0] = sim.particles.mass[p] * body_force(x, t_mid);
        }
        advance(&mut sim);
        let t = sim.clock.time;
        let pos = &sim.particles.position;
        let sum: f64 = middle
            .iter()
            .map(|&p| (pos[p][0] - x0[p] - exact(x0[p], t)).powi(2))
            .sum();
        e = e.max((sum / middle.len() as f64).sqrt() / a);
    }
    e
}

/// Errors on the three grids and the orders between them, printed.
fn convergence(shape: ShapeFunction, strain: f64) -> ([f64; 3], [f64; 2]) {
    let e = CELLS.map(|h| error(shape, h, strain));
    let orders = [(e[0] / e[1]).log2(), (e[1] / e[2]).log2()];
    eprintln!(
        "strain {strain}: {shape:?}: e = {:.3e}, {:.3e}, {:.3e}; orders {:.2}, {:.2}",
        e[0], e[1], e[2], orders[0], orders[1]
    );
    (e, orders)
}

fn assert_second_order(shape: ShapeFunction, strain: f64) -> [f64; 3] {
    let (e, orders) = convergence(shape, strain);
    assert!(
        e[0] < 6e-3,
        "{shape:?} at strain {strain}: error {:e} on the coarsest grid",
        e[0]
    );
    for (i, order) in orders.iter().enumerate() {
        assert!(
            *order >= 1.8,
            "{shape:?} at strain {strain}: order {order:.2} between h = {} and {}",
            CELLS[i],
            CELLS[i + 1]
        );
    }
    e
}

#[test]
fn every_family_converges_at_second_order_at_small_strain() {
    for shape in [
        ShapeFunction::UGimp,
        ShapeFunction::LCpdi,
        ShapeFunction::QCpdi,
        ShapeFunction::B2Spline,
        ShapeFunction::B2Gimp,
        ShapeFunction::B2Cpdi,
    ] {
        assert_second_order(shape, 0.01);
    }
}

#[test]
fn cpdi_and_b2gimp_keep_second_order_at_ten_percent_strain_where_ugimp_loses_it() {
    let cpdi = assert_second_order(ShapeFunction::LCpdi, 0.1);
    for shape in [
        ShapeFunction::QCpdi,
        ShapeFunction::B2Gimp,
        ShapeFunction::B2Cpdi,
    ] {
        assert_second_order(shape, 0.1);
    }
    let (gimp, _) = convergence(ShapeFunction::UGimp, 0.1);
    convergence(ShapeFunction::B2Spline, 0.1);
    assert!(
        gimp[2] > 2.0 * cpdi[2],
        "uGIMP error {:e} is not above twice lCPDI's {:e} at h = 1",
        gimp[2],
        cpdi[2]
    );
}
