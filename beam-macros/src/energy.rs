//! The element kinematics and energies of FORMULATION.md §§2-3 as exact polynomials.
//!
//! - Shape functions: paper Eq. 2 (Bakr & Shabana's Timoshenko element) with the `3 xi^2`
//!   correction, written as `u_x = Nx0 e + eta Nx1 e`, `u_y = Ny e`; `ip = 1/(1+phi)` is a symbol.
//! - Kinetic energy: paper Eq. 4, `T = 1/2 int rho |ds/dt + omega J s|^2 dV`, `J = [[0,-1],[1,0]]`.
//! - Strain energy: paper Eqs. 6-12, the terms `U_E`, `U_S`, `U_nl11`, `U_nl12`, `U_nl2` kept
//!   according to the model (`geometric_order` 0, 1, 2 = models 1, 2, 3) and the shear switch;
//!   model 4 (`geometric_order: full`) squares the complete Green-Lagrange strains instead.
//!
//! With `averaged` (the macro's `membrane: averaged`), model 3's quartic term is
//! `E A l / 8 (mean d^2)^2` with `mean d^2 = int_0^1 (u_y,x)^2 dxi`, the square of a quadratic form
//! in `e`, instead of `E A / 8 int (u_y,x)^4 dx`; models 1 and 2 do not have the term.
//!
//! Integration is exact: over the section through `int 1 dA = A`, `int eta dA = 0`,
//! `int eta^2 dA = I / l^2`, and for model 4 `int eta^3 dA = 0` (a section symmetric about its
//! bending axis) and `int eta^4 dA = J4 / l^4`; over `xi in [0, 1]` term by term.

use crate::poly::{var, Poly};
use crate::rational::Rat;

/// Which terms the scene needs; decided at compile time by the macro's arguments.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Scene {
    /// Timoshenko shear (`phi`, `U_S`, `U_nl12`) on or off.
    pub shear: bool,
    /// 0, 1, 2 for the paper's models 1, 2, 3; [`FULL`](crate::validate::FULL) for model 4.
    pub geometric_order: u8,
    /// Whether the shear strain keeps its geometric part (`U_nl12`; in model 4 the
    /// `u_x,x u_x,y` of `gamma_xy`).
    pub shear_geometric: bool,
    /// Whether the rotation law has a non-zero `alpha` (false for a constant rate).
    pub accelerating: bool,
    /// Rayleigh damping `C = a M + b K0`.
    pub damping: bool,
    /// Strains in the element chord frames, and rigidly turning sections in the kinetic
    /// energy (see [`kinetic`]); the strains' part is run-time code (`Corotational`).
    pub corotational: bool,
    /// Model 3's quartic term with the element-averaged `(u_y,x)^2`, model 4's membrane part
    /// of `E_xx` by its element mean (no effect below order 2).
    pub averaged: bool,
    /// Section properties linear along each element (the macro's `sections: varying`), with
    /// the slope symbols [`var::slope`].
    pub varying: bool,
}

/// The shape functions of one element: `u_x = nx0 . e + eta nx1 . e`, `u_y = ny . e`.
#[derive(Clone, Debug)]
pub struct Shape {
    /// Axial part of `u_x` (no `eta`).
    pub nx0: [Poly; 6],
    /// Coefficient of `eta` in `u_x` (bending and shear rotation of the section).
    pub nx1: [Poly; 6],
    /// Transverse displacement `u_y`.
    pub ny: [Poly; 6],
}

fn xi_poly(c: &[(i64, i64, i8)]) -> Poly {
    c.iter().fold(Poly::zero(), |acc, &(n, d, k)| {
        acc + Poly::var_pow(var::XI, k).scale(Rat::new(n as i128, d as i128))
    })
}

