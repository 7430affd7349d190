//! Episode sets in SoundSpaces' JSON schema (habitat `NavigationEpisode`), plain or gzipped.

use std::io::{Read, Write};
use std::path::Path;

use avn_core::Vec3;

use super::{EpisodeFile, RawEpisode, RawGoal, RawInfo, plan_to_habitat, yaw_quaternion};
use crate::scene::{NodeHandle, Scene};
use crate::task::EpisodeSpec;
use crate::{Error, Result};

/// Writes episodes as `{"episodes": [...]}` in SoundSpaces' schema; a path ending in `.gz` is
/// gzipped.
///
/// # Errors
/// [`Error::Io`] naming the file.
pub fn write_episodes(
    path: impl AsRef<Path>,
    scenes: &[Scene],
    episodes: &[EpisodeSpec],
) -> Result<()> {
    let path = path.as_ref();
    let find = |id: &str| scenes.iter().find(|s| s.id() == id);
    let mut out = Vec::with_capacity(episodes.len());
    for e in episodes {
        let scene = find(&e.scene_id).ok_or_else(|| Error::InvalidConfig {
            name: "scene_id",
            value: e.scene_id.clone(),
            reason: "no such scene among those given",
        })?;
        let g = scene.graph();
        out.push(RawEpisode {
            episode_id: e.episode_id.clone(),
            scene_id: e.scene_id.clone(),
            start_position: plan_to_habitat(g.node(e.start).position),
            start_rotation: yaw_quaternion(e.heading),
            goals: vec![RawGoal {
                position: plan_to_habitat(g.node(e.goal).position),
                radius: None,
            }],
            info: RawInfo {
                geodesic_distance: Some(e.geodesic_m),
                num_action: Some(e.num_action),
                sound: Some(e.sound.clone()),
            },
        });
    }
    let json =
        serde_json::to_vec(&EpisodeFile { episodes: out }).expect("episodes always serialise");
    let io = |source| Error::Io {
        path: path.into(),
        source,
    };
    let mut file = std::fs::File::create(path).map_err(io)?;
    if path.extension().is_some_and(|x| x == "gz") {
        let mut gz = flate2::write::GzEncoder::new(file, flate2::Compression::default());
        gz.write_all(&json).map_err(io)?;
        gz.finish().map_err(io)?;
    } else {
        file.write_all(&json).map_err(io)?;
    }
    Ok(())
}

/// Reads episodes written by [`write_episodes`] (or SoundSpaces-style files for these scenes):
/// positions are matched to graph nodes to 2 decimals, as SoundSpaces does; a `null`
/// `num_action` is computed.
///
/// # Errors
/// [`Error::Io`] and [`Error::SceneFile`] (malformed JSON, an unknown scene, a position off the
/// graph), each naming the file.
pub fn read_episodes(path: impl AsRef<Path>, scenes: &[Scene]) -> Result<Vec<EpisodeSpec>> {
    let path = path.as_ref();
    let io = |source| Error::Io {
        path: path.into(),
        source,
    };
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .map_err(io)?
        .read_to_end(&mut bytes)
        .map_err(io)?;
    if bytes.starts_with(&[0x1F, 0x8B]) {
        let mut plain = Vec::new();
        flate2::read::GzDecoder::new(&bytes[..])
            .read_to_end(&mut plain)
            .map_err(io)?;
        bytes = plain;
    }
    let bad = |reason: String| Error::SceneFile {
        path: path.into(),
        reason,
    };
    let file: EpisodeFile = serde_json::from_slice(&bytes).map_err(|e| bad(e.to_string()))?;
    file.episodes
        .into_iter()
        .map(|e| {
            let scene = scenes
                .iter()
                .find(|s| s.id() == e.scene_id)
                .ok_or_else(|| {
                    bad(format!(
                        "episode {}: unknown scene {:?}",
                        e.episode_id, e.scene_id
                    ))
                })?;
            let g = scene.graph();
            let node = |p: [f64; 3], what: &str| -> Result<NodeHandle> {
                let ours = Vec3::new(p[0], -p[2], 0.0);
                let n = g.node_at(ours).filter(|&n| {
                    let q = g.node(n).position;
                    (q.x - ours.x).abs() < 0.005 && (q.y - ours.y).abs() < 0.005
                });
                n.ok_or_else(|| {
                    bad(format!(
                        "episode {}: {what} {p:?} is not a node of {} (position misalignment)",
                        e.episode_id, e.scene_id
                    ))
                })
            };
            Ok(e.to_spec(scene, node, bad)?.0)
        })
        .collect()
}
