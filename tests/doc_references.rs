//! Every reference to a repository file in the repository's own text points at a file that
//! exists, and every section a document is cited by (`FORMULATION.md §3`) is a heading in it.
//!
//! Scanned: the `*.rs`, `*.md` and `*.toml` files under the repository root, except `target/`,
//! `.git/` and the generated `report/`. Recognised as references:
//!
//! - Markdown links `[text](target)` whose target is a relative path (it contains a `/` or ends in
//!   a file extension; URLs, `#anchors` and rustdoc intra-doc paths such as `Self::solve` are not
//!   files);
//! - path-like tokens, backticked or bare, ending in `.md`, `.rs`, `.toml` or `.csv`, that contain
//!   a `/` (`beam-runtime/src/system.rs`, `tests/ui/*.rs`, `tip_{a,b}.csv`) or that are a
//!   root-level document name in capitals (`README.md`, `FORMULATION.md`); a bare lower-case
//!   name such as `lib.rs` says nothing about where the file is, and is not checked.
//!
//! A path resolves against the directory of the file that mentions it and each of that
//! directory's ancestors up to the repository root (so a crate's docs may name the files of its
//! own `tests/` directory, and any file may name a path from the root). `*` matches within one path
//! component and `{a,b}` expands to alternatives.
//!
//! A reference followed by a section mark (`§4`, `§§2-3`, `§3-4`) must also name sections that
//! exist: the document needs a heading whose text starts with that number (`## 4. ...`).
//!
//! Outputs that programs of the repository write when they run are not in a checkout; they are
//! accepted only through the allow-lists [`GENERATED`] and [`WRITTEN_BY_PROGRAMS`] below, and a
//! `report/` file only if the program that writes the report names it.

use std::collections::BTreeSet;
use std::fs;
use std::path::{Component, Path, PathBuf};

/// Extensions of the files that are scanned.
const SCANNED: [&str; 3] = ["rs", "md", "toml"];

/// Extensions of path-like tokens that count as references.
const REFERENCED: [&str; 4] = ["md", "rs", "toml", "csv"];

/// Extensions that make a Markdown link target a file (with or without a `/`).
const LINKED: [&str; 10] = [
    "md", "rs", "toml", "csv", "svg", "png", "txt", "json", "stderr", "html",
];

/// Directories that are not scanned: build output, git's store, the generated report.
const SKIPPED_DIRS: [&str; 3] = ["target", ".git", "report"];

/// Generated outputs: path prefixes that programs of the repository write when they run, so
/// that a reference to them is expected to be missing from a checkout.
const GENERATED: [(&str, &str); 2] = [
    // `cargo run --release --example paper` writes `report/index.md` and the tables, CSV files
    // and figures it links; `cargo bench --bench solvers` and `cargo run --release -p
    // bench-peer` write `report/performance.md` (through the test kit's `report` module). A
    // `report/` reference must name a file that one of the writers in `REPORT_WRITERS` names.
    ("report/", "written by the paper example and the benchmarks"),
    // Cargo's build directory, where the examples also put their outputs
    // (`target/spin_up/...`, `target/free_hub/...`).
    ("target/", "build output, and the examples' CSV output"),
];

/// File names that a user's program writes in its working directory, as the README's example
/// does with `run.tip().write_csv("tip.csv")`: a reference whose file name is one of these is a
/// program's output, not a repository file.
const WRITTEN_BY_PROGRAMS: [&str; 1] = ["tip.csv"];

/// Sources of the programs that write `report/` (directories or files relative to the root): a
/// `report/` reference is accepted when one of them has its file name, or for a figure its
/// stem, as a string literal.
const REPORT_WRITERS: [&str; 5] = [
    "examples/paper",
    "examples/wind_turbine_blade.rs",
    "benches",
    "bench-peer/src",
    "testkit/src",
];

/// Markdown links in these sources are text of `report/index.md`, which the paper example
/// writes; their relative targets resolve inside `report/`.
const REPORT_TEXT_SOURCES: [&str; 1] = ["examples/paper/"];

