//! The stiff problems of the Test Set for IVP Solvers (Bari) at their final times against the
//! RADAU5 reference solutions, with finite-difference Jacobians as MATLAB's default.
//!
//! Accuracy at rtol = 1e-6 (atol per `test_set_atol`), significant correct digits (scd, the
//! minimum over components) as measured by `cargo run --release --example stiff_test_set`:
//!
//! | | ROBER | HIRES | VDPOL | OREGO |
//! |---|---|---|---|---|
//! | ndf | 5.54 | 6.49 | 4.96 | 4.29 |
//! | bdf | 6.58 | 6.00 | 4.87 | 4.25 |
//! | trapezoidal | 5.74 | 5.30 | 5.60 | 4.17 |
//! | trbdf2 | 5.58 | 4.83 | 5.12 | 4.29 |
//! | radau5 | 7.68 | 6.41 | 6.72 | 5.99 |
//!
//! The second-order methods control their local error per step; with the tolerances of MATLAB's
//! ode23t/ode23tb (`proportional_tolerance: false`) their global error grows like `rtol^(2/3)`
//! and is some 30 to 600 times rtol at 1e-6 (TR-BDF2: 4.58 / 3.73 / 4.08 / 3.21 digits). By default they
//! control it to `10^1.5 rtol^1.5` below rtol 1e-3, and the digits follow `-log10 rtol`.

use beam_runtime::solvers::test_problems::{stiff_test_set, test_set_atol};
use beam_runtime::{integrate, Method, Options};

fn scd_table(method: Method, rtol: f64) -> Vec<(&'static str, f64, usize)> {
    scd_table_with(method, rtol, true)
}

fn scd_table_with(
    method: Method,
    rtol: f64,
    proportional_tolerance: bool,
) -> Vec<(&'static str, f64, usize)> {
    stiff_test_set(false)
        .into_iter()
        .map(|(mut sys, r)| {
            let o = Options {
                rtol,
                atol: test_set_atol(r.name, rtol),
                max_steps: 100_000,
                proportional_tolerance,
                ..Default::default()
            };
            let sol = integrate(method, &mut &mut *sys, r.t0, r.tf, &r.y0, &o)
                .unwrap_or_else(|e| panic!("{} {method}: {e}", r.name));
            (r.name, r.scd(sol.y.last().unwrap()), sol.stats.steps)
        })
        .collect()
}

fn check(method: Method, rtol: f64, min_scd: f64) {
    for (name, scd, steps) in scd_table(method, rtol) {
        assert!(
            scd >= min_scd,
            "{name} {method} rtol {rtol:e}: {scd:.2} significant digits ({steps} steps), want {min_scd}"
        );
    }
}

#[test]
fn ndf_four_digits_at_rtol_1e_6() {
    check(Method::Ndf, 1e-6, 4.0);
}

#[test]
fn bdf_four_digits_at_rtol_1e_6() {
    check(Method::Bdf, 1e-6, 4.0);
}

#[test]
fn radau5_five_digits_at_rtol_1e_6() {
    check(Method::Radau5, 1e-6, 5.0);
}

#[test]
fn trbdf2_four_digits_at_rtol_1e_6() {
    check(Method::TrBdf2, 1e-6, 4.0);
}

#[test]
fn trapezoidal_four_digits_at_rtol_1e_6() {
    check(Method::Trapezoidal, 1e-6, 4.0);
}

/// Four and a half digits at rtol 1e-6 on ROBER, HIRES and VDPOL for the NDF, the BDF, TR-BDF2
/// and Radau IIA (lowest measured: TR-BDF2 on HIRES, 4.83), and on OREGO for Radau IIA (5.99).
/// On OREGO the others give 4.0 to 5.0 (NDF 4.29, BDF 4.25, TR-BDF2 4.29; the trapezoidal
/// rule 4.17), whatever TR-BDF2's error estimate (see the `trbdf2` module), and
/// `ndf_four_digits_at_rtol_1e_6` and its siblings hold them to four digits: their error at
/// `tf` is a shift in time of the oscillation, which the digit measure amplifies
/// (`orego_error_is_a_phase_shift`), and NDF's and BDF's digits there move by up to nine
/// tenths of a digit with the fifteenth digit of rtol (`orego_digits_scatter_with_rounding`).
#[test]
fn four_and_a_half_digits_at_rtol_1e_6() {
    for method in [Method::Ndf, Method::Bdf, Method::TrBdf2, Method::Radau5] {
        for (name, scd, steps) in scd_table(method, 1e-6) {
            if name == "orego" && method != Method::Radau5 {
                continue;
            }
            assert!(
                scd >= 4.5,
                "{name} {method}: {scd:.2} significant digits ({steps} steps)"
            );
        }
    }
}

