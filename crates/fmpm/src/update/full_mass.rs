//! The FMPM(k)/XPIC(k) loop: the revised (2026) recursion for the k-term approximation of the
//! full mass matrix inverse.
//!
//! v(k) = Σ_{ℓ=1}^{k} Δv(ℓ), Δv(ℓ) = Δv(ℓ−1) − S⁺S Δv(ℓ−1), with
//! (S⁺S Δv)_i = Σ_p (M_p S_pi/m_i) Σ_j S_pj Δv_j computed node → particle → node.
//! Every increment ℓ ≥ 2 is zeroed in each constrained direction before it is added and before
//! it feeds order ℓ+1, so constrained nodes keep their prescribed velocity exactly for any k; in
//! the particle pass the removed momentum is booked as BC reaction (§5, §12.4 of
//! `fmpm-algorithm-notes.md`).

use crate::bcs::GridBcs;
use crate::dim::{axpy, Dim};
use crate::grid::NodalFields;
use crate::lanes::F64x4;
use crate::prefetch::prefetch;
use crate::scatter::{Disjoint, ScatterPlan};
use crate::shape::{line_nodes, with_window_width, Lines, ShapeBuffers, ShapeReads};
use crate::simulation::NodalScratch;

/// Runs orders 2..=`order` of the loop. On entry `scratch.increment` holds Δv(1) and
/// `scratch.velocity` the running sum; on exit `scratch.velocity` holds the result.
/// `reaction_dt` is `Some(Δt)` in the particle pass, where zeroed momentum counts as reaction.
///
/// Each order's M̃Δv is formed with the step's assembled consistent mass matrix where the step
/// assembled one ([`super::ConsistentMass`], 2D), through the particles with four lanes per
/// node in 3D on separable windows ([`FourLaneLoop`]), or through the particles below.
#[allow(clippy::too_many_arguments)]
pub(crate) fn full_mass_loop<D: Dim>(
    order: usize,
    shapes: &ShapeBuffers<D>,
    plan: &ScatterPlan,
    particle_mass: &[f64],
    nodes: &NodalFields<D>,
    bcs: &mut GridBcs,
    scratch: &mut NodalScratch<D>,
    reaction_dt: Option<f64>,
) {
    let NodalScratch {
        velocity: total,
        increment,
        correction,
        consistent_mass,
        four_lane,
        ..
    } = scratch;
    if let Some(matrix) = consistent_mass.as_mut().and_then(|m| m.assembled()) {
        matrix.run_loop(order, nodes, bcs, total, increment, reaction_dt);
        return;
    }
    if let (Some(lines), false) = (shapes.lines(), four_lane[0].is_empty()) {
        let [inc4, q4] = four_lane;
        let loop_4 = FourLaneLoop {
            shapes,
            lines,
            plan,
            particle_mass,
            nodes,
        };
        loop_4.run(order, bcs, total, increment, inc4, q4, reaction_dt);
        return;
    }
    // The correction is zero here: allocated zero, and each order's node pass below leaves it
    // zero, so no pass is spent clearing it. The node passes visit the active nodes only
    // (every field is zero elsewhere, `ActiveRuns`).
    debug_assert!(correction.iter().all(|q| *q == D::Vector::default()));
    for order_k in 2..=order {
        // For each particle, w_p = Σ_j S_pj Δv_j, then q_i += M_p S_pi w_p: one pass over the
        // shape buffers, in the scatter plan's fixed order.
        let inc: &[D::Vector] = increment;
        let q = Disjoint::new(correction);
        let ahead = |p| {
            shapes.prefetch(p, ShapeReads::Weights);
            prefetch(particle_mass, p);
        };
        match shapes.lines() {
            // Along a line S_k = s_k s_yz: w = Σ_lines s_yz Σ_k s_k Δv_k, and node k of a line
            // receives s_k (M_p s_yz w).
            Some(lines) => {
                with_window_width!(lines.width(), W => plan.for_each_prefetching(ahead, |p| {
                    let q = q.local();
                    let lines_p = lines.of::<W>(p);
                    let mut w = D::Vector::default();
                    for line in lines_p.clone() {
                        let mut along = D::Vector::default();
                        // SAFETY: a window line, on a nodal field.
                        let inc_line = unsafe { *line_nodes::<_, W>(inc, line.first) };
                        let s = *line.s;
                        for k in 0..W {
                            axpy::<D>(&mut along, s[k], &inc_line[k]);
                        }
                        axpy::<D>(&mut w, line.syz, &along);
                    }
                    let m_p = particle_mass[p];
                    let (s, _) = lines_p.x_row();
                    for line in lines_p {
                        let mut line_w = w;
                        for c in 0..D::N {
                            line_w[c] *= m_p * line.syz;
                        }
                        // SAFETY: the plan keeps concurrently visited particles node-disjoint.
                        let q_line = unsafe { q.get_line::<W>(line.first) };
                        let mut q_new = *q_line;
                        for k in 0..W {
                            axpy::<D>(&mut q_new[k], s[k], &line_w);
                        }
                        *q_line = q_new;
                    }
                }))
            }
            None => plan.for_each_prefetching(ahead, |p| {
                let q = q.local();
                let mut w = D::Vector::default();
                shapes.visit(p, |n| axpy::<D>(&mut w, n.s, &inc[n.node]));
                let m_p = particle_mass[p];
                shapes.visit(p, |n| {
                    // SAFETY: the plan keeps concurrently visited particles node-disjoint.
                    axpy::<D>(unsafe { q.get(n.node) }, m_p * n.s, &w);
                });
            }),
        }
        // One pass over the active nodes: add the previous increment (already BC-zeroed) to
        // the sum, then Δv ← Δv − q/m, leaving q zeroed for the next order.
        let add_previous = order_k > 2;
        nodes
            .active_runs
            .update3(total, increment, correction, |i, t, dv, q_i| {
                if add_previous {
                    axpy::<D>(t, 1.0, dv);
                }
                if nodes.mass[i] != 0.0 {
                    axpy::<D>(dv, -1.0 / nodes.mass[i], q_i);
                }
                *q_i = D::Vector::default();
            });
        bcs.zero_increment(nodes, increment, reaction_dt);
    }
    if order > 1 {
        let increment: &[D::Vector] = increment;
        nodes
            .active_runs
            .update(total, |i, t| axpy::<D>(t, 1.0, &increment[i]));
    }
}

