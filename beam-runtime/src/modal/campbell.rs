//! A Campbell diagram: the modes of a beam over a sweep of rates, each followed by its shape.
//!
//! Sorting by frequency relabels two modes wherever their frequencies cross (an axial mode
//! softening through a bending mode stiffening, say). Here a mode is followed from one rate to
//! the next by the modal assurance criterion `MAC(a, b) = |a^H M b|^2 / (a^H M a)(b^H M b)`:
//! every track takes the mode at the next rate that its shape correlates with best (the pairs
//! assigned in order of decreasing MAC, so that no two tracks take one mode). Where the
//! correlation of a track with the mode it is assigned (its best, unless a track correlating
//! better took that mode) drops below [`REFINE_BELOW`] (the shapes change fast, as they do
//! through a veering), the interval is halved and the shapes carried across the intermediate
//! rate, down to [`MAX_DEPTH`] halvings.

use std::path::Path;

use nalgebra::{Complex, DMatrix, DVector};

use super::Mode;
use crate::error::Error;

/// The correlation below which a step of the sweep is halved for tracking.
pub const REFINE_BELOW: f64 = 0.9;

/// Halvings allowed per step of the sweep.
pub const MAX_DEPTH: u32 = 6;

/// One mode followed over the sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct Track {
    /// Its frequency at each rate of the sweep (rad/s; see [`Mode::frequency`]).
    pub frequencies: Vec<f64>,
    /// Its axial energy fraction at each rate ([`Mode::axial_fraction`]).
    pub axial_fractions: Vec<f64>,
    /// The lowest correlation (MAC) between its shapes at consecutive rates of the sweep,
    /// intermediate tracking rates included: near 1 when the track is unambiguous.
    pub min_correlation: f64,
}

/// Where a mode's frequency meets an engine order `k Omega`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Crossing {
    /// The engine order `k` (1 for 1P).
    pub order: u32,
    /// The track's index in [`Campbell::tracks`].
    pub mode: usize,
    /// The rate at the crossing (rad/s), by linear interpolation between sweep points.
    pub rate: f64,
    /// The frequency there, `k * rate` (rad/s).
    pub frequency: f64,
}

/// Frequencies against rate, the modes tracked by shape.
#[derive(Clone, Debug, PartialEq)]
pub struct Campbell {
    /// The rates of the sweep (rad/s), increasing.
    pub rates: Vec<f64>,
    /// The tracked modes, numbered by frequency at the first rate.
    pub tracks: Vec<Track>,
}

impl Campbell {
    /// Writes the diagram as CSV, header `omega_rad_s,mode,frequency_rad_s` (modes numbered
    /// from 1).
    pub fn write_csv(&self, path: impl AsRef<Path>) -> Result<(), Error> {
        if let Some(m) = self
            .tracks
            .iter()
            .position(|t| t.frequencies.len() != self.rates.len())
        {
            return Err(Error::InvalidInput {
                field: "tracks",
                reason: format!(
                    "track {} has {} frequencies for {} rates",
                    m + 1,
                    self.tracks[m].frequencies.len(),
                    self.rates.len()
                ),
            });
        }
        crate::error::write_file(path.as_ref(), |out| {
            writeln!(out, "omega_rad_s,mode,frequency_rad_s")?;
            for (i, &rate) in self.rates.iter().enumerate() {
                for (m, track) in self.tracks.iter().enumerate() {
                    writeln!(out, "{rate},{},{:.9e}", m + 1, track.frequencies[i])?;
                }
            }
            Ok(())
        })
    }

