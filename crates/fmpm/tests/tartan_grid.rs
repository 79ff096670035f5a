//! Tartan grids: a run on a tartan grid reproduces the fine regular grid inside its area of
//! interest at a fraction of the nodes and particles, and the tartan rules around it hold
//! (particle sizes, time step, symmetry planes, allowed shape functions, particles too large).
//! Spec: `nairnmpm-behaviour-cpdi-axisym-tartan.md` §2.
//!
//! **Impact problem.** Plane strain: an elastic half-disk (radius R = 6 mm, material "disk",
//! v = (0, −V), V = 1000 mm/s) resting on the top of an elastic block (x 0..72, y −72..0 mm,
//! material "block"), both E = 1 MPa, ν = 0.33, ρ = 1.5 g/cm³ (mm-g-s units), with a symmetry
//! plane at x = 0 through the disk's centre. They share one velocity field, so the block stops
//! the disk and the energy it gives up leaves as stress waves into the block. uGIMP, USAVG+, 4
//! points per cell, one fixed time step Δt = 0.4·(1 mm)/c below both grids' CFL limits.
//!
//! **Compared runs.** (a) A regular grid of 1 mm cells over the object 0..72 × −72..12.
//! (b) A tartan grid over the same object with one area of interest x 0..24, y −24..12 of 1 mm
//! cells (it meets the top and the symmetry plane), golden-ratio geometric growth outside (cells
//! grow to about 18 mm) and the default border.
//!
//! **Quantities**, to t = 1.6 ms (126 steps), by which the impact has drained the disk's kinetic
//! energy from K_0 = ½ m V² to 0.22 K_0: (1) the disk's kinetic energy K_d(t) every step,
//! max_t |ΔK_d|/K_0; (2) the velocities of the 576 block particles in the region of interest
//! x < 12, y > −12 (half the area of interest, so the area keeps a 12 mm margin around it),
//! each matched to its twin in the regular run by initial position:
//! max_t ‖Δv(t)‖₂ / max_t ‖v(t)‖₂ over those particles.
//!
//! **Why these tolerances.** Inside the area of interest both grids have the same nodes and
//! particles, so the runs agree to round-off (‖Δv‖ ≈ 2e-12 of ‖v‖) until the first waves reach
//! the area's edge (24 mm at c ≈ 31 mm/ms, step ≈ 48). The coarser cells outside then reflect and
//! disperse part of each outgoing wave, and that comes back. Measured: max |ΔK_d|/K_0 = 4.4e-4,
//! velocities 8.4e-3; the tolerances 1.5e-3 and 2.5e-2 are three times those. The error is a
//! grid effect and behaves like one: growth ratio 1.2 instead of the golden ratio gives 1.3e-4
//! and 2.3e-3; an area of interest no larger than the compared region (12 mm, no margin) gives
//! 6.6e-3 and 0.175. This comparison hardly sees the tartan-GIMP neighbour widths (the regular
//! kernel with each cell's own size gives 9.2e-3), because particles near unequal cells are far
//! from the compared region; the unit tests in `shape::tests` and `grid::tartan::tests` check
//! those rules. The tartan run must use under 30% of the nodes and 25% of the particles
//! (measured 26.5% and 19.4%); wall times are printed, not asserted (measured 27% of the
//! regular run's).
//!
//! A tartan grid whose area of interest covers the whole object has the regular grid's cells and
//! must reproduce its run to round-off, in 2D and 3D (measured ≤ 1e-15 relative; tolerance 1e-11).

mod common;

use common::*;
use fmpm::model::{
    AoiRange, AreaOfInterest, AxisSpec, CellGrowth, Geometry, GridSpec, Hole, MaterialRegion,
    Model, Region, ShapeFunction,
};
use fmpm::{Dim, ModelError, Simulation, D2, D3};
use std::time::Instant;

const E: f64 = 1.0e6;
const NU: f64 = 0.33;
const RHO: f64 = 1.5e-3;
const V: f64 = 1000.0;
const RADIUS: f64 = 6.0;
const END_TIME: f64 = 1.6e-3;

