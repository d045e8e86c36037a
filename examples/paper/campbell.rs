//! Modes of the spinning blade and its Campbell diagram: the generated 16-element model 3 blade
//! linearised about its centrifugal equilibrium (`Assembly::modes`, `Assembly::campbell`), with
//! and without the Coriolis coupling; the crossings with the engine orders 1P, 2P, 3P; and, at
//! high speed, where the first axial mode meets the bending modes.

use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

use flexbeam::modal::{Campbell, ModalOptions, Mode};
use flexbeam::{Assembly, ElementKernel};
use plotters::prelude::*;

use crate::common::Table;
use crate::plot::COLORS;

const SOUTHWELL: ModalOptions = ModalOptions {
    coriolis: false,
    damping: true,
};

/// The first three bending frequencies and the first axial one.
fn summary(modes: &[Mode]) -> Vec<(String, f64)> {
    let bending = modes.iter().filter(|m| m.axial_fraction < 0.5).take(3);
    let axial = modes.iter().find(|m| m.axial_fraction >= 0.5);
    bending
        .enumerate()
        .map(|(i, m)| (format!("bending {}", i + 1), m.frequency))
        .chain(axial.map(|m| ("axial 1".to_string(), m.frequency)))
        .collect()
}

fn rates(to: f64, step: f64) -> Vec<f64> {
    let n = (to / step).round() as usize;
    (0..=n).map(|i| i as f64 * step).collect()
}