/// What kind of reference a token is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    /// A Markdown link target.
    Link,
    /// A path-like token in running text or code.
    Path,
}

/// One reference found in a text.
#[derive(Clone, Debug, PartialEq, Eq)]
struct Reference {
    /// 1-based line number.
    line: usize,
    /// The path as written (without a `#fragment`).
    target: String,
    kind: Kind,
    /// Section numbers cited right after the reference (`§2-3` gives 2 and 3).
    sections: Vec<u32>,
}

fn is_path_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.' | '/' | '*')
}

fn extension(path: &str) -> Option<&str> {
    let name = path.rsplit('/').next()?;
    let (stem, ext) = name.rsplit_once('.')?;
    (!stem.is_empty() && !ext.is_empty()).then_some(ext)
}

/// Whether `name` (no `/`) is a root-level document name in capitals, like `README.md`.
fn is_root_document(name: &str) -> bool {
    match name.strip_suffix(".md") {
        Some(stem) => {
            stem.chars().any(|c| c.is_ascii_uppercase())
                && stem
                    .chars()
                    .all(|c| c.is_ascii_uppercase() || c.is_ascii_digit() || c == '_' || c == '-')
        }
        None => false,
    }
}

/// Section numbers cited at the start of `rest`: `§4`, `§§2-3`, `§3-4`, `§ 5` (ranges with `-`
/// or an en dash).
fn sections_after(rest: &str) -> Vec<u32> {
    let rest = rest.trim_start_matches([' ', '\u{a0}']);
    let Some(rest) = rest.strip_prefix('§') else {
        return Vec::new();
    };
    let rest = rest.strip_prefix('§').unwrap_or(rest).trim_start();
    let number = |s: &str| -> (Option<u32>, usize) {
        let digits: String = s.chars().take_while(|c| c.is_ascii_digit()).collect();
        (digits.parse().ok(), digits.len())
    };
    let (Some(first), len) = number(rest) else {
        return Vec::new();
    };
    let after = &rest[len..];
    let last = after
        .strip_prefix('-')
        .or_else(|| after.strip_prefix('\u{2013}'))
        .and_then(|s| number(s).0)
        .filter(|&l| l >= first && l - first < 20);
    (first..=last.unwrap_or(first)).collect()
}

/// Expands `{a,b}` groups into alternatives.
fn expand_braces(s: &str) -> Vec<String> {
    let Some(open) = s.find('{') else {
        return vec![s.to_string()];
    };
    let Some(close) = s[open..].find('}').map(|c| open + c) else {
        return vec![s.to_string()];
    };
    let (head, body, tail) = (&s[..open], &s[open + 1..close], &s[close + 1..]);
    body.split(',')
        .flat_map(|alt| expand_braces(&format!("{head}{alt}{tail}")))
        .collect()
}

/// The path-like token that ends at byte `end` of `line` (exclusive), reading backwards over
/// path characters and `{..}` groups. Returns its start.
fn token_start(line: &str, end: usize) -> usize {
    let bytes = line.as_bytes();
    let mut start = end;
    while start > 0 {
        let c = bytes[start - 1] as char;
        if is_path_char(c) {
            start -= 1;
        } else if c == '}' {
            match line[..start - 1].rfind('{') {
                Some(open) if !line[open..start].contains([' ', '"']) => start = open,
                _ => break,
            }
        } else {
            break;
        }
    }
    start
}

