//! Every NairnMPM reference input (`shared/nairn-reference/*/input.xml`) reads, with values
//! spot-checked against the XML and the case notes; the cases that need features fmpm lacks
//! fail with a "not supported yet" error that names them.
//!
//! The folder is `$FMPM_NAIRN_REFERENCE`, else `<repo>/../shared/nairn-reference`; when it is
//! absent each test says so and passes without checking anything.

use fmpm::model::{
    Analysis, AxisCells, BcDirection, BcStyle, BodyShape, Geometry, GlobalQuantity, MaterialRegion,
    MaterialSpec, NodeSelector, OutputUnits, QuantityFilter, ShapeFunction, StrainUpdate,
};
use fmpm::{AnySimulation, Model};
use std::path::{Path, PathBuf};

fn reference_dir() -> Option<PathBuf> {
    let dir = match std::env::var("FMPM_NAIRN_REFERENCE") {
        Ok(d) => PathBuf::from(d),
        Err(_) => Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/nairn-reference"),
    };
    if dir.is_dir() {
        Some(dir)
    } else {
        eprintln!(
            "SKIPPED: the NairnMPM reference cases are not here ({} does not exist; set \
             FMPM_NAIRN_REFERENCE to their folder)",
            dir.display()
        );
        None
    }
}

fn case_path(case: &str) -> Option<PathBuf> {
    Some(reference_dir()?.join(case).join("input.xml"))
}

fn read(case: &str) -> Option<Model> {
    let path = case_path(case)?;
    match fmpm_nairn::read_file(&path) {
        Ok(input) => {
            assert!(
                input.warnings.is_empty(),
                "{case}: unexpected warnings {:?}",
                input.warnings
            );
            Some(input.model)
        }
        Err(e) => panic!("{case}: {e}"),
    }
}

fn read_err(case: &str) -> Option<String> {
    let path = case_path(case)?;
    match fmpm_nairn::read_file(&path) {
        Ok(_) => panic!("{case}: expected an error"),
        Err(e) => Some(e.to_string()),
    }
}

/// The particle count and the time step (ms) the case notes give for NairnMPM's run.
fn case_notes(case: &str) -> (usize, f64) {
    let path = reference_dir().unwrap().join(case).join("CASE.md");
    let text = std::fs::read_to_string(path).unwrap();
    let after = |key: &str| {
        let i = text.find(key).unwrap() + key.len();
        text[i..]
            .split_whitespace()
            .next()
            .unwrap()
            .trim_end_matches(';')
            .to_string()
    };
    let count = after("**Size:** ").parse().unwrap();
    let dt = after("dt = ").parse().unwrap();
    (count, dt)
}

/// Builds the engine's simulation from the model: the reader's units and geometry must give
/// NairnMPM's particle count and time step.
fn check_against_engine(case: &str, model: &Model) {
    let (count, dt_ms) = case_notes(case);
    let sim = AnySimulation::new(model).unwrap_or_else(|e| panic!("{case}: {e}"));
    let (n, dt) = match &sim {
        AnySimulation::D2(s) => (s.particles.len(), s.clock.dt),
        AnySimulation::D3(s) => (s.particles.len(), s.clock.dt),
    };
    assert_eq!(n, count, "{case}: particle count");
    assert!(
        (dt * 1e3 - dt_ms).abs() <= 1e-7 * dt_ms,
        "{case}: dt {} ms, NairnMPM {dt_ms} ms",
        dt * 1e3
    );
}

fn body(model: &Model, k: usize) -> &fmpm::model::Body {
    match &model.regions[k] {
        MaterialRegion::Body(b) => b,
        other => panic!("region {k} is {other:?}"),
    }
}

const TWO_DISKS: [&str; 6] = [
    "two-disks",
    "two-disks-classic",
    "two-disks-b2gimp",
    "two-disks-usf",
    "two-disks-usl-minus",
    "two-disks-damping",
];

