//! The report's parts: reference solution, Figure 3, Tables II and IV, error against run time,
//! the stability matrix and the scaling table. Each writes its files and returns a summary that
//! `index.md` quotes.

use std::fmt::Write as _;
use std::path::Path;

use flexbeam::{Method, Run};
use flexbeam_testkit::scene::OUTPUT_STEP;
use indicatif::{ProgressBar, ProgressStyle};

use crate::common::{describe, max_tip_error, secs, write, Scene, Settings, Table};
use crate::plot::{plot, Axes, Panel, Series};

/// Figures the index's reading quotes, filled in by the sections as they run.
#[derive(Default)]
pub struct Findings {
    /// Per model 1, 2, 3: the largest |u_y| and the failure time, if any.
    pub models: [(f64, Option<f64>); 3],
    /// Per DOF: num / symb2 and symb1 / symb2 solve-time ratios.
    pub ratios: Vec<(usize, f64, f64)>,
    /// The fastest symb2 solver at Table III settings and its time.
    pub fastest: Option<(String, f64)>,
    /// symb2 NDF2 solve time of the benchmark.
    pub ndf2_symb2: Option<f64>,
    /// Peak |u_y| at 4 elements, paper and averaged membranes, and the exact value.
    pub convergence: Option<(f64, f64, f64)>,
}

/// A tip history `(t, u_x, u_y)` on the report grid.
pub type Tip = Vec<(f64, f64, f64)>;

pub fn tip_of(run: &Run) -> Tip {
    run.tip().iter().collect()
}

pub fn progress(len: usize, what: &str) -> ProgressBar {
    let bar = ProgressBar::new(len as u64);
    bar.set_style(
        ProgressStyle::with_template("{msg:28} [{bar:40}] {pos}/{len} {elapsed_precise}")
            .expect("valid template")
            .progress_chars("=> "),
    );
    bar.set_message(what.to_string());
    bar
}

/// The tolerances a reference is tried at, tightest first: two decades below the tightest of
/// the error study (rtol 1e-10, atol 1e-13), so that the reference's own error stays well below
/// the errors measured against it.
pub const REFERENCE_TOLERANCES: [(f64, f64); 5] = [
    (1e-12, 1e-15),
    (1e-11, 1e-14),
    (1e-10, 1e-13),
    (1e-9, 1e-12),
    (1e-8, 1e-11),
];

/// The reference of a scene: Radau5 at the tightest of [`REFERENCE_TOLERANCES`] that converges
/// within its step cap, checked against Radau5 one decade looser and against Dopri5 at rtol
/// 1e-10, atol 1e-13 (explicit, another method whose steps the stiffness bounds far below what
/// its tolerance asks, so that its error is small; within twice the Radau5 cap); `None` when
/// no tolerance converges.
pub struct Reference {
    pub tip: Tip,
    pub rtol: f64,
    pub atol: f64,
    /// The largest tip difference of the Dopri5 check, or why it has none.
    pub check_difference: Result<f64, String>,
    pub self_difference: f64,
    pub steps: usize,
    pub seconds: f64,
    /// The step cap of the reference and of its checks.
    pub step_cap: usize,
}

pub fn reference(scene: &Scene) -> Option<Reference> {
    for (rtol, atol) in REFERENCE_TOLERANCES {
        // Below the round-off floor Radau5 takes ever smaller steps without converging; a step
        // cap makes such a tolerance fail fast so the next, looser one is tried.
        let settings = Settings {
            method: Method::Radau5,
            rtol,
            atol,
            max_order: 5,
            max_steps: scene.step_cap(100_000),
        };
        let (res, seconds) = scene.timed(settings, 1, 0.0);
        let Ok(run) = res else { continue };
        // Checks: Radau5 itself one decade looser, and a second method, Dopri5 (on the finer
        // meshes its stability-bounded steps exceed the cap, and the check says so).
        let step_cap = scene.step_cap(100_000);
        let difference = |settings: Settings| {
            scene
                .run(settings)
                .map(|c| max_tip_error(&c, &tip_of(&run)))
                .map_err(|e| describe(&e))
        };
        let check_difference = difference(Settings {
            method: Method::Dopri5,
            rtol: 1e-10,
            atol: 1e-13,
            max_steps: 2 * step_cap,
            ..settings
        });
        let self_difference = difference(Settings {
            rtol: rtol * 10.0,
            atol: atol * 10.0,
            max_steps: step_cap,
            ..settings
        })
        .unwrap_or(f64::NAN);
        return Some(Reference {
            tip: tip_of(&run),
            rtol,
            atol,
            check_difference,
            self_difference,
            steps: run.stats().steps,
            seconds,
            step_cap,
        });
    }
    None
}

