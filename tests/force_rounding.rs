//! Rounding of the assembled elastic force on a fine mesh under a large, smooth deflection.
//!
//! The element forces are written in element-relative variables (differences of neighbouring
//! nodal values, rotations relative to the chord), so that no large nodal value enters a
//! product and the rounding error grows slowly with the element count. This test measures it
//! against an independent reference: the Euler-Bernoulli model-3 element force
//! `dU_e/de = l ∫ [(EA a + EA/2 d^2) da/de + EI kappa dkappa/de + (EA a d + EA/2 d^3) dd/de] dxi`
//! (Hermite cubics for `v`, linear `u`), integrated exactly as polynomials in `xi` and evaluated
//! in double-double arithmetic (about 32 significant digits) from the same `f64` inputs.
//!
//! The shape is a cantilever's static deflection curve with a 0.57 m tip (the benchmark's peak),
//! its inextensional foreshortening and a small centrifugal stretch. Measured
//! (`cargo test --release --test force_rounding -- --nocapture` prints the table), the largest
//! error over the coordinates relative to the largest force component:
//!
//! | elements | generated | numeric |
//! |---|---|---|
//! | 4 | 8.4e-15 | 1.1e-14 |
//! | 16 | 1.0e-14 | 1.4e-14 |
//! | 64 | 1.1e-14 | 1.5e-14 |
//! | 256 | 1.5e-14 | 1.4e-14 |
//! | 512 | 1.5e-14 | 1.5e-14 |
//!
//! independent of the element count. Two earlier forms grew with it: forces expanded in
//! absolute nodal coordinates (3.5e-14 at 4 elements, 1.4e-7 at 512: like the cube of the
//! count), and relative variables without the correction of the chord slope's rounding in
//! `psi - dv / l` (4.4e-13 at 256, 1.7e-12 at 512: like its square, because an end rotation
//! relative to the chord is of order `l` times the curvature, so an error of one ulp of `psi`
//! in it is relatively `n` times larger, and the assembly of neighbouring end moments cancels
//! another factor `n`).

use flexbeam::numeric::{Membrane, NumericBeam, NumericConfig};
use flexbeam::prelude::*;

beam_system! {
    struct Eb4 { elements: 4, shear: false, geometric_order: 2 }
    struct Eb16 { elements: 16, shear: false, geometric_order: 2 }
    struct Eb64 { elements: 64, shear: false, geometric_order: 2 }
    struct Eb256 { elements: 256, shear: false, geometric_order: 2 }
    struct Eb512 { elements: 512, shear: false, geometric_order: 2 }
}

/// A double-double number `hi + lo`, `|lo| <= ulp(hi) / 2`.
#[derive(Clone, Copy, Debug, Default)]
struct Dd {
    hi: f64,
    lo: f64,
}

fn two_sum(a: f64, b: f64) -> Dd {
    let s = a + b;
    let bb = s - a;
    Dd {
        hi: s,
        lo: (a - (s - bb)) + (b - bb),
    }
}

fn quick(hi: f64, lo: f64) -> Dd {
    let s = hi + lo;
    Dd {
        hi: s,
        lo: lo - (s - hi),
    }
}

impl Dd {
    fn from(x: f64) -> Dd {
        Dd { hi: x, lo: 0.0 }
    }
    fn add(self, o: Dd) -> Dd {
        let s = two_sum(self.hi, o.hi);
        let t = two_sum(self.lo, o.lo);
        let u = quick(s.hi, s.lo + t.hi);
        quick(u.hi, u.lo + t.lo)
    }
    fn neg(self) -> Dd {
        Dd {
            hi: -self.hi,
            lo: -self.lo,
        }
    }
    fn sub(self, o: Dd) -> Dd {
        self.add(o.neg())
    }
    fn mul(self, o: Dd) -> Dd {
        let p = self.hi * o.hi;
        let e = self.hi.mul_add(o.hi, -p);
        quick(p, e + (self.hi * o.lo + self.lo * o.hi))
    }
    fn div(self, o: Dd) -> Dd {
        let q1 = self.hi / o.hi;
        let r = self.sub(o.mul(Dd::from(q1)));
        let q2 = r.hi / o.hi;
        let r = r.sub(o.mul(Dd::from(q2)));
        let q3 = r.hi / o.hi;
        quick(q1, q2).add(Dd::from(q3))
    }
    fn to_f64(self) -> f64 {
        self.hi + self.lo
    }
}

/// A polynomial in `xi` with double-double coefficients (index = power).
type P = Vec<Dd>;

fn pmul(a: &P, b: &P) -> P {
    let mut c = vec![Dd::default(); a.len() + b.len() - 1];
    for (i, x) in a.iter().enumerate() {
        for (j, y) in b.iter().enumerate() {
            c[i + j] = c[i + j].add(x.mul(*y));
        }
    }
    c
}

