//! `avn report`: run directories as one self-contained HTML page ([`write_report`]): each run's
//! config, training curves and evaluation tables with their intervals, a few of its test
//! episodes as pictures and videos with the binaural audio the agent heard, and, for several
//! runs, the arms side by side with the paired differences (as `avn compare` prints them).
//!
//! Every picture, video and sound is embedded as a data URI; the page has no script and no
//! external resource, so it opens from disk, in a mail attachment or on a cluster's file share.

mod episodes;
mod html;

use std::path::{Path, PathBuf};

use avn_env::metrics::MeanCi;

use crate::experiment::{
    CompareRow, compare_rows, draw_comparison, paired_differences, seed_summaries,
};
use crate::train::{TrainError, tested_checkpoint};
use crate::video::VideoError;
use html::{data_uri, escape, table};

/// Errors of writing a report.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReportError {
    /// Reading a run, its checkpoint or its world; drawing its curves.
    #[error(transparent)]
    Run(#[from] TrainError),
    /// Recording an episode's video.
    #[error(transparent)]
    Video(#[from] VideoError),
    /// Reading or writing a file.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What failed.
        source: std::io::Error,
    },
}

pub(super) fn io_err(path: &Path) -> impl Fn(std::io::Error) -> ReportError + '_ {
    move |source| ReportError::Io {
        path: path.to_owned(),
        source,
    }
}

/// What a report shows beyond the run directories' own files.
#[derive(Clone, Debug)]
pub struct ReportOptions {
    /// Test episodes recorded per run that has a checkpoint (0: none).
    pub episodes: usize,
    /// The arm the others are compared with (a run label without `-seed<S>`; default: the
    /// first run's).
    pub baseline: Option<String>,
    /// Seed of the recorded episodes.
    pub seed: u64,
}

impl Default for ReportOptions {
    fn default() -> Self {
        Self {
            episodes: 2,
            baseline: None,
            seed: 0,
        }
    }
}

/// What [`write_report`] wrote.
#[derive(Clone, Debug)]
pub struct ReportSummary {
    /// The page.
    pub path: PathBuf,
    /// Runs shown.
    pub runs: usize,
    /// Episodes recorded, over all runs.
    pub episodes: usize,
    /// The page's size in bytes.
    pub bytes: usize,
}

/// Writes the report of the run directories `dirs` to `out` (HTML).
///
/// # Errors
/// A folder that is not a run, an unreadable record or checkpoint, a video that cannot be
/// made, a page that cannot be written.
pub fn write_report(
    dirs: &[PathBuf],
    out: &Path,
    opts: &ReportOptions,
) -> Result<ReportSummary, ReportError> {
    refuse_to_overwrite(out)?;
    let rows = compare_rows(dirs)?;
    let scratch = Scratch::new(out)?;
    let mut body = format!(
        "<h1>avn report</h1>\n<p class=\"note\">{} run{}, written by avn {}. Means with 95 % \
         bootstrap intervals over episodes.</p>\n",
        dirs.len(),
        if dirs.len() == 1 { "" } else { "s" },
        env!("CARGO_PKG_VERSION")
    );
    if dirs.len() > 1 {
        body.push_str(&comparison(dirs, &rows, opts, &scratch)?);
    }
    let mut episodes = 0;
    for dir in dirs {
        let (section, n) = run_section(dir, &rows, opts, &scratch)?;
        body.push_str(&section);
        episodes += n;
    }
    let page = html::page("avn report", &body);
    avn_rl::write_atomic(out, page.as_bytes()).map_err(|e| ReportError::Run(TrainError::Rl(e)))?;
    Ok(ReportSummary {
        path: out.to_owned(),
        runs: dirs.len(),
        episodes,
        bytes: page.len(),
    })
}

