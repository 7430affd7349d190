//! AFSO end to end: the positives the training environments make, the loss in a run's metrics
//! and its resumption, evaluation without augmentation, and the experiment machinery.

use std::sync::Arc;

use avn::train::{RunConfig, World, eval_envs, model_config, training_envs};
use avn_acoustics::SoundId;
use avn_env::Environment;
use avn_env::sensors::AudioSensor;

use super::train::{TINY, avn, copy_up_to_update_2, learning_lines, ok};

/// train.rs's tiny run on the training sounds, tested on the unheard ones, without
/// validation, and with AFSO's settings for such a run (6 pairs per minibatch); AFSO still off.
fn tiny() -> RunConfig {
    let mut cfg: RunConfig = toml::from_str(TINY).unwrap();
    cfg.world.sounds = "train".into();
    cfg.eval.interval = 0;
    cfg.eval.val_sounds = "val".into();
    cfg.eval.test_sounds = "test".into();
    cfg.eval.test_episodes = 2;
    cfg.afso.samples = 6;
    cfg
}

fn tiny_afso() -> RunConfig {
    let mut cfg = tiny();
    cfg.enable_afso();
    cfg
}

#[test]
fn positives_share_the_anchor_rir_differ_in_source_and_repeat_with_the_seed() {
    let cfg = tiny_afso();
    let world = World::new(&cfg).unwrap();
    let sounds = avn_env::sound_set_by_name("train", world.preset.params().sample_rate).unwrap();
    let mut sensor = AudioSensor::new(Arc::clone(&world.rirs), 64 << 20).unwrap();
    let observe = |cfg: &RunConfig| {
        let needs = avn::models::AuxNeeds {
            extra_views: cfg.afso.enabled,
        };
        let mut envs = training_envs::<avn::models::AvNav>(cfg, &world, needs).unwrap();
        let first = envs.reset().unwrap();
        let acts = vec![avn_env::Action::Left; envs.len()];
        let second: Vec<_> = envs
            .step(&acts)
            .unwrap()
            .into_iter()
            .map(|s| s.observation)
            .collect();
        let scenes: Vec<_> = envs
            .envs()
            .iter()
            .map(|e| e.current().unwrap().scene().clone())
            .collect();
        (first, second, scenes)
    };
    let (first, second, scenes) = observe(&cfg);
    for (obs, scene) in first.iter().chain(&second).zip(scenes.iter().cycle()) {
        let (view, id) = obs.extra_view.as_ref().expect("AFSO makes extra views");
        // The agent's own sound was swapped at reset for a mix of two training sounds.
        assert!(
            matches!(obs.audio_key.sound, SoundId::Mix { .. }),
            "{:?}",
            obs.audio_key.sound
        );
        assert!(matches!(id, SoundId::Mix { .. }));
        assert_ne!(*id, obs.audio_key.sound, "the positive's source differs");
        assert_ne!(view.as_slice(), obs.spectrogram.as_slice());
        // Same key (scene, source, receiver, heading): the anchor's RIR with the positive's source
        // re-makes the positive, and with the anchor's own source re-makes the anchor.
        let key = &obs.audio_key;
        let mut again = |s: &SoundId| {
            sensor
                .observe(scene, key.at, &s.render(&sounds).unwrap())
                .unwrap()
        };
        assert_eq!(&again(id), view);
        assert_eq!(again(&key.sound), obs.spectrogram);
    }
    // A fresh draw at every step.
    assert_ne!(
        first[0].extra_view.as_ref().unwrap().1,
        second[0].extra_view.as_ref().unwrap().1
    );
    // The same seed gives the same positives, bit for bit; another seed others.
    let (again, _, _) = observe(&cfg);
    for (a, b) in first.iter().zip(&again) {
        assert_eq!(a.extra_view, b.extra_view);
        assert_eq!(a.audio_key, b.audio_key);
    }
    let mut other = cfg.clone();
    other.train.seed = 6;
    let (different, _, _) = observe(&other);
    assert_ne!(
        first[0].extra_view.as_ref().unwrap().1,
        different[0].extra_view.as_ref().unwrap().1
    );
}

