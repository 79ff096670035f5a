//! The structured orthogonal background grid, regular or tartan, and its nodal fields.
//!
//! **Regular grid** (spec `nairnmpm-behaviour.md` §2): per axis, a `cellsize` rounds the maximum
//! up to a whole cell; then one extra cell is always added on each side, and node i sits at
//! x_i = min + i·h. **Tartan grid** (`nairnmpm-behaviour-cpdi-axisym-tartan.md` §2, built in
//! [`tartan`]): per axis, equal cells inside areas of interest and growing cells between and
//! outside them, then the border and the one padding cell; node coordinates are stored per axis.
//!
//! Nodes and cells are numbered with x fastest (0-based here; archives add 1). Cells in the
//! outermost ring are "edge" cells: a particle that enters one has left the grid. The cell of a
//! point is half-open, x_i ≤ x < x_{i+1}, the last cell also taking its upper node: by C
//! truncation of (x − min)/h on a regular grid, by a bucket index on a tartan grid
//! ([`tartan::AxisLookup`]).

pub mod tartan;

use crate::dim::Dim;
use crate::error::ModelError;
use crate::model::{AxisCells, CellGrowth, GridSpec};
use crate::scatter::Disjoint;
use rayon::prelude::*;
use tartan::{AxisInput, AxisLookup, Growth, GOLDEN_RATIO};

const NAMES: [&str; 3] = ["Horiz (x)", "Vert (y)", "Depth (z)"];

/// Geometry of the padded grid.
#[derive(Debug, Clone)]
pub struct RegularGrid<D: Dim> {
    /// Lower corner of the padded grid.
    pub min: D::Vector,
    /// Upper corner of the padded grid.
    pub max: D::Vector,
    /// Cell size per axis (length); on a tartan grid the smallest cell on each axis.
    pub h: D::Vector,
    /// 1/h per axis, so that the shape functions multiply instead of dividing.
    pub inv_h: D::Vector,
    /// Cells per axis, border included.
    pub cells: D::Index,
    /// Lower corner the user gave (before padding); `min`/`max` keywords refer to it. On a
    /// tartan grid: the object limits.
    pub user_min: D::Vector,
    /// Upper corner the user gave, after rounding to whole cells.
    pub user_max: D::Vector,
    /// Node stride per axis: 1, Nx+1, (Nx+1)(Ny+1).
    pub node_stride: D::Index,
    /// Cell stride per axis: 1, Nx, Nx·Ny.
    pub cell_stride: D::Index,
    /// 1/cell stride per axis, for decoding cell numbers without integer divisions.
    inv_cell_stride: [f64; 3],
    /// Node coordinates along each axis (`cells[a] + 1` of them; min + i·h on a regular grid).
    pub axis_nodes: [Vec<f64>; 3],
    /// What only a tartan grid has; `None` on a regular grid.
    pub tartan: Option<TartanAxes>,
}

/// The parts of a tartan grid a regular grid does not need.
#[derive(Debug, Clone, Default)]
pub struct TartanAxes {
    /// Element lookup per axis.
    pub lookup: [AxisLookup; 3],
    /// Divide the z gradient of tartan GIMP by the cell's y size, as NairnMPM 19 does (spec §2.8,
    /// "3D defect"); false divides by the z size. Set from
    /// [`MethodOptions::tartan_z_gradient_uses_y_size`](crate::model::MethodOptions).
    pub z_gradient_uses_y_size: bool,
}

