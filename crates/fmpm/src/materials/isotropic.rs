//! NairnMPM Type 1: isotropic, linear elastic, small strain, hypoelastic.
//!
//! Incremental update with a first-order rotation correction on the old stress
//! (`nairnmpm-behaviour.md` §6.1). With dε = sym(Δu) (engineering shears) and
//! dω = skew(Δu):
//!
//! σ̃ ← σ̃ + C̃ dε + R(dω, σ̃_old), e.g. in 2D σ̃_xx += dσ̃_xx − dω σ̃_xy,
//! σ̃_yy += dσ̃_yy + dω σ̃_xy, σ̃_xy += dτ̃ + ½dω(σ̃_xx − σ̃_yy),
//!
//! where C̃ = C/ρ0 is the plane-strain, plane-stress or 3D isotropic stiffness. The work per unit
//! mass is w += ½ Σ (σ̃_old + σ̃_new)_k dε_k. F is advanced by F ← (I + Δu)F for output only, on the stored
//! planar form in 2D ([`crate::tensor_storage`]).
//! Axisymmetric analyses use the 3D stiffness with the hoop rate Δu_θθ = Δt Σ_i v_r,i (N/r)_ip:
//! dσ_rr = C11Δu_rr + C12(Δu_zz + Δu_θθ), …, σ_θθ += C12(Δu_rr + Δu_zz) + C11Δu_θθ, with no
//! rotation term on θθ (`nairnmpm-behaviour-cpdi-axisym-tartan.md` §3.4).

use super::{advance_def_grad, flatten, mat_mul, PointState};
use crate::error::ModelError;
use crate::lanes::Lanes;
use crate::model::{Analysis, LinearElastic};
use crate::particles::voigt::*;
use crate::tensor_storage::{PlanarDefGrad, PlanarStress, StoredDefGrad, StoredStress, TensorsMut};

/// Entries of the planar F.
const FXX: usize = PlanarDefGrad::XX;
const FXY: usize = PlanarDefGrad::XY;
const FYX: usize = PlanarDefGrad::YX;
const FYY: usize = PlanarDefGrad::YY;
const FZZ: usize = PlanarDefGrad::ZZ;

/// Runtime Type 1 material (specific stiffnesses).
#[derive(Debug, Clone, PartialEq)]
pub struct IsotropicElastic {
    /// ρ0.
    pub rho: f64,
    /// Young's modulus.
    pub e: f64,
    /// Poisson's ratio.
    pub nu: f64,
    analysis: Analysis,
    /// In-plane C11/ρ0 (plane strain, plane stress or 3D λ+2G).
    c11: f64,
    /// In-plane C12/ρ0.
    c12: f64,
    /// G/ρ0.
    c66: f64,
    /// λ/ρ0 for the plane-strain σ_zz.
    lambda: f64,
}

