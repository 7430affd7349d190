//! The AudioGoal task on hand-made scenes, and the agents without learning.

use avn_core::geometry::{Door, Room};
use avn_core::{FloorPlan, Vec3};
use avn_env::agents::{OracleAgent, RandomAgent, evaluate};
use avn_env::{
    Action, Aggregate, AudioGoal, AudioGoalConfig, EpisodeSampling, EpisodeSpec, Heading, Preset,
    Scene, SceneSet,
};

fn corridor() -> Scene {
    // One 5 × 1 m room: nodes at x = 0.5 … 4.5, y = 0.5.
    let plan = FloorPlan {
        rooms: vec![Room {
            name: "c".into(),
            min: [0.0, 0.0],
            max: [5.0, 1.0],
            height_m: 2.5,
            wall: "plaster".into(),
            floor: "tile".into(),
            ceiling: "plaster".into(),
        }],
        doors: Vec::<Door>::new(),
        furniture: vec![],
        materials: Default::default(),
        wall_type: "stud".into(),
    };
    Scene::from_plan("corridor", plan, Preset::MpLike).unwrap()
}

fn episode(scene: &Scene, start_x: f64, goal_x: f64, heading: Heading) -> EpisodeSpec {
    let g = scene.graph();
    let at = |x: f64| g.node_at(Vec3::new(x, 0.5, 0.0)).unwrap();
    let (start, goal) = (at(start_x), at(goal_x));
    EpisodeSpec {
        episode_id: "e".into(),
        scene_id: scene.id().into(),
        start,
        heading,
        goal,
        sound: "telephone".into(),
        geodesic_m: g.geodesic_m(start, goal),
        num_action: g.num_actions(start, heading, goal),
    }
}

#[test]
fn reward_sequence_collision_and_success() {
    let s = corridor();
    let ep = episode(&s, 0.5, 2.5, Heading::North);
    assert_eq!((ep.geodesic_m, ep.num_action), (2.0, 4)); // R, F, F, STOP
    let mut t = AudioGoal::reset(&s, &ep, AudioGoalConfig::default()).unwrap();
    let f = t.step(&s, Action::Forward); // facing north into the wall
    assert!(f.collided && (f.reward + 0.01).abs() < 1e-6);
    let r = t.step(&s, Action::Right);
    assert!(!r.collided && (r.reward + 0.01).abs() < 1e-6);
    let f = t.step(&s, Action::Forward);
    assert!(
        (f.reward - 0.99).abs() < 1e-6,
        "progress of 1 m: {}",
        f.reward
    );
    let back = t.step(&s, Action::Left);
    assert!((back.reward + 0.01).abs() < 1e-6);
    t.step(&s, Action::Right);
    let f = t.step(&s, Action::Forward);
    assert!((f.reward - 0.99).abs() < 1e-6);
    let stop = t.step(&s, Action::Stop);
    assert!(stop.success && stop.terminated && (stop.reward - 9.99).abs() < 1e-5);
    let m = t.metrics();
    assert_eq!((m.success, m.spl), (1.0, 1.0));
    assert!(
        (m.sna - 4.0 / 7.0).abs() < 1e-12,
        "7 actions for an optimum of 4"
    );
}

#[test]
fn reaching_the_goal_without_stop_is_not_success() {
    let s = corridor();
    let ep = episode(&s, 0.5, 1.5, Heading::East);
    let mut t = AudioGoal::reset(&s, &ep, AudioGoalConfig::default()).unwrap();
    let f = t.step(&s, Action::Forward);
    assert!(!f.success && !f.terminated);
    t.step(&s, Action::Forward);
    let stop = t.step(&s, Action::Stop); // one node past the goal
    assert!(!stop.success && stop.terminated);
    assert_eq!(t.metrics().success, 0.0);
    // The lenient rule counts STOP closer than 1 m, strictly: 1 m away is still a failure.
    let mut t = AudioGoal::reset(
        &s,
        &ep,
        AudioGoalConfig {
            lenient: true,
            ..AudioGoalConfig::default()
        },
    )
    .unwrap();
    t.step(&s, Action::Forward);
    t.step(&s, Action::Forward);
    t.step(&s, Action::Stop);
    assert_eq!(t.metrics().success, 0.0);
}

