//! Lagrange's equations of one element and their Jacobian (FORMULATION.md §4, paper Eqs. 13-16).
//!
//! `d/dt (dT/de') - dT/de + dU/de + C e' = 0`, with the total time derivative
//! `d/dt = sum_j (e'_j d/de_j + e''_j d/de'_j) + alpha d/domega` (omega is a function of time).
//! The coefficients of `e''` form the constant element mass matrix `M_e`; the rest, negated, is the
//! element force `f_e(e, e', omega, alpha)` with `M_e e'' = f_e`. The elastic part `-dU/de` is
//! written in the element-relative variables (`crate::energy::relative`). Rayleigh damping
//! `C = a M_e + b K0_e` is formed by the run-time assembly; the derivation supplies `K0_e`, the
//! Hessian of the linear (model 1) strain energy.

use crate::energy::{kinetic, relative, relative_jacobian, strain, strain_linear, Scene, Shape};
use crate::poly::{var, Poly};

/// A 6 x 6 matrix of polynomials, row-major.
pub type Block = Vec<Vec<Poly>>;

/// The element equations `M_e e'' = f_e`.
#[derive(Clone, Debug)]
pub struct Equations {
    /// Constant element mass matrix (parameter symbols only).
    pub mass: Block,
    /// Element force vector: the inertial part in `e`, `e'`, `omega`, `alpha`, the elastic
    /// part in the relative variables `r` (see [`crate::energy::relative`]), and the parameters.
    pub force: Vec<Poly>,
    /// The linear (model 1) element stiffness `K0_e`, when the scene is damped (the run-time
    /// assembly forms `C_e = a M_e + b K0_e`).
    pub stiffness: Option<Block>,
    /// The element's strain energy `U_e` in the relative variables, for the run-time energy
    /// outputs.
    pub energy: Poly,
    /// For the chord-frame formulation, the force in its two parts: the inertial force
    /// `f_e + dU_e/de` and the elastic force `dU_e/de` (the run-time `Corotational` replaces the
    /// latter).
    pub split: Option<(Vec<Poly>, Vec<Poly>)>,
}

/// The element Jacobian `(df_e/de, df_e/de')`.
#[derive(Clone, Debug)]
pub struct Jacobian {
    /// `df_e / de`.
    pub dq: Block,
    /// `df_e / de'`.
    pub dqd: Block,
}

/// The total time derivative of `p` (no explicit time dependence besides omega).
pub fn time_derivative(p: &Poly) -> Poly {
    let mut r = Poly::zero();
    for j in 0..6 {
        r = r + &(&p.diff(var::E + j) * &Poly::var(var::D + j));
        r = r + &(&p.diff(var::D + j) * &Poly::var(var::DD + j));
    }
    r + &(&p.diff(var::OMEGA) * &Poly::var(var::ALPHA))
}

/// The Hessian `d^2 u / de_i de_j` of an energy.
pub fn hessian(u: &Poly) -> Block {
    (0..6)
        .map(|i| {
            let g = u.diff(var::E + i);
            (0..6).map(|j| g.diff(var::E + j)).collect()
        })
        .collect()
}

/// The derivative of `p` with respect to `e_j`, through `e` itself and through the relative
/// variables `r(e)`.
pub fn diff_e(p: &Poly, j: usize) -> Poly {
    let dr = relative_jacobian();
    (0..4).fold(p.diff(var::E + j), |acc, k| {
        if dr[k][j].is_zero() {
            acc
        } else {
            acc + &(&p.diff(var::R + k) * &dr[k][j])
        }
    })
}

/// Derives the element equations of `scene`: Lagrange's equations of the kinetic energy in
/// `e`, `e'`, and the elastic force `-dU/de = -sum_k dU/dr_k dr_k/de` in the relative variables.
#[allow(clippy::needless_range_loop)] // `i` indexes the equations and the columns of `dr`
pub fn element_equations(scene: &Scene) -> Equations {
    let shape = Shape::new(scene.shear);
    let t = kinetic(&shape, scene.corotational, scene.varying);
    let u = relative(&strain(&shape, scene));
    let du: Vec<Poly> = (0..4).map(|k| u.diff(var::R + k)).collect();
    let dr = relative_jacobian();
    let mut mass: Block = Vec::with_capacity(6);
    let mut force = Vec::with_capacity(6);
    let (mut inertial, mut elastic_forces) = (Vec::new(), Vec::new());
    for i in 0..6 {
        let p = t.diff(var::D + i);
        let eq = time_derivative(&p) - &t.diff(var::E + i);
        mass.push((0..6).map(|j| eq.diff(var::DD + j)).collect());
        let mut rest = eq;
        for j in 0..6 {
            rest = rest.drop_var(var::DD + j);
        }
        if !scene.accelerating {
            rest = rest.drop_var(var::ALPHA);
        }
        let elastic = (0..4).fold(Poly::zero(), |acc, k| acc + &(&du[k] * &dr[k][i]));
        if scene.corotational {
            inertial.push(-rest.clone());
            elastic_forces.push(elastic.clone());
        }
        force.push(-(rest + &elastic));
    }
    let stiffness = scene
        .damping
        .then(|| hessian(&strain_linear(&shape, scene.shear, scene.varying)));
    Equations {
        mass,
        force,
        stiffness,
        energy: u,
        split: scene.corotational.then_some((inertial, elastic_forces)),
    }
}

