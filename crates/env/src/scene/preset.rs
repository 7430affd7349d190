//! World presets: grid size, sample rate and the size of the homes.

use avn_core::SampleRate;

/// A world preset, after the two SoundSpaces datasets.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Preset {
    /// Matterport3D-like: 1 m grid, 16 kHz audio, larger homes. The CPU default.
    #[serde(rename = "mp3d-like")]
    MpLike,
    /// Replica-like: 0.5 m grid, 44.1 kHz audio, smaller homes.
    ReplicaLike,
    /// MP3D-like audio and grid (1 m, 16 kHz) in compact homes of 2–4 rooms: the world of the
    /// CPU training preset, where a 30-minute budget sees enough successful episodes to learn.
    Compact,
}

impl Preset {
    /// The numbers behind the preset.
    pub fn params(self) -> PresetParams {
        match self {
            Self::MpLike => PresetParams {
                grid_m: 1.0,
                sample_rate: SampleRate(16_000),
                outline_cells: ((9, 16), (7, 12)),
                rooms: (3, 8),
                min_room_cells: 3,
                height_m: (2.5, 3.0),
                door_width_m: (0.9, 1.1),
                agent_radius_m: 0.2,
            },
            Self::ReplicaLike => PresetParams {
                grid_m: 0.5,
                sample_rate: SampleRate(44_100),
                outline_cells: ((12, 20), (10, 16)),
                rooms: (2, 5),
                min_room_cells: 5,
                height_m: (2.4, 2.8),
                door_width_m: (0.8, 1.0),
                agent_radius_m: 0.15,
            },
            Self::Compact => PresetParams {
                outline_cells: ((6, 9), (5, 8)),
                rooms: (2, 4),
                ..Self::MpLike.params()
            },
        }
    }

    /// The preset's name as written in configs (`mp3d-like`, `replica-like`).
    pub fn as_str(self) -> &'static str {
        match self {
            Self::MpLike => "mp3d-like",
            Self::ReplicaLike => "replica-like",
            Self::Compact => "compact",
        }
    }
}

impl std::str::FromStr for Preset {
    type Err = crate::Error;
    fn from_str(s: &str) -> crate::Result<Self> {
        match s {
            "mp3d-like" => Ok(Self::MpLike),
            "replica-like" => Ok(Self::ReplicaLike),
            "compact" => Ok(Self::Compact),
            _ => Err(crate::Error::InvalidConfig {
                name: "preset",
                value: s.into(),
                reason: "must be mp3d-like, replica-like or compact",
            }),
        }
    }
}

/// The numbers of a [`Preset`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PresetParams {
    /// Navigation grid spacing and forward step, metres (SoundSpaces: 1.0 MP3D, 0.5 Replica).
    pub grid_m: f64,
    /// Audio sample rate (SoundSpaces: 16 kHz MP3D, 44.1 kHz Replica).
    pub sample_rate: SampleRate,
    /// Home outline in grid cells: `((min, max) along x, (min, max) along y)`, inclusive.
    pub outline_cells: ((u32, u32), (u32, u32)),
    /// Number of rooms, inclusive range.
    pub rooms: (u32, u32),
    /// Smallest room side, in cells.
    pub min_room_cells: u32,
    /// Ceiling height range, metres.
    pub height_m: (f64, f64),
    /// Door width range, metres.
    pub door_width_m: (f64, f64),
    /// The agent's radius for the navigation graph, metres.
    pub agent_radius_m: f64,
}
