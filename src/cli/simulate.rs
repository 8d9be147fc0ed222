//! `pneuflutter simulate MODEL --velocity U --dc DC [--duration T] [--dt DT]
//! [--friction|--no-friction] [--json] [--out DIR]`: the coupled nonlinear time response to a
//! pneumatic DC step at `t = 0` (paper Figs 2-4), its response class and saw-tooth summary.
//!
//! On a `[structure.missile]` (the paper's Fig 10) the pitch is the fin-root angle relative to
//! the body; time_history.csv adds the body's mean-axis heave (`body_heave_m`, the centre of
//! mass) and pitch (`body_pitch_deg`), and the note and oscillations.json give the three
//! oscillations of the fin-root angle: the short period (1-12 Hz), the pneumatic saw tooth
//! (0.8-1.2 f_p) and the fin pitch (100-400 Hz), each the dominant component of its band.

use std::path::PathBuf;

use anyhow::{Context, Result};
use pneuflutter::analysis::simulation::{
    MissileResponse, SimulateNames, SimulateReport, SimulateRequest, simulate_model,
};
use pneuflutter::report::plot::Plot;
use pneuflutter::report::write_json;
use pneuflutter::simulate::SimulationResult;

#[derive(clap::Args)]
pub struct Args {
    /// Model file (TOML) with an [actuator] table.
    pub model: PathBuf,
    /// Flight velocity, m/s (supersonic at the model's altitude).
    #[arg(long)]
    pub velocity: f64,
    /// Duty cycle step at t = 0, percent (0-100 drives cylinder 1, nose-up; a negative value
    /// down to -100 drives cylinder 2). Default: the model's duty_cycle_percent.
    #[arg(long, allow_hyphen_values = true, conflicts_with_all = ["schedule_1", "schedule_2"])]
    pub dc: Option<f64>,
    /// Duty-cycle schedule of cylinder 1 (nose-up) instead of a step: comma-separated
    /// `time_s:dc_percent` points of a piecewise-linear DC(t), sampled at each PWM cycle start
    /// (a ramp: `0:0,0.3:40`). Cylinder 2 vents unless --schedule-2 is given.
    #[arg(long, value_delimiter = ',')]
    pub schedule_1: Option<Vec<String>>,
    /// Duty-cycle schedule of cylinder 2 (nose-down), same form as --schedule-1.
    #[arg(long, value_delimiter = ',')]
    pub schedule_2: Option<Vec<String>>,
    /// Simulated time, s (default: the model's [analysis] duration_s, friction_duration_s with
    /// --friction).
    #[arg(long)]
    pub duration: Option<f64>,
    /// Structural time step, s (default: the model's [analysis] time_step_s).
    #[arg(long)]
    pub dt: Option<f64>,
    /// O-ring friction of Eq 16 with the model's f1, f2 (default: off, as in the paper's
    /// Figs 2-4).
    #[arg(long, overrides_with = "no_friction")]
    pub friction: bool,
    /// No friction (the default).
    #[arg(long, overrides_with = "friction")]
    pub no_friction: bool,
    /// Initial fin pitch, deg: the fin pitched at its hinge by a static hinge moment (on a free
    /// hinge, the rigid rotation) and released at rest with the DC step (default: at rest, 0°,
    /// the paper's start).
    #[arg(long, allow_hyphen_values = true)]
    pub disturbance_deg: Option<f64>,
    /// Print the JSON summary on stdout (nothing else).
    #[arg(long)]
    pub json: bool,
    /// Write time_history.csv, fin_pitch.png/.svg, pressures.png/.svg and summary.json here.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// A `time_s:dc_percent` list as `(time_s, dc_percent)` points (checked by
/// [`pneuflutter::analysis::checks::schedules`]).
fn schedule_points(flag: &str, points: Option<&Vec<String>>) -> Result<Option<Vec<(f64, f64)>>> {
    let Some(points) = points else {
        return Ok(None);
    };
    let mut pairs = Vec::with_capacity(points.len());
    for p in points {
        let parsed = p.split_once(':').and_then(|(t, d)| {
            Some((t.trim().parse::<f64>().ok()?, d.trim().parse::<f64>().ok()?))
        });
        let Some(pair) = parsed else {
            anyhow::bail!("{flag} `{p}`: allowed are comma-separated `time_s:dc_percent` points");
        };
        pairs.push(pair);
    }
    Ok(Some(pairs))
}

/// Write the CSV, the plots and the summary into `dir`.
fn write_outputs(
    dir: &std::path::Path,
    r: &SimulationResult,
    title: &str,
    missile: Option<&MissileResponse>,
) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let h = &r.history;
    let mut table = h.table();
    if let Some(m) = missile {
        table.columns.push("body_heave_m".into());
        table.columns.push("body_pitch_deg".into());
        for (k, row) in table.rows.iter_mut().enumerate() {
            row.push(m.body_heave_m[k]);
            row.push(m.body_pitch_deg[k]);
        }
        write_json(&dir.join("oscillations.json"), &m.oscillations)?;
    }
    table.write_csv(&dir.join("time_history.csv"))?;
    let pts = |y: &[f64]| h.time_s.iter().cloned().zip(y.iter().cloned()).collect();
    let s = &r.summary;
    let dc = s
        .dc_percent
        .map_or("schedule".into(), |d| format!("DC {d:.0} %"));
    Plot::new(
        &format!(
            "{title}: fin pitch, U = {:.0} m/s, {dc} ({})",
            s.velocity_m_s,
            s.response.name()
        ),
        "time (s)",
        "fin pitch (deg)",
    )
    .line("fin-root pitch", pts(&h.fin_pitch_deg))
    .write(&dir.join("fin_pitch"))?;
    let bar = |y: &[f64]| -> Vec<(f64, f64)> {
        h.time_s
            .iter()
            .zip(y)
            .map(|(&t, &p)| (t, p / 1e5))
            .collect()
    };
    Plot::new(
        &format!(
            "{title}: cylinder pressures, U = {:.0} m/s, {dc}",
            s.velocity_m_s
        ),
        "time (s)",
        "pressure (bar)",
    )
    .line("cylinder 1 (nose-up)", bar(&h.pressure_pa[0]))
    .line("cylinder 2 (nose-down)", bar(&h.pressure_pa[1]))
    .write(&dir.join("pressures"))?;
    write_json(&dir.join("summary.json"), s)?;
    Ok(())
}

