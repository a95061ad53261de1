//! Every subcommand's `--help` ends with its exit codes, and the codes it
//! names are the ones the process exits with.

use std::collections::BTreeMap;
use std::process::{Command, Stdio};

use clap::CommandFactory;
use glider_plan::cli::{Cli, OUTPUT_FAILED};

use crate::common::*;

/// Every subcommand path (`["vehicle", "from-seaglider"]` included), clap's
/// own `help` left out.
fn subcommand_paths() -> Vec<Vec<String>> {
    let cli = Cli::command();
    let mut paths = Vec::new();
    for c in cli.get_subcommands().filter(|c| c.get_name() != "help") {
        paths.push(vec![c.get_name().to_string()]);
        for s in c.get_subcommands().filter(|s| s.get_name() != "help") {
            paths.push(vec![c.get_name().to_string(), s.get_name().to_string()]);
        }
    }
    paths
}

/// The `Exit codes: 0 a, 2 b or c, 3 d.` line as code -> meaning.
fn exit_codes(help: &str) -> Option<BTreeMap<i32, String>> {
    let line = help
        .lines()
        .map(str::trim)
        .find(|l| l.starts_with("Exit codes: "))?;
    let body = line.strip_prefix("Exit codes: ")?.strip_suffix('.')?;
    let mut codes: BTreeMap<i32, String> = BTreeMap::new();
    let mut last = None;
    // A ", " followed by a number starts the next code; any other belongs
    // to the meaning (meanings have commas of their own).
    for part in body.split(", ") {
        let (head, rest) = part.split_once(' ').unwrap_or((part, ""));
        match head.parse::<i32>() {
            Ok(c) => {
                codes.insert(c, rest.to_string());
                last = Some(c);
            }
            Err(_) => {
                let m = codes.get_mut(&last?)?;
                m.push_str(", ");
                m.push_str(part);
            }
        }
    }
    Some(codes)
}

/// The exit code of `args` with stdout on a full disk.
fn exit_with_full_stdout(args: &[&str]) -> Option<i32> {
    let full = std::fs::File::create("/dev/full").ok()?;
    Command::new(bin())
        .args(args)
        .stdin(Stdio::null())
        .stdout(full)
        .output()
        .unwrap()
        .status
        .code()
}

#[test]
fn every_subcommand_help_states_the_exit_codes_the_process_uses() {
    // The codes as the binary really exits: bad input (a missing mission)
    // and an output that cannot be written (stdout on a full disk).
    let bad = run(&["optimize", "/nonexistent/mission.json", "-q"])
        .status
        .code()
        .unwrap();
    assert_eq!(bad, 2);
    let output = exit_with_full_stdout(&["schema", "mission"]).unwrap_or(2);
    assert_eq!(output, glider_plan::cli::Outcome::Output.code());
    let paths = subcommand_paths();
    assert!(paths.len() >= 16, "{paths:?}");
    for p in &paths {
        let mut args: Vec<&str> = p.iter().map(String::as_str).collect();
        args.push("--help");
        let o = run(&args);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
        let help = stdout(&o);
        let codes = exit_codes(&help).unwrap_or_else(|| panic!("{args:?}: no exit codes:\n{help}"));
        assert!(codes.contains_key(&0), "{args:?}: {codes:?}");
        let bad_in: Vec<i32> = codes
            .iter()
            .filter(|(_, m)| m.contains("bad input"))
            .map(|(c, _)| *c)
            .collect();
        assert_eq!(bad_in, [bad], "{args:?}: {codes:?}");
        let out: Vec<i32> = codes
            .iter()
            .filter(|(_, m)| m.contains(OUTPUT_FAILED))
            .map(|(c, _)| *c)
            .collect();
        assert_eq!(out, [output], "{args:?}: {codes:?}");
        assert!(
            codes.keys().all(|c| [0, 2, 3].contains(c)),
            "{args:?}: {codes:?}"
        );
    }
}

#[test]
fn the_exit_code_line_is_parsed_as_written() {
    let codes = exit_codes(
        "x\n\nExit codes: 0 planned, 2 bad input (a, b) or an output could not be written, 3 late.\n",
    )
    .unwrap();
    assert_eq!(codes.len(), 3);
    assert_eq!(
        codes[&2],
        "bad input (a, b) or an output could not be written"
    );
    assert_eq!(codes[&3], "late");
    assert!(exit_codes("no line here").is_none());
}