    /// The crossings of every track with the engine orders `orders` (`k Omega`), located by
    /// linear interpolation of `frequency - k Omega` between sweep points (of a track shorter
    /// than [`rates`](Self::rates), over the rates it has).
    pub fn crossings(&self, orders: &[u32]) -> Vec<Crossing> {
        let mut found = Vec::new();
        for &order in orders {
            let k = f64::from(order);
            for (mode, track) in self.tracks.iter().enumerate() {
                let gap = |i: usize| track.frequencies[i] - k * self.rates[i];
                // Each sweep point where the gap is exactly zero counts once, and each sign
                // change strictly inside an interval once, where the linear interpolant of the
                // gap vanishes. At rest every order's excitation is static: a track of zero
                // frequency there (a neutral or overdamped mode) meets no resonance.
                let mut at = |rate: f64| {
                    if rate != 0.0 {
                        found.push(Crossing {
                            order,
                            mode,
                            rate,
                            frequency: k * rate,
                        })
                    }
                };
                for i in 1..self.rates.len().min(track.frequencies.len()) {
                    let (g0, g1) = (gap(i - 1), gap(i));
                    let (r0, r1) = (self.rates[i - 1], self.rates[i]);
                    if i == 1 && g0 == 0.0 {
                        at(r0);
                    }
                    if g1 == 0.0 {
                        at(r1);
                    } else if (g0 < 0.0 && g1 > 0.0) || (g0 > 0.0 && g1 < 0.0) {
                        at(r0 + g0 / (g0 - g1) * (r1 - r0));
                    }
                }
            }
        }
        found
    }
}

/// The Campbell diagram of the first `count` modes (by frequency at `rates[0]`) over `rates`,
/// with `modes_at(rate)` the modes at a rate (for example
/// [`Assembly::modes`](crate::Assembly::modes)) and `mass` the matrix the shapes are normalized
/// with. `rates` must be finite and strictly increasing.
pub fn track(
    rates: &[f64],
    count: usize,
    mass: &DMatrix<f64>,
    mut modes_at: impl FnMut(f64) -> Result<Vec<Mode>, Error>,
) -> Result<Campbell, Error> {
    if rates.is_empty() || rates.iter().any(|r| !r.is_finite()) {
        return Err(Error::InvalidInput {
            field: "rates",
            reason: "must be a non-empty list of finite rates".into(),
        });
    }
    if rates.windows(2).any(|w| w[1] <= w[0]) {
        return Err(Error::InvalidInput {
            field: "rates",
            reason: "must be strictly increasing".into(),
        });
    }
    if mass.nrows() != mass.ncols() {
        return Err(Error::InvalidInput {
            field: "mass",
            reason: format!("must be square, got {}x{}", mass.nrows(), mass.ncols()),
        });
    }
    // The correlations divide by the shapes' `x^H M x`: a mass that is not positive definite
    // makes them 0/0 or negative, and the assignment by them arbitrary.
    let asymmetry = (mass - mass.transpose()).amax();
    if mass.iter().any(|v| !v.is_finite())
        || asymmetry > 1e-12 * mass.amax()
        || mass.clone().cholesky().is_none()
    {
        return Err(Error::InvalidInput {
            field: "mass",
            reason: "must be finite, symmetric and positive definite (the mass matrix the \
                     shapes are normalized with)"
                .into(),
        });
    }
    let first = modes_at(rates[0])?;
    if count == 0 || count > first.len() {
        return Err(Error::InvalidInput {
            field: "count",
            reason: format!(
                "must be between 1 and the {} modes of the beam",
                first.len()
            ),
        });
    }
    check_candidates(count, &first, mass.nrows(), rates[0])?;
    let mut shapes: Vec<DVector<Complex<f64>>> =
        first[..count].iter().map(|m| m.shape.clone()).collect();
    let mut tracks: Vec<Track> = first[..count]
        .iter()
        .map(|m| Track {
            frequencies: vec![m.frequency],
            axial_fractions: vec![m.axial_fraction],
            min_correlation: 1.0,
        })
        .collect();
    for w in rates.windows(2) {
        let (picked, correlations) = follow(&shapes, w[0], w[1], mass, &mut modes_at, MAX_DEPTH)?;
        for ((track, mode), mac) in tracks.iter_mut().zip(&picked).zip(correlations) {
            track.frequencies.push(mode.frequency);
            track.axial_fractions.push(mode.axial_fraction);
            track.min_correlation = track.min_correlation.min(mac);
        }
        shapes = picked.into_iter().map(|m| m.shape).collect();
    }
    Ok(Campbell {
        rates: rates.to_vec(),
        tracks,
    })
}

