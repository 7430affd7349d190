//! The synthesisers of the procedural catalog, one function per family.
//!
//! Each takes the variant index `v` within its family, the sample rate `sr` (Hz), the length `n`
//! (samples) and a noise stream seeded from the sound's name, and returns the raw signal (the
//! catalog peak-normalises it). Frequencies are in hertz and times in seconds, so a sound is the
//! same at every rate, up to the content above the lower Nyquist frequency.

use std::f32::consts::TAU;

use super::dsp::{Biquad, Noise, add_strike, gate, harmonics, sweep, swept_bandpass};

fn time(i: usize, sr: f32) -> f32 {
    i as f32 / sr
}

fn noise(n: usize, rng: &mut Noise) -> Vec<f32> {
    (0..n).map(|_| rng.white()).collect()
}

/// Dual-tone ringing with a cadence (ITU-T E.180 style ring and busy tones).
pub(super) fn telephone(v: usize, sr: f32, n: usize, _rng: &mut Noise) -> Vec<f32> {
    let (f1, f2, cadence): (f32, f32, &[(f32, f32)]) = match v {
        0 => (440.0, 480.0, &[(0.0, 0.4), (0.6, 1.0)]),
        1 => (400.0, 450.0, &[(0.0, 0.4), (0.6, 1.0)]),
        2 => (950.0, 1_400.0, &[(0.0, 1.0)]),
        3 => (480.0, 620.0, &[(0.0, 0.25), (0.5, 0.75)]),
        4 => (1_200.0, 1_400.0, &[(0.0, 1.0)]),
        5 => (1_800.0, 2_250.0, &[(0.0, 0.3), (0.35, 0.65), (0.7, 1.0)]),
        _ => (697.0, 1_209.0, &[(0.0, 0.15), (0.3, 0.45), (0.6, 0.75)]),
    };
    // Variant 0 (the classic ring) is buzzy with odd harmonics; variant 2 is the special
    // information tone sequence (950, 1 400, 1 800 Hz); variant 4 warbles between its two tones
    // at 16 Hz; the others sound both tones at once.
    let odd = |f: f32, t: f32| {
        (1..=7)
            .step_by(2)
            .map(|k| (TAU * f * k as f32 * t).sin() / k as f32)
            .sum::<f32>()
    };
    (0..n)
        .map(|i| {
            let t = time(i, sr);
            let g = gate(t, cadence);
            let s = match v {
                0 => odd(f1, t) + odd(f2, t),
                2 => {
                    let f = [f1, f2, 1_800.0][((t * 3.0) as usize).min(2)];
                    (TAU * f * t).sin()
                }
                4 => {
                    let f = if (t * 16.0).fract() < 0.5 { f1 } else { f2 };
                    (TAU * f * t).sin()
                }
                _ => (TAU * f1 * t).sin() + (TAU * f2 * t).sin(),
            };
            g * s
        })
        .collect()
}

/// Beeps and alarms: band-limited square waves in pulse patterns.
pub(super) fn alarm(v: usize, sr: f32, n: usize, _rng: &mut Noise) -> Vec<f32> {
    let (f, period, duty) = [
        (3_100.0, 0.5, 0.5),
        (1_000.0, 0.33, 0.4),
        (2_000.0, 0.125, 0.5),
        (1_200.0, 1.0, 0.5),
        (700.0, 0.25, 0.9),
        (4_000.0, 0.1, 0.3),
    ][v];
    let square = harmonics(
        n,
        sr,
        |_| f,
        15,
        |k| if k % 2 == 1 { 1.0 / k as f32 } else { 0.0 },
    );
    square
        .iter()
        .enumerate()
        .map(|(i, s)| {
            if (time(i, sr) / period).fract() < duty {
                *s
            } else {
                0.0
            }
        })
        .collect()
}

/// Sirens: sawtooth-like tones with swept pitch.
pub(super) fn siren(v: usize, sr: f32, n: usize, _rng: &mut Noise) -> Vec<f32> {
    let freq = move |t: f32| match v {
        0 => 1_000.0 + 400.0 * (TAU * 0.5 * t).sin(),
        1 => 1_100.0 + 500.0 * (TAU * 4.0 * t).sin(),
        2 => {
            if (t * 2.0).fract() < 0.5 {
                960.0
            } else {
                770.0
            }
        }
        3 => 500.0 + 1_500.0 * t,
        4 => 2_200.0 - 1_600.0 * t,
        _ => 1_500.0 + 300.0 * (TAU * 11.0 * t).sin(),
    };
    harmonics(n, sr, freq, 6, |k| 1.0 / k as f32)
}

