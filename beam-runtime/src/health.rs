//! Plausibility checks of a finished run: results that integrated without error but cannot be
//! the motion of an elastic beam, reported as [`Warning`]s on the [`Run`](crate::Run) instead of a
//! silent `Ok`.
//!
//! The checks use only the tip history and the beam's length, so they apply to every model:
//!
//! - the tip moved farther than the beam is long (model 1 on the paper's spin-up reaches 2e11 m:
//!   without geometric stiffening the centrifugal load makes it unstable above the first
//!   bending frequency);
//! - the tip's axial displacement stretches the beam by more than 5 % on average, beyond the
//!   small-strain range every model assumes and beyond the elastic range of structural
//!   materials.
//!
//! Foreshortening (a negative axial displacement) is legitimate at any size a beam can reach, so
//! only stretching is flagged.

use std::fmt;

/// Mean axial strain `u_x,tip / L` above which a run is flagged.
pub const STRETCH_LIMIT: f64 = 0.05;

/// Why a run's result is physically implausible.
#[derive(Clone, Debug, PartialEq)]
pub enum Warning {
    /// The tip moved farther than the beam's length from its undeformed position.
    TipBeyondLength {
        /// First output time where it did (s).
        t: f64,
        /// Largest tip displacement `|(u_x, u_y)|` over the run (m).
        largest: f64,
        /// Beam length (m).
        length: f64,
    },
    /// The tip's axial displacement stretched the beam by more than [`STRETCH_LIMIT`].
    Overstretched {
        /// First output time where it did (s).
        t: f64,
        /// Largest mean axial strain `u_x / L` over the run.
        largest: f64,
    },
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Warning::TipBeyondLength { t, largest, length } => write!(
                f,
                "the tip moved farther than the beam is long from t = {t:.3} s on (up to {largest:.3e} m, \
                 L = {length} m): not the motion of an elastic beam (a model without geometric \
                 stiffening, geometric_order 0, for example, loses its stability under centrifugal load)"
            ),
            Warning::Overstretched { t, largest } => write!(
                f,
                "the beam is stretched by more than {:.0} % on average from t = {t:.3} s on (up to \
                 {:.1} %): beyond the small strains the models assume",
                STRETCH_LIMIT * 100.0,
                largest * 100.0
            ),
        }
    }
}

/// The warnings of a tip history: output times `t` and tip displacements `(u_x, u_y)`, of a
/// beam of length `length`.
pub fn check(t: &[f64], tip: &[(f64, f64)], length: f64) -> Vec<Warning> {
    let points = || t.iter().zip(tip).map(|(&t, &(ux, uy))| (t, ux, uy));
    let mut warnings = Vec::new();
    if let Some((t, _, _)) = points().find(|&(_, ux, uy)| ux.hypot(uy) > length) {
        let largest = points().map(|(_, ux, uy)| ux.hypot(uy)).fold(0.0, f64::max);
        warnings.push(Warning::TipBeyondLength { t, largest, length });
    }
    if let Some((t, _, _)) = points().find(|&(_, ux, _)| ux > STRETCH_LIMIT * length) {
        let largest = points().map(|(_, ux, _)| ux / length).fold(0.0, f64::max);
        warnings.push(Warning::Overstretched { t, largest });
    }
    warnings
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plausible_histories_pass() {
        let t = [0.0, 1.0, 2.0];
        let tip = [(0.0, 0.0), (-0.02, 0.57), (-3.0, 9.0)];
        assert!(check(&t, &tip, 10.0).is_empty());
    }

    #[test]
    fn a_tip_beyond_the_length_and_a_stretch_are_flagged() {
        let t = [0.0, 1.0, 2.0, 3.0];
        let tip = [(0.0, 0.0), (0.1, 4.0), (0.7, 12.0), (1.0, 3e3)];
        let w = check(&t, &tip, 10.0);
        assert_eq!(
            w[0],
            Warning::TipBeyondLength {
                t: 2.0,
                largest: 1.0f64.hypot(3e3),
                length: 10.0
            }
        );
        assert_eq!(
            w[1],
            Warning::Overstretched {
                t: 2.0,
                largest: 0.1
            }
        );
        assert!(w[0]
            .to_string()
            .contains("farther than the beam is long from t = 2.000 s"));
    }
}
