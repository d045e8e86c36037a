//! Element-level quantities of the numeric formalism, by Gauss quadrature along the element and
//! exact integration over the cross-section (FORMULATION.md §3-4).
//!
//! Over the section, `∫1 dA = A`, `∫eta dA = 0`, `∫eta^2 dA = I / l^2`; the energies of models
//! 1-3 contain no higher power of `eta`, model 4's the fourth, `∫eta^4 dA = J4 / l^4`. Along the element, every integrand is a polynomial in `xi` of degree at
//! most 8 (the quartic term `(u_y,x)^4` has `u_y,x` quadratic), so five Gauss-Legendre points
//! (exact to degree 9) integrate everything exactly.
//!
//! With `a = u_x,x` on the axis, `b` its `eta` coefficient, `c = u_x,y` and `d = u_y,x`, the
//! strain energy per unit length integrated over the section is
//!
//! ```text
//! W = E/2 (A a^2 + I/l^2 b^2)                      U_E
//!   + kG/2 A (c + d)^2                             U_S     (shear only)
//!   + E/2 A a d^2                                  U_nl11  (order >= 1)
//!   + kG A a (c^2 + c d)                           U_nl12  (order >= 1, shear only, unless left out)
//!   + E/8 A d^4                                    U_nl2   (order 2)
//! ```
//!
//! With [`Membrane::Averaged`] the quartic term is `E A l / 8 (mean d^2)^2` per element instead
//! of `E/8 A ∫d^4`, see [`Membrane`].
//!
//! Model 4 ([`GEOMETRIC_ORDER_FULL`]) keeps the complete Green-Lagrange strains; its density is
//! in the `green_lagrange` module, and `Membrane::Averaged` replaces the membrane part of its
//! `E_xx` by the element mean.

// Index loops over the six element coordinates mirror the index notation of the formulas.
#![allow(clippy::needless_range_loop)]

use super::green_lagrange::Constants;
use super::shape::{shape_at, ShapeAt};
use crate::params::BeamParams;
use crate::section::ElementSection;

/// The `geometric_order` of model 4: the complete Green-Lagrange strains, not truncated
/// (FORMULATION.md §3, "Model 4"). Orders 0, 1, 2 are the paper's models 1, 2, 3.
pub const GEOMETRIC_ORDER_FULL: u8 = 3;

/// Five-point Gauss-Legendre rule on `[0, 1]`.
pub(crate) const GAUSS5: [(f64, f64); 5] = {
    const X: [f64; 3] = [0.0, 0.538_469_310_105_683_1, 0.906_179_845_938_664];
    const W: [f64; 3] = [
        0.568_888_888_888_888_9,
        0.478_628_670_499_366_5,
        0.236_926_885_056_189_1,
    ];
    [
        (0.5 * (1.0 - X[2]), 0.5 * W[2]),
        (0.5 * (1.0 - X[1]), 0.5 * W[1]),
        (0.5, 0.5 * W[0]),
        (0.5 * (1.0 + X[1]), 0.5 * W[1]),
        (0.5 * (1.0 + X[2]), 0.5 * W[2]),
    ]
};

/// How model 3 treats the membrane strain `eps = u_x,x + (u_y,x)^2 / 2` inside an element.
///
/// Model 3's axial energy is `E A / 2 ∫eps^2` (the cubic and quartic terms of FORMULATION.md §3
/// complete the square). The paper's element interpolates `u_x` linearly, so `u_x,x` is constant
/// in an element while `(u_y,x)^2 / 2` is quartic: `eps` cannot vanish in inextensional bending,
/// and the leftover membrane energy, paid at `E A`, locks the element.
///
/// `Averaged` replaces `eps` by its element mean `mean(eps) = u_x,x + mean((u_y,x)^2) / 2`. Since
/// `u_x,x` is constant per element, only the quartic term changes: `E A l / 8 (mean d^2)^2`
/// instead of `E A / 8 ∫d^4`. Inextensional bending then costs no membrane energy
/// (`u_x,x = -mean(d^2)/2` is representable). It is consistent: as `l -> 0`, `d` tends to a
/// constant on each element and the two forms coincide (their difference is the element
/// variance of `d^2`, O(l^2)). It costs one scalar per element more than the paper's form and
/// no extra unknowns. Models 1 and 2 are unchanged by it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Membrane {
    /// The paper's model 3 (pointwise quartic term).
    #[default]
    Paper,
    /// Element-averaged membrane strain in the quartic term (locking-free).
    Averaged,
}

