//! Plausibility checks of a finished run: results that integrated without error but cannot be
//! the motion of an elastic beam, reported as [`Warning`]s on the [`Run`](crate::Run) instead of a
//! silent `Ok`.
//!
//! The checks use only the tip history and the beam's length, so they apply to every model. They
//! compare the tip's distance from the root, `|(L + u_x, u_y)|`, with the length: a chord is
//! never longer than its arc, so however the beam bends and turns (a clamped tip can move up to
//! `2 L` from where it started) the distance exceeds `L` only by the beam's stretch.
//!
//! - the tip is farther from the root than the beam stretched by [`STRETCH_LIMIT`] could reach:
//!   a mean strain beyond the small-strain range every model assumes and beyond the elastic
//!   range of structural materials (model 1's tip does not shorten as the beam bends, so there
//!   it also flags a deflection beyond about a third of the length, outside the linear
//!   model's range);
//! - the tip is farther from the root than twice the length: not the motion of an elastic
//!   beam at all (model 1 on the paper's spin-up reaches 2e11 m, `cargo test --test
//!   run_health -- --nocapture`: without geometric stiffening the centrifugal load makes it
//!   unstable above the first bending frequency).

use std::fmt;

/// The mean stretch of the chord from the root to the tip, `|(L + u_x, u_y)| / L - 1`, above
/// which a run is flagged.
pub const STRETCH_LIMIT: f64 = 0.05;

/// Why a run's result is physically implausible.
#[derive(Clone, Debug, PartialEq)]
pub enum Warning {
    /// The tip moved farther than twice the beam's length from the root.
    TipBeyondLength {
        /// First output time where it did (s).
        t: f64,
        /// Largest distance `|(L + u_x, u_y)|` of the tip from the root over the run (m).
        largest: f64,
        /// Beam length (m).
        length: f64,
    },
    /// The tip's distance from the root exceeds the length by more than [`STRETCH_LIMIT`].
    Overstretched {
        /// First output time where it did (s).
        t: f64,
        /// Largest stretch of the root-to-tip chord, `|(L + u_x, u_y)| / L - 1`, over the run.
        largest: f64,
    },
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Warning::TipBeyondLength { t, largest, length } => write!(
                f,
                "the tip is farther than twice the beam's length from the root from t = {t:.3} s \
                 on (up to {largest:.3e} m, L = {length} m): not the motion of an elastic beam (a \
                 model without geometric stiffening, geometric_order 0, for example, loses its \
                 stability under centrifugal load)"
            ),
            Warning::Overstretched { t, largest } => {
                let reach = if largest < 1.0 {
                    format!("up to {:.1} %", largest * 100.0)
                } else {
                    format!("up to a chord of {:.3e} times the length", 1.0 + largest)
                };
                write!(
                    f,
                    "the tip is farther from the root than the beam stretched by {:.0} % could \
                     reach from t = {t:.3} s on ({reach}): beyond the small strains the models \
                     assume (for model 1, whose tip does not shorten as it bends, a deflection \
                     beyond its small-deflection range)",
                    STRETCH_LIMIT * 100.0
                )
            }
        }
    }
}

/// The warnings of a tip history: output times `t` and tip displacements `(u_x, u_y)`, of a
/// beam of length `length`.
pub fn check(t: &[f64], tip: &[(f64, f64)], length: f64) -> Vec<Warning> {
    let reach = |&(ux, uy): &(f64, f64)| (length + ux).hypot(uy);
    let points = || t.iter().zip(tip).map(|(&t, u)| (t, reach(u)));
    let largest = points().map(|(_, d)| d).fold(0.0, f64::max);
    let mut warnings = Vec::new();
    if let Some((t, _)) = points().find(|&(_, d)| d > 2.0 * length) {
        warnings.push(Warning::TipBeyondLength { t, largest, length });
    }
    if let Some((t, _)) = points().find(|&(_, d)| d > (1.0 + STRETCH_LIMIT) * length) {
        let largest = largest / length - 1.0;
        warnings.push(Warning::Overstretched { t, largest });
    }
    warnings
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Deflections a beam of 10 m reaches without stretching: the end-loaded elastica at
    /// `P L^2 / E I = 11` (tip at `(-0.575, 0.820) L`, 1.002 L from where it started), a
    /// rigid turn by 90 degrees (1.41 L), a tip folded back to the root (2 L).
    #[test]
    fn plausible_histories_pass() {
        let t = [0.0, 1.0, 2.0, 3.0, 4.0];
        let tip = [
            (0.0, 0.0),
            (-0.02, 0.57),
            (-5.75, 8.2),
            (-10.0, 10.0),
            (-19.9, 0.0),
        ];
        assert!(check(&t, &tip, 10.0).is_empty());
    }

    #[test]
    fn a_stretch_in_any_pose_and_a_tip_beyond_reach_are_flagged() {
        // Stretched 10 % and turned by 30 degrees: the tip at (-0.047, 0.55) L. Then a tip
        // 1.09 L from the root at t = 1 (stretched), 1.6 L at t = 2 and 300 L at t = 3.
        let turned = (11.0 * (30f64).to_radians().cos() - 10.0, 11.0 * 0.5);
        let w = check(&[0.0, 1.0], &[(0.0, 0.0), turned], 10.0);
        assert_eq!(w.len(), 1);
        let Warning::Overstretched { t, largest } = w[0] else {
            panic!("{w:?}")
        };
        assert_eq!(t, 1.0);
        assert!((largest - 0.1).abs() < 1e-12, "{largest}");
        let t = [0.0, 1.0, 2.0, 3.0];
        let tip = [(0.0, 0.0), (0.1, 4.0), (0.7, 12.0), (1.0, 3e3)];
        let w = check(&t, &tip, 10.0);
        let largest = 11.0f64.hypot(3e3);
        assert_eq!(
            w[0],
            Warning::TipBeyondLength {
                t: 3.0,
                largest,
                length: 10.0
            }
        );
        assert_eq!(
            w[1],
            Warning::Overstretched {
                t: 1.0,
                largest: largest / 10.0 - 1.0
            }
        );
        assert!(w[0]
            .to_string()
            .contains("farther than twice the beam's length from the root from t = 3.000 s"));
        assert!(w[1]
            .to_string()
            .contains("a chord of 3.000e2 times the length"));
    }
}