impl Shape {
    /// Paper Eq. 2 (FORMULATION.md §2). With `shear == false`, `phi = 0` and `ip = 1`.
    pub fn new(shear: bool) -> Shape {
        let (phi, ip) = if shear {
            (Poly::var(var::PHI), Poly::var(var::IP))
        } else {
            (Poly::zero(), Poly::int(1))
        };
        let l = Poly::var(var::L);
        let x = |c: &[(i64, i64, i8)]| xi_poly(c);
        let z = Poly::zero;
        let nx0 = [
            x(&[(1, 1, 0), (-1, 1, 1)]),
            z(),
            z(),
            x(&[(1, 1, 1)]),
            z(),
            z(),
        ];
        let nx1 = [
            z(),
            &ip * &x(&[(6, 1, 1), (-6, 1, 2)]),
            &(&ip * &l)
                * &(x(&[(-1, 1, 0), (4, 1, 1), (-3, 1, 2)]) - &phi * &x(&[(1, 1, 0), (-1, 1, 1)])),
            z(),
            &ip * &x(&[(-6, 1, 1), (6, 1, 2)]),
            &(&ip * &l) * &(x(&[(2, 1, 1), (-3, 1, 2)]) - &phi * &x(&[(1, 1, 1)])),
        ];
        let ny = [
            z(),
            &ip * &(x(&[(1, 1, 0), (-3, 1, 2), (2, 1, 3)]) + &phi * &x(&[(1, 1, 0), (-1, 1, 1)])),
            &(&ip * &l)
                * &(x(&[(1, 1, 1), (-2, 1, 2), (1, 1, 3)]) + &phi * &x(&[(1, 2, 1), (-1, 2, 2)])),
            z(),
            &ip * &(x(&[(3, 1, 2), (-2, 1, 3)]) + &phi * &x(&[(1, 1, 1)])),
            &(&ip * &l) * &(x(&[(-1, 1, 2), (1, 1, 3)]) - &phi * &x(&[(1, 2, 1), (-1, 2, 2)])),
        ];
        Shape { nx0, nx1, ny }
    }

    /// `(u_x, u_y)` of the coordinates `base + j` (use [`var::E`] for `e`, [`var::D`] for `de/dt`).
    pub fn displacement(&self, base: usize) -> (Poly, Poly) {
        let eta = Poly::var(var::ETA);
        let mut ux = Poly::zero();
        let mut uy = Poly::zero();
        for j in 0..6 {
            let q = Poly::var(base + j);
            ux = ux + &(&(&self.nx0[j] + &(&eta * &self.nx1[j])) * &q);
            uy = uy + &(&self.ny[j] * &q);
        }
        (ux, uy)
    }

    #[cfg(test)]
    /// Column `j` of `N`: `(N_x, N_y)` of coordinate `j`.
    pub fn column(&self, j: usize) -> (Poly, Poly) {
        let eta = Poly::var(var::ETA);
        (&self.nx0[j] + &(&eta * &self.nx1[j]), self.ny[j].clone())
    }
}

/// `int f dV` over the element, with section symbols `area_sym` (for `int m dA`) and
/// `inertia_sym` (for `int m y^2 dA`) of the material property `m` that `f` is weighted by.
/// With `varying` sections every property is linear along the element, `p + dp (xi - 1/2)`
/// with the slope symbol [`var::slope`]`(p)`.
pub fn volume_integral(f: &Poly, area_sym: usize, inertia_sym: usize, varying: bool) -> Poly {
    section_integral(f, [area_sym, inertia_sym], None, varying)
}

/// A section property along the element: `p`, or `p + dp (xi - 1/2)` for varying sections.
fn property(sym: usize, varying: bool) -> Poly {
    let p = Poly::var(sym);
    if varying {
        let centred = Poly::var(var::XI) - &Poly::int(1).scale(Rat::new(1, 2));
        p + &(&Poly::var(var::slope(sym)) * &centred)
    } else {
        p
    }
}

/// [`volume_integral`] of a density with powers of `eta` up to 4: `fourth_sym` stands for
/// `int m y^4 dA`; odd powers vanish on a section symmetric about its bending axis.
fn section_integral(
    f: &Poly,
    [area_sym, inertia_sym]: [usize; 2],
    fourth_sym: Option<usize>,
    varying: bool,
) -> Poly {
    let section = f.map_power(var::ETA, |k| match k {
        0 => Some(property(area_sym, varying)),
        1 | 3 => None,
        2 => Some(property(inertia_sym, varying).mul_var(var::L, -2)),
        4 if fourth_sym.is_some() => {
            Some(property(fourth_sym.unwrap(), varying).mul_var(var::L, -4))
        }
        _ => panic!("eta^{k} in an energy density: only A, I and J4 are known of the section"),
    });
    section.integrate_unit(var::XI).mul_var(var::L, 1)
}

