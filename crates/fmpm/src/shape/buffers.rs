//! The per-step shape-function buffers and the one way every stage reads them.
//!
//! Two layouts hold the same S_ip and G_ip:
//!
//! - **Separable** (Classic, uGIMP, B2SPLINE, B2GIMP on a regular grid, planar or 3D): each
//!   particle keeps the first node of a window of the family's width per axis, which window
//!   nodes it includes, and per axis the 1D weights s_a and derivatives ds_a/dx_a over the
//!   window. The products S = Π s_a and G_a = (ds_a/dx_a) Π_{b≠a} s_b are formed while a stage
//!   visits the nodes. Each axis row holds exactly the window's width (3 values for uGIMP),
//!   and the weights and the derivatives lie in separate arrays: a uGIMP particle's buffers
//!   take 104 bytes in 2D and 152 in 3D, against the 252 and 972 of full node lists, and the
//!   passes that need only S (the mass and momentum scatters, the particle move, the FMPM
//!   loop and its assembly) read 56 and 80 of them ([`ShapeReads`], `docs/performance.md`).
//! - **Listed** (CPDI families, tartan grids, axisymmetric analyses): each particle keeps its
//!   node numbers with S, G and, in axisymmetric analyses, the hoop factor (N/r)_ip, because
//!   these are no tensor product of per-axis weights.
//!
//! Stages read either layout through [`ShapeBuffers::visit`], which gives the nodes of a
//! particle in the same order (x fastest) for both. The force scatter, the strain gather and
//! the FMPM loop also read the separable layout line by line ([`ShapeBuffers::lines`]):
//! along one x line of a window S = s_x·s_yz and G = (ds_x·s_yz, s_x·ds_y s_z, s_x·s_y ds_z),
//! so a stage forms its per-particle factors once per line and spends two multiply-adds per
//! component and node instead of D + 1 (35% off the 3D force scatter).

use super::{
    axisymmetric, cpdi, natural_coordinates, natural_coordinates_batch, particle_shape,
    DomainLeftGrid, DomainNodeOutside, ParticleDomain, ShapeOptions, BATCH,
};
use crate::dim::Dim;
use crate::error::LowestParticle;
use crate::grid::RegularGrid;
use crate::lanes::{F64x8, Lanes};
use crate::model::ShapeFunction;
use crate::particles::ParticleSet;
use crate::prefetch::prefetch;
use crate::tensor_storage::StoredDefGrad;
use rayon::prelude::*;
use std::ops::Range;

/// How many particles ahead the passes in particle order (the strain passes, the particle
/// update) prefetch the shape functions ([`ShapeBuffers::prefetch_ahead`]). Those passes read
/// a particle's rows, window start and masks as separate streams beside its σ, F, x and v, and
/// the hardware prefetchers left the first read of each particle's rows waiting on memory: a
/// quarter of the 3D particle update's samples sat on it. Measured side by side: 4 ahead was
/// too close, 8 and 16 alike in 3D (strain passes −14% and −18%, particle update −27%, the step
/// −11%), 16 best in 2D (the step −4.5%), 32 no better.
pub const PARTICLE_ORDER_AHEAD: usize = 16;

/// One node of one particle as a stage sees it.
#[derive(Debug, Clone, Copy)]
pub struct NodeShape<D: Dim> {
    /// Node number.
    pub node: usize,
    /// S_ip.
    pub s: f64,
    /// G_ip = ∇S_ip.
    pub g: D::Vector,
    /// Axisymmetric hoop factor (N/r)_ip; 0 in other analyses.
    pub hoop: f64,
    /// False for the zero-weight nodes the separable layout pads each axis with: they add
    /// nothing and must not make the node active.
    pub included: bool,
}

/// Which of a particle's shape functions a pass reads, for [`ShapeBuffers::prefetch`]: a pass
/// that needs only S leaves the derivative rows in memory.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShapeReads {
    /// S_ip only.
    Weights,
    /// S_ip and G_ip.
    WeightsAndGradients,
}

/// Eight values in one cache line.
#[derive(Debug, Clone, Copy, Default)]
#[repr(C, align(64))]
struct CacheLine([f64; 8]);

/// Axis rows (separable layout): per particle and axis, s_a or ds_a/dx_a (length⁻¹) of the
/// window's nodes in node order, zero where a node is excluded; a row has the window's width
/// (no padding lanes), a particle's rows follow one another (x, y[, z]), and the first starts
/// on a 64-byte boundary.
#[derive(Debug, Clone, Default)]
struct AxisRows {
    lines: Vec<CacheLine>,
    len: usize,
}

impl AxisRows {
    fn new(len: usize) -> Self {
        AxisRows {
            lines: vec![CacheLine::default(); len.div_ceil(8)],
            len,
        }
    }

    #[inline(always)]
    fn as_slice(&self) -> &[f64] {
        // SAFETY: `CacheLine` is `repr(C)` of `[f64; 8]`, 64 bytes without padding (its
        // alignment, 64, is a multiple of f64's), so `n` lines are the memory of `8n` values,
        // and `len ≤ 8n`.
        unsafe { std::slice::from_raw_parts(self.lines.as_ptr().cast(), self.len) }
    }

    #[inline(always)]
    fn as_mut_slice(&mut self) -> &mut [f64] {
        // SAFETY: as in `as_slice`, through the unique borrow of `lines`.
        unsafe { std::slice::from_raw_parts_mut(self.lines.as_mut_ptr().cast(), self.len) }
    }

    fn bytes(&self) -> usize {
        std::mem::size_of_val(self.lines.as_slice())
    }
}

