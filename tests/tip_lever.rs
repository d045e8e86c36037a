//! The tip body's lever against the same lever built from the beam itself: a tip body of mass
//! `m` whose centre lies `d` beyond the tip is compared with a beam one segment of length `d`
//! longer, whose last element is stiff and nearly massless and carries a point mass `m` at its
//! end. The flexible part is the same mesh in both (10 elements of 1 m; chord-frame model 4,
//! Timoshenko elements, averaged membrane).
//!
//! The stiff segment turns with the tip section and foreshortens by `d (1 - cos psi)` through
//! its own strains, independently of the tip body's code. That foreshortening is what gives a
//! spinning lever its restoring centrifugal moment `w^2 m d (x_tip + d) psi` (a centrifugal
//! pendulum), and a lever hanging in gravity along the beam its `m g d psi`. With the lever
//! turned only to first order, `(0, d psi)`, the body's centrifugal stiffness on `psi` was
//! `-w^2 m d^2` instead, and gravity gave it none: measured on this scene, the first frequency
//! at 6 rad/s came out 2.847 rad/s against the segment's 3.363 (15 % low), and the static tip
//! deflection 0.9016 m against 0.8731 m (3.3 % high). The segment's end also moves with the
//! exact velocity of the turned lever, `d psi' (-sin psi, cos psi)`: with the lever's velocity
//! kept linear, `(0, d psi')`, the frequencies about a tip turned by 1 rad were up to 12 % off,
//! and a swing to 0.7 rad drifted by 2.4e-2 rad in a second.
//!
//! The segment is 1e3 times stiffer than the beam: its compliance and the rounding of its
//! stiffness leave gaps of at most 1.3e-5 (printed with `--nocapture`; 8e-5 at 1e2 times, and
//! at 1e4 times rounding takes over with 4e-4 on the first mode), hence the tolerance 5e-5.

use flexbeam::modal::{ModalOptions, Mode};
use flexbeam::numeric::free::{FreeHub, NumericFreeBeam};
use flexbeam::numeric::modal::modes;
use flexbeam::numeric::{Membrane, NumericBeam, NumericConfig, GEOMETRIC_ORDER_FULL};
use flexbeam::prelude::*;
use nalgebra::{Complex, DMatrix};

beam_system! {
    /// The benchmark beam (model 3, Timoshenko elements, the paper's spin-up) on 16 elements,
    /// which the integrators take in band form.
    struct Blade16 {
        elements: 16,
    }
}

/// The body: 3 kg, 1 m beyond the 10 m beam's tip, no rotary inertia of its own.
const MASS: f64 = 3.0;
const LEVER: f64 = 1.0;
const LENGTH: f64 = 10.0;

/// The beam configuration shared by both models, `length` long with `elements` elements.
fn config(length: f64, elements: usize, sections: Sections) -> NumericConfig {
    NumericConfig {
        elements,
        shear: true,
        geometric_order: GEOMETRIC_ORDER_FULL,
        membrane: Membrane::Averaged,
        corotational: true,
        rotation: constant(0.0),
        params: BeamParams {
            length,
            ..BeamParams::default()
        },
        sections,
        ..NumericConfig::default()
    }
}

/// The 10 m beam with the tip body.
fn with_body() -> NumericBeam {
    let mut beam = NumericBeam::new(config(LENGTH, 10, Sections::Uniform)).unwrap();
    beam.assembly_mut()
        .set_tip_body(TipBody {
            mass: MASS,
            rotary_inertia: 0.0,
            offset: LEVER,
        })
        .unwrap();
    beam
}

/// The 11 m beam whose last element is the lever: 1e3 times stiffer, 1e-6 times lighter, with
/// the point mass at its end.
fn with_segment() -> NumericBeam {
    let base = Section::of(&BeamParams::default());
    let lever = Section {
        axial_stiffness: 1e3 * base.axial_stiffness,
        bending_stiffness: 1e3 * base.bending_stiffness,
        shear_stiffness: 1e3 * base.shear_stiffness,
        mass_per_length: 1e-6 * base.mass_per_length,
        rotary_inertia: 1e-6 * base.rotary_inertia,
    };
    let sections = Sections::function(move |r| if r < LENGTH { base } else { lever });
    let mut beam = NumericBeam::new(config(LENGTH + LEVER, 11, sections)).unwrap();
    beam.assembly_mut()
        .set_point_masses(vec![PointMass::new(MASS, LENGTH + LEVER)])
        .unwrap();
    beam
}

