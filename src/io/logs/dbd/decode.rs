//! Decoding one file's bytes: the ASCII header, the sensor list, the byte order and the records.

use super::{
    DbdError, DbdFile, DbdHeader, DbdSensor, ENCODING_VERSION, MAX_HEADER_LINES, MAX_SENSORS,
};

/// The next `\n`-terminated line from `pos`: (text, offset after it).
pub(super) fn next_line(bytes: &[u8], pos: usize) -> Option<(&[u8], usize)> {
    let rest = bytes.get(pos..)?;
    let n = rest.iter().position(|&b| b == b'\n')?;
    let line = &rest[..n];
    Some((line.strip_suffix(b"\r").unwrap_or(line), pos + n + 1))
}

pub(super) fn header_error(file: &str, line: usize, message: impl Into<String>) -> DbdError {
    DbdError::Header {
        file: file.to_string(),
        line,
        message: message.into(),
    }
}

/// Parses the ASCII header: the header and the offset after it.
pub fn parse_header(bytes: &[u8], file: &str) -> Result<(DbdHeader, usize), DbdError> {
    let mut fields = Vec::new();
    let mut pos = 0;
    let mut tags: Option<usize> = None;
    while tags.is_none_or(|n| fields.len() < n) {
        let line_no = fields.len() + 1;
        if line_no > MAX_HEADER_LINES {
            return Err(header_error(
                file,
                line_no,
                "no `num_ascii_tags` in the header",
            ));
        }
        let (line, next) = next_line(bytes, pos).ok_or_else(|| {
            header_error(
                file,
                line_no,
                "the file ends inside its ASCII header (truncated, or not a Slocum binary file)",
            )
        })?;
        let text = std::str::from_utf8(line)
            .ok()
            .filter(|t| t.is_ascii())
            .ok_or_else(|| {
                header_error(file, line_no, "not ASCII text: not a Slocum binary file")
            })?;
        let (k, v) = text.split_once(':').ok_or_else(|| {
            header_error(
                file,
                line_no,
                format!("`{text}` is not a `key: value` line"),
            )
        })?;
        let (k, v) = (k.trim().to_string(), v.trim().to_string());
        if line_no == 1 && k != "dbd_label" {
            return Err(header_error(
                file,
                1,
                "the first line is not `dbd_label:`: not a Slocum binary file",
            ));
        }
        if k == "num_ascii_tags" {
            let n: usize = v.parse().map_err(|_| {
                header_error(
                    file,
                    line_no,
                    format!("num_ascii_tags `{v}` is not a count"),
                )
            })?;
            if n < line_no || n > MAX_HEADER_LINES {
                return Err(header_error(
                    file,
                    line_no,
                    format!("num_ascii_tags {n} is out of range ({line_no} to {MAX_HEADER_LINES})"),
                ));
            }
            tags = Some(n);
        }
        fields.push((k, v));
        pos = next;
    }
    let header = header_fields(fields, file, bytes.len() - pos)?;
    Ok((header, pos))
}

/// The header's typed fields, checked against each other and against the
/// `rest` bytes after the header.
pub(super) fn header_fields(
    fields: Vec<(String, String)>,
    file: &str,
    rest: usize,
) -> Result<DbdHeader, DbdError> {
    let find = |key: &str| -> Result<(usize, &str), DbdError> {
        fields
            .iter()
            .position(|(k, _)| k == key)
            .map(|i| (i + 1, fields[i].1.as_str()))
            .ok_or_else(|| header_error(file, fields.len(), format!("no `{key}` in the header")))
    };
    let count = |key: &str, max: usize| -> Result<usize, DbdError> {
        let (line, v) = find(key)?;
        match v.parse::<usize>() {
            Ok(n) if n <= max => Ok(n),
            Ok(n) => Err(header_error(
                file,
                line,
                format!("{key} {n} is out of range (at most {max})"),
            )),
            Err(_) => Err(header_error(
                file,
                line,
                format!("{key} `{v}` is not a count"),
            )),
        }
    };
    let enc = count("encoding_ver", usize::MAX)?;
    if enc != ENCODING_VERSION as usize {
        return Err(header_error(
            file,
            find("encoding_ver")?.0,
            format!("encoding_ver {enc}: only version {ENCODING_VERSION} is known"),
        ));
    }
    let total = count("total_num_sensors", MAX_SENSORS)?;
    let per_cycle = count("sensors_per_cycle", total)?;
    let state = count("state_bytes_per_cycle", rest)?;
    if state != per_cycle.div_ceil(4) {
        return Err(header_error(
            file,
            find("state_bytes_per_cycle")?.0,
            format!(
                "state_bytes_per_cycle {state} does not hold 2 bits for each of {per_cycle} sensors"
            ),
        ));
    }
    let (crc_line, crc) = find("sensor_list_crc")?;
    if crc.is_empty() || !crc.chars().all(|c| c.is_ascii_hexdigit()) {
        return Err(header_error(
            file,
            crc_line,
            format!("sensor_list_crc `{crc}` is not hexadecimal"),
        ));
    }
    let crc = crc.to_ascii_lowercase();
    let factored = match find("sensor_list_factored") {
        Ok((line, v)) => match v {
            "0" => false,
            "1" => true,
            _ => {
                return Err(header_error(
                    file,
                    line,
                    format!("sensor_list_factored `{v}` is neither 0 nor 1"),
                ));
            }
        },
        // Files from before factoring always carry their list.
        Err(_) => false,
    };
    Ok(DbdHeader {
        fields,
        total_num_sensors: total,
        sensors_per_cycle: per_cycle,
        state_bytes_per_cycle: state,
        sensor_list_crc: crc,
        factored,
    })
}