/// The first `W` values of `row` as an array (`W` is the window width, `row` one of its rows).
#[inline(always)]
fn row_of<const W: usize>(row: &[f64]) -> &[f64; W] {
    row.first_chunk().expect("W is the window width")
}

/// One x line of a particle's separable window of width `W`: node `first + k` (k < `W`) has
/// S = `s[k]·syz` and G = (`ds[k]·syz`, `s[k]·dsy_sz`, `s[k]·sy_dsz`) (the last only in 3D).
#[derive(Debug, Clone, Copy)]
pub struct NodeLine<'a, const W: usize> {
    /// First node of the line.
    pub first: usize,
    /// s_x of each node.
    pub s: &'a [f64; W],
    /// ds_x/dx of each node.
    pub ds: &'a [f64; W],
    /// s_y s_z of the line.
    pub syz: f64,
    /// (ds_y/dy) s_z of the line.
    pub dsy_sz: f64,
    /// s_y (ds_z/dz) of the line (0 in 2D).
    pub sy_dsz: f64,
    /// Bit k set when node k of the line is included (the y and z of a line always are).
    pub x_mask: u8,
}

/// The `W` values of a nodal field on the line of nodes that starts at `first`, unchecked:
/// the fill checks once that every window line lies inside the grid
/// ([`ShapeBuffers::compute`]), and a check per line cost about 27 instructions per particle
/// in each 2D FMPM pass and 130 per particle in a 2D FLIP step (cachegrind).
///
/// # Safety
/// `first + W <= field.len()`: true of a line of the step's windows ([`Lines::of`]) on a
/// field with one value per grid node.
#[inline(always)]
pub unsafe fn line_nodes<T, const W: usize>(field: &[T], first: usize) -> &[T; W] {
    debug_assert!(
        first + W <= field.len(),
        "line {first}+{W} outside the grid ({} nodes)",
        field.len()
    );
    // SAFETY: in bounds per the caller's contract.
    unsafe { &*(field.as_ptr().add(first) as *const [T; W]) }
}

/// Line access to separable buffers ([`ShapeBuffers::lines`]).
#[derive(Debug, Clone, Copy)]
pub struct Lines<'a, D: Dim> {
    separable: &'a Separable,
    _dim: std::marker::PhantomData<D>,
}

impl<'a, D: Dim> Lines<'a, D> {
    /// Nodes per line (the family's window width, the same for every particle).
    #[inline(always)]
    pub fn width(&self) -> usize {
        self.separable.width
    }

    /// Particle `p`'s window as a whole, for a stage that pairs its lines itself.
    #[inline(always)]
    pub fn window(&self, p: usize) -> Window<'a> {
        let sep = self.separable;
        sep.check_particle::<D>(p);
        // SAFETY: just checked.
        let (base, mask) = unsafe { sep.base_and_masks(p) };
        let (y, z) = line_ranges::<D>(mask);
        Window {
            base,
            y,
            z,
            s: &sep.s.as_slice()[sep.rows_of::<D>(p)],
            width: sep.width,
            x_mask: mask[0],
        }
    }

    /// The x lines of particle `p`'s window, in the node order of [`ShapeBuffers::visit`];
    /// `W` is the window width (callers dispatch on [`Self::width`] with `with_window_width!`).
    ///
    /// An iterator rather than a callback: the caller's loop body then sits in the caller,
    /// where the compiler always keeps it, while a callback's inlining depends on heuristics
    /// that unrelated edits changed (one moved the 3D strain pass by 40%).
    #[inline(always)]
    pub fn of<const W: usize>(&self, p: usize) -> LinesOf<'a, D, W> {
        let sep = self.separable;
        let (s, ds) = sep.rows::<D, W>(p);
        // SAFETY: `rows` checked p.
        let (base, mask) = unsafe { sep.base_and_masks(p) };
        let (y, z) = line_ranges::<D>(mask);
        let mut lines = LinesOf {
            separable: sep,
            s,
            ds,
            base,
            iy: y.start,
            iz: if y.is_empty() { z.end } else { z.start },
            y,
            z_end: z.end,
            x_mask: mask[0],
            plane: PlaneOfLines::default(),
            _dim: std::marker::PhantomData,
        };
        if D::N == 3 {
            lines.start_3d();
        }
        lines
    }
}

/// One particle's separable window ([`Lines::window`]): line (y, z) starts at node
/// `base + y·stride_y + z·stride_z` and has S = `s_x[k]·s_y[y]·s_z[z]` at node k, with
/// s_a = [`Window::axis`]`(a)`.
#[derive(Debug, Clone)]
pub struct Window<'a> {
    /// First node of the window.
    pub base: usize,
    /// Included window indices along y.
    pub y: Range<usize>,
    /// Included window indices along z (`0..1` in 2D).
    pub z: Range<usize>,
    /// The axis weights s_a, x, y[, z], `width` values each.
    s: &'a [f64],
    width: usize,
    /// Bit k set when node k along x is included.
    pub x_mask: u8,
}

impl<'a> Window<'a> {
    /// s_a of the window's nodes along axis `a`; `W` is the window width.
    #[inline(always)]
    pub fn axis<const W: usize>(&self, a: usize) -> &'a [f64; W] {
        row_of(&self.s[a * self.width..])
    }
}

