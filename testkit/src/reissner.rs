//! A geometrically exact, shear-deformable planar beam (Reissner's plane finite-strain rod) in a
//! frame rotating with the hub, discretised independently of the project's floating-frame
//! elements.
//!
//! # Model
//!
//! The beam is Reissner's plane rod (E. Reissner, *On one-dimensional finite-strain beam
//! theory: the plane problem*, ZAMP 23 (1972) 795-804), in the form of J. C. Simo and
//! L. Vu-Quoc (*On the dynamics of flexible beams under large overall motions - the plane case*,
//! J. Appl. Mech. 53 (1986) 849-863): a centreline `p(s) = (x, y)` and a section rotation
//! `theta(s)`, both measured in the floating frame that turns with the hub angle `theta_h(t)` of a
//! [`Rotation`] law. Its objective strains are
//!
//! ```text
//! Gamma = R(theta)^T p' - (1, 0)     (axial strain Gamma_1, shear strain Gamma_2)
//! kappa = theta'                      (curvature)
//! ```
//!
//! and, by default ([`MaterialLaw::Stretch`]), the material law is linear in them: axial force
//! `N = EA Gamma_1`, shear force `Q = kappa_s G A Gamma_2`, bending moment `M = EI kappa`.
//! Nothing else is approximated: no small rotation, small strain or moderate-rotation
//! truncation enters the kinematics, so rotations of any size (several turns) and finite
//! stretch are described exactly.
//!
//! # The St Venant-Kirchhoff law
//!
//! [`MaterialLaw::GreenLagrange`] gives the same rod the law of a St Venant-Kirchhoff
//! material instead, the energy `∫(E/2 E_xx^2 + kappa_s G/2 gamma^2) dV` of the Green-Lagrange
//! strains of its own kinematics (the law of the project's model 4, so that a model-4 beam
//! can be checked against an exact solution of the same material at finite strain). A point
//! at height `y` of the section through `s` sits at `p(s) + y d(theta)`,
//! `d = (-sin theta, cos theta)`, so with `a = R(theta)^T p' = (a_1, a_2)`:
//!
//! ```text
//! E_xx  = e - y kappa a_1 + y^2 kappa^2 / 2,   e = (a_1^2 + a_2^2 - 1) / 2,
//! gamma = 2 E_xy = a_2,                        E_yy = 0 (the section is rigid),
//! w = EA/2 e^2 + EI/2 kappa^2 (a_1^2 + e) + E J_4/8 kappa^4 + kappa_s G A/2 a_2^2
//! ```
//!
//! per unit length (`J_4 = ∫y^4 dA`, the odd moments of a symmetric section vanish). It is a
//! section integral of squares, so it is never negative, and it equals the default law to
//! first order in the strains; the two differ at finite stretch (at an axial strain of 5 %,
//! by about 7.6 % in the axial force).
//!
//! # Discretisation
//!
//! `N` equal segments of undeformed length `h = L / N`, node 0 clamped at `(r_hub, 0)` with
//! `theta_0 = 0`. Positions and rotations are interpolated linearly along each segment and the
//! strains are evaluated at its midpoint, one-point Gauss quadrature:
//!
//! ```text
//! Gamma_i = R(theta_m)^T (p_i - p_(i-1)) / h - (1, 0),  theta_m = (theta_i + theta_(i-1)) / 2,
//! kappa_i = (theta_i - theta_(i-1)) / h,
//! U = sum_i h [EA/2 Gamma_1^2 + kappa_s G A/2 Gamma_2^2 + EI/2 kappa_i^2].
//! ```
//!
//! This is the two-node Simo-Vu-Quoc element with reduced (one-point) integration, the
//! nonlinear version of the element of T. J. R. Hughes, R. L. Taylor and W. Kanoknukulchai
//! (IJNME 11 (1977) 1529-1543). The energy is invariant under a rigid rotation of the whole
//! chain, and one-point evaluation is what keeps the element free of shear locking: each
//! segment has exactly three strains for its three deformation modes, so a slender beam is not
//! forced to shear when it bends. The error is `O(h^2)`; for a small-deflection cantilever under
//! a tip load it is exactly `-P L^3 / (12 EI N^2)` (the tests measure it).
//!
//! # Inertia and the rotating frame
//!
//! Masses are lumped: node `i` carries `m_i = rho A h` and the rotary inertia
//! `J_i = rho I h` (half of both at the free end; the clamped node does not move). The
//! kinetic energy in the floating frame is exact,
//!
//! ```text
//! T = sum_i m_i/2 |p_i' + w J p_i|^2 + J_i/2 (theta_i' + w)^2,   J = [[0, -1], [1, 0]],
//! ```
//!
//! `w = theta_h'`, `alpha = theta_h''`, since a section turns with `theta_i + theta_h` in the
//! inertial frame. Lagrange's equations give
//!
//! ```text
//! m_i (p_i'' + 2 w J p_i' + alpha J p_i - w^2 p_i) = -dU/dp_i + F_tip delta_iN,
//! J_i (theta_i'' + alpha)                         = -dU/dtheta_i + M_tip delta_iN,
//! ```
//!
//! with exact Coriolis, Euler and centrifugal terms; the rotary inertia adds the Euler moment
//! `-J_i alpha` (the centrifugal term of a section's own spin is a constant and drops out).
//! Tip loads are fixed in the floating frame.
//!
//! # State and system
//!
//! The coordinates are interleaved per node, `q = [x_1, y_1, theta_1, ..., x_N, y_N, theta_N]`
//! (so the Newton matrix of the integrators is banded, half-bandwidth 5), and the state is
//! `y = [q, q']`. The equations are divided by the lumped masses, so the mass matrix is the
//! identity ([`MassKind::Identity`]) and the system declares its second-order structure, an
//! analytic Jacobian and the Jacobian's structural non-zeros.
//!
//! # Static equilibrium
//!
//! [`ReissnerBeam::solve_static`] finds equilibrium at a constant rate `w` under constant tip
//! loads by Newton's method on the gradient of the total potential
//! `U - sum_i m_i w^2/2 |p_i|^2 - F_tip . p_N - M_tip theta_N`, with the load (and `w^2`)
//! raised in steps that are cut back when an increment fails to converge.

