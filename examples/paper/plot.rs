//! Line plots of the report, written as SVG and PNG with plotters (linear or log-log axes).

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

/// One curve of a plot.
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
}

/// Axis scaling of a plot.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Axes {
    Linear,
    LogLog,
}

/// Registers DejaVu Sans (or the first font found) for text; returns false when none exists, in
/// which case only SVG files are written.
pub fn register_font() -> bool {
    let candidates = [
        "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
        "/usr/share/fonts/TTF/DejaVuSans.ttf",
        "/usr/share/fonts/dejavu/DejaVuSans.ttf",
        "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
    ];
    for path in candidates {
        if let Ok(bytes) = std::fs::read(path) {
            let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
            if plotters::style::register_font("sans-serif", FontStyle::Normal, bytes).is_ok() {
                return true;
            }
        }
    }
    false
}

/// The palette of every plot of the report.
pub const COLORS: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

fn bounds(series: &[Series], axes: Axes) -> ((f64, f64), (f64, f64)) {
    let ok = |v: f64| v.is_finite() && (axes == Axes::Linear || v > 0.0);
    let pts = series
        .iter()
        .flat_map(|s| s.points.iter())
        .filter(|p| ok(p.0) && ok(p.1));
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y) in pts {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if x0 > x1 {
        return ((0.0, 1.0), (0.0, 1.0));
    }
    let pad = |a: f64, b: f64| {
        if axes == Axes::LogLog {
            (a / 1.5, b * 1.5)
        } else {
            let d = (b - a).max(1e-12);
            (a - 0.05 * d, b + 0.05 * d)
        }
    };
    (pad(x0, x1), pad(y0, y1))
}

/// One chart of a figure.
pub struct Panel<'a> {
    pub title: &'a str,
    pub xlabel: &'a str,
    pub ylabel: &'a str,
    pub series: &'a [Series],
    pub axes: Axes,
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    title: &str,
    xlabel: &str,
    ylabel: &str,
    series: &[Series],
    axes: Axes,
) -> Result<(), Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    let ((x0, x1), (y0, y1)) = bounds(series, axes);
    let mut builder = ChartBuilder::on(&root);
    builder
        .caption(title, ("sans-serif", 22))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(75);
    let ok = |v: f64| v.is_finite() && (axes == Axes::Linear || v > 0.0);
    let log_label = |v: &f64| format!("{v:.0e}");
    macro_rules! body {
        ($chart:expr) => {{
            let mut chart = $chart;
            let mut mesh = chart.configure_mesh();
            mesh.x_desc(xlabel)
                .y_desc(ylabel)
                .label_style(("sans-serif", 14));
            if axes == Axes::LogLog {
                mesh.x_label_formatter(&log_label)
                    .y_label_formatter(&log_label);
            }
            mesh.draw()?;
            for (i, s) in series.iter().enumerate() {
                let color = COLORS[i % COLORS.len()];
                let pts: Vec<(f64, f64)> = s
                    .points
                    .iter()
                    .copied()
                    .filter(|p| ok(p.0) && ok(p.1))
                    .collect();
                chart
                    .draw_series(LineSeries::new(pts.clone(), color.stroke_width(2)))?
                    .label(s.name.clone())
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                    });
                if axes == Axes::LogLog {
                    chart.draw_series(pts.iter().map(|&p| Circle::new(p, 3, color.filled())))?;
                }
            }
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font(("sans-serif", 14))
                .draw()?;
        }};
    }
    match axes {
        Axes::Linear => body!(builder.build_cartesian_2d(x0..x1, y0..y1)?),
        Axes::LogLog => {
            body!(builder.build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())?)
        }
    }
    Ok(())
}

fn draw_panels<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    panels: &[Panel],
) -> Result<(), Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    for (area, p) in root.split_evenly((panels.len(), 1)).into_iter().zip(panels) {
        draw(area, p.title, p.xlabel, p.ylabel, p.series, p.axes)?;
    }
    root.present()?;
    Ok(())
}

/// Writes a figure of stacked panels as `<stem>.svg` and, when a font is available,
/// `<stem>.png`.
pub fn plot(stem: &Path, panels: &[Panel], png: bool) -> Result<(), Box<dyn std::error::Error>> {
    let size = (960, 520 * panels.len() as u32);
    draw_panels(
        SVGBackend::new(&stem.with_extension("svg"), size).into_drawing_area(),
        panels,
    )?;
    if png {
        draw_panels(
            BitMapBackend::new(&stem.with_extension("png"), size).into_drawing_area(),
            panels,
        )?;
    }
    Ok(())
}

/// Writes a single-panel figure as `<stem>.svg` and, when a font is available, `<stem>.png`.
pub fn line_plot(
    stem: &Path,
    title: &str,
    xlabel: &str,
    ylabel: &str,
    series: &[Series],
    axes: Axes,
    png: bool,
) -> Result<(), Box<dyn std::error::Error>> {
    plot(
        stem,
        &[Panel {
            title,
            xlabel,
            ylabel,
            series,
            axes,
        }],
        png,
    )
}
