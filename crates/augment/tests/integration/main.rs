//! Integration tests of `avn-augment`: Beta statistics, reversal, mixing, the AFSO sampler.

// Test code: a failed unwrap is a failed test, with its message.
#![allow(clippy::unwrap_used)]

use avn_acoustics::SourceSampler;
use avn_acoustics::sources::{Catalog, SoundId, SoundSet, Split};
use avn_augment::{AfsoSamplerConfig, Error, MixUp, Reverse};
use avn_core::SampleRate;
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

fn moments(alpha: f32) -> (f64, f64) {
    let m = MixUp::new(alpha).unwrap();
    let mut rng = StdRng::seed_from_u64(1);
    let xs: Vec<f64> = (0..20_000).map(|_| f64::from(m.lambda(&mut rng))).collect();
    let mean = xs.iter().sum::<f64>() / xs.len() as f64;
    let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (xs.len() - 1) as f64;
    (mean, var)
}

#[test]
fn beta_moments_match() {
    for alpha in [1.0_f32, 0.5] {
        let a = f64::from(alpha);
        // Beta(α, α): mean 1/2, variance 1 / (4 (2α + 1)).
        let (want_mean, want_var) = (0.5, 1.0 / (4.0 * (2.0 * a + 1.0)));
        let (mean, var) = moments(alpha);
        assert!(
            (mean - want_mean).abs() <= 0.02 * want_mean,
            "α {alpha}: mean {mean}"
        );
        assert!(
            (var - want_var).abs() <= 0.02 * want_var,
            "α {alpha}: variance {var} vs {want_var}"
        );
    }
}

#[test]
fn reversal_draws_follow_p_and_take_one_draw_each() {
    let mut rng = StdRng::seed_from_u64(0);
    assert!((0..100).all(|_| Reverse::new(1.0).unwrap().draw(&mut rng)));
    assert!((0..100).all(|_| !Reverse::new(0.0).unwrap().draw(&mut rng)));
    let half = Reverse::new(0.5).unwrap();
    let n = (0..10_000).filter(|_| half.draw(&mut rng)).count();
    assert!((4_700..=5_300).contains(&n), "{n} of 10 000");
    // One draw each, whatever p: an ablation does not shift the stream.
    let (mut a, mut b) = (StdRng::seed_from_u64(3), StdRng::seed_from_u64(3));
    Reverse::new(0.0).unwrap().draw(&mut a);
    Reverse::new(1.0).unwrap().draw(&mut b);
    assert_eq!(a.random::<u64>(), b.random::<u64>());
}

#[test]
fn bad_parameters_are_errors() {
    assert!(matches!(Reverse::new(1.5), Err(Error::Probability { .. })));
    assert!(matches!(MixUp::new(0.0), Err(Error::Alpha { .. })));
    assert!(matches!(MixUp::new(f32::NAN), Err(Error::Alpha { .. })));
    let set = SoundSet::new(SampleRate(8), vec![("x".into(), vec![0.0; 8])]).unwrap();
    assert!(
        AfsoSamplerConfig {
            reverse_p: -0.1,
            mixup_alpha: None
        }
        .build(set)
        .is_err()
    );
}

fn train() -> SoundSet {
    Catalog.split_set(Split::Train, SampleRate(16_000)).unwrap()
}

#[test]
fn afso_sampler_is_seeded_and_reproducible() {
    let sampler = AfsoSamplerConfig::default().build(train()).unwrap();
    let draw = |seed| {
        let mut rng = StdRng::seed_from_u64(seed);
        (0..20)
            .map(|_| sampler.sample(&mut rng))
            .collect::<Vec<_>>()
    };
    let (a, b, c) = (draw(3), draw(3), draw(4));
    assert_eq!(a, b, "same seed, same sources");
    assert_ne!(
        a.iter().map(|s| &s.id).collect::<Vec<_>>(),
        c.iter().map(|s| &s.id).collect::<Vec<_>>()
    );
    let mut reversed = 0;
    for s in &a {
        assert_eq!(
            s.id.render(sampler.sounds()).unwrap(),
            s.signal,
            "the id re-makes {}",
            s.id
        );
        let SoundId::Mix { a: x, b: y, lambda } = &s.id else {
            panic!("mix-up is on by default")
        };
        assert_ne!(x.name, y.name, "two different training sounds");
        assert!((0.0..=1.0).contains(lambda));
        reversed += usize::from(x.reversed) + usize::from(y.reversed);
        assert!(Catalog.names(Split::Train).contains(&x.name.as_str()));
    }
    assert!(
        (8..=32).contains(&reversed),
        "about half of 40 clips reversed, got {reversed}"
    );
}

#[test]
fn ablations_switch_alone() {
    let single = AfsoSamplerConfig {
        reverse_p: 0.0,
        mixup_alpha: None,
    }
    .build(train())
    .unwrap();
    let mut rng = StdRng::seed_from_u64(9);
    for _ in 0..10 {
        let s = single.sample(&mut rng);
        let SoundId::Clip(c) = &s.id else {
            panic!("mix-up is off")
        };
        assert!(!c.reversed);
        assert_eq!(&s.signal[..], &single.sounds().get(&c.name).unwrap()[..]);
    }
}

#[test]
fn golden_draws() {
    // Pinned draws of the default sampler from seed 42 (rand 0.10 StdRng, pinned in Cargo.lock);
    // a change here means a change of sampling semantics.
    let sampler = AfsoSamplerConfig::default().build(train()).unwrap();
    let mut rng = StdRng::seed_from_u64(42);
    let ids: Vec<String> = (0..3)
        .map(|_| sampler.sample(&mut rng).id.to_string())
        .collect();
    eprintln!("{ids:?}");
    assert_eq!(ids, GOLDEN);
}

const GOLDEN: [&str; 3] = [
    "0.868*alarm_clock+0.132*guitar_g3",
    "0.617*~steps_squeaky+0.383*~steps_heels",
    "0.629*guitar_e2+0.371*bird_twotone",
];
