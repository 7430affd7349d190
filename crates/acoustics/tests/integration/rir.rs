//! The room acoustics renderer: pyroomacoustics parity, decay, binaural cues, doors and walls.

use avn_acoustics::rir::eyring_t60;
use avn_acoustics::{ReceiverModel, RirConfig};
use avn_core::geometry::{Door, Room};
use avn_core::testing::testdata;
use avn_core::{FloorPlan, SampleRate, Vec3};
use realfft::RealFftPlanner;

/// Renders with `cfg` and returns the single (omni) channel.
fn mono(cfg: RirConfig, plan: &FloorPlan, s: Vec3, r: Vec3, heading: f64) -> Vec<f32> {
    cfg.build()
        .unwrap()
        .render(plan, s, r, heading)
        .unwrap()
        .into_channels()
        .swap_remove(0)
}

fn omni(order: u32, tail: bool, fs: u32) -> RirConfig {
    RirConfig {
        sample_rate: SampleRate(fs),
        max_order: order,
        tail,
        receiver: ReceiverModel::Omni,
        ..RirConfig::default()
    }
}

#[derive(serde::Deserialize)]
struct Pra {
    room_m: [f64; 3],
    energy_absorption: f64,
    source_m: [f64; 3],
    mic_m: [f64; 3],
    max_order: u32,
    sample_rate: u32,
    c_m_per_s: f64,
    rir: Vec<f32>,
}

/// Parabolic-interpolated position of the largest |h| within `±3` samples of `around`.
fn peak_near(h: &[f32], around: f64) -> (f64, f32) {
    let c = around.round() as isize;
    let (mut best, mut bi) = (0.0_f32, 0_isize);
    for i in (c - 3).max(1)..(c + 4).min(h.len() as isize - 1) {
        if h[i as usize].abs() > best {
            best = h[i as usize].abs();
            bi = i;
        }
    }
    let (a, b, d) = (
        h[bi as usize - 1].abs(),
        h[bi as usize].abs(),
        h[bi as usize + 1].abs(),
    );
    let denom = a - 2.0 * b + d;
    let off = if denom.abs() > 1e-12 {
        0.5 * (a - d) / denom
    } else {
        0.0
    };
    (bi as f64 + f64::from(off), best)
}

/// The band-limited value of `h` at the fractional sample time `t` (Hann-windowed sinc
/// interpolation over ±20 samples): the amplitude of an arrival at exactly `t`.
///
/// pyroomacoustics high-passes its responses, which leaves each arrival on a slow undershoot
/// from the earlier ones; the local median over ±30 samples (the arrival's ±8 excluded) is that
/// baseline, and is subtracted.
fn value_at(h: &[f32], t: f64) -> f64 {
    let c = t.round() as isize;
    let mut around: Vec<f64> = ((c - 30).max(0)..(c + 31).min(h.len() as isize))
        .filter(|i| (i - c).abs() > 8)
        .map(|i| f64::from(h[i as usize]))
        .collect();
    around.sort_by(f64::total_cmp);
    let baseline = around.get(around.len() / 2).copied().unwrap_or(0.0);
    ((c - 20).max(0)..(c + 21).min(h.len() as isize))
        .map(|i| {
            let x = t - i as f64;
            let sinc = if x.abs() < 1e-12 {
                1.0
            } else {
                (std::f64::consts::PI * x).sin() / (std::f64::consts::PI * x)
            };
            let w = 0.5 + 0.5 * (std::f64::consts::PI * x / 21.0).cos();
            (f64::from(h[i as usize]) - baseline) * sinc * w
        })
        .sum::<f64>()
        .abs()
}

fn local_amp(h: &[f32], at: f64) -> f64 {
    let c = at.round() as isize;
    ((c - 4).max(0)..(c + 5).min(h.len() as isize))
        .map(|i| f64::from(h[i as usize]).powi(2))
        .sum::<f64>()
        .sqrt()
}

