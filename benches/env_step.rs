//! Environment steps on the embedded world (mp3d-like, 16 kHz, binaural, 64 × 64 depth).
//!
//! - `warm`: the pose was seen in this episode: spectrogram and depth come from their caches.
//! - `cold_audio`: the audio of a pose never seen, with an empty RIR cache: render the RIR,
//!   take its spectrum, convolve, make the spectrogram (the sensor alone).
//! - `reset_new_sound`: a reset to an episode with another sound whose start pose's RIR
//!   spectrum is cached (convolution and spectrogram with the new sound).
//! - `reset_cold`: the same with an empty RIR cache (the RIR is rendered too).
//!
//! `taskset -c 0 cargo bench --bench env_step` for the single-core figures.

use std::sync::Arc;

use avn_acoustics::RirConfig;
use avn_acoustics::sources::{Catalog, Split};
use avn_core::SampleRate;
use avn_env::sensors::{AudioSensor, DepthConfig, RenderedRirs, RirSource};
use avn_env::{Action, AudioGoalConfig, AudioGoalEnv, Environment, EpisodeSampling, Preset, Scene};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let scene = Arc::new(Scene::generate(20_000, Preset::MpLike).expect("a test scene"));
    let sounds = Catalog
        .split_set(Split::Train, SampleRate(16_000))
        .expect("catalog");
    let rirs: Arc<dyn RirSource> =
        Arc::new(RenderedRirs::new(RirConfig::default()).expect("defaults"));
    let names: Vec<&str> = sounds.names().iter().map(String::as_str).collect();
    let episodes = EpisodeSampling::default()
        .sample(&scene, 64, &names, 1)
        .expect("episodes");
    let depth = DepthConfig::small().build().expect("preset");
    let make = |cache| {
        AudioGoalEnv::new(
            scene.clone(),
            sounds.clone(),
            rirs.clone(),
            AudioGoalConfig {
                max_steps: u32::MAX,
                ..AudioGoalConfig::default()
            },
            cache,
            0,
        )
        .expect("env")
        .with_depth(depth)
    };

    let mut group = c.benchmark_group("env_step");
    // Warm: turn in place (four poses, all cached after the first lap).
    let mut env = make(512 << 20);
    env.reset(&episodes[0]).expect("reset");
    for _ in 0..4 {
        env.step(&Action::Left).expect("step");
    }
    group.bench_function("warm", |b| {
        b.iter(|| black_box(env.step(&Action::Left).expect("step")))
    });
    // Cold: a sensor whose cache holds nothing (a 1-byte cap keeps only the last entry), used
    // alternately at two poses so every call misses.
    let mut sensor = AudioSensor::new(rirs.clone(), 1).expect("sensor");
    let (goal, a, b2) = (episodes[1].goal, episodes[1].start, episodes[2].start);
    let signal = sounds.at(0).1.to_vec();
    let mut flip = false;
    group.bench_function("cold_audio", |b| {
        b.iter(|| {
            flip = !flip;
            let at = if flip { a } else { b2 };
            black_box(
                sensor
                    .observe(
                        &scene,
                        avn_env::sensors::Listening {
                            source: goal,
                            receiver: at,
                            heading: avn_env::Heading::North,
                        },
                        &signal,
                    )
                    .expect("observe"),
            )
        })
    });
    let mut cold_env = make(1);
    let mut j = 0;
    group.bench_function("reset_cold", |b| {
        b.iter(|| {
            j = (j + 1) % episodes.len();
            black_box(cold_env.reset(&episodes[j]).expect("reset"))
        })
    });
    let mut fresh = make(512 << 20);
    let mut k = 0;
    group.bench_function("reset_new_sound", |b| {
        b.iter(|| {
            k = (k + 1) % episodes.len();
            black_box(fresh.reset(&episodes[k]).expect("reset"))
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
