//! The SoundSpaces readers on `../shared/testdata/soundspaces/` (written by networkx, scipy and
//! gzip, the way the real data is), and their errors on damaged copies of it.

use std::io::Write;
use std::path::{Path, PathBuf};

use avn_acoustics::{ChannelRule, ResamplerConfig, read_wav, resample_with};
use avn_core::Vec3;
use avn_core::testing::testdata;
use avn_env::agents::{OracleAgent, evaluate};
use avn_env::sensors::{Listening, RirSource};
use avn_env::soundspaces::{
    Dataset, DatasetSummary, EdgeSource, Layout, LoadOptions, RirCheck, SoundSpacesData,
    load_scene, read_graph_pickle, read_points,
};
use avn_env::{AudioGoalConfig, AudioGoalEnv, Environment, Heading, NodeHandle};

const SCENE: &str = "fixtureScene";
const SPLIT: &str = "test_fixture";

fn fixture() -> Option<Layout> {
    let root = testdata("soundspaces")?;
    Some(Layout::new(root, Dataset::Mp3d).unwrap())
}

/// The node with SoundSpaces id `id`.
fn by_id(g: &avn_env::NavGraph, id: u32) -> NodeHandle {
    g.handles().find(|&n| g.node(n).id == id).unwrap()
}

#[test]
fn points_and_graph_decode_to_the_fixture_grid() {
    let Some(layout) = fixture() else { return };
    let dir = layout.metadata_dir(SCENE);
    let points = read_points(&dir.join("points.txt")).unwrap();
    assert_eq!(points.len(), 11);
    assert_eq!(points[10], (10, [3.0, 2.0, 1.55]));
    let pickled = read_graph_pickle(&dir.join("graph.pkl")).unwrap();
    assert_eq!(pickled.nodes.len(), 11);
    assert_eq!(pickled.nodes[10], (10, Some([3.0, 0.05, -2.0])));
    // The 3×4 grid without the point (2, 1): 13 edges.
    assert_eq!(pickled.edges.len(), 13);
    assert!(pickled.edges.contains(&(0, 1)) && pickled.edges.contains(&(6, 10)));
    assert!(!pickled.edges.contains(&(0, 5)));

    let s = load_scene(&layout, SCENE, EdgeSource::Pickle).unwrap();
    let g = s.scene.graph();
    assert!(s.scene.plan().is_none());
    assert_eq!(
        (g.len(), g.n_edges(), s.edges.used, s.edges.off_axis),
        (11, 13, 13, 0)
    );
    // Habitat (x, y, z) = (3, 0.05, −2) is the plan point (3, 2, 0.05): x east, y north, z up.
    let n10 = by_id(g, 10);
    let p = g.node(n10).position;
    assert!((p - Vec3::new(3.0, 2.0, 0.05)).norm() < 1e-12, "{p:?}");
    // Moves follow the edges' directions: from node 0 at the origin, east to 1 and north to 4.
    let n0 = by_id(g, 0);
    assert_eq!(g.neighbour(n0, Heading::East), Some(by_id(g, 1)));
    assert_eq!(g.neighbour(n0, Heading::North), Some(by_id(g, 4)));
    assert_eq!(g.neighbour(n0, Heading::South), None);
    assert_eq!(g.neighbour(n10, Heading::West), Some(by_id(g, 9)));
    assert_eq!(g.neighbour(n10, Heading::South), Some(by_id(g, 6)));

    // Rebuilt from points alone (asked for), the same 13 edges come back on this clean grid.
    let rebuilt = load_scene(&layout, SCENE, EdgeSource::RebuildFromPoints).unwrap();
    assert_eq!(rebuilt.scene.graph().n_edges(), 13);
}

