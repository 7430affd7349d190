//! Episode files: `{split}.json.gz` and `content/{scene}.json.gz`, habitat `NavigationEpisode`s.

use std::io::Read;
use std::path::{Path, PathBuf};

use super::dataset::{Layout, list_dir};
use crate::scene::{Heading, NodeHandle, Scene};
use crate::task::EpisodeSpec;
use crate::{Error, Result};

/// One episode as stored (`docs/reference/soundspaces.md` §1.4), the schema avn also writes its own
/// episode sets in ([`crate::soundspaces::write_episodes`]); fields avn does not use
/// (`shortest_paths`, `start_room`) are ignored.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RawEpisode {
    /// The episode's id (a string in the data; numbers are accepted and printed).
    #[serde(deserialize_with = "id_string")]
    pub episode_id: String,
    /// The scene path, e.g. `17DRP5sb8fy/17DRP5sb8fy.glb` or `office_1/habitat/mesh_semantic.ply`.
    pub scene_id: String,
    /// The start, habitat coordinates (a graph point).
    pub start_position: [f64; 3],
    /// The start rotation, a quaternion `[x, y, z, w]` (a pure yaw).
    pub start_rotation: [f64; 4],
    /// The goals; only the first is used: the source's position.
    pub goals: Vec<RawGoal>,
    /// `geodesic_distance`, `num_action`, `sound`.
    pub info: RawInfo,
}

/// A goal of a [`RawEpisode`].
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RawGoal {
    /// Habitat coordinates.
    pub position: [f64; 3],
    /// Habitat's success radius (unused: success is standing on the goal node).
    #[serde(default)]
    pub radius: Option<f64>,
}

/// The `info` of a [`RawEpisode`].
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RawInfo {
    /// Start–goal geodesic, metres (d₀ of the reward and of SPL).
    #[serde(default)]
    pub geodesic_distance: Option<f64>,
    /// The fewest actions; may be null in the wild (then computed).
    #[serde(default)]
    pub num_action: Option<u32>,
    /// The sound's name (`sounds/1s_all/{sound}.wav`).
    #[serde(default)]
    pub sound: Option<String>,
}

impl RawEpisode {
    /// The scene's name: the first component of `scene_id` (after a leading
    /// `…/scene_datasets/{dataset}/`, if the path has one), SoundSpaces' `current_scene_name`.
    pub fn scene_name(&self) -> &str {
        let rel = match self.scene_id.find("scene_datasets/") {
            Some(i) => {
                let rest = &self.scene_id[i + "scene_datasets/".len()..];
                rest.split_once('/').map_or(rest, |(_, r)| r)
            }
            None => self.scene_id.as_str(),
        };
        match rel.split_once('/') {
            Some((first, _)) => first,
            None => rel.rsplit_once('.').map_or(rel, |(stem, _)| stem),
        }
    }
}

impl RawEpisode {
    /// This episode as an [`EpisodeSpec`] on `scene`, with `node(position, field)` finding the
    /// node of its start and goal (each reader matches positions its own way), and whether
    /// `num_action` was null (then computed by breadth-first search over (node, heading)). A
    /// missing `geodesic_distance` is the graph's.
    ///
    /// # Errors
    /// `bad(reason)` for no goal, a rotation off the four headings or no `info.sound`; the
    /// errors of `node`.
    pub(crate) fn to_spec(
        &self,
        scene: &Scene,
        mut node: impl FnMut([f64; 3], &str) -> Result<NodeHandle>,
        bad: impl Fn(String) -> Error,
    ) -> Result<(EpisodeSpec, bool)> {
        let what = |field: &str| format!("episode {:?}'s {field}", self.episode_id);
        let start = node(self.start_position, "start_position")?;
        let goal_pos = self
            .goals
            .first()
            .ok_or_else(|| bad(format!("episode {:?} has no goal", self.episode_id)))?
            .position;
        let goal = node(goal_pos, "goal")?;
        let heading = yaw_heading(self.start_rotation)
            .map_err(|r| bad(format!("{}: {r}", what("start_rotation"))))?;
        let sound = self.info.sound.clone().ok_or_else(|| {
            bad(format!(
                "{} is missing (AV-NAV needs info.sound)",
                what("info.sound")
            ))
        })?;
        // A sound is a file of ROOT/sounds/1s_all: a plain name, so that an episode file cannot
        // have a file outside the dataset read (`/abs/path`, `../../..`), and a name that can
        // make part of a file name (the videos of `avn eval --videos`).
        let plain = !sound.is_empty()
            && sound != "."
            && sound != ".."
            && !sound.contains(['/', '\\', '\0'])
            && !sound.contains(':');
        if !plain {
            return Err(bad(format!(
                "{} = {sound:?}: must be a file name in sounds/1s_all (no folder, no \"..\", \
                 not absolute)",
                what("info.sound")
            )));
        }
        let g = scene.graph();
        let geodesic_m = match self.info.geodesic_distance {
            Some(d) if d.is_finite() && d >= 0.0 => d,
            Some(d) => {
                return Err(bad(format!(
                    "{} = {d}: a distance must be finite and non-negative",
                    what("geodesic_distance")
                )));
            }
            None => g.geodesic_m(start, goal),
        };
        let (num_action, was_null) = match self.info.num_action {
            Some(0) => {
                return Err(bad(format!(
                    "{} = 0: an episode needs at least one action (STOP)",
                    what("num_action")
                )));
            }
            Some(n) => (n, false),
            None => (g.num_actions(start, heading, goal), true),
        };
        Ok((
            EpisodeSpec {
                episode_id: self.episode_id.clone(),
                scene_id: scene.id().to_owned(),
                start,
                heading,
                goal,
                sound,
                geodesic_m,
                num_action,
            },
            was_null,
        ))
    }
}

