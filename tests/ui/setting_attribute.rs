// A doc comment on a setting (it documents nothing: the settings are not fields) is refused at
// the comment, saying to write `//`.
flexbeam::beam_system! {
    struct Blade {
        /// Four elements.
        elements: 4,
    }
}

fn main() {
    let _ = Blade::default();
}