#[test]
fn episodes_match_nodes_headings_and_their_geodesics() {
    let Some(layout) = fixture() else { return };
    let data = SoundSpacesData::load(&layout, SPLIT, &LoadOptions::default()).unwrap();
    assert_eq!(data.episodes.len(), 3);
    assert_eq!(data.scenes.len(), 1);
    assert_eq!(data.computed_num_action, 3);
    assert_eq!(data.sounds.names(), ["telephone"]);
    assert_eq!(data.sounds.n_samples(), 16_000);
    let g = data.scenes[0].scene.graph();
    let id = |n: NodeHandle| g.node(n).id;
    let got: Vec<_> = data
        .episodes
        .iter()
        .map(|e| (e.episode_id.as_str(), id(e.start), e.heading, id(e.goal)))
        .collect();
    // Rotations: identity faces north; a 90° yaw (counter-clockwise) faces west; 180° south.
    assert_eq!(
        got,
        [
            ("0", 10, Heading::North, 0),
            ("1", 7, Heading::West, 0),
            ("2", 3, Heading::South, 0),
        ]
    );
    for e in &data.episodes {
        let hops = g.hops_from(e.start)[e.goal.index()];
        assert_eq!(
            f64::from(hops) * g.grid_m(),
            e.geodesic_m,
            "episode {}",
            e.episode_id
        );
    }
    // num_action was null: computed by BFS over (node, heading), counted by hand here.
    // 0: left, 3 west, left, 2 south, stop = 8; 1: left, 2 south, stop = 4; 2: right, 3 west,
    // stop = 5.
    let n: Vec<u32> = data.episodes.iter().map(|e| e.num_action).collect();
    assert_eq!(n, [8, 4, 5]);
}

#[test]
fn rirs_are_read_for_every_azimuth_folder() {
    let Some(layout) = fixture() else { return };
    let data = SoundSpacesData::load(&layout, SPLIT, &LoadOptions::default()).unwrap();
    let scene = &data.scenes[0].scene;
    let g = scene.graph();
    let (src, rcv) = (by_id(g, 0), by_id(g, 10));
    let mut seen = Vec::new();
    for h in Heading::ALL {
        let rir = data.rirs.rir(scene, Listening::new(src, rcv, h)).unwrap();
        let path = layout.rir_path(SCENE, h.degrees() as u32, 10, 0);
        let file = read_wav(&path, ChannelRule::Stereo).unwrap();
        assert_eq!(rir.channels(), file.channels(), "{}", path.display());
        assert_eq!(rir.sample_rate(), Dataset::Mp3d.sample_rate());
        assert!(rir.peak() > 0.0);
        seen.push(rir.channels().to_vec());
    }
    // Each folder holds a different response (the head turns).
    for a in 0..4 {
        for b in a + 1..4 {
            assert_ne!(seen[a], seen[b], "azimuths {a} and {b}");
        }
    }
    assert!(data.rirs.unreadable().is_empty());
}

#[test]
fn spectrogram_at_episode_0_matches_soundspaces() {
    let Some(layout) = fixture() else { return };
    let expected_path = layout.root().join("expected_observation.json");
    let expected: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&expected_path).unwrap()).unwrap();
    let data = SoundSpacesData::load(&layout, SPLIT, &LoadOptions::default()).unwrap();
    let (scene, episodes) = data.episodes_by_scene().remove(0);
    let mut env = AudioGoalEnv::new(
        scene,
        data.sounds.clone(),
        data.rirs.clone(),
        AudioGoalConfig::default(),
        8 << 20,
        0,
    )
    .unwrap();
    let obs = env.reset(&episodes[0]).unwrap();
    assert_eq!(expected["receiver_node"], 10);
    assert_eq!(expected["azimuth_folder"], 0);
    let want = &expected["spectrogram_reflect"];
    let [c, f, t] = obs.spectrogram.shape();
    assert_eq!([c, f, t], [2, 65, 26]);
    let mut worst = 0.0_f32;
    for ch in 0..c {
        for fi in 0..f {
            for ti in 0..t {
                let w = want[ch][fi][ti].as_f64().unwrap() as f32;
                worst = worst.max((obs.spectrogram.at(ch, fi, ti) - w).abs());
            }
        }
    }
    // The difference is the resampler (ours: 256-tap sinc, cut-off 0.95; SoundSpaces here:
    // soxr_hq): about 6e-4 expected, 2e-3 allowed.
    eprintln!("largest difference from expected_observation.json: {worst:.2e}");
    assert!(worst < 2e-3, "largest difference {worst}");

    // The check can fail: the same sound through a resampler cut off at 0.90 of Nyquist misses.
    let clip = read_wav(layout.sounds_dir().join("telephone.wav"), ChannelRule::Any).unwrap();
    let narrow = ResamplerConfig {
        f_cutoff: 0.90,
        ..ResamplerConfig::default()
    };
    let mut signal = resample_with(&clip, Dataset::Mp3d.sample_rate(), &narrow)
        .unwrap()
        .into_channels()
        .swap_remove(0);
    signal.resize(16_000, 0.0);
    let spec = env.render_key(&obs.audio_key, &signal).unwrap();
    let mut narrow_worst = 0.0_f32;
    for ch in 0..c {
        for fi in 0..f {
            for ti in 0..t {
                let w = want[ch][fi][ti].as_f64().unwrap() as f32;
                narrow_worst = narrow_worst.max((spec.at(ch, fi, ti) - w).abs());
            }
        }
    }
    eprintln!("with a 0.90 cut-off: {narrow_worst:.2e}");
    assert!(narrow_worst > 2e-3, "a 0.90 cut-off gave {narrow_worst}");
}

