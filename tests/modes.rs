//! Modes and Campbell diagrams of every beam system (`Assembly::modes`, `Assembly::campbell`):
//! the linearisation about the centrifugal equilibrium at a constant rate, Coriolis coupling
//! included.
//!
//! - Without Coriolis the first two in-plane frequencies are those of the spinning uniform
//!   cantilever's exact solution (Frobenius's power series) at rates up to 12 rad/s: within
//!   2.8e-5 on 16 Euler-Bernoulli elements, converging with the mesh to the centrifugal
//!   stretch the linear theory leaves out (5.5e-6 on 64 elements).
//! - Without Coriolis the frequencies are Southwell's: the generated and the numeric beam give
//!   those of `numeric::modal::modes` (what `examples/frequencies.rs` prints) to 1e-9, and the
//!   first Southwell coefficient `K_1 = (w^2 - w_0^2) / Omega^2 + 1` is 1.193 at low speed and
//!   1.165 at 6 rad/s. Model 1 beyond its first bending frequency is reported divergent with the
//!   growth rate `sqrt(Omega^2 - w_0^2)`. With the centrifugal tension's linear variation along
//!   each element the coefficient is converged on 4 elements (1.3 % high with the mean tension).
//! - With Coriolis the first frequency is checked against the integrator: a run started in the
//!   complex mode's real part vibrates at the mode's frequency, measured from the tip's zero
//!   crossings over 16 periods, to 1e-7 (1.8e-8 measured, the amplitude's nonlinear shift; the
//!   Coriolis shift is 1.2e-4, so the check tells the two apart by a factor of 1000).
//! - Mass-proportional damping `C = a M` without Coriolis: `lambda = -a/2 + i sqrt(w^2 - a^2/4)`.
//! - A kernel without an analytic Jacobian (finite differences) gives the analytic kernel's
//!   frequencies to 1e-10 (5.7e-13 measured on the first).
//! - A free hub (`FreeAssembly::modes`, the hub eliminated at constant angular momentum): an
//!   infinitely heavy hub gives the prescribed rotation's frequencies (1e-9); a massless hub at
//!   rest is the same elements with the root section released (1e-9), close to the pinned-free
//!   beam's closed form (within twice the rotary-inertia estimate); at 6 rad/s with a light hub
//!   a run started in the first mode vibrates at its frequency (1e-7, 1.4e-8 measured).
//! - The Campbell diagram follows modes by shape: without Coriolis the first axial mode crosses
//!   the bending mode below it (the eighth, near 36 rad/s; checked within 30-42 rad/s), where
//!   the frequency order of the two swaps while each track keeps its character; with Coriolis
//!   the axial mode and the bending mode below it veer (the seventh, near 56 rad/s; checked:
//!   a closest approach of 0.1 to 2 rad/s within 52-60 rad/s) and each track stays on its
//!   branch (continuous frequencies, the shapes' characters exchanged smoothly).

use approx::assert_relative_eq;
use flexbeam::modal::{ModalOptions, Mode, ModeKind};
use flexbeam::numeric::free::{FreeHub, NumericFreeBeam};
use flexbeam::numeric::modal::{generalized_modes, modes};
use flexbeam::numeric::{NumericBeam, NumericConfig};
use flexbeam::prelude::*;
use flexbeam::Damping;
use flexbeam_testkit::numbers::bisect;
use nalgebra::DMatrix;

beam_system! {
    /// The benchmark blade (model 3, Timoshenko) on 16 elements.
    struct Blade16 {
        elements: 16,
    }
    /// The benchmark blade on 4 elements at a constant 6 rad/s.
    struct Spinning {
        elements: 4,
        rotation: constant(6.0),
    }
    /// The same with the Jacobian left to finite differences.
    struct SpinningFd {
        elements: 4,
        rotation: constant(6.0),
        jacobian: finite_difference,
    }
    /// The benchmark blade on 16 elements with the averaged membrane carrying the centrifugal
    /// tension's linear variation.
    struct Blade16Tension {
        elements: 16,
        membrane: averaged,
        tension: linear,
    }
    /// The same with Euler-Bernoulli elements.
    struct Blade16EbTension {
        elements: 16,
        shear: false,
        membrane: averaged,
        tension: linear,
    }
}

const SOUTHWELL: ModalOptions = ModalOptions {
    coriolis: false,
    damping: true,
};

fn numeric(elements: usize, geometric_order: u8) -> NumericBeam {
    NumericBeam::new(NumericConfig {
        elements,
        geometric_order,
        rotation: constant(0.0),
        ..NumericConfig::default()
    })
    .unwrap()
}

/// The first bending frequency of `modes` (transverse-dominated, as `bending_and_axial`).
fn first_bending(modes: &[flexbeam::modal::Mode]) -> f64 {
    modes
        .iter()
        .find(|m| m.axial_fraction < 0.5)
        .unwrap()
        .frequency
}

