//! Checking an episode set (scenes, sounds, a count) before any work, with errors that name the
//! configuration key or flag at fault.

use avn_env::SceneSet;

use super::error::{Context, Result};
use super::world::{World, WorldData, check_episode_count};

/// The names a caller gave an episode set's scenes, sounds and episode count by (configuration
/// keys or command-line flags), so that an error names the one that is wrong.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SetKeys {
    /// The scene set's (or SoundSpaces split's) key.
    pub scenes: &'static str,
    /// The sound set's key.
    pub sounds: &'static str,
    /// The episode count's key.
    pub episodes: &'static str,
}

impl SetKeys {
    /// The training set of a run: `world.*`.
    pub const WORLD: Self = Self {
        scenes: "world.scenes",
        sounds: "world.sounds",
        episodes: "world.episodes_per_scene",
    };
    /// A run's validation set: `eval.val_*`.
    pub const VAL: Self = Self {
        scenes: "eval.val_scenes",
        sounds: "eval.val_sounds",
        episodes: "eval.val_episodes",
    };
    /// A run's test set: `eval.test_*`.
    pub const TEST: Self = Self {
        scenes: "eval.test_scenes",
        sounds: "eval.test_sounds",
        episodes: "eval.test_episodes",
    };
    /// An experiment's extra evaluation: `[[evaluations]]`'s keys.
    pub const EXPERIMENT: Self = Self {
        scenes: "evaluations.scenes",
        sounds: "evaluations.sounds",
        episodes: "evaluations.episodes",
    };
    /// The command-line flags of `avn eval` and its kin.
    pub const FLAGS: Self = Self {
        scenes: "--scenes",
        sounds: "--sounds",
        episodes: "--episodes",
    };
}

impl World {
    /// Checks that `scenes` and `sounds` name sets of this world and, on the embedded world,
    /// that `episodes` is within [`MAX_EPISODES`](super::MAX_EPISODES), each error naming its
    /// key from `keys`.
    ///
    /// Embedded: the scene set is parsed and the sound set built (a `dir:` set's files are read
    /// and checked). SoundSpaces: the split's first episode is read; `sounds` is not used (the
    /// episode files name the sounds) and the count is bounded by the files (`usize::MAX`: all).
    ///
    /// # Errors
    /// An unknown scene set, split or sound set; unreadable sound or data files; too many
    /// episodes.
    pub fn check_set(
        &self,
        keys: SetKeys,
        scenes: &str,
        sounds: &str,
        episodes: usize,
    ) -> Result<()> {
        match &self.data {
            WorldData::Embedded => {
                check_episode_count(keys.episodes, episodes)?;
                scenes
                    .parse::<SceneSet>()
                    .context_with(|| format!("{} = {scenes:?}", keys.scenes))?;
                avn_env::sound_set_by_name(sounds, self.preset.params().sample_rate)
                    .context_with(|| format!("{} = {sounds:?}", keys.sounds))?;
            }
            WorldData::SoundSpaces(_) => {
                self.split_episodes(scenes, Some(1))
                    .context_with(|| format!("{} = {scenes:?}", keys.scenes))?;
            }
        }
        Ok(())
    }
}
