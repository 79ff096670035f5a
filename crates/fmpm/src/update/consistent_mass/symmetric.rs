//! The 3D products of the consistent mass loop, in symmetric form.
//!
//! A node keeps the upper half of its stencil ([`super::ConsistentMass`]); the 2D product
//! reads the lower half from the upper rows of the neighbours it couples with, stored a row or
//! two of nodes before. In 3D those neighbours lie up to W − 1 z-planes away, a plane is larger
//! than L2, and each lower row needs 2W − 1 of them: measured, that product took as long as the
//! particle pass it replaced. Here each node reads its own upper rows once, in rank order, and
//! uses every entry twice: M̃_ij Δv_j for its own q_i, and, off the centre row, M̃_ji Δv_i for
//! the q_j of the neighbour (M̃ is symmetric). The increments and sums are four lanes per node
//! (the fourth zero), one 256-bit value per nodal access, as in the particles' 3D loop.
//!
//! The transposed sums go to nodes ahead, so the nodes run in slabs of z-planes ([`Slabs`]):
//! the slabs of one parity write to disjoint nodes and run in parallel, and a node's sums
//! arrive in the same order for any thread count.

use super::{center_row, stencil_rows, upper_rows, StencilRow, PRODUCT_AHEAD};
use crate::dim::D3;
use crate::lanes::F64x4;
use crate::prefetch::prefetch;
use crate::scatter::Disjoint;
use rayon::prelude::*;
use std::ops::Range;

/// The active nodes of a step in slabs of whole z-planes.
///
/// A node's products write to the nodes of its upper stencil's rows off the centre row, from
/// the offset (−(W − 1), 1, 0) to (W − 1, W − 1, W − 1) (offsets that wrap around a grid line
/// land on entries no window wrote: zero, but still written). A slab is thick enough that
/// those writes from two slabs of the same parity never meet ([`Slabs::planes`]). The
/// partition depends on the grid alone, never on the thread count.
#[derive(Debug, Clone, Default)]
pub(super) struct Slabs {
    /// (first node, end, rank of the first): the active runs, split where a slab ends.
    runs: Vec<(u32, u32, u32)>,
    /// Ranges of `runs`, one per slab that holds active nodes: even slabs, then odd ones.
    by_parity: [Vec<Range<usize>>; 2],
}

impl Slabs {
    /// Slab thickness in z-planes for windows of `width` nodes on a grid with node strides
    /// `sy` and `sz`: more nodes than the span of one node's writes, from the farthest below
    /// to the farthest above it, so that a slab's writes and those of the slab two further
    /// up (or down) cannot meet.
    fn planes(width: usize, sy: usize, sz: usize) -> usize {
        let w = width - 1;
        let above = w * (1 + sy + sz);
        let below = (w + w * sy).saturating_sub(sz).max(w.saturating_sub(sy));
        (above + below) / sz + 1
    }

    /// Rebuilds the slabs from the step's active runs and the ranks of their first nodes, for
    /// windows of `width` nodes on a grid with node strides `sy` and `sz`.
    pub(super) fn rebuild(
        &mut self,
        runs: &[(u32, u32)],
        run_rank: &[u32],
        width: usize,
        [sy, sz]: [usize; 2],
    ) {
        let slab_nodes = sz * Self::planes(width, sy, sz);
        self.runs.clear();
        for (&(first, end), &rank) in runs.iter().zip(run_rank) {
            let (first, end) = (first as usize, end as usize);
            let mut start = first;
            while start < end {
                let stop = end.min((start / slab_nodes + 1) * slab_nodes);
                let start_rank = rank as usize + (start - first);
                self.runs
                    .push((start as u32, stop as u32, start_rank as u32));
                start = stop;
            }
        }
        let slab = |run: &(u32, u32, u32)| run.0 as usize / slab_nodes;
        for list in &mut self.by_parity {
            list.clear();
        }
        let mut begin = 0;
        for k in 1..=self.runs.len() {
            if k == self.runs.len() || slab(&self.runs[k]) != slab(&self.runs[begin]) {
                self.by_parity[slab(&self.runs[begin]) % 2].push(begin..k);
                begin = k;
            }
        }
    }
}

