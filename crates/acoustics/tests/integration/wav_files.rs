//! WAV reading and writing, with real bad files.

use std::path::Path;

use avn_acoustics::{ChannelRule, Error, read_wav, resample, write_wav};
use avn_core::{AudioBuffer, SampleRate};

fn write_int(path: &Path, channels: u16, rate: u32, bits: u16, frames: usize) {
    let spec = hound::WavSpec {
        channels,
        sample_rate: rate,
        bits_per_sample: bits,
        sample_format: hound::SampleFormat::Int,
    };
    let mut w = hound::WavWriter::create(path, spec).unwrap();
    let full = (1_i64 << (bits - 1)) - 1;
    for i in 0..frames * usize::from(channels) {
        let v = ((i % 7) as i64 - 3) * full / 4;
        w.write_sample(v as i32).unwrap();
    }
    w.finalize().unwrap();
}

#[test]
fn reads_int_and_float_formats() {
    let dir = tempfile::tempdir().unwrap();
    for bits in [8, 16, 24, 32] {
        let p = dir.path().join(format!("i{bits}.wav"));
        write_int(&p, 2, 16_000, bits, 100);
        let a = read_wav(&p, ChannelRule::Stereo).unwrap();
        assert_eq!(
            (a.n_channels(), a.n_frames(), a.sample_rate()),
            (2, 100, SampleRate(16_000))
        );
        // Sample 0 of channel 0 is −3/4 of full scale, sample 0 of channel 1 is −2/4.
        assert!(
            (a.channel(0)[0] + 0.75).abs() < 2e-2,
            "{bits} bit: {}",
            a.channel(0)[0]
        );
        assert!(
            (a.channel(1)[0] + 0.5).abs() < 2e-2,
            "{bits} bit: {}",
            a.channel(1)[0]
        );
    }
    let p = dir.path().join("f32.wav");
    let audio = AudioBuffer::new(
        SampleRate(44_100),
        vec![vec![0.25, -1.0, 0.5], vec![0.0, 0.125, 1.0]],
    )
    .unwrap();
    write_wav(&p, &audio).unwrap();
    assert_eq!(read_wav(&p, ChannelRule::Any).unwrap(), audio);
}

fn err_of(bytes: &[u8], rule: ChannelRule) -> (Error, String) {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("bad.wav");
    std::fs::write(&p, bytes).unwrap();
    let e = read_wav(&p, rule).unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("bad.wav"), "error should name the file: {msg}");
    (e, msg)
}

fn valid_bytes(channels: u16, rate: u32, frames: usize) -> Vec<u8> {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("ok.wav");
    write_int(&p, channels, rate, 16, frames);
    std::fs::read(p).unwrap()
}

#[test]
fn not_a_wav() {
    let (e, msg) = err_of(b"this is a text file, not audio\n", ChannelRule::Any);
    assert!(matches!(e, Error::Wav { .. }), "{msg}");
}

#[test]
fn truncated_wav() {
    let bytes = valid_bytes(2, 16_000, 1_000);
    let (e, msg) = err_of(&bytes[..bytes.len() / 2], ChannelRule::Stereo);
    assert!(matches!(e, Error::Wav { .. }), "{msg}");
    let (e, _) = err_of(&bytes[..30], ChannelRule::Stereo);
    assert!(matches!(e, Error::Wav { .. }));
}

#[test]
fn zero_samples() {
    let (e, msg) = err_of(&valid_bytes(1, 16_000, 0), ChannelRule::Any);
    assert!(matches!(e, Error::Empty { .. }), "{msg}");
}

#[test]
fn too_many_channels_for_stereo() {
    let (e, msg) = err_of(&valid_bytes(3, 16_000, 10), ChannelRule::Stereo);
    assert!(matches!(e, Error::ChannelCount { got: 3, .. }), "{msg}");
    assert!(msg.contains("3 channels, expected 2"), "{msg}");
    assert!(read_wav_ok(&valid_bytes(3, 16_000, 10), ChannelRule::Any));
}

fn read_wav_ok(bytes: &[u8], rule: ChannelRule) -> bool {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("x.wav");
    std::fs::write(&p, bytes).unwrap();
    read_wav(&p, rule).is_ok()
}

#[test]
fn zero_sample_rate() {
    let mut bytes = valid_bytes(1, 16_000, 10);
    // The canonical 44-byte header stores the sample rate at bytes 24..28.
    assert_eq!(&bytes[24..28], &16_000_u32.to_le_bytes());
    // The byte rate (bytes 28..32) must stay consistent with it, or the decoder refuses earlier.
    bytes[24..32].copy_from_slice(&[0; 8]);
    let (e, msg) = err_of(&bytes, ChannelRule::Any);
    assert!(matches!(e, Error::ZeroSampleRate { .. }), "{msg}");
    assert!(msg.ends_with("sample rate is 0 Hz"), "{msg}");
}

#[test]
fn missing_file() {
    let e = read_wav("no/such/file.wav", ChannelRule::Any).unwrap_err();
    assert!(matches!(e, Error::Io { .. }));
    assert!(e.to_string().contains("no/such/file.wav"));
}

