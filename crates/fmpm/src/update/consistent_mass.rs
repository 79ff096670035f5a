//! The step's consistent mass matrix, assembled once for the FMPM(k)/XPIC(k) loop.
//!
//! Every order of the loop needs q = M̃ Δv with M̃_ij = Σ_p m_p S_pi S_pj
//! ([`super::full_mass_loop`]). Formed through the particles, that is a gather and a scatter
//! over every particle's window per order and per loop: 3(k − 1) passes over the particles in
//! a USAVG+ FMPM(k) step. M̃ depends only on the step's shape functions and particle masses,
//! which nothing changes between the mass extrapolation and the end of the step, so where that
//! pays ([`pays`]) it is assembled once, right after the mass extrapolation, and each order
//! becomes a product over the active nodes, in the same pass as the order's node update.
//!
//! On separable windows of width W a node couples only with the nodes within W − 1 of it along
//! each axis, so each active node keeps a dense stencil: (2W − 1)^(D−1) rows (the y and z
//! offsets), each the 2W − 1 values of the x offsets in one 64-byte [`StencilRow`]. In exact
//! arithmetic the product equals the particles' form; in floating point its sums run in another
//! order, so the two agree to rounding (the tests hold them to 1e-12 relative), and each is
//! deterministic for any thread count: the assembly follows the scatter plan, the product sums
//! each node's stencil in one fixed order.
//!
//! Where it pays: in 2D a uGIMP row is 25 values, fewer bytes than the shape rows of the ~4
//! particles per active node that a particle pass reads, and one product costs about a third
//! of a particle pass; the assembly (81 products per particle) about two. In 3D a row is 125
//! values (1.6 kB per node with the padding), more than the particles' shape data it replaces,
//! and the product measured slower than the particle pass: 3D keeps the particle form.

use crate::bcs::GridBcs;
use crate::dim::{axpy, Dim};
use crate::grid::{NodalFields, RUNS_PER_TASK};
use crate::lanes::{F64x8, Lanes};
use crate::model::{ParticleUpdate, StrainUpdate};
use crate::prefetch::prefetch;
use crate::scatter::{Disjoint, ScatterPlan};
use crate::shape::{with_window_width, Lines, ShapeBuffers};
use rayon::prelude::*;

/// The loops a step runs with particle update `update` (order above 1) and strain update
/// `strain_update`: one in the particle update, and for FMPM one in each strain pass that
/// takes its velocity from the grid momenta (USF and USAVG± first, USAVG+ and USL+ last;
/// `fmpm-algorithm-notes.md` §12.3).
fn loops_per_step(update: ParticleUpdate, strain_update: StrainUpdate) -> usize {
    let fmpm = matches!(update, ParticleUpdate::Fmpm { .. });
    let first = matches!(
        strain_update,
        StrainUpdate::Usf | StrainUpdate::UsavgPlus | StrainUpdate::UsavgMinus
    );
    let last = strain_update.reextrapolates();
    1 + usize::from(fmpm && first) + usize::from(fmpm && last)
}

/// True when assembling M̃ once costs less than the particle passes it replaces on a `dims`-D
/// step with windows of `width` nodes: (order − 1) per loop ([`loops_per_step`]).
///
/// From the benchmark cases (`docs/performance.md`), in units of one particle pass: in 2D the
/// assembly costs about 2 and a product 0.35 for uGIMP and Classic (4 passes pay, 3 break
/// even), and with B2GIMP's 4-node windows the assembly about 5 (9 passes gain 3%). 3D never
/// pays (see the module notes).
pub(crate) fn pays(
    dims: usize,
    width: usize,
    update: ParticleUpdate,
    strain_update: StrainUpdate,
) -> bool {
    let passes = loops_per_step(update, strain_update) * update.order().saturating_sub(1);
    match (dims, width) {
        (2, ..=3) => passes >= 4,
        (2, _) => passes >= 12,
        _ => false,
    }
}

