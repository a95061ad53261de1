//! Docs that cannot drift: every `glider-plan` command line in README.md,
//! docs/*.md and python/README.md parses, names only flags that exist and
//! files that are shipped, and the README's tour runs. The rule for what
//! counts as a command and what as a synopsis is in docs/testing.md
//! ("Commands in the docs").

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use clap::{CommandFactory, Parser};
use glider_plan::cli::Cli;

use crate::common::*;

/// The marker before a fenced block whose commands the test runs.
const RUN_MARKER: &str = "<!-- doc-test: run -->";

/// Folders whose paths in a command must name a shipped file.
const REPO_PREFIXES: &[&str] = &[
    "missions/",
    "vehicles/",
    "tests/data/",
    "docs/",
    "examples/",
    "benches/",
    "python/",
    "../shared/",
];

/// One command line found in a document.
#[derive(Debug, Clone)]
struct DocCommand {
    /// Where it was found, `file:line`.
    place: String,
    /// The words after `glider-plan` (or `cargo run --release --`).
    args: Vec<String>,
    /// A synopsis (`[--flag X]`, `a|b`, `...`, PLACEHOLDER): only its
    /// subcommand and flag names are checked.
    synopsis: bool,
    /// In a block marked with [`RUN_MARKER`]: the test runs it.
    run: bool,
}

/// The documents searched.
fn documents() -> Vec<PathBuf> {
    let mut docs = vec![repo().join("README.md"), repo().join("python/README.md")];
    let mut more: Vec<PathBuf> = std::fs::read_dir(repo().join("docs"))
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "md"))
        .collect();
    more.sort();
    docs.extend(more);
    docs
}

/// Splits a shell line into words (quotes kept together, `\|` as `|`).
fn words(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut quote: Option<char> = None;
    let mut chars = line.chars().peekable();
    let mut started = false;
    while let Some(c) = chars.next() {
        match (quote, c) {
            (Some(q), c) if c == q => quote = None,
            (Some(_), c) => cur.push(c),
            (None, '\'' | '"') => {
                quote = Some(c);
                started = true;
            }
            (None, '\\') if chars.peek() == Some(&'|') => {
                cur.push('|');
                chars.next();
            }
            (None, c) if c.is_whitespace() => {
                if started || !cur.is_empty() {
                    out.push(std::mem::take(&mut cur));
                }
                started = false;
            }
            (None, c) => cur.push(c),
        }
    }
    if started || !cur.is_empty() {
        out.push(cur);
    }
    out
}

/// Whether a word is a placeholder such as `MISSION.json`, `N` or `LOGS...`.
fn placeholder(w: &str) -> bool {
    let w = w.trim_matches(|c| "[](),".contains(c));
    let stem = w.split(['.', '=']).next().unwrap_or("");
    !stem.is_empty()
        && stem.starts_with(|c: char| c.is_ascii_uppercase())
        && stem
            .chars()
            .all(|c| c.is_ascii_uppercase() || c.is_ascii_digit() || c == '_')
}

/// The `glider-plan` invocations of one shell line or backtick span: split
/// at pipes, `;` and `&&`, redirections and comments dropped.
fn invocations(text: &str, place: &str, run: bool) -> Vec<DocCommand> {
    let w = words(text);
    let mut out = Vec::new();
    for seg in w.split(|t| matches!(t.as_str(), "|" | ";" | "&&" | "||")) {
        let mut seg: Vec<String> = seg
            .iter()
            .take_while(|t| !t.starts_with('#'))
            .cloned()
            .collect();
        // Redirections: `> f`, `2> f`, `< f`, `>f`.
        let mut i = 0;
        while i < seg.len() {
            let t = seg[i].as_str();
            if matches!(t, ">" | ">>" | "2>" | "<" | "2>&1") {
                let n = if t == "2>&1" { 1 } else { 2 };
                seg.drain(i..(i + n).min(seg.len()));
            } else if t.starts_with('>') || t.starts_with("2>") {
                seg.remove(i);
            } else {
                i += 1;
            }
        }
        let args: Vec<String> = match seg.first().map(String::as_str) {
            Some("glider-plan") => seg[1..].to_vec(),
            Some("cargo")
                if seg.len() > 3 && seg[1] == "run" && seg[2] == "--release" && seg[3] == "--" =>
            {
                seg[4..].to_vec()
            }
            _ => continue,
        };
        if args.is_empty() {
            continue; // `glider-plan ` in prose names the program
        }
        let synopsis = args
            .iter()
            .any(|a| a.contains('[') || a.contains("...") || a.contains('…') || a.contains('|'))
            || args.iter().any(|a| placeholder(a));
        out.push(DocCommand {
            place: place.to_string(),
            args,
            synopsis,
            run,
        });
    }
    out
}

