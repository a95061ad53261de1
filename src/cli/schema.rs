//! `glider-plan schema mission`: JSON Schemas of the input files and of
//! plan.json.

use clap::{Args, ValueEnum};

use super::{CliError, print_stdout};

/// Which schema.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum SchemaKind {
    /// The mission file.
    Mission,
    /// The vehicle file.
    Vehicle,
    /// The plan file `optimize --output` and `route --output` write.
    Plan,
}

/// Flags of `schema`.
#[derive(Debug, Clone, Args)]
pub struct SchemaArgs {
    /// Which file's schema to print.
    pub kind: SchemaKind,
}

/// Runs `schema`.
pub fn run(a: &SchemaArgs) -> Result<(), CliError> {
    let s = match a.kind {
        SchemaKind::Mission => crate::io::mission::mission_schema(),
        SchemaKind::Vehicle => {
            serde_json::to_string_pretty(&schemars::schema_for!(crate::model::Vehicle))
                .map_err(|e| CliError::Output(e.to_string()))?
        }
        SchemaKind::Plan => {
            crate::plan::doc::PlanDoc::schema_text().map_err(|e| CliError::Output(e.to_string()))?
        }
    };
    print_stdout(&(s + "\n"))?;
    Ok(())
}
