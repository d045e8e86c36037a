//! Pins of the integrators' step statistics: every counter of [`Stats`] (steps, failed
//! attempts, function evaluations, Jacobians, LUs, solves, Newton iterations and failures,
//! order caps) of fixed runs, compared for exact equality, so that a change to the solvers that
//! should leave their decisions alone (a new storage of the Jacobian or of the Newton matrix, a
//! reorganised linear algebra) can be checked to do so.
//!
//! - The stiff test set as `beam-runtime/tests/stiff_test_set.rs` runs it (ROBER, HIRES, VDPOL,
//!   OREGO with finite-difference Jacobians, rtol 1e-6, atol per `test_set_atol`, a cap of
//!   100,000 steps, otherwise default options) for NDF, BDF, the trapezoidal rule, TR-BDF2 and
//!   Radau IIA 5; Dormand-Prince 5(4) on HIRES only (on the other three it reaches the step cap).
//! - The paper's benchmark scene (model 3, Timoshenko, `spin_up(6, 15)`, `t` in `[0, 15.2]`,
//!   rtol 1e-3, atol 1e-6, NDF/BDF order <= 2, output every 0.05 s) with 4 and 16 elements and
//!   the analytic Jacobian for every implicit method, and with 16 elements and
//!   `jacobian: finite_difference` for TR-BDF2. The reduced Newton matrices are dense at 4
//!   elements and band matrices at 16.
//! - The same beam on a free hub (`rotation: free(..)`, state-dependent mass) driven by a torque
//!   law that reads the hub angle and rate, 4 and 24 elements, `t` in `[0, 3]`, for Radau IIA 5
//!   and TR-BDF2 (the reduced Newton matrix dense at 4 elements, and at 24 a band bordered by
//!   the hub's row and column).
//!
//! Each beam case also pins the tip deflection `u_y` at the final time to a relative 1e-12, so
//! that a change of the arithmetic that happens to keep the counts shows too. At t = 15.2 the
//! benchmark's tip carries only a residual vibration (8e-6 to 4.4e-3 m; the 4-element peak is
//! about 0.33 m), so the bound is tight in absolute terms: a perturbation at rounding level
//! during the run is enough to break it.
//!
//! The pins hold in the test profile that `cargo test` builds and in a release build alike
//! (`cargo test --release --test stats_pins`). They did not: the generated code took powers of
//! the parameters with `f64::powi`, which LLVM evaluates with the host's `pow` where it knows
//! the base at compile time (after inlining a constructor), rounding otherwise than the
//! run-time product. The free hub's 24-element tips then differed by 1.3e-11 (TR-BDF2) and
//! 6.0e-10 (Radau IIA) relative between the profiles, as they did in a test build with 16
//! codegen units instead of 256. The generated code now multiplies in the run-time order,
//! whatever the optimiser knows (`ipow`).
//!
//! Updating: `cargo test --test stats_pins -- --nocapture` prints every case's measured row in
//! the format of the tables below. A failure names the case and prints the pinned and the
//! measured statistics. Update a pin only with a stated reason in the commit message.

use flexbeam::prelude::*;
use flexbeam::solvers::test_problems::{stiff_test_set, test_set_atol};
use flexbeam::{integrate, Options};

/// The counters of a [`Stats`] in the order of its fields: steps, failed, fevals, jacobians,
/// lus, solves, newton_iters, newton_failures, order_caps.
type Counts = [usize; 9];

fn stats(c: Counts) -> Stats {
    Stats {
        steps: c[0],
        failed: c[1],
        fevals: c[2],
        jacobians: c[3],
        lus: c[4],
        solves: c[5],
        newton_iters: c[6],
        newton_failures: c[7],
        order_caps: c[8],
    }
}

/// `s` as a row of [`Counts`], aligned as in the tables.
fn counts(s: &Stats) -> String {
    format!(
        "[{:5}, {:3}, {:5}, {:3}, {:4}, {:5}, {:5}, {:3}, {:3}]",
        s.steps,
        s.failed,
        s.fevals,
        s.jacobians,
        s.lus,
        s.solves,
        s.newton_iters,
        s.newton_failures,
        s.order_caps
    )
}

