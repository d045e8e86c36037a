//! Free rotation (`rotation: free(hub_inertia = J, torque = law)`, FORMULATION.md §4): the
//! generated systems against the numeric formalism's `NumericFreeBeam`, whose state layout
//! `[theta, q, w, q']` they share.
//!
//! - Mass `diag(I, [[J_hub + m_tt(q), R(q)^T], [R(q), M]])` and RHS equal NumericFreeBeam's to
//!   1e-10 relative at random states, for 1, 2, 4 elements, shear on/off, models 1, 3 and 4, with
//!   a torque law that reads the state (so the torque row of the Jacobian is exercised too).
//! - Jacobian: against the Richardson-extrapolated central difference of the generated RHS to
//!   1e-7 relative per entry plus the quotient's round-off (the RHS is a polynomial of degree
//!   <= 3 in the state besides the torque, which is linear here, so the quotient has no
//!   truncation error); non-zeros lie in `jacobian_pattern()`.
//! - Without torque, angular momentum and energy are conserved after a smooth torque pulse
//!   (Radau5, rtol 1e-9).
//! - Inverse dynamics: the torque `NumericFreeBeam::torque_for` computes along a prescribed
//!   spin-up run of a generated prescribed system, fed open-loop to the generated free system,
//!   reproduces theta(t) and the tip history.

use std::sync::OnceLock;

use flexbeam::numeric::free::{FreeHub, NumericFreeBeam};
use flexbeam::numeric::{Membrane, NumericConfig, GEOMETRIC_ORDER_FULL};
use flexbeam::prelude::*;
use flexbeam::MassKind;
use flexbeam_testkit::jacobian::{check_jacobian, StateLayout};
use flexbeam_testkit::scene;
use nalgebra::DMatrix;

/// A torque law with time and state dependence: a drive and a PD term on the hub angle and rate.
fn feedback(t: f64, y: &[f64]) -> f64 {
    let o = y.len() / 2;
    40.0 * (0.9 * t).sin() - 20.0 * y[0] - 5.0 * y[o]
}

/// A smooth torque pulse of 1 s, then nothing.
fn pulse(t: f64, _y: &[f64]) -> f64 {
    if t < 1.0 {
        300.0 * (std::f64::consts::PI * t).sin().powi(2)
    } else {
        0.0
    }
}

/// Deterministic pseudo-random numbers in [-1, 1].
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

/// A random state `[theta, q, w, q']` of `o = n + 1` coordinates, each component within its
/// typical magnitude.
fn random_state(o: usize, rng: &mut Lcg) -> Vec<f64> {
    (0..2 * o)
        .map(|i| StateLayout::FreeHub.magnitude(o, i) * rng.next())
        .collect()
}

fn inf(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |a, x| a.max(x.abs()))
}

fn numeric(
    elements: usize,
    shear: bool,
    order: u8,
    hub_inertia: f64,
    torque: fn(f64, &[f64]) -> f64,
) -> NumericFreeBeam {
    let cfg = NumericConfig {
        elements,
        shear,
        geometric_order: order,
        ..NumericConfig::default()
    };
    NumericFreeBeam::new(cfg, FreeHub::new(hub_inertia, torque)).unwrap()
}

/// Mass, RHS and Jacobian of a generated free system against `num`; returns the worst relative
/// mass, RHS and Jacobian discrepancies.
fn check<S: BeamModel>(
    sys: &mut S,
    num: &mut NumericFreeBeam,
    pattern: &[(usize, usize)],
) -> (f64, f64, f64) {
    let m = num.size();
    let o = m / 2;
    assert_eq!(sys.size(), m);
    assert_eq!(sys.mass_kind(), MassKind::StateDependent);
    assert_eq!(sys.second_order().unwrap().coordinates, o);
    assert_eq!(sys.elastic_offset(), 1);
    assert!(sys.has_jacobian());
    let mut rng = Lcg(0xf1ee ^ (m as u64) << 9);
    let (mut wm, mut wf, mut wj) = (0.0f64, 0.0f64, 0.0f64);
    for &t in &[0.0, 1.3, 6.1] {
        for _ in 0..3 {
            let y = random_state(o, &mut rng);
            let (mut ms, mut mn) = (DMatrix::zeros(m, m), DMatrix::zeros(m, m));
            for &(i, j) in sys.mass_pattern().expect("mass pattern") {
                ms[(i, j)] = f64::NAN;
            }
            sys.mass(t, &y, &mut ms);
            assert!(
                ms.iter().all(|v| v.is_finite()),
                "mass pattern entry not written"
            );
            num.mass(t, &y, &mut mn);
            let dm = (&ms - &mn).amax() / mn.amax();
            wm = wm.max(dm);
            assert!(dm < 1e-10, "mass differs by {dm:e}");
            assert!((&ms - ms.transpose()).amax() == 0.0, "mass not symmetric");
            let (mut fs, mut fnum) = (vec![0.0; m], vec![0.0; m]);
            sys.rhs(t, &y, &mut fs);
            num.rhs(t, &y, &mut fnum);
            let diff: Vec<f64> = fs.iter().zip(&fnum).map(|(a, b)| a - b).collect();
            let rel = inf(&diff) / inf(&fnum);
            wf = wf.max(rel);
            assert!(
                rel < 1e-10,
                "t = {t}: RHS differs by {rel:e}\n{fs:?}\n{fnum:?}"
            );
            wj = wj.max(check_jacobian(sys, StateLayout::FreeHub, t, &y, pattern));
        }
    }
    (wm, wf, wj)
}

