//! FMPM(k), XPIC(k) and PIC against FLIP on problems with known answers.
//!
//! 1. Momentum: with no boundary conditions, total linear momentum Σ m_p v_p is conserved to
//!    round-off by every method, since (I − SS⁺)^k Q·M = 0 for any particle field Q (Nairn &
//!    Hammerquist, CMAME 377, 113667 (2021), eqs. 1.75–1.76). Measured on two colliding blocks.
//! 2. Dissipation: on a fixed–free elastic bar vibrating in its first mode (ν = 0, so the
//!    problem is the 1D one, u = (v0/ω) sin(πx/2L) sin ωt, ω = πc/2L, c = sqrt(E/ρ)), FLIP
//!    conserves energy while PIC = FMPM(1) damps it; FMPM(k) approaches FLIP as k grows because
//!    its effective mass matrix approaches the consistent one (m̃_k⁻¹ m̃ = I − A^k). After ten
//!    periods the total energy must be ordered PIC < FMPM(2) < FMPM(4), with FMPM(8) within a
//!    few percent of FLIP.
//! 3. Scheduling: PeriodicXPIC every N steps runs FMPM on steps N, 2N, … (verbose notices).

mod common;

use common::every_step;
use fmpm::function::UserFunction;
use fmpm::model::*;
use fmpm::{Simulation, D2};

fn elastic(name: &str, nu: f64) -> MaterialSpec {
    MaterialSpec::LinearElastic(LinearElastic {
        name: name.into(),
        rho: 1.5e-3,
        e: 1e6,
        nu,
        alpha: 0.0,
    })
}

fn rect_body(
    material: usize,
    min: [f64; 2],
    max: [f64; 2],
    velocity: [f64; 3],
    vx: Option<&str>,
) -> MaterialRegion {
    MaterialRegion::Body(Body {
        material,
        angle: 0.0,
        thickness: None,
        velocity,
        velocity_functions: [
            vx.map(|f| UserFunction::parse(f, &["x", "y", "z"]).unwrap()),
            None,
            None,
        ],
        temperature: 0.0,
        points_per_cell: None,
        shapes: vec![BodyShape::Region(Region::new(Geometry::Rect { min, max }))],
    })
}

fn momentum(sim: &Simulation<D2>) -> [f64; 2] {
    let p = &sim.particles;
    let mut out = [0.0; 2];
    for (m, v) in p.mass.iter().zip(&p.velocity) {
        for (total, v_a) in out.iter_mut().zip(v) {
            *total += m * v_a;
        }
    }
    out
}

#[test]
fn every_method_conserves_total_momentum_in_an_impact() {
    let grid = GridSpec::regular(
        vec![
            AxisSpec::with_cell_size(0.0, 24.0, 1.0),
            AxisSpec::with_cell_size(0.0, 10.0, 1.0),
        ],
        1.0,
    );
    for update in [
        ParticleUpdate::Flip,
        ParticleUpdate::Fmpm { order: 1 },
        ParticleUpdate::Fmpm { order: 2 },
        ParticleUpdate::Fmpm { order: 5 },
        ParticleUpdate::Xpic { order: 1 },
        ParticleUpdate::Xpic { order: 3 },
    ] {
        let mut m = Model::new(Analysis::PlaneStrain, grid.clone());
        m.materials.push(elastic("a", 0.3));
        m.materials.push(elastic("b", 0.3));
        m.method.shape = ShapeFunction::UGimp;
        m.regions.push(rect_body(
            0,
            [2.0, 2.0],
            [10.0, 8.0],
            [2000.0, 300.0, 0.0],
            None,
        ));
        m.regions.push(rect_body(
            1,
            [12.0, 3.0],
            [20.0, 7.0],
            [-1500.0, 0.0, 0.0],
            None,
        ));
        m.custom_tasks = every_step(update);
        let mut sim = Simulation::<D2>::new(&m).unwrap();
        let p0 = momentum(&sim);
        let scale = p0[0].abs().max(p0[1].abs());
        for _ in 0..150 {
            fmpm::step::step(&mut sim).unwrap();
            sim.clock.time += sim.clock.dt;
        }
        let p1 = momentum(&sim);
        for a in 0..2 {
            assert!(
                (p1[a] - p0[a]).abs() < 1e-12 * scale,
                "{}: momentum {a} drifted from {} to {}",
                update.describe(),
                p0[a],
                p1[a]
            );
        }
        // The blocks did collide: the first block's velocity changed.
        let v_first = sim.particles.velocity[0][0];
        assert!(
            (v_first - 2000.0).abs() > 100.0,
            "{}: no impact happened",
            update.describe()
        );
    }
}

