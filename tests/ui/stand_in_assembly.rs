// A failed declaration's stand-in has the assembly of the kind it asks for, so that code
// configuring it reports nothing beyond the declaration's own error, also when its settings
// do not parse.
use flexbeam::prelude::*;

fn hub_torque(_t: f64, _y: &[f64]) -> f64 {
    0.0
}

flexbeam::beam_system! {
    struct Spun {
        elements: 0,
    }
    struct Hub {
        elements: 0,
        rotation: free(hub_inertia = 2.0, torque = hub_torque),
    }
    struct Garbled {
        elements: 4 4,
        rotation: free(hub_inertia = 2.0, torque = hub_torque),
    }
    // A form the macro does not read (generics): the braces still say `rotation: free`.
    struct Generic<T> {
        elements: 2,
        rotation: free(hub_inertia = 2.0, torque = hub_torque),
    }
}

fn main() {
    let mut spun = Spun::default();
    let _ = spun.assembly_mut().set_gravity(Gravity { x: 0.0, y: -9.81 });
    let _ = spun.assembly().rotation();
    let mut hub = Hub::default();
    let _ = hub.assembly_mut().set_gravity(Gravity { x: 0.0, y: -9.81 });
    let _ = hub.assembly().hub();
    // Settings that do not parse: the tokens still say `rotation: free`.
    let _ = Garbled::default().assembly().hub();
    let _ = Generic::default().assembly().hub();
}