fn method_path(m: Method) -> &'static str {
    match m {
        Method::Ndf => "Method::Ndf,        ",
        Method::Bdf => "Method::Bdf,        ",
        Method::Trapezoidal => "Method::Trapezoidal,",
        Method::TrBdf2 => "Method::TrBdf2,     ",
        Method::Radau5 => "Method::Radau5,     ",
        Method::Dopri5 => "Method::Dopri5,     ",
    }
}

const UPDATE: &str = "update the pin only with a stated reason in the commit message";

/// Panics with every broken pin of `failures`, if any.
fn report(failures: &[String]) {
    if !failures.is_empty() {
        panic!(
            "{} stats pin(s) broken:\n\n{}\n{UPDATE}",
            failures.len(),
            failures.join("\n")
        );
    }
}

// ---------------------------------------------------------------------------------------------
// The stiff test set.

/// The stiff test set at rtol 1e-6, finite-difference Jacobians.
#[rustfmt::skip]
const STIFF: &[(&str, Method, Counts)] = &[
    // name   method                steps fail fevals  jac   lus solves newton   nf caps
    ("rober", Method::Ndf,         [  897,  17,  1758,  10,  155,  2827,  1714,   9,   0]),
    ("rober", Method::Bdf,         [ 1193,  54,  2418,   9,  240,  4014,  2378,   8,   0]),
    ("rober", Method::Trapezoidal, [32198, 580, 46983,  10, 3202, 46939, 46939,   9,   0]),
    ("rober", Method::TrBdf2,      [ 7042,   1, 17465,  12,  202, 24456, 17413,   0,   0]),
    ("rober", Method::Radau5,      [  292,   1,  2971, 272,  582,  1531,   619,   0,   0]),
    ("hires", Method::Ndf,         [  404,  24,   850,   8,   82,  1307,   776,   7,   0]),
    ("hires", Method::Bdf,         [  402,  33,   872,   8,   86,  1340,   798,   7,   0]),
    ("hires", Method::Trapezoidal, [ 4970,   5,  9493,   6,   84,  9437,  9437,   5,   0]),
    ("hires", Method::TrBdf2,      [ 3542,   4,  8538,  13,  104, 11965,  8419,   0,   0]),
    ("hires", Method::Radau5,      [  118,   9,  1738,  73,  208,   811,   345,   6,   0]),
    ("hires", Method::Dopri5,      [10596,   1, 63584,   0,    0,     0,     0,   0,   0]),
    ("vdpol", Method::Ndf,         [ 1297, 162,  3024,  16,  237,  4949,  2975,  15,   0]),
    ("vdpol", Method::Bdf,         [ 1321, 169,  3008,  13,  264,  4958,  2968,  12,   0]),
    ("vdpol", Method::Trapezoidal, [16450,  11, 27443,  12,  272, 27406, 27406,  11,   0]),
    ("vdpol", Method::TrBdf2,      [11911,   1, 26930,  31,  282, 38748, 26836,   0,   0]),
    ("vdpol", Method::Radau5,      [  487,   9,  4602, 307,  820,  2828,  1167,   2,   0]),
    ("orego", Method::Ndf,         [ 1556, 194,  3676,  44,  333,  5781,  3499,  43,   0]),
    ("orego", Method::Bdf,         [ 1639, 204,  3766,  39,  360,  5971,  3609,  38,   0]),
    ("orego", Method::Trapezoidal, [18516,  33, 32345,  30,  363, 32224, 32224,  29,   0]),
    ("orego", Method::TrBdf2,      [14551,   0, 31889,  70,  366, 46159, 31608,   0,   0]),
    ("orego", Method::Radau5,      [  525,  34,  6063, 428,  966,  3368,  1418,  27,   0]),
];

