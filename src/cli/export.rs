//! `pneuflutter export MODEL --velocity U --out DIR [--dt DT] [--format csv|op4|bdf]`: the
//! model's matrices at one flight point for other tools ([`pneuflutter::report::exporter`]).

use std::path::PathBuf;

use anyhow::Result;
use pneuflutter::report::exporter::{ExportFormat, ExportNames, ExportRequest, export};

#[derive(clap::Args)]
pub struct Args {
    /// Model file (TOML).
    model: PathBuf,
    /// Flight velocity, m/s (supersonic: piston theory).
    #[arg(long, allow_negative_numbers = true)]
    velocity: f64,
    /// Output directory.
    #[arg(long)]
    out: PathBuf,
    /// Time step of the discrete Φ, Γ, s (default: the model's analysis.time_step_s).
    #[arg(long, allow_negative_numbers = true)]
    dt: Option<f64>,
    /// Rotational spring holding the fin pitch, N·m/rad (overrides the model).
    #[arg(long, allow_negative_numbers = true)]
    pitch_stiffness: Option<f64>,
    /// Tabulate Q.qtab at the Mach numbers of these velocities, m/s (comma-separated,
    /// increasing, supersonic; `.qtab` version 2, interpolated in Mach by the modal model);
    /// default: the export velocity's Mach only (version 1, a fixed-Mach table).
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    table_velocities: Option<Vec<f64>>,
    /// `csv`: CSV and `.npy` per matrix with `index.json`, `modal_model.toml` and `Q.qtab`;
    /// `op4`: one Nastran OUTPUT4 text file `matrices.op4` (MHH, BHH, KHH, QHH and the
    /// state space) with `index.json` and a `modal_model.toml` that reads it; `bdf`: the
    /// finite-element fin as a Nastran SOL 103 deck `fin.bdf` (GRID, CQUAD4, PSHELL, MAT1, the
    /// hinge as RBE2 + SPC1; a `[structure.fin]` model only).
    #[arg(long, value_enum, default_value = "csv")]
    format: Format,
}

pub fn run(a: Args) -> Result<()> {
    let model = super::load_model(&a.model)?;
    let summary = export(
        &model,
        &ExportRequest {
            velocity_m_s: a.velocity,
            out: a.out,
            format: match a.format {
                Format::Csv => ExportFormat::Csv,
                Format::Op4 => ExportFormat::Op4,
                Format::Bdf => ExportFormat::Bdf,
            },
            time_step_s: a.dt,
            pitch_stiffness_nm_per_rad: a.pitch_stiffness,
            table_velocities_m_s: a.table_velocities,
            names: ExportNames::FLAGS,
        },
    )?;
    eprintln!("{}", summary.message);
    Ok(())
}

/// `--format`: CSV and `.npy` with a `.qtab`, one Nastran OP4 file, or the fin's bulk data.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum Format {
    Csv,
    Op4,
    Bdf,
}
