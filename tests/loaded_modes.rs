//! Modes about a loaded static equilibrium (`Assembly::linearize_equilibrium`): the loads'
//! prestress and their own stiffness in `K`, checked against the classical critical loads of a
//! cantilever column (the benchmark section, slender: `L / r = 447`, `P_E / kappa G A = 4e-5`,
//! so shear lowers the critical loads by a few 1e-5 of Euler's and 2e-4 of Beck's, which
//! involves the second mode), and of a free hub's rigid mode:
//!
//! - Euler: under a dead compressive tip load `P` the first frequency follows the roots of the
//!   frequency equation of `E I w_xxxx + P w_xx + rho A w_tt = 0` with `E I w_xxx + P w_x = 0`
//!   at the free end (found by bisection here) to 1e-4 (2.5e-7 at `P_E / 2`, 5e-5 at
//!   `0.9 P_E`), and vanishes at `P L^2 / E I = pi^2 / 4` (2.46737 against 2.46740), past
//!   which the straight equilibrium is divergent.
//! - Greenhill: a column standing under its own weight `q = rho A g` buckles at
//!   `q L^3 / E I = (9/4) j^2 = 7.83735` (`j = 1.8663509`, the first zero of `J_-1/3`); the
//!   elements converge to it at second order, and extrapolated from 16 and 32 elements to 1e-4
//!   (2.2e-5 measured, the shear's share).
//! - Beck: a compressive follower tip load does not buckle the column; its first two
//!   frequencies approach each other, merge at `P L^2 / E I = 20.05095` (the roots of its frequency
//!   equation; 20.0460 on 16
//!   Timoshenko elements) and past it the column flutters (a mode with a positive real part).
//! - A free hub at rest: a stiff arm hanging under gravity swings at the pendulum's frequency
//!   and standing inverted diverges at the same rate; on a torsion spring and damper it has the
//!   rigid arm's damped root once its flexibility (a `1 / E` share) is extrapolated away.
//! - The integrator agrees: a run of Beck's column past the flutter load, started in the
//!   growing mode, grows at its rate and vibrates at its frequency (1e-4); below it, it holds.
//! - The generated and the numeric formalism give the same loaded linearisation (1e-9), and a
//!   nonzero rate with gravity or a tip load fixed in the inertial plane is refused with an
//!   error saying why.

use approx::assert_relative_eq;
use flexbeam::modal::{growth_rate, Linearization, ModalOptions, Mode, ModeKind};
use flexbeam::numeric::free::{FreeHub, NumericFreeBeam};
use flexbeam::numeric::modal::generalized_modes;
use flexbeam::numeric::{NumericBeam, NumericConfig};
use flexbeam::prelude::*;
use flexbeam::Error;

fn no_torque(_t: f64, _y: &[f64]) -> f64 {
    0.0
}

beam_system! {
    /// The benchmark beam (model 3, Timoshenko) on 16 elements.
    struct Column16 {
        elements: 16,
    }
    /// An arm on a free hub, 3 elements.
    struct Arm {
        elements: 3,
        rotation: free(hub_inertia = 0.5, torque = no_torque),
    }
}

const ELEMENTS: usize = 16;

fn numeric() -> NumericBeam {
    numeric_on(ELEMENTS)
}

/// The benchmark beam (model 3, Timoshenko) on `elements` at rest.
fn numeric_on(elements: usize) -> NumericBeam {
    NumericBeam::new(NumericConfig {
        elements,
        rotation: constant(0.0),
        ..NumericConfig::default()
    })
    .unwrap()
}

/// The root of `f` between `lo` and `hi` (of opposite signs) to a relative 1e-9.
fn bisect(f: impl Fn(f64) -> f64, lo: f64, hi: f64) -> f64 {
    flexbeam_testkit::numbers::bisect_to(f, lo, hi, 1e-9)
}

/// `E I` and `L` of the benchmark beam.
fn bending() -> (f64, f64) {
    let p = BeamParams::default();
    (p.youngs_modulus * p.second_moment, p.length)
}

