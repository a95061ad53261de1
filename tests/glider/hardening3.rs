//! Hostile input on the last session's surfaces (issue 24): `--members
//! K/N`, share reports and `merge`, ensemble sources, `--without` lists.
//! Each case exits 2 naming the flag, field or file (and the line of a
//! JSON error), never panics and leaves every file as it was. The cases
//! marked "(fixed)" failed before this module's fixes.

use std::path::{Path, PathBuf};

use serde_json::{Value, json};

use crate::common::{make_share, repo, run, stderr};
use crate::ensemble_share::mission;

/// Runs the binary: (exit code, stderr), checked not to have panicked.
fn go(args: &[&str]) -> (Option<i32>, String) {
    let o = run(args);
    let err = stderr(&o);
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    (o.status.code(), err)
}

/// `args` exit 2 with each of `want` in stderr, `guard` (written first)
/// unchanged.
fn refused(args: &[&str], want: &[&str], guard: &Path) {
    std::fs::write(guard, "old\n").unwrap();
    let (code, err) = go(args);
    assert_eq!(code, Some(2), "{args:?}: {err}");
    for w in want {
        assert!(err.contains(w), "{args:?}: `{w}` not in: {err}");
    }
    assert_eq!(std::fs::read_to_string(guard).unwrap(), "old\n");
}

#[test]
fn members_k_of_n_that_is_no_share_exits_2_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let m = mission(d, "ensemble-jets.json", "jets.json", |_| {});
    let ms = m.to_str().unwrap();
    let out = d.join("share.json");
    let os = out.to_str().unwrap();
    let k_of_n = "expected K/N with 1 <= K <= N <= 8 (the ensemble's members)";
    for (spec, want) in [
        ("0/0", k_of_n),
        ("0/3", k_of_n),
        ("4/3", k_of_n),
        ("1/0", k_of_n),
        ("-1/2", k_of_n),
        ("1/2/3", k_of_n),
        ("a/b", k_of_n),
        ("", k_of_n),
        ("+1/2", k_of_n),
        ("1/9", "9 shares of an ensemble of 8 members"),
        // (fixed) "expected K/N", as if 2^64 were not a number.
        (
            "1/18446744073709551616",
            "18446744073709551616 shares of an ensemble of 8 members",
        ),
    ] {
        let flag = format!("--members={spec}");
        for cmd in ["optimize", "route"] {
            refused(
                &[cmd, ms, &flag, "-o", os, "-q"],
                &["--members", &format!("`{spec}`"), want],
                &out,
            );
        }
    }
    // A share writes its report to -o and nothing else: every other
    // output is the merge's (the map, report and route files of the whole
    // plan), named; optimize has no --csv at all.
    let side = d.join("side.out");
    let ss = side.to_str().unwrap();
    for extra in [
        vec!["--plot", ss],
        vec!["--report", ss],
        vec!["--geojson", ss],
        vec!["--kml", ss],
        vec!["--gpx", ss],
        vec!["--json"],
        vec!["--agreement"],
    ] {
        let mut args = vec!["optimize", ms, "--members", "1/2", "-o", os, "-q"];
        args.extend(&extra);
        let want = format!(
            "{} is for the whole plan: give it to `glider-plan merge`",
            extra[0]
        );
        refused(&args, &["--members 1/2", &want], &out);
        assert!(!side.exists(), "{extra:?}");
    }
    refused(
        &["optimize", ms, "--members", "1/2", "--csv", ss, "-o", os],
        &["--csv"],
        &out,
    );
    assert!(!side.exists());
    // One source: nothing to share (with or without --agreement).
    let single = mission(d, "ensemble-jets.json", "single.json", |v| {
        v["current"] = v["current"]["ensemble"][0].clone();
        v["objective"] = json!({"minimize": "energy"});
    });
    for extra in [None, Some("--agreement")] {
        let mut args = vec![
            "route",
            single.to_str().unwrap(),
            "--members",
            "1/1",
            "-o",
            os,
        ];
        args.extend(extra);
        refused(&args, &["--members 1/1", "single.json", "one source"], &out);
    }
}

/// Shares 1/2 and 2/2 of `optimize` on the jets mission in `d`: (the
/// mission, share 1, share 2).
fn jets_shares(d: &Path) -> (PathBuf, PathBuf, PathBuf) {
    let m = mission(d, "ensemble-jets.json", "jets.json", |_| {});
    let share = |k: usize| {
        let s = d.join(format!("share-{k}.json"));
        make_share("optimize", &m, (k, 2), &s);
        s
    };
    let (s1, s2) = (share(1), share(2));
    (m, s1, s2)
}

