//! The WAV reader on arbitrary bytes: an error or audio that is finite, non-empty, with 1 or 2
//! channels of equal length at a rate in 1 Hz – 384 kHz; never a panic or an abort.
#![no_main]

use avn::acoustics::{ChannelRule, read_wav};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let path = avn_fuzz::scratch_file("in.wav", data);
    if let Ok(audio) = read_wav(&path, ChannelRule::MonoOrStereo) {
        let rate = audio.sample_rate().0;
        assert!((1..=avn::core::limits::MAX_SAMPLE_RATE_HZ).contains(&rate));
        assert!((1..=2).contains(&audio.n_channels()) && audio.n_frames() > 0);
        assert!(audio.channels().iter().flatten().all(|v| v.is_finite()));
    }
});
