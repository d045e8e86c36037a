//! The quadratic eigenproblem `(lambda^2 M + lambda G + K) x = 0` of a linearised rotating
//! beam: `M` symmetric positive definite, `K` symmetric but for the circulatory part of a
//! follower load, `G` the Coriolis (skew) plus any damping (symmetric) matrix.
//!
//! How it is solved. The state-space matrix of `M x'' + G x' + K x = 0` in physical
//! coordinates has norm `||M^-1 K||`, the square of the highest frequency (1e12 (rad/s)^2 for a
//! 16-element Timoshenko blade), so a general eigensolver would lose the lowest frequencies'
//! digits to it. Instead:
//!
//! 1. The symmetric problem `K_s phi = mu M phi` (no Coriolis, `K_s = (K + K^T) / 2`) gives
//!    `M`-orthonormal modes `Phi` (to rounding) and signed squares `mu_i` (the lowest from
//!    the inverse problem, so that rounding of the largest does not swamp them: see
//!    [`generalized_modes`](crate::numeric::modal::generalized_modes)); in the coordinates `x = Phi eta`
//!    the problem reads `eta'' + Phi^T G Phi eta' + (diag(mu) + Phi^T K_c Phi) eta = 0`, with
//!    `K_c = (K - K^T) / 2` the circulatory part (zero but for a follower load).
//! 2. With `s_i = sqrt(|mu_i|)` and the state `(p, r) = (diag(s) eta, eta')`,
//!    `A = [[0, diag(s)], [-diag(mu / s) - Phi^T K_c Phi diag(1 / s), -Phi^T G Phi]]` has norm
//!    of the highest *frequency*, not its square: the lowest frequencies keep their digits.
//! 3. Undamped, conservative and stable (`G` skew, `K_c = 0` to rounding, every `mu_i > 0`), `A` is
//!    skew-symmetric: `i A` is Hermitian, and its eigenvalues are the frequencies, real by
//!    construction, with orthonormal eigenvectors (nalgebra's Hermitian eigensolver). Otherwise
//!    (damping, a follower load, or a divergent linearisation such as model 1 beyond its first
//!    bending frequency) the eigenvalues of the
//!    real `A` come from the Francis QR iteration of [`crate::solvers`] and each wanted
//!    eigenvector from inverse iteration on `A - lambda I`.

use nalgebra::{Complex, DMatrix, DVector};

use super::{Mode, ModeKind};
use crate::error::Error;
use crate::numeric::modal::generalized_modes;

/// An eigenvalue and its eigenvector of the state-space matrix.
type Eigenpair = (Complex<f64>, DVector<Complex<f64>>);

/// Relative size below which an imaginary part counts as zero (a non-oscillating mode).
const REAL_TOLERANCE: f64 = 1e-9;

