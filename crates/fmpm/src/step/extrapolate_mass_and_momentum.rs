//! "Extrapolate Mass and Momentum": m_i = Σ_p S_ip m_p, p_i = Σ_p S_ip m_p v_p.
//!
//! A node is active when at least one particle includes it (Classic includes the cell's nodes
//! even where S = 0). The momentum is then copied to p̂, which post-force extrapolation restores.
//!
//! With velocity-gradient tracking the particle velocity is extrapolated as the affine field
//! v_p + L_p(x_i − x_p) (Jiang et al., "The affine particle-in-cell method", ACM TOG 34(4), 51
//! (2015); Wallstedt & Guilkey, CMES 19, 223–232 (2007)). x_p is taken as Σ_i S_ip x_i, which
//! every family reproduces exactly, so the re-extrapolation after the particles moved still uses
//! the start-of-step position the S belong to.

use crate::dim::{axpy, Dim};
use crate::grid::{NodalFields, RegularGrid};
use crate::lanes::F64x4;
use crate::particles::ParticleSet;
use crate::prefetch::prefetch;
use crate::scatter::{Disjoint, ScatterPlan};
use crate::shape::{with_window_width, Lines, ShapeBuffers, ShapeReads};
use crate::update::ConsistentMass;

/// Scatters mass and momentum to the grid and saves the momentum copy; assembles
/// `consistent_mass` when given (the FMPM/XPIC loop's matrix, [`crate::update`]).
#[doc(alias = "MassAndMomentumTask")]
pub fn extrapolate_mass_and_momentum<D: Dim>(
    particles: &ParticleSet<D>,
    shapes: &ShapeBuffers<D>,
    grid: &RegularGrid<D>,
    plan: &ScatterPlan,
    nodes: &mut NodalFields<D>,
    consistent_mass: Option<&mut ConsistentMass<D>>,
) {
    let four_lanes = sums_in_four_lanes(particles, shapes, nodes);
    scatter_momentum(particles, shapes, grid, plan, nodes, true);
    nodes.find_active_runs();
    if four_lanes {
        nodes.take_four_lane(true);
    }
    nodes
        .active_runs
        .copy(&mut nodes.momentum_copy, &nodes.momentum);
    if let Some(matrix) = consistent_mass {
        matrix.assemble(shapes, plan, &particles.mass, nodes);
    }
}

/// Re-extrapolates momentum only, with the step's shape functions, keeping the masses
/// (the USAVG+/USL+ second extrapolation).
pub(crate) fn reextrapolate_momentum<D: Dim>(
    particles: &ParticleSet<D>,
    shapes: &ShapeBuffers<D>,
    grid: &RegularGrid<D>,
    plan: &ScatterPlan,
    nodes: &mut NodalFields<D>,
) {
    let four_lanes = sums_in_four_lanes(particles, shapes, nodes);
    if !four_lanes {
        nodes
            .active_runs
            .fill(&mut nodes.momentum, D::Vector::default());
    }
    scatter_momentum(particles, shapes, grid, plan, nodes, false);
    if four_lanes {
        // Replaces every active node's momentum; the others are zero.
        nodes.take_four_lane(false);
    }
}

/// True when [`scatter_momentum`] sums into `nodes.four_lane`: 3D separable windows without
/// velocity-gradient tracking.
fn sums_in_four_lanes<D: Dim>(
    particles: &ParticleSet<D>,
    shapes: &ShapeBuffers<D>,
    nodes: &NodalFields<D>,
) -> bool {
    !nodes.four_lane.is_empty()
        && shapes.lines().is_some()
        && particles.velocity_gradient.is_empty()
}

