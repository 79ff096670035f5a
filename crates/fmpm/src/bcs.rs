//! Grid velocity boundary conditions (DisBCs and symmetry planes) and particle loads at run time.
//!
//! Spec `nairnmpm-behaviour.md` §2.3 and §8. Each BC is (node, axis, value). Every imposition is
//! two passes over the whole list, a zero pass then an add pass, so two BCs on one node and
//! direction add their velocities. A BC acts only on an active node. Symmetry planes give, for
//! each node on the plane, a zero-velocity BC ("A", which also zeroes the normal component of
//! the saved momentum copy) followed by a reflected BC on the next node outward ("B"), whose
//! velocity mirrors the node one line inward: v_B = v0 + r(v0 − v_R) with v0 = 0 and
//! v_R = (p_R·n)/m_R, so v_B = −r v_R. The ratio r = h_out/h_in of the two cells beside the
//! plane is 1 on a regular grid and at the object limits of a tartan grid, where the border
//! copies the edge cell (`nairnmpm-behaviour-cpdi-axisym-tartan.md` §2.9).

use crate::dim::Dim;
use crate::error::ModelError;
use crate::grid::{NodalFields, RegularGrid};
use crate::model::{BcStyle, NodeSelector, ParticleLoad, VelocityBc};
use crate::particles::ParticleSet;

/// What sets a BC's velocity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BcKind {
    /// A user DisBC; index into the style table.
    Prescribed(usize),
    /// Zero velocity on a symmetry plane ("A").
    SymmetryPlane,
    /// Reflection of the inward mirror node across a symmetry plane ("B").
    Reflected {
        /// The inward node R.
        mirror: u32,
        /// r = h_out/h_in, the outward cell's size over the inward one's (1 on a regular grid).
        ratio: f64,
    },
}

/// One velocity BC on one node.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NodeBc {
    /// Node number.
    pub node: u32,
    /// Axis of the prescribed velocity.
    pub axis: u8,
    /// Source of the value.
    pub kind: BcKind,
    /// Id used by the reaction filter (DisBC `id`; symmetry planes −10, −11, −20, …).
    pub id: i32,
}

/// All grid velocity BCs.
#[derive(Debug, Clone, Default)]
pub struct GridBcs {
    /// BCs in NairnMPM's order: DisBCs in input order (nodes increasing), then symmetry planes.
    pub list: Vec<NodeBc>,
    styles: Vec<BcStyle>,
    /// Value of each BC at the current step's start time (`None`: inactive).
    value: Vec<Option<f64>>,
    /// Force each BC added to the grid in the post-force pass of the last step, along its axis.
    pub reaction: Vec<f64>,
    /// Nodes on symmetry planes with the plane's normal axis (for the momentum-copy zeroing).
    pub symmetry_nodes: Vec<(u32, u8)>,
}

impl GridBcs {
    /// Selects the nodes of every DisBC and builds the symmetry-plane BCs.
    pub fn new<D: Dim>(
        grid: &RegularGrid<D>,
        bcs: &[VelocityBc],
        symmetry: &[SymmetryPlane],
    ) -> Result<Self, ModelError> {
        let mut out = GridBcs::default();
        for (k, bc) in bcs.iter().enumerate() {
            let axis = bc.direction.axis();
            if axis >= D::N {
                return Err(ModelError::invalid(
                    format!("DisBC {}", k + 1),
                    format!("direction {} in a {}D analysis", axis + 1, D::N),
                ));
            }
            out.styles.push(bc.style.clone());
            let NodeSelector::Region(region) = &bc.nodes;
            for node in 0..grid.node_count() {
                if region.contains(D::to3(&grid.node_position(node))) {
                    out.list.push(NodeBc {
                        node: node as u32,
                        axis: axis as u8,
                        kind: BcKind::Prescribed(k),
                        id: bc.id,
                    });
                }
            }
        }
        for plane in symmetry {
            out.add_symmetry_plane(grid, plane);
        }
        out.value = vec![None; out.list.len()];
        out.reaction = vec![0.0; out.list.len()];
        Ok(out)
    }

