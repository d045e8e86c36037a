//! A satellite antenna slew: the paper's beam (10 m, Table I) on a free hub (FORMULATION.md §4),
//! the hub angle a coordinate of the generated system (`rotation: free(..)`, 4 elements,
//! model 3). A smooth rest-to-rest torque profile, one period of `tau0 sin(2 pi t / T)`, turns a
//! rigid body of the same inertia by 90 degrees in T = 6 s; then the torque is off. The flexible
//! beam lags while accelerating and leads while braking, and afterwards keeps vibrating, which
//! makes the hub oscillate about its final angle. With zero net torque impulse, the angular
//! momentum returns to zero after the manoeuvre and stays there; without damping, the energy
//! stored in the vibration stays constant from then on (both printed as a check).
//!
//! Output of `cargo run --release --example free_hub`: 2937 steps (Radau IIA, the builder's
//! default, at rtol 1e-6), theta = 45.02 deg at mid-manoeuvre (45 for the rigid body), a peak
//! tip deflection of 0.195 m (lagging at -0.148 m at t = 1.5 s, leading at +0.148 m at 4.5 s),
//! then theta within 90 +- 0.04 deg, |u_y| <= 0.0094 m at 8.001 rad/s (the linearised system's
//! first flexible mode is 7.999 rad/s), angular momentum below 1e-6 N m s and the energy
//! 0.00187 J constant to a relative 1.2e-6.
//!
//! Prints the run statistics, theta/omega at a few times, the tip response, and writes the tip
//! history to `target/free_hub/tip.csv`.
//!
//! Run with `cargo run --release --example free_hub`.

use std::f64::consts::PI;
use std::time::Instant;

use flexbeam::numeric::free::{FreeHub, NumericFreeBeam};
use flexbeam::numeric::NumericConfig;
use flexbeam::prelude::*;

/// Hub moment of inertia (kg m^2).
const HUB_INERTIA: f64 = 100.0;
/// Moment of inertia of the undeformed beam about the hub, `rho A L^3 / 3` (kg m^2).
const BEAM_INERTIA: f64 = 1.2 * 1000.0 / 3.0;
/// Slew angle (rad) and duration (s).
const SLEW: f64 = PI / 2.0;
const T_SLEW: f64 = 6.0;

/// `tau0 sin(2 pi t / T)` for `t < T`, sized so that a rigid body of the total inertia turns by
/// `SLEW` and comes to rest at `T`.
fn slew_torque(t: f64, _y: &[f64]) -> f64 {
    if t < T_SLEW {
        let tau0 = SLEW * (HUB_INERTIA + BEAM_INERTIA) * 2.0 * PI / (T_SLEW * T_SLEW);
        tau0 * (2.0 * PI * t / T_SLEW).sin()
    } else {
        0.0
    }
}

beam_system! {
    /// The paper's model 3 beam on a free hub driven by the slew torque.
    pub struct Antenna {
        elements: 4,
        shear: true,
        geometric_order: 2,
        rotation: free(hub_inertia = 100.0, torque = slew_torque),
    }
}

/// The first non-zero frequency (rad/s) of the hub and beam linearised about rest: the
/// generated mass matrix at `y = 0` and the numeric formalism's tangent stiffness (the hub angle
/// itself has none: a rigid-body mode at 0).
fn first_flexible_mode(antenna: &mut Antenna, check: &NumericFreeBeam) -> f64 {
    let (m, o) = (Antenna::STATE_SIZE, Antenna::COORDINATES);
    let mut mass = nalgebra::DMatrix::zeros(m, m);
    antenna.mass(0.0, &vec![0.0; m], &mut mass);
    let mx = mass.view((o, o), (o, o)).into_owned();
    let mut k = nalgebra::DMatrix::zeros(o, o);
    k.view_mut((1, 1), (o - 1, o - 1))
        .copy_from(&check.beam().tangent_stiffness(&vec![0.0; o - 1]));
    let l_inv = mx
        .cholesky()
        .expect("positive definite mass")
        .l()
        .try_inverse()
        .unwrap();
    let a = &l_inv * k * l_inv.transpose();
    a.symmetric_eigen()
        .eigenvalues
        .iter()
        .map(|x| x.max(0.0).sqrt())
        .filter(|&w| w > 1e-6)
        .fold(f64::MAX, f64::min)
}