/// The modes of `beam` about its equilibrium at rest under its present loads.
fn loaded_modes(beam: &NumericBeam) -> Vec<Mode> {
    beam.assembly()
        .equilibrium_modes(&StaticOptions::default(), ModalOptions::default())
        .unwrap()
}

/// The first signed frequency of the symmetric part of `K` against `M` (a conservative
/// load's): positive for a vibration, negative (`-sigma`) past a buckling load.
fn first_frequency(beam: &NumericBeam) -> f64 {
    let lin = beam
        .assembly()
        .linearize_equilibrium(&StaticOptions::default())
        .unwrap();
    generalized_modes(&lin.stiffness, &lin.mass).unwrap()[0].frequency
}

/// A dead axial tip load `-p` (towards the root: compression for `p > 0`).
fn dead_compression(beam: &mut NumericBeam, p: f64) {
    beam.assembly_mut()
        .set_tip_load(Some(TipLoad::constant(-p, 0.0, 0.0)))
        .unwrap();
}

/// The frequency equation of the Euler-Bernoulli cantilever under the dead compressive end
/// load `beta = P L^2 / E I` at the frequency parameter `o = rho A w^2 L^4 / E I`: the
/// determinant left by `w(0) = w'(0) = 0` in `w''(1) = 0`, `w'''(1) + beta w'(1) = 0` for
/// `w = C1 cosh bx + C2 sinh bx + C3 cos ax + C4 sin ax`, `a^2, b^2 = (sqrt(beta^2 + 4 o) +- beta) / 2`.
fn euler_frequency_equation(beta: f64, o: f64) -> f64 {
    let root = (beta * beta + 4.0 * o).sqrt();
    let a = (0.5 * (root + beta)).sqrt();
    let b = (0.5 * (root - beta)).sqrt();
    let (ch, sh, c, s) = (b.cosh(), b.sinh(), a.cos(), a.sin());
    // Columns: the coefficients of C1 and C2 (C3 = -C1, C4 = -b C2 / a).
    let m11 = b * b * ch + a * a * c;
    let m12 = b * b * sh + a * b * s;
    let m21 = b * b * b * sh - a * a * a * s + beta * (b * sh + a * s);
    let m22 = b * b * b * ch + a * a * b * c + beta * (b * ch - b * c);
    m11 * m22 - m12 * m21
}

/// The first root `o` of [`euler_frequency_equation`] at `beta`, bracketed by a scan.
fn euler_first_root(beta: f64) -> f64 {
    let f = |o: f64| euler_frequency_equation(beta, o);
    let mut lo = 1e-6;
    let mut hi = lo;
    while f(lo) * f(hi) > 0.0 {
        lo = hi;
        hi *= 1.05;
        assert!(hi < 1e3, "no root below 1e3 at beta = {beta}");
    }
    bisect(f, lo, hi)
}

#[test]
fn the_frequency_equation_has_the_classical_roots() {
    // Unloaded: (beta L)^4 with beta L = 1.875104.
    assert_relative_eq!(
        euler_first_root(0.0),
        1.875104f64.powi(4),
        max_relative = 1e-6
    );
    // At Euler's load the root goes to zero.
    let critical = std::f64::consts::PI.powi(2) / 4.0;
    assert!(euler_first_root(0.999 * critical) < 1e-2 * euler_first_root(0.0));
}

