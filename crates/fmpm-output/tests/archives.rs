//! The archive writers on short runs of models built in code (no reader): a block of elastic
//! material moving at constant velocity, in 2D and 3D.

use std::path::{Path, PathBuf};

use fmpm::model::{
    Analysis, AxisSpec, Body, BodyShape, Geometry, GlobalQuantity, GlobalQuantitySpec, GridSpec,
    LinearElastic, MaterialRegion, MaterialSpec, OutputUnits, QuantityFilter, Region,
    ShapeFunction,
};
use fmpm::{AnySimulation, Dim, Model, Simulation};
use fmpm_output::{vtk, ArchivePaths, RunArchives, VtuEncoding};

const SPEED: f64 = 100.0; // mm/s

fn block_model(analysis: Analysis, units: OutputUnits) -> Model {
    let three_d = analysis.is_3d();
    let mut axes = vec![
        AxisSpec::with_cell_size(-10.0, 20.0, 1.0),
        AxisSpec::with_cell_size(-5.0, 5.0, 1.0),
    ];
    if three_d {
        axes.push(AxisSpec::with_cell_size(-2.0, 2.0, 1.0));
    }
    let mut model = Model::new(analysis, GridSpec::regular(axes, 1.0));
    model.description = "block at constant velocity".into();
    model
        .materials
        .push(MaterialSpec::LinearElastic(LinearElastic {
            name: "block".into(),
            rho: 1.5e-3,
            e: 1e6,
            nu: 0.3,
            alpha: 0.0,
        }));
    let geometry = if three_d {
        Geometry::Box {
            min: [0.0, -2.0, -1.0],
            max: [4.0, 2.0, 1.0],
        }
    } else {
        Geometry::Rect {
            min: [0.0, -2.0],
            max: [10.0, 2.0],
        }
    };
    model.regions.push(MaterialRegion::Body(Body {
        material: 0,
        angle: 0.0,
        thickness: None,
        velocity: [SPEED, 0.0, 0.0],
        velocity_functions: [None, None, None],
        temperature: 0.0,
        points_per_cell: None,
        shapes: vec![BodyShape::Region(Region::new(geometry))],
    }));
    model.method.shape = ShapeFunction::UGimp;
    model.timing.max_time = 1e-3;
    model.archive_time = Some(0.25e-3);
    model.global_archive.interval = Some(0.1e-3);
    model.global_archive.quantities = vec![
        GlobalQuantitySpec {
            quantity: GlobalQuantity::Velocity(0),
            filter: QuantityFilter::Material(0),
        },
        GlobalQuantitySpec {
            quantity: GlobalQuantity::KineticEnergy,
            filter: QuantityFilter::All,
        },
        GlobalQuantitySpec {
            quantity: GlobalQuantity::StrainEnergy,
            filter: QuantityFilter::All,
        },
    ];
    model.output_units = units;
    model
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("fmpm-output-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn run<D: Dim>(sim: &mut Simulation<D>, dir: &Path, encoding: VtuEncoding) -> RunArchives {
    let paths = ArchivePaths::new(dir, &sim.archive.root);
    let mut sink = RunArchives::with_encoding(&paths, &sim.archive, encoding).unwrap();
    sim.run(&mut sink).unwrap();
    sink
}

fn decode_base64(s: &str) -> Vec<u8> {
    let val = |c: u8| match c {
        b'A'..=b'Z' => c - b'A',
        b'a'..=b'z' => c - b'a' + 26,
        b'0'..=b'9' => c - b'0' + 52,
        b'+' => 62,
        b'/' => 63,
        _ => panic!("not base64: {c}"),
    };
    let bytes: Vec<u8> = s.bytes().filter(|c| !c.is_ascii_whitespace()).collect();
    let mut out = Vec::new();
    for chunk in bytes.chunks(4) {
        let n = chunk
            .iter()
            .enumerate()
            .filter(|(_, &c)| c != b'=')
            .fold(0u32, |acc, (k, &c)| {
                acc | (u32::from(val(c)) << (18 - 6 * k))
            });
        let keep = chunk.iter().filter(|&&c| c != b'=').count() - 1;
        out.extend_from_slice(&n.to_be_bytes()[1..1 + keep]);
    }
    out
}

/// The text between `<DataArray ... Name="name" ...>` and `</DataArray>`.
fn array_text<'a>(vtu: &'a str, name: &str) -> &'a str {
    let start = vtu
        .find(&format!("Name=\"{name}\""))
        .unwrap_or_else(|| panic!("no array {name}"));
    let body = &vtu[start..];
    let open = body.find('>').unwrap() + 1;
    let close = body.find("</DataArray>").unwrap();
    &body[open..close]
}

