//! Eigenvalues of a real square matrix, for the stability-limit detection of the NDF/BDF
//! family and the modes of damped, divergent or circulatory linearisations ([`crate::modal`]):
//! Householder reduction to upper Hessenberg form, then the Francis double-shift QR
//! iteration with the deflation tests and exceptional shifts of EISPACK's `hqr` (J. H.
//! Wilkinson, C. Reinsch, *Handbook for Automatic Computation II: Linear Algebra*, 1971,
//! procedures `orthes` and `hqr`; G. H. Golub, C. F. Van Loan, *Matrix Computations*, 4th ed.,
//! section 7.5).
//!
//! Only eigenvalues are wanted, so neither the orthogonal transformations nor the full Schur
//! form are kept: the iteration updates the rows and columns of the active block only.
//! `cargo bench --bench solvers` times `M^-1 J` of the benchmark beam: 27 µs against 44 µs
//! for `nalgebra`'s Schur decomposition at 4 elements (24 states), 1.2 ms against 1.9 ms at
//! 16 (96 states). The NDF's order decisions are unchanged (the same steps and order caps on
//! the 4-element beam at rtol 1e-1, 1e-3 and 1e-5). The iteration has a budget of
//! [`MAX_ITERATIONS`] sweeps per eigenvalue on average, shared by all of them as in EISPACK's
//! `hqr` (an eigenvalue near a defective one, where two modes merge, converges only
//! linearly and may take more than its share: with 30 per eigenvalue, the bisection for Beck's
//! flutter load in `tests/loaded_modes.rs` failed), and reports failure instead of iterating on
//! (`nalgebra`'s eigenvalue-only path has no budget).

use nalgebra::Complex;

/// QR sweeps allowed per eigenvalue on average (EISPACK's 30 n in all); an exceptional shift
/// after every 10 sweeps on one eigenvalue.
const MAX_ITERATIONS: usize = 30;

/// The eigenvalues of the column-major `n`-by-`n` matrix `a` (destroyed), appended to `out`
/// (no allocation when `out` has room for `n` more); `scratch` holds at least `2 n` values.
/// `false` (and `out` unspecified) when the QR iteration exceeds its budget.
pub(crate) fn eigenvalues(
    a: &mut [f64],
    n: usize,
    scratch: &mut [f64],
    out: &mut Vec<Complex<f64>>,
) -> bool {
    assert_eq!(a.len(), n * n, "eigenvalues: matrix of size {n} expected");
    hessenberg(a, n, scratch);
    hqr(a, n, out)
}

/// Times the eigenvalues of `a` (median seconds over `reps`): this module's iteration, and
/// `nalgebra`'s Schur decomposition with its complex eigenvalues. For the benchmark.
#[doc(hidden)]
pub fn eigen_timing(a: &nalgebra::DMatrix<f64>, reps: usize) -> (f64, f64) {
    let n = a.nrows();
    let mut work = a.as_slice().to_vec();
    let mut scratch = vec![0.0; 2 * n];
    let mut out = Vec::with_capacity(n);
    let (mut ours, mut schur) = (Vec::new(), Vec::new());
    for _ in 0..reps.max(1) {
        work.copy_from_slice(a.as_slice());
        out.clear();
        let t = std::time::Instant::now();
        assert!(eigenvalues(&mut work, n, &mut scratch, &mut out));
        ours.push(t.elapsed().as_secs_f64());
        let t = std::time::Instant::now();
        let s = nalgebra::Schur::try_new(a.clone(), f64::EPSILON, 30 * n.max(10));
        let count = s.map_or(0, |s| s.complex_eigenvalues().len());
        schur.push(t.elapsed().as_secs_f64());
        assert_eq!(count, out.len());
    }
    let med = |v: &mut Vec<f64>| {
        v.sort_by(|a, b| a.total_cmp(b));
        v[v.len() / 2]
    };
    (med(&mut ours), med(&mut schur))
}

