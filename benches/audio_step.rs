//! One environment step of audio: the first-`sr` convolution of a 1-s source with a cached
//! stereo RIR spectrum, then the 2-channel SoundSpaces spectrogram.
//!
//! Run with `cargo bench --bench audio_step`; pin to one core with `taskset -c 0` for the
//! single-core figures. The batch group renders 256 steps on a 2-thread rayon pool (the AFSO
//! re-render case).

use avn_acoustics::{Convolver, FirstNPlan, RirSpectrum, SpectrogramConfig, SpectrogramPlan};
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use rayon::prelude::*;
use std::hint::black_box;

struct Case {
    conv: FirstNPlan,
    rir: RirSpectrum,
    spec: SpectrogramPlan,
    source: Vec<f32>,
}

fn case(sr: usize, rir_s: f64) -> Case {
    let mut rng = StdRng::seed_from_u64(7);
    let rir_len = (sr as f64 * rir_s) as usize;
    let decay = |i: usize| (-(i as f32) / (0.1 * sr as f32)).exp();
    let rir: Vec<Vec<f32>> = (0..2)
        .map(|_| {
            (0..rir_len)
                .map(|i| rng.random_range(-1.0_f32..1.0) * decay(i))
                .collect()
        })
        .collect();
    let conv = Convolver::default()
        .first_n_plan(sr, rir_len)
        .expect("valid lengths");
    let rir = conv.rir_spectrum(&rir);
    let spec = SpectrogramConfig::default()
        .build(sr)
        .expect("default recipe");
    let source = (0..sr).map(|_| rng.random_range(-1.0_f32..1.0)).collect();
    Case {
        conv,
        rir,
        spec,
        source,
    }
}

fn step_bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("audio_step");
    for (sr, rir_s) in [(16_000, 0.3), (16_000, 1.0), (44_100, 0.3), (44_100, 1.0)] {
        let k = case(sr, rir_s);
        let (mut src_buf, mut conv_scratch) =
            (k.conv.make_source_spectrum(), k.conv.make_scratch());
        let mut wave = [vec![0.0_f32; sr], vec![0.0_f32; sr]];
        let (mut out, mut spec_scratch) = (k.spec.make_output(2), k.spec.make_scratch());
        let id = format!("{sr}Hz_rir{rir_s}s");
        group.bench_function(BenchmarkId::new("step", &id), |b| {
            b.iter(|| {
                k.conv.process(
                    black_box(&k.source),
                    &k.rir,
                    &mut wave,
                    &mut src_buf,
                    &mut conv_scratch,
                );
                k.spec.process_into(&wave, &mut out, &mut spec_scratch);
                black_box(out.as_slice()[0])
            })
        });
        // The parts, for the profile in docs/benchmarks.md.
        group.bench_function(BenchmarkId::new("convolve_only", &id), |b| {
            b.iter(|| {
                k.conv.process(
                    black_box(&k.source),
                    &k.rir,
                    &mut wave,
                    &mut src_buf,
                    &mut conv_scratch,
                );
                black_box(wave[0][0])
            })
        });
        group.bench_function(BenchmarkId::new("spectrogram_only", &id), |b| {
            b.iter(|| {
                k.spec
                    .process_into(black_box(&wave), &mut out, &mut spec_scratch);
                black_box(out.as_slice()[0])
            })
        });
    }
    group.finish();
}

fn batch_bench(c: &mut Criterion) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .expect("thread pool");
    let mut group = c.benchmark_group("audio_batch256_2threads");
    group.sample_size(20);
    group.throughput(Throughput::Elements(256));
    for sr in [16_000, 44_100] {
        let k = case(sr, 1.0);
        group.bench_function(
            BenchmarkId::from_parameter(format!("{sr}Hz_rir1.0s")),
            |b| {
                b.iter(|| {
                    pool.install(|| {
                        (0..256).into_par_iter().for_each_init(
                            || {
                                let wave = [vec![0.0_f32; sr], vec![0.0_f32; sr]];
                                (
                                    k.conv.make_source_spectrum(),
                                    k.conv.make_scratch(),
                                    wave,
                                    k.spec.make_output(2),
                                    k.spec.make_scratch(),
                                )
                            },
                            |(src_buf, cs, wave, out, ss), _| {
                                k.conv.process(&k.source, &k.rir, wave, src_buf, cs);
                                k.spec.process_into(wave, out, ss);
                                black_box(out.as_slice()[0]);
                            },
                        )
                    })
                })
            },
        );
    }
    group.finish();
}

criterion_group!(benches, step_bench, batch_bench);
criterion_main!(benches);
