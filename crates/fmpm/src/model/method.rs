//! Method options and timing.

use crate::function::UserFunction;

/// NairnMPM analysis types supported by the engine.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Analysis {
    /// 2D plane strain MPM (10).
    PlaneStrain,
    /// 2D plane stress MPM (11).
    PlaneStress,
    /// 3D MPM (12).
    ThreeD,
    /// Axisymmetric MPM (13): x is r, y is z, the out-of-plane direction is θ; extensive
    /// quantities are per radian.
    Axisymmetric,
}

impl Analysis {
    /// True for 3D.
    pub fn is_3d(self) -> bool {
        self == Analysis::ThreeD
    }

    /// NairnMPM's name for the analysis, as the run log prints it.
    pub fn describe(self) -> &'static str {
        match self {
            Analysis::PlaneStrain => "2D Plane Strain MPM Analysis",
            Analysis::PlaneStress => "2D Plane Stress MPM Analysis",
            Analysis::ThreeD => "3D MPM Analysis",
            Analysis::Axisymmetric => "Axisymmetric MPM Analysis",
        }
    }

    /// True for axisymmetric analyses.
    pub fn is_axisymmetric(self) -> bool {
        self == Analysis::Axisymmetric
    }
}

/// Shape-function family (`<GIMP type=..>`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShapeFunction {
    /// Classic (Dirac) MPM: linear grid shape functions at the particle point.
    Classic,
    /// Undeformed GIMP (uniform GIMP).
    UGimp,
    /// Quadratic B-spline grid shape functions at the particle point.
    B2Spline,
    /// Quadratic B-spline averaged over the undeformed particle domain.
    B2Gimp,
    /// Linear CPDI (`lCPDI`, `CPDI`, 2): the linear grid functions sampled at the corners of
    /// the particle domain deformed by F (2D, 3D).
    LCpdi,
    /// Quadratic CPDI (`qCPDI`, 3): linear grid functions sampled at the 9 nodes of a
    /// biquadratic map of the deformed domain (2D only).
    QCpdi,
    /// B2 CPDI (`B2CPDI`, 7): quadratic B-spline grid functions sampled at the corners of the
    /// deformed domain (2D, 3D; equal cell sizes).
    B2Cpdi,
}

impl ShapeFunction {
    /// True for the deformed-domain (CPDI) families.
    pub fn is_cpdi(self) -> bool {
        matches!(
            self,
            ShapeFunction::LCpdi | ShapeFunction::QCpdi | ShapeFunction::B2Cpdi
        )
    }

    /// True for the families built on quadratic B-spline grid functions.
    pub fn is_b2(self) -> bool {
        matches!(
            self,
            ShapeFunction::B2Spline | ShapeFunction::B2Gimp | ShapeFunction::B2Cpdi
        )
    }
}

/// Strain-update method (`<MPMMethod>` and `<SkipPostExtrapolation/>`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StrainUpdate {
    /// Update stress first (0).
    Usf,
    /// Half before and half after the momentum update, re-extrapolating momenta (2, default).
    UsavgPlus,
    /// As USAVG+, without the re-extrapolation.
    UsavgMinus,
    /// Update stress last, re-extrapolating momenta (3).
    UslPlus,
    /// Update stress last with the updated grid velocities.
    UslMinus,
}

impl StrainUpdate {
    /// True when a strain update runs before the grid forces.
    pub fn updates_first(self) -> bool {
        matches!(
            self,
            StrainUpdate::Usf | StrainUpdate::UsavgPlus | StrainUpdate::UsavgMinus
        )
    }

    /// True when a strain update runs after the particle update.
    pub fn updates_last(self) -> bool {
        !matches!(self, StrainUpdate::Usf)
    }

    /// True when the last update re-extrapolates momenta first ("+").
    pub fn reextrapolates(self) -> bool {
        matches!(self, StrainUpdate::UsavgPlus | StrainUpdate::UslPlus)
    }

