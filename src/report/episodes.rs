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
    let (picked, sounds) = crate::train::first_eval_episodes(
        &world,
        &e.test_scenes,
        &e.test_sounds,
        opts.episodes,
        opts.seed,
        opts.episodes,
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
    let ext = crate::video::default_extension();
    let mut n = 0;
    for (i, (scene, ep)) in picked.into_iter().enumerate() {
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
        s.push_str(&format!(
            "<div class=\"episode\">\n<p>{} in {}: {}</p>\n",
            escape(&ep.sound),
            escape(&ep.scene_id),
            escape(&trace.outcome())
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