/// Every command of one document: the lines of fenced and indented code
/// blocks (a trailing `\` joins the next line), and backtick spans in prose
/// and table rows.
fn commands_of(path: &Path) -> Vec<DocCommand> {
    let text = std::fs::read_to_string(path).unwrap();
    let name = path
        .strip_prefix(repo())
        .unwrap_or(path)
        .display()
        .to_string();
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    let mut i = 0;
    let mut run_next = false;
    // Prose lines gathered into a paragraph, so a span may break a line.
    let mut para: Vec<(usize, &str)> = Vec::new();
    let flush = |para: &mut Vec<(usize, &str)>, out: &mut Vec<DocCommand>| {
        if let Some(&(n, _)) = para.first() {
            let joined: Vec<&str> = para.iter().map(|(_, l)| *l).collect();
            spans(&joined.join(" "), &format!("{name}:{}", n + 1), out);
        }
        para.clear();
    };
    while i < lines.len() {
        let l = lines[i];
        let t = l.trim_start();
        if t.starts_with("```") {
            flush(&mut para, &mut out);
            let run = std::mem::take(&mut run_next);
            i += 1;
            while i < lines.len() && !lines[i].trim_start().starts_with("```") {
                let (line, n) = joined_line(&lines, &mut i);
                out.extend(invocations(&line, &format!("{name}:{}", n + 1), run));
            }
            i += 1;
            continue;
        }
        if l.starts_with("    ") && para.is_empty() && !t.is_empty() {
            let (line, n) = joined_line(&lines, &mut i);
            out.extend(invocations(&line, &format!("{name}:{}", n + 1), false));
            continue;
        }
        if t.trim() == RUN_MARKER {
            run_next = true;
        } else if t.is_empty() || t.starts_with('|') || t.starts_with('#') {
            flush(&mut para, &mut out);
            if t.starts_with('|') {
                spans(t, &format!("{name}:{}", i + 1), &mut out);
            }
        } else {
            para.push((i, t));
        }
        i += 1;
    }
    flush(&mut para, &mut out);
    out
}

/// The code line at `*i`, with `\`-continued lines joined; `*i` moves past
/// it. Returns the line and its first line's index.
fn joined_line(lines: &[&str], i: &mut usize) -> (String, usize) {
    let first = *i;
    let mut s = String::new();
    while *i < lines.len() {
        let l = lines[*i].trim();
        *i += 1;
        match l.strip_suffix('\\') {
            Some(head) => {
                s.push_str(head);
                s.push(' ');
            }
            None => {
                s.push_str(l);
                break;
            }
        }
    }
    (s, first)
}

/// The commands in a paragraph's or table row's backtick spans.
fn spans(text: &str, place: &str, out: &mut Vec<DocCommand>) {
    for (k, span) in text.split('`').enumerate() {
        if k % 2 == 1 {
            out.extend(invocations(span, place, false));
        }
    }
}

/// All commands of all documents.
fn all_commands() -> Vec<DocCommand> {
    documents().iter().flat_map(|d| commands_of(d)).collect()
}

/// The subcommand a command's words name (nested ones included) and the
/// words that follow it; `None` if it names no subcommand.
fn subcommand<'a>(cli: &'a clap::Command, args: &[String]) -> Option<(&'a clap::Command, usize)> {
    let mut cmd = cli;
    let mut k = 0;
    while let Some(a) = args.get(k) {
        match cmd.find_subcommand(a) {
            Some(s) => {
                cmd = s;
                k += 1;
            }
            None => break,
        }
    }
    (k > 0).then_some((cmd, k))
}

