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
