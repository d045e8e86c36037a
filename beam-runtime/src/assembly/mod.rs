//! One assembly for every beam formalism: what varies between formalisms is an
//! [`ElementKernel`] (the element's mass, force and Jacobian blocks, and its share of the hub
//! equation for a free rotation), and everything else — gathering element coordinates from the
//! global state, scattering element results, the structural patterns, Rayleigh damping, the hub
//! row of a free rotation and its torque law — is ordinary run-time code here, shared by the
//! systems `beam_system!` generates and by the numeric formalism
//! ([`NumericBeam`](crate::numeric::NumericBeam)).
//!
//! - [`mesh`]: element-to-global index maps, gather and scatter, the global patterns.
//! - [`Assembly`]: a beam on a prescribed rotation, state `[q, q']` (FORMULATION.md §4).
//! - [`FreeAssembly`]: a beam on a freely rotating hub, state `[theta, q, w, q']`.
//! - [`Corotational`]: any kernel with its strain energy taken in the element's chord frame.
//! - [`loads`]: the loads at the clamped root and through every node, from the elements'
//!   equations; the drive torque and the energies.
//! - `shape`: the deformed axis along the span in both frames ([`Assembly::deformed_shape`]).
//! - `linearize`: the centrifugal equilibrium at a constant rate, the linearisation about it,
//!   its modes and Campbell diagram ([`Assembly::modes`], [`Assembly::campbell`]).
//! - [`TipBody`], [`PointMass`], [`Gravity`], [`TipLoad`], [`DistributedLoad`]: a rigid body at
//!   the tip, point masses along the span, gravity, a tip load in the floating, inertial or
//!   follower frame ([`LoadFrame`]) and a load per unit length, added by both assemblies to any
//!   kernel's equations (FORMULATION.md §4).
//! - [`Assembly::static_equilibrium`], [`FreeAssembly::static_equilibrium`]: the deformed shape
//!   at rest in the rotating frame (and a free hub's angle).
//!
//! The element coordinates are `e = [u_a, v_a, psi_a, u_b, v_b, psi_b]` of the element's two
//! nodes in the floating frame; node 0 (the hub node) is clamped, so element 0's first three
//! entries are always zero.

mod attachments;
mod corotational;
mod free;
mod linearize;
pub mod loads;
pub mod mesh;
mod prescribed;
mod shape;
mod statics;
mod tension;

pub use attachments::{
    element_weight, DistributedLaw, DistributedLoad, Gravity, LoadFrame, LoadLaw, PointMass,
    TipBody, TipLoad,
};
pub use corotational::Corotational;
pub use free::{FreeAssembly, FreeHub, TorqueLaw};
pub use loads::{EnergyBalance, RootLoads, SectionLoads};
pub use prescribed::{Assembly, HALF_BANDWIDTH};
pub use shape::ShapePoint;
pub use statics::{Equilibrium, StaticOptions};

use crate::error::Error;
use crate::params::BeamParams;

/// What an assembly's elastic coordinates are, for the length errors of its outputs.
pub(crate) const COORDINATES: &str = "the elastic coordinates q of this assembly";

/// What a prescribed rotation's state is, for the length errors of its outputs.
pub(crate) const PRESCRIBED_STATE: &str = "the state [q, q'] of this assembly";

/// `Ok` when `v`, the argument `field` of an output, has the length `expected` of `layout`;
/// otherwise the error naming both lengths (a state of another mesh or hub, or the coordinates
/// `q` alone where the state `[q, q']` is asked for).
pub(crate) fn check_length(
    field: &'static str,
    v: &[f64],
    expected: usize,
    layout: &str,
) -> Result<(), Error> {
    if v.len() == expected {
        Ok(())
    } else {
        Err(Error::InvalidInput {
            field,
            reason: format!(
                "length {} differs from {expected}, the length of {layout}",
                v.len()
            ),
        })
    }
}