/// Dilatational wave speed √((K + 4G/3)/ρ) in plane strain.
fn wave_speed() -> f64 {
    let g = E / (2.0 * (1.0 + NU));
    let k = E / (3.0 * (1.0 - 2.0 * NU));
    ((k + 4.0 * g / 3.0) / RHO).sqrt()
}

fn impact_grid(tartan: bool) -> GridSpec {
    let (x, y) = ((0.0, 72.0), (-72.0, 12.0));
    if !tartan {
        let mut g = grid(&[x, y], 1.0);
        g.axes[0].symmetry_min = Some(0.0);
        return g;
    }
    let mut axes = vec![AxisSpec::tartan(x.0, x.1), AxisSpec::tartan(y.0, y.1)];
    axes[0].symmetry_min = Some(0.0);
    GridSpec {
        areas: vec![AreaOfInterest {
            axes: vec![
                AoiRange {
                    start: 0.0,
                    end: 24.0,
                    cells: 24,
                },
                AoiRange {
                    start: -24.0,
                    end: 12.0,
                    cells: 36,
                },
            ],
        }],
        ..GridSpec::regular(axes, 1.0)
    }
}

fn impact_model(tartan: bool) -> Model {
    let mut m = Model::new(fmpm::model::Analysis::PlaneStrain, impact_grid(tartan));
    m.materials.push(linear_elastic("disk", RHO, E, NU));
    m.materials.push(linear_elastic("block", RHO, E, NU));
    m.method.shape = ShapeFunction::UGimp;
    m.timing.time_step = Some(0.4 / wave_speed());
    m.timing.max_time = END_TIME;
    // Nothing beyond the symmetry plane: the tartan grid's border cell there takes particles.
    m.regions.push(MaterialRegion::Hole(Hole {
        shapes: vec![Region::new(Geometry::Rect {
            min: [-10.0, -60.0],
            max: [-1e-6, 20.0],
        })],
    }));
    m.regions.push(body(
        0,
        Geometry::Oval {
            min: [-RADIUS, 0.0],
            max: [RADIUS, 2.0 * RADIUS],
        },
        [0.0, -V, 0.0],
    ));
    m.regions.push(body(
        1,
        Geometry::Rect {
            min: [0.0, -72.0],
            max: [72.0, 0.0],
        },
        [0.0; 3],
    ));
    m
}

struct Run {
    nodes: usize,
    particles: usize,
    seconds: f64,
    sim: Simulation<D2>,
}

impl Run {
    fn new(tartan: bool) -> Self {
        let sim = Simulation::<D2>::new(&impact_model(tartan)).expect("impact model is valid");
        Run {
            nodes: sim.grid.node_count(),
            particles: sim.particles.len(),
            seconds: 0.0,
            sim,
        }
    }

    fn step(&mut self) {
        let start = Instant::now();
        advance(&mut self.sim);
        self.seconds += start.elapsed().as_secs_f64();
    }

    fn disk_ke(&self) -> f64 {
        let p = &self.sim.particles;
        (0..p.len())
            .filter(|&k| p.material[k] == 0)
            .map(|k| 0.5 * p.mass[k] * (p.velocity[k][0].powi(2) + p.velocity[k][1].powi(2)))
            .sum()
    }
}

/// The compared region: half the area of interest, which keeps a 12 mm margin around it.
fn in_area(x: &[f64; 2]) -> bool {
    x[0] < 12.0 && x[1] > -12.0
}