    /// The name NairnMPM prints.
    pub fn describe(self) -> &'static str {
        match self {
            StrainUpdate::Usf => "USF",
            StrainUpdate::UsavgPlus => "USAVG (+2nd extrap)",
            StrainUpdate::UsavgMinus => "USAVG (-2nd extrap)",
            StrainUpdate::UslPlus => "USL (+2nd extrap)",
            StrainUpdate::UslMinus => "USL (-2nd extrap)",
        }
    }
}

/// A function of time with the scales that carry its units: value(t) = value_scale · f(time_scale · t).
#[derive(Debug, Clone, PartialEq)]
pub struct TimeFunction {
    /// f(t).
    pub function: UserFunction,
    /// Multiplies engine time to give the function's `t` (NairnMPM Legacy: 1e3, s → ms).
    pub time_scale: f64,
    /// Multiplies the function's value to give engine units.
    pub value_scale: f64,
}

impl TimeFunction {
    /// The value at engine time `t`.
    pub fn at(&self, t: f64) -> f64 {
        self.value_scale
            * self.function.eval(&crate::function::FunctionArgs {
                t: t * self.time_scale,
                ..Default::default()
            })
    }
}

/// Nosé–Hoover-type feedback damping (`FeedbackDamping`, `PFeedbackDamping`):
/// dα/dt = 2 g (K − K_T(t))/M from the grid kinetic energy K and mass M
/// (`fmpm-algorithm-notes.md` §6.3, §12.6).
#[derive(Debug, Clone, PartialEq)]
pub struct FeedbackDamping {
    /// Gain g = Q⁻¹ (1/length²).
    pub gain: f64,
    /// Target kinetic energy K_T(t) (energy); `None` is 0.
    pub target: Option<TimeFunction>,
    /// Cap on the feedback part of α (1/time); `None` is uncapped.
    pub max_alpha: Option<f64>,
}

/// Grid and particle damping (`<Damping>`, `<PDamping>`, their feedback forms and material
/// `PDamping`), in 1/time. It acts only in the particle update.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Damping {
    /// Constant grid damping α_g (ignored when `grid_function` is given).
    pub grid: f64,
    /// Constant particle damping α_p (ignored when `particle_function` is given).
    pub particle: f64,
    /// α_g as a function of time.
    pub grid_function: Option<TimeFunction>,
    /// α_p as a function of time.
    pub particle_function: Option<TimeFunction>,
    /// Feedback part of α_g.
    pub grid_feedback: Option<FeedbackDamping>,
    /// Feedback part of α_p.
    pub particle_feedback: Option<FeedbackDamping>,
    /// Material `PDamping` constants (0-based material, α_p): each replaces the whole α_p of
    /// that material's particles, feedback part included.
    pub material_particle: Vec<(usize, f64)>,
}

impl Damping {
    /// The simple (non-feedback) α_g at time t.
    pub fn grid_at(&self, t: f64) -> f64 {
        self.grid_function.as_ref().map_or(self.grid, |f| f.at(t))
    }

    /// The simple (non-feedback) α_p at time t.
    pub fn particle_at(&self, t: f64) -> f64 {
        self.particle_function
            .as_ref()
            .map_or(self.particle, |f| f.at(t))
    }
}

/// Method options.
#[derive(Debug, Clone, PartialEq)]
pub struct MethodOptions {
    /// Shape functions (NairnMPM default without `<GIMP>`: Classic).
    pub shape: ShapeFunction,
    /// Strain update (default USAVG+).
    pub strain_update: StrainUpdate,
    /// Terms in the incremental deformation gradient (`DefGradTerms`; `None` = 2 in 2D, 1 in 3D).
    pub def_grad_terms: Option<usize>,
    /// Damping.
    pub damping: Damping,
    /// Particles carry their velocity gradient and extrapolate affine momenta
    /// (`<TrackParticleSpin/>`, the "+PS" analyses); with FMPM(1) every step and B2SPLINE this is
    /// APIC.
    pub track_velocity_gradient: bool,
    /// On a 3D tartan grid, divide the z component of the tartan-GIMP gradient by the cell's
    /// y size, as NairnMPM 19 does (`nairnmpm-behaviour-cpdi-axisym-tartan.md` §2.8, "3D
    /// defect"; it matters only where h_y ≠ h_z). Default true, to reproduce NairnMPM; false
    /// uses the z size. No XML attribute sets it.
    pub tartan_z_gradient_uses_y_size: bool,
    /// CPDI domain truncation radius ρ in cell units (`<CPDIrcrit>`; NairnMPM default: off).
    /// When set, a half-diagonal of a deformed CPDI domain longer than ρ × (smallest cell side)
    /// is shortened to that length (Homel et al. 2016). Must be > 0 with a CPDI family; ignored
    /// by the others.
    pub cpdi_rcrit: Option<f64>,
}