#[test]
fn without_coriolis_the_frequencies_are_southwells() {
    let generated = Blade16::default();
    let num = numeric(16, 2);
    for omega in [0.0, 6.0] {
        let reference = modes(&num, omega).unwrap();
        for assembly_modes in [
            generated.assembly().modes(omega, SOUTHWELL).unwrap(),
            num.assembly().modes(omega, SOUTHWELL).unwrap(),
        ] {
            assert_eq!(assembly_modes.len(), reference.len());
            for (a, b) in assembly_modes.iter().zip(&reference).take(24) {
                assert_relative_eq!(a.frequency, b.frequency, max_relative = 1e-9);
                assert_relative_eq!(a.axial_fraction, b.axial_fraction, epsilon = 1e-9);
            }
        }
    }
    // The first Southwell coefficient, defined as in the numeric formalism's tests.
    let a = generated.assembly();
    let w0 = first_bending(&a.modes(0.0, SOUTHWELL).unwrap());
    let k1 = |omega: f64| {
        let w = first_bending(&a.modes(omega, SOUTHWELL).unwrap());
        (w * w - w0 * w0) / (omega * omega) + 1.0
    };
    assert_relative_eq!(k1(0.05), 1.193, max_relative = 2e-3);
    assert_relative_eq!(k1(6.0), 1.165, max_relative = 2e-3);
}

#[test]
fn model_1_beyond_its_first_frequency_diverges() {
    let linear = numeric(16, 0);
    let a = linear.assembly();
    let w0 = first_bending(&a.modes(0.0, SOUTHWELL).unwrap());
    let spun = a.modes(6.0, SOUTHWELL).unwrap();
    let divergent: Vec<_> = spun
        .iter()
        .filter(|m| m.kind == ModeKind::Divergent)
        .collect();
    assert_eq!(divergent.len(), 1);
    // Model 1 has w^2 = w_0^2 - Omega^2 for in-plane bending (no stiffening).
    assert_relative_eq!(
        divergent[0].eigenvalue.re,
        (36.0 - w0 * w0).sqrt(),
        max_relative = 1e-8
    );
    assert_relative_eq!(divergent[0].frequency, -divergent[0].eigenvalue.re);
}

/// The tip's transverse displacement crosses zero at `t_k`; the mean period over the crossings.
fn measured_frequency(times: &[f64], v: &[f64]) -> f64 {
    let mut crossings = Vec::new();
    for i in 1..v.len() {
        if v[i - 1] != 0.0 && v[i - 1].signum() != v[i].signum() {
            let s = v[i - 1] / (v[i - 1] - v[i]);
            crossings.push(times[i - 1] + s * (times[i] - times[i - 1]));
        }
    }
    let half_periods = (crossings.len() - 1) as f64;
    std::f64::consts::PI * half_periods / (crossings[crossings.len() - 1] - crossings[0])
}

/// The start `(q, q')` of the motion `q* + Re(x e^{i w t})` in `mode`, scaled to a 0.1 mm
/// tip amplitude: `q(0) = q* + Re x`, `q'(0) = -w Im x`.
fn mode_start(equilibrium: &[f64], mode: &flexbeam::modal::Mode) -> (Vec<f64>, Vec<f64>) {
    let n = equilibrium.len();
    let scale = 1e-4 / mode.shape[n - 2].norm();
    let q = equilibrium
        .iter()
        .zip(mode.shape.iter())
        .map(|(q, x)| q + scale * x.re)
        .collect();
    let qd = mode
        .shape
        .iter()
        .map(|x| -scale * mode.frequency * x.im)
        .collect();
    (q, qd)
}

/// The frequency at which `beam` started at `y0` vibrates, measured over 16 periods of
/// `frequency` from the tip's zero crossings (Radau5 at rtol 1e-9, output every 1 ms).
fn vibrate<B: BeamModel>(beam: &mut B, y0: Vec<f64>, frequency: f64) -> f64 {
    let t_end = 16.0 * std::f64::consts::TAU / frequency + 0.5;
    let run = beam
        .simulator()
        .rtol(1e-9)
        .atol(1e-12)
        .output_step(1e-3)
        .initial_state(y0)
        .run(0.0..=t_end)
        .unwrap();
    let v: Vec<f64> = run.tip().uy().collect();
    measured_frequency(run.times(), &v)
}