/// The 1-based line of the first `needle` in `text`.
fn line_of(text: &str, needle: &str) -> usize {
    let at = text
        .find(needle)
        .unwrap_or_else(|| panic!("{needle} not in the share"));
    text[..at].matches('\n').count() + 1
}

// Long because: one pair of real shares serves every hostile edit (making
// them is the costly part).
#[test]
fn hostile_share_reports_exit_2_naming_the_file_and_change_no_file() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (m, s1, s2) = jets_shares(d);
    let ms = m.to_str().unwrap();
    let text1 = std::fs::read_to_string(&s1).unwrap();
    let share1: Value = serde_json::from_str(&text1).unwrap();
    let bad = d.join("bad.json");
    let bs = bad.to_str().unwrap();
    let plan = d.join("plan.json");
    let ps = plan.to_str().unwrap();
    let s2s = s2.to_str().unwrap();
    // The bad file as share 1 of the merge.
    let merge_with = |text: &str, want: &[&str]| {
        std::fs::write(&bad, text).unwrap();
        refused(&["merge", ms, bs, s2s, "-o", ps, "-q"], want, &plan);
        assert_eq!(std::fs::read_to_string(&bad).unwrap(), text);
    };
    let edited = |f: &dyn Fn(&mut Value)| {
        let mut v = share1.clone();
        f(&mut v);
        serde_json::to_string_pretty(&v).unwrap()
    };
    // Syntax: the file and the line.
    let cut = &text1[..text1.len() / 2];
    merge_with(
        cut,
        &[&format!("bad.json:{}:", cut.matches('\n').count() + 1)],
    );
    let num = "\"energy_mean_j\": ";
    let line = line_of(&text1, num);
    let at = text1.find(num).unwrap() + num.len();
    let end = at + text1[at..].find(',').unwrap();
    for bare in ["NaN", "Infinity", "-Infinity", "1e999"] {
        let t = format!("{}{bare}{}", &text1[..at], &text1[end..]);
        merge_with(&t, &[&format!("bad.json:{line}:")]);
    }
    let t = format!("{}\"NaN\"{}", &text1[..at], &text1[end..]);
    merge_with(
        &t,
        &[&format!("bad.json:{line}:"), "candidates[0].energy_mean_j"],
    );
    // Not a share of this format or version (fixed: the format's version
    // was "not a share report").
    let kind = |k: &str| edited(&|v| v["kind"] = json!(k));
    merge_with(
        &kind("glider-plan/plan/1"),
        &["bad.json", "not a share report"],
    );
    merge_with(
        &kind("glider-plan/ensemble-share/2"),
        &[
            "bad.json",
            "format `glider-plan/ensemble-share/2`",
            "one glider-plan version",
        ],
    );
    merge_with(
        &edited(&|v| v["version"] = json!("0.0.1")),
        &["bad.json", "glider-plan 0.0.1"],
    );
    merge_with("[]", &["bad.json", "not a share report"]);
    // (fixed) A summary edited apart from its members' figures was taken
    // as written: the choice among candidates could be steered.
    let half = edited(&|v| {
        let e = v["candidates"][3]["energy_mean_j"].as_f64().unwrap();
        v["candidates"][3]["energy_mean_j"] = json!(e / 2.0);
    });
    merge_with(
        &half,
        &[
            "bad.json",
            "candidates[3]",
            "`energy_mean_j` does not follow",
        ],
    );
    let score = edited(&|v| v["candidates"][4]["score"] = json!(1.0));
    merge_with(&score, &["bad.json", "candidates[4]", "`score`"]);
    let arrive = edited(&|v| v["candidates"][0]["members"][2][2] = json!(false));
    merge_with(&arrive, &["bad.json", "candidates[0]", "`members[2]`"]);
    let negative = edited(&|v| v["candidates"][0]["members"][5][0] = json!(-1.0));
    merge_with(
        &negative,
        &["bad.json", "candidates[0]", "members[5]", "not a flight"],
    );
    let half_null = edited(&|v| v["candidates"][0]["members"][5][1] = Value::Null);
    merge_with(&half_null, &["bad.json", "members[5]", "not a flight"]);
    // (fixed) Candidates repeated, removed or moved changed the count and
    // the choice silently.
    let twice = edited(&|v| {
        let c = v["candidates"][5].clone();
        v["candidates"].as_array_mut().unwrap().insert(5, c);
    });
    merge_with(
        &twice,
        &["bad.json", "candidates[6]", "does not follow candidates[5]"],
    );
    let removed = edited(&|v| {
        v["candidates"].as_array_mut().unwrap().remove(2);
    });
    merge_with(&removed, &["bad.json", "candidates[2]", "does not follow"]);
    // (fixed) Figures edited consistently (candidate 1's, the chosen
    // allocation's, over the mean field's plan, which then ties and wins
    // as the earlier): the merge flies it again and names the share.
    let swapped = edited(&|v| {
        let c1 = v["candidates"][1].clone();
        for k in [
            "members",
            "energy_mean_j",
            "energy_p90_j",
            "time_mean_s",
            "time_p90_s",
            "p_arrive",
            "p_reserve",
            "score",
        ] {
            v["candidates"][0][k] = c1[k].clone();
        }
    });
    merge_with(
        &swapped,
        &[
            "bad.json",
            "the mean field's plan",
            "does not fly as the share judged it",
        ],
    );
    let label = edited(&|v| v["candidates"][1]["label"] = json!("my own plan"));
    merge_with(&label, &["bad.json", "my own plan"]);
    // (fixed) N = 2^63 allocated N slots: a capacity overflow, a panic.
    let huge_n = edited(&|v| v["share"]["count"] = json!(1u64 << 63));
    merge_with(
        &huge_n,
        &["bad.json", "9223372036854775808 shares of an ensemble of 8"],
    );
    let members = edited(&|v| v["members"] = json!(1_000_000));
    merge_with(
        &members,
        &["bad.json", "made for 1000000 members, the mission has 8"],
    );
    // (fixed) Lists past what any share holds are refused as they are read.
    let long_members = edited(&|v| {
        let m = v["candidates"][0]["members"][0].clone();
        v["candidates"][0]["members"] = Value::Array(vec![m; 1001]);
    });
    merge_with(
        &long_members,
        &["bad.json", "candidates[0].members", "more than 1000 items"],
    );
    let many = {
        let c = share1["candidates"][0].to_string();
        let list = vec![c; 4065].join(",");
        let head = share1
            .as_object()
            .unwrap()
            .iter()
            .filter(|(k, _)| *k != "candidates");
        let head: Vec<String> = head.map(|(k, v)| format!("{}:{v}", json!(k))).collect();
        format!("{{{},\"candidates\":[{list}]}}", head.join(","))
    };
    merge_with(&many, &["bad.json", "candidates", "more than 4064 items"]);
    // (fixed) A 1 GB file was read whole before anything was checked.
    let big = d.join("big.json");
    std::fs::File::create(&big)
        .unwrap()
        .set_len(1 << 30)
        .unwrap();
    refused(
        &["merge", ms, big.to_str().unwrap(), s2s, "-o", ps],
        &["big.json", "larger than 256 MiB"],
        &plan,
    );
    std::fs::remove_file(&big).unwrap();
    // Another command's share, and a route's settings edited out of range
    // (fixed: named `--headings`, a flag merge has not, and no file).
    let route = json!({"name": "route", "model": "paper", "resolution_km": null,
        "headings": 16, "objective": "energy"});
    merge_with(
        &edited(&|v| v["command"] = route.clone()),
        &["bad.json", "another command"],
    );
    let s2_text = std::fs::read_to_string(&s2).unwrap();
    let headings = |text: &str| {
        let mut v: Value = serde_json::from_str(text).unwrap();
        v["command"] = route.clone();
        v["command"]["headings"] = json!(7);
        serde_json::to_string_pretty(&v).unwrap()
    };
    let bad2 = d.join("bad2.json");
    std::fs::write(&bad, headings(&text1)).unwrap();
    std::fs::write(&bad2, headings(&s2_text)).unwrap();
    refused(
        &["merge", ms, bs, bad2.to_str().unwrap(), "-o", ps, "-q"],
        &["bad.json: command: --headings 7", "16 or 32 headings"],
        &plan,
    );
    // merge -o into a missing folder, over a share, over the mission:
    // refused, nothing changed.
    let s1s = s1.to_str().unwrap();
    let missing = d.join("no/such/plan.json");
    let (code, err) = go(&["merge", ms, s1s, s2s, "-o", missing.to_str().unwrap(), "-q"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("no/such"), "{err}");
    assert!(!d.join("no").exists());
    for over in [s1s, ms] {
        let before = std::fs::read(over).unwrap();
        let (code, err) = go(&["merge", ms, s1s, s2s, "-o", over, "-q"]);
        assert_eq!(code, Some(2), "{err}");
        assert!(err.contains(over), "{err}");
        assert_eq!(std::fs::read(over).unwrap(), before);
    }
    // The shares merge as they are (the checks refuse no real share).
    let (code, err) = go(&["merge", ms, s2s, s1s, "-o", ps, "-q"]);
    assert_eq!(code, Some(0), "{err}");
    // (fixed: "another mission") The mission edited since the shares.
    let text = std::fs::read_to_string(&m).unwrap();
    std::fs::write(&m, format!("{text}\n")).unwrap();
    refused(
        &["merge", ms, s1s, s2s, "-o", ps],
        &[
            s1s,
            "jets.json as it was before it was edited",
            "make the shares again",
        ],
        &plan,
    );
}

