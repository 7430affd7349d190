//! Binaural room impulse responses rendered from floor plans.
//!
//! Inside the receiver's room the image-source method for a box is exact (Allen and Berkley
//! 1979) to a configurable order, with per-band reflection amplitudes `β = √(1 − α)` from the
//! surfaces' materials. Sound from another room enters through door openings, diffracted around
//! their edges (shortest path around the opening; Maekawa's attenuation for the detour), and
//! through walls (the plan's transmission loss per wall crossed); each entry point re-radiates
//! into the receiver's room with its own images. A per-band diffuse tail takes over where the
//! image set stops being complete, with the Eyring decay of the room and the energy the image
//! method would have at that time (`4πc / (V f_s)` per sample, decaying as `e^{−13.8 t/T60}`),
//! so the two are energy-continuous. Each arrival reaches the ears through a spherical head
//! (Brown and Duda 1998) with a small pinna cue.
//!
//! Conventions: positions in metres (x, y horizontal, z up); heading in degrees clockwise from
//! +y (0 faces +y, 90 faces +x, as SoundSpaces' azimuth folders); arrival amplitude `1/r` for the
//! direct sound at `r` metres (pyroomacoustics' convention, no `1/4π`); channel 0 is the left
//! ear. Not modelled: furniture, air absorption, reverberation of the source room leaking into
//! the receiver's room (only the direct, diffracted and transmitted paths and their images in
//! the receiver's room are), and reflections off door openings.

mod head;
mod image_source;
mod paths;
mod synth;

use avn_core::{AudioBuffer, FloorPlan, SampleRate, Vec3};

use crate::fft_len::next_fast_len;
use crate::fft_plans::FftPlans;
use crate::{Error, Result};
use head::{Ear, Head};
use image_source::{SurfaceBetas, box_images};
use paths::path_sources;
use synth::{BandBuffers, MAX_DECIMATION, Mix, SynthTables, TailSegment};

/// The receiver: one omnidirectional microphone, or two ears on a spherical head.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ReceiverModel {
    /// One channel, no head.
    Omni,
    /// Two channels (left, right), spherical head of radius [`RirConfig::head_radius_m`].
    #[default]
    Binaural,
}

/// Settings of the renderer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RirConfig {
    /// Output sample rate.
    pub sample_rate: SampleRate,
    /// Image order for a source in the receiver's room.
    pub max_order: u32,
    /// Image order for sound entering through a door or wall.
    pub entry_order: u32,
    /// Add the diffuse tail (else: image sources only, to `max_order`).
    pub tail: bool,
    /// Longest response, seconds; otherwise the response runs until the tail is 60 dB down.
    pub max_len_s: f64,
    /// Omni or binaural.
    pub receiver: ReceiverModel,
    /// Speed of sound, m/s.
    pub speed_of_sound: f64,
    /// Head radius, metres (Brown and Duda's 8.75 cm).
    pub head_radius_m: f64,
    /// Seed of the tail's noise: the same seed gives the same bits.
    pub seed: u64,
}

impl Default for RirConfig {
    fn default() -> Self {
        Self {
            sample_rate: SampleRate(16_000),
            max_order: 6,
            entry_order: 2,
            tail: true,
            max_len_s: 2.0,
            receiver: ReceiverModel::Binaural,
            speed_of_sound: 343.0,
            head_radius_m: 0.0875,
            seed: 0,
        }
    }
}

impl RirConfig {
    /// Validates the settings.
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] naming the first value out of range.
    pub fn build(&self) -> Result<RirRenderer> {
        if self.sample_rate.0 < 1_000 {
            return Err(Error::config(
                "sample_rate",
                self.sample_rate.0,
                "must be at least 1000 Hz",
            ));
        }
        if self.max_order > 40 || self.entry_order > 40 {
            return Err(Error::config(
                "max_order",
                self.max_order.max(self.entry_order),
                "at most 40",
            ));
        }
        if !(self.max_len_s > 0.0 && self.max_len_s <= 30.0) {
            return Err(Error::config(
                "max_len_s",
                self.max_len_s,
                "must be in (0, 30] seconds",
            ));
        }
        if !(self.speed_of_sound > 100.0 && self.speed_of_sound < 2_000.0) {
            return Err(Error::config(
                "speed_of_sound",
                self.speed_of_sound,
                "must be in (100, 2000) m/s",
            ));
        }
        if !(self.head_radius_m > 0.0 && self.head_radius_m < 0.5) {
            return Err(Error::config(
                "head_radius_m",
                self.head_radius_m,
                "must be in (0, 0.5) m",
            ));
        }
        Ok(RirRenderer {
            config: *self,
            plans: FftPlans::new(),
            tables: Vec::new(),
        })
    }
}

