//! The audio sensor, the environment and AFSO's hooks, with a mock sampler.

use std::sync::Arc;

use avn_acoustics::sources::{Catalog, ClipRef, SoundSet, Source};
use avn_acoustics::{RirConfig, SoundId, SourceSampler};
use avn_core::SampleRate;
use avn_env::sensors::{AudioSensor, Listening, RenderedRirs, RirSource};
use avn_env::{
    Action, AudioGoalConfig, AudioGoalEnv, Environment, EpisodeSampling, Preset, SamplerHooks,
    Scene,
};
use rand::RngExt;

/// Draws one of two catalog sounds, reversed or not, from the RNG: a stand-in for
/// `avn-augment`'s AFSO sampler (a sibling crate this one must not depend on).
struct MockSampler(SoundSet);

impl SourceSampler for MockSampler {
    fn sample(&self, rng: &mut dyn rand::Rng) -> Source {
        let (name, _) = self.0.at(rng.random_range(0..self.0.len()));
        let id = SoundId::Clip(ClipRef {
            name: name.to_owned(),
            reversed: rng.random::<bool>(),
        });
        let signal = id.render(&self.0).unwrap();
        Source { id, signal }
    }

    fn n_samples(&self) -> usize {
        self.0.n_samples()
    }
}

fn setup() -> (Arc<Scene>, SoundSet, Arc<dyn RirSource>) {
    let scene = Arc::new(Scene::generate(20_001, Preset::MpLike).unwrap());
    let sounds = Catalog
        .sound_set(&["telephone", "bird_trill", "fan_desk"], SampleRate(16_000))
        .unwrap();
    let rirs: Arc<dyn RirSource> = Arc::new(RenderedRirs::new(RirConfig::default()).unwrap());
    (scene, sounds, rirs)
}

#[test]
fn observations_have_the_soundspaces_shape_and_keys() {
    let (scene, sounds, rirs) = setup();
    let ep = EpisodeSampling::default()
        .sample(&scene, 1, &["telephone"], 3)
        .unwrap()
        .remove(0);
    let mut env = AudioGoalEnv::new(
        scene.clone(),
        sounds,
        rirs,
        AudioGoalConfig::default(),
        64 << 20,
        1,
    )
    .unwrap();
    let obs = env.reset(&ep).unwrap();
    assert_eq!(obs.spectrogram.shape(), [2, 65, 26]);
    assert!(obs.spectrogram.as_slice().iter().any(|&v| v > 0.0));
    assert_eq!(
        (
            obs.audio_key.at.source,
            obs.audio_key.at.receiver,
            obs.audio_key.at.heading
        ),
        (ep.goal, ep.start, ep.heading)
    );
    assert_eq!(obs.audio_key.sound, SoundId::named("telephone"));
    assert!(obs.extra_view.is_none(), "no sampler, no extra view");
    let step = env.step(&Action::Left).unwrap();
    assert_eq!(step.observation.heading, ep.heading.left());
    assert_ne!(
        step.observation.spectrogram, obs.spectrogram,
        "turning changes what the ears hear"
    );
    let mut bad = ep.clone();
    bad.sound = "no_such_sound".into();
    let e = env.reset(&bad).unwrap_err().to_string();
    assert!(e.contains("no_such_sound"), "{e}");
}

#[test]
fn afso_hooks_share_the_rir_and_are_reproducible() {
    let (scene, sounds, rirs) = setup();
    let ep = EpisodeSampling::default()
        .sample(&scene, 1, &["telephone"], 4)
        .unwrap()
        .remove(0);
    let run = |seed| {
        let sampler = Arc::new(MockSampler(sounds.clone()));
        let mut env = AudioGoalEnv::new(
            scene.clone(),
            sounds.clone(),
            rirs.clone(),
            AudioGoalConfig::default(),
            64 << 20,
            seed,
        )
        .unwrap()
        .with_sampler(sampler, SamplerHooks::BOTH);
        let first = env.reset(&ep).unwrap();
        let second = env.step(&Action::Right).unwrap().observation;
        (first, second)
    };
    let (a, b) = run(7);
    // The episode's own sound was swapped at reset for a sampled one.
    assert!(matches!(a.audio_key.sound, SoundId::Clip(_)));
    // The extra view is the same RIR with a different source: re-rendering it from its id
    // with the sensor gives the same spectrogram.
    let (view, id) = a.extra_view.clone().unwrap();
    let mut sensor = AudioSensor::new(rirs.clone(), 64 << 20).unwrap();
    let again = sensor
        .observe(&scene, a.audio_key.at, &id.render(&sounds).unwrap())
        .unwrap();
    assert_eq!(view, again);
    assert!(b.extra_view.is_some());
    // Same seed, same draws.
    let (a2, _) = run(7);
    assert_eq!(a2.extra_view.unwrap().1, id);
    assert_eq!(a2.audio_key.sound, a.audio_key.sound);
}

