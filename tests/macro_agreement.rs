//! The generated systems against the numeric formalism (`NumericBeam`, Gauss quadrature, written
//! independently of the macro) for every scene the macro distinguishes: shear on/off x geometric
//! order 0/1/2 x rotation kind (spin-up, constant, prescribed) x Jacobian kind, at 1, 2, 4 and 7
//! elements, plus Rayleigh damping, a run-time parameter change, model 3 with the averaged
//! membrane strain (`membrane: averaged` against `Membrane::Averaged`), model 3 without the shear
//! geometric term (`shear_geometric: false`), and model 4 (`geometric_order: full` against
//! `GEOMETRIC_ORDER_FULL`) with either membrane, shear on/off, the shear geometric part on/off and
//! every prescribed rotation kind; and each in the element chord frames (`corotational: true`
//! against `NumericConfig::corotational`), where the Jacobian check's difference quotient has a
//! truncation error again (the chord's length and angle are not polynomials), far below the
//! tolerance at its step; and the centrifugal tension's linear variation (`tension: linear`
//! against `NumericConfig::linear_tension`).
//!
//! - RHS: `F = [q', f]` equal to NumericBeam's to 1e-10 relative (inf-norm) at random states and
//!   at times before, during and after the spin-up.
//! - Mass: the constant `diag(I, M)` equal to NumericBeam's to 1e-12 relative.
//! - Jacobian (analytic kinds): equal to a finite-difference Jacobian of the generated RHS to 1e-7
//!   relative per entry, plus the difference quotient's own round-off. The forces are polynomials
//!   of degree <= 3 in `q` and linear in `q'`, so the Richardson combination of central
//!   differences with steps h and 2h, `(4 D(h) - D(2h)) / 3`, has no truncation error at all; its
//!   only error is round-off, about `eps |f| / h` per entry, which the tolerance adds explicitly.
//!   Every non-zero entry lies in the advertised `jacobian_pattern()`.

use flexbeam::numeric::{Damping, Membrane, NumericBeam, NumericConfig, GEOMETRIC_ORDER_FULL};
use flexbeam::prelude::*;
use flexbeam::MassKind;
use flexbeam_testkit::jacobian::{check_jacobian, StateLayout};
use nalgebra::DMatrix;

