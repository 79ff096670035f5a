//! Strain measures derived from the deformation gradient for output.

use crate::particles::voigt::*;

/// Biot strain V − I from the left stretch V of F = VR (Voigt, tensor shears). In 2D the
/// in-plane block is decomposed in closed form and V_zz = F_zz.
pub fn biot_strain(f: &[f64; 9], planar: bool) -> [f64; 6] {
    // B = F Fᵀ.
    let mut b = [0.0; 9];
    for i in 0..3 {
        for j in 0..3 {
            b[3 * i + j] = (0..3).map(|k| f[3 * i + k] * f[3 * j + k]).sum();
        }
    }
    let v = if planar {
        let (bxx, byy, bxy) = (b[0], b[4], b[1]);
        let det = (bxx * byy - bxy * bxy).max(0.0).sqrt();
        let tr = (bxx + byy + 2.0 * det).sqrt();
        [(bxx + det) / tr, (byy + det) / tr, f[8], 0.0, 0.0, bxy / tr]
    } else {
        sqrt_sym3(&b)
    };
    [v[XX] - 1.0, v[YY] - 1.0, v[ZZ] - 1.0, v[YZ], v[XZ], v[XY]]
}

/// Square root of a symmetric positive definite 3×3 matrix (row-major), by Jacobi rotations.
fn sqrt_sym3(m: &[f64; 9]) -> [f64; 6] {
    let mut a = *m;
    let mut q = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
    for _ in 0..50 {
        let off = a[1] * a[1] + a[2] * a[2] + a[5] * a[5];
        if off < 1e-30 * (a[0] * a[0] + a[4] * a[4] + a[8] * a[8]) {
            break;
        }
        for (p, r) in [(0usize, 1usize), (0, 2), (1, 2)] {
            let apr = a[3 * p + r];
            if apr == 0.0 {
                continue;
            }
            let theta = (a[3 * r + r] - a[3 * p + p]) / (2.0 * apr);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let t = if theta == 0.0 { 1.0 } else { t };
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            // a ← Jᵀ a J, q ← q J for the rotation in the (p, r) plane.
            for k in 0..3 {
                let (akp, akr) = (a[3 * k + p], a[3 * k + r]);
                a[3 * k + p] = c * akp - s * akr;
                a[3 * k + r] = s * akp + c * akr;
            }
            for k in 0..3 {
                let (apk, ark) = (a[3 * p + k], a[3 * r + k]);
                a[3 * p + k] = c * apk - s * ark;
                a[3 * r + k] = s * apk + c * ark;
            }
            for k in 0..3 {
                let (qkp, qkr) = (q[3 * k + p], q[3 * k + r]);
                q[3 * k + p] = c * qkp - s * qkr;
                q[3 * k + r] = s * qkp + c * qkr;
            }
        }
    }
    let l = [
        a[0].max(0.0).sqrt(),
        a[4].max(0.0).sqrt(),
        a[8].max(0.0).sqrt(),
    ];
    let e = |i: usize, j: usize| {
        (0..3)
            .map(|k| q[3 * i + k] * l[k] * q[3 * j + k])
            .sum::<f64>()
    };
    [e(0, 0), e(1, 1), e(2, 2), e(1, 2), e(0, 2), e(0, 1)]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rotated_stretch(theta: f64, s: [f64; 3]) -> [f64; 9] {
        // F = V R with V = diag(s) and R a rotation about z.
        let (c, sn) = (theta.cos(), theta.sin());
        [
            s[0] * c,
            -s[0] * sn,
            0.0,
            s[1] * sn,
            s[1] * c,
            0.0,
            0.0,
            0.0,
            s[2],
        ]
    }

    #[test]
    fn biot_strain_ignores_rotation_in_2d_and_3d() {
        let f = rotated_stretch(0.7, [1.1, 0.95, 1.02]);
        for planar in [true, false] {
            let e = biot_strain(&f, planar);
            assert!((e[XX] - 0.1).abs() < 1e-12, "{planar}: {e:?}");
            assert!((e[YY] + 0.05).abs() < 1e-12);
            assert!((e[ZZ] - 0.02).abs() < 1e-12);
            assert!(e[XY].abs() < 1e-12);
        }
    }

    #[test]
    fn biot_strain_of_simple_shear_is_symmetric_stretch() {
        let g = 0.2;
        let f = [1.0, g, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
        let e2 = biot_strain(&f, true);
        let e3 = biot_strain(&f, false);
        for k in 0..6 {
            assert!(
                (e2[k] - e3[k]).abs() < 1e-10,
                "component {k}: {e2:?} vs {e3:?}"
            );
        }
    }
}
