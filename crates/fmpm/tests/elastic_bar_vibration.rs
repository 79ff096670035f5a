//! Axial vibration of a fixed–free elastic bar in its first mode (plane stress, uGIMP, USAVG+).
//!
//! **Problem.** A bar 0 ≤ x ≤ L = 100 mm, height H, 1 mm thick, E = 1 MPa, ρ = 1.5 g/cm³
//! (mm-g-s units: E = 1e6 g/(mm s²), ρ = 1.5e-3 g/mm³), clamped at x = 0 by zero-velocity BCs
//! on the grid line x = 0 and free elsewhere, starts unstressed with the first-mode velocity
//! v_x(x, 0) = v₀ sin(kx), k = π/(2L). This is the NairnMPM input
//! `shared/nairn-reference/bar-plane-stress/input.xml`, built in code.
//!
//! **Analytic solution.** The 1D wave equation ρ ü = E u'' with u(0) = 0, u'(L) = 0 (e.g.
//! Graff, *Wave Motion in Elastic Solids*, Dover 1991, §2.1; Timoshenko, Young & Weaver,
//! *Vibration Problems in Engineering*, §5.4), with u(x, 0) = 0 and u̇(x, 0) = v₀ sin(kx):
//!
//! u(x, t) = (v₀/ω) sin(kx) sin(ωt),  ω = k c,  c = sqrt(E/ρ),  T = 2π/ω = 4L/c,
//!
//! and the energy ½ ρ A v₀² L/2 is constant. In plane stress with ν = 0 the 2D problem is exactly
//! this 1D one: with σ_yy = E ε_yy and no Poisson coupling, a y-independent v_x stays
//! y-independent (the tensor-product shape functions factor, so the nodal velocity and force per
//! unit mass do not depend on y), whatever H. The clamp's y-BC is then irrelevant and it is kept
//! as in the reference input. With ν ≠ 0 a bar of finite height is a 2D problem; see the second
//! test.
//!
//! **Quantities, norms, tolerances** (ν = 0, H = 4 mm, v₀ = 2 mm/s, h = 4, 2, 1 mm, 2.3 periods).
//! v₀ is small so that the geometric non-linearity of the updated-Lagrangian hypoelastic bar
//! (strain amplitude v₀/c; its period shift is O((v₀/c)²)) stays below the discretisation error:
//! at the reference input's v₀ = 200 mm/s (strain 7.7e-3) the h = 1 period error changes sign,
//! from +3.2e-5 to −3.1e-5, and the tip excursions become asymmetric (+0.23%, −0.20%).
//!
//! - *Period* T_h: twice the mean spacing of the zero crossings of the mean particle velocity
//!   ū(t) ∝ cos(ωt) (crossings 1 → 5, linearly interpolated between steps; the crossings are
//!   where ū is straight, so the interpolation error is far below the measured errors).
//!   Relative error e_T = T_h/T − 1, measured 5.15e-4, 1.27e-4, 3.17e-5 ≈ 0.32 (h/L)²: the
//!   lumped-mass grid is softer than the continuum, so the period is long. Asserted:
//!   0 < e_T ≤ 0.4 (h/L)², and observed rate log2(e_T(h)/e_T(h/2)) in [1.8, 2.2].
//! - *Amplitude*: the peak tip displacement (mean over the last particle column at
//!   x_tip = L − h/4; the peak is refined by a parabola through the three samples around the
//!   largest), against (v₀/ω) sin(k x_tip). Asserted |error| ≤ 1e-3, falling with h.
//! - *Field*: max over all steps of ‖u_p − u(x_p⁰, t)‖₂ / ‖(v₀/ω) sin(k x_p⁰)‖₂ over particles,
//!   measured 6.6e-3, 1.6e-3, 4.3e-4. Asserted ≤ 1e-2 at h = 4 and rate ≥ 1.7 (second order;
//!   the phase error from e_T accumulates over the run).
//! - *Energy* KE + SE (Σ ½ m v² + Σ m w): max |E(t)/E(0) − 1|, measured 3.3e-4, 6.9e-5, 1.6e-5
//!   (the scheme dissipates slightly). Asserted ≤ 1e-3 at h = 4 and rate ≥ 1.7.
//!
//! Each bound leaves a margin of about 25–50% over the measured value, far below the errors a
//! wrong modulus, density, BC or time integration would make (e.g. the plane-strain modulus
//! would shorten the ν = 0.33 period by 5.6%, a first-order scheme would show rate 1).

mod common;

use common::*;
use fmpm::model::{Analysis, BcDirection, Geometry, Model, ShapeFunction, StrainUpdate};
use fmpm::{Simulation, D2};
use std::f64::consts::PI;

const E: f64 = 1.0e6;
const RHO: f64 = 1.5e-3;
const L: f64 = 100.0;

