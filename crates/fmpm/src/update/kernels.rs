//! Per-particle velocity and position updates of each method, dispatched once per pass.

use crate::dim::Dim;
use crate::error::{LowestParticle, RunError};
use crate::grid::NodalFields;
use crate::lanes::{
    entry_lanes, finite_lanes, store_entry, F64x4, F64x8, Lanes, LineVectors, Mask8, OCTET,
};
use crate::model::StrainUpdate;
use crate::particles::ParticleSet;
use crate::scatter::{Disjoint, ScatterPlan};
use crate::shape::{line_nodes, with_window_width, Lines, ShapeBuffers, ShapeReads};
use crate::simulation::Clock;
use crate::step::scatter_on_lines;
use rayon::prelude::*;

/// One method's particle move, given Sv = Σ S v and Sa = Σ S a at the particle, on lanes
/// ([`Lanes`]): one particle's component, or the same component of eight particles at once
/// with the one-particle operations in each lane.
pub(crate) trait Kernel: Sync {
    /// Updates one component of x and v.
    fn apply<L: Lanes>(sv: L, sa: L, x: &mut L, v: &mut L, alpha_g: L, alpha_p: L, dt: L);
}

/// FLIP (`nairnmpm-behaviour.md` §5.3 step 8, §8.5).
pub(crate) struct Flip;
/// FMPM(k), k ≥ 1.
pub(crate) struct Fmpm;
/// XPIC(k), k ≥ 1, position update as NairnMPM 19 codes it.
pub(crate) struct Xpic;

impl Kernel for Flip {
    #[inline(always)]
    fn apply<L: Lanes>(sv: L, sa: L, x: &mut L, v: &mut L, alpha_g: L, alpha_p: L, dt: L) {
        let v_damp = sv - dt * sa;
        let dv = dt * (sa - (alpha_g * v_damp + alpha_p * *v));
        *x = *x + dt * (v_damp + L::splat(0.5) * dv);
        *v = *v + dv;
    }
}

impl Kernel for Fmpm {
    #[inline(always)]
    fn apply<L: Lanes>(sv: L, _sa: L, x: &mut L, v: &mut L, alpha_g: L, alpha_p: L, dt: L) {
        let v_new = sv - (alpha_g * sv + alpha_p * *v) * dt;
        *x = *x + L::splat(0.5) * (*v + v_new) * dt;
        *v = v_new;
    }
}

impl Kernel for Xpic {
    #[inline(always)]
    fn apply<L: Lanes>(sv: L, _sa: L, x: &mut L, v: &mut L, alpha_g: L, alpha_p: L, dt: L) {
        let v_new = sv - (alpha_g * sv + alpha_p * *v) * dt;
        *x = *x + (sv + L::splat(0.5) * (v_new - *v)) * dt;
        *v = v_new;
    }
}

/// Moves every particle with kernel `K` from nodal velocity `vel` and acceleration `acc`;
/// `alpha_p[m]` is the particle-damping coefficient of material m's particles.
///
/// Sv and Sa come from the gather that fits the shape buffers' layout, chosen once for the
/// pass: line by line on separable windows (four lanes per node in 3D), node by node
/// otherwise; every form gives the sums of [`ShapeBuffers::visit`] in its node order. In 2D
/// the particles go eight at a time: their sums one by one, then the kernel once in
/// [`F64x8`] lanes per component, which gives each particle the one-particle result bit for
/// bit.
///
/// With `reextrapolation` (where [`moves_reextrapolate`]) the pass also scatters each moved
/// particle's new momentum to the grid ([`Reextrapolation`]).
#[allow(clippy::too_many_arguments)]
pub(crate) fn move_particles<D: Dim, K: Kernel>(
    particles: &mut ParticleSet<D>,
    shapes: &ShapeBuffers<D>,
    vel: &[D::Vector],
    acc: &[D::Vector],
    alpha_g: f64,
    alpha_p: &[f64],
    clock: &Clock,
    reextrapolation: Option<Reextrapolation<'_, D>>,
) -> Result<(), RunError> {
    let pass = MovePass {
        shapes,
        alpha_g,
        alpha_p,
        clock,
    };
    match (
        shapes.lines(),
        D::as_3d(vel).zip(D::as_3d(acc)),
        reextrapolation,
    ) {
        (Some(lines), None, Some(sink)) => with_window_width!(lines.width(), W => {
            pass.run_reextrapolating::<K, W>(particles, OnLines::<D, W> { lines, vel, acc }, sink)
        }),
        (_, _, Some(_)) => {
            unreachable!("the move re-extrapolates only where moves_reextrapolate")
        }
        (Some(lines), Some((vel, acc)), None) => with_window_width!(lines.width(), W => {
            pass.run::<K>(particles, OnLines3d::<D, W> { lines, vel, acc })
        }),
        (Some(lines), None, None) => with_window_width!(lines.width(), W => {
            pass.run::<K>(particles, OnLines::<D, W> { lines, vel, acc })
        }),
        (None, _, None) => pass.run::<K>(particles, ByNode { shapes, vel, acc }),
    }
}

