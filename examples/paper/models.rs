//! Which model converges to the physical answer: the peak tip deflection of models 1, 3 and 4,
//! with the paper's and the averaged membrane, in the floating frame and in the element chord
//! frames, against the shear-deformable geometrically exact reference of
//! `flexbeam_testkit::reissner`, on the benchmark and on the stubby scene where shear matters.

use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

use flexbeam::numeric::{Membrane, NumericBeam, NumericConfig, GEOMETRIC_ORDER_FULL};
use flexbeam::prelude::*;
use flexbeam_testkit::reissner::{
    peak_tip_uy, richardson, similar_spin_up, spin_up_peak, stubby_params, MaterialLaw,
    PeakOptions, BENCHMARK_T_END,
};
use flexbeam_testkit::timing::median;

use crate::common::{write, Table};
use crate::plot::{line_plot, Axes, Series};

/// One formulation of the element.
#[derive(Clone, Copy)]
struct Variant {
    label: &'static str,
    order: u8,
    membrane: Membrane,
    shear: bool,
    shear_geometric: bool,
    corotational: bool,
    /// The centrifugal tension's linear variation along each element.
    linear_tension: bool,
    /// Finest mesh of the full study.
    finest: usize,
}

const fn variant(
    label: &'static str,
    order: u8,
    membrane: Membrane,
    corotational: bool,
    finest: usize,
) -> Variant {
    Variant {
        label,
        order,
        membrane,
        shear: true,
        shear_geometric: true,
        corotational,
        linear_tension: false,
        finest,
    }
}

const AVG: Membrane = Membrane::Averaged;
const PAPER: Membrane = Membrane::Paper;
const FULL: u8 = GEOMETRIC_ORDER_FULL;

/// Chord-frame model 4 with the averaged membrane whose elements carry the centrifugal
/// tension's linear variation.
const fn linear_tension(finest: usize) -> Variant {
    Variant {
        linear_tension: true,
        ..variant(
            "chord frame, model 4, averaged, linear tension",
            FULL,
            AVG,
            true,
            finest,
        )
    }
}

/// The benchmark's variants, Timoshenko elements unless the label says otherwise.
const BENCHMARK: [Variant; 12] = [
    variant("model 3, paper membrane", 2, PAPER, false, 64),
    variant("model 3, averaged", 2, AVG, false, 64),
    Variant {
        shear: false,
        ..variant("model 3, averaged, Euler-Bernoulli", 2, AVG, false, 64)
    },
    variant("model 4, paper membrane", FULL, PAPER, false, 64),
    variant("model 4, averaged", FULL, AVG, false, 256),
    Variant {
        shear: false,
        ..variant("model 4, averaged, Euler-Bernoulli", FULL, AVG, false, 64)
    },
    Variant {
        shear_geometric: false,
        ..variant(
            "model 4, averaged, linear shear strain",
            FULL,
            AVG,
            false,
            64,
        )
    },
    variant("chord frame, model 1", 0, AVG, true, 64),
    variant("chord frame, model 3, averaged", 2, AVG, true, 128),
    variant("chord frame, model 4, averaged", FULL, AVG, true, 256),
    variant(
        "chord frame, model 4, paper membrane",
        FULL,
        PAPER,
        true,
        64,
    ),
    linear_tension(256),
];

/// The stubby scene's variants.
const STUBBY: [Variant; 6] = [
    variant("chord frame, model 1", 0, AVG, true, 32),
    variant("chord frame, model 3, averaged", 2, AVG, true, 32),
    variant("chord frame, model 4, averaged", FULL, AVG, true, 32),
    linear_tension(32),
    variant("model 4, averaged", FULL, AVG, false, 32),
    Variant {
        shear: false,
        ..variant(
            "chord frame, model 3, averaged, Euler-Bernoulli",
            2,
            AVG,
            true,
            32,
        )
    },
];

fn config(v: &Variant, elements: usize, params: BeamParams, rotation: Rotation) -> NumericConfig {
    NumericConfig {
        elements,
        shear: v.shear,
        geometric_order: v.order,
        membrane: v.membrane,
        shear_geometric: v.shear_geometric,
        corotational: v.corotational,
        linear_tension: v.linear_tension,
        params,
        rotation,
        ..NumericConfig::default()
    }
}

