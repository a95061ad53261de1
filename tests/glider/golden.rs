//! Bit for bit: every example mission's plan (optimize and route), its
//! GeoJSON and KML, a sweep and the Seaglider and Slocum exports, made
//! anew by tests/data/golden/make.sh with this build's binary, against
//! the files that script made with the binary of fe8f7f4 (before the
//! mission moved to `plan::Mission` and the use cases to `app`).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use crate::common::{bin, repo};

/// Every file under `dir`, by its path relative to `dir`.
fn files(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                let rel = p.strip_prefix(dir).unwrap().to_path_buf();
                out.insert(rel, std::fs::read(&p).unwrap());
            }
        }
    }
    out
}

#[test]
fn every_plan_route_sweep_and_export_is_what_it_was_before_the_restructuring() {
    let made = tempfile::tempdir().unwrap();
    let status = Command::new("bash")
        .arg("tests/data/golden/make.sh")
        .arg(bin())
        .arg(made.path())
        .current_dir(repo())
        .status()
        .expect("bash runs");
    assert!(status.success(), "make.sh failed: {status}");
    let want = files(&repo().join("tests/data/golden/out"));
    let got = files(made.path());
    assert!(want.len() >= 40, "only {} golden files", want.len());
    assert_eq!(
        want.keys().collect::<Vec<_>>(),
        got.keys().collect::<Vec<_>>(),
        "the same files"
    );
    for (name, bytes) in &want {
        assert!(
            &got[name] == bytes,
            "{} differs from the golden file",
            name.display()
        );
    }
}