/// The x lines of one particle's separable window of width `W` ([`Lines::of`]).
#[derive(Debug, Clone)]
pub struct LinesOf<'a, D: Dim, const W: usize> {
    separable: &'a Separable,
    /// The axis weights s_a, x, y[, z].
    s: &'a [[f64; W]],
    /// The axis derivatives ds_a/dx_a, x, y[, z].
    ds: &'a [[f64; W]],
    base: usize,
    y: Range<usize>,
    iy: usize,
    iz: usize,
    z_end: usize,
    x_mask: u8,
    /// 3D only: the current z plane.
    plane: PlaneOfLines,
    _dim: std::marker::PhantomData<D>,
}

/// What the lines of a 3D window's current z plane share: s_z and ds_z, read once per plane,
/// and the first node of the next line, one y stride on per line.
///
/// 2D windows (one plane) keep the plain form of [`LinesOf::next`]: giving them this one made
/// the B2GIMP strain passes 10% slower, while in 3D it takes 3–6% off every stage that walks
/// the lines (9 per window for uGIMP).
#[derive(Debug, Clone, Default)]
struct PlaneOfLines {
    /// First node of the next line.
    next_first: usize,
    /// First node of the plane's first line.
    plane_first: usize,
    y_stride: usize,
    z_stride: usize,
    sz: f64,
    dsz: f64,
}

impl<'a, D: Dim, const W: usize> LinesOf<'a, D, W> {
    /// The particle's x weights and derivatives (every line's `s` and `ds`), copied: a stage
    /// that writes nodal values line by line keeps them in registers across its lines, where
    /// through the lines' references the compiler reloads them after every nodal store (it
    /// cannot tell that the store leaves the shape buffers alone).
    #[inline(always)]
    pub fn x_row(&self) -> ([f64; W], [f64; W]) {
        (self.s[0], self.ds[0])
    }

    /// Sets up the first plane (3D).
    #[inline(always)]
    fn start_3d(&mut self) {
        let stride = self.separable.node_stride;
        self.plane = PlaneOfLines {
            plane_first: self.base + self.iz * stride[2] + self.y.start * stride[1],
            y_stride: stride[1],
            z_stride: stride[2],
            ..PlaneOfLines::default()
        };
        self.enter_plane();
    }

    /// Starts the lines of plane `iz`.
    #[inline(always)]
    fn enter_plane(&mut self) {
        let (plane, z) = (&mut self.plane, 2 % D::N);
        plane.next_first = plane.plane_first;
        (plane.sz, plane.dsz) = (self.s[z][self.iz], self.ds[z][self.iz]);
    }

    /// [`Iterator::next`] in 3D.
    #[inline(always)]
    fn next_3d(&mut self) -> Option<NodeLine<'a, W>> {
        if self.iz >= self.z_end {
            return None;
        }
        let (s, ds, plane) = (self.s, self.ds, &mut self.plane);
        let (sy, dsy) = (s[1][self.iy], ds[1][self.iy]);
        let line = NodeLine {
            first: plane.next_first,
            s: &s[0],
            ds: &ds[0],
            syz: sy * plane.sz,
            dsy_sz: dsy * plane.sz,
            sy_dsz: sy * plane.dsz,
            x_mask: self.x_mask,
        };
        self.iy += 1;
        plane.next_first += plane.y_stride;
        if self.iy == self.y.end {
            self.iy = self.y.start;
            self.iz += 1;
            plane.plane_first += plane.z_stride;
            if self.iz < self.z_end {
                self.enter_plane();
            }
        }
        Some(line)
    }
}

impl<'a, D: Dim, const W: usize> Iterator for LinesOf<'a, D, W> {
    type Item = NodeLine<'a, W>;

    #[inline(always)]
    fn next(&mut self) -> Option<NodeLine<'a, W>> {
        if D::N == 3 {
            return self.next_3d();
        }
        if self.iz >= self.z_end {
            return None;
        }
        let (iy, iz, s, ds, sep) = (self.iy, self.iz, self.s, self.ds, self.separable);
        // In 2D s_z = 1 and ds_z = 0 (the one z "line" is iz = 0).
        let (sz, dsz) = (1.0, 0.0);
        let (sy, dsy) = (s[1][iy], ds[1][iy]);
        self.iy += 1;
        if self.iy == self.y.end {
            self.iy = self.y.start;
            self.iz += 1;
        }
        Some(NodeLine {
            first: self.base + iz * sep.node_stride[2] + iy * sep.node_stride[1],
            s: &s[0],
            ds: &ds[0],
            syz: sy * sz,
            dsy_sz: dsy * sz,
            sy_dsz: sy * dsz,
            x_mask: self.x_mask,
        })
    }
}

/// Separable storage: per particle the first node of a window of `width` nodes per axis, which
/// nodes of the window it includes, and `D::N` axis rows over the window, weights and
/// derivatives apart.
///
/// The window has the same width for every particle (the family's nodes per axis), the
/// excluded nodes at its ends carrying zero weights: every stage then runs loops of a fixed
/// trip count, which the processor predicts, where the included count (2 or 3 for uGIMP)
/// changes from particle to particle at random as particles cross the support edges.
#[derive(Debug, Clone, Default)]
struct Separable {
    /// Nodes per axis of every window.
    width: usize,
    /// First node of each particle's window.
    base: Vec<u32>,
    /// Per axis, bit k set when window node k is included.
    included: Vec<[u8; 4]>,
    /// `D::N` rows of s_a per particle.
    s: AxisRows,
    /// `D::N` rows of ds_a/dx_a per particle.
    ds: AxisRows,
    /// Node stride per axis, copied from the grid.
    node_stride: [usize; 3],
}

