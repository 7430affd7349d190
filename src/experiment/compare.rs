//! Comparing run directories: their evaluations side by side and their curves in one picture.

use std::path::{Path, PathBuf};

use crate::plot::{LinePanel, line_panels};
use crate::train::{BuildInfo, EvalRecord, Result, aux_loss_keys, invalid, io, metric_rows};

/// The evaluations of one run directory: its own test (`test.json`) and an experiment's extra
/// evaluations (`eval-<name>.json`), by name, `test` first, the rest sorted.
#[derive(Clone, Debug)]
pub struct RunResults {
    /// The run directory.
    pub dir: PathBuf,
    /// The directory's name.
    pub label: String,
    /// `(name, record)`.
    pub evaluations: Vec<(String, EvalRecord)>,
}

impl RunResults {
    /// Reads the evaluations of `dir`.
    ///
    /// # Errors
    /// A folder that is not a run (no `config.toml`), an unreadable record.
    pub fn read(dir: &Path) -> Result<Self> {
        if !dir.join("config.toml").exists() {
            return Err(invalid(
                "run directory",
                dir.display(),
                "is not a run (no config.toml)",
            ));
        }
        let mut evaluations = Vec::new();
        for e in std::fs::read_dir(dir).map_err(io(dir))? {
            let path = e.map_err(io(dir))?.path();
            let name = path
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            let key = if name == "test.json" {
                Some("test".to_owned())
            } else {
                name.strip_prefix("eval-")
                    .and_then(|n| n.strip_suffix(".json"))
                    .map(str::to_owned)
            };
            if let Some(key) = key {
                evaluations.push((key, EvalRecord::read(&path)?));
            }
        }
        evaluations.sort_by(|a, b| (a.0 != "test", &a.0).cmp(&(b.0 != "test", &b.0)));
        Ok(Self {
            dir: dir.to_path_buf(),
            label: run_label(dir),
            evaluations,
        })
    }
}

/// A run's label: its directory's name.
fn run_label(dir: &Path) -> String {
    dir.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| dir.display().to_string())
}

/// One row of the comparison table.
#[derive(Clone, Debug)]
pub struct CompareRow {
    /// The run's label.
    pub run: String,
    /// The evaluation's name.
    pub evaluation: String,
    /// Its record.
    pub record: EvalRecord,
}

impl CompareRow {
    /// The run's configuration without its seed: the label less a trailing `-seed<S>`.
    pub fn group(&self) -> &str {
        match self.run.rsplit_once("-seed") {
            Some((g, s)) if !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit()) => g,
            _ => &self.run,
        }
    }

    /// The seed part `S` of a label `<group>-seed<S>`; empty for a label without one.
    pub fn seed(&self) -> &str {
        self.run
            .strip_prefix(self.group())
            .and_then(|s| s.strip_prefix("-seed"))
            .unwrap_or("")
    }
}

/// The seeds of each configuration on each evaluation, for the configurations with two seeds
/// or more, in the order of `rows`.
pub fn seed_summaries(rows: &[CompareRow]) -> Vec<SeedSummary> {
    let mut out: Vec<SeedSummary> = Vec::new();
    for r in rows {
        let a = &r.record.results;
        let v = [a.success.mean, a.spl.mean, a.sna.mean];
        match out
            .iter_mut()
            .find(|s| s.evaluation == r.evaluation && s.group == r.group())
        {
            Some(s) => s.values.push(v),
            None => out.push(SeedSummary {
                evaluation: r.evaluation.clone(),
                group: r.group().to_owned(),
                values: vec![v],
            }),
        }
    }
    out.retain(|s| s.values.len() > 1);
    out
}

/// The seeds of one configuration on one evaluation.
#[derive(Clone, Debug)]
pub struct SeedSummary {
    /// The evaluation's name.
    pub evaluation: String,
    /// The configuration (run label without `-seed<S>`).
    pub group: String,
    /// `[success, SPL, SNA]` of each seed.
    pub values: Vec<[f64; 3]>,
}

impl SeedSummary {
    /// The mean over seeds, and the lowest and highest seed, of metric `k` (0 success, 1 SPL,
    /// 2 SNA).
    pub fn stats(&self, k: usize) -> (f64, f64, f64) {
        let v: Vec<f64> = self.values.iter().map(|x| x[k]).collect();
        let mean = v.iter().sum::<f64>() / v.len() as f64;
        let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        (mean, lo, hi)
    }
}

/// The table's rows: grouped by evaluation (in the order first met), runs in the given order.
///
/// # Errors
/// As [`RunResults::read`].
pub fn compare_rows(dirs: &[PathBuf]) -> Result<Vec<CompareRow>> {
    let runs = dirs
        .iter()
        .map(|d| RunResults::read(d))
        .collect::<Result<Vec<_>>>()?;
    let mut names: Vec<String> = Vec::new();
    for r in &runs {
        for (n, _) in &r.evaluations {
            if !names.contains(n) {
                names.push(n.clone());
            }
        }
    }
    let mut rows = Vec::new();
    for n in &names {
        for r in &runs {
            if let Some((_, rec)) = r.evaluations.iter().find(|(k, _)| k == n) {
                rows.push(CompareRow {
                    run: r.label.clone(),
                    evaluation: n.clone(),
                    record: rec.clone(),
                });
            }
        }
    }
    Ok(rows)
}

