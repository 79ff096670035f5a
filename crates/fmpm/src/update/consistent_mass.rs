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
//! offsets) of the 2W − 1 values of the x offsets. M̃ is symmetric, so a node keeps only the
//! upper half of its stencil, the rows of the offsets at or after (0, 0) in (z, y) order, each
//! in one 64-byte [`StencilRow`] that the assembly updates whole. In 2D the product reads a
//! lower row's entries from the upper rows of the neighbours they couple with (M̃_ij = M̃_ji),
//! stored a row or two of nodes before and so still in cache; in 3D those neighbours lie up to
//! W − 1 z-planes away, so each node adds its upper entries' transposed products to its
//! neighbours instead ([`symmetric`]). Against whole stencils that takes a third of the
//! assembly's additions and 40% of the bytes the products stream. In exact arithmetic the
//! product equals the particles' form; in floating point its sums run in another order, so the
//! two agree to rounding (the tests hold them to 1e-12 relative), and each is deterministic for
//! any thread count: the assembly follows the scatter plan, and the products sum in an order
//! fixed by the grid.
//!
//! Where it pays: in 2D a uGIMP half stencil is 3 rows of 64 bytes, fewer bytes than the shape
//! rows of the ~4 particles per active node that a particle pass reads, and one product costs
//! about a third of a particle pass; the assembly (54 products per particle, in 18 row
//! additions) about two. In 3D a uGIMP half stencil is 13 rows (832 bytes per node); measured
//! on the benchmark case (`docs/performance.md`, "What an FMPM order costs"), the assembly
//! costs 2.5 to 3.6 particle passes and a product 0.4 to 0.46 of one.

use super::full_mass::FourLaneOrders;
use crate::bcs::GridBcs;
use crate::dim::{axpy, Dim};
use crate::grid::{NodalFields, RUNS_PER_TASK};
use crate::lanes::{F64x8, Lanes};
use crate::model::{ParticleUpdate, StrainUpdate};
use crate::prefetch::prefetch;
use crate::scatter::{Disjoint, ScatterPlan};
use crate::shape::{with_window_width, Lines, ShapeBuffers, ShapeReads};
use rayon::prelude::*;
use symmetric::{FourLaneFields, Slabs, SymmetricProducts};

