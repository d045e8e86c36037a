//! The benchmark beam as a cantilever column: its first two modes about the loaded static
//! equilibrium (`Assembly::equilibrium_modes`) under a compressive tip load that keeps its
//! direction (dead, Euler's column) and one that follows the tip section (Beck's column).
//!
//! Prints CSV to stdout: `load,p_l2_over_ei,mode,re_rad_s,im_rad_s` for `P L^2 / E I` from 0
//! to 25, 16 Timoshenko elements (model 3). The dead load softens the first mode until its
//! frequency passes through zero at `pi^2 / 4` (then `re` is the growth rate of divergence),
//! and the second at `9 pi^2 / 4 = 22.2`; the follower load brings the first two frequencies
//! together until they merge near Beck's 20.051, past which one of the pair grows (`re > 0`)
//! while it oscillates: flutter. A last line on standard error gives both critical loads found
//! by bisection (`tests/loaded_modes.rs` checks them).
//!
//! Run with `cargo run --release --example column_stability`.

use flexbeam::assembly::{LoadFrame, StaticOptions, TipLoad};
use flexbeam::modal::{growth_rate, ModalOptions, Mode};
use flexbeam::numeric::{NumericBeam, NumericConfig};
use flexbeam::rotation::constant;
use flexbeam::{BeamParams, Error};
use flexbeam_testkit::numbers::bisect_to;

/// The beam on 16 elements under the compressive tip load `beta E I / L^2` in `frame`.
fn column(beta: f64, frame: LoadFrame) -> Result<NumericBeam, Error> {
    let mut beam = NumericBeam::new(NumericConfig {
        elements: 16,
        rotation: constant(0.0),
        ..NumericConfig::default()
    })?;
    let p = BeamParams::default();
    let load = -beta * p.youngs_modulus * p.second_moment / (p.length * p.length);
    beam.assembly_mut()
        .set_tip_load(Some(TipLoad::constant(load, 0.0, 0.0).in_frame(frame)))?;
    Ok(beam)
}

fn modes(beta: f64, frame: LoadFrame) -> Result<Vec<Mode>, Error> {
    column(beta, frame)?
        .assembly()
        .equilibrium_modes(&StaticOptions::default(), ModalOptions::default())
}

/// The least load in `[lo, hi]` (bracketing it) whose growth rate exceeds 1e-6 1/s, to 1e-6
/// relative. A stable column's real parts are rounding (zero for the dead load's Hermitian
/// path).
fn onset(frame: LoadFrame, lo: f64, hi: f64) -> f64 {
    let excess = |beta: f64| {
        let modes = modes(beta, frame).expect("the column has modes");
        growth_rate(&modes) - 1e-6
    };
    assert!(
        excess(lo) <= 0.0 && excess(hi) > 0.0,
        "the critical load is not bracketed by [{lo}, {hi}]"
    );
    bisect_to(excess, lo, hi, 1e-6)
}

fn main() -> Result<(), Error> {
    println!("load,p_l2_over_ei,mode,re_rad_s,im_rad_s");
    for (name, frame) in [
        ("dead", LoadFrame::Floating),
        ("follower", LoadFrame::Follower),
    ] {
        for step in 0..=50 {
            let beta = 0.5 * f64::from(step);
            for (k, mode) in modes(beta, frame)?.iter().take(2).enumerate() {
                let l = mode.eigenvalue;
                println!("{name},{beta},{},{:.6},{:.6}", k + 1, l.re, l.im);
            }
        }
    }
    let euler = onset(LoadFrame::Floating, 1.0, 4.0);
    let beck = onset(LoadFrame::Follower, 15.0, 25.0);
    eprintln!(
        "critical P L^2 / E I: dead load {euler:.5} (Euler pi^2/4 = {:.5}), follower {beck:.4} \
         (Beck 20.051)",
        std::f64::consts::PI.powi(2) / 4.0
    );
    Ok(())
}