/// The references in `text`.
fn references(text: &str) -> Vec<Reference> {
    let mut out = Vec::new();
    for (index, line) in text.lines().enumerate() {
        let number = index + 1;
        // Markdown links.
        let mut from = 0;
        while let Some(pos) = line[from..].find("](") {
            let open = from + pos + 2;
            from = open;
            let Some(len) = line[open..].find(')') else {
                break;
            };
            let raw = &line[open..open + len];
            let target = raw.split(['#', '?']).next().unwrap_or("");
            let is_file = !target.is_empty()
                && !target.contains("::")
                && !target.contains(':')
                && !target.starts_with('/')
                && target.chars().all(is_path_char)
                && (target.contains('/') || extension(target).is_some_and(|e| LINKED.contains(&e)));
            if is_file {
                out.push(Reference {
                    line: number,
                    target: target.to_string(),
                    kind: Kind::Link,
                    sections: sections_after(&line[open + len + 1..]),
                });
            }
        }
        // Path-like tokens: find each `.ext` that ends a word.
        for ext in REFERENCED {
            let pattern = format!(".{ext}");
            let mut from = 0;
            while let Some(pos) = line[from..].find(&pattern) {
                let dot = from + pos;
                let end = dot + pattern.len();
                from = end;
                if line[end..]
                    .chars()
                    .next()
                    .is_some_and(|c| c.is_ascii_alphanumeric() || c == '_')
                {
                    continue;
                }
                let start = token_start(line, dot);
                let token = &line[start..end];
                // A link target already counted, a URL, an absolute path or a bare dot.
                let before = line[..start].chars().last();
                if before == Some('(') && line[..start].ends_with("](")
                    || before == Some(':')
                    || token.starts_with('/')
                    || token.starts_with('.')
                        && !token.starts_with("./")
                        && !token.starts_with("../")
                {
                    continue;
                }
                let token = token.strip_prefix("./").unwrap_or(token);
                let counts = if token.contains('/') {
                    extension(token).is_some()
                } else {
                    is_root_document(token)
                };
                // A link's text often repeats its target, `[README.md](README.md)`: one reference.
                let after = line[end..].trim_start_matches('`');
                let repeated = after
                    .strip_prefix("](")
                    .is_some_and(|t| t.starts_with(token));
                if counts && !repeated {
                    out.push(Reference {
                        line: number,
                        target: token.to_string(),
                        kind: Kind::Path,
                        sections: sections_after(&line[end..]),
                    });
                }
            }
        }
    }
    out
}

/// `path` with `.` and `..` components folded; `None` if it leaves the root.
fn normalize(path: &Path) -> Option<PathBuf> {
    let mut parts: Vec<&std::ffi::OsStr> = Vec::new();
    for c in path.components() {
        match c {
            Component::Normal(p) => parts.push(p),
            Component::CurDir => {}
            Component::ParentDir => {
                parts.pop()?;
            }
            _ => return None,
        }
    }
    Some(parts.iter().collect())
}

/// Whether `name` matches the pattern `pattern`, `*` standing for any run of characters.
fn wildcard(pattern: &str, name: &str) -> bool {
    match pattern.split_once('*') {
        None => pattern == name,
        Some((head, tail)) => {
            name.starts_with(head)
                && (0..=name.len() - head.len()).any(|i| wildcard(tail, &name[head.len() + i..]))
        }
    }
}

/// Whether the repository-relative `path` (possibly with `*` in its components) names a file or
/// directory of `files` (all repository files, relative, `/`-separated).
fn exists(path: &str, files: &BTreeSet<String>) -> bool {
    if files.contains(path) {
        return true;
    }
    let dir = format!("{path}/");
    if files
        .range(dir.clone()..)
        .next()
        .is_some_and(|f| f.starts_with(&dir))
    {
        return true;
    }
    if !path.contains('*') {
        return false;
    }
    let pattern: Vec<&str> = path.split('/').collect();
    files.iter().any(|f| {
        let parts: Vec<&str> = f.split('/').collect();
        parts.len() >= pattern.len()
            && pattern.iter().zip(&parts).all(|(p, n)| wildcard(p, n))
            && (parts.len() == pattern.len() || !pattern.last().unwrap().contains('.'))
    })
}

