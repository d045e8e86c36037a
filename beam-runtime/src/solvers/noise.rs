//! The rounding noise of a second-order system's accelerations, and the floor it sets under
//! the error weights of the velocities.
//!
//! A beam's accelerations are small differences of large elastic forces: the shear moments on
//! the rotation coordinates, divided by a small rotary inertia, change by a relative 1e-4 when
//! the state changes by one unit in the last place (16 elements, tip rotation: 1.2e-6 rad/s^2
//! on 5.9e-3). Every evaluation of the right-hand side carries that noise, so a step of size
//! `h` puts about `h` times it into each velocity, whatever the method. An error test that asks
//! the velocity of such a coordinate for less than that can only be passed by shrinking `h`
//! until the noise fits the tolerance: the integration crawls (16 elements, TR-BDF2 at rtol
//! 1e-6: steps near 3e-5 s over seconds of simulated time), although the noise adds up
//! incoherently and harms nothing. The floor raises the weight of velocity `i` to
//! `NOISE_MARGIN h a_i / rtol`, where `a = |M_q^-1 eps (|J| |y|)|` estimates the noise from the
//! Jacobian (the rounding of `Q = sum_j J_ij y_j`). The margin of 100 covers two factors: the
//! estimate lies 2 to 9 times below the noise measured on the generated beam's accelerations
//! under random one-ulp perturbations of the state, and the error estimates amplify white
//! noise (backward differences of order `k + 1`, TR-BDF2's three-stage combination). Margins
//! of 10 and 30 left TR-BDF2 at rtol 1e-6 on 16 elements with 21,655 and 20,232 steps, and
//! the NDF at rtol 1e-8 crawling; 100 gives 18,772 and 33,517 steps, the counts the looser
//! tolerances extrapolate to. Where the tolerance asks for more than the noise it changes
//! nothing.
//!
//! The figures above were measured when the generated forces were expanded in absolute nodal
//! coordinates. Since the element forces are written in element-relative variables, their
//! rounding no longer grows with the mesh (`tests/force_rounding.rs`), and a system may report
//! the magnitudes its right-hand side rounds against (`OdeSystem::rounding_scale`; the beam
//! assemblies give the differences to the neighbouring nodes and the rotations relative to the
//! chords): the estimate is then `eps (|J| s)` with that scale `s` instead of `|y|`. On the
//! 16-element scene (`t` in `[0, 7.5]`) TR-BDF2 at rtol 1e-6 then takes 10,986 steps with the
//! floor, while at rtol 1e-8 the floor still keeps it from crawling into a 100,000-step cap:
//! 57,997 steps (`cargo test --release --test rounding_floor -- --nocapture`; the test profile
//! gives the same counts).
//!
//! A second-order system whose mass is the identity (`M_q = I`, as the geometrically exact
//! reference of `flexbeam_testkit::reissner`) has the same noise and gets the same floor. It
//! did not before, and there Radau IIA at rtol 1e-9 paid for it: the reference's stubby beam
//! with 128 segments took 1,955 steps or, under a change of rtol by 1e-15 of itself, 1,790 and
//! 2,233, with about a thousand Newton failures once its increments stopped shrinking at the
//! noise; with the floor it takes 837, whatever the rounding, and 843 to 845 with 198 Jacobians
//! instead of 259 with Radau IIA also accepting increments within ten times the noise (see the
//! `radau5` module). The floor costs
//! that reference some accuracy within the tolerance: on the benchmark with 32 segments at
//! rtol 1e-9 its peak differs from the run at 1e-10 by 3.3e-9 m (6 rtol of the peak) instead
//! of 5.8e-10 (the example below at commit 7450dc7; see
//! `flexbeam_testkit`'s `an_identity_mass_gets_the_rounding_floor`, and `cargo run --release
//! --example reissner_benchmark` prints the runs).

use super::jacobian::Jacobian;
use super::mass::Mass;
use super::problem::Problem;
use crate::system::{MassKind, OdeSystem};

/// The floor's factor over the estimated noise (see the module documentation).
const NOISE_MARGIN: f64 = 100.0;

/// A Newton increment within this factor of the estimated rounding noise of the increment counts
/// as converged (the trapezoidal rule and TR-BDF2 once it stopped shrinking, Radau IIA from the
/// second increment where the weights are floored): the estimate lies 2 to 9 times below the
/// noise measured on the generated beam, and under the floor, `NOISE_MARGIN` times above the
/// noise, such an increment is a tenth of the error test's tolerance at most.
pub(crate) const STAGNATION_MARGIN: f64 = 10.0;

/// Estimated rounding noise of the accelerations of a second-order system.
pub(crate) struct AccelNoise {
    /// Coordinates (0: no second-order structure).
    m: usize,
    /// Whether the weights are floored (otherwise the estimate only serves
    /// [`increment_norm`](Self::increment_norm)).
    floor: bool,
    /// Noise of each acceleration.
    a: Vec<f64>,
    buf: Vec<f64>,
    /// The system's rounding scale of the state (`OdeSystem::rounding_scale`).
    scale: Vec<f64>,
}