/// The loop's padded fields in 3D, node i at `halo + i`, zero off the active nodes between
/// loops: the increment and the products' sums.
#[derive(Debug, Clone, Default)]
pub(super) struct FourLaneFields {
    pub increment: Vec<[f64; 4]>,
    pub q: Vec<[f64; 4]>,
}

impl FourLaneFields {
    /// Zeroed fields for `len` padded nodes.
    pub(super) fn new(len: usize) -> Self {
        FourLaneFields {
            increment: vec![[0.0; 4]; len],
            q: vec![[0.0; 4]; len],
        }
    }

    /// Bytes held.
    pub(super) fn memory_bytes(&self) -> usize {
        2 * std::mem::size_of_val(&self.q[..])
    }

    /// True when every field is zero, as between loops.
    #[cfg(test)]
    pub(super) fn is_zero(&self) -> bool {
        [&self.increment, &self.q]
            .into_iter()
            .flatten()
            .all(|v| *v == [0.0; 4])
    }
}

/// One order's q = M̃ Δv over the active nodes.
pub(super) struct SymmetricProducts<'a> {
    /// The upper halves of the stencils, by rank.
    pub upper: &'a [StencilRow],
    /// Node strides along y and z.
    pub stride: [usize; 2],
    pub halo: usize,
    /// Δv, padded.
    pub current: &'a [[f64; 4]],
}

