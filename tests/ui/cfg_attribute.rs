// A `cfg` on one system would leave its kernel and impls behind when it is off.
flexbeam::beam_system! {
    #[cfg(feature = "big_blades")]
    pub struct Big {
        elements: 64,
    }
}

fn main() {}