/// The matrix to assemble on a step with particle update `update`: when the simulation keeps
/// one (orders above 1 on separable windows where some step may pay) and this step [`pays`].
pub(crate) fn for_step<D: Dim>(
    matrix: &mut Option<ConsistentMass<D>>,
    update: ParticleUpdate,
    strain_update: StrainUpdate,
) -> Option<&mut ConsistentMass<D>> {
    matrix
        .as_mut()
        .filter(|m| pays(D::N, m.width, update, strain_update))
}

/// Stencil rows per node for windows of `width` nodes: one per y (and z) offset, 2W − 1 of
/// them per axis.
const fn stencil_rows<D: Dim>(width: usize) -> usize {
    let span = 2 * width - 1;
    if D::N == 3 {
        span * span
    } else {
        span
    }
}

/// Stencil rows zeroed per parallel task (256 kB).
const ZERO_CHUNK: usize = 4096;

/// One stencil row: the values of the x offsets −(W − 1)..=W − 1 at one y (and z) offset, 2W − 1
/// ≤ 7 of them, in one aligned cache line that the assembly updates whole.
#[derive(Debug, Clone, Copy, Default)]
#[repr(C, align(64))]
struct StencilRow([f64; 8]);

/// The consistent mass matrix of one step on separable windows, and the padded increments
/// its products read.
#[derive(Debug, Clone)]
pub struct ConsistentMass<D: Dim> {
    /// Window width W.
    width: usize,
    /// Node strides along y and z (x is 1; z is 0 in 2D).
    stride: [usize; 2],
    /// Rank of each active node among the active nodes, its stencil's place (other entries
    /// are stale).
    rank: Vec<u32>,
    /// Rank of the first node of each active run.
    run_rank: Vec<u32>,
    /// The stencils, `rows_per_node` rows per active node, in rank order.
    rows: Vec<StencilRow>,
    /// Nodes of padding before and after the increments: the farthest stencil offset.
    halo: usize,
    /// The current and the next increment, node i at `halo + i`, zero off the active nodes.
    padded: [Vec<D::Vector>; 2],
    /// True from the assembly to the end of the step.
    assembled: bool,
}

impl<D: Dim> ConsistentMass<D> {
    /// Storage for `nodes` grid nodes with windows of `width` nodes and node strides
    /// `node_stride` (x, y[, z]).
    pub fn new(width: usize, node_stride: &[usize], nodes: usize) -> Self {
        let stride = [node_stride[1], if D::N == 3 { node_stride[2] } else { 0 }];
        let halo = (width - 1) * (1 + stride[0] + stride[1]);
        ConsistentMass {
            width,
            stride,
            rank: vec![0; nodes],
            run_rank: Vec::new(),
            rows: Vec::new(),
            halo,
            padded: std::array::from_fn(|_| vec![D::Vector::default(); nodes + 2 * halo]),
            assembled: false,
        }
    }

    /// Stencil rows (y and z offsets) per node.
    fn rows_per_node(&self) -> usize {
        stencil_rows::<D>(self.width)
    }

    /// Bytes held.
    pub fn memory_bytes(&self) -> usize {
        std::mem::size_of_val(&self.rank[..])
            + self.rows.capacity() * size_of::<StencilRow>()
            + 2 * std::mem::size_of_val(&self.padded[0][..])
    }

    /// Forgets the matrix (a new step's shape functions are coming).
    pub fn invalidate(&mut self) {
        self.assembled = false;
    }

    /// The matrix, when this step assembled it.
    pub fn assembled(&mut self) -> Option<&mut Self> {
        self.assembled.then_some(self)
    }

