//! Slocum "dinkum binary data" files (`.dbd`/`.ebd`, `.mbd`/`.nbd`,
//! `.sbd`/`.tbd`) decoded from the file format (docs/log-format.md):
//!
//! 1. an ASCII header of `key: value` lines (`num_ascii_tags` of them);
//! 2. the sensor list, `total_num_sensors` lines `s: T|F number index size
//!    name unit`, inline or, when `sensor_list_factored` is 1, in a cache file
//!    `<sensor_list_crc>.cac`;
//! 3. the known-bytes block `s` `a` 0x1234 123.456f32 123456789.12345f64,
//!    which gives the byte order;
//! 4. records: `d`, then 2 state bits per sensor of the file (most
//!    significant first, 4 per byte: 0 not updated, 1 updated with the value
//!    it had, 2 new value follows, 3 unused), then the new values in sensor
//!    order (1-byte and 2-byte signed integers, f32, f64); `X` ends the file.
//!
//! Every size read from a header is checked against the bytes there are
//! before anything is allocated from it, so no byte sequence panics or
//! exhausts memory: a malformed file is a [`DbdError`] naming the file and
//! what is wrong.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use super::slocum::{Record, SENSORS, Segment};
use crate::logs::Skipped;

mod decode;
pub use decode::parse_header;
use decode::{decode_records, parse_sensor_list};

/// The only encoding this reader knows (every Slocum since 2003 writes it).
pub const ENCODING_VERSION: u32 = 5;

/// Flight-computer file extensions, fullest first.
pub const FLIGHT_EXTENSIONS: [&str; 3] = ["dbd", "mbd", "sbd"];

/// Science-computer file extensions, fullest first (paired with
/// [`FLIGHT_EXTENSIONS`] position by position).
pub const SCIENCE_EXTENSIONS: [&str; 3] = ["ebd", "nbd", "tbd"];

/// No glider has more sensors than this; a larger count is a corrupt header.
const MAX_SENSORS: usize = 1 << 16;

/// A header holds a few dozen lines; more is a corrupt file.
const MAX_HEADER_LINES: usize = 1000;

/// Errors decoding a binary Slocum file. Each names the file.
#[derive(Debug, thiserror::Error)]
pub enum DbdError {
    /// The file could not be read.
    #[error("{file}: cannot read: {source}")]
    Read {
        /// The file.
        file: String,
        /// The cause.
        source: std::io::Error,
    },
    /// The ASCII header or the sensor list is malformed.
    #[error("{file}: header line {line}: {message}")]
    Header {
        /// The file (the data file, or the cache file for a bad cache).
        file: String,
        /// 1-based line of the header or sensor list.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// A factored file whose sensor-list cache is nowhere to be found.
    #[error(
        "{file}: its sensor list is in the cache file {crc}.cac, not found in {searched} \
         (copy the glider's .cac files there or give --cache-dir)"
    )]
    MissingCache {
        /// The data file.
        file: String,
        /// The header's `sensor_list_crc`.
        crc: String,
        /// The folders searched, joined.
        searched: String,
    },
    /// The binary part is malformed or truncated.
    #[error("{file}: byte {offset}: {message}")]
    Data {
        /// The file.
        file: String,
        /// Offset of the problem from the start of the file.
        offset: usize,
        /// What is wrong.
        message: String,
    },
}

/// The header fields the decoder needs (all others are kept in `fields`).
#[derive(Debug, Clone, PartialEq)]
pub struct DbdHeader {
    /// Every `key: value` line, in file order.
    pub fields: Vec<(String, String)>,
    /// `total_num_sensors`: the length of the sensor list.
    pub total_num_sensors: usize,
    /// `sensors_per_cycle`: how many sensors this file's records carry.
    pub sensors_per_cycle: usize,
    /// `state_bytes_per_cycle`: state bytes per record, ceil(sensors / 4).
    pub state_bytes_per_cycle: usize,
    /// `sensor_list_crc`, lower case: names the cache file.
    pub sensor_list_crc: String,
    /// `sensor_list_factored`: true when the list is in the cache, not inline.
    pub factored: bool,
}

