//! Material-point generation, reproducing NairnMPM's placement bit for bit.
//!
//! Spec: `nairnmpm-behaviour.md` §3. Bodies and holes are processed in input order, each shape
//! separately. For each shape the cells are visited in cell-number order (x fastest) and, in each
//! cell, the n^d points at natural coordinates ξ_j = −1 + (2j+1)/n (x fastest). A point becomes a
//! particle when its slot is free and the shape contains it; the slot is then filled. Holes fill
//! slots without creating particles. Except with Classic shape functions, border cells start
//! filled. Positions are the bilinear (trilinear) interpolation of the cell's node coordinates,
//! summed in node order, which makes points on shape boundaries agree with NairnMPM exactly.
//!
//! A particle's half-size is l_a = ½(1/n)h_a of its creation cell, and its mass
//! ρ·4 l_x l_y·thickness (3D: ρ·8 l_x l_y l_z). On a tartan grid (spec
//! `nairnmpm-behaviour-cpdi-axisym-tartan.md` §2.4) cells differ, so a body spanning unequal
//! cells gets particles of different sizes and masses; the physical half-size then stays
//! constant as the particle moves (§2.6).

use crate::dim::Dim;
use crate::error::ModelError;
use crate::function::FunctionArgs;
use crate::grid::RegularGrid;
use crate::model::{Body, BodyShape, MaterialRegion, Model, Region, ShapeFunction};
use crate::particles::{NewParticle, ParticleSet};

/// Points per cell side for a total count per cell.
pub fn points_per_side(total: usize, dims: usize) -> Option<usize> {
    (1..=5usize).find(|n| n.pow(dims as u32) == total)
}

/// Natural coordinates of the cell's corner nodes, in NairnMPM's node order.
fn corner_signs(dims: usize) -> &'static [[f64; 3]] {
    const C2: [[f64; 3]; 4] = [
        [-1.0, -1.0, 0.0],
        [1.0, -1.0, 0.0],
        [1.0, 1.0, 0.0],
        [-1.0, 1.0, 0.0],
    ];
    const C3: [[f64; 3]; 8] = [
        [-1.0, -1.0, -1.0],
        [1.0, -1.0, -1.0],
        [1.0, 1.0, -1.0],
        [-1.0, 1.0, -1.0],
        [-1.0, -1.0, 1.0],
        [1.0, -1.0, 1.0],
        [1.0, 1.0, 1.0],
        [-1.0, 1.0, 1.0],
    ];
    if dims == 2 {
        &C2
    } else {
        &C3
    }
}

/// The physical position of natural coordinates `xi` in a cell, by the isoparametric map summed
/// in node order (bit-compatible with NairnMPM).
fn isoparametric_position<D: Dim>(
    grid: &RegularGrid<D>,
    cell: &D::Index,
    xi: [f64; 3],
) -> D::Vector {
    let mut x = D::Vector::default();
    for corner in corner_signs(D::N) {
        let n = if D::N == 2 {
            0.25 * (1.0 + corner[0] * xi[0]) * (1.0 + corner[1] * xi[1])
        } else {
            0.125
                * (1.0 + corner[0] * xi[0])
                * (1.0 + corner[1] * xi[1])
                * (1.0 + corner[2] * xi[2])
        };
        for a in 0..D::N {
            let node_x = grid.axis_nodes[a][cell[a] + usize::from(corner[a] > 0.0)];
            x[a] += n * node_x;
        }
    }
    x
}

