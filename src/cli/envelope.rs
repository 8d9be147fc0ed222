//! `pneuflutter envelope MODEL --altitudes LIST [--dc LIST] [--criterion floquet|paper|damping]
//! [--json] [--out DIR]`: the nonlinear flutter boundary over altitude × duty cycle, the flight
//! envelope's keep-out zone (the paper's conclusion: keep the fin from fluttering anywhere in
//! the envelope and under any command).
//!
//! Each altitude is the model file with `flight.altitude_m` set (validated like a model file;
//! the velocity sweep must stay supersonic there for piston theory). Each altitude × DC is one
//! `boundary` search, in parallel; each row gives the boundary as a velocity and a Mach number
//! (the speed of sound of that altitude) and the equivalent linear system's (Eq 17, the mean
//! `P/V` spring from a run at the boundary's stable end) for comparison. `--out` writes
//! envelope.csv, envelope.json and envelope.png/.svg: the flutter Mach against altitude, one
//! curve per DC and its equivalent-spring curve; the keep-out zone lies to the right of each
//! curve. A failed search is a row with its reason, and the command exits 1 after writing.

use std::path::PathBuf;

use anyhow::{Context, Result};
use pneuflutter::analysis::equivalent::{Spring, equivalent_boundary};
use pneuflutter::output::write_records;
use pneuflutter::report::plot::Plot;
use pneuflutter::report::write_json;
use pneuflutter::simulate::{SimulationOptions, options_for_model};
use pneuflutter::system::AeroelasticSystem;
use rayon::prelude::*;
use serde::Serialize;

use super::boundary::{Criterion, Row, boundary_row, duty_cycles};
use super::study::{set_key, variant_model};

/// Most altitudes of one envelope.
const MAX_ALTITUDES: usize = 200;

#[derive(clap::Args)]
pub struct Args {
    /// Model file (TOML) with an [actuator] table.
    pub model: PathBuf,
    /// Geometric altitudes, m, comma-separated.
    #[arg(
        long,
        value_delimiter = ',',
        required = true,
        allow_negative_numbers = true
    )]
    pub altitudes: Vec<f64>,
    /// Duty cycles, percent, comma-separated (default: the model's duty_cycle_percent).
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    pub dc: Option<Vec<f64>>,
    /// Stability criterion (as `boundary`; no friction).
    #[arg(long, value_enum, default_value = "floquet")]
    pub criterion: Criterion,
    #[command(flatten)]
    pub range: super::boundary::RangeFlags,
    /// Print the JSON summary on stdout (nothing else).
    #[arg(long)]
    pub json: bool,
    /// Write envelope.csv, envelope.json and envelope.png/.svg here.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

#[derive(Serialize)]
struct EnvelopeRow {
    altitude_m: f64,
    speed_of_sound_m_s: f64,
    #[serde(flatten)]
    row: Row,
    flutter_mach: Option<f64>,
    /// Linear flutter with the equivalent (mean P/V) hinge spring of Eq 17, m/s and Mach.
    equivalent_flutter_velocity_m_s: Option<f64>,
    equivalent_flutter_mach: Option<f64>,
}

#[derive(Serialize)]
struct Summary<'a> {
    model: &'a str,
    criterion: Criterion,
    wall_time_s: f64,
    envelope: &'a [EnvelopeRow],
}

