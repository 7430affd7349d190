//! The shipped experiment files compare like with like (`train.rs` checks that every
//! configuration reads).

use std::path::Path;

use avn::experiment::{CheckpointPick, ExperimentSpec};
use avn::train::{AgentKind, RunConfig};

/// The unheard-sound experiment compares its arms at equal frames within each agent, on its
/// last checkpoints, with the decays on one horizon per agent; its arms differ only in what
/// they are meant to differ in (AFSO's switches).
#[test]
fn the_unheard_experiment_compares_like_with_like() {
    let spec =
        ExperimentSpec::from_file(Path::new("configs/experiments/unheard_cpu.toml")).unwrap();
    assert_eq!(spec.seeds, [0, 1, 2]);
    assert!(
        spec.evaluations
            .iter()
            .all(|e| e.checkpoint == CheckpointPick::Last && e.episodes >= 1000)
    );
    let runs: Vec<RunConfig> = spec
        .configs
        .iter()
        .map(|p| RunConfig::from_file(p).unwrap())
        .collect();
    for agent in [AgentKind::AvNav, AgentKind::AvWan] {
        let arms: Vec<&RunConfig> = runs.iter().filter(|c| c.model.agent == agent).collect();
        assert!(arms.len() >= 2, "{agent:?}");
        let strip = |c: &RunConfig| {
            let mut c = c.clone();
            c.afso = Default::default();
            c.augment = Default::default();
            c
        };
        for a in &arms {
            assert_eq!(
                strip(a),
                strip(arms[0]),
                "{agent}: arms differ beyond AFSO's switches"
            );
            assert!(
                a.ppo.decay_updates.is_some(),
                "{agent}: a fixed decay horizon"
            );
            assert_eq!(a.world.sounds, "train");
        }
    }
}

/// The committed results compare on a fresh clone as the results page says:
/// `avn compare docs/experiments/unheard/*` (every run of the experiment, its pictures
/// skipped), with the paired differences of each agent's AFSO arm.
#[test]
fn the_committed_experiment_results_compare() {
    let dir = Path::new("docs/experiments/unheard");
    let mut args: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path().to_string_lossy().into_owned())
        .collect();
    args.sort();
    let plot = tempfile::tempdir().unwrap();
    let png = plot.path().join("all.png");
    for (baseline, arm) in [
        ("av_nav_unheard_cpu", "av_nav_afso_cpu"),
        ("av_wan_unheard_cpu", "av_wan_afso_cpu"),
    ] {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_avn"))
            .arg("compare")
            .args(&args)
            .args(["--baseline", baseline, "--plot", png.to_str().unwrap()])
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&o.stdout);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let paired = text
            .lines()
            .find(|l| {
                let words: Vec<&str> = l.split_whitespace().collect();
                words.starts_with(&["unheard", arm]) && words.get(2) == Some(&"seeds")
            })
            .unwrap_or_else(|| panic!("no paired unheard line for {arm}: {text}"));
        assert!(paired.contains("ΔSPL"), "{paired}");
    }
}

/// The pre-registered schedule experiment (issue 34): the three AV-NAV arms, 5 seeds, run to
/// the configs' decay horizon (the learning rate reaches zero at the last update), every
/// checkpoint kept for the matched-skill evaluations, both sound sets on 1 000 episodes of the
/// last checkpoint.
#[test]
fn the_schedule_experiment_runs_every_arm_to_the_end_of_its_decay() {
    let spec =
        ExperimentSpec::from_file(Path::new("configs/experiments/unheard_schedule_cpu.toml"))
            .unwrap();
    assert_eq!(spec.seeds, [0, 1, 2, 3, 4]);
    assert_eq!(spec.configs.len(), 3);
    for p in &spec.configs {
        let c = RunConfig::from_file(p).unwrap();
        assert_eq!(c.model.agent, AgentKind::AvNav, "{}", p.display());
        assert_eq!(spec.updates, c.ppo.decay_updates, "{}", p.display());
        assert_eq!(
            c.train.keep_checkpoints,
            None,
            "{}: keeps every checkpoint",
            p.display()
        );
    }
    let names: Vec<&str> = spec.evaluations.iter().map(|e| e.name.as_str()).collect();
    assert_eq!(names, ["unheard", "heard"]);
    assert!(
        spec.evaluations
            .iter()
            .all(|e| e.checkpoint == CheckpointPick::Last && e.episodes == 1000)
    );
}
