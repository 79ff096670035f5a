//! Bodies and holes: where material points are created, and with which properties.

use super::geometry::Region;
use crate::function::UserFunction;

/// A body or a hole, processed in input order.
// A body is a few hundred bytes and a model holds a handful of regions: not worth a box.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
pub enum MaterialRegion {
    /// Fills slots with particles of one material.
    Body(Body),
    /// Marks slots as filled without creating particles.
    Hole(Hole),
}

/// `<Body>`: material points of one material inside one or more shapes.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// Material index, 0-based (input order).
    pub material: usize,
    /// Initial material rotation about z, degrees (archived; no effect on isotropic materials).
    pub angle: f64,
    /// Particle thickness in 2D (length); `None` uses the grid thickness.
    pub thickness: Option<f64>,
    /// Initial velocity (length/time).
    pub velocity: [f64; 3],
    /// Initial velocity functions of position (`vel0X`, `vel0Y`, `vel0Z`), replacing the
    /// constant component where given; the function returns length/time.
    pub velocity_functions: [Option<UserFunction>; 3],
    /// Initial temperature (K); kept for archives until transport lands.
    pub temperature: f64,
    /// Points per cell for this body when it differs from the model's (it then ignores the
    /// filled-slot flags, as NairnMPM does).
    pub points_per_cell: Option<usize>,
    /// Shapes, each processed in order.
    pub shapes: Vec<BodyShape>,
}

/// One shape inside a body: a region to fill, or an explicit list of points.
#[derive(Debug, Clone, PartialEq)]
pub enum BodyShape {
    /// Fill the slots whose points the region contains.
    Region(Region),
    /// One particle at each point (`<PointList>`), sized as a generated particle.
    Points(Vec<[f64; 3]>),
}

/// `<Hole>`: slots no later body can fill.
#[derive(Debug, Clone, PartialEq)]
pub struct Hole {
    /// Shapes of the hole.
    pub shapes: Vec<Region>,
}
