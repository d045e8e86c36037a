//! Model 4's strain-energy density: the complete Green-Lagrange strains of the element's
//! displacement field in a St Venant-Kirchhoff material, integrated over the cross-section, with
//! its first and second derivatives (FORMULATION.md §3, "Model 4").
//!
//! With `p = u_x,x = a + eta b`, `c = u_x,y`, `d = u_y,x` (`u_y,y = 0` for this element) the
//! strains are
//!
//! ```text
//! E_xx     = p + (p^2 + d^2) / 2   = m + eta B + eta^2 C,   m = a + (a^2 + d^2)/2,
//!                                                          B = b (1 + a),  C = b^2 / 2
//! gamma_xy = c + d + p c           = g + eta b c,           g = c (1 + a) + d
//! ```
//!
//! and over a section symmetric about its bending axis (`∫eta dA = ∫eta^3 dA = 0`,
//! `∫eta^2 dA = I / l^2`, `∫eta^4 dA = J4 / l^4`) the energy per unit length is
//!
//! ```text
//! W = E/2 [A m^2 + I/l^2 (B^2 + 2 m C) + J4/l^4 C^2] + kG/2 [A g^2 + I/l^2 b^2 c^2]
//! ```
//!
//! the section integral of `E/2 E_xx^2 + kG/2 gamma_xy^2`, a sum of squares. The membrane part
//! `m` is an argument of its own, so that the element can pass either its pointwise value or its
//! element mean (`Membrane::Averaged`) and apply the chain rule itself.

/// Section and material constants of the density, per element.
#[derive(Clone, Copy, Debug)]
pub(super) struct Constants {
    /// `E A`.
    pub e_a: f64,
    /// `E I / l^2`.
    pub e_i: f64,
    /// `E J4 / l^4`.
    pub e_j: f64,
    /// `kappa G A` (0 without shear).
    pub kg_a: f64,
    /// `kappa G I / l^2` (0 without shear or without the shear geometric part).
    pub kg_i: f64,
    /// Whether `gamma_xy` keeps its geometric part `p c` (otherwise `gamma = c + d`).
    pub shear_geometric: bool,
}

/// The density's value, gradient in `z = (a, b, c, d)` and in `m`, and second derivatives, at
/// one point; `m` held fixed in the `z` derivatives.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Density {
    pub w: f64,
    pub w_z: [f64; 4],
    pub w_m: f64,
    pub w_zz: [[f64; 4]; 4],
    /// `d^2 W / dm dz`.
    pub w_mz: [f64; 4],
    /// `d^2 W / dm^2`.
    pub w_mm: f64,
}

/// The pointwise membrane part `m = a + (a^2 + d^2) / 2` of `E_xx`.
#[inline]
pub(super) fn membrane(a: f64, d: f64) -> f64 {
    a + 0.5 * (a * a + d * d)
}

impl Constants {
    /// `W` and its derivatives at `(a, b, c, d)` with membrane part `m`.
    pub fn density(&self, [a, b, c, d]: [f64; 4], m: f64) -> Density {
        let Constants {
            e_a,
            e_i,
            e_j,
            kg_a,
            kg_i,
            shear_geometric,
        } = *self;
        let s = 1.0 + a;
        let b2 = b * b;
        // Shear: g = sc c + d with sc = 1 + a when the geometric part is kept.
        let sc = if shear_geometric { s } else { 1.0 };
        let g = sc * c + d;
        let w = 0.5 * e_a * m * m
            + 0.5 * e_i * (b2 * s * s + m * b2)
            + 0.125 * e_j * b2 * b2
            + 0.5 * kg_a * g * g
            + 0.5 * kg_i * b2 * c * c;
        let geo = if shear_geometric { 1.0 } else { 0.0 };
        let w_z = [
            e_i * b2 * s + geo * kg_a * g * c,
            e_i * (b * s * s + m * b) + 0.5 * e_j * b2 * b + kg_i * b * c * c,
            kg_a * g * sc + kg_i * b2 * c,
            kg_a * g,
        ];
        let w_aa = e_i * b2 + geo * kg_a * c * c;
        let w_ab = 2.0 * e_i * b * s;
        let w_ac = geo * kg_a * (c * sc + g);
        let w_ad = geo * kg_a * c;
        let w_bb = e_i * (s * s + m) + 1.5 * e_j * b2 + kg_i * c * c;
        let w_bc = 2.0 * kg_i * b * c;
        let w_cc = kg_a * sc * sc + kg_i * b2;
        let w_cd = kg_a * sc;
        let w_dd = kg_a;
        Density {
            w,
            w_z,
            w_m: e_a * m + 0.5 * e_i * b2,
            w_zz: [
                [w_aa, w_ab, w_ac, w_ad],
                [w_ab, w_bb, w_bc, 0.0],
                [w_ac, w_bc, w_cc, w_cd],
                [w_ad, 0.0, w_cd, w_dd],
            ],
            w_mz: [0.0, e_i * b, 0.0, 0.0],
            w_mm: e_a,
        }
    }