/// That the mesh of `kernel` over `params` has elements and element properties that are finite
/// numbers where the element matrices scale them by the element length `l` (`E A / l`,
/// `E I / l^3`, `kappa G A / l`, `rho A l`, `rho I / l`, `E J4 / l^3` and the shear parameter):
/// parameters each in range can still leave them out of the range of f64 together (a length
/// of 1e-300, a mass per length of 1e308), which no integration would survive.
pub(crate) fn check_kernel<K: ElementKernel>(kernel: &K, params: &BeamParams) -> Result<(), Error> {
    crate::params::validate_elements(kernel.elements())?;
    let l = params.length / kernel.elements() as f64;
    let out_of_range = |k: usize, what: &str, v: f64| Error::InvalidInput {
        field: "params",
        reason: format!(
            "element {k} of {} has {what} = {v:e} with l = {l:e} m: the parameters together \
             are out of the range of f64",
            kernel.elements()
        ),
    };
    if !(l > 0.0 && l.is_finite()) {
        return Err(out_of_range(0, "l", l));
    }
    for k in 0..kernel.elements() {
        let s = kernel.section(k);
        let scaled = [
            ("E A / l", s.ea[0] / l),
            ("E I / l^3", s.ei[0] / (l * l * l)),
            ("kappa G A / l", s.kga[0] / l),
            ("kappa G I / l", s.kgi[0] / l),
            ("rho A l", s.rho_a[0] * l),
            ("rho I / l", s.rho_i[0] / l),
            ("E J4 / l^3", s.ej4[0] / (l * l * l)),
            ("phi", kernel.shear_parameter(k)),
            ("a slope", s.ea[1]),
            ("a slope", s.ei[1]),
            ("a slope", s.kga[1]),
            ("a slope", s.kgi[1]),
            ("a slope", s.rho_a[1]),
            ("a slope", s.rho_i[1]),
            ("a slope", s.ej4[1]),
        ];
        if let Some(&(what, v)) = scaled.iter().find(|(_, v)| !v.is_finite()) {
            return Err(out_of_range(k, what, v));
        }
    }
    Ok(())
}

/// The largest magnitude in `v`; NaN when an entry is (`f64::max` would pass over it, and a
/// Newton step of NaN would pass for a converged one).
pub(crate) fn largest_magnitude(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m: f64, x| {
        if x.is_nan() || m.is_nan() {
            f64::NAN
        } else {
            m.max(x.abs())
        }
    })
}

/// The panic of an output that returns a plain value, for a slice of the wrong length: the
/// message of [`check_length`].
#[track_caller]
pub(crate) fn assert_length(field: &'static str, v: &[f64], expected: usize, layout: &str) {
    if let Err(e) = check_length(field, v, expected, layout) {
        panic!("{e}");
    }
}

/// A 6 x 6 element block, row-major: `block[a][b]` couples element coordinates `a` and `b`.
pub type Block6 = [[f64; 6]; 6];

/// Structural non-zeros `(a, b)` of an element block.
pub type LocalPattern = [(usize, usize)];

/// What a formalism supplies per element; [`Assembly`] and [`FreeAssembly`] do the rest.
///
/// Element `k` spans nodes `k` and `k + 1`. Every method receives the element's coordinates
/// `e`, their rates `d` and the frame's rate `w` and angular acceleration `alpha` as plain
/// arrays, so an implementation is straight-line arithmetic with no knowledge of the global
/// state layout.
pub trait ElementKernel {
    /// Number of elements.
    fn elements(&self) -> usize;

    /// The shear parameter `phi = 12 E I / (kappa G A l^2)` of element `k`'s shape functions
    /// (FORMULATION.md §2; 0 for an Euler-Bernoulli element): what interpolates the element's
    /// displacement field between its nodes.
    fn shear_parameter(&self, k: usize) -> f64;

    /// Whether every element carries one axial force, its membrane strain averaged over it
    /// (models 3 and 4 with the averaged membrane): what
    /// [`Assembly::set_linear_tension`] needs. The default is `false`.
    fn one_axial_force(&self) -> bool {
        false
    }

    /// Whether [`force`](Self::force) and [`jacobian`](Self::jacobian) apply the frame's angular
    /// acceleration `alpha`. A kernel derived for a constant rate, or for a free hub (whose
    /// `alpha` is an unknown of the mass matrix), has no such terms and returns `false`: an
    /// [`Assembly`] then takes [`Rotation::Constant`](crate::Rotation::Constant) laws only,
    /// and a [`FreeAssembly`]'s loads add the
    /// Euler forces `-alpha R_e(e)` from [`HubKernel::hub_mass`]. The default is `true`.
    fn accelerating(&self) -> bool {
        true
    }

    /// The section properties of element `k` (its linear fit of a varying section; see
    /// [`Sections`](crate::section::Sections)), for what the assembly adds to the kernel's
    /// equations: the weight under gravity and the mass distribution.
    fn section(&self, k: usize) -> &crate::section::ElementSection;

