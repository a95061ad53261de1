//! Where each constant of a vehicle made from a Seaglider's files came
//! from (the `.m`'s live assignments, the `.nc`'s `sg_cal_*`, the pilot's
//! `$HD_*`, commented-out lines, defaults), and the grouped warnings that
//! name them: the bookkeeping of `calib_constants::seaglider_vehicle`.

use super::calib_constants::{CalibConstants, LogFacts};
use super::csv::bad;
use crate::io::IoError;

/// The constants of a `.m` file (and a dive's log) as `seaglider_vehicle`
/// reads them, with where each value came from so far.
#[derive(Default)]
pub(super) struct Constants<'a> {
    pub(super) c: Option<&'a CalibConstants>,
    pub(super) log: Option<&'a LogFacts>,
    /// `name = value` taken from the `.nc`'s sg_cal_* though a `.m` was given.
    pub(super) from_nc: Vec<String>,
    /// `name = value` taken from the log's `$HD_*` (the pilot's).
    pub(super) from_pilot: Vec<String>,
    /// `name = value` of the `.nc`'s flight model (`sg_cal_hd_*`).
    pub(super) from_fm: Vec<String>,
    /// `name = value (line N)` taken from commented-out lines.
    pub(super) commented: Vec<String>,
    /// `path = value` defaulted.
    pub(super) defaulted: Vec<String>,
    /// Other notes, one line each.
    pub(super) notes: Vec<String>,
    /// The fixes turned off (`--without`, research only).
    pub(super) without: crate::logs::own_vehicle::Without,
}