/// A loop's increment and correction as four lanes per node (the fourth zero), node i at
/// `offset + i`, zero on entry and left zero: the fields of the 3D loop through the particles
/// ([`FourLaneLoop`]) and of the 3D products on the assembled matrix (padded by its halo).
pub(super) struct FourLaneOrders<'a> {
    pub increment: &'a mut [[f64; 4]],
    pub correction: &'a mut [[f64; 4]],
    pub offset: usize,
}

impl FourLaneOrders<'_> {
    /// Orders 2..=`order` of [`full_mass_loop`]'s recursion, with `add_correction(Δv, q)`
    /// adding M̃ Δv to q (both whole fields, node i at `offset + i`).
    #[allow(clippy::too_many_arguments)]
    pub fn run<D: Dim>(
        self,
        order: usize,
        nodes: &NodalFields<D>,
        bcs: &mut GridBcs,
        total: &mut [D::Vector],
        increment: &[D::Vector],
        reaction_dt: Option<f64>,
        mut add_correction: impl FnMut(&[[f64; 4]], &mut [[f64; 4]]),
    ) {
        let (runs, nodal) = (
            &nodes.active_runs,
            self.offset..self.offset + nodes.mass.len(),
        );
        let (inc4, q4) = (self.increment, self.correction);
        runs.update(&mut inc4[nodal.clone()], |i, dv| {
            for c in 0..D::N {
                dv[c] = increment[i][c];
            }
        });
        for order_k in 2..=order {
            add_correction(inc4, q4);
            let add_previous = order_k > 2;
            let (dv4, q4) = (&mut inc4[nodal.clone()], &mut q4[nodal.clone()]);
            runs.update3(total, dv4, q4, |i, t, dv, q_i| {
                if add_previous {
                    for c in 0..D::N {
                        t[c] += dv[c];
                    }
                }
                if nodes.mass[i] != 0.0 {
                    let s = -1.0 / nodes.mass[i];
                    for c in 0..4 {
                        dv[c] += s * q_i[c];
                    }
                }
                *q_i = [0.0; 4];
            });
            bcs.zero_increment(nodes, dv4, reaction_dt);
        }
        let inc4 = &mut inc4[nodal];
        runs.update(total, |i, t| {
            for c in 0..D::N {
                t[c] += inc4[i][c];
            }
        });
        runs.fill(inc4, [0.0; 4]);
    }
}