#[test]
fn the_coriolis_frequency_is_the_one_the_integrator_sees() {
    let mut blade = Spinning::default();
    let lin = blade.assembly().linearize(6.0).unwrap();
    let coupled = lin.modes(ModalOptions::default()).unwrap();
    let southwell = lin.modes(SOUTHWELL).unwrap();
    let (mode, w_southwell) = (&coupled[0], southwell[0].frequency);
    let shift = (w_southwell - mode.frequency) / mode.frequency;
    assert!(shift > 1e-4 && shift < 1.5e-4, "Coriolis shift {shift:e}");

    let (mut y0, qd) = mode_start(&lin.equilibrium, mode);
    y0.extend(qd);
    let measured = vibrate(&mut blade, y0, mode.frequency);
    // 1.8e-8 measured at this 0.1 mm tip amplitude and 1.8e-6 at 1 mm: the nonlinear
    // frequency shift, quadratic in the amplitude. The crossing times interpolate a sinusoid at
    // its inflection (error of order dt^3).
    assert_relative_eq!(measured, mode.frequency, max_relative = 1e-7);
}

/// The first six of `decaying` are those of `free` under `C = a M`: the decay rate `a / 2`
/// and the frequency `sqrt(w0^2 - a^2 / 4)`.
fn assert_mass_proportional_decay(free: &[Mode], decaying: &[Mode], a: f64) {
    for (w, d) in free.iter().zip(decaying).take(6) {
        let w0 = w.frequency;
        assert_relative_eq!(d.eigenvalue.re, -a / 2.0, max_relative = 1e-8);
        assert_relative_eq!(
            d.frequency,
            (w0 * w0 - a * a / 4.0).sqrt(),
            max_relative = 1e-9
        );
    }
}

#[test]
fn mass_proportional_damping_shifts_the_eigenvalue_as_in_closed_form() {
    let a_coef = 0.4;
    let damped = NumericBeam::new(NumericConfig {
        elements: 8,
        damping: Damping::Rayleigh { a: a_coef, b: 0.0 },
        rotation: constant(0.0),
        ..NumericConfig::default()
    })
    .unwrap();
    let undamped = numeric(8, 2);
    let free = undamped.assembly().modes(3.0, SOUTHWELL).unwrap();
    let decaying = damped.assembly().modes(3.0, SOUTHWELL).unwrap();
    assert_mass_proportional_decay(&free, &decaying, a_coef);
}

/// `C = a M` with the whole mass: the tip body (mass, rotary inertia, offset) and a point
/// mass are damped like the beam, so every mode still decays at `a / 2` and rings at
/// `sqrt(w0^2 - a^2 / 4)` (the beam's share alone of `a M` gave the modes in which the
/// heavy lumped masses move a slower decay). The damping changed after the lumped masses
/// were set takes them in too.
#[test]
fn mass_proportional_damping_damps_the_lumped_masses_too() {
    let a_coef = 0.4;
    let body = TipBody {
        mass: 3.0,
        rotary_inertia: 0.4,
        offset: 0.3,
    };
    let config = |damping| NumericConfig {
        elements: 6,
        damping,
        rotation: constant(0.0),
        ..NumericConfig::default()
    };
    let attach = |beam: &mut NumericBeam| {
        beam.assembly_mut().set_tip_body(body).unwrap();
        beam.assembly_mut()
            .set_point_masses(vec![PointMass::new(2.0, 4.0)])
            .unwrap();
    };
    let mut undamped = NumericBeam::new(config(Damping::None)).unwrap();
    attach(&mut undamped);
    let mut damped = NumericBeam::new(config(Damping::Rayleigh { a: a_coef, b: 0.0 })).unwrap();
    attach(&mut damped);
    let free = undamped.assembly().modes(3.0, SOUTHWELL).unwrap();
    let decaying = damped.assembly().modes(3.0, SOUTHWELL).unwrap();
    assert_mass_proportional_decay(&free, &decaying, a_coef);
    let mut later = NumericBeam::new(config(Damping::Rayleigh { a: 0.1, b: 0.0 })).unwrap();
    attach(&mut later);
    later
        .assembly_mut()
        .set_damping(Damping::Rayleigh { a: a_coef, b: 0.0 })
        .unwrap();
    let relaid = later.assembly().modes(3.0, SOUTHWELL).unwrap();
    for (d, r) in decaying.iter().zip(&relaid).take(6) {
        assert_relative_eq!(d.eigenvalue.re, r.eigenvalue.re, max_relative = 1e-12);
    }
}

