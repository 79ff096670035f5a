//! How each particle stores its stress and deformation gradient.
//!
//! Every analysis works with 3×3 tensors, but a 2D one (plane strain, plane stress,
//! axisymmetric) never makes their out-of-plane shears non-zero: its velocity gradient has no z
//! row or column beyond the hoop rate L_θθ, so (I + Δu)F keeps F block-diagonal, F_zz apart,
//! and the stresses of its materials keep σ_yz = σ_xz = 0. A 2D particle therefore keeps the
//! 4 of σ's 6 Voigt entries and the 5 of F's 9 entries that can be non-zero ([`PlanarStress`],
//! [`PlanarDefGrad`]); a 3D particle keeps all of them. The two strain passes of a step read
//! and write both arrays for every particle and the force scatter reads the stress: in 2D a
//! third of those bytes were zeros.
//!
//! Code that wants the whole tensor asks for it ([`StoredStress::to_voigt`],
//! [`StoredDefGrad::to_matrix`]); the missing entries are zero. Storing a whole tensor back
//! into the planar form drops entries that must be zero, and debug builds check that they are.

use std::fmt::Debug;

/// A particle's stress as stored: a Voigt-ordered tensor (xx, yy, zz, yz, xz, xy) with the
/// entries the analysis can make non-zero.
pub trait StoredStress: Copy + Debug + PartialEq + Send + Sync + AsRef<[f64]> + 'static {
    /// The zero stress.
    const ZERO: Self;
    /// The whole tensor, Voigt order (zeros where the storage keeps none).
    fn to_voigt(&self) -> [f64; 6];
    /// The stored form of a whole tensor.
    fn from_voigt(voigt: &[f64; 6]) -> Self;
    /// True when every stored entry is finite.
    fn is_finite(&self) -> bool;
}

/// A particle's deformation gradient as stored: a row-major 3×3 matrix with the entries the
/// analysis can make non-zero.
pub trait StoredDefGrad: Copy + Debug + PartialEq + Send + Sync + AsRef<[f64]> + 'static {
    /// The identity (an undeformed particle).
    const IDENTITY: Self;
    /// The whole matrix, row-major (zeros where the storage keeps none).
    fn to_matrix(&self) -> [f64; 9];
    /// The stored form of a whole matrix.
    fn from_matrix(matrix: &[f64; 9]) -> Self;
}

impl StoredStress for [f64; 6] {
    const ZERO: Self = [0.0; 6];
    #[inline(always)]
    fn to_voigt(&self) -> [f64; 6] {
        *self
    }
    #[inline(always)]
    fn from_voigt(voigt: &[f64; 6]) -> Self {
        *voigt
    }
    #[inline(always)]
    fn is_finite(&self) -> bool {
        self.iter().all(|s| s.is_finite())
    }
}

impl StoredDefGrad for [f64; 9] {
    const IDENTITY: Self = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
    #[inline(always)]
    fn to_matrix(&self) -> [f64; 9] {
        *self
    }
    #[inline(always)]
    fn from_matrix(matrix: &[f64; 9]) -> Self {
        *matrix
    }
}

/// The stress of a 2D particle: σ_xx, σ_yy, σ_zz, σ_xy (σ_yz = σ_xz = 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanarStress(pub [f64; 4]);

impl PlanarStress {
    /// Index of σ_xx.
    pub const XX: usize = 0;
    /// Index of σ_yy.
    pub const YY: usize = 1;
    /// Index of σ_zz.
    pub const ZZ: usize = 2;
    /// Index of σ_xy.
    pub const XY: usize = 3;
}

impl AsRef<[f64]> for PlanarStress {
    fn as_ref(&self) -> &[f64] {
        &self.0
    }
}

impl AsMut<[f64]> for PlanarStress {
    fn as_mut(&mut self) -> &mut [f64] {
        &mut self.0
    }
}

