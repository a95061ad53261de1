//! Real dive logs above the model: the dive types every reader produces,
//! depth-averaged current (DAC) estimation (Eqs. 81-87), the dive as flown,
//! validation of modelled against measured energy (Section 3.8) and
//! calibration of a vehicle's energy coefficients by constrained least
//! squares. Reading files is `io::logs`' job; this module sees typed dives.

pub mod battery;
pub mod calibrate;
pub mod dac;
pub mod envelope;
pub mod flown;
pub mod geo;
pub mod misfit;
pub mod own_vehicle;
pub mod replay;
pub mod slocum_envelope;
pub mod slocum_make;
pub mod slocum_vehicle;
pub mod validate;

pub use calibrate::{CalibrationOptions, CalibrationReport, FitStatus, calibrate};
pub use dac::{DacEstimate, GlideAngleSource, GlideAngleUsed, estimate_dac};
pub use flown::{FlownCycle, FlownDive, flown_dive};
pub use validate::{DiveValidation, ValidationSummary, validate_dives};

/// A GPS fix.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fix {
    /// Time, s since 1970-01-01 UTC.
    pub time_s: f64,
    /// Latitude, decimal degrees north.
    pub lat_deg: f64,
    /// Longitude, decimal degrees east.
    pub lon_deg: f64,
}

/// One record of a dive's time series.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time, s since 1970-01-01 UTC.
    pub time_s: f64,
    /// Depth, m (positive down).
    pub depth_m: f64,
    /// Pitch, degrees, nose up positive.
    pub pitch_deg: f64,
    /// Heading, degrees true (clockwise from north).
    pub heading_deg: f64,
    /// Gliding angle from the log, degrees (descent negative), when the log has one.
    pub glide_angle_deg: Option<f64>,
}

/// A horizontal current (or velocity), north and east components, m/s.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Current {
    /// North component, m/s.
    pub north_mps: f64,
    /// East component, m/s.
    pub east_mps: f64,
}

/// Energy the glider measured for one dive, from its battery counters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeasuredEnergy {
    /// Energy drawn over the counter interval, J.
    pub energy_j: f64,
    /// Length of the counter interval (surfacing to surfacing), s.
    pub span_s: f64,
}

/// What a device record is, for the energy model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DeviceRole {
    /// Buoyancy pump.
    Pump,
    /// Buoyancy bleed valve.
    Valve,
    /// Pitch motor.
    Pitch,
    /// Roll motor (not in the ECM; subtracted from the measured energy as Section 3.8 does).
    Roll,
    /// Communication (Iridium).
    Comms,
    /// A mission sensor.
    Sensor,
    /// Control unit and everything else on continuously.
    Control,
}

/// One device's use over one dive (Seaglider `$DEVICES` / `$SENSORS`).
#[derive(Debug, Clone, PartialEq)]
pub struct DeviceUse {
    /// The device name as the log spells it.
    pub name: String,
    /// Its role.
    pub role: DeviceRole,
    /// Time on, s.
    pub on_time_s: f64,
    /// Energy, J (on-time times mean current times battery volts).
    pub energy_j: f64,
}

/// One buoyancy-engine move (Seaglider `$GC` line).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PumpMove {
    /// Depth of the move, m.
    pub depth_m: f64,
    /// Duration, s.
    pub duration_s: f64,
    /// Oil moved, m^3: positive pumped out (buoyant), negative bled in.
    pub volume_m3: f64,
    /// Mean electrical power, W.
    pub power_w: f64,
}

/// One pitch-motor move (Seaglider `$GC` line).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PitchMove {
    /// Time of the move, s since 1970.
    pub time_s: f64,
    /// Duration, s.
    pub duration_s: f64,
    /// Mean electrical power, W.
    pub power_w: f64,
}

/// Per-device records of one dive, where a log has them.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DeviceLog {
    /// Devices and sensors with their on-times and energies.
    pub devices: Vec<DeviceUse>,
    /// Buoyancy moves.
    pub pump_moves: Vec<PumpMove>,
    /// Pitch moves.
    pub pitch_moves: Vec<PitchMove>,
}

impl DeviceLog {
    /// Energy of all devices of a role, J.
    pub fn energy_j(&self, role: DeviceRole) -> f64 {
        self.devices
            .iter()
            .filter(|d| d.role == role)
            .map(|d| d.energy_j)
            .sum()
    }

    /// On-time of all devices of a role, s.
    pub fn on_time_s(&self, role: DeviceRole) -> f64 {
        self.devices
            .iter()
            .filter(|d| d.role == role)
            .map(|d| d.on_time_s)
            .sum()
    }
}

