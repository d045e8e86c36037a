//! Model 4 in the element chord frames against the geometrically exact, shear-deformable rod of
//! `flexbeam_testkit::reissner` (FORMULATION.md §3, "Strains in the chord frame").
//!
//! - The stubby scene (L = 1 m, 0.1 x 0.2 m section, the benchmark's spin-up scaled to its
//!   bending time), where shear adds 5 % to the peak and the centrifugal load stretches the root
//!   by several per cent: Timoshenko model 4 with the averaged membrane converges at second order
//!   to the rod of its own material law, St Venant-Kirchhoff; Euler-Bernoulli elements stay
//!   several per cent too stiff.
//! - The benchmark: the same variant converges at second order from below, and the cause of
//!   its error is the elements' constant axial force: on a spinning cantilever under a small
//!   tip force, model 4's error equals that of a Hermite beam that carries each element's mean
//!   centrifugal tension, while the tension's linear fit per element leaves almost none.
//! - With the tension's linear variation along each element (`NumericConfig::linear_tension`,
//!   `tension: linear`), model 4 is within 0.02 % of the exact peak from 2 elements on on the
//!   benchmark and within 0.04 % from 4 on the stubby scene; its energy account closes on a
//!   prescribed spin-up, a free hub conserves its angular momentum and energy, and elements
//!   that do not carry one axial force refuse it.
//!
//! The peak tip deflections are located by `peak_tip_uy` (Radau IIA, rtol 1e-7, a second pass
//! around the largest sample), which keeps the integration error below 1e-7 of the peak; the
//! references are Richardson extrapolations of 32 and 64 segments, within 1e-7 of those of 64
//! and 128 (`cargo run --release --example reissner_benchmark`).

use flexbeam::numeric::{Membrane, NumericBeam, NumericConfig, GEOMETRIC_ORDER_FULL};
use flexbeam::{BeamParams, Rotation};
use flexbeam_testkit::reissner::{
    benchmark_rotation, peak_tip_uy, richardson, similar_spin_up, spin_up_peak, stubby_params,
    MaterialLaw, PeakOptions,
};

/// Chord-frame model 4 with the averaged membrane on `elements` elements, each carrying its
/// mean tension or (`linear_tension`) the tension's linear variation.
fn model4(
    params: BeamParams,
    rotation: &Rotation,
    elements: usize,
    shear: bool,
    linear_tension: bool,
) -> NumericBeam {
    NumericBeam::new(NumericConfig {
        elements,
        shear,
        geometric_order: GEOMETRIC_ORDER_FULL,
        membrane: Membrane::Averaged,
        corotational: true,
        linear_tension,
        params,
        rotation: rotation.clone(),
        ..NumericConfig::default()
    })
    .unwrap()
}

/// Peak `|u_y|` of [`model4`] with the mean tension.
fn model4_peak(
    params: BeamParams,
    rotation: &Rotation,
    elements: usize,
    shear: bool,
    t_end: f64,
    options: &PeakOptions,
) -> f64 {
    let mut beam = model4(params, rotation, elements, shear, false);
    peak_tip_uy(&mut beam, t_end, options).unwrap().peak
}

/// The relative errors of [`model4`] with the tension's linear variation against `exact` on
/// each mesh of `meshes`.
fn linear_tension_errors(
    params: BeamParams,
    rotation: &Rotation,
    meshes: &[usize],
    t_end: f64,
    options: &PeakOptions,
    exact: f64,
) -> Vec<f64> {
    meshes
        .iter()
        .map(|&n| {
            let mut beam = model4(params, rotation, n, true, true);
            peak_tip_uy(&mut beam, t_end, options).unwrap().peak / exact - 1.0
        })
        .collect()
}

/// The rod's converged peak for `law`: 32 and 64 segments, extrapolated at second order.
fn exact_peak(
    params: BeamParams,
    law: MaterialLaw,
    rotation: &Rotation,
    t_end: f64,
    options: &PeakOptions,
) -> f64 {
    let peak = |n| {
        spin_up_peak(params, law, rotation.clone(), n, t_end, options)
            .unwrap()
            .peak
    };
    richardson(peak(32), peak(64), 2.0)
}

