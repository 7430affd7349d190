//! `avn compare`: run directories side by side (SPL, success, SNA with 95 % intervals) and
//! their training curves in one picture.

use std::io::Write;
use std::path::{Path, PathBuf};

use avn::experiment::{
    build_warnings, compare_rows, draw_comparison, paired_differences, seed_summaries,
};
use avn_env::metrics::MeanCi;

#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// Run directories (each with `config.toml`, `metrics.jsonl` and its evaluations). Files
    /// among them are skipped with a note, so that a glob over an experiment's folder
    /// (`docs/experiments/NAME/*`, which also holds its pictures) works.
    #[arg(required = true)]
    runs: Vec<PathBuf>,
    /// Where to draw the curves (default `compare.png` beside the first run).
    #[arg(long)]
    plot: Option<PathBuf>,
    /// The arm the others are compared with, paired by seed and episode (a run label without
    /// `-seed<S>`; default: the first run's).
    #[arg(long)]
    baseline: Option<String>,
}

pub(crate) fn run(args: &Args) -> anyhow::Result<()> {
    let (files, runs): (Vec<PathBuf>, Vec<PathBuf>) =
        args.runs.iter().cloned().partition(|p| p.is_file());
    for f in &files {
        eprintln!("skipping {}: a file, not a run directory", f.display());
    }
    anyhow::ensure!(!runs.is_empty(), "no run directory among the arguments");
    let plot = args.plot.clone().unwrap_or_else(|| {
        runs[0]
            .parent()
            .unwrap_or(Path::new("."))
            .join("compare.png")
    });
    print_comparison(
        &mut std::io::stdout().lock(),
        &runs,
        args.baseline.as_deref(),
    )?;
    draw_comparison(&runs, &plot)?;
    eprintln!("curves of all runs: {}", plot.display());
    Ok(())
}

/// The comparison table: one block per evaluation, one row per run; the means over seeds; and
/// each arm's paired difference to `baseline` (default: the first run's arm) where the records
/// hold per-episode metrics.
pub(crate) fn print_comparison(
    out: &mut dyn Write,
    dirs: &[PathBuf],
    baseline: Option<&str>,
) -> anyhow::Result<()> {
    let rows = compare_rows(dirs)?;
    for w in build_warnings(&rows) {
        eprintln!("warning: {w}");
    }
    let width = rows.iter().map(|r| r.run.len()).max().unwrap_or(3).max(3);
    let cell = |m: &MeanCi| format!("{:.3} [{:.3}, {:.3}]", m.mean, m.lo, m.hi);
    let mut last = None;
    for r in &rows {
        if last != Some(&r.evaluation) {
            let rec = &r.record;
            writeln!(
                out,
                "\n{}: {} scenes × {} sounds, {} episodes; mean [95 % bootstrap interval]",
                r.evaluation, rec.scenes, rec.sounds, rec.results.episodes
            )?;
            writeln!(
                out,
                "{:<width$}  {:<22}  {:<22}  {:<22}",
                "run", "SPL", "success", "SNA"
            )?;
            last = Some(&r.evaluation);
        }
        let a = &r.record.results;
        writeln!(
            out,
            "{:<width$}  {:<22}  {:<22}  {:<22}",
            r.run,
            cell(&a.spl),
            cell(&a.success),
            cell(&a.sna)
        )?;
    }
    let summaries = seed_summaries(&rows);
    if !summaries.is_empty() {
        writeln!(out, "\nover seeds: mean (lowest seed, highest seed)")?;
        let gw = summaries.iter().map(|s| s.group.len()).max().unwrap_or(3);
        for s in &summaries {
            let cell = |k| {
                let (m, lo, hi) = s.stats(k);
                format!("{m:.3} ({lo:.3}, {hi:.3})")
            };
            writeln!(
                out,
                "{:<10} {:<gw$} {} seeds  SPL {:<22} success {:<22} SNA {}",
                s.evaluation,
                s.group,
                s.values.len(),
                cell(1),
                cell(0),
                cell(2)
            )?;
        }
    }
    let diffs = paired_differences(&rows, baseline);
    if !diffs.is_empty() {
        writeln!(
            out,
            "\npaired differences to {} (same episodes, seeds paired), mean [95 % two-way \
             bootstrap interval over seeds and episodes]",
            diffs[0].baseline
        )?;
        let aw = diffs.iter().map(|d| d.arm.len()).max().unwrap_or(3);
        for d in &diffs {
            writeln!(
                out,
                "{:<10} {:<aw$} seeds {:<8} ΔSPL {:<26} Δsuccess {:<26} ΔSNA {}",
                d.evaluation,
                d.arm,
                d.seeds.join(","),
                signed(&d.spl),
                signed(&d.success),
                signed(&d.sna)
            )?;
        }
    }
    if rows.is_empty() {
        writeln!(
            out,
            "no evaluations yet (test.json, eval-<name>.json) in these runs"
        )?;
    }
    Ok(())
}

/// A difference with its interval, signs shown.
fn signed(m: &MeanCi) -> String {
    format!("{:+.3} [{:+.3}, {:+.3}]", m.mean, m.lo, m.hi)
}
