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

use super::sign;

/// (s, ds/dt), or `None` outside the support.
#[inline(always)]
pub fn weight(t: f64, ell: f64) -> Option<(f64, f64)> {
    let x = t.abs();
    if x >= 3.0 + ell {
        return None;
    }
    let (s, dsdx) = if x < 1.0 - ell {
        ((9.0 - ell * ell - 3.0 * x * x) / 12.0, -x / 2.0)
    } else if x < 1.0 + ell {
        let a = x - 1.0;
        (
            (ell * ell * (9.0 * a - ell) + 3.0 * a * a * a + 3.0 * ell * (15.0 - x * (6.0 + x)))
                / (48.0 * ell),
            3.0 * (3.0 * ell * ell + 3.0 * a * a - 2.0 * ell * (3.0 + x)) / (48.0 * ell),
        )
    } else if x <= 3.0 - ell {
        let a = x - 3.0;
        ((ell * ell + 3.0 * a * a) / 24.0, (x - 3.0) / 4.0)
    } else {
        let a = 3.0 + ell - x;
        (a * a * a / (48.0 * ell), -3.0 * a * a / (48.0 * ell))
    };
    Some((s, sign(t) * dsdx))
}