/// The flags a command's words name that the subcommand does not have.
fn unknown_flags(cmd: &clap::Command, args: &[String]) -> Vec<String> {
    let mut bad = Vec::new();
    for a in args {
        let a = a.trim_start_matches(['[', '(']);
        let a = a.trim_end_matches(|c| "]),.".contains(c));
        if let Some(long) = a.strip_prefix("--") {
            for name in long.split('/') {
                let name = name.trim_start_matches("--");
                let name = name.split('=').next().unwrap_or("");
                if name.is_empty() {
                    continue;
                }
                if !cmd.get_arguments().any(|x| x.get_long() == Some(name)) {
                    bad.push(format!("--{name}"));
                }
            }
        } else if let Some(short) = a.strip_prefix('-') {
            let Some(c) = short.chars().next() else {
                continue;
            };
            if c.is_ascii_digit() || c == '.' {
                continue; // a negative number or a range
            }
            if short.len() == 1 && !cmd.get_arguments().any(|x| x.get_short() == Some(c)) {
                bad.push(format!("-{c}"));
            }
        }
    }
    bad
}

/// The words of a command that name files of the repository.
fn repo_paths(args: &[String]) -> Vec<String> {
    args.iter()
        .flat_map(|a| a.split_once('=').map_or(a.as_str(), |(_, v)| v).split(','))
        .map(|a| a.trim_end_matches(|c| "/]),.:;".contains(c)))
        .filter(|a| REPO_PREFIXES.iter().any(|p| a.starts_with(p)))
        .map(str::to_string)
        .collect()
}

