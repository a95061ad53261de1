//! Ensembles past one machine (issue 24): `optimize`/`route --members K/N`
//! write a *share report* — the candidates of the share's members (share
//! 1 also the member-independent ones) each flown in every member — and
//! `merge MISSION SHARE...` reads every share back and chooses as one
//! machine does (app::ensemble: the same [`decide`](super::ensemble::decide)
//! on the same judged candidates in the same order, the chosen candidate
//! made again by the same generator), so the merge's plan.json equals the
//! one-machine run's byte for byte.
//!
//! A share report holds each candidate's members' figures (energy and
//! time per member, exact: numbers are written shortest-round-trip and
//! read with serde_json's `float_roundtrip`), not its plan: a plan carries
//! its legs' current samples and model results (megabytes per candidate),
//! while the choice needs only the figures, and the one plan the merge
//! writes is made again and checked to fly exactly as the share judged it.
//! The report names the mission it was made for (a hash of the mission
//! file and of its inputs' names and sizes), the share K/N, the member
//! count and the command's settings, so `merge` refuses shares of another
//! mission, another command or setting, and missing or duplicate shares.

use std::path::{Path, PathBuf};

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::ensemble::{Judged, Origin, Share};
use super::{AppError, IoError, LoadedMission};
use crate::io::mission::MAX_MEMBERS;
use crate::plan::ensemble::{MemberRun, Spread};

/// The `kind` of a share report; the number is its format's version.
pub const SHARE_KIND: &str = "glider-plan/ensemble-share/1";

/// Largest share report read, bytes. A share of every member of the
/// largest ensemble ([`MAX_MEMBERS`] members, as many candidates) is about
/// 130 MB pretty-printed; a larger file is refused before it is read.
pub const MAX_SHARE_BYTES: u64 = 256 << 20;

/// Most candidates a share report may list: each member's own group and
/// the member-independent ones, with room for their variants.
pub const MAX_SHARE_CANDIDATES: usize = 4 * MAX_MEMBERS + 64;

/// `candidates`, at most [`MAX_SHARE_CANDIDATES`].
fn bounded_candidates<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> Result<Vec<CandidateDoc>, D::Error> {
    crate::io::json::at_most(d, MAX_SHARE_CANDIDATES)
}

/// A candidate's `members`, at most [`MAX_MEMBERS`].
fn bounded_members<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<MemberFigures>, D::Error> {
    crate::io::json::at_most(d, MAX_MEMBERS)
}

/// One member's figures of a candidate: `[energy_j, time_s, arrives,
/// reserve_kept]`.
pub type MemberFigures = (Option<f64>, Option<f64>, bool, bool);

/// What a share report holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ShareReport {
    /// [`SHARE_KIND`].
    pub kind: String,
    /// The glider-plan version that wrote it (a merge by another version
    /// is refused: its candidates may differ).
    pub version: String,
    /// The command and its settings.
    pub command: ShareCommand,
    /// The mission it was made for.
    pub mission: MissionId,
    /// Which share, K of N.
    pub share: ShareDoc,
    /// The ensemble's member count.
    pub members: usize,
    /// The members whose own candidates this share made, `[first, end)`.
    pub members_made: [usize; 2],
    /// The share's candidates in the one-machine order, each flown in
    /// every member.
    #[serde(deserialize_with = "bounded_candidates")]
    #[schemars(length(max = 4064))]
    pub candidates: Vec<CandidateDoc>,
}

/// K of N.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ShareDoc {
    /// K, 1..=N.
    pub index: usize,
    /// N.
    pub count: usize,
}

/// The command a share ran, with the settings that shape its candidates.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "name", rename_all = "snake_case", deny_unknown_fields)]
pub enum ShareCommand {
    /// `optimize`.
    Optimize {
        /// `--model`.
        model: String,
    },
    /// `route`.
    Route {
        /// `--model`.
        model: String,
        /// `--resolution-km` (`null`: the field's grid spacing).
        resolution_km: Option<f64>,
        /// `--headings`.
        headings: usize,
        /// `--objective`: `energy` or `time`.
        objective: String,
        /// `--turn-penalty`, m per degree (`null`: the mission's).
        #[serde(default)]
        turn_penalty_m_per_deg: Option<f64>,
    },
}