impl IsotropicElastic {
    /// Derives the specific stiffnesses.
    pub fn new(m: &LinearElastic, analysis: Analysis) -> Result<Self, ModelError> {
        let what = format!("Material '{}'", m.name);
        if !(m.rho > 0.0) {
            return Err(ModelError::invalid(
                what,
                format!("rho = {}: expected > 0", m.rho),
            ));
        }
        if !(m.e > 0.0) {
            return Err(ModelError::invalid(
                what,
                format!("E = {}: expected > 0", m.e),
            ));
        }
        if !(m.nu > -1.0 && m.nu < 0.5) {
            return Err(ModelError::invalid(
                what,
                format!("nu = {}: expected -1 < nu < 0.5", m.nu),
            ));
        }
        let (e, nu, rho) = (m.e, m.nu, m.rho);
        let g = e / (2.0 * (1.0 + nu));
        let lambda = e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu));
        let (c11, c12) = match analysis {
            Analysis::PlaneStress => (e / (1.0 - nu * nu), e * nu / (1.0 - nu * nu)),
            Analysis::PlaneStrain | Analysis::ThreeD | Analysis::Axisymmetric => {
                (e * (1.0 - nu) / ((1.0 + nu) * (1.0 - 2.0 * nu)), lambda)
            }
        };
        Ok(IsotropicElastic {
            rho,
            e,
            nu,
            analysis,
            c11: c11 / rho,
            c12: c12 / rho,
            c66: g / rho,
            lambda: lambda / rho,
        })
    }

    /// Dilatational wave speed sqrt((K + 4G/3)/ρ).
    pub fn wave_speed(&self) -> f64 {
        let g = self.e / (2.0 * (1.0 + self.nu));
        (2.0 * g * (1.0 - self.nu) / (self.rho * (1.0 - 2.0 * self.nu))).sqrt()
    }

    /// One incremental update of whole tensors.
    #[inline]
    pub fn update(&self, du: &[[f64; 3]; 3], st: &mut PointState) {
        if self.analysis.is_3d() {
            self.update_solid(du, &mut st.stress, &mut st.def_grad, &mut st.work);
        } else {
            let mut s = PlanarStress::from_voigt(&st.stress);
            let mut f = PlanarDefGrad::from_matrix(&st.def_grad);
            self.update_planar(du, &mut s, &mut f, &mut st.work);
            st.stress = s.to_voigt();
            st.def_grad = f.to_matrix();
        }
    }

    /// One incremental update of a particle's stored stress and F, and its work: the only
    /// fields this material uses.
    #[inline(always)]
    pub fn update_stored(&self, du: &[[f64; 3]; 3], tensors: TensorsMut<'_>, work: &mut f64) {
        match tensors {
            TensorsMut::Planar(s, f) => self.update_planar(du, s, f, work),
            TensorsMut::Full(s, f) => self.update_solid(du, s, f, work),
        }
    }

    /// The update in a 3D analysis.
    #[inline(always)]
    fn update_solid(&self, du: &[[f64; 3]; 3], s: &mut [f64; 6], f: &mut [f64; 9], work: &mut f64) {
        debug_assert!(self.analysis.is_3d());
        let old = *s;
        let mut df = flatten(du);
        df[0] += 1.0;
        df[4] += 1.0;
        df[8] += 1.0;
        *f = advance_def_grad(&df, f);
        self.update_3d(du, s, work, &old);
    }

    /// [`Self::update_solid`] on lanes ([`Lanes`]), as [`Self::update_planar_lanes`] is the
    /// planar update's: the same operations in the same order, lane by lane.
    #[inline(always)]
    pub(crate) fn update_solid_lanes<L: Lanes>(
        &self,
        du: &[[L; 3]; 3],
        s: &mut [L; 6],
        f: &mut [L; 9],
        work: &mut L,
    ) {
        debug_assert!(self.analysis.is_3d());
        let old = *s;
        let mut df = flatten(du);
        for d in [0, 4, 8] {
            df[d] = df[d] + L::splat(1.0);
        }
        // `advance_def_grad` is `mat_mul` in four-lane rows for one particle, the same sums.
        *f = mat_mul(&df, f);
        self.update_3d(du, s, work, &old);
    }

    /// The update in a 2D analysis: F ← (I + Δu)F on the in-plane block (in 2D Δu has no
    /// out-of-plane shear terms, and its only out-of-plane normal term is the axisymmetric
    /// hoop rate Δu_θθ), then the stress.
    #[inline(always)]
    fn update_planar(
        &self,
        du: &[[f64; 3]; 3],
        s: &mut PlanarStress,
        f: &mut PlanarDefGrad,
        work: &mut f64,
    ) {
        debug_assert!(!self.analysis.is_3d());
        let du = PlanarIncrement::of(du);
        advance_planar_def_grad(&du, &mut f.0);
        self.update_2d(&du, &mut s.0, &mut f.0[FZZ], work);
    }

    /// The stress and work of [`Self::update_planar`]. Out of line on purpose: inlined into
    /// the 2D strain passes' one-particle loop it made them slower, by 5–10% with uGIMP and
    /// 10% with B2GIMP (more live values in the gather's loop; measured side by side).
    #[inline(never)]
    fn update_2d(
        &self,
        du: &PlanarIncrement<f64>,
        s: &mut [f64; 4],
        fzz: &mut f64,
        work: &mut f64,
    ) {
        self.stress_2d(du, s, fzz, work);
    }

    /// [`Self::update_planar`] on lanes ([`Lanes`]): the strain passes give it eight particles
    /// at once, particle k in lane k of every argument. The operations are those of the
    /// one-particle update in its order, lane by lane, so each particle's result is that
    /// update's bit for bit.
    #[inline(always)]
    pub(crate) fn update_planar_lanes<L: Lanes>(
        &self,
        du: &PlanarIncrement<L>,
        s: &mut [L; 4],
        f: &mut [L; 5],
        work: &mut L,
    ) {
        debug_assert!(!self.analysis.is_3d());
        advance_planar_def_grad(du, f);
        self.stress_2d(du, s, &mut f[FZZ], work);
    }

    /// The stress and work of the planar update on lanes ([`Lanes`]: one particle or eight).
    #[inline(always)]
    fn stress_2d<L: Lanes>(
        &self,
        du: &PlanarIncrement<L>,
        s: &mut [L; 4],
        fzz: &mut L,
        work: &mut L,
    ) {
        let (sxx, syy, szz, sxy) = (
            PlanarStress::XX,
            PlanarStress::YY,
            PlanarStress::ZZ,
            PlanarStress::XY,
        );
        let k = |x: f64| L::splat(x);
        let old = *s;
        let (dexx, deyy, dett) = (du.xx, du.yy, du.zz);
        let dgxy = du.xy + du.yx;
        let dw = du.yx - du.xy;
        // Axisymmetry adds the hoop rate to the 3D stiffness; it is zero in planar analyses.
        let dsxx = k(self.c11) * dexx + k(self.c12) * deyy + k(self.c12) * dett;
        let dsyy = k(self.c12) * dexx + k(self.c11) * deyy + k(self.c12) * dett;
        let dtau = k(self.c66) * dgxy;
        s[sxx] = old[sxx] + dsxx - dw * old[sxy];
        s[syy] = old[syy] + dsyy + dw * old[sxy];
        s[sxy] = old[sxy] + dtau + k(0.5) * dw * (old[sxx] - old[syy]);
        match self.analysis {
            Analysis::PlaneStrain => s[szz] = old[szz] + k(self.lambda) * (dexx + deyy),
            Analysis::Axisymmetric => {
                s[szz] = old[szz] + k(self.c12) * (dexx + deyy) + k(self.c11) * dett;
                *work = *work + k(0.5) * (old[szz] + s[szz]) * dett;
            }
            _ => {
                let dezz = k(-self.nu / (1.0 - self.nu)) * (dexx + deyy);
                *fzz = *fzz * (k(1.0) + dezz);
            }
        }
        *work = *work
            + k(0.5)
                * ((old[sxx] + s[sxx]) * dexx
                    + (old[syy] + s[syy]) * deyy
                    + (old[sxy] + s[sxy]) * dgxy);
    }

    /// The stress and work of the 3D update, on lanes ([`Lanes`]: one particle or eight).
    fn update_3d<L: Lanes>(&self, du: &[[L; 3]; 3], s: &mut [L; 6], work: &mut L, o: &[L; 6]) {
        let k = |x: f64| L::splat(x);
        let de = [
            du[0][0],
            du[1][1],
            du[2][2],
            du[1][2] + du[2][1],
            du[0][2] + du[2][0],
            du[0][1] + du[1][0],
        ];
        let (wxy, wxz, wyz) = (
            du[1][0] - du[0][1],
            du[2][0] - du[0][2],
            du[2][1] - du[1][2],
        );
        let tr = de[0] + de[1] + de[2];
        let two_g = k(2.0 * self.c66);
        let lam = k(self.c12);
        let half = k(0.5);
        let r = [
            -wxy * o[XY] - wxz * o[XZ],
            wxy * o[XY] - wyz * o[YZ],
            wxz * o[XZ] + wyz * o[YZ],
            half * (wxy * o[XZ] + wxz * o[XY] + wyz * (o[YY] - o[ZZ])),
            half * (-wxy * o[YZ] + wxz * (o[XX] - o[ZZ]) + wyz * o[XY]),
            half * (wxy * (o[XX] - o[YY]) - wxz * o[YZ] - wyz * o[XZ]),
        ];
        for i in 0..3 {
            s[i] = o[i] + lam * tr + two_g * de[i] + r[i];
        }
        for i in 3..6 {
            s[i] = o[i] + k(self.c66) * de[i] + r[i];
        }
        // The sum as `Iterator::sum` forms it for one particle: from −0, in order.
        let sum = (0..6).fold(k(-0.0), |sum, i| sum + (o[i] + s[i]) * de[i]);
        *work = *work + half * sum;
    }
}

