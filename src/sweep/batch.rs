//! Streaming batch evaluation: JSON lines in, one outcome per case out, in
//! input order. A chunk of lines is read, parsed and evaluated in parallel
//! and handed on in order, so memory stays flat for any input length.

use std::borrow::Cow;
use std::collections::HashMap;
use std::io::BufRead;
use std::sync::atomic::{AtomicU64, Ordering};

use rayon::prelude::*;
use serde::Deserialize;
use serde_json::value::RawValue;

use super::axis::AxisKind;
use super::engine::run_ordered;
use super::{CaseError, SweepError};
use crate::model::{CycleConditions, CycleModel, CycleResult, CycleSetting, PhaseSetting};

/// Lines read per chunk.
pub const CHUNK_LINES: usize = 65_536;
/// Bytes read per chunk (a chunk ends at whichever limit comes first).
pub const CHUNK_BYTES: usize = 16 << 20;
/// Longest accepted line; a longer one is an error line (and is not kept
/// in memory).
pub const MAX_LINE_BYTES: usize = 1 << 20;

/// One case: the fields of `evaluate`'s flags, in interface units.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BatchCase<'a> {
    /// Descent V_r (and the ascent's unless `speed_ascent_mps`), m/s.
    pub speed_mps: f64,
    /// Descent |gamma| (and the ascent's unless `gamma_ascent_deg`), degrees.
    pub gamma_deg: f64,
    /// Dive depth, m.
    pub depth_m: f64,
    /// Ascent V_r, m/s.
    #[serde(default)]
    pub speed_ascent_mps: Option<f64>,
    /// Ascent |gamma|, degrees.
    #[serde(default)]
    pub gamma_ascent_deg: Option<f64>,
    /// Vertical current V_f3, m/s, positive down.
    #[serde(default)]
    pub current_down_mps: f64,
    /// Surface time per cycle, s.
    #[serde(default)]
    pub t_add_s: f64,
    /// Communication time per cycle, s.
    #[serde(default)]
    pub t_com_s: f64,
    /// Vehicle name or file; the run's default when absent.
    #[serde(default, borrow)]
    pub vehicle: Option<Cow<'a, str>>,
    /// The caller's id, echoed verbatim (any JSON value, `null` included).
    #[serde(default, borrow, deserialize_with = "present_id")]
    pub id: Option<&'a RawValue>,
}

/// An `id` that is present is echoed, even `null` (`Option`'s own
/// deserializer would read `null` as absent). One holding a lone UTF-16
/// surrogate escape is refused: echoed, strict JSON readers would reject
/// the output line.
fn present_id<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Option<&'de RawValue>, D::Error> {
    let raw: &RawValue = Deserialize::deserialize(d)?;
    if raw.get().contains("\\u") && serde_json::from_str::<serde_json::Value>(raw.get()).is_err() {
        return Err(serde::de::Error::custom(
            "holds a lone UTF-16 surrogate escape (\\ud800-\\udfff without its pair)",
        ));
    }
    Ok(Some(raw))
}

impl BatchCase<'_> {
    /// The model's setting and conditions, range-checked like `evaluate`'s
    /// flags; the error names the field.
    #[inline]
    pub fn setting(&self) -> Result<(CycleSetting, CycleConditions), CaseError> {
        use AxisKind as K;
        let chk = |k: AxisKind, v: f64| k.check_field(v);
        let speed = chk(K::Speed, self.speed_mps)?;
        let gamma = chk(K::Gamma, self.gamma_deg)?;
        let depth = chk(K::Depth, self.depth_m)?;
        let speed2 = match self.speed_ascent_mps {
            Some(v) => chk(K::SpeedAscent, v)?,
            None => speed,
        };
        let gamma2 = match self.gamma_ascent_deg {
            Some(v) => chk(K::GammaAscent, v)?,
            None => gamma,
        };
        Ok((
            CycleSetting {
                descent: PhaseSetting::from_deg(speed, gamma),
                ascent: PhaseSetting::from_deg(speed2, gamma2),
                depth_m: depth,
            },
            CycleConditions {
                current_down_mps: chk(K::CurrentDown, self.current_down_mps)?,
                t_add_s: chk(K::TAdd, self.t_add_s)?,
                t_com_s: chk(K::TCom, self.t_com_s)?,
            },
        ))
    }
}

impl BatchCase<'static> {
    /// A case of these numbers (no vehicle, no id).
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        speed_mps: f64,
        gamma_deg: f64,
        depth_m: f64,
        speed_ascent_mps: Option<f64>,
        gamma_ascent_deg: Option<f64>,
        current_down_mps: f64,
        t_add_s: f64,
        t_com_s: f64,
    ) -> Self {
        Self {
            speed_mps,
            gamma_deg,
            depth_m,
            speed_ascent_mps,
            gamma_ascent_deg,
            current_down_mps,
            t_add_s,
            t_com_s,
            vehicle: None,
            id: None,
        }
    }
}

