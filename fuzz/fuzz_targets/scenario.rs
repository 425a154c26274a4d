//! The scenario parser and checker on arbitrary text: an error or a checked scenario, never a
//! panic, a hang or an allocation the size checks should have refused.
#![no_main]

use flowtank_fsi::lbm::BackendChoice;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data)
        && let Ok(loaded) =
            flowtank::scenario::LoadedScenario::from_text("fuzz.toml".into(), text.into())
    {
        let _ = loaded.check(Some(BackendChoice::Cpu));
    }
});