#[test]
fn tartan_impact_matches_the_fine_regular_grid_inside_the_area_of_interest() {
    let mut fine = Run::new(false);
    let mut tartan = Run::new(true);
    // Block particles inside the area of interest and their twins, by initial position.
    let key = |x: &[f64; 2]| ((x[0] * 8.0).round() as i64, (x[1] * 8.0).round() as i64);
    let f = &fine.sim.particles;
    let twins: std::collections::HashMap<_, _> = (0..f.len())
        .filter(|&k| f.material[k] == 1 && in_area(&f.initial_position[k]))
        .map(|k| (key(&f.initial_position[k]), k))
        .collect();
    let t = &tartan.sim.particles;
    let pairs: Vec<(usize, usize)> = (0..t.len())
        .filter(|&k| t.material[k] == 1 && in_area(&t.initial_position[k]))
        .map(|k| (twins[&key(&t.initial_position[k])], k))
        .collect();
    assert_eq!(pairs.len(), twins.len());
    for &(j, k) in &pairs {
        let (a, b) = (f.initial_position[j], t.initial_position[k]);
        assert!((a[0] - b[0]).abs() < 1e-9 && (a[1] - b[1]).abs() < 1e-9);
    }
    let k0 = fine.disk_ke();
    assert!((tartan.disk_ke() - k0).abs() < 1e-12 * k0);
    let (mut ke_err, mut dv_max, mut v_max) = (0.0f64, 0.0f64, 0.0f64);
    let mut steps = 0;
    while fine.sim.clock.time <= END_TIME {
        fine.step();
        tartan.step();
        steps += 1;
        ke_err = ke_err.max((fine.disk_ke() - tartan.disk_ke()).abs() / k0);
        let (f, t) = (&fine.sim.particles.velocity, &tartan.sim.particles.velocity);
        let (mut dv, mut v) = (0.0, 0.0);
        for &(j, k) in &pairs {
            for a in 0..2 {
                dv += (t[k][a] - f[j][a]).powi(2);
                v += f[j][a].powi(2);
            }
        }
        dv_max = dv_max.max(dv.sqrt());
        v_max = v_max.max(v.sqrt());
    }
    assert_eq!(tartan.sim.clock.step, fine.sim.clock.step);
    for (name, r) in [("regular 1 mm", &fine), ("tartan", &tartan)] {
        eprintln!(
            "{name}: {} nodes, {} particles, {steps} steps in {:.3} s",
            r.nodes, r.particles, r.seconds
        );
    }
    // The impact must have happened: the disk gave up most of its energy.
    let k_end = fine.disk_ke();
    assert!(k_end < 0.3 * k0, "disk kept {k_end} of {k0}");
    let v_err = dv_max / v_max;
    let node_ratio = tartan.nodes as f64 / fine.nodes as f64;
    let particle_ratio = tartan.particles as f64 / fine.particles as f64;
    eprintln!(
        "disk K {k0:.4e} → {k_end:.4e}, max |ΔK|/K0 = {ke_err:.2e}; {} block particles in the \
         area: max ‖Δv‖ / max ‖v‖ = {v_err:.2e}; nodes {node_ratio:.3}, particles \
         {particle_ratio:.3}, wall time {:.3} of the regular run",
        pairs.len(),
        tartan.seconds / fine.seconds
    );
    assert!(
        ke_err < 1.5e-3,
        "disk kinetic energy differs by {ke_err:e} of K0"
    );
    assert!(
        v_err < 2.5e-2,
        "area particle velocities differ by {v_err:e}"
    );
    assert!(
        node_ratio < 0.3,
        "tartan grid has {node_ratio} of the nodes"
    );
    assert!(
        particle_ratio < 0.25,
        "tartan run has {particle_ratio} of the particles"
    );
}

/// One area of interest with the given ranges (start, end, cells) per axis.
fn area(ranges: &[(f64, f64, usize)]) -> AreaOfInterest {
    AreaOfInterest {
        axes: ranges
            .iter()
            .map(|&(start, end, cells)| AoiRange { start, end, cells })
            .collect(),
    }
}

/// A tartan grid over `limits` with the given areas and default ratio, style and border.
fn tartan(limits: &[(f64, f64)], areas: Vec<AreaOfInterest>) -> GridSpec {
    GridSpec {
        areas,
        ..GridSpec::regular(
            limits
                .iter()
                .map(|&(a, b)| AxisSpec::tartan(a, b))
                .collect(),
            1.0,
        )
    }
}

