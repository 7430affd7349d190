//! The seams between models and the trainer: [`Policy`] (acting and evaluating actions),
//! [`AudioEmbedder`] (audio features of a spectrogram batch) and [`AuxiliaryLoss`] (a weighted
//! extra loss term PPO adds; AFSO is one).

use burn::prelude::*;
use rand_core::Rng;

/// A batch of observations as tensors, `batch = steps · n_envs` rows in time-major order: every
/// input some network reads, each present when the observation layout holds it. A network
/// takes what it reads with [`Policy::take_inputs`], which refuses a batch that lacks any of
/// it, so its [`Policy::forward`] gets a value holding exactly its inputs.
///
/// # Shapes
/// - `visual`: `[batch, channels, size, size]` (depth in `[0, 1]`, RGB in `[0, 1]`, RGB
///   channels first), or `None` for a blind agent;
/// - `spectrogram`: `[batch, 2, freq, time]`;
/// - `pointgoal`: `[batch, 2]` (`[ρ, −φ]`), or `None`;
/// - `maps`: AV-WaN's inputs, or `None`.
#[derive(Clone, Debug)]
pub struct ObsBatch {
    /// The image channels.
    pub visual: Option<Tensor<4>>,
    /// The binaural spectrogram.
    pub spectrogram: Tensor<4>,
    /// The point goal, for point-goal ablations.
    pub pointgoal: Option<Tensor<2>>,
    /// AV-WaN's maps and action mask.
    pub maps: Option<MapBatch>,
}

/// AV-WaN's map inputs for a batch.
///
/// # Shapes
/// `geometric` `[batch, 2, g, g]` (obstacle, explored), `acoustic` `[batch, 1, a, a]`,
/// `action_mask` `[batch, n_actions]` (1 allowed, 0 masked).
#[derive(Clone, Debug)]
pub struct MapBatch {
    /// The egocentric geometric crops.
    pub geometric: Tensor<4>,
    /// The egocentric acoustic crops.
    pub acoustic: Tensor<4>,
    /// Which actions are allowed.
    pub action_mask: Tensor<2>,
}

/// What an actor-critic computes for a batch.
///
/// # Shapes
/// `logits` `[batch, n_actions]`, `values` `[batch, 1]`, `hidden` `[n_envs, hidden]` (the state
/// after the last step), `audio_features` `[batch, d_audio]`.
#[derive(Clone, Debug)]
pub struct AgentOutput {
    /// Unnormalised action log-probabilities.
    pub logits: Tensor<2>,
    /// State values.
    pub values: Tensor<2>,
    /// The recurrent state after the batch's last step.
    pub hidden: Tensor<2>,
    /// The audio encoder's output for every row (what [`AuxiliaryLoss`]es see).
    pub audio_features: Tensor<2>,
}

/// The log-probabilities of taken actions, the entropies and the values, for PPO.
///
/// # Shapes
/// All `[batch, 1]` except `audio_features` `[batch, d_audio]`.
#[derive(Clone, Debug)]
pub struct ActionEvaluation {
    /// `log π(a|s)` of the given actions.
    pub log_probs: Tensor<2>,
    /// The policy's entropy per row.
    pub entropy: Tensor<2>,
    /// State values.
    pub values: Tensor<2>,
    /// The audio features of this forward pass.
    pub audio_features: Tensor<2>,
}

/// A recurrent actor-critic over discrete actions.
pub trait Policy: Module {
    /// What the network reads of a batch, each input it needs present by construction: only
    /// [`Policy::take_inputs`] makes one.
    type Inputs: Clone + Send + std::fmt::Debug;

    /// Takes the inputs this network reads out of `batch` (and drops the rest).
    ///
    /// # Errors
    /// [`crate::Error::Inputs`] when `batch` lacks an input the network reads, or holds images
    /// or a point goal that it has no use for (a layout built for another network).
    fn take_inputs(&self, batch: ObsBatch) -> crate::Result<Self::Inputs>;

    /// Runs `batch / n_envs` steps of `n_envs` environments.
    ///
    /// # Shapes
    /// `hidden` `[n_envs, hidden]` (the state before the first step), `masks` `[batch, 1]`
    /// (0 where a step starts an episode).
    fn forward(
        &self,
        obs: Self::Inputs,
        hidden: Tensor<2>,
        masks: Tensor<2>,
        n_envs: usize,
    ) -> AgentOutput;