#[test]
fn a_dead_compressive_load_lowers_the_first_frequency_to_zero_at_eulers_load() {
    let (ei, l) = bending();
    let critical = std::f64::consts::PI.powi(2) / 4.0;
    let mut beam = numeric();
    let w0 = first_frequency(&beam);
    for fraction in [-1.0, 0.25, 0.5, 0.9] {
        let beta = fraction * critical;
        dead_compression(&mut beam, beta * ei / (l * l));
        let w = first_frequency(&beam);
        let exact = (euler_first_root(beta) / euler_first_root(0.0)).sqrt();
        println!(
            "P / P_E = {fraction}: w / w0 = {:.8} against {exact:.8}",
            w / w0
        );
        // An offset `d` of the critical load (the shear's -3.9e-5 at most; 1.4e-5 measured)
        // moves `w / w0 = sqrt(1 - x)` (about) by `d x / (2 (1 - x))`: 6e-5 at x = 0.9.
        assert_relative_eq!(w / w0, exact, max_relative = 1e-4);
    }
    // The load where the first frequency passes through zero: Euler's.
    let p_critical = bisect(
        |p| {
            let mut loaded = numeric();
            dead_compression(&mut loaded, p);
            first_frequency(&loaded)
        },
        0.5 * critical * ei / (l * l),
        1.5 * critical * ei / (l * l),
    );
    let measured = p_critical * l * l / ei;
    println!("buckling at P L^2 / E I = {measured:.7} against {critical:.7}");
    // Within the shear's share `P_E / kappa G A = 3.9e-5` (1.4e-5 measured: the discretisation
    // raises it).
    assert_relative_eq!(measured, critical, max_relative = 5e-5);
    // Past it, the straight equilibrium is unstable: a divergent mode.
    dead_compression(&mut beam, 1.2 * critical * ei / (l * l));
    assert_eq!(loaded_modes(&beam)[0].kind, ModeKind::Divergent);
}

/// The weight per length `q` at which a column of `elements` standing under its own weight
/// buckles, as `q L^3 / E I`.
fn self_weight_buckling(elements: usize) -> f64 {
    let (ei, l) = bending();
    let rho_a = BeamParams::default().mass_per_length;
    // Standing: the beam's axis points up, gravity towards the root (-x at theta = 0),
    // exactly: `from_angle(g, PI)` leaves a transverse 1e-16 g, an imperfection that past the
    // critical load sends the column onto its buckled branch.
    let first = |g: f64| {
        let mut beam = numeric_on(elements);
        beam.assembly_mut()
            .set_gravity(Gravity { x: -g, y: 0.0 })
            .unwrap();
        first_frequency(&beam)
    };
    let scale = ei / (rho_a * l.powi(3));
    rho_a * bisect(first, 5.0 * scale, 10.0 * scale) * l.powi(3) / ei
}

#[test]
fn a_column_standing_under_its_own_weight_buckles_at_greenhills_load() {
    let greenhill = 2.25 * 1.866_350_858_9_f64.powi(2);
    let loads: Vec<f64> = [8, 16, 32].map(self_weight_buckling).to_vec();
    println!(
        "self-weight buckling q L^3 / E I on 8, 16, 32 elements: {loads:.6?} against \
         {greenhill:.6}"
    );
    // The elements carry their mean axial force, so the weight's linear prestress converges
    // at second order (differences shrinking by 4 per halving; 3.999 measured), from below.
    let (d1, d2) = (loads[1] - loads[0], loads[2] - loads[1]);
    assert!(d1 > 0.0 && d2 > 0.0 && loads[2] < greenhill);
    assert_relative_eq!(d1 / d2, 4.0, max_relative = 0.01);
    // Extrapolated, Greenhill's load to the shear's share (P_E / kappa G A = 4e-5).
    let extrapolated = loads[2] + (loads[2] - loads[1]) / 3.0;
    println!("extrapolated: {extrapolated:.6}");
    assert_relative_eq!(extrapolated, greenhill, max_relative = 1e-4);
    // Hanging (gravity away from the root) the weight stiffens the first mode.
    let hanging = {
        let mut beam = numeric();
        let (ei, l) = bending();
        let g = greenhill * ei / (BeamParams::default().mass_per_length * l.powi(3));
        beam.assembly_mut()
            .set_gravity(Gravity { x: g, y: 0.0 })
            .unwrap();
        beam
    };
    assert!(first_frequency(&hanging) > 1.2 * first_frequency(&numeric()));
}

/// The column under a compressive follower tip load `beta E I / L^2` (Beck's column).
fn follower_column(beta: f64) -> NumericBeam {
    let (ei, l) = bending();
    let mut beam = numeric();
    beam.assembly_mut()
        .set_tip_load(Some(
            TipLoad::constant(-beta * ei / (l * l), 0.0, 0.0).in_frame(LoadFrame::Follower),
        ))
        .unwrap();
    beam
}