use std::fmt;

use beam_runtime::beam::uniform_grid;
use beam_runtime::params::validate_elements;
use beam_runtime::rotation::spin_up;
use beam_runtime::{
    integrate, AbsTol, BeamModel, BeamParams, Error, MassKind, Method, OdeSystem, Options,
    Rotation, SecondOrder, Stats,
};
use nalgebra::DMatrix;

/// Loads at the free end, fixed in the floating frame (they turn with the hub).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TipLoad {
    /// Force along the floating `x` axis (N).
    pub fx: f64,
    /// Force along the floating `y` axis (N).
    pub fy: f64,
    /// Moment about the `z` axis, counter-clockwise positive (N m).
    pub moment: f64,
}

impl TipLoad {
    /// A tip force `(fx, fy)` without moment.
    pub fn force(fx: f64, fy: f64) -> Self {
        TipLoad {
            fx,
            fy,
            moment: 0.0,
        }
    }
}

/// How the section's energy follows from the rod's strains (see the module documentation).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum MaterialLaw {
    /// Linear in Reissner's strains: `N = EA Gamma_1`, `Q = kappa_s G A Gamma_2`,
    /// `M = EI kappa` (Simo and Vu-Quoc's rod).
    #[default]
    Stretch,
    /// St Venant-Kirchhoff: the energy of the Green-Lagrange strains of the rod's kinematics.
    GreenLagrange,
}

/// The section stiffnesses and the law: the energy per unit length `w(a_1, a_2, kappa)` of a
/// segment, with its gradient and Hessian in those three variables.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Section {
    law: MaterialLaw,
    ea: f64,
    kga: f64,
    ei: f64,
    /// `E J_4`.
    ej4: f64,
}

/// `w`, `dw/d(a_1, a_2, kappa)` and `d^2 w / d(a_1, a_2, kappa)^2` at one segment.
struct Density {
    w: f64,
    g: [f64; 3],
    h: [[f64; 3]; 3],
}

impl Section {
    fn density(&self, a1: f64, a2: f64, kappa: f64) -> Density {
        let Section {
            law,
            ea,
            kga,
            ei,
            ej4,
        } = *self;
        match law {
            MaterialLaw::Stretch => {
                let g1 = a1 - 1.0;
                Density {
                    w: 0.5 * (ea * g1 * g1 + kga * a2 * a2 + ei * kappa * kappa),
                    g: [ea * g1, kga * a2, ei * kappa],
                    h: [[ea, 0.0, 0.0], [0.0, kga, 0.0], [0.0, 0.0, ei]],
                }
            }
            MaterialLaw::GreenLagrange => {
                let e = 0.5 * (a1 * a1 + a2 * a2 - 1.0);
                let k2 = kappa * kappa;
                let b = a1 * a1 + e;
                let h13 = 3.0 * ei * kappa * a1;
                let h23 = ei * kappa * a2;
                Density {
                    w: 0.5 * ea * e * e
                        + 0.5 * ei * k2 * b
                        + 0.125 * ej4 * k2 * k2
                        + 0.5 * kga * a2 * a2,
                    g: [
                        ea * e * a1 + 1.5 * ei * k2 * a1,
                        ea * e * a2 + 0.5 * ei * k2 * a2 + kga * a2,
                        ei * kappa * b + 0.5 * ej4 * k2 * kappa,
                    ],
                    h: [
                        [ea * (a1 * a1 + e) + 1.5 * ei * k2, ea * a1 * a2, h13],
                        [ea * a1 * a2, ea * (a2 * a2 + e) + 0.5 * ei * k2 + kga, h23],
                        [h13, h23, ei * b + 1.5 * ej4 * k2],
                    ],
                }
            }
        }
    }
}

/// The strains of one segment, evaluated at its midpoint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SegmentStrain {
    /// Axial strain `Gamma_1`.
    pub axial: f64,
    /// Shear strain `Gamma_2`.
    pub shear: f64,
    /// Curvature `kappa` (1/m).
    pub curvature: f64,
}

/// What the energy of one segment needs: the direction of the midpoint section and the
/// components of the stretched tangent in it.
struct Segment {
    /// `cos theta_m`.
    c: f64,
    /// `sin theta_m`.
    s: f64,
    /// `a = R(theta_m)^T (p_i - p_(i-1)) / h`, so that `Gamma = a - (1, 0)`.
    a1: f64,
    a2: f64,
    /// Curvature.
    kappa: f64,
}

