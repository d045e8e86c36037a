//! A long soak: the paper's beam (model 3, Timoshenko, 4 elements, generated system) spinning at
//! a constant 6 rad/s for 10,000 s, rtol 1e-6, atol 1e-9, output every 10 s. The beam starts at
//! its centrifugal equilibrium displaced along its first bending mode (tip 1e-4 m) and at rest in
//! the rotating frame, so it swings in that mode for the whole span. Larger or rougher starts
//! excite the axial and shear modes (800 to 1e5 rad/s) above the absolute tolerance, which then
//! must be resolved: from the undeformed state, or with a 1e-3 m tip, steps fall to 1e-5 s and
//! the span would take about 1e9 steps. It reports the
//! drift of the Jacobi integral (conserved by the undamped beam at constant rate; evaluated by
//! `NumericBeam::jacobi_integral`, whose state layout is the generated system's) and the
//! process's memory (VmRSS and VmHWM from /proc/self/status) after each segment, to show that
//! neither grows.
//!
//! The span is cut into segments, each a run continuing from the last state, so that memory can
//! be read while the simulation goes on.
//!
//! ```text
//! cargo run --release --example soak [-- SPAN_SECONDS [SEGMENTS [TIP_METRES]]]
//! # defaults: 10000 s, 20 segments, 1e-4 m
//! ```
//!
//! The drift is reported relative to the vibration's own energy, `J(0) - J_eq` with `J_eq` the
//! Jacobi integral at rest at the equilibrium (the total, dominated by the centrifugal term, is
//! printed too). The defaults print (release build; rows between 1000 s and 9500 s left out,
//! wall-clock times vary):
//!
//! ```text
//! first bending mode 4.5527 rad/s; axial tip stretch at equilibrium 5.143e-4 m
//! soak: 10000 s at 6 rad/s, 20 segments, rtol 1e-6, atol 1e-9
//! Jacobi integral at t = 0: -7.200546656177e3 J, of which vibration 3.346640e-7 J
//!     t (s)     steps     tip uy    drift/vib   VmRSS kB   VmHWM kB    wall s
//!     500.0      6629   6.829e-7    -3.881e-3       3448       3448       0.0
//!    1000.0     13150  -9.960e-5    -7.756e-3       3452       3452       0.1
//!    ...
//!    9500.0    124030  -1.247e-5    -7.214e-2       3460       3460       0.7
//!   10000.0    130490   9.524e-5    -7.584e-2       3460       3460       0.8
//! done: 0.8 s wall, 130490 steps, 33 failed, 784006 f-evals, 72570 LUs
//! Jacobi integral: worst drift 7.584e-2 of the vibration energy over the output times (-3.525e-12 of the total at the end)
//! memory: VmRSS 2916 kB at start, 3460 kB at end, peak 3460 kB
//! ```
//!
//! The drift of the Jacobi integral grows linearly, to 7.6 % of the vibration's energy (3.5e-12
//! of the total) over about 7,200 periods of the first mode: the integrator's slow numerical
//! damping of that mode at this tolerance, not an instability. Memory settles after the first
//! segments.

use std::time::Instant;

use flexbeam::numeric::modal::{centrifugal_equilibrium, modes};
use flexbeam::numeric::{NumericBeam, NumericConfig};
use flexbeam::prelude::*;

const OMEGA: f64 = 6.0;

beam_system! {
    /// The paper's model 3 at a constant rate.
    struct Spinning {
        elements: 4,
        shear: true,
        geometric_order: 2,
        rotation: constant(6.0),
    }
}

/// `VmRSS` and `VmHWM` in kB (0 where /proc is unavailable).
fn memory_kb() -> (u64, u64) {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let field = |name: &str| {
        status
            .lines()
            .find(|l| l.starts_with(name))
            .and_then(|l| l.split_whitespace().nth(1))
            .and_then(|v| v.parse().ok())
            .unwrap_or(0)
    };
    (field("VmRSS:"), field("VmHWM:"))
}

