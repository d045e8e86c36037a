//! What an assembly adds to the element kernel's equations without any symbolic derivation: a
//! rigid body at the tip, point masses along the span, gravity fixed in the inertial frame, an
//! applied tip load and a distributed load (FORMULATION.md §4, "Tip body, gravity and tip
//! loads"). They are ordinary
//! run-time code, shared by every kernel, so that the generated and the numeric formalisms carry
//! them alike; a beam without them is assembled exactly as before.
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
//! of an element: `f_b = w^2 S_b - alpha R_b - 2 w G_b z'` with `S_b = 1/2 dm_tt,b/dz` and the
//! skew `G_b = m B^T J B`. With a lever, the centre is turned exactly, `c = s_c + delta(psi)`,
//! `delta = d (cos psi - 1, sin psi - psi)`, in its position and in its velocity `C z'`,
//! `C = B + delta' e3^T`: the foreshortening gives a spinning lever the restoring moment of a
//! centrifugal pendulum, which the linear turn reverses, and about a turned tip the lever's
//! velocity turns with it. The mass `m C^T C` then depends on `psi` (a state-dependent mass:
//! the constant `M_b` plus [`Attachments::add_lever_mass`]), the force is the body's
//! acceleration `m C^T (w^2 c - alpha J c - 2 w J C z' - delta'' psi'^2)`, with the lever's
//! centripetal term, and the hub equation gets its moment; `T_b` stays a square
//! (FORMULATION.md §4; `tests/tip_lever.rs`).
//!
//! **Point masses.** A mass `m` on the neutral axis at element coordinate `xi` of its element
//! moves as `s = (x + Nx0(xi) e, Ny(xi) e)` with the element's shape functions. Its kinetic
//! energy `1/2 m |s' + w J s|^2` is an element's with `m N^T N` for `int rho N^T N dV`: mass
//! `m N^T N`, force `m N^T (w^2 s - alpha J s - 2 w J N e')`, hub terms `m |s|^2` and
//! `m N^T J s`. The tip body's centre is the same kind of point on the tip node (`N` = `B`),
//! with `J_b` on top; both are handled as one list of lumped points.
//!
//! **Tip load.** A force and a moment on the tip node whose force components are given in the
//! floating frame, the inertial frame (`R(theta)^T F` in the floating frame) or the tip
//! section's frame (a follower, `R(psi) F` with the exact rotation by the tip's `psi`); the
//! last two depend on the state, and their derivatives are part of the analytic Jacobian.
//!
//! **Distributed load.** A load per unit length `q(t, x)` in the floating frame enters through
//! the consistent nodal loads `int N^T q dx` (four-point Gauss quadrature per element) and, on
//! a free hub, its moment about the hub.
//!
//! **Gravity.** A constant acceleration `g` in the inertial plane has the floating-frame
//! components `g_f(theta) = R(theta)^T g`. Its potential is `V = -int rho g_f . s dV`, linear in
//! `q` but for a tip body's lever: `V = -g_f . c - g_fx P_x . q - g_fy P_y . q - m g_f . delta`,
//! with `c` the first moment of the undeformed mass, `P_x`, `P_y` the consistent loads of a unit
//! acceleration along the frame's axes (`int rho N^T dV` per element, plus the tip body's
//! `m B^T`) and `delta` the lever's exact turn less its linear one. The generalized forces are
//! `-dV/dq` on the beam and, for a free hub, `-dV/dtheta` on the hub angle.

use std::fmt;
use std::sync::Arc;

use crate::band::BandMatrix;
use crate::error::Error;
use crate::numeric::{shape_at, ShapeAt};
use crate::params::BeamParams;

use super::mesh::{dot6, for_each_entry, gather, global, scatter, FULL_BLOCK};
use super::Block6;

/// A rigid body clamped to the beam's tip node (FORMULATION.md §4).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TipBody {
    /// Mass `m` (kg), finite and non-negative.
    pub mass: f64,
    /// Rotary inertia `J_b` about the body's centre (kg m^2), finite and non-negative.
    pub rotary_inertia: f64,
    /// Distance `d` of the body's centre beyond the tip along the beam axis (m), finite. The
    /// lever turns exactly with the tip section, in the body's position and in its velocity:
    /// with a lever the mass matrix turns with the tip (a state-dependent mass).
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

    /// The body's mass matrix `M_b = m B^T B + J_b e3 e3^T` on the tip node's `[u, v, psi]`
    /// at the undeformed tip; turned by `psi`, the lever's entries between `psi` and `u`, `v`
    /// are `m d (-sin psi, cos psi)` (FORMULATION.md §4, "Tip body").
    pub fn mass_matrix(&self) -> [[f64; 3]; 3] {
        let (m, d) = (self.mass, self.offset);
        [
            [m, 0.0, 0.0],
            [0.0, m, m * d],
            [0.0, m * d, m * d * d + self.rotary_inertia],
        ]
    }

    /// The body's centre as a lumped point on the last of `elements` elements (tip at `x_tip`):
    /// `B` is the tip node's part of the element's `N` at `xi = 1` with the lever `d`.
    fn point(&self, elements: usize, x_tip: f64) -> Point {
        let d = self.offset;
        Point {
            element: elements - 1,
            mass: self.mass,
            x0: x_tip + d,
            nx: [0.0, 0.0, 0.0, 1.0, 0.0, 0.0],
            ny: [0.0, 0.0, 0.0, 0.0, 1.0, d],
            lever: d,
            in_element: false,
        }
    }
}

/// A point mass on the beam's neutral axis, `position` along the undeformed axis from the root
/// (FORMULATION.md §4): it moves with the element's shape functions at its station.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PointMass {
    /// Mass `m` (kg), finite and non-negative.
    pub mass: f64,
    /// Distance from the beam's root (the clamp at `r_hub`) along the undeformed axis (m), in
    /// `(0, L]`; at `L` it is the tip.
    pub position: f64,
}

impl PointMass {
    /// A point mass `mass` at `position` from the root.
    pub fn new(mass: f64, position: f64) -> Self {
        PointMass { mass, position }
    }

    /// Checks that the mass is finite and non-negative and the position in `(0, length]`.
    pub fn validate(&self, length: f64) -> Result<(), Error> {
        non_negative("point_mass.mass", self.mass)?;
        if !(self.position > 0.0 && self.position <= length) {
            return Err(Error::InvalidParameter {
                field: "point_mass.position",
                value: self.position,
                reason: "must lie on the beam, in (0, L]",
            });
        }
        Ok(())
    }

    /// The lumped point on `elements` equal elements of a beam of `length` from `r_hub`, with
    /// the shape functions of element shear parameters `shear`.
    fn point(&self, r_hub: f64, length: f64, shear: &[f64]) -> Point {
        let elements = shear.len();
        let l = length / elements as f64;
        // The element whose span (x_k, x_k+1] holds the station: a mass on a node belongs to
        // the element inboard of it. A station within rounding of a node is on it (4.2 / 1.4
        // is 3.0000000000000004).
        let s = self.position / l;
        let s = if (s - s.round()).abs() <= 8.0 * f64::EPSILON * s {
            s.round()
        } else {
            s
        };
        let k = (s.ceil() as usize).clamp(1, elements) - 1;
        let xi = ((self.position - k as f64 * l) / l).clamp(0.0, 1.0);
        let s = shape_at(xi, l, shear[k]);
        Point {
            element: k,
            mass: self.mass,
            x0: r_hub + self.position,
            nx: s.nx0,
            ny: s.ny,
            lever: 0.0,
            in_element: true,
        }
    }
}

/// Which lumped masses [`Attachments::element_mass`] sums.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Lumped {
    /// The point masses and the tip body.
    All,
    /// The tip body alone.
    TipBody,
}

/// A mass lumped at a point that moves with one element's coordinates, `s = (x0 + nx . e,
/// ny . e)`: a point mass on the axis or the tip body's centre. Its kinetic energy
/// `1/2 m |s' + w J s|^2` has an element's structure with `m N^T N` for `rho N^T N`; the tip
/// body's centre turns exactly with the tip, `c = s + delta(psi)` moving with `C = dc/de`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Point {
    element: usize,
    mass: f64,
    /// Undeformed `x` of the point in the floating frame.
    x0: f64,
    nx: [f64; 6],
    ny: [f64; 6],
    /// The tip body's lever `d` from the tip node (0 for a point mass), turned exactly by the
    /// tip rotation, entry 5 of the element's coordinates (see [`Point::lever_turn`]), in
    /// every term.
    lever: f64,
    /// Whether it is part of its element for the section loads (a point mass) or an outboard
    /// body on the tip node (the tip body).
    in_element: bool,
}

impl Point {
    /// `s = (x0 + nx . e, ny . e)`.
    fn position(&self, e: &[f64; 6]) -> [f64; 2] {
        [self.x0 + dot6(&self.nx, e), dot6(&self.ny, e)]
    }

