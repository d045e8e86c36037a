//! Standard test problems for the integrators, shared by the tests, the benchmarks and the
//! `stiff_test_set` example.
//!
//! The four stiff problems are those of the *Test Set for IVP Solvers* (F. Mazzia, C. Magherini,
//! University of Bari, <https://archimede.uniba.it/~testset/>), with its reference solutions at
//! the final time (computed there with RADAU5 at tolerance 1.1e-18). The others have known
//! solutions: a smooth linear spiral, the Prothero-Robinson equation, a slowly forced stiff
//! oscillator with lightly damped or undamped high frequency, a semi-discrete heat equation, and
//! problems with a constant and a state-dependent mass matrix.

use std::f64::consts::PI;

use nalgebra::DMatrix;

use super::options::{AbsTol, Method, Options, Solution};
use crate::error::Error;
use crate::system::{MassKind, OdeSystem};

/// A problem of the stiff test set with its reference solution at the final time.
#[derive(Clone, Debug)]
pub struct Reference {
    /// Short name (`rober`, `hires`, `vdpol`, `orego`).
    pub name: &'static str,
    /// Initial time.
    pub t0: f64,
    /// Final time.
    pub tf: f64,
    /// Initial state.
    pub y0: Vec<f64>,
    /// Reference solution at `tf`.
    pub y_ref: Vec<f64>,
}

impl Reference {
    /// `system` (this problem) integrated with `method` over the span from the initial state,
    /// with the tolerances of [`test_set_atol`] at `rtol` and a cap of `max_steps`.
    pub fn solve(
        &self,
        method: Method,
        system: &mut dyn OdeSystem,
        rtol: f64,
        max_steps: usize,
    ) -> Result<Solution, Error> {
        let options = Options {
            rtol,
            atol: test_set_atol(self.name, rtol),
            max_steps,
            ..Default::default()
        };
        let mut system = system;
        super::integrate(method, &mut system, self.t0, self.tf, &self.y0, &options)
    }

    /// Significant correct digits at the final time: the minimum over components of
    /// `-log10(|y_i - y_ref_i| / |y_ref_i|)` (capped at 16); `-inf` for a state that is not
    /// finite (`f64::min` would pass over its NaN and score it 16).
    pub fn scd(&self, y: &[f64]) -> f64 {
        if y.len() != self.y_ref.len() || y.iter().any(|v| !v.is_finite()) {
            return f64::NEG_INFINITY;
        }
        y.iter()
            .zip(&self.y_ref)
            .map(|(a, r)| {
                let e = ((a - r) / r).abs();
                if e == 0.0 {
                    16.0
                } else {
                    (-e.log10()).min(16.0)
                }
            })
            .fold(f64::INFINITY, f64::min)
    }
}

/// The 21 tolerances `rtol 10^(j/100)`, `j = -10..=10`, a tenth of a decade either side of
/// `rtol`: how much one figure of significant digits at `rtol` means is read from the spread
/// of theirs.
pub fn nearby_tolerances(rtol: f64) -> impl Iterator<Item = f64> {
    (-10..=10).map(move |j| rtol * 10f64.powf(f64::from(j) / 100.0))
}

/// The absolute tolerance used with `rtol` for a stiff test-set problem (see each problem).
pub fn test_set_atol(name: &str, rtol: f64) -> AbsTol {
    match name {
        // y2 is of size 1e-13 near the end; its relative accuracy needs a tiny absolute
        // tolerance for that component.
        "rober" => AbsTol::Vector(vec![1e-4 * rtol, 1e-14 * rtol, 1e-4 * rtol]),
        "hires" => AbsTol::Scalar(1e-4 * rtol),
        "vdpol" => AbsTol::Scalar(rtol),
        "orego" => AbsTol::Scalar(rtol),
        _ => AbsTol::Scalar(rtol),
    }
}

/// Robertson's chemical kinetics (ROBER), `t` in `[0, 1e11]`.
#[derive(Clone, Debug)]
pub struct Rober {
    /// Whether [`OdeSystem::jacobian`] is offered (otherwise finite differences).
    pub analytic_jacobian: bool,
}

