//! The AFSO term on the AV-NAV network: where its gradient goes, its settings, its sampling.

use avn_contrastive::{AfsoConfig, sample_indices};
use avn_core::seed::SplitMixRng;
use avn_models::{AuxContext, AuxiliaryLoss, AvNav, AvNavConfig, ObsBatch, Policy};
use burn::module::{ModuleVisitor, Param};
use burn::optim::GradientsParams;
use burn::prelude::*;

const SPEC: [usize; 2] = [65, 26];
const ROWS: usize = 12;

fn random(shape: [usize; 4], rng: &mut SplitMixRng, dev: &Device) -> Tensor<4> {
    let n = shape.iter().product();
    let v: Vec<f32> = (0..n).map(|_| rng.uniform_f32()).collect();
    Tensor::from_data(TensorData::new(v, shape), dev)
}

/// Every float parameter's path with whether it has a non-zero gradient, or none at all.
struct GradMap<'a> {
    grads: &'a GradientsParams,
    path: Vec<String>,
    seen: Vec<(String, Option<f32>)>,
}

impl ModuleVisitor for GradMap<'_> {
    fn enter_module(&mut self, name: &str, _: &str) {
        self.path.push(name.to_owned());
    }

    fn exit_module(&mut self, _: &str, _: &str) {
        self.path.pop();
    }

    fn visit_float<const D: usize>(&mut self, p: &Param<Tensor<D>>) {
        let g = self
            .grads
            .get::<D>(p.id)
            .map(|g| g.abs().sum().into_data().try_to_vec::<f32>().unwrap()[0]);
        self.seen.push((self.path.join("."), g));
    }
}

/// The AFSO loss of `model` on a random minibatch (depth images, spectrograms, extra views),
/// and where its gradient lands.
fn afso_gradients(model: &AvNav, dev: &Device) -> Vec<(String, Option<f32>)> {
    let mut rng = SplitMixRng::new(9);
    let obs = ObsBatch {
        visual: Some(random([ROWS, 1, 64, 64], &mut rng, dev)),
        spectrogram: random([ROWS, 2, SPEC[0], SPEC[1]], &mut rng, dev),
        pointgoal: None,
        maps: None,
    };
    let views = random([ROWS, 2, SPEC[0], SPEC[1]], &mut rng, dev);
    let n_envs = 3;
    let out = model.forward(
        model
            .take_inputs(obs)
            .expect("the batch holds AV-NAV's inputs"),
        Tensor::zeros([n_envs, model.hidden_size()], dev),
        Tensor::ones([ROWS, 1], dev),
        n_envs,
    );
    let afso = AfsoConfig {
        temperature: 0.07,
        samples: 8,
    }
    .build()
    .unwrap();
    let loss = afso.loss(
        model,
        AuxContext {
            audio_features: &out.audio_features,
            extra_views: Some(&views),
        },
        &mut rng,
    );
    assert!(loss.clone().into_scalar::<f32>().is_finite());
    let grads = GradientsParams::from_grads(loss.backward(), model);
    let mut map = GradMap {
        grads: &grads,
        path: Vec::new(),
        seen: Vec::new(),
    };
    model.visit(&mut map);
    map.seen
}

#[test]
fn the_gradient_reaches_the_audio_encoder_and_nothing_else() {
    let dev = Device::flex().autodiff();
    let model = AvNavConfig::cpu(SPEC).init(0, &dev).unwrap();
    let seen = afso_gradients(&model, &dev);
    let audio: Vec<_> = seen
        .iter()
        .filter(|(p, _)| p.starts_with("audio"))
        .collect();
    assert!(audio.len() >= 8, "{seen:?}");
    for (path, g) in &audio {
        assert!(g.is_some_and(|g| g > 0.0), "{path}: {g:?}");
    }
    let others: Vec<_> = seen
        .iter()
        .filter(|(p, _)| !p.starts_with("audio"))
        .collect();
    assert!(others.iter().any(|(p, _)| p.starts_with("visual")));
    assert!(others.iter().any(|(p, _)| p.starts_with("gru")));
    for (path, g) in &others {
        assert!(g.is_none_or(|g| g == 0.0), "{path} has a gradient: {g:?}");
    }
}

#[test]
fn with_a_projection_head_the_gradient_reaches_the_head_too() {
    let dev = Device::flex().autodiff();
    let model = AvNavConfig {
        projection: Some(16),
        ..AvNavConfig::cpu(SPEC)
    }
    .init(0, &dev)
    .unwrap();
    let seen = afso_gradients(&model, &dev);
    let head: Vec<_> = seen
        .iter()
        .filter(|(p, _)| p.starts_with("projection"))
        .collect();
    assert_eq!(head.len(), 4, "{seen:?}");
    for (path, g) in seen {
        let reached = g.is_some_and(|g| g > 0.0);
        let wanted = path.starts_with("audio") || path.starts_with("projection");
        assert_eq!(reached, wanted, "{path}: {g:?}");
    }
}

#[test]
fn bad_settings_are_refused_with_the_value() {
    let e = AfsoConfig {
        temperature: 0.0,
        samples: 256,
    }
    .build()
    .unwrap_err();
    assert!(e.to_string().contains("afso.temperature = 0"), "{e}");
    let e = AfsoConfig {
        temperature: 0.07,
        samples: 1,
    }
    .build()
    .unwrap_err();
    assert!(e.to_string().contains("afso.samples = 1"), "{e}");
}

#[test]
fn sampled_indices_are_distinct_seeded_and_cover_small_batches() {
    let draw = |seed| sample_indices(750, 256, &mut SplitMixRng::new(seed));
    let a = draw(1);
    assert_eq!(a.len(), 256);
    let mut sorted = a.clone();
    sorted.sort_unstable();
    sorted.dedup();
    assert_eq!(sorted.len(), 256, "without replacement");
    assert!(a.iter().all(|&i| i < 750));
    assert_eq!(a, draw(1));
    assert_ne!(a, draw(2));
    // A minibatch smaller than N is taken whole.
    let mut all = sample_indices(10, 256, &mut SplitMixRng::new(3));
    all.sort_unstable();
    assert_eq!(all, (0..10).collect::<Vec<_>>());
}