/// Which strain-energy terms an element keeps.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Terms {
    /// Timoshenko shear (`U_S`, `U_nl12`, `phi > 0`).
    pub shear: bool,
    /// Geometric order 0, 1, 2 (the paper's models 1, 2, 3) or [`GEOMETRIC_ORDER_FULL`]
    /// (model 4).
    pub order: u8,
    /// Membrane strain treatment of the quartic term (order 2) or of the membrane part of
    /// `E_xx` (model 4).
    pub membrane: Membrane,
    /// Whether the shear geometric term `U_nl12` is kept (orders >= 1 with shear); for model 4,
    /// whether `gamma_xy` keeps its geometric part `u_x,x u_x,y`. The paper's models keep it;
    /// leaving it out is a diagnostic variant (see `NumericConfig`).
    pub shear_geometric: bool,
}

impl Terms {
    /// Whether the quartic term is evaluated pointwise (the paper's form).
    fn pointwise_quartic(&self) -> bool {
        self.order == 2 && self.membrane == Membrane::Paper
    }

    /// Whether the quartic term uses the element-averaged `d^2`.
    fn averaged_quartic(&self) -> bool {
        self.order == 2 && self.membrane == Membrane::Averaged
    }

    /// Whether the element carries one axial force: the averaged membrane of models 3 and 4.
    pub fn one_axial_force(&self) -> bool {
        self.order >= 2 && self.membrane == Membrane::Averaged
    }

    /// Whether this is model 4.
    fn full(&self) -> bool {
        self.order == GEOMETRIC_ORDER_FULL
    }
}

/// An element's coordinates relative to its chord: `er = [0, 0, psi_a - chord, u_b - u_a, 0,
/// psi_b - chord]` and the chord slope `(v_b - v_a) / l`.
struct Relative {
    er: [f64; 6],
    chord: f64,
}

/// The section's properties at one Gauss point.
#[derive(Clone, Copy, Debug)]
struct Point {
    e_a: f64,
    e_i: f64,
    kg_a: f64,
    rho_a: f64,
    rho_i: f64,
    /// Model 4's density constants (used only by model 4).
    full: Constants,
}

/// Section and material constants of one element, and its shape functions at the Gauss points.
#[derive(Clone, Debug)]
pub struct Element {
    /// Element length.
    pub l: f64,
    /// Shear parameter (0 without shear).
    pub phi: f64,
    /// The element mean of `E A` (what the averaged quartic term of model 3 takes).
    e_a: f64,
    terms: Terms,
    /// Whether the sections turn rigidly in the kinetic energy (no `omega^2/2 rho I psi^2`
    /// from the linearised section rotation; the chord-frame formulation).
    rigid_sections: bool,
    gauss: [(f64, ShapeAt); 5],
    /// The section at each Gauss point: linear along the element (its [`ElementSection`]).
    points: [Point; 5],
}

#[inline]
fn dot(n: &[f64; 6], e: &[f64; 6]) -> f64 {
    n[0] * e[0] + n[1] * e[1] + n[2] * e[2] + n[3] * e[3] + n[4] * e[4] + n[5] * e[5]
}

impl Element {
    /// An element of length `l` of the uniform beam `p` keeping `terms`.
    pub fn new(p: &BeamParams, l: f64, terms: Terms) -> Self {
        Self::with_section(&ElementSection::uniform(p, l), l, terms)
    }