/// Runs a scene; on failure, reruns up to just before the failure so the history up to there is
/// kept. Returns the history and the error text, if any.
pub fn run_until_failure(scene: &Scene, settings: Settings) -> (Tip, Option<(f64, String)>) {
    match scene.run(settings) {
        Ok(run) => (tip_of(&run), None),
        Err(e) => {
            let t_fail = e.time().unwrap_or(0.0);
            let text = describe(&e);
            let cut = ((t_fail / OUTPUT_STEP).floor() - 1.0) * OUTPUT_STEP;
            // The rerun's history, or if that fails too the failed run's own up to the cut
            // (its last points may be the breakdown itself); empty when the failure comes
            // within the first output steps.
            let partial = if cut > 0.0 {
                scene
                    .run_to(settings, cut)
                    .map(|r| tip_of(&r))
                    .unwrap_or_else(|_| {
                        e.partial_run()
                            .map(|r| tip_of(r).into_iter().filter(|p| p.0 <= cut).collect())
                            .unwrap_or_default()
                    })
            } else {
                Vec::new()
            };
            (partial, Some((t_fail, text)))
        }
    }
}

/// Paper Figure 3: tip u_x and u_y of models 1, 2, 3 (4 elements, NDF, Table III).
pub fn figure3(
    dir: &Path,
    png: bool,
    models: [&Scene; 3],
    reference: &Reference,
    findings: &mut Findings,
) -> String {
    let settings = Settings::table3(Method::Ndf);
    let grid: Vec<f64> = reference.tip.iter().map(|p| p.0).collect();
    let mut histories = Vec::new();
    let mut summary = String::new();
    for (i, scene) in models.iter().enumerate() {
        let (tip, failure) = run_until_failure(scene, settings);
        // No history, no peak (NaN, said so below), rather than a peak of 0.
        let peak = if tip.is_empty() {
            f64::NAN
        } else {
            tip.iter().map(|p| p.2.abs()).fold(0.0, f64::max)
        };
        findings.models[i] = (peak, failure.as_ref().map(|f| f.0));
        let _ = match &failure {
            Some((t, why)) if peak.is_nan() => writeln!(
                summary,
                "- model {}: failed at t = {t:.2} s ({why}), with no output before that",
                i + 1
            ),
            Some((t, why)) => writeln!(
                summary,
                "- model {}: failed at t = {t:.2} s ({why}); largest |u_y| before that {peak:.3e} m",
                i + 1
            ),
            None => writeln!(
                summary,
                "- model {}: completed; largest |u_y| = {peak:.4} m, final u_x = {:.4e} m",
                i + 1,
                tip.last().map(|p| p.1).unwrap_or(f64::NAN)
            ),
        };
        histories.push(tip);
    }
    let mut csv = String::from("t,m1_ux,m1_uy,m2_ux,m2_uy,m3_ux,m3_uy\n");
    for (k, t) in grid.iter().enumerate() {
        let _ = write!(csv, "{t:.2}");
        for h in &histories {
            match h.get(k) {
                Some(&(_, ux, uy)) => {
                    let _ = write!(csv, ",{ux:e},{uy:e}");
                }
                None => csv.push_str(",,"),
            }
        }
        csv.push('\n');
    }
    write(&dir.join("figure3.csv"), &csv);
    let mut ref_csv = String::from("t,ux,uy\n");
    for (t, ux, uy) in &reference.tip {
        let _ = writeln!(ref_csv, "{t:.2},{ux:e},{uy:e}");
    }
    write(&dir.join("reference.csv"), &ref_csv);

    // Model 1 diverges by orders of magnitude: each panel clips the curves at four times model
    // 3's peak of that component, so that model 3 stays readable in both; the legend says
    // where a curve ends and why.
    let peak3 = |pick: fn(&(f64, f64, f64)) -> f64| {
        4.0 * histories[2]
            .iter()
            .map(|p| pick(p).abs())
            .fold(0.0, f64::max)
            .max(1e-6)
    };
    let fates: Vec<Option<f64>> = findings.models.iter().map(|m| m.1).collect();
    let panel = |pick: fn(&(f64, f64, f64)) -> f64| -> Vec<Series> {
        let clip = peak3(pick);
        histories
            .iter()
            .enumerate()
            .map(|(i, h)| {
                let points: Vec<(f64, f64)> = h
                    .iter()
                    .take_while(|p| pick(p).abs() <= clip)
                    .map(|p| (p.0, pick(p)))
                    .collect();
                let clipped = points.len() < h.len();
                let name = match fates[i] {
                    Some(t) => format!("model {} (fails at {t:.2} s)", i + 1),
                    None if clipped => format!(
                        "model {} (leaves the plot at {:.1} s)",
                        i + 1,
                        points.last().map_or(0.0, |p| p.0)
                    ),
                    None => format!("model {}", i + 1),
                };
                Series { name, points }
            })
            .collect()
    };
    let (uy, ux) = (panel(|p| p.2), panel(|p| p.1));
    if let Err(e) = plot(
        &dir.join("figure3"),
        &[
            Panel {
                title: "Figure 3: tip u_y, floating frame (4 elements, NDF, Table III)",
                xlabel: "t (s)",
                ylabel: "u_y (m)",
                series: &uy,
                axes: Axes::Linear,
            },
            Panel {
                title: "Tip u_x, floating frame (axes clipped at 4x model 3's peak)",
                xlabel: "t (s)",
                ylabel: "u_x (m)",
                series: &ux,
                axes: Axes::Linear,
            },
        ],
        png,
    ) {
        let _ = writeln!(summary, "- (plot failed: {e})");
    }
    summary
}

