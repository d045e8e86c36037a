//! Cross-sections varying along the span (FORMULATION.md §2, "Varying sections"): the macro's
//! `sections: varying` and the numeric formalism's `NumericConfig::sections`, each element
//! with the best linear fit of every property over it.
//!
//! Independent checks:
//!
//! - Frequencies of tapered cantilevers against the exact solution of the beam's differential
//!   equation with the given distribution, found here by shooting (fourth-order Runge-Kutta on
//!   4000 steps, the roots of the tip boundary determinant by bisection). Euler-Bernoulli, first
//!   three modes: a width taper to 30 % (`E I`, `rho A` linear, represented exactly) and a depth
//!   taper to 50 % (`E I` cubic, fitted per element) both converge at `O(h^4)`; measured errors
//!   on 8 / 16 / 32 elements 1.5e-6 / 9.4e-8 / 6.8e-9 (first mode) and 5.6e-4 / 3.7e-5 / 2.4e-6
//!   (third) for the width taper, 1.7e-6 / 1.2e-7 / 7.9e-9 and 5.3e-4 / 3.9e-5 / 2.5e-6 for the
//!   depth taper: the fit costs nothing. Timoshenko, a stubby 1 m beam: `O(h^2)`, uniform or
//!   tapered (the element's constant shear strain); on 32 elements 7.8e-7 to 2.1e-4 uniform,
//!   1.1e-4 to 2.7e-4 tapered.
//! - The energy account of a tapered model-4 spin-up with a tip mass, gravity and a tip load
//!   closes: drive and load work equal the change of kinetic, strain and gravity energy.
//! - A tapered cantilever's sag under its own weight against the double integral of its
//!   bending moment (4.1e-7 on 16 elements), and its root loads against the weight and its
//!   moment about the root exactly.
//!
//! And agreement: generated kernels against the numeric formalism's on tapered beams (mass,
//! right-hand side, analytic Jacobian against differences), prescribed and free hub, model 3
//! (with either membrane) and model 4, in the floating frame and in the chord frames, damped,
//! for a linear taper and for a table of stations with a kink inside an element.

use flexbeam::numeric::free::{FreeHub, NumericFreeBeam};
use flexbeam::numeric::{Membrane, NumericBeam, NumericConfig, GEOMETRIC_ORDER_FULL};
use flexbeam::prelude::*;
use flexbeam::Damping;
use flexbeam_testkit::agreement::{agree, jacobian_error};
use flexbeam_testkit::jacobian::StateLayout;
use flexbeam_testkit::loaded::{load_for_the_account, sag_under_gravity, spin_up_energy_account};
use flexbeam_testkit::numbers::bisect;

fn no_torque(_t: f64, _y: &[f64]) -> f64 {
    0.0
}

beam_system! {
    /// Model 4 with the averaged membrane, Timoshenko, on the paper's spin-up.
    struct Tapered {
        elements: 4,
        geometric_order: full,
        membrane: averaged,
        sections: varying,
    }
    /// Model 3, Euler-Bernoulli, on a free hub.
    struct TaperedArm {
        elements: 3,
        shear: false,
        sections: varying,
        rotation: free(hub_inertia = 0.5, torque = no_torque),
    }
    /// Model 3 with the averaged membrane, Timoshenko.
    struct TaperedAveraged {
        elements: 3,
        membrane: averaged,
        sections: varying,
    }
    /// Model 4 in the chord frames, Timoshenko, averaged membrane.
    struct TaperedChord {
        elements: 3,
        geometric_order: full,
        membrane: averaged,
        corotational: true,
        sections: varying,
    }
    /// Model 4 in the chord frames on a free hub, Euler-Bernoulli.
    struct TaperedChordArm {
        elements: 3,
        shear: false,
        geometric_order: full,
        membrane: averaged,
        corotational: true,
        sections: varying,
        rotation: free(hub_inertia = 0.5, torque = no_torque),
    }
    /// Model 3, Timoshenko, with Rayleigh damping (the linear stiffness of a varying section).
    struct TaperedDamped {
        elements: 3,
        sections: varying,
        damping: rayleigh(0.01, 1e-3),
    }
}