#[test]
fn the_oracle_succeeds_on_every_fixture_episode() {
    let Some(layout) = fixture() else { return };
    let data = SoundSpacesData::load(&layout, SPLIT, &LoadOptions::default()).unwrap();
    let scenes: Vec<_> = data.scenes.iter().map(|s| (*s.scene).clone()).collect();
    let m = evaluate(
        &scenes,
        &data.episodes,
        &mut OracleAgent::default(),
        AudioGoalConfig::default(),
    )
    .unwrap();
    assert_eq!(m.len(), 3);
    for (e, m) in data.episodes.iter().zip(&m) {
        assert_eq!(m.success, 1.0, "episode {}", e.episode_id);
        assert_eq!(m.spl, 1.0, "episode {}", e.episode_id);
        assert_eq!(m.sna, 1.0, "episode {}", e.episode_id);
    }
}

#[test]
fn dataset_summary_of_the_fixture() {
    let Some(layout) = fixture() else { return };
    let mut lines = Vec::new();
    let s = DatasetSummary::scan(&layout, RirCheck::Decode, |l| lines.push(l.to_owned())).unwrap();
    assert_eq!(
        lines,
        [
            "scene fixtureScene",
            "split test_fixture",
            "split test_fixture: scene fixtureScene goal 1/1"
        ]
    );
    assert_eq!(s.scenes.len(), 1);
    assert_eq!(
        (s.scenes[0].nodes, s.scenes[0].edges, s.scenes[0].components),
        (11, 13, 1)
    );
    let sp = &s.splits[0];
    assert_eq!((sp.episodes, sp.scenes, sp.sounds), (3, 1, 1));
    assert_eq!((sp.geodesic_mismatches, sp.computed_num_action), (0, 3));
    // Every episode's goal is node 0: 11 receivers × 4 azimuths, all present.
    assert_eq!(
        (sp.rirs_needed, sp.rirs_missing, sp.rirs_unreadable),
        (44, 0, 0)
    );
    assert!(s.is_clean());
}

// ---- damaged copies -------------------------------------------------------------------------

/// A writable copy of the fixture.
fn copy() -> Option<(tempfile::TempDir, Layout)> {
    let root = testdata("soundspaces")?;
    let dir = tempfile::tempdir().unwrap();
    copy_dir(&root, dir.path());
    let layout = Layout::new(dir.path(), Dataset::Mp3d).unwrap();
    Some((dir, layout))
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let target = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &target);
        } else {
            std::fs::copy(e.path(), &target).unwrap();
            // The shared files are read-only; the copies must be writable.
            let mut perm = std::fs::metadata(&target).unwrap().permissions();
            #[allow(clippy::permissions_set_readonly_false)]
            perm.set_readonly(false);
            std::fs::set_permissions(&target, perm).unwrap();
        }
    }
}

