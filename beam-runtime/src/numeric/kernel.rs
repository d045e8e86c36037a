//! The numeric formalism's element kernel: the element quantities of [`Element`] (Gauss
//! quadrature of the energies' derivatives at every evaluation) behind the
//! [`ElementKernel`] and [`HubKernel`] traits, so that the numeric formalism is assembled by the
//! same code as the generated systems.

use super::element::{Element, GAUSS5};
use super::shape::shape_at;
use crate::assembly::{Block6, ElementKernel, HubKernel};
use crate::params::BeamParams;
use crate::section::ElementSection;

/// The elements of one beam, evaluated by quadrature.
#[derive(Clone, Debug)]
pub struct QuadratureKernel {
    /// One element per element of the beam, or a single one shared by all of a uniform beam.
    pub(crate) elements_: Vec<Element>,
    /// The model-1 elements, for the linear stiffness of Rayleigh damping (shared likewise).
    pub(super) linear: Vec<Element>,
    /// Every element's section.
    pub(super) sections: Vec<ElementSection>,
    pub(super) params: BeamParams,
    pub(super) elements: usize,
}

/// Index into a list of elements that is either one per element or one shared.
#[inline]
fn pick<T>(list: &[T], k: usize) -> &T {
    &list[if list.len() == 1 { 0 } else { k }]
}

impl QuadratureKernel {
    /// Element `k`.
    #[inline]
    pub(crate) fn element(&self, k: usize) -> &Element {
        pick(&self.elements_, k)
    }

    /// The undeformed start coordinate `x_a` of element `k`.
    pub(super) fn x_a(&self, k: usize) -> f64 {
        self.params.hub_radius + k as f64 * self.element(k).l
    }

    /// `∫rho |s|^2 dV` of element `k` at `e`, by five-point quadrature (exact: the integrand
    /// is of degree 7 in `xi`).
    pub(super) fn polar_inertia(&self, k: usize, e: &[f64; 6]) -> f64 {
        let el = self.element(k);
        let sec = &self.sections[k];
        // A rigidly turning section keeps int rho y^2 dA = rho I (no psi^2 term).
        let section = if el.rigid_sections() { 0.0 } else { 1.0 };
        let mut total = 0.0;
        for (xi, w) in GAUSS5 {
            let s = shape_at(xi, el.l, el.phi);
            let (rho_a, rho_i) = (
                ElementSection::at(sec.rho_a, xi),
                ElementSection::at(sec.rho_i, xi),
            );
            let d = |n: &[f64; 6]| n.iter().zip(e).map(|(a, b)| a * b).sum::<f64>();
            let x = self.x_a(k) + xi * el.l + d(&s.nx0);
            let (ux1, uy) = (d(&s.nx1), d(&s.ny));
            total += w
                * el.l
                * (rho_a * (x * x + uy * uy) + section * rho_i / (el.l * el.l) * ux1 * ux1 + rho_i);
        }
        total
    }
}

impl ElementKernel for QuadratureKernel {
    fn elements(&self) -> usize {
        self.elements
    }

    fn shear_parameter(&self, k: usize) -> f64 {
        self.element(k).phi
    }

    fn one_axial_force(&self) -> bool {
        self.element(0).terms().one_axial_force()
    }

    fn section(&self, k: usize) -> &ElementSection {
        &self.sections[k]
    }

    fn mass(&self, k: usize, m: &mut Block6) {
        *m = [[0.0; 6]; 6];
        self.element(k).add_mass(m);
    }

    fn force(&self, k: usize, e: &[f64; 6], d: &[f64; 6], w: f64, alpha: f64, out: &mut [f64; 6]) {
        let mut inertial = [0.0; 6];
        self.element(k)
            .add_inertial_force(self.x_a(k), w, alpha, e, d, &mut inertial);
        let mut internal = [0.0; 6];
        self.element(k).add_internal_force(e, &mut internal);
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
        self.element(k)
            .add_inertial_force(self.x_a(k), w, alpha, e, d, out);
    }

    fn elastic_force(&self, k: usize, e: &[f64; 6], out: &mut [f64; 6]) {
        *out = [0.0; 6];
        self.element(k).add_internal_force(e, out);
    }

    fn elastic_stiffness(&self, k: usize, e: &[f64; 6], out: &mut Block6) -> bool {
        *out = [[0.0; 6]; 6];
        self.element(k).add_tangent(e, out);
        true
    }

    fn strain_energy(&self, k: usize, e: &[f64; 6]) -> Option<f64> {
        Some(self.element(k).energy(e))
    }

    fn linear_stiffness(&self, k: usize, out: &mut Block6) -> bool {
        *out = [[0.0; 6]; 6];
        pick(&self.linear, k).add_tangent(&[0.0; 6], out);
        true
    }
}

impl HubKernel for QuadratureKernel {
    fn hub_mass(&self, k: usize, e: &[f64; 6], r: &mut [f64; 6]) -> f64 {
        // ∫rho N^T [w^2 s - alpha B^T s - 2 w B^T s'] with (w, alpha, s') = (0, -1, 0) is R_e.
        *r = [0.0; 6];
        self.element(k)
            .add_inertial_force(self.x_a(k), 0.0, -1.0, e, &[0.0; 6], r);
        self.polar_inertia(k, e)
    }

    fn hub_force(&self, k: usize, e: &[f64; 6], d: &[f64; 6], w: f64) -> f64 {
        // With (w, alpha, s') = (1, 0, 0) the inertial force is S_e(e) = S0_e + M_e e.
        let mut s = [0.0; 6];
        self.element(k)
            .add_inertial_force(self.x_a(k), 1.0, 0.0, e, &[0.0; 6], &mut s);
        -2.0 * w * s.iter().zip(d).map(|(a, b)| a * b).sum::<f64>()
    }
}
