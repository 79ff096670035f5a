//! Axisymmetric MPM (Analysis 13) against the Lamé solution and against a 3D run.
//!
//! 1. Lamé: a thick-walled cylinder a ≤ r ≤ b under internal pressure p, long in z (symmetry
//!    planes at z = 0 and z = H make ε_zz = 0). Elasticity gives (Timoshenko & Goodier, Theory of
//!    Elasticity, §28): σ_rr = A − B/r², σ_θθ = A + B/r², σ_zz = ν(σ_rr + σ_θθ) = 2νA, with
//!    A = p a²/(b² − a²), B = p a² b²/(b² − a²). The pressure is applied as radial particle
//!    forces on the innermost column of particles (force per radian p·a·Δz each), and grid
//!    damping brings the cylinder to rest. Compared: the stresses averaged per cell, away from the
//!    two boundary columns, max |error| / p; tolerance 2% (measured 0.7%: the load sits a quarter cell inside the
//!    surface and the boundary layers are first order in h) on the cell-averaged stresses. It
//!    runs for uGIMP, Classic and lCPDI.
//! 2. An axisymmetric impact equals the 3D one: a cylindrical rod (radius 3, length 6) hits a
//!    rigid wall (a symmetry plane at z = 0) at 1000 mm/s. The axisymmetric run and a 3D run of a
//!    quarter rod (symmetry planes x = 0 and y = 0) must give the same kinetic-energy history
//!    relative to its initial value, within discretization error: max |Δ(KE/KE0)| < 0.05.

mod common;

use common::{body, grid, linear_elastic};
use fmpm::model::*;
use fmpm::{Dim, Simulation, D2, D3};

const E: f64 = 1e6;
const NU: f64 = 0.3;
const RHO: f64 = 1.5e-3;

fn lame_error(shape: ShapeFunction) -> f64 {
    let (a, b, height, h, p) = (5.0, 10.0, 2.0, 0.5, 1000.0);
    let mut spec = grid(&[(0.0, 12.0), (0.0, height)], h);
    spec.axes[1].symmetry_min = Some(0.0);
    spec.axes[1].symmetry_max = Some(height);
    let mut m = Model::new(Analysis::Axisymmetric, spec);
    m.materials.push(linear_elastic("tube", RHO, E, NU));
    m.regions.push(body(
        0,
        Geometry::Rect {
            min: [a, 0.0],
            max: [b, height],
        },
        [0.0; 3],
    ));
    m.method.shape = shape;
    // Particles are h/2 apart: each carries a height h/2 of the inner surface.
    m.particle_loads.push(ParticleLoad {
        particles: Region::new(Geometry::Rect {
            min: [a, 0.0],
            max: [a + 0.5 * h, height],
        }),
        direction: BcDirection::X,
        style: BcStyle::Constant {
            value: p * a * 0.5 * h,
            start: 0.0,
        },
        net: false,
    });
    // About twice the breathing-mode frequency ω0 ≈ sqrt(E/(ρ(1 − ν²)))/r_mean, so that
    // mode is near critically damped and decays like e^(−ω0 t); higher modes decay at α/2.
    let omega0 = (E / (RHO * (1.0 - NU * NU))).sqrt() / (0.5 * (a + b));
    m.method.damping.grid = 2.0 * omega0;
    m.timing.max_time = 6e-3;
    let mut sim = Simulation::<D2>::new(&m).unwrap();
    sim.run(&mut fmpm::NoArchives).unwrap();
    let big_a = p * a * a / (b * b - a * a);
    let big_b = p * a * a * b * b / (b * b - a * a);
    // Particle stresses alternate about the solution from one particle to the next (the usual
    // GIMP particle-scale oscillation); the cell averages are the converging quantity.
    let mut cells: std::collections::BTreeMap<u32, (f64, [f64; 3], usize)> = Default::default();
    for k in 0..sim.particles.len() {
        let s = sim.cauchy_stress(k);
        let e = cells
            .entry(sim.particles.cell[k])
            .or_insert((0.0, [0.0; 3], 0));
        e.0 += sim.particles.position[k][0];
        for (sum, v) in e.1.iter_mut().zip([s[0], s[2], s[1]]) {
            *sum += v;
        }
        e.2 += 1;
    }
    let mut worst = 0.0f64;
    for (r_sum, s_sum, n) in cells.values() {
        let r = r_sum / *n as f64;
        if r < a + h || r > b - h {
            continue;
        }
        let exact = [
            big_a - big_b / (r * r),
            big_a + big_b / (r * r),
            2.0 * NU * big_a,
        ];
        for (got, want) in s_sum.iter().zip(exact) {
            worst = worst.max((got / *n as f64 - want).abs() / p);
        }
    }
    worst
}