fn load_err(layout: &Layout) -> String {
    SoundSpacesData::load(layout, SPLIT, &LoadOptions::default())
        .unwrap_err()
        .to_string()
}

fn write_gz(path: &PathBuf, text: &str) {
    let f = std::fs::File::create(path).unwrap();
    let mut gz = flate2::write::GzEncoder::new(f, flate2::Compression::default());
    gz.write_all(text.as_bytes()).unwrap();
    gz.finish().unwrap();
}

#[test]
fn a_truncated_graph_pickle_is_an_error_naming_it() {
    let Some((_dir, layout)) = copy() else { return };
    let path = layout.metadata_dir(SCENE).join("graph.pkl");
    let bytes = std::fs::read(&path).unwrap();
    std::fs::write(&path, &bytes[..bytes.len() / 2]).unwrap();
    let e = load_err(&layout);
    assert!(e.contains("graph.pkl") && e.contains("pickle"), "{e}");
}

#[test]
fn deeply_nested_or_exploding_graph_pickles_are_errors_not_crashes() {
    let Some((_dir, layout)) = copy() else { return };
    let path = layout.metadata_dir(SCENE).join("graph.pkl");
    let real = std::fs::read(&path).unwrap();
    let shape = avn_env::soundspaces::scan_pickle(&real).unwrap();
    assert!(
        shape.depth <= 8,
        "the networkx graph nests {} deep",
        shape.depth
    );
    assert!(
        shape.copied < 1000,
        "decoding the networkx graph copies {} values",
        shape.copied
    );
    // 20 000 nested lists (40 KB): serde-pickle's recursive decoding overflows the stack.
    let mut nested = vec![0x80, 2];
    nested.extend(std::iter::repeat_n(b'(', 20_000));
    nested.extend(std::iter::repeat_n(b'l', 20_000));
    nested.push(b'.');
    std::fs::write(&path, &nested).unwrap();
    let e = load_err(&layout);
    assert!(e.contains("graph.pkl") && e.contains("20000 deep"), "{e}");
    // 364 bytes whose memo references double at each of 40 levels: 2^41 − 1 values decoded.
    let mut bomb = vec![b']', b'q', 0];
    for i in 0..40_u8 {
        bomb.extend([b'0', b'(', b'h', i, b'h', i, b'l', b'q', i + 1]);
    }
    bomb.push(b'.');
    std::fs::write(&path, &bomb).unwrap();
    let e = load_err(&layout);
    assert!(
        e.contains("graph.pkl") && e.contains("2199023255551 values"),
        "{e}"
    );
}

#[test]
fn a_bad_points_row_is_an_error_naming_file_and_line() {
    let Some((_dir, layout)) = copy() else { return };
    let path = layout.metadata_dir(SCENE).join("points.txt");
    let mut text = std::fs::read_to_string(&path).unwrap();
    text = text.replacen("2\t2.000000\t0.000000", "2\t2.0x0000\t0.000000", 1);
    std::fs::write(&path, text).unwrap();
    let e = load_err(&layout);
    assert!(
        e.contains("points.txt") && e.contains("line 3") && e.contains("2.0x0000"),
        "{e}"
    );
    // A short row too.
    std::fs::write(&path, "0\t0.0\t0.0\n").unwrap();
    let e = load_err(&layout);
    assert!(
        e.contains("line 1") && e.contains("expected 4 fields"),
        "{e}"
    );
}

