// Above the supported limit of 4096 elements, and a literal beyond u64.
flexbeam::beam_system! {
    struct Blade {
        elements: 4097,
    }
    struct Huge {
        elements: 99999999999999999999,
    }
}

fn main() {}