impl BatchCase<'_> {
    /// As [`BatchCase::setting`], also refusing a dive deeper than the
    /// model's density table reaches (as `evaluate` does).
    #[inline]
    pub fn setting_for<M: CycleModel + ?Sized>(
        &self,
        m: &M,
    ) -> Result<(CycleSetting, CycleConditions), CaseError> {
        let (s, cond) = self.setting()?;
        let max = m.ecm().glide().density().max_depth_m();
        if s.depth_m > max {
            return Err(CaseError::BeyondDensityTable {
                depth_m: s.depth_m,
                max_m: max,
            });
        }
        Ok((s, cond))
    }
}

/// Parses one line into a case; the error names the field and column.
pub fn parse_case(line: &[u8]) -> Result<BatchCase<'_>, CaseError> {
    serde_json::from_slice(line).map_err(|_| {
        // Parse again with path tracking: only bad lines pay for it.
        let de = &mut serde_json::Deserializer::from_slice(line);
        match serde_path_to_error::deserialize::<_, BatchCase>(de) {
            Ok(_) => CaseError::Malformed,
            Err(e) => {
                let mut path = e.path().to_string();
                if path == "." {
                    path.clear();
                }
                let inner = e.into_inner();
                let msg = inner.to_string();
                let msg = msg.rfind(" at line ").map_or(&msg[..], |i| &msg[..i]);
                CaseError::Parse {
                    syntax: matches!(
                        inner.classify(),
                        serde_json::error::Category::Syntax | serde_json::error::Category::Eof
                    ),
                    path,
                    message: msg.to_string(),
                    column: inner.column(),
                }
            }
        }
    })
}

/// Models by vehicle name, each built once on first use; `E` is the
/// builder's error.
pub struct ModelCache<M, F, E = String> {
    models: Vec<M>,
    by_name: HashMap<String, Result<usize, E>>,
    make: F,
    default: usize,
}

impl<M, F, E> ModelCache<M, F, E>
where
    M: CycleModel,
    F: FnMut(&str) -> Result<M, E>,
    E: Clone,
{
    /// A cache whose cases without a `vehicle` use `default_vehicle`; `make`
    /// builds a model from a name or path.
    pub fn new(default_vehicle: &str, mut make: F) -> Result<Self, E> {
        let m = make(default_vehicle)?;
        let mut by_name = HashMap::new();
        by_name.insert(default_vehicle.to_string(), Ok(0));
        Ok(Self {
            models: vec![m],
            by_name,
            make,
            default: 0,
        })
    }

    /// The model index for a name (the default for `None`); a name that
    /// fails is remembered, so it fails fast on every later line.
    pub fn resolve(&mut self, name: Option<&str>) -> Result<usize, E> {
        let Some(name) = name else {
            return Ok(self.default);
        };
        if let Some(r) = self.by_name.get(name) {
            return r.clone();
        }
        let r = (self.make)(name).map(|m| {
            self.models.push(m);
            self.models.len() - 1
        });
        self.by_name.insert(name.to_string(), r.clone());
        r
    }

    /// The models built so far.
    pub fn models(&self) -> &[M] {
        &self.models
    }
}

/// What came of one input line.
#[derive(Debug, Clone, Copy)]
pub enum Outcome<'a> {
    /// The model's result for a dive to `depth_m`.
    Evaluated {
        /// Dive depth, m.
        depth_m: f64,
        /// The result.
        result: &'a CycleResult,
    },
    /// The line is not a valid case.
    Error(&'a str),
}

/// One input line's outcome, with its 1-based line number and the case's id.
#[derive(Debug, Clone, Copy)]
pub struct CaseOutcome<'a> {
    /// 1-based line number in the input.
    pub line: u64,
    /// The case's `id`, verbatim, when it has one.
    pub id: Option<&'a RawValue>,
    /// Result or error.
    pub outcome: Outcome<'a>,
}

/// Counts of a batch run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct BatchStats {
    /// Lines read (blank ones included).
    pub lines: u64,
    /// Cases evaluated.
    pub cases: u64,
    /// Lines that were not valid cases.
    pub errors: u64,
}

struct LineRef {
    number: u64,
    start: usize,
    end: usize,
    too_long: bool,
}