#[test]
fn a_pressurised_thick_cylinder_matches_lame() {
    for shape in [
        ShapeFunction::UGimp,
        ShapeFunction::Classic,
        ShapeFunction::LCpdi,
    ] {
        let error = lame_error(shape);
        println!("{shape:?}: max |σ − σ_Lamé| / p = {error:.4}");
        assert!(error < 0.02, "{shape:?}: {error}");
    }
}

/// KE/KE0 after each step of a rod impact, axisymmetric or 3D.
fn rod_impact<D: Dim>() -> Vec<f64> {
    let (radius, z0, z1, h, v) = (3.0, 0.0, 6.0, 0.5, -1000.0);
    let (analysis, mut spec, geometry) = if D::N == 2 {
        (
            Analysis::Axisymmetric,
            grid(&[(0.0, 5.0), (0.0, 9.0)], h),
            Geometry::Rect {
                min: [0.0, z0],
                max: [radius, z1],
            },
        )
    } else {
        (
            Analysis::ThreeD,
            grid(&[(0.0, 5.0), (0.0, 5.0), (0.0, 9.0)], h),
            Geometry::Cylinder {
                min: [-radius, -radius, z0],
                max: [radius, radius, z1],
                axis: Some(Axis::Z),
                radius: 1.0,
            },
        )
    };
    // The wall: a symmetry plane at z = 0; in 3D also the quarter planes x = 0 and y = 0.
    let z_axis = D::N - 1;
    spec.axes[z_axis].symmetry_min = Some(0.0);
    if D::N == 3 {
        spec.axes[0].symmetry_min = Some(0.0);
        spec.axes[1].symmetry_min = Some(0.0);
    }
    let mut m = Model::new(analysis, spec);
    m.materials.push(linear_elastic("rod", RHO, E, NU));
    let mut velocity = [0.0; 3];
    velocity[z_axis] = v;
    m.regions.push(body(0, geometry, velocity));
    m.method.shape = ShapeFunction::UGimp;
    let c = (E * (1.0 - NU) / ((1.0 + NU) * (1.0 - 2.0 * NU)) / RHO).sqrt();
    m.timing.max_time = 1.5 * (z1 - z0) / c * 2.0;
    let mut sim = Simulation::<D>::new(&m).unwrap();
    let ke = |sim: &Simulation<D>| {
        let p = &sim.particles;
        (0..p.len())
            .map(|k| 0.5 * p.mass[k] * p.velocity[k].as_ref().iter().map(|x| x * x).sum::<f64>())
            .sum::<f64>()
    };
    let k0 = ke(&sim);
    let mut history = Vec::new();
    while sim.clock.time <= sim.clock.max_time {
        fmpm::step::step(&mut sim).unwrap();
        sim.clock.time += sim.clock.dt;
        history.push(ke(&sim) / k0);
    }
    history
}

#[test]
fn an_axisymmetric_impact_agrees_with_the_3d_run() {
    let axi = rod_impact::<D2>();
    let full = rod_impact::<D3>();
    assert_eq!(axi.len(), full.len(), "both runs take the same time step");
    let worst = axi
        .iter()
        .zip(&full)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    let lowest = axi.iter().cloned().fold(f64::INFINITY, f64::min);
    println!(
        "max |Δ(KE/KE0)| = {worst:.4} over {} steps; lowest KE/KE0 {lowest:.3}",
        axi.len()
    );
    assert!(
        lowest < 0.8,
        "the rod must hit the wall: KE/KE0 only fell to {lowest}"
    );
    assert!(worst < 0.05, "axisymmetric and 3D differ by {worst}");
}