fn options(output_step: f64) -> PeakOptions {
    PeakOptions {
        rtol: 1e-7,
        atol: 1e-10,
        output_step,
        ..PeakOptions::default()
    }
}

#[test]
fn stubby_model4_converges_to_the_rod_of_its_own_law() {
    let params = stubby_params();
    let (rotation, t_end) = similar_spin_up(&params);
    let options = options(t_end / 1500.0);
    let svk = exact_peak(
        params,
        MaterialLaw::GreenLagrange,
        &rotation,
        t_end,
        &options,
    );
    let stretch = exact_peak(params, MaterialLaw::Stretch, &rotation, t_end, &options);
    // The law matters at these strains: measured 0.0622014 m (St Venant-Kirchhoff) against
    // 0.0638056 m (linear in the stretch), -2.51 %.
    assert!(
        (svk / stretch - 1.0 + 0.0251).abs() < 5e-4,
        "{svk} {stretch}"
    );

    let e8 = model4_peak(params, &rotation, 8, true, t_end, &options) / svk - 1.0;
    let e16 = model4_peak(params, &rotation, 16, true, t_end, &options) / svk - 1.0;
    // Measured -0.194 % and -0.051 %: second order (ratio 3.8), from below.
    assert!(e16 < 0.0 && e16 > -1e-3, "16 elements: {e16:e}");
    assert!((3.0..5.0).contains(&(e8 / e16)), "{e8:e} {e16:e}");

    // Euler-Bernoulli elements leave out the 5 % that shear adds: measured -4.65 % at 16.
    let eb = model4_peak(params, &rotation, 16, false, t_end, &options) / svk - 1.0;
    assert!(eb < -0.04 && eb > -0.05, "Euler-Bernoulli: {eb:e}");

    // With the tension's linear variation along each element (Timoshenko shape functions,
    // phi up to 32 here): measured -0.033 %, -0.010 %, -0.005 % at 4, 8, 16 elements.
    let linear = linear_tension_errors(params, &rotation, &[4, 8, 16], t_end, &options, svk);
    assert!(linear[0].abs() < 4e-4, "{linear:?}");
    assert!(linear[1..].iter().all(|e| e.abs() < 1.5e-4), "{linear:?}");
}

#[test]
fn benchmark_model4_converges_from_below() {
    let params = BeamParams::default();
    let rotation = benchmark_rotation();
    // Just past the peak near 6.76 s.
    let (t_end, options) = (7.0, options(0.01));
    let exact = exact_peak(params, MaterialLaw::Stretch, &rotation, t_end, &options);
    // 0.5738390 m from 64 and 128 segments over the whole manoeuvre.
    assert!((exact - 0.5738390).abs() < 2e-7, "{exact}");
    let e8 = model4_peak(params, &rotation, 8, true, t_end, &options) / exact - 1.0;
    let e16 = model4_peak(params, &rotation, 16, true, t_end, &options) / exact - 1.0;
    // Measured -0.166 % and -0.044 %, order 1.9: the elements' axial force is constant along
    // each element, so the centrifugal stiffening it carries is the element mean of the exact,
    // root-heavy tension, an O(h^2) excess (FORMULATION.md §3).
    assert!(e16 < 0.0 && e16 > -6e-4, "16 elements: {e16:e}");
    assert!(e8 < 0.0 && e8 > -2e-3, "8 elements: {e8:e}");
    assert!((3.0..5.0).contains(&(e8 / e16)), "{e8:e} {e16:e}");

    // With the tension's linear variation along each element the mesh error all but goes:
    // measured -0.019 %, +0.0068 %, +0.0003 %, -0.0023 % at 2, 4, 8, 16 elements, on the
    // way to the St Venant-Kirchhoff rod's -0.0032 % (the law of model 4, 0.5738206 m).
    let linear = linear_tension_errors(params, &rotation, &[2, 4, 8, 16], t_end, &options, exact);
    assert!(linear[0].abs() < 2e-4, "{linear:?}");
    assert!(linear[1..].iter().all(|e| e.abs() < 1e-4), "{linear:?}");
}