    /// An element of length `l` with the section `sec` (linear along it) keeping `terms`.
    pub fn with_section(sec: &ElementSection, l: f64, terms: Terms) -> Self {
        let phi = if terms.shear { sec.phi } else { 0.0 };
        let gauss = GAUSS5.map(|(xi, w)| (w, shape_at(xi, l, phi)));
        let il2 = 1.0 / (l * l);
        let points = GAUSS5.map(|(xi, _)| {
            let at = |pair: [f64; 2]| ElementSection::at(pair, xi);
            let kg_a = at(sec.kga);
            Point {
                e_a: at(sec.ea),
                e_i: at(sec.ei),
                kg_a,
                rho_a: at(sec.rho_a),
                rho_i: at(sec.rho_i),
                full: Constants {
                    e_a: at(sec.ea),
                    e_i: at(sec.ei) * il2,
                    e_j: at(sec.ej4) * il2 * il2,
                    kg_a: if terms.shear { kg_a } else { 0.0 },
                    kg_i: if terms.shear && terms.shear_geometric {
                        at(sec.kgi) * il2
                    } else {
                        0.0
                    },
                    shear_geometric: terms.shear_geometric,
                },
            }
        });
        Element {
            l,
            phi,
            e_a: sec.ea[0],
            terms,
            rigid_sections: false,
            gauss,
            points,
        }
    }

    /// The `E A` of `U_nl11 = E A / 2 int u_x,x (u_y,x)^2`: the Gauss point's, but with the
    /// averaged membrane of model 3 the element's mean, as in its quartic term. With the
    /// pointwise `E A` there and the mean in `E A l / 8 (mean d^2)^2`, the axial energy of a
    /// varying section is no square: minimised over the constant `u_x,x` it is
    /// `l / (8 EA_m) (EA_m^2 Y^2 - X^2)` (`X = int E A d^2`, `Y = int d^2`), negative and quartic
    /// in the slope `d` wherever `E A` is larger where the slope is, so the energy is unbounded
    /// below. With the mean it is `E A_m l / 2 (u_x,x + Y / 2)^2`.
    #[inline]
    fn membrane_ea(&self, pt: &Point) -> f64 {
        if self.terms.averaged_quartic() {
            self.e_a
        } else {
            pt.e_a
        }
    }

    /// The strain-energy terms the element keeps.
    pub fn terms(&self) -> Terms {
        self.terms
    }

    /// The element with rigidly turning sections in its kinetic energy: the centrifugal term of
    /// `int rho |s|^2 dV` no longer contains the `rho I psi^2` of the linearised section
    /// rotation `u_x = -y psi` (FORMULATION.md §3, "Strains in the chord frame").
    pub fn with_rigid_sections(mut self, rigid: bool) -> Self {
        self.rigid_sections = rigid;
        self
    }

    /// Whether the sections turn rigidly in the kinetic energy.
    pub fn rigid_sections(&self) -> bool {
        self.rigid_sections
    }

    /// The element's coordinates relative to its chord, from which the strains are taken.
    ///
    /// The strains are evaluated relative to the element's chord: the shape functions reproduce a
    /// rigid translation and a (linearised) rigid rotation exactly, under which `a` and `b` do
    /// not change while `c` and `d` change by `-theta` and `+theta`. So with the chord slope
    /// `theta_c = (v_b - v_a) / l` and the relative coordinates
    /// `e_r = [0, 0, psi_a - theta_c, u_b - u_a, 0, psi_b - theta_c]`, the strains are those of
    /// `e_r` plus `theta_c` in `c` and `d` (`psi - theta_c` corrected for the rounding of
    /// `theta_c`). The result is the same function; it is evaluated
    /// without the cancellation of large, nearly equal nodal values that a fine mesh on a large
    /// deflection would otherwise suffer (see `tests/force_rounding.rs`).
    #[inline]
    fn relative(&self, e: &[f64; 6]) -> Relative {
        let il = 1.0 / self.l;
        let dv = e[4] - e[1];
        let chord = dv * il;
        // The chord slope's rounding error, from its exact remainder: the rotations relative
        // to the chord keep their relative accuracy however small they are.
        let rem = (-chord).mul_add(self.l, dv) * il;
        Relative {
            er: [
                0.0,
                0.0,
                (e[2] - chord) - rem,
                e[3] - e[0],
                0.0,
                (e[5] - chord) - rem,
            ],
            chord,
        }
    }