pub fn run(a: Args) -> Result<()> {
    let model = super::load_model(&a.model)?;
    let names = ["--schedule-1", "--schedule-2"];
    let points = [
        schedule_points(names[0], a.schedule_1.as_ref())?,
        schedule_points(names[1], a.schedule_2.as_ref())?,
    ];
    let schedules = pneuflutter::analysis::checks::schedules(
        names,
        [points[0].as_deref(), points[1].as_deref()],
    )
    .map_err(anyhow::Error::msg)?;
    let request = SimulateRequest {
        velocity_m_s: a.velocity,
        dc_percent: a.dc,
        schedules,
        duration_s: a.duration,
        time_step_s: a.dt,
        friction: a.friction && !a.no_friction,
        disturbance_deg: a.disturbance_deg,
        names: SimulateNames::FLAGS,
    };
    let SimulateReport { result: r, missile } = simulate_model(&model, &request)?;
    if let Some(dir) = &a.out {
        write_outputs(dir, &r, &model.name, missile.as_ref())?;
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&r.summary)?);
    } else {
        print_human(&r);
        if let Some(m) = &missile {
            for o in &m.oscillations {
                println!(
                    "  fin-root angle, {} ({:.0}-{:.0} Hz): {:.3} Hz, amplitude {:.4} deg",
                    o.name, o.band_hz[0], o.band_hz[1], o.frequency_hz, o.amplitude_deg
                );
            }
        }
    }
    Ok(())
}

fn print_human(r: &SimulationResult) {
    let s = &r.summary;
    println!(
        "U = {:.1} m/s, DC = {}, friction {}: {} (envelope x{} per PWM cycle, {} cycles)",
        s.velocity_m_s,
        s.dc_percent
            .map_or("schedule".into(), |d| format!("{d:.1} %")),
        if s.friction { "on" } else { "off" },
        s.response.name(),
        s.classification
            .envelope_growth_per_cycle
            .map_or("-".into(), |g| format!("{g:.4}")),
        s.classification.cycles_used,
    );
    println!(
        "  last cycle: pitch mean {:.4} deg, peak-to-peak {:.4} deg; settling {}",
        s.pitch_mean_deg,
        s.pitch_peak_to_peak_deg,
        s.settling_time_s
            .map_or("not settled".into(), |t| format!("{t:.3} s"))
    );
    println!(
        "  pressures (mean over last cycle): {:.3} / {:.3} bar; stop: {:?}",
        s.pressure_pa.mean[0] / 1e5,
        s.pressure_pa.mean[1] / 1e5,
        s.stop
    );
}
