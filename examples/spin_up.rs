//! The user's story (DESIGN.md): the paper's spin-up benchmark (FORMULATION.md §5, Table III)
//! with models 1, 2 and 3 declared side by side by `beam_system!`, simulated with the defaults
//! (Radau IIA 5, rtol 1e-3, atol 1e-6), statistics and tip displacements printed, and
//! the tip histories written to `target/spin_up/tip_model{1,2,3}.csv` (a failed run's up to
//! its failure).
//!
//! Model 1 (linear strain energy) is expected to fail: the final rate ws = 6 rad/s exceeds the
//! first bending frequency 3.80 rad/s, so without geometric stiffening the centrifugal softening
//! `w^2 = w0^2 - Omega^2` turns negative and the deflection grows without bound. The example
//! reports that failure (or the blow-up) instead of crashing. Model 2 keeps the cubic but not the
//! quartic term of the Green-strain energy, so its strain energy is unbounded below
//! (FORMULATION.md §3, Mayo's point): on this scene the step size collapses near t = 1.3 s, which
//! the example reports as well (the numeric formalism's model 2 breaks down at the same time:
//! `tests/failures.rs`).
//!
//! Run with `cargo run --release --example spin_up`.

use std::path::Path;
use std::time::Instant;

use flexbeam::prelude::*;

beam_system! {
    /// Model 1 of the paper: linear strain energy, no geometric stiffening.
    pub struct Model1 {
        elements: 4,
        shear: true,
        geometric_order: 0,
        rotation: spin_up(6.0, 15.0),
    }

    /// Model 2: adds the classic and shear geometric-stiffening terms (U_nl11, U_nl12).
    pub struct Model2 {
        elements: 4,
        shear: true,
        geometric_order: 1,
        rotation: spin_up(6.0, 15.0),
    }

    /// Model 3: adds the quartic term U_nl2 (the paper's full model).
    pub struct Model3 {
        elements: 4,
        shear: true,
        geometric_order: 2,
        rotation: spin_up(6.0, 15.0),
    }
}

/// A number in fixed notation while it is of beam size, in scientific notation once it is not.
fn short(x: f64) -> String {
    if x.abs() < 1e3 {
        format!("{x:.4}")
    } else {
        format!("{x:.3e}")
    }
}

/// One line of the comparison table, or the reason there is none; whether the run finished.
fn run_model<B: BeamModel>(name: &str, mut model: B, dir: &Path) -> Result<bool, Error> {
    let start = Instant::now();
    let result = model.simulate(0.0..=15.2);
    let elapsed = start.elapsed().as_secs_f64();
    match result {
        Ok(run) => {
            let (peak, t_peak) = run.tip().peak_uy();
            let (ux, uy) = run.tip().iter().last().map(|(_, x, y)| (x, y)).unwrap();
            let s = run.stats();
            let blown_up = !run.warnings().is_empty();
            println!(
                "{name:<8} {:>10} {t_peak:>7.2} {ux:>12.4e} {:>10} {:>6} {:>6} {:>7} {:>5} {:>5} {:>9.3}{}",
                short(peak),
                short(uy),
                s.steps,
                s.failed,
                s.fevals,
                s.jacobians,
                s.lus,
                elapsed,
                if blown_up { "  (blown up)" } else { "" }
            );
            for w in run.warnings() {
                println!("         warning: {w}");
            }
            run.tip().write_csv(tip_file(dir, name))?;
            Ok(true)
        }
        Err(e) => {
            let at = e
                .time()
                .map_or(String::new(), |t| format!(" at t = {t:.3} s"));
            println!("{name:<8} failed{at}: {e}");
            if let Some(s) = e.stats() {
                println!(
                    "{:<8} after {} steps, {} failed, {} f-evals, {} Jacobians",
                    "", s.steps, s.failed, s.fevals, s.jacobians
                );
            }
            // A failed run keeps its history up to the failure: written like a finished one.
            if let Some(run) = e.partial_run() {
                run.tip().write_csv(tip_file(dir, name))?;
            }
            Ok(false)
        }
    }
}

/// The tip history file of the model `name` ("Model 2": `tip_model2.csv`).
fn tip_file(dir: &Path, name: &str) -> std::path::PathBuf {
    dir.join(format!("tip_{}.csv", name.to_lowercase().replace(' ', "")))
}

fn main() -> Result<(), Error> {
    let dir = Path::new("target").join("spin_up");
    std::fs::create_dir_all(&dir)?;
    println!("Spin-up benchmark: 4 Timoshenko elements, ws = 6 rad/s, ts = 15 s, t in [0, 15.2]");
    println!("Radau IIA 5 (the default), rtol 1e-3, atol 1e-6; analytic Jacobian (symb2)\n");
    println!(
        "{:<8} {:>10} {:>7} {:>12} {:>10} {:>6} {:>6} {:>7} {:>5} {:>5} {:>9}",
        "model",
        "peak|uy|",
        "t_peak",
        "final ux",
        "final uy",
        "steps",
        "fail",
        "f-evals",
        "jac",
        "LU",
        "time (s)"
    );
    // Models 1 and 2 are expected to fail (above); model 3 must finish.
    run_model("Model 1", Model1::default(), &dir)?;
    run_model("Model 2", Model2::default(), &dir)?;
    let finished = run_model("Model 3", Model3::default(), &dir)?;
    println!(
        "\nTip histories (t, ux, uy; a failed run's up to its failure) written to {}",
        dir.display()
    );
    if !finished {
        eprintln!("model 3, the paper's full model, did not finish the benchmark");
        std::process::exit(1);
    }
    Ok(())
}
