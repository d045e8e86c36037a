//! Tip body, gravity, tip loads and static equilibrium (FORMULATION.md §4, "Tip body, gravity
//! and tip loads", "Static equilibrium"): terms the run-time assemblies add to any kernel.
//!
//! Independent checks, against closed forms and hand computations:
//!
//! - Tip mass: the first two bending frequencies of a non-rotating Euler-Bernoulli cantilever
//!   with a tip mass of 0.5 and 2 times the beam's, 16 elements, against the roots of the
//!   frequency equation `1 + cos b cosh b + r b (cos b sinh b - sin b cosh b) = 0` found by
//!   bisection here, to 1e-7 and 1e-5 relative (measured: 2.6e-8 and 2.2e-6 at ratio 0.5,
//!   1.2e-8 and 2.2e-6 at 2, the cubic elements' discretisation error; the section's rotary inertia, which
//!   the closed form leaves out, is made negligible with a slender section).
//! - Gravity: the static sag of a horizontal cantilever under its own weight against
//!   `rho A g L^4 / (8 E I)` (plus `rho A g L^2 / (2 kappa G A)` with shear), for models 1, 3
//!   and 4, with `g` small enough that the nonlinearity is below 1e-9; the root shear and
//!   moment balance the weight exactly.
//! - A spinning tip mass on a stiff beam: the root's axial force is `-(m w^2 (L + u) +
//!   rho A w^2 L^2 / 2)` (the inboard part pulls the outboard one towards the hub; 1.7e-8
//!   measured: the beam's own elongation, left out); a motor holding a horizontal arm with a
//!   tip mass against gravity needs
//!   `g (rho A L^2 / 2 + m L)`; a static tip load is met by `-P` and `-P L` at the root.
//! - Static equilibrium of a free hub: an arm released at -1 rad under gravity without torque
//!   hangs straight down, stretched by `(rho A g L^2 / 2 + m g L) / (E A)`; on a torsion spring
//!   `-k theta` it settles where `k theta + g cos(theta) (rho A L^2 / 2 + m L) = 0` (the rigid
//!   arm, found by bisection here; the stiff arm's sag is a few 1e-8 of the moment).
//! - Point masses: one at `L` is the tip body `TipBody::point_mass` to rounding (mass,
//!   right-hand side, Jacobian, prescribed and free hub; 1.5e-16 measured); a mass equal to the
//!   beam's at mid-span and at 0.3 L (inside an element) gives the first frequency of the exact
//!   frequency equation (Krylov functions across the mass's shear jump, bisection here) to
//!   1.5e-8 and 1.6e-7 on 16 elements; under gravity the sag is `w L^4 / 8 EI +
//!   P a^2 (3 L - a) / 6 EI` (nodally exact) and the sections inboard of the mass carry it.
//! - Tip loads in three frames: a follower end load normal to the tip section against its
//!   elastica (`theta'' = -alpha cos(theta - theta_tip)`, shot here with RK4; its small-load
//!   limit the linear `alpha / 2`, `alpha / 3`): model 4 in the chord frame, 16 elements, is
//!   within 1.2e-3 up to `P L^2 / E I = 2` (8e-5 at 0.5), model 3 in the floating frame is
//!   off by 2 % at 0.5 and 33 % at 2 (in the tip rotation), model 4 in the floating frame
//!   finds no equilibrium from 1 on; under a dead end load model 3's deflection stays the
//!   linear `P L^3 / 3 E I`; a load fixed in the inertial frame turns with `-theta` in the
//!   floating frame, and a free arm hangs along it stretched by `P L / E A`; every frame's
//!   analytic Jacobian against differences, prescribed and free hub.
//! - An end moment rolls a cantilever into an arc of radius `E I / M`, up to a full circle:
//!   chord-frame model 4 through the chord angles' branch cut at half a turn, converging at
//!   second order (2.9 % high in the tip rotation at a full turn on 16 elements).
//! - Distributed loads: a uniform, a rising and a falling load per unit length with an axial
//!   part, against the closed-form tip sags `q L^4 / 8 EI`, `11 q L^4 / 120 EI`, `q L^4 / 30 EI`,
//!   the stretch `n L^2 / 2 EA` and the outboard load through every section (nodally exact:
//!   1e-15 measured); the energy balance of a spin-up under a load varying in time and along
//!   the span and a follower tip load closes with their work (the trapezoidal rule's error).
//! - Energy: a free-hub arm with a tip body and point masses falling under gravity conserves kinetic plus strain
//!   plus gravity's potential energy; along a spin-up with a tip body and point masses under
//!   gravity the drive's
//!   work equals the energy gained; at a constant rate with a tip body the Jacobi integral
//!   `1/2 q'^T M q' + U - 1/2 w^2 m_tt` stays constant (1.5e-8 of the strain energy measured).
//!
//! And agreement: generated kernels against the numeric formalism's with every new term (mass,
//! right-hand side, root loads, drive torque, energies, static equilibrium), and the analytic
//! Jacobians against finite differences.

use flexbeam::assembly::Equilibrium;
use flexbeam::numeric::free::{FreeHub, NumericFreeBeam};
use flexbeam::numeric::modal::{bending_and_axial, generalized_modes};
use flexbeam::numeric::{NumericBeam, NumericConfig, GEOMETRIC_ORDER_FULL};
use flexbeam::prelude::*;
use flexbeam::BandMatrix;
use flexbeam_testkit::agreement::{agree, inf, jacobian_error, rel};
use flexbeam_testkit::jacobian::StateLayout;
use flexbeam_testkit::loaded::sag_under_gravity;
use flexbeam_testkit::numbers::{bisect, random_state, simpson, Lcg};
use nalgebra::DMatrix;

fn no_torque(_t: f64, _y: &[f64]) -> f64 {
    0.0
}

beam_system! {
    struct Spin {
        elements: 3,
    }
    struct Arm {
        elements: 3,
        rotation: free(hub_inertia = 0.5, torque = no_torque),
    }
    struct Slewing {
        elements: 4,
        rotation: free(hub_inertia = 2.0, torque = no_torque),
    }
    struct Steady {
        elements: 3,
        rotation: constant(6.0),
    }
}

/// A tip body with every term: mass, rotary inertia and offset.
const BODY: TipBody = TipBody {
    mass: 0.7,
    rotary_inertia: 0.05,
    offset: 0.2,
};

/// Gravity at an angle to the inertial axes, so that both components enter.
fn gravity() -> Gravity {
    Gravity::from_angle(9.81, -1.1)
}

/// A tip load with a time law.
fn tip_load() -> TipLoad {
    TipLoad::constant(5.0, -3.0, 2.0).with_law(|t| (0.7 * t).cos())
}

/// Two point masses: one inside the clamped element 0, one inside element 1 (of 3 on 10 m).
fn point_masses() -> Vec<PointMass> {
    vec![PointMass::new(0.4, 2.0), PointMass::new(0.25, 6.0)]
}

/// A distributed load varying along the span and in time.
fn distributed() -> DistributedLoad {
    DistributedLoad::new(|t, x| [0.3 * (0.5 * t).cos(), 1.5 - 0.2 * x + 0.1 * (t * x).sin()])
}

/// Sets the tip body, the point masses, the distributed load, gravity and the tip load on an
/// assembly (prescribed or free).
macro_rules! attach {
    ($assembly:expr) => {{
        let a = $assembly;
        a.set_tip_body(BODY).unwrap();
        a.set_point_masses(point_masses()).unwrap();
        a.set_distributed_load(Some(distributed())).unwrap();
        a.set_gravity(gravity()).unwrap();
        a.set_tip_load(Some(tip_load())).unwrap();
    }};
}

/// The band form of the Jacobian and the mass (`jacobian_bands`, `mass_band`, which the
/// integrators use from 11 elements on) against the dense one at a random state: the largest
/// difference relative to the largest entry.
fn band_error<S: OdeSystem>(sys: &mut S, layout: StateLayout) -> f64 {
    let m = sys.size();
    let o = m / 2;
    let (kl, ku) = sys.band_widths().unwrap();
    let border = sys.band_border();
    let (mut jq, mut jv, mut mb) = (
        BandMatrix::bordered(o, border, kl, ku),
        BandMatrix::bordered(o, border, kl, ku),
        BandMatrix::bordered(o, border, kl, ku),
    );
    let y = random_state(layout, m, &mut Lcg(0xba4d));
    let t = 3.0;
    sys.jacobian_bands(t, &y, &mut jq, &mut jv);
    sys.mass_band(t, &y, &mut mb);
    let (mut jac, mut mass) = (DMatrix::zeros(m, m), DMatrix::zeros(m, m));
    sys.jacobian(t, &y, &mut jac);
    sys.mass(t, &y, &mut mass);
    let mut worst = 0.0f64;
    for i in 0..o {
        for j in 0..o {
            let pairs = [
                (jq.get(i, j), jac[(o + i, j)], jac.amax()),
                (jv.get(i, j), jac[(o + i, o + j)], jac.amax()),
                (mb.get(i, j), mass[(o + i, o + j)], mass.amax()),
            ];
            for (band, dense, scale) in pairs {
                worst = worst.max((band - dense).abs() / scale);
            }
        }
    }
    worst
}

/// The generated prescribed scene and its numeric counterpart, with every attachment.
fn prescribed_pair() -> (Spin, NumericBeam) {
    let mut spin = Spin::default();
    attach!(spin.assembly_mut());
    let mut num = NumericBeam::new(NumericConfig {
        elements: 3,
        ..NumericConfig::default()
    })
    .unwrap();
    attach!(num.assembly_mut());
    (spin, num)
}

#[test]
fn generated_and_numeric_prescribed_beams_agree_with_every_attachment() {
    let (mut spin, mut num) = prescribed_pair();
    let (wm, wf) = agree(&mut spin, &mut num, StateLayout::Prescribed);
    println!("prescribed: mass {wm:.1e}, rhs {wf:.1e}");
    assert!(wm < 1e-12 && wf < 1e-10, "{wm:e} {wf:e}");
    let wj = jacobian_error(&mut spin, StateLayout::Prescribed);
    let wb = band_error(&mut spin, StateLayout::Prescribed);
    println!("prescribed: Jacobian against differences {wj:.1e}, band against dense {wb:.1e}");
    assert!(wj < 1e-7 && wb < 1e-15, "{wj:e} {wb:e}");
    // Outputs at a state along the spin-up (alpha and w both non-zero).
    let mut rng = Lcg(7);
    let y = random_state(StateLayout::Prescribed, 18, &mut rng);
    let t = 4.0;
    let (ga, na) = (spin.assembly(), num.assembly());
    let (rg, rn) = (ga.root_loads(t, &y).unwrap(), na.root_loads(t, &y).unwrap());
    let r = |l: &flexbeam::assembly::RootLoads| [l.axial, l.shear, l.moment];
    assert!(rel(&r(&rg), &r(&rn)) < 1e-10, "{rg:?} {rn:?}");
    let (tg, tn) = (
        ga.drive_torque(t, &y).unwrap(),
        na.drive_torque(t, &y).unwrap(),
    );
    assert!((tg - tn).abs() < 1e-10 * tn.abs(), "{tg} {tn}");
    let (kg, kn) = (ga.kinetic_energy(t, &y), na.kinetic_energy(t, &y));
    assert!((kg - kn).abs() < 1e-12 * kn.abs(), "{kg} {kn}");
    let (vg, vn) = (
        ga.gravity_potential(t, &y[..9]),
        na.gravity_potential(t, &y[..9]),
    );
    assert!((vg - vn).abs() < 1e-12 * vn.abs(), "{vg} {vn}");
}