/// The element map `B` from a segment's six nodal coordinates
/// `(x_(i-1), y_(i-1), theta_(i-1), x_i, y_i, theta_i)` to its local variables
/// `(d_x, d_y, theta_m, kappa)`, `d = p_i - p_(i-1)`; `inv_h` is `1/h`.
fn element_map(inv_h: f64) -> [[f64; 6]; 4] {
    [
        [-1.0, 0.0, 0.0, 1.0, 0.0, 0.0],
        [0.0, -1.0, 0.0, 0.0, 1.0, 0.0],
        [0.0, 0.0, 0.5, 0.0, 0.0, 0.5],
        [0.0, 0.0, -inv_h, 0.0, 0.0, inv_h],
    ]
}

/// The discretised Reissner beam in the rotating frame: an [`OdeSystem`] with state
/// `[q, q']`, `q = [x_1, y_1, theta_1, ..., x_N, y_N, theta_N]` (nodal positions and section
/// rotations in the floating frame), node 0 clamped at `(r_hub, 0)`.
#[derive(Clone, Debug)]
pub struct ReissnerBeam {
    params: BeamParams,
    rotation: Rotation,
    segments: usize,
    h: f64,
    section: Section,
    /// Lumped translational mass of nodes 1..=N.
    node_mass: Vec<f64>,
    /// Lumped rotary inertia of nodes 1..=N.
    node_inertia: Vec<f64>,
    load: TipLoad,
    /// Scratch: the strain-energy gradient of the last right-hand side.
    gradient: Vec<f64>,
    pattern: Vec<(usize, usize)>,
}

impl ReissnerBeam {
    /// A beam of `segments` segments with the section and material of `params`, in the frame
    /// of `rotation`, without tip loads.
    pub fn new(params: BeamParams, rotation: Rotation, segments: usize) -> Result<Self, Error> {
        params.validate()?;
        rotation.validate()?;
        validate_elements(segments)?;
        let h = params.length / segments as f64;
        let rho_a = params.mass_per_length;
        let rho_i = rho_a * params.second_moment / params.area;
        let end = |i: usize| if i + 1 == segments { 0.5 } else { 1.0 };
        let node_mass = (0..segments).map(|i| end(i) * rho_a * h).collect();
        let node_inertia = (0..segments).map(|i| end(i) * rho_i * h).collect();
        let n = 3 * segments;
        let mut pattern: Vec<(usize, usize)> = (0..n).map(|i| (i, n + i)).collect();
        for row in 0..n {
            let node = row / 3;
            for col_node in node.saturating_sub(1)..(node + 2).min(segments) {
                for c in 0..3 {
                    pattern.push((n + row, 3 * col_node + c));
                }
            }
            // Coriolis couples the two velocity components of a node.
            match row % 3 {
                0 => pattern.push((n + row, n + row + 1)),
                1 => pattern.push((n + row, n + row - 1)),
                _ => {}
            }
        }
        Ok(ReissnerBeam {
            params,
            rotation,
            segments,
            h,
            section: Section {
                law: MaterialLaw::Stretch,
                ea: params.youngs_modulus * params.area,
                kga: params.kappa_g() * params.area,
                ei: params.youngs_modulus * params.second_moment,
                ej4: params.youngs_modulus * params.fourth_moment_or_default(),
            },
            node_mass,
            node_inertia,
            load: TipLoad::default(),
            gradient: vec![0.0; n],
            pattern,
        })
    }

    /// The same beam with constant tip loads (fixed in the floating frame) in its dynamics.
    pub fn with_tip_load(mut self, load: TipLoad) -> Self {
        self.load = load;
        self
    }

    /// The same beam with the material law `law` (the default is [`MaterialLaw::Stretch`]).
    pub fn with_law(mut self, law: MaterialLaw) -> Self {
        self.section.law = law;
        self
    }

    /// The material law.
    pub fn law(&self) -> MaterialLaw {
        self.section.law
    }

    /// The tip loads of the dynamics.
    pub fn tip_load(&self) -> TipLoad {
        self.load
    }

    /// The rotation law of the floating frame.
    pub fn rotation(&self) -> &Rotation {
        &self.rotation
    }

    /// Number of segments `N`.
    pub fn segments(&self) -> usize {
        self.segments
    }

    /// Number of coordinates, `3 N`.
    pub fn coordinates(&self) -> usize {
        3 * self.segments
    }

    /// Undeformed segment length `h = L / N`.
    pub fn segment_length(&self) -> f64 {
        self.h
    }

    /// Section stiffnesses `(EA, kappa_s G A, EI)`.
    pub fn stiffnesses(&self) -> (f64, f64, f64) {
        (self.section.ea, self.section.kga, self.section.ei)
    }

    /// The coordinates of the undeformed, straight beam along the floating `x` axis.
    pub fn reference_coordinates(&self) -> Vec<f64> {
        let mut q = vec![0.0; self.coordinates()];
        for j in 1..=self.segments {
            q[3 * j - 3] = self.params.hub_radius + j as f64 * self.h;
        }
        q
    }

    /// The elastic tip displacement `(u_x, u_y)` in the floating frame, `u_x` measured from
    /// the undeformed tip at `r_hub + L`. Takes a state `[q, q']` or the coordinates `q` alone.
    pub fn tip(&self, y: &[f64]) -> (f64, f64) {
        let n = self.coordinates();
        (
            y[n - 3] - self.params.hub_radius - self.params.length,
            y[n - 2],
        )
    }

