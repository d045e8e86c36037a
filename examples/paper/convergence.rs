//! Convergence of model 3's peak tip deflection with elements, for the paper's membrane strain
//! and the locking-free averaged one, against the geometrically exact elastica of
//! [`crate::exact`], extrapolated in its segment count.

use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

use flexbeam::numeric::modal::modes;
use flexbeam::numeric::{Membrane, NumericBeam, NumericConfig};
use flexbeam::{BeamModel, BeamParams, Method, Simulate};
use flexbeam_testkit::reissner::{observed_order, richardson};
use flexbeam_testkit::scene;

use crate::common::{write, Table};
use crate::exact::Elastica;
use crate::plot::{line_plot, Axes, Series};

/// Largest over smallest modulus of the eigenvalues of the linearisation about the centrifugal
/// equilibrium at rate `omega` (Coriolis left out: eigenvalues `±i w_k`).
pub fn stiffness_ratio(beam: &NumericBeam, omega: f64) -> f64 {
    match modes(beam, omega) {
        Ok(m) => {
            let w: Vec<f64> = m.iter().map(|m| m.frequency.abs()).collect();
            let max = w.iter().copied().fold(0.0, f64::max);
            let min = w.iter().copied().fold(f64::INFINITY, f64::min);
            max / min
        }
        Err(_) => f64::NAN,
    }
}

const OUTPUT_DT: f64 = 0.01;

/// Peak |u_y|, its time, and the solve time of one model over the benchmark (Radau5, output
/// every 0.01 s, at most 5,000 steps).
fn peak<B: BeamModel>(model: &mut B, rtol: f64) -> Result<(f64, f64, f64), flexbeam::Error> {
    let t0 = Instant::now();
    let run = model
        .simulator()
        .solver(Method::Radau5)
        .rtol(rtol)
        .atol(rtol * 1e-3)
        // Radau5 needs a few hundred steps here; a model that breaks down would otherwise
        // crawl on to the default cap.
        .max_steps(5_000)
        .output_step(OUTPUT_DT)
        .run(scene::span())?;
    let seconds = t0.elapsed().as_secs_f64();
    let (p, t) = run.tip().peak_uy();
    Ok((p, t, seconds))
}

/// Peak deflection of the numeric formalism for one mesh, shear setting and membrane form.
fn ffrf_peak(
    elements: usize,
    shear: bool,
    membrane: Membrane,
    shear_geometric: bool,
) -> Result<(f64, f64, f64), flexbeam::Error> {
    let mut beam = NumericBeam::new(NumericConfig {
        elements,
        shear,
        membrane,
        shear_geometric,
        ..NumericConfig::default()
    })?;
    peak(&mut beam, 1e-6)
}

fn membrane_name(m: Membrane) -> &'static str {
    match m {
        Membrane::Paper => "paper",
        Membrane::Averaged => "averaged",
    }
}

