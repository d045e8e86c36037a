//! Engineering outputs of a beam on a prescribed rotation.
//!
//! Root loads (`Assembly::root_loads`, `BeamModel::root_history`): the generalized forces the
//! hub applies through the clamp, from element 0's node-a equations.
//!
//! - Static cantilever, model 1, tip load `P` (the state `K^-1 P`, accelerations zero): shear
//!   `-P` and moment `-P L` to 1e-8 relative, for generated and numeric beams, Timoshenko and
//!   Euler-Bernoulli (the overall balance holds exactly for the discretised beam).
//! - Centrifugal equilibrium at a constant 0.3 rad/s: the axial force at the root is minus
//!   `int rho A Omega^2 x dx` over the span to 1e-6 of it (the deflection changes it by about
//!   `rho Omega^2 L^2 / (3 E)` = 1.3e-7 relative), and through every node the outboard part's.
//! - Along the spin-up the generated and the numeric beam give the same root history.
//! - Drive torque (`Assembly::drive_torque`) along the spin-up: the free hub's inverse dynamics
//!   (`NumericFreeBeam::torque_for`) at the same states gives the same history to 1e-6 of its
//!   peak, and the drive's work `int tau w dt` equals the change of kinetic plus strain energy.
//! - Section loads (`Assembly::section_loads`) through every node: under the static tip load
//!   shear `-P` and moment `-P (L - x)` to 1e-8; under the centrifugal load the axial force is
//!   minus the outboard part's `int_x^L rho A Omega^2 x dx` to 1e-6 of the root's.
//! - Deformed shape (`Assembly::deformed_shape`): the static tip-loaded cantilever's exact
//!   deflection between the nodes (which the element's shape functions contain) to 1e-10 of the
//!   tip's, Timoshenko and Euler-Bernoulli; the inertial shape is the floating one turned by the
//!   hub angle.
//! - Energy balance (`Assembly::energy_balance`) of a damped spin-up: drive work equals the
//!   energy gained plus the energy dissipated, to 1e-3 of the dissipated energy.
//! - A free hub (`FreeAssembly::accelerations`, `root_loads`, `deformed_shape`): along a slew
//!   its accelerations are its ODE system's mass solve (1e-10), and its root loads those of the
//!   prescribed rotation with the hub's angle, rate and acceleration at each instant (1e-9).
//! - Strain energy (`Assembly::strain_energy`): generated kernels, in the floating and the chord
//!   frames, against the numeric formalism's along the spin-up, to 1e-12.
//! - A state of another size (the coordinates alone, a free hub's state, accelerations of
//!   another mesh) is an error naming both lengths, or for the outputs that return a plain
//!   value a panic with that message; loads of a state that is not finite are an error.

use flexbeam::numeric::free::{FreeHub, NumericFreeBeam};
use flexbeam::numeric::modal::centrifugal_equilibrium;
use flexbeam::numeric::{NumericBeam, NumericConfig};
use flexbeam::prelude::*;
use flexbeam_testkit::loaded::{
    load_for_the_account, spin_up_energy_account, spin_up_energy_account_to,
};
use nalgebra::{DMatrix, DVector};

beam_system! {
    struct Rest {
        elements: 6,
        geometric_order: 0,
        rotation: constant(0.0),
    }
    struct Blade {
        elements: 4,
        membrane: averaged,
    }
    struct ChordBlade {
        elements: 4,
        geometric_order: full,
        membrane: averaged,
        corotational: true,
    }
}

/// `K^-1 P e_v(tip)`: the static deflection of model 1 under a transverse tip load `p`.
fn tip_loaded(k: &DMatrix<f64>, p: f64) -> Vec<f64> {
    let n = k.nrows();
    let mut f = DVector::zeros(n);
    f[n - 2] = p;
    let q = k.clone().lu().solve(&f).unwrap();
    let mut y = q.as_slice().to_vec();
    y.extend(vec![0.0; n]);
    y
}

