//! NairnMPM Type 8: Mooney–Rivlin hyperelasticity (neo-Hookean when G2 = 0).
//!
//! Strain energy W = (G1/2)(Ī1 − 3) + (G2/2)(Ī2 − 3) + U(J), with Ī1, Ī2 the invariants of
//! B̄ = J^{−2/3}B. The specific Kirchhoff stress is τ̃ = s − P I with
//!
//! s = G̃1 J^{−2/3} dev(B) + G̃2 J^{−4/3} dev(I1 B − B²),
//! P = −J (K̃/2)(J − 1/J)  (U = (K/2)((J² − 1)/2 − ln J), `UJOption` 0),
//!
//! tildes meaning division by ρ0. B and J are advanced incrementally with dF, the k-term
//! truncated exponential of Δu: F ← dF F, B ← dF B dFᵀ, J ← det(dF) J. In plane stress B_zz
//! solves τ_zz = 0 by Newton's method. Spec `nairnmpm-behaviour.md` §6.2; Nairn's
//! "Hyperelastic materials" in the NairnMPM material pages.

use super::{advance_def_grad, flatten, mat_mul, PointState};
use crate::error::ModelError;
use crate::model::{Analysis, MooneyRivlin, UJOption};
use crate::particles::voigt::*;

/// Runtime Type 8 material.
#[derive(Debug, Clone, PartialEq)]
pub struct MooneyRivlinMaterial {
    /// ρ0.
    pub rho: f64,
    g1: f64,
    g2: f64,
    k: f64,
    uj: UJOption,
    analysis: Analysis,
}

impl MooneyRivlinMaterial {
    /// Checks the properties and stores the specific moduli.
    pub fn new(m: &MooneyRivlin, analysis: Analysis) -> Result<Self, ModelError> {
        let what = format!("Material '{}'", m.name);
        if !(m.rho > 0.0) {
            return Err(ModelError::invalid(
                what,
                format!("rho = {}: expected > 0", m.rho),
            ));
        }
        if !(m.g1 + m.g2 > 0.0) || !(m.k > 0.0) {
            return Err(ModelError::invalid(
                what,
                format!(
                    "G1 = {}, G2 = {}, K = {}: expected G1 + G2 > 0 and K > 0",
                    m.g1, m.g2, m.k
                ),
            ));
        }
        if analysis == Analysis::PlaneStress && m.uj_option != UJOption::Default {
            return Err(ModelError::Unsupported(format!(
                "{what}: not supported yet: UJOption {:?} in plane stress (only UJOption 0)",
                m.uj_option
            )));
        }
        Ok(MooneyRivlinMaterial {
            rho: m.rho,
            g1: m.g1 / m.rho,
            g2: m.g2 / m.rho,
            k: m.k / m.rho,
            uj: m.uj_option,
            analysis,
        })
    }

    /// sqrt((K + 4(G1 + G2)/3)/ρ).
    pub fn wave_speed(&self) -> f64 {
        // Specific moduli already carry 1/ρ.
        (self.k + 4.0 * (self.g1 + self.g2) / 3.0).sqrt()
    }

    fn pressure(&self, j: f64) -> f64 {
        match self.uj {
            UJOption::Default => -j * 0.5 * self.k * (j - 1.0 / j),
            UJOption::Quadratic => -j * self.k * (j - 1.0),
            UJOption::LogSquared => -self.k * j.ln(),
        }
    }

    fn deviatoric(&self, b: &[f64; 6], j: f64) -> [f64; 6] {
        let j23 = j.powf(2.0 / 3.0);
        let j43 = j23 * j23;
        let i1 = b[XX] + b[YY] + b[ZZ];
        // c = I1 B − B² (symmetric).
        let sq = sym_square(b);
        let mut c = [0.0; 6];
        for k in 0..6 {
            c[k] = i1 * b[k] - sq[k];
        }
        let (tb, tc) = ((b[XX] + b[YY] + b[ZZ]) / 3.0, (c[XX] + c[YY] + c[ZZ]) / 3.0);
        let mut s = [0.0; 6];
        for k in 0..6 {
            let (db, dc) = if k < 3 {
                (b[k] - tb, c[k] - tc)
            } else {
                (b[k], c[k])
            };
            s[k] = self.g1 * db / j23 + self.g2 * dc / j43;
        }
        s
    }