#[test]
fn stiff_test_set_statistics() {
    let rtol = 1e-6;
    let mut failures = Vec::new();
    let mut problems = Vec::new();
    for (mut sys, r) in stiff_test_set(false) {
        problems.push(r.name);
        let pinned = |m: Method| STIFF.iter().find(|(p, pm, _)| *p == r.name && *pm == m);
        let mut methods: Vec<Method> = STIFF
            .iter()
            .filter(|(p, _, _)| *p == r.name)
            .map(|(_, m, _)| *m)
            .collect();
        // A problem or method without a pin is measured and reported as a missing row.
        methods.extend(Method::IMPLICIT.iter().filter(|&&m| pinned(m).is_none()));
        for m in methods {
            let o = Options {
                rtol,
                atol: test_set_atol(r.name, rtol),
                max_steps: 100_000,
                ..Default::default()
            };
            let case = format!("{} {m}", r.name);
            let actual = match integrate(m, &mut &mut *sys, r.t0, r.tf, &r.y0, &o) {
                Ok(sol) => sol.stats,
                Err(e) => {
                    failures.push(format!("{case}: the integration failed: {e}\n"));
                    continue;
                }
            };
            let row = format!("({:?}, {} {}),", r.name, method_path(m), counts(&actual));
            println!("{row}");
            match pinned(m) {
                None => failures.push(format!("{case}: no pin; measured\n    {row}\n")),
                Some((_, _, c)) if stats(*c) != actual => failures.push(format!(
                    "{case}:\n  expected {:?}\n  actual   {actual:?}\n  measured row\n    {row}\n",
                    stats(*c)
                )),
                Some(_) => {}
            }
        }
    }
    for (p, m, _) in STIFF {
        if !problems.contains(p) {
            failures.push(format!("{p} {m}: pinned, but not in the stiff test set\n"));
        }
    }
    report(&failures);
}

// ---------------------------------------------------------------------------------------------
// Beams.

/// A torque law with time and state dependence: a drive and a PD term on the hub angle and rate
/// (as in `tests/macro_free.rs`).
fn feedback(t: f64, y: &[f64]) -> f64 {
    let o = y.len() / 2;
    40.0 * (0.9 * t).sin() - 20.0 * y[0] - 5.0 * y[o]
}

beam_system! {
    /// The paper's benchmark scene, 4 elements.
    struct Blade4 {
        elements: 4,
        shear: true,
        geometric_order: 2,
        rotation: spin_up(6.0, 15.0),
        jacobian: analytic,
    }

    /// The benchmark scene, 16 elements.
    struct Blade16 {
        elements: 16,
        shear: true,
        geometric_order: 2,
        rotation: spin_up(6.0, 15.0),
        jacobian: analytic,
    }

    /// The benchmark scene, 16 elements, Jacobian by finite differences.
    struct Blade16Fd {
        elements: 16,
        shear: true,
        geometric_order: 2,
        rotation: spin_up(6.0, 15.0),
        jacobian: finite_difference,
    }

    /// Model 3 on a free hub, 4 elements.
    struct FreeHub4 {
        elements: 4,
        shear: true,
        geometric_order: 2,
        rotation: free(hub_inertia = 2.5, torque = feedback),
    }

    /// Model 3 on a free hub, 24 elements.
    struct FreeHub24 {
        elements: 24,
        shear: true,
        geometric_order: 2,
        rotation: free(hub_inertia = 2.5, torque = feedback),
    }
}

/// The beam scenes of the pins.
#[derive(Clone, Copy, Debug)]
enum Scene {
    /// `Blade4` on `[0, 15.2]`.
    Blade4,
    /// `Blade16` on `[0, 15.2]`.
    Blade16,
    /// `Blade16Fd` on `[0, 15.2]`.
    Blade16Fd,
    /// `FreeHub4` on `[0, 3]`.
    FreeHub4,
    /// `FreeHub24` on `[0, 3]`.
    FreeHub24,
}

/// Runs `scene` with `method` at rtol 1e-3, atol 1e-6, order <= 2, output every 0.05 s.
fn run_scene(scene: Scene, method: Method) -> Result<Run, Error> {
    fn go<B: BeamModel>(mut b: B, method: Method, tf: f64) -> Result<Run, Error> {
        b.simulator()
            .solver(method)
            .rtol(1e-3)
            .atol(1e-6)
            .max_order(2)
            .output_step(0.05)
            .run(0.0..=tf)
    }
    match scene {
        Scene::Blade4 => go(Blade4::default(), method, 15.2),
        Scene::Blade16 => go(Blade16::default(), method, 15.2),
        Scene::Blade16Fd => go(Blade16Fd::default(), method, 15.2),
        Scene::FreeHub4 => go(FreeHub4::default(), method, 3.0),
        Scene::FreeHub24 => go(FreeHub24::default(), method, 3.0),
    }
}

