//! The measured-recording CSV reader and its event detection on arbitrary text.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data)
        && let Ok(trial) = flowtank::measured::RecordedTrial::from_text("fuzz.csv", text)
    {
        let _ = trial.events();
    }
});
