//! Quadratic B-spline grid shape functions evaluated at the particle point.
//!
//! In natural units (nodes 2 apart), x = |t|:
//! * x ≤ 1: s = (3 − t²)/4
//! * 1 < x < 3: s = (3 − x)²/8
//!
//! Steffen, Kirby & Berzins, "Analysis and reduction of quadrature errors in the material point
//! method", IJNME 76, 922–948 (2008); `nairnmpm-behaviour.md` §4.

/// (s, ds/dt), or `None` outside the support.
#[inline(always)]
pub fn weight(t: f64) -> Option<(f64, f64)> {
    let x = t.abs();
    if x >= 3.0 {
        None
    } else if x <= 1.0 {
        Some(((3.0 - t * t) / 4.0, -t / 2.0))
    } else if t > 0.0 {
        Some(((3.0 - x) * (3.0 - x) / 8.0, (t - 3.0) / 4.0))
    } else {
        Some(((3.0 - x) * (3.0 - x) / 8.0, (t + 3.0) / 4.0))
    }
}
