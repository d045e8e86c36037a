//! The rounding floor of the velocity error weights ([`Options::rounding_floor`]) on the
//! 16-element benchmark beam, `t` in `[0, 7.5]`, where the tip rotation's acceleration carries
//! rounding noise of a relative 1e-4 (shear moments over a small rotary inertia).
//!
//! Measured (successful steps): TR-BDF2 at rtol 1e-6 takes 8,511 steps with the floor and
//! 48,373 (8,156 failed) without it, crawling near 3e-5 s; the NDF (order <= 5) at rtol 1e-7
//! takes 7,926 with the floor and 46,585 (24,122 failed) without; Radau IIA at rtol 1e-9 441
//! with the floor and 65,771 (64,508 failed) without, and at rtol 1e-10 749 where it hits a
//! 300,000-step cap without. With the floor TR-BDF2 and the NDF end 5.1e-8 m and 2.6e-7 m from
//! the tip displacement of Radau IIA at rtol 1e-8 without the floor (-0.511 m), without it
//! 4.0e-8 m and 4.0e-7 m; Radau IIA's own tips at rtol 1e-8, 1e-9, 1e-10 with the floor step
//! by 8.6e-10 and 4.2e-10 m, and the floorless 1e-9 run lies within 3.3e-10 m of its floored
//! counterpart. The floor costs no accuracy.

use flexbeam::prelude::*;
use flexbeam::{integrate, AbsTol, Error, OdeSystem, Options, Solution};

beam_system! {
    /// The benchmark scene with 16 elements.
    struct Blade16 { elements: 16, shear: true, geometric_order: 2, rotation: spin_up(6.0, 15.0), jacobian: analytic }
}

const TF: f64 = 7.5;

fn run(method: Method, rtol: f64, floor: bool, max_steps: usize) -> Result<Solution, Error> {
    let mut sys = Blade16::default();
    let y0 = vec![0.0; sys.size()];
    let o = Options {
        rtol,
        atol: AbsTol::Scalar(1e-3 * rtol),
        rounding_floor: floor,
        max_steps,
        output_times: Some(vec![TF]),
        ..Default::default()
    };
    integrate(method, &mut sys, 0.0, TF, &y0, &o)
}

/// The tip's lateral displacement at the end (the last node's second coordinate).
fn tip(sol: &Solution) -> f64 {
    sol.y.last().unwrap()[46]
}

#[test]
fn tight_tolerances_do_not_crawl_on_rounding_noise() {
    let reference = tip(&run(Method::Radau5, 1e-10, true, 100_000).unwrap());
    for (method, rtol, steps) in [
        (Method::TrBdf2, 1e-6, 12_000),
        (Method::Ndf, 1e-7, 12_000),
        (Method::Radau5, 1e-9, 1_000),
    ] {
        let with = run(method, rtol, true, 100_000).unwrap();
        assert!(with.stats.steps <= steps, "{method}: {:?}", with.stats);
        let err = (tip(&with) - reference).abs();
        assert!(
            err <= 20.0 * rtol * reference.abs(),
            "{method} at rtol {rtol:e}: tip error {err:e} m"
        );
        match run(method, rtol, false, 15_000) {
            Err(Error::MaxSteps { t, .. }) => assert!(t < TF),
            other => panic!(
                "{method} without the floor: expected the step cap, got {:?}",
                other.map(|s| s.stats)
            ),
        }
    }
}
