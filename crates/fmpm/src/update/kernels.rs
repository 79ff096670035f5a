//! Per-particle velocity and position updates of each method, dispatched once per pass.

use crate::dim::Dim;
use crate::error::RunError;
use crate::lanes::{F64x4, LineVectors};
use crate::particles::ParticleSet;
use crate::shape::{line_nodes, with_window_width, Lines, ShapeBuffers};
use crate::simulation::Clock;
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};

/// One method's particle move, given Sv = Σ S v and Sa = Σ S a at the particle.
pub(crate) trait Kernel: Sync {
    /// Updates one component of x and v.
    fn apply(sv: f64, sa: f64, x: &mut f64, v: &mut f64, alpha_g: f64, alpha_p: f64, dt: f64);
}

/// FLIP (`nairnmpm-behaviour.md` §5.3 step 8, §8.5).
pub(crate) struct Flip;
/// FMPM(k), k ≥ 1.
pub(crate) struct Fmpm;
/// XPIC(k), k ≥ 1, position update as NairnMPM 19 codes it.
pub(crate) struct Xpic;

impl Kernel for Flip {
    #[inline(always)]
    fn apply(sv: f64, sa: f64, x: &mut f64, v: &mut f64, alpha_g: f64, alpha_p: f64, dt: f64) {
        let v_damp = sv - dt * sa;
        let dv = dt * (sa - (alpha_g * v_damp + alpha_p * *v));
        *x += dt * (v_damp + 0.5 * dv);
        *v += dv;
    }
}

impl Kernel for Fmpm {
    #[inline(always)]
    fn apply(sv: f64, _sa: f64, x: &mut f64, v: &mut f64, alpha_g: f64, alpha_p: f64, dt: f64) {
        let v_new = sv - (alpha_g * sv + alpha_p * *v) * dt;
        *x += 0.5 * (*v + v_new) * dt;
        *v = v_new;
    }
}

impl Kernel for Xpic {
    #[inline(always)]
    fn apply(sv: f64, _sa: f64, x: &mut f64, v: &mut f64, alpha_g: f64, alpha_p: f64, dt: f64) {
        let v_new = sv - (alpha_g * sv + alpha_p * *v) * dt;
        *x += (sv + 0.5 * (v_new - *v)) * dt;
        *v = v_new;
    }
}

/// Moves every particle with kernel `K` from nodal velocity `vel` and acceleration `acc`;
/// `alpha_p[m]` is the particle-damping coefficient of material m's particles.
///
/// Sv and Sa come from the gather that fits the shape buffers' layout, chosen once for the
/// pass: line by line on separable windows (four lanes per node in 3D), node by node
/// otherwise; every form gives the sums of [`ShapeBuffers::visit`] in its node order.
#[allow(clippy::too_many_arguments)]
pub(crate) fn move_particles<D: Dim, K: Kernel>(
    particles: &mut ParticleSet<D>,
    shapes: &ShapeBuffers<D>,
    vel: &[D::Vector],
    acc: &[D::Vector],
    alpha_g: f64,
    alpha_p: &[f64],
    clock: &Clock,
) -> Result<(), RunError> {
    let pass = MovePass {
        shapes,
        alpha_g,
        alpha_p,
        clock,
    };
    match (shapes.lines(), D::as_3d(vel).zip(D::as_3d(acc))) {
        (Some(lines), Some((vel3, acc3))) => pass.run::<K>(particles, |p| {
            let (sv, sa) = gather_3d(&lines, p, vel3, acc3);
            (D::from3(sv), D::from3(sa))
        }),
        (Some(lines), None) => with_window_width!(lines.width(), W => {
            pass.run::<K>(particles, |p| gather_on_lines::<D, W>(&lines, p, vel, acc))
        }),
        (None, _) => pass.run::<K>(particles, |p| gather_by_node(shapes, p, vel, acc)),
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
    /// The pass with (Sv, Sa) at particle p from `gather(p)`.
    #[inline(always)]
    fn run<K: Kernel>(
        &self,
        particles: &mut ParticleSet<D>,
        gather: impl Fn(usize) -> (D::Vector, D::Vector) + Sync,
    ) -> Result<(), RunError> {
        let MovePass {
            shapes,
            alpha_g,
            alpha_p,
            clock,
        } = *self;
        let dt = clock.dt;
        let material = &particles.material;
        // The lowest-numbered particle that went non-finite, whatever the thread count.
        let first_bad = AtomicUsize::new(usize::MAX);
        particles
            .position
            .par_iter_mut()
            .zip(particles.velocity.par_iter_mut())
            .enumerate()
            .with_min_len(256)
            .for_each(|(p, (x, v))| {
                shapes.prefetch_ahead(p);
                let (sv, sa) = gather(p);
                let ap = alpha_p[material[p] as usize];
                for k in 0..D::N {
                    K::apply(sv[k], sa[k], &mut x[k], &mut v[k], alpha_g, ap, dt);
                }
                if (0..D::N).any(|k| !x[k].is_finite() || !v[k].is_finite()) {
                    first_bad.fetch_min(p, Ordering::Relaxed);
                }
            });
        match first_bad.into_inner() {
            usize::MAX => Ok(()),
            p => Err(RunError::NonFinite {
                particle: p + 1,
                quantity: "position or velocity",
                step: clock.step,
                time: clock.time,
                stage: "Update Particles",
            }),
        }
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
    for line in lines.of(p) {
        let (v_line, a_line) = (
            line_nodes::<_, W>(vel, line.first),
            line_nodes::<_, W>(acc, line.first),
        );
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
fn gather_3d<D: Dim>(
    lines: &Lines<'_, D>,
    p: usize,
    vel: &[[f64; 3]],
    acc: &[[f64; 3]],
) -> ([f64; 3], [f64; 3]) {
    let width = lines.width();
    let (mut sv, mut sa) = (F64x4::splat(0.0), F64x4::splat(0.0));
    for line in lines.of(p) {
        let v_line = LineVectors::new(vel, line.first, width);
        let a_line = LineVectors::new(acc, line.first, width);
        for k in 0..width {
            let s = F64x4::splat(line.s[k] * line.syz);
            sv = sv.add_product(s, v_line.node(k));
            sa = sa.add_product(s, a_line.node(k));
        }
    }
    (sv.xyz(), sa.xyz())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dim::{D2, D3};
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
                let on_lines = match (D::as_3d(&vel), D::as_3d(&acc)) {
                    (Some(vel3), Some(acc3)) => {
                        let (sv, sa) = gather_3d(&lines, p, vel3, acc3);
                        (D::from3(sv), D::from3(sa))
                    }
                    _ => with_window_width!(lines.width(), W => {
                        gather_on_lines::<D, W>(&lines, p, &vel, &acc)
                    }),
                };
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
}
