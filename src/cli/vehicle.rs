//! `glider-plan vehicle from-seaglider`: a vehicle file from a Seaglider's
//! own `sg_calib_constants.m` (and a dive's log for the devices).

use std::fmt::Write as _;
use std::path::PathBuf;

use clap::{Args, Subcommand};

use super::{CliError, print_stdout};
use crate::io::logs::calib_constants::{CalibConstants, LogFacts, seaglider_vehicle};
use crate::io::write::Outputs;

/// Flags of `vehicle`.
#[derive(Debug, Clone, Args)]
pub struct VehicleArgs {
    /// What to make.
    #[command(subcommand)]
    pub command: VehicleCommand,
}

/// The `vehicle` subcommands.
#[derive(Debug, Clone, Subcommand)]
pub enum VehicleCommand {
    /// A vehicle file from a Seaglider's sg_calib_constants.m: K_L, K_D,
    /// K_D0 from hd_a, hd_c, hd_b; mass; compressibility; VBD range; pump
    /// lines; the valve, pitch motor, control, comms and sensors from a
    /// dive's .log (with its .eng) or basestation .nc when given. Every
    /// defaulted value is named in a warning.
    FromSeaglider(FromSeagliderArgs),
    /// A vehicle file from a Slocum's own binary logs (.dbd/.ebd, or
    /// .sbd/.tbd): the pump's power and flow from its moves and the
    /// coulomb counter, the pitch motor from m_pitch_energy, the hotel
    /// load from the counter between moves, the battery's travel
    /// (x_battpos_max), the science sensors' on-time, the envelope; the
    /// rest from the built-in slocum-g2, named in a "defaulted" warning.
    FromSlocum(FromSlocumArgs),
}

/// Flags of `vehicle from-slocum`.
#[derive(Debug, Clone, Args)]
pub struct FromSlocumArgs {
    /// Folders or files of the glider's .dbd/.ebd (or .mbd/.nbd, .sbd/.tbd).
    #[arg(value_name = "LOGS", required = true, num_args = 1..)]
    pub logs: Vec<PathBuf>,
    /// A folder of sensor-list caches (.cac), searched after the logs' own.
    #[arg(long, value_name = "DIR")]
    pub cache_dir: Option<PathBuf>,
    /// Where to write the vehicle file.
    #[arg(long, short, value_name = "FILE")]
    pub output: PathBuf,
}

/// Flags of `vehicle from-seaglider`.
#[derive(Debug, Clone, Args)]
pub struct FromSeagliderArgs {
    /// The glider's sg_calib_constants.m (optional with a basestation .nc
    /// as --log: its sg_cal_* are the constants).
    #[arg(value_name = "SG_CALIB_CONSTANTS")]
    pub constants: Option<PathBuf>,
    /// A dive's .log (its .eng beside it) or basestation .nc: devices,
    /// sensors, pitch rate, $D_ABORT, battery packs; a .nc's sg_cal_* fill
    /// constants the .m lacks, its CTD gives the density profile.
    /// Further dives (after the first) add their CTD records to the
    /// density profile, their moves to the pump's lines and their $D_ABORT.
    #[arg(long, value_name = "FILE", num_args = 1..)]
    pub log: Vec<PathBuf>,
    /// Research: turn fixes of issues 20 and 21 off, restoring the
    /// behaviour each replaced (sensor-duty, two-packs, own-density,
    /// own-stall, own-depth, pilot-hd, assignments, pump-gc, pump-span, sheet-order,
    /// hd-s, nc-flight-model, neutral-cap, pump-table, nc-compress, or all;
    /// comma separated). For
    /// measuring what each was worth (docs/validation.md), not for planning.
    #[arg(long, value_name = "FIX[,FIX]")]
    pub without: Vec<String>,
    /// Where to write the vehicle file.
    #[arg(long, short, value_name = "FILE")]
    pub output: PathBuf,
}

/// Runs `vehicle`.
pub fn run(a: &VehicleArgs) -> Result<(), CliError> {
    match &a.command {
        VehicleCommand::FromSeaglider(f) => from_seaglider(f),
        VehicleCommand::FromSlocum(f) => from_slocum(f),
    }
}