/// Checks every row of `table`: the statistics exactly, the final tip `u_y` to a relative 1e-12.
fn check_beams(table: &[(Scene, Method, Counts, f64)]) {
    let mut failures = Vec::new();
    for &(scene, m, c, uy) in table {
        let case = format!("{scene:?} {m}");
        let run = match run_scene(scene, m) {
            Ok(run) => run,
            Err(e) => {
                failures.push(format!("{case}: the simulation failed: {e}\n"));
                continue;
            }
        };
        let actual = *run.stats();
        let tip = run.tip().uy().last().expect("an output");
        let row = format!(
            "(Scene::{:<10} {} {}, {tip:?}),",
            format!("{scene:?},"),
            method_path(m),
            counts(&actual)
        );
        println!("{row}");
        let expected = stats(c);
        let tip_ok = (tip - uy).abs() <= 1e-12 * uy.abs();
        if expected != actual || !tip_ok {
            failures.push(format!(
                "{case}:\n  expected {expected:?}, tip u_y {uy:?}\n  actual   {actual:?}, \
                 tip u_y {tip:?} (relative difference {:.1e})\n  measured row\n    {row}\n",
                (tip - uy).abs() / uy.abs()
            ));
        }
    }
    report(&failures);
}

/// The benchmark scene, rtol 1e-3, atol 1e-6, NDF/BDF order <= 2: statistics and the tip u_y
/// at t = 15.2.
#[rustfmt::skip]
const BENCHMARK: &[(Scene, Method, Counts, f64)] = &[
    // scene           method                steps fail fevals  jac   lus solves newton   nf caps   tip u_y (m)
    (Scene::Blade4,    Method::Ndf,         [  509, 124,  1240,  68,  210,  1999,  1238,  74,   0], -0.0007979673198639256),
    (Scene::Blade4,    Method::Bdf,         [  609, 133,  1402,  69,  229,  2339,  1400,  72,   0], -0.0009918266392849326),
    (Scene::Blade4,    Method::Trapezoidal, [ 1643, 188,  3309,  42,  676,  3309,  3307,  44,   0], -1.821362585217155e-5),
    (Scene::Blade4,    Method::TrBdf2,      [  351,  23,  1299,  19,  109,  1667,  1297,   6,   0], 7.5416483053001005e-6),
    (Scene::Blade4,    Method::Radau5,      [  123,  25,  1149, 100,  285,   821,   342,  12,   0], 0.0007656127664732884),
    (Scene::Blade16,   Method::Ndf,         [  378, 130,  1074, 101,  194,  1631,  1072, 108,   0], 0.003328738936797556),
    (Scene::Blade16,   Method::Bdf,         [  461, 129,  1162,  93,  199,  1867,  1160,  99,   0], 0.00278655585124035),
    (Scene::Blade16,   Method::Trapezoidal, [ 7070, 409, 10066,  42, 1781, 10066, 10064,  45,   0], 0.004286953074447308),
    (Scene::Blade16,   Method::TrBdf2,      [  253,  19,  1076,  38,   98,  1336,  1074,  12,   0], 0.003912998292553094),
    (Scene::Blade16,   Method::Radau5,      [  112,  39,  1231, 101,  297,   861,   373,  37,   0], 0.00439107712321091),
    (Scene::Blade16Fd, Method::TrBdf2,      [  253,  19,  4761,  38,   98,  1336,  1074,  12,   0], 0.00391275930960016),
];

#[test]
fn benchmark_scene_statistics() {
    check_beams(BENCHMARK);
}

/// The free hub, rtol 1e-3, atol 1e-6: statistics and the tip u_y at t = 3.
#[rustfmt::skip]
const FREE_HUB: &[(Scene, Method, Counts, f64)] = &[
    // scene           method                steps fail fevals  jac   lus solves newton   nf caps   tip u_y (m)
    (Scene::FreeHub4,  Method::TrBdf2,      [ 1012,  45,  2693,   7,  251,  3750,  2691,   0,   0], -0.02055804609474881),
    (Scene::FreeHub4,  Method::Radau5,      [  278,  46,  1851, 139,  569,  1374,   524,   0,   0], -0.02052569982772317),
    (Scene::FreeHub24, Method::TrBdf2,      [ 1191,  52,  3221,   4,  309,  4464,  3219,   0,   0], -0.023546854105414083),
    (Scene::FreeHub24, Method::Radau5,      [  289,  46,  1879, 131,  561,  1396,   530,   0,   0], -0.02355357966564924),
];

#[test]
fn free_hub_statistics() {
    check_beams(FREE_HUB);
}
