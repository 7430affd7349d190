//! The procedural sound catalog: 102 named one-second sounds in 17 families, with a split.

use avn_core::SampleRate;

use super::dsp::Noise;
use super::loudness::{fill_second, normalise_active_rms};
use super::synth;
use super::{SoundSet, Split};
use crate::{Error, Result};

type Synth = fn(usize, f32, usize, &mut Noise) -> Vec<f32>;

struct Family {
    name: &'static str,
    split: Split,
    synth: Synth,
    sounds: &'static [&'static str],
}

/// The catalog's table. Families never straddle splits, so the test sounds are unheard in the
/// strong sense: no training sound comes from a test family. Sizes follow SoundSpaces' 102
/// sounds split 73 / 11 / 18; `telephone` is a training sound and the heard-setting sound.
const FAMILIES: &[Family] = &[
    Family {
        name: "telephone",
        split: Split::Train,
        synth: synth::telephone,
        sounds: &[
            "telephone",
            "phone_uk",
            "phone_sit",
            "phone_busy",
            "phone_warble",
            "phone_digital",
            "phone_dtmf",
        ],
    },
    Family {
        name: "alarm",
        split: Split::Train,
        synth: synth::alarm,
        sounds: &[
            "alarm_smoke",
            "beep_microwave",
            "alarm_clock",
            "beep_reversing",
            "alarm_car",
            "beep_watch",
        ],
    },
    Family {
        name: "siren",
        split: Split::Train,
        synth: synth::siren,
        sounds: &[
            "siren_wail",
            "siren_yelp",
            "siren_hilo",
            "siren_rise",
            "siren_fall",
            "siren_phaser",
        ],
    },
    Family {
        name: "voice",
        split: Split::Train,
        synth: synth::vowel,
        sounds: &[
            "voice_a", "voice_i", "voice_u", "voice_e", "voice_er", "voice_ae",
        ],
    },
    Family {
        name: "plucked",
        split: Split::Train,
        synth: synth::plucked,
        sounds: &[
            "guitar_e2",
            "guitar_a2",
            "guitar_g3",
            "guitar_e4",
            "harp_c5",
            "harp_a5",
        ],
    },
    Family {
        name: "bowed",
        split: Split::Train,
        synth: synth::bowed,
        sounds: &[
            "cello_c2",
            "cello_c3",
            "viola_a3",
            "violin_a4",
            "violin_e5",
            "violin_b5",
        ],
    },
    Family {
        name: "bird",
        split: Split::Train,
        synth: synth::bird,
        sounds: &[
            "bird_sweep",
            "bird_trill",
            "bird_twotone",
            "bird_whip",
            "bird_warble",
            "bird_cuckoo",
        ],
    },
    Family {
        name: "engine",
        split: Split::Train,
        synth: synth::engine,
        sounds: &[
            "engine_idle",
            "engine_truck",
            "engine_motorbike",
            "generator",
            "engine_boat",
            "engine_rev",
        ],
    },
    Family {
        name: "fan",
        split: Split::Train,
        synth: synth::fan,
        sounds: &[
            "fan_ceiling",
            "fan_desk",
            "fan_vacuum",
            "hairdryer",
            "fan_air_conditioner",
            "fan_computer",
        ],
    },
    Family {
        name: "water",
        split: Split::Train,
        synth: synth::water,
        sounds: &[
            "water_stream",
            "water_drip",
            "water_faucet",
            "water_boiling",
            "water_shower",
            "water_pouring",
        ],
    },
    Family {
        name: "knock",
        split: Split::Train,
        synth: synth::knock,
        sounds: &[
            "knock_door",
            "knock_table",
            "clank_pipe",
            "clink_glass",
            "knock_woodblock",
            "thump_floor",
        ],
    },
    Family {
        name: "footsteps",
        split: Split::Train,
        synth: synth::footsteps,
        sounds: &[
            "steps_walk",
            "steps_run",
            "steps_heels",
            "steps_stairs",
            "steps_gravel",
            "steps_squeaky",
        ],
    },
    Family {
        name: "wind",
        split: Split::Val,
        synth: synth::wind,
        sounds: &[
            "wind_howl",
            "wind_gust",
            "wind_whistle",
            "wind_breeze",
            "wind_storm",
            "wind_draft",
        ],
    },
    Family {
        name: "bell",
        split: Split::Val,
        synth: synth::bell,
        sounds: &[
            "bell_church",
            "bell_hand",
            "bell_bicycle",
            "bell_small",
            "bell_chime",
        ],
    },
    Family {
        name: "dog",
        split: Split::Test,
        synth: synth::bark,
        sounds: &[
            "dog_small",
            "dog_medium",
            "dog_large",
            "dog_terrier",
            "dog_hound",
            "dog_puppy",
        ],
    },
    Family {
        name: "rain",
        split: Split::Test,
        synth: synth::rain,
        sounds: &[
            "rain_roof",
            "rain_window",
            "rain_drizzle",
            "rain_downpour",
            "hail",
            "thunder",
        ],
    },
    Family {
        name: "mechanism",
        split: Split::Test,
        synth: synth::mechanism,
        sounds: &[
            "clock_tick",
            "typing",
            "keys_jingle",
            "ratchet",
            "sewing_machine",
            "helicopter",
        ],
    },
];

