//! How long `simulate()` takes in the build profile at hand: the "Using it" scene of the README
//! (model 3, Timoshenko elements, `spin_up(6, 15)`, `t` in `[0, 15.2]`, `simulate()`'s defaults)
//! with 4 and 16 generated elements, the median and the range of repeated runs.
//!
//! The solvers spend their time in the generated element kernels and in dense and banded linear
//! algebra, so the optimisation level decides the run time. Three builds of this example:
//!
//! ```text
//! cargo run --release --example simulate_timing
//! cargo run --example simulate_timing        # the dev profile of this workspace's Cargo.toml
//! cargo run --example simulate_timing --config 'profile.dev.opt-level=0' \
//!     --config 'profile.dev.package."*".opt-level=0'   # a plain debug build
//! ```
//!
//! The dev profile is the one the README recommends for a user's crate (`opt-level = 1` for the
//! crate, 3 for its dependencies). Here the runtime crates are workspace members, built at 1
//! with the example: a user's crate, where they are dependencies built at 3, runs at least as
//! fast as this dev build.

use std::time::Instant;

use flexbeam::prelude::*;

beam_system! {
    /// The README's model 3 with 4 elements.
    struct Blade4 { elements: 4, shear: true, geometric_order: 2, rotation: spin_up(6.0, 15.0) }

    /// The same beam with 16 elements.
    struct Blade16 { elements: 16, shear: true, geometric_order: 2, rotation: spin_up(6.0, 15.0) }
}

/// Median, fastest and slowest of `repeats` timed runs of `simulate()` on `B`'s default system
/// (ms), and its step count.
fn time<B: BeamModel + Default>(repeats: usize) -> Result<(f64, f64, f64, usize), Error> {
    let mut ms = Vec::with_capacity(repeats);
    let mut steps = 0;
    for _ in 0..repeats {
        // Built outside the timed solve, as the report's timings are.
        let mut beam = B::default();
        let start = Instant::now();
        steps = beam.simulate(0.0..=15.2)?.stats().steps;
        ms.push(start.elapsed().as_secs_f64() * 1e3);
    }
    ms.sort_by(f64::total_cmp);
    Ok((ms[ms.len() / 2], ms[0], ms[ms.len() - 1], steps))
}

fn main() -> Result<(), Error> {
    let profile = if cfg!(debug_assertions) {
        "a debug build"
    } else {
        "a release build"
    };
    println!("simulate(0.0..=15.2) with the defaults, {profile}, median of 9 (fastest-slowest):");
    for (name, result) in [
        ("4 elements", time::<Blade4>(9)),
        ("16 elements", time::<Blade16>(9)),
    ] {
        let (median, fastest, slowest, steps) = result?;
        println!("{name:>12}: {median:8.2} ms ({fastest:.2}-{slowest:.2}), {steps} steps");
    }
    Ok(())
}
