//! What an assembly adds to the element kernel's equations without any symbolic derivation: a
//! rigid body at the tip, gravity fixed in the inertial frame and an applied tip load
//! (FORMULATION.md §4, "Tip body, gravity and tip loads"). They are ordinary run-time code, shared
//! by every kernel, so that the generated and the numeric formalisms carry them alike; a beam
//! without them is assembled exactly as before.
//!
//! **Tip body.** A rigid body of mass `m` and rotary inertia `J_b` about its centre, clamped to
//! the last node; its centre lies `d` beyond the tip along the beam axis. With the tip node's
//! `z = [u, v, psi]` and the section's rotation linearised as in the element (a lever of length
//! `d` turned by `psi` moves its end by `(0, d psi)`), the centre is at
//!
//! ```text
//! s_c = c0 + B z,   c0 = (x_tip + d, 0),   B = [[1, 0, 0], [0, 1, d]]
//! T_b = 1/2 m |s_c' + w J s_c|^2 + 1/2 J_b (w + psi')^2
//!     = 1/2 z'^T M_b z' + w R_b(z)^T z' + 1/2 w^2 m_tt,b(z)
//! M_b = m B^T B + J_b e3 e3^T,   R_b = m B^T J s_c + J_b e3,   m_tt,b = m |s_c|^2 + J_b
//! ```
//!
//! the structure of an element's kinetic energy, so its force, Jacobian and hub terms are those
//! of an element: `f_b = w^2 S_b - alpha R_b - 2 w G_b z'` with `S_b = m B^T s_c` and the skew
//! `G_b = m B^T J B`.
//!
//! **Gravity.** A constant acceleration `g` in the inertial plane has the floating-frame
//! components `g_f(theta) = R(theta)^T g`. Its potential is `V = -int rho g_f . s dV`, linear in
//! `q`: `V = -g_f . c - g_fx P_x . q - g_fy P_y . q`, with `c` the first moment of the undeformed
//! mass and `P_x`, `P_y` the consistent loads of a unit acceleration along the frame's axes
//! (`int rho N^T dV` per element, plus the tip body's `m B^T`). The generalized forces are
//! `-dV/dq` on the beam and, for a free hub, `-dV/dtheta` on the hub angle.

use std::fmt;
use std::sync::Arc;

use crate::band::BandMatrix;
use crate::error::Error;
use crate::params::BeamParams;

/// A rigid body clamped to the beam's tip node (FORMULATION.md §4).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TipBody {
    /// Mass `m` (kg), finite and non-negative.
    pub mass: f64,
    /// Rotary inertia `J_b` about the body's centre (kg m^2), finite and non-negative.
    pub rotary_inertia: f64,
    /// Distance `d` of the body's centre beyond the tip along the beam axis (m), finite; the
    /// lever is turned by the tip section's rotation to first order, as the element's sections.
    pub offset: f64,
}

impl TipBody {
    /// A point mass `mass` at the tip.
    pub fn point_mass(mass: f64) -> Self {
        TipBody {
            mass,
            ..TipBody::default()
        }
    }

    /// Checks that the values are finite and the mass and inertia non-negative.
    pub fn validate(&self) -> Result<(), Error> {
        for (field, value) in [
            ("tip_body.mass", self.mass),
            ("tip_body.rotary_inertia", self.rotary_inertia),
        ] {
            non_negative(field, value)?;
        }
        finite("tip_body.offset", self.offset)
    }

    /// Whether the body has neither mass nor rotary inertia (then it changes nothing).
    pub fn is_empty(&self) -> bool {
        self.mass == 0.0 && self.rotary_inertia == 0.0
    }

    /// The body's mass matrix `M_b = m B^T B + J_b e3 e3^T` on the tip node's `[u, v, psi]`.
    pub fn mass_matrix(&self) -> [[f64; 3]; 3] {
        let mut m = self.lumped();
        m[2][2] += self.rotary_inertia;
        m
    }

