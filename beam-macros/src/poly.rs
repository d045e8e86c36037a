//! Sparse multivariate Laurent polynomials with exact rational coefficients.
//!
//! The variables are fixed for the whole derivation (see [`var`]): the element coordinates `e`,
//! their rates and accelerations, the element coordinates `xi` and `eta` (FORMULATION.md §2), the
//! parameter symbols, and the rotation's `omega` and `alpha`. Exponents may be negative, which is
//! only ever used for the element length `l` (from `d/dx = (1/l) d/dxi`).

use std::collections::BTreeMap;
use std::fmt;
use std::ops::{Add, Mul, Neg, Sub};

use crate::rational::Rat;

/// Number of variables.
pub const NV: usize = 44;

/// Exponent vector of one monomial.
pub type Mono = [i8; NV];

/// The variables of the derivation, as indices into a [`Mono`].
pub mod var {
    /// Element coordinates `e = [u_a, v_a, psi_a, u_b, v_b, psi_b]`: `E + j`.
    pub const E: usize = 0;
    /// Their time derivatives: `D + j`.
    pub const D: usize = 6;
    /// Their second time derivatives: `DD + j`.
    pub const DD: usize = 12;
    /// Element-relative strain variables (the strain energy is written in them, see
    /// [`crate::energy::relative`]): `R + 0` = `(u_b - u_a) / l` (axial stretch),
    /// `R + 1` = `(v_b - v_a) / l` (chord slope), `R + 2` = `psi_a - (v_b - v_a) / l` and
    /// `R + 3` = `psi_b - (v_b - v_a) / l` (end rotations relative to the chord).
    pub const R: usize = 18;
    /// Axial element coordinate `xi = (x - x_a) / l` in `[0, 1]`.
    pub const XI: usize = 22;
    /// Transverse section coordinate `eta = y / l`.
    pub const ETA: usize = 23;
    /// Element length `l`.
    pub const L: usize = 24;
    /// Axial stiffness `E A`.
    pub const EA: usize = 25;
    /// Bending stiffness `E I`.
    pub const EI: usize = 26;
    /// Shear stiffness `kappa G A`.
    pub const KGA: usize = 27;
    /// `kappa G I` (model 4's shear strain has an `eta` part).
    pub const KGI: usize = 28;
    /// Mass per length `rho A`.
    pub const RHOA: usize = 29;
    /// Rotary inertia per length `rho I`.
    pub const RHOI: usize = 30;
    /// Timoshenko shear parameter `phi = 12 E I / (kappa G A l^2)`.
    pub const PHI: usize = 31;
    /// `ip = 1 / (1 + phi)`, a symbol of its own since it is not polynomial in `phi`.
    pub const IP: usize = 32;
    /// Start coordinate of the element, `x_a = r_hub + k l`.
    pub const XA: usize = 33;
    /// Angular rate `omega` of the floating frame.
    pub const OMEGA: usize = 34;
    /// Angular acceleration `alpha = d omega / dt`.
    pub const ALPHA: usize = 35;
    /// `E J4` with `J4 = ∫y^4 dA`, the fourth moment of the section (model 4 only).
    pub const EJ4: usize = 36;
    /// The slopes of the section properties along an element of a beam with varying
    /// sections: property `p` is `p + dp (xi - 1/2)` (see [`slope`]), in the order `EA`, `EI`,
    /// `kGA`, `kGI`, `rhoA`, `rhoI`, `EJ4`.
    pub const DEA: usize = 37;
    /// Slope of `E I`.
    pub const DEI: usize = 38;
    /// Slope of `kappa G A`.
    pub const DKGA: usize = 39;
    /// Slope of `kappa G I`.
    pub const DKGI: usize = 40;
    /// Slope of `rho A`.
    pub const DRHOA: usize = 41;
    /// Slope of `rho I`.
    pub const DRHOI: usize = 42;
    /// Slope of `E J4`.
    pub const DEJ4: usize = 43;
    /// The symbols a coefficient may contain, in the order of the generated symbol array.
    pub const PARAMS: [usize; 18] = [
        L, EA, EI, KGA, KGI, RHOA, RHOI, PHI, IP, XA, EJ4, DEA, DEI, DKGA, DKGI, DRHOA, DRHOI, DEJ4,
    ];
    /// Names of the parameter symbols, aligned with [`PARAMS`].
    pub const PARAM_NAMES: [&str; 18] = [
        "l", "EA", "EI", "kGA", "kGI", "rhoA", "rhoI", "phi", "ip", "xa", "EJ4", "dEA", "dEI",
        "dkGA", "dkGI", "drhoA", "drhoI", "dEJ4",
    ];
    /// The slope symbol of a section property symbol (`EA`, `EI`, `kGA`, `kGI`, `rhoA`,
    /// `rhoI`, `EJ4`).
    pub fn slope(v: usize) -> usize {
        match v {
            EA => DEA,
            EI => DEI,
            KGA => DKGA,
            KGI => DKGI,
            RHOA => DRHOA,
            RHOI => DRHOI,
            EJ4 => DEJ4,
            _ => panic!("{} is not a section property", name(v)),
        }
    }
    /// Whether `v` is the slope of a section property (present only for varying sections).
    pub fn is_slope(v: usize) -> bool {
        (DEA..=DEJ4).contains(&v)
    }
    /// Whether `v` is a state variable (coordinate, rate, acceleration, relative strain
    /// variable, omega or alpha).
    pub fn is_state(v: usize) -> bool {
        v < XI || v == OMEGA || v == ALPHA
    }
    /// Readable name of variable `v`.
    pub fn name(v: usize) -> String {
        match v {
            0..=5 => format!("e{v}"),
            6..=11 => format!("d{}", v - D),
            12..=17 => format!("dd{}", v - DD),
            18..=21 => format!("r{}", v - R),
            XI => "xi".into(),
            ETA => "eta".into(),
            OMEGA => "w".into(),
            ALPHA => "al".into(),
            _ => PARAM_NAMES[PARAMS.iter().position(|&p| p == v).unwrap()].into(),
        }
    }
}