/// Two balls approaching each other inside a 1 mm grid (regular, or tartan with one area of
/// interest over the whole object: the same cells).
fn two_balls<D: Dim>(as_tartan: bool, shape: ShapeFunction) -> Model {
    let limits: Vec<(f64, f64)> = if D::N == 3 {
        vec![(-10.0, 10.0), (-5.0, 5.0), (-4.0, 4.0)]
    } else {
        vec![(-12.0, 12.0), (-6.0, 6.0)]
    };
    let grid = if as_tartan {
        let ranges: Vec<_> = limits
            .iter()
            .map(|&(a, b)| (a, b, (b - a) as usize))
            .collect();
        tartan(&limits, vec![area(&ranges)])
    } else {
        grid(&limits, 1.0)
    };
    let analysis = if D::N == 3 {
        fmpm::model::Analysis::ThreeD
    } else {
        fmpm::model::Analysis::PlaneStrain
    };
    let mut m = Model::new(analysis, grid);
    m.materials.push(linear_elastic("a", RHO, E, NU));
    m.method.shape = shape;
    let r = 3.0;
    for (c, v) in [(-4.0, 2000.0), (4.0, -1500.0)] {
        let geometry = if D::N == 3 {
            Geometry::Sphere {
                min: [c - r, -r + 0.3, -r],
                max: [c + r, r + 0.3, r],
            }
        } else {
            Geometry::Oval {
                min: [c - r, -r + 0.3],
                max: [c + r, r + 0.3],
            }
        };
        m.regions.push(body(0, geometry, [v, 100.0, 50.0]));
    }
    m
}

fn equal_cells_reproduce_the_regular_grid<D: Dim>(shape: ShapeFunction) {
    let mut a = Simulation::<D>::new(&two_balls::<D>(false, shape)).unwrap();
    let mut b = Simulation::<D>::new(&two_balls::<D>(true, shape)).unwrap();
    assert!(b.grid.is_tartan() && !a.grid.is_tartan());
    assert_eq!(a.particles.len(), b.particles.len());
    assert_eq!(a.clock.dt, b.clock.dt);
    for _ in 0..60 {
        advance(&mut a);
        advance(&mut b);
    }
    let scale = 2000.0;
    for p in 0..a.particles.len() {
        for k in 0..D::N {
            let (va, vb) = (a.particles.velocity[p][k], b.particles.velocity[p][k]);
            assert!(
                (va - vb).abs() < 1e-11 * scale,
                "particle {p}: v {va} vs {vb}"
            );
            let (xa, xb) = (a.particles.position[p][k], b.particles.position[p][k]);
            assert!((xa - xb).abs() < 1e-11, "particle {p}: x {xa} vs {xb}");
        }
    }
    // The balls did collide.
    let px: f64 = (0..a.particles.len())
        .filter(|&p| a.particles.initial_position[p][0] < 0.0)
        .map(|p| a.particles.mass[p] * a.particles.velocity[p][0])
        .sum();
    let px0: f64 = (0..a.particles.len())
        .filter(|&p| a.particles.initial_position[p][0] < 0.0)
        .map(|p| a.particles.mass[p] * 2000.0)
        .sum();
    assert!(px < 0.8 * px0, "left ball kept {px} of {px0}");
}

#[test]
fn a_tartan_grid_of_equal_cells_reproduces_the_regular_grid_in_2d() {
    equal_cells_reproduce_the_regular_grid::<D2>(ShapeFunction::UGimp);
}

#[test]
fn cpdi_on_a_tartan_grid_of_equal_cells_reproduces_the_regular_grid() {
    // lCPDI and qCPDI sample the actual cells' grid functions at their domain nodes (§2.8).
    equal_cells_reproduce_the_regular_grid::<D2>(ShapeFunction::LCpdi);
    equal_cells_reproduce_the_regular_grid::<D2>(ShapeFunction::QCpdi);
    equal_cells_reproduce_the_regular_grid::<D3>(ShapeFunction::LCpdi);
}

#[test]
fn a_tartan_grid_of_equal_cells_reproduces_the_regular_grid_in_3d() {
    equal_cells_reproduce_the_regular_grid::<D3>(ShapeFunction::UGimp);
}