/// A steady mission in `d` across the jets' box with `current`.
fn jets_with(d: &Path, name: &str, current: Value) -> PathBuf {
    mission(d, "ensemble-jets.json", name, |v| {
        v["current"] = current;
        v["objective"] = json!({"minimize": "energy"});
    })
}

#[test]
fn hostile_ensemble_sources_exit_2_naming_the_member_before_reading_it_all() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let out = d.join("plan.json");
    let os = out.to_str().unwrap();
    let jet = |k: usize| {
        let p = repo().join(format!("tests/data/ensemble/jets-m{k}.nc"));
        json!({"netcdf": {"path": p.to_str().unwrap()}})
    };
    let cases: Vec<(Value, Vec<&str>)> = vec![
        (
            json!({"ensemble": [jet(0), jet(1)], "weights": [1e308, 1e308]}),
            vec!["current.weights[0]", "outside the physical range"],
        ),
        (
            json!({"ensemble": [jet(0), jet(1)], "weights": [1, "NaN"]}),
            vec!["current.weights[1]"],
        ),
        (
            json!({"ensemble": [jet(0), jet(1)], "weights": [1e-300, 1]}),
            vec!["current.weights[0]", "outside the physical range"],
        ),
        (
            json!({"ensemble": [jet(0), {"ensemble": [jet(1), jet(2)]}]}),
            vec!["current.ensemble[1]"],
        ),
        (
            json!({"weights": [1], "ensemble": [jet(0), jet(1)]}),
            vec!["current.weights", "1 weights for 2 members"],
        ),
    ];
    for (current, want) in cases {
        let m = jets_with(d, "bad.json", current);
        refused(
            &["optimize", m.to_str().unwrap(), "-o", os, "-q"],
            &want,
            &out,
        );
    }
    // A million members pass the 16 MiB of a mission file; 300 000 fit
    // and are refused by their count.
    let member = "{\"uniform\":{\"north_mps\":0,\"east_mps\":0}}";
    for (n, want) in [
        (1_000_000, "larger than 16 MiB"),
        (300_000, "1 to 1000 members, got 300000"),
    ] {
        let mut v: Value = serde_json::from_str(
            &std::fs::read_to_string(jets_with(d, "m.json", json!("X"))).unwrap(),
        )
        .unwrap();
        v["objective"] = json!({"minimize": "energy"});
        let text = v.to_string().replace(
            "\"current\":\"X\"",
            &format!(
                "\"current\":{{\"ensemble\":[{}]}}",
                vec![member; n].join(",")
            ),
        );
        let mm = d.join("members.json");
        std::fs::write(&mm, text).unwrap();
        refused(
            &["optimize", mm.to_str().unwrap(), "-o", os, "-q"],
            &["members.json", want],
            &out,
        );
    }
    // (fixed) A member dimension of 10^5: its names compared pairwise
    // (5e9 comparisons) before anything said no.
    crate::ensemble_members::write_member_file(&d.join("many.nc"), "member", 100_000);
    let m = serde_json::json!({
        "name": "many",
        "current": {"netcdf": {"path": "many.nc"}},
        "bounds": {"depth_m": [50.0, 500.0]},
        "waypoints": [{"lat": 0.5, "lon": 0.5}, {"lat": 1.5, "lon": 1.5}],
    });
    let mp = d.join("many.json");
    std::fs::write(&mp, m.to_string()).unwrap();
    for cmd in ["optimize", "route", "currents"] {
        refused(
            &[cmd, mp.to_str().unwrap(), "-o", os],
            &["many.nc", "`member` has 100000 members, more than the 1000"],
            &out,
        );
    }
}

