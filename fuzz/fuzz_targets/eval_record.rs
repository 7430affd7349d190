//! An evaluation record (`test.json`, `eval-*.json`) on arbitrary bytes, as `avn compare` reads
//! it: an error, or a record that survives a round trip through JSON.
#![no_main]

use avn::train::EvalRecord;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(rec) = serde_json::from_slice::<EvalRecord>(data) else {
        return;
    };
    let text = serde_json::to_string(&rec).expect("a record serialises");
    let again: EvalRecord = serde_json::from_str(&text).expect("its own JSON reads back");
    assert_eq!(serde_json::to_string(&again).expect("serialises"), text);
});
