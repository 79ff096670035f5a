//! The background grid as the user gives it (before NairnMPM's border cells are added).

/// How the cells along one axis are given.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AxisCells {
    /// A number of cells (`nx`, `ny`, `nz`); the cell size is (max − min)/n.
    Count(usize),
    /// A cell size (`cellsize`); max grows to the next whole cell.
    Size(f64),
}

/// One axis of the grid (`Horiz`, `Vert`, `Depth`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisSpec {
    /// Lower limit (length).
    pub min: f64,
    /// Upper limit (length).
    pub max: f64,
    /// Cell count or size.
    pub cells: AxisCells,
    /// Symmetry plane at this coordinate, material on the + side (`symmin`).
    pub symmetry_min: Option<f64>,
    /// Symmetry plane at this coordinate, material on the − side (`symmax`).
    pub symmetry_max: Option<f64>,
}

impl AxisSpec {
    /// An axis from `min` to `max` with cells of size `h`, no symmetry planes.
    pub fn with_cell_size(min: f64, max: f64, h: f64) -> Self {
        AxisSpec {
            min,
            max,
            cells: AxisCells::Size(h),
            symmetry_min: None,
            symmetry_max: None,
        }
    }
}

/// The regular orthogonal grid (`<Mesh><Grid>`).
#[derive(Debug, Clone, PartialEq)]
pub struct GridSpec {
    /// x, y (and z in 3D).
    pub axes: Vec<AxisSpec>,
    /// Thickness of a planar 2D grid and default particle thickness (length; NairnMPM default 1).
    pub thickness: f64,
}
