//! Pictures of the spin-up: snapshots of the deformed blade seen from above in the inertial
//! frame, an animation, and the loads a designer sizes with (root bending moment, drive torque,
//! the bending moment along the span), all from one run of the generated 16-element blade.

use std::fmt::Write as _;
use std::path::Path;

use flexbeam::assembly::loads::{write_csv, write_sections_csv};
use flexbeam::assembly::HubKernel;
use flexbeam::{Assembly, BeamModel, Run};
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::common::write;
use crate::plot::{plot, Axes, Panel, Series};

/// Displacements are drawn this many times their size: the blade's 0.57 m peak lag on its
/// 10 m span would otherwise hardly show in a top view.
pub const DEFLECTION_SCALE: f64 = 5.0;

/// Snapshot times (s) of the top view.
const SNAPSHOTS: [f64; 10] = [0.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 10.0, 12.0, 15.0];

/// The blade's axis at output `k` in the inertial frame, displacements scaled.
fn scaled_axis<K: HubKernel>(blade: &Assembly<K>, run: &Run, k: usize) -> Vec<(f64, f64)> {
    let (t, y) = (run.times()[k], &run.states()[k]);
    let theta = blade.rotation().at(t).theta;
    let (sin, cos) = theta.sin_cos();
    blade
        .deformed_shape(t, y, 8)
        .expect("a valid state")
        .iter()
        .map(|p| {
            let (dx, dy) = (p.floating[0] - p.x, p.floating[1]);
            let (x, y) = (p.x + DEFLECTION_SCALE * dx, DEFLECTION_SCALE * dy);
            (cos * x - sin * y, sin * x + cos * y)
        })
        .collect()
}

/// The output index nearest to `t`.
fn index_at(run: &Run, t: f64) -> usize {
    run.times()
        .iter()
        .enumerate()
        .min_by(|a, b| (a.1 - t).abs().total_cmp(&(b.1 - t).abs()))
        .map_or(0, |(k, _)| k)
}

/// A colour from blue (early) to red (late).
fn shade(f: f64) -> RGBColor {
    let f = f.clamp(0.0, 1.0);
    RGBColor(
        (30.0 + 200.0 * f) as u8,
        (80.0 + 40.0 * (1.0 - (2.0 * f - 1.0).abs())) as u8,
        (220.0 - 190.0 * f) as u8,
    )
}

/// One top-view frame: the hub, the blade at the listed outputs (with the rigid blade's
/// direction as a thin line for the last), and a caption.
fn top_view<DB: DrawingBackend, K: HubKernel>(
    root: &DrawingArea<DB, Shift>,
    blade: &Assembly<K>,
    run: &Run,
    outputs: &[usize],
    caption: &str,
) -> Result<(), Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let reach = 1.15 * blade.params().length;
    let mut chart = ChartBuilder::on(root)
        .caption(caption, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(35)
        .y_label_area_size(45)
        .build_cartesian_2d(-reach..reach, -reach..reach)?;
    chart
        .configure_mesh()
        .x_desc("X (m)")
        .y_desc("Y (m)")
        .label_style(("sans-serif", 12))
        .draw()?;
    chart.draw_series(std::iter::once(Circle::new((0.0, 0.0), 4, BLACK.filled())))?;
    let t_end = *run.times().last().unwrap_or(&1.0);
    for &k in outputs {
        let t = run.times()[k];
        let color = shade(t / t_end);
        let axis = scaled_axis(blade, run, k);
        chart.draw_series(LineSeries::new(axis.clone(), color.stroke_width(3)))?;
        if outputs.len() > 1 {
            let tip = *axis.last().expect("points");
            chart.draw_series(std::iter::once(Text::new(
                format!("{t:.0} s"),
                (tip.0 * 1.04, tip.1 * 1.04),
                ("sans-serif", 13),
            )))?;
        }
    }
    if let [k] = outputs {
        // The undeformed blade at the same hub angle, for the lag.
        let theta = blade.rotation().at(run.times()[*k]).theta;
        let l = blade.params().hub_radius + blade.params().length;
        chart.draw_series(LineSeries::new(
            vec![(0.0, 0.0), (l * theta.cos(), l * theta.sin())],
            BLACK.mix(0.4).stroke_width(1),
        ))?;
    }
    root.present()?;
    Ok(())
}

