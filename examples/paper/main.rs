//! The paper's experiments and what goes beyond them, regenerated into `report/`:
//! Table II (num / symb1 / symb2), Figure 3 (models 1, 2, 3), Table IV (solvers), error against
//! run time, a stability matrix of stiff and extreme scenes, scaling with elements, the
//! convergence of model 3's peak tip deflection (paper and locking-free membrane) against a
//! geometrically exact reference, which model converges to the physical answer, the modes and
//! Campbell diagram, the loaded column's buckling and flutter, varying sections, and pictures
//! of the deformed beam.
//!
//! Run with `cargo run --release --example paper`. Every number is measured by this run, but
//! for the few the report quotes from a named test (the solvers' step counts of the
//! `solvers_beam` test, a critical load of `tests/loaded_modes.rs`), said where they appear.

mod buckling;
mod campbell;
mod common;
mod convergence;
mod exact;
mod models;
mod pictures;
mod plot;
mod sections;

use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use flexbeam::numeric::{NumericBeam, NumericConfig};
use flexbeam::prelude::*;
use flexbeam::rotation::constant;
use flexbeam_testkit::reissner::bending_time_scale;
use flexbeam_testkit::scene::{ATOL, RTOL, T_END};

use common::{write, Scene};
use sections::StabilityScene;

beam_system! {
    /// Model 1: constant stiffness.
    pub struct M1E4 { elements: 4, shear: true, geometric_order: 0, rotation: spin_up(6.0, 15.0) }
    /// Model 2: first-order geometric stiffness.
    pub struct M2E4 { elements: 4, shear: true, geometric_order: 1, rotation: spin_up(6.0, 15.0) }
    /// Model 3, 4 elements, analytic Jacobian (symb2).
    pub struct M3E4 { elements: 4, shear: true, geometric_order: 2, rotation: spin_up(6.0, 15.0) }
    /// Model 3, 6 elements (18 DOF), symb2.
    pub struct M3E6 { elements: 6, shear: true, geometric_order: 2, rotation: spin_up(6.0, 15.0) }
    /// Model 3, 6 elements (18 DOF), finite-difference Jacobian (symb1).
    pub struct M3E6Fd { elements: 6, shear: true, geometric_order: 2, rotation: spin_up(6.0, 15.0), jacobian: finite_difference }
    /// Model 3, 16 elements (48 DOF), symb2.
    pub struct M3E16 { elements: 16, shear: true, geometric_order: 2, rotation: spin_up(6.0, 15.0) }
    /// Model 3, 16 elements (48 DOF), symb1.
    pub struct M3E16Fd { elements: 16, shear: true, geometric_order: 2, rotation: spin_up(6.0, 15.0), jacobian: finite_difference }
    /// Model 3, 64 elements.
    pub struct M3E64 { elements: 64, shear: true, geometric_order: 2, rotation: spin_up(6.0, 15.0) }
}

beam_system! {
    /// Model 3 with Euler-Bernoulli elements, 64 elements (stability matrix).
    pub struct Eb64 { elements: 64, shear: false, geometric_order: 2, rotation: spin_up(6.0, 15.0) }
}

beam_system! {
    /// Model 3 with Euler-Bernoulli elements and the averaged membrane strain, 4 elements
    /// (scaling study).
    pub struct Avg4 { elements: 4, shear: false, geometric_order: 2, membrane: averaged }
    /// 16 elements.
    pub struct Avg16 { elements: 16, shear: false, geometric_order: 2, membrane: averaged }
    /// 64 elements.
    pub struct Avg64 { elements: 64, shear: false, geometric_order: 2, membrane: averaged }
    /// 256 elements.
    pub struct Avg256 { elements: 256, shear: false, geometric_order: 2, membrane: averaged }
    /// 512 elements.
    pub struct Avg512 { elements: 512, shear: false, geometric_order: 2, membrane: averaged }
    /// 1024 elements.
    pub struct Avg1024 { elements: 1024, shear: false, geometric_order: 2, membrane: averaged }
    /// 2048 elements.
    pub struct Avg2048 { elements: 2048, shear: false, geometric_order: 2, membrane: averaged }
}

/// Hub inertia of the free-rotation scene (kg m^2).
const HUB_INERTIA: f64 = 100.0;