/// x: object 0..24.8, an area 0..20 of ten 2 mm cells, then linear growth (R = 1.5) over the
/// last 4.8 mm: two cells of 2.2667 and 2.5333 mm (spec §2.3: Δa = 2(δ − mc)/(m(m+1)) = 0.2667).
/// y: 0..4 in two 2 mm cells.
fn graded_strip() -> Model {
    let mut g = tartan(
        &[(0.0, 24.8), (0.0, 4.0)],
        vec![area(&[(0.0, 20.0, 10), (0.0, 4.0, 2)])],
    );
    g.axes[0].ratio = Some(1.5);
    g.axes[0].style = Some(CellGrowth::Linear);
    let mut m = Model::new(fmpm::model::Analysis::PlaneStrain, g);
    m.materials.push(linear_elastic("strip", RHO, E, NU));
    m.method.shape = ShapeFunction::UGimp;
    m.regions.push(body(
        0,
        Geometry::Rect {
            min: [0.0, 0.0],
            max: [24.8, 4.0],
        },
        [0.0; 3],
    ));
    m
}

#[test]
fn particles_take_the_size_and_mass_of_their_creation_cell() {
    let sim = Simulation::<D2>::new(&graded_strip()).unwrap();
    let h: Vec<f64> = sim.grid.axis_nodes[0]
        .windows(2)
        .map(|w| w[1] - w[0])
        .collect();
    // 2 padding/border cells, 10 area cells, 2 growth cells, 2 border/padding cells.
    assert_eq!(h.len(), 16);
    assert!((h[12] - 2.0 - 0.8 / 3.0).abs() < 1e-12 && (h[13] - 2.0 - 1.6 / 3.0).abs() < 1e-12);
    // Spec §2.4: 1.5e-3, 1.7e-3 and 1.9e-3 g for particles created in 2, 2.267 and 2.533 mm
    // cells (ρ = 1.5e-3 g/mm³, 4 per cell, thickness 1: m = ρ h_x h_y / 4).
    let p = &sim.particles;
    let mut masses: Vec<f64> = p.mass.clone();
    masses.sort_by(f64::total_cmp);
    masses.dedup_by(|a, b| (*a - *b).abs() < 1e-15);
    let expected = [1.5e-3, 1.7e-3, 1.9e-3];
    assert_eq!(masses.len(), 3, "{masses:?}");
    for (m, e) in masses.iter().zip(expected) {
        assert!((m - e).abs() < 1e-15, "mass {m}, expected {e}");
    }
    for k in 0..p.len() {
        let idx = sim.grid.cell_indices(p.cell[k] as usize);
        let hx = sim.grid.cell_size(0, idx[0]);
        assert!((p.half_size[k][0] - hx / 4.0).abs() < 1e-15);
        assert!((p.half_size[k][1] - 0.5).abs() < 1e-15);
        // Generated at the natural coordinates ±½ of the creation cell.
        let lo = sim.grid.axis_nodes[0][idx[0]];
        let xi = 2.0 * (p.position[k][0] - lo) / hx - 1.0;
        assert!((xi.abs() - 0.5).abs() < 1e-12, "ξ = {xi}");
    }
}

#[test]
fn the_time_step_comes_from_the_smallest_cell_of_the_grid() {
    // Spec §2.3: x −9..9 with an area −6..6 of 8 cells and R = 1.3 has a smallest cell of
    // 1.499561 mm next to the area (the bisection's error); y has 2 mm cells.
    let mut g = tartan(
        &[(-9.0, 9.0), (-4.0, 4.0)],
        vec![area(&[(-6.0, 6.0, 8), (-4.0, 4.0, 4)])],
    );
    g.axes[0].ratio = Some(1.3);
    let mut m = Model::new(fmpm::model::Analysis::PlaneStrain, g);
    m.materials.push(linear_elastic("a", RHO, E, NU));
    m.method.shape = ShapeFunction::UGimp;
    m.regions.push(body(
        0,
        Geometry::Rect {
            min: [-8.0, -3.0],
            max: [8.0, 3.0],
        },
        [0.0; 3],
    ));
    let sim = Simulation::<D2>::new(&m).unwrap();
    let smallest = sim.grid.min_cell_size();
    assert!(
        (smallest - 1.499561).abs() < 1e-6,
        "smallest cell {smallest}"
    );
    let dt = 0.5 * smallest / wave_speed();
    assert!(
        (sim.clock.dt - dt).abs() < 1e-12 * dt,
        "dt {}, expected {dt}",
        sim.clock.dt
    );
}

