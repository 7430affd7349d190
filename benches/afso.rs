//! The parts of AFSO's cost (cpu preset: 65×26 spectrograms, hidden 128; N = 256).
//!
//! - `info_nce_256x128`: the loss alone, forward and backward, on 256 pairs of 128-d features.
//! - `audio_encoder_256`: the audio encoder's forward and backward on 256 spectrograms, what
//!   embedding the positives adds to a PPO minibatch.
//! - `audio_encoder_512`: the same on 512 (one call for anchors and positives together would
//!   cost this instead of two calls of 256).
//! - `afso_term_256`: the whole term as PPO runs it (positives embedded, InfoNCE, backward).
//! - `positive_view`: one extra view in the environment: a fresh source from the sampler (two
//!   training sounds, reversed with p = 0.5, mixed), convolved with a cached RIR spectrum, the
//!   spectrogram.
//!
//! `cargo bench --bench afso`; `taskset -c 0` for one core.

mod common;

use std::hint::black_box;
use std::sync::Arc;

use avn_acoustics::sources::{Catalog, Split};
use avn_acoustics::{RirConfig, SourceSampler};
use avn_augment::AfsoSamplerConfig;
use avn_contrastive::info_nce;
use avn_core::SampleRate;
use avn_core::seed::SplitMixRng;
use avn_env::sensors::{AudioSensor, RenderedRirs, RirSource};
use avn_env::{Preset, Scene};
use avn_models::{AudioEmbedder, AvNavConfig};
use burn::prelude::*;
use common::random;
use criterion::{Criterion, criterion_group, criterion_main};

const N: usize = 256;
const SPEC: [usize; 2] = [65, 26];

fn learner(c: &mut Criterion) {
    let dev = Device::flex().autodiff();
    let model = AvNavConfig::cpu(SPEC).init(0, &dev).expect("cpu preset");
    let views = random([N, 2, SPEC[0], SPEC[1]], 1, &dev);
    let features = random([N, 128], 2, &dev);
    c.bench_function("info_nce_256x128", |b| {
        b.iter(|| {
            let a = features.clone().require_grad();
            let p = random([N, 128], 3, &dev).require_grad();
            black_box(info_nce(a, p, 0.07).backward())
        })
    });
    c.bench_function("audio_encoder_256", |b| {
        b.iter(|| black_box(model.embed_audio(views.clone()).sum().backward()))
    });
    let views_512 = random([2 * N, 2, SPEC[0], SPEC[1]], 5, &dev);
    c.bench_function("audio_encoder_512", |b| {
        b.iter(|| black_box(model.embed_audio(views_512.clone()).sum().backward()))
    });
    c.bench_function("afso_term_256", |b| {
        b.iter(|| {
            let anchors = features.clone().require_grad();
            let positives = model.embed_audio(views.clone());
            black_box(info_nce(anchors, positives, 0.07).backward())
        })
    });
}

fn positive_view(c: &mut Criterion) {
    let scene = Scene::generate(20_000, Preset::MpLike).expect("a test scene");
    let sounds = Catalog
        .split_set(Split::Train, SampleRate(16_000))
        .expect("catalog");
    let sampler = AfsoSamplerConfig::default()
        .build(sounds)
        .expect("released settings");
    let rirs: Arc<dyn RirSource> =
        Arc::new(RenderedRirs::new(RirConfig::default()).expect("defaults"));
    let mut sensor = AudioSensor::new(rirs, 64 << 20).expect("sensor");
    let g = scene.graph();
    let (source, receiver) = (
        g.handles().next().expect("a node"),
        g.handles().last().expect("a node"),
    );
    let at = avn_env::sensors::Listening {
        source,
        receiver,
        heading: avn_env::Heading::ALL[0],
    };
    let mut rng = SplitMixRng::new(4);
    // Warm the RIR cache: the positive shares the anchor's impulse response.
    let first = sampler.sample(&mut rng);
    sensor.observe(&scene, at, &first.signal).expect("render");
    c.bench_function("positive_view", |b| {
        b.iter(|| {
            let alt = sampler.sample(&mut rng);
            black_box(sensor.observe(&scene, at, &alt.signal).expect("render"))
        })
    });
}

criterion_group!(benches, learner, positive_view);
criterion_main!(benches);
