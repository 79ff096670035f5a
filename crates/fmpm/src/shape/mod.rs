//! Shape functions: each particle's nodes, weights S_ip and gradients G_ip = ∇S_ip, computed
//! once per step from the start-of-step positions into reused buffers.
//!
//! Every family is a tensor product of one 1D function of the natural-coordinate distance
//! t = ξ_p − ξ_i between particle and node (nodes are 2 natural units apart), see
//! `nairnmpm-behaviour.md` §4. The candidates are the nodes at ξ_i = −3, −1, 1, 3 relative to
//! the particle's cell; a node is included when |t| is below the family's cutoff on every axis.
//! The gradient is ∂S/∂x_a = (dS_a/dt)(2/h_a) Π_{b≠a} S_b.
//!
//! On a tartan grid (unequal cells) uGIMP becomes [`tartan_gimp`], with the natural coordinates
//! and widths of the particle's actual cell and its neighbours. Axisymmetric analyses add a
//! hoop factor per node ([`axisymmetric`]).
//!
//! The CPDI families (lCPDI, qCPDI, B2CPDI, [`cpdi`]) are not tensor products: they sum weighted
//! grid-function values over the nodes of the particle domain deformed by F, and merge the nodes
//! the domain nodes share into one list.

pub mod axisymmetric;
mod b2cpdi;
mod b2gimp;
mod b2spline;
mod buffers;
mod classic;
pub mod cpdi;
mod lcpdi;
mod qcpdi;
pub mod tartan_gimp;
mod ugimp;

use crate::dim::Dim;
use crate::grid::RegularGrid;
use crate::lanes::{F64x8, Lanes, Mask8};
use crate::model::ShapeFunction;

#[cfg(test)]
pub(crate) use buffers::tests::{scattered_particles, separable_lines, three_d_lines_and_field};

/// The tensor-product families (the separable layout's), for tests that run each.
#[cfg(test)]
pub(crate) const TENSOR_FAMILIES: [ShapeFunction; 4] = [
    ShapeFunction::Classic,
    ShapeFunction::UGimp,
    ShapeFunction::B2Spline,
    ShapeFunction::B2Gimp,
];

/// Runs `$body` with `$w` (a window width, 2 to 4) as the constant `$W`, so that loops over a
/// window line have a trip count the compiler knows: unrolled, and free of bounds checks on
/// the line's `[f64; W]` rows. The match is on a value that is the same for every particle.
macro_rules! with_window_width {
    ($w:expr, $W:ident => $body:expr) => {
        match $w {
            2 => {
                const $W: usize = 2;
                $body
            }
            3 => {
                const $W: usize = 3;
                $body
            }
            _ => {
                const $W: usize = 4;
                $body
            }
        }
    };
}
pub use buffers::{
    line_nodes, Lines, LinesOf, NodeLine, NodeShape, ShapeBuffers, ShapeReads, Window,
    PARTICLE_ORDER_AHEAD,
};
pub use cpdi::DomainNodeOutside;
pub(crate) use with_window_width;

/// Natural coordinates of the four candidate nodes along one axis, relative to the cell, and
/// their node offsets from the cell's lower node.
pub(crate) const CANDIDATES: [(f64, isize); 4] = [(-3.0, -1), (-1.0, 0), (1.0, 1), (3.0, 2)];

/// 1D weights along one axis for one particle.
#[derive(Debug, Clone, Copy, Default)]
pub struct AxisWeights {
    /// Number of included nodes.
    pub count: usize,
    /// Node offsets from the cell's lower node (−1..2).
    pub offset: [isize; 4],
    /// Weight s(t).
    pub s: [f64; 4],
    /// Derivative ds/dξ_p (natural units).
    pub ds: [f64; 4],
}

impl AxisWeights {
    #[inline(always)]
    pub(crate) fn push(&mut self, offset: isize, s: f64, ds: f64) {
        self.offset[self.count] = offset;
        self.s[self.count] = s;
        self.ds[self.count] = ds;
        self.count += 1;
    }
}

impl ShapeFunction {
    /// The most nodes one particle (undeformed families) or one CPDI domain node can touch along
    /// one axis.
    pub fn nodes_per_axis(self) -> usize {
        match self {
            ShapeFunction::Classic | ShapeFunction::LCpdi | ShapeFunction::QCpdi => 2,
            ShapeFunction::UGimp | ShapeFunction::B2Spline | ShapeFunction::B2Cpdi => 3,
            ShapeFunction::B2Gimp => 4,
        }
    }

