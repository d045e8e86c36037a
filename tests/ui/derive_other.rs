// The struct holds the assembled beam, which implements `Clone` and `Debug` only: another
// derive is refused at its path rather than failing inside the generated code, and so is a
// `repr` (a packed field cannot be borrowed), also applied through `cfg_attr`. A primitive
// type's name is refused at the name. The stand-in for a refused declaration keeps its derives:
// printing it with `{:?}` adds no error.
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
    #[cfg_attr(all(), repr(packed))]
    pub struct CfgPacked {
        elements: 2,
    }
}

fn main() {
    println!("{:?}", Blade::default());
}