#[test]
fn a_static_tip_load_is_balanced_at_the_root() {
    let p = 250.0;
    for shear in [true, false] {
        let num = NumericBeam::new(NumericConfig {
            elements: 6,
            shear,
            geometric_order: 0,
            rotation: constant(0.0),
            ..NumericConfig::default()
        })
        .unwrap();
        let n = 18;
        let y = tip_loaded(&num.tangent_stiffness(&vec![0.0; n]), p);
        let zero = vec![0.0; n];
        let length = num.params().length;
        let r = num.assembly().root_loads_with(0.0, &y, &zero).unwrap();
        println!(
            "shear {shear}: shear {:.1e}, moment {:.1e} relative",
            (r.shear + p).abs() / p,
            (r.moment + p * length).abs() / (p * length)
        );
        assert!((r.shear + p).abs() <= 1e-8 * p, "{r:?}");
        assert!((r.moment + p * length).abs() <= 1e-8 * p * length, "{r:?}");
        assert!(r.axial.abs() <= 1e-8 * p, "{r:?}");
        if shear {
            let generated = Rest::default();
            let g = generated
                .assembly()
                .root_loads_with(0.0, &y, &zero)
                .unwrap();
            assert!((g.shear + p).abs() <= 1e-8 * p, "{g:?}");
            assert!((g.moment + p * length).abs() <= 1e-8 * p * length, "{g:?}");
        }
        // Through every node the outboard part carries the tip load P: shear -P, moment
        // -P (L - x).
        let mut cases = vec![num.assembly().section_loads_with(0.0, &y, &zero).unwrap()];
        if shear {
            cases.push(
                Rest::default()
                    .assembly()
                    .section_loads_with(0.0, &y, &zero)
                    .unwrap(),
            );
        }
        for sections in cases {
            assert_eq!(sections.len(), 7);
            for s in &sections {
                assert!((s.shear + p).abs() <= 1e-8 * p, "{s:?}");
                assert!(
                    (s.moment + p * (length - s.x)).abs() <= 1e-8 * p * length,
                    "{s:?}"
                );
                assert!(s.axial.abs() <= 1e-8 * p, "{s:?}");
            }
        }
    }
}

#[test]
fn generated_and_numeric_root_histories_agree() {
    let mut blade = Blade::default();
    let run = blade.simulate(0.0..=8.0).unwrap();
    let num = NumericBeam::new(NumericConfig {
        membrane: flexbeam::numeric::Membrane::Averaged,
        ..NumericConfig::default()
    })
    .unwrap();
    let g = blade.root_history(&run).unwrap().unwrap();
    let n = num.root_history(&run).unwrap().unwrap();
    let scale = g.iter().fold(0.0f64, |m, l| m.max(l.moment.abs()));
    assert!(scale > 10.0, "{scale}");
    for (a, b) in g.iter().zip(&n) {
        for (x, y) in [(a.axial, b.axial), (a.shear, b.shear), (a.moment, b.moment)] {
            assert!((x - y).abs() <= 1e-9 * scale, "{a:?} {b:?}");
        }
    }
}

fn no_torque(_t: f64, _y: &[f64]) -> f64 {
    0.0
}

#[test]
fn drive_torque_is_the_free_hubs_inverse_dynamics() {
    let mut blade = Blade::default();
    let run = blade.simulate(0.0..=10.0).unwrap();
    let torque = blade.assembly().drive_torque_history(&run).unwrap();
    let config = NumericConfig {
        membrane: flexbeam::numeric::Membrane::Averaged,
        ..NumericConfig::default()
    };
    let free = NumericFreeBeam::new(config, FreeHub::new(0.0, no_torque)).unwrap();
    let rotation = flexbeam_testkit::scene::rotation();
    let peak = torque.iter().fold(0.0f64, |m, x| m.max(x.1.abs()));
    assert!(peak > 1.0, "{peak}");
    let mut worst = 0.0f64;
    for (k, &(t, tau)) in torque.iter().enumerate() {
        let (q, qd) = run.states()[k].split_at(12);
        let inverse = free.torque_for(rotation.at(t), q, qd).unwrap();
        worst = worst.max((tau - inverse).abs() / peak);
    }
    println!("peak drive torque {peak:.4} N m, largest difference {worst:.1e} of it");
    assert!(worst <= 1e-6);
}

