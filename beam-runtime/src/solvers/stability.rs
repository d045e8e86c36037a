//! Stability-limit detection for the NDF/BDF family.
//!
//! BDF and NDF of orders 3 to 5 are not A-stable: their regions of absolute stability miss a
//! sector around the imaginary axis (BDF3-5 are A(alpha)-stable with alpha = 86.0, 73.4 and
//! 51.8 degrees; NDF3-5 with 80, 66 and 51 degrees). Undamped structures have eigenvalues on or
//! next to that axis far out (the axial and shear modes of a beam), and when `h * lambda` of such
//! a mode falls in the unstable region, rounding and truncation errors in that mode grow from
//! step to step until the error estimate rejects steps: the integration crawls at step sizes of
//! the order of `1 / |lambda|` although the mode is not excited.
//!
//! The mechanism here decides from the spectrum of the linearization, computed whenever a new
//! Jacobian is formed (`M^-1 J`, the Jacobian taken with the mass matrix): it keeps the
//! eigenvalues with `Re lambda <= 0` lying outside the 50-degree sector around the negative real
//! axis (the only ones any of the formulas can be unstable for), and an order `k >= 3` is allowed
//! with step `h` only if the characteristic polynomial of the constant-step order-`k` formula
//! applied to `y' = lambda y`,
//!
//! `sum_{m=1}^{k} (1/m) (1 - 1/zeta)^m - kappa_k gamma_k (1 - 1/zeta)^(k+1) = h lambda`
//!
//! (kappa = 0 for BDF), has all its roots `zeta` in the closed unit disk for every kept `lambda`
//! with `|h lambda| >= 1/2` (smaller `|h lambda|` means the mode is resolved and accuracy control
//! sees it). The root condition is decided exactly by the Schur-Cohn recursion, without computing
//! roots. Orders 1 and 2 are A-stable and never restricted. This is a spectral version of the
//! stability-limit detection of CVODE (STALD, Hindmarsh 1992), which infers the same information
//! from the growth of the scaled differences.
//!
//! The eigen-decomposition costs `O(n^3)` per Jacobian and would dominate large systems, so above
//! [`DENSE_MAX`] state components the spectrum is replaced by a bound: the spectral radius `rho`
//! of `M^-1 J` from a few power iterations (with the band structure of a second-order system,
//! `O(n)` per iteration, no allocation), and an order `k >= 3` is allowed only while
//! `h rho < 1/2`, i.e. when no eigenvalue can reach the instability region. This is conservative
//! (it treats every eigenvalue as if it lay on the imaginary axis), so large stiff systems run
//! at order 2 wherever the exact test might have allowed more; order 2 is the default
//! `max_order` of beam simulations anyway, and then no spectrum is computed at all.

use nalgebra::Complex;

use super::eigen;

/// Largest state size for which the eigenvalues are computed; above it, a bound (see the module
/// documentation). Measured on the 16-element beam (96 states, NDF up to order 5, rtol 1e-3
/// to 1e-6): the bound takes exactly the same order decisions (the same steps and order caps)
/// as the eigenvalues, which cost about 2 ms per Jacobian there and 75 % of the run time
/// (350 ms against 15 ms at rtol 1e-3, measured with `nalgebra`'s Schur decomposition when
/// the limit was lowered from 200; the eigenvalue-only iteration of the `eigen` module is
/// about 1.6 times faster, 1.2 ms at 96 states in `cargo bench --bench solvers`, which leaves
/// the bound far ahead).
pub(crate) const DENSE_MAX: usize = 64;

/// Power iterations for the spectral-radius bound.
const POWER_ITERATIONS: usize = 40;

/// Eigenvalues of the linearization that can make orders 3..=5 unstable.
#[derive(Clone, Debug, Default)]
pub(crate) struct Spectrum {
    eigs: Vec<Complex<f64>>,
    /// Whether a spectrum has been computed (the mechanism is active).
    pub known: bool,
    /// The spectral-radius bound used instead of `eigs` for large systems.
    bound: Option<f64>,
    x: Vec<f64>,
    ax: Vec<f64>,
    /// State size, the matrix of the eigenvalue computation and its scratch (up to
    /// [`DENSE_MAX`]).
    n: usize,
    a: Vec<f64>,
    scratch: Vec<f64>,
}

/// Smallest `|h lambda|` the check considers.
const Z_MIN: f64 = 0.5;
/// `tan(50 degrees)`: eigenvalues with `|Im| < 1.19 |Re|` are stable for every order.
const SECTOR: f64 = 1.19;