/// p_i += Σ_p S_ip m_p v_p (the affine v_p + L_p(x_i − x_p) with velocity-gradient tracking,
/// x_p = Σ_i S_ip x_i); with `with_mass` also m_i += Σ_p S_ip m_p and the active flags.
///
/// Where [`sums_in_four_lanes`], the sums go to `nodes.four_lane` instead, for the caller to
/// move with [`NodalFields::take_four_lane`] once the active runs are known.
fn scatter_momentum<D: Dim>(
    particles: &ParticleSet<D>,
    shapes: &ShapeBuffers<D>,
    grid: &RegularGrid<D>,
    plan: &ScatterPlan,
    nodes: &mut NodalFields<D>,
    with_mass: bool,
) {
    let affine = !particles.velocity_gradient.is_empty();
    let four_lanes = sums_in_four_lanes(particles, shapes, nodes);
    if let Some(lines) = shapes.lines().filter(|_| four_lanes) {
        let (m, v) = (&particles.mass, &particles.velocity);
        let ahead = |p| {
            shapes.prefetch(p, ShapeReads::Weights);
            prefetch(m, p);
            prefetch(v, p);
        };
        let sums = Disjoint::new(&mut nodes.four_lane);
        let active = Disjoint::new(&mut nodes.active);
        with_window_width!(lines.width(), W => plan.for_each_prefetching(ahead, |p| {
            scatter_four_lanes::<D, W>(&lines, p, m[p], &v[p], &sums, with_mass.then_some(&active))
        }));
        return;
    }
    let mass = Disjoint::new(&mut nodes.mass);
    let momentum = Disjoint::new(&mut nodes.momentum);
    let active = Disjoint::new(&mut nodes.active);
    let (m, v) = (&particles.mass, &particles.velocity);
    let ahead = |p| {
        shapes.prefetch(p, ShapeReads::Weights);
        prefetch(m, p);
        prefetch(v, p);
    };
    if let Some(lines) = shapes.lines().filter(|_| !affine) {
        with_window_width!(lines.width(), W => plan.for_each_prefetching(ahead, |p| {
            scatter_on_lines::<D, W>(&lines, p, m[p], &v[p], &momentum, with_mass.then_some((&mass, &active)))
        }));
        return;
    }
    plan.for_each_prefetching(ahead, |p| {
        let (mass, momentum, active) = (mass.local(), momentum.local(), active.local());
        let m_p = particles.mass[p];
        let v_p = particles.velocity[p];
        // The velocity extrapolated to node i: v_p, or the affine field at x_i.
        let affine_at = |x_p: &D::Vector, i: usize| {
            let l = &particles.velocity_gradient[p];
            let x_i = grid.node_position(i);
            let mut v = v_p;
            for a in 0..D::N {
                for b in 0..D::N {
                    v[a] += l[3 * a + b] * (x_i[b] - x_p[b]);
                }
            }
            v
        };
        let mut x_p = D::Vector::default();
        if affine {
            shapes.visit(p, |n| axpy::<D>(&mut x_p, n.s, &grid.node_position(n.node)));
        }
        // SAFETY (all three closures): the scatter plan visits particles so that no two
        // running at once share a node (see `crate::scatter`).
        match (affine, with_mass) {
            (false, true) => shapes.visit(p, |n| unsafe {
                let w = n.s * m_p;
                axpy::<D>(momentum.get(n.node), w, &v_p);
                *mass.get(n.node) += w;
                *active.get(n.node) |= n.included;
            }),
            (false, false) => shapes.visit(p, |n| unsafe {
                axpy::<D>(momentum.get(n.node), n.s * m_p, &v_p);
            }),
            (true, _) => shapes.visit(p, |n| unsafe {
                let w = n.s * m_p;
                axpy::<D>(momentum.get(n.node), w, &affine_at(&x_p, n.node));
                if with_mass {
                    *mass.get(n.node) += w;
                    *active.get(n.node) |= n.included;
                }
            }),
        }
    });
}

/// One particle's part of [`scatter_momentum`] (without velocity-gradient tracking) on
/// separable buffers of window width `W`, a line of nodes at a time: each line's nodal values
/// are read as one array, updated and written back, which lets the compiler update two nodes
/// per vector operation. S_ip = s_k s_yz as [`ShapeBuffers::visit`] forms it, so the sums are
/// bit for bit those of the per-node form. Must run inside [`ScatterPlan::for_each`].
#[inline(always)]
pub(crate) fn scatter_on_lines<D: Dim, const W: usize>(
    lines: &Lines<'_, D>,
    p: usize,
    m_p: f64,
    v_p: &D::Vector,
    momentum: &Disjoint<'_, D::Vector>,
    mass_and_active: Option<(&Disjoint<'_, f64>, &Disjoint<'_, bool>)>,
) {
    let momentum = momentum.local();
    let mass_and_active = mass_and_active.map(|(m, a)| (m.local(), a.local()));
    let lines_p = lines.of::<W>(p);
    let (s, _) = lines_p.x_row();
    for line in lines_p {
        // SAFETY: the scatter plan keeps concurrently visited particles node-disjoint.
        let p_line = unsafe { momentum.get_line::<W>(line.first) };
        let mut p_new = *p_line;
        let mut w = [0.0; W];
        for k in 0..W {
            w[k] = s[k] * line.syz * m_p;
            axpy::<D>(&mut p_new[k], w[k], v_p);
        }
        *p_line = p_new;
        if let Some((mass, active)) = &mass_and_active {
            // SAFETY: as above.
            let m_line = unsafe { mass.get_line::<W>(line.first) };
            let mut m_new = *m_line;
            for k in 0..W {
                m_new[k] += w[k];
            }
            *m_line = m_new;
            // SAFETY: a window line inside the plan's visit.
            unsafe { active.include_line(line.first, line.x_mask) };
        }
    }
}