    /// Strains `(a, b, c, d)` at a Gauss point from the element's [`relative`](Self::relative)
    /// coordinates.
    #[inline]
    fn strains(&self, s: &ShapeAt, r: &Relative) -> (f64, f64, f64, f64) {
        let il = 1.0 / self.l;
        (
            dot(&s.dnx0, &r.er) * il,
            dot(&s.dnx1, &r.er) * il,
            dot(&s.nx1, &r.er) * il - r.chord,
            dot(&s.dny, &r.er) * il + r.chord,
        )
    }

    /// Strain energy of the element.
    pub fn energy(&self, e: &[f64; 6]) -> f64 {
        if self.terms.full() {
            return self.full_energy(e);
        }
        let r = self.relative(e);
        let Terms { shear, order, .. } = self.terms;
        let il2 = 1.0 / (self.l * self.l);
        let mut u = 0.0;
        let mut mean_d2 = 0.0;
        for ((w, s), pt) in self.gauss.iter().zip(&self.points) {
            let (a, b, c, d) = self.strains(s, &r);
            let mut dens = 0.5 * (pt.e_a * a * a + pt.e_i * il2 * b * b);
            if shear {
                dens += 0.5 * pt.kg_a * (c + d) * (c + d);
            }
            if order >= 1 {
                dens += 0.5 * self.membrane_ea(pt) * a * d * d;
                if shear && self.terms.shear_geometric {
                    dens += pt.kg_a * a * (c * c + c * d);
                }
            }
            if self.terms.pointwise_quartic() {
                dens += 0.125 * pt.e_a * d * d * d * d;
            }
            mean_d2 += w * d * d;
            u += w * dens;
        }
        if self.terms.averaged_quartic() {
            u += 0.125 * self.e_a * mean_d2 * mean_d2;
        }
        u * self.l
    }

    /// Adds the internal force `dU/de` of the element to `out`.
    pub fn add_internal_force(&self, e: &[f64; 6], out: &mut [f64; 6]) {
        if self.terms.full() {
            return self.add_full_force(e, out);
        }
        let r = self.relative(e);
        let Terms { shear, order, .. } = self.terms;
        let il2 = 1.0 / (self.l * self.l);
        // mean(d^2) and mean(d dny), for the averaged quartic term.
        let (mut mean_d2, mut mean_d_dny) = (0.0, [0.0; 6]);
        for ((w, s), pt) in self.gauss.iter().zip(&self.points) {
            let (a, b, c, d) = self.strains(s, &r);
            // dW/da, dW/db, dW/dc, dW/dd.
            let mut fa = pt.e_a * a;
            let fb = pt.e_i * il2 * b;
            let (mut fc, mut fd) = (0.0, 0.0);
            if shear {
                fc += pt.kg_a * (c + d);
                fd += pt.kg_a * (c + d);
            }
            if order >= 1 {
                let ea = self.membrane_ea(pt);
                fa += 0.5 * ea * d * d;
                fd += ea * a * d;
                if shear && self.terms.shear_geometric {
                    fa += pt.kg_a * (c * c + c * d);
                    fc += pt.kg_a * a * (2.0 * c + d);
                    fd += pt.kg_a * a * c;
                }
            }
            if self.terms.pointwise_quartic() {
                fd += 0.5 * pt.e_a * d * d * d;
            }
            if self.terms.averaged_quartic() {
                mean_d2 += w * d * d;
                for j in 0..6 {
                    mean_d_dny[j] += w * d * s.dny[j];
                }
            }
            // d(a, b, c, d)/de = (dnx0, dnx1, nx1, dny) / l; the element integral carries a factor l.
            let k = *w;
            for j in 0..6 {
                out[j] += k * (fa * s.dnx0[j] + fb * s.dnx1[j] + fc * s.nx1[j] + fd * s.dny[j]);
            }
        }
        if self.terms.averaged_quartic() {
            // d/de [E A l / 8 (mean d^2)^2] = E A / 2 mean(d^2) mean(d dny).
            for j in 0..6 {
                out[j] += 0.5 * self.e_a * mean_d2 * mean_d_dny[j];
            }
        }
    }