fn stat_cells(run: &Run) -> Vec<String> {
    let s = run.stats();
    [s.steps, s.failed, s.fevals, s.jacobians, s.lus, s.solves]
        .iter()
        .map(|v| v.to_string())
        .collect()
}

/// One row of a per-run table: outcome, statistics, time.
fn run_row(label: Vec<String>, res: &Result<Run, flexbeam::Error>, seconds: f64) -> Vec<String> {
    let mut row = label;
    match res {
        Ok(run) => {
            row.push("ok".into());
            row.extend(stat_cells(run));
        }
        Err(e) => {
            row.push(describe(e));
            let s = e.stats().copied().unwrap_or_default();
            row.extend(
                [s.steps, s.failed, s.fevals, s.jacobians, s.lus, s.solves]
                    .iter()
                    .map(|v| v.to_string()),
            );
        }
    }
    row.push(format!("{seconds:.6}"));
    row
}

/// The time Table II's repeats of one formalism may take together (s); past it the median is
/// of fewer runs.
const TABLE2_REPEATS_S: f64 = 30.0;

/// Paper Table II: num, symb1, symb2 at 18 and 48 DOF; `derivation` is the symbolic stage's
/// measured time per system (None for num).
pub fn table2(
    dir: &Path,
    cases: &[(&str, usize, &Scene, Option<f64>)],
    repeats: usize,
    findings: &mut Findings,
) -> String {
    let mut t = Table::new(&[
        "formalism",
        "dof",
        "derivation_s",
        "outcome",
        "steps",
        "failed",
        "fevals",
        "jacobians",
        "lus",
        "solves",
        "solve_s",
    ]);
    let bar = progress(cases.len(), "Table II");
    let mut times = Vec::new();
    for (formalism, dof, scene, derivation) in cases {
        let (res, seconds) = scene.timed(Settings::table3(Method::Ndf), repeats, TABLE2_REPEATS_S);
        let mut row = run_row(
            vec![
                formalism.to_string(),
                dof.to_string(),
                derivation
                    .map(|d| format!("{d:.4}"))
                    .unwrap_or_else(|| "-".into()),
            ],
            &res,
            seconds,
        );
        row.truncate(row.len());
        t.push(row);
        // A failed run's time (it stopped early) is no solve time to compare.
        if res.is_ok() {
            times.push((formalism.to_string(), *dof, seconds));
        }
        bar.inc(1);
    }
    bar.finish_and_clear();
    write(&dir.join("table2.csv"), &t.csv());
    let mut md =
        String::from("# Table II: num, symb1, symb2 (model 3, NDF, rtol 1e-3, atol 1e-6)\n\n");
    md.push_str(&t.markdown());
    let _ = write!(
        md,
        "\nSolve-time ratios num : symb1 : symb2 (the median of {repeats} run{} in this process, \
         fewer where the runs passed {TABLE2_REPEATS_S} s):\n\n",
        if repeats == 1 { "" } else { "s" }
    );
    let mut summary = String::new();
    for (dof, paper) in [(18, "71.4 : 3 : 1"), (48, "2377.3 : 2.3 : 1")] {
        let get = |f: &str| {
            times
                .iter()
                .find(|(n, d, _)| n == f && *d == dof)
                .map(|x| x.2)
        };
        if let (Some(num), Some(s1), Some(s2)) = (get("num"), get("symb1"), get("symb2")) {
            let line = format!(
                "- {dof} DOF: {:.1} : {:.1} : 1 here, {paper} in the paper\n",
                num / s2,
                s1 / s2
            );
            md.push_str(&line);
            summary.push_str(&line);
            findings.ratios.push((dof, num / s2, s1 / s2));
        } else {
            let line = format!("- {dof} DOF: no ratio, a run failed (see the table)\n");
            md.push_str(&line);
            summary.push_str(&line);
        }
    }
    write(&dir.join("table2.md"), &md);
    summary
}