impl AccelNoise {
    /// The estimate for a system whose mass has the `diag(I, M_q)` structure, or is the
    /// identity with second-order structure (`M_q = I`); none otherwise. Floors the weights when
    /// `floor` is set.
    pub(crate) fn new<S: OdeSystem>(sys: &S, mass: &Mass, floor: bool) -> Self {
        let m = mass
            .coordinates()
            .or_else(|| {
                let c = sys.second_order()?.coordinates;
                (mass.kind == MassKind::Identity && 2 * c == sys.size()).then_some(c)
            })
            .unwrap_or(0);
        AccelNoise {
            m,
            floor,
            a: vec![0.0; m],
            buf: vec![0.0; 2 * m],
            scale: vec![0.0; 2 * m],
        }
    }

    /// Re-estimates the noise from the Jacobian `jac` at the state `y` (over its structural
    /// non-zeros when the system lists them).
    pub(crate) fn update<S: OdeSystem>(
        &mut self,
        p: &Problem<'_, S>,
        jac: &Jacobian,
        y: &[f64],
        mass: &Mass,
    ) {
        let m = self.m;
        if m == 0 {
            return;
        }
        let pattern = p.analytic_pattern();
        // The magnitudes the right-hand side rounds against: the system's, or the state.
        let y: &[f64] = if p.sys.rounding_scale(y, &mut self.scale) {
            &self.scale
        } else {
            y
        };
        let b = &mut self.buf;
        b.iter_mut().for_each(|v| *v = 0.0);
        let jac = match jac {
            Jacobian::Dense(d) => d,
            Jacobian::Bands { m, jq, jv } => {
                Jacobian::bands_abs_rows(*m, jq, jv, y, b);
                return self.finish(mass);
            }
        };
        match pattern {
            Some(pt) => {
                for &(i, j) in pt {
                    if i >= m {
                        b[i] += (jac[(i, j)] * y[j]).abs();
                    }
                }
            }
            None => {
                for (j, col) in jac.column_iter().enumerate() {
                    let yj = y[j].abs();
                    for i in m..2 * m {
                        b[i] += col[i].abs() * yj;
                    }
                }
            }
        }
        self.finish(mass);
    }

    /// Scales the row sums in `buf` by the rounding unit and maps them through `M^-1`.
    fn finish(&mut self, mass: &Mass) {
        let m = self.m;
        let b = &mut self.buf;
        b.iter_mut().for_each(|v| *v *= f64::EPSILON);
        mass.solve_uncounted(b);
        for (a, v) in self.a.iter_mut().zip(&b[m..]) {
            *a = v.abs();
        }
    }

    /// Raises the weights of the velocities (`wt[m..2m]`) to the noise a step of size `h`
    /// puts into them, for the tolerance `rtol`.
    pub(crate) fn floor_weights(&self, wt: &mut [f64], h: f64, rtol: f64) {
        self.each_floor(wt, h, rtol, |w, floor| *w = w.max(floor));
    }

    /// [`floor_weights`](Self::floor_weights) for inverse weights.
    pub(crate) fn floor_inverse_weights(&self, invwt: &mut [f64], h: f64, rtol: f64) {
        self.each_floor(invwt, h, rtol, |w, floor| {
            if floor * *w > 1.0 {
                *w = 1.0 / floor;
            }
        });
    }

    /// Whether the velocities' weights are floored: a second-order system, with the floor on.
    pub(crate) fn floors(&self) -> bool {
        self.m > 0 && self.floor
    }

    /// The rounding noise a step of size `h` puts into the scaled derivatives `z = h y'` of the
    /// velocities, `max_i h a_i / max(wt_i, |y_i|)` in the norm of a Newton increment (zero
    /// without second-order structure).
    pub(crate) fn increment_norm(&self, h: f64, wt: &[f64], y: &[f64]) -> f64 {
        let m = self.m;
        self.largest_over_velocities(h, |i| wt[m + i].max(y[m + i].abs()))
    }

    /// The rounding noise a step of size `h` puts into the velocities, in units of the absolute
    /// scales `scal` (`RADAU5`'s), largest over the velocities (zero without second-order
    /// structure).
    pub(crate) fn increment_in_scales(&self, h: f64, scal: &[f64]) -> f64 {
        let m = self.m;
        self.largest_over_velocities(h, |i| scal[m + i])
    }

    /// `max_i h a_i / scale(i)` over the velocities `i` (zero without second-order structure).
    fn largest_over_velocities(&self, h: f64, scale: impl Fn(usize) -> f64) -> f64 {
        self.a
            .iter()
            .enumerate()
            .fold(0.0, |r: f64, (i, a)| r.max(h.abs() * a / scale(i)))
    }

    /// Calls `apply(weight, floor)` for each velocity's entry of `v`.
    fn each_floor(&self, v: &mut [f64], h: f64, rtol: f64, apply: impl Fn(&mut f64, f64)) {
        let m = self.m;
        if !self.floors() {
            return;
        }
        let c = NOISE_MARGIN * h.abs() / rtol;
        for (w, a) in v[m..2 * m].iter_mut().zip(&self.a) {
            apply(w, c * a);
        }
    }
}