/// Inverse dynamics at a state or rate that is not finite names the input instead of giving a
/// torque of NaN (or a "singular mass matrix").
#[test]
fn inverse_dynamics_of_a_state_that_is_not_finite_is_an_error() {
    let free =
        NumericFreeBeam::new(NumericConfig::default(), FreeHub::new(0.0, no_torque)).unwrap();
    let n = 12;
    let kin = Kinematics {
        theta: 0.0,
        omega: 1.0,
        alpha: 0.5,
    };
    assert!(free
        .torque_for(kin, &vec![0.0; n], &vec![0.0; n])
        .unwrap()
        .is_finite());
    let mut q = vec![0.0; n];
    q[4] = f64::NAN;
    let err = free.torque_for(kin, &q, &vec![0.0; n]).unwrap_err();
    assert!(
        err.to_string().contains("1 entries that are not finite"),
        "{err}"
    );
    let nan_rate = Kinematics {
        omega: f64::NAN,
        ..kin
    };
    let err = free
        .torque_for(nan_rate, &vec![0.0; n], &vec![0.0; n])
        .unwrap_err();
    assert!(err.to_string().contains("omega: NaN"), "{err}");
}

#[test]
fn the_drive_does_the_work_that_the_energy_gains() {
    let mut beam = NumericBeam::new(NumericConfig {
        membrane: flexbeam::numeric::Membrane::Averaged,
        ..NumericConfig::default()
    })
    .unwrap();
    let (t_end, dt) = (8.0, 0.005);
    let run = beam
        .simulator()
        .solver(Method::Radau5)
        .rtol(1e-10)
        .atol(1e-12)
        .output_step(dt)
        .run(0.0..=t_end)
        .unwrap();
    let rotation = flexbeam_testkit::scene::rotation();
    let torque = beam.assembly().drive_torque_history(&run).unwrap();
    let power: Vec<f64> = torque
        .iter()
        .map(|&(t, tau)| tau * rotation.at(t).omega)
        .collect();
    let m = power.len() - 1;
    let work = flexbeam_testkit::numbers::simpson(&power, dt).expect("an even number of intervals");
    let energy = |k: usize| {
        let (t, y) = (run.times()[k], &run.states()[k]);
        beam.assembly().kinetic_energy(t, y) + beam.strain_energy(&y[..12])
    };
    let gained = energy(m) - energy(0);
    println!("work {work:.9e}, energy gained {gained:.9e}");
    assert!(gained > 1.0);
    // Simpson's error at this step and the integration's at rtol 1e-10 are both below 1e-8
    // of the energy.
    assert!((work - gained).abs() <= 1e-8 * gained, "{work} {gained}");
}

#[test]
fn generated_strain_energy_is_the_numeric_one() {
    let mut blade = Blade::default();
    let run = blade.simulate(0.0..=10.0).unwrap();
    let chord = ChordBlade::default();
    let numeric = |order, corotational| {
        NumericBeam::new(NumericConfig {
            geometric_order: order,
            membrane: flexbeam::numeric::Membrane::Averaged,
            corotational,
            ..NumericConfig::default()
        })
        .unwrap()
    };
    let (n3, n4) = (
        numeric(2, false),
        numeric(flexbeam::numeric::GEOMETRIC_ORDER_FULL, true),
    );
    let mut largest = 0.0f64;
    for k in 0..run.times().len() {
        let q = run.q(k);
        let (g, n) = (
            blade.assembly().strain_energy(q).unwrap(),
            n3.strain_energy(q),
        );
        assert!((g - n).abs() <= 1e-12 * n.abs().max(1e-3), "{g} {n}");
        let (g, n) = (
            chord.assembly().strain_energy(q).unwrap(),
            n4.strain_energy(q),
        );
        assert!((g - n).abs() <= 1e-12 * n.abs().max(1e-3), "{g} {n}");
        largest = largest.max(n);
    }
    assert!(largest > 1.0, "{largest}");
}