/// OREGO's error at `tf = 360` for NDF, BDF and TR-BDF2 at rtol 1e-6 is one shift in time of
/// the solution: the time shift that explains each component's error, `(y_i - y_ref,i) /
/// y_i'(tf)`, is nearly the same for the two components that move there (measured 2.8e-4 to
/// 4.5e-4 s, the two of a method 1.13 (NDF), 1.28 (BDF) and 1.14 (TR-BDF2) times apart and of
/// one sign, where an error of amplitude would give shifts unrelated in size and sign; at
/// other roundings of the run up to 1.35 apart, so checked within a factor 1.5). `y_1` sits on
/// a plateau, changing by 2e-5 of itself per second, and its relative error is 5.6e-9 to
/// 8.9e-9, below a hundredth of `y_3`'s (checked). The drift is at most 1.2e-6 of the span, of
/// the order of rtol (checked below 3e-6: the digits' scatter under rounding,
/// `orego_digits_scatter_with_rounding`, spans up to nine tenths of a digit; `cargo test -p
/// beam-runtime --test stiff_test_set orego_error_is_a_phase_shift -- --nocapture` prints the
/// figures).
/// The digit measure turns it into a relative error of `|y_3'/y_3| = 0.16 /s` times the shift
/// for the third component: at the final time the solution changes by 16 % per second, so a
/// drift of rtol over the span costs `log10(0.16 tf) = 1.76` digits. 4.5 digits would need a
/// drift below 2e-4 s, 5.5e-7 of the span, tighter than the tolerance asks; Radau IIA reaches
/// it because `RADAU5`'s tolerance transformation controls its local error well below rtol.
/// Neither error estimate is at fault (TR-BDF2's filtered and unfiltered estimates give the
/// same digits, see the `trbdf2` module); nothing is changed.
///
/// Nor is the Newton tolerance. Measured at rtol 1e-6 (digits / steps) at commit ecc73b9,
/// before steps were made the time difference they take (which, with the step bookkeeping
/// that followed, moved the first row to 4.28 / 1,561, 4.12 / 1,615 and 4.28 / 14,459, and the
/// corrected finite-difference increments to 4.29 / 1,556, 4.25 / 1,639 and 4.29 / 14,551), the
/// convergence tolerance as a fraction of rtol (`ode15s` and `ode23tb`: 0.5, a tenth of it
/// after one iteration on an old rate):
///
/// | fraction | NDF | BDF | TR-BDF2 |
/// |---|---|---|---|
/// | 0.5 | 4.32 / 1,563 | 4.31 / 1,654 | 4.29 / 14,374 |
/// | 0.1 | 4.16 / 1,471 | 4.81 / 1,415 | 4.25 / 14,512 |
/// | 0.02 | 4.38 / 1,455 | 4.33 / 1,434 | 4.21 / 14,312 |
///
/// no trend, the scatter of a chaotic digit count. The step-size safety factors do move the
/// digits (NDF/BDF's 1.2 for the current order raised to 1.5: 4.58 and 4.84 digits at 4 % more
/// steps; TR-BDF2's 0.7 lowered to 0.5: 4.59 at 41 % more steps), but only as a tighter
/// tolerance would, and not steadily: NDF with 1.5 over rtol 2e-6 to 6e-7 gives 4.41, 4.18,
/// 4.40, 4.58, 4.58, 4.74. Against a Radau IIA run at rtol 1e-12 (at output times, through the
/// interpolants), TR-BDF2's time shift grows with the same sign over the whole span (1.7e-5 s
/// at t = 30, 1.5e-4 at 210, 3.2e-4 at 360): the lag of the formula on the oscillation,
/// accumulated; NDF's and BDF's grow in jumps of either sign.
#[test]
fn orego_error_is_a_phase_shift() {
    use beam_runtime::solvers::test_problems::Orego;
    use beam_runtime::OdeSystem;
    let r = Orego::reference();
    let mut f = vec![0.0; 3];
    let mut sys = Orego {
        analytic_jacobian: false,
    };
    sys.rhs(r.tf, &r.y_ref, &mut f);
    assert!((f[2] / r.y_ref[2]).abs() > 0.15);
    for method in [Method::Ndf, Method::Bdf, Method::TrBdf2] {
        let o = Options {
            rtol: 1e-6,
            atol: test_set_atol(r.name, 1e-6),
            max_steps: 100_000,
            ..Default::default()
        };
        let sol = integrate(method, &mut sys, r.t0, r.tf, &r.y0, &o).unwrap();
        let y = sol.y.last().unwrap();
        let relative = |i: usize| ((y[i] - r.y_ref[i]) / r.y_ref[i]).abs();
        assert!(
            relative(0) < 1e-2 * relative(2),
            "{method}: y_1 {} (relative error {:.1e}, y_3's {:.1e})",
            y[0],
            relative(0),
            relative(2)
        );
        let shift: Vec<f64> = (1..3).map(|i| (y[i] - r.y_ref[i]) / f[i]).collect();
        println!(
            "{method}: time shifts {:.2e} s and {:.2e} s, relative errors of y_1 {:.1e} and y_3 \
             {:.1e}",
            shift[0],
            shift[1],
            relative(0),
            relative(2)
        );
        let (lo, hi) = shift.iter().fold((f64::INFINITY, 0.0_f64), |(lo, hi), s| {
            (lo.min(s.abs()), hi.max(s.abs()))
        });
        assert!(
            shift.iter().all(|s| s.signum() == shift[0].signum()) && hi < 1.5 * lo,
            "{method}: time shifts {shift:?}"
        );
        assert!(hi < 3e-6 * (r.tf - r.t0), "{method}: time shifts {shift:?}");
    }
}

