//! A wind-turbine blade turning at its rated speed in a vertical rotor plane under gravity: the
//! NREL 5-MW reference blade (61.5 m on a 1.5 m hub radius, 49 stations of published section
//! properties in `examples/data/nrel_5mw_blade.csv`), edgewise only since the model is planar.
//!
//! Gravity is fixed in the inertial frame, so in the blade's frame it turns once per
//! revolution: the root's edgewise bending moment swings by `g S cos(theta)` with `S` the first
//! moment of the blade's mass about the root, the quasi-static gravity moment that sizes the
//! blade root's edgewise fatigue. The run starts from the static equilibrium at `theta = 0`
//! (centrifugal load and gravity) moving with the quasi-static rate of change of that
//! equilibrium, and the root moment's once-per-revolution amplitude over the last revolutions is
//! compared with `g S` and with the single-mode estimate `g S / (1 - (Omega / w_1)^2)` that adds
//! the first edgewise mode's dynamic response. A second run at tolerances 100 times tighter shows
//! how far the first one's numbers are to be trusted.
//!
//! Run with `cargo run --release --example wind_turbine_blade`; it writes
//! `report/wind_turbine_blade.csv` (t, root axial force, shear force, edgewise moment, and the
//! quasi-static moment), `report/wind_turbine_campbell.csv` (the first three edgewise modes from
//! rest to 20 % above the rated speed) and `report/wind_turbine_blade.svg` (and `.png`).

use std::f64::consts::PI;
use std::io::Write;
use std::path::Path;
use std::time::Instant;

use flexbeam::assembly::RootLoads;
use flexbeam::prelude::*;

#[allow(dead_code)]
#[path = "paper/plot.rs"]
mod plot;

/// Rated rotor speed, 12.1 rpm (rad/s).
const RATED: f64 = 12.1 * 2.0 * PI / 60.0;
/// Blade length from the root (m).
const LENGTH: f64 = 61.5;
/// ElastoDyn's blade mass factor for the table's densities (`AdjBlMs`), which makes the blade
/// the report's 17,740 kg.
const MASS_FACTOR: f64 = 1.04536;
/// Gravity (m/s^2).
const G: f64 = 9.81;
/// Revolutions simulated.
const REVOLUTIONS: usize = 12;

beam_system! {
    /// The NREL 5-MW blade in its rotor plane: model 4 with the averaged membrane,
    /// Euler-Bernoulli elements (the published table has no shear stiffness), sections from the
    /// table, spinning at the rated speed.
    struct Blade {
        elements: 24,
        shear: false,
        geometric_order: full,
        membrane: averaged,
        sections: varying,
        rotation: constant(1.2671090369478832),
        length: 61.5,
        hub_radius: 1.5,
    }
}

/// The table's stations `(r, section)`, `r` from the root.
fn stations() -> Result<Vec<(f64, Section)>, Box<dyn std::error::Error>> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/data/nrel_5mw_blade.csv"
    );
    let text = std::fs::read_to_string(path)?;
    let mut rows = text.lines().filter(|l| !l.starts_with('#'));
    rows.next(); // the header
    rows.map(|line| {
        let v: Vec<f64> = line
            .split(',')
            .map(|x| x.trim().parse::<f64>())
            .collect::<Result<_, _>>()?;
        let [fraction, mass, edge_stiffness, axial_stiffness, edge_inertia, _twist] = v[..] else {
            return Err(format!("{path}: expected 6 columns in `{line}`").into());
        };
        Ok((
            fraction * LENGTH,
            Section {
                axial_stiffness,
                bending_stiffness: edge_stiffness,
                // Unused by Euler-Bernoulli elements; positive as every section must be.
                shear_stiffness: 0.1 * axial_stiffness,
                mass_per_length: MASS_FACTOR * mass,
                rotary_inertia: edge_inertia,
            },
        ))
    })
    .collect()
}

/// `(mass, S)`: the blade's mass and its first moment about the root, by the trapezoidal rule
/// on the stations (the table's interpolant is linear between them, so this is exact).
fn mass_moments(stations: &[(f64, Section)]) -> (f64, f64) {
    let (mut mass, mut moment) = (0.0, 0.0);
    for w in stations.windows(2) {
        let ((r0, a), (r1, b)) = (w[0], w[1]);
        let (m0, m1, h) = (a.mass_per_length, b.mass_per_length, r1 - r0);
        mass += 0.5 * h * (m0 + m1);
        // int of the linear m(r) r over [r0, r1].
        moment += h / 6.0 * (m0 * (2.0 * r0 + r1) + m1 * (r0 + 2.0 * r1));
    }
    (mass, moment)
}