/// Parses `total_num_sensors` sensor lines from `pos`: this file's sensors in
/// record order and the offset after the list. `first_line` numbers the
/// lines in errors (the header's length for an inline list).
pub(super) fn parse_sensor_list(
    bytes: &[u8],
    mut pos: usize,
    header: &DbdHeader,
    file: &str,
    first_line: usize,
) -> Result<(Vec<DbdSensor>, usize), DbdError> {
    // (index in the record, sensor); at most sensors_per_cycle of them.
    let mut used: Vec<(usize, DbdSensor)> = Vec::new();
    for i in 0..header.total_num_sensors {
        let line_no = first_line + i + 1;
        let (line, next) = next_line(bytes, pos).ok_or_else(|| {
            header_error(
                file,
                line_no,
                format!(
                    "the sensor list ends after {i} of {} sensors",
                    header.total_num_sensors
                ),
            )
        })?;
        pos = next;
        let text = std::str::from_utf8(line).unwrap_or("");
        let w: Vec<&str> = text.split_whitespace().collect();
        let bad = |what: &str| header_error(file, line_no, format!("sensor line `{text}`: {what}"));
        if w.len() < 6 || w[0] != "s:" {
            return Err(bad("not `s: T|F number index size name unit`"));
        }
        let index: i64 = w[3].parse().map_err(|_| bad("the index is not a number"))?;
        if index < 0 {
            continue;
        }
        let index = index as usize;
        if index >= header.sensors_per_cycle {
            return Err(bad(&format!(
                "index {index} is beyond sensors_per_cycle {}",
                header.sensors_per_cycle
            )));
        }
        let size: usize = w[4].parse().map_err(|_| bad("the size is not a number"))?;
        if ![1, 2, 4, 8].contains(&size) {
            return Err(bad(&format!("size {size} is not 1, 2, 4 or 8 bytes")));
        }
        if used.len() == header.sensors_per_cycle {
            return Err(bad("more sensors in use than sensors_per_cycle"));
        }
        used.push((
            index,
            DbdSensor {
                name: w[5].to_string(),
                unit: w.get(6).copied().unwrap_or("").to_string(),
                size,
            },
        ));
    }
    used.sort_by_key(|u| u.0);
    if used.len() != header.sensors_per_cycle || used.iter().enumerate().any(|(k, u)| u.0 != k) {
        return Err(header_error(
            file,
            first_line + header.total_num_sensors,
            format!(
                "the sensor list gives {} sensors in use, not the header's sensors_per_cycle {} \
                 numbered 0 to {}",
                used.len(),
                header.sensors_per_cycle,
                header.sensors_per_cycle.saturating_sub(1)
            ),
        ));
    }
    Ok((used.into_iter().map(|u| u.1).collect(), pos))
}

/// Reads the known-bytes block at `pos`: true for big-endian values.
pub(super) fn byte_order(bytes: &[u8], pos: usize, file: &str) -> Result<bool, DbdError> {
    let err = |m: &str| DbdError::Data {
        file: file.to_string(),
        offset: pos,
        message: m.to_string(),
    };
    let k = bytes
        .get(pos..pos + 16)
        .ok_or_else(|| err("the file ends before its known-bytes block (truncated)"))?;
    if &k[..2] != b"sa" {
        return Err(err("no known-bytes block (`s` `a`) after the sensor list"));
    }
    let big = match [k[2], k[3]] {
        [0x12, 0x34] => true,
        [0x34, 0x12] => false,
        _ => return Err(err("the known-bytes block lacks 0x1234")),
    };
    let f = Value::new(&k[4..8], big).f32();
    let d = Value::new(&k[8..16], big).f64();
    if f != 123.456_f32 || d != 123_456_789.123_45_f64 {
        return Err(err(
            "the known-bytes block's 123.456 and 123456789.12345 do not read back",
        ));
    }
    Ok(big)
}

