// A type suffix would be ignored: the macro reads the number.
flexbeam::beam_system! {
    struct Blade {
        elements: 4u8,
        geometric_order: 2f32,
        youngs_modulus: 7e10f32,
    }
    struct Spinning {
        elements: 2,
        rotation: spin_up(6.0f32, 15.0),
    }
    struct Arm {
        elements: 2,
        rotation: free(hub_inertia = (2.5f64), torque = idle),
    }
}

fn idle(_t: f64, _y: &[f64]) -> f64 {
    0.0
}

fn main() {}
