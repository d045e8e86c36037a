//! Run-time validation: every public constructor and builder checks its inputs and returns a
//! typed error naming the field and, where it is a number, the value; nothing panics.
//!
//! Covered: `BeamParams` through `NumericBeam::new` and `NumericFreeBeam::new` (every field,
//! negative, zero, NaN, infinite), the mesh and model, rotation laws, damping, the free hub; the
//! `Simulator` builder (span, output step and grid size, output times, initial state, tolerances,
//! orders, step sizes, step cap) and `integrate` directly; the modal analysis.

use beam_runtime::numeric::free::{FreeHub, NumericFreeBeam};
use beam_runtime::numeric::modal::{generalized_modes, modes};
use beam_runtime::numeric::{Damping, NumericBeam, NumericConfig};
use beam_runtime::rotation::{constant, spin_up};
use beam_runtime::{integrate, AbsTol, BeamParams, Error, Method, Options, Simulate};
use nalgebra::DMatrix;

/// The named field of a validation error; panics (failing the test) for any other outcome.
fn field<T: std::fmt::Debug>(r: Result<T, Error>) -> (&'static str, String) {
    match r {
        Err(e @ Error::InvalidParameter { field, .. })
        | Err(e @ Error::InvalidInput { field, .. }) => (field, e.to_string()),
        other => panic!("expected a validation error, got {other:?}"),
    }
}

/// Asserts that `r` is a validation error of `name` whose message shows `shown`.
#[track_caller]
fn rejects<T: std::fmt::Debug>(r: Result<T, Error>, name: &str, shown: &str) {
    let (f, msg) = field(r);
    assert_eq!(f, name, "{msg}");
    assert!(msg.contains(shown), "`{msg}` does not show `{shown}`");
}

fn one_element() -> NumericConfig {
    NumericConfig {
        elements: 1,
        ..NumericConfig::default()
    }
}

fn beam() -> NumericBeam {
    NumericBeam::new(one_element()).unwrap()
}

#[test]
fn every_parameter_is_checked_with_its_value() {
    type Set = fn(&mut BeamParams, f64);
    let fields: [(&str, Set); 9] = [
        ("length", |p, v| p.length = v),
        ("youngs_modulus", |p, v| p.youngs_modulus = v),
        ("poisson_ratio", |p, v| p.poisson_ratio = v),
        ("shear_modulus", |p, v| p.shear_modulus = Some(v)),
        ("shear_correction", |p, v| p.shear_correction = v),
        ("area", |p, v| p.area = v),
        ("second_moment", |p, v| p.second_moment = v),
        ("mass_per_length", |p, v| p.mass_per_length = v),
        ("hub_radius", |p, v| p.hub_radius = v),
    ];
    for (name, set) in fields {
        let bad: &[f64] = match name {
            "poisson_ratio" => &[-1.0, 0.5, 2.0, f64::NAN, f64::INFINITY],
            "hub_radius" => &[-1e-3, f64::NAN, f64::INFINITY, f64::NEG_INFINITY],
            _ => &[0.0, -1.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY],
        };
        for &v in bad {
            let mut cfg = one_element();
            set(&mut cfg.params, v);
            rejects(NumericBeam::new(cfg.clone()), name, &format!("{v}"));
            rejects(
                NumericFreeBeam::new(cfg, FreeHub::new(1.0, |_, _| 0.0)),
                name,
                &format!("{v}"),
            );
        }
    }
    // Edge values that are allowed.
    let mut cfg = one_element();
    cfg.params.hub_radius = 0.0;
    cfg.params.poisson_ratio = -0.99;
    NumericBeam::new(cfg).unwrap();
}