/// One bar run's set-up.
struct Bar {
    /// Cell size (mm).
    h: f64,
    /// Bar height (mm).
    height: f64,
    /// Poisson's ratio.
    nu: f64,
    /// Initial velocity amplitude (mm/s).
    v0: f64,
    /// Also fix v_y on the clamp line (as the reference input does).
    clamp_y: bool,
}

/// What one run measured.
#[derive(Debug)]
struct Measured {
    period_error: f64,
    amplitude_error: f64,
    field_error: f64,
    energy_drift: f64,
}

/// The analytic first-mode solution: (ω, T, k).
fn first_mode() -> (f64, f64, f64) {
    let c = (E / RHO).sqrt();
    let k = PI / (2.0 * L);
    (k * c, 4.0 * L / c, k)
}

/// Times where `f` changes sign, linearly interpolated.
fn zero_crossings(t: &[f64], f: &[f64]) -> Vec<f64> {
    (1..t.len())
        .filter(|&i| (f[i - 1] > 0.0) != (f[i] > 0.0))
        .map(|i| t[i - 1] + (t[i] - t[i - 1]) * f[i - 1] / (f[i - 1] - f[i]))
        .collect()
}

/// The largest sample of `f`, refined by the vertex of the parabola through it and its
/// neighbours.
fn refined_peak(f: &[f64]) -> f64 {
    let i = (1..f.len() - 1)
        .max_by(|&a, &b| f[a].total_cmp(&f[b]))
        .expect("history has samples");
    let (a, b, c) = (f[i - 1], f[i], f[i + 1]);
    b - (c - a).powi(2) / (8.0 * (c - 2.0 * b + a))
}

fn run(bar: &Bar) -> Measured {
    let (omega, period, k) = first_mode();
    let h = bar.h;
    let mut model = Model::new(
        Analysis::PlaneStress,
        grid(
            &[(-2.0 * h, L + 2.0 * h), (-2.0 * h, bar.height + 2.0 * h)],
            h,
        ),
    );
    model.materials.push(linear_elastic("bar", RHO, E, bar.nu));
    model.method.shape = ShapeFunction::UGimp;
    model.method.strain_update = StrainUpdate::UsavgPlus;
    let vx = format!("{}*sin(pi*x/{})", bar.v0, 2.0 * L);
    model.regions.push(body_with_functions(
        0,
        Geometry::Rect {
            min: [0.0, 0.0],
            max: [L, bar.height],
        },
        [0.0; 3],
        [Some(&vx), None, None],
    ));
    let clamp = Geometry::Line {
        p1: [0.0, -2.0 * h],
        p2: [0.0, bar.height + 2.0 * h],
        tolerance: 1e-6 * h,
    };
    model
        .velocity_bcs
        .push(fixed_velocity(clamp.clone(), BcDirection::X, 0.0));
    if bar.clamp_y {
        model
            .velocity_bcs
            .push(fixed_velocity(clamp, BcDirection::Y, 0.0));
    }
    let mut sim = Simulation::<D2>::new(&model).expect("model is valid");

    let n = sim.particles.len();
    let x0: Vec<f64> = sim.particles.position.iter().map(|x| x[0]).collect();
    let x_tip = x0.iter().copied().fold(f64::MIN, f64::max);
    let tip: Vec<usize> = (0..n).filter(|&p| x0[p] == x_tip).collect();
    let shape_norm = x0
        .iter()
        .map(|x| (bar.v0 / omega * (k * x).sin()).powi(2))
        .sum::<f64>()
        .sqrt();
    let e0 = kinetic_energy(&sim);
    let mean_vx = |sim: &Simulation<D2>| sim.particles.velocity.iter().map(|v| v[0]).sum::<f64>();

    let (mut times, mut vbar, mut u_tip) = (vec![0.0], vec![mean_vx(&sim)], vec![0.0]);
    let (mut field_error, mut energy_drift) = (0.0f64, 0.0f64);
    let steps = (2.3 * period / sim.clock.dt).ceil() as usize;
    for _ in 0..steps {
        advance(&mut sim);
        let t = sim.clock.time;
        let pts = &sim.particles;
        times.push(t);
        vbar.push(mean_vx(&sim));
        u_tip.push(tip.iter().map(|&p| pts.position[p][0] - x0[p]).sum::<f64>() / tip.len() as f64);
        let err2: f64 = (0..n)
            .map(|p| {
                let exact = bar.v0 / omega * (k * x0[p]).sin() * (omega * t).sin();
                (pts.position[p][0] - x0[p] - exact).powi(2)
            })
            .sum();
        field_error = field_error.max(err2.sqrt() / shape_norm);
        let e = kinetic_energy(&sim) + strain_energy(&sim);
        energy_drift = energy_drift.max((e / e0 - 1.0).abs());
    }
    let z = zero_crossings(&times, &vbar);
    assert!(
        z.len() >= 5,
        "mean velocity crossed zero only {} times",
        z.len()
    );
    let measured_period = (z[4] - z[0]) / 2.0;
    let amplitude = bar.v0 / omega * (k * x_tip).sin();
    let m = Measured {
        period_error: measured_period / period - 1.0,
        amplitude_error: refined_peak(&u_tip) / amplitude - 1.0,
        field_error,
        energy_drift,
    };
    eprintln!(
        "h = {h}, H = {}, ν = {}, v0 = {}, clamp_y = {}: {m:?}",
        bar.height, bar.nu, bar.v0, bar.clamp_y
    );
    m
}

