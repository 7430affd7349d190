//! Evaluation of a policy over an episode set, as SoundSpaces evaluates (actions sampled, not
//! argmax, by default), batched across environments.

use avn_core::seed::SplitMixRng;
use avn_env::{Action, Environment, EpisodeMetrics, EpisodeSpec, Observation};
use avn_models::Policy;
use burn::prelude::*;
use burn::tensor::activation::log_softmax;
use rayon::prelude::*;

use crate::Result;
use crate::obs::{ObsLayout, ObsSlots};
use crate::sample::sample_actions;

/// How to evaluate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EvalConfig {
    /// Draw actions from the policy (SoundSpaces' default) rather than taking the argmax.
    pub sample: bool,
    /// Seed of the action draws.
    pub seed: u64,
}

impl Default for EvalConfig {
    fn default() -> Self {
        Self {
            sample: true,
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
    E: Environment<Observation = Observation, Action = Action> + Send,
{
    assert_eq!(
        envs.len(),
        episodes.len(),
        "one episode list per environment"
    );
    let layout = ObsLayout {
        extra_views: false,
        ..layout
    };
    let (h, n_actions) = (policy.hidden_size(), policy.n_actions());
    let (sl, vl) = (layout.spec_len(), layout.visual_len());
    let pl = if layout.pointgoal { 2 } else { 0 };
    let mut rng = SplitMixRng::new(config.seed);
    // Per environment: the next episode's index, the current observation, the GRU state and
    // whether this is the episode's first step.
    let mut next: Vec<usize> = vec![0; envs.len()];
    let mut current: Vec<Option<Observation>> = vec![None; envs.len()];
    let mut hidden = vec![vec![0f32; h]; envs.len()];
    let mut results: Vec<Vec<EpisodeMetrics>> = vec![Vec::new(); envs.len()];
    let start = |i: usize, env: &mut E, next: &mut Vec<usize>| -> Result<Option<Observation>> {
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
        let m = active.len();
        let (mut spec, mut visual, mut pg) =
            (vec![0f32; m * sl], vec![0f32; m * vl], vec![0f32; m * pl]);
        let mut masks = Vec::with_capacity(m);
        let mut h0 = Vec::with_capacity(m * h);
        for (r, &i) in active.iter().enumerate() {
            let obs = current[i].as_ref().expect("active");
            layout.write(
                obs,
                ObsSlots {
                    spec: &mut spec[r * sl..(r + 1) * sl],
                    visual: &mut visual[r * vl..(r + 1) * vl],
                    pointgoal: &mut pg[r * pl..(r + 1) * pl],
                    extra: &mut [],
                },
            )?;
            masks.push(if first[i] { 0.0 } else { 1.0 });
            h0.extend_from_slice(&hidden[i]);
        }
        let out = policy.forward(
            layout.batch(&spec, &visual, &pg, m, device),
            Tensor::from_data(TensorData::new(h0, [m, h]), device),
            Tensor::from_data(TensorData::new(masks, [m, 1]), device),
            m,
        );
        let lp: Vec<f32> = log_softmax(out.logits, 1)
            .into_data()
            .try_to_vec::<f32>()
            .expect("the model computes in f32");
        let hs: Vec<f32> = out
            .hidden
            .into_data()
            .try_to_vec::<f32>()
            .expect("the model computes in f32");
        let actions = sample_actions(&lp, n_actions, !config.sample, &mut rng);
        for (r, &i) in active.iter().enumerate() {
            hidden[i].copy_from_slice(&hs[r * h..(r + 1) * h]);
            first[i] = false;
        }
        // Step the active environments in parallel; each result lands in its own slot.
        let mut picked: Vec<(usize, &mut E, Action)> = Vec::with_capacity(m);
        let mut it = active.iter().zip(&actions).peekable();
        for (i, env) in envs.iter_mut().enumerate() {
            if let Some(&(&j, &a)) = it.peek()
                && j == i
            {
                picked.push((i, env, Action::from_index(a)?));
                it.next();
            }
        }
        let stepped: Vec<(usize, avn_env::Result<avn_env::Step<Observation>>)> = picked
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