mod symmetric;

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
/// From the benchmark cases (`docs/performance-history.md`, side by side): in 2D with uGIMP
/// 4 passes pay (FMPM(3), USAVG+: 6 passes, −10% a step) and 3 do not (FMPM(2): break-even
/// since the products prefetch their rows, +7.5% before); with B2GIMP's 4-node windows 6 pay
/// (FMPM(3): −8%; +15% before the prefetch) and 3 do not (FMPM(2): +3%). In 3D with windows
/// of up to 3 nodes 9 pay (FMPM(4): −7% a step in the VM's fast phases, −15% in its slow
/// ones) and 6 do not in every phase (FMPM(3): +3% and −7%); 4-node windows in 3D were not
/// measured.
pub(crate) fn pays(
    dims: usize,
    width: usize,
    update: ParticleUpdate,
    strain_update: StrainUpdate,
) -> bool {
    let passes = loops_per_step(update, strain_update) * update.order().saturating_sub(1);
    match (dims, width) {
        (2, ..=3) => passes >= 4,
        (2, _) => passes >= 6,
        (3, ..=3) => passes >= 9,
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

/// Rows of the upper half of a stencil: those of the offsets at or after (0, 0) in (z, y)
/// order, from row [`center_row`] on.
const fn upper_rows<D: Dim>(width: usize) -> usize {
    stencil_rows::<D>(width) - center_row::<D>(width)
}

/// The stencil row of offset (0, 0): the rows before it are the lower half.
const fn center_row<D: Dim>(width: usize) -> usize {
    (stencil_rows::<D>(width) - 1) / 2
}

/// Stencil rows zeroed per parallel task (256 kB).
const ZERO_CHUNK: usize = 4096;

/// Ranks reset per parallel task (256 kB).
const RANK_CHUNK: usize = 65536;

/// One stencil row as the assembly sums it: the values of the x offsets −(W − 1)..=W − 1 at
/// one y (and z) offset, 2W − 1 ≤ 7 of them, in one aligned cache line that it updates whole.
#[derive(Debug, Clone, Copy, Default)]
#[repr(C, align(64))]
struct StencilRow([f64; 8]);

/// How many nodes ahead each order's product asks for the stencil rows it reads: the node's
/// own upper rows, and the rows of the neighbours below that hold its lower half. The matrix
/// is larger than L2, and without the hints the loads waited on both streams: with them,
/// each product about a quarter faster and the 2D uGIMP FMPM(4) step −10% (8 nodes ahead
/// and the neighbours' rows alone: −2%; 32 as 16; the increments prefetched too: slower).
const PRODUCT_AHEAD: usize = 16;

/// How many nodes past a window line the assembly prefetches stencil rows.
const ROWS_AHEAD_NODES: usize = 2;

/// The consistent mass matrix of one step on separable windows, and the padded increments
/// its products read.
#[derive(Debug, Clone)]
pub struct ConsistentMass<D: Dim> {
    /// Window width W.
    width: usize,
    /// Node strides along y and z (x is 1; z is 0 in 2D).
    stride: [usize; 2],
    /// Rank of each active node among the active nodes, its stencil's place, node i at
    /// `halo + i`; every other node and the padding hold the rank one past the last, whose
    /// upper rows are zero.
    rank: Vec<u32>,
    /// Rank of the first node of each active run.
    run_rank: Vec<u32>,
    /// The upper halves of the stencils as assembled, [`upper_rows`] per active node, in rank
    /// order.
    upper: Vec<StencilRow>,
    /// Nodes of padding before and after the increments: the farthest stencil offset.
    halo: usize,
    /// The current and the next increment, node i at `halo + i`, zero off the active nodes
    /// (2D; empty in 3D).
    padded: [Vec<D::Vector>; 2],
    /// 3D: the increments and the products' sums, four lanes per node, padded likewise.
    four_lane: FourLaneFields,
    /// 3D: the active runs in slabs of z-planes, for the products' symmetric form.
    slabs: Slabs,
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
            rank: vec![0; nodes + 2 * halo],
            run_rank: Vec::new(),
            upper: Vec::new(),
            halo,
            padded: std::array::from_fn(|_| {
                let len = if D::N == 3 { 0 } else { nodes + 2 * halo };
                vec![D::Vector::default(); len]
            }),
            four_lane: if D::N == 3 {
                FourLaneFields::new(nodes + 2 * halo)
            } else {
                FourLaneFields::default()
            },
            slabs: Slabs::default(),
            assembled: false,
        }
    }

    /// Bytes held.
    pub fn memory_bytes(&self) -> usize {
        std::mem::size_of_val(&self.rank[..])
            + self.upper.capacity() * size_of::<StencilRow>()
            + 2 * std::mem::size_of_val(&self.padded[0][..])
            + self.four_lane.memory_bytes()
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
        // Every other node, and the padding, points at the zero stencil after the last.
        self.rank
            .par_chunks_mut(RANK_CHUNK)
            .for_each(|ranks| ranks.fill(count));
        let rank = Disjoint::new(&mut self.rank[self.halo..]);
        runs.par_iter()
            .zip(&self.run_rank)
            .with_min_len(RUNS_PER_TASK)
            .for_each(|(&(first, end), &first_rank)| {
                for (k, i) in (first..end).enumerate() {
                    // SAFETY: the runs are disjoint and inside the grid (`ActiveRuns`).
                    unsafe { *rank.get(i as usize) = first_rank + k as u32 };
                }
            });
        let len = (count as usize + 1) * upper_rows::<D>(self.width);
        if self.upper.len() < len {
            self.upper.resize(len, StencilRow::default());
        }
        self.upper[..len]
            .par_chunks_mut(ZERO_CHUNK)
            .for_each(|rows| rows.fill(StencilRow::default()));
        let rows = Disjoint::new(&mut self.upper);
        let ahead = |p| {
            shapes.prefetch(p, ShapeReads::Weights);
            prefetch(particle_mass, p);
        };
        let (rank, stride) = (&self.rank[self.halo..], self.stride);
        with_window_width!(self.width, W => plan.for_each_prefetching(ahead, |p| {
            add_particle::<D, W>(&lines, p, particle_mass[p], rank, stride, &rows)
        }));
        if D::N == 3 {
            self.slabs
                .rebuild(runs, &self.run_rank, self.width, self.stride);
        }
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
        if D::N == 3 {
            let (fields, slabs, width) = (&mut self.four_lane, &self.slabs, self.width);
            let orders = FourLaneOrders {
                increment: &mut fields.increment,
                correction: &mut fields.q,
                offset: self.halo,
            };
            let (upper, stride, halo) = (&self.upper[..], self.stride, self.halo);
            return orders.run(order, nodes, bcs, total, increment, reaction_dt, |dv, q| {
                let products = SymmetricProducts {
                    upper,
                    stride,
                    halo,
                    current: dv,
                };
                with_window_width!(width, W => products.add::<W>(slabs, q));
            });
        }
        let (h, n) = (self.halo, nodes.mass.len());
        let runs = &nodes.active_runs;
        runs.update(&mut self.padded[0][h..h + n], |i, dv| *dv = increment[i]);
        for order_k in 2..=order {
            let [current, next] = &mut self.padded;
            let pass = OrderPass {
                upper: &self.upper,
                rank: &self.rank,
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
// The window indices also place each product in its stencil row.
#[allow(clippy::needless_range_loop)]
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
    let (per_node, center) = (upper_rows::<D>(W), center_row::<D>(W));
    let window = lines.window(p);
    let (sx, sy) = (window.axis::<W>(0), window.axis::<W>(1));
    let sz = if D::N == 3 {
        window.axis::<W>(2 % D::N)
    } else {
        &[1.0; W]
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
    let sx4: [f64; 4] = std::array::from_fn(|c| if c < W { sx[c] } else { 0.0 });
    let outer: [F64x8; W] =
        std::array::from_fn(|c| F64x8::splat(sx[c]) * F64x8::placed(&sx4, W - 1 - c));
    for za in window.z.clone() {
        for ya in window.y.clone() {
            let first_a = window.base + ya * stride[0] + za * stride[1];
            let rank_c0 = rank[first_a + c0] as usize;
            let node_rows: [usize; W] = std::array::from_fn(|c| (rank_c0 + shift[c]) * per_node);
            // The particles after this one reach the rows of the nodes beyond this line, which
            // no particle has touched since they were zeroed (the matrix is larger than L2).
            let rows_ahead = (rank_c0 + W - 1 + ROWS_AHEAD_NODES) * per_node;
            for r in 0..per_node {
                rows.prefetch(rows_ahead + r);
            }
            let weight_a = m_p * (sy[ya] * sz[za]);
            // The upper half only: offsets (dy, dz) at or after (0, 0) in (z, y) order.
            for zb in za..window.z.end {
                let y_first = if zb == za { ya } else { window.y.start };
                for yb in y_first..window.y.end {
                    let coefficient = F64x8::splat(weight_a * (sy[yb] * sz[zb]));
                    let mut offset_row = yb + W - 1 - ya;
                    if D::N == 3 {
                        offset_row += (zb + W - 1 - za) * span;
                    }
                    let upper_row = offset_row - center;
                    for c in 0..W {
                        // SAFETY: the plan keeps concurrently visited particles node-disjoint,
                        // and the row belongs to a node of this window.
                        let row = unsafe { rows.get(node_rows[c] + upper_row) };
                        (F64x8::from_array(row.0) + coefficient * outer[c]).store(&mut row.0);
                    }
                }
            }
        }
    }
}

/// One order of the loop over the active nodes.
struct OrderPass<'a, D: Dim> {
    /// The upper halves of the stencils.
    upper: &'a [StencilRow],
    /// The padded ranks.
    rank: &'a [u32],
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

    /// The pass at node `i` of rank `rank`. The stencil's upper rows are the node's own; an
    /// entry of a lower row, offset d to node j = i + d, is M̃_ij = M̃_ji, node j's upper entry
    /// at offset −d (row R − 1 − r, lane 2W − 2 − l). Where j is inactive or beyond the grid
    /// its rank is the zero stencil's; offsets that wrap around a grid line land on entries no
    /// window wrote, which are zero too.
    #[inline(always)]
    fn node<const W: usize>(
        &self,
        i: usize,
        rank: usize,
        next: &mut D::Vector,
        total: &mut D::Vector,
    ) {
        let span = 2 * W - 1;
        let (rows, center, per_upper) =
            (stencil_rows::<D>(W), center_row::<D>(W), upper_rows::<D>(W));
        let [sy, sz] = self.stride;
        let dv = self.current[self.halo + i];
        if self.add_previous {
            axpy::<D>(total, 1.0, &dv);
        }
        let own = &self.upper[rank * per_upper..][..per_upper];
        // Node i sits at halo + i in the increments and the ranks; row r starts at offset
        // (−(W − 1), dy, dz), dy = r mod span − (W − 1), dz = r div span − (W − 1).
        let corner = self.halo + i - (W - 1) * (1 + sy + sz);
        let row_start = |r: usize| {
            let (oy, oz) = if D::N == 3 {
                (r % span, r / span)
            } else {
                (r, 0)
            };
            corner + oy * sy + oz * sz
        };
        // Each row is summed on its own, then added to q: independent chains instead of one
        // long one.
        let mut q = D::Vector::default();
        for r in 0..center {
            let first = row_start(r);
            let (neighbours, ranks) = (&self.current[first..first + span], &self.rank[first..]);
            let opposite = rows - 1 - r - center;
            let ahead = ranks[span - 1] as usize + PRODUCT_AHEAD;
            prefetch(self.upper, ahead * per_upper + opposite);
            let mut along = D::Vector::default();
            for ox in 0..span {
                let coefficient = self.upper[ranks[ox] as usize * per_upper + opposite].0;
                axpy::<D>(&mut along, coefficient[span - 1 - ox], &neighbours[ox]);
            }
            axpy::<D>(&mut q, 1.0, &along);
        }
        for r in 0..per_upper {
            prefetch(self.upper, (rank + PRODUCT_AHEAD) * per_upper + r);
        }
        for r in center..rows {
            let first = row_start(r);
            let coefficients = &own[r - center].0;
            let neighbours = &self.current[first..first + span];
            let mut along = D::Vector::default();
            for ox in 0..span {
                axpy::<D>(&mut along, coefficients[ox], &neighbours[ox]);
            }
            axpy::<D>(&mut q, 1.0, &along);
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
            assert!(m.four_lane.is_zero());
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
        // Node i keeps the offsets dy = 0, 1, 2 (rows 0..3, lanes dx + 2); M̃ is symmetric.
        let upper = |i: usize| &m.upper[m.rank[m.halo + i] as usize * 3..][..3];
        let entry = |i: usize, j: usize| {
            let dx = (j % sy) as isize - (i % sy) as isize;
            let dy = (j / sy) as isize - (i / sy) as isize;
            let (node, dx, dy) = if dy >= 0 { (i, dx, dy) } else { (j, -dx, -dy) };
            upper(node)[dy as usize].0[(dx + 2) as usize]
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
            let (x, y) = ((i % sy) as isize, (i / sy) as isize);
            let rows = (n / sy) as isize;
            let row_sum: f64 = (-2..=2)
                .flat_map(|dy| (-2..=2).map(move |dx| (x + dx, y + dy)))
                .filter(|&(x, y)| (0..sy as isize).contains(&x) && (0..rows).contains(&y))
                .map(|(x, y)| entry(i, (y * sy as isize + x) as usize))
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
        assert!(!pays(2, 4, fmpm(2), UsavgPlus));
        assert!(pays(2, 4, fmpm(3), UsavgPlus));
        assert!(!pays(2, 4, xpic(6), UsavgPlus));
        assert!(pays(2, 4, xpic(7), UsavgPlus));
        // 3D uGIMP: from FMPM(4) (9 passes); 4-node windows keep the particles.
        assert!(!pays(3, 3, fmpm(3), UsavgPlus));
        assert!(pays(3, 3, fmpm(4), UsavgPlus));
        assert!(!pays(3, 3, fmpm(4), UsavgMinus));
        assert!(!pays(3, 4, fmpm(8), UsavgPlus));
        assert!(!pays(2, 3, ParticleUpdate::Flip, UsavgPlus));
    }
}