    /// Writes the constant element mass matrix `M_e = ∫rho N^T N dV` of element `k`.
    fn mass(&self, k: usize, m: &mut Block6);

    /// Writes the element force `f_e(e, e', w, alpha)` of `M_e e'' = f_e` of element `k`
    /// without damping: centrifugal, Euler and Coriolis forces minus the internal force
    /// `dU_e/de`. A kernel whose [`accelerating`](Self::accelerating) is `false` ignores
    /// `alpha`.
    fn force(&self, k: usize, e: &[f64; 6], d: &[f64; 6], w: f64, alpha: f64, out: &mut [f64; 6]);

    /// Whether [`jacobian`](Self::jacobian) is implemented (else the integrators use finite
    /// differences of the assembled right-hand side).
    fn has_jacobian(&self) -> bool {
        false
    }

    /// Writes `df_e/de` into `jq` and `df_e/de'` into `jd` (every entry of the local patterns;
    /// entries outside them must be left zero). Called only when
    /// [`has_jacobian`](Self::has_jacobian) is true.
    #[allow(clippy::too_many_arguments)]
    fn jacobian(
        &self,
        k: usize,
        e: &[f64; 6],
        d: &[f64; 6],
        w: f64,
        alpha: f64,
        jq: &mut Block6,
        jd: &mut Block6,
    ) {
        let _ = (k, e, d, w, alpha, jq, jd);
    }

    /// The structural non-zeros `(a, b)` of `df_e/de` and of `df_e/de'`. The default is the
    /// full 6 x 6 block for both.
    fn local_patterns(&self) -> (&LocalPattern, &LocalPattern) {
        (mesh::FULL_BLOCK, mesh::FULL_BLOCK)
    }

    /// Writes the elastic force `dU_e/de` of element `k` at `e`. The default is minus the
    /// element force at rest (no rates, no frame rotation), where every inertial term vanishes.
    fn elastic_force(&self, k: usize, e: &[f64; 6], out: &mut [f64; 6]) {
        self.force(k, e, &[0.0; 6], 0.0, 0.0, out);
        for v in out.iter_mut() {
            *v = -*v;
        }
    }

    /// Writes the inertial part `f_e + dU_e/de` of the element force (centrifugal, Euler and
    /// Coriolis forces). The default evaluates the force and adds back the elastic force.
    fn inertial_force(
        &self,
        k: usize,
        e: &[f64; 6],
        d: &[f64; 6],
        w: f64,
        alpha: f64,
        out: &mut [f64; 6],
    ) {
        self.force(k, e, d, w, alpha, out);
        let mut elastic = [0.0; 6];
        self.elastic_force(k, e, &mut elastic);
        for (o, x) in out.iter_mut().zip(elastic) {
            *o += x;
        }
    }

    /// Writes the derivatives of [`inertial_force`](Self::inertial_force): `d/de` into `jq`,
    /// `d/de'` into `jd` (zeroed by the caller). Called only when
    /// [`has_jacobian`](Self::has_jacobian) is true. The default takes the Jacobian and adds
    /// back the stiffness.
    #[allow(clippy::too_many_arguments)]
    fn inertial_jacobian(
        &self,
        k: usize,
        e: &[f64; 6],
        d: &[f64; 6],
        w: f64,
        alpha: f64,
        jq: &mut Block6,
        jd: &mut Block6,
    ) {
        self.jacobian(k, e, d, w, alpha, jq, jd);
        let mut stiffness = [[0.0; 6]; 6];
        if self.elastic_stiffness(k, e, &mut stiffness) {
            for (row, srow) in jq.iter_mut().zip(&stiffness) {
                for (x, s) in row.iter_mut().zip(srow) {
                    *x += s;
                }
            }
        }
    }

    /// Writes the tangent stiffness `d^2 U_e / de^2` of element `k` at `e`; returns `false`
    /// when the kernel cannot (the default without [`jacobian`](Self::jacobian): the Jacobian
    /// at rest is minus the stiffness). A kernel with a Jacobian must return `true`: the chord
    /// frame builds its analytic Jacobian from this stiffness.
    fn elastic_stiffness(&self, k: usize, e: &[f64; 6], out: &mut Block6) -> bool {
        if !self.has_jacobian() {
            return false;
        }
        let mut jd = [[0.0; 6]; 6];
        self.jacobian(k, e, &[0.0; 6], 0.0, 0.0, out, &mut jd);
        for row in out.iter_mut() {
            for v in row.iter_mut() {
                *v = -*v;
            }
        }
        true
    }