    /// One update with increment `du` and `terms` terms of the exponential.
    pub fn update(&self, du: &[[f64; 3]; 3], st: &mut PointState, terms: usize) {
        let mut df = truncated_exp(du, terms.max(1));
        let p_old = st.pressure;
        let mut s_old = st.stress;
        for item in s_old.iter_mut().take(3) {
            *item += p_old;
        }
        st.def_grad = advance_def_grad(&df, &st.def_grad);
        let mut b = push_forward(&df, &st.b);
        let mut det_df = det3(&df);
        if self.analysis == Analysis::PlaneStress {
            let bzz_old = b[ZZ];
            let x = self.plane_stress_bzz(&b, st.def_grad[8] * st.def_grad[8]);
            let dfzz = (x / bzz_old).sqrt();
            b[ZZ] = x;
            st.def_grad[8] *= dfzz;
            det_df *= dfzz;
            df[8] = dfzz;
        }
        st.b = b;
        st.j *= det_df;
        let p_new = self.pressure(st.j);
        let s_new = self.deviatoric(&b, st.j);
        let shear = [
            du[1][2] + du[2][1],
            du[0][2] + du[2][0],
            du[0][1] + du[1][0],
        ];
        let dzz = if self.analysis == Analysis::PlaneStress {
            df[8] - 1.0
        } else {
            du[2][2]
        };
        let normal = [du[0][0], du[1][1], dzz];
        let mut dw = -0.5 * (p_old + p_new) * (1.0 - 1.0 / det_df);
        for k in 0..3 {
            dw += 0.5 * (s_old[k] + s_new[k]) * normal[k];
            dw += 0.5 * (s_old[3 + k] + s_new[3 + k]) * shear[k];
        }
        st.work += dw;
        st.pressure = p_new;
        st.stress = s_new;
        for k in 0..3 {
            st.stress[k] -= p_new;
        }
    }

    /// Newton solve of τ_zz = 0 for B_zz (UJOption 0), from the start value `x0`.
    fn plane_stress_bzz(&self, b: &[f64; 6], x0: f64) -> f64 {
        let arg = b[XX] * b[YY] - b[XY] * b[XY];
        let s = b[XX] + b[YY];
        let (kk, g1, g2) = (0.5 * self.k, self.g1, self.g2);
        let mut x = x0;
        for _ in 0..20 {
            let j = (x * arg).sqrt();
            let r6 = (x * arg).powf(1.0 / 6.0);
            let f = 3.0 * kk * j * (j * j - 1.0)
                + g1 * (2.0 * x - s) * r6
                + g2 * (x * s - 2.0 * arg) / r6;
            let fp = (1.5 * j / x) * kk * (3.0 * j * j - 1.0)
                + g1 * r6 * (14.0 * x - s) / (6.0 * x)
                + g2 * (2.0 * arg + 5.0 * x * s) / (6.0 * x * r6);
            let dx = f / fp;
            if dx.abs() < 1e-10 {
                break;
            }
            x -= dx;
        }
        x
    }
}

/// I + A + A²/2 + … (k terms after I).
fn truncated_exp(du: &[[f64; 3]; 3], k: usize) -> [f64; 9] {
    let a = flatten(du);
    let mut out = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
    let mut term = out;
    for n in 1..=k {
        term = mat_mul(&term, &a);
        for v in term.iter_mut() {
            *v /= n as f64;
        }
        for (o, t) in out.iter_mut().zip(&term) {
            *o += t;
        }
    }
    out
}

fn det3(m: &[f64; 9]) -> f64 {
    m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6])
        + m[2] * (m[3] * m[7] - m[4] * m[6])
}

