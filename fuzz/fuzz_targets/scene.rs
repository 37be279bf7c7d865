//! Fuzz the scene reader: any bytes must give a scene or an error naming a line, never a
//! panic; a scene that parses prints to TOML that parses to the same text again, and planning
//! it for any data shape does not panic.
#![no_main]

use granmod::Dim;
use granmod::plan::DataShape;
use granmod::app::scene::Scene;
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let scene = match Scene::from_toml(text, Path::new("fuzz.toml")) {
        Ok(s) => s,
        Err(e) => {
            // Errors point into the text (line 0 only for the file as a whole).
            let line = e.line().unwrap_or(0);
            assert!(line <= text.lines().count() + 1, "line {line}: {e}");
            return;
        }
    };
    // Round trip on the printed text (NaN values make struct equality meaningless).
    let printed = scene.to_toml().expect("a parsed scene prints");
    let again = Scene::from_toml(&printed, Path::new("printed.toml")).expect("printed scene parses");
    assert_eq!(printed, again.to_toml().expect("prints twice"));
    let _ = scene.validate();
    for dim in [Dim::Two, Dim::Three] {
        for periodic in [[true; 3], [false; 3]] {
            let _ = scene.plan_for(&DataShape { dim, periodic, particles: 1000 }).to_string();
        }
    }
});