    /// The points where grid functions are sampled per particle in `dims` dimensions: the
    /// CPDI domain nodes (4 or 8 corners, qCPDI's 9), or 1 for the undeformed families.
    pub fn domain_nodes(self, dims: usize) -> usize {
        match self {
            ShapeFunction::LCpdi | ShapeFunction::B2Cpdi => 1 << dims,
            ShapeFunction::QCpdi => 9,
            _ => 1,
        }
    }

    /// Buffer slots per particle: the most distinct nodes a particle can include in `dims`
    /// dimensions, (domain nodes) × (nodes per axis)^dims, whatever the domain's deformation.
    pub fn stride(self, dims: usize) -> usize {
        self.domain_nodes(dims) * self.nodes_per_axis().pow(dims as u32)
    }

    /// 1D weights at natural coordinate `xi` ∈ [−1, 1] for a particle of natural half-width
    /// `ell` (= 1/n for n points per cell side), of the included nodes only. The CPDI families
    /// are no tensor product of a 1D function: they give no weights here.
    #[inline(always)]
    pub fn axis_weights(self, xi: f64, ell: f64) -> AxisWeights {
        let mut w = AxisWeights::default();
        if self.is_cpdi() {
            return w;
        }
        let window = self.window_weights(xi, ell);
        for k in 0..self.nodes_per_axis() {
            if window.included & (1 << k) != 0 {
                w.push(window.start + k as isize, window.s[k], window.ds[k]);
            }
        }
        w
    }

    /// 1D weights over a window of [`nodes_per_axis`](Self::nodes_per_axis) consecutive
    /// candidates holding every included node, the excluded ones at zero. Computed without
    /// branches on the particle's position (see [`ugimp::weight_or_zero`]). Not for CPDI.
    #[inline(always)]
    pub(crate) fn window_weights(self, xi: f64, ell: f64) -> AxisWindow {
        self.windows(1, &[xi, 0.0, 0.0], &[ell, 1.0, 1.0])[0]
    }

    /// [`window_weights`](Self::window_weights) of the first `dims` axes at once: the
    /// candidates of all axes are evaluated as one array of 4·dims lanes, which the compiler
    /// turns into one or two vectors (wide vectors halve the instructions of one axis at a
    /// time).
    #[inline(always)]
    pub(crate) fn windows(self, dims: usize, xi: &[f64; 3], ell: &[f64; 3]) -> [AxisWindow; 3] {
        const LANES: usize = 4 * 3;
        let (mut x, mut node) = ([0.0; LANES], [0.0; LANES]);
        let (mut l, mut inv_l) = ([1.0; LANES], [1.0; LANES]);
        for a in 0..dims {
            let inv_ell = 1.0 / ell[a];
            for (k, &(candidate, _)) in CANDIDATES.iter().enumerate() {
                (x[4 * a + k], node[4 * a + k]) = (xi[a], candidate);
                (l[4 * a + k], inv_l[4 * a + k]) = (ell[a], inv_ell);
            }
        }
        let (mut s, mut ds, mut included) = ([0.0; LANES], [0.0; LANES], [false; LANES]);
        for i in 0..4 * dims {
            (s[i], ds[i], included[i]) = self.candidate_weight(x[i], node[i], l[i], inv_l[i]);
        }
        let mut windows = [AxisWindow::default(); 3];
        for (a, window) in windows.iter_mut().enumerate().take(dims) {
            let lanes = 4 * a..4 * a + 4;
            *window = self.window_of(
                s[lanes.clone()].try_into().unwrap(),
                ds[lanes.clone()].try_into().unwrap(),
                included[lanes].try_into().unwrap(),
            );
        }
        windows
    }

    /// The window of one axis from the weights of its four candidates.
    #[inline(always)]
    fn window_of(self, s: [f64; 4], ds: [f64; 4], included: [bool; 4]) -> AxisWindow {
        let width = self.nodes_per_axis();
        let next = self.window_starts_later::<f64>(included[0]);
        let (s, ds) = self.window_lanes(next, s, ds);
        let bits = (0..4).fold(0u8, |bits, k| bits | (u8::from(included[k]) << k));
        AxisWindow {
            start: isize::from(next) - 1,
            s,
            ds,
            included: (bits >> u8::from(next)) & ((1u8 << width) - 1),
        }
    }

    /// Where a window starts later: the window opens at the node before the cell (candidate
    /// 0) when that node is included, else at the cell's lower node (Classic always has the
    /// cell's own two; four-node windows hold every candidate).
    #[inline(always)]
    fn window_starts_later<L: Lanes>(self, first_included: L::Mask) -> L::Mask {
        match (self, self.nodes_per_axis()) {
            (ShapeFunction::Classic, _) => L::ALL,
            (_, 4) => !L::ALL,
            _ => !first_included,
        }
    }