/// The repository-relative candidates for `target` mentioned in the file `source` (relative):
/// against the source's directory and each ancestor up to the root.
fn candidates(source: &str, target: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut dir = Path::new(source).parent();
    while let Some(d) = dir {
        if let Some(p) = normalize(&d.join(target)) {
            let p = p.to_string_lossy().replace('\\', "/");
            if !out.contains(&p) {
                out.push(p);
            }
        }
        dir = d.parent();
    }
    out
}

/// Reads a repository file (relative path).
type Reader = Box<dyn Fn(&str) -> Option<String>>;

/// The repository as the checks see it: its files and the texts of the report's writers.
struct Repo {
    files: BTreeSet<String>,
    /// String literals (without quotes) of the sources in [`REPORT_WRITERS`].
    report_names: BTreeSet<String>,
    /// Reads a repository file (relative path), for section headings.
    read: Reader,
}

/// The headings' leading section numbers of a Markdown text (`## 3. Energies` gives 3).
fn section_numbers(text: &str) -> BTreeSet<u32> {
    let mut fenced = false;
    let mut out = BTreeSet::new();
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
        }
        if fenced || !line.starts_with('#') {
            continue;
        }
        let title = line.trim_start_matches('#').trim_start();
        let digits: String = title.chars().take_while(|c| c.is_ascii_digit()).collect();
        if let Ok(n) = digits.parse() {
            out.insert(n);
        }
    }
    out
}

/// The string literals of a Rust source (simple scan: `"..."` with `\"` escapes).
fn string_literals(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut chars = text.chars();
    while let Some(c) = chars.next() {
        if c != '"' {
            continue;
        }
        let mut s = String::new();
        let mut escaped = false;
        for c in chars.by_ref() {
            match (escaped, c) {
                (false, '\\') => escaped = true,
                (false, '"') => break,
                _ => {
                    escaped = false;
                    s.push(c);
                }
            }
        }
        out.push(s);
    }
    out
}

/// The problems with one reference of the file `source`, as messages.
fn check(repo: &Repo, source: &str, r: &Reference) -> Option<String> {
    let here = || format!("{source}:{} -> {}", r.line, r.target);
    // Links in the report's text resolve inside report/.
    let target = if r.kind == Kind::Link
        && !r.target.contains('/')
        && REPORT_TEXT_SOURCES.iter().any(|p| source.starts_with(p))
    {
        format!("report/{}", r.target)
    } else {
        r.target.clone()
    };
    let mut problems = Vec::new();
    for path in expand_braces(&target) {
        let name = path.rsplit('/').next().unwrap_or(&path);
        if WRITTEN_BY_PROGRAMS.contains(&name) {
            continue;
        }
        if let Some((prefix, _why)) = GENERATED.iter().find(|(p, _)| path.starts_with(p)) {
            if *prefix == "report/" {
                let stem = name.rsplit_once('.').map_or(name, |(s, _)| s);
                let figure = matches!(extension(name), Some("svg" | "png"));
                if !(repo.report_names.contains(name) || figure && repo.report_names.contains(stem))
                {
                    problems.push(format!(
                        "{}: `{name}` is not written by the report's programs ({})",
                        here(),
                        REPORT_WRITERS.join(", ")
                    ));
                }
            }
            continue;
        }
        let found = candidates(source, &path)
            .into_iter()
            .find(|c| exists(c, &repo.files));
        match found {
            None => problems.push(format!("{} (missing: {path})", here())),
            Some(file) if !r.sections.is_empty() => {
                let have = (repo.read)(&file)
                    .map(|t| section_numbers(&t))
                    .unwrap_or_default();
                for s in &r.sections {
                    if !have.contains(s) {
                        problems.push(format!("{} §{s} (no section {s} in {file})", here()));
                    }
                }
            }
            Some(_) => {}
        }
    }
    (!problems.is_empty()).then(|| problems.join("\n"))
}