fn binary_f64(vtu: &str, name: &str) -> Vec<f64> {
    let bytes = decode_base64(array_text(vtu, name));
    let len = u64::from_le_bytes(bytes[..8].try_into().unwrap()) as usize;
    assert_eq!(len, bytes.len() - 8, "{name}: byte-count header");
    bytes[8..]
        .chunks(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
        .collect()
}

#[test]
fn global_archive_has_the_nairnmpm_header_and_scaled_rows() {
    let model = block_model(Analysis::PlaneStrain, OutputUnits::Legacy);
    let mut sim = Simulation::<fmpm::D2>::new(&model).unwrap();
    let dir = scratch("global");
    let sink = run(&mut sim, &dir, VtuEncoding::Base64);
    let text = std::fs::read_to_string(dir.join("out/run.global")).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "#setColor\tblack\tblue\tred");
    assert_eq!(
        lines[1],
        "#setName\t\"velx mat 1\"\t\"Kinetic Energy\"\t\"Strain Energy\""
    );
    assert_eq!(lines.len() - 2, sink.global_rows());
    // First row at t = dt (ms), velocity in mm/s, KE in J = ½ Σm v² × 1e-9.
    let first: Vec<&str> = lines[2].split('\t').collect();
    assert_eq!(first.len(), 4);
    let t: f64 = first[0].parse().unwrap();
    assert!((t - sim.clock.dt * 1e3).abs() < 1e-5 * t, "{t}");
    assert_eq!(first[1], "1.000000e+02");
    let mass: f64 = sim.particles.mass.iter().sum();
    let ke: f64 = first[2].parse().unwrap();
    assert!((ke - 0.5 * mass * SPEED * SPEED * 1e-9).abs() < 1e-6 * ke);
    // The last row is the last step's end time, past MaxTime = 1 ms.
    let last_t: f64 = lines
        .last()
        .unwrap()
        .split('\t')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(
        last_t > 1.0 && last_t < 1.0 + 2e3 * sim.clock.dt,
        "{last_t}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn consistent_units_leave_values_unscaled() {
    let model = block_model(
        Analysis::PlaneStrain,
        OutputUnits::Consistent("mm-g-s".into()),
    );
    let mut sim = Simulation::<fmpm::D2>::new(&model).unwrap();
    let dir = scratch("consistent");
    run(&mut sim, &dir, VtuEncoding::Base64);
    let text = std::fs::read_to_string(dir.join("out/run.global")).unwrap();
    let row: Vec<f64> = text
        .lines()
        .nth(2)
        .unwrap()
        .split('\t')
        .map(|v| v.parse().unwrap())
        .collect();
    assert!((row[0] - sim.clock.dt).abs() < 1e-5 * sim.clock.dt);
    let mass: f64 = sim.particles.mass.iter().sum();
    assert!((row[2] - 0.5 * mass * SPEED * SPEED).abs() < 1e-6 * row[2]);
    std::fs::remove_dir_all(&dir).unwrap();
}

fn check_vtk_series<D: Dim>(analysis: Analysis, encoding: VtuEncoding, name: &str) {
    let model = block_model(analysis, OutputUnits::Legacy);
    let mut sim = Simulation::<D>::new(&model).unwrap();
    let dir = scratch(name);
    let sink = run(&mut sim, &dir, encoding);
    let pvd = dir.join("out/run.pvd");
    let files = vtk::pvd_files(&pvd).unwrap();
    // Step 0, each 0.25 ms, and the last step.
    assert_eq!(files.len(), sink.particle_archives());
    assert!(files.len() >= 5, "{files:?}");
    assert_eq!(files[0], "run.0.vtu");
    assert_eq!(
        files.last().unwrap(),
        &format!("run.{}.vtu", sim.clock.step)
    );
    let n = sim.particles.len();
    for f in &files {
        let vtu = std::fs::read_to_string(dir.join("out").join(f)).unwrap();
        assert!(vtu.contains(&format!("NumberOfPoints=\"{n}\" NumberOfCells=\"{n}\"")));
        for array in [
            "velocity",
            "displacement",
            "stress",
            "strain",
            "material",
            "mass",
            "strain_energy",
            "Points",
            "connectivity",
            "offsets",
            "types",
        ] {
            assert!(vtu.contains(&format!("Name=\"{array}\"")), "{f}: {array}");
        }
    }
    // The last file holds the final positions and velocities (z = 0 in 2D).
    let last = std::fs::read_to_string(dir.join("out").join(files.last().unwrap())).unwrap();
    let (points, velocity): (Vec<f64>, Vec<f64>) = match encoding {
        VtuEncoding::Base64 => (binary_f64(&last, "Points"), binary_f64(&last, "velocity")),
        VtuEncoding::Ascii => {
            let parse = |name| {
                array_text(&last, name)
                    .split_whitespace()
                    .map(|v| v.parse().unwrap())
                    .collect()
            };
            (parse("Points"), parse("velocity"))
        }
    };
    assert_eq!(points.len(), 3 * n);
    for p in 0..n {
        let x = D::to3(&sim.particles.position[p]);
        assert_eq!(&points[3 * p..3 * p + 3], &x, "particle {p}");
        let v = D::to3(&sim.particles.velocity[p]);
        assert_eq!(&velocity[3 * p..3 * p + 3], &v, "particle {p}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn vtk_series_lists_every_archive_in_2d_binary() {
    check_vtk_series::<fmpm::D2>(Analysis::PlaneStrain, VtuEncoding::Base64, "vtk2b");
}

#[test]
fn vtk_series_lists_every_archive_in_2d_ascii() {
    check_vtk_series::<fmpm::D2>(Analysis::PlaneStress, VtuEncoding::Ascii, "vtk2a");
}

#[test]
fn vtk_series_lists_every_archive_in_3d() {
    check_vtk_series::<fmpm::D3>(Analysis::ThreeD, VtuEncoding::Base64, "vtk3b");
}

#[test]
fn run_log_restates_the_model_and_reports_timers() {
    let model = block_model(Analysis::PlaneStrain, OutputUnits::Legacy);
    let AnySimulation::D2(mut sim) = AnySimulation::new(&model).unwrap() else {
        panic!("plane strain is 2D");
    };
    let dir = scratch("log");
    let paths = ArchivePaths::new(&dir, &sim.archive.root);
    let ctx = fmpm_output::RunContext {
        input: dir.join("input.xml"),
        paths: paths.clone(),
        threads: 1,
    };
    let mut log = fmpm_output::RunLog::create(paths.log()).unwrap();
    log.write(&fmpm_output::setup_text(&model, &sim, &ctx))
        .unwrap();
    let mut sink = RunArchives::create(&paths, &sim.archive).unwrap();
    sim.run(&mut sink).unwrap();
    log.write(&fmpm_output::report_text(
        &sim,
        std::time::Duration::from_millis(10),
        &fmpm_output::RunOutcome::Finished,
    ))
    .unwrap();
    let text = std::fs::read_to_string(dir.join("out/run.log.txt")).unwrap();
    for want in [
        "block at constant velocity",
        "2D Plane Strain MPM Analysis",
        "uGIMP",
        "Material 1: block",
        &format!("Particles:        {}", sim.particles.len()),
        &format!("Expected steps:   {}", sim.clock.step),
        "\"velx mat 1\" [mm/s]",
        "Ended:            finished",
        "Update Particles",
        "particle-updates/s",
    ] {
        assert!(text.contains(want), "log lacks {want:?}:\n{text}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
