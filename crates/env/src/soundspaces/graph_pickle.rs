//! `graph.pkl`: SoundSpaces' pickled `networkx.Graph`, decoded without Python.
//!
//! The pickle builds a `networkx.classes.graph.Graph` object and sets its `__dict__`; read with
//! unresolved globals replaced (`serde-pickle`), the object is that dictionary. networkx 2 and 3
//! keep nodes in `_node` (`{id: {"point": (x, y, z)}}`) and adjacency in `_adj`
//! (`{id: {neighbour: {}}}`); networkx 1 used `node` and `adj`. Both are read.

use std::path::Path;

use serde_pickle::{DeOptions, HashableValue, Value};

use super::pickle_scan::{MAX_PICKLE_DEPTH, MAX_PICKLE_VALUES, PickleScanError, scan_pickle};
use crate::{Error, Result};

/// A decoded graph: its nodes with their `point` attribute (habitat coordinates) where it is a
/// sequence of three numbers, and its undirected edges, each once, `a < b`.
#[derive(Clone, Debug, PartialEq)]
pub struct PickledGraph {
    /// `(id, point)`, sorted by id; `point` is `None` when the attribute is missing or not three
    /// plain numbers (e.g. a pickled NumPy array).
    pub nodes: Vec<(u32, Option<[f64; 3]>)>,
    /// `(a, b)` with `a < b`, sorted; self-loops are left out.
    pub edges: Vec<(u32, u32)>,
}

/// Reads and decodes `graph.pkl`.
///
/// # Errors
/// [`Error::Io`] when the file cannot be read; [`Error::DataFile`] naming the file when it is
/// not a complete pickle (e.g. truncated), would decode to more than [`MAX_PICKLE_DEPTH`]
/// levels or [`MAX_PICKLE_VALUES`] values, or would copy more than [`MAX_PICKLE_VALUES`] values
/// while decoding (checked by a pre-scan before decoding), is not a networkx graph, or has a
/// node id that is not a non-negative integer, or an adjacency entry or edge of a node it does
/// not list.
pub fn read_graph_pickle(path: &Path) -> Result<PickledGraph> {
    let bytes = std::fs::read(path).map_err(|source| Error::Io {
        path: path.into(),
        source,
    })?;
    let bad = |reason: String| Error::DataFile {
        path: path.into(),
        reason,
    };
    let shape = scan_pickle(&bytes).map_err(|e| match e {
        PickleScanError::Malformed { .. } => bad(format!(
            "not a readable pickle ({e}); is the file complete?"
        )),
        PickleScanError::TooManyCopies { .. } => bad(format!(
            "not a graph pickle: {e}; a graph.pkl copies a few values at most"
        )),
    })?;
    if shape.depth > MAX_PICKLE_DEPTH || shape.values > MAX_PICKLE_VALUES {
        return Err(bad(format!(
            "decodes to {} values nested {} deep; a graph.pkl stays within {MAX_PICKLE_VALUES} values \
             and {MAX_PICKLE_DEPTH} levels (networkx graphs nest 5)",
            shape.values, shape.depth
        )));
    }
    // serde-pickle 1.2 can panic on hostile input: its `HashableValue` order is not total
    // (NaN, and integers beyond 2^53 against floats), and building a set or dictionary sorts by
    // it, which Rust ≥ 1.81 checks. A panic inside the decoder becomes this file's error.
    let decoded = std::panic::catch_unwind(|| {
        serde_pickle::value_from_slice(
            &bytes,
            DeOptions::new()
                .replace_unresolved_globals()
                .decode_strings(),
        )
    });
    let value = match decoded {
        Ok(Ok(value)) => value,
        Ok(Err(e)) => {
            return Err(bad(format!(
                "not a readable pickle ({e}); is the file complete?"
            )));
        }
        Err(panic) => {
            let why = panic
                .downcast_ref::<&str>()
                .map(|s| (*s).to_owned())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "no message".into());
            return Err(bad(format!(
                "not a readable graph pickle (the decoder failed: {why})"
            )));
        }
    };
    let Value::Dict(state) = value else {
        return Err(bad(
            "not a pickled networkx Graph (no attribute dictionary)".into(),
        ));
    };
    let field = |names: [&str; 2]| {
        names
            .iter()
            .find_map(|n| match state.get(&HashableValue::String((*n).into())) {
                Some(Value::Dict(d)) => Some(d),
                _ => None,
            })
    };
    let (Some(node_dict), Some(adj)) = (field(["_node", "node"]), field(["_adj", "adj"])) else {
        return Err(bad(
            "not a pickled networkx Graph (no _node/_adj dictionaries)".into(),
        ));
    };
    let id_of = |k: &HashableValue| match k {
        HashableValue::I64(v) => u32::try_from(*v).ok(),
        HashableValue::Int(v) => u32::try_from(v.clone()).ok(),
        _ => None,
    };
    let mut nodes = Vec::with_capacity(node_dict.len());
    for (k, attrs) in node_dict {
        let id = id_of(k).ok_or_else(|| {
            bad(format!(
                "node id {k:?} is not a non-negative integer (ids index points.txt)"
            ))
        })?;
        nodes.push((id, point_of(attrs)));
    }
    nodes.sort_by_key(|n| n.0);
    let known: std::collections::HashSet<u32> = nodes.iter().map(|n| n.0).collect();
    let mut edges = std::collections::BTreeSet::new();
    for (k, nbrs) in adj {
        let a = id_of(k)
            .filter(|a| known.contains(a))
            .ok_or_else(|| bad(format!("adjacency key {k:?} is not a node id")))?;
        let Value::Dict(nbrs) = nbrs else {
            return Err(bad(format!(
                "the adjacency of node {a} is not a dictionary"
            )));
        };
        for n in nbrs.keys() {
            let b = id_of(n)
                .filter(|b| known.contains(b))
                .ok_or_else(|| bad(format!("node {a} has an edge to {n:?}, not a node")))?;
            // A self-loop (networkx allows them) is no move: left out.
            if a != b {
                edges.insert((a.min(b), a.max(b)));
            }
        }
    }
    if !known.is_empty() && adj.len() > known.len() {
        return Err(bad(format!(
            "{} adjacency entries for {} nodes",
            adj.len(),
            known.len()
        )));
    }
    Ok(PickledGraph {
        nodes,
        edges: edges.into_iter().collect(),
    })
}

/// The `point` attribute as three numbers, if it is a tuple or list of three ints or floats.
fn point_of(attrs: &Value) -> Option<[f64; 3]> {
    let Value::Dict(attrs) = attrs else {
        return None;
    };
    let items = match attrs.get(&HashableValue::String("point".into()))? {
        Value::Tuple(v) | Value::List(v) => v,
        _ => return None,
    };
    let num = |v: &Value| match v {
        Value::F64(x) => Some(*x),
        Value::I64(x) => Some(*x as f64),
        _ => None,
    };
    match items.as_slice() {
        [x, y, z] => Some([num(x)?, num(y)?, num(z)?]),
        _ => None,
    }
}