impl Default for MethodOptions {
    fn default() -> Self {
        MethodOptions {
            shape: ShapeFunction::Classic,
            strain_update: StrainUpdate::UsavgPlus,
            def_grad_terms: None,
            damping: Damping::default(),
            track_velocity_gradient: false,
            tartan_z_gradient_uses_y_size: true,
            cpdi_rcrit: None,
        }
    }
}

/// Time step and end time (`mpm-methods-and-simulation-timing.md`, "Theory: MPM Time Step";
/// `nairnmpm-behaviour-cpdi-axisym-tartan.md` §4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Timing {
    /// Courant factor C (`TimeFactor`, `Timing CFL`; default 0.5).
    pub cfl_factor: f64,
    /// User time step, used only when smaller than the CFL step (`TimeStep`; default 1 s).
    pub time_step: Option<f64>,
    /// End time (`MaxTime`; default 1 s in NairnMPM).
    pub max_time: f64,
    /// Transport Courant factor F, 0 < F < 1 (`TransTimeFactor`, `Timing TransCFL`; default
    /// 0.5). It scales the transport limit Δt_T = F Δx_min²/(2κ_max) of the initial time step
    /// and of AdjustTimeStep, so it has no effect until a transport task (conduction,
    /// diffusion) is active, which fmpm does not have yet.
    pub transport_factor: f64,
    /// Restarting time steps whose nodal travel is too large (`<RestartScaling>`); `None` is
    /// off (NairnMPM's default).
    pub restart: Option<RestartScaling>,
}

impl Default for Timing {
    fn default() -> Self {
        Timing {
            cfl_factor: 0.5,
            time_step: None,
            max_time: 1.0,
            transport_factor: 0.5,
            restart: None,
        }
    }
}

/// `<RestartScaling CFL="φ">s</RestartScaling>`: restart a step whose implied nodal
/// displacement exceeds φ Δx_min, with Δt scaled by |s|
/// (`nairnmpm-behaviour-cpdi-axisym-tartan.md` §4.2).
///
/// The numbers are kept as NairnMPM reads them: restarting is on when |s| > 1e-6; |s| is the
/// factor on Δt, except that |s| > 1 becomes 0.5; s < 0 is the verbose mode (a line for each
/// restart). Only USL+ and USL− can restart.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RestartScaling {
    /// s, signed as given (the element text).
    pub scaling: f64,
    /// φ, the largest nodal travel in one step in units of the smallest cell side (`CFL`
    /// attribute; default 0.5).
    pub cfl: f64,
}

impl RestartScaling {
    /// The `CFL` attribute's default φ.
    pub const DEFAULT_CFL: f64 = 0.5;

    /// True when restarting is on (|s| > 1e-6).
    pub fn is_on(&self) -> bool {
        self.scaling.abs() > 1e-6
    }

    /// The factor on Δt at each restart: |s|, or 0.5 when |s| > 1.
    pub fn factor(&self) -> f64 {
        let s = self.scaling.abs();
        if s > 1.0 {
            0.5
        } else {
            s
        }
    }

    /// True for the verbose mode (s < 0).
    pub fn verbose(&self) -> bool {
        self.scaling < 0.0
    }
}
