//! flexbeam against diffsol on the paper's benchmark scene (model 3, Timoshenko, `spin_up(6, 15)`,
//! `t` in `[0, 15.2]`) at 4 and 16 elements: flexbeam's NDF (variable order up to 5, stability
//! detection on) and TR-BDF2 against diffsol's BDF and its SDIRK with the TR-BDF2 tableau, at
//! rtol 1e-3 ... 1e-8 for flexbeam and over a wider sweep for diffsol, so that its curve covers
//! flexbeam's errors (atol = 1e-3 rtol, as Table III's 1e-3 / 1e-6).
//!
//! Both libraries solve the same first-order system `diag(I, M) y' = [v, f(t, q, v)]` with the
//! same generated right-hand side (`beam_system!`, symb2) and the same analytic Jacobian: diffsol
//! takes the mass matrix as a product closure (`y = M v + beta y`) and the Jacobian as a
//! Jacobian-vector product, served from the generated Jacobian, evaluated once per state and
//! cached (diffsol forms its Jacobian matrix from `n` such products at the same state), so both
//! sides pay one analytic Jacobian per Jacobian update; the products run over the generated
//! lists of structural non-zeros of the Jacobian and the mass (`O(non-zeros)` each). The linear
//! algebra is each library's own and not alike: diffsol factors its dense nalgebra Newton
//! matrix of the whole state (24 and 96 rows) and forms its Jacobian from `n` products;
//! flexbeam factors its reduced Newton matrix of the coordinates (12 and 48 rows), dense at 4
//! elements and in band form at 16. The comparison is of the libraries as a user gets them,
//! not of one algorithm's two implementations.
//!
//! Each point is (achieved error, median time over repeats) measured in the same run; the error
//! is the largest deviation of the tip displacement `(u_x, u_y)` on a 0.1 s grid from a Radau IIA
//! reference at rtol 1e-11, relative to the peak `|u_y|`. The time ratio at equal achieved error
//! interpolates diffsol's log-time against log-error at flexbeam's error.
//!
//! Run: `cargo run --release -p bench-peer` (writes section `peer` of `report/performance.md`).
//! With `-- --test-set` it compares the stiff integrators on the stiff test set instead (see
//! [`test_set`]).

mod test_set;

use std::cell::RefCell;
use std::time::Instant;

use diffsol::{NalgebraLU, NalgebraMat, OdeBuilder, OdeSolverConfig, OdeSolverMethod, Vector};
use flexbeam::prelude::*;
use flexbeam::{integrate, AbsTol};
use flexbeam_testkit::report;
use flexbeam_testkit::scene::T_END;
use flexbeam_testkit::timing::median;
use nalgebra::DMatrix;

beam_system! {
    /// The benchmark scene, 4 elements.
    struct Blade4 { elements: 4, shear: true, geometric_order: 2, rotation: spin_up(6.0, 15.0), jacobian: analytic }
}
beam_system! {
    /// The benchmark scene, 16 elements.
    struct Blade16 { elements: 16, shear: true, geometric_order: 2, rotation: spin_up(6.0, 15.0), jacobian: analytic }
}

/// Tolerances of the sweep.
const TOLS: [f64; 6] = [1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8];
/// diffsol BDF's tolerances at 4 elements: 1-2-5 steps where its error would meet flexbeam's
/// loosest (it fails from rtol 1e-2 to 2e-3, and is far more accurate than flexbeam's NDF at
/// equal rtol below), decades below.
const BDF_SWEEP_4: [f64; 12] = [
    1e-1, 5e-2, 2e-2, 1e-2, 5e-3, 2e-3, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8,
];

/// Spacing of the grid on which tip histories are compared (s).
const GRID_STEP: f64 = 0.1;