/// The generated free-hub scene and its numeric counterpart, with every attachment.
fn free_pair() -> (Arm, NumericFreeBeam) {
    let mut arm = Arm::default();
    attach!(arm.assembly_mut());
    let config = NumericConfig {
        elements: 3,
        ..NumericConfig::default()
    };
    let mut num = NumericFreeBeam::new(config, FreeHub::new(0.5, no_torque)).unwrap();
    attach!(num.assembly_mut());
    (arm, num)
}

/// Static options spinning at 3 rad/s, the frame at 0.4 rad, the loads at t = 1, four steps.
fn spinning_static() -> StaticOptions {
    StaticOptions {
        omega: 3.0,
        theta: 0.4,
        time: 1.0,
        load_steps: 4,
        ..StaticOptions::default()
    }
}

/// The static equilibria of the generated beam (analytic tangent) and of the numeric one
/// (difference tangent) with [`spinning_static`], and their largest relative difference.
fn static_pair(spin: &Spin, num: &NumericBeam) -> (Equilibrium, Equilibrium, f64) {
    let options = spinning_static();
    let a = spin.assembly().static_equilibrium(&options).unwrap();
    let b = num.assembly().static_equilibrium(&options).unwrap();
    let e = rel(&a.q, &b.q);
    (a, b, e)
}

#[test]
fn generated_and_numeric_free_hubs_agree_with_every_attachment() {
    let (mut arm, mut num) = free_pair();
    let (wm, wf) = agree(&mut arm, &mut num, StateLayout::FreeHub);
    println!("free hub: mass {wm:.1e}, rhs {wf:.1e}");
    assert!(wm < 1e-12 && wf < 1e-10, "{wm:e} {wf:e}");
    let wj = jacobian_error(&mut arm, StateLayout::FreeHub);
    let wb = band_error(&mut arm, StateLayout::FreeHub);
    println!("free hub: Jacobian against differences {wj:.1e}, band against dense {wb:.1e}");
    assert!(wj < 1e-7 && wb < 1e-15, "{wj:e} {wb:e}");
    // The loads at a state where the hub accelerates: the generated kernel has no alpha terms
    // of its own, the numeric one has.
    let y = random_state(StateLayout::FreeHub, 20, &mut Lcg(11));
    let t = 0.3;
    let (ga, na) = (arm.assembly(), num.assembly());
    let (alpha, _) = na.accelerations(t, &y).unwrap();
    assert!(alpha.abs() > 1.0, "{alpha}");
    let (sg, sn) = (
        ga.section_loads(t, &y).unwrap(),
        na.section_loads(t, &y).unwrap(),
    );
    let flat = |s: &[flexbeam::assembly::SectionLoads]| -> Vec<f64> {
        s.iter()
            .flat_map(|l| [l.axial, l.shear, l.moment])
            .collect()
    };
    let e = rel(&flat(&sg), &flat(&sn));
    println!("free hub: section loads {e:.1e} at alpha = {alpha:.2}");
    assert!(e < 1e-10, "{sg:?} {sn:?}");
}

/// Mass-proportional damping acts on the tip body as on the beam: the tip section passes the
/// body its inertia and its damping, `M_b(psi) q''_tip - m d psi'^2 (cos psi, sin psi, 0) +
/// a M_b(0) q'_tip` (non-rotating frame, no gravity, a deformed and moving state), with `M_b`
/// the body's mass matrix on the tip node's `(u, v, psi)`, whose lever turns with the tip
/// (`m d (-sin psi, cos psi)` between `psi` and `u`, `v`), the lever's centripetal
/// acceleration, and Rayleigh's `a M` at the undeformed tip.
#[test]
fn the_tip_section_passes_the_tip_body_its_inertia_and_its_damping() {
    let a_coef = 0.3;
    let mut beam = NumericBeam::new(NumericConfig {
        elements: 3,
        rotation: constant(0.0),
        damping: flexbeam::Damping::Rayleigh { a: a_coef, b: 0.0 },
        ..NumericConfig::default()
    })
    .unwrap();
    beam.assembly_mut().set_tip_body(BODY).unwrap();
    let n = beam.size();
    // Deformed (so that the accelerations are not just -a q') and moving.
    let y: Vec<f64> = (0..n)
        .map(|i| {
            let x = i as f64;
            if i < n / 2 {
                1e-3 * x.cos()
            } else {
                0.1 * x.sin()
            }
        })
        .collect();
    let (mut m, mut f) = (DMatrix::zeros(n, n), vec![0.0; n]);
    beam.mass(0.0, &y, &mut m);
    beam.rhs(0.0, &y, &mut f);
    let yd = m.lu().solve(&nalgebra::DVector::from_vec(f)).unwrap();
    let tip = *beam
        .assembly()
        .section_loads(0.0, &y)
        .unwrap()
        .last()
        .unwrap();
    let mb = BODY.mass_matrix();
    // The tip node's `q` and `q'` in `y`, its `q''` in `yd` (`n` the state size, even).
    let o = n - 3;
    let (psi, rate) = (y[n / 2 - 1], y[n - 1]);
    let (m, d) = (BODY.mass, BODY.offset);
    let mut turned = mb;
    (turned[0][2], turned[1][2]) = (-m * d * psi.sin(), m * d * psi.cos());
    (turned[2][0], turned[2][1]) = (turned[0][2], turned[1][2]);
    let centripetal = [psi.cos(), psi.sin(), 0.0].map(|c| -m * d * rate * rate * c);
    let passed: Vec<f64> = (0..3)
        .map(|i| {
            centripetal[i]
                + (0..3)
                    .map(|j| turned[i][j] * yd[o + j] + a_coef * mb[i][j] * y[o + j])
                    .sum::<f64>()
        })
        .collect();
    let got = [tip.axial, tip.shear, tip.moment];
    let scale = passed.iter().fold(0.0f64, |s, v| s.max(v.abs()));
    for (g, p) in got.iter().zip(&passed) {
        assert!((g - p).abs() < 1e-9 * scale, "{got:?} {passed:?}");
    }
}

/// A free hub's section loads are the equations of motion element by element, so at the free
/// tip of a beam without a tip body or load they vanish whatever the state: the hub's
/// angular acceleration, an unknown of the mass matrix, enters them through the Euler forces
/// `-alpha R_e(e)`, for the generated kernel (which has no alpha terms) and the numeric one.
#[test]
fn a_free_hubs_tip_section_carries_no_load() {
    let numeric = NumericFreeBeam::new(
        NumericConfig {
            elements: 4,
            ..NumericConfig::default()
        },
        FreeHub::new(2.0, no_torque),
    )
    .unwrap();
    let slewing = Slewing::default();
    let mut rng = Lcg(5);
    for _ in 0..4 {
        let y = random_state(StateLayout::FreeHub, 26, &mut rng);
        for (name, assembly_loads) in [
            ("generated", slewing.assembly().section_loads(0.2, &y)),
            ("numeric", numeric.assembly().section_loads(0.2, &y)),
        ] {
            let loads = assembly_loads.unwrap();
            let (root, tip) = (loads[0], loads[4]);
            let scale = root
                .axial
                .abs()
                .max(root.shear.abs())
                .max(root.moment.abs());
            let largest = tip.axial.abs().max(tip.shear.abs()).max(tip.moment.abs());
            assert!(largest < 1e-11 * scale, "{name}: tip {tip:?} root {root:?}");
        }
    }
}

/// A kernel generated for a constant rate has no angular acceleration terms: its assembly
/// takes another constant rate, and refuses a varying law instead of dropping the Euler forces.
#[test]
fn a_constant_rate_kernel_refuses_a_varying_law() {
    let mut steady = Steady::default();
    steady.assembly_mut().set_rotation(constant(3.0)).unwrap();
    assert_eq!(steady.assembly().rotation().at(1.0).omega, 3.0);
    let err = steady
        .assembly_mut()
        .set_rotation(Rotation::SpinUp { ws: 6.0, ts: 15.0 })
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("constant rate") && err.contains("spin_up"),
        "{err}"
    );
    let err = steady
        .set_rotation(Rotation::SpinUp { ws: 6.0, ts: 15.0 })
        .unwrap_err()
        .to_string();
    assert!(err.contains("constant rate"), "{err}");
}

/// The roots of the tip-mass cantilever's frequency equation in `(0, 12)`, by bisection.
fn frequency_roots(r: f64, count: usize) -> Vec<f64> {
    // The equation divided by cosh b, which keeps it of order one.
    let f = |b: f64| 1.0 / b.cosh() + b.cos() + r * b * (b.cos() * b.tanh() - b.sin());
    let mut roots = Vec::new();
    let step = 1e-3;
    let mut a = step;
    while roots.len() < count && a < 12.0 {
        let b = a + step;
        if f(a) * f(b) < 0.0 {
            roots.push(bisect(f, a, b));
        }
        a = b;
    }
    roots
}

/// A non-rotating linear Euler-Bernoulli cantilever of 16 elements with a slender section (the
/// element's rotary inertia rho I, which the closed forms leave out, then shifts the second
/// frequency by about 1e-7), and its frequency unit `sqrt(E I / (rho A L^4))`.
fn slender_cantilever() -> (NumericBeam, f64) {
    let params = BeamParams {
        second_moment: 2e-9,
        ..BeamParams::default()
    };
    let beam = NumericBeam::new(NumericConfig {
        elements: 16,
        shear: false,
        geometric_order: 0,
        rotation: constant(0.0),
        params,
        ..NumericConfig::default()
    })
    .unwrap();
    let p = params;
    let unit = (p.youngs_modulus * p.second_moment / (p.mass_per_length * p.length.powi(4))).sqrt();
    (beam, unit)
}

#[test]
fn a_tip_mass_lowers_the_bending_frequencies_as_the_closed_form_says() {
    let (mut beam, unit) = slender_cantilever();
    let p = *beam.params();
    let k = beam.tangent_stiffness(&[0.0; 48]);
    for ratio in [0.5, 2.0] {
        let tip = TipBody::point_mass(ratio * p.mass_per_length * p.length);
        beam.assembly_mut().set_tip_body(tip).unwrap();
        let modes = generalized_modes(&k, &beam.mass_matrix()).unwrap();
        let (bending, _) = bending_and_axial(&modes, 2);
        // The linearisation of every system carries the tip body too.
        let southwell = flexbeam::modal::ModalOptions {
            coriolis: false,
            damping: true,
        };
        let linear = beam.assembly().modes(0.0, southwell).unwrap();
        let linear: Vec<f64> = linear
            .iter()
            .filter(|m| m.axial_fraction < 0.5)
            .map(|m| m.frequency)
            .collect();
        for (a, b) in linear.iter().zip(&bending) {
            assert!((a - b).abs() <= 1e-9 * b, "{a} {b}");
        }
        let roots = frequency_roots(ratio, 2);
        // The cubic elements' discretisation error of each mode on 16 elements, with a margin
        // of about 4: the first is 2.6e-8 off, the second 2.2e-6.
        for ((w, b), bound) in bending.iter().zip(&roots).zip([1e-7, 1e-5]) {
            let exact = b * b * unit;
            let e = (w - exact).abs() / exact;
            println!("mass ratio {ratio}: b = {b:.6}, {w:.8} rad/s against {exact:.8}, {e:.1e}");
            assert!(e < bound, "{w} {exact}");
        }
    }
    // Without it the classical 1.8751, 4.6941 return.
    let r0 = frequency_roots(0.0, 2);
    assert!((r0[0] - 1.87510).abs() < 1e-5 && (r0[1] - 4.69409).abs() < 1e-5);
}

