// A `cfg` on one system would leave its kernel and impls behind when it is off; a `cfg_attr`
// is fine unless it applies a `cfg` or derives `Default`.
flexbeam::beam_system! {
    #[cfg(feature = "big_blades")]
    pub struct Big {
        elements: 64,
    }
    #[cfg_attr(all(), doc = "A documented blade.")]
    pub struct Documented {
        elements: 2,
    }
    #[cfg_attr(all(), cfg(any()))]
    pub struct Hidden {
        elements: 2,
    }
    #[cfg_attr(all(), derive(Clone, Default))]
    pub struct Derived {
        elements: 2,
    }
    #[cfg_attr(all(), cfg_attr(all(), cfg(any())))]
    pub struct Nested {
        elements: 2,
    }
}

fn main() {
    let _ = Documented::default();
}
