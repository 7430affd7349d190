//! `avn report`: two tiny runs as one self-contained page, checked as text and, in headless
//! Chromium, as a rendered page: its tables, pictures and players present, a screenshot with
//! content, no console message.

use std::path::Path;
use std::process::Command;

use base64::Engine;

use super::train::{TINY, avn, ok, train_run};
use super::video::tool;

/// The bytes of every `data:` URI of media type `mime` in `html`.
fn data_uris(html: &str, mime: &str) -> Vec<Vec<u8>> {
    let prefix = format!("data:{mime};base64,");
    html.match_indices(&prefix)
        .map(|(i, _)| {
            let rest = &html[i + prefix.len()..];
            let end = rest.find('"').unwrap();
            base64::engine::general_purpose::STANDARD
                .decode(&rest[..end])
                .unwrap()
        })
        .collect()
}

/// The share of a PNG screenshot's pixels that are not white.
fn inked_share(png: &Path) -> f64 {
    let decoder = png::Decoder::new(std::fs::File::open(png).unwrap());
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let px = info.color_type.samples();
    let bytes = &buf[..info.buffer_size()];
    let inked = bytes
        .chunks(px)
        .filter(|p| p.iter().take(3).any(|&c| c < 200))
        .count();
    inked as f64 / (bytes.len() / px) as f64
}

#[test]
fn a_report_of_two_runs_renders_in_chromium_with_its_tables_pictures_and_sound() {
    let tmp = tempfile::tempdir().unwrap();
    let a = train_run(tmp.path(), "base-seed5", TINY);
    let b = train_run(
        tmp.path(),
        "other-seed5",
        &TINY.replace("epochs = 2", "epochs = 1"),
    );
    let out = tmp.path().join("report.html");
    let msg = avn(&[
        "report",
        a.to_str().unwrap(),
        b.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--episodes",
        "1",
    ]);
    ok(&msg);
    let html = std::fs::read_to_string(&out).unwrap();
    // Self-contained: nothing fetched from anywhere, no script.
    for banned in ["http://", "https://", "<script", "src=\"file:", "<link"] {
        assert!(!html.contains(banned), "the page holds {banned:?}");
    }
    // The comparison (curves, both runs' rows, their paired difference), then each run.
    assert!(html.contains("The runs side by side") && html.contains("Paired differences to base"));
    assert!(html.contains("<h2>base-seed5</h2>") && html.contains("<h2>other-seed5</h2>"));
    assert!(html.matches("<table>").count() >= 4);
    // Pictures are PNGs; each run's one episode is a video with sound, or a GIF and a WAV.
    let pngs = data_uris(&html, "image/png");
    assert!(pngs.len() >= 5, "{} pictures", pngs.len());
    assert!(pngs.iter().all(|p| p.starts_with(b"\x89PNG")));
    let videos = data_uris(&html, "video/mp4");
    let gifs = data_uris(&html, "image/gif");
    let wavs = data_uris(&html, "audio/wav");
    assert_eq!(videos.len() + gifs.len(), 2);
    assert_eq!(gifs.len(), wavs.len());
    assert!(videos.iter().all(|v| &v[4..8] == b"ftyp"));
    assert!(gifs.iter().all(|g| g.starts_with(b"GIF89a")));
    assert!(wavs.iter().all(|w| w.starts_with(b"RIFF")));
    // The scratch folder is gone.
    assert_eq!(
        std::fs::read_dir(tmp.path()).unwrap().count(),
        5,
        "two configs, two runs, the page"
    );

    if !tool("chromium") {
        return;
    }
    let shot = tmp.path().join("shot.png");
    let profile = tmp.path().join("chromium-profile");
    let url = format!("file://{}", out.display());
    let chromium = |extra: &[&str]| {
        let o = Command::new("chromium")
            .args([
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--disable-quic",
                "--no-first-run",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
                "--hide-scrollbars",
                "--enable-logging=stderr",
                "--v=0",
                "--window-size=1300,2000",
            ])
            .arg(format!("--user-data-dir={}", profile.display()))
            .args(extra)
            .arg(&url)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        o
    };
    let dom = chromium(&["--dump-dom"]);
    let text = String::from_utf8_lossy(&dom.stdout);
    assert!(text.matches("<table>").count() >= 4 && text.contains("<img"));
    assert!(text.contains("<video") || text.contains("<audio"));
    let shown = chromium(&[&format!("--screenshot={}", shot.display())]);
    // Chromium logs what the page writes to its console (errors included) as `CONSOLE` lines.
    for o in [&dom, &shown] {
        let log = String::from_utf8_lossy(&o.stderr);
        let console: Vec<&str> = log.lines().filter(|l| l.contains(":CONSOLE")).collect();
        assert!(console.is_empty(), "console messages: {console:?}");
    }
    let inked = inked_share(&shot);
    assert!(inked > 0.05, "the screenshot is {:.1} % ink", inked * 100.0);
}
