//! Total momentum through a two-body impact, for every shape family, strain update and
//! particle update.
//!
//! **Problem.** Two elastic disks of different sizes (radii 4 and 3 mm, E = 1 MPa, ν = 0.33,
//! ρ = 1.5 g/cm³, mm-g-s units; a small, asymmetric TwoDisks) approach each other with
//! velocities (2000, 300) and (−1000, −200) mm/s, collide through the shared grid, and separate
//! again. No BCs, no symmetry planes, no gravity, no damping. The 3D version uses two spheres
//! (radii 3 and 2 mm).
//!
//! **Analytic solution.** With no external force, Newton's third law gives a constant total
//! momentum P = Σ_p m_p v_p. The discrete scheme keeps it exactly (up to round-off): the FLIP
//! velocity change summed over particles is Σ_p m_p Σ_i S_ip a_i Δt = Σ_i m_i a_i Δt = Δt Σ_i f_i,
//! and Σ_i f_i = −Σ_p m_p σ̃_p · Σ_i G_ip = 0 because the gradients of a partition of unity sum to
//! zero; FMPM(k)/XPIC(k) increments carry no momentum (Σ_i m_i (A v)_i = Σ_i m_i v_i −
//! Σ_ij M_ij v_j = 0 for A = I − M_L⁻¹M, the rows of the consistent mass M summing to m_i).
//! Strain updates (when, with which velocities) change the stresses, not this identity.
//!
//! **Compared.** Every step: |P(t) − P(0)| (each component, max over the run) divided by
//! Σ_p m_p |v_p(0)|. Tolerance 1e-12: the sums of ~300–1200 terms of similar size lose about
//! 1e-16 each per step; measured ≤ 3.5e-15 after 160 (2D) or 120 (3D) steps, by which time the
//! bodies have separated; a single particle's missing force would be many decades larger. So
//! that the test can fail, each run also asserts that an impact happened: disk 1's x-momentum
//! must have fallen below 0.75 of its initial value (measured 0.10–0.56; a 1D elastic impact
//! would reverse it to −0.08 in 2D, and bodies that stuck together would keep 0.46).
//!
//! The CPDI families (deformed domains; 2D: lCPDI, qCPDI, B2CPDI; 3D: lCPDI, B2CPDI) keep the
//! same identities, since their S sum to one and their G to zero for any domain.
//!
//! Classic (Dirac) shape functions with USL− or USAVG− are rejected by NairnMPM; the engine must
//! reject them in [`Simulation::new`] with a [`ModelError::Unsupported`] naming Classic.

mod common;

use common::*;
use fmpm::model::{
    Analysis, CustomTask, Geometry, Model, ParticleUpdate, PeriodicXpic, ShapeFunction,
    StrainUpdate, XpicSchedule,
};
use fmpm::{Dim, ModelError, Simulation, D2, D3};

const E: f64 = 1.0e6;
const NU: f64 = 0.33;
const RHO: f64 = 1.5e-3;
const V1: [f64; 3] = [2000.0, 300.0, 100.0];
const V2: [f64; 3] = [-1000.0, -200.0, 0.0];

const SHAPES: [ShapeFunction; 7] = [
    ShapeFunction::Classic,
    ShapeFunction::UGimp,
    ShapeFunction::B2Spline,
    ShapeFunction::B2Gimp,
    ShapeFunction::LCpdi,
    ShapeFunction::QCpdi,
    ShapeFunction::B2Cpdi,
];
const STRAIN_UPDATES: [StrainUpdate; 5] = [
    StrainUpdate::Usf,
    StrainUpdate::UsavgPlus,
    StrainUpdate::UslPlus,
    StrainUpdate::UslMinus,
    StrainUpdate::UsavgMinus,
];

/// Disk (2D) or sphere (3D) with centre `c` and radius `r`.
fn ball<D: Dim>(c: [f64; 3], r: f64) -> Geometry {
    if D::N == 3 {
        Geometry::Sphere {
            min: c.map(|x| x - r),
            max: c.map(|x| x + r),
        }
    } else {
        Geometry::Oval {
            min: [c[0] - r, c[1] - r],
            max: [c[0] + r, c[1] + r],
        }
    }
}

fn two_bodies<D: Dim>(shape: ShapeFunction, strain_update: StrainUpdate) -> Model {
    let (analysis, limits, (r1, r2)) = if D::N == 3 {
        (
            Analysis::ThreeD,
            vec![(-20.0, 20.0), (-6.0, 6.0), (-5.0, 5.0)],
            (3.0, 2.0),
        )
    } else {
        (
            Analysis::PlaneStrain,
            vec![(-20.0, 20.0), (-8.0, 8.0)],
            (4.0, 3.0),
        )
    };
    let mut model = Model::new(analysis, grid(&limits, 1.0));
    model.materials.push(linear_elastic("Disk 1", RHO, E, NU));
    model.materials.push(linear_elastic("Disk 2", RHO, E, NU));
    model.method.shape = shape;
    model.method.strain_update = strain_update;
    // A 2 mm gap between the surfaces.
    let c1 = [-(r1 + 1.0), 0.5, 0.0];
    let c2 = [r2 + 1.0, -0.5, 0.0];
    model.regions.push(body(0, ball::<D>(c1, r1), V1));
    model.regions.push(body(1, ball::<D>(c2, r2), V2));
    model
}

