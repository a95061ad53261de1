//! Row writers for sweeps (CSV or JSON lines) and batch runs (one
//! [`CycleReport`] per line). Numbers are written with the shortest
//! round-trip formatter (the one serde_json uses), straight into a byte
//! buffer: no allocation per row.

use std::fmt::Write as _;

use crate::model::report::{CycleReport, PhaseReport};
use crate::model::{CycleResult, PhaseGlide, Violations};
use crate::sweep::{CaseOutcome, Outcome, SweepRow};

/// The columns of a sweep row, in order (the CSV header; the JSONL keys).
pub const SWEEP_COLUMNS: [&str; 24] = [
    "vehicle",
    "speed_mps",
    "gamma_deg",
    "depth_m",
    "speed_ascent_mps",
    "gamma_ascent_deg",
    "current_north_mps",
    "current_down_mps",
    "t_add_s",
    "t_com_s",
    "feasible",
    "violations",
    "energy_total_j",
    "energy_buoyancy_j",
    "energy_pitch_j",
    "energy_control_j",
    "energy_sensors_j",
    "energy_comms_j",
    "time_navigation_s",
    "time_cycle_s",
    "ballast_descent_kg",
    "ballast_ascent_kg",
    "r_p1_descent_m",
    "r_p1_ascent_m",
];

/// Output format of a sweep.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RowFormat {
    /// Comma-separated values with a header line; empty cells for no number.
    Csv,
    /// One JSON object per line; `null` for no number.
    Jsonl,
}

enum Cell<'a> {
    Num(Option<f64>),
    Bool(bool),
    Str(&'a str),
    Violations(&'a CycleResult),
}

/// Calls `f` with each column's name and value, in [`SWEEP_COLUMNS`] order.
fn cells<'a>(row: &'a SweepRow, f: &mut impl FnMut(&'static str, Cell<'a>)) {
    let p = &row.point;
    let r = &row.result;
    let e = r.energy.as_ref();
    let ballast = |g: &PhaseGlide| g.steady.map(|s| s.ballast_kg);
    let r_p1 = |g: &PhaseGlide| g.steady.map(|s| s.r_p1_m);
    use Cell::*;
    f("vehicle", Str(row.vehicle));
    f("speed_mps", Num(Some(p.speed_mps)));
    f("gamma_deg", Num(Some(p.gamma_deg)));
    f("depth_m", Num(Some(p.depth_m)));
    f("speed_ascent_mps", Num(Some(p.speed_ascent_mps)));
    f("gamma_ascent_deg", Num(Some(p.gamma_ascent_deg)));
    f("current_north_mps", Num(p.current_north_mps));
    f("current_down_mps", Num(Some(p.current_down_mps)));
    f("t_add_s", Num(Some(p.t_add_s)));
    f("t_com_s", Num(Some(p.t_com_s)));
    f("feasible", Bool(r.feasible()));
    f("violations", Violations(r));
    f("energy_total_j", Num(e.map(|e| e.total)));
    f("energy_buoyancy_j", Num(e.map(|e| e.buoyancy)));
    f("energy_pitch_j", Num(e.map(|e| e.pitch)));
    f("energy_control_j", Num(e.map(|e| e.control)));
    f("energy_sensors_j", Num(e.map(|e| e.sensors)));
    f("energy_comms_j", Num(e.map(|e| e.comms)));
    f("time_navigation_s", Num(r.times.navigation));
    f("time_cycle_s", Num(r.times.cycle));
    f("ballast_descent_kg", Num(ballast(&r.descent)));
    f("ballast_ascent_kg", Num(ballast(&r.ascent)));
    f("r_p1_descent_m", Num(r_p1(&r.descent)));
    f("r_p1_ascent_m", Num(r_p1(&r.ascent)));
}

/// A row being assembled on the stack. Numbers are a few to 24 bytes;
/// copying them into a `Vec` one by one costs a `memcpy` call each, which
/// is most of a row's time. Here each copy is two fixed-size (overlapping)
/// moves, and the row reaches the `Vec` in one copy.
struct Line<'a> {
    buf: [u8; LINE_BYTES],
    len: usize,
    out: &'a mut Vec<u8>,
}

const LINE_BYTES: usize = 512;

impl<'a> Line<'a> {
    fn new(out: &'a mut Vec<u8>) -> Self {
        Self {
            buf: [0; LINE_BYTES],
            len: 0,
            out,
        }
    }