/// `C = b K` at rest: each undamped mode `w` keeps its shape, with
/// `lambda^2 + b w^2 lambda + w^2 = 0`, a vibration at `w sqrt(1 - (b w / 2)^2)` below
/// `w = 2 / b` and an overdamped mode with the slower root `(-b w^2 + w sqrt(b^2 w^2 - 4)) / 2`
/// above. With `b = 1e-3` on 8 elements the vibrations come first, from the first bending
/// mode up, then the overdamped modes, the slowest-decaying first (sorted by their zero
/// frequency, the overdamped modes came before the first bending mode).
#[test]
fn stiffness_proportional_damping_lists_the_vibrations_first() {
    let b = 1e-3;
    let damped = NumericBeam::new(NumericConfig {
        elements: 8,
        damping: Damping::Rayleigh { a: 0.0, b },
        rotation: constant(0.0),
        ..NumericConfig::default()
    })
    .unwrap();
    let undamped: Vec<f64> = numeric(8, 2)
        .assembly()
        .modes(0.0, SOUTHWELL)
        .unwrap()
        .iter()
        .map(|m| m.frequency)
        .collect();
    let modes = damped.assembly().modes(0.0, SOUTHWELL).unwrap();
    let (slow, fast): (Vec<f64>, Vec<f64>) = undamped.iter().partition(|&&w| b * w < 2.0);
    assert!(slow.len() >= 4 && fast.len() >= 4, "{undamped:?}");
    // The damped frequencies peak at `w = sqrt(2) / b` and fall to zero at `2 / b`: their
    // order is not that of the undamped ones.
    let mut ringing: Vec<f64> = slow
        .iter()
        .map(|w| w * (1.0 - (b * w / 2.0).powi(2)).sqrt())
        .collect();
    ringing.sort_by(f64::total_cmp);
    for (mode, w) in modes.iter().zip(&ringing) {
        assert_eq!(mode.kind, ModeKind::Oscillating);
        assert_relative_eq!(mode.frequency, w, max_relative = 1e-8);
    }
    let mut decay: Vec<f64> = fast
        .iter()
        .map(|w| (b * w * w - w * ((b * w).powi(2) - 4.0).sqrt()) / 2.0)
        .collect();
    decay.sort_by(f64::total_cmp);
    for (mode, rate) in modes[slow.len()..].iter().zip(&decay) {
        assert_eq!(mode.kind, ModeKind::Overdamped);
        assert_relative_eq!(-mode.eigenvalue.re, rate, max_relative = 1e-6);
    }
    assert!(first_bending(&modes) < 10.0, "{}", first_bending(&modes));
}

#[test]
fn finite_difference_kernels_give_the_analytic_frequencies() {
    let analytic = Spinning::default()
        .assembly()
        .modes(6.0, ModalOptions::default());
    let fd = SpinningFd::default()
        .assembly()
        .modes(6.0, ModalOptions::default());
    for (a, b) in analytic.unwrap().iter().zip(&fd.unwrap()) {
        assert_relative_eq!(a.frequency, b.frequency, max_relative = 1e-10);
    }
}

/// The track that starts as the first axial mode.
fn axial_track(c: &flexbeam::modal::Campbell) -> usize {
    c.tracks
        .iter()
        .position(|t| t.axial_fractions[0] > 0.5)
        .unwrap()
}

#[test]
fn the_campbell_diagram_tracks_modes_by_shape_through_a_crossing() {
    let blade = Blade16::default();
    let rates: Vec<f64> = (30..=42).map(f64::from).collect();
    let c = blade.assembly().campbell(&rates, 10, SOUTHWELL).unwrap();
    let axial = axial_track(&c);
    let t = &c.tracks[axial];
    // The axial mode stays axial (the bending and axial blocks decouple without Coriolis) ...
    assert!(t.axial_fractions.iter().all(|&f| f > 1.0 - 1e-9));
    // ... while a bending track crosses it: below it at 30 rad/s, above at 42.
    let crossing = (0..c.tracks.len())
        .find(|&m| {
            let f = &c.tracks[m].frequencies;
            m != axial && f[0] < t.frequencies[0] && f[12] > t.frequencies[12]
        })
        .expect("a bending mode crosses the axial one");
    assert_eq!(crossing, axial - 1);
    // Sorted by frequency the two would have swapped labels; by shape each track is smooth.
    for track in &c.tracks {
        assert!(track.min_correlation > 0.99, "{}", track.min_correlation);
    }
}

#[test]
fn the_campbell_diagram_follows_a_veering_without_a_swap() {
    let blade = Blade16::default();
    let rates: Vec<f64> = (0..=16).map(|i| 52.0 + 0.5 * f64::from(i)).collect();
    let c = blade
        .assembly()
        .campbell(&rates, 10, ModalOptions::default())
        .unwrap();
    let axial = axial_track(&c);
    let bending = axial - 1;
    let (lower, upper) = (&c.tracks[bending], &c.tracks[axial]);
    let gaps: Vec<f64> = (0..rates.len())
        .map(|i| upper.frequencies[i] - lower.frequencies[i])
        .collect();
    // The two branches approach and repel without crossing (an avoided crossing) ...
    let min_gap = gaps.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(min_gap > 0.1 && min_gap < 2.0, "minimum gap {min_gap}");
    assert!(gaps[0] > 5.0 * min_gap && gaps[16] > 5.0 * min_gap);
    // ... and across it the characters exchange: the lower branch ends axial.
    assert!(lower.axial_fractions[0] < 0.05 && lower.axial_fractions[16] > 0.9);
    assert!(upper.axial_fractions[0] > 0.9 && upper.axial_fractions[16] < 0.05);
    // Each branch's frequency is continuous: no step larger than the bending mode's slope
    // (about 8 rad/s per rad/s here) over the half-rad/s steps.
    for track in [lower, upper] {
        for w in track.frequencies.windows(2) {
            assert!((w[1] - w[0]).abs() < 5.0, "{w:?}");
        }
    }
}

