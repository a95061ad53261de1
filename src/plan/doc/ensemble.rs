//! plan.json's `ensemble` section: the plan flown in every member of an
//! ensemble current, the members' figures combined by weight, which
//! candidate plan was chosen and the mean field's plan beside it
//! (docs/routing.md, "Ensembles").

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::plan::ensemble::{MemberRun, Spread};

/// One member's flight of the plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct MemberDoc {
    /// Flown, and within the deadline if the objective has one.
    pub arrives: bool,
    /// Energy, J (`null`: the plan cannot be flown in this member).
    pub energy_j: Option<f64>,
    /// The member's index in the ensemble, from 0.
    pub member: usize,
    /// The member's name (its file's name, or `member <k>`).
    pub name: String,
    /// Flown, and within the battery if the objective has one.
    pub reserve_kept: bool,
    /// Time, s (`null`: the plan cannot be flown in this member).
    pub time_s: Option<f64>,
}

/// A plan's figures over the members, weighted (p90: the weighted 90th
/// percentile, the first value at which the members' running weight
/// reaches 0.9, members sorted by the value).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct SpreadDoc {
    /// Weighted mean energy, J (`null` when a member cannot fly the plan).
    pub energy_mean_j: Option<f64>,
    /// Weighted 90th percentile of energy, J.
    pub energy_p90_j: Option<f64>,
    /// Weighted share of the members the plan arrives in.
    pub p_arrive: f64,
    /// Weighted share of the members the plan keeps within the battery in.
    pub p_reserve: f64,
    /// Weighted mean time, s.
    pub time_mean_s: Option<f64>,
    /// Weighted 90th percentile of time, s.
    pub time_p90_s: Option<f64>,
}

/// The `ensemble` section of plan.json.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct EnsembleDoc {
    /// How many candidate plans were flown in every member.
    pub candidates: usize,
    /// Which candidate is the plan.
    pub chosen: String,
    /// Weighted mean energy of the plan, J.
    pub energy_mean_j: Option<f64>,
    /// Weighted 90th percentile of the plan's energy, J.
    pub energy_p90_j: Option<f64>,
    /// The mean field's own plan flown in every member, for comparison.
    pub mean_field: SpreadDoc,
    /// The plan flown in each member, in member order.
    pub members: Vec<MemberDoc>,
    /// Weighted share of members the plan arrives in.
    pub p_arrive: f64,
    /// Weighted share of members the plan keeps within the battery in.
    pub p_reserve: f64,
    /// The statistic minimised: mean, p90, cvar or worst.
    pub robust: String,
    /// Weighted mean time of the plan, s.
    pub time_mean_s: Option<f64>,
    /// Weighted 90th percentile of the plan's time, s.
    pub time_p90_s: Option<f64>,
}

/// A spread's figures as plan.json holds them.
pub fn spread_doc(s: &Spread) -> SpreadDoc {
    SpreadDoc {
        energy_mean_j: s.energy_mean_j,
        energy_p90_j: s.energy_p90_j,
        p_arrive: s.p_arrive,
        p_reserve: s.p_reserve,
        time_mean_s: s.time_mean_s,
        time_p90_s: s.time_p90_s,
    }
}

/// The section of the chosen plan's spread, the members' names, the mean
/// field's spread and what was chosen among how many.
pub fn ensemble_doc(
    chosen: &Spread,
    names: &[String],
    mean_field: &Spread,
    robust: &str,
    label: &str,
    candidates: usize,
) -> EnsembleDoc {
    let member = |r: &MemberRun| MemberDoc {
        arrives: r.arrives,
        energy_j: r.energy_j,
        member: r.member,
        name: names.get(r.member).cloned().unwrap_or_default(),
        reserve_kept: r.reserve_kept,
        time_s: r.time_s,
    };
    EnsembleDoc {
        candidates,
        chosen: label.to_string(),
        energy_mean_j: chosen.energy_mean_j,
        energy_p90_j: chosen.energy_p90_j,
        mean_field: spread_doc(mean_field),
        members: chosen.members.iter().map(member).collect(),
        p_arrive: chosen.p_arrive,
        p_reserve: chosen.p_reserve,
        robust: robust.to_string(),
        time_mean_s: chosen.time_mean_s,
        time_p90_s: chosen.time_p90_s,
    }
}

impl EnsembleDoc {
    /// The lines the plan table ends with: the plan's mean and p90, the
    /// shares arriving and keeping the reserve, and the mean field's plan.
    pub fn table_lines(&self) -> String {
        let kj = |v: Option<f64>| v.map_or("-".into(), |v| format!("{:.1} kJ", v / 1e3));
        let h = |v: Option<f64>| v.map_or("-".into(), |v| format!("{:.1} h", v / 3600.0));
        let m = &self.mean_field;
        format!(
            "ensemble: {} members, robust {}; the plan ({}): energy mean {}, p90 {}; time mean {}, p90 {}; arrives in {:.0} %, keeps the reserve in {:.0} %\n\
             mean field's plan in the members: energy mean {}, p90 {}; time mean {}, p90 {}; arrives in {:.0} %, keeps the reserve in {:.0} %\n",
            self.members.len(),
            self.robust,
            self.chosen,
            kj(self.energy_mean_j),
            kj(self.energy_p90_j),
            h(self.time_mean_s),
            h(self.time_p90_s),
            100.0 * self.p_arrive,
            100.0 * self.p_reserve,
            kj(m.energy_mean_j),
            kj(m.energy_p90_j),
            h(m.time_mean_s),
            h(m.time_p90_s),
            100.0 * m.p_arrive,
            100.0 * m.p_reserve,
        )
    }
}
