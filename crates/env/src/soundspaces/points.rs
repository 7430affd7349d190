//! `points.txt`: the sampled grid points of a scene, in mesh coordinates.

use std::path::Path;

use crate::{Error, Result};

/// Reads `points.txt`: one row per point, `index x y z` (tab-separated in the data; any
/// whitespace is accepted), mesh coordinates in metres with Z up. Blank lines are skipped.
///
/// # Errors
/// [`Error::Io`] when the file cannot be read; [`Error::DataFile`] naming the file and the line
/// for a row without four fields, a field that is not a number, a non-integer or negative
/// index, a repeated index, or no rows at all.
pub fn read_points(path: &Path) -> Result<Vec<(u32, [f64; 3])>> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.into(),
        source,
    })?;
    let bad = |line: usize, reason: String| Error::DataFile {
        path: path.into(),
        reason: format!("line {line}: {reason}"),
    };
    let mut out = Vec::new();
    let mut seen = std::collections::HashSet::new();
    for (k, row) in text.lines().enumerate() {
        let line = k + 1;
        let fields: Vec<&str> = row.split_whitespace().collect();
        if fields.is_empty() {
            continue;
        }
        if fields.len() != 4 {
            return Err(bad(
                line,
                format!(
                    "expected 4 fields (index x y z), found {}: {row:?}",
                    fields.len()
                ),
            ));
        }
        let num = |s: &str| {
            s.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| bad(line, format!("{s:?} is not a finite number")))
        };
        let index = num(fields[0])?;
        if index < 0.0 || index.fract() != 0.0 || index > f64::from(u32::MAX) {
            return Err(bad(
                line,
                format!("index {} is not a non-negative integer", fields[0]),
            ));
        }
        let index = index as u32;
        if !seen.insert(index) {
            return Err(bad(line, format!("index {index} appears twice")));
        }
        out.push((index, [num(fields[1])?, num(fields[2])?, num(fields[3])?]));
    }
    if out.is_empty() {
        return Err(Error::DataFile {
            path: path.into(),
            reason: "no points".into(),
        });
    }
    Ok(out)
}

/// A mesh point (Z up) in habitat coordinates (Y up): `(x, z − h, −y)`, with `h` the dataset's
/// [`super::Dataset::points_height_m`] (SoundSpaces' `load_metadata`).
pub fn mesh_to_habitat(mesh: [f64; 3], height_m: f64) -> [f64; 3] {
    [mesh[0], mesh[2] - height_m, -mesh[1]]
}