impl<D: Dim> RegularGrid<D> {
    /// Builds the padded grid from the user's specification.
    pub fn new(spec: &GridSpec) -> Result<Self, ModelError> {
        if spec.axes.len() != D::N {
            return Err(ModelError::invalid(
                "Grid",
                format!(
                    "{} axes given, the analysis needs {}",
                    spec.axes.len(),
                    D::N
                ),
            ));
        }
        let mut g = RegularGrid::<D> {
            min: Default::default(),
            max: Default::default(),
            h: Default::default(),
            inv_h: Default::default(),
            cells: Default::default(),
            user_min: Default::default(),
            user_max: Default::default(),
            node_stride: Default::default(),
            cell_stride: Default::default(),
            inv_cell_stride: [1.0; 3],
            axis_nodes: Default::default(),
            tartan: None,
        };
        for (a, axis) in spec.axes.iter().enumerate() {
            if !axis.min.is_finite() || !axis.max.is_finite() || axis.max <= axis.min {
                return Err(ModelError::invalid(
                    format!("Grid {}", NAMES[a]),
                    format!("limits {}..{}: expected min < max", axis.min, axis.max),
                ));
            }
        }
        if spec.is_tartan() {
            g.build_tartan(spec)?;
        } else {
            g.build_regular(spec)?;
        }
        let (mut ns, mut cs) = (1usize, 1usize);
        for a in 0..D::N {
            g.inv_h[a] = 1.0 / g.h[a];
            g.node_stride[a] = ns;
            g.cell_stride[a] = cs;
            g.inv_cell_stride[a] = 1.0 / cs as f64;
            ns *= g.cells[a] + 1;
            cs *= g.cells[a];
        }
        Ok(g)
    }

    fn build_regular(&mut self, spec: &GridSpec) -> Result<(), ModelError> {
        let g = self;
        for (a, axis) in spec.axes.iter().enumerate() {
            let (min, mut max) = (axis.min, axis.max);
            let n = match axis.cells {
                AxisCells::Count(n) if n > 0 => n,
                AxisCells::Size(c) if c > 0.0 && c.is_finite() => {
                    let mut n = ((max - min) / c).trunc() as usize;
                    if min + n as f64 * c < max {
                        max = min + n as f64 * c + c;
                        n += 1;
                    }
                    n
                }
                other => {
                    return Err(ModelError::invalid(
                        format!("Grid {}", NAMES[a]),
                        format!("{other:?}: expected a positive cell count or size"),
                    ))
                }
            };
            let h = (max - min) / n as f64;
            g.user_min[a] = min;
            g.user_max[a] = max;
            g.min[a] = min - h;
            g.max[a] = max + h;
            g.cells[a] = n + 2;
            g.h[a] = (g.max[a] - g.min[a]) / g.cells[a] as f64;
            g.axis_nodes[a] = (0..=g.cells[a])
                .map(|i| g.min[a] + i as f64 * g.h[a])
                .collect();
        }
        Ok(())
    }

    fn build_tartan(&mut self, spec: &GridSpec) -> Result<(), ModelError> {
        const AXIS: [&str; 3] = ["x", "y", "z"];
        for (k, aoi) in spec.areas.iter().enumerate() {
            if aoi.axes.len() != D::N {
                return Err(ModelError::invalid(
                    format!("AreaOfInterest {}", k + 1),
                    format!(
                        "{} ranges given, the analysis needs {}",
                        aoi.axes.len(),
                        D::N
                    ),
                ));
            }
            for (a, r) in aoi.axes.iter().enumerate() {
                let axis = &spec.axes[a];
                let ok = r.start.is_finite()
                    && r.end.is_finite()
                    && r.start >= axis.min
                    && r.end <= axis.max
                    && r.end > r.start
                    && r.cells >= 1;
                if !ok {
                    return Err(ModelError::invalid(
                        format!("AreaOfInterest {} ({})", k + 1, AXIS[a]),
                        format!(
                            "{}1 = {}, {}2 = {}, n{} = {}: expected {}min ({}) ≤ {}1 < {}2 ≤ \
                             {}max ({}) and at least one cell",
                            AXIS[a],
                            r.start,
                            AXIS[a],
                            r.end,
                            AXIS[a],
                            r.cells,
                            AXIS[a],
                            axis.min,
                            AXIS[a],
                            AXIS[a],
                            AXIS[a],
                            axis.max
                        ),
                    ));
                }
            }
        }
        let x_ratio = spec.axes[0]
            .ratio
            .filter(|r| *r > 1.0 && r.is_finite())
            .unwrap_or(GOLDEN_RATIO);
        let x_style = spec.axes[0].style.unwrap_or(CellGrowth::Geometric);
        let mut lookup: [AxisLookup; 3] = Default::default();
        for (a, axis) in spec.axes.iter().enumerate() {
            let growth = Growth {
                ratio: axis
                    .ratio
                    .filter(|r| *r > 1.0 && r.is_finite())
                    .unwrap_or(x_ratio),
                style: axis.style.unwrap_or(x_style),
            };
            let ranges: Vec<(f64, f64, usize)> = spec
                .areas
                .iter()
                .map(|aoi| (aoi.axes[a].start, aoi.axes[a].end, aoi.axes[a].cells))
                .collect();
            let x = tartan::axis_nodes(&AxisInput {
                name: AXIS[a],
                l0: axis.min,
                l1: axis.max,
                growth,
                ranges: &ranges,
                border: (spec.border.min[a], spec.border.max[a]),
                merge_allowed: a + 1 == D::N,
            })?;
            self.user_min[a] = axis.min;
            self.user_max[a] = axis.max;
            self.min[a] = x[0];
            self.max[a] = x[x.len() - 1];
            self.cells[a] = x.len() - 1;
            self.h[a] = x
                .windows(2)
                .map(|w| w[1] - w[0])
                .fold(f64::INFINITY, f64::min);
            lookup[a] = AxisLookup::new(&x);
            self.axis_nodes[a] = x;
        }
        self.tartan = Some(TartanAxes {
            lookup,
            z_gradient_uses_y_size: true,
        });
        Ok(())
    }

