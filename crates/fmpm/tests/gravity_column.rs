//! A column settling under its own weight on a roller base, brought to rest by grid damping.
//!
//! **Problem.** A plane-stress column 0 ≤ x ≤ W = 4 mm, 0 ≤ y ≤ H = 20 mm (E = 1 MPa, ν = 0,
//! ρ = 1.5 g/cm³; mm-g-s units) in gravity g = −9806.65 mm/s² ŷ rests on a roller at y = 0
//! (a symmetry plane, `symmin` = 0: v_y = 0 on the plane, velocities reflected outside it); its
//! sides and top are free. It starts unstressed at rest, so it first oscillates; constant grid
//! damping α_g = 2ω₁, ω₁ = πc/(2H), c = sqrt(E/ρ) (critical for the first mode), brings it to
//! static equilibrium, and the state after 20/ω₁ is compared.
//!
//! **Analytic solution.** Equilibrium ∂σ_yy/∂y = ρg with σ_yy(H) = 0 gives the hydrostatic
//! column σ_yy(y) = −ρg(H − y), σ_xx = σ_xy = 0 (e.g. Timoshenko & Goodier, *Theory of
//! Elasticity*, 3rd ed., §100, the bar under its own weight), and the base reaction equals the
//! weight ρgHW. With ν = 0 this satisfies the roller exactly. (With ν ≠ 0 it does not: its base
//! would bulge, u_y(x, 0) = νρg(x − W/2)²/(2E), and a flat roller adds a self-equilibrated
//! Saint-Venant layer of order νρgW/8; at ν = 0.3 the engine shows it as ±1% of ρgH in the bottom
//! cells. That is physics, not discretisation error, so ν = 0 is used.)
//!
//! **Compared** (at h = 2, 1, 0.5 mm; stresses at the particles' initial y, which moves by
//! at most ε = ρgH/E = 2.9e-4 of H):
//!
//! Classic and uGIMP (linear grid functions):
//! - Particle σ_yy, relative L2 norm over particles. Each cell's strain is constant and both
//!   particle rows of a cell (at ±h/4 from its centre) carry the cell's stress, so the error is
//!   ±ρgh/4 and its relative L2 norm is (√3/4)(h/H): asserted within 5% of that (measured
//!   4.324e-2, 2.157e-2, 1.075e-2 against 4.330e-2, 2.165e-2, 1.083e-2): first order, rate 1.
//! - Cell means of σ_yy against σ_yy at the cell centre: 1D linear elements loaded by their
//!   lumped (= consistent, for uniform ρ) weights are nodally exact, so what is left is the
//!   O(ε) geometric non-linearity (measured ≤ 2.8e-4 ρgH, and ten times smaller with g/10):
//!   asserted ≤ 2ε ρgH.
//! - σ_xx and σ_xy: zero for ν = 0; asserted ≤ 1e-12 ρgH (measured 1e-16).
//! - Base reaction (sum of the BC reactions in y) against the weight: asserted within 1e-5
//!   (measured ≤ 1e-6), positive (the support pushes up).
//! - Rest: kinetic energy ≤ 1e-8 of the strain energy (measured ≤ 3e-11).
//!
//! B2SPLINE and B2GIMP: the quadratic functions reach the first node row inside the body from
//! particles on both sides of the plane, but a symmetry plane only reflects velocities (as in
//! NairnMPM, algorithm notes §12.2): the mirror particles' mass and force at that row are
//! missing, so the bottom cell's mean σ_yy is off by 0.167–0.168 ρgH at every h (a relative
//! error of the base stress, not of ρgh). This is bounded (≤ 0.2 ρgH) and documented rather
//! than asserted small. Away from the base (y ≥ 2 mm) the particle σ_yy error is asserted
//! ≤ 1e-3 at h = 0.5 and to fall at an observed rate ≥ 1.5 (measured 2.4e-2, 6.5e-3, 4.7e-4
//! for B2GIMP, rates 1.9 and 3.8; 2.5e-2, 7.3e-3, 7.3e-4 for B2SPLINE, rates 1.8 and 3.3);
//! the reaction is asserted within 1e-4 of the weight and the kinetic energy ≤ 1e-4 of the
//! strain energy (B2 settles more slowly: 4e-5 at h = 2).