/// A Radau IIA run of `beam` over `[0, end]` at `rtol` (`atol` a hundredth of it), output
/// every `step`, from `y0` (the beam's initial state when `None`).
fn radau<B: BeamModel>(beam: &mut B, rtol: f64, step: f64, y0: Option<Vec<f64>>, end: f64) -> Run {
    let simulator = beam
        .simulator()
        .solver(Method::Radau5)
        .rtol(rtol)
        .atol(1e-2 * rtol)
        .output_step(step);
    let simulator = match y0 {
        Some(y0) => simulator.initial_state(y0),
        None => simulator,
    };
    simulator.run(0.0..=end).unwrap()
}

/// The modes with the Coriolis coupling.
const CORIOLIS: ModalOptions = ModalOptions {
    coriolis: true,
    damping: true,
};

/// The first bending (transverse-dominated) mode of a modal analysis.
fn first_bending(modes: Result<Vec<Mode>, Error>) -> Mode {
    modes
        .unwrap()
        .into_iter()
        .find(|m| m.axial_fraction < 0.5)
        .unwrap()
}

/// Two frequencies within the tolerance the stiff segment's compliance leaves.
fn assert_agree(body: f64, segment: f64) {
    assert!(
        (body - segment).abs() < 5e-5 * segment,
        "{body} against {segment} rad/s"
    );
}

/// The first three bending frequencies (rad/s) at the constant rate `omega`, without Coriolis.
fn bending(beam: &NumericBeam, omega: f64) -> Vec<f64> {
    let modes = modes(beam, omega).unwrap();
    first_three(modes.iter().map(|m| (m.axial_fraction, m.frequency)))
}

/// The first three bending (transverse-dominated) frequencies of modes given as
/// `(axial_fraction, frequency)`.
fn first_three(modes: impl Iterator<Item = (f64, f64)>) -> Vec<f64> {
    modes
        .filter(|(axial, _)| *axial < 0.5)
        .take(3)
        .map(|(_, frequency)| frequency)
        .collect()
}

#[test]
fn a_spinning_lever_has_the_stiff_segments_frequencies() {
    let (body, segment) = (with_body(), with_segment());
    for omega in [0.0, 6.0, 15.0] {
        let (a, b) = (bending(&body, omega), bending(&segment, omega));
        for (k, (a, b)) in a.iter().zip(&b).enumerate() {
            let gap = (a - b).abs() / b;
            println!("omega {omega}: mode {k} body {a:.6} segment {b:.6} rad/s, gap {gap:.1e}");
            assert!(gap < 5e-5, "omega {omega}, mode {k}: {a} against {b} rad/s");
        }
    }
}

#[test]
fn the_coriolis_modes_agree_too() {
    let (body, segment) = (with_body(), with_segment());
    let at = |beam: &NumericBeam| first_bending(beam.assembly().modes(6.0, CORIOLIS)).frequency;
    assert_agree(at(&body), at(&segment));
}

#[test]
fn a_lever_hanging_in_gravity_has_the_stiff_segments_statics() {
    // Gravity along the beam, pulling it straight, and a uniform transverse load on the 10 m
    // of flexible beam: the lever's weight resists the tip's rotation.
    let load = |beam: &mut NumericBeam| {
        beam.assembly_mut()
            .set_gravity(Gravity { x: 50.0, y: 0.0 })
            .unwrap();
        beam.assembly_mut()
            .set_distributed_load(Some(DistributedLoad::new(|_, x| {
                [0.0, if x < LENGTH { 20.0 } else { 0.0 }]
            })))
            .unwrap();
    };
    let (mut body, mut segment) = (with_body(), with_segment());
    load(&mut body);
    load(&mut segment);
    let options = StaticOptions::default();
    let q_body = body.assembly().static_equilibrium(&options).unwrap().q;
    let q_segment = segment.assembly().static_equilibrium(&options).unwrap().q;
    // The 10 m tip: the last node of the body's beam, node 10 of the segment's.
    let tip_body = &q_body[27..30];
    let tip_segment = &q_segment[27..30];
    for (name, i) in [("deflection", 1), ("rotation", 2)] {
        let (a, b) = (tip_body[i], tip_segment[i]);
        println!("{name}: body {a:.6e} segment {b:.6e}");
        assert!((a - b).abs() < 5e-5 * b.abs(), "{name}: {a} against {b}");
    }
}