#[test]
fn the_step_limit_truncates() {
    let s = corridor();
    let ep = episode(&s, 0.5, 4.5, Heading::East);
    let cfg = AudioGoalConfig::default();
    let mut t = AudioGoal::reset(&s, &ep, cfg).unwrap();
    let mut last = None;
    for _ in 0..cfg.max_steps {
        last = Some(t.step(&s, Action::Left));
    }
    let last = last.unwrap();
    assert!(last.truncated && !last.terminated && t.is_done());
    assert_eq!(t.steps(), 500);
}

/// The end-of-episode diagnostics on hand-made episodes: where STOP was called, and whether the
/// goal was passed over.
#[test]
fn end_diagnostics_count_stop_hops_and_goal_visits() {
    let s = corridor();
    let cfg = AudioGoalConfig::default();
    let run = |start: f64, goal: f64, actions: &[Action]| {
        let ep = episode(&s, start, goal, Heading::East);
        let mut t = AudioGoal::reset(&s, &ep, cfg).unwrap();
        for &a in actions {
            t.step(&s, a);
        }
        t.metrics()
    };
    use Action::{Forward as F, Left as L, Stop};
    // Success: STOP on the goal, which was visited.
    let ok = run(0.5, 2.5, &[F, F, Stop]);
    assert_eq!(
        (ok.success, ok.stop_hops, ok.goal_visited),
        (1.0, Some(0), true)
    );
    // Early STOP two hops short: never on the goal.
    let early = run(0.5, 3.5, &[F, Stop]);
    assert_eq!((early.stop_hops, early.goal_visited), (Some(2), false));
    // Walked over the goal and stopped one hop past it.
    let past = run(0.5, 1.5, &[F, F, Stop]);
    assert_eq!(
        (past.success, past.stop_hops, past.goal_visited),
        (0.0, Some(1), true)
    );
    // The step limit: no STOP.
    let limit = run(0.5, 4.5, &vec![L; cfg.max_steps as usize]);
    assert_eq!(
        (limit.stop_hops, limit.goal_visited, limit.stopped()),
        (None, false, false)
    );
    let agg = Aggregate::new(&[ok, early, past, limit], 0);
    assert_eq!(agg.stopped.mean, 0.75);
    assert_eq!(agg.goal_visited.mean, 0.5);
    assert_eq!(agg.missed_goal.mean, 0.25);
    assert_eq!(&agg.stop_hops[..3], &[1, 1, 1]);
    assert_eq!(
        agg.stop_hops.iter().sum::<usize>(),
        3,
        "the step-limit episode is not binned"
    );
    assert_eq!(agg.mean_stop_hops(), Some(1.0));
}

#[test]
fn an_episode_off_the_graph_is_an_error() {
    let s = corridor();
    let mut ep = episode(&s, 0.5, 4.5, Heading::East);
    ep.goal = avn_env::NodeHandle(999);
    let e = AudioGoal::reset(&s, &ep, AudioGoalConfig::default()).unwrap_err();
    assert!(
        e.to_string().contains("999") && e.to_string().contains("goal node"),
        "{e}"
    );
}