#[test]
fn each_sampler_hook_switches_alone() {
    let (scene, sounds, rirs) = setup();
    let ep = EpisodeSampling::default()
        .sample(&scene, 1, &["telephone"], 4)
        .unwrap()
        .remove(0);
    let first = |hooks| {
        AudioGoalEnv::new(
            scene.clone(),
            sounds.clone(),
            rirs.clone(),
            AudioGoalConfig::default(),
            64 << 20,
            7,
        )
        .unwrap()
        .with_sampler(Arc::new(MockSampler(sounds.clone())), hooks)
        .reset(&ep)
        .unwrap()
    };
    let views_only = first(SamplerHooks {
        extra_view: true,
        swap_sound_at_reset: false,
    });
    assert_eq!(views_only.audio_key.sound, SoundId::named("telephone"));
    assert!(views_only.extra_view.is_some());
    let swap_only = first(SamplerHooks {
        extra_view: false,
        swap_sound_at_reset: true,
    });
    assert!(matches!(swap_only.audio_key.sound, SoundId::Clip(_)));
    assert!(swap_only.extra_view.is_none());
    let neither = first(SamplerHooks::default());
    assert_eq!(neither.audio_key.sound, SoundId::named("telephone"));
    assert!(neither.extra_view.is_none());
}

#[test]
fn the_rir_cache_respects_its_cap() {
    let (scene, _, rirs) = setup();
    let g = scene.graph();
    let mut sensor = AudioSensor::new(rirs, 600_000).unwrap();
    let signal = vec![0.1_f32; 16_000];
    let goal = g.handles().next().unwrap();
    for n in g.handles().take(6) {
        sensor
            .observe(
                &scene,
                Listening {
                    source: goal,
                    receiver: n,
                    heading: avn_env::Heading::North,
                },
                &signal,
            )
            .unwrap();
        assert!(
            sensor.cache_bytes() <= 600_000 || sensor.cache_bytes() < 400_000,
            "{}",
            sensor.cache_bytes()
        );
    }
    assert!(sensor.cache_bytes() <= 600_000);
}

#[test]
fn vec_env_is_deterministic_and_auto_resets() {
    use avn_env::{EpisodeIter, VecEnv};
    let (scene, sounds, rirs) = setup();
    let episodes = EpisodeSampling::default()
        .sample(&scene, 4, &["telephone", "fan_desk"], 2)
        .unwrap();
    let make = || {
        let envs = (0..3)
            .map(|i| {
                AudioGoalEnv::new(
                    scene.clone(),
                    sounds.clone(),
                    rirs.clone(),
                    AudioGoalConfig::default(),
                    64 << 20,
                    i,
                )
                .unwrap()
                .with_depth(avn_env::sensors::DepthConfig::small().build().unwrap())
            })
            .collect();
        let iters = (0..3)
            .map(|i| EpisodeIter::new(episodes.clone(), 100 + i).unwrap())
            .collect();
        VecEnv::new(envs, iters).unwrap()
    };
    let run = |mut v: VecEnv<AudioGoalEnv>| {
        let mut trace = Vec::new();
        for o in v.reset().unwrap() {
            trace.push((o.node, o.heading, o.spectrogram.as_slice()[100].to_bits()));
        }
        let mut ends = 0;
        for t in 0..30 {
            let actions = [
                Action::Forward,
                Action::Left,
                if t % 7 == 6 {
                    Action::Stop
                } else {
                    Action::Right
                },
            ];
            for s in v.step(&actions).unwrap() {
                ends += usize::from(s.terminated || s.truncated);
                assert_eq!(s.observation.depth.as_ref().unwrap().len(), 64 * 64);
                trace.push((
                    s.observation.node,
                    s.observation.heading,
                    s.observation.spectrogram.as_slice()[100].to_bits(),
                ));
            }
        }
        (trace, ends)
    };
    let (a, ends) = run(make());
    let (b, _) = run(make());
    assert_eq!(a, b, "same seeds, same run");
    assert_eq!(ends, 4, "the third env stops every 7 steps and is reset");
}

