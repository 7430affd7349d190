//! The AV-NAV network: parameter counts against SoundSpaces, shapes, seeding.

use avn_models::{AudioEmbedder, AvNavConfig, MapBatch, ObsBatch, Policy, Visual};
use burn::prelude::*;

#[test]
fn paper_parameter_counts_match_soundspaces() {
    let dev = Device::flex();
    // docs/reference/soundspaces.md §6; Replica's count is the one SoundSpaces' own log prints.
    let mp3d = AvNavConfig::paper([65, 26]).init(0, &dev).unwrap();
    assert_eq!(mp3d.num_params(), 4_952_453);
    let replica = AvNavConfig::paper([65, 69]).init(0, &dev).unwrap();
    assert_eq!(replica.num_params(), 4_346_693);
    let blind = AvNavConfig {
        visual: Visual::Blind,
        ..AvNavConfig::paper([65, 69])
    };
    assert_eq!(blind.init(0, &dev).unwrap().num_params(), 2_308_261);
}

#[test]
fn forward_shapes_and_seeded_weights() {
    let dev = Device::flex();
    let cfg = AvNavConfig::cpu([65, 26]);
    let net = cfg.init(7, &dev).unwrap();
    let (steps, n) = (3, 2);
    let b = steps * n;
    let obs = ObsBatch {
        visual: Some(Tensor::random(
            [b, 1, 64, 64],
            burn::tensor::Distribution::Default,
            &dev,
        )),
        spectrogram: Tensor::random([b, 2, 65, 26], burn::tensor::Distribution::Default, &dev),
        pointgoal: None,
        maps: None,
    };
    let out = net.forward(
        net.take_inputs(obs.clone()).unwrap(),
        Tensor::zeros([n, 128], &dev),
        Tensor::ones([b, 1], &dev),
        n,
    );
    assert_eq!(out.logits.dims(), [b, 4]);
    assert_eq!(out.values.dims(), [b, 1]);
    assert_eq!(out.hidden.dims(), [n, 128]);
    assert_eq!(out.audio_features.dims(), [b, 128]);
    assert_eq!(net.embed_audio(obs.spectrogram.clone()).dims(), [b, 128]);
    // The actor's gain of 0.01 makes the initial policy nearly uniform.
    let p: Vec<f32> = burn::tensor::activation::softmax(out.logits, 1)
        .into_data()
        .try_to_vec::<f32>()
        .unwrap();
    assert!(p.iter().all(|&x| (x - 0.25).abs() < 0.02), "{p:?}");
    // Same seed, same weights; another seed, others.
    let again = cfg.init(7, &dev).unwrap();
    let other = cfg.init(8, &dev).unwrap();
    // (Records also hold the random parameter ids, so compare the values.)
    let values = avn_models::parameter_bits::<avn_models::AvNav>;
    assert!(values(&net) == values(&again), "same seed, same weights");
    assert!(
        values(&net) != values(&other),
        "another seed, other weights"
    );
}

#[test]
fn sizes_the_encoders_cannot_take_are_errors() {
    let dev = Device::flex();
    let e = AvNavConfig::cpu([8, 8]).init(0, &dev).unwrap_err();
    assert!(e.to_string().contains("spectrogram size = 8×8"), "{e}");
    let e = AvNavConfig {
        image_size: 16,
        ..AvNavConfig::cpu([65, 26])
    }
    .init(0, &dev)
    .unwrap_err();
    assert!(e.to_string().contains("image size"), "{e}");
}

#[test]
fn take_inputs_refuses_a_batch_laid_out_for_another_network() {
    let dev = Device::flex();
    let spec = [65, 26];
    let b = 2;
    let random =
        |shape: [usize; 4]| Tensor::random(shape, burn::tensor::Distribution::Default, &dev);
    let depth = AvNavConfig::cpu(spec).init(0, &dev).unwrap();
    let blind = AvNavConfig {
        visual: Visual::Blind,
        ..AvNavConfig::cpu(spec)
    }
    .init(0, &dev)
    .unwrap();
    let with_goal = AvNavConfig {
        pointgoal: true,
        ..AvNavConfig::cpu(spec)
    }
    .init(0, &dev)
    .unwrap();
    let audio_only = ObsBatch {
        visual: None,
        spectrogram: random([b, 2, 65, 26]),
        pointgoal: None,
        maps: None,
    };
    let with_images = ObsBatch {
        visual: Some(random([b, 1, 64, 64])),
        ..audio_only.clone()
    };
    let e = depth.take_inputs(audio_only.clone()).unwrap_err();
    assert!(e.to_string().contains("AV-NAV: images is missing"), "{e}");
    let e = blind.take_inputs(with_images.clone()).unwrap_err();
    assert!(e.to_string().contains("images is present"), "{e}");
    let e = with_goal.take_inputs(with_images.clone()).unwrap_err();
    assert!(e.to_string().contains("point goal is missing"), "{e}");
    let e = depth
        .take_inputs(ObsBatch {
            pointgoal: Some(Tensor::zeros([b, 2], &dev)),
            ..with_images.clone()
        })
        .unwrap_err();
    assert!(e.to_string().contains("point goal is present"), "{e}");
    // AV-WaN's maps: no AV-NAV reads them.
    let maps = MapBatch {
        geometric: Tensor::zeros([b, 2, 8, 8], &dev),
        acoustic: Tensor::zeros([b, 1, 4, 4], &dev),
        action_mask: Tensor::ones([b, 81], &dev),
    };
    let e = depth
        .take_inputs(ObsBatch {
            maps: Some(maps),
            ..with_images.clone()
        })
        .unwrap_err();
    assert!(e.to_string().contains("AV-NAV: maps is present"), "{e}");
    // What each network reads: accepted, and the forward pass runs on it.
    for (net, batch) in [(&depth, with_images.clone()), (&blind, audio_only)] {
        let out = net.forward(
            net.take_inputs(batch).unwrap(),
            Tensor::zeros([b, 128], &dev),
            Tensor::ones([b, 1], &dev),
            b,
        );
        assert_eq!(out.logits.dims(), [b, 4]);
    }
    let goal = ObsBatch {
        pointgoal: Some(Tensor::zeros([b, 2], &dev)),
        ..with_images
    };
    assert!(with_goal.take_inputs(goal).is_ok());
}
