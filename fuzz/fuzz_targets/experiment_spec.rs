//! The experiment file (`configs/experiments/*.toml`) on arbitrary text: an error, or a spec
//! whose checks hold (at least one config and one seed, no seed twice, valid evaluation names)
//! and that survives a round trip through its own TOML. Nothing is read from the paths it names.
#![no_main]

use std::path::Path;

use avn::experiment::ExperimentSpec;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(spec) = ExperimentSpec::from_toml(text, Path::new("fuzz.toml")) else {
        return;
    };
    assert!(!spec.configs.is_empty() && !spec.seeds.is_empty());
    let mut seeds = spec.seeds.clone();
    seeds.sort_unstable();
    seeds.dedup();
    assert_eq!(seeds.len(), spec.seeds.len(), "a repeated seed passed");
    let again = ExperimentSpec::from_toml(
        &toml::to_string(&spec).expect("a spec serialises"),
        Path::new("fuzz.toml"),
    )
    .expect("its own TOML reads back");
    assert_eq!(again, spec);
});