    /// `m B^T B`: the point mass's part of the mass matrix, also `dS_b/dz`.
    fn lumped(&self) -> [[f64; 3]; 3] {
        let (m, d) = (self.mass, self.offset);
        [[m, 0.0, 0.0], [0.0, m, m * d], [0.0, m * d, m * d * d]]
    }

    /// `G_b = m B^T J B`, skew.
    fn gyroscopic(&self) -> [[f64; 3]; 3] {
        let (m, d) = (self.mass, self.offset);
        [[0.0, -m, -m * d], [m, 0.0, 0.0], [m * d, 0.0, 0.0]]
    }

    /// The centre `s_c = c0 + B z` in the floating frame, the tip at `x_tip`.
    fn centre(&self, x_tip: f64, z: &[f64; 3]) -> [f64; 2] {
        [x_tip + self.offset + z[0], z[1] + self.offset * z[2]]
    }

    /// `m B^T v` for a floating-frame vector `v`.
    fn bt(&self, v: [f64; 2]) -> [f64; 3] {
        let m = self.mass;
        [m * v[0], m * v[1], m * self.offset * v[1]]
    }
}

/// Gravity, a constant acceleration fixed in the inertial plane.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Gravity {
    /// Inertial `X` component (m/s^2).
    pub x: f64,
    /// Inertial `Y` component (m/s^2).
    pub y: f64,
}

impl Gravity {
    /// Gravity of magnitude `g` pointing at the angle `angle` (rad) from the inertial `X` axis,
    /// counter-clockwise: `-PI / 2` is "down" when `Y` points up.
    pub fn from_angle(g: f64, angle: f64) -> Self {
        let (s, c) = angle.sin_cos();
        Gravity { x: g * c, y: g * s }
    }

    /// Checks that both components are finite.
    pub fn validate(&self) -> Result<(), Error> {
        finite("gravity.x", self.x)?;
        finite("gravity.y", self.y)
    }

    /// The components `R(theta)^T g` in the floating frame turned by `theta`.
    pub fn in_frame(&self, theta: f64) -> [f64; 2] {
        let (s, c) = theta.sin_cos();
        [c * self.x + s * self.y, c * self.y - s * self.x]
    }
}

/// A time law `t -> factor` of an applied load.
pub type LoadLaw = Arc<dyn Fn(f64) -> f64 + Send + Sync>;

/// A force and a moment applied at the tip node, fixed in the floating frame, with an optional
/// time law scaling both.
#[derive(Clone, Default)]
pub struct TipLoad {
    /// Force along the floating frame's `x` axis (N).
    pub axial: f64,
    /// Force along the floating frame's `y` axis (N).
    pub transverse: f64,
    /// Moment on the tip section (N m), counter-clockwise positive.
    pub moment: f64,
    /// The factor the amplitudes are multiplied by at time `t` (constant 1 without a law).
    pub law: Option<LoadLaw>,
}

impl fmt::Debug for TipLoad {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("TipLoad")
            .field("axial", &self.axial)
            .field("transverse", &self.transverse)
            .field("moment", &self.moment)
            .field("law", &self.law.as_ref().map(|_| ".."))
            .finish()
    }
}

impl TipLoad {
    /// A constant force `(axial, transverse)` and moment at the tip.
    pub fn constant(axial: f64, transverse: f64, moment: f64) -> Self {
        TipLoad {
            axial,
            transverse,
            moment,
            law: None,
        }
    }

    /// The same amplitudes scaled by `law(t)`.
    pub fn with_law(mut self, law: impl Fn(f64) -> f64 + Send + Sync + 'static) -> Self {
        self.law = Some(Arc::new(law));
        self
    }

    /// Checks that the amplitudes are finite.
    pub fn validate(&self) -> Result<(), Error> {
        finite("tip_load.axial", self.axial)?;
        finite("tip_load.transverse", self.transverse)?;
        finite("tip_load.moment", self.moment)
    }

    /// The generalized force `[F_x, F_y, M]` on the tip node at time `t`.
    pub fn at(&self, t: f64) -> [f64; 3] {
        let s = self.law.as_ref().map_or(1.0, |law| law(t));
        [s * self.axial, s * self.transverse, s * self.moment]
    }
}

