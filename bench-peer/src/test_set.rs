//! flexbeam's stiff integrators against diffsol's on the four stiff test-set problems (ROBER,
//! HIRES, VDPOL, OREGO) at rtol 1e-4, 1e-6 and 1e-8, each with the absolute tolerance of
//! `test_set_atol` and the analytic Jacobian.
//!
//! diffsol's `Bdf` is a variable-order NDF code after MATLAB's `ode15s` (the same formulas and
//! `kappa` as flexbeam's `Method::Ndf`, but an RMS error norm where flexbeam, like `ode15s`,
//! uses the max norm); its `tr_bdf2` is an SDIRK with the TR-BDF2 tableau. Both end at the
//! final time on a step (`set_stop_time`), as flexbeam does, so that no interpolation error
//! enters the final value.
//!
//! `scd` is the number of significant correct digits at the final time (minimum over the
//! components). One run's digits move by several tenths when the tolerance moves slightly
//! (the step sequence and, for multistep codes, the order sequence change), so each tolerance
//! is also run at the 21 tolerances `rtol 10^(j/100)`, `j = -10..=10`, and the mean, minimum and
//! maximum of their digits are given beside the run at the round tolerance.
//!
//! Run: `cargo run --release -p bench-peer -- --test-set` (writes section `peer-test-set` of
//! `report/performance.md`).

use std::cell::RefCell;

use diffsol::{
    NalgebraLU, NalgebraMat, OdeBuilder, OdeSolverConfig, OdeSolverMethod, OdeSolverStopReason,
    Vector,
};
use flexbeam::solvers::test_problems::{
    nearby_tolerances, stiff_test_set, test_set_atol, Reference,
};
use flexbeam::{AbsTol, Method, OdeSystem};
use nalgebra::DMatrix;

/// The tolerances of the table.
const TOLS: [f64; 3] = [1e-4, 1e-6, 1e-8];

/// Step cap for both libraries (far above what any run here takes).
const MAX_STEPS: usize = 200_000;

/// One integrator of the comparison.
#[derive(Clone, Copy)]
enum Solver {
    Flexbeam(Method),
    DiffsolBdf,
    DiffsolTrBdf2,
}

impl Solver {
    fn name(self) -> String {
        match self {
            Solver::Flexbeam(m) => format!("flexbeam {m}"),
            Solver::DiffsolBdf => "diffsol bdf".to_string(),
            Solver::DiffsolTrBdf2 => "diffsol tr_bdf2".to_string(),
        }
    }
}

/// The absolute tolerance as one value per component.
fn atol_vector(atol: &AbsTol, n: usize) -> Vec<f64> {
    match atol {
        AbsTol::Scalar(a) => vec![*a; n],
        AbsTol::Vector(v) => v.clone(),
    }
}

/// The final state and the number of steps, `None` when the run fails.
fn final_state(
    solver: Solver,
    system: &mut dyn OdeSystem,
    reference: &Reference,
    rtol: f64,
) -> Option<(Vec<f64>, usize)> {
    match solver {
        Solver::Flexbeam(method) => {
            let solution = reference.solve(method, system, rtol, MAX_STEPS).ok()?;
            Some((solution.y.last()?.clone(), solution.stats.steps))
        }
        Solver::DiffsolBdf | Solver::DiffsolTrBdf2 => {
            diffsol_final_state(solver, system, reference, rtol)
        }
    }
}

