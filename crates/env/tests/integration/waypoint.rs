//! AV-WaN's waypoint environment: the action map, waypoint rewards, unreachable waypoints,
//! snapshots.

use std::sync::Arc;

use avn_acoustics::sources::Catalog;
use avn_core::{AudioBuffer, SampleRate, Vec3};
use avn_env::mapping::MapConfig;
use avn_env::sensors::{DepthConfig, Listening, RirSource};
use avn_env::waypoint::{ActionMap, WaypointConfig, WaypointEnv};
use avn_env::{AudioGoalConfig, AudioGoalEnv, Environment, EpisodeSpec, Heading, Resumable, Scene};

use crate::mapping::room_with_box;

/// Impulse responses without rendering: a click whose level falls with the hop distance.
struct ClickRirs;

impl RirSource for ClickRirs {
    fn rir(&self, scene: &Scene, at: Listening) -> avn_env::Result<AudioBuffer> {
        let d = scene.graph().geodesic_m(at.source, at.receiver) as f32;
        let mut ch = vec![0.0; 64];
        ch[0] = 1.0 / (1.0 + d);
        Ok(AudioBuffer::new(SampleRate(16_000), vec![ch.clone(), ch])?)
    }

    fn sample_rate(&self) -> SampleRate {
        SampleRate(16_000)
    }
}

fn camera() -> DepthConfig {
    DepthConfig {
        size: 64,
        ..DepthConfig::default()
    }
}

fn inner(scene: &Arc<Scene>) -> AudioGoalEnv {
    let sounds = Catalog
        .sound_set(&["telephone"], SampleRate(16_000))
        .unwrap();
    let task = AudioGoalConfig {
        distance_reward_scale: 0.25,
        ..AudioGoalConfig::default()
    };
    AudioGoalEnv::new(scene.clone(), sounds, Arc::new(ClickRirs), task, 8 << 20, 0)
        .unwrap()
        .with_depth(camera().build().unwrap())
}

fn waypoint_env(scene: &Arc<Scene>) -> WaypointEnv {
    let config = WaypointConfig {
        maps: MapConfig::mp3d(),
        max_primitive_steps: 10,
        camera: camera(),
        seed: 3,
    };
    WaypointEnv::new(inner(scene), config).unwrap()
}

fn episode(scene: &Scene, start: (f64, f64), heading: Heading, goal: (f64, f64)) -> EpisodeSpec {
    let g = scene.graph();
    let at = |(x, y): (f64, f64)| g.node_at(Vec3::new(x, y, 0.0)).unwrap();
    let (s, t) = (at(start), at(goal));
    EpisodeSpec {
        episode_id: "0".into(),
        scene_id: scene.id().into(),
        start: s,
        heading,
        goal: t,
        sound: "telephone".into(),
        geodesic_m: g.geodesic_m(s, t),
        num_action: g.num_actions(s, heading, t),
    }
}

#[test]
fn action_indices_cells_and_offsets_for_all_four_headings() {
    let m = ActionMap::new(9).unwrap();
    assert_eq!((m.len(), m.stop()), (81, 40));
    assert_eq!(m.cell(40).unwrap(), (4, 4));
    let t = m.target(40).unwrap();
    assert_eq!((t.forward, t.right), (0, 0));
    for k in 0..81 {
        let (r, c) = m.cell(k).unwrap();
        assert_eq!(m.index(r, c), k);
    }
    assert!(m.cell(81).is_err());
    assert!(ActionMap::new(8).is_err());
    // Row 0 is 4 ahead; column 8 is 4 to the right. Index 4·9 + 6 = 42: 0 ahead, 2 right.
    let t = m.target(6).unwrap();
    assert_eq!((t.forward, t.right), (4, 2));
    // World offsets (east, north) in metres on a 1 m grid, for "4 ahead, 2 right".
    let cases = [
        (Heading::North, (2.0, 4.0)),
        (Heading::East, (4.0, -2.0)),
        (Heading::South, (-2.0, -4.0)),
        (Heading::West, (-4.0, 2.0)),
    ];
    for (h, want) in cases {
        assert_eq!(m.world_offset_m(6, h, 1.0).unwrap(), want, "{h:?}");
    }
    // Half-metre grid: index 42 facing east is 1 m south (0 ahead, 2 right).
    assert_eq!(
        m.world_offset_m(42, Heading::East, 0.5).unwrap(),
        (0.0, -1.0)
    );
}

