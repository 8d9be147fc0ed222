//! The nonlinear part of the main job (`run`) for a model with an actuator: the flutter
//! boundary vs duty cycle by the Floquet criterion (the paper's Fig 5, exact), the equivalent
//! linear springs of Eq 17 at the same duty cycles (Fig 6), and time histories of the DC step
//! at the model's flight velocity (Fig 2).

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Result;
use indicatif::ProgressBar;
use pneuflutter::analysis::equivalent::{EquivalentPoint, Spring, equivalent_boundary};
use pneuflutter::analysis::simulation::{SimulateNames, SimulateRequest, simulate_model};
use pneuflutter::boundary::floquet::{
    FloquetBoundary, FloquetOptions, FloquetProtocol, floquet_boundary,
};
use pneuflutter::boundary::sweep_duty_cycles;
use pneuflutter::model::Model;
use pneuflutter::report::{Plot, Table};
use pneuflutter::simulate::{SimulationOptions, options_for_model};
use pneuflutter::system::AeroelasticSystem;

/// Duty cycles of the main job's boundary, percent.
const DUTY_CYCLES: [f64; 9] = [10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 90.0];

/// One duty cycle of the section.
#[derive(serde::Serialize)]
pub struct NonlinearRow {
    pub dc_percent: f64,
    /// Floquet boundary (max |μ| = 1), m/s.
    pub flutter_velocity_m_s: Option<f64>,
    pub departure: Option<String>,
    pub at_sweep_start: bool,
    /// Equivalent-spring linear flutter (max, mean, min P/V), m/s.
    pub equivalent_m_s: [Option<f64>; 3],
    pub equivalent_stiffness_nm_per_rad: [Option<f64>; 3],
}

/// The section's results.
#[derive(serde::Serialize)]
pub struct NonlinearSection {
    pub search_start_m_s: f64,
    pub reference_velocity_m_s: f64,
    pub rows: Vec<NonlinearRow>,
    pub step_responses: Vec<StepResponse>,
}

#[derive(serde::Serialize)]
pub struct StepResponse {
    pub dc_percent: f64,
    pub velocity_m_s: f64,
    pub response: String,
    pub pitch_mean_deg: f64,
    pub pitch_peak_to_peak_deg: f64,
    pub settling_time_s: Option<f64>,
    /// A missile's fin-root oscillations (short period, saw tooth, fin pitch; Fig 10).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub oscillations: Option<Vec<pneuflutter::simulate::oscillations::Oscillation>>,
}

