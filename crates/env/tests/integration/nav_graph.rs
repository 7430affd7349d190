//! The navigation graph on hand-made scenes.

use avn_core::geometry::{Door, Furniture, Room};
use avn_core::{FloorPlan, Vec3};
use avn_env::{Error, Heading, NavGraph, Preset, Scene};

fn room(name: &str, min: [f64; 2], max: [f64; 2]) -> Room {
    Room::new(name, min, max, 2.6)
}

/// Two 3 × 2 m rooms side by side, a 1 m door in the middle cell of the shared wall.
fn two_rooms() -> FloorPlan {
    FloorPlan {
        rooms: vec![
            room("a", [0.0, 0.0], [3.0, 2.0]),
            room("b", [3.0, 0.0], [6.0, 2.0]),
        ],
        doors: vec![Door {
            rooms: [0, 1],
            center: [3.0, 0.5],
            width_m: 1.0,
            height_m: 2.0,
        }],
        furniture: vec![],
        materials: Default::default(),
        wall_type: "stud".into(),
    }
}

#[test]
fn edges_geodesics_and_actions() {
    let g = NavGraph::build("two", &two_rooms(), 1.0, 0.2).unwrap();
    // 3 × 2 cells per room.
    assert_eq!(g.len(), 12);
    // Within each room 7 edges (3×2 grid); across the wall only through the door (row y = 0.5).
    assert_eq!(g.n_edges(), 7 + 7 + 1);
    let at = |x: f64, y: f64| g.node_at(Vec3::new(x, y, 0.0)).unwrap();
    let (a, b) = (at(2.5, 0.5), at(3.5, 0.5));
    assert_eq!(g.neighbour(a, Heading::East), Some(b));
    assert_eq!(g.neighbour(b, Heading::West), Some(a));
    assert_eq!(
        g.neighbour(at(2.5, 1.5), Heading::East),
        None,
        "no door in the upper row"
    );
    // From the top-left corner to the top-right corner: down to the door row, across, up.
    let (tl, tr) = (at(0.5, 1.5), at(5.5, 1.5));
    assert_eq!(g.geodesic_m(tl, tr), 7.0);
    // Facing east: F, R (face south), F, L (face east), F×5 … through the door, then L, F: 10
    // moves and turns … counted by hand: right-turn 1, forward 1 (to row 0.5), left 1, forward 5,
    // left 1, forward 1, STOP 1 = 11.
    assert_eq!(g.num_actions(tl, Heading::East, tr), 11);
    // Already there: only STOP.
    assert_eq!(g.num_actions(tl, Heading::North, tl), 1);
    // Facing the wrong way, one cell away: turn twice, forward, STOP.
    let next = at(1.5, 1.5);
    assert_eq!(g.num_actions(tl, Heading::West, next), 4);
}

#[test]
fn furniture_removes_nodes_and_a_closed_door_splits() {
    let mut plan = two_rooms();
    plan.furniture.push(Furniture {
        room: 0,
        min: Vec3::new(1.1, 1.1, 0.0),
        max: Vec3::new(1.9, 1.9, 0.7),
    });
    let g = NavGraph::build("f", &plan, 1.0, 0.2).unwrap();
    assert!(
        g.node_at(Vec3::new(1.5, 1.5, 0.0)).is_none(),
        "the box's cell is not navigable"
    );
    assert_eq!(g.len(), 11);
    let mut closed = two_rooms();
    closed.doors.clear();
    closed.rooms[1].max = [7.0, 2.0]; // the bigger room wins the largest-component rule
    let g = NavGraph::build("closed", &closed, 1.0, 0.2).unwrap();
    assert_eq!(g.len(), 8);
    assert!(g.handles().all(|n| g.node(n).room == 1));
}

#[test]
fn a_scene_with_no_navigable_node_is_an_error() {
    let mut plan = two_rooms();
    plan.doors.clear();
    plan.rooms = vec![room("tiny", [0.0, 0.0], [3.0, 2.0])];
    plan.furniture.push(Furniture {
        room: 0,
        min: Vec3::new(0.0, 0.0, 0.0),
        max: Vec3::new(3.0, 2.0, 0.8),
    });
    let e = Scene::from_plan("blocked", plan, Preset::MpLike).unwrap_err();
    assert!(matches!(e, Error::NoNavigableNode { .. }), "{e}");
    assert!(e.to_string().contains("blocked"));
}

#[test]
fn headings_turn_and_step() {
    assert_eq!(Heading::North.left(), Heading::West);
    assert_eq!(Heading::North.right(), Heading::East);
    assert_eq!(Heading::West.right(), Heading::North);
    assert_eq!(Heading::East.step(), (1, 0));
    assert_eq!(Heading::from_degrees(-90.0), Heading::West);
    assert_eq!(Heading::from_degrees(181.0), Heading::South);
    assert_eq!(Heading::South.degrees(), 180.0);
}