/// A prescribed law with non-zero, time-varying rate and acceleration.
fn wobble(t: f64) -> Kinematics {
    Kinematics {
        theta: 1.5 * t - 0.8 / 0.7 * (0.7 * t).cos(),
        omega: 1.5 + 0.8 * (0.7 * t).sin(),
        alpha: 0.56 * (0.7 * t).cos(),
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

/// A random state `[q, q']` of `n` coordinates, each component within its typical magnitude.
fn random_state(n: usize, rng: &mut Lcg) -> Vec<f64> {
    (0..2 * n)
        .map(|i| StateLayout::Prescribed.magnitude(n, i) * rng.next())
        .collect()
}

fn inf(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |a, x| a.max(x.abs()))
}

/// Checks a generated system against `NumericBeam` built from `cfg`; returns the worst relative
/// RHS and Jacobian discrepancies.
fn check<S: BeamModel>(
    sys: &mut S,
    cfg: NumericConfig,
    analytic: bool,
    pattern: &[(usize, usize)],
) -> (f64, f64) {
    let mut num = NumericBeam::new(cfg.clone()).unwrap();
    let n = 3 * cfg.elements;
    assert_eq!(sys.size(), 2 * n);
    assert_eq!(sys.elements(), cfg.elements);
    assert_eq!(sys.second_order().unwrap().coordinates, n);
    assert_eq!(sys.mass_kind(), MassKind::Constant);
    assert_eq!(sys.has_jacobian(), analytic);
    assert_eq!(sys.params(), &cfg.params);

    // Zero outside the mass pattern, NaN (unwritten) on it: the generated mass must write the
    // whole pattern, and equality with the numeric mass shows the pattern holds every non-zero.
    let (mut ms, mut mn) = (DMatrix::zeros(2 * n, 2 * n), DMatrix::zeros(2 * n, 2 * n));
    for &(i, j) in sys
        .mass_pattern()
        .expect("generated systems list the mass's non-zeros")
    {
        ms[(i, j)] = f64::NAN;
    }
    sys.mass(0.0, &vec![0.0; 2 * n], &mut ms);
    assert!(
        ms.iter().all(|v| v.is_finite()),
        "mass pattern entry not written"
    );
    num.mass(0.0, &vec![0.0; 2 * n], &mut mn);
    let dm = (&ms - &mn).amax() / mn.amax();
    assert!(dm < 1e-12, "mass matrices differ by {dm:e}");

    let mut rng = Lcg(0x5eed ^ (n as u64) << 7 ^ cfg.geometric_order as u64);
    let (mut worst_f, mut worst_j) = (0.0f64, 0.0f64);
    for &t in &[0.0, 2.3, 7.9, 15.0, 17.5] {
        for _ in 0..3 {
            let y = random_state(n, &mut rng);
            let (mut fs, mut fnum) = (vec![0.0; 2 * n], vec![0.0; 2 * n]);
            sys.rhs(t, &y, &mut fs);
            num.rhs(t, &y, &mut fnum);
            let diff: Vec<f64> = fs.iter().zip(&fnum).map(|(a, b)| a - b).collect();
            let rel = inf(&diff) / inf(&fnum);
            worst_f = worst_f.max(rel);
            assert!(
                rel < 1e-10,
                "t = {t}: RHS differs by {rel:e}\n{fs:?}\n{fnum:?}"
            );
            if analytic {
                let worst = check_jacobian(sys, StateLayout::Prescribed, t, &y, pattern);
                worst_j = worst_j.max(worst);
            }
        }
    }
    (worst_f, worst_j)
}

/// `Membrane` by its macro spelling.
fn membrane(word: &str) -> Membrane {
    match word {
        "paper" => Membrane::Paper,
        "averaged" => Membrane::Averaged,
        other => panic!("unknown membrane {other}"),
    }
}

/// A generated system with `geometric_order: $order` (a macro token: `full` or 0..=2) against
/// the numeric one with `$numeric_order`, a membrane and the shear geometric switch.
macro_rules! strain_case {
    ($test:ident, $sys:ident, $n:tt, $shear:tt, $order:tt, $numeric_order:expr, $membrane:ident,
     $shear_geometric:tt, $jac:ident, [$($rot:tt)*], $nrot:expr) => {
        strain_case!(
            @frame $test, $sys, $n, $shear, $order, $numeric_order, $membrane, $shear_geometric,
            $jac, [$($rot)*], $nrot, false
        );
    };
    (@frame $test:ident, $sys:ident, $n:tt, $shear:tt, $order:tt, $numeric_order:expr,
     $membrane:ident, $shear_geometric:tt, $jac:ident, [$($rot:tt)*], $nrot:expr,
     $corotational:tt) => {
        beam_system! {
            struct $sys {
                elements: $n,
                shear: $shear,
                geometric_order: $order,
                membrane: $membrane,
                shear_geometric: $shear_geometric,
                corotational: $corotational,
                rotation: $($rot)*,
                jacobian: $jac,
            }
        }

        #[test]
        fn $test() {
            let cfg = NumericConfig {
                elements: $n,
                shear: $shear,
                geometric_order: $numeric_order,
                membrane: membrane(stringify!($membrane)),
                shear_geometric: $shear_geometric,
                corotational: $corotational,
                rotation: $nrot,
                ..NumericConfig::default()
            };
            let analytic = stringify!($jac) == "analytic";
            let (f, j) = check(&mut $sys::default(), cfg, analytic, $sys::jacobian_pattern());
            println!("{}: rhs {f:.1e}, jacobian {j:.1e}", stringify!($sys));
        }
    };
}

macro_rules! case {
    ($test:ident, $sys:ident, $n:tt, $shear:tt, $order:tt, $jac:ident, [$($rot:tt)*], $nrot:expr) => {
        strain_case!(
            $test, $sys, $n, $shear, $order, $order, paper, true, $jac, [$($rot)*], $nrot
        );
    };
}

case!(
    timoshenko_model1_spin_symb2_1_elements,
    TimoshenkoModel1SpinSymb21Elements,
    1,
    true,
    0,
    analytic,
    [spin_up(6.0, 15.0)],
    spin_up(6.0, 15.0)
);
case!(
    timoshenko_model1_spin_symb1_2_elements,
    TimoshenkoModel1SpinSymb12Elements,
    2,
    true,
    0,
    finite_difference,
    [spin_up(6.0, 15.0)],
    spin_up(6.0, 15.0)
);
case!(
    timoshenko_model1_const_symb2_7_elements,
    TimoshenkoModel1ConstSymb27Elements,
    7,
    true,
    0,
    analytic,
    [constant(3.0)],
    constant(3.0)
);
case!(
    timoshenko_model1_const_symb1_1_elements,
    TimoshenkoModel1ConstSymb11Elements,
    1,
    true,
    0,
    finite_difference,
    [constant(3.0)],
    constant(3.0)
);
case!(
    timoshenko_model1_prescribed_symb2_4_elements,
    TimoshenkoModel1PrescribedSymb24Elements,
    4,
    true,
    0,
    analytic,
    [prescribed(wobble)],
    custom(wobble)
);
case!(
    timoshenko_model1_prescribed_symb1_7_elements,
    TimoshenkoModel1PrescribedSymb17Elements,
    7,
    true,
    0,
    finite_difference,
    [prescribed(wobble)],
    custom(wobble)
);
case!(
    timoshenko_model2_spin_symb2_2_elements,
    TimoshenkoModel2SpinSymb22Elements,
    2,
    true,
    1,
    analytic,
    [spin_up(6.0, 15.0)],
    spin_up(6.0, 15.0)
);
case!(
    timoshenko_model2_spin_symb1_4_elements,
    TimoshenkoModel2SpinSymb14Elements,
    4,
    true,
    1,
    finite_difference,
    [spin_up(6.0, 15.0)],
    spin_up(6.0, 15.0)
);
case!(
    timoshenko_model2_const_symb2_1_elements,
    TimoshenkoModel2ConstSymb21Elements,
    1,
    true,
    1,
    analytic,
    [constant(3.0)],
    constant(3.0)
);
case!(
    timoshenko_model2_const_symb1_2_elements,
    TimoshenkoModel2ConstSymb12Elements,
    2,
    true,
    1,
    finite_difference,
    [constant(3.0)],
    constant(3.0)
);
case!(
    timoshenko_model2_prescribed_symb2_7_elements,
    TimoshenkoModel2PrescribedSymb27Elements,
    7,
    true,
    1,
    analytic,
    [prescribed(wobble)],
    custom(wobble)
);
case!(
    timoshenko_model2_prescribed_symb1_1_elements,
    TimoshenkoModel2PrescribedSymb11Elements,
    1,
    true,
    1,
    finite_difference,
    [prescribed(wobble)],
    custom(wobble)
);
case!(
    timoshenko_model3_spin_symb2_4_elements,
    TimoshenkoModel3SpinSymb24Elements,
    4,
    true,
    2,
    analytic,
    [spin_up(6.0, 15.0)],
    spin_up(6.0, 15.0)
);
case!(
    timoshenko_model3_spin_symb1_7_elements,
    TimoshenkoModel3SpinSymb17Elements,
    7,
    true,
    2,
    finite_difference,
    [spin_up(6.0, 15.0)],
    spin_up(6.0, 15.0)
);
case!(
    timoshenko_model3_const_symb2_2_elements,
    TimoshenkoModel3ConstSymb22Elements,
    2,
    true,
    2,
    analytic,
    [constant(3.0)],
    constant(3.0)
);
case!(
    timoshenko_model3_const_symb1_4_elements,
    TimoshenkoModel3ConstSymb14Elements,
    4,
    true,
    2,
    finite_difference,
    [constant(3.0)],
    constant(3.0)
);
case!(
    timoshenko_model3_prescribed_symb2_1_elements,
    TimoshenkoModel3PrescribedSymb21Elements,
    1,
    true,
    2,
    analytic,
    [prescribed(wobble)],
    custom(wobble)
);
case!(
    timoshenko_model3_prescribed_symb1_2_elements,
    TimoshenkoModel3PrescribedSymb12Elements,
    2,
    true,
    2,
    finite_difference,
    [prescribed(wobble)],
    custom(wobble)
);
case!(
    euler_model1_spin_symb2_7_elements,
    EulerModel1SpinSymb27Elements,
    7,
    false,
    0,
    analytic,
    [spin_up(6.0, 15.0)],
    spin_up(6.0, 15.0)
);
case!(
    euler_model1_spin_symb1_1_elements,
    EulerModel1SpinSymb11Elements,
    1,
    false,
    0,
    finite_difference,
    [spin_up(6.0, 15.0)],
    spin_up(6.0, 15.0)
);
case!(
    euler_model1_const_symb2_4_elements,
    EulerModel1ConstSymb24Elements,
    4,
    false,
    0,
    analytic,
    [constant(3.0)],
    constant(3.0)
);
case!(
    euler_model1_const_symb1_7_elements,
    EulerModel1ConstSymb17Elements,
    7,
    false,
    0,
    finite_difference,
    [constant(3.0)],
    constant(3.0)
);
case!(
    euler_model1_prescribed_symb2_2_elements,
    EulerModel1PrescribedSymb22Elements,
    2,
    false,
    0,
    analytic,
    [prescribed(wobble)],
    custom(wobble)
);
case!(
    euler_model1_prescribed_symb1_4_elements,
    EulerModel1PrescribedSymb14Elements,
    4,
    false,
    0,
    finite_difference,
    [prescribed(wobble)],
    custom(wobble)
);
case!(
    euler_model2_spin_symb2_1_elements,
    EulerModel2SpinSymb21Elements,
    1,
    false,
    1,
    analytic,
    [spin_up(6.0, 15.0)],
    spin_up(6.0, 15.0)
);
case!(
    euler_model2_spin_symb1_2_elements,
    EulerModel2SpinSymb12Elements,
    2,
    false,
    1,
    finite_difference,
    [spin_up(6.0, 15.0)],
    spin_up(6.0, 15.0)
);
case!(
    euler_model2_const_symb2_7_elements,
    EulerModel2ConstSymb27Elements,
    7,
    false,
    1,
    analytic,
    [constant(3.0)],
    constant(3.0)
);
case!(
    euler_model2_const_symb1_1_elements,
    EulerModel2ConstSymb11Elements,
    1,
    false,
    1,
    finite_difference,
    [constant(3.0)],
    constant(3.0)
);
case!(
    euler_model2_prescribed_symb2_4_elements,
    EulerModel2PrescribedSymb24Elements,
    4,
    false,
    1,
    analytic,
    [prescribed(wobble)],
    custom(wobble)
);
case!(
    euler_model2_prescribed_symb1_7_elements,
    EulerModel2PrescribedSymb17Elements,
    7,
    false,
    1,
    finite_difference,
    [prescribed(wobble)],
    custom(wobble)
);
case!(
    euler_model3_spin_symb2_2_elements,
    EulerModel3SpinSymb22Elements,
    2,
    false,
    2,
    analytic,
    [spin_up(6.0, 15.0)],
    spin_up(6.0, 15.0)
);
case!(
    euler_model3_spin_symb1_4_elements,
    EulerModel3SpinSymb14Elements,
    4,
    false,
    2,
    finite_difference,
    [spin_up(6.0, 15.0)],
    spin_up(6.0, 15.0)
);
case!(
    euler_model3_const_symb2_1_elements,
    EulerModel3ConstSymb21Elements,
    1,
    false,
    2,
    analytic,
    [constant(3.0)],
    constant(3.0)
);
case!(
    euler_model3_const_symb1_2_elements,
    EulerModel3ConstSymb12Elements,
    2,
    false,
    2,
    finite_difference,
    [constant(3.0)],
    constant(3.0)
);
case!(
    euler_model3_prescribed_symb2_7_elements,
    EulerModel3PrescribedSymb27Elements,
    7,
    false,
    2,
    analytic,
    [prescribed(wobble)],
    custom(wobble)
);
case!(
    euler_model3_prescribed_symb1_1_elements,
    EulerModel3PrescribedSymb11Elements,
    1,
    false,
    2,
    finite_difference,
    [prescribed(wobble)],
    custom(wobble)
);

beam_system! {
    /// Damped benchmark: Rayleigh damping with both factors.
    struct DampedBlade {
        elements: 3,
        rotation: spin_up(6.0, 15.0),
        damping: rayleigh(0.05, 2e-4),
    }
    /// Damped Euler-Bernoulli rod at constant rate, finite-difference Jacobian.
    struct DampedRod {
        elements: 2,
        shear: false,
        geometric_order: 1,
        rotation: constant(2.0),
        jacobian: finite_difference,
        damping: rayleigh(0.1, 0.0),
    }
}

#[test]
fn rayleigh_damping_matches() {
    let cfg = NumericConfig {
        elements: 3,
        damping: Damping::Rayleigh { a: 0.05, b: 2e-4 },
        ..NumericConfig::default()
    };
    check(
        &mut DampedBlade::default(),
        cfg.clone(),
        true,
        DampedBlade::jacobian_pattern(),
    );
    // Changing the factors at run time re-evaluates the coefficients.
    let cfg2 = NumericConfig {
        damping: Damping::Rayleigh { a: 0.2, b: 1e-3 },
        ..cfg
    };
    let mut b = DampedBlade::default().with_damping(0.2, 1e-3).unwrap();
    check(&mut b, cfg2, true, DampedBlade::jacobian_pattern());
    assert!(DampedBlade::default().with_damping(-1.0, 0.0).is_err());
    let cfg = NumericConfig {
        elements: 2,
        shear: false,
        geometric_order: 1,
        rotation: constant(2.0),
        damping: Damping::Rayleigh { a: 0.1, b: 0.0 },
        ..NumericConfig::default()
    };
    check(
        &mut DampedRod::default(),
        cfg,
        false,
        DampedRod::jacobian_pattern(),
    );
}

beam_system! {
    /// The benchmark with overridden defaults.
    struct LongBlade {
        elements: 4,
        length: 12.0,
        hub_radius: 0.5,
        shear_modulus: 2.0e10,
        mass_per_length: 1.5,
    }
}

#[test]
fn parameters_are_run_time_values() {
    let p = LongBlade::default_params();
    assert_eq!(
        (p.length, p.hub_radius, p.shear_modulus, p.mass_per_length),
        (12.0, 0.5, Some(2.0e10), 1.5)
    );
    let cfg = NumericConfig {
        params: p,
        ..NumericConfig::default()
    };
    check(
        &mut LongBlade::default(),
        cfg,
        true,
        LongBlade::jacobian_pattern(),
    );
    // A sweep needs no recompile: new parameters, new coefficients.
    let q = BeamParams {
        length: 7.0,
        second_moment: 4e-7,
        youngs_modulus: 2e11,
        ..p
    };
    let cfg = NumericConfig {
        params: q,
        rotation: constant(1.0),
        ..NumericConfig::default()
    };
    let mut s = LongBlade::new(q)
        .unwrap()
        .with_rotation(constant(1.0))
        .unwrap();
    check(&mut s, cfg, true, LongBlade::jacobian_pattern());
    assert!(LongBlade::new(BeamParams { length: -1.0, ..p }).is_err());
    assert!(LongBlade::default()
        .with_rotation(spin_up(1.0, 0.0))
        .is_err());
}

#[test]
fn constant_kind_rejects_accelerating_laws() {
    let s = TimoshenkoModel1ConstSymb27Elements::default();
    assert!(s.with_rotation(spin_up(6.0, 15.0)).is_err());
    let s = TimoshenkoModel1ConstSymb27Elements::default()
        .with_rotation(constant(4.0))
        .unwrap();
    assert!(matches!(s.rotation(), Rotation::Constant { omega } if *omega == 4.0));
}

#[test]
fn sizes_and_pattern() {
    type S = TimoshenkoModel1ConstSymb27Elements;
    assert_eq!((S::ELEMENTS, S::DOF, S::STATE_SIZE), (7, 21, 42));
    let p = S::jacobian_pattern();
    assert!(p.windows(2).all(|w| w[0] < w[1]), "sorted, no duplicates");
    assert!(p.iter().all(|&(i, j)| i < 42 && j < 42));
    assert!((0..21).all(|i| p.binary_search(&(i, 21 + i)).is_ok()));
    // Banded: element coupling reaches at most one node (3 coordinates) beyond the diagonal block.
    assert!(p
        .iter()
        .all(|&(i, j)| i < 21 || (i % 21).abs_diff(j % 21) <= 5));
    assert!(p.len() < 42 * 42 / 3);
}

beam_system! {
    /// A fine mesh: 256 elements, 768 coordinates.
    struct FineBlade {
        elements: 256,
    }
}

/// Large systems keep their data on the heap: the RHS and the Jacobian run on a thread with a
/// 256 KiB stack, far less than one 1536 x 1536 matrix or the 256-row coefficient table.
#[test]
fn large_systems_do_not_use_the_stack() {
    let handle = std::thread::Builder::new()
        .stack_size(256 * 1024)
        .spawn(|| {
            let mut s = FineBlade::default();
            let m = FineBlade::STATE_SIZE;
            let mut rng = Lcg(7);
            let y = random_state(FineBlade::DOF, &mut rng);
            let mut f = vec![0.0; m];
            s.rhs(3.0, &y, &mut f);
            let mut jac = DMatrix::zeros(m, m);
            s.jacobian(3.0, &y, &mut jac);
            let nonzeros = jac.iter().filter(|x| **x != 0.0).count();
            assert!(nonzeros <= FineBlade::jacobian_pattern().len());
            f.iter().all(|x| x.is_finite())
        })
        .unwrap();
    assert!(handle.join().unwrap());
}

macro_rules! averaged_case {
    ($test:ident, $sys:ident, $n:tt, $shear:tt, $order:tt) => {
        strain_case!(
            $test,
            $sys,
            $n,
            $shear,
            $order,
            $order,
            averaged,
            true,
            analytic,
            [prescribed(wobble)],
            custom(wobble)
        );
    };
}

averaged_case!(
    averaged_timoshenko_1_elements,
    AveragedTimoshenko1,
    1,
    true,
    2
);
averaged_case!(
    averaged_timoshenko_2_elements,
    AveragedTimoshenko2,
    2,
    true,
    2
);
averaged_case!(
    averaged_timoshenko_4_elements,
    AveragedTimoshenko4,
    4,
    true,
    2
);
averaged_case!(
    averaged_euler_bernoulli_1_elements,
    AveragedEulerBernoulli1,
    1,
    false,
    2
);
averaged_case!(
    averaged_euler_bernoulli_2_elements,
    AveragedEulerBernoulli2,
    2,
    false,
    2
);
averaged_case!(
    averaged_euler_bernoulli_4_elements,
    AveragedEulerBernoulli4,
    4,
    false,
    2
);
// Below order 2 there is no quartic term: `averaged` is accepted and changes nothing.
averaged_case!(averaged_model2_is_model2, AveragedModel2, 2, true, 1);

beam_system! {
    /// Model 2 with the paper's membrane, beside `AveragedModel2`.
    struct PaperModel2 {
        elements: 2,
        geometric_order: 1,
        rotation: prescribed(wobble),
    }
}

/// `averaged` changes nothing in model 2: the generated system is the paper's membrane's,
/// force and Jacobian, to rounding. (`averaged_model2_is_model2` compares it with the numeric
/// formalism's averaged model 2, which a wrong averaging on both sides would pass.)
#[test]
fn averaged_model2_equals_the_papers() {
    let y: Vec<f64> = (0..12).map(|i| 0.05 * (i as f64 + 1.0).sin()).collect();
    let (mut fa, mut fp) = (vec![0.0; 12], vec![0.0; 12]);
    let (mut averaged, mut paper) = (AveragedModel2::default(), PaperModel2::default());
    averaged.rhs(1.0, &y, &mut fa);
    paper.rhs(1.0, &y, &mut fp);
    let scale = inf(&fp);
    for (a, p) in fa.iter().zip(&fp) {
        assert!((a - p).abs() <= 1e-13 * scale, "{fa:?} {fp:?}");
    }
    let (mut ja, mut jp) = (DMatrix::zeros(12, 12), DMatrix::zeros(12, 12));
    averaged.jacobian(1.0, &y, &mut ja);
    paper.jacobian(1.0, &y, &mut jp);
    assert!((&ja - &jp).amax() <= 1e-13 * jp.amax(), "{ja} {jp}");
}

/// The averaged and the paper's membrane differ in model 3 (only in the quartic term).
#[test]
fn averaged_membrane_changes_model3() {
    let y: Vec<f64> = (0..6).map(|i| 0.05 * (i as f64 + 1.0).sin()).collect();
    let (mut fa, mut fp) = (vec![0.0; 6], vec![0.0; 6]);
    AveragedTimoshenko1::default().rhs(1.0, &y, &mut fa);
    TimoshenkoModel3PrescribedSymb21Elements::default().rhs(1.0, &y, &mut fp);
    assert!(fa[..3] == fp[..3]);
    let diff = fa
        .iter()
        .zip(&fp)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(diff > 1e-6 * inf(&fp), "{diff:e}");
}

strain_case!(
    model4_timoshenko_averaged_spin_4_elements,
    Model4TimoshenkoAveragedSpin4,
    4,
    true,
    full,
    GEOMETRIC_ORDER_FULL,
    averaged,
    true,
    analytic,
    [spin_up(6.0, 15.0)],
    spin_up(6.0, 15.0)
);
strain_case!(
    model4_timoshenko_paper_prescribed_2_elements,
    Model4TimoshenkoPaperPrescribed2,
    2,
    true,
    full,
    GEOMETRIC_ORDER_FULL,
    paper,
    true,
    analytic,
    [prescribed(wobble)],
    custom(wobble)
);
strain_case!(
    model4_timoshenko_linear_shear_constant_3_elements,
    Model4TimoshenkoLinearShearConstant3,
    3,
    true,
    full,
    GEOMETRIC_ORDER_FULL,
    averaged,
    false,
    analytic,
    [constant(3.0)],
    constant(3.0)
);
strain_case!(
    model4_timoshenko_paper_linear_shear_prescribed_1_element,
    Model4TimoshenkoPaperLinearShearPrescribed1,
    1,
    true,
    full,
    GEOMETRIC_ORDER_FULL,
    paper,
    false,
    analytic,
    [prescribed(wobble)],
    custom(wobble)
);
strain_case!(
    model4_euler_bernoulli_averaged_prescribed_4_elements,
    Model4EulerBernoulliAveragedPrescribed4,
    4,
    false,
    full,
    GEOMETRIC_ORDER_FULL,
    averaged,
    true,
    analytic,
    [prescribed(wobble)],
    custom(wobble)
);
strain_case!(
    model4_euler_bernoulli_paper_spin_finite_difference_2_elements,
    Model4EulerBernoulliPaperSpinFd2,
    2,
    false,
    full,
    GEOMETRIC_ORDER_FULL,
    paper,
    true,
    finite_difference,
    [spin_up(6.0, 15.0)],
    spin_up(6.0, 15.0)
);
strain_case!(
    model3_timoshenko_without_shear_geometric_term_3_elements,
    Model3TimoshenkoLinearShear3,
    3,
    true,
    2,
    2,
    paper,
    false,
    analytic,
    [prescribed(wobble)],
    custom(wobble)
);
strain_case!(
    model2_timoshenko_without_shear_geometric_term_2_elements,
    Model2TimoshenkoLinearShear2,
    2,
    true,
    1,
    1,
    paper,
    false,
    analytic,
    [spin_up(6.0, 15.0)],
    spin_up(6.0, 15.0)
);

/// Model 4 differs from model 3 by the terms of higher order in the axial strain only: at a
/// state with small strains the two forces agree to the size of those terms, and at a large one
/// they differ.
#[test]
fn model4_differs_from_model3_by_higher_order_terms() {
    let force = |sys: &mut dyn FnMut(&[f64], &mut [f64]), y: &[f64]| {
        let mut f = vec![0.0; y.len()];
        sys(y, &mut f);
        f
    };
    let mut m4 = Model4TimoshenkoPaperLinearShearPrescribed1::default();
    let mut m3 = NumericBeam::new(NumericConfig {
        elements: 1,
        shear_geometric: false,
        rotation: custom(wobble),
        ..NumericConfig::default()
    })
    .unwrap();
    for (scale, close) in [(1e-5, true), (0.3, false)] {
        let y: Vec<f64> = (0..6).map(|i| scale * (i as f64 + 1.0).sin()).collect();
        let f4 = force(&mut |y, f| m4.rhs(1.0, y, f), &y);
        let f3 = force(&mut |y, f| m3.rhs(1.0, y, f), &y);
        let rel = inf(&f4.iter().zip(&f3).map(|(a, b)| a - b).collect::<Vec<_>>()) / inf(&f3);
        // The left-out terms are O(strain) relative to the kept ones.
        if close {
            assert!(rel < 1e-4, "scale {scale}: {rel:e}");
        } else {
            assert!(rel > 1e-3, "scale {scale}: {rel:e}");
        }
    }
}

/// The chord-frame variant of a scene: `corotational: true` against
/// `NumericConfig::corotational`.
macro_rules! corotational_case {
    ($test:ident, $sys:ident, $n:tt, $shear:tt, $order:tt, $numeric_order:expr, $jac:ident) => {
        strain_case!(
            @frame $test, $sys, $n, $shear, $order, $numeric_order, averaged, true, $jac,
            [prescribed(wobble)], custom(wobble), true
        );
    };
}

corotational_case!(
    corotational_timoshenko_model3_4_elements,
    CorotationalTimoshenko3,
    4,
    true,
    2,
    2,
    analytic
);
corotational_case!(
    corotational_timoshenko_model4_2_elements,
    CorotationalTimoshenko4,
    2,
    true,
    full,
    GEOMETRIC_ORDER_FULL,
    analytic
);
corotational_case!(
    corotational_euler_bernoulli_model1_3_elements,
    CorotationalEulerBernoulli1,
    3,
    false,
    0,
    0,
    analytic
);
corotational_case!(
    corotational_euler_bernoulli_model3_finite_difference_2_elements,
    CorotationalEulerBernoulli3Fd,
    2,
    false,
    2,
    2,
    finite_difference
);

beam_system! {
    struct LinearTension2 {
        elements: 2,
        geometric_order: full,
        membrane: averaged,
        corotational: true,
        tension: linear,
        rotation: prescribed(wobble),
    }
}

/// `tension: linear` against `NumericConfig::linear_tension`, in the chord frames on a varying
/// rotation; the term changes the force (it is not silently dropped by either).
#[test]
fn linear_tension_model4_2_elements() {
    let cfg = NumericConfig {
        elements: 2,
        geometric_order: GEOMETRIC_ORDER_FULL,
        membrane: Membrane::Averaged,
        corotational: true,
        linear_tension: true,
        rotation: custom(wobble),
        ..NumericConfig::default()
    };
    let mut sys = LinearTension2::default();
    assert!(sys.assembly().linear_tension());
    let (f, j) = check(
        &mut sys,
        cfg.clone(),
        true,
        LinearTension2::jacobian_pattern(),
    );
    println!("LinearTension2: rhs {f:.1e}, jacobian {j:.1e}");
    let mut mean = NumericBeam::new(NumericConfig {
        linear_tension: false,
        ..cfg
    })
    .unwrap();
    let mut rng = Lcg(0x7e45);
    let y = random_state(6, &mut rng);
    let (mut a, mut b) = (vec![0.0; 12], vec![0.0; 12]);
    sys.rhs(2.3, &y, &mut a);
    mean.rhs(2.3, &y, &mut b);
    let d = inf(&a.iter().zip(&b).map(|(x, y)| x - y).collect::<Vec<_>>()) / inf(&b);
    assert!(d > 1e-6, "the tension term changes nothing: {d:e}");
}
