//! Run health (`Run::warnings`): a result that integrated but cannot be the motion of an elastic
//! beam says so. Model 1 on the paper's spin-up has no geometric stiffening, turns unstable once
//! the rate exceeds its first bending frequency, and its tip leaves for 2e11 m; model 3 on the
//! same scene is plausible.

use flexbeam::prelude::*;
use flexbeam::Warning;
use flexbeam_testkit::scene;

beam_system! {
    struct Model1 {
        elements: 4,
        geometric_order: 0,
    }
    struct Model3 {
        elements: 4,
        membrane: averaged,
    }
}

#[test]
fn model1_on_the_spin_up_is_flagged() {
    let run = Model1::default().simulate(scene::span()).unwrap();
    let w = run.warnings();
    assert!(
        matches!(w.first(), Some(Warning::TipBeyondLength { largest, .. }) if *largest > 1e9),
        "{w:?}"
    );
    println!("{}", w[0]);
}

#[test]
fn model3_on_the_spin_up_is_plausible() {
    let run = Model3::default().simulate(scene::span()).unwrap();
    assert!(run.warnings().is_empty(), "{:?}", run.warnings());
}
