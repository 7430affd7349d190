//! How well does the spectrogram's level alone tell "I am on the goal" from 1, 2 and 3 hops
//! away? The cue an agent needs to call STOP at the right node.
//!
//! For every scene of a set, a few goal nodes (spread over the node list) each get the source;
//! the receiver stands on the goal and on up to `--ring` nodes at each of 1, 2 and 3 hops, at all
//! four headings, and hears every sound of the set. The score is the spectrogram's mean value
//! (SoundSpaces' log1p magnitudes, both ears). Three AUROCs per hop distance (0.5 is chance, 1 a
//! perfect threshold):
//! - pooled: one threshold for every sound (what a policy trained on many sounds must find);
//! - per sound: a threshold fitted to each sound, the mean (and the worst) over the sounds;
//! - same goal: the goal against its own ring, same sound and heading (a relative cue, what an
//!   agent comparing one step with the last could use).
//!
//! ```sh
//! cargo run --release --example goal_cue -- [--preset compact] [--scenes val] [--sounds train] \
//!     [--goals 6] [--ring 4] [--json OUT.json]
//! ```

use std::collections::HashMap;
use std::io::Write;
use std::sync::Arc;

use anyhow::Context;
use avn::env::metrics::auroc;
use avn::env::sensors::AudioSensor;
use avn::env::{Heading, Preset, SceneSet, sound_set_by_name};
use avn::train::{RunConfig, World};
use rayon::prelude::*;

/// The farthest ring of hops compared with the goal (rings 1, 2, 3).
const MAX_HOPS: u32 = 3;

struct Args {
    preset: String,
    scenes: String,
    sounds: String,
    goals: usize,
    ring: usize,
    json: Option<std::path::PathBuf>,
}

fn parse() -> anyhow::Result<Args> {
    let mut a = Args {
        preset: "compact".into(),
        scenes: "val".into(),
        sounds: "train".into(),
        goals: 6,
        ring: 4,
        json: None,
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut value = || it.next().with_context(|| format!("{flag} needs a value"));
        match flag.as_str() {
            "--preset" => a.preset = value()?,
            "--scenes" => a.scenes = value()?,
            "--sounds" => a.sounds = value()?,
            "--goals" => a.goals = value()?.parse().context("--goals")?,
            "--ring" => a.ring = value()?.parse().context("--ring")?,
            "--json" => a.json = Some(value()?.into()),
            other => anyhow::bail!(
                "unknown argument {other:?}: use --preset, --scenes, --sounds, --goals, --ring, --json"
            ),
        }
    }
    anyhow::ensure!(
        a.goals > 0 && a.ring > 0,
        "--goals and --ring must be positive"
    );
    Ok(a)
}

/// One scored observation.
struct Obs {
    /// Index of the (scene, goal) pair.
    goal: usize,
    sound: usize,
    heading: usize,
    hops: u32,
    level: f64,
}

