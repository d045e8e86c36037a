//! Small-vibration analysis of a beam spinning at a constant rate: the steady centrifugal
//! equilibrium in the rotating frame and the natural frequencies about it, from the generalized
//! eigenproblem `K x = lambda M x`, `K` the stiffness of the linearisation about `q*` (the
//! tangent stiffness less the centrifugal softening, `K_t(q*) - omega^2 M` for a beam without
//! attachments, in a chord frame without the sections' rotary-inertia share of `M`, whose
//! sections turn rigidly: FORMULATION.md §3), with the Coriolis coupling left out, as in Southwell's analysis
//! (FORMULATION.md §5). [`crate::modal`] has the modes of every beam
//! system with the Coriolis coupling kept.

use nalgebra::{DMatrix, DVector};

use super::NumericBeam;
use crate::error::Error;

/// One natural mode.
#[derive(Clone, Debug, PartialEq)]
pub struct Mode {
    /// Signed frequency `sign(lambda) sqrt(|lambda|)` (rad/s): negative means the linearisation
    /// is unstable (divergence), as for model 1 spinning faster than its first bending frequency.
    pub frequency: f64,
    /// Fraction of the mode's kinetic energy in the axial coordinates (0: pure bending/shear,
    /// 1: pure axial).
    pub axial_fraction: f64,
    /// The mode shape (M-normalized).
    pub shape: DVector<f64>,
}

/// The centrifugal equilibrium `dU/dq = omega^2 S(q)` (`S0 + M q` for the beam alone) at
/// constant rate `omega`
/// ([`Assembly::centrifugal_equilibrium`](crate::Assembly::centrifugal_equilibrium), which every
/// beam system has; with a tip body, its centrifugal force too; gravity and a tip load are left
/// out: see [`Assembly::static_equilibrium`](crate::Assembly::static_equilibrium) for them).
pub fn centrifugal_equilibrium(beam: &NumericBeam, omega: f64) -> Result<DVector<f64>, Error> {
    beam.assembly()
        .centrifugal_equilibrium(omega)
        .map(DVector::from_vec)
}

/// Natural modes about the centrifugal equilibrium at constant rate `omega`, sorted by signed
/// squared frequency: those of the stiffness `K = -df/dq` of
/// [`Assembly::linearize`](crate::Assembly::linearize) (the tangent stiffness less the
/// centrifugal softening, with the tension blocks of `linear_tension` and the attachments'
/// terms) against the mass, without the Coriolis coupling.
pub fn modes(beam: &NumericBeam, omega: f64) -> Result<Vec<Mode>, Error> {
    let lin = beam.assembly().linearize(omega)?;
    generalized_modes(&lin.stiffness, &lin.mass)
}

