//! One frame of an episode video: the home from above with the path so far, what the agent saw,
//! the binaural spectrogram it heard and the action it took.
//!
//! Layout (pixels, [`WIDTH`] × [`HEIGHT`]): the top-down map fills the left square; on the right,
//! from the top, the view (depth image or AV-WaN's map crop), the left- and right-ear
//! spectrograms side by side, and the caption (step, action, distance, how the episode ended).

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::colors::colormaps::ViridisRGB;

use avn_acoustics::Spectrogram;
use avn_env::{Heading, Scene};

use crate::plot::{AreaError, Occupancy, TopDown, draw_top_down};
use crate::train::{EpisodeTrace, StepView};

/// Frame width in pixels (even, as H.264's 4:2:0 sampling needs).
pub const WIDTH: u32 = 1280;
/// Frame height in pixels (even).
pub const HEIGHT: u32 = 720;

/// The unit vector in the plan (x east, y north) of a heading.
fn facing(h: Heading) -> (f64, f64) {
    let r = h.degrees().to_radians();
    (r.sin(), r.cos())
}

/// Draws step `k` of `trace` on `root` (a `WIDTH × HEIGHT` area), with `heard` the spectrogram
/// of the audio the agent heard at that step.
///
/// # Errors
/// The backend's.
pub(crate) fn draw_frame<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    scene: &Scene,
    trace: &EpisodeTrace,
    k: usize,
    heard: &Spectrogram,
) -> Result<(), AreaError<DB>> {
    root.fill(&WHITE)?;
    let step = &trace.steps[k];
    let (left, right) = root.split_horizontally(HEIGHT);
    let path = trace.path_until(scene, k);
    let waypoints = trace.waypoints_until(k);
    let goal = scene.graph().node(trace.episode.goal).position;
    let over = TopDown {
        trajectory: &path,
        source: Some((goal.x, goal.y)),
        waypoints: &waypoints,
        occupancy: step.map.as_ref().map(|m| Occupancy {
            obstacles: &m.obstacles,
            explored: &m.explored,
            cell_m: m.cell_m,
        }),
        facing: Some(facing(step.at.heading)),
    };
    let caption = format!("{}: to the {}", scene.id(), trace.episode.sound);
    draw_top_down(&left, scene, &over, &caption, 20)?;

    let right = right.margin(10, 10, 10, 10);
    let (view_area, rest) = right.split_vertically(300);
    let (spec_area, text_area) = rest.split_vertically(230);
    match &step.view {
        Some(view) => draw_view(&view_area, view)?,
        None => {
            view_area.draw(&Text::new(
                "(no camera)",
                (10, 140),
                ("sans-serif", 18).into_font().color(&BLACK.mix(0.5)),
            ))?;
        }
    }
    let ears = spec_area.split_evenly((1, 2));
    for (c, (area, ear)) in ears.iter().zip(["left ear", "right ear"]).enumerate() {
        draw_spectrogram(area, heard, c, ear)?;
    }
    let g = scene.graph();
    let hops = g.hops_from(trace.episode.goal)[step.at.receiver.index()];
    let mut lines = vec![
        format!("step {} of {}", k + 1, trace.steps.len()),
        format!("action: {}", step.note.action),
        format!("{hops} grid steps from the source"),
    ];
    if k + 1 == trace.steps.len() {
        lines.push(trace.outcome());
    }
    for (i, line) in lines.iter().enumerate() {
        text_area.draw(&Text::new(
            line.as_str(),
            (10, 10 + 34 * i as i32),
            ("sans-serif", 24),
        ))?;
    }
    Ok(())
}

/// What the agent saw, in grey: 0 black, 1 white (depth: near is dark; map: obstacles white).
fn draw_view<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    view: &StepView,
) -> Result<(), AreaError<DB>> {
    let area = area.titled(view.title, ("sans-serif", 18))?;
    let (w, h) = area.dim_in_pixel();
    let side = w.min(h).max(1);
    let x0 = (w - side) / 2;
    let n = view.size.max(1);
    for py in 0..side {
        let row = (py as usize * n / side as usize).min(n - 1);
        for px in 0..side {
            let col = (px as usize * n / side as usize).min(n - 1);
            let v = view.values.get(row * n + col).copied().unwrap_or(0.0);
            let grey = (v.clamp(0.0, 1.0) * 255.0) as u8;
            area.draw_pixel(((x0 + px) as i32, py as i32), &RGBColor(grey, grey, grey))?;
        }
    }
    Ok(())
}

/// Channel `c` of a `[2, freq, time]` spectrogram, low frequencies at the bottom, scaled to
/// the range of both channels (so that the louder ear looks brighter), viridis.
fn draw_spectrogram<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    spec: &Spectrogram,
    c: usize,
    title: &str,
) -> Result<(), AreaError<DB>> {
    let area = area.titled(title, ("sans-serif", 18))?.margin(0, 0, 4, 4);
    let [_, n_freq, n_time] = spec.shape();
    let (lo, hi) = spec
        .as_slice()
        .iter()
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let span = (hi - lo).max(f32::MIN_POSITIVE);
    let (w, h) = area.dim_in_pixel();
    if n_freq == 0 || n_time == 0 || w == 0 || h == 0 {
        return Ok(());
    }
    for px in 0..w {
        let t = (px as usize * n_time / w as usize).min(n_time - 1);
        for py in 0..h {
            let f = ((h - 1 - py) as usize * n_freq / h as usize).min(n_freq - 1);
            let v = (spec.at(c, f, t) - lo) / span;
            area.draw_pixel((px as i32, py as i32), &ViridisRGB::get_color(v))?;
        }
    }
    Ok(())
}
