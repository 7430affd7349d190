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
    let draw_err = |e: &dyn std::fmt::Display| PlotError::Draw {
        path: path.display().to_string(),
        reason: e.to_string(),
    };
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