    /// The lever's exact turn less its linearised one, `delta = d (cos psi - 1, sin psi - psi)`,
    /// with its first three derivatives in the tip rotation `psi` (all zero without a lever).
    /// The linear `B z` turns the lever `d` by `(0, d psi)` and misses its foreshortening
    /// `-d psi^2 / 2`, of the order of the terms geometric stiffening keeps: in the centrifugal
    /// potential `-w^2 m |s|^2 / 2` it gives the restoring moment `w^2 m d (x_tip + u) psi` of
    /// a centrifugal pendulum, which the linear turn turns into a softening `-w^2 m d^2 psi`;
    /// in the velocity, about a tip turned by `psi*`, it is of first order (the lever's
    /// velocity is `d psi' (-sin psi*, cos psi*)`, not `(0, d psi')`).
    fn lever_turn(&self, e: &[f64; 6]) -> [[f64; 2]; 4] {
        let d = self.lever;
        if d == 0.0 {
            return [[0.0; 2]; 4];
        }
        let (sin, cos) = e[5].sin_cos();
        [
            [d * (cos - 1.0), d * (sin - e[5])],
            [-d * sin, d * (cos - 1.0)],
            [-d * cos, -d * sin],
            [d * sin, -d * cos],
        ]
    }

    /// The columns of `C = dc/de`, the centre's velocity per coordinate rate (`c' = C e'`):
    /// `N`'s, the tip rotation's with the lever turned exactly, `(0, d) + delta'`.
    fn columns(&self, e: &[f64; 6]) -> [[f64; 2]; 6] {
        let mut c: [[f64; 2]; 6] = std::array::from_fn(|a| [self.nx[a], self.ny[a]]);
        if self.lever != 0.0 {
            let [_, dd, _, _] = self.lever_turn(e);
            c[5][0] += dd[0];
            c[5][1] += dd[1];
        }
        c
    }

    /// The centre's velocity `c' = C e'`.
    fn velocity(&self, e: &[f64; 6], d: &[f64; 6]) -> [f64; 2] {
        let c = self.columns(e);
        [0, 1].map(|i| (0..6).map(|a| c[a][i] * d[a]).sum::<f64>())
    }

    /// The centre with the lever turned exactly, `s + delta`: what the centrifugal potential
    /// and gravity see.
    fn turned_position(&self, e: &[f64; 6]) -> [f64; 2] {
        let s = self.position(e);
        if self.lever == 0.0 {
            return s;
        }
        let [delta, ..] = self.lever_turn(e);
        [s[0] + delta[0], s[1] + delta[1]]
    }

    /// `m (ds/de)^T v` with the lever turned exactly: `m N^T v` plus the lever's part on the
    /// tip rotation.
    fn turned_nt(&self, e: &[f64; 6], v: [f64; 2]) -> [f64; 6] {
        let mut out = self.nt(v);
        if self.lever != 0.0 {
            let [_, dd, ..] = self.lever_turn(e);
            out[5] += self.mass * (dd[0] * v[0] + dd[1] * v[1]);
        }
        out
    }

    /// `S = 1/2 d(m |s|^2)/de` at the exactly turned centre, the coefficient of `w^2` in the
    /// inertial force (`m N^T s` for a point mass).
    fn centrifugal(&self, e: &[f64; 6]) -> [f64; 6] {
        self.turned_nt(e, self.turned_position(e))
    }

    /// `dS/de` (`m N^T N` for a point mass): with a lever, `m (ds/de)^T (ds/de)` plus
    /// `m s . d^2 delta / dpsi^2` on the tip rotation.
    fn centrifugal_block(&self, e: &[f64; 6]) -> Block6 {
        let mut block = self.mass_block();
        if self.lever != 0.0 {
            let s = self.turned_position(e);
            let [_, dd, d2, _] = self.lever_turn(e);
            let row = self.nt(dd);
            for a in 0..6 {
                block[a][5] += row[a];
                block[5][a] += row[a];
            }
            block[5][5] +=
                self.mass * (dd[0] * dd[0] + dd[1] * dd[1] + s[0] * d2[0] + s[1] * d2[1]);
        }
        block
    }

    /// The lever's share of gravity `g_f` (floating-frame components): its potential
    /// `-m g_f . delta`, the generalized force `m g_f . d delta/dpsi` on the tip rotation and
    /// that force's derivative `m g_f . d^2 delta/dpsi^2` (zeros without a lever).
    fn lever_gravity(&self, e: &[f64; 6], g: [f64; 2]) -> [f64; 3] {
        if self.lever == 0.0 {
            return [0.0; 3];
        }
        let [delta, dd, d2, _] = self.lever_turn(e);
        let dot = |v: [f64; 2]| self.mass * (g[0] * v[0] + g[1] * v[1]);
        [-dot(delta), dot(dd), dot(d2)]
    }

    /// `m N^T v` for a floating-frame vector `v`.
    fn nt(&self, v: [f64; 2]) -> [f64; 6] {
        std::array::from_fn(|a| self.mass * (self.nx[a] * v[0] + self.ny[a] * v[1]))
    }

    /// `m N^T N`: the mass block at the undeformed lever (also `dS/de` of a point without a
    /// lever), the constant part of [`mass_block_at`](Self::mass_block_at).
    fn mass_block(&self) -> Block6 {
        std::array::from_fn(|a| self.nt([self.nx[a], self.ny[a]]))
    }

    /// `m C^T C`, the mass block with the lever turned exactly (`m N^T N` without a lever).
    fn mass_block_at(&self, e: &[f64; 6]) -> Block6 {
        let c = self.columns(e);
        std::array::from_fn(|a| {
            std::array::from_fn(|b| self.mass * (c[a][0] * c[b][0] + c[a][1] * c[b][1]))
        })
    }

    /// `G = m C^T J C`, skew (`m N^T J N` without a lever).
    fn gyroscopic(&self, e: &[f64; 6]) -> Block6 {
        let c = self.columns(e);
        std::array::from_fn(|a| {
            std::array::from_fn(|b| self.mass * (c[a][1] * c[b][0] - c[a][0] * c[b][1]))
        })
    }

    /// The transport term `R_p = m C^T J c`: the coefficient of `w` in the kinetic energy
    /// `1/2 m |C e' + w J c|^2`, `c` the turned centre and `C` its exact velocity map.
    fn transport(&self, e: &[f64; 6]) -> [f64; 6] {
        let c = self.turned_position(e);
        self.turned_nt(e, [-c[1], c[0]])
    }

    /// The bracket `X = w^2 c - alpha J c - 2 w J c' - delta'' psi'^2` of the inertial force
    /// `m C^T X`.
    fn acceleration_terms(&self, (w, alpha): (f64, f64), e: &[f64; 6], d: &[f64; 6]) -> [f64; 2] {
        let c = self.turned_position(e);
        let v = self.velocity(e, d);
        let [_, _, d2, _] = self.lever_turn(e);
        let spin = d[5] * d[5];
        [
            w * w * c[0] + alpha * c[1] + 2.0 * w * v[1] - d2[0] * spin,
            w * w * c[1] - alpha * c[0] - 2.0 * w * v[0] - d2[1] * spin,
        ]
    }

    /// The inertial force `m C^T (w^2 c - alpha J c - 2 w J c' - (c'' - C e''))` at
    /// `(e, e')`, its mass term `m C^T C e''` being on the left-hand side: the centre's
    /// acceleration in the inertial plane seen from the frame, with `c' = C e'` and, with a
    /// lever, the lever's centripetal `c'' - C e'' = delta'' psi'^2`. A point mass has `C = N`,
    /// `c = s` and no centripetal term.
    fn inertial(&self, rates: (f64, f64), e: &[f64; 6], d: &[f64; 6]) -> [f64; 6] {
        self.turned_nt(e, self.acceleration_terms(rates, e, d))
    }

    /// `df/de` and `df/de'` of [`inertial`](Self::inertial) at `(e, e')`: `m C^T dX` and, as
    /// only `C`'s tip-rotation column turns, `m delta'' . X` on the tip rotation's diagonal.
    fn inertial_blocks(
        &self,
        (w, alpha): (f64, f64),
        e: &[f64; 6],
        d: &[f64; 6],
    ) -> (Block6, Block6) {
        let (g, mb) = (self.gyroscopic(e), self.mass_block_at(e));
        let mut dq: Block6 =
            std::array::from_fn(|a| std::array::from_fn(|b| w * w * mb[a][b] - alpha * g[a][b]));
        let mut dd: Block6 = std::array::from_fn(|a| std::array::from_fn(|b| -2.0 * w * g[a][b]));
        if self.lever != 0.0 {
            let [_, _, d2, d3] = self.lever_turn(e);
            let rate = d[5];
            // dX/dpsi beyond C's columns: the Coriolis term's `-2 w J delta'' psi'` and the
            // centripetal term's `-d3 psi'^2` (`d3` the third derivative of `delta`); dX/dpsi'
            // beyond them: the centripetal `-2 delta'' psi'`.
            let on_psi = [
                2.0 * w * d2[1] * rate - d3[0] * rate * rate,
                -2.0 * w * d2[0] * rate - d3[1] * rate * rate,
            ];
            let on_rate = [-2.0 * d2[0] * rate, -2.0 * d2[1] * rate];
            let x = self.acceleration_terms((w, alpha), e, d);
            let (psi, r) = (self.turned_nt(e, on_psi), self.turned_nt(e, on_rate));
            for a in 0..6 {
                dq[a][5] += psi[a];
                dd[a][5] += r[a];
            }
            dq[5][5] += self.mass * (d2[0] * x[0] + d2[1] * x[1]);
        }
        (dq, dd)
    }

