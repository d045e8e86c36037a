//! Agreement of two systems that should be the same function (a generated kernel and the
//! numeric formalism's, say) and of an analytic Jacobian with differences of its right-hand
//! side, at deterministic random states.

use beam_runtime::OdeSystem;
use nalgebra::DMatrix;

use crate::jacobian::{check_jacobian, StateLayout};
use crate::numbers::{random_state, Lcg};

/// The largest absolute entry of `v`.
pub fn inf(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |a, x| a.max(x.abs()))
}

/// The largest difference of `a` and `b` relative to the largest entry of `b`.
pub fn rel(a: &[f64], b: &[f64]) -> f64 {
    let d: Vec<f64> = a.iter().zip(b).map(|(x, y)| x - y).collect();
    inf(&d) / inf(b)
}

/// Mass and right-hand side of `a` against `b` at random states and times 0, 3 and 16 s: the
/// worst differences relative to the largest entry of `b`'s, `(mass, rhs)`.
pub fn agree<A: OdeSystem, B: OdeSystem>(a: &mut A, b: &mut B, layout: StateLayout) -> (f64, f64) {
    let m = b.size();
    assert_eq!(a.size(), m);
    let mut rng = Lcg(0x10ad ^ m as u64);
    let (mut wm, mut wf) = (0.0f64, 0.0f64);
    for &t in &[0.0, 3.0, 16.0] {
        for _ in 0..3 {
            let y = random_state(layout, m, &mut rng);
            let (mut ma, mut mb) = (DMatrix::zeros(m, m), DMatrix::zeros(m, m));
            a.mass(t, &y, &mut ma);
            b.mass(t, &y, &mut mb);
            wm = wm.max((&ma - &mb).amax() / mb.amax());
            let (mut fa, mut fb) = (vec![0.0; m], vec![0.0; m]);
            a.rhs(t, &y, &mut fa);
            b.rhs(t, &y, &mut fb);
            wf = wf.max(rel(&fa, &fb));
        }
    }
    (wm, wf)
}

/// The analytic Jacobian of `sys` against differences of its right-hand side
/// ([`check_jacobian`]) at random states and times 0.5, 7 and 16 s, over the system's own
/// pattern: the worst relative error.
pub fn jacobian_error<S: OdeSystem>(sys: &mut S, layout: StateLayout) -> f64 {
    let pattern = sys
        .jacobian_pattern()
        .expect("a system with an analytic Jacobian has a pattern")
        .to_vec();
    let m = sys.size();
    let mut rng = Lcg(0x1ac ^ m as u64);
    let mut worst = 0.0f64;
    for &t in &[0.5, 7.0, 16.0] {
        let y = random_state(layout, m, &mut rng);
        worst = worst.max(check_jacobian(sys, layout, t, &y, &pattern));
    }
    worst
}