#[test]
fn a_waypoint_reward_is_the_sum_of_its_primitive_rewards_and_stop_succeeds() {
    let scene = Arc::new(room_with_box(None));
    let mut env = waypoint_env(&scene);
    // From (0.5, 0.5) facing east to the goal at (2.5, 1.5): 2 ahead, 1 to the left.
    let ep = episode(&scene, (0.5, 0.5), Heading::East, (2.5, 1.5));
    let obs = env.reset(&ep).unwrap();
    assert_eq!(obs.geometric.len(), 2 * 400 * 400);
    assert_eq!((obs.acoustic.len(), obs.action_mask.len()), (400, 81));
    assert_eq!(obs.action_mask[40], 1.0, "STOP is never masked");
    let m = env.action_map();
    let goal_action = m.index(4 - 2, 4 - 1);
    assert_eq!(obs.action_mask[goal_action], 1.0);
    let step = env.step(&goal_action).unwrap();
    assert_eq!(step.observation.node, ep.goal);
    assert_eq!((env.stats().reached, env.stats().stalled), (1, 0));
    assert!(!step.terminated);
    // The same primitive actions on a plain environment give the same rewards, summed.
    let primitive = env.inner().snapshot().unwrap().actions;
    let mut plain = inner(&scene);
    plain.reset(&ep).unwrap();
    let sum: f32 = primitive
        .iter()
        .map(|a| plain.step(a).unwrap().reward)
        .sum();
    assert_eq!(step.reward, sum);
    assert_eq!(env.stats().primitive_steps as usize, primitive.len());
    // Geodesic progress of 3 m at scale 0.25 and one slack per primitive step.
    let want = 0.25 * 3.0 - 0.01 * primitive.len() as f32;
    assert!(
        (step.reward - want).abs() < 1e-5,
        "{} vs {want}",
        step.reward
    );
    // STOP (the centre cell) on the goal ends the episode with success.
    let stop = env.step(&m.stop()).unwrap();
    assert!(stop.terminated && stop.success);
    assert_eq!(stop.metrics.unwrap().success, 1.0);
}

#[test]
fn an_unreachable_waypoint_ends_early_and_is_counted() {
    // A tall box fills the node 1 m east of (0.5, 0.5): the map marks it, the mask forbids it,
    // and asked for it anyway the planner gives up after its first (random) step.
    let scene = Arc::new(room_with_box(Some(1.6)));
    let mut env = waypoint_env(&scene);
    let ep = episode(&scene, (0.5, 0.5), Heading::East, (2.5, 1.5));
    let obs = env.reset(&ep).unwrap();
    let m = env.action_map();
    let into_box = m.index(3, 4);
    assert_eq!(obs.action_mask[into_box], 0.0, "the box's cell is masked");
    let step = env.step(&into_box).unwrap();
    let s = env.stats();
    assert_eq!(
        (s.waypoints, s.reached, s.unreachable, s.primitive_steps),
        (1, 0, 1, 1)
    );
    // The one random step turned in place or bumped the box: the agent is where it was.
    assert_eq!(s.stalled, 1);
    // The box's cell is mapped, as an obstacle: not free space. Chosen facing east from
    // (0.5, 0.5) with the goal at (2.5, 1.5), the waypoint turns atan(1/2) = 26.565° from the
    // straight line to the goal.
    assert_eq!((s.outside, s.stops, s.goal_angles), (1, 0, 1));
    assert_eq!(s.goal_angle_centideg, 2657);
    assert!(!step.terminated);
    // The same cell again is a repeat; STOP is neither, and the episode's metrics carry the
    // counts.
    env.step(&into_box).unwrap();
    let s = env.stats();
    assert_eq!((s.waypoints, s.repeated), (2, 1));
    let end = env.step(&m.stop()).unwrap();
    assert!(end.terminated);
    let counts = end.metrics.unwrap().waypoints.unwrap();
    assert_eq!(
        (
            counts.decisions,
            counts.stalled,
            counts.repeated,
            counts.stops
        ),
        (3, s.stalled, 1, 1)
    );
    assert_eq!(
        (counts.outside, counts.goal_angles),
        (s.outside, s.goal_angles)
    );
    assert_eq!(counts.stop_rate(), 1.0 / 3.0);
}

#[test]
fn a_snapshot_restores_the_maps_and_the_pose() {
    let scene = Arc::new(room_with_box(Some(1.6)));
    let ep = episode(&scene, (0.5, 0.5), Heading::North, (2.5, 0.5));
    let mut a = waypoint_env(&scene);
    a.reset(&ep).unwrap();
    let m = a.action_map();
    for k in [m.index(4, 6), m.index(3, 4), m.index(4, 2)] {
        a.step(&k).unwrap();
    }
    let snap = a.snapshot().unwrap();
    let mut b = waypoint_env(&scene);
    let restored = b.restore(&snap).unwrap();
    assert_eq!(b.pose(), a.pose());
    assert_eq!(b.geometric_map(), a.geometric_map());
    assert_eq!(b.stats(), a.stats());
    // And they go on identically.
    let (x, y) = (
        a.step(&m.index(2, 4)).unwrap(),
        b.step(&m.index(2, 4)).unwrap(),
    );
    assert_eq!(
        (x.reward, x.observation.node),
        (y.reward, y.observation.node)
    );
    assert_eq!(x.observation.geometric, y.observation.geometric);
    assert_eq!(restored.action_mask.len(), 81);
}