/// Listed storage: per particle up to `stride` nodes with S, G and hoop factors.
#[derive(Debug, Clone)]
struct Listed<D: Dim> {
    stride: usize,
    count: Vec<u16>,
    node: Vec<u32>,
    s: Vec<f64>,
    g: Vec<D::Vector>,
    /// Axisymmetric hoop factors, empty in other analyses.
    hoop: Vec<f64>,
}

/// Per-particle shape functions of the current step, in the layout the family and grid allow.
#[derive(Debug, Clone)]
pub struct ShapeBuffers<D: Dim> {
    separable: Option<Separable>,
    listed: Listed<D>,
}

impl<D: Dim> ShapeBuffers<D> {
    /// Buffers for `n` particles of shape family `shape` on `grid`; `axisymmetric` adds the hoop
    /// factors. The separable layout is chosen wherever the family allows it.
    pub fn new(shape: ShapeFunction, grid: &RegularGrid<D>, n: usize, axisymmetric: bool) -> Self {
        let separable = !shape.is_cpdi() && !grid.is_tartan() && !axisymmetric;
        Self::with_layout(shape, grid, n, axisymmetric, separable)
    }

    /// Buffers in the separable layout when `separable` (which the family and grid must
    /// allow), else listed; for tests that compare the two.
    pub(crate) fn with_layout(
        shape: ShapeFunction,
        grid: &RegularGrid<D>,
        n: usize,
        axisymmetric: bool,
        separable: bool,
    ) -> Self {
        let listed_n = if separable { 0 } else { n };
        let stride = shape.stride(D::N);
        let mut node_stride = [0; 3];
        node_stride[..D::N].copy_from_slice(grid.node_stride.as_ref());
        ShapeBuffers {
            separable: separable.then(|| Separable {
                width: shape.nodes_per_axis(),
                base: vec![0; n],
                included: vec![[0; 4]; n],
                s: AxisRows::new(n * D::N * shape.nodes_per_axis()),
                ds: AxisRows::new(n * D::N * shape.nodes_per_axis()),
                node_stride,
            }),
            listed: Listed {
                stride,
                count: vec![0; listed_n],
                node: vec![0; listed_n * stride],
                s: vec![0.0; listed_n * stride],
                g: vec![D::Vector::default(); listed_n * stride],
                hoop: if axisymmetric {
                    vec![0.0; listed_n * stride]
                } else {
                    Vec::new()
                },
            },
        }
    }

    /// Line access when the buffers are separable (`None` for the listed layout).
    #[inline(always)]
    pub fn lines(&self) -> Option<Lines<'_, D>> {
        self.separable.as_ref().map(|separable| Lines {
            separable,
            _dim: std::marker::PhantomData,
        })
    }

    /// True when the buffers carry axisymmetric hoop factors.
    #[inline(always)]
    pub fn is_axisymmetric(&self) -> bool {
        !self.listed.hoop.is_empty()
    }

    /// Bytes held by the buffers.
    pub fn memory_bytes(&self) -> usize {
        fn bytes<T>(v: &[T]) -> usize {
            std::mem::size_of_val(v)
        }
        let l = &self.listed;
        let listed = bytes(&l.count) + bytes(&l.node) + bytes(&l.s) + bytes(&l.g) + bytes(&l.hoop);
        listed
            + self.separable.as_ref().map_or(0, |s| {
                bytes(&s.base) + bytes(&s.included) + s.s.bytes() + s.ds.bytes()
            })
    }

    /// In a pass over the particles in index order, asks for the shape functions of the
    /// particle [`PARTICLE_ORDER_AHEAD`] places on ([`Self::prefetch`]).
    #[inline(always)]
    pub fn prefetch_ahead(&self, p: usize, reads: ShapeReads) {
        self.prefetch(p + PARTICLE_ORDER_AHEAD, reads);
    }

    /// Prefetches what a stage reads first of particle `p`'s shape functions: its rows, window
    /// start and inclusion masks, or the start of its node list; the derivatives only when
    /// the stage `reads` them.
    #[inline(always)]
    pub fn prefetch(&self, p: usize, reads: ShapeReads) {
        let gradients = reads == ShapeReads::WeightsAndGradients;
        match &self.separable {
            Some(sep) => {
                // A particle's rows (32–96 bytes) lie on at most two lines: those of their
                // first and last values.
                let rows = sep.rows_of::<D>(p);
                let rows = |values: &AxisRows| {
                    prefetch(values.as_slice(), rows.start);
                    prefetch(values.as_slice(), rows.end - 1);
                };
                rows(&sep.s);
                if gradients {
                    rows(&sep.ds);
                }
                prefetch(&sep.base, p);
                prefetch(&sep.included, p);
            }
            None => {
                let l = &self.listed;
                let start = p * l.stride;
                prefetch(&l.count, p);
                prefetch(&l.node, start);
                prefetch(&l.s, start);
                if gradients {
                    prefetch(&l.g, start);
                }
            }
        }
    }

    /// Calls `f` for every node particle `p` includes, x fastest, with its S, G and hoop factor.
    #[inline(always)]
    pub fn visit(&self, p: usize, mut f: impl FnMut(NodeShape<D>)) {
        match &self.separable {
            Some(sep) => sep.visit::<D>(p, f),
            None => {
                let l = &self.listed;
                let start = p * l.stride;
                let end = start + l.count[p] as usize;
                let hoop = |k: usize| if l.hoop.is_empty() { 0.0 } else { l.hoop[k] };
                for k in start..end {
                    f(NodeShape {
                        node: l.node[k] as usize,
                        s: l.s[k],
                        g: l.g[k],
                        hoop: hoop(k),
                        included: true,
                    });
                }
            }
        }
    }

    /// Fills the buffers for every particle from its start-of-step position, cell, half-size
    /// and deformation gradient (the domain CPDI families need). Fails when a CPDI domain node
    /// lies outside the grid, naming the lowest such particle whatever the thread count.
    ///
    /// # Panics
    /// When a node number lies outside `grid` (a defect of the shape layer: particles never
    /// sit in the border cells). The scatters rely on this check instead of checking every
    /// nodal write.
    pub fn compute(
        &mut self,
        options: ShapeOptions,
        grid: &RegularGrid<D>,
        particles: &ParticleSet<D>,
    ) -> Result<(), DomainLeftGrid> {
        let highest = match &mut self.separable {
            Some(sep) => {
                sep.compute(options.family, grid, particles);
                sep.highest_node::<D>()
            }
            None => {
                self.listed.compute(options, grid, particles)?;
                self.listed.node.par_iter().copied().max().unwrap_or(0) as usize
            }
        };
        assert!(
            particles.is_empty() || highest < grid.node_count(),
            "shape functions reach node {highest}, outside the grid ({} nodes)",
            grid.node_count()
        );
        Ok(())
    }
}