/// `0, 0.1, ..., 15.2`: the scene's span in steps of [`GRID_STEP`].
fn grid() -> Vec<f64> {
    let steps = (T_END / GRID_STEP).round() as usize;
    (0..=steps)
        .map(|k| (k as f64 * GRID_STEP).min(T_END))
        .collect()
}

/// Tip displacements `(u_x, u_y)` at the grid times, from full states.
fn tips<B: BeamModel>(sys: &B, states: &[Vec<f64>]) -> Vec<(f64, f64)> {
    states.iter().map(|y| sys.tip(y)).collect()
}

fn error(tip: &[(f64, f64)], reference: &[(f64, f64)]) -> f64 {
    let peak = reference.iter().fold(0.0_f64, |m, t| m.max(t.1.abs()));
    let worst = tip.iter().zip(reference).fold(0.0_f64, |m, (a, b)| {
        m.max((a.0 - b.0).abs()).max((a.1 - b.1).abs())
    });
    worst / peak
}

/// flexbeam's solution on the grid, `None` when it fails.
fn flexbeam_run<B: BeamModel>(sys: &mut B, method: Method, rtol: f64) -> Option<Vec<Vec<f64>>> {
    let o = Options {
        rtol,
        atol: AbsTol::Scalar(1e-3 * rtol),
        output_times: Some(grid()),
        ..Options::default()
    };
    let y0 = vec![0.0; sys.size()];
    match integrate(method, sys, 0.0, T_END, &y0, &o) {
        Ok(sol) => Some(sol.y),
        Err(e) => {
            eprintln!("flexbeam {method} failed at rtol {rtol:e}: {e}");
            None
        }
    }
}

#[derive(Clone, Copy, PartialEq)]
enum Peer {
    Bdf,
    TrBdf2,
}

/// Step cap for diffsol (its default is 5,000; its BDF, without a stability-limit mechanism,
/// crawls at order 3-5 on this undamped problem and needs far more).
const DIFFSOL_MAX_STEPS: usize = 400_000;

/// diffsol's solution on the grid, `None` when it fails (step cap, step size).
fn diffsol_run<B: BeamModel>(
    make: &dyn Fn() -> B,
    which: Peer,
    rtol: f64,
) -> Option<Vec<Vec<f64>>> {
    let sys = RefCell::new(make());
    let size = sys.borrow().size();
    let n = size / 2;
    let mut mfull = DMatrix::zeros(size, size);
    sys.borrow_mut().mass(0.0, &vec![0.0; size], &mut mfull);
    // The band of the mass block, as (row, column) pairs of M_q.
    let mq: Vec<(usize, usize)> = sys
        .borrow()
        .mass_pattern()
        .expect("generated systems list the mass's non-zeros")
        .iter()
        .filter(|&&(i, j)| i >= n && j >= n)
        .map(|&(i, j)| (i - n, j - n))
        .collect();
    let pattern: Vec<(usize, usize)> = sys
        .borrow()
        .jacobian_pattern()
        .expect("generated systems list the Jacobian's non-zeros")
        .to_vec();
    let pattern = &pattern;
    // The Jacobian at the last state asked for.
    let cache = RefCell::new((
        vec![f64::NAN; size],
        f64::NAN,
        DMatrix::<f64>::zeros(size, size),
    ));
    let problem = OdeBuilder::<NalgebraMat<f64>>::new()
        .t0(0.0)
        .rtol(rtol)
        .atol([1e-3 * rtol])
        .rhs_implicit(
            |x: &[f64], _p: &[f64], t: f64, y: &mut [f64]| sys.borrow_mut().rhs(t, x, y),
            |x: &[f64], _p: &[f64], t: f64, v: &[f64], y: &mut [f64]| {
                let mut c = cache.borrow_mut();
                if c.1 != t || c.0.as_slice() != x {
                    c.0.copy_from_slice(x);
                    c.1 = t;
                    sys.borrow_mut().jacobian(t, x, &mut c.2);
                }
                // Over the structural non-zeros: O(non-zeros) per product, as a sparse
                // Jacobian would give diffsol.
                let j = &c.2;
                y.iter_mut().for_each(|e| *e = 0.0);
                for &(i, k) in pattern {
                    y[i] += j[(i, k)] * v[k];
                }
            },
        )
        .mass(|v: &[f64], _p: &[f64], _t: f64, beta: f64, y: &mut [f64]| {
            for i in 0..n {
                y[i] = v[i] + beta * y[i];
            }
            for i in 0..n {
                y[n + i] *= beta;
            }
            for &(i, k) in &mq {
                y[n + i] += mfull[(n + i, n + k)] * v[n + k];
            }
        })
        .init(|_p: &[f64], _t: f64, y: &mut [f64]| y.fill(0.0), size)
        .build()
        .expect("diffsol problem");
    let times = grid();
    let mut out = Vec::with_capacity(times.len());
    macro_rules! drive {
        ($solver:expr) => {{
            let mut s = $solver;
            *s.config_mut().as_base_mut().maximum_number_timesteps = DIFFSOL_MAX_STEPS;
            for &t in &times {
                while s.state().t < t {
                    if let Err(e) = s.step() {
                        eprintln!("diffsol failed at rtol {rtol:e}: {e}");
                        return None;
                    }
                }
                let y = s.interpolate(t).ok()?;
                out.push((0..size).map(|i| y.get_index(i)).collect::<Vec<f64>>());
            }
        }};
    }
    match which {
        Peer::Bdf => drive!(problem.bdf::<NalgebraLU<f64>>().expect("bdf")),
        Peer::TrBdf2 => drive!(problem.tr_bdf2::<NalgebraLU<f64>>().expect("tr_bdf2")),
    }
    Some(out)
}