/// The undeformed position `s0 = (x_a + xi l, eta l)` of a material point.
pub fn undeformed() -> (Poly, Poly) {
    (
        Poly::var(var::XA) + &Poly::var(var::XI).mul_var(var::L, 1),
        Poly::var(var::ETA).mul_var(var::L, 1),
    )
}

/// The kinetic energy `T(e, de/dt, omega)` of one element (paper Eq. 4).
///
/// With `rigid_sections` (the chord-frame formulation, FORMULATION.md §3), the section's share
/// of the centrifugal term, `omega^2/2 int rho (eta Nx1 e)^2 dV`, is left out: it is the
/// `omega^2/2 rho I psi^2` that the linearised section rotation `u_x = -y psi` adds to
/// `int rho |s|^2`, where a rigidly turned section keeps `int rho y^2 dA = rho I`.
pub fn kinetic(shape: &Shape, rigid_sections: bool, varying: bool) -> Poly {
    let (ux, uy) = shape.displacement(var::E);
    let (vx, vy) = shape.displacement(var::D);
    let (x0, y0) = undeformed();
    let (sx, sy) = (x0 + &ux, y0 + &uy);
    let w = Poly::var(var::OMEGA);
    let ax = vx - &(&w * &sy);
    let ay = vy + &(&w * &sx);
    let mut density = (&ax * &ax + &ay * &ay).scale(Rat::new(1, 2));
    if rigid_sections {
        let section = ux.map_power(var::ETA, |k| (k == 1).then(|| Poly::var(var::ETA)));
        density = density - &(&(&w * &w) * &(&section * &section)).scale(Rat::new(1, 2));
    }
    volume_integral(&density, var::RHOA, var::RHOI, varying)
}

/// The strain gradients `(u_x,x, u_x,y, u_y,x)` in terms of `e`.
pub fn gradients(shape: &Shape) -> (Poly, Poly, Poly) {
    let (ux, uy) = shape.displacement(var::E);
    let inv_l = |p: Poly| p.mul_var(var::L, -1);
    (
        inv_l(ux.diff(var::XI)),
        inv_l(ux.diff(var::ETA)),
        inv_l(uy.diff(var::XI)),
    )
}

/// The linear (model 1) strain energy `U_E + U_S` (`U_S` only with shear).
pub fn strain_linear(shape: &Shape, shear: bool, varying: bool) -> Poly {
    let (a, c, d) = gradients(shape);
    let half = Rat::new(1, 2);
    let mut u = volume_integral(&(&a * &a).scale(half), var::EA, var::EI, varying);
    if shear {
        let g = &c + &d;
        u = u + &volume_integral(&(&g * &g).scale(half), var::KGA, var::KGI, varying);
    }
    u
}

/// The total strain energy of the scene (FORMULATION.md §3 table of models).
pub fn strain(shape: &Shape, scene: &Scene) -> Poly {
    if scene.geometric_order == crate::validate::FULL {
        return strain_full(shape, scene);
    }
    let v = scene.varying;
    let mut u = strain_linear(shape, scene.shear, v);
    if scene.geometric_order >= 1 {
        let (a, c, d) = gradients(shape);
        let d2 = &d * &d;
        // With model 3's averaged membrane the mean E A, as in its quartic term below: the
        // axial energy is then E A l / 2 (u_x,x + mean d^2 / 2)^2, a square. The Gauss point's
        // E A here with the mean there leaves a varying section's energy unbounded below
        // (negative and quartic in the slope where E A is larger where the slope is).
        let averaged = scene.geometric_order >= 2 && scene.averaged;
        u = u + &volume_integral(
            &(&a * &d2).scale(Rat::new(1, 2)),
            var::EA,
            var::EI,
            v && !averaged,
        );
        if scene.shear && scene.shear_geometric {
            let inner = &c * &c + &(&c * &d);
            u = u + &volume_integral(&(&a * &inner), var::KGA, var::KGI, v);
        }
        if scene.geometric_order >= 2 && scene.averaged {
            // E A l / 8 (mean over the element of d^2)^2; d = u_y,x has no eta, so the section
            // integral is just A and the element mean is the integral over xi in [0, 1]. With
            // varying sections the mean E A multiplies it (the slope integrates to zero).
            let mean = d2.integrate_unit(var::XI);
            u = u + &(&mean * &mean)
                .mul_var(var::EA, 1)
                .mul_var(var::L, 1)
                .scale(Rat::new(1, 8));
        } else if scene.geometric_order >= 2 {
            u = u + &volume_integral(&(&d2 * &d2).scale(Rat::new(1, 8)), var::EA, var::EI, v);
        }
    }
    u
}