/// diffsol's final state and steps, with the system's analytic Jacobian served as products.
fn diffsol_final_state(
    solver: Solver,
    system: &mut dyn OdeSystem,
    reference: &Reference,
    rtol: f64,
) -> Option<(Vec<f64>, usize)> {
    let n = system.size();
    let atol = test_set_atol(reference.name, rtol);
    let sys = RefCell::new(system);
    let jac = RefCell::new(DMatrix::<f64>::zeros(n, n));
    let y0 = reference.y0.clone();
    let problem = OdeBuilder::<NalgebraMat<f64>>::new()
        .t0(reference.t0)
        .rtol(rtol)
        .atol(atol_vector(&atol, n))
        .rhs_implicit(
            |x: &[f64], _p: &[f64], t: f64, y: &mut [f64]| sys.borrow_mut().rhs(t, x, y),
            |x: &[f64], _p: &[f64], t: f64, v: &[f64], y: &mut [f64]| {
                // Three to twenty states: the whole Jacobian per product costs nothing here.
                let mut j = jac.borrow_mut();
                sys.borrow_mut().jacobian(t, x, &mut j);
                for (i, yi) in y.iter_mut().enumerate() {
                    *yi = (0..n).map(|k| j[(i, k)] * v[k]).sum();
                }
            },
        )
        .init(
            move |_p: &[f64], _t: f64, y: &mut [f64]| y.copy_from_slice(&y0),
            n,
        )
        .build()
        .ok()?;
    macro_rules! drive {
        ($solver:expr) => {{
            let mut s = $solver.ok()?;
            *s.config_mut().as_base_mut().maximum_number_timesteps = MAX_STEPS;
            s.set_stop_time(reference.tf).ok()?;
            loop {
                match s.step() {
                    Ok(OdeSolverStopReason::TstopReached) => break,
                    Ok(_) => {}
                    Err(_) => return None,
                }
            }
            let y = s.state().y;
            Some((
                (0..n).map(|i| y.get_index(i)).collect(),
                s.get_statistics().number_of_steps,
            ))
        }};
    }
    match solver {
        Solver::DiffsolBdf => drive!(problem.bdf::<NalgebraLU<f64>>()),
        Solver::DiffsolTrBdf2 => drive!(problem.tr_bdf2::<NalgebraLU<f64>>()),
        Solver::Flexbeam(_) => unreachable!("flexbeam runs take the other branch"),
    }
}

/// The digits at one tolerance: the round run's `(scd, steps)` and the sweep's mean, minimum,
/// maximum and number of successful runs.
struct Digits {
    round: Option<(f64, usize)>,
    mean: f64,
    min: f64,
    max: f64,
    runs: usize,
}

fn digits(solver: Solver, system: &mut dyn OdeSystem, reference: &Reference, rtol: f64) -> Digits {
    let round = final_state(solver, system, reference, rtol).map(|(y, s)| (reference.scd(&y), s));
    let sweep: Vec<f64> = nearby_tolerances(rtol)
        .filter_map(|r| final_state(solver, system, reference, r).map(|(y, _)| reference.scd(&y)))
        .collect();
    let runs = sweep.len();
    Digits {
        round,
        mean: sweep.iter().sum::<f64>() / runs.max(1) as f64,
        min: sweep.iter().copied().fold(f64::INFINITY, f64::min),
        max: sweep.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        runs,
    }
}

/// Runs the comparison and returns its report section.
pub fn run() -> String {
    let solvers = [
        Solver::Flexbeam(Method::Ndf),
        Solver::Flexbeam(Method::Bdf),
        Solver::Flexbeam(Method::TrBdf2),
        Solver::Flexbeam(Method::Radau5),
        Solver::DiffsolBdf,
        Solver::DiffsolTrBdf2,
    ];
    let mut md = String::from(
        "## Peer: diffsol on the stiff test set\n\nSignificant correct digits at the final time (minimum over components) with the test set's absolute tolerances and the analytic Jacobian; `sweep` is the mean (minimum - maximum) over the 21 tolerances within a tenth of a decade of `rtol`, of which `runs` succeeded. diffsol's `bdf` is the same NDF family as flexbeam's `ndf` with an RMS instead of a max error norm.\n\n| problem | rtol | solver | scd | steps | sweep mean (min - max) | runs |\n|---|---|---|---|---|---|---|\n",
    );
    for (mut system, reference) in stiff_test_set(true) {
        for rtol in TOLS {
            for solver in solvers {
                let d = digits(solver, &mut *system, &reference, rtol);
                let (scd, steps) = match d.round {
                    Some((scd, steps)) => (format!("{scd:.2}"), steps.to_string()),
                    None => ("failed".to_string(), "-".to_string()),
                };
                let sweep = if d.runs > 0 {
                    format!("{:.2} ({:.2} - {:.2})", d.mean, d.min, d.max)
                } else {
                    "-".to_string()
                };
                md.push_str(&format!(
                    "| {} | {rtol:.0e} | {} | {scd} | {steps} | {sweep} | {} |\n",
                    reference.name,
                    solver.name(),
                    d.runs
                ));
                eprintln!("{} {rtol:e} {}: done", reference.name, solver.name());
            }
        }
    }
    md
}
