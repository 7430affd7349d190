//! The inputs `cargo fuzz` found crashes with (`fuzz/`, docs/reliability.md), kept under
//! `tests/fuzz_regressions/` and replayed on stable: each file goes through the reader its name
//! starts with and must give an error or a result that holds the fuzz target's invariants.

use std::path::PathBuf;

use avn_env::soundspaces::{read_episode_file, read_graph_pickle, read_points};

fn regressions() -> Vec<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fuzz_regressions");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    files
}

/// The regression file whose name contains `name`.
fn regression(name: &str) -> PathBuf {
    regressions()
        .into_iter()
        .find(|f| f.to_string_lossy().contains(name))
        .unwrap()
}

#[test]
fn every_fuzz_crash_is_now_an_error_or_a_valid_result() {
    let files = regressions();
    assert!(!files.is_empty());
    for f in files {
        let name = f.file_name().unwrap().to_string_lossy().into_owned();
        if name.starts_with("graph_pickle-") {
            if let Ok(g) = read_graph_pickle(&f) {
                for &(a, b) in &g.edges {
                    assert!(a < b, "{name}");
                    for n in [a, b] {
                        assert!(
                            g.nodes.binary_search_by_key(&n, |x| x.0).is_ok(),
                            "{name}: {n}"
                        );
                    }
                }
            }
        } else if name.starts_with("points-") {
            if let Ok(rows) = read_points(&f) {
                assert!(!rows.is_empty(), "{name}");
            }
        } else if name.starts_with("episodes-") {
            let _ = read_episode_file(&f);
        } else {
            panic!("{name}: name it after its reader (graph_pickle-, points-, episodes-)");
        }
    }
}

/// The first crash: an adjacency entry of a node the graph does not list became an edge.
#[test]
fn an_adjacency_entry_of_an_unlisted_node_is_an_error() {
    let f = regression("adjacency-of-unlisted-node");
    let e = read_graph_pickle(&f).unwrap_err().to_string();
    assert!(
        e.contains("adjacency key") && e.contains("not a node id"),
        "{e}"
    );
}

/// The second: a node adjacent to itself gave the edge `(a, a)`; self-loops are left out.
#[test]
fn a_self_loop_is_left_out() {
    let f = regression("self-loop");
    match read_graph_pickle(&f) {
        Ok(g) => assert!(g.edges.iter().all(|(a, b)| a < b), "{:?}", g.edges),
        Err(e) => panic!("the file is a readable graph with a self-loop: {e}"),
    }
}

/// The third: a frozenset mixing NaN with numbers made serde-pickle's sort panic (its order is
/// not total); the panic is now this file's error.
#[test]
fn a_panic_inside_the_pickle_decoder_is_an_error() {
    let f = regression("nan-in-a-frozenset");
    let e = read_graph_pickle(&f).unwrap_err().to_string();
    assert!(
        e.contains("graph.pkl") || e.contains("nan-in-a-frozenset"),
        "{e}"
    );
    assert!(
        e.contains("decoder failed") || e.contains("not a readable"),
        "{e}"
    );
}

/// The fourth: 4 KB of nested frozensets copied by 410 DUPs passed the pre-scan (the result it
/// leaves is small) while serde-pickle held 4.2 GB of copies on its stack; the scan now
/// counts copies, and the file is refused before decoding.
#[test]
fn a_pickle_that_copies_without_bound_is_refused_before_decoding() {
    let f = regression("dup-copies");
    let bytes = std::fs::read(&f).unwrap();
    assert!(matches!(
        avn_env::soundspaces::scan_pickle(&bytes),
        Err(avn_env::soundspaces::PickleScanError::TooManyCopies { .. })
    ));
    let e = read_graph_pickle(&f).unwrap_err().to_string();
    assert!(e.contains("copies more than"), "{e}");
}