fn to_full(b: &[f64; 6]) -> [f64; 9] {
    [
        b[XX], b[XY], b[XZ], b[XY], b[YY], b[YZ], b[XZ], b[YZ], b[ZZ],
    ]
}

fn to_voigt(m: &[f64; 9]) -> [f64; 6] {
    [
        m[0],
        m[4],
        m[8],
        0.5 * (m[5] + m[7]),
        0.5 * (m[2] + m[6]),
        0.5 * (m[1] + m[3]),
    ]
}

/// dF B dFᵀ.
fn push_forward(df: &[f64; 9], b: &[f64; 6]) -> [f64; 6] {
    let t = mat_mul(df, &to_full(b));
    let dft = [
        df[0], df[3], df[6], df[1], df[4], df[7], df[2], df[5], df[8],
    ];
    to_voigt(&mat_mul(&t, &dft))
}

fn sym_square(b: &[f64; 6]) -> [f64; 6] {
    let f = to_full(b);
    to_voigt(&mat_mul(&f, &f))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn neo_hookean(analysis: Analysis) -> MooneyRivlinMaterial {
        MooneyRivlinMaterial::new(
            &MooneyRivlin {
                name: "rubber".into(),
                rho: 1.0,
                g1: 2.0,
                g2: 0.0,
                k: 10.0,
                uj_option: UJOption::Default,
                alpha: 0.0,
            },
            analysis,
        )
        .unwrap()
    }

    /// Stretch λ applied in many small steps of Δu = (dλ/λ) e_x⊗e_x.
    fn stretch(m: &MooneyRivlinMaterial, lambda: f64, steps: usize) -> PointState {
        let mut st = PointState::default();
        let mut current = 1.0f64;
        let ratio = lambda.powf(1.0 / steps as f64);
        for _ in 0..steps {
            let mut du = [[0.0; 3]; 3];
            du[0][0] = ratio.ln();
            m.update(&du, &mut st, 4);
            current *= ratio;
        }
        assert!((current - lambda).abs() < 1e-12);
        st
    }

    #[test]
    fn uniaxial_strain_matches_the_closed_form_kirchhoff_stress() {
        // F = diag(λ, 1, 1): J = λ, B = diag(λ², 1, 1),
        // τ_xx = G J^{-2/3}(2/3)(λ² − 1) + J(K/2)(J − 1/J).
        let m = neo_hookean(Analysis::PlaneStrain);
        let lambda = 1.2;
        let st = stretch(&m, lambda, 200);
        let j: f64 = lambda;
        let dev = 2.0 * j.powf(-2.0 / 3.0) * (2.0 / 3.0) * (lambda * lambda - 1.0);
        let vol = j * 5.0 * (j - 1.0 / j);
        assert!((st.j - j).abs() < 1e-6, "J = {}", st.j);
        assert!(
            (st.stress[XX] - (dev + vol)).abs() < 1e-4 * (dev + vol),
            "τxx = {}",
            st.stress[XX]
        );
        // The work equals the stored energy W(λ) for this hyperelastic path.
        let i1bar = j.powf(-2.0 / 3.0) * (lambda * lambda + 2.0);
        let w = 1.0 * (i1bar - 3.0) + 5.0 * (0.5 * (j * j - 1.0) - j.ln());
        assert!(
            (st.work - w).abs() < 1e-3 * w,
            "work {} vs W {}",
            st.work,
            w
        );
    }

    #[test]
    fn plane_stress_keeps_the_out_of_plane_stress_zero() {
        let m = neo_hookean(Analysis::PlaneStress);
        let st = stretch(&m, 1.1, 100);
        assert!(st.stress[ZZ].abs() < 1e-8, "τzz = {}", st.stress[ZZ]);
        assert!(
            st.def_grad[8] < 1.0,
            "the plate must thin: Fzz = {}",
            st.def_grad[8]
        );
    }

    #[test]
    fn wave_speed_uses_bulk_and_shear_moduli() {
        let c = neo_hookean(Analysis::ThreeD).wave_speed();
        assert!((c - (10.0f64 + 8.0 / 3.0).sqrt()).abs() < 1e-12);
    }
}
