//! Shapes that select material points (bodies, holes, particle loads) or grid nodes
//! (velocity BCs), with NairnMPM's inclusion rules (all boundaries inclusive).

/// A coordinate axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Axis {
    /// x
    X,
    /// y
    Y,
    /// z
    Z,
}

/// A primitive shape. Coordinates are in length units.
#[derive(Debug, Clone, PartialEq)]
pub enum Geometry {
    /// `Rect` (2D) or `LdRect`: min ≤ x ≤ max on x and y.
    Rect {
        /// Lower corner.
        min: [f64; 2],
        /// Upper corner.
        max: [f64; 2],
    },
    /// `Oval`: the ellipse inscribed in the rectangle.
    Oval {
        /// Lower corner of the bounding box.
        min: [f64; 2],
        /// Upper corner of the bounding box.
        max: [f64; 2],
    },
    /// `Polygon`: closed automatically; crossing-number test.
    Polygon {
        /// Vertices, at least 3.
        points: Vec<[f64; 2]>,
    },
    /// `Box` (3D).
    Box {
        /// Lower corner.
        min: [f64; 3],
        /// Upper corner.
        max: [f64; 3],
    },
    /// `Sphere` (3D): the ellipsoid inscribed in the box.
    Sphere {
        /// Lower corner of the bounding box.
        min: [f64; 3],
        /// Upper corner of the bounding box.
        max: [f64; 3],
    },
    /// `Cylinder` (3D) along `axis`, or a plain box without an axis, as in NairnMPM.
    Cylinder {
        /// Lower corner of the bounding box.
        min: [f64; 3],
        /// Upper corner of the bounding box.
        max: [f64; 3],
        /// Cylinder axis; `None` behaves exactly as a Box.
        axis: Option<Axis>,
        /// Relative radius at the max end (1 = cylinder, < 1 = cone).
        radius: f64,
    },
    /// `BCLine` (grid BCs only): nodes within `tolerance` of the segment.
    Line {
        /// First end.
        p1: [f64; 2],
        /// Second end.
        p2: [f64; 2],
        /// Perpendicular distance tolerance (length).
        tolerance: f64,
    },
}

/// A shape with optional cut-outs (child shapes).
#[derive(Debug, Clone, PartialEq)]
pub struct Region {
    /// The shape.
    pub geometry: Geometry,
    /// Child shapes removed from it.
    pub cutouts: Vec<Region>,
}

impl Region {
    /// A shape without cut-outs.
    pub fn new(geometry: Geometry) -> Self {
        Region {
            geometry,
            cutouts: Vec::new(),
        }
    }

    /// True when the point is inside the shape and outside every cut-out.
    pub fn contains(&self, p: [f64; 3]) -> bool {
        self.geometry.contains(p) && !self.cutouts.iter().any(|c| c.contains(p))
    }
}

impl Geometry {
    /// NairnMPM's inclusion test (spec `nairnmpm-behaviour.md` §3.3, §8.2).
    pub fn contains(&self, p: [f64; 3]) -> bool {
        let [x, y, _] = p;
        match self {
            Geometry::Rect { min, max } => x >= min[0] && x <= max[0] && y >= min[1] && y <= max[1],
            Geometry::Oval { min, max } => {
                let x0 = (min[0] + max[0]) / 2.0;
                let y0 = (min[1] + max[1]) / 2.0;
                let a = max[0] - x0;
                let b = max[1] - y0;
                let dx = x - x0;
                let dy = y - y0;
                !(dx * dx / (a * a) + dy * dy / (b * b) > 1.0)
            }
            Geometry::Polygon { points } => polygon_contains(points, x, y),
            Geometry::Box { min, max } => in_box(min, max, p),
            Geometry::Sphere { min, max } => {
                let mut s = 0.0;
                for k in 0..3 {
                    let c = (min[k] + max[k]) / 2.0;
                    let a = max[k] - c;
                    let d = p[k] - c;
                    s += d * d / a / a;
                }
                s <= 1.0
            }
            Geometry::Cylinder {
                min,
                max,
                axis,
                radius,
            } => match axis {
                None => in_box(min, max, p),
                Some(axis) => {
                    let (ka, kb, kc) = match axis {
                        Axis::X => (0, 1, 2),
                        Axis::Y => (1, 2, 0),
                        Axis::Z => (2, 0, 1),
                    };
                    let along = p[ka];
                    if along < min[ka] || along > max[ka] {
                        return false;
                    }
                    let r = (max[ka] - along + radius * (along - min[ka])) / (max[ka] - min[ka]);
                    let cb = (min[kb] + max[kb]) / 2.0;
                    let cc = (min[kc] + max[kc]) / 2.0;
                    let ab = max[kb] - cb;
                    let ac = max[kc] - cc;
                    let db = p[kb] - cb;
                    let dc = p[kc] - cc;
                    db * db / (ab * ab) + dc * dc / (ac * ac) <= r * r
                }
            },
            Geometry::Line { p1, p2, tolerance } => {
                let (dx, dy) = (p2[0] - p1[0], p2[1] - p1[1]);
                let (px, py) = (x - p1[0], y - p1[1]);
                let len2 = dx * dx + dy * dy;
                let along = px * dx + py * dy;
                if along < 0.0 || along > len2 {
                    return false;
                }
                let dist = if len2 > 0.0 {
                    (px * dy - py * dx).abs() / len2.sqrt()
                } else {
                    (px * px + py * py).sqrt()
                };
                dist <= *tolerance
            }
        }
    }
}

