//! A free elastic bar stretched to about 70% strain: uGIMP separates numerically, lCPDI stays
//! whole and springs back.
//!
//! **Problem.** A neo-Hookean bar (NairnMPM Type 8 with G2 = 0: E = 1 MPa, ν = 0.3, so
//! G1 = E/(2(1+ν)), K = E/(3(1−2ν)); ρ = 1.5 g/cm³; mm-g-s units), −L/2 ≤ x ≤ L/2 with L = 20 mm,
//! 0 ≤ y ≤ 2 mm, plane stress, on h = 1 mm cells with 4 points per cell (ℓ = ½, particle
//! half-size l = h/4), starts unstressed with the stretching velocity field v_x = v₀·2x/L,
//! v₀ = 1.2 c (c = sqrt(E/ρ)), and is left alone: no BCs, no gravity. Time step 0.1 h/c
//! (the end particles move 0.12 h per step), USAVG+, FLIP.
//!
//! **Expected behaviour.** The continuum bar stretches until its strain energy has absorbed the
//! kinetic energy, then springs back through its original length into compression, and keeps
//! oscillating: a neo-Hookean bar's nominal stress rises monotonically in tension, so nothing
//! can break it. (Type 1 is not used: its 1D nominal stress E ln λ/λ peaks at λ = e, where a real
//! hypoelastic bar would neck.) Measured with lCPDI: peak length 1.70 L (70% mean strain) at
//! t = 0.64 L/c, then down to 0.48 L at t ≈ 1.7 L/c.
//!
//! **How separation is detected.** Material neighbours are particles that were next to each
//! other along x in the same row. A uGIMP particle p only reaches nodes closer than h + l, so
//! once two neighbours are more than 2(h + l) = 2.5 h apart no node hears both, and the bar is
//! cut there: a gap with no particles. Independently, each step the two neighbours' node lists
//! (S_ip > 0, from the shape buffers) are intersected; a pair sharing no node has lost contact.
//! A separated bar also cannot spring back: its pieces fly on.
//!
//! **Asserted** (measured values in brackets):
//! - lCPDI: peak length ≥ 1.5 L [1.70 L]; no neighbour pair ever loses contact [0]; the largest
//!   neighbour spacing stays below 2 h [1.33 h]; after the peak the bar contracts below L
//!   [0.48 L].
//! - uGIMP: a gap wider than 2.5 h opens [first at t = 0.56 L/c, at a mean stretch of about
//!   1.65; 8.2 h by t = 0.8 L/c, 12.9 h at the end], neighbour pairs lose contact [8 pairs at
//!   t = 0.54 L/c, up to 20], and the bar is still longer than 2 L at the end, t = 2.2 L/c
//!   [2.52 L, and growing].

mod common;

use common::*;
use fmpm::model::{
    Analysis, Geometry, MaterialSpec, Model, MooneyRivlin, ShapeFunction, StrainUpdate, UJOption,
};
use fmpm::{Simulation, D2};

const E: f64 = 1.0e6;
const NU: f64 = 0.3;
const RHO: f64 = 1.5e-3;
const L: f64 = 20.0;
const HEIGHT: f64 = 2.0;
const H: f64 = 1.0;

/// What one run showed.
#[derive(Debug)]
struct History {
    /// Largest bar length / L.
    peak_length: f64,
    /// Time of the peak (units of L/c).
    peak_time: f64,
    /// Smallest bar length / L after the peak.
    min_after_peak: f64,
    /// Bar length / L at the end.
    final_length: f64,
    /// Largest spacing of material neighbours / h over the run.
    max_gap: f64,
    /// Time the largest gap first exceeded 2(h + l) (units of L/c).
    gap_time: Option<f64>,
    /// Most neighbour pairs without a shared node at one step.
    lost_contact: usize,
    /// First time a pair lost contact (units of L/c).
    contact_time: Option<f64>,
}

fn bar_model(shape: ShapeFunction) -> Model {
    let c = (E / RHO).sqrt();
    let v0 = 1.2 * c;
    let mut model = Model::new(
        Analysis::PlaneStress,
        grid(&[(-4.0 * L, 4.0 * L), (-2.0 * H, HEIGHT + 2.0 * H)], H),
    );
    model.points_per_cell = 4;
    model
        .materials
        .push(MaterialSpec::MooneyRivlin(MooneyRivlin {
            name: "bar".into(),
            rho: RHO,
            g1: E / (2.0 * (1.0 + NU)),
            g2: 0.0,
            k: E / (3.0 * (1.0 - 2.0 * NU)),
            uj_option: UJOption::Default,
            alpha: 0.0,
        }));
    model.method.shape = shape;
    model.method.strain_update = StrainUpdate::UsavgPlus;
    model.timing.time_step = Some(0.1 * H / c);
    let vx = format!("{}*x", 2.0 * v0 / L);
    model.regions.push(body_with_functions(
        0,
        Geometry::Rect {
            min: [-L / 2.0, 0.0],
            max: [L / 2.0, HEIGHT],
        },
        [0.0; 3],
        [Some(&vx), None, None],
    ));
    model
}