/// One dive (surfacing to surfacing) as every reader gives it.
#[derive(Debug, Clone, PartialEq)]
pub struct Dive {
    /// Dive number.
    pub id: u32,
    /// The file(s) it came from.
    pub source: String,
    /// The time series, time strictly increasing.
    pub samples: Vec<Sample>,
    /// Last fix before the dive.
    pub start_fix: Fix,
    /// First fix after surfacing.
    pub end_fix: Fix,
    /// Time of the first fix of the surfacing before the dive (a
    /// Seaglider's `$GPS1`, taken after it reaches the surface and before
    /// its call), s since 1970-01-01 UTC; `None` where the log has none.
    /// With the previous dive's `end_fix` it bounds the surface period the
    /// device records miss ([`validate::cost_unrecorded_calls`]).
    pub first_fix_time_s: Option<f64>,
    /// Measured energy, where the log's counters give it.
    pub energy: Option<MeasuredEnergy>,
    /// The glider's own DAC estimate, when the log has one (whatever its flag).
    pub own_dac: Option<Current>,
    /// The log's quality flag of `own_dac` (`dac_qc`; basestation codes, 1 =
    /// good). `None` when the log has no flag: the estimate is taken as
    /// good. Only good estimates enter the RMS comparison.
    pub own_dac_qc: Option<u8>,
    /// Communication time at the surface, s (0 when unknown).
    pub comms_time_s: f64,
    /// Per-device records, when the log has them.
    pub devices: Option<DeviceLog>,
}

impl Dive {
    /// The glider's own DAC when the log has one and does not flag it bad.
    pub fn own_dac_good(&self) -> Option<Current> {
        self.own_dac
            .filter(|_| self.own_dac_qc.is_none_or(|q| q == 1))
    }

    /// Deepest record, m (0 without records).
    pub fn max_depth_m(&self) -> f64 {
        self.samples.iter().map(|s| s.depth_m).fold(0.0, f64::max)
    }
}

/// A dive a reader or an estimator could not use, with the reason.
#[derive(Debug, Clone, PartialEq)]
pub struct Skipped {
    /// Dive number (0 when the file gave none).
    pub dive: u32,
    /// The file(s).
    pub source: String,
    /// Why it was skipped.
    pub reason: String,
}

impl std::fmt::Display for Skipped {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "dive {} ({}): skipped: {}",
            self.dive, self.source, self.reason
        )
    }
}

/// Dives read from one or more logs, and the ones left out.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DiveSet {
    /// Usable dives, sorted by number.
    pub dives: Vec<Dive>,
    /// Dives left out, with reasons.
    pub skipped: Vec<Skipped>,
}

impl DiveSet {
    /// Adds another set's dives and skips; keeps dives sorted by number.
    pub fn extend(&mut self, other: DiveSet) {
        self.dives.extend(other.dives);
        self.skipped.extend(other.skipped);
        self.dives.sort_by_key(|d| d.id);
    }
}

/// Set-up errors of the logs layer (bad options, a vehicle that cannot be fitted).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LogsError {
    /// An option is out of its domain; `name` is the option.
    #[error("{name}: {message}")]
    InvalidOption {
        /// Option name, e.g. `--attack-angle`.
        name: String,
        /// What is wrong.
        message: String,
    },
    /// The vehicle cannot describe a glider.
    #[error("vehicle: {0}")]
    Vehicle(#[from] crate::model::ModelError),
    /// Nothing to work on.
    #[error("{0}")]
    NoData(String),
}

/// Why one dive is left out of a DAC estimate, a flown form, a validation
/// or a calibration (the run goes on without it).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DiveSkip {
    /// Fewer than 2 records.
    #[error("{records} record(s): at least 2 are needed")]
    TooFewRecords {
        /// Records the dive has.
        records: usize,
    },
    /// The dive never leaves the surface.
    #[error("surface only (deepest record {deepest_m:.2} m): no dive to take a DAC from")]
    SurfaceOnly {
        /// Deepest record, m.
        deepest_m: f64,
    },
    /// The end fix is not after the start fix.
    #[error("end fix at {end_s} s is not after the start fix at {start_s} s")]
    FixesOutOfOrder {
        /// Start fix time, s since 1970.
        start_s: f64,
        /// End fix time, s since 1970.
        end_s: f64,
    },
    /// No record glides by the angle source used.
    #[error("no record is gliding (gliding angle from {angle_source})")]
    NotGliding {
        /// Where the gliding angle came from (`log`, `vehicle`, ...).
        angle_source: String,
    },
    /// The records span too little depth to be a dive.
    #[error("depth range {range_m:.1} m: no dive to model")]
    NoDepthRange {
        /// Depth range of the records, m.
        range_m: f64,
    },
    /// A phase of a cycle without a gliding record.
    #[error("cycle {cycle}: no gliding record in the {phase}")]
    NoGlidingRecord {
        /// 1-based cycle.
        cycle: usize,
        /// `descent` or `ascent`.
        phase: &'static str,
    },
    /// A phase of a cycle that covers no depth.
    #[error("cycle {cycle}: the {phase} covers no depth")]
    NoDepthCovered {
        /// 1-based cycle.
        cycle: usize,
        /// `descent` or `ascent`.
        phase: &'static str,
    },
    /// No descent followed by an ascent.
    #[error("no descent followed by an ascent")]
    NoCycle,
    /// The model gives no energy for a flown cycle.
    #[error("cycle {cycle}: the model gives no energy: {violations}")]
    NoModelEnergy {
        /// 1-based cycle.
        cycle: usize,
        /// The limits the cycle breaks, joined by `; `.
        violations: String,
    },
    /// No counter reading to measure the energy from.
    #[error("no measured energy (the battery counter needs the previous dive's reading)")]
    NoCounterReading,
    /// No measured energy.
    #[error("no measured energy")]
    NoMeasuredEnergy,
    /// A measured energy that is not positive.
    #[error("measured energy {measured_j:.1} J is not positive")]
    MeasuredNotPositive {
        /// The measured energy, J.
        measured_j: f64,
    },
}
