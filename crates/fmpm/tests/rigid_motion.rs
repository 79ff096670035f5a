//! Rigid motions of an elastic body, in 2D (plane strain) and 3D.
//!
//! **Problem.** A stress-free elastic block (E = 1 MPa, ν = 0.3, ρ = 1.5 g/cm³ in mm-g-s units,
//! 4 or 8 points per cell) is given a rigid velocity field and left alone: no gravity, no loads.
//!
//! **Analytic solution.** A rigid motion has zero rate of deformation, D = sym(∇v) = 0, so an
//! objective stress rate keeps the stress of every material point constant in a co-rotating
//! frame (e.g. Belytschko, Liu & Moran, *Nonlinear Finite Elements for Continua and Structures*,
//! Wiley 2000, §3.7):
//!
//! - translation, v = v₀: x_p(t) = x_p(0) + v₀ t, σ = 0, kinetic energy constant;
//! - rotation about x_c with spin W (Wx = ω × x), v = W(x − x_c): x_p(t) = x_c + R(t)(x_p(0) − x_c)
//!   with R(t) = exp(W t) (Rodrigues: R = I + sin Θ K + (1 − cos Θ) K², Θ = |ω| t, K = W/|ω|), and
//!   σ(t) = R σ₀ Rᵀ, so an unstressed body stays unstressed.
//!
//! **What the discrete method gives, and what is compared.**
//!
//! 1. *Translation, no BCs* (every shape family). Every node gets v_i = Σ S m v₀ / Σ S m = v₀,
//!    ∇v = v₀ ⊗ Σ_i G_ip = 0 and a_i = 0, so the FLIP update moves each particle by exactly
//!    v₀ Δt per step. Compared, every step and every particle: |x_p − x_p(0) − v₀ t| (max norm)
//!    ≤ 1e-12 (|x_p| + |v₀| t); |σ_p| ≤ 1e-12 E |v₀| t / h (the stress a strain 1e-12 of the
//!    "convected strain" |v₀| t / h would give); |KE/KE₀ − 1| ≤ 1e-12. All three are round-off
//!    bounds, three decades above the observed values (≤ 2.4e-15) and many decades below the
//!    error of any wrong term.
//! 2. *Rotation prescribed on every grid node* (a position-dependent velocity BC v = W(x − x_c)
//!    on all nodes). Every particle then sees ∇v = W exactly (linear fields are reproduced), so
//!    this isolates the constitutive update under rotation:
//!    - Type 1 (hypoelastic): dε = sym(W Δt) = 0, so an unstressed body stays unstressed to
//!      round-off through a quarter turn: max|σ| ≤ 1e-12 E Θ.
//!    - Type 1 with a pre-stress σ₀: the first-order rotation correction is forward Euler on
//!      σ̇ = Wσ − σW. In 2D, with the phasor z = (σ_xx − σ_yy)/2 + i σ_xy, one strain update of
//!      Δt_s multiplies z by (1 + 2iωΔt_s), and USAVG+ does two of Δt/2 per step, so after n
//!      steps z_n = (1 + iωΔt)^{2n} z₀ exactly (σ_xx + σ_yy and σ_zz unchanged). The engine
//!      must reproduce this to round-off (1e-10 |σ₀| after 120 steps), and it differs from the
//!      exact e^{2iΘ} z₀ by |1 + iωΔt|^{2n} − 1 ≈ Θ ωΔt: asserted ≤ 1.2 Θ ωΔt |σ₀| (max over
//!      components and particles). In 3D about a tilted axis, the same error bound is asserted
//!      against R σ₀ Rᵀ (first order in ωΔt).
//!    - Type 8 (Mooney–Rivlin) through a quarter turn: dF is the k-term truncated exponential of
//!      Δu = W Δt/2 (two half-step updates per step). In the plane of rotation each half step
//!      scales lengths by |λ|, |λ|² = 1 + φ² (k = 1) or 1 + φ⁴/4 (k = 2), φ = ωΔt/2, and leaves
//!      the axis a alone; after n steps J = |λ|^{4n} and B = I + (J − 1)(I − a⊗a), so, to first
//!      order in J − 1, the spurious Kirchhoff stress is τ = (J − 1)[K I + G₁(I/3 − a⊗a)].
//!      Asserted within 1% of this prediction for k = 1 and 2 in 2D and 3D (measured 2.4e-3 and
//!      1.9e-3 of it for k = 1, ≤ 1.3e-6 for k = 2). It is first order in Δt for k = 1
//!      (|σ|/(E Θ) = 2.3e-3 at ωΔt = 5e-3) and third order for k = 2 (3.7e-9).
//! 3. *Free rotation, no BCs* (2D, uGIMP, ω = 10 rad/s, to ω t = 0.05). Nodes on the body's
//!    surface get their mass from particles on one side only, so their lumped velocity is that of
//!    the weighted particle centroid x̄_i ≠ x_i: the grid velocity near the surface is not a
//!    rigid field and the surface layer is strained, at a rate proportional to ω (not a material
//!    effect: the hypoelastic error is O(ω²Δt), and ω = 100 gives the same ratios). Compared at
//!    h = 1, 0.5, 0.25 mm: the largest RMS over particles of |σ_p| (in-plane Frobenius) divided
//!    by E ω t (after ω t = 0.005): ≤ 1.5e-2 and falling with h (measured 1.3e-2, 5.0e-3,
//!    3.3e-3); the largest strain energy SE/KE₀, the fraction of the rotation's energy turned
//!    into spurious strain energy: falls at an observed rate ≥ 1.5 (measured 4.0e-2, 7.8e-3,
//!    8.8e-4: rates 2.4, 3.1); and KE + SE within 1e-3 of KE₀ (measured ≤ 8e-5).
//!
//! Measured in cases 1 and 2: translation errors ≤ 2.4e-15; the unstressed Type 1 body under
//! prescribed rotation ≤ 1.4e-16 E Θ; the pre-stress against R σ₀ Rᵀ 0.65 Θ ωΔt (2D) and
//! 0.45 Θ ωΔt (3D) of |σ₀|, and against the 2D discrete formula 8e-13 |σ₀|.

