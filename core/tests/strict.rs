//! Scenarios are read strictly: a key the format does not have is refused, naming it and
//! the closest known one, instead of being dropped (`cross_coupling` for `ccc` used to turn
//! cross-coupled control off in silence). Every preset file the project ever shipped
//! (tests/fixtures/old-presets, one of each distinct version in the git history of
//! assets/scenarios) still reads.
#![cfg(not(target_arch = "wasm32"))]
#![allow(clippy::expect_used, clippy::unwrap_used)]

use xytune_core::presets;
use xytune_core::scenario::Scenario;

#[test]
fn a_misspelt_key_is_refused_naming_it_and_the_closest_known_one() {
    let good = presets::reproduction().to_json();
    for (from, to, says) in [
        ("\"mass\": 0.003", "\"mas\": 0.003", "unknown field `mas`"),
        ("\"c1\": 300.0", "\"c_1\": 300.0", "did you mean `c1`?"),
        (
            "\"ccc\": {",
            "\"cross_coupling\": {",
            "unknown field `cross_coupling`",
        ),
        ("\"seed\": 1", "\"sead\": 1", "did you mean `seed`?"),
        (
            "\"period\": 10.0",
            "\"period\": 10.0, \"feed\": 0.02",
            "unknown field `feed`",
        ),
    ] {
        assert!(good.contains(from), "{from}");
        let text = good.replacen(from, to, 1);
        let e = Scenario::from_json(&text).unwrap_err();
        assert!(e.message.contains(says), "{to}: {e}");
        assert!(e.message.contains("did you mean"), "{to}: {e}");
    }
    let e =
        Scenario::from_json(&good.replacen("\"mass\": 0.003", "\"mas\": 0.003", 1)).unwrap_err();
    assert!(e.to_string().contains("did you mean `mass`?"), "{e}");
    assert!(e.field.starts_with("plant.x"), "{e}");
}

#[test]
fn every_preset_file_ever_shipped_still_reads() {
    let dir = format!("{}/tests/fixtures/old-presets", env!("CARGO_MANIFEST_DIR"));
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let text = std::fs::read_to_string(&path).unwrap();
        Scenario::from_json(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        n += 1;
    }
    assert!(n >= 24, "{n} files");
}