/// Model 4: `int (E/2 E_xx^2 + kG/2 gamma_xy^2) dV` with the complete Green-Lagrange strains
/// `E_xx = p + (p^2 + d^2)/2`, `gamma_xy = c + d + p c` (`p = u_x,x`, `c = u_x,y`, `d = u_y,x`,
/// `u_y,y = 0`); without `shear_geometric`, `gamma_xy = c + d`. With `averaged`, the part of
/// `E_xx` without `eta` (the membrane strain of the axis) is replaced by its element mean.
fn strain_full(shape: &Shape, scene: &Scene) -> Poly {
    let (p, c, d) = gradients(shape);
    let half = Rat::new(1, 2);
    let mut exx = &p + &(&p * &p + &d * &d).scale(half);
    if scene.averaged {
        let membrane = exx.map_power(var::ETA, |k| (k == 0).then(|| Poly::int(1)));
        exx = &(exx - &membrane) + &membrane.integrate_unit(var::XI);
    }
    let v = scene.varying;
    let mut u = section_integral(
        &(&exx * &exx).scale(half),
        [var::EA, var::EI],
        Some(var::EJ4),
        v,
    );
    if scene.shear {
        let mut gamma = &c + &d;
        if scene.shear_geometric {
            gamma = gamma + &(&p * &c);
        }
        u = u + &volume_integral(&(&gamma * &gamma).scale(half), var::KGA, var::KGI, v);
    }
    u
}

/// The strain energy `u(e)` written in the element-relative variables [`var::R`]:
/// `r0 = (u_b - u_a)/l`, `r1 = (v_b - v_a)/l`, `r2 = psi_a - r1`, `r3 = psi_b - r1`.
///
/// The strains depend on the coordinates only through these (the shape functions interpolate a
/// rigid translation exactly), so the substitution `u_a = v_a = 0`, `u_b = l r0`, `v_b = l r1`,
/// `psi_a = r2 + r1`, `psi_b = r3 + r1` is exact. Its purpose is numerical: on a smooth
/// deformation of a fine mesh the nodal values are large and nearly equal between neighbours,
/// so a force expanded in monomials of `e` is a sum of large terms that cancel (its rounding
/// error grows like the cube of the element count), while `r` stays of the size of the strains
/// and rotations relative to the chord.
pub fn relative(u: &Poly) -> Poly {
    let r = |k: usize| Poly::var(var::R + k);
    let l = Poly::var(var::L);
    let by = [
        Poly::zero(),
        Poly::zero(),
        &r(2) + &r(1),
        &l * &r(0),
        &l * &r(1),
        &r(3) + &r(1),
    ];
    by.iter()
        .enumerate()
        .fold(u.clone(), |acc, (j, b)| acc.substitute(var::E + j, b))
}

/// `d r_k / d e_j`, the constant Jacobian of the relative variables (row `k`, column `j`).
pub fn relative_jacobian() -> [[Poly; 6]; 4] {
    let il = || Poly::var_pow(var::L, -1);
    let z = Poly::zero;
    [
        [-il(), z(), z(), il(), z(), z()],
        [z(), -il(), z(), z(), il(), z()],
        [z(), il(), Poly::int(1), z(), -il(), z()],
        [z(), il(), z(), z(), -il(), Poly::int(1)],
    ]
}

