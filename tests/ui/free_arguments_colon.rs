// The free hub's arguments written like the settings, `name: value`, are refused at the `:`
// with the form they take, `name = value`.
fn idle(_t: f64, _y: &[f64]) -> f64 {
    0.0
}

flexbeam::beam_system! {
    struct Arm {
        elements: 2,
        rotation: free(hub_inertia: 2.5, torque: idle),
    }
}

fn main() {
    let _ = (Arm::default(), idle(0.0, &[]));
}