/// Paper Table IV: the solvers with Table III parameters, for each formalism given.
pub fn table4(
    dir: &Path,
    formalisms: &[(&str, &Scene)],
    repeats: usize,
    findings: &mut Findings,
) -> String {
    let methods = [
        (Method::Bdf, 2),
        (Method::Ndf, 2),
        (Method::Trapezoidal, 2),
        (Method::TrBdf2, 2),
        (Method::Radau5, 5),
        (Method::Dopri5, 5),
    ];
    let mut t = Table::new(&[
        "formalism",
        "solver",
        "outcome",
        "steps",
        "failed",
        "fevals",
        "jacobians",
        "lus",
        "solves",
        // The median wall time of the solve (the paper's column is CPU time).
        "solve_s",
    ]);
    let bar = progress(methods.len() * formalisms.len(), "Table IV");
    let mut best: Option<(String, f64)> = None;
    for (name, scene) in formalisms {
        for (method, max_order) in methods {
            let settings = Settings {
                max_order,
                ..Settings::table3(method)
            };
            let (res, seconds) = scene.timed(settings, repeats, 20.0);
            if res.is_ok() && *name == "symb2" && best.as_ref().is_none_or(|b| seconds < b.1) {
                best = Some((settings.label(), seconds));
            }
            if res.is_ok() && *name == "symb2" && method == Method::Ndf {
                findings.ndf2_symb2 = Some(seconds);
            }
            t.push(run_row(
                vec![name.to_string(), settings.label()],
                &res,
                seconds,
            ));
            bar.inc(1);
        }
    }
    bar.finish_and_clear();
    write(&dir.join("table4.csv"), &t.csv());
    let mut md = String::from(
        "# Table IV: solvers on the benchmark (4 elements, model 3, rtol 1e-3, atol 1e-6, BDF/NDF order <= 2)\n\n",
    );
    md.push_str(&t.markdown());
    md.push_str(
        "\nThe paper's Table IV (MATLAB 5.3, num formalism): BDF 911 steps / 383 failed / 6080 f-evals / \
         146 Jacobians / 584 LUs / 2429 solves; NDF 757 / 328 / 5841 / 149 / 496 / 2115; \
         ode23t 1864 / 259 / 5173 / 50 / 835 / 3922; ode23tb 706 / 512 / 10547 / 272 / 800 / 4460.\n",
    );
    write(&dir.join("table4.md"), &md);
    findings.fastest = best.clone();
    match best {
        Some((label, s)) => format!(
            "- fastest solver with symb2 at Table III settings: {label} ({})\n",
            secs(s)
        ),
        None => String::new(),
    }
}