impl DbdHeader {
    /// A header field by key.
    pub fn get(&self, key: &str) -> Option<&str> {
        self.fields
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }
}

/// A sensor a file's records carry.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DbdSensor {
    /// Sensor name, e.g. `m_depth`.
    pub name: String,
    /// Unit as the glider writes it, e.g. `m`, `rad`, `nodim`.
    pub unit: String,
    /// Bytes per value: 1, 2, 4 or 8.
    pub size: usize,
}

/// A decoded file: its header, its sensors, and per record the sensors that
/// have a value (state 1 or 2) with that value as f64.
#[derive(Debug, Clone, PartialEq)]
pub struct DbdFile {
    /// The file, for messages.
    pub file: String,
    /// The header.
    pub header: DbdHeader,
    /// The sensors of each record, in record order.
    pub sensors: Vec<DbdSensor>,
    /// True when the glider wrote big-endian values.
    pub big_endian: bool,
    /// Start of record r's entries in `entry_sensor`/`entry_value`
    /// (one more element than there are records).
    record_start: Vec<usize>,
    /// Sensor index of each entry (ascending within a record).
    entry_sensor: Vec<u32>,
    /// Value of each entry.
    entry_value: Vec<f64>,
}

impl DbdFile {
    /// Number of records in the file (the first included).
    pub fn record_count(&self) -> usize {
        self.record_start.len() - 1
    }

    /// Index of a sensor by name.
    pub fn sensor_index(&self, name: &str) -> Option<usize> {
        self.sensors.iter().position(|s| s.name == name)
    }

    /// Whether a sensor holds a position in NMEA form (ddmm.mmmm): Some(true)
    /// for a latitude, Some(false) a longitude. The glider gives them the
    /// unit `lat` or `lon` (not always the right one: `m_gps_toofar_lon` is
    /// `lat`), so latitudes are told by name.
    pub fn position(&self, name: &str) -> Option<bool> {
        let s = &self.sensors[self.sensor_index(name)?];
        matches!(s.unit.as_str(), "lat" | "lon").then(|| name.contains("lat"))
    }

    /// The (sensor index, value) pairs of record `r` (below
    /// [`Self::record_count`]) that have a value.
    pub fn record(&self, r: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        let (a, b) = (self.record_start[r], self.record_start[r + 1]);
        self.entry_sensor[a..b]
            .iter()
            .zip(&self.entry_value[a..b])
            .map(|(s, v)| (*s as usize, *v))
    }

    /// Per record, the value of each named sensor (`None` where not updated
    /// or where the file has no such sensor), in one pass over the file.
    pub fn columns(&self, names: &[&str]) -> Vec<Vec<Option<f64>>> {
        // Per sensor, the columns that want it (a name may repeat).
        let mut slot: Vec<Vec<usize>> = vec![Vec::new(); self.sensors.len()];
        for (k, n) in names.iter().enumerate() {
            if let Some(i) = self.sensor_index(n) {
                slot[i].push(k);
            }
        }
        let mut out = vec![vec![None; names.len()]; self.record_count()];
        for (r, row) in out.iter_mut().enumerate() {
            for (s, v) in self.record(r) {
                for &k in &slot[s] {
                    row[k] = Some(v);
                }
            }
        }
        out
    }

    /// Reads and decodes a file; a factored sensor list is looked up with
    /// [`find_cache`] beside the file, then in `cache_dirs`.
    pub fn read(path: &Path, cache_dirs: &[PathBuf]) -> Result<Self, DbdError> {
        Self::read_with(path, &mut SensorLists::new(cache_dirs))
    }