/// What a shape family may read of particle `p`.
#[inline(always)]
fn domain_of<D: Dim>(particles: &ParticleSet<D>, p: usize) -> ParticleDomain<'_, D> {
    ParticleDomain {
        position: &particles.position[p],
        cell: particles.cell[p] as usize,
        half_size: &particles.half_size[p],
        def_grad: particles.def_grad[p].to_matrix(),
    }
}

/// The included lines along y and z (z: `0..1` in 2D) of a window with inclusion masks
/// `mask`.
///
/// Lines run over the included y and z nodes only, while each line runs over the whole
/// window width in x: a zero-weight node costs a full nodal update, and a particle n per
/// cell includes the third node per axis about half the time, so the fixed width on every
/// axis would visit 27 nodes in 3D where 19 on average carry weight. The x loop keeps its
/// fixed trip count, which the processor predicts.
#[inline(always)]
fn line_ranges<D: Dim>(mask: [u8; 4]) -> (Range<usize>, Range<usize>) {
    let range = |m: u8| m.trailing_zeros() as usize..(8 - m.leading_zeros()) as usize;
    let z = if D::N == 3 {
        range(mask[2 % D::N])
    } else {
        0..1
    };
    (range(mask[1]), z)
}

impl Separable {
    /// Where particle `p`'s axis rows lie in `s` and `ds`.
    #[inline(always)]
    fn rows_of<D: Dim>(&self, p: usize) -> Range<usize> {
        let per_particle = D::N * self.width;
        p * per_particle..(p + 1) * per_particle
    }

    /// Particle `p`'s axis rows, s and ds, for windows of width `W` (which must be
    /// `self.width`: another `W` reads other particles' rows).
    #[inline(always)]
    fn rows<D: Dim, const W: usize>(&self, p: usize) -> (&[[f64; W]], &[[f64; W]]) {
        assert_eq!(W, self.width, "W is the window width");
        self.check_particle::<D>(p);
        let rows = p * D::N * W..(p + 1) * D::N * W;
        // SAFETY: p is one of the particles and W the width (both checked): p's D::N rows of
        // W values lie in both arrays.
        let (s, ds) = unsafe {
            (
                self.s.as_slice().get_unchecked(rows.clone()),
                self.ds.as_slice().get_unchecked(rows),
            )
        };
        (s.as_chunks::<W>().0, ds.as_chunks::<W>().0)
    }

    /// Panics unless `p` is one of the particles. The per-particle arrays (window starts,
    /// inclusion masks, s and ds rows) are made together for the same particles and never
    /// resized, so that one check covers every read of `p`'s entries: a check per array cost
    /// about 25 instructions per particle in a 2D FLIP step, 50 in 3D (cachegrind).
    #[inline(always)]
    fn check_particle<D: Dim>(&self, p: usize) {
        assert!(p < self.base.len(), "particle {p} beyond the shape buffers");
        debug_assert!(
            self.included.len() == self.base.len()
                && self.s.len == self.base.len() * D::N * self.width
                && self.ds.len == self.s.len
        );
    }

    /// Particle `p`'s window start and inclusion masks, unchecked.
    ///
    /// # Safety
    /// `p` is one of the particles (as [`Self::check_particle`] asserts).
    #[inline(always)]
    unsafe fn base_and_masks(&self, p: usize) -> (usize, [u8; 4]) {
        debug_assert!(p < self.base.len());
        // SAFETY: p is one of the particles (the caller's contract), which both arrays hold.
        unsafe {
            (
                *self.base.get_unchecked(p) as usize,
                *self.included.get_unchecked(p),
            )
        }
    }

    /// Dispatches on the window width once per particle (always the same branch), so that each
    /// width runs fully unrolled loops.
    #[inline(always)]
    fn visit<D: Dim>(&self, p: usize, f: impl FnMut(NodeShape<D>)) {
        match self.width {
            2 => self.visit_window::<D, 2>(p, f),
            3 => self.visit_window::<D, 3>(p, f),
            _ => self.visit_window::<D, 4>(p, f),
        }
    }

