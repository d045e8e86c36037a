//! # flexbeam
//!
//! Flexible beams undergoing large rotations (helicopter and wind-turbine blades, robot arms,
//! satellite antennas), after Yuan & Tada's two-stage symbolic-numeric method: the equations of
//! motion of a Timoshenko beam with geometric nonlinearity in a floating frame, and their
//! Jacobian, are derived symbolically once — here by the `beam_system!` procedural macro, at
//! compile time — and solved by implicit integrators at run time.
//!
//! This crate is the facade: it re-exports the run-time crate (`beam-runtime`: integrators,
//! the numeric formalism, simulations), the macro (`beam-macros`) and [`nalgebra`], whose
//! `DMatrix` a hand-written [`OdeSystem`] fills.
//!
//! ```
//! use flexbeam::prelude::*;
//!
//! beam_system! {
//!     /// Model 3 of the paper (second-order geometric stiffness, nonlinear elastic forces).
//!     pub struct Blade {
//!         elements: 4,
//!         shear: true,
//!         geometric_order: 2,
//!         rotation: spin_up(6.0, 15.0),
//!     }
//! }
//!
//! # fn main() -> Result<(), flexbeam::Error> {
//! // The first two seconds of the paper's spin-up; Radau5, rtol 1e-3, atol 1e-6.
//! let run = Blade::default().simulate(0.0..=2.0)?;
//! println!("{}", run.stats()); // steps, failed attempts, f-evals, Jacobians, LUs, solves
//! let (peak, _t) = run.tip().peak_uy();
//! assert!(peak > 0.0 && peak < 0.2);
//! # Ok(())
//! # }
//! ```
//!
//! Model 2 (`geometric_order: 1`) has a strain energy unbounded below and breaks down on this
//! scene near t = 1.3 s. An event function of the state ends its run where the tip deflection
//! passes the beam's length instead, and a failed run keeps its history in the error
//! (`Error::partial_run`):
//!
//! ```
//! use flexbeam::prelude::*;
//!
//! beam_system! {
//!     pub struct Model2 { elements: 4, shear: true, geometric_order: 1, rotation: spin_up(6.0, 15.0) }
//! }
//!
//! # fn main() -> Result<(), flexbeam::Error> {
//! let mut model = Model2::default();
//! let uy = model.elastic_offset() + model.dof() - 2; // the tip's u_y in the state [q, q']
//! let length = model.params().length;
//! let run = model
//!     .simulator()
//!     .stop_when(move |_t, y| y[uy].abs() - length)
//!     .run(0.0..=15.2)?;
//! let stop = &run.events()[0];
//! println!("the tip passes {length} m at t = {:.4} s", stop.t);
//! assert!(stop.t > 1.0 && stop.t < 1.3);
//!
//! // Without the event the run fails; the error keeps the run up to the failure.
//! let error = Model2::default().simulate(0.0..=15.2).unwrap_err();
//! let partial = error.partial_run().expect("the run up to the failure");
//! assert!(*partial.times().last().unwrap() > 1.29);
//! # Ok(())
//! # }
//! ```
//!
//! A simulation can also be advanced step by step, with the model changed between steps: a
//! [`Stepper`] from the builder borrows the beam, and its `system_mut` gives it back for
//! changes, after which the integrator refreshes its Jacobian and iteration matrices. Here a
//! controller samples the hub angle and rate of a free hub every 0.1 s (`stop_at` ends a step
//! on each sample time) and holds until the next sample the torque that a PD law asks for, to
//! turn the beam towards 2 rad (`set_torque` is generated for `rotation: free(..)`); the
//! builder's event stops the stepping where the hub has turned by 90 degrees:
//!
//! ```
//! use flexbeam::prelude::*;
//! use std::f64::consts::FRAC_PI_2;
//!
//! fn idle(_t: f64, _y: &[f64]) -> f64 {
//!     0.0
//! }
//!
//! beam_system! {
//!     pub struct Arm { elements: 2, geometric_order: 2, rotation: free(hub_inertia = 2.5, torque = idle) }
//! }
//!
//! # fn main() -> Result<(), flexbeam::Error> {
//! let mut arm = Arm::default();
//! let w = Arm::COORDINATES; // the state is [theta, q, w, q']: the hub rate is y[w]
//! let mut stepper = arm
//!     .simulator()
//!     .solver(Method::Radau5)
//!     .stop_when(|_t, y| y[0] - FRAC_PI_2) // the hub angle passes 90 degrees
//!     .stepper(0.0..=4.0)?;
//! let mut t = 0.0;
//! while !stepper.finished() {
//!     let (theta, rate) = (stepper.y()[0], stepper.y()[w]);
//!     let tau = 60.0 * (2.0 - theta) - 25.0 * rate;
//!     stepper.system_mut().set_torque(move |_t, _y| tau); // held for the next 0.1 s
//!     stepper.restart(); // the torque jumps: the method starts afresh from here
//!     t = (t + 0.1_f64).min(4.0);
//!     stepper.stop_at(t)?; // or the event's crossing, where the stepping ends
//! }
//! assert!(stepper.stopped_by_event());
//! let stop = &stepper.events()[0];
//! println!("the hub passes 90 degrees at t = {:.3} s; {}", stop.t, stepper.stats());
//! assert!((stepper.y()[0] - FRAC_PI_2).abs() < 1e-9 && stop.t == stepper.t());
//! # Ok(())
//! # }
//! ```
//!
//! Models 1, 2 and 3 are the same invocation with `geometric_order: 0`, `1`, `2`. The numeric
//! formalism ([`numeric::NumericBeam`]) solves the same equations assembled by quadrature at
//! run time, with a finite-difference Jacobian; the generated and numeric systems agree to
//! round-off.