fn in_box(min: &[f64; 3], max: &[f64; 3], p: [f64; 3]) -> bool {
    (0..3).all(|k| p[k] >= min[k] && p[k] <= max[k])
}

/// Crossing-number test; points on an edge count as inside (spec §3.3).
fn polygon_contains(points: &[[f64; 2]], x: f64, y: f64) -> bool {
    let n = points.len();
    let mut crossings = 0;
    for k in 0..n {
        let [x1, y1] = points[k];
        let [x2, y2] = points[(k + 1) % n];
        let d = (y - y1) * (x2 - x1) - (x - x1) * (y2 - y1);
        if d == 0.0 && x >= x1.min(x2) && x <= x1.max(x2) && y >= y1.min(y2) && y <= y1.max(y2) {
            return true;
        }
        if (y1 >= y) != (y2 >= y) {
            let counts = if y2 - y1 >= 0.0 { d >= 0.0 } else { d <= 0.0 };
            if counts {
                crossings += 1;
            }
        }
    }
    crossings % 2 == 1
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn oval_boundary_is_inclusive() {
        let g = Geometry::Oval {
            min: [-1.0, -1.0],
            max: [1.0, 1.0],
        };
        assert!(g.contains([1.0, 0.0, 0.0]));
        assert!(!g.contains([0.8, 0.8, 0.0]));
    }

    #[test]
    fn polygon_crossing_number_matches_a_square_and_a_triangle() {
        let sq = Geometry::Polygon {
            points: vec![[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]],
        };
        assert!(sq.contains([1.0, 1.0, 0.0]));
        assert!(sq.contains([2.0, 1.0, 0.0]));
        assert!(!sq.contains([2.1, 1.0, 0.0]));
        let tri = Geometry::Polygon {
            points: vec![[0.0, 0.0], [4.0, 0.0], [0.0, 4.0]],
        };
        assert!(tri.contains([1.0, 1.0, 0.0]));
        assert!(!tri.contains([3.0, 3.0, 0.0]));
    }

    #[test]
    fn cylinder_without_axis_is_a_box() {
        let c = Geometry::Cylinder {
            min: [0.0; 3],
            max: [2.0; 3],
            axis: None,
            radius: 1.0,
        };
        assert!(c.contains([0.01, 0.01, 0.01]));
        let c = Geometry::Cylinder {
            min: [0.0; 3],
            max: [2.0; 3],
            axis: Some(Axis::Z),
            radius: 1.0,
        };
        assert!(!c.contains([0.01, 0.01, 0.01]));
        assert!(c.contains([1.0, 1.0, 0.01]));
    }

    #[test]
    fn line_selects_points_near_the_segment_only() {
        let l = Geometry::Line {
            p1: [0.0, 0.0],
            p2: [0.0, 10.0],
            tolerance: 0.1,
        };
        assert!(l.contains([0.05, 5.0, 0.0]));
        assert!(!l.contains([0.2, 5.0, 0.0]));
        assert!(!l.contains([0.0, 10.5, 0.0]));
    }
}