    /// The lever's centripetal moment about the hub `-m (J c) . delta'' psi'^2` (the hub
    /// equation's share of `c''` beyond `C e''`), with its derivatives in `e` and `e'` (zeros
    /// without a lever).
    fn lever_hub_moment(&self, e: &[f64; 6], d: &[f64; 6]) -> (f64, [f64; 6], [f64; 6]) {
        if self.lever == 0.0 {
            return (0.0, [0.0; 6], [0.0; 6]);
        }
        let c = self.turned_position(e);
        let cols = self.columns(e);
        let [_, _, d2, d3] = self.lever_turn(e);
        let (m, spin) = (self.mass, d[5] * d[5]);
        // (J c) . v = c_x v_y - c_y v_x.
        let jdot = |c: [f64; 2], v: [f64; 2]| c[0] * v[1] - c[1] * v[0];
        let mut de: [f64; 6] = std::array::from_fn(|a| -m * jdot(cols[a], d2) * spin);
        de[5] -= m * jdot(c, d3) * spin;
        let mut dr = [0.0; 6];
        dr[5] = -2.0 * m * jdot(c, d2) * d[5];
        (-m * jdot(c, d2) * spin, de, dr)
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

/// The frame a [`TipLoad`]'s force components are given in (FORMULATION.md §4).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LoadFrame {
    /// Fixed in the floating frame: `(F_x, F_y)` along its axes.
    #[default]
    Floating,
    /// Fixed in the inertial plane: `(F_X, F_Y)`, seen in the floating frame turned by
    /// `-theta`, `R(theta)^T F`.
    Inertial,
    /// A follower force, along the deformed tip section's axis and normal to it: turned by the
    /// tip rotation `psi`, `R(psi) F`.
    Follower,
}

/// A force and a moment applied at the tip node, with an optional time law scaling both; the
/// force's components are given in the [`LoadFrame`] `frame` (the floating frame by default).
#[derive(Clone, Default)]
pub struct TipLoad {
    /// Force along the first axis of `frame` (N): the floating frame's `x`, the inertial `X` or
    /// the tip section's axis.
    pub axial: f64,
    /// Force along the second axis of `frame` (N): the floating frame's `y`, the inertial `Y`
    /// or the tip section's normal.
    pub transverse: f64,
    /// Moment on the tip section (N m), counter-clockwise positive.
    pub moment: f64,
    /// The factor the amplitudes are multiplied by at time `t` (constant 1 without a law).
    pub law: Option<LoadLaw>,
    /// The frame the force components are given in.
    pub frame: LoadFrame,
}

impl fmt::Debug for TipLoad {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("TipLoad")
            .field("axial", &self.axial)
            .field("transverse", &self.transverse)
            .field("moment", &self.moment)
            .field("law", &self.law.as_ref().map(|_| ".."))
            .field("frame", &self.frame)
            .finish()
    }
}

impl TipLoad {
    /// A constant force `(axial, transverse)` and moment at the tip, fixed in the floating
    /// frame.
    pub fn constant(axial: f64, transverse: f64, moment: f64) -> Self {
        TipLoad {
            axial,
            transverse,
            moment,
            law: None,
            frame: LoadFrame::Floating,
        }
    }

    /// The same amplitudes scaled by `law(t)`.
    pub fn with_law(mut self, law: impl Fn(f64) -> f64 + Send + Sync + 'static) -> Self {
        self.law = Some(Arc::new(law));
        self
    }

    /// The same amplitudes with the force's components given in `frame`.
    pub fn in_frame(mut self, frame: LoadFrame) -> Self {
        self.frame = frame;
        self
    }

    /// Checks that the amplitudes are finite.
    pub fn validate(&self) -> Result<(), Error> {
        finite("tip_load.axial", self.axial)?;
        finite("tip_load.transverse", self.transverse)?;
        finite("tip_load.moment", self.moment)
    }

    /// The amplitudes `[F_1, F_2, M]` at time `t`, in the load's own frame.
    pub fn at(&self, t: f64) -> [f64; 3] {
        let s = self.law.as_ref().map_or(1.0, |law| law(t));
        [s * self.axial, s * self.transverse, s * self.moment]
    }

    /// The generalized force `[F_x, F_y, M]` on the tip node in floating-frame components at
    /// time `t`, hub angle `theta` and tip rotation `psi`.
    pub fn floating(&self, t: f64, theta: f64, psi: f64) -> [f64; 3] {
        let [f1, f2, m] = self.at(t);
        let [fx, fy] = match self.frame {
            LoadFrame::Floating => [f1, f2],
            LoadFrame::Inertial => turn(-theta, [f1, f2]),
            LoadFrame::Follower => turn(psi, [f1, f2]),
        };
        [fx, fy, m]
    }
}

/// `R(angle) v`, the exact rotation.
fn turn(angle: f64, v: [f64; 2]) -> [f64; 2] {
    let (s, c) = angle.sin_cos();
    [c * v[0] - s * v[1], s * v[0] + c * v[1]]
}

/// A distributed load law `(t, x) -> [q_x, q_y]` (N/m), `x` the distance from the root along
/// the undeformed axis.
pub type DistributedLaw = Arc<dyn Fn(f64, f64) -> [f64; 2] + Send + Sync>;

/// A load per unit length along the beam, its components `[q_x, q_y]` fixed in the floating
/// frame, given by a law of time and station; applied through the elements' consistent nodal
/// loads `int N^T q dx` by four-point Gauss quadrature per element (FORMULATION.md §4).
#[derive(Clone)]
pub struct DistributedLoad {
    /// The load per unit length at time `t` and distance `x` from the root (N/m).
    pub law: DistributedLaw,
}

impl fmt::Debug for DistributedLoad {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("DistributedLoad").finish_non_exhaustive()
    }
}

impl DistributedLoad {
    /// The load `law(t, x)`.
    pub fn new(law: impl Fn(f64, f64) -> [f64; 2] + Send + Sync + 'static) -> Self {
        DistributedLoad { law: Arc::new(law) }
    }

    /// A constant uniform load `(axial, transverse)` per unit length.
    pub fn uniform(axial: f64, transverse: f64) -> Self {
        Self::new(move |_, _| [axial, transverse])
    }

    /// `[q_x, q_y]` at time `t` and distance `x` from the root.
    pub fn at(&self, t: f64, x: f64) -> [f64; 2] {
        (self.law)(t, x)
    }
}

/// Four-point Gauss-Legendre quadrature on `[0, 1]`, `(xi, weight)`: exact for polynomials of
/// degree 7, so for the cubic shape functions times a load of degree up to 4.
const GAUSS4: [(f64, f64); 4] = [
    (0.069_431_844_202_973_71, 0.173_927_422_568_726_93),
    (0.330_009_478_207_571_87, 0.326_072_577_431_273_07),
    (0.669_990_521_792_428_1, 0.326_072_577_431_273_07),
    (0.930_568_155_797_026_3, 0.173_927_422_568_726_93),
];

