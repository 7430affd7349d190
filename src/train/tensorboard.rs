//! TensorBoard event files of a run, beside its `metrics.jsonl`: every number of each metrics
//! line as a scalar at the line's frame count, and the final test's means. Each run directory
//! holds its own event files, so `tensorboard --logdir runs/` shows an experiment's arms side
//! by side. Written through the `tfrecord` crate (TFRecord framing and TensorBoard's `Event`
//! protobuf); a resumed run starts a new file, in which the updates redone after the checkpoint
//! appear again at the same steps.

use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use avn_env::metrics::Aggregate;
use tfrecord::{EventMeta, EventWriter, EventWriterConfig};

use super::error::{Result, TrainError};

/// The tag of a metrics key: grouped as TensorBoard shows them (`train/`, `val/`, `loss/`,
/// `time/`, and `afso/` for the auxiliary loss's weight).
pub fn tag_of(key: &str) -> String {
    if let Some(rest) = key.strip_prefix("val_") {
        format!("val/{rest}")
    } else if let Some(rest) = key.strip_prefix("wp_") {
        format!("waypoints/{rest}")
    } else if key.ends_with("_loss") || key == "entropy" || key == "grad_norm" {
        format!("loss/{key}")
    } else if key.ends_with("_weight") {
        format!("aux/{key}")
    } else if key.ends_with("_s") || key == "fps" {
        format!("time/{key}")
    } else {
        format!("train/{key}")
    }
}

/// An open event file of a run directory.
pub struct TensorBoardLog {
    path: PathBuf,
    writer: EventWriter<BufWriter<File>>,
}

impl std::fmt::Debug for TensorBoardLog {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "TensorBoardLog({})", self.path.display())
    }
}

fn tb_error(path: &Path, e: impl std::fmt::Display) -> TrainError {
    TrainError::TensorBoard {
        path: path.to_owned(),
        message: e.to_string(),
    }
}

impl TensorBoardLog {
    /// A new event file in `dir`: `events.out.tfevents.<unix µs>.<host>.avn`, TensorBoard's
    /// naming.
    ///
    /// # Errors
    /// [`TrainError::TensorBoard`] naming the folder when the file cannot be created.
    pub fn create(dir: &Path) -> Result<Self> {
        // tfrecord adds `.out.tfevents.<microseconds>.<host>` and the suffix to the prefix.
        let prefix = dir.join("events").to_string_lossy().into_owned();
        let writer =
            EventWriter::from_prefix(prefix, ".avn", EventWriterConfig { auto_flush: false })
                .map_err(|e| tb_error(dir, e))?;
        Ok(Self {
            path: dir.to_owned(),
            writer,
        })
    }

    /// Every number of a `metrics.jsonl` line (but `update` and `frames`, which make the
    /// step: the line's `frames`), flushed.
    ///
    /// # Errors
    /// [`TrainError::TensorBoard`] when the file cannot be written.
    pub fn write_line(&mut self, line: &serde_json::Value) -> Result<()> {
        let step = line["frames"].as_i64().unwrap_or(0);
        if let Some(map) = line.as_object() {
            for (k, v) in map {
                if k == "frames" || k == "update" {
                    continue;
                }
                if let Some(x) = v.as_f64() {
                    self.scalar(&tag_of(k), step, x)?;
                }
            }
        }
        self.flush()
    }

    /// The test's means as `test/<metric>` at `step` (the run's last frame count), flushed.
    ///
    /// # Errors
    /// As [`TensorBoardLog::write_line`].
    pub fn write_test(&mut self, agg: &Aggregate, step: i64) -> Result<()> {
        for (name, value) in [
            ("success", agg.success.mean),
            ("spl", agg.spl.mean),
            ("soft_spl", agg.soft_spl.mean),
            ("sna", agg.sna.mean),
            ("distance_to_goal", agg.distance_to_goal.mean),
        ] {
            self.scalar(&format!("test/{name}"), step, value)?;
        }
        self.flush()
    }

    fn scalar(&mut self, tag: &str, step: i64, value: f64) -> Result<()> {
        self.writer
            .write_scalar(tag, EventMeta::from(step), value as f32)
            .map_err(|e| tb_error(&self.path, e))
    }

    fn flush(&mut self) -> Result<()> {
        self.writer.flush().map_err(|e| tb_error(&self.path, e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_are_grouped() {
        assert_eq!(tag_of("val_spl"), "val/spl");
        assert_eq!(tag_of("policy_loss"), "loss/policy_loss");
        assert_eq!(tag_of("afso_loss"), "loss/afso_loss");
        assert_eq!(tag_of("afso_weight"), "aux/afso_weight");
        assert_eq!(tag_of("learn_s"), "time/learn_s");
        assert_eq!(tag_of("success"), "train/success");
        assert_eq!(tag_of("wp_goal_angle"), "waypoints/goal_angle");
        assert_eq!(tag_of("explained_variance"), "train/explained_variance");
    }
}
