//! SoundSpaces' `graph.pkl` reader (the opcode pre-scan, then serde-pickle) on arbitrary bytes:
//! an error or a graph whose edges join listed nodes; never a stack overflow, an abort or a
//! panic that escapes the reader.
#![no_main]

use avn::env::soundspaces::read_graph_pickle;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    // `read_graph_pickle` turns a panic inside serde-pickle into an error (catch_unwind);
    // libfuzzer-sys's panic hook would abort on it anyway, so this target keeps the default
    // hook. A panic that escapes the reader still aborts: libfuzzer-sys checks for it.
    static HOOK: std::sync::Once = std::sync::Once::new();
    HOOK.call_once(|| std::panic::set_hook(Box::new(|_| {})));
    let path = avn_fuzz::scratch_file("graph.pkl", data);
    if let Ok(g) = read_graph_pickle(&path) {
        for &(a, b) in &g.edges {
            assert!(a < b);
            assert!(g.nodes.binary_search_by_key(&a, |n| n.0).is_ok());
            assert!(g.nodes.binary_search_by_key(&b, |n| n.0).is_ok());
        }
    }
});
