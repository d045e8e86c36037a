//! Co-rotational strains: an element's strain energy evaluated in the frame of its own chord.
//!
//! The paper's element measures strains in the floating frame with a linearised rotation of the
//! cross-section (`u_x = -y psi`, `u_y` independent of `y`), so an element that is turned by an
//! angle `phi` relative to the floating frame carries spurious strains of order `phi^2`: the
//! bending strain of a fibre is `y psi' cos^2 phi` instead of `y psi'`, and the models converge,
//! as the mesh is refined, to a beam that is too soft by about `2 phi^2` where it is turned
//! (FORMULATION.md §3, "Strains in the chord frame").
//!
//! [`Corotational`] wraps any [`ElementKernel`] and evaluates the kernel's strain energy at the
//! element's *local* coordinates instead: with the chord `(l + u_b - u_a, v_b - v_a)` of length
//! `l_c` and angle `phi`,
//!
//! ```text
//! r_local = [l_c / l - 1, 0, psi_a - phi, psi_b - phi]
//! ```
//!
//! in the element-relative variables `r = [(u_b - u_a)/l, (v_b - v_a)/l, psi_a - r_1, psi_b - r_1]`
//! of the kernels. A rigid rotation of the element changes `phi`, `psi_a` and `psi_b` alike and
//! leaves `r_local` unchanged, so the strain energy is exactly invariant under it, and the
//! remaining strains are of the size of the element's own deformation. The kinetic energy (and
//! with it the mass, the inertial forces and a free hub's equation) stays that of the kernel.
//!
//! Everything here is run-time arithmetic on the kernel's own results: `U` depends on `e` only
//! through `r` (`e = P r` is a right inverse of the linear map `r(e)`), so the kernel's elastic
//! force and stiffness at the local state `e_local = P r_local` give `dU/dr` and `d^2U/dr^2` at
//! `r_local` exactly; the chain rule through `r_local(r)` (its first and second derivatives are
//! in closed form below) gives the co-rotational force and tangent stiffness.

// Index loops over the element's coordinates mirror the index notation of the chain rule.
#![allow(clippy::needless_range_loop)]

use super::{Block6, ElementKernel, HubKernel, LocalPattern};

/// A kernel whose strain energy is evaluated in the element's chord frame when enabled.
#[derive(Clone, Debug)]
pub struct Corotational<K> {
    inner: K,
    l: f64,
    enabled: bool,
}

impl<K> Corotational<K> {
    /// Wraps `inner`, whose elements have length `l`; `enabled` chooses the chord frame (true) or
    /// the kernel's own floating-frame strains (false, the kernel unchanged).
    pub fn new(inner: K, l: f64, enabled: bool) -> Self {
        Corotational { inner, l, enabled }
    }

    /// The wrapped kernel.
    pub fn inner(&self) -> &K {
        &self.inner
    }

    /// Whether the strains are taken in the chord frame.
    pub fn enabled(&self) -> bool {
        self.enabled
    }
}

/// The chord frame of one element: the local relative variables and the derivatives of the
/// map `r -> r_local` that the chain rule needs.
#[derive(Clone, Copy, Debug)]
struct Chord {
    /// `[l_c / l - 1, 0, psi_a - phi, psi_b - phi]`.
    local: [f64; 4],
    /// `x = (l + u_b - u_a) / l` and `y = (v_b - v_a) / l`, the chord in units of `l`.
    x: f64,
    y: f64,
    /// `x^2 + y^2` and its root `l_c / l`.
    s2: f64,
    s: f64,
}