fn no_torque(_t: f64, _y: &[f64]) -> f64 {
    0.0
}

/// The same two beams on a free hub of 0.5 kg m^2.
fn on_free_hubs() -> (NumericFreeBeam, NumericFreeBeam) {
    let hub = || FreeHub::new(0.5, no_torque);
    let mut body = NumericFreeBeam::new(config(LENGTH, 10, Sections::Uniform), hub()).unwrap();
    body.assembly_mut()
        .set_tip_body(TipBody {
            mass: MASS,
            rotary_inertia: 0.0,
            offset: LEVER,
        })
        .unwrap();
    let segment = with_segment();
    let mut on_hub = NumericFreeBeam::new(segment.config().clone(), hub()).unwrap();
    on_hub
        .assembly_mut()
        .set_point_masses(vec![PointMass::new(MASS, LENGTH + LEVER)])
        .unwrap();
    (body, on_hub)
}

#[test]
fn a_free_hub_spins_the_lever_as_the_stiff_segment() {
    let (body, segment) = on_free_hubs();
    let at = |beam: &NumericFreeBeam| first_bending(beam.assembly().modes(6.0, CORIOLIS)).frequency;
    assert_agree(at(&body), at(&segment));
}

/// A free hub's mass matrix stays positive definite with the tip turned far: the body's
/// kinetic energy is a square, so it adds no negative inertia to the hub. With the lever
/// turned exactly in `m_tt` but linearly in the transport term `R`, the hub's effective
/// inertia fell by about `m d (x_tip + d) psi^2` (33 psi^2 kg m^2 here, against the hub's 0.5).
#[test]
fn a_free_hubs_mass_stays_positive_definite_with_the_tip_turned() {
    let (mut body, _) = on_free_hubs();
    let n = body.size();
    for psi in [0.1, 0.3, 0.6, 1.0] {
        // A bent shape ending in the tip rotation psi: v = psi x^2 / (2 L), rotation psi x / L.
        let mut y = vec![0.0; n];
        for node in 1..=10 {
            let x = node as f64;
            y[1 + 3 * (node - 1) + 1] = psi * x * x / (2.0 * LENGTH);
            y[1 + 3 * (node - 1) + 2] = psi * x / LENGTH;
        }
        let mut m = DMatrix::zeros(n, n);
        body.mass(0.0, &y, &mut m);
        let chol = m.clone().cholesky();
        assert!(
            chol.is_some(),
            "psi {psi}: the mass matrix is not positive definite"
        );
        // The hub's effective inertia, the Schur complement of the elastic block in the mass of
        // `[w, q']` (rows from `c` on, the hub's first), is at least the hub's own: the rest of
        // the kinetic energy is a square. The subtraction cancels about 760 kg m^2, so 1e-6
        // kg m^2 is left for rounding.
        let c = n / 2;
        let elastic = m.view((c + 1, c + 1), (c - 1, c - 1)).into_owned();
        let coupling = m.view((c + 1, c), (c - 1, 1)).into_owned();
        let solved = elastic.cholesky().unwrap().solve(&coupling);
        let effective = m[(c, c)] - (coupling.transpose() * solved)[(0, 0)];
        println!("psi {psi}: effective hub inertia {effective:.6} kg m^2");
        assert!(effective >= 0.5 - 1e-6, "psi {psi}: {effective} kg m^2");
    }
}

