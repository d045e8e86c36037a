flexbeam::beam_system! {
    struct Blade {
        elements: 4,
    }
    struct Blade {
        elements: 2,
    }
    // A raw identifier names the same type.
    struct r#Blade {
        elements: 3,
    }
}

fn main() {
    let _ = Blade::default();
}