/// The monomial `1`.
pub const ONE: Mono = [0; NV];

/// A polynomial: a map from exponent vectors to non-zero coefficients.
#[derive(Clone, Default, PartialEq, Eq, PartialOrd, Ord, Hash, Debug)]
pub struct Poly {
    terms: BTreeMap<Mono, Rat>,
}

fn mono_mul(a: &Mono, b: &Mono) -> Mono {
    let mut m = *a;
    for (x, y) in m.iter_mut().zip(b) {
        *x = x.checked_add(*y).expect("exponent overflow");
    }
    m
}

impl Poly {
    /// The zero polynomial.
    pub fn zero() -> Poly {
        Poly::default()
    }

    /// A constant.
    pub fn constant(c: Rat) -> Poly {
        Poly::term(c, ONE)
    }

    /// The integer constant `n`.
    pub fn int(n: i64) -> Poly {
        Poly::constant(Rat::int(n))
    }

    /// The rational constant `n / d`.
    pub fn frac(n: i64, d: i64) -> Poly {
        Poly::constant(Rat::new(n as i128, d as i128))
    }

    /// `c * x^m`.
    pub fn term(c: Rat, m: Mono) -> Poly {
        let mut p = Poly::zero();
        p.add_term(m, c);
        p
    }

    /// The variable `v`.
    pub fn var(v: usize) -> Poly {
        Poly::var_pow(v, 1)
    }

    /// `v^k` (k may be negative).
    pub fn var_pow(v: usize, k: i8) -> Poly {
        let mut m = ONE;
        m[v] = k;
        Poly::term(Rat::ONE, m)
    }

    /// Adds `c x^m` in place.
    pub fn add_term(&mut self, m: Mono, c: Rat) {
        if c.is_zero() {
            return;
        }
        match self.terms.get_mut(&m) {
            Some(v) => {
                let s = *v + c;
                if s.is_zero() {
                    self.terms.remove(&m);
                } else {
                    *v = s;
                }
            }
            None => {
                self.terms.insert(m, c);
            }
        }
    }

    /// Whether this is the zero polynomial.
    pub fn is_zero(&self) -> bool {
        self.terms.is_empty()
    }

    /// Number of terms.
    pub fn len(&self) -> usize {
        self.terms.len()
    }

    /// Whether there are no terms.
    pub fn is_empty(&self) -> bool {
        self.terms.is_empty()
    }