/// Reduces `a` to upper Hessenberg form by Householder similarity transformations (the
/// entries below the subdiagonal are set to zero); `scratch` holds at least `2 n` values.
fn hessenberg(a: &mut [f64], n: usize, scratch: &mut [f64]) {
    if n < 3 {
        return;
    }
    let (v, w) = scratch[..2 * n].split_at_mut(n);
    for k in 0..n - 2 {
        // The reflector that maps a[k+1.., k] onto a multiple of the first unit vector.
        let col = &a[k * n + k + 1..(k + 1) * n];
        let norm = col.iter().map(|x| x * x).sum::<f64>().sqrt();
        if norm == 0.0 {
            continue;
        }
        let alpha = if col[0] >= 0.0 { -norm } else { norm };
        let v = &mut v[..n - k - 1];
        v.copy_from_slice(col);
        v[0] -= alpha;
        let vv = v.iter().map(|x| x * x).sum::<f64>();
        if vv == 0.0 {
            continue;
        }
        let beta = 2.0 / vv;
        // From the left, on rows k+1.. of columns k..: A -= beta v (v^T A).
        for j in k..n {
            let c = &mut a[j * n + k + 1..(j + 1) * n];
            let s = beta * c.iter().zip(v.iter()).map(|(x, y)| x * y).sum::<f64>();
            for (x, y) in c.iter_mut().zip(v.iter()) {
                *x -= s * y;
            }
        }
        // From the right, on columns k+1..: A -= beta (A v) v^T.
        w.fill(0.0);
        for (jj, vj) in v.iter().enumerate() {
            let c = &a[(k + 1 + jj) * n..(k + 2 + jj) * n];
            for (x, y) in w.iter_mut().zip(c) {
                *x += vj * y;
            }
        }
        for (jj, vj) in v.iter().enumerate() {
            let c = &mut a[(k + 1 + jj) * n..(k + 2 + jj) * n];
            for (x, y) in c.iter_mut().zip(w.iter()) {
                *x -= beta * vj * y;
            }
        }
        // The column is now (alpha, 0, ..., 0) below the diagonal up to rounding: exact zeros.
        a[k * n + k + 1] = alpha;
        a[k * n + k + 2..(k + 1) * n].fill(0.0);
    }
}

