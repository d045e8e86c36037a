// Tokens between and after the declarations: one error each, and the declarations around
// them are kept (the uses of `Blade` and `Hub` in `main` need no error of their own).
flexbeam::beam_system! {
    pub struct Blade {
        elements: 4,
    };
    pub enum Rotor {
        elements: 2,
    }
    pub struct Hub {
        elements: 2,
    }
    extra tokens
}

fn main() {
    let _ = Blade::default();
    let _ = Hub::default();
}
