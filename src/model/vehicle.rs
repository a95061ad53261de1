//! Vehicle parameters (the paper's Tables A1-A4 and fitted lines) and their
//! validation. Plain data: reading files is `io`'s job.

use serde::{Deserialize, Serialize};

use super::ModelError;
use super::envelope::Envelope;
use super::ocean::DensityModel;

/// A glider described in the energy model's terms. Every field carries its
/// unit in its name; angles in the file are degrees, radians inside.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Vehicle {
    /// Human-readable vehicle name.
    pub name: String,
    /// Free text: where the numbers come from.
    #[serde(default)]
    pub description: String,
    /// Masses and geometry (Table A1).
    pub mass: MassProperties,
    /// Actuator limits (Table A1).
    pub limits: Limits,
    /// Inertial hydrodynamic coefficients (Table A2).
    pub added_mass: AddedMass,
    /// Viscous hydrodynamic coefficients (Table A3).
    pub hydrodynamics: Hydrodynamics,
    /// Power and flow lines of the actuators and electronics.
    pub power: Power,
    /// Mission sensors (Eq. 78).
    pub sensors: Vec<Sensor>,
    /// Default environment: gravity and seawater density (Table A4).
    pub environment: Environment,
    /// Rigid-body inertia of the stationary mass, used by the 6-DOF model.
    /// The paper does not give it; absent means "estimate from the hull".
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stationary_inertia: Option<StationaryInertia>,
    /// The settings a pilot lets it fly (docs/envelope.md); every bound
    /// optional, absent: none.
    #[serde(default, skip_serializing_if = "Envelope::is_empty")]
    pub envelope: Envelope,
}

/// Masses and positions of the three mass parts (Section 2.2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MassProperties {
    /// Stationary mass m_s, kg.
    #[schemars(range(min = 1.0, max = 5000.0))]
    pub stationary_mass_kg: f64,
    /// Position r_s of the stationary mass's centre from the centre of buoyancy, body frame, m.
    #[schemars(inner(range(min = -5.0, max = 5.0)))]
    pub stationary_mass_offset_m: [f64; 3],
    /// Moving internal point mass m_p (the battery pack), kg.
    #[schemars(range(min = 0.01, max = 2000.0))]
    pub moving_mass_kg: f64,
    /// Eccentric offset R_p of the moving mass, m.
    #[schemars(range(min = -1.0, max = 1.0))]
    pub moving_mass_eccentricity_m: f64,
    /// Position r_b1 of the variable ballast along b1, m.
    #[schemars(range(min = -10.0, max = 10.0))]
    pub ballast_offset_m: f64,
    /// Position r_w of the wings, m (kept for completeness; not used by the ECM).
    #[schemars(inner(range(min = -10.0, max = 10.0)))]
    pub wing_offset_m: [f64; 3],
    /// Hull compressibility K_vh, m^3 of volume lost per metre of depth.
    #[schemars(range(min = 0.0, max = 1e-3))]
    pub hull_compressibility_m3_per_m: f64,
}

/// Actuator limits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Limits {
    /// Largest |m_b| the buoyancy engine can reach, kg.
    #[schemars(range(min = 1e-3, max = 100.0))]
    pub ballast_max_kg: f64,
    /// Rearmost moving-mass position r_p1, m.
    #[schemars(range(min = -5.0, max = 5.0))]
    pub r_p1_min_m: f64,
    /// Foremost moving-mass position r_p1, m.
    #[schemars(range(min = -5.0, max = 5.0))]
    pub r_p1_max_m: f64,
    /// Largest oil volume the buoyancy engine moves in one phase (its
    /// bladder's capacity), m^3. Absent: only `ballast_max_kg` limits it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(range(min = 1e-6, max = 0.1))]
    pub oil_volume_max_m3: Option<f64>,
    /// Largest |alpha| the glider flies without stalling, degrees (the
    /// ECM's lift is linear in alpha and knows no stall, so the limit is
    /// the vehicle's; docs/margins.md derives it from the lift/drag data).
    /// Absent: no stall limit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(range(min = 0.5, max = 45.0))]
    pub max_attack_deg: Option<f64>,
    /// Depth the hull is rated to, m. Absent: no rating known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(range(min = 1.0, max = 12_000.0))]
    pub rated_depth_m: Option<f64>,
}