    /// True for a tartan grid (unequal cells).
    #[inline(always)]
    pub fn is_tartan(&self) -> bool {
        self.tartan.is_some()
    }

    /// Number of nodes.
    pub fn node_count(&self) -> usize {
        (0..D::N).map(|a| self.cells[a] + 1).product()
    }

    /// Number of cells.
    pub fn cell_count(&self) -> usize {
        (0..D::N).map(|a| self.cells[a]).product()
    }

    /// Smallest cell side of the whole padded grid (spec §5.1; tartan §2.5).
    pub fn min_cell_size(&self) -> f64 {
        (0..D::N).map(|a| self.h[a]).fold(f64::INFINITY, f64::min)
    }

    /// Node number of per-axis node indices.
    #[inline(always)]
    pub fn node_number(&self, idx: &D::Index) -> usize {
        (0..D::N).map(|a| idx[a] * self.node_stride[a]).sum()
    }

    /// Per-axis node indices of a node number.
    pub fn node_indices(&self, mut node: usize) -> D::Index {
        let mut idx = D::Index::default();
        for a in 0..D::N {
            idx[a] = node % (self.cells[a] + 1);
            node /= self.cells[a] + 1;
        }
        idx
    }

    /// Position of a node.
    pub fn node_position(&self, node: usize) -> D::Vector {
        let idx = self.node_indices(node);
        let mut x = D::Vector::default();
        for a in 0..D::N {
            x[a] = self.axis_nodes[a][idx[a]];
        }
        x
    }

    /// Cell number of per-axis cell indices.
    #[inline(always)]
    pub fn cell_number(&self, idx: &D::Index) -> usize {
        (0..D::N).map(|a| idx[a] * self.cell_stride[a]).sum()
    }

    /// Per-axis indices of a cell number.
    ///
    /// Each index is the quotient by the axis's cell stride, taken as (rest + ½)·(1/stride)
    /// truncated: that product lies at least ½/stride from an integer, far beyond its rounding
    /// error for any cell number below 2^50, so it is exact, and it spares the step two or
    /// three integer divisions per particle (the scatter plan decodes every particle's cell
    /// every step).
    #[inline]
    pub fn cell_indices(&self, cell: usize) -> D::Index {
        debug_assert!(cell < self.cell_stride[D::N - 1] * self.cells[D::N - 1]);
        let mut idx = D::Index::default();
        let mut rest = cell;
        for a in (1..D::N).rev() {
            let q = ((rest as f64 + 0.5) * self.inv_cell_stride[a]) as usize;
            idx[a] = q;
            rest -= q * self.cell_stride[a];
        }
        idx[0] = rest;
        idx
    }

