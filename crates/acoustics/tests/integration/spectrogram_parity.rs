//! Parity with librosa + skimage vectors in `../shared/testdata/spectrogram/`.

use avn_acoustics::{PadMode, SpectrogramConfig, StftConfig};
use avn_core::testing::testdata;

#[derive(serde::Deserialize)]
struct Vector {
    sample_rate: u32,
    input: Vec<Vec<f32>>,
    reflect: Vec<Vec<Vec<f32>>>,
    constant: Vec<Vec<Vec<f32>>>,
}

fn check(name: &str) {
    let Some(path) = testdata(&format!("spectrogram/{name}.json")) else {
        return;
    };
    let v: Vector = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    assert_eq!(
        v.input[0].len(),
        v.sample_rate as usize,
        "{name}: one second of input"
    );
    for (mode, want) in [
        (PadMode::Reflect, &v.reflect),
        (PadMode::Constant, &v.constant),
    ] {
        let cfg = SpectrogramConfig {
            stft: StftConfig {
                pad_mode: mode,
                ..StftConfig::default()
            },
            ..SpectrogramConfig::default()
        };
        let plan = cfg.build(v.input[0].len()).unwrap();
        let got = plan.process(&v.input);
        let shape = [want.len(), want[0].len(), want[0][0].len()];
        assert_eq!(got.shape(), shape, "{name} {mode:?}: shape");
        let mut max_err = 0.0_f32;
        for (c, ch) in want.iter().enumerate() {
            for (f, row) in ch.iter().enumerate() {
                for (t, &w) in row.iter().enumerate() {
                    max_err = max_err.max((got.at(c, f, t) - w).abs());
                }
            }
        }
        eprintln!("{name} {mode:?}: max abs error {max_err:.2e}");
        assert!(max_err <= 1e-4, "{name} {mode:?}: max abs error {max_err}");
    }
}

#[test]
fn tone_16000() {
    check("tone_16000");
}
#[test]
fn tone_44100() {
    check("tone_44100");
}
#[test]
fn chirp_16000() {
    check("chirp_16000");
}
#[test]
fn chirp_44100() {
    check("chirp_44100");
}
#[test]
fn noise_16000() {
    check("noise_16000");
}
#[test]
fn noise_44100() {
    check("noise_44100");
}
#[test]
fn impulse_16000() {
    check("impulse_16000");
}
#[test]
fn impulse_44100() {
    check("impulse_44100");
}