fn finite(field: &'static str, value: f64) -> Result<(), Error> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(Error::InvalidParameter {
            field,
            value,
            reason: "must be finite",
        })
    }
}

fn non_negative(field: &'static str, value: f64) -> Result<(), Error> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(Error::InvalidParameter {
            field,
            value,
            reason: "must be finite and non-negative",
        })
    }
}

/// The consistent loads `int rho N^T dV` of one element of length `l` and shear parameter
/// `phi` for a unit acceleration along the frame's `x` and `y` axes, with the element's mass
/// per length `rho A = m + m' (xi - 1/2)` given as `rho_a = [m, m']`. Over the section
/// `int eta dA = 0` removes the rotation's axial part; along the element
/// `int Nx0 dxi = [1/2, 0, 0, 1/2, 0, 0]` and `int Ny dxi = [0, 1/2, l/12, 0, 1/2, -l/12]`
/// whatever `phi`, and the slope's moments are `int (xi - 1/2) Nx0 dxi = [-1/12, 0, 0, 1/12, 0, 0]`
/// and `int (xi - 1/2) Ny dxi = [0, -c, -l/120, 0, c, -l/120] / (1 + phi)` with
/// `c = 1/10 + phi/12`.
pub fn element_weight(rho_a: [f64; 2], l: f64, phi: f64) -> ([f64; 6], [f64; 6]) {
    let (m, dm) = (rho_a[0] * l, rho_a[1] * l);
    let ip = 1.0 / (1.0 + phi);
    let c = ip * (0.1 + phi / 12.0);
    let r = ip * l / 120.0;
    (
        [0.5 * m - dm / 12.0, 0.0, 0.0, 0.5 * m + dm / 12.0, 0.0, 0.0],
        [
            0.0,
            0.5 * m - c * dm,
            m * l / 12.0 - r * dm,
            0.0,
            0.5 * m + c * dm,
            -m * l / 12.0 - r * dm,
        ],
    )
}

/// The getters and builders of the attachments, the same for both assemblies; each assembly
/// writes its own `set_tip_body` and `set_gravity`, which lay out its matrices again.
macro_rules! attachment_api {
    () => {
        /// The tip body, if any.
        pub fn tip_body(&self) -> Option<&TipBody> {
            self.attachments.tip_body()
        }

        /// [`set_tip_body`](Self::set_tip_body) as a builder.
        pub fn with_tip_body(mut self, tip: TipBody) -> Result<Self, Error> {
            self.set_tip_body(tip)?;
            Ok(self)
        }

        /// Gravity, if any.
        pub fn gravity(&self) -> Option<&Gravity> {
            self.attachments.gravity()
        }

        /// [`set_gravity`](Self::set_gravity) as a builder.
        pub fn with_gravity(mut self, gravity: Gravity) -> Result<Self, Error> {
            self.set_gravity(gravity)?;
            Ok(self)
        }

        /// The tip load, if any.
        pub fn tip_load(&self) -> Option<&TipLoad> {
            self.attachments.tip_load()
        }

        /// Sets the load applied at the tip node, fixed in the floating frame (validated;
        /// `None` removes it). On a free hub its moment about the hub drives the hub too.
        pub fn set_tip_load(&mut self, load: Option<TipLoad>) -> Result<(), Error> {
            self.attachments.set_tip_load(load)
        }

        /// [`set_tip_load`](Self::set_tip_load) as a builder.
        pub fn with_tip_load(mut self, load: TipLoad) -> Result<Self, Error> {
            self.set_tip_load(Some(load))?;
            Ok(self)
        }
    };
}
pub(super) use attachment_api;

