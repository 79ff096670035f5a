//! Constitutive models behind one closed enum.
//!
//! The strain-update stages call [`Material::update`] once per particle with the velocity
//! gradient increment Δu = L_p Δt_s (3×3; in 2D the out-of-plane row and column are zero and the
//! material supplies ε_zz or σ_zz as the analysis requires). The enum is matched once per
//! particle; each arm is a monomorphic kernel. The passes take eight particles at a time, and
//! eight that share a Type 1 material are updated together in eight-lane arithmetic (the
//! one-particle operations lane by lane, so the same bits); any other octet goes particle by
//! particle. Later models (plasticity, viscoelasticity, rigid materials,
//! per-material damping) add arms here.

mod isotropic;
mod mooney;

pub use isotropic::IsotropicElastic;
pub(crate) use isotropic::PlanarIncrement;
pub use mooney::MooneyRivlinMaterial;

use crate::error::ModelError;
use crate::lanes::{F64x4, Lanes};
use crate::model::{Analysis, MaterialSpec};

/// The state a constitutive update reads and writes, copied out of the particle arrays.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointState {
    /// Total specific stress σ̃ (Voigt xx, yy, zz, yz, xz, xy).
    pub stress: [f64; 6],
    /// Specific pressure (Type 8).
    pub pressure: f64,
    /// Deformation gradient, row-major.
    pub def_grad: [f64; 9],
    /// Left Cauchy–Green tensor (Type 8), Voigt.
    pub b: [f64; 6],
    /// Volume ratio J.
    pub j: f64,
    /// Specific work energy.
    pub work: f64,
}

impl Default for PointState {
    fn default() -> Self {
        PointState {
            stress: [0.0; 6],
            pressure: 0.0,
            def_grad: crate::particles::IDENTITY9,
            b: crate::particles::IDENTITY6,
            j: 1.0,
            work: 0.0,
        }
    }
}

/// A material ready for the time step (constants derived, specific moduli).
#[derive(Debug, Clone, PartialEq)]
pub enum Material {
    /// NairnMPM Type 1.
    IsotropicElastic(IsotropicElastic),
    /// NairnMPM Type 8.
    MooneyRivlin(MooneyRivlinMaterial),
}

impl Material {
    /// Derives the runtime material from its specification.
    pub fn new(spec: &MaterialSpec, analysis: Analysis) -> Result<Self, ModelError> {
        match spec {
            MaterialSpec::LinearElastic(m) => Ok(Material::IsotropicElastic(
                IsotropicElastic::new(m, analysis)?,
            )),
            MaterialSpec::MooneyRivlin(m) => Ok(Material::MooneyRivlin(MooneyRivlinMaterial::new(
                m, analysis,
            )?)),
        }
    }

    /// Reference density ρ0.
    pub fn density(&self) -> f64 {
        match self {
            Material::IsotropicElastic(m) => m.rho,
            Material::MooneyRivlin(m) => m.rho,
        }
    }

    /// Dilatational wave speed with the initial properties (used for the CFL time step in every
    /// analysis, plane stress included, as NairnMPM does).
    pub fn wave_speed(&self) -> f64 {
        match self {
            Material::IsotropicElastic(m) => m.wave_speed(),
            Material::MooneyRivlin(m) => m.wave_speed(),
        }
    }

    /// One constitutive update with velocity-gradient increment `du`.
    #[inline]
    pub fn update(&self, du: &[[f64; 3]; 3], state: &mut PointState, def_grad_terms: usize) {
        match self {
            Material::IsotropicElastic(m) => m.update(du, state),
            Material::MooneyRivlin(m) => m.update(du, state, def_grad_terms),
        }
    }
}

/// Row-major 3×3 product a·b, on lanes ([`Lanes`]: one matrix, or eight at once with the
/// one-matrix operations in each lane).
#[inline(always)]
pub(crate) fn mat_mul<L: Lanes>(a: &[L; 9], b: &[L; 9]) -> [L; 9] {
    let mut c = [L::splat(0.0); 9];
    for i in 0..3 {
        for j in 0..3 {
            c[3 * i + j] = a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j];
        }
    }
    c
}

/// a·b for a 3×3 a and the deformation gradient b, row by row in four lanes: the products and
/// sums of [`mat_mul`], in its order, so the result is the same bit for bit.
///
/// Written out because the compiler's lowering of [`mat_mul`] in the 3D strain pass, once the
/// pass no longer carried the 2D branch, read F with a 512-bit permute (64 bytes from a
/// 72-byte record): with that one instruction the 3D strain passes measured 10% slower, with
/// these 256-bit rows as fast as before (`docs/performance-history.md`, tenth sitting).
#[inline(always)]
pub(crate) fn advance_def_grad(a: &[f64; 9], b: &[f64; 9]) -> [f64; 9] {
    let row = |r: usize| F64x4::from_array([b[3 * r], b[3 * r + 1], b[3 * r + 2], 0.0]);
    let rows = [row(0), row(1), row(2)];
    let mut c = [0.0; 9];
    for (i, out) in c.chunks_exact_mut(3).enumerate() {
        let [a0, a1, a2] = [0, 1, 2].map(|k| F64x4::splat(a[3 * i + k]));
        let sum = (a0 * rows[0] + a1 * rows[1]) + a2 * rows[2];
        out.copy_from_slice(&sum.xyz());
    }
    c
}

/// Row-major form of a 3×3 array.
#[inline(always)]
pub(crate) fn flatten<T: Copy>(m: &[[T; 3]; 3]) -> [T; 9] {
    [
        m[0][0], m[0][1], m[0][2], m[1][0], m[1][1], m[1][2], m[2][0], m[2][1], m[2][2],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_four_lane_def_grad_product_is_mat_mul_bit_for_bit() {
        // Entries of mixed sign and magnitude, so that any change in the order of the sums
        // shows in the last bits.
        let value = |k: usize, scale: f64| ((k as f64 * 0.7137).sin() + 0.1) * scale;
        for trial in 0..50 {
            let scale = 10f64.powi(trial % 7 - 3);
            let a: [f64; 9] = std::array::from_fn(|k| value(k + 9 * trial as usize, 1.0));
            let b: [f64; 9] = std::array::from_fn(|k| value(k + 500 + trial as usize, scale));
            let (exact, lanes) = (mat_mul(&a, &b), advance_def_grad(&a, &b));
            assert_eq!(
                exact.map(f64::to_bits),
                lanes.map(f64::to_bits),
                "trial {trial}"
            );
        }
    }
}