#[test]
fn oracle_is_perfect_and_random_is_poor_on_test_scenes() {
    let scenes = SceneSet::Test.scenes(Preset::MpLike).unwrap();
    let mut episodes = Vec::new();
    for s in &scenes {
        episodes.extend(
            EpisodeSampling::default()
                .sample(s, 10, &["telephone"], 1)
                .unwrap(),
        );
    }
    assert_eq!(episodes.len(), 200);
    for ep in &episodes {
        assert!(
            ep.geodesic_m >= 4.0,
            "{}: geodesic {}",
            ep.episode_id,
            ep.geodesic_m
        );
    }
    let cfg = AudioGoalConfig::default();
    let oracle = Aggregate::new(
        &evaluate(&scenes, &episodes, &mut OracleAgent::default(), cfg).unwrap(),
        0,
    );
    assert!(
        (oracle.success.mean - 1.0).abs() < 1e-12 && (oracle.spl.mean - 1.0).abs() < 1e-12,
        "{oracle:?}"
    );
    // A shortest path may need a turn more than the fewest-actions path.
    assert!(oracle.sna.mean > 0.95, "{oracle:?}");
    eprintln!(
        "oracle on 200 test episodes: SR {:.3} SPL {:.3} SNA {:.3}",
        oracle.success.mean, oracle.spl.mean, oracle.sna.mean
    );
    let random = Aggregate::new(
        &evaluate(&scenes, &episodes, &mut RandomAgent::new(5), cfg).unwrap(),
        0,
    );
    eprintln!(
        "random on 200 test episodes: SR {:.3} SPL {:.3}",
        random.success.mean, random.spl.mean
    );
    assert!(random.success.mean < 0.1);
}

#[test]
fn episode_sampling_is_seeded() {
    let s = Scene::generate(4, Preset::MpLike).unwrap();
    let a = EpisodeSampling::default()
        .sample(&s, 20, &["telephone", "bird_trill"], 9)
        .unwrap();
    assert_eq!(
        a,
        EpisodeSampling::default()
            .sample(&s, 20, &["telephone", "bird_trill"], 9)
            .unwrap()
    );
    assert_ne!(
        a,
        EpisodeSampling::default()
            .sample(&s, 20, &["telephone", "bird_trill"], 10)
            .unwrap()
    );
    // Most episodes satisfy the geodesic/Euclidean filter.
    let g = s.graph();
    let ratio_ok = a
        .iter()
        .filter(|e| e.geodesic_m / g.node(e.start).position.distance(g.node(e.goal).position) > 1.1)
        .count();
    assert!(ratio_ok >= 10, "{ratio_ok} of 20");
    assert!(EpisodeSampling::default().sample(&s, 1, &[], 0).is_err());
}

#[test]
fn episodes_round_trip_through_soundspaces_json() {
    use avn_env::soundspaces::{read_episodes, write_episodes};
    let scenes = vec![
        Scene::generate(20_000, Preset::MpLike).unwrap(),
        Scene::generate(20_001, Preset::MpLike).unwrap(),
    ];
    let mut eps = Vec::new();
    for s in &scenes {
        eps.extend(
            EpisodeSampling::default()
                .sample(s, 5, &["telephone"], 2)
                .unwrap(),
        );
    }
    let dir = tempfile::tempdir().unwrap();
    for name in ["test.json", "test.json.gz"] {
        let path = dir.path().join(name);
        write_episodes(&path, &scenes, &eps).unwrap();
        assert_eq!(read_episodes(&path, &scenes).unwrap(), eps, "{name}");
    }
    // The schema is SoundSpaces': habitat coordinates (y up), a yaw quaternion, info fields.
    let text = std::fs::read_to_string(dir.path().join("test.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let e = &v["episodes"][0];
    assert!(
        e["start_position"][1].as_f64() == Some(0.0)
            && e["start_rotation"].as_array().unwrap().len() == 4
    );
    assert!(e["info"]["geodesic_distance"].is_number() && e["info"]["sound"] == "telephone");
    // A position off the graph is a clear error naming the file.
    let bad = text.replacen(
        &format!("\"start_position\":[{}", e["start_position"][0]),
        "\"start_position\":[123.456",
        1,
    );
    std::fs::write(dir.path().join("bad.json"), bad).unwrap();
    let err = read_episodes(dir.path().join("bad.json"), &scenes)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("bad.json") && err.contains("misalignment"),
        "{err}"
    );
}