#[test]
fn without_lists_that_name_no_fix_exit_2_saying_which() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let out = d.join("v.json");
    let os = out.to_str().unwrap();
    let log = d.join("p0001.log");
    let ls = log.to_str().unwrap();
    let vehicle = |w: &str| {
        vec![
            "vehicle",
            "from-seaglider",
            "--log",
            ls,
            "--without",
            w,
            "--output",
            os,
        ]
        .into_iter()
        .map(String::from)
        .collect::<Vec<_>>()
    };
    let check = |args: Vec<String>, want: &[&str]| {
        let a: Vec<&str> = args.iter().map(String::as_str).collect();
        refused(&a, want, &out);
    };
    // (fixed) An empty name was "`` is not a fix".
    check(vehicle(""), &["--without", "`` has an empty name"]);
    check(
        vehicle("hd-s,,own-stall"),
        &["`hd-s,,own-stall` has an empty name"],
    );
    check(
        vehicle("nope"),
        &[
            "`nope` is not a fix this command can turn off",
            "one of: all, sensor-duty",
        ],
    );
    // (fixed) No hint for another command's fix or a near miss.
    check(
        vehicle("accounting"),
        &["`accounting`", "another command's"],
    );
    check(vehicle("all,bands"), &["`bands`", "another command's"]);
    check(vehicle("HD_S"), &["`HD_S`", "did you mean `hd-s`?"]);
    let logs = |cmd: &str, w: &str| {
        let mut a = vec![cmd, ls, "--vehicle", "petrel-ii", "--without", w];
        if cmd == "calibrate" {
            a.extend(["--output", os]);
        }
        a.into_iter().map(String::from).collect::<Vec<_>>()
    };
    check(logs("validate", "bands"), &["`bands`", "another command's"]);
    check(
        logs("validate", "sensor-duty"),
        &[
            "`sensor-duty`",
            "another command's",
            "one of: all, accounting",
        ],
    );
    check(
        logs("calibrate", ""),
        &["has an empty name", "one of: all, accounting, bands"],
    );
    check(
        logs("calibrate", "Accounting"),
        &["did you mean `accounting`?"],
    );
}