    /// Reads and decodes a file; a factored sensor list is looked up beside
    /// the file, in the folders of `lists`, then among the inline lists of
    /// the files `lists` has seen; an inline list joins them.
    pub fn read_with(path: &Path, lists: &mut SensorLists) -> Result<Self, DbdError> {
        let file = path.display().to_string();
        let bytes = std::fs::read(path).map_err(|source| DbdError::Read {
            file: file.clone(),
            source,
        })?;
        let (header, body) = parse_header(&bytes, &file)?;
        let crc = header.sensor_list_crc.clone();
        let (sensors, start) = if header.factored {
            let mut dirs: Vec<PathBuf> = path.parent().map(Path::to_path_buf).into_iter().collect();
            dirs.extend(lists.dirs.iter().cloned());
            let (text, cfile) = match find_cache(&crc, &dirs) {
                Some(cac) => {
                    let cfile = cac.display().to_string();
                    let text = std::fs::read(&cac).map_err(|source| DbdError::Read {
                        file: cfile.clone(),
                        source,
                    })?;
                    (text, cfile)
                }
                None => lists
                    .inline
                    .get(&crc)
                    .cloned()
                    .ok_or_else(|| DbdError::MissingCache {
                        file: file.clone(),
                        crc: crc.clone(),
                        searched: dirs
                            .iter()
                            .map(|d| d.display().to_string())
                            .collect::<Vec<_>>()
                            .join(", "),
                    })?,
            };
            (parse_sensor_list(&text, 0, &header, &cfile, 0)?.0, body)
        } else {
            let (s, end) = parse_sensor_list(&bytes, body, &header, &file, header.fields.len())?;
            lists
                .inline
                .entry(crc)
                .or_insert_with(|| (bytes[body..end].to_vec(), file.clone()));
            (s, end)
        };
        decode_records(bytes, start, header, sensors, file)
    }

    /// Decodes a file held in memory whose sensor list is inline, or given as
    /// the text of its cache file in `cache`.
    pub fn parse(bytes: Vec<u8>, file: &str, cache: Option<&[u8]>) -> Result<Self, DbdError> {
        let (header, body) = parse_header(&bytes, file)?;
        let (sensors, start) = match (header.factored, cache) {
            (true, Some(c)) => (parse_sensor_list(c, 0, &header, file, 0)?.0, body),
            (true, None) => {
                return Err(DbdError::MissingCache {
                    file: file.to_string(),
                    crc: header.sensor_list_crc.clone(),
                    searched: "(no cache given)".into(),
                });
            }
            (false, _) => parse_sensor_list(&bytes, body, &header, file, header.fields.len())?,
        };
        decode_records(bytes, start, header, sensors, file.to_string())
    }
}

/// Where factored files find their sensor lists: cache folders, and the
/// inline lists of files already read (a Slocum writes the list inline
/// only when it changes, and factors it out of the files after).
#[derive(Debug, Clone, Default)]
pub struct SensorLists {
    /// Folders of `.cac` files, searched after the data file's own.
    pub dirs: Vec<PathBuf>,
    /// Inline lists seen, by lower-case CRC: (list text, file it is in).
    inline: HashMap<String, (Vec<u8>, String)>,
}

impl SensorLists {
    /// Lists from the cache folders `dirs` (and, as files are read, their
    /// inline lists).
    pub fn new(dirs: &[PathBuf]) -> Self {
        Self {
            dirs: dirs.to_vec(),
            inline: HashMap::new(),
        }
    }
}

/// The cache file of `crc` in the first of `dirs` that has it (`crc.cac`,
/// any letter case, as gliders and dockservers write both).
pub fn find_cache(crc: &str, dirs: &[PathBuf]) -> Option<PathBuf> {
    let names = [
        format!("{}.cac", crc.to_ascii_lowercase()),
        format!("{}.CAC", crc.to_ascii_uppercase()),
        format!("{}.cac", crc.to_ascii_uppercase()),
        format!("{}.CAC", crc.to_ascii_lowercase()),
    ];
    dirs.iter()
        .flat_map(|d| names.iter().map(move |n| d.join(n)))
        .find(|p| p.is_file())
}

/// A latitude (`lat` true) or longitude in NMEA ddmm.mmmm as decimal
/// degrees; `None` outside +/-90 (+/-180) degrees, as the glider writes
/// 69696969 for "no fix".
pub fn nmea_to_deg(nmea: f64, lat: bool) -> Option<f64> {
    let limit = if lat { 9000.0 } else { 18000.0 };
    if !(nmea.abs() <= limit) {
        return None;
    }
    let a = nmea.abs();
    let deg = (a / 100.0).floor();
    Some((deg + (a - deg * 100.0) / 60.0) * if nmea < 0.0 { -1.0 } else { 1.0 })
}