    #[inline(always)]
    fn visit_window<D: Dim, const W: usize>(&self, p: usize, mut f: impl FnMut(NodeShape<D>)) {
        let lines = Lines::<D> {
            separable: self,
            _dim: std::marker::PhantomData,
        };
        // In 2D s_y ds_z = 0, so the products below are those of the planar G.
        for line in lines.of::<W>(p) {
            for ix in 0..W {
                let (sx, dsx) = (line.s[ix], line.ds[ix]);
                let mut g = D::Vector::default();
                g[0] = dsx * line.syz;
                g[1] = sx * line.dsy_sz;
                if D::N == 3 {
                    g[2 % D::N] = sx * line.sy_dsz;
                }
                f(NodeShape {
                    node: line.first + ix,
                    s: sx * line.syz,
                    g,
                    hoop: 0.0,
                    included: (line.x_mask >> ix) & 1 != 0,
                });
            }
        }
    }

    /// The highest node number any window reaches.
    fn highest_node<D: Dim>(&self) -> usize {
        let reach: usize = (0..D::N)
            .map(|a| (self.width - 1) * self.node_stride[a])
            .sum();
        self.base.par_iter().copied().max().unwrap_or(0) as usize + reach
    }

    /// Fills the windows of every particle; each family gets its own copy of the loops, with
    /// the weight function inlined (`family` returns a constant, so that its closure type,
    /// and with it the copy, differs per family) and its window width a constant.
    fn compute<D: Dim>(
        &mut self,
        family: ShapeFunction,
        grid: &RegularGrid<D>,
        particles: &ParticleSet<D>,
    ) {
        use ShapeFunction as F;
        let (g, pts) = (grid, particles);
        match family {
            F::Classic => self.fill::<D, 2>(g, pts, || F::Classic),
            F::UGimp => self.fill::<D, 3>(g, pts, || F::UGimp),
            F::B2Spline => self.fill::<D, 3>(g, pts, || F::B2Spline),
            F::B2Gimp => self.fill::<D, 4>(g, pts, || F::B2Gimp),
            F::LCpdi | F::QCpdi | F::B2Cpdi => unreachable!("CPDI uses the listed layout"),
        }
    }

    /// Fills the windows [`BATCH`] particles at a time ([`fill_batch`]); the last, shorter
    /// group and any group with a particle outside the grid go particle by particle
    /// ([`fill_one`], the same bits).
    #[inline(always)]
    fn fill<D: Dim, const W: usize>(
        &mut self,
        grid: &RegularGrid<D>,
        particles: &ParticleSet<D>,
        family: impl Fn() -> ShapeFunction + Sync,
    ) {
        assert_eq!(family().nodes_per_axis(), W, "{:?} windows", family());
        let (node_stride, group_rows) = (self.node_stride, BATCH * D::N * W);
        let rows = self.s.as_mut_slice().par_chunks_mut(group_rows);
        let rows = rows.zip(self.ds.as_mut_slice().par_chunks_mut(group_rows));
        self.base
            .par_chunks_mut(BATCH)
            .zip(self.included.par_chunks_mut(BATCH))
            .zip(rows)
            .enumerate()
            .with_min_len(64)
            .for_each(|(b, ((base, included), (s, ds)))| {
                let input = FillInput {
                    family: family(),
                    grid,
                    particles,
                    node_stride,
                };
                let first = b * BATCH;
                if !fill_batch::<D, W>(
                    &input,
                    first,
                    (&mut *base, &mut *included, &mut *s, &mut *ds),
                ) {
                    for (i, base) in base.iter_mut().enumerate() {
                        let rows = i * D::N * W..(i + 1) * D::N * W;
                        let rows = (&mut s[rows.clone()], &mut ds[rows]);
                        *base = fill_one::<D, W>(&input, first + i, &mut included[i], rows);
                    }
                }
            });
    }
}

/// What filling a window reads: the family (a constant in each copy of the fill loop), the
/// grid, the particles and the grid's node strides.
struct FillInput<'a, D: Dim> {
    family: ShapeFunction,
    grid: &'a RegularGrid<D>,
    particles: &'a ParticleSet<D>,
    node_stride: [usize; 3],
}

/// Particle `p`'s window: returns its first node, sets its inclusion masks and axis rows
/// (s, ds: `D::N` rows of the window width `W` each).
#[inline(always)]
fn fill_one<D: Dim, const W: usize>(
    input: &FillInput<'_, D>,
    p: usize,
    included: &mut [u8; 4],
    (s, ds): (&mut [f64], &mut [f64]),
) -> u32 {
    let grid = input.grid;
    let (idx, xi, ell) = natural_coordinates(grid, &domain_of(input.particles, p));
    let mut first = grid.node_number(&idx) as isize;
    let windows = input.family.windows(D::N, &xi, &ell);
    for (a, w) in windows.iter().enumerate().take(D::N) {
        let scale = 2.0 * grid.inv_h[a];
        let row = a * W..(a + 1) * W;
        s[row.clone()].copy_from_slice(&w.s[..W]);
        ds[row].copy_from_slice(&w.ds.map(|d| d * scale)[..W]);
        included[a] = w.included;
        first += w.start * input.node_stride[a] as isize;
    }
    first as u32
}

/// A group's first nodes, inclusion masks and axis rows (s, ds).
type GroupOut<'a> = (
    &'a mut [u32],
    &'a mut [[u8; 4]],
    &'a mut [f64],
    &'a mut [f64],
);