#[test]
fn evaluation_environments_are_not_augmented() {
    let cfg = tiny_afso();
    let world = World::new(&cfg).unwrap();
    let (mut envs, lists) =
        eval_envs::<avn::models::AvNav>(&cfg, &world, "test", "test", 2, 0).unwrap();
    let obs = envs[0].reset(&lists[0][0]).unwrap();
    assert!(obs.extra_view.is_none());
    assert_eq!(
        obs.audio_key.sound,
        SoundId::named(lists[0][0].sound.clone())
    );
}

#[test]
fn an_unheard_evaluation_that_meets_a_training_sound_fails_loudly() {
    let mut cfg = tiny_afso();
    cfg.world.sounds = "test".into();
    let world = World::new(&cfg).unwrap();
    let m = model_config(&cfg, world.preset).unwrap();
    let model = m.init(0, &burn::prelude::Device::flex()).unwrap();
    let e = avn::train::evaluate_model(&cfg, &world, &model, "test", "test", 2, 0).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("unheard") && msg.contains("trained on"),
        "{msg}"
    );
    // Heard sounds are evaluated as such.
    assert!(avn::train::evaluate_model(&cfg, &world, &model, "test", "heard", 1, 0).is_ok());
}

#[test]
fn an_afso_run_logs_its_loss_and_resumes_bit_for_bit() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = tmp.path().join("tiny.toml");
    std::fs::write(&cfg, tiny().to_toml()).unwrap();
    let a = tmp.path().join("a");
    let args = [
        "train",
        "--afso",
        "--config",
        cfg.to_str().unwrap(),
        "--out",
        a.to_str().unwrap(),
    ];
    ok(&avn(&args));
    let saved = RunConfig::from_file(&a.join("config.toml")).unwrap();
    assert!(saved.afso.enabled && saved.augment.episode_sound);
    let la = learning_lines(&a);
    assert_eq!(la.len(), 3);
    for l in &la {
        let loss = l["afso_loss"].as_f64().unwrap();
        assert!(loss.is_finite() && loss > 0.0, "{l}");
        assert!((l["afso_weight"].as_f64().unwrap() - 0.2).abs() < 1e-6);
    }
    // Interrupted after update 2, then resumed: the extra views are re-made exactly.
    let b = tmp.path().join("b");
    copy_up_to_update_2(&a, &b);
    ok(&avn(&["train", "--resume", b.to_str().unwrap()]));
    assert_eq!(learning_lines(&b), la);
}

/// An extra evaluation's bad sound set fails before the first update, naming it, instead of
/// after the grid has trained.
#[test]
fn an_experiment_with_a_bad_evaluation_fails_before_training() {
    let tmp = tempfile::tempdir().unwrap();
    let base = tmp.path().join("base.toml");
    std::fs::write(&base, tiny().to_toml()).unwrap();
    let out = tmp.path().join("exp");
    let spec = tmp.path().join("exp.toml");
    std::fs::write(
        &spec,
        format!(
            "out = {:?}\nconfigs = [{:?}]\nseeds = [5]\nupdates = 2\n\n[[evaluations]]\n\
             name = \"odd\"\nscenes = \"test\"\nsounds = \"nope\"\nepisodes = 2\n",
            out.to_str().unwrap(),
            base.to_str().unwrap(),
        ),
    )
    .unwrap();
    let o = avn(&["experiment", spec.to_str().unwrap()]);
    let msg = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && msg.contains("evaluations.sounds = \"nope\"") && msg.contains("odd"),
        "{msg}"
    );
    assert!(!out.join("base-seed5").exists(), "a run was started");
}

