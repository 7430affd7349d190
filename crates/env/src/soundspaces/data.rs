//! One split of a SoundSpaces dataset, loaded: scenes, episodes, sounds, impulse responses.

use std::collections::{BTreeSet, HashMap};
use std::path::Path;
use std::sync::Arc;

use avn_acoustics::SoundSet;
use avn_acoustics::sources::SoundBank;

use super::dataset::Layout;
use super::episodes::{RawEpisode, read_split_episodes};
use super::rirs::SoundSpacesRirs;
use super::scene::{DataScene, EdgeSource, load_scene};
use crate::scene::Scene;
use crate::task::EpisodeSpec;
use crate::{Error, Result};

/// How [`SoundSpacesData::load`] reads a split.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LoadOptions {
    /// Where the scenes' edges come from (`graph.pkl` by default).
    pub edges: EdgeSource,
    /// Keep only the first this many episodes (in file order); all by default.
    pub max_episodes: Option<usize>,
}

/// A split of a SoundSpaces dataset, ready for [`crate::AudioGoalEnv`]s.
#[derive(Debug)]
pub struct SoundSpacesData {
    /// Where it was read from.
    pub layout: Layout,
    /// The split's name, e.g. `test_telephone`.
    pub split: String,
    /// The scenes the episodes use, by name.
    pub scenes: Vec<DataScene>,
    /// The episodes, in file order (the split file's, then each content file's).
    pub episodes: Vec<EpisodeSpec>,
    /// How many episodes had `num_action` null (computed here).
    pub computed_num_action: usize,
    /// The sounds the episodes name, read from `sounds/1s_all` and resampled to the RIR rate.
    pub sounds: SoundSet,
    /// The impulse responses, shared by every environment on this data.
    pub rirs: Arc<SoundSpacesRirs>,
}

impl SoundSpacesData {
    /// Reads `split`: its episode files, the scenes they name, and the sounds they play.
    ///
    /// # Errors
    /// [`Error::Io`] / [`Error::DataFile`] naming the file for anything missing or malformed;
    /// [`Error::InvalidConfig`] for a split without episodes or `max_episodes = 0`.
    pub fn load(layout: &Layout, split: &str, options: &LoadOptions) -> Result<Self> {
        let mut raw = read_split_episodes(layout, split)?;
        if let Some(n) = options.max_episodes {
            if n == 0 {
                return Err(Error::InvalidConfig {
                    name: "max_episodes",
                    value: "0".into(),
                    reason: "must be at least 1",
                });
            }
            raw.truncate(n);
        }
        if raw.is_empty() {
            return Err(Error::InvalidConfig {
                name: "split",
                value: split.into(),
                reason: "has no episodes (neither its split file nor content/ lists any)",
            });
        }
        let mut scenes: Vec<DataScene> = Vec::new();
        let mut index: HashMap<String, usize> = HashMap::new();
        let mut episodes = Vec::with_capacity(raw.len());
        let mut computed = 0;
        let mut sound_names = BTreeSet::new();
        for (file, e) in &raw {
            let name = e.scene_name();
            let k = match index.get(name) {
                Some(&k) => k,
                None => {
                    scenes.push(load_scene(layout, name, options.edges)?);
                    index.insert(name.to_owned(), scenes.len() - 1);
                    scenes.len() - 1
                }
            };
            let (spec, was_null) = episode_spec(file, e, &scenes[k])?;
            computed += usize::from(was_null);
            sound_names.insert(spec.sound.clone());
            episodes.push(spec);
        }
        let names: Vec<String> = sound_names.into_iter().collect();
        let sounds =
            SoundBank.load_names(layout.sounds_dir(), &names, layout.dataset().sample_rate())?;
        Ok(Self {
            layout: layout.clone(),
            split: split.into(),
            scenes,
            episodes,
            computed_num_action: computed,
            sounds,
            rirs: Arc::new(SoundSpacesRirs::new(layout.clone())),
        })
    }

    /// Each scene with its episodes, in scene order.
    pub fn episodes_by_scene(&self) -> Vec<(Arc<Scene>, Vec<EpisodeSpec>)> {
        self.scenes
            .iter()
            .map(|s| {
                let id = s.scene.id();
                let mine = self
                    .episodes
                    .iter()
                    .filter(|e| e.scene_id == id)
                    .cloned()
                    .collect();
                (Arc::clone(&s.scene), mine)
            })
            .collect()
    }
}

/// One stored episode as an [`EpisodeSpec`] on its scene, its positions matched by
/// SoundSpaces' key; also whether `num_action` was null.
fn episode_spec(file: &Path, e: &RawEpisode, scene: &DataScene) -> Result<(EpisodeSpec, bool)> {
    let bad = |reason: String| Error::DataFile {
        path: file.into(),
        reason,
    };
    let node = |p: [f64; 3], field: &str| {
        scene.node_at_habitat(p, file, &format!("episode {:?}'s {field}", e.episode_id))
    };
    let (spec, was_null) = e.to_spec(&scene.scene, node, bad)?;
    let g = scene.scene.graph();
    if g.hops_from(spec.start)[spec.goal.index()] == u32::MAX {
        return Err(bad(format!(
            "episode {:?}: its goal cannot be reached from its start on scene {:?}'s graph",
            e.episode_id,
            scene.scene.id()
        )));
    }
    Ok((spec, was_null))
}
