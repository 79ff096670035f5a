//! CPDI: convected particle domain interpolation (lCPDI, qCPDI, B2CPDI).
//!
//! GIMP averages a grid function N_i over the particle's domain Ω_p. CPDI approximates that
//! integral over the *deformed* domain by first interpolating N_i on Ω_p from its values at a
//! few domain nodes c with the shape functions M_c of one isoparametric element that maps Ω_p:
//!
//! N_i(x) ≈ Σ_c N_i(x_c) M_c(x),  so
//! S_ip = (1/V_p) ∫_Ω_p N_i dV ≈ Σ_c w_c N_i(x_c),  w_c = (1/V_p) ∫_Ω_p M_c dV,
//! G_ip = (1/V_p) ∫_Ω_p ∇N_i dV ≈ Σ_c g_c N_i(x_c),  g_c = (1/V_p) ∫_Ω_p ∇M_c dV.
//!
//! **The domain** (`nairnmpm-behaviour-cpdi-axisym-tartan.md` §1.2): at the start of every step
//! the undeformed half-sizes l_a and the current deformation gradient F give the half-edge
//! vectors r_a = F (l_a e_a) (in 2D the in-plane 2×2 block of F), so Ω_p is the parallelogram
//! (parallelepiped) x_p + Σ_a ξ_a r_a, ξ ∈ [−1, 1]^D. It is held fixed for the whole step.
//!
//! **Truncation** (`<CPDIrcrit>` ρ, §1.3; Homel, Brannon & Guilkey, "Controlling the onset of
//! numerical fracture in parallelized implementations of the material point method (MPM) with
//! convective particle domain interpolation (CPDI) domain scaling", IJNME 107, 31–48 (2016),
//! Eqs. (4)–(11)): with ρ_c = ρ × (smallest cell side), each half-diagonal longer than ρ_c is
//! shortened to ρ_c, keeping its direction, and the edges are rebuilt from the half-diagonals:
//! * 2D: a = r1 + r2, b = r1 − r2; then r1 = (a + b)/2, r2 = (a − b)/2;
//! * 3D: a = r1 + r2 + r3, b = r1 − r2 + r3, c = −r1 + r2 + r3, d = −r1 − r2 + r3; then
//!   r1 = (a + b − c − d)/4, r2 = (a − b + c − d)/4, r3 = (a + b + c + d)/4.
//!
//! (Axisymmetric lCPDI shrinks the domain to the r = 0 axis before this, and adds hoop weights
//! z_c; it is not implemented yet, but would be one more step on the `SemiSides` and one more
//! weight per domain node.)
//!
//! **Domain nodes and weights**: `lcpdi.rs` (the 4 or 8 corners: lCPDI and B2CPDI) and
//! `qcpdi.rs` (9 nodes of a biquadratic map, 2D).
//!
//! **Grid functions at a domain node** (§1.5): the node's cell is found with the ordinary
//! half-open rule, then N_i(x_c) are the cell's bilinear (trilinear) functions (lCPDI, qCPDI)
//! or the quadratic B-splines of the 3 (3×3, 3×3×3) nodes around it (`b2cpdi.rs`).
//! A value below 10⁻¹⁵ is dropped, which decides the nodes a particle includes. A node reached
//! from several domain nodes gets the sum of their contributions: the particle's list holds each
//! node once.
//!
//! **Leaving the grid**: domain nodes may lie in the border ring, but one outside the padded grid
//! stops the run ("A CPDI particle domain node has left the grid", §1.5). For B2CPDI, a domain
//! node in the outer half of a border cell would need a node beyond the grid; fmpm stops the
//! run there too (the spec is silent), so no index ever leaves the grid.
//!
//! **Buffer size**: a particle's list can hold at most (domain nodes) × (grid nodes per domain
//! node) distinct nodes: 16 (lCPDI 2D), 64 (lCPDI 3D), 36 (qCPDI), 36 (B2CPDI 2D) and
//! 216 (B2CPDI 3D), whatever the deformation. [`ShapeFunction::stride`] reserves exactly that, so
//! the merged list always fits; an undeformed domain uses 9 (27) of them, or 16 (64) for
//! B2CPDI.
//!
//! Sadeghirad, Brannon & Burghardt, "A convected particle domain interpolation technique to
//! extend applicability of the material point method for problems involving massive
//! deformations", IJNME 86, 1435–1456 (2011) (lCPDI); Sadeghirad, Brannon & Guilkey,
//! "Second-order convected particle domain interpolation (CPDI2) with enrichment for weak
//! discontinuities at material interfaces", IJNME 95, 928–952 (2013) (the quadratic map);
//! `mpm-methods-and-simulation-timing.md`, "Convected Particle Domain Integration".

use super::{b2cpdi, lcpdi, qcpdi, ParticleDomain};
use crate::dim::Dim;
use crate::grid::RegularGrid;
use crate::model::ShapeFunction;

/// The most domain nodes of any family (qCPDI's 9).
pub(crate) const MAX_DOMAIN_NODES: usize = 9;

/// Grid-function values below this at a domain node are dropped (spec §1.5).
const DROP_BELOW: f64 = 1e-15;