/// The modes of `M x'' + G x' + K x = 0`, one per degree of freedom (a conjugate pair of
/// eigenvalues is one mode), in the [`mode order`](super::ModeKind#the-order-of-the-modes);
/// `axial` marks the axial coordinates, for each mode's [`Mode::axial_fraction`].
pub fn quadratic_modes(
    m: &DMatrix<f64>,
    g: &DMatrix<f64>,
    k: &DMatrix<f64>,
    axial: impl Fn(usize) -> bool,
) -> Result<Vec<Mode>, Error> {
    let n = m.nrows();
    if g.shape() != (n, n) {
        return Err(Error::InvalidInput {
            field: "g",
            reason: format!("is {:?}; M is {:?}", g.shape(), m.shape()),
        });
    }
    if let Some(v) = g.iter().find(|v| !v.is_finite()) {
        return Err(Error::InvalidInput {
            field: "g",
            reason: format!("has a non-finite entry {v}"),
        });
    }
    // Validates `K` and `M` (shapes, finiteness, `M` positive definite).
    let southwell = generalized_modes(k, m)?;
    // `generalized_modes` took the symmetric part of `K`; the circulatory rest enters `A`,
    // unless it is rounding (a follower load's is some 1e-5 of `K` on the benchmark beam).
    let circulatory = (k - k.transpose()) * 0.5;
    let conservative = circulatory.amax() <= 4.0 * f64::EPSILON * k.amax();
    let phi = DMatrix::from_columns(
        &southwell
            .iter()
            .map(|s| s.shape.clone())
            .collect::<Vec<_>>(),
    );
    let mu: Vec<f64> = southwell
        .iter()
        .map(|s| s.frequency.signum() * s.frequency * s.frequency)
        .collect();
    let g_modal = phi.transpose() * g * &phi;
    let c_modal = if conservative {
        DMatrix::zeros(n, n)
    } else {
        phi.transpose() * &circulatory * &phi
    };
    let top = mu.iter().fold(0.0f64, |a, v| a.max(v.abs())).sqrt();
    // A zero `mu` (a rigid or neutrally stable coordinate) keeps a small positive scale.
    let floor = (1e-12 * top).max(f64::MIN_POSITIVE);
    let s: Vec<f64> = mu.iter().map(|v| v.abs().sqrt().max(floor)).collect();
    let mut a = DMatrix::zeros(2 * n, 2 * n);
    for i in 0..n {
        a[(i, n + i)] = s[i];
        a[(n + i, i)] = -mu[i] / s[i];
        for j in 0..n {
            a[(n + i, n + j)] = -g_modal[(i, j)];
            if !conservative {
                a[(n + i, j)] -= c_modal[(i, j)] / s[j];
            }
        }
    }
    let g_norm = g_modal.iter().fold(0.0f64, |acc, v| acc.max(v.abs()));
    let skew = (&g_modal + g_modal.transpose()).amax() <= 1e-12 * g_norm.max(f64::MIN_POSITIVE);
    // `A` is skew only where every scale is `sqrt(mu)`: a floored one (a mode 12 decades
    // below the fastest) leaves `A[n + i][i] = -mu / s != -s`, which the Hermitian solver,
    // reading one triangle, would take for `-s` (a frequency of `mu / s`, not `sqrt(mu)`).
    let floored = mu.iter().any(|v| v.abs().sqrt() < floor);
    let pairs = if skew && conservative && !floored && mu.iter().all(|&v| v > 0.0) {
        hermitian_pairs(&a, n)
    } else {
        general_pairs(&a, n, &s)?
    };
    let (phi, mass) = (complex(&phi), complex(m));
    let mut modes: Vec<Mode> = pairs
        .into_iter()
        .map(|(lambda, v)| {
            // Back to physical coordinates: eta = p / s, x = Phi eta.
            let eta = DVector::from_fn(n, |i, _| v[i] / s[i]);
            mode_from(lambda, normalized(&phi * eta, &mass), &mass, &axial)
        })
        .collect();
    modes.sort_by(|a, b| {
        let ((ka, va), (kb, vb)) = (order_key(a), order_key(b));
        ka.cmp(&kb).then(va.total_cmp(&vb))
    });
    Ok(modes)
}

/// Where a mode comes in the [`mode order`](super::ModeKind#the-order-of-the-modes): its
/// kind's rank, then its frequency (for a divergent mode `-lambda`, the fastest growth
/// first) or, for an overdamped one, its decay rate `-Re lambda`, the slowest first.
fn order_key(mode: &Mode) -> (u8, f64) {
    match mode.kind {
        ModeKind::Divergent => (0, mode.frequency),
        ModeKind::Neutral => (1, 0.0),
        ModeKind::Oscillating => (2, mode.frequency),
        ModeKind::Overdamped => (3, -mode.eigenvalue.re),
    }
}

/// Eigenpairs of a skew-symmetric `a` with eigenvalues `i omega`, `omega > 0`, from the
/// Hermitian `i a` (its eigenvalue `-omega` has the eigenvector of `a`'s `i omega`).
fn hermitian_pairs(a: &DMatrix<f64>, n: usize) -> Vec<Eigenpair> {
    let h = a.map(|v| Complex::new(0.0, v));
    let eig = h.symmetric_eigen();
    let mut order: Vec<usize> = (0..2 * n).collect();
    order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    // The n most negative eigenvalues of i a are -omega for the n positive frequencies.
    order
        .into_iter()
        .take(n)
        .map(|i| {
            let omega = -eig.eigenvalues[i];
            (
                Complex::new(0.0, omega),
                eig.eigenvectors.column(i).into_owned(),
            )
        })
        .collect()
}

