//! The run configuration (`config.toml`) on arbitrary text: an error, or a config whose cheap
//! checks (PPO's ranges, the run settings a new and a resumed run share) run without a panic
//! and that survives a round trip through its own TOML.
#![no_main]

use avn::train::RunConfig;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(cfg) = toml::from_str::<RunConfig>(text) else {
        return;
    };
    let _ = cfg.model.kernels();
    let _ = cfg.ppo.validate(cfg.train.n_envs);
    // The checks a new and a resumed run share (issue 35's resume checks).
    let _ = avn::train::check_run_settings(&cfg);
    let again: RunConfig = toml::from_str(&cfg.to_toml()).expect("its own TOML reads back");
    assert_eq!(again.to_toml(), cfg.to_toml());
});