/// A domain node of a particle's CPDI domain has left the padded grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DomainNodeOutside;

/// Half-edge vectors r_1, r_2 (, r_3) of the deformed domain, each padded to 3 components.
pub type SemiSides = [[f64; 3]; 3];

/// The domain nodes x_c of one particle with their weights w_c and gradient weights g_c.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct DomainNodes {
    /// Number of domain nodes.
    pub count: usize,
    /// Positions x_c.
    pub x: [[f64; 3]; MAX_DOMAIN_NODES],
    /// Weights w_c (they sum to 1).
    pub w: [f64; MAX_DOMAIN_NODES],
    /// Gradient weights g_c (they sum to 0, and Σ_c g_c ⊗ x_c = I).
    pub g: [[f64; 3]; MAX_DOMAIN_NODES],
    /// Axisymmetric hoop weights z_c, (N/r)_ip = Σ_c z_c N_i(x_c) (zero elsewhere).
    pub z: [f64; MAX_DOMAIN_NODES],
}

impl DomainNodes {
    /// Appends a domain node.
    #[inline(always)]
    pub fn push(&mut self, x: [f64; 3], w: f64, g: [f64; 3]) {
        self.x[self.count] = x;
        self.w[self.count] = w;
        self.g[self.count] = g;
        self.count += 1;
    }
}

/// r_a = F (l_a e_a): column a of F scaled by the half-size l_a (2D: the in-plane block).
#[inline]
pub fn semi_side_vectors<D: Dim>(half_size: &D::Vector, def_grad: &[f64; 9]) -> SemiSides {
    let mut r = [[0.0; 3]; 3];
    for (a, r_a) in r.iter_mut().enumerate().take(D::N) {
        for (b, r_ab) in r_a.iter_mut().enumerate().take(D::N) {
            *r_ab = half_size[a] * def_grad[3 * b + a];
        }
    }
    r
}

/// Shortens every half-diagonal longer than `rho_c` to that length and rebuilds the half-edges
/// (Homel et al. 2016); returns true when any was shortened.
pub fn truncate<D: Dim>(r: &mut SemiSides, rho_c: f64) -> bool {
    fn comb(r: &SemiSides, s: [f64; 3]) -> [f64; 3] {
        let mut v = [0.0; 3];
        for (k, v_k) in v.iter_mut().enumerate() {
            *v_k = s[0] * r[0][k] + s[1] * r[1][k] + s[2] * r[2][k];
        }
        v
    }
    fn clip(v: &mut [f64; 3], rho_c: f64) -> bool {
        let len = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        if len > rho_c {
            let f = rho_c / len;
            v.iter_mut().for_each(|x| *x *= f);
            true
        } else {
            false
        }
    }
    if D::N == 2 {
        let (mut a, mut b) = (comb(r, [1.0, 1.0, 0.0]), comb(r, [1.0, -1.0, 0.0]));
        let cut = clip(&mut a, rho_c) | clip(&mut b, rho_c);
        if cut {
            for k in 0..3 {
                r[0][k] = 0.5 * (a[k] + b[k]);
                r[1][k] = 0.5 * (a[k] - b[k]);
            }
        }
        cut
    } else {
        let mut a = comb(r, [1.0, 1.0, 1.0]);
        let mut b = comb(r, [1.0, -1.0, 1.0]);
        let mut c = comb(r, [-1.0, 1.0, 1.0]);
        let mut d = comb(r, [-1.0, -1.0, 1.0]);
        let cut =
            clip(&mut a, rho_c) | clip(&mut b, rho_c) | clip(&mut c, rho_c) | clip(&mut d, rho_c);
        if cut {
            for k in 0..3 {
                r[0][k] = 0.25 * (a[k] + b[k] - c[k] - d[k]);
                r[1][k] = 0.25 * (a[k] - b[k] + c[k] - d[k]);
                r[2][k] = 0.25 * (a[k] + b[k] + c[k] + d[k]);
            }
        }
        cut
    }
}

/// The grid functions sampled at domain nodes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum GridFunctions {
    /// The cell's linear (bilinear, trilinear) functions.
    Linear,
    /// Quadratic B-splines.
    B2,
}

/// Grid-function factors along one axis at one domain node.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct AxisSamples {
    /// Number of nodes.
    pub count: usize,
    /// Node index along the axis times the axis' node stride.
    pub offset: [usize; 3],
    /// The 1D factor of N_i.
    pub n: [f64; 3],
}

impl AxisSamples {
    #[inline(always)]
    pub fn push(&mut self, offset: usize, n: f64) {
        self.offset[self.count] = offset;
        self.n[self.count] = n;
        self.count += 1;
    }
}

/// The domain nodes and weights of `family` for the (possibly truncated) domain;
/// `axisymmetric` selects the r-weighted lCPDI weights and hoop factors.
#[inline]
pub(crate) fn domain_nodes<D: Dim>(
    family: ShapeFunction,
    x_p: &D::Vector,
    r: &SemiSides,
    axisymmetric: bool,
) -> DomainNodes {
    let mut out = DomainNodes::default();
    let x = D::to3(x_p);
    match family {
        ShapeFunction::QCpdi => qcpdi::domain_nodes(&x, r, &mut out),
        _ if D::N == 3 => lcpdi::domain_nodes_3d(&x, r, &mut out),
        _ if axisymmetric => lcpdi::domain_nodes_axisymmetric(&x, r, &mut out),
        _ => lcpdi::domain_nodes_2d(&x, r, &mut out),
    }
    out
}

