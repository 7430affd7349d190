//! Scenes: a floor plan, its navigation graph and the world preset they were made for.

mod generator;
mod nav_graph;
mod preset;

use std::path::Path;

use avn_core::FloorPlan;

pub use nav_graph::{EdgeReport, Heading, NavGraph, Node, NodeHandle};
pub use preset::{Preset, PresetParams};

use crate::{Error, Result};

/// A home: its navigation graph and preset, and its floor plan where it has one.
///
/// Generated homes have a floor plan, from which the graph, depth images and impulse responses
/// are made. Scenes read from SoundSpaces data ([`crate::soundspaces`]) have only the graph:
/// their impulse responses come from the dataset's files, and without the scanned meshes they
/// have no depth or colour images (audio-only agents).
#[derive(Clone, Debug)]
pub struct Scene {
    id: String,
    preset: Preset,
    plan: Option<FloorPlan>,
    graph: NavGraph,
}

/// The file form of a scene (`Scene::save` / `Scene::load`).
#[derive(serde::Serialize, serde::Deserialize)]
struct SceneFile {
    id: String,
    preset: Preset,
    plan: FloorPlan,
}

impl Scene {
    /// The procedural home of `seed` for `preset`: the same seed gives the same scene.
    ///
    /// # Errors
    /// [`Error::Generation`] or [`Error::NoNavigableNode`] (not for the built-in presets'
    /// scene sets, which the tests check).
    pub fn generate(seed: u64, preset: Preset) -> Result<Self> {
        let plan = generator::generate(seed, &preset.params())?;
        Self::from_plan(format!("{}-{seed}", preset.as_str()), plan, preset)
    }

    /// A scene from a validated floor plan.
    ///
    /// # Errors
    /// Plan validation errors and [`Error::NoNavigableNode`].
    pub fn from_plan(id: impl Into<String>, plan: FloorPlan, preset: Preset) -> Result<Self> {
        let id = id.into();
        plan.validate()?;
        let p = preset.params();
        let graph = NavGraph::build(&id, &plan, p.grid_m, p.agent_radius_m)?;
        Ok(Self {
            id,
            preset,
            plan: Some(plan),
            graph,
        })
    }

    /// A scene with a graph and no floor plan (read from data): `preset` gives its grid and
    /// audio rate.
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] when the graph's grid is not the preset's.
    pub fn from_graph(id: impl Into<String>, graph: NavGraph, preset: Preset) -> Result<Self> {
        let grid = preset.params().grid_m;
        if (graph.grid_m() - grid).abs() > 1e-9 {
            return Err(Error::InvalidConfig {
                name: "graph grid_m",
                value: graph.grid_m().to_string(),
                reason: "must equal the preset's grid",
            });
        }
        Ok(Self {
            id: id.into(),
            preset,
            plan: None,
            graph,
        })
    }

    /// The scene's id, e.g. `mp3d-like-42`.
    pub fn id(&self) -> &str {
        &self.id
    }

    /// The preset.
    pub fn preset(&self) -> Preset {
        self.preset
    }

    /// The floor plan (`None` for a scene read from data).
    pub fn plan(&self) -> Option<&FloorPlan> {
        self.plan.as_ref()
    }

    /// The floor plan, or [`Error::NoGeometry`] naming `what` needed it.
    ///
    /// # Errors
    /// [`Error::NoGeometry`] for a scene without a floor plan.
    pub fn require_plan(&self, what: &'static str) -> Result<&FloorPlan> {
        self.plan.as_ref().ok_or_else(|| Error::NoGeometry {
            scene: self.id.clone(),
            what,
        })
    }

    /// The navigation graph.
    pub fn graph(&self) -> &NavGraph {
        &self.graph
    }

    /// Writes the scene as JSON (`{"id", "preset", "plan"}`; the graph is rebuilt on load).
    ///
    /// # Errors
    /// [`Error::Io`] naming the file; [`Error::NoGeometry`] for a scene read from data (save
    /// its source files instead).
    pub fn save(&self, path: impl AsRef<Path>) -> Result<()> {
        let path = path.as_ref();
        let file = SceneFile {
            id: self.id.clone(),
            preset: self.preset,
            plan: self.require_plan("saving a scene file")?.clone(),
        };
        let text = serde_json::to_string_pretty(&file).expect("a scene always serialises");
        std::fs::write(path, text).map_err(|source| Error::Io {
            path: path.into(),
            source,
        })
    }

    /// Reads a scene written by [`Scene::save`] (or by hand) and rebuilds its graph.
    ///
    /// # Errors
    /// [`Error::Io`], [`Error::SceneFile`] (malformed JSON, an invalid plan) naming the file, and
    /// [`Error::NoNavigableNode`].
    pub fn load(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.into(),
            source,
        })?;
        let file: SceneFile = serde_json::from_str(&text).map_err(|e| Error::SceneFile {
            path: path.into(),
            reason: e.to_string(),
        })?;
        file.plan.validate().map_err(|e| Error::SceneFile {
            path: path.into(),
            reason: e.to_string(),
        })?;
        Self::from_plan(file.id, file.plan, file.preset)
    }
}

/// The fixed scene sets, disjoint by seed range, so that "unseen scenes" is true.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SceneSet {
    /// 64 training homes, seeds 0..64.
    Train,
    /// 10 validation homes, seeds 10 000..10 010.
    Val,
    /// 20 test homes, seeds 20 000..20 020.
    Test,
}

impl SceneSet {
    /// The seeds of the set.
    pub fn seeds(self) -> std::ops::Range<u64> {
        match self {
            Self::Train => 0..64,
            Self::Val => 10_000..10_010,
            Self::Test => 20_000..20_020,
        }
    }

    /// Generates every scene of the set.
    ///
    /// # Errors
    /// As [`Scene::generate`].
    pub fn scenes(self, preset: Preset) -> Result<Vec<Scene>> {
        self.seeds().map(|s| Scene::generate(s, preset)).collect()
    }
}

impl std::str::FromStr for SceneSet {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "train" => Ok(Self::Train),
            "val" => Ok(Self::Val),
            "test" => Ok(Self::Test),
            _ => Err(Error::InvalidConfig {
                name: "scene set",
                value: s.into(),
                reason: "must be train, val or test",
            }),
        }
    }
}
