//! Small vibrations of a beam spinning at a constant rate, for every beam system: the modes of
//! its linearisation about the steady centrifugal equilibrium, Coriolis coupling included, and a
//! Campbell diagram (frequencies against rate, modes tracked by their shapes).
//!
//! - [`quadratic_modes`]: the gyroscopic eigenproblem `(lambda^2 M + lambda G + K) x = 0` and how
//!   it is solved.
//! - [`Linearization`]: `M`, `G`, `K` of a beam at a rate, from
//!   [`Assembly::linearize`](crate::Assembly::linearize) (any element kernel, generated or
//!   numeric), or about a static equilibrium under loads, from
//!   [`Assembly::linearize_equilibrium`](crate::Assembly::linearize_equilibrium) (buckling,
//!   flutter, a free hub's pendulum mode).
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
///
/// # The order of the modes
///
/// [`quadratic_modes`] and every `modes` function built on it return the modes by kind and,
/// within a kind, by frequency: the divergent ones first (the fastest-growing first, as their
/// negative frequencies sort), then the neutral ones, then the vibrations from the lowest
/// frequency up, and last the overdamped ones, the slowest-decaying first. An overdamped mode
/// has no frequency to rank among the vibrations: stiffness-proportional damping `b K` makes
/// every mode above about `2 / b` rad/s overdamped, and with their zero frequency such modes
/// would come before the first bending mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModeKind {
    /// `x e^{lambda t}` with `lambda = sigma + i omega`, `omega > 0`: a vibration.
    Oscillating,
    /// A real positive eigenvalue: the linearisation is unstable without oscillation, as model 1
    /// spinning faster than its first bending frequency.
    Divergent,
    /// Real negative eigenvalues: a mode damped beyond critical.
    Overdamped,
    /// A zero eigenvalue: a coordinate with neither stiffness nor damping (a rigid-body mode,
    /// a hub without a restoring torque); its frequency and damping ratio are 0. A root that
    /// is zero up to rounding keeps the kind its computed value has.
    Neutral,
}

/// One mode of a linearised spinning beam.
#[derive(Clone, Debug, PartialEq)]
pub struct Mode {
    /// The eigenvalue `lambda` (1/s): of a conjugate pair the one with positive imaginary part;
    /// of a real pair the larger.
    pub eigenvalue: Complex<f64>,
    /// The (damped) frequency `Im lambda` (rad/s) of an oscillating mode; `-lambda` for a
    /// divergent one (negative, as the signed frequencies of
    /// [`numeric::modal`](crate::numeric::modal)); zero for an overdamped or neutral one.
    pub frequency: f64,
    /// Whether the mode oscillates, diverges or creeps.
    pub kind: ModeKind,
    /// Fraction of the mode's kinetic energy in the axial coordinates: `x_a^H M_aa x_a` over
    /// the sum of that and `x_r^H M_rr x_r` (`a` the axial coordinates, `r` the rest, the hub
    /// angle among them), so that the coupling of the groups through `M` does not count: 0
    /// for pure bending and shear, 1 for pure axial motion. Coriolis coupling mixes the two.
    pub axial_fraction: f64,
    /// The complex mode shape over the linearisation's coordinates (the elastic `[u, v, psi]`
    /// node by node, after the hub angle where [`Linearization::hub_angle`] says so),
    /// normalized to `x^H M x = 1` with its largest entry real and positive.
    pub shape: DVector<Complex<f64>>,
}