    /// The terms in monomial order.
    pub fn terms(&self) -> impl Iterator<Item = (&Mono, &Rat)> {
        self.terms.iter()
    }

    /// The first (lowest-order) coefficient, used to normalise signs.
    pub fn leading(&self) -> Option<Rat> {
        self.terms.values().next().copied()
    }

    /// `c * self`.
    pub fn scale(&self, c: Rat) -> Poly {
        if c.is_zero() {
            return Poly::zero();
        }
        Poly {
            terms: self.terms.iter().map(|(m, &k)| (*m, k * c)).collect(),
        }
    }

    /// `self * v^k`.
    pub fn mul_var(&self, v: usize, k: i8) -> Poly {
        Poly {
            terms: self
                .terms
                .iter()
                .map(|(m, &c)| {
                    let mut m = *m;
                    m[v] = m[v].checked_add(k).expect("exponent overflow");
                    (m, c)
                })
                .collect(),
        }
    }

    /// `self^k`.
    pub fn pow(&self, k: u32) -> Poly {
        let mut r = Poly::int(1);
        for _ in 0..k {
            r = &r * self;
        }
        r
    }

    /// Partial derivative with respect to `v`.
    pub fn diff(&self, v: usize) -> Poly {
        let mut r = Poly::zero();
        for (m, &c) in &self.terms {
            let k = m[v];
            if k != 0 {
                let mut m = *m;
                m[v] = k.checked_sub(1).expect("exponent overflow");
                r.add_term(m, c * Rat::int(k as i64));
            }
        }
        r
    }

    /// The integral over `v` in `[0, 1]` (`v^k -> 1/(k+1)`). Panics on a negative power.
    pub fn integrate_unit(&self, v: usize) -> Poly {
        let mut r = Poly::zero();
        for (m, &c) in &self.terms {
            let k = m[v];
            assert!(
                k >= 0,
                "cannot integrate a negative power of {}",
                var::name(v)
            );
            let mut m = *m;
            m[v] = 0;
            r.add_term(m, c * Rat::new(1, k as i128 + 1));
        }
        r
    }

    /// Replaces each power `v^k` by the polynomial `f(k)` (`None` drops the term).
    pub fn map_power(&self, v: usize, f: impl Fn(i8) -> Option<Poly>) -> Poly {
        let mut r = Poly::zero();
        for (m, &c) in &self.terms {
            let k = m[v];
            if let Some(p) = f(k) {
                let mut m = *m;
                m[v] = 0;
                r = r + &(&p * &Poly::term(c, m));
            }
        }
        r
    }

    /// Sets `v = 0`.
    pub fn drop_var(&self, v: usize) -> Poly {
        Poly {
            terms: self
                .terms
                .iter()
                .filter(|(m, _)| m[v] == 0)
                .map(|(m, &c)| (*m, c))
                .collect(),
        }
    }

    /// The polynomial with variable `v` replaced by `by` (exact composition).
    pub fn substitute(&self, v: usize, by: &Poly) -> Poly {
        assert!(
            self.terms.keys().all(|m| m[v] >= 0),
            "substitution into a negative power"
        );
        let top = self.degree_in(v).max(0) as u32;
        let powers: Vec<Poly> = (0..=top).map(|k| by.pow(k)).collect();
        let mut out = Poly::zero();
        for (m, &c) in &self.terms {
            let mut rest = *m;
            let k = rest[v] as usize;
            rest[v] = 0;
            out = out + &(&Poly::term(c, rest) * &powers[k]);
        }
        out
    }

    /// Highest power of `v` (0 for the zero polynomial).
    pub fn degree_in(&self, v: usize) -> i8 {
        self.terms.keys().map(|m| m[v]).max().unwrap_or(0)
    }

    /// Splits into `sum_s state_monomial_s * coefficient_s`, where state monomials contain only
    /// state variables ([`var::is_state`]) and coefficients only parameter symbols.
    pub fn split_state(&self) -> BTreeMap<Mono, Poly> {
        let mut out: BTreeMap<Mono, Poly> = BTreeMap::new();
        for (m, &c) in &self.terms {
            let (mut s, mut p) = (ONE, ONE);
            for v in 0..NV {
                if var::is_state(v) {
                    s[v] = m[v];
                } else {
                    p[v] = m[v];
                }
            }
            out.entry(s).or_default().add_term(p, c);
        }
        out
    }