/// The in-plane deflection of a cantilever spinning at `omega` under a small transverse tip
/// force, by `elements` cubic Hermite elements (exact stiffness and consistent mass, 5-point
/// Gauss quadrature): `EI v'''' - (N v')' - rho A omega^2 v = 0`, `EI v''' - N v' = -P` at the
/// tip. The tension `N(x) = rho A omega^2 (L^2 - x^2) / 2` enters exactly, as its mean over each
/// element, or as its linear L2 fit over each element, as `tension` says.
fn spinning_cantilever(
    params: &BeamParams,
    omega: f64,
    p: f64,
    elements: usize,
    tension: Tension,
) -> f64 {
    let (l, ei, rho_a) = (
        params.length,
        params.youngs_modulus * params.second_moment,
        params.mass_per_length,
    );
    let n_exact = |x: f64| rho_a * omega * omega * (l * l - x * x) / 2.0;
    let gauss = [
        (-0.906_179_845_938_664, 0.236_926_885_056_189),
        (-0.538_469_310_105_683, 0.478_628_670_499_366),
        (0.0, 0.568_888_888_888_889),
        (0.538_469_310_105_683, 0.478_628_670_499_366),
        (0.906_179_845_938_664, 0.236_926_885_056_189),
    ];
    let h = l / elements as f64;
    let size = 2 * elements;
    let mut k = nalgebra::DMatrix::<f64>::zeros(size, size);
    for el in 0..elements {
        let x0 = el as f64 * h;
        // Mean and slope of the tension's linear L2 fit over the element.
        let (mut mean, mut slope) = (0.0, 0.0);
        for &(g, w) in &gauss {
            let xi = 0.5 * (1.0 + g);
            mean += 0.5 * w * n_exact(x0 + h * xi);
            slope += 6.0 * w * n_exact(x0 + h * xi) * (xi - 0.5);
        }
        for &(g, w) in &gauss {
            let xi = 0.5 * (1.0 + g);
            let t = match tension {
                Tension::Exact => n_exact(x0 + h * xi),
                Tension::Mean => mean,
                Tension::Linear => mean + slope * (xi - 0.5),
            };
            let shape = [
                1.0 - 3.0 * xi * xi + 2.0 * xi.powi(3),
                h * (xi - 2.0 * xi * xi + xi.powi(3)),
                3.0 * xi * xi - 2.0 * xi.powi(3),
                h * (xi.powi(3) - xi * xi),
            ];
            let slope_of = [
                (6.0 * xi * xi - 6.0 * xi) / h,
                1.0 - 4.0 * xi + 3.0 * xi * xi,
                (6.0 * xi - 6.0 * xi * xi) / h,
                3.0 * xi * xi - 2.0 * xi,
            ];
            let curvature = [
                (12.0 * xi - 6.0) / (h * h),
                (6.0 * xi - 4.0) / h,
                (6.0 - 12.0 * xi) / (h * h),
                (6.0 * xi - 2.0) / h,
            ];
            let wt = 0.5 * w * h;
            for a in 0..4 {
                for b in 0..4 {
                    let kab = ei * curvature[a] * curvature[b] + t * slope_of[a] * slope_of[b]
                        - rho_a * omega * omega * shape[a] * shape[b];
                    // Node `el` is the clamp for element 0.
                    let (ra, rb) = (2 * el + a, 2 * el + b);
                    if ra >= 2 && rb >= 2 {
                        k[(ra - 2, rb - 2)] += wt * kab;
                    }
                }
            }
        }
    }
    let mut f = nalgebra::DVector::zeros(size);
    f[size - 2] = p;
    k.lu().solve(&f).unwrap()[size - 2]
}

