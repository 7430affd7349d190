//! The environments of a run: the training set (scenes split across parallel environments,
//! with the augmentation's source sampler) and the evaluation sets.

use std::sync::Arc;

use avn_acoustics::SourceSampler;
use avn_acoustics::sources::SoundSet;
use avn_augment::{AfsoSampler, AfsoSamplerConfig};
use avn_core::seed::derive_named;
use avn_env::{EpisodeIter, EpisodeSpec, MultiSceneEnv, SamplerHooks, Scene, SceneSet, VecEnv};
use avn_models::AuxNeeds;

use super::agents::{RunAgent, agent_scene_env};
use super::config::RunConfig;
use super::error::{Context, Result, invalid};
use super::record::EpisodeId;
use super::sets::SetKeys;
use super::world::{SceneEpisodes, World, WorldData, check_episode_count};

/// Evaluation environments (one per scene) and each one's episodes.
pub type EvalEnvs<E> = (Vec<E>, Vec<Vec<EpisodeSpec>>);

/// The source sampler of `cfg`'s augmentation over the training `sounds` (AFSO's positives and
/// the episode-sound swap).
///
/// # Errors
/// A reversal probability outside `[0, 1]`, an α that is negative or not finite.
pub fn source_sampler(cfg: &RunConfig, sounds: SoundSet) -> Result<AfsoSampler> {
    let a = cfg.augment;
    if !(a.mixup_alpha.is_finite() && a.mixup_alpha >= 0.0) {
        return Err(invalid(
            "augment.mixup_alpha",
            a.mixup_alpha,
            "must be finite and positive (or 0 to turn mix-up off)",
        ));
    }
    AfsoSamplerConfig {
        reverse_p: a.reverse_p,
        mixup_alpha: (a.mixup_alpha > 0.0).then_some(a.mixup_alpha),
    }
    .build(sounds)
    .context_with(|| {
        format!(
            "augment.reverse_p = {}, augment.mixup_alpha = {}",
            a.reverse_p, a.mixup_alpha
        )
    })
}

/// The training environments of agent `A`: the scene set split across `n_envs` environments
/// (environment `i` gets scenes `i, i + n, …`, as habitat splits scenes across processes), each
/// cycling through its scenes' episodes in a seeded shuffled order. The environments have a
/// source sampler when the auxiliary losses need extra views (`needs`, which it then renders)
/// or `augment.episode_sound` swaps each episode's sound.
///
/// # Errors
/// `train.n_envs` of 0 or above the scene count; unknown scenes or sounds; invalid
/// augmentation settings; environment errors.
pub fn training_envs<A: RunAgent>(
    cfg: &RunConfig,
    world: &World,
    needs: AuxNeeds,
) -> Result<VecEnv<MultiSceneEnv<A::SceneEnv>>> {
    let n = cfg.train.n_envs;
    if n == 0 {
        return Err(invalid("train.n_envs", 0, "must be at least 1"));
    }
    let seed = cfg.train.seed;
    let w = &cfg.world;
    world.check_set(SetKeys::WORLD, &w.scenes, &w.sounds, w.episodes_per_scene)?;
    let (scenes, sounds) = world.scene_episodes(
        &w.scenes,
        &w.sounds,
        w.episodes_per_scene,
        None,
        seed,
        "train",
    )?;
    if scenes.len() < n {
        return Err(invalid(
            "train.n_envs",
            n,
            format!(
                "exceeds the {} scenes of world.scenes = {:?}",
                scenes.len(),
                cfg.world.scenes
            ),
        ));
    }
    let hooks = SamplerHooks {
        extra_view: needs.extra_views,
        swap_sound_at_reset: cfg.augment.episode_sound,
    };
    let sampler: Option<Arc<dyn SourceSampler>> = if hooks.extra_view || hooks.swap_sound_at_reset {
        Some(Arc::new(source_sampler(cfg, sounds.clone())?))
    } else {
        None
    };
    let mut groups: Vec<SceneEpisodes> = (0..n).map(|_| Vec::new()).collect();
    for (k, s) in scenes.into_iter().enumerate() {
        groups[k % n].push(s);
    }
    let mut envs = Vec::with_capacity(n);
    let mut iters = Vec::with_capacity(n);
    for (i, group) in groups.into_iter().enumerate() {
        let eps: Vec<EpisodeSpec> = group.iter().flat_map(|(_, e)| e.iter().cloned()).collect();
        iters.push(EpisodeIter::new(
            eps,
            avn_core::seed::derive(seed, 1000 + i as u64),
        )?);
        let per_scene = group
            .into_iter()
            .map(|(s, _)| {
                let env_seed = derive_named(seed, &format!("env-{i}-{}", s.id()));
                agent_scene_env::<A>(
                    cfg,
                    world,
                    Arc::new(s),
                    sounds.clone(),
                    sampler.as_ref().map(|sp| (Arc::clone(sp), hooks)),
                    env_seed,
                )
            })
            .collect::<Result<Vec<_>>>()?;
        envs.push(MultiSceneEnv::new(per_scene)?);
    }
    Ok(VecEnv::new(envs, iters)?)
}