/// The mission a share was made for.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MissionId {
    /// The mission file's name (not its folder).
    pub file: String,
    /// FNV-1a 64 of the mission file's bytes and of each input's name and
    /// size, `fnv1a64:` and 16 hex digits.
    pub hash: String,
    /// The files the mission read (vehicle, current, bathymetry): name
    /// and size, bytes.
    pub inputs: Vec<(String, u64)>,
}

/// One candidate: where it comes from, what it is, its members' figures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CandidateDoc {
    /// The generator of its group.
    #[schemars(with = "serde_json::Value")]
    pub origin: Origin,
    /// Its place in the group (0: the group's own plan).
    pub variant: usize,
    /// What it is.
    pub label: String,
    /// Per member: `[energy_j, time_s, arrives, reserve_kept]`, energy and
    /// time `null` where the plan cannot be flown there.
    #[serde(deserialize_with = "bounded_members")]
    #[schemars(length(max = 1000))]
    pub members: Vec<MemberFigures>,
    /// Weighted mean energy, J.
    pub energy_mean_j: Option<f64>,
    /// Weighted p90 energy, J.
    pub energy_p90_j: Option<f64>,
    /// Weighted mean time, s.
    pub time_mean_s: Option<f64>,
    /// Weighted p90 time, s.
    pub time_p90_s: Option<f64>,
    /// Weighted share arriving.
    pub p_arrive: f64,
    /// Weighted share keeping the reserve.
    pub p_reserve: f64,
    /// The robust statistic minimised (`null`: infinite, a member cannot
    /// fly it).
    pub score: Option<f64>,
}

impl CandidateDoc {
    /// As written.
    pub fn of(j: &Judged) -> CandidateDoc {
        let s = &j.spread;
        CandidateDoc {
            origin: j.origin,
            variant: j.variant,
            label: j.label.clone(),
            members: s
                .members
                .iter()
                .map(|r| (r.energy_j, r.time_s, r.arrives, r.reserve_kept))
                .collect(),
            energy_mean_j: s.energy_mean_j,
            energy_p90_j: s.energy_p90_j,
            time_mean_s: s.time_mean_s,
            time_p90_s: s.time_p90_s,
            p_arrive: s.p_arrive,
            p_reserve: s.p_reserve,
            score: s.score.is_finite().then_some(s.score),
        }
    }

    /// As judged.
    pub fn judged(&self) -> Judged {
        Judged {
            origin: self.origin,
            variant: self.variant,
            label: self.label.clone(),
            spread: Spread {
                members: self
                    .members
                    .iter()
                    .enumerate()
                    .map(
                        |(member, &(energy_j, time_s, arrives, reserve_kept))| MemberRun {
                            member,
                            energy_j,
                            time_s,
                            arrives,
                            reserve_kept,
                        },
                    )
                    .collect(),
                energy_mean_j: self.energy_mean_j,
                energy_p90_j: self.energy_p90_j,
                time_mean_s: self.time_mean_s,
                time_p90_s: self.time_p90_s,
                p_arrive: self.p_arrive,
                p_reserve: self.p_reserve,
                score: self.score.unwrap_or(f64::INFINITY),
            },
        }
    }
}

/// FNV-1a 64 of `parts` in order, each preceded by its length (so the
/// parts' boundaries count).
fn fnv1a64(parts: &[&[u8]]) -> u64 {
    use std::hash::Hasher;
    let mut h = fnv::FnvHasher::default();
    for p in parts {
        h.write(&(p.len() as u64).to_le_bytes());
        h.write(p);
    }
    h.finish()
}

