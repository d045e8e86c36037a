//! The benchmark spin-up on fine meshes: model 3 with Euler-Bernoulli elements and the averaged
//! (locking-free) membrane strain, 256 to 2048 elements, NDF capped at order 2 with the paper's
//! tolerances (rtol 1e-3, atol 1e-6), `t` in `[0, 15.2]`. For each mesh: solve time, steps,
//! time per step and the process's peak resident memory, each mesh in a process of its own so
//! that the peaks are separate. Then the same beam on a free hub (hub inertia 100 kg m^2, a
//! 200 N m torque for 1 s), 256 and 2048 elements, TR-BDF2 on `t` in `[0, 2]`.
//!
//! The Jacobian blocks and the mass are held in band form (`OdeSystem::band_widths`), so memory
//! and work per step grow in proportion to the element count.
//!
//! Run with `cargo run --release --example large_mesh` (all cases) or `-- 2048`, `-- free-256`
//! (one case).

use std::time::Instant;

use flexbeam::prelude::*;

beam_system! {
    /// 256 elements.
    struct Eb256 { elements: 256, shear: false, geometric_order: 2, membrane: averaged }
    /// 512 elements.
    struct Eb512 { elements: 512, shear: false, geometric_order: 2, membrane: averaged }
    /// 1024 elements.
    struct Eb1024 { elements: 1024, shear: false, geometric_order: 2, membrane: averaged }
    /// 2048 elements.
    struct Eb2048 { elements: 2048, shear: false, geometric_order: 2, membrane: averaged }
    /// 256 elements on a free hub.
    struct Hub256 {
        elements: 256, shear: false, geometric_order: 2, membrane: averaged,
        rotation: free(hub_inertia = 100.0, torque = slew),
    }
    /// 2048 elements on a free hub.
    struct Hub2048 {
        elements: 2048, shear: false, geometric_order: 2, membrane: averaged,
        rotation: free(hub_inertia = 100.0, torque = slew),
    }
}

/// A constant hub torque for the first second.
fn slew(t: f64, _y: &[f64]) -> f64 {
    if t < 1.0 {
        200.0
    } else {
        0.0
    }
}

/// Peak resident memory of this process in MB (Linux `VmHWM`), if known.
fn peak_memory_mb() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

fn run<B: BeamModel>(mut beam: B, elements: usize) -> Result<(), flexbeam::Error> {
    let start = Instant::now();
    let free = beam.elastic_offset() == 1;
    // The coordinates: the elastic ones, and the hub angle of a free hub.
    let dof = beam.dof() + beam.elastic_offset();
    let (method, span) = if free {
        (Method::TrBdf2, 0.0..=2.0)
    } else {
        (Method::Ndf, 0.0..=15.2)
    };
    let run = beam
        .simulator()
        .solver(method)
        .rtol(1e-3)
        .atol(1e-6)
        .run(span)?;
    let seconds = start.elapsed().as_secs_f64();
    let steps = run.stats().steps;
    let (peak, at) = run.tip().peak_uy();
    println!(
        "| {elements}{} | {} | {seconds:.3} | {steps} | {:.1} | {peak:.5} m at {at:.2} s | {} |",
        if free { " (free hub)" } else { "" },
        dof,
        1e6 * seconds / steps as f64,
        peak_memory_mb().map_or("-".into(), |m| format!("{m:.0}")),
    );
    Ok(())
}

fn main() -> Result<(), flexbeam::Error> {
    let cases = ["256", "512", "1024", "2048", "free-256", "free-2048"];
    match std::env::args().nth(1).as_deref() {
        Some("256") => run(Eb256::default(), 256),
        Some("512") => run(Eb512::default(), 512),
        Some("1024") => run(Eb1024::default(), 1024),
        Some("2048") => run(Eb2048::default(), 2048),
        Some("free-256") => run(Hub256::default(), 256),
        Some("free-2048") => run(Hub2048::default(), 2048),
        Some(other) => {
            eprintln!("no case `{other}` here; choose one of {cases:?}");
            std::process::exit(2);
        }
        None => {
            println!("| elements | DOF | solve (s) | steps | per step (us) | peak tip u_y | peak memory (MB) |");
            println!("|---|---|---|---|---|---|---|");
            let exe = std::env::current_exe()?;
            let mut failed = Vec::new();
            for case in cases {
                let status = std::process::Command::new(&exe).arg(case).status()?;
                if !status.success() {
                    eprintln!("the run `{case}` failed");
                    failed.push(case);
                }
            }
            // A table with a row missing is not a result.
            if !failed.is_empty() {
                eprintln!("failed: {failed:?}");
                std::process::exit(1);
            }
            Ok(())
        }
    }
}