/// True when the particle update's pass also re-extrapolates the new momenta (the first part
/// of "Update Strains Last" under USAVG+ and USL+): 2D separable windows, no velocity-gradient
/// tracking (whose affine re-extrapolation needs the gradient the update forms).
///
/// The re-extrapolation reads a particle's shape rows, mass and new velocity, all of which the
/// move has just read or written; done in the same visit it saves a pass over the shape
/// buffers. The sums run in the scatter plan's order as in the separate pass, so the grid
/// momenta are the same bits.
pub(crate) fn moves_reextrapolate<D: Dim>(
    particles: &ParticleSet<D>,
    shapes: &ShapeBuffers<D>,
    strain_update: StrainUpdate,
) -> bool {
    D::N == 2
        && strain_update.reextrapolates()
        && shapes.lines().is_some()
        && particles.velocity_gradient.is_empty()
}

/// Where [`move_particles`] sums the moved particles' momenta: p_i = Σ_p S_ip m_p V_p^{n+1}
/// over `plan`, into the grid momenta.
pub(crate) struct Reextrapolation<'a, D: Dim> {
    /// The step's scatter plan: the pass visits the particles in its order.
    plan: &'a ScatterPlan,
    /// The grid momenta, zero on the active nodes (the only nodes the sums reach).
    momentum: &'a mut [D::Vector],
}

impl<'a, D: Dim> Reextrapolation<'a, D> {
    /// Clears `nodes`' momenta (p⁺ must have served) to sum the moved particles' into them,
    /// in `plan`'s order.
    pub fn new(plan: &'a ScatterPlan, nodes: &'a mut NodalFields<D>) -> Self {
        let zero = D::Vector::default();
        nodes.active_runs.fill(&mut nodes.momentum, zero);
        Reextrapolation {
            plan,
            momentum: &mut nodes.momentum,
        }
    }
}

/// (Sv, Sa) at particle p, in one monomorphic form per buffer layout (and window width): a
/// trait rather than a closure, so that the octet's loop can have it inline.
trait Gather<D: Dim>: Sync {
    /// (Sv, Sa).
    fn at(&self, p: usize) -> (D::Vector, D::Vector);
}

/// [`gather_by_node`].
struct ByNode<'a, D: Dim> {
    shapes: &'a ShapeBuffers<D>,
    vel: &'a [D::Vector],
    acc: &'a [D::Vector],
}

/// [`gather_on_lines`] on windows `W` nodes wide.
struct OnLines<'a, D: Dim, const W: usize> {
    lines: Lines<'a, D>,
    vel: &'a [D::Vector],
    acc: &'a [D::Vector],
}

/// [`gather_3d`].
struct OnLines3d<'a, D: Dim, const W: usize> {
    lines: Lines<'a, D>,
    vel: &'a [[f64; 3]],
    acc: &'a [[f64; 3]],
}

