//! `pneuflutter boundary MODEL [--dc LIST] [--criterion paper] [--friction|--no-friction|
//! --both-friction] [--json] [--out DIR]`: the nonlinear flutter velocity vs duty cycle
//! ([`pneuflutter::analysis::boundary`]), duty cycles in parallel with a progress bar; rows
//! stream to `DIR/boundary.partial.csv` as they finish and `boundary.csv` is written
//! atomically at the end.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use pneuflutter::analysis::boundary::{
    self as lib, BoundaryNames, BoundaryReport, BoundaryRequest, FrictionCases,
};
use pneuflutter::output::write_records;
use pneuflutter::report::plot::Plot;
use pneuflutter::report::write_json;
use pneuflutter::system::AeroelasticSystem;

pub(crate) use pneuflutter::analysis::boundary::{
    BoundaryRow as Row, BoundarySearch as Search, departure_name,
};

/// Stability criterion of a boundary ([`lib::Criterion`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Criterion {
    /// The paper's: first beating response, 5 m/s then 1 m/s velocity steps.
    Paper,
    /// Perturbation difference of two runs, strobed once per PWM period and fitted by matrix
    /// pencil (the least stable Floquet multiplier from the signal); `σ = 0` bisected to
    /// `--tolerance`.
    Damping,
    /// Floquet multipliers of the periodic orbit: Newton shooting of the exact one-cycle map,
    /// exact (tangent) monodromy; `max|μ| = 1` bisected to `--tolerance` (with friction: the
    /// stick law, its tangent taking each step's stick or slip branch).
    Floquet,
}

impl From<Criterion> for lib::Criterion {
    fn from(c: Criterion) -> Self {
        match c {
            Criterion::Paper => Self::Paper,
            Criterion::Damping => Self::Damping,
            Criterion::Floquet => Self::Floquet,
        }
    }
}

#[derive(clap::Args)]
pub struct Args {
    /// Model file (TOML) with an [actuator] table.
    pub model: PathBuf,
    /// Duty cycles, percent, comma-separated (default 5, 10, …, 100 as in the paper's Fig 5); 0
    /// (no pulse) is the linear stability of the vented fin–gas equilibrium.
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    pub dc: Option<Vec<f64>>,
    /// Stability criterion.
    #[arg(long, value_enum, default_value = "paper")]
    pub criterion: Criterion,
    /// O-ring friction of Eq 16 with the model's f1, f2.
    #[arg(long, overrides_with_all = ["no_friction", "both_friction"])]
    pub friction: bool,
    /// No friction (the default).
    #[arg(long, overrides_with_all = ["friction", "both_friction"])]
    pub no_friction: bool,
    /// Both cases, without and with friction (the paper's Fig 5).
    #[arg(long, overrides_with_all = ["friction", "no_friction"])]
    pub both_friction: bool,
    /// First velocity of the search, m/s (default: the model's velocity_min_m_s).
    #[arg(long)]
    pub velocity_start: Option<f64>,
    /// Last velocity of the coarse search, m/s (default: the model's velocity_max_m_s).
    #[arg(long)]
    pub velocity_max: Option<f64>,
    /// Coarse and fine velocity steps, m/s (the paper: 5 and 1).
    #[arg(long, value_delimiter = ',', num_args = 2, default_values_t = [5.0, 1.0])]
    pub steps: Vec<f64>,
    /// Bisection tolerance of the damping criterion, m/s.
    #[arg(long, default_value_t = 0.05)]
    pub tolerance: f64,
    /// Simulated time of each run, with and without friction, s (default: the model's
    /// [analysis] duration_s, and friction_duration_s with friction).
    #[arg(long)]
    pub duration: Option<f64>,
    /// Structural time step, s (default: the model's [analysis] time_step_s).
    #[arg(long)]
    pub dt: Option<f64>,
    /// Initial fin pitch of every run, deg: the fin pitched at its hinge by a static hinge
    /// moment (on a free hinge, the rigid rotation) and released with the DC step (default: at
    /// rest, the paper's start). With a friction-damped fin the boundary can depend on it
    /// (docs/boundaries.md, "Amplitude dependence"); the paper and damping criteria, pulsed DCs.
    #[arg(long, allow_hyphen_values = true)]
    pub disturbance_deg: Option<f64>,
    /// Print the JSON summary on stdout (nothing else).
    #[arg(long)]
    pub json: bool,
    /// Write boundary.csv, runs.csv (paper) or evaluations.csv (damping), flutter_vs_dc.png/.svg
    /// and summary.json here.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Reuse the finished rows of an interrupted sweep (`--out DIR/boundary.partial.csv`), when
    /// it was written for the same model file and options (checked by a hash).
    #[arg(long, requires = "out")]
    pub resume: bool,
}