#[test]
fn mesh_model_rotation_and_damping() {
    for n in [0, 4097, usize::MAX] {
        let cfg = NumericConfig {
            elements: n,
            ..one_element()
        };
        rejects(NumericBeam::new(cfg), "elements", "between 1 and 4096");
    }
    let cfg = NumericConfig {
        geometric_order: 4,
        ..one_element()
    };
    rejects(NumericBeam::new(cfg), "geometric_order", "= 4");
    let laws = [
        (spin_up(f64::NAN, 15.0), "ws", "NaN"),
        (spin_up(f64::INFINITY, 15.0), "ws", "inf"),
        (spin_up(6.0, 0.0), "ts", "= 0"),
        (spin_up(6.0, -15.0), "ts", "-15"),
        (spin_up(6.0, f64::INFINITY), "ts", "inf"),
        (constant(f64::NAN), "omega", "NaN"),
        (constant(f64::NEG_INFINITY), "omega", "-inf"),
    ];
    for (rotation, name, shown) in laws {
        let cfg = NumericConfig {
            rotation,
            ..one_element()
        };
        rejects(NumericBeam::new(cfg), name, shown);
    }
    for (a, b, name, shown) in [
        (-0.1, 0.0, "damping.a", "-0.1"),
        (0.0, f64::NAN, "damping.b", "NaN"),
        (f64::INFINITY, 0.0, "damping.a", "inf"),
    ] {
        let cfg = NumericConfig {
            damping: Damping::Rayleigh { a, b },
            ..one_element()
        };
        rejects(NumericBeam::new(cfg), name, shown);
    }
}

#[test]
fn free_hub() {
    let hubs = [
        (-1.0, 0.0, 0.0, "hub_inertia", "-1"),
        (f64::NAN, 0.0, 0.0, "hub_inertia", "NaN"),
        (1.0, f64::INFINITY, 0.0, "theta0", "inf"),
        (1.0, 0.0, f64::NAN, "omega0", "NaN"),
    ];
    for (j, theta0, omega0, name, shown) in hubs {
        let hub = FreeHub {
            theta0,
            omega0,
            ..FreeHub::new(j, |_, _| 0.0)
        };
        rejects(NumericFreeBeam::new(one_element(), hub), name, shown);
    }
}

#[test]
fn simulator_span_and_output_grid() {
    let mut b = beam();
    for (span, shown) in [
        (0.0..=0.0, "0.0..=0.0"),
        (1.0..=0.0, "1.0..=0.0"),
        (f64::NAN..=1.0, "NaN"),
        (0.0..=f64::INFINITY, "inf"),
        (-1e308..=1e308, "-1e308"),
    ] {
        rejects(b.simulate(span), "span", shown);
    }
    for dt in [0.0, -0.05, f64::NAN, f64::INFINITY] {
        rejects(
            b.simulator().output_step(dt).run(0.0..=1.0),
            "output_step",
            &format!("{dt}"),
        );
    }
    // A grid that could not be allocated is refused before anything is allocated.
    rejects(
        b.simulator().output_step(1e-300).run(0.0..=1.0),
        "output_step",
        "10,000,000",
    );
    rejects(
        b.simulator().output_step(1e-3).run(0.0..=1e5),
        "output_step",
        "10,000,000",
    );
    // Or one whose states could not be held: 100,001 points of 24,576 states, 20 GB.
    let mut fine = NumericBeam::new(NumericConfig {
        elements: 4096,
        ..NumericConfig::default()
    })
    .unwrap();
    rejects(
        fine.simulator().output_step(1e-5).run(0.0..=1.0),
        "output_step",
        "20 GB of output",
    );
    // An output step longer than the span gives both ends.
    let run = b.simulator().output_step(5.0).run(0.0..=0.1).unwrap();
    assert_eq!(run.times(), &[0.0, 0.1]);

    let bad_times: [(Vec<f64>, &str); 5] = [
        (vec![], "no output time"),
        (vec![0.0, 2.0], "2"),
        (vec![-0.1, 0.5], "-0.1"),
        (vec![0.2, 0.1], "index 1"),
        (vec![0.1, f64::NAN], "NaN"),
    ];
    for (times, shown) in bad_times {
        rejects(
            b.simulator().output_times(times).run(0.0..=1.0),
            "output_times",
            shown,
        );
    }
    // Repeated times are not increasing either.
    rejects(
        b.simulator().output_times(vec![0.5, 0.5]).run(0.0..=1.0),
        "output_times",
        "index 1",
    );
}

#[test]
fn simulator_initial_state() {
    let mut b = beam();
    rejects(
        b.simulator().initial_state(vec![0.0; 5]).run(0.0..=0.1),
        "y0",
        "length 5",
    );
    rejects(
        b.simulator().initial_state(vec![]).run(0.0..=0.1),
        "y0",
        "length 0",
    );
    for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let mut y0 = vec![0.0; 6];
        y0[4] = v;
        rejects(
            b.simulator().initial_state(y0).run(0.0..=0.1),
            "y0",
            &format!("component 4 is {v}"),
        );
    }
}