    /// The cell holding a point, or `None` outside the padded grid. Half-open per cell; a
    /// point exactly on the upper limit is in the last cell.
    #[inline]
    pub fn cell_of(&self, x: &D::Vector) -> Option<D::Index> {
        match &self.tartan {
            None => self.regular_cell_of(x),
            Some(t) => {
                let mut idx = D::Index::default();
                for a in 0..D::N {
                    idx[a] = t.lookup[a].cell(&self.axis_nodes[a], x[a])?;
                }
                Some(idx)
            }
        }
    }

    /// [`cell_of`](Self::cell_of) on a regular grid: C truncation of (x − min)/h.
    #[inline(always)]
    pub fn regular_cell_of(&self, x: &D::Vector) -> Option<D::Index> {
        let mut idx = D::Index::default();
        for a in 0..D::N {
            let u = (x[a] - self.min[a]) / self.h[a];
            if !(u >= 0.0) || x[a] > self.max[a] {
                return None;
            }
            idx[a] = (u.trunc() as usize).min(self.cells[a] - 1);
        }
        Some(idx)
    }

    /// True for cells in the border ring.
    #[inline]
    pub fn is_edge_cell(&self, idx: &D::Index) -> bool {
        (0..D::N).any(|a| idx[a] == 0 || idx[a] + 1 == self.cells[a])
    }

    /// Coordinate of the lower-left node of a cell along each axis.
    #[inline(always)]
    pub fn cell_origin(&self, idx: &D::Index) -> D::Vector {
        let mut x = D::Vector::default();
        for a in 0..D::N {
            x[a] = self.axis_nodes[a][idx[a]];
        }
        x
    }

    /// Side of cell `i` along axis `a` (exactly `h[a]` on a regular grid).
    #[inline(always)]
    pub fn cell_size(&self, a: usize, i: usize) -> f64 {
        if self.tartan.is_some() {
            self.axis_nodes[a][i + 1] - self.axis_nodes[a][i]
        } else {
            self.h[a]
        }
    }

    /// True when a particle of half-size `half` in cell `idx` fits tartan GIMP (spec §2.8): on
    /// every axis it is no wider than its own cell and either neighbour. Always true on a
    /// regular grid. A relative tolerance of 1e-12 keeps round-off in equal cells from failing.
    pub fn particle_fits(&self, idx: &D::Index, half: &D::Vector) -> bool {
        if self.tartan.is_none() {
            return true;
        }
        (0..D::N).all(|a| {
            let i = idx[a];
            let width = 2.0 * half[a] * (1.0 - 1e-12);
            let own = self.cell_size(a, i);
            let left = if i > 0 { self.cell_size(a, i - 1) } else { own };
            let right = if i + 1 < self.cells[a] {
                self.cell_size(a, i + 1)
            } else {
                own
            };
            width <= own && width <= left && width <= right
        })
    }
}

/// The runs of consecutive active nodes, in node order, rebuilt after every mass
/// extrapolation.
///
/// Off these runs every nodal array holds zero: [`NodalFields::clear`] and
/// [`crate::simulation::NodalScratch::clear_on`] zero the previous step's runs, the scatters
/// add only +0 (zero weights) to nodes no particle includes, and the BCs act on active nodes
/// only. The element-wise nodal passes therefore visit the runs alone, which hold a fifth to
/// a third of the nodes of a grid around the bodies (the benchmark grids: 29% in 2D in 306
/// runs, 18% in 3D in 1,810).
#[derive(Debug, Clone, Default)]
pub struct ActiveRuns {
    /// First node and one past the last of each run.
    runs: Vec<(u32, u32)>,
}

impl ActiveRuns {
    /// The runs of `active`.
    pub fn rebuild(&mut self, active: &[bool]) {
        self.runs.clear();
        let mut i = 0;
        while let Some(start) = next_with(active, i, true) {
            let end = next_with(active, start, false).unwrap_or(active.len());
            self.runs.push((start as u32, end as u32));
            i = end;
        }
    }

    /// No runs (every node inactive).
    pub fn clear(&mut self) {
        self.runs.clear();
    }

