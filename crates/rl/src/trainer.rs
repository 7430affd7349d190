//! The training loop over a [`VecEnv`]: rollouts with a non-autodiff copy of the model, actions
//! drawn on the host, then a PPO update.

use std::time::Instant;

use avn_core::seed::{SplitMixRng, derive};
use avn_env::{Resumable, VecEnv};
use avn_models::Policy;
use burn::prelude::*;

use crate::finite::ensure_finite;
use crate::input::{PolicyAction, PolicyInput};
use crate::obs::ObsLayout;
use crate::policy_step::{HostStep, policy_step};
use crate::ppo::{Ppo, UpdateStats};
use crate::ppo_config::PpoConfig;
use crate::rollout::Rollout;
use crate::sample::{ActionChoice, sample_actions};
use crate::window::{EpisodeWindow, WindowMeans};
use crate::{Error, Result};

/// The loop's settings.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrainerConfig {
    /// PPO.
    pub ppo: PpoConfig,
    /// Steps per environment per rollout (150).
    pub num_steps: usize,
    /// Updates of the whole run; the linear decays run over them (40 000 in SoundSpaces).
    pub num_updates: u64,
}

impl Default for TrainerConfig {
    fn default() -> Self {
        Self {
            ppo: PpoConfig::default(),
            num_steps: 150,
            num_updates: 40_000,
        }
    }
}

/// Seconds of one update's wall time, by part.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct UpdateSeconds {
    /// Stepping the environments (rendering observations included).
    pub env: f64,
    /// Rollout inference.
    pub infer: f64,
    /// PPO's epochs over the rollout.
    pub learn: f64,
}

impl UpdateSeconds {
    /// The three together.
    pub fn total(&self) -> f64 {
        self.env + self.infer + self.learn
    }
}

/// What one call of [`Trainer::update`] did.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct UpdateReport {
    /// The update's index (0-based).
    pub update: u64,
    /// Environment steps so far, all environments.
    pub frames: u64,
    /// PPO's statistics.
    pub stats: UpdateStats,
    /// Means over the last 50 training episodes (return, success, SPL, how they ended).
    pub window: Option<WindowMeans>,
    /// Training episodes ended so far.
    pub episodes: u64,
    /// Where the update's wall time went.
    pub seconds: UpdateSeconds,
    /// Environment steps of this update.
    pub steps: u64,
}

impl UpdateReport {
    /// Environment steps per second of wall time over this update (environments, inference
    /// and learning together).
    pub fn frames_per_second(&self) -> f64 {
        self.steps as f64 / self.seconds.total().max(1e-9)
    }
}

/// PPO on a vector of environments.
pub struct Trainer<A, E> {
    pub(crate) ppo: Ppo<A>,
    pub(crate) envs: VecEnv<E>,
    pub(crate) rollout: Rollout,
    pub(crate) layout: ObsLayout,
    pub(crate) config: TrainerConfig,
    pub(crate) rng: SplitMixRng,
    pub(crate) update: u64,
    pub(crate) frames: u64,
    pub(crate) window: EpisodeWindow,
    pub(crate) episode_return: Vec<f32>,
    pub(crate) infer_device: Device,
}

impl<A, E> std::fmt::Debug for Trainer<A, E> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Trainer")
            .field("update", &self.update)
            .field("frames", &self.frames)
            .finish_non_exhaustive()
    }
}