/// The CSV header: the row's field names.
pub(crate) fn header() -> String {
    let bytes =
        pneuflutter::output::records_csv::<Row>(Path::new("boundary.csv"), &[]).unwrap_or_default();
    String::from_utf8(bytes).unwrap_or_default()
}

/// One CSV line of a row (numbers in their shortest exact form, text quoted as needed).
pub(crate) fn csv_line(r: &Row) -> String {
    let mut w = csv::WriterBuilder::new()
        .has_headers(false)
        .from_writer(Vec::new());
    let _ = w.serialize(r);
    String::from_utf8(w.into_inner().unwrap_or_default()).unwrap_or_default()
}

/// FNV-1a (64 bit) of a byte string: the key that ties a partial sweep to its model and options.
pub(crate) fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// The first line of a partial stream `<command>.partial.csv`: the key of its model and options.
pub(crate) fn key_line(command: &str, key: u64) -> String {
    format!("# pneuflutter {command}.partial key={key:016x}\n")
}

/// The text of the partial stream `path` of `command`, when its first line carries `key`
/// (a stream of another model file or other options is refused, naming the file).
pub(crate) fn read_partial(path: &Path, command: &str, key: u64) -> Result<String> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("--resume: cannot read {}", path.display()))?;
    let expected = key_line(command, key);
    let first = text.lines().next().unwrap_or("");
    if first.trim_end() != expected.trim_end() {
        anyhow::bail!(
            "--resume: {} was written for another model file or other options (its first line is not `{}`); remove it, or run without --resume",
            path.display(),
            expected.trim_end()
        );
    }
    Ok(text)
}

/// The finished rows of `path` (without an error), when its key is `key`.
fn resumable_rows(path: &Path, key: u64) -> Result<Vec<Row>> {
    let text = read_partial(path, "boundary", key)?;
    let mut reader = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .from_reader(text.as_bytes());
    let records: Vec<csv::Result<Row>> = reader.deserialize::<Row>().collect();
    let last = records.len().saturating_sub(1);
    let mut rows = Vec::new();
    for (i, r) in records.into_iter().enumerate() {
        match r {
            Ok(row) if row.error.is_none() => rows.push(row),
            Ok(_) => {}
            // The last line may be cut by the interrupt: that duty cycle is computed again.
            Err(_) if i == last => {}
            Err(e) => anyhow::bail!("--resume: {} row {}: {e}", path.display(), i + 1),
        }
    }
    Ok(rows)
}

/// What a row says besides its velocity, for the text output ([`Row::note`], with the flags).
pub(crate) fn row_note(r: &Row) -> String {
    r.note("--duration", "--velocity-start")
}

/// Duty cycles given on the command line, checked (percent, −100 to 100, distinct); without
/// a list, 0, 5, …, 100.
pub(crate) fn duty_cycles(list: Option<&Vec<f64>>) -> Result<Vec<f64>> {
    let dcs = list
        .cloned()
        .unwrap_or_else(pneuflutter::analysis::boundary::all_duty_cycles);
    pneuflutter::analysis::checks::duty_cycles(&dcs, "--dc").map_err(anyhow::Error::msg)?;
    Ok(dcs)
}

/// A progress bar on a terminal (hidden under `--json`).
pub(crate) fn progress(len: usize, quiet: bool, what: &str) -> ProgressBar {
    let bar = if quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(len as u64)
    };
    bar.set_style(
        ProgressStyle::with_template(&format!(
            "{{msg}} [{{bar:30}}] {{pos}}/{{len}} {what} ({{elapsed}})"
        ))
        .expect("valid template"),
    );
    bar
}

/// An error and its causes on one line ([`super::new_causes`]).
pub(crate) fn error_text(e: &anyhow::Error) -> String {
    std::iter::once(e.to_string())
        .chain(super::new_causes(e))
        .collect::<Vec<_>>()
        .join(": ")
}

/// A duty cycle whose search failed ([`Row::failed`]), its reason also printed as a warning
/// unless `quiet`.
pub(crate) fn failed_row(dc_percent: f64, friction: bool, e: &anyhow::Error, quiet: bool) -> Row {
    let row = Row::failed(dc_percent, friction, error_text(e));
    if !quiet {
        warn(&row);
    }
    row
}