#[test]
fn an_experiment_trains_its_grid_resumes_and_compares() {
    let tmp = tempfile::tempdir().unwrap();
    let base = tmp.path().join("base.toml");
    std::fs::write(&base, tiny().to_toml()).unwrap();
    let afso = tmp.path().join("with_afso.toml");
    std::fs::write(&afso, tiny_afso().to_toml()).unwrap();
    let out = tmp.path().join("exp");
    let spec = tmp.path().join("exp.toml");
    std::fs::write(
        &spec,
        format!(
            "out = {:?}\nconfigs = [{:?}, {:?}]\nseeds = [5]\nupdates = 2\n\n[[evaluations]]\n\
             name = \"heard\"\nscenes = \"test\"\nsounds = \"train\"\nepisodes = 2\n\
             checkpoint = \"last\"\n",
            out.to_str().unwrap(),
            base.to_str().unwrap(),
            afso.to_str().unwrap()
        ),
    )
    .unwrap();
    let table = ok(&avn(&["experiment", spec.to_str().unwrap()]));
    for run in ["base-seed5", "with_afso-seed5"] {
        let d = out.join(run);
        for f in [
            "ckpt-2.avnckpt",
            "test.json",
            "eval-heard.json",
            "curves.png",
        ] {
            assert!(d.join(f).exists(), "{run}/{f} missing");
        }
        assert!(table.contains(run), "{table}");
    }
    assert!(
        table.contains("heard: test scenes × train sounds"),
        "{table}"
    );
    // The extra evaluation took the last checkpoint and kept every episode, so the arms pair.
    let rec = avn::train::EvalRecord::read(&out.join("base-seed5/eval-heard.json")).unwrap();
    assert_eq!(rec.checkpoint.as_deref(), Some("ckpt-2.avnckpt"));
    assert_eq!(rec.episodes.len(), 2);
    assert!(table.contains("paired differences to base"), "{table}");
    assert!(
        table.contains("with_afso") && table.contains("ΔSPL"),
        "{table}"
    );
    assert!(learning_lines(&out.join("with_afso-seed5"))[0]["afso_loss"].is_number());
    assert!(
        learning_lines(&out.join("base-seed5"))[0]
            .get("afso_loss")
            .is_none()
    );
    assert!(out.join("compare.png").exists());

    // A second call trains nothing.
    let ckpt = out.join("base-seed5/ckpt-2.avnckpt");
    let before = std::fs::metadata(&ckpt).unwrap().modified().unwrap();
    let o = avn(&["experiment", spec.to_str().unwrap()]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("finished earlier"));
    ok(&o);
    assert_eq!(
        std::fs::metadata(&ckpt).unwrap().modified().unwrap(),
        before
    );

    // An interrupted run is continued only with --resume, and ends as the uninterrupted one.
    let full = learning_lines(&out.join("with_afso-seed5"));
    let run = out.join("with_afso-seed5");
    for f in [
        "ckpt-2.avnckpt",
        "test.json",
        "eval-heard.json",
        "best.avnckpt",
    ] {
        let _ = std::fs::remove_file(run.join(f));
    }
    let e = avn(&["experiment", spec.to_str().unwrap()]);
    assert!(!e.status.success());
    assert!(String::from_utf8_lossy(&e.stderr).contains("--resume"));
    ok(&avn(&["experiment", spec.to_str().unwrap(), "--resume"]));
    assert_eq!(learning_lines(&run), full);
    assert!(run.join("eval-heard.json").exists());

    // avn compare reads the same directories.
    let plot = tmp.path().join("cmp.png");
    let t = ok(&avn(&[
        "compare",
        out.join("base-seed5").to_str().unwrap(),
        run.to_str().unwrap(),
        "--plot",
        plot.to_str().unwrap(),
    ]));
    assert!(t.contains("SPL") && t.contains("with_afso-seed5"), "{t}");
    assert!(std::fs::metadata(&plot).unwrap().len() > 1000);
    // A glob over the experiment's folder also passes its picture: skipped with a note.
    let o = avn(&[
        "compare",
        out.join("base-seed5").to_str().unwrap(),
        out.join("compare.png").to_str().unwrap(),
        run.to_str().unwrap(),
        "--plot",
        plot.to_str().unwrap(),
    ]);
    assert_eq!(ok(&o), t);
    assert!(String::from_utf8_lossy(&o.stderr).contains("skipping"));
}

