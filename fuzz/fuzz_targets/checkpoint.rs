//! The checkpoint reader (`load_model`, what `avn eval --checkpoint` runs) on arbitrary input,
//! into a compact-preset AV-NAV model. The first byte picks the mode: the rest as the file
//! itself (the header, length and checksum checks), or the rest cut into JSON, model and
//! optimizer parts by two length bytes and framed with a valid header and checksum (so that the
//! JSON and burnpack decoders are reached). An error or a model; never a panic or an abort.
#![no_main]

use std::sync::OnceLock;

use avn::models::AvNav as Model;
use avn::train::{RunAgent, RunConfig, World};
use burn::prelude::Device;
use libfuzzer_sys::fuzz_target;

fn fresh() -> &'static Model {
    static MODEL: OnceLock<Model> = OnceLock::new();
    MODEL.get_or_init(|| {
        let mut cfg = RunConfig::default();
        cfg.world.preset = avn::env::Preset::Compact;
        let world = World::new(&cfg).expect("the compact world");
        <Model as RunAgent>::init(&cfg, &world, 0, &Device::flex()).expect("a model")
    })
}

/// FNV-1a 64 over the parts, as the checkpoint header stores it.
fn fnv1a(parts: &[&[u8]]) -> u64 {
    let mut h: u64 = 0xCBF2_9CE4_8422_2325;
    for p in parts {
        for &b in *p {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01B3);
        }
    }
    h
}

fuzz_target!(|data: &[u8]| {
    let Some((&mode, rest)) = data.split_first() else {
        return;
    };
    let bytes = if mode % 2 == 0 || rest.len() < 2 {
        rest.to_vec()
    } else {
        let (lens, body) = rest.split_at(2);
        let a = usize::from(lens[0]).min(body.len());
        let b = (a + usize::from(lens[1]) * 64).min(body.len());
        let (json, model, opt) = (&body[..a], &body[a..b], &body[b..]);
        let mut file = b"AVNCKPT1".to_vec();
        for n in [json.len(), model.len(), opt.len()] {
            file.extend_from_slice(&(n as u64).to_le_bytes());
        }
        file.extend_from_slice(&fnv1a(&[json, model, opt]).to_le_bytes());
        file.extend_from_slice(body);
        file
    };
    let path = avn_fuzz::scratch_file("fuzz.avnckpt", &bytes);
    let _ = avn::rl::load_model(&path, fresh().clone());
});
