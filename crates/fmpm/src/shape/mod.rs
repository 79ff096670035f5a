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
mod classic;
pub mod cpdi;
mod lcpdi;
mod qcpdi;
pub mod tartan_gimp;
mod ugimp;

use crate::dim::Dim;
use crate::grid::RegularGrid;
use crate::model::ShapeFunction;
use crate::particles::ParticleSet;
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};

pub use cpdi::DomainNodeOutside;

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
    /// `ell` (= 1/n for n points per cell side). The CPDI families are no tensor product of a
    /// 1D function: they give no weights here.
    #[inline(always)]
    pub fn axis_weights(self, xi: f64, ell: f64) -> AxisWeights {
        let mut w = AxisWeights::default();
        match self {
            ShapeFunction::LCpdi | ShapeFunction::QCpdi | ShapeFunction::B2Cpdi => {}
            ShapeFunction::Classic => {
                for &(node, off) in &CANDIDATES[1..3] {
                    let (s, ds) = classic::weight(xi, node);
                    w.push(off, s, ds);
                }
            }
            family => {
                for &(node, off) in &CANDIDATES {
                    let t = xi - node;
                    let included = match family {
                        ShapeFunction::UGimp => ugimp::weight(t, ell),
                        ShapeFunction::B2Spline => b2spline::weight(t),
                        ShapeFunction::B2Gimp => b2gimp::weight(t, ell),
                        ShapeFunction::Classic
                        | ShapeFunction::LCpdi
                        | ShapeFunction::QCpdi
                        | ShapeFunction::B2Cpdi => unreachable!("handled above"),
                    };
                    if let Some((s, ds)) = included {
                        w.push(off, s, ds);
                    }
                }
            }
        }
        w
    }
}

/// Per-particle node lists, weights and gradients, with a fixed stride per family.
#[derive(Debug, Clone)]
pub struct ShapeBuffers<D: Dim> {
    /// Slots per particle.
    pub stride: usize,
    /// Number of nodes each particle includes.
    pub count: Vec<u16>,
    /// Node numbers, `stride` per particle.
    pub node: Vec<u32>,
    /// S_ip, `stride` per particle.
    pub s: Vec<f64>,
    /// G_ip = ∇S_ip, `stride` per particle.
    pub g: Vec<D::Vector>,
    /// Axisymmetric hoop factor (N/r)_ip, `stride` per particle (empty in other analyses).
    pub hoop: Vec<f64>,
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

impl<D: Dim> ShapeBuffers<D> {
    /// Buffers for `n` particles with shape family `shape` ([`ShapeFunction::stride`] slots
    /// each); `axisymmetric` adds the hoop factors.
    pub fn new(shape: ShapeFunction, n: usize, axisymmetric: bool) -> Self {
        let stride = shape.stride(D::N);
        ShapeBuffers {
            stride,
            count: vec![0; n],
            node: vec![0; n * stride],
            s: vec![0.0; n * stride],
            g: vec![D::Vector::default(); n * stride],
            hoop: if axisymmetric {
                vec![0.0; n * stride]
            } else {
                Vec::new()
            },
        }
    }

    /// The hoop factors (N/r)_ip of particle `p` (axisymmetric analyses only).
    #[inline(always)]
    pub fn hoop_of(&self, p: usize) -> &[f64] {
        let start = p * self.stride;
        &self.hoop[start..start + self.count[p] as usize]
    }

    /// The included nodes of particle `p` with their S and G.
    #[inline(always)]
    pub fn of(&self, p: usize) -> (&[u32], &[f64], &[D::Vector]) {
        let start = p * self.stride;
        let end = start + self.count[p] as usize;
        (
            &self.node[start..end],
            &self.s[start..end],
            &self.g[start..end],
        )
    }

    /// Fills the buffers for every particle from its start-of-step position, cell, half-size
    /// and deformation gradient (the domain CPDI families need). Fails when a CPDI domain node
    /// lies outside the grid, naming the lowest such particle whatever the thread count.
    pub fn compute(
        &mut self,
        options: ShapeOptions,
        grid: &RegularGrid<D>,
        particles: &ParticleSet<D>,
    ) -> Result<(), DomainLeftGrid> {
        let stride = self.stride;
        let domain = |p: usize| ParticleDomain {
            position: &particles.position[p],
            cell: particles.cell[p] as usize,
            half_size: &particles.half_size[p],
            def_grad: &particles.def_grad[p],
        };
        let first_outside = AtomicUsize::new(usize::MAX);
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
                *count = match particle_shape::<D>(options, grid, &domain(p), nodes, s, g) {
                    Ok(k) => k as u16,
                    Err(DomainNodeOutside) => {
                        first_outside.fetch_min(p, Ordering::Relaxed);
                        0
                    }
                };
            });
        } else {
            // Axisymmetric analyses allow Classic, uGIMP and lCPDI (validated).
            parts.zip(self.hoop.par_chunks_mut(stride)).for_each(
                |((p, (((count, nodes), s), g)), hoop)| {
                    let found = if options.family.is_cpdi() {
                        cpdi::particle_shape::<D>(
                            options.family,
                            options.cpdi_rcrit,
                            grid,
                            &domain(p),
                            nodes,
                            s,
                            g,
                            Some(hoop),
                        )
                    } else {
                        Ok(axisymmetric::particle_shape::<D>(
                            options.family,
                            grid,
                            &domain(p),
                            nodes,
                            s,
                            g,
                            hoop,
                        ))
                    };
                    *count = match found {
                        Ok(k) => k as u16,
                        Err(DomainNodeOutside) => {
                            first_outside.fetch_min(p, Ordering::Relaxed);
                            0
                        }
                    };
                },
            );
        }
        match first_outside.into_inner() {
            usize::MAX => Ok(()),
            particle => Err(DomainLeftGrid { particle }),
        }
    }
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
    pub def_grad: &'a [f64; 9],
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
        xi[a] = (2.0 * x[a] - lo - hi) / grid.h[a];
        ell[a] = 2.0 * particle.half_size[a] / grid.h[a];
    }
    (idx, xi, ell)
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

/// sign(t) as NairnMPM uses it: +1 for t > 0, −1 otherwise.
#[inline(always)]
fn sign(t: f64) -> f64 {
    if t > 0.0 {
        1.0
    } else {
        -1.0
    }
}

#[cfg(test)]
mod tests;
