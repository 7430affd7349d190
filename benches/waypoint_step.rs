//! AV-WaN's memory and waypoint layer on the embedded world (compact preset, cpu maps: 0.2 m
//! cells, 15-cell patch, 300² internal map, 100² crop), without the audio and camera costs the
//! `env_step` bench measures:
//!
//! - `ego_map_64px`: one 64 × 64 depth image to the egocentric patch;
//! - `map_update`: the patch into the allocentric map and the planner's grid;
//! - `crops`: the geometric (2 × 100²) and acoustic (20²) crops of one observation;
//! - `plan`: one breadth-first plan across a 60² grid (the planner's per-step cost);
//! - `waypoint_step`: a whole waypoint action (planner, primitive steps, maps) on warm caches.

use std::sync::Arc;

use avn_acoustics::RirConfig;
use avn_acoustics::sources::Catalog;
use avn_core::SampleRate;
use avn_env::mapping::{GeometricMap, MapConfig, MapPose, Planner, ego_map};
use avn_env::sensors::{DepthConfig, RenderedRirs, RirSource};
use avn_env::waypoint::{WaypointConfig, WaypointEnv};
use avn_env::{
    AudioGoalConfig, AudioGoalEnv, Environment, EpisodeSampling, Heading, Preset, Scene,
};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let maps = MapConfig::cpu();
    let camera = DepthConfig::small();
    let scene = Arc::new(Scene::generate(20_000, Preset::Compact).expect("a test scene"));
    let g = scene.graph();
    let node = g.handles().next().expect("a node");
    let depth = camera
        .build()
        .expect("camera")
        .render(&scene, node, Heading::East)
        .expect("depth");
    let (r0, c0) = maps.origin();
    let pose = MapPose {
        row: r0,
        col: c0,
        heading: Heading::East,
    };
    let mut group = c.benchmark_group("waypoint");
    group.bench_function("ego_map_64px", |b| {
        b.iter(|| black_box(ego_map(&depth, &camera, &maps)))
    });
    let ego = ego_map(&depth, &camera, &maps);
    let mut map = GeometricMap::for_config(&maps);
    let mut planner = Planner::new(&maps, 0);
    group.bench_function("map_update", |b| {
        b.iter(|| {
            let bbox = map.update(&ego, pose);
            planner.update(&map, bbox);
        })
    });
    group.bench_function("crops", |b| {
        b.iter(|| black_box(map.crop(pose, maps.crop_size)))
    });
    let here = planner.node_of(pose);
    let far = (here.0 - 20, here.1 + 25);
    group.bench_function("plan", |b| b.iter(|| black_box(planner.path(here, far))));

    let sounds = Catalog
        .sound_set(&["telephone"], SampleRate(16_000))
        .expect("catalog");
    let rirs: Arc<dyn RirSource> =
        Arc::new(RenderedRirs::new(RirConfig::default()).expect("defaults"));
    let episodes = EpisodeSampling::default()
        .sample(&scene, 8, &["telephone"], 1)
        .expect("episodes");
    let inner = AudioGoalEnv::new(
        scene.clone(),
        sounds,
        rirs,
        AudioGoalConfig {
            max_steps: u32::MAX,
            ..AudioGoalConfig::default()
        },
        512 << 20,
        0,
    )
    .expect("env")
    .with_depth(camera.build().expect("camera"));
    let mut env = WaypointEnv::new(
        inner,
        WaypointConfig {
            maps,
            max_primitive_steps: 10,
            camera,
            seed: 0,
        },
    )
    .expect("waypoint env");
    // Warm the caches: walk the episode's waypoints once, then repeat them.
    let actions = [42, 38, 22, 58, 40 - 9, 40 + 9];
    env.reset(&episodes[0]).expect("reset");
    for _ in 0..3 {
        for a in actions {
            env.step(&a).expect("step");
        }
    }
    let mut k = 0;
    group.bench_function("waypoint_step", |b| {
        b.iter(|| {
            k = (k + 1) % actions.len();
            black_box(env.step(&actions[k]).expect("step"))
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
