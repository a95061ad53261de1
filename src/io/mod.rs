//! The edge of the library: reading vehicle and mission files, writing
//! outputs atomically. The model never sees a file; io never draws (maps,
//! plots and reports are [`crate::render`], which stands on io).

pub mod export;
pub mod json;
pub mod logs;
pub mod mission;
pub mod netcdf;
pub mod reach_out;
pub mod route_out;
pub mod rows;
pub mod simulation;
pub mod vehicle;
pub mod write;

pub use vehicle::{load_vehicle, load_vehicle_file, parse_vehicle};
pub use write::{AtomicStream, Output, write_atomic};

/// Errors reading or writing files. Every variant names the file; parse and
/// validation errors also the line and the JSON path of the field.
#[derive(Debug, thiserror::Error)]
pub enum IoError {
    /// The file could not be read.
    #[error("{file}: cannot read: {source}")]
    Read {
        /// The file.
        file: String,
        /// The cause.
        source: std::io::Error,
    },
    /// The file could not be written.
    #[error("{file}: cannot write: {source}")]
    Write {
        /// The file.
        file: String,
        /// The cause.
        source: std::io::Error,
    },
    /// Malformed JSON or a field of the wrong type, missing or unknown.
    #[error("{file}:{line}:{column}: {}{message}", field_prefix(path))]
    Parse {
        /// The file.
        file: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// JSON path of the field (empty at the top level).
        path: String,
        /// What is wrong.
        message: String,
    },
    /// A well-formed value that is out of its domain.
    #[error("{file}:{line}: {}{message}", field_prefix(path))]
    Invalid {
        /// The file.
        file: String,
        /// 1-based line of the field (0 when it cannot be located).
        line: usize,
        /// JSON path of the field.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// A name that is neither built in nor a file.
    #[error("{0}")]
    NotFound(String),
    /// A malformed Slocum binary file or a missing sensor-list cache.
    #[error(transparent)]
    Slocum(#[from] logs::dbd::DbdError),
    /// A NetCDF file that cannot be read, or a variable in it that is
    /// missing or out of its domain (NetCDF has no lines: the variable says
    /// where).
    #[error("{file}: {}{message}", field_prefix(variable))]
    NetCdf {
        /// The file.
        file: String,
        /// The variable (empty for the file as a whole).
        variable: String,
        /// What is wrong.
        message: String,
    },
}

fn field_prefix(path: &str) -> String {
    if path.is_empty() {
        String::new()
    } else {
        format!("field `{path}`: ")
    }
}

impl IoError {
    /// A validation error at `path` in `file`, located on its line in `text`.
    pub fn invalid(file: &str, text: &str, path: &str, message: impl Into<String>) -> Self {
        // Report the deepest part of the path that exists in the file.
        let mut p = path.to_string();
        let line = loop {
            if let Some(l) = json::line_of_path(text, &p) {
                break l;
            }
            match p.rfind(['.', '[']) {
                Some(i) => p.truncate(i),
                None => break 0,
            }
        };
        IoError::Invalid {
            file: file.to_string(),
            line,
            path: path.to_string(),
            message: message.into(),
        }
    }
}