impl Chord {
    fn of(e: &[f64; 6], l: f64) -> Chord {
        let (du, dv) = (e[3] - e[0], e[4] - e[1]);
        let x = 1.0 + du / l;
        let y = dv / l;
        let s2 = x * x + y * y;
        let s = s2.sqrt();
        // l_c / l - 1 without cancellation: (s^2 - 1) / (s + 1), s^2 - 1 = 2 du/l + (du^2 + dv^2)/l^2.
        let stretch = (2.0 * du * l + du * du + dv * dv) / (l * l) / (s + 1.0);
        // The chord's angle on the branch nearest the sections' mean rotation: `atan2` jumps
        // by 2 pi where the chord turns through pi, and the nodal rotations, being coordinates,
        // do not, so a beam rolled up beyond half a turn would see a jump of 2 pi in its
        // relative rotations.
        let mut phi = dv.atan2(l + du);
        let turns = ((0.5 * (e[2] + e[5]) - phi) / std::f64::consts::TAU).round();
        if turns != 0.0 {
            phi += turns * std::f64::consts::TAU;
        }
        Chord {
            local: [stretch, 0.0, e[2] - phi, e[5] - phi],
            x,
            y,
            s2,
            s,
        }
    }

    /// `d r_local / d r` (rows: local variables, columns: `r`).
    fn jacobian(&self) -> [[f64; 4]; 4] {
        let (x, y, s2, s) = (self.x, self.y, self.s2, self.s);
        // d phi / d r_0 = -y / s^2, d phi / d r_1 = x / s^2; psi_a = r_2 + r_1, psi_b = r_3 + r_1.
        let (p0, p1) = (-y / s2, x / s2);
        [
            [x / s, y / s, 0.0, 0.0],
            [0.0; 4],
            [-p0, 1.0 - p1, 1.0, 0.0],
            [-p0, 1.0 - p1, 0.0, 1.0],
        ]
    }

    /// The second derivatives of `l_c / l` and of `phi` in `(r_0, r_1)`: `[[00, 01], [01, 11]]`.
    fn curvatures(&self) -> ([[f64; 2]; 2], [[f64; 2]; 2]) {
        let (x, y, s2) = (self.x, self.y, self.s2);
        let s3 = s2 * self.s;
        let s4 = s2 * s2;
        let stretch = [[y * y / s3, -x * y / s3], [-x * y / s3, x * x / s3]];
        let angle = [
            [2.0 * x * y / s4, (y * y - x * x) / s4],
            [(y * y - x * x) / s4, -2.0 * x * y / s4],
        ];
        (stretch, angle)
    }
}

/// `e = P r`: element coordinates with the relative variables `r` (node a at the origin).
fn state_of(r: &[f64; 4], l: f64) -> [f64; 6] {
    [0.0, 0.0, r[2] + r[1], l * r[0], l * r[1], r[3] + r[1]]
}

/// `P^T f`: a gradient in `e` as a gradient in `r`.
fn gradient_in_r(f: &[f64; 6], l: f64) -> [f64; 4] {
    [l * f[3], l * f[4] + f[2] + f[5], f[2], f[5]]
}

/// `(dr/de)^T g`: a gradient in `r` as a gradient in `e`.
fn gradient_in_e(g: &[f64; 4], l: f64) -> [f64; 6] {
    let il = 1.0 / l;
    let rot = g[2] + g[3];
    [
        -g[0] * il,
        (rot - g[1]) * il,
        g[2],
        g[0] * il,
        (g[1] - rot) * il,
        g[3],
    ]
}

/// Four lists of three `(index, value)` non-zeros (unused slots hold a zero value).
type SparseMap = [[(usize, f64); 3]; 4];

/// The non-zeros `(i, value)` of the columns of `P` (`e_i = sum_k P[i][k] r_k`) and of the rows
/// of `D = dr/de` (`r_k = sum_i D[k][i] e_i`) for elements of length `l`: `P` and `D` have
/// 6 and 10 non-zeros of 24 each, and the chain rule below runs over those only.
fn maps(l: f64) -> (SparseMap, SparseMap) {
    let il = 1.0 / l;
    // Unused slots have value 0 (index 0), so every list has three entries.
    let p = [
        [(3, l), (0, 0.0), (0, 0.0)],
        [(2, 1.0), (4, l), (5, 1.0)],
        [(2, 1.0), (0, 0.0), (0, 0.0)],
        [(5, 1.0), (0, 0.0), (0, 0.0)],
    ];
    let d = [
        [(0, -il), (3, il), (0, 0.0)],
        [(1, -il), (4, il), (0, 0.0)],
        [(1, il), (2, 1.0), (4, -il)],
        [(1, il), (4, -il), (5, 1.0)],
    ];
    (p, d)
}