/// The message of a linearisation that was refused.
fn refusal(result: Result<Linearization, Error>) -> String {
    result
        .expect_err("the linearisation is refused")
        .to_string()
}

/// The largest real part of the modes: positive when the equilibrium flutters or diverges.
fn growth(beam: &NumericBeam) -> f64 {
    growth_rate(&loaded_modes(beam))
}

#[test]
fn a_compressive_follower_load_makes_the_column_flutter_at_becks_load() {
    let follower = follower_column;
    // Far past Euler's load the column is still stable: two vibrations, closing in.
    let w0 = first_frequency(&numeric());
    let below = loaded_modes(&follower(15.0));
    assert!(below[..2].iter().all(|m| m.kind == ModeKind::Oscillating));
    assert!(
        growth(&follower(15.0)) < 1e-9 * w0,
        "{}",
        growth(&follower(15.0))
    );
    let ratio = |modes: &[Mode]| modes[1].frequency / modes[0].frequency;
    let unloaded = loaded_modes(&numeric());
    println!(
        "w2 / w1: {:.3} unloaded, {:.3} at 10, {:.3} at 15",
        ratio(&unloaded),
        ratio(&loaded_modes(&follower(10.0))),
        ratio(&below)
    );
    assert!(ratio(&below) < ratio(&loaded_modes(&follower(10.0))));
    assert!(ratio(&loaded_modes(&follower(10.0))) < ratio(&unloaded));
    // Flutter: a growth rate above rounding, from the merging of the first two frequencies.
    let beck = bisect(|beta| growth(&follower(beta)) - 1e-6 * w0, 15.0, 25.0);
    // Beck's load from the roots of the follower column's frequency equation (w'''' + beta w''
    // = o w, w = w' = 0 at the root, w'' = w''' = 0 at the tip): where its two lowest roots
    // merge. The Timoshenko elements' shear and the sections' rotary inertia lower it by
    // 2.5e-4.
    let exact = 20.050_95;
    println!("flutter at P L^2 / E I = {beck:.5} against {exact}");
    assert_relative_eq!(beck, exact, max_relative = 5e-4);
    let past = loaded_modes(&follower(1.05 * beck));
    let fluttering = past.iter().find(|m| m.eigenvalue.re > 0.0).unwrap();
    assert_eq!(fluttering.kind, ModeKind::Oscillating);
    assert!(fluttering.damping_ratio() < 0.0);
    // The first two vibrations have merged: one frequency, a growing and a decaying root
    // (`K` real and no damping: the roots come as `+-lambda` and conjugates).
    let (a, b) = (&past[0], &past[1]);
    assert_relative_eq!(a.frequency, b.frequency, max_relative = 1e-9);
    assert_relative_eq!(a.eigenvalue.re, -b.eigenvalue.re, max_relative = 1e-6);
}

