//! Row writers for sweeps (CSV or JSON lines) and batch runs (one
//! [`CycleReport`] per line). Numbers are written with the shortest
//! round-trip formatter (the one serde_json uses), straight into a byte
//! buffer: no allocation per row.

use serde_json::value::RawValue;

use super::report::CycleReport;
use crate::model::{CycleResult, PhaseGlide};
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

/// Appends a finite number in its shortest round-trip form; `false` (and
/// nothing written) for NaN or infinity.
#[inline]
fn push_num(out: &mut Vec<u8>, v: f64) -> bool {
    if v.is_finite() {
        out.extend_from_slice(zmij::Buffer::new().format_finite(v).as_bytes());
        true
    } else {
        false
    }
}

/// Appends the broken limits as `phase:limit` joined by `;` (no commas or
/// quotes, so the cell needs no CSV quoting).
fn push_violations(out: &mut Vec<u8>, r: &CycleResult) {
    let mut first = true;
    for (name, g) in [("descent", &r.descent), ("ascent", &r.ascent)] {
        for v in g.violations.as_slice() {
            if !first {
                out.push(b';');
            }
            first = false;
            out.extend_from_slice(name.as_bytes());
            out.push(b':');
            out.extend_from_slice(v.limit.name().as_bytes());
        }
    }
}

fn push_json_str(out: &mut Vec<u8>, s: &str) {
    // Writing JSON into a Vec cannot fail.
    let _ = serde_json::to_writer(&mut *out, s);
}

fn push_csv_str(out: &mut Vec<u8>, s: &str) {
    if s.contains([',', '"', '\n', '\r']) {
        out.push(b'"');
        out.extend_from_slice(s.replace('"', "\"\"").as_bytes());
        out.push(b'"');
    } else {
        out.extend_from_slice(s.as_bytes());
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
    let mut first = true;
    match format {
        RowFormat::Csv => cells(row, &mut |_, c| {
            if !first {
                out.push(b',');
            }
            first = false;
            match c {
                Cell::Num(Some(v)) => {
                    push_num(out, v);
                }
                Cell::Num(None) => {}
                Cell::Bool(b) => out.extend_from_slice(if b { b"true" } else { b"false" }),
                Cell::Str(s) => push_csv_str(out, s),
                Cell::Violations(r) => push_violations(out, r),
            }
        }),
        RowFormat::Jsonl => {
            out.push(b'{');
            cells(row, &mut |name, c| {
                if !first {
                    out.push(b',');
                }
                first = false;
                out.push(b'"');
                out.extend_from_slice(name.as_bytes());
                out.extend_from_slice(b"\":");
                match c {
                    Cell::Num(Some(v)) => {
                        if !push_num(out, v) {
                            out.extend_from_slice(b"null");
                        }
                    }
                    Cell::Num(None) => out.extend_from_slice(b"null"),
                    Cell::Bool(b) => out.extend_from_slice(if b { b"true" } else { b"false" }),
                    Cell::Str(s) => push_json_str(out, s),
                    Cell::Violations(r) => {
                        out.push(b'"');
                        push_violations(out, r);
                        out.push(b'"');
                    }
                }
            });
            out.push(b'}');
        }
    }
    out.push(b'\n');
}

fn push_id(out: &mut Vec<u8>, id: Option<&RawValue>) {
    if let Some(id) = id {
        out.extend_from_slice(b"\"id\":");
        out.extend_from_slice(id.get().as_bytes());
        out.push(b',');
    }
}

/// Appends one batch outcome as a JSON line: the [`CycleReport`] (with the
/// case's `id` first when it has one), or `{"id":..,"line":N,"error":".."}`.
pub fn write_batch_line(o: &CaseOutcome, out: &mut Vec<u8>) {
    out.push(b'{');
    push_id(out, o.id);
    match o.outcome {
        Outcome::Evaluated { depth_m, result } => {
            let at = out.len();
            let report = CycleReport::new(&result, depth_m);
            // Writing JSON into a Vec cannot fail.
            let _ = serde_json::to_writer(&mut *out, &report);
            // Drop the report's own `{`: the object is already open.
            out.remove(at);
        }
        Outcome::Error(message) => {
            out.extend_from_slice(b"\"line\":");
            out.extend_from_slice(itoa::Buffer::new().format(o.line).as_bytes());
            out.extend_from_slice(b",\"error\":");
            push_json_str(out, message);
            out.push(b'}');
        }
    }
    out.push(b'\n');
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Ecm, Vehicle};
    use crate::sweep::{Axis, AxisKind, Grid, SpeedMode};

    fn rows(format: RowFormat) -> Vec<String> {
        let ecm = Ecm::new(&Vehicle::petrel_ii()).unwrap();
        let grid = Grid::new(
            vec![
                Axis::parse(AxisKind::Gamma, "15,30").unwrap(),
                Axis::parse(AxisKind::Depth, "500").unwrap(),
                Axis::parse(AxisKind::Speed, "0.4").unwrap(),
            ],
            SpeedMode::Water,
            vec!["petrel-ii".into()],
        )
        .unwrap();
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
    fn csv_quotes_strings_that_need_it() {
        let mut out = Vec::new();
        push_csv_str(&mut out, "a,\"b\"");
        assert_eq!(out, b"\"a,\"\"b\"\"\"");
    }
}