    /// The rotation of the tip section in the floating frame (rad). Takes `[q, q']` or `q`.
    pub fn tip_rotation(&self, y: &[f64]) -> f64 {
        y[self.coordinates() - 1]
    }

    /// `(x, y, theta)` of node `j` (0 the clamp).
    #[inline]
    fn node(&self, q: &[f64], j: usize) -> [f64; 3] {
        if j == 0 {
            [self.params.hub_radius, 0.0, 0.0]
        } else {
            [q[3 * j - 3], q[3 * j - 2], q[3 * j - 1]]
        }
    }

    /// Segment `i` (between nodes `i - 1` and `i`, `1 <= i <= N`).
    #[inline]
    fn segment(&self, q: &[f64], i: usize) -> Segment {
        let (a, b) = (self.node(q, i - 1), self.node(q, i));
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let (s, c) = (0.5 * (a[2] + b[2])).sin_cos();
        Segment {
            c,
            s,
            a1: (c * dx + s * dy) / self.h,
            a2: (-s * dx + c * dy) / self.h,
            kappa: (b[2] - a[2]) / self.h,
        }
    }

    /// The midpoint strains of every segment, from the root outwards.
    pub fn segment_strains(&self, q: &[f64]) -> Vec<SegmentStrain> {
        (1..=self.segments)
            .map(|i| {
                let g = self.segment(q, i);
                SegmentStrain {
                    axial: g.a1 - 1.0,
                    shear: g.a2,
                    curvature: g.kappa,
                }
            })
            .collect()
    }

    /// The strain energy `U(q)` (J).
    pub fn strain_energy(&self, q: &[f64]) -> f64 {
        (1..=self.segments)
            .map(|i| {
                let e = self.segment(q, i);
                self.h * self.section.density(e.a1, e.a2, e.kappa).w
            })
            .sum()
    }

    /// The gradient `dU/dq` of the strain energy into `g` (length `3 N`): the elastic
    /// restoring forces and moments on the free nodes, with the sign of a stiffness.
    pub fn strain_energy_gradient(&self, q: &[f64], g: &mut [f64]) {
        g.fill(0.0);
        let h = self.h;
        for i in 1..=self.segments {
            let e = self.segment(q, i);
            let [n, sq, moment] = self.section.density(e.a1, e.a2, e.kappa).g;
            // With N, Q, M = dw/d(a1, a2, kappa): dU/dd = R(theta_m) (N, Q),
            // dU/dtheta_m = h (N a2 - Q a1), dU/dkappa = h M.
            let gd = [n * e.c - sq * e.s, n * e.s + sq * e.c];
            let half_gphi = 0.5 * h * (n * e.a2 - sq * e.a1);
            if i > 1 {
                let k = 3 * (i - 2);
                g[k] -= gd[0];
                g[k + 1] -= gd[1];
                g[k + 2] += half_gphi - moment;
            }
            let k = 3 * (i - 1);
            g[k] += gd[0];
            g[k + 1] += gd[1];
            g[k + 2] += half_gphi + moment;
        }
    }

    /// Calls `add(j, k, K_jk)` for every segment with the `3 x 3` blocks of its stiffness
    /// `d^2 U / dq^2` between free nodes `j` and `k` (1-based node numbers).
    fn for_each_stiffness_block(
        &self,
        q: &[f64],
        mut add: impl FnMut(usize, usize, &[[f64; 3]; 3]),
    ) {
        let h = self.h;
        let b = element_map(1.0 / h);
        for i in 1..=self.segments {
            let e = self.segment(q, i);
            let Density { g, h: w2, .. } = self.section.density(e.a1, e.a2, e.kappa);
            let [n, sq, _] = g;
            let u1 = [e.c, e.s];
            let u2 = [-e.s, e.c];
            // Hessian in (d_x, d_y, theta_m, kappa), by the chain rule through
            // a = R(theta_m)^T d / h: da/dd = (u1, u2) / h, da1/dtheta_m = a2,
            // da2/dtheta_m = -a1, du1/dtheta_m = u2, du2/dtheta_m = -u1.
            let da_dphi = [e.a2, -e.a1];
            let mut hz = [[0.0; 4]; 4];
            for r in 0..2 {
                for c in 0..2 {
                    hz[r][c] = (w2[0][0] * u1[r] * u1[c]
                        + w2[0][1] * (u1[r] * u2[c] + u2[r] * u1[c])
                        + w2[1][1] * u2[r] * u2[c])
                        / h;
                }
                let [dn, dq] = [0, 1].map(|a| w2[a][0] * da_dphi[0] + w2[a][1] * da_dphi[1]);
                let dphi = (dn - sq) * u1[r] + (dq + n) * u2[r];
                hz[r][2] = dphi;
                hz[2][r] = dphi;
                let dkappa = w2[0][2] * u1[r] + w2[1][2] * u2[r];
                hz[r][3] = dkappa;
                hz[3][r] = dkappa;
            }
            hz[2][2] = h
                * (w2[0][0] * e.a2 * e.a2 - 2.0 * w2[0][1] * e.a1 * e.a2 + w2[1][1] * e.a1 * e.a1
                    - n * e.a1
                    - sq * e.a2);
            hz[2][3] = h * (w2[0][2] * e.a2 - w2[1][2] * e.a1);
            hz[3][2] = hz[2][3];
            hz[3][3] = h * w2[2][2];
            // K_e = B^T H B.
            let mut hb = [[0.0; 6]; 4];
            for r in 0..4 {
                for c in 0..6 {
                    hb[r][c] = (0..4).map(|k| hz[r][k] * b[k][c]).sum();
                }
            }
            let mut ke = [[0.0; 6]; 6];
            for r in 0..6 {
                for c in 0..6 {
                    ke[r][c] = (0..4).map(|k| b[k][r] * hb[k][c]).sum();
                }
            }
            for (bj, j) in [(0, i - 1), (1, i)] {
                if j == 0 {
                    continue;
                }
                for (bk, k) in [(0, i - 1), (1, i)] {
                    if k == 0 {
                        continue;
                    }
                    let mut block = [[0.0; 3]; 3];
                    for r in 0..3 {
                        for c in 0..3 {
                            block[r][c] = ke[3 * bj + r][3 * bk + c];
                        }
                    }
                    add(j, k, &block);
                }
            }
        }
    }