/// Compute the section (`None` without an actuator) and write its CSV and plots into `dir`.
pub fn nonlinear_section(
    model: &Model,
    linear_flutter_m_s: Option<f64>,
    dir: &Path,
    bar: &ProgressBar,
) -> Result<Option<NonlinearSection>> {
    let Some(act) = model.actuator else {
        return Ok(None);
    };
    let sys = AeroelasticSystem::build(model, Some(0.0))?;
    let a = &model.analysis;
    // Search from 85 % of the free-pitch linear flutter speed: the gas spring lowers it by a
    // few percent. (Far below it the static deflection at high DC can reach the guard; the
    // search steps over such static limits, so the start only saves time.)
    let start = linear_flutter_m_s
        .map_or(a.velocity_min_m_s, |u| (0.85 * u).max(a.velocity_min_m_s))
        .floor();
    let simulation = SimulationOptions {
        time_step_s: a.time_step_s,
        duration_s: a.duration_s,
        ..options_for_model(model)
    };
    let protocol = FloquetProtocol {
        velocity_start_m_s: start,
        velocity_max_m_s: a.velocity_max_m_s,
        coarse_step_m_s: 5.0,
        tolerance_m_s: 0.05,
        simulation: simulation.clone(),
        floquet: FloquetOptions::default(),
    };
    let reference = model.flight.velocity_m_s.unwrap_or(start);
    let fractions: Vec<f64> = DUTY_CYCLES.iter().map(|d| d / 100.0).collect();
    bar.set_length(bar.length().unwrap_or(0) + 2 * fractions.len() as u64);
    bar.set_message("nonlinear boundary (Floquet)");
    let floquet: Vec<Option<FloquetBoundary>> = sweep_duty_cycles(
        &fractions,
        |dc| floquet_boundary(&sys, dc, &protocol),
        |_| bar.inc(1),
    )
    .into_iter()
    .map(|r| r.ok())
    .collect();
    let velocities = a.velocities();
    let equivalent: Vec<Option<Vec<EquivalentPoint>>> = sweep_duty_cycles(
        &fractions,
        |dc| equivalent_boundary(&sys, dc, reference, simulation.clone(), &velocities),
        |_| bar.inc(1),
    )
    .into_iter()
    .map(|r| r.ok())
    .collect();
    let mut rows = Vec::new();
    for (i, &dc) in DUTY_CYCLES.iter().enumerate() {
        let f = floquet[i].as_ref();
        let mut eq_u = [None; 3];
        let mut eq_k = [None; 3];
        if let Some(points) = &equivalent[i] {
            for p in points {
                let j = match p.spring {
                    Spring::Max => 0,
                    Spring::Mean => 1,
                    Spring::Min => 2,
                };
                eq_u[j] = p.flutter_velocity_m_s;
                eq_k[j] = Some(p.stiffness_nm_per_rad);
            }
        }
        rows.push(NonlinearRow {
            dc_percent: dc,
            flutter_velocity_m_s: f.and_then(|b| b.flutter_velocity_m_s),
            departure: f
                .and_then(|b| b.departure)
                .map(|d| super::boundary::departure_name(d).to_owned()),
            at_sweep_start: f.is_some_and(|b| b.at_sweep_start),
            equivalent_m_s: eq_u,
            equivalent_stiffness_nm_per_rad: eq_k,
        });
    }
    // Fig 2: the DC step at the flight velocity for DC 20 % and the model's DC.
    let mut step_responses = Vec::new();
    let mut pitch = Plot::new(
        &format!(
            "{}: fin pitch after a DC step at {reference:.0} m/s (cf. paper Fig 2)",
            model.name
        ),
        "time (s)",
        "fin pitch (deg)",
    );
    let model_dc = (100.0 * act.duty_cycle * 1e6).round() / 1e6;
    let mut dcs = vec![20.0, model_dc];
    dcs.dedup();
    for dc in dcs {
        // The library's simulation: a missile's report adds its fin-root oscillations.
        let request = SimulateRequest {
            velocity_m_s: reference,
            dc_percent: Some(dc),
            schedules: None,
            duration_s: Some(simulation.duration_s),
            time_step_s: Some(simulation.time_step_s),
            friction: false,
            disturbance_deg: None,
            names: SimulateNames::FLAGS,
        };
        let Ok(report) = simulate_model(model, &request) else {
            continue;
        };
        let r = &report.result;
        let h = &r.history;
        pitch = pitch.line(
            &format!("DC {dc:.0} %"),
            h.time_s
                .iter()
                .cloned()
                .zip(h.fin_pitch_deg.iter().cloned())
                .collect(),
        );
        let s = &r.summary;
        let oscillations = report.missile.map(|m| m.oscillations);
        step_responses.push(StepResponse {
            oscillations,
            dc_percent: dc,
            velocity_m_s: reference,
            response: s.response.name().to_string(),
            pitch_mean_deg: s.pitch_mean_deg,
            pitch_peak_to_peak_deg: s.pitch_peak_to_peak_deg,
            settling_time_s: s.settling_time_s,
        });
    }
    pitch.write(&dir.join("step_response"))?;

    let mut t = Table::new(&[
        "dc_percent",
        "floquet_flutter_velocity_m_s",
        "equivalent_max_flutter_velocity_m_s",
        "equivalent_mean_flutter_velocity_m_s",
        "equivalent_min_flutter_velocity_m_s",
        "equivalent_max_stiffness_nm_per_rad",
    ]);
    for r in &rows {
        if let (Some(u), [Some(a), Some(b), Some(c)], Some(k)) = (
            r.flutter_velocity_m_s,
            r.equivalent_m_s,
            r.equivalent_stiffness_nm_per_rad[0],
        ) {
            t.push(vec![r.dc_percent, u, a, b, c, k]);
        }
    }
    t.write_csv(&dir.join("nonlinear_boundary.csv"))?;
    let pts = |col: usize| t.rows.iter().map(|r| (r[0], r[col])).collect::<Vec<_>>();
    Plot::new(
        &format!(
            "{}: flutter velocity vs DC, nonlinear and equivalent (cf. paper Figs 5-6)",
            model.name
        ),
        "duty cycle (%)",
        "flutter velocity (m/s)",
    )
    .line("nonlinear (Floquet)", pts(1))
    .line("equivalent, max P/V", pts(2))
    .line("equivalent, mean P/V", pts(3))
    .line("equivalent, min P/V", pts(4))
    .write(&dir.join("flutter_vs_dc"))?;
    Ok(Some(NonlinearSection {
        search_start_m_s: start,
        reference_velocity_m_s: reference,
        rows,
        step_responses,
    }))
}