/// A free hub spinning the lever with the tip turned far conserves its energy and, without
/// gravity, its angular momentum: the body's transport and centrifugal terms come from one
/// kinetic energy. The run starts at the centrifugal equilibrium at 3 rad/s with the velocity
/// of the first mode, of an amplitude that turns the tip by about 0.25 rad, so that the stiff
/// axial and shear modes stay nearly at rest; with gravity (across the rotor plane) the energy
/// still holds.
#[test]
fn a_free_hub_with_the_lever_conserves_energy_and_angular_momentum() {
    let omega = 3.0;
    for gravity in [
        None,
        Some(Gravity::from_angle(9.81, -std::f64::consts::FRAC_PI_2)),
    ] {
        let (mut body, _) = on_free_hubs();
        let q = body.assembly().centrifugal_equilibrium(omega).unwrap();
        let first = first_bending(body.assembly().modes(omega, CORIOLIS));
        if let Some(g) = gravity {
            body.assembly_mut().set_gravity(g).unwrap();
        }
        let n = body.size();
        let c = n / 2;
        let scale = 0.3 / first.shape[c - 2].norm();
        let mut y0 = vec![0.0; n];
        y0[1..c].copy_from_slice(&q);
        y0[c] = omega;
        // The motion `Re(-i a x e^{lambda t})`: at rest in the equilibrium's shape (the shape
        // is nearly real), moving with `Re(-i a lambda x)`.
        let turn = Complex::new(0.0, -scale);
        for (v, x) in y0[c + 1..].iter_mut().zip(first.shape.iter()) {
            *v = (turn * first.eigenvalue * x).re;
        }
        let run = radau(&mut body, 1e-7, 0.005, Some(y0), 0.25);
        let a = body.assembly();
        let energy: Vec<f64> = run.states().iter().map(|y| a.energy(y).unwrap()).collect();
        let momentum: Vec<f64> = run.states().iter().map(|y| a.angular_momentum(y)).collect();
        let drift = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max((x - v[0]).abs())) / v[0].abs();
        let (de, dh) = (drift(&energy), drift(&momentum));
        let swing = run
            .states()
            .iter()
            .fold(0.0f64, |m, y| m.max(y[c - 1].abs()));
        println!(
            "gravity {gravity:?}: tip rotation up to {swing:.3} rad, energy drift {de:.1e}, \
             angular momentum {dh:.1e}, {} steps",
            run.stats().steps
        );
        assert!(swing > 0.2, "{swing}");
        assert!(de < 1e-6, "energy drift {de:e}");
        if gravity.is_none() {
            assert!(dh < 1e-6, "angular momentum drift {dh:e}");
        }
    }
}

/// About a tip turned by an end moment, the lever's velocity is `d psi' (-sin psi*, cos psi*)`:
/// the body's mass matrix turns with the tip. Before it did (the lever's velocity kept at
/// `(0, d psi')`), the first three bending frequencies about a tip turned by 1 rad were off
/// the segment's by 7.9e-3, 1.2e-1 and 2.6e-2 (3.2e-4, 5.8e-3 and 2.7e-3 at 0.2 rad).
#[test]
fn a_turned_lever_has_the_stiff_segments_frequencies() {
    let ei = Section::of(&BeamParams::default()).bending_stiffness;
    for psi in [0.2, 1.0] {
        let (mut body, mut segment) = (with_body(), with_segment());
        // A couple at the tip: carried through the stiff segment unchanged, so both bend alike.
        let load = TipLoad::constant(0.0, 0.0, ei * psi / LENGTH);
        body.assembly_mut()
            .set_tip_load(Some(load.clone()))
            .unwrap();
        segment.assembly_mut().set_tip_load(Some(load)).unwrap();
        let options = StaticOptions {
            load_steps: 8,
            ..StaticOptions::default()
        };
        let plain = ModalOptions {
            coriolis: false,
            damping: false,
        };
        let bending = |beam: &NumericBeam| {
            let modes = beam.assembly().equilibrium_modes(&options, plain).unwrap();
            first_three(modes.iter().map(|m| (m.axial_fraction, m.frequency)))
        };
        let turned = body.assembly().static_equilibrium(&options).unwrap().q;
        let (a, b) = (bending(&body), bending(&segment));
        for (k, (a, b)) in a.iter().zip(&b).enumerate() {
            let gap = (a - b).abs() / b;
            println!(
                "tip turned {:.4} rad: mode {k} body {a:.6} segment {b:.6} rad/s, gap {gap:.1e}",
                turned[turned.len() - 1]
            );
            assert!(gap < 5e-5, "psi {psi}, mode {k}: {a} against {b} rad/s");
        }
    }
}