/// Speech-like vowels: a glottal pulse train with a pitch contour through three formants.
pub(super) fn vowel(v: usize, sr: f32, n: usize, _rng: &mut Noise) -> Vec<f32> {
    // (F1, F2, F3) of /a/, /i/, /u/, /e/, /ɝ/, /æ/ (Peterson and Barney 1952, adult values).
    let formants = [
        [730.0, 1_090.0, 2_440.0],
        [270.0, 2_290.0, 3_010.0],
        [300.0, 870.0, 2_240.0],
        [530.0, 1_840.0, 2_480.0],
        [490.0, 1_350.0, 1_690.0],
        [660.0, 1_720.0, 2_410.0],
    ][v];
    let (f0, glide) = [
        (120.0, 30.0),
        (220.0, -40.0),
        (100.0, 20.0),
        (180.0, 60.0),
        (140.0, -30.0),
        (250.0, 0.0),
    ][v];
    let mut x = harmonics(
        n,
        sr,
        |t| f0 + glide * t + 4.0 * (TAU * 5.0 * t).sin(),
        60,
        |k| 1.0 / k as f32,
    );
    let mut out = vec![0.0; n];
    for (j, f) in formants.iter().enumerate() {
        let mut y = x.clone();
        Biquad::bandpass(*f, 8.0, sr).run(&mut y);
        let gain = [1.0, 0.6, 0.3][j];
        out.iter_mut().zip(&y).for_each(|(o, y)| *o += gain * y);
    }
    x.clear();
    // Syllable envelope: on for 0.1..0.9 s with soft edges.
    out.iter_mut()
        .enumerate()
        .for_each(|(i, o)| *o *= gate(time(i, sr), &[(0.1, 0.9)]));
    out
}

/// Plucked strings (Karplus and Strong 1983), two notes.
pub(super) fn plucked(v: usize, sr: f32, n: usize, rng: &mut Noise) -> Vec<f32> {
    let f0 = [82.4, 110.0, 196.0, 329.6, 523.3, 880.0][v];
    let mut out = vec![0.0; n];
    for (note, (t0, ratio)) in [(0.0, 1.0), (0.5, 1.5)].iter().enumerate() {
        let period = ((sr / (f0 * ratio)).round() as usize).max(2);
        let mut line: Vec<f32> = (0..period).map(|_| rng.white()).collect();
        let decay = 0.996 - 0.002 * note as f32;
        let start = (*t0 * sr) as usize;
        for (j, o) in out.iter_mut().skip(start).enumerate() {
            let k = j % period;
            let next = line[(k + 1) % period];
            let y = line[k];
            line[k] = decay * 0.5 * (y + next);
            *o += y;
        }
    }
    out
}

/// Bowed strings: a bright harmonic tone with vibrato and a slow attack, through a body resonance.
pub(super) fn bowed(v: usize, sr: f32, n: usize, _rng: &mut Noise) -> Vec<f32> {
    let f0 = [65.4, 130.8, 220.0, 440.0, 659.3, 987.8][v];
    let mut x = harmonics(
        n,
        sr,
        |t| f0 * (1.0 + 0.006 * (TAU * 5.5 * t).sin()),
        40,
        |k| 1.0 / k as f32,
    );
    Biquad::bandpass(f0 * 3.0, 1.2, sr).run(&mut x);
    x.iter_mut()
        .enumerate()
        .for_each(|(i, s)| *s *= (time(i, sr) / 0.15).min(1.0));
    x
}