/// The section's Markdown.
pub fn markdown(n: &NonlinearSection) -> String {
    let mut s = String::new();
    let fmt = |u: Option<f64>| u.map_or("—".to_string(), |u| format!("{u:.2}"));
    let _ = writeln!(
        s,
        "## Nonlinear flutter boundary vs duty cycle (the paper's Figs 5-6)\n\nTime marching of the coupled fin and pneumatic actuator (no friction). Nonlinear boundary: Floquet multipliers of the PWM-periodic orbit (Newton shooting of the exact one-cycle map), max |μ| = 1 bisected to 0.05 m/s, searched upward from {:.0} m/s. Equivalent: linear flutter with the hinge spring K = d²Ā²ΣP/V (Eq 17) from the steady saw tooth at {:.0} m/s. `pneuflutter boundary` and `pneuflutter equivalent` give more (the paper's criterion, friction, other DCs).\n",
        n.search_start_m_s, n.reference_velocity_m_s
    );
    let _ = writeln!(
        s,
        "| DC (%) | nonlinear (m/s) | departure | equivalent max / mean / min P/V (m/s) | K max (N·m/rad) |\n| --- | --- | --- | --- | --- |"
    );
    for r in &n.rows {
        let _ = writeln!(
            s,
            "| {:.0} | {}{} | {} | {} / {} / {} | {} |",
            r.dc_percent,
            fmt(r.flutter_velocity_m_s),
            if r.at_sweep_start {
                " (unstable from the search start: no boundary)"
            } else {
                ""
            },
            r.departure.as_deref().unwrap_or("—"),
            fmt(r.equivalent_m_s[0]),
            fmt(r.equivalent_m_s[1]),
            fmt(r.equivalent_m_s[2]),
            fmt(r.equivalent_stiffness_nm_per_rad[0])
        );
    }
    let _ = writeln!(
        s,
        "\nDeparture: how the dominant multiplier leaves the unit circle (complex_pair: flutter riding on the saw tooth; minus_one: period doubling; plus_one: cyclic fold); — where the shooting on the unstable side left the divergence guard.\n\n![flutter velocity vs DC](flutter_vs_dc.png)\n"
    );
    let _ = writeln!(
        s,
        "### DC step at {:.0} m/s (the paper's Fig 2)\n\n| DC (%) | response | mean pitch (deg) | peak-to-peak (deg) | settling (s) |\n| --- | --- | --- | --- | --- |",
        n.reference_velocity_m_s
    );
    for r in &n.step_responses {
        let _ = writeln!(
            s,
            "| {:.0} | {} | {:.2} | {:.2} | {} |",
            r.dc_percent,
            r.response,
            r.pitch_mean_deg,
            r.pitch_peak_to_peak_deg,
            r.settling_time_s.map_or("—".into(), |t| format!("{t:.2}"))
        );
    }
    let _ = writeln!(s, "\n![fin pitch after the DC step](step_response.png)\n");
    for r in &n.step_responses {
        let Some(o) = &r.oscillations else { continue };
        let _ = writeln!(
            s,
            "Fin-root angle (relative to the body) at DC {:.0} %, the paper's Fig 10: the dominant component of each band.\n\n| oscillation | band (Hz) | frequency (Hz) | amplitude (deg) |\n| --- | --- | --- | --- |",
            r.dc_percent
        );
        for c in o {
            let _ = writeln!(
                s,
                "| {} | {:.0}-{:.0} | {:.3} | {:.4} |",
                c.name, c.band_hz[0], c.band_hz[1], c.frequency_hz, c.amplitude_deg
            );
        }
        let _ = writeln!(s);
    }
    s
}