/// The inverse of [`relative`] on a polynomial in `r`: each `r_k` replaced by its expression in
/// `e`, so that a relative form can be compared with an absolute one term by term.
#[cfg(test)]
pub fn absolute(p: &Poly) -> Poly {
    let e = |j: usize| Poly::var(var::E + j);
    let il = Poly::var_pow(var::L, -1);
    let r1 = &(e(4) - &e(1)) * &il;
    let by = [&(e(3) - &e(0)) * &il, r1.clone(), e(2) - &r1, e(5) - &r1];
    by.iter()
        .enumerate()
        .fold(p.clone(), |acc, (k, b)| acc.substitute(var::R + k, b))
}

/// The values of the relative variables at the element coordinates `x[E..E + 6]` (and `x[L]`),
/// written into `x[R..R + 4]`.
#[cfg(test)]
pub fn set_relative(x: &mut [f64; crate::poly::NV]) {
    let (e, l) = (|j: usize| x[var::E + j], x[var::L]);
    let r1 = (e(4) - e(1)) / l;
    let r = [(e(3) - e(0)) / l, r1, e(2) - r1, e(5) - r1];
    x[var::R..var::R + 4].copy_from_slice(&r);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strain_energy_in_relative_variables_is_the_same_function() {
        for (shear, order, averaged) in [
            (true, 2, false),
            (false, 2, true),
            (true, 1, false),
            (true, crate::validate::FULL, true),
            (true, crate::validate::FULL, false),
        ] {
            let scene = Scene {
                shear,
                geometric_order: order,
                shear_geometric: true,
                corotational: false,
                accelerating: true,
                damping: false,
                averaged,
                varying: false,
            };
            let u = strain(&Shape::new(shear), &scene);
            let ur = relative(&u);
            assert!((0..6).all(|j| ur.degree_in(var::E + j) == 0));
            // Exactly the same polynomial, in rational arithmetic.
            assert!(
                (&absolute(&ur) - &u).is_zero(),
                "{shear} {order} {averaged}"
            );
            let mut x = [0.0; crate::poly::NV];
            let (l, phi) = (0.7, 0.02);
            x[var::L] = l;
            x[var::PHI] = phi;
            x[var::IP] = 1.0 / (1.0 + phi);
            x[var::EA] = 3.0;
            x[var::EI] = 0.4;
            x[var::KGA] = 1.3;
            // A rigid offset plus a small deformation (evaluated in floating point, the
            // absolute form's quartic monomials cancel to about 1e-9 of the result).
            let e = [1.1, 0.8, 0.31, 1.13, 0.91, 0.29];
            x[..6].copy_from_slice(&e);
            set_relative(&mut x);
            let (a, b) = (u.eval(&x), ur.eval(&x));
            assert!((a - b).abs() <= 1e-9 * a.abs(), "{a} {b}");
        }
    }

    #[test]
    fn euler_bernoulli_bending_part_is_minus_y_slope() {
        // For phi = 0: u_x's eta part equals -y du_y/dx = -eta l (1/l) du_y/dxi.
        let s = Shape::new(false);
        for j in 0..6 {
            assert_eq!(s.nx1[j], -s.ny[j].diff(var::XI), "column {j}");
        }
    }

    #[test]
    fn shape_functions_interpolate_nodes() {
        for shear in [false, true] {
            let s = Shape::new(shear);
            let mut x = [0.0; crate::poly::NV];
            x[var::L] = 2.5;
            x[var::PHI] = 0.3;
            x[var::IP] = 1.0 / 1.3;
            for (xi, node) in [(0.0, 0), (1.0, 3)] {
                x[var::XI] = xi;
                for j in 0..6 {
                    let ux = s.nx0[j].eval(&x);
                    let uy = s.ny[j].eval(&x);
                    assert!((ux - f64::from(j == node)).abs() < 1e-14);
                    assert!((uy - f64::from(j == node + 1)).abs() < 1e-14);
                }
            }
        }
    }
}