fn cantilever(shear: bool, order: u8) -> NumericBeam {
    NumericBeam::new(NumericConfig {
        elements: 8,
        shear,
        geometric_order: order,
        rotation: constant(0.0),
        ..NumericConfig::default()
    })
    .unwrap()
}

#[test]
fn a_cantilever_sags_under_its_own_weight_as_the_closed_form_says() {
    // Deflection 1e-6 m on a 10 m beam. The nonlinear terms grow like the slope squared, and
    // model 3's membrane locking multiplies them by about A l^2 / I = 3000 (2.4e-8 is measured
    // at g = 1e-3): at this load they are below 1e-11.
    let g = 1e-5;
    for (shear, order) in [
        (false, 0),
        (false, 2),
        (false, GEOMETRIC_ORDER_FULL),
        (true, 0),
    ] {
        let mut beam = cantilever(shear, order);
        beam.assembly_mut()
            .set_gravity(Gravity { x: 0.0, y: -g })
            .unwrap();
        let p = *beam.params();
        let eq = beam
            .assembly()
            .static_equilibrium(&StaticOptions::default())
            .unwrap();
        let w = p.mass_per_length * g;
        let ei = p.youngs_modulus * p.second_moment;
        let mut exact = w * p.length.powi(4) / (8.0 * ei);
        if shear {
            let g_mod = p.youngs_modulus / (2.0 * (1.0 + p.poisson_ratio));
            exact += w * p.length.powi(2) / (2.0 * p.shear_correction * g_mod * p.area);
        }
        let v = -eq.q[22];
        let e = (v - exact).abs() / exact;
        println!(
            "shear {shear}, order {order}: sag {v:.10e} m against {exact:.10e}, {e:.1e} ({} iterations)",
            eq.iterations
        );
        assert!(e < 1e-8, "{v} {exact}");
        // The clamp carries the weight: R_v = w L, R_psi = w L^2 / 2.
        let mut y = eq.q.clone();
        y.extend([0.0; 24]);
        let r = beam
            .assembly()
            .root_loads_with(0.0, &y, &[0.0; 24])
            .unwrap();
        let (shear_force, moment) = (w * p.length, w * p.length * p.length / 2.0);
        assert!((r.shear - shear_force).abs() < 1e-9 * shear_force, "{r:?}");
        assert!((r.moment - moment).abs() < 1e-9 * moment, "{r:?}");
        // Through every node the outboard part's weight: w (L - x) and w (L - x)^2 / 2.
        for s in beam
            .assembly()
            .section_loads_with(0.0, &y, &[0.0; 24])
            .unwrap()
        {
            let arm = p.hub_radius + p.length - s.x;
            assert!((s.shear - w * arm).abs() < 1e-9 * shear_force, "{s:?}");
            assert!(
                (s.moment - w * arm * arm / 2.0).abs() < 1e-9 * moment,
                "{s:?}"
            );
        }
    }
}

#[test]
fn a_spinning_tip_mass_pulls_the_root_with_its_centrifugal_force() {
    let (omega, m) = (3.0, 2.0);
    // A stiff beam: the elongation changes the beam's own centrifugal force by ~1e-8.
    let params = BeamParams {
        youngs_modulus: 7e13,
        ..BeamParams::default()
    };
    let mut beam = NumericBeam::new(NumericConfig {
        elements: 6,
        rotation: constant(omega),
        params,
        ..NumericConfig::default()
    })
    .unwrap();
    beam.assembly_mut()
        .set_tip_body(TipBody::point_mass(m))
        .unwrap();
    let options = StaticOptions {
        omega,
        ..StaticOptions::default()
    };
    let eq = beam.assembly().static_equilibrium(&options).unwrap();
    let mut y = eq.q.clone();
    y.extend([0.0; 18]);
    let r = beam.assembly().root_loads(0.0, &y).unwrap();
    let (l, rho_a) = (params.length, params.mass_per_length);
    let expected = -(m * omega * omega * (l + eq.q[15]) + rho_a * omega * omega * l * l / 2.0);
    let e = (r.axial - expected).abs() / expected.abs();
    println!(
        "root axial {:.9e} N against {expected:.9e}, {e:.1e}",
        r.axial
    );
    assert!(e < 1e-7, "{r:?} {expected}");
}

#[test]
fn holding_an_arm_against_gravity_takes_the_weights_moment() {
    let m = 3.0;
    let mut beam = cantilever(false, 0);
    beam.assembly_mut()
        .set_tip_body(TipBody::point_mass(m))
        .unwrap();
    beam.assembly_mut()
        .set_gravity(Gravity::from_angle(9.81, -std::f64::consts::FRAC_PI_2))
        .unwrap();
    let eq = beam
        .assembly()
        .static_equilibrium(&StaticOptions::default())
        .unwrap();
    let mut y = eq.q.clone();
    y.extend([0.0; 24]);
    let p = beam.params();
    let tau = beam.assembly().drive_torque(0.0, &y).unwrap();
    let expected = 9.81 * (p.mass_per_length * p.length * p.length / 2.0 + m * p.length);
    println!("holding torque {tau:.9e} N m against {expected:.9e}");
    assert!((tau - expected).abs() < 1e-9 * expected, "{tau} {expected}");
}

#[test]
fn a_static_tip_load_is_met_at_the_root_and_bends_the_beam() {
    // Small enough that model 3's nonlinearity, amplified by its membrane locking, is below
    // 1e-11 (1.0e-8 is measured at 1e-3 N).
    let pload = 1e-5;
    let mut spin = Spin::default();
    spin.assembly_mut()
        .set_tip_load(Some(TipLoad::constant(0.0, pload, 0.0)))
        .unwrap();
    let eq = spin
        .assembly()
        .static_equilibrium(&StaticOptions::default())
        .unwrap();
    let p = *spin.params();
    let g_mod = p.youngs_modulus / (2.0 * (1.0 + p.poisson_ratio));
    let exact = pload * p.length.powi(3) / (3.0 * p.youngs_modulus * p.second_moment)
        + pload * p.length / (p.shear_correction * g_mod * p.area);
    let e = (eq.q[7] - exact).abs() / exact;
    println!(
        "tip deflection {:.10e} m against {exact:.10e}, {e:.1e}",
        eq.q[7]
    );
    assert!(e < 1e-8, "{} {exact}", eq.q[7]);
    let mut y = eq.q.clone();
    y.extend([0.0; 9]);
    let r = spin.assembly().root_loads_with(0.0, &y, &[0.0; 9]).unwrap();
    assert!((r.shear + pload).abs() < 1e-9 * pload, "{r:?}");
    assert!(
        (r.moment + pload * p.length).abs() < 1e-9 * pload * p.length,
        "{r:?}"
    );
}

/// The loads of a static equilibrium are those of its options' rate, not of the rotation
/// law's at the options' time (the spin-up turns at 0.012 rad/s at t = 1, the equilibrium at
/// 3 rad/s): the clamp holds the centrifugal pull `rho A w^2 (r L + L^2 / 2)` (on the
/// undeformed radius, within the stretch `u / L`), and the free tip carries nothing.
#[test]
fn a_static_equilibriums_loads_are_those_of_its_rate() {
    let spin = Spin::default();
    let options = spinning_static();
    let eq = spin.assembly().static_equilibrium(&options).unwrap();
    let loads = spin
        .assembly()
        .static_section_loads(&eq.q, &options)
        .unwrap();
    let p = *spin.params();
    let (w, l) = (options.omega, p.length);
    let pull = p.mass_per_length * w * w * (p.hub_radius * l + l * l / 2.0);
    let stretch = eq.q[6] / l;
    let (root, tip) = (loads[0], loads[3]);
    println!(
        "static root axial {:.6e} N against {:.6e} N, stretch {stretch:.1e}",
        root.axial, -pull
    );
    assert!(
        (root.axial + pull).abs() < 2.0 * stretch * pull,
        "{root:?} {pull}"
    );
    assert!(
        root.shear.abs() < 1e-9 * pull && root.moment.abs() < 1e-9 * pull * l,
        "{root:?}"
    );
    let largest = tip.axial.abs().max(tip.shear.abs()).max(tip.moment.abs());
    assert!(largest < 1e-9 * pull, "{tip:?}");
    assert!(spin
        .assembly()
        .static_section_loads(&eq.q[1..], &options)
        .is_err());
}

#[test]
fn analytic_and_difference_tangents_find_the_same_equilibrium() {
    let (mut spin, num) = prescribed_pair();
    let (a, b, e) = static_pair(&spin, &num);
    let options = spinning_static();
    println!(
        "analytic tangent: {} iterations, {} steps, residual {:.1e}; differences: {} \
         iterations, residual {:.1e}; shapes differ by {e:.1e}",
        a.iterations, a.load_steps, a.residual, b.iterations, b.residual
    );
    assert!(e < 1e-9, "{e:e}");
    assert!(inf(&a.q) > 1e-3);
    // An iteration cap of one cannot converge a nonlinear problem: a typed error.
    let capped = StaticOptions {
        max_iterations: 1,
        ..options
    };
    let err = spin.assembly().static_equilibrium(&capped).unwrap_err();
    assert!(matches!(err, Error::NoEquilibrium { .. }), "{err}");
    let bad = StaticOptions {
        omega: f64::NAN,
        ..options
    };
    assert!(matches!(
        spin.assembly().static_equilibrium(&bad),
        Err(Error::InvalidParameter { field: "omega", .. })
    ));
    // More load steps than the smallest one allows are refused: 1e17 of them would stop the
    // load factor at 0.125, where a step of 1e-17 is below half its spacing, and the solve
    // would not end.
    let fine = StaticOptions {
        load_steps: 100_000_000_000_000_000,
        ..options
    };
    assert!(matches!(
        spin.assembly().static_equilibrium(&fine),
        Err(Error::InvalidParameter {
            field: "load_steps",
            ..
        })
    ));
    let negative = TipBody::point_mass(-1.0);
    assert!(matches!(
        spin.assembly_mut().set_tip_body(negative),
        Err(Error::InvalidParameter {
            field: "tip_body.mass",
            ..
        })
    ));
    // A load law that is not finite is named when it is set (at the station where it is
    // not), and one that turns so later by the static solve, not taken for an equilibrium
    // the load steps could not reach.
    let before = spin.assembly().distributed_load().map(|l| l.at(0.3, 0.4));
    assert!(before.is_some(), "attach! set a distributed load");
    let e = spin
        .assembly_mut()
        .set_distributed_load(Some(DistributedLoad::uniform(0.0, f64::NAN)))
        .unwrap_err();
    assert!(
        matches!(
            e,
            Error::InvalidInput {
                field: "distributed_load",
                ..
            }
        ),
        "{e}"
    );
    // The refused load is not set: the one before stays.
    assert_eq!(
        spin.assembly().distributed_load().map(|l| l.at(0.3, 0.4)),
        before
    );
    let beyond_half = |_: f64, x: f64| [0.0, if x > 0.5 { f64::INFINITY } else { 1.0 }];
    let e = spin
        .assembly_mut()
        .set_distributed_load(Some(DistributedLoad::new(beyond_half)))
        .unwrap_err();
    assert!(e.to_string().contains("from the root"), "{e}");
    let later = |t: f64, _: f64| [0.0, if t > 0.5 { f64::NAN } else { 1.0 }];
    spin.assembly_mut()
        .set_distributed_load(Some(DistributedLoad::new(later)))
        .unwrap();
    let at_one = StaticOptions {
        time: 1.0,
        ..options
    };
    let e = spin.assembly().static_equilibrium(&at_one).unwrap_err();
    assert!(
        matches!(e, Error::InvalidInput { field: "loads", .. }),
        "{e}"
    );
}