/// Bird calls: fast frequency sweeps and trills.
pub(super) fn bird(v: usize, sr: f32, n: usize, _rng: &mut Noise) -> Vec<f32> {
    let freq = move |t: f32| {
        let p = (t * 6.0).fract();
        match v {
            0 => 5_000.0 - 2_500.0 * (t * 8.0).fract(),
            1 => 4_000.0 + 200.0 * (TAU * 30.0 * t).sin(),
            2 => {
                if p < 0.5 {
                    2_500.0
                } else {
                    3_200.0
                }
            }
            3 => 1_000.0 + 5_000.0 * (t * 3.0).fract().powi(2),
            4 => 3_000.0 + 500.0 * (TAU * 12.0 * t).sin(),
            _ => {
                if (t * 2.0).fract() < 0.5 {
                    650.0
                } else {
                    520.0
                }
            }
        }
    };
    let x = sweep(n, sr, freq);
    // Calls of ~60–120 ms separated by short gaps.
    let rate = [8.0, 5.0, 6.0, 3.0, 4.0, 2.0][v];
    let duty = [0.5, 0.7, 0.8, 0.4, 0.6, 0.6][v];
    x.iter()
        .enumerate()
        .map(|(i, s)| {
            let ph = (time(i, sr) * rate).fract();
            if ph < duty {
                s * (TAU * 0.5 * ph / duty).sin()
            } else {
                0.0
            }
        })
        .collect()
}

/// Engines and motors: low harmonic series with firing-rate modulation and some noise.
pub(super) fn engine(v: usize, sr: f32, n: usize, rng: &mut Noise) -> Vec<f32> {
    // (f0 Hz, harmonics, spectral roll-off power, noise band (lo, hi) Hz, noise level, whine Hz)
    let (f0, n_harm, rolloff, (lo, hi), hiss_level, whine) = [
        (30.0, 24, 1.2, (20.0, 1_000.0), 0.3, 0.0),
        (18.0, 120, 0.6, (1_500.0, 3_000.0), 0.6, 0.0),
        (90.0, 40, 1.4, (20.0, 4_000.0), 0.15, 0.0),
        (60.0, 3, 1.0, (20.0, 200.0), 0.05, 3_000.0),
        (12.0, 20, 2.0, (20.0, 200.0), 0.3, 0.0),
        (25.0, 60, 0.8, (300.0, 2_500.0), 0.2, 0.0),
    ][v];
    let freq = move |t: f32| if v == 5 { f0 + 65.0 * t } else { f0 };
    let mut x = harmonics(n, sr, freq, n_harm, |k| 1.0 / (k as f32).powf(rolloff));
    let mut hiss = noise(n, rng);
    Biquad::highpass(lo, 0.7, sr).run(&mut hiss);
    Biquad::lowpass(hi, 0.7, sr).run(&mut hiss);
    x.iter_mut()
        .zip(&hiss)
        .for_each(|(s, h)| *s += hiss_level * h);
    if whine > 0.0 {
        x.iter_mut()
            .enumerate()
            .for_each(|(i, s)| *s += 0.1 * (TAU * whine * time(i, sr)).sin());
    }
    x
}

/// Fans, blowers and appliances: filtered broadband noise with a blade-pass tone.
pub(super) fn fan(v: usize, sr: f32, n: usize, rng: &mut Noise) -> Vec<f32> {
    let (lo, hi, tone) = [
        (50.0, 400.0, 90.0),
        (200.0, 1_200.0, 150.0),
        (500.0, 3_000.0, 300.0),
        (1_500.0, 6_000.0, 0.0),
        (80.0, 800.0, 50.0),
        (3_000.0, 7_000.0, 2_000.0),
    ][v];
    let mut x = noise(n, rng);
    for _ in 0..2 {
        Biquad::highpass(lo, 0.7, sr).run(&mut x);
        Biquad::lowpass(hi, 0.7, sr).run(&mut x);
    }
    if tone > 0.0 {
        x.iter_mut()
            .enumerate()
            .for_each(|(i, s)| *s += 0.15 * (TAU * tone * time(i, sr)).sin());
    }
    x
}

