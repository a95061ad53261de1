//! The canonical samples.csv + dives.csv reader: the input is split at its
//! first NUL byte into the two files, written to a scratch folder and read
//! with the library's public reader.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let (samples, dives) = match data.iter().position(|&b| b == 0) {
        Some(i) => (&data[..i], &data[i + 1..]),
        None => (data, &b"dive,start_time_s,end_time_s\n"[..]),
    };
    let dir = glider_plan_fuzz_scratch();
    let (s, d) = (dir.join("samples.csv"), dir.join("dives.csv"));
    std::fs::write(&s, samples).unwrap();
    std::fs::write(&d, dives).unwrap();
    let _ = glider_plan::io::logs::canonical::read(&s, &d, None);
});

fn glider_plan_fuzz_scratch() -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("glider-plan-fuzz-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}
