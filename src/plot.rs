//! Pictures of results (PNG, with plotters): spectrogram grids for now.

use std::path::Path;

use plotters::prelude::*;
use plotters::style::colors::colormaps::ViridisRGB;

/// The font every figure uses (DejaVu Sans, shipped in `assets/fonts` with its license), so
/// figures render the same on every machine, with no system fonts.
static FONT: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");

/// One panel of a grid: a title and a `[freq][time]` image (row-major, low frequency first).
#[derive(Clone, Debug)]
pub struct ImagePanel {
    /// Shown above the panel.
    pub title: String,
    /// `n_rows × n_cols` values; row 0 is drawn at the bottom.
    pub values: Vec<f32>,
    /// Number of rows (frequency bins).
    pub n_rows: usize,
    /// Number of columns (time frames).
    pub n_cols: usize,
}

/// Errors of drawing a figure.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlotError {
    /// The drawing backend failed (for example, the output folder does not exist).
    #[error("drawing {path}: {reason}")]
    Draw {
        /// The output file.
        path: String,
        /// The backend's message.
        reason: String,
    },
    /// A panel's values do not fill `n_rows × n_cols`.
    #[error("panel {title:?}: {got} values for {n_rows} × {n_cols}")]
    PanelShape {
        /// The panel's title.
        title: String,
        /// Rows.
        n_rows: usize,
        /// Columns.
        n_cols: usize,
        /// Values given.
        got: usize,
    },
}

/// The drawing-backend error of the figure at `path`.
fn draw_error(path: &Path) -> impl Fn(&dyn std::fmt::Display) -> PlotError + '_ {
    move |e| PlotError::Draw {
        path: path.display().to_string(),
        reason: e.to_string(),
    }
}

/// Draws a `size` (width, height in pixels) picture with `draw` into memory, then writes it to
/// `path` as a PNG through [`avn_rl::write_atomic`]: never half-written, never through a
/// symlink planted at `path` (the file may lie in a run folder).
fn render_png(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>) -> Result<(), PlotError>,
) -> Result<(), PlotError> {
    let draw_err = draw_error(path);
    let mut rgb = vec![0_u8; size.0 as usize * size.1 as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
        draw(&root)?;
        root.present().map_err(|e| draw_err(&e))?;
    }
    let mut bytes = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut bytes, size.0, size.1);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        let mut writer = encoder.write_header().map_err(|e| draw_err(&e))?;
        writer.write_image_data(&rgb).map_err(|e| draw_err(&e))?;
    }
    avn_rl::write_atomic(path, &bytes).map_err(|e| draw_err(&e))
}

fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The bundled font is a valid TrueType file; a failure would only lose the titles.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// Draws `panels` as a grid of images, `n_cols_grid` panels wide, each scaled to its own value
/// range with the viridis colour map, into a PNG at `path`.
///
/// # Errors
/// [`PlotError::PanelShape`] for a panel whose values do not match its shape, and
/// [`PlotError::Draw`] when the file cannot be written.
pub fn image_grid(
    path: &Path,
    title: &str,
    panels: &[ImagePanel],
    n_cols_grid: usize,
) -> Result<(), PlotError> {
    for p in panels {
        if p.values.len() != p.n_rows * p.n_cols {
            return Err(PlotError::PanelShape {
                title: p.title.clone(),
                n_rows: p.n_rows,
                n_cols: p.n_cols,
                got: p.values.len(),
            });
        }
    }
    register_font();
    let draw_err = draw_error(path);
    let n_cols_grid = n_cols_grid.max(1);
    let n_rows_grid = panels.len().div_ceil(n_cols_grid).max(1);
    let (pw, ph) = (260_u32, 200_u32);
    let size = (pw * n_cols_grid as u32, ph * n_rows_grid as u32 + 40);
    let root = BitMapBackend::new(path, size).into_drawing_area();
    root.fill(&WHITE).map_err(|e| draw_err(&e))?;
    let root = root
        .titled(title, ("sans-serif", 22))
        .map_err(|e| draw_err(&e))?;
    let cells = root.split_evenly((n_rows_grid, n_cols_grid));
    for (cell, panel) in cells.iter().zip(panels) {
        let area = cell
            .titled(&panel.title, ("sans-serif", 14))
            .map_err(|e| draw_err(&e))?;
        let area = area.margin(2, 6, 6, 6);
        let (w, h) = area.dim_in_pixel();
        let (lo, hi) = panel
            .values
            .iter()
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        let span = (hi - lo).max(f32::MIN_POSITIVE);
        for px in 0..w {
            let col = (px as usize * panel.n_cols / w as usize).min(panel.n_cols - 1);
            for py in 0..h {
                let row = ((h - 1 - py) as usize * panel.n_rows / h as usize).min(panel.n_rows - 1);
                let v = (panel.values[row * panel.n_cols + col] - lo) / span;
                let color = ViridisRGB::get_color(v);
                area.draw_pixel((px as i32, py as i32), &color)
                    .map_err(|e| draw_err(&e))?;
            }
        }
    }
    root.present().map_err(|e| draw_err(&e))?;
    Ok(())
}

