// Generics, a where clause, a tuple struct and a unit struct do not declare a system; the other declarations
// of the invocation are expanded all the same, and the faulty ones get stand-ins.
flexbeam::beam_system! {
    struct Generic<T> {
        elements: 4,
    }
    struct Braced<const N: usize = { 3 }> {
        elements: 4,
    }
    struct Arrow<F: Fn() -> u8> {
        elements: 4,
    }
    struct Tuple(f64);
    struct Unit;
    struct NoSemicolon(f64)
    struct Where where f64: Copy {
        elements: 4,
    }
    struct Fine {
        elements: 2,
    }
}

fn main() {
    let _ = Fine::default();
    let _ = Braced::default();
    let _ = Arrow::default();
    let _ = Unit::default();
    let _ = NoSemicolon::default();
    let _ = Where::default();
}