#[test]
fn a_free_arm_falling_under_gravity_conserves_its_energy() {
    let params = BeamParams {
        length: 2.0,
        ..Arm::default_params()
    };
    let mut arm = Arm::new(params).unwrap();
    arm.assembly_mut().set_tip_body(BODY).unwrap();
    arm.assembly_mut()
        .set_point_masses(vec![PointMass::new(0.3, 0.7), PointMass::new(0.2, 1.5)])
        .unwrap();
    arm.assembly_mut()
        .set_gravity(Gravity::from_angle(9.81, -std::f64::consts::FRAC_PI_2))
        .unwrap();
    let run = arm
        .simulator()
        .solver(Method::Radau5)
        .rtol(1e-9)
        .atol(1e-11)
        .output_step(0.01)
        .run(0.0..=2.0)
        .unwrap();
    let energy: Vec<f64> = run
        .states()
        .iter()
        .map(|y| arm.assembly().energy(y).unwrap())
        .collect();
    let fallen = run.states().iter().fold(0.0f64, |m, y| m.max(-y[0]));
    let potential = run.states().iter().fold(0.0f64, |m, y| {
        m.max(arm.assembly().gravity_potential(y).abs())
    });
    let drift = energy
        .iter()
        .fold(0.0f64, |m, e| m.max((e - energy[0]).abs()));
    println!(
        "fell {fallen:.3} rad; energy drift {drift:.1e} J of {potential:.3} J ({:.1e})",
        drift / potential
    );
    assert!(fallen > 1.0, "{fallen}");
    assert!(drift < 1e-6 * potential, "{drift}");
}

/// A run of `spin` to `t_end` with outputs every `dt`, started at rest in its static
/// equilibrium under the loads at `t = 0`: loads switched on at the undeformed state would
/// excite the axial modes (759 rad/s), which the output grid cannot integrate.
fn run_from_rest(spin: &mut Spin, t_end: f64, dt: f64) -> Run {
    let rest = spin
        .assembly()
        .static_equilibrium(&StaticOptions::default())
        .unwrap();
    let mut y0 = rest.q.clone();
    y0.extend([0.0; 9]);
    spin.simulator()
        .initial_state(y0)
        .solver(Method::Radau5)
        .rtol(1e-10)
        .atol(1e-12)
        .output_step(dt)
        .run(0.0..=t_end)
        .unwrap()
}

#[test]
fn the_drive_does_the_work_the_energy_gains_under_gravity() {
    let mut spin = Spin::default();
    spin.assembly_mut().set_tip_body(BODY).unwrap();
    spin.assembly_mut()
        .set_point_masses(point_masses())
        .unwrap();
    spin.assembly_mut().set_gravity(gravity()).unwrap();
    let (t_end, dt) = (4.0, 0.005);
    let run = run_from_rest(&mut spin, t_end, dt);
    let a = spin.assembly();
    let torque = a.drive_torque_history(&run).unwrap();
    let power: Vec<f64> = torque
        .iter()
        .map(|&(t, tau)| tau * a.rotation().at(t).omega)
        .collect();
    let m = power.len() - 1;
    let work = simpson(&power, dt).expect("an even number of output intervals");
    let energy = |k: usize| {
        let (t, y) = (run.times()[k], &run.states()[k]);
        let q = &y[..9];
        a.kinetic_energy(t, y) + a.strain_energy(q).unwrap() + a.gravity_potential(t, q)
    };
    let gained = energy(m) - energy(0);
    let e = (work - gained).abs() / gained.abs();
    println!("work {work:.9e} J, energy gained {gained:.9e} J, {e:.1e}");
    assert!(gained.abs() > 1.0);
    assert!(e < 1e-7, "{work} {gained}");
}

#[test]
fn a_free_arm_hangs_straight_down_stretched_by_its_weight() {
    let m = 2.0;
    let down = Gravity::from_angle(9.81, -std::f64::consts::FRAC_PI_2);
    let mut arm = Arm::default();
    arm.assembly_mut()
        .set_tip_body(TipBody::point_mass(m))
        .unwrap();
    arm.assembly_mut().set_gravity(down).unwrap();
    let config = NumericConfig {
        elements: 3,
        ..NumericConfig::default()
    };
    let mut num = NumericFreeBeam::new(config, FreeHub::new(0.5, no_torque)).unwrap();
    num.assembly_mut()
        .set_tip_body(TipBody::point_mass(m))
        .unwrap();
    num.assembly_mut().set_gravity(down).unwrap();
    // Released at -1 rad, the zero-torque hub settles where the weight has no moment.
    let options = StaticOptions {
        theta: -1.0,
        ..StaticOptions::default()
    };
    let a = arm.assembly().static_equilibrium(&options).unwrap();
    let b = num.assembly().static_equilibrium(&options).unwrap();
    let p = arm.params();
    // Pure tension: N(x) = rho A g (L - x) + m g, and model 3 is linear in a pure stretch.
    let stretch = 9.81 * (p.mass_per_length * p.length * p.length / 2.0 + m * p.length)
        / (p.youngs_modulus * p.area);
    let angle = (a.q[0] + std::f64::consts::FRAC_PI_2).abs();
    let e = (a.q[7] - stretch).abs() / stretch;
    println!(
        "hanging: angle off by {angle:.1e} rad, tip stretch {:.9e} m against {stretch:.9e} \
         ({e:.1e}), {} iterations; numeric formalism differs by {:.1e}",
        a.q[7],
        a.iterations,
        rel(&a.q, &b.q)
    );
    assert!(angle < 1e-12 && e < 1e-9, "{:?}", a.q);
    assert!(inf(&a.q[1..]) < 1.01 * stretch, "{:?}", a.q);
    assert!(rel(&a.q, &b.q) < 1e-9);
    // Released horizontal, where the weight's moment is largest and its derivative in the
    // angle zero: Newton's first step in the angle is capped (without the cap, a one-off run took
    // a first step of 305,792 rad),
    // and the solve reaches a vertical equilibrium within a turn (the inverted one, +pi/2:
    // Newton does not tell stable from unstable).
    let level = arm
        .assembly()
        .static_equilibrium(&StaticOptions::default())
        .unwrap();
    let off = (level.q[0].abs() - std::f64::consts::FRAC_PI_2).abs();
    println!(
        "released horizontal: theta = {:.12} rad after {} iterations",
        level.q[0], level.iterations
    );
    assert!(off < 1e-12, "{:?}", level.q);
}

/// Without gravity or a torque law that reads the angle, a free hub's angle is undetermined:
/// the static tangent is singular from the unloaded state on, and the error says so (it was
/// `NoEquilibrium` at load factor 0, which points to an overload or a buckling). Spinning, a
/// free hub has no static equilibrium at all: its angle grows (an "equilibrium" at 6 rad/s
/// under gravity was returned, a state the motion leaves at once).
#[test]
fn a_free_hub_without_a_restoring_torque_has_no_determined_angle() {
    let mut arm = Arm::default();
    let spinning = StaticOptions {
        omega: 6.0,
        ..StaticOptions::default()
    };
    arm.assembly_mut()
        .set_gravity(Gravity { x: 0.0, y: -9.81 })
        .unwrap();
    let err = arm.assembly().static_equilibrium(&spinning).unwrap_err();
    assert!(
        matches!(err, Error::InvalidInput { field: "omega", .. }),
        "{err}"
    );
    // At rest, a load in the frame bends the arm but nothing reads its angle (the load's
    // moment about the hub is unbalanced at every angle, so there is no equilibrium either):
    // the angle's column of the tangent is zero.
    let mut arm = Arm::default();
    arm.assembly_mut()
        .set_tip_load(Some(TipLoad::constant(0.0, -1.0, 0.0)))
        .unwrap();
    let options = StaticOptions::default();
    let err = arm.assembly().static_equilibrium(&options).unwrap_err();
    let message = err.to_string();
    assert!(
        matches!(err, Error::Singular { .. }) && message.contains("hub angle is undetermined"),
        "{message}"
    );
}

/// A stiff arm (its sag, about 1.7e-7 m, changes the weight's moment by a few 1e-8 of it) with
/// a 1.5 kg tip mass, in gravity along -y, on a hub with the torque law `torque`; and the
/// weight's largest moment about the hub, `W = g (rho A L^2 / 2 + m L)`.
fn stiff_held_arm(torque: impl Fn(f64, &[f64]) -> f64 + Send + Sync + 'static) -> (Arm, f64) {
    let params = BeamParams {
        length: 2.0,
        youngs_modulus: 7e14,
        ..Arm::default_params()
    };
    let m = 1.5;
    let mut arm = Arm::new(params).unwrap();
    arm.assembly_mut()
        .set_hub(FreeHub::new(0.5, torque))
        .unwrap();
    arm.assembly_mut()
        .set_tip_body(TipBody::point_mass(m))
        .unwrap();
    arm.assembly_mut()
        .set_gravity(Gravity::from_angle(9.81, -std::f64::consts::FRAC_PI_2))
        .unwrap();
    let moment = 9.81 * (params.mass_per_length * params.length.powi(2) / 2.0 + m * params.length);
    (arm, moment)
}

#[test]
fn a_spring_hub_balances_the_weights_moment() {
    let k = 400.0;
    let (arm, moment) = stiff_held_arm(move |_t, y| -k * y[0]);
    let eq = arm
        .assembly()
        .static_equilibrium(&StaticOptions::default())
        .unwrap();
    // The rigid arm: k theta + W cos(theta) = 0, by bisection.
    let exact = bisect(|t| k * t + moment * t.cos(), -1.5, 0.0);
    let e = (eq.q[0] - exact).abs() / exact.abs();
    println!(
        "spring hub: theta {:.10} against {exact:.10} ({e:.1e}), {} iterations",
        eq.q[0], eq.iterations
    );
    assert!(e < 2e-7, "{} {exact}", eq.q[0]);
}

/// A constant torque holding a stiff arm at 0.7 of its weight's largest moment: the rigid
/// arm's `0.7 W = W cos(theta)` (`W = g (rho A L^2 / 2 + m L)`) at `theta = -acos(0.7)`, the
/// one nearest the start at -0.3 rad. In four load steps; with the torque unscaled while the
/// loads were stepped the first step asked `cos(theta) = 2.8` and the solve failed at load
/// factor 0.
#[test]
fn a_constant_torque_holds_the_arm_through_the_load_steps() {
    let (mut arm, moment) = stiff_held_arm(|_t, _y| 0.0);
    arm.assembly_mut()
        .set_hub(FreeHub::new(0.5, move |_t, _y| 0.7 * moment))
        .unwrap();
    let options = StaticOptions {
        theta: -0.3,
        load_steps: 4,
        ..StaticOptions::default()
    };
    let eq = arm.assembly().static_equilibrium(&options).unwrap();
    let exact = -0.7f64.acos();
    let e = (eq.q[0] - exact).abs() / exact.abs();
    println!(
        "held arm: theta {:.10} against {exact:.10} ({e:.1e}), {} load steps",
        eq.q[0], eq.load_steps
    );
    assert!(e < 2e-7, "{} {exact}", eq.q[0]);
}