#[test]
fn shoebox_matches_pyroomacoustics() {
    for k in 0..3 {
        let Some(path) = testdata(&format!("rir/shoebox_{k}_16000.json")) else {
            return;
        };
        let pra: Pra = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        let [lx, ly, lz] = pra.room_m;
        let plan = FloorPlan::shoebox(Vec3::new(lx, ly, lz), pra.energy_absorption).unwrap();
        let cfg = RirConfig {
            speed_of_sound: pra.c_m_per_s,
            ..omni(pra.max_order, false, pra.sample_rate)
        };
        let (s, m) = (
            Vec3::new(pra.source_m[0], pra.source_m[1], pra.source_m[2]),
            Vec3::new(pra.mic_m[0], pra.mic_m[1], pra.mic_m[2]),
        );
        let ours = mono(cfg, &plan, s, m, 0.0);
        let fs = f64::from(pra.sample_rate);
        let offset = 40.0; // pyroomacoustics' 81-tap fractional delay is centred on tap 40.
        // Direct path and the six first-order images, with their amplitudes β^k / r.
        let beta = (1.0 - pra.energy_absorption).sqrt();
        let mut arrivals = vec![(s.distance(m), 1.0)];
        for (axis, len) in [(0, lx), (1, ly), (2, lz)] {
            for wall in [0.0, len] {
                let mut img = [s.x, s.y, s.z];
                img[axis] = 2.0 * wall - img[axis];
                arrivals.push((Vec3::new(img[0], img[1], img[2]).distance(m), beta));
            }
        }
        let times: Vec<f64> = arrivals.iter().map(|a| a.0 / pra.c_m_per_s * fs).collect();
        // Every image up to order 3, for the isolation check.
        let mut others = Vec::new();
        for nx in -2_i32..=2 {
            for ny in -2_i32..=2 {
                for nz in -2_i32..=2 {
                    for q in 0..8 {
                        let img = |n: i32, bit: i32, s: f64, l: f64| {
                            2.0 * f64::from(n) * l + if q >> bit & 1 == 1 { -s } else { s }
                        };
                        let p = Vec3::new(
                            img(nx, 0, s.x, lx),
                            img(ny, 1, s.y, ly),
                            img(nz, 2, s.z, lz),
                        );
                        let order = [(nx, 0), (ny, 1), (nz, 2)]
                            .iter()
                            .map(|&(n, bit)| (n - (q >> bit & 1)).abs() + n.abs())
                            .sum::<i32>();
                        if order <= 3 {
                            others.push(p.distance(m) / pra.c_m_per_s * fs);
                        }
                    }
                }
            }
        }
        let mut checked = 0;
        for (i, &(r, b)) in arrivals.iter().enumerate() {
            let t = times[i];
            // Only arrivals at least 6 samples from every other early arrival are resolvable.
            if others
                .iter()
                .any(|&u| (u - t).abs() > 1e-9 && (u - t).abs() < 6.0)
            {
                continue;
            }
            let (t_ours, _) = peak_near(&ours, t);
            let (t_pra, _) = peak_near(&pra.rir, t + offset);
            assert!(
                (t_ours - (t_pra - offset)).abs() <= 1.0,
                "box {k} arrival {i}: ours {t_ours:.2}, pra {:.2}",
                t_pra - offset
            );
            assert!(
                (t_ours - t).abs() <= 1.0,
                "box {k} arrival {i}: ours {t_ours:.2}, geometry {t:.2}"
            );
            let (a_ours, a_pra) = (value_at(&ours, t), value_at(&pra.rir, t + offset));
            eprintln!(
                "box {k} arrival {i}: at {t:.2} samples; peaks ours {t_ours:.2}, pra {:.2}; amplitude ours {a_ours:.4}, pra {a_pra:.4}, β^k/r {:.4}",
                t_pra - offset,
                b / r
            );
            assert!(
                (a_ours / a_pra - 1.0).abs() <= 0.05,
                "box {k} arrival {i}: amplitude {a_ours:.4} vs {a_pra:.4} (β^k/r = {:.4})",
                b / r
            );
            checked += 1;
        }
        assert!(checked >= 3, "box {k}: only {checked} isolated arrivals");
        // Energy in 10 ms windows over the first 50 ms. pyroomacoustics high-passes its
        // responses (2nd-order Butterworth at 10 Hz, forward and backward, `rir_hpf_fc`), which
        // removes the positive mean of the dense early arrivals; ours gets the same filter.
        let ours = filtfilt_highpass(&ours, 10.0, fs);
        let win = (0.01 * fs) as usize;
        for w in 0..5 {
            let e = |h: &[f32], shift: usize| {
                (w * win + shift..(w + 1) * win + shift)
                    .map(|i| f64::from(*h.get(i).unwrap_or(&0.0)).powi(2))
                    .sum::<f64>()
            };
            let (eo, ep) = (e(&ours, 0), e(&pra.rir, offset as usize));
            if ep > 0.0 {
                assert!(
                    (eo / ep - 1.0).abs() <= 0.10,
                    "box {k} window {w}: energy {eo:.3e} vs {ep:.3e}"
                );
            }
        }
    }
}