/// Seed of the catalog: the sounds are a function of their name, this constant and the rate.
const CATALOG_SEED: u64 = 0x0AF5_0102;

/// One sound of the catalog.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct CatalogEntry {
    /// Unique name, e.g. `"telephone"`.
    pub name: &'static str,
    /// Family, e.g. `"telephone"`, `"bird"`; every sound of a family is in one split.
    pub family: &'static str,
    /// Which split the sound belongs to.
    pub split: Split,
}

/// The procedural catalog of one-second source sounds (a stand-in for SoundSpaces' 102 clips).
///
/// Every sound is a deterministic function of its name and the sample rate, never silent, and
/// made comparable the way SoundSpaces' clips are: a sparse one-shot is repeated until it fills
/// half its second ([`loudness::fill_second`](super::loudness::fill_second)), and every sound's
/// active-segment RMS is [`TARGET_ACTIVE_RMS_DBFS`](super::loudness::TARGET_ACTIVE_RMS_DBFS)
/// with its peak at most 1, so that level alone does not tell the sounds (or the splits) apart. See `FAMILIES` in the source for the table; `avn sounds list` prints it.
#[derive(Clone, Copy, Debug, Default)]
pub struct Catalog;

impl Catalog {
    /// Every entry, families in table order.
    pub fn entries(&self) -> impl Iterator<Item = CatalogEntry> {
        FAMILIES.iter().flat_map(|f| {
            f.sounds.iter().map(|&name| CatalogEntry {
                name,
                family: f.name,
                split: f.split,
            })
        })
    }

    /// The entry of `name`.
    ///
    /// # Errors
    /// [`Error::UnknownSound`] for a name not in the catalog.
    pub fn entry(&self, name: &str) -> Result<CatalogEntry> {
        self.entries()
            .find(|e| e.name == name)
            .ok_or_else(|| Error::UnknownSound {
                name: name.into(),
                source_desc: "the procedural catalog".into(),
            })
    }

    /// The names of one split, in table order.
    pub fn names(&self, split: Split) -> Vec<&'static str> {
        self.entries()
            .filter(|e| e.split == split)
            .map(|e| e.name)
            .collect()
    }

    /// The family names, in table order.
    pub fn families(&self) -> Vec<&'static str> {
        FAMILIES.iter().map(|f| f.name).collect()
    }

    /// Synthesises one second of `name` at `sample_rate`.
    ///
    /// # Errors
    /// [`Error::UnknownSound`] for a name not in the catalog.
    pub fn render(&self, name: &str, sample_rate: SampleRate) -> Result<Vec<f32>> {
        let (family, idx) = FAMILIES
            .iter()
            .find_map(|f| f.sounds.iter().position(|&s| s == name).map(|i| (f, i)))
            .ok_or_else(|| Error::UnknownSound {
                name: name.into(),
                source_desc: "the procedural catalog".into(),
            })?;
        let sr = sample_rate.0 as f32;
        let n = sample_rate.0 as usize;
        let mut rng = Noise::new(avn_core::seed::derive_named(CATALOG_SEED, name));
        let mut x = (family.synth)(idx, sr, n, &mut rng);
        x.resize(n, 0.0);
        let mut x = fill_second(&x, sample_rate.0);
        normalise_active_rms(&mut x, sample_rate.0);
        Ok(x)
    }

    /// The sounds of `names`, rendered at `sample_rate`, as a [`SoundSet`].
    ///
    /// # Errors
    /// [`Error::UnknownSound`] for a name not in the catalog, [`Error::EmptySoundSet`] for no names.
    pub fn sound_set<S: AsRef<str>>(
        &self,
        names: &[S],
        sample_rate: SampleRate,
    ) -> Result<SoundSet> {
        let sounds = names
            .iter()
            .map(|n| Ok((n.as_ref().to_owned(), self.render(n.as_ref(), sample_rate)?)))
            .collect::<Result<Vec<_>>>()?;
        SoundSet::new(sample_rate, sounds)
    }

    /// The whole split, rendered at `sample_rate`.
    ///
    /// # Errors
    /// As [`Catalog::sound_set`] (never for the built-in table).
    pub fn split_set(&self, split: Split, sample_rate: SampleRate) -> Result<SoundSet> {
        self.sound_set(&self.names(split), sample_rate)
    }
}