macro_rules! case {
    ($test:ident, $sys:ident, $n:tt, $shear:tt, $order:tt) => {
        beam_system! {
            struct $sys {
                elements: $n,
                shear: $shear,
                geometric_order: $order,
                rotation: free(hub_inertia = 2.5, torque = feedback),
            }
        }

        #[test]
        fn $test() {
            let mut num = numeric($n, $shear, $order, 2.5, feedback);
            let mut sys = $sys::default();
            assert_eq!($sys::STATE_SIZE, 2 * (3 * $n + 1));
            let (m, f, j) = check(&mut sys, &mut num, $sys::jacobian_pattern());
            println!(
                "{}: mass {m:.1e}, rhs {f:.1e}, jacobian {j:.1e}",
                stringify!($sys)
            );
        }
    };
}

case!(free_timoshenko_model1_1_elements, FreeT1M1, 1, true, 0);
case!(free_timoshenko_model1_2_elements, FreeT1M2, 2, true, 0);
case!(free_timoshenko_model1_4_elements, FreeT1M4, 4, true, 0);
case!(free_timoshenko_model3_1_elements, FreeT3M1, 1, true, 2);
case!(free_timoshenko_model3_2_elements, FreeT3M2, 2, true, 2);
case!(free_timoshenko_model3_4_elements, FreeT3M4, 4, true, 2);
case!(free_euler_model1_1_elements, FreeE1M1, 1, false, 0);
case!(free_euler_model1_2_elements, FreeE1M2, 2, false, 0);
case!(free_euler_model1_4_elements, FreeE1M4, 4, false, 0);
case!(free_euler_model3_1_elements, FreeE3M1, 1, false, 2);
case!(free_euler_model3_2_elements, FreeE3M2, 2, false, 2);
case!(free_euler_model3_4_elements, FreeE3M4, 4, false, 2);

macro_rules! full_case {
    ($test:ident, $sys:ident, $n:tt, $shear:tt) => {
        beam_system! {
            struct $sys {
                elements: $n,
                shear: $shear,
                geometric_order: full,
                membrane: averaged,
                rotation: free(hub_inertia = 2.5, torque = feedback),
            }
        }

        #[test]
        fn $test() {
            let cfg = NumericConfig {
                elements: $n,
                shear: $shear,
                geometric_order: GEOMETRIC_ORDER_FULL,
                membrane: Membrane::Averaged,
                ..NumericConfig::default()
            };
            let mut num = NumericFreeBeam::new(cfg, FreeHub::new(2.5, feedback)).unwrap();
            let (m, f, j) = check(&mut $sys::default(), &mut num, $sys::jacobian_pattern());
            println!(
                "{}: mass {m:.1e}, rhs {f:.1e}, jacobian {j:.1e}",
                stringify!($sys)
            );
        }
    };
}

full_case!(free_timoshenko_model4_2_elements, FreeT4M2, 2, true);

beam_system! {
    struct FreeCorotational {
        elements: 3,
        membrane: averaged,
        corotational: true,
        rotation: free(hub_inertia = 2.5, torque = feedback),
    }
}

/// A free hub with the strains in the element chord frames, against the numeric formalism's.
#[test]
fn free_corotational_model3_3_elements() {
    let cfg = NumericConfig {
        elements: 3,
        membrane: Membrane::Averaged,
        corotational: true,
        ..NumericConfig::default()
    };
    let mut num = NumericFreeBeam::new(cfg, FreeHub::new(2.5, feedback)).unwrap();
    let mut sys = FreeCorotational::default();
    let (m, f, j) = check(&mut sys, &mut num, FreeCorotational::jacobian_pattern());
    println!("FreeCorotational: mass {m:.1e}, rhs {f:.1e}, jacobian {j:.1e}");
}
full_case!(free_euler_model4_3_elements, FreeE4M3, 3, false);

