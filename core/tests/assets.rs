//! The scenario files shipped in assets/scenarios are the code's presets (regenerate them
//! with `make presets` after changing a preset), and each loads and validates.
#![cfg(not(target_arch = "wasm32"))]
#![allow(clippy::expect_used, clippy::unwrap_used)]

use xytune_core::nurbs::ContourPreset;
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

#[test]
fn shipped_presets_match_the_code() {
    assert_eq!(load("reproduction"), presets::reproduction());
    assert_eq!(load("robustness"), presets::robustness());
    assert_eq!(load("robustness-ccc"), presets::robustness_ccc());
    assert_eq!(load("paper-switching"), presets::paper_switching());
    for p in ContourPreset::ALL {
        assert_eq!(load(p.name()), presets::for_contour(p), "{}", p.name());
    }
}
