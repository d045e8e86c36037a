// Generics, a tuple struct and a unit struct do not declare a system.
mod generic {
    flexbeam::beam_system! {
        struct Blade<T> {
            elements: 4,
        }
    }
}

mod tuple {
    flexbeam::beam_system! {
        struct Blade(f64);
    }
}

mod unit {
    flexbeam::beam_system! {
        struct Blade;
    }
}

fn main() {}
