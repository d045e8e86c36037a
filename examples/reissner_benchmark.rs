//! The geometrically exact, shear-deformable Reissner reference of `flexbeam_testkit::reissner`
//! on the paper's spin-up benchmark, and on a stubby beam in which shear matters, at
//! increasing segment counts with Richardson extrapolation (the reference converges in
//! order 2).
//!
//! Run with `cargo run --release --example reissner_benchmark` (Radau IIA 5 at rtol 1e-9,
//! atol 1e-11; about 5 s in all). Measured so:
//!
//! ```text
//! benchmark: L = 10 m, spin-up to 6 rad/s over 15 s, t in [0, 15.2]
//! segments   peak |u_y|     t_peak      sampled   extrapolated   steps  seconds
//!       16    0.5751101    6.76581    0.5751092                    459     0.03
//!       32    0.5741568    6.76297    0.5741563      0.5738390     382     0.04
//!       64    0.5739184    6.76226    0.5739181      0.5738389     354     0.08
//!      128    0.5738588    6.76208    0.5738586      0.5738389     345     0.15
//! observed order from the last three: 2.000
//! 32 segments at rtol 1e-10: 0.57415679 (difference 3.3e-9)
//!
//! benchmark, shear-rigid (kappa G A x 1e4)
//! segments   peak |u_y|     t_peak      sampled   extrapolated   steps  seconds
//!       32    0.5741159    6.76283    0.5741155                    339     0.03
//!       64    0.5738775    6.76212    0.5738773      0.5737981     341     0.07
//!      128    0.5738179    6.76194    0.5738177      0.5737981     341     0.15
//! observed order from the last three: 2.000
//!
//! stubby: L = 1 m, 0.1 x 0.2 m section, spin-up to 1549.2 rad/s over 0.05809 s (the
//! benchmark's, times scaled by 0.00387), t in [0, 0.05887]
//! segments   peak |u_y|     t_peak      sampled   extrapolated   steps  seconds
//!       16    0.0639504    0.02741    0.0639504                    885     0.04
//!       32    0.0638418    0.02740    0.0638417      0.0638056     888     0.07
//!       64    0.0638146    0.02740    0.0638145      0.0638056     875     0.14
//!      128    0.0638078    0.02740    0.0638077      0.0638056     843     0.27
//! observed order from the last three: 2.000
//!
//! stubby, shear-rigid (kappa G A x 1e4), same manoeuvre
//! segments   peak |u_y|     t_peak      sampled   extrapolated   steps  seconds
//!       16    0.0609089    0.02705    0.0609088                    573     0.04
//!       32    0.0608045    0.02704    0.0608045      0.0607698     486     0.06
//!       64    0.0607785    0.02704    0.0607784      0.0607698     420     0.09
//!      128    0.0607719    0.02704    0.0607719      0.0607698     377     0.15
//! observed order from the last three: 2.000
//!
//! benchmark, St Venant-Kirchhoff law
//! segments   peak |u_y|     t_peak      sampled   extrapolated   steps  seconds
//!       32    0.5741384    6.76285    0.5741380                    382     0.04
//!       64    0.5739001    6.76214    0.5738998      0.5738206     354     0.07
//!      128    0.5738405    6.76196    0.5738403      0.5738206     345     0.15
//! observed order from the last three: 2.000
//!
//! stubby, St Venant-Kirchhoff law
//! segments   peak |u_y|     t_peak      sampled   extrapolated   steps  seconds
//!       32    0.0622354    0.02698    0.0622353                    894     0.07
//!       64    0.0622099    0.02698    0.0622098      0.0622014     876     0.14
//!      128    0.0622035    0.02698    0.0622034      0.0622014     835     0.27
//! observed order from the last three: 2.000
//!
//! benchmark peak |u_y|: 0.5738389 m with shear, 0.5737981 m shear-rigid: shear adds 4.1e-5 m
//! (0.0071 %)
//! stubby peak |u_y|: 0.0638056 m with shear, 0.0607698 m shear-rigid: shear adds 5.00 %;
//! relative to L the benchmark's peak is 0.05738, the stubby's 0.06381
//! St Venant-Kirchhoff peak |u_y|: benchmark 0.5738206 m (-3.2e-5 against the stretch law),
//! stubby 0.0622014 m (-2.51 %)
//! ```
//!
//! The benchmark's geometrically exact peak is 0.573839 m at 6.7621 s: every pair of meshes
//! from 16 segments on extrapolates to it within 1e-7 m (0.5738389 to 0.5738390), and the
//! integration error is below 4e-9 m (the rtol 1e-10 line: 3.3e-9). It includes the beam's shear flexibility (+4.1e-5 m), its axial stretch and the
//! rotary inertia of its sections, which shear-rigid, inextensible references leave out; the
//! shear-rigid value, 0.5737981 m, is what a shear-rigid but extensible code should approach.
//! The stubby beam (`flexbeam_testkit::reissner::stubby_params`, shear flexibility 3.1 % of
//! the bending flexibility under a tip load) runs the benchmark's manoeuvre with times scaled
//! by the ratio of bending time scales; its peak, 6.4 % of its length against the benchmark's
//! 5.7 %, is 5.0 % larger than its shear-rigid counterpart's.
//!
//! The same rods of a St Venant-Kirchhoff material (`MaterialLaw::GreenLagrange`, the law of
//! the project's model 4) differ by -3.2e-5 on the benchmark, whose strains are of order 1e-4,
//! and by -2.5 % on the stubby beam, whose root the centrifugal load stretches by about 5 %.
//!
//! The reference is a second-order system with the identity for its mass, and its velocities'
//! error weights are floored at the rounding noise of its accelerations as the solvers do for
//! every such system (the `noise` module of `beam_runtime::solvers`). Before the floor reached
//! identity masses (this example at commit 7450dc7) the runs took about twice the steps
//! (benchmark, 128 segments: 693 instead of 345), the integration error was 5.8e-10 m, and the
//! stubby beam's 128-segment run took about 900 or about 2,000 steps depending on rounding
//! (1,955 there): in the longer runs, after the spin-up ended,
//! Radau IIA's Newton increments stopped shrinking at the noise and about a thousand iterations
//! failed. It now takes 843 to 845, whatever the rounding.
//!
//! Peaks are refined between output samples (`flexbeam_testkit::reissner::peak_tip_uy`);
//! "sampled" is the largest sample on the output grid (0.01 s for the benchmark, scaled with the
//! manoeuvre for the stubby beam) that a fixed grid would report.