/// The loop in 3D on separable windows with the increments and corrections held as four
/// lanes per node: each node's vector is one 256-bit value in the gather and in the scatter's
/// read-modify-write, where three-component vectors compile to a two-lane and a one-lane
/// operation. The same operations in the same order on the three lanes that count (the
/// fourth stays zero), so the results are those of the three-component form bit for bit.
struct FourLaneLoop<'a, D: Dim> {
    shapes: &'a ShapeBuffers<D>,
    lines: Lines<'a, D>,
    plan: &'a ScatterPlan,
    particle_mass: &'a [f64],
    nodes: &'a NodalFields<D>,
}

impl<D: Dim> FourLaneLoop<'_, D> {
    /// [`full_mass_loop`] with `inc4` and `q4` (zero on entry, left zero) as the loop's
    /// increment and correction.
    #[allow(clippy::too_many_arguments)]
    fn run(
        &self,
        order: usize,
        bcs: &mut GridBcs,
        total: &mut [D::Vector],
        increment: &[D::Vector],
        inc4: &mut [[f64; 4]],
        q4: &mut [[f64; 4]],
        reaction_dt: Option<f64>,
    ) {
        let loop_fields = FourLaneOrders {
            increment: inc4,
            correction: q4,
            offset: 0,
        };
        loop_fields.run(
            order,
            self.nodes,
            bcs,
            total,
            increment,
            reaction_dt,
            |inc, q| self.particle_pass(inc, q),
        );
    }

    /// q_i += Σ_p M_p S_pi Σ_j S_pj Δv_j, as in [`full_mass_loop`].
    fn particle_pass(&self, inc4: &[[f64; 4]], q4: &mut [[f64; 4]]) {
        let (lines, mass) = (&self.lines, self.particle_mass);
        let q = Disjoint::new(q4);
        let ahead = |p| {
            self.shapes.prefetch(p, ShapeReads::Weights);
            prefetch(mass, p);
        };
        with_window_width!(lines.width(), W => self.plan.for_each_prefetching(ahead, |p| {
            let q = q.local();
            let lines_p = lines.of::<W>(p);
            let mut w = F64x4::splat(0.0);
            for line in lines_p.clone() {
                let mut along = F64x4::splat(0.0);
                // SAFETY: a window line, on a nodal field.
                let (s, inc_line) = (*line.s, unsafe { line_nodes::<_, W>(inc4, line.first) });
                for k in 0..W {
                    along = along.add_product(F64x4::splat(s[k]), F64x4::from_array(inc_line[k]));
                }
                w = w.add_product(F64x4::splat(line.syz), along);
            }
            let m_p = mass[p];
            let (s, _) = lines_p.x_row();
            for line in lines_p {
                let line_w = w * F64x4::splat(m_p * line.syz);
                // SAFETY: the plan keeps concurrently visited particles node-disjoint.
                let q_line = unsafe { q.get_line::<W>(line.first) };
                for k in 0..W {
                    q_line[k] = F64x4::from_array(q_line[k])
                        .add_product(F64x4::splat(s[k]), line_w)
                        .to_array();
                }
            }
        }));
    }
}

#[cfg(test)]
pub(crate) mod tests {
    //! The loop against the consistent-mass solution m̃ v = p, solved directly, and its boundary
    //! conditions.

    use super::*;
    use crate::dim::D2;
    use crate::model::*;
    use crate::simulation::Simulation;

    /// A block filling a small grid (windows reach the edge nodes), with a non-uniform velocity
    /// field and, `with_bc`, a face clamped at x = 0, after the mass extrapolation.
    pub(crate) fn block<D: Dim>(shape: ShapeFunction, with_bc: bool) -> Simulation<D> {
        let size = if D::N == 2 { [6, 4, 1] } else { [5, 4, 3] };
        block_of(shape, with_bc, size)
    }