/// Renders impulse responses; keeps FFT plans between calls.
pub struct RirRenderer {
    config: RirConfig,
    /// FFT plans by length (bits independent of the renderer's history).
    plans: FftPlans,
    /// Kernel and mask tables by FFT length, reused between calls (a few lengths at most).
    tables: Vec<SynthTables>,
}

impl std::fmt::Debug for RirRenderer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RirRenderer")
            .field("config", &self.config)
            .finish_non_exhaustive()
    }
}

/// Positions closer than this to a wall, floor or ceiling are rejected (metres).
pub const POSITION_CLEARANCE_M: f64 = 0.01;

/// The near field: an arrival's 1/r spreading uses at least this distance (metres). A source
/// standing where the listener stands (the agent on the goal node, source and ears at one
/// height, as SoundSpaces renders node to node) is heard as if 0.1 m from the head's centre,
/// just outside Brown and Duda's 8.75 cm head: its direct sound is 20 dB above its level at
/// 1 m (one grid step away), instead of the 60 dB a 1 mm clamp would give. Such an arrival has
/// no direction: the head model hears it alike at both ears (90° from each ear's axis) at every
/// heading; its reflections still arrive from their directions.
pub const MIN_SOURCE_DISTANCE_M: f64 = 0.1;

impl RirRenderer {
    fn ensure_tables(&mut self, fs: f64, fft_len: usize) {
        if !self.tables.iter().any(|t| t.matches(fs, fft_len)) {
            if self.tables.len() >= 8 {
                self.tables.remove(0);
            }
            self.tables.push(SynthTables::new(fs, fft_len));
        }
    }

    /// The settings.
    pub fn config(&self) -> &RirConfig {
        &self.config
    }