fn main() -> Result<(), Error> {
    let mut antenna = Antenna::default();
    let t_end = 20.0;
    let start = Instant::now();
    let run = antenna
        .simulator()
        .rtol(1e-6)
        .atol(1e-9)
        .output_step(0.05)
        .run(0.0..=t_end)?;
    let elapsed = start.elapsed().as_secs_f64();
    println!(
        "Antenna slew: 4 elements, model 3, J_hub = {} kg m^2, 90 deg in {T_SLEW} s, then free",
        antenna.hub_inertia()
    );
    println!(
        "{}, rtol 1e-6, atol 1e-9, t in [0, {t_end}]: {:.3} s wall time",
        run.method(),
        elapsed
    );
    println!("{}", run.stats());

    // The same beam in the numeric formalism, for its energy (the state layouts match).
    let check = NumericFreeBeam::new(
        NumericConfig::default(),
        FreeHub::new(HUB_INERTIA, slew_torque),
    )?;
    let o = Antenna::COORDINATES;
    println!();
    println!(
        "{:>6} {:>10} {:>10} {:>10} {:>10} {:>11} {:>10}",
        "t [s]", "theta[deg]", "w [rad/s]", "u_x [m]", "u_y [m]", "H [N m s]", "E [J]"
    );
    for &t in &[0.0, 1.5, 3.0, 4.5, 6.0, 8.0, 10.0, 14.0, 20.0] {
        let k = run
            .times()
            .iter()
            .position(|&s| (s - t).abs() < 1e-9)
            .expect("an output time");
        let y = &run.states()[k];
        let (ux, uy) = antenna.tip(y);
        println!(
            "{t:6.2} {:10.4} {:10.5} {ux:10.2e} {uy:10.5} {:11.3e} {:10.5}",
            y[0].to_degrees(),
            y[o],
            antenna.angular_momentum(y),
            check.energy(y),
        );
    }

    let (peak, t_peak) = run.tip().peak_uy();
    let after: Vec<(f64, f64)> = run
        .tip()
        .iter()
        .filter(|&(t, _, _)| t > T_SLEW)
        .map(|(t, _, uy)| (t, uy))
        .collect();
    let residual = after.iter().fold(0.0f64, |a, &(_, uy)| a.max(uy.abs()));
    let thetas: Vec<f64> = run
        .times()
        .iter()
        .zip(run.states())
        .filter(|(&t, _)| t > T_SLEW)
        .map(|(_, y)| y[0].to_degrees())
        .collect();
    let (lo, hi) = thetas
        .iter()
        .fold((f64::MAX, f64::MIN), |a, &x| (a.0.min(x), a.1.max(x)));
    let energies: Vec<f64> = run
        .times()
        .iter()
        .zip(run.states())
        .filter(|(&t, _)| t > T_SLEW)
        .map(|(_, y)| check.energy(y))
        .collect();
    let (e_lo, e_hi) = energies
        .iter()
        .fold((f64::MAX, f64::MIN), |a, &x| (a.0.min(x), a.1.max(x)));
    // Residual vibration period from the zero crossings of u_y after the slew.
    let crossings: Vec<f64> = after
        .windows(2)
        .filter(|w| w[0].1 * w[1].1 < 0.0)
        .map(|w| w[0].0 - w[0].1 * (w[1].0 - w[0].0) / (w[1].1 - w[0].1))
        .collect();
    println!();
    println!("peak |u_y| = {peak:.4} m at t = {t_peak:.2} s during the slew");
    println!("residual vibration after the slew: |u_y| <= {residual:.4} m");
    if crossings.len() >= 3 {
        let period =
            2.0 * (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
        println!(
            "residual vibration period {period:.3} s ({:.3} rad/s; linearised hub and beam at \
             rest: first flexible mode {:.3} rad/s, between the clamped beam's 3.80 and the \
             pinned beam's 16.7 rad/s)",
            2.0 * PI / period,
            first_flexible_mode(&mut antenna, &check)
        );
    }
    println!("hub angle after the slew oscillates in [{lo:.3}, {hi:.3}] deg (target 90)");
    println!(
        "energy after the slew: {e_lo:.6} .. {e_hi:.6} J (relative spread {:.1e})",
        (e_hi - e_lo) / e_hi
    );

    let dir = std::path::Path::new("target/free_hub");
    std::fs::create_dir_all(dir)?;
    run.tip().write_csv(dir.join("tip.csv"))?;
    println!("tip history written to {}", dir.join("tip.csv").display());
    Ok(())
}
