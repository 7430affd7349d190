//! Observations → host buffers → tensors: the one place that knows both the environment's
//! [`Observation`] and the models' [`ObsBatch`].

use avn_env::Observation;
use avn_models::{ObsBatch, Visual};
use burn::prelude::*;

use crate::{Error, Result};

/// What a model takes from an observation, and the sizes of its host buffers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObsLayout {
    /// The image channels the model takes.
    pub visual: Visual,
    /// The image side, pixels.
    pub image_size: usize,
    /// The spectrogram's `[freq, time]`.
    pub spectrogram: [usize; 2],
    /// Whether the point goal is an input.
    pub pointgoal: bool,
    /// Whether extra views (AFSO's positives) are kept.
    pub extra_views: bool,
}

impl ObsLayout {
    /// Floats per spectrogram (`2 · freq · time`).
    pub fn spec_len(&self) -> usize {
        2 * self.spectrogram[0] * self.spectrogram[1]
    }

    /// Floats per image (`channels · size²`).
    pub fn visual_len(&self) -> usize {
        self.visual.channels() * self.image_size * self.image_size
    }

    /// Floats per point goal (2, or 0 when the model does not take it).
    pub fn pointgoal_len(&self) -> usize {
        if self.pointgoal { 2 } else { 0 }
    }

    /// Floats per extra view (`spec_len`, or 0 when extra views are not kept).
    pub fn extra_len(&self) -> usize {
        if self.extra_views { self.spec_len() } else { 0 }
    }

    /// Writes one observation into its host slots: `spec` (`spec_len`), `visual`
    /// (`visual_len`, channel-major, RGB then depth, all in `[0, 1]`), `pointgoal` (2 or 0) and
    /// `extra` (`spec_len` or 0).
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] when the observation lacks an input the model takes or has
    /// another size.
    pub fn write(&self, obs: &Observation, slots: ObsSlots<'_>) -> Result<()> {
        let [c, f, t] = obs.spectrogram.shape();
        if [c, f, t] != [2, self.spectrogram[0], self.spectrogram[1]] {
            return Err(Error::InvalidConfig {
                name: "spectrogram shape",
                value: format!("{c}×{f}×{t}"),
                reason: "differs from the model's (another world preset or sample rate?)",
            });
        }
        slots.spec.copy_from_slice(obs.spectrogram.as_slice());
        let px = self.image_size * self.image_size;
        let mut off = 0;
        if matches!(self.visual, Visual::Rgb | Visual::RgbDepth) {
            let rgb = obs.rgb.as_deref().ok_or(missing("rgb"))?;
            check_len("rgb image", rgb.len(), 3 * px)?;
            for (p, px_rgb) in rgb.chunks_exact(3).enumerate() {
                for (ch, &v) in px_rgb.iter().enumerate() {
                    slots.visual[ch * px + p] = f32::from(v) / 255.0;
                }
            }
            off = 3 * px;
        }
        if matches!(self.visual, Visual::Depth | Visual::RgbDepth) {
            let d = obs.depth.as_deref().ok_or(missing("depth"))?;
            check_len("depth image", d.len(), px)?;
            slots.visual[off..off + px].copy_from_slice(d);
        }
        if self.pointgoal {
            slots.pointgoal.copy_from_slice(&obs.pointgoal);
        }
        if self.extra_views {
            let (extra, _) = obs.extra_view.as_ref().ok_or(missing("extra view"))?;
            slots.extra.copy_from_slice(extra.as_slice());
        }
        Ok(())
    }

    /// A batch of `rows` observations from contiguous host buffers, on `device`.
    pub fn batch(
        &self,
        spec: &[f32],
        visual: &[f32],
        pointgoal: &[f32],
        rows: usize,
        device: &Device,
    ) -> ObsBatch {
        let [f, t] = self.spectrogram;
        let s = self.image_size;
        ObsBatch {
            visual: (self.visual != Visual::Blind).then(|| {
                Tensor::from_data(
                    TensorData::new(visual.to_vec(), [rows, self.visual.channels(), s, s]),
                    device,
                )
            }),
            spectrogram: Tensor::from_data(TensorData::new(spec.to_vec(), [rows, 2, f, t]), device),
            pointgoal: self
                .pointgoal
                .then(|| Tensor::from_data(TensorData::new(pointgoal.to_vec(), [rows, 2]), device)),
        }
    }
}

/// Mutable host slots of one observation (see [`ObsLayout::write`]).
#[derive(Debug)]
pub struct ObsSlots<'a> {
    /// The spectrogram.
    pub spec: &'a mut [f32],
    /// The image channels.
    pub visual: &'a mut [f32],
    /// The point goal.
    pub pointgoal: &'a mut [f32],
    /// The extra view.
    pub extra: &'a mut [f32],
}

fn missing(what: &'static str) -> Error {
    Error::InvalidConfig {
        name: "observation",
        value: format!("no {what}"),
        reason: "the model takes it; build the environment with that sensor",
    }
}

fn check_len(what: &'static str, got: usize, want: usize) -> Result<()> {
    if got == want {
        Ok(())
    } else {
        Err(Error::InvalidConfig {
            name: what,
            value: format!("{got} values"),
            reason: "differs from the model's image size",
        })
    }
}