#[test]
fn agreement_of_steady_uniform_members_is_by_hand_and_a_zero_tolerance_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let u = |east: f64| json!({"uniform": {"east_mps": east, "north_mps": 0.0}});
    let m = jets_with(d, "uniform.json", json!({"ensemble": [u(0.1), u(0.3)]}));
    let ms = m.to_str().unwrap();
    let csv = d.join("agree.csv");
    let cs = csv.to_str().unwrap();
    // Mean 0.2 m/s east; each member 0.1 m/s from it: none agrees within
    // 0.05 m/s (the default), both within 0.11.
    for (tol, want) in [("0.05", "0"), ("0.11", "1")] {
        let (code, err) = go(&[
            "currents",
            ms,
            "--agreement",
            "--agree-mps",
            tol,
            "--agree-rel",
            "0",
            "--output",
            cs,
        ]);
        assert_eq!(code, Some(0), "{err}");
        let text = std::fs::read_to_string(&csv).unwrap();
        let mut lines = text.lines();
        let head: Vec<&str> = lines.next().unwrap().split(',').collect();
        let col = |name: &str| head.iter().position(|h| *h == name).expect(name);
        let (agree, spread) = (col("agree_fraction"), col("speed_spread_mps"));
        let cells: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
        // The 25 x 25 lattice over the route's box; the speed spread the
        // weighted standard deviation of 0.1 and 0.3 m/s: 0.1.
        assert_eq!(cells.len(), 625);
        assert!(cells.iter().all(|c| c[spread] == "0.10000"), "{cells:?}");
        let rows: Vec<&str> = cells.iter().map(|c| c[agree]).collect();
        assert!(
            rows.iter()
                .all(|a| a.parse::<f64>().unwrap() == want.parse::<f64>().unwrap()),
            "{tol}: {rows:?}"
        );
    }
    // A zero tolerance: no member could agree.
    refused(
        &[
            "currents",
            ms,
            "--agreement",
            "--agree-mps",
            "0",
            "--agree-rel",
            "0",
            "--output",
            cs,
        ],
        &["--agree-mps", "no member could agree"],
        &csv,
    );
    // A member NetCDF beside uniform ones (no grid shared): the plan's
    // map is shaded on the gridded member's nodes.
    let jet = repo().join("tests/data/ensemble/jets-m0.nc");
    let mixed = jets_with(
        d,
        "mixed.json",
        json!({"ensemble": [u(0.1), {"netcdf": {"path": jet.to_str().unwrap()}}]}),
    );
    let png = d.join("map.png");
    let (code, err) = go(&[
        "optimize",
        mixed.to_str().unwrap(),
        "--agreement",
        "--plot",
        png.to_str().unwrap(),
        "-q",
    ]);
    assert_eq!(code, Some(0), "{err}");
    assert!(std::fs::metadata(&png).unwrap().len() > 1000);
}