    #[inline(always)]
    fn put(&mut self, s: &[u8]) {
        let n = s.len();
        if self.len + 32 > LINE_BYTES || n > 32 {
            self.flush();
            if n > 32 {
                self.out.extend_from_slice(s);
                return;
            }
        }
        let p = self.len;
        // In bounds: the check above leaves 32 bytes of room.
        let d = &mut self.buf[p..p + 32];
        // Two copies of the same width, the second ending at n: together
        // they cover s exactly, whatever n is within the width's range.
        if n >= 16 {
            d[..16].copy_from_slice(&s[..16]);
            d[n - 16..n].copy_from_slice(&s[n - 16..]);
        } else if n >= 8 {
            d[..8].copy_from_slice(&s[..8]);
            d[n - 8..n].copy_from_slice(&s[n - 8..]);
        } else if n >= 4 {
            d[..4].copy_from_slice(&s[..4]);
            d[n - 4..n].copy_from_slice(&s[n - 4..]);
        } else {
            for (i, &b) in s.iter().enumerate() {
                d[i] = b;
            }
        }
        self.len += n;
    }

    #[inline]
    fn byte(&mut self, b: u8) {
        if self.len == LINE_BYTES {
            self.flush();
        }
        self.buf[self.len] = b;
        self.len += 1;
    }

    /// Appends a finite number in its shortest round-trip form; `false`
    /// (and nothing written) for NaN or infinity.
    #[inline(always)]
    fn num(&mut self, v: f64) -> bool {
        if v.is_finite() {
            self.put(zmij::Buffer::new().format_finite(v).as_bytes());
            true
        } else {
            false
        }
    }

    /// A JSON number as serde_json writes it (`null` when not finite).
    #[inline(always)]
    fn json_num(&mut self, v: f64) {
        if !self.num(v) {
            self.put(b"null");
        }
    }

    #[inline(always)]
    fn json_opt(&mut self, v: Option<f64>) {
        match v {
            Some(v) => self.json_num(v),
            None => self.put(b"null"),
        }
    }

    #[inline(always)]
    fn json_bool(&mut self, b: bool) {
        self.put(if b { b"true" } else { b"false" });
    }

    /// `key` (the separator, quoted name and colon) then [`Line::json_num`].
    #[inline(always)]
    fn key_num(&mut self, key: &[u8], v: f64) {
        self.put(key);
        self.json_num(v);
    }

    /// `key` then [`Line::json_bool`].
    #[inline(always)]
    fn key_bool(&mut self, key: &[u8], b: bool) {
        self.put(key);
        self.json_bool(b);
    }

    /// `key` then [`Line::json_str`].
    #[inline(always)]
    fn key_str(&mut self, key: &[u8], s: &str) {
        self.put(key);
        self.json_str(s);
    }

    /// `key` then [`Line::json_opt`].
    #[inline(always)]
    fn key_opt(&mut self, key: &[u8], v: Option<f64>) {
        self.put(key);
        self.json_opt(v);
    }

    fn flush(&mut self) {
        self.out.extend_from_slice(&self.buf[..self.len]);
        self.len = 0;
    }

    /// The broken limits as `phase:limit` joined by `;` (no commas or
    /// quotes, so the cell needs no CSV quoting).
    fn violations(&mut self, r: &CycleResult) {
        let mut first = true;
        for (name, g) in [("descent:", &r.descent), ("ascent:", &r.ascent)] {
            for v in g.violations.as_slice() {
                if !first {
                    self.byte(b';');
                }
                first = false;
                self.put(name.as_bytes());
                self.put(v.limit.name().as_bytes());
            }
        }
    }

    fn json_str(&mut self, s: &str) {
        // Plain ASCII without quotes, backslashes or controls: as is.
        if s.len() <= 32
            && s.bytes()
                .all(|b| (b' '..0x7f).contains(&b) && b != b'"' && b != b'\\')
        {
            self.byte(b'"');
            self.put(s.as_bytes());
            self.byte(b'"');
            return;
        }
        self.flush();
        // Writing JSON into a Vec cannot fail.
        let _ = serde_json::to_writer(&mut *self.out, s);
    }

    fn csv_str(&mut self, s: &str) {
        if s.contains([',', '"', '\n', '\r']) {
            self.flush();
            self.out.push(b'"');
            self.out
                .extend_from_slice(s.replace('"', "\"\"").as_bytes());
            self.out.push(b'"');
        } else {
            self.put(s.as_bytes());
        }
    }
}

