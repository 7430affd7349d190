//! Trains AV-NAV with PPO on the embedded world, then tests it: a short run by default.
//!
//! `cargo run --release --example av_nav -- [--afso] [--updates N] [--config CONFIG.toml]
//! [--out DIR]` (defaults: 10 updates of `configs/av_nav_cpu.toml` into
//! `target/av_nav_example`, replacing an earlier example run there; `--afso` turns AFSO on with
//! the config's AFSO values and logs its loss). For the full 30-minute run use
//! `cargo run --release -- train --config configs/av_nav_cpu.toml`.

mod common;

fn main() -> anyhow::Result<()> {
    common::short_run("configs/av_nav_cpu.toml", "target/av_nav_example")?;
    Ok(())
}