impl<K: ElementKernel> Corotational<K> {
    /// The element coordinates the kernel's strain energy is evaluated at: `e` itself in the
    /// floating frame, the local state `P r_local` in the chord frame (same strain energy).
    pub fn strain_coordinates(&self, e: &[f64; 6]) -> [f64; 6] {
        if self.enabled {
            state_of(&Chord::of(e, self.l).local, self.l)
        } else {
            *e
        }
    }

    /// The co-rotational elastic force `dU(r_local(e))/de`.
    fn corotated_force(&self, k: usize, e: &[f64; 6]) -> [f64; 6] {
        let chord = Chord::of(e, self.l);
        let mut f = [0.0; 6];
        self.inner
            .elastic_force(k, &state_of(&chord.local, self.l), &mut f);
        let g = gradient_in_r(&f, self.l);
        let t = chord.jacobian();
        let mut gr = [0.0; 4];
        for (m, gm) in g.iter().enumerate() {
            for (c, v) in gr.iter_mut().enumerate() {
                *v += gm * t[m][c];
            }
        }
        gradient_in_e(&gr, self.l)
    }

    /// The co-rotational tangent stiffness `d^2 U(r_local(e)) / de^2`, if the kernel has its
    /// own stiffness.
    fn corotated_stiffness(&self, k: usize, e: &[f64; 6], out: &mut Block6) -> bool {
        let l = self.l;
        let chord = Chord::of(e, l);
        let local = state_of(&chord.local, l);
        let mut ke = [[0.0; 6]; 6];
        if !self.inner.elastic_stiffness(k, &local, &mut ke) {
            return false;
        }
        let mut f = [0.0; 6];
        self.inner.elastic_force(k, &local, &mut f);
        let g = gradient_in_r(&f, l);
        let (p, d) = maps(l);
        // d^2U/dr^2 at r_local = P^T K_e P.
        let mut h = [[0.0; 4]; 4];
        for a in 0..4 {
            for b in 0..4 {
                let mut v = 0.0;
                for &(i, pi) in &p[a] {
                    for &(j, pj) in &p[b] {
                        v += pi * ke[i][j] * pj;
                    }
                }
                h[a][b] = v;
            }
        }
        // d^2U_cr/dr^2 = T^T h T + g_0 d^2(l_c/l) - (g_2 + g_3) d^2 phi.
        let t = chord.jacobian();
        let mut hr = [[0.0; 4]; 4];
        for a in 0..4 {
            for b in 0..4 {
                let mut v = 0.0;
                for m in 0..4 {
                    for n in 0..4 {
                        v += t[m][a] * h[m][n] * t[n][b];
                    }
                }
                hr[a][b] = v;
            }
        }
        let (stretch, angle) = chord.curvatures();
        for a in 0..2 {
            for b in 0..2 {
                hr[a][b] += g[0] * stretch[a][b] - (g[2] + g[3]) * angle[a][b];
            }
        }
        // d^2U_cr/de^2 = D^T hr D.
        *out = [[0.0; 6]; 6];
        for a in 0..4 {
            for b in 0..4 {
                let x = hr[a][b];
                for &(i, di) in &d[a] {
                    for &(j, dj) in &d[b] {
                        out[i][j] += di * x * dj;
                    }
                }
            }
        }
        true
    }
}

// Every method is forwarded, the defaulted ones too: a default here would silently replace the
// kernel's own implementation.
impl<K: ElementKernel> ElementKernel for Corotational<K> {
    fn elements(&self) -> usize {
        self.inner.elements()
    }

    fn shear_parameter(&self, k: usize) -> f64 {
        self.inner.shear_parameter(k)
    }

    fn one_axial_force(&self) -> bool {
        self.inner.one_axial_force()
    }

    fn section(&self, k: usize) -> &crate::section::ElementSection {
        self.inner.section(k)
    }

