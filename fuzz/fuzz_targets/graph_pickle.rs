//! SoundSpaces' `graph.pkl` reader (the opcode pre-scan, then serde-pickle) on arbitrary bytes:
//! an error or a graph whose edges join listed nodes; never a stack overflow or an abort.
#![no_main]

use avn::env::soundspaces::read_graph_pickle;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let path = avn_fuzz::scratch_file("graph.pkl", data);
    if let Ok(g) = read_graph_pickle(&path) {
        for &(a, b) in &g.edges {
            assert!(a < b);
            assert!(g.nodes.binary_search_by_key(&a, |n| n.0).is_ok());
            assert!(g.nodes.binary_search_by_key(&b, |n| n.0).is_ok());
        }
    }
});
