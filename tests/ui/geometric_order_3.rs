// Orders 0, 1, 2 are the paper's models 1, 2, 3; model 4 is spelt `full`, not 3.
flexbeam::beam_system! {
    struct Blade {
        elements: 4,
        geometric_order: 3,
    }
}

fn main() {}