impl<D: Dim> Gather<D> for ByNode<'_, D> {
    #[inline(always)]
    fn at(&self, p: usize) -> (D::Vector, D::Vector) {
        gather_by_node(self.shapes, p, self.vel, self.acc)
    }
}

impl<D: Dim, const W: usize> Gather<D> for OnLines<'_, D, W> {
    #[inline(always)]
    fn at(&self, p: usize) -> (D::Vector, D::Vector) {
        gather_on_lines::<D, W>(&self.lines, p, self.vel, self.acc)
    }
}

impl<D: Dim, const W: usize> Gather<D> for OnLines3d<'_, D, W> {
    #[inline(always)]
    fn at(&self, p: usize) -> (D::Vector, D::Vector) {
        let (sv, sa) = gather_3d::<D, W>(&self.lines, p, self.vel, self.acc);
        (D::from3(sv), D::from3(sa))
    }
}

/// What every particle's move reads besides its own state and the gathered Sv and Sa.
#[derive(Clone, Copy)]
struct MovePass<'a, D: Dim> {
    shapes: &'a ShapeBuffers<D>,
    alpha_g: f64,
    alpha_p: &'a [f64],
    clock: &'a Clock,
}

impl<D: Dim> MovePass<'_, D> {
    /// The pass with (Sv, Sa) at particle p from `gather`: in 2D eight particles at a time
    /// (the last ones one by one), in 3D one at a time.
    #[inline(always)]
    fn run<K: Kernel>(
        &self,
        particles: &mut ParticleSet<D>,
        gather: impl Gather<D>,
    ) -> Result<(), RunError> {
        let material = &particles.material;
        // The lowest-numbered particle that went non-finite, whatever the thread count.
        let first_bad = LowestParticle::default();
        let failed = |p: usize| first_bad.flag(p);
        if D::N == 3 {
            // In 3D the octets measured 10% slower: one particle at a time.
            particles
                .position
                .par_iter_mut()
                .zip(particles.velocity.par_iter_mut())
                .enumerate()
                .with_min_len(256)
                .for_each(|(p, (x, v))| {
                    if !self.move_one::<K>(&gather, p, material[p], x, v) {
                        failed(p);
                    }
                });
            return self.outcome(first_bad);
        }
        particles
            .position
            .par_chunks_mut(OCTET)
            .zip(particles.velocity.par_chunks_mut(OCTET))
            .enumerate()
            .with_min_len(256 / OCTET)
            .for_each(|(octet, (x, v))| {
                let first = octet * OCTET;
                if let (Ok(x), Ok(v)) = (x.try_into(), v.try_into()) {
                    let finite = self.move_octet::<K>(&gather, first, material, x, v);
                    if let Some(k) = finite.first_clear() {
                        failed(first + k);
                    }
                    return;
                }
                for (k, (x, v)) in x.iter_mut().zip(v.iter_mut()).enumerate() {
                    let p = first + k;
                    if !self.move_one::<K>(&gather, p, material[p], x, v) {
                        failed(p);
                    }
                }
            });
        self.outcome(first_bad)
    }

    /// [`run`](Self::run) in 2D in the scatter plan's order, each particle's new momentum
    /// scattered as it moves: eight particles at a time where the plan lists eight
    /// consecutive ones (as [`run`](Self::run) moves them), one by one elsewhere. Each
    /// particle's scatter follows its move, in plan order, so every node receives the sums of
    /// `reextrapolate_momentum` in its order.
    fn run_reextrapolating<K: Kernel, const W: usize>(
        &self,
        particles: &mut ParticleSet<D>,
        gather: OnLines<'_, D, W>,
        sink: Reextrapolation<'_, D>,
    ) -> Result<(), RunError> {
        let (material, mass, lines) = (&particles.material, &particles.mass, gather.lines);
        let first_bad = LowestParticle::default();
        let failed = |p: usize| first_bad.flag(p);
        let position = Disjoint::new(&mut particles.position);
        let velocity = Disjoint::new(&mut particles.velocity);
        let momentum = Disjoint::new(sink.momentum);
        let scatter = |p: usize, v_p: &D::Vector| {
            scatter_on_lines::<D, W>(&lines, p, mass[p], v_p, &momentum, None);
        };
        sink.plan.for_each_tile(|list| {
            let (position, velocity) = (position.local(), velocity.local());
            let mut k = 0;
            while k < list.len() {
                let first = list[k] as usize;
                // A tile lists distinct particles in ascending order, so an eighth entry of
                // first + 7 means the eight are first ..= first + 7.
                let octet = list
                    .get(k + OCTET - 1)
                    .is_some_and(|&last| last as usize == first + OCTET - 1);
                if octet {
                    // SAFETY: each particle is in one tile and listed once, so no other visit
                    // touches particles first .. first + 8; they are in bounds.
                    let (x, v) = unsafe {
                        (
                            position.get_line::<OCTET>(first),
                            velocity.get_line::<OCTET>(first),
                        )
                    };
                    let finite = self.move_octet::<K>(&gather, first, material, x, v);
                    if let Some(j) = finite.first_clear() {
                        failed(first + j);
                    }
                    for (j, v_p) in v.iter().enumerate() {
                        scatter(first + j, v_p);
                    }
                    k += OCTET;
                } else {
                    // SAFETY: as above, for particle `first`.
                    let (x, v) = unsafe { (position.get(first), velocity.get(first)) };
                    if !self.move_one::<K>(&gather, first, material[first], x, v) {
                        failed(first);
                    }
                    scatter(first, v);
                    k += 1;
                }
            }
        });
        self.outcome(first_bad)
    }

    /// The error for the lowest-numbered particle whose move failed, if any.
    fn outcome(&self, first_bad: LowestParticle) -> Result<(), RunError> {
        let clock = self.clock;
        match first_bad.lowest() {
            None => Ok(()),
            Some(p) => Err(RunError::NonFinite {
                particle: p + 1,
                quantity: "position or velocity",
                step: clock.step,
                time: clock.time,
                stage: "Update Particles",
            }),
        }
    }

    /// Moves particle `p`; false when its new x or v is not finite.
    #[inline(always)]
    fn move_one<K: Kernel>(
        &self,
        gather: &impl Gather<D>,
        p: usize,
        material: u32,
        x: &mut D::Vector,
        v: &mut D::Vector,
    ) -> bool {
        self.shapes.prefetch_ahead(p, ShapeReads::Weights);
        let (sv, sa) = gather.at(p);
        let ap = self.alpha_p[material as usize];
        for k in 0..D::N {
            K::apply(
                sv[k],
                sa[k],
                &mut x[k],
                &mut v[k],
                self.alpha_g,
                ap,
                self.clock.dt,
            );
        }
        (0..D::N).all(|k| x[k].is_finite() && v[k].is_finite())
    }

    /// Moves the eight particles from `first` on: lane k of the result is set when particle
    /// k's new x and v are finite.
    #[inline(always)]
    fn move_octet<K: Kernel>(
        &self,
        gather: &impl Gather<D>,
        first: usize,
        material: &[u32],
        x: &mut [D::Vector; OCTET],
        v: &mut [D::Vector; OCTET],
    ) -> Mask8 {
        let (mut sv, mut sa) = ([D::Vector::default(); OCTET], [D::Vector::default(); OCTET]);
        for k in 0..OCTET {
            self.shapes.prefetch_ahead(first + k, ShapeReads::Weights);
            (sv[k], sa[k]) = gather.at(first + k);
        }
        let alpha_p = F64x8::from_fn(|k| self.alpha_p[material[first + k] as usize]);
        let (alpha_g, dt) = (F64x8::splat(self.alpha_g), F64x8::splat(self.clock.dt));
        let mut finite = Mask8(u8::MAX);
        for c in 0..D::N {
            let (svc, sac) = (entry_lanes(&sv, c), entry_lanes(&sa, c));
            let (mut xc, mut vc) = (entry_lanes(x, c), entry_lanes(v, c));
            K::apply(svc, sac, &mut xc, &mut vc, alpha_g, alpha_p, dt);
            finite = finite & finite_lanes(&[xc, vc]);
            store_entry(x, c, xc);
            store_entry(v, c, vc);
        }
        finite
    }
}