    /// The impulse response from `source` to a receiver at `receiver` facing `heading_deg`.
    ///
    /// # Errors
    /// Plan errors ([`FloorPlan::validate`]), a source or receiver that is not finite, outside
    /// every room or inside a wall, and a non-finite heading.
    pub fn render(
        &mut self,
        plan: &FloorPlan,
        source: Vec3,
        receiver: Vec3,
        heading_deg: f64,
    ) -> Result<AudioBuffer> {
        plan.validate()?;
        let rs = plan.locate("source", source, POSITION_CLEARANCE_M)?;
        let rr = plan.locate("receiver", receiver, POSITION_CLEARANCE_M)?;
        if !heading_deg.is_finite() {
            return Err(Error::config("heading", heading_deg, "must be finite"));
        }
        let cfg = self.config;
        let c = cfg.speed_of_sound;
        let fs = cfg.sample_rate.hz();
        let room = &plan.rooms[rr];
        let corner = Vec3::new(room.min[0], room.min[1], 0.0);
        let size = Vec3::new(room.size_x(), room.size_y(), room.height_m);
        let alphas = [
            &room.wall,
            &room.wall,
            &room.wall,
            &room.wall,
            &room.floor,
            &room.ceiling,
        ]
        .map(|m| plan.absorption(m));
        let mut betas: SurfaceBetas = [[0.0; 6]; 6];
        for (s, a) in alphas.into_iter().enumerate() {
            let a = a?;
            betas[s] = a.map(|a| (1.0 - a).sqrt());
        }
        let t60 = eyring_t60(plan, rr, c)?;
        let volume = room.volume_m3();
        let head = Head::new(heading_deg, cfg.head_radius_m, c);
        // Diffuse-field energy per sample of the image method with amplitude-1/r sources.
        let level = (4.0 * std::f64::consts::PI * c / (volume * fs)).sqrt();
        let rcv_local = receiver - corner;

        let mut arrivals: Vec<(f64, [f64; 6], Vec3)> = Vec::new();
        let mut tails: Vec<TailSegment> = Vec::new();
        for ps in path_sources(plan, rs, rr, source, receiver, c)? {
            let order = if ps.pre_len_m == 0.0 {
                cfg.max_order
            } else {
                cfg.entry_order
            };
            let mut b = betas;
            if let Some(s) = ps.open_surface {
                b[s] = [0.0; 6];
            }
            let mut local = Vec::new();
            let next = box_images(size, ps.position - corner, rcv_local, &b, order, |im| {
                if im.beta.iter().any(|&x| x > 0.0) {
                    let r = im.position.distance(rcv_local);
                    let len = ps.pre_len_m + r;
                    let gain: [f64; 6] = std::array::from_fn(|k| {
                        ps.gain[k] * im.beta[k] / len.max(MIN_SOURCE_DISTANCE_M)
                    });
                    local.push((len / c, gain, (im.position - rcv_local).normalized()));
                }
            });
            if cfg.tail {
                let start_s = (ps.pre_len_m + next) / c;
                local.retain(|a| a.0 < start_s);
                let emit_s = ps.pre_len_m / c;
                // The complete image set's energy just after the set ends, from a set of twice
                // the order (energies only, nothing rendered).
                let mut bins = [[0.0_f64; 6]; CONTINUITY_BINS];
                let complete_m = box_images(
                    size,
                    ps.position - corner,
                    rcv_local,
                    &b,
                    2 * order.max(1),
                    |im| {
                        let len = ps.pre_len_m + im.position.distance(rcv_local);
                        let bin = ((len / c - start_s) / CONTINUITY_BIN_S).floor();
                        if (0.0..CONTINUITY_BINS as f64).contains(&bin) {
                            for (e, (&g, &beta)) in bins[bin as usize]
                                .iter_mut()
                                .zip(ps.gain.iter().zip(&im.beta))
                            {
                                *e += (g * beta / len.max(MIN_SOURCE_DISTANCE_M)).powi(2);
                            }
                        }
                    },
                );
                let complete_until = (ps.pre_len_m + complete_m) / c;
                let gain = continuity_gain(
                    &bins,
                    start_s,
                    complete_until,
                    emit_s,
                    &ps.gain,
                    &t60,
                    level,
                    fs,
                );
                tails.push(TailSegment {
                    start_s,
                    emit_s,
                    gain,
                });
            }
            arrivals.extend(local);
        }
        let last_arrival = arrivals.iter().map(|a| a.0).fold(0.0, f64::max);
        let t_end = if cfg.tail {
            let t60_max = t60.iter().copied().fold(0.0, f64::max);
            tails
                .iter()
                .map(|t| t.emit_s + t60_max)
                .fold(last_arrival, f64::max)
        } else {
            last_arrival + 2.0 * cfg.head_radius_m / c + 0.005
        };
        let n = ((t_end.min(cfg.max_len_s) * fs).ceil() as usize).max(16);
        let n_channels = match cfg.receiver {
            ReceiverModel::Omni => 1,
            ReceiverModel::Binaural => 2,
        };
        // Arrivals and tail are synthesised apart: the arrivals need amplitude crossovers over a
        // short buffer, the tail power crossovers over the whole response. FFT lengths are
        // multiples of the largest band decimation, with room for the masks' ringing.
        let fft_len_for = |len: usize| {
            MAX_DECIMATION * next_fast_len((len + len / 8 + 64).div_ceil(MAX_DECIMATION))
        };
        let margin = 2.0 * cfg.head_radius_m / c + 0.005;
        let n_early = (((last_arrival + margin) * fs).ceil() as usize).clamp(16, n);
        let early_len = MAX_DECIMATION
            * fft_len_for(n_early)
                .div_ceil(MAX_DECIMATION)
                .next_power_of_two();
        self.ensure_tables(fs, early_len);
        let mut early =
            BandBuffers::new(tables_for(&self.tables, fs, early_len), n_channels, n_early);
        for (delay, gain, dir) in &arrivals {
            match cfg.receiver {
                ReceiverModel::Omni => early.add_arrival(0, *delay, gain),
                ReceiverModel::Binaural => {
                    for (ch, ear) in [Ear::Left, Ear::Right].into_iter().enumerate() {
                        let (extra, shadow) = head.ear(*dir, ear);
                        let g: [f64; 6] = std::array::from_fn(|k| gain[k] * shadow[k]);
                        early.add_arrival(ch, delay + extra, &g);
                    }
                }
            }
        }
        let mut channels = early.finish(Mix::Coherent, &mut self.plans);
        for c in &mut channels {
            c.resize(n, 0.0);
        }
        if !tails.is_empty() {
            let tail_len = fft_len_for(n);
            self.ensure_tables(fs, tail_len);
            let mut diffuse =
                BandBuffers::new(tables_for(&self.tables, fs, tail_len), n_channels, n);
            for (i, seg) in tails.iter().enumerate() {
                for ch in 0..n_channels {
                    let seed = avn_core::seed::derive(
                        avn_core::seed::derive(cfg.seed, i as u64),
                        ch as u64,
                    );
                    diffuse.add_tail(ch, seed, seg, &t60, level);
                }
            }
            for (out, tail) in channels
                .iter_mut()
                .zip(diffuse.finish(Mix::Diffuse, &mut self.plans))
            {
                out.iter_mut().zip(&tail).for_each(|(o, t)| *o += t);
            }
        }
        Ok(AudioBuffer::new(cfg.sample_rate, channels)?)
    }
}