/// `fmt::Write` into a line as the inside of a JSON string, escaped as
/// serde_json escapes.
struct JsonEscaped<'l, 'a>(&'l mut Line<'a>);

impl std::fmt::Write for JsonEscaped<'_, '_> {
    fn write_str(&mut self, s: &str) -> std::fmt::Result {
        let l = &mut *self.0;
        let mut start = 0;
        for (i, &b) in s.as_bytes().iter().enumerate() {
            let esc: &[u8] = match b {
                b'"' => b"\\\"",
                b'\\' => b"\\\\",
                b'\n' => b"\\n",
                b'\r' => b"\\r",
                b'\t' => b"\\t",
                0x08 => b"\\b",
                0x0c => b"\\f",
                0..=0x1f => b"",
                _ => continue,
            };
            l.put(&s.as_bytes()[start..i]);
            if esc.is_empty() {
                const HEX: &[u8; 16] = b"0123456789abcdef";
                l.put(b"\\u00");
                l.byte(HEX[(b >> 4) as usize]);
                l.byte(HEX[(b & 0xf) as usize]);
            } else {
                l.put(esc);
            }
            start = i + 1;
        }
        l.put(&s.as_bytes()[start..]);
        Ok(())
    }
}

impl Drop for Line<'_> {
    fn drop(&mut self) {
        self.flush();
    }
}

/// Appends the header line of `format` (empty for JSON lines).
pub fn write_sweep_header(format: RowFormat, out: &mut Vec<u8>) {
    if format == RowFormat::Csv {
        out.extend_from_slice(SWEEP_COLUMNS.join(",").as_bytes());
        out.push(b'\n');
    }
}

/// Appends one sweep row as a line of `format`.
pub fn write_sweep_row(format: RowFormat, row: &SweepRow, out: &mut Vec<u8>) {
    let mut line = Line::new(out);
    let mut first = true;
    match format {
        RowFormat::Csv => cells(row, &mut |_, c| {
            if !first {
                line.byte(b',');
            }
            first = false;
            match c {
                Cell::Num(Some(v)) => {
                    line.num(v);
                }
                Cell::Num(None) => {}
                Cell::Bool(b) => line.put(if b { b"true" } else { b"false" }),
                Cell::Str(s) => line.csv_str(s),
                Cell::Violations(r) => line.violations(r),
            }
        }),
        RowFormat::Jsonl => {
            line.byte(b'{');
            cells(row, &mut |name, c| {
                if !first {
                    line.byte(b',');
                }
                first = false;
                line.byte(b'"');
                line.put(name.as_bytes());
                line.put(b"\":");
                match c {
                    Cell::Num(Some(v)) => {
                        if !line.num(v) {
                            line.put(b"null");
                        }
                    }
                    Cell::Num(None) => line.put(b"null"),
                    Cell::Bool(b) => line.put(if b { b"true" } else { b"false" }),
                    Cell::Str(s) => line.json_str(s),
                    Cell::Violations(r) => {
                        line.byte(b'"');
                        line.violations(r);
                        line.byte(b'"');
                    }
                }
            });
            line.byte(b'}');
        }
    }
    line.byte(b'\n');
}

fn phase_json(l: &mut Line, p: &PhaseReport, violations: &Violations) {
    l.key_num(b"{\"speed_mps\":", p.speed_mps);
    l.key_num(b",\"gamma_deg\":", p.gamma_deg);
    l.key_opt(b",\"alpha_deg\":", p.alpha_deg);
    l.key_opt(b",\"pitch_deg\":", p.pitch_deg);
    l.key_opt(b",\"ballast_kg\":", p.ballast_kg);
    l.key_opt(b",\"oil_ml\":", p.oil_ml);
    l.key_opt(b",\"r_p1_m\":", p.r_p1_m);
    l.key_num(b",\"vertical_speed_mps\":", p.vertical_speed_mps);
    l.key_bool(b",\"feasible\":", p.feasible);
    l.put(b",\"violations\":[");
    // As `ViolationReport` writes them, with the message formatted straight
    // into the line: building its `String` costs an allocation per
    // violation, and two threads allocating contend for malloc's lock.
    for (i, v) in violations.as_slice().iter().enumerate() {
        if i > 0 {
            l.byte(b',');
        }
        l.key_str(b"{\"limit\":", v.limit.name());
        l.key_num(b",\"value\":", v.value);
        l.key_num(b",\"bound\":", v.bound);
        l.key_str(b",\"unit\":", v.limit.unit());
        l.put(b",\"message\":\"");
        // Writing into the line cannot fail.
        let _ = write!(JsonEscaped(l), "{v}");
        l.put(b"\"}");
    }
    l.put(b"]}");
}