/// Added-mass coefficients of Eq. 45 (Table A2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct AddedMass {
    /// lambda_11, kg.
    #[schemars(range(min = 0.0, max = 1e4))]
    pub lambda11_kg: f64,
    /// lambda_22, kg.
    #[schemars(range(min = 0.0, max = 1e4))]
    pub lambda22_kg: f64,
    /// lambda_33, kg.
    #[schemars(range(min = 0.0, max = 1e4))]
    pub lambda33_kg: f64,
    /// lambda_44, kg m^2.
    #[schemars(range(min = 0.0, max = 1e4))]
    pub lambda44_kg_m2: f64,
    /// lambda_55, kg m^2.
    #[schemars(range(min = 0.0, max = 1e4))]
    pub lambda55_kg_m2: f64,
    /// lambda_66, kg m^2.
    #[schemars(range(min = 0.0, max = 1e4))]
    pub lambda66_kg_m2: f64,
    /// lambda_26 = lambda_62, kg m.
    #[schemars(range(min = -1e4, max = 1e4))]
    pub lambda26_kg_m: f64,
    /// lambda_35 = lambda_53, kg m.
    #[schemars(range(min = -1e4, max = 1e4))]
    pub lambda35_kg_m: f64,
}

/// Viscous coefficients of Eq. 46 (Table A3). Forces are K V_r^2.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Hydrodynamics {
    /// Zero-lift drag K_D0, kg/m.
    #[schemars(range(min = 1e-3, max = 1e4))]
    pub k_d0_kg_per_m: f64,
    /// Induced drag K_D, kg/m/rad^2.
    #[schemars(range(min = 1e-3, max = 1e5))]
    pub k_d_kg_per_m_rad2: f64,
    /// Side force K_beta, kg/m/rad.
    #[schemars(range(min = -1e5, max = 1e5))]
    pub k_beta_kg_per_m_rad: f64,
    /// Zero-angle lift K_L0, kg/m.
    #[schemars(range(min = -1e4, max = 1e4))]
    pub k_l0_kg_per_m: f64,
    /// Lift slope K_L, kg/m/rad.
    #[schemars(range(min = 1e-3, max = 1e5))]
    pub k_l_kg_per_m_rad: f64,
    /// Roll moment from sideslip K_MR, kg/rad.
    #[schemars(range(min = -1e5, max = 1e5))]
    pub k_mr_kg_per_rad: f64,
    /// Roll damping K_p, kg s/rad.
    #[schemars(range(min = -1e5, max = 1e5))]
    pub k_p_kg_s_per_rad: f64,
    /// Zero-angle pitch moment K_M0, kg.
    #[schemars(range(min = -1e4, max = 1e4))]
    pub k_m0_kg: f64,
    /// Pitch moment slope K_M, kg/rad.
    #[schemars(range(min = -1e5, max = 1e5))]
    pub k_m_kg_per_rad: f64,
    /// Pitch damping K_q, kg s/rad.
    #[schemars(range(min = -1e5, max = 1e5))]
    pub k_q_kg_s_per_rad: f64,
    /// Yaw moment from sideslip K_MY, kg/rad.
    #[schemars(range(min = -1e5, max = 1e5))]
    pub k_my_kg_per_rad: f64,
    /// Yaw damping K_r, kg s/rad.
    #[schemars(range(min = -1e5, max = 1e5))]
    pub k_r_kg_s_per_rad: f64,
}

/// Pump input power as a line in depth: P = intercept + slope z.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PumpPowerLine {
    /// Power at the surface, W.
    #[schemars(range(min = 0.0, max = 1e4))]
    pub intercept_w: f64,
    /// Change of power per metre of depth, W/m.
    #[schemars(range(min = -10.0, max = 10.0))]
    pub slope_w_per_m: f64,
}

/// Pump flow rate as a line in depth: q = intercept + slope z.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PumpFlowLine {
    /// Flow at the surface, m^3/s.
    #[schemars(range(min = 1e-9, max = 1e-2))]
    pub intercept_m3_per_s: f64,
    /// Change of flow per metre of depth, m^3/s/m.
    #[schemars(range(min = -1e-6, max = 1e-6))]
    pub slope_m3_per_s_per_m: f64,
}

