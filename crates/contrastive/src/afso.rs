//! AFSO's auxiliary loss (Mao et al., "Towards Generalisable Audio Representations for
//! Audio-Visual Navigation", CVPR 2022 workshop; `docs/reference/av_wan_and_afso.md` §2.2).

use avn_models::{AudioEmbedder, AuxContext, AuxNeeds, AuxiliaryLoss};
use burn::prelude::*;
use rand_core::Rng;

use crate::{Error, Result, info_nce};

/// AFSO's settings. The default is the paper's (τ = 0.07, N = 256); the weight of the term is
/// the trainer's (paper 0.1, the released AV-NAV configs 0.2).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AfsoConfig {
    /// The InfoNCE temperature τ.
    pub temperature: f32,
    /// `N`: pairs drawn from each PPO minibatch (all of it when it has fewer rows).
    pub samples: usize,
}

impl Default for AfsoConfig {
    fn default() -> Self {
        Self {
            temperature: 0.07,
            samples: 256,
        }
    }
}

impl AfsoConfig {
    /// Validates the settings.
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] for a temperature that is not positive and finite, or fewer than
    /// two samples (one pair has no negatives, so its loss is constant).
    pub fn build(self) -> Result<Afso> {
        if !(self.temperature.is_finite() && self.temperature > 0.0) {
            return Err(Error::InvalidConfig {
                name: "afso.temperature",
                value: self.temperature.to_string(),
                reason: "must be positive and finite",
            });
        }
        if self.samples < 2 {
            return Err(Error::InvalidConfig {
                name: "afso.samples",
                value: self.samples.to_string(),
                reason: "must be at least 2 (one pair has no negatives)",
            });
        }
        Ok(Afso { config: self })
    }
}

/// The AFSO term for any agent that implements [`AudioEmbedder`]: from a PPO minibatch, `N`
/// rows drawn without replacement; anchors are their audio features from the minibatch's own
/// forward pass, positives the same encoder's features of their extra views (the same impulse
/// response heard with another source); both go through the agent's projection
/// ([`AudioEmbedder::project_audio`], the identity unless the agent has a head) and into
/// [`info_nce`]. Gradients flow through both branches (no stop-gradient, no momentum encoder),
/// as released.
#[derive(Clone, Copy, Debug)]
pub struct Afso {
    config: AfsoConfig,
}

impl Afso {
    /// The settings.
    pub fn config(&self) -> AfsoConfig {
        self.config
    }
}

/// `k` distinct indices of `0..n` in random order (a partial Fisher–Yates shuffle).
pub fn sample_indices(n: usize, k: usize, rng: &mut dyn Rng) -> Vec<usize> {
    let k = k.min(n);
    let mut idx: Vec<usize> = (0..n).collect();
    for i in 0..k {
        // Uniform on i..n by the multiply-shift reduction of a 64-bit draw.
        let span = (n - i) as u128;
        let j = i + ((u128::from(rng.next_u64()) * span) >> 64) as usize;
        idx.swap(i, j);
    }
    idx.truncate(k);
    idx
}

impl<A: AudioEmbedder> AuxiliaryLoss<A> for Afso {
    fn name(&self) -> &str {
        "afso"
    }

    /// The positives are extra views of each observation's audio.
    fn needs(&self) -> AuxNeeds {
        AuxNeeds { extra_views: true }
    }

    /// # Panics
    /// If the minibatch has no extra views, which the trainer rules out: it refuses a layout
    /// without them for a loss that [`needs`](AuxiliaryLoss::needs) them.
    fn loss(&self, agent: &A, ctx: AuxContext<'_>, rng: &mut dyn Rng) -> Tensor<1> {
        let views = ctx
            .extra_views
            .expect("AFSO needs extra views: build the environments with a source sampler");
        let rows = ctx.audio_features.dims()[0];
        let picked = sample_indices(rows, self.config.samples, rng);
        let device = ctx.audio_features.device();
        let idx = Tensor::<1, Int>::from_data(
            TensorData::new(
                picked.iter().map(|&i| i as i64).collect::<Vec<_>>(),
                [picked.len()],
            ),
            &device,
        );
        let anchors = ctx.audio_features.clone().select(0, idx.clone());
        let positives = agent.embed_audio(views.clone().select(0, idx));
        info_nce(
            agent.project_audio(anchors),
            agent.project_audio(positives),
            self.config.temperature,
        )
    }
}
