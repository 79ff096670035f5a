//! "Post Force Extrapolation": restore p = p̂ (undoing the post-extrapolation BCs except the
//! symmetry zeroing), add body forces m_i g, then set the BC forces so that p + f Δt satisfies
//! every velocity BC; the force each BC adds is its reaction.
//!
//! With `<RestartScaling>` the stage ends, as NairnMPM's does, with the restart test
//! ([`crate::timing`]): the step must be redone with a smaller Δt if any active node's implied
//! displacement d_i = |p_i + ½ Δt f_i| Δt/m_i exceeds φ Δx_min
//! (`nairnmpm-behaviour-cpdi-axisym-tartan.md` §4.2).

use crate::bcs::GridBcs;
use crate::dim::{axpy, Dim};
use crate::grid::NodalFields;
use crate::simulation::Clock;

/// The outcome of the restart test.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[must_use]
pub enum NodalTravel {
    /// No node travels too far (or restarting is off): the step goes on.
    Within,
    /// Some node would travel more than φ Δx_min: the step must be restarted.
    TooFar,
}

/// Restores momenta, adds gravity, imposes BC forces and, with `max_travel` = φ Δx_min, tests
/// the nodal travel.
#[doc(alias = "PostForcesTask")]
pub fn post_force_extrapolation<D: Dim>(
    nodes: &mut NodalFields<D>,
    bcs: &mut GridBcs,
    gravity: &D::Vector,
    max_travel: Option<f64>,
    clock: &Clock,
) -> NodalTravel {
    let runs = &nodes.active_runs;
    runs.copy(&mut nodes.momentum, &nodes.momentum_copy);
    if gravity.as_ref().iter().any(|g| *g != 0.0) {
        let mass = &nodes.mass;
        runs.update(&mut nodes.force, |i, f| axpy::<D>(f, mass[i], gravity));
    }
    bcs.impose_on_forces(nodes, clock.dt);
    match max_travel {
        Some(d) if travels_too_far(nodes, clock.dt, d) => NodalTravel::TooFar,
        _ => NodalTravel::Within,
    }
}

/// True when an active node has |p + ½ Δt f| Δt/m > `max_travel`.
fn travels_too_far<D: Dim>(nodes: &NodalFields<D>, dt: f64, max_travel: f64) -> bool {
    let half_dt = 0.5 * dt;
    nodes.active_runs.nodes().any(|i| {
        // The order of operations is NairnMPM's, so that a borderline node decides alike.
        let scale = dt / nodes.mass[i];
        let mut d2 = 0.0;
        for a in 0..D::N {
            let d = (nodes.momentum[i][a] + nodes.force[i][a] * half_dt) * scale;
            d2 += d * d;
        }
        d2.sqrt() > max_travel
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dim::D2;

    #[test]
    fn travel_is_velocity_times_dt_plus_half_acceleration_times_dt_squared() {
        let mut nodes = NodalFields::<D2>::new(2);
        // m = 2, v = (3, 4), a = (2, 0): d = |(3 + 0.5·2·0.1, 4)|·0.1 = |(3.1, 4)|·0.1.
        nodes.mass[0] = 2.0;
        nodes.active[0] = true;
        nodes.find_active_runs();
        nodes.momentum[0] = [6.0, 8.0];
        nodes.force[0] = [4.0, 0.0];
        let d = (3.1f64 * 3.1 + 16.0).sqrt() * 0.1;
        assert!(travels_too_far(&nodes, 0.1, d * 0.999));
        assert!(!travels_too_far(&nodes, 0.1, d * 1.001));
        // Inactive nodes are not tested.
        nodes.active[0] = false;
        nodes.find_active_runs();
        assert!(!travels_too_far(&nodes, 0.1, 0.0));
    }
}