struct Point {
    rtol: f64,
    err: f64,
    secs: f64,
}

/// Wall time each point's repeats span at least (unless a single run takes over a second), so
/// that the median of a short solve is not one burst of machine noise.
const MIN_SPAN_SECS: f64 = 0.5;

/// The result and median time over at least `reps` runs, more for short solves until they
/// span [`MIN_SPAN_SECS`] (at most 201); one run when it takes over a second.
fn timed<R>(reps: usize, mut f: impl FnMut() -> R) -> (R, f64) {
    let mut ts = Vec::new();
    let t = Instant::now();
    let mut last = f();
    ts.push(t.elapsed().as_secs_f64());
    while ts[0] < 1.0
        && ts.len() < 201
        && (ts.len() < reps || ts.iter().sum::<f64>() < MIN_SPAN_SECS)
    {
        let t = Instant::now();
        last = f();
        ts.push(t.elapsed().as_secs_f64());
    }
    (last, median(&mut ts))
}

/// diffsol's time at error `e`, log-log interpolated between neighbouring points of its sweep
/// (in sweep order, so never across a tolerance at which it failed); `None` outside its range.
fn time_at(curve: &[Point], e: f64) -> Option<f64> {
    let x = e.ln();
    for w in curve.windows(2) {
        if !(w[0].err.is_finite() && w[1].err.is_finite()) {
            continue;
        }
        let (mut a, mut b) = (
            (w[0].err.ln(), w[0].secs.ln()),
            (w[1].err.ln(), w[1].secs.ln()),
        );
        if a.0 > b.0 {
            std::mem::swap(&mut a, &mut b);
        }
        if x >= a.0 && x <= b.0 && b.0 > a.0 {
            return Some((a.1 + (b.1 - a.1) * (x - a.0) / (b.0 - a.0)).exp());
        }
    }
    None
}

/// The tolerances of one side of a comparison.
struct Sweep<'a> {
    flexbeam: &'a [f64],
    /// diffsol's NDF/BDF counterpart and its TR-BDF2, swept wider where its errors at equal rtol
    /// differ from flexbeam's, so that its curve covers flexbeam's errors.
    bdf: &'a [f64],
    tr_bdf2: &'a [f64],
}