#[test]
fn depth_sees_walls_and_boxes_at_their_distance() {
    use avn_env::sensors::DepthConfig;
    let mut plan = two_rooms();
    plan.doors.clear();
    plan.rooms.truncate(1);
    let scene = Scene::from_plan("depth", plan.clone(), Preset::MpLike).unwrap();
    let cam = DepthConfig {
        size: 64,
        ..DepthConfig::default()
    }
    .build()
    .unwrap();
    let g = scene.graph();
    // Room a is 3 × 2 m; at (0.5, 0.5) facing east the wall at x = 3 is 2.5 m ahead.
    let n = g.node_at(Vec3::new(0.5, 0.5, 0.0)).unwrap();
    let img = cam.render(&scene, n, Heading::East).unwrap();
    let centre = |img: &[f32]| img[32 * 64 + 32];
    assert!((centre(&img) - 0.25).abs() < 1e-4, "{}", centre(&img));
    // Facing north: the wall at y = 2 is 1.5 m ahead.
    assert!((centre(&cam.render(&scene, n, Heading::North).unwrap()) - 0.15).abs() < 1e-4);
    // A tall box 1 m ahead shows at 1 m; a low one (0.3 m) does not hide the wall at eye level.
    plan.furniture.push(avn_core::geometry::Furniture {
        room: 0,
        min: Vec3::new(1.5, 0.1, 0.0),
        max: Vec3::new(1.8, 0.9, 1.6),
    });
    let with_box = Scene::from_plan("box", plan.clone(), Preset::MpLike).unwrap();
    let n = with_box.graph().node_at(Vec3::new(0.5, 0.5, 0.0)).unwrap();
    assert!((centre(&cam.render(&with_box, n, Heading::East).unwrap()) - 0.1).abs() < 1e-4);
    plan.furniture[0].max.z = 0.3;
    let low = Scene::from_plan("low", plan, Preset::MpLike).unwrap();
    let n = low.graph().node_at(Vec3::new(0.5, 0.5, 0.0)).unwrap();
    let img = cam.render(&low, n, Heading::East).unwrap();
    assert!((centre(&img) - 0.25).abs() < 1e-4);
    assert!(
        img[63 * 64 + 32] < 0.2,
        "the bottom row sees the floor or the low box close by"
    );
}

#[test]
fn depth_looks_through_an_open_door() {
    use avn_env::sensors::DepthConfig;
    let scene = Scene::from_plan("door", two_rooms(), Preset::MpLike).unwrap();
    let cam = DepthConfig {
        size: 64,
        ..DepthConfig::default()
    }
    .build()
    .unwrap();
    let n = scene.graph().node_at(Vec3::new(0.5, 0.5, 0.0)).unwrap();
    // Facing east along y = 0.5 through the door at x = 3: the far wall of room b at x = 6.
    let img = cam.render(&scene, n, Heading::East).unwrap();
    assert!(
        (img[32 * 64 + 32] - 0.55).abs() < 1e-4,
        "{}",
        img[32 * 64 + 32]
    );
    // Above the door (2 m) the lintel: the top row looks up at 45°, hitting the wall at x = 3.
    assert!(img[0] < 0.3);
}

#[test]
fn rgb_is_flat_shaded_by_material() {
    use avn_env::sensors::{DepthConfig, material_colour};
    let scene = Scene::from_plan("rgb", two_rooms(), Preset::MpLike).unwrap();
    let cam = DepthConfig {
        size: 32,
        ..DepthConfig::default()
    }
    .build()
    .unwrap();
    let n = scene.graph().node_at(Vec3::new(0.5, 1.5, 0.0)).unwrap();
    // Facing east at y = 1.5 (no door in that row): the plaster wall at x = 3, a wall facing x.
    let img = cam.render_rgb(&scene, n, Heading::East).unwrap();
    assert_eq!(img.len(), 32 * 32 * 3);
    let px = |row: usize, col: usize| {
        [
            img[(row * 32 + col) * 3],
            img[(row * 32 + col) * 3 + 1],
            img[(row * 32 + col) * 3 + 2],
        ]
    };
    let shade = |c: [u8; 3], k: f64| c.map(|v| (f64::from(v) * k) as u8);
    assert_eq!(px(16, 16), shade(material_colour("plaster"), 0.85));
    assert_eq!(px(31, 16), shade(material_colour("wood_floor"), 0.9));
    assert_eq!(
        px(0, 16),
        material_colour("plaster"),
        "the ceiling, unshaded"
    );
}
