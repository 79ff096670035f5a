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

use super::{select, sign};

/// (s, ds/dt), or `None` outside the support.
#[cfg(test)]
pub fn weight(t: f64, ell: f64) -> Option<(f64, f64)> {
    let (s, ds, included) = weight_or_zero(t, ell, 1.0 / ell);
    included.then_some((s, ds))
}

/// (s, ds/dt, included), zero outside the support, selected without branches (see
/// [`super::ugimp::weight_or_zero`]).
#[inline(always)]
pub fn weight_or_zero(t: f64, ell: f64, inv_ell: f64) -> (f64, f64, bool) {
    let x = t.abs();
    let r48 = inv_ell / 48.0;
    let centre = ((9.0 - ell * ell - 3.0 * x * x) / 12.0, -x * 0.5);
    let a = x - 1.0;
    let near = (
        (ell * ell * (9.0 * a - ell) + 3.0 * a * a * a + 3.0 * ell * (15.0 - x * (6.0 + x))) * r48,
        3.0 * (3.0 * ell * ell + 3.0 * a * a - 2.0 * ell * (3.0 + x)) * r48,
    );
    let a = x - 3.0;
    let far = ((ell * ell + 3.0 * a * a) / 24.0, (x - 3.0) * 0.25);
    let a = 3.0 + ell - x;
    let edge = (a * a * a * r48, -3.0 * a * a * r48);
    let piece = select(
        x < 1.0 - ell,
        centre,
        select(x < 1.0 + ell, near, select(x <= 3.0 - ell, far, edge)),
    );
    let included = x < 3.0 + ell;
    let (s, dsdx) = select(included, piece, (0.0, 0.0));
    (s, sign(t) * dsdx, included)
}
