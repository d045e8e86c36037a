// Settings that belong elsewhere are named with where they go: the free hub's arguments, the
// run-time fourth moment, and `custom`, the run-time rotation law's name (the macro's is
// `prescribed`). A literal below the normal range of f64 is refused as out of range.
fn law(t: f64) -> f64 {
    t
}

flexbeam::beam_system! {
    struct A {
        elements: 4,
        hub_inertia: 2.0,
        fourth_moment: 1e-9,
    }
    struct B {
        elements: 4,
        rotation: custom(law),
    }
    struct C {
        elements: 4,
        second_moment: 1e-310,
        order: 2,
    }
}

fn main() {
    let _ = (A::default(), B::default(), C::default(), law(0.0));
}