/// Every file under `root` (relative, `/`-separated), skipping [`SKIPPED_DIRS`].
fn walk(root: &Path) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    let mut stack = vec![root.to_path_buf()];
    while let Some(dir) = stack.pop() {
        let Ok(entries) = fs::read_dir(&dir) else {
            continue;
        };
        for entry in entries.flatten() {
            let path = entry.path();
            let name = entry.file_name().to_string_lossy().into_owned();
            let Ok(kind) = entry.file_type() else {
                continue;
            };
            if kind.is_dir() {
                if !SKIPPED_DIRS.contains(&name.as_str()) {
                    stack.push(path);
                }
            } else if let Ok(rel) = path.strip_prefix(root) {
                out.insert(rel.to_string_lossy().replace('\\', "/"));
            }
        }
    }
    out
}

fn repository() -> (PathBuf, Repo) {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let files = walk(&root);
    let mut report_names = BTreeSet::new();
    for f in &files {
        if f.ends_with(".rs")
            && REPORT_WRITERS
                .iter()
                .any(|w| f == w || f.starts_with(&format!("{w}/")))
        {
            if let Ok(text) = fs::read_to_string(root.join(f)) {
                report_names.extend(string_literals(&text));
            }
        }
    }
    let base = root.clone();
    let read = Box::new(move |rel: &str| fs::read_to_string(base.join(rel)).ok());
    (
        root,
        Repo {
            files,
            report_names,
            read,
        },
    )
}

#[test]
fn every_reference_resolves() {
    let (root, repo) = repository();
    let mut problems = Vec::new();
    let mut scanned = 0;
    let mut found = 0;
    for file in &repo.files {
        if !extension(file).is_some_and(|e| SCANNED.contains(&e)) {
            continue;
        }
        // Non-UTF-8 files are not text this test can read.
        let Ok(text) = fs::read_to_string(root.join(file)) else {
            continue;
        };
        scanned += 1;
        for r in references(&text) {
            found += 1;
            problems.extend(check(&repo, file, &r));
        }
    }
    assert!(scanned > 50, "only {scanned} files scanned under {root:?}");
    assert!(
        found > 30,
        "only {found} references found: is the scanner broken?"
    );
    assert!(
        problems.is_empty(),
        "{} broken reference(s) (file:line -> target):\n{}",
        problems.len(),
        problems.join("\n")
    );
}

/// A fixture text: written with `~` for `.`, so that this file does not itself contain the
/// (partly broken) references its tests feed to the scanner.
fn fixture(text: &str) -> String {
    text.replace('~', ".")
}

/// A repository of a few files, for the checks of the scanner itself.
fn synthetic() -> Repo {
    let files: BTreeSet<String> = [
        "README~md",
        "FORMULATION~md",
        "beam-runtime/src/solvers/mod~rs",
        "beam-runtime/tests/solvers_alloc~rs",
        "tests/ui/elements_zero~rs",
        "examples/paper/main~rs",
    ]
    .iter()
    .map(|s| fixture(s))
    .collect();
    let report_names = ["table2~md", "figure3", "index~md"]
        .iter()
        .map(|s| fixture(s))
        .collect();
    Repo {
        files,
        report_names,
        read: Box::new(|rel: &str| {
            (rel == fixture("FORMULATION~md"))
                .then(|| "# F\n\n## 1. Frames\n\n## 2. Shape\n".into())
        }),
    }
}

fn problems_in(repo: &Repo, source: &str, text: &str) -> Vec<String> {
    references(&fixture(text))
        .iter()
        .filter_map(|r| check(repo, &fixture(source), r))
        .collect()
}

