//! Exact rational numbers on `i128`, the coefficient field of the symbolic stage.
//!
//! Every coefficient of the shape functions (FORMULATION.md §2) and every integral of a power of
//! `xi` over `[0, 1]` is a small rational, so exact arithmetic on machine integers suffices. An
//! overflow is not wrapped: it panics with [`OVERFLOW`], which the macro entry point turns into a
//! compile error at the invocation.

use std::cmp::Ordering;
use std::fmt;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// Message of the panic raised when exact arithmetic leaves the range of `i128`.
pub const OVERFLOW: &str = "exact rational arithmetic overflowed i128";

/// A reduced fraction `num / den` with `den > 0`.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub struct Rat {
    num: i128,
    den: i128,
}

fn gcd(mut a: i128, mut b: i128) -> i128 {
    a = ck(a.checked_abs());
    b = ck(b.checked_abs());
    while b != 0 {
        let t = a % b;
        a = b;
        b = t;
    }
    a
}

fn ck(v: Option<i128>) -> i128 {
    match v {
        Some(v) => v,
        None => std::panic::panic_any(OVERFLOW),
    }
}

/// The text of a panic payload (a `&str` or a `String`), for turning panics into diagnostics.
pub fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".to_string()
    }
}

impl Rat {
    /// Zero.
    pub const ZERO: Rat = Rat { num: 0, den: 1 };
    /// One.
    pub const ONE: Rat = Rat { num: 1, den: 1 };

    /// The fraction `num / den`, reduced. Panics if `den == 0`.
    pub fn new(num: i128, den: i128) -> Rat {
        assert!(den != 0, "rational with zero denominator");
        let g = gcd(num, den).max(1);
        let (mut n, mut d) = (num / g, den / g);
        if d < 0 {
            n = ck(n.checked_neg());
            d = ck(d.checked_neg());
        }
        Rat { num: n, den: d }
    }

    /// The integer `n`.
    pub fn int(n: i64) -> Rat {
        Rat {
            num: n as i128,
            den: 1,
        }
    }

    /// Numerator (carries the sign).
    pub fn num(self) -> i128 {
        self.num
    }

    /// Denominator (positive).
    pub fn den(self) -> i128 {
        self.den
    }

    /// Whether this is zero.
    pub fn is_zero(self) -> bool {
        self.num == 0
    }

    /// Whether this is negative.
    pub fn is_negative(self) -> bool {
        self.num < 0
    }

    /// The nearest `f64` (both parts are converted first; exact for the small values used here).
    pub fn to_f64(self) -> f64 {
        self.num as f64 / self.den as f64
    }

    /// `self^k` for a non-negative `k`.
    pub fn powi(self, k: u32) -> Rat {
        let mut r = Rat::ONE;
        for _ in 0..k {
            r = r * self;
        }
        r
    }
}

impl Add for Rat {
    type Output = Rat;
    fn add(self, o: Rat) -> Rat {
        let g = gcd(self.den, o.den);
        let (a, b) = (self.den / g, o.den / g);
        let num = ck(ck(self.num.checked_mul(b)).checked_add(ck(o.num.checked_mul(a))));
        Rat::new(num, ck(self.den.checked_mul(b)))
    }
}

impl Neg for Rat {
    type Output = Rat;
    fn neg(self) -> Rat {
        Rat {
            num: ck(self.num.checked_neg()),
            den: self.den,
        }
    }
}

impl Sub for Rat {
    type Output = Rat;
    fn sub(self, o: Rat) -> Rat {
        self + (-o)
    }
}

impl Mul for Rat {
    type Output = Rat;
    fn mul(self, o: Rat) -> Rat {
        // Cross-reduce first so intermediate products stay small.
        let g1 = gcd(self.num, o.den).max(1);
        let g2 = gcd(o.num, self.den).max(1);
        let num = ck((self.num / g1).checked_mul(o.num / g2));
        let den = ck((self.den / g2).checked_mul(o.den / g1));
        Rat::new(num, den)
    }
}

impl Div for Rat {
    type Output = Rat;
    fn div(self, o: Rat) -> Rat {
        assert!(!o.is_zero(), "rational division by zero");
        self * Rat::new(o.den, o.num)
    }
}

impl PartialOrd for Rat {
    fn partial_cmp(&self, other: &Rat) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Rat {
    /// Numeric order (denominators are positive, so cross-multiplication keeps the sign),
    /// exact or the [`OVERFLOW`] panic: an order by rounded values could call two distinct
    /// rationals equal, and the ordered maps of polynomials would merge their terms.
    fn cmp(&self, other: &Rat) -> Ordering {
        let l = ck(self.num.checked_mul(other.den));
        let r = ck(other.num.checked_mul(self.den));
        l.cmp(&r)
    }
}

impl fmt::Display for Rat {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.den == 1 {
            write!(f, "{}", self.num)
        } else {
            write!(f, "{}/{}", self.num, self.den)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn field_operations_reduce() {
        let a = Rat::new(6, -4);
        assert_eq!((a.num(), a.den()), (-3, 2));
        assert_eq!(a + Rat::new(1, 2), Rat::int(-1));
        assert_eq!(a * Rat::new(2, 3), Rat::int(-1));
        assert_eq!(a / Rat::new(-3, 4), Rat::int(2));
        assert_eq!(Rat::new(1, 3) - Rat::new(1, 6), Rat::new(1, 6));
        assert!(Rat::new(1, 3) < Rat::new(1, 2));
        assert_eq!(Rat::new(2, 3).powi(3), Rat::new(8, 27));
        assert_eq!(Rat::new(-7, 2).to_string(), "-7/2");
    }

    #[test]
    fn overflow_panics_instead_of_wrapping() {
        let big = Rat::new(i128::MAX / 2, 1);
        let r = std::panic::catch_unwind(|| big + big + big);
        assert_eq!(panic_message(&*r.unwrap_err()), OVERFLOW);
    }
}
