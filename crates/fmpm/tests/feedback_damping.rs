//! Feedback (Nosé–Hoover-type) grid damping driving a falling body to a target kinetic energy.
//!
//! A free body in gravity g with grid damping α moves rigidly: dv/dt = g − αv. Feedback damping
//! advances α by dα/dt = 2γ(K − K_T)/M with K the grid kinetic energy (= ½Mv² for rigid
//! motion; `fmpm-algorithm-notes.md` §6.3). Its fixed point is the terminal state
//! ½Mv_T² = K_T, α* = g/v_T. Linearised, (v, α) obeys λ² + α*λ + 2γv_T² = 0; with v_T = 50 mm/s,
//! g = 1000 mm/s² and γ = 0.02 /mm² this is critically damped at λ = −10 /s, so after 1.5 s the
//! distance from the fixed point has shrunk by about (1 + 15)e⁻¹⁵ ≈ 5e-6: we ask for 1e-3.
//! With a cap α_max < α*, α must sit exactly at the cap and the body falls at v = g/α_max.

use fmpm::model::*;
use fmpm::{Simulation, D2};

const G: f64 = 1000.0;
const V_TERMINAL: f64 = 50.0;

fn falling_block(max_alpha: Option<f64>) -> Simulation<D2> {
    let mut m = Model::new(
        Analysis::PlaneStrain,
        GridSpec::regular(
            vec![
                AxisSpec::with_cell_size(0.0, 10.0, 1.0),
                AxisSpec::with_cell_size(-160.0, 10.0, 1.0),
            ],
            1.0,
        ),
    );
    m.materials.push(MaterialSpec::LinearElastic(LinearElastic {
        name: "soft".into(),
        rho: 1.5e-3,
        e: 1e3,
        nu: 0.3,
        alpha: 0.0,
    }));
    m.regions.push(MaterialRegion::Body(Body {
        material: 0,
        angle: 0.0,
        thickness: None,
        velocity: [0.0; 3],
        velocity_functions: [None, None, None],
        temperature: 0.0,
        points_per_cell: None,
        shapes: vec![BodyShape::Region(Region::new(Geometry::Rect {
            min: [2.0, 2.0],
            max: [8.0, 8.0],
        }))],
    }));
    m.method.shape = ShapeFunction::UGimp;
    m.gravity = [0.0, -G, 0.0];
    // K_T = ½ M v_T² with M the body's mass (36 mm² × 1 mm × ρ).
    let mass = 36.0 * 1.5e-3;
    let target = 0.5 * mass * V_TERMINAL * V_TERMINAL;
    m.method.damping.grid_feedback = Some(FeedbackDamping {
        gain: 0.02,
        target: Some(TimeFunction {
            function: fmpm::function::UserFunction::parse(&format!("{target}"), &["t"]).unwrap(),
            time_scale: 1.0,
            value_scale: 1.0,
        }),
        max_alpha,
    });
    m.timing.max_time = 1.5;
    Simulation::<D2>::new(&m).unwrap()
}

fn kinetic_energy(sim: &Simulation<D2>) -> f64 {
    let p = &sim.particles;
    (0..p.len())
        .map(|k| 0.5 * p.mass[k] * (p.velocity[k][0].powi(2) + p.velocity[k][1].powi(2)))
        .sum()
}

#[test]
fn feedback_damping_settles_at_the_target_kinetic_energy() {
    let mut sim = falling_block(None);
    sim.run(&mut fmpm::NoArchives).unwrap();
    let mass: f64 = sim.particles.mass.iter().sum();
    let target = 0.5 * mass * V_TERMINAL * V_TERMINAL;
    let k = kinetic_energy(&sim);
    let alpha = sim.damping.grid_alpha(sim.clock.time);
    assert!(
        (k - target).abs() < 1e-3 * target,
        "K = {k}, target {target}"
    );
    assert!(
        (alpha - G / V_TERMINAL).abs() < 1e-3 * G / V_TERMINAL,
        "α = {alpha}, expected {}",
        G / V_TERMINAL
    );
}

#[test]
fn feedback_damping_respects_its_maximum() {
    let cap = 10.0;
    let mut sim = falling_block(Some(cap));
    sim.run(&mut fmpm::NoArchives).unwrap();
    assert_eq!(sim.damping.grid_alpha(sim.clock.time), cap);
    // Terminal velocity with α pinned at the cap: v = g/α_max.
    let v = sim.particles.velocity[0][1];
    assert!(
        (v + G / cap).abs() < 1e-3 * G / cap,
        "v = {v}, expected {}",
        -G / cap
    );
}
