//! AV-WaN's memory: the ego patch from depth, the geometric and acoustic maps, the planner.

use avn_core::geometry::{Furniture, Room};
use avn_core::{FloorPlan, Vec3};
use avn_env::mapping::{
    AcousticMap, GeometricMap, MapConfig, MapPose, Planner, PlannerStep, ego_map, onset_intensity,
};
use avn_env::sensors::DepthConfig;
use avn_env::{Action, Heading, Preset, Scene};

/// A 3 × 2 m room; optionally a box of `height` whose face is 1 m east of the node (0.5, 0.5).
pub(crate) fn room_with_box(height: Option<f64>) -> Scene {
    let plan = FloorPlan {
        rooms: vec![Room::new("a", [0.0, 0.0], [3.0, 2.0], 2.6)],
        doors: vec![],
        furniture: height
            .map(|h| Furniture {
                room: 0,
                min: Vec3::new(1.5, 0.1, 0.0),
                max: Vec3::new(1.8, 0.9, h),
            })
            .into_iter()
            .collect(),
        materials: Default::default(),
        wall_type: "stud".into(),
    };
    Scene::from_plan("room", plan, Preset::MpLike).unwrap()
}

fn ob(e: &avn_env::mapping::EgoMap, row: usize, col: usize) -> u8 {
    e.obstacle[row * e.size + col]
}

#[test]
fn a_wall_one_metre_ahead_marks_row_21_of_the_patch() {
    let cam = DepthConfig::default();
    // A wall facing the camera at planar depth 1 m everywhere (depth is divided by 10 m).
    let depth = vec![0.1_f32; cam.size * cam.size];
    let e = ego_map(&depth, &cam, &MapConfig::mp3d());
    assert_eq!(e.size, 31);
    // 1.0 m ahead is 10 cells of 0.1 m: row 31 − 10 = 21; ±1 m wide at that depth: columns 5..=25.
    for col in 5..=25 {
        assert_eq!(ob(&e, 21, col), 1, "column {col}");
    }
    for row in (0..31).filter(|&r| r != 21) {
        assert!((0..31).all(|c| ob(&e, row, c) == 0), "row {row}");
    }
    // Explored includes the obstacles.
    assert!((5..=25).all(|c| e.explored[21 * 31 + c] == 1));
}

#[test]
fn a_tall_box_is_an_obstacle_and_a_low_one_is_not() {
    let cam = DepthConfig::default();
    let camera = cam.build().unwrap();
    let cfg = MapConfig::mp3d();
    let patch = |height: f64| {
        let scene = room_with_box(Some(height));
        let n = scene.graph().node_at(Vec3::new(0.5, 0.5, 0.0)).unwrap();
        ego_map(
            &camera.render(&scene, n, Heading::East).unwrap(),
            &cam,
            &cfg,
        )
    };
    let tall = patch(1.6);
    assert_eq!(ob(&tall, 21, 15), 1, "the box face 1 m ahead");
    // Nothing between the agent and the box.
    assert!((22..31).all(|r| ob(&tall, r, 15) == 0));
    let low = patch(0.3);
    assert_eq!(
        ob(&low, 21, 15),
        0,
        "a 0.3 m box is below the obstacle band"
    );
    assert_eq!(low.explored[21 * 31 + 15], 1, "but its top is seen");
    // The wall 2.5 m ahead (x = 3) is an obstacle in row 31 − 25 = 6 over the low box.
    assert_eq!(ob(&low, 6, 15), 1);
}

#[test]
fn rotating_the_agent_rotates_the_crop() {
    let cfg = MapConfig::mp3d();
    let (r0, c0) = cfg.origin();
    let mut e = ego_map(&vec![0.1_f32; 128 * 128], &DepthConfig::default(), &cfg);
    // Keep one obstacle cell: straight ahead, 1 m.
    e.obstacle.iter_mut().for_each(|v| *v = 0);
    e.obstacle[21 * 31 + 15] = 1;
    let mut map = GeometricMap::for_config(&cfg);
    let north = MapPose {
        row: r0,
        col: c0,
        heading: Heading::North,
    };
    map.update(&e, north);
    assert!(map.is_obstacle(r0 - 10, c0), "1 m north is 10 rows up");
    let east = MapPose {
        heading: Heading::East,
        ..north
    };
    map.update(&e, east);
    assert!(map.is_obstacle(r0, c0 + 10), "1 m east is 10 columns right");
    let s = 40;
    let at = |crop: &[f32], i: usize, j: usize| crop[i * s + j];
    // Egocentric: facing north, the north obstacle is ahead and the east one on the right.
    let c = map.crop(north, s);
    assert_eq!((at(&c, 10, 20), at(&c, 20, 30)), (1.0, 1.0));
    // Facing east, the east obstacle is ahead and the north one on the left.
    let c = map.crop(east, s);
    assert_eq!((at(&c, 10, 20), at(&c, 20, 10)), (1.0, 1.0));
    // Facing south, north is behind and east on the left.
    let south = MapPose {
        heading: Heading::South,
        ..north
    };
    let c = map.crop(south, s);
    assert_eq!((at(&c, 30, 20), at(&c, 20, 10)), (1.0, 1.0));
    assert_eq!(c.iter().take(s * s).filter(|&&v| v > 0.0).count(), 2);
}