/// The modes at `to` that continue the tracks whose shapes at `from` are `shapes`, and the
/// lowest correlation met on the way for each track; halves the interval where a correlation
/// falls below [`REFINE_BELOW`], `depth` halvings left.
fn follow(
    shapes: &[DVector<Complex<f64>>],
    from: f64,
    to: f64,
    mass: &DMatrix<f64>,
    modes_at: &mut impl FnMut(f64) -> Result<Vec<Mode>, Error>,
    depth: u32,
) -> Result<(Vec<Mode>, Vec<f64>), Error> {
    let candidates = modes_at(to)?;
    check_candidates(shapes.len(), &candidates, mass.nrows(), to)?;
    let (picked, macs) = assign(shapes, &candidates, mass);
    if depth == 0 || macs.iter().all(|&m| m >= REFINE_BELOW) {
        return Ok((
            picked.into_iter().map(|i| candidates[i].clone()).collect(),
            macs,
        ));
    }
    let mid = 0.5 * (from + to);
    let (half, first) = follow(shapes, from, mid, mass, modes_at, depth - 1)?;
    let mid_shapes: Vec<_> = half.into_iter().map(|m| m.shape).collect();
    let (end, second) = follow(&mid_shapes, mid, to, mass, modes_at, depth - 1)?;
    let worst = first.iter().zip(&second).map(|(a, b)| a.min(*b)).collect();
    Ok((end, worst))
}

/// Whether the modes at `rate` can continue `tracks` tracks: at least that many, each of the
/// mass matrix's size.
fn check_candidates(
    tracks: usize,
    candidates: &[Mode],
    size: usize,
    rate: f64,
) -> Result<(), Error> {
    if candidates.len() < tracks {
        return Err(Error::InvalidInput {
            field: "modes_at",
            reason: format!(
                "returned {} modes at the rate {rate} rad/s, fewer than the {tracks} tracked",
                candidates.len()
            ),
        });
    }
    if let Some(m) = candidates.iter().find(|m| m.shape.len() != size) {
        return Err(Error::InvalidInput {
            field: "modes_at",
            reason: format!(
                "returned a mode shape of {} coordinates at the rate {rate} rad/s, against the \
                 mass matrix's {size}",
                m.shape.len()
            ),
        });
    }
    Ok(())
}