    /// The stiffness `d^2 U / dq^2` as a dense matrix (`3 N x 3 N`).
    pub fn stiffness_matrix(&self, q: &[f64]) -> DMatrix<f64> {
        let n = self.coordinates();
        let mut k = DMatrix::zeros(n, n);
        self.for_each_stiffness_block(q, |j, l, block| {
            for r in 0..3 {
                for c in 0..3 {
                    k[(3 * (j - 1) + r, 3 * (l - 1) + c)] += block[r][c];
                }
            }
        });
        k
    }

    /// Mass (for `x`, `y`) or rotary inertia (for `theta`) of coordinate `k`.
    #[inline]
    fn inertia_of(&self, k: usize) -> f64 {
        if k % 3 == 2 {
            self.node_inertia[k / 3]
        } else {
            self.node_mass[k / 3]
        }
    }

    /// The Jacobi integral at a constant rate `omega`, conserved by the free motion:
    /// `sum m_i/2 |p_i'|^2 + J_i/2 theta_i'^2 + U - sum (m_i |p_i|^2 + J_i) omega^2/2`
    /// minus the work potential of the tip loads (J).
    pub fn jacobi_integral(&self, y: &[f64], omega: f64) -> f64 {
        let n = self.coordinates();
        let (q, v) = y.split_at(n);
        let mut h = self.strain_energy(q);
        for k in 0..n {
            let m = self.inertia_of(k);
            h += 0.5 * m * v[k] * v[k];
            if k % 3 == 2 {
                h -= 0.5 * m * omega * omega;
            } else {
                h -= 0.5 * m * omega * omega * q[k] * q[k];
            }
        }
        h - self.load.fx * q[n - 3] - self.load.fy * q[n - 2] - self.load.moment * q[n - 1]
    }

    /// Static equilibrium at a constant rate `omega` under constant tip loads `load` (fixed in
    /// the floating frame), by Newton's method with load stepping from the undeformed beam.
    ///
    /// The load factor `lambda` runs from 0 to 1 in `options.load_steps` equal increments,
    /// scaling the tip loads and the centrifugal load (`lambda omega^2`); an increment whose
    /// Newton iteration fails is halved, down to a thousandth of the first.
    pub fn solve_static(
        &self,
        omega: f64,
        load: TipLoad,
        options: &StaticOptions,
    ) -> Result<StaticSolution, StaticError> {
        let n = self.coordinates();
        let scale = |k: usize| if k % 3 == 2 { 1.0 } else { self.params.length };
        let mut q = self.reference_coordinates();
        let mut lambda = 0.0;
        let first = 1.0 / options.load_steps.max(1) as f64;
        let mut step = first;
        let mut iterations = 0;
        let mut increments = 0;
        let mut g = vec![0.0; n];
        while lambda < 1.0 {
            let target = (lambda + step).min(1.0);
            let w2 = target * omega * omega;
            let mut trial = q.clone();
            let mut converged = false;
            let mut previous = f64::INFINITY;
            for _ in 0..options.max_iterations {
                iterations += 1;
                // Residual of the total potential and its Hessian.
                self.strain_energy_gradient(&trial, &mut g);
                for k in 0..n {
                    if k % 3 != 2 {
                        g[k] -= w2 * self.inertia_of(k) * trial[k];
                    }
                }
                g[n - 3] -= target * load.fx;
                g[n - 2] -= target * load.fy;
                g[n - 1] -= target * load.moment;
                let mut kt = self.stiffness_matrix(&trial);
                for k in 0..n {
                    if k % 3 != 2 {
                        kt[(k, k)] -= w2 * self.inertia_of(k);
                    }
                }
                let rhs = nalgebra::DVector::from_iterator(n, g.iter().map(|r| -r));
                let Some(dq) = kt.lu().solve(&rhs) else {
                    break;
                };
                let size = (0..n).map(|k| (dq[k] / scale(k)).abs()).fold(0.0, f64::max);
                if !size.is_finite() {
                    break;
                }
                for k in 0..n {
                    trial[k] += dq[k];
                }
                // Converged: the increment is below the tolerance, or quadratic convergence
                // has stalled at the rounding level a little above it.
                if size < options.tolerance
                    || (size < 1e3 * options.tolerance && size > 0.5 * previous)
                {
                    converged = true;
                    break;
                }
                previous = size;
            }
            if converged {
                q = trial;
                lambda = target;
                increments += 1;
                step = (2.0 * step).min(first);
            } else {
                step *= 0.5;
                if step < 1e-3 * first {
                    return Err(StaticError::NoConvergence {
                        load_factor: lambda,
                    });
                }
            }
        }
        let mut positions = vec![[self.params.hub_radius, 0.0]];
        let mut rotations = vec![0.0];
        for j in 1..=self.segments {
            let p = self.node(&q, j);
            positions.push([p[0], p[1]]);
            rotations.push(p[2]);
        }
        Ok(StaticSolution {
            tip: self.tip(&q),
            tip_rotation: self.tip_rotation(&q),
            q,
            positions,
            rotations,
            newton_iterations: iterations,
            load_increments: increments,
        })
    }
}