pub use beam_macros::beam_system;
pub use beam_runtime::*;

/// The linear-algebra crate of the run time, re-exported for programs that implement
/// [`OdeSystem`] themselves: [`OdeSystem::mass`] and [`OdeSystem::jacobian`] write into an
/// `nalgebra::DMatrix<f64>`, and with this re-export the matrix type is always the version the
/// integrators use, with no dependency of your own.
///
/// ```
/// use flexbeam::nalgebra::DMatrix;
/// use flexbeam::{integrate, Method, OdeSystem, Options};
///
/// /// `y' = -k y`, with its Jacobian.
/// struct Decay {
///     k: f64,
/// }
///
/// impl OdeSystem for Decay {
///     fn size(&self) -> usize {
///         1
///     }
///     fn rhs(&mut self, _t: f64, y: &[f64], f: &mut [f64]) {
///         f[0] = -self.k * y[0];
///     }
///     fn has_jacobian(&self) -> bool {
///         true
///     }
///     fn jacobian(&mut self, _t: f64, _y: &[f64], jac: &mut DMatrix<f64>) {
///         jac[(0, 0)] = -self.k;
///     }
/// }
///
/// # fn main() -> Result<(), flexbeam::Error> {
/// let mut decay = Decay { k: 2.0 };
/// let solution = integrate(Method::Radau5, &mut decay, 0.0, 1.0, &[1.0], &Options::default())?;
/// let y1 = solution.y.last().unwrap()[0];
/// assert!((y1 - (-2.0f64).exp()).abs() < 1e-3);
/// # Ok(())
/// # }
/// ```
pub use nalgebra;

/// The items a typical program needs.
pub mod prelude {
    pub use beam_macros::beam_system;
    pub use beam_runtime::modal::ModalOptions;
    pub use beam_runtime::rotation::{constant, custom, spin_up};
    pub use beam_runtime::{
        BeamModel, BeamParams, Direction, DistributedLoad, Error, Event, Gravity, Kinematics,
        LoadFrame, Method, OdeSystem, Options, PointMass, Rotation, Run, Section, Sections,
        Simulate, StaticOptions, Stats, Stepper, TipBody, TipLoad,
    };
}

/// Paths used by code that `beam_system!` generates (`::flexbeam::__private::...`), and only
/// those, so that a user's crate needs no dependency but this one. Not part of the public API.
#[doc(hidden)]
pub mod __private {
    pub use beam_runtime::numeric::NumericKernel;
    pub use beam_runtime::{__forward_beam_system, __nalgebra, ipow};
    pub use beam_runtime::{
        Assembly, BandMatrix, BeamModel, BeamParams, Corotational, Damping, ElementKernel,
        ElementSection, Error, FreeAssembly, FreeHub, HubKernel, Kinematics, OdeSystem, Rotation,
        Sections,
    };

    /// The element assembly's local patterns and the mesh's global patterns.
    pub mod assembly {
        pub use beam_runtime::assembly::LocalPattern;

        /// The structural non-zeros of an assembled system.
        pub mod mesh {
            pub use beam_runtime::assembly::mesh::{
                free_jacobian_pattern, free_mass_pattern, prescribed_jacobian_pattern,
                prescribed_mass_pattern, FULL_BLOCK,
            };
        }
    }
}