/// The time sensor of a flight or a science file.
fn time_sensor(d: &DbdFile) -> &'static str {
    if d.sensor_index("m_present_time").is_some() {
        "m_present_time"
    } else {
        "sci_m_present_time"
    }
}

/// A record's place in a merged stream: file (0 flight, 1 science),
/// record index, time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MergedRecord {
    /// 0 for the flight file, 1 for the science file.
    pub file: usize,
    /// Record index in that file.
    pub record: usize,
    /// Record time (`m_present_time` or `sci_m_present_time`), s since 1970.
    pub time_s: f64,
}

/// The records of a flight file and its science file merged by time
/// (flight first at equal times). Each file's first record is left out: it
/// holds the values from before the file was opened (as `dbd2asc` and
/// dbdreader also skip it), and so are records without a time. A flight
/// file's times must increase.
pub fn merge_by_time(files: &[&DbdFile]) -> Result<Vec<MergedRecord>, DbdError> {
    let mut out = Vec::new();
    for (k, d) in files.iter().enumerate() {
        let ts = time_sensor(d);
        let times = d.columns(&[ts]);
        let mut prev: Option<f64> = None;
        for (r, t) in times.iter().enumerate().skip(1) {
            let Some(t) = t[0].filter(|t| t.is_finite()) else {
                continue;
            };
            if k == 0
                && let Some(p) = prev
                && !(t > p)
            {
                return Err(DbdError::Data {
                    file: d.file.clone(),
                    offset: 0,
                    message: format!(
                        "record {}: {ts} {t} does not increase (previous record {p})",
                        r + 1
                    ),
                });
            }
            prev = Some(t);
            out.push(MergedRecord {
                file: k,
                record: r,
                time_s: t,
            });
        }
    }
    out.sort_by(|a, b| a.time_s.total_cmp(&b.time_s).then(a.file.cmp(&b.file)));
    Ok(out)
}

/// Values of `names` for each merged record, positions converted from NMEA
/// to decimal degrees ([`nmea_to_deg`]; an impossible position is no value).
pub fn merged_values(
    files: &[&DbdFile],
    merged: &[MergedRecord],
    names: &[&str],
) -> Vec<Vec<Option<f64>>> {
    let cols: Vec<Vec<Vec<Option<f64>>>> = files.iter().map(|d| d.columns(names)).collect();
    merged
        .iter()
        .map(|m| {
            let mut row = cols[m.file][m.record].clone();
            for (v, n) in row.iter_mut().zip(names) {
                if let Some(lat) = files[m.file].position(n) {
                    *v = v.and_then(|x| nmea_to_deg(x, lat));
                }
            }
            row
        })
        .collect()
}

/// A flight file, its science file if any, and the stem that pairs them.
#[derive(Debug, Clone, PartialEq)]
pub struct FilePair {
    /// File name without extension.
    pub stem: String,
    /// The flight file (`.dbd`, `.mbd` or `.sbd`).
    pub flight: Option<PathBuf>,
    /// The science file (`.ebd`, `.nbd` or `.tbd`).
    pub science: Option<PathBuf>,
}

/// Whether a file is a Slocum binary file, by extension: Some(true) flight,
/// Some(false) science.
pub fn kind(path: &Path) -> Option<bool> {
    let e = path.extension()?.to_string_lossy().to_ascii_lowercase();
    if FLIGHT_EXTENSIONS.contains(&e.as_str()) {
        Some(true)
    } else if SCIENCE_EXTENSIONS.contains(&e.as_str()) {
        Some(false)
    } else {
        None
    }
}