fn main() -> anyhow::Result<()> {
    let args = parse()?;
    let mut cfg = RunConfig::default();
    let preset: Preset = args.preset.parse()?;
    cfg.world.preset = preset;
    let world = World::new(&cfg)?;
    let scenes = args.scenes.parse::<SceneSet>()?.scenes(preset)?;
    let sounds = sound_set_by_name(&args.sounds, preset.params().sample_rate)?;
    let names = sounds.names().to_vec();
    let signals: Vec<Arc<[f32]>> = names
        .iter()
        .map(|n| sounds.get(n).cloned())
        .collect::<Result<_, _>>()?;
    let clock = std::time::Instant::now();
    let per_scene: Vec<Vec<Obs>> = scenes
        .par_iter()
        .enumerate()
        .map(|(si, scene)| -> anyhow::Result<Vec<Obs>> {
            let g = scene.graph();
            let mut sensor = AudioSensor::new(world.rirs.clone(), 64 << 20)?;
            let mut out = Vec::new();
            for (gi, goal) in g.spread_nodes(args.goals).into_iter().enumerate() {
                for (receiver, k) in g.rings_around(goal, args.ring, MAX_HOPS) {
                    for heading in Heading::ALL {
                        for (sound, signal) in signals.iter().enumerate() {
                            let spec = sensor.observe(
                                scene,
                                avn::env::sensors::Listening {
                                    source: goal,
                                    receiver,
                                    heading,
                                },
                                signal,
                            )?;
                            let v = spec.as_slice();
                            let level =
                                v.iter().map(|&x| f64::from(x)).sum::<f64>() / v.len() as f64;
                            out.push(Obs {
                                goal: si * args.goals + gi,
                                sound,
                                heading: heading.index(),
                                hops: k,
                                level,
                            });
                        }
                    }
                }
            }
            Ok(out)
        })
        .collect::<anyhow::Result<_>>()?;
    let obs: Vec<Obs> = per_scene.into_iter().flatten().collect();
    let mut out = std::io::stdout().lock();
    let levels = |pred: &dyn Fn(&Obs) -> bool| -> Vec<f64> {
        obs.iter().filter(|o| pred(o)).map(|o| o.level).collect()
    };
    writeln!(
        out,
        "goal cue by spectrogram level: {} scenes ({}), {} sounds ({}), {} goals per scene, \
         up to {} nodes per ring, 4 headings; {} observations in {:.1} s",
        scenes.len(),
        args.scenes,
        names.len(),
        args.sounds,
        args.goals,
        args.ring,
        obs.len(),
        clock.elapsed().as_secs_f64()
    )?;
    let on_goal = levels(&|o| o.hops == 0);
    let goal_level: HashMap<(usize, usize, usize), f64> = obs
        .iter()
        .filter(|o| o.hops == 0)
        .map(|o| ((o.goal, o.sound, o.heading), o.level))
        .collect();
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
    writeln!(out, "mean level on the goal {:.4}", mean(&on_goal))?;
    writeln!(
        out,
        "{:<6} {:>10} {:>8} {:>16} {:>16} {:>10}",
        "hops", "mean level", "pooled", "per sound (mean)", "per sound (min)", "same goal"
    )?;
    let mut rows = Vec::new();
    for k in 1..=MAX_HOPS {
        let away = levels(&|o| o.hops == k);
        let pooled = auroc(&on_goal, &away).context("no observations")?;
        let per_sound: Vec<f64> = (0..names.len())
            .filter_map(|s| {
                auroc(
                    &levels(&|o| o.hops == 0 && o.sound == s),
                    &levels(&|o| o.hops == k && o.sound == s),
                )
            })
            .collect();
        // Relative cue: each (goal, sound, heading)'s own goal level against its ring.
        let mut wins = 0.0;
        let mut pairs = 0.0;
        for o in obs.iter().filter(|o| o.hops == k) {
            let p = goal_level[&(o.goal, o.sound, o.heading)];
            pairs += 1.0;
            wins += if p > o.level {
                1.0
            } else if p == o.level {
                0.5
            } else {
                0.0
            };
        }
        let same_goal = wins / f64::max(pairs, 1.0);
        let ps_mean = mean(&per_sound);
        let ps_min = per_sound.iter().copied().fold(f64::INFINITY, f64::min);
        writeln!(
            out,
            "{k:<6} {:>10.4} {pooled:>8.3} {ps_mean:>16.3} {ps_min:>16.3} {same_goal:>10.3}",
            mean(&away)
        )?;
        rows.push(serde_json::json!({
            "hops": k,
            "mean_level": mean(&away),
            "auroc_pooled": pooled,
            "auroc_per_sound_mean": ps_mean,
            "auroc_per_sound_min": ps_min,
            "auroc_same_goal": same_goal,
        }));
    }
    if let Some(path) = &args.json {
        let j = serde_json::json!({
            "preset": args.preset,
            "scenes": args.scenes,
            "sounds": args.sounds,
            "goals_per_scene": args.goals,
            "ring": args.ring,
            "observations": obs.len(),
            "mean_level_on_goal": mean(&on_goal),
            "rows": rows,
        });
        std::fs::write(path, serde_json::to_string_pretty(&j)?)
            .with_context(|| format!("writing {}", path.display()))?;
    }
    Ok(())
}