/// Water: band-limited noise textures with bubbles (short rising sine chirps).
pub(super) fn water(v: usize, sr: f32, n: usize, rng: &mut Noise) -> Vec<f32> {
    let (lo, hi, bed, bubbles, fb) = [
        (400.0, 3_000.0, 0.5, 40, 900.0),
        (0.0, 0.0, 0.0, 6, 1_500.0),
        (1_000.0, 6_000.0, 1.0, 10, 2_500.0),
        (100.0, 800.0, 0.3, 80, 300.0),
        (1_000.0, 7_500.0, 1.0, 0, 0.0),
        (300.0, 1_500.0, 0.8, 10, 600.0),
    ][v];
    let mut x = vec![0.0; n];
    if v == 5 {
        // Pouring into a glass: noise through a resonance that rises as the glass fills.
        let w = noise(n, rng);
        x = swept_bandpass(
            &w,
            sr,
            4.0,
            |start| lo + (hi - lo) * start as f32 / n as f32,
            |_| bed,
        );
    } else if bed > 0.0 {
        x = noise(n, rng);
        Biquad::highpass(lo, 0.7, sr).run(&mut x);
        Biquad::lowpass(hi, 0.7, sr).run(&mut x);
        x.iter_mut().for_each(|s| *s *= bed);
    }
    for _ in 0..bubbles {
        let t0 = rng.range(0.0, 0.95);
        let f = fb * rng.range(0.7, 1.4);
        let start = (t0 * sr) as usize;
        let len = (0.03 * sr) as usize;
        for k in 0..len.min(n.saturating_sub(start)) {
            let t = k as f32 / sr;
            x[start + k] += 0.8 * (-t / 0.008).exp() * (TAU * f * (1.0 + 8.0 * t) * t).sin();
        }
    }
    x
}

/// Knocks and impacts: decaying resonances at a few strike times.
pub(super) fn knock(v: usize, sr: f32, n: usize, _rng: &mut Noise) -> Vec<f32> {
    let partials: &[(f32, f32, f32)] = match v {
        0 => &[(150.0, 1.0, 0.03), (410.0, 0.6, 0.02), (900.0, 0.2, 0.01)],
        1 => &[(1_500.0, 1.0, 0.015), (3_400.0, 0.5, 0.008)],
        2 => &[
            (520.0, 0.6, 0.2),
            (1_370.0, 1.0, 0.15),
            (2_960.0, 0.7, 0.1),
            (5_100.0, 0.4, 0.05),
        ],
        3 => &[
            (3_150.0, 1.0, 0.3),
            (5_900.0, 0.6, 0.2),
            (7_200.0, 0.3, 0.1),
        ],
        4 => &[(800.0, 1.0, 0.04), (2_300.0, 0.3, 0.02)],
        _ => &[(60.0, 1.0, 0.08), (240.0, 0.5, 0.04), (1_100.0, 0.3, 0.01)],
    };
    let times: &[f32] = [
        &[0.1, 0.3, 0.5][..],
        &[0.05, 0.2, 0.35, 0.5, 0.65],
        &[0.1, 0.6],
        &[0.2],
        &[0.1, 0.25, 0.4, 0.7, 0.85],
        &[0.2, 0.7],
    ][v];
    let mut x = vec![0.0; n];
    for &t0 in times {
        add_strike(&mut x, sr, t0, partials);
    }
    x
}

/// Footsteps: low thuds plus a noisy scuff, at a walking or running rate.
pub(super) fn footsteps(v: usize, sr: f32, n: usize, rng: &mut Noise) -> Vec<f32> {
    let (rate, thud, scuff_lo, scuff_hi, squeak) = [
        (2.0, 90.0, 600.0, 3_000.0, 0.0),
        (3.5, 70.0, 500.0, 2_500.0, 0.0),
        (2.5, 180.0, 2_000.0, 7_000.0, 0.0),
        (3.0, 120.0, 800.0, 4_000.0, 0.0),
        (2.0, 60.0, 1_000.0, 6_000.0, 0.0),
        (2.0, 100.0, 400.0, 1_500.0, 1_600.0),
    ][v];
    let mut scuff = noise(n, rng);
    Biquad::highpass(scuff_lo, 0.7, sr).run(&mut scuff);
    Biquad::lowpass(scuff_hi, 0.7, sr).run(&mut scuff);
    let mut x = vec![0.0; n];
    let mut t0 = 0.05;
    while t0 < 1.0 {
        add_strike(
            &mut x,
            sr,
            t0,
            &[(thud, 1.0, 0.04), (thud * 2.7, 0.4, 0.02)],
        );
        let start = (t0 * sr) as usize;
        for k in 0..((0.08 * sr) as usize).min(n.saturating_sub(start)) {
            let t = k as f32 / sr;
            let env = (-t / 0.025).exp();
            x[start + k] += 1.5 * env * scuff[start + k];
            if squeak > 0.0 {
                x[start + k] += 0.3 * env * (TAU * squeak * (1.0 + 2.0 * t) * t).sin();
            }
        }
        t0 += 1.0 / rate;
    }
    x
}