    /// Adds the tangent stiffness `d^2 U / de^2` of the element to `out`.
    pub fn add_tangent(&self, e: &[f64; 6], out: &mut [[f64; 6]; 6]) {
        if self.terms.full() {
            return self.add_full_tangent(e, out);
        }
        let r = self.relative(e);
        let Terms { shear, order, .. } = self.terms;
        let il = 1.0 / self.l;
        let il2 = il * il;
        let (mut mean_d2, mut mean_d_dny, mut mean_dny_dny) = (0.0, [0.0; 6], [[0.0; 6]; 6]);
        for ((w, s), pt) in self.gauss.iter().zip(&self.points) {
            let (a, _, c, d) = self.strains(s, &r);
            // Hessian of W in (a, b, c, d).
            let mut h = [[0.0; 4]; 4];
            h[0][0] = pt.e_a;
            h[1][1] = pt.e_i * il2;
            if shear {
                for (i, j) in [(2, 2), (2, 3), (3, 2), (3, 3)] {
                    h[i][j] += pt.kg_a;
                }
            }
            if order >= 1 {
                let ea = self.membrane_ea(pt);
                h[0][3] += ea * d;
                h[3][0] += ea * d;
                h[3][3] += ea * a;
                if shear && self.terms.shear_geometric {
                    h[0][2] += pt.kg_a * (2.0 * c + d);
                    h[2][0] += pt.kg_a * (2.0 * c + d);
                    h[0][3] += pt.kg_a * c;
                    h[3][0] += pt.kg_a * c;
                    h[2][2] += 2.0 * pt.kg_a * a;
                    h[2][3] += pt.kg_a * a;
                    h[3][2] += pt.kg_a * a;
                }
            }
            if self.terms.pointwise_quartic() {
                h[3][3] += 1.5 * pt.e_a * d * d;
            }
            if self.terms.averaged_quartic() {
                mean_d2 += w * d * d;
                for i in 0..6 {
                    mean_d_dny[i] += w * d * s.dny[i];
                    for j in 0..6 {
                        mean_dny_dny[i][j] += w * s.dny[i] * s.dny[j];
                    }
                }
            }
            // The strains are (dnx0, dnx1, nx1, dny) . e / l; the integral over the element
            // carries a factor l, so the net factor is w / l.
            add_congruence(&h, s, w * il, out);
        }
        if self.terms.averaged_quartic() {
            // Hessian of E A l / 8 (mean d^2)^2 with d = dny . e / l.
            for i in 0..6 {
                for j in 0..6 {
                    out[i][j] += self.e_a
                        * il
                        * (mean_d_dny[i] * mean_d_dny[j] + 0.5 * mean_d2 * mean_dny_dny[i][j]);
                }
            }
        }
    }

    /// Model 4's strains `z = (a, b, c, d)` at the five Gauss points, and the element-mean
    /// membrane part `mean(m) = a + a^2/2 + mean(d^2)/2` (`a` is constant in the element).
    fn full_strains(&self, e: &[f64; 6]) -> ([[f64; 4]; 5], f64) {
        let r = self.relative(e);
        let mut z = [[0.0; 4]; 5];
        let mut mean_d2 = 0.0;
        for (g, (w, s)) in self.gauss.iter().enumerate() {
            let (a, b, c, d) = self.strains(s, &r);
            z[g] = [a, b, c, d];
            mean_d2 += w * d * d;
        }
        let a = z[0][0];
        (z, a + 0.5 * (a * a + mean_d2))
    }

