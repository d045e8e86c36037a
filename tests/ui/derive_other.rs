// The struct holds the assembled beam, which implements `Clone` and `Debug` only: another
// derive is refused at its path rather than failing inside the generated code, and so is a
// `repr` (a packed field cannot be borrowed). A primitive type's name is refused at the name.
flexbeam::beam_system! {
    #[derive(Clone, Debug, PartialEq)]
    pub struct Blade {
        elements: 2,
    }
    #[allow(non_camel_case_types)]
    pub struct f64 {
        elements: 2,
    }
    #[repr(packed)]
    pub struct Packed {
        elements: 2,
    }
}

fn main() {
    let _ = Blade::default();
}