/// Over two decades of rtol (1e-4 to 1e-6) TR-BDF2 gains about 2 digits with proportional
/// tolerances (measured 1.97-2.13) and about 4/3 with MATLAB's per-step control (1.34-1.39),
/// as `h ~ tol^(1/3)` and a global error `~ h^2` predict.
#[test]
fn trbdf2_digits_follow_the_tolerance() {
    for proportional in [true, false] {
        let loose = scd_table_with(Method::TrBdf2, 1e-4, proportional);
        let tight = scd_table_with(Method::TrBdf2, 1e-6, proportional);
        for ((name, a, _), (_, b, _)) in loose.iter().zip(&tight) {
            let gain = b - a;
            if proportional {
                assert!(gain >= 1.7, "{name}: {gain:.2} digits over two decades");
            } else {
                assert!(
                    (1.0..1.6).contains(&gain),
                    "{name}, MATLAB control: {gain:.2} digits over two decades"
                );
            }
        }
    }
}

#[test]
fn radau5_reference_quality_at_tight_tolerance() {
    // Radau5 is the reference integrator of the crate: at rtol 1e-10 it gives 8+ digits.
    check(Method::Radau5, 1e-10, 8.0);
}

/// The largest error of one accepted step of `method` at rtol 1e-6, as a multiple of the
/// tolerance: the state each step reached against the flow of the problem over that step from
/// the state it started at (Radau IIA at rtol 1e-12), weighted as `ode15s` weights its error
/// test (`max(|y_n|, |y_n+1|, atol / rtol)`, maximum over components).
fn largest_step_error(method: Method, name: &str) -> f64 {
    use beam_runtime::Stepper;
    let (mut sys, r) = stiff_test_set(false)
        .into_iter()
        .find(|(_, r)| r.name == name)
        .unwrap();
    let rtol = 1e-6;
    let atol = test_set_atol(r.name, rtol);
    let o = Options {
        rtol,
        atol: atol.clone(),
        ..Default::default()
    };
    let mut points = vec![(r.t0, r.y0.clone())];
    let mut system = &mut *sys;
    let mut stepper = Stepper::new(method, &mut system, r.t0, r.tf, &r.y0, &o).unwrap();
    while !stepper.finished() {
        let t = stepper.step().unwrap();
        points.push((t, stepper.y().to_vec()));
    }
    drop(stepper);
    let exact = Options {
        rtol: 1e-12,
        atol: test_set_atol(r.name, 1e-12),
        max_steps: 1_000_000,
        ..Default::default()
    };
    let mut largest = 0.0_f64;
    for pair in points.windows(2) {
        let ((t0, y0), (t1, y1)) = (&pair[0], &pair[1]);
        let flow = integrate(Method::Radau5, &mut &mut *sys, *t0, *t1, y0, &exact).unwrap();
        let ye = flow.y.last().unwrap();
        for i in 0..y0.len() {
            let wt = y0[i].abs().max(y1[i].abs()).max(atol.get(i) / rtol);
            largest = largest.max((y1[i] - ye[i]).abs() / wt / rtol);
        }
    }
    largest
}