/// One row of a pump table: the pump's electrical power and oil flow
/// measured at one depth (a Seaglider's `$GC` moves binned by depth).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PumpTableRow {
    /// Depth of the row, m.
    #[schemars(range(min = 0.0, max = 12_000.0))]
    pub depth_m: f64,
    /// Electrical power while pumping there, W.
    #[schemars(range(min = 1e-3, max = 1e4))]
    pub power_w: f64,
    /// Oil flow there, m^3/s.
    #[schemars(range(min = 1e-9, max = 1e-2))]
    pub flow_m3_per_s: f64,
}

/// The pump's power and flow at `depth_m` from a table (rows in
/// increasing depth, at least one): piecewise linear between rows; deeper
/// than the last row the last segment continues (the pump's work grows
/// with the pressure, as Eq. 69's lines continue), power and flow no lower
/// than half the last row's; shallower than the first row the first row's
/// values (the pump works against no less than the surface pressure).
/// Returns (power W, flow m^3/s).
#[inline]
pub fn pump_table_at(rows: &[PumpTableRow], depth_m: f64) -> (f64, f64) {
    let (Some(first), Some(last)) = (rows.first(), rows.last()) else {
        return (0.0, 0.0);
    };
    if rows.len() == 1 || depth_m <= first.depth_m {
        return (first.power_w, first.flow_m3_per_s);
    }
    // The segment holding depth_m, or the last one past the end.
    let i = rows
        .iter()
        .position(|r| r.depth_m >= depth_m)
        .unwrap_or(rows.len() - 1)
        .max(1);
    let (a, b) = (&rows[i - 1], &rows[i]);
    let t = (depth_m - a.depth_m) / (b.depth_m - a.depth_m);
    let power = a.power_w + t * (b.power_w - a.power_w);
    let flow = a.flow_m3_per_s + t * (b.flow_m3_per_s - a.flow_m3_per_s);
    if depth_m > last.depth_m {
        (
            power.max(last.power_w * 0.5),
            flow.max(last.flow_m3_per_s * 0.5),
        )
    } else {
        (power, flow)
    }
}

/// Pitch motor input power as a line in |gamma| (degrees).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PitchPowerLine {
    /// Power at |gamma| = 0, W.
    #[schemars(range(min = 0.0, max = 1e4))]
    pub intercept_w: f64,
    /// Change of power per degree of |gamma|, W/deg.
    #[schemars(range(min = -100.0, max = 100.0))]
    pub slope_w_per_deg: f64,
}

/// Power and flow of the actuators and electronics.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Power {
    /// P_pump(z).
    pub pump_power: PumpPowerLine,
    /// q_pump(z).
    pub pump_flow: PumpFlowLine,
    /// The pump's power and flow measured at several depths, used in
    /// place of `pump_power` and `pump_flow` where given (piecewise linear
    /// in depth, [`pump_table_at`]'s rule past its ends): a Seaglider's
    /// energy per cc is not what two lines give (SG561: 3.7, 12.9, 17.5,
    /// 30.0 J/cc at 93, 305, 605, 903 m). Absent: the lines.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pump_table: Option<Vec<PumpTableRow>>,
    /// Solenoid valve power P_v, W.
    #[schemars(range(min = 0.0, max = 1e3))]
    pub valve_power_w: f64,
    /// Valve flow q_v(0) at the surface, m^3/s.
    #[schemars(range(min = 1e-9, max = 1e-2))]
    pub valve_flow_m3_per_s: f64,
    /// P_p(|gamma|).
    pub pitch_motor_power: PitchPowerLine,
    /// Speed v_p of the moving mass along b1, m/s.
    #[schemars(range(min = 1e-6, max = 1.0))]
    pub pitch_mass_speed_mps: f64,
    /// Control unit mean power P_c, W.
    #[schemars(range(min = 0.0, max = 1e3))]
    pub control_power_w: f64,
    /// Communication module mean power P_com, W.
    #[schemars(range(min = 0.0, max = 1e3))]
    pub comms_power_w: f64,
}

