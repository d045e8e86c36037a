// Damping is `none` or `rayleigh(a, b)`: a bare number, a wrong arity, negative factors and
// misspelt laws (with the nearer law suggested).
flexbeam::beam_system! {
    struct Bare {
        elements: 4,
        damping: 0.01,
    }
    struct Arity {
        elements: 4,
        damping: rayleigh(0.01),
    }
    struct Negative {
        elements: 4,
        damping: rayleigh(0.01, -1e-4),
    }
    struct Misspelt {
        elements: 4,
        damping: raleigh(0.1, 0.0),
    }
    struct MisspeltNone {
        elements: 4,
        damping: non,
    }
}

fn main() {}