/// The windows of the [`BATCH`] particles from `first` on, one per lane, with the arithmetic
/// of [`fill_one`] (the same bits); false, writing nothing, when the group is shorter or one
/// of its particles lies outside the grid.
#[inline(always)]
fn fill_batch<D: Dim, const W: usize>(
    input: &FillInput<'_, D>,
    first: usize,
    (base, included, s_rows, ds_rows): GroupOut<'_>,
) -> bool {
    let FillInput {
        family,
        grid,
        particles,
        node_stride,
    } = *input;
    if base.len() < BATCH {
        return false;
    }
    let position = &particles.position[first..first + BATCH];
    let half_size = &particles.half_size[first..first + BATCH];
    let mut natural = [(F64x8::splat(0.0), F64x8::splat(0.0), F64x8::splat(0.0)); 3];
    for (a, natural) in natural.iter_mut().enumerate().take(D::N) {
        let x = F64x8::from_array(std::array::from_fn(|i| position[i][a]));
        let half = F64x8::from_array(std::array::from_fn(|i| half_size[i][a]));
        match natural_coordinates_batch(grid, a, x, half) {
            Some(n) => *natural = n,
            None => return false,
        }
    }
    // Node numbers as floats: exact integers far below 2^53.
    let mut node = F64x8::splat(0.0);
    for (a, &(cell, xi, ell)) in natural.iter().enumerate().take(D::N) {
        let window = family.window_batch(xi, ell);
        let scale = F64x8::splat(2.0 * grid.inv_h[a]);
        let start = F64x8::select(window.later, F64x8::splat(0.0), F64x8::splat(-1.0));
        node = node + (cell + start) * F64x8::splat(node_stride[a] as f64);
        let ds = window.ds;
        let ds = [ds[0] * scale, ds[1] * scale, ds[2] * scale, ds[3] * scale];
        let transposed = F64x8::transpose_rows(&window.s, &ds);
        let per_particle = D::N * W;
        let rows = s_rows
            .chunks_exact_mut(per_particle)
            .zip(ds_rows.chunks_exact_mut(per_particle));
        let particles = rows.zip(included.iter_mut());
        for (i, (row, ((s, ds), included))) in transposed.iter().zip(particles).enumerate() {
            // Lanes 0–3 hold s over the four candidates, 4–7 ds; those past W are zero.
            let lanes = row.to_array();
            let at = a * W..(a + 1) * W;
            s[at.clone()].copy_from_slice(&lanes[..W]);
            ds[at].copy_from_slice(&lanes[4..4 + W]);
            included[a] = (window.included >> (4 * i)) as u8 & 0xF;
        }
    }
    for (base, node) in base.iter_mut().zip(node.to_array()) {
        *base = node as u32;
    }
    true
}