    fn averaged(&self) -> bool {
        self.terms.membrane == Membrane::Averaged
    }

    /// Model 4's strain energy `l ∫ W dxi`.
    fn full_energy(&self, e: &[f64; 6]) -> f64 {
        let (z, mean_m) = self.full_strains(e);
        let mut u = 0.0;
        for (g, (w, _)) in self.gauss.iter().enumerate() {
            u += w * if self.averaged() {
                self.points[g].full.density(z[g], mean_m).w
            } else {
                self.points[g].full.pointwise(z[g]).0
            };
        }
        u * self.l
    }

    /// `d mean(m) / de` times `l`: `(1 + a) dnx0 + sum_h w_h d_h dny_h`.
    fn mean_membrane_gradient(&self, z: &[[f64; 4]; 5]) -> [f64; 6] {
        let mut m_e = [0.0; 6];
        for (g, (w, s)) in self.gauss.iter().enumerate() {
            for j in 0..6 {
                m_e[j] += w * z[g][3] * s.dny[j];
            }
        }
        let s = &self.gauss[0].1;
        for j in 0..6 {
            m_e[j] += (1.0 + z[0][0]) * s.dnx0[j];
        }
        m_e
    }

    /// Model 4's internal force `dU/de`.
    fn add_full_force(&self, e: &[f64; 6], out: &mut [f64; 6]) {
        let (z, mean_m) = self.full_strains(e);
        // With the averaged membrane, `m` is one variable of the element: sum_g w_g dW/dm.
        let mut w_m = 0.0;
        for (g, (w, s)) in self.gauss.iter().enumerate() {
            let grad = if self.averaged() {
                let k = self.points[g].full.density(z[g], mean_m);
                w_m += w * k.w_m;
                k.w_z
            } else {
                self.points[g].full.pointwise(z[g]).1
            };
            // d z / de = (dnx0, dnx1, nx1, dny) / l; the element integral carries a factor l.
            for j in 0..6 {
                out[j] += w
                    * (grad[0] * s.dnx0[j]
                        + grad[1] * s.dnx1[j]
                        + grad[2] * s.nx1[j]
                        + grad[3] * s.dny[j]);
            }
        }
        if self.averaged() {
            let m_e = self.mean_membrane_gradient(&z);
            for j in 0..6 {
                out[j] += w_m * m_e[j];
            }
        }
    }

    /// Model 4's tangent stiffness `d^2 U / de^2`.
    fn add_full_tangent(&self, e: &[f64; 6], out: &mut [[f64; 6]; 6]) {
        let (z, mean_m) = self.full_strains(e);
        let il = 1.0 / self.l;
        // Averaged membrane: sum_g w_g dW/dm, sum_g w_g d2W/dm2, and the row
        // sum_g w_g (d2W/dm dz . dz/de) l.
        let (mut w_m, mut w_mm, mut w_me) = (0.0, 0.0, [0.0; 6]);
        for (g, (w, s)) in self.gauss.iter().enumerate() {
            let hess = if self.averaged() {
                let k = self.points[g].full.density(z[g], mean_m);
                w_m += w * k.w_m;
                w_mm += w * k.w_mm;
                for j in 0..6 {
                    w_me[j] += w
                        * (k.w_mz[0] * s.dnx0[j]
                            + k.w_mz[1] * s.dnx1[j]
                            + k.w_mz[2] * s.nx1[j]
                            + k.w_mz[3] * s.dny[j]);
                }
                k.w_zz
            } else {
                self.points[g].full.pointwise(z[g]).2
            };
            add_congruence(&hess, s, w * il, out);
        }
        if self.averaged() {
            // U = l sum_g w_g W(z_g, m) with m = mean(m)(e): the cross terms with dm/de
            // (= m_e / l), its square, and W_m times d2m/de2 = (dnx0 dnx0^T +
            // sum_h w_h dny_h dny_h^T) / l^2.
            let m_e = self.mean_membrane_gradient(&z);
            let s0 = &self.gauss[0].1;
            for i in 0..6 {
                for j in 0..6 {
                    let mut second = s0.dnx0[i] * s0.dnx0[j];
                    for (w, s) in &self.gauss {
                        second += w * s.dny[i] * s.dny[j];
                    }
                    out[i][j] += il
                        * (w_me[i] * m_e[j]
                            + m_e[i] * w_me[j]
                            + w_mm * m_e[i] * m_e[j]
                            + w_m * second);
                }
            }
        }
    }