    /// The active nodes, in order.
    pub fn nodes(&self) -> impl Iterator<Item = usize> + '_ {
        self.runs.iter().flat_map(|&(a, b)| a as usize..b as usize)
    }

    /// The runs, as first node and one past the last.
    pub fn runs(&self) -> &[(u32, u32)] {
        &self.runs
    }

    /// The runs, in parallel (a run on one thread).
    fn par_runs(&self) -> impl ParallelIterator<Item = std::ops::Range<usize>> + '_ {
        self.runs
            .par_iter()
            .with_min_len(RUNS_PER_TASK)
            .map(|&(a, b)| a as usize..b as usize)
    }

    /// True when every run lies within `len` nodes.
    fn within(&self, len: usize) -> bool {
        self.runs.last().is_none_or(|&(_, end)| end as usize <= len)
    }

    /// `f(i, &mut a[i])` for every active node i, in parallel.
    pub fn update<A: Send>(&self, a: &mut [A], f: impl Fn(usize, &mut A) + Sync) {
        assert!(self.within(a.len()));
        let a = Disjoint::new(a);
        self.par_runs().for_each(|run| {
            for i in run {
                // SAFETY: the runs are disjoint, in bounds (asserted), and each on one thread.
                f(i, unsafe { a.get(i) });
            }
        });
    }

    /// `f(i, &mut a[i], &mut b[i])` for every active node i, in parallel.
    pub fn update2<A: Send, B: Send>(
        &self,
        a: &mut [A],
        b: &mut [B],
        f: impl Fn(usize, &mut A, &mut B) + Sync,
    ) {
        assert!(self.within(a.len()) && self.within(b.len()));
        let (a, b) = (Disjoint::new(a), Disjoint::new(b));
        self.par_runs().for_each(|run| {
            for i in run {
                // SAFETY: as in `update`.
                unsafe { f(i, a.get(i), b.get(i)) };
            }
        });
    }

    /// `f(i, &mut a[i], &mut b[i], &mut c[i])` for every active node i, in parallel.
    pub fn update3<A: Send, B: Send, C: Send>(
        &self,
        a: &mut [A],
        b: &mut [B],
        c: &mut [C],
        f: impl Fn(usize, &mut A, &mut B, &mut C) + Sync,
    ) {
        assert!(self.within(a.len()) && self.within(b.len()) && self.within(c.len()));
        let (a, b, c) = (Disjoint::new(a), Disjoint::new(b), Disjoint::new(c));
        self.par_runs().for_each(|run| {
            for i in run {
                // SAFETY: as in `update`.
                unsafe { f(i, a.get(i), b.get(i), c.get(i)) };
            }
        });
    }

    /// `dst[i] = src[i]` on the active nodes.
    pub fn copy<T: Copy + Send + Sync>(&self, dst: &mut [T], src: &[T]) {
        self.update(dst, |i, d| *d = src[i]);
    }

    /// `v[i] = value` on the active nodes.
    pub fn fill<T: Copy + Send + Sync>(&self, v: &mut [T], value: T) {
        self.update(v, |_, x| *x = value);
    }
}

/// The first index from `from` on where `flags` holds `value`, skipping eight flags at a time
/// where none does (runs and gaps are tens to hundreds of nodes long).
fn next_with(flags: &[bool], from: usize, value: bool) -> Option<usize> {
    // Eight flags with none equal to `value`: all 0 bytes, or all 1 bytes.
    let other = if value { 0 } else { u64::from_ne_bytes([1; 8]) };
    let mut i = from;
    while let Some(eight) = flags.get(i..i + 8) {
        let word = u64::from_ne_bytes(std::array::from_fn(|k| u8::from(eight[k])));
        if word != other {
            break;
        }
        i += 8;
    }
    flags[i..].iter().position(|&f| f == value).map(|k| i + k)
}

/// Runs per parallel task of the nodal passes (a 2D run holds about 120 nodes, a 3D one 24).
pub(crate) const RUNS_PER_TASK: usize = 16;