mod common;

use common::*;
use fmpm::model::{
    Analysis, Geometry, GlobalQuantity, GlobalQuantitySpec, Model, QuantityFilter, ShapeFunction,
};
use fmpm::simulation::ResolvedQuantity;
use fmpm::{Simulation, D2};
use std::collections::BTreeMap;
use std::f64::consts::PI;

const E: f64 = 1.0e6;
const RHO: f64 = 1.5e-3;
const G: f64 = 9806.65;
const H: f64 = 20.0;
const W: f64 = 4.0;

/// σ_yy of the hydrostatic column at height y.
fn sigma_yy(y: f64) -> f64 {
    -RHO * G * (H - y)
}

/// What one settled column gives, in units of ρgH where a stress.
#[derive(Debug)]
struct Settled {
    /// Relative L2 error of particle σ_yy over all particles.
    particle_l2: f64,
    /// Relative L2 error of particle σ_yy over particles with initial y ≥ 2 mm.
    particle_l2_above_2mm: f64,
    /// Largest cell-mean σ_yy error / ρgH, all cells.
    cell_max: f64,
    /// Largest |σ_xx|, |σ_xy| / ρgH.
    shear_and_lateral: f64,
    /// Base reaction / weight − 1.
    reaction_error: f64,
    /// KE / SE.
    rest: f64,
}

fn settle(h: f64, shape: ShapeFunction) -> Settled {
    let mut model = Model::new(
        Analysis::PlaneStress,
        grid(&[(-2.0 * h, W + 2.0 * h), (-2.0 * h, H + 2.0 * h)], h),
    );
    model.grid.axes[1].symmetry_min = Some(0.0);
    model.materials.push(linear_elastic("column", RHO, E, 0.0));
    model.method.shape = shape;
    model.regions.push(body(
        0,
        Geometry::Rect {
            min: [0.0, 0.0],
            max: [W, H],
        },
        [0.0; 3],
    ));
    model.gravity = [0.0, -G, 0.0];
    let omega1 = PI / (2.0 * H) * (E / RHO).sqrt();
    model.method.damping.grid = 2.0 * omega1;
    let mut sim = Simulation::<D2>::new(&model).expect("model is valid");
    let steps = (20.0 / omega1 / sim.clock.dt).ceil() as usize;
    for _ in 0..steps {
        advance(&mut sim);
    }

    let pts = &sim.particles;
    let n = pts.len();
    let scale = RHO * G * H;
    let (mut num, mut den, mut num2, mut den2, mut lateral) = (0.0, 0.0, 0.0, 0.0, 0.0f64);
    let mut cells: BTreeMap<(i64, i64), (f64, usize)> = BTreeMap::new();
    for p in 0..n {
        let [x0, y0] = pts.initial_position[p];
        let s = sim.cauchy_stress(p);
        let exact = sigma_yy(y0);
        num += (s[1] - exact).powi(2);
        den += exact * exact;
        if y0 >= 2.0 {
            num2 += (s[1] - exact).powi(2);
            den2 += exact * exact;
        }
        lateral = lateral.max(s[0].abs().max(s[5].abs()) / scale);
        let cell = cells
            .entry(((x0 / h).floor() as i64, (y0 / h).floor() as i64))
            .or_insert((0.0, 0));
        cell.0 += s[1];
        cell.1 += 1;
    }
    let cell_max = cells
        .iter()
        .map(|(&(_, j), &(sum, count))| {
            let yc = (j as f64 + 0.5) * h;
            (sum / count as f64 - sigma_yy(yc)).abs() / scale
        })
        .fold(0.0, f64::max);
    let reaction = sim.global_value(&ResolvedQuantity {
        spec: GlobalQuantitySpec {
            quantity: GlobalQuantity::Reaction(1),
            filter: QuantityFilter::All,
        },
        particle: None,
    });
    let weight = pts.mass.iter().sum::<f64>() * G;
    let s = Settled {
        particle_l2: (num / den).sqrt(),
        particle_l2_above_2mm: (num2 / den2).sqrt(),
        cell_max,
        shear_and_lateral: lateral,
        reaction_error: reaction / weight - 1.0,
        rest: kinetic_energy(&sim) / strain_energy(&sim),
    };
    eprintln!("{shape:?} h = {h}: {s:?}");
    s
}