#[test]
fn an_episode_off_the_graph_is_an_error_naming_the_file() {
    let Some((_dir, layout)) = copy() else { return };
    let path = layout.content_dir(SPLIT).join("fixtureScene.json.gz");
    let text = r#"{"episodes": [{"episode_id": "7", "scene_id": "fixtureScene/fixtureScene.glb",
        "start_position": [2.0, 0.05, -1.0], "start_rotation": [0.0, 0.0, 0.0, 1.0],
        "info": {"geodesic_distance": 3.0, "num_action": null, "sound": "telephone"},
        "goals": [{"position": [0.0, 0.05, -0.0], "radius": 1e-05}]}]}"#;
    write_gz(&path, text);
    let e = load_err(&layout);
    assert!(
        e.contains("fixtureScene.json.gz") && e.contains("\"7\"") && e.contains("misalignment"),
        "{e}"
    );
}

#[test]
fn a_missing_rir_is_an_error_and_an_unreadable_one_is_silence_counted() {
    let Some((_dir, layout)) = copy() else { return };
    let data = SoundSpacesData::load(&layout, SPLIT, &LoadOptions::default()).unwrap();
    let scene = &data.scenes[0].scene;
    let g = scene.graph();
    let (src, rcv) = (by_id(g, 0), by_id(g, 10));
    let missing = layout.rir_path(SCENE, 90, 10, 0);
    std::fs::remove_file(&missing).unwrap();
    let e = data
        .rirs
        .rir(scene, Listening::new(src, rcv, Heading::East))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains(&missing.display().to_string()) && e.contains("missing"),
        "{e}"
    );

    let broken = layout.rir_path(SCENE, 180, 10, 0);
    std::fs::write(&broken, b"RIFF not really").unwrap();
    let rir = data
        .rirs
        .rir(scene, Listening::new(src, rcv, Heading::South))
        .unwrap();
    assert_eq!(
        (rir.n_channels(), rir.n_frames(), rir.peak()),
        (2, 16_000, 0.0)
    );
    assert_eq!(data.rirs.unreadable(), std::slice::from_ref(&broken));

    // The summary reports the missing file, and the undecodable one unless it only checks
    // that files exist.
    let s = DatasetSummary::scan(&layout, RirCheck::Exists, |_| {}).unwrap();
    assert_eq!(s.splits[0].rirs_missing, 1);
    assert_eq!(s.splits[0].missing_examples, std::slice::from_ref(&missing));
    assert_eq!(s.splits[0].rirs_unreadable, 0);
    assert!(!s.is_clean());
    let s = DatasetSummary::scan(&layout, RirCheck::Decode, |_| {}).unwrap();
    assert_eq!(s.splits[0].missing_examples, [missing]);
    assert_eq!(s.splits[0].rirs_unreadable, 1);
    assert_eq!(s.splits[0].unreadable_examples[0].0, broken);
}

#[test]
fn dataset_check_decodes_every_rir_it_needs() {
    let Some((_dir, layout)) = copy() else { return };
    let write = |path: &Path, channels: usize, samples: &[f32]| {
        let audio = avn_core::AudioBuffer::new(
            avn_core::SampleRate(16_000),
            vec![samples.to_vec(); channels],
        )
        .unwrap();
        avn_acoustics::write_wav(path, &audio).unwrap();
    };
    let mono = layout.rir_path(SCENE, 0, 1, 0);
    write(&mono, 1, &[0.5; 100]);
    let three = layout.rir_path(SCENE, 90, 2, 0);
    write(&three, 3, &[0.5; 33]);
    let nan = layout.rir_path(SCENE, 180, 3, 0);
    write(&nan, 2, &[0.5, f32::NAN, 0.1, 0.2]);
    let truncated = layout.rir_path(SCENE, 270, 4, 0);
    let bytes = std::fs::read(&truncated).unwrap();
    std::fs::write(&truncated, &bytes[..bytes.len() / 2 + 1]).unwrap();
    let s = DatasetSummary::scan(&layout, RirCheck::Decode, |_| {}).unwrap();
    let sp = &s.splits[0];
    assert_eq!(
        (sp.rirs_missing, sp.rirs_unreadable),
        (0, 4),
        "{:?}",
        sp.unreadable_examples
    );
    let mut bad: Vec<_> = sp
        .unreadable_examples
        .iter()
        .map(|(p, _)| p.clone())
        .collect();
    bad.sort();
    let mut want = vec![mono, three, nan, truncated];
    want.sort();
    assert_eq!(bad, want);
    assert!(
        sp.unreadable_examples
            .iter()
            .any(|(_, why)| why.contains("NaN") || why.contains("finite")),
        "{:?}",
        sp.unreadable_examples
    );
    assert!(!s.is_clean());
}

