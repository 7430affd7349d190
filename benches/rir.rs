//! Rendering a binaural RIR at 16 kHz for a 4-room home: image order 6 in the receiver's room
//! plus the diffuse tail, full length (until the tail is 60 dB down).
//!
//! `taskset -c 0 cargo bench --bench rir` for the single-core figure.

use avn_acoustics::RirConfig;
use avn_core::geometry::{Door, Room};
use avn_core::{FloorPlan, Vec3};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

/// Four rooms in a 2 × 2 grid (a living room, a kitchen, a bedroom, a bathroom) with a door in
/// each shared wall.
fn home() -> FloorPlan {
    let room = |name: &str, min: [f64; 2], max: [f64; 2], floor: &str, wall: &str| Room {
        name: name.into(),
        min,
        max,
        height_m: 2.7,
        wall: wall.into(),
        floor: floor.into(),
        ceiling: "plaster".into(),
    };
    FloorPlan {
        rooms: vec![
            room("living", [0.0, 0.0], [6.0, 5.0], "carpet", "gypsum_board"),
            room("kitchen", [6.0, 0.0], [10.0, 5.0], "tile", "plaster"),
            room(
                "bedroom",
                [0.0, 5.0],
                [6.0, 9.0],
                "wood_floor",
                "gypsum_board",
            ),
            room("bath", [6.0, 5.0], [10.0, 9.0], "tile", "tile"),
        ],
        doors: vec![
            Door {
                rooms: [0, 1],
                center: [6.0, 2.5],
                width_m: 0.9,
                height_m: 2.1,
            },
            Door {
                rooms: [0, 2],
                center: [3.0, 5.0],
                width_m: 0.9,
                height_m: 2.1,
            },
            Door {
                rooms: [1, 3],
                center: [8.0, 5.0],
                width_m: 0.8,
                height_m: 2.1,
            },
        ],
        furniture: vec![],
        materials: Default::default(),
        wall_type: "stud".into(),
    }
}

fn bench(c: &mut Criterion) {
    let plan = home();
    let mut renderer = RirConfig::default()
        .build()
        .expect("default settings are valid");
    let receiver = Vec3::new(2.0, 2.0, 1.5);
    let len = renderer
        .render(&plan, Vec3::new(4.5, 3.5, 1.5), receiver, 90.0)
        .expect("valid positions")
        .duration_s();
    eprintln!("response length {len:.3} s");
    let mut group = c.benchmark_group("rir_16k_binaural_home");
    group.bench_function("same_room_order6_tail", |b| {
        b.iter(|| {
            black_box(
                renderer
                    .render(&plan, Vec3::new(4.5, 3.5, 1.5), receiver, 90.0)
                    .expect("valid"),
            )
        })
    });
    group.bench_function("next_room_through_door", |b| {
        b.iter(|| {
            black_box(
                renderer
                    .render(&plan, Vec3::new(8.0, 2.0, 1.5), receiver, 90.0)
                    .expect("valid"),
            )
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
