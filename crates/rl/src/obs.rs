//! The observation schema: the named fields of an observation row ([`ObsField`]), their sizes
//! from an [`ObsLayout`], how an observation is written into them and how host rows become the
//! models' [`ObsBatch`]. The one place that knows both the environment's observations
//! ([`PolicyInput`]) and the models' inputs.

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

    /// Floats of `field` per observation.
    pub fn field_len(&self, field: ObsField) -> usize {
        match field {
            ObsField::Spectrogram => self.spec_len(),
            ObsField::Visual => self.visual_len(),
            ObsField::PointGoal => self.pointgoal_len(),
            ObsField::Maps => self.maps_len(),
            ObsField::ExtraView => self.extra_len(),
        }
    }

    /// Floats per observation, every field together.
    pub fn row_len(&self) -> usize {
        ObsField::ALL.iter().map(|&f| self.field_len(f)).sum()
    }

    /// Writes `field` of one observation into its slot (`field_len(field)` floats): the
    /// spectrogram as it is; the image channel-major, RGB then depth, all in `[0, 1]`; the
    /// point goal; the maps as geometric, acoustic, action mask; the extra view. A field the
    /// layout leaves out (length 0) writes nothing.
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] when the observation lacks an input the layout holds or has
    /// another size.
    ///
    /// # Panics
    /// If `slot` is not `field_len(field)` long.
    pub fn write_field<O: PolicyInput + ?Sized>(
        &self,
        field: ObsField,
        obs: &O,
        slot: &mut [f32],
    ) -> Result<()> {
        match field {
            ObsField::Spectrogram => {
                let spectrogram = obs.spectrogram();
                let [c, f, t] = spectrogram.shape();
                if [c, f, t] != [2, self.spectrogram[0], self.spectrogram[1]] {
                    return Err(Error::InvalidConfig {
                        name: "spectrogram shape",
                        value: format!("{c}×{f}×{t}"),
                        reason: "differs from the model's (another world preset or sample rate?)",
                    });
                }
                slot.copy_from_slice(spectrogram.as_slice());
            }
            ObsField::Visual => {
                let px = self.image_size * self.image_size;
                let mut off = 0;
                if matches!(self.visual, Visual::Rgb | Visual::RgbDepth) {
                    let rgb = obs.rgb().ok_or(missing("rgb"))?;
                    check_len("rgb image", rgb.len(), 3 * px)?;
                    for (p, px_rgb) in rgb.chunks_exact(3).enumerate() {
                        for (ch, &v) in px_rgb.iter().enumerate() {
                            slot[ch * px + p] = f32::from(v) / 255.0;
                        }
                    }
                    off = 3 * px;
                }
                if matches!(self.visual, Visual::Depth | Visual::RgbDepth) {
                    let d = obs.depth().ok_or(missing("depth"))?;
                    check_len("depth image", d.len(), px)?;
                    slot[off..off + px].copy_from_slice(d);
                }
            }
            ObsField::PointGoal => {
                if self.pointgoal {
                    slot.copy_from_slice(&obs.pointgoal().ok_or(missing("point goal"))?);
                }
            }
            ObsField::Maps => {
                if let Some(m) = self.maps {
                    let maps = obs.maps().ok_or(missing("maps"))?;
                    let g = 2 * m.geometric * m.geometric;
                    let a = m.acoustic * m.acoustic;
                    check_len("geometric map", maps.geometric.len(), g)?;
                    check_len("acoustic map", maps.acoustic.len(), a)?;
                    check_len("action mask", maps.action_mask.len(), m.actions)?;
                    slot[..g].copy_from_slice(maps.geometric);
                    slot[g..g + a].copy_from_slice(maps.acoustic);
                    slot[g + a..].copy_from_slice(maps.action_mask);
                }
            }
            ObsField::ExtraView => {
                if self.extra_views {
                    let extra = obs.extra_view().ok_or(missing("extra view"))?;
                    slot.copy_from_slice(extra.as_slice());
                }
            }
        }
        Ok(())
    }

    /// The model inputs of `host`'s rows as tensors on `device`: every field the layout holds
    /// except the extra view, which is not a model input (PPO hands it to the auxiliary
    /// losses).
    pub fn batch(&self, host: HostRows<'_>, device: &Device) -> ObsBatch {
        let rows = host.rows;
        let [f, t] = self.spectrogram;
        let s = self.image_size;
        let field = |f: ObsField| host.field(f);
        ObsBatch {
            spectrogram: tensor(field(ObsField::Spectrogram), [rows, 2, f, t], device),
            visual: (self.visual != Visual::Blind).then(|| {
                let shape = [rows, self.visual.channels(), s, s];
                tensor(field(ObsField::Visual), shape, device)
            }),
            pointgoal: self
                .pointgoal
                .then(|| tensor(field(ObsField::PointGoal), [rows, 2], device)),
            maps: self
                .maps
                .map(|m| map_batch(&m, host.field(ObsField::Maps), rows, device)),
        }
    }
}

/// A field of an observation row, in storage order. Adding a sensor is a variant here, its
/// length in [`ObsLayout::field_len`], its writing in [`ObsLayout::write_field`] and, when
/// models read it, its tensor in [`ObsLayout::batch`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ObsField {
    /// The binaural spectrogram, `2 · freq · time`.
    Spectrogram,
    /// The image channels, `channels · size²` (0 for a blind model).
    Visual,
    /// The point goal, 2 (0 when the model does not take it).
    PointGoal,
    /// AV-WaN's maps and action mask ([`MapLayout::len`], 0 without maps).
    Maps,
    /// AFSO's positive view, `2 · freq · time` (0 when no loss needs extra views).
    ExtraView,
}

impl ObsField {
    /// The number of fields.
    pub const COUNT: usize = 5;

    /// Every field, in storage order.
    pub const ALL: [Self; Self::COUNT] = [
        Self::Spectrogram,
        Self::Visual,
        Self::PointGoal,
        Self::Maps,
        Self::ExtraView,
    ];
}

/// Contiguous host rows of several observations (what [`ObsLayout::batch`] takes): for each
/// field, `rows ·` its per-observation length.
#[derive(Clone, Copy, Debug)]
pub struct HostRows<'a> {
    rows: usize,
    fields: [&'a [f32]; ObsField::COUNT],
}

impl<'a> HostRows<'a> {
    /// `rows` rows whose field `f` is `fields[f as usize]`.
    ///
    /// # Panics
    /// If a field's length is not a multiple of `rows` (when there are rows).
    pub fn new(rows: usize, fields: [&'a [f32]; ObsField::COUNT]) -> Self {
        assert!(
            fields.iter().all(|f| f.len() % rows.max(1) == 0),
            "each field holds whole rows"
        );
        Self { rows, fields }
    }

    /// The number of rows.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Every row's values of `field`.
    pub fn field(&self, field: ObsField) -> &'a [f32] {
        self.fields[field as usize]
    }
}

/// A tensor of `shape` holding `values` (row-major), on `device`.
fn tensor<const D: usize>(values: &[f32], shape: [usize; D], device: &Device) -> Tensor<D> {
    Tensor::from_data(TensorData::new(values.to_vec(), shape), device)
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
