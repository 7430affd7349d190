//! AV-NAV (Chen et al., "SoundSpaces", ECCV 2020): audio and visual encoders, a masked GRU, an
//! actor and a critic (`docs/reference/soundspaces.md` §6).

use avn_core::seed::{SplitMixRng, derive};
use burn::prelude::*;

use crate::cnn::{ConvEncoder, audio_cnn, visual_cnn};
use crate::gru::MaskedGru;
use crate::init::orthogonal;
use crate::inputs::{absent, present};
use crate::layers::{Dense, Kernels, ProjectionHead};
use crate::policy::{AgentOutput, AudioEmbedder, ObsBatch, Policy};
use crate::{Error, Result};

/// Which images the agent sees.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Visual {
    /// None (audio only): the agent for real data without meshes.
    Blind,
    /// Depth, one channel.
    Depth,
    /// RGB, three channels.
    Rgb,
    /// RGB then depth, four channels.
    RgbDepth,
}

impl Visual {
    /// The number of image channels.
    pub fn channels(self) -> usize {
        match self {
            Visual::Blind => 0,
            Visual::Depth => 1,
            Visual::Rgb => 3,
            Visual::RgbDepth => 4,
        }
    }
}

/// The AV-NAV network's settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AvNavConfig {
    /// The image input.
    pub visual: Visual,
    /// The image side, pixels.
    pub image_size: usize,
    /// The spectrogram's `[freq, time]`.
    pub spectrogram: [usize; 2],
    /// The width of each encoder's output and of the GRU (SoundSpaces: 512).
    pub hidden: usize,
    /// Whether the point goal `[ρ, −φ]` is part of the input (an ablation; off for AudioGoal).
    pub pointgoal: bool,
    /// The number of actions (4).
    pub n_actions: usize,
    /// The width of an AFSO projection head on the audio features (`Some(w)`: Dense
    /// `hidden → w`, ReLU, Dense `w → w`, the head AFSO's released code comments out with
    /// `w = 256`), or `None`: AFSO compares the audio features themselves, as released.
    pub projection: Option<usize>,
    /// Which implementation runs the convolutions and the GRU ([`Kernels::Avn`]: avn's, on
    /// flex).
    pub kernels: Kernels,
}

impl AvNavConfig {
    /// SoundSpaces' network: 128×128 depth, hidden 512. With MP3D's 65×26 spectrogram it has
    /// 4,952,453 parameters, with Replica's 65×69 4,346,693.
    pub fn paper(spectrogram: [usize; 2]) -> Self {
        Self {
            visual: Visual::Depth,
            image_size: 128,
            spectrogram,
            hidden: 512,
            pointgoal: false,
            n_actions: 4,
            projection: None,
            kernels: Kernels::Avn,
        }
    }

    /// A laptop-sized network: 64×64 depth, hidden 128.
    pub fn cpu(spectrogram: [usize; 2]) -> Self {
        Self {
            image_size: 64,
            hidden: 128,
            ..Self::paper(spectrogram)
        }
    }

    /// Builds the network with weights drawn from `seed`, on `device`.
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] for sizes the encoders cannot take, a zero width or no actions.
    pub fn init(&self, seed: u64, device: &Device) -> Result<AvNav> {
        if self.hidden == 0 || self.n_actions == 0 {
            return Err(Error::InvalidConfig {
                name: "hidden / n_actions",
                value: format!("{} / {}", self.hidden, self.n_actions),
                reason: "must be positive",
            });
        }
        // Separate streams per part, so that changing one part leaves the others' weights.
        let rng = |k| SplitMixRng::new(derive(seed, k));
        let audio = audio_cnn(self.spectrogram, self.hidden, &mut rng(1), device)?
            .with_kernels(self.kernels);
        let visual = match self.visual {
            Visual::Blind => None,
            v => Some(
                visual_cnn(
                    v.channels(),
                    self.image_size,
                    self.hidden,
                    &mut rng(2),
                    device,
                )?
                .with_kernels(self.kernels),
            ),
        };
        let d_in = usize::from(self.pointgoal) * 2
            + audio.d_out()
            + visual.as_ref().map_or(0, ConvEncoder::d_out);
        let gru = MaskedGru::new(d_in, self.hidden, &mut rng(3), device).with_kernels(self.kernels);
        let h = self.hidden;
        let actor = Dense::from_torch(
            &orthogonal(self.n_actions, h, 0.01, &mut rng(4)),
            vec![0.0; self.n_actions],
            h,
            device,
        );
        let critic = Dense::from_torch(&orthogonal(1, h, 1.0, &mut rng(5)), vec![0.0], h, device);
        let projection =
            ProjectionHead::optional(self.projection, audio.d_out(), &mut rng(6), device)?;
        Ok(AvNav {
            visual,
            audio,
            gru,
            actor,
            critic,
            projection,
            pointgoal: self.pointgoal,
            n_actions: self.n_actions,
        })
    }
}