#[test]
fn two_disks_reads_materials_bodies_grid_timing_and_global_archive() {
    let Some(m) = read("two-disks") else { return };
    assert_eq!(m.analysis, Analysis::PlaneStrain);
    assert_eq!(
        m.description,
        "2D simulation of two identical disks colliding in a head-on impact"
    );
    assert_eq!(m.output_units, OutputUnits::Legacy);
    assert_eq!(m.materials.len(), 2);
    for (k, mat) in m.materials.iter().enumerate() {
        let MaterialSpec::LinearElastic(e) = mat else {
            panic!("{mat:?}")
        };
        assert_eq!(e.name, format!("Disk {}", k + 1));
        assert!((e.rho - 1.5e-3).abs() < 1e-18, "rho {}", e.rho);
        assert_eq!(e.e, 1e6);
        assert_eq!(e.nu, 0.33);
        assert!((e.alpha - 60e-6).abs() < 1e-18);
    }
    assert_eq!(m.regions.len(), 2);
    for (k, vx) in [(0, 2500.0), (1, -2500.0)] {
        let b = body(&m, k);
        assert_eq!(b.material, k);
        assert_eq!(b.velocity, [vx, 0.0, 0.0]);
        assert_eq!(b.thickness, Some(1.0));
        let x0 = if k == 0 { -45.0 } else { 15.0 };
        assert_eq!(
            b.shapes,
            vec![BodyShape::Region(fmpm::model::Region::new(
                Geometry::Oval {
                    min: [x0, -15.0],
                    max: [x0 + 30.0, 15.0]
                }
            ))]
        );
    }
    let [x, y] = [&m.grid.axes[0], &m.grid.axes[1]];
    assert_eq!((x.min, x.max, x.cells), (-52.0, 52.0, AxisCells::Size(2.0)));
    assert_eq!((y.min, y.max, y.cells), (-24.0, 24.0, AxisCells::Size(2.0)));
    assert_eq!((x.symmetry_min, x.symmetry_max), (Some(-52.0), Some(52.0)));
    assert_eq!((y.symmetry_min, y.symmetry_max), (Some(-24.0), Some(24.0)));
    assert_eq!(m.grid.thickness, 1.0);
    assert!((m.timing.max_time - 0.02).abs() < 1e-15);
    assert_eq!(m.timing.time_step, None);
    assert_eq!(m.timing.cfl_factor, 0.5);
    assert_eq!(m.archive_time, Some(0.5e-3));
    assert_eq!(m.global_archive.interval, Some(0.5e-3));
    assert_eq!(m.archive_root, "out/run.");
    assert_eq!(m.method.shape, ShapeFunction::UGimp);
    assert_eq!(m.method.strain_update, StrainUpdate::UsavgPlus);
    assert_eq!(m.points_per_cell, 4);
    let q = &m.global_archive.quantities;
    assert_eq!(q.len(), 3);
    assert_eq!(q[0].quantity, GlobalQuantity::Velocity(0));
    assert_eq!(q[0].filter, QuantityFilter::Material(0));
    assert_eq!(q[1].quantity, GlobalQuantity::KineticEnergy);
    assert_eq!(q[1].filter, QuantityFilter::All);
    assert_eq!(q[2].quantity, GlobalQuantity::StrainEnergy);
    assert!(m.velocity_bcs.is_empty());
}

#[test]
fn two_disks_variants_differ_only_where_their_notes_say() {
    let Some(base) = read("two-disks") else {
        return;
    };
    let expect = [
        (
            "two-disks-classic",
            ShapeFunction::Classic,
            StrainUpdate::UsavgPlus,
        ),
        (
            "two-disks-b2gimp",
            ShapeFunction::B2Gimp,
            StrainUpdate::UsavgPlus,
        ),
        ("two-disks-usf", ShapeFunction::UGimp, StrainUpdate::Usf),
        (
            "two-disks-usl-minus",
            ShapeFunction::UGimp,
            StrainUpdate::UslMinus,
        ),
        (
            "two-disks-damping",
            ShapeFunction::UGimp,
            StrainUpdate::UsavgPlus,
        ),
    ];
    for (case, shape, update) in expect {
        let m = read(case).unwrap();
        assert_eq!(m.method.shape, shape, "{case}");
        assert_eq!(m.method.strain_update, update, "{case}");
        assert_eq!(m.materials, base.materials, "{case}");
        assert_eq!(m.regions, base.regions, "{case}");
        assert_eq!(m.grid, base.grid, "{case}");
    }
    let d = read("two-disks-damping").unwrap();
    assert_eq!(
        (d.method.damping.grid, d.method.damping.particle),
        (2000.0, 500.0)
    );
    assert!((d.timing.max_time - 2e-3).abs() < 1e-15);
    assert!((d.global_archive.interval.unwrap() - 0.05e-3).abs() < 1e-18);
    let names: Vec<_> = d
        .global_archive
        .quantities
        .iter()
        .map(|q| q.quantity)
        .collect();
    assert_eq!(
        &names[3..],
        &[GlobalQuantity::GridAlpha, GlobalQuantity::ParticleAlpha]
    );
}