/// Eigenpairs of a general real `a`: one eigenvalue of each conjugate pair (imaginary part
/// positive), and the real eigenvalues paired by mode, the larger real part kept: `n` in all.
/// `s` are the scales of the state's first half (`p = diag(s) eta`).
fn general_pairs(a: &DMatrix<f64>, n: usize, s: &[f64]) -> Result<Vec<Eigenpair>, Error> {
    let mut work = a.as_slice().to_vec();
    let mut scratch = vec![0.0; 4 * n];
    let mut values = Vec::with_capacity(2 * n);
    if !crate::solvers::eigen_values(&mut work, 2 * n, &mut scratch, &mut values) {
        return Err(Error::InvalidInput {
            field: "linearisation",
            reason: "the QR iteration for the eigenvalues of the linearised beam did not \
                     converge"
                .into(),
        });
    }
    let scale = values.iter().fold(0.0f64, |acc, v| acc.max(v.norm()));
    // Real within its own size (as `mode_from` judges), or within the rounding of the largest
    // root: a tolerance relative to the largest root alone made slow vibrations beside fast
    // overdamped roots (stiffness-proportional damping on a fine mesh) real.
    let real =
        |v: &Complex<f64>| v.im.abs() <= REAL_TOLERANCE * v.norm() + 64.0 * f64::EPSILON * scale;
    let mut chosen: Vec<Eigenpair> = Vec::with_capacity(n);
    for &lambda in values.iter().filter(|v| v.im > 0.0 && !real(v)) {
        let v = inverse_iteration(a, lambda, scale, &chosen)?;
        chosen.push((lambda, v));
    }
    let mut reals: Vec<f64> = values.iter().filter(|v| real(v)).map(|v| v.re).collect();
    // Undamped divergence gives +-sigma, an overdamped mode two negative roots: either way the
    // pair's larger real part is the one that governs the response. The two roots of a mode
    // share its shape (exactly without Coriolis coupling), so each root, the largest first,
    // is paired with the remaining one whose shape `eta = p / s` is the most parallel to its
    // own; pairing by size instead reported an overdamped mode's fast root where a divergent
    // mode's negative root lay between its two.
    reals.sort_by(|x, y| y.total_cmp(x));
    let mut real_pairs: Vec<Eigenpair> = Vec::with_capacity(reals.len());
    for &re in &reals {
        let lambda = Complex::new(re, 0.0);
        let v = inverse_iteration(a, lambda, scale, &real_pairs)?;
        real_pairs.push((lambda, v));
    }
    let shapes: Vec<DVector<Complex<f64>>> = real_pairs
        .iter()
        .map(|(_, v)| DVector::from_fn(n, |i, _| v[i] / s[i]))
        .collect();
    let mut taken = vec![false; real_pairs.len()];
    for i in 0..real_pairs.len() {
        if taken[i] {
            continue;
        }
        taken[i] = true;
        let partner = (i + 1..real_pairs.len())
            .filter(|&j| !taken[j])
            .max_by(|&j, &k| {
                correlation(&shapes[i], &shapes[j]).total_cmp(&correlation(&shapes[i], &shapes[k]))
            });
        if let Some(j) = partner {
            taken[j] = true;
        }
        chosen.push(real_pairs[i].clone());
    }
    chosen.truncate(n);
    Ok(chosen)
}

/// The modal assurance criterion `|x^H y|^2 / (|x|^2 |y|^2)` of two shapes.
fn correlation(x: &DVector<Complex<f64>>, y: &DVector<Complex<f64>>) -> f64 {
    let (xx, yy) = (x.norm_squared(), y.norm_squared());
    if xx == 0.0 || yy == 0.0 {
        return 0.0;
    }
    x.dotc(y).norm_sqr() / (xx * yy)
}