pub fn run(a: Args) -> Result<()> {
    let base = super::load_model(&a.model)?;
    let spec = base.actuator.ok_or_else(|| {
        anyhow::anyhow!(
            "{}: the model has no [actuator] table; envelope needs the pneumatic actuator",
            a.model.display()
        )
    })?;
    if a.altitudes.is_empty() || a.altitudes.len() > MAX_ALTITUDES {
        anyhow::bail!("--altitudes: allowed are 1 to {MAX_ALTITUDES} altitudes");
    }
    for (i, h) in a.altitudes.iter().enumerate() {
        if !h.is_finite() || a.altitudes[..i].contains(h) {
            anyhow::bail!("--altitudes {h}: allowed are distinct finite altitudes, m");
        }
    }
    let dcs = duty_cycles(Some(
        &a.dc
            .clone()
            .unwrap_or(vec![(100.0 * spec.duty_cycle * 1e6).round() / 1e6]),
    ))?;
    let text = std::fs::read_to_string(&a.model)
        .with_context(|| format!("cannot read {}", a.model.display()))?;
    let table: toml::Table = text
        .parse()
        .with_context(|| format!("{}: not a TOML table", a.model.display()))?;
    let mut models = Vec::with_capacity(a.altitudes.len());
    for &h in &a.altitudes {
        let mut t = table.clone();
        set_key(&mut t, "flight.altitude_m", h)?;
        models.push(variant_model(
            &t,
            &a.model,
            &format!("flight.altitude_m={h}"),
        )?);
    }
    // The search range: the model's, or the flags' (checked against every variant's model).
    let search = |m: &pneuflutter::model::Model| a.range.search(m);
    a.range.check(models.iter())?;
    let bar = super::boundary::progress(models.len() * dcs.len(), a.json, "boundaries");
    bar.set_message("envelope");
    let clock = std::time::Instant::now();
    let systems: Vec<Result<AeroelasticSystem>> = models
        .par_iter()
        .zip(&a.altitudes)
        .map(|(m, h)| {
            AeroelasticSystem::build(m, Some(0.0))
                .with_context(|| format!("altitude {h} m: cannot build the aeroelastic system"))
        })
        .collect();
    let tasks: Vec<(usize, f64)> = (0..models.len())
        .flat_map(|k| dcs.iter().map(move |&d| (k, d)))
        .collect();
    let rows: Vec<EnvelopeRow> = tasks
        .par_iter()
        .map(|&(k, dc)| {
            let model = &models[k];
            let sound = model.flight.atmosphere.speed_of_sound_m_s;
            let (row, equivalent) = match &systems[k] {
                Ok(sys) => {
                    let row = boundary_row(sys, dc, a.criterion, false, &search(model));
                    let equivalent = row.last_stable_m_s.filter(|_| dc != 0.0).and_then(|u| {
                        let options = SimulationOptions {
                            friction: false,
                            ..options_for_model(model)
                        };
                        // The linear sweep over the search's range, at the model's resolution.
                        let s = search(model);
                        let mut sweep = model.analysis;
                        (sweep.velocity_min_m_s, sweep.velocity_max_m_s) = (s.start_m_s, s.max_m_s);
                        let velocities = sweep.velocities();
                        equivalent_boundary(sys, dc / 100.0, u, options, &velocities)
                            .ok()?
                            .into_iter()
                            .find(|p| p.spring == Spring::Mean)?
                            .flutter_velocity_m_s
                    });
                    (row, equivalent)
                }
                Err(e) => (super::boundary::failed_row(dc, false, e, true), None),
            };
            bar.inc(1);
            EnvelopeRow {
                altitude_m: a.altitudes[k],
                speed_of_sound_m_s: sound,
                flutter_mach: row.flutter_velocity_m_s.map(|u| u / sound),
                row,
                equivalent_flutter_velocity_m_s: equivalent,
                equivalent_flutter_mach: equivalent.map(|u| u / sound),
            }
        })
        .collect();
    bar.finish_and_clear();
    let summary = Summary {
        model: &base.name,
        criterion: a.criterion,
        wall_time_s: clock.elapsed().as_secs_f64(),
        envelope: &rows,
    };
    if let Some(dir) = &a.out {
        write_outputs(dir, &summary, &dcs)?;
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        println!(
            "{}: {} envelope",
            base.name,
            format!("{:?}", a.criterion).to_lowercase()
        );
        for r in &rows {
            let u = r.row.flutter_velocity_m_s.map_or_else(
                || {
                    r.row
                        .error
                        .clone()
                        .map_or("none".to_string(), |e| format!("failed: {e}"))
                },
                |u| format!("{u:.1} m/s (M {:.3})", u / r.speed_of_sound_m_s),
            );
            let e = r
                .equivalent_flutter_velocity_m_s
                .map_or(String::new(), |e| format!("; equivalent spring {e:.1} m/s"));
            println!(
                "  {:>7.0} m, DC {} %: {u}{e}{}",
                r.altitude_m,
                r.row.dc_percent,
                super::boundary::row_note(&r.row)
            );
        }
        println!("{} boundaries in {:.2} s", rows.len(), summary.wall_time_s);
    }
    super::boundary::all_resolved(&a.model, rows.iter().map(|r| &r.row))
}

/// A line of `envelope.csv`.
#[derive(Serialize, Default)]
struct EnvelopeRecord<'a> {
    altitude_m: f64,
    dc_percent: f64,
    flutter_velocity_m_s: Option<f64>,
    flutter_mach: Option<f64>,
    frequency_hz: Option<f64>,
    equivalent_flutter_velocity_m_s: Option<f64>,
    equivalent_flutter_mach: Option<f64>,
    error: Option<&'a str>,
}

fn write_outputs(dir: &std::path::Path, s: &Summary, dcs: &[f64]) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let records: Vec<EnvelopeRecord> = s
        .envelope
        .iter()
        .map(|r| EnvelopeRecord {
            altitude_m: r.altitude_m,
            dc_percent: r.row.dc_percent,
            flutter_velocity_m_s: r.row.flutter_velocity_m_s,
            flutter_mach: r.flutter_mach,
            frequency_hz: r.row.frequency_hz,
            equivalent_flutter_velocity_m_s: r.equivalent_flutter_velocity_m_s,
            equivalent_flutter_mach: r.equivalent_flutter_mach,
            error: r.row.error.as_deref(),
        })
        .collect();
    write_records(&dir.join("envelope.csv"), &records)?;
    write_json(&dir.join("envelope.json"), s)?;
    let mut plot = Plot::new(
        &format!(
            "{}: flutter keep-out boundary (to the right of each curve)",
            s.model
        ),
        "flutter_mach",
        "altitude_m",
    );
    for &dc in dcs {
        let of = |f: &dyn Fn(&EnvelopeRow) -> Option<f64>| -> Vec<(f64, f64)> {
            s.envelope
                .iter()
                .filter(|r| r.row.dc_percent == dc)
                .filter_map(|r| Some((f(r)?, r.altitude_m)))
                .collect()
        };
        let nonlinear = of(&|r| r.flutter_mach);
        let equivalent = of(&|r| r.equivalent_flutter_mach);
        if !nonlinear.is_empty() {
            plot = plot
                .line(&format!("DC {dc} %"), nonlinear.clone())
                .points("", nonlinear);
        }
        if !equivalent.is_empty() {
            plot = plot.line(&format!("DC {dc} %, equivalent spring"), equivalent);
        }
    }
    plot.write(&dir.join("envelope"))?;
    Ok(())
}