impl Rober {
    /// The problem and its reference solution.
    pub fn reference() -> Reference {
        Reference {
            name: "rober",
            t0: 0.0,
            tf: 1e11,
            y0: vec![1.0, 0.0, 0.0],
            y_ref: vec![
                0.2083340149701255e-07,
                0.8333360770334713e-13,
                0.9999999791665050,
            ],
        }
    }
}

impl OdeSystem for Rober {
    fn size(&self) -> usize {
        3
    }
    fn rhs(&mut self, _t: f64, y: &[f64], f: &mut [f64]) {
        let (y1, y2, y3) = (y[0], y[1], y[2]);
        f[0] = -0.04 * y1 + 1e4 * y2 * y3;
        f[2] = 3e7 * y2 * y2;
        f[1] = -f[0] - f[2];
    }
    fn has_jacobian(&self) -> bool {
        self.analytic_jacobian
    }
    fn jacobian(&mut self, _t: f64, y: &[f64], j: &mut DMatrix<f64>) {
        let (y2, y3) = (y[1], y[2]);
        j[(0, 0)] = -0.04;
        j[(0, 1)] = 1e4 * y3;
        j[(0, 2)] = 1e4 * y2;
        j[(2, 0)] = 0.0;
        j[(2, 1)] = 6e7 * y2;
        j[(2, 2)] = 0.0;
        for c in 0..3 {
            j[(1, c)] = -j[(0, c)] - j[(2, c)];
        }
    }
}

/// The HIRES photomorphogenesis model, `t` in `[0, 321.8122]`.
#[derive(Clone, Debug)]
pub struct Hires {
    /// Whether [`OdeSystem::jacobian`] is offered.
    pub analytic_jacobian: bool,
}

impl Hires {
    /// The problem and its reference solution.
    pub fn reference() -> Reference {
        Reference {
            name: "hires",
            t0: 0.0,
            tf: 321.8122,
            y0: vec![1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0057],
            y_ref: vec![
                0.7371312573325668e-3,
                0.1442485726316185e-3,
                0.5888729740967575e-4,
                0.1175651343283149e-2,
                0.2386356198831331e-2,
                0.6238968252742796e-2,
                0.2849998395185769e-2,
                0.2850001604814231e-2,
            ],
        }
    }
}

impl OdeSystem for Hires {
    fn size(&self) -> usize {
        8
    }
    fn rhs(&mut self, _t: f64, y: &[f64], f: &mut [f64]) {
        f[0] = -1.71 * y[0] + 0.43 * y[1] + 8.32 * y[2] + 0.0007;
        f[1] = 1.71 * y[0] - 8.75 * y[1];
        f[2] = -10.03 * y[2] + 0.43 * y[3] + 0.035 * y[4];
        f[3] = 8.32 * y[1] + 1.71 * y[2] - 1.12 * y[3];
        f[4] = -1.745 * y[4] + 0.43 * y[5] + 0.43 * y[6];
        f[5] = -280.0 * y[5] * y[7] + 0.69 * y[3] + 1.71 * y[4] - 0.43 * y[5] + 0.69 * y[6];
        f[6] = 280.0 * y[5] * y[7] - 1.81 * y[6];
        f[7] = -f[6];
    }
    fn has_jacobian(&self) -> bool {
        self.analytic_jacobian
    }
    fn jacobian(&mut self, _t: f64, y: &[f64], j: &mut DMatrix<f64>) {
        j.fill(0.0);
        j[(0, 0)] = -1.71;
        j[(0, 1)] = 0.43;
        j[(0, 2)] = 8.32;
        j[(1, 0)] = 1.71;
        j[(1, 1)] = -8.75;
        j[(2, 2)] = -10.03;
        j[(2, 3)] = 0.43;
        j[(2, 4)] = 0.035;
        j[(3, 1)] = 8.32;
        j[(3, 2)] = 1.71;
        j[(3, 3)] = -1.12;
        j[(4, 4)] = -1.745;
        j[(4, 5)] = 0.43;
        j[(4, 6)] = 0.43;
        j[(5, 3)] = 0.69;
        j[(5, 4)] = 1.71;
        j[(5, 5)] = -0.43 - 280.0 * y[7];
        j[(5, 6)] = 0.69;
        j[(5, 7)] = -280.0 * y[5];
        j[(6, 5)] = 280.0 * y[7];
        j[(6, 6)] = -1.81;
        j[(6, 7)] = 280.0 * y[5];
        j[(7, 5)] = -280.0 * y[7];
        j[(7, 6)] = 1.81;
        j[(7, 7)] = -280.0 * y[5];
    }
}

