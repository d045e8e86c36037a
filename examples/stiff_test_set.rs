//! The stiff problems of the Test Set for IVP Solvers (ROBER, HIRES, VDPOL, OREGO) with every
//! integrator at rtol 1e-4, 1e-6 and 1e-8, as CSV on standard output:
//!
//! `problem,solver,rtol,scd,steps,failed,fevals,jacobians,lus,solves,seconds`
//!
//! `scd` is the number of significant correct digits at the final time (minimum over components
//! of `-log10` of the relative error against the test set's reference solution). Jacobians are
//! finite differences, as MATLAB's default; pass `--analytic` to use the problems' own.
//! A run is listed only where it finishes within 200,000 steps (Dormand-Prince, explicit, on
//! HIRES alone; the trapezoidal rule, not L-stable, not on ROBER at rtol 1e-4 and 1e-8; in the
//! sweep the second-order one-step methods not everywhere below rtol 1e-8); any other failure,
//! a step cap elsewhere included, is printed and makes the exit status 1.
//!
//! `--sweep` shows how much one figure of `scd` means: for each of the three tolerances it runs
//! the 21 tolerances `rtol 10^(j/100)`, `j = -10..=10` (a tenth of a decade either side), and
//! prints `problem,solver,rtol,scd_mean,scd_min,scd_max,runs` (`runs`: how many of the 21
//! finished within the step cap). A variable-order code's digits at one tolerance move by
//! several tenths under such changes (its order and step sequence change): on OREGO at rtol
//! 1e-6, NDF ranges over 3.93-4.54 and BDF over 4.15-5.70, against 4.13-4.37 for TR-BDF2. A
//! figure at one tolerance is read against that spread.
//!
//! The same table beside diffsol's NDF (`bdf`) and TR-BDF2 (`tr_bdf2`), with analytic
//! Jacobians: `cargo run --release -p bench-peer -- --test-set`. There, on OREGO at rtol 1e-6,
//! diffsol's `bdf` reaches 4.64 digits in 1401 steps (4.85 on average over the sweep) and
//! flexbeam's NDF 4.18 in 1518 (4.23): diffsol lets a step grow only twofold and only where
//! the error estimate allows at least twice the step (CVODE's rule), so it runs below the
//! error the tolerance allows, where NDF follows `ode15s` and takes the step its estimate
//! allows after `k + 2` steps at one size.
//!
//! Run with `cargo run --release --example stiff_test_set [-- --analytic] [-- --sweep]`.

use std::time::Instant;

use beam_runtime::solvers::test_problems::{nearby_tolerances, stiff_test_set, Reference};
use beam_runtime::{Error, Method, OdeSystem, Stats};

/// One run: the digits at the final time, the statistics and the wall-clock seconds.
fn run(
    method: Method,
    system: &mut dyn OdeSystem,
    reference: &Reference,
    rtol: f64,
) -> Result<(f64, Stats, f64), Error> {
    let start = Instant::now();
    let solution = reference.solve(method, system, rtol, 200_000)?;
    let seconds = start.elapsed().as_secs_f64();
    let scd = reference.scd(solution.y.last().expect("final state"));
    Ok((scd, solution.stats, seconds))
}

fn main() {
    let analytic = std::env::args().any(|a| a == "--analytic");
    let sweep = std::env::args().any(|a| a == "--sweep");
    if sweep {
        println!("problem,solver,rtol,scd_mean,scd_min,scd_max,runs");
    } else {
        println!("problem,solver,rtol,scd,steps,failed,fevals,jacobians,lus,solves,seconds");
    }
    // Failures other than the step cap where it is expected: Dormand-Prince (explicit), the
    // trapezoidal rule (not L-stable) on ROBER, and the second-order one-step methods below
    // rtol 1e-8 in the sweep (on OREGO they take 158,000 and 183,000 steps at 1e-8).
    let mut unexpected = Vec::new();
    let mut fail = |problem: &str, method: Method, rtol: f64, e: &Error| {
        let capped = matches!(e.cause(), Error::MaxSteps { .. });
        let expected = method == Method::Dopri5
            || (method == Method::Trapezoidal && problem == "rober")
            || (matches!(method, Method::Trapezoidal | Method::TrBdf2) && rtol < 1e-8);
        if !(capped && expected) {
            unexpected.push(format!("{problem} {method} {rtol:e}: {e}"));
        }
    };
    for (mut system, reference) in stiff_test_set(analytic) {
        for method in Method::ALL {
            for rtol in [1e-4, 1e-6, 1e-8] {
                if sweep {
                    let mut digits = Vec::new();
                    for r in nearby_tolerances(rtol) {
                        match run(method, &mut *system, &reference, r) {
                            Ok(d) => digits.push(d.0),
                            Err(e) => fail(reference.name, method, r, &e),
                        }
                    }
                    if digits.is_empty() {
                        continue;
                    }
                    let mean = digits.iter().sum::<f64>() / digits.len() as f64;
                    let min = digits.iter().copied().fold(f64::INFINITY, f64::min);
                    let max = digits.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                    println!(
                        "{},{},{:e},{:.2},{:.2},{:.2},{}",
                        reference.name,
                        method,
                        rtol,
                        mean,
                        min,
                        max,
                        digits.len()
                    );
                    continue;
                }
                match run(method, &mut *system, &reference, rtol) {
                    Ok((scd, s, seconds)) => println!(
                        "{},{},{:e},{:.2},{},{},{},{},{},{},{:.4}",
                        reference.name,
                        method,
                        rtol,
                        scd,
                        s.steps,
                        s.failed,
                        s.fevals,
                        s.jacobians,
                        s.lus,
                        s.solves,
                        seconds
                    ),
                    Err(e) => {
                        eprintln!("{},{},{:e}: {}", reference.name, method, rtol, e);
                        fail(reference.name, method, rtol, &e);
                    }
                }
            }
        }
    }
    if !unexpected.is_empty() {
        eprintln!("unexpected failures: {unexpected:#?}");
        std::process::exit(1);
    }
}