/// The error estimates of NDF and BDF are honest: no accepted step's actual error exceeds
/// three times the tolerance its estimate was held to (the estimate is the leading term of that
/// error; the rest are higher-order terms, the inherited errors of the back values and the
/// Newton iteration's remainder). Measured at rtol 1e-6, largest over the steps (printed by
/// `cargo test -p beam-runtime --test stiff_test_set ndf_and_bdf_steps -- --nocapture`): ROBER
/// 1.32 / 1.59, HIRES 0.95 / 0.93, VDPOL 1.44 / 1.39 (NDF / BDF); with the error constants
/// scaled by 0.2, an estimate five times too small, ROBER's NDF shows 6.17. OREGO is printed,
/// not checked (NDF 1.60, BDF 1.24): there a single Newton iteration accepted on a convergence
/// rate measured some steps before can leave the stiff component `y_1` unconverged for a few
/// steps, and which method, and on how many steps, moves with rounding (at commit de153a8 BDF
/// had 2 steps above 4, up to 4.83, at ecc73b9 NDF 3 steps up to 9.49). Forcing a fresh rate
/// measurement on every step (at ecc73b9, the acceptance after one iteration disabled) removed
/// those steps there (largest 1.85) but gave NDF four steps above 4 at rtol 1e-4 and moved
/// OREGO's digits only within their scatter (`orego_digits_scatter_with_rounding`), so the
/// `ode15s` iteration is kept.
#[test]
fn ndf_and_bdf_steps_keep_to_the_tolerance() {
    for method in [Method::Ndf, Method::Bdf] {
        for name in ["rober", "hires", "vdpol", "orego"] {
            let largest = largest_step_error(method, name);
            println!("{name} {method}: largest step error {largest:.2} times the tolerance");
            assert!(
                name == "orego" || largest <= 3.0,
                "{name} {method}: a step's error is {largest:.2} times the tolerance"
            );
        }
    }
}

/// OREGO's digits at rtol 1e-6 under changes of rtol at rounding level, `rtol (1 + d)` for
/// `d` = 0, -1e-15, 1e-15, 3e-15, 1e-14 (significant digits / steps). Measured:
///
/// | | 0 | -1e-15 | 1e-15 | 3e-15 | 1e-14 |
/// |---|---|---|---|---|---|
/// | ndf | 4.29 / 1,556 | 4.32 / 1,552 | 4.14 / 1,560 | 4.54 / 1,570 | 4.51 / 1,569 |
/// | bdf | 4.25 / 1,639 | 4.27 / 1,736 | 4.94 / 1,602 | 4.02 / 1,636 | 4.43 / 1,620 |
/// | trbdf2 | 4.29 / 14,551 | 4.29 / 14,488 | 4.29 / 14,377 | 4.29 / 14,486 | 4.29 / 14,486 |
///
/// A change of the fifteenth digit of rtol moves NDF's and BDF's digits by up to nine tenths
/// of a digit and their steps by up to 6 %: the order and step-size decisions along OREGO's
/// relaxation spikes are near their thresholds, so the digit count at rtol 1e-6 is a draw from
/// about 4.0 to 5.0 for the multistep methods, and TR-BDF2's 4.3 is its phase lag
/// (`orego_error_is_a_phase_shift`). Run with
/// `cargo test --release -p beam-runtime --test stiff_test_set -- --ignored --nocapture`.
#[test]
#[ignore = "the measurements of the table; run on demand"]
fn orego_digits_scatter_with_rounding() {
    let (mut sys, r) = stiff_test_set(false)
        .into_iter()
        .find(|(_, r)| r.name == "orego")
        .unwrap();
    for method in [Method::Ndf, Method::Bdf, Method::TrBdf2] {
        let mut row = format!("| {method} |");
        for d in [0.0, -1e-15, 1e-15, 3e-15, 1e-14] {
            let o = Options {
                rtol: 1e-6 * (1.0 + d),
                atol: test_set_atol(r.name, 1e-6),
                max_steps: 100_000,
                ..Default::default()
            };
            let sol = integrate(method, &mut &mut *sys, r.t0, r.tf, &r.y0, &o).unwrap();
            let scd = r.scd(sol.y.last().unwrap());
            row += &format!(" {scd:.2} / {} |", sol.stats.steps);
        }
        println!("{row}");
    }
}
