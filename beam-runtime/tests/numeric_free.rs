//! Free rotation in the numeric formalism: conservation without torque, and the inverse-dynamics
//! round trip against the prescribed spin-up (FORMULATION.md §4).

use std::sync::Arc;

use beam_runtime::numeric::free::{FreeHub, NumericFreeBeam};
use beam_runtime::numeric::{NumericBeam, NumericConfig};
use beam_runtime::rotation::spin_up;
use beam_runtime::{BeamModel, Method, OdeSystem, Simulate};
use nalgebra::DMatrix;

/// Without torque or damping, the angular momentum about the hub and the total energy are
/// conserved. The hub is first driven by a smooth torque pulse (1 s), which bends the beam, then
/// left free. Radau5 at rtol 1e-9: both drift by less than 1e-7 of their size afterwards (the
/// states' relative error is about the tolerance; 1e-7 leaves a margin for its accumulation).
#[test]
fn torque_free_hub_conserves_momentum_and_energy() {
    let pulse = |t: f64, _: &[f64]| {
        if t < 1.0 {
            300.0 * (std::f64::consts::PI * t).sin().powi(2)
        } else {
            0.0
        }
    };
    let mut beam =
        NumericFreeBeam::new(NumericConfig::default(), FreeHub::new(5.0, pulse)).unwrap();
    let n = 12;
    let run = beam
        .simulator()
        .solver(Method::Radau5)
        .rtol(1e-9)
        .atol(1e-12)
        .output_times((0..=80).map(|k| 1.0 + 0.1 * k as f64).collect())
        .run(0.0..=9.0)
        .unwrap();
    let h0 = beam.angular_momentum(&run.states()[0]);
    let e0 = beam.energy(&run.states()[0]);
    assert!(
        h0 > 1.0 && e0 > 1.0,
        "the pulse must spin the hub up: H = {h0}, E = {e0}"
    );
    let mut hub_rate = (f64::MAX, f64::MIN);
    let mut tip = 0.0f64;
    for y in run.states() {
        let (h, e) = (beam.angular_momentum(y), beam.energy(y));
        assert!((h - h0).abs() < 1e-7 * h0.abs(), "momentum {h} vs {h0}");
        assert!((e - e0).abs() < 1e-7 * e0.abs(), "energy {e} vs {e0}");
        hub_rate = (hub_rate.0.min(y[n + 1]), hub_rate.1.max(y[n + 1]));
        tip = tip.max(beam.tip(y).1.abs());
    }
    // The exchange is real: the beam vibrates and the hub rate varies with it.
    assert!(tip > 1e-3, "tip {tip}");
    assert!(hub_rate.1 - hub_rate.0 > 1e-4 * hub_rate.1, "{hub_rate:?}");
}

/// The mass matrix of the free system is symmetric positive definite, its coupling column is
/// `R0 + Gh q` with `Gh` skew (linear in `q`, and `q^T (R(q) - R0) = 0`), and the elastic block
/// equals the prescribed-rotation mass matrix.
#[test]
fn free_mass_matrix_is_spd() {
    let mut beam =
        NumericFreeBeam::new(NumericConfig::default(), FreeHub::new(1.0, |_, _| 0.0)).unwrap();
    let size = beam.size();
    let mut y = vec![0.0; size];
    for (i, v) in y.iter_mut().enumerate().take(13).skip(1) {
        *v = 0.01 * i as f64;
    }
    let mut m = DMatrix::zeros(size, size);
    beam.mass(0.0, &y, &mut m);
    assert!((&m - m.transpose()).amax() < 1e-12 * m.amax());
    assert!(m.clone().cholesky().is_some());
    let prescribed = beam.beam().mass_matrix();
    assert!((m.view((14, 14), (12, 12)) - &prescribed).amax() == 0.0);
    // The coupling row at q, 2 q and 0: R(2q) - R0 = 2 (R(q) - R0), orthogonal to q.
    let mut coupling = |scale: f64| {
        let ys: Vec<f64> = y.iter().map(|v| scale * v).collect();
        let mut m = DMatrix::zeros(size, size);
        beam.mass(0.0, &ys, &mut m);
        m.view((13, 14), (1, 12)).transpose()
    };
    let (r0, r1, r2) = (coupling(0.0), coupling(1.0), coupling(2.0));
    let q = nalgebra::DVector::from_column_slice(&y[1..13]);
    let (d1, d2) = (&r1 - &r0, &r2 - &r0);
    assert!(d1.amax() > 1e-3 * r0.amax(), "{d1}");
    assert!((&d2 - &d1 * 2.0).amax() <= 1e-13 * r0.amax(), "{d1} {d2}");
    assert!(
        q.dot(&d1).abs() <= 1e-13 * q.norm() * r0.norm(),
        "{}",
        q.dot(&d1)
    );
}