/// For each tracked shape the index of the candidate it is assigned and the MAC of the pair:
/// pairs taken in order of decreasing MAC, each candidate at most once.
fn assign(
    shapes: &[DVector<Complex<f64>>],
    candidates: &[Mode],
    mass: &DMatrix<f64>,
) -> (Vec<usize>, Vec<f64>) {
    let mc = mass.map(|v| Complex::new(v, 0.0));
    let weighted: Vec<DVector<Complex<f64>>> = candidates.iter().map(|c| &mc * &c.shape).collect();
    let mut pairs = Vec::with_capacity(shapes.len() * candidates.len());
    for (i, a) in shapes.iter().enumerate() {
        let aa = (&mc * a).dotc(a).re;
        for (j, (c, mb)) in candidates.iter().zip(&weighted).enumerate() {
            let ab = a.dotc(mb).norm_sqr();
            let bb = c.shape.dotc(mb).re;
            pairs.push((ab / (aa * bb), i, j));
        }
    }
    pairs.sort_by(|x, y| y.0.total_cmp(&x.0));
    let mut picked = vec![usize::MAX; shapes.len()];
    let mut macs = vec![0.0; shapes.len()];
    let mut taken = vec![false; candidates.len()];
    for (mac, i, j) in pairs {
        if picked[i] == usize::MAX && !taken[j] {
            picked[i] = j;
            macs[i] = mac;
            taken[j] = true;
        }
    }
    (picked, macs)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn diagram(frequencies: Vec<f64>) -> Campbell {
        let n = frequencies.len();
        Campbell {
            rates: (0..n).map(|i| i as f64).collect(),
            tracks: vec![Track {
                frequencies,
                axial_fractions: vec![0.0; n],
                min_correlation: 1.0,
            }],
        }
    }

    #[test]
    fn a_crossing_on_a_sweep_point_counts_once() {
        // 1P: the gap f - Omega is 2, 0, -2 at Omega = 0, 1, 2 (the crossing on the middle
        // point), then turns back through zero between 2 and 3.
        let c = diagram(vec![2.0, 1.0, 0.0, 5.0]).crossings(&[1]);
        let rates: Vec<f64> = c.iter().map(|c| c.rate).collect();
        assert_eq!(rates, vec![1.0, 2.5]);
        // A gap of zero at the first point counts there.
        let mut d = diagram(vec![1.0, 3.0]);
        d.rates = vec![1.0, 2.0];
        let c = d.crossings(&[1, 2]);
        assert_eq!(c.len(), 1);
        assert_eq!((c[0].order, c[0].rate), (1, 1.0));
        // At rest the orders' excitation is static: a zero frequency there (a neutral or
        // overdamped mode's) is no crossing, for any order.
        assert!(diagram(vec![0.0, 0.0, 0.0])
            .crossings(&[1, 2, 3])
            .is_empty());
        // Two consecutive points on the order line: each once.
        let c = diagram(vec![1.0, 1.0, 2.0, 4.0]).crossings(&[1]);
        let rates: Vec<f64> = c.iter().map(|c| c.rate).collect();
        assert_eq!(rates, vec![1.0, 2.0]);
        // A track shorter than the rates: over the rates it has.
        let mut d = diagram(vec![2.0, 0.5, 5.0]);
        d.rates.push(3.0);
        assert_eq!(d.crossings(&[1]).len(), 2);
        let err = d.write_csv(std::env::temp_dir().join("short_track.csv"));
        assert!(matches!(
            err,
            Err(Error::InvalidInput {
                field: "tracks",
                ..
            })
        ));
    }

    fn mode(frequency: f64, shape: Vec<f64>) -> Mode {
        Mode {
            eigenvalue: Complex::new(0.0, frequency),
            frequency,
            kind: super::super::ModeKind::Oscillating,
            axial_fraction: 0.0,
            shape: DVector::from_iterator(
                shape.len(),
                shape.into_iter().map(|v| Complex::new(v, 0.0)),
            ),
        }
    }

    #[test]
    fn modes_that_cannot_continue_the_tracks_are_an_error() {
        let mass = DMatrix::<f64>::identity(2, 2);
        // Two modes at the first rate, one past it (a filter dropped a mode that diverged).
        let fewer = |w: f64| {
            Ok(if w == 0.0 {
                vec![mode(1.0, vec![1.0, 0.0]), mode(2.0, vec![0.0, 1.0])]
            } else {
                vec![mode(1.0, vec![1.0, 0.0])]
            })
        };
        let err = track(&[0.0, 1.0], 2, &mass, fewer).unwrap_err();
        assert!(
            err.to_string().contains("fewer than the 2 tracked"),
            "{err}"
        );
        // Shapes of another size than the mass matrix.
        let wrong = |_: f64| Ok(vec![mode(1.0, vec![1.0, 0.0, 0.0])]);
        let err = track(&[0.0, 1.0], 1, &mass, wrong).unwrap_err();
        assert!(err.to_string().contains("mass matrix's 2"), "{err}");
        // A mass matrix that is not square.
        let err = track(&[0.0], 1, &DMatrix::zeros(2, 3), fewer).unwrap_err();
        assert!(err.to_string().contains("square"), "{err}");
        // Or not positive definite, or not symmetric: the correlations would be 0/0 or
        // negative and the assignment by them arbitrary.
        for bad in [
            DMatrix::zeros(2, 2),
            DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]),
            DMatrix::from_row_slice(2, 2, &[1.0, 0.5, 0.0, 1.0]),
            DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, f64::NAN]),
        ] {
            let err = track(&[0.0, 1.0], 1, &bad, fewer).unwrap_err();
            assert!(
                matches!(err, Error::InvalidInput { field: "mass", .. }),
                "{bad}: {err}"
            );
        }
        // The same two modes at both rates track.
        let same = |_: f64| Ok(vec![mode(1.0, vec![1.0, 0.0]), mode(2.0, vec![0.0, 1.0])]);
        let c = track(&[0.0, 1.0], 2, &mass, same).unwrap();
        assert_eq!(c.tracks[1].frequencies, vec![2.0, 2.0]);
    }
}