#[test]
fn resamples_44k_clip_to_16k() {
    // A 1 kHz tone keeps its frequency and level through 44.1 → 16 kHz.
    let tone: Vec<f32> = (0..44_100)
        .map(|i| (2.0 * std::f32::consts::PI * 1_000.0 * i as f32 / 44_100.0).sin() * 0.5)
        .collect();
    let audio = AudioBuffer::mono(SampleRate(44_100), tone).unwrap();
    let out = resample(&audio, SampleRate(16_000)).unwrap();
    assert_eq!(
        (out.n_frames(), out.sample_rate()),
        (16_000, SampleRate(16_000))
    );
    let x = out.channel(0);
    let mut max_err = 0.0_f32;
    for (i, &v) in x.iter().enumerate().take(15_000).skip(1_000) {
        let want = (2.0 * std::f32::consts::PI * 1_000.0 * i as f32 / 16_000.0).sin() * 0.5;
        max_err = max_err.max((v - want).abs());
    }
    if max_err >= 1e-3 {
        let best = (-40..=40)
            .map(|d| {
                let e = (1_000..15_000)
                    .map(|i| {
                        let want =
                            (2.0 * std::f32::consts::PI * 1_000.0 * (i as f32 + d as f32 / 10.0)
                                / 16_000.0)
                                .sin()
                                * 0.5;
                        (x[i] - want).abs()
                    })
                    .fold(0.0_f32, f32::max);
                (d, e)
            })
            .min_by(|a, b| a.1.total_cmp(&b.1));
        panic!("aligned tone error {max_err}; best delay (tenths of a sample, error) {best:?}");
    }
    assert_eq!(resample(&out, SampleRate(16_000)).unwrap(), out);
}

#[test]
fn a_sample_rate_above_the_limit_is_refused_before_reading() {
    let mut bytes = valid_bytes(1, 16_000, 10);
    let hz: u32 = 2_000_000_000;
    bytes[24..28].copy_from_slice(&hz.to_le_bytes());
    // Byte rate = rate × block align (2 bytes, mono 16-bit), kept consistent.
    bytes[28..32].copy_from_slice(&(hz * 2).to_le_bytes());
    let (e, msg) = err_of(&bytes, ChannelRule::Any);
    assert!(
        matches!(
            e,
            Error::SampleRateTooHigh {
                hz: 2_000_000_000,
                ..
            }
        ),
        "{msg}"
    );
    assert!(read_wav_ok(&valid_bytes(1, 384_000, 10), ChannelRule::Any));
}

#[test]
fn nan_and_infinite_samples_are_refused_naming_where() {
    let dir = tempfile::tempdir().unwrap();
    for (i, bad) in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY]
        .into_iter()
        .enumerate()
    {
        let p = dir.path().join(format!("bad{i}.wav"));
        let mut left = vec![0.1_f32; 50];
        let right = left.clone();
        left[37] = bad;
        write_wav(
            &p,
            &AudioBuffer::new(SampleRate(16_000), vec![right, left]).unwrap(),
        )
        .unwrap();
        let e = read_wav(&p, ChannelRule::Stereo).unwrap_err();
        let msg = e.to_string();
        assert!(
            matches!(
                e,
                Error::NonFiniteSample {
                    channel: 1,
                    index: 37,
                    ..
                }
            ),
            "{msg}"
        );
        assert!(msg.contains(&format!("bad{i}.wav")), "{msg}");
    }
}

/// Finite samples too large to convolve (3e38 and 1e36 made all-NaN output before) are refused
/// naming the file and the sample; ±1000 (60 dB above full scale) is the limit.
#[test]
fn samples_beyond_the_magnitude_limit_are_refused_naming_where() {
    let dir = tempfile::tempdir().unwrap();
    for (i, bad) in [3e38_f32, 1e36, -1000.5].into_iter().enumerate() {
        let p = dir.path().join(format!("huge{i}.wav"));
        let mut x = vec![0.1_f32; 40];
        x[21] = bad;
        write_wav(&p, &AudioBuffer::new(SampleRate(16_000), vec![x]).unwrap()).unwrap();
        let e = read_wav(&p, ChannelRule::Any).unwrap_err();
        let msg = e.to_string();
        assert!(
            matches!(
                e,
                Error::SampleTooLarge {
                    index: 21,
                    channel: 0,
                    ..
                }
            ),
            "{msg}"
        );
        assert!(msg.contains(&format!("huge{i}.wav")), "{msg}");
    }
    let p = dir.path().join("loud.wav");
    let x = vec![1000.0_f32, -999.0, 0.5];
    write_wav(&p, &AudioBuffer::new(SampleRate(16_000), vec![x]).unwrap()).unwrap();
    assert!(read_wav(&p, ChannelRule::Any).is_ok());
}

/// A header announcing more samples than the cap (here 4 GB of data) is refused from the
/// header, before anything is decoded or allocated.
#[test]
fn a_header_announcing_too_many_samples_is_refused_before_decoding() {
    let mut bytes = valid_bytes(1, 16_000, 10);
    // The canonical header's data size at bytes 40..44, and the RIFF size at 4..8.
    assert_eq!(&bytes[36..40], b"data");
    bytes[40..44].copy_from_slice(&0xFFFF_FFF0_u32.to_le_bytes());
    bytes[4..8].copy_from_slice(&0xFFFF_FFF8_u32.to_le_bytes());
    let (e, msg) = err_of(&bytes, ChannelRule::Any);
    assert!(matches!(e, Error::TooManySamples { .. }), "{msg}");
}

/// A write that fails (a full device) names the file and the cause, not "not a readable WAV".
#[cfg(target_os = "linux")]
#[test]
fn a_failed_write_says_so() {
    let x = AudioBuffer::new(SampleRate(16_000), vec![vec![0.1_f32; 100_000]]).unwrap();
    let e = write_wav("/dev/full", &x).unwrap_err().to_string();
    assert!(
        e.contains("/dev/full") && !e.contains("not a readable"),
        "{e}"
    );
    assert!(e.to_lowercase().contains("no space"), "{e}");
}
