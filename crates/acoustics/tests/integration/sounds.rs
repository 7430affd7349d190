//! The procedural catalog: split sanity, diversity, determinism; banks of real clips.

use std::collections::HashSet;

use avn_acoustics::sources::loudness::{MIN_ACTIVE_FRACTION, TARGET_ACTIVE_RMS_DBFS};
use avn_acoustics::sources::{Catalog, SoundBank, SoundSplits, Split, loudness};
use avn_acoustics::{Error, StftConfig};
use avn_core::testing::testdata;
use avn_core::{AudioBuffer, SampleRate};

#[test]
fn split_sizes_and_disjointness() {
    let cat = Catalog;
    let (train, val, test) = (
        cat.names(Split::Train),
        cat.names(Split::Val),
        cat.names(Split::Test),
    );
    assert_eq!((train.len(), val.len(), test.len()), (73, 11, 18));
    assert!(train.contains(&"telephone"));
    let all: HashSet<&str> = cat.entries().map(|e| e.name).collect();
    assert_eq!(all.len(), 102, "names are unique");
    let fam = |s: Split| {
        cat.entries()
            .filter(|e| e.split == s)
            .map(|e| e.family)
            .collect::<HashSet<_>>()
    };
    assert!(
        fam(Split::Train).is_disjoint(&fam(Split::Test)),
        "no family in both train and test"
    );
    assert!(fam(Split::Train).is_disjoint(&fam(Split::Val)));
    assert!(cat.families().len() >= 15);
}

/// Mean power spectrum (257 bins, 512-point Hann frames) at 16 kHz.
fn power_spectrum(x: &[f32]) -> Vec<f64> {
    let stft = StftConfig {
        n_fft: 512,
        hop_len: 256,
        win_len: 512,
        center: false,
        ..StftConfig::default()
    }
    .build()
    .unwrap();
    let mut p = vec![0.0_f64; stft.n_bins()];
    let mut frames = 0;
    stft.for_each_magnitude_frame(x, &mut stft.make_scratch(), |_, m| {
        frames += 1;
        p.iter_mut()
            .zip(m)
            .for_each(|(p, &m)| *p += f64::from(m) * f64::from(m));
    });
    p.iter_mut().for_each(|v| *v /= f64::from(frames));
    p
}

fn pearson(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma) * (x - ma);
        sbb += (y - mb) * (y - mb);
    }
    sab / (saa * sbb).sqrt()
}

#[test]
fn sounds_are_diverse() {
    let cat = Catalog;
    let sr = SampleRate(16_000);
    let mut logs = Vec::new();
    let mut centroids = Vec::new();
    for e in cat.entries() {
        let x = cat.render(e.name, sr).unwrap();
        let p = power_spectrum(&x);
        let total: f64 = p.iter().sum();
        let centroid = p
            .iter()
            .enumerate()
            .map(|(k, v)| k as f64 * 16_000.0 / 512.0 * v)
            .sum::<f64>()
            / total;
        centroids.push((centroid, e.name));
        let max = p.iter().copied().fold(0.0, f64::max);
        // Normalised log spectrum, floored at −80 dB below the peak bin.
        logs.push((
            e.name,
            p.iter()
                .map(|v| 10.0 * (v / max + 1e-8).log10())
                .collect::<Vec<_>>(),
        ));
    }
    centroids.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (lo, hi) = (centroids[0], centroids[centroids.len() - 1]);
    eprintln!(
        "spectral centroid: lowest {:.0} Hz ({}), highest {:.0} Hz ({})",
        lo.0, lo.1, hi.0, hi.1
    );
    assert!(
        lo.0 <= 200.0 && hi.0 >= 4_000.0,
        "centroids span {:.0}..{:.0} Hz",
        lo.0,
        hi.0
    );
    let mut worst = (f64::MIN, "", "");
    for i in 0..logs.len() {
        for j in i + 1..logs.len() {
            let r = pearson(&logs[i].1, &logs[j].1);
            if r > 0.98 {
                eprintln!("  too similar: {} / {}: {r:.4}", logs[i].0, logs[j].0);
            }
            if r > worst.0 {
                worst = (r, logs[i].0, logs[j].0);
            }
        }
    }
    eprintln!(
        "most similar pair: {} and {}, log-spectrum correlation {:.4}",
        worst.1, worst.2, worst.0
    );
    assert!(
        worst.0 <= 0.98,
        "{} and {} correlate at {:.4}",
        worst.1,
        worst.2,
        worst.0
    );
}