#[test]
fn keys_re_render_and_pointgoal_points_at_the_goal() {
    let (scene, sounds, rirs) = setup();
    let ep = EpisodeSampling::default()
        .sample(&scene, 1, &["telephone"], 8)
        .unwrap()
        .remove(0);
    let mut env = AudioGoalEnv::new(
        scene.clone(),
        sounds.clone(),
        rirs,
        AudioGoalConfig::default(),
        64 << 20,
        0,
    )
    .unwrap();
    let obs = env.reset(&ep).unwrap();
    let again = env
        .render_key(&obs.audio_key, sounds.get("telephone").unwrap())
        .unwrap();
    assert_eq!(again, obs.spectrogram, "a key re-makes its observation");
    let [l, r] = env.last_waveform();
    assert_eq!((l.len(), r.len()), (16_000, 16_000));
    let g = scene.graph();
    let (p, q) = (g.node(ep.start).position, g.node(ep.goal).position);
    assert!((f64::from(obs.pointgoal[0]) - p.distance(q)).abs() < 1e-4);
    // Turning right by 90° moves the goal 90° to the left in the agent frame (−φ grows by π/2).
    let turned = env.step(&Action::Right).unwrap().observation;
    let mut diff = f64::from(turned.pointgoal[1] - obs.pointgoal[1]);
    if diff < -std::f64::consts::PI {
        diff += std::f64::consts::TAU;
    }
    if diff > std::f64::consts::PI {
        diff -= std::f64::consts::TAU;
    }
    assert!(
        (diff - std::f64::consts::FRAC_PI_2).abs() < 1e-4 || obs.pointgoal[0] < 1e-6,
        "{diff}"
    );
}

#[test]
fn a_vec_env_snapshot_restores_the_same_run() {
    use avn_env::{EpisodeIter, VecEnv};
    let (scene, sounds, rirs) = setup();
    let episodes = EpisodeSampling::default()
        .sample(&scene, 3, &["telephone", "fan_desk"], 5)
        .unwrap();
    let make = || {
        let envs = (0..2)
            .map(|i| {
                AudioGoalEnv::new(
                    scene.clone(),
                    sounds.clone(),
                    rirs.clone(),
                    AudioGoalConfig::default(),
                    64 << 20,
                    i,
                )
                .unwrap()
                .with_sampler(Arc::new(MockSampler(sounds.clone())), SamplerHooks::BOTH)
            })
            .collect();
        let iters = (0..2)
            .map(|i| EpisodeIter::new(episodes.clone(), 7 + i).unwrap())
            .collect();
        VecEnv::new(envs, iters).unwrap()
    };
    let actions = |t: usize| {
        [
            if t % 5 == 4 {
                Action::Stop
            } else {
                Action::Forward
            },
            Action::ALL[t % 4],
        ]
    };
    let fingerprint = |o: &avn_env::Observation| {
        let (extra, id) = o.extra_view.as_ref().unwrap();
        (
            o.node,
            o.heading,
            o.audio_key.sound.clone(),
            o.spectrogram
                .as_slice()
                .iter()
                .map(|v| v.to_bits())
                .sum::<u32>(),
            extra.as_slice()[77].to_bits(),
            id.clone(),
        )
    };
    let mut a = make();
    a.reset().unwrap();
    for t in 0..12 {
        a.step(&actions(t)).unwrap();
    }
    let snap = a.snapshot().unwrap();
    let json = serde_json::to_string(&snap).unwrap();
    let mut b = make();
    let restored = b
        .restore(&serde_json::from_str::<Vec<_>>(&json).unwrap())
        .unwrap();
    let last_a: Vec<_> = a.step(&actions(12)).unwrap();
    let last_b: Vec<_> = b.step(&actions(12)).unwrap();
    assert_eq!(restored.len(), 2);
    for t in 13..30 {
        for (x, y) in a
            .step(&actions(t))
            .unwrap()
            .iter()
            .zip(&b.step(&actions(t)).unwrap())
        {
            assert_eq!(
                fingerprint(&x.observation),
                fingerprint(&y.observation),
                "step {t}"
            );
            assert_eq!(x.reward.to_bits(), y.reward.to_bits());
        }
    }
    for (x, y) in last_a.iter().zip(&last_b) {
        assert_eq!(fingerprint(&x.observation), fingerprint(&y.observation));
    }
    // A snapshot of other episodes is refused.
    let other = EpisodeSampling::default()
        .sample(&scene, 2, &["telephone"], 9)
        .unwrap();
    let mut c = VecEnv::new(
        vec![
            AudioGoalEnv::new(
                scene.clone(),
                sounds.clone(),
                rirs.clone(),
                AudioGoalConfig::default(),
                1 << 20,
                0,
            )
            .unwrap(),
            AudioGoalEnv::new(
                scene.clone(),
                sounds.clone(),
                rirs.clone(),
                AudioGoalConfig::default(),
                1 << 20,
                1,
            )
            .unwrap(),
        ],
        vec![
            EpisodeIter::new(other.clone(), 0).unwrap(),
            EpisodeIter::new(other, 1).unwrap(),
        ],
    )
    .unwrap();
    assert!(c.restore(&snap).is_err());
}