#[derive(Clone, Copy)]
enum Tension {
    Exact,
    Mean,
    Linear,
}

#[test]
fn benchmark_error_is_the_element_mean_tension() {
    // The benchmark beam held at 2.4 rad/s (its rate near the peak) under a tip force that
    // bends it by 1e-4 of its length: the centrifugal tension carries twice the bending
    // stiffness there (N(0) L^2 / EI = 2.5).
    let params = BeamParams::default();
    let omega = 2.4;
    let ei = params.youngs_modulus * params.second_moment;
    let p = 3e-4 * ei / params.length.powi(2);
    let exact = spinning_cantilever(&params, omega, p, 256, Tension::Exact);
    let mut previous: Option<f64> = None;
    for elements in [4, 8, 16] {
        let model = |load: f64, linear_tension: bool| {
            let rotation = flexbeam::rotation::constant(omega);
            let mut beam = model4(params, &rotation, elements, false, linear_tension);
            beam.assembly_mut()
                .set_tip_load(Some(flexbeam::TipLoad::constant(0.0, load, 0.0)))
                .unwrap();
            let options = flexbeam::StaticOptions {
                omega,
                ..flexbeam::StaticOptions::default()
            };
            let q = beam.assembly().static_equilibrium(&options).unwrap().q;
            q[3 * elements - 2]
        };
        // The tip force's own deflection, by the difference of two equilibria.
        let error = (model(p, false) - model(0.0, false)) / exact - 1.0;
        let with_linear = (model(p, true) - model(0.0, true)) / exact - 1.0;
        let mean = spinning_cantilever(&params, omega, p, elements, Tension::Mean) / exact - 1.0;
        let linear =
            spinning_cantilever(&params, omega, p, elements, Tension::Linear) / exact - 1.0;
        println!(
            "{elements} elements: model 4 {error:+.3e}, mean tension {mean:+.3e}, \
             linear tension {linear:+.1e}, model 4 with it {with_linear:+.2e}"
        );
        // Measured at 4, 8, 16 elements: model 4 -8.058e-3, -2.039e-3, -5.244e-4; the
        // Hermite beam with each element's mean tension -8.040e-3, -2.020e-3, -5.056e-4, so
        // the same discretisation error; the remaining 1.9e-5, the same on every mesh, is
        // model 4's finite-strain physics (the tension's stretch stiffens the bending by
        // 3 N / EA). With the tension's linear fit per element the error is -2.1e-5, -1.3e-6,
        // +2.8e-8: what an element with a quadratic axial field would carry.
        assert!((error - mean).abs() < 3e-5, "{error:e} {mean:e}");
        // Model 4 carrying the linear variation (`NumericConfig::linear_tension`) is the
        // Hermite beam with the linear fit, up to the same offset: measured -3.9e-5, -2.0e-5,
        // -1.9e-5.
        assert!(
            (with_linear - linear).abs() < 3e-5,
            "{with_linear:e} {linear:e}"
        );
        assert!(
            linear.abs() < 3e-5 && linear.abs() < 0.01 * mean.abs(),
            "{linear:e}"
        );
        if let Some(coarse) = previous {
            assert!(
                ((coarse / mean).log2() - 2.0).abs() < 0.05,
                "{coarse:e} {mean:e}"
            );
        }
        previous = Some(mean);
    }
}

#[test]
fn linear_tension_keeps_the_energy_account() {
    // The term is part of the kinetic energy (`w^2/2 e^T C e`), the drive torque and the hub's
    // inertia: the spin-up's account closes, outputs every 1 ms, to the trapezoidal rule's
    // error over the outputs, as without it (measured 2.4e-5 J of 678 J of drive work over
    // [0, 6] s; 9.8e-5 J at 2 ms outputs, with or without the term).
    let params = BeamParams::default();
    let mut beam = model4(params, &benchmark_rotation(), 4, true, true);
    let (last, worst, _) = flexbeam_testkit::loaded::spin_up_energy_account(&mut beam, 0.001);
    println!("{last:?}, worst residual {worst:e}");
    assert!(last.drive_work > 100.0, "{last:?}");
    assert!(worst <= 1e-7 * last.drive_work, "{worst} {last:?}");
}