/// Thrown from the undeformed shape with the rates of a rigid-body-like swing, the tip turns
/// by more than 0.6 rad and the lever's velocity with it, with the centripetal
/// `m d psi'^2 (cos psi, sin psi)` of its turning: the tip's motion follows the stiff
/// segment's, whose lever is thrown with the rates of a rigid lever (so that its own stiff
/// modes stay quiet).
#[test]
fn a_thrown_lever_swings_as_the_stiff_segment() {
    // v' = V (x / L)^2 and psi' = 2 V x / L^2 along the beam, V at the tip.
    let speed = 12.0;
    let rates = |elements: usize| -> Vec<f64> {
        let mut qd = vec![0.0; 3 * elements];
        for node in 1..=10 {
            let x = node as f64;
            qd[3 * (node - 1) + 1] = speed * (x / LENGTH).powi(2);
            qd[3 * (node - 1) + 2] = 2.0 * speed * x / (LENGTH * LENGTH);
        }
        if elements == 11 {
            // The segment's end moves with the lever: v' + d psi', psi'.
            let psi = 2.0 * speed / LENGTH;
            qd[31] = speed + LEVER * psi;
            qd[32] = psi;
        }
        qd
    };
    let tip_history = |mut beam: NumericBeam, elements: usize| -> Vec<[f64; 3]> {
        let mut y0 = vec![0.0; 3 * elements];
        y0.extend(rates(elements));
        let run = radau(&mut beam, 1e-7, 0.01, Some(y0), 1.0);
        run.states().iter().map(|y| [y[27], y[28], y[29]]).collect()
    };
    let (body, segment) = (
        tip_history(with_body(), 10),
        tip_history(with_segment(), 11),
    );
    let swing = segment.iter().fold(0.0f64, |m, s| m.max(s[2].abs()));
    let worst = body
        .iter()
        .zip(&segment)
        .map(|(a, b)| [(a[1] - b[1]).abs() / LENGTH, (a[2] - b[2]).abs()])
        .fold([0.0f64; 2], |m, d| [m[0].max(d[0]), m[1].max(d[1])]);
    println!(
        "tip rotation up to {swing:.3} rad; largest gaps: v {:.1e} L, psi {:.1e} rad",
        worst[0], worst[1]
    );
    assert!(swing > 0.6, "{swing}");
    assert!(worst[0] < 1e-4 && worst[1] < 1e-4, "{worst:?}");
}

/// The band form with a turning mass: the generated 16-element benchmark beam (analytic
/// Jacobian, integrated in band form, the tip body's turning lever inside the band) against the
/// numeric formalism's same beam (finite-difference Jacobian, integrated dense) with the same
/// body, over the spin-up's first 2 s, with every implicit method (Dormand-Prince is left out:
/// the axial modes make the beam stiff).
#[test]
fn a_lever_on_a_banded_beam_moves_as_on_the_numeric_one() {
    let body = TipBody {
        mass: MASS,
        rotary_inertia: 0.2,
        offset: LEVER,
    };
    fn tip<B: BeamModel>(beam: &mut B, method: Method) -> Vec<[f64; 3]> {
        let run = beam
            .simulator()
            .solver(method)
            .rtol(1e-8)
            .atol(1e-10)
            .output_step(0.05)
            .run(0.0..=2.0)
            .unwrap();
        run.states().iter().map(|y| [y[45], y[46], y[47]]).collect()
    }
    let mut generated = Blade16::default();
    generated.assembly_mut().set_tip_body(body).unwrap();
    let mut numeric = NumericBeam::new(NumericConfig {
        elements: 16,
        ..NumericConfig::default()
    })
    .unwrap();
    numeric.assembly_mut().set_tip_body(body).unwrap();
    for method in Method::ALL.into_iter().filter(|m| *m != Method::Dopri5) {
        let (a, b) = (tip(&mut generated, method), tip(&mut numeric, method));
        let scale = b.iter().fold(0.0f64, |m, s| m.max(s[1].abs()));
        let gap = a
            .iter()
            .zip(&b)
            .flat_map(|(x, y)| (0..3).map(move |i| (x[i] - y[i]).abs()))
            .fold(0.0f64, f64::max);
        println!("{method}: tip deflection up to {scale:.4} m, formalisms differ by {gap:.1e}");
        assert!(scale > 0.02, "{scale}");
        // Measured at most 9.0e-11 m (the trapezoidal rule); with the band form's mass left
        // at the undeformed lever, 1.6e-6 m.
        assert!(gap < 1e-8 * scale, "{method}: {gap:e} against {scale}");
    }
}