    /// s and ds of the window's nodes from those of the four candidates: each lane picks its
    /// candidate or, where the window starts later, the next one, by mask (loading
    /// `s[first + k]` instead read back a vector just stored at an offset known only at run
    /// time: perf put 28% of the shape pass's samples there). Zero beyond the window's width.
    #[inline(always)]
    fn window_lanes<L: Lanes>(self, later: L::Mask, s: [L; 4], ds: [L; 4]) -> ([L; 4], [L; 4]) {
        let width = self.nodes_per_axis();
        let zero = L::splat(0.0);
        let pick = |v: [L; 4]| {
            let next = [v[1], v[2], v[3], zero];
            let lane = |k: usize| {
                if k < width {
                    L::select(later, next[k], v[k])
                } else {
                    zero
                }
            };
            // Written out: `array::map`/`from_fn` over vectors stayed calls in 3D, returning
            // through memcpy.
            [lane(0), lane(1), lane(2), lane(3)]
        };
        (pick(s), pick(ds))
    }

    /// (s, ds/dξ_p, included) of the candidate node at natural coordinate `node`, for one
    /// particle or eight ([`Lanes`]).
    #[inline(always)]
    fn candidate_weight<L: Lanes>(self, xi: L, node: f64, ell: L, inv_ell: L) -> (L, L, L::Mask) {
        let node = L::splat(node);
        match self {
            ShapeFunction::Classic => {
                let (s, ds) = classic::weight(xi, node);
                (s, ds, L::ALL)
            }
            ShapeFunction::UGimp => ugimp::weight_or_zero(xi - node, ell, inv_ell),
            ShapeFunction::B2Spline => b2spline::weight_or_zero(xi - node),
            ShapeFunction::B2Gimp => b2gimp::weight_or_zero(xi - node, ell, inv_ell),
            ShapeFunction::LCpdi | ShapeFunction::QCpdi | ShapeFunction::B2Cpdi => {
                unreachable!("CPDI weights are no tensor product")
            }
        }
    }

    /// The windows of [`BATCH`] particles along one axis from their natural coordinates and
    /// half-widths, one particle per lane, with the arithmetic of [`windows`](Self::windows).
    #[inline(always)]
    pub(crate) fn window_batch(self, xi: F64x8, ell: F64x8) -> WindowBatch {
        let inv_ell = F64x8::splat(1.0) / ell;
        let weight = |k: usize| self.candidate_weight(xi, CANDIDATES[k].0, ell, inv_ell);
        let weights = [weight(0), weight(1), weight(2), weight(3)];
        let later = self.window_starts_later::<F64x8>(weights[0].2);
        let s = [weights[0].0, weights[1].0, weights[2].0, weights[3].0];
        let ds = [weights[0].1, weights[1].1, weights[2].1, weights[3].1];
        let (s, ds) = self.window_lanes(later, s, ds);
        // Candidate k's inclusion as bit k of each lane's nibble, shifted down by one where the
        // window starts later.
        let candidates = (0..4).fold(0u32, |bits, k| bits | (weights[k].2.nibbles() << k));
        let shift = later.nibbles() * 0xF;
        let width_bits = 0x1111_1111 * ((1u32 << self.nodes_per_axis()) - 1);
        let shifted = (candidates >> 1) & 0x7777_7777;
        let included = ((shifted & shift) | (candidates & !shift)) & width_bits;
        WindowBatch {
            later,
            s,
            ds,
            included,
        }
    }
}

/// The windows of [`BATCH`] particles along one axis ([`ShapeFunction::window_batch`]).
#[derive(Clone, Copy)]
pub(crate) struct WindowBatch {
    /// Lanes whose window starts at the cell's lower node (offset 0), the others one node
    /// before it (offset −1).
    pub later: Mask8,
    /// s of window node k, per lane (0 where excluded).
    pub s: [F64x8; 4],
    /// ds/dξ_p of window node k, per lane (natural units; 0 where excluded).
    pub ds: [F64x8; 4],
    /// Nibble i: bit k set when window node k of lane i is included.
    pub included: u32,
}

/// Particles whose windows one batch computes, one per lane of [`F64x8`].
pub(crate) const BATCH: usize = 8;

/// 1D weights of one particle along one axis over a fixed-width window of nodes.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct AxisWindow {
    /// Offset of the window's first node from the cell's lower node (−1, 0 or 1).
    pub start: isize,
    /// s of each window node (0 where excluded).
    pub s: [f64; 4],
    /// ds/dξ_p of each window node (natural units; 0 where excluded).
    pub ds: [f64; 4],
    /// Bit k set when window node k is included.
    pub included: u8,
}