/// Settings of [`ReissnerBeam::solve_static`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StaticOptions {
    /// Number of equal load increments (before any cut-back). Default 10.
    pub load_steps: usize,
    /// Newton stops when the largest increment, positions divided by `L`, rotations in
    /// radians, falls below this. Default 1e-11.
    pub tolerance: f64,
    /// Newton iterations per load increment before it is cut back. Default 30.
    pub max_iterations: usize,
}

impl Default for StaticOptions {
    fn default() -> Self {
        StaticOptions {
            load_steps: 10,
            tolerance: 1e-11,
            max_iterations: 30,
        }
    }
}

/// A static equilibrium of the beam.
#[derive(Clone, Debug, PartialEq)]
pub struct StaticSolution {
    /// Coordinates `q` (interleaved `x, y, theta` of nodes 1..=N).
    pub q: Vec<f64>,
    /// Nodal positions `(x, y)` in the floating frame, nodes 0..=N (0 the clamp).
    pub positions: Vec<[f64; 2]>,
    /// Section rotations in the floating frame, nodes 0..=N (rad).
    pub rotations: Vec<f64>,
    /// The elastic tip displacement `(u_x, u_y)` (see [`ReissnerBeam::tip`]).
    pub tip: (f64, f64),
    /// The rotation of the tip section (rad).
    pub tip_rotation: f64,
    /// Newton iterations spent, over all increments.
    pub newton_iterations: usize,
    /// Load increments taken.
    pub load_increments: usize,
}

/// Why a static solve failed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StaticError {
    /// Newton's method did not converge even with a load increment cut to a thousandth; the
    /// last converged load factor is given (a limit point or bifurcation is near).
    NoConvergence {
        /// Load factor of the last converged equilibrium.
        load_factor: f64,
    },
}

impl fmt::Display for StaticError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StaticError::NoConvergence { load_factor } => write!(
                f,
                "static Newton iteration failed beyond load factor {load_factor}"
            ),
        }
    }
}

impl std::error::Error for StaticError {}

impl OdeSystem for ReissnerBeam {
    fn size(&self) -> usize {
        6 * self.segments
    }

    fn mass_kind(&self) -> MassKind {
        MassKind::Identity
    }

    fn rhs(&mut self, t: f64, y: &[f64], f: &mut [f64]) {
        let n = self.coordinates();
        let (q, v) = y.split_at(n);
        let mut g = std::mem::take(&mut self.gradient);
        self.strain_energy_gradient(q, &mut g);
        g[n - 3] -= self.load.fx;
        g[n - 2] -= self.load.fy;
        g[n - 1] -= self.load.moment;
        let k = self.rotation.at(t);
        let (w, alpha) = (k.omega, k.alpha);
        f[..n].copy_from_slice(v);
        for j in 0..self.segments {
            let (ix, iy, it) = (3 * j, 3 * j + 1, 3 * j + 2);
            let m = self.node_mass[j];
            // p'' = F/m - (2 w J p' + alpha J p - w^2 p), J (a, b) = (-b, a).
            f[n + ix] = -g[ix] / m + 2.0 * w * v[iy] + alpha * q[iy] + w * w * q[ix];
            f[n + iy] = -g[iy] / m - 2.0 * w * v[ix] - alpha * q[ix] + w * w * q[iy];
            // theta'' = M / J_i - alpha: the section's own Euler moment.
            f[n + it] = -g[it] / self.node_inertia[j] - alpha;
        }
        self.gradient = g;
    }

    fn has_jacobian(&self) -> bool {
        true
    }

    fn jacobian(&mut self, t: f64, y: &[f64], jac: &mut DMatrix<f64>) {
        let n = self.coordinates();
        for &(r, c) in &self.pattern {
            jac[(r, c)] = 0.0;
        }
        for i in 0..n {
            jac[(i, n + i)] = 1.0;
        }
        self.for_each_stiffness_block(&y[..n], |j, l, block| {
            for (r, entries) in block.iter().enumerate() {
                let row = 3 * (j - 1) + r;
                let m = self.inertia_of(row);
                for (c, k) in entries.iter().enumerate() {
                    jac[(n + row, 3 * (l - 1) + c)] -= k / m;
                }
            }
        });
        let k = self.rotation.at(t);
        let (w, alpha) = (k.omega, k.alpha);
        for j in 0..self.segments {
            let (ix, iy) = (3 * j, 3 * j + 1);
            jac[(n + ix, ix)] += w * w;
            jac[(n + ix, iy)] += alpha;
            jac[(n + iy, ix)] -= alpha;
            jac[(n + iy, iy)] += w * w;
            jac[(n + ix, n + iy)] = 2.0 * w;
            jac[(n + iy, n + ix)] = -2.0 * w;
        }
    }