#[test]
fn the_centrifugal_load_accumulates_towards_the_root() {
    let omega = 0.3;
    let num = NumericBeam::new(NumericConfig {
        elements: 8,
        rotation: constant(omega),
        ..NumericConfig::default()
    })
    .unwrap();
    let q = centrifugal_equilibrium(&num, omega).unwrap();
    let mut y = q.as_slice().to_vec();
    y.extend(vec![0.0; q.len()]);
    let sections = num.assembly().section_loads(0.0, &y).unwrap();
    // The root loads are node 0's.
    let r = num.assembly().root_loads(0.0, &y).unwrap();
    assert_eq!(r, sections[0].at(0.0));
    let p = num.params();
    let tip = p.hub_radius + p.length;
    let root = p.mass_per_length * omega * omega * tip * tip / 2.0;
    for s in &sections {
        // The outboard part's centrifugal load, int_x^L rho A Omega^2 x dx (small deflection:
        // the stretch changes it by about 1.3e-7, as at the root).
        let expected = -p.mass_per_length * omega * omega * (tip * tip - s.x * s.x) / 2.0;
        assert!(
            (s.axial - expected).abs() <= 1e-6 * root,
            "{s:?} {expected}"
        );
        assert!(s.shear.abs() <= 1e-6 * root, "{s:?}");
    }
}

#[test]
fn the_deformed_shape_is_the_static_solution_between_the_nodes() {
    // Model 1 cantilever under a tip load P: the elements' shape functions contain the exact
    // static deflection v(x) = P x^2 (3 L - x) / (6 E I) + P x / (kappa G A) (the shear term
    // for Timoshenko elements only), so the interpolated shape is exact between the nodes.
    let p = 25.0;
    for shear in [true, false] {
        let num = NumericBeam::new(NumericConfig {
            elements: 5,
            shear,
            geometric_order: 0,
            rotation: constant(0.0),
            ..NumericConfig::default()
        })
        .unwrap();
        let y = tip_loaded(&num.tangent_stiffness(&[0.0; 15]), p);
        let bp = *num.params();
        let (l, ei) = (bp.length, bp.youngs_modulus * bp.second_moment);
        let kga = bp.kappa_g() * bp.area;
        let shape = num.assembly().deformed_shape(0.0, &y, 7).unwrap();
        assert_eq!(shape.len(), 5 * 7 + 1);
        let tip = p * l.powi(3) / (3.0 * ei);
        for pt in &shape {
            let x = pt.x;
            let exact =
                p * x * x * (3.0 * l - x) / (6.0 * ei) + if shear { p * x / kga } else { 0.0 };
            assert!(
                (pt.floating[1] - exact).abs() <= 1e-10 * tip,
                "{pt:?} {exact}"
            );
            assert!((pt.floating[0] - x).abs() <= 1e-12 * l, "{pt:?}");
            assert_eq!(pt.inertial, pt.floating);
        }
    }
}