/// The converged reference peak: Reissner rods of 64 and 128 segments of the material law
/// `law`, extrapolated at their second order.
fn reference(
    params: BeamParams,
    law: MaterialLaw,
    rotation: Rotation,
    t_end: f64,
    options: &PeakOptions,
) -> f64 {
    // The whole comparison is against this reference: without it there is no section.
    let peak = |n| {
        spin_up_peak(params, law, rotation.clone(), n, t_end, options)
            .map(|p| p.peak)
            .unwrap_or_else(|e| panic!("the Reissner reference of {n} segments failed: {e}"))
    };
    richardson(peak(64), peak(128), 2.0)
}

struct Study {
    table: Table,
    /// Per variant: `(elements, relative error)` of the runs that succeeded.
    errors: Vec<Vec<(usize, f64)>>,
    failures: Vec<String>,
}

/// A scene of the study: the beam, its manoeuvre, the peak search and the exact peaks.
struct Scene {
    params: BeamParams,
    rotation: Rotation,
    t_end: f64,
    options: PeakOptions,
    /// The exact peak of the law linear in Reissner's strains (the stretch).
    exact: f64,
    /// The exact peak of a St Venant-Kirchhoff material, model 4's law.
    exact_green_lagrange: f64,
}

impl Scene {
    fn new(params: BeamParams, rotation: Rotation, t_end: f64, options: PeakOptions) -> Self {
        let exact = |law| reference(params, law, rotation.clone(), t_end, &options);
        Scene {
            exact: exact(MaterialLaw::Stretch),
            exact_green_lagrange: exact(MaterialLaw::GreenLagrange),
            params,
            rotation,
            t_end,
            options,
        }
    }
}

fn study(
    variants: &[Variant],
    meshes: &[usize],
    scene: &Scene,
    bar: &indicatif::ProgressBar,
) -> Study {
    let Scene {
        params,
        rotation,
        t_end,
        options,
        exact,
        exact_green_lagrange,
    } = scene;
    let (params, t_end, exact) = (*params, *t_end, *exact);
    let mut table = Table::new(&[
        "variant",
        "elements",
        "peak_uy_m",
        "t_peak_s",
        "relative_error",
        "relative_error_st_venant_kirchhoff",
        "seconds",
        "failure",
    ]);
    let mut errors = Vec::new();
    let mut failures = Vec::new();
    for v in variants {
        let mut row = Vec::new();
        for &n in meshes.iter().filter(|&&n| n <= v.finest) {
            let start = Instant::now();
            let outcome = NumericBeam::new(config(v, n, params, rotation.clone()))
                .and_then(|mut beam| peak_tip_uy(&mut beam, t_end, options));
            let seconds = start.elapsed().as_secs_f64();
            match outcome {
                Ok(p) => {
                    let err = p.peak / exact - 1.0;
                    table.push(vec![
                        v.label.into(),
                        n.to_string(),
                        format!("{:.7}", p.peak),
                        format!("{:.4}", p.time),
                        format!("{err:.3e}"),
                        format!("{:.3e}", p.peak / exact_green_lagrange - 1.0),
                        format!("{seconds:.2}"),
                        String::new(),
                    ]);
                    row.push((n, err));
                }
                Err(e) => {
                    let why = crate::common::describe(&e);
                    table.push(vec![
                        v.label.into(),
                        n.to_string(),
                        String::new(),
                        String::new(),
                        String::new(),
                        String::new(),
                        format!("{seconds:.2}"),
                        why.clone(),
                    ]);
                    failures.push(format!("{} at {n} elements: {why}", v.label));
                }
            }
            bar.inc(1);
        }
        errors.push(row);
    }
    Study {
        table,
        errors,
        failures,
    }
}

/// The observed order of convergence from the errors at the three finest of `n, 2n, 4n`.
fn observed_order(row: &[(usize, f64)]) -> Option<f64> {
    let [.., (n1, e1), (n2, e2), (n4, e4)] = row else {
        return None;
    };
    // Only where the differences shrink: a diverging or locked sequence has no order.
    let ratio = (e1 - e2) / (e2 - e4);
    (*n2 == 2 * n1 && *n4 == 2 * n2 && ratio > 1.0).then(|| ratio.log2())
}

