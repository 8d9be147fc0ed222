//! `pneuflutter boundary MODEL [--dc LIST] [--criterion paper] [--friction|--no-friction|
//! --both-friction] [--json] [--out DIR]`: the nonlinear flutter velocity vs duty cycle by the
//! paper's protocol (Fig 5), duty cycles in parallel with a progress bar; rows stream to
//! `DIR/boundary.partial.csv` as they finish and `boundary.csv` is written atomically at the end.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use pneuflutter::boundary::equilibrium::{EquilibriumBoundary, vented_boundary};
use pneuflutter::boundary::floquet::{
    FloquetBoundary, FloquetOptions, FloquetProtocol, floquet_boundary,
};
use pneuflutter::boundary::{
    BisectionProtocol, DampingBoundary, DampingOptions, PaperBoundary, PaperProtocol,
    damping_boundary, paper_boundary, sweep_duty_cycles,
};
use pneuflutter::report::plot::Plot;
use pneuflutter::report::{write_atomic, write_json};
use pneuflutter::simulate::{SimulationOptions, options_for_model};
use pneuflutter::stability::floquet::Departure;
use pneuflutter::system::AeroelasticSystem;
use serde::Serialize;

/// Stability criterion of a boundary.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Criterion {
    /// The paper's: first beating response, 5 m/s then 1 m/s velocity steps.
    Paper,
    /// Perturbation difference of two runs, strobed once per PWM period and fitted by matrix
    /// pencil (the least stable Floquet multiplier from the signal); `σ = 0` bisected to
    /// `--tolerance`.
    Damping,
    /// Floquet multipliers of the periodic orbit: Newton shooting of the exact one-cycle map,
    /// finite-difference monodromy; `max|μ| = 1` bisected to `--tolerance` (with friction: the
    /// stick law, its tangent taking each step's stick or slip branch).
    Floquet,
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
    /// Simulated time of each run, s (default: the model's [analysis] duration_s).
    #[arg(long)]
    pub duration: Option<f64>,
    /// Structural time step, s (default: the model's [analysis] time_step_s).
    #[arg(long)]
    pub dt: Option<f64>,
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

/// One row of the output (`boundary` array of the JSON, a line of boundary.csv).
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
pub struct Row {
    pub dc_percent: f64,
    pub friction: bool,
    pub flutter_velocity_m_s: Option<f64>,
    pub frequency_hz: Option<f64>,
    pub response_at_boundary: Option<String>,
    /// Highest velocity found stable below the boundary (paper: converging; damping: the stable
    /// end of the final bracket), m/s.
    pub last_stable_m_s: Option<f64>,
    /// True when the first analysable velocity already fluttered: no stable velocity below it,
    /// so no flutter velocity (see `unstable_from_m_s`).
    pub at_sweep_start: bool,
    /// With `at_sweep_start`: the lowest velocity found unstable, m/s.
    pub unstable_from_m_s: Option<f64>,
    /// The highest velocity below the boundary (or up to the maximum, without one) where the
    /// run ended at a limit instead of a flutter statement, m/s, and that limit
    /// (`static_limit`: the steady hinge moment drives the fin past the pitch guard;
    /// `stroke_limit`: a piston bottoms out; `undetermined`).
    pub limit_up_to_m_s: Option<f64>,
    pub limit: Option<String>,
    pub simulations: usize,
    /// Floquet: how the dominant multiplier leaves the unit circle (plus_one, minus_one,
    /// complex_pair).
    pub departure: Option<String>,
    /// Floquet: the dominant multiplier's frequency folded into [0, f_p/2], Hz.
    pub folded_frequency_hz: Option<f64>,
    /// Why the search failed at this duty cycle (the row then has no velocity).
    pub error: Option<String>,
}