    /// [`block`] of `cells` (unit cells; the third ignored in 2D).
    pub(crate) fn block_of<D: Dim>(
        shape: ShapeFunction,
        with_bc: bool,
        cells: [usize; 3],
    ) -> Simulation<D> {
        let axis = |hi: usize| AxisSpec::with_cell_size(0.0, hi as f64, 1.0);
        let [nx, ny, nz] = cells;
        let (analysis, axes, geometry) = if D::N == 2 {
            let body = Geometry::Rect {
                min: [0.0, 0.0],
                max: [nx as f64, ny as f64],
            };
            (Analysis::PlaneStrain, vec![axis(nx), axis(ny)], body)
        } else {
            let body = Geometry::Box {
                min: [0.0; 3],
                max: [nx as f64, ny as f64, nz as f64],
            };
            (Analysis::ThreeD, vec![axis(nx), axis(ny), axis(nz)], body)
        };
        let mut m = Model::new(analysis, GridSpec::regular(axes, 1.0));
        m.materials.push(MaterialSpec::LinearElastic(LinearElastic {
            name: "m".into(),
            rho: 1.0,
            e: 1.0,
            nu: 0.3,
            alpha: 0.0,
        }));
        let f = |e: &str| crate::function::UserFunction::parse(e, &["x", "y", "z"]).unwrap();
        m.regions.push(MaterialRegion::Body(Body {
            material: 0,
            angle: 0.0,
            thickness: None,
            velocity: [0.0; 3],
            velocity_functions: [
                Some(f("sin(x) + 0.3*y*y - z")),
                Some(f("cos(2*x*y) + 0.5*z")),
                Some(f("x*y*z - 1")),
            ],
            temperature: 0.0,
            points_per_cell: None,
            shapes: vec![BodyShape::Region(Region::new(geometry))],
        }));
        m.method.shape = shape;
        let face = if D::N == 2 {
            Geometry::Line {
                p1: [0.0, -1.0],
                p2: [0.0, ny as f64 + 1.0],
                tolerance: 0.1,
            }
        } else {
            Geometry::Box {
                min: [-0.1, -1.0, -1.0],
                max: [0.1, ny as f64 + 1.0, nz as f64 + 1.0],
            }
        };
        for dir in [BcDirection::X, BcDirection::Y]
            .into_iter()
            .filter(|_| with_bc)
        {
            m.velocity_bcs.push(VelocityBc {
                nodes: NodeSelector::Region(Region::new(face.clone())),
                direction: dir,
                style: BcStyle::Constant {
                    value: 0.7,
                    start: 0.0,
                },
                id: 0,
            });
        }
        let mut sim = Simulation::<D>::new(&m).unwrap();
        let c = sim.clock;
        let s = &mut sim;
        crate::step::initialize(
            &mut s.particles,
            &s.grid,
            &mut s.nodes,
            &mut s.scratch,
            &mut s.shapes,
            &mut s.scatter,
            &mut s.bcs,
            &s.loads,
            &s.method,
            &c,
        )
        .expect("no CPDI domain in this test");
        extrapolate(&mut sim);
        sim
    }

    /// "Extrapolate Mass and Momentum" on `sim`'s nodes as they are (no consistent mass
    /// matrix).
    pub(crate) fn extrapolate<D: Dim>(sim: &mut Simulation<D>) {
        crate::step::extrapolate_mass_and_momentum(
            &sim.particles,
            &sim.shapes,
            &sim.grid,
            &sim.scatter,
            &mut sim.nodes,
            None,
        );
    }