fn padd(a: &P, b: &P) -> P {
    let mut c = vec![Dd::default(); a.len().max(b.len())];
    for (i, x) in a.iter().enumerate() {
        c[i] = c[i].add(*x);
    }
    for (i, y) in b.iter().enumerate() {
        c[i] = c[i].add(*y);
    }
    c
}

fn pscale(a: &P, s: Dd) -> P {
    a.iter().map(|x| x.mul(s)).collect()
}

/// `∫_0^1 p dxi`.
fn pint(p: &P) -> Dd {
    p.iter().enumerate().fold(Dd::default(), |acc, (k, c)| {
        acc.add(c.div(Dd::from(k as f64 + 1.0)))
    })
}

fn poly(c: &[f64]) -> P {
    c.iter().map(|&x| Dd::from(x)).collect()
}

/// The Euler-Bernoulli model-3 element force `dU_e/de` in double-double.
fn element_force(ea: f64, ei: f64, l: f64, e: &[f64; 6]) -> [Dd; 6] {
    let (ea, ei, l) = (Dd::from(ea), Dd::from(ei), Dd::from(l));
    let one = Dd::from(1.0);
    let il = one.div(l);
    let il2 = il.mul(il);
    // dd/de and dkappa/de (as polynomials in xi): d = v_x, kappa = v_xx.
    let z = poly(&[0.0]);
    let dd: [P; 6] = [
        z.clone(),
        pscale(&poly(&[0.0, -6.0, 6.0]), il),
        poly(&[1.0, -4.0, 3.0]),
        z.clone(),
        pscale(&poly(&[0.0, 6.0, -6.0]), il),
        poly(&[0.0, -2.0, 3.0]),
    ];
    let dk: [P; 6] = [
        z.clone(),
        pscale(&poly(&[-6.0, 12.0]), il2),
        pscale(&poly(&[-4.0, 6.0]), il),
        z.clone(),
        pscale(&poly(&[6.0, -12.0]), il2),
        pscale(&poly(&[-2.0, 6.0]), il),
    ];
    let ed: Vec<Dd> = e.iter().map(|&x| Dd::from(x)).collect();
    let mut d = z.clone();
    let mut kappa = z.clone();
    for j in 0..6 {
        d = padd(&d, &pscale(&dd[j], ed[j]));
        kappa = padd(&kappa, &pscale(&dk[j], ed[j]));
    }
    let a = ed[3].sub(ed[0]).mul(il);
    let d2 = pmul(&d, &d);
    let half = Dd::from(0.5);
    // Coefficients of da/de, dkappa/de and dd/de in the integrand.
    let fa = padd(&poly(&[0.0]), &pscale(&d2, ea.mul(half)));
    let fa = padd(&fa, &vec![ea.mul(a)]);
    let fk = pscale(&kappa, ei);
    let fd = padd(
        &pscale(&d, ea.mul(a)),
        &pscale(&pmul(&d2, &d), ea.mul(half)),
    );
    let da = [
        il.neg(),
        Dd::default(),
        Dd::default(),
        il,
        Dd::default(),
        Dd::default(),
    ];
    std::array::from_fn(|j| {
        let integrand = padd(
            &padd(&pscale(&fa, da[j]), &pmul(&fk, &dk[j])),
            &pmul(&fd, &dd[j]),
        );
        l.mul(pint(&integrand))
    })
}

/// The assembled reference `dU/dq` in double-double, rounded to `f64`.
fn reference_force(p: &BeamParams, elements: usize, q: &[f64]) -> Vec<f64> {
    let l = p.length / elements as f64;
    let (ea, ei) = (
        p.youngs_modulus * p.area,
        p.youngs_modulus * p.second_moment,
    );
    let mut out = vec![Dd::default(); q.len()];
    for k in 0..elements {
        let mut e = [0.0; 6];
        if k > 0 {
            e[..3].copy_from_slice(&q[3 * k - 3..3 * k]);
        }
        e[3..].copy_from_slice(&q[3 * k..3 * k + 3]);
        let fe = element_force(ea, ei, l, &e);
        for (a, f) in fe.iter().enumerate() {
            if let Some(g) = (3 * k + a).checked_sub(3) {
                out[g] = out[g].add(*f);
            }
        }
    }
    out.iter().map(|x| x.to_f64()).collect()
}