#[test]
fn scanner_reports_a_broken_reference() {
    let repo = synthetic();
    let text = fixture("see docs/NOPE~md for the details");
    let refs = references(&text);
    assert_eq!(refs.len(), 1, "{refs:?}");
    assert_eq!(refs[0].target, fixture("docs/NOPE~md"));
    let problems = problems_in(&repo, "src/lib~rs", &text);
    assert_eq!(
        problems,
        [fixture(
            "src/lib~rs:1 -> docs/NOPE~md (missing: docs/NOPE~md)"
        )]
    );

    // A Markdown link, on the second line.
    let problems = problems_in(&repo, "README~md", "ok line\n[the design](DESIGN~md)");
    assert_eq!(problems.len(), 1, "{problems:?}");
    assert!(
        problems[0].starts_with(&fixture("README~md:2 -> DESIGN~md")),
        "{problems:?}"
    );

    // A root-level document name in capitals is a reference wherever it is mentioned, and a
    // link whose text repeats its target is one reference.
    assert_eq!(
        problems_in(&repo, "beam-runtime/src/lib~rs", "// see `NOTES~md`").len(),
        1
    );
    assert_eq!(references(&fixture("[NOTES~md](NOTES~md)")).len(), 1);
}

#[test]
fn scanner_accepts_what_exists_and_what_is_generated() {
    let repo = synthetic();
    let text = "\
        //! (FORMULATION~md §2) `tests/solvers_alloc~rs` and tests/ui/*~rs, see README~md\n\
        //! [the suite](~~/tests/solvers_alloc~rs#L3), <https://example~org/x/README~md>\n\
        //! [`Options::x`](super::Options::x), a[i](t), lib~rs, `report/index~md`,\n\
        //! `target/run/tip_{a,b}~csv`, out/tip~csv, `mesh~len()` and FORMULATION~md §§1-2\n";
    let problems = problems_in(&repo, "beam-runtime/src/solvers/mod~rs", text);
    assert!(problems.is_empty(), "{problems:?}");
    let targets: Vec<String> = references(&fixture(text))
        .into_iter()
        .map(|r| r.target)
        .collect();
    for t in [
        "FORMULATION~md",
        "tests/solvers_alloc~rs",
        "tests/ui/*~rs",
        "README~md",
    ] {
        assert!(
            targets.contains(&fixture(t)),
            "{t} not found in {targets:?}"
        );
    }
    assert!(!targets
        .iter()
        .any(|t| t.contains("example") || *t == fixture("lib~rs")));
    // Links in the paper example are text of the report: they resolve in report/, and must be
    // files the example writes.
    let report = "\"[`table2~md`](table2~md), [`figure3~svg`](figure3~svg)\"";
    assert!(problems_in(&repo, "examples/paper/main~rs", report).is_empty());
    let unwritten = "\"[`table9~md`](table9~md)\" and `report/nope~csv`";
    assert_eq!(
        problems_in(&repo, "examples/paper/main~rs", unwritten).len(),
        2
    );
}

#[test]
fn sections_must_exist() {
    let repo = synthetic();
    assert_eq!(sections_after(" §4, then"), vec![4]);
    assert_eq!(sections_after(" §§2-3"), vec![2, 3]);
    assert_eq!(sections_after(" §3\u{2013}5"), vec![3, 4, 5]);
    assert!(sections_after(" and §4").is_empty());
    let text = "FORMULATION~md §2, FORMULATION~md §§1-3";
    let problems = problems_in(&repo, "beam-macros/src/energy~rs", text);
    assert_eq!(problems.len(), 1, "{problems:?}");
    assert!(problems[0].contains("§3 (no section 3"), "{problems:?}");
}

#[test]
fn helpers() {
    assert_eq!(
        expand_braces("tip_model{1,2,3}.csv"),
        ["tip_model1.csv", "tip_model2.csv", "tip_model3.csv"]
    );
    assert!(wildcard("*.rs", "elements_zero.rs") && !wildcard("*.rs", "elements_zero.stderr"));
    assert_eq!(
        candidates(
            &fixture("bench-peer/src/main~rs"),
            &fixture("~~/~~/benches/common/report_section~rs")
        )[0],
        fixture("benches/common/report_section~rs")
    );
    assert!(is_root_document("FORMULATION.md") && !is_root_document("index.md"));
    assert_eq!(
        section_numbers("# T\n## 1. A\n```\n## 9. not a heading\n```\n### 2 B\n"),
        BTreeSet::from([1, 2])
    );
}