use std::time::Instant;

use flexbeam::{BeamParams, Rotation};
use flexbeam_testkit::reissner::{
    benchmark_rotation, bending_time_scale, observed_order, richardson, shear_stiffened,
    similar_spin_up, spin_up_peak, stubby_params, MaterialLaw, PeakOptions, TipPeak,
    BENCHMARK_T_END,
};

/// Runs the reference at each segment count and prints peak, time, extrapolation and cost;
/// returns the peaks.
fn study(
    title: &str,
    params: BeamParams,
    law: MaterialLaw,
    rotation: &Rotation,
    t_end: f64,
    segments: &[usize],
    options: &PeakOptions,
) -> Result<Vec<TipPeak>, flexbeam::Error> {
    println!("\n{title}");
    println!(
        "{:>8} {:>12} {:>10} {:>12} {:>14} {:>7} {:>8}",
        "segments", "peak |u_y|", "t_peak", "sampled", "extrapolated", "steps", "seconds"
    );
    let mut peaks: Vec<TipPeak> = Vec::new();
    for &n in segments {
        let start = Instant::now();
        let p = spin_up_peak(params, law, rotation.clone(), n, t_end, options)?;
        let seconds = start.elapsed().as_secs_f64();
        let extrapolated = peaks
            .last()
            .map(|c| format!("{:.7}", richardson(c.peak, p.peak, 2.0)))
            .unwrap_or_default();
        println!(
            "{n:>8} {:>12.7} {:>10.5} {:>12.7} {extrapolated:>14} {:>7} {seconds:>8.2}",
            p.peak, p.time, p.sampled_peak, p.stats.steps
        );
        peaks.push(p);
    }
    if let [.., a, b, c] = peaks.as_slice() {
        println!(
            "observed order from the last three: {:.3}",
            observed_order(a.peak, b.peak, c.peak)
        );
    }
    Ok(peaks)
}