/// Van der Pol's oscillator (VDPOL) in the scaled form of the test set,
/// `y1' = y2, y2' = ((1 - y1^2) y2 - y1) / 1e-6`, `t` in `[0, 2]`.
#[derive(Clone, Debug)]
pub struct Vdpol {
    /// Whether [`OdeSystem::jacobian`] is offered.
    pub analytic_jacobian: bool,
}

impl Vdpol {
    /// The problem and its reference solution.
    pub fn reference() -> Reference {
        Reference {
            name: "vdpol",
            t0: 0.0,
            tf: 2.0,
            y0: vec![2.0, 0.0],
            y_ref: vec![0.1706167732170483e1, -0.8928097010247975],
        }
    }
}

const VDPOL_EPS: f64 = 1e-6;

impl OdeSystem for Vdpol {
    fn size(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], f: &mut [f64]) {
        f[0] = y[1];
        f[1] = ((1.0 - y[0] * y[0]) * y[1] - y[0]) / VDPOL_EPS;
    }
    fn has_jacobian(&self) -> bool {
        self.analytic_jacobian
    }
    fn jacobian(&mut self, _t: f64, y: &[f64], j: &mut DMatrix<f64>) {
        j[(0, 0)] = 0.0;
        j[(0, 1)] = 1.0;
        j[(1, 0)] = (-2.0 * y[0] * y[1] - 1.0) / VDPOL_EPS;
        j[(1, 1)] = (1.0 - y[0] * y[0]) / VDPOL_EPS;
    }
}

/// The Oregonator (OREGO), `t` in `[0, 360]`.
#[derive(Clone, Debug)]
pub struct Orego {
    /// Whether [`OdeSystem::jacobian`] is offered.
    pub analytic_jacobian: bool,
}

impl Orego {
    /// The problem and its reference solution.
    pub fn reference() -> Reference {
        Reference {
            name: "orego",
            t0: 0.0,
            tf: 360.0,
            y0: vec![1.0, 2.0, 3.0],
            y_ref: vec![
                0.1000814870318523e1,
                0.1228178521549917e4,
                0.1320554942846706e3,
            ],
        }
    }
}

impl OdeSystem for Orego {
    fn size(&self) -> usize {
        3
    }
    fn rhs(&mut self, _t: f64, y: &[f64], f: &mut [f64]) {
        let (y1, y2, y3) = (y[0], y[1], y[2]);
        f[0] = 77.27 * (y2 + y1 * (1.0 - 8.375e-6 * y1 - y2));
        f[1] = (y3 - (1.0 + y1) * y2) / 77.27;
        f[2] = 0.161 * (y1 - y3);
    }
    fn has_jacobian(&self) -> bool {
        self.analytic_jacobian
    }
    fn jacobian(&mut self, _t: f64, y: &[f64], j: &mut DMatrix<f64>) {
        let (y1, y2) = (y[0], y[1]);
        j[(0, 0)] = 77.27 * (1.0 - 2.0 * 8.375e-6 * y1 - y2);
        j[(0, 1)] = 77.27 * (1.0 - y1);
        j[(0, 2)] = 0.0;
        j[(1, 0)] = -y2 / 77.27;
        j[(1, 1)] = -(1.0 + y1) / 77.27;
        j[(1, 2)] = 1.0 / 77.27;
        j[(2, 0)] = 0.161;
        j[(2, 1)] = 0.0;
        j[(2, 2)] = -0.161;
    }
}