    /// M̃_ij = Σ_p m_p S_pi S_pj from the step's shape functions, on the active nodes of
    /// `nodes` (their runs rebuilt after the mass extrapolation).
    pub fn assemble(
        &mut self,
        shapes: &ShapeBuffers<D>,
        plan: &ScatterPlan,
        particle_mass: &[f64],
        nodes: &NodalFields<D>,
    ) {
        let lines = shapes
            .lines()
            .expect("the consistent mass matrix is assembled on separable windows only");
        debug_assert_eq!(lines.width(), self.width);
        let runs = nodes.active_runs.runs();
        self.run_rank.clear();
        let mut count = 0;
        for &(first, end) in runs {
            self.run_rank.push(count);
            count += end - first;
        }
        let rank = Disjoint::new(&mut self.rank);
        runs.par_iter()
            .zip(&self.run_rank)
            .with_min_len(RUNS_PER_TASK)
            .for_each(|(&(first, end), &first_rank)| {
                for (k, i) in (first..end).enumerate() {
                    // SAFETY: the runs are disjoint and inside the grid (`ActiveRuns`).
                    unsafe { *rank.get(i as usize) = first_rank + k as u32 };
                }
            });
        let len = count as usize * self.rows_per_node();
        if self.rows.len() < len {
            self.rows.resize(len, StencilRow::default());
        }
        self.rows[..len]
            .par_chunks_mut(ZERO_CHUNK)
            .for_each(|rows| rows.fill(StencilRow::default()));
        let rows = Disjoint::new(&mut self.rows);
        let ahead = |p| {
            shapes.prefetch(p);
            prefetch(particle_mass, p);
        };
        let (rank, stride) = (&self.rank, self.stride);
        with_window_width!(self.width, W => plan.for_each_prefetching(ahead, |p| {
            add_particle::<D, W>(&lines, p, particle_mass[p], rank, stride, &rows)
        }));
        self.assembled = true;
    }

    /// Runs orders 2..=`order` of the loop with the assembled matrix: on entry `increment`
    /// holds Δv(1) and `total` the running sum, on exit `total` holds v(k). The same recursion
    /// and BC handling as the particles' form (`update::full_mass_loop`).
    pub fn run_loop(
        &mut self,
        order: usize,
        nodes: &NodalFields<D>,
        bcs: &mut GridBcs,
        total: &mut [D::Vector],
        increment: &[D::Vector],
        reaction_dt: Option<f64>,
    ) {
        let (h, n) = (self.halo, nodes.mass.len());
        let runs = &nodes.active_runs;
        runs.update(&mut self.padded[0][h..h + n], |i, dv| *dv = increment[i]);
        for order_k in 2..=order {
            let [current, next] = &mut self.padded;
            let pass = OrderPass {
                rows: &self.rows,
                stride: self.stride,
                halo: h,
                nodes,
                current,
                add_previous: order_k > 2,
            };
            with_window_width!(self.width, W => pass.run::<W>(
                &self.run_rank,
                &mut next[h..h + n],
                total,
            ));
            bcs.zero_increment(nodes, &mut next[h..h + n], reaction_dt);
            self.padded.swap(0, 1);
        }
        let last = &self.padded[0][h..h + n];
        runs.update(total, |i, t| axpy::<D>(t, 1.0, &last[i]));
        for field in &mut self.padded {
            runs.fill(&mut field[h..h + n], D::Vector::default());
        }
    }
}