/// Wind: noise through a slowly moving resonance, with gusts.
pub(super) fn wind(v: usize, sr: f32, n: usize, rng: &mut Noise) -> Vec<f32> {
    let (centre, q, depth, gust) = [
        (450.0, 6.0, 150.0, 0.7),
        (150.0, 1.0, 50.0, 1.3),
        (1_200.0, 20.0, 100.0, 0.5),
        (5_000.0, 0.7, 500.0, 0.3),
        (650.0, 2.5, 250.0, 2.0),
        (2_500.0, 12.0, 300.0, 1.0),
    ][v];
    let w = noise(n, rng);
    let t = |start: usize| start as f32 / sr;
    swept_bandpass(
        &w,
        sr,
        q,
        |s| centre + depth * (TAU * 0.4 * t(s)).sin(),
        |s| 1.0 + 0.6 * (TAU * gust * t(s)).sin(),
    )
}

/// Bells: inharmonic partials with long decays (minor-third bell ratios, after Rossing 2000).
pub(super) fn bell(v: usize, sr: f32, n: usize, _rng: &mut Noise) -> Vec<f32> {
    let f0 = [220.0, 440.0, 880.0, 1_760.0, 3_520.0][v];
    let ratios = [
        (0.5, 0.5),
        (1.0, 1.0),
        (1.183, 0.8),
        (1.506, 0.6),
        (2.0, 0.5),
        (2.514, 0.4),
        (2.662, 0.3),
        (3.011, 0.25),
    ];
    let partials: Vec<(f32, f32, f32)> =
        ratios.iter().map(|&(r, a)| (f0 * r, a, 0.8 / r)).collect();
    let mut x = vec![0.0; n];
    add_strike(&mut x, sr, 0.02, &partials);
    if v % 2 == 1 {
        add_strike(&mut x, sr, 0.5, &partials);
    }
    x
}

/// Dog-bark-like bursts: a falling harmonic tone with noise, through formants.
pub(super) fn bark(v: usize, sr: f32, n: usize, rng: &mut Noise) -> Vec<f32> {
    let (f0, formant, count) = [
        (900.0, 2_500.0, 4),
        (450.0, 1_400.0, 3),
        (250.0, 800.0, 2),
        (650.0, 1_900.0, 5),
        (350.0, 1_100.0, 2),
        (1_200.0, 3_200.0, 6),
    ][v];
    let mut x = vec![0.0; n];
    let burst = 0.13;
    for b in 0..count {
        let t0 = 0.05 + b as f32 * 0.9 / count as f32;
        let start = (t0 * sr) as usize;
        let len = ((burst * sr) as usize).min(n.saturating_sub(start));
        let tone = harmonics(len, sr, |t| f0 * (1.0 - 1.5 * t), 12, |k| 1.0 / k as f32);
        for k in 0..len {
            let t = k as f32 / sr;
            let env = (t / 0.01).min(1.0) * (-t / 0.04).exp();
            x[start + k] += env * (tone[k] + 0.5 * rng.white());
        }
    }
    let mut y = x.clone();
    Biquad::bandpass(formant, 2.0, sr).run(&mut y);
    x.iter_mut().zip(&y).for_each(|(a, b)| *a = 0.3 * *a + *b);
    x
}

