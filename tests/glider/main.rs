//! The one integration-test binary (one binary keeps 2-core builds short);
//! each module tests one area.

mod batch;
mod cli_evaluate;
mod common;
mod model;
mod sweep;