/// A 2nd-order Butterworth high-pass (RBJ biquad, Q = 1/√2) run forward then backward.
fn filtfilt_highpass(x: &[f32], fc: f64, fs: f64) -> Vec<f32> {
    let w = std::f64::consts::TAU * fc / fs;
    let (c, alpha) = (w.cos(), w.sin() / (2.0 * std::f64::consts::FRAC_1_SQRT_2));
    let a0 = 1.0 + alpha;
    let b = [(1.0 + c) / 2.0 / a0, -(1.0 + c) / a0, (1.0 + c) / 2.0 / a0];
    let a = [-2.0 * c / a0, (1.0 - alpha) / a0];
    let run = |v: &mut Vec<f64>| {
        let (mut x1, mut x2, mut y1, mut y2) = (0.0, 0.0, 0.0, 0.0);
        for s in v.iter_mut() {
            let y = b[0] * *s + b[1] * x1 + b[2] * x2 - a[0] * y1 - a[1] * y2;
            (x2, x1, y2, y1) = (x1, *s, y1, y);
            *s = y;
        }
    };
    let mut v: Vec<f64> = x.iter().map(|&s| f64::from(s)).collect();
    run(&mut v);
    v.reverse();
    run(&mut v);
    v.reverse();
    v.into_iter().map(|s| s as f32).collect()
}