beam_system! {
    /// The benchmark beam on a free hub driven by a torque pulse.
    struct PulsedHub {
        elements: 4,
        geometric_order: 2,
        rotation: free(hub_inertia = 5.0, torque = pulse),
    }
}

#[test]
fn run_time_hub_settings() {
    let s = PulsedHub::default();
    assert_eq!(s.hub_inertia(), 5.0);
    assert_eq!(s.initial_rate(), (0.0, 0.0));
    assert!(PulsedHub::default().with_hub_inertia(-1.0).is_err());
    assert!(PulsedHub::default().with_hub_inertia(f64::NAN).is_err());
    assert!(PulsedHub::default()
        .with_initial_rate(0.0, f64::INFINITY)
        .is_err());
    let s = PulsedHub::default()
        .with_hub_inertia(0.0)
        .unwrap()
        .with_initial_rate(0.3, 2.0)
        .unwrap();
    let y0 = s.initial_state();
    assert_eq!(y0.len(), PulsedHub::STATE_SIZE);
    assert_eq!((y0[0], y0[PulsedHub::COORDINATES]), (0.3, 2.0));
    assert!(y0
        .iter()
        .enumerate()
        .all(|(i, &v)| v == 0.0 || i == 0 || i == 13));
    // A different hub inertia changes only the hub entry of the mass matrix.
    let mut a = PulsedHub::default();
    let mut b = PulsedHub::default().with_hub_inertia(7.0).unwrap();
    let m = PulsedHub::STATE_SIZE;
    let (mut ma, mut mb) = (DMatrix::zeros(m, m), DMatrix::zeros(m, m));
    let y: Vec<f64> = (0..m).map(|i| 0.01 * (i as f64).cos()).collect();
    a.mass(0.0, &y, &mut ma);
    b.mass(0.0, &y, &mut mb);
    let d = &mb - &ma;
    assert!((d[(13, 13)] - 2.0).abs() < 1e-12);
    assert!(d.iter().filter(|x| **x != 0.0).count() == 1);
    // The generated angular momentum equals the numeric one.
    let num = numeric(4, true, 2, 5.0, pulse);
    let h = a.angular_momentum(&y);
    assert!((h - num.angular_momentum(&y)).abs() <= 1e-12 * h.abs());
}

/// Without torque or damping, the angular momentum about the hub and the total energy
/// (NumericFreeBeam's, evaluated on the generated run's states) are conserved after a smooth
/// torque pulse that spins the hub up and bends the beam. Radau5 at rtol 1e-9.
#[test]
fn torque_free_hub_conserves_momentum_and_energy() {
    let mut sys = PulsedHub::default();
    let num = numeric(4, true, 2, 5.0, pulse);
    let run = sys
        .simulator()
        .solver(Method::Radau5)
        .rtol(1e-9)
        .atol(1e-12)
        .output_times((0..=80).map(|k| 1.0 + 0.1 * k as f64).collect())
        .run(0.0..=9.0)
        .unwrap();
    let y0 = &run.states()[0];
    let (h0, e0) = (num.angular_momentum(y0), num.energy(y0));
    assert!(h0 > 1.0 && e0 > 1.0, "H = {h0}, E = {e0}");
    let (mut dh, mut de, mut tip) = (0.0f64, 0.0f64, 0.0f64);
    let mut rate = (f64::MAX, f64::MIN);
    for y in run.states() {
        dh = dh.max((num.angular_momentum(y) - h0).abs() / h0);
        de = de.max((num.energy(y) - e0).abs() / e0);
        rate = (rate.0.min(y[13]), rate.1.max(y[13]));
        tip = tip.max(sys.tip(y).1.abs());
    }
    println!(
        "H = {h0:.6} N m s, E = {e0:.6} J: relative drift {dh:.1e} and {de:.1e}; tip {tip:.3e} m, \
         hub rate {:.4}..{:.4} rad/s; {}",
        rate.0,
        rate.1,
        run.stats()
    );
    assert!(dh < 1e-7 && de < 1e-7, "drift {dh:e} {de:e}");
    assert!(tip > 1e-3, "tip {tip}");
    assert!(rate.1 - rate.0 > 1e-4 * rate.1, "{rate:?}");
}

