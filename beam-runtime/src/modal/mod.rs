//! Small vibrations of a beam spinning at a constant rate, for every beam system: the modes of
//! its linearisation about the steady centrifugal equilibrium, Coriolis coupling included, and a
//! Campbell diagram (frequencies against rate, modes tracked by their shapes).
//!
//! - [`quadratic_modes`]: the gyroscopic eigenproblem `(lambda^2 M + lambda G + K) x = 0` and how
//!   it is solved.
//! - [`Linearization`]: `M`, `G`, `K` of a beam at a rate, from
//!   [`Assembly::linearize`](crate::Assembly::linearize) (any element kernel, generated or
//!   numeric).
//! - [`Campbell`]: a rate sweep with the modes followed by shape correlation, its CSV, and the
//!   crossings with the engine orders (1P, 2P, ...).
//!
//! FORMULATION.md §5 states the linearisation.

mod campbell;
mod gyroscopic;

pub use campbell::{track, Campbell, Crossing, Track};
pub use gyroscopic::quadratic_modes;

use nalgebra::{Complex, DMatrix, DVector};

use crate::error::Error;

/// What a mode does in time.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModeKind {
    /// `x e^{lambda t}` with `lambda = sigma + i omega`, `omega > 0`: a vibration.
    Oscillating,
    /// A real positive eigenvalue: the linearisation is unstable without oscillation, as model 1
    /// spinning faster than its first bending frequency.
    Divergent,
    /// Real negative eigenvalues: a mode damped beyond critical.
    Overdamped,
}

/// One mode of a linearised spinning beam.
#[derive(Clone, Debug, PartialEq)]
pub struct Mode {
    /// The eigenvalue `lambda` (1/s): of a conjugate pair the one with positive imaginary part;
    /// of a real pair the larger.
    pub eigenvalue: Complex<f64>,
    /// The (damped) frequency `Im lambda` (rad/s) of an oscillating mode; `-lambda` for a
    /// divergent one (negative, as the signed frequencies of
    /// [`numeric::modal`](crate::numeric::modal)); zero for an overdamped one.
    pub frequency: f64,
    /// Whether the mode oscillates, diverges or creeps.
    pub kind: ModeKind,
    /// Fraction of the mode's kinetic energy `x^H M x` in the axial coordinates: 0 for pure
    /// bending and shear, 1 for pure axial motion. Coriolis coupling mixes the two.
    pub axial_fraction: f64,
    /// The complex mode shape over the elastic coordinates `[u, v, psi]` node by node,
    /// normalized to `x^H M x = 1` with its largest entry real and positive.
    pub shape: DVector<Complex<f64>>,
}

impl Mode {
    /// The damping ratio `-Re lambda / |lambda|` (zero for an undamped vibration, and for a
    /// zero root, a rigid-body mode).
    pub fn damping_ratio(&self) -> f64 {
        let size = self.eigenvalue.norm();
        if size == 0.0 {
            0.0
        } else {
            -self.eigenvalue.re / size
        }
    }
}

/// Which terms of the linearisation enter the eigenproblem.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ModalOptions {
    /// Keep the Coriolis coupling `G` (the default). Without it the modes are Southwell's, the
    /// frequencies of `K x = omega^2 M x`, as in the classical rotating-beam tables.
    pub coriolis: bool,
    /// Keep the structural damping (the default; there is none unless the beam was declared
    /// with it).
    pub damping: bool,
}

impl Default for ModalOptions {
    fn default() -> Self {
        ModalOptions {
            coriolis: true,
            damping: true,
        }
    }
}

/// A beam linearised about its centrifugal equilibrium at a constant rate:
/// `M x'' + (G_c + C) x' + K x = 0` (`G_c` the Coriolis matrix) for the perturbation `x` of the elastic coordinates.
#[derive(Clone, Debug, PartialEq)]
pub struct Linearization {
    /// The rate of the frame (rad/s).
    pub rate: f64,
    /// The equilibrium elastic coordinates `q*` (the centrifugal stretch).
    pub equilibrium: Vec<f64>,
    /// The mass matrix `M`.
    pub mass: DMatrix<f64>,
    /// The tangent stiffness `K = d^2U/dq^2 - (centrifugal softening)` at `q*`, symmetric.
    pub stiffness: DMatrix<f64>,
    /// The Coriolis matrix `2 Omega G` (`G` the skew element integral of FORMULATION.md §4).
    pub gyroscopic: DMatrix<f64>,
    /// The structural damping matrix `C` (zero for an undamped beam).
    pub damping: DMatrix<f64>,
}

impl Linearization {
    /// The modes with the terms `options` selects, sorted by frequency.
    pub fn modes(&self, options: ModalOptions) -> Result<Vec<Mode>, Error> {
        let n = self.mass.nrows();
        let mut g = DMatrix::zeros(n, n);
        if options.coriolis {
            g += &self.gyroscopic;
        }
        if options.damping {
            g += &self.damping;
        }
        quadratic_modes(&self.mass, &g, &self.stiffness, is_axial)
    }
}

/// Whether elastic coordinate `j` is an axial displacement (`[u, v, psi]` node by node).
pub(crate) fn is_axial(j: usize) -> bool {
    j % 3 == 0
}
