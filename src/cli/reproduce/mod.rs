//! `pneuflutter reproduce [--out DIR] [--json]`: the paper's Figs 2-11 regenerated from the
//! shipped models (`examples/clamped_fin.toml`, `examples/full_missile.toml`, built in), each as
//! PNG + SVG with its CSV, and `reproduce.md` / `reproduce.html`: every statement the paper's
//! text makes about a figure set against what this program measures (the statement, the paper's
//! value, ours, and whether it holds; where it does not, why, with the place in
//! docs/calibration.md that explains it).
//!
//! The figures are independent jobs run in parallel (each with its own parallel sweeps inside)
//! with a progress bar. Each measured value comes from the same library calls as the
//! commands: `simulate` (Figs 2-4, 10, 11), `boundary` (Fig 5; the paper's criterion with and
//! without friction, Floquet), `equivalent` (Figs 6, 7; Eq 17), `study` (Figs 8, 9).
//! A figure whose computation fails is reported as failed with its reason, and the command
//! then exits 1 after writing the report.

mod clamped;
mod missile;
mod page;
mod tailoring;

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use pneuflutter::model::Model;
use pneuflutter::report::{Plot, Table, write_json};
use pneuflutter::simulate::SimulationResult;
use rayon::prelude::*;
use serde::Serialize;

const CLAMPED: &str = include_str!("../../../examples/clamped_fin.toml");
const MISSILE: &str = include_str!("../../../examples/full_missile.toml");

#[derive(clap::Args)]
pub struct Args {
    /// Output directory: the figures (PNG + SVG, with their CSV), reproduce.md, reproduce.html
    /// and reproduce.json.
    #[arg(long, default_value = "reproduce")]
    out: PathBuf,
    /// Print the statements as JSON on stdout (no progress bar).
    #[arg(long)]
    json: bool,
}

/// Whether a statement of the paper holds in our results.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub(crate) enum Verdict {
    Holds,
    /// Holds in part (the statement has two halves, or holds in one reading of the paper).
    Partly,
    DoesNotHold,
}

impl Verdict {
    fn of(holds: bool) -> Self {
        if holds {
            Self::Holds
        } else {
            Self::DoesNotHold
        }
    }

    fn label(self) -> &'static str {
        match self {
            Self::Holds => "holds",
            Self::Partly => "partly",
            Self::DoesNotHold => "does not hold",
        }
    }
}

/// One statement of the paper's text about a figure, against our measurement.
#[derive(Debug, Clone, Serialize)]
pub(crate) struct Statement {
    pub statement: &'static str,
    pub paper: String,
    pub ours: String,
    pub verdict: Verdict,
    /// Why it does not hold (only when it does not), with its place in the docs.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub why: Option<&'static str>,
}

impl Statement {
    fn new(
        statement: &'static str,
        paper: impl Into<String>,
        ours: impl Into<String>,
        verdict: Verdict,
        why: &'static str,
    ) -> Self {
        Self {
            statement,
            paper: paper.into(),
            ours: ours.into(),
            verdict,
            why: (verdict != Verdict::Holds).then_some(why),
        }
    }
}

/// One figure: what it shows, its files (stems in the output directory) and its statements.
#[derive(Debug, Clone, Serialize)]
pub(crate) struct Figure {
    pub number: u32,
    pub title: String,
    /// Plot stems (`.png` and `.svg` beside each other).
    pub plots: Vec<String>,
    pub tables: Vec<String>,
    pub statements: Vec<Statement>,
    /// Why the figure could not be computed (then it has no statements).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// Wall time of the job that computed it (figures computed together share it), s.
    pub wall_time_s: f64,
}

impl Figure {
    fn new(number: u32, title: &str) -> Self {
        Self {
            number,
            title: title.to_string(),
            plots: Vec::new(),
            tables: Vec::new(),
            statements: Vec::new(),
            error: None,
            wall_time_s: 0.0,
        }
    }
}

/// The shipped models and the output directory, shared by the figure jobs.
pub(crate) struct Ctx {
    pub clamped: Model,
    pub clamped_table: toml::Table,
    pub missile: Model,
    pub missile_table: toml::Table,
    pub out: PathBuf,
}

impl Ctx {
    /// Write `table` as `<stem>.csv` and record it on `fig`.
    fn csv(&self, fig: &mut Figure, stem: &str, table: &Table) -> Result<()> {
        table.write_csv(&self.out.join(format!("{stem}.csv")))?;
        fig.tables.push(format!("{stem}.csv"));
        Ok(())
    }

    /// Write each run's history as `<stem>_<name>.csv` (runs stopped at a guard are shorter) and
    /// record them on `fig`.
    fn histories(
        &self,
        fig: &mut Figure,
        stem: &str,
        runs: &[(&str, &SimulationResult)],
    ) -> Result<()> {
        for (name, r) in runs {
            self.csv(fig, &format!("{stem}_{name}"), &history_table(r))?;
        }
        Ok(())
    }

    /// Write `plot` as `<stem>.png` / `.svg` and record it on `fig`.
    fn plot(&self, fig: &mut Figure, stem: &str, plot: &Plot) -> Result<()> {
        plot.write(&self.out.join(stem))?;
        fig.plots.push(stem.to_string());
        Ok(())
    }
}

/// The whole reproduction's summary (reproduce.json).
#[derive(Serialize)]
struct Summary<'a> {
    wall_time_s: f64,
    threads: usize,
    holds: usize,
    partly: usize,
    does_not_hold: usize,
    figures: &'a [Figure],
}

