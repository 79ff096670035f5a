//! Particle-update methods: FLIP, FMPM(k) and XPIC(k), and the full-mass-matrix loop they share.
//!
//! The grid velocity a step's particle update reads (`fmpm-algorithm-notes.md` §12.1 step 6):
//! FLIP and order-1 steps use the lumped v⁺ = p⁺/m; FMPM(k>1) uses v⁺(k) from the loop seeded
//! with p⁺/m; XPIC(k>1) uses v* = v(k) + aΔt, the loop seeded with the initial lumped velocity
//! and started from the running total p⁺/m. The particle moves as in §12.5:
//!
//! | method | V^{n+1} | X^{n+1} |
//! |---|---|---|
//! | FLIP | V + (Sa − A)Δt, A = α_g(Sv⁺ − SaΔt) + α_p V | X + (Sv⁺ − SaΔt + ½ΔV)Δt |
//! | FMPM(k) | Sv − AΔt, A = α_g Sv + α_p V | X + ½(V + V^{n+1})Δt |
//! | XPIC(k) | Sv − AΔt | X + (Sv + ½(V^{n+1} − V))Δt |
//!
//! ## Velocity-gradient tracking (`<TrackParticleSpin/>`, the "+PS" analyses)
//!
//! Particles then carry L_p = Σ_i v_i ⊗ ∇S_ip, formed in the particle update from the same grid
//! velocity the method moves particles with, and every extrapolation of momentum uses the affine
//! field v_p + L_p(x_i − x_p). With FMPM(1) on every step and B2SPLINE this is APIC (Jiang et
//! al., ACM TOG 34(4), 51 (2015)): for quadratic B-splines Σ_i v_i ⊗ ∇S_ip equals APIC's
//! B_p D_p⁻¹. With FMPM(k>1) the gradient is taken from v⁺(k), the approximate consistent-mass
//! velocity, so the two corrections combine: the affine term carries the linear part of the
//! velocity field through the transfer exactly, and the k-term inverse recovers the part of the
//! rest that lumping loses, converging to the consistent-mass velocity as k grows. With FLIP the
//! velocity update stays FLIP and only the extrapolation changes (as in Wallstedt & Guilkey,
//! CMES 19, 223–232 (2007)). Tracked gradients start as the gradient of each body's initial
//! velocity field.
//!
//! Nairn, "Improved implementation of approximate full mass matrix inverse methods into material
//! point method simulations", arXiv 2604.07307 (2026); Nairn & Hammerquist, CMAME 377, 113667
//! (2021); Hammerquist & Nairn, "A new method for material point method particle updates that
//! reduces noise and enhances stability", CMAME 318, 724–738 (2017) for XPIC.

mod consistent_mass;
mod full_mass;
mod kernels;

pub use consistent_mass::ConsistentMass;
pub(crate) use consistent_mass::{
    for_step as consistent_mass_for_step, pays as consistent_mass_pays,
};
pub(crate) use full_mass::full_mass_loop;
#[cfg(test)]
pub(crate) use full_mass::tests as full_mass_tests;
pub(crate) use kernels::{move_particles, moves_reextrapolate, Flip, Fmpm, Reextrapolation, Xpic};