/// A mission sensor of Eq. 78.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Sensor {
    /// Sensor name.
    pub name: String,
    /// Power while sampling, W.
    #[schemars(range(min = 0.0, max = 1e3))]
    pub power_w: f64,
    /// Depth interval between samples, m; 0 marks a continuous sensor.
    #[schemars(range(min = 0.0, max = 1e4))]
    pub sample_depth_interval_m: f64,
    /// Time one sample takes, s.
    #[schemars(range(min = 0.0, max = 3600.0))]
    pub sample_time_s: f64,
}

/// Gravity and seawater density.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Environment {
    /// Gravitational acceleration g, m/s^2 (the paper uses 9.8).
    #[schemars(range(min = 9.7, max = 9.9))]
    pub gravity_mps2: f64,
    /// Seawater density against depth.
    pub density: DensityModel,
}

/// Inertia of the stationary mass about its own centre, body axes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct StationaryInertia {
    /// Diagonal of J_s (roll, pitch, yaw), kg m^2.
    #[schemars(inner(range(min = 1e-4, max = 1e5)))]
    pub diagonal_kg_m2: [f64; 3],
}

/// The built-in Petrel-II file, as shipped in `vehicles/petrel-ii.json`.
pub const PETREL_II_JSON: &str = include_str!("../../vehicles/petrel-ii.json");

/// The built-in Seaglider (SG561), as shipped in `vehicles/seaglider.json`.
pub const SEAGLIDER_JSON: &str = include_str!("../../vehicles/seaglider.json");

/// The built-in Slocum G2 file, as shipped in `vehicles/slocum-g2.json`.
pub const SLOCUM_G2_JSON: &str = include_str!("../../vehicles/slocum-g2.json");

/// Names of the built-in vehicles, for `--vehicle NAME`.
pub const BUILTIN_VEHICLES: &[&str] = &["petrel-ii", "seaglider", "slocum-g2"];

impl Vehicle {
    /// The built-in vehicle a plan's `vehicle` names: by its built-in name or
    /// by the `name` its file gives (`Seaglider SG561`).
    pub fn builtin_named(name: &str) -> Option<Vehicle> {
        BUILTIN_VEHICLES.iter().find_map(|b| {
            let v = Vehicle::builtin(b)?;
            (b.eq_ignore_ascii_case(name) || v.name.eq_ignore_ascii_case(name.trim())).then_some(v)
        })
    }

    /// The built-in Petrel-II (the paper's glider).
    pub fn petrel_ii() -> Self {
        // The file is part of the binary and covered by tests; it cannot fail.
        serde_json::from_str(PETREL_II_JSON).expect("built-in petrel-ii.json is valid")
    }

    /// A built-in vehicle by name, if there is one.
    pub fn builtin(name: &str) -> Option<Self> {
        match name.to_ascii_lowercase().as_str() {
            "petrel-ii" | "petrel2" | "petrel_ii" => Some(Self::petrel_ii()),
            // The file is part of the binary and covered by tests.
            "slocum-g2" | "slocum_g2" => Some(
                serde_json::from_str(SLOCUM_G2_JSON).expect("built-in slocum-g2.json is valid"),
            ),
            "seaglider" => Some(
                serde_json::from_str(SEAGLIDER_JSON).expect("built-in seaglider.json is valid"),
            ),
            _ => None,
        }
    }

    /// The stall limit its lift and drag imply, degrees (docs/margins.md):
    /// the attack angle where Eq. 63's steady glide ends (the polar's best
    /// lift-to-drag point, alpha* = sqrt(K_D0 / K_D) when K_L0 = 0; the
    /// smaller of the descent's and the ascent's), divided by 1.3^2 = 1.69:
    /// with lift linear in alpha, the reserve aviation keeps by flying at
    /// least 1.3 times the stall speed. `limits.max_attack_deg` of the
    /// shipped vehicles is this, rounded down to 0.1 degree.
    pub fn derived_max_attack_deg(&self) -> f64 {
        let (ascent, descent) = super::glide::stall_attack_rad(self);
        ascent.min(descent).to_degrees() / 1.69
    }

    /// Total mass of the hull at neutral ballast, m_s + m_p, kg.
    pub fn hull_mass_kg(&self) -> f64 {
        self.mass.stationary_mass_kg + self.mass.moving_mass_kg
    }

