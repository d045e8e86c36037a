//! Free rotation in the numeric formalism: the hub angle theta is a generalized coordinate,
//! driven by a hub torque, and the mass matrix depends on the state (paper Eqs. 4, 15-19;
//! FORMULATION.md §4).
//!
//! With `x = [theta, q]`, `w = theta'`, `R(q) = R0 + Gh q`, `S(q) = S0 + M q` and
//! `m_tt(q) = ∫rho |s|^2 dV` (a tip body's lever adds the terms of its exact turn,
//! FORMULATION.md §4):
//!
//! ```text
//! [ J_hub + m_tt(q)   R(q)^T ] [ theta'' ]   [ tau(t, y) - 2 w S(q)^T q'               ]
//! [ R(q)              M      ] [ q''     ] = [ w^2 S(q) - 2 w Gh q' - dU/dq - C q'       ]
//! ```
//!
//! and the first-order system is `diag(I, M_x(q)) [x, x']' = [x', F]`.

use super::{NumericBeam, NumericConfig, NumericKernel};
use crate::assembly::FreeAssembly;
use crate::error::Error;
use crate::rotation::Kinematics;

pub use crate::assembly::{FreeHub, TorqueLaw};

/// A beam on a freely rotating hub, by the numeric formalism. State `[theta, q, w, q']`.
#[derive(Clone, Debug)]
pub struct NumericFreeBeam {
    beam: NumericBeam,
    assembly: FreeAssembly<NumericKernel>,
}

crate::__forward_beam_system!(NumericFreeBeam, assembly);

impl NumericFreeBeam {
    /// Builds the free beam. `config.rotation` is not used (the hub angle is a coordinate),
    /// nor checked: [`beam`](Self::beam) has a zero rate instead.
    pub fn new(config: NumericConfig, hub: FreeHub) -> Result<Self, Error> {
        let config = NumericConfig {
            rotation: crate::Rotation::Constant { omega: 0.0 },
            ..config
        };
        let kernel = NumericBeam::kernel_of(&config)?;
        let assembly = FreeAssembly::new(kernel, config.params, hub, config.damping)?
            .with_linear_tension(config.linear_tension)?;
        Ok(NumericFreeBeam {
            beam: NumericBeam::new(config)?,
            assembly,
        })
    }

    /// The elastic part, as a beam with a prescribed rotation at a zero rate.
    pub fn beam(&self) -> &NumericBeam {
        &self.beam
    }

    /// The hub.
    pub fn hub(&self) -> &FreeHub {
        self.assembly.hub()
    }

    /// The assembly of this beam's kernels.
    pub fn assembly(&self) -> &FreeAssembly<NumericKernel> {
        &self.assembly
    }

    /// The assembly of this beam's kernels, mutable: for a tip body, gravity or a tip load.
    pub fn assembly_mut(&mut self) -> &mut FreeAssembly<NumericKernel> {
        &mut self.assembly
    }

    /// Inverse dynamics: the hub torque that gives the hub the rate `kin.omega` and the angular
    /// acceleration `kin.alpha` when the beam is in the state `(q, q')`. Solves the elastic
    /// equations for `q''` with `alpha` given, then the theta equation for the torque.
    pub fn torque_for(&self, kin: Kinematics, q: &[f64], qd: &[f64]) -> Result<f64, Error> {
        self.assembly.torque_for(kin, q, qd)
    }

    /// Angular momentum about the hub axis: `(J_hub + m_tt) w + R(q)^T q'`.
    ///
    /// # Panics
    ///
    /// If `y` is not a state `[theta, q, w, q']` of this beam.
    pub fn angular_momentum(&self, y: &[f64]) -> f64 {
        self.assembly.angular_momentum(y)
    }

    /// Total mechanical energy: hub, beam and tip-body kinetic energy, strain energy and
    /// gravity's potential.
    ///
    /// # Panics
    ///
    /// If `y` is not a state `[theta, q, w, q']` of this beam, as
    /// [`angular_momentum`](Self::angular_momentum).
    pub fn energy(&self, y: &[f64]) -> f64 {
        let layout = "the state [theta, q, w, q'] of this beam";
        crate::assembly::assert_length("y", y, 2 * self.assembly.coordinates(), layout);
        let q = &y[1..self.assembly.coordinates()];
        self.assembly.kinetic_energy(y)
            + self.beam.strain_energy(q)
            + self.assembly.gravity_potential(y)
    }
}