/// A value's bytes and the byte order they were written in.
pub(super) struct Value<'a> {
    pub(super) b: &'a [u8],
    pub(super) big: bool,
}

impl<'a> Value<'a> {
    pub(super) fn new(b: &'a [u8], big: bool) -> Self {
        Self { b, big }
    }

    pub(super) fn array<const N: usize>(&self) -> [u8; N] {
        let mut a = [0u8; N];
        a.copy_from_slice(&self.b[..N]);
        if self.big {
            a.reverse();
        }
        a
    }

    pub(super) fn f32(&self) -> f32 {
        f32::from_le_bytes(self.array())
    }

    pub(super) fn f64(&self) -> f64 {
        f64::from_le_bytes(self.array())
    }

    /// The value as f64 by its size (1 and 2 bytes are signed integers).
    pub(super) fn by_size(&self) -> f64 {
        match self.b.len() {
            1 => self.b[0] as i8 as f64,
            2 => i16::from_le_bytes(self.array()) as f64,
            4 => self.f32() as f64,
            _ => self.f64(),
        }
    }
}

/// Decodes the records from `pos` (the known-bytes block) to the `X`.
pub(super) fn decode_records(
    bytes: Vec<u8>,
    pos: usize,
    header: DbdHeader,
    sensors: Vec<DbdSensor>,
    file: String,
) -> Result<DbdFile, DbdError> {
    let big = byte_order(&bytes, pos, &file)?;
    let err = |offset: usize, message: String| DbdError::Data {
        file: file.clone(),
        offset,
        message,
    };
    let n = sensors.len();
    let nsb = header.state_bytes_per_cycle;
    let mut last: Vec<Option<f64>> = vec![None; n];
    let mut record_start = vec![0];
    let (mut entry_sensor, mut entry_value) = (Vec::new(), Vec::new());
    let mut p = pos + 16;
    loop {
        let rec = record_start.len() - 1;
        match bytes.get(p) {
            Some(b'd') => {}
            Some(b'X') => break,
            Some(&c) => {
                return Err(err(
                    p,
                    format!(
                        "byte 0x{c:02x} where record {} (`d`) or the end (`X`) should start",
                        rec + 1
                    ),
                ));
            }
            None => {
                return Err(err(
                    p,
                    format!(
                        "the file ends after {rec} records without its end mark `X` (truncated)"
                    ),
                ));
            }
        }
        let state = bytes.get(p + 1..p + 1 + nsb).ok_or_else(|| {
            err(
                p,
                format!(
                    "record {} is cut off in its state bytes (truncated)",
                    rec + 1
                ),
            )
        })?;
        let mut v = p + 1 + nsb;
        for (k, &byte) in state.iter().enumerate() {
            // Most state bytes are 0: four sensors not updated.
            if byte == 0 {
                continue;
            }
            for j in 0..4 {
                let i = 4 * k + j;
                // Slots past the last sensor only pad the last byte.
                let Some(s) = sensors.get(i) else { break };
                match (byte >> (6 - 2 * j)) & 3 {
                    0 => continue,
                    1 => {
                        if let Some(x) = last[i] {
                            entry_sensor.push(i as u32);
                            entry_value.push(x);
                        }
                    }
                    2 => {
                        let b = bytes.get(v..v + s.size).ok_or_else(|| {
                            err(
                                v,
                                format!(
                                    "record {} is cut off in the value of {} (truncated)",
                                    rec + 1,
                                    s.name
                                ),
                            )
                        })?;
                        let x = Value::new(b, big).by_size();
                        last[i] = Some(x);
                        entry_sensor.push(i as u32);
                        entry_value.push(x);
                        v += s.size;
                    }
                    _ => {
                        return Err(err(
                            p + 1 + k,
                            format!("record {}: state 3 for {} is not a state", rec + 1, s.name),
                        ));
                    }
                }
            }
        }
        record_start.push(entry_sensor.len());
        p = v;
    }
    Ok(DbdFile {
        file,
        header,
        sensors,
        big_endian: big,
        record_start,
        entry_sensor,
        entry_value,
    })
}