#[test]
fn the_inertial_shape_is_the_floating_one_turned_by_the_hub_angle() {
    let mut blade = Blade::default();
    let run = blade.simulate(0.0..=9.0).unwrap();
    let k = run.times().len() - 1;
    let (t, y) = (run.times()[k], &run.states()[k]);
    let theta = flexbeam_testkit::scene::rotation().at(t).theta;
    let shape = blade.assembly().deformed_shape(t, y, 4).unwrap();
    let (ux, uy) = blade.tip(y);
    let end = shape.last().unwrap();
    assert!((end.floating[0] - (10.0 + ux)).abs() < 1e-12 && (end.floating[1] - uy).abs() < 1e-12);
    for pt in &shape {
        let [x, y] = pt.floating;
        let (s, c) = theta.sin_cos();
        assert!((pt.inertial[0] - (c * x - s * y)).abs() < 1e-12);
        assert!((pt.inertial[1] - (s * x + c * y)).abs() < 1e-12);
    }
    assert!(blade.assembly().deformed_shape(t, y, 0).is_err());
    // A shape too fine to be held (or whose size overflows) is an error, not an abort.
    for per_element in [usize::MAX, 1_000_000_000] {
        let err = blade
            .assembly()
            .deformed_shape(t, y, per_element)
            .unwrap_err();
        assert!(err.to_string().contains("points a shape can have"), "{err}");
    }
    // The coordinates alone give the same shape; a state of another length (a free hub's,
    // one entry longer) is an error, not a shape shifted by one coordinate.
    let q = &y[..blade.dof()];
    assert_eq!(blade.assembly().deformed_shape(t, q, 4).unwrap(), shape);
    let mut longer = vec![0.0];
    longer.extend_from_slice(y);
    assert!(blade.assembly().deformed_shape(t, &longer, 4).is_err());
}

/// The benchmark beam with Rayleigh damping (`a` 0.05, `b` 1e-3) and the averaged membrane.
fn damped_beam() -> NumericBeam {
    NumericBeam::new(NumericConfig {
        membrane: flexbeam::numeric::Membrane::Averaged,
        damping: flexbeam::Damping::Rayleigh { a: 0.05, b: 1e-3 },
        ..NumericConfig::default()
    })
    .unwrap()
}

/// The energy account of `beam` over the spin-up's first 8 s at rtol 1e-9, outputs every
/// 2 ms, checked to close to well within the dissipated energy: leaving the damping out of it
/// would fail.
fn assert_damped_account_closes(beam: &mut NumericBeam) {
    let (last, worst, _) = spin_up_energy_account_to(beam, 0.002, 8.0);
    println!("{last:?}, worst residual {worst:e}");
    assert!(last.dissipated > 1e-4 * last.drive_work, "{last:?}");
    assert!(worst <= 1e-3 * last.dissipated, "{worst} {last:?}");
    assert!(worst <= 1e-7 * last.drive_work, "{worst} {last:?}");
}

#[test]
fn the_energy_balance_closes_with_damping() {
    // Measured: 2321.19 J of work, 0.268 J dissipated, residual 6.8e-5 J (the trapezoidal rule
    // over 2 ms outputs, of order dt^2 / 12 of the power's second derivative over the run).
    assert_damped_account_closes(&mut damped_beam());
}

/// The same account with a tip body and a point mass, which Rayleigh damping's `a M` damps too:
/// the dissipated power `q'^T C q'` is that of the damping force, lumped masses included.
#[test]
fn the_energy_balance_closes_with_damped_lumped_masses() {
    let mut beam = damped_beam();
    beam.assembly_mut()
        .set_tip_body(TipBody {
            mass: 0.5,
            rotary_inertia: 0.02,
            offset: 0.1,
        })
        .unwrap();
    beam.assembly_mut()
        .set_point_masses(vec![PointMass::new(1.0, 6.0)])
        .unwrap();
    // Measured: 2828.6 J of work, 0.553 J dissipated, residual 1.2e-4 J (the trapezoidal
    // rule's error over 2 ms outputs, as without the lumped masses).
    assert_damped_account_closes(&mut beam);
}

#[test]
fn the_energy_balance_counts_gravity_and_the_tip_load() {
    let mut beam = NumericBeam::new(NumericConfig {
        membrane: flexbeam::numeric::Membrane::Averaged,
        ..NumericConfig::default()
    })
    .unwrap();
    load_for_the_account(&mut beam, 1.5, 1.0, 20.0);
    let (last, worst, swing) = spin_up_energy_account(&mut beam, 0.002);
    assert!(swing > 10.0, "{last:?}");
    println!("{last:?}, worst residual {worst:e}");
    // Gravity's potential (10 J at the end) and the load's work (-115 J, most of it through the
    // frame's rotation under the load) enter the account, which closes to 2.1e-4 J, the
    // trapezoidal rule's error over 2 ms outputs. (At g = 9.81 the 1.4 m static sag drives
    // model 3, whose strain energy is not bounded below, unstable: 1 m/s^2 keeps it moderate.)
    assert!(
        worst <= 1e-6 * swing.max(last.drive_work),
        "{worst} {last:?}"
    );
}

