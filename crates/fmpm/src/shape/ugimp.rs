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

use crate::lanes::{select, sign, Lanes};

/// (s, ds/dt), or `None` when the node is outside the support (the tests' reference form).
#[cfg(test)]
pub fn weight(t: f64, ell: f64) -> Option<(f64, f64)> {
    let (s, ds, included) = weight_or_zero(t, ell, 1.0 / ell);
    included.then_some((s, ds))
}

/// (s, ds/dt, included), zero outside the support, for one particle or eight at once
/// ([`Lanes`]). Every piece is evaluated and the right one selected without branches:
/// particles placed n per cell sit exactly on the piece boundaries, where a branch would be
/// mispredicted about half the time. `inv_ell` = 1/ℓ, so that the pieces need no division.
#[inline(always)]
pub fn weight_or_zero<L: Lanes>(t: L, ell: L, inv_ell: L) -> (L, L, L::Mask) {
    let c = L::splat;
    let x = t.abs();
    let quarter = c(0.25) * inv_ell;
    let inner = (
        ((c(4.0) - ell) * ell - x * x) * quarter,
        -x * (c(0.5) * inv_ell),
    );
    let middle = ((c(2.0) - x) * c(0.5), c(-0.5));
    let a = (c(2.0) + ell - x) * quarter;
    let outer = (c(2.0) * ell * a * a, -a);
    let (s, dsdx) = select(x.lt(ell), inner, select(x.le(c(2.0) - ell), middle, outer));
    let included = x.lt(c(2.0) + ell);
    let zero = (c(0.0), c(0.0));
    let (s, dsdx) = select(included, (s, dsdx), zero);
    (s, sign(t) * dsdx, included)
}
