//! Slocum binary files and their sensor-list caches: the input is split at
//! the first `@@CAC@@` into a `.dbd` and the text of its `.cac` (none when
//! the marker is absent), decoded with `DbdFile::parse`, made a segment
//! (`segment_of`) and mapped onto dives (`slocum::dives`).
#![no_main]

use glider_plan::io::logs::dbd::{DbdFile, segment_of};
use glider_plan::io::logs::slocum::dives;
use libfuzzer_sys::fuzz_target;

const MARK: &[u8] = b"@@CAC@@";

fuzz_target!(|data: &[u8]| {
    let (dbd, cac) = match data.windows(MARK.len()).position(|w| w == MARK) {
        Some(i) => (&data[..i], Some(&data[i + MARK.len()..])),
        None => (data, None),
    };
    let Ok(f) = DbdFile::parse(dbd.to_vec(), "fuzz.dbd", cac) else {
        return;
    };
    if let Ok((_, seg)) = segment_of(&f, None, "fuzz") {
        let _ = dives(&[seg]);
    }
});