/// A slewing torque: on for 2 s, then reversed for 2 s.
fn slew(t: f64, _y: &[f64]) -> f64 {
    if t < 2.0 {
        80.0
    } else if t < 4.0 {
        -80.0
    } else {
        0.0
    }
}

#[test]
fn a_free_hubs_loads_are_those_of_its_motion() {
    // Along a slew: the free hub's accelerations (`FreeAssembly::accelerations`) are those of
    // its ODE system's mass solve, and its root loads are those of the same beam on the
    // prescribed rotation that has the hub's angle, rate and acceleration at that instant.
    let hub_inertia = 20.0;
    let config = NumericConfig {
        membrane: flexbeam::numeric::Membrane::Averaged,
        ..NumericConfig::default()
    };
    let mut beam = NumericFreeBeam::new(config.clone(), FreeHub::new(hub_inertia, slew)).unwrap();
    let run = beam.simulate(0.0..=5.0).unwrap();
    let roots = beam.root_history(&run).unwrap().unwrap();
    let scale = roots.iter().fold(0.0f64, |m, r| m.max(r.moment.abs()));
    assert!(scale > 10.0, "{scale}");
    let size = beam.size();
    let o = size / 2;
    for (k, r) in roots.iter().enumerate().step_by(5) {
        let (t, y) = (run.times()[k], &run.states()[k]);
        let (alpha, qdd) = beam.assembly().accelerations(t, y).unwrap();
        let mut m = DMatrix::zeros(size, size);
        let mut f = vec![0.0; size];
        beam.mass(t, y, &mut m);
        beam.rhs(t, y, &mut f);
        let yd = m.lu().solve(&DVector::from_vec(f)).unwrap();
        assert!((yd[o] - alpha).abs() <= 1e-10 * alpha.abs().max(1.0), "{t}");
        for (a, b) in qdd.iter().zip(yd.iter().skip(o + 1)) {
            assert!((a - b).abs() <= 1e-9 * (1.0 + b.abs()), "{t}: {a} {b}");
        }
        let (theta, w) = (y[0], y[o]);
        let prescribed = NumericBeam::new(NumericConfig {
            rotation: custom(move |_| Kinematics {
                theta,
                omega: w,
                alpha,
            }),
            ..config.clone()
        })
        .unwrap();
        let mut yp = y[1..o].to_vec();
        yp.extend_from_slice(&y[o + 1..]);
        let p = prescribed.assembly().root_loads(t, &yp).unwrap();
        for (a, b) in [(r.axial, p.axial), (r.shear, p.shear), (r.moment, p.moment)] {
            assert!((a - b).abs() <= 1e-9 * scale, "{t}: {r:?} {p:?}");
        }
        // The shape follows the hub angle of the state.
        let tip = *beam
            .assembly()
            .deformed_shape(y, 3)
            .unwrap()
            .last()
            .unwrap();
        let (s, c) = theta.sin_cos();
        let [x, v] = tip.floating;
        assert!((tip.inertial[0] - (c * x - s * v)).abs() < 1e-12);
        assert!((tip.inertial[1] - (s * x + c * v)).abs() < 1e-12);
    }
}