    /// Checks every value; the error names the field by its JSON path.
    pub fn validate(&self) -> Result<(), ModelError> {
        // Every number within the physical range its schema declares.
        let v = serde_json::to_value(self).map_err(|e| ModelError::InvalidParameter {
            path: String::new(),
            message: e.to_string(),
        })?;
        super::ranges::check::<Vehicle>(&v)?;
        let mut c = Checker::default();
        let m = &self.mass;
        c.positive("mass.stationary_mass_kg", m.stationary_mass_kg);
        for (i, v) in m.stationary_mass_offset_m.iter().enumerate() {
            c.finite(&format!("mass.stationary_mass_offset_m[{i}]"), *v);
        }
        c.positive("mass.moving_mass_kg", m.moving_mass_kg);
        c.finite(
            "mass.moving_mass_eccentricity_m",
            m.moving_mass_eccentricity_m,
        );
        c.finite("mass.ballast_offset_m", m.ballast_offset_m);
        for (i, v) in m.wing_offset_m.iter().enumerate() {
            c.finite(&format!("mass.wing_offset_m[{i}]"), *v);
        }
        c.non_negative(
            "mass.hull_compressibility_m3_per_m",
            m.hull_compressibility_m3_per_m,
        );
        let l = &self.limits;
        c.positive("limits.ballast_max_kg", l.ballast_max_kg);
        c.finite("limits.r_p1_min_m", l.r_p1_min_m);
        c.finite("limits.r_p1_max_m", l.r_p1_max_m);
        if c.first.is_none() && l.r_p1_min_m >= l.r_p1_max_m {
            c.fail(
                "limits.r_p1_min_m",
                format!(
                    "must be less than limits.r_p1_max_m ({} >= {})",
                    l.r_p1_min_m, l.r_p1_max_m
                ),
            );
        }
        if let Some(v) = l.max_attack_deg
            && !(v.is_finite() && v > 0.0 && v < 90.0)
        {
            c.fail(
                "limits.max_attack_deg",
                format!("must be an angle in (0, 90) degrees, got {v}"),
            );
        }
        if let Some(v) = l.rated_depth_m {
            c.positive("limits.rated_depth_m", v);
        }
        let a = &self.added_mass;
        for (k, v) in [
            ("added_mass.lambda11_kg", a.lambda11_kg),
            ("added_mass.lambda22_kg", a.lambda22_kg),
            ("added_mass.lambda33_kg", a.lambda33_kg),
            ("added_mass.lambda44_kg_m2", a.lambda44_kg_m2),
            ("added_mass.lambda55_kg_m2", a.lambda55_kg_m2),
            ("added_mass.lambda66_kg_m2", a.lambda66_kg_m2),
        ] {
            c.non_negative(k, v);
        }
        c.finite("added_mass.lambda26_kg_m", a.lambda26_kg_m);
        c.finite("added_mass.lambda35_kg_m", a.lambda35_kg_m);
        let h = &self.hydrodynamics;
        // Drag must resist motion and lift must grow with attack angle, or
        // Eq. 63 has no meaning.
        c.positive("hydrodynamics.k_d0_kg_per_m", h.k_d0_kg_per_m);
        c.positive("hydrodynamics.k_d_kg_per_m_rad2", h.k_d_kg_per_m_rad2);
        c.positive("hydrodynamics.k_l_kg_per_m_rad", h.k_l_kg_per_m_rad);
        for (k, v) in [
            ("hydrodynamics.k_beta_kg_per_m_rad", h.k_beta_kg_per_m_rad),
            ("hydrodynamics.k_l0_kg_per_m", h.k_l0_kg_per_m),
            ("hydrodynamics.k_mr_kg_per_rad", h.k_mr_kg_per_rad),
            ("hydrodynamics.k_p_kg_s_per_rad", h.k_p_kg_s_per_rad),
            ("hydrodynamics.k_m0_kg", h.k_m0_kg),
            ("hydrodynamics.k_m_kg_per_rad", h.k_m_kg_per_rad),
            ("hydrodynamics.k_q_kg_s_per_rad", h.k_q_kg_s_per_rad),
            ("hydrodynamics.k_my_kg_per_rad", h.k_my_kg_per_rad),
            ("hydrodynamics.k_r_kg_s_per_rad", h.k_r_kg_s_per_rad),
        ] {
            c.finite(k, v);
        }
        let p = &self.power;
        c.positive("power.pump_power.intercept_w", p.pump_power.intercept_w);
        c.finite("power.pump_power.slope_w_per_m", p.pump_power.slope_w_per_m);
        c.positive(
            "power.pump_flow.intercept_m3_per_s",
            p.pump_flow.intercept_m3_per_s,
        );
        c.finite(
            "power.pump_flow.slope_m3_per_s_per_m",
            p.pump_flow.slope_m3_per_s_per_m,
        );
        if let Some(t) = &p.pump_table {
            check_pump_table(&mut c, t);
        }
        c.non_negative("power.valve_power_w", p.valve_power_w);
        c.positive("power.valve_flow_m3_per_s", p.valve_flow_m3_per_s);
        c.non_negative(
            "power.pitch_motor_power.intercept_w",
            p.pitch_motor_power.intercept_w,
        );
        c.finite(
            "power.pitch_motor_power.slope_w_per_deg",
            p.pitch_motor_power.slope_w_per_deg,
        );
        c.positive("power.pitch_mass_speed_mps", p.pitch_mass_speed_mps);
        c.non_negative("power.control_power_w", p.control_power_w);
        c.non_negative("power.comms_power_w", p.comms_power_w);
        for (i, s) in self.sensors.iter().enumerate() {
            c.non_negative(&format!("sensors[{i}].power_w"), s.power_w);
            c.non_negative(
                &format!("sensors[{i}].sample_depth_interval_m"),
                s.sample_depth_interval_m,
            );
            c.non_negative(&format!("sensors[{i}].sample_time_s"), s.sample_time_s);
        }
        c.positive("environment.gravity_mps2", self.environment.gravity_mps2);
        if let Some(j) = &self.stationary_inertia {
            for (i, v) in j.diagonal_kg_m2.iter().enumerate() {
                c.positive(&format!("stationary_inertia.diagonal_kg_m2[{i}]"), *v);
            }
        }
        if let Some(e) = c.first {
            return Err(e);
        }
        self.envelope
            .validate()
            .map_err(|e| e.prefixed("envelope"))?;
        self.environment
            .density
            .validate()
            .map_err(|e| e.prefixed("environment.density"))
    }
}