/// The identity of the mission at `path` as loaded: a share's and a
/// merge's must be equal. A mission read from standard input has none.
pub fn mission_id(path: &Path, loaded: &LoadedMission) -> Result<MissionId, AppError> {
    if path.as_os_str() == crate::io::mission::STDIN_PATH {
        return Err(AppError::Argument {
            flag: "MISSION".into(),
            message: "-: shares and merge read the mission from a file (each reads it again)"
                .into(),
        });
    }
    let read = |p: &Path| {
        std::fs::read(p).map_err(|source| IoError::Read {
            file: p.display().to_string(),
            source,
        })
    };
    let bytes = read(path)?;
    let name = |p: &Path| {
        p.file_name()
            .map_or_else(|| p.display().to_string(), |n| n.to_string_lossy().into())
    };
    let mut inputs = Vec::new();
    for f in &loaded.files {
        let size = std::fs::metadata(f).map(|m| m.len()).unwrap_or(0);
        inputs.push((name(f), size));
    }
    let sizes: Vec<[u8; 8]> = inputs.iter().map(|(_, s)| s.to_le_bytes()).collect();
    let mut parts: Vec<&[u8]> = vec![&bytes];
    for ((n, _), s) in inputs.iter().zip(&sizes) {
        parts.push(n.as_bytes());
        parts.push(s);
    }
    Ok(MissionId {
        file: name(path),
        hash: format!("fnv1a64:{:016x}", fnv1a64(&parts)),
        inputs,
    })
}

/// The share report of `judged` (share `share` of the mission at `path`),
/// as the JSON text written (pretty, newline-terminated).
pub fn share_report(
    path: &Path,
    loaded: &LoadedMission,
    command: ShareCommand,
    share: Share,
    judged: &[Judged],
) -> Result<String, AppError> {
    let members = loaded.ensemble.as_ref().map_or(0, |e| e.members.len());
    let made = share.members(members);
    let r = ShareReport {
        kind: SHARE_KIND.into(),
        version: env!("CARGO_PKG_VERSION").into(),
        command,
        mission: mission_id(path, loaded)?,
        share: ShareDoc {
            index: share.index,
            count: share.count,
        },
        members,
        members_made: [made.start, made.end],
        candidates: judged.iter().map(CandidateDoc::of).collect(),
    };
    let text = serde_json::to_string_pretty(&r).map_err(|e| AppError::Output {
        file: "share report".into(),
        message: e.to_string(),
    })?;
    Ok(text + "\n")
}

/// Reads share reports; each must be a share report (its `kind`) of this
/// version, at most [`MAX_SHARE_BYTES`]. Their command is checked against
/// each other by [`check_shares`].
pub fn read_shares(files: &[PathBuf]) -> Result<Vec<(PathBuf, ShareReport)>, AppError> {
    let mut out = Vec::new();
    for f in files {
        let name = f.display().to_string();
        let text = crate::io::json::read_text(f, MAX_SHARE_BYTES)?;
        // The kind first, so a plan.json given by mistake is named as such.
        let kind = match kind_of(&text) {
            Some(k) => k,
            // Not JSON (or cut short): its syntax error, with its line.
            None => {
                crate::io::json::parse::<serde::de::IgnoredAny>(&text, &name)?;
                None
            }
        };
        if kind.as_deref() != Some(SHARE_KIND) {
            return Err(bad(f, not_a_share(kind.as_deref())));
        }
        let r: ShareReport = crate::io::json::parse_explained(&text, &name)?;
        if r.version != env!("CARGO_PKG_VERSION") {
            return Err(bad(
                f,
                format!(
                    "written by glider-plan {}, this is {}: run every share with one version",
                    r.version,
                    env!("CARGO_PKG_VERSION")
                ),
            ));
        }
        out.push((f.clone(), r));
    }
    Ok(out)
}

/// The `kind` of a JSON document (`Some(None)`: none, or not a string),
/// read without holding the rest; `None` if the text is not JSON.
fn kind_of(text: &str) -> Option<Option<String>> {
    /// Only the kind; every other field skipped unread.
    #[derive(Deserialize)]
    struct Kind {
        kind: Option<serde_json::Value>,
    }
    let k: Kind = serde_json::from_str(crate::io::json::strip_bom(text)).ok()?;
    Some(k.kind.map(|v| match v {
        serde_json::Value::String(s) => s,
        other => other.to_string(),
    }))
}

