//! The shape of `src/` (issue 19): no file over 900 lines, no function over
//! 150 lines unless a `// Long because:` comment just above it says why, no
//! lower layer importing a higher one, and `io` under 30 % of the lines.
//!
//! When this was written, `io/mission.rs` was 1399 lines (its
//! `parse_mission_reading` 577), `Simulator::run_in` 298 and io held
//! 32.4 % (40.6 % before the restructuring); none is left.

use std::fs;
use std::path::{Path, PathBuf};

const MAX_FILE_LINES: usize = 900;
const MAX_FN_LINES: usize = 150;
const MAX_IO_SHARE_PCT: f64 = 30.0;
const LONG_MARK: &str = "// Long because:";

/// Top-level modules, lowest layer first; modules of one layer may use
/// each other, a module may never use one of a higher layer.
const LAYERS: &[&[&str]] = &[
    &["model"],
    &["current"],
    &["plan", "sweep", "logs"],
    &["io"],
    &["render"],
    &["app"],
    &["cli"],
];

/// Every `.rs` file under `src/`, with its text, sorted by path.
fn sources() -> Vec<(PathBuf, String)> {
    fn walk(dir: &Path, out: &mut Vec<(PathBuf, String)>) {
        for e in fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|x| x == "rs") {
                let text = fs::read_to_string(&p).unwrap();
                out.push((p, text));
            }
        }
    }
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut out = Vec::new();
    walk(&src, &mut out);
    out.sort();
    assert!(out.len() > 50, "src/ has only {} files", out.len());
    out.into_iter()
        .map(|(p, t)| (p.strip_prefix(&src).unwrap().to_path_buf(), t))
        .collect()
}

/// The top-level module a file under `src/` belongs to (`None` for
/// `lib.rs` and `main.rs`).
fn top_module(rel: &Path) -> Option<String> {
    let mut parts = rel.components();
    let first = parts.next()?.as_os_str().to_str()?.to_string();
    if parts.next().is_some() {
        Some(first)
    } else {
        let stem = first.strip_suffix(".rs")?;
        (stem != "lib" && stem != "main").then(|| stem.to_string())
    }
}

/// If `line` starts a fn item (`pub(crate) const fn name(` ...), its name.
fn fn_name(line: &str) -> Option<&str> {
    let mut rest = line.trim_start();
    for prefix in [
        "pub(crate) ",
        "pub(super) ",
        "pub ",
        "const ",
        "async ",
        "unsafe ",
        "extern \"C\" ",
    ] {
        if let Some(r) = rest.strip_prefix(prefix) {
            rest = r;
        }
    }
    let rest = rest.strip_prefix("fn ")?;
    let end = rest.find(['(', '<'])?;
    let name = &rest[..end];
    (!name.is_empty() && name.chars().all(|c| c.is_alphanumeric() || c == '_')).then_some(name)
}

/// Length in lines of the fn starting at `lines[i]`: to the first later line
/// that is its indentation followed by `}`. `None` for a declaration
/// without a body (a trait method, an extern fn).
fn fn_length(lines: &[&str], i: usize) -> Option<usize> {
    let indent = &lines[i][..lines[i].len() - lines[i].trim_start().len()];
    // The signature runs to the first line with `{` (or `;`: no body).
    let open = (i..lines.len()).find(|&j| lines[j].contains('{') || lines[j].ends_with(';'))?;
    if !lines[open].contains('{') {
        return None;
    }
    if lines[open].trim_end().ends_with('}') {
        return Some(open - i + 1); // `fn f() -> u8 { 1 }`
    }
    let close = format!("{indent}}}");
    let end = (open + 1..lines.len()).find(|&j| lines[j] == close)?;
    Some(end - i + 1)
}

/// Whether the comment and attribute lines right above `lines[i]` hold the
/// mark that says why the fn is long.
fn marked_long(lines: &[&str], i: usize) -> bool {
    lines[..i]
        .iter()
        .rev()
        .map(|l| l.trim_start())
        .take_while(|l| l.starts_with("//") || l.starts_with("#["))
        .any(|l| l.starts_with(LONG_MARK))
}

/// Every fn over the limit without the mark: (file, line, name, length).
fn long_fns(files: &[(PathBuf, String)]) -> Vec<(String, usize, String, usize)> {
    let mut out = Vec::new();
    for (path, text) in files {
        let lines: Vec<&str> = text.lines().collect();
        for (i, l) in lines.iter().enumerate() {
            let Some(name) = fn_name(l) else { continue };
            let Some(n) = fn_length(&lines, i) else {
                continue;
            };
            if n > MAX_FN_LINES && !marked_long(&lines, i) {
                out.push((path.display().to_string(), i + 1, name.to_string(), n));
            }
        }
    }
    out
}