/// The once-per-revolution amplitude of the root moment over the whole revolutions from
/// `from` on (its cosine and sine components), and those moments.
fn last_revolutions(roots: &[RootLoads], from: f64) -> (f64, Vec<f64>) {
    let tail: Vec<&RootLoads> = roots.iter().filter(|r| r.t >= from - 1e-9).collect();
    // The last sample closes the period; leave it out so each phase counts once.
    let whole = &tail[..tail.len() - 1];
    let (mut c, mut s) = (0.0, 0.0);
    for r in whole {
        c += r.moment * (RATED * r.t).cos();
        s += r.moment * (RATED * r.t).sin();
    }
    let n = whole.len() as f64;
    (
        (2.0 * c / n).hypot(2.0 * s / n),
        tail.iter().map(|r| r.moment).collect(),
    )
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let table = stations()?;
    let (mass, first_moment) = mass_moments(&table);
    let mut blade = Blade::with_sections(Blade::default_params(), Sections::Stations(table))?;
    blade
        .assembly_mut()
        .set_gravity(Gravity::from_angle(G, -PI / 2.0))?;
    println!(
        "NREL 5-MW blade, edgewise: {} Euler-Bernoulli elements, model 4 (averaged membrane)",
        Blade::ELEMENTS
    );
    println!(
        "mass {mass:.0} kg, first moment about the root {first_moment:.0} kg m (centre of mass \
         {:.3} m from the root)",
        first_moment / mass
    );

    // The first edgewise frequencies at rest and at the rated speed (Southwell, no Coriolis:
    // the planar blade has no flapwise coupling; with it, see `ModalOptions::default()`).
    let southwell = ModalOptions {
        coriolis: false,
        damping: true,
    };
    let bending = |omega: f64| -> Result<Vec<f64>, Error> {
        Ok(blade
            .assembly()
            .modes(omega, southwell)?
            .iter()
            .filter(|m| m.axial_fraction < 0.5)
            .take(2)
            .map(|m| m.frequency)
            .collect())
    };
    let (rest, rated) = (bending(0.0)?, bending(RATED)?);
    println!(
        "first edgewise frequencies: {:.4} Hz, {:.4} Hz at rest; {:.4} Hz, {:.4} Hz at {:.2} rpm \
         (1P = {:.4} Hz)",
        rest[0] / (2.0 * PI),
        rest[1] / (2.0 * PI),
        rated[0] / (2.0 * PI),
        rated[1] / (2.0 * PI),
        RATED * 60.0 / (2.0 * PI),
        RATED / (2.0 * PI),
    );

    // The Campbell diagram of the first three bending modes from rest to 20 % above the rated
    // speed, modes followed by shape, and where they meet the per-revolution excitations.
    let rates: Vec<f64> = (0..=12).map(|i| 1.2 * RATED * i as f64 / 12.0).collect();
    let campbell = blade.assembly().campbell(&rates, 3, southwell)?;
    println!("Campbell diagram (Hz) against rotor speed:");
    println!(
        "{:>8} {:>9} {:>9} {:>9}",
        "rpm", "mode 1", "mode 2", "mode 3"
    );
    for (i, rate) in campbell.rates.iter().enumerate() {
        let f: Vec<String> = campbell
            .tracks
            .iter()
            .map(|t| format!("{:>9.4}", t.frequencies[i] / (2.0 * PI)))
            .collect();
        println!("{:>8.2} {}", rate * 60.0 / (2.0 * PI), f.join(" "));
    }
    let crossings = campbell.crossings(&[1, 2, 3, 4, 5, 6]);
    if crossings.is_empty() {
        println!(
            "no crossing with 1P ... 6P below {:.1} rpm",
            1.2 * RATED * 60.0 / (2.0 * PI)
        );
    }
    for c in &crossings {
        println!(
            "mode {} meets {}P at {:.2} rpm ({:.4} Hz)",
            c.mode + 1,
            c.order,
            c.rate * 60.0 / (2.0 * PI),
            c.frequency / (2.0 * PI)
        );
    }
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("report");
    std::fs::create_dir_all(&dir)?;
    campbell.write_csv(dir.join("wind_turbine_campbell.csv"))?;

    // Start on the quasi-static path: the equilibrium at theta = 0 and its rate of change,
    // Omega dq*/dtheta (central differences of two more equilibria).
    let at = |theta: f64| {
        blade.assembly().static_equilibrium(&StaticOptions {
            omega: RATED,
            theta,
            ..StaticOptions::default()
        })
    };
    let dtheta = 1e-4;
    let (q0, qp, qm) = (at(0.0)?.q, at(dtheta)?.q, at(-dtheta)?.q);
    let rate: Vec<f64> = qp
        .iter()
        .zip(&qm)
        .map(|(a, b)| RATED * (a - b) / (2.0 * dtheta))
        .collect();
    let n = q0.len();
    println!(
        "static equilibrium at theta = 0: tip edgewise deflection {:.4} m, elongation {:.4} mm",
        q0[n - 2],
        1e3 * q0[n - 3]
    );

    let period = 2.0 * PI / RATED;
    let t_end = REVOLUTIONS as f64 * period;
    let y0 = [q0, rate].concat();
    let mut simulate = |rtol: f64, atol: f64| -> Result<(Vec<RootLoads>, f64), Error> {
        let start = Instant::now();
        let run = blade
            .simulator()
            .solver(Method::Radau5)
            .rtol(rtol)
            .atol(atol)
            .output_step(period / 72.0)
            .initial_state(y0.clone())
            .run(0.0..=t_end)?;
        let seconds = start.elapsed().as_secs_f64();
        println!(
            "Radau5, rtol {rtol:e}, atol {atol:e}: {REVOLUTIONS} revolutions ({t_end:.1} s) in \
             {seconds:.3} s of solve time, {:.3} s per simulated minute",
            seconds * 60.0 / t_end
        );
        println!("{}", run.stats());
        for w in run.warnings() {
            println!("warning: {w}");
        }
        let roots = blade.root_history(&run).expect("a prescribed rotation")?;
        Ok((roots, seconds))
    };
    let (roots, _) = simulate(1e-4, 1e-6)?;
    let (reference, _) = simulate(1e-6, 1e-8)?;

    let quasi_static = |t: f64| G * first_moment * (RATED * t).cos();
    let estimate = G * first_moment;
    let amplified = estimate / (1.0 - (RATED / rated[0]).powi(2));
    let (amplitude, moments) = last_revolutions(&roots, t_end - 4.0 * period);
    let (reference_amplitude, _) = last_revolutions(&reference, t_end - 4.0 * period);
    let extremes = moments
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &m| {
            (lo.min(m), hi.max(m))
        });
    println!(
        "root edgewise moment, last 4 revolutions: 1P amplitude {:.1} kN m ({:+.1e} relative to \
         the tight run), range {:.1} ... {:.1} kN m",
        amplitude / 1e3,
        amplitude / reference_amplitude - 1.0,
        extremes.0 / 1e3,
        extremes.1 / 1e3
    );
    println!(
        "quasi-static gravity moment g S = {:.1} kN m: the 1P amplitude is {:+.2} % above it; \
         with the first mode's dynamic amplification 1 / (1 - (Omega / w_1)^2) it is {:.1} kN m \
         ({:+.2} %)",
        estimate / 1e3,
        100.0 * (amplitude / estimate - 1.0),
        amplified / 1e3,
        100.0 * (amplitude / amplified - 1.0)
    );

    let mut out =
        std::io::BufWriter::new(std::fs::File::create(dir.join("wind_turbine_blade.csv"))?);
    writeln!(out, "t,axial_n,shear_n,moment_nm,quasi_static_moment_nm")?;
    for r in &roots {
        writeln!(
            out,
            "{},{:e},{:e},{:e},{:e}",
            r.t,
            r.axial,
            r.shear,
            r.moment,
            quasi_static(r.t)
        )?;
    }
    out.flush()?;
    let series = [
        plot::Series {
            name: format!("flexbeam ({} elements)", Blade::ELEMENTS),
            points: roots.iter().map(|r| (r.t, r.moment / 1e3)).collect(),
        },
        plot::Series {
            name: "quasi-static g S cos(theta)".into(),
            points: roots
                .iter()
                .map(|r| (r.t, quasi_static(r.t) / 1e3))
                .collect(),
        },
    ];
    if plot::register_font() {
        plot::line_plot(
            &dir.join("wind_turbine_blade"),
            "NREL 5-MW blade at 12.1 rpm under gravity: root edgewise moment",
            "t [s]",
            "moment [kN m]",
            &series,
            plot::Axes::Linear,
            true,
        )?;
        println!("wrote report/wind_turbine_blade.csv, .svg and .png");
    } else {
        println!("wrote report/wind_turbine_blade.csv (no font found for the plot)");
    }
    Ok(())
}