/// `-o` may replace an earlier report, never another file: a run's `config.toml`, a
/// checkpoint or a paper that happens to sit at that path.
fn refuse_to_overwrite(out: &Path) -> Result<(), ReportError> {
    let Ok(meta) = std::fs::symlink_metadata(out) else {
        return Ok(());
    };
    // An earlier report begins as every page does, up to its body.
    let page = html::page("avn report", "");
    let head = &page[..page.find("<body>").unwrap_or(page.len())];
    let is_report =
        meta.is_file() && std::fs::read(out).is_ok_and(|b| b.starts_with(head.as_bytes()));
    if is_report {
        return Ok(());
    }
    Err(ReportError::Io {
        path: out.to_owned(),
        source: std::io::Error::other(
            "exists and is not an avn report; -o replaces only an earlier report (choose \
             another file name)",
        ),
    })
}

/// A folder for the pictures and videos made on the way (`.<page>.parts` beside the page),
/// made new and removed when the report is done; one that exists already is not this
/// report's, and is left alone.
pub(super) struct Scratch(PathBuf);

impl Scratch {
    fn new(out: &Path) -> Result<Self, ReportError> {
        let name = out
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let dir = out.with_file_name(format!(".{name}.parts"));
        std::fs::create_dir(&dir).map_err(|e| {
            if e.kind() == std::io::ErrorKind::AlreadyExists {
                ReportError::Io {
                    path: dir.clone(),
                    source: std::io::Error::other(
                        "exists already (left by a report that was stopped, or not avn's): \
                         remove it or choose another -o; avn does not delete a folder it did \
                         not make",
                    ),
                }
            } else {
                io_err(&dir)(e)
            }
        })?;
        Ok(Self(dir))
    }