/// T60 from the Schroeder backward integral, fitted between −5 and −35 dB (T30).
fn t30(h: &[f32], fs: f64) -> f64 {
    let mut e: Vec<f64> = h.iter().map(|&v| f64::from(v).powi(2)).collect();
    for i in (0..e.len() - 1).rev() {
        e[i] += e[i + 1];
    }
    let total = e[0];
    let db: Vec<f64> = e.iter().map(|v| 10.0 * (v / total).log10()).collect();
    let pts: Vec<(f64, f64)> = db
        .iter()
        .enumerate()
        .filter(|(_, d)| (-35.0..=-5.0).contains(*d))
        .map(|(i, &d)| (i as f64 / fs, d))
        .collect();
    let n = pts.len() as f64;
    let (mx, my) = (
        pts.iter().map(|p| p.0).sum::<f64>() / n,
        pts.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let slope = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>()
        / pts.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>();
    -60.0 / slope
}

#[test]
fn tail_decays_as_eyring() {
    for (size, alpha) in [
        (Vec3::new(6.0, 5.0, 3.0), 0.25),
        (Vec3::new(4.0, 3.5, 2.6), 0.1),
        (Vec3::new(12.0, 9.0, 4.0), 0.4),
    ] {
        let plan = FloorPlan::shoebox(size, alpha).unwrap();
        let h = omni(6, true, 16_000)
            .build()
            .unwrap()
            .render(
                &plan,
                Vec3::new(1.3, 1.1, 1.4),
                Vec3::new(size.x - 1.2, size.y - 0.9, 1.6),
                0.0,
            )
            .unwrap();
        let measured = t30(h.channel(0), 16_000.0);
        let want = eyring_t60(&plan, 0, 343.0).unwrap()[3];
        eprintln!("{size}: T30 {measured:.3} s, Eyring {want:.3} s");
        assert!(
            (measured / want - 1.0).abs() <= 0.15,
            "{size} α {alpha}: T30 {measured:.3} s vs Eyring {want:.3} s"
        );
        // The response runs until the tail is 60 dB down.
        assert!(h.duration_s() >= want.min(2.0) * 0.95);
    }
}

/// Octave-band energy (dB) of `h` around `f_hz`.
fn band_db(h: &[f32], fs: f64, f_hz: f64) -> f64 {
    let n = next_pow2(h.len().max(1024) * 2);
    let fft = RealFftPlanner::<f32>::new().plan_fft_forward(n);
    let mut x = fft.make_input_vec();
    x[..h.len()].copy_from_slice(h);
    let mut spec = fft.make_output_vec();
    fft.process(&mut x, &mut spec).unwrap();
    let (lo, hi) = (f_hz / 2_f64.sqrt(), f_hz * 2_f64.sqrt());
    let e: f64 = spec
        .iter()
        .enumerate()
        .filter(|(k, _)| (lo..hi).contains(&(*k as f64 * fs / n as f64)))
        .map(|(_, z)| f64::from(z.norm_sqr()))
        .sum();
    10.0 * e.log10()
}

pub(crate) fn next_pow2(n: usize) -> usize {
    n.next_power_of_two()
}

fn free_field(azimuth_deg: f64, fs: u32) -> (Vec<f32>, Vec<f32>) {
    // A large box with the listener in the middle, rendered to order 0: direct sound only.
    let plan = FloorPlan::shoebox(Vec3::new(40.0, 40.0, 20.0), 0.5).unwrap();
    let cfg = RirConfig {
        sample_rate: SampleRate(fs),
        max_order: 0,
        tail: false,
        ..RirConfig::default()
    };
    let rcv = Vec3::new(20.0, 20.0, 10.0);
    let a = azimuth_deg.to_radians();
    // Heading 0 faces +y; azimuth is clockwise from the facing direction (90 = to the right).
    let src = rcv + Vec3::new(2.0 * a.sin(), 2.0 * a.cos(), 0.0);
    let h = cfg
        .build()
        .unwrap()
        .render(&plan, src, rcv, 0.0)
        .unwrap()
        .into_channels();
    (h[0].clone(), h[1].clone())
}

/// Interaural time difference (s, positive when the left ear lags) from the cross-correlation
/// peak, parabolic-interpolated.
fn itd_s(l: &[f32], r: &[f32], fs: f64) -> f64 {
    let max_lag = (0.0012 * fs) as isize;
    let xc = |lag: isize| {
        (0..l.len() as isize)
            .filter(|&i| i - lag >= 0 && ((i - lag) as usize) < r.len())
            .map(|i| f64::from(l[i as usize]) * f64::from(r[(i - lag) as usize]))
            .sum::<f64>()
    };
    let vals: Vec<(isize, f64)> = (-max_lag..=max_lag).map(|k| (k, xc(k))).collect();
    let (i, _) = vals
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.1.total_cmp(&b.1.1))
        .unwrap();
    let (a, b, c) = (vals[i - 1].1, vals[i].1, vals[i + 1].1);
    (vals[i].0 as f64 + 0.5 * (a - c) / (a - 2.0 * b + c)) / fs
}