/// Adds particle `p`'s m_p S_pi S_pj to the stencils of its window's nodes. Must run inside
/// [`ScatterPlan::for_each`]: every row written belongs to a node of the window.
#[inline(always)]
fn add_particle<D: Dim, const W: usize>(
    lines: &Lines<'_, D>,
    p: usize,
    m_p: f64,
    rank: &[u32],
    stride: [usize; 2],
    rows: &Disjoint<'_, StencilRow>,
) {
    let rows = rows.local();
    let span = 2 * W - 1;
    let per_node = stencil_rows::<D>(W);
    let window = lines.window(p);
    let (sx, sy) = (&window.rows[0].s, &window.rows[1].s);
    let sz = if D::N == 3 {
        &window.rows[2 % D::N].s
    } else {
        &[1.0; 4]
    };
    // The included x nodes c0..=c1 of every line are active and consecutive, so their ranks
    // are rank(c0) + c − c0. An excluded x node may be inactive, without a stencil of its own:
    // its products are zero, so they go to node c0 of the same line instead.
    let x_mask = window.x_mask;
    let c0 = x_mask.trailing_zeros() as usize;
    let shift: [usize; W] =
        std::array::from_fn(|c| if (x_mask >> c) & 1 != 0 { c - c0 } else { 0 });
    // For node c of a line, s_c s_d in the lane W − 1 − c + d of node d (the x offset d − c),
    // zero elsewhere: whole rows are added, so that the next particle's additions to the same
    // row, whatever their offsets, read back a whole earlier store (a partial overlap would
    // stall the load until the store retires).
    let outer: [F64x8; W] =
        std::array::from_fn(|c| F64x8::splat(sx[c]) * F64x8::placed(sx, W - 1 - c));
    for za in window.z.clone() {
        for ya in window.y.clone() {
            let first_a = window.base + ya * stride[0] + za * stride[1];
            let rank_c0 = rank[first_a + c0] as usize;
            let node_rows: [usize; W] = std::array::from_fn(|c| (rank_c0 + shift[c]) * per_node);
            let weight_a = m_p * (sy[ya] * sz[za]);
            for zb in window.z.clone() {
                for yb in window.y.clone() {
                    let coefficient = F64x8::splat(weight_a * (sy[yb] * sz[zb]));
                    let mut offset_row = yb + W - 1 - ya;
                    if D::N == 3 {
                        offset_row += (zb + W - 1 - za) * span;
                    }
                    for c in 0..W {
                        // SAFETY: the plan keeps concurrently visited particles node-disjoint,
                        // and the row belongs to a node of this window.
                        let row = unsafe { rows.get(node_rows[c] + offset_row) };
                        (F64x8::from_array(row.0) + coefficient * outer[c]).store(&mut row.0);
                    }
                }
            }
        }
    }
}

/// One order of the loop over the active nodes.
struct OrderPass<'a, D: Dim> {
    rows: &'a [StencilRow],
    stride: [usize; 2],
    halo: usize,
    nodes: &'a NodalFields<D>,
    /// Δv, padded.
    current: &'a [D::Vector],
    /// From the third order on, the running sum gains Δv.
    add_previous: bool,
}

impl<D: Dim> OrderPass<'_, D> {
    /// Δv_next = Δv − (M̃ Δv)/m on every active node (Δv unchanged where m = 0).
    fn run<const W: usize>(
        &self,
        run_rank: &[u32],
        next: &mut [D::Vector],
        total: &mut [D::Vector],
    ) {
        let runs = self.nodes.active_runs.runs();
        assert!(runs
            .last()
            .is_none_or(|&(_, e)| e as usize <= next.len().min(total.len())));
        let (next, total) = (Disjoint::new(next), Disjoint::new(total));
        runs.par_iter()
            .zip(run_rank)
            .with_min_len(RUNS_PER_TASK)
            .for_each(|(&(first, end), &rank)| {
                for (k, i) in (first as usize..end as usize).enumerate() {
                    let (next_i, total_i) = (next.local(), total.local());
                    // SAFETY: runs are disjoint and in bounds (asserted), each on one thread.
                    let (next_i, total_i) = unsafe { (next_i.get(i), total_i.get(i)) };
                    self.node::<W>(i, rank as usize + k, next_i, total_i);
                }
            });
    }

    /// The pass at node `i` of rank `rank`.
    #[inline(always)]
    fn node<const W: usize>(
        &self,
        i: usize,
        rank: usize,
        next: &mut D::Vector,
        total: &mut D::Vector,
    ) {
        let span = 2 * W - 1;
        let (z_span, per_node) = (if D::N == 3 { span } else { 1 }, stencil_rows::<D>(W));
        let [sy, sz] = self.stride;
        let dv = self.current[self.halo + i];
        if self.add_previous {
            axpy::<D>(total, 1.0, &dv);
        }
        let stencil = &self.rows[rank * per_node..][..per_node];
        // Node i sits at halo + i; offset (dx, dy, dz) = (ox, oy, oz) − (W − 1).
        let corner = self.halo + i - (W - 1) * (1 + sy + sz);
        // Each row is summed on its own, then added to q: independent chains instead of one
        // long one.
        let mut q = D::Vector::default();
        for oz in 0..z_span {
            for oy in 0..span {
                let coefficients = &stencil[oz * span + oy].0;
                let first = corner + oz * sz + oy * sy;
                let neighbours = &self.current[first..first + span];
                let mut along = D::Vector::default();
                for ox in 0..span {
                    axpy::<D>(&mut along, coefficients[ox], &neighbours[ox]);
                }
                axpy::<D>(&mut q, 1.0, &along);
            }
        }
        let mut new = dv;
        let m = self.nodes.mass[i];
        if m != 0.0 {
            axpy::<D>(&mut new, -1.0 / m, &q);
        }
        *next = new;
    }
}

