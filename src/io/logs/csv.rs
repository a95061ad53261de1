//! A small CSV table reader for the log formats (plain comma-separated
//! numbers and names, no quoted commas), with errors that name the file,
//! the line and the column.

use std::path::Path;

use crate::io::IoError;

/// A CSV file read into memory: header and rows with their line numbers.
pub struct CsvTable {
    /// The file, for errors.
    pub file: String,
    /// Column names.
    pub header: Vec<String>,
    /// Rows: (1-based line, cells).
    pub rows: Vec<(usize, Vec<String>)>,
}

/// Reads a file to text, naming it in the error.
pub fn read_text(path: &Path) -> Result<String, IoError> {
    std::fs::read_to_string(path).map_err(|source| IoError::Read {
        file: path.display().to_string(),
        source,
    })
}

/// An error at `line` of `file` about `field`.
pub fn bad(file: &str, line: usize, field: &str, message: impl Into<String>) -> IoError {
    IoError::Invalid {
        file: file.to_string(),
        line,
        path: field.to_string(),
        message: message.into(),
    }
}

fn cells(line: &str) -> Vec<String> {
    line.split(',')
        .map(|c| c.trim().trim_matches('"').to_string())
        .collect()
}

impl CsvTable {
    /// Parses CSV text; the first non-empty line is the header.
    pub fn parse(text: &str, file: &str) -> Result<Self, IoError> {
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty());
        let (_, head) = lines
            .next()
            .ok_or_else(|| bad(file, 1, "header", "the file is empty"))?;
        let header = cells(head.trim_start_matches('\u{feff}'));
        let mut rows = Vec::new();
        for (i, l) in lines {
            let mut c = cells(l);
            // A trailing comma (as some exporters write) adds an empty cell.
            if c.len() == header.len() + 1 && c.last().is_some_and(|x| x.is_empty()) {
                c.pop();
            }
            if c.len() != header.len() {
                return Err(bad(
                    file,
                    i + 1,
                    "row",
                    format!("{} cells, the header has {}", c.len(), header.len()),
                ));
            }
            rows.push((i + 1, c));
        }
        Ok(Self {
            file: file.to_string(),
            header,
            rows,
        })
    }

    /// Reads and parses a file.
    pub fn read(path: &Path) -> Result<Self, IoError> {
        Self::parse(&read_text(path)?, &path.display().to_string())
    }

    /// Index of a column, if present.
    pub fn find(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }

    /// Index of a required column; the error names it at line 1.
    pub fn col(&self, name: &str) -> Result<usize, IoError> {
        self.find(name)
            .ok_or_else(|| bad(&self.file, 1, name, "missing column"))
    }

    /// A required number.
    pub fn num(&self, row: &(usize, Vec<String>), col: usize) -> Result<f64, IoError> {
        self.opt_num(row, col)?.ok_or_else(|| {
            bad(
                &self.file,
                row.0,
                &self.header[col],
                "empty cell where a number is required",
            )
        })
    }

    /// An optional number: `None` for an empty cell, an error for text.
    pub fn opt_num(&self, row: &(usize, Vec<String>), col: usize) -> Result<Option<f64>, IoError> {
        let s = row.1[col].as_str();
        if s.is_empty() {
            return Ok(None);
        }
        match s.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(Some(v)),
            Ok(_) if s.eq_ignore_ascii_case("nan") => Ok(None),
            _ => Err(bad(
                &self.file,
                row.0,
                &self.header[col],
                format!("`{s}` is not a number"),
            )),
        }
    }
}

/// Checks that times increase strictly; the error names the line.
pub fn check_increasing(
    file: &str,
    field: &str,
    times: impl Iterator<Item = (usize, f64)>,
) -> Result<(), IoError> {
    let mut prev: Option<f64> = None;
    for (line, t) in times {
        if let Some(p) = prev
            && !(t > p)
        {
            return Err(bad(
                file,
                line,
                field,
                format!("time {t} does not increase (previous record {p})"),
            ));
        }
        prev = Some(t);
    }
    Ok(())
}