fn scene<B: BeamModel>(make: &dyn Fn() -> B, elements: usize, sweep: &Sweep, md: &mut String) {
    let reps = if elements <= 4 { 7 } else { 3 };
    let probe = make();
    let reference = {
        let mut s = make();
        let o = Options {
            rtol: 1e-11,
            atol: AbsTol::Scalar(1e-14),
            output_times: Some(grid()),
            ..Options::default()
        };
        let y0 = vec![0.0; s.size()];
        let sol = integrate(Method::Radau5, &mut s, 0.0, T_END, &y0, &o).expect("reference");
        tips(&probe, &sol.y)
    };
    let pairs: [(&str, Method, &str, Peer); 2] = [
        ("ndf (order <= 5)", Method::Ndf, "diffsol bdf", Peer::Bdf),
        ("trbdf2", Method::TrBdf2, "diffsol tr_bdf2", Peer::TrBdf2),
    ];
    for (fname, method, pname, peer) in pairs {
        let mut flex = Vec::new();
        let mut dsol = Vec::new();
        for &rtol in sweep.flexbeam {
            let (y, secs) = timed(reps, || flexbeam_run(&mut make(), method, rtol));
            flex.push(Point {
                rtol,
                err: y.map_or(f64::NAN, |y| error(&tips(&probe, &y), &reference)),
                secs,
            });
            eprintln!("{elements} el {fname} rtol {rtol:e}: done");
        }
        let peer_tols = match peer {
            Peer::Bdf => sweep.bdf,
            Peer::TrBdf2 => sweep.tr_bdf2,
        };
        for &rtol in peer_tols {
            let (y, secs) = timed(reps, || diffsol_run(make, peer, rtol));
            dsol.push(Point {
                rtol,
                err: y.map_or(f64::NAN, |y| error(&tips(&probe, &y), &reference)),
                secs,
            });
            eprintln!("{elements} el {pname} rtol {rtol:e}: done");
        }
        md.push_str(&format!(
            "\n### {elements} elements: flexbeam {fname} against {pname}\n\n| rtol | flexbeam error | flexbeam time | diffsol error | diffsol time | diffsol time at flexbeam's error | ratio |\n|---|---|---|---|---|---|---|\n"
        ));
        for f in &flex {
            let same = dsol.iter().find(|d| d.rtol == f.rtol);
            let (d_err, d_secs) = same.map_or((f64::NAN, f64::NAN), |d| (d.err, d.secs));
            let at = if f.err.is_finite() {
                time_at(&dsol, f.err)
            } else {
                None
            };
            // diffsol's most accurate run, when even that is less accurate than flexbeam's.
            let best = dsol
                .iter()
                .filter(|d| d.err.is_finite())
                .min_by(|a, b| a.err.total_cmp(&b.err))
                .filter(|d| f.err < d.err);
            // Where the interpolation has no bracket (a failed tolerance in between), the
            // fastest diffsol run whose error is at most flexbeam's.
            let at_least = dsol
                .iter()
                .filter(|d| d.err <= f.err)
                .min_by(|a, b| a.secs.total_cmp(&b.secs));
            let (at_s, ratio) = match (at, best, at_least) {
                (Some(t), _, _) => (format!("{:.3} ms", t * 1e3), format!("{:.1}x", t / f.secs)),
                (None, Some(b), _) => (
                    format!(
                        "beyond diffsol's reach (its most accurate run: {:.2e} in {:.3} ms, rtol {:.0e})",
                        b.err,
                        b.secs * 1e3,
                        b.rtol
                    ),
                    if b.secs >= f.secs {
                        format!("more accurate, {:.1}x faster", b.secs / f.secs)
                    } else {
                        format!("more accurate, {:.1}x slower", f.secs / b.secs)
                    },
                ),
                (None, None, Some(b)) => (
                    format!(
                        "no bracket; its fastest run at least as accurate: {:.2e} in {:.3} ms (rtol {:.0e})",
                        b.err,
                        b.secs * 1e3,
                        b.rtol
                    ),
                    format!("{:.1}x against that run", b.secs / f.secs),
                ),
                (None, None, None) if d_secs.is_finite() => (
                    "outside diffsol's range".to_string(),
                    format!("({:.1}x at equal rtol)", d_secs / f.secs),
                ),
                (None, None, None) => ("outside diffsol's range".to_string(), "-".to_string()),
            };
            md.push_str(&format!(
                "| {:.0e} | {:.2e} | {:.3} ms | {:.2e} | {:.3} ms | {} | {} |\n",
                f.rtol,
                f.err,
                f.secs * 1e3,
                d_err,
                d_secs * 1e3,
                at_s,
                ratio
            ));
        }
        let curve: Vec<String> = dsol
            .iter()
            .map(|d| {
                if d.err.is_finite() {
                    format!("{:.0e}: {:.2e} in {:.3} ms", d.rtol, d.err, d.secs * 1e3)
                } else {
                    format!("{:.0e}: failed", d.rtol)
                }
            })
            .collect();
        md.push_str(&format!(
            "\n{pname}'s whole curve (rtol: error in time): {}.\n",
            curve.join("; ")
        ));
    }
}