    fn add_symmetry_plane<D: Dim>(&mut self, grid: &RegularGrid<D>, plane: &SymmetryPlane) {
        let a = plane.axis;
        let on_or_outside = |node: u32| {
            let i = grid.node_indices(node as usize)[a];
            if plane.is_max {
                i >= plane.index
            } else {
                i <= plane.index
            }
        };
        self.list
            .retain(|bc| !(bc.axis as usize == a && on_or_outside(bc.node)));
        let (outward, inward) = if plane.is_max {
            (plane.index + 1, plane.index - 1)
        } else {
            (plane.index - 1, plane.index + 1)
        };
        let id = -10 * (a as i32 + 1) - plane.is_max as i32;
        let xs = &grid.axis_nodes[a];
        let ratio = if grid.is_tartan() {
            (xs[outward] - xs[plane.index]).abs() / (xs[plane.index] - xs[inward]).abs()
        } else {
            1.0
        };
        for node in 0..grid.node_count() {
            let idx = grid.node_indices(node);
            if idx[a] != plane.index {
                continue;
            }
            let mut b = idx;
            b[a] = outward;
            let mut r = idx;
            r[a] = inward;
            self.list.push(NodeBc {
                node: node as u32,
                axis: a as u8,
                kind: BcKind::SymmetryPlane,
                id,
            });
            if plane.reflect {
                self.list.push(NodeBc {
                    node: grid.node_number(&b) as u32,
                    axis: a as u8,
                    kind: BcKind::Reflected {
                        mirror: grid.node_number(&r) as u32,
                        ratio,
                    },
                    id,
                });
            }
            self.symmetry_nodes.push((node as u32, a as u8));
        }
    }

    /// Evaluates every prescribed value at the step start time `t`.
    pub fn evaluate<D: Dim>(&mut self, grid: &RegularGrid<D>, t: f64) {
        for (bc, value) in self.list.iter().zip(self.value.iter_mut()) {
            *value = match bc.kind {
                BcKind::Prescribed(k) => {
                    let style = &self.styles[k];
                    let x = if style.depends_on_position() {
                        D::to3(&grid.node_position(bc.node as usize))
                    } else {
                        [0.0; 3]
                    };
                    style.value_at(t, x)
                }
                BcKind::SymmetryPlane | BcKind::Reflected { .. } => Some(0.0),
            };
        }
    }

    /// The velocity a BC imposes given the current nodal momenta (reflections read them now).
    #[inline]
    fn velocity<D: Dim>(&self, k: usize, nodes: &NodalFields<D>) -> Option<f64> {
        let bc = &self.list[k];
        match bc.kind {
            BcKind::Reflected { mirror, ratio } => {
                let m = nodes.mass[mirror as usize];
                Some(if m != 0.0 {
                    ratio * (-nodes.momentum[mirror as usize][bc.axis as usize] / m)
                } else {
                    0.0
                })
            }
            _ => self.value[k],
        }
    }

    fn acting(&self, k: usize, active: &[bool]) -> bool {
        self.value[k].is_some() && active[self.list[k].node as usize]
    }

    /// Zeroes the normal component of the saved momentum copy on symmetry-plane nodes.
    pub fn zero_symmetry_copy<D: Dim>(&self, nodes: &mut NodalFields<D>) {
        for &(node, axis) in &self.symmetry_nodes {
            if nodes.active[node as usize] {
                nodes.momentum_copy[node as usize][axis as usize] = 0.0;
            }
        }
    }