/// Nodal fields of a single velocity field, reused every step.
#[derive(Debug, Clone)]
pub struct NodalFields<D: Dim> {
    /// Lumped mass m_i.
    pub mass: Vec<f64>,
    /// Momentum p_i.
    pub momentum: Vec<D::Vector>,
    /// The saved copy p̂_i taken after extrapolation (restored before the momentum update).
    pub momentum_copy: Vec<D::Vector>,
    /// Force f_i.
    pub force: Vec<D::Vector>,
    /// True when at least one particle includes the node this step.
    pub active: Vec<bool>,
    /// The runs of `active`; every field is zero off them.
    pub active_runs: ActiveRuns,
    /// In 3D, momentum and mass side by side, `[p_x p_y p_z m]` per node, for the scatters:
    /// one 256-bit read-modify-write per node where three-component vectors take two. Zero
    /// outside a scatter ([`NodalFields::take_four_lane`]).
    pub(crate) four_lane: Vec<[f64; 4]>,
}

impl<D: Dim> NodalFields<D> {
    /// Zeroed fields for `n` nodes.
    pub fn new(n: usize) -> Self {
        NodalFields {
            mass: vec![0.0; n],
            momentum: vec![D::Vector::default(); n],
            momentum_copy: vec![D::Vector::default(); n],
            force: vec![D::Vector::default(); n],
            active: vec![false; n],
            active_runs: ActiveRuns::default(),
            four_lane: if D::N == 3 {
                vec![[0.0; 4]; n]
            } else {
                Vec::new()
            },
        }
    }

    /// Moves the momenta (and, `with_mass`, the masses) a four-lane scatter summed into
    /// `four_lane` to their fields on the active nodes, leaving `four_lane` zero.
    pub(crate) fn take_four_lane(&mut self, with_mass: bool) {
        let runs = &self.active_runs;
        runs.update3(
            &mut self.momentum,
            &mut self.mass,
            &mut self.four_lane,
            |_, p, m, pm| {
                for c in 0..D::N {
                    p[c] = pm[c];
                }
                if with_mass {
                    *m = pm[3];
                }
                *pm = [0.0; 4];
            },
        );
    }

    /// Zeroes every field on the last step's active nodes, the only nodes where a field can be
    /// nonzero (the "Initialize" task); no node is active afterwards.
    pub fn clear(&mut self) {
        let zero = D::Vector::default();
        let runs = &self.active_runs;
        runs.update3(
            &mut self.momentum,
            &mut self.momentum_copy,
            &mut self.force,
            |_, p, p_copy, f| (*p, *p_copy, *f) = (zero, zero, zero),
        );
        runs.update2(&mut self.mass, &mut self.active, |_, m, a| {
            (*m, *a) = (0.0, false)
        });
        self.active_runs.clear();
    }

    /// Rebuilds the active runs from the active flags (after the mass extrapolation).
    pub fn find_active_runs(&mut self) {
        self.active_runs.rebuild(&self.active);
    }