/// An evaluation set: embedded, `n_episodes` spread evenly over the scene set's scenes (the
/// first scenes get `⌈n / scenes⌉` each until `n` are drawn), sounds from `sounds`, seeded by
/// `seed`; SoundSpaces, the first `n_episodes` of the split `scene_set` (see
/// [`World::scene_episodes`]). Every agent, learned or not, is evaluated on these same episodes.
///
/// # Errors
/// An unknown scene set, split or sound set, or `n_episodes = 0`.
pub fn eval_episodes(
    world: &World,
    scene_set: &str,
    sounds: &str,
    n_episodes: usize,
    seed: u64,
) -> Result<(Vec<Scene>, Vec<Vec<EpisodeSpec>>, SoundSet)> {
    if n_episodes == 0 {
        return Err(invalid(
            "episodes",
            0,
            "an evaluation needs at least one episode",
        ));
    }
    let per_scene = match &world.data {
        WorldData::Embedded => {
            // Checked before dividing, so that an error names the count asked for.
            check_episode_count("episodes", n_episodes)?;
            n_episodes.div_ceil(scene_set.parse::<SceneSet>()?.seeds().count())
        }
        // The files bound it; `usize::MAX` asks for all of them.
        WorldData::SoundSpaces(_) => 0,
    };
    let (pairs, sound_set) =
        world.scene_episodes(scene_set, sounds, per_scene, Some(n_episodes), seed, "eval")?;
    let (scenes, lists) = pairs.into_iter().unzip();
    Ok((scenes, lists, sound_set))
}

/// An episode with the scene it happens in.
pub type SceneEpisode = (std::sync::Arc<Scene>, EpisodeSpec);

/// The ids of [`eval_episodes`]' episodes, in the order an evaluation reports their metrics
/// (the first scene's episodes first): what a record names its episode set by.
///
/// # Errors
/// As [`eval_episodes`].
pub fn eval_episode_ids(
    world: &World,
    scene_set: &str,
    sounds: &str,
    n_episodes: usize,
    seed: u64,
) -> Result<Vec<EpisodeId>> {
    let (_, lists, _) = eval_episodes(world, scene_set, sounds, n_episodes, seed)?;
    Ok(lists.iter().flatten().map(EpisodeId::of).collect())
}

/// The first `k` episodes of [`eval_episodes`]' set of `n_episodes` (in its order: scene by
/// scene), each with its scene; for recording a few episodes of an evaluation.
///
/// # Errors
/// As [`eval_episodes`].
pub fn first_eval_episodes(
    world: &World,
    scene_set: &str,
    sounds: &str,
    n_episodes: usize,
    seed: u64,
    k: usize,
) -> Result<(Vec<SceneEpisode>, SoundSet)> {
    let (scenes, lists, sound_set) = eval_episodes(world, scene_set, sounds, n_episodes, seed)?;
    let picked = scenes
        .into_iter()
        .zip(lists)
        .flat_map(|(scene, eps)| {
            let scene = std::sync::Arc::new(scene);
            eps.into_iter()
                .map(move |e| (std::sync::Arc::clone(&scene), e))
        })
        .take(k)
        .collect();
    Ok((picked, sound_set))
}

/// Agent `A`'s evaluation environments (one per scene) for [`eval_episodes`]' set, with the
/// episodes; no sampler (evaluation never augments).
///
/// # Errors
/// As [`eval_episodes`]; environment errors.
pub fn eval_envs<A: RunAgent>(
    cfg: &RunConfig,
    world: &World,
    scene_set: &str,
    sounds: &str,
    n_episodes: usize,
    seed: u64,
) -> Result<EvalEnvs<A::SceneEnv>> {
    let (scenes, lists, sound_set) = eval_episodes(world, scene_set, sounds, n_episodes, seed)?;
    let envs = scenes
        .into_iter()
        .map(|s| agent_scene_env::<A>(cfg, world, Arc::new(s), sound_set.clone(), None, seed))
        .collect::<Result<Vec<_>>>()?;
    Ok((envs, lists))
}