/// A smooth large deflection: `v = tip (3 s^2 - s^3) / 2`, `s = x / L`, its slope, and
/// `u = stretch x - 1/2 ∫ v_x^2` (inextensional foreshortening plus a centrifugal stretch).
fn smooth_state(p: &BeamParams, elements: usize) -> Vec<f64> {
    let (len, tip, stretch) = (p.length, -0.57, 1e-4);
    let mut q = Vec::with_capacity(3 * elements);
    for i in 1..=elements {
        let s = i as f64 / elements as f64;
        let v = tip * (3.0 * s * s - s * s * s) / 2.0;
        let psi = tip * (6.0 * s - 3.0 * s * s) / (2.0 * len);
        // ∫_0^x v_x^2 dx with v_x = c (2 s - s^2), c = 3 tip / (2 L): c^2 L (4/3 s^3 - s^4 + s^5/5).
        let c = 1.5 * tip / len;
        let fore = c * c * len * (4.0 / 3.0 * s.powi(3) - s.powi(4) + s.powi(5) / 5.0);
        q.extend([stretch * s * len - 0.5 * fore, v, psi]);
    }
    q
}

/// `max |f - f_ref| / max |f_ref|`.
fn relative_error(f: &[f64], reference: &[f64]) -> f64 {
    let scale = reference.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    f.iter()
        .zip(reference)
        .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()))
        / scale
}

/// `-f` of `M q'' = f` at rest in a frame at rest: the elastic force `dU/dq`.
fn elastic_force<S: OdeSystem>(sys: &mut S, q: &[f64]) -> Vec<f64> {
    let n = q.len();
    let mut y = q.to_vec();
    y.resize(2 * n, 0.0);
    let mut f = vec![0.0; 2 * n];
    sys.rhs(0.0, &y, &mut f);
    f[n..].iter().map(|x| -x).collect()
}

fn at_rest() -> Rotation {
    flexbeam::rotation::custom(|_| Kinematics::default())
}

fn errors<S: OdeSystem>(generated: S, elements: usize) -> (f64, f64) {
    let p = BeamParams::default();
    let q = smooth_state(&p, elements);
    let reference = reference_force(&p, elements, &q);
    let mut generated = generated;
    let g = relative_error(&elastic_force(&mut generated, &q), &reference);
    let mut num = NumericBeam::new(NumericConfig {
        elements,
        shear: false,
        rotation: at_rest(),
        membrane: Membrane::Paper,
        ..NumericConfig::default()
    })
    .unwrap();
    let n = relative_error(&elastic_force(&mut num, &q), &reference);
    (g, n)
}

#[test]
fn force_rounding_does_not_grow_with_the_element_count() {
    let rows = [
        (
            4,
            errors(Eb4::default().with_rotation(at_rest()).unwrap(), 4),
        ),
        (
            16,
            errors(Eb16::default().with_rotation(at_rest()).unwrap(), 16),
        ),
        (
            64,
            errors(Eb64::default().with_rotation(at_rest()).unwrap(), 64),
        ),
        (
            256,
            errors(Eb256::default().with_rotation(at_rest()).unwrap(), 256),
        ),
        (
            512,
            errors(Eb512::default().with_rotation(at_rest()).unwrap(), 512),
        ),
    ];
    println!("| elements | generated | numeric |");
    for (n, (g, num)) in rows {
        println!("| {n} | {g:.1e} | {num:.1e} |");
        // The measured errors are 38 to 68 eps at every size; 200 eps leaves a margin of 3
        // and fails for either growing form (7,700 eps and 6e8 eps at 512 elements).
        let bound = 200.0 * f64::EPSILON;
        assert!(g <= bound, "generated, {n} elements: {g:e} > {bound:e}");
        assert!(num <= bound, "numeric, {n} elements: {num:e} > {bound:e}");
    }
}

/// The generated right-hand side against the numeric formalism's at the benchmark's peak
/// deflection: the smooth 0.57 m shape at t = 7 s of the spin-up (rate, acceleration, Coriolis
/// and centrifugal terms active), 256 Euler-Bernoulli model-3 elements.
#[test]
fn generated_and_numeric_agree_on_a_fine_mesh() {
    let elements = 256;
    let p = BeamParams::default();
    let q = smooth_state(&p, elements);
    let n = q.len();
    let mut y = q.clone();
    // Velocities of a smooth shape too (the tip moving at 0.1 m/s).
    y.extend(q.iter().map(|x| 0.2 * x));
    let (mut fg, mut fnum) = (vec![0.0; 2 * n], vec![0.0; 2 * n]);
    Eb256::default().rhs(7.0, &y, &mut fg);
    let mut num = NumericBeam::new(NumericConfig {
        elements,
        shear: false,
        ..NumericConfig::default()
    })
    .unwrap();
    num.rhs(7.0, &y, &mut fnum);
    let err = relative_error(&fg[n..], &fnum[n..]);
    println!("256 elements at t = 7 s: generated against numeric {err:.1e} of the force");
    // Measured 9.3e-15 (42 eps): each formalism's force is within 200 eps of the exact one
    // (above), and so are their accelerations of each other; the chord slopes' former
    // rounding, 4.4e-13 here, would fail.
    let bound = 200.0 * f64::EPSILON;
    assert!(err <= bound, "{err:e} > {bound:e}");
}
