//! The blade as a cantilever column under loads: the modes about its loaded static equilibrium
//! (`Assembly::equilibrium_modes`) against the classical critical loads (Euler's dead tip load,
//! Greenhill's self-weight, Beck's follower load), and the first two modes against the load.

use std::fmt::Write as _;
use std::path::Path;

use flexbeam::assembly::{Gravity, LoadFrame, StaticOptions, TipLoad};
use flexbeam::modal::{growth_rate, ModalOptions, Mode, ModeKind};
use flexbeam::{Assembly, BeamParams, ElementKernel};
use flexbeam_testkit::numbers::bisect_to;

use crate::common::{write, Table};
use crate::plot::{plot, Axes, Panel, Series};

/// `E I`, `L` and `rho A` of the benchmark section.
fn section() -> (f64, f64, f64) {
    let p = BeamParams::default();
    (
        p.youngs_modulus * p.second_moment,
        p.length,
        p.mass_per_length,
    )
}

/// The modes of `blade` at rest under a compressive tip load `beta E I / L^2` in `frame`.
fn tip_loaded<K: ElementKernel + Clone>(
    blade: &Assembly<K>,
    beta: f64,
    frame: LoadFrame,
) -> Vec<Mode> {
    let (ei, l, _) = section();
    let mut a = blade.clone();
    a.set_tip_load(Some(
        TipLoad::constant(-beta * ei / (l * l), 0.0, 0.0).in_frame(frame),
    ))
    .expect("a finite load");
    a.equilibrium_modes(&StaticOptions::default(), ModalOptions::default())
        .expect("the column has modes")
}

/// The modes of `blade` standing under its own weight, `gamma = rho A g L^3 / E I`.
fn standing<K: ElementKernel + Clone>(blade: &Assembly<K>, gamma: f64) -> Vec<Mode> {
    let (ei, l, rho_a) = section();
    let mut a = blade.clone();
    a.set_gravity(Gravity {
        x: -gamma * ei / (rho_a * l.powi(3)),
        y: 0.0,
    })
    .expect("a finite gravity");
    a.equilibrium_modes(&StaticOptions::default(), ModalOptions::default())
        .expect("the column has modes")
}

/// The least load in `[lo, hi]` whose growth rate exceeds 1e-6 rad/s (a stable column's
/// real parts are rounding, zero on the conservative loads' Hermitian path), to 1e-7
/// relative, and how the column loses stability there: the kind of the fastest-growing mode
/// just past it (divergence, or flutter for an oscillating one).
fn onset(modes: impl Fn(f64) -> Vec<Mode>, lo: f64, hi: f64) -> (f64, &'static str) {
    let excess = |load: f64| growth_rate(&modes(load)) - 1e-6;
    assert!(
        excess(lo) <= 0.0 && excess(hi) > 0.0,
        "the critical load is not bracketed by [{lo}, {hi}]"
    );
    let critical = bisect_to(excess, lo, hi, 1e-7);
    let past = modes(1.001 * critical);
    let fastest = past
        .iter()
        .max_by(|a, b| a.eigenvalue.re.total_cmp(&b.eigenvalue.re))
        .expect("modes");
    let kind = match fastest.kind {
        ModeKind::Oscillating => "flutter",
        ModeKind::Divergent => "divergence",
        ModeKind::Overdamped => "overdamped growth",
        ModeKind::Neutral => "a neutral mode",
    };
    (critical, kind)
}

