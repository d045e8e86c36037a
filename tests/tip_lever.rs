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
//! deflection 0.9016 m against 0.8731 m (3.3 % high).
//!
//! The segment is 1e3 times stiffer than the beam: its compliance and the rounding of its
//! stiffness leave gaps of at most 1.3e-5 (printed with `--nocapture`; 8e-5 at 1e2 times, and
//! at 1e4 times rounding takes over with 4e-4 on the first mode), hence the tolerance 5e-5.

use flexbeam::modal::ModalOptions;
use flexbeam::numeric::modal::modes;
use flexbeam::numeric::{Membrane, NumericBeam, NumericConfig, GEOMETRIC_ORDER_FULL};
use flexbeam::prelude::*;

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

/// The first three bending frequencies (rad/s) at the constant rate `omega`, without Coriolis.
fn bending(beam: &NumericBeam, omega: f64) -> Vec<f64> {
    modes(beam, omega)
        .unwrap()
        .iter()
        .filter(|m| m.axial_fraction < 0.5)
        .take(3)
        .map(|m| m.frequency)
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
    let first = |beam: &NumericBeam| {
        beam.assembly()
            .modes(6.0, ModalOptions::default())
            .unwrap()
            .into_iter()
            .find(|m| m.axial_fraction < 0.5)
            .unwrap()
            .frequency
    };
    let (a, b) = (first(&body), first(&segment));
    assert!((a - b).abs() < 5e-5 * b, "{a} against {b} rad/s");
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
            })));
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