/// The convergence study. The main table uses Euler-Bernoulli elements: the elastica reference
/// is shear-rigid, and shear is negligible for this slender beam (the whole beam's shear parameter
/// 12 EI / (kappa G A L^2) is 1.9e-4; the Reissner reference of `flexbeam-testkit` puts shear's
/// share of the peak at 4.1e-5 m).
/// Timoshenko elements, with the shear geometric term kept and left out, are run beside it into
/// `convergence_timoshenko.csv`, because model 3 with
/// the shear geometric term breaks down on fine meshes (see the summary).
pub fn convergence(
    dir: &Path,
    png: bool,
    quick: bool,
    findings: &mut crate::sections::Findings,
) -> String {
    let elements: &[usize] = if quick {
        &[2, 4, 8, 16]
    } else {
        &[2, 4, 6, 8, 16, 32, 64]
    };
    let segments: &[usize] = if quick { &[16, 32, 64] } else { &[32, 64, 128] };
    let mut t = Table::new(&[
        "elements",
        "membrane",
        "peak_uy_m",
        "t_peak_s",
        "seconds",
        "failure",
    ]);
    let bar = crate::sections::progress(2 * elements.len() + segments.len(), "convergence");
    let mut curves: Vec<Series> = Vec::new();
    let mut peaks: Vec<(Membrane, usize, f64)> = Vec::new();
    let mut timoshenko_failures: Vec<String> = Vec::new();
    let mut timoshenko = Table::new(&[
        "elements",
        "membrane",
        "shear_geometric_term",
        "peak_uy_m",
        "t_peak_s",
        "seconds",
        "failure",
    ]);
    let mut without_nl12: Vec<String> = Vec::new();
    for membrane in [Membrane::Paper, Membrane::Averaged] {
        let name = membrane_name(membrane);
        let mut pts = Vec::new();
        for &n in elements {
            match ffrf_peak(n, false, membrane, true) {
                Ok((p, tp, s)) => {
                    t.push(vec![
                        n.to_string(),
                        name.into(),
                        format!("{p:.6}"),
                        format!("{tp:.2}"),
                        format!("{s:.3}"),
                        String::new(),
                    ]);
                    pts.push((n as f64, p));
                    peaks.push((membrane, n, p));
                }
                Err(e) => t.push(vec![
                    n.to_string(),
                    name.into(),
                    String::new(),
                    String::new(),
                    String::new(),
                    crate::common::describe(&e),
                ]),
            }
            for shear_geometric in [true, false] {
                let label = if shear_geometric { "kept" } else { "left out" };
                match ffrf_peak(n, true, membrane, shear_geometric) {
                    Ok((p, tp, s)) => {
                        timoshenko.push(vec![
                            n.to_string(),
                            name.into(),
                            label.into(),
                            format!("{p:.6}"),
                            format!("{tp:.2}"),
                            format!("{s:.3}"),
                            String::new(),
                        ]);
                        if !shear_geometric && n >= 16 {
                            without_nl12.push(format!("{name} {n} el. {p:.4} m"));
                        }
                    }
                    Err(e) => {
                        timoshenko.push(vec![
                            n.to_string(),
                            name.into(),
                            label.into(),
                            String::new(),
                            String::new(),
                            String::new(),
                            crate::common::describe(&e),
                        ]);
                        let what = format!("{name} {n} el.: {}", crate::common::describe(&e));
                        if shear_geometric {
                            timoshenko_failures.push(what);
                        } else {
                            without_nl12.push(what);
                        }
                    }
                }
            }
            bar.inc(1);
        }
        curves.push(Series {
            name: format!("model 3 (Euler-Bernoulli), {name} membrane"),
            points: pts,
        });
    }
    write(&dir.join("convergence_timoshenko.csv"), &timoshenko.csv());
    // The geometrically exact reference at increasing resolution, Richardson-extrapolated.
    let mut exact = Vec::new();
    for &n in segments {
        let mut chain = Elastica::new(BeamParams::default(), scene::rotation(), n);
        match peak(&mut chain, 1e-6) {
            Ok((p, tp, s)) => {
                t.push(vec![
                    n.to_string(),
                    "exact".into(),
                    format!("{p:.6}"),
                    format!("{tp:.2}"),
                    format!("{s:.3}"),
                    String::new(),
                ]);
                exact.push((n, p));
            }
            Err(e) => t.push(vec![
                n.to_string(),
                "exact".into(),
                String::new(),
                String::new(),
                String::new(),
                crate::common::describe(&e),
            ]),
        }
        bar.inc(1);
    }
    bar.finish_and_clear();
    write(&dir.join("convergence.csv"), &t.csv());

    let mut summary = String::from(
        "Main table: Euler-Bernoulli elements (the elastica is shear-rigid; shear is negligible \
         for this slender beam). Timoshenko elements: [`convergence_timoshenko.csv`](convergence_timoshenko.csv).\n\n",
    );
    if !timoshenko_failures.is_empty() {
        let _ = writeln!(
            summary,
            "- Timoshenko model 3 breaks down on fine meshes: {} (the numeric formalism, Radau \
             IIA). It belongs to the model, not to the solver: the cause is the shear geometric term \
             U_nl12 = kG ∫u_x,x [(u_x,y)² + u_x,y u_y,x]: once the mesh can represent the \
             foreshortening, u_x,x turns compressive (about −(u_y,x)²/2) and this term lowers the \
             energy, so the truncated Green strain with shear is not bounded below, as model 2's \
             is not. The same Timoshenko meshes with U_nl12 left out (`shear_geometric: false`) \
             give {}, converging like the Euler-Bernoulli model.",
            timoshenko_failures.join("; "),
            without_nl12.join(", ")
        );
    }
    let exact_peak = match (extrapolate(&exact), exact.last()) {
        (Some((order, extrapolated)), Some((nc, c))) => {
            let _ = writeln!(
                summary,
                "- geometrically exact elastica: peak |u_y| {c:.4} m with {nc} segments; observed \
                 order {order:.2}, Richardson extrapolation {extrapolated:.4} m (used as the exact \
                 value below)"
            );
            Some(extrapolated)
        }
        (None, Some((nc, c))) => {
            let _ = writeln!(
                summary,
                "- geometrically exact elastica: peak |u_y| {c:.4} m with {nc} segments (used as \
                 the exact value below: no three successively halved meshes with shrinking \
                 differences to extrapolate from)"
            );
            Some(*c)
        }
        (_, None) => None,
    };
    if let Some(x) = exact_peak {
        let at4 = |m: Membrane| peaks.iter().find(|p| p.0 == m && p.1 == 4).map(|p| p.2);
        if let (Some(p), Some(a)) = (at4(Membrane::Paper), at4(Membrane::Averaged)) {
            findings.convergence = Some((p, a, x));
        }
        curves.push(Series {
            name: "geometrically exact (extrapolated)".into(),
            points: elements.iter().map(|&n| (n as f64, x)).collect(),
        });
        for membrane in [Membrane::Paper, Membrane::Averaged] {
            let mut line = format!(
                "- {:?} membrane, shortfall of the peak against the exact value:",
                membrane
            );
            for (m, n, p) in &peaks {
                if *m == membrane {
                    let _ = write!(line, " {n} el. {:+.1} %,", 100.0 * (p - x) / x);
                }
            }
            line.pop();
            summary.push_str(&line);
            summary.push('\n');
        }
        // Extrapolate the paper's form from its three finest meshes, at its observed order.
        let paper: Vec<(usize, f64)> = peaks
            .iter()
            .filter(|p| p.0 == Membrane::Paper)
            .map(|p| (p.1, p.2))
            .collect();
        if let Some((order, extrapolated)) = extrapolate(&paper) {
            let _ = writeln!(
                summary,
                "- paper membrane, Richardson extrapolation from its three finest meshes (observed order {order:.2}): {extrapolated:.4} m ({:+.1} % against exact)",
                100.0 * (extrapolated - x) / x
            );
        }
    }
    if let Err(e) = line_plot(
        &dir.join("convergence"),
        "Peak tip deflection of the benchmark against elements (model 3)",
        "elements",
        "peak |u_y| (m)",
        &curves,
        Axes::Linear,
        png,
    ) {
        let _ = writeln!(summary, "- (plot failed: {e})");
    }
    summary
}

/// Richardson's extrapolation from the three finest of `results` (`(mesh, value)`, meshes
/// increasing): the observed order and the extrapolated value, where the meshes are each
/// twice as fine as the last and the differences shrink (`None` otherwise).
fn extrapolate(results: &[(usize, f64)]) -> Option<(f64, f64)> {
    let [.., (na, a), (nb, b), (nc, c)] = results else {
        return None;
    };
    let halved = 2 * na == *nb && 2 * nb == *nc;
    (halved && (a - b) / (b - c) > 1.0).then(|| {
        let order = observed_order(*a, *b, *c);
        (order, richardson(*b, *c, order))
    })
}