impl From<&PaperBoundary> for Row {
    fn from(b: &PaperBoundary) -> Self {
        Self {
            dc_percent: b.dc_percent,
            friction: b.friction,
            flutter_velocity_m_s: b.flutter_velocity_m_s,
            frequency_hz: b.frequency_hz,
            response_at_boundary: b.response_at_boundary.map(|r| r.name().to_string()),
            last_stable_m_s: b.last_converging_m_s,
            at_sweep_start: b.at_sweep_start,
            unstable_from_m_s: b.unstable_from_m_s,
            limit_up_to_m_s: b.limit_up_to_m_s,
            limit: b.limit_outcome.map(|r| r.name().to_string()),
            simulations: b.runs.len(),
            departure: None,
            folded_frequency_hz: None,
            error: None,
        }
    }
}

impl From<&DampingBoundary> for Row {
    fn from(b: &DampingBoundary) -> Self {
        Self {
            dc_percent: b.dc_percent,
            friction: b.friction,
            flutter_velocity_m_s: b.flutter_velocity_m_s,
            frequency_hz: b.frequency_hz,
            response_at_boundary: None,
            last_stable_m_s: b.bracket_m_s.map(|(a, _)| a),
            at_sweep_start: b.at_sweep_start,
            unstable_from_m_s: b.unstable_from_m_s,
            limit_up_to_m_s: b.limit_up_to_m_s,
            limit: b.limit_outcome.map(|r| r.name().to_string()),
            // Three runs per point: up to the window, then the reference and the perturbed continuation.
            simulations: 3 * b.evaluations.len(),
            departure: None,
            folded_frequency_hz: None,
            error: None,
        }
    }
}

impl From<&EquilibriumBoundary> for Row {
    fn from(b: &EquilibriumBoundary) -> Self {
        Self {
            dc_percent: 0.0,
            friction: false,
            flutter_velocity_m_s: b.flutter_velocity_m_s,
            frequency_hz: b.frequency_hz,
            response_at_boundary: Some("vented_equilibrium".into()),
            last_stable_m_s: b.bracket_m_s.map(|(a, _)| a),
            at_sweep_start: b.at_sweep_start,
            unstable_from_m_s: b.unstable_from_m_s,
            limit_up_to_m_s: None,
            limit: None,
            simulations: 0,
            departure: None,
            folded_frequency_hz: None,
            error: None,
        }
    }
}

/// The snake_case name of a departure, as in the JSON and CSV outputs.
pub(crate) fn departure_name(d: Departure) -> &'static str {
    match d {
        Departure::PlusOne => "plus_one",
        Departure::MinusOne => "minus_one",
        Departure::ComplexPair => "complex_pair",
    }
}

impl From<&FloquetBoundary> for Row {
    fn from(b: &FloquetBoundary) -> Self {
        Self {
            dc_percent: b.dc_percent,
            friction: b.friction,
            flutter_velocity_m_s: b.flutter_velocity_m_s,
            frequency_hz: b.frequency_hz,
            response_at_boundary: None,
            last_stable_m_s: b.bracket_m_s.map(|(a, _)| a),
            at_sweep_start: b.at_sweep_start,
            unstable_from_m_s: b.unstable_from_m_s,
            limit_up_to_m_s: b.limit_up_to_m_s,
            limit: b.limit_outcome.map(|r| r.name().to_string()),
            simulations: b.evaluations.iter().map(|e| e.map_evaluations).sum(),
            departure: b.departure.map(|d| departure_name(d).to_string()),
            folded_frequency_hz: b.folded_frequency_hz,
            error: None,
        }
    }
}

#[derive(Serialize)]
struct Summary<'a> {
    model: &'a str,
    criterion: Criterion,
    velocity_start_m_s: f64,
    velocity_max_m_s: f64,
    coarse_step_m_s: f64,
    fine_step_m_s: f64,
    duration_s: f64,
    time_step_s: f64,
    wall_time_s: f64,
    boundary: &'a [Row],
}

/// The CSV header: the row's field names.
pub(crate) fn header() -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    let _ = w.serialize(failed_row(0.0, false, &anyhow::anyhow!(""), true));
    let text = String::from_utf8(w.into_inner().unwrap_or_default()).unwrap_or_default();
    text.lines()
        .next()
        .map_or(String::new(), |l| format!("{l}\n"))
}