/// The AV-NAV actor-critic. Features are concatenated as SoundSpaces does:
/// `[pointgoal (if used), audio, visual]`; the previous action is not an input (SoundSpaces
/// passes it and never uses it).
#[derive(Module, Debug)]
pub struct AvNav {
    visual: Option<ConvEncoder>,
    audio: ConvEncoder,
    gru: MaskedGru,
    actor: Dense,
    critic: Dense,
    projection: Option<ProjectionHead>,
    pointgoal: bool,
    n_actions: usize,
}

impl AvNav {
    /// The audio encoder.
    pub fn audio_encoder(&self) -> &ConvEncoder {
        &self.audio
    }
}

impl AudioEmbedder for AvNav {
    fn embed_audio(&self, spectrograms: Tensor<4>) -> Tensor<2> {
        self.audio.forward(spectrograms)
    }

    fn project_audio(&self, features: Tensor<2>) -> Tensor<2> {
        ProjectionHead::apply_optional(self.projection.as_ref(), features)
    }
}

/// What AV-NAV reads of a batch (see [`ObsBatch`] for the shapes): the spectrograms, and the
/// images and the point goal exactly when the network has inputs for them.
#[derive(Clone, Debug)]
pub struct AvNavInputs {
    spectrogram: Tensor<4>,
    images: Option<Tensor<4>>,
    pointgoal: Option<Tensor<2>>,
}

impl Policy for AvNav {
    type Inputs = AvNavInputs;

    fn take_inputs(&self, batch: ObsBatch) -> Result<AvNavInputs> {
        const NET: &str = "AV-NAV";
        let images = if self.visual.is_some() {
            Some(present(NET, "images", batch.visual)?)
        } else {
            absent(NET, "images", &batch.visual)?;
            None
        };
        let pointgoal = if self.pointgoal {
            Some(present(NET, "point goal", batch.pointgoal)?)
        } else {
            absent(NET, "point goal", &batch.pointgoal)?;
            None
        };
        absent(NET, "maps", &batch.maps)?;
        Ok(AvNavInputs {
            spectrogram: batch.spectrogram,
            images,
            pointgoal,
        })
    }

    fn forward(
        &self,
        obs: AvNavInputs,
        hidden: Tensor<2>,
        masks: Tensor<2>,
        n_envs: usize,
    ) -> AgentOutput {
        // `take_inputs` pairs the images with the visual encoder: both or neither.
        let (audio, visual) = match (&self.visual, obs.images) {
            (Some(v), Some(images)) => {
                let (a, v) = crate::cnn::encode_two(&self.audio, obs.spectrogram, v, images);
                (a, Some(v))
            }
            _ => (self.audio.forward(obs.spectrogram), None),
        };
        let mut parts: Vec<Tensor<2>> = obs
            .pointgoal
            .into_iter()
            .chain([audio.clone()])
            .chain(visual)
            .collect();
        // Audio only (the blind agent): no concatenation, no copy.
        let x = if parts.len() == 1 {
            parts.swap_remove(0)
        } else {
            Tensor::cat(parts, 1)
        };
        let (out, hidden) = self.gru.forward(x, hidden, masks, n_envs);
        AgentOutput {
            logits: self.actor.forward(out.clone()),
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