/// Solves `K x = lambda M x` for symmetric `K` (of a non-symmetric one, its symmetric part
/// `(K + K^T) / 2`) and symmetric positive definite `M`. The modes above the geometric mean of
/// the shifted extreme eigenvalues come from `L_M^-1 K L_M^-T`, whose rounding error is
/// absolute, `eps lambda_max`; those below from the inverse problem with `K + sigma M`
/// (`sigma` twice the most negative eigenvalue, or a floor above rounding), whose error is
/// relative to the lowest instead, when it can be factored and agrees with the direct
/// eigenvalues within their rounding (else the direct modes stay). Each mode's `axial_fraction` counts
/// the coordinates `0, 3, 6, ...`, the axial ones of the elastic coordinates alone (not of a
/// free hub's `[theta, q]`, for which [`Linearization::modes`](crate::modal::Linearization::modes)
/// knows the offset).
pub fn generalized_modes(k: &DMatrix<f64>, m: &DMatrix<f64>) -> Result<Vec<Mode>, Error> {
    if k.is_empty() {
        return Err(Error::InvalidInput {
            field: "k",
            reason: "is empty: a system without coordinates has no modes".into(),
        });
    }
    if !k.is_square() || k.shape() != m.shape() {
        return Err(Error::InvalidInput {
            field: "k",
            reason: format!(
                "K is {:?} and M is {:?}; both must be square and of one size",
                k.shape(),
                m.shape()
            ),
        });
    }
    // A non-finite entry would keep the eigenvalue iteration from converging.
    for (field, a) in [("k", k), ("m", m)] {
        if let Some(v) = a.iter().find(|v| !v.is_finite()) {
            return Err(Error::InvalidInput {
                field,
                reason: format!("has a non-finite entry {v}"),
            });
        }
    }
    let chol = m.clone().cholesky().ok_or(Error::Singular {
        what: "mass matrix (not positive definite)",
        t: 0.0,
        stats: Default::default(),
    })?;
    // L^-1 by triangular solves: `try_inverse` goes through the determinant for sizes up to
    // 4, which underflows for a tiny mass (a diagonal of 1e-110 gives 1e-330).
    let size = k.nrows();
    let linv = chol
        .l()
        .solve_lower_triangular(&DMatrix::identity(size, size))
        .ok_or(Error::Singular {
            what: "mass matrix (a zero pivot of its Cholesky factor)",
            t: 0.0,
            stats: Default::default(),
        })?;
    let k_sym = (k + k.transpose()) * 0.5;
    let mut c = &linv * &k_sym * linv.transpose();
    c = (&c + c.transpose()) * 0.5;
    let eig = c.symmetric_eigen();
    // `(lambda, x)` with `x^T M x = 1`.
    let mut pairs: Vec<(f64, DVector<f64>)> = (0..size)
        .map(|i| {
            let x = linv.transpose() * eig.eigenvectors.column(i);
            (eig.eigenvalues[i], x)
        })
        .collect();
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
    // The symmetric eigensolver's error is absolute, rounding of the largest eigenvalue
    // (`eps lambda_max`): the lowest modes of a fine mesh or of a stiff structure on a soft
    // support, whose `lambda` is 1e-10 of the largest, lose digits in proportion (a stiff
    // hub-mounted arm's pendulum mode, `tests/loaded_modes.rs`, is checked to 1e-9). The
    // inverse problem `M x = (K + sigma M) x / (lambda + sigma)` has the opposite grading.
    // The shift makes `K + sigma M` positive definite with room above rounding: twice the
    // most negative eigenvalue (a divergent linearisation), or up to a floor of
    // `64 n eps |lambda|_max`. Below the geometric mean of the shifted extremes, moved down
    // into a gap of the spectrum (so that a cluster is not split between two unrelated
    // bases), the inverse problem's pairs are taken, provided their eigenvalues agree with
    // the direct ones within the direct path's rounding; else the direct pairs stay.
    let (lo, hi) = (pairs[0].0, pairs[size - 1].0);
    let rounding = 64.0 * size as f64 * f64::EPSILON;
    let sigma = (-2.0 * lo)
        .max(rounding * lo.abs().max(hi.abs()) - lo)
        .max(0.0);
    let split = (lo + sigma).sqrt() * (hi + sigma).sqrt();
    if let Some(low) = inverted_pairs(&(&k_sym + m * sigma), m, split) {
        let agree = low
            .iter()
            .zip(&pairs)
            .all(|(a, b)| (a.0 - sigma - b.0).abs() <= rounding * (hi + sigma));
        if agree {
            let mut take = low.len();
            while take > 0 && take < size && pairs[take].0 + sigma < (1.0 + 1e-3) * low[take - 1].0
            {
                take -= 1;
            }
            let above = pairs.split_off(take);
            pairs = low
                .into_iter()
                .take(take)
                .map(|(l, x)| (l - sigma, x))
                .chain(above)
                .collect();
        }
    }
    let mut modes: Vec<Mode> = pairs
        .into_iter()
        .map(|(lambda, x)| {
            let mx = m * &x;
            let total = x.dot(&mx);
            let axial: f64 = (0..size).step_by(3).map(|j| x[j] * mx[j]).sum();
            Mode {
                frequency: lambda.signum() * lambda.abs().sqrt(),
                axial_fraction: axial / total,
                shape: x,
            }
        })
        .collect();
    modes.sort_by(|a, b| a.frequency.total_cmp(&b.frequency));
    Ok(modes)
}

/// The eigenpairs `(lambda, x)` of `K x = lambda M x` with `lambda < below`, `x^T M x = 1`,
/// sorted by `lambda`, from the inverse problem `L_K^-1 M L_K^-T y = (1 / lambda) y`
/// (`K = L_K L_K^T`): the lowest `lambda` to the rounding of the largest `1 / lambda`. `None`
/// when `K` is not positive definite or the inverse problem is not finite.
fn inverted_pairs(
    k: &DMatrix<f64>,
    m: &DMatrix<f64>,
    below: f64,
) -> Option<Vec<(f64, DVector<f64>)>> {
    let size = k.nrows();
    let l = k.clone().cholesky()?.l();
    let linv = l.solve_lower_triangular(&DMatrix::identity(size, size))?;
    let mut c = &linv * m * linv.transpose();
    c = (&c + c.transpose()) * 0.5;
    if !c.iter().all(|v| v.is_finite()) {
        return None;
    }
    let eig = c.symmetric_eigen();
    let mut pairs: Vec<(f64, DVector<f64>)> = (0..size)
        .filter(|&i| eig.eigenvalues[i] * below > 1.0)
        .map(|i| {
            let nu = eig.eigenvalues[i];
            // `x^T M x = y^T C y = nu` for the unit `y`.
            let x = linv.transpose() * eig.eigenvectors.column(i) / nu.sqrt();
            (1.0 / nu, x)
        })
        .collect();
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
    Some(pairs)
}

/// The first `count` bending (transverse-dominated) frequencies and the first axial frequency.
pub fn bending_and_axial(modes: &[Mode], count: usize) -> (Vec<f64>, Option<f64>) {
    let bending = modes
        .iter()
        .filter(|m| m.axial_fraction < 0.5)
        .take(count)
        .map(|m| m.frequency)
        .collect();
    let axial = modes
        .iter()
        .find(|m| m.axial_fraction >= 0.5)
        .map(|m| m.frequency);
    (bending, axial)
}