/// The four stiff test-set problems as boxed systems with their references.
pub fn stiff_test_set(analytic_jacobian: bool) -> Vec<(Box<dyn OdeSystem>, Reference)> {
    vec![
        (
            Box::new(Rober { analytic_jacobian }) as Box<dyn OdeSystem>,
            Rober::reference(),
        ),
        (Box::new(Hires { analytic_jacobian }), Hires::reference()),
        (Box::new(Vdpol { analytic_jacobian }), Vdpol::reference()),
        (Box::new(Orego { analytic_jacobian }), Orego::reference()),
    ]
}

/// A smooth linear spiral `y1' = -y1/2 - y2, y2' = y1 - y2/2` with solution
/// `y = e^(-t/2) (cos t, sin t)` from `y(0) = (1, 0)`.
#[derive(Clone, Debug, Default)]
pub struct Spiral;

impl Spiral {
    /// The exact solution at `t`.
    pub fn exact(t: f64) -> Vec<f64> {
        let e = (-0.5 * t).exp();
        vec![e * t.cos(), e * t.sin()]
    }
}

/// The spiral's matrix `A` of `y' = A y`, by rows.
const SPIRAL: [[f64; 2]; 2] = [[-0.5, -1.0], [1.0, -0.5]];

impl OdeSystem for Spiral {
    fn size(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], f: &mut [f64]) {
        for (fi, row) in f.iter_mut().zip(SPIRAL) {
            *fi = row[0] * y[0] + row[1] * y[1];
        }
    }
}

/// [`Spiral`] with its constant Jacobian `A` offered, so that a fresh Jacobian is the same
/// matrix as a stale one.
#[derive(Clone, Debug, Default)]
pub struct SpiralWithJacobian;

impl OdeSystem for SpiralWithJacobian {
    fn size(&self) -> usize {
        2
    }
    fn rhs(&mut self, t: f64, y: &[f64], f: &mut [f64]) {
        Spiral.rhs(t, y, f);
    }
    fn has_jacobian(&self) -> bool {
        true
    }
    fn jacobian(&mut self, _t: f64, _y: &[f64], j: &mut DMatrix<f64>) {
        for (i, row) in SPIRAL.iter().enumerate() {
            for (k, &a) in row.iter().enumerate() {
                j[(i, k)] = a;
            }
        }
    }
}

/// A smooth nonlinear scalar problem `y' = -2 t y^2` with solution `y = 1 / (1 + t^2)`.
#[derive(Clone, Debug, Default)]
pub struct Logistic;

impl Logistic {
    /// The exact solution at `t`.
    pub fn exact(t: f64) -> Vec<f64> {
        vec![1.0 / (1.0 + t * t)]
    }
}

impl OdeSystem for Logistic {
    fn size(&self) -> usize {
        1
    }
    fn rhs(&mut self, t: f64, y: &[f64], f: &mut [f64]) {
        f[0] = -2.0 * t * y[0] * y[0];
    }
}

/// The Prothero-Robinson equation `y' = lambda (y - g(t)) + g'(t)` with `g = sin t`; the
/// solution from `y(0) = g(0) + d` is `g(t) + d e^(lambda t)`.
#[derive(Clone, Debug)]
pub struct ProtheroRobinson {
    /// The stiffness `lambda` (negative).
    pub lambda: f64,
}

impl ProtheroRobinson {
    /// The exact solution at `t` from the initial perturbation `d`.
    pub fn exact(&self, t: f64, d: f64) -> f64 {
        t.sin() + d * (self.lambda * t).exp()
    }
}

impl OdeSystem for ProtheroRobinson {
    fn size(&self) -> usize {
        1
    }
    fn rhs(&mut self, t: f64, y: &[f64], f: &mut [f64]) {
        f[0] = self.lambda * (y[0] - t.sin()) + t.cos();
    }
    fn has_jacobian(&self) -> bool {
        true
    }
    fn jacobian(&mut self, _t: f64, _y: &[f64], j: &mut DMatrix<f64>) {
        j[(0, 0)] = self.lambda;
    }
}

/// The slowly forced stiff oscillator `x'' + 2 zeta w x' + w^2 x = w^2 sin t` as a first-order
/// system in `(x, x')`, a model of the high-frequency structural modes of a beam.
#[derive(Clone, Debug)]
pub struct StiffOscillator {
    /// Natural frequency `w`.
    pub w: f64,
    /// Damping ratio `zeta`.
    pub zeta: f64,
}

