//! Subcommands. Every analysis takes a model file; `--json` prints a machine-readable summary
//! on stdout (and nothing else there), `--out DIR` writes CSV tables, plots and `summary.json`.

use anyhow::Result;
use clap::{Arg, CommandFactory, FromArgMatches, Parser, Subcommand};
use pneuflutter::limits::{
    MAX_PITCH_STIFFNESS, MAX_VELOCITY_POINTS, PITCH_STIFFNESS_REASON, VELOCITY_POINTS_REASON, num,
};

mod atmosphere;
mod boundary;
mod envelope;
mod equivalent;
mod export;
mod flutter;
mod modes;
mod reproduce;
mod run;
mod run_nonlinear;
mod run_section;
mod section;
mod simulate;
mod study;

#[derive(Parser)]
#[command(
    name = "pneuflutter",
    version,
    about = "Flutter analysis of missile fins with nonlinear pneumatic actuators"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// The main job: modes, linear flutter, hinge-stiffness study, plots and report.md.
    Run(run::Args),
    /// Linear flutter by the root locus of the state-space A along the velocity.
    Flutter(flutter::Args),
    /// Coupled nonlinear time simulation with the pneumatic actuator (Eq 9-16).
    Simulate(simulate::Args),
    /// Nonlinear flutter velocity vs duty cycle from time marching (the paper's Fig 5).
    Boundary(boundary::Args),
    /// Equivalent linear system (Eq 17): springs from the steady P/V, linear flutter vs DC.
    Equivalent(equivalent::Args),
    /// The nonlinear flutter boundary over design variants: any numeric model key, varied.
    Study(study::Args),
    /// The flutter keep-out map: the nonlinear boundary over altitude × duty cycle.
    Envelope(envelope::Args),
    /// The paper's Figs 2-11 from the shipped models, with its statements checked (reproduce.md).
    Reproduce(reproduce::Args),
    /// Modal matrices, Q^R/Q^I, A, B, C, Phi, Gamma as CSV and .npy with index.json.
    Export(export::Args),
    /// The standard atmosphere (US-1976) at a geometric altitude.
    Atmosphere(atmosphere::Args),
    /// Normal modes of the model's structure.
    Modes(modes::Args),
}

pub fn run() -> Result<()> {
    let matches = Cli::command()
        .mut_subcommands(|c| c.mut_args(hardened))
        .get_matches();
    let cli = Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.exit());
    match cli.command {
        Command::Atmosphere(a) => atmosphere::run(a),
        Command::Modes(a) => modes::run(a),
        Command::Run(a) => run::run(a),
        Command::Flutter(a) => flutter::run(a),
        Command::Export(a) => export::run(a),
        Command::Simulate(a) => simulate::run(a),
        Command::Boundary(a) => boundary::run(a),
        Command::Equivalent(a) => equivalent::run(a),
        Command::Study(a) => study::run(a),
        Command::Envelope(a) => envelope::run(a),
        Command::Reproduce(a) => reproduce::run(a),
    }
}

/// The causes of `e` that its message does not already quote ([`pneuflutter::errors`]).
pub(crate) fn new_causes(e: &anyhow::Error) -> Vec<String> {
    pneuflutter::errors::new_causes(e.as_ref())
}

/// Load and validate a model file (the error names the file, the key and what is allowed).
pub(crate) fn load_model(path: &std::path::Path) -> Result<pneuflutter::model::Model> {
    let model = pneuflutter::model::load(path)?;
    for w in model.warnings() {
        eprintln!("warning: {w}");
    }
    Ok(model)
}

/// A hinge spring given on the command line must be finite and non-negative.
pub(crate) fn check_pitch_stiffness(k: Option<f64>) -> Result<()> {
    pneuflutter::limits::pitch_stiffness(k, "--pitch-stiffness").map_err(anyhow::Error::msg)
}

/// The flag policy of every subcommand, applied here in one place: a number flag takes a
/// value starting with `-` (`--velocity -1` is a value, refused by its range check, not an
/// unknown flag `-1`); a real-number flag is finite (`nan`, `inf` are refused when parsed, with
/// the flag's name); `--velocity-points` and `--pitch-stiffness` are bounded
/// ([`VELOCITY_POINTS_REASON`], [`PITCH_STIFFNESS_REASON`]).
fn hardened(arg: Arg) -> Arg {
    use std::any::TypeId;
    if !arg.get_action().takes_values() {
        return arg;
    }
    let ty = arg.get_value_parser().type_id();
    let numeric = [
        TypeId::of::<f64>(),
        TypeId::of::<usize>(),
        TypeId::of::<u64>(),
        TypeId::of::<i64>(),
    ]
    .iter()
    .any(|t| ty == *t);
    if !numeric {
        return arg;
    }
    // Hyphen values, not only clap's negative numbers: `-1e-300` does not read as a number to
    // clap and was taken for the short flag `-1`.
    let arg = arg.allow_hyphen_values(true);
    match arg.get_id().as_str() {
        "velocity_points" if ty == TypeId::of::<usize>() => arg.value_parser(velocity_points),
        "pitch_stiffness" if ty == TypeId::of::<f64>() => arg.value_parser(pitch_stiffness),
        _ if ty == TypeId::of::<f64>() => arg.value_parser(finite),
        _ => arg,
    }
}

/// A finite real number.
fn finite(s: &str) -> Result<f64, String> {
    let v: f64 = s.trim().parse().map_err(|_| "not a number".to_string())?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err("allowed is a finite number".into())
    }
}

/// A number of sweep velocities, 3 to [`MAX_VELOCITY_POINTS`].
fn velocity_points(s: &str) -> Result<usize, String> {
    let n: usize = s
        .trim()
        .parse()
        .map_err(|_| "not a non-negative integer".to_string())?;
    if (3..=MAX_VELOCITY_POINTS).contains(&n) {
        Ok(n)
    } else {
        Err(format!(
            "allowed is an integer from 3 to {MAX_VELOCITY_POINTS} ({VELOCITY_POINTS_REASON})"
        ))
    }
}

/// A hinge spring, 0 to [`MAX_PITCH_STIFFNESS`] N·m/rad.
fn pitch_stiffness(s: &str) -> Result<f64, String> {
    let k = finite(s)?;
    if (0.0..=MAX_PITCH_STIFFNESS).contains(&k) {
        Ok(k)
    } else {
        Err(format!(
            "allowed is a stiffness ≥ 0 and ≤ {} N·m/rad ({PITCH_STIFFNESS_REASON})",
            num(MAX_PITCH_STIFFNESS)
        ))
    }
}

/// The velocity range, steps and tolerance of a boundary search, by its flags
/// ([`pneuflutter::analysis::checks::sweep`]).
pub(crate) fn check_sweep(
    range: (f64, f64),
    steps: (f64, f64, f64),
    model: &pneuflutter::model::Model,
) -> Result<()> {
    pneuflutter::analysis::checks::sweep(
        range,
        steps,
        model,
        &pneuflutter::analysis::checks::SearchNames::FLAGS,
    )
    .map_err(anyhow::Error::msg)
}