/// [`scatter_on_lines`] in 3D with momentum and mass side by side: node k of a line gets
/// w_k·[v_x v_y v_z 1] (w_k·[v 0] without the mass), one four-lane read-modify-write. Lane by
/// lane the products and sums of the three-component form (w·1 = w exactly), so the sums are
/// bit for bit the same. Must run inside [`ScatterPlan::for_each`].
#[inline(always)]
fn scatter_four_lanes<D: Dim, const W: usize>(
    lines: &Lines<'_, D>,
    p: usize,
    m_p: f64,
    v_p: &D::Vector,
    sums: &Disjoint<'_, [f64; 4]>,
    active: Option<&Disjoint<'_, bool>>,
) {
    let (sums, active) = (sums.local(), active.map(|a| a.local()));
    let mut v = [0.0; 4];
    for c in 0..D::N {
        v[c] = v_p[c];
    }
    v[3] = if active.is_some() { 1.0 } else { 0.0 };
    let v = F64x4::from_array(v);
    let lines_p = lines.of::<W>(p);
    let (s, _) = lines_p.x_row();
    for line in lines_p {
        // SAFETY: the scatter plan keeps concurrently visited particles node-disjoint.
        let line_sums = unsafe { sums.get_line::<W>(line.first) };
        for k in 0..W {
            let w = s[k] * line.syz * m_p;
            line_sums[k] = F64x4::from_array(line_sums[k])
                .add_product(F64x4::splat(w), v)
                .to_array();
        }
        if let Some(active) = &active {
            // SAFETY: a window line inside the plan's visit.
            unsafe { active.include_line(line.first, line.x_mask) };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dim::D3;
    use crate::model::ShapeFunction;
    use crate::update::full_mass_tests::{block, extrapolate};

    /// Mass, momentum and active flags, as bits.
    fn nodal_bits(nodes: &NodalFields<D3>) -> Vec<u64> {
        let mut bits: Vec<u64> = nodes.mass.iter().map(|m| m.to_bits()).collect();
        bits.extend(nodes.momentum.iter().flatten().map(|p| p.to_bits()));
        bits.extend(nodes.active.iter().map(|&a| u64::from(a)));
        bits
    }

    #[test]
    fn the_four_lane_3d_scatters_give_the_three_component_sums_bit_for_bit() {
        for shape in [
            ShapeFunction::Classic,
            ShapeFunction::UGimp,
            ShapeFunction::B2Gimp,
        ] {
            // The block's extrapolation ran with the four-lane sums.
            let mut sim = block::<D3>(shape, false);
            assert!(!sim.nodes.four_lane.is_empty());
            let four = nodal_bits(&sim.nodes);
            assert!(sim.nodes.four_lane.iter().all(|pm| *pm == [0.0; 4]));
            // The same extrapolation with three-component sums.
            let s = &mut sim;
            let kept = std::mem::take(&mut s.nodes.four_lane);
            s.nodes.clear();
            extrapolate(s);
            assert_eq!(four, nodal_bits(&s.nodes), "{shape:?}: extrapolation");
            // The re-extrapolation of changed velocities, both ways.
            for (p, v) in s.particles.velocity.iter_mut().enumerate() {
                v[1] += (p as f64).sin();
            }
            reextrapolate_momentum(&s.particles, &s.shapes, &s.grid, &s.scatter, &mut s.nodes);
            let three = nodal_bits(&s.nodes);
            s.nodes.four_lane = kept;
            reextrapolate_momentum(&s.particles, &s.shapes, &s.grid, &s.scatter, &mut s.nodes);
            assert_eq!(three, nodal_bits(&s.nodes), "{shape:?}: re-extrapolation");
        }
    }
}