/// A taper that changes every property by a different factor, so that each slope matters.
fn taper(params: &BeamParams) -> Sections {
    let root = Section::of(params);
    let tip = Section {
        axial_stiffness: 0.5 * root.axial_stiffness,
        bending_stiffness: 0.2 * root.bending_stiffness,
        shear_stiffness: 0.4 * root.shear_stiffness,
        mass_per_length: 0.3 * root.mass_per_length,
        rotary_inertia: 0.1 * root.rotary_inertia,
    };
    Sections::Linear { root, tip }
}

/// A table with a kink at r = 4 m, inside the second of three elements and the second of
/// four.
fn stations(params: &BeamParams) -> Sections {
    let root = Section::of(params);
    Sections::Stations(vec![
        (0.0, root),
        (4.0, root.scaled(0.6)),
        (params.length, root.scaled(0.5)),
    ])
}

fn numeric(elements: usize, shear: bool, order: u8, sections: Sections) -> NumericConfig {
    NumericConfig {
        elements,
        shear,
        geometric_order: order,
        sections,
        ..NumericConfig::default()
    }
}

#[test]
fn generated_and_numeric_tapered_beams_agree() {
    let p = BeamParams::default();
    for sections in [taper(&p), stations(&p)] {
        let mut generated = Tapered::with_sections(p, sections.clone()).unwrap();
        let mut num = NumericBeam::new(NumericConfig {
            membrane: Membrane::Averaged,
            ..numeric(4, true, GEOMETRIC_ORDER_FULL, sections.clone())
        })
        .unwrap();
        let (wm, wf) = agree(&mut generated, &mut num, StateLayout::Prescribed);
        assert!(wm < 1e-12 && wf < 1e-10, "model 4: {wm:e} {wf:e}");
        let wj = jacobian_error(&mut generated, StateLayout::Prescribed);
        assert!(wj < 1e-7, "model 4 Jacobian: {wj:e}");

        let mut averaged = TaperedAveraged::with_sections(p, sections.clone()).unwrap();
        let mut num = NumericBeam::new(NumericConfig {
            membrane: Membrane::Averaged,
            ..numeric(3, true, 2, sections.clone())
        })
        .unwrap();
        let (wm, wf) = agree(&mut averaged, &mut num, StateLayout::Prescribed);
        assert!(wm < 1e-12 && wf < 1e-10, "averaged model 3: {wm:e} {wf:e}");
        let wj = jacobian_error(&mut averaged, StateLayout::Prescribed);
        assert!(wj < 1e-7, "averaged model 3 Jacobian: {wj:e}");

        let mut damped = TaperedDamped::with_sections(p, sections.clone()).unwrap();
        let mut num = NumericBeam::new(NumericConfig {
            damping: Damping::Rayleigh { a: 0.01, b: 1e-3 },
            ..numeric(3, true, 2, sections.clone())
        })
        .unwrap();
        let (wm, wf) = agree(&mut damped, &mut num, StateLayout::Prescribed);
        assert!(wm < 1e-12 && wf < 1e-10, "damped model 3: {wm:e} {wf:e}");
        let wj = jacobian_error(&mut damped, StateLayout::Prescribed);
        assert!(wj < 1e-7, "damped model 3 Jacobian: {wj:e}");

        let mut chord = TaperedChord::with_sections(p, sections.clone()).unwrap();
        let config = NumericConfig {
            membrane: Membrane::Averaged,
            corotational: true,
            ..numeric(3, true, GEOMETRIC_ORDER_FULL, sections.clone())
        };
        let mut num = NumericBeam::new(config).unwrap();
        let (wm, wf) = agree(&mut chord, &mut num, StateLayout::Prescribed);
        assert!(
            wm < 1e-12 && wf < 1e-10,
            "chord-frame model 4: {wm:e} {wf:e}"
        );
        let wj = jacobian_error(&mut chord, StateLayout::Prescribed);
        assert!(wj < 1e-7, "chord-frame model 4 Jacobian: {wj:e}");

        let mut chord_arm = TaperedChordArm::with_sections(p, sections.clone()).unwrap();
        let hub = FreeHub::new(0.5, no_torque);
        let config = NumericConfig {
            membrane: Membrane::Averaged,
            corotational: true,
            ..numeric(3, false, GEOMETRIC_ORDER_FULL, sections.clone())
        };
        let mut num = NumericFreeBeam::new(config, hub).unwrap();
        let (wm, wf) = agree(&mut chord_arm, &mut num, StateLayout::FreeHub);
        assert!(
            wm < 1e-12 && wf < 1e-10,
            "chord-frame free hub: {wm:e} {wf:e}"
        );
        let wj = jacobian_error(&mut chord_arm, StateLayout::FreeHub);
        assert!(wj < 1e-7, "chord-frame free hub Jacobian: {wj:e}");

        let mut arm = TaperedArm::with_sections(p, sections.clone()).unwrap();
        let hub = FreeHub::new(0.5, no_torque);
        let mut num = NumericFreeBeam::new(numeric(3, false, 2, sections), hub).unwrap();
        let (wm, wf) = agree(&mut arm, &mut num, StateLayout::FreeHub);
        assert!(wm < 1e-12 && wf < 1e-10, "free hub: {wm:e} {wf:e}");
        let wj = jacobian_error(&mut arm, StateLayout::FreeHub);
        assert!(wj < 1e-7, "free hub Jacobian: {wj:e}");
    }
}

