//! The paper's pure numerical formalism ("num", Table II): equations of motion assembled at every
//! evaluation from element level by Gauss quadrature, Jacobian left to finite differences.
//!
//! It is derived from the energies of FORMULATION.md §3 independently of the symbolic route (it
//! shares only the parameter types), so it doubles as the check of the code `beam_system!`
//! generates. With a prescribed rotation theta(t) the equations are (FORMULATION.md §4)
//!
//! ```text
//! M q'' = w^2 (S0 + M q) - alpha (R0 + Gh q) - 2 w Gh q' - dU/dq - C q'
//! ```
//!
//! and the first-order system solved is `diag(I, M) [q, q']' = [q', f]`.

mod element;
pub mod free;
mod green_lagrange;
mod kernel;
pub mod modal;
mod shape;

pub(crate) use element::GAUSS5;
pub use element::{Element, Membrane, Terms, GEOMETRIC_ORDER_FULL};
pub use kernel::QuadratureKernel;
pub use shape::{shape_at, ShapeAt};

use nalgebra::DMatrix;

use crate::assembly::mesh::{for_each_entry, gather, scatter, FULL_BLOCK};
use crate::assembly::{assert_length, Assembly, Corotational, ElementKernel};
use crate::error::Error;
use crate::params::{validate_elements, BeamParams};
use crate::rotation::{spin_up, Rotation};
use crate::section::{ElementSection, Sections};

pub use crate::assembly::Damping;

/// Run-time configuration of a [`NumericBeam`].
#[derive(Clone, Debug)]
pub struct NumericConfig {
    /// Number of equal elements.
    pub elements: usize,
    /// Timoshenko shear (true) or Euler-Bernoulli (false).
    pub shear: bool,
    /// 0, 1, 2: the paper's models 1, 2, 3; [`GEOMETRIC_ORDER_FULL`] (3): model 4, the
    /// complete Green-Lagrange strains.
    pub geometric_order: u8,
    /// The prescribed rotation of the floating frame.
    pub rotation: Rotation,
    /// Physical parameters.
    pub params: BeamParams,
    /// Structural damping.
    pub damping: Damping,
    /// Membrane-strain treatment of model 3 (the paper's, or locking-free averaged).
    pub membrane: Membrane,
    /// Keep the shear geometric term `U_nl12 = kG ∫u_x,x [(u_x,y)^2 + u_x,y u_y,x]` (default
    /// `true`, as in the paper's models 2 and 3). With Timoshenko elements fine enough to
    /// represent the foreshortening, `u_x,x` turns compressive and this term makes model 3's
    /// energy unbounded below: the benchmark breaks down from about 64 elements (every solver
    /// stalls near t = 5.5 s: the 64-element row of the report's stability matrix, `cargo run
    /// --release --example paper`). `false` leaves it out, a diagnostic variant that then converges
    /// like the Euler-Bernoulli model.
    pub shear_geometric: bool,
    /// Take every element's strains in the frame of its own chord (co-rotational, see
    /// [`Corotational`]) instead of the floating frame, and let the sections turn rigidly in
    /// the kinetic energy ([`Element::with_rigid_sections`]). Default `false` (the paper's
    /// formulation).
    pub corotational: bool,
    /// The cross-section along the span: [`Sections::Uniform`] (the default) takes the
    /// section of `params`.
    pub sections: Sections,
    /// Let every element carry the linear variation of the centrifugal tension along it
    /// instead of its mean: a quadratic axial field condensed against the centrifugal load
    /// (FORMULATION.md §3, "The centrifugal tension along an element"). Requires the averaged
    /// membrane of models 3 and 4, whose elements carry one axial force (building the beam
    /// refuses it elsewhere, with the setter's error). Default `false`. It
    /// is read when the beam is built; `assembly_mut().set_linear_tension` changes the
    /// assembly alone.
    pub linear_tension: bool,
}

impl Default for NumericConfig {
    /// The paper's benchmark: 4 elements, model 3, Timoshenko, spin-up to 6 rad/s in 15 s.
    fn default() -> Self {
        NumericConfig {
            elements: 4,
            shear: true,
            geometric_order: 2,
            rotation: spin_up(6.0, 15.0),
            params: BeamParams::default(),
            damping: Damping::None,
            membrane: Membrane::Paper,
            shear_geometric: true,
            corotational: false,
            sections: Sections::Uniform,
            linear_tension: false,
        }
    }
}