    fn second_order(&self) -> Option<SecondOrder> {
        Some(SecondOrder {
            coordinates: self.coordinates(),
        })
    }

    fn jacobian_pattern(&self) -> Option<&[(usize, usize)]> {
        Some(&self.pattern)
    }
}

/// The beam as a [`BeamModel`], so that the project's simulation builder
/// (`beam_runtime::Simulate::simulator`) runs it. Its coordinates are nodal positions and
/// rotations, not displacements; [`tip`](BeamModel::tip) and
/// [`initial_state`](BeamModel::initial_state) account for that.
impl BeamModel for ReissnerBeam {
    fn elements(&self) -> usize {
        self.segments
    }

    fn params(&self) -> &BeamParams {
        &self.params
    }

    fn tip(&self, y: &[f64]) -> (f64, f64) {
        ReissnerBeam::tip(self, y)
    }

    /// At rest and undeformed in the floating frame.
    fn initial_state(&self) -> Vec<f64> {
        let mut y = self.reference_coordinates();
        y.resize(self.size(), 0.0);
        y
    }
}

/// The benchmark's duration (s): the spin-up lasts 15 s, then 0.2 s at constant rate.
pub const BENCHMARK_T_END: f64 = 15.2;

/// The benchmark's rotation law, the paper's spin-up to 6 rad/s over 15 s (Eq. 20).
pub fn benchmark_rotation() -> Rotation {
    spin_up(6.0, 15.0)
}

/// A short, thick cantilever in which shear matters: the benchmark's material
/// (`E` = 7e10 Pa, `nu` = 0.3, `kappa_s` = 5/6, `rho` = 3000 kg/m^3) with `L` = 1 m and a
/// rectangular section of width `b` = 0.1 m and depth `d` = 0.2 m (`L/d` = 5):
/// `A = b d` = 0.02 m^2, `I = b d^3 / 12` = 6.667e-5 m^4, `rho A` = 60 kg/m.
///
/// Its shear flexibility under a tip load is `3 EI / (kappa_s G A L^2)` = 3.12 % of the bending
/// flexibility (against 0.0047 % for the benchmark section).
pub fn stubby_params() -> BeamParams {
    let (b, d) = (0.1, 0.2);
    let area = b * d;
    BeamParams {
        length: 1.0,
        area,
        second_moment: b * d * d * d / 12.0,
        mass_per_length: 3000.0 * area,
        ..BeamParams::default()
    }
}

/// The same beam with its shear stiffness `kappa_s G A` raised `factor` times, for the
/// shear-rigid limit.
pub fn shear_stiffened(params: BeamParams, factor: f64) -> BeamParams {
    BeamParams {
        shear_modulus: Some(params.g() * factor),
        ..params
    }
}

/// The bending time scale `sqrt(rho A L^4 / EI)` (s); the first cantilever frequency is
/// `1.8751^2` over it.
pub fn bending_time_scale(params: &BeamParams) -> f64 {
    (params.mass_per_length * params.length.powi(4)
        / (params.youngs_modulus * params.second_moment))
        .sqrt()
}

/// The benchmark spin-up transferred to another beam with the same ratio of manoeuvre to
/// bending time scale ([`bending_time_scale`]): returns the rotation law and the duration.
///
/// With times scaled by `s = T_b(params) / T_b(benchmark)`, `ws / s` and `ts s`, the Euler and
/// centrifugal loads relative to the bending stiffness, and so the deflection relative to `L`
/// of a shear-rigid, inextensible beam, are those of the benchmark; what differs is what the
/// thicker section adds (shear, rotary inertia, axial stiffness).
pub fn similar_spin_up(params: &BeamParams) -> (Rotation, f64) {
    let s = bending_time_scale(params) / bending_time_scale(&BeamParams::default());
    (spin_up(6.0 / s, 15.0 * s), BENCHMARK_T_END * s)
}

/// Settings of [`peak_tip_uy`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PeakOptions {
    /// Relative tolerance of Radau IIA 5. Default 1e-9.
    pub rtol: f64,
    /// Absolute tolerance, every component. Default 1e-11.
    pub atol: f64,
    /// Output spacing of the first pass (s). Default 0.01.
    pub output_step: f64,
    /// Output points of the second pass, over the two output intervals around the largest
    /// sample of the first. Default 200.
    pub refine_points: usize,
    /// Step cap of each pass. Default 1,000,000.
    pub max_steps: usize,
}

impl Default for PeakOptions {
    fn default() -> Self {
        PeakOptions {
            rtol: 1e-9,
            atol: 1e-11,
            output_step: 0.01,
            refine_points: 200,
            max_steps: 1_000_000,
        }
    }
}

/// The largest transverse tip deflection of a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TipPeak {
    /// The peak `|u_y|` (m), from the refined pass and a parabola through its three largest
    /// samples.
    pub peak: f64,
    /// Its time (s).
    pub time: f64,
    /// The largest `|u_y|` on the first pass's grid (what a fixed output grid reports).
    pub sampled_peak: f64,
    /// Its time (s).
    pub sampled_time: f64,
    /// Statistics of the first pass (the second, up to the peak, costs about as much again
    /// over its shorter span).
    pub stats: Stats,
}

