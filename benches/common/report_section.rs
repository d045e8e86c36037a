//! `report/performance.md`, written in named sections by the benchmarks (`cargo bench --bench
//! solvers`, section `scaling`; `cargo run --release -p bench-peer`, section `peer`), so that
//! each run replaces its own section and leaves the other's.

use std::path::Path;

/// Replaces (or appends) the section between `<!-- begin NAME -->` and `<!-- end NAME -->` of
/// `performance.md` in `report_dir`.
pub fn write_section(report_dir: &Path, name: &str, body: &str) {
    let _ = std::fs::create_dir_all(report_dir);
    let path = report_dir.join("performance.md");
    let old = std::fs::read_to_string(&path).unwrap_or_else(|_| {
        "# flexbeam performance\n\nWritten by `cargo bench --bench solvers` (section `scaling`) and `cargo run --release -p bench-peer` (section `peer`).\n".to_string()
    });
    let (b, e) = (
        format!("<!-- begin {name} -->"),
        format!("<!-- end {name} -->"),
    );
    let block = format!("{b}\n{body}\n{e}");
    let new = match (old.find(&b), old.find(&e)) {
        (Some(i), Some(j)) if j > i => format!("{}{}{}", &old[..i], block, &old[j + e.len()..]),
        _ => format!("{}\n\n{}\n", old.trim_end(), block),
    };
    std::fs::write(&path, new).expect("write report/performance.md");
    println!("wrote {}", path.display());
}