#[test]
fn no_source_file_is_over_900_lines() {
    let long: Vec<String> = sources()
        .iter()
        .map(|(p, t)| (p, t.lines().count()))
        .filter(|(_, n)| *n > MAX_FILE_LINES)
        .map(|(p, n)| format!("{}: {n} lines", p.display()))
        .collect();
    assert!(
        long.is_empty(),
        "files over {MAX_FILE_LINES} lines:\n{}",
        long.join("\n")
    );
}

#[test]
fn no_fn_is_over_150_lines_without_saying_why() {
    let long: Vec<String> = long_fns(&sources())
        .into_iter()
        .map(|(f, l, name, n)| format!("{f}:{l}: fn {name}: {n} lines"))
        .collect();
    assert!(
        long.is_empty(),
        "fns over {MAX_FN_LINES} lines with no `{LONG_MARK}` comment above:\n{}",
        long.join("\n")
    );
}

#[test]
fn the_fn_length_scan_measures_what_it_should() {
    // A scan that measured nothing would pass every tree: check it on text.
    let body = "        x += 1;\n".repeat(MAX_FN_LINES);
    let text = format!(
        "impl A {{\n    pub(crate) fn long<T>(\n        a: u8,\n    ) -> u8 {{\n{body}    }}\n\n    fn short() -> u8 {{ 1 }}\n}}\n\n// Long because: a reason.\n#[inline]\nfn marked() {{\n{body}}}\n\ntrait T {{\n    fn decl(&self);\n}}\n"
    );
    let files = vec![(PathBuf::from("x.rs"), text)];
    let found = long_fns(&files);
    assert_eq!(
        found,
        vec![("x.rs".to_string(), 2, "long".to_string(), MAX_FN_LINES + 4)]
    );
    let lines: Vec<&str> = files[0].1.lines().collect();
    let short = lines.iter().position(|l| l.contains("fn short")).unwrap();
    assert_eq!(fn_length(&lines, short), Some(1));
    let decl = lines.iter().position(|l| l.contains("fn decl")).unwrap();
    assert_eq!(fn_length(&lines, decl), None);
    let marked = lines
        .iter()
        .position(|l| l.starts_with("fn marked"))
        .unwrap();
    assert_eq!(fn_length(&lines, marked), Some(MAX_FN_LINES + 2));
    assert!(marked_long(&lines, marked));
}

/// Whether `line` names module `m` through `crate::` (`use crate::m::..`,
/// `crate::m::f()`, `use crate::m;`); comments do not count.
fn names_module(line: &str, m: &str) -> bool {
    let code = line.trim_start();
    if code.starts_with("//") {
        return false;
    }
    let pat = format!("crate::{m}");
    code.match_indices(&pat).any(|(k, _)| {
        let after = code[k + pat.len()..].chars().next();
        !after.is_some_and(|c| c.is_alphanumeric() || c == '_')
    })
}

#[test]
fn no_lower_layer_uses_a_higher_one() {
    let rank = |m: &str| LAYERS.iter().position(|l| l.contains(&m));
    let mut bad = Vec::new();
    let files = sources();
    for (path, text) in &files {
        let Some(own) = top_module(path) else {
            continue;
        };
        let r = rank(&own).unwrap_or_else(|| panic!("{own} is in no layer of the test"));
        for higher in LAYERS[r + 1..].iter().flat_map(|l| l.iter()) {
            for (i, l) in text.lines().enumerate() {
                if names_module(l, higher) {
                    bad.push(format!(
                        "{}:{}: {own} uses {higher}: {}",
                        path.display(),
                        i + 1,
                        l.trim()
                    ));
                }
            }
        }
    }
    assert!(names_module("use crate::render::plot::draw;", "render"));
    assert!(!names_module("/// see [`crate::render`]", "render"));
    assert!(!names_module("use crate::io_extra::x;", "io"));
    assert!(bad.is_empty(), "layer violations:\n{}", bad.join("\n"));
}

#[test]
fn io_holds_under_30_percent_of_the_lines() {
    let files = sources();
    let lines = |io: bool| -> usize {
        files
            .iter()
            .filter(|(p, _)| (top_module(p).as_deref() == Some("io")) == io)
            .map(|(_, t)| t.lines().count())
            .sum()
    };
    let (io, rest) = (lines(true), lines(false));
    let share = 100.0 * io as f64 / (io + rest) as f64;
    assert!(io > 1000 && rest > 1000, "io {io} lines, the rest {rest}");
    assert!(
        share < MAX_IO_SHARE_PCT,
        "io holds {share:.1} % of src/ ({io} of {} lines)",
        io + rest
    );
}
