//! The numeric formalism's element kernel: the element quantities of [`Element`] (Gauss
//! quadrature of the energies' derivatives at every evaluation) behind the
//! [`ElementKernel`] and [`HubKernel`] traits, so that the numeric formalism is assembled by the
//! same code as the generated systems.

use super::element::{Element, GAUSS5};
use super::shape::shape_at;
use crate::assembly::{Block6, ElementKernel, HubKernel};
use crate::params::BeamParams;

/// Uniform elements of one beam, evaluated by quadrature.
#[derive(Clone, Debug)]
pub struct QuadratureKernel {
    pub(crate) element: Element,
    /// The model-1 element, for the linear stiffness of Rayleigh damping.
    pub(super) linear: Element,
    pub(super) params: BeamParams,
    pub(super) elements: usize,
}

impl QuadratureKernel {
    /// The undeformed start coordinate `x_a` of element `k`.
    pub(super) fn x_a(&self, k: usize) -> f64 {
        self.params.hub_radius + k as f64 * self.element.l
    }

    /// `∫rho |s|^2 dV` of element `k` at `e`, by five-point quadrature (exact: the integrand
    /// is of degree 6 in `xi`).
    pub(super) fn polar_inertia(&self, k: usize, e: &[f64; 6]) -> f64 {
        let (el, p) = (&self.element, &self.params);
        let rho_i = p.mass_per_length * p.second_moment / p.area;
        // A rigidly turning section keeps int rho y^2 dA = rho I (no psi^2 term).
        let section = if el.rigid_sections() { 0.0 } else { 1.0 };
        let mut total = 0.0;
        for (xi, w) in GAUSS5 {
            let s = shape_at(xi, el.l, el.phi);
            let d = |n: &[f64; 6]| n.iter().zip(e).map(|(a, b)| a * b).sum::<f64>();
            let x = self.x_a(k) + xi * el.l + d(&s.nx0);
            let (ux1, uy) = (d(&s.nx1), d(&s.ny));
            total += w
                * el.l
                * (p.mass_per_length * (x * x + uy * uy)
                    + section * rho_i / (el.l * el.l) * ux1 * ux1
                    + rho_i);
        }
        total
    }
}

impl ElementKernel for QuadratureKernel {
    fn elements(&self) -> usize {
        self.elements
    }

    fn shear_parameter(&self, _k: usize) -> f64 {
        self.element.phi
    }

    fn mass(&self, _k: usize, m: &mut Block6) {
        *m = [[0.0; 6]; 6];
        self.element.add_mass(m);
    }

    fn force(&self, k: usize, e: &[f64; 6], d: &[f64; 6], w: f64, alpha: f64, out: &mut [f64; 6]) {
        let mut inertial = [0.0; 6];
        self.element
            .add_inertial_force(self.x_a(k), w, alpha, e, d, &mut inertial);
        let mut internal = [0.0; 6];
        self.element.add_internal_force(e, &mut internal);
        for i in 0..6 {
            out[i] = inertial[i] - internal[i];
        }
    }

    fn inertial_force(
        &self,
        k: usize,
        e: &[f64; 6],
        d: &[f64; 6],
        w: f64,
        alpha: f64,
        out: &mut [f64; 6],
    ) {
        *out = [0.0; 6];
        self.element
            .add_inertial_force(self.x_a(k), w, alpha, e, d, out);
    }

    fn elastic_force(&self, _k: usize, e: &[f64; 6], out: &mut [f64; 6]) {
        *out = [0.0; 6];
        self.element.add_internal_force(e, out);
    }

    fn elastic_stiffness(&self, _k: usize, e: &[f64; 6], out: &mut Block6) -> bool {
        *out = [[0.0; 6]; 6];
        self.element.add_tangent(e, out);
        true
    }

    fn strain_energy(&self, _k: usize, e: &[f64; 6]) -> Option<f64> {
        Some(self.element.energy(e))
    }

    fn linear_stiffness(&self, _k: usize, out: &mut Block6) -> bool {
        *out = [[0.0; 6]; 6];
        self.linear.add_tangent(&[0.0; 6], out);
        true
    }
}

impl HubKernel for QuadratureKernel {
    fn hub_mass(&self, k: usize, e: &[f64; 6], r: &mut [f64; 6]) -> f64 {
        // ∫rho N^T [w^2 s - alpha B^T s - 2 w B^T s'] with (w, alpha, s') = (0, -1, 0) is R_e.
        *r = [0.0; 6];
        self.element
            .add_inertial_force(self.x_a(k), 0.0, -1.0, e, &[0.0; 6], r);
        self.polar_inertia(k, e)
    }

    fn hub_force(&self, k: usize, e: &[f64; 6], d: &[f64; 6], w: f64) -> f64 {
        // With (w, alpha, s') = (1, 0, 0) the inertial force is S_e(e) = S0_e + M_e e.
        let mut s = [0.0; 6];
        self.element
            .add_inertial_force(self.x_a(k), 1.0, 0.0, e, &[0.0; 6], &mut s);
        -2.0 * w * s.iter().zip(d).map(|(a, b)| a * b).sum::<f64>()
    }
}
