//! Performance of flexbeam on the paper's benchmark scene (model 3, Timoshenko, `spin_up(6, 15)`,
//! `t` in `[0, 15.2]`, rtol 1e-3, atol 1e-6) at 4 to 2048 elements:
//!
//! - evaluation: the right-hand side and the Jacobian of the generated system (symb2, analytic
//!   Jacobian, dense up to 256 elements and in the band form the solvers use from 11 elements
//!   on) against the numeric formalism (`NumericBeam`, Gauss quadrature; its Jacobian is
//!   the solvers' finite differences, timed here as `size + 1` right-hand sides);
//! - the Newton matrix: one factorization and one solve of the reduced matrix, dense against
//!   banded, which sets the band threshold `BAND_MIN` of the solvers;
//! - the eigenvalues of `M^-1 J` that the NDF/BDF stability detection takes above order 2:
//!   flexbeam's eigenvalue-only QR iteration against `nalgebra`'s Schur decomposition;
//! - solve time of the scene at 4 and 16 elements, and against the number of elements on
//!   `t` in `[0, 3]` (from 64 elements on the scene cannot be integrated past t = 5.5 s (64) or 4.8 s (256) by any
//!   method, with the reduced or the full Newton matrix), NDF (max order 2, the default) and
//!   TR-BDF2, up to 2048 elements, with the growth exponent of time with DOF from 16 to 256
//!   and from 256 to 2048 elements;
//! - the NDF/BDF stability detection at order 5 against order 2 on the scene at 4 elements (24
//!   states: eigenvalues with each Jacobian) and 16 elements (96 states: examination through
//!   the iteration matrix and the spectral radius), the runs interleaved so that the ratios
//!   are measured side by side;
//! - where the time of the 4-element scene goes: right-hand sides, Jacobians, and the rest
//!   (linear algebra and the integrator's own vector work), from the run's counters and the
//!   per-call times.
//!
//! Run with `cargo bench --bench solvers` (a plain harness: medians over repeats, printed and
//! written to `report/performance.md`, section `scaling`). `FLEXBEAM_BENCH_QUICK=1` takes
//! fewer repeats.

use std::hint::black_box;
use std::time::Instant;

use flexbeam::numeric::{NumericBeam, NumericConfig};
use flexbeam::prelude::*;
use flexbeam::solvers::{eigen_timing, newton_timing};
use flexbeam::BandMatrix;
use flexbeam_testkit::timing::{median, per_call};
use flexbeam_testkit::{report, scene};
use nalgebra::DMatrix;

beam_system! {
    /// The benchmark scene, 4 elements.
    struct Blade4 { elements: 4, shear: true, geometric_order: 2, rotation: spin_up(6.0, 15.0), jacobian: analytic }
}
beam_system! {
    /// The benchmark scene, 16 elements.
    struct Blade16 { elements: 16, shear: true, geometric_order: 2, rotation: spin_up(6.0, 15.0), jacobian: analytic }
}
beam_system! {
    /// The benchmark scene, 64 elements.
    struct Blade64 { elements: 64, shear: true, geometric_order: 2, rotation: spin_up(6.0, 15.0), jacobian: analytic }
}
beam_system! {
    /// The benchmark scene, 256 elements.
    struct Blade256 { elements: 256, shear: true, geometric_order: 2, rotation: spin_up(6.0, 15.0), jacobian: analytic }
}
beam_system! {
    /// The benchmark scene, 1024 elements.
    struct Blade1024 { elements: 1024, shear: true, geometric_order: 2, rotation: spin_up(6.0, 15.0), jacobian: analytic }
}
beam_system! {
    /// The benchmark scene, 2048 elements.
    struct Blade2048 { elements: 2048, shear: true, geometric_order: 2, rotation: spin_up(6.0, 15.0), jacobian: analytic }
}

/// End of the span of the scaling study (see `main`).
const SCALING_TF: f64 = 3.0;

/// A deterministic state of typical magnitude (`[u, v, psi]` and rates).
fn state(size: usize) -> Vec<f64> {
    let n = size / 2;
    let scale = [1e-3, 0.1, 0.05, 0.01, 0.5, 0.2];
    (0..size)
        .map(|i| {
            let s = if i < n {
                scale[i % 3]
            } else {
                scale[3 + (i - n) % 3]
            };
            s * ((i as f64 * 1.37).sin())
        })
        .collect()
}

struct Eval {
    elements: usize,
    rhs_symb2: f64,
    /// The dense analytic Jacobian (up to [`DENSE_TIMED_MAX`] elements).
    jac_symb2: Option<f64>,
    /// The analytic Jacobian's blocks in band form.
    jac_band: Option<f64>,
    rhs_num: f64,
    jac_num: f64,
}