/// Inverse dynamics round trip: the torque the prescribed spin-up needs, computed from the
/// prescribed run's states and fed open-loop (linearly interpolated between samples 0.01 s
/// apart) to the free hub, reproduces theta(t) and the tip history. The interpolation error of
/// the torque, O(dt^2), and the tolerance bound the mismatch.
#[test]
fn inverse_dynamics_round_trip() {
    let law = spin_up(6.0, 15.0);
    let t_end = 8.0;
    let config = NumericConfig::default();
    let mut prescribed = NumericBeam::new(config.clone()).unwrap();
    let dt = 0.01;
    let run = prescribed
        .simulator()
        .solver(Method::Radau5)
        .rtol(1e-8)
        .atol(1e-11)
        .output_step(dt)
        .run(0.0..=t_end)
        .unwrap();
    let inverse = NumericFreeBeam::new(config.clone(), FreeHub::new(2.0, |_, _| 0.0)).unwrap();
    let n = 12;
    let torque: Vec<f64> = run
        .times()
        .iter()
        .zip(run.states())
        .map(|(&t, y)| inverse.torque_for(law.at(t), &y[..n], &y[n..]).unwrap())
        .collect();
    let samples = Arc::new((run.times().to_vec(), torque));
    let s = samples.clone();
    let hub = FreeHub::new(2.0, move |t, _| {
        let (ts, tau) = (&s.0, &s.1);
        let k = ((t / dt).floor() as usize).min(ts.len() - 2);
        let w = (t - ts[k]) / (ts[k + 1] - ts[k]);
        tau[k] * (1.0 - w) + tau[k + 1] * w
    });
    let mut free = NumericFreeBeam::new(config, hub).unwrap();
    let free_run = free
        .simulator()
        .solver(Method::Radau5)
        .rtol(1e-8)
        .atol(1e-11)
        .output_step(dt)
        .run(0.0..=t_end)
        .unwrap();
    let peak = run.tip().peak_uy().0;
    assert!(peak > 0.05);
    for (k, (y, yf)) in run.states().iter().zip(free_run.states()).enumerate() {
        let t = run.times()[k];
        let theta = law.at(t).theta;
        assert!(
            (yf[0] - theta).abs() < 1e-4 * theta.max(1.0),
            "theta at {t}: {} vs {theta}",
            yf[0]
        );
        let (uy, uyf) = (y[n - 2], yf[1 + n - 2]);
        assert!((uy - uyf).abs() < 1e-3 * peak, "tip at {t}: {uyf} vs {uy}");
    }
}

/// The rotation law of the configuration plays no part in a free beam, so one that is not
/// valid (a spin-up over no time) is not an error: it was refused with `ts` "must be finite
/// and positive", a field the free hub never reads.
#[test]
fn a_free_beam_ignores_the_configurations_rotation_law() {
    let config = NumericConfig {
        rotation: spin_up(6.0, 0.0),
        ..NumericConfig::default()
    };
    assert!(NumericBeam::new(config.clone()).is_err());
    let beam = NumericFreeBeam::new(config, FreeHub::new(1.0, |_, _| 0.0)).unwrap();
    assert_eq!(beam.beam().assembly().rotation().at(1.0).omega, 0.0);
}