const HS: [f64; 3] = [2.0, 1.0, 0.5];

#[test]
fn linear_shape_functions_give_the_hydrostatic_column_at_first_order() {
    let eps = RHO * G * H / E;
    for shape in [ShapeFunction::Classic, ShapeFunction::UGimp] {
        let runs: Vec<Settled> = HS.iter().map(|&h| settle(h, shape)).collect();
        for (h, s) in HS.iter().zip(&runs) {
            let predicted = 3f64.sqrt() / 4.0 * h / H;
            assert!(
                (s.particle_l2 / predicted - 1.0).abs() <= 0.05,
                "{shape:?} h = {h}: particle σ_yy L2 error {:e}, predicted {predicted:e}",
                s.particle_l2
            );
            assert!(
                s.cell_max <= 2.0 * eps,
                "{shape:?} h = {h}: cell-mean σ_yy off by {:e} ρgH (bound {:e})",
                s.cell_max,
                2.0 * eps
            );
            assert!(
                s.shear_and_lateral <= 1e-12,
                "{shape:?} h = {h}: σ_xx or σ_xy = {:e} ρgH",
                s.shear_and_lateral
            );
            assert!(
                s.reaction_error.abs() <= 1e-5,
                "{shape:?} h = {h}: reaction/weight − 1 = {:e}",
                s.reaction_error
            );
            assert!(s.rest <= 1e-8, "{shape:?} h = {h}: KE/SE = {:e}", s.rest);
        }
        for i in 1..runs.len() {
            let rate = (runs[i - 1].particle_l2 / runs[i].particle_l2).log2();
            eprintln!("{shape:?} rate h = {} → {}: {rate:.3}", HS[i - 1], HS[i]);
        }
    }
}

#[test]
fn b2_families_converge_away_from_the_symmetry_plane_base() {
    for shape in [ShapeFunction::B2Spline, ShapeFunction::B2Gimp] {
        let runs: Vec<Settled> = HS.iter().map(|&h| settle(h, shape)).collect();
        for (h, s) in HS.iter().zip(&runs) {
            assert!(
                s.cell_max <= 0.2,
                "{shape:?} h = {h}: cell-mean σ_yy off by {:e} ρgH near the base",
                s.cell_max
            );
            assert!(
                s.shear_and_lateral <= 1e-12,
                "{shape:?} h = {h}: σ_xx or σ_xy = {:e} ρgH",
                s.shear_and_lateral
            );
            assert!(
                s.reaction_error.abs() <= 1e-4,
                "{shape:?} h = {h}: reaction/weight − 1 = {:e}",
                s.reaction_error
            );
            assert!(s.rest <= 1e-4, "{shape:?} h = {h}: KE/SE = {:e}", s.rest);
        }
        let finest = runs.last().expect("three runs").particle_l2_above_2mm;
        assert!(
            finest <= 1e-3,
            "{shape:?}: σ_yy error above 2 mm {finest:e} at h = 0.5"
        );
        for i in 1..runs.len() {
            let rate = (runs[i - 1].particle_l2_above_2mm / runs[i].particle_l2_above_2mm).log2();
            eprintln!(
                "{shape:?} rate above 2 mm, h = {} → {}: {rate:.2}",
                HS[i - 1],
                HS[i]
            );
            assert!(rate >= 1.5, "{shape:?}: rate {rate:.2} < 1.5");
        }
    }
}