impl Eval {
    /// The analytic Jacobian in the form the solvers use: band form from 11 elements on (more
    /// than 64 states), dense below.
    fn jac(&self) -> f64 {
        match (self.jac_symb2, self.jac_band) {
            (_, Some(b)) if self.elements >= 11 => b,
            (Some(d), _) | (None, Some(d)) => d,
            (None, None) => f64::NAN,
        }
    }
}

/// Largest system whose dense Jacobian is timed (the solvers use the band form there anyway).
const DENSE_TIMED_MAX: usize = 256;

fn eval_times<B: OdeSystem>(sys: &mut B, elements: usize, samples: usize) -> Eval {
    let size = sys.size();
    let y = state(size);
    let mut f = vec![0.0; size];
    let rhs_symb2 = per_call(
        || sys.rhs(black_box(3.0), black_box(&y), &mut f),
        samples,
        0.05,
    );
    let jac_symb2 = (elements <= DENSE_TIMED_MAX).then(|| {
        let mut jac = DMatrix::zeros(size, size);
        per_call(
            || sys.jacobian(black_box(3.0), black_box(&y), &mut jac),
            samples,
            0.05,
        )
    });
    // The band form the solvers use from 11 elements on: the blocks cleared and written.
    let jac_band = sys.band_widths().map(|(kl, ku)| {
        let m = size / 2;
        let (mut jq, mut jv) = (BandMatrix::zeros(m, kl, ku), BandMatrix::zeros(m, kl, ku));
        per_call(
            || {
                jq.clear();
                jv.clear();
                sys.jacobian_bands(black_box(3.0), black_box(&y), &mut jq, &mut jv)
            },
            samples,
            0.05,
        )
    });
    let mut num = NumericBeam::new(NumericConfig {
        elements,
        ..NumericConfig::default()
    })
    .unwrap();
    let rhs_num = per_call(
        || num.rhs(black_box(3.0), black_box(&y), &mut f),
        samples,
        0.05,
    );
    Eval {
        elements,
        rhs_symb2,
        jac_symb2,
        jac_band,
        rhs_num,
        // Finite differences: one right-hand side per column and the base point.
        jac_num: (size + 1) as f64 * rhs_num,
    }
}

struct SolveRow {
    elements: usize,
    tf: f64,
    method: &'static str,
    seconds: f64,
    stats: Stats,
}

fn solve_time<B: BeamModel>(
    mut make: impl FnMut() -> B,
    elements: usize,
    method: Method,
    tf: f64,
    reps: usize,
) -> SolveRow {
    let mut stats = Stats::default();
    eprintln!("solving: {elements} elements, {method}, t in [0, {tf}]");
    let mut v: Vec<f64> = (0..reps)
        .map(|_| {
            let mut sys = make();
            let t = Instant::now();
            let run = scene::simulator(&mut sys)
                .solver(method)
                .run(0.0..=tf)
                .expect("benchmark scene solves");
            let s = t.elapsed().as_secs_f64();
            stats = *run.stats();
            black_box(run);
            s
        })
        .collect();
    SolveRow {
        elements,
        tf,
        method: match method {
            Method::Ndf => "ndf (max order 2)",
            _ => "trbdf2",
        },
        seconds: median(&mut v),
        stats,
    }
}

/// Median times and statistics of the scene with NDF up to order 2, NDF up to order 5 and BDF
/// up to order 5 (stability detection on), the three runs interleaved in each repeat.
fn order_times<B: BeamModel>(mut make: impl FnMut() -> B, reps: usize) -> [(f64, Stats); 3] {
    let variants = [(Method::Ndf, 2), (Method::Ndf, 5), (Method::Bdf, 5)];
    let mut times = vec![Vec::new(); 3];
    let mut stats = [Stats::default(); 3];
    for _ in 0..reps {
        for (i, &(method, order)) in variants.iter().enumerate() {
            let mut sys = make();
            let t = Instant::now();
            let run = scene::simulator(&mut sys)
                .solver(method)
                .max_order(order)
                .run(0.0..=scene::T_END)
                .expect("benchmark scene solves");
            times[i].push(t.elapsed().as_secs_f64());
            stats[i] = *run.stats();
            black_box(run);
        }
    }
    [0, 1, 2].map(|i| (median(&mut times[i]), stats[i]))
}

/// `M^-1 J` of a system at rest at time `t` (the frame's rate and acceleration of the
/// spin-up law at `t`).
fn linearisation<B: BeamModel>(mut sys: B, t: f64) -> DMatrix<f64> {
    let n = sys.size();
    let y = vec![0.0; n];
    let (mut jac, mut mass) = (DMatrix::zeros(n, n), DMatrix::zeros(n, n));
    sys.jacobian(t, &y, &mut jac);
    sys.mass(t, &y, &mut mass);
    mass.lu().solve(&jac).expect("the mass matrix is regular")
}