#[test]
fn both_formalisms_give_the_same_loaded_modes() {
    let (ei, l) = bending();
    let load = TipLoad::constant(-10.0 * ei / (l * l), 0.3, 5.0).in_frame(LoadFrame::Follower);
    let gravity = Gravity::from_angle(9.81, -2.0);
    let mut generated = Column16::default();
    generated
        .assembly_mut()
        .set_tip_load(Some(load.clone()))
        .unwrap();
    generated.assembly_mut().set_gravity(gravity).unwrap();
    let mut num = numeric();
    num.assembly_mut().set_tip_load(Some(load)).unwrap();
    num.assembly_mut().set_gravity(gravity).unwrap();
    let options = StaticOptions::default();
    let a = generated
        .assembly()
        .linearize_equilibrium(&options)
        .unwrap();
    let b = num.assembly().linearize_equilibrium(&options).unwrap();
    let scale = b.stiffness.amax();
    assert!((&a.stiffness - &b.stiffness).amax() < 1e-9 * scale);
    // The follower load's circulatory part, half of `-dF/dpsi_tip` (`F = R(psi) F0`), in
    // the tip node's force rows and nowhere else.
    let skew = (&b.stiffness - b.stiffness.transpose()) * 0.5;
    let n = skew.nrows();
    let psi = b.equilibrium[n - 1];
    let (f1, f2) = (-10.0 * ei / (l * l), 0.3);
    let dfx = -psi.sin() * f1 - psi.cos() * f2;
    let dfy = psi.cos() * f1 - psi.sin() * f2;
    assert_relative_eq!(skew[(n - 3, n - 1)], -dfx / 2.0, max_relative = 1e-9);
    assert_relative_eq!(skew[(n - 2, n - 1)], -dfy / 2.0, max_relative = 1e-9);
    let mut rest = skew.clone();
    for (i, j) in [
        (n - 3, n - 1),
        (n - 2, n - 1),
        (n - 1, n - 3),
        (n - 1, n - 2),
    ] {
        rest[(i, j)] = 0.0;
    }
    assert!(rest.amax() <= 1e-12 * scale, "{}", rest.amax());
    let (ma, mb) = (
        a.modes(ModalOptions::default()).unwrap(),
        b.modes(ModalOptions::default()).unwrap(),
    );
    for (x, y) in ma.iter().zip(&mb).take(8) {
        assert_relative_eq!(
            x.eigenvalue.re,
            y.eigenvalue.re,
            epsilon = 1e-9 * w_scale(y)
        );
        assert_relative_eq!(x.frequency, y.frequency, max_relative = 1e-9);
    }
}

fn w_scale(m: &Mode) -> f64 {
    m.eigenvalue.norm()
}

#[test]
fn gravity_in_a_spinning_frame_is_refused() {
    let mut beam = numeric();
    beam.assembly_mut()
        .set_gravity(Gravity::from_angle(9.81, -1.0))
        .unwrap();
    let options = StaticOptions {
        omega: 3.0,
        ..StaticOptions::default()
    };
    let message = refusal(beam.assembly().linearize_equilibrium(&options));
    assert!(
        message.contains("gravity turns in a frame spinning"),
        "{message}"
    );
    let mut beam = numeric();
    beam.assembly_mut()
        .set_tip_load(Some(
            TipLoad::constant(0.0, -50.0, 0.0).in_frame(LoadFrame::Inertial),
        ))
        .unwrap();
    let message = refusal(beam.assembly().linearize_equilibrium(&options));
    assert!(
        message.contains("a tip load fixed in the inertial plane"),
        "{message}"
    );
    // A NaN rate is a bad parameter, not a spinning frame.
    let nan = StaticOptions {
        omega: f64::NAN,
        ..StaticOptions::default()
    };
    let message = refusal(numeric().assembly().linearize_equilibrium(&nan));
    assert!(message.contains("omega"), "{message}");
    assert!(!message.contains("turns"), "{message}");
    // A load fixed in the floating frame turns with it: the rate is accepted.
    let mut beam = numeric();
    beam.assembly_mut()
        .set_tip_load(Some(TipLoad::constant(-100.0, 0.0, 0.0)))
        .unwrap();
    let spun = beam.assembly().linearize_equilibrium(&options).unwrap();
    let unloaded = numeric().assembly().linearize(3.0).unwrap();
    let first = |lin: &Linearization| lin.modes(ModalOptions::default()).unwrap()[0].frequency;
    assert!(first(&spun) < first(&unloaded));
}

/// A stiff 2 m arm (`E` 1e4 times the benchmark's) with a 1.5 kg tip mass, under gravity
/// pointing down (`-Y`) if `gravity`, on a hub of inertia 0.5 kg m^2 driven by `torque`.
///
/// Hanging, the arm's flexibility slows the pendulum by `1.864e-6 (7e10 / E)` relative
/// (measured from 7e10 to 7e16): 1.9e-10 at 7e14, where the 1e-9 check also says the
/// eigensolver's rounding is relative to the pendulum's own `lambda` (an error of `eps
/// lambda_max`, the stiff arm's highest mode, would fail it).
fn stiff_arm(torque: impl Fn(f64, &[f64]) -> f64 + Send + Sync + 'static, gravity: bool) -> Arm {
    stiff_arm_of(arm_params(), torque, gravity)
}