fn main() -> Result<(), flexbeam::Error> {
    let options = PeakOptions::default();
    println!(
        "Radau IIA 5, rtol {:e}, atol {:e}; first pass every {} s, peak refined between samples",
        options.rtol, options.atol, options.output_step
    );

    let benchmark = BeamParams::default();
    let peaks = study(
        "benchmark: L = 10 m, spin-up to 6 rad/s over 15 s, t in [0, 15.2]",
        benchmark,
        MaterialLaw::Stretch,
        &benchmark_rotation(),
        BENCHMARK_T_END,
        &[16, 32, 64, 128],
        &options,
    )?;
    // The integration error at these settings, against a ten times tighter tolerance.
    let tight = PeakOptions {
        rtol: options.rtol / 10.0,
        atol: options.atol / 10.0,
        ..options
    };
    let p32 = spin_up_peak(
        benchmark,
        MaterialLaw::Stretch,
        benchmark_rotation(),
        32,
        BENCHMARK_T_END,
        &tight,
    )?;
    println!(
        "32 segments at rtol {:e}: {:.8} (difference {:.1e})",
        tight.rtol,
        p32.peak,
        p32.peak - peaks[1].peak
    );
    // Shear-rigid codes (the discrete elastica, Euler-Bernoulli elements) answer this limit.
    let rigid_benchmark = study(
        "benchmark, shear-rigid (kappa G A x 1e4)",
        shear_stiffened(benchmark, 1e4),
        MaterialLaw::Stretch,
        &benchmark_rotation(),
        BENCHMARK_T_END,
        &[32, 64, 128],
        &options,
    )?;

    let stubby = stubby_params();
    let (rotation, t_end) = similar_spin_up(&stubby);
    let scale = bending_time_scale(&stubby) / bending_time_scale(&benchmark);
    let title = format!(
        "stubby: L = 1 m, 0.1 x 0.2 m section, spin-up to {:.1} rad/s over {:.5} s (the \
         benchmark's, times scaled by {scale:.5}), t in [0, {t_end:.5}]",
        6.0 / scale,
        15.0 * scale
    );
    // The output grid scaled with the manoeuvre, so that it resolves the motion as 0.01 s
    // does the benchmark's.
    let stubby_options = PeakOptions {
        output_step: options.output_step * scale,
        ..options
    };
    let shear = study(
        &title,
        stubby,
        MaterialLaw::Stretch,
        &rotation,
        t_end,
        &[16, 32, 64, 128],
        &stubby_options,
    )?;
    let rigid = study(
        "stubby, shear-rigid (kappa G A x 1e4), same manoeuvre",
        shear_stiffened(stubby, 1e4),
        MaterialLaw::Stretch,
        &rotation,
        t_end,
        &[16, 32, 64, 128],
        &stubby_options,
    )?;
    // The same two beams of a St Venant-Kirchhoff material: the law of model 4.
    let mut svk = Vec::new();
    for (title, params, rotation, t_end, options) in [
        (
            "benchmark",
            benchmark,
            benchmark_rotation(),
            BENCHMARK_T_END,
            &options,
        ),
        ("stubby", stubby, rotation, t_end, &stubby_options),
    ] {
        let title = format!("{title}, St Venant-Kirchhoff law");
        let peaks = study(
            &title,
            params,
            MaterialLaw::GreenLagrange,
            &rotation,
            t_end,
            &[32, 64, 128],
            options,
        )?;
        svk.push(richardson(peaks[1].peak, peaks[2].peak, 2.0));
    }
    let (s, r) = (&shear[2..], &rigid[2..]);
    let (es, er) = (
        richardson(s[0].peak, s[1].peak, 2.0),
        richardson(r[0].peak, r[1].peak, 2.0),
    );
    let (eb, ebr) = (
        richardson(peaks[2].peak, peaks[3].peak, 2.0),
        richardson(rigid_benchmark[1].peak, rigid_benchmark[2].peak, 2.0),
    );
    println!(
        "\nbenchmark peak |u_y|: {eb:.7} m with shear, {ebr:.7} m shear-rigid: shear adds \
         {:.1e} m ({:.4} %)",
        eb - ebr,
        100.0 * (eb / ebr - 1.0)
    );
    println!(
        "stubby peak |u_y|: {es:.7} m with shear, {er:.7} m shear-rigid: shear adds {:.2} %; \
         relative to L the benchmark's peak is {:.5}, the stubby's {:.5}",
        100.0 * (es / er - 1.0),
        eb / benchmark.length,
        es / stubby.length
    );
    let (ebs, ess) = (svk[0], svk[1]);
    println!(
        "St Venant-Kirchhoff peak |u_y|: benchmark {ebs:.7} m ({:+.1e} against the stretch \
         law), stubby {ess:.7} m ({:+.2} %)",
        ebs / eb - 1.0,
        100.0 * (ess / es - 1.0)
    );
    Ok(())
}