beam_system! {
    /// The benchmark on a prescribed spin-up, for the inverse dynamics.
    struct SpunBlade {
        elements: 4,
        geometric_order: 2,
        rotation: spin_up(6.0, 15.0),
    }
}

/// Output spacing of the prescribed run and of the torque samples.
const DT: f64 = 0.01;

/// Torque samples `(t, tau)` of the inverse dynamics, shared with the open-loop law.
static SAMPLES: OnceLock<(Vec<f64>, Vec<f64>)> = OnceLock::new();

/// The sampled torque, linearly interpolated.
fn replayed(t: f64, _y: &[f64]) -> f64 {
    let (ts, tau) = SAMPLES.get().expect("samples are set before the run");
    let k = ((t / DT).floor().max(0.0) as usize).min(ts.len() - 2);
    let w = (t - ts[k]) / (ts[k + 1] - ts[k]);
    tau[k] * (1.0 - w) + tau[k + 1] * w
}

beam_system! {
    /// The benchmark beam on a free hub replaying a sampled torque.
    struct ReplayedHub {
        elements: 4,
        geometric_order: 2,
        rotation: free(hub_inertia = 2.0, torque = replayed),
    }
}

/// Inverse dynamics round trip: the torque the prescribed spin-up needs (from
/// `NumericFreeBeam::torque_for` along the generated prescribed run, sampled every 0.01 s) fed
/// open-loop to the generated free hub reproduces theta(t) and the tip history. The torque's
/// interpolation error, O(dt^2), and the tolerance bound the mismatch.
#[test]
fn inverse_dynamics_round_trip() {
    let law = scene::rotation();
    let t_end = 8.0;
    let run = SpunBlade::default()
        .simulator()
        .solver(Method::Radau5)
        .rtol(1e-8)
        .atol(1e-11)
        .output_step(DT)
        .run(0.0..=t_end)
        .unwrap();
    let inverse = numeric(4, true, 2, 2.0, |_, _| 0.0);
    let n = 12;
    let torque: Vec<f64> = run
        .times()
        .iter()
        .zip(run.states())
        .map(|(&t, y)| inverse.torque_for(law.at(t), &y[..n], &y[n..]).unwrap())
        .collect();
    SAMPLES.set((run.times().to_vec(), torque)).unwrap();
    let free_run = ReplayedHub::default()
        .simulator()
        .solver(Method::Radau5)
        .rtol(1e-8)
        .atol(1e-11)
        .output_step(DT)
        .run(0.0..=t_end)
        .unwrap();
    assert_eq!(run.times(), free_run.times());
    let peak = run.tip().peak_uy().0;
    assert!(peak > 0.05);
    let (mut d_theta, mut d_tip) = (0.0f64, 0.0f64);
    for (k, (y, yf)) in run.states().iter().zip(free_run.states()).enumerate() {
        let theta = law.at(run.times()[k]).theta;
        d_theta = d_theta.max((yf[0] - theta).abs() / theta.max(1.0));
        d_tip = d_tip.max((y[n - 2] - yf[1 + n - 2]).abs());
    }
    println!(
        "theta error {d_theta:.2e} (relative), tip error {d_tip:.2e} m of peak {peak:.4} m; {}",
        free_run.stats()
    );
    assert!(d_theta < 1e-4, "theta differs by {d_theta:e}");
    assert!(d_tip < 1e-3 * peak, "tip differs by {d_tip:e}");
}

beam_system! {
    /// symb1 on a free hub: the same equations, the Jacobian left to finite differences.
    struct FreeSymb1 {
        elements: 2,
        geometric_order: 2,
        jacobian: finite_difference,
        rotation: free(hub_inertia = 2.5, torque = feedback),
    }
}

#[test]
fn finite_difference_kind_has_the_same_equations() {
    let mut a = FreeSymb1::default();
    let mut b = FreeT3M2::default();
    assert!(!a.has_jacobian());
    let m = FreeSymb1::STATE_SIZE;
    let y = random_state(m / 2, &mut Lcg(3));
    let (mut fa, mut fb) = (vec![0.0; m], vec![0.0; m]);
    a.rhs(0.7, &y, &mut fa);
    b.rhs(0.7, &y, &mut fb);
    assert_eq!(fa, fb);
}

beam_system! {
    struct FreeLinearTension {
        elements: 3,
        geometric_order: full,
        membrane: averaged,
        corotational: true,
        tension: linear,
        rotation: free(hub_inertia = 2.5, torque = feedback),
    }
}

