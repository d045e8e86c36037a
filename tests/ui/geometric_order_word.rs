// Model 4 is spelt `full`; a near miss gets the suggestion.
flexbeam::beam_system! {
    struct Blade {
        elements: 4,
        geometric_order: ful,
    }
}

fn main() {}