#[test]
fn every_command_in_the_docs_parses_and_names_real_flags_and_files() {
    let mut cli = Cli::command();
    cli.build();
    let cmds = all_commands();
    let mut problems = Vec::new();
    let shared = repo().join("../shared").exists();
    for c in &cmds {
        if c.synopsis && c.args.first().is_some_and(|a| placeholder(a)) {
            continue; // `glider-plan SUBCOMMAND --help`: any subcommand
        }
        let Some((sub, k)) = subcommand(&cli, &c.args) else {
            problems.push(format!("{}: no such subcommand: {:?}", c.place, c.args));
            continue;
        };
        for f in unknown_flags(sub, &c.args[k..]) {
            problems.push(format!(
                "{}: `{}` has no flag {f}: {:?}",
                c.place,
                sub.get_name(),
                c.args
            ));
        }
        for p in repo_paths(&c.args) {
            if p.starts_with("../shared/") && !shared {
                continue; // the shared data set is not beside this clone
            }
            if !repo().join(&p).exists() {
                problems.push(format!("{}: {p} is not in the repository", c.place));
            }
        }
        // A bare command name (`glider-plan route`) is a reference, not a run.
        if c.synopsis || c.args.len() == k {
            continue;
        }
        let argv = std::iter::once("glider-plan".to_string()).chain(c.args.iter().cloned());
        if let Err(e) = Cli::try_parse_from(argv) {
            problems.push(format!("{}: {:?} does not parse: {e}", c.place, c.args));
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
    // The rule finds the commands it should: a floor, so a broken
    // extractor cannot pass by finding nothing.
    let runnable = cmds.iter().filter(|c| !c.synopsis).count();
    let synopses = cmds.iter().filter(|c| c.synopsis).count();
    assert!(runnable >= 40, "{runnable} commands found");
    assert!(synopses >= 15, "{synopses} synopses found");
}

#[test]
fn the_readme_tour_runs() {
    let readme = repo().join("README.md");
    let tour: Vec<DocCommand> = commands_of(&readme).into_iter().filter(|c| c.run).collect();
    assert!(tour.len() >= 5, "{tour:?}");
    let dir = tempfile::tempdir().unwrap();
    for c in &tour {
        assert!(!c.synopsis, "{}: a synopsis in the tour", c.place);
        // Inputs from the repository; everything else (the outputs) in the
        // temporary folder, which is the working directory.
        let args: Vec<String> = c
            .args
            .iter()
            .map(|a| {
                if REPO_PREFIXES.iter().any(|p| a.starts_with(p)) {
                    repo().join(a).display().to_string()
                } else {
                    a.clone()
                }
            })
            .collect();
        let o = Command::new(bin())
            .args(&args)
            .current_dir(dir.path())
            .stdin(Stdio::null())
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "{}: glider-plan {args:?} exited {:?}: {}",
            c.place,
            o.status.code(),
            stderr(&o)
        );
    }
}

#[test]
fn the_extractor_tells_commands_from_synopses() {
    let c = invocations(
        "cat m.json | glider-plan optimize - --json > out.txt  # stdin",
        "x",
        false,
    );
    assert_eq!(c.len(), 1);
    assert_eq!(c[0].args, ["optimize", "-", "--json"]);
    assert!(!c[0].synopsis);
    let s = invocations(
        r"glider-plan optimize MISSION.json\|- [-o plan.json] [--plot map.svg\|png]",
        "x",
        false,
    );
    assert!(s[0].synopsis);
    assert!(invocations("glider-plan evaluate --speed MPS", "x", false)[0].synopsis);
    let mut cli = Cli::command();
    cli.build();
    let (sub, k) = subcommand(&cli, &s[0].args).unwrap();
    assert_eq!(sub.get_name(), "optimize");
    assert!(unknown_flags(sub, &s[0].args[k..]).is_empty());
    let wrong: Vec<String> = ["[--plott", "x]", "-Z", "-0.5:0.1:0.01"]
        .map(String::from)
        .to_vec();
    assert_eq!(unknown_flags(sub, &wrong), ["--plott", "-Z"]);
    let (v, k) = subcommand(&cli, &["vehicle".into(), "from-seaglider".into()]).unwrap();
    assert_eq!((v.get_name(), k), ("from-seaglider", 2));
    assert_eq!(
        repo_paths(&["--vehicle=vehicles/seaglider.json".into(), "a/b".into()]),
        ["vehicles/seaglider.json"]
    );
}

/// A relative link of a document: where it stands, its file part (empty:
/// the document itself) and its `#anchor` part (empty: none).
#[derive(Debug, PartialEq)]
struct DocLink {
    place: String,
    path: String,
    anchor: String,
}

/// The text of a document with its fenced code blocks blanked and its
/// backtick spans removed (their links and `#` lines are not markdown),
/// line for line, so places keep their line numbers.
fn prose_lines(text: &str) -> Vec<String> {
    let mut fenced = false;
    text.lines()
        .map(|l| {
            if l.trim_start().starts_with("```") {
                fenced = !fenced;
                return String::new();
            }
            if fenced {
                return String::new();
            }
            l.split('`').step_by(2).collect()
        })
        .collect()
}

/// The relative links (`[text](target)`, `![alt](target)`) of a document
/// named `name` with text `text`; web and mail links left out.
fn links_of(name: &str, text: &str) -> Vec<DocLink> {
    let mut out = Vec::new();
    for (i, l) in prose_lines(text).iter().enumerate() {
        for part in l.split("](").skip(1) {
            let Some(end) = part.find(')') else {
                continue;
            };
            // `(target "title")` and `(<target>)`.
            let target = part[..end].split_whitespace().next().unwrap_or("");
            let target = target.trim_start_matches('<').trim_end_matches('>');
            if target.contains("://") || target.starts_with("mailto:") || target.is_empty() {
                continue;
            }
            let (path, anchor) = target.split_once('#').unwrap_or((target, ""));
            out.push(DocLink {
                place: format!("{name}:{}", i + 1),
                path: path.to_string(),
                anchor: anchor.to_string(),
            });
        }
    }
    out
}

/// GitHub's anchor for a heading: its text as rendered (code, emphasis and
/// link marks dropped), lower case, every character but letters, digits,
/// `_`, `-` and spaces removed, spaces as `-`.
fn slug(heading: &str) -> String {
    let mut text = String::new();
    let mut rest = heading;
    // A link `[a](b)` renders as `a`.
    while let Some(open) = rest.find('[') {
        let Some(mid) = rest[open..].find("](").map(|k| open + k) else {
            break;
        };
        let Some(close) = rest[mid..].find(')').map(|k| mid + k) else {
            break;
        };
        text.push_str(&rest[..open]);
        text.push_str(&rest[open + 1..mid]);
        rest = &rest[close + 1..];
    }
    text.push_str(rest);
    text.to_lowercase()
        .chars()
        .filter(|c| c.is_alphanumeric() || matches!(c, '_' | '-' | ' '))
        .map(|c| if c == ' ' { '-' } else { c })
        .collect()
}

/// The anchors of a document: its headings' slugs (a repeated one with
/// `-1`, `-2`, ... as GitHub numbers them) and its HTML `id`s and `name`s.
fn anchors_of(text: &str) -> Vec<String> {
    let mut fenced = false;
    let mut out: Vec<String> = Vec::new();
    // How many headings had each slug before.
    let mut seen = std::collections::HashMap::new();
    for l in text.lines() {
        if l.trim_start().starts_with("```") {
            fenced = !fenced;
            continue;
        }
        if fenced {
            continue;
        }
        for attr in ["id=\"", "name=\""] {
            for part in l.split(attr).skip(1) {
                out.extend(part.split('"').next().map(str::to_string));
            }
        }
        let hashes = l.chars().take_while(|&c| c == '#').count();
        if !(1..=6).contains(&hashes) || !l[hashes..].starts_with(' ') {
            continue;
        }
        let base = slug(&l[hashes..].trim().replace(['`', '*'], ""));
        let n = seen.entry(base.clone()).or_insert(0);
        out.push(if *n == 0 { base } else { format!("{base}-{n}") });
        *n += 1;
    }
    out
}

/// What is wrong with each link of the documents: a file that is not
/// there, or an anchor its document does not have.
fn broken_links(docs: &[(PathBuf, String)]) -> Vec<String> {
    let mut bad = Vec::new();
    for (path, text) in docs {
        let name = path
            .strip_prefix(repo())
            .unwrap_or(path)
            .display()
            .to_string();
        for l in links_of(&name, text) {
            let target = path.parent().unwrap().join(&l.path);
            if !l.path.is_empty() && !target.exists() {
                bad.push(format!("{}: {} does not exist", l.place, l.path));
                continue;
            }
            if l.anchor.is_empty() {
                continue;
            }
            // `#anchor` alone: this document's own.
            let theirs = if l.path.is_empty() {
                text.clone()
            } else if target.extension().is_some_and(|x| x == "md") {
                std::fs::read_to_string(&target).unwrap()
            } else {
                bad.push(format!(
                    "{}: #{} in a file that is not markdown",
                    l.place, l.anchor
                ));
                continue;
            };
            if !anchors_of(&theirs).contains(&l.anchor) {
                bad.push(format!(
                    "{}: {}#{}: no such heading",
                    l.place, l.path, l.anchor
                ));
            }
        }
    }
    bad
}

#[test]
fn every_relative_link_and_anchor_in_the_docs_resolves() {
    let docs: Vec<(PathBuf, String)> = documents()
        .into_iter()
        .map(|p| {
            let t = std::fs::read_to_string(&p).unwrap();
            (p, t)
        })
        .collect();
    let bad = broken_links(&docs);
    assert!(bad.is_empty(), "{}", bad.join("\n"));
    // A floor, so an extractor that finds nothing cannot pass.
    let (mut links, mut anchored) = (0, 0);
    for (p, t) in &docs {
        for l in links_of(&p.display().to_string(), t) {
            links += 1;
            anchored += usize::from(!l.anchor.is_empty());
        }
    }
    assert!(
        links >= 100 && anchored >= 25,
        "{links} links, {anchored} with anchors"
    );
}

#[test]
fn the_link_checker_finds_what_is_broken() {
    // GitHub's own anchors for headings of these docs.
    assert_eq!(
        slug("Ensembles on a cluster: --members K/N and merge"),
        "ensembles-on-a-cluster---members-kn-and-merge"
    );
    assert_eq!(
        slug("The Seaglider in the model's terms (vehicles/seaglider.json)"),
        "the-seaglider-in-the-models-terms-vehiclesseagliderjson"
    );
    assert_eq!(slug("See [the model](model.md) here"), "see-the-model-here");
    let text =
        "# Top\n## A `b` c\n## A b c\n<a id=\"x\"></a>\n```\n# not a heading\n[no](gone.md)\n```\n";
    assert_eq!(anchors_of(text), ["top", "a-b-c", "a-b-c-1", "x"]);
    let doc = repo().join("docs/x.md");
    let page = "See [a](#a-b-c-1), [b](#a-b-c-2), [c](model.md#the-model), \
                [d](no-such.md), `[e](no-such.md)`, [f](https://x.org/#y) \
                and ![g](figures/route-map.png).\n# A b c\n# A b c\n";
    let links = links_of("x", page);
    assert_eq!(links.len(), 5, "{links:?}");
    assert_eq!(
        links[2],
        DocLink {
            place: "x:1".into(),
            path: "model.md".into(),
            anchor: "the-model".into()
        }
    );
    let bad = broken_links(&[(doc, page.into())]);
    assert_eq!(bad.len(), 3, "{bad:#?}");
    assert!(bad[0].contains("#a-b-c-2: no such heading"), "{}", bad[0]);
    assert!(bad[1].contains("model.md#the-model"), "{}", bad[1]);
    assert!(bad[2].contains("no-such.md does not exist"), "{}", bad[2]);
}