/// Draws a scene from above into a PNG: rooms (outlined, named), door openings (green),
/// furniture (grey), the navigation graph's nodes and edges (blue), and optionally a path
/// (a polyline of `(x, y)` points in metres, red) with its start (green dot) and end (red dot),
/// and a sound source (a black-ringed orange dot).
///
/// # Errors
/// [`PlotError::Draw`] when the file cannot be written.
pub fn scene_top_down(
    path: &Path,
    scene: &avn_env::Scene,
    trajectory: &[(f64, f64)],
    source: Option<(f64, f64)>,
) -> Result<(), PlotError> {
    scene_top_down_with(
        path,
        scene,
        &TopDown {
            trajectory,
            source,
            ..TopDown::default()
        },
    )
}

/// What [`scene_top_down_with`] draws over a scene, all in metres (plan coordinates).
#[derive(Clone, Copy, Debug, Default)]
pub struct TopDown<'a> {
    /// The path, a polyline of `(x, y)` points (red), with its start (green) and end (red).
    pub trajectory: &'a [(f64, f64)],
    /// The sound source (a black-ringed orange dot).
    pub source: Option<(f64, f64)>,
    /// Waypoints an AV-WaN agent chose, in order (purple crosses).
    pub waypoints: &'a [(f64, f64)],
    /// The agent's own map (drawn under the graph).
    pub occupancy: Option<Occupancy<'a>>,
    /// Which way the agent at the path's end faces, a unit vector in the plan (drawn as a
    /// short black line from the end).
    pub facing: Option<(f64, f64)>,
}

/// An agent's occupancy map for [`TopDown`], in metres.
#[derive(Clone, Copy, Debug)]
pub struct Occupancy<'a> {
    /// Centres of obstacle cells (dark).
    pub obstacles: &'a [(f64, f64)],
    /// Centres of explored free cells (light).
    pub explored: &'a [(f64, f64)],
    /// The cell side.
    pub cell_m: f64,
}

/// [`scene_top_down`] with an agent's map and waypoints drawn under and over the path.
///
/// # Errors
/// [`PlotError::Draw`] when the file cannot be written.
pub fn scene_top_down_with(
    path: &Path,
    scene: &avn_env::Scene,
    over: &TopDown<'_>,
) -> Result<(), PlotError> {
    register_font();
    let draw_err = draw_error(path);
    let (x0, y0, x1, y1) = plan_extent(scene);
    let scale = (900.0 / (x1 - x0).max(y1 - y0)).min(120.0);
    let (w, h) = (
        ((x1 - x0) * scale) as u32 + 80,
        ((y1 - y0) * scale) as u32 + 100,
    );
    let root = BitMapBackend::new(path, (w, h)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| draw_err(&e))?;
    let rooms = match scene.plan() {
        Some(plan) => format!("{} rooms", plan.rooms.len()),
        None => "no floor plan".to_owned(),
    };
    let g = scene.graph();
    let title = format!(
        "{}: {rooms}, {} nodes, {} edges",
        scene.id(),
        g.len(),
        g.n_edges()
    );
    draw_top_down(&root, scene, over, &title, 18).map_err(|e| draw_err(&e))?;
    root.present().map_err(|e| draw_err(&e))?;
    Ok(())
}