/// F ← (I + Δu)F on a 2D particle's stored F (in-plane block and F_zz), on lanes.
#[inline(always)]
fn advance_planar_def_grad<L: Lanes>(du: &PlanarIncrement<L>, f: &mut [L; 5]) {
    let one = L::splat(1.0);
    let (a, b, c, d) = (one + du.xx, du.xy, du.yx, one + du.yy);
    let [f0, f1, f3, f4, _] = *f;
    f[FXX] = a * f0 + b * f3;
    f[FXY] = a * f1 + b * f4;
    f[FYX] = c * f0 + d * f3;
    f[FYY] = c * f1 + d * f4;
    f[FZZ] = f[FZZ] * (one + du.zz);
}

/// The entries of a 2D particle's Δu that the planar update reads, on lanes ([`Lanes`]).
#[derive(Clone, Copy)]
pub(crate) struct PlanarIncrement<L> {
    /// Δu_xx.
    pub xx: L,
    /// Δu_xy.
    pub xy: L,
    /// Δu_yx.
    pub yx: L,
    /// Δu_yy.
    pub yy: L,
    /// Δu_zz (the axisymmetric hoop rate; zero in planar analyses).
    pub zz: L,
}

impl PlanarIncrement<f64> {
    /// The entries of one particle's Δu.
    #[inline(always)]
    pub fn of(du: &[[f64; 3]; 3]) -> Self {
        PlanarIncrement {
            xx: du[0][0],
            xy: du[0][1],
            yx: du[1][0],
            yy: du[1][1],
            zz: du[2][2],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn material(analysis: Analysis) -> IsotropicElastic {
        IsotropicElastic::new(
            &LinearElastic {
                name: "m".into(),
                rho: 1.5e-3,
                e: 1e6,
                nu: 0.33,
                alpha: 0.0,
            },
            analysis,
        )
        .unwrap()
    }

    fn uniaxial(eps: f64) -> [[f64; 3]; 3] {
        let mut du = [[0.0; 3]; 3];
        du[0][0] = eps;
        du
    }

    #[test]
    fn plane_strain_uniaxial_strain_gives_lame_stresses() {
        let m = material(Analysis::PlaneStrain);
        let mut st = PointState::default();
        let eps = 1e-4;
        m.update(&uniaxial(eps), &mut st);
        let (e, nu, rho) = (1e6, 0.33, 1.5e-3);
        let lambda = e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu));
        let g = e / (2.0 * (1.0 + nu));
        assert!(((st.stress[XX] * rho) - (lambda + 2.0 * g) * eps).abs() < 1e-9);
        assert!(((st.stress[YY] * rho) - lambda * eps).abs() < 1e-9);
        assert!(((st.stress[ZZ] * rho) - lambda * eps).abs() < 1e-9);
        // w = ½ σ ε per unit mass for a single linear step.
        assert!((st.work * rho - 0.5 * (lambda + 2.0 * g) * eps * eps).abs() < 1e-12);
    }