/// A job computes one or more figures (those that share their runs).
type Job = fn(&Ctx) -> Result<Vec<Figure>>;

/// A run's time history as a table: time, fin pitch and the two cylinder pressures.
fn history_table(r: &SimulationResult) -> Table {
    let mut t = Table::new(&["time_s", "fin_pitch_deg", "pressure_1_pa", "pressure_2_pa"]);
    let h = &r.history;
    for k in 0..h.time_s.len() {
        t.push(vec![
            h.time_s[k],
            h.fin_pitch_deg[k],
            h.pressure_pa[0][k],
            h.pressure_pa[1][k],
        ]);
    }
    t
}

/// A plot of fin-pitch histories.
pub(crate) fn history_plot(title: &str, runs: &[(&str, &SimulationResult)]) -> Plot {
    let mut p = Plot::new(title, "time (s)", "fin pitch (deg)");
    for (name, r) in runs {
        let h = &r.history;
        p = p.line(
            name,
            h.time_s
                .iter()
                .copied()
                .zip(h.fin_pitch_deg.iter().copied())
                .collect(),
        );
    }
    p
}

fn parse_builtin(text: &str, name: &str) -> Result<(Model, toml::Table)> {
    let path = Path::new(name);
    let model = pneuflutter::model::parse(text, path)?;
    let table: toml::Table = text
        .parse()
        .with_context(|| format!("{name}: not a TOML table"))?;
    Ok((model, table))
}

pub fn run(a: Args) -> Result<()> {
    let (clamped, clamped_table) = parse_builtin(CLAMPED, "built-in:examples/clamped_fin.toml")?;
    let (missile, missile_table) = parse_builtin(MISSILE, "built-in:examples/full_missile.toml")?;
    std::fs::create_dir_all(&a.out)
        .with_context(|| format!("cannot create {}", a.out.display()))?;
    let ctx = Ctx {
        clamped,
        clamped_table,
        missile,
        missile_table,
        out: a.out.clone(),
    };
    let jobs: [(&[(u32, &str)], Job); 8] = [
        (&[(2, clamped::FIG2)], clamped::fig2),
        (&[(3, clamped::FIG3)], clamped::fig3),
        (&[(4, clamped::FIG4)], clamped::fig4),
        (&[(5, clamped::FIG5), (6, clamped::FIG6)], clamped::figs5_6),
        (&[(7, clamped::FIG7)], clamped::fig7),
        (&[(8, tailoring::FIG8)], tailoring::fig8),
        (&[(9, tailoring::FIG9)], tailoring::fig9),
        (
            &[(10, missile::FIG10), (11, missile::FIG11)],
            missile::figs10_11,
        ),
    ];
    let bar = super::boundary::progress(jobs.len(), a.json, "figure jobs");
    bar.set_message("reproduce");
    let clock = Instant::now();
    let figures: Vec<Figure> = jobs
        .par_iter()
        .flat_map_iter(|&(numbers, job)| {
            let t = Instant::now();
            let mut figs = job(&ctx).unwrap_or_else(|e| {
                let why = super::boundary::error_text(&e);
                numbers
                    .iter()
                    .map(|&(n, title)| {
                        let mut f = Figure::new(n, title);
                        f.error = Some(why.clone());
                        f
                    })
                    .collect()
            });
            let seconds = t.elapsed().as_secs_f64();
            for f in &mut figs {
                f.wall_time_s = seconds;
            }
            bar.inc(1);
            figs
        })
        .collect();
    bar.finish_and_clear();
    let wall = clock.elapsed().as_secs_f64();
    let count = |v: Verdict| {
        figures
            .iter()
            .flat_map(|f| &f.statements)
            .filter(|s| s.verdict == v)
            .count()
    };
    let summary = Summary {
        wall_time_s: wall,
        threads: rayon::current_num_threads(),
        holds: count(Verdict::Holds),
        partly: count(Verdict::Partly),
        does_not_hold: count(Verdict::DoesNotHold),
        figures: &figures,
    };
    write_json(&a.out.join("reproduce.json"), &summary)?;
    let md = page::markdown(&figures, wall, summary.threads);
    pneuflutter::report::write_atomic(&a.out.join("reproduce.md"), md.as_bytes())?;
    pneuflutter::report::write_atomic(&a.out.join("reproduce.html"), page::html(&md).as_bytes())?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        for f in &figures {
            match &f.error {
                Some(e) => println!("Fig {:>2}: failed: {e}", f.number),
                None => {
                    let held = f
                        .statements
                        .iter()
                        .filter(|s| s.verdict == Verdict::Holds)
                        .count();
                    println!(
                        "Fig {:>2}: {held} of {} statements hold ({:.1} s)",
                        f.number,
                        f.statements.len(),
                        f.wall_time_s
                    );
                }
            }
        }
        println!(
            "{} hold, {} partly, {} do not; {} written in {wall:.1} s on {} threads",
            summary.holds,
            summary.partly,
            summary.does_not_hold,
            a.out.join("reproduce.md").display(),
            summary.threads
        );
    }
    let failed: Vec<String> = figures
        .iter()
        .filter(|f| f.error.is_some())
        .map(|f| format!("Fig {}", f.number))
        .collect();
    if !failed.is_empty() {
        anyhow::bail!(
            "{} could not be computed ({} says why)",
            failed.join(", "),
            a.out.join("reproduce.md").display()
        );
    }
    Ok(())
}