/// The warning of a failed row.
fn warn(r: &Row) {
    if let Some(e) = &r.error {
        eprintln!("warning: DC {} %: {e}", r.dc_percent);
    }
}

/// One duty cycle's boundary as a row ([`lib::boundary_row`]).
pub(crate) fn boundary_row(
    sys: &AeroelasticSystem,
    dc_percent: f64,
    criterion: Criterion,
    friction: bool,
    s: &Search,
) -> Row {
    lib::boundary_row(sys, dc_percent, criterion.into(), friction, s)
}

pub fn run(a: Args) -> Result<()> {
    let model = super::load_model(&a.model)?;
    let request = BoundaryRequest {
        dc_percent: a.dc.clone(),
        criterion: a.criterion.into(),
        friction: if a.both_friction {
            FrictionCases::Both
        } else if a.friction && !a.no_friction {
            FrictionCases::On
        } else {
            FrictionCases::Off
        },
        velocity_start_m_s: a.velocity_start,
        velocity_max_m_s: a.velocity_max,
        steps_m_s: Some((a.steps[0], a.steps[1])),
        tolerance_m_s: Some(a.tolerance),
        duration_s: a.duration,
        time_step_s: a.dt,
        disturbance_deg: a.disturbance_deg,
        names: BoundaryNames::FLAGS,
    };
    let plan = lib::plan(&model, &request)?;
    let s = plan.search;

    // The partial stream's key: the model file's bytes and every option that shapes a row.
    let key = {
        let mut bytes = std::fs::read(&a.model)
            .with_context(|| format!("cannot read {}", a.model.display()))?;
        let options = format!(
            "{:?}",
            (
                a.criterion,
                &plan.cases,
                s.start_m_s,
                s.max_m_s,
                s.coarse_m_s,
                s.fine_m_s,
                s.tolerance_m_s,
                s.duration_s,
                s.friction_duration_s,
                s.time_step_s,
                s.disturbance_deg,
                env!("CARGO_PKG_VERSION")
            )
        );
        bytes.extend_from_slice(options.as_bytes());
        fnv1a(&bytes)
    };
    let mut resumed: Vec<Row> = Vec::new();
    let stream = match &a.out {
        Some(dir) => {
            std::fs::create_dir_all(dir)
                .with_context(|| format!("cannot create {}", dir.display()))?;
            let path = dir.join("boundary.partial.csv");
            if a.resume && path.exists() {
                resumed = resumable_rows(&path, key)?;
                if !a.json {
                    eprintln!(
                        "resuming: {} finished rows from {}",
                        resumed.len(),
                        path.display()
                    );
                }
            } else if a.resume && !a.json {
                eprintln!("--resume: no {} yet; computing every row", path.display());
            }
            let mut f = if a.resume && path.exists() {
                std::fs::OpenOptions::new().append(true).open(&path)
            } else {
                std::fs::File::create(&path)
            }
            .with_context(|| format!("cannot open {}", path.display()))?;
            if resumed.is_empty() {
                // A fresh stream (an existing one with no finished rows is started over).
                f = std::fs::File::create(&path)
                    .with_context(|| format!("cannot create {}", path.display()))?;
                f.write_all(key_line("boundary", key).as_bytes())?;
                f.write_all(header().as_bytes())?;
            }
            Some(Mutex::new(f))
        }
        None => None,
    };
    let bar = progress(
        plan.len() - resumed.len().min(plan.len()),
        a.json,
        "duty cycles",
    );
    bar.set_message(format!("{} boundary", plan.criterion.name()));
    let on_row = |row: &Row| {
        if let Some(f) = &stream {
            let mut f = f.lock().expect("stream lock");
            // Streaming is best effort: the final boundary.csv is written atomically.
            let _ = f.write_all(csv_line(row).as_bytes());
            let _ = f.flush();
        }
        if !a.json {
            warn(row);
        }
        bar.inc(1);
    };
    let report = plan.run(&model, &resumed, &on_row)?;
    bar.finish_and_clear();
    if let Some(dir) = &a.out {
        write_outputs(dir, &report, &plan.cases)?;
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_human(&report.boundary, report.wall_time_s);
    }
    all_resolved(&a.model, report.boundary.iter())
}

/// Exit status of a command that wrote its table: an error when any row is unresolved (a
/// failed search, or unstable from the first velocity analysed), after the table is out.
pub(crate) fn all_resolved<'a>(
    model: &Path,
    rows: impl ExactSizeIterator<Item = &'a Row>,
) -> Result<()> {
    let total = rows.len();
    let failed = rows.filter(|r| r.unresolved()).count();
    if failed > 0 {
        anyhow::bail!(
            "{}: {failed} of {total} boundaries unresolved (a failed search, or unstable from the first velocity analysed); the table has the reason per row",
            model.display()
        );
    }
    Ok(())
}