/// [`stiff_arm`] with the beam's `params`.
fn stiff_arm_of(
    params: BeamParams,
    torque: impl Fn(f64, &[f64]) -> f64 + Send + Sync + 'static,
    gravity: bool,
) -> Arm {
    let mut arm = Arm::new(params).unwrap();
    let a = arm.assembly_mut();
    a.set_hub(FreeHub::new(HUB, torque)).unwrap();
    a.set_tip_body(TipBody::point_mass(TIP)).unwrap();
    if gravity {
        a.set_gravity(Gravity::from_angle(G, -std::f64::consts::FRAC_PI_2))
            .unwrap();
    }
    arm
}

const HUB: f64 = 0.5;
const TIP: f64 = 1.5;
const G: f64 = 9.81;

fn arm_params() -> BeamParams {
    BeamParams {
        length: 2.0,
        youngs_modulus: 7e14,
        ..Arm::default_params()
    }
}

/// The rigid arm's first moment `rho A L^2 / 2 + m L` and polar inertia about the hub
/// `J_hub + rho A (L^3 / 3 + (I / A) L) + m L^2` (the sections' rotary inertia included).
fn rigid_arm() -> (f64, f64) {
    let p = arm_params();
    let (l, rho_a) = (p.length, p.mass_per_length);
    let first = rho_a * l * l / 2.0 + TIP * l;
    let inertia = HUB + rho_a * (l.powi(3) / 3.0 + p.second_moment / p.area * l) + TIP * l * l;
    (first, inertia)
}

/// The hub's rigid mode: the slowest (the stiff arm's bending modes are above 1e4 rad/s).
fn hub_mode(modes: &[Mode]) -> &Mode {
    modes
        .iter()
        .min_by(|a, b| a.eigenvalue.norm().total_cmp(&b.eigenvalue.norm()))
        .unwrap()
}

#[test]
fn a_free_hub_arm_hangs_as_a_pendulum_and_stands_inverted_unstably() {
    let (first, inertia) = rigid_arm();
    let arm = stiff_arm(|_t, _y| 0.0, true);
    // Hanging straight down (the solve started at -0.3 rad).
    let hanging = StaticOptions {
        theta: -0.3,
        ..StaticOptions::default()
    };
    let lin = arm.assembly().linearize_equilibrium(&hanging).unwrap();
    assert!(lin.hub_angle);
    assert_relative_eq!(
        lin.equilibrium[0],
        -std::f64::consts::FRAC_PI_2,
        epsilon = 1e-9
    );
    let modes = lin.modes(ModalOptions::default()).unwrap();
    let pendulum = hub_mode(&modes);
    let exact = (G * first / inertia).sqrt();
    println!(
        "pendulum: {:.10} against {exact:.10} rad/s",
        pendulum.frequency
    );
    assert_eq!(pendulum.kind, ModeKind::Oscillating);
    assert_relative_eq!(pendulum.frequency, exact, max_relative = 1e-9);
    assert_eq!(modes[0].frequency, pendulum.frequency);
    assert!(modes[1].frequency > 100.0 * pendulum.frequency);
    // Inverted (from 1.4 rad, +pi/2): the same mode diverges at the same rate.
    let standing = StaticOptions {
        theta: 1.4,
        ..StaticOptions::default()
    };
    let modes = arm
        .assembly()
        .equilibrium_modes(&standing, ModalOptions::default())
        .unwrap();
    let inverted = hub_mode(&modes);
    assert_eq!(inverted.kind, ModeKind::Divergent);
    assert_relative_eq!(inverted.eigenvalue.re, exact, max_relative = 1e-9);
    // At a nonzero rate a free hub has no equilibrium to linearise about.
    let spinning = StaticOptions {
        omega: 2.0,
        ..StaticOptions::default()
    };
    let message = refusal(arm.assembly().linearize_equilibrium(&spinning));
    assert!(message.contains("linearize(omega)"), "{message}");
}

