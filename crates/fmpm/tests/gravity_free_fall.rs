//! A body falling freely in a gravity field, without and with damping (2D and 3D).
//!
//! **Problem.** An elastic block (E = 1 MPa, ν = 0.3, ρ = 1.5 g/cm³; mm-g-s units) with initial
//! velocity v₀ in a uniform gravity field g (tilted, g = (300, −3e6, 200) mm/s², large so that
//! the block falls through a few cells in 100 steps). No BCs.
//!
//! **Analytic solution.** Every material point moves with x(t) = x₀ + v₀t + ½gt², v = v₀ + gt,
//! and the body stays unstressed (uniform acceleration: ∇v = 0). With a damping acceleration
//! −α v (α = α_g + α_p, the grid and particle damping constants): v(t) = v∞ + (v₀ − v∞)e^{−αt},
//! v∞ = g/α (Newton's second law with linear drag).
//!
//! **What the discrete scheme gives.** Every node carries v_i = v_n (uniform field), the grid
//! force is m_i g, so a_i = g and v⁺_i = v_n + gΔt. The FLIP update (`update/kernels.rs`,
//! algorithm notes §12.5) with v_damp = Σ S v⁺ − Δt Σ S a = v_n and ΔV = Δt(g − α v_n) moves
//!
//! x_{n+1} = x_n + Δt(v_n + ½ΔV),  v_{n+1} = v_n + ΔV.
//!
//! - Without damping: x_n = x₀ + v₀ t_n + ½ g Δt² Σ_{k<n}(2k + 1) = x₀ + v₀t_n + ½g t_n² (Σ(2k+1)
//!   = n²) and v_n = v₀ + g t_n: the discrete motion is *exact*, for every shape family.
//!   FMPM(k) (X += ½(V_n + V_{n+1})Δt, V_{n+1} = Σ S v⁺ = v_n + gΔt) is exact too. XPIC(k), as
//!   NairnMPM 19 codes it (X += (S v* + ½(V_{n+1} − V_n))Δt with S v* = v_n + gΔt; algorithm
//!   notes §4 and §12.5, kept for conformance), gives x₀ + v₀t + ½gt² + gΔt·t: asserted as
//!   such, so that any change to that update is noticed.
//! - With damping: v_n = v∞ + (v₀ − v∞)(1 − αΔt)^n exactly, and x_{n+1} = x_n + ½Δt(v_n +
//!   v_{n+1}). The discrete decay (1 − αΔt)^n differs from e^{−αt} by ≈ ½α²Δt t relative.
//!
//! **Compared.** Every step and particle, max norm: position against the discrete formula,
//! relative to |x₀| + |v₀t| + |½gt²| (≤ 1e-12: round-off of at most 100 additions; measured
//! ≤ 2e-15); velocity against the discrete formula relative to |v₀| + |g|t (≤ 1e-12; measured
//! ≤ 2e-14); |σ| ≤ 1e-12 E |v|t/h (stress from round-off only; measured ≤ 5e-15). With damping
//! (αΔt = 0.067), also the continuous solution after three decay times: ≤ αΔt·αt e^{−αt}
//! |v₀ − v∞| (twice the leading difference ½αΔt·αt e^{−αt}; measured 4.9e-3 against 9.9e-3).
//! A wrong sign or factor of g, of the ½ or of α fails these by many orders of magnitude.

mod common;

use common::*;
use fmpm::model::{
    Analysis, CustomTask, Geometry, Model, ParticleUpdate, PeriodicXpic, ShapeFunction,
    XpicSchedule,
};
use fmpm::{Dim, Simulation};

const E: f64 = 1.0e6;
const NU: f64 = 0.3;
const RHO: f64 = 1.5e-3;
const G: [f64; 3] = [300.0, -3.0e6, 200.0];
const V0: [f64; 3] = [200.0, 500.0, -100.0];

