//! Readers for the real SoundSpaces 1.0 data (Replica and Matterport3D), no Python involved.
//!
//! The on-disk layout is SoundSpaces' `data/` folder (`docs/reference/soundspaces.md` §1.3–1.6,
//! §2.1–2.3), the `ROOT` of a [`Layout`]:
//!
//! ```text
//! ROOT/metadata/{dataset}/{scene}/points.txt, graph.pkl
//! ROOT/binaural_rirs/{dataset}/{scene}/{azimuth}/{receiver}_{source}.wav
//! ROOT/datasets/audionav/{dataset}/v1/{split}/{split}.json.gz, content/{scene}.json.gz
//! ROOT/sounds/1s_all/{sound}.wav
//! ```
//!
//! [`SoundSpacesData::load`] reads one split: its scenes (graph only, [`crate::Scene::plan`]
//! is `None`), episodes as [`crate::EpisodeSpec`]s, the sounds they name, and a
//! [`SoundSpacesRirs`] that reads the impulse responses lazily through the
//! [`crate::sensors::RirSource`] seam. Without the scanned meshes there are no depth or colour
//! images: agents on real data are audio-only.
//!
//! Coordinates: SoundSpaces stores habitat coordinates (x right, y up, z backwards); avn's plan
//! coordinates are x east, y north, z up, so a habitat point `(x, y, z)` is the plan point
//! `(x, −z, y)`, the mesh's own horizontal axes. A habitat yaw of 0 faces −z, north here, and
//! SoundSpaces' azimuth folder `(−yaw) mod 360` is then the heading clockwise from north,
//! [`crate::Heading::degrees`].

mod data;
mod dataset;
mod episode_file;
mod episodes;
mod graph_pickle;
mod pickle_scan;
mod points;
mod rirs;
mod scene;
mod summary;

pub(crate) use episodes::{EpisodeFile, yaw_quaternion};

pub use data::{LoadOptions, SoundSpacesData};
pub use dataset::{Dataset, Layout};
pub use episode_file::{read_episodes, write_episodes};
pub use episodes::{RawEpisode, RawGoal, RawInfo, read_episode_file, read_split_episodes};
pub use graph_pickle::{PickledGraph, read_graph_pickle};
pub use pickle_scan::{
    MAX_PICKLE_DEPTH, MAX_PICKLE_VALUES, PickleScanError, PickleShape, scan_pickle,
};
pub use points::{mesh_to_habitat, read_points};
pub use rirs::SoundSpacesRirs;
pub use scene::{
    DataScene, EdgeSource, habitat_to_plan, load_scene, plan_to_habitat, position_key,
};
pub use summary::{DatasetSummary, RirCheck, SceneSummary, SplitSummary};