/// Sv = Σ_i S_ip v_i and Sa = Σ_i S_ip a_i at particle `p`, node by node, on either layout.
#[inline(always)]
fn gather_by_node<D: Dim>(
    shapes: &ShapeBuffers<D>,
    p: usize,
    vel: &[D::Vector],
    acc: &[D::Vector],
) -> (D::Vector, D::Vector) {
    let (mut sv, mut sa) = (D::Vector::default(), D::Vector::default());
    shapes.visit(p, |n| {
        for k in 0..D::N {
            sv[k] += n.s * vel[n.node][k];
            sa[k] += n.s * acc[n.node][k];
        }
    });
    (sv, sa)
}

/// [`gather_by_node`] on separable buffers of window width `W`: the products and sums of
/// [`ShapeBuffers::visit`] in its node order (S = s_k s_yz), with one bounds check per line
/// and field instead of one per node and field.
#[inline(always)]
fn gather_on_lines<D: Dim, const W: usize>(
    lines: &Lines<'_, D>,
    p: usize,
    vel: &[D::Vector],
    acc: &[D::Vector],
) -> (D::Vector, D::Vector) {
    let (mut sv, mut sa) = (D::Vector::default(), D::Vector::default());
    for line in lines.of::<W>(p) {
        // SAFETY: a window line, on nodal fields.
        let (v_line, a_line) = unsafe {
            (
                line_nodes::<_, W>(vel, line.first),
                line_nodes::<_, W>(acc, line.first),
            )
        };
        for k in 0..W {
            let s = line.s[k] * line.syz;
            for c in 0..D::N {
                sv[c] += s * v_line[k][c];
                sa[c] += s * a_line[k][c];
            }
        }
    }
    (sv, sa)
}