impl Spectrum {
    /// The column-major `n`-by-`n` buffer that [`update`](Self::update) reads `M^-1 J` from
    /// (empty above [`DENSE_MAX`], where the bound is used).
    pub(crate) fn matrix_mut(&mut self) -> &mut [f64] {
        &mut self.a
    }

    /// Replaces the stored eigenvalues by those of the matrix in
    /// [`matrix_mut`](Self::matrix_mut) (`M^-1 J`, destroyed) near the imaginary axis.
    pub(crate) fn update(&mut self) {
        self.eigs.clear();
        let n = self.n;
        let a = &mut self.a[..];
        let scale = a.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        self.known = true;
        if scale == 0.0 {
            return;
        }
        // Gershgorin's bound on the spectral radius, kept in case the QR iteration does not
        // converge within EISPACK's budget of 30 sweeps per eigenvalue: then the check falls back
        // to `h rho < Z_MIN` (as for large systems) instead of iterating on.
        let rows = &mut self.scratch[..n];
        rows.fill(0.0);
        for col in a.chunks_exact(n) {
            for (r, v) in rows.iter_mut().zip(col) {
                *r += v.abs();
            }
        }
        let gershgorin = rows.iter().fold(0.0, |m: f64, v| m.max(*v));
        if !eigen::eigenvalues(a, n, &mut self.scratch, &mut self.eigs) {
            self.bound = Some(gershgorin);
            self.eigs.clear();
            return;
        }
        self.bound = None;
        self.eigs.retain(|l| {
            l.re <= 1e-12 * scale && l.im.abs() >= SECTOR * (-l.re).max(0.0) && l.norm() > 0.0
        });
    }

    /// Storage for a system of size `n`: the matrix and scratch of the eigenvalues up to
    /// [`DENSE_MAX`], the vectors of the power iteration above (nothing for `n = 0`).
    pub(crate) fn new(n: usize) -> Self {
        if n > DENSE_MAX {
            Spectrum {
                x: vec![0.0; n],
                ax: vec![0.0; n],
                ..Default::default()
            }
        } else {
            Spectrum {
                n,
                a: vec![0.0; n * n],
                scratch: vec![0.0; 2 * n],
                eigs: Vec::with_capacity(n),
                ..Default::default()
            }
        }
    }

    /// Whether this spectrum is a bound (large systems) rather than eigenvalues.
    pub(crate) fn uses_bound(&self) -> bool {
        !self.x.is_empty()
    }

    /// Replaces the bound by the spectral radius of `A`, estimated from [`POWER_ITERATIONS`]
    /// power iterations: `apply(x, ax)` must write `A x` into `ax`. The radius is taken from
    /// two-step growth `sqrt(|A^2 x| / |x|)`, which converges also for the conjugate pairs of
    /// undamped modes, and enlarged by 10 %.
    pub(crate) fn update_bound(&mut self, mut apply: impl FnMut(&[f64], &mut [f64])) {
        let n = self.x.len();
        for i in 0..n {
            self.x[i] = 1.0 + 0.5 * ((i as f64) * 0.618).sin();
        }
        let norm = |v: &[f64]| v.iter().map(|a| a * a).sum::<f64>().sqrt();
        let mut nx = norm(&self.x);
        let mut prev_growth = 0.0_f64;
        let mut rho = 0.0_f64;
        for it in 0..POWER_ITERATIONS {
            apply(&self.x, &mut self.ax);
            let na = norm(&self.ax);
            if !na.is_finite() {
                self.known = false;
                self.bound = None;
                return;
            }
            if na == 0.0 {
                break;
            }
            let growth = na / nx;
            if it > 0 {
                rho = rho.max((growth * prev_growth).sqrt());
            }
            prev_growth = growth;
            let inv = 1.0 / na;
            for i in 0..n {
                self.x[i] = self.ax[i] * inv;
            }
            nx = 1.0;
        }
        self.known = true;
        self.bound = Some(1.1 * rho.max(prev_growth));
    }

    /// Whether the order-`k` formula is stable with step `h` for every stored eigenvalue.
    pub(crate) fn stable(&self, k: usize, h: f64, ndf: bool) -> bool {
        if k <= 2 || !self.known {
            return true;
        }
        if let Some(rho) = self.bound {
            let _ = ndf;
            return h * rho < Z_MIN;
        }
        self.eigs.iter().all(|l| {
            let z = *l * h;
            z.norm() < Z_MIN || root_condition(k, z, ndf)
        })
    }