/// A beam's tip body, gravity and tip load, with what they need precomputed.
#[derive(Clone, Debug, Default)]
pub(super) struct Attachments {
    tip: Option<TipBody>,
    gravity: Option<Gravity>,
    tip_load: Option<TipLoad>,
    /// `x_tip = r_hub + L`.
    x_tip: f64,
    /// Consistent loads of a unit acceleration along the frame's `x` and `y` (length `n`),
    /// tip body included.
    weight_x: Vec<f64>,
    weight_y: Vec<f64>,
    /// First moment `int rho x dV` of the undeformed beam and tip body (the `y` moment is 0).
    first_moment: f64,
    /// The first moment of the undeformed beam alone.
    beam_first_moment: f64,
    /// Every element's consistent loads of a unit acceleration along `x` and `y`, for the
    /// section loads.
    element_weights: Vec<([f64; 6], [f64; 6])>,
}

impl Attachments {
    /// None of them, for the beam of `kernel`'s elements with `params`.
    pub(super) fn new(params: &BeamParams, kernel: &impl super::ElementKernel) -> Self {
        let elements = kernel.elements();
        let l = params.length / elements as f64;
        let x_a = |k: usize| params.hub_radius + k as f64 * l;
        let mut a = Attachments {
            x_tip: params.hub_radius + params.length,
            element_weights: (0..elements)
                .map(|k| element_weight(kernel.section(k).rho_a, l, kernel.shear_parameter(k)))
                .collect(),
            beam_first_moment: (0..elements)
                .map(|k| kernel.section(k).first_moment(x_a(k), l))
                .sum(),
            ..Attachments::default()
        };
        a.weigh();
        a
    }

    /// The consistent loads of a unit acceleration and the first moment of the mass.
    fn weigh(&mut self) {
        let n = 3 * self.element_weights.len();
        self.weight_x = vec![0.0; n];
        self.weight_y = vec![0.0; n];
        for (k, (ex, ey)) in self.element_weights.iter().enumerate() {
            super::mesh::scatter(&mut self.weight_x, k, ex);
            super::mesh::scatter(&mut self.weight_y, k, ey);
        }
        self.first_moment = self.beam_first_moment;
        if let Some(tip) = self.tip {
            let (bx, by) = (tip.bt([1.0, 0.0]), tip.bt([0.0, 1.0]));
            for a in 0..3 {
                self.weight_x[n - 3 + a] += bx[a];
                self.weight_y[n - 3 + a] += by[a];
            }
            self.first_moment += tip.mass * (self.x_tip + tip.offset);
        }
    }

    pub(super) fn tip_body(&self) -> Option<&TipBody> {
        self.tip.as_ref()
    }

    pub(super) fn gravity(&self) -> Option<&Gravity> {
        self.gravity.as_ref()
    }

    pub(super) fn tip_load(&self) -> Option<&TipLoad> {
        self.tip_load.as_ref()
    }

    /// Replaces the tip body (validated; an empty body removes it).
    pub(super) fn set_tip_body(&mut self, tip: TipBody) -> Result<(), Error> {
        tip.validate()?;
        self.tip = (!tip.is_empty()).then_some(tip);
        self.weigh();
        Ok(())
    }

    /// Replaces gravity (validated; zero gravity removes it).
    pub(super) fn set_gravity(&mut self, gravity: Gravity) -> Result<(), Error> {
        gravity.validate()?;
        self.gravity = (gravity != Gravity::default()).then_some(gravity);
        Ok(())
    }

    /// Replaces the tip load (validated); `None` removes it.
    pub(super) fn set_tip_load(&mut self, load: Option<TipLoad>) -> Result<(), Error> {
        if let Some(l) = &load {
            l.validate()?;
        }
        self.tip_load = load;
        Ok(())
    }

    /// Adds the tip body's mass to the elastic block `mass` (rows from `offset` on).
    pub(super) fn add_mass(&self, mass: &mut BandMatrix, offset: usize) {
        if let Some(tip) = &self.tip {
            let base = offset + self.weight_x.len() - 3;
            add3(&tip.mass_matrix(), 1.0, |i, j, v| {
                mass.add(base + i, base + j, v)
            });
        }
    }

    /// The tip node's `[u, v, psi]` in `q`.
    fn tip_of(q: &[f64]) -> [f64; 3] {
        let n = q.len();
        [q[n - 3], q[n - 2], q[n - 1]]
    }