/// The report section; writes `campbell.csv`, `campbell_high.csv` and their plots.
pub fn campbell<K: ElementKernel>(dir: &Path, png: bool, blade: &Assembly<K>) -> String {
    let mut out = String::new();
    let mut table = Table::new(&[
        "rate (rad/s)",
        "mode",
        "Southwell (rad/s)",
        "with Coriolis (rad/s)",
        "Coriolis shift",
    ]);
    // The relative Coriolis shifts at 6 rad/s: the bending modes' and the axial one's.
    let (mut bending_shifts, mut axial_shift) = (Vec::new(), None);
    // The first bending mode's Southwell frequencies at rest and at 6 rad/s.
    let mut first = Vec::new();
    let southwell_rates = [0.0, 6.0];
    for omega in southwell_rates {
        let lin = blade
            .linearize(omega)
            .expect("the blade has an equilibrium");
        let plain = summary(&lin.modes(SOUTHWELL).expect("modes"));
        let coupled = summary(&lin.modes(ModalOptions::default()).expect("modes"));
        first.extend(plain.first().map(|(_, w)| *w));
        for ((name, w), (_, wc)) in plain.iter().zip(&coupled) {
            if omega > 0.0 {
                let shift = (wc - w) / w;
                if name.starts_with("axial") {
                    axial_shift = Some(shift);
                } else {
                    bending_shifts.push(shift);
                }
            }
            table.push(vec![
                format!("{omega}"),
                name.clone(),
                format!("{w:.6}"),
                format!("{wc:.6}"),
                format!("{:.2e}", (wc - w) / w),
            ]);
        }
    }
    let _ = writeln!(
        out,
        "The blade (model 3, 16 Timoshenko elements, generated) linearised about its steady \
         centrifugal equilibrium at a constant rate: `M x'' + G x' + K x = 0` with the Coriolis \
         matrix `G`, solved as a gyroscopic eigenproblem (`flexbeam::modal`: the Southwell modes \
         as a basis, scaled so that the state matrix's norm is the highest frequency, then the \
         Hermitian eigenproblem). Without Coriolis the frequencies are Southwell's, those of \
         `examples/frequencies.rs` (to 1e-9, `cargo test --test modes`). The Coriolis coupling \
         of bending with the axial motion shifts the bending frequencies at 6 rad/s by {} \
         relative (the first the most) and the axial one by {}:\n\n{}",
        bending_shifts
            .iter()
            .map(|s| format!("{s:.2e}"))
            .collect::<Vec<_>>()
            .join(", "),
        axial_shift.map_or("(no axial mode)".to_string(), |s| format!("{s:+.2e}")),
        table.markdown()
    );
    // Southwell's coefficient of the first mode from the two rates: `w^2 = w0^2 + k Omega^2`.
    let stiffening = match first[..] {
        [w0, w6] => (w6 * w6 - w0 * w0) / (southwell_rates[1] * southwell_rates[1]),
        _ => f64::NAN,
    };

    // Low speed: the first four modes against the engine orders.
    let low = rates(15.0, 0.1);
    let start = Instant::now();
    let c = blade
        .campbell(&low, 4, ModalOptions::default())
        .expect("the sweep has equilibria");
    let seconds = start.elapsed().as_secs_f64();
    c.write_csv(dir.join("campbell.csv"))
        .expect("cannot write campbell.csv");
    let crossings = c.crossings(&[1, 2, 3]);
    let mut ct = Table::new(&["engine order", "mode", "rate (rad/s)", "frequency (rad/s)"]);
    for x in &crossings {
        ct.push(vec![
            format!("{}P", x.order),
            format!("{}", x.mode + 1),
            format!("{:.4}", x.rate),
            format!("{:.4}", x.frequency),
        ]);
    }
    if let Err(e) = plot(
        &dir.join("campbell"),
        png,
        "Campbell diagram: blade, model 3, 16 elements, Coriolis included",
        &c,
        &[1, 2, 3],
        &crossings,
        Some(50.0),
    ) {
        eprintln!("campbell plot: {e}");
    }
    let _ = writeln!(
        out,
        "\n[`campbell.csv`](campbell.csv) (`omega_rad_s,mode,frequency_rad_s`), \
         [`campbell.svg`](campbell.svg), [`campbell.png`](campbell.png): the first four modes \
         from 0 to 15 rad/s in steps of 0.1 rad/s ({} rates, {seconds:.2} s; the plot shows the \
         two below 50 rad/s), with the engine orders 1P, 2P, 3P and their crossings (circles), \
         located by linear interpolation between rates. The first in-plane mode stiffens only \
         weakly (`w^2 = w0^2 + {stiffening:.3} Omega^2` from 0 to 6 rad/s; 0.193 at low speed, \
         the classical Southwell coefficient less the in-plane 1), so it meets 1P at {:.2} rad/s, \
         where a once-per-revolution excitation (gravity on a horizontal-axis rotor) is \
         resonant, and stays below it at higher rates.\n\n{}",
        low.len(),
        crossings
            .iter()
            .find(|x| x.order == 1 && x.mode == 0)
            .map_or(f64::NAN, |x| x.rate),
        ct.markdown()
    );

    // High speed: the axial mode among the bending modes.
    let high = rates(70.0, 0.5);
    let start = Instant::now();
    let h = blade
        .campbell(&high, 10, ModalOptions::default())
        .expect("the sweep has equilibria");
    let seconds = start.elapsed().as_secs_f64();
    h.write_csv(dir.join("campbell_high.csv"))
        .expect("cannot write campbell_high.csv");
    if let Err(e) = plot(
        &dir.join("campbell_high"),
        png,
        "Campbell diagram to 70 rad/s: the first axial mode among the bending modes",
        &h,
        &[],
        &[],
        None,
    ) {
        eprintln!("campbell plot: {e}");
    }
    let _ = writeln!(
        out,
        "\n[`campbell_high.csv`](campbell_high.csv), [`campbell_high.svg`](campbell_high.svg), \
         [`campbell_high.png`](campbell_high.png): the first ten modes to 70 rad/s ({} rates, \
         {seconds:.2} s). Modes are followed by the correlation of their shapes (MAC) from one \
         rate to the next, halving a step where it falls below 0.9, not by frequency order. \
         {}\n",
        high.len(),
        axial_story(&h)
    );
    out
}