/// The rows of a pump table: 1 to 10000, in increasing depth, each power
/// and flow positive.
fn check_pump_table(c: &mut Checker, t: &[PumpTableRow]) {
    if t.is_empty() || t.len() > 10_000 {
        c.fail(
            "power.pump_table",
            format!("must have 1 to 10000 rows, got {}", t.len()),
        );
    }
    for (i, r) in t.iter().enumerate() {
        c.non_negative(&format!("power.pump_table[{i}].depth_m"), r.depth_m);
        c.positive(&format!("power.pump_table[{i}].power_w"), r.power_w);
        c.positive(
            &format!("power.pump_table[{i}].flow_m3_per_s"),
            r.flow_m3_per_s,
        );
        if i > 0 && !(r.depth_m > t[i - 1].depth_m) {
            c.fail(
                &format!("power.pump_table[{i}].depth_m"),
                format!(
                    "rows must be in increasing depth ({} after {})",
                    r.depth_m,
                    t[i - 1].depth_m
                ),
            );
        }
    }
}

/// Collects the first failed check.
#[derive(Default)]
struct Checker {
    first: Option<ModelError>,
}

impl Checker {
    fn fail(&mut self, path: &str, message: String) {
        if self.first.is_none() {
            self.first = Some(ModelError::InvalidParameter {
                path: path.to_string(),
                message,
            });
        }
    }
    fn finite(&mut self, path: &str, v: f64) {
        if !v.is_finite() {
            self.fail(path, format!("must be a finite number, got {v}"));
        }
    }
    fn positive(&mut self, path: &str, v: f64) {
        if !(v.is_finite() && v > 0.0) {
            self.fail(path, format!("must be a positive number, got {v}"));
        }
    }
    fn non_negative(&mut self, path: &str, v: f64) {
        if !(v.is_finite() && v >= 0.0) {
            self.fail(path, format!("must be zero or positive, got {v}"));
        }
    }
}