#[test]
fn crossings_with_engine_orders_are_located() {
    let blade = Blade16::default();
    let rates: Vec<f64> = (0..=40).map(|i| 0.25 * f64::from(i)).collect();
    let c = blade
        .assembly()
        .campbell(&rates, 3, ModalOptions::default())
        .unwrap();
    let crossings = c.crossings(&[1, 2, 3]);
    let first = |order: u32| {
        crossings
            .iter()
            .find(|x| x.order == order && x.mode == 0)
            .unwrap()
            .rate
    };
    // The first mode meets kP where its frequency equals k Omega: the modes solved anew at
    // the located rate have it there, to the error of the linear interpolation over 0.25
    // rad/s steps.
    for order in [1, 2, 3] {
        let rate = first(order);
        let exact = first_bending(
            &blade
                .assembly()
                .modes(rate, ModalOptions::default())
                .unwrap(),
        );
        assert_relative_eq!(exact, f64::from(order) * rate, max_relative = 1e-3);
    }
    assert!(first(1) > 4.0 && first(1) < 4.4);
}

#[test]
fn bad_sweeps_are_errors() {
    let blade = Spinning::default();
    let a = blade.assembly();
    assert!(a.campbell(&[], 2, ModalOptions::default()).is_err());
    assert!(a.campbell(&[1.0, 0.5], 2, ModalOptions::default()).is_err());
    assert!(a
        .campbell(&[0.0, f64::NAN], 2, ModalOptions::default())
        .is_err());
    assert!(a.campbell(&[0.0, 1.0], 0, ModalOptions::default()).is_err());
    assert!(a
        .campbell(&[0.0, 1.0], 13, ModalOptions::default())
        .is_err());
    assert!(a.modes(f64::INFINITY, ModalOptions::default()).is_err());
}

fn free_beam(elements: usize, shear: bool, hub_inertia: f64) -> NumericFreeBeam {
    let config = NumericConfig {
        elements,
        shear,
        ..NumericConfig::default()
    };
    NumericFreeBeam::new(config, FreeHub::new(hub_inertia, |_, _| 0.0)).unwrap()
}

#[test]
fn a_heavy_free_hub_gives_the_prescribed_rotations_modes() {
    let free = free_beam(8, true, 1e15);
    let clamped = numeric(8, 2);
    for omega in [0.0, 6.0] {
        let a = free
            .assembly()
            .modes(omega, ModalOptions::default())
            .unwrap();
        let b = clamped
            .assembly()
            .modes(omega, ModalOptions::default())
            .unwrap();
        for (x, y) in a.iter().zip(&b).take(12) {
            assert_relative_eq!(x.frequency, y.frequency, max_relative = 1e-9);
        }
    }
}

/// The modes of the beam of `num` with node 0's axial and transverse displacements held and
/// its section free to turn: a pinned root, assembled here from the element matrices.
fn pinned_frequencies(num: &NumericBeam) -> Vec<f64> {
    use flexbeam::ElementKernel;
    let kernel = num.assembly().kernel();
    let ne = kernel.elements();
    let size = 3 * (ne + 1);
    let (mut m, mut k) = (DMatrix::zeros(size, size), DMatrix::zeros(size, size));
    for e in 0..ne {
        let (mut me, mut ke) = ([[0.0; 6]; 6], [[0.0; 6]; 6]);
        kernel.mass(e, &mut me);
        assert!(kernel.elastic_stiffness(e, &[0.0; 6], &mut ke));
        for a in 0..6 {
            for b in 0..6 {
                m[(3 * e + a, 3 * e + b)] += me[a][b];
                k[(3 * e + a, 3 * e + b)] += ke[a][b];
            }
        }
    }
    let keep: Vec<usize> = (2..size).collect();
    let m = m.select_rows(&keep).select_columns(&keep);
    let k = k.select_rows(&keep).select_columns(&keep);
    // `axial_fraction` counts the coordinates 0, 3, 6, ...: here the section angles, the
    // kept list starting at node 0's. The axial ones are those of the full numbering's
    // 3, 6, ..., kept at 1, 4, ...
    let axial = |x: &nalgebra::DVector<f64>| {
        let mx = &m * x;
        (1..keep.len())
            .step_by(3)
            .map(|j| x[j] * mx[j])
            .sum::<f64>()
            / x.dot(&mx)
    };
    generalized_modes(&k, &m)
        .unwrap()
        .iter()
        .filter(|mode| axial(&mode.shape) < 0.5)
        .map(|m| m.frequency)
        // The rigid rotation about the pin, which the free hub's constant angular momentum
        // excludes.
        .filter(|w| w.abs() > 1e-3)
        .collect()
}