/// The rendered responses put the source and the ears at one height, node to node, as
/// SoundSpaces does: the response equals a render with both at `EAR_HEIGHT_M`, not one with
/// the source lower. On the goal node the near-field minimum holds: the response is finite at
/// every heading, and its peak (the direct sound) about 20 dB (1 m / 0.1 m) above the peak one
/// hop away.
#[test]
fn rendered_rirs_are_node_to_node_at_ear_height() {
    use avn_acoustics::rir::MIN_SOURCE_DISTANCE_M;
    use avn_core::Vec3;
    use avn_env::Heading;
    use avn_env::sensors::{EAR_HEIGHT_M, SOURCE_HEIGHT_M};
    assert_eq!(SOURCE_HEIGHT_M, EAR_HEIGHT_M);
    let (scene, _, rirs) = setup();
    let g = scene.graph();
    let goal = g.handles().next().unwrap();
    let (heading, next) = Heading::ALL
        .iter()
        .find_map(|&h| g.neighbour(goal, h).map(|n| (h, n)))
        .unwrap();
    let plan = scene.plan().unwrap();
    let at = |n, z| {
        let p = g.node(n).position;
        Vec3::new(p.x, p.y, z)
    };
    let mut renderer = RirConfig::default().build().unwrap();
    let ours = rirs
        .rir(&scene, Listening::new(goal, next, heading))
        .unwrap();
    let level = renderer
        .render(
            plan,
            at(goal, EAR_HEIGHT_M),
            at(next, EAR_HEIGHT_M),
            heading.degrees(),
        )
        .unwrap();
    let lower = renderer
        .render(
            plan,
            at(goal, 1.0),
            at(next, EAR_HEIGHT_M),
            heading.degrees(),
        )
        .unwrap();
    assert_eq!(ours, level, "source and ears at one height");
    assert_ne!(ours, lower);
    let peak = |b: &avn_core::AudioBuffer| {
        (0..b.n_channels())
            .flat_map(|c| b.channel(c).iter().map(|v| v.abs()))
            .fold(0.0_f32, f32::max)
    };
    let on_goal: Vec<_> = Heading::ALL
        .iter()
        .map(|&h| rirs.rir(&scene, Listening::new(goal, goal, h)).unwrap())
        .collect();
    assert!(
        on_goal
            .iter()
            .all(|b| (0..b.n_channels()).all(|c| b.channel(c).iter().all(|v| v.is_finite())))
    );
    let ratio_db = 20.0 * (peak(&on_goal[0]) / peak(&ours)).log10();
    let expect = 20.0 * (1.0 / MIN_SOURCE_DISTANCE_M as f32).log10();
    assert!(
        (ratio_db - expect).abs() < 6.0,
        "on the goal {ratio_db:.1} dB above one hop away (direct sounds alone: {expect:.1} dB)"
    );
}

/// One agent trait, two loops: an agent without sensors gives the same episode on the task
/// alone and through the environment; one that listens runs only through the environment.
#[test]
fn every_agent_runs_through_the_environment_and_listening_ones_only_there() {
    use avn_env::agents::{OracleAgent, RandomAgent, run_episode};
    use avn_env::listening::{DirectionFollower, run_listening_episode};
    let (scene, sounds, rirs) = setup();
    let cfg = AudioGoalConfig::default();
    let ep = EpisodeSampling::default()
        .sample(&scene, 2, &["telephone"], 11)
        .unwrap()
        .remove(0);
    let mut env = AudioGoalEnv::new(scene.clone(), sounds, rirs, cfg, 64 << 20, 1).unwrap();
    for seed in [0, 1] {
        let on_task = run_episode(&scene, &ep, &mut RandomAgent::new(seed), cfg).unwrap();
        let through = run_listening_episode(&mut env, &ep, &mut RandomAgent::new(seed)).unwrap();
        assert_eq!(on_task.metrics(), through);
        assert_eq!(on_task.trajectory(), env.task().unwrap().trajectory());
    }
    let oracle = run_listening_episode(&mut env, &ep, &mut OracleAgent::default()).unwrap();
    assert!(
        oracle.success == 1.0 && (oracle.spl - 1.0).abs() < 1e-6,
        "{oracle:?}"
    );
    let heard = run_listening_episode(&mut env, &ep, &mut DirectionFollower::default()).unwrap();
    assert!(heard.num_actions > 0, "{heard:?}");
    let e = run_episode(&scene, &ep, &mut DirectionFollower::default(), cfg).unwrap_err();
    assert!(
        e.to_string().contains("acts on the sensors' observations"),
        "{e}"
    );
}