/// Every catalog sound at both rates: one second, finite, its active-segment RMS within
/// ±1.5 dB of the target, its peak at most 1, and active in at least half of its second (a
/// table of the figures is printed; `avn sounds list` shows the same).
#[test]
fn sounds_are_deterministic_loudness_normalised_and_fill_their_second() {
    let cat = Catalog;
    for sr in [SampleRate(16_000), SampleRate(44_100)] {
        let mut spread = (f32::MAX, f32::MIN);
        let mut bad = Vec::new();
        for e in cat.entries() {
            let x = cat.render(e.name, sr).unwrap();
            assert_eq!(x.len(), sr.0 as usize, "{}", e.name);
            assert!(x.iter().all(|v| v.is_finite()), "{}", e.name);
            let l = loudness(&x, sr.0);
            if sr.0 == 16_000 {
                eprintln!(
                    "{:<22} {:<5} active RMS {:6.2} dBFS  RMS {:6.2} dBFS  active {:.2}  peak {:.3}",
                    e.name,
                    e.split.as_str(),
                    l.active_rms_dbfs,
                    l.rms_dbfs,
                    l.active_fraction,
                    l.peak
                );
            }
            if (l.active_rms_dbfs - TARGET_ACTIVE_RMS_DBFS).abs() > 1.5
                || l.peak > 1.0
                || l.active_fraction < MIN_ACTIVE_FRACTION
            {
                bad.push(format!("{} at {sr}: {l:?}", e.name));
            }
            spread = (
                spread.0.min(l.active_rms_dbfs),
                spread.1.max(l.active_rms_dbfs),
            );
        }
        eprintln!(
            "{sr}: active RMS from {:.2} to {:.2} dBFS",
            spread.0, spread.1
        );
        assert!(
            bad.is_empty(),
            "{} sounds off target (active RMS ±1.5 dB of {TARGET_ACTIVE_RMS_DBFS}, peak ≤ 1, \
             active ≥ {MIN_ACTIVE_FRACTION}):\n{}",
            bad.len(),
            bad.join("\n")
        );
    }
    let a = cat.render("bird_trill", SampleRate(16_000)).unwrap();
    assert_eq!(a, cat.render("bird_trill", SampleRate(16_000)).unwrap());
    assert!(matches!(
        cat.render("no_such_sound", SampleRate(16_000)),
        Err(Error::UnknownSound { .. })
    ));
}

#[test]
fn bank_loads_real_clips_at_16k() {
    let Some(dir) = testdata("soundspaces/sounds/1s_all") else {
        return;
    };
    let set = SoundBank.load_dir(&dir, SampleRate(16_000)).unwrap();
    assert_eq!(set.names(), ["bird", "fan", "telephone"]);
    assert_eq!(
        (set.n_samples(), set.sample_rate()),
        (16_000, SampleRate(16_000))
    );
    assert!(
        set.get("telephone")
            .unwrap()
            .iter()
            .any(|&v| v.abs() > 0.01)
    );
    let missing = SoundBank
        .load_names(&dir, &["telephone", "no_such_clip"], SampleRate(16_000))
        .unwrap_err();
    assert!(
        missing.to_string().contains("no_such_clip.wav"),
        "{missing}"
    );
}

#[test]
fn bank_errors_name_the_file() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("broken.wav"), b"RIFF....WAVEfmt garbage").unwrap();
    let e = SoundBank
        .load_dir(dir.path(), SampleRate(16_000))
        .unwrap_err();
    assert!(e.to_string().contains("broken.wav"), "{e}");
    let empty = tempfile::tempdir().unwrap();
    assert!(matches!(
        SoundBank.load_dir(empty.path(), SampleRate(16_000)),
        Err(Error::EmptySoundSet)
    ));

    let split = dir.path().join("splits.json");
    std::fs::write(&split, r#"{"train": ["a", "b"], "test": ["c"]}"#).unwrap();
    let s = SoundSplits::load(&split).unwrap();
    assert_eq!(s.get("train").unwrap(), ["a", "b"]);
    let e = s.get("val").unwrap_err().to_string();
    assert!(e.contains("splits.json") && e.contains("\"val\""), "{e}");
    std::fs::write(&split, "{ not json").unwrap();
    assert!(
        SoundSplits::load(&split)
            .unwrap_err()
            .to_string()
            .contains("splits.json")
    );
}

#[test]
fn a_clip_with_an_upper_case_extension_is_read_from_its_own_file() {
    let dir = tempfile::tempdir().unwrap();
    let clip = AudioBuffer::new(SampleRate(16_000), vec![vec![0.25; 16_000]]).unwrap();
    avn_acoustics::write_wav(dir.path().join("Ring.WAV"), &clip).unwrap();
    let set = SoundBank.load_dir(dir.path(), SampleRate(16_000)).unwrap();
    assert_eq!(set.names(), ["Ring"]);
}

/// A clip whose file name is not UTF-8 is an error naming it, not a file silently left out
/// (issue 35, finding 10).
#[cfg(target_os = "linux")]
#[test]
fn a_clip_whose_name_is_not_utf8_is_an_error() {
    use std::os::unix::ffi::OsStrExt;
    let dir = tempfile::tempdir().unwrap();
    let clip = AudioBuffer::new(SampleRate(16_000), vec![vec![0.25; 16_000]]).unwrap();
    avn_acoustics::write_wav(dir.path().join("good.wav"), &clip).unwrap();
    let bad = dir.path().join(std::ffi::OsStr::from_bytes(b"bad\xff.wav"));
    avn_acoustics::write_wav(&bad, &clip).unwrap();
    let e = SoundBank
        .load_dir(dir.path(), SampleRate(16_000))
        .unwrap_err()
        .to_string();
    assert!(e.contains("not UTF-8") && e.contains("bad"), "{e}");
}
