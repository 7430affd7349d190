//! The episode reader (`*.json.gz`) on arbitrary input: the first byte picks whether the rest
//! is the file itself (gzip framing) or JSON text that the target gzips (so that the JSON
//! decoding is reached). An error or episodes; never a panic or an abort.
#![no_main]

use std::io::Write;

use avn::env::soundspaces::read_episode_file;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((&mode, rest)) = data.split_first() else {
        return;
    };
    let bytes = if mode % 2 == 0 {
        rest.to_vec()
    } else {
        let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
        gz.write_all(rest).expect("in memory");
        gz.finish().expect("in memory")
    };
    let path = avn_fuzz::scratch_file("episodes.json.gz", &bytes);
    let _ = read_episode_file(&path);
});