#[test]
fn binaural_cues_in_free_field() {
    let fs = 48_000;
    let (l, r) = free_field(90.0, fs);
    let ild = |f| band_db(&r, f64::from(fs), f) - band_db(&l, f64::from(fs), f);
    eprintln!(
        "source at 90° right: ILD 250 Hz {:.2} dB, 4 kHz {:.2} dB",
        ild(250.0),
        ild(4_000.0)
    );
    assert!(ild(4_000.0) > 10.0 && ild(250.0).abs() < 3.0);
    let (a, c) = (0.0875, 343.0);
    for az in [30.0_f64, 60.0, 90.0] {
        let (l, r) = free_field(az, fs);
        let itd = itd_s(&l, &r, f64::from(fs));
        let phi = az.to_radians();
        let woodworth = a / c * (phi + phi.sin());
        eprintln!(
            "azimuth {az}°: ITD {:.1} µs, Woodworth {:.1} µs",
            itd * 1e6,
            woodworth * 1e6
        );
        assert!(
            (itd - woodworth).abs() < 50e-6,
            "azimuth {az}: ITD {itd} vs {woodworth}"
        );
    }
    let (l, r) = free_field(0.0, fs);
    for f in [250.0, 1_000.0, 4_000.0] {
        let d = band_db(&l, f64::from(fs), f) - band_db(&r, f64::from(fs), f);
        assert!(d.abs() < 0.5, "straight ahead, {f} Hz: {d} dB");
    }
    let (front, _) = free_field(30.0, fs);
    let (back, _) = free_field(150.0, fs);
    let diff = [1_000.0, 2_000.0, 4_000.0]
        .map(|f| (band_db(&front, f64::from(fs), f) - band_db(&back, f64::from(fs), f)).abs());
    assert!(
        diff.iter().any(|&d| d > 1.0),
        "front/back band differences {diff:?}"
    );
}

#[test]
fn in_a_room_the_source_side_stays_louder_at_high_frequencies() {
    let plan = FloorPlan::shoebox(Vec3::new(6.0, 5.0, 3.0), 0.2).unwrap();
    let h = RirConfig::default()
        .build()
        .unwrap()
        .render(
            &plan,
            Vec3::new(1.0, 2.5, 1.5),
            Vec3::new(3.0, 2.5, 1.5),
            0.0,
        )
        .unwrap();
    // Heading 0 faces +y, so the source at −x is on the left.
    let (l, r) = (
        band_db(h.channel(0), 16_000.0, 4_000.0),
        band_db(h.channel(1), 16_000.0, 4_000.0),
    );
    assert!(l > r + 1.0, "left {l:.1} dB vs right {r:.1} dB at 4 kHz");
}

fn room(name: &str, min: [f64; 2], max: [f64; 2]) -> Room {
    Room::new(name, min, max, 2.6)
}

fn two_rooms(door: bool, wall_type: &str) -> FloorPlan {
    FloorPlan {
        rooms: vec![
            room("a", [0.0, 0.0], [4.0, 4.0]),
            room("b", [4.0, 0.0], [8.0, 4.0]),
        ],
        doors: if door {
            vec![Door {
                rooms: [0, 1],
                center: [4.0, 3.45],
                width_m: 0.9,
                height_m: 2.0,
            }]
        } else {
            vec![]
        },
        furniture: vec![],
        materials: Default::default(),
        wall_type: wall_type.into(),
    }
}

/// A free-field direct arrival at distance `d` (order 0 in a huge box), omni.
fn line_of_sight(d: f64, fs: u32) -> Vec<f32> {
    let plan = FloorPlan::shoebox(Vec3::new(40.0, 40.0, 20.0), 0.5).unwrap();
    let rcv = Vec3::new(20.0, 20.0, 10.0);
    mono(
        omni(0, false, fs),
        &plan,
        rcv + Vec3::new(d, 0.0, 0.0),
        rcv,
        0.0,
    )
}