/// One CSV line of a row (numbers in their shortest exact form, text quoted as needed).
pub(crate) fn csv_line(r: &Row) -> String {
    let mut w = csv::WriterBuilder::new()
        .has_headers(false)
        .from_writer(Vec::new());
    let _ = w.serialize(r);
    String::from_utf8(w.into_inner().unwrap_or_default()).unwrap_or_default()
}

fn opt(v: Option<f64>) -> String {
    v.map_or(String::new(), |v| format!("{v:.6}"))
}

/// FNV-1a (64 bit) of a byte string: the key that ties a partial sweep to its model and options.
pub(crate) fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// The first line of `boundary.partial.csv`.
fn partial_key_line(key: u64) -> String {
    key_line("boundary", key)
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

/// What a row says besides its velocity, for the text output: where the search met a limit,
/// and why a row has no velocity.
pub(crate) fn row_note(r: &Row) -> String {
    let mut note = String::new();
    if let (Some(u), Some(kind)) = (r.limit_up_to_m_s, r.limit.as_deref()) {
        note.push_str(&format!("  {} up to {u:.1} m/s", kind.replace('_', " ")));
    }
    if r.at_sweep_start {
        let u = r.unstable_from_m_s.unwrap_or(f64::NAN);
        note.push_str(&match r.limit.as_deref() {
            Some("undetermined") => format!(
                "  (unstable from {u:.1} m/s; the runs below were undetermined, their transient outlasting the run: lengthen --duration; no boundary)"
            ),
            Some(_) => format!(
                "  (unstable from {u:.1} m/s, the first velocity above the limit: flutter sets in where the fin cannot be trimmed; no boundary)"
            ),
            None => format!(
                "  (unstable from {u:.1} m/s, the first velocity analysed: the boundary lies below it; lower --velocity-start)"
            ),
        });
    } else if r.limit.as_deref() == Some("undetermined") {
        note.push_str(
            "  (undetermined runs: their transient outlasts the run; lengthen --duration)",
        );
    }
    note
}

/// A row without an answer: its search failed, or found no stable velocity below instability.
fn unresolved(r: &Row) -> bool {
    r.error.is_some() || r.at_sweep_start
}

/// Duty cycles given on the command line, checked (percent, −100 to 100).
pub(crate) fn duty_cycles(list: Option<&Vec<f64>>) -> Result<Vec<f64>> {
    let dcs = list
        .cloned()
        .unwrap_or_else(|| (0..=20).map(|k| 5.0 * k as f64).collect());
    if dcs.is_empty() {
        anyhow::bail!("--dc: allowed is a comma-separated list of duty cycles, percent");
    }
    super::check_distinct_duty_cycles(&dcs)?;
    for &d in &dcs {
        if !(d.is_finite() && (-100.0..=100.0).contains(&d)) {
            anyhow::bail!(
                "--dc {d}: allowed is a duty cycle 0-100 % (negative, down to -100, drives cylinder 2)"
            );
        }
    }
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

/// Boundaries at `dcs` (percent) in parallel by `boundary`, streaming each finished row to
/// `stream` (if any) and ticking `bar`.
pub(crate) fn boundaries<T, E>(
    dcs: &[f64],
    boundary: impl Fn(f64) -> Result<T, E> + Sync,
    stream: Option<&Mutex<std::fs::File>>,
    bar: &ProgressBar,
) -> Vec<Result<T>>
where
    T: Send,
    for<'a> &'a T: Into<Row>,
    E: Send + Sync + std::error::Error + 'static,
{
    let fractions: Vec<f64> = dcs.iter().map(|d| d / 100.0).collect();
    let results = sweep_duty_cycles(&fractions, boundary, |r| {
        if let (Ok(b), Some(f)) = (r, stream) {
            let mut f = f.lock().expect("stream lock");
            // Streaming is best effort: the final boundary.csv is written atomically.
            let _ = f.write_all(csv_line(&b.into()).as_bytes());
            let _ = f.flush();
        }
        bar.inc(1);
    });
    results
        .into_iter()
        .zip(dcs)
        .map(|(r, d)| r.with_context(|| format!("boundary at DC {d} %")))
        .collect()
}

/// The duty cycles of one friction case still to compute, and where their rows stream.
struct Sweep<'a> {
    todo: &'a [f64],
    friction: bool,
    quiet: bool,
    stream: Option<&'a Mutex<std::fs::File>>,
    bar: &'a ProgressBar,
}

impl Sweep<'_> {
    /// The boundaries of `todo` by `boundary`, in parallel, appended to `rows` (a failed DC as a
    /// failed row) with their per-evaluation detail lines by `lines`.
    fn rows<T, E>(
        &self,
        boundary: impl Fn(f64) -> Result<T, E> + Sync,
        lines: impl Fn(&T) -> String,
        rows: &mut Vec<Row>,
        details: &mut String,
    ) where
        T: Send,
        for<'a> &'a T: Into<Row>,
        E: Send + Sync + std::error::Error + 'static,
    {
        let all = boundaries(self.todo, boundary, self.stream, self.bar);
        for (b, &dc) in all.iter().zip(self.todo) {
            match b {
                Ok(b) => {
                    rows.push(b.into());
                    details.push_str(&lines(b));
                }
                Err(e) => rows.push(failed_row(dc, self.friction, e, self.quiet)),
            }
        }
    }
}