/// A rest-to-rest slew torque: one period of `tau0 sin(2 pi t / 6)`, sized so that a rigid body
/// of the hub's and the undeformed beam's inertia turns by 90 degrees in 6 s.
fn slew_torque(t: f64, _y: &[f64]) -> f64 {
    use std::f64::consts::PI;
    let (slew, period) = (PI / 2.0, 6.0);
    if t < period {
        let inertia = HUB_INERTIA + 1.2 * 1000.0 / 3.0;
        slew * inertia * 2.0 * PI / (period * period) * (2.0 * PI * t / period).sin()
    } else {
        0.0
    }
}

beam_system! {
    /// Model 3 on a free hub (the hub angle a coordinate) driven by the slew torque.
    pub struct FreeHub4 {
        elements: 4,
        shear: true,
        geometric_order: 2,
        rotation: free(hub_inertia = 100.0, torque = slew_torque),
    }
}

/// The state `[q*, 0]` displaced along the first bending mode, `q*` the centrifugal equilibrium
/// at `omega` of the benchmark beam (4 Timoshenko elements, model 3), with a tip amplitude of
/// `tip` metres: a start that excites the first mode alone.
fn spinning_start(omega: f64, tip: f64) -> Vec<f64> {
    use flexbeam::numeric::modal::{centrifugal_equilibrium, modes};
    let beam = NumericBeam::new(NumericConfig {
        rotation: constant(omega),
        ..NumericConfig::default()
    })
    .expect("valid");
    let q = centrifugal_equilibrium(&beam, omega).expect("the spinning beam has an equilibrium");
    let first = modes(&beam, omega)
        .expect("modes")
        .into_iter()
        .find(|m| m.axial_fraction < 0.5)
        .expect("a bending mode");
    let n = q.len();
    let scale = tip / first.shape[n - 2];
    let mut y = vec![0.0; 2 * n];
    for i in 0..n {
        y[i] = q[i] + scale * first.shape[i];
    }
    y
}

fn num(elements: usize) -> NumericBeam {
    NumericBeam::new(NumericConfig {
        elements,
        ..NumericConfig::default()
    })
    .expect("the benchmark configuration is valid")
}

/// A short reading of the results, written from the measured figures.
fn reading(f: &sections::Findings) -> String {
    let mut r = String::from("## Reading\n\n");
    let [(p1, f1), (p2, f2), (p3, f3)] = f.models;
    let fate = |peak: f64, fail: Option<f64>| match fail {
        Some(t) if peak.is_nan() => format!("fails at t = {t:.2} s, before its first output"),
        Some(t) => format!("fails at t = {t:.2} s (largest |u_y| {peak:.3} m before that)"),
        None => format!("completes with a largest |u_y| of {peak:.3e} m"),
    };
    let _ = writeln!(
        r,
        "- Which model: on the paper's 4-element benchmark, model 1 {}, model 2 {}, and model 3 {}. \
         Only model 3 is usable: model 1 diverges once the rate passes its first bending frequency, \
         and model 2's energy is unbounded below.",
        fate(p1, f1),
        fate(p2, f2),
        fate(p3, f3)
    );
    if let Some((paper, averaged, exact)) = f.convergence {
        let _ = writeln!(
            r,
            "- But the paper's model 3 locks: with 4 Euler-Bernoulli elements its peak deflection \
             ({paper:.3} m) is {:.0} % short of the geometrically exact elastica's {exact:.3} m (its \
             mesh limit, extrapolated; convergence section); the averaged membrane strain gives \
             {averaged:.3} m ({:+.1} %) at the same cost.",
            100.0 * (exact - paper) / exact,
            100.0 * (averaged - exact) / exact
        );
    }
    if let Some((label, s)) = &f.fastest {
        let _ = writeln!(
            r,
            "- Which solver: at the paper's settings the fastest with the generated system (symb2) is \
             {label} ({}); the explicit Dopri5 crawls (stiffness), and BDF/NDF above order 2 would \
             crawl too without the stability-limit order caps (in the numeric formalism NDF of \
             maximum order 5 takes 497 steps with them and 184,132 without: `cargo test --release \
             -p beam-runtime --test solvers_beam -- --ignored --nocapture`).",
            common::secs(*s)
        );
    }
    if let Some(s) = f.ndf2_symb2 {
        let _ = writeln!(
            r,
            "- What it costs: the benchmark ({T_END} s simulated) solves in {} with symb2 and NDF2, {:.0} \
             times faster than real time.",
            common::secs(s),
            T_END / s
        );
    }
    if !f.ratios.is_empty() {
        let here: Vec<String> = f
            .ratios
            .iter()
            .map(|(dof, num, s1)| format!("{num:.1} : {s1:.1} : 1 at {dof} DOF"))
            .collect();
        let _ = writeln!(
            r,
            "- Symbolic against numeric: num : symb1 : symb2 = {}. The paper's 71.4 : 3 : 1 and \
             2377 : 2.3 : 1 measured MATLAB 5.3 re-assembling the equations in interpreted code at \
             every evaluation; here num is compiled Rust doing the same quadrature, so the gap left \
             is what the analytic Jacobian saves over finite differences plus the difference in \
             cost per evaluation.",
            here.join(", ")
        );
    }
    r
}