fn id_string<'de, D: serde::Deserializer<'de>>(d: D) -> Result<String, D::Error> {
    let v = <serde_json::Value as serde::Deserialize>::deserialize(d)?;
    Ok(match v {
        serde_json::Value::String(s) => s,
        other => other.to_string(),
    })
}

/// An episode file: `{"episodes": [...]}` (other keys, e.g. `content_scenes_path`, ignored).
#[derive(serde::Serialize, serde::Deserialize)]
pub(crate) struct EpisodeFile {
    pub(crate) episodes: Vec<RawEpisode>,
}

/// The heading of a pure-yaw quaternion `[x, y, z, w]`: yaw θ = 2·atan2(y, w) counter-clockwise
/// about habitat's up axis, 0 facing −z (north here); heading = (−θ) mod 360, SoundSpaces'
/// azimuth.
///
/// # Errors
/// A message when the rotation is not a yaw near a multiple of 90° (within 1°).
fn yaw_heading(q: [f64; 4]) -> std::result::Result<Heading, String> {
    let [x, y, z, w] = q;
    let norm = (x * x + y * y + z * z + w * w).sqrt();
    if !(norm > 0.5 && norm < 1.5) || x.abs() > 1e-3 * norm || z.abs() > 1e-3 * norm {
        return Err(format!("{q:?} is not a unit quaternion of a pure yaw"));
    }
    let yaw = 2.0 * y.atan2(w);
    let deg = (-yaw.to_degrees()).rem_euclid(360.0);
    let nearest = (deg / 90.0).round() * 90.0;
    if (deg - nearest).abs() > 1.0 {
        return Err(format!(
            "{q:?} turns {deg:.1}°, not a multiple of 90° (the grid has four headings)"
        ));
    }
    Ok(Heading::from_degrees(deg))
}

/// The inverse of [`yaw_heading`]: habitat's quaternion `[x, y, z, w]` of a heading.
pub(crate) fn yaw_quaternion(heading: Heading) -> [f64; 4] {
    let angle = (-heading.degrees()).to_radians();
    [0.0, (angle / 2.0).sin(), 0.0, (angle / 2.0).cos()]
}

/// The most an episode file may inflate to: 128 MiB, far above SoundSpaces' own files (one
/// scene's episodes each), so that a small gzip bomb is refused instead of filling memory.
pub(crate) const MAX_EPISODE_FILE_BYTES: u64 = 128 << 20;

/// Reads one gzipped episode file.
///
/// # Errors
/// [`Error::Io`] when it cannot be opened, [`Error::DataFile`] naming it when it is not gzip
/// or not an episode list.
pub fn read_episode_file(path: &Path) -> Result<Vec<RawEpisode>> {
    let file = std::fs::File::open(path).map_err(|source| Error::Io {
        path: path.into(),
        source,
    })?;
    let mut text = String::new();
    // Bounded: a small gzip of whitespace can inflate to gigabytes.
    flate2::read::GzDecoder::new(std::io::BufReader::new(file))
        .take(MAX_EPISODE_FILE_BYTES + 1)
        .read_to_string(&mut text)
        .map_err(|e| Error::DataFile {
            path: path.into(),
            reason: format!("not a readable gzip file of JSON text ({e})"),
        })?;
    if text.len() as u64 > MAX_EPISODE_FILE_BYTES {
        return Err(Error::DataFile {
            path: path.into(),
            reason: format!(
                "inflates to more than {} MiB (the limit for one episode file)",
                MAX_EPISODE_FILE_BYTES >> 20
            ),
        });
    }
    let parsed: EpisodeFile = serde_json::from_str(&text).map_err(|e| Error::DataFile {
        path: path.into(),
        reason: format!("not an episode list ({e})"),
    })?;
    Ok(parsed.episodes)
}

/// Every episode of `split`, with the file each came from: the split file's own episodes, then
/// each `content/*.json.gz` in name order (SoundSpaces with `CONTENT_SCENES: ["*"]`).
///
/// # Errors
/// [`Error::Io`] for a missing split file; errors of [`read_episode_file`].
pub fn read_split_episodes(layout: &Layout, split: &str) -> Result<Vec<(PathBuf, RawEpisode)>> {
    let split_file = layout.split_file(split);
    let mut out: Vec<(PathBuf, RawEpisode)> = read_episode_file(&split_file)?
        .into_iter()
        .map(|e| (split_file.clone(), e))
        .collect();
    let content = layout.content_dir(split);
    if content.is_dir() {
        let mut names: Vec<String> = list_dir(&content)?
            .into_iter()
            .filter(|n| n.ends_with(".json.gz"))
            .collect();
        names.sort();
        for n in names {
            let path = content.join(n);
            out.extend(
                read_episode_file(&path)?
                    .into_iter()
                    .map(|e| (path.clone(), e)),
            );
        }
    }
    Ok(out)
}
