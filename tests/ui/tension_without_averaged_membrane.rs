use flexbeam::beam_system;

beam_system! {
    // The paper's membrane has no single axial force per element to vary.
    struct Blade {
        elements: 4,
        geometric_order: full,
        tension: linear,
    }
}

fn main() {}
