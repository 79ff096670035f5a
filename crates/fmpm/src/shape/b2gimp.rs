//! B2GIMP: the quadratic B-spline averaged over an undeformed particle domain,
//! s(t) = (1/2ℓ) ∫_{t−ℓ}^{t+ℓ} N_B2(u) du.
//!
//! Piecewise in x = |t| (natural units):
//! * x < 1 − ℓ: s = (9 − ℓ² − 3x²)/12
//! * 1 − ℓ ≤ x < 1 + ℓ, a = x − 1: s = (ℓ²(9a − ℓ) + 3a³ + 3ℓ(15 − x(6 + x)))/(48ℓ)
//! * 1 + ℓ ≤ x ≤ 3 − ℓ, a = x − 3: s = (ℓ² + 3a²)/24
//! * 3 − ℓ < x < 3 + ℓ, a = 3 + ℓ − x: s = a³/(48ℓ)
//!
//! Bardenhagen & Kober, CMES 5, 477–496 (2004) for the GIMP averaging; `nairnmpm-behaviour.md` §4.

use crate::lanes::{select, sign, Lanes};

/// (s, ds/dt), or `None` outside the support.
#[cfg(test)]
pub fn weight(t: f64, ell: f64) -> Option<(f64, f64)> {
    let (s, ds, included) = weight_or_zero(t, ell, 1.0 / ell);
    included.then_some((s, ds))
}

/// (s, ds/dt, included), zero outside the support, selected without branches (see
/// [`super::ugimp::weight_or_zero`]).
#[inline(always)]
pub fn weight_or_zero<L: Lanes>(t: L, ell: L, inv_ell: L) -> (L, L, L::Mask) {
    let c = L::splat;
    let x = t.abs();
    let r48 = inv_ell / c(48.0);
    let centre = ((c(9.0) - ell * ell - c(3.0) * x * x) / c(12.0), -x * c(0.5));
    let a = x - c(1.0);
    let near = (
        (ell * ell * (c(9.0) * a - ell)
            + c(3.0) * a * a * a
            + c(3.0) * ell * (c(15.0) - x * (c(6.0) + x)))
            * r48,
        c(3.0) * (c(3.0) * ell * ell + c(3.0) * a * a - c(2.0) * ell * (c(3.0) + x)) * r48,
    );
    let a = x - c(3.0);
    let far = (
        (ell * ell + c(3.0) * a * a) / c(24.0),
        (x - c(3.0)) * c(0.25),
    );
    let a = c(3.0) + ell - x;
    let edge = (a * a * a * r48, -c(3.0) * a * a * r48);
    let piece = select(
        x.lt(c(1.0) - ell),
        centre,
        select(
            x.lt(c(1.0) + ell),
            near,
            select(x.le(c(3.0) - ell), far, edge),
        ),
    );
    let included = x.lt(c(3.0) + ell);
    let (s, dsdx) = select(included, piece, (c(0.0), c(0.0)));
    (s, sign(t) * dsdx, included)
}
