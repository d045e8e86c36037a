//! The rounding floor of the velocity error weights ([`Options::rounding_floor`]) on the
//! 16-element benchmark beam, `t` in `[0, 7.5]`, where the tip rotation's acceleration carries
//! rounding noise (shear moments over a small rotary inertia).
//!
//! Since the generated element force is written in element-relative variables, that noise is
//! far smaller than it was with forces expanded in absolute nodal coordinates, and the floor's
//! estimate follows: it is taken from the sizes of the relative variables
//! (`OdeSystem::rounding_scale`) instead of `|y|`. Measured (successful steps with the floor;
//! `cargo test --release --test rounding_floor -- --nocapture` prints them, and the test
//! profile gives the same counts): TR-BDF2 takes 10,986 steps at rtol 1e-6 and 57,997 at rtol
//! 1e-8, where without the floor it reaches a 100,000-step cap before the end; the NDF (order
//! <= 5) at rtol 1e-7 takes 6,936, Radau IIA at rtol 1e-9 469. With the floor the tips stay
//! within 20 rtol of Radau IIA at rtol 1e-10 without the floor (a reference the floor does not
//! touch): the floor costs no accuracy.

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
    let reference = tip(&run(Method::Radau5, 1e-10, false, 100_000).unwrap());
    for (method, rtol, steps) in [
        (Method::TrBdf2, 1e-6, 12_000),
        (Method::Ndf, 1e-7, 8_000),
        (Method::Radau5, 1e-9, 600),
        (Method::TrBdf2, 1e-8, 65_000),
    ] {
        let with = run(method, rtol, true, 100_000).unwrap();
        println!("{method} at rtol {rtol:e}, floor: {:?}", with.stats);
        assert!(with.stats.steps <= steps, "{method}: {:?}", with.stats);
        let err = (tip(&with) - reference).abs();
        assert!(
            err <= 20.0 * rtol * reference.abs(),
            "{method} at rtol {rtol:e}: tip error {err:e} m"
        );
    }
    // Where the noise matters, the run without the floor crawls into the step cap.
    match run(Method::TrBdf2, 1e-8, false, 100_000).map_err(Error::into_cause) {
        Err(Error::MaxSteps { t, .. }) => assert!(t < TF),
        other => panic!(
            "TR-BDF2 at rtol 1e-8 without the floor: expected the step cap, got {:?}",
            other.map(|s| s.stats)
        ),
    }
}
