//! Undeformed (uniform) GIMP: the linear grid function averaged over a particle domain of
//! natural half-width ℓ that does not deform.
//!
//! With x = |t| (t = ξ_p − ξ_i in natural units, nodes 2 apart):
//! * x < ℓ: s = ((4 − ℓ)ℓ − x²)/(4ℓ)
//! * ℓ ≤ x ≤ 2 − ℓ: s = (2 − x)/2
//! * 2 − ℓ < x < 2 + ℓ: s = 2ℓ((2 + ℓ − x)/(4ℓ))²
//!
//! Bardenhagen & Kober, "The generalized interpolation material point method", CMES 5,
//! 477–496 (2004); `nairnmpm-behaviour.md` §4.

use super::sign;

/// (s, ds/dt), or `None` when the node is outside the support.
#[inline(always)]
pub fn weight(t: f64, ell: f64) -> Option<(f64, f64)> {
    let x = t.abs();
    if x >= 2.0 + ell {
        return None;
    }
    let (s, dsdx) = if x < ell {
        (((4.0 - ell) * ell - x * x) / (4.0 * ell), -x / (2.0 * ell))
    } else if x <= 2.0 - ell {
        ((2.0 - x) / 2.0, -0.5)
    } else {
        let a = (2.0 + ell - x) / (4.0 * ell);
        (2.0 * ell * a * a, -a)
    };
    Some((s, sign(t) * dsdx))
}
