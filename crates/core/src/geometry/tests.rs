//! Tests of floor plans.

use super::*;
use crate::Error;

fn room(name: &str, min: [f64; 2], max: [f64; 2]) -> Room {
    Room::new(name, min, max, 2.5)
}

fn two_rooms() -> FloorPlan {
    FloorPlan {
        rooms: vec![
            room("a", [0.0, 0.0], [4.0, 3.0]),
            room("b", [4.0, 0.0], [8.0, 3.0]),
        ],
        doors: vec![Door {
            rooms: [0, 1],
            center: [4.0, 1.5],
            width_m: 0.9,
            height_m: 2.0,
        }],
        furniture: vec![Furniture {
            room: 0,
            min: Vec3::new(0.5, 0.5, 0.0),
            max: Vec3::new(1.5, 1.0, 0.8),
        }],
        materials: Default::default(),
        wall_type: "stud".into(),
    }
}

#[test]
fn valid_plan_and_door_geometry() {
    let plan = two_rooms();
    plan.validate().unwrap();
    let g = plan.door_geometry(0).unwrap();
    assert_eq!((g.axis, g.at), (WallAxis::X, 4.0));
    assert!((g.span.0 - 1.05).abs() < 1e-12 && (g.span.1 - 1.95).abs() < 1e-12);
    // Straight through the opening: the crossing is on the segment.
    let e = g.shortest_crossing(Vec3::new(2.0, 1.5, 1.0), Vec3::new(6.0, 1.5, 1.0));
    assert!(e.distance(Vec3::new(4.0, 1.5, 1.0)) < 1e-6 && g.is_interior(e));
    // Around the edge: the source is behind the wall, off to the side.
    let (p, q) = (Vec3::new(2.0, 0.3, 1.0), Vec3::new(6.0, 2.8, 1.0));
    let e = g.shortest_crossing(p, q);
    assert!((e.x - 4.0).abs() < 1e-12);
    let best = p.distance(e) + e.distance(q);
    for k in 0..=90 {
        let u = 1.05 + 0.01 * k as f64;
        let alt = Vec3::new(4.0, u, 1.0);
        assert!(best <= p.distance(alt) + alt.distance(q) + 1e-6);
    }
}

#[test]
fn bad_plans_are_errors() {
    let mut p = two_rooms();
    p.rooms[1].min = [3.0, 0.0];
    assert!(matches!(
        p.validate(),
        Err(Error::OverlappingRooms { a: 0, b: 1 })
    ));
    let mut p = two_rooms();
    p.doors[0].center = [2.0, 1.5];
    let e = p.validate().unwrap_err();
    assert!(matches!(e, Error::InvalidDoor { idx: 0, .. }), "{e}");
    assert!(e.to_string().contains("not on a wall its two rooms share"));
    let mut p = two_rooms();
    p.rooms[0].max = [0.0, 3.0];
    assert!(matches!(
        p.validate(),
        Err(Error::InvalidRoom { idx: 0, .. })
    ));
    let mut p = two_rooms();
    p.rooms[0].height_m = f64::NAN;
    assert!(p.validate().is_err());
    let mut p = two_rooms();
    p.rooms[0].wall = "unobtainium".into();
    assert!(matches!(p.validate(), Err(Error::UnknownMaterial { .. })));
    let mut p = two_rooms();
    p.doors[0].width_m = 5.0;
    assert!(p.validate().unwrap_err().to_string().contains("wider"));
    assert!(FloorPlan::shoebox(Vec3::new(4.0, 3.0, 0.0), 0.2).is_err());
    assert!(FloorPlan::shoebox(Vec3::new(4.0, 3.0, 2.5), 1.0).is_err());
}

#[test]
fn positions_are_located_or_rejected() {
    let plan = two_rooms();
    assert_eq!(
        plan.locate("source", Vec3::new(1.0, 1.0, 1.5), 0.05)
            .unwrap(),
        0
    );
    assert_eq!(
        plan.locate("source", Vec3::new(6.0, 1.0, 1.5), 0.05)
            .unwrap(),
        1
    );
    assert!(matches!(
        plan.locate("source", Vec3::new(4.0, 1.0, 1.5), 0.05),
        Err(Error::PositionInWall { .. })
    ));
    assert!(matches!(
        plan.locate("source", Vec3::new(20.0, 1.0, 1.5), 0.05),
        Err(Error::PositionOutside { .. })
    ));
    let e = plan
        .locate("receiver", Vec3::new(f64::NAN, 1.0, 1.5), 0.05)
        .unwrap_err();
    assert!(e.to_string().starts_with("receiver position"), "{e}");
}

#[cfg(feature = "serde")]
#[test]
fn json_round_trip_validates() {
    let plan = two_rooms();
    let back = FloorPlan::from_json(&plan.to_json()).unwrap();
    assert_eq!(back, plan);
    let mut bad = two_rooms();
    bad.rooms[1].min = [3.0, 0.0];
    assert!(matches!(
        FloorPlan::from_json(&bad.to_json()),
        Err(Error::OverlappingRooms { .. })
    ));
    assert!(matches!(
        FloorPlan::from_json("{\"rooms\": 3}"),
        Err(Error::PlanJson { .. })
    ));
}