impl<D: Dim> Listed<D> {
    fn compute(
        &mut self,
        options: ShapeOptions,
        grid: &RegularGrid<D>,
        particles: &ParticleSet<D>,
    ) -> Result<(), DomainLeftGrid> {
        let stride = self.stride;
        let first_outside = LowestParticle::default();
        let record = |p: usize, found: Result<usize, DomainNodeOutside>| match found {
            Ok(k) => k as u16,
            Err(DomainNodeOutside) => {
                first_outside.flag(p);
                0
            }
        };
        let parts = self
            .count
            .par_iter_mut()
            .zip(self.node.par_chunks_mut(stride))
            .zip(self.s.par_chunks_mut(stride))
            .zip(self.g.par_chunks_mut(stride))
            .enumerate()
            .with_min_len(256);
        if self.hoop.is_empty() {
            parts.for_each(|(p, (((count, nodes), s), g))| {
                let domain = domain_of(particles, p);
                *count = record(p, particle_shape::<D>(options, grid, &domain, nodes, s, g));
            });
        } else {
            // Axisymmetric analyses allow Classic, uGIMP and lCPDI (validated).
            parts.zip(self.hoop.par_chunks_mut(stride)).for_each(
                |((p, (((count, nodes), s), g)), hoop)| {
                    let domain = domain_of(particles, p);
                    let found = if options.family.is_cpdi() {
                        cpdi::particle_shape::<D>(
                            options.family,
                            options.cpdi_rcrit,
                            grid,
                            &domain,
                            nodes,
                            s,
                            g,
                            Some(hoop),
                        )
                    } else {
                        Ok(axisymmetric::particle_shape::<D>(
                            options.family,
                            grid,
                            &domain,
                            nodes,
                            s,
                            g,
                            hoop,
                        ))
                    };
                    *count = record(p, found);
                },
            );
        }
        match first_outside.lowest() {
            None => Ok(()),
            Some(particle) => Err(DomainLeftGrid { particle }),
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    //! The separable layout gives the same nodes, S and G as the listed one.

    use super::*;
    use crate::dim::{D2, D3};
    use crate::model::{AxisSpec, GridSpec};
    use crate::particles::NewParticle;

    /// A grid with unequal cell sizes per axis (1, 1.25, 1.5) and `count` particles scattered
    /// over its interior with 1 to 3 points per cell side, for tests that compare layouts.
    pub(crate) fn scattered_particles<D: Dim>(count: usize) -> (RegularGrid<D>, ParticleSet<D>) {
        let axes = (0..D::N)
            .map(|a| AxisSpec::with_cell_size(0.0, 8.0, 1.0 + 0.25 * a as f64))
            .collect();
        let grid = RegularGrid::<D>::new(&GridSpec::regular(axes, 1.0)).unwrap();
        let mut pts = ParticleSet::<D>::default();
        for k in 0..count {
            let (mut x, mut half) = (D::Vector::default(), D::Vector::default());
            for a in 0..D::N {
                let f = ((k * (7 + 3 * a) + a) % 41) as f64 / 41.0;
                x[a] = grid.user_min[a] + (1.5 + 3.0 * f) * grid.h[a];
                half[a] = 0.5 * grid.h[a] / (1 + k % 3) as f64;
            }
            let cell = grid.cell_number(&grid.cell_of(&x).unwrap()) as u32;
            pts.push(NewParticle {
                position: x,
                velocity: D::Vector::default(),
                mass: 1.0 + 0.1 * k as f64,
                half_size: half,
                thickness: 1.0,
                material: 0,
                angle: 0.0,
                cell,
                temperature: 0.0,
            });
        }
        (grid, pts)
    }

    /// Separable buffers of `family` over [`scattered_particles`], their particle count, and
    /// the number of nodes up to the farthest one a window line reaches: a nodal field of that
    /// length makes the lines there exercise the four-lane gathers' field-end path.
    pub(crate) fn separable_lines<D: Dim>(
        family: ShapeFunction,
    ) -> (ShapeBuffers<D>, usize, usize) {
        let (grid, pts) = scattered_particles::<D>(60);
        let mut shapes = ShapeBuffers::with_layout(family, &grid, pts.len(), false, true);
        shapes.compute(family.into(), &grid, &pts).unwrap();
        let lines = shapes.lines().expect("separable buffers");
        let end = crate::shape::with_window_width!(lines.width(), W => (0..pts.len())
            .flat_map(|p| lines.of::<W>(p).map(|line| line.first + W))
            .max()
            .unwrap());
        (shapes, pts.len(), end)
    }

    /// [`separable_lines`] in 3D with a nodal vector field (components varying from node to
    /// node) that ends at the farthest node a window line reaches.
    pub(crate) fn three_d_lines_and_field(
        family: ShapeFunction,
    ) -> (ShapeBuffers<D3>, usize, Vec<[f64; 3]>) {
        let (shapes, count, end) = separable_lines::<D3>(family);
        let field = (0..end)
            .map(|i| {
                [
                    (i % 7) as f64 - 3.0,
                    (i % 5) as f64 * 0.5,
                    (i % 3) as f64 + 0.25,
                ]
            })
            .collect();
        (shapes, count, field)
    }

    fn check<D: Dim>(family: ShapeFunction) {
        let (grid, pts) = scattered_particles::<D>(40);
        let n = pts.len();
        let mut separable = ShapeBuffers::new(family, &grid, n, false);
        assert!(separable.separable.is_some());
        separable.compute(family.into(), &grid, &pts).unwrap();
        let mut listed = ShapeBuffers::with_layout(family, &grid, n, false, false);
        listed.compute(family.into(), &grid, &pts).unwrap();
        for p in 0..n {
            let (mut a, mut b) = (Vec::new(), Vec::new());
            separable.visit(p, |c| {
                if c.included {
                    a.push(c)
                } else {
                    assert_eq!((c.s, c.g), (0.0, D::Vector::default()));
                }
            });
            listed.visit(p, |c| b.push(c));
            assert_eq!(a.len(), b.len(), "{family:?} particle {p}");
            for (x, y) in a.iter().zip(&b) {
                assert_eq!(x.node, y.node, "{family:?} particle {p}");
                assert!((x.s - y.s).abs() <= 1e-15, "{family:?} S");
                for d in 0..D::N {
                    assert!((x.g[d] - y.g[d]).abs() <= 1e-14 * (1.0 + y.g[d].abs()));
                }
            }
        }
    }

    /// The batched fill gives every particle the bits of the per-particle fill: 43 particles
    /// (five full groups and a short one), one group holding a particle outside the grid (its
    /// cell then comes from the cell number).
    fn check_batches<D: Dim>(family: ShapeFunction) {
        let (grid, mut pts) = scattered_particles::<D>(43);
        pts.position[13][0] = grid.max[0] + 0.25 * grid.h[0];
        let mut shapes = ShapeBuffers::new(family, &grid, pts.len(), false);
        shapes.compute(family.into(), &grid, &pts).unwrap();
        let sep = shapes.separable.as_ref().unwrap();
        for p in 0..pts.len() {
            let (mut included, mut s, mut ds) = ([0u8; 4], [0.0; 12], [0.0; 12]);
            let input = FillInput {
                family,
                grid: &grid,
                particles: &pts,
                node_stride: sep.node_stride,
            };
            let per_particle = D::N * family.nodes_per_axis();
            let rows = (&mut s[..per_particle], &mut ds[..per_particle]);
            let base = crate::shape::with_window_width!(family.nodes_per_axis(), W => {
                fill_one::<D, W>(&input, p, &mut included, rows)
            });
            assert_eq!(sep.base[p], base, "{family:?} particle {p}");
            assert_eq!(sep.included[p], included, "{family:?} particle {p}");
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            let got = sep.rows_of::<D>(p);
            let (got_s, got_ds) = (&sep.s.as_slice()[got.clone()], &sep.ds.as_slice()[got]);
            assert_eq!(
                bits(got_s),
                bits(&s[..per_particle]),
                "{family:?} particle {p}"
            );
            assert_eq!(
                bits(got_ds),
                bits(&ds[..per_particle]),
                "{family:?} particle {p}"
            );
        }
    }

    #[test]
    fn batched_windows_match_the_per_particle_ones_bit_for_bit() {
        for family in crate::shape::TENSOR_FAMILIES {
            check_batches::<D2>(family);
            check_batches::<D3>(family);
        }
    }

    #[test]
    fn separable_layout_matches_the_listed_one_for_every_tensor_family() {
        for family in crate::shape::TENSOR_FAMILIES {
            check::<D2>(family);
            check::<D3>(family);
        }
    }
}
