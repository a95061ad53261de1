//! Flags shared by the subcommands that take one work cycle.

use clap::Args;

use super::{CliError, check_range};
use crate::io::mission::{knots_hint, radians_hint};
use crate::model::{CycleConditions, CycleSetting, PhaseSetting};

/// The flags that describe one work cycle.
#[derive(Debug, Clone, Args)]
pub struct CycleArgs {
    /// Speed through the water V_r, m/s (both phases unless --speed-ascent).
    #[arg(
        long,
        value_name = "MPS",
        allow_negative_numbers = true,
        required = true
    )]
    pub speed: Option<f64>,
    /// Glide angle |gamma|, degrees (both phases unless --gamma-ascent).
    #[arg(
        long,
        value_name = "DEG",
        allow_negative_numbers = true,
        required = true
    )]
    pub gamma: Option<f64>,
    /// Dive depth z, m.
    #[arg(long, value_name = "M", allow_negative_numbers = true, required = true)]
    pub depth: Option<f64>,
    /// Ascent speed V_r2, m/s.
    #[arg(long, value_name = "MPS", allow_negative_numbers = true)]
    pub speed_ascent: Option<f64>,
    /// Ascent |gamma_2|, degrees.
    #[arg(long, value_name = "DEG", allow_negative_numbers = true)]
    pub gamma_ascent: Option<f64>,
    /// Vertical current V_f3, m/s, positive down (NED).
    #[arg(
        long,
        value_name = "MPS",
        default_value_t = 0.0,
        allow_hyphen_values = true
    )]
    pub current_down: f64,
    /// Surface time per cycle with the control unit on, s.
    #[arg(
        long,
        value_name = "S",
        default_value_t = 0.0,
        allow_negative_numbers = true
    )]
    pub t_add: f64,
    /// Communication time per cycle, s.
    #[arg(
        long,
        value_name = "S",
        default_value_t = 0.0,
        allow_negative_numbers = true
    )]
    pub t_com: f64,
    /// Built-in vehicle name or a vehicle JSON file.
    #[arg(long, value_name = "NAME|PATH", default_value = "petrel-ii")]
    pub vehicle: String,
}

impl CycleArgs {
    /// The cycle setting and conditions these flags describe, range-checked.
    pub fn setting(&self) -> Result<(CycleSetting, CycleConditions), CliError> {
        // Clap requires the three (simulate --plan fills them from plan.json).
        let given = |flag: &str, v: Option<f64>| {
            v.ok_or_else(|| CliError::BadInput(format!("{flag} is required")))
        };
        let speed = check_range("--speed", given("--speed", self.speed)?, 1e-6, 10.0)?;
        let gamma = check_range("--gamma", given("--gamma", self.gamma)?, 1e-6, 89.999)?;
        let depth = check_range("--depth", given("--depth", self.depth)?, 1e-3, 12_000.0)?;
        let speed2 = match self.speed_ascent {
            Some(v) => check_range("--speed-ascent", v, 1e-6, 10.0)?,
            None => speed,
        };
        let gamma2 = match self.gamma_ascent {
            Some(v) => check_range("--gamma-ascent", v, 1e-6, 89.999)?,
            None => gamma,
        };
        let hints = [
            knots_hint("--speed", speed, speed),
            self.speed_ascent
                .and_then(|v| knots_hint("--speed-ascent", v, v)),
            radians_hint("--gamma", gamma, gamma),
            self.gamma_ascent
                .and_then(|g| radians_hint("--gamma-ascent", g, g)),
        ];
        for h in hints.into_iter().flatten() {
            eprintln!("warning: {h}");
        }
        let cond = CycleConditions {
            current_down_mps: check_range("--current-down", self.current_down, -10.0, 10.0)?,
            t_add_s: check_range("--t-add", self.t_add, 0.0, 1e7)?,
            t_com_s: check_range("--t-com", self.t_com, 0.0, 1e7)?,
        };
        // As missions refuse surface.t_com_s > surface.t_add_s.
        if cond.t_com_s > cond.t_add_s {
            return Err(CliError::BadInput(format!(
                "--t-com {}: the modem time is part of the surface time and cannot exceed --t-add ({} s)",
                self.t_com, self.t_add
            )));
        }
        Ok((
            CycleSetting {
                descent: PhaseSetting::from_deg(speed, gamma),
                ascent: PhaseSetting::from_deg(speed2, gamma2),
                depth_m: depth,
            },
            cond,
        ))
    }
}