#[cfg(test)]
mod tests {
    //! The matrix form of the loop against the particles' form, and where it is chosen.

    use super::*;
    use crate::dim::{D2, D3};
    use crate::model::*;
    use crate::simulation::Simulation;
    use crate::update::full_mass::tests::{block, run_loop};

    /// v(k) from the loop seeded with p/m, by the particles' form or with the assembled
    /// matrix, and the BC reactions the loop booked (as in the particle update).
    fn loop_result<D: Dim>(sim: &mut Simulation<D>, k: usize, matrix: bool) -> Vec<f64> {
        let scratch = run_loop(sim, k, Some(0.25), |sim, scratch| {
            if matrix {
                let width = sim.method.shape.nodes_per_axis();
                let n = sim.grid.node_count();
                let mut m = ConsistentMass::new(width, sim.grid.node_stride.as_ref(), n);
                m.assemble(&sim.shapes, &sim.scatter, &sim.particles.mass, &sim.nodes);
                scratch.consistent_mass = Some(m);
            }
        });
        // Every padded increment is left zero for the next loop.
        if let Some(m) = &scratch.consistent_mass {
            assert!(m
                .padded
                .iter()
                .flatten()
                .all(|v| *v == D::Vector::default()));
        }
        let mut out: Vec<f64> = scratch
            .velocity
            .iter()
            .flat_map(|v| v.as_ref().to_vec())
            .collect();
        out.extend(&sim.bcs.reaction);
        out
    }

    fn check_families<D: Dim>(families: &[ShapeFunction]) {
        for &shape in families {
            let mut sim = block::<D>(shape, true);
            sim.bcs.impose_on_momentum(&mut sim.nodes);
            assert!(sim.shapes.lines().is_some(), "{shape:?}: separable windows");
            for k in [2, 3, 5] {
                let by_particles = loop_result(&mut sim, k, false);
                let by_matrix = loop_result(&mut sim, k, true);
                let scale = by_particles.iter().fold(0.0f64, |m, x| m.max(x.abs()));
                let worst = by_particles
                    .iter()
                    .zip(&by_matrix)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
                assert!(scale > 0.1, "{shape:?}: the loop moved nothing");
                assert!(
                    worst <= 1e-12 * scale,
                    "{}D {shape:?} FMPM({k}): matrix and particle forms differ by {worst:e} \
                     (scale {scale:e})",
                    D::N
                );
            }
        }
    }

    #[test]
    fn the_matrix_loop_is_the_particle_loop_to_rounding_in_2d() {
        use ShapeFunction::*;
        check_families::<D2>(&[Classic, UGimp, B2Spline, B2Gimp]);
    }