/// A free hub whose elements carry the tension's linear variation: its hub inertia, hub
/// Coriolis term and their derivatives, against the numeric formalism's.
#[test]
fn free_linear_tension_model4_3_elements() {
    let cfg = NumericConfig {
        elements: 3,
        geometric_order: GEOMETRIC_ORDER_FULL,
        membrane: Membrane::Averaged,
        corotational: true,
        linear_tension: true,
        ..NumericConfig::default()
    };
    let mut num = NumericFreeBeam::new(cfg, FreeHub::new(2.5, feedback)).unwrap();
    let mut sys = FreeLinearTension::default();
    let (m, f, j) = check(&mut sys, &mut num, FreeLinearTension::jacobian_pattern());
    println!("FreeLinearTension: mass {m:.1e}, rhs {f:.1e}, jacobian {j:.1e}");
}

/// Laws named as the generated constructor's locals (`kernel`, `params`) are the user's
/// functions: the macro evaluates a law in a function of its own, where only the declaration's
/// scope is seen (they resolved to the locals and failed to compile).
mod laws_named_as_locals {
    use flexbeam::prelude::*;

    fn kernel(_t: f64, _y: &[f64]) -> f64 {
        2.5
    }

    fn params(t: f64) -> Kinematics {
        Kinematics {
            theta: 0.5 * t * t,
            omega: t,
            alpha: 1.0,
        }
    }

    beam_system! {
        struct Held { elements: 2, rotation: free(hub_inertia = 1.0, torque = kernel) }
        struct Turned { elements: 2, rotation: prescribed(params) }
    }

    #[test]
    fn resolve_to_the_users_functions() {
        let held = Held::default();
        assert_eq!(held.torque(0.0, &[0.0; Held::STATE_SIZE]), 2.5);
        let turned = Turned::default();
        assert_eq!(turned.assembly().rotation().at(2.0).omega, 2.0);
    }
}

beam_system! {
    /// A damped free hub: the generated `with_damping` reaches the free assembly's.
    struct DampedHub {
        elements: 3,
        geometric_order: 2,
        rotation: free(hub_inertia = 2.5, torque = feedback),
        damping: rayleigh(0.05, 2e-4),
    }
}

/// Rayleigh damping on a free hub, declared and changed at run time, against the numeric
/// formalism with the same factors.
#[test]
fn a_damped_free_hub_and_its_run_time_damping() {
    let numeric_with = |a: f64, b: f64| {
        let cfg = NumericConfig {
            elements: 3,
            geometric_order: 2,
            damping: flexbeam::Damping::Rayleigh { a, b },
            ..NumericConfig::default()
        };
        NumericFreeBeam::new(cfg, FreeHub::new(2.5, feedback)).unwrap()
    };
    let mut sys = DampedHub::default();
    let (wm, wf, wj) = check(
        &mut sys,
        &mut numeric_with(0.05, 2e-4),
        DampedHub::jacobian_pattern(),
    );
    println!("damped free hub: mass {wm:.1e}, rhs {wf:.1e}, Jacobian {wj:.1e}");
    let mut sys = DampedHub::default().with_damping(0.3, 1e-3).unwrap();
    assert_eq!(
        sys.assembly().damping(),
        flexbeam::Damping::Rayleigh { a: 0.3, b: 1e-3 }
    );
    // `check` asserts the agreement at every sample.
    check(
        &mut sys,
        &mut numeric_with(0.3, 1e-3),
        DampedHub::jacobian_pattern(),
    );
    // Damping can be changed, not switched off.
    assert!(DampedHub::default()
        .assembly_mut()
        .set_damping(flexbeam::Damping::None)
        .is_err());
}

/// A hub torque law as a trait's associated function.
trait HubLaw {
    fn torque(t: f64, y: &[f64]) -> f64;
}

struct Pd;

impl HubLaw for Pd {
    fn torque(t: f64, y: &[f64]) -> f64 {
        feedback(t, y)
    }
}

beam_system! {
    /// The torque named by a qualified path.
    struct TraitHub {
        elements: 2,
        rotation: free(hub_inertia = 2.5, torque = <Pd as HubLaw>::torque),
    }
}

#[test]
fn a_torque_law_by_a_qualified_path() {
    let hub = TraitHub::default();
    let y: Vec<f64> = (0..TraitHub::STATE_SIZE).map(|i| 0.1 * i as f64).collect();
    assert_eq!(hub.torque(0.7, &y), feedback(0.7, &y));
}