#[test]
fn a_spinning_beam_with_a_tip_body_keeps_its_jacobi_integral() {
    let omega = 2.0;
    let mut spin = Spin::default().with_rotation(constant(omega)).unwrap();
    spin.assembly_mut().set_tip_body(BODY).unwrap();
    let run = spin
        .simulator()
        .solver(Method::Radau5)
        .rtol(1e-10)
        .atol(1e-12)
        .output_step(0.01)
        .run(0.0..=3.0)
        .unwrap();
    let a = spin.assembly();
    // h = 1/2 q'^T M q' + U(q) - 1/2 omega^2 m_tt(q): the energy in the rotating frame.
    let jacobi = |y: &[f64]| {
        let (q, qd) = y.split_at(9);
        let m = a.mass_matrix_at(q);
        let v = nalgebra::DVector::from_column_slice(qd);
        0.5 * v.dot(&(&m * &v)) + a.strain_energy(q).unwrap()
            - 0.5 * omega * omega * a.polar_inertia(q)
    };
    let h: Vec<f64> = run.states().iter().map(|y| jacobi(y)).collect();
    let swing = run
        .states()
        .iter()
        .fold(0.0f64, |m, y| m.max(a.strain_energy(&y[..9]).unwrap()));
    let drift = h.iter().fold(0.0f64, |m, x| m.max((x - h[0]).abs()));
    println!(
        "Jacobi integral drift {drift:.1e} J, strain energy up to {swing:.3e} J ({:.1e})",
        drift / swing
    );
    assert!(swing > 1e-3, "{swing}");
    assert!(drift < 1e-6 * swing, "{drift}");
}

