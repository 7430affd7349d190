//! A run's recorded test episodes in the report: each from above and as a video with its
//! sound.

use std::path::Path;
use std::sync::Arc;

use super::html::{data_uri, escape};
use super::{ReportError, ReportOptions, Scratch, io_err, png_img};
use crate::train::{World, checkpoint_config};

/// The first `opts.episodes` test episodes of checkpoint `ckpt`, each from above and as a video
/// with its sound (an MP4 when ffmpeg is on PATH, else an animated GIF and a WAV player).
pub(super) fn section(
    ckpt: &Path,
    label: &str,
    opts: &ReportOptions,
    scratch: &Scratch,
) -> Result<(String, usize), ReportError> {
    let cfg = checkpoint_config(ckpt)?;
    let world = World::new(&cfg)?;
    let e = &cfg.eval;
    let (scenes, lists, sounds) = crate::train::eval_episodes(
        &world,
        &e.test_scenes,
        &e.test_sounds,
        opts.episodes,
        opts.seed,
    )?;
    let ckpt_name = ckpt
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let mut s = format!(
        "<h3>Episodes of {} ({} scenes × {} sounds)</h3>\n<div class=\"episodes\">\n",
        escape(&ckpt_name),
        escape(&e.test_scenes),
        escape(&e.test_sounds)
    );
    let ext = if crate::video::ffmpeg_available() {
        "mp4"
    } else {
        "gif"
    };
    let picked = scenes
        .into_iter()
        .zip(lists)
        .flat_map(|(scene, eps)| {
            let scene = Arc::new(scene);
            eps.into_iter().map(move |ep| (Arc::clone(&scene), ep))
        })
        .take(opts.episodes);
    let mut n = 0;
    for (i, (scene, ep)) in picked.enumerate() {
        let trace = crate::train::trace_checkpoint_episode(
            ckpt,
            &world,
            Arc::clone(&scene),
            &ep,
            sounds.clone(),
            opts.seed,
            Default::default(),
        )?;
        let png = scratch.file(&format!("{label}-{i}.png"));
        crate::train::draw_trace(&png, &scene, &trace)?;
        let video = scratch.file(&format!("{label}-{i}.{ext}"));
        let v = crate::video::write_episode_video(&video, &world, &scene, &sounds, &trace)?;
        let m = &trace.metrics;
        s.push_str(&format!(
            "<div class=\"episode\">\n<p>{} in {}: {}, SPL {:.3}, {} actions</p>\n",
            escape(&ep.sound),
            escape(&ep.scene_id),
            if m.success > 0.5 {
                "success"
            } else {
                "failure"
            },
            m.spl,
            m.num_actions
        ));
        s.push_str(&png_img(&png, &format!("episode {i} from above"))?);
        let bytes = std::fs::read(&v.path).map_err(io_err(&v.path))?;
        match &v.audio {
            None => s.push_str(&format!(
                "<video controls preload=\"metadata\" src=\"{}\"></video>\n",
                data_uri("video/mp4", &bytes)
            )),
            Some(wav) => {
                let sound = std::fs::read(wav).map_err(io_err(wav))?;
                s.push_str(&format!(
                    "<img alt=\"episode {i}, a frame per step\" src=\"{}\">\n\
                     <audio controls src=\"{}\"></audio>\n",
                    data_uri("image/gif", &bytes),
                    data_uri("audio/wav", &sound)
                ));
            }
        }
        s.push_str("</div>\n");
        n += 1;
    }
    s.push_str("</div>\n");
    Ok((s, n))
}