fn main() -> Result<(), Error> {
    let mut args = std::env::args().skip(1);
    let span: f64 = args
        .next()
        .map_or(10_000.0, |a| a.parse().expect("SPAN_SECONDS"));
    let segments: usize = args.next().map_or(20, |a| a.parse().expect("SEGMENTS"));
    let tip: f64 = args.next().map_or(1e-4, |a| a.parse().expect("TIP_METRES"));

    let mut sys = Spinning::default();
    let reference = NumericBeam::new(NumericConfig {
        elements: Spinning::ELEMENTS,
        shear: true,
        geometric_order: 2,
        rotation: constant(OMEGA),
        ..NumericConfig::default()
    })?;

    // Equilibrium plus the first bending mode, scaled to the tip deflection `tip`.
    let n = Spinning::DOF;
    let q_eq = centrifugal_equilibrium(&reference, OMEGA)?;
    let all = modes(&reference, OMEGA)?;
    let first = all
        .iter()
        .find(|m| m.axial_fraction < 0.5)
        .expect("a bending mode");
    let scale = tip / first.shape[n - 2];
    let mut y = sys.initial_state();
    for i in 0..n {
        y[i] = q_eq[i] + scale * first.shape[i];
    }
    println!(
        "first bending mode {:.4} rad/s; axial tip stretch at equilibrium {:.3e} m",
        first.frequency,
        q_eq[n - 3]
    );
    let j0 = reference.jacobi_integral(&y, OMEGA);
    let mut rest = vec![0.0; 2 * n];
    rest[..n].copy_from_slice(q_eq.as_slice());
    let vibration = j0 - reference.jacobi_integral(&rest, OMEGA);
    let (mut steps, mut failed, mut fevals, mut lus) = (0, 0, 0, 0);
    let mut worst_drift = 0.0f64;
    let mut total_drift = 0.0f64;
    let (rss0, _) = memory_kb();
    let start = Instant::now();
    println!("soak: {span} s at {OMEGA} rad/s, {segments} segments, rtol 1e-6, atol 1e-9");
    println!("Jacobi integral at t = 0: {j0:.12e} J, of which vibration {vibration:.6e} J");
    println!(
        "{:>9} {:>9} {:>10} {:>12} {:>10} {:>10} {:>9}",
        "t (s)", "steps", "tip uy", "drift/vib", "VmRSS kB", "VmHWM kB", "wall s"
    );
    let dt = span / segments as f64;
    for k in 0..segments {
        let (t0, t1) = (k as f64 * dt, (k + 1) as f64 * dt);
        let run = sys
            .simulator()
            .rtol(1e-6)
            .atol(1e-9)
            .output_step(10.0)
            .initial_state(y.clone())
            .run(t0..=t1)?;
        let s = run.stats();
        steps += s.steps;
        failed += s.failed;
        fevals += s.fevals;
        lus += s.lus;
        for state in run.states() {
            let drift = (reference.jacobi_integral(state, OMEGA) - j0) / vibration.abs();
            worst_drift = worst_drift.max(drift.abs());
        }
        y = run.states().last().expect("a run has output").clone();
        let jt = reference.jacobi_integral(&y, OMEGA);
        let drift = (jt - j0) / vibration.abs();
        total_drift = (jt - j0) / j0.abs();
        let (rss, hwm) = memory_kb();
        let uy = run.tip().uy().last().unwrap_or(0.0);
        println!(
            "{t1:>9.1} {steps:>9} {uy:>10.3e} {drift:>12.3e} {rss:>10} {hwm:>10} {:>9.1}",
            start.elapsed().as_secs_f64()
        );
    }
    let (rss, hwm) = memory_kb();
    println!(
        "done: {:.1} s wall, {steps} steps, {failed} failed, {fevals} f-evals, {lus} LUs",
        start.elapsed().as_secs_f64()
    );
    println!(
        "Jacobi integral: worst drift {worst_drift:.3e} of the vibration energy over the output \
         times ({total_drift:.3e} of the total at the end)"
    );
    println!("memory: VmRSS {rss0} kB at start, {rss} kB at end, peak {hwm} kB");
    Ok(())
}