/// The eigenvector of `a` for the eigenvalue `lambda`, by inverse iteration on
/// `a - (lambda + delta) I` until the direction settles, `delta` a rounding-size offset that
/// keeps the matrix invertible: relative to `lambda` itself, not to the largest root `scale`
/// (an offset of `1e-10 scale` was as large as the gaps between the slow roots of a spectrum
/// spanning ten decades, and left their vectors mixed). The vectors of `found` whose
/// eigenvalues equal `lambda` to rounding are projected out at each step, so that a repeated
/// eigenvalue gets independent vectors of its eigenspace (from one start vector and one
/// shift, each copy converged to the same one).
fn inverse_iteration(
    a: &DMatrix<f64>,
    lambda: Complex<f64>,
    scale: f64,
    found: &[Eigenpair],
) -> Result<DVector<Complex<f64>>, Error> {
    const MAX_ITERATIONS: usize = 10;
    let size = a.nrows();
    let floor = 16.0 * f64::EPSILON * if scale > 0.0 { scale } else { 1.0 };
    let shift = lambda + Complex::new(1e-10 * lambda.norm() + floor, 0.0);
    // Equal to rounding: a wider tolerance would take a distinct eigenvalue's vector, not in
    // this one's eigenspace, for a twin, and projecting it out would mix the vector.
    let same = 64.0 * floor;
    let twins: Vec<&DVector<Complex<f64>>> = found
        .iter()
        .filter(|(mu, _)| (mu - lambda).norm() <= same)
        .map(|(_, v)| v)
        .collect();
    let mut shifted = a.map(|v| Complex::new(v, 0.0));
    for i in 0..size {
        shifted[(i, i)] -= shift;
    }
    let lu = shifted.lu();
    let singular = || Error::Singular {
        what: "shifted state matrix of the linearised beam",
        t: 0.0,
        stats: Default::default(),
    };
    let mut v = DVector::from_fn(size, |i, _| Complex::new(1.0 + (i as f64).sin(), 0.0));
    for _ in 0..MAX_ITERATIONS {
        let mut next = lu.solve(&v).ok_or_else(singular)?;
        for u in &twins {
            let along = u.dotc(&next);
            next -= *u * along;
        }
        let norm = next.norm();
        if !(norm > 0.0 && norm.is_finite()) {
            return Err(singular());
        }
        next /= Complex::new(norm, 0.0);
        // Settled when the new vector is the old one, up to a phase, to rounding.
        let along = v.dotc(&next);
        let settled = along.norm() > 0.0 && {
            let phase = along / Complex::new(along.norm() * v.norm(), 0.0);
            (&next - &v * phase).norm() <= 1e-13
        };
        v = next;
        if settled {
            break;
        }
    }
    Ok(v)
}

/// `a` as a complex matrix.
fn complex(a: &DMatrix<f64>) -> DMatrix<Complex<f64>> {
    a.map(|v| Complex::new(v, 0.0))
}

/// `x` scaled to `x^H M x = 1`, its largest entry real and positive.
fn normalized(mut x: DVector<Complex<f64>>, m: &DMatrix<Complex<f64>>) -> DVector<Complex<f64>> {
    let energy = x.dotc(&(m * &x)).re;
    let big = x
        .iter()
        .copied()
        .max_by(|a, b| a.norm().total_cmp(&b.norm()))
        .unwrap_or(Complex::new(1.0, 0.0));
    let phase = if big.norm() > 0.0 {
        big.conj() / big.norm()
    } else {
        Complex::new(1.0, 0.0)
    };
    x *= phase / Complex::new(energy.max(f64::MIN_POSITIVE).sqrt(), 0.0);
    x
}

