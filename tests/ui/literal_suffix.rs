// A type suffix would be ignored: the macro reads the number.
flexbeam::beam_system! {
    struct Blade {
        elements: 4u8,
        geometric_order: 2f32,
        youngs_modulus: 7e10f32,
    }
}

fn main() {}