mod common;

use common::*;
use fmpm::model::{
    Analysis, BcDirection, Geometry, MaterialSpec, Model, MooneyRivlin, ShapeFunction, UJOption,
};
use fmpm::tensor_storage::StoredStress;
use fmpm::{Dim, Simulation};

const E: f64 = 1.0e6;
const NU: f64 = 0.3;
const RHO: f64 = 1.5e-3;

/// Stamps a generic test out for 2D and 3D.
macro_rules! dim_tests {
    ($($name:ident),* $(,)?) => {
        mod d2 { $( #[test] fn $name() { super::$name::<fmpm::D2>() } )* }
        mod d3 { $( #[test] fn $name() { super::$name::<fmpm::D3>() } )* }
    };
}

dim_tests! {
    rigid_translation_moves_every_particle_by_v_t_without_stress,
    prescribed_rotation_keeps_an_unstressed_hypoelastic_body_unstressed,
    prescribed_rotation_rotates_a_prestress_objectively,
    prescribed_rotation_of_mooney_rivlin_drifts_only_by_the_truncated_exponential,
}

fn analysis<D: Dim>() -> Analysis {
    if D::N == 3 {
        Analysis::ThreeD
    } else {
        Analysis::PlaneStrain
    }
}

/// The cube (square in 2D) [lo, hi]^N.
fn cube<D: Dim>(lo: f64, hi: f64) -> Geometry {
    if D::N == 3 {
        Geometry::Box {
            min: [lo; 3],
            max: [hi; 3],
        }
    } else {
        Geometry::Rect {
            min: [lo; 2],
            max: [hi; 2],
        }
    }
}

fn axes<D: Dim>(lo: f64, hi: f64) -> Vec<(f64, f64)> {
    vec![(lo, hi); D::N]
}

fn max_abs_stress<D: Dim>(sim: &Simulation<D>) -> f64 {
    (0..sim.particles.len())
        .flat_map(|p| sim.cauchy_stress(p))
        .fold(0.0, |m, s| m.max(s.abs()))
}

fn rigid_translation_moves_every_particle_by_v_t_without_stress<D: Dim>() {
    let h = 1.0;
    let v0 = [3000.0, -2000.0, 1000.0];
    let speed = (0..D::N).map(|k| v0[k] * v0[k]).sum::<f64>().sqrt();
    for shape in [
        ShapeFunction::Classic,
        ShapeFunction::UGimp,
        ShapeFunction::B2Spline,
        ShapeFunction::B2Gimp,
        ShapeFunction::LCpdi,
        ShapeFunction::QCpdi,
        ShapeFunction::B2Cpdi,
    ] {
        if shape == ShapeFunction::QCpdi && D::N == 3 {
            continue;
        }
        let mut model = Model::new(analysis::<D>(), grid(&axes::<D>(-8.0, 8.0), h));
        model.materials.push(linear_elastic("block", RHO, E, NU));
        model.method.shape = shape;
        model.regions.push(body(0, cube::<D>(-2.0, 2.0), v0));
        let mut sim = Simulation::<D>::new(&model).expect("model is valid");
        let ke0 = kinetic_energy(&sim);
        let (mut pos_err, mut stress, mut ke_err) = (0.0f64, 0.0f64, 0.0f64);
        // 60 steps carry the block 3.7 cells (|v| Δt ≈ 0.06 h), through cell changes.
        for _ in 0..60 {
            advance(&mut sim);
            let t = sim.clock.time;
            let pts = &sim.particles;
            for p in 0..pts.len() {
                for (k, &v) in v0.iter().enumerate().take(D::N) {
                    let exact = pts.initial_position[p][k] + v * t;
                    let scale = pts.position[p][k].abs() + (v * t).abs();
                    pos_err = pos_err.max((pts.position[p][k] - exact).abs() / scale);
                }
            }
            stress = stress.max(max_abs_stress(&sim) / (E * speed * t / h));
            ke_err = ke_err.max((kinetic_energy(&sim) / ke0 - 1.0).abs());
        }
        eprintln!(
            "{}D {shape:?}: max rel position error {pos_err:.2e}, max |σ|/(E|v|t/h) {stress:.2e}, \
             max |KE/KE0 - 1| {ke_err:.2e}",
            D::N
        );
        assert!(pos_err <= 1e-12, "{shape:?}: position error {pos_err:e}");
        assert!(stress <= 1e-12, "{shape:?}: stress {stress:e}");
        assert!(
            ke_err <= 1e-12,
            "{shape:?}: kinetic energy change {ke_err:e}"
        );
    }
}

/// Angular velocity used by the rotation cases: about z in 2D, about a tilted axis in 3D (rad/s).
fn omega<D: Dim>() -> [f64; 3] {
    let w = 300.0;
    if D::N == 3 {
        [w / 3.0, 2.0 * w / 3.0, 2.0 * w / 3.0]
    } else {
        [0.0, 0.0, w]
    }
}

/// A block in [−4, 4]^N on h = 1 mm with every grid node driven at v = ω × x (x_c = 0).
fn prescribed_rotation_model<D: Dim>(material: MaterialSpec) -> Model {
    let mut model = Model::new(analysis::<D>(), grid(&axes::<D>(-8.0, 8.0), 1.0));
    model.materials.push(material);
    model.method.shape = ShapeFunction::UGimp;
    model.regions.push(body(0, cube::<D>(-4.0, 4.0), [0.0; 3]));
    let [wx, wy, wz] = omega::<D>();
    let everywhere = cube::<D>(-1.0e3, 1.0e3);
    // v = ω × x; the initial particle velocity is set to the same field below.
    let fields = [
        (BcDirection::X, format!("{wy}*z-{wz}*y")),
        (BcDirection::Y, format!("{wz}*x-{wx}*z")),
        (BcDirection::Z, format!("{wx}*y-{wy}*x")),
    ];
    for (dir, f) in fields.into_iter().take(D::N) {
        model
            .velocity_bcs
            .push(function_velocity(everywhere.clone(), dir, &f));
    }
    if let fmpm::model::MaterialRegion::Body(b) = &mut model.regions[0] {
        b.velocity_functions = [
            Some(position_function(&format!("{wy}*z-{wz}*y"))),
            Some(position_function(&format!("{wz}*x-{wx}*z"))),
            Some(position_function(&format!("{wx}*y-{wy}*x"))),
        ];
    }
    model
}

/// Steps until the rotation angle Θ = |ω| t reaches `angle`; returns (Θ, ωΔt).
fn rotate_to<D: Dim>(sim: &mut Simulation<D>, angle: f64) -> (f64, f64) {
    let w = omega::<D>().iter().map(|x| x * x).sum::<f64>().sqrt();
    let steps = (angle / (w * sim.clock.dt)).round() as usize;
    for _ in 0..steps {
        advance(sim);
    }
    (w * sim.clock.time, w * sim.clock.dt)
}

fn prescribed_rotation_keeps_an_unstressed_hypoelastic_body_unstressed<D: Dim>() {
    let model = prescribed_rotation_model::<D>(linear_elastic("block", RHO, E, NU));
    let mut sim = Simulation::<D>::new(&model).expect("model is valid");
    let (theta, _) = rotate_to(&mut sim, std::f64::consts::FRAC_PI_2);
    let ratio = max_abs_stress(&sim) / (E * theta);
    eprintln!("{}D Type 1, quarter turn: max|σ|/(E Θ) = {ratio:.2e}", D::N);
    assert!(ratio <= 1e-12, "spurious stress {ratio:e} E Θ");
}

/// Row-major 3×3 rotation by angle `theta` about unit axis `a` (Rodrigues).
fn rotation(a: [f64; 3], theta: f64) -> [[f64; 3]; 3] {
    let k = [[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]];
    let mut r = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            let k2: f64 = (0..3).map(|m| k[i][m] * k[m][j]).sum();
            r[i][j] = (i == j) as u8 as f64 + theta.sin() * k[i][j] + (1.0 - theta.cos()) * k2;
        }
    }
    r
}

const VOIGT: [(usize, usize); 6] = [(0, 0), (1, 1), (2, 2), (1, 2), (0, 2), (0, 1)];

fn rotate_stress(r: &[[f64; 3]; 3], s: &[f64; 6]) -> [f64; 6] {
    let mut full = [[0.0; 3]; 3];
    for (k, &(i, j)) in VOIGT.iter().enumerate() {
        full[i][j] = s[k];
        full[j][i] = s[k];
    }
    let mut out = [0.0; 6];
    for (k, &(i, j)) in VOIGT.iter().enumerate() {
        out[k] = (0..3)
            .flat_map(|a| (0..3).map(move |b| (a, b)))
            .map(|(a, b)| r[i][a] * full[a][b] * r[j][b])
            .sum();
    }
    out
}

fn prescribed_rotation_rotates_a_prestress_objectively<D: Dim>() {
    let model = prescribed_rotation_model::<D>(linear_elastic("block", RHO, E, NU));
    let mut sim = Simulation::<D>::new(&model).expect("model is valid");
    // σ₀ (Pa): general in 3D; in 2D only the in-plane components and σ_zz.
    let sigma0: [f64; 6] = if D::N == 3 {
        [100.0, -40.0, 30.0, 15.0, -20.0, 25.0]
    } else {
        [100.0, -40.0, 30.0, 0.0, 0.0, 25.0]
    };
    let norm0 = sigma0.iter().map(|s| s * s).sum::<f64>().sqrt();
    for s in sim.particles.stress.iter_mut() {
        *s = D::Stress::from_voigt(&sigma0.map(|x| x / RHO));
    }
    let (theta, wdt) = rotate_to(&mut sim, 0.6);
    let w = omega::<D>();
    let wn = w.iter().map(|x| x * x).sum::<f64>().sqrt();
    let exact = rotate_stress(&rotation(w.map(|x| x / wn), theta), &sigma0);
    let n = sim.clock.step as i32;
    // The discrete 2D solution: z_n = (1 + iωΔt)^{2n} z₀ (two half-step updates per step).
    let (a0, b0) = ((sigma0[0] - sigma0[1]) / 2.0, sigma0[5]);
    let (mag, arg) = (
        (1.0 + wdt * wdt).sqrt().powi(2 * n),
        2.0 * n as f64 * wdt.atan(),
    );
    let (a_n, b_n) = (
        mag * (a0 * arg.cos() - b0 * arg.sin()),
        mag * (a0 * arg.sin() + b0 * arg.cos()),
    );
    let mean = (sigma0[0] + sigma0[1]) / 2.0;
    let discrete = [mean + a_n, mean - a_n, sigma0[2], 0.0, 0.0, b_n];
    let (mut err_exact, mut err_discrete) = (0.0f64, 0.0f64);
    for p in 0..sim.particles.len() {
        let s = sim.cauchy_stress(p);
        for k in 0..6 {
            err_exact = err_exact.max((s[k] - exact[k]).abs() / norm0);
            err_discrete = err_discrete.max((s[k] - discrete[k]).abs() / norm0);
        }
    }
    eprintln!(
        "{}D Type 1 pre-stress, Θ = {theta:.3}, ωΔt = {wdt:.2e}: error vs RσRᵀ = {err_exact:.3e} \
         = {:.3} Θ ωΔt; vs the discrete 2D formula {err_discrete:.2e}",
        D::N,
        err_exact / (theta * wdt)
    );
    assert!(
        err_exact <= 1.2 * theta * wdt,
        "rotated stress off by {err_exact:e} |σ0|, bound {:e}",
        1.2 * theta * wdt
    );
    if D::N == 2 {
        assert!(
            err_discrete <= 1e-10,
            "differs from (1 + iωΔt)^(2n) by {err_discrete:e} |σ0|"
        );
    }
}

fn prescribed_rotation_of_mooney_rivlin_drifts_only_by_the_truncated_exponential<D: Dim>() {
    let g1 = E / (2.0 * (1.0 + NU));
    let k_bulk = E / (3.0 * (1.0 - 2.0 * NU));
    let material = MaterialSpec::MooneyRivlin(MooneyRivlin {
        name: "rubber".into(),
        rho: RHO,
        g1,
        g2: 0.0,
        k: k_bulk,
        uj_option: UJOption::Default,
        alpha: 0.0,
    });
    let w = omega::<D>();
    let wn = w.iter().map(|x| x * x).sum::<f64>().sqrt();
    let a = w.map(|x| x / wn);
    for terms in [1, 2] {
        let mut model = prescribed_rotation_model::<D>(material.clone());
        model.method.def_grad_terms = Some(terms);
        let mut sim = Simulation::<D>::new(&model).expect("model is valid");
        let (theta, wdt) = rotate_to(&mut sim, std::f64::consts::FRAC_PI_2);
        // Per half step |λ|² = 1 + φ² (1 term) or 1 + φ⁴/4 (2 terms), φ = ωΔt/2, in the plane
        // of rotation; after 2n half steps J = |λ|^(4n) and B = I + ε(I − a⊗a), ε = J − 1.
        let phi = wdt / 2.0;
        let lambda2 = if terms == 1 {
            1.0 + phi * phi
        } else {
            1.0 + phi.powi(4) / 4.0
        };
        let j = lambda2.powi(2 * sim.clock.step as i32);
        let eps = j - 1.0;
        let mut predicted = [0.0; 6];
        for (c, &(i, k)) in VOIGT.iter().enumerate() {
            let delta = (i == k) as u8 as f64;
            predicted[c] = eps * (k_bulk * delta + g1 * (delta / 3.0 - a[i] * a[k])) / j;
        }
        let scale = predicted.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let mut err = 0.0f64;
        for p in 0..sim.particles.len() {
            let s = sim.cauchy_stress(p);
            for c in 0..6 {
                err = err.max((s[c] - predicted[c]).abs() / scale);
            }
        }
        let ratio = max_abs_stress(&sim) / (E * theta);
        eprintln!(
            "{}D Mooney-Rivlin, {terms} term(s), quarter turn, ωΔt = {wdt:.2e}: \
             max|σ|/(E Θ) = {ratio:.3e}; off the predicted drift by {err:.2e} of it",
            D::N
        );
        assert!(
            err <= 0.01,
            "{terms} term(s): drift differs from prediction by {err:e}"
        );
    }
}

/// A free rigid rotation (no BCs) at cell size `h`, run to ω t = 0.05: returns the largest
/// RMS |σ|/(E ω t) seen after ω t = 0.005, the largest SE/KE₀ and the largest |E/E₀ − 1|.
fn free_rotation(h: f64) -> (f64, f64, f64) {
    let w = 10.0;
    let mut model = Model::new(Analysis::PlaneStrain, grid(&[(-8.0, 8.0), (-8.0, 8.0)], h));
    model.materials.push(linear_elastic("block", RHO, E, NU));
    model.method.shape = ShapeFunction::UGimp;
    let (vx, vy) = (format!("-{w}*y"), format!("{w}*x"));
    model.regions.push(body_with_functions(
        0,
        cube::<fmpm::D2>(-4.0, 4.0),
        [0.0; 3],
        [Some(&vx), Some(&vy), None],
    ));
    let mut sim = Simulation::<fmpm::D2>::new(&model).expect("model is valid");
    let e0 = kinetic_energy(&sim);
    let n = sim.particles.len();
    let (mut rms_max, mut se_max, mut drift) = (0.0f64, 0.0f64, 0.0f64);
    while w * sim.clock.time < 0.05 {
        advance(&mut sim);
        let se = strain_energy(&sim);
        se_max = se_max.max(se / e0);
        drift = drift.max(((kinetic_energy(&sim) + se) / e0 - 1.0).abs());
        if w * sim.clock.time >= 0.005 {
            let ms: f64 = (0..n)
                .map(|p| {
                    let s = sim.cauchy_stress(p);
                    s[0] * s[0] + s[1] * s[1] + 2.0 * s[5] * s[5]
                })
                .sum::<f64>()
                / n as f64;
            rms_max = rms_max.max(ms.sqrt() / (E * w * sim.clock.time));
        }
    }
    (rms_max, se_max, drift)
}

#[test]
fn free_rigid_rotation_spurious_surface_stress_converges_with_the_cell_size() {
    let hs = [1.0, 0.5, 0.25];
    let runs: Vec<(f64, f64, f64)> = hs.iter().map(|&h| free_rotation(h)).collect();
    for (h, (rms, se, drift)) in hs.iter().zip(&runs) {
        eprintln!(
            "free rotation h = {h}: max RMS|σ|/(E ω t) = {rms:.3e}, max SE/KE0 = {se:.3e}, \
             max |(KE+SE)/KE0 - 1| = {drift:.2e}"
        );
        assert!(*rms <= 1.5e-2, "h = {h}: spurious stress {rms:e} E ω t");
        assert!(*drift <= 1e-3, "h = {h}: energy drift {drift:e}");
    }
    for i in 1..runs.len() {
        let rate = (runs[i - 1].1 / runs[i].1).log2();
        eprintln!("  SE/KE0 rate h = {} → {}: {rate:.2}", hs[i - 1], hs[i]);
        assert!(
            rate >= 1.5,
            "spurious strain energy falls at rate {rate:.2} < 1.5"
        );
        assert!(
            runs[i].0 < runs[i - 1].0,
            "spurious stress does not fall with h"
        );
    }
}