/// A [`Mode`] from its eigenvalue and `M`-normalized shape.
fn mode_from(
    lambda: Complex<f64>,
    shape: DVector<Complex<f64>>,
    m: &DMatrix<Complex<f64>>,
    axial: &impl Fn(usize) -> bool,
) -> Mode {
    // The kinetic energy of the axial coordinates' own block of `M` against that of the rest's
    // block: both non-negative (principal blocks of a positive definite `M`), so the fraction
    // lies in [0, 1] also where `M` couples the groups (the hub angle's row), where the
    // axial rows of `x^H M x` counted the coupling and could leave that range.
    let (mut own, mut rest) = (0.0, 0.0);
    for j in 0..shape.len() {
        for k in 0..shape.len() {
            if axial(j) == axial(k) {
                let e = (shape[j].conj() * m[(j, k)] * shape[k]).re;
                if axial(j) {
                    own += e;
                } else {
                    rest += e;
                }
            }
        }
    }
    let total: f64 = own + rest;
    let axial_energy = if total > 0.0 { own / total } else { 0.0 };
    let oscillating = lambda.im > REAL_TOLERANCE * lambda.norm();
    let (kind, frequency) = if oscillating {
        (ModeKind::Oscillating, lambda.im)
    } else if lambda.re > 0.0 {
        (ModeKind::Divergent, -lambda.re)
    } else if lambda.re < 0.0 {
        (ModeKind::Overdamped, 0.0)
    } else {
        (ModeKind::Neutral, 0.0)
    };
    Mode {
        eigenvalue: lambda,
        frequency,
        kind,
        axial_fraction: axial_energy,
        shape,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// A mode more than twelve decades below the fastest, whose scale in the first-order form
    /// is floored: its frequency is still `sqrt(k)` (the Hermitian solver, which reads one
    /// triangle of a matrix no longer skew, gave `k / 1e-12`, a tenth of it here).
    #[test]
    fn a_mode_far_below_the_fastest_keeps_its_frequency() {
        let m = DMatrix::identity(2, 2);
        let g = DMatrix::zeros(2, 2);
        let k = DMatrix::from_diagonal(&DVector::from_vec(vec![1e-26, 1.0]));
        let modes = quadratic_modes(&m, &g, &k, |_| false).unwrap();
        assert_eq!(modes[0].kind, ModeKind::Oscillating);
        assert_relative_eq!(modes[0].frequency, 1e-13, max_relative = 1e-9);
        assert_relative_eq!(modes[1].frequency, 1.0, max_relative = 1e-12);
    }

    /// A coordinate without stiffness or damping has a zero root: a neutral mode, frequency and
    /// damping ratio 0 (it was reported as overdamped, whose damping ratio is 1).
    #[test]
    fn a_zero_root_is_a_neutral_mode() {
        let m = DMatrix::identity(2, 2);
        let g = DMatrix::zeros(2, 2);
        let k = DMatrix::from_diagonal(&DVector::from_vec(vec![0.0, 4.0]));
        let modes = quadratic_modes(&m, &g, &k, |_| false).unwrap();
        let neutral: Vec<&Mode> = modes
            .iter()
            .filter(|mode| mode.kind == ModeKind::Neutral)
            .collect();
        assert_eq!(neutral.len(), 1, "{modes:?}");
        assert_eq!(
            (neutral[0].frequency, neutral[0].damping_ratio()),
            (0.0, 0.0)
        );
        assert!(neutral[0].shape[0].norm() > 0.99, "{:?}", neutral[0].shape);
        let other = modes.iter().find(|mode| mode.kind == ModeKind::Oscillating);
        assert_relative_eq!(other.unwrap().frequency, 2.0, max_relative = 1e-12);
    }

    /// A slow vibration (0.01 rad/s) beside a coordinate so heavily damped that its fast root
    /// is -1e8: the vibration is still one, its frequency that of `l^2 + 2 z w l + w^2 = 0`.
    #[test]
    fn a_slow_vibration_beside_a_fast_overdamped_root_stays_one() {
        let m = DMatrix::identity(2, 2);
        let (w, z) = (0.01, 0.05);
        let g = DMatrix::from_diagonal(&DVector::from_vec(vec![1e8, 2.0 * z * w]));
        let k = DMatrix::from_diagonal(&DVector::from_vec(vec![1.0, w * w]));
        let modes = quadratic_modes(&m, &g, &k, |_| false).unwrap();
        let slow = modes
            .iter()
            .find(|mode| mode.kind == ModeKind::Oscillating)
            .expect("the slow vibration");
        assert_relative_eq!(
            slow.frequency,
            w * (1.0 - z * z).sqrt(),
            max_relative = 1e-6
        );
        // Each shape is its own: the slow vibration satisfies its equation, the overdamped
        // mode (roots -1e-8 and -1e8 of the first coordinate) is the first coordinate.
        let residual = |mode: &Mode| {
            let l = mode.eigenvalue;
            let [m, g, k] = [&m, &g, &k].map(complex);
            ((m * (l * l) + g * l + k) * &mode.shape).norm()
        };
        assert!(residual(slow) < 1e-9, "residual {:e}", residual(slow));
        assert!(slow.shape[0].norm() < 1e-9, "{}", slow.shape);
        let overdamped = modes
            .iter()
            .find(|mode| mode.kind == ModeKind::Overdamped)
            .expect("the overdamped mode");
        assert!(overdamped.shape[1].norm() < 1e-9, "{}", overdamped.shape);
        assert_relative_eq!(overdamped.eigenvalue.re, -1e-8, max_relative = 1e-6);
    }

    /// A divergent (`x'' = 4 x`), a damped (`x'' + 0.5 x' + x = 0`) and an overdamped
    /// (`x'' + 50 x' + 100 x = 0`, roots `-25 +- sqrt(525)`) coordinate: the modes come
    /// divergent, vibration, overdamped. By frequency alone the overdamped mode's zero put
    /// it before the vibration, as stiffness-proportional damping does to every mode above
    /// `2 / b` rad/s.
    #[test]
    fn overdamped_modes_come_after_the_vibrations() {
        let m = DMatrix::identity(3, 3);
        let g = DMatrix::from_diagonal(&DVector::from_vec(vec![0.0, 0.5, 50.0]));
        let k = DMatrix::from_diagonal(&DVector::from_vec(vec![-4.0, 1.0, 100.0]));
        let modes = quadratic_modes(&m, &g, &k, |_| false).unwrap();
        let kinds: Vec<ModeKind> = modes.iter().map(|mode| mode.kind).collect();
        assert_eq!(
            kinds,
            [
                ModeKind::Divergent,
                ModeKind::Oscillating,
                ModeKind::Overdamped
            ]
        );
        assert_relative_eq!(modes[0].eigenvalue.re, 2.0, max_relative = 1e-12);
        assert_relative_eq!(
            modes[1].frequency,
            (1.0f64 - 0.0625).sqrt(),
            max_relative = 1e-12
        );
        assert_relative_eq!(
            modes[2].eigenvalue.re,
            -25.0 + 525.0f64.sqrt(),
            max_relative = 1e-10
        );
    }

    /// A mass that couples the axial coordinate (the first) with the other, as the hub
    /// angle's row does: `M = [[2, 0.9], [0.9, 1]]`, `K = [[1, 2], [2, 10]]`. The axial
    /// fractions are those of the blocks, `2 x_0^2 / (2 x_0^2 + x_1^2)` over the shapes of
    /// `K x = mu M x` (SciPy's `eigh`: 0.98502720477 and 0.23665189038); the axial rows of
    /// `x^H M x` gave 1.074 and -0.074, outside [0, 1].
    #[test]
    fn the_axial_fraction_is_a_fraction_under_a_coupling_mass() {
        let m = DMatrix::from_row_slice(2, 2, &[2.0, 0.9, 0.9, 1.0]);
        let k = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 10.0]);
        let modes = quadratic_modes(&m, &DMatrix::zeros(2, 2), &k, |j| j == 0).unwrap();
        let fractions: Vec<f64> = modes.iter().map(|mode| mode.axial_fraction).collect();
        assert_relative_eq!(fractions[0], 0.98502720477, max_relative = 1e-9);
        assert_relative_eq!(fractions[1], 0.23665189038, max_relative = 1e-9);
    }

    /// Two identical coordinates: each eigenvalue is double, and the two modes must span its
    /// eigenspace. Every copy of an eigenvalue converged to one vector (the same start and
    /// shift), so a damped pair came out twice with one shape, and the overdamped pair's
    /// shapes, identical, joined -1 with -1 and reported the fast root -100 for a mode.
    #[test]
    fn a_repeated_eigenvalue_gets_independent_shapes() {
        let m = DMatrix::identity(2, 2);
        let mac = |x: &DVector<Complex<f64>>, y: &DVector<Complex<f64>>| correlation(x, y);
        let damped = quadratic_modes(&m, &(&m * 0.1), &m, |_| false).unwrap();
        for mode in &damped {
            assert_relative_eq!(mode.eigenvalue.re, -0.05, max_relative = 1e-12);
        }
        assert!(mac(&damped[0].shape, &damped[1].shape) < 1e-12);
        let overdamped = quadratic_modes(&m, &(&m * 101.0), &(&m * 100.0), |_| false).unwrap();
        for mode in &overdamped {
            assert_eq!(mode.kind, ModeKind::Overdamped);
            assert_relative_eq!(mode.eigenvalue.re, -1.0, max_relative = 1e-12);
        }
        assert!(mac(&overdamped[0].shape, &overdamped[1].shape) < 1e-12);
    }

    /// An overdamped coordinate (roots -100 and -1) beside a divergent one (10 and -12): each
    /// mode is reported by its own governing root, -1 and 10. Pairing the real roots by size
    /// gave -12 for the overdamped mode, the divergent mode's negative root.
    #[test]
    fn real_roots_are_paired_by_mode() {
        let m = DMatrix::identity(2, 2);
        let g = DMatrix::from_diagonal(&DVector::from_vec(vec![101.0, 2.0]));
        let k = DMatrix::from_diagonal(&DVector::from_vec(vec![100.0, -120.0]));
        let modes = quadratic_modes(&m, &g, &k, |_| false).unwrap();
        let mut roots: Vec<(f64, usize)> = modes
            .iter()
            .map(|mode| {
                let dominant = if mode.shape[0].norm() > mode.shape[1].norm() {
                    0
                } else {
                    1
                };
                (mode.eigenvalue.re, dominant)
            })
            .collect();
        roots.sort_by(|a, b| a.0.total_cmp(&b.0));
        assert_relative_eq!(roots[0].0, -1.0, max_relative = 1e-9);
        assert_eq!(roots[0].1, 0, "the overdamped coordinate's mode");
        assert_relative_eq!(roots[1].0, 10.0, max_relative = 1e-9);
        assert_eq!(roots[1].1, 1, "the divergent coordinate's mode");
    }

    /// Two coordinates spinning at rate `w` in a frame: `x'' - 2 w y' + (k1 - w^2) x = 0`,
    /// `y'' + 2 w x' + (k2 - w^2) y = 0` (a point mass on orthotropic springs in a rotating
    /// frame), whose characteristic polynomial is
    /// `lambda^4 + (k1 + k2 + 2 w^2) lambda^2 + (k1 - w^2)(k2 - w^2) = 0`.
    fn spinning_mass(k1: f64, k2: f64, w: f64) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
        let m = DMatrix::identity(2, 2);
        let g = DMatrix::from_row_slice(2, 2, &[0.0, -2.0 * w, 2.0 * w, 0.0]);
        let k = DMatrix::from_row_slice(2, 2, &[k1 - w * w, 0.0, 0.0, k2 - w * w]);
        (m, g, k)
    }

    /// The roots `omega^2` of the characteristic polynomial in `-lambda^2`.
    fn closed_form(k1: f64, k2: f64, w: f64) -> [f64; 2] {
        let b = k1 + k2 + 2.0 * w * w;
        let c = (k1 - w * w) * (k2 - w * w);
        let d = (b * b - 4.0 * c).sqrt();
        [(b - d) / 2.0, (b + d) / 2.0]
    }

    #[test]
    fn gyroscopic_frequencies_are_the_closed_form_roots() {
        for (k1, k2, w) in [(4.0, 9.0, 0.5), (1.0, 100.0, 0.9), (4.0, 9.0, 0.0)] {
            let (m, g, k) = spinning_mass(k1, k2, w);
            let modes = quadratic_modes(&m, &g, &k, |j| j == 0).unwrap();
            let exact = closed_form(k1, k2, w);
            for (mode, w2) in modes.iter().zip(exact) {
                assert_eq!(mode.kind, ModeKind::Oscillating);
                assert_relative_eq!(mode.frequency, w2.sqrt(), max_relative = 1e-13);
                // The shape solves the quadratic problem.
                let l = mode.eigenvalue;
                let q = |a: &DMatrix<f64>, s: Complex<f64>| a.map(|v| Complex::new(v, 0.0) * s);
                let r = (q(&m, l * l) + q(&g, l) + q(&k, Complex::new(1.0, 0.0))) * &mode.shape;
                assert!(r.norm() < 1e-12 * k1.max(k2), "{}", r.norm());
            }
        }
    }

    /// Between the two spring rates the undamped spinning mass diverges (`c < 0`): one real
    /// pair `+-sigma`, reported as a divergent mode with the growth rate as its eigenvalue.
    #[test]
    fn a_divergent_linearisation_is_reported_as_such() {
        let (k1, k2, w) = (1.0, 9.0, 2.0);
        let (m, g, k) = spinning_mass(k1, k2, w);
        let modes = quadratic_modes(&m, &g, &k, |j| j == 0).unwrap();
        let [w2_low, w2_high] = closed_form(k1, k2, w);
        assert!(w2_low < 0.0);
        let divergent = modes
            .iter()
            .find(|m| m.kind == ModeKind::Divergent)
            .unwrap();
        assert_relative_eq!(
            divergent.eigenvalue.re,
            (-w2_low).sqrt(),
            max_relative = 1e-10
        );
        let oscillating = modes
            .iter()
            .find(|m| m.kind == ModeKind::Oscillating)
            .unwrap();
        assert_relative_eq!(oscillating.frequency, w2_high.sqrt(), max_relative = 1e-10);
    }

    /// A damped oscillator `x'' + 2 zeta w0 x' + w0^2 x = 0`: eigenvalue
    /// `-zeta w0 + i w0 sqrt(1 - zeta^2)`.
    #[test]
    fn damping_gives_the_damped_frequency_and_decay() {
        let (w0, zeta) = (3.0, 0.1);
        let m = DMatrix::identity(1, 1);
        let g = DMatrix::from_element(1, 1, 2.0 * zeta * w0);
        let k = DMatrix::from_element(1, 1, w0 * w0);
        let modes = quadratic_modes(&m, &g, &k, |_| false).unwrap();
        assert_relative_eq!(modes[0].eigenvalue.re, -zeta * w0, max_relative = 1e-12);
        assert_relative_eq!(
            modes[0].frequency,
            w0 * (1.0 - zeta * zeta).sqrt(),
            max_relative = 1e-12
        );
        assert_relative_eq!(modes[0].damping_ratio(), zeta, max_relative = 1e-12);
    }

    /// Two springs `k1`, `k2` with a circulatory coupling `p` (a follower force's kind):
    /// `K = [[k1, p], [-p, k2]]`, `lambda^4 + (k1 + k2) lambda^2 + k1 k2 + p^2 = 0`. Below
    /// `2 p = |k1 - k2|` the two vibrations are undamped; above, they merge into a pair that
    /// grows and a pair that decays (flutter), `lambda^2 = (-(k1 + k2) +- i sqrt(4 p^2 -
    /// (k1 - k2)^2)) / 2`.
    #[test]
    fn a_circulatory_stiffness_flutters_past_the_merging_of_two_frequencies() {
        let (k1, k2) = (4.0, 9.0);
        let m = DMatrix::identity(2, 2);
        let g = DMatrix::zeros(2, 2);
        let k = |p: f64| DMatrix::from_row_slice(2, 2, &[k1, p, -p, k2]);
        // Below the threshold 2.5: frequencies sqrt(5) and sqrt(8), no growth.
        let modes = quadratic_modes(&m, &g, &k(2.0), |_| false).unwrap();
        for (mode, w2) in modes.iter().zip([5.0f64, 8.0]) {
            assert_eq!(mode.kind, ModeKind::Oscillating);
            assert_relative_eq!(mode.frequency, w2.sqrt(), max_relative = 1e-12);
            assert!(mode.eigenvalue.re.abs() < 1e-12, "{}", mode.eigenvalue);
        }
        // Above it: lambda = +-sqrt(lambda^2), one root of the pair with Re > 0.
        let p = 3.0;
        let disc = (4.0 * p * p - (k1 - k2) * (k1 - k2)).sqrt();
        let root = Complex::new(-(k1 + k2) / 2.0, disc / 2.0).sqrt();
        let modes = quadratic_modes(&m, &g, &k(p), |_| false).unwrap();
        let growing = modes
            .iter()
            .find(|mode| mode.eigenvalue.re > 0.0)
            .expect("a growing mode");
        assert!(root.re > 0.0 && root.im > 0.0);
        assert_relative_eq!(growing.eigenvalue.re, root.re, max_relative = 1e-10);
        assert_relative_eq!(growing.eigenvalue.im, root.im, max_relative = 1e-10);
        assert!(growing.damping_ratio() < 0.0);
        let decaying = modes.iter().find(|mode| mode.eigenvalue.re < 0.0).unwrap();
        assert_relative_eq!(decaying.eigenvalue.re, -root.re, max_relative = 1e-10);
        // Each shape solves the quadratic problem with the non-symmetric `K`.
        for mode in &modes {
            let l = mode.eigenvalue;
            let c = |a: &DMatrix<f64>, s: Complex<f64>| a.map(|v| Complex::new(v, 0.0) * s);
            let r = (c(&m, l * l) + c(&k(p), Complex::new(1.0, 0.0))) * &mode.shape;
            assert!(r.norm() < 1e-10, "{}", r.norm());
        }
    }

    #[test]
    fn bad_matrices_are_errors() {
        let m = DMatrix::identity(2, 2);
        let k = DMatrix::identity(2, 2);
        assert!(quadratic_modes(&m, &DMatrix::zeros(3, 3), &k, |_| false).is_err());
        let mut g = DMatrix::zeros(2, 2);
        g[(0, 1)] = f64::NAN;
        assert!(quadratic_modes(&m, &g, &k, |_| false).is_err());
        assert!(quadratic_modes(&(-&m), &DMatrix::zeros(2, 2), &k, |_| false).is_err());
        let empty = DMatrix::<f64>::zeros(0, 0);
        assert!(quadratic_modes(&empty, &empty, &empty, |_| false).is_err());
    }
}