#[test]
fn a_taper_between_equal_sections_is_the_uniform_beam() {
    let p = BeamParams::default();
    let s = Section::of(&p);
    let mut uniform = Tapered::new(p).unwrap();
    let mut linear = Tapered::with_sections(p, Sections::Linear { root: s, tip: s }).unwrap();
    let (wm, wf) = agree(&mut linear, &mut uniform, StateLayout::Prescribed);
    assert!(wm < 1e-14 && wf < 1e-12, "{wm:e} {wf:e}");
}

/// A beam's distribution along the span `r` in `[0, L]`: `(E I, kappa G A, rho A, rho I)`.
type Distribution = dyn Fn(f64) -> [f64; 4];

/// The exact cantilever frequencies below `w_max` (rad/s) of the beam `d` of length `len`, from
/// its differential equation: with `psi` the section rotation, `M = E I psi'` and
/// `V = kappa G A (w' - psi)`, `w' = psi + V / kappa G A`, `psi' = M / E I`,
/// `M' = -V - w^2 rho I psi`, `V' = -w^2 rho A w`; `w = psi = 0` at the root and `M = V = 0` at
/// the tip. An infinite shear stiffness is Euler-Bernoulli.
fn shooting_frequencies(d: &Distribution, len: f64, w_max: f64, count: usize) -> Vec<f64> {
    let steps = 4000;
    let h = len / steps as f64;
    let rate = |r: f64, y: [f64; 4], w2: f64| -> [f64; 4] {
        let [ei, kga, rho_a, rho_i] = d(r);
        [
            y[1] + y[3] / kga,
            y[2] / ei,
            -y[3] - w2 * rho_i * y[1],
            -w2 * rho_a * y[0],
        ]
    };
    let tip = |y0: [f64; 4], w2: f64| -> [f64; 4] {
        let mut y = y0;
        for i in 0..steps {
            let r = i as f64 * h;
            let add = |y: [f64; 4], k: [f64; 4], s: f64| std::array::from_fn(|j| y[j] + s * k[j]);
            let k1 = rate(r, y, w2);
            let k2 = rate(r + 0.5 * h, add(y, k1, 0.5 * h), w2);
            let k3 = rate(r + 0.5 * h, add(y, k2, 0.5 * h), w2);
            let k4 = rate(r + h, add(y, k3, h), w2);
            y = std::array::from_fn(|j| {
                y[j] + h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])
            });
        }
        y
    };
    let det = |w: f64| {
        let (a, b) = (
            tip([0.0, 0.0, 1.0, 0.0], w * w),
            tip([0.0, 0.0, 0.0, 1.0], w * w),
        );
        a[2] * b[3] - a[3] * b[2]
    };
    let mut roots = Vec::new();
    let scan = 400;
    let mut lo = 1e-3 * w_max;
    for i in 1..=scan {
        let hi = w_max * i as f64 / scan as f64;
        if det(lo) * det(hi) < 0.0 {
            roots.push(bisect(det, lo, hi));
            if roots.len() == count {
                break;
            }
        }
        lo = hi;
    }
    assert_eq!(roots.len(), count, "{count} roots below {w_max}");
    roots
}

