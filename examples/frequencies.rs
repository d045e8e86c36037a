//! Natural frequencies of the benchmark beam (FORMULATION.md §5), at rest and spinning.
//!
//! Prints CSV to stdout: `elements,model,omega_rad_s,mode,frequency_rad_s,coriolis_rad_s` with
//! the first three bending frequencies and the first axial one, for 4 and 16 Timoshenko
//! elements, at 0 and 6 rad/s, for models 1 and 3. At a non-zero rate the beam is linearised
//! about its steady centrifugal equilibrium in the rotating frame: `frequency_rad_s` with the
//! Coriolis coupling left out (Southwell), `coriolis_rad_s` with it (`Assembly::modes`). A
//! negative frequency is `sign(w^2) sqrt(|w^2|)`: model 1 spinning at 6 rad/s, faster than its
//! first bending frequency (3.80 rad/s), diverges (its growth rate is then printed negative in
//! both columns).
//!
//! Run with `cargo run --release --example frequencies`.

use flexbeam::modal::ModalOptions;
use flexbeam::numeric::modal::{bending_and_axial, modes};
use flexbeam::numeric::{NumericBeam, NumericConfig};
use flexbeam::rotation::constant;

fn main() -> Result<(), flexbeam::Error> {
    println!("elements,model,omega_rad_s,mode,frequency_rad_s,coriolis_rad_s");
    for elements in [4, 16] {
        for (model, geometric_order) in [(1, 0), (3, 2)] {
            for omega in [0.0, 6.0] {
                let beam = NumericBeam::new(NumericConfig {
                    elements,
                    geometric_order,
                    rotation: constant(omega),
                    ..NumericConfig::default()
                })?;
                let (bending, axial) = bending_and_axial(&modes(&beam, omega)?, 3);
                let coupled = beam.assembly().modes(omega, ModalOptions::default())?;
                let coupled_bending = coupled.iter().filter(|m| m.axial_fraction < 0.5);
                let coupled_axial = coupled.iter().find(|m| m.axial_fraction >= 0.5);
                let names = ["bend1", "bend2", "bend3"];
                for ((name, w), c) in names.iter().zip(&bending).zip(coupled_bending) {
                    let wc = c.frequency;
                    println!("{elements},{model},{omega},{name},{w:.6},{wc:.6}");
                }
                if let (Some(w), Some(c)) = (axial, coupled_axial) {
                    let wc = c.frequency;
                    println!("{elements},{model},{omega},axial1,{w:.6},{wc:.6}");
                }
            }
        }
    }
    Ok(())
}