impl StiffOscillator {
    /// The forced response `x = a sin t + b cos t` (no free vibration): `(a, b)`.
    fn ab(&self) -> (f64, f64) {
        let w2 = self.w * self.w;
        let dr = w2 - 1.0;
        let di = 2.0 * self.zeta * self.w;
        let d2 = dr * dr + di * di;
        (w2 * dr / d2, -w2 * di / d2)
    }

    /// The initial state on the forced response, so that the fast mode is not excited.
    pub fn y0(&self) -> Vec<f64> {
        let (a, b) = self.ab();
        vec![b, a]
    }

    /// The exact solution from [`y0`](Self::y0).
    pub fn exact(&self, t: f64) -> Vec<f64> {
        let (a, b) = self.ab();
        vec![a * t.sin() + b * t.cos(), a * t.cos() - b * t.sin()]
    }
}

impl OdeSystem for StiffOscillator {
    fn size(&self) -> usize {
        2
    }
    fn rhs(&mut self, t: f64, y: &[f64], f: &mut [f64]) {
        let w2 = self.w * self.w;
        f[0] = y[1];
        f[1] = -w2 * y[0] - 2.0 * self.zeta * self.w * y[1] + w2 * t.sin();
    }
    fn has_jacobian(&self) -> bool {
        true
    }
    fn jacobian(&mut self, _t: f64, _y: &[f64], j: &mut DMatrix<f64>) {
        j[(0, 0)] = 0.0;
        j[(0, 1)] = 1.0;
        j[(1, 0)] = -self.w * self.w;
        j[(1, 1)] = -2.0 * self.zeta * self.w;
    }
}

/// The heat equation `u_t = u_xx` on `(0, 1)` with `u = 0` at both ends, discretized by central
/// differences on `n` interior nodes `x_i = i / (n + 1)`, from
/// `u(0, x) = sin(pi x) + 0.5 sin(3 pi x)`: a stiff
/// system with a real spectrum, `lambda_j = -4 (n + 1)^2 sin^2(j pi / (2 (n + 1)))`, the
/// largest about `-4 (n + 1)^2`. The Jacobian is analytic and tridiagonal (declared as a
/// pattern, no second-order structure).
#[derive(Clone, Debug)]
pub struct Heat {
    n: usize,
    pattern: Vec<(usize, usize)>,
}

impl Heat {
    /// The discretization on `n` interior nodes.
    pub fn new(n: usize) -> Self {
        let mut pattern = Vec::with_capacity(3 * n);
        for i in 0..n {
            for j in i.saturating_sub(1)..(i + 2).min(n) {
                pattern.push((i, j));
            }
        }
        Heat { n, pattern }
    }

    /// The initial state `sin(pi x_i) + 0.5 sin(3 pi x_i)`.
    pub fn y0(&self) -> Vec<f64> {
        let dx = 1.0 / (self.n + 1) as f64;
        (1..=self.n)
            .map(|i| {
                let x = i as f64 * dx;
                (PI * x).sin() + 0.5 * (3.0 * PI * x).sin()
            })
            .collect()
    }

    /// The exact solution of the semi-discrete system at `t`: the initial state is the sum of
    /// the eigenvectors `v_j(x_i) = sin(j pi x_i)` for `j = 1` and `0.5` times that for `j = 3`,
    /// each decaying as `exp(lambda_j t)`.
    pub fn exact(&self, t: f64) -> Vec<f64> {
        let np1 = (self.n + 1) as f64;
        let decay = |j: f64| {
            let s = (0.5 * j * PI / np1).sin();
            (-4.0 * np1 * np1 * s * s * t).exp()
        };
        let (e1, e3) = (decay(1.0), 0.5 * decay(3.0));
        (1..=self.n)
            .map(|i| {
                let x = i as f64 / np1;
                e1 * (PI * x).sin() + e3 * (3.0 * PI * x).sin()
            })
            .collect()
    }
}