    /// Lumped velocity p_i/m_i (zero where the mass is zero).
    #[inline(always)]
    pub fn velocity(&self, i: usize) -> D::Vector {
        let m = self.mass[i];
        if m != 0.0 {
            crate::dim::scaled::<D>(1.0 / m, &self.momentum[i])
        } else {
            D::Vector::default()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dim::{D2, D3};
    use crate::model::AxisSpec;

    #[test]
    fn active_runs_are_the_maximal_runs_of_active_flags() {
        let runs_of = |flags: &[u8]| {
            let active: Vec<bool> = flags.iter().map(|&f| f == 1).collect();
            let mut runs = ActiveRuns::default();
            runs.rebuild(&active);
            let nodes: Vec<usize> = runs.nodes().collect();
            let expected: Vec<usize> = (0..active.len()).filter(|&i| active[i]).collect();
            assert_eq!(nodes, expected);
            runs.runs
        };
        assert_eq!(runs_of(&[]), vec![]);
        assert_eq!(runs_of(&[0, 0, 0]), vec![]);
        assert_eq!(runs_of(&[1, 1, 1]), vec![(0, 3)]);
        assert_eq!(
            runs_of(&[1, 0, 1, 1, 0, 0, 1]),
            vec![(0, 1), (2, 4), (6, 7)]
        );
        assert_eq!(runs_of(&[0, 1, 1, 0]), vec![(1, 3)]);
        // Runs and gaps of 1 to 40 flags, across the eight-flag words.
        let mut long = Vec::new();
        for k in 0..200 {
            long.extend(std::iter::repeat_n((k % 2) as u8, 1 + (k * 37) % 40));
        }
        assert_eq!(runs_of(&long).len(), 100);
        // The passes touch the runs only.
        let active = [false, true, true, false, true];
        let mut runs = ActiveRuns::default();
        runs.rebuild(&active);
        let mut v = vec![0u32; 5];
        runs.update(&mut v, |i, x| *x = 10 + i as u32);
        assert_eq!(v, [0, 11, 12, 0, 14]);
    }

    fn two_disks_grid() -> RegularGrid<D2> {
        RegularGrid::new(&GridSpec::regular(
            vec![
                AxisSpec::with_cell_size(-52.0, 52.0, 2.0),
                AxisSpec::with_cell_size(-24.0, 24.0, 2.0),
            ],
            1.0,
        ))
        .unwrap()
    }

    #[test]
    fn border_cells_are_added_on_every_side() {
        let g = two_disks_grid();
        assert_eq!(g.cells, [54, 26]);
        assert_eq!(g.node_count(), 1485);
        assert_eq!(g.cell_count(), 1404);
        assert_eq!(g.min, [-54.0, -26.0]);
    }

    #[test]
    fn cellsize_rounds_the_maximum_up_to_a_whole_cell() {
        let g: RegularGrid<D2> = RegularGrid::new(&GridSpec::regular(
            vec![
                AxisSpec::with_cell_size(0.0, 10.5, 1.0),
                AxisSpec::with_cell_size(0.0, 1.0, 1.0),
            ],
            1.0,
        ))
        .unwrap();
        assert_eq!(g.user_max[0], 11.0);
        assert_eq!(g.cells[0], 13);
    }

    #[test]
    fn cell_numbers_decode_to_the_indices_they_were_made_of() {
        // Every cell of a 3D grid whose strides (1, 97, 97·89) are no powers of two, and the
        // first and last cells of one just past the u32 range: the reciprocal decode matches
        // the integer division everywhere. Unit cells, `n` per axis before the border ring.
        let unit_grid = |n: [usize; 3]| -> RegularGrid<D3> {
            let axes = n.map(|n| AxisSpec::with_cell_size(0.0, n as f64, 1.0));
            RegularGrid::new(&GridSpec::regular(axes.to_vec(), 1.0)).unwrap()
        };
        let g = unit_grid([95, 87, 11]);
        assert_eq!(g.cells, [97, 89, 13]);
        for cell in 0..g.cell_count() {
            let idx = g.cell_indices(cell);
            let expected = [cell % 97, (cell / 97) % 89, cell / (97 * 89)];
            assert_eq!(idx, expected, "cell {cell}");
            assert_eq!(g.cell_number(&idx), cell);
        }
        let big = unit_grid([1999, 1999, 1071]);
        let n = big.cell_count();
        assert!(n > 4_000_000_000, "{n} cells");
        for cell in (n - 20_000..n).chain(0..20_000).step_by(7) {
            let idx = big.cell_indices(cell);
            let expected = [cell % 2001, (cell / 2001) % 2001, cell / (2001 * 2001)];
            assert_eq!(idx, expected, "cell {cell}");
        }
    }

    #[test]
    fn points_map_to_half_open_cells() {
        let g = two_disks_grid();
        assert_eq!(g.cell_of(&[-54.0, -26.0]), Some([0, 0]));
        assert_eq!(g.cell_of(&[-52.0, -26.0]), Some([1, 0]));
        assert_eq!(g.cell_of(&[54.0, 26.0]), Some([53, 25]));
        assert_eq!(g.cell_of(&[54.1, 0.0]), None);
        assert!(g.is_edge_cell(&[0, 5]));
        assert!(!g.is_edge_cell(&[1, 1]));
    }

    #[test]
    fn regular_node_coordinates_are_min_plus_i_h_exactly() {
        let g = two_disks_grid();
        for a in 0..2 {
            assert_eq!(g.axis_nodes[a].len(), g.cells[a] + 1);
            for (i, &x) in g.axis_nodes[a].iter().enumerate() {
                assert_eq!(x.to_bits(), (g.min[a] + i as f64 * g.h[a]).to_bits());
            }
        }
        assert!(!g.is_tartan());
    }

    fn spec_tartan_grid() -> RegularGrid<D2> {
        use crate::model::{AoiRange, AreaOfInterest, Border, CellGrowth};
        let mut axes = vec![AxisSpec::tartan(-52.0, 52.0), AxisSpec::tartan(-24.0, 24.0)];
        axes[0].ratio = Some(1.5);
        axes[0].style = Some(CellGrowth::Linear);
        let aoi = |x1, x2| AreaOfInterest {
            axes: vec![
                AoiRange {
                    start: x1,
                    end: x2,
                    cells: 16,
                },
                AoiRange {
                    start: -16.0,
                    end: 16.0,
                    cells: 16,
                },
            ],
        };
        RegularGrid::new(&GridSpec {
            areas: vec![aoi(-46.0, -14.0), aoi(14.0, 46.0)],
            border: Border {
                min: [2, 0, 1],
                max: [1, 2, 1],
            },
            ..GridSpec::regular(axes, 1.0)
        })
        .unwrap()
    }

    #[test]
    fn a_tartan_grid_has_the_spec_example_cells_and_limits() {
        // nairnmpm-behaviour-cpdi-axisym-tartan.md §2.3: 49 × 26 cells, x from −62, y from −27.
        let g = spec_tartan_grid();
        assert!(g.is_tartan());
        assert_eq!(g.cells, [49, 26]);
        assert_eq!(g.node_count(), 50 * 27);
        assert_eq!(g.user_min, [-52.0, -24.0]);
        assert_eq!(g.user_max, [52.0, 24.0]);
        assert!((g.min[0] + 62.0).abs() < 1e-9 && (g.min[1] + 27.0).abs() < 1e-9);
        assert_eq!(g.h, [2.0, 2.0]);
        assert_eq!(g.min_cell_size(), 2.0);
        // y inherits x's ratio and style: linear cells 3, 2.667, 2.333 below the merged area.
        assert!((g.cell_size(1, 2) - 8.0 / 3.0).abs() < 1e-9);
        let n = g.node_number(&[3, 1]);
        assert_eq!(g.node_position(n), [-52.0, -24.0]);
    }

    #[test]
    fn tartan_cells_are_found_as_by_a_brute_force_search() {
        let g = spec_tartan_grid();
        let brute = |x: [f64; 2]| -> Option<[usize; 2]> {
            let mut idx = [0; 2];
            for a in 0..2 {
                let xs = &g.axis_nodes[a];
                let last = xs.len() - 1;
                if x[a] < xs[0] || x[a] > xs[last] {
                    return None;
                }
                idx[a] = (0..last)
                    .find(|&i| xs[i] <= x[a] && x[a] < xs[i + 1])
                    .unwrap_or(last - 1);
            }
            Some(idx)
        };
        for i in 0..=300 {
            for j in 0..=100 {
                let x = [
                    -64.0 + 125.0 * i as f64 / 300.0,
                    -29.0 + 64.0 * j as f64 / 100.0,
                ];
                assert_eq!(g.cell_of(&x), brute(x), "x = {x:?}");
            }
        }
        let corner = [g.max[0], g.max[1]];
        assert_eq!(g.cell_of(&corner), Some([48, 25]));
        assert!(g.is_edge_cell(&[48, 3]) && !g.is_edge_cell(&[1, 1]));
    }

    #[test]
    fn particle_fits_when_no_wider_than_its_cell_and_neighbours() {
        let g = spec_tartan_grid();
        // x cell 25 (0..4.4, in the gap) has neighbours of 4.4 and 3.8 mm; y cell 10 is 2 mm.
        let idx = [25, 10];
        assert!((g.cell_size(0, 25) - 4.4).abs() < 1e-9);
        assert!(g.particle_fits(&idx, &[1.9, 1.0]));
        assert!(!g.particle_fits(&idx, &[1.95, 1.0]));
        assert!(!g.particle_fits(&idx, &[1.0, 1.01]));
    }
}