/// The report section; writes `column_stability.csv` and `column_stability.svg` (and `.png`).
pub fn buckling<K: ElementKernel + Clone>(dir: &Path, png: bool, blade: &Assembly<K>) -> String {
    let mut out = String::new();
    // pi^2 / 4; (9/4) j^2 with j = 1.8663508589 the first zero of J_-1/3; Beck's 20.05095
    // where the two lowest roots of the follower column's frequency equation merge.
    let euler = std::f64::consts::PI.powi(2) / 4.0;
    let greenhill = 2.25 * 1.866_350_858_9_f64.powi(2);
    let beck = 20.050_95;
    let cases = [
        (
            "dead compressive tip load (Euler), `P L^2 / E I`",
            euler,
            onset(|b| tip_loaded(blade, b, LoadFrame::Floating), 1.0, 4.0),
        ),
        (
            "own weight, standing (Greenhill), `rho A g L^3 / E I`",
            greenhill,
            onset(|g| standing(blade, g), 5.0, 10.0),
        ),
        (
            "compressive follower tip load (Beck), `P L^2 / E I`",
            beck,
            onset(|b| tip_loaded(blade, b, LoadFrame::Follower), 15.0, 25.0),
        ),
    ];
    let mut table = Table::new(&["load", "classical", "flexbeam", "difference", "instability"]);
    for (name, classical, (computed, kind)) in cases {
        table.push(vec![
            name.to_string(),
            format!("{classical:.5}"),
            format!("{computed:.5}"),
            format!("{:+.1e}", computed / classical - 1.0),
            kind.to_string(),
        ]);
    }
    // Euler's load of the cantilever against the section's shear stiffness.
    let p = BeamParams::default();
    let (ei, l, _) = section();
    let slender = euler * ei / (l * l) / (p.kappa_g() * p.area);
    let _ = writeln!(
        out,
        "The generated 16-element model 3 blade at rest as a cantilever column, linearised about \
         its static equilibrium under each load (`Assembly::linearize_equilibrium`: the loads' \
         prestress and their own stiffness in `K`, a follower load's non-symmetric). The \
         critical load is the least one at which a mode grows (bisection on the largest real \
         part); the instability is the kind of the fastest-growing mode just past it. The \
         section is slender (`P_E / kappa G A = {slender:.1e}`), so the differences are of that order \
         or come from the discretisation: the self-weight's axial force is the elements' mean, \
         a second-order error in the element length that `tests/loaded_modes.rs` extrapolates \
         away (7.83718 from 16 and 32 elements).\n\n{}",
        table.markdown()
    );
    // The first two modes against the load, dead and follower.
    let mut csv = String::from("load,p_l2_over_ei,mode,re_rad_s,im_rad_s\n");
    let mut frequency: Vec<Series> = Vec::new();
    let mut rate: Vec<Series> = Vec::new();
    for (name, frame) in [
        ("dead", LoadFrame::Floating),
        ("follower", LoadFrame::Follower),
    ] {
        let (mut w1, mut w2, mut growing) = (Vec::new(), Vec::new(), Vec::new());
        for step in 0..=100 {
            let beta = 0.25 * f64::from(step);
            let modes = tip_loaded(blade, beta, frame);
            for (k, mode) in modes.iter().take(2).enumerate() {
                let l = mode.eigenvalue;
                let _ = writeln!(csv, "{name},{beta},{},{:.6},{:.6}", k + 1, l.re, l.im);
            }
            w1.push((beta, modes[0].eigenvalue.im));
            w2.push((beta, modes[1].eigenvalue.im));
            // Past the merging the two roots share a frequency and their order is arbitrary:
            // the growth rate is the largest real part.
            growing.push((beta, growth_rate(&modes)));
        }
        for (k, points) in [w1, w2].into_iter().enumerate() {
            frequency.push(Series {
                name: format!("{name}, mode {}", k + 1),
                points,
            });
        }
        rate.push(Series {
            name: name.to_string(),
            points: growing,
        });
    }
    write(&dir.join("column_stability.csv"), &csv);
    let panels = [
        Panel {
            title: "Frequency of the first two modes (Im lambda)",
            xlabel: "tip load P L^2 / E I",
            ylabel: "rad/s",
            series: &frequency,
            axes: Axes::Linear,
        },
        Panel {
            title: "Growth rate (largest Re lambda): divergence past Euler's, flutter past Beck's",
            xlabel: "tip load P L^2 / E I",
            ylabel: "1/s",
            series: &rate,
            axes: Axes::Linear,
        },
    ];
    if let Err(e) = plot(&dir.join("column_stability"), &panels, png) {
        let _ = writeln!(out, "\n(plot failed: {e})");
    }
    let _ = writeln!(
        out,
        "\n[`column_stability.csv`](column_stability.csv), \
         [`column_stability.svg`](column_stability.svg), \
         [`column_stability.png`](column_stability.png): the first two modes against the tip \
         load, and the largest growth rate over all modes. A dead load takes the first \
         frequency to zero at Euler's load, past which the column diverges (and the second \
         at `9 pi^2 / 4 = 22.2`); a follower load does not: it brings the first two \
         frequencies together until they merge, past which one of the pair grows while it \
         oscillates.\n"
    );
    out
}