/// Rain and weather: random drops (filtered clicks) over a hiss; thunder is very low rumble.
pub(super) fn rain(v: usize, sr: f32, n: usize, rng: &mut Noise) -> Vec<f32> {
    let (drops, lo, hi, hiss) = [
        (400, 500.0, 2_500.0, 0.2),
        (80, 2_000.0, 7_500.0, 0.05),
        (60, 3_000.0, 7_500.0, 0.0),
        (2_000, 300.0, 5_000.0, 0.6),
        (25, 800.0, 4_000.0, 0.0),
        (0, 20.0, 120.0, 1.0),
    ][v];
    let mut x: Vec<f32> = vec![0.0; n];
    if v == 1 {
        // Drops on a window pane: short glassy ticks.
        for _ in 0..drops {
            let t0 = rng.range(0.0, 0.97);
            let f = rng.range(2_500.0, 4_000.0);
            add_strike(
                &mut x,
                sr,
                t0,
                &[(f, rng.range(0.3, 1.0), 0.004), (f * 2.3, 0.3, 0.002)],
            );
        }
        return x;
    }
    for _ in 0..drops {
        let i = (rng.unit() * n as f32) as usize;
        let a = rng.range(0.3, 1.0) * if v == 4 { 3.0 } else { 1.0 };
        if i < n {
            x[i] += a;
        }
    }
    let mut bed = noise(n, rng);
    if v == 5 {
        // Thunder: low-passed noise with a slow swell.
        for _ in 0..3 {
            Biquad::lowpass(hi, 0.7, sr).run(&mut bed);
        }
        bed.iter_mut()
            .enumerate()
            .for_each(|(i, s)| *s *= (TAU * 0.6 * time(i, sr)).sin().abs() + 0.2);
    }
    x.iter_mut().zip(&bed).for_each(|(s, b)| *s += hiss * b);
    Biquad::highpass(lo, 0.7, sr).run(&mut x);
    Biquad::lowpass(hi, 0.7, sr).run(&mut x);
    x
}

/// Mechanisms: clock ticks, typing, keys, a ratchet, a sewing machine, a helicopter.
pub(super) fn mechanism(v: usize, sr: f32, n: usize, rng: &mut Noise) -> Vec<f32> {
    let mut x = vec![0.0; n];
    let click =
        |x: &mut Vec<f32>, t0: f32, partials: &[(f32, f32, f32)]| add_strike(x, sr, t0, partials);
    match v {
        0 => {
            for k in 0..4 {
                let f = if k % 2 == 0 { 4_200.0 } else { 3_600.0 };
                click(
                    &mut x,
                    0.05 + 0.25 * k as f32,
                    &[(f, 1.0, 0.003), (f * 1.7, 0.5, 0.002)],
                );
            }
        }
        1 => {
            for _ in 0..9 {
                let t0 = rng.range(0.0, 0.95);
                click(
                    &mut x,
                    t0,
                    &[
                        (rng.range(1_800.0, 2_600.0), 1.0, 0.006),
                        (600.0, 0.4, 0.01),
                    ],
                );
            }
        }
        2 => {
            for _ in 0..40 {
                let t0 = rng.range(0.0, 0.95);
                click(
                    &mut x,
                    t0,
                    &[
                        (rng.range(5_000.0, 7_500.0), 1.0, 0.02),
                        (rng.range(4_000.0, 5_000.0), 0.5, 0.03),
                    ],
                );
            }
        }
        3 => {
            for k in 0..30 {
                click(
                    &mut x,
                    0.1 + 0.025 * k as f32,
                    &[(1_100.0, 1.0, 0.004), (2_900.0, 0.6, 0.002)],
                );
            }
        }
        4 => {
            for k in 0..15 {
                click(
                    &mut x,
                    0.02 + k as f32 / 15.0,
                    &[(350.0, 1.0, 0.01), (1_250.0, 0.7, 0.006)],
                );
            }
            let hum = harmonics(n, sr, |_| 100.0, 5, |k| 0.2 / k as f32);
            x.iter_mut().zip(&hum).for_each(|(a, b)| *a += b);
        }
        _ => {
            let mut wash = noise(n, rng);
            Biquad::lowpass(250.0, 0.7, sr).run(&mut wash);
            let mut slap = noise(n, rng);
            Biquad::highpass(2_000.0, 0.7, sr).run(&mut slap);
            for i in 0..n {
                let ph = (time(i, sr) * 6.5).fract();
                x[i] = 3.0 * wash[i] * (-ph / 0.05).exp()
                    + 0.2 * wash[i]
                    + 0.5 * slap[i] * (-ph / 0.01).exp();
            }
        }
    }
    x
}
