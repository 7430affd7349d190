//! AV-WaN end to end through the tool: a tiny run that resumes bit for bit, evaluates its
//! checkpoint by argmax, draws an episode, and trains with AFSO on.

use std::path::Path;

use super::train::{TINY, avn, copy_up_to_update_2, learning_lines, ok};

/// train.rs's tiny run as AV-WaN.
fn tiny_wan() -> String {
    TINY.replace("[model]\n", "[model]\nagent = \"av-wan\"\n")
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_owned()
}

#[test]
fn av_wan_trains_resumes_bit_for_bit_and_is_evaluated() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = write(tmp.path(), "wan.toml", &tiny_wan());
    let a = tmp.path().join("a");
    let out = ok(&avn(&[
        "train",
        "--config",
        &cfg,
        "--out",
        a.to_str().unwrap(),
    ]));
    assert!(out.contains("3 updates"), "{out}");
    assert!(a.join("test.json").exists() && a.join("best.avnckpt").exists());
    let lines = learning_lines(&a);
    assert_eq!(lines.len(), 3);
    assert!(lines[1]["val_spl"].is_number());
    // 81 waypoint actions: the entropy starts near ln 81 (less where cells are masked).
    let h0 = lines[0]["entropy"].as_f64().unwrap();
    assert!(h0 > 3.0 && h0 <= 81f64.ln() + 1e-3, "{h0}");
    // The waypoint diagnostics of each line (issue 33) over the training window, and the
    // critic's explained variance: shares in [0, 1], an angle in [0°, 180°] when there is one.
    let last = lines.last().unwrap();
    for key in ["wp_repeated", "wp_stalled", "wp_outside", "wp_stop"] {
        let r = last[key]
            .as_f64()
            .unwrap_or_else(|| panic!("{key} in {last}"));
        assert!((0.0..=1.0).contains(&r), "{key} {r}");
    }
    if let Some(a) = last["wp_goal_angle"].as_f64() {
        assert!((0.0..=180.0).contains(&a), "{a}");
    }
    assert!(last["explained_variance"].as_f64().unwrap() <= 1.0);

    let b = tmp.path().join("b");
    copy_up_to_update_2(&a, &b);
    ok(&avn(&["train", "--resume", b.to_str().unwrap()]));
    assert_eq!(learning_lines(&b), lines, "the resumed AV-WaN run differs");

    // The checkpoint evaluates (argmax, as released) and the same call repeats exactly.
    let ckpt = a.join("best.avnckpt");
    let eval = |more: &[&str]| {
        let mut args = vec![
            "eval",
            "--checkpoint",
            ckpt.to_str().unwrap(),
            "--scenes",
            "test",
            "--sounds",
            "heard",
            "--episodes",
            "3",
            "--json",
        ];
        args.extend_from_slice(more);
        ok(&avn(&args))
    };
    let first = eval(&[]);
    assert_eq!(first, eval(&[]));
    let v: serde_json::Value = serde_json::from_str(first.trim()).unwrap();
    assert_eq!(v["episodes"], 3);
    // The waypoint rates are reported, and `--actions argmax` is the release default.
    for key in ["stalled_waypoints", "repeated_waypoints"] {
        let r = v[key].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&r), "{key} {r}");
    }
    assert_eq!(eval(&["--actions", "argmax"]), first);
    let sampled: serde_json::Value =
        serde_json::from_str(eval(&["--actions", "sample"]).trim()).unwrap();
    assert!(sampled["stalled_waypoints"].is_number());

    // render-episode draws the waypoints and the occupancy map, and its video has a frame
    // per waypoint decision.
    let png = tmp.path().join("wan.png");
    let gif = tmp.path().join("wan.gif");
    let drawn = avn(&[
        "render-episode",
        "--checkpoint",
        ckpt.to_str().unwrap(),
        "-o",
        png.to_str().unwrap(),
        "--video",
        gif.to_str().unwrap(),
    ]);
    let msg = String::from_utf8_lossy(&drawn.stderr);
    assert!(drawn.status.success() && msg.contains("waypoints"), "{msg}");
    assert!(std::fs::metadata(&png).unwrap().len() > 1000);
    let count = |after: &str| -> usize {
        let i = msg.find(after).unwrap() + after.len();
        msg[i..].split_whitespace().next().unwrap().parse().unwrap()
    };
    let frames = count("wan.wav: ");
    assert_eq!(frames, count("; "), "{msg}");
    assert!(gif.with_extension("wav").exists());
}

#[test]
fn av_wan_with_afso_logs_its_loss() {
    let tmp = tempfile::tempdir().unwrap();
    let text = tiny_wan()
        .replace("num_updates = 3", "num_updates = 2")
        .replace("[world]\n", "[world]\nsounds = \"train\"\n")
        + "\n[afso]\nsamples = 6\n";
    let cfg = write(tmp.path(), "wan_afso.toml", &text);
    let run = tmp.path().join("run");
    ok(&avn(&[
        "train",
        "--afso",
        "--config",
        &cfg,
        "--out",
        run.to_str().unwrap(),
    ]));
    let lines = learning_lines(&run);
    assert_eq!(lines.len(), 2);
    for l in &lines {
        let loss = l["afso_loss"].as_f64().unwrap();
        assert!(loss.is_finite() && loss > 0.0, "{l}");
        assert_eq!(l["afso_weight"].as_f64().unwrap(), f64::from(0.2_f32));
    }
}