    fn mass(&self, k: usize, m: &mut Block6) {
        self.inner.mass(k, m);
    }

    fn force(&self, k: usize, e: &[f64; 6], d: &[f64; 6], w: f64, alpha: f64, out: &mut [f64; 6]) {
        if !self.enabled {
            return self.inner.force(k, e, d, w, alpha, out);
        }
        // The kernel's inertial force minus the chord frame's elastic force.
        self.inner.inertial_force(k, e, d, w, alpha, out);
        let corotated = self.corotated_force(k, e);
        for i in 0..6 {
            out[i] -= corotated[i];
        }
    }

    fn has_jacobian(&self) -> bool {
        self.inner.has_jacobian()
    }

    fn accelerating(&self) -> bool {
        self.inner.accelerating()
    }

    fn jacobian(
        &self,
        k: usize,
        e: &[f64; 6],
        d: &[f64; 6],
        w: f64,
        alpha: f64,
        jq: &mut Block6,
        jd: &mut Block6,
    ) {
        if !self.enabled {
            return self.inner.jacobian(k, e, d, w, alpha, jq, jd);
        }
        self.inner.inertial_jacobian(k, e, d, w, alpha, jq, jd);
        let mut corotated = [[0.0; 6]; 6];
        let known = self.corotated_stiffness(k, e, &mut corotated);
        debug_assert!(known, "a kernel with a Jacobian has its stiffness");
        for i in 0..6 {
            for j in 0..6 {
                jq[i][j] -= corotated[i][j];
            }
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
        self.inner.inertial_force(k, e, d, w, alpha, out);
    }

    fn inertial_jacobian(
        &self,
        k: usize,
        e: &[f64; 6],
        d: &[f64; 6],
        w: f64,
        alpha: f64,
        jq: &mut Block6,
        jd: &mut Block6,
    ) {
        self.inner.inertial_jacobian(k, e, d, w, alpha, jq, jd);
    }

    fn elastic_force(&self, k: usize, e: &[f64; 6], out: &mut [f64; 6]) {
        if self.enabled {
            *out = self.corotated_force(k, e);
        } else {
            self.inner.elastic_force(k, e, out);
        }
    }

    fn elastic_stiffness(&self, k: usize, e: &[f64; 6], out: &mut Block6) -> bool {
        if self.enabled {
            self.corotated_stiffness(k, e, out)
        } else {
            self.inner.elastic_stiffness(k, e, out)
        }
    }

    fn local_patterns(&self) -> (&LocalPattern, &LocalPattern) {
        let (q, qd) = self.inner.local_patterns();
        if self.enabled {
            // The chord's length and angle couple every coordinate of the element.
            (super::mesh::FULL_BLOCK, qd)
        } else {
            (q, qd)
        }
    }

    fn linear_stiffness(&self, k: usize, out: &mut Block6) -> bool {
        self.inner.linear_stiffness(k, out)
    }

    fn strain_energy(&self, k: usize, e: &[f64; 6]) -> Option<f64> {
        self.inner.strain_energy(k, &self.strain_coordinates(e))
    }
}

impl<K: HubKernel> HubKernel for Corotational<K> {
    fn hub_mass(&self, k: usize, e: &[f64; 6], r: &mut [f64; 6]) -> f64 {
        self.inner.hub_mass(k, e, r)
    }

    fn hub_force(&self, k: usize, e: &[f64; 6], d: &[f64; 6], w: f64) -> f64 {
        self.inner.hub_force(k, e, d, w)
    }

    // The hub terms are inertial: the strain frame does not enter them, nor `df_e/dw`.
    fn hub_jacobian(
        &self,
        k: usize,
        e: &[f64; 6],
        d: &[f64; 6],
        w: f64,
        fw: &mut [f64; 6],
        ge: &mut [f64; 6],
        gd: &mut [f64; 6],
    ) -> f64 {
        self.inner.hub_jacobian(k, e, d, w, fw, ge, gd)
    }
}

#[cfg(test)]
mod tests;