/// The plan's drawn extent `(x0, y0, x1, y1)` in metres: the rooms (from the origin) or, for a
/// scene read from data, the nodes with half a cell around them.
fn plan_extent(scene: &avn_env::Scene) -> (f64, f64, f64, f64) {
    let g = scene.graph();
    match scene.plan() {
        Some(plan) => plan
            .rooms
            .iter()
            .fold((0.0_f64, 0.0_f64, 0.0_f64, 0.0_f64), |b, r| {
                (b.0, b.1, b.2.max(r.max[0]), b.3.max(r.max[1]))
            }),
        None => {
            let half = g.grid_m() / 2.0;
            g.handles().map(|n| g.node(n).position).fold(
                (f64::MAX, f64::MAX, f64::MIN, f64::MIN),
                |b, p| {
                    (
                        b.0.min(p.x - half),
                        b.1.min(p.y - half),
                        b.2.max(p.x + half),
                        b.3.max(p.y + half),
                    )
                },
            )
        }
    }
}

/// The error of drawing on an area of backend `DB`.
pub(crate) type AreaError<DB> =
    DrawingAreaErrorKind<<DB as plotters::prelude::DrawingBackend>::ErrorType>;

/// Draws `scene` from above with `over` on `root` (any backend: a PNG, a video frame), under
/// `caption` in a font of `caption_px` pixels.
///
/// # Errors
/// The backend's.
pub(crate) fn draw_top_down<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    scene: &avn_env::Scene,
    over: &TopDown<'_>,
    caption: &str,
    caption_px: u32,
) -> Result<(), AreaError<DB>> {
    register_font();
    let (trajectory, source) = (over.trajectory, over.source);
    let plan = scene.plan();
    let g = scene.graph();
    let (x0, y0, x1, y1) = plan_extent(scene);
    let mut chart = ChartBuilder::on(root)
        .caption(caption, ("sans-serif", caption_px))
        .margin(10)
        .x_label_area_size(25)
        .y_label_area_size(30)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .draw()?;
    if let Some(plan) = plan {
        for f in &plan.furniture {
            chart.draw_series(std::iter::once(Rectangle::new(
                [(f.min.x, f.min.y), (f.max.x, f.max.y)],
                RGBColor(180, 180, 180).filled(),
            )))?;
        }
        for r in &plan.rooms {
            let corners = vec![
                (r.min[0], r.min[1]),
                (r.max[0], r.min[1]),
                (r.max[0], r.max[1]),
                (r.min[0], r.max[1]),
                (r.min[0], r.min[1]),
            ];
            chart.draw_series(std::iter::once(PathElement::new(
                corners,
                BLACK.stroke_width(2),
            )))?;
            chart.draw_series(std::iter::once(Text::new(
                r.name.clone(),
                (r.min[0] + 0.1, r.max[1] - 0.1),
                ("sans-serif", 12),
            )))?;
        }
        for d in 0..plan.doors.len() {
            if let Ok(geo) = plan.door_geometry(d) {
                let seg = match geo.axis {
                    avn_core::geometry::WallAxis::X => [(geo.at, geo.span.0), (geo.at, geo.span.1)],
                    avn_core::geometry::WallAxis::Y => [(geo.span.0, geo.at), (geo.span.1, geo.at)],
                };
                chart.draw_series(std::iter::once(PathElement::new(
                    seg.to_vec(),
                    RGBColor(0, 170, 0).stroke_width(5),
                )))?;
            }
        }
    }
    if let Some(Occupancy {
        obstacles,
        explored,
        cell_m,
    }) = over.occupancy
    {
        let h = cell_m / 2.0;
        let square = |&(x, y): &(f64, f64), colour: RGBColor| {
            Rectangle::new([(x - h, y - h), (x + h, y + h)], colour.filled())
        };
        chart.draw_series(explored.iter().map(|p| square(p, RGBColor(205, 225, 245))))?;
        chart.draw_series(obstacles.iter().map(|p| square(p, RGBColor(60, 60, 60))))?;
    }
    let blue = RGBColor(60, 90, 200);
    for n in g.handles() {
        let p = g.node(n).position;
        for hd in [avn_env::Heading::North, avn_env::Heading::East] {
            if let Some(m) = g.neighbour(n, hd) {
                let q = g.node(m).position;
                chart.draw_series(std::iter::once(PathElement::new(
                    vec![(p.x, p.y), (q.x, q.y)],
                    blue.mix(0.5),
                )))?;
            }
        }
    }
    chart.draw_series(g.handles().map(|n| {
        Circle::new(
            (g.node(n).position.x, g.node(n).position.y),
            3,
            blue.filled(),
        )
    }))?;
    if let (Some(&first), Some(&last)) = (trajectory.first(), trajectory.last()) {
        chart.draw_series(std::iter::once(PathElement::new(
            trajectory.to_vec(),
            RED.stroke_width(3),
        )))?;
        chart.draw_series([
            Circle::new(first, 7, GREEN.filled()),
            Circle::new(last, 7, RED.filled()),
        ])?;
    }
    let purple = RGBColor(140, 40, 170);
    chart.draw_series(
        over.waypoints
            .iter()
            .map(|&p| Cross::new(p, 6, purple.stroke_width(3))),
    )?;
    if let Some(src) = source {
        chart.draw_series([
            Circle::new(src, 10, BLACK.filled()),
            Circle::new(src, 7, RGBColor(255, 150, 0).filled()),
        ])?;
    }
    if let (Some(&(x, y)), Some((fx, fy))) = (trajectory.last(), over.facing) {
        let len = 0.6 * g.grid_m();
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(x, y), (x + fx * len, y + fy * len)],
            BLACK.stroke_width(4),
        )))?;
    }
    Ok(())
}

