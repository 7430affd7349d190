//! One SoundSpaces scene: its points and graph as a [`Scene`] without a floor plan.

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;

use avn_core::Vec3;

use super::dataset::Layout;
use super::graph_pickle::read_graph_pickle;
use super::points::{mesh_to_habitat, read_points};
use crate::scene::{EdgeReport, NavGraph, NodeHandle, Scene};
use crate::{Error, Result};

/// Where a scene's edges come from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum EdgeSource {
    /// `graph.pkl`, as SoundSpaces reads it (the default).
    #[default]
    Pickle,
    /// Rebuilt from `points.txt` alone: every point is a node, and two points are joined when
    /// their 3-D distance lies in (0.1, grid + 0.01) m, the metadata scripts' first rule. The
    /// scripts' second rule (a navmesh geodesic below 0.8 / 1.3 m) and Replica's hand edits need
    /// the meshes, so a rebuilt graph can have edges through walls: use it only when asked.
    RebuildFromPoints,
}

/// A scene read from SoundSpaces metadata.
#[derive(Clone, Debug)]
pub struct DataScene {
    /// The scene (its id is the SoundSpaces scene name).
    pub scene: Arc<Scene>,
    /// What became of the edges.
    pub edges: EdgeReport,
    /// SoundSpaces' position key ([`position_key`] of the habitat point) → node.
    keys: HashMap<String, NodeHandle>,
    /// The file the nodes' positions were taken from, for errors.
    source: PathBuf,
}

impl DataScene {
    /// The node at a habitat position, matched to 2 decimals as SoundSpaces does.
    ///
    /// # Errors
    /// [`Error::DataFile`] naming `file` (the episode file asking) when no node has that key.
    pub fn node_at_habitat(
        &self,
        p: [f64; 3],
        file: &std::path::Path,
        what: &str,
    ) -> Result<NodeHandle> {
        let key = position_key(p);
        self.keys.get(&key).copied().ok_or_else(|| Error::DataFile {
            path: file.into(),
            reason: format!(
                "{what} {p:?} (key {key}) is not a node of scene {:?}'s graph ({}): \
                 position misalignment",
                self.scene.id(),
                self.source.display()
            ),
        })
    }
}

/// SoundSpaces' `position_encoding`: `'{:.2f}_{:.2f}_{:.2f}'` of a habitat point, with `-0.00`
/// written `0.00` (so a point that rounds to zero from below matches one from above; SoundSpaces
/// itself would call that a misalignment).
pub fn position_key(p: [f64; 3]) -> String {
    let f = |v: f64| {
        let s = format!("{v:.2}");
        if s == "-0.00" { "0.00".to_owned() } else { s }
    };
    format!("{}_{}_{}", f(p[0]), f(p[1]), f(p[2]))
}

/// A habitat point `(x, y up, z)` in plan coordinates `(x, −z, y)` (x east, y north, z up).
pub fn habitat_to_plan(p: [f64; 3]) -> Vec3 {
    Vec3::new(p[0], -p[2], p[1])
}

/// The inverse of [`habitat_to_plan`]: a plan point in habitat coordinates `(x, z, −y)`.
pub fn plan_to_habitat(p: Vec3) -> [f64; 3] {
    [p.x, p.z, -p.y]
}

/// Reads scene `name`: `points.txt` and (unless `edges` says otherwise) `graph.pkl`.
///
/// A node's position is its `point` attribute in the pickle, as SoundSpaces uses it; where
/// that attribute cannot be decoded (a NumPy array), the node's `points.txt` row converted to
/// habitat coordinates. Where both exist they must agree to 1 mm.
///
/// # Errors
/// [`Error::Io`] for a missing file; [`Error::DataFile`] naming the file for malformed points
/// or graph, a node without a position, or a graph node that disagrees with its row.
pub fn load_scene(layout: &Layout, name: &str, edges: EdgeSource) -> Result<DataScene> {
    let ds = layout.dataset();
    let dir = layout.metadata_dir(name);
    let points_path = dir.join("points.txt");
    let graph_path = dir.join("graph.pkl");
    let rows: HashMap<u32, [f64; 3]> = read_points(&points_path)?
        .into_iter()
        .map(|(i, m)| (i, mesh_to_habitat(m, ds.points_height_m())))
        .collect();
    let (nodes, edge_list, source) = match edges {
        EdgeSource::Pickle => {
            let g = read_graph_pickle(&graph_path)?;
            let mut nodes = Vec::with_capacity(g.nodes.len());
            for (id, point) in g.nodes {
                let row = rows.get(&id).copied();
                let p = match (point, row) {
                    (Some(p), Some(r)) => {
                        let d = (0..3).map(|k| (p[k] - r[k]).abs()).fold(0.0, f64::max);
                        if d > 1e-3 {
                            return Err(Error::DataFile {
                                path: graph_path.clone(),
                                reason: format!(
                                    "node {id}'s point {p:?} differs by {d:.4} m from row {id} of \
                                     {} ({r:?} in habitat coordinates)",
                                    points_path.display()
                                ),
                            });
                        }
                        p
                    }
                    (Some(p), None) => p,
                    (None, Some(r)) => r,
                    (None, None) => {
                        return Err(Error::DataFile {
                            path: graph_path.clone(),
                            reason: format!(
                                "node {id} has no readable point attribute and no row in {}",
                                points_path.display()
                            ),
                        });
                    }
                };
                nodes.push((id, p));
            }
            (nodes, g.edges, graph_path.clone())
        }
        EdgeSource::RebuildFromPoints => {
            let mut nodes: Vec<(u32, [f64; 3])> = rows.into_iter().collect();
            nodes.sort_by_key(|n| n.0);
            let max = ds.edge_max_m();
            let mut e = Vec::new();
            for (a, &(ia, pa)) in nodes.iter().enumerate() {
                for &(ib, pb) in &nodes[a + 1..] {
                    let d = (0..3).map(|k| (pa[k] - pb[k]).powi(2)).sum::<f64>().sqrt();
                    if d > 0.1 && d < max {
                        e.push((ia, ib));
                    }
                }
            }
            (nodes, e, points_path.clone())
        }
    };
    let keys = nodes
        .iter()
        .enumerate()
        .map(|(k, &(_, p))| (position_key(p), NodeHandle(k as u32)))
        .collect();
    let plan_nodes: Vec<(u32, Vec3)> = nodes
        .iter()
        .map(|&(id, p)| (id, habitat_to_plan(p)))
        .collect();
    let (graph, report) = NavGraph::from_edges(name, ds.grid_m(), &plan_nodes, &edge_list)
        .map_err(|e| Error::DataFile {
            path: source.clone(),
            reason: e.to_string(),
        })?;
    Ok(DataScene {
        scene: Arc::new(Scene::from_graph(name, graph, ds.preset())?),
        edges: report,
        keys,
        source,
    })
}
