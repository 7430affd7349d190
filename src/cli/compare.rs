//! `avn compare`: run directories side by side (SPL, success, SNA with 95 % intervals) and
//! their training curves in one picture.

use std::io::Write;
use std::path::{Path, PathBuf};

use avn::experiment::{
    GapStat, build_warnings, compare_rows, draw_comparison, paired_differences, paired_gaps,
    seed_summaries, verdict, wider,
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
    /// The two evaluations whose paired difference (same episodes, another sound) is the
    /// heard − unheard gap, `HEARD,UNHEARD` (default `heard,unheard` where both exist).
    #[arg(long, value_delimiter = ',', num_args = 2)]
    gap: Option<Vec<String>>,
    /// A pre-registered contrast, `EVALUATION/ARM` (an arm against the baseline) or `gap/ARM`
    /// (the difference of gaps); repeatable. Every other contrast is marked exploratory.
    #[arg(long)]
    primary: Vec<String>,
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
    let gap = args.gap.as_ref().map(|g| (g[0].clone(), g[1].clone()));
    print_comparison(
        &mut std::io::stdout().lock(),
        &runs,
        &Contrasts {
            baseline: args.baseline.as_deref(),
            gap,
            primary: &args.primary,
        },
    )?;
    draw_comparison(&runs, &plot)?;
    eprintln!("curves of all runs: {}", plot.display());
    Ok(())
}

/// What a comparison contrasts: the baseline arm, the two evaluations of the gap, and the
/// contrasts pre-registered as primary.
pub(crate) struct Contrasts<'a> {
    /// The arm the others are paired with (default: the first run's arm).
    pub baseline: Option<&'a str>,
    /// `(heard, unheard)`; `None`: `heard` and `unheard` where both exist.
    pub gap: Option<(String, String)>,
    /// `EVALUATION/ARM` or `gap/ARM`.
    pub primary: &'a [String],
}

impl Contrasts<'_> {
    /// `pre-registered` or `exploratory`, for a contrast `key`.
    fn mark(&self, key: &str) -> &'static str {
        if self.primary.iter().any(|p| p == key) {
            "pre-registered"
        } else {
            "exploratory"
        }
    }
}

/// The comparison table: one block per evaluation, one row per run; the means over seeds; each
/// arm's paired difference to the baseline where the records hold per-episode metrics, with
/// the two-way bootstrap and the seed-level t interval and a verdict on the wider; and the
/// heard − unheard gaps per arm and their differences.
pub(crate) fn print_comparison(
    out: &mut dyn Write,
    dirs: &[PathBuf],
    contrasts: &Contrasts<'_>,
) -> anyhow::Result<()> {
    let baseline = contrasts.baseline;
    let rows = compare_rows(dirs)?;
    for w in build_warnings(&rows) {
        eprintln!("warning: {w}");
    }
    let unnamed = rows
        .iter()
        .filter(|r| r.record.episode_ids.is_empty())
        .count();
    if unnamed > 0 {
        eprintln!(
            "warning: {unnamed} of {} records do not name their episodes (written before \
             2026-12-22): they pair by position, unchecked",
            rows.len()
        );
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
    let diffs = paired_differences(&rows, baseline)?;
    if !diffs.is_empty() {
        writeln!(
            out,
            "\npaired differences to {} (same episodes, seeds paired): mean [95 % two-way \
             bootstrap over seeds and episodes] [95 % t over the per-seed means]; the verdict \
             rests on the wider",
            diffs[0].baseline
        )?;
        let aw = diffs.iter().map(|d| d.arm.len()).max().unwrap_or(3);
        for d in &diffs {
            let key = format!("{}/{}", d.evaluation, d.arm);
            writeln!(
                out,
                "{:<10} {:<aw$} seeds {:<8} ΔSPL {} {}  {}  ({})",
                d.evaluation,
                d.arm,
                d.seeds.join(","),
                signed(&d.spl),
                bracket(&d.spl_seed_t),
                verdict(&wider(&d.spl, &d.spl_seed_t)),
                contrasts.mark(&key)
            )?;
            writeln!(
                out,
                "{:<10} {:<aw$}                Δsuccess {} {}  ΔSNA {} {}",
                "",
                "",
                signed(&d.success),
                bracket(&d.success_seed_t),
                signed(&d.sna),
                bracket(&d.sna_seed_t)
            )?;
        }
    }
    let (heard, unheard) = contrasts
        .gap
        .clone()
        .unwrap_or_else(|| ("heard".to_owned(), "unheard".to_owned()));
    let gaps = paired_gaps(&rows, &heard, &unheard, baseline)?;
    if !gaps.is_empty() {
        writeln!(
            out,
            "\nthe gap, {heard} − {unheard} SPL on the same episodes (only the sound differs): \
             mean [two-way bootstrap] [t over seeds]"
        )?;
        print_gaps(out, &gaps, contrasts)?;
    }
    if contrasts.primary.is_empty() && !(diffs.is_empty() && gaps.is_empty()) {
        writeln!(
            out,
            "\nno contrast was marked pre-registered (--primary EVALUATION/ARM or gap/ARM): \
             every contrast above is exploratory"
        )?;
    }
    if rows.is_empty() {
        writeln!(
            out,
            "no evaluations yet (test.json, eval-<name>.json) in these runs"
        )?;
    }
    Ok(())
}

/// The gaps of [`paired_gaps`]: each arm's, then the differences of gaps.
fn print_gaps(
    out: &mut dyn Write,
    gaps: &[GapStat],
    contrasts: &Contrasts<'_>,
) -> anyhow::Result<()> {
    let aw = gaps.iter().map(|g| g.arm.len()).max().unwrap_or(3);
    for g in gaps {
        let what = match &g.baseline {
            None => "gap".to_owned(),
            Some(b) => format!("gap − {b}'s"),
        };
        let mark = match &g.baseline {
            None => String::new(),
            Some(_) => format!("  ({})", contrasts.mark(&format!("gap/{}", g.arm))),
        };
        writeln!(
            out,
            "{:<aw$} seeds {:<8} {what} {} {}  {}{mark}",
            g.arm,
            g.seeds.join(","),
            signed(&g.spl),
            bracket(&g.spl_seed_t),
            verdict(&wider(&g.spl, &g.spl_seed_t)),
        )?;
    }
    Ok(())
}

/// An interval alone, signs shown (`[n/a]` below two seeds).
fn bracket(m: &MeanCi) -> String {
    if m.lo.is_nan() {
        "[n/a]".to_owned()
    } else {
        format!("[{:+.3}, {:+.3}]", m.lo, m.hi)
    }
}

/// A difference with its interval, signs shown.
fn signed(m: &MeanCi) -> String {
    format!("{:+.3} [{:+.3}, {:+.3}]", m.mean, m.lo, m.hi)
}
