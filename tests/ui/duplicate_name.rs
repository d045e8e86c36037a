flexbeam::beam_system! {
    struct Blade {
        elements: 4,
    }
    struct Blade {
        elements: 2,
    }
}

fn main() {
    let _ = Blade::default();
}