    /// The density with the pointwise membrane part `m(a, d)` substituted: value, gradient and
    /// Hessian in `z = (a, b, c, d)` by the chain rule (`dm/dz = (1 + a, 0, 0, d)`,
    /// `d^2 m/dz^2 = diag(1, 0, 0, 1)`).
    pub fn pointwise(&self, z: [f64; 4]) -> (f64, [f64; 4], [[f64; 4]; 4]) {
        let [a, _, _, d] = z;
        let k = self.density(z, membrane(a, d));
        let m_z = [1.0 + a, 0.0, 0.0, d];
        let mut grad = k.w_z;
        let mut hess = k.w_zz;
        for i in 0..4 {
            grad[i] += k.w_m * m_z[i];
            for j in 0..4 {
                hess[i][j] += k.w_mz[i] * m_z[j] + m_z[i] * k.w_mz[j] + k.w_mm * m_z[i] * m_z[j];
            }
        }
        hess[0][0] += k.w_m;
        hess[3][3] += k.w_m;
        (k.w, grad, hess)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn constants(shear_geometric: bool) -> Constants {
        Constants {
            e_a: 2.8e7,
            e_i: 9.1e4,
            e_j: 3.3e3,
            kg_a: 8.9e6,
            kg_i: 4.4e4,
            shear_geometric,
        }
    }

    /// The section integral by quadrature over a rectangle `eta in [-h, h]` whose moments are
    /// those of `k` (A = 1 per unit e_a, and so on): the closed form above must agree with
    /// integrating `E/2 E_xx^2 + kG/2 gamma^2` through the depth.
    #[test]
    fn density_is_the_section_integral_of_the_squared_strains() {
        // A rectangle of depth 2h and unit area: ∫eta^2 = h^2/3, ∫eta^4 = h^4/5.
        let h: f64 = 0.37;
        let (e, kg) = (3.0, 1.7);
        for shear_geometric in [true, false] {
            let k = Constants {
                e_a: e,
                e_i: e * h * h / 3.0,
                e_j: e * h.powi(4) / 5.0,
                kg_a: kg,
                kg_i: if shear_geometric {
                    kg * h * h / 3.0
                } else {
                    0.0
                },
                shear_geometric,
            };
            let [a, b, c, d] = [-0.21, 0.63, 0.17, -0.44];
            // The midpoint rule through the depth (unit area: weight 1/n per slice).
            let n = 200;
            let mut direct = 0.0;
            for i in 0..n {
                let eta = -h + (i as f64 + 0.5) * 2.0 * h / n as f64;
                let p = a + eta * b;
                let exx = p + 0.5 * (p * p + d * d);
                let gam = if shear_geometric {
                    c + d + p * c
                } else {
                    c + d
                };
                direct += (0.5 * e * exx * exx + 0.5 * kg * gam * gam) / n as f64;
            }
            let w = k.pointwise([a, b, c, d]).0;
            // The midpoint rule's error is O(1/n^2) of the integrand's curvature.
            assert!((w - direct).abs() < 1e-5 * direct, "{w} {direct}");
        }
    }

    #[test]
    fn derivatives_match_central_differences() {
        for shear_geometric in [true, false] {
            let k = constants(shear_geometric);
            let z = [-3.1e-3, 2.4e-2, 7.0e-3, -1.2e-2];
            let (_, grad, hess) = k.pointwise(z);
            for i in 0..4 {
                let h = 1e-6;
                let at = |dz: f64| {
                    let mut y = z;
                    y[i] += dz;
                    k.pointwise(y)
                };
                let (wp, gp, _) = at(h);
                let (wm, gm, _) = at(-h);
                let fd = (wp - wm) / (2.0 * h);
                assert!((grad[i] - fd).abs() <= 1e-6 * (1.0 + grad[i].abs()), "{i}");
                for j in 0..4 {
                    let fd = (gp[j] - gm[j]) / (2.0 * h);
                    let tol = 1e-6 * (1.0 + hess[i][j].abs());
                    assert!(
                        (hess[i][j] - fd).abs() <= tol,
                        "{i} {j}: {} {fd}",
                        hess[i][j]
                    );
                }
            }
        }
    }

    #[test]
    fn never_negative() {
        let k = constants(true);
        let mut x = 0.123_f64;
        for _ in 0..10_000 {
            let mut next = || {
                x = (x * 3.987 + 0.31).fract();
                (x - 0.5) * 6.0
            };
            let z = [next(), next(), next(), next()];
            assert!(k.pointwise(z).0 >= 0.0);
        }
    }
}