fn run(shape: ShapeFunction) -> History {
    let c = (E / RHO).sqrt();
    let mut sim = Simulation::<D2>::new(&bar_model(shape)).expect("model is valid");
    // Material neighbours: consecutive particles along x within a row of initial y.
    let x0 = sim.particles.initial_position.clone();
    let mut order: Vec<usize> = (0..x0.len()).collect();
    order.sort_by(|&a, &b| {
        x0[a][1]
            .total_cmp(&x0[b][1])
            .then(x0[a][0].total_cmp(&x0[b][0]))
    });
    let pairs: Vec<(usize, usize)> = order
        .windows(2)
        .filter(|w| x0[w[0]][1] == x0[w[1]][1])
        .map(|w| (w[0], w[1]))
        .collect();
    let half = sim.particles.half_size[0][0];
    let cut = 2.0 * (H + half);
    let length = |sim: &Simulation<D2>| {
        let xs = sim.particles.position.iter().map(|x| x[0]);
        (xs.clone().fold(f64::MIN, f64::max) - xs.fold(f64::MAX, f64::min)) / L
    };
    let mut h = History {
        peak_length: 0.0,
        peak_time: 0.0,
        min_after_peak: f64::INFINITY,
        final_length: 0.0,
        max_gap: 0.0,
        gap_time: None,
        lost_contact: 0,
        contact_time: None,
    };
    let t_end = 2.2 * L / c;
    let steps = (t_end / sim.clock.dt).ceil() as usize;
    for k in 0..steps {
        advance(&mut sim);
        let t = sim.clock.time * c / L;
        // The shape buffers hold this step's node lists (start-of-step positions).
        let lost = pairs
            .iter()
            .filter(|&&(p, q)| {
                let nodes_of = |p: usize| {
                    let mut list = Vec::new();
                    sim.shapes.visit(p, |n| {
                        if n.included {
                            list.push(n.node)
                        }
                    });
                    list
                };
                let (np, nq) = (nodes_of(p), nodes_of(q));
                !np.iter().any(|i| nq.contains(i))
            })
            .count();
        if lost > 0 && h.contact_time.is_none() {
            h.contact_time = Some(t);
        }
        h.lost_contact = h.lost_contact.max(lost);
        let x = &sim.particles.position;
        let gap = pairs
            .iter()
            .map(|&(p, q)| (x[q][0] - x[p][0]).abs() / H)
            .fold(0.0, f64::max);
        if gap * H > cut && h.gap_time.is_none() {
            h.gap_time = Some(t);
        }
        h.max_gap = h.max_gap.max(gap);
        let len = length(&sim);
        if len > h.peak_length {
            h.peak_length = len;
            h.peak_time = t;
            h.min_after_peak = f64::INFINITY;
        }
        h.min_after_peak = h.min_after_peak.min(len);
        if k % (steps / 11) == 0 {
            eprintln!(
                "{shape:?} t = {t:.2} L/c: length {len:.2} L, largest gap {gap:.2} h, \
                 {lost} pairs without a shared node"
            );
        }
    }
    h.final_length = length(&sim);
    eprintln!("{shape:?}: {h:?}");
    h
}

#[test]
fn stretched_bar_separates_with_ugimp_and_stays_whole_with_lcpdi() {
    let cpdi = run(ShapeFunction::LCpdi);
    assert!(
        cpdi.peak_length >= 1.5,
        "lCPDI: the bar only reached {:.2} L (the test needs more than 50% strain)",
        cpdi.peak_length
    );
    assert_eq!(cpdi.lost_contact, 0, "lCPDI: neighbours lost contact");
    assert!(
        cpdi.max_gap < 2.0,
        "lCPDI: neighbours {:.2} h apart",
        cpdi.max_gap
    );
    assert!(
        cpdi.min_after_peak < 1.0,
        "lCPDI: the bar did not spring back (shortest after the peak {:.2} L)",
        cpdi.min_after_peak
    );

    let gimp = run(ShapeFunction::UGimp);
    assert!(
        gimp.max_gap > 2.5,
        "uGIMP: no gap wider than 2(h + l) opened (largest {:.2} h)",
        gimp.max_gap
    );
    assert!(
        gimp.lost_contact > 0,
        "uGIMP: every neighbour pair kept a shared node"
    );
    assert!(
        gimp.final_length > 2.0,
        "uGIMP: the bar came back to {:.2} L; it should have separated",
        gimp.final_length
    );
}
