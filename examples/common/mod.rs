//! What the agents' examples share: arguments, a short run, its progress and its test.

use std::path::PathBuf;

use anyhow::Context;
use avn::train::{RunConfig, RunOptions, RunSummary, train};

/// A short run of `default_config` into `default_out` (replacing an earlier example run there):
/// `[--afso] [--updates N] [--config CONFIG.toml] [--out DIR]`, 10 updates by default, no
/// validation, a 40-episode test. Returns the run and its configuration.
pub(crate) fn short_run(
    default_config: &str,
    default_out: &str,
) -> anyhow::Result<(RunSummary, RunConfig)> {
    let mut updates = 10u64;
    let mut config = PathBuf::from(default_config);
    let mut out = PathBuf::from(default_out);
    let mut afso = false;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = || args.next().with_context(|| format!("{a} needs a value"));
        match a.as_str() {
            "--updates" | "--steps" => updates = value()?.parse()?,
            "--config" => config = value()?.into(),
            "--out" => out = value()?.into(),
            "--afso" => afso = true,
            other => anyhow::bail!("unknown argument {other:?}"),
        }
    }
    let mut cfg = RunConfig::from_file(&config)?;
    if afso {
        cfg.enable_afso();
    }
    cfg.train.num_updates = updates;
    cfg.train.checkpoint_interval = updates.max(1);
    cfg.eval.interval = 0;
    cfg.eval.test_episodes = 40;
    if out.join("config.toml").exists() {
        std::fs::remove_dir_all(&out).with_context(|| format!("clearing {}", out.display()))?;
    }
    let summary = train(cfg.clone(), &RunOptions::new(out), &mut |p| {
        if let Some(w) = p.report.window {
            let (r, s, spl) = (w.reward, w.success, w.spl);
            let aux: String = p
                .report
                .stats
                .aux
                .iter()
                .map(|a| format!(", {} loss {:.3} (weight {})", a.name, a.loss, a.weight))
                .collect();
            eprintln!(
                "update {}/{}: {:.0} fps, return {r:.2}, SR {s:.2}, SPL {spl:.2}{aux}",
                p.report.update + 1,
                p.total_updates,
                p.report.frames_per_second()
            );
        }
    })?;
    if let Some(t) = summary.test {
        eprintln!(
            "test ({} episodes): success {:.3} [{:.3}, {:.3}], SPL {:.3} [{:.3}, {:.3}]",
            t.episodes, t.success.mean, t.success.lo, t.success.hi, t.spl.mean, t.spl.lo, t.spl.hi
        );
    }
    eprintln!("run directory: {}", summary.dir.display());
    Ok((summary, cfg))
}