/// Generates all particles of the model on the grid.
pub fn generate_particles<D: Dim>(
    model: &Model,
    grid: &RegularGrid<D>,
) -> Result<ParticleSet<D>, ModelError> {
    let dims = D::N;
    let n_global = points_per_side(model.points_per_cell, dims).ok_or_else(|| {
        ModelError::invalid(
            "MatlPtsPerElement",
            format!(
                "{} points per element: expected {}",
                model.points_per_cell,
                if dims == 2 {
                    "1, 4, 9, 16 or 25"
                } else {
                    "1, 8 or 27"
                }
            ),
        )
    })?;
    let slots_per_cell = model.points_per_cell;
    let mut filled = vec![false; grid.cell_count() * slots_per_cell];
    if model.method.shape != ShapeFunction::Classic {
        for cell in 0..grid.cell_count() {
            if grid.is_edge_cell(&grid.cell_indices(cell)) {
                filled[cell * slots_per_cell..(cell + 1) * slots_per_cell].fill(true);
            }
        }
    }
    let mut particles = ParticleSet::<D>::default();
    for (r, region) in model.regions.iter().enumerate() {
        match region {
            MaterialRegion::Body(body) => {
                let n = match body.points_per_cell {
                    None => n_global,
                    Some(total) => points_per_side(total, dims).ok_or_else(|| {
                        ModelError::invalid(
                            format!("Body {} MatlPtsPerElement", r + 1),
                            format!("{total} points per element is not a square or cube count"),
                        )
                    })?,
                };
                // A body with its own count ignores (and leaves alone) the filled flags.
                let slots = (n == n_global).then_some(&mut filled);
                add_body(model, grid, body, n, slots, &mut particles)?;
            }
            MaterialRegion::Hole(hole) => {
                for shape in &hole.shapes {
                    for_each_point(grid, n_global, |cell, slot, x| {
                        let s = cell * slots_per_cell + slot;
                        if !filled[s] && shape.contains(D::to3(&x)) {
                            filled[s] = true;
                        }
                    });
                }
            }
        }
    }
    particles.shrink_to_fit();
    Ok(particles)
}

/// Visits every point slot of every cell, in NairnMPM's order.
fn for_each_point<D: Dim>(
    grid: &RegularGrid<D>,
    n: usize,
    mut visit: impl FnMut(usize, usize, D::Vector),
) {
    let gap = 1.0 / n as f64;
    let offsets: Vec<f64> = (0..n)
        .map(|j| -1.0 + (2.0 * j as f64 + 1.0) * gap)
        .collect();
    let points_in_cell = n.pow(D::N as u32);
    for cell in 0..grid.cell_count() {
        let idx = grid.cell_indices(cell);
        for slot in 0..points_in_cell {
            let mut xi = [0.0; 3];
            let mut rest = slot;
            for item in xi.iter_mut().take(D::N) {
                *item = offsets[rest % n];
                rest /= n;
            }
            visit(cell, slot, isoparametric_position(grid, &idx, xi));
        }
    }
}