#[test]
fn a_massless_hub_at_rest_pins_the_beam() {
    // With no hub inertia and no rate the root turns freely. The frame's rotation is in the
    // elements' space (v = x theta, psi = theta), so the free hub is exactly the same elements
    // with the root section released; and close to the pinned-free Euler-Bernoulli beam,
    // (beta L)^2 sqrt(E I / (rho A L^4)) with tan(beta L) = tanh(beta L), less the elements'
    // rotary inertia (about (beta r)^2 / 2 with r = sqrt(I / A): 4e-5 and 1.3e-4 for the first
    // two modes).
    let free = free_beam(16, false, 0.0);
    let modes = free.assembly().modes(0.0, SOUTHWELL).unwrap();
    let bending: Vec<f64> = modes
        .iter()
        .filter(|m| m.axial_fraction < 0.5)
        .map(|m| m.frequency)
        .collect();
    let pinned = pinned_frequencies(free.beam());
    let p = flexbeam::BeamParams::default();
    let unit = (p.youngs_modulus * p.second_moment / (p.mass_per_length * p.length.powi(4))).sqrt();
    for (k, w) in bending.iter().take(3).enumerate() {
        assert_relative_eq!(*w, pinned[k], max_relative = 1e-9);
        // The root of tan x = tanh x in ((k + 1) pi, (k + 1.5) pi), by bisection.
        let pi = std::f64::consts::PI;
        let (lo, hi) = ((k as f64 + 1.0) * pi + 0.1, (k as f64 + 1.5) * pi - 0.1);
        let root = bisect(|x| x.tan() - x.tanh(), lo, hi);
        let exact = root * root * unit;
        let rotary = 0.5 * (root / p.length).powi(2) * p.second_moment / p.area;
        assert_relative_eq!(*w, exact, max_relative = 2.0 * rotary);
    }
}

#[test]
fn a_free_hubs_frequency_is_the_one_the_integrator_sees() {
    let (omega, hub_inertia) = (6.0, 30.0);
    let mut beam = free_beam(4, true, hub_inertia);
    let lin = beam.assembly().linearize(omega).unwrap();
    let mode = lin.modes(ModalOptions::default()).unwrap()[0].clone();
    let clamped = numeric(4, 2)
        .assembly()
        .modes(omega, ModalOptions::default())
        .unwrap();
    // A hub much lighter than the blade (30 against 400 kg m^2) nearly pins the root: the
    // first vibration is close to the pinned-free beam's, far from the clamped one.
    let shift = (mode.frequency - clamped[0].frequency) / clamped[0].frequency;
    assert!(shift > 1.0, "{shift}");

    let n = lin.equilibrium.len();
    let (q, qd) = mode_start(&lin.equilibrium, &mode);
    // The hub's rate that keeps the steady spin's angular momentum.
    let a = beam.assembly();
    let mut r = vec![0.0; n];
    let m_star = a.hub_coupling(&lin.equilibrium, &mut r);
    let h_star = (hub_inertia + m_star) * omega;
    let m_tt = a.hub_coupling(&q, &mut r);
    let coupling: f64 = r.iter().zip(&qd).map(|(a, b)| a * b).sum();
    let w0 = (h_star - coupling) / (hub_inertia + m_tt);
    let mut y0 = vec![0.0];
    y0.extend(&q);
    y0.push(w0);
    y0.extend(&qd);
    let measured = vibrate(&mut beam, y0, mode.frequency);
    // 1.4e-8 measured: the nonlinear shift of the 0.1 mm amplitude, as on the clamped beam.
    assert_relative_eq!(measured, mode.frequency, max_relative = 1e-7);
}

