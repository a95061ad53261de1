//! Helpers shared by the test modules.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Path of the built `glider-plan` binary.
pub fn bin() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_glider-plan"))
}

/// Runs the binary with `args`, with no standard input.
pub fn run(args: &[&str]) -> Output {
    Command::new(bin())
        .args(args)
        .stdin(std::process::Stdio::null())
        .output()
        .expect("binary runs")
}

/// Root of the repository.
pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The real glider data committed with the tests (`tests/data`, copied from
/// the project's shared data set with its provenance in `tests/data/README.md`),
/// so a fresh clone tests on its own.
pub fn shared_data() -> PathBuf {
    repo().join("tests").join("data")
}

/// Stdout of a run as text.
pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Stderr of a run as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Relative difference |a - b| / |b|.
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// The number after `label` in `text` (e.g. "MAPE with DAC 23.53 %"; a
/// trailing `%` or `,` dropped); panics naming the label when it is not
/// there.
pub fn number_after(text: &str, label: &str) -> f64 {
    let i = text
        .find(label)
        .unwrap_or_else(|| panic!("no `{label}` in\n{text}"))
        + label.len();
    text[i..]
        .split_whitespace()
        .next()
        .unwrap()
        .trim_end_matches(['%', ','])
        .parse()
        .unwrap()
}

/// Asserts that the run `o` was refused with exit 2 and `needle` in its
/// message; returns the message.
pub fn exit_2_saying(o: &Output, needle: &str) -> String {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains(needle), "expected `{needle}` in: {err}");
    err
}

/// Runs `cmd mission --members k/n -o share -q` (`cmd` optimize or
/// route; `k_of_n` is (k, n)): one share of an ensemble's members,
/// checked to exit 0 without a panic.
pub fn make_share(cmd: &str, mission: &Path, k_of_n: (usize, usize), share: &Path) {
    let spec = format!("{}/{}", k_of_n.0, k_of_n.1);
    let args = [
        cmd,
        mission.to_str().unwrap(),
        "--members",
        &spec,
        "-o",
        share.to_str().unwrap(),
        "-q",
    ];
    let o = run(&args);
    let err = stderr(&o);
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    assert_eq!(o.status.code(), Some(0), "{args:?}: {err}");
}