#[test]
fn bad_afso_settings_are_refused_naming_them() {
    let world = World::new(&tiny_afso()).unwrap();
    let refused = |edit: &dyn Fn(&mut RunConfig)| {
        let mut cfg = tiny_afso();
        edit(&mut cfg);
        match avn::train::build_trainer::<avn::models::AvNav>(&cfg, &world) {
            Ok(_) => panic!("accepted"),
            Err(e) => e.to_string(),
        }
    };
    assert!(refused(&|c| c.afso.samples = 1).contains("afso.samples = 1"));
    assert!(refused(&|c| c.afso.temperature = -1.0).contains("afso.temperature"));
    assert!(refused(&|c| c.afso.weight = f32::NAN).contains("afso.weight"));
    assert!(refused(&|c| c.augment.reverse_p = 2.0).contains("augment.reverse_p = 2"));
    assert!(refused(&|c| c.augment.mixup_alpha = -1.0).contains("augment.mixup_alpha"));
}

/// Paired differences on hand-made records: arms pair with the baseline by seed and episode; a
/// seed the baseline lacks is left out.
#[test]
fn paired_differences_pair_seeds_and_episodes() {
    use avn::experiment::{CompareRow, paired_differences};
    use avn::train::EvalRecord;
    use avn_env::{Aggregate, EpisodeMetrics};
    let row = |run: &str, successes: &[bool]| {
        let eps: Vec<EpisodeMetrics> = successes
            .iter()
            .map(|&s| EpisodeMetrics::new(s, 4.0, 4.0, 0.0, 5, 5))
            .collect();
        let rec = EvalRecord::new(
            std::path::Path::new("ckpt-2.avnckpt"),
            "test",
            "test",
            Aggregate::new(&eps, 0),
        )
        .with_episodes(eps);
        CompareRow {
            run: run.into(),
            evaluation: "unheard".into(),
            record: rec,
        }
    };
    let rows = vec![
        row("base-seed0", &[false, false, true, false]),
        row("base-seed1", &[false, true, false, false]),
        row("afso-seed0", &[true, false, true, false]),
        row("afso-seed1", &[false, true, true, true]),
        row("afso-seed2", &[true, true, true, true]),
    ];
    let d = paired_differences(&rows, None).unwrap();
    assert_eq!(d.len(), 1);
    let d = &d[0];
    assert_eq!((d.arm.as_str(), d.baseline.as_str()), ("afso", "base"));
    assert_eq!(d.seeds, ["0", "1"], "seed 2 has no baseline");
    assert_eq!(d.episodes, 4);
    // (+1 + 0 + 0 + 0) and (0 + 0 + 1 + 1) over 8 episode pairs: success +3/8, SPL the same.
    assert!((d.success.mean - 0.375).abs() < 1e-12, "{d:?}");
    assert!((d.spl.mean - 0.375).abs() < 1e-12);
    assert!(d.success.lo <= 0.375 && d.success.hi >= 0.375);
    // The record round-trips through its file with the episodes.
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("eval-unheard.json");
    rows[0].record.write(&path).unwrap();
    assert_eq!(EvalRecord::read(&path).unwrap(), rows[0].record);
}