enum Parsed<'a> {
    Blank,
    Case(BatchCase<'a>, Result<usize, String>),
    Error(Option<&'a RawValue>, String),
}

/// Reads one line (without its `\n` or `\r\n`) onto `out`, keeping at most
/// `cap` bytes of it. `None` at the end of input; `Some(true)` when the
/// line was longer than `cap`.
fn read_line_capped<R: BufRead>(
    r: &mut R,
    out: &mut Vec<u8>,
    cap: usize,
) -> std::io::Result<Option<bool>> {
    let start = out.len();
    let (mut any, mut too_long) = (false, false);
    let mut seen = 0usize;
    loop {
        let buf = match r.fill_buf() {
            Ok(b) => b,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(e),
        };
        if buf.is_empty() {
            break;
        }
        any = true;
        let (take, done) = match buf.iter().position(|&b| b == b'\n') {
            Some(i) => (i, true),
            None => (buf.len(), false),
        };
        let room = cap.saturating_sub(out.len() - start);
        too_long |= take > room;
        out.extend_from_slice(&buf[..take.min(room)]);
        r.consume(take + done as usize);
        if done {
            break;
        }
        // A line without end (`/dev/zero`, a binary file) is not JSON lines:
        // give up rather than read for ever.
        seen += take;
        if seen > MAX_LINE_BYTES * 64 {
            return Err(std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                format!(
                    "a line of more than {} MiB without a newline: not JSON lines",
                    (MAX_LINE_BYTES * 64) >> 20
                ),
            ));
        }
    }
    if !any {
        return Ok(None);
    }
    if out.last() == Some(&b'\r') && !too_long {
        out.pop();
    }
    Ok(Some(too_long))
}

/// Runs a batch: reads `input` line by line, evaluates each case with the
/// model its `vehicle` names (built once through `models`), and streams
/// the outcomes: `per_case` turns each into the block buffer `T` (in
/// parallel), `consume` takes the buffers in input order. Blank lines are
/// skipped; a bad line becomes an [`Outcome::Error`] and the run goes on.
/// `progress(lines_done, 0)` after each chunk (the total is unknown).
///
/// # Panics
/// If `bufs` is empty.
pub fn run_batch<M, F, E, R, T>(
    input: R,
    models: &mut ModelCache<M, F, E>,
    bufs: &mut [T],
    per_case: impl Fn(&CaseOutcome, &mut T) + Sync,
    consume: impl FnMut(&mut T) -> std::io::Result<()> + Send,
    progress: &mut (dyn FnMut(u64, u64) + Send),
) -> Result<BatchStats, SweepError>
where
    M: CycleModel,
    F: FnMut(&str) -> Result<M, E> + Send,
    E: Clone + std::fmt::Display + Send,
    R: BufRead + Send,
    T: Send,
{
    // The serial parts (reading, vehicles) run on a pool thread too: a
    // caller's thread next to a full pool would be one thread too many for
    // the cores, and the pool's spinning would slow it down.
    let per_case = &per_case;
    rayon::scope(|_| run_batch_on_pool(input, models, bufs, per_case, consume, progress))
}