/// The first `count` bending frequencies of the non-rotating cantilever on `elements` elements.
fn fe_frequencies(config: NumericConfig, count: usize) -> Vec<f64> {
    let beam = NumericBeam::new(NumericConfig {
        rotation: constant(0.0),
        ..config
    })
    .unwrap();
    let options = ModalOptions {
        coriolis: false,
        damping: true,
    };
    beam.assembly()
        .modes(0.0, options)
        .unwrap()
        .iter()
        .filter(|m| m.axial_fraction < 0.5)
        .take(count)
        .map(|m| m.frequency)
        .collect()
}

/// The section of the benchmark blade scaled by a width factor `b` and a depth factor `h`.
fn scaled_section(p: &BeamParams, b: f64, h: f64, rotary: bool) -> Section {
    let s = Section::of(p);
    Section {
        axial_stiffness: s.axial_stiffness * b * h,
        bending_stiffness: s.bending_stiffness * b * h * h * h,
        shear_stiffness: s.shear_stiffness * b * h,
        mass_per_length: s.mass_per_length * b * h,
        rotary_inertia: if rotary {
            s.rotary_inertia * b * h * h * h
        } else {
            0.0
        },
    }
}

/// Relative errors of the first three frequencies on 4, 8, 16, 32 elements against the
/// shooting solution, for the section `section(r)`.
fn tapered_errors(
    p: BeamParams,
    shear: bool,
    section: impl Fn(f64) -> Section + Send + Sync + Clone + 'static,
) -> Vec<[f64; 3]> {
    let s = section.clone();
    let d = move |r: f64| {
        let x = s(r);
        let kga = if shear {
            x.shear_stiffness
        } else {
            f64::INFINITY
        };
        [
            x.bending_stiffness,
            kga,
            x.mass_per_length,
            x.rotary_inertia,
        ]
    };
    let fe: Vec<Vec<f64>> = [4, 8, 16, 32]
        .iter()
        .map(|&n| {
            fe_frequencies(
                NumericConfig {
                    params: p,
                    ..numeric(n, shear, 2, Sections::function(section.clone()))
                },
                3,
            )
        })
        .collect();
    // The coarsest mesh's frequencies lie above the exact ones (a conforming discretisation):
    // the scan for three roots may stop a little beyond its third.
    let exact = shooting_frequencies(&d, p.length, 1.3 * fe[0][2], 3);
    fe.iter()
        .map(|f| std::array::from_fn(|i| (f[i] - exact[i]).abs() / exact[i]))
        .collect()
}

/// The errors as a table, one row per mesh.
fn table(errors: &[[f64; 3]]) -> String {
    errors
        .iter()
        .zip([4, 8, 16, 32])
        .map(|(row, n)| format!("\n{n:>3}: {:.2e} {:.2e} {:.2e}", row[0], row[1], row[2]))
        .collect()
}

/// The observed order of convergence between two meshes, one twice as fine as the other.
fn order(coarse: f64, fine: f64) -> f64 {
    (coarse / fine).log2()
}