    #[test]
    fn plane_stress_uniaxial_stress_has_zero_szz_and_poisson_contraction() {
        let m = material(Analysis::PlaneStress);
        let mut st = PointState::default();
        // Uniaxial stress: εyy = −ν εxx.
        let mut du = uniaxial(1e-4);
        du[1][1] = -0.33e-4;
        m.update(&du, &mut st);
        assert!((st.stress[XX] * 1.5e-3 - 1e6 * 1e-4).abs() < 1e-9);
        assert!(st.stress[YY].abs() < 1e-9);
        assert_eq!(st.stress[ZZ], 0.0);
        // ε_zz = −ν/(1−ν)(εxx + εyy) = −ν εxx for uniaxial stress.
        assert!((st.def_grad[8] - 1.0 + 0.33e-4).abs() < 1e-12);
    }

    #[test]
    fn rigid_rotation_rotates_an_existing_stress_without_changing_its_invariants() {
        for analysis in [Analysis::PlaneStrain, Analysis::ThreeD] {
            let m = material(analysis);
            let mut st = PointState::default();
            st.stress[XX] = 100.0;
            // A small spin dω about z: Δu = [[0, −θ], [θ, 0]].
            let theta = 1e-6;
            let mut du = [[0.0; 3]; 3];
            du[0][1] = -theta;
            du[1][0] = theta;
            m.update(&du, &mut st);
            let trace = st.stress[XX] + st.stress[YY];
            assert!((trace - 100.0).abs() < 1e-9, "{analysis:?}: trace {trace}");
            assert!(
                (st.stress[XY] - 100.0 * theta).abs() < 1e-12,
                "{analysis:?}: σxy {}",
                st.stress[XY]
            );
        }
    }