#[test]
fn only_ugimp_and_linear_or_quadratic_cpdi_are_allowed_on_a_tartan_grid() {
    for shape in [
        ShapeFunction::Classic,
        ShapeFunction::B2Spline,
        ShapeFunction::B2Gimp,
        ShapeFunction::B2Cpdi,
    ] {
        let mut m = graded_strip();
        m.method.shape = shape;
        match Simulation::<D2>::new(&m) {
            Err(ModelError::Unsupported(msg)) => {
                assert!(
                    msg.contains(&format!("{shape:?}")) && msg.contains("tartan"),
                    "{msg}"
                );
            }
            other => panic!("{shape:?} on a tartan grid: {other:?}"),
        }
    }
}

#[test]
fn symmetry_planes_reflect_with_the_ratio_of_the_cells_beside_them() {
    use fmpm::bcs::BcKind;
    // Planes at the object's lower limit (border cell = edge cell: r = 1) and at x = 22.2667,
    // between the 2.2667 and 2.5333 mm cells (material below: r = 2.5333/2.2667).
    let mut m = graded_strip();
    m.grid.axes[0].symmetry_min = Some(0.0);
    m.grid.axes[0].symmetry_max = Some(20.0 + 2.0 + 0.8 / 3.0);
    m.regions = vec![body(
        0,
        Geometry::Rect {
            min: [0.0, 0.0],
            max: [22.0, 4.0],
        },
        [0.0; 3],
    )];
    let sim = Simulation::<D2>::new(&m).unwrap();
    let ratios = |id: i32| -> Vec<f64> {
        sim.bcs
            .list
            .iter()
            .filter(|bc| bc.id == id)
            .filter_map(|bc| match bc.kind {
                BcKind::Reflected { ratio, .. } => Some(ratio),
                _ => None,
            })
            .collect()
    };
    let at_min = ratios(-10);
    let at_max = ratios(-11);
    assert_eq!(at_min.len(), sim.grid.cells[1] + 1);
    assert!(at_min.iter().all(|&r| r == 1.0), "{at_min:?}");
    let r = (2.0 + 1.6 / 3.0) / (2.0 + 0.8 / 3.0);
    assert_eq!(at_max.len(), sim.grid.cells[1] + 1);
    assert!(at_max.iter().all(|&q| (q - r).abs() < 1e-12), "{at_max:?}");
    // A plane must lie on a node line.
    m.grid.axes[0].symmetry_max = Some(21.0);
    let err = Simulation::<D2>::new(&m).unwrap_err();
    assert!(err.to_string().contains("not on a grid line"), "{err}");
}

#[test]
fn a_particle_that_moves_next_to_a_narrower_cell_stops_the_run() {
    // x: an area 0..4 of 1 mm cells, golden-ratio growth to 40 mm. A 4-per-cell block in the
    // coarse cells moves towards the area: its particles, half as wide as their creation cell,
    // soon sit beside a cell narrower than themselves.
    let g = tartan(
        &[(0.0, 40.0), (0.0, 4.0)],
        vec![area(&[(0.0, 4.0, 4), (0.0, 4.0, 4)])],
    );
    let mut m = Model::new(fmpm::model::Analysis::PlaneStrain, g);
    m.materials.push(linear_elastic("a", RHO, E, NU));
    m.method.shape = ShapeFunction::UGimp;
    m.timing.max_time = 1e-2;
    m.regions.push(body(
        0,
        Geometry::Rect {
            min: [16.0, 0.0],
            max: [40.0, 4.0],
        },
        [-2.0e4, 0.0, 0.0],
    ));
    let mut sim = Simulation::<D2>::new(&m).expect("every particle fits where it is created");
    let err = sim.run(&mut fmpm::NoArchives).unwrap_err();
    assert!(
        matches!(err, fmpm::RunError::ParticleTooLarge { .. }),
        "{err}"
    );
    // One point per cell is as wide as its cell, and wider than the smaller cell beside it.
    m.points_per_cell = 1;
    let err = Simulation::<D2>::new(&m).unwrap_err();
    assert!(
        err.to_string().contains("too large for tartan GIMP"),
        "{err}"
    );
}
