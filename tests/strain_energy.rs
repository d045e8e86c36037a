//! Which strain energies are bounded below (FORMULATION.md §3, "Which models are bounded below").
//!
//! - Model 4 (the complete Green-Lagrange strains, `GEOMETRIC_ORDER_FULL`) is a sum of squares:
//!   a property test over random states of every size (strains from 1e-6 to 10, rotations up to
//!   30 rad), both membranes, shear on and off, the shear geometric part on and off, the floating
//!   and the chord frame, finds it never negative beyond rounding.
//! - Model 3 with Timoshenko elements is not: explicit states of one element where its energy is
//!   negative, with the averaged membrane (the 10 m beam in one element) and with the paper's
//!   (256 elements, where the shear parameter `phi = 12.3` lets the shear strain decouple from the
//!   curvature). Model 4 is positive at the same states.

use flexbeam::numeric::{Membrane, NumericBeam, NumericConfig, GEOMETRIC_ORDER_FULL};
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};

fn beam(elements: usize, order: u8, membrane: Membrane) -> NumericBeam {
    NumericBeam::new(NumericConfig {
        elements,
        geometric_order: order,
        membrane,
        ..NumericConfig::default()
    })
    .unwrap()
}

/// A coordinate of size `10^k` (k in [-6, 1]) with a random sign.
fn coordinate() -> impl Strategy<Value = f64> {
    (-6.0..1.0f64, any::<bool>()).prop_map(|(k, neg)| if neg { -1.0 } else { 1.0 } * 10f64.powf(k))
}

#[test]
fn model4_strain_energy_is_never_negative() {
    let mut runner = TestRunner::new(Config {
        cases: 400,
        ..Config::default()
    });
    let strategy = (
        1..5usize,
        (any::<bool>(), any::<bool>(), any::<bool>(), any::<bool>()),
        proptest::collection::vec(coordinate(), 12),
    );
    runner
        .run(
            &strategy,
            |(n, (shear, averaged, geometric, corotational), pool)| {
                let config = NumericConfig {
                    elements: n,
                    shear,
                    geometric_order: GEOMETRIC_ORDER_FULL,
                    membrane: if averaged {
                        Membrane::Averaged
                    } else {
                        Membrane::Paper
                    },
                    shear_geometric: geometric,
                    corotational,
                    ..NumericConfig::default()
                };
                let model4 = NumericBeam::new(config.clone()).unwrap();
                let linear = NumericBeam::new(NumericConfig {
                    geometric_order: 0,
                    ..config
                })
                .unwrap();
                let l = 10.0 / n as f64;
                // u and v scaled by the element length, so that the strains span 1e-6 ... 10.
                let q: Vec<f64> = (0..3 * n)
                    .map(|i| pool[i % 12] * if i % 3 == 2 { 3.0 } else { l })
                    .collect();
                let u = model4.strain_energy(&q);
                // Rounding: the density's terms are each at most of the size of the linear energy
                // times the strains squared.
                let scale = linear.strain_energy(&q)
                    * (1.0 + q.iter().fold(0.0f64, |a, x| a.max(x.abs() / l)).powi(2));
                prop_assert!(u >= -1e-12 * scale, "U = {u:e} at {q:?} ({n} elements)");
                Ok(())
            },
        )
        .unwrap();
}

#[test]
fn model3_timoshenko_averaged_has_negative_strain_energy() {
    // One element over the whole 10 m beam; node 1 at u = -17.5, v = -14.5, psi = -4.
    let q = [-17.5, -14.5, -4.0];
    let u3 = beam(1, 2, Membrane::Averaged).strain_energy(&q);
    assert!(u3 < -1e3, "{u3:e}");
    for membrane in [Membrane::Averaged, Membrane::Paper] {
        assert!(beam(1, GEOMETRIC_ORDER_FULL, membrane).strain_energy(&q) > 0.0);
    }
}

#[test]
fn model3_timoshenko_paper_has_negative_strain_energy_on_a_fine_mesh() {
    // One element of a 256-element mesh (l = 0.039 m): node b at u = -0.27 m, v = 0.028 m,
    // psi = -9 rad relative to node a.
    let paper = beam(256, 2, Membrane::Paper);
    let e = [0.0, 0.0, 0.0, -0.27, 0.028, -9.0];
    let u3 = paper.element().energy(&e);
    assert!(u3 < -1e6, "{u3:e}");
    let full = beam(256, GEOMETRIC_ORDER_FULL, Membrane::Paper);
    assert!(full.element().energy(&e) > 0.0);
}