/// The solver line-up of the error-against-run-time study.
pub fn work_precision_solvers() -> Vec<(Method, usize)> {
    vec![
        (Method::Ndf, 2),
        (Method::Ndf, 5),
        (Method::Bdf, 2),
        (Method::Bdf, 5),
        (Method::Trapezoidal, 2),
        (Method::TrBdf2, 2),
        (Method::Radau5, 5),
        (Method::Dopri5, 5),
    ]
}

/// A run of the error-against-run-time sweep longer than this ends its solver's sweep.
const RUN_BUDGET_S: f64 = 2.0;

/// The time the repeats of one work-precision point may take together (s); past it the
/// median is of fewer runs.
const POINT_REPEATS_S: f64 = 5.0;

/// Error against run time: every solver over rtol 1e-2 ... 1e-10 (atol = 1e-3 rtol).
pub fn work_precision(
    dir: &Path,
    png: bool,
    cases: &[(usize, &Scene, &Reference)],
    repeats: usize,
) -> String {
    let rtols: Vec<f64> = (2..=10).map(|k| 10f64.powi(-k)).collect();
    let solvers = work_precision_solvers();
    let mut t = Table::new(&[
        "elements",
        "solver",
        "rtol",
        "atol",
        "outcome",
        "error_m",
        "at_reference_floor",
        "seconds",
        "steps",
        "failed",
        "fevals",
        "jacobians",
        "lus",
        "solves",
    ]);
    // MATLAB's statistics of a run, as table cells.
    let counts = |s: &flexbeam::Stats| {
        [s.steps, s.failed, s.fevals, s.jacobians, s.lus, s.solves].map(|c| c.to_string())
    };
    let bar = progress(
        cases.len() * solvers.len() * rtols.len(),
        "error against run time",
    );
    let mut series = Vec::new();
    let mut summary = String::new();
    let mut skipped: Vec<String> = Vec::new();
    for (elements, scene, reference) in cases {
        // Errors below what Radau5 one decade looser differs from the reference by are within
        // ten times the reference's own error (about a tenth of that difference): flagged.
        let floor = reference.self_difference;
        if floor.is_finite() {
            let _ = writeln!(
                summary,
                "- {elements} elements: the reference (Radau5, rtol {:e}) differs from Radau5 \
                 one decade looser by {floor:.2e} m; errors below that are flagged in \
                 `at_reference_floor` (within about ten times the reference's own error)",
                reference.rtol
            );
        } else {
            let _ = writeln!(
                summary,
                "- {elements} elements: no floor of the reference (Radau5 one decade looser \
                 failed); `at_reference_floor` left empty"
            );
        }
        let mut best_at_1e3: Option<(String, f64, f64)> = None;
        let mut panel = Vec::new();
        for &(method, max_order) in &solvers {
            let mut pts = Vec::new();
            // A sweep goes from loose to tight: once a run costs more than the budget or fails,
            // the tighter ones would cost more still, so they are recorded as skipped.
            let mut stopped: Option<String> = None;
            for &rtol in &rtols {
                let settings = Settings {
                    method,
                    rtol,
                    atol: 1e-3 * rtol,
                    max_order,
                    max_steps: scene.step_cap(200_000),
                };
                bar.inc(1);
                if let Some(why) = &stopped {
                    let mut row = vec![
                        elements.to_string(),
                        settings.label(),
                        format!("{rtol:e}"),
                        format!("{:e}", 1e-3 * rtol),
                        "not run".to_string(),
                    ];
                    row.extend(std::iter::repeat_n(String::new(), 9));
                    t.push(row);
                    skipped.push(format!(
                        "{} ({} el.) at rtol {rtol:e}: {why}",
                        settings.label(),
                        elements
                    ));
                    continue;
                }
                let (res, seconds) = scene.timed(settings, repeats, POINT_REPEATS_S);
                if seconds > RUN_BUDGET_S {
                    stopped = Some(format!("rtol {rtol:e} took {seconds:.1} s"));
                }
                let run = match res {
                    Ok(run) => run,
                    Err(e) => {
                        let why = describe(&e);
                        if stopped.is_none() {
                            stopped = Some(format!("failed at rtol {rtol:e}: {why}"));
                        }
                        let mut row = vec![
                            elements.to_string(),
                            settings.label(),
                            format!("{rtol:e}"),
                            format!("{:e}", 1e-3 * rtol),
                            format!("failed: {why}"),
                            String::new(),
                            String::new(),
                            format!("{seconds:.6}"),
                        ];
                        match e.stats() {
                            Some(s) => row.extend(counts(s)),
                            None => row.extend(std::iter::repeat_n(String::new(), 6)),
                        }
                        t.push(row);
                        continue;
                    }
                };
                let err = max_tip_error(&run, &reference.tip);
                let mut row = vec![
                    elements.to_string(),
                    settings.label(),
                    format!("{rtol:e}"),
                    format!("{:e}", 1e-3 * rtol),
                    "ok".to_string(),
                    format!("{err:e}"),
                    if floor.is_finite() {
                        (err < floor).to_string()
                    } else {
                        String::new()
                    },
                    format!("{seconds:.6}"),
                ];
                row.extend(counts(run.stats()));
                t.push(row);
                if rtol == 1e-3 && best_at_1e3.as_ref().is_none_or(|b| seconds < b.2) {
                    best_at_1e3 = Some((settings.label(), err, seconds));
                }
                pts.push((seconds, err));
            }
            panel.push(Series {
                name: Settings {
                    method,
                    max_order,
                    ..Settings::table3(method)
                }
                .label(),
                points: pts,
            });
        }
        series.push((*elements, panel));
        if let Some((label, err, s)) = best_at_1e3 {
            let _ = writeln!(
                summary,
                "- {elements} elements, rtol 1e-3: fastest {label} ({}, tip error {err:.2e} m)",
                secs(s)
            );
        }
    }
    bar.finish_and_clear();
    if !skipped.is_empty() {
        let _ = writeln!(
            summary,
            "- not run (a looser tolerance of the same solver already took over {RUN_BUDGET_S} s or failed): {}",
            skipped.join("; ")
        );
    }
    write(&dir.join("work_precision.csv"), &t.csv());
    let titles: Vec<String> = series
        .iter()
        .map(|(n, _)| format!("Error against run time, model 3, {n} elements"))
        .collect();
    let panels: Vec<Panel> = series
        .iter()
        .zip(&titles)
        .map(|((_, s), title)| Panel {
            title,
            xlabel: "solve time (s)",
            ylabel: "max |tip u_y - reference| (m)",
            series: s,
            axes: Axes::LogLog,
        })
        .collect();
    let _ = writeln!(
        summary,
        "- Times: the median of {repeats} run{} of each point (fewer where the runs pass \
         {POINT_REPEATS_S} s).",
        if repeats == 1 { "" } else { "s" }
    );
    if let Err(e) = plot(&dir.join("work_precision"), &panels, png) {
        let _ = writeln!(summary, "- (plot failed: {e})");
    }
    summary
}