/// Axisymmetric shrink (applied before CPDIrcrit): a domain reaching r ≤ 0 is scaled so that it
/// just touches the axis, r_1, r_2 ← s r_1, s r_2 with s = x_p/(|r_1x| + |r_2x|) (spec §1.3).
#[inline]
pub(crate) fn shrink_to_axis(r: &mut SemiSides, r_p: f64) {
    let reach = r[0][0].abs() + r[1][0].abs();
    if r_p - reach <= 0.0 && reach > 0.0 {
        let s = r_p / reach;
        for v in r.iter_mut().take(2) {
            for c in v.iter_mut() {
                *c *= s;
            }
        }
    }
}

/// Computes one particle's nodes, S and G for a CPDI family; returns the node count.
///
/// `rcrit` is the truncation radius ρ in cell units. The slices must hold
/// [`ShapeFunction::stride`] entries.
#[allow(clippy::too_many_arguments)]
pub(crate) fn particle_shape<D: Dim>(
    family: ShapeFunction,
    rcrit: Option<f64>,
    grid: &RegularGrid<D>,
    particle: &ParticleDomain<'_, D>,
    nodes: &mut [u32],
    s_out: &mut [f64],
    g_out: &mut [D::Vector],
    mut hoop_out: Option<&mut [f64]>,
) -> Result<usize, DomainNodeOutside> {
    let mut r = semi_side_vectors::<D>(particle.half_size, &particle.def_grad);
    let axisymmetric = hoop_out.is_some();
    if axisymmetric {
        shrink_to_axis(&mut r, particle.position[0]);
    }
    if let Some(rho) = rcrit {
        // ρ_c = ρ × the smallest side of the particle's current cell (spec §1.3).
        let idx = grid
            .cell_of(particle.position)
            .unwrap_or_else(|| grid.cell_indices(particle.cell));
        let side = (0..D::N)
            .map(|a| grid.cell_size(a, idx[a]))
            .fold(f64::INFINITY, f64::min);
        truncate::<D>(&mut r, rho * side);
    }
    let dn = domain_nodes::<D>(family, particle.position, &r, axisymmetric);
    let functions = if family == ShapeFunction::B2Cpdi {
        GridFunctions::B2
    } else {
        GridFunctions::Linear
    };
    let mut k = 0;
    for c in 0..dn.count {
        let x_c = D::from3(dn.x[c]);
        let idx = grid.cell_of(&x_c).ok_or(DomainNodeOutside)?;
        let mut axes = [AxisSamples::default(); 3];
        for a in 0..D::N {
            // The cell's node coordinates (min + i·h exactly on a regular grid; the tartan
            // grid's own lines otherwise, spec §2.4).
            let lo = grid.axis_nodes[a][idx[a]];
            let hi = grid.axis_nodes[a][idx[a] + 1];
            let xi = (2.0 * x_c[a] - lo - hi) / (hi - lo);
            let stride = grid.node_stride[a];
            axes[a] = match functions {
                GridFunctions::Linear => {
                    let mut s = AxisSamples::default();
                    s.push(idx[a] * stride, 0.5 * (1.0 - xi));
                    s.push((idx[a] + 1) * stride, 0.5 * (1.0 + xi));
                    s
                }
                GridFunctions::B2 => b2cpdi::axis_samples(xi, idx[a], grid.cells[a], stride)?,
            };
        }
        let (w_c, g_c) = (dn.w[c], &dn.g[c]);
        let z = if D::N == 3 {
            axes[2]
        } else {
            let mut one = AxisSamples::default();
            one.push(0, 1.0);
            one
        };
        for iz in 0..z.count {
            for iy in 0..axes[1].count {
                let nyz = axes[1].n[iy] * z.n[iz];
                let oyz = axes[1].offset[iy] + z.offset[iz];
                for ix in 0..axes[0].count {
                    let n = axes[0].n[ix] * nyz;
                    if n < DROP_BELOW {
                        continue;
                    }
                    let node = (axes[0].offset[ix] + oyz) as u32;
                    // Merge: a node reached from several domain nodes is listed once.
                    let j = match nodes[..k].iter().position(|&m| m == node) {
                        Some(j) => j,
                        None => {
                            nodes[k] = node;
                            s_out[k] = 0.0;
                            g_out[k] = D::Vector::default();
                            if let Some(h) = hoop_out.as_deref_mut() {
                                h[k] = 0.0;
                            }
                            k += 1;
                            k - 1
                        }
                    };
                    s_out[j] += w_c * n;
                    if let Some(h) = hoop_out.as_deref_mut() {
                        h[j] += dn.z[c] * n;
                    }
                    for a in 0..D::N {
                        g_out[j][a] += g_c[a] * n;
                    }
                }
            }
        }
    }
    Ok(k)
}