    /// Imposes the BCs on the nodal momenta: p·n ← m v_BC (zero pass, then add pass).
    pub fn impose_on_momentum<D: Dim>(&self, nodes: &mut NodalFields<D>) {
        for k in 0..self.list.len() {
            if self.acting(k, &nodes.active) {
                let bc = self.list[k];
                nodes.momentum[bc.node as usize][bc.axis as usize] = 0.0;
            }
        }
        for k in 0..self.list.len() {
            if self.acting(k, &nodes.active) {
                let bc = self.list[k];
                let v = self.velocity(k, nodes).unwrap_or(0.0);
                let i = bc.node as usize;
                nodes.momentum[i][bc.axis as usize] += nodes.mass[i] * v;
            }
        }
    }

    /// Changes the forces so that p + f Δt satisfies the BCs, and records each BC's force as its
    /// reaction (the "grid forces" pass).
    pub fn impose_on_forces<D: Dim>(&mut self, nodes: &mut NodalFields<D>, dt: f64) {
        self.reaction.fill(0.0);
        for k in 0..self.list.len() {
            if self.acting(k, &nodes.active) {
                let bc = self.list[k];
                let (i, a) = (bc.node as usize, bc.axis as usize);
                let df = -nodes.force[i][a] - nodes.momentum[i][a] / dt;
                nodes.force[i][a] += df;
                self.reaction[k] += df;
            }
        }
        for k in 0..self.list.len() {
            if self.acting(k, &nodes.active) {
                let bc = self.list[k];
                let (i, a) = (bc.node as usize, bc.axis as usize);
                let v = self.velocity(k, nodes).unwrap_or(0.0);
                let df = nodes.mass[i] * v / dt;
                nodes.force[i][a] += df;
                self.reaction[k] += df;
            }
        }
    }

    /// Re-imposes p⁺·n = m v_BC after the momentum update, changing f by the same amount / Δt.
    pub fn impose_after_update<D: Dim>(&self, nodes: &mut NodalFields<D>, dt: f64) {
        for k in 0..self.list.len() {
            if self.acting(k, &nodes.active) {
                let bc = self.list[k];
                let (i, a) = (bc.node as usize, bc.axis as usize);
                let delta = nodes.momentum[i][a];
                nodes.momentum[i][a] -= delta;
                nodes.force[i][a] -= delta / dt;
            }
        }
        for k in 0..self.list.len() {
            if self.acting(k, &nodes.active) {
                let bc = self.list[k];
                let (i, a) = (bc.node as usize, bc.axis as usize);
                let v = self.velocity(k, nodes).unwrap_or(0.0);
                nodes.momentum[i][a] += nodes.mass[i] * v;
                nodes.force[i][a] += nodes.mass[i] * v / dt;
            }
        }
    }

    /// Zeroes an FMPM/XPIC increment in every constrained direction (reflected BCs act as plain
    /// zero conditions); with `reaction_dt = Some(Δt)` the removed momentum −m d/Δt is added to
    /// each BC's reaction (the particle pass, `fmpm-algorithm-notes.md` §12.4).
    pub fn zero_increment<D: Dim, V: std::ops::IndexMut<usize, Output = f64>>(
        &mut self,
        nodes: &NodalFields<D>,
        increment: &mut [V],
        reaction_dt: Option<f64>,
    ) {
        for k in 0..self.list.len() {
            if self.acting(k, &nodes.active) {
                let bc = self.list[k];
                let (i, a) = (bc.node as usize, bc.axis as usize);
                let d = increment[i][a];
                increment[i][a] -= d;
                if let Some(dt) = reaction_dt {
                    self.reaction[k] -= nodes.mass[i] * d / dt;
                }
            }
        }
    }

    /// Total reaction along `axis` over the BCs that pass `keep`.
    pub fn total_reaction(&self, axis: usize, keep: impl Fn(&NodeBc) -> bool) -> f64 {
        self.list
            .iter()
            .zip(&self.reaction)
            .filter(|(bc, _)| bc.axis as usize == axis && keep(bc))
            .map(|(_, r)| r)
            .sum()
    }
}