/// Why a document of `kind` is not a share report this version reads.
fn not_a_share(kind: Option<&str>) -> String {
    let base = SHARE_KIND.trim_end_matches(|c: char| c.is_ascii_digit());
    match kind {
        Some(k) if k.starts_with(base) => format!(
            "a share report of format `{k}`; this glider-plan reads `{SHARE_KIND}`: make every share and the merge with one glider-plan version"
        ),
        _ => format!(
            "not a share report (its `kind` is {}, a share's is `{SHARE_KIND}`; made by `optimize` or `route` with --members K/N)",
            kind.map_or_else(|| "missing".into(), |k| format!("`{k}`"))
        ),
    }
}

/// A bad share, named.
fn bad(file: &Path, message: String) -> AppError {
    AppError::Mission {
        file: file.display().to_string(),
        message,
    }
}

/// Checks `shares` against the mission at `path` as loaded and each
/// other — the same mission, command and settings, N, member count; every
/// share 1..=N once, each of the members and candidates its K/N makes —
/// and gives their candidates in the one-machine order.
pub fn check_shares(
    path: &Path,
    loaded: &LoadedMission,
    shares: &[(PathBuf, ShareReport)],
) -> Result<Vec<Judged>, AppError> {
    let Some(ens) = &loaded.ensemble else {
        return Err(AppError::Mission {
            file: path.display().to_string(),
            message: "merge needs an ensemble mission (its current an ensemble or a file with a member dimension)".into(),
        });
    };
    let id = mission_id(path, loaded)?;
    let Some((first_file, first)) = shares.first() else {
        return Err(AppError::Argument {
            flag: "SHARE".into(),
            message: "no share reports given".into(),
        });
    };
    let n = first.share.count;
    // By K; a map, not a vector of N slots: N is checked per share below
    // (N <= the member count), and a file's N may be anything.
    let mut by_k = std::collections::BTreeMap::<usize, &(PathBuf, ShareReport)>::new();
    for s @ (f, r) in shares {
        if r.mission != id {
            return Err(bad(f, mission_mismatch(&r.mission, &id, path)));
        }
        if r.command != first.command {
            return Err(bad(
                f,
                format!(
                    "made by another command or settings ({:?}) than {} ({:?})",
                    r.command,
                    first_file.display(),
                    first.command
                ),
            ));
        }
        if r.share.count != n {
            return Err(bad(
                f,
                format!(
                    "share {}/{} beside {}'s {}/{n}: every share of one run has the same N",
                    r.share.index,
                    r.share.count,
                    first_file.display(),
                    first.share.index
                ),
            ));
        }
        if r.members != ens.members.len() {
            return Err(bad(
                f,
                format!(
                    "made for {} members, the mission has {}",
                    r.members,
                    ens.members.len()
                ),
            ));
        }
        let share = Share::parse(&format!("{}/{n}", r.share.index), r.members)
            .map_err(|e| bad(f, format!("share {}/{n}: {e}", r.share.index)))?;
        let made = share.members(r.members);
        if r.members_made != [made.start, made.end] {
            return Err(bad(
                f,
                format!(
                    "share {}/{n} made members {:?}, it should make [{}, {})",
                    r.share.index, r.members_made, made.start, made.end
                ),
            ));
        }
        check_candidates(f, r, share)?;
        check_figures(f, r, loaded)?;
        if let Some((other, _)) = by_k.insert(r.share.index, s) {
            return Err(bad(
                f,
                format!(
                    "share {}/{n} given twice (also {})",
                    r.share.index,
                    other.display()
                ),
            ));
        }
    }
    let missing: Vec<String> = (1..=n)
        .filter(|k| !by_k.contains_key(k))
        .map(|k| format!("{k}/{n}"))
        .collect();
    if !missing.is_empty() {
        return Err(AppError::Argument {
            flag: "SHARE".into(),
            message: format!(
                "share {} missing (given: {})",
                missing.join(", "),
                shares
                    .iter()
                    .map(|(f, _)| f.display().to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        });
    }
    Ok(by_k
        .into_values()
        .flat_map(|(_, r)| r.candidates.iter().map(CandidateDoc::judged))
        .collect())
}

/// The share file holding candidate `index` of the merged order (the
/// shares by K, each's candidates in order): the file to name when that
/// candidate, made again, does not fly as its share said.
pub fn file_of_candidate(shares: &[(PathBuf, ShareReport)], index: usize) -> Option<&Path> {
    let mut by_k: Vec<&(PathBuf, ShareReport)> = shares.iter().collect();
    by_k.sort_by_key(|(_, r)| r.share.index);
    let mut at = index;
    for (f, r) in by_k {
        if at < r.candidates.len() {
            return Some(f.as_path());
        }
        at -= r.candidates.len();
    }
    None
}

/// Each candidate's figures must follow from its members' energies and
/// times as the planner derives them (arrivals, reserves, means,
/// percentiles and the score, to the bit, with the mission's weights and
/// goal): a share edited by hand, or damaged, is refused naming the
/// candidate and the figure. (Members' energies and times edited together
/// with every figure derived from them pass here; if that candidate is
/// chosen, the merge's flight of it again refuses it.)
fn check_figures(f: &Path, r: &ShareReport, loaded: &LoadedMission) -> Result<(), AppError> {
    let Some(ens) = &loaded.ensemble else {
        return Ok(());
    };
    for (i, c) in r.candidates.iter().enumerate() {
        let at = |why: String| bad(f, format!("candidates[{i}] (`{}`): {why}", c.label));
        let mut flown = Vec::with_capacity(c.members.len());
        for (k, &(e, t, _, _)) in c.members.iter().enumerate() {
            flown.push(match (e, t) {
                (Some(e), Some(t)) if e >= 0.0 && t > 0.0 => Some((e, t)),
                (None, None) => None,
                _ => {
                    return Err(at(format!(
                        "members[{k}]: energy {e:?} J and time {t:?} s are not a flight (both >= 0, time > 0, or both null)"
                    )));
                }
            });
        }
        let want = crate::plan::ensemble::spread_from(
            &flown,
            &ens.members,
            loaded.mission.objective,
            &ens.goal,
        );
        let got = c.judged().spread;
        if let Some(field) = first_difference(&got, &want) {
            return Err(at(format!(
                "its `{field}` does not follow from its members' energies and times (edited or damaged? make the share again)"
            )));
        }
    }
    Ok(())
}

/// The first figure in which `got` differs from `want`, by name.
fn first_difference(got: &Spread, want: &Spread) -> Option<String> {
    if let Some((k, _)) = got
        .members
        .iter()
        .zip(&want.members)
        .enumerate()
        .find(|(_, (a, b))| a != b)
    {
        return Some(format!("members[{k}]"));
    }
    let same = |a: Option<f64>, b: Option<f64>| a.map(f64::to_bits) == b.map(f64::to_bits);
    [
        ("energy_mean_j", same(got.energy_mean_j, want.energy_mean_j)),
        ("energy_p90_j", same(got.energy_p90_j, want.energy_p90_j)),
        ("time_mean_s", same(got.time_mean_s, want.time_mean_s)),
        ("time_p90_s", same(got.time_p90_s, want.time_p90_s)),
        ("p_arrive", same(Some(got.p_arrive), Some(want.p_arrive))),
        ("p_reserve", same(Some(got.p_reserve), Some(want.p_reserve))),
        ("score", same(Some(got.score), Some(want.score))),
    ]
    .into_iter()
    .find(|(_, ok)| !ok)
    .map(|(f, _)| f.to_string())
}

/// Each candidate of a share comes from a group the share makes, flown
/// in every member.
fn check_candidates(f: &Path, r: &ShareReport, share: Share) -> Result<(), AppError> {
    let made = share.members(r.members);
    // (group, variant) in the one-machine order: the shared groups by
    // generator, then the members', each group's variants 0, 1, ...
    let key = |c: &CandidateDoc| match c.origin {
        Origin::Shared { generator } => (0, generator, c.variant),
        Origin::Member { member } => (1, member, c.variant),
    };
    for (i, w) in r.candidates.windows(2).enumerate() {
        let (a, b) = (key(&w[0]), key(&w[1]));
        let next = if (a.0, a.1) == (b.0, b.1) {
            b.2 == a.2 + 1
        } else {
            (a.0, a.1) < (b.0, b.1) && b.2 == 0
        };
        if !next {
            return Err(bad(
                f,
                format!(
                    "candidates[{}] (`{}`) does not follow candidates[{i}] (`{}`) as a share lists them (a candidate removed, repeated or moved?): make the share again",
                    i + 1,
                    w[1].label,
                    w[0].label
                ),
            ));
        }
    }
    if let Some(c) = r.candidates.first()
        && c.variant != 0
    {
        return Err(bad(
            f,
            format!(
                "candidates[0] (`{}`) is variant {} of its group, a share lists variant 0 first",
                c.label, c.variant
            ),
        ));
    }
    for (i, c) in r.candidates.iter().enumerate() {
        let ours = match c.origin {
            Origin::Shared { .. } => share.is_first(),
            Origin::Member { member } => made.contains(&member),
        };
        if !ours || c.members.len() != r.members {
            return Err(bad(
                f,
                format!(
                    "candidates[{i}] (`{}`): {}",
                    c.label,
                    if ours {
                        format!("flown in {} members, not {}", c.members.len(), r.members)
                    } else {
                        format!("not made by share {}/{}", share.index, share.count)
                    }
                ),
            ));
        }
    }
    Ok(())
}

/// Why a share's mission is not the merge's, as precisely as the
/// identities tell.
fn mission_mismatch(share: &MissionId, now: &MissionId, path: &Path) -> String {
    let head = if share.file == now.file && share.inputs == now.inputs {
        format!(
            "made for {} as it was before it was edited (share: {}, the file now {}): make the shares again",
            path.display(),
            share.hash,
            now.hash
        )
    } else {
        format!(
            "made for another mission than {} (share: {} {}, now {})",
            path.display(),
            share.file,
            share.hash,
            now.hash
        )
    };
    let differ: Vec<String> = share
        .inputs
        .iter()
        .zip(&now.inputs)
        .filter(|(a, b)| a != b)
        .map(|((n, s), (m, t))| format!("{n} ({s} bytes) now {m} ({t} bytes)"))
        .collect();
    if differ.is_empty() {
        head
    } else {
        format!("{head}: {}", differ.join(", "))
    }
}

/// The share command of a `route` request.
pub fn route_command(req: &super::route::RouteRequest) -> ShareCommand {
    ShareCommand::Route {
        model: req.model.name().into(),
        resolution_km: req.resolution_km,
        headings: req.headings,
        objective: match req.objective {
            crate::plan::route::RouteObjective::Energy => "energy".into(),
            crate::plan::route::RouteObjective::Time => "time".into(),
        },
        turn_penalty_m_per_deg: req.turn_penalty_m_per_deg,
    }
}

/// The cycle model a share names.
pub fn model_kind(name: &str) -> Result<crate::model::CycleModelKind, AppError> {
    crate::model::CycleModelKind::ALL
        .into_iter()
        .find(|k| k.name() == name)
        .ok_or_else(|| AppError::Argument {
            flag: "SHARE".into(),
            message: format!("command.model `{name}` is no cycle model"),
        })
}

/// The `route` request a share's command records (`mission_file` names
/// the mission in errors).
pub fn route_request(
    command: &ShareCommand,
    mission_file: &str,
) -> Result<Option<super::route::RouteRequest>, AppError> {
    let ShareCommand::Route {
        model,
        resolution_km,
        headings,
        objective,
        turn_penalty_m_per_deg,
    } = command
    else {
        return Ok(None);
    };
    use crate::plan::route::RouteObjective;
    let objective = match objective.as_str() {
        "energy" => RouteObjective::Energy,
        "time" => RouteObjective::Time,
        o => {
            return Err(AppError::Argument {
                flag: "SHARE".into(),
                message: format!("command.objective `{o}` is neither energy nor time"),
            });
        }
    };
    Ok(Some(super::route::RouteRequest {
        model: model_kind(model)?,
        resolution_km: *resolution_km,
        headings: *headings,
        objective,
        turn_penalty_m_per_deg: *turn_penalty_m_per_deg,
        mission_file: mission_file.into(),
    }))
}