/// A torsion spring and damper at the hub, no gravity: the rigid arm's `J l^2 + c l + k = 0`.
/// The hub's restoring torque acts at the root while the arm's inertia is spread along it, so
/// the arm bends as the hub swings: the mode is slower than the rigid arm's by a share that
/// falls with `1 / E` (7.6e-5 in the frequency at `E` = 7e12, 7.6e-6 at 7e13). Extrapolated
/// to a rigid arm from those two it is the closed form to 1e-7 (5e-9 measured).
#[test]
fn a_spring_and_damper_hub_gives_the_damped_rigid_mode() {
    let (_, inertia) = rigid_arm();
    let (k, c) = (400.0, 3.0);
    let torque = move |_t: f64, y: &[f64]| -k * (y[0] - 0.2) - c * y[y.len() / 2];
    let mode_at = |e: f64, damping: bool| {
        let params = BeamParams {
            youngs_modulus: e,
            ..arm_params()
        };
        let lin = stiff_arm_of(params, torque, false)
            .assembly()
            .linearize_equilibrium(&StaticOptions::default())
            .unwrap();
        assert_relative_eq!(lin.equilibrium[0], 0.2, max_relative = 1e-9);
        let options = ModalOptions {
            coriolis: true,
            damping,
        };
        hub_mode(&lin.modes(options).unwrap()).eigenvalue
    };
    let rigid = |damping: bool| {
        let (l1, l2) = (mode_at(7e12, damping), mode_at(7e13, damping));
        l2 + (l2 - l1) / 9.0
    };
    let disc = (4.0 * inertia * k - c * c).sqrt();
    let (re, im) = (-c / (2.0 * inertia), disc / (2.0 * inertia));
    let damped = rigid(true);
    println!("spring hub, extrapolated to a rigid arm: {damped} against {re} + {im} i");
    assert_relative_eq!(damped.re, re, max_relative = 1e-7);
    assert_relative_eq!(damped.im, im, max_relative = 1e-7);
    // The flexibility's share falls tenfold with a tenfold `E`.
    let shares = [7e12, 7e13].map(|e| 1.0 - mode_at(e, true).im / im);
    assert_relative_eq!(shares[0] / shares[1], 10.0, max_relative = 0.05);
    // Without the damping the same mode is undamped.
    let undamped = rigid(false);
    assert!(undamped.re.abs() < 1e-9 * undamped.im);
    assert_relative_eq!(undamped.im, (k / inertia).sqrt(), max_relative = 1e-7);
}

#[test]
fn both_formalisms_give_the_same_free_hub_linearisation() {
    let torque = |_t: f64, y: &[f64]| -50.0 * y[0] - 0.7 * y[y.len() / 2] + 3.0 * y[2];
    let mut generated = Arm::default();
    let mut numeric = NumericFreeBeam::new(
        NumericConfig {
            elements: 3,
            ..NumericConfig::default()
        },
        FreeHub::new(HUB, torque),
    )
    .unwrap();
    generated
        .assembly_mut()
        .set_hub(FreeHub::new(HUB, torque))
        .unwrap();
    macro_rules! load {
        ($a:expr) => {
            $a.set_gravity(Gravity::from_angle(G, -1.2)).unwrap();
            $a.set_tip_load(Some(
                TipLoad::constant(-30.0, 2.0, 1.0).in_frame(LoadFrame::Follower),
            ))
            .unwrap();
        };
    }
    load!(generated.assembly_mut());
    load!(numeric.assembly_mut());
    let options = StaticOptions::default();
    let a = generated
        .assembly()
        .linearize_equilibrium(&options)
        .unwrap();
    let b = numeric.assembly().linearize_equilibrium(&options).unwrap();
    for (x, y) in [
        (&a.mass, &b.mass),
        (&a.stiffness, &b.stiffness),
        (&a.damping, &b.damping),
    ] {
        assert!(
            (x - y).amax() < 1e-9 * y.amax(),
            "{}",
            (x - y).amax() / y.amax()
        );
    }
    // The torque law's reading of a transverse coordinate is in the hub row of K alone.
    assert_relative_eq!(
        b.stiffness[(0, 2)] - b.stiffness[(2, 0)],
        -3.0,
        max_relative = 1e-6
    );
}