/// An output given a slice of another length than it takes is an error naming both lengths:
/// the coordinates `q` alone where the state `[q, q']` is asked for (`Run::q`), a free hub's
/// state `[theta, q, w, q']` for a prescribed rotation's assembly, accelerations of another
/// mesh. (The coordinates alone panicked on an empty slice deep in the assembly, a longer state
/// gave loads of misaligned coordinates.) The outputs that return a plain value panic with the
/// same message.
#[test]
fn outputs_given_a_state_of_another_size_say_so() {
    let config = NumericConfig {
        elements: 4,
        ..NumericConfig::default()
    };
    let beam = NumericBeam::new(config.clone()).unwrap();
    let free = NumericFreeBeam::new(config, FreeHub::new(1.0, no_torque)).unwrap();
    let a = beam.assembly();
    let n = a.dof();
    let state = vec![0.0; 2 * n];
    let free_state = vec![0.0; 2 * (n + 1)];
    let says = |r: Result<(), flexbeam::Error>, field: &str, len: usize, expected: usize| {
        let message = r.expect_err("a length error").to_string();
        let expect = format!("invalid input `{field}`: length {len} differs from {expected}");
        assert!(message.starts_with(&expect), "{message}");
    };
    says(a.root_loads(0.0, &state[..n]).map(drop), "y", n, 2 * n);
    says(
        a.section_loads(0.0, &free_state).map(drop),
        "y",
        2 * n + 2,
        2 * n,
    );
    says(a.drive_torque(0.0, &state[..n]).map(drop), "y", n, 2 * n);
    let qdd = vec![0.0; n + 3];
    says(
        a.root_loads_with(0.0, &state, &qdd).map(drop),
        "qdd",
        n + 3,
        n,
    );
    says(
        a.section_loads_with(0.0, &state, &qdd).map(drop),
        "qdd",
        n + 3,
        n,
    );
    let f = free.assembly();
    says(f.root_loads(0.0, &state).map(drop), "y", 2 * n, 2 * n + 2);
    says(
        f.accelerations(0.0, &state).map(drop),
        "y",
        2 * n,
        2 * n + 2,
    );
    // The right lengths are served; a state that is not finite is an error, not NaN loads.
    a.root_loads(0.0, &state).unwrap();
    f.root_loads(0.0, &free_state).unwrap();
    let mut nan = state.clone();
    nan[n + 1] = f64::NAN;
    let mut free_nan = free_state.clone();
    free_nan[2] = f64::NAN;
    for message in [
        a.root_loads(0.0, &nan).unwrap_err().to_string(),
        a.section_loads_with(0.0, &nan, &vec![0.0; n])
            .unwrap_err()
            .to_string(),
        a.drive_torque(0.0, &nan).unwrap_err().to_string(),
        f.root_loads(0.0, &free_nan).unwrap_err().to_string(),
    ] {
        assert!(message.contains("at t = 0 is not finite"), "{message}");
    }
    let energy = std::panic::AssertUnwindSafe(|| a.kinetic_energy(0.0, &state[..n]));
    let panic = std::panic::catch_unwind(energy).unwrap_err();
    let message = panic.downcast_ref::<String>().expect("a formatted message");
    assert!(message.contains("length 12 differs from 24"), "{message}");
}

/// A tip that never moves peaks at the start of its history, not at t = 0 outside the span.
#[test]
fn a_tip_at_rest_peaks_at_the_start() {
    let run = Rest::default().simulate(2.0..=3.0).unwrap();
    assert_eq!(run.tip().peak_uy(), (0.0, 2.0));
}

/// A uniform output grid ends on the span's end even where `k dt` rounds past it, and a step
/// below the resolution of the time over the span is refused (its points would coincide).
#[test]
fn a_uniform_output_grid_ends_on_the_span() {
    let mut beam = Rest::default();
    let run = beam
        .simulator()
        .output_step(0.1)
        .run(0.0..=0.9999999999)
        .unwrap();
    assert_eq!(run.times().len(), 11);
    assert_eq!(*run.times().last().unwrap(), 0.9999999999);
    let e = beam
        .simulator()
        .output_step(1e-8)
        .run(1e9..=1e9 + 0.05)
        .unwrap_err();
    assert!(
        matches!(
            e,
            flexbeam::Error::InvalidParameter {
                field: "output_step",
                ..
            }
        ),
        "{e}"
    );
}
