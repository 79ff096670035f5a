//! The regular background grid with NairnMPM's one-cell border, and its nodal fields.
//!
//! Spec: `nairnmpm-behaviour.md` §2. Per axis, a `cellsize` rounds the maximum up to a whole cell;
//! then one extra cell is always added on each side. Nodes and cells are numbered with x fastest
//! (0-based here; archives add 1). Cells in the border ring are "edge" cells: a particle that
//! enters one has left the grid.

use crate::dim::Dim;
use crate::error::ModelError;
use crate::model::{AxisCells, GridSpec};

/// Geometry of the padded regular grid.
#[derive(Debug, Clone)]
pub struct RegularGrid<D: Dim> {
    /// Lower corner of the padded grid.
    pub min: D::Vector,
    /// Upper corner of the padded grid.
    pub max: D::Vector,
    /// Cell size per axis (length).
    pub h: D::Vector,
    /// Cells per axis, border included.
    pub cells: D::Index,
    /// Lower corner the user gave (before padding); `min`/`max` keywords refer to it.
    pub user_min: D::Vector,
    /// Upper corner the user gave, after rounding to whole cells.
    pub user_max: D::Vector,
    /// Node stride per axis: 1, Nx+1, (Nx+1)(Ny+1).
    pub node_stride: D::Index,
    /// Cell stride per axis: 1, Nx, Nx·Ny.
    pub cell_stride: D::Index,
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
            cells: Default::default(),
            user_min: Default::default(),
            user_max: Default::default(),
            node_stride: Default::default(),
            cell_stride: Default::default(),
        };
        const NAMES: [&str; 3] = ["Horiz (x)", "Vert (y)", "Depth (z)"];
        for (a, axis) in spec.axes.iter().enumerate() {
            let (min, mut max) = (axis.min, axis.max);
            if !(max > min) || !min.is_finite() || !max.is_finite() {
                return Err(ModelError::invalid(
                    format!("Grid {}", NAMES[a]),
                    format!("limits {min}..{max}: expected min < max"),
                ));
            }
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
        }
        let (mut ns, mut cs) = (1usize, 1usize);
        for a in 0..D::N {
            g.node_stride[a] = ns;
            g.cell_stride[a] = cs;
            ns *= g.cells[a] + 1;
            cs *= g.cells[a];
        }
        Ok(g)
    }

    /// Number of nodes.
    pub fn node_count(&self) -> usize {
        (0..D::N).map(|a| self.cells[a] + 1).product()
    }

    /// Number of cells.
    pub fn cell_count(&self) -> usize {
        (0..D::N).map(|a| self.cells[a]).product()
    }

    /// Smallest cell side.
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
            x[a] = self.min[a] + idx[a] as f64 * self.h[a];
        }
        x
    }

    /// Cell number of per-axis cell indices.
    #[inline(always)]
    pub fn cell_number(&self, idx: &D::Index) -> usize {
        (0..D::N).map(|a| idx[a] * self.cell_stride[a]).sum()
    }

    /// Per-axis indices of a cell number.
    pub fn cell_indices(&self, mut cell: usize) -> D::Index {
        let mut idx = D::Index::default();
        for a in 0..D::N {
            idx[a] = cell % self.cells[a];
            cell /= self.cells[a];
        }
        idx
    }

    /// The cell holding a point, or `None` outside the padded grid. Half-open per cell
    /// (C truncation of (x − min)/h); a point exactly on the upper limit is in the last cell.
    #[inline]
    pub fn cell_of(&self, x: &D::Vector) -> Option<D::Index> {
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
            x[a] = self.min[a] + idx[a] as f64 * self.h[a];
        }
        x
    }
}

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
        }
    }

    /// Zeroes every field (the "Initialize" task).
    pub fn clear(&mut self) {
        self.mass.fill(0.0);
        self.momentum.fill(D::Vector::default());
        self.momentum_copy.fill(D::Vector::default());
        self.force.fill(D::Vector::default());
        self.active.fill(false);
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
    use crate::dim::D2;
    use crate::model::AxisSpec;

    fn two_disks_grid() -> RegularGrid<D2> {
        RegularGrid::new(&GridSpec {
            axes: vec![
                AxisSpec::with_cell_size(-52.0, 52.0, 2.0),
                AxisSpec::with_cell_size(-24.0, 24.0, 2.0),
            ],
            thickness: 1.0,
        })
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
        let g: RegularGrid<D2> = RegularGrid::new(&GridSpec {
            axes: vec![
                AxisSpec::with_cell_size(0.0, 10.5, 1.0),
                AxisSpec::with_cell_size(0.0, 1.0, 1.0),
            ],
            thickness: 1.0,
        })
        .unwrap();
        assert_eq!(g.user_max[0], 11.0);
        assert_eq!(g.cells[0], 13);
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
}