    #[test]
    fn the_matrix_loop_is_the_particle_loop_to_rounding_in_3d() {
        use ShapeFunction::*;
        check_families::<D3>(&[Classic, UGimp, B2Gimp]);
    }

    #[test]
    fn the_matrix_holds_the_consistent_mass_of_every_node_pair() {
        // Σ_j M̃_ij over the stencil is the lumped mass m_i (Σ_j S_pj = 1), and a direct
        // double sum over the particles gives each entry.
        let sim = block::<D2>(ShapeFunction::UGimp, true);
        let n = sim.grid.node_count();
        let mut m = ConsistentMass::<D2>::new(3, sim.grid.node_stride.as_ref(), n);
        m.assemble(&sim.shapes, &sim.scatter, &sim.particles.mass, &sim.nodes);
        let sy = sim.grid.node_stride[1];
        let entry = |i: usize, j: usize| {
            let dx = (j % sy) as isize - (i % sy) as isize;
            let dy = (j / sy) as isize - (i / sy) as isize;
            let row = &m.rows[m.rank[i] as usize * 5 + (dy + 2) as usize];
            row.0[(dx + 2) as usize]
        };
        let mut direct = std::collections::HashMap::new();
        for p in 0..sim.particles.len() {
            let mut list = Vec::new();
            sim.shapes.visit(p, |s| list.push((s.node, s.s)));
            for &(i, si) in &list {
                for &(j, sj) in &list {
                    *direct.entry((i, j)).or_insert(0.0) += sim.particles.mass[p] * si * sj;
                }
            }
        }
        for ((i, j), value) in direct {
            if sim.nodes.active[i] {
                let got = entry(i, j);
                assert!(
                    (got - value).abs() <= 1e-14 * value.abs().max(1e-300),
                    "({i}, {j})"
                );
            }
        }
        for i in sim.nodes.active_runs.nodes() {
            let row_sum: f64 = m.rows[m.rank[i] as usize * 5..][..5]
                .iter()
                .map(|r| r.0[..5].iter().sum::<f64>())
                .sum();
            let lumped = sim.nodes.mass[i];
            assert!((row_sum - lumped).abs() <= 1e-13 * lumped, "node {i}");
        }
    }

    #[test]
    fn the_matrix_is_chosen_where_the_loop_passes_outweigh_its_assembly() {
        use StrainUpdate::*;
        let fmpm = |order| ParticleUpdate::Fmpm { order };
        let xpic = |order| ParticleUpdate::Xpic { order };
        // Loops per step: the particle update, and FMPM's strain passes from the grid momenta.
        assert_eq!(loops_per_step(fmpm(2), UsavgPlus), 3);
        assert_eq!(loops_per_step(fmpm(2), UsavgMinus), 2);
        assert_eq!(loops_per_step(fmpm(2), Usf), 2);
        assert_eq!(loops_per_step(fmpm(2), UslPlus), 2);
        assert_eq!(loops_per_step(fmpm(2), UslMinus), 1);
        assert_eq!(loops_per_step(xpic(2), UsavgPlus), 1);
        // 2D uGIMP: FMPM(2) with USAVG+ (3 passes) keeps the particles, FMPM(3) (6) does not.
        assert!(!pays(2, 3, fmpm(2), UsavgPlus));
        assert!(pays(2, 3, fmpm(3), UsavgPlus));
        assert!(pays(2, 3, fmpm(3), Usf));
        assert!(!pays(2, 3, xpic(4), UsavgPlus));
        assert!(pays(2, 3, xpic(5), UsavgPlus));
        assert!(!pays(2, 4, fmpm(4), UsavgPlus));
        assert!(pays(2, 4, fmpm(5), UsavgPlus));
        assert!(!pays(3, 3, fmpm(8), UsavgPlus));
        assert!(!pays(2, 3, ParticleUpdate::Flip, UsavgPlus));
    }
}