#[test]
fn sound_goes_around_the_door_edge() {
    let fs = 16_000;
    let plan = two_rooms(true, "masonry");
    let (s, r) = (Vec3::new(2.0, 1.0, 1.5), Vec3::new(6.0, 1.0, 1.5));
    let h = mono(omni(6, true, fs), &plan, s, r, 0.0);
    // Shortest path around the door's lower edge (y = 3.0) at the source height.
    let edge = Vec3::new(4.0, 3.0, 1.5);
    let path = s.distance(edge) + edge.distance(r);
    let peak = h.iter().fold(0.0_f32, |m, v| m.max(v.abs()));
    let first = h.iter().position(|v| v.abs() > 0.1 * peak).unwrap();
    let (t_first, _) = peak_near(&h, first as f64 + 1.0);
    let want = path / 343.0 * f64::from(fs);
    eprintln!("first arrival above −20 dB at {t_first:.2} samples; door-edge path {want:.2}");
    assert!(
        (t_first - want).abs() <= 1.0,
        "first arrival {t_first:.2} vs {want:.2}"
    );
    let los = line_of_sight(path, fs);
    let (diffracted, direct) = (local_amp(&h, want), local_amp(&los, want));
    assert!(
        diffracted < direct,
        "diffracted {diffracted:.4} should be below line of sight {direct:.4}"
    );
}

/// Magnitude of the spectrum at exactly `f` Hz of `h` windowed to ±2 ms around `at` samples.
fn level_at(h: &[f32], at: f64, fs: f64, f: f64) -> f64 {
    let half = (0.002 * fs) as isize;
    let (mut re, mut im) = (0.0, 0.0);
    for k in -half..=half {
        let i = at.round() as isize + k;
        if i >= 0 && (i as usize) < h.len() {
            let w = 0.5 + 0.5 * (std::f64::consts::PI * k as f64 / half as f64).cos();
            let ph = std::f64::consts::TAU * f * i as f64 / fs;
            re += w * f64::from(h[i as usize]) * ph.cos();
            im -= w * f64::from(h[i as usize]) * ph.sin();
        }
    }
    20.0 * (re * re + im * im).sqrt().log10()
}

#[test]
fn a_closed_door_leaves_the_transmission_loss() {
    let fs = 16_000;
    let plan = two_rooms(false, "stud");
    let (s, r) = (Vec3::new(2.0, 1.0, 1.5), Vec3::new(6.0, 1.0, 1.5));
    let h = mono(omni(6, true, fs), &plan, s, r, 0.0);
    let d = s.distance(r);
    let t = d / 343.0 * f64::from(fs);
    let los = line_of_sight(d, fs);
    let drop = level_at(&los, t, f64::from(fs), 1_000.0) - level_at(&h, t, f64::from(fs), 1_000.0);
    let tl = plan.wall().unwrap().1[3];
    eprintln!("closed door: 1 kHz level {drop:.2} dB below line of sight; wall TL {tl} dB");
    assert!((drop - tl).abs() <= 3.0, "drop {drop:.2} dB vs TL {tl} dB");
}

#[test]
fn bad_positions_are_errors() {
    let plan = two_rooms(true, "stud");
    let mut rend = RirConfig::default().build().unwrap();
    let ok = Vec3::new(2.0, 2.0, 1.5);
    for (bad, text) in [
        (Vec3::new(20.0, 2.0, 1.5), "outside every room"),
        (Vec3::new(4.0, 2.0, 1.5), "inside a wall"),
        (Vec3::new(f64::NAN, 2.0, 1.5), "not finite"),
    ] {
        let e = rend.render(&plan, bad, ok, 0.0).unwrap_err().to_string();
        assert!(e.contains(text) && e.starts_with("source"), "{e}");
        let e = rend.render(&plan, ok, bad, 0.0).unwrap_err().to_string();
        assert!(e.contains(text) && e.starts_with("receiver"), "{e}");
    }
    assert!(
        rend.render(&plan, ok, Vec3::new(3.0, 2.0, 1.5), f64::INFINITY)
            .is_err()
    );
    assert!(
        RirConfig {
            max_len_s: 0.0,
            ..RirConfig::default()
        }
        .build()
        .is_err()
    );
}

