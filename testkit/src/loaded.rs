//! What the tests of loaded beams share: the energy account of a spin-up and the static
//! equilibrium under gravity, set up and evaluated once.

use beam_runtime::assembly::{EnergyBalance, Equilibrium, Gravity, StaticOptions};
use beam_runtime::numeric::NumericBeam;
use beam_runtime::Simulate;

/// The energy account of `beam` (its rotation law and attachments as set) over `[0, 6]` s at
/// rtol 1e-9, atol 1e-11 with outputs every `output_step`: the last entry, the worst residual
/// and the largest swing of gravity's potential or the load's work.
pub fn spin_up_energy_account(
    beam: &mut NumericBeam,
    output_step: f64,
) -> (EnergyBalance, f64, f64) {
    let run = beam
        .simulator()
        .rtol(1e-9)
        .atol(1e-11)
        .output_step(output_step)
        .run(0.0..=6.0)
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
