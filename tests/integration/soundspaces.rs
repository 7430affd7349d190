//! The command-line tool on real-data layout: `avn dataset check`, `avn eval --data`, and a
//! blind agent trained and tested on `../shared/testdata/soundspaces/`.

use avn_core::testing::testdata;

use crate::train::{avn, ok, train_run};

fn root() -> Option<String> {
    Some(testdata("soundspaces")?.to_str().unwrap().to_owned())
}

fn json(out: &str) -> serde_json::Value {
    serde_json::from_str(out.trim()).unwrap()
}

#[test]
fn dataset_check_summarises_the_fixture() {
    let Some(root) = root() else { return };
    let v = json(&ok(&avn(&[
        "dataset",
        "check",
        &root,
        "--dataset",
        "mp3d",
        "--json",
    ])));
    assert_eq!(v["dataset"], "mp3d");
    assert_eq!(v["scenes"][0]["name"], "fixtureScene");
    assert_eq!(v["scenes"][0]["nodes"], 11);
    assert_eq!(v["splits"][0]["split"], "test_fixture");
    assert_eq!(v["splits"][0]["episodes"], 3);
    assert_eq!(v["splits"][0]["rirs_missing"], 0);
    let table = ok(&avn(&["dataset", "check", &root]));
    assert!(
        table.contains("fixtureScene") && table.contains("0 / 44"),
        "{table}"
    );
}

#[test]
fn eval_on_soundspaces_data_runs_the_agents_without_learning() {
    let Some(root) = root() else { return };
    let data = format!("soundspaces:{root}");
    let run = |agent: &str| {
        json(&ok(&avn(&[
            "eval",
            "--agent",
            agent,
            "--data",
            &data,
            "--dataset",
            "mp3d",
            "--split",
            "test_fixture",
            "--json",
        ])))
    };
    let oracle = run("oracle");
    assert_eq!(
        (oracle["episodes"].as_u64(), oracle["success"].as_f64()),
        (Some(3), Some(1.0))
    );
    assert_eq!(oracle["unreadable_rirs"], 0);
    for agent in ["random", "direction-follower"] {
        let v = run(agent);
        assert_eq!(v["episodes"], 3, "{agent}");
        assert!(v["success"].as_f64().unwrap() <= 1.0, "{agent}");
    }
    // --episodes takes the first ones of the split.
    let two = json(&ok(&avn(&[
        "eval",
        "--agent",
        "oracle",
        "--data",
        &data,
        "--split",
        "test_fixture",
        "--episodes",
        "2",
        "--json",
    ])));
    assert_eq!(two["episodes"], 2);
    // The oracle's path on episode 1, drawn over the graph (no floor plan to draw).
    let tmp = tempfile::tempdir().unwrap();
    let png = tmp.path().join("ep1.png");
    ok(&avn(&[
        "render-episode",
        "--data",
        &data,
        "--split",
        "test_fixture",
        "--episode",
        "1",
        "-o",
        png.to_str().unwrap(),
    ]));
    assert!(std::fs::metadata(&png).unwrap().len() > 1000);
    // A data argument without the prefix is refused with what to write.
    let bad = avn(&[
        "eval",
        "--agent",
        "oracle",
        "--data",
        &root,
        "--split",
        "test_fixture",
    ]);
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("soundspaces:ROOT"));
}

fn data_config(root: &str, visual: &str) -> String {
    format!(
        r#"
[world]
data = "soundspaces:{root}"
scenes = "test_fixture"
max_steps = 30

[model]
preset = "cpu"
visual = "{visual}"

[train]
n_envs = 1
num_steps = 8
num_updates = 2
seed = 3
checkpoint_interval = 1

[ppo]
epochs = 1
minibatches = 1

[eval]
interval = 1
val_scenes = "test_fixture"
val_episodes = 3
test_scenes = "test_fixture"
test_episodes = 3
"#
    )
}

#[test]
fn a_blind_agent_trains_and_tests_on_soundspaces_data() {
    let Some(root) = root() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let run = train_run(tmp.path(), "blind", &data_config(&root, "blind"));
    let test: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("test.json")).unwrap()).unwrap();
    assert_eq!(test["scenes"], "test_fixture");
    assert_eq!(test["sounds"], "episodes");
    assert_eq!(test["results"]["episodes"], 3);
    let ckpt = run.join("best.avnckpt");
    let v = json(&ok(&avn(&[
        "eval",
        "--checkpoint",
        ckpt.to_str().unwrap(),
        "--data",
        &format!("soundspaces:{root}"),
        "--split",
        "test_fixture",
        "--json",
    ])));
    assert_eq!(v["episodes"], 3);

    // A depth agent cannot run on data without meshes, and is told so before training starts.
    let depth = tmp.path().join("depth.toml");
    std::fs::write(&depth, data_config(&root, "depth")).unwrap();
    let out = avn(&[
        "train",
        "--config",
        depth.to_str().unwrap(),
        "--out",
        tmp.path().join("depth-run").to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("no floor plan") && err.contains("blind"),
        "{err}"
    );
}

#[test]
fn a_blind_av_wan_trains_on_soundspaces_data_with_an_acoustic_map_only() {
    let Some(root) = root() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let text = data_config(&root, "blind").replace("[model]\n", "[model]\nagent = \"av-wan\"\n");
    let run = train_run(tmp.path(), "wan", &text);
    let test: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("test.json")).unwrap()).unwrap();
    assert_eq!(test["results"]["episodes"], 3);
}
