#![doc = include_str!("../README.md")]

mod convolver;
mod error;
mod fast_log;
mod fft_len;
mod fft_plans;
mod resample;
pub mod rir;
pub mod sources;
mod spectrogram;
mod stft;
mod wav;

pub use convolver::{ConvScratch, Convolver, FirstNPlan, RirSpectrum, SourceSpectrum};
pub use error::{Error, Result};
pub use fft_len::next_fast_len;
pub use fft_plans::FftPlans;
pub use resample::{ResamplerConfig, resample, resample_with};
pub use rir::{ReceiverModel, RirConfig, RirRenderer};
pub use sources::{Catalog, SoundId, SoundSet, Source, SourceSampler, Split};
pub use spectrogram::{Spectrogram, SpectrogramConfig, SpectrogramPlan, SpectrogramScratch};
pub use stft::{PadMode, Stft, StftConfig, StftScratch};
pub use wav::{ChannelRule, read_wav, write_wav};