/// Eigenvalues of the upper Hessenberg `h` (destroyed) by the Francis double-shift QR
/// iteration on the active block, appended to `out`.
fn hqr(h: &mut [f64], n: usize, out: &mut Vec<Complex<f64>>) -> bool {
    macro_rules! at {
        ($i:expr, $j:expr) => {
            h[$i + $j * n]
        };
    }
    // The scale of the deflation test when both neighbouring diagonal entries vanish.
    let mut norm = 0.0;
    for j in 0..n {
        for i in 0..n.min(j + 2) {
            norm += at!(i, j).abs();
        }
    }
    // `last + 1` rows remain; `shift` accumulates the exceptional shifts.
    let mut last = n;
    let mut shift = 0.0;
    let mut its = 0;
    let mut budget = MAX_ITERATIONS * n;
    while last > 0 {
        let e = last - 1;
        // The lowest negligible subdiagonal entry of the active block splits it at `l`.
        let mut l = e;
        while l > 0 {
            let mut s = at!(l - 1, l - 1).abs() + at!(l, l).abs();
            if s == 0.0 {
                s = norm;
            }
            if at!(l, l - 1).abs() + s == s {
                at!(l, l - 1) = 0.0;
                break;
            }
            l -= 1;
        }
        let x = at!(e, e);
        if l == e {
            // A 1-by-1 block deflates.
            out.push(Complex::new(x + shift, 0.0));
            last -= 1;
            its = 0;
            continue;
        }
        let y = at!(e - 1, e - 1);
        let w = at!(e, e - 1) * at!(e - 1, e);
        if l == e - 1 {
            // A 2-by-2 block deflates: its eigenvalues in closed form.
            let p = 0.5 * (y - x);
            let q = p * p + w;
            let z = q.abs().sqrt();
            let x = x + shift;
            if q >= 0.0 {
                let z = p + if p >= 0.0 { z } else { -z };
                let second = if z != 0.0 { x - w / z } else { x + z };
                // Of the two roots the smaller in size can lose all its digits to
                // cancellation in `x + z` or `x - w / z` (the block [[0, 1], [-1, -1e8]]
                // gave 0 for -1e-8); it is taken from the product of the roots, the block's
                // determinant, instead.
                let (big, small) = if (x + z).abs() >= second.abs() {
                    (x + z, second)
                } else {
                    (second, x + z)
                };
                let det = x * (y + shift) - w;
                let small = if big != 0.0 { det / big } else { small };
                out.push(Complex::new(big, 0.0));
                out.push(Complex::new(small, 0.0));
            } else {
                out.push(Complex::new(x + p, z));
                out.push(Complex::new(x + p, -z));
            }
            last -= 2;
            its = 0;
            continue;
        }
        if budget == 0 {
            return false;
        }
        // The shifts: the eigenvalues of the trailing 2-by-2 block, or an exceptional shift
        // that breaks the cycles the standard one can fall into.
        let (mut x, mut y, mut w) = (x, y, w);
        if its > 0 && its % 10 == 0 {
            shift += x;
            for i in 0..=e {
                at!(i, i) -= x;
            }
            let s = at!(e, e - 1).abs() + at!(e - 1, e - 2).abs();
            x = 0.75 * s;
            y = x;
            w = -0.4375 * s * s;
        }
        its += 1;
        budget -= 1;
        // Start the double step where two consecutive subdiagonal entries are small enough
        // that the first column of the shifted product decouples.
        let mut m = e - 2;
        let (mut p, mut q, mut r);
        loop {
            let z = at!(m, m);
            let rr = x - z;
            let ss = y - z;
            p = (rr * ss - w) / at!(m + 1, m) + at!(m, m + 1);
            q = at!(m + 1, m + 1) - z - rr - ss;
            r = at!(m + 2, m + 1);
            let s = p.abs() + q.abs() + r.abs();
            p /= s;
            q /= s;
            r /= s;
            if m == l {
                break;
            }
            let u = at!(m, m - 1).abs() * (q.abs() + r.abs());
            let v = p.abs() * (at!(m - 1, m - 1).abs() + z.abs() + at!(m + 1, m + 1).abs());
            if u + v == v {
                break;
            }
            m -= 1;
        }
        for i in m + 2..=e {
            at!(i, i - 2) = 0.0;
            if i != m + 2 {
                at!(i, i - 3) = 0.0;
            }
        }
        // The double-shift QR step on rows and columns l..=e: a chase of 3-by-3 reflectors.
        for k in m..e {
            let mut scale = 0.0;
            if k != m {
                p = at!(k, k - 1);
                q = at!(k + 1, k - 1);
                r = if k + 1 != e { at!(k + 2, k - 1) } else { 0.0 };
                scale = p.abs() + q.abs() + r.abs();
                if scale != 0.0 {
                    p /= scale;
                    q /= scale;
                    r /= scale;
                }
            }
            let s = (p * p + q * q + r * r).sqrt();
            let s = if p >= 0.0 { s } else { -s };
            if s == 0.0 {
                continue;
            }
            if k == m {
                if l != m {
                    at!(k, k - 1) = -at!(k, k - 1);
                }
            } else {
                at!(k, k - 1) = -s * scale;
            }
            p += s;
            let (vx, vy, vz) = (p / s, q / s, r / s);
            q /= p;
            r /= p;
            // Rows k..k+2 of columns k..=e, then columns k..k+2 of rows l..=min(e, k+3);
            // slices keep the bounds checks out of these loops, where the iteration spends
            // its time.
            let rows = l..=e.min(k + 3);
            if k + 1 != e {
                for j in k..=e {
                    let c = &mut h[j * n + k..j * n + k + 3];
                    let t = c[0] + q * c[1] + r * c[2];
                    c[2] -= t * vz;
                    c[1] -= t * vy;
                    c[0] -= t * vx;
                }
                let (ck, rest) = h[k * n..].split_at_mut(n);
                let (ck1, rest) = rest.split_at_mut(n);
                let ck2 = &mut rest[..n];
                for i in rows {
                    let t = vx * ck[i] + vy * ck1[i] + vz * ck2[i];
                    ck2[i] -= t * r;
                    ck1[i] -= t * q;
                    ck[i] -= t;
                }
            } else {
                for j in k..=e {
                    let c = &mut h[j * n + k..j * n + k + 2];
                    let t = c[0] + q * c[1];
                    c[1] -= t * vy;
                    c[0] -= t * vx;
                }
                let (ck, rest) = h[k * n..].split_at_mut(n);
                let ck1 = &mut rest[..n];
                for i in rows {
                    let t = vx * ck[i] + vy * ck1[i];
                    ck1[i] -= t * q;
                    ck[i] -= t;
                }
            }
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    fn sorted(mut v: Vec<Complex<f64>>) -> Vec<Complex<f64>> {
        v.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
        v
    }

    fn ours(m: &DMatrix<f64>) -> Vec<Complex<f64>> {
        let mut a = m.as_slice().to_vec();
        let mut out = Vec::new();
        let mut scratch = vec![0.0; 2 * m.nrows()];
        assert!(eigenvalues(&mut a, m.nrows(), &mut scratch, &mut out));
        assert_eq!(out.len(), m.nrows());
        sorted(out)
    }

    /// Every computed eigenvalue within `tol` of a distinct expected one (nearest first).
    fn assert_close(a: &[Complex<f64>], b: &[Complex<f64>], tol: f64) {
        assert_eq!(a.len(), b.len());
        let mut unused: Vec<Complex<f64>> = b.to_vec();
        for x in a {
            let (k, d) = unused
                .iter()
                .enumerate()
                .map(|(k, y)| (k, (x - y).norm()))
                .min_by(|p, q| p.1.total_cmp(&q.1))
                .unwrap();
            assert!(d <= tol, "{x} against {} (tolerance {tol:e})", unused[k]);
            unused.swap_remove(k);
        }
    }

    /// A deterministic pseudo-random orthogonal matrix (product of Householder reflectors).
    fn orthogonal(n: usize, seed: u64) -> DMatrix<f64> {
        let mut q = DMatrix::<f64>::identity(n, n);
        let mut s = seed;
        for _ in 0..3 {
            let v = nalgebra::DVector::from_fn(n, |_, _| {
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            });
            let h = DMatrix::identity(n, n) - 2.0 * &v * v.transpose() / v.norm_squared();
            q = h * q;
        }
        q
    }

    #[test]
    fn known_spectra_are_recovered() {
        // Undamped oscillators +-i w and decaying modes, hidden by an orthogonal similarity:
        // the spectrum the stability detection looks for.
        let ws = [1.0, 30.0, 1.0e3, 4.0e4];
        let n = 2 * ws.len() + 2;
        let mut d = DMatrix::<f64>::zeros(n, n);
        let mut exact = Vec::new();
        for (k, w) in ws.iter().enumerate() {
            d[(2 * k, 2 * k + 1)] = *w;
            d[(2 * k + 1, 2 * k)] = -*w;
            d[(2 * k, 2 * k + 2)] = 0.5; // non-normal coupling
            exact.push(Complex::new(0.0, *w));
            exact.push(Complex::new(0.0, -*w));
        }
        d[(n - 2, n - 2)] = -2.0;
        d[(n - 1, n - 1)] = -5.0e3;
        exact.push(Complex::new(-2.0, 0.0));
        exact.push(Complex::new(-5.0e3, 0.0));
        let q = orthogonal(n, 7);
        let a = &q * d * q.transpose();
        // Backward stable: errors of order eps ||A|| for these well-conditioned eigenvalues
        // (measured 7.5e-12).
        assert_close(&ours(&a), &sorted(exact), 100.0 * f64::EPSILON * 4.0e4);
    }

    #[test]
    fn agrees_with_the_schur_decomposition() {
        for (n, seed) in [(1, 1), (2, 2), (3, 3), (5, 4), (12, 5), (24, 6), (40, 7)] {
            let mut s: u64 = seed;
            let a = DMatrix::from_fn(n, n, |i, j| {
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let v = (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
                // Entries over several decades, as M^-1 J's.
                v * 10f64.powi(((i + 2 * j) % 5) as i32)
            });
            let reference = sorted(
                nalgebra::Schur::new(a.clone())
                    .complex_eigenvalues()
                    .iter()
                    .copied()
                    .collect(),
            );
            let scale = a.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            // Two backward-stable computations (measured differences below 1e-15 scale n).
            assert_close(&ours(&a), &reference, 1e3 * f64::EPSILON * scale * n as f64);
        }
    }

    #[test]
    fn companion_matrix_roots() {
        // (z - 1)(z - 2)(z - 3)(z^2 + 4) = z^5 - 6 z^4 + 15 z^3 - 30 z^2 + 44 z - 24.
        let c = [-24.0, 44.0, -30.0, 15.0, -6.0];
        let n = c.len();
        let a = DMatrix::from_fn(n, n, |i, j| {
            if j == n - 1 {
                -c[i]
            } else if i == j + 1 {
                1.0
            } else {
                0.0
            }
        });
        let exact = sorted(vec![
            Complex::new(1.0, 0.0),
            Complex::new(2.0, 0.0),
            Complex::new(3.0, 0.0),
            Complex::new(0.0, 2.0),
            Complex::new(0.0, -2.0),
        ]);
        // Measured 2.7e-15; the largest entry is 44.
        assert_close(&ours(&a), &exact, 1e3 * f64::EPSILON * 44.0);
    }

    #[test]
    fn zero_and_triangular_matrices() {
        assert_close(
            &ours(&DMatrix::zeros(4, 4)),
            &[Complex::new(0.0, 0.0); 4],
            0.0,
        );
        let t = DMatrix::from_fn(5, 5, |i, j| if i <= j { (i + j + 1) as f64 } else { 0.0 });
        let exact: Vec<_> = (0..5)
            .map(|i| Complex::new((2 * i + 1) as f64, 0.0))
            .collect();
        assert_close(&ours(&t), &exact, 100.0 * f64::EPSILON * 9.0);
    }
}