/// Total energy (KE + SE, internal units) after `periods` periods of the first bar mode.
fn bar_energy_after(update: ParticleUpdate, periods: f64) -> (f64, f64) {
    let (length, height, v0) = (40.0, 4.0, 100.0);
    let mut m = Model::new(
        Analysis::PlaneStress,
        GridSpec::regular(
            vec![
                AxisSpec::with_cell_size(-2.0, length + 2.0, 2.0),
                AxisSpec::with_cell_size(-2.0, height + 2.0, 2.0),
            ],
            1.0,
        ),
    );
    m.materials.push(elastic("bar", 0.0));
    m.method.shape = ShapeFunction::UGimp;
    let vx = format!("{v0}*sin(pi*x/(2*{length}))");
    m.regions.push(rect_body(
        0,
        [0.0, 0.0],
        [length, height],
        [0.0; 3],
        Some(&vx),
    ));
    m.velocity_bcs.push(VelocityBc {
        nodes: NodeSelector::Region(Region::new(Geometry::Line {
            p1: [0.0, -2.0],
            p2: [0.0, height + 2.0],
            tolerance: 0.2,
        })),
        direction: BcDirection::X,
        style: BcStyle::Constant {
            value: 0.0,
            start: 0.0,
        },
        id: 0,
    });
    let c = (1e6f64 / 1.5e-3).sqrt();
    let period = 4.0 * length / c;
    m.timing.max_time = periods * period;
    // High orders approach the consistent mass matrix, whose stable Courant number is lower
    // than the lumped one (about 0.5–0.56 in a 1D analysis, notes §10.2); FMPM's benchmarks use
    // C = 0.2.
    m.timing.cfl_factor = 0.2;
    m.custom_tasks = every_step(update);
    let mut sim = Simulation::<D2>::new(&m).unwrap();
    let energy = |sim: &Simulation<D2>| {
        let p = &sim.particles;
        (0..p.len())
            .map(|k| {
                0.5 * p.mass[k] * (p.velocity[k][0].powi(2) + p.velocity[k][1].powi(2))
                    + p.mass[k] * p.work_energy[k]
            })
            .sum::<f64>()
    };
    let e0 = energy(&sim);
    sim.run(&mut fmpm::NoArchives).unwrap();
    (e0, energy(&sim))
}

#[test]
fn fmpm_dissipation_falls_with_order_and_approaches_flip() {
    let periods = 10.0;
    let (e0, flip) = bar_energy_after(ParticleUpdate::Flip, periods);
    let orders = [1, 2, 4, 8];
    let fmpm: Vec<f64> = orders
        .iter()
        .map(|&k| bar_energy_after(ParticleUpdate::Fmpm { order: k }, periods).1)
        .collect();
    let ratios: Vec<f64> = fmpm.iter().map(|e| e / e0).collect();
    println!(
        "energy after {periods} periods / initial: FLIP {:.4}, FMPM(1,2,4,8) {ratios:.4?}",
        flip / e0
    );
    assert!(
        (flip / e0 - 1.0).abs() < 0.05,
        "FLIP must conserve energy: {}",
        flip / e0
    );
    assert!(
        ratios[0] < ratios[1] && ratios[1] < ratios[2],
        "PIC < FMPM(2) < FMPM(4): {ratios:?}"
    );
    assert!(ratios[0] < 0.8, "PIC must dissipate visibly: {}", ratios[0]);
    assert!(
        (fmpm[3] - flip).abs() < 0.05 * flip,
        "FMPM(8) {} vs FLIP {}",
        fmpm[3],
        flip
    );
}

#[test]
fn periodic_xpic_every_three_steps_runs_on_multiples_of_three() {
    let mut m = Model::new(
        Analysis::PlaneStrain,
        GridSpec::regular(
            vec![
                AxisSpec::with_cell_size(0.0, 8.0, 1.0),
                AxisSpec::with_cell_size(0.0, 8.0, 1.0),
            ],
            1.0,
        ),
    );
    m.materials.push(elastic("a", 0.3));
    m.method.shape = ShapeFunction::UGimp;
    m.regions
        .push(rect_body(0, [2.0, 2.0], [6.0, 6.0], [10.0, 0.0, 0.0], None));
    m.custom_tasks = vec![CustomTask::PeriodicXpic(PeriodicXpic {
        update: ParticleUpdate::Fmpm { order: 2 },
        schedule: XpicSchedule::Steps(3),
        verbose: true,
    })];
    let mut sim = Simulation::<D2>::new(&m).unwrap();
    let mut used = Vec::new();
    for step in 1..=10u64 {
        if sim.update != ParticleUpdate::Flip {
            used.push(step);
        }
        fmpm::step::step(&mut sim).unwrap();
        sim.clock.time += sim.clock.dt;
    }
    assert_eq!(used, vec![3, 6, 9]);
    assert_eq!(
        sim.notices,
        vec![
            "# Use FMPM(2) in step 3",
            "# Use FMPM(2) in step 6",
            "# Use FMPM(2) in step 9"
        ]
    );
}
