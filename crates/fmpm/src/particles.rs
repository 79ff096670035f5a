//! Material points stored as a structure of arrays.
//!
//! Tensors are 3×3 in every analysis (plane strain carries σ_zz, plane stress ε_zz; a 2D
//! particle stores only the entries that can be non-zero, [`crate::tensor_storage`]); stresses
//! are stored "specific", divided by the reference density ρ0, as NairnMPM stores them, so that
//! the internal force is −m_p σ̃_p·∇S_ip. Voigt order is xx, yy, zz, yz, xz, xy.

use crate::dim::Dim;
use crate::tensor_storage::{StoredDefGrad, StoredStress};

/// Voigt indices.
pub mod voigt {
    /// xx
    pub const XX: usize = 0;
    /// yy
    pub const YY: usize = 1;
    /// zz
    pub const ZZ: usize = 2;
    /// yz
    pub const YZ: usize = 3;
    /// xz
    pub const XZ: usize = 4;
    /// xy
    pub const XY: usize = 5;
}

/// All particles of a simulation.
#[derive(Debug, Clone)]
pub struct ParticleSet<D: Dim> {
    /// Current position x_p (length).
    pub position: Vec<D::Vector>,
    /// Initial position (length).
    pub initial_position: Vec<D::Vector>,
    /// Velocity v_p (length/time).
    pub velocity: Vec<D::Vector>,
    /// Mass m_p (mass), constant.
    pub mass: Vec<f64>,
    /// Half-width of the undeformed particle domain per axis (length).
    pub half_size: Vec<D::Vector>,
    /// Thickness in 2D (length); 1 in 3D.
    pub thickness: Vec<f64>,
    /// Material index, 0-based.
    pub material: Vec<u32>,
    /// Initial material angle about z (degrees).
    pub angle0: Vec<f64>,
    /// Cell number holding the particle (0-based, padded numbering).
    pub cell: Vec<u32>,
    /// Total specific stress σ̃ = σ/ρ0 (Type 8: specific Kirchhoff stress, −P included).
    pub stress: Vec<D::Stress>,
    /// Type 8 specific pressure P (0 for other materials).
    pub pressure: Vec<f64>,
    /// Deformation gradient F, row-major 3×3.
    pub def_grad: Vec<D::DefGrad>,
    /// Left Cauchy–Green tensor B (Type 8), Voigt order.
    pub left_cauchy_green: Vec<[f64; 6]>,
    /// Tracked volume ratio J (Type 8; 1 for small-strain materials).
    pub jacobian: Vec<f64>,
    /// Specific work energy w (energy/mass).
    pub work_energy: Vec<f64>,
    /// Temperature (K), archived; transport comes later.
    pub temperature: Vec<f64>,
    /// External force F_p from particle loads this step.
    pub external_force: Vec<D::Vector>,
    /// Velocity gradient L_p = ∂v/∂x (row-major 3×3; in 2D the z row and column are 0), carried
    /// only when velocity-gradient tracking is on (otherwise empty).
    pub velocity_gradient: Vec<[f64; 9]>,
}

/// Identity deformation gradient.
pub const IDENTITY9: [f64; 9] = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
/// Identity in Voigt form.
pub const IDENTITY6: [f64; 6] = [1.0, 1.0, 1.0, 0.0, 0.0, 0.0];

/// A new particle's defining values (used while generating particles).
#[derive(Debug, Clone, Copy)]
pub struct NewParticle<D: Dim> {
    /// Position.
    pub position: D::Vector,
    /// Velocity.
    pub velocity: D::Vector,
    /// Mass.
    pub mass: f64,
    /// Half-size per axis.
    pub half_size: D::Vector,
    /// Thickness (2D).
    pub thickness: f64,
    /// Material index.
    pub material: u32,
    /// Angle (degrees).
    pub angle: f64,
    /// Cell number.
    pub cell: u32,
    /// Temperature.
    pub temperature: f64,
}

impl<D: Dim> Default for ParticleSet<D> {
    fn default() -> Self {
        ParticleSet {
            position: Vec::new(),
            initial_position: Vec::new(),
            velocity: Vec::new(),
            mass: Vec::new(),
            half_size: Vec::new(),
            thickness: Vec::new(),
            material: Vec::new(),
            angle0: Vec::new(),
            cell: Vec::new(),
            stress: Vec::new(),
            pressure: Vec::new(),
            def_grad: Vec::new(),
            left_cauchy_green: Vec::new(),
            jacobian: Vec::new(),
            work_energy: Vec::new(),
            temperature: Vec::new(),
            external_force: Vec::new(),
            velocity_gradient: Vec::new(),
        }
    }
}

impl<D: Dim> ParticleSet<D> {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.mass.len()
    }

    /// True when there are no particles.
    pub fn is_empty(&self) -> bool {
        self.mass.is_empty()
    }

    /// Appends a particle with zero stress and strain.
    pub fn push(&mut self, p: NewParticle<D>) {
        self.position.push(p.position);
        self.initial_position.push(p.position);
        self.velocity.push(p.velocity);
        self.mass.push(p.mass);
        self.half_size.push(p.half_size);
        self.thickness.push(p.thickness);
        self.material.push(p.material);
        self.angle0.push(p.angle);
        self.cell.push(p.cell);
        self.stress.push(D::Stress::ZERO);
        self.pressure.push(0.0);
        self.def_grad.push(D::DefGrad::IDENTITY);
        self.left_cauchy_green.push(IDENTITY6);
        self.jacobian.push(1.0);
        self.work_energy.push(0.0);
        self.temperature.push(p.temperature);
        self.external_force.push(D::Vector::default());
    }

    /// Releases the capacity that growing the arrays left over.
    pub fn shrink_to_fit(&mut self) {
        self.position.shrink_to_fit();
        self.initial_position.shrink_to_fit();
        self.velocity.shrink_to_fit();
        self.mass.shrink_to_fit();
        self.half_size.shrink_to_fit();
        self.thickness.shrink_to_fit();
        self.material.shrink_to_fit();
        self.angle0.shrink_to_fit();
        self.cell.shrink_to_fit();
        self.stress.shrink_to_fit();
        self.pressure.shrink_to_fit();
        self.def_grad.shrink_to_fit();
        self.left_cauchy_green.shrink_to_fit();
        self.jacobian.shrink_to_fit();
        self.work_energy.shrink_to_fit();
        self.temperature.shrink_to_fit();
        self.external_force.shrink_to_fit();
        self.velocity_gradient.shrink_to_fit();
    }

    /// Current volume V_p = J m_p / ρ0.
    #[inline]
    pub fn volume(&self, p: usize, rho0: f64) -> f64 {
        self.jacobian[p] * self.mass[p] / rho0
    }

    /// Current rotation angle about z (degrees): the initial angle plus the rotation in F.
    pub fn angle_z(&self, p: usize) -> f64 {
        let f = self.def_grad[p].to_matrix();
        self.angle0[p] + (f[3] - f[1]).atan2(f[0] + f[4]).to_degrees()
    }
}