impl Constants<'_> {
    /// True when fix `f` is turned off.
    pub(super) fn off(&self, f: crate::logs::own_vehicle::Fix) -> bool {
        self.without.has(f)
    }

    /// The .m's commented-out number in force: the last in the file, or
    /// the first (`FM_ignore`-labelled first) with `assignments` turned off.
    pub(super) fn commented_number(&self, name: &str) -> Option<(f64, usize)> {
        let last = !self.off(crate::logs::own_vehicle::Fix::Assignments);
        self.c?.commented_number_at(name, last)
    }

    /// The log's `sg_cal_<name>`.
    pub(super) fn sg_cal(&self, n: &str) -> Option<f64> {
        self.log
            .and_then(|l| l.sg_cal.iter().find(|(k, _)| k == n).map(|(_, x)| *x))
    }

    /// True when `name` is assigned live: in the `.m` or the `.nc`'s sg_cal_*.
    pub(super) fn live(&self, name: &str) -> bool {
        self.c.is_some_and(|c| c.active.contains_key(name)) || self.sg_cal(name).is_some()
    }

    /// A constant: active in the .m, else (hd_a, hd_b, hd_c) the pilot's
    /// `$HD_*` the glider flies by, else the .m's latest commented-out one
    /// (the glider's own sheet), else the .nc's sg_cal_*. The basestation's
    /// sg_cal_* are its per-dive flight-model regression (SG561's hd_a
    /// 0.00089 on dive 5, 0.0028 on dive 6; abs_compress 8.6e-7 on SG561
    /// and SG249 alike, where SG561's sheet says 4.18e-6): measured on
    /// SG561, its sheet's abs_compress takes the MAPE with DAC from 16.5 %
    /// to 13.5 %.
    pub(super) fn get(&mut self, name: &str) -> Result<Option<f64>, IoError> {
        if let Some(c) = self.c
            && let Some((x, _)) = c.active_number(name)?
        {
            return Ok(Some(x));
        }
        if let Some(x) = self
            .log
            .filter(|_| !self.off(crate::logs::own_vehicle::Fix::PilotHd))
            .and_then(|l| l.pilot.iter().find(|(k, _)| k == name).map(|(_, x)| *x))
        {
            self.from_pilot.push(format!("{name} = {x}"));
            return Ok(Some(x));
        }
        // With `sheet-order` off, the .nc's sg_cal_* come before the sheet.
        let nc_first = self.off(crate::logs::own_vehicle::Fix::SheetOrder);
        for nc in [nc_first, !nc_first] {
            if nc {
                if let Some(x) = self.sg_cal(name) {
                    if self.c.is_some() {
                        self.from_nc.push(format!("{name} = {x}"));
                    }
                    return Ok(Some(x));
                }
            } else if let Some((x, line)) = self.commented_number(name) {
                self.commented.push(format!("{name} = {x} (line {line})"));
                return Ok(Some(x));
            }
        }
        Ok(None)
    }

    /// hd_a, hd_b, hd_c and hd_s. A `.nc` alone (no `.m`) carrying all
    /// three: its `sg_cal_hd_*` with its `sg_cal_hd_s`, the flight model
    /// the basestation computed this dive's speeds with (SG249's, hd_s = 0,
    /// needs the buoyancy its `vbdCC` gave at the speed and glide angle
    /// flown; the pilot's `$HD_*` read with hd_s = -1/4 needed 1.27-1.30
    /// times it). With a `.m`, `get` of each (its live assignments, the
    /// pilot's `$HD_*`, its commented-out lines) with its live hd_s or the
    /// Seaglider's default -1/4: SG561's per-dive `sg_cal_hd_*` (hd_a
    /// 0.00089-0.0028) take its MAPE with DAC from 13.46 % to 19.18 %.
    pub(super) fn flight_model(&mut self) -> Result<[Option<f64>; 4], IoError> {
        const HD: [&str; 3] = ["hd_a", "hd_b", "hd_c"];
        if self.c.is_none()
            && !self.off(crate::logs::own_vehicle::Fix::NcFlightModel)
            && HD.iter().all(|n| self.sg_cal(n).is_some())
        {
            let set = [HD[0], HD[1], HD[2], "hd_s"].map(|n| self.sg_cal(n));
            for (n, x) in HD.iter().zip(&set) {
                self.from_fm
                    .push(format!("{n} = {}", x.unwrap_or(f64::NAN)));
            }
            if let Some(s) = set[3] {
                self.from_fm.push(format!("hd_s = {s}"));
            }
            return Ok(set);
        }
        let s = match self.c {
            Some(c) => c.active_number("hd_s")?.map(|a| a.0),
            None => None,
        };
        Ok([self.get("hd_a")?, self.get("hd_b")?, self.get("hd_c")?, s])
    }

    pub(super) fn defaulted(&mut self, path: &str, value: impl std::fmt::Display) {
        self.defaulted.push(format!("{path} = {value}"));
    }

    /// The grouped warnings: one line per source.
    pub(super) fn warnings(mut self) -> Vec<String> {
        // A constant read twice is named once.
        for list in [
            &mut self.from_nc,
            &mut self.from_pilot,
            &mut self.from_fm,
            &mut self.commented,
            &mut self.defaulted,
        ] {
            let mut seen = std::collections::BTreeSet::new();
            list.retain(|x| seen.insert(x.clone()));
        }
        let mut w = Vec::new();
        let (m, l) = (
            self.c.map(|c| c.file.clone()).unwrap_or_default(),
            self.log.map(|l| l.file.clone()).unwrap_or_default(),
        );
        if !self.from_nc.is_empty() {
            w.push(format!(
                "from {l}'s sg_cal_* (not assigned in {m}): {}",
                self.from_nc.join(", ")
            ));
        }
        if !self.from_pilot.is_empty() {
            w.push(format!(
                "from {l}'s pilot settings $HD_* (what the glider flies by; not assigned in the constants): {}",
                self.from_pilot.join(", ")
            ));
        }
        if !self.from_fm.is_empty() {
            w.push(format!(
                "flight model from {l}'s sg_cal_hd_* (the basestation's, not assigned in the constants; the pilot's $HD_* are the glider's own guidance): {}",
                self.from_fm.join(", ")
            ));
        }
        if !self.commented.is_empty() {
            w.push(format!(
                "from commented-out lines of {m} (the last of each, the one in force were it live; the basestation does not use them): {}",
                self.commented.join(", ")
            ));
        }
        if !self.defaulted.is_empty() {
            w.push(format!(
                "defaulted (not in this glider's files; the built-in seaglider's, SG561's): {}",
                self.defaulted.join("; ")
            ));
        }
        w.extend(self.notes);
        w
    }

    /// `x` if in lo..=hi, else an error on the constant's line.
    pub(super) fn range(&self, name: &str, x: f64, lo: f64, hi: f64) -> Result<f64, IoError> {
        if (lo..=hi).contains(&x) {
            return Ok(x);
        }
        let message = format!("{x} is outside {lo}..{hi}");
        let Some(c) = self.c.filter(|c| {
            c.active.contains_key(name)
                || (self.sg_cal(name).is_none() && c.commented.contains_key(name))
        }) else {
            let file = self.log.map(|l| l.file.clone()).unwrap_or_default();
            return Err(bad(&file, 0, &format!("sg_cal_{name}"), message));
        };
        let line = c
            .active
            .get(name)
            .map(|a| a.line)
            .or_else(|| self.commented_number(name).map(|a| a.1))
            .unwrap_or(0);
        Err(bad(&c.file, line, name, message))
    }
}