    /// Writes the linear (model 1) stiffness `K0_e` of element `k`, the Hessian of its strain
    /// energy at rest, for stiffness-proportional damping. Returns `false` when the kernel was
    /// built without it (a generated system declared without damping).
    fn linear_stiffness(&self, k: usize, out: &mut Block6) -> bool {
        let _ = (k, out);
        false
    }

    /// The strain energy `U_e(e)` of element `k`, if the kernel provides it.
    fn strain_energy(&self, k: usize, e: &[f64; 6]) -> Option<f64> {
        let _ = (k, e);
        None
    }
}

/// The terms of a free rotation's hub equation (FORMULATION.md §4) that a kernel supplies for
/// [`FreeAssembly`].
pub trait HubKernel: ElementKernel {
    /// The element's polar moment of inertia `m_tt,e(e) = ∫rho |s|^2 dV` (returned) and its
    /// coupling `R_e(e) = R0_e + Gh_e e` (written into `r`): its part of the hub row of the mass.
    fn hub_mass(&self, k: usize, e: &[f64; 6], r: &mut [f64; 6]) -> f64;

    /// The element's share `g_e(e, e', w) = -2 w S_e(e)^T e'` of the hub equation's right-hand
    /// side, with `S_e(e) = S0_e + M_e e`.
    fn hub_force(&self, k: usize, e: &[f64; 6], d: &[f64; 6], w: f64) -> f64;

    /// `df_e/dw` (written into `fw`), `dg_e/de` (`ge`), `dg_e/de'` (`gd`) and `dg_e/dw`
    /// (returned). Called only when [`ElementKernel::has_jacobian`] is true.
    #[allow(clippy::too_many_arguments)]
    fn hub_jacobian(
        &self,
        k: usize,
        e: &[f64; 6],
        d: &[f64; 6],
        w: f64,
        fw: &mut [f64; 6],
        ge: &mut [f64; 6],
        gd: &mut [f64; 6],
    ) -> f64 {
        let _ = (k, e, d, w, fw, ge, gd);
        0.0
    }
}

/// `start + m_tt(q)` (returned) and the entries of `R(q)`, handed to `add(g, value)` element by
/// element and then for the tip body (`g` the elastic coordinate): the hub terms of the kinetic
/// energy, which a free hub's mass row and a prescribed rotation's drive torque share.
fn hub_row<K: HubKernel>(
    (kernel, attachments): (&K, &attachments::Attachments),
    q: &[f64],
    start: f64,
    mut add: impl FnMut(usize, f64),
) -> f64 {
    let mut m_tt = start;
    for k in 0..kernel.elements() {
        let mut re = [0.0; 6];
        m_tt += kernel.hub_mass(k, &mesh::gather(q, k), &mut re);
        for (a, x) in re.iter().enumerate() {
            if let Some(g) = mesh::global(k, a) {
                add(g, *x);
            }
        }
    }
    m_tt + attachments.add_hub_row(q, add)
}

/// `sum_e g_e(e, e', w)` and the attachments' share of the hub equation's right-hand side at
/// time `t`, hub angle `theta` (FORMULATION.md §4).
fn hub_force<K: HubKernel>(
    (kernel, attachments): (&K, &attachments::Attachments),
    (t, theta, w): (f64, f64, f64),
    q: &[f64],
    qd: &[f64],
) -> f64 {
    let g: f64 = (0..kernel.elements())
        .map(|k| kernel.hub_force(k, &mesh::gather(q, k), &mesh::gather(qd, k), w))
        .sum();
    g + attachments.hub_force(t, theta, q, qd, w)
}

/// Structural damping of an assembled beam.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Damping {
    /// No damping (the paper's benchmark).
    #[default]
    None,
    /// Rayleigh damping `C = a M + b K0`, `M` the mass with the tip body's and the point
    /// masses', `K0` the linear (model 1) stiffness of the floating
    /// frame, constant also for chord-frame kernels, where `b K0` also damps the elements'
    /// rigid rotation (FORMULATION.md §3, "Rayleigh damping").
    Rayleigh {
        /// Mass-proportional coefficient (1/s).
        a: f64,
        /// Stiffness-proportional coefficient (s).
        b: f64,
    },
}