fn tables_for(tables: &[SynthTables], fs: f64, fft_len: usize) -> &SynthTables {
    tables
        .iter()
        .find(|t| t.matches(fs, fft_len))
        .expect("ensure_tables made it")
}

/// Width of the time bins in which the image energy after the image set's end is gathered.
const CONTINUITY_BIN_S: f64 = 0.001;
/// Number of bins: at most 20 ms are matched.
const CONTINUITY_BINS: usize = 20;

/// The tail gain per band that makes the tail's energy over the first milliseconds after
/// `start_s` equal that of the complete image set there (`bins`: energy per 1 ms bin after
/// `start_s`, complete up to `complete_until`; at least one bin is used).
///
/// The statistical level (`4πc / (V f_s)` per sample) assumes a diffuse field; in a box the
/// image energy decays more slowly than Eyring's exponential at first (images along the axes
/// meet few walls), and sits several dB above the statistical value by the time the image set
/// ends. Matching the energies there makes the response continuous; the decay after it is
/// Eyring's. With no image energy in the window the statistical level stands.
#[allow(clippy::too_many_arguments)] // One private helper of `render`; its inputs are its locals.
fn continuity_gain(
    bins: &[[f64; 6]; CONTINUITY_BINS],
    start_s: f64,
    complete_until: f64,
    emit_s: f64,
    path_gain: &[f64; 6],
    t60: &[f64; 6],
    level: f64,
    fs: f64,
) -> [f64; 6] {
    let n_bins = (((complete_until - start_s) / CONTINUITY_BIN_S).floor() as usize)
        .clamp(1, CONTINUITY_BINS);
    let to = start_s + n_bins as f64 * CONTINUITY_BIN_S;
    std::array::from_fn(|b| {
        let image_energy: f64 = bins[..n_bins].iter().map(|e| e[b]).sum();
        // The window's integral of the statistical energy per second,
        // level² · f_s · g² · e^{−13.8 (t − emit)/T60}.
        let k = 13.815_51 / t60[b];
        let decay = (-k * (start_s - emit_s)).exp() - (-k * (to - emit_s)).exp();
        let stat = level * level * fs * path_gain[b].powi(2) * decay / k;
        if image_energy > 0.0 && stat > 0.0 {
            path_gain[b] * (image_energy / stat).sqrt()
        } else {
            path_gain[b]
        }
    })
}

/// The Eyring reverberation time per octave band of room `room` of `plan`, seconds:
/// `T60 = 24 ln 10 · V / (c · (−S ln(1 − ᾱ)))` with `ᾱ` the area-weighted absorption
/// (C. F. Eyring, "Reverberation time in 'dead' rooms", JASA 1, 1930).
///
/// # Errors
/// [`avn_core::Error::UnknownMaterial`] (wrapped) for a room material not in the plan.
pub fn eyring_t60(plan: &FloorPlan, room: usize, speed_of_sound: f64) -> Result<[f64; 6]> {
    let r = &plan.rooms[room];
    let (x, y, z) = (r.size_x(), r.size_y(), r.height_m);
    let surfaces = [
        (&r.wall, 2.0 * (x + y) * z),
        (&r.floor, x * y),
        (&r.ceiling, x * y),
    ];
    let area: f64 = surfaces.iter().map(|s| s.1).sum();
    let mut out = [0.0; 6];
    for (b, o) in out.iter_mut().enumerate() {
        let mut aa = 0.0;
        for (m, s) in &surfaces {
            aa += s * plan.absorption(m)?[b];
        }
        let mean = (aa / area).clamp(1e-6, 0.999_999);
        *o = 24.0 * std::f64::consts::LN_10 * x * y * z
            / (speed_of_sound * -area * (1.0 - mean).ln());
    }
    Ok(out)
}