impl OdeSystem for Heat {
    fn size(&self) -> usize {
        self.n
    }
    fn rhs(&mut self, _t: f64, y: &[f64], f: &mut [f64]) {
        let n = self.n;
        let c = ((n + 1) * (n + 1)) as f64;
        for i in 0..n {
            let left = if i > 0 { y[i - 1] } else { 0.0 };
            let right = if i + 1 < n { y[i + 1] } else { 0.0 };
            f[i] = c * (left - 2.0 * y[i] + right);
        }
    }
    fn has_jacobian(&self) -> bool {
        true
    }
    fn jacobian(&mut self, _t: f64, _y: &[f64], j: &mut DMatrix<f64>) {
        let c = ((self.n + 1) * (self.n + 1)) as f64;
        for &(r, col) in &self.pattern {
            j[(r, col)] = if r == col { -2.0 * c } else { c };
        }
    }
    fn jacobian_pattern(&self) -> Option<&[(usize, usize)]> {
        Some(&self.pattern)
    }
}

/// [`Spiral`] written with a constant non-identity mass matrix: `M y' = M A y` with
/// `M = [[2, 1], [1, 3]]`.
#[derive(Clone, Debug, Default)]
pub struct ConstantMassSpiral;

const CM: [[f64; 2]; 2] = [[2.0, 1.0], [1.0, 3.0]];

impl OdeSystem for ConstantMassSpiral {
    fn size(&self) -> usize {
        2
    }
    fn mass_kind(&self) -> MassKind {
        MassKind::Constant
    }
    fn mass(&mut self, _t: f64, _y: &[f64], m: &mut DMatrix<f64>) {
        for i in 0..2 {
            for j in 0..2 {
                m[(i, j)] = CM[i][j];
            }
        }
    }
    fn rhs(&mut self, _t: f64, y: &[f64], f: &mut [f64]) {
        let g = [-0.5 * y[0] - y[1], y[0] - 0.5 * y[1]];
        for i in 0..2 {
            f[i] = CM[i][0] * g[0] + CM[i][1] * g[1];
        }
    }
}

/// [`Spiral`] written with the state-dependent mass matrix `M(y) = I + y y^T / 2`:
/// `M(y) y' = M(y) A y`.
#[derive(Clone, Debug, Default)]
pub struct StateMassSpiral;

impl OdeSystem for StateMassSpiral {
    fn size(&self) -> usize {
        2
    }
    fn mass_kind(&self) -> MassKind {
        MassKind::StateDependent
    }
    fn mass(&mut self, _t: f64, y: &[f64], m: &mut DMatrix<f64>) {
        for i in 0..2 {
            for j in 0..2 {
                m[(i, j)] = (i == j) as u8 as f64 + 0.5 * y[i] * y[j];
            }
        }
    }
    fn rhs(&mut self, _t: f64, y: &[f64], f: &mut [f64]) {
        let g = [-0.5 * y[0] - y[1], y[0] - 0.5 * y[1]];
        let yg = y[0] * g[0] + y[1] * g[1];
        for i in 0..2 {
            f[i] = g[i] + 0.5 * y[i] * yg;
        }
    }
}

/// A problem whose right-hand side turns NaN from `t = 1` on (for error handling tests).
#[derive(Clone, Debug, Default)]
pub struct NanAfterOne;

impl OdeSystem for NanAfterOne {
    fn size(&self) -> usize {
        1
    }
    fn rhs(&mut self, t: f64, y: &[f64], f: &mut [f64]) {
        f[0] = if t >= 1.0 { f64::NAN } else { -y[0] };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The digits of the reference itself are the cap, of a relative error of 1e-5 in one
    /// component five, and of a state with a NaN none (they were the cap: `f64::min` passed
    /// over the NaN).
    #[test]
    fn digits_of_exact_perturbed_and_undefined_states() {
        let (_, reference) = stiff_test_set(true).swap_remove(0);
        assert_eq!(reference.scd(&reference.y_ref), 16.0);
        let mut y = reference.y_ref.clone();
        y[0] *= 1.0 + 1e-5;
        assert!(
            (reference.scd(&y) - 5.0).abs() < 1e-9,
            "{}",
            reference.scd(&y)
        );
        y[0] = f64::NAN;
        assert_eq!(reference.scd(&y), f64::NEG_INFINITY);
    }
}
