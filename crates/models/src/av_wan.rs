//! AV-WaN (Chen et al., "Learning to Set Waypoints for Audio-Visual Navigation", ICLR 2021) as
//! SoundSpaces implements it (`docs/reference/av_wan_and_afso.md` §1.5): AudioCNN, MapCNNs for the
//! geometric and acoustic maps, a masked GRU, a masked categorical actor over the waypoint
//! cells, a critic. Depth is not encoded (as released: it only builds the maps).

use avn_core::seed::{SplitMixRng, derive};
use burn::prelude::*;

use crate::cnn::{ConvEncoder, map_cnn, wan_audio_cnn};
use crate::gru::MaskedGru;
use crate::init::orthogonal;
use crate::inputs::{absent, present};
use crate::layers::{Dense, Kernels, ProjectionHead};
use crate::policy::{AgentOutput, AudioEmbedder, MapBatch, ObsBatch, Policy};
use crate::{Error, Result};

/// What the actor adds to a masked action's logit: its probability is then exactly 0 in `f32`
/// (SoundSpaces multiplies the probabilities by the mask; this is the same distribution).
pub const MASKED_LOGIT: f32 = -1e9;

/// The AV-WaN network's settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AvWanConfig {
    /// The spectrogram's `[freq, time]`.
    pub spectrogram: [usize; 2],
    /// The geometric crop's side, cells.
    pub geometric: usize,
    /// The acoustic crop's side, grid steps.
    pub acoustic: usize,
    /// The width of each encoder's output and of the GRU (512).
    pub hidden: usize,
    /// Waypoint actions (81 = 9 × 9); the centre one, STOP, is never masked.
    pub n_actions: usize,
    /// An AFSO projection head's width, as [`crate::AvNavConfig::projection`].
    pub projection: Option<usize>,
    /// Which implementation runs the convolutions and the GRU ([`Kernels::Avn`]: avn's, on
    /// flex).
    pub kernels: Kernels,
}

impl AvWanConfig {
    /// SoundSpaces' network for a geometric crop of `geometric` cells (400 MP3D, 200 Replica):
    /// 20-cell acoustic crop, hidden 512, 81 actions. MP3D's (65×26 spectrogram, 400 crop) has
    /// 5,552,434 parameters.
    pub fn paper(spectrogram: [usize; 2], geometric: usize) -> Self {
        Self {
            spectrogram,
            geometric,
            acoustic: 20,
            hidden: 512,
            n_actions: 81,
            projection: None,
            kernels: Kernels::Avn,
        }
    }

    /// A laptop-sized network: 100-cell geometric crop, hidden 128.
    pub fn cpu(spectrogram: [usize; 2]) -> Self {
        Self {
            geometric: 100,
            hidden: 128,
            ..Self::paper(spectrogram, 100)
        }
    }

    /// Builds the network with weights drawn from `seed`, on `device`.
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] for inputs too small for the encoders, a zero width, or an
    /// even number of actions (there must be a centre cell).
    pub fn init(&self, seed: u64, device: &Device) -> Result<AvWan> {
        let side = (self.n_actions as f64).sqrt().round() as usize;
        if self.hidden == 0 || side * side != self.n_actions || side.is_multiple_of(2) {
            return Err(Error::InvalidConfig {
                name: "hidden / n_actions",
                value: format!("{} / {}", self.hidden, self.n_actions),
                reason: "need a positive width and an odd square number of actions",
            });
        }
        let rng = |k| SplitMixRng::new(derive(seed, k));
        let h = self.hidden;
        let k = self.kernels;
        let audio = wan_audio_cnn(self.spectrogram, h, &mut rng(1), device)?.with_kernels(k);
        let geometric = map_cnn(2, self.geometric, h, &mut rng(2), device)?.with_kernels(k);
        let acoustic = map_cnn(1, self.acoustic, h, &mut rng(3), device)?.with_kernels(k);
        let d_in = audio.d_out() + geometric.d_out() + acoustic.d_out();
        let gru = MaskedGru::new(d_in, h, &mut rng(4), device).with_kernels(k);
        let actor = Dense::from_torch(
            &orthogonal(self.n_actions, h, 0.01, &mut rng(5)),
            vec![0.0; self.n_actions],
            h,
            device,
        );
        let critic = Dense::from_torch(&orthogonal(1, h, 1.0, &mut rng(6)), vec![0.0], h, device);
        let projection =
            ProjectionHead::optional(self.projection, audio.d_out(), &mut rng(7), device)?;
        Ok(AvWan {
            audio,
            geometric,
            acoustic,
            gru,
            actor,
            critic,
            projection,
            n_actions: self.n_actions,
        })
    }
}