    /// The scratch after orders 2..=k of the loop seeded with p/m (`scratch.velocity` holds
    /// v(k)), the loop's form chosen by `prepare` (a matrix, four-lane fields, or neither),
    /// the BC reactions booked with Δt = `reaction_dt` from zero.
    pub(crate) fn run_loop<D: Dim>(
        sim: &mut Simulation<D>,
        k: usize,
        reaction_dt: Option<f64>,
        prepare: impl FnOnce(&Simulation<D>, &mut NodalScratch<D>),
    ) -> NodalScratch<D> {
        let n = sim.grid.node_count();
        let v: Vec<D::Vector> = (0..n).map(|i| sim.nodes.velocity(i)).collect();
        let mut scratch = NodalScratch {
            increment: v.clone(),
            velocity: v,
            acceleration: vec![D::Vector::default(); n],
            correction: vec![D::Vector::default(); n],
            consistent_mass: None,
            four_lane: [Vec::new(), Vec::new()],
        };
        prepare(sim, &mut scratch);
        sim.bcs.reaction.iter_mut().for_each(|r| *r = 0.0);
        full_mass_loop(
            k,
            &sim.shapes,
            &sim.scatter,
            &sim.particles.mass,
            &sim.nodes,
            &mut sim.bcs,
            &mut scratch,
            reaction_dt,
        );
        scratch
    }

    /// v(k) from the loop with p/m as the seed.
    fn loop_velocity(sim: &mut Simulation<D2>, k: usize) -> Vec<[f64; 2]> {
        run_loop(sim, k, None, |_, _| {}).velocity
    }

    /// The consistent mass matrix m̃ = Sᵀ M S on the active nodes (dense), and their numbers.
    fn consistent_mass(sim: &Simulation<D2>) -> (Vec<usize>, Vec<Vec<f64>>) {
        let active: Vec<usize> = (0..sim.grid.node_count())
            .filter(|&i| sim.nodes.active[i])
            .collect();
        let mut row = vec![usize::MAX; sim.grid.node_count()];
        for (r, &i) in active.iter().enumerate() {
            row[i] = r;
        }
        let mut mt = vec![vec![0.0; active.len()]; active.len()];
        for p in 0..sim.particles.len() {
            let mut list = Vec::new();
            sim.shapes.visit(p, |n| {
                if n.included {
                    list.push((n.node, n.s))
                }
            });
            for &(i, si) in &list {
                for &(j, sj) in &list {
                    mt[row[i]][row[j]] += sim.particles.mass[p] * si * sj;
                }
            }
        }
        (active, mt)
    }

    /// Solves m̃ v = p directly by Gaussian elimination with partial pivoting.
    fn consistent_mass_velocity(sim: &Simulation<D2>) -> Vec<[f64; 2]> {
        let (active, mt) = consistent_mass(sim);
        let na = active.len();
        let mut a: Vec<Vec<f64>> = mt
            .into_iter()
            .zip(&active)
            .map(|(mut r, &i)| {
                r.extend(sim.nodes.momentum[i]);
                r
            })
            .collect();
        for col in 0..na {
            let piv = (col..na)
                .max_by(|&x, &y| a[x][col].abs().total_cmp(&a[y][col].abs()))
                .unwrap();
            a.swap(col, piv);
            let pivot_row = a[col].clone();
            for (r, row) in a.iter_mut().enumerate() {
                if r != col {
                    let f = row[col] / pivot_row[col];
                    if f != 0.0 {
                        for (x, p) in row[col..].iter_mut().zip(&pivot_row[col..]) {
                            *x -= f * p;
                        }
                    }
                }
            }
        }
        let mut v = vec![[0.0; 2]; sim.grid.node_count()];
        for (r, &i) in active.iter().enumerate() {
            v[i] = [a[r][na] / a[r][r], a[r][na + 1] / a[r][r]];
        }
        v
    }

    /// A^k x with A = I − m⁻¹ m̃.
    fn apply_a_power(sim: &Simulation<D2>, x: &[[f64; 2]], k: usize) -> Vec<[f64; 2]> {
        let (active, mt) = consistent_mass(sim);
        let mut y = x.to_vec();
        for _ in 0..k {
            let mut next = y.clone();
            for (r, &i) in active.iter().enumerate() {
                for c in 0..2 {
                    let mv: f64 = active
                        .iter()
                        .enumerate()
                        .map(|(q, &j)| mt[r][q] * y[j][c])
                        .sum();
                    next[i][c] = y[i][c] - mv / sim.nodes.mass[i];
                }
            }
            y = next;
        }
        y
    }

