// A system named against the naming convention, with the lint allowed on it, brings no warning
// of the generated code into a crate that denies warnings: the only error is the deliberate
// one in `main`.
#![deny(warnings)]

flexbeam::beam_system! {
    #[allow(non_camel_case_types)]
    pub struct my_blade {
        elements: 2,
    }
}

fn main() {
    let _: () = my_blade::default();
}