/// [`gather_on_lines`] in 3D, each node's vectors in one four-lane register ([`F64x4`]): the
/// same products and sums on the three lanes that count. The trip count stays the run-time
/// width, as in the 3D strain gather.
#[inline(always)]
fn gather_3d<D: Dim, const W: usize>(
    lines: &Lines<'_, D>,
    p: usize,
    vel: &[[f64; 3]],
    acc: &[[f64; 3]],
) -> ([f64; 3], [f64; 3]) {
    let width = lines.width();
    let (mut sv, mut sa) = (F64x4::splat(0.0), F64x4::splat(0.0));
    for line in lines.of::<W>(p) {
        let v_line = LineVectors::new(vel, line.first, width);
        let a_line = LineVectors::new(acc, line.first, width);
        for k in 0..width {
            let s = F64x4::splat(line.s[k] * line.syz);
            // SAFETY: k < the lines' width.
            let (v, a) = unsafe { (v_line.node(k), a_line.node(k)) };
            sv = sv.add_product(s, v);
            sa = sa.add_product(s, a);
        }
    }
    (sv.xyz(), sa.xyz())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dim::{D2, D3};
    use crate::model::ShapeFunction;
    use crate::particles::NewParticle;
    use crate::shape::{separable_lines, TENSOR_FAMILIES};

    /// The line gathers give the node-by-node sums bit for bit, in 2D and 3D, for every
    /// separable family (a different product or summation order fails it); the fields end at
    /// the farthest node a line reaches, so the 3D field-end path runs too.
    fn line_gathers_match_the_per_node_sums<D: Dim>() {
        for family in TENSOR_FAMILIES {
            let (shapes, count, end) = separable_lines::<D>(family);
            let field = |scale: f64| -> Vec<D::Vector> {
                (0..end)
                    .map(|i| {
                        let mut v = D::Vector::default();
                        for c in 0..D::N {
                            v[c] = scale * ((i * (c + 3)) % 11) as f64 / 7.0 - 0.6;
                        }
                        v
                    })
                    .collect()
            };
            let (vel, acc) = (field(1.3), field(-2.1));
            let bits = |(sv, sa): (D::Vector, D::Vector)| {
                let mut b: Vec<u64> = sv.as_ref().iter().map(|x| x.to_bits()).collect();
                b.extend(sa.as_ref().iter().map(|x| x.to_bits()));
                b
            };
            let lines = shapes.lines().unwrap();
            for p in 0..count {
                let on_lines = with_window_width!(lines.width(), W => {
                    match (D::as_3d(&vel), D::as_3d(&acc)) {
                        (Some(vel3), Some(acc3)) => {
                            let (sv, sa) = gather_3d::<D, W>(&lines, p, vel3, acc3);
                            (D::from3(sv), D::from3(sa))
                        }
                        _ => gather_on_lines::<D, W>(&lines, p, &vel, &acc),
                    }
                });
                assert_eq!(
                    bits(on_lines),
                    bits(gather_by_node(&shapes, p, &vel, &acc)),
                    "{family:?}, particle {p}"
                );
            }
        }
    }

    #[test]
    fn line_gathers_match_the_per_node_sums_in_2d() {
        line_gathers_match_the_per_node_sums::<D2>();
    }

    #[test]
    fn line_gathers_match_the_per_node_sums_in_3d() {
        line_gathers_match_the_per_node_sums::<D3>();
    }
    /// Particles of `count` with varied positions, velocities and materials (0 and 1).
    fn moving_particles(count: usize) -> ParticleSet<D2> {
        let mut pts = ParticleSet::<D2>::default();
        for p in 0..count {
            let v = |i: usize| ((p * 5 + i * 3) % 13) as f64 * 0.7 - 4.0;
            pts.push(NewParticle {
                position: [1.0 + 0.01 * v(0), 2.0 + 0.01 * v(1)],
                velocity: [v(2), v(3)],
                mass: 1.0,
                half_size: [0.5; 2],
                thickness: 1.0,
                material: u32::from(p % 5 == 2),
                angle: 0.0,
                cell: 0,
                temperature: 0.0,
            });
        }
        pts
    }

    /// The 2D pass in octets gives every particle its own one-particle move, bit for bit,
    /// for each kernel; `bad` particles start with a NaN velocity and the lowest one is
    /// reported.
    fn check_octet_move<K: Kernel>(bad: &[usize]) {
        let (shapes, count, end) = separable_lines::<D2>(ShapeFunction::UGimp);
        assert!(
            !count.is_multiple_of(OCTET),
            "{count} particles: the tail must run too"
        );
        let field = |scale: f64| -> Vec<[f64; 2]> {
            (0..end)
                .map(|i| {
                    [
                        scale * ((i * 3) % 11) as f64 - 4.0,
                        scale * ((i * 7) % 5) as f64,
                    ]
                })
                .collect()
        };
        let (vel, acc) = (field(1.3), field(-2.1));
        let alpha_p = [0.0, 0.37];
        let clock = Clock {
            time: 0.5,
            step: 3,
            dt: 1e-3,
            max_time: 1.0,
        };
        let mut pts = moving_particles(count);
        for &p in bad {
            pts.velocity[p][1] = f64::NAN;
        }
        let mut reference = pts.clone();
        let result =
            move_particles::<D2, K>(&mut pts, &shapes, &vel, &acc, 0.2, &alpha_p, &clock, None);
        for p in 0..count {
            let (sv, sa) = gather_by_node(&shapes, p, &vel, &acc);
            let r = &mut reference;
            let ap = alpha_p[r.material[p] as usize];
            for c in 0..2 {
                let (x, v) = (&mut r.position[p][c], &mut r.velocity[p][c]);
                K::apply(sv[c], sa[c], x, v, 0.2, ap, clock.dt);
            }
            let bits = |x: [f64; 2]| x.map(f64::to_bits);
            assert_eq!(bits(pts.position[p]), bits(r.position[p]), "particle {p}");
            assert_eq!(bits(pts.velocity[p]), bits(r.velocity[p]), "particle {p}");
        }
        match (result, bad.iter().min()) {
            (Ok(()), None) => {}
            (Err(RunError::NonFinite { particle, .. }), Some(&first)) => {
                assert_eq!(particle, first + 1)
            }
            (other, first) => panic!("{other:?} with bad particles from {first:?}"),
        }
    }

    #[test]
    fn two_d_octets_move_each_particle_as_the_one_particle_kernel_does() {
        check_octet_move::<Flip>(&[]);
        check_octet_move::<Fmpm>(&[]);
        check_octet_move::<Xpic>(&[]);
    }

    /// The move that re-extrapolates as it goes gives the particles and the grid momenta of
    /// the move followed by `reextrapolate_momentum`, bit for bit, for each kernel, and
    /// reports the same lowest non-finite particle. The block's tiles list runs of
    /// consecutive particles whose lengths are no multiples of eight, so both the octets and
    /// the one-by-one path run.
    fn check_reextrapolating_move<K: Kernel>(bad: &[usize]) {
        let mut sim = crate::update::full_mass_tests::block_of::<D2>(
            ShapeFunction::UGimp,
            false,
            [40, 13, 1],
        );
        let n = sim.grid.node_count();
        let vel: Vec<[f64; 2]> = (0..n).map(|i| sim.nodes.velocity(i)).collect();
        let acc: Vec<[f64; 2]> = (0..n)
            .map(|i| [((i * 7) % 11) as f64 - 5.0, ((i * 3) % 5) as f64])
            .collect();
        for &p in bad {
            sim.particles.velocity[p][0] = f64::NAN;
        }
        assert!(moves_reextrapolate(
            &sim.particles,
            &sim.shapes,
            StrainUpdate::UsavgPlus
        ));
        let (alpha_p, clock) = ([0.0, 0.37], sim.clock);
        let mut separate = sim.clone();
        let s = &mut separate;
        let separate_result = move_particles::<D2, K>(
            &mut s.particles,
            &s.shapes,
            &vel,
            &acc,
            0.2,
            &alpha_p,
            &clock,
            None,
        );
        crate::step::reextrapolate_momentum(
            &s.particles,
            &s.shapes,
            &s.grid,
            &s.scatter,
            &mut s.nodes,
        );
        let fused = &mut sim;
        let sink = Reextrapolation::new(&fused.scatter, &mut fused.nodes);
        let fused_result = move_particles::<D2, K>(
            &mut fused.particles,
            &fused.shapes,
            &vel,
            &acc,
            0.2,
            &alpha_p,
            &clock,
            Some(sink),
        );
        let bits =
            |v: &[[f64; 2]]| -> Vec<u64> { v.iter().flatten().map(|x| x.to_bits()).collect() };
        let (a, b) = (&separate.particles, &fused.particles);
        assert_eq!(bits(&a.position), bits(&b.position));
        assert_eq!(bits(&a.velocity), bits(&b.velocity));
        assert_eq!(bits(&separate.nodes.momentum), bits(&fused.nodes.momentum));
        let first_bad = |r: Result<(), RunError>| match r {
            Ok(()) => None,
            Err(RunError::NonFinite { particle, .. }) => Some(particle - 1),
            Err(other) => panic!("{other:?}"),
        };
        let expected = bad.iter().min().copied();
        assert_eq!(first_bad(separate_result), expected);
        assert_eq!(first_bad(fused_result), expected);
    }

    #[test]
    fn the_move_that_reextrapolates_gives_the_separate_passes_bit_for_bit() {
        check_reextrapolating_move::<Flip>(&[]);
        check_reextrapolating_move::<Fmpm>(&[]);
        check_reextrapolating_move::<Xpic>(&[]);
        check_reextrapolating_move::<Flip>(&[901, 17, 600]);
    }

    #[test]
    fn two_d_octets_report_the_lowest_particle_that_went_non_finite() {
        let count = separable_lines::<D2>(ShapeFunction::UGimp).1;
        for bad in [vec![13, 50], vec![50, 21], vec![count - 1]] {
            check_octet_move::<Flip>(&bad);
        }
    }
}
