//! Observations → host buffers → tensors: the one place that knows both the environment's
//! [`Observation`] and the models' [`ObsBatch`].

use avn_models::{MapBatch, ObsBatch, Visual};
use burn::prelude::*;

use crate::input::PolicyInput;
use crate::{Error, Result};

/// The sizes of AV-WaN's map inputs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MapLayout {
    /// Side of the geometric crop, cells.
    pub geometric: usize,
    /// Side of the acoustic crop, grid steps.
    pub acoustic: usize,
    /// Actions (the action mask's length).
    pub actions: usize,
}

impl MapLayout {
    /// Floats per observation: `2g² + a² + actions`.
    pub fn len(&self) -> usize {
        2 * self.geometric * self.geometric + self.acoustic * self.acoustic + self.actions
    }

    /// Never empty.
    pub fn is_empty(&self) -> bool {
        false
    }
}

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
    /// AV-WaN's maps, when the model takes them.
    pub maps: Option<MapLayout>,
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

    /// Floats of map inputs per observation ([`MapLayout::len`], or 0).
    pub fn maps_len(&self) -> usize {
        self.maps.map_or(0, |m| m.len())
    }

    /// Writes one observation into its host slots: `spec` (`spec_len`), `visual`
    /// (`visual_len`, channel-major, RGB then depth, all in `[0, 1]`), `pointgoal` (2 or 0),
    /// `maps` (`maps_len`: geometric, acoustic, action mask) and `extra` (`spec_len` or 0).
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] when the observation lacks an input the model takes or has
    /// another size.
    pub fn write<O: PolicyInput + ?Sized>(&self, obs: &O, slots: ObsSlots<'_>) -> Result<()> {
        let spectrogram = obs.spectrogram();
        let [c, f, t] = spectrogram.shape();
        if [c, f, t] != [2, self.spectrogram[0], self.spectrogram[1]] {
            return Err(Error::InvalidConfig {
                name: "spectrogram shape",
                value: format!("{c}×{f}×{t}"),
                reason: "differs from the model's (another world preset or sample rate?)",
            });
        }
        slots.spec.copy_from_slice(spectrogram.as_slice());
        let px = self.image_size * self.image_size;
        let mut off = 0;
        if matches!(self.visual, Visual::Rgb | Visual::RgbDepth) {
            let rgb = obs.rgb().ok_or(missing("rgb"))?;
            check_len("rgb image", rgb.len(), 3 * px)?;
            for (p, px_rgb) in rgb.chunks_exact(3).enumerate() {
                for (ch, &v) in px_rgb.iter().enumerate() {
                    slots.visual[ch * px + p] = f32::from(v) / 255.0;
                }
            }
            off = 3 * px;
        }
        if matches!(self.visual, Visual::Depth | Visual::RgbDepth) {
            let d = obs.depth().ok_or(missing("depth"))?;
            check_len("depth image", d.len(), px)?;
            slots.visual[off..off + px].copy_from_slice(d);
        }
        if self.pointgoal {
            slots
                .pointgoal
                .copy_from_slice(&obs.pointgoal().ok_or(missing("point goal"))?);
        }
        if let Some(m) = self.maps {
            let maps = obs.maps().ok_or(missing("maps"))?;
            let g = 2 * m.geometric * m.geometric;
            let a = m.acoustic * m.acoustic;
            check_len("geometric map", maps.geometric.len(), g)?;
            check_len("acoustic map", maps.acoustic.len(), a)?;
            check_len("action mask", maps.action_mask.len(), m.actions)?;
            slots.maps[..g].copy_from_slice(maps.geometric);
            slots.maps[g..g + a].copy_from_slice(maps.acoustic);
            slots.maps[g + a..].copy_from_slice(maps.action_mask);
        }
        if self.extra_views {
            let extra = obs.extra_view().ok_or(missing("extra view"))?;
            slots.extra.copy_from_slice(extra.as_slice());
        }
        Ok(())
    }

    /// A batch of `rows` observations from contiguous host buffers, on `device`.
    pub fn batch(&self, host: HostRows<'_>, rows: usize, device: &Device) -> ObsBatch {
        let HostRows {
            spec,
            visual,
            pointgoal,
            maps,
        } = host;
        let [f, t] = self.spectrogram;
        let s = self.image_size;
        ObsBatch {
            maps: self.maps.map(|m| map_batch(&m, maps, rows, device)),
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
    /// The maps (geometric, acoustic, action mask).
    pub maps: &'a mut [f32],
    /// The extra view.
    pub extra: &'a mut [f32],
}

/// Contiguous host rows of several observations (what [`ObsLayout::batch`] takes): each
/// buffer holds `rows ·` its per-observation length.
#[derive(Clone, Copy, Debug)]
pub struct HostRows<'a> {
    /// Spectrograms.
    pub spec: &'a [f32],
    /// Images.
    pub visual: &'a [f32],
    /// Point goals.
    pub pointgoal: &'a [f32],
    /// Maps.
    pub maps: &'a [f32],
}

/// Splits `rows` map rows into the geometric, acoustic and mask tensors.
fn map_batch(m: &MapLayout, maps: &[f32], rows: usize, device: &Device) -> MapBatch {
    let (g, a) = (2 * m.geometric * m.geometric, m.acoustic * m.acoustic);
    let per = m.len();
    let mut geometric = Vec::with_capacity(rows * g);
    let mut acoustic = Vec::with_capacity(rows * a);
    let mut mask = Vec::with_capacity(rows * m.actions);
    for row in maps.chunks_exact(per).take(rows) {
        geometric.extend_from_slice(&row[..g]);
        acoustic.extend_from_slice(&row[g..g + a]);
        mask.extend_from_slice(&row[g + a..]);
    }
    MapBatch {
        geometric: Tensor::from_data(
            TensorData::new(geometric, [rows, 2, m.geometric, m.geometric]),
            device,
        ),
        acoustic: Tensor::from_data(
            TensorData::new(acoustic, [rows, 1, m.acoustic, m.acoustic]),
            device,
        ),
        action_mask: Tensor::from_data(TensorData::new(mask, [rows, m.actions]), device),
    }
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
            reason: "differs from the model's input size",
        })
    }
}