fn write_outputs(dir: &Path, s: &BoundaryReport, cases: &[bool]) -> Result<()> {
    write_records(&dir.join("boundary.csv"), &s.boundary)?;
    let d = &s.details;
    match s.criterion {
        lib::Criterion::Paper => write_records(&dir.join("runs.csv"), &d.paper_runs)?,
        lib::Criterion::Floquet => write_records(&dir.join("evaluations.csv"), &d.floquet)?,
        lib::Criterion::Damping => write_records(&dir.join("evaluations.csv"), &d.damping)?,
    }
    let mut plot = Plot::new(
        &format!(
            "{}: nonlinear flutter velocity vs DC ({})",
            s.model,
            s.criterion.title()
        ),
        "duty cycle (%)",
        "flutter velocity (m/s)",
    );
    for &friction in cases {
        let rows: Vec<&Row> = s
            .boundary
            .iter()
            .filter(|r| r.friction == friction)
            .collect();
        let pts: Vec<(f64, f64)> = rows
            .iter()
            .filter_map(|r| r.flutter_velocity_m_s.map(|u| (r.dc_percent, u)))
            .collect();
        // DCs stable over the whole search have no point: the legend says how many.
        let stable = rows
            .iter()
            .filter(|r| r.flutter_velocity_m_s.is_none() && r.error.is_none())
            .count();
        let case = if friction { "friction" } else { "no friction" };
        let label = if stable > 0 {
            format!(
                "{case} (no flutter up to {:.0} m/s at {stable} of {} DCs)",
                s.velocity_max_m_s,
                rows.len()
            )
        } else {
            case.to_string()
        };
        plot = plot.line(&label, pts);
    }
    plot.write(&dir.join("flutter_vs_dc"))?;
    write_json(&dir.join("summary.json"), s)?;
    let _ = std::fs::remove_file(dir.join("boundary.partial.csv"));
    Ok(())
}

fn print_human(rows: &[Row], wall: f64) {
    println!("DC (%)  friction  flutter (m/s)  frequency (Hz)  response   simulations");
    for r in rows {
        println!(
            "{:6.1}  {:8}  {:>13}  {:>14}  {:9}  {:4}{}",
            r.dc_percent,
            if r.friction { "on" } else { "off" },
            r.flutter_velocity_m_s
                .map_or("none".into(), |u| format!("{u:.1}")),
            r.frequency_hz.map_or("-".into(), |f| format!("{f:.1}")),
            r.response_at_boundary
                .as_deref()
                .or(r.departure.as_deref())
                .unwrap_or(if r.flutter_velocity_m_s.is_some() {
                    "σ = 0"
                } else if r.at_sweep_start {
                    "unstable"
                } else if r.limit.is_some() {
                    "no flutter"
                } else {
                    "stable"
                }),
            r.simulations,
            row_note(r)
        );
    }
    println!("{} boundaries in {wall:.2} s", rows.len());
}

/// The search range flags of `study` and `envelope`, over every variant's model.
#[derive(clap::Args, Debug, Clone, Copy)]
pub(crate) struct RangeFlags {
    /// First velocity of each search, m/s (default: the model's velocity_min_m_s).
    #[arg(long)]
    pub velocity_start: Option<f64>,
    /// Last velocity of each coarse search, m/s (default: the model's velocity_max_m_s).
    #[arg(long)]
    pub velocity_max: Option<f64>,
}

impl RangeFlags {
    /// `boundary`'s search for `model`, its range overridden by the flags.
    pub(crate) fn search(&self, model: &pneuflutter::model::Model) -> Search {
        let mut s = Search::of_model(model);
        s.start_m_s = self.velocity_start.unwrap_or(s.start_m_s);
        s.max_m_s = self.velocity_max.unwrap_or(s.max_m_s);
        s
    }

    /// The range checked against each model (as `boundary` checks its flags).
    pub(crate) fn check<'a>(
        &self,
        models: impl Iterator<Item = &'a pneuflutter::model::Model>,
    ) -> Result<()> {
        for m in models {
            let s = self.search(m);
            super::check_sweep(
                (s.start_m_s, s.max_m_s),
                (s.coarse_m_s, s.fine_m_s, s.tolerance_m_s),
                m,
            )?;
        }
        Ok(())
    }
}