    /// Adds the tip body's inertial force `w^2 S_b - alpha R_b - 2 w G_b z'` at rate `w` and
    /// acceleration `alpha` (0 for a free hub, whose acceleration is on the left-hand side) to
    /// the tip node's rows of `out`.
    pub(super) fn add_inertial(
        &self,
        (w, alpha): (f64, f64),
        q: &[f64],
        qd: &[f64],
        out: &mut [f64],
    ) {
        let Some(tip) = &self.tip else { return };
        let n = q.len();
        let (z, zd) = (Self::tip_of(q), Self::tip_of(qd));
        let s = tip.bt(tip.centre(self.x_tip, &z));
        let r = self.tip_coupling(tip, &z);
        let g = tip.gyroscopic();
        for a in 0..3 {
            out[n - 3 + a] += w * w * s[a] - alpha * r[a] - 2.0 * w * dot3(&g[a], &zd);
        }
    }

    /// Adds the applied loads at time `t` and hub angle `theta` to `out`: the tip load on the
    /// tip node and gravity's consistent load `g_fx P_x + g_fy P_y`.
    pub(super) fn add_applied(&self, t: f64, theta: f64, q: &[f64], out: &mut [f64]) {
        let n = q.len();
        if let Some(load) = &self.tip_load {
            for (o, f) in out[n - 3..].iter_mut().zip(load.at(t)) {
                *o += f;
            }
        }
        if let Some(gravity) = &self.gravity {
            let [gx, gy] = gravity.in_frame(theta);
            for ((o, x), y) in out.iter_mut().zip(&self.weight_x).zip(&self.weight_y) {
                *o += gx * x + gy * y;
            }
        }
    }

    /// `R_b(z) = m B^T J s_c + J_b e3`.
    fn tip_coupling(&self, tip: &TipBody, z: &[f64; 3]) -> [f64; 3] {
        let c = tip.centre(self.x_tip, z);
        let mut r = tip.bt([-c[1], c[0]]);
        r[2] += tip.rotary_inertia;
        r
    }

    /// Calls `add(i, j, value)` with the tip body's `df/dz` (or `df/dz'` when `rates`) at rate
    /// `w` and acceleration `alpha`, `i`, `j` in 0..3 on the tip node.
    pub(super) fn tip_jacobian(
        &self,
        (w, alpha): (f64, f64),
        rates: bool,
        add: impl FnMut(usize, usize, f64),
    ) {
        let Some(tip) = &self.tip else { return };
        let g = tip.gyroscopic();
        if !rates {
            // w^2 dS_b/dz - alpha dR_b/dz = w^2 m B^T B - alpha G_b.
            let mut a = [[0.0; 3]; 3];
            add3_into(&mut a, &tip.lumped(), w * w);
            add3_into(&mut a, &g, -alpha);
            add3(&a, 1.0, add);
        } else {
            add3(&g, -2.0 * w, add);
        }
    }

    /// The attachments' part of the hub row of the mass: `m_tt,b` (returned) and the entries of
    /// `R_b` handed to `add(g, value)` (`g` the elastic coordinate).
    pub(super) fn add_hub_row(&self, q: &[f64], mut add: impl FnMut(usize, f64)) -> f64 {
        let Some(tip) = &self.tip else { return 0.0 };
        let z = Self::tip_of(q);
        let r = self.tip_coupling(tip, &z);
        for (a, v) in r.iter().enumerate() {
            add(q.len() - 3 + a, *v);
        }
        let c = tip.centre(self.x_tip, &z);
        tip.mass * (c[0] * c[0] + c[1] * c[1]) + tip.rotary_inertia
    }

