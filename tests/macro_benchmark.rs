//! The paper's benchmark scene (FORMULATION.md §5, Table III: 4 elements, model 3, spin-up to
//! 6 rad/s in 15 s, t in [0, 15.2], NDF capped at order 2, rtol 1e-3, atol 1e-6) run with the
//! generated system (symb2, analytic Jacobian) and with the numeric formalism: the same steps,
//! and tip histories that agree to the forces' rounding carried through the run; likewise with the averaged membrane strain
//! (`membrane: averaged` against `Membrane::Averaged`).

use flexbeam::numeric::{Membrane, NumericBeam, NumericConfig};
use flexbeam::prelude::*;
use flexbeam_testkit::scene;

beam_system! {
    /// Model 3 of the paper on the benchmark scene.
    struct Blade {
        elements: 4,
        shear: true,
        geometric_order: 2,
        rotation: spin_up(6.0, 15.0),
        jacobian: analytic,
    }
}

/// The largest difference of the tip displacement `(u_x, u_y)` between two runs on one grid.
fn largest_tip_difference(a: &Run, b: &Run) -> f64 {
    a.tip()
        .iter()
        .zip(b.tip().iter())
        .map(|((_, ux, uy), (_, uxn, uyn))| (uy - uyn).abs().max((ux - uxn).abs()))
        .fold(0.0, f64::max)
}

/// The two formalisms' forces agree to rounding, so NDF takes the same steps on both (509 on
/// the paper's membrane, 379 on the averaged one) and the tip histories differ only by that
/// rounding carried through the Newton iterations: measured 1.7e-7 and 1.8e-8 of the peak
/// (the bound, 1e-5, is a hundredth of the tolerance, which two runs on differing steps could
/// differ by).
fn assert_same_steps(run: &Run, reference: &Run) {
    let (a, b) = (run.stats(), reference.stats());
    assert_eq!((a.steps, a.failed), (b.steps, b.failed), "{a:?} {b:?}");
}

#[test]
fn benchmark_tip_history_matches_numeric_formalism() {
    let run = scene::simulator(&mut Blade::default())
        .solver(Method::Ndf)
        .run(scene::span())
        .unwrap();
    let mut num = NumericBeam::new(NumericConfig::default()).unwrap();
    let reference = scene::simulator(&mut num)
        .solver(Method::Ndf)
        .run(scene::span())
        .unwrap();
    assert_eq!(run.times(), reference.times());
    let (peak, t_peak) = run.tip().peak_uy();
    let (peak_n, _) = reference.tip().peak_uy();
    let worst = largest_tip_difference(&run, &reference);
    println!(
        "symb2: peak |u_y| = {peak:.5} m at t = {t_peak:.2} s; {}",
        run.stats()
    );
    println!("num:   peak |u_y| = {peak_n:.5} m; {}", reference.stats());
    println!(
        "largest tip difference {worst:.2e} m ({:.2e} of the peak)",
        worst / peak
    );
    assert_same_steps(&run, &reference);
    assert!(worst <= 1e-5 * peak, "tip histories differ by {worst:e} m");
    assert!(peak > 0.05 && peak < 2.0, "implausible peak {peak}");
    // The analytic Jacobian spares the finite-difference RHS evaluations: NDF evaluates F once
    // per Newton iteration and twice to start (the initial slope and the initial step's
    // estimate), none for its Jacobians.
    let s = run.stats();
    assert!(s.jacobians > 0);
    assert_eq!(s.fevals, s.newton_iters + 2, "{s:?}");
}

beam_system! {
    /// Model 3 with the element-averaged membrane strain, on the benchmark scene.
    struct AveragedBlade {
        elements: 4,
        shear: true,
        geometric_order: 2,
        membrane: averaged,
        rotation: spin_up(6.0, 15.0),
    }
}

/// The averaged membrane strain removes most of model 3's locking: the peak tip deflection of the
/// 4-element benchmark is about 0.568 m (the paper's form gives about 0.331 m), and the generated
/// system reproduces NumericBeam's averaged tip history (see `assert_same_steps`).
#[test]
fn averaged_membrane_benchmark_matches_numeric_formalism() {
    let run = scene::simulator(&mut AveragedBlade::default())
        .solver(Method::Ndf)
        .run(scene::span())
        .unwrap();
    let mut num = NumericBeam::new(NumericConfig {
        membrane: Membrane::Averaged,
        ..NumericConfig::default()
    })
    .unwrap();
    let reference = scene::simulator(&mut num)
        .solver(Method::Ndf)
        .run(scene::span())
        .unwrap();
    assert_eq!(run.times(), reference.times());
    let (peak, t_peak) = run.tip().peak_uy();
    let (peak_n, _) = reference.tip().peak_uy();
    let worst = largest_tip_difference(&run, &reference);
    println!(
        "symb2 averaged: peak |u_y| = {peak:.5} m at t = {t_peak:.2} s; {}",
        run.stats()
    );
    println!(
        "num averaged:   peak |u_y| = {peak_n:.5} m; {}",
        reference.stats()
    );
    println!(
        "largest tip difference {worst:.2e} m ({:.2e} of the peak)",
        worst / peak
    );
    assert_same_steps(&run, &reference);
    assert!(worst <= 1e-5 * peak, "tip histories differ by {worst:e} m");
    assert!((peak - 0.568).abs() < 0.01, "peak {peak}");
}

/// Cost of one evaluation, generated against numeric (run with `--release -- --ignored
/// --nocapture`).
#[test]
#[ignore]
fn evaluation_cost() {
    use std::time::Instant;
    let mut b = Blade::default();
    let mut num = NumericBeam::new(NumericConfig::default()).unwrap();
    let m = Blade::STATE_SIZE;
    let y: Vec<f64> = (0..m).map(|i| 1e-2 * (i as f64).sin()).collect();
    let mut f = vec![0.0; m];
    let mut jac = nalgebra::DMatrix::zeros(m, m);
    let reps = 100_000;
    let time = |label: &str, run: &mut dyn FnMut()| {
        let t0 = Instant::now();
        for _ in 0..reps {
            run();
        }
        println!(
            "{label}: {:.3} us",
            t0.elapsed().as_secs_f64() * 1e6 / reps as f64
        );
    };
    time("generated rhs", &mut || b.rhs(3.0, &y, &mut f));
    time("generated jacobian", &mut || b.jacobian(3.0, &y, &mut jac));
    time("numeric rhs", &mut || num.rhs(3.0, &y, &mut f));
}