#[test]
fn linear_tension_gives_the_southwell_coefficient_on_coarse_meshes() {
    // The first Southwell coefficient at 0.5 rad/s of chord-frame model 4 (averaged membrane,
    // Euler-Bernoulli elements): with each element's mean tension it is O(h^2) high (measured
    // +1.29 % at 4 elements, +0.078 % at 16), with the tension's linear variation it is the
    // converged value from 4 elements on (4 elements within 1.2e-7 of 64), 1.19312 against
    // the classical 1.1933.
    use flexbeam::numeric::{Membrane, GEOMETRIC_ORDER_FULL};
    let omega = 0.5;
    let k1 = |elements: usize, linear_tension: bool| {
        let beam = NumericBeam::new(NumericConfig {
            elements,
            shear: false,
            geometric_order: GEOMETRIC_ORDER_FULL,
            membrane: Membrane::Averaged,
            corotational: true,
            linear_tension,
            rotation: constant(0.0),
            ..NumericConfig::default()
        })
        .unwrap();
        let a = beam.assembly();
        let w0 = first_bending(&a.modes(0.0, SOUTHWELL).unwrap());
        let w = first_bending(&a.modes(omega, SOUTHWELL).unwrap());
        // `numeric::modal::modes` carries the tension blocks too (it took the mean tension's
        // stiffness whatever the option: K_1 1.3 % high at 4 elements).
        let numeric = modes(&beam, omega).unwrap();
        let bending = numeric.iter().find(|m| m.axial_fraction < 0.5).unwrap();
        assert_relative_eq!(bending.frequency, w, max_relative = 1e-9);
        (w * w - w0 * w0) / (omega * omega) + 1.0
    };
    let converged = k1(64, true);
    let mean = k1(4, false) / converged - 1.0;
    let linear = k1(4, true) / converged - 1.0;
    println!("K1 {converged:.6}: 4 elements, mean tension {mean:+.2e}, linear {linear:+.2e}");
    assert!(mean > 1e-2, "{mean:e}");
    assert!(linear.abs() < 1e-6, "{linear:e}");
    assert_relative_eq!(converged, 1.1933, max_relative = 2e-4);
}

/// The generalized problem of a tiny mass (1e-220: its Cholesky factor's determinant
/// underflows, which ended in a panic when the factor was inverted through it) gives the
/// frequencies `sqrt(k / m)`.
#[test]
fn a_tiny_mass_gives_its_frequencies() {
    let k = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1.0, 4.0, 9.0]));
    let m = DMatrix::<f64>::identity(3, 3) * 1e-220;
    let modes = generalized_modes(&k, &m).unwrap();
    for (mode, expect) in modes.iter().zip([1e110, 2e110, 3e110]) {
        assert_relative_eq!(mode.frequency, expect, max_relative = 1e-12);
    }
}

/// `(v''(1), v'''(1))` of the power series `v = sum a_k xi^k` from a clamped root (`a_0 = a_1 =
/// 0`, `a_2`, `a_3` given) solving the in-plane vibration of a uniform cantilever spinning about
/// its root, `v'''' = (lambda^2 / 2) ((1 - xi^2) v')' + (lambda^2 + mu^2) v` on `xi` in `[0, 1]`
/// (`lambda` the rate, `mu` the frequency, both in units of `sqrt(E I / (rho A L^4))`; the
/// tension `rho A Omega^2 (L^2 - x^2) / 2`, the in-plane centrifugal softening `-rho A Omega^2
/// v`). The equation's coefficients are polynomials, so the series converges on the whole
/// beam: Frobenius's method, as the classical tables of rotating-beam frequencies were made.
fn frobenius_tip(lambda2: f64, mu2: f64, (a2, a3): (f64, f64)) -> (f64, f64) {
    let mut a = vec![0.0; 160];
    (a[2], a[3]) = (a2, a3);
    for k in 0..a.len() - 4 {
        let kf = k as f64;
        let tension = (kf + 2.0) * (kf + 1.0) * a[k + 2] - kf * (kf + 1.0) * a[k];
        a[k + 4] = (0.5 * lambda2 * tension + (lambda2 + mu2) * a[k])
            / ((kf + 1.0) * (kf + 2.0) * (kf + 3.0) * (kf + 4.0));
    }
    a.iter().enumerate().fold((0.0, 0.0), |(m, q), (k, c)| {
        let kf = k as f64;
        (
            m + kf * (kf - 1.0) * c,
            q + kf * (kf - 1.0) * (kf - 2.0) * c,
        )
    })
}

/// The first `count` in-plane bending frequencies `mu` of the spinning uniform cantilever at
/// the rate `lambda` (units as [`frobenius_tip`]): the zeros of the determinant of the free
/// tip's conditions `v''(1) = v'''(1) = 0` over the two root solutions, bracketed on a grid of
/// 0.01 and bisected.
fn frobenius_frequencies(lambda: f64, count: usize) -> Vec<f64> {
    let det = |mu: f64| {
        let (l2, m2) = (lambda * lambda, mu * mu);
        let (ma, qa) = frobenius_tip(l2, m2, (1.0, 0.0));
        let (mb, qb) = frobenius_tip(l2, m2, (0.0, 1.0));
        ma * qb - mb * qa
    };
    let mut roots = Vec::new();
    let mut mu = 0.5;
    while roots.len() < count {
        if det(mu) * det(mu + 0.01) <= 0.0 {
            roots.push(bisect(det, mu, mu + 0.01));
        }
        mu += 0.01;
    }
    roots
}

