//! Shared pieces of the report: running a scene, timing with medians, comparing tip histories,
//! writing CSV and Markdown.

use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

use flexbeam::{BeamModel, Error, Method, Run, Simulate};
use flexbeam_testkit::scene::{ATOL, MAX_ORDER, OUTPUT_STEP, RTOL, T_END};
use flexbeam_testkit::timing::median;

/// Solver settings of one run.
#[derive(Clone, Copy, Debug)]
pub struct Settings {
    pub method: Method,
    pub rtol: f64,
    pub atol: f64,
    pub max_order: usize,
    pub max_steps: usize,
}

impl Settings {
    /// The paper's Table III: rtol 1e-3, atol 1e-6, maximum order 2.
    pub fn table3(method: Method) -> Self {
        Settings {
            method,
            rtol: RTOL,
            atol: ATOL,
            max_order: MAX_ORDER,
            max_steps: 2_000_000,
        }
    }

    /// A readable label: the method, with its order cap for NDF/BDF.
    pub fn label(&self) -> String {
        match self.method {
            Method::Ndf | Method::Bdf => format!("{}{}", self.method, self.max_order),
            m => m.to_string(),
        }
    }
}

/// Runs `model` over `[0, t_end]` on the benchmark's output grid (every 0.05 s) with
/// `settings`.
pub fn run<B: BeamModel>(
    model: &mut B,
    settings: Settings,
    t_end: f64,
    y0: Option<&[f64]>,
) -> Result<Run, Error> {
    let mut sim = model.simulator();
    if let Some(y0) = y0 {
        sim = sim.initial_state(y0.to_vec());
    }
    sim.solver(settings.method)
        .rtol(settings.rtol)
        .atol(settings.atol)
        .max_order(settings.max_order)
        .max_steps(settings.max_steps)
        .output_step(OUTPUT_STEP)
        .run(0.0..=t_end)
}

/// Largest |u_y - reference| over the common grid.
pub fn max_tip_error(run: &Run, reference: &[(f64, f64, f64)]) -> f64 {
    run.tip()
        .iter()
        .zip(reference)
        .map(|((t, _, uy), &(tr, _, uyr))| {
            debug_assert!((t - tr).abs() < 1e-9);
            (uy - uyr).abs()
        })
        .fold(0.0, f64::max)
}

/// A short description of an error for tables.
pub fn describe(e: &Error) -> String {
    match e.cause() {
        Error::StepSizeTooSmall { t, .. } => format!("step size too small at t = {t:.3}"),
        Error::NewtonFailure { t, .. } => format!("Newton failure at t = {t:.3}"),
        Error::NonFinite { what, t, .. } => format!("non-finite {what} at t = {t:.3}"),
        Error::MaxSteps { max_steps, t, .. } => format!("step cap {max_steps} at t = {t:.3}"),
        Error::Singular { what, t, .. } => format!("singular {what} at t = {t:.3}"),
        other => other.to_string(),
    }
}

/// A table written both as CSV and as Markdown.
pub struct Table {
    pub header: Vec<String>,
    pub rows: Vec<Vec<String>>,
}

impl Table {
    pub fn new(header: &[&str]) -> Self {
        Table {
            header: header.iter().map(|s| s.to_string()).collect(),
            rows: Vec::new(),
        }
    }

    pub fn push(&mut self, row: Vec<String>) {
        debug_assert_eq!(row.len(), self.header.len());
        self.rows.push(row);
    }

    pub fn csv(&self) -> String {
        let mut s = self.header.join(",");
        s.push('\n');
        for r in &self.rows {
            let cells: Vec<String> = r
                .iter()
                .map(|c| {
                    if c.contains(',') || c.contains('"') {
                        format!("\"{}\"", c.replace('"', "\"\""))
                    } else {
                        c.clone()
                    }
                })
                .collect();
            s.push_str(&cells.join(","));
            s.push('\n');
        }
        s
    }

    pub fn markdown(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "| {} |", self.header.join(" | "));
        let _ = writeln!(s, "|{}", "---|".repeat(self.header.len()));
        for r in &self.rows {
            let _ = writeln!(s, "| {} |", r.join(" | "));
        }
        s
    }
}

pub fn write(path: &Path, text: &str) {
    std::fs::write(path, text).unwrap_or_else(|e| panic!("cannot write {}: {e}", path.display()));
}

/// Seconds with three significant digits and the unit.
pub fn secs(s: f64) -> String {
    if s >= 100.0 {
        format!("{s:.0} s")
    } else if s >= 1.0 {
        format!("{s:.2} s")
    } else if s >= 1e-3 {
        format!("{:.3} ms", s * 1e3)
    } else {
        format!("{:.1} µs", s * 1e6)
    }
}

/// Runs a scene's model with given settings over `[0, t_end]`: the result and the solve time.
type Runner = dyn Fn(Settings, f64) -> (Result<Run, Error>, f64);

/// A scene: a way to build a model and run it with given settings, timing the solve alone.
pub struct Scene {
    pub name: String,
    pub t_end: f64,
    /// Number of elements of the scene's model.
    pub elements: usize,
    runner: Box<Runner>,
}

impl Scene {
    /// A scene over `[0, t_end]` whose model comes from `make` (built outside the timing).
    pub fn new<B: BeamModel + 'static>(
        name: &str,
        t_end: f64,
        make: impl Fn() -> B + 'static,
    ) -> Self {
        Self::starting_at(name, t_end, None, make)
    }

    /// A scene starting from the state `y0` instead of the model's rest state.
    pub fn starting_at<B: BeamModel + 'static>(
        name: &str,
        t_end: f64,
        y0: Option<Vec<f64>>,
        make: impl Fn() -> B + 'static,
    ) -> Self {
        let elements = make().elements();
        Scene {
            name: name.to_string(),
            t_end,
            elements,
            runner: Box::new(move |s, t_end| {
                let mut model = make();
                let t0 = Instant::now();
                let r = run(&mut model, s, t_end, y0.as_deref());
                (r, t0.elapsed().as_secs_f64())
            }),
        }
    }

    /// A step cap that scales with the scene: `per_benchmark_at_4` steps for 4 elements over the
    /// benchmark's 15.2 s, inversely with the elements (a step costs about that much more), in
    /// proportion to the span; at most 4 times and at least 10,000 steps.
    pub fn step_cap(&self, per_benchmark_at_4: usize) -> usize {
        let scale = 4.0 / self.elements.max(1) as f64 * (self.t_end / T_END).max(1.0);
        ((per_benchmark_at_4 as f64) * scale.min(4.0)).max(10_000.0) as usize
    }

    /// One run.
    pub fn run(&self, settings: Settings) -> Result<Run, Error> {
        (self.runner)(settings, self.t_end).0
    }

    /// One run over `[0, t_end]` instead of the scene's span.
    pub fn run_to(&self, settings: Settings, t_end: f64) -> Result<Run, Error> {
        (self.runner)(settings, t_end).0
    }

    /// Up to `repeats` runs (fewer once `budget` seconds are spent): the last result and the
    /// median solve time.
    pub fn timed(
        &self,
        settings: Settings,
        repeats: usize,
        budget: f64,
    ) -> (Result<Run, Error>, f64) {
        let mut times = Vec::with_capacity(repeats);
        let mut last = None;
        let start = Instant::now();
        for _ in 0..repeats.max(1) {
            let (r, s) = (self.runner)(settings, self.t_end);
            times.push(s);
            let failed = r.is_err();
            last = Some(r);
            if failed || start.elapsed().as_secs_f64() > budget {
                break;
            }
        }
        (last.expect("at least one run"), median(&mut times))
    }
}