/// The heard − unheard gap on hand-made records: per arm, its difference to the baseline's,
/// both intervals; records whose episodes differ are refused, naming the runs.
#[test]
fn gaps_pair_heard_and_unheard_episodes_and_records_with_other_episodes_are_refused() {
    use avn::experiment::{CompareRow, paired_differences, paired_gaps, seed_t_interval};
    use avn::train::{EpisodeId, EvalRecord};
    use avn_env::{Aggregate, EpisodeMetrics};
    let row = |run: &str, evaluation: &str, successes: &[bool]| {
        let eps: Vec<EpisodeMetrics> = successes
            .iter()
            .map(|&s| EpisodeMetrics::new(s, 4.0, 4.0, 0.0, 5, 5))
            .collect();
        let sound = if evaluation == "heard" {
            "bell"
        } else {
            "drum"
        };
        let ids = (0..eps.len() as u32)
            .map(|i| EpisodeId("scene-1".into(), i, 90, 10 + i, sound.into()))
            .collect();
        let rec = EvalRecord::new(
            std::path::Path::new("ckpt-2.avnckpt"),
            "test",
            sound,
            Aggregate::new(&eps, 0),
        )
        .with_episode_set(7, ids)
        .with_episodes(eps);
        CompareRow {
            run: run.into(),
            evaluation: evaluation.into(),
            record: rec,
        }
    };
    let (t, f) = (true, false);
    let mut rows = vec![
        // The baseline loses 2, 1 and 2 of 4 episodes when the sound is new; AFSO 0, 1, 0.
        row("base-seed0", "heard", &[t, t, t, f]),
        row("base-seed0", "unheard", &[f, t, f, f]),
        row("base-seed1", "heard", &[t, t, f, f]),
        row("base-seed1", "unheard", &[t, f, f, f]),
        row("base-seed2", "heard", &[t, t, t, t]),
        row("base-seed2", "unheard", &[t, t, f, f]),
        row("afso-seed0", "heard", &[t, t, f, f]),
        row("afso-seed0", "unheard", &[t, t, f, f]),
        row("afso-seed1", "heard", &[t, t, t, f]),
        row("afso-seed1", "unheard", &[t, f, t, f]),
        row("afso-seed2", "heard", &[t, f, f, f]),
        row("afso-seed2", "unheard", &[t, f, f, f]),
    ];
    let gaps = paired_gaps(&rows, "heard", "unheard", None).unwrap();
    assert_eq!(gaps.len(), 3, "{gaps:?}");
    let (base, afso, diff) = (&gaps[0], &gaps[1], &gaps[2]);
    assert_eq!(
        (base.arm.as_str(), base.baseline.as_deref()),
        ("base", None)
    );
    assert!((base.spl.mean - 5.0 / 12.0).abs() < 1e-12, "{base:?}");
    assert!((afso.spl.mean - 1.0 / 12.0).abs() < 1e-12, "{afso:?}");
    assert_eq!(diff.baseline.as_deref(), Some("base"));
    assert!((diff.spl.mean + 4.0 / 12.0).abs() < 1e-12, "{diff:?}");
    // The seed-level interval is the t interval over the per-seed gaps (−0.5, 0, −0.5).
    let want = seed_t_interval(&[-0.5, 0.0, -0.5]);
    assert!((diff.spl_seed_t.lo - want.lo).abs() < 1e-12 && diff.spl_seed_t.hi > diff.spl.hi);
    // The paired differences carry the same seed-level interval beside the bootstrap.
    let d = paired_differences(&rows, Some("base")).unwrap();
    assert!(d.iter().all(|d| d.spl_seed_t.lo <= d.spl_seed_t.mean));
    // An AFSO record of other episodes is refused, naming both runs.
    rows[7].record.episode_ids[2].1 = 99;
    let err = paired_differences(&rows, Some("base"))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("afso-seed0/unheard") && err.contains("base-seed0/unheard"),
        "{err}"
    );
    assert!(paired_gaps(&rows, "heard", "unheard", None).is_err());
}

#[test]
fn compare_groups_seeds_of_one_configuration() {
    use avn::experiment::{CompareRow, seed_summaries};
    let row = |run: &str, spl: f64| {
        let m = |x: f64| serde_json::json!({"mean": x, "lo": x, "hi": x});
        let record = serde_json::from_value(serde_json::json!({
            "checkpoint": "best.avnckpt", "scenes": "test", "sounds": "test",
            "results": {"episodes": 10, "success": m(2.0 * spl), "spl": m(spl),
                        "soft_spl": m(0.5), "sna": m(0.0), "distance_to_goal": m(3.0)}
        }))
        .unwrap();
        CompareRow {
            run: run.into(),
            evaluation: "test".into(),
            record,
        }
    };
    let rows = vec![
        row("afso-seed0", 0.1),
        row("afso-seed1", 0.3),
        row("base-seed0", 0.2),
        row("my-seedling", 0.4),
    ];
    assert_eq!(rows[0].group(), "afso");
    assert_eq!(rows[3].group(), "my-seedling");
    let s = seed_summaries(&rows);
    assert_eq!(s.len(), 1, "only afso has two seeds");
    assert_eq!(s[0].group, "afso");
    let (mean, lo, hi) = s[0].stats(1);
    assert!((mean - 0.2).abs() < 1e-12 && lo == 0.1 && hi == 0.3);
    assert!((s[0].stats(0).0 - 0.4).abs() < 1e-12);
}