/// The first two in-plane bending frequencies without Coriolis coupling, against the exact
/// solution of the spinning uniform cantilever (Frobenius's power series, which at rest gives
/// the classical `(1.87510)^2` and `(4.69409)^2`), at rates up to 12 rad/s (11 in the units of
/// the series), with the averaged membrane and the tension's linear variation:
///
/// - Euler-Bernoulli elements with the axial stiffness raised a hundredfold (the linear theory
///   leaves out the centrifugal stretch, which model 3 carries: a root strain of 3.1e-4 at
///   12 rad/s on the benchmark's section): the generated 16 elements within 2.8e-5 (measured,
///   at 12 rad/s; 1.5e-8 at rest, from above), and in the numeric formalism the gap falls from
///   3.4e-4 on 8 elements to 6.8e-6 on 32 and 5.5e-6 on 64, where it is the stretch left (a
///   root strain of 3.1e-6);
/// - the benchmark's Timoshenko elements with their own section: within 3.3e-4, the shear
///   and rotary inertia the Euler-Bernoulli theory leaves out (`r / L = 2.2e-3`): at rest they
///   lower the first frequency by 4.8e-5 and the second by 3.3e-4 (`(beta_2 r)^2 (1 + E /
///   (kappa G)) / 2 = 2.3e-4` to leading order); at 12 rad/s the stretch adds its share.
#[test]
fn in_plane_frequencies_are_the_spinning_cantilevers_exact_ones() {
    let at_rest = frobenius_frequencies(0.0, 2);
    assert_relative_eq!(
        at_rest[0],
        1.875_104_068_711_96_f64.powi(2),
        max_relative = 1e-12
    );
    assert_relative_eq!(
        at_rest[1],
        4.694_091_132_974_17_f64.powi(2),
        max_relative = 1e-12
    );
    let stiff = BeamParams {
        area: 4e-2,
        ..BeamParams::default()
    };
    let unit = (stiff.youngs_modulus * stiff.second_moment
        / (stiff.mass_per_length * stiff.length.powi(4)))
    .sqrt();
    // The largest relative gap of the first two bending frequencies over `rates` (each rate's
    // printed).
    let gap = |modes: &dyn Fn(f64) -> Vec<Mode>, rates: &[f64]| {
        rates.iter().fold(0.0f64, |g, &omega| {
            let exact = frobenius_frequencies(omega / unit, 2);
            let bending: Vec<f64> = modes(omega)
                .iter()
                .filter(|m| m.axial_fraction < 0.5)
                .map(|m| m.frequency / unit)
                .take(2)
                .collect();
            let gaps: Vec<f64> = bending
                .iter()
                .zip(&exact)
                .map(|(fe, ex)| (fe - ex) / ex)
                .collect();
            let gaps_text: Vec<String> = gaps.iter().map(|e| format!("{e:.1e}")).collect();
            println!("{omega} rad/s: exact {exact:.6?}, relative gaps {gaps_text:?}");
            gaps.iter().fold(g, |g, e| g.max(e.abs()))
        })
    };
    let rates = [0.0, 3.0, 6.0, 12.0];
    let generated = Blade16EbTension::new(stiff).unwrap();
    let g = gap(
        &|w| generated.assembly().modes(w, SOUTHWELL).unwrap(),
        &rates,
    );
    let timoshenko = Blade16Tension::default();
    let t = gap(
        &|w| timoshenko.assembly().modes(w, SOUTHWELL).unwrap(),
        &rates,
    );
    let numeric: Vec<f64> = [8, 16, 32, 64]
        .iter()
        .map(|&elements| {
            let beam = NumericBeam::new(NumericConfig {
                elements,
                shear: false,
                geometric_order: 2,
                membrane: flexbeam::numeric::Membrane::Averaged,
                linear_tension: true,
                rotation: constant(0.0),
                params: stiff,
                ..NumericConfig::default()
            })
            .unwrap();
            gap(&|w| beam.assembly().modes(w, SOUTHWELL).unwrap(), &[12.0])
        })
        .collect();
    println!(
        "relative gaps: generated Euler-Bernoulli {g:.1e}, Timoshenko {t:.1e}; numeric on \
         8, 16, 32, 64 elements at 12 rad/s {numeric:?}"
    );
    assert!(g < 4e-5, "{g:.1e}");
    assert!(t < 5e-4, "{t:.1e}");
    assert!(numeric[0] > 1e-4 && numeric[3] < 1e-5, "{numeric:?}");
    assert!(numeric.windows(2).all(|w| w[1] < w[0]), "{numeric:?}");
}