/// The elastica `theta'' = curvature_rate(theta)` from the clamped root with curvature `k0`,
/// by classical Runge-Kutta in `steps` steps over `s` in `[0, 1]`: the state
/// `(theta, theta', x, y)` at the tip.
fn elastica_shoot(curvature_rate: impl Fn(f64) -> f64, k0: f64, steps: usize) -> [f64; 4] {
    let h = 1.0 / steps as f64;
    let rhs = |s: [f64; 4]| [s[1], curvature_rate(s[0]), s[0].cos(), s[0].sin()];
    let mut s = [0.0, k0, 0.0, 0.0];
    for _ in 0..steps {
        let add = |a: [f64; 4], b: [f64; 4], c: f64| std::array::from_fn(|i| a[i] + c * b[i]);
        let k1 = rhs(s);
        let k2 = rhs(add(s, k1, h / 2.0));
        let k3 = rhs(add(s, k2, h / 2.0));
        let k4 = rhs(add(s, k3, h));
        s = std::array::from_fn(|i| s[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
    }
    s
}

/// The three models the elastica tests compare, `(label, geometric order, corotational)`, and
/// the cantilever of 16 Euler-Bernoulli elements of one of them, averaged membrane strain.
const ELASTICA_MODELS: [(&str, u8, bool); 3] = [
    ("model 4, chord frame, averaged", GEOMETRIC_ORDER_FULL, true),
    (
        "model 4, floating frame, averaged",
        GEOMETRIC_ORDER_FULL,
        false,
    ),
    ("model 3, floating frame, averaged", 2, false),
];

fn elastica_beam(order: u8, corotational: bool) -> NumericBeam {
    NumericBeam::new(NumericConfig {
        elements: 16,
        shear: false,
        geometric_order: order,
        membrane: flexbeam::numeric::Membrane::Averaged,
        corotational,
        rotation: constant(0.0),
        ..NumericConfig::default()
    })
    .unwrap()
}

/// The elastica of a cantilever under a fixed transverse end load, `alpha = P L^2 / E I`:
/// `theta'' = -alpha cos(theta)` on `s` in `[0, 1]`, `theta(0) = 0`, `theta'(1) = 0`, by
/// shooting on the root curvature with classical Runge-Kutta (4000 steps; bisection to
/// rounding). Returns the tip's `(x / L, y / L)` below the root's tangent.
fn elastica_tip(alpha: f64) -> (f64, f64) {
    let shoot = |k0: f64| elastica_shoot(|theta| -alpha * theta.cos(), k0, 4000);
    // The root curvature is alpha times the tip's horizontal reach: in (0, alpha].
    let s = shoot(bisect(|k0| shoot(k0)[1], 0.0, alpha));
    (s[2], s[3])
}

#[test]
fn a_large_end_load_bends_the_cantilever_as_the_elastica() {
    // Bisshopp and Drucker's tip deflections y / L for P L^2 / E I = 1, 2, 5, 10 (Q. Appl.
    // Math. 3, 1945), which the shooting reproduces.
    for (alpha, table) in [
        (1.0, 0.30172),
        (2.0, 0.49346),
        (5.0, 0.71379),
        (10.0, 0.81061),
    ] {
        let (_, y) = elastica_tip(alpha);
        assert!(
            (y - table).abs() < 2e-5,
            "alpha {alpha}: {y} against {table}"
        );
    }
    for (label, order, corotational) in ELASTICA_MODELS {
        let mut beam = elastica_beam(order, corotational);
        let p = *beam.params();
        let (l, ei) = (p.length, p.youngs_modulus * p.second_moment);
        for alpha in [1.0, 2.0, 5.0, 10.0] {
            let load = alpha * ei / (l * l);
            beam.assembly_mut()
                .set_tip_load(Some(TipLoad::constant(0.0, -load, 0.0)))
                .unwrap();
            let options = StaticOptions {
                load_steps: 10,
                max_iterations: 50,
                ..StaticOptions::default()
            };
            let (x, y) = elastica_tip(alpha);
            let eq = beam.assembly().static_equilibrium(&options);
            let Ok(eq) = eq else {
                println!("{label}, PL^2/EI = {alpha}: no equilibrium");
                assert!(!corotational, "{label} must converge");
                continue;
            };
            let (u, v) = (eq.q[45], eq.q[46]);
            let (ey, ex) = ((-v / l - y) / y, ((l + u) / l - x) / x);
            println!(
                "{label}, PL^2/EI = {alpha}: tip deflection {:.5} L against {y:.5} L ({ey:+.2e}), \
                 reach {:.5} L against {x:.5} L ({ex:+.2e})",
                -v / l,
                (l + u) / l
            );
            if corotational {
                // Measured at 16 elements: deflection +2.9e-4, +6.6e-4, +1.0e-3, +1.3e-3 and
                // reach -3.5e-5 ... -3.3e-3 for P L^2 / E I = 1, 2, 5, 10 (the axial stretch
                // P / E A is 5e-5 here).
                assert!(ey.abs() < 5e-3 && ex.abs() < 5e-3, "{label}: {ey} {ex}");
            } else if order == 2 {
                // In the floating frame model 3's strain is of the von Karman kind: with no
                // axial force the foreshortening takes up the quadratic term and the
                // deflection stays the linear P L^3 / 3 E I (+10.5 % at 1, +35 % at 2, the
                // elements' cubic exact for it); from 5 on Newton's method finds no
                // equilibrium. Model 4 in the floating frame converges to a shape off by
                // +39 % at 1 and +1.4 % at 10 in deflection, -7 % to -52 % in reach.
                let linear = alpha / 3.0;
                assert!(
                    (-v / l - linear).abs() < 1e-6 * linear,
                    "{label}: {} against {linear}",
                    -v / l
                );
            }
        }
    }
}

/// A cantilever under an end moment `M` bends into an arc of radius `E I / M` (the exact
/// solution of the inextensible elastica); `M = 2 pi E I / L` rolls it into a full circle with
/// the tip back at the root, turned by 2 pi. Chord-frame model 4 follows it through the chord
/// angles' branch cut just past half a turn (the outer elements' chords turn through pi at
/// three quarters and a full turn), where `atan2` jumps by 2 pi (before, the relative
/// rotations jumped with it, and the load stepping stalled at 0.68 of three quarters of a
/// turn). Its error is the elements' discretisation, second order in the angle `h kappa` an
/// element turns through: measured on 16 elements, the tip rotation +0.67 %, +1.6 % and +2.9 %
/// high and the tip 0.8 %, 1.9 % and 2.8 % of `L` off the circle's at half, three quarters and
/// a full turn; at half a turn 8 elements give 4.17 times the rotation error of 16, and 16
/// give 3.76 times that of 32 (at a full turn 8 give 5.7 times 16's: an element of the 8 turns
/// through 0.79 rad). On 32 elements the static tangent's forward differences stalled Newton's
/// method at two thirds of half a turn; the elements' exact stiffness carries it through.
#[test]
fn an_end_moment_rolls_the_cantilever_into_a_circle() {
    let solve = |elements: usize, turn: f64| {
        let mut beam = NumericBeam::new(NumericConfig {
            elements,
            ..elastica_beam(GEOMETRIC_ORDER_FULL, true).config().clone()
        })
        .unwrap();
        let p = *beam.params();
        let (l, ei) = (p.length, p.youngs_modulus * p.second_moment);
        let angle = std::f64::consts::TAU * turn;
        beam.assembly_mut()
            .set_tip_load(Some(TipLoad::constant(0.0, 0.0, angle * ei / l)))
            .unwrap();
        let options = StaticOptions {
            load_steps: 16,
            max_iterations: 50,
            ..StaticOptions::default()
        };
        let q = beam.assembly().static_equilibrium(&options).unwrap().q;
        let tip = 3 * elements - 3;
        let (u, v, psi) = (q[tip], q[tip + 1], q[tip + 2]);
        // The arc of radius rho = L / angle: the tip at (rho sin angle, rho (1 - cos angle)).
        let rho = l / angle;
        let (x, y) = (rho * angle.sin(), rho * (1.0 - angle.cos()));
        let miss = ((l + u - x).powi(2) + (v - y).powi(2)).sqrt() / l;
        let error = psi / angle - 1.0;
        println!(
            "{elements} elements, M L / E I = {angle:.4}: tip {miss:.1e} L off the circle's, \
             rotation {psi:.6} against {angle:.6} ({error:+.2e})"
        );
        (miss, error)
    };
    let mut half = 0.0;
    for turn in [0.5, 0.75, 1.0] {
        let (miss, error) = solve(16, turn);
        if turn == 0.5 {
            half = error;
        }
        assert!(
            error > 0.0 && error < 0.035 * turn * turn,
            "{turn}: {error}"
        );
        assert!(miss < 0.04 * turn * turn, "{turn}: {miss}");
    }
    // Second order where the elements' turn is moderate (0.2 rad on 16 elements at half a
    // turn).
    let (_, coarse) = solve(8, 0.5);
    let fine = half;
    let (_, finer) = solve(32, 0.5);
    println!(
        "half a turn: error ratios {:.3} and {:.3}",
        coarse / fine,
        fine / finer
    );
    assert!(
        coarse / fine > 3.5 && coarse / fine < 4.5,
        "{coarse} {fine}"
    );
    assert!(fine / finer > 3.5 && fine / finer < 4.5, "{fine} {finer}");
}

/// A point mass at `L` against the tip body `TipBody::point_mass` of the same mass, on the
/// generated prescribed and free-hub systems with gravity and a tip load: mass, right-hand side
/// and Jacobian agree to rounding.
#[test]
fn a_point_mass_at_the_tip_is_a_tip_point_mass() {
    fn compare<S: OdeSystem>(a: &mut S, b: &mut S, layout: StateLayout) -> (f64, f64) {
        let (wm, wf) = agree(a, b, layout);
        let m = a.size();
        let y = random_state(layout, m, &mut Lcg(0x7e));
        let (mut ja, mut jb) = (DMatrix::zeros(m, m), DMatrix::zeros(m, m));
        a.jacobian(2.0, &y, &mut ja);
        b.jacobian(2.0, &y, &mut jb);
        (wm.max(wf), (&ja - &jb).amax() / jb.amax())
    }
    let m = 0.9;
    let point = PointMass::new(m, Spin::default_params().length);
    // Two systems of one type under gravity and the tip load, the first with the point mass,
    // the second with the tip body.
    macro_rules! pair {
        ($ty:ty) => {{
            let (mut a, mut b) = (<$ty>::default(), <$ty>::default());
            for s in [&mut a, &mut b] {
                s.assembly_mut().set_gravity(gravity()).unwrap();
                s.assembly_mut().set_tip_load(Some(tip_load())).unwrap();
            }
            a.assembly_mut().set_point_masses(vec![point]).unwrap();
            b.assembly_mut()
                .set_tip_body(TipBody::point_mass(m))
                .unwrap();
            (a, b)
        }};
    }
    let (mut a, mut b) = pair!(Spin);
    let (wp, jp) = compare(&mut a, &mut b, StateLayout::Prescribed);
    let (mut c, mut d) = pair!(Arm);
    let (wf, jf) = compare(&mut c, &mut d, StateLayout::FreeHub);
    println!(
        "point mass at the tip against a tip body: prescribed {wp:.1e} (Jacobian {jp:.1e}), \
         free hub {wf:.1e} ({jf:.1e})"
    );
    assert!(wp < 1e-14 && jp < 1e-14 && wf < 1e-14 && jf < 1e-14);
    // Bad input is a typed error naming the field.
    for (bad, field) in [
        (PointMass::new(-1.0, 5.0), "point_mass.mass"),
        (PointMass::new(f64::NAN, 5.0), "point_mass.mass"),
        (PointMass::new(1.0, 0.0), "point_mass.position"),
        (PointMass::new(1.0, 10.5), "point_mass.position"),
        (PointMass::new(1.0, f64::NAN), "point_mass.position"),
    ] {
        let err = a.assembly_mut().set_point_masses(vec![bad]).unwrap_err();
        assert!(
            matches!(err, Error::InvalidParameter { field: f, .. } if f == field),
            "{err}"
        );
    }
}

/// The exact frequency equation of an Euler-Bernoulli cantilever of length 1 carrying a point
/// mass `r rho A` (`r` a length) at `a`: the root's two solutions of `w'''' = b^4 w` carried
/// to `a` with Krylov's functions, the shear jump `[w'''] = r b^4 w(a)` applied, carried to
/// the free end; the determinant of the end's `(w'', w''')`, scaled by `1 / cosh^2 b`.
fn span_mass_determinant(b: f64, r: f64, a: f64) -> f64 {
    let carry = |y: [f64; 4], len: f64| -> [f64; 4] {
        let z = b * len;
        let (ch, c, sh, s) = (z.cosh(), z.cos(), z.sinh(), z.sin());
        let k = [
            (ch + c) / 2.0,
            (sh + s) / 2.0,
            (ch - c) / 2.0,
            (sh - s) / 2.0,
        ];
        // y(x) = sum_i y_i S_(i+1)(b x) / b^i; d/dx takes S1 to b S4, S2 to b S1, S3 to b S2
        // and S4 to b S3.
        let at = |d: usize| -> f64 {
            (0..4)
                .map(|i| y[i] * k[(i + 4 - d) % 4] * b.powi(d as i32 - i as i32))
                .sum()
        };
        [at(0), at(1), at(2), at(3)]
    };
    let end = |y0: [f64; 4]| {
        let mut y = carry(y0, a);
        y[3] += r * b.powi(4) * y[0];
        carry(y, 1.0 - a)
    };
    let (p, q) = (end([0.0, 0.0, 1.0, 0.0]), end([0.0, 0.0, 0.0, 1.0]));
    (p[2] * q[3] - p[3] * q[2]) / (b.cosh() * b.cosh())
}

#[test]
fn a_point_mass_on_the_span_lowers_the_first_frequency_as_the_exact_solution() {
    let (mut beam, unit) = slender_cantilever();
    let p = *beam.params();
    let mass = p.mass_per_length * p.length;
    // Without the mass the classical b = 1.8751 returns.
    let b0 = bisect(|b| span_mass_determinant(b, 0.0, 0.5), 1.0, 3.0);
    assert!((b0 - 1.87510).abs() < 1e-5, "{b0}");
    // At mid-span (a node of the 16 elements) and at 0.3 L (inside element 4, xi = 0.8).
    // The cubic elements' discretisation error: measured 1.5e-8 at the node (2.6e-8 for the
    // tip mass above) and 1.6e-7 inside an element, where the mode's shear jump falls between
    // the nodes.
    for (station, tolerance) in [(0.5, 1e-7), (0.3, 1e-6)] {
        beam.assembly_mut()
            .set_point_masses(vec![PointMass::new(mass, station * p.length)])
            .unwrap();
        let k = beam.tangent_stiffness(&[0.0; 48]);
        let modes = generalized_modes(&k, &beam.mass_matrix()).unwrap();
        let (bending, _) = bending_and_axial(&modes, 2);
        let r = mass / p.mass_per_length / p.length;
        let root = bisect(|b| span_mass_determinant(b, r, station), 0.5, b0);
        let exact = root * root * unit;
        let e = (bending[0] - exact).abs() / exact;
        // The linearisation carries the point mass too.
        let southwell = flexbeam::modal::ModalOptions {
            coriolis: false,
            damping: true,
        };
        let linear = beam.assembly().modes(0.0, southwell).unwrap();
        let first = linear.iter().find(|m| m.axial_fraction < 0.5).unwrap();
        println!(
            "point mass {mass} kg at {station} L: b = {root:.6}, {:.8} rad/s against {exact:.8} \
             ({e:.1e}); linearisation {:.8}",
            bending[0], first.frequency
        );
        assert!(e < tolerance, "{} {exact}", bending[0]);
        assert!((first.frequency - bending[0]).abs() < 1e-9 * exact);
    }
}

#[test]
fn a_point_mass_weighs_on_the_beam_and_on_the_sections_inboard_of_it() {
    // Euler-Bernoulli cubic elements with consistent loads are nodally exact: the tip sag under
    // the beam's weight and a point load at a is w L^4 / 8 EI + P a^2 (3 L - a) / 6 EI.
    let g = 1e-5;
    let mut beam = cantilever(false, 0);
    let p = *beam.params();
    let (m, a) = (3.0, 0.3 * p.length);
    beam.assembly_mut()
        .set_point_masses(vec![PointMass::new(m, a)])
        .unwrap();
    let eq = sag_under_gravity(&mut beam, g);
    let (w, load, l) = (p.mass_per_length * g, m * g, p.length);
    let ei = p.youngs_modulus * p.second_moment;
    let exact = w * l.powi(4) / (8.0 * ei) + load * a * a * (3.0 * l - a) / (6.0 * ei);
    let e = (-eq.q[22] - exact).abs() / exact;
    println!(
        "sag with a point mass {:.10e} m against {exact:.10e}, {e:.1e}",
        -eq.q[22]
    );
    assert!(e < 1e-8, "{} {exact}", eq.q[22]);
    // Through node j: the outboard beam's weight, and the point mass's if it lies outboard.
    let mut y = eq.q.clone();
    y.extend([0.0; 24]);
    let scale = w * l + load;
    for s in beam
        .assembly()
        .section_loads_with(0.0, &y, &[0.0; 24])
        .unwrap()
    {
        let arm = l - s.x;
        let outboard = if s.x < a { 1.0 } else { 0.0 };
        let shear = w * arm + outboard * load;
        let moment = w * arm * arm / 2.0 + outboard * load * (a - s.x);
        assert!((s.shear - shear).abs() < 1e-9 * scale, "{s:?} {shear}");
        assert!(
            (s.moment - moment).abs() < 1e-9 * scale * l,
            "{s:?} {moment}"
        );
    }
}

/// The elastica of a cantilever under a follower end load `alpha = P L^2 / E I` normal to the
/// tip section: at equilibrium the load has the fixed direction normal to the tip tangent
/// `theta_t`, so `theta'' = -alpha cos(theta - theta_t)` on `s` in `[0, 1]`, `theta(0) = 0`,
/// `theta'(1) = 0`, with `theta(1) = theta_t`. Shooting on the root curvature (in `(0, alpha]`)
/// for `theta'(1) = 0` inside a bisection on `theta_t` (in `(0, alpha]`) for
/// `theta(1) = theta_t`, classical Runge-Kutta with 1000 steps. Returns the tip's
/// `(x / L, y / L, theta_t)`.
fn follower_elastica_tip(alpha: f64) -> (f64, f64, f64) {
    let shoot = |k0: f64, tip: f64| elastica_shoot(|theta| -alpha * (theta - tip).cos(), k0, 1000);
    // Bisection to 1e-15 of the bracket, evaluating each end once.
    let root = |f: &dyn Fn(f64) -> f64, mut lo: f64, mut hi: f64| {
        let mut f_lo = f(lo);
        for _ in 0..52 {
            let mid = 0.5 * (lo + hi);
            let f_mid = f(mid);
            if f_lo * f_mid <= 0.0 {
                hi = mid;
            } else {
                (lo, f_lo) = (mid, f_mid);
            }
        }
        0.5 * (lo + hi)
    };
    let solve = |tip: f64| shoot(root(&|k0| shoot(k0, tip)[1], 0.0, alpha), tip);
    let tip = root(&|tip| solve(tip)[0] - tip, 0.0, alpha);
    let s = solve(tip);
    (s[2], s[3], tip)
}

#[test]
fn a_follower_end_load_bends_the_cantilever_as_its_elastica() {
    // The small-load limit of the reference: the linear cantilever's tip rotation alpha / 2 and
    // deflection alpha / 3.
    let (_, y, tip) = follower_elastica_tip(1e-4);
    assert!((tip / 5e-5 - 1.0).abs() < 1e-4 && (y / (1e-4 / 3.0) - 1.0).abs() < 1e-4);
    for (label, order, corotational) in ELASTICA_MODELS {
        let mut beam = elastica_beam(order, corotational);
        let p = *beam.params();
        let (l, ei) = (p.length, p.youngs_modulus * p.second_moment);
        for alpha in [0.5, 1.0, 2.0] {
            let load = alpha * ei / (l * l);
            let follower = TipLoad::constant(0.0, load, 0.0).in_frame(LoadFrame::Follower);
            beam.assembly_mut().set_tip_load(Some(follower)).unwrap();
            let options = StaticOptions {
                load_steps: 10,
                max_iterations: 50,
                ..StaticOptions::default()
            };
            let (x, y, tip) = follower_elastica_tip(alpha);
            let Ok(eq) = beam.assembly().static_equilibrium(&options) else {
                println!("{label}, PL^2/EI = {alpha}: no equilibrium");
                assert!(!corotational && order != 2, "{label} must converge");
                continue;
            };
            // Model 4 in the floating frame converges at 0.5 only (6.7 % high in rotation).
            let floating4 = !corotational && order != 2;
            assert!(
                !floating4 || alpha < 1.0,
                "{label} at {alpha}: an equilibrium"
            );
            let (u, v, psi) = (eq.q[45], eq.q[46], eq.q[47]);
            let (ey, ex, et) = ((v / l - y) / y, ((l + u) / l - x) / x, (psi - tip) / tip);
            println!(
                "{label}, follower PL^2/EI = {alpha}: tip rotation {psi:.5} against {tip:.5} \
                 ({et:+.2e}), deflection {:.5} L against {y:.5} L ({ey:+.2e}), reach {:.5} L \
                 against {x:.5} L ({ex:+.2e}); {} iterations",
                v / l,
                (l + u) / l,
                eq.iterations
            );
            if corotational {
                assert!(
                    et.abs() < 5e-3 && ey.abs() < 5e-3 && ex.abs() < 5e-3,
                    "{label}: {et} {ey} {ex}"
                );
            } else if order == 2 {
                // Model 3's moderate-rotation strain: its tip rotation 2.3 % high at 0.5, 9.8 %
                // at 1 and 33 % at 2 (the module's figures), growing as the rotation's square.
                let (low, high) = match alpha {
                    0.5 => (0.015, 0.035),
                    1.0 => (0.07, 0.13),
                    _ => (0.25, 0.42),
                };
                assert!(et > low && et < high, "{label}, {alpha}: {et}");
            }
        }
    }
}

/// The tip load in each of its frames on the generated and the numeric formalism, prescribed
/// and free hub, with every other attachment: the formalisms agree, and the analytic Jacobians
/// (a follower's `psi` column, an inertial load's hub-angle column) match differences.
#[test]
fn tip_loads_in_every_frame_agree_and_have_exact_jacobians() {
    for frame in [
        LoadFrame::Floating,
        LoadFrame::Inertial,
        LoadFrame::Follower,
    ] {
        let load = tip_load().in_frame(frame);
        let (mut spin, mut num) = prescribed_pair();
        spin.assembly_mut()
            .set_tip_load(Some(load.clone()))
            .unwrap();
        num.assembly_mut().set_tip_load(Some(load.clone())).unwrap();
        let (wm, wf) = agree(&mut spin, &mut num, StateLayout::Prescribed);
        let wj = jacobian_error(&mut spin, StateLayout::Prescribed);
        let wb = band_error(&mut spin, StateLayout::Prescribed);
        let (mut arm, mut free) = free_pair();
        arm.assembly_mut().set_tip_load(Some(load.clone())).unwrap();
        free.assembly_mut().set_tip_load(Some(load)).unwrap();
        let (fm, ff) = agree(&mut arm, &mut free, StateLayout::FreeHub);
        let fj = jacobian_error(&mut arm, StateLayout::FreeHub);
        let fb = band_error(&mut arm, StateLayout::FreeHub);
        // The static solve with the analytic tangent (the generated kernel's blocks and the
        // load's) against the numeric formalism's difference tangent.
        let (a, b, e) = static_pair(&spin, &num);
        println!(
            "{frame:?}: prescribed rhs {wf:.1e}, Jacobian {wj:.1e}, band {wb:.1e}; free hub rhs \
             {ff:.1e}, Jacobian {fj:.1e}, band {fb:.1e}; static shapes differ by {e:.1e} \
             ({} analytic, {} difference iterations)",
            a.iterations, b.iterations
        );
        assert!(e < 1e-9, "{frame:?}: {e:e}");
        assert!(wm < 1e-12 && wf < 1e-10 && fm < 1e-12 && ff < 1e-10);
        assert!(
            wj < 1e-7 && fj < 1e-7 && wb < 1e-15 && fb < 1e-15,
            "{frame:?}"
        );
    }
}

#[test]
fn a_load_fixed_in_the_inertial_frame_turns_in_the_floating_frame() {
    // On the constant rotation theta = 0.8 t a constant inertial force (0, P) is seen as
    // (sin theta P, cos theta P) on the tip node.
    let (omega, pload) = (0.8, 3.0);
    let mut with = Spin::default().with_rotation(constant(omega)).unwrap();
    let without = Spin::default().with_rotation(constant(omega)).unwrap();
    let inertial = TipLoad::constant(0.0, pload, 0.0).in_frame(LoadFrame::Inertial);
    with.assembly_mut().set_tip_load(Some(inertial)).unwrap();
    let y = random_state(StateLayout::Prescribed, 18, &mut Lcg(3));
    for t in [0.0, 1.3, 4.0] {
        let (mut a, mut b) = ([0.0; 9], [0.0; 9]);
        with.assembly().force(t, &y[..9], &y[9..], &mut a);
        without.assembly().force(t, &y[..9], &y[9..], &mut b);
        let theta = omega * t;
        let expected = [theta.sin() * pload, theta.cos() * pload];
        for (i, e) in expected.iter().enumerate() {
            // Rounding of the elastic forces, 1e5 N here.
            assert!(
                (a[6 + i] - b[6 + i] - e).abs() < 1e-12 * inf(&b),
                "t {t}: {a:?} {b:?}"
            );
        }
    }
    // A free arm without torque under an inertial tip force (0, -P) hangs along it, stretched
    // by P L / E A: the hub angle's tangent column in the static solve.
    let mut arm = Arm::default();
    let down = TipLoad::constant(0.0, -pload, 0.0).in_frame(LoadFrame::Inertial);
    arm.assembly_mut().set_tip_load(Some(down)).unwrap();
    let options = StaticOptions {
        theta: -1.0,
        ..StaticOptions::default()
    };
    let eq = arm.assembly().static_equilibrium(&options).unwrap();
    let p = arm.params();
    let stretch = pload * p.length / (p.youngs_modulus * p.area);
    let angle = (eq.q[0] + std::f64::consts::FRAC_PI_2).abs();
    let e = (eq.q[7] - stretch).abs() / stretch;
    println!(
        "hanging on an inertial tip force: angle off by {angle:.1e} rad, stretch {:.9e} m \
         against {stretch:.9e} ({e:.1e}), {} iterations",
        eq.q[7], eq.iterations
    );
    assert!(angle < 1e-12 && e < 1e-9, "{:?}", eq.q);
}

#[test]
fn distributed_loads_bend_and_stretch_the_cantilever_as_the_closed_forms_say() {
    // Euler-Bernoulli cubic elements with consistent loads are nodally exact, and four Gauss
    // points integrate the shape functions times a linear load exactly: the closed forms hold
    // to rounding and the small loads' nonlinearity (below 1e-11).
    let mut beam = cantilever(false, 0);
    let p = *beam.params();
    let (l, ei, ea) = (
        p.length,
        p.youngs_modulus * p.second_moment,
        p.youngs_modulus * p.area,
    );
    let (q0, n0) = (1e-5, 2e-3);
    // Uniform: tip sag q L^4 / 8 EI, stretch n L^2 / 2 EA, root shear -q L and moment -q L^2 / 2.
    // Rising from the root, q0 x / L: tip sag 11 q0 L^4 / 120 EI; falling, q0 (1 - x / L):
    // q0 L^4 / 30 EI.
    type Closed = fn(f64, f64) -> f64;
    let cases: [(&str, DistributedLoad, f64, Closed, Closed); 3] = [
        (
            "uniform",
            DistributedLoad::uniform(n0, q0),
            q0 * l.powi(4) / 8.0,
            |x, l| l - x,
            |x, l| (l - x) * (l - x) / 2.0,
        ),
        (
            "rising",
            DistributedLoad::new(move |_, x| [n0, q0 * x / p.length]),
            11.0 * q0 * l.powi(4) / 120.0,
            |x, l| (l * l - x * x) / (2.0 * l),
            |x, l| ((l.powi(3) - x.powi(3)) / 3.0 - x * (l * l - x * x) / 2.0) / l,
        ),
        (
            "falling",
            DistributedLoad::new(move |_, x| [n0, q0 * (1.0 - x / p.length)]),
            q0 * l.powi(4) / 30.0,
            |x, l| (l - x) * (l - x) / (2.0 * l),
            |x, l| (l - x).powi(3) / (6.0 * l),
        ),
    ];
    for (label, load, sag, shear, moment) in cases {
        beam.assembly_mut()
            .set_distributed_load(Some(load))
            .unwrap();
        let eq = beam
            .assembly()
            .static_equilibrium(&StaticOptions::default())
            .unwrap();
        let exact = sag / ei;
        let stretch = n0 * l * l / (2.0 * ea);
        let (e, es) = (
            (eq.q[22] - exact).abs() / exact,
            (eq.q[21] - stretch).abs() / stretch,
        );
        println!(
            "{label}: tip sag {:.10e} m against {exact:.10e} ({e:.1e}), stretch {:.10e} m \
             against {stretch:.10e} ({es:.1e})",
            eq.q[22], eq.q[21]
        );
        assert!(e < 1e-9 && es < 1e-9, "{label}");
        // Through node x the outboard load: the shear and moment of the closed forms, and the
        // axial force n0 (L - x), with the signs of what the inboard part applies.
        let mut y = eq.q.clone();
        y.extend([0.0; 24]);
        for s in beam
            .assembly()
            .section_loads_with(0.0, &y, &[0.0; 24])
            .unwrap()
        {
            let x = s.x - p.hub_radius;
            let (fv, fm, fa) = (q0 * shear(x, l), q0 * moment(x, l), n0 * (l - x));
            assert!((s.shear + fv).abs() < 1e-9 * q0 * l, "{label} {s:?} {fv}");
            assert!(
                (s.moment + fm).abs() < 1e-9 * q0 * l * l,
                "{label} {s:?} {fm}"
            );
            assert!((s.axial + fa).abs() < 1e-9 * n0 * l, "{label} {s:?} {fa}");
        }
    }
}

/// The distributed load's moment about the hub, which the hub equation, the drive torque and
/// the load's power read (the energy balance cannot see it: its share of the drive's power
/// and of the load's cancel), against the closed form: a uniform load `(n, q)` on the
/// Euler-Bernoulli cantilever at rest, held by the drive torque `-int ((r + x + u) q - v n) dx`
/// at the static equilibrium, with `int u = n L^3 / 3 E A` and `int v = q L^5 / 20 E I` from
/// the closed-form deflections (the elements' interpolation of `v` errs by a part in 1e4 of
/// a correction itself some 1e-5 of the moment).
#[test]
fn the_drive_torque_holds_the_distributed_loads_moment() {
    // On a hub of radius 0.7 m, whose lever the moment carries.
    let mut beam = NumericBeam::new(NumericConfig {
        params: BeamParams {
            hub_radius: 0.7,
            ..*cantilever(false, 0).params()
        },
        ..cantilever(false, 0).config().clone()
    })
    .unwrap();
    let p = *beam.params();
    let (l, r) = (p.length, p.hub_radius);
    let (ei, ea) = (
        p.youngs_modulus * p.second_moment,
        p.youngs_modulus * p.area,
    );
    let (q0, n0) = (1e-5, 2e-3);
    beam.assembly_mut()
        .set_distributed_load(Some(DistributedLoad::uniform(n0, q0)))
        .unwrap();
    let eq = beam
        .assembly()
        .static_equilibrium(&StaticOptions::default())
        .unwrap();
    let mut y = eq.q.clone();
    y.extend(vec![0.0; eq.q.len()]);
    let torque = beam.assembly().drive_torque(0.0, &y).unwrap();
    let moment = q0 * (r * l + l * l / 2.0) + q0 * n0 * l.powi(3) / (3.0 * ea)
        - n0 * q0 * l.powi(5) / (20.0 * ei);
    println!(
        "drive torque {torque:.12e} N m against {:.12e} (undeformed {:.12e})",
        -moment,
        -q0 * (r * l + l * l / 2.0)
    );
    let e = (torque + moment).abs() / moment;
    assert!(e < 1e-9, "relative error {e:.1e}");
}

/// The transport terms of lumped masses (`R_p = m N^T J c`, which gives their Euler force
/// `-alpha R_p`, their Coriolis coupling and a free hub's mass row), against the angular momentum
/// of the mass alone: with the hub at rest and the state undeformed, a tip velocity `v'` adds
/// `m (r + L) v'` to it, a point mass at `a` with the element's transverse shape value `N_v(a)`
/// `m (r + a) N_v(a) v'`, and a tip body's section rate `psi'` adds `(m (r + L + d) d + J_b)
/// psi'`, whatever the beam carries besides (the difference of the momenta with and without
/// the mass).
#[test]
fn lumped_masses_carry_the_angular_momentum_of_their_velocity() {
    let config = NumericConfig {
        elements: 4,
        params: BeamParams {
            hub_radius: 0.7,
            ..BeamParams::default()
        },
        ..NumericConfig::default()
    };
    let free = || NumericFreeBeam::new(config.clone(), FreeHub::new(0.5, no_torque)).unwrap();
    let (r, l) = (config.params.hub_radius, config.params.length);
    let o = 1 + 3 * config.elements;
    // The tip node's coordinates [u, v, psi] are the last three of q.
    let rate_state = |coordinate: usize, rate: f64| {
        let mut y = vec![0.0; 2 * o];
        y[o + 1 + coordinate] = rate;
        y
    };
    let (tip_v, tip_psi) = (3 * config.elements - 2, 3 * config.elements - 1);
    let bare = free();
    let (m, d, jb) = (3.0, 0.4, 0.2);
    let mut body = free();
    body.assembly_mut()
        .set_tip_body(TipBody {
            mass: m,
            rotary_inertia: jb,
            offset: d,
        })
        .unwrap();
    let added =
        |beam: &NumericFreeBeam, y: &[f64]| beam.angular_momentum(y) - bare.angular_momentum(y);
    let (v, psi) = (rate_state(tip_v, 1.3), rate_state(tip_psi, 0.7));
    let cases = [
        ("tip body, v'", added(&body, &v), m * (r + l + d) * 1.3),
        (
            "tip body, psi'",
            added(&body, &psi),
            (m * (r + l + d) * d + jb) * 0.7,
        ),
    ];
    // A point mass at the node between elements 2 and 3 (a = L / 2) moves with that node.
    let mut point = free();
    point
        .assembly_mut()
        .set_point_masses(vec![PointMass::new(m, l / 2.0)])
        .unwrap();
    let mid_v = 3 * (config.elements / 2) - 2;
    let mid = rate_state(mid_v, 1.3);
    let cases = cases.into_iter().chain([(
        "point mass, v'",
        added(&point, &mid),
        m * (r + l / 2.0) * 1.3,
    )]);
    for (what, got, expected) in cases {
        println!("{what}: {got:.12e} against {expected:.12e}");
        assert!(
            (got - expected).abs() <= 1e-12 * expected.abs(),
            "{what}: {got} against {expected}"
        );
    }
}

#[test]
fn the_energy_balance_counts_the_distributed_and_follower_loads_work() {
    let mut spin = Spin::default();
    spin.assembly_mut()
        .set_distributed_load(Some(distributed()))
        .unwrap();
    let follower = TipLoad::constant(1.0, 2.0, 0.5)
        .with_law(|t| (0.9 * t).sin())
        .in_frame(LoadFrame::Follower);
    spin.assembly_mut().set_tip_load(Some(follower)).unwrap();
    let run = run_from_rest(&mut spin, 4.0, 0.002);
    let balance = spin.assembly().energy_balance(&run).unwrap();
    let last = balance.last().unwrap();
    let worst = balance.iter().fold(0.0f64, |m, b| m.max(b.residual.abs()));
    let scale = balance.iter().fold(0.0f64, |m, b| {
        m.max(b.load_work.abs()).max(b.drive_work.abs())
    });
    println!(
        "distributed and follower loads' work {:.6e} J, drive's {:.6e} J; worst residual \
         {worst:.1e} J \
         ({:.1e})",
        last.load_work,
        last.drive_work,
        worst / scale
    );
    assert!(last.load_work.abs() > 1.0, "{last:?}");
    // The trapezoidal rule over 2 ms outputs and the integration error (6.8e-7 measured); an
    // error in the loads' power would leave a residual of the order of their work, 1e-1 of
    // the scale.
    assert!(worst < 2e-6 * scale, "{worst} {last:?}");
}

/// The assemblies' slice kernels name a slice of the wrong length and the length wanted (they
/// indexed out of bounds in the gather of an element's coordinates, or for a mass without a
/// tip body ignored the slice).
#[test]
fn slice_kernels_name_a_wrong_length() {
    let (spin, _) = prescribed_pair();
    let (arm, _) = free_pair();
    let n = spin.assembly().dof();
    let message = |f: &dyn Fn()| {
        let e = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).unwrap_err();
        e.downcast_ref::<String>().cloned().unwrap_or_default()
    };
    let (short, full) = (vec![0.0; n - 1], vec![0.0; n]);
    // The panic's message names the slice, its length and the length wanted.
    let names = |field: &str, f: &dyn Fn()| {
        let text = message(f);
        assert!(
            text.contains(&format!("length {}", n - 1)) && text.contains(&n.to_string()),
            "{field}: {text}"
        );
        assert!(text.contains(field), "{field}: {text}");
    };
    names("q", &|| {
        spin.assembly().force(0.0, &short, &full, &mut full.clone());
    });
    names("out", &|| {
        spin.assembly()
            .force_at_rate(1.0, 0.0, &full, &full, &mut short.clone());
    });
    names("q", &|| {
        spin.assembly().mass_matrix_at(&short);
    });
    names("q", &|| {
        arm.assembly().mass_matrix_at(&short);
    });
    names("r", &|| {
        arm.assembly().hub_coupling(&full, &mut short.clone());
    });
}

/// A free hub's accelerations, solved as the mass band bordered by the hub's row and column,
/// are those of the integrators' dense system `M(y) y' = F(t, y)` (`OdeSystem::mass`, `rhs`),
/// at a deformed, moving state with every attachment (the tip body's lever turned): to 1e-12
/// of the largest (measured 1.6e-15; the dense LU of the whole coupled matrix rounds with its
/// conditioning, which the bound leaves room for).
#[test]
fn free_hub_accelerations_solve_the_coupled_mass_system() {
    let (mut arm, _) = free_pair();
    let o = arm.assembly().coordinates();
    let y: Vec<f64> = (0..2 * o)
        .map(|i| 0.01 * ((i as f64) * 1.3).sin() + if i == o { 2.0 } else { 0.0 })
        .collect();
    let (alpha, qdd) = arm.assembly().accelerations(0.7, &y).unwrap();
    let mut m = DMatrix::zeros(2 * o, 2 * o);
    let mut f = vec![0.0; 2 * o];
    arm.mass(0.7, &y, &mut m);
    arm.rhs(0.7, &y, &mut f);
    let yp = m.lu().solve(&nalgebra::DVector::from_vec(f)).unwrap();
    let dense: Vec<f64> = yp.as_slice()[o..].to_vec();
    let band: Vec<f64> = std::iter::once(alpha).chain(qdd).collect();
    let scale = dense.iter().fold(0.0f64, |s, v| s.max(v.abs()));
    let gap = dense
        .iter()
        .zip(&band)
        .fold(0.0f64, |g, (a, b)| g.max((a - b).abs()));
    println!(
        "accelerations up to {scale:.3e}, the two solves within {:.1e} of it",
        gap / scale
    );
    assert!(scale > 1e-3, "a trivial state: {dense:?}");
    assert!(gap < 1e-12 * scale, "{gap:.1e} of {scale:.1e}");
}

/// A free hub's static tangent that is not finite (a torque law undefined just beside the
/// state: `-k sqrt(theta)` released at 0, whose central difference reads it at a negative
/// angle) fails the load steps as a Newton iteration that diverged: not as a singular tangent
/// (whose error says the hub angle is undetermined, which it is not here), nor as an
/// equilibrium of NaN, which a step of NaN gave once the tangent's border was checked (its
/// largest entry, taken with `f64::max`, passed over the NaN: a converged step).
#[test]
fn a_free_hubs_tangent_that_is_not_finite_is_not_called_singular() {
    let mut arm = Arm::default();
    arm.assembly_mut()
        .set_hub(FreeHub::new(0.5, |_t, y| -400.0 * y[0].sqrt()))
        .unwrap();
    arm.assembly_mut()
        .set_gravity(Gravity::from_angle(9.81, -std::f64::consts::FRAC_PI_2))
        .unwrap();
    let err = arm
        .assembly()
        .static_equilibrium(&StaticOptions::default())
        .unwrap_err();
    assert!(matches!(err, Error::NoEquilibrium { .. }), "{err}");
}

/// Inverse dynamics with every attachment: the torque a massless free hub needs to follow the
/// spin-up (`FreeAssembly::torque_for_at`, the hub equation solved for the torque after the
/// elastic equations for `q''`) is the prescribed rotation's drive torque
/// (`Assembly::drive_torque`, from the same state), the tip body's lever, the point masses,
/// gravity turning with the frame, the distributed load and the tip load's time law included,
/// at states along the spin-up and past it: to 1e-13 of the largest (measured 4.7e-15; both
/// are exact evaluations of the same equations, through different assemblies and solves,
/// which round differently by some units in the last place; the distributed load's moment
/// alone is some 4e-4 of the largest torque).
#[test]
fn a_free_hubs_inverse_dynamics_is_the_drive_torque_with_every_attachment() {
    let (spin, _) = prescribed_pair();
    let mut arm = Arm::default().with_hub_inertia(0.0).unwrap();
    attach!(arm.assembly_mut());
    let rotation = flexbeam_testkit::scene::rotation();
    let mut rng = Lcg(11);
    let (mut worst, mut scale) = (0.0f64, 0.0f64);
    for t in [0.5, 4.0, 7.5, 12.0, 16.0] {
        let y = random_state(StateLayout::Prescribed, 18, &mut rng);
        let (q, qd) = y.split_at(9);
        let drive = spin.assembly().drive_torque(t, &y).unwrap();
        let inverse = arm
            .assembly()
            .torque_for_at(t, rotation.at(t), q, qd)
            .unwrap();
        worst = worst.max((drive - inverse).abs());
        scale = scale.max(drive.abs());
    }
    println!(
        "drive torque up to {scale:.4} N m, inverse dynamics within {worst:.1e} ({:.1e} of it)",
        worst / scale
    );
    assert!(scale > 1.0, "{scale}");
    assert!(worst <= 1e-13 * scale, "{worst:.1e} of {scale:.1e}");
}