#[test]
fn edges_off_the_grid_headings_are_left_out_and_counted() {
    use avn_env::NavGraph;
    let at = |x: f64, y: f64| Vec3::new(x, y, 0.0);
    let nodes = [
        (4, at(0.0, 0.0)),
        (9, at(1.0, 0.0)),
        (2, at(1.0, 1.0)),
        (7, at(1.004, 0.0)),
    ];
    // 4–9 east; 4–2 diagonal (off axis); 4–7 east again (a second edge that way); 9–2 north.
    let (g, report) =
        NavGraph::from_edges("hand", 1.0, &nodes, &[(4, 9), (4, 2), (4, 7), (9, 2)]).unwrap();
    assert_eq!(
        (report.used, report.off_axis, report.duplicate_heading),
        (2, 1, 1)
    );
    assert_eq!(g.n_edges(), 2);
    let h = |id: u32| g.handles().find(|&n| g.node(n).id == id).unwrap();
    assert_eq!(g.neighbour(h(4), Heading::East), Some(h(9)));
    assert_eq!(g.neighbour(h(9), Heading::West), Some(h(4)));
    assert_eq!(g.neighbour(h(9), Heading::North), Some(h(2)));
    // Node 7 is not reachable; hops say so rather than pretending.
    assert_eq!(g.hops_from(h(4))[h(7).index()], u32::MAX);
    assert_eq!(g.node_at(at(1.3, 0.2)), Some(h(9)));
    // Bad input names the offending id.
    let e = NavGraph::from_edges("hand", 1.0, &nodes, &[(4, 5)])
        .unwrap_err()
        .to_string();
    assert!(e.contains('5'), "{e}");
    let e = NavGraph::from_edges("hand", 1.0, &[(1, at(0.0, 0.0)), (1, at(1.0, 0.0))], &[])
        .unwrap_err()
        .to_string();
    assert!(e.contains("appears twice"), "{e}");
}

#[test]
fn position_keys_round_to_two_decimals_and_ignore_the_sign_of_zero() {
    use avn_env::soundspaces::{habitat_to_plan, plan_to_habitat, position_key};
    assert_eq!(position_key([3.0, 0.05, -2.0]), "3.00_0.05_-2.00");
    assert_eq!(
        position_key([0.0, 0.05, -0.0]),
        position_key([0.0, 0.049, 0.001])
    );
    assert_eq!(position_key([-0.001, 0.0, 0.0]), "0.00_0.00_0.00");
    let p = [1.25, -0.5, 3.75];
    assert_eq!(plan_to_habitat(habitat_to_plan(p)), p);
}

#[test]
fn a_rotation_off_the_four_headings_is_an_error() {
    let Some((_dir, layout)) = copy() else { return };
    let path = layout.content_dir(SPLIT).join("fixtureScene.json.gz");
    // 45° about +y.
    let text = r#"{"episodes": [{"episode_id": "0", "scene_id": "fixtureScene/fixtureScene.glb",
        "start_position": [3.0, 0.05, -2.0], "start_rotation": [0.0, 0.3826834, 0.0, 0.9238795],
        "info": {"geodesic_distance": 5.0, "num_action": null, "sound": "telephone"},
        "goals": [{"position": [0.0, 0.05, -0.0], "radius": 1e-05}]}]}"#;
    write_gz(&path, text);
    let e = load_err(&layout);
    assert!(
        e.contains("start_rotation") && e.contains("not a multiple of 90"),
        "{e}"
    );
}