/// The fields of a [`CycleReport`] as serde_json writes them (key order
/// and number format alike), without the opening brace. Written by hand
/// because serde's generic path costs a third of a batch run; a test holds
/// it to `serde_json::to_vec` byte for byte.
fn report_fields_json(l: &mut Line, r: &CycleReport, result: &CycleResult) {
    l.key_bool(b"\"feasible\":", r.feasible);
    l.key_num(b",\"depth_m\":", r.depth_m);
    l.put(b",\"descent\":");
    phase_json(l, &r.descent, &result.descent.violations);
    l.put(b",\"ascent\":");
    phase_json(l, &r.ascent, &result.ascent.violations);
    l.key_opt(b",\"oil_volume_m3\":", r.oil_volume_m3);
    let t = &r.time_s;
    l.key_opt(b",\"time_s\":{\"descent\":", t.descent);
    l.key_opt(b",\"ascent\":", t.ascent);
    l.key_opt(b",\"navigation\":", t.navigation);
    l.key_opt(b",\"cycle\":", t.cycle);
    let e = &r.energy_j;
    l.key_opt(b"},\"energy_j\":{\"buoyancy\":", e.buoyancy);
    l.key_opt(b",\"pitch\":", e.pitch);
    l.key_opt(b",\"control\":", e.control);
    l.key_opt(b",\"sensors\":", e.sensors);
    l.key_opt(b",\"comms\":", e.comms);
    l.key_opt(b",\"total\":", e.total);
    l.put(b"}}");
}