/// Runs `steps` steps; returns (max relative momentum error, disk 1's final/initial x-momentum).
fn momentum_history<D: Dim>(model: &Model, steps: usize) -> (f64, f64) {
    let mut sim = Simulation::<D>::new(model).expect("model is valid");
    let p0 = momentum(&sim);
    let pts = &sim.particles;
    let scale: f64 = (0..pts.len())
        .map(|p| {
            pts.mass[p]
                * (0..D::N)
                    .map(|k| pts.velocity[p][k].powi(2))
                    .sum::<f64>()
                    .sqrt()
        })
        .sum();
    let disk1_px = |sim: &Simulation<D>| -> f64 {
        let pts = &sim.particles;
        (0..pts.len())
            .filter(|&p| pts.material[p] == 0)
            .map(|p| pts.mass[p] * pts.velocity[p][0])
            .sum()
    };
    let px1_0 = disk1_px(&sim);
    let mut err = 0.0f64;
    for _ in 0..steps {
        advance(&mut sim);
        let p = momentum(&sim);
        for k in 0..D::N {
            err = err.max((p[k] - p0[k]).abs() / scale);
        }
    }
    (err, disk1_px(&sim) / px1_0)
}

fn check(label: &str, err: f64, px1: f64) {
    eprintln!("{label}: max |ΔP|/Σm|v| = {err:.2e}, disk 1 p_x final/initial = {px1:.3}");
    assert!(
        err <= 1e-12,
        "{label}: momentum changed by {err:e} of Σ m|v|"
    );
    assert!(
        px1 < 0.75,
        "{label}: no impact (disk 1 kept {px1:.3} of its x-momentum)"
    );
}

#[test]
fn momentum_is_conserved_for_every_shape_family_and_strain_update_in_2d() {
    for shape in SHAPES {
        for su in STRAIN_UPDATES {
            if shape == ShapeFunction::Classic
                && matches!(su, StrainUpdate::UslMinus | StrainUpdate::UsavgMinus)
            {
                continue;
            }
            let (err, px1) = momentum_history::<D2>(&two_bodies::<D2>(shape, su), 160);
            check(&format!("2D {shape:?} {su:?}"), err, px1);
        }
    }
}

#[test]
fn momentum_is_conserved_with_fmpm_and_xpic_particle_updates() {
    for shape in SHAPES {
        for update in [
            ParticleUpdate::Fmpm { order: 1 },
            ParticleUpdate::Fmpm { order: 2 },
            ParticleUpdate::Xpic { order: 2 },
        ] {
            let mut model = two_bodies::<D2>(shape, StrainUpdate::UsavgPlus);
            model
                .custom_tasks
                .push(CustomTask::PeriodicXpic(PeriodicXpic {
                    update,
                    schedule: XpicSchedule::Steps(1),
                    verbose: false,
                }));
            let (err, px1) = momentum_history::<D2>(&model, 160);
            check(&format!("2D {shape:?} {}", update.describe()), err, px1);
        }
    }
}

#[test]
fn momentum_is_conserved_in_3d() {
    for (shape, su) in [
        (ShapeFunction::Classic, StrainUpdate::Usf),
        (ShapeFunction::UGimp, StrainUpdate::UsavgPlus),
        (ShapeFunction::B2Spline, StrainUpdate::UslPlus),
        (ShapeFunction::B2Gimp, StrainUpdate::UslMinus),
        (ShapeFunction::UGimp, StrainUpdate::UsavgMinus),
        (ShapeFunction::LCpdi, StrainUpdate::UsavgPlus),
        (ShapeFunction::B2Cpdi, StrainUpdate::UslMinus),
    ] {
        let (err, px1) = momentum_history::<D3>(&two_bodies::<D3>(shape, su), 120);
        check(&format!("3D {shape:?} {su:?}"), err, px1);
    }
}

#[test]
fn classic_shape_functions_with_minus_strain_updates_are_rejected() {
    for su in [StrainUpdate::UslMinus, StrainUpdate::UsavgMinus] {
        for analysis_3d in [false, true] {
            let result = if analysis_3d {
                Simulation::<D3>::new(&two_bodies::<D3>(ShapeFunction::Classic, su)).map(|_| ())
            } else {
                Simulation::<D2>::new(&two_bodies::<D2>(ShapeFunction::Classic, su)).map(|_| ())
            };
            match result {
                Err(ModelError::Unsupported(msg)) => {
                    assert!(
                        msg.contains("Classic"),
                        "{su:?}: message does not name Classic: {msg}"
                    )
                }
                other => panic!(
                    "Classic with {su:?} (3D: {analysis_3d}): expected Unsupported, got {other:?}"
                ),
            }
        }
    }
    // The "+" methods and USF are allowed with Classic.
    for su in [
        StrainUpdate::Usf,
        StrainUpdate::UsavgPlus,
        StrainUpdate::UslPlus,
    ] {
        assert!(Simulation::<D2>::new(&two_bodies::<D2>(ShapeFunction::Classic, su)).is_ok());
    }
}