#[test]
fn the_acoustic_map_averages_half_and_half() {
    let mut wave = [vec![0.0_f32; 1000], vec![0.0_f32; 1000]];
    wave[0][100] = 1.0;
    wave[1][120] = 0.5;
    // Onset 100 (the first sample above 10 % of the peak on either channel), then 150 samples of
    // both channels: (1 + 0.25) / 300.
    assert!((onset_intensity(&wave) - 1.25 / 300.0).abs() < 1e-9);
    assert_eq!(onset_intensity(&[vec![0.0; 10], vec![0.0; 10]]), 0.0);

    let cfg = MapConfig::mp3d();
    let (r0, c0) = cfg.origin();
    let pose = MapPose {
        row: r0,
        col: c0,
        heading: Heading::North,
    };
    let mut m = AcousticMap::new(cfg.grid_cells(), cfg.stride());
    m.update(pose, 1.0);
    m.update(pose, 0.5);
    let (gr, gc) = (r0 / 10, c0 / 10);
    assert_eq!(m.value(gr, gc), 0.75);
    m.update(pose, 0.25);
    assert_eq!(m.value(gr, gc), 0.5);
    let moved = pose.after(Action::Forward, false, cfg.stride());
    m.update(moved, 2.0);
    assert_eq!((m.value(gr - 1, gc), m.value(gr, gc)), (2.0, 0.5));
    // The crop is egocentric too: facing east, the cell to the north is on the left.
    let east = MapPose {
        heading: Heading::East,
        ..pose
    };
    let crop = m.crop(east, 20);
    assert_eq!((crop[10 * 20 + 10], crop[10 * 20 + 9]), (0.5, 2.0));
    // A collision does not move the pose.
    assert_eq!(pose.after(Action::Forward, true, 10), pose);
}

#[test]
fn the_planner_finds_shortest_paths_and_drops_exactly_the_collided_edge() {
    let cfg = MapConfig::mp3d();
    let (r0, c0) = cfg.origin();
    let mut map = GeometricMap::for_config(&cfg);
    let mut planner = Planner::new(&cfg, 7);
    let here = (r0 / 10, c0 / 10);
    // Open grid: 3 east is 3 hops.
    let goal = (here.0, here.1 + 3);
    assert_eq!(planner.path(here, goal).unwrap().len(), 4);
    // A short wall of obstacle cells half-way to the next node east (5 cells ahead, from 2
    // cells left to 2 right): only that edge crosses it, so the detour is 1 + 3 + 1 = 5 hops.
    let mut e = ego_map(
        &[0.0_f32; 4],
        &DepthConfig {
            size: 2,
            ..DepthConfig::default()
        },
        &cfg,
    );
    assert!(e.obstacle.iter().all(|&v| v == 0));
    // Write the wall straight into the map through an ego patch seen facing east.
    e.obstacle[(31 - 5) * 31 + 15] = 1;
    for s in 1..=2 {
        e.obstacle[(31 - 5) * 31 + 15 + s] = 1;
        e.obstacle[(31 - 5) * 31 + 15 - s] = 1;
    }
    let pose = MapPose {
        row: r0,
        col: c0,
        heading: Heading::East,
    };
    let bbox = map.update(&e, pose);
    planner.update(&map, bbox);
    assert!(map.is_obstacle(r0, c0 + 5) && map.is_obstacle(r0 + 2, c0 + 5));
    assert!(!planner.is_open(here, Heading::East));
    assert!(planner.is_open((here.0 + 1, here.1), Heading::North));
    // The parallel edges one grid row away (10 cells) pass beside the wall.
    assert!(planner.is_open((here.0 + 1, here.1), Heading::East));
    let p = planner.path(here, goal).unwrap();
    assert_eq!(p.len(), 6, "{p:?}");
    // Facing east, the first hop (north or south, around the wall) needs a quarter turn.
    let step = planner.next_action(
        MapPose {
            heading: Heading::East,
            ..pose
        },
        goal,
    );
    assert!(
        matches!(step, PlannerStep::Planned(Action::Left | Action::Right)),
        "{step:?}"
    );
    // A collision removes exactly that edge, both ways.
    let n = (here.0 - 1, here.1);
    assert!(planner.is_open(n, Heading::East));
    planner.remove_edge(n, Heading::East);
    assert!(!planner.is_open(n, Heading::East));
    assert!(!planner.is_open((n.0, n.1 + 1), Heading::West));
    assert!(planner.is_open(n, Heading::North) && planner.is_open(n, Heading::West));
    assert!(planner.is_open((n.0, n.1 + 1), Heading::East));
    // An obstacle on a node makes it unreachable; with no path the action is random and never
    // FORWARD into a closed edge.
    let blocked = (here.0, here.1 + 1);
    map = GeometricMap::for_config(&cfg);
    let mut e2 = e.clone();
    e2.obstacle.iter_mut().for_each(|v| *v = 0);
    e2.obstacle[(31 - 10) * 31 + 15] = 1;
    let bbox = map.update(&e2, pose);
    planner.update(&map, bbox);
    assert!(!planner.is_free(blocked));
    assert_eq!(planner.path(here, blocked), None);
    for _ in 0..20 {
        match planner.next_action(pose, blocked) {
            PlannerStep::NoPath(a) => assert_ne!(a, Action::Forward),
            other => panic!("{other:?}"),
        }
    }
}