/// A torque pulse over the first second that spins the benchmark beam (about 400 kg m^2 about
/// the hub) up to about 3 rad/s, then none.
fn pulse(t: f64, _y: &[f64]) -> f64 {
    if t < 1.0 {
        2400.0 * (std::f64::consts::PI * t).sin().powi(2)
    } else {
        0.0
    }
}

#[test]
fn free_hub_with_linear_tension_conserves_momentum_and_energy() {
    use flexbeam::numeric::free::{FreeHub, NumericFreeBeam};
    use flexbeam::{Method, Simulate};
    let config = NumericConfig {
        elements: 4,
        geometric_order: GEOMETRIC_ORDER_FULL,
        membrane: Membrane::Averaged,
        corotational: true,
        linear_tension: true,
        ..NumericConfig::default()
    };
    let mut num = NumericFreeBeam::new(config.clone(), FreeHub::new(2.0, pulse)).unwrap();
    let mean = NumericFreeBeam::new(
        NumericConfig {
            linear_tension: false,
            ..config
        },
        FreeHub::new(2.0, pulse),
    )
    .unwrap();
    let run = num
        .simulator()
        .solver(Method::Radau5)
        .rtol(1e-9)
        .atol(1e-12)
        .output_times((0..=60).map(|k| 1.0 + 0.1 * k as f64).collect())
        .run(0.0..=7.0)
        .unwrap();
    let y0 = &run.states()[0];
    let (h0, e0) = (num.angular_momentum(y0), num.energy(y0));
    let (mut dh, mut de, mut share) = (0.0f64, 0.0f64, 0.0f64);
    for y in run.states() {
        dh = dh.max((num.angular_momentum(y) - h0).abs() / h0);
        de = de.max((num.energy(y) - e0).abs() / e0);
        // The term's part of the energy and of the momentum, w^2/2 e^T C e and w e^T C e:
        // what the same state has without it.
        share = share
            .max(((num.energy(y) - mean.energy(y)) / e0).abs())
            .max(((num.angular_momentum(y) - mean.angular_momentum(y)) / h0).abs());
    }
    println!(
        "H = {h0:.6}, E = {e0:.6}: relative drift {dh:.1e}, {de:.1e}; the term's share {share:.1e}"
    );
    // Measured: the term carries up to 3.1e-5 of the energy or the momentum, and they are kept
    // to 1.6e-13 (momentum) and 5.5e-13 (energy), so a wrong sign or factor in the hub's share
    // would show by eight orders of magnitude. The bound is the run's tolerance: an error of
    // 3e-5 of the term's share would break it.
    assert!(share > 1e-6, "{share:e}");
    assert!(dh < 1e-9 && de < 1e-9, "{dh:e} {de:e}");
}

#[test]
fn linear_tension_needs_elements_with_one_axial_force() {
    // The paper's membrane (the default) and model 1 have no single axial force per element:
    // the configuration and the assembly's setter both refuse the term.
    for (geometric_order, membrane) in [(2, Membrane::Paper), (0, Membrane::Averaged)] {
        let config = NumericConfig {
            geometric_order,
            membrane,
            ..NumericConfig::default()
        };
        let refused = NumericBeam::new(NumericConfig {
            linear_tension: true,
            ..config.clone()
        });
        assert!(
            matches!(
                refused,
                Err(flexbeam::Error::InvalidParameter {
                    field: "linear_tension",
                    ..
                })
            ),
            "{refused:?}"
        );
        let mut beam = NumericBeam::new(config).unwrap();
        assert!(beam.assembly_mut().set_linear_tension(true).is_err());
        assert!(!beam.assembly().linear_tension());
        beam.assembly_mut().set_linear_tension(false).unwrap();
    }
}