impl StoredStress for PlanarStress {
    const ZERO: Self = PlanarStress([0.0; 4]);
    #[inline(always)]
    fn to_voigt(&self) -> [f64; 6] {
        let [xx, yy, zz, xy] = self.0;
        [xx, yy, zz, 0.0, 0.0, xy]
    }
    #[inline(always)]
    fn from_voigt(voigt: &[f64; 6]) -> Self {
        debug_assert!(
            voigt[3] == 0.0 && voigt[4] == 0.0,
            "a 2D stress with out-of-plane shears {voigt:?}"
        );
        PlanarStress([voigt[0], voigt[1], voigt[2], voigt[5]])
    }
    #[inline(always)]
    fn is_finite(&self) -> bool {
        self.0.iter().all(|s| s.is_finite())
    }
}

/// The deformation gradient of a 2D particle: F_xx, F_xy, F_yx, F_yy, F_zz (the other four
/// entries are zero).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanarDefGrad(pub [f64; 5]);

impl PlanarDefGrad {
    /// Index of F_xx.
    pub const XX: usize = 0;
    /// Index of F_xy.
    pub const XY: usize = 1;
    /// Index of F_yx.
    pub const YX: usize = 2;
    /// Index of F_yy.
    pub const YY: usize = 3;
    /// Index of F_zz.
    pub const ZZ: usize = 4;
}

impl AsRef<[f64]> for PlanarDefGrad {
    fn as_ref(&self) -> &[f64] {
        &self.0
    }
}

impl AsMut<[f64]> for PlanarDefGrad {
    fn as_mut(&mut self) -> &mut [f64] {
        &mut self.0
    }
}

impl StoredDefGrad for PlanarDefGrad {
    const IDENTITY: Self = PlanarDefGrad([1.0, 0.0, 0.0, 1.0, 1.0]);
    #[inline(always)]
    fn to_matrix(&self) -> [f64; 9] {
        let [xx, xy, yx, yy, zz] = self.0;
        [xx, xy, 0.0, yx, yy, 0.0, 0.0, 0.0, zz]
    }
    #[inline(always)]
    fn from_matrix(m: &[f64; 9]) -> Self {
        debug_assert!(
            m[2] == 0.0 && m[5] == 0.0 && m[6] == 0.0 && m[7] == 0.0,
            "a 2D deformation gradient with out-of-plane shears {m:?}"
        );
        PlanarDefGrad([m[0], m[1], m[3], m[4], m[8]])
    }
}

/// A particle's stress and deformation gradient, as the strain passes update them in place:
/// the planar form of a 2D particle or the whole tensors of a 3D one.
pub enum TensorsMut<'a> {
    /// A 2D particle's.
    Planar(&'a mut PlanarStress, &'a mut PlanarDefGrad),
    /// A 3D particle's.
    Full(&'a mut [f64; 6], &'a mut [f64; 9]),
}

/// The stored tensors of a run of particles, as the strain passes update them eight at a time.
pub enum TensorRunsMut<'a> {
    /// 2D particles'.
    Planar(&'a mut [PlanarStress], &'a mut [PlanarDefGrad]),
    /// 3D particles'.
    Full(&'a mut [[f64; 6]], &'a mut [[f64; 9]]),
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn planar_forms_keep_the_in_plane_entries_and_zero_the_rest() {
        let s = PlanarStress([1.0, 2.0, 3.0, 4.0]);
        assert_eq!(s.to_voigt(), [1.0, 2.0, 3.0, 0.0, 0.0, 4.0]);
        assert_eq!(PlanarStress::from_voigt(&s.to_voigt()), s);
        let f = PlanarDefGrad([1.5, 0.2, -0.3, 0.9, 1.1]);
        assert_eq!(
            f.to_matrix(),
            [1.5, 0.2, 0.0, -0.3, 0.9, 0.0, 0.0, 0.0, 1.1]
        );
        assert_eq!(PlanarDefGrad::from_matrix(&f.to_matrix()), f);
        assert_eq!(PlanarDefGrad::IDENTITY.to_matrix(), <[f64; 9]>::IDENTITY);
        assert_eq!(PlanarStress::ZERO.to_voigt(), <[f64; 6]>::ZERO);
    }

    #[test]
    #[cfg(debug_assertions)]
    #[should_panic(expected = "out-of-plane shears")]
    fn storing_an_out_of_plane_shear_in_2d_is_caught() {
        let _ = PlanarStress::from_voigt(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0]);
    }
}
