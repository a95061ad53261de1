//! Mission files: any text is parsed and validated, or refused with an error.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        // No vehicle or grid files exist under this base: only the text is exercised.
        let base = std::path::Path::new("/nonexistent-glider-plan-fuzz");
        if let Ok(m) = glider_plan::app::parse_mission(
            text,
            "fuzz.json",
            base,
            glider_plan::plan::mission::WaterUse::Track,
        ) {
            for leg in &m.mission.legs {
                assert!(leg.length_m.is_finite() && leg.length_m >= 1.0);
                assert!(!leg.segments.is_empty());
            }
        }
    }
});
