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
    /// Where to write the vehicle file.
    #[arg(long, short, value_name = "FILE")]
    pub output: PathBuf,
}

/// Runs `vehicle`.
pub fn run(a: &VehicleArgs) -> Result<(), CliError> {
    match &a.command {
        VehicleCommand::FromSeaglider(f) => from_seaglider(f),
    }
}

fn from_seaglider(a: &FromSeagliderArgs) -> Result<(), CliError> {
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
    let (v, warnings) = seaglider_vehicle(c.as_ref(), log.as_ref())?;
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