fn rate(coarse: f64, fine: f64) -> f64 {
    (coarse.abs() / fine.abs()).log2()
}

#[test]
fn first_mode_period_amplitude_and_energy_converge_at_second_order() {
    let hs = [4.0, 2.0, 1.0];
    let runs: Vec<Measured> = hs
        .iter()
        .map(|&h| {
            run(&Bar {
                h,
                height: 4.0,
                nu: 0.0,
                v0: 2.0,
                clamp_y: true,
            })
        })
        .collect();
    for (h, m) in hs.iter().zip(&runs) {
        let bound = 0.4 * (h / L).powi(2);
        assert!(
            m.period_error > 0.0 && m.period_error <= bound,
            "h = {h}: period error {:e}, expected in (0, {bound:e}]",
            m.period_error
        );
        assert!(
            m.amplitude_error.abs() <= 1e-3,
            "h = {h}: amplitude error {:e}",
            m.amplitude_error
        );
    }
    assert!(
        runs[0].field_error <= 1e-2,
        "field error {:e}",
        runs[0].field_error
    );
    assert!(
        runs[0].energy_drift <= 1e-3,
        "energy drift {:e}",
        runs[0].energy_drift
    );
    for i in 1..runs.len() {
        let (c, f) = (&runs[i - 1], &runs[i]);
        let rates = [
            rate(c.period_error, f.period_error),
            rate(c.field_error, f.field_error),
            rate(c.energy_drift, f.energy_drift),
        ];
        eprintln!(
            "rates h = {} → {}: period {:.2}, field {:.2}, energy {:.2}",
            hs[i - 1],
            hs[i],
            rates[0],
            rates[1],
            rates[2]
        );
        assert!(
            (1.8..=2.2).contains(&rates[0]),
            "period error rate {:.2}",
            rates[0]
        );
        assert!(rates[1] >= 1.7, "field error rate {:.2}", rates[1]);
        assert!(rates[2] >= 1.7, "energy drift rate {:.2}", rates[2]);
        assert!(
            f.amplitude_error.abs() < c.amplitude_error.abs(),
            "amplitude error does not fall with h"
        );
    }
}

/// ν = 0.33 on the reference input's geometry (100 × 10 mm, h = 2 mm).
///
/// **Analytic solution.** A bar with free lateral faces in plane stress carries uniaxial stress,
/// so its axial wave speed is sqrt(E/ρ) whatever ν (the plane-strain value would be
/// sqrt(E/((1 − ν²)ρ)), 5.6% faster). Lateral inertia lengthens the period slightly: the
/// Rayleigh–Love rod gives ω ≈ kc(1 − ν²k²r²/2), r² = H²/12 (Graff §2.10), +1.1e-4 here.
///
/// - *Roller clamp* (only v_x = 0 at x = 0), v₀ = 2 mm/s: the rod theory applies; measured
///   period error +2.6e-4 (the ν = 0 discretisation error at h = 2 is 1.3e-4, plus the
///   Rayleigh–Love 1.1e-4). Asserted within (0, 5e-4].
/// - *Full clamp* (v_x = v_y = 0 at x = 0, the reference input): the clamp also stops the
///   lateral Poisson contraction at x = 0, a constraint, which by Rayleigh's theorem cannot lower
///   a natural frequency; measured period error −1.46e-3. Asserted shorter than the roller
///   bar's, and within 3e-3 of 4L/c.
#[test]
fn poisson_bar_period_follows_rod_theory_and_the_clamp_stiffens_it() {
    let bar = |clamp_y| Bar {
        h: 2.0,
        height: 10.0,
        nu: 0.33,
        v0: 2.0,
        clamp_y,
    };
    let roller = run(&bar(false));
    let clamped = run(&bar(true));
    assert!(
        roller.period_error > 0.0 && roller.period_error <= 5e-4,
        "roller-clamped bar: period error {:e}",
        roller.period_error
    );
    assert!(
        clamped.period_error < roller.period_error,
        "the full clamp did not shorten the period ({:e} vs {:e})",
        clamped.period_error,
        roller.period_error
    );
    assert!(
        clamped.period_error.abs() <= 3e-3,
        "fully clamped bar: period error {:e}",
        clamped.period_error
    );
    assert!(roller.energy_drift <= 1e-3 && clamped.energy_drift <= 1e-3);
}