    #[test]
    fn three_d_hydrostatic_strain_gives_bulk_pressure() {
        let m = material(Analysis::ThreeD);
        let mut st = PointState::default();
        let eps = 1e-5;
        let mut du = [[0.0; 3]; 3];
        for (k, row) in du.iter_mut().enumerate() {
            row[k] = eps;
        }
        m.update(&du, &mut st);
        let k_bulk = 1e6 / (3.0 * (1.0 - 2.0 * 0.33));
        for k in 0..3 {
            assert!((st.stress[k] * 1.5e-3 - 3.0 * k_bulk * eps).abs() < 1e-8);
        }
    }

    #[test]
    fn wave_speed_is_dilatational() {
        // TwoDisks: E = 1 MPa, ν = 0.33, ρ = 1.5 g/cm³ → c = 31428 mm/s (spec §5.1).
        let c = material(Analysis::PlaneStrain).wave_speed();
        assert!((c - 31428.0).abs() < 1.0, "c = {c}");
    }

    #[test]
    fn eight_lane_planar_update_is_the_one_particle_update_bit_for_bit() {
        use crate::lanes::F64x8;
        // Varied values of either sign, an infinite increment in lane 5 and a NaN stress in
        // lane 6 (their results must be the same non-finite bits too).
        let value = |k: usize, i: usize| ((k * 7 + i * 3) % 11) as f64 * 0.037 - 0.16;
        let mut du = [[[0.0; 3]; 3]; 8];
        let mut stress = [PlanarStress([0.0; 4]); 8];
        let mut def_grad = [PlanarDefGrad::IDENTITY; 8];
        let mut work = [0.0; 8];
        for k in 0..8 {
            du[k] = [
                [value(k, 0), value(k, 1), 0.0],
                [value(k, 2), value(k, 3), 0.0],
                [0.0, 0.0, value(k, 4)],
            ];
            stress[k].0 = std::array::from_fn(|c| 1e3 * value(k, 5 + c));
            def_grad[k].0 = std::array::from_fn(|c| def_grad[k].0[c] + value(k, 9 + c));
            work[k] = value(k, 14).abs();
        }
        du[5][0][1] = f64::INFINITY;
        stress[6].0[XX] = f64::NAN;
        let lanes = |f: &dyn Fn(usize) -> f64| F64x8::from_array(std::array::from_fn(f));
        for analysis in [
            Analysis::PlaneStrain,
            Analysis::PlaneStress,
            Analysis::Axisymmetric,
        ] {
            let m = material(analysis);
            let (mut s, mut f, mut w) = (stress, def_grad, work);
            for k in 0..8 {
                m.update_planar(&du[k], &mut s[k], &mut f[k], &mut w[k]);
            }
            let increment = PlanarIncrement {
                xx: lanes(&|k| du[k][0][0]),
                xy: lanes(&|k| du[k][0][1]),
                yx: lanes(&|k| du[k][1][0]),
                yy: lanes(&|k| du[k][1][1]),
                zz: lanes(&|k| du[k][2][2]),
            };
            let mut s8: [F64x8; 4] = std::array::from_fn(|c| lanes(&|k| stress[k].0[c]));
            let mut f8: [F64x8; 5] = std::array::from_fn(|c| lanes(&|k| def_grad[k].0[c]));
            let mut w8 = F64x8::from_array(work);
            m.update_planar_lanes(&increment, &mut s8, &mut f8, &mut w8);
            let bits = |v: F64x8| v.to_array().map(f64::to_bits);
            for (c, &s8) in s8.iter().enumerate() {
                assert_eq!(bits(s8), s.map(|s| s.0[c].to_bits()), "{analysis:?} σ[{c}]");
            }
            for (c, &f8) in f8.iter().enumerate() {
                assert_eq!(bits(f8), f.map(|f| f.0[c].to_bits()), "{analysis:?} F[{c}]");
            }
            assert_eq!(bits(w8), w.map(f64::to_bits), "{analysis:?} work");
            assert!(!s[5].0[XX].is_finite() && !s[6].0[XX].is_finite());
        }
    }