/// A markdown table of relative errors in percent, variants by meshes, with the observed order.
fn error_table(variants: &[Variant], meshes: &[usize], errors: &[Vec<(usize, f64)>]) -> String {
    let mut s = String::from("| variant |");
    for n in meshes {
        let _ = write!(s, " {n} |");
    }
    s.push_str(" order |\n|---|");
    s.push_str(&"---|".repeat(meshes.len() + 1));
    s.push('\n');
    for (v, row) in variants.iter().zip(errors) {
        let _ = write!(s, "| {} |", v.label);
        for n in meshes {
            match row.iter().find(|(m, _)| m == n) {
                Some((_, e)) => {
                    let _ = write!(s, " {:+.3} |", 100.0 * e);
                }
                None if *n <= v.finest => s.push_str(" fails |"),
                None => s.push_str(" |"),
            }
        }
        match observed_order(row) {
            Some(p) => {
                let _ = writeln!(s, " {p:.2} |");
            }
            None => s.push_str(" |\n"),
        }
    }
    s
}

flexbeam::beam_system! {
    /// Eight Timoshenko elements, model 4 with the averaged membrane, in the chord frames.
    struct ChordFrame8 {
        elements: 8,
        geometric_order: full,
        membrane: averaged,
        corotational: true,
    }
    /// The same in the floating frame.
    struct Floating8 {
        elements: 8,
        geometric_order: full,
        membrane: averaged,
    }
    /// The chord-frame elements carrying the centrifugal tension's linear variation.
    struct LinearTension8 {
        elements: 8,
        geometric_order: full,
        membrane: averaged,
        corotational: true,
        tension: linear,
    }
}

/// Median solve time over `repeats` and the peak error of `simulate()` with its defaults.
fn default_solve<B: BeamModel + Default>(repeats: usize, exact: f64) -> (f64, f64, Stats) {
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..repeats {
        let mut beam = B::default();
        let start = Instant::now();
        let run = beam.simulate(flexbeam_testkit::scene::span());
        times.push(start.elapsed().as_secs_f64());
        last = Some(run);
    }
    // The headline figure of the section: a failure stops the report rather than print NaN.
    match last {
        Some(Ok(run)) => (
            median(&mut times),
            run.tip().peak_uy().0 / exact - 1.0,
            *run.stats(),
        ),
        Some(Err(e)) => panic!(
            "`simulate()` with its defaults failed on {}: {e}",
            std::any::type_name::<B>()
        ),
        None => panic!("no repeats asked for"),
    }
}