/// What happens to the track that starts as the first axial mode: where its character
/// changes (a veering with the neighbouring bending branch) or that it crosses the bending
/// modes keeping it.
fn axial_story(c: &Campbell) -> String {
    let Some(axial) = c.tracks.iter().position(|t| t.axial_fractions[0] > 0.5) else {
        return "No axial mode among the tracked ones.".into();
    };
    let t = &c.tracks[axial];
    let mut s = String::new();
    // Crossings kept by shape: a bending track passing the axial one from below.
    for (m, other) in c.tracks.iter().enumerate() {
        if m == axial {
            continue;
        }
        for i in 1..c.rates.len() {
            let below = other.frequencies[i - 1] < t.frequencies[i - 1];
            let above = other.frequencies[i] > t.frequencies[i];
            if below && above && t.axial_fractions[i] > 0.5 {
                let _ = write!(
                    s,
                    "Bending track {} crosses the axial track between {} and {} rad/s (near \
                     {:.1} rad/s); the axial track keeps its character there (axial fraction \
                     {:.2}). ",
                    m + 1,
                    c.rates[i - 1],
                    c.rates[i],
                    t.frequencies[i],
                    t.axial_fractions[i]
                );
            }
        }
    }
    if let Some(i) = t.axial_fractions.iter().position(|&f| f < 0.5) {
        // A veering: the closest approach of the axial track to its nearest neighbour there.
        let (gap, m, at) = c
            .tracks
            .iter()
            .enumerate()
            .filter(|(m, _)| *m != axial)
            .flat_map(|(m, o)| {
                (i.saturating_sub(4)..(i + 4).min(c.rates.len()))
                    .map(move |k| ((o.frequencies[k] - t.frequencies[k]).abs(), m, k))
            })
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .expect("other tracks");
        let _ = write!(
            s,
            "Near {} rad/s the axial track veers with bending track {}: the two branches come \
             within {gap:.2} rad/s of each other (at {} rad/s, {:.1} rad/s) and repel, each \
             track staying on its branch while the shapes exchange character (the axial track's \
             axial fraction falls to {:.2} by {} rad/s, track {}'s rises to {:.2}).",
            c.rates[i],
            m + 1,
            c.rates[at],
            t.frequencies[at],
            t.axial_fractions[c.rates.len() - 1],
            c.rates[c.rates.len() - 1],
            m + 1,
            c.tracks[m].axial_fractions[c.rates.len() - 1],
        );
    }
    s
}

fn plot(
    stem: &Path,
    png: bool,
    title: &str,
    c: &Campbell,
    orders: &[u32],
    crossings: &[flexbeam::modal::Crossing],
    y_max: Option<f64>,
) -> Result<(), Box<dyn std::error::Error>> {
    let size = (960, 620);
    draw(
        SVGBackend::new(&stem.with_extension("svg"), size).into_drawing_area(),
        (title, c, orders, crossings, y_max),
    )?;
    if png {
        draw(
            BitMapBackend::new(&stem.with_extension("png"), size).into_drawing_area(),
            (title, c, orders, crossings, y_max),
        )?;
    }
    Ok(())
}

/// What one figure shows: title, diagram, engine orders, crossings, and the frequency range
/// (tracks starting above it are left out).
type Figure<'a> = (
    &'a str,
    &'a Campbell,
    &'a [u32],
    &'a [flexbeam::modal::Crossing],
    Option<f64>,
);

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    (title, c, orders, crossings, y_max): Figure,
) -> Result<(), Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let x1 = *c.rates.last().unwrap_or(&1.0);
    let shown = |t: &&flexbeam::modal::Track| y_max.is_none_or(|y| t.frequencies[0] < y);
    let top = c
        .tracks
        .iter()
        .filter(shown)
        .flat_map(|t| t.frequencies.iter().copied())
        .fold(0.0f64, f64::max)
        * 1.05;
    let y1 = y_max.map_or(top, |y| y.min(top));
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(75)
        .build_cartesian_2d(0.0..x1, 0.0..y1)?;
    chart
        .configure_mesh()
        .x_desc("rate Omega (rad/s)")
        .y_desc("frequency (rad/s)")
        .label_style(("sans-serif", 14))
        .draw()?;
    for &k in orders {
        let k = f64::from(k);
        let end = x1.min(y1 / k);
        chart
            .draw_series(DashedLineSeries::new(
                vec![(0.0, 0.0), (end, k * end)],
                6,
                4,
                BLACK.mix(0.5).stroke_width(1),
            ))?
            .label(format!("{k}P"))
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.mix(0.5)));
        // The order written at the line's end, inside the plot.
        let at = 0.93 * end;
        chart.draw_series(std::iter::once(Text::new(
            format!("{k}P"),
            (at, k * at),
            ("sans-serif", 15),
        )))?;
    }
    for (m, t) in c.tracks.iter().enumerate().filter(|(_, t)| shown(t)) {
        let color = COLORS[m % COLORS.len()];
        let pts: Vec<(f64, f64)> = c
            .rates
            .iter()
            .copied()
            .zip(t.frequencies.iter().copied())
            .collect();
        chart
            .draw_series(LineSeries::new(pts, color.stroke_width(2)))?
            .label(format!("mode {}", m + 1))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
    }
    chart.draw_series(
        crossings
            .iter()
            .map(|x| Circle::new((x.rate, x.frequency), 5, BLACK.stroke_width(2))),
    )?;
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()?;
    root.present()?;
    Ok(())
}
