//! What the tests of loaded beams share: the energy account of a spin-up and the static
//! equilibrium under gravity, set up and evaluated once.

use beam_runtime::assembly::{
    EnergyBalance, Equilibrium, Gravity, StaticOptions, TipBody, TipLoad,
};
use beam_runtime::numeric::NumericBeam;
use beam_runtime::Simulate;

/// Loads `beam` for an energy account: a tip mass `tip_mass` (kg), gravity `g` (m/s^2) along
/// the inertial `-Y`, and a transverse tip force `tip_force sin(0.7 t)` (N) fixed in the
/// floating frame.
pub fn load_for_the_account(beam: &mut NumericBeam, tip_mass: f64, g: f64, tip_force: f64) {
    let a = beam.assembly_mut();
    a.set_tip_body(TipBody::point_mass(tip_mass))
        .expect("a valid tip mass");
    a.set_gravity(Gravity::from_angle(g, -std::f64::consts::FRAC_PI_2))
        .expect("a finite gravity");
    a.set_tip_load(Some(
        TipLoad::constant(0.0, tip_force, 0.0).with_law(|t| (0.7 * t).sin()),
    ))
    .expect("a finite tip load");
}

/// The energy account of `beam` (its rotation law and attachments as set) over `[0, 6]` s at
/// rtol 1e-9, atol 1e-11 with outputs every `output_step`: the last entry, the worst residual
/// and the largest swing of gravity's potential or the load's work.
pub fn spin_up_energy_account(
    beam: &mut NumericBeam,
    output_step: f64,
) -> (EnergyBalance, f64, f64) {
    spin_up_energy_account_to(beam, output_step, 6.0)
}

/// [`spin_up_energy_account`] over `[0, t_end]`.
pub fn spin_up_energy_account_to(
    beam: &mut NumericBeam,
    output_step: f64,
    t_end: f64,
) -> (EnergyBalance, f64, f64) {
    let run = beam
        .simulator()
        .rtol(1e-9)
        .atol(1e-11)
        .output_step(output_step)
        .run(0.0..=t_end)
        .expect("the loaded spin-up runs");
    let balance = beam
        .assembly()
        .energy_balance(&run)
        .expect("the numeric kernel has a strain energy");
    let swing = balance
        .iter()
        .fold(0.0f64, |m, b| m.max(b.gravity.abs()).max(b.load_work.abs()));
    let worst = balance.iter().fold(0.0f64, |m, b| m.max(b.residual.abs()));
    let last = *balance.last().expect("outputs");
    (last, worst, swing)
}

/// The static equilibrium at rest of `beam` with gravity `(0, -g)` set.
pub fn sag_under_gravity(beam: &mut NumericBeam, g: f64) -> Equilibrium {
    beam.assembly_mut()
        .set_gravity(Gravity { x: 0.0, y: -g })
        .expect("a finite gravity");
    beam.assembly()
        .static_equilibrium(&StaticOptions::default())
        .expect("the cantilever has an equilibrium under its weight")
}