/// What the shape layer needs of the method.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShapeOptions {
    /// The family.
    pub family: ShapeFunction,
    /// CPDI truncation radius ρ in cell units (`<CPDIrcrit>`), `None` for none.
    pub cpdi_rcrit: Option<f64>,
}

impl From<ShapeFunction> for ShapeOptions {
    fn from(family: ShapeFunction) -> Self {
        ShapeOptions {
            family,
            cpdi_rcrit: None,
        }
    }
}

/// A CPDI particle domain node has left the grid (the run stops).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DomainLeftGrid {
    /// The lowest-numbered such particle (0-based).
    pub particle: usize,
}

/// What a shape family may read of one particle.
#[derive(Debug, Clone, Copy)]
pub struct ParticleDomain<'a, D: Dim> {
    /// Start-of-step position.
    pub position: &'a D::Vector,
    /// Cell number holding the particle (as the last reset found it).
    pub cell: usize,
    /// Half-size of the undeformed domain per axis.
    pub half_size: &'a D::Vector,
    /// Deformation gradient, row-major 3×3 (deformed-domain families).
    pub def_grad: [f64; 9],
}

/// Computes one particle's nodes, S and G into slices of [`ShapeFunction::stride`] entries;
/// returns the node count, or an error when a CPDI domain node is outside the grid. On a tartan
/// grid uGIMP is [`tartan_gimp::particle_shape`].
#[inline]
pub fn particle_shape<D: Dim>(
    options: ShapeOptions,
    grid: &RegularGrid<D>,
    particle: &ParticleDomain<'_, D>,
    nodes: &mut [u32],
    s_out: &mut [f64],
    g_out: &mut [D::Vector],
) -> Result<usize, DomainNodeOutside> {
    let shape = options.family;
    if shape.is_cpdi() {
        return cpdi::particle_shape(
            shape,
            options.cpdi_rcrit,
            grid,
            particle,
            nodes,
            s_out,
            g_out,
            None,
        );
    }
    if let Some(tartan) = &grid.tartan {
        debug_assert_eq!(
            shape,
            ShapeFunction::UGimp,
            "validated: uGIMP only on tartan"
        );
        return Ok(tartan_gimp::particle_shape(
            grid, tartan, particle, nodes, s_out, g_out,
        ));
    }
    let (idx, xi, ell) = natural_coordinates(grid, particle);
    let mut axes = [AxisWeights::default(); 3];
    let mut scale = [0.0; 3];
    for a in 0..D::N {
        axes[a] = shape.axis_weights(xi[a], ell[a]);
        scale[a] = 2.0 / grid.h[a];
    }
    Ok(tensor_product::<D>(
        grid, &idx, &axes, &scale, nodes, s_out, g_out,
    ))
}

/// On a regular grid: the particle's cell, its natural coordinates ξ_a = (2x_a − x_lo − x_hi)/h_a
/// in that cell and its natural half-widths ℓ_a = 2 l_a/h_a. The cell is found from the position
/// with the same arithmetic "Reset Elements" used (this also avoids the integer divisions of
/// decoding the cell number).
#[inline(always)]
pub(crate) fn natural_coordinates<D: Dim>(
    grid: &RegularGrid<D>,
    particle: &ParticleDomain<'_, D>,
) -> (D::Index, [f64; 3], [f64; 3]) {
    let x = particle.position;
    let idx = grid
        .regular_cell_of(x)
        .unwrap_or_else(|| grid.cell_indices(particle.cell));
    let (mut xi, mut ell) = ([0.0; 3], [0.0; 3]);
    for a in 0..D::N {
        let lo = grid.min[a] + idx[a] as f64 * grid.h[a];
        let hi = grid.min[a] + (idx[a] + 1) as f64 * grid.h[a];
        xi[a] = (2.0 * x[a] - lo - hi) * grid.inv_h[a];
        ell[a] = 2.0 * particle.half_size[a] * grid.inv_h[a];
    }
    (idx, xi, ell)
}

/// [`natural_coordinates`] of [`BATCH`] particles along axis `a`, from their coordinates `x`
/// and half-sizes `half` along it: (cell index as a float, ξ, ℓ) per lane, with the same
/// arithmetic; `None` when any of them lies outside the grid (the per-particle form then takes
/// the cell from the particle's cell number).
#[inline(always)]
pub(crate) fn natural_coordinates_batch<D: Dim>(
    grid: &RegularGrid<D>,
    a: usize,
    x: F64x8,
    half: F64x8,
) -> Option<(F64x8, F64x8, F64x8)> {
    let c = F64x8::splat;
    let (min, h, inv_h) = (c(grid.min[a]), c(grid.h[a]), c(grid.inv_h[a]));
    let cell = cell_indices_batch(grid, a, x)?;
    let lo = min + cell * h;
    let hi = min + (cell + c(1.0)) * h;
    let xi = (c(2.0) * x - lo - hi) * inv_h;
    let ell = c(2.0) * half * inv_h;
    Some((cell, xi, ell))
}