    /// Adds the element's consistent mass matrix `∫rho N^T N dV` (with rotary inertia) to `out`.
    pub fn add_mass(&self, out: &mut [[f64; 6]; 6]) {
        let il2 = 1.0 / (self.l * self.l);
        for ((w, s), pt) in self.gauss.iter().zip(&self.points) {
            let k = w * self.l;
            for i in 0..6 {
                for j in 0..6 {
                    out[i][j] += k
                        * (pt.rho_a * (s.nx0[i] * s.nx0[j] + s.ny[i] * s.ny[j])
                            + pt.rho_i * il2 * s.nx1[i] * s.nx1[j]);
                }
            }
        }
    }

    /// Adds the inertial generalized force of the element in the floating frame,
    /// `∫rho N^T [w^2 s - alpha B^T s - 2 w B^T ds/dt] dV`, to `out`, where `x_a` is the element's
    /// undeformed start coordinate and `w`, `alpha` the frame's rate and acceleration.
    ///
    /// It gathers the centrifugal (`w^2 (S0 + M q)`), Euler (`-alpha (R0 + Gh q)`) and Coriolis
    /// (`-2 w Gh q'`) terms of FORMULATION.md §4.
    pub fn add_inertial_force(
        &self,
        x_a: f64,
        w: f64,
        alpha: f64,
        e: &[f64; 6],
        ed: &[f64; 6],
        out: &mut [f64; 6],
    ) {
        let (l, w2) = (self.l, w * w);
        let il2 = 1.0 / (l * l);
        for ((wg, s), pt) in self.gauss.iter().zip(&self.points) {
            let xi_pos = x_a + self.l * gauss_xi(s);
            let (ux0, ux1, uy) = (dot(&s.nx0, e), dot(&s.nx1, e), dot(&s.ny, e));
            let (vx0, vy) = (dot(&s.nx0, ed), dot(&s.ny, ed));
            // s = (x0 + ux0 + eta ux1, eta l + uy), ds/dt = (vx0 + eta vx1, vy);
            // g = w^2 s - alpha B^T s - 2 w B^T ds/dt with B^T v = (-v_y, v_x).
            let gx0 = w2 * (xi_pos + ux0) + alpha * uy + 2.0 * w * vy;
            let section = if self.rigid_sections { 0.0 } else { w2 * ux1 };
            let gx1 = section + alpha * l;
            let gy0 = w2 * uy - alpha * (xi_pos + ux0) - 2.0 * w * vx0;
            let k = wg * l;
            for j in 0..6 {
                out[j] += k
                    * (pt.rho_a * (s.nx0[j] * gx0 + s.ny[j] * gy0)
                        + pt.rho_i * il2 * s.nx1[j] * gx1);
            }
        }
    }
}

/// Adds `k G^T H G` to `out`, where the rows of `G` are the strain rows `(dnx0, dnx1, nx1, dny)`
/// of the Gauss point `s`.
fn add_congruence(h: &[[f64; 4]; 4], s: &ShapeAt, k: f64, out: &mut [[f64; 6]; 6]) {
    let g = [&s.dnx0, &s.dnx1, &s.nx1, &s.dny];
    for i in 0..6 {
        for j in 0..6 {
            let mut v = 0.0;
            for (p, hp) in h.iter().enumerate() {
                for (q, hpq) in hp.iter().enumerate() {
                    if *hpq != 0.0 {
                        v += g[p][i] * hpq * g[q][j];
                    }
                }
            }
            out[i][j] += k * v;
        }
    }
}