fn fmt_time(s: f64) -> String {
    if s < 1e-6 {
        format!("{:.0} ns", s * 1e9)
    } else if s < 1e-3 {
        format!("{:.2} µs", s * 1e6)
    } else if s < 1.0 {
        format!("{:.2} ms", s * 1e3)
    } else {
        format!("{s:.2} s")
    }
}

fn main() {
    // `cargo bench` passes `--bench`; `cargo test --benches` passes nothing: run quickly then.
    let quick =
        std::env::var("FLEXBEAM_BENCH_QUICK").is_ok() || !std::env::args().any(|a| a == "--bench");
    let samples = if quick { 3 } else { 9 };
    let mut md = String::new();

    // Evaluation.
    let evals = [
        eval_times(&mut Blade4::default(), 4, samples),
        eval_times(&mut Blade16::default(), 16, samples),
        eval_times(&mut Blade64::default(), 64, samples),
        eval_times(&mut Blade256::default(), 256, samples),
        eval_times(&mut Blade1024::default(), 1024, samples),
        eval_times(&mut Blade2048::default(), 2048, samples),
    ];
    md.push_str("## Evaluation (median per call)\n\n| elements | DOF | RHS symb2 | RHS num | ratio | Jacobian symb2 (analytic, dense) | Jacobian symb2 (analytic, band form) | Jacobian num (finite differences, estimated: state size + 1 RHS num) | ratio |\n|---|---|---|---|---|---|---|---|---|\n");
    let opt = |x: Option<f64>| x.map_or("-".to_string(), fmt_time);
    for e in &evals {
        md.push_str(&format!(
            "| {} | {} | {} | {} | {:.1} | {} | {} | {} | {:.0} |\n",
            e.elements,
            3 * e.elements,
            fmt_time(e.rhs_symb2),
            fmt_time(e.rhs_num),
            e.rhs_num / e.rhs_symb2,
            opt(e.jac_symb2),
            opt(e.jac_band),
            fmt_time(e.jac_num),
            e.jac_num / e.jac(),
        ));
    }

    // Newton matrix: dense against banded reduced factorization.
    md.push_str("\n## Reduced Newton matrix (half-bandwidth 5): one factorization / one solve\n\n| coordinates | dense factor | dense solve | band factor | band solve |\n|---|---|---|---|---|\n");
    for m in [6, 12, 18, 24, 48, 96, 192, 768] {
        let reps = if m > 200 { 5 } else { 51 };
        let (df, ds) = newton_timing(m, false, reps);
        let (bf, bs) = newton_timing(m, true, reps);
        md.push_str(&format!(
            "| {m} | {} | {} | {} | {} |\n",
            fmt_time(df),
            fmt_time(ds),
            fmt_time(bf),
            fmt_time(bs)
        ));
    }

    // The eigenvalues the NDF/BDF stability detection takes of `M^-1 J` with every Jacobian
    // above order 2 (up to 64 states; the 16-element system uses the bound, timed for scale).
    md.push_str("\n## Eigenvalues of M^-1 J (stability detection, orders 3-5): one computation\n\n| elements | states | eigenvalue-only QR iteration | nalgebra Schur decomposition | ratio |\n|---|---|---|---|---|\n");
    for (elements, a) in [
        (4, linearisation(Blade4::default(), 10.0)),
        (16, linearisation(Blade16::default(), 10.0)),
    ] {
        let (ours, schur) = eigen_timing(&a, if quick { 11 } else { 101 });
        md.push_str(&format!(
            "| {elements} | {} | {} | {} | {:.1} |\n",
            a.nrows(),
            fmt_time(ours),
            fmt_time(schur),
            schur / ours
        ));
    }

    // The benchmark scene itself (4 and 16 elements; from 64 elements on, every method, with the
    // reduced and with the full Newton matrix alike, stalls near t = 5.5 s: see the report).
    let r = if quick { 3 } else { 11 };
    let mut full_span = Vec::new();
    for method in [Method::Ndf, Method::TrBdf2] {
        full_span.push(solve_time(Blade4::default, 4, method, scene::T_END, r));
        full_span.push(solve_time(Blade16::default, 16, method, scene::T_END, r));
    }
    eprintln!("solving: order 5 against order 2");
    let orders = [
        (4, order_times(Blade4::default, r)),
        (16, order_times(Blade16::default, r)),
    ];
    // Scaling: the same scene on t in [0, 3].
    let mut rows = Vec::new();
    for method in [Method::Ndf, Method::TrBdf2] {
        rows.push(solve_time(Blade4::default, 4, method, SCALING_TF, r));
        rows.push(solve_time(Blade16::default, 16, method, SCALING_TF, r));
        rows.push(solve_time(Blade64::default, 64, method, SCALING_TF, r));
        rows.push(solve_time(Blade256::default, 256, method, SCALING_TF, r));
        rows.push(solve_time(
            Blade1024::default,
            1024,
            method,
            SCALING_TF,
            r.min(3),
        ));
        rows.push(solve_time(
            Blade2048::default,
            2048,
            method,
            SCALING_TF,
            r.min(3),
        ));
    }
    md.push_str("\n## Solve time (rtol 1e-3, atol 1e-6, output every 0.05 s)\n\n| elements | DOF | t span | method | median time | faster than real time | steps | failed | f-evals | Jacobians | LUs | solves |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for r in full_span.iter().chain(&rows) {
        md.push_str(&format!(
            "| {} | {} | [0, {}] | {} | {} | {:.0}x | {} | {} | {} | {} | {} | {} |\n",
            r.elements,
            3 * r.elements,
            r.tf,
            r.method,
            fmt_time(r.seconds),
            r.tf / r.seconds,
            r.stats.steps,
            r.stats.failed,
            r.stats.fevals,
            r.stats.jacobians,
            r.stats.lus,
            r.stats.solves
        ));
    }
    md.push_str("\nGrowth exponent `p` of time with DOF (`time ~ DOF^p`, t in [0, 3]), from consecutive sizes, from 16 to 256 and from 256 to 2048 elements:\n\n| method | 4-16 | 16-64 | 64-256 | 256-1024 | 1024-2048 | 16-256 | 256-2048 |\n|---|---|---|---|---|---|---|---|\n");
    for chunk in rows.chunks(6) {
        let p = |a: &SolveRow, b: &SolveRow| {
            (b.seconds / a.seconds).ln() / ((b.elements as f64) / (a.elements as f64)).ln()
        };
        md.push_str(&format!(
            "| {} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} |\n",
            chunk[0].method,
            p(&chunk[0], &chunk[1]),
            p(&chunk[1], &chunk[2]),
            p(&chunk[2], &chunk[3]),
            p(&chunk[3], &chunk[4]),
            p(&chunk[4], &chunk[5]),
            p(&chunk[1], &chunk[3]),
            p(&chunk[3], &chunk[5])
        ));
    }

    // Where the time goes (4 elements, NDF).
    md.push_str("\n## Where the time goes (counters x per-call times)\n\n| elements | t span | method | total | RHS (f-evals x RHS time) | Jacobians (x Jacobian time) | rest: Newton matrices, solves, integrator |\n|---|---|---|---|---|---|---|\n");
    for r in full_span.iter().chain(&rows) {
        let e = evals.iter().find(|e| e.elements == r.elements).unwrap();
        let t_rhs = r.stats.fevals as f64 * e.rhs_symb2;
        let t_jac = r.stats.jacobians as f64 * e.jac();
        let rest = r.seconds - t_rhs - t_jac;
        md.push_str(&format!(
            "| {} | [0, {}] | {} | {} | {} ({:.0}%) | {} ({:.0}%) | {} ({:.0}%) |\n",
            r.elements,
            r.tf,
            r.method,
            fmt_time(r.seconds),
            fmt_time(t_rhs),
            100.0 * t_rhs / r.seconds,
            fmt_time(t_jac),
            100.0 * t_jac / r.seconds,
            fmt_time(rest.max(0.0)),
            100.0 * rest.max(0.0) / r.seconds
        ));
    }
    md.push_str("\n## Stability detection: order 5 against order 2 (NDF/BDF, t in [0, 15.2], runs interleaved)\n\n| elements | states | solver | median time | against NDF order 2 | steps | failed | LUs | solves | order caps |\n|---|---|---|---|---|---|---|---|---|---|\n");
    for (elements, rows) in &orders {
        let base = rows[0].0;
        for ((seconds, st), name) in
            rows.iter()
                .zip(["ndf, order <= 2", "ndf, order <= 5", "bdf, order <= 5"])
        {
            md.push_str(&format!(
                "| {elements} | {} | {name} | {} | {:.2} | {} | {} | {} | {} | {} |\n",
                6 * elements,
                fmt_time(*seconds),
                seconds / base,
                st.steps,
                st.failed,
                st.lus,
                st.solves,
                st.order_caps
            ));
        }
    }
    md.push_str(&format!(
        "\nSymbolic stage (`DERIVATION_SECONDS`, inside rustc): 4 elements {:.3} s, 16: {:.3} s, 64: {:.3} s, 256: {:.3} s.\n",
        Blade4::DERIVATION_SECONDS,
        Blade16::DERIVATION_SECONDS,
        Blade64::DERIVATION_SECONDS,
        Blade256::DERIVATION_SECONDS
    ));
    println!("{md}");
    if !quick {
        let path = report::write_section(
            &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("report"),
            "scaling",
            &md,
        )
        .expect("write report/performance.md");
        println!("wrote {}", path.display());
    }
}