impl Mode {
    /// The damping ratio `-Re lambda / |lambda|` (zero for an undamped vibration, and for a
    /// [`Neutral`](ModeKind::Neutral) mode's zero root). For an overdamped mode, whose governing root is real,
    /// it is 1 whatever the damping beyond critical: its size is in the root itself (the
    /// slower of the mode's two decay rates).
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
    /// Keep the Coriolis coupling `G` (the default). Without it, on an undamped beam (or with
    /// [`damping`](Self::damping) off), the modes are Southwell's, the frequencies of
    /// `K x = omega^2 M x`, as in the classical rotating-beam tables.
    pub coriolis: bool,
    /// Keep the damping matrix [`Linearization::damping`] (the default): the structural
    /// damping (there is none unless the beam was declared with it) and, on a free hub at
    /// rest, the torque law's rate terms.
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

/// A beam linearised about an equilibrium: `M x'' + (G_c + C) x' + K x = 0` (`G_c` the
/// Coriolis matrix) for the perturbation `x` of the elastic coordinates (preceded by the hub
/// angle where [`hub_angle`](Self::hub_angle) says so). The equilibrium is the centrifugal one
/// at a constant rate ([`Assembly::linearize`](crate::Assembly::linearize)) or the static one
/// under loads ([`Assembly::linearize_equilibrium`](crate::Assembly::linearize_equilibrium)).
#[derive(Clone, Debug, PartialEq)]
pub struct Linearization {
    /// The rate of the frame (rad/s).
    pub rate: f64,
    /// The equilibrium coordinates `q*` (the centrifugal stretch, or the loaded shape).
    pub equilibrium: Vec<f64>,
    /// The mass matrix `M`.
    pub mass: DMatrix<f64>,
    /// The tangent stiffness `K = d^2U/dq^2 - (centrifugal softening)` at `q*`, with the
    /// loads' prestress and own stiffness about a loaded equilibrium. Symmetric but for a
    /// follower load's circulatory part and, on a free hub, the hub row's terms that have no
    /// counterpart in the hub column: a torque law that reads the beam's coordinates, and the
    /// moments about the hub of a tip load fixed in the floating frame and of a distributed
    /// load (they turn with the frame, so the hub angle does not change them).
    pub stiffness: DMatrix<f64>,
    /// The Coriolis matrix `2 Omega G` (`G` the skew element integral of FORMULATION.md §4).
    pub gyroscopic: DMatrix<f64>,
    /// The damping matrix `C`: the structural damping (zero for an undamped beam) and, on a
    /// free hub at rest, the torque law's rate terms.
    pub damping: DMatrix<f64>,
    /// Whether the first coordinate is the hub angle (a free hub linearised about a loaded
    /// equilibrium at rest, [`FreeAssembly::linearize_equilibrium`](crate::FreeAssembly::linearize_equilibrium));
    /// the elastic coordinates `[u, v, psi]` node by node follow.
    pub hub_angle: bool,
}

impl Linearization {
    /// The modes with the terms `options` selects, in the
    /// [`mode order`](ModeKind#the-order-of-the-modes).
    pub fn modes(&self, options: ModalOptions) -> Result<Vec<Mode>, Error> {
        let n = self.mass.nrows();
        for (field, m) in [("gyroscopic", &self.gyroscopic), ("damping", &self.damping)] {
            if m.shape() != (n, n) {
                return Err(Error::InvalidInput {
                    field,
                    reason: format!(
                        "is {:?}; the mass matrix is {:?}",
                        m.shape(),
                        self.mass.shape()
                    ),
                });
            }
        }
        let mut g = DMatrix::zeros(n, n);
        if options.coriolis {
            g += &self.gyroscopic;
        }
        if options.damping {
            g += &self.damping;
        }
        let offset = usize::from(self.hub_angle);
        quadratic_modes(&self.mass, &g, &self.stiffness, |j| {
            j >= offset && is_axial(j - offset)
        })
    }
}

/// The largest real part of the eigenvalues of `modes` (1/s): the growth rate of the
/// fastest-growing mode, positive when the linearisation is unstable (divergence or flutter),
/// zero to rounding for an undamped stable one; `-inf` for no modes.
pub fn growth_rate(modes: &[Mode]) -> f64 {
    modes
        .iter()
        .map(|m| m.eigenvalue.re)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Whether elastic coordinate `j` is an axial displacement (`[u, v, psi]` node by node).
pub(crate) fn is_axial(j: usize) -> bool {
    j % 3 == 0
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mode(eigenvalue: Complex<f64>) -> Mode {
        Mode {
            eigenvalue,
            frequency: eigenvalue.im,
            kind: ModeKind::Oscillating,
            axial_fraction: 0.0,
            shape: DVector::zeros(1),
        }
    }

    /// A zero root (a rigid-body mode) has no damping ratio to speak of: 0, not NaN; a growing
    /// vibration a negative one, and the growth rate is the largest real part.
    #[test]
    fn damping_ratio_and_growth_rate() {
        assert_eq!(mode(Complex::new(0.0, 0.0)).damping_ratio(), 0.0);
        assert_eq!(mode(Complex::new(-3.0, 4.0)).damping_ratio(), 0.6);
        assert_eq!(mode(Complex::new(3.0, 4.0)).damping_ratio(), -0.6);
        let modes = [mode(Complex::new(-1.0, 2.0)), mode(Complex::new(0.5, 7.0))];
        assert_eq!(growth_rate(&modes), 0.5);
        assert_eq!(growth_rate(&[]), f64::NEG_INFINITY);
    }

    /// A linearisation put together by hand with a matrix of another size is an error naming
    /// it, not a panic in the matrix sum.
    #[test]
    fn a_linearization_of_mismatched_sizes_is_an_error() {
        let lin = Linearization {
            rate: 0.0,
            equilibrium: vec![0.0; 2],
            mass: DMatrix::identity(2, 2),
            stiffness: DMatrix::from_diagonal(&DVector::from_vec(vec![1.0, 4.0])),
            gyroscopic: DMatrix::zeros(2, 2),
            damping: DMatrix::zeros(2, 2),
            hub_angle: false,
        };
        let modes = lin.modes(ModalOptions::default()).unwrap();
        assert_eq!(modes.len(), 2);
        assert!((modes[1].frequency - 2.0).abs() < 1e-12);
        let bad = Linearization {
            damping: DMatrix::zeros(0, 0),
            ..lin
        };
        let e = bad.modes(ModalOptions::default()).unwrap_err();
        assert!(
            matches!(
                e,
                Error::InvalidInput {
                    field: "damping",
                    ..
                }
            ),
            "{e}"
        );
    }
}
