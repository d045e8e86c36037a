//! The `beam_system!` procedural macro of flexbeam.
//!
//! At compile time it derives, symbolically and exactly, the equations of motion of a flexible
//! beam in a rotating frame (FORMULATION.md, after Yuan & Tada) and their Jacobian, and expands
//! into a monomorphised system type for the run-time crate's integrators. The pipeline lives in
//! ordinary, unit-tested modules (`expand`): `parse` -> `validate` -> derive (`energy`,
//! `lagrange`, over `poly` and `rational`) -> `cse` -> `emit`.
//!
//! Cost: the derivation is per element and the element loop is not unrolled, so expansion time
//! and code size do not depend on the number of elements (about 13 ms and 31 kB of code for a
//! Timoshenko model 3, 4 ms and 21 kB for Euler-Bernoulli, at 4 as at 4096 elements;
//! `cargo test -p beam-macros --release -- --ignored --nocapture expansion_time` prints them).

mod cse;
mod emit;
mod energy;
mod expand;
mod lagrange;
mod parse;
mod poly;
mod rational;
mod validate;

/// Declares one or more beam systems, deriving their equations of motion and Jacobian at compile
/// time.
///
/// ```ignore
/// beam_system! {
///     /// Doc comments and attributes pass through to the generated type (a `cfg` belongs on the
///     /// invocation: it would reach the struct alone; of the standard derives the struct takes
///     /// `Clone` and `Debug`, and `Default` comes with it).
///     pub struct Blade {
///         elements: 4,                  // required, 1..=4096
///         shear: true,                  // Timoshenko (true) or Euler-Bernoulli (false); default true
///         geometric_order: 2,           // 0, 1, 2 = the paper's models 1, 2, 3 | full = model 4
///                                       // (complete Green-Lagrange strains); default 2
///         membrane: paper,              // paper (default) | averaged: model 3's quartic term
///                                       // E A l/8 (mean (u_y,x)^2)^2 per element (locking-free);
///                                       // model 4: the element mean of E_xx's membrane part
///         sections: uniform,            // uniform (default) | varying: section properties along the
///                                       // span, set at run time (`with_sections`)
///         shear_geometric: true,        // keep the shear strain's geometric part (default true)
///         corotational: false,          // strains in each element's chord frame (default false)
///         tension: mean,                // mean (default) | linear: each element carries the
///                                       // centrifugal tension's linear variation along it
///                                       // (models 3 and 4 with `membrane: averaged`)
///         rotation: spin_up(6.0, 15.0), // spin_up(ws, ts) | constant(omega) | prescribed(path)
///                                       // | free(hub_inertia = J, torque = path); default spin_up(6.0, 15.0)
///         jacobian: analytic,           // analytic (symb2, default) | finite_difference (symb1)
///         damping: none,                // none (default) | rayleigh(a, b): C = a M + b K0
///         length: 10.0,                 // optional overrides of the BeamParams fields: length,
///                                       // youngs_modulus, poisson_ratio, shear_modulus,
///                                       // shear_correction, area, second_moment,
///                                       // mass_per_length, hub_radius (defaults: Table I);
///                                       // positive and within f64's normal range, but
///                                       // poisson_ratio in (-1, 0.5) and hub_radius >= 0
///     }
/// }
/// ```
///
/// `membrane: averaged` replaces model 3's pointwise `E/8 A ∫(u_y,x)^4 dx` by
/// `E A l / 8 (mean over the element of (u_y,x)^2)^2` (the run time's `numeric::Membrane::Averaged`);
/// models 1 and 2 have no quartic term, so there it is accepted and changes nothing.
///
/// `geometric_order: full` is model 4 (`numeric::GEOMETRIC_ORDER_FULL`): the strain energy of a
/// St Venant-Kirchhoff material with the complete Green-Lagrange strains of the element's
/// displacement field, `E_xx = u_x,x + ((u_x,x)^2 + (u_y,x)^2)/2` and
/// `gamma_xy = u_x,y + u_y,x + u_x,x u_x,y`, a sum of squares and so bounded below; its section
/// integral uses the fourth moment `J4 = ∫y^4 dA` (`BeamParams::fourth_moment`).
/// `shear_geometric: false` keeps only the linear shear strain `u_x,y + u_y,x` (models 2 and 3:
/// leaves `U_nl12` out), as `NumericConfig::shear_geometric` does.
///
/// `sections: varying` adds the slope of every section property along an element to the
/// derivation (each property linear in the element, FORMULATION.md §2, "Varying sections") and a
/// constructor `with_sections(params, flexbeam::Sections)` taking a linear taper, a table of
/// stations or a function of the span; the stations are fitted per element at run time.
///
/// `corotational: true` evaluates each element's strain energy in the frame of its own chord
/// (`flexbeam::Corotational`, `NumericConfig::corotational`): a rigid rotation of an element
/// then costs no strain energy exactly, and the models converge with the mesh to the
/// geometrically exact beam (FORMULATION.md §3, "Strains in the chord frame").
///
/// `prescribed(path)` names a `fn(f64) -> Kinematics`. Every mistake is reported, all together,
/// at the offending token.
///
/// `free(hub_inertia = J, torque = path)` makes the hub angle a coordinate (FORMULATION.md §4,
/// paper Eqs. 4, 15-19): `torque` names a `fn(f64, &[f64]) -> f64` of time and the full state
/// (required), `hub_inertia` is `J_hub` in kg m^2 (finite, non-negative; 0 unless given). The
/// hub equation comes from Lagrange's equation with theta as coordinate, `d/dt dT/dw = tau`;
/// the elastic equations are those at the current rate `w` with the `alpha` terms moved to the
/// mass matrix. The per-element `m_tt,e(e)` (the coefficient of `w^2/2` in `T`, quadratic in
/// `e`) and `R_e(e) = R0_e + Gh_e e` (that of `w` is `R_e^T e'`) are derived and emitted as
/// straight-line code; the elastic block `M` is constant and evaluated once.
///
/// For each struct the expansion provides:
/// - `ELEMENTS`, `DOF` (`3 n_e`), `STATE_SIZE` (`6 n_e`),
///   `DERIVATION_SECONDS` (how long the symbolic derivation took in the compiler);
/// - `default_params()` (Table I plus the overrides), `new(params) -> Result<Self, Error>`,
///   `with_sections(params, sections)` (only with `sections: varying`), `Default`;
/// - `with_rotation(rotation)`, `set_rotation(rotation)` and `rotation()` (not for
///   `prescribed`; a `constant` system accepts only constant rates), `with_damping(a, b)`
///   (only with `rayleigh`);
/// - `mass_matrix()` (the constant `n x n` matrix `M`, dense; a tip body's lever at the
///   undeformed tip, `assembly().mass_matrix_at(q)` turned) and `mass_band()` (the same in
///   band form), `jacobian_pattern()` and `mass_pattern()` (the sorted structural non-zeros of
///   `dF/dy` and of the mass),
///   `assembly()` (the run-time `Assembly` of the generated element kernel) and
///   `assembly_mut()` (for what the assembly configures at run time: a tip body, gravity, a
///   tip load; FORMULATION.md §4), `assembly().static_equilibrium(..)`;
/// - `OdeSystem` (state `[q, q']`, `F = [q', f]`, mass `diag(I, M)`, constant unless a tip
///   body's lever turns it, analytic Jacobian
///   for `analytic`, also in band form, second-order structure) and `BeamModel`, hence
///   `simulate` and `simulator`.
///
/// What the expansion derives is an element kernel (the coefficient table and the element
/// functions behind `ElementKernel`, and `HubKernel`: the hub row of every system, for the drive
/// torque, with its derivatives for an analytic free hub); everything else — gather,
/// scatter, patterns, damping, the hub row — is the run-time assembly's.
///
/// A `free` system instead has:
/// - `COORDINATES` (`DOF + 1`), `STATE_SIZE` (`2 (DOF + 1)`), state `[theta, q, w, q']`;
/// - `with_hub_inertia(J)`, `hub_inertia()`, `with_initial_rate(theta0, omega0)`,
///   `initial_rate()` (no `with_rotation`); `set_torque(law)` (a closure in place of the
///   declared torque), `torque(t, y)`, `hub_coupling(q, r) -> m_tt(q)`
///   (writes `R(q)`), `angular_momentum(y)`;
/// - `OdeSystem` with `MassKind::StateDependent`, `mass(t, y)` =
///   `diag(I, [[J_hub + m_tt(q), R(q)^T], [R(q), M]])`,
///   `F = [x', tau(t, y) - 2 w S(q)^T q', w^2 S(q) - 2 w Gh q' - dU/dq - C q']` (with the
///   attachments' terms, a tip body's lever's centripetal ones included), second-order
///   structure with `DOF + 1` coordinates; `BeamModel` with `elastic_offset() = 1` and
///   `initial_state()` from `theta0`, `omega0`.
/// - With `analytic`, `jacobian` is `dF/dy` by the derivation, except the torque row's
///   `d tau/dy`, taken by central differences of the user's law (exactly zero for an open-loop
///   law). It does not contain `d(M(y) v)/dy`: the integrators' Newton matrix uses `M(y)` frozen
///   over a step, as ode15s does for weak state dependence; the step's residual uses the exact
///   `M(y)`, so this only affects Newton's convergence rate, not the solution.
///
/// Generated code names the run time through `::flexbeam::__private`, so the calling crate
/// depends on `flexbeam`.
#[proc_macro]
pub fn beam_system(input: proc_macro::TokenStream) -> proc_macro::TokenStream {
    expand::expand(input.into()).into()
}