#[test]
fn bar_plane_stress_reads_velocity_function_bcline_and_particle_filter() {
    let Some(m) = read("bar-plane-stress") else {
        return;
    };
    assert_eq!(m.analysis, Analysis::PlaneStress);
    let b = body(&m, 0);
    let f = b.velocity_functions[0].as_ref().expect("vel0X");
    assert_eq!(f.text(), "200*sin(pi*x/200)");
    let at = |x: f64| {
        f.eval(&fmpm::function::FunctionArgs {
            x,
            ..Default::default()
        })
    };
    assert!((at(100.0) - 200.0).abs() < 1e-12);
    assert!(b.velocity_functions[1].is_none());
    assert_eq!(
        b.shapes,
        vec![BodyShape::Region(fmpm::model::Region::new(
            Geometry::Rect {
                min: [0.0, 0.0],
                max: [100.0, 10.0]
            }
        ))]
    );
    assert_eq!(m.velocity_bcs.len(), 2);
    for (bc, dir) in m.velocity_bcs.iter().zip([BcDirection::X, BcDirection::Y]) {
        assert_eq!(bc.direction, dir);
        assert_eq!(
            bc.style,
            BcStyle::Constant {
                value: 0.0,
                start: 0.0
            }
        );
        assert_eq!(bc.id, 0);
        let NodeSelector::Region(r) = &bc.nodes;
        // Default tolerance: 0.1 × the 2 mm cells.
        assert_eq!(
            r.geometry,
            Geometry::Line {
                p1: [0.0, -4.0],
                p2: [0.0, 14.0],
                tolerance: 0.2
            }
        );
    }
    let q = &m.global_archive.quantities;
    let kinds: Vec<_> = q.iter().map(|q| q.quantity).collect();
    assert_eq!(
        kinds,
        vec![
            GlobalQuantity::Velocity(0),
            GlobalQuantity::KineticEnergy,
            GlobalQuantity::StrainEnergy,
            GlobalQuantity::Stress(0),
            GlobalQuantity::Displacement(0),
            GlobalQuantity::Reaction(0),
        ]
    );
    assert_eq!(
        q[4].filter,
        QuantityFilter::NearestParticle([99.5, 4.5, 0.0])
    );
    assert_eq!(q[5].filter, QuantityFilter::All);
}

#[test]
fn spheres_3d_reads_a_3d_grid_and_spheres() {
    let Some(m) = read("spheres-3d") else { return };
    assert_eq!(m.analysis, Analysis::ThreeD);
    assert_eq!(m.grid.axes.len(), 3);
    assert_eq!((m.grid.axes[2].min, m.grid.axes[2].max), (-10.0, 10.0));
    assert_eq!(m.points_per_cell, 8);
    for (k, (x0, vx)) in [(-17.0, 2500.0), (1.0, -2500.0)].into_iter().enumerate() {
        let b = body(&m, k);
        assert_eq!(b.velocity, [vx, 0.0, 0.0]);
        assert_eq!(b.thickness, None);
        assert_eq!(
            b.shapes,
            vec![BodyShape::Region(fmpm::model::Region::new(
                Geometry::Sphere {
                    min: [x0, -8.0, -8.0],
                    max: [x0 + 16.0, 8.0, 8.0]
                }
            ))]
        );
    }
    let q = &m.global_archive.quantities;
    assert_eq!(q[1].quantity, GlobalQuantity::Velocity(2));
    assert_eq!(q[1].filter, QuantityFilter::Material(0));
    assert!((m.global_archive.interval.unwrap() - 0.15e-3).abs() < 1e-18);
}

#[test]
fn supported_cases_give_nairnmpm_particle_counts_and_time_steps() {
    if reference_dir().is_none() {
        return;
    }
    for case in TWO_DISKS.iter().copied().chain([
        "two-disks-fmpm2",
        "two-disks-xpic2",
        "bar-plane-stress",
        "spheres-3d",
    ]) {
        let m = read(case).unwrap();
        check_against_engine(case, &m);
    }
}

#[test]
fn transport_cases_are_rejected_as_not_supported_yet() {
    let Some(e) = read_err("conduction") else {
        return;
    };
    assert!(e.contains("conduction/input.xml:"), "{e}");
    assert!(
        e.contains("<Thermal>: not supported yet: heat conduction"),
        "{e}"
    );
    let e = read_err("diffusion").unwrap();
    assert!(
        e.contains("<Diffusion>: not supported yet: diffusion"),
        "{e}"
    );
}
