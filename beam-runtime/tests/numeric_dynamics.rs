//! Dynamics of the numeric formalism: conservation at constant spin, and the first-order
//! structure of the system it presents to the integrators.

use beam_runtime::numeric::{Damping, NumericBeam, NumericConfig};
use beam_runtime::rotation::constant;
use beam_runtime::{Method, Simulate};

/// At constant spin without damping the Jacobi integral `1/2 q'^T M q' + U - 1/2 w^2 ∫rho|s|^2`
/// is conserved (FORMULATION.md §5). The integral (-7.2e3 J) is nearly all the rigid beam's
/// centrifugal potential, which no integration error touches: the drift is measured against
/// the energy the vibration exchanges (the largest strain energy, 1.75 J). With Radau5 at rtol
/// 1e-8 it is 1.2e-6 J, 7e-7 of it, a global error of some 70 rtol after 10 s (about ten
/// periods of the first mode); the bound is 1e-5 of it.
#[test]
fn jacobi_integral_is_conserved_at_constant_spin() {
    let omega = 6.0;
    let mut beam = NumericBeam::new(NumericConfig {
        rotation: constant(omega),
        ..NumericConfig::default()
    })
    .unwrap();
    let run = beam
        .simulator()
        .solver(Method::Radau5)
        .rtol(1e-8)
        .atol(1e-11)
        .output_step(0.1)
        .run(0.0..=10.0)
        .unwrap();
    let h: Vec<f64> = run
        .states()
        .iter()
        .map(|y| beam.jacobi_integral(y, omega))
        .collect();
    // Energy exchanged: the strain energy reached during the run.
    let n = 12;
    let exchanged = run
        .states()
        .iter()
        .map(|y| beam.strain_energy(&y[..n]))
        .fold(0.0, f64::max);
    assert!(
        exchanged > 1e-3,
        "the beam must actually deform: U_max = {exchanged}"
    );
    let drift = h.iter().map(|v| (v - h[0]).abs()).fold(0.0, f64::max);
    println!(
        "Jacobi integral drift {drift:.1e} J against |h| = {:.1e} J, {exchanged:.2e} J exchanged",
        h[0].abs()
    );
    assert!(
        drift < 1e-5 * exchanged,
        "Jacobi integral drift {drift:e} against {exchanged:e} J exchanged"
    );

    // With Rayleigh damping the integral decreases monotonically (up to integration error).
    let mut damped = NumericBeam::new(NumericConfig {
        rotation: constant(omega),
        damping: Damping::Rayleigh { a: 0.05, b: 1e-4 },
        ..NumericConfig::default()
    })
    .unwrap();
    let run = damped
        .simulator()
        .solver(Method::Radau5)
        .rtol(1e-8)
        .atol(1e-11)
        .output_step(0.5)
        .run(0.0..=10.0)
        .unwrap();
    let h: Vec<f64> = run
        .states()
        .iter()
        .map(|y| damped.jacobi_integral(y, omega))
        .collect();
    for w in h.windows(2) {
        assert!(w[1] <= w[0] + 1e-9 * exchanged, "{} > {}", w[1], w[0]);
    }
    assert!(h[0] - h[h.len() - 1] > 0.1 * exchanged);
}