/// The `xi` of a Gauss point, recovered from its axial shape function `nx0 = [1 - xi, .., xi, ..]`.
#[inline]
fn gauss_xi(s: &ShapeAt) -> f64 {
    s.nx0[3]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Model 3 with the averaged membrane on a tapered element (E A twice as large at one end
    /// as at the other): the axial energy is `E A_m l / 2 (u_x,x + mean d^2 / 2)^2`, so over
    /// the tip's axial displacement the energy's minimum is the bending energy alone, however
    /// large the slopes. With the Gauss points' `E A` in `U_nl11` it was unbounded below: for
    /// the slopes below, growing towards the stiff end, the minimum over `u` was already
    /// negative at a scale of 0.5 (slopes up to 1 rad): -1.3e5 J, against a bending energy of
    /// 7e3 J (measured by a scan of `u` with that `E A` restored).
    #[test]
    fn the_averaged_membrane_is_bounded_below_on_a_taper() {
        let p = BeamParams::default();
        let l = 1.0;
        let mut sec = ElementSection::uniform(&p, l);
        let ea = sec.ea[0];
        sec.ea = [ea, 2.0 * ea / 3.0]; // 2/3 EA_m at xi = 0, 4/3 EA_m at xi = 1
        let terms = Terms {
            shear: false,
            order: 2,
            membrane: Membrane::Averaged,
            shear_geometric: true,
        };
        let el = Element::with_section(&sec, l, terms);
        let bending = Element::with_section(&sec, l, Terms { order: 0, ..terms });
        for scale in [0.5, 1.0, 2.0, 4.0] {
            // The tip node deflected by `scale` and turned by `2 scale`, the root clamped: the
            // slope grows from 0 to 2 scale towards the stiff end.
            let e = [0.0, 0.0, 0.0, 0.0, scale, 2.0 * scale];
            // The axial displacement that relaxes the membrane: u_x,x = -mean d^2 / 2.
            let mean_d2: f64 = el
                .gauss
                .iter()
                .map(|(w, s)| {
                    let d = dot(&s.dny, &e) / l;
                    w * d * d
                })
                .sum();
            let relaxed = [0.0, 0.0, 0.0, -0.5 * mean_d2 * l, scale, 2.0 * scale];
            let u_min = el.energy(&relaxed);
            // Model 1 without axial displacement: the bending energy alone.
            let u_bend = bending.energy(&e);
            assert!(
                (u_min - u_bend).abs() <= 1e-9 * u_bend,
                "scale {scale}: {u_min} J against the bending energy {u_bend} J"
            );
            // And no axial displacement does better.
            for k in -20..=20 {
                let mut x = relaxed;
                x[3] += 0.05 * k as f64 * mean_d2 * l;
                assert!(el.energy(&x) >= u_bend * (1.0 - 1e-9), "scale {scale}, {k}");
            }
        }
    }

    #[test]
    fn chord_relative_strains_are_the_strains() {
        let p = BeamParams::default();
        for shear in [false, true] {
            let terms = Terms {
                shear,
                order: 2,
                membrane: Membrane::Paper,
                shear_geometric: true,
            };
            let el = Element::new(&p, 0.4, terms);
            // A large offset and a small deformation, as on a fine mesh under a large deflection.
            let e = [0.31, 2.5, 0.21, 0.305, 2.59, 0.23];
            for (_, s) in &el.gauss {
                let il = 1.0 / el.l;
                let direct = [
                    dot(&s.dnx0, &e) * il,
                    dot(&s.dnx1, &e) * il,
                    dot(&s.nx1, &e) * il,
                    dot(&s.dny, &e) * il,
                ];
                let (a, b, c, d) = el.strains(s, &el.relative(&e));
                for (x, y) in [a, b, c, d].iter().zip(direct) {
                    assert!((x - y).abs() <= 1e-12 * (1.0 + y.abs()), "{x} {y}");
                }
            }
        }
    }
}