    /// The largest order `<= k` that is stable with step `h`.
    pub(crate) fn max_stable_order(&self, k: usize, h: f64, ndf: bool) -> usize {
        let mut j = k;
        while j > 2 && !self.stable(j, h, ndf) {
            j -= 1;
        }
        j
    }
}

/// NDF `kappa` (Klopfenstein-Shampine).
pub(crate) const KAPPA: [f64; 5] = [-37.0 / 200.0, -1.0 / 9.0, -0.0823, -0.0415, 0.0];
/// `gamma_k = sum_{j<=k} 1/j`.
pub(crate) const G: [f64; 5] = [1.0, 3.0 / 2.0, 11.0 / 6.0, 25.0 / 12.0, 137.0 / 60.0];

fn binom(n: usize, k: usize) -> f64 {
    let mut r = 1.0;
    for i in 0..k {
        r = r * (n - i) as f64 / (i + 1) as f64;
    }
    r
}

/// Whether all roots of the order-`k` characteristic polynomial at `z = h lambda` lie in the
/// unit disk (with a relative margin of 1e-9 for roots on the circle).
pub(crate) fn root_condition(k: usize, z: Complex<f64>, ndf: bool) -> bool {
    let deg = k + 1;
    let mut c = [Complex::new(0.0, 0.0); 7];
    // sum_{m=1}^{k} (1/m) zeta^{k+1-m} (zeta - 1)^m
    for m in 1..=k {
        for i in 0..=m {
            let sign = if (m - i) % 2 == 0 { 1.0 } else { -1.0 };
            c[k + 1 - m + i].re += sign * binom(m, i) / m as f64;
        }
    }
    if ndf {
        let kg = KAPPA[k - 1] * G[k - 1];
        for i in 0..=deg {
            let sign = if (deg - i) % 2 == 0 { 1.0 } else { -1.0 };
            c[i].re -= kg * sign * binom(deg, i);
        }
    }
    c[deg] -= z;
    // Roots inside |zeta| < rho  <=>  roots of p(rho zeta) inside the unit disk.
    let rho: f64 = 1.0 + 1e-9;
    let mut s = 1.0;
    for ci in c.iter_mut().take(deg + 1) {
        *ci *= s;
        s *= rho;
    }
    schur_cohn(&mut c[..=deg])
}

/// Schur-Cohn test: all roots of `sum a_j zeta^j` strictly inside the unit disk.
fn schur_cohn(a: &mut [Complex<f64>]) -> bool {
    let mut m = a.len() - 1;
    // Drop vanishing leading coefficients (cannot happen for z != 0, kept for safety).
    while m > 0 && a[m].norm() == 0.0 {
        m -= 1;
    }
    while m > 0 {
        let am = a[m];
        let a0 = a[0];
        if a0.norm() >= am.norm() {
            return false;
        }
        // q_j = conj(a_m) a_j - a_0 conj(a_{m-j}); q_0 = 0, so r_j = q_{j+1}.
        let mut r = [Complex::new(0.0, 0.0); 7];
        for j in 0..m {
            r[j] = am.conj() * a[j + 1] - a0 * a[m - 1 - j].conj();
        }
        a[..m].copy_from_slice(&r[..m]);
        m -= 1;
        // Normalize to avoid under/overflow.
        let s = a[..=m].iter().fold(0.0_f64, |x, v| x.max(v.norm()));
        if s == 0.0 {
            return false;
        }
        for v in a[..=m].iter_mut() {
            *v /= s;
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orders_one_and_two_are_a_stable() {
        for ndf in [false, true] {
            for k in 1..=2 {
                for &(re, im) in &[
                    (0.0, 0.3),
                    (0.0, 5.0),
                    (-1.0, 100.0),
                    (-1e3, 0.0),
                    (0.0, 1e4),
                ] {
                    assert!(
                        root_condition(k, Complex::new(re, im), ndf),
                        "k={k} {re} {im}"
                    );
                }
            }
        }
    }

    #[test]
    fn high_orders_unstable_near_imaginary_axis() {
        // BDF3..5 are unstable at z = i (a point of the imaginary axis inside their instability
        // regions) and stable far out on the negative real axis.
        for ndf in [false, true] {
            for k in 3..=5 {
                assert!(
                    !root_condition(k, Complex::new(0.0, 1.0), ndf),
                    "k={k} ndf={ndf}"
                );
                assert!(root_condition(k, Complex::new(-10.0, 0.0), ndf), "k={k}");
            }
        }
        // Explicitly: the BDF1 root is 1/(1-z).
        assert!(root_condition(1, Complex::new(-0.5, 0.0), false));
        assert!(!root_condition(1, Complex::new(0.5, 0.0), false));
    }
}