/// The Jacobi integral of a state.
pub type JacobiIntegral = dyn Fn(&[f64]) -> f64;

/// Row of the stability matrix for one scene.
pub struct StabilityScene<'a> {
    pub scene: &'a Scene,
    pub description: &'a str,
    pub rtol: f64,
    pub atol: f64,
    pub stiffness_ratio: f64,
    /// The Jacobi integral of a state, for scenes at constant spin (conservative).
    pub jacobi: Option<&'a JacobiIntegral>,
}

/// Scenes x solvers: outcome, steps, f-evals, tip error against the scene's reference, Jacobi
/// drift.
pub fn stability(dir: &Path, scenes: &[StabilityScene]) -> String {
    let solvers = [
        (Method::Ndf, 2),
        (Method::Ndf, 5),
        (Method::Bdf, 5),
        (Method::Trapezoidal, 2),
        (Method::TrBdf2, 2),
        (Method::Radau5, 5),
        (Method::Dopri5, 5),
    ];
    let mut t = Table::new(&[
        "scene",
        "stiffness_ratio",
        "solver",
        "rtol",
        "outcome",
        "steps",
        "fevals",
        "max_tip_error_m",
        "jacobi_drift",
        "seconds",
    ]);
    let bar = progress(scenes.len() * (solvers.len() + 1), "stability matrix");
    let mut failures = String::new();
    for sc in scenes {
        let reference = reference(sc.scene);
        if reference.is_none() {
            let _ = writeln!(
                failures,
                "- {}: no reference: Radau5 did not converge within {} steps at any rtol from {:e} to {:e}",
                sc.scene.name,
                sc.scene.step_cap(100_000),
                REFERENCE_TOLERANCES[0].0,
                REFERENCE_TOLERANCES[REFERENCE_TOLERANCES.len() - 1].0
            );
        }
        bar.inc(1);
        for (method, max_order) in solvers {
            let settings = Settings {
                method,
                rtol: sc.rtol,
                atol: sc.atol,
                max_order,
                // An explicit method on these stiff scenes fails by the cap; a lower cap for it
                // keeps the matrix affordable.
                max_steps: sc.scene.step_cap(if method == Method::Dopri5 {
                    100_000
                } else {
                    300_000
                }),
            };
            let (res, seconds) = sc.scene.timed(settings, 1, 0.0);
            bar.inc(1);
            let mut row = vec![
                sc.scene.name.clone(),
                format!("{:.3e}", sc.stiffness_ratio),
                settings.label(),
                format!("{:e}", sc.rtol),
            ];
            match &res {
                Ok(run) => {
                    let err = reference
                        .as_ref()
                        .map(|r| max_tip_error(run, &r.tip))
                        .unwrap_or(f64::NAN);
                    // Against the energy of the motion, `h` less that of the undeformed beam
                    // at rest in the frame: nearly all of `h` is the rigid beam's centrifugal
                    // potential (-7.2e3 J at 6 rad/s), which carries no integration error and
                    // made a drift of half the vibration's energy read as 2e-9.
                    let drift = sc.jacobi.map(|j| {
                        let states = run.states();
                        let h0 = j(&states[0]);
                        let rest = j(&vec![0.0; states[0].len()]);
                        let scale = states
                            .iter()
                            .map(|y| (j(y) - rest).abs())
                            .fold(0.0, f64::max)
                            .max(1e-300);
                        states.iter().map(|y| (j(y) - h0).abs()).fold(0.0, f64::max) / scale
                    });
                    row.extend([
                        "ok".to_string(),
                        run.stats().steps.to_string(),
                        run.stats().fevals.to_string(),
                        format!("{err:.3e}"),
                        drift.map(|d| format!("{d:.3e}")).unwrap_or_default(),
                    ]);
                }
                Err(e) => {
                    let s = e.stats().copied().unwrap_or_default();
                    let _ = writeln!(
                        failures,
                        "- {} / {}: {}",
                        sc.scene.name,
                        settings.label(),
                        describe(e)
                    );
                    row.extend([
                        describe(e),
                        s.steps.to_string(),
                        s.fevals.to_string(),
                        String::new(),
                        String::new(),
                    ]);
                }
            }
            row.push(format!("{seconds:.4}"));
            t.push(row);
        }
    }
    bar.finish_and_clear();
    write(&dir.join("stability.csv"), &t.csv());
    let mut md = String::from("# Stability matrix\n\nScenes:\n\n");
    for sc in scenes {
        let _ = writeln!(
            md,
            "- `{}`: {} (rtol {:e}, atol {:e})",
            sc.scene.name, sc.description, sc.rtol, sc.atol
        );
    }
    md.push_str("\nThe stiffness ratio is the largest over the smallest eigenvalue modulus of the linearisation at the scene's final rate. The Jacobi-integral drift (constant-spin scenes) is max |h(t) - h(0)| / max |h(t) - h_0|, `h_0` the integral of the undeformed beam at rest in the frame: the drift against the energy of the motion (the rigid beam's centrifugal potential, nearly all of `h`, carries no integration error). Step caps: 300,000 (100,000 for Dopri5) for 4 elements over 15.2 s, scaled inversely with elements and in proportion to the span (at most 4x), and at least 10,000.\n\n");
    md.push_str(&t.markdown());
    if !failures.is_empty() {
        md.push_str("\nFailures:\n\n");
        md.push_str(&failures);
        md.push_str(
            "\nWhy: Dopri5 is explicit, so its stable step is bounded by the highest frequency of \
             the mesh (axial and, for Timoshenko elements, shear modes up to about 1e5 rad/s), \
             whatever the accuracy asked for: it reaches its cap. Where the implicit methods fail \
             on model 3 with 64 Timoshenko elements (listed above), the beam itself breaks down \
             (the shear geometric term U_nl12 makes its energy unbounded below once the mesh \
             resolves the foreshortening; see the convergence section of index.md). A trapezoidal rule that \
             crawls on a long run is the price of its lack of L-stability: it does not damp the \
             stiff axial and shear components that round-off and step changes feed, so they \
             persist and its error estimate shrinks the step until it resolves them.\n",
        );
    }
    write(&dir.join("stability.md"), &md);
    failures
}