/// An error and its causes on one line ([`super::new_causes`]).
pub(crate) fn error_text(e: &anyhow::Error) -> String {
    std::iter::once(e.to_string())
        .chain(super::new_causes(e))
        .collect::<Vec<_>>()
        .join(": ")
}

/// A duty cycle whose search failed: kept in the table (no velocity) with the reason, so one
/// degenerate point does not lose the rest of the sweep.
pub(crate) fn failed_row(dc_percent: f64, friction: bool, e: &anyhow::Error, quiet: bool) -> Row {
    if !quiet {
        eprintln!("warning: DC {dc_percent} %: {}", error_text(e));
    }
    Row {
        dc_percent,
        friction,
        flutter_velocity_m_s: None,
        frequency_hz: None,
        response_at_boundary: Some("failed".into()),
        last_stable_m_s: None,
        at_sweep_start: false,
        unstable_from_m_s: None,
        limit_up_to_m_s: None,
        limit: None,
        simulations: 0,
        departure: None,
        folded_frequency_hz: None,
        error: Some(error_text(e)),
    }
}

/// The paper-criterion boundaries at `dcs` (percent).
pub(crate) fn paper_boundaries(
    sys: &AeroelasticSystem,
    dcs: &[f64],
    protocol: &PaperProtocol,
    stream: Option<&Mutex<std::fs::File>>,
    bar: &ProgressBar,
) -> Result<Vec<PaperBoundary>> {
    boundaries(dcs, |dc| paper_boundary(sys, dc, protocol), stream, bar)
        .into_iter()
        .collect()
}

