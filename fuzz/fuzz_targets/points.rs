//! The `points.txt` reader on arbitrary bytes: an error or rows with distinct indices and
//! finite coordinates; never a panic.
#![no_main]

use avn::env::soundspaces::read_points;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let path = avn_fuzz::scratch_file("points.txt", data);
    if let Ok(rows) = read_points(&path) {
        assert!(!rows.is_empty());
        let mut ids: Vec<u32> = rows.iter().map(|r| r.0).collect();
        ids.sort_unstable();
        ids.dedup();
        assert_eq!(ids.len(), rows.len());
        assert!(rows.iter().all(|r| r.1.iter().all(|v| v.is_finite())));
    }
});