/// Pairs files by stem; where a stem has several flight (or science) files
/// the fullest is taken (`.dbd` over `.mbd` over `.sbd`).
pub fn pair_files(files: &[PathBuf]) -> Vec<FilePair> {
    let rank = |p: &Path| {
        let e = p
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        let e = e.as_deref().unwrap_or("");
        FLIGHT_EXTENSIONS
            .iter()
            .chain(&SCIENCE_EXTENSIONS)
            .position(|x| *x == e)
            .map(|i| i % 3)
            .unwrap_or(3)
    };
    let mut pairs: Vec<FilePair> = Vec::new();
    for f in files {
        let Some(flight) = kind(f) else { continue };
        let stem = f
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let i = match pairs.iter().position(|p| p.stem == stem) {
            Some(i) => i,
            None => {
                pairs.push(FilePair {
                    stem,
                    flight: None,
                    science: None,
                });
                pairs.len() - 1
            }
        };
        let slot = if flight {
            &mut pairs[i].flight
        } else {
            &mut pairs[i].science
        };
        if slot.as_deref().is_none_or(|old| rank(f) < rank(old)) {
            *slot = Some(f.clone());
        }
    }
    pairs
}

/// Reads a flight file and its science file into a segment (first time,
/// segment, path of an orphan science file).
fn read_pair(
    pair: &FilePair,
    lists: &mut SensorLists,
) -> Result<(f64, Segment, Option<String>), DbdError> {
    let science = match &pair.science {
        Some(p) => Some(DbdFile::read_with(p, lists)?),
        None => None,
    };
    let Some(fp) = &pair.flight else {
        let p = pair.science.as_ref().map(|p| p.display().to_string());
        let seg = Segment {
            id: 0,
            name: pair.stem.clone(),
            file: p.clone().unwrap_or_default(),
            source: p.clone().unwrap_or_default(),
            records: Vec::new(),
        };
        let t = science
            .as_ref()
            .and_then(|s| merge_by_time(&[s]).ok())
            .and_then(|m| m.first().map(|r| r.time_s))
            .unwrap_or(f64::INFINITY);
        return Ok((t, seg, p));
    };
    let flight = DbdFile::read_with(fp, lists)?;
    let (t, seg) = segment_of(&flight, science.as_ref(), &pair.stem)?;
    Ok((t, seg, None))
}

/// A flight file and its science file merged by time into the segment
/// `name` (for [`super::super::slocum::dives`]), with its first time (s
/// since 1970; infinite when it has no record).
pub fn segment_of(
    flight: &DbdFile,
    science: Option<&DbdFile>,
    name: &str,
) -> Result<(f64, Segment), DbdError> {
    let files: Vec<&DbdFile> = std::iter::once(flight).chain(science).collect();
    let merged = merge_by_time(&files)?;
    let values = merged_values(&files, &merged, &SENSORS);
    let records = merged
        .iter()
        .zip(values)
        .map(|(m, v)| {
            let v: [Option<f64>; SENSORS.len()] = v.try_into().unwrap_or([None; SENSORS.len()]);
            Record::new(m.record + 1, m.time_s, v)
        })
        .collect();
    let file = flight.file.clone();
    let source = match science {
        Some(s) => format!("{file} + {}", s.file),
        None => file.clone(),
    };
    let t = merged.first().map(|r| r.time_s).unwrap_or(f64::INFINITY);
    Ok((
        t,
        Segment {
            id: 0,
            name: name.to_string(),
            file,
            source,
            records,
        },
    ))
}