fn main() {
    let report_dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../report");
    if std::env::args().any(|a| a == "--test-set") {
        let md = test_set::run();
        println!("{md}");
        let path = report::write_section(&report_dir, "peer-test-set", &md)
            .expect("write report/performance.md");
        println!("wrote {}", path.display());
        return;
    }
    let mut md = String::from(
        "## Peer: diffsol (same generated RHS, analytic Jacobian, mass matrix)\n\nError: largest tip-displacement deviation on a 0.1 s grid from Radau IIA at rtol 1e-11, relative to the peak |u_y|; time: median wall time of the whole solve over repeats spanning at least 0.5 s (7 runs at least for 4 elements, 3 for 16; one for a solve over 1 s); ratio: diffsol's time at flexbeam's achieved error (log-log interpolation along diffsol's curve) over flexbeam's time; where flexbeam's error is below every error diffsol reaches, diffsol's most accurate run is quoted instead, and where no pair of neighbouring diffsol points brackets flexbeam's error (a failed tolerance in between), diffsol's fastest run at least as accurate. Linear algebra: each library's own (diffsol a dense LU of the whole state's Newton matrix, 24 and 96 rows; flexbeam a reduced Newton matrix of the coordinates, 12 and 48 rows, dense at 4 elements and banded at 16); diffsol's time includes setting up its problem.\n",
    );
    // diffsol's BDF is more accurate than flexbeam's NDF at equal rtol, its TR-BDF2 less
    // accurate than flexbeam's (whose local tolerance is proportional): its sweeps reach
    // further in those directions.
    let wide: Vec<f64> = (1..=12).map(|k| 10f64.powi(-k)).collect();
    scene(
        &Blade4::default,
        4,
        &Sweep {
            flexbeam: &TOLS,
            bdf: &BDF_SWEEP_4,
            tr_bdf2: &wide[2..],
        },
        &mut md,
    );
    // At 16 elements diffsol's BDF reaches its 400,000-step cap at every tolerance (near
    // t = 6 to 12 s), and flexbeam's order-5 NDF its own cap from rtol 1e-7 on: up to 1e-6.
    scene(
        &Blade16::default,
        16,
        &Sweep {
            flexbeam: &TOLS[..4],
            bdf: &TOLS[..4],
            tr_bdf2: &wide[2..9],
        },
        &mut md,
    );
    println!("{md}");
    let path =
        report::write_section(&report_dir, "peer", &md).expect("write report/performance.md");
    println!("wrote {}", path.display());
}