macro_rules! dim_tests {
    ($($name:ident),* $(,)?) => {
        mod d2 { $( #[test] fn $name() { super::$name::<fmpm::D2>() } )* }
        mod d3 { $( #[test] fn $name() { super::$name::<fmpm::D3>() } )* }
    };
}

dim_tests! {
    free_fall_is_exactly_x0_plus_v0_t_plus_half_g_t_squared,
    damped_fall_follows_the_discrete_drag_law_and_approaches_g_over_alpha,
}

fn block_in_gravity<D: Dim>(shape: ShapeFunction) -> Model {
    let h = 1.0;
    let (analysis, geometry, limits) = if D::N == 3 {
        (
            Analysis::ThreeD,
            Geometry::Box {
                min: [-2.0, 2.0, -2.0],
                max: [2.0, 6.0, 2.0],
            },
            vec![(-6.0, 6.0), (-6.0, 8.0), (-6.0, 6.0)],
        )
    } else {
        (
            Analysis::PlaneStrain,
            Geometry::Rect {
                min: [-2.0, 2.0],
                max: [2.0, 6.0],
            },
            vec![(-6.0, 6.0), (-6.0, 8.0)],
        )
    };
    let mut model = Model::new(analysis, grid(&limits, h));
    model.materials.push(linear_elastic("block", RHO, E, NU));
    model.method.shape = shape;
    model.regions.push(body(0, geometry, V0));
    model.gravity = G;
    model
}

/// Steps `sim` `steps` times, comparing every particle with `exact(x0, t, n) -> (x, v)` per axis.
/// Returns (max position error, max velocity error, max stress ratio).
fn compare<D: Dim>(
    sim: &mut Simulation<D>,
    steps: usize,
    exact: impl Fn(f64, f64, usize, usize) -> (f64, f64),
) -> (f64, f64, f64) {
    let (mut ex, mut ev, mut es) = (0.0f64, 0.0f64, 0.0f64);
    for _ in 0..steps {
        advance(sim);
        let t = sim.clock.time;
        let n = sim.clock.step as usize;
        let pts = &sim.particles;
        let mut vmax = 0.0f64;
        for p in 0..pts.len() {
            for k in 0..D::N {
                let x0 = pts.initial_position[p][k];
                let (x, v) = exact(x0, t, n, k);
                let xs = x0.abs() + (V0[k] * t).abs() + (0.5 * G[k] * t * t).abs();
                let vs = V0[k].abs() + (G[k] * t).abs();
                ex = ex.max((pts.position[p][k] - x).abs() / xs);
                ev = ev.max((pts.velocity[p][k] - v).abs() / vs);
                vmax = vmax.max(pts.velocity[p][k].abs());
            }
        }
        let smax = (0..pts.len())
            .flat_map(|p| sim.cauchy_stress(p))
            .fold(0.0f64, |m, s| m.max(s.abs()));
        es = es.max(smax / (E * vmax * t / sim.grid.h[0]));
    }
    (ex, ev, es)
}

fn free_fall_is_exactly_x0_plus_v0_t_plus_half_g_t_squared<D: Dim>() {
    let updates = [
        None,
        Some(ParticleUpdate::Fmpm { order: 1 }),
        Some(ParticleUpdate::Fmpm { order: 2 }),
        Some(ParticleUpdate::Xpic { order: 2 }),
    ];
    for shape in [
        ShapeFunction::Classic,
        ShapeFunction::UGimp,
        ShapeFunction::B2Spline,
        ShapeFunction::B2Gimp,
    ] {
        for update in updates {
            let mut model = block_in_gravity::<D>(shape);
            if let Some(update) = update {
                model
                    .custom_tasks
                    .push(CustomTask::PeriodicXpic(PeriodicXpic {
                        update,
                        schedule: XpicSchedule::Steps(1),
                        verbose: false,
                    }));
            }
            let xpic = matches!(update, Some(ParticleUpdate::Xpic { .. }));
            let mut sim = Simulation::<D>::new(&model).expect("model is valid");
            let dt = sim.clock.dt;
            let (ex, ev, es) = compare(&mut sim, 100, |x0, t, _, k| {
                // XPIC as coded in NairnMPM 19 adds gΔt per step to the position update.
                let extra = if xpic { G[k] * dt * t } else { 0.0 };
                (
                    x0 + V0[k] * t + 0.5 * G[k] * t * t + extra,
                    V0[k] + G[k] * t,
                )
            });
            let name = update.map_or("FLIP".to_string(), |u| u.describe());
            eprintln!(
                "{}D {shape:?} {name}: position {ex:.1e}, velocity {ev:.1e}, stress {es:.1e}",
                D::N
            );
            assert!(ex <= 1e-12, "{shape:?} {name}: position error {ex:e}");
            assert!(ev <= 1e-12, "{shape:?} {name}: velocity error {ev:e}");
            assert!(es <= 1e-12, "{shape:?} {name}: stress {es:e}");
        }
    }
}

fn damped_fall_follows_the_discrete_drag_law_and_approaches_g_over_alpha<D: Dim>() {
    let (alpha_g, alpha_p) = (3000.0, 1000.0);
    let alpha = alpha_g + alpha_p;
    let mut model = block_in_gravity::<D>(ShapeFunction::UGimp);
    model.method.damping.grid = alpha_g;
    model.method.damping.particle = alpha_p;
    let mut sim = Simulation::<D>::new(&model).expect("model is valid");
    let dt = sim.clock.dt;
    let r = 1.0 - alpha * dt;
    // v_n = v∞ + (v₀ − v∞) rⁿ; x_n = x₀ + ½Δt Σ_{j<n}(v_j + v_{j+1})
    //     = x₀ + v∞ t + (v₀ − v∞) Δt (1 − rⁿ)(1 + r) / (2(1 − r)).
    let discrete = |x0: f64, t: f64, n: usize, k: usize| {
        let v_inf = G[k] / alpha;
        let rn = r.powi(n as i32);
        let v = v_inf + (V0[k] - v_inf) * rn;
        let x = x0 + v_inf * t + (V0[k] - v_inf) * dt * (1.0 - rn) * (1.0 + r) / (2.0 * (1.0 - r));
        (x, v)
    };
    let steps = (3.0 / (alpha * dt)).ceil() as usize; // three decay times
    let (ex, ev, es) = compare(&mut sim, steps, discrete);
    let t = sim.clock.time;
    let mut e_cont = 0.0f64;
    let mut scale = 0.0f64;
    for p in 0..sim.particles.len() {
        for k in 0..D::N {
            let v_inf = G[k] / alpha;
            let v = v_inf + (V0[k] - v_inf) * (-alpha * t).exp();
            e_cont = e_cont.max((sim.particles.velocity[p][k] - v).abs());
            scale = scale.max((V0[k] - v_inf).abs());
        }
    }
    let bound = alpha * dt * alpha * t * (-alpha * t).exp() * scale;
    eprintln!(
        "{}D damped fall, αΔt = {:.2e}, αt = {:.2}: discrete position {ex:.1e}, velocity {ev:.1e}, \
         stress {es:.1e}; vs e^(-αt): {:.2e} of |v0 - v∞| (bound {:.2e})",
        D::N,
        alpha * dt,
        alpha * t,
        e_cont / scale,
        bound / scale
    );
    assert!(ex <= 1e-12, "position error {ex:e}");
    assert!(ev <= 1e-12, "velocity error {ev:e}");
    assert!(es <= 1e-12, "stress {es:e}");
    assert!(
        e_cont <= bound,
        "continuous drag law off by {e_cont:e} (bound {bound:e})"
    );
}