fn from_seaglider(a: &FromSeagliderArgs) -> Result<(), CliError> {
    let without = crate::logs::own_vehicle::Without::parse(
        &a.without,
        crate::logs::own_vehicle::Fix::in_vehicle,
    )
    .map_err(|e| CliError::BadInput(format!("--without: {e}")))?;
    let c = match &a.constants {
        Some(m) => {
            if !m.is_file() {
                return Err(CliError::BadInput(format!("{}: no such file", m.display())));
            }
            if m.extension().is_some_and(|e| e.eq_ignore_ascii_case("nc")) {
                return Err(CliError::BadInput(format!(
                    "{}: a basestation NetCDF file, not an sg_calib_constants.m: give it as --log {} (its sg_cal_* are the constants)",
                    m.display(),
                    m.display()
                )));
            }
            Some(CalibConstants::read(m)?)
        }
        None => None,
    };
    let mut log: Option<LogFacts> = None;
    for p in &a.log {
        let f = LogFacts::read(p)?;
        match &mut log {
            Some(l) => l.add_dive(f),
            None => log = Some(f),
        }
    }
    let (v, warnings) = seaglider_vehicle(c.as_ref(), log.as_ref(), &without)?;
    let source = a.constants.as_ref().or(a.log.first());
    v.validate().map_err(|e| {
        CliError::BadInput(format!(
            "{}: the vehicle these constants give is not valid: {e}",
            source.map(|p| p.display().to_string()).unwrap_or_default()
        ))
    })?;
    let json = serde_json::to_string_pretty(&v).map_err(|e| CliError::Output(e.to_string()))?;
    let mut outs = Outputs::new();
    if let Some(m) = &a.constants {
        outs.input(m);
    }
    for p in &a.log {
        outs.input(p);
    }
    let id = outs.reserve("--output", &a.output)?;
    outs.put(id, (json + "\n").as_bytes())?;
    outs.commit()?;
    let mut out = String::new();
    for w in &warnings {
        let _ = writeln!(out, "warning: {w}");
    }
    let h = &v.hydrodynamics;
    let _ = writeln!(
        out,
        "{}: K_L {:.2} kg/m/rad, K_D {:.2} kg/m/rad^2, K_D0 {:.3} kg/m, mass {:.3} kg, pump {:.4} W + {:.6} W/m",
        v.name,
        h.k_l_kg_per_m_rad,
        h.k_d_kg_per_m_rad2,
        h.k_d0_kg_per_m,
        v.hull_mass_kg(),
        v.power.pump_power.intercept_w,
        v.power.pump_power.slope_w_per_m
    );
    let _ = writeln!(out, "wrote {}", a.output.display());
    print_stdout(&out)
}

fn from_slocum(a: &FromSlocumArgs) -> Result<(), CliError> {
    let dirs: Vec<PathBuf> = a.cache_dir.iter().cloned().collect();
    let made = crate::app::vehicle::vehicle_from_slocum(&a.logs, &dirs)?;
    let v = &made.vehicle;
    let json = serde_json::to_string_pretty(v).map_err(|e| CliError::Output(e.to_string()))?;
    let mut outs = Outputs::new();
    for p in &a.logs {
        outs.input(p);
    }
    let id = outs.reserve("--output", &a.output)?;
    outs.put(id, (json + "\n").as_bytes())?;
    outs.commit()?;
    let mut out = String::new();
    for w in made.warnings() {
        let _ = writeln!(out, "warning: {w}");
    }
    for t in &made.from_logs {
        let _ = writeln!(out, "from the logs: {t}");
    }
    let p = &v.power;
    let _ = writeln!(
        out,
        "{}: pump {:.3} W + {:.5} W/m, {:.3e} m^3/s; draw-in {:.3} W; pitch {:.3} W; hotel {:.3} W; {} sensors",
        v.name,
        p.pump_power.intercept_w,
        p.pump_power.slope_w_per_m,
        p.pump_flow.intercept_m3_per_s,
        p.valve_power_w,
        p.pitch_motor_power.intercept_w,
        p.control_power_w,
        v.sensors.len()
    );
    let _ = writeln!(out, "wrote {}", a.output.display());
    print_stdout(&out)
}