pub fn run(a: Args) -> Result<()> {
    let model = super::load_model(&a.model)?;
    if model.actuator.is_none() {
        anyhow::bail!(
            "{}: the model has no [actuator] table; boundary needs the pneumatic actuator",
            a.model.display()
        );
    }
    let dcs = match &a.dc {
        Some(list) => duty_cycles(Some(list))?,
        None => (1..=20).map(|k| 5.0 * k as f64).collect(),
    };
    let duration = a.duration.unwrap_or(model.analysis.duration_s);
    let dt = a.dt.unwrap_or(model.analysis.time_step_s);
    let period = 1.0 / model.actuator.map_or(25.0, |s| s.pwm_frequency_hz);
    if !(duration.is_finite() && duration >= 8.0 * period) {
        anyhow::bail!(
            "--duration {duration}: allowed is at least 8 PWM periods ({:.3} s): the classifier reads the envelope over the second half of each run",
            8.0 * period
        );
    }
    if !(dt.is_finite() && dt > 0.0 && dt < duration) {
        anyhow::bail!("--dt {dt}: allowed is a finite time step > 0 s, shorter than the duration");
    }
    let (coarse, fine) = (a.steps[0], a.steps[1]);
    let start = a.velocity_start.unwrap_or(model.analysis.velocity_min_m_s);
    let max = a.velocity_max.unwrap_or(model.analysis.velocity_max_m_s);
    super::check_run_length(duration, dt)?;
    super::check_sweep((start, max), (coarse, fine, a.tolerance), &model)?;
    let cases: Vec<bool> = if a.both_friction {
        vec![false, true]
    } else {
        vec![a.friction && !a.no_friction]
    };
    let sys = AeroelasticSystem::build(&model, Some(0.0))
        .with_context(|| format!("{}: cannot build the aeroelastic system", a.model.display()))?;

    // The partial stream's key: the model file's bytes and every option that shapes a row.
    let key = {
        let mut bytes = std::fs::read(&a.model)
            .with_context(|| format!("cannot read {}", a.model.display()))?;
        let options = format!(
            "{:?}",
            (
                a.criterion,
                &cases,
                start,
                max,
                coarse,
                fine,
                a.tolerance,
                duration,
                dt,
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
                f.write_all(partial_key_line(key).as_bytes())?;
                f.write_all(header().as_bytes())?;
            }
            Some(Mutex::new(f))
        }
        None => None,
    };
    let bar = progress(
        dcs.len() * cases.len() - resumed.len().min(dcs.len() * cases.len()),
        a.json,
        "duty cycles",
    );
    bar.set_message("paper-criterion boundary");
    let clock = std::time::Instant::now();
    let mut rows: Vec<Row> = Vec::new();
    let mut details = String::new();
    for &friction in &cases {
        let simulation = SimulationOptions {
            time_step_s: dt,
            duration_s: duration,
            friction,
            ..options_for_model(&model)
        };
        // Duty cycles of this case finished in the resumed stream are not computed again.
        let done = |d: f64| {
            resumed
                .iter()
                .find(|r| r.friction == friction && r.dc_percent == d)
                .cloned()
        };
        // DC 0 sends no pulse: its boundary is the vented equilibrium's linear stability, the
        // same for every criterion (src/boundary/equilibrium.rs).
        let mut vented: Option<Row> = None;
        if dcs.contains(&0.0) && done(0.0).is_none() {
            let row = if friction {
                Err(anyhow::anyhow!(
                    "DC 0 with friction: the fin rests in stiction, whose linearization is not defined; allowed without friction (--no-friction)"
                ))
            } else {
                vented_boundary(&sys, start, max, coarse, a.tolerance, &simulation)
                    .map(|b| Row::from(&b))
                    .context("boundary at DC 0 % (vented equilibrium)")
            };
            let row = row.unwrap_or_else(|e| failed_row(0.0, friction, &e, a.json));
            if let Some(f) = &stream {
                let mut f = f.lock().expect("stream lock");
                let _ = f.write_all(csv_line(&row).as_bytes());
                let _ = f.flush();
            }
            bar.inc(1);
            vented = Some(row);
        }
        let todo: Vec<f64> = dcs
            .iter()
            .copied()
            .filter(|&d| d != 0.0 && done(d).is_none())
            .collect();
        let mut computed: Vec<Row> = Vec::new();
        let sweep = Sweep {
            todo: &todo,
            friction,
            quiet: a.json,
            stream: stream.as_ref(),
            bar: &bar,
        };
        match a.criterion {
            Criterion::Paper => {
                let protocol = PaperProtocol {
                    velocity_start_m_s: start,
                    velocity_max_m_s: max,
                    coarse_step_m_s: coarse,
                    fine_step_m_s: fine,
                    simulation,
                };
                sweep.rows(
                    |dc| paper_boundary(&sys, dc, &protocol),
                    |b| {
                        b.runs
                            .iter()
                            .map(|r| {
                                format!(
                                    "{},{},{},{},{}\n",
                                    b.dc_percent,
                                    b.friction,
                                    r.velocity_m_s,
                                    r.response.name(),
                                    opt(r.envelope_growth_per_cycle)
                                )
                            })
                            .collect()
                    },
                    &mut computed,
                    &mut details,
                );
            }
            Criterion::Floquet => {
                let protocol = FloquetProtocol {
                    velocity_start_m_s: start,
                    velocity_max_m_s: max,
                    coarse_step_m_s: coarse,
                    tolerance_m_s: a.tolerance,
                    simulation,
                    floquet: FloquetOptions::default(),
                };
                sweep.rows(
                    |dc| floquet_boundary(&sys, dc, &protocol),
                    |b| {
                        b.evaluations
                            .iter()
                            .map(|e| {
                                format!(
                                    "{},{},{:.8},{:.8},{:.6},{},{:.3e},{}\n",
                                    b.dc_percent,
                                    e.velocity_m_s,
                                    e.largest_modulus,
                                    e.exponent_per_s,
                                    e.folded_frequency_hz,
                                    departure_name(e.departure),
                                    e.orbit_residual,
                                    e.map_evaluations
                                )
                            })
                            .collect()
                    },
                    &mut computed,
                    &mut details,
                );
            }
            Criterion::Damping => {
                let protocol = BisectionProtocol {
                    velocity_start_m_s: start,
                    velocity_max_m_s: max,
                    coarse_step_m_s: coarse,
                    tolerance_m_s: a.tolerance,
                    simulation,
                    damping: DampingOptions::default(),
                };
                sweep.rows(
                    |dc| damping_boundary(&sys, dc, &protocol),
                    |b| {
                        b.evaluations
                            .iter()
                            .map(|e| {
                                format!(
                                    "{},{},{},{:.8},{:.8},{},{}\n",
                                    b.dc_percent,
                                    b.friction,
                                    e.velocity_m_s,
                                    e.multiplier_modulus,
                                    e.growth_rate_per_s,
                                    opt(e.frequency_hz),
                                    opt(e.damping_ratio)
                                )
                            })
                            .collect()
                    },
                    &mut computed,
                    &mut details,
                );
            }
        }
        // The rows of this case in the order asked: resumed or just computed.
        let mut fresh = computed.into_iter();
        for &d in &dcs {
            match done(d) {
                Some(r) => rows.push(r),
                None if d == 0.0 => rows.extend(vented.clone()),
                None => rows.extend(fresh.next()),
            }
        }
    }
    bar.finish_and_clear();
    let wall = clock.elapsed().as_secs_f64();
    let summary = Summary {
        model: &model.name,
        criterion: a.criterion,
        velocity_start_m_s: start,
        velocity_max_m_s: max,
        coarse_step_m_s: coarse,
        fine_step_m_s: fine,
        duration_s: duration,
        time_step_s: dt,
        wall_time_s: wall,
        boundary: &rows,
    };
    if let Some(dir) = &a.out {
        write_outputs(dir, &summary, a.criterion, &details, &cases)?;
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        print_human(&rows, wall);
    }
    all_resolved(&a.model, rows.iter())
}