/// What a beam's coordinates are, for the panics of its outputs.
const COORDINATES: &str = "the coordinates q of this beam";

/// The numeric beam formalism: a [`BeamModel`](crate::BeamModel) whose forces are assembled by
/// quadrature at every evaluation, through the same [`Assembly`] as the generated systems.
#[derive(Clone, Debug)]
pub struct NumericBeam {
    config: NumericConfig,
    assembly: Assembly<NumericKernel>,
}

/// The numeric formalism's kernel as the assemblies hold it: quadrature, with the strains in
/// the floating frame or in each element's chord frame ([`NumericConfig::corotational`]).
pub type NumericKernel = Corotational<QuadratureKernel>;

crate::__forward_beam_system!(NumericBeam, assembly);

impl NumericBeam {
    /// Validates `config` and builds the beam.
    pub fn new(config: NumericConfig) -> Result<Self, Error> {
        let kernel = Self::kernel_of(&config)?;
        let assembly = Assembly::new(
            kernel,
            config.params,
            config.rotation.clone(),
            config.damping,
        )?
        .with_linear_tension(config.linear_tension)?;
        Ok(NumericBeam { config, assembly })
    }

    /// The element kernel of a validated configuration.
    pub(crate) fn kernel_of(config: &NumericConfig) -> Result<NumericKernel, Error> {
        config.params.validate()?;
        validate_elements(config.elements)?;
        if config.geometric_order > GEOMETRIC_ORDER_FULL {
            return Err(Error::InvalidParameter {
                field: "geometric_order",
                value: config.geometric_order as f64,
                reason: "must be 0, 1, 2 (the paper's models 1, 2, 3) or 3 (model 4, \
                         GEOMETRIC_ORDER_FULL)",
            });
        }
        config.rotation.validate()?;
        config.damping.validate()?;
        let l = config.params.length / config.elements as f64;
        let terms = Terms {
            shear: config.shear,
            order: config.geometric_order,
            membrane: config.membrane,
            shear_geometric: config.shear_geometric,
        };
        let sections = if config.geometric_order == GEOMETRIC_ORDER_FULL {
            config.sections.resolve_model_4(
                &config.params,
                config.elements,
                config.shear && config.shear_geometric,
            )?
        } else {
            config.sections.resolve(&config.params, config.elements)?
        };
        // A uniform beam shares one element (and one model-1 element) between all.
        let distinct = if config.sections.is_uniform() {
            &sections[..1]
        } else {
            &sections[..]
        };
        let element = |sec: &ElementSection, terms: Terms| {
            Element::with_section(sec, l, terms).with_rigid_sections(config.corotational)
        };
        let kernel = QuadratureKernel {
            elements_: distinct.iter().map(|sec| element(sec, terms)).collect(),
            linear: distinct
                .iter()
                .map(|sec| Element::with_section(sec, l, Terms { order: 0, ..terms }))
                .collect(),
            sections,
            params: config.params,
            elements: config.elements,
        };
        Ok(Corotational::new(kernel, l, config.corotational))
    }

    /// The configuration.
    pub fn config(&self) -> &NumericConfig {
        &self.config
    }

    /// Element 0 (on a uniform beam, every element; see [`element_at`](Self::element_at)).
    pub fn element(&self) -> &Element {
        self.element_at(0)
    }

    /// Element `k`.
    ///
    /// # Panics
    ///
    /// If `k` is not below [`NumericConfig::elements`].
    pub fn element_at(&self, k: usize) -> &Element {
        let elements = self.config.elements;
        assert!(k < elements, "element {k} of a beam of {elements} elements");
        self.assembly.kernel().inner().element(k)
    }

    /// The assembly of this beam's kernels.
    pub fn assembly(&self) -> &Assembly<NumericKernel> {
        &self.assembly
    }

    /// The assembly of this beam's kernels, mutable: for a tip body, gravity or a tip load.
    pub fn assembly_mut(&mut self) -> &mut Assembly<NumericKernel> {
        &mut self.assembly
    }

    fn n(&self) -> usize {
        3 * self.config.elements
    }

    /// Assembles a per-element 6 x 6 matrix.
    fn assemble(&self, mut element: impl FnMut(usize, &mut [[f64; 6]; 6])) -> DMatrix<f64> {
        let mut out = DMatrix::zeros(self.n(), self.n());
        for k in 0..self.config.elements {
            let mut me = [[0.0; 6]; 6];
            element(k, &mut me);
            for_each_entry(k, FULL_BLOCK, |i, j, a, b| out[(i, j)] += me[a][b]);
        }
        out
    }