/// Scaling with elements: DOF, derivation time, solve time, steps, time per step.
pub fn scaling(dir: &Path, cases: &[(usize, &Scene, Option<f64>)], method: Method) -> String {
    let mut t = Table::new(&[
        "elements",
        "dof",
        "derivation_s",
        "solver",
        "outcome",
        "solve_s",
        "steps",
        "s_per_step",
    ]);
    let bar = progress(cases.len(), "scaling");
    let mut pts = Vec::new();
    for (elements, scene, derivation) in cases {
        let settings = Settings::table3(method);
        let (res, seconds) = scene.timed(settings, 3, 20.0);
        bar.inc(1);
        let (outcome, steps) = match &res {
            Ok(r) => ("ok".to_string(), r.stats().steps),
            Err(e) => (describe(e), e.stats().map(|s| s.steps).unwrap_or(0)),
        };
        if res.is_ok() {
            pts.push((3.0 * *elements as f64, seconds / steps.max(1) as f64));
        }
        t.push(vec![
            elements.to_string(),
            (3 * elements).to_string(),
            derivation.map(|d| format!("{d:.4}")).unwrap_or_default(),
            settings.label(),
            outcome,
            format!("{seconds:.6}"),
            steps.to_string(),
            format!("{:.3e}", seconds / steps.max(1) as f64),
        ]);
    }
    bar.finish_and_clear();
    write(&dir.join("scaling.csv"), &t.csv());
    // Growth exponents of the time per step with DOF: between neighbouring points, and the
    // least-squares slope in log-log over all points from the second on (the first is
    // dominated by fixed costs per step).
    if pts.len() >= 3 {
        let logs: Vec<(f64, f64)> = pts[1..].iter().map(|&(d, s)| (d.ln(), s.ln())).collect();
        let n = logs.len() as f64;
        let (mx, my) = (
            logs.iter().map(|p| p.0).sum::<f64>() / n,
            logs.iter().map(|p| p.1).sum::<f64>() / n,
        );
        let slope = logs.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>()
            / logs.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>();
        // Each interval named by its sizes: a size that failed leaves no point, and the
        // interval then spans it.
        let steps: Vec<String> = pts
            .windows(2)
            .map(|w| {
                format!(
                    "{}-{}: {:.2}",
                    w[0].0,
                    w[1].0,
                    (w[1].1 / w[0].1).ln() / (w[1].0 / w[0].0).ln()
                )
            })
            .collect();
        format!(
            "- time per step grows as DOF^{slope:.2} from {} to {} DOF (least squares over the \
             sizes that ran, the smallest, dominated by fixed costs per step, left out; by \
             interval, DOF: {}) ({})\n",
            pts[1].0,
            pts[pts.len() - 1].0,
            steps.join(", "),
            Settings::table3(method).label()
        )
    } else {
        String::new()
    }
}