/// The element's share of the hub-angle equation of a free rotation (FORMULATION.md §4, paper
/// Eqs. 4, 15), from Lagrange's equation with theta as a coordinate: `T` does not depend on
/// theta, so `d/dt (dT/dw) = tau` (the hub adds `J_hub alpha`). With `p = dT/dw`,
/// `d/dt p = (d^2T/dw^2) alpha + sum_j (dp/de'_j) e''_j + sum_j (dp/de_j) e'_j`.
#[derive(Clone, Debug)]
pub struct FreeEquations {
    /// `m_tt,e(e) = d^2T/dw^2 = int rho |s|^2 dV`, the coefficient of `alpha` (quadratic in `e`).
    pub polar: Poly,
    /// `R_e(e) = R0_e + Gh_e e`, the coefficients of `e''` (linear in `e`); the same vector is
    /// the coefficient of `alpha` in the elastic equations, which makes the mass symmetric.
    pub coupling: Vec<Poly>,
    /// The rest moved to the right-hand side: `g_e = -sum_j (dp/de_j) e'_j = -2 w S_e(e)^T e'`.
    pub theta_force: Poly,
}

/// The derivatives of the free-rotation terms the Jacobian needs (the elastic force's own
/// `df_e/de`, `df_e/de'` are in [`Jacobian`]).
#[derive(Clone, Debug)]
pub struct FreeJacobian {
    /// `df_e/dw`, 6 entries: the hub rate column of the elastic rows.
    pub force_dw: Vec<Poly>,
    /// `dg_e/de`.
    pub theta_de: Vec<Poly>,
    /// `dg_e/de'`.
    pub theta_dd: Vec<Poly>,
    /// `dg_e/dw`.
    pub theta_dw: Poly,
}

/// Derives the hub-angle equation terms of one element of `scene`.
pub fn free_equations(scene: &Scene) -> FreeEquations {
    let t = kinetic(&Shape::new(scene.shear), scene.corotational, scene.varying);
    let eq = time_derivative(&t.diff(var::OMEGA));
    let polar = eq.diff(var::ALPHA);
    let coupling = (0..6).map(|j| eq.diff(var::DD + j)).collect();
    let mut rest = eq.drop_var(var::ALPHA);
    for j in 0..6 {
        rest = rest.drop_var(var::DD + j);
    }
    FreeEquations {
        polar,
        coupling,
        theta_force: -rest,
    }
}

/// Differentiates the free-rotation terms and the elastic force `eq.force` (which, for a free
/// rotation, is derived without `alpha`: it is on the left-hand side, in the mass matrix).
pub fn free_jacobian(eq: &Equations, free: &FreeEquations) -> FreeJacobian {
    FreeJacobian {
        force_dw: eq.force.iter().map(|f| f.diff(var::OMEGA)).collect(),
        theta_de: (0..6).map(|j| diff_e(&free.theta_force, j)).collect(),
        theta_dd: (0..6).map(|j| free.theta_force.diff(var::D + j)).collect(),
        theta_dw: free.theta_force.diff(var::OMEGA),
    }
}