fn add_body<D: Dim>(
    model: &Model,
    grid: &RegularGrid<D>,
    body: &Body,
    n: usize,
    mut filled: Option<&mut Vec<bool>>,
    particles: &mut ParticleSet<D>,
) -> Result<(), ModelError> {
    let material = model.materials.get(body.material).ok_or_else(|| {
        ModelError::invalid(
            "Body",
            format!(
                "material {} does not exist ({} defined)",
                body.material + 1,
                model.materials.len()
            ),
        )
    })?;
    let rho = material.density();
    let thickness = body.thickness.unwrap_or(model.grid.thickness);
    let slots_per_cell = model.points_per_cell;
    let first = particles.len();
    let axisymmetric = model.analysis.is_axisymmetric();
    let make = |x: D::Vector, cell: usize| -> NewParticle<D> {
        let idx = grid.cell_indices(cell);
        let mut half = D::Vector::default();
        for a in 0..D::N {
            half[a] = 0.5 * (1.0 / n as f64) * grid.cell_size(a, idx[a]);
        }
        let mass = if D::N == 2 {
            rho * (4.0 * half[0] * half[1] * thickness)
        } else {
            rho * (8.0 * half[0] * half[1] * half[2])
        };
        let v = initial_velocity::<D>(body, D::to3(&x));
        // Axisymmetric masses are per radian, ρ·(4 l_r l_z)·r0, and the particle's "thickness"
        // is its initial radius r0 (the body's `thick` does not apply).
        let (mass, thickness) = if axisymmetric {
            (rho * (4.0 * half[0] * half[1] * x[0]), x[0])
        } else {
            (mass, if D::N == 2 { thickness } else { 1.0 })
        };
        NewParticle {
            position: x,
            velocity: v,
            mass,
            half_size: half,
            thickness,
            material: body.material as u32,
            angle: body.angle,
            cell: cell as u32,
            temperature: body.temperature,
        }
    };
    for shape in &body.shapes {
        match shape {
            BodyShape::Region(region) => {
                fill_region(
                    grid,
                    n,
                    region,
                    slots_per_cell,
                    filled.as_deref_mut(),
                    |x, cell| particles.push(make(x, cell)),
                );
            }
            BodyShape::Points(points) => {
                for p in points {
                    let x = D::from3(*p);
                    let cell = grid
                        .cell_of(&x)
                        .filter(|c| !grid.is_edge_cell(c))
                        .ok_or_else(|| {
                            ModelError::invalid(
                                "PointList",
                                format!("point {p:?} is outside the grid's interior"),
                            )
                        })?;
                    particles.push(make(x, grid.cell_number(&cell)));
                }
            }
        }
    }
    if model.method.track_velocity_gradient {
        let step = 1e-4 * grid.min_cell_size();
        for p in first..particles.len() {
            let g = initial_velocity_gradient(body, D::to3(&particles.position[p]), step, D::N);
            particles.velocity_gradient.push(g);
        }
    }
    for (k, v) in particles.velocity.iter().enumerate() {
        if v.as_ref().iter().any(|c| !c.is_finite()) {
            return Err(ModelError::invalid(
                "Body initial velocity",
                format!(
                    "particle {} gets a non-finite initial velocity {v:?}",
                    k + 1
                ),
            ));
        }
    }
    Ok(())
}

/// A body's initial velocity at `x`: the constant, replaced per component by `vel0X`… functions.
fn initial_velocity<D: Dim>(body: &Body, x: [f64; 3]) -> D::Vector {
    let mut v = D::from3(body.velocity);
    for (a, f) in body.velocity_functions.iter().enumerate().take(D::N) {
        if let Some(f) = f {
            v[a] = f.eval(&FunctionArgs {
                x: x[0],
                y: x[1],
                z: x[2],
                ..Default::default()
            });
        }
    }
    v
}

/// ∂v_a/∂x_b of the initial velocity field at `x` (row-major 3×3), by central differences of
/// step `h`; zero for constant components.
fn initial_velocity_gradient(body: &Body, x: [f64; 3], h: f64, dims: usize) -> [f64; 9] {
    let mut l = [0.0; 9];
    for (a, f) in body.velocity_functions.iter().enumerate().take(dims) {
        let Some(f) = f else { continue };
        for b in 0..dims {
            let at = |d: f64| {
                let mut y = x;
                y[b] += d;
                f.eval(&FunctionArgs {
                    x: y[0],
                    y: y[1],
                    z: y[2],
                    ..Default::default()
                })
            };
            l[3 * a + b] = (at(h) - at(-h)) / (2.0 * h);
        }
    }
    l
}

fn fill_region<D: Dim>(
    grid: &RegularGrid<D>,
    n: usize,
    region: &Region,
    slots_per_cell: usize,
    mut filled: Option<&mut Vec<bool>>,
    mut create: impl FnMut(D::Vector, usize),
) {
    for_each_point(grid, n, |cell, slot, x| {
        if let Some(f) = filled.as_deref_mut() {
            let s = cell * slots_per_cell + slot;
            if !f[s] && region.contains(D::to3(&x)) {
                f[s] = true;
                create(x, cell);
            }
        } else if region.contains(D::to3(&x)) {
            create(x, cell);
        }
    });
}