    /// The attachments' share of the hub equation's right-hand side at time `t`: the tip body's
    /// `-2 w S_b^T z'`, gravity's `-dV/dtheta` and the moment of the tip load about the hub.
    pub(super) fn hub_force(&self, t: f64, theta: f64, q: &[f64], qd: &[f64], w: f64) -> f64 {
        let z = Self::tip_of(q);
        let mut h = 0.0;
        if let Some(tip) = &self.tip {
            let s = tip.bt(tip.centre(self.x_tip, &z));
            h -= 2.0 * w * dot3(&s, &Self::tip_of(qd));
        }
        if let Some(load) = &self.tip_load {
            let [fx, fy, m] = load.at(t);
            h += (self.x_tip + z[0]) * fy - z[1] * fx + m;
        }
        if let Some(gravity) = &self.gravity {
            let [gx, gy] = gravity.in_frame(theta);
            let (mx, my) = self.moments(q);
            h += gy * (self.first_moment + mx) - gx * my;
        }
        h
    }

    /// `P_x . q` and `P_y . q`: the mass-weighted displacement.
    fn moments(&self, q: &[f64]) -> (f64, f64) {
        let dot = |p: &[f64]| p.iter().zip(q).map(|(a, b)| a * b).sum::<f64>();
        (dot(&self.weight_x), dot(&self.weight_y))
    }

    /// The derivatives of [`hub_force`](Self::hub_force) and of the elastic rows' force for a
    /// free hub at time `t`, handed out as `add(row, column, value)` over the coordinates
    /// `x = [theta, q]` and their rates, `Slot::Hub` the hub row and `Slot::Elastic(g)` the
    /// elastic row or column `g`: the tip body's hub terms (`df_b/dw`, `dg_b/dz`, `dg_b/dz'`,
    /// `dg_b/dw`), gravity's `theta` derivatives and the tip load's moment derivatives.
    pub(super) fn add_hub_jacobian(
        &self,
        t: f64,
        (theta, w): (f64, f64),
        (q, qd): (&[f64], &[f64]),
        mut add: impl FnMut(Slot, Slot, f64),
    ) {
        let base = q.len() - 3;
        let (z, zd) = (Self::tip_of(q), Self::tip_of(qd));
        if let Some(tip) = &self.tip {
            let s = tip.bt(tip.centre(self.x_tip, &z));
            let (g, mm) = (tip.gyroscopic(), tip.lumped());
            add(Slot::Hub, Slot::HubRate, -2.0 * dot3(&s, &zd));
            for a in 0..3 {
                let e = Slot::Elastic(base + a);
                add(e, Slot::HubRate, 2.0 * w * s[a] - 2.0 * dot3(&g[a], &zd));
                add(Slot::Hub, e, -2.0 * w * dot3(&mm[a], &zd));
                add(Slot::Hub, Slot::ElasticRate(base + a), -2.0 * w * s[a]);
            }
        }
        if let Some(load) = &self.tip_load {
            let [fx, fy, _] = load.at(t);
            add(Slot::Hub, Slot::Elastic(base), fy);
            add(Slot::Hub, Slot::Elastic(base + 1), -fx);
        }
        if let Some(gravity) = &self.gravity {
            let [gx, gy] = gravity.in_frame(theta);
            let (mx, my) = self.moments(q);
            add(
                Slot::Hub,
                Slot::Hub,
                -gx * (self.first_moment + mx) - gy * my,
            );
            for (g, (x, y)) in self.weight_x.iter().zip(&self.weight_y).enumerate() {
                let d = gy * x - gx * y;
                add(Slot::Elastic(g), Slot::Hub, d);
                add(Slot::Hub, Slot::Elastic(g), d);
            }
        }
    }

    /// Gravity's potential `V(theta, q) = -g_f . (c + [P_x . q, P_y . q])` (0 without gravity).
    pub(super) fn potential(&self, theta: f64, q: &[f64]) -> f64 {
        let Some(gravity) = &self.gravity else {
            return 0.0;
        };
        let [gx, gy] = gravity.in_frame(theta);
        let (mx, my) = self.moments(q);
        -(gx * (self.first_moment + mx) + gy * my)
    }

