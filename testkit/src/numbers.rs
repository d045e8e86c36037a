//! Small numerical tools the tests share: deterministic pseudo-random states, Simpson's rule
//! on an output grid and bisection.

use crate::jacobian::StateLayout;

/// Deterministic pseudo-random numbers in [-1, 1] (a 64-bit linear congruential generator),
/// so that a test's random states are the same on every run.
#[derive(Clone, Debug)]
pub struct Lcg(pub u64);

impl Lcg {
    /// The next number, uniform in [-1, 1].
    pub fn uniform(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

/// A random state of `size` components of the layout `layout`, each within its typical
/// magnitude ([`StateLayout::magnitude`]).
pub fn random_state(layout: StateLayout, size: usize, rng: &mut Lcg) -> Vec<f64> {
    (0..size)
        .map(|i| layout.magnitude(size / 2, i) * rng.uniform())
        .collect()
}

/// Simpson's rule over `values` sampled every `dt`; `None` unless the number of intervals is
/// even and positive.
pub fn simpson(values: &[f64], dt: f64) -> Option<f64> {
    let m = values.len().checked_sub(1)?;
    if m == 0 || m % 2 != 0 {
        return None;
    }
    Some(
        (0..m / 2)
            .map(|i| dt / 3.0 * (values[2 * i] + 4.0 * values[2 * i + 1] + values[2 * i + 2]))
            .sum(),
    )
}

/// The root of `f` in `[lo, hi]`, where `f` changes sign, by bisection to rounding.
pub fn bisect(f: impl Fn(f64) -> f64, lo: f64, hi: f64) -> f64 {
    bisect_to(f, lo, hi, 0.0)
}

/// The root of `f` in `[lo, hi]`, where `f` changes sign, by bisection until the bracket is
/// within `relative` of its larger end (or at rounding): one evaluation of `f` per halving,
/// for an `f` as costly as an eigenvalue problem. A root at 0 is bisected down to rounding
/// (the relative test never holds while the bracket straddles 0). Panics on a non-finite end.
pub fn bisect_to(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64, relative: f64) -> f64 {
    assert!(
        lo.is_finite() && hi.is_finite(),
        "bisect: bracket [{lo}, {hi}]"
    );
    let mut f_lo = f(lo);
    loop {
        let mid = 0.5 * (lo + hi);
        if mid <= lo.min(hi)
            || mid >= lo.max(hi)
            || (hi - lo).abs() <= relative * hi.abs().max(lo.abs())
        {
            return mid;
        }
        let f_mid = f(mid);
        // Signs, not the product (which underflows for values below 1e-154).
        if f_lo == 0.0 || f_mid == 0.0 || (f_lo < 0.0) != (f_mid < 0.0) {
            hi = mid;
        } else {
            (lo, f_lo) = (mid, f_mid);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn simpson_is_exact_for_cubics_and_refuses_odd_grids() {
        let dt = 0.25;
        let v: Vec<f64> = (0..=8).map(|i| (i as f64 * dt).powi(3)).collect();
        // The integral of x^3 over [0, 2].
        assert!((simpson(&v, dt).unwrap() - 4.0).abs() < 1e-14);
        assert_eq!(simpson(&v[..8], dt), None);
        let mut rng = Lcg(1);
        assert!((0..100).all(|_| rng.uniform().abs() <= 1.0));
    }
}