/// One panel of [`line_panels`]: a title, an x-axis label and named series of `(x, y)` points.
#[derive(Clone, Debug)]
pub struct LinePanel {
    /// Shown above the panel.
    pub title: String,
    /// The x axis' label.
    pub x_label: String,
    /// Named series; empty or non-finite points are skipped.
    pub series: Vec<(String, Vec<(f64, f64)>)>,
}

/// Draws `panels` as a grid of line charts, `n_cols_grid` wide, into a PNG at `path` (training
/// curves).
///
/// # Errors
/// [`PlotError::Draw`] when the file cannot be written.
pub fn line_panels(path: &Path, panels: &[LinePanel], n_cols_grid: usize) -> Result<(), PlotError> {
    register_font();
    let draw_err = draw_error(path);
    let cols = n_cols_grid.max(1);
    let rows = panels.len().div_ceil(cols).max(1);
    render_png(path, (420 * cols as u32, 300 * rows as u32), |root| {
        root.fill(&WHITE).map_err(|e| draw_err(&e))?;
        let colours = [BLUE, RED, GREEN, MAGENTA, CYAN, BLACK];
        for (area, panel) in root.split_evenly((rows, cols)).iter().zip(panels) {
            let pts = || {
                panel
                    .series
                    .iter()
                    .flat_map(|(_, s)| s.iter())
                    .filter(|(x, y)| x.is_finite() && y.is_finite())
            };
            let (x0, x1) = pts().fold((f64::MAX, f64::MIN), |a, p| (a.0.min(p.0), a.1.max(p.0)));
            let (y0, y1) = pts().fold((f64::MAX, f64::MIN), |a, p| (a.0.min(p.1), a.1.max(p.1)));
            let (x0, x1) = if x0 <= x1 {
                (x0, x1.max(x0 + 1.0))
            } else {
                (0.0, 1.0)
            };
            let (y0, y1) = if y0 <= y1 {
                let pad = ((y1 - y0) * 0.05).max(1e-6);
                (y0 - pad, y1 + pad)
            } else {
                (0.0, 1.0)
            };
            let mut chart = ChartBuilder::on(area)
                .caption(&panel.title, ("sans-serif", 18))
                .margin(8)
                .x_label_area_size(30)
                .y_label_area_size(50)
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(|e| draw_err(&e))?;
            let thousands = x1 >= 1e4;
            let x_fmt = move |x: &f64| {
                if thousands {
                    format!("{:.0}k", x / 1e3)
                } else {
                    format!("{x:.0}")
                }
            };
            chart
                .configure_mesh()
                .x_desc(panel.x_label.as_str())
                .x_label_formatter(&x_fmt)
                .label_style(("sans-serif", 12))
                .draw()
                .map_err(|e| draw_err(&e))?;
            for (k, (name, s)) in panel.series.iter().enumerate() {
                let c = colours[k % colours.len()];
                let points: Vec<(f64, f64)> = s
                    .iter()
                    .copied()
                    .filter(|(x, y)| x.is_finite() && y.is_finite())
                    .collect();
                chart
                    .draw_series(LineSeries::new(points, c.stroke_width(2)))
                    .map_err(|e| draw_err(&e))?
                    .label(name.as_str())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], c));
            }
            if panel.series.len() > 1 {
                chart
                    .configure_series_labels()
                    .position(SeriesLabelPosition::UpperLeft)
                    .background_style(WHITE.mix(0.8))
                    .border_style(BLACK)
                    .label_font(("sans-serif", 12))
                    .draw()
                    .map_err(|e| draw_err(&e))?;
            }
        }
        Ok(())
    })
}