/// The indices along axis `a` of the regular-grid cells holding [`BATCH`] particles at
/// coordinates `x`, as floats: the index [`RegularGrid::regular_cell_of`] converts to an
/// integer, with the same arithmetic; `None` when any of them lies outside the grid.
#[inline(always)]
fn cell_indices_batch<D: Dim>(grid: &RegularGrid<D>, a: usize, x: F64x8) -> Option<F64x8> {
    let c = F64x8::splat;
    let u = (x - c(grid.min[a])) / c(grid.h[a]);
    let inside = c(0.0).le(u) & !x.gt(c(grid.max[a]));
    // min(trunc(u), cells − 1) (u ≥ 0 and not NaN once inside).
    inside
        .all()
        .then(|| u.trunc().min(c((grid.cells[a] - 1) as f64)))
}

/// The cell numbers of [`BATCH`] particles at `position` on a regular grid, as
/// [`RegularGrid::regular_cell_of`] and [`RegularGrid::cell_number`] give them; `None` unless
/// every particle lies in an interior cell (not in the border ring) and, with
/// `positive_x`, at x > 0 ("Reset Elements" then takes them one by one).
pub(crate) fn interior_cells_batch<D: Dim>(
    grid: &RegularGrid<D>,
    position: &[D::Vector],
    positive_x: bool,
) -> Option<[u32; BATCH]> {
    let c = F64x8::splat;
    let mut number = c(0.0);
    // Axis a of eight positions at once.
    #[allow(clippy::needless_range_loop)]
    for a in 0..D::N {
        let x = F64x8::from_array(std::array::from_fn(|i| position[i][a]));
        if positive_x && a == 0 && !x.gt(c(0.0)).all() {
            return None;
        }
        let cell = cell_indices_batch(grid, a, x)?;
        // Interior: 0 < index < cells − 1.
        if !(c(0.0).lt(cell) & cell.lt(c((grid.cells[a] - 1) as f64))).all() {
            return None;
        }
        // Exact: cell numbers lie far below 2^53.
        number = number + cell * c(grid.cell_stride[a] as f64);
    }
    let number = number.to_array();
    Some(std::array::from_fn(|i| number[i] as u32))
}

/// S_ip = Π_a s_a and G_ip,a = (ds_a/dξ)·scale_a·Π_{b≠a} s_b over the included nodes of every
/// axis (x fastest); `scale` is dξ/dx per axis. Returns the node count.
#[inline(always)]
fn tensor_product<D: Dim>(
    grid: &RegularGrid<D>,
    idx: &D::Index,
    axes: &[AxisWeights; 3],
    scale: &[f64; 3],
    nodes: &mut [u32],
    s_out: &mut [f64],
    g_out: &mut [D::Vector],
) -> usize {
    let base = grid.node_number(idx) as isize;
    let mut k = 0;
    let (nz, zw) = if D::N == 3 {
        (axes[2].count, axes[2])
    } else {
        (1, AxisWeights::default())
    };
    for iz in 0..nz {
        let (sz, dsz, oz) = if D::N == 3 {
            (
                zw.s[iz],
                zw.ds[iz],
                zw.offset[iz] * grid.node_stride[2.min(D::N - 1)] as isize,
            )
        } else {
            (1.0, 0.0, 0)
        };
        for iy in 0..axes[1].count {
            let (sy, dsy) = (axes[1].s[iy], axes[1].ds[iy]);
            let oy = axes[1].offset[iy] * grid.node_stride[1] as isize;
            for ix in 0..axes[0].count {
                let (sx, dsx) = (axes[0].s[ix], axes[0].ds[ix]);
                nodes[k] = (base + axes[0].offset[ix] + oy + oz) as u32;
                s_out[k] = sx * sy * sz;
                let mut g = D::Vector::default();
                g[0] = dsx * scale[0] * sy * sz;
                g[1] = sx * dsy * scale[1] * sz;
                if D::N == 3 {
                    g[2 % D::N] = sx * sy * dsz * scale[2];
                }
                g_out[k] = g;
                k += 1;
            }
        }
    }
    k
}

#[cfg(test)]
mod cpdi_tests;
#[cfg(test)]
mod tests;