/// What a reader of a comparison must be told about the binaries behind `rows`: one line when
/// its records come from more than one commit, one when from more than one SIMD level (each
/// naming which runs), and one naming the runs whose records predate the build field. Empty
/// when every record names the same build.
pub fn build_warnings(rows: &[CompareRow]) -> Vec<String> {
    let mut warnings = Vec::new();
    let mut unrecorded: Vec<&str> = Vec::new();
    for (what, key) in [
        (
            "binaries",
            (|b: &BuildInfo| b.commit.clone()) as fn(&BuildInfo) -> String,
        ),
        ("SIMD levels", |b: &BuildInfo| b.simd.clone()),
    ] {
        // (value, runs), in the order first met.
        let mut seen: Vec<(String, Vec<&str>)> = Vec::new();
        for r in rows {
            let Some(b) = &r.record.build else {
                if !unrecorded.contains(&r.run.as_str()) {
                    unrecorded.push(&r.run);
                }
                continue;
            };
            let v = key(b);
            match seen.iter_mut().find(|(s, _)| *s == v) {
                Some((_, runs)) if runs.contains(&r.run.as_str()) => {}
                Some((_, runs)) => runs.push(&r.run),
                None => seen.push((v, vec![&r.run])),
            }
        }
        if seen.len() > 1 {
            let parts: Vec<String> = seen
                .iter()
                .map(|(v, runs)| format!("{v} ({})", runs.join(", ")))
                .collect();
            warnings.push(format!(
                "these runs come from different {what}: {}",
                parts.join("; ")
            ));
        }
    }
    if !unrecorded.is_empty() {
        warnings.push(format!(
            "these runs' records do not say which binary made them (written before records \
             carried it): {}",
            unrecorded.join(", ")
        ));
    }
    warnings
}

/// Draws the runs' training curves into one picture at `out`: training return, success and
/// SPL (the last 50 episodes), validation SPL and success, and every auxiliary loss, one line
/// per run, against frames.
///
/// # Errors
/// An unreadable `metrics.jsonl`, a drawing error.
pub fn draw_comparison(dirs: &[PathBuf], out: &Path) -> Result<()> {
    let mut runs = Vec::new();
    for d in dirs {
        let rows = metric_rows(&d.join("metrics.jsonl"))?;
        runs.push((run_label(d), rows));
    }
    let panel = |title: &str, key: &str| LinePanel {
        title: title.to_owned(),
        x_label: "frames".to_owned(),
        series: runs
            .iter()
            .map(|(label, rows)| {
                let pts = rows
                    .iter()
                    .filter_map(|r| Some((r["frames"].as_f64()?, r[key].as_f64()?)))
                    .collect();
                (label.clone(), pts)
            })
            .collect(),
    };
    let mut panels = vec![
        panel("return (last 50 training episodes)", "reward"),
        panel("training success (last 50)", "success"),
        panel("training SPL (last 50)", "spl"),
        panel("validation SPL", "val_spl"),
        panel("validation success", "val_success"),
        panel("entropy", "entropy"),
    ];
    let mut aux: Vec<String> = Vec::new();
    for (_, rows) in &runs {
        for k in aux_loss_keys(rows) {
            if !aux.contains(&k) {
                aux.push(k);
            }
        }
    }
    for k in &aux {
        panels.push(panel(k, k));
    }
    Ok(line_panels(out, &panels, 3)?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use avn_env::metrics::Aggregate;

    fn row(run: &str, build: Option<(&str, &str)>) -> CompareRow {
        let mut record = EvalRecord::new(
            Path::new("best.avnckpt"),
            "test",
            "test",
            Aggregate::new(&[], 0),
        );
        record.build = build.map(|(commit, simd)| BuildInfo {
            commit: commit.to_owned(),
            simd: simd.to_owned(),
        });
        CompareRow {
            run: run.to_owned(),
            evaluation: "test".to_owned(),
            record,
        }
    }

    #[test]
    fn runs_of_other_binaries_or_levels_are_named_in_a_warning() {
        let same = [
            row("a-seed0", Some(("abc", "v3"))),
            row("b-seed0", Some(("abc", "v3"))),
        ];
        assert!(build_warnings(&same).is_empty());
        let mixed = [
            row("a-seed0", Some(("abc", "v3"))),
            row("a-seed1", Some(("def", "v3"))),
            row("b-seed0", Some(("abc", "scalar"))),
            row("old-seed0", None),
        ];
        let w = build_warnings(&mixed);
        assert_eq!(w.len(), 3, "{w:?}");
        assert!(
            w[0].contains("different binaries") && w[0].contains("def (a-seed1)"),
            "{w:?}"
        );
        assert!(w[1].contains("different SIMD levels") && w[1].contains("scalar (b-seed0)"));
        assert!(w[2].contains("old-seed0"), "{w:?}");
    }
}