/// The AV-WaN actor-critic: `[audio, geometric map, acoustic map]` features (3 × hidden) into
/// the GRU; the actor's logits get [`MASKED_LOGIT`] where the action mask is 0 (never at the
/// centre, STOP).
#[derive(Module, Debug)]
pub struct AvWan {
    audio: ConvEncoder,
    geometric: ConvEncoder,
    acoustic: ConvEncoder,
    gru: MaskedGru,
    actor: Dense,
    critic: Dense,
    projection: Option<ProjectionHead>,
    n_actions: usize,
}

impl AvWan {
    /// The logits after masking: `[batch, n_actions]`, the centre always allowed.
    pub fn mask_logits(&self, logits: Tensor<2>, mask: Tensor<2>) -> Tensor<2> {
        let [rows, n] = logits.dims();
        let device = logits.device();
        let centre = n / 2;
        let mut stop = vec![0.0_f32; n];
        stop[centre] = 1.0;
        let stop = Tensor::<1>::from_data(TensorData::new(stop, [n]), &device)
            .reshape([1, n])
            .expand([rows, n]);
        let allowed = mask.max_pair(stop);
        logits + (allowed.neg() + 1.0) * MASKED_LOGIT
    }
}

impl AudioEmbedder for AvWan {
    fn embed_audio(&self, spectrograms: Tensor<4>) -> Tensor<2> {
        self.audio.forward(spectrograms)
    }

    fn project_audio(&self, features: Tensor<2>) -> Tensor<2> {
        ProjectionHead::apply_optional(self.projection.as_ref(), features)
    }
}

/// What AV-WaN reads of a batch (see [`ObsBatch`] for the shapes): the spectrograms and the
/// maps with their action mask.
#[derive(Clone, Debug)]
pub struct AvWanInputs {
    spectrogram: Tensor<4>,
    maps: MapBatch,
}

impl Policy for AvWan {
    type Inputs = AvWanInputs;

    fn take_inputs(&self, batch: ObsBatch) -> Result<AvWanInputs> {
        const NET: &str = "AV-WaN";
        // Depth only builds the maps (as released); the network reads no image.
        absent(NET, "images", &batch.visual)?;
        absent(NET, "point goal", &batch.pointgoal)?;
        Ok(AvWanInputs {
            spectrogram: batch.spectrogram,
            maps: present(NET, "maps", batch.maps)?,
        })
    }

    fn forward(
        &self,
        obs: AvWanInputs,
        hidden: Tensor<2>,
        masks: Tensor<2>,
        n_envs: usize,
    ) -> AgentOutput {
        let maps = obs.maps;
        let [audio, geometric, acoustic] = crate::cnn::encode_three(
            [&self.audio, &self.geometric, &self.acoustic],
            [obs.spectrogram, maps.geometric, maps.acoustic],
        );
        let x = Tensor::cat(vec![audio.clone(), geometric, acoustic], 1);
        let (out, hidden) = self.gru.forward(x, hidden, masks, n_envs);
        AgentOutput {
            logits: self.mask_logits(self.actor.forward(out.clone()), maps.action_mask),
            values: self.critic.forward(out),
            hidden,
            audio_features: audio,
        }
    }

    fn hidden_size(&self) -> usize {
        self.gru.hidden()
    }

    fn n_actions(&self) -> usize {
        self.n_actions
    }
}