/// Appends one batch outcome as a JSON line: the [`CycleReport`] exactly as
/// `evaluate --json` serializes it (compact, with the case's `id` first
/// when it has one), or `{"id":..,"line":N,"error":".."}`.
pub fn write_batch_line(o: &CaseOutcome, out: &mut Vec<u8>) {
    let mut l = Line::new(out);
    l.byte(b'{');
    if let Some(id) = o.id {
        l.put(b"\"id\":");
        l.put(id.get().as_bytes());
        l.byte(b',');
    }
    match o.outcome {
        Outcome::Evaluated { depth_m, result } => {
            // The report of the result without its violations (so without
            // their message strings), which are written from `result`.
            let mut bare = *result;
            bare.descent.violations = Violations::default();
            bare.ascent.violations = Violations::default();
            let mut report = CycleReport::new(&bare, depth_m);
            report.feasible = result.feasible();
            report.descent.feasible = result.descent.feasible();
            report.ascent.feasible = result.ascent.feasible();
            report_fields_json(&mut l, &report, result);
        }
        Outcome::Error(message) => {
            l.put(b"\"line\":");
            l.put(itoa::Buffer::new().format(o.line).as_bytes());
            l.put(b",\"error\":");
            l.json_str(message);
            l.byte(b'}');
        }
    }
    l.byte(b'\n');
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{CycleConditions, CycleSetting, Ecm, Vehicle};
    use crate::sweep::{AxisKind, Grid, SpeedMode};

    fn rows(format: RowFormat) -> Vec<String> {
        let ecm = Ecm::new(&Vehicle::petrel_ii()).unwrap();
        let axes = [
            (AxisKind::Gamma, "15,30"),
            (AxisKind::Depth, "500"),
            (AxisKind::Speed, "0.4"),
        ];
        let grid = Grid::parse(&axes, SpeedMode::Water, "petrel-ii").unwrap();
        (0..grid.len())
            .map(|i| {
                let point = grid.point(i);
                let (s, c) = point.setting();
                let row = SweepRow {
                    index: i,
                    vehicle: "petrel-ii",
                    point,
                    result: ecm.evaluate(&s, &c),
                };
                let mut out = Vec::new();
                write_sweep_row(format, &row, &mut out);
                String::from_utf8(out).unwrap()
            })
            .collect()
    }

    #[test]
    fn cells_follow_the_columns() {
        let r = rows(RowFormat::Jsonl);
        let v: serde_json::Value = serde_json::from_str(&r[1]).unwrap();
        let keys: Vec<&str> = v.as_object().unwrap().keys().map(|k| k.as_str()).collect();
        let mut cols = SWEEP_COLUMNS.to_vec();
        cols.sort();
        let mut keys = keys.clone();
        keys.sort();
        assert_eq!(keys, cols);
        // 15 deg has no steady glide: nulls in JSON, empty cells in CSV.
        let v: serde_json::Value = serde_json::from_str(&r[0]).unwrap();
        assert!(v["energy_total_j"].is_null());
        assert_eq!(v["violations"], "descent:steady_glide;ascent:steady_glide");
        let c = rows(RowFormat::Csv);
        let cells: Vec<&str> = c[0].trim_end().split(',').collect();
        assert_eq!(cells.len(), SWEEP_COLUMNS.len());
        assert_eq!(cells[12], "");
        assert_eq!(&cells[..4], ["petrel-ii", "0.4", "15.0", "500.0"]);
    }

    #[test]
    fn batch_lines_are_serde_json_byte_for_byte() {
        let ecm = Ecm::new(&Vehicle::petrel_ii()).unwrap();
        let mut kinds = std::collections::BTreeSet::new();
        let mut n = 0;
        for z in [0.5, 50.0, 400.0, 1000.0, 5000.0] {
            for g in [10.0, 15.2, 16.0, 25.0, 35.0, 45.0, 60.0, 89.0] {
                for v in [-0.1, 0.0, 0.05, 0.2, 0.4, 0.7, 1.5] {
                    for w in [0.0, 0.03, -0.2] {
                        let mut s = CycleSetting::symmetric(v, g, z);
                        s.ascent.gamma_rad = (g * 0.8f64).to_radians();
                        let c = CycleConditions {
                            current_down_mps: w,
                            t_add_s: 600.0,
                            t_com_s: 300.0,
                        };
                        let result = ecm.evaluate(&s, &c);
                        for p in [&result.descent, &result.ascent] {
                            for x in p.violations.as_slice() {
                                kinds.insert(x.limit.name());
                            }
                        }
                        let o = CaseOutcome {
                            line: 1,
                            id: None,
                            outcome: Outcome::Evaluated {
                                depth_m: z,
                                result: &result,
                            },
                        };
                        let mut mine = Vec::new();
                        write_batch_line(&o, &mut mine);
                        let mut want = serde_json::to_vec(&CycleReport::new(&result, z)).unwrap();
                        want.push(b'\n');
                        assert_eq!(
                            String::from_utf8(mine).unwrap(),
                            String::from_utf8(want).unwrap()
                        );
                        n += 1;
                    }
                }
            }
        }
        assert_eq!(n, 5 * 8 * 7 * 3);
        // Every kind of violation that these settings can break was written.
        for k in [
            "steady_glide",
            "speed",
            "vertical_speed",
            "ballast",
            "r_p1_min",
            "r_p1_max",
        ] {
            assert!(kinds.contains(k), "{k}");
        }
        let raw = serde_json::value::RawValue::from_string("{\"a\": [1]}".into()).unwrap();
        let o = CaseOutcome {
            line: 12,
            id: Some(&raw),
            outcome: Outcome::Error("bad \"x\"\n"),
        };
        let mut out = Vec::new();
        write_batch_line(&o, &mut out);
        assert_eq!(
            out,
            b"{\"id\":{\"a\": [1]},\"line\":12,\"error\":\"bad \\\"x\\\"\\n\"}\n"
        );
    }

    #[test]
    fn escapes_like_serde_json() {
        let text = "a\"b\\c\nd\re\tf\u{8}g\u{c}h\u{1}i\u{1f}j é ∞";
        let mut out = Vec::new();
        {
            let mut l = Line::new(&mut out);
            write!(JsonEscaped(&mut l), "{text}").unwrap();
        }
        let want = serde_json::to_string(text).unwrap();
        assert_eq!(String::from_utf8(out).unwrap(), want[1..want.len() - 1]);
    }

    #[test]
    fn csv_quotes_strings_that_need_it() {
        let mut out = Vec::new();
        Line::new(&mut out).csv_str("a,\"b\"");
        assert_eq!(out, b"\"a,\"\"b\"\"\"");
    }

    #[test]
    fn line_copies_every_length_exactly() {
        let text: Vec<u8> = (0..100u8).map(|i| b'a' + i % 26).collect();
        let mut want = Vec::new();
        let mut out = Vec::new();
        {
            let mut line = Line::new(&mut out);
            for round in 0..40 {
                for n in 0..=40 {
                    let s = &text[round..round + n];
                    line.put(s);
                    want.extend_from_slice(s);
                    line.byte(b'|');
                    want.push(b'|');
                }
            }
        }
        assert_eq!(out, want);
    }
}