/// The study: CSV, plot and the markdown of the report's section.
pub fn models(dir: &Path, png: bool, quick: bool) -> String {
    let meshes: &[usize] = if quick {
        &[2, 4, 8, 16]
    } else {
        &[2, 4, 8, 16, 32, 64, 128, 256]
    };
    let stubby_meshes: &[usize] = if quick { &[4, 8] } else { &[4, 8, 16, 32] };
    let options = PeakOptions {
        rtol: 1e-7,
        atol: 1e-10,
        max_steps: 20_000,
        ..PeakOptions::default()
    };
    let runs = |vs: &[Variant], ms: &[usize]| -> u64 {
        vs.iter()
            .map(|v| ms.iter().filter(|&&n| n <= v.finest).count() as u64)
            .sum()
    };
    let bar = crate::sections::progress(
        (runs(&BENCHMARK, meshes) + runs(&STUBBY, stubby_meshes)) as usize,
        "models",
    );

    let params = BeamParams::default();
    let rotation = flexbeam_testkit::scene::rotation();
    let benchmark = Scene::new(params, rotation, BENCHMARK_T_END, options);
    let exact = benchmark.exact;
    let bench = study(&BENCHMARK, meshes, &benchmark, &bar);
    write(&dir.join("models.csv"), &bench.table.csv());

    let stubby = stubby_params();
    let (stubby_rotation, stubby_end) = similar_spin_up(&stubby);
    let stubby_options = PeakOptions {
        output_step: stubby_end / 1500.0,
        ..options
    };
    let stubby_scene = Scene::new(stubby, stubby_rotation, stubby_end, stubby_options);
    let stubby_exact = stubby_scene.exact;
    let st = study(&STUBBY, stubby_meshes, &stubby_scene, &bar);
    write(&dir.join("models_stubby.csv"), &st.table.csv());
    bar.finish_and_clear();

    let curves: Vec<Series> = BENCHMARK
        .iter()
        .zip(&bench.errors)
        .filter(|(_, e)| !e.is_empty())
        .map(|(v, e)| Series {
            name: v.label.into(),
            points: e
                .iter()
                .map(|&(n, x)| (n as f64, x.abs().max(1e-7)))
                .collect(),
        })
        .collect();

    let mut s = String::new();
    let _ = writeln!(
        s,
        "[`models.csv`](models.csv), [`models_stubby.csv`](models_stubby.csv), \
         [`models.svg`](models.svg). Peak |u_y| of the numeric formalism (Radau IIA, rtol {:.0e}, \
         the peak located by a second pass around the largest sample) against the \
         shear-deformable geometrically exact Reissner rod of `flexbeam_testkit::reissner` \
         (64 and 128 segments, Richardson-extrapolated): **{exact:.7} m** on the benchmark, \
         **{stubby_exact:.7} m** on the stubby scene (L = 1 m, 0.1 x 0.2 m section, the spin-up \
         scaled to its bending time). Relative error in percent; Timoshenko elements unless \
         stated. The rod's law is linear in its strains (axial force proportional to the \
         stretch); the same rod of a St Venant-Kirchhoff material, the law of model 4 (energy \
         quadratic in the Green-Lagrange strains), peaks at {:.7} m on the benchmark \
         ({:+.1e}) and at {:.7} m on the stubby scene ({:+.2} %), whose centrifugal load \
         stretches the root by several per cent.\n",
        options.rtol,
        benchmark.exact_green_lagrange,
        benchmark.exact_green_lagrange / exact - 1.0,
        stubby_scene.exact_green_lagrange,
        100.0 * (stubby_scene.exact_green_lagrange / stubby_exact - 1.0),
    );
    let _ = writeln!(
        s,
        "Benchmark:\n\n{}",
        error_table(&BENCHMARK, meshes, &bench.errors)
    );
    let _ = writeln!(
        s,
        "Stubby scene, against the rod of the stretch law:\n\n{}",
        error_table(&STUBBY, stubby_meshes, &st.errors)
    );
    let to_green_lagrange = stubby_exact / stubby_scene.exact_green_lagrange;
    let against_green_lagrange: Vec<Vec<(usize, f64)>> = st
        .errors
        .iter()
        .map(|row| {
            row.iter()
                .map(|&(n, e)| (n, (1.0 + e) * to_green_lagrange - 1.0))
                .collect()
        })
        .collect();
    let _ = writeln!(
        s,
        "Stubby scene, against the rod of the St Venant-Kirchhoff law (model 4's):\n\n{}",
        error_table(&STUBBY, stubby_meshes, &against_green_lagrange)
    );
    s.push_str(
        "(order: the observed order of convergence of the peak from the three finest meshes, \
         where their differences shrink.)\n\n",
    );
    if !bench.failures.is_empty() || !st.failures.is_empty() {
        let all: Vec<String> = bench.failures.iter().chain(&st.failures).cloned().collect();
        let _ = writeln!(s, "Runs that failed: {}.\n", all.join("; "));
    }
    let repeats = if quick { 3 } else { 9 };
    // The build the timings come from, as built, not as the command suggests.
    let profile = if cfg!(debug_assertions) {
        "debug build"
    } else {
        "release build"
    };
    let (tl, el, sl) = default_solve::<LinearTension8>(repeats, exact);
    let (tc, ec, sc) = default_solve::<ChordFrame8>(repeats, exact);
    let (tf, ef, sf) = default_solve::<Floating8>(repeats, exact);
    let _ = writeln!(
        s,
        "`simulate()` with its defaults (rtol 1e-3) on 8 generated elements, model 4 with the \
         averaged membrane (median of {repeats}, {profile}): in the chord frames with the \
         linear tension {:.2} ms, peak error {:+.3} % ({} steps, {} failed); with the mean \
         tension {:.2} ms, {:+.3} % ({} steps, {} failed); in the floating frame {:.2} ms, \
         {:+.3} % ({} steps).\n",
        tl * 1e3,
        100.0 * el,
        sl.steps,
        sl.failed,
        tc * 1e3,
        100.0 * ec,
        sc.steps,
        sc.failed,
        tf * 1e3,
        100.0 * ef,
        sf.steps
    );
    if let Err(e) = line_plot(
        &dir.join("models"),
        "Benchmark: |relative error| of the peak tip deflection",
        "elements",
        "|peak / exact - 1|",
        &curves,
        Axes::LogLog,
        png,
    ) {
        let _ = writeln!(s, "(plot failed: {e})");
    }
    s
}
