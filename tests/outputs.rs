//! Engineering outputs of a beam on a prescribed rotation.
//!
//! Root loads (`Assembly::root_loads`, `BeamModel::root_history`): the generalized forces the
//! hub applies through the clamp, from element 0's node-a equations.
//!
//! - Static cantilever, model 1, tip load `P` (the state `K^-1 P`, accelerations zero): shear
//!   `-P` and moment `-P L` to 1e-8 relative, for generated and numeric beams, Timoshenko and
//!   Euler-Bernoulli (the overall balance holds exactly for the discretised beam).
//! - Centrifugal equilibrium at a constant 0.3 rad/s: the axial force is minus
//!   `int rho A Omega^2 x dx` over the span to 1e-6 (the deflection changes it by about
//!   `rho Omega^2 L^2 / (3 E)` = 1.3e-7 relative).
//! - Along the spin-up the generated and the numeric beam give the same root history.
//! - Drive torque (`Assembly::drive_torque`) along the spin-up: the free hub's inverse dynamics
//!   (`NumericFreeBeam::torque_for`) at the same states gives the same history to 1e-6 of its
//!   peak, and the drive's work `int tau w dt` equals the change of kinetic plus strain energy.
//! - Strain energy (`Assembly::strain_energy`): generated kernels, in the floating and the chord
//!   frames, against the numeric formalism's along the spin-up, to 1e-12.

use flexbeam::numeric::free::{FreeHub, NumericFreeBeam};
use flexbeam::numeric::modal::centrifugal_equilibrium;
use flexbeam::numeric::{NumericBeam, NumericConfig};
use flexbeam::prelude::*;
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
        let r = num.assembly().root_loads_with(0.0, &y, &zero);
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
            let g = generated.assembly().root_loads_with(0.0, &y, &zero);
            assert!((g.shear + p).abs() <= 1e-8 * p, "{g:?}");
            assert!((g.moment + p * length).abs() <= 1e-8 * p * length, "{g:?}");
        }
    }
}

#[test]
fn the_centrifugal_load_is_carried_at_the_root() {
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
    let r = num.assembly().root_loads(0.0, &y).unwrap();
    let p = num.params();
    let (a, b) = (p.hub_radius, p.hub_radius + p.length);
    let expected = -p.mass_per_length * omega * omega * (b * b - a * a) / 2.0;
    println!(
        "axial {:.1e} relative",
        (r.axial - expected).abs() / expected.abs()
    );
    assert!(
        (r.axial - expected).abs() <= 1e-6 * expected.abs(),
        "{r:?} {expected}"
    );
    assert!(r.shear.abs() <= 1e-6 * expected.abs(), "{r:?}");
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
