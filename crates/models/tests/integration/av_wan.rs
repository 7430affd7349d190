//! The AV-WaN network: parameter count against a hand count, the masked actor, shapes.

use avn_models::{AudioEmbedder, AvWanConfig, MapBatch, ObsBatch, Policy, map_kernel_rule};
use burn::prelude::*;
use burn::tensor::Distribution;
use burn::tensor::activation::softmax;

/// `c_out · c_in · k² + c_out`.
fn conv(c_in: usize, c_out: usize, k: usize) -> usize {
    c_out * c_in * k * k + c_out
}

fn dense(d_in: usize, d_out: usize) -> usize {
    d_in * d_out + d_out
}

#[test]
fn paper_parameter_count_matches_a_hand_count() {
    // MP3D: spectrogram 65×26 (kernels 5/2, 3/2, 3/1 → 32·13·3), geometric crop 400
    // (8/5, 4/4, 3/2 → 32·9·9), acoustic crop 20 (5/2, 3/1, 3/1 → 32·4·4), GRU 1536 → 512 with
    // PyTorch's two bias vectors, 81 actions.
    let audio = conv(2, 32, 5) + conv(32, 64, 3) + conv(64, 32, 3) + dense(32 * 13 * 3, 512);
    let geometric = conv(2, 32, 8) + conv(32, 64, 4) + conv(64, 32, 3) + dense(32 * 9 * 9, 512);
    let acoustic = conv(1, 32, 5) + conv(32, 64, 3) + conv(64, 32, 3) + dense(32 * 4 * 4, 512);
    let gru = 3 * 512 * (1536 + 512) + 2 * 3 * 512;
    let heads = dense(512, 81) + dense(512, 1);
    let hand = audio + geometric + acoustic + gru + heads;
    assert_eq!(hand, 5_552_434);
    let dev = Device::flex();
    let net = AvWanConfig::paper([65, 26], 400).init(0, &dev).unwrap();
    assert_eq!(net.num_params(), hand);
    // Replica's 200-cell crop uses 8/4, 4/2, 3/1: 32·21·21 features.
    assert_eq!(map_kernel_rule(200), [(8, 4, 32), (4, 2, 64), (3, 1, 32)]);
    let replica = AvWanConfig::paper([65, 69], 200).init(0, &dev).unwrap();
    let replica_audio = conv(2, 32, 8) + conv(32, 64, 4) + conv(64, 32, 3) + dense(32 * 4 * 5, 512);
    let replica_geo = conv(2, 32, 8) + conv(32, 64, 4) + conv(64, 32, 3) + dense(32 * 21 * 21, 512);
    assert_eq!(
        replica.num_params(),
        replica_audio + replica_geo + acoustic + gru + heads
    );
}

fn batch(cfg: &AvWanConfig, rows: usize, mask: Vec<f32>, dev: &Device) -> ObsBatch {
    let [f, t] = cfg.spectrogram;
    let (g, a) = (cfg.geometric, cfg.acoustic);
    ObsBatch {
        visual: None,
        spectrogram: Tensor::random([rows, 2, f, t], Distribution::Default, dev),
        pointgoal: None,
        maps: Some(MapBatch {
            geometric: Tensor::random([rows, 2, g, g], Distribution::Default, dev),
            acoustic: Tensor::random([rows, 1, a, a], Distribution::Default, dev),
            action_mask: Tensor::from_data(TensorData::new(mask, [rows, cfg.n_actions]), dev),
        }),
    }
}

#[test]
fn the_masked_actor_gives_masked_cells_zero_probability_and_keeps_stop() {
    let dev = Device::flex();
    let cfg = AvWanConfig::cpu([65, 26]);
    let net = cfg.init(3, &dev).unwrap();
    let (steps, n) = (2, 3);
    let rows = steps * n;
    // Every other cell masked, and the centre masked too (the network must keep STOP).
    let mut mask = Vec::with_capacity(rows * 81);
    for _ in 0..rows {
        mask.extend((0..81).map(|k| if k % 2 == 0 || k == 40 { 0.0 } else { 1.0 }));
    }
    let out = net.forward(
        net.take_inputs(batch(&cfg, rows, mask.clone(), &dev))
            .unwrap(),
        Tensor::zeros([n, cfg.hidden], &dev),
        Tensor::ones([rows, 1], &dev),
        n,
    );
    assert_eq!(out.logits.dims(), [rows, 81]);
    assert_eq!(out.values.dims(), [rows, 1]);
    assert_eq!(out.hidden.dims(), [n, cfg.hidden]);
    assert_eq!(out.audio_features.dims(), [rows, cfg.hidden]);
    let p = softmax(out.logits, 1)
        .into_data()
        .try_to_vec::<f32>()
        .unwrap();
    for r in 0..rows {
        let row = &p[r * 81..(r + 1) * 81];
        for (k, &pk) in row.iter().enumerate() {
            if k == 40 || k % 2 == 1 {
                assert!(pk > 0.0, "row {r} cell {k}");
            } else {
                assert_eq!(pk, 0.0, "row {r} cell {k} is masked");
            }
        }
        assert!((row.iter().sum::<f32>() - 1.0).abs() < 1e-5);
    }
    // The audio encoder is the AudioEmbedder AFSO uses.
    let spec = Tensor::random([4, 2, 65, 26], Distribution::Default, &dev);
    assert_eq!(net.embed_audio(spec).dims(), [4, cfg.hidden]);
}

#[test]
fn the_same_seed_gives_the_same_network() {
    let dev = Device::flex();
    let cfg = AvWanConfig::cpu([65, 26]);
    let a = avn_models::parameter_bits(&cfg.init(1, &dev).unwrap());
    assert_eq!(a, avn_models::parameter_bits(&cfg.init(1, &dev).unwrap()));
    assert_ne!(a, avn_models::parameter_bits(&cfg.init(2, &dev).unwrap()));
    // An even action map has no centre.
    let even = AvWanConfig {
        n_actions: 64,
        ..cfg
    };
    assert!(even.init(0, &dev).is_err());
}

#[test]
fn take_inputs_needs_the_maps_and_refuses_images() {
    let dev = Device::flex();
    let cfg = AvWanConfig::cpu([65, 26]);
    let net = cfg.init(0, &dev).unwrap();
    let ok = batch(&cfg, 2, vec![1.0; 2 * cfg.n_actions], &dev);
    assert!(net.take_inputs(ok.clone()).is_ok());
    let e = net
        .take_inputs(ObsBatch {
            maps: None,
            ..ok.clone()
        })
        .unwrap_err();
    assert!(e.to_string().contains("AV-WaN: maps is missing"), "{e}");
    let e = net
        .take_inputs(ObsBatch {
            visual: Some(Tensor::zeros([2, 1, 8, 8], &dev)),
            ..ok
        })
        .unwrap_err();
    assert!(e.to_string().contains("images is present"), "{e}");
}