/// Reads Slocum binary files into segments for [`super::slocum::dives`]:
/// one per flight file (with its science file merged by time), ordered by
/// time, numbered from 0. A science file without its flight file gives no
/// dive and is listed as skipped.
pub fn read_segments(
    files: &[PathBuf],
    cache_dirs: &[PathBuf],
) -> Result<(Vec<Segment>, Vec<Skipped>), DbdError> {
    // (first time, segment, orphan science path).
    let mut found: Vec<(f64, Segment, Option<String>)> = Vec::new();
    let mut lists = SensorLists::new(cache_dirs);
    // Pairs whose list is in a file read later are read again at the end.
    let mut later = Vec::new();
    for pair in pair_files(files) {
        match read_pair(&pair, &mut lists) {
            Err(DbdError::MissingCache { .. }) => later.push(pair),
            r => found.push(r?),
        }
    }
    for pair in later {
        found.push(read_pair(&pair, &mut lists)?);
    }

    found.sort_by(|a, b| a.0.total_cmp(&b.0).then_with(|| a.1.name.cmp(&b.1.name)));
    let (mut segs, mut skipped) = (Vec::new(), Vec::new());
    for (k, (_, mut seg, orphan)) in found.into_iter().enumerate() {
        seg.id = k as u32;
        match orphan {
            Some(p) => skipped.push(Skipped {
                dive: seg.id,
                source: p,
                reason: "a science file without its flight file (.dbd, .mbd or .sbd): \
                         no depth, attitude or fixes"
                    .into(),
            }),
            None => segs.push(seg),
        }
    }
    Ok((segs, skipped))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A minimal inline-list file: sensors (name, size), records as
    /// (state per sensor, values), big- or little-endian.
    fn file(sensors: &[(&str, usize)], records: &[(&[u8], &[f64])], big: bool) -> Vec<u8> {
        let n = sensors.len();
        let mut b = format!(
            "dbd_label: DBD(dinkum_binary_data)file\nencoding_ver: 5\nnum_ascii_tags: 8\n\
             total_num_sensors: {n}\nsensors_per_cycle: {n}\nstate_bytes_per_cycle: {}\n\
             sensor_list_crc: 0badcafe\nsensor_list_factored: 0\n",
            n.div_ceil(4)
        )
        .into_bytes();
        for (i, (name, size)) in sensors.iter().enumerate() {
            b.extend(format!("s: T {i} {i} {size} {name} nodim\n").bytes());
        }
        let put = |b: &mut Vec<u8>, mut x: Vec<u8>| {
            if big {
                x.reverse();
            }
            b.extend(x);
        };
        b.extend(b"sa");
        put(&mut b, 0x1234u16.to_le_bytes().to_vec());
        put(&mut b, 123.456f32.to_le_bytes().to_vec());
        put(&mut b, 123_456_789.123_45f64.to_le_bytes().to_vec());
        for (states, values) in records {
            b.push(b'd');
            let mut sb = vec![0u8; n.div_ceil(4)];
            for (i, s) in states.iter().enumerate() {
                sb[i / 4] |= s << (6 - 2 * (i % 4));
            }
            b.extend(&sb);
            let mut k = 0;
            for (i, s) in states.iter().enumerate() {
                if *s == 2 {
                    let x = values[k];
                    k += 1;
                    let bytes = match sensors[i].1 {
                        1 => vec![x as i8 as u8],
                        2 => (x as i16).to_le_bytes().to_vec(),
                        4 => (x as f32).to_le_bytes().to_vec(),
                        _ => x.to_le_bytes().to_vec(),
                    };
                    put(&mut b, bytes);
                }
            }
        }
        b.push(b'X');
        b
    }

    const SENSORS: [(&str, usize); 5] = [
        ("m_present_time", 8),
        ("m_depth", 4),
        ("m_flag", 1),
        ("m_count", 2),
        ("m_gps_lat", 8),
    ];

    fn records() -> Vec<(&'static [u8], &'static [f64])> {
        vec![
            (&[2, 2, 2, 2, 2], &[1.0e9, 10.5, -3.0, -1234.0, 5444.8376]),
            (&[2, 1, 0, 2, 0], &[1.0e9 + 4.0, 30000.0]),
            (&[2, 0, 1, 0, 0], &[1.0e9 + 8.5]),
        ]
    }

    #[test]
    fn decodes_states_sizes_and_both_byte_orders() {
        for big in [false, true] {
            let d = DbdFile::parse(file(&SENSORS, &records(), big), "t.dbd", None).unwrap();
            assert_eq!(d.big_endian, big);
            assert_eq!(d.record_count(), 3);
            let c = d.columns(&["m_present_time", "m_depth", "m_flag", "m_count", "none"]);
            assert_eq!(
                c[0],
                vec![Some(1.0e9), Some(10.5), Some(-3.0), Some(-1234.0), None]
            );
            // State 1 repeats the last value; state 0 is no value.
            assert_eq!(
                c[1],
                vec![Some(1.0e9 + 4.0), Some(10.5), None, Some(30000.0), None]
            );
            assert_eq!(c[2], vec![Some(1.0e9 + 8.5), None, Some(-3.0), None, None]);
        }
    }

    #[test]
    fn nmea_positions_become_decimal_degrees() {
        // 54 deg 44.8376 min N.
        let v = nmea_to_deg(5444.8376, true).unwrap();
        assert!((v - (54.0 + 44.8376 / 60.0)).abs() < 1e-12);
        assert!((nmea_to_deg(-1505.8534, false).unwrap() + (15.0 + 5.8534 / 60.0)).abs() < 1e-12);
        assert_eq!(nmea_to_deg(69696969.0, true), None);
        assert_eq!(nmea_to_deg(f64::NAN, false), None);
    }

    fn fails(bytes: Vec<u8>, needle: &str) {
        match DbdFile::parse(bytes, "t.dbd", None) {
            Err(e) => assert!(e.to_string().contains(needle), "{e}"),
            Ok(_) => panic!("decoded; expected `{needle}`"),
        }
    }

    #[test]
    fn malformed_files_say_what_is_wrong() {
        let good = file(&SENSORS, &records(), false);
        // Truncated anywhere in the records or header.
        fails(good[..good.len() - 1].to_vec(), "without its end mark");
        fails(good[..good.len() - 5].to_vec(), "truncated");
        fails(good[..60].to_vec(), "header");
        let text = String::from_utf8_lossy(&good).into_owned();
        let swap = |a: &str, b: &str| {
            let mut v = good.clone();
            let i = text.find(a).unwrap();
            v.splice(i..i + a.len(), b.bytes());
            v
        };
        fails(swap("encoding_ver: 5", "encoding_ver: 4"), "encoding_ver 4");
        fails(swap("dbd_label", "dbx_label"), "not a Slocum binary file");
        fails(
            swap("state_bytes_per_cycle: 2", "state_bytes_per_cycle: 9"),
            "state_bytes_per_cycle 9",
        );
        fails(
            swap("total_num_sensors: 5", "total_num_sensors: 99999999"),
            "out of range",
        );
        fails(swap("s: T 4 4 8", "s: T 4 4 3"), "size 3");
        fails(
            swap("sensor_list_factored: 0", "sensor_list_factored: 1"),
            "cache file 0badcafe.cac",
        );
        fails(swap("nodim\nsa", "nodim\nsb"), "known-bytes");
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(256))]
        /// Arbitrary bytes after a valid header and list, and arbitrary
        /// edits anywhere in a good file: an error or a decode, never a panic.
        #[test]
        fn arbitrary_bytes_never_panic(
            tail in proptest::collection::vec(proptest::prelude::any::<u8>(), 0..400),
            edits in proptest::collection::vec((0usize..2000, proptest::prelude::any::<u8>()), 0..8),
            cut in 0usize..2000,
        ) {
            let good = file(&SENSORS, &records(), false);
            let head = String::from_utf8_lossy(&good).find("nodim\nsa").unwrap() + 6;
            let mut b = good[..head].to_vec();
            b.extend(&tail);
            let _ = DbdFile::parse(b, "t", None);
            let mut b = good.clone();
            for (i, x) in edits {
                let n = b.len();
                b[i % n] = x;
            }
            b.truncate(cut.max(1));
            let _ = DbdFile::parse(b, "t", None);
        }
    }

    #[test]
    fn no_byte_sequence_panics() {
        // Every truncation and every single-byte corruption of a good file
        // decodes or fails cleanly.
        let good = file(&SENSORS, &records(), true);
        for cut in 0..good.len() {
            let _ = DbdFile::parse(good[..cut].to_vec(), "t", None);
        }
        for i in 0..good.len() {
            for x in [0u8, 1, 0x32, 0x58, 0x64, 0xff] {
                let mut b = good.clone();
                b[i] = x;
                let _ = DbdFile::parse(b, "t", None);
            }
        }
    }
}