fn run_batch_on_pool<M, F, E, R, T>(
    mut input: R,
    models: &mut ModelCache<M, F, E>,
    bufs: &mut [T],
    per_case: impl Fn(&CaseOutcome, &mut T) + Sync,
    mut consume: impl FnMut(&mut T) -> std::io::Result<()> + Send,
    progress: &mut (dyn FnMut(u64, u64) + Send),
) -> Result<BatchStats, SweepError>
where
    M: CycleModel,
    F: FnMut(&str) -> Result<M, E>,
    E: Clone + std::fmt::Display,
    R: BufRead,
    T: Send,
{
    let mut stats = BatchStats::default();
    let mut data: Vec<u8> = Vec::with_capacity(CHUNK_BYTES + MAX_LINE_BYTES);
    let mut lines: Vec<LineRef> = Vec::with_capacity(CHUNK_LINES);
    let mut eof = false;
    while !eof {
        data.clear();
        lines.clear();
        while lines.len() < CHUNK_LINES && data.len() < CHUNK_BYTES {
            let start = data.len();
            match read_line_capped(&mut input, &mut data, MAX_LINE_BYTES)
                .map_err(|source| SweepError::Read { source })?
            {
                None => {
                    eof = true;
                    break;
                }
                Some(too_long) => {
                    stats.lines += 1;
                    if too_long {
                        data.truncate(start);
                    }
                    lines.push(LineRef {
                        number: stats.lines,
                        start,
                        end: data.len(),
                        too_long,
                    });
                }
            }
        }
        if lines.is_empty() {
            break;
        }
        let mut parsed: Vec<Parsed> = lines
            .par_iter()
            .map(|l| {
                let text = &data[l.start..l.end];
                if l.too_long {
                    return Parsed::Error(None, format!("line longer than {MAX_LINE_BYTES} bytes"));
                }
                if text.iter().all(u8::is_ascii_whitespace) {
                    return Parsed::Blank;
                }
                match parse_case(text) {
                    Ok(c) => Parsed::Case(c, Ok(0)),
                    Err(m) => Parsed::Error(None, m.to_string()),
                }
            })
            .collect();
        // Vehicles are resolved in order, on one thread: each is built once.
        for p in &mut parsed {
            if let Parsed::Case(c, m) = p {
                // The message is what the case's output line says.
                *m = models
                    .resolve(c.vehicle.as_deref())
                    .map_err(|e| e.to_string());
            }
        }
        let ms = models.models();
        // Four chunks of blocks per chunk of lines: writing one overlaps
        // computing the next (see `run_ordered`).
        let block = parsed.len().div_ceil(2 * bufs.len().max(1)).max(1);
        let (lines_ref, parsed_ref) = (&lines, &parsed);
        // Integer counts: their sum does not depend on the order of adding.
        let (cases, errors) = (AtomicU64::new(0), AtomicU64::new(0));
        run_ordered(
            0..parsed.len() as u64,
            block,
            bufs,
            |r, buf| {
                let (mut ok, mut bad) = (0, 0);
                for i in r {
                    let i = i as usize;
                    let line = lines_ref[i].number;
                    let (id, outcome): (_, Result<_, Cow<str>>) = match &parsed_ref[i] {
                        Parsed::Blank => continue,
                        Parsed::Error(id, m) => (*id, Err(Cow::Borrowed(m.as_str()))),
                        Parsed::Case(c, Err(m)) => {
                            (c.id, Err(Cow::Owned(format!("field `vehicle`: {m}"))))
                        }
                        Parsed::Case(c, Ok(k)) => (c.id, evaluate(c, &ms[*k])),
                    };
                    let outcome = match &outcome {
                        Ok((depth_m, result)) => {
                            ok += 1;
                            Outcome::Evaluated {
                                depth_m: *depth_m,
                                result,
                            }
                        }
                        Err(m) => {
                            bad += 1;
                            Outcome::Error(m)
                        }
                    };
                    per_case(&CaseOutcome { line, id, outcome }, buf);
                }
                cases.fetch_add(ok, Ordering::Relaxed);
                errors.fetch_add(bad, Ordering::Relaxed);
            },
            |b| consume(b),
            &mut |_, _| {},
        )
        .map_err(|source| SweepError::Write { source })?;
        stats.cases += cases.swap(0, Ordering::Relaxed);
        stats.errors += errors.swap(0, Ordering::Relaxed);
        progress(stats.lines, 0);
    }
    Ok(stats)
}

/// Evaluates a parsed case, or says why it cannot be.
fn evaluate<'a, M: CycleModel>(c: &BatchCase, m: &M) -> Result<(f64, CycleResult), Cow<'a, str>> {
    let (s, cond) = c.setting_for(m).map_err(|e| Cow::Owned(e.to_string()))?;
    Ok((s.depth_m, m.evaluate_cycle(&s, &cond)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn capped_lines() {
        let text = b"ab\r\ncdefgh\n\nxyz";
        let mut r = &text[..];
        let mut out = Vec::new();
        assert_eq!(read_line_capped(&mut r, &mut out, 4).unwrap(), Some(false));
        assert_eq!(out, b"ab");
        out.clear();
        assert_eq!(read_line_capped(&mut r, &mut out, 4).unwrap(), Some(true));
        assert_eq!(out, b"cdef");
        out.clear();
        assert_eq!(read_line_capped(&mut r, &mut out, 4).unwrap(), Some(false));
        assert!(out.is_empty());
        assert_eq!(read_line_capped(&mut r, &mut out, 4).unwrap(), Some(false));
        assert_eq!(out, b"xyz");
        assert_eq!(read_line_capped(&mut r, &mut out, 4).unwrap(), None);
    }

    #[test]
    fn case_errors_name_the_field() {
        let e = parse_case(br#"{"speed_mps":"x","gamma_deg":30,"depth_m":100}"#)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("field `speed_mps`: invalid type"), "{e}");
        let e = parse_case(br#"{"speed_mps":0.3,"gamma_deg":30}"#)
            .unwrap_err()
            .to_string();
        assert!(e.contains("missing field `depth_m`"), "{e}");
        let e = parse_case(br#"{"speed_mps":0.3,"gamma_deg":30,"depth_m":1,"spede":1}"#)
            .unwrap_err()
            .to_string();
        assert!(e.contains("unknown field `spede`"), "{e}");
        let c =
            parse_case(br#"{"speed_mps":0.3,"gamma_deg":95,"depth_m":100,"id":[1,"a"]}"#).unwrap();
        assert_eq!(c.id.unwrap().get(), r#"[1,"a"]"#);
        let e = c.setting().unwrap_err().to_string();
        assert!(e.contains("field `gamma_deg`: value 95 must be"), "{e}");
    }
}