#[test]
fn a_negative_geodesic_distance_is_an_error_naming_the_file() {
    for bad in ["-3.0", "-0.5"] {
        let Some((_dir, layout)) = copy() else { return };
        let path = layout.content_dir(SPLIT).join("fixtureScene.json.gz");
        let text =
            r#"{"episodes": [{"episode_id": "8", "scene_id": "fixtureScene/fixtureScene.glb",
            "start_position": [0.0, 0.05, 0.0], "start_rotation": [0.0, 0.0, 0.0, 1.0],
            "info": {"geodesic_distance": BAD, "num_action": null, "sound": "telephone"},
            "goals": [{"position": [0.0, 0.05, 0.0], "radius": 1e-05}]}]}"#
                .replace("BAD", bad);
        write_gz(&path, &text);
        let e = load_err(&layout);
        assert!(
            e.contains("fixtureScene.json.gz") && e.contains("geodesic_distance"),
            "{bad}: {e}"
        );
    }
}

#[test]
fn an_episode_file_inflating_past_the_limit_is_an_error_not_an_allocation() {
    let Some((_dir, layout)) = copy() else { return };
    let path = layout.content_dir(SPLIT).join("fixtureScene.json.gz");
    // 129 MiB of spaces compress to about 130 KiB.
    let f = std::fs::File::create(&path).unwrap();
    let mut gz = flate2::write::GzEncoder::new(f, flate2::Compression::fast());
    let chunk = vec![b' '; 1 << 20];
    for _ in 0..129 {
        gz.write_all(&chunk).unwrap();
    }
    gz.finish().unwrap();
    let e = load_err(&layout);
    assert!(
        e.contains("fixtureScene.json.gz") && e.contains("inflates to more than 128 MiB"),
        "{e}"
    );
}

/// A sound outside the dataset (absolute, `..`, a folder) and `num_action = 0` are errors naming
/// the episode file (issue 35, findings 5 and 10), before any file is read.
#[test]
fn an_episode_sound_outside_the_dataset_and_a_zero_action_count_are_errors() {
    for (info, key) in [
        (
            r#""num_action": null, "sound": "/etc/hostname""#,
            "info.sound",
        ),
        (
            r#""num_action": null, "sound": "../../../etc/hostname""#,
            "info.sound",
        ),
        (
            r#""num_action": null, "sound": "speech/telephone""#,
            "info.sound",
        ),
        (r#""num_action": null, "sound": "..""#, "info.sound"),
        (r#""num_action": 0, "sound": "telephone""#, "num_action"),
    ] {
        let Some((_dir, layout)) = copy() else { return };
        let path = layout.content_dir(SPLIT).join("fixtureScene.json.gz");
        let text =
            r#"{"episodes": [{"episode_id": "8", "scene_id": "fixtureScene/fixtureScene.glb",
            "start_position": [3.0, 0.05, -2.0], "start_rotation": [0.0, 0.0, 0.0, 1.0],
            "info": {"geodesic_distance": 5.0, INFO},
            "goals": [{"position": [0.0, 0.05, -0.0], "radius": 1e-05}]}]}"#
                .replace("INFO", info);
        write_gz(&path, &text);
        let e = load_err(&layout);
        assert!(
            e.contains("fixtureScene.json.gz") && e.contains(key) && e.contains("\"8\""),
            "{info}: {e}"
        );
    }
}

/// A split folder without its split file is reported with an error (the scan is not clean)
/// instead of being skipped as "0 splits" (issue 35, finding 10).
#[test]
fn a_split_folder_without_its_split_file_is_reported() {
    let Some((_dir, layout)) = copy() else { return };
    let split = layout.splits_dir().join("half_copied");
    std::fs::create_dir_all(split.join("content")).unwrap();
    let s = avn_env::soundspaces::DatasetSummary::scan(
        &layout,
        avn_env::soundspaces::RirCheck::Exists,
        |_| {},
    )
    .unwrap();
    let bad = s.splits.iter().find(|x| x.split == "half_copied").unwrap();
    let e = bad.error.as_deref().unwrap();
    assert!(
        e.contains("half_copied.json.gz") && e.contains("missing"),
        "{e}"
    );
    assert!(!s.is_clean());
}