/// `out += c N^T v`, `N = [Nx0; Ny]` at one point.
fn add_nt(out: &mut [f64; 6], c: f64, s: &ShapeAt, v: [f64; 2]) {
    for ((o, x), y) in out.iter_mut().zip(&s.nx0).zip(&s.ny) {
        *o += c * (x * v[0] + y * v[1]);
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
/// writes its own `set_tip_body`, `set_point_masses` and `set_gravity`, which lay out its
/// matrices again.
macro_rules! attachment_api {
    () => {
        /// Whether the elements carry the linear variation of the centrifugal tension along
        /// them instead of its element mean (FORMULATION.md §3, "The centrifugal tension along
        /// an element"; off by default).
        pub fn linear_tension(&self) -> bool {
            self.attachments.linear_tension()
        }

        /// Sets whether the elements carry the linear variation of the centrifugal tension
        /// along them: the quadratic axial field of each element, condensed against the
        /// centrifugal load. Only for kernels whose elements carry one axial force (the
        /// averaged membrane of models 3 and 4,
        /// [`one_axial_force`](crate::assembly::ElementKernel::one_axial_force)); others get
        /// [`Error::InvalidParameter`]. Lays out the Jacobian pattern again: set it before an
        /// integration, not during one.
        pub fn set_linear_tension(&mut self, on: bool) -> Result<(), Error> {
            if on && !self.kernel.one_axial_force() {
                return Err(Error::InvalidParameter {
                    field: "linear_tension",
                    value: 1.0,
                    reason: "needs elements that carry one axial force: the averaged membrane \
                             of models 3 and 4",
                });
            }
            self.attachments.set_linear_tension(on);
            self.lay_out_jacobian();
            Ok(())
        }

        /// [`set_linear_tension`](Self::set_linear_tension) as a builder.
        pub fn with_linear_tension(mut self, on: bool) -> Result<Self, Error> {
            self.set_linear_tension(on)?;
            Ok(self)
        }

        /// The tip body, if any.
        pub fn tip_body(&self) -> Option<&TipBody> {
            self.attachments.tip_body()
        }

        /// [`set_tip_body`](Self::set_tip_body) as a builder.
        pub fn with_tip_body(mut self, tip: TipBody) -> Result<Self, Error> {
            self.set_tip_body(tip)?;
            Ok(self)
        }

        /// The point masses along the span (none by default).
        pub fn point_masses(&self) -> &[PointMass] {
            self.attachments.point_masses()
        }

        /// [`set_point_masses`](Self::set_point_masses) as a builder.
        pub fn with_point_masses(mut self, masses: Vec<PointMass>) -> Result<Self, Error> {
            self.set_point_masses(masses)?;
            Ok(self)
        }

        /// Adds one point mass to those already set, as a builder.
        pub fn with_point_mass(self, mass: PointMass) -> Result<Self, Error> {
            let mut masses = self.point_masses().to_vec();
            masses.push(mass);
            self.with_point_masses(masses)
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

        /// Sets the load applied at the tip node, in the frame its
        /// [`LoadFrame`](crate::assembly::LoadFrame) names
        /// (validated; `None` removes it). On a free hub its moment about the hub drives the hub
        /// too. Lays out the Jacobian pattern again (a follower's or an inertial load's terms):
        /// change its frame before an integration, not during one.
        pub fn set_tip_load(&mut self, load: Option<TipLoad>) -> Result<(), Error> {
            self.attachments.set_tip_load(load)?;
            self.lay_out_jacobian();
            Ok(())
        }

        /// The distributed load, if any.
        pub fn distributed_load(&self) -> Option<&DistributedLoad> {
            self.attachments.distributed_load()
        }

        /// Sets the load per unit length along the beam, fixed in the floating frame (`None`
        /// removes it). On a free hub its moment about the hub drives the hub too. An error
        /// (and the load not set) if the law is not finite at `t = 0` at one of the
        /// quadrature stations.
        pub fn set_distributed_load(&mut self, load: Option<DistributedLoad>) -> Result<(), Error> {
            self.attachments.set_distributed_load(load)
        }

        /// [`set_distributed_load`](Self::set_distributed_load) as a builder.
        pub fn with_distributed_load(mut self, load: DistributedLoad) -> Result<Self, Error> {
            self.set_distributed_load(Some(load))?;
            Ok(self)
        }

        /// [`set_tip_load`](Self::set_tip_load) as a builder.
        pub fn with_tip_load(mut self, load: TipLoad) -> Result<Self, Error> {
            self.set_tip_load(Some(load))?;
            Ok(self)
        }
    };
}
pub(super) use attachment_api;

/// A beam's tip body, point masses, gravity and tip load, with what they need precomputed.
#[derive(Clone, Debug, Default)]
pub(super) struct Attachments {
    tip: Option<TipBody>,
    point_masses: Vec<PointMass>,
    gravity: Option<Gravity>,
    tip_load: Option<TipLoad>,
    distributed: Option<DistributedLoad>,
    /// Each element's shape functions at the four Gauss points of the distributed load's
    /// quadrature (constant: laid out when a load is set, empty without one).
    distributed_shapes: Vec<[ShapeAt; 4]>,
    /// `r_hub`, `L` and `x_tip = r_hub + L`.
    r_hub: f64,
    length: f64,
    x_tip: f64,
    /// The shear parameter of every element's shape functions.
    shear: Vec<f64>,
    /// The lumped points: the tip body's centre first (if any), then the point masses.
    points: Vec<Point>,
    /// Consistent loads of a unit acceleration along the frame's `x` and `y` (length `n`),
    /// tip body and point masses included.
    weight_x: Vec<f64>,
    weight_y: Vec<f64>,
    /// First moment `int rho x dV` of the undeformed beam, tip body and point masses (the `y`
    /// moment is 0).
    first_moment: f64,
    /// The first moment of the undeformed beam alone.
    beam_first_moment: f64,
    /// Every element's consistent loads of a unit acceleration along `x` and `y` (its own mass,
    /// [`element_weight`]), for the section loads.
    element_weights: Vec<([f64; 6], [f64; 6])>,
    /// Every element's mass per length, `[mean, slope]` over `xi`.
    rho_a: Vec<[f64; 2]>,
    /// The centrifugal tension's linear variation along each element, the blocks `C_e` of
    /// `w^2/2 e^T C_e e` (`super::tension`); empty when the elements carry their mean tension.
    tension: Vec<Block6>,
}

impl Attachments {
    /// None of them, for the beam of `kernel`'s elements with `params`: the elements' shear
    /// parameters, consistent loads of a unit acceleration and first moments from the kernel's
    /// sections.
    pub(super) fn new(params: &BeamParams, kernel: &impl super::ElementKernel) -> Self {
        let elements = kernel.elements();
        let l = params.length / elements as f64;
        let x_a = |k: usize| params.hub_radius + k as f64 * l;
        let shear: Vec<f64> = (0..elements).map(|k| kernel.shear_parameter(k)).collect();
        let mut a = Attachments {
            r_hub: params.hub_radius,
            length: params.length,
            x_tip: params.hub_radius + params.length,
            element_weights: (0..elements)
                .map(|k| element_weight(kernel.section(k).rho_a, l, shear[k]))
                .collect(),
            beam_first_moment: (0..elements)
                .map(|k| kernel.section(k).first_moment(x_a(k), l))
                .sum(),
            rho_a: (0..elements).map(|k| kernel.section(k).rho_a).collect(),
            shear,
            ..Attachments::default()
        };
        a.weigh();
        a
    }

    fn elements(&self) -> usize {
        self.shear.len()
    }

    /// The lumped points, the consistent loads of a unit acceleration and the first moment of
    /// the mass.
    fn weigh(&mut self) {
        let elements = self.elements();
        let n = 3 * elements;
        self.points = self
            .tip
            .iter()
            .map(|tip| tip.point(elements, self.x_tip))
            .chain(
                self.point_masses
                    .iter()
                    .map(|p| p.point(self.r_hub, self.length, &self.shear)),
            )
            .collect();
        self.weight_x = vec![0.0; n];
        self.weight_y = vec![0.0; n];
        for (k, (ex, ey)) in self.element_weights.iter().enumerate() {
            scatter(&mut self.weight_x, k, ex);
            scatter(&mut self.weight_y, k, ey);
        }
        self.first_moment = self.beam_first_moment;
        for p in &self.points {
            scatter(&mut self.weight_x, p.element, &p.nt([1.0, 0.0]));
            scatter(&mut self.weight_y, p.element, &p.nt([0.0, 1.0]));
            self.first_moment += p.mass * p.x0;
        }
    }

    pub(super) fn tip_body(&self) -> Option<&TipBody> {
        self.tip.as_ref()
    }

    pub(super) fn point_masses(&self) -> &[PointMass] {
        &self.point_masses
    }

    pub(super) fn gravity(&self) -> Option<&Gravity> {
        self.gravity.as_ref()
    }

    pub(super) fn tip_load(&self) -> Option<&TipLoad> {
        self.tip_load.as_ref()
    }

    pub(super) fn distributed_load(&self) -> Option<&DistributedLoad> {
        self.distributed.as_ref()
    }

    /// The applied load, if any, that turns in a frame spinning at a nonzero rate and so
    /// leaves it no steady state: gravity, or a tip load fixed in the inertial plane.
    pub(super) fn turning_load(&self) -> Option<&'static str> {
        if self.gravity.is_some_and(|g| g.x != 0.0 || g.y != 0.0) {
            Some("gravity")
        } else if self.tip_load.as_ref().is_some_and(|l| {
            l.frame == LoadFrame::Inertial && (l.axial != 0.0 || l.transverse != 0.0)
        }) {
            Some("a tip load fixed in the inertial plane")
        } else {
            None
        }
    }

    /// Replaces the distributed load; `None` removes it. The law is sampled at `t = 0` at
    /// every quadrature station: a value there that is not finite is an error naming the
    /// station (and the load is not set).
    pub(super) fn set_distributed_load(
        &mut self,
        load: Option<DistributedLoad>,
    ) -> Result<(), Error> {
        let l = self.length / self.elements() as f64;
        if let Some(law) = &load {
            for k in 0..self.elements() {
                for (xi, _) in GAUSS4 {
                    let x = (k as f64 + xi) * l;
                    let q = law.at(0.0, x);
                    if !q.iter().all(|v| v.is_finite()) {
                        return Err(Error::InvalidInput {
                            field: "distributed_load",
                            reason: format!(
                                "is not finite at t = 0 at {x} m from the root: {q:?} N/m"
                            ),
                        });
                    }
                }
            }
        }
        self.distributed_shapes = if load.is_some() {
            let at = |phi: f64| GAUSS4.map(|(xi, _)| shape_at(xi, l, phi));
            self.shear.iter().map(|&phi| at(phi)).collect()
        } else {
            Vec::new()
        };
        self.distributed = load;
        Ok(())
    }

    /// Calls `each(xi, weight l, N, q)` at the Gauss points of element `k` at time `t` with
    /// the distributed load `q` there (nothing without one).
    fn quadrature(&self, t: f64, k: usize, mut each: impl FnMut(f64, f64, &ShapeAt, [f64; 2])) {
        let Some(load) = &self.distributed else {
            return;
        };
        let l = self.length / self.elements() as f64;
        for ((xi, w), s) in GAUSS4.iter().zip(&self.distributed_shapes[k]) {
            each(*xi, w * l, s, load.at(t, (k as f64 + xi) * l));
        }
    }

    /// The consistent nodal loads `int N^T q dx` of element `k` at time `t`.
    fn distributed_element(&self, t: f64, k: usize) -> [f64; 6] {
        let mut f = [0.0; 6];
        self.quadrature(t, k, |_, wl, s, q| add_nt(&mut f, wl, s, q));
        f
    }

    /// The distributed load's moment about the hub `int (s_x q_y - s_y q_x) dx` at time `t`
    /// and coordinates `q` (returned), its derivatives `int (Nx0 q_y - Ny q_x) dx` handed to
    /// `add(g, value)` per elastic coordinate `g`.
    fn distributed_moment(&self, t: f64, q: &[f64], mut add: impl FnMut(usize, f64)) -> f64 {
        let mut h = 0.0;
        if self.distributed.is_none() {
            return h;
        }
        let l = self.length / self.elements() as f64;
        for k in 0..self.elements() {
            let e = gather(q, k);
            let mut de = [0.0; 6];
            self.quadrature(t, k, |xi, wl, s, [qx, qy]| {
                let x = self.r_hub + (k as f64 + xi) * l + dot6(&s.nx0, &e);
                h += wl * (x * qy - dot6(&s.ny, &e) * qx);
                add_nt(&mut de, wl, s, [qy, -qx]);
            });
            for (a, v) in de.iter().enumerate() {
                if let Some(g) = global(k, a) {
                    add(g, *v);
                }
            }
        }
        h
    }

    /// The power of the distributed load at time `t` in the state `(q, q')` of a frame turning
    /// at `w`: on the material points' velocity `N e' + w J s`, `sum_e f_e . e' + w h`.
    pub(super) fn distributed_power(&self, t: f64, (q, qd): (&[f64], &[f64]), w: f64) -> f64 {
        if self.distributed.is_none() {
            return 0.0;
        }
        let own: f64 = (0..self.elements())
            .map(|k| dot6(&self.distributed_element(t, k), &gather(qd, k)))
            .sum();
        own + w * self.distributed_moment(t, q, |_, _| {})
    }

    /// Replaces the tip body (validated; an empty body removes it).
    pub(super) fn set_tip_body(&mut self, tip: TipBody) -> Result<(), Error> {
        tip.validate()?;
        self.tip = (!tip.is_empty()).then_some(tip);
        self.weigh();
        Ok(())
    }

    /// Replaces the point masses (each validated; massless ones are dropped).
    pub(super) fn set_point_masses(
        &mut self,
        masses: Vec<PointMass>,
        params: &BeamParams,
    ) -> Result<(), Error> {
        for p in &masses {
            p.validate(params.length)?;
        }
        self.point_masses = masses.into_iter().filter(|p| p.mass != 0.0).collect();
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

    /// Whether the elements carry the linear variation of the centrifugal tension along them
    /// (`super::tension`) instead of its mean.
    pub(super) fn linear_tension(&self) -> bool {
        !self.tension.is_empty()
    }

    /// Lays out (`on`) or removes the elements' tension blocks.
    pub(super) fn set_linear_tension(&mut self, on: bool) {
        let l = self.length / self.elements() as f64;
        self.tension = if on {
            (0..self.elements())
                .map(|k| {
                    let x_a = self.r_hub + k as f64 * l;
                    super::tension::tension_block(self.rho_a[k], x_a, l, self.shear[k])
                })
                .collect()
        } else {
            Vec::new()
        };
    }

    /// `(k, C_e x_e)` of every element carrying a tension block, `x_e` element `k`'s entries
    /// of `x` (its coordinates or their rates).
    fn tension_products<'a>(
        &'a self,
        x: &'a [f64],
    ) -> impl Iterator<Item = (usize, [f64; 6])> + 'a {
        self.tension.iter().enumerate().map(move |(k, c)| {
            let xe = gather(x, k);
            (k, c.map(|row| dot6(&row, &xe)))
        })
    }

    /// The elements whose full blocks join the Jacobian pattern: those carrying a lumped point,
    /// and every element with a tension block.
    pub(super) fn full_block_elements(&self) -> impl Iterator<Item = usize> + '_ {
        self.points
            .iter()
            .map(|p| p.element)
            .chain(0..self.tension.len())
    }

    /// The lumped masses' share of element `k`'s constant mass block: the point masses' `m N^T
    /// N` (with [`Lumped::All`]) and the tip body's (its centre's `m N^T N` and its rotary
    /// inertia on the tip rotation: [`Lumped::All`] or [`Lumped::TipBody`]). Rayleigh damping's
    /// `a M` includes them all; the section loads, whose element equations leave the tip body
    /// out, take its share off.
    pub(super) fn element_mass(&self, k: usize, share: Lumped) -> Block6 {
        let (points, tip_body) = match share {
            Lumped::All => (true, true),
            Lumped::TipBody => (false, true),
        };
        let mut m = [[0.0; 6]; 6];
        for p in self
            .points
            .iter()
            .filter(|p| p.element == k && if p.in_element { points } else { tip_body })
        {
            let mb = p.mass_block();
            for (row, add) in m.iter_mut().zip(&mb) {
                for (v, a) in row.iter_mut().zip(add) {
                    *v += a;
                }
            }
        }
        if let Some(tip) = self
            .tip
            .as_ref()
            .filter(|_| tip_body && k + 1 == self.elements())
        {
            m[5][5] += tip.rotary_inertia;
        }
        m
    }

    /// Adds the lumped points' mass `m N^T N` and the tip body's rotary inertia to the elastic
    /// block `mass` (rows from `offset` on).
    pub(super) fn add_mass(&self, mass: &mut BandMatrix, offset: usize) {
        for p in &self.points {
            let mb = p.mass_block();
            for_each_entry(p.element, FULL_BLOCK, |i, j, a, b| {
                mass.add(offset + i, offset + j, mb[a][b])
            });
        }
        if let Some(tip) = &self.tip {
            let psi = offset + 3 * self.elements() - 1;
            mass.add(psi, psi, tip.rotary_inertia);
        }
    }

    /// Whether the tip body has a lever: its mass matrix then depends on the tip rotation
    /// ([`add_lever_mass`](Self::add_lever_mass)).
    pub(super) fn has_lever(&self) -> bool {
        self.points.iter().any(|p| p.lever != 0.0 && p.mass != 0.0)
    }

    /// What a turned tip adds to the constant mass matrix of [`add_mass`](Self::add_mass),
    /// which holds the tip body's lever at the undeformed tip: `m C^T C - m N^T N` at `q`,
    /// that is `m d (-sin psi, cos psi - 1)` between the tip rotation and the tip's `u` and
    /// `v`, handed to `add(i, j, value)` (global elastic coordinates; nothing without a lever).
    pub(super) fn add_lever_mass(&self, q: &[f64], mut add: impl FnMut(usize, usize, f64)) {
        for p in self.points.iter().filter(|p| p.lever != 0.0) {
            let e = gather(q, p.element);
            let (exact, base) = (p.mass_block_at(&e), p.mass_block());
            for_each_entry(p.element, FULL_BLOCK, |i, j, a, b| {
                let v = exact[a][b] - base[a][b];
                if v != 0.0 {
                    add(i, j, v);
                }
            });
        }
    }

    /// Adds the lumped points' inertial force `m C^T (w^2 c - alpha J c - 2 w J C e')` (with a
    /// lever also its centripetal term, see `Point::inertial`), the
    /// tip body's `-alpha J_b` on the tip rotation and the tension blocks' `w^2 C_e e` at rate
    /// `w` and acceleration `alpha` (0 for a free hub, whose acceleration is on the left-hand
    /// side) to `out`.
    pub(super) fn add_inertial(&self, rates: (f64, f64), q: &[f64], qd: &[f64], out: &mut [f64]) {
        for p in &self.points {
            let k = p.element;
            scatter(out, k, &p.inertial(rates, &gather(q, k), &gather(qd, k)));
        }
        if let Some(tip) = &self.tip {
            out[q.len() - 1] -= rates.1 * tip.rotary_inertia;
        }
        let w2 = rates.0 * rates.0;
        for (k, ce) in self.tension_products(q) {
            scatter(out, k, &ce.map(|x| w2 * x));
        }
    }

    /// The tip load's generalized force `[F_x, F_y, M]` in floating-frame components at time
    /// `t`, hub angle `theta` and coordinates `q` (whose last entry is the tip rotation).
    pub(super) fn tip_force(&self, t: f64, theta: f64, q: &[f64]) -> Option<[f64; 3]> {
        let load = self.tip_load.as_ref()?;
        Some(load.floating(t, theta, q[q.len() - 1]))
    }

    /// Adds the applied loads at time `t` and hub angle `theta` to `out`: the tip load on the
    /// tip node and gravity's consistent load `g_fx P_x + g_fy P_y`.
    pub(super) fn add_applied(&self, t: f64, theta: f64, q: &[f64], out: &mut [f64]) {
        let n = q.len();
        if let Some(f) = self.tip_force(t, theta, q) {
            for (o, f) in out[n - 3..].iter_mut().zip(f) {
                *o += f;
            }
        }
        if let Some(gravity) = &self.gravity {
            let [gx, gy] = gravity.in_frame(theta);
            for ((o, x), y) in out.iter_mut().zip(&self.weight_x).zip(&self.weight_y) {
                *o += gx * x + gy * y;
            }
            if let Some((psi, plain, _)) = self.lever_gravity(theta, q) {
                out[psi] += plain[1];
            }
        }
        if self.distributed.is_some() {
            for k in 0..self.elements() {
                scatter(out, k, &self.distributed_element(t, k));
            }
        }
    }

    /// Calls `add(i, j, value)` with the lumped points' `df/dq` (or `df/dq'` when `rates`) at
    /// rate `w`, acceleration `alpha` and state `(q, q')`, `i`, `j` global elastic coordinates:
    /// `w^2 m N^T N - alpha G` and `-2 w G` (with the tip body's lever, the derivatives of its
    /// exactly turned terms), and the tension blocks' `w^2 C_e`.
    pub(super) fn inertial_jacobian(
        &self,
        (w, alpha): (f64, f64),
        (q, qd): (&[f64], &[f64]),
        rates: bool,
        mut add: impl FnMut(usize, usize, f64),
    ) {
        for p in &self.points {
            let k = p.element;
            let (dq, dd) = p.inertial_blocks((w, alpha), &gather(q, k), &gather(qd, k));
            let block = if rates { dd } else { dq };
            for_each_entry(k, FULL_BLOCK, |i, j, a, b| add(i, j, block[a][b]));
        }
        if !rates {
            for (k, c) in self.tension.iter().enumerate() {
                for_each_entry(k, FULL_BLOCK, |i, j, a, b| add(i, j, w * w * c[a][b]));
            }
        }
    }

    /// The attachments' part of the hub row of the mass: `m_tt` of the points, the tip
    /// body's `J_b` and the tension blocks' `e^T C_e e` (returned), and the entries of
    /// `R = m C^T J c (+ J_b e3)` handed to `add(g, value)` (`g` the elastic coordinate; `c`
    /// the point and `C` its velocity map, with a tip body's lever turned exactly).
    pub(super) fn add_hub_row(&self, q: &[f64], mut add: impl FnMut(usize, f64)) -> f64 {
        let mut m_tt = 0.0;
        for p in &self.points {
            let k = p.element;
            let e = gather(q, k);
            let c = p.turned_position(&e);
            for (a, v) in p.transport(&e).iter().enumerate() {
                if let Some(g) = global(k, a) {
                    add(g, *v);
                }
            }
            m_tt += p.mass * (c[0] * c[0] + c[1] * c[1]);
        }
        if let Some(tip) = &self.tip {
            add(q.len() - 1, tip.rotary_inertia);
            m_tt += tip.rotary_inertia;
        }
        for (k, ce) in self.tension_products(q) {
            m_tt += dot6(&gather(q, k), &ce);
        }
        m_tt
    }

    /// The attachments' share of the hub equation's right-hand side at time `t`: the points'
    /// `-2 w S . e'` (`S = m C^T c`; with a lever, also its centripetal moment
    /// `-m (J c) . delta'' psi'^2`), the tension blocks' `-2 w e^T C_e e'`, gravity's
    /// `-dV/dtheta` and the moment of the tip load about the hub.
    pub(super) fn hub_force(&self, t: f64, theta: f64, q: &[f64], qd: &[f64], w: f64) -> f64 {
        let mut h = 0.0;
        for p in &self.points {
            let k = p.element;
            let (e, d) = (gather(q, k), gather(qd, k));
            // The moment of `-m a` about the hub beyond the mass terms: `-m (J c) . (2 w J c'
            // + delta'' psi'^2)`, and `(J c) . (J c') = c . C e'`.
            h += p.lever_hub_moment(&e, &d).0 - 2.0 * w * dot6(&p.centrifugal(&e), &d);
        }
        for (k, ce) in self.tension_products(q) {
            h -= 2.0 * w * dot6(&ce, &gather(qd, k));
        }
        if let Some([fx, fy, m]) = self.tip_force(t, theta, q) {
            let n = q.len();
            h += (self.x_tip + q[n - 3]) * fy - q[n - 2] * fx + m;
        }
        if let Some(gravity) = &self.gravity {
            let [gx, gy] = gravity.in_frame(theta);
            let (mx, my) = self.moments(q);
            h += gy * (self.first_moment + mx) - gx * my;
            if let Some((_, _, turned)) = self.lever_gravity(theta, q) {
                h -= turned[0];
            }
        }
        h + self.distributed_moment(t, q, |_, _| {})
    }

    /// `P_x . q` and `P_y . q`: the mass-weighted displacement.
    fn moments(&self, q: &[f64]) -> (f64, f64) {
        let dot = |p: &[f64]| p.iter().zip(q).map(|(a, b)| a * b).sum::<f64>();
        (dot(&self.weight_x), dot(&self.weight_y))
    }

    /// The derivatives of [`hub_force`](Self::hub_force) and of the elastic rows' force for a
    /// free hub at time `t`, handed out as `add(row, column, value)` over the coordinates
    /// `x = [theta, q]` and their rates, `Slot::Hub` the hub row and `Slot::Elastic(g)` the
    /// elastic row or column `g`: the points' and the tension blocks' hub terms (`df/dw`,
    /// `dg/de`, `dg/de'`, `dg/dw`), gravity's `theta` derivatives and the tip load's moment
    /// derivatives.
    pub(super) fn add_hub_jacobian(
        &self,
        t: f64,
        (theta, w): (f64, f64),
        (q, qd): (&[f64], &[f64]),
        mut add: impl FnMut(Slot, Slot, f64),
    ) {
        for p in &self.points {
            let k = p.element;
            let (e, d) = (gather(q, k), gather(qd, k));
            let ns = p.centrifugal(&e);
            let (g, mb) = (p.gyroscopic(&e), p.centrifugal_block(&e));
            add(Slot::Hub, Slot::HubRate, -2.0 * dot6(&ns, &d));
            // The lever's centripetal moment (zero without a lever).
            let (_, lever_q, lever_qd) = p.lever_hub_moment(&e, &d);
            for a in 0..6 {
                let Some(ga) = global(k, a) else { continue };
                let el = Slot::Elastic(ga);
                add(el, Slot::HubRate, 2.0 * w * ns[a] - 2.0 * dot6(&g[a], &d));
                add(Slot::Hub, el, -2.0 * w * dot6(&mb[a], &d) + lever_q[a]);
                add(
                    Slot::Hub,
                    Slot::ElasticRate(ga),
                    -2.0 * w * ns[a] + lever_qd[a],
                );
            }
        }
        for ((k, ce), (_, cd)) in self.tension_products(q).zip(self.tension_products(qd)) {
            add(Slot::Hub, Slot::HubRate, -2.0 * dot6(&ce, &gather(qd, k)));
            for a in 0..6 {
                let Some(ga) = global(k, a) else { continue };
                let el = Slot::Elastic(ga);
                add(el, Slot::HubRate, 2.0 * w * ce[a]);
                add(Slot::Hub, el, -2.0 * w * cd[a]);
                add(Slot::Hub, Slot::ElasticRate(ga), -2.0 * w * ce[a]);
            }
        }
        let base = q.len() - 3;
        if let Some([fx, fy, _]) = self.tip_force(t, theta, q) {
            // The moment (x_tip + u) F_y - v F_x + M about the hub.
            let (u, v) = (q[base], q[base + 1]);
            add(Slot::Hub, Slot::Elastic(base), fy);
            add(Slot::Hub, Slot::Elastic(base + 1), -fx);
            match self.tip_load.as_ref().map(|l| l.frame) {
                Some(LoadFrame::Inertial) => {
                    // dF/dtheta = (F_y, -F_x) on the tip's rows and in the moment.
                    add(Slot::Elastic(base), Slot::Hub, fy);
                    add(Slot::Elastic(base + 1), Slot::Hub, -fx);
                    add(Slot::Hub, Slot::Hub, -(self.x_tip + u) * fx - v * fy);
                }
                Some(LoadFrame::Follower) => {
                    // dF/dpsi = (-F_y, F_x).
                    add(
                        Slot::Hub,
                        Slot::Elastic(base + 2),
                        (self.x_tip + u) * fx + v * fy,
                    );
                }
                _ => {}
            }
        }
        self.applied_jacobian(t, theta, q, |i, j, v| {
            add(Slot::Elastic(i), Slot::Elastic(j), v)
        });
        self.distributed_moment(t, q, |g, v| add(Slot::Hub, Slot::Elastic(g), v));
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
            // The lever's share, with `dg_f/dtheta = (g_fy, -g_fx)` and its derivative `-g_f`:
            // the hub's `m g_theta . delta`, the tip rotation's `m g_f . d delta/dpsi`.
            if let Some((psi, plain, turned)) = self.lever_gravity(theta, q) {
                add(Slot::Hub, Slot::Hub, plain[0]);
                add(Slot::Elastic(psi), Slot::Hub, turned[1]);
                add(Slot::Hub, Slot::Elastic(psi), turned[1]);
            }
        }
    }

    /// Calls `add(i, j, value)` with the derivatives `d/dq_j` of the applied loads on the
    /// elastic rows `i` at time `t` and hub angle `theta`: a follower tip load's
    /// `dF/dpsi = J F = (-F_y, F_x)` on the tip's `u` and `v` rows, and gravity's
    /// `m g_f . delta''` on the tip rotation of a tip body's lever (gravity's other terms and
    /// the other frames' loads do not depend on `q`).
    pub(super) fn applied_jacobian(
        &self,
        t: f64,
        theta: f64,
        q: &[f64],
        mut add: impl FnMut(usize, usize, f64),
    ) {
        if let Some((psi, plain, _)) = self.lever_gravity(theta, q) {
            add(psi, psi, plain[2]);
        }
        let Some(load) = &self.tip_load else { return };
        if load.frame == LoadFrame::Follower {
            let n = q.len();
            let [fx, fy, _] = load.floating(t, theta, q[n - 1]);
            add(n - 3, n - 1, -fy);
            add(n - 2, n - 1, fx);
        }
    }

    /// The elements whose blocks the applied loads need in the Jacobian pattern beyond the
    /// kernel's (a follower load couples the tip's forces to its rotation), and whether the
    /// tip's rows need a hub-angle column on a free hub (a load fixed in the inertial frame).
    pub(super) fn applied_pattern(&self) -> (Option<usize>, bool) {
        let frame = self.tip_load.as_ref().map(|l| l.frame);
        (
            (frame == Some(LoadFrame::Follower)).then(|| self.elements() - 1),
            frame == Some(LoadFrame::Inertial),
        )
    }

    /// Gravity's potential `V(theta, q) = -g_f . (c + [P_x . q, P_y . q])`, less
    /// `m g_f . delta` for a tip body's lever (0 without gravity).
    pub(super) fn potential(&self, theta: f64, q: &[f64]) -> f64 {
        let Some(gravity) = &self.gravity else {
            return 0.0;
        };
        let [gx, gy] = gravity.in_frame(theta);
        let (mx, my) = self.moments(q);
        let lever = self
            .lever_gravity(theta, q)
            .map_or(0.0, |(_, plain, _)| plain[0]);
        lever - (gx * (self.first_moment + mx) + gy * my)
    }

    /// The tip body's lever under gravity at hub angle `theta` and coordinates `q`: the tip
    /// rotation's index and [`Point::lever_gravity`] with `g_f` and with its `theta`
    /// derivative `(g_fy, -g_fx)`; `None` without gravity or a lever.
    fn lever_gravity(&self, theta: f64, q: &[f64]) -> Option<(usize, [f64; 3], [f64; 3])> {
        let gravity = self.gravity.as_ref()?;
        let body = self.points.first().filter(|p| p.lever != 0.0)?;
        let [gx, gy] = gravity.in_frame(theta);
        let e = gather(q, body.element);
        Some((
            q.len() - 1,
            body.lever_gravity(&e, [gx, gy]),
            body.lever_gravity(&e, [gy, -gx]),
        ))
    }

    /// What the attachments inside element `k` add to its residual `M_e e'' - f_e` at time `t`,
    /// with the frame at angle `theta`, rate and acceleration `rates`, the element's
    /// coordinates, rates and accelerations `(e, e', e'')`: gravity's consistent load on the
    /// element's own mass, the inertia and weight of the point masses it carries (the tip body
    /// is outboard of the tip node, not part of the element), the distributed load on it and
    /// its tension block's `w^2 C_e e`.
    pub(super) fn element_residual(
        &self,
        (k, t, theta): (usize, f64, f64),
        rates: (f64, f64),
        (e, d, acc): (&[f64; 6], &[f64; 6], &[f64; 6]),
    ) -> [f64; 6] {
        let g = self.gravity.map(|g| g.in_frame(theta));
        let mut r = [0.0; 6];
        if let Some([gx, gy]) = g {
            let (x, y) = &self.element_weights[k];
            r = std::array::from_fn(|a| -(gx * x[a] + gy * y[a]));
        }
        for p in self
            .points
            .iter()
            .filter(|p| p.in_element && p.element == k)
        {
            let mb = p.mass_block();
            let f = p.inertial(rates, e, d);
            let w = g.map_or([0.0; 6], |g| p.nt(g));
            for a in 0..6 {
                r[a] += dot6(&mb[a], acc) - f[a] - w[a];
            }
        }
        if self.distributed.is_some() {
            for (r, f) in r.iter_mut().zip(self.distributed_element(t, k)) {
                *r -= f;
            }
        }
        if let Some(c) = self.tension.get(k) {
            let w2 = rates.0 * rates.0;
            for (r, row) in r.iter_mut().zip(c) {
                *r -= w2 * dot6(row, e);
            }
        }
        r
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A point mass on a node belongs to the element inboard of it, also where the station over
    /// the element length rounds above the node's index (4.2 / 1.4 = 3.0000000000000004).
    #[test]
    fn a_point_mass_on_a_node_belongs_to_the_inboard_element() {
        let shear = [0.0; 5];
        let on_node = PointMass::new(1.0, 4.2).point(0.0, 7.0, &shear);
        assert_eq!(on_node.element, 2);
        // At xi = 1 of element 2 the shape puts the whole mass on node 3.
        assert!((on_node.nx[3] - 1.0).abs() < 1e-12 && on_node.nx[0].abs() < 1e-12);
        let inside = PointMass::new(1.0, 4.2 + 1e-9).point(0.0, 7.0, &shear);
        assert_eq!(inside.element, 3);
        let tip = PointMass::new(1.0, 7.0).point(0.0, 7.0, &shear);
        assert_eq!(tip.element, 4);
    }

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

    /// Attachments of a 3-element beam with a tip body on a long lever, point masses and
    /// gravity, and a state with large tip rotations and rates.
    fn levered() -> (Attachments, Vec<f64>, Vec<f64>) {
        let config = crate::numeric::NumericConfig {
            elements: 3,
            ..Default::default()
        };
        let kernel = crate::numeric::NumericBeam::kernel_of(&config).unwrap();
        let mut a = Attachments::new(&config.params, &kernel);
        a.set_tip_body(TipBody {
            mass: 2.0,
            rotary_inertia: 0.3,
            offset: 1.5,
        })
        .unwrap();
        a.set_point_masses(vec![PointMass::new(0.8, 4.0)], &config.params)
            .unwrap();
        a.set_gravity(Gravity { x: 6.0, y: -8.0 }).unwrap();
        let q: Vec<f64> = (0..9).map(|i| 0.3 * ((i as f64) * 1.7).sin()).collect();
        let qd: Vec<f64> = (0..9).map(|i| 0.5 * ((i as f64) * 0.9).cos()).collect();
        (a, q, qd)
    }

    fn dot_n(a: &[f64], b: &[f64]) -> f64 {
        a.iter().zip(b).map(|(x, y)| x * y).sum()
    }

    /// Central differences of `f: R^n -> R^m` at `x`, column `j` in `out[j]`.
    fn differences(x: &[f64], m: usize, f: impl Fn(&[f64]) -> Vec<f64>) -> Vec<Vec<f64>> {
        (0..x.len())
            .map(|j| {
                let h = 1e-6;
                let (mut up, mut down) = (x.to_vec(), x.to_vec());
                up[j] += h;
                down[j] -= h;
                let (fu, fd) = (f(&up), f(&down));
                (0..m).map(|i| (fu[i] - fd[i]) / (2.0 * h)).collect()
            })
            .collect()
    }

    /// The largest difference between `exact[i][j]` and the differences' column `j`, relative
    /// to the largest entry of the differences.
    fn mismatch(exact: &[Vec<f64>], diff: &[Vec<f64>]) -> f64 {
        let scale = diff.iter().flatten().fold(0.0f64, |a, v| a.max(v.abs()));
        let mut worst = 0.0f64;
        for (j, col) in diff.iter().enumerate() {
            for (i, v) in col.iter().enumerate() {
                worst = worst.max((exact[i][j] - v).abs() / scale);
            }
        }
        worst
    }

    /// The lever's terms, not only the beam's, are checked: the differences are of the
    /// attachments' functions alone, so that the elements' stiffness does not hide them.
    #[test]
    fn the_attachments_derivatives_are_those_of_their_functions() {
        let (a, q, qd) = levered();
        let (w, alpha, t, theta) = (2.5, 0.7, 0.0, 0.4);
        let n = q.len();
        let force = |q: &[f64], qd: &[f64], w: f64, theta: f64| {
            let mut out = vec![0.0; n];
            a.add_inertial((w, alpha), q, qd, &mut out);
            a.add_applied(t, theta, q, &mut out);
            out
        };
        // df/dq and df/dq' against the inertial and applied Jacobians.
        for rates in [false, true] {
            let mut exact = vec![vec![0.0; n]; n];
            a.inertial_jacobian((w, alpha), (&q, &qd), rates, |i, j, v| exact[i][j] += v);
            if !rates {
                a.applied_jacobian(t, theta, &q, |i, j, v| exact[i][j] += v);
            }
            let diff = if rates {
                differences(&qd, n, |x| force(&q, x, w, theta))
            } else {
                differences(&q, n, |x| force(x, &qd, w, theta))
            };
            let e = mismatch(&exact, &diff);
            assert!(e < 1e-8, "rates {rates}: {e:e}");
        }
        // Gravity's force is minus the potential's gradient, the lever's share included.
        let gravity_force = |q: &[f64]| {
            let mut out = vec![0.0; n];
            a.add_applied(t, theta, q, &mut out);
            out
        };
        let grad = differences(&q, 1, |x| vec![a.potential(theta, x)]);
        let f = gravity_force(&q);
        for (j, g) in grad.iter().enumerate() {
            assert!((f[j] + g[0]).abs() < 1e-8 * f[j].abs().max(1.0), "{j}");
        }
        // The centrifugal force at unit rate is half the gradient of the attachments' polar
        // inertia (about 270 kg m^2, whose differences carry a rounding error of about 1e-7).
        let grad = differences(&q, 1, |x| vec![a.add_hub_row(x, |_, _| {})]);
        let mut unit = vec![0.0; n];
        a.add_inertial((1.0, 0.0), &q, &vec![0.0; n], &mut unit);
        for (j, g) in grad.iter().enumerate() {
            assert!(
                (unit[j] - 0.5 * g[0]).abs() < 1e-6,
                "{j}: {} {}",
                unit[j],
                g[0]
            );
        }
        // The inertial force is Lagrange's from the kinetic energy's coefficients `m_tt`, `R`
        // (what the hub row holds) and the lever's turning mass `M(q)`:
        // `w^2/2 dm_tt/dq - alpha R - w (dR/dq - dR/dq^T) q' - dM/dt q' + 1/2 q'^T dM/dq q'`.
        let r_of = |x: &[f64]| {
            let mut r = vec![0.0; n];
            a.add_hub_row(x, |g, v| r[g] += v);
            r
        };
        let dr = differences(&q, n, r_of);
        let r0 = r_of(&q);
        let mass_of = |x: &[f64]| {
            let mut m = vec![0.0; n * n];
            a.add_lever_mass(x, |i, j, v| m[i * n + j] += v);
            m
        };
        // dm[k][i * n + j] = dM_ij / dq_k.
        let dm = differences(&q, n * n, mass_of);
        let mut f = vec![0.0; n];
        a.add_inertial((w, alpha), &q, &qd, &mut f);
        for i in 0..n {
            let skew: f64 = (0..n).map(|j| (dr[j][i] - dr[i][j]) * qd[j]).sum();
            let turning: f64 = (0..n)
                .map(|j| {
                    (0..n)
                        .map(|k| {
                            0.5 * dm[i][j * n + k] * qd[j] * qd[k]
                                - dm[k][i * n + j] * qd[k] * qd[j]
                        })
                        .sum::<f64>()
                })
                .sum();
            let lagrange = 0.5 * w * w * grad[i][0] - alpha * r0[i] - w * skew + turning;
            assert!((f[i] - lagrange).abs() < 1e-6, "{i}: {} {lagrange}", f[i]);
        }
        // And the hub equation's velocity terms are Lagrange's: `-d(w m_tt + R . q')/dt` less
        // `w' (..)` and `R . q''`, that is `-2 w S . q' - q'^T dR/dq q'` (`S` the unit-rate
        // centrifugal force; gravity's share does not depend on `q'`).
        let moving =
            a.hub_force(t, theta, &q, &qd, w) - a.hub_force(t, theta, &q, &vec![0.0; n], w);
        let quadratic: f64 = (0..n)
            .map(|i| (0..n).map(|j| qd[i] * dr[j][i] * qd[j]).sum::<f64>())
            .sum();
        let lagrange = -2.0 * w * dot_n(&unit, &qd) - quadratic;
        assert!((moving - lagrange).abs() < 1e-6, "{moving} {lagrange}");
        // The hub equation's terms over (theta, q, w, q') against their differences, and the
        // elastic rows' hub-angle and rate columns.
        let mut hub = vec![0.0; 2 * n + 2];
        let mut rows_theta = vec![0.0; n];
        let mut rows_w = vec![0.0; n];
        a.add_hub_jacobian(t, (theta, w), (&q, &qd), |r, c, v| match (r, c) {
            (Slot::Hub, Slot::Hub) => hub[0] += v,
            (Slot::Hub, Slot::Elastic(g)) => hub[1 + g] += v,
            (Slot::Hub, Slot::HubRate) => hub[1 + n] += v,
            (Slot::Hub, Slot::ElasticRate(g)) => hub[2 + n + g] += v,
            (Slot::Elastic(g), Slot::Hub) => rows_theta[g] += v,
            (Slot::Elastic(g), Slot::HubRate) => rows_w[g] += v,
            _ => {}
        });
        let h = |theta: f64, q: &[f64], w: f64, qd: &[f64]| a.hub_force(t, theta, q, qd, w);
        let step = 1e-6;
        let mut x: Vec<f64> = [&[theta][..], &q, &[w], &qd].concat();
        let split = |x: &[f64]| (x[0], x[1..=n].to_vec(), x[n + 1], x[n + 2..].to_vec());
        for (j, exact) in hub.iter().enumerate() {
            let x0 = x[j];
            x[j] = x0 + step;
            let (th, qq, ww, dd) = split(&x);
            let up = h(th, &qq, ww, &dd);
            x[j] = x0 - step;
            let (th, qq, ww, dd) = split(&x);
            let down = h(th, &qq, ww, &dd);
            x[j] = x0;
            let d = (up - down) / (2.0 * step);
            assert!(
                (exact - d).abs() < 1e-7 * d.abs().max(1.0),
                "hub {j}: {exact} {d}"
            );
        }
        let dtheta = differences(&[theta], n, |x| force(&q, &qd, w, x[0]));
        let dw = differences(&[w], n, |x| {
            let mut out = vec![0.0; n];
            a.add_inertial((x[0], 0.0), &q, &qd, &mut out);
            out
        });
        for g in 0..n {
            let (et, ew) = (dtheta[0][g], dw[0][g]);
            assert!((rows_theta[g] - et).abs() < 1e-7 * et.abs().max(1.0), "{g}");
            assert!((rows_w[g] - ew).abs() < 1e-7 * ew.abs().max(1.0), "{g}");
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
        let g = tip
            .point(3, 1.0)
            .gyroscopic(&[0.0, 0.0, 0.0, 0.1, -0.2, 0.7]);
        let transposed: Block6 = std::array::from_fn(|i| std::array::from_fn(|j| -g[j][i]));
        assert_eq!(g, transposed);
        assert!(g[3][4] != 0.0 && g[5][3] != 0.0);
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