#[test]
fn same_seed_same_bits() {
    let plan = FloorPlan::shoebox(Vec3::new(5.0, 4.0, 2.8), 0.3).unwrap();
    let render = |seed| {
        RirConfig {
            seed,
            ..RirConfig::default()
        }
        .build()
        .unwrap()
        .render(
            &plan,
            Vec3::new(1.0, 1.0, 1.5),
            Vec3::new(3.5, 2.5, 1.5),
            45.0,
        )
        .unwrap()
    };
    assert_eq!(render(1), render(1));
    assert_ne!(render(1), render(2));
}

#[test]
fn tail_continues_the_image_energy() {
    // Just after the order-6 image set ends, the tail's energy equals that of a complete image
    // set (order 24) over the same 20 ms, per octave band from 500 Hz to 4 kHz, within 2.5 dB
    // (measured: −0.5, −1.1, −0.3 and −2.0 dB; the tail matches the images' incoherent energy
    // sum, while the rendered images also add partly coherently).
    // (Below that a 20 ms window cannot resolve an octave, and the all-positive image pulses
    // pile up a mean that a real, DC-free response does not have.)
    let (size, s, m) = (
        Vec3::new(6.0, 5.0, 3.0),
        Vec3::new(1.3, 1.1, 1.4),
        Vec3::new(4.6, 3.8, 1.6),
    );
    let plan = FloorPlan::shoebox(size, 0.25).unwrap();
    let fs = 16_000.0;
    let with_tail = mono(omni(6, true, 16_000), &plan, s, m, 0.0);
    let images = mono(omni(24, false, 16_000), &plan, s, m, 0.0);
    // Where the order-6 set stops being complete: the nearest image of order 7.
    let mut t0 = f64::INFINITY;
    for nx in -4_i32..=4 {
        for ny in -4_i32..=4 {
            for nz in -4_i32..=4 {
                for q in 0..8 {
                    let bit = |i: i32| q >> i & 1;
                    let order: i32 = [(nx, 0), (ny, 1), (nz, 2)]
                        .iter()
                        .map(|&(n, i)| (n - bit(i)).abs() + n.abs())
                        .sum();
                    if order == 7 {
                        let img = |n: i32, i: i32, x: f64, l: f64| {
                            2.0 * f64::from(n) * l + if bit(i) == 1 { -x } else { x }
                        };
                        let p = Vec3::new(
                            img(nx, 0, s.x, size.x),
                            img(ny, 1, s.y, size.y),
                            img(nz, 2, s.z, size.z),
                        );
                        t0 = t0.min(p.distance(m) / 343.0);
                    }
                }
            }
        }
    }
    let window = |h: &[f32]| h[((t0 + 0.001) * fs) as usize..((t0 + 0.021) * fs) as usize].to_vec();
    let (a, b) = (window(&with_tail), window(&images));
    let energy = |h: &[f32]| 10.0 * h.iter().map(|&v| f64::from(v).powi(2)).sum::<f64>().log10();
    let broadband = energy(&a) - energy(&b);
    eprintln!(
        "tail vs complete images, 20 ms after {:.1} ms: broadband {broadband:+.2} dB",
        t0 * 1e3
    );
    for f in [500.0, 1_000.0, 2_000.0, 4_000.0] {
        let d = band_db(&a, fs, f) - band_db(&b, fs, f);
        eprintln!("  {f} Hz: {d:+.2} dB");
        assert!(d.abs() < 2.5, "{f} Hz: {d:+.2} dB");
    }
}
