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
        avn::rl::frame_checkpoint(json, model, opt)
    };
    let path = avn_fuzz::scratch_file("fuzz.avnckpt", &bytes);
    let _ = avn::rl::load_model(&path, fresh().clone());
});