    /// The value at `x` (indexed by variable), in floating point.
    pub fn eval(&self, x: &[f64; NV]) -> f64 {
        self.terms
            .iter()
            .map(|(m, c)| {
                m.iter()
                    .enumerate()
                    .filter(|(_, &k)| k != 0)
                    .fold(c.to_f64(), |acc, (v, &k)| acc * x[v].powi(k as i32))
            })
            .sum()
    }
}

impl Add<&Poly> for Poly {
    type Output = Poly;
    fn add(mut self, o: &Poly) -> Poly {
        for (m, &c) in &o.terms {
            self.add_term(*m, c);
        }
        self
    }
}

impl Add for Poly {
    type Output = Poly;
    fn add(self, o: Poly) -> Poly {
        if self.len() >= o.len() {
            self + &o
        } else {
            o + &self
        }
    }
}

impl Add for &Poly {
    type Output = Poly;
    fn add(self, o: &Poly) -> Poly {
        self.clone() + o
    }
}

impl Neg for &Poly {
    type Output = Poly;
    fn neg(self) -> Poly {
        self.scale(-Rat::ONE)
    }
}

impl Neg for Poly {
    type Output = Poly;
    fn neg(self) -> Poly {
        -&self
    }
}

impl Sub<&Poly> for Poly {
    type Output = Poly;
    fn sub(mut self, o: &Poly) -> Poly {
        for (m, &c) in &o.terms {
            self.add_term(*m, -c);
        }
        self
    }
}

impl Sub for Poly {
    type Output = Poly;
    fn sub(self, o: Poly) -> Poly {
        self - &o
    }
}

impl Sub for &Poly {
    type Output = Poly;
    fn sub(self, o: &Poly) -> Poly {
        self.clone() - o
    }
}

impl Mul for &Poly {
    type Output = Poly;
    fn mul(self, o: &Poly) -> Poly {
        let mut r = Poly::zero();
        for (a, &ca) in &self.terms {
            for (b, &cb) in &o.terms {
                r.add_term(mono_mul(a, b), ca * cb);
            }
        }
        r
    }
}

impl Mul for Poly {
    type Output = Poly;
    fn mul(self, o: Poly) -> Poly {
        &self * &o
    }
}

impl fmt::Display for Poly {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.is_zero() {
            return f.write_str("0");
        }
        for (i, (m, c)) in self.terms.iter().enumerate() {
            if i > 0 {
                f.write_str(" + ")?;
            }
            write!(f, "{c}")?;
            for (v, &k) in m.iter().enumerate() {
                match k {
                    0 => {}
                    1 => write!(f, "*{}", var::name(v))?,
                    _ => write!(f, "*{}^{k}", var::name(v))?,
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::var::*;
    use super::*;

    #[test]
    fn ring_operations_and_cancellation() {
        let x = Poly::var(XI);
        let y = Poly::var(E);
        let p = (&x + &y) * (&x - &y);
        let q = x.pow(2) - y.pow(2);
        assert_eq!(p, q);
        assert!((&p - &q).is_zero());
        assert_eq!(p.len(), 2);
    }

    #[test]
    fn calculus() {
        // d/dxi (xi^3 l^-1) = 3 xi^2 / l; integral over [0, 1] of xi^2 = 1/3.
        let p = Poly::var_pow(XI, 3).mul_var(L, -1);
        assert_eq!(
            p.diff(XI),
            Poly::var_pow(XI, 2).mul_var(L, -1).scale(Rat::int(3))
        );
        assert_eq!(Poly::var_pow(XI, 2).integrate_unit(XI), Poly::frac(1, 3));
        let mut x = [0.0; NV];
        x[XI] = 0.5;
        x[L] = 2.0;
        assert!((p.eval(&x) - 0.0625).abs() < 1e-15);
    }

    #[test]
    fn state_split_separates_symbols() {
        let p = Poly::var(E).mul_var(EA, 1).mul_var(OMEGA, 2) + Poly::var(E).mul_var(EI, 1);
        let s = p.split_state();
        assert_eq!(s.len(), 2);
        let mut m = ONE;
        m[E] = 1;
        assert_eq!(s[&m], Poly::var(EI));
    }
}