#[test]
fn a_width_tapered_cantilever_vibrates_at_the_exact_frequencies() {
    // Width falling linearly to 30 % at the tip: E I and rho A linear along the span, which the
    // elements represent exactly; Euler-Bernoulli (no rotary inertia) as the classical
    // equation. The error is the cubic elements' discretisation error alone, O(h^4).
    let p = BeamParams::default();
    let errors = tapered_errors(p, false, move |r| {
        scaled_section(&BeamParams::default(), 1.0 - 0.7 * r / 10.0, 1.0, false)
    });
    eprintln!(
        "width taper, errors at 4, 8, 16, 32 elements: {}",
        table(&errors)
    );
    assert_fourth_order(&errors);
}

/// Frequencies converging at the cubic elements' `O(h^4)` (measured 3.8 to 4.0 between 16 and
/// 32 elements), within 1e-5 on 32 elements (the third mode's `O(h^4)` constant).
fn assert_fourth_order(errors: &[[f64; 3]]) {
    for i in 0..3 {
        assert!(errors[3][i] < 1e-5, "mode {i}: {}", table(errors));
        assert!(
            order(errors[2][i], errors[3][i]) > 3.6,
            "mode {i}: {}",
            table(errors)
        );
    }
}

#[test]
fn a_depth_tapered_cantilever_converges_to_the_exact_frequencies() {
    // Depth falling linearly to half at the tip: E I cubic along the span, each element's
    // fit linear. The fit keeps E I's integrals against 1 and xi, so its energy error is of
    // the fit's error times the curvature's variation over the element, O(h^4) like the
    // interpolation's.
    let p = BeamParams::default();
    let errors = tapered_errors(p, false, move |r| {
        scaled_section(&BeamParams::default(), 1.0, 1.0 - 0.5 * r / 10.0, false)
    });
    eprintln!(
        "depth taper, errors at 4, 8, 16, 32 elements: {}",
        table(&errors)
    );
    assert_fourth_order(&errors);
}

#[test]
fn a_stubby_tapered_timoshenko_cantilever_converges_to_the_exact_frequencies() {
    // One metre of the benchmark section (slenderness 45), uniform and with the depth tapered to
    // half. The element's shear strain `w' - psi` is constant along it (its interpolation is the
    // uniform beam's static solution, whose shear force is constant), while in a vibration the
    // shear force varies along the span: an O(h) strain error and an O(h^2) frequency error,
    // with the shear flexibility as its constant (invisible on a slender beam, where the cubic
    // bending interpolation's O(h^4) dominates). Measured between 16 and 32 elements: orders 1.7
    // to 2.04, errors below 2.7e-4 on 32 elements.
    let p = BeamParams {
        length: 1.0,
        ..BeamParams::default()
    };
    for taper in [0.0, 0.5] {
        let errors = tapered_errors(p, true, move |r| {
            scaled_section(&BeamParams::default(), 1.0, 1.0 - taper * r, true)
        });
        eprintln!(
            "stubby Timoshenko, depth taper {taper}, errors at 4, 8, 16, 32 elements: {}",
            table(&errors)
        );
        for i in 0..3 {
            let rate = order(errors[2][i], errors[3][i]);
            assert!(errors[3][i] < 5e-4, "mode {i}: {}", table(&errors));
            assert!((1.6..2.5).contains(&rate), "mode {i}: {}", table(&errors));
        }
    }
}