/// Exit status of a command that wrote its table: an error when any row is unresolved (a
/// failed search, or unstable from the first velocity analysed), after the table is out.
pub(crate) fn all_resolved<'a>(
    model: &Path,
    rows: impl ExactSizeIterator<Item = &'a Row>,
) -> Result<()> {
    let total = rows.len();
    let failed = rows.filter(|r| unresolved(r)).count();
    if failed > 0 {
        anyhow::bail!(
            "{}: {failed} of {total} boundaries unresolved (a failed search, or unstable from the first velocity analysed); the table has the reason per row",
            model.display()
        );
    }
    Ok(())
}

fn write_outputs(
    dir: &Path,
    s: &Summary,
    criterion: Criterion,
    details: &str,
    cases: &[bool],
) -> Result<()> {
    let mut text = header();
    for r in s.boundary {
        text.push_str(&csv_line(r));
    }
    write_atomic(&dir.join("boundary.csv"), text.as_bytes())?;
    let (name, header) = match criterion {
        Criterion::Paper => (
            "runs.csv",
            "dc_percent,friction,velocity_m_s,response,envelope_growth_per_cycle\n",
        ),
        Criterion::Floquet => (
            "evaluations.csv",
            "dc_percent,velocity_m_s,largest_multiplier_modulus,exponent_per_s,folded_frequency_hz,departure,orbit_residual,cycle_simulations\n",
        ),
        Criterion::Damping => (
            "evaluations.csv",
            "dc_percent,friction,velocity_m_s,multiplier_modulus,growth_rate_per_s,frequency_hz,damping_ratio\n",
        ),
    };
    write_atomic(&dir.join(name), format!("{header}{details}").as_bytes())?;
    let criterion_name = match criterion {
        Criterion::Paper => "paper criterion",
        Criterion::Damping => "damping criterion",
        Criterion::Floquet => "Floquet criterion",
    };
    let mut plot = Plot::new(
        &format!(
            "{}: nonlinear flutter velocity vs DC ({criterion_name})",
            s.model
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

/// The settings of one boundary search, as `boundary` takes them from its flags and the model.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Search {
    pub start_m_s: f64,
    pub max_m_s: f64,
    pub coarse_m_s: f64,
    pub fine_m_s: f64,
    pub tolerance_m_s: f64,
    pub duration_s: f64,
    pub time_step_s: f64,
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

impl Search {
    /// `boundary`'s defaults for `model`: its analysis sweep and run, 5 / 1 m/s steps, 0.05 m/s.
    pub(crate) fn of_model(model: &pneuflutter::model::Model) -> Self {
        Self {
            start_m_s: model.analysis.velocity_min_m_s,
            max_m_s: model.analysis.velocity_max_m_s,
            coarse_m_s: 5.0,
            fine_m_s: 1.0,
            tolerance_m_s: 0.05,
            duration_s: model.analysis.duration_s,
            time_step_s: model.analysis.time_step_s,
        }
    }
}

/// One duty cycle's boundary (percent) by `criterion` as a row, as `boundary` computes it (DC 0:
/// the vented equilibrium); a failed search is a failed row with its reason.
pub(crate) fn boundary_row(
    sys: &AeroelasticSystem,
    dc_percent: f64,
    criterion: Criterion,
    friction: bool,
    s: &Search,
) -> Row {
    let simulation = SimulationOptions {
        time_step_s: s.time_step_s,
        duration_s: s.duration_s,
        friction,
        ..options_for_model(&sys.model)
    };
    let dc = dc_percent / 100.0;
    let row: Result<Row> = if dc_percent == 0.0 {
        if friction {
            Err(anyhow::anyhow!(
                "DC 0 with friction: the fin rests in stiction, whose linearization is not defined; allowed without friction"
            ))
        } else {
            vented_boundary(
                sys,
                s.start_m_s,
                s.max_m_s,
                s.coarse_m_s,
                s.tolerance_m_s,
                &simulation,
            )
            .map(|b| Row::from(&b))
            .map_err(anyhow::Error::from)
        }
    } else {
        match criterion {
            Criterion::Paper => paper_boundary(
                sys,
                dc,
                &PaperProtocol {
                    velocity_start_m_s: s.start_m_s,
                    velocity_max_m_s: s.max_m_s,
                    coarse_step_m_s: s.coarse_m_s,
                    fine_step_m_s: s.fine_m_s,
                    simulation,
                },
            )
            .map(|b| Row::from(&b))
            .map_err(anyhow::Error::from),
            Criterion::Floquet => floquet_boundary(
                sys,
                dc,
                &FloquetProtocol {
                    velocity_start_m_s: s.start_m_s,
                    velocity_max_m_s: s.max_m_s,
                    coarse_step_m_s: s.coarse_m_s,
                    tolerance_m_s: s.tolerance_m_s,
                    simulation,
                    floquet: FloquetOptions::default(),
                },
            )
            .map(|b| Row::from(&b))
            .map_err(anyhow::Error::from),
            Criterion::Damping => damping_boundary(
                sys,
                dc,
                &BisectionProtocol {
                    velocity_start_m_s: s.start_m_s,
                    velocity_max_m_s: s.max_m_s,
                    coarse_step_m_s: s.coarse_m_s,
                    tolerance_m_s: s.tolerance_m_s,
                    simulation,
                    damping: DampingOptions::default(),
                },
            )
            .map(|b| Row::from(&b))
            .map_err(anyhow::Error::from),
        }
    };
    row.with_context(|| format!("boundary at DC {dc_percent} %"))
        .unwrap_or_else(|e| failed_row(dc_percent, friction, &e, true))
}