/// A symmetry plane on a grid line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SymmetryPlane {
    /// Normal axis.
    pub axis: usize,
    /// Node index of the plane along the axis.
    pub index: usize,
    /// True for `symmax` (material on the − side).
    pub is_max: bool,
    /// Add the reflected BC on the next node outward (false for the axisymmetric r = 0 axis
    /// with Classic and uGIMP, whose outer nodes never carry particles).
    pub reflect: bool,
}

impl SymmetryPlane {
    /// Locates a plane at coordinate `c`; it must be on a grid line that is not the outermost
    /// padded one: within 0.001·h of a line on a regular grid, within 0.001 × the smallest cell
    /// on a tartan grid (spec §2.9).
    pub fn locate<D: Dim>(
        grid: &RegularGrid<D>,
        axis: usize,
        c: f64,
        is_max: bool,
    ) -> Result<Self, ModelError> {
        const NAMES: [&str; 3] = ["Horiz", "Vert", "Depth"];
        let what = format!(
            "Grid {} {}",
            NAMES[axis],
            if is_max { "symmax" } else { "symmin" }
        );
        let (u, k) = if grid.is_tartan() {
            // The nearest node line, in units of the smallest cell.
            let xs = &grid.axis_nodes[axis];
            let i = xs.partition_point(|&x| x < c).min(xs.len() - 1);
            let nearest = if i > 0 && (c - xs[i - 1]).abs() < (xs[i] - c).abs() {
                i - 1
            } else {
                i
            };
            let h = grid.min_cell_size();
            (nearest as f64 + (c - xs[nearest]) / h, nearest as f64)
        } else {
            let u = (c - grid.min[axis]) / grid.h[axis];
            (u, u.round())
        };
        if (u - k).abs() > 0.001 {
            return Err(ModelError::invalid(
                what,
                format!("{c} is not on a grid line"),
            ));
        }
        if k < 1.0 || k > (grid.cells[axis] - 1) as f64 {
            return Err(ModelError::invalid(
                what,
                format!("{c} is outside the grid or on its padded edge"),
            ));
        }
        Ok(SymmetryPlane {
            axis,
            index: k as usize,
            is_max,
            reflect: true,
        })
    }
}

/// Particle forces at run time.
#[derive(Debug, Clone, Default)]
pub struct ParticleLoads {
    /// (particle, axis, style, divisor).
    entries: Vec<(u32, u8, usize, f64)>,
    styles: Vec<BcStyle>,
}

impl ParticleLoads {
    /// Selects each load's particles by their setup positions.
    pub fn new<D: Dim>(
        particles: &ParticleSet<D>,
        loads: &[ParticleLoad],
    ) -> Result<Self, ModelError> {
        let mut out = ParticleLoads::default();
        for (k, load) in loads.iter().enumerate() {
            let axis = load.direction.axis();
            if axis >= D::N {
                return Err(ModelError::invalid(
                    format!("LoadBC {}", k + 1),
                    format!("direction {} in a {}D analysis", axis + 1, D::N),
                ));
            }
            let selected: Vec<u32> = (0..particles.len())
                .filter(|&p| load.particles.contains(D::to3(&particles.position[p])))
                .map(|p| p as u32)
                .collect();
            let divisor = if load.net {
                selected.len().max(1) as f64
            } else {
                1.0
            };
            out.styles.push(load.style.clone());
            out.entries
                .extend(selected.into_iter().map(|p| (p, axis as u8, k, divisor)));
        }
        Ok(out)
    }

    /// True when there are no loads.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// Sets F_p for the step starting at `t` (positions are current).
    pub fn apply<D: Dim>(&self, particles: &mut ParticleSet<D>, t: f64) {
        if self.entries.is_empty() {
            return;
        }
        particles.external_force.fill(D::Vector::default());
        for &(p, axis, style, divisor) in &self.entries {
            let style = &self.styles[style];
            let x = D::to3(&particles.position[p as usize]);
            if let Some(v) = style.value_at(t, x) {
                particles.external_force[p as usize][axis as usize] += v / divisor;
            }
        }
    }
}
