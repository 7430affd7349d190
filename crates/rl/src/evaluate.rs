//! Evaluation of a policy over an episode set, as SoundSpaces evaluates (actions sampled, not
//! argmax, by default), batched across environments.

use avn_core::seed::SplitMixRng;
use avn_env::{Environment, EpisodeMetrics, EpisodeSpec};
use avn_models::Policy;
use burn::prelude::*;
use rayon::prelude::*;

use crate::Result;
use crate::input::{PolicyAction, PolicyInput};
use crate::obs::ObsLayout;
use crate::policy_step::policy_step;
use crate::sample::{ActionChoice, sample_actions};

/// How to evaluate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EvalConfig {
    /// How actions are picked (SoundSpaces' default: drawn).
    pub actions: ActionChoice,
    /// Seed of the action draws.
    pub seed: u64,
}

impl Default for EvalConfig {
    fn default() -> Self {
        Self {
            actions: ActionChoice::Sample,
            seed: 0,
        }
    }
}

/// Runs `policy` (on a plain device) on `episodes[i]` through `envs[i]`, all environments in one
/// inference batch, and returns the metrics in the order of the lists (environment 0's
/// episodes first).
///
/// # Errors
/// Environment errors; observations that do not fit `layout`.
///
/// # Panics
/// If the two lists differ in length.
pub fn evaluate_policy<A, E>(
    policy: &A,
    layout: ObsLayout,
    envs: &mut [E],
    episodes: &[Vec<EpisodeSpec>],
    config: EvalConfig,
    device: &Device,
) -> Result<Vec<EpisodeMetrics>>
where
    A: Policy,
    E: Environment + Send,
    E::Observation: PolicyInput + Clone + Send,
    E::Action: PolicyAction + Send,
{
    assert_eq!(
        envs.len(),
        episodes.len(),
        "one episode list per environment"
    );
    let (h, n_actions) = (policy.hidden_size(), policy.n_actions());
    let mut rng = SplitMixRng::new(config.seed);
    // Per environment: the next episode's index, the current observation, the GRU state and
    // whether this is the episode's first step.
    let mut next: Vec<usize> = vec![0; envs.len()];
    let mut current: Vec<Option<E::Observation>> = vec![None; envs.len()];
    let mut hidden = vec![vec![0f32; h]; envs.len()];
    let mut results: Vec<Vec<EpisodeMetrics>> = vec![Vec::new(); envs.len()];
    let start = |i: usize, env: &mut E, next: &mut Vec<usize>| -> Result<Option<E::Observation>> {
        match episodes[i].get(next[i]) {
            Some(ep) => {
                next[i] += 1;
                Ok(Some(env.reset(ep)?))
            }
            None => Ok(None),
        }
    };
    for (i, env) in envs.iter_mut().enumerate() {
        current[i] = start(i, env, &mut next)?;
    }
    let mut first = vec![true; envs.len()];
    loop {
        let active: Vec<usize> = (0..envs.len()).filter(|&i| current[i].is_some()).collect();
        if active.is_empty() {
            break;
        }
        let batch =
            layout.host_batch(active.iter().map(|&i| current[i].as_ref().expect("active")))?;
        let masks: Vec<f32> = active
            .iter()
            .map(|&i| if first[i] { 0.0 } else { 1.0 })
            .collect();
        let h0: Vec<f32> = active
            .iter()
            .flat_map(|&i| hidden[i].iter().copied())
            .collect();
        let out = policy_step(policy, &layout, batch.all(), &h0, &masks, device)?;
        let actions = sample_actions(&out.log_probs, n_actions, config.actions, &mut rng);
        for (r, &i) in active.iter().enumerate() {
            hidden[i].copy_from_slice(&out.hidden[r * h..(r + 1) * h]);
            first[i] = false;
        }
        // Step the active environments in parallel; `active` lists them in order, so the
        // environments that have an observation pair up with the actions.
        let picked: Vec<(usize, &mut E, E::Action)> = envs
            .iter_mut()
            .enumerate()
            .filter(|(i, _)| current[*i].is_some())
            .zip(&actions)
            .map(|((i, env), &a)| Ok((i, env, E::Action::from_index(a)?)))
            .collect::<Result<_>>()?;
        let stepped: Vec<(usize, avn_env::Result<avn_env::Step<E::Observation>>)> = picked
            .into_par_iter()
            .map(|(i, env, a)| (i, env.step(&a)))
            .collect();
        for (i, s) in stepped {
            let s = s?;
            match s.metrics {
                Some(metrics) => {
                    results[i].push(metrics);
                    current[i] = start(i, &mut envs[i], &mut next)?;
                    first[i] = true;
                }
                None => current[i] = Some(s.observation),
            }
        }
    }
    Ok(results.into_iter().flatten().collect())
}
