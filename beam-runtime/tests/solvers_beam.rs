//! The integrators on the paper's spin-up benchmark (numeric formalism, 4 elements with shear,
//! full geometric stiffening, `spin_up(6, 15)`, no damping), rtol 1e-3, atol 1e-6, `t` in
//! `[0, 15]`. Measured (successful steps):
//!
//! | method | steps |
//! |---|---|
//! | radau5 | 121 |
//! | ndf, max order 2 | 497 |
//! | trbdf2 | 473 |
//! | ndf, max order 5, stability detection | 517 |
//! | bdf, max order 5, stability detection | 651 |
//! | trapezoidal | 1418 |
//! | bdf, max order 5, no detection | 144,617 |
//! | ndf, max order 5, no detection | 183,629 |
//!
//! (The paper's Table IV: order-2 NDF about 760 steps; scipy's Radau 131 and BDF 154,927.)

use beam_runtime::numeric::{NumericBeam, NumericConfig};
use beam_runtime::{integrate, AbsTol, Error, Method, OdeSystem, Options, Solution};

fn run(
    method: Method,
    max_order: usize,
    detection: bool,
    max_steps: usize,
) -> Result<Solution, Error> {
    let mut beam = NumericBeam::new(NumericConfig::default()).unwrap();
    let y0 = vec![0.0; beam.size()];
    let o = Options {
        rtol: 1e-3,
        atol: AbsTol::Scalar(1e-6),
        max_order,
        stability_detection: detection,
        max_steps,
        ..Default::default()
    };
    integrate(method, &mut beam, 0.0, 15.0, &y0, &o)
}

#[test]
fn order_five_with_detection_costs_about_what_order_two_costs() {
    let two = run(Method::Ndf, 2, true, 20_000).unwrap().stats;
    for method in [Method::Ndf, Method::Bdf] {
        let five = run(method, 5, true, 20_000).unwrap().stats;
        assert!(five.order_caps > 0, "{method}: {five:?}");
        assert!(
            five.steps <= 2 * two.steps,
            "{method}: order 5 with detection {} steps, NDF order 2 {}",
            five.steps,
            two.steps
        );
    }
    let radau = run(Method::Radau5, 5, true, 20_000).unwrap().stats;
    assert!(radau.steps < two.steps, "{radau:?}");
}

#[test]
fn order_five_without_detection_crawls() {
    for method in [Method::Ndf, Method::Bdf] {
        match run(method, 5, false, 20_000) {
            Err(Error::MaxSteps { t, .. }) => assert!(t < 15.0),
            other => panic!(
                "{method}: expected the step cap, got {:?}",
                other.map(|s| s.stats)
            ),
        }
    }
}
