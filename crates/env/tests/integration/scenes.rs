//! The scene generator and scene sets.

use std::collections::HashSet;

use avn_env::{Error, Preset, Scene, SceneSet};

#[test]
fn every_scene_of_every_set_is_connected_and_large_enough() {
    for preset in [Preset::MpLike, Preset::ReplicaLike, Preset::Compact] {
        let min_nodes = match preset {
            Preset::MpLike => 30,
            Preset::ReplicaLike => 20,
            _ => 12,
        };
        for set in [SceneSet::Train, SceneSet::Val, SceneSet::Test] {
            for scene in set.scenes(preset).unwrap() {
                let g = scene.graph();
                assert!(g.len() >= min_nodes, "{}: {} nodes", scene.id(), g.len());
                // Connected: every node reachable from the first.
                let hops = g.hops_from(g.handles().next().unwrap());
                assert!(
                    hops.iter().all(|&h| h != u32::MAX),
                    "{} is not connected",
                    scene.id()
                );
                // Every room is reachable (the doors connect the home).
                let rooms: HashSet<usize> = g.handles().map(|n| g.node(n).room).collect();
                assert_eq!(
                    rooms.len(),
                    scene.plan().unwrap().rooms.len(),
                    "{}: rooms without nodes",
                    scene.id()
                );
                assert!((2..=8).contains(&scene.plan().unwrap().rooms.len()));
            }
        }
    }
}

#[test]
fn same_seed_same_scene_and_sets_are_disjoint() {
    let a = Scene::generate(5, Preset::MpLike).unwrap();
    let b = Scene::generate(5, Preset::MpLike).unwrap();
    assert_eq!(a.plan().unwrap(), b.plan().unwrap());
    assert_ne!(a.plan(), Scene::generate(6, Preset::MpLike).unwrap().plan());
    let (tr, va, te) = (
        SceneSet::Train.seeds(),
        SceneSet::Val.seeds(),
        SceneSet::Test.seeds(),
    );
    assert!(tr.end <= va.start && va.end <= te.start);
    assert!((tr.end - tr.start) >= 60 && va.end - va.start == 10 && te.end - te.start == 20);
}

#[test]
fn scenes_round_trip_through_json_and_bad_files_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    let scene = Scene::generate(3, Preset::ReplicaLike).unwrap();
    let path = dir.path().join("scene.json");
    scene.save(&path).unwrap();
    let back = Scene::load(&path).unwrap();
    assert_eq!(
        (back.id(), back.plan(), back.graph().len()),
        (scene.id(), scene.plan(), scene.graph().len())
    );
    std::fs::write(&path, "{ not json").unwrap();
    let e = Scene::load(&path).unwrap_err();
    assert!(
        matches!(e, Error::SceneFile { .. }) && e.to_string().contains("scene.json"),
        "{e}"
    );
    let e = Scene::load(dir.path().join("missing.json")).unwrap_err();
    assert!(matches!(e, Error::Io { .. }) && e.to_string().contains("missing.json"));
}

#[test]
fn sound_sets_by_name() {
    use avn_core::SampleRate;
    let rate = SampleRate(16_000);
    assert_eq!(
        avn_env::sound_set_by_name("heard", rate).unwrap().names(),
        ["telephone"]
    );
    assert_eq!(avn_env::sound_set_by_name("test", rate).unwrap().len(), 18);
    let e = avn_env::sound_set_by_name("loud", rate)
        .unwrap_err()
        .to_string();
    assert!(e.contains("loud"), "{e}");
    let dir = tempfile::tempdir().unwrap();
    let clip = avn_core::AudioBuffer::mono(SampleRate(44_100), vec![0.1; 44_100]).unwrap();
    avn_acoustics::write_wav(dir.path().join("hum.wav"), &clip).unwrap();
    let set = avn_env::sound_set_by_name(&format!("dir:{}", dir.path().display()), rate).unwrap();
    assert_eq!(
        (set.names(), set.n_samples()),
        (&["hum".to_owned()][..], 16_000)
    );
}