/// The report section; writes the pictures and the load histories behind them.
pub fn pictures<K: HubKernel>(dir: &Path, png: bool, blade: &Assembly<K>, run: &Run) -> String {
    let mut out = String::new();
    let outputs: Vec<usize> = SNAPSHOTS.iter().map(|&t| index_at(run, t)).collect();
    let caption =
        format!("Spin-up seen from above, inertial frame, displacements x{DEFLECTION_SCALE}");
    let size = (760, 760);
    let (svg_path, png_path) = (dir.join("snapshots.svg"), dir.join("snapshots.png"));
    let svg = SVGBackend::new(&svg_path, size).into_drawing_area();
    let mut drawn = top_view(&svg, blade, run, &outputs, &caption);
    if png && drawn.is_ok() {
        let bitmap = BitMapBackend::new(&png_path, size).into_drawing_area();
        drawn = top_view(&bitmap, blade, run, &outputs, &caption);
    }
    // The animation: one frame per 0.1 s of the run, 50 ms each (twice real time).
    let mut animated = false;
    if png && drawn.is_ok() {
        let frames: Vec<usize> = (0..)
            .map(|i| 0.1 * f64::from(i))
            .take_while(|&t| t <= *run.times().last().unwrap_or(&0.0) + 1e-9)
            .map(|t| index_at(run, t))
            .collect();
        drawn = BitMapBackend::gif(dir.join("spin_up.gif"), (480, 480), 50)
            .map_err(|e| e.into())
            .and_then(|backend| {
                let area = backend.into_drawing_area();
                for &k in &frames {
                    let t = run.times()[k];
                    let w = blade.rotation().at(t).omega;
                    let caption = format!(
                        "t = {t:4.1} s, rate {w:4.2} rad/s, displacements x{DEFLECTION_SCALE}"
                    );
                    top_view(&area, blade, run, &[k], &caption)?;
                }
                Ok(())
            });
        animated = drawn.is_ok();
    }
    if let Err(e) = drawn {
        let _ = writeln!(out, "(pictures failed: {e})\n");
    }

    // Root moment and drive torque over time, and the moment along the span.
    let roots = blade
        .root_history(run)
        .expect("a prescribed rotation has root loads")
        .expect("the run's states are valid");
    write_csv(&roots, dir.join("root_loads.csv")).expect("cannot write root_loads.csv");
    let torque = blade.drive_torque_history(run).expect("valid states");
    let mut csv = String::from("t,torque_nm,power_w\n");
    for &(t, tau) in &torque {
        let _ = writeln!(csv, "{t},{tau:e},{:e}", tau * blade.rotation().at(t).omega);
    }
    write(&dir.join("drive_torque.csv"), &csv);
    let sections: Vec<_> = outputs
        .iter()
        .map(|&k| {
            blade
                .section_loads(run.times()[k], &run.states()[k])
                .expect("valid states")
        })
        .collect();
    let times: Vec<f64> = outputs.iter().map(|&k| run.times()[k]).collect();
    write_sections_csv(&times, &sections, dir.join("section_loads.csv"))
        .expect("cannot write section_loads.csv");
    let moment = vec![Series {
        name: "root bending moment".into(),
        points: roots.iter().map(|r| (r.t, r.moment)).collect(),
    }];
    let drive = vec![Series {
        name: "drive torque".into(),
        points: torque.clone(),
    }];
    let along: Vec<Series> = times
        .iter()
        .zip(&sections)
        .skip(1)
        .map(|(t, s)| Series {
            name: format!("t = {t:.0} s"),
            points: s.iter().map(|p| (p.x, p.moment)).collect(),
        })
        .collect();
    if let Err(e) = plot(
        &dir.join("loads"),
        &[
            Panel {
                title: "Root bending moment the hub applies to the blade",
                xlabel: "t (s)",
                ylabel: "moment (N m)",
                series: &moment,
                axes: Axes::Linear,
            },
            Panel {
                title: "Drive torque imposing the spin-up (hub inertia not included)",
                xlabel: "t (s)",
                ylabel: "torque (N m)",
                series: &drive,
                axes: Axes::Linear,
            },
            Panel {
                title: "Bending moment along the span at the snapshot times",
                xlabel: "x (m)",
                ylabel: "moment (N m)",
                series: &along,
                axes: Axes::Linear,
            },
        ],
        png,
    ) {
        let _ = writeln!(out, "(load plot failed: {e})\n");
    }
    let (peak_m, at_m) = roots
        .iter()
        .map(|r| (r.moment.abs(), r.t))
        .fold((0.0, 0.0), |a, b| if b.0 > a.0 { b } else { a });
    let (peak_t, at_t) = torque
        .iter()
        .map(|&(t, tau)| (tau.abs(), t))
        .fold((0.0, 0.0), |a, b| if b.0 > a.0 { b } else { a });
    let _ = writeln!(
        out,
        "The generated 16-element blade (model 3) on the benchmark spin-up, `simulate()`'s \
         defaults. [`snapshots.svg`](snapshots.svg), [`snapshots.png`](snapshots.png): the blade \
         seen from above in the inertial frame at t = {} s, coloured from blue (early) to red \
         (late), displacements drawn {DEFLECTION_SCALE} times their size (`deformed_shape`, \
         interpolated by the elements' shape functions). The blade lags behind its hub while \
         the hub accelerates and straightens once the rate is constant.{}\n\n\
         [`loads.svg`](loads.svg), [`loads.png`](loads.png), [`root_loads.csv`](root_loads.csv), \
         [`drive_torque.csv`](drive_torque.csv), [`section_loads.csv`](section_loads.csv): the \
         root bending moment (largest {peak_m:.1} N m at t = {at_m:.2} s), the drive torque \
         (largest {peak_t:.1} N m at t = {at_t:.2} s) and the bending moment along the span at \
         the snapshot times (`section_loads`, from the elements' equations).\n",
        SNAPSHOTS.map(|t| format!("{t}")).join(", "),
        if animated {
            " [`spin_up.gif`](spin_up.gif): the spin-up animated, a frame per 0.1 s shown for \
             50 ms, the thin line the rigid blade at the same hub angle."
        } else {
            ""
        }
    );
    out
}
