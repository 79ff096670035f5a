//! Quadratic B-spline grid shape functions evaluated at the particle point.
//!
//! In natural units (nodes 2 apart), x = |t|:
//! * x ≤ 1: s = (3 − t²)/4
//! * 1 < x < 3: s = (3 − x)²/8
//!
//! Steffen, Kirby & Berzins, "Analysis and reduction of quadrature errors in the material point
//! method", IJNME 76, 922–948 (2008); `nairnmpm-behaviour.md` §4.

/// (s, ds/dt), or `None` outside the support.
use crate::lanes::{select, Lanes};

#[inline(always)]
pub fn weight(t: f64) -> Option<(f64, f64)> {
    let (s, ds, included) = weight_or_zero(t);
    included.then_some((s, ds))
}

/// (s, ds/dt, included), zero outside the support, selected without branches (see
/// [`super::ugimp::weight_or_zero`]).
#[inline(always)]
pub fn weight_or_zero<L: Lanes>(t: L) -> (L, L, L::Mask) {
    let c = L::splat;
    let x = t.abs();
    let inner = ((c(3.0) - t * t) * c(0.25), -t * c(0.5));
    let outer_s = (c(3.0) - x) * (c(3.0) - x) * c(0.125);
    let outer = select(
        t.gt(c(0.0)),
        (outer_s, (t - c(3.0)) * c(0.25)),
        (outer_s, (t + c(3.0)) * c(0.25)),
    );
    let included = x.lt(c(3.0));
    let (s, ds) = select(
        included,
        select(x.le(c(1.0)), inner, outer),
        (c(0.0), c(0.0)),
    );
    (s, ds, included)
}