/// Beck's column past its flutter load, integrated from the start `q* + Re x`,
/// `q' = Re(lambda x)` of the growing mode `x` (tip amplitude 1 µm): the tip's transverse
/// motion is `|x_v| e^(sigma t) cos(w t + phi)`, and its peaks grow at the mode's `sigma` and
/// follow at its frequency (Radau IIA at rtol 1e-9 over two seconds, output every 1 ms: the
/// peaks' sampling costs 2e-5 of the amplitude, the amplitude's growth to 0.1 mm leaves the
/// motion linear). Below the flutter load the same start neither grows nor decays.
#[test]
fn a_run_of_becks_column_grows_at_the_flutter_modes_rate() {
    let run_from = |beta: f64| {
        let mut beam = follower_column(beta);
        let lin = beam
            .assembly()
            .linearize_equilibrium(&StaticOptions::default())
            .unwrap();
        // The fastest-growing mode, of the two lowest (below flutter their real parts are
        // rounding, and the first is taken).
        let modes = lin.modes(ModalOptions::default()).unwrap();
        let mode = if modes[1].eigenvalue.re > modes[0].eigenvalue.re + 1e-6 {
            modes[1].clone()
        } else {
            modes[0].clone()
        };
        let n = lin.equilibrium.len();
        let scale = 1e-6 / mode.shape[n - 2].norm();
        let lambda = mode.eigenvalue;
        let mut y0: Vec<f64> = lin
            .equilibrium
            .iter()
            .zip(mode.shape.iter())
            .map(|(q, x)| q + scale * x.re)
            .collect();
        y0.extend(mode.shape.iter().map(|x| scale * (lambda * x).re));
        let run = beam
            .simulator()
            .rtol(1e-9)
            .atol(1e-14)
            .output_step(1e-3)
            .initial_state(y0)
            .run(0.0..=2.0)
            .unwrap();
        let v: Vec<f64> = run.tip().uy().collect();
        // The peaks of |v| (local maxima) and their times.
        let peaks: Vec<(f64, f64)> = (1..v.len() - 1)
            .filter(|&i| v[i].abs() > v[i - 1].abs() && v[i].abs() >= v[i + 1].abs())
            .map(|i| (run.times()[i], v[i].abs().ln()))
            .collect();
        // Least-squares slope of ln|peak| against t, and the mean spacing of the peaks.
        let m = peaks.len() as f64;
        let (st, sy) = peaks
            .iter()
            .fold((0.0, 0.0), |(a, b), (t, y)| (a + t / m, b + y / m));
        let (sty, stt) = peaks.iter().fold((0.0, 0.0), |(a, b), (t, y)| {
            (a + (t - st) * (y - sy), b + (t - st) * (t - st))
        });
        let spacing = (peaks[peaks.len() - 1].0 - peaks[0].0) / (m - 1.0);
        (mode, sty / stt, std::f64::consts::PI / spacing)
    };
    let (mode, sigma, w) = run_from(21.0);
    println!(
        "past flutter: growth {sigma:.6} against {:.6} 1/s, frequency {w:.5} against {:.5} rad/s",
        mode.eigenvalue.re, mode.eigenvalue.im
    );
    assert!(mode.eigenvalue.re > 2.0);
    // 8.7e-6 and 8.5e-6 measured.
    assert_relative_eq!(sigma, mode.eigenvalue.re, max_relative = 1e-4);
    assert_relative_eq!(w, mode.eigenvalue.im, max_relative = 1e-4);
    let (mode, sigma, _) = run_from(15.0);
    println!("below flutter: growth {sigma:.2e} 1/s");
    assert!(mode.eigenvalue.re.abs() < 1e-9);
    // 2.4e-6 1/s measured (the peaks' sampling over two seconds), against 2.3 past flutter.
    assert!(sigma.abs() < 2e-4, "{sigma}");
}
