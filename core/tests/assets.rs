//! The scenario files shipped in assets/scenarios and the studies in assets/studies are the
//! code's presets (regenerate them with `make presets` after changing a preset), and each
//! loads and validates.
#![cfg(not(target_arch = "wasm32"))]
#![allow(clippy::expect_used, clippy::unwrap_used)]

use xytune_core::presets;
use xytune_core::scenario::Scenario;

fn load(name: &str) -> Scenario {
    let path = format!(
        "{}/../assets/scenarios/{name}.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    Scenario::from_json(&text).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// The names of the JSON files in `assets/<dir>`, sorted.
fn shipped(dir: &str) -> Vec<String> {
    let dir = format!("{}/../assets/{dir}", env!("CARGO_MANIFEST_DIR"));
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter_map(|f| f.strip_suffix(".json").map(str::to_string))
        .collect();
    names.sort();
    names
}

#[test]
fn shipped_presets_match_the_code() {
    for name in presets::NAMES {
        assert_eq!(Some(load(name)), presets::by_name(name), "{name}");
    }
    // And nothing else is shipped.
    let mut names = presets::NAMES.map(str::to_string).to_vec();
    names.sort();
    assert_eq!(shipped("scenarios"), names);
}

#[test]
fn shipped_studies_match_the_code() {
    let dir = format!("{}/../assets/studies", env!("CARGO_MANIFEST_DIR"));
    let presets = xytune_core::study::presets();
    for (name, study) in &presets {
        let path = format!("{dir}/{name}.json");
        let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
        let shipped =
            xytune_core::study::Study::from_json(&text).unwrap_or_else(|e| panic!("{path}: {e}"));
        assert_eq!(&shipped, study, "{name}");
        assert_eq!(
            text.trim_end(),
            study.to_json(),
            "{name}: the file is the code's JSON"
        );
    }
    let mut names: Vec<String> = presets.iter().map(|(n, _)| n.to_string()).collect();
    names.sort();
    assert_eq!(shipped("studies"), names);
}