    #[test]
    fn eight_lane_solid_update_is_the_one_particle_update_bit_for_bit() {
        use crate::lanes::F64x8;
        let m = material(Analysis::ThreeD);
        let value = |k: usize, i: usize| ((k * 7 + i * 3) % 17) as f64 * 0.023 - 0.19;
        let mut du = [[[0.0; 3]; 3]; 8];
        let mut stress = [[0.0; 6]; 8];
        let mut def_grad = [[0.0; 9]; 8];
        let mut work = [0.0; 8];
        for k in 0..8 {
            du[k] = std::array::from_fn(|i| std::array::from_fn(|j| value(k, 3 * i + j)));
            stress[k] = std::array::from_fn(|c| 1e3 * value(k, 9 + c));
            def_grad[k] =
                std::array::from_fn(|c| f64::from(u8::from(c % 4 == 0)) + value(k, 15 + c));
            work[k] = value(k, 24).abs();
        }
        du[3][2][1] = f64::INFINITY;
        let (mut s, mut f, mut w) = (stress, def_grad, work);
        for k in 0..8 {
            m.update_solid(&du[k], &mut s[k], &mut f[k], &mut w[k]);
        }
        let lanes = |f: &dyn Fn(usize) -> f64| F64x8::from_array(std::array::from_fn(f));
        let du8: [[F64x8; 3]; 3] =
            std::array::from_fn(|i| std::array::from_fn(|j| lanes(&|k| du[k][i][j])));
        let mut s8: [F64x8; 6] = std::array::from_fn(|c| lanes(&|k| stress[k][c]));
        let mut f8: [F64x8; 9] = std::array::from_fn(|c| lanes(&|k| def_grad[k][c]));
        let mut w8 = F64x8::from_array(work);
        m.update_solid_lanes(&du8, &mut s8, &mut f8, &mut w8);
        let bits = |v: F64x8| v.to_array().map(f64::to_bits);
        for (c, &s8) in s8.iter().enumerate() {
            assert_eq!(bits(s8), s.map(|s| s[c].to_bits()), "σ[{c}]");
        }
        for (c, &f8) in f8.iter().enumerate() {
            assert_eq!(bits(f8), f.map(|f| f[c].to_bits()), "F[{c}]");
        }
        assert_eq!(bits(w8), w.map(f64::to_bits), "work");
        assert!(!s[3][YY].is_finite());
    }
}