    pub(super) fn file(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// `<img>` of a PNG file.
pub(super) fn png_img(path: &Path, alt: &str) -> Result<String, ReportError> {
    let bytes = std::fs::read(path).map_err(io_err(path))?;
    Ok(format!(
        "<img alt=\"{}\" src=\"{}\">\n",
        escape(alt),
        data_uri("image/png", &bytes)
    ))
}

fn cell(m: &MeanCi) -> String {
    format!("{:.3} [{:.3}, {:.3}]", m.mean, m.lo, m.hi)
}

fn signed(m: &MeanCi) -> String {
    format!("{:+.3} [{:+.3}, {:+.3}]", m.mean, m.lo, m.hi)
}

/// The arms side by side: every evaluation's rows, the means over seeds, the paired
/// differences to the baseline and the curves of all runs.
fn comparison(
    dirs: &[PathBuf],
    rows: &[CompareRow],
    opts: &ReportOptions,
    scratch: &Scratch,
) -> Result<String, ReportError> {
    let mut s = String::from("<h2>The runs side by side</h2>\n");
    let mut evaluations: Vec<&str> = Vec::new();
    for r in rows {
        if !evaluations.contains(&r.evaluation.as_str()) {
            evaluations.push(&r.evaluation);
        }
    }
    for e in evaluations {
        let mine: Vec<&CompareRow> = rows.iter().filter(|r| r.evaluation == e).collect();
        let rec = &mine[0].record;
        s.push_str(&format!(
            "<h3>{}: {} scenes × {} sounds, {} episodes</h3>\n",
            escape(e),
            escape(&rec.scenes),
            escape(&rec.sounds),
            rec.results.episodes
        ));
        let body: Vec<Vec<String>> = mine
            .iter()
            .map(|r| {
                let a = &r.record.results;
                vec![r.run.clone(), cell(&a.spl), cell(&a.success), cell(&a.sna)]
            })
            .collect();
        s.push_str(&table(&["run", "SPL", "success", "SNA"], &body));
    }
    let summaries = seed_summaries(rows);
    if !summaries.is_empty() {
        s.push_str("<h3>Over seeds: mean (lowest seed, highest seed)</h3>\n");
        let body: Vec<Vec<String>> = summaries
            .iter()
            .map(|m| {
                let c = |k| {
                    let (mean, lo, hi) = m.stats(k);
                    format!("{mean:.3} ({lo:.3}, {hi:.3})")
                };
                vec![
                    m.evaluation.clone(),
                    m.group.clone(),
                    m.values.len().to_string(),
                    c(1),
                    c(0),
                    c(2),
                ]
            })
            .collect();
        s.push_str(&table(
            &["evaluation", "arm", "seeds", "SPL", "success", "SNA"],
            &body,
        ));
    }
    let diffs = paired_differences(rows, opts.baseline.as_deref())?;
    if let Some(first) = diffs.first() {
        s.push_str(&format!(
            "<h3>Paired differences to {} (same episodes, seeds paired; 95 % two-way bootstrap \
             over seeds and episodes, then the seed-level t interval)</h3>\n",
            escape(&first.baseline)
        ));
        let body: Vec<Vec<String>> = diffs
            .iter()
            .map(|d| {
                vec![
                    d.evaluation.clone(),
                    d.arm.clone(),
                    d.seeds.join(", "),
                    format!("{} / {}", signed(&d.spl), signed(&d.spl_seed_t)),
                    format!("{} / {}", signed(&d.success), signed(&d.success_seed_t)),
                    format!("{} / {}", signed(&d.sna), signed(&d.sna_seed_t)),
                ]
            })
            .collect();
        s.push_str(&table(
            &["evaluation", "arm", "seeds", "ΔSPL", "Δsuccess", "ΔSNA"],
            &body,
        ));
    }
    let png = scratch.file("compare.png");
    draw_comparison(dirs, &png)?;
    s.push_str("<h3>Training curves</h3>\n");
    s.push_str(&png_img(&png, "training curves of all runs")?);
    Ok(s)
}

/// One run: its config, curves, evaluations and recorded episodes; and how many it recorded.
fn run_section(
    dir: &Path,
    rows: &[CompareRow],
    opts: &ReportOptions,
    scratch: &Scratch,
) -> Result<(String, usize), ReportError> {
    let label = dir
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| dir.display().to_string());
    let mut s = format!("<h2>{}</h2>\n", escape(&label));
    let config = dir.join("config.toml");
    let text = std::fs::read_to_string(&config).map_err(io_err(&config))?;
    s.push_str(&format!(
        "<details><summary>config.toml</summary>\n<pre>{}</pre>\n</details>\n",
        escape(&text)
    ));
    let metrics = dir.join("metrics.jsonl");
    if metrics.exists() {
        let png = scratch.file(&format!("{label}-curves.png"));
        crate::train::draw_curves(&metrics, &png)?;
        s.push_str("<h3>Training</h3>\n");
        s.push_str(&png_img(&png, &format!("training curves of {label}"))?);
    }
    let mine: Vec<&CompareRow> = rows.iter().filter(|r| r.run == label).collect();
    if mine.is_empty() {
        s.push_str("<p class=\"note\">No evaluation yet (test.json, eval-NAME.json).</p>\n");
    } else {
        s.push_str("<h3>Evaluations</h3>\n");
        let body: Vec<Vec<String>> = mine
            .iter()
            .map(|r| {
                let rec = &r.record;
                let a = &rec.results;
                vec![
                    r.evaluation.clone(),
                    format!("{} × {}", rec.scenes, rec.sounds),
                    rec.checkpoint.clone().unwrap_or_default(),
                    a.episodes.to_string(),
                    cell(&a.success),
                    cell(&a.spl),
                    cell(&a.soft_spl),
                    cell(&a.sna),
                    cell(&a.distance_to_goal),
                ]
            })
            .collect();
        s.push_str(&table(
            &[
                "evaluation",
                "scenes × sounds",
                "checkpoint",
                "episodes",
                "success",
                "SPL",
                "soft SPL",
                "SNA",
                "distance left (m)",
            ],
            &body,
        ));
    }
    let mut recorded = 0;
    if opts.episodes > 0 {
        match tested_checkpoint(dir)? {
            Some(ckpt) => {
                let (html, n) = episodes::section(&ckpt, &label, opts, scratch)?;
                s.push_str(&html);
                recorded = n;
            }
            None => s.push_str(
                "<p class=\"note\">No checkpoint in this folder, so no episode is shown.</p>\n",
            ),
        }
    }
    Ok((s, recorded))
}