impl SymmetricProducts<'_> {
    /// Adds M̃ Δv to `q` (padded as the increments, zero on entry), slab by slab.
    pub(super) fn add<const W: usize>(&self, slabs: &Slabs, q: &mut [[f64; 4]]) {
        assert_eq!(q.len(), self.current.len());
        let q = Disjoint::new(q);
        for parity in &slabs.by_parity {
            parity.par_iter().for_each(|slab| {
                let q = q.local();
                for &(first, end, rank) in &slabs.runs[slab.clone()] {
                    for (k, i) in (first as usize..end as usize).enumerate() {
                        // SAFETY: the slabs of one parity write to disjoint nodes (`Slabs`).
                        unsafe { self.node::<W>(i, rank as usize + k, &q) };
                    }
                }
            });
        }
    }

    /// Node `i` of rank `rank`: q_i += Σ_j M̃_ij Δv_j over its upper rows, and q_j += M̃_ij Δv_i
    /// for the entries off its centre row. Row r of the upper half starts at offset
    /// (−(W − 1), dy, dz), dy = r' mod (2W − 1) − (W − 1), dz = r' div (2W − 1) − (W − 1),
    /// r' = r + centre row; offsets that wrap around a grid line meet entries no window wrote,
    /// which are zero.
    ///
    /// # Safety
    /// No other thread touches the q of nodes in this node's slab or the next one.
    #[inline(always)]
    unsafe fn node<const W: usize>(&self, i: usize, rank: usize, q: &Disjoint<'_, [f64; 4]>) {
        let span = 2 * W - 1;
        let (rows, center, per_upper) = (
            stencil_rows::<D3>(W),
            center_row::<D3>(W),
            upper_rows::<D3>(W),
        );
        let [sy, sz] = self.stride;
        for r in 0..per_upper {
            prefetch(self.upper, (rank + PRODUCT_AHEAD) * per_upper + r);
        }
        let own = &self.upper[rank * per_upper..][..per_upper];
        let corner = self.halo + i - (W - 1) * (1 + sy + sz);
        let dv = F64x4::from_array(self.current[self.halo + i]);
        let mut q_i = F64x4::splat(0.0);
        for r in center..rows {
            let first = corner + (r % span) * sy + (r / span) * sz;
            let coefficients = &own[r - center].0[..span];
            let neighbours = &self.current[first..first + span];
            let mut along = F64x4::splat(0.0);
            for (&c, &v) in coefficients.iter().zip(neighbours) {
                along = along.add_product(F64x4::splat(c), F64x4::from_array(v));
            }
            q_i = q_i + along;
            if r > center {
                for (ox, &c) in coefficients.iter().enumerate() {
                    // SAFETY: inside the padded field (the slice above is), and in this slab
                    // or the next (the caller's contract).
                    let q_j = unsafe { q.get(first + ox) };
                    *q_j = F64x4::from_array(*q_j)
                        .add_product(F64x4::splat(c), dv)
                        .to_array();
                }
            }
        }
        // SAFETY: as above.
        let q_own = unsafe { q.get(self.halo + i) };
        *q_own = (F64x4::from_array(*q_own) + q_i).to_array();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Node `i`'s writes in the products: the rows off the centre of its upper stencil.
    fn writes(i: usize, width: usize, [sy, sz]: [usize; 2]) -> Vec<usize> {
        let (w, span) = (width as isize - 1, 2 * width as isize - 1);
        let (rows, center) = (span * span, (span * span - 1) / 2);
        let mut out = Vec::new();
        for r in center + 1..rows {
            let (dy, dz) = (r % span - w, r / span - w);
            for dx in -w..=w {
                out.push((i as isize + dx + dy * sy as isize + dz * sz as isize) as usize);
            }
        }
        out
    }

    /// On grids from flat to deep, with runs that cross slab boundaries: every active node is
    /// in exactly one slab run, with its rank; each slab is listed once under its parity; and
    /// no node is written by two slabs of the same parity.
    #[test]
    fn slabs_cover_the_active_nodes_and_slabs_of_a_parity_write_apart() {
        for (width, [nx, ny, nz]) in [(3, [9, 7, 12]), (2, [5, 3, 10]), (4, [6, 3, 20])] {
            let stride = [nx, nx * ny];
            let n = nx * ny * nz;
            let halo = (width - 1) * (1 + stride[0] + stride[1]);
            let runs: Vec<(u32, u32)> = [(halo, halo + 4), (halo + 6, n - halo - 3)]
                .iter()
                .map(|&(a, b)| (a as u32, b as u32))
                .collect();
            let run_rank = vec![0, 4];
            let mut slabs = Slabs::default();
            slabs.rebuild(&runs, &run_rank, width, stride);
            let listed: Vec<(usize, usize)> = slabs
                .runs
                .iter()
                .flat_map(|&(f, e, r)| (f..e).map(move |i| (i as usize, (r + i - f) as usize)))
                .collect();
            let expected: Vec<(usize, usize)> = runs
                .iter()
                .zip(&run_rank)
                .flat_map(|(&(f, e), &r)| (f..e).map(move |i| (i as usize, (r + i - f) as usize)))
                .collect();
            assert_eq!(listed, expected);
            let slab_nodes = stride[1] * Slabs::planes(width, stride[0], stride[1]);
            let slab_of = |i: u32| i as usize / slab_nodes;
            let mut seen = Vec::new();
            for (parity, list) in slabs.by_parity.iter().enumerate() {
                let mut written = std::collections::HashMap::new();
                for range in list {
                    let slab = slab_of(slabs.runs[range.start].0);
                    assert_eq!(slab % 2, parity);
                    seen.push(slab);
                    for &(f, e, _) in &slabs.runs[range.clone()] {
                        assert!(slab_of(f) == slab && slab_of(e - 1) == slab);
                        for i in f as usize..e as usize {
                            for j in writes(i, width, stride) {
                                let by = *written.entry(j).or_insert(slab);
                                assert_eq!(by, slab, "node {j} written by slabs {by} and {slab}");
                            }
                        }
                    }
                }
            }
            seen.sort_unstable();
            let mut slabs_with_nodes: Vec<usize> =
                slabs.runs.iter().map(|&(f, _, _)| slab_of(f)).collect();
            slabs_with_nodes.dedup();
            assert_eq!(seen, slabs_with_nodes);
            assert!(seen.len() >= 3, "{width}: too few slabs to test");
        }
    }
}
