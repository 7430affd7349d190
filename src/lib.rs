//! # avn: audio-visual navigation research in Rust
//!
//! avn implements AFSO (Audio Feature Similarity Optimisation, Mao et al., "Towards Generalisable
//! Audio Representations for Audio-Visual Navigation", CVPR 2022 workshop) on top of the two
//! standard agents of the field, AV-NAV and AV-WaN, with an embedded simulator that needs no
//! dataset download, and with readers for the real SoundSpaces data.
//!
//! This crate is the facade: it re-exports the library crates, holds the `avn` command-line
//! tool, the examples, the benchmarks and the cross-crate tests. The logic lives in the crates:
//!
//! | crate | re-exported as | what it holds |
//! |---|---|---|
//! | `avn-core` | [`core`](mod@core) | audio buffers, units, seeds |
//! | `avn-acoustics` | [`acoustics`] | spectrogram, FFT convolution, WAV, resampling |
//! | `avn-augment` | [`augment`] | sound augmentation (reversal, mix-up) |
//! | `avn-env` | [`env`](mod@env) | scenes, the AudioGoal task, sensors, metrics |
//! | `avn-models` | [`models`] | encoders and policies (burn) |
//! | `avn-contrastive` | [`contrastive`] | InfoNCE and the AFSO loss (burn) |
//! | `avn-rl` | [`rl`] | PPO, trainer, evaluation (burn) |
//!
//! **Layering.** The facade is the top layer; it may depend on every crate and nothing depends
//! on it (see `ARCHITECTURE.md`).
//!
//! ```
//! use avn::prelude::*;
//!
//! let plan = SpectrogramConfig::default().build(16_000)?;
//! let silence = vec![vec![0.0_f32; 16_000]; 2];
//! assert_eq!(plan.process(&silence).shape(), [2, 65, 26]);
//! # Ok::<(), avn::acoustics::Error>(())
//! ```

pub use avn_acoustics as acoustics;
pub use avn_augment as augment;
pub use avn_contrastive as contrastive;
pub use avn_core as core;
pub use avn_env as env;
pub use avn_models as models;
pub use avn_rl as rl;

pub mod experiment;
pub mod malloc;
pub mod plot;
pub mod report;
pub mod train;
pub mod video;

/// The names most programs need, in one `use avn::prelude::*;`.
pub mod prelude {
    pub use avn_acoustics::sources::{Catalog, SoundBank, SoundId, SoundSet, Split};
    pub use avn_acoustics::{
        ChannelRule, Convolver, FirstNPlan, PadMode, RirSpectrum, Spectrogram, SpectrogramConfig,
        SpectrogramPlan, StftConfig, read_wav, resample, write_wav,
    };
    pub use avn_augment::{AfsoSampler, AfsoSamplerConfig, MixUp, Reverse};
    pub use avn_core::{AudioBuffer, SampleRate};
}
