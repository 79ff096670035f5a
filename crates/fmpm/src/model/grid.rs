//! The background grid as the user gives it (before NairnMPM's border cells are added): a
//! regular grid, or a tartan grid when at least one [`AreaOfInterest`] is given
//! (`nairnmpm-behaviour-cpdi-axisym-tartan.md` §2.1, `mpm-grid-generation.md`, Tartan Grid).

/// How the cells along one axis are given.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AxisCells {
    /// A number of cells (`nx`, `ny`, `nz`); the cell size is (max − min)/n.
    Count(usize),
    /// A cell size (`cellsize`); max grows to the next whole cell.
    Size(f64),
}

/// How cells grow outside the areas of interest of a tartan grid (`style` on `<Horiz>`,
/// `<Vert>`, `<Depth>`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CellGrowth {
    /// Each cell is R times its neighbour towards the area of interest (`style="0"`).
    Geometric,
    /// Each cell grows by (R − 1)·c, c the cell size in the area of interest (`style="1"`).
    Linear,
}

/// One axis of the grid (`Horiz`, `Vert`, `Depth`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisSpec {
    /// Lower limit (length). On a tartan grid: the lower object limit.
    pub min: f64,
    /// Upper limit (length). On a tartan grid: the upper object limit.
    pub max: f64,
    /// Cell count or size (ignored on a tartan grid).
    pub cells: AxisCells,
    /// Symmetry plane at this coordinate, material on the + side (`symmin`).
    pub symmetry_min: Option<f64>,
    /// Symmetry plane at this coordinate, material on the − side (`symmax`).
    pub symmetry_max: Option<f64>,
    /// Tartan cell-size ratio R (`rx`, `ry`, `rz`). `None` or ≤ 1: the x axis takes the golden
    /// ratio (1 + √5)/2, the y and z axes take the x axis's ratio. Ignored on a regular grid.
    pub ratio: Option<f64>,
    /// Tartan cell growth (`style`). `None`: x is geometric, y and z take the x axis's style.
    /// Ignored on a regular grid.
    pub style: Option<CellGrowth>,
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
            ratio: None,
            style: None,
        }
    }

    /// A tartan axis over the object limits `min..max` (the cell count or size is unused), with
    /// the default ratio and style.
    pub fn tartan(min: f64, max: f64) -> Self {
        AxisSpec {
            cells: AxisCells::Count(1),
            ..AxisSpec::with_cell_size(min, max, 1.0)
        }
    }
}

/// The range of an area of interest along one axis (`x1`, `x2`, `nx`; `y1`…; `z1`…).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AoiRange {
    /// Start (length); must not be below the axis minimum.
    pub start: f64,
    /// End (length); above the start, not above the axis maximum.
    pub end: f64,
    /// Number of equal cells in the range (≥ 1); the cell size is (end − start)/cells.
    pub cells: usize,
}

/// A rectangle (box) of equal cells in a tartan grid (`<AreaOfInterest>`).
#[derive(Debug, Clone, PartialEq)]
pub struct AreaOfInterest {
    /// One range per grid axis, x first.
    pub axes: Vec<AoiRange>,
}

/// Extra cells beyond the object limits of a tartan grid (`<Border>`), each as wide as the
/// object's outermost cell on that side. NairnMPM's GIMP padding cell comes on top.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Border {
    /// Cells below the minimum, per axis (`xmin`, `ymin`, `zmin`; default 1).
    pub min: [usize; 3],
    /// Cells above the maximum, per axis (`xmax`, `ymax`, `zmax`; default 1).
    pub max: [usize; 3],
}

impl Default for Border {
    fn default() -> Self {
        Border {
            min: [1; 3],
            max: [1; 3],
        }
    }
}

/// The structured orthogonal grid (`<Mesh><Grid>`): regular when `areas` is empty, tartan
/// otherwise.
#[derive(Debug, Clone, PartialEq)]
pub struct GridSpec {
    /// x, y (and z in 3D).
    pub axes: Vec<AxisSpec>,
    /// Thickness of a planar 2D grid and default particle thickness (length; NairnMPM default 1).
    pub thickness: f64,
    /// Areas of interest (`<AreaOfInterest>`), in input order; any makes the grid tartan.
    pub areas: Vec<AreaOfInterest>,
    /// Border cells of a tartan grid (`<Border>`); unused on a regular grid.
    pub border: Border,
}

impl GridSpec {
    /// A regular grid over `axes`.
    pub fn regular(axes: Vec<AxisSpec>, thickness: f64) -> Self {
        GridSpec {
            axes,
            thickness,
            areas: Vec::new(),
            border: Border::default(),
        }
    }

    /// True when the grid has areas of interest.
    pub fn is_tartan(&self) -> bool {
        !self.areas.is_empty()
    }
}