    /// The assembled mass matrix `M` (n x n), with the tip body's at the undeformed tip
    /// (its lever turned with the tip: [`Assembly::mass_matrix_at`](crate::Assembly::mass_matrix_at)).
    pub fn mass_matrix(&self) -> DMatrix<f64> {
        self.assembly.mass_matrix().clone()
    }

    /// The assembled strain energy `U(q)`.
    ///
    /// # Panics
    ///
    /// If `q` is not of the beam's size (`assembly().dof()`), as the internal force, the
    /// tangent stiffness, the polar inertia, the forces and the Jacobi integral below (whose
    /// state is twice that long).
    pub fn strain_energy(&self, q: &[f64]) -> f64 {
        assert_length("q", q, self.n(), COORDINATES);
        let kernel = self.assembly.kernel();
        (0..self.config.elements)
            .map(|k| {
                self.element_at(k)
                    .energy(&kernel.strain_coordinates(&gather(q, k)))
            })
            .sum()
    }

    /// The assembled internal force `dU/dq` into `out` (overwritten).
    pub fn internal_force(&self, q: &[f64], out: &mut [f64]) {
        assert_length("q", q, self.n(), COORDINATES);
        assert_length("out", out, self.n(), COORDINATES);
        out.fill(0.0);
        for k in 0..self.config.elements {
            let mut fe = [0.0; 6];
            self.assembly
                .kernel()
                .elastic_force(k, &gather(q, k), &mut fe);
            scatter(out, k, &fe);
        }
    }

    /// The assembled tangent stiffness `d^2 U / dq^2` at `q`.
    pub fn tangent_stiffness(&self, q: &[f64]) -> DMatrix<f64> {
        assert_length("q", q, self.n(), COORDINATES);
        self.assemble(|k, ke| {
            self.assembly
                .kernel()
                .elastic_stiffness(k, &gather(q, k), ke);
        })
    }

    /// The hub's share `m_tt(q)` of the mass: the polar moment of inertia `∫rho |s|^2 dV` of
    /// the deformed beam about the hub with the attachments' share (a tip body, point masses,
    /// the linear tension's `e^T C_e e`), as
    /// [`Assembly::polar_inertia`](crate::Assembly::polar_inertia). In chord frames the
    /// sections turn rigidly and their `rho I psi^2` is not in it
    /// ([`Element::with_rigid_sections`]).
    pub fn polar_inertia(&self, q: &[f64]) -> f64 {
        self.assembly.polar_inertia(q)
    }

    /// The Jacobi integral at constant rate `omega`: `1/2 q'^T M q' + U(q) - 1/2 omega^2 ∫rho|s|^2`,
    /// conserved by the undamped beam spinning at constant rate.
    pub fn jacobi_integral(&self, y: &[f64], omega: f64) -> f64 {
        assert_length("y", y, 2 * self.n(), "the state [q, q'] of this beam");
        let (q, qd) = y.split_at(self.n());
        let v = nalgebra::DVector::from_column_slice(qd);
        0.5 * v.dot(&(self.assembly.mass_matrix_at(q) * &v)) + self.strain_energy(q)
            - 0.5 * omega * omega * self.polar_inertia(q)
    }

    /// The generalized force `f(t, q, q')` of `M q'' = f` into `out` (overwritten).
    pub fn acceleration_force(&self, t: f64, q: &[f64], qd: &[f64], out: &mut [f64]) {
        for (field, v) in [("q", q), ("qd", qd), ("out", &*out)] {
            assert_length(field, v, self.n(), COORDINATES);
        }
        self.assembly.force(t, q, qd, out);
    }

    /// `w^2 (S0 + M q) - alpha (R0 + Gh q) - 2 w Gh q' - dU/dq - C q'` at frame rate `w` and
    /// acceleration `alpha`, into `out` (overwritten), with the attachments' terms (a tip
    /// body's lever turned exactly, FORMULATION.md §4).
    pub fn force_at_rate(&self, w: f64, alpha: f64, q: &[f64], qd: &[f64], out: &mut [f64]) {
        for (field, v) in [("q", q), ("qd", qd), ("out", &*out)] {
            assert_length(field, v, self.n(), COORDINATES);
        }
        self.assembly.force_at_rate(w, alpha, q, qd, out);
    }
}
