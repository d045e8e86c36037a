//! The integrators allocate nothing per step after set-up.
//!
//! A counting global allocator counts the allocations of the calling thread during a whole
//! `integrate` call. Two runs of the same problem differ only in their length (many more steps)
//! and request the same number of output times, so set-up and output storage allocate the same
//! in both; the difference is what the stepping itself allocates, and it must be (nearly) zero.
//! The slack of a few allocations (8) covers the one event that may allocate during a run: a new
//! Jacobian whose non-zeros widen the detected band of the Newton matrix (re-allocated, three
//! allocations per matrix; Radau IIA has two matrices).
//!
//! The NDF/BDF stability mechanism is covered on both of its paths: the eigenvalues of small
//! systems (computed in storage set up once) and the examination of large ones (the Arnoldi
//! process on the iteration matrix and the spectral radius, in storage set up once too).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use beam_runtime::numeric::{NumericBeam, NumericConfig};
use beam_runtime::solvers::test_problems;
use beam_runtime::{integrate, AbsTol, Method, OdeSystem, Options};

struct Counting;

thread_local! {
    static COUNT: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = COUNT.try_with(|c| c.set(c.get() + 1));
        System.alloc(layout)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout)
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let _ = COUNT.try_with(|c| c.set(c.get() + 1));
        System.realloc(ptr, layout, new_size)
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> usize {
    COUNT.with(|c| c.get())
}

/// `(allocations, steps)` of one run with 11 output times over `[t0, tf]`.
fn count<S: OdeSystem>(
    method: Method,
    sys: &mut S,
    y0: &[f64],
    t0: f64,
    tf: f64,
    opts: &Options,
) -> (usize, usize) {
    let mut o = opts.clone();
    o.output_times = Some((0..=10).map(|k| t0 + (tf - t0) * k as f64 / 10.0).collect());
    let before = allocations();
    let sol = integrate(method, sys, t0, tf, y0, &o).expect("run succeeds");
    let after = allocations();
    (after - before, sol.stats.steps)
}

fn check<S: OdeSystem>(
    name: &str,
    mut make: impl FnMut() -> S,
    y0: &[f64],
    t0: f64,
    spans: (f64, f64),
    opts: &Options,
    methods: &[Method],
) {
    for &method in methods {
        let (a_short, s_short) = count(method, &mut make(), y0, t0, spans.0, opts);
        let (a_long, s_long) = count(method, &mut make(), y0, t0, spans.1, opts);
        println!("{name} {method}: {s_short} steps {a_short} allocations, {s_long} steps {a_long} allocations");
        assert!(
            s_long >= 2 * s_short + 10,
            "{name} {method}: the long run must take many more steps ({s_short} vs {s_long})"
        );
        assert!(
            a_long <= a_short + 8,
            "{name} {method}: {a_short} allocations in {s_short} steps but {a_long} in {s_long}"
        );
    }
}

#[test]
fn stepping_allocates_nothing() {
    // The numeric beam: second-order, constant mass, finite-difference Jacobian; 4 elements use
    // the dense reduced Newton matrix, 24 the banded one.
    for elements in [4, 24] {
        let cfg = NumericConfig {
            elements,
            ..NumericConfig::default()
        };
        let y0 = vec![0.0; 6 * elements];
        let opts = Options {
            rtol: 1e-3,
            atol: AbsTol::Scalar(1e-6),
            max_order: 2,
            ..Options::default()
        };
        check(
            &format!("beam {elements}"),
            || NumericBeam::new(cfg.clone()).unwrap(),
            &y0,
            0.0,
            (0.5, 6.0),
            &opts,
            &Method::IMPLICIT,
        );
    }

    // Order 5 with the stability mechanism on both of its paths: eigenvalues with every new
    // Jacobian (4 elements, 24 states) and the examination through the iteration matrix with
    // the spectral radius (40 elements, 240 states).
    let opts = Options {
        rtol: 1e-3,
        atol: AbsTol::Scalar(1e-6),
        max_order: 5,
        ..Options::default()
    };
    let order5: [(usize, f64, &[Method]); 2] = [
        (4, 0.5, &[Method::Ndf, Method::Bdf]),
        (40, 1.0, &[Method::Ndf]),
    ];
    for (elements, short, methods) in order5 {
        let cfg = NumericConfig {
            elements,
            ..NumericConfig::default()
        };
        check(
            &format!("beam {elements}, order 5"),
            || NumericBeam::new(cfg.clone()).unwrap(),
            &vec![0.0; 6 * elements],
            0.0,
            (short, 6.0),
            &opts,
            methods,
        );
    }

    // A first-order stiff problem with identity mass (full Newton matrix), and a non-stiff one
    // for the explicit method. Orders up to 5, with the stability mechanism.
    let r = test_problems::Vdpol::reference();
    let opts = Options {
        rtol: 1e-4,
        atol: AbsTol::Scalar(1e-6),
        ..Options::default()
    };
    check(
        "vdpol",
        || test_problems::Vdpol {
            analytic_jacobian: true,
        },
        &r.y0,
        r.t0,
        (0.5, 6.0),
        &opts,
        &Method::IMPLICIT,
    );
    check(
        "spiral",
        || test_problems::Spiral,
        &test_problems::Spiral::exact(0.0),
        0.0,
        (2.0, 20.0),
        &Options {
            rtol: 1e-8,
            atol: AbsTol::Scalar(1e-12),
            ..Options::default()
        },
        &[Method::Dopri5],
    );
}