fn machine() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    let cores = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1);
    format!(
        "{cpu}, {cores} logical cores, {} {}",
        std::env::consts::OS,
        std::env::consts::ARCH
    )
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    let repeats = if quick { 1 } else { 5 };
    // Beside the benchmarks' `performance.md`, wherever the command is run from.
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("report");
    std::fs::create_dir_all(&dir).expect("cannot create report/");
    let png = plot::register_font();
    let start = Instant::now();
    let t_end = T_END;
    let mut index = String::new();
    let mut findings = sections::Findings::default();
    let _ = writeln!(index, "# flexbeam report\n");
    let _ = writeln!(
        index,
        "Regenerated by `cargo run --release --example paper` in one process; every number below \
         and in the linked files was measured by that run. Machine: {}. Benchmark scene (paper \
         §4, FORMULATION.md §5): L = 10 m, E = 7e10 Pa, A = 4e-4 m², I = 2e-7 m⁴, ρA = 1.2 kg/m, \
         ν = 0.3, κ = 5/6, spin-up to 6 rad/s in 15 s, t ∈ [0, 15.2] s, Timoshenko elements, \
         output every 0.05 s. Table III settings: rtol 1e-3, atol 1e-6, NDF/BDF order ≤ 2.\n",
        machine()
    );

    index.push_str("<!-- reading -->\n");

    // Reference solutions.
    let m3e4 = Scene::new("benchmark, 4 elements", t_end, M3E4::default);
    let m3e16 = Scene::new("benchmark, 16 elements", t_end, M3E16::default);
    eprintln!("reference solutions ...");
    let ref4 = sections::reference(&m3e4).expect("the benchmark has a reference");
    let ref16 = sections::reference(&m3e16).expect("the 16-element benchmark has a reference");
    let check = |r: &sections::Reference| match &r.check_difference {
        Ok(d) => format!("{d:.2e} m"),
        Err(why) => format!("nothing ({why})"),
    };
    let (tightest, _) = sections::REFERENCE_TOLERANCES[0];
    let _ = writeln!(
        index,
        "## Reference solution\n\n[`reference.csv`](reference.csv): model 3, 4 elements, Radau5 at \
         rtol {:e}, atol {:e} ({} steps, {:.2} s), the tightest setting tried (from rtol \
         {tightest:e}) that converged within its step cap ({} steps). One decade looser, Radau5 \
         differs from it by at most {:.2e} m in tip u_y, and Dopri5 at rtol 1e-10, atol 1e-13 \
         (explicit, its steps bounded by stability) by {}. The 16-element reference (for the \
         error study) used rtol {:e}, atol {:e} (step cap {}); one decade looser Radau5 differs \
         by {:.2e} m, Dopri5 by {}.\n",
        ref4.rtol,
        ref4.atol,
        ref4.steps,
        ref4.seconds,
        ref4.step_cap,
        ref4.self_difference,
        check(&ref4),
        ref16.rtol,
        ref16.atol,
        ref16.step_cap,
        ref16.self_difference,
        check(&ref16)
    );

    // Figure 3.
    eprintln!("Figure 3 ...");
    let m1 = Scene::new("model 1", t_end, M1E4::default);
    let m2 = Scene::new("model 2", t_end, M2E4::default);
    let fig3 = sections::figure3(&dir, png, [&m1, &m2, &m3e4], &ref4, &mut findings);
    // The clamped Euler-Bernoulli beam's first bending frequency `1.8751^2 sqrt(EI / rho A L^4)`.
    let w1 = 1.875_104_068_711_961_f64.powi(2) / bending_time_scale(&BeamParams::default());
    let _ = writeln!(
        index,
        "## Figure 3: models 1, 2, 3\n\n[`figure3.csv`](figure3.csv), \
         [`figure3.svg`](figure3.svg), [`figure3.png`](figure3.png): tip u_x and u_y, 4 elements, \
         NDF with Table III settings; each panel clips the curves at four times model 3's peak \
         of its component, and the legend says where a curve ends and why.\n\n{fig3}\nModel 1 (constant stiffness) has no centrifugal \
         stiffening: once the rate passes its first bending frequency ({w1:.2} rad/s) the \
         linearisation has w² = w₀² − Ω² < 0 and the tip diverges. Model 2's strain energy is \
         unbounded below (FORMULATION.md §3).\n"
    );

    // Table II.
    eprintln!("Table II ...");
    let num6 = Scene::new("num 6", t_end, || num(6));
    let s1_6 = Scene::new("symb1 6", t_end, M3E6Fd::default);
    let s2_6 = Scene::new("symb2 6", t_end, M3E6::default);
    let num16 = Scene::new("num 16", t_end, || num(16));
    let s1_16 = Scene::new("symb1 16", t_end, M3E16Fd::default);
    let t2 = sections::table2(
        &dir,
        &[
            ("num", 18, &num6, None),
            ("symb1", 18, &s1_6, Some(M3E6Fd::DERIVATION_SECONDS)),
            ("symb2", 18, &s2_6, Some(M3E6::DERIVATION_SECONDS)),
            ("num", 48, &num16, None),
            ("symb1", 48, &s1_16, Some(M3E16Fd::DERIVATION_SECONDS)),
            ("symb2", 48, &m3e16, Some(M3E16::DERIVATION_SECONDS)),
        ],
        repeats,
        &mut findings,
    );
    let _ = writeln!(
        index,
        "## Table II: num, symb1, symb2\n\n[`table2.md`](table2.md), [`table2.csv`](table2.csv). \
         Derivation time is the macro's own measurement of its symbolic stage (parse, derive, \
         differentiate, eliminate common subexpressions, emit) while the crate compiled.\n\n{t2}"
    );

    // Table IV.
    eprintln!("Table IV ...");
    let num4 = Scene::new("num 4", t_end, || num(4));
    let t4 = sections::table4(
        &dir,
        &[("num", &num4), ("symb2", &m3e4)],
        repeats,
        &mut findings,
    );
    let _ = writeln!(
        index,
        "## Table IV: solvers\n\n[`table4.md`](table4.md), [`table4.csv`](table4.csv).\n\n{t4}"
    );

    // Error against run time.
    eprintln!("error against run time ...");
    let wp = sections::work_precision(
        &dir,
        png,
        &[(4, &m3e4, &ref4), (16, &m3e16, &ref16)],
        if quick { 1 } else { 3 },
    );
    let _ = writeln!(
        index,
        "## Error against run time\n\n[`work_precision.csv`](work_precision.csv), \
         [`work_precision.svg`](work_precision.svg), [`work_precision.png`](work_precision.png): \
         every solver over rtol 1e-2 … 1e-10 (atol = 1e-3 rtol), model 3, error = max over the \
         output grid of |tip u_y − reference|.\n\n{wp}"
    );

    // Stability matrix.
    eprintln!("stability matrix ...");
    let stubby = BeamParams {
        length: 0.5,
        ..BeamParams::default()
    };
    let bench = Scene::new("benchmark", t_end, M3E4::default);
    let e64 = Scene::new("64 elements", t_end, M3E64::default);
    let stub = Scene::new("stubby L = 0.5 m", t_end, move || {
        M3E4::new(stubby).expect("valid parameters")
    });
    let fast = Scene::new("fast spin-up ts = 0.5 s", t_end, || {
        M3E4::default()
            .with_rotation(spin_up(6.0, 0.5))
            .expect("valid law")
    });
    let ws20 = Scene::new("ws = 20 rad/s", t_end, || {
        M3E4::default()
            .with_rotation(spin_up(20.0, 15.0))
            .expect("valid law")
    });
    let tight = Scene::new("benchmark at rtol 1e-10", t_end, M3E4::default);
    let long = Scene::starting_at(
        "200 s at constant 6 rad/s",
        200.0,
        Some(spinning_start(6.0, 0.001)),
        || {
            M3E4::default()
                .with_rotation(constant(6.0))
                .expect("valid law")
        },
    );
    let e64_eb = Scene::new("64 Euler-Bernoulli elements", t_end, Eb64::default);
    let free = Scene::new("free hub slew", t_end, FreeHub4::default);
    let jacobi_beam = NumericBeam::new(NumericConfig {
        rotation: constant(6.0),
        ..NumericConfig::default()
    })
    .expect("valid");
    let jacobi = move |y: &[f64]| jacobi_beam.jacobi_integral(y, 6.0);
    let ratio = |b: &NumericBeam, omega: f64| convergence::stiffness_ratio(b, omega);
    let num_with = |elements: usize, params: BeamParams| {
        NumericBeam::new(NumericConfig {
            elements,
            params,
            ..NumericConfig::default()
        })
        .expect("valid")
    };
    let r4 = ratio(&num(4), 6.0);
    let scenes = [
        StabilityScene {
            scene: &bench,
            description: "4 elements, model 3, Table III tolerances",
            rtol: RTOL,
            atol: ATOL,
            stiffness_ratio: r4,
            jacobi: None,
        },
        StabilityScene {
            scene: &e64,
            description: "64 Timoshenko elements (384 states); model 3 breaks down here, see the convergence section",
            rtol: RTOL,
            atol: ATOL,
            stiffness_ratio: ratio(&num(64), 6.0),
            jacobi: None,
        },
        StabilityScene {
            scene: &e64_eb,
            description: "64 Euler-Bernoulli elements (384 states)",
            rtol: RTOL,
            atol: ATOL,
            stiffness_ratio: ratio(
                &NumericBeam::new(NumericConfig {
                    elements: 64,
                    shear: false,
                    ..NumericConfig::default()
                })
                .expect("valid"),
                6.0,
            ),
            jacobi: None,
        },
        StabilityScene {
            scene: &stub,
            description: "a stubby Timoshenko beam, L = 0.5 m, same section: shear modes dominate",
            rtol: RTOL,
            atol: ATOL,
            stiffness_ratio: ratio(&num_with(4, stubby), 6.0),
            jacobi: None,
        },
        StabilityScene {
            scene: &fast,
            description: "spin-up in ts = 0.5 s instead of 15 s",
            rtol: RTOL,
            atol: ATOL,
            stiffness_ratio: r4,
            jacobi: None,
        },
        StabilityScene {
            scene: &ws20,
            description: "spin-up to ws = 20 rad/s",
            rtol: RTOL,
            atol: ATOL,
            stiffness_ratio: ratio(&num(4), 20.0),
            jacobi: None,
        },
        StabilityScene {
            scene: &tight,
            description: "the benchmark at rtol 1e-10, atol 1e-12",
            rtol: 1e-10,
            atol: 1e-12,
            stiffness_ratio: r4,
            jacobi: None,
        },
        StabilityScene {
            scene: &free,
            description: "free rotation: the hub angle a coordinate (state-dependent mass matrix), a 90-degree rest-to-rest slew in 6 s by a torque profile, hub inertia 100 kg m² (stiffness ratio of the clamped beam's modes at rest, where the slew ends; the hub's rigid rotation, a zero root, left out)",
            rtol: RTOL,
            atol: ATOL,
            stiffness_ratio: ratio(&num(4), 0.0),
            jacobi: None,
        },
        StabilityScene {
            scene: &long,
            description: "200 s at a constant 6 rad/s, from the centrifugal equilibrium displaced 1 mm at the tip along the first bending mode (conservative; a 5 cm displacement leaves the slow manifold far enough to excite the axial modes, which every method must then resolve)",
            rtol: RTOL,
            atol: ATOL,
            stiffness_ratio: r4,
            jacobi: Some(&jacobi),
        },
    ];
    let st = sections::stability(&dir, &scenes);
    let _ = writeln!(
        index,
        "## Stability matrix\n\n[`stability.md`](stability.md), [`stability.csv`](stability.csv).\n\n{}",
        if st.is_empty() { "Every solver completed every scene.\n".to_string() } else { format!("What failed:\n\n{st}") }
    );

    // Scaling.
    eprintln!("scaling ...");
    let scenes = [
        Scene::new("4", t_end, Avg4::default),
        Scene::new("16", t_end, Avg16::default),
        Scene::new("64", t_end, Avg64::default),
        Scene::new("256", t_end, Avg256::default),
        Scene::new("512", t_end, Avg512::default),
        Scene::new("1024", t_end, Avg1024::default),
        Scene::new("2048", t_end, Avg2048::default),
    ];
    let derivation = [
        Avg4::DERIVATION_SECONDS,
        Avg16::DERIVATION_SECONDS,
        Avg64::DERIVATION_SECONDS,
        Avg256::DERIVATION_SECONDS,
        Avg512::DERIVATION_SECONDS,
        Avg1024::DERIVATION_SECONDS,
        Avg2048::DERIVATION_SECONDS,
    ];
    let cases: Vec<_> = [4, 16, 64, 256, 512, 1024, 2048]
        .into_iter()
        .zip(&scenes)
        .zip(derivation)
        .map(|((n, scene), d)| (n, scene, Some(d)))
        .collect();
    let sc = sections::scaling(&dir, &cases, Method::Ndf);
    let _ = writeln!(index, "## Scaling with elements\n\n[`scaling.csv`](scaling.csv): model 3 with Euler-Bernoulli elements and the averaged membrane strain (Timoshenko model 3 goes wrong on fine meshes, see below), 4 to 2048 elements, NDF2, Table III tolerances; from 11 elements on, the Jacobian blocks and the mass are held in band form, so that memory and arithmetic per step grow like the element count; the time per step measured, cache effects included:\n\n{sc}");

    // Convergence of the peak tip deflection.
    eprintln!("convergence ...");
    let cv = convergence::convergence(&dir, png, quick, &mut findings);
    let _ = writeln!(index, "## Convergence of model 3 and membrane locking\n\n[`convergence.csv`](convergence.csv), [`convergence.svg`](convergence.svg), [`convergence.png`](convergence.png).\n\n{cv}");

    // Models 1, 3 and 4 in both frames against the shear-deformable exact reference.
    eprintln!("models ...");
    let md = models::models(&dir, png, quick);
    let _ = writeln!(
        index,
        "## Which model converges to the physical answer\n\n{md}"
    );

    // Modes and the Campbell diagram of the spinning blade.
    eprintln!("campbell ...");
    let blade = M3E16::default();
    let cb = campbell::campbell(&dir, png, blade.assembly());
    let _ = writeln!(index, "## Modes and Campbell diagram\n\n{cb}");

    // The blade at rest as a column under loads: buckling and flutter.
    eprintln!("buckling ...");
    let st = buckling::buckling(&dir, png, blade.assembly());
    let _ = writeln!(
        index,
        "## Stability under loads: buckling and flutter\n\n{st}"
    );

    // Pictures of the spin-up and the loads along it.
    eprintln!("pictures ...");
    let mut blade = M3E16::default();
    let run = blade
        .simulate(0.0..=t_end)
        .expect("the 16-element blade completes the spin-up");
    let pics = pictures::pictures(&dir, png, blade.assembly(), &run);
    let _ = writeln!(index, "## Pictures of the spin-up and its loads\n\n{pics}");

    let _ = writeln!(
        index,
        "## Performance\n\nThe benchmarks write [`performance.md`](performance.md) beside this \
         report: `cargo bench --bench solvers` (evaluation and Newton-matrix timings, solve time \
         against elements) and `cargo run --release -p bench-peer` (flexbeam against diffsol on \
         the same generated systems). They are separate commands so that this report stays \
         within its time budget and diffsol stays out of the test build.\n"
    );
    let reading = reading(&findings);
    let mut index = index.replacen("<!-- reading -->", &reading, 1);
    let _ = writeln!(
        index,
        "\nTotal run time of this report: {:.0} s.",
        start.elapsed().as_secs_f64()
    );
    write(&dir.join("index.md"), &index);
    eprintln!(
        "report written to {} in {:.0} s",
        dir.display(),
        start.elapsed().as_secs_f64()
    );
}