#[test]
fn simulator_tolerances_orders_and_steps() {
    let mut b = beam();
    let span = 0.0..=0.1;
    for rtol in [0.0, -1e-3, 1.0, 5.0, f64::NAN, f64::INFINITY] {
        rejects(
            b.simulator().rtol(rtol).run(span.clone()),
            "rtol",
            &format!("{rtol}"),
        );
    }
    for atol in [0.0, -1e-6, f64::NAN, f64::INFINITY] {
        // One number given: the message names no component of a vector the user never wrote.
        rejects(
            b.simulator().atol(atol).run(span.clone()),
            "atol",
            &format!("is {atol}, not"),
        );
    }
    for order in [0, 6, usize::MAX] {
        rejects(
            b.simulator().max_order(order).run(span.clone()),
            "max_order",
            &format!("{order}"),
        );
    }
    for h in [0.0, -0.01, f64::NAN, f64::NEG_INFINITY] {
        rejects(
            b.simulator().max_step(h).run(span.clone()),
            "max_step",
            &format!("{h}"),
        );
    }
    rejects(
        b.simulator().max_steps(0).run(span.clone()),
        "max_steps",
        "at least 1",
    );

    // Through `options(..)`: per-component absolute tolerances and the initial step.
    let with = |o: Options| o;
    let bad = [
        (
            with(Options {
                atol: AbsTol::Vector(vec![1e-6; 5]),
                ..Options::default()
            }),
            "atol",
            "length 5",
        ),
        (
            with(Options {
                atol: AbsTol::Vector(vec![1e-6, 1e-6, 1e-6, -1.0, 1e-6, 1e-6]),
                ..Options::default()
            }),
            "atol",
            "component 3 is -1",
        ),
        (
            with(Options {
                initial_step: Some(0.0),
                ..Options::default()
            }),
            "initial_step",
            "0",
        ),
        (
            with(Options {
                initial_step: Some(f64::NAN),
                ..Options::default()
            }),
            "initial_step",
            "NaN",
        ),
    ];
    for (o, name, shown) in bad {
        rejects(b.simulator().options(o).run(span.clone()), name, shown);
    }
    // Every method validates the same way.
    for m in Method::ALL {
        rejects(
            b.simulator().solver(m).rtol(f64::NAN).run(span.clone()),
            "rtol",
            "NaN",
        );
    }
}

#[test]
fn integrate_checks_its_arguments() {
    let mut b = beam();
    let o = Options::default();
    let y0 = vec![0.0; 6];
    rejects(
        integrate(Method::Ndf, &mut b, f64::NAN, 1.0, &y0, &o),
        "t0",
        "NaN",
    );
    rejects(
        integrate(Method::Ndf, &mut b, 0.0, f64::INFINITY, &y0, &o),
        "tf",
        "inf",
    );
    rejects(
        integrate(Method::Radau5, &mut b, 1.0, 1.0, &y0, &o),
        "tf",
        "empty or reversed",
    );
    rejects(
        integrate(Method::Dopri5, &mut b, -1e308, 1e308, &y0, &o),
        "tf",
        "overflows",
    );
    rejects(
        integrate(Method::TrBdf2, &mut b, 0.0, 1.0, &y0[..3], &o),
        "y0",
        "length 3",
    );
}

#[test]
fn modal_analysis_checks_its_arguments() {
    let b = beam();
    rejects(modes(&b, f64::NAN), "omega", "NaN");
    let m = DMatrix::<f64>::identity(3, 3);
    rejects(
        generalized_modes(&DMatrix::identity(2, 2), &m),
        "k",
        "(2, 2)",
    );
    rejects(
        generalized_modes(&DMatrix::zeros(3, 2), &DMatrix::zeros(3, 2)),
        "k",
        "square",
    );
    let mut k = DMatrix::<f64>::identity(3, 3);
    k[(1, 2)] = f64::NAN;
    rejects(generalized_modes(&k, &m), "k", "NaN");
    let mut m2 = m.clone();
    m2[(0, 0)] = f64::INFINITY;
    rejects(generalized_modes(&DMatrix::identity(3, 3), &m2), "m", "inf");
    // A mass matrix that is not positive definite is a typed error too.
    let r = generalized_modes(&DMatrix::identity(3, 3), &(-m));
    assert!(matches!(r, Err(Error::Singular { .. })), "{r:?}");
}