    /// Gravity's consistent load on element `k` at hub angle `theta` (zero without gravity),
    /// as a function of `k`.
    pub(super) fn element_gravity(&self, theta: f64) -> impl Fn(usize) -> [f64; 6] + '_ {
        let g = self.gravity.as_ref().map(|g| g.in_frame(theta));
        move |k| match g {
            None => [0.0; 6],
            Some([gx, gy]) => {
                let (x, y) = &self.element_weights[k];
                std::array::from_fn(|a| gx * x[a] + gy * y[a])
            }
        }
    }

    /// Whether a tip body couples every coordinate of the tip node in the Jacobian (its full
    /// 3 x 3 block, which the kernel's patterns need not contain).
    pub(super) fn has_tip_block(&self) -> bool {
        self.tip.is_some()
    }
}

/// A row or column of a free hub's Jacobian over `x = [theta, q]` and `x' = [w, q']`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Slot {
    /// The hub angle (as a row: the hub equation).
    Hub,
    /// The hub rate `w` (a column only).
    HubRate,
    /// Elastic coordinate `g` (as a row: its equation).
    Elastic(usize),
    /// The rate of elastic coordinate `g` (a column only).
    ElasticRate(usize),
}

fn dot3(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `a += s b`.
fn add3_into(a: &mut [[f64; 3]; 3], b: &[[f64; 3]; 3], s: f64) {
    for (ra, rb) in a.iter_mut().zip(b) {
        for (x, y) in ra.iter_mut().zip(rb) {
            *x += s * y;
        }
    }
}

/// Hands `s a[i][j]` to `add(i, j, ..)` for every entry.
fn add3(a: &[[f64; 3]; 3], s: f64, mut add: impl FnMut(usize, usize, f64)) {
    for (i, row) in a.iter().enumerate() {
        for (j, v) in row.iter().enumerate() {
            add(i, j, s * v);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numeric::shape_at;

    /// The closed-form consistent loads against five-point quadrature of the shape functions,
    /// for a uniform and a linearly varying mass per length.
    #[test]
    fn element_weight_is_the_integral_of_the_shape_functions() {
        let l = 0.4;
        for rho_a in [[1.7, 0.0], [1.7, -0.9]] {
            for phi in [0.0, 0.3, 2.0] {
                let (ex, ey) = element_weight(rho_a, l, phi);
                let (mut qx, mut qy) = ([0.0; 6], [0.0; 6]);
                for (xi, w) in crate::numeric::GAUSS5 {
                    let s = shape_at(xi, l, phi);
                    let m = rho_a[0] + rho_a[1] * (xi - 0.5);
                    for a in 0..6 {
                        qx[a] += w * m * l * s.nx0[a];
                        qy[a] += w * m * l * s.ny[a];
                    }
                }
                for a in 0..6 {
                    assert!((qx[a] - ex[a]).abs() < 1e-14, "{rho_a:?} phi {phi} x {a}");
                    assert!((qy[a] - ey[a]).abs() < 1e-14, "{rho_a:?} phi {phi} y {a}");
                }
            }
        }
    }

    #[test]
    fn the_tip_body_is_validated_and_its_gyroscopic_matrix_skew() {
        assert!(TipBody::point_mass(-1.0).validate().is_err());
        let nan = TipBody {
            offset: f64::NAN,
            ..TipBody::point_mass(1.0)
        };
        assert!(nan.validate().is_err());
        let tip = TipBody {
            mass: 2.0,
            rotary_inertia: 0.3,
            offset: 0.25,
        };
        let g = tip.gyroscopic();
        let transposed: [[f64; 3]; 3] = std::array::from_fn(|i| std::array::from_fn(|j| -g[j][i]));
        assert_eq!(g, transposed);
        assert!(Gravity {
            x: f64::INFINITY,
            y: 0.0
        }
        .validate()
        .is_err());
        assert!(TipLoad::constant(0.0, f64::NAN, 0.0).validate().is_err());
        let gf = Gravity::from_angle(9.81, -std::f64::consts::FRAC_PI_2).in_frame(0.3);
        // The frame turned by 0.3 rad sees "down" turned by -0.3 rad.
        assert!((gf[0] + 9.81 * 0.3f64.sin()).abs() < 1e-12);
        assert!((gf[1] + 9.81 * 0.3f64.cos()).abs() < 1e-12);
    }
}