/// Differentiates the element force with respect to `e` (also through `r(e)`) and `e'`.
pub fn jacobian(eq: &Equations) -> Jacobian {
    let rows = |d: &dyn Fn(&Poly, usize) -> Poly| -> Block {
        eq.force
            .iter()
            .map(|f| (0..6).map(|j| d(f, j)).collect())
            .collect()
    };
    Jacobian {
        dq: rows(&diff_e),
        dqd: rows(&|f, j| f.diff(var::D + j)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::energy::{undeformed, volume_integral};
    use crate::poly::NV;
    use crate::rational::Rat;

    fn scene(shear: bool, order: u8) -> Scene {
        Scene {
            shear,
            geometric_order: order,
            shear_geometric: true,
            corotational: false,
            accelerating: true,
            damping: false,
            averaged: false,
            varying: false,
        }
    }

    fn p(v: usize) -> Poly {
        Poly::var(v)
    }

    /// Evaluates a block with `l` and the section data chosen so that `phi` is consistent.
    fn point() -> [f64; NV] {
        let mut x = [0.0; NV];
        let (l, ea, ei, kga) = (2.5, 2.8e7, 1.4e4, 1.1e7);
        let phi = 12.0 * ei / (kga * l * l);
        x[var::L] = l;
        x[var::EA] = ea;
        x[var::EI] = ei;
        x[var::KGA] = kga;
        x[var::RHOA] = 1.2;
        x[var::RHOI] = 6e-4;
        x[var::PHI] = phi;
        x[var::IP] = 1.0 / (1.0 + phi);
        x
    }

    #[test]
    fn euler_bernoulli_matrices_are_the_textbook_ones() {
        let eq = element_equations(&scene(false, 0));
        let k = hessian(&strain(&Shape::new(false), &scene(false, 0)));
        let l = p(var::L);
        let (ei, ea, rhoa, rhoi) = (p(var::EI), p(var::EA), p(var::RHOA), p(var::RHOI));
        let bend = [
            [12, 6, -12, 6],
            [6, 4, -6, 2],
            [-12, -6, 12, -6],
            [6, 2, -6, 4],
        ];
        let cm = [
            [156, 22, 54, -13],
            [22, 4, 13, -3],
            [54, 13, 156, -22],
            [-13, -3, -22, 4],
        ];
        let rm = [
            [36, 3, -36, 3],
            [3, 4, -3, -1],
            [-36, -3, 36, -3],
            [3, -1, -3, 4],
        ];
        let bdof = [1, 2, 4, 5];
        // Powers of l: the psi DOFs carry one l each.
        let lp = |a: usize, b: usize| (a % 2 + b % 2) as i8;
        for a in 0..4 {
            for b in 0..4 {
                let (i, j) = (bdof[a], bdof[b]);
                let kk = ei.scale(Rat::int(bend[a][b])).mul_var(var::L, lp(a, b) - 3);
                assert_eq!(k[i][j], kk, "K[{i}][{j}]");
                let m = rhoa
                    .scale(Rat::new(cm[a][b] as i128, 420))
                    .mul_var(var::L, 1 + lp(a, b))
                    + &rhoi
                        .scale(Rat::new(rm[a][b] as i128, 30))
                        .mul_var(var::L, lp(a, b) - 1);
                assert_eq!(eq.mass[i][j], m, "M[{i}][{j}]");
            }
        }
        for (i, j, s, m) in [(0, 0, 1, 2), (0, 3, -1, 1), (3, 3, 1, 2), (3, 0, -1, 1)] {
            assert_eq!(k[i][j], ea.scale(Rat::int(s)).mul_var(var::L, -1));
            assert_eq!(eq.mass[i][j], (&rhoa * &l).scale(Rat::new(m, 6)));
        }
        for (i, j) in [(0, 1), (0, 2), (3, 4), (1, 3)] {
            assert!(k[i][j].is_zero() && eq.mass[i][j].is_zero());
        }
    }

    #[test]
    fn timoshenko_stiffness_is_the_closed_form() {
        let k = hessian(&strain(&Shape::new(true), &scene(true, 0)));
        let x = point();
        let (l, ei, ea, phi) = (x[var::L], x[var::EI], x[var::EA], x[var::PHI]);
        let c = ei / ((1.0 + phi) * l.powi(3));
        let kb = [
            [12.0, 6.0 * l, -12.0, 6.0 * l],
            [6.0 * l, (4.0 + phi) * l * l, -6.0 * l, (2.0 - phi) * l * l],
            [-12.0, -6.0 * l, 12.0, -6.0 * l],
            [6.0 * l, (2.0 - phi) * l * l, -6.0 * l, (4.0 + phi) * l * l],
        ];
        let bdof = [1, 2, 4, 5];
        for a in 0..4 {
            for b in 0..4 {
                let got = k[bdof[a]][bdof[b]].eval(&x);
                let want = c * kb[a][b];
                assert!(
                    (got - want).abs() <= 1e-12 * want.abs().max(c),
                    "{a} {b}: {got} {want}"
                );
            }
        }
        assert!((k[0][0].eval(&x) - ea / l).abs() < 1e-9 * ea / l);
        assert!(k[0][1].is_zero() && k[3][5].is_zero());
    }

    /// The derived equations equal the closed form of FORMULATION.md §4:
    /// `f = w^2 (S0 + M q) - alpha (R0 + Gh q) - 2 w Gh q' - dU/dq`.
    #[test]
    fn equations_match_the_matrix_form() {
        for shear in [false, true] {
            for order in 0..=2 {
                let sc = scene(shear, order);
                let shape = Shape::new(shear);
                let eq = element_equations(&sc);
                let u = strain(&shape, &sc);
                let (x0, y0) = undeformed();
                let rho = |f: &Poly| volume_integral(f, var::RHOA, var::RHOI, false);
                let cols: Vec<(Poly, Poly)> = (0..6).map(|j| shape.column(j)).collect();
                let w = p(var::OMEGA);
                let w2 = &w * &w;
                let al = p(var::ALPHA);
                for i in 0..6 {
                    let (nxi, nyi) = &cols[i];
                    let s0 = rho(&(nxi * &x0 + &(nyi * &y0)));
                    // B^T v = (-v_y, v_x).
                    let r0 = rho(&(nyi * &x0 - &(nxi * &y0)));
                    let mut want = &w2 * &s0 - &(&al * &r0) - &u.diff(var::E + i);
                    for (j, (nxj, nyj)) in cols.iter().enumerate() {
                        let m = rho(&(nxi * nxj + &(nyi * nyj)));
                        assert_eq!(m, eq.mass[i][j]);
                        let gh = rho(&(nyi * nxj - &(nxi * nyj)));
                        let (q, qd) = (p(var::E + j), p(var::D + j));
                        want = want + &(&(&w2 * &m) * &q) - &(&(&al * &gh) * &q);
                        want = want - &(&(&w * &gh) * &qd).scale(Rat::int(2));
                    }
                    assert_eq!(
                        crate::energy::absolute(&eq.force[i]),
                        want,
                        "shear {shear} order {order} row {i}"
                    );
                }
            }
        }
    }

    /// The free-rotation terms equal FORMULATION.md §4: `m_tt = int rho |s0 + N e|^2`,
    /// `R = R0 + Gh e` (also the `alpha` coefficient of the elastic equations, so the mass is
    /// symmetric), `g = -2 w (S0 + M e)^T e'`.
    #[test]
    fn free_terms_match_the_matrix_form() {
        for shear in [false, true] {
            let sc = scene(shear, 2);
            let shape = Shape::new(shear);
            let fr = free_equations(&sc);
            let eq = element_equations(&sc);
            let (x0, y0) = undeformed();
            let rho = |f: &Poly| volume_integral(f, var::RHOA, var::RHOI, false);
            let (ux, uy) = shape.displacement(var::E);
            let (sx, sy) = (&x0 + &ux, &y0 + &uy);
            assert_eq!(fr.polar, rho(&(&sx * &sx + &(&sy * &sy))));
            let cols: Vec<(Poly, Poly)> = (0..6).map(|j| shape.column(j)).collect();
            let mut g = Poly::zero();
            for (i, (nxi, nyi)) in cols.iter().enumerate() {
                // R_i = int rho N_i^T B^T s, B^T s = (-s_y, s_x); S_i = int rho N_i^T s.
                assert_eq!(fr.coupling[i], rho(&(nyi * &sx - &(nxi * &sy))), "R[{i}]");
                assert_eq!(fr.coupling[i], -eq.force[i].diff(var::ALPHA));
                let s_i = rho(&(nxi * &sx + &(nyi * &sy)));
                g = g - &(&s_i * &p(var::D + i))
                    .mul_var(var::OMEGA, 1)
                    .scale(Rat::int(2));
            }
            assert_eq!(fr.theta_force, g, "shear {shear}");
            assert_eq!(fr.polar.degree_in(var::ALPHA), 0);
        }
    }

    #[test]
    #[allow(clippy::needless_range_loop)]
    fn constant_rotation_has_no_alpha_and_damping_is_rayleigh() {
        let mut sc = scene(true, 2);
        sc.accelerating = false;
        let eq = element_equations(&sc);
        assert!(eq.force.iter().all(|f| f.degree_in(var::ALPHA) == 0));
        assert!(eq.stiffness.is_none());
        sc.damping = true;
        let eqd = element_equations(&sc);
        // Damping is the run-time assembly's: the force is unchanged, the linear stiffness is
        // supplied for `C_e = a M_e + b K0_e`.
        assert_eq!(eq.force, eqd.force);
        let k0 = hessian(&strain_linear(&Shape::new(true), true, false));
        assert_eq!(eqd.stiffness, Some(k0));
    }
}
