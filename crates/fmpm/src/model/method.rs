//! Method options and timing.

/// NairnMPM analysis types supported by the engine.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Analysis {
    /// 2D plane strain MPM (10).
    PlaneStrain,
    /// 2D plane stress MPM (11).
    PlaneStress,
    /// 3D MPM (12).
    ThreeD,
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
        }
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

/// Constant grid and particle damping (`<Damping>`, `<PDamping>`), 1/time.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Damping {
    /// Grid damping α_g.
    pub grid: f64,
    /// Particle damping α_p.
    pub particle: f64,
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
}

impl Default for MethodOptions {
    fn default() -> Self {
        MethodOptions {
            shape: ShapeFunction::Classic,
            strain_update: StrainUpdate::UsavgPlus,
            def_grad_terms: None,
            damping: Damping::default(),
        }
    }
}

/// Time step and end time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Timing {
    /// Courant factor C (`TimeFactor`, default 0.5).
    pub cfl_factor: f64,
    /// User time step, used only when smaller than the CFL step (`TimeStep`; default 1 s).
    pub time_step: Option<f64>,
    /// End time (`MaxTime`; default 1 s in NairnMPM).
    pub max_time: f64,
}

impl Default for Timing {
    fn default() -> Self {
        Timing {
            cfl_factor: 0.5,
            time_step: None,
            max_time: 1.0,
        }
    }
}