impl<A, E> Trainer<A, E>
where
    A: Policy + 'static,
    E: Resumable + Send,
    E::Observation: PolicyInput + Send,
    E::Action: PolicyAction + Sync,
    E::Snapshot: Send + Sync,
{
    /// A trainer whose learner is `ppo` (model on an autodiff device), stepping `envs`, with
    /// its own RNG (action draws, minibatch shuffles, auxiliary losses) from `seed`; rollout
    /// inference runs on `infer_device`, the plain device under the learner's autodiff one (the
    /// model is taken off autodiff with `Module::valid()`, which keeps its device). Resets the
    /// environments.
    ///
    /// # Errors
    /// Invalid settings; a layout whose extra views do not match what the auxiliary losses
    /// [need](avn_models::AuxiliaryLoss::needs); environment errors; observations that do not
    /// fit `layout` (e.g. no extra views from environments without a sampler).
    pub fn new(
        config: TrainerConfig,
        ppo: Ppo<A>,
        mut envs: VecEnv<E>,
        layout: ObsLayout,
        seed: u64,
        infer_device: Device,
    ) -> Result<Self> {
        config.ppo.validate(envs.len())?;
        ppo.check_shards(envs.len())?;
        if config.num_steps == 0 || config.num_updates == 0 {
            return Err(Error::InvalidConfig {
                name: "num_steps / num_updates",
                value: format!("{} / {}", config.num_steps, config.num_updates),
                reason: "must be positive",
            });
        }
        let needs = ppo.aux_needs();
        if needs.extra_views != layout.extra_views {
            return Err(Error::InvalidConfig {
                name: "layout.extra_views",
                value: layout.extra_views.to_string(),
                reason: if needs.extra_views {
                    "an auxiliary loss needs extra views (AFSO's positives): lay them out, and \
                     build the environments with a source sampler that renders them"
                } else {
                    "no auxiliary loss uses extra views: leave them out (rendering them costs a \
                     second audio render per step)"
                },
            });
        }
        let n = envs.len();
        check_rollout_memory(layout, config.num_steps, n, ppo.model.hidden_size())?;
        let mut rollout = Rollout::new(layout, config.num_steps, n, ppo.model.hidden_size());
        for (i, obs) in envs.reset()?.iter().enumerate() {
            rollout.insert_obs(0, i, obs, 0.0)?;
        }
        Ok(Self {
            ppo,
            envs,
            rollout,
            layout,
            config,
            rng: SplitMixRng::new(derive(seed, 0x7EA1)),
            update: 0,
            frames: 0,
            window: EpisodeWindow::new(50),
            episode_return: vec![0.0; n],
            infer_device,
        })
    }

    /// Updates done so far.
    pub fn updates_done(&self) -> u64 {
        self.update
    }

    /// Environment steps so far.
    pub fn frames(&self) -> u64 {
        self.frames
    }

    /// The settings.
    pub fn config(&self) -> &TrainerConfig {
        &self.config
    }

    /// The learner.
    pub fn ppo(&self) -> &Ppo<A> {
        &self.ppo
    }

    /// The observation layout.
    pub fn layout(&self) -> ObsLayout {
        self.layout
    }

    /// A copy of the model for inference (no autodiff).
    pub fn inference_model(&self) -> A {
        self.ppo.model.valid()
    }

    /// Collects one rollout and runs one PPO update.
    ///
    /// # Errors
    /// Environment errors; [`Error::Diverged`] when the policy's outputs, a loss, the gradient
    /// norm or a parameter is not finite (the trainer must then not be saved).
    pub fn update(&mut self) -> Result<UpdateReport> {
        let (steps, n) = (self.config.num_steps, self.envs.len());
        let model = self.ppo.model.valid();
        let dev = self.infer_device.clone();
        let h = model.hidden_size();
        let n_actions = model.n_actions();
        let mut hidden = self.rollout.hidden0.clone();
        let (mut t_env, mut t_infer) = (0.0, 0.0);
        for t in 0..steps {
            let clock = Instant::now();
            let HostStep {
                log_probs,
                values,
                hidden: h_next,
            } = self.infer(&model, t, &hidden, &dev)?;
            hidden = h_next;
            let actions =
                sample_actions(&log_probs, n_actions, ActionChoice::Sample, &mut self.rng);
            for (i, &a) in actions.iter().enumerate() {
                let k = t * n + i;
                let (lp, v) = (log_probs[i * n_actions + a], values[i]);
                ensure_finite(
                    self.update,
                    "the policy's log-probability of its action",
                    lp,
                )?;
                ensure_finite(self.update, "the value estimate", v)?;
                self.rollout.actions[k] = a as i64;
                self.rollout.log_probs[k] = lp;
                self.rollout.values[k] = v;
            }
            t_infer += clock.elapsed().as_secs_f64();
            let clock = Instant::now();
            let acts: Vec<E::Action> = actions
                .iter()
                .map(|&a| E::Action::from_index(a))
                .collect::<Result<_>>()?;
            let results = self.envs.step(&acts)?;
            for (i, s) in results.iter().enumerate() {
                self.rollout.rewards[t * n + i] = s.reward;
                self.episode_return[i] += s.reward;
                let done = s.terminated || s.truncated;
                if let Some(m) = &s.metrics {
                    self.window.push(self.episode_return[i], m);
                }
                if done {
                    self.episode_return[i] = 0.0;
                }
                self.rollout
                    .insert_obs(t + 1, i, &s.observation, if done { 0.0 } else { 1.0 })?;
            }
            t_env += clock.elapsed().as_secs_f64();
        }
        let clock = Instant::now();
        self.rollout.hidden_last.clone_from(&hidden);
        let bootstrap = self.infer(&model, steps, &hidden, &dev)?.values;
        t_infer += clock.elapsed().as_secs_f64();
        let clock = Instant::now();
        let stats = self.ppo.update(
            &self.rollout,
            &bootstrap,
            self.update,
            self.config.num_updates,
            &mut self.rng,
        )?;
        self.rollout.roll_over();
        let t_learn = clock.elapsed().as_secs_f64();
        debug_assert_eq!(hidden.len(), n * h);
        self.update += 1;
        self.frames += (steps * n) as u64;
        Ok(UpdateReport {
            update: self.update - 1,
            frames: self.frames,
            stats,
            window: self.window.means(),
            episodes: self.window.total(),
            seconds: UpdateSeconds {
                env: t_env,
                infer: t_infer,
                learn: t_learn,
            },
            steps: (steps * n) as u64,
        })
    }

    /// Rollout inference on slot `t` with the GRU states `hidden`.
    fn infer(&self, model: &A, t: usize, hidden: &[f32], dev: &Device) -> Result<HostStep> {
        let (rows, masks) = self.rollout.slot(t);
        policy_step(model, &self.layout, rows, hidden, masks, dev)
    }
}

/// Refuses a rollout whose storage (with the minibatch copies PPO makes of it, about twice the
/// rollout) would not fit the memory this process may use (the smallest of the machine's, the
/// cgroup's and `RLIMIT_AS`), before anything is allocated.
fn check_rollout_memory(layout: ObsLayout, steps: usize, n: usize, hidden: usize) -> Result<()> {
    let per_slot = layout.row_len() + 5;
    let bytes =
        (steps as u128 + 1) * n as u128 * per_slot as u128 * 4 * 2 + n as u128 * hidden as u128 * 8;
    let limit = avn_core::limits::usable_memory_bytes().map_or(u128::from(u64::MAX), u128::from);
    if bytes > limit {
        return Err(Error::InvalidConfig {
            name: "train.num_steps × train.n_envs",
            value: format!(
                "{steps} × {n} (about {:.1} GiB of rollout storage)",
                bytes as f64 / f64::from(1u32 << 30)
            ),
            reason: "does not fit the memory this process may use (the machine's, its cgroup's \
                     limit or ulimit -v); lower num_steps or n_envs",
        });
    }
    Ok(())
}
