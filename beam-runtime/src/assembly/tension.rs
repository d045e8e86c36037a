//! The centrifugal tension's variation along each element (FORMULATION.md §3, "The
//! centrifugal tension along an element").
//!
//! With a linear axial displacement and the averaged membrane strain, an element carries one
//! axial force, the mean of the tension that the centrifugal load makes fall from the root to
//! the tip. The centrifugal stiffening `int N v'^2/2 dx` then misses
//! `int (N - N_mean) v'^2/2 dx`, an `O(h^2)` excess of stiffness. A quadratic axial field
//! restores it: enriching `u_x` with the bubble `4 xi (1 - xi)`, keeping the linear part of the
//! membrane strain beside its mean, and condensing the bubble statically against the
//! centrifugal load (its inertia and Coriolis coupling neglected, as the element's axial
//! frequencies are far above its bending ones), its amplitude makes the element's tension the
//! linear fit of the exact one, `N_mean + N_1 (xi - 1/2)` with
//! `N_1 = -6 l int q xi (1 - xi) dxi`, `q = w^2 rho A X` the centrifugal load per unit length at
//! the undeformed radius `X`. What the condensation adds to the Lagrangian, beside a term of
//! order `w^4` free of the coordinates that is left out (the bubble's own strain energy), is
//!
//! ```text
//! L_e = w^2/2 e^T C_e e,   C_e = 6 l^2 [int rho A X xi (1 - xi) dxi] [int (xi - 1/2) B^T B dxi]
//! ```
//!
//! with `v' = B e` the slope of the element's transverse shape functions (a constant,
//! `phi`-dependent row). It has the structure of a centrifugal term: a force `w^2 C_e e`, the
//! hub's inertia `e^T C_e e` and its Coriolis `2 w e^T C_e e'`, which the attachments carry into
//! every equation, output and linearisation.

use super::Block6;
use crate::numeric::{shape_at, GAUSS5};

/// The block `C_e` of an element of length `l` starting at radius `x_a`, with the linear fit
/// `rho_a = [mean, slope]` of its mass per length over `xi` and shear parameter `phi`.
pub(super) fn tension_block(rho_a: [f64; 2], x_a: f64, l: f64, phi: f64) -> Block6 {
    let mut load = 0.0;
    let mut moment = [[0.0; 6]; 6];
    // The integrands are polynomials of degree at most 4 and 5: five Gauss points are exact.
    for (xi, w) in GAUSS5 {
        let rho = rho_a[0] + rho_a[1] * (xi - 0.5);
        load += 6.0 * w * rho * (x_a + l * xi) * xi * (1.0 - xi);
        // B = dny / dxi / l; the l^2 of C_e cancels the 1 / l^2 of B^T B.
        let d = shape_at(xi, l, phi).dny;
        for (row, da) in moment.iter_mut().zip(&d) {
            for (m, db) in row.iter_mut().zip(&d) {
                *m += w * (xi - 0.5) * da * db;
            }
        }
    }
    moment.map(|row| row.map(|m| load * m))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `e^T C e / 2` at the element coordinates `(v_a, psi_a, v_b, psi_b)`.
    fn half_form(c: &Block6, [va, pa, vb, pb]: [f64; 4]) -> f64 {
        let e = [0.0, va, pa, 0.0, vb, pb];
        let mut s = 0.0;
        for a in 0..6 {
            for b in 0..6 {
                s += 0.5 * e[a] * c[a][b] * e[b];
            }
        }
        s
    }

    #[test]
    fn euler_bernoulli_block_is_the_closed_form() {
        // v' = c + theta_a A(xi) + theta_b B(xi) with the chord slope c = (v_b - v_a) / l
        // and theta = psi - c: int (xi - 1/2) v'^2/2 dxi = c (psi_b - psi_a)/20 +
        // (psi_b^2 - psi_a^2)/60, times l^2 and the load rho A (x_a + l/2) of a uniform element.
        let (rho, x_a, l) = (1.3, 2.0, 0.7);
        let c = tension_block([rho, 0.0], x_a, l, 0.0);
        let load = rho * (x_a + 0.5 * l);
        for state in [
            [0.1, 0.3, -0.2, 0.05],
            [0.0, 1.0, 0.0, 0.0],
            [0.4, -0.2, 0.7, 0.9],
        ] {
            let [va, pa, vb, pb] = state;
            let chord = (vb - va) / l;
            let exact = load * l * l * (chord * (pb - pa) / 20.0 + (pb * pb - pa * pa) / 60.0);
            assert!((half_form(&c, state) - exact).abs() < 1e-14, "{state:?}");
        }
    }

    #[test]
    fn a_straight_element_carries_no_correction() {
        // A straight element (any translation and small rotation: v' constant) has no slope
        // variation for the tension's gradient to act on, whatever phi.
        for phi in [0.0, 0.4, 30.0] {
            let l = 0.5;
            let c = tension_block([2.0, -0.3], 1.0, l, phi);
            let slope = 0.02;
            let energy = half_form(&c, [0.01, slope, 0.01 + slope * l, slope]);
            assert!(energy.abs() < 1e-16, "phi {phi}: {energy:e}");
        }
    }

    #[test]
    fn load_is_the_bubble_weighted_centrifugal_load() {
        // For a linear mass per length the bubble weight 6 xi (1 - xi) integrates
        // rho A X to rho_m X_mid + rho_s l / 20 (the slope meets the rising radius:
        // 6 int (xi - 1/2) xi^2 (1 - xi) dxi = 1/20).
        let (rho, slope, x_a, l) = (1.0, 0.6, 3.0, 2.0);
        let with = tension_block([rho, slope], x_a, l, 0.0);
        let uniform = tension_block([1.0, 0.0], 0.0, 1.0, 0.0);
        let load = rho * (x_a + 0.5 * l) + slope * l / 20.0;
        // The rotation entries scale with l^2 (the shape functions of psi carry l); the unit
        // element's load is 6 int xi^2 (1 - xi) dxi = 1/2.
        let ratio = with[2][2] / uniform[2][2];
        assert!(
            (ratio - 2.0 * load * l * l).abs() < 1e-12 * load,
            "{ratio} {load}"
        );
    }
}