    /// The recurrent state's width.
    fn hidden_size(&self) -> usize;

    /// The number of discrete actions.
    fn n_actions(&self) -> usize;

    /// Log-probabilities of `actions` (`[batch, 1]`, Int), entropies and values.
    ///
    /// # For Implementations
    /// The default runs [`Policy::forward`] and a categorical distribution over its logits.
    fn evaluate_actions(
        &self,
        obs: Self::Inputs,
        hidden: Tensor<2>,
        masks: Tensor<2>,
        n_envs: usize,
        actions: Tensor<2, Int>,
    ) -> ActionEvaluation {
        let out = self.forward(obs, hidden, masks, n_envs);
        // Through `fast`'s row sums: one order of summation on every machine.
        let logp_all = crate::fast::log_softmax(out.logits);
        let entropy = crate::fast::sum_rows(logp_all.clone().exp() * logp_all.clone()).neg();
        ActionEvaluation {
            log_probs: logp_all.gather(1, actions),
            entropy,
            values: out.values,
            audio_features: out.audio_features,
        }
    }
}

/// An agent whose audio encoder can embed any spectrogram batch: what AFSO needs to embed its
/// positives with the same encoder.
pub trait AudioEmbedder {
    /// The audio features.
    ///
    /// # Shapes
    /// `[batch, 2, freq, time]` → `[batch, d_audio]`.
    fn embed_audio(&self, spectrograms: Tensor<4>) -> Tensor<2>;

    /// The contrastive projection of audio features (SimCLR's projection head, which AFSO's
    /// released code leaves commented out): what AFSO compares.
    ///
    /// # For Implementations
    /// The default is the identity (no head, as released).
    ///
    /// # Shapes
    /// `[batch, d_audio]` → `[batch, d_projection]`.
    fn project_audio(&self, features: Tensor<2>) -> Tensor<2> {
        features
    }
}

/// What an [`AuxiliaryLoss`] gets from one PPO minibatch.
#[derive(Clone, Copy, Debug)]
pub struct AuxContext<'a> {
    /// This forward pass's audio features, `[batch, d_audio]`, in the autodiff graph.
    pub audio_features: &'a Tensor<2>,
    /// The minibatch's extra views (AFSO's positives), `[batch, 2, freq, time]`, row for row
    /// with `audio_features`, or `None` when the environments make none.
    pub extra_views: Option<&'a Tensor<4>>,
}

/// What an [`AuxiliaryLoss`] needs from the observations, declared once by the loss: the
/// trainer lays its rollouts out from it and refuses a layout that does not fit, and the
/// facade builds the environments' source sampler from it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct AuxNeeds {
    /// A second view of each observation's audio, rendered with another draw of the source
    /// sampler ([`AuxContext::extra_views`]; AFSO's positives).
    pub extra_views: bool,
}

impl AuxNeeds {
    /// What either `self` or `other` needs.
    #[must_use]
    pub fn union(self, other: Self) -> Self {
        Self {
            extra_views: self.extra_views || other.extra_views,
        }
    }
}

/// An extra loss term that PPO adds, times its weight, to every minibatch's loss.
pub trait AuxiliaryLoss<A: ?Sized>: Send {
    /// A short name, used as the metrics key (`<name>_loss`).
    fn name(&self) -> &str;

    /// What the loss needs from the observations (default: nothing beyond the features).
    fn needs(&self) -> AuxNeeds {
        AuxNeeds::default()
    }

    /// The loss, a scalar `[1]` in `agent`'s autodiff graph. `rng` is the trainer's seeded
    /// RNG (for subsampling).
    fn loss(&self, agent: &A, ctx: AuxContext<'_>, rng: &mut dyn Rng) -> Tensor<1>;
}

impl<A: ?Sized, T: AuxiliaryLoss<A> + ?Sized> AuxiliaryLoss<A> for Box<T> {
    fn name(&self) -> &str {
        (**self).name()
    }

    fn needs(&self) -> AuxNeeds {
        (**self).needs()
    }

    fn loss(&self, agent: &A, ctx: AuxContext<'_>, rng: &mut dyn Rng) -> Tensor<1> {
        (**self).loss(agent, ctx, rng)
    }
}