#[test]
fn a_tapered_cantilever_sags_under_its_weight_as_its_moment_integral_says() {
    // Horizontal cantilever, gravity along -y, small enough to stay linear. The exact sag:
    // M(r) = -g int_r^L rho A(s) (s - r) ds, w'' = M / E I, w(0) = w'(0) = 0, by the
    // trapezoidal rule on a fine grid (error O(h^2) = 1e-8 relative).
    let p = BeamParams::default();
    let g = 1e-3;
    let section =
        move |r: f64| scaled_section(&BeamParams::default(), 1.0, 1.0 - 0.5 * r / 10.0, false);
    let n = 20_000;
    let h = p.length / n as f64;
    let r: Vec<f64> = (0..=n).map(|i| i as f64 * h).collect();
    let m: Vec<f64> = r.iter().map(|&x| section(x).mass_per_length).collect();
    // Shear V(r) = g int_r^L m, moment M(r) = -int_r^L V, integrated from the tip.
    let (mut v, mut moment) = (vec![0.0; n + 1], vec![0.0; n + 1]);
    for i in (0..n).rev() {
        v[i] = v[i + 1] + 0.5 * h * g * (m[i] + m[i + 1]);
        moment[i] = moment[i + 1] - 0.5 * h * (v[i] + v[i + 1]);
    }
    let (mut slope, mut sag) = (0.0, 0.0);
    for i in 0..n {
        let k0 = moment[i] / section(r[i]).bending_stiffness;
        let k1 = moment[i + 1] / section(r[i + 1]).bending_stiffness;
        let next = slope + 0.5 * h * (k0 + k1);
        sag += 0.5 * h * (slope + next);
        slope = next;
    }
    let weight = v[0];
    let weight_moment = -moment[0];
    let mut errors = Vec::new();
    for elements in [8, 16] {
        let mut beam = NumericBeam::new(NumericConfig {
            rotation: constant(0.0),
            ..numeric(elements, false, 0, Sections::function(section))
        })
        .unwrap();
        let eq = sag_under_gravity(&mut beam, g);
        let tip_v = eq.q[eq.q.len() - 2];
        let err = (tip_v - sag).abs() / sag.abs();
        eprintln!("{elements} elements: sag {tip_v:e}, exact {sag:e}, error {err:e}");
        errors.push(err);
        if elements == 16 {
            // The fourth order of the cubic elements on a smooth section: 6.4e-6 on 8
            // elements, 4.1e-7 on 16, 15.4 times less.
            let ratio = errors[0] / err;
            assert!(err < 1e-6, "{elements} elements: {tip_v} {sag}");
            assert!(ratio > 12.0 && ratio < 20.0, "{errors:?}");
        }
        let root = beam
            .assembly()
            .root_loads(0.0, &[eq.q.clone(), vec![0.0; eq.q.len()]].concat())
            .unwrap();
        assert!(
            (root.shear - weight).abs() < 1e-7 * weight,
            "{root:?} {weight}"
        );
        assert!(
            (root.moment - weight_moment).abs() < 1e-7 * weight_moment,
            "{root:?} {weight_moment}"
        );
    }
}

#[test]
fn the_energy_account_of_a_loaded_tapered_spin_up_closes() {
    // The taper with every property changing, model 4, a tip mass, gravity and a varying tip
    // load, along the paper's spin-up: drive work plus load work equals the change of kinetic,
    // strain and gravity energy.
    let p = BeamParams::default();
    let mut beam = NumericBeam::new(NumericConfig {
        membrane: Membrane::Averaged,
        ..numeric(4, true, GEOMETRIC_ORDER_FULL, taper(&p))
    })
    .unwrap();
    load_for_the_account(&mut beam, 0.5, 9.81, 5.0);
    let (last, worst, swing) = spin_up_energy_account(&mut beam, 0.001);
    eprintln!("{last:?}, worst residual {worst:e}");
    assert!(swing > 10.0, "{last:?}");
    // The account is integrated by the trapezoidal rule over the outputs, O(dt^2): measured
    // 4.3e-3 J over 2 ms outputs and 1.1e-3 J over 1 ms (the rule's factor 4; the integration
    // error is far below), of 513 J of drive work and a 31 J load work, so 4e-6 of the work
    // bounds it at 1 ms with a margin of 2 and an error in any term of the account would not.
    assert!(
        worst <= 4e-6 * swing.max(last.drive_work),
        "{worst} {last:?}"
    );
}