impl Damping {
    /// Checks that the coefficients are finite and non-negative.
    pub fn validate(&self) -> Result<(), Error> {
        if let Damping::Rayleigh { a, b } = *self {
            for (field, value) in [("damping.a", a), ("damping.b", b)] {
                if !(value.is_finite() && value >= 0.0) {
                    return Err(Error::InvalidParameter {
                        field,
                        value,
                        reason: "must be finite and non-negative",
                    });
                }
            }
        }
        Ok(())
    }
}

/// Implements [`OdeSystem`](crate::OdeSystem) and [`BeamModel`](crate::BeamModel) for a type
/// by forwarding to one of its fields, an [`Assembly`] or a [`FreeAssembly`]. Used by the code
/// `beam_system!` generates and by the numeric formalism; not part of the public API.
#[doc(hidden)]
#[macro_export]
macro_rules! __forward_beam_system {
    ($ty:ty, $field:ident) => {
        impl $crate::OdeSystem for $ty {
            #[inline]
            fn size(&self) -> usize {
                $crate::OdeSystem::size(&self.$field)
            }
            #[inline]
            fn mass_kind(&self) -> $crate::MassKind {
                $crate::OdeSystem::mass_kind(&self.$field)
            }
            #[inline]
            fn mass(&mut self, t: f64, y: &[f64], m: &mut $crate::__nalgebra::DMatrix<f64>) {
                $crate::OdeSystem::mass(&mut self.$field, t, y, m)
            }
            #[inline]
            fn rhs(&mut self, t: f64, y: &[f64], f: &mut [f64]) {
                $crate::OdeSystem::rhs(&mut self.$field, t, y, f)
            }
            #[inline]
            fn has_jacobian(&self) -> bool {
                $crate::OdeSystem::has_jacobian(&self.$field)
            }
            #[inline]
            fn jacobian(&mut self, t: f64, y: &[f64], jac: &mut $crate::__nalgebra::DMatrix<f64>) {
                $crate::OdeSystem::jacobian(&mut self.$field, t, y, jac)
            }
            #[inline]
            fn second_order(&self) -> ::core::option::Option<$crate::SecondOrder> {
                $crate::OdeSystem::second_order(&self.$field)
            }
            #[inline]
            fn jacobian_pattern(&self) -> ::core::option::Option<&[(usize, usize)]> {
                $crate::OdeSystem::jacobian_pattern(&self.$field)
            }
            #[inline]
            fn mass_pattern(&self) -> ::core::option::Option<&[(usize, usize)]> {
                $crate::OdeSystem::mass_pattern(&self.$field)
            }
            #[inline]
            fn band_widths(&self) -> ::core::option::Option<(usize, usize)> {
                $crate::OdeSystem::band_widths(&self.$field)
            }
            #[inline]
            fn rounding_scale(&self, y: &[f64], scale: &mut [f64]) -> bool {
                $crate::OdeSystem::rounding_scale(&self.$field, y, scale)
            }
            #[inline]
            fn band_border(&self) -> usize {
                $crate::OdeSystem::band_border(&self.$field)
            }
            #[inline]
            fn jacobian_bands(
                &mut self,
                t: f64,
                y: &[f64],
                jq: &mut $crate::BandMatrix,
                jv: &mut $crate::BandMatrix,
            ) {
                $crate::OdeSystem::jacobian_bands(&mut self.$field, t, y, jq, jv)
            }
            #[inline]
            fn mass_band(&mut self, t: f64, y: &[f64], m: &mut $crate::BandMatrix) {
                $crate::OdeSystem::mass_band(&mut self.$field, t, y, m)
            }
        }

        impl $crate::BeamModel for $ty {
            #[inline]
            fn elements(&self) -> usize {
                $crate::BeamModel::elements(&self.$field)
            }
            #[inline]
            fn params(&self) -> &$crate::BeamParams {
                $crate::BeamModel::params(&self.$field)
            }
            #[inline]
            fn elastic_offset(&self) -> usize {
                $crate::BeamModel::elastic_offset(&self.$field)
            }
            #[inline]
            fn initial_state(&self) -> ::std::vec::Vec<f64> {
                $crate::BeamModel::initial_state(&self.$field)
            }
            #[inline]
            fn root_loads(
                &self,
                t: f64,
                y: &[f64],
            ) -> ::core::option::Option<
                ::core::result::Result<$crate::assembly::RootLoads, $crate::Error>,
            > {
                $crate::BeamModel::root_loads(&self.$field, t, y)
            }
        }
    };
}