    fn max_difference(a: &[[f64; 2]], b: &[[f64; 2]]) -> f64 {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x[0] - y[0]).abs().max((x[1] - y[1]).abs()))
            .fold(0.0, f64::max)
    }

    #[test]
    fn fmpm_velocities_converge_to_the_consistent_mass_solution_as_k_grows() {
        // m̃_k⁻¹ m̃ = I − A^k (notes §3.1), so v(k) − v = −A^k v exactly: the error falls with k
        // at the rate of A's spectrum, and matches A^k v to round-off.
        for shape in [ShapeFunction::UGimp, ShapeFunction::B2Spline] {
            let mut sim = block::<D2>(shape, false);
            let exact = consistent_mass_velocity(&sim);
            let orders = [1, 2, 4, 8, 16, 64];
            let mut errors = Vec::new();
            for &k in &orders {
                let v = loop_velocity(&mut sim, k);
                let error = max_difference(&v, &exact);
                let predicted = apply_a_power(&sim, &exact, k);
                let zero = vec![[0.0; 2]; predicted.len()];
                let size = max_difference(&predicted, &zero);
                assert!(
                    (error - size).abs() < 1e-9 * (1.0 + size),
                    "{shape:?} FMPM({k}): error {error}, |A^k v| {size}"
                );
                let along: Vec<[f64; 2]> = v
                    .iter()
                    .zip(&exact)
                    .zip(&predicted)
                    .map(|((a, b), c)| [a[0] - b[0] + c[0], a[1] - b[1] + c[1]])
                    .collect();
                assert!(
                    max_difference(&along, &zero) < 1e-9,
                    "{shape:?} FMPM({k}): v(k) ≠ (I − A^k) v"
                );
                errors.push(error);
            }
            if shape == ShapeFunction::UGimp {
                // (The B2 consistent mass matrix of this block is nearly singular, so its exact
                // solution is dominated by one slow mode; the identity above still holds.)
                for w in errors.windows(2) {
                    assert!(
                        w[1] < w[0],
                        "{shape:?}: errors must fall with k: {errors:?}"
                    );
                }
                assert!(
                    errors[5] < 1e-2 * errors[0],
                    "{shape:?}: FMPM(64) error {errors:?}"
                );
            }
        }
    }

    #[test]
    fn constrained_nodes_hold_their_prescribed_velocity_for_every_order() {
        let mut sim = block::<D2>(ShapeFunction::UGimp, true);
        sim.bcs.evaluate(&sim.grid, 0.0);
        sim.bcs.impose_on_momentum(&mut sim.nodes);
        let constrained: Vec<(usize, usize)> = sim
            .bcs
            .list
            .iter()
            .filter(|bc| sim.nodes.active[bc.node as usize])
            .map(|bc| (bc.node as usize, bc.axis as usize))
            .collect();
        assert!(!constrained.is_empty());
        for k in 1..=16 {
            let v = loop_velocity(&mut sim, k);
            for &(i, a) in &constrained {
                assert_eq!(v[i][a], 0.7, "FMPM({k}) node {i} axis {a}");
            }
        }
    }

    #[test]
    fn the_four_lane_3d_loop_gives_the_three_component_results_bit_for_bit() {
        use crate::dim::D3;
        for shape in [
            ShapeFunction::Classic,
            ShapeFunction::UGimp,
            ShapeFunction::B2Spline,
            ShapeFunction::B2Gimp,
        ] {
            let mut sim = block::<D3>(shape, true);
            sim.bcs.impose_on_momentum(&mut sim.nodes);
            let n = sim.grid.node_count();
            for k in [2, 4] {
                let mut run = |four_lanes: bool| {
                    let scratch = run_loop(&mut sim, k, Some(0.5), |_, scratch| {
                        if four_lanes {
                            scratch.four_lane = std::array::from_fn(|_| vec![[0.0; 4]; n]);
                        }
                    });
                    // The four-lane fields are left zero for the next loop.
                    assert!(scratch.four_lane.iter().flatten().all(|v| *v == [0.0; 4]));
                    let mut bits: Vec<u64> = scratch
                        .velocity
                        .iter()
                        .flatten()
                        .map(|x| x.to_bits())
                        .collect();
                    bits.extend(sim.bcs.reaction.iter().map(|r| r.to_bits()));
                    bits
                };
                let (three, four) = (run(false), run(true));
                assert!(three.iter().any(|&b| b != 0));
                assert_eq!(three, four, "{shape:?} FMPM({k})");
            }
        }
    }
}