/// The vertex of the parabola through `(t_k, u_k)`, `k = 0, 1, 2`, with `u_1` the largest.
fn parabola_vertex(t: [f64; 3], u: [f64; 3]) -> (f64, f64) {
    let (d0, d2) = (t[0] - t[1], t[2] - t[1]);
    let (e0, e2) = (u[0] - u[1], u[2] - u[1]);
    // u - u_1 = b s + c s^2 with s = t - t_1.
    let det = d0 * d2 * (d2 - d0);
    let c = (e2 * d0 - e0 * d2) / det;
    let b = (e0 * d2 * d2 - e2 * d0 * d0) / det;
    if c >= 0.0 || !c.is_finite() {
        return (t[1], u[1]);
    }
    let s = -b / (2.0 * c);
    (t[1] + s, u[1] - b * b / (4.0 * c))
}

/// The largest `|u_y|` of the tip of any beam model over `[0, t_end]`, from rest and undeformed,
/// with Radau IIA 5.
///
/// The first pass samples every `output_step`; the second integrates again up to the sample
/// after the largest one and resolves the two intervals around it with `refine_points`
/// outputs, and a parabola through the three largest of those gives the peak, so that the
/// grid does not bias it (on the benchmark a 0.01 s grid alone misses the peak by up to about
/// 1e-6 m). The first pass must resolve the motion: `output_step` well below the shortest
/// period that shapes the peak, or the refinement may bracket the wrong local maximum.
pub fn peak_tip_uy<B: BeamModel>(
    beam: &mut B,
    t_end: f64,
    options: &PeakOptions,
) -> Result<TipPeak, Error> {
    let opts = |times: Vec<f64>| Options {
        rtol: options.rtol,
        atol: AbsTol::Scalar(options.atol),
        output_times: Some(times),
        max_steps: options.max_steps,
        ..Options::default()
    };
    let grid = uniform_grid(0.0, t_end, options.output_step)?;
    let y0 = BeamModel::initial_state(beam);
    let run = integrate(Method::Radau5, beam, 0.0, t_end, &y0, &opts(grid))?;
    let uy: Vec<f64> = run.y.iter().map(|y| beam.tip(y).1.abs()).collect();
    let k = (0..uy.len())
        .max_by(|&a, &b| uy[a].total_cmp(&uy[b]))
        .unwrap_or(0);
    let (sampled_peak, sampled_time) = (uy[k], run.t[k]);
    let (a, b) = (k.saturating_sub(1), (k + 1).min(run.t.len() - 1));
    let (mut peak, mut time) = (sampled_peak, sampled_time);
    if b > a {
        let (ta, tb) = (run.t[a], run.t[b]);
        let m = options.refine_points.max(3);
        let fine: Vec<f64> = (0..=m)
            .map(|i| ta + (tb - ta) * i as f64 / m as f64)
            .collect();
        // From the start again rather than from the sample at t_a: that state is the
        // interpolant's, off the numerical solution by the tolerance, and a restart from it
        // sets off the stiff shear and axial modes, which Radau5 then has to step through
        // (thousands of steps for a shear-stiffened beam).
        let rerun = integrate(Method::Radau5, beam, 0.0, tb, &y0, &opts(fine))?;
        let fu: Vec<f64> = rerun.y.iter().map(|y| beam.tip(y).1.abs()).collect();
        let j = (0..fu.len())
            .max_by(|&x, &y| fu[x].total_cmp(&fu[y]))
            .unwrap_or(0);
        (time, peak) = if j > 0 && j + 1 < fu.len() {
            parabola_vertex(
                [rerun.t[j - 1], rerun.t[j], rerun.t[j + 1]],
                [fu[j - 1], fu[j], fu[j + 1]],
            )
        } else {
            (rerun.t[j], fu[j])
        };
    }
    Ok(TipPeak {
        peak,
        time,
        sampled_peak,
        sampled_time,
        stats: run.stats,
    })
}

/// The peak `|u_y|` of the tip of a `segments`-segment Reissner beam with `params` and the
/// material law `law` in the frame of `rotation` over `[0, t_end]` ([`peak_tip_uy`] with
/// `options`).
pub fn spin_up_peak(
    params: BeamParams,
    law: MaterialLaw,
    rotation: Rotation,
    segments: usize,
    t_end: f64,
    options: &PeakOptions,
) -> Result<TipPeak, Error> {
    let mut beam = ReissnerBeam::new(params, rotation, segments)?.with_law(law);
    peak_tip_uy(&mut beam, t_end, options)
}

/// Richardson extrapolation of `coarse` (at `N` segments) and `fine` (at `2 N`) for an error
/// of order `order` in `h`.
pub fn richardson(coarse: f64, fine: f64, order: f64) -> f64 {
    let r = 2f64.powf(order);
    (r * fine - coarse) / (r - 1.0)
}

/// The observed order of convergence from three results at `N`, `2 N` and `4 N` segments.
pub fn observed_order(n: f64, n2: f64, n4: f64) -> f64 {
    ((n - n2) / (n2 - n4)).abs().log2()
}

#[cfg(test)]
mod tests;
