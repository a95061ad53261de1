//! # glider-plan
//!
//! Energy-optimal mission planning for ocean underwater gliders, built on
//! the energy consumption model (ECM) of "Energy Consumption Modeling for
//! Underwater Gliders Considering Ocean Currents and Seawater Density
//! Variation" (see `docs/model.md` for the equation-to-code map).
//!
//! The crate is layered: [`model`] is the physics (vehicle, seawater, steady
//! glide, cycle energy) and knows nothing of files; planning sits on the
//! model; [`io`] and [`cli`] stay at the edges.
//!
//! ```
//! use glider_plan::model::{CycleConditions, CycleSetting, Ecm, Vehicle};
//! let ecm = Ecm::new(&Vehicle::petrel_ii()).unwrap();
//! let r = ecm.evaluate(&CycleSetting::symmetric(0.4, 25.0, 500.0), &CycleConditions::default());
//! assert!(r.feasible());
//! assert!(r.energy.unwrap().total > 0.0);
//! ```
#![warn(missing_docs)]
// `!(x > 0.0)` is deliberate throughout: it also catches NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod cli;
pub mod current;
pub mod io;
pub mod logs;
pub mod model;
pub mod plan;
pub mod render;
pub mod sweep;
