//! The one integration-test binary (one binary keeps 2-core builds short);
//! each module tests one area.

mod basestation;
mod batch;
mod cli_evaluate;
mod cli_simulate;
mod common;
mod docs;
mod dynamics;
mod exit_codes;
mod export;
mod golden;
mod hardening;
mod hardening2;
mod logs;
mod logs_hostile;
mod logs_synthetic;
mod maps_report;
mod margins;
mod model;
mod netcdf;
mod optimize;
mod plan_output;
mod route;
mod slocum_g2;
mod slocum_raw;
mod sweep;
mod vehicle_from_seaglider;
