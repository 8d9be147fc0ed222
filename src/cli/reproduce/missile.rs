//! The full missile's figures (paper Figs 10-11): the fin-root angle after a DC step at
//! 1300 m/s with the nominal pneumatic frequency (25 Hz) and with 28 Hz, the body's first
//! bending frequency; the three oscillations of each (short period, pneumatic, fin pitch), and
//! the movable fin's Floquet flutter velocity at the model's DC for both.

use anyhow::{Context, Result};
use pneuflutter::model::Model;
use pneuflutter::report::Table;
use pneuflutter::simulate::oscillations::{Oscillation, fin_root_oscillations};
use pneuflutter::simulate::{DutyCommand, SimulationResult, options_for_model, simulate};
use pneuflutter::structure::modal::ModeKind;
use pneuflutter::system::AeroelasticSystem;
use rayon::prelude::*;

use super::super::boundary::{Criterion, Row, Search, boundary_row};
use super::super::study::{set_key, variant_model};
use super::{Ctx, Figure, Statement, Verdict, history_plot};

pub(super) const FIG10: &str =
    "Fin angle response to a step command, full missile, 1300 m/s, f_p = 25 Hz";
pub(super) const FIG11: &str =
    "Fin angle response to a step command, full missile, 1300 m/s, f_p = 28 Hz";

const VELOCITY_M_S: f64 = 1300.0;

/// One pneumatic frequency's results.
struct Case {
    pwm_hz: f64,
    sys: AeroelasticSystem,
    run: SimulationResult,
    oscillations: Vec<Oscillation>,
    boundary: Row,
}

fn case(model: &Model, pwm_hz: f64) -> Result<Case> {
    let sys = AeroelasticSystem::build(model, Some(0.0)).context("full missile: cannot build")?;
    let dc_percent = model
        .actuator
        .map_or(50.0, |a| (100.0 * a.duty_cycle * 1e6).round() / 1e6);
    let (run, boundary) = rayon::join(
        || {
            simulate(
                &sys,
                VELOCITY_M_S,
                &DutyCommand::step(dc_percent / 100.0)?,
                options_for_model(model),
            )
            .with_context(|| format!("f_p {pwm_hz} Hz: run at {VELOCITY_M_S} m/s"))
        },
        || {
            boundary_row(
                &sys,
                dc_percent,
                Criterion::Floquet,
                false,
                &Search::of_model(model),
            )
        },
    );
    let run = run?;
    if let Some(e) = &boundary.error {
        anyhow::bail!("f_p {pwm_hz} Hz: boundary at DC {dc_percent} %: {e}");
    }
    let oscillations = fin_root_oscillations(&run.history, pwm_hz);
    Ok(Case {
        pwm_hz,
        sys,
        run,
        oscillations,
        boundary,
    })
}

fn component<'a>(c: &'a Case, name: &str) -> Option<&'a Oscillation> {
    c.oscillations.iter().find(|o| o.name == name)
}

fn describe(o: Option<&Oscillation>) -> String {
    o.map_or("none".into(), |o| {
        format!("{:.2} Hz, {:.4}°", o.frequency_hz, o.amplitude_deg)
    })
}

pub(super) fn figs10_11(ctx: &Ctx) -> Result<Vec<Figure>> {
    let mut table = ctx.missile_table.clone();
    set_key(&mut table, "actuator.pwm_frequency_hz", 28.0)?;
    let fp28 = variant_model(
        &table,
        std::path::Path::new("built-in:examples/full_missile.toml"),
        "actuator.pwm_frequency_hz=28",
    )?;
    let models = [(&ctx.missile, 25.0), (&fp28, 28.0)];
    let cases: Vec<Case> = models
        .par_iter()
        .map(|&(m, f)| case(m, f))
        .collect::<Result<_>>()?;
    let [c25, c28] = &cases[..] else {
        unreachable!("two cases")
    };
    let nominal = ctx.missile.actuator.map_or(25.0, |a| a.pwm_frequency_hz);
    if nominal != 25.0 {
        anyhow::bail!("the shipped missile's PWM frequency is {nominal} Hz, not the paper's 25 Hz");
    }

    let mut osc = Table::new(&[
        "pwm_frequency_hz",
        "short_period_frequency_hz",
        "short_period_amplitude_deg",
        "pneumatic_frequency_hz",
        "pneumatic_amplitude_deg",
        "fin_pitch_frequency_hz",
        "fin_pitch_amplitude_deg",
        "flutter_velocity_m_s",
    ]);
    for c in &cases {
        let parts = ["short period", "pneumatic", "fin pitch"].map(|n| component(c, n));
        if let ([Some(a), Some(b), Some(d)], Some(u)) = (parts, c.boundary.flutter_velocity_m_s) {
            osc.push(vec![
                c.pwm_hz,
                a.frequency_hz,
                a.amplitude_deg,
                b.frequency_hz,
                b.amplitude_deg,
                d.frequency_hz,
                d.amplitude_deg,
                u,
            ]);
        }
    }

    // Fig 10.
    let mut fig10 = Figure::new(10, FIG10);
    ctx.histories(&mut fig10, "fig10_step_1300", &[("fp25", &c25.run)])?;
    ctx.plot(
        &mut fig10,
        "fig10_step_1300",
        &history_plot(
            "Fig 10: fin-root angle after a DC step, full missile, 1300 m/s, f_p = 25 Hz",
            &[("f_p 25 Hz", &c25.run)],
        ),
    )?;
    ctx.csv(&mut fig10, "fig10_11_oscillations", &osc)?;
    let modal = c25.sys.modal();
    let body = modal.named(&["first body bending"]);
    let fin = modal.named(&["movable fin first bending"]);
    fig10.statements.push(Statement::new(
        "The first elastic mode is the body's first bending, at 28 Hz",
        "28 Hz",
        body.map_or("not found".into(), |m| {
            format!("{:.2} Hz (mode {})", m.frequency_hz, m.number)
        }),
        Verdict::of(body.is_some_and(|m| (m.frequency_hz - 28.0).abs() <= 0.56)),
        "the body's stiffness and mass were chosen for 28 Hz (docs/calibration.md, \"The full missile\")",
    ));
    let fin_ok = fin.is_some_and(|m| (m.frequency_hz - 233.0).abs() <= 4.66);
    // The paper counts elastic modes ("the ninth elastic frequency").
    let elastic_number = fin.map(|f| {
        modal
            .modes
            .iter()
            .filter(|m| m.kind == ModeKind::Elastic && m.number <= f.number)
            .count()
    });
    fig10.statements.push(Statement::new(
        "The movable fin's first bending is at 233 Hz, the ninth elastic frequency",
        "233 Hz, the 9th elastic mode",
        match (fin, elastic_number) {
            (Some(m), Some(e)) => format!(
                "{:.2} Hz, the {e}th elastic mode (mode {} of {})",
                m.frequency_hz,
                m.number,
                modal.modes.len()
            ),
            _ => "not found".into(),
        },
        match elastic_number {
            Some(9) if fin_ok => Verdict::Holds,
            _ if fin_ok => Verdict::Partly,
            _ => Verdict::DoesNotHold,
        },
        "the paper does not give the other modes; in ours the tail's and the body's modes below 233 Hz are fewer (docs/calibration.md, \"The full missile\")",
    ));
    let u25 = c25.boundary.flutter_velocity_m_s;
    fig10.statements.push(Statement::new(
        "The flutter velocity of the movable fin with DC 50 % is about 1400 m/s",
        "≈ 1400 m/s",
        u25.map_or("no boundary".into(), |u| format!("{u:.1} m/s (Floquet)")),
        Verdict::of(u25.is_some_and(|u| (u - 1400.0).abs() <= 70.0)),
        "set by the movable fin's thickness (docs/calibration.md, \"The full missile\")",
    ));
    let sp = component(c25, "short period");
    fig10.statements.push(Statement::new(
        "The largest are short-period oscillations of about 4.5 Hz",
        "≈ 4.5 Hz",
        describe(sp),
        Verdict::of(sp.is_some_and(|o| (4.0..=5.0).contains(&o.frequency_hz))),
        "the short period is set by the body's mass, pitch inertia and the fins' lift (docs/calibration.md, \"The full missile\")",
    ));
    let pn = component(c25, "pneumatic");
    fig10.statements.push(Statement::new(
        "On top of these, the 25 Hz pneumatic oscillations",
        "25 Hz",
        describe(pn),
        Verdict::of(pn.is_some_and(|o| (o.frequency_hz - 25.0).abs() <= 1.0)),
        "the saw tooth does not follow the PWM",
    ));
    let fp = component(c25, "fin pitch");
    fig10.statements.push(Statement::new(
        "With noise of about 200 Hz, related to the fin-pitch frequency",
        "≈ 200 Hz",
        describe(fp),
        Verdict::of(fp.is_some_and(|o| (150.0..=250.0).contains(&o.frequency_hz))),
        "the fin-pitch resonance lies elsewhere (docs/calibration.md, \"The full missile\")",
    ));

    // Fig 11.
    let mut fig11 = Figure::new(11, FIG11);
    ctx.histories(&mut fig11, "fig11_step_1300", &[("fp28", &c28.run)])?;
    ctx.plot(
        &mut fig11,
        "fig11_step_1300",
        &history_plot(
            "Fig 11: fin-root angle after a DC step, full missile, 1300 m/s, f_p = 28 Hz",
            &[("f_p 28 Hz", &c28.run)],
        ),
    )?;
    let amp = |c: &Case, n: &str| component(c, n).map(|o| o.amplitude_deg);
    let ratio = |n: &str| Some(amp(c28, n)? / amp(c25, n)?);
    let (rp, rf) = (ratio("pneumatic"), ratio("fin pitch"));
    fig11.statements.push(Statement::new(
        "f_p = 28 Hz is identical to the body's first bending frequency",
        "28 Hz",
        body.map_or("not found".into(), |m| {
            format!("body bending {:.2} Hz", m.frequency_hz)
        }),
        Verdict::of(body.is_some_and(|m| (m.frequency_hz - 28.0).abs() <= 0.56)),
        "the body's first bending is not at 28 Hz",
    ));
    fig11.statements.push(Statement::new(
        "The match causes a slight increase in the amplitude of the pneumatic oscillations",
        "slight increase",
        rp.map_or("not measured".into(), |r| format!("×{r:.2} against f_p = 25 Hz")),
        Verdict::of(rp.is_some_and(|r| r > 1.0 && r <= 1.5)),
        "the saw tooth falls as 1/f_p (×0.895 with a rigid body), the canard's loads barely bend the body and the tail keeps its bending above 28 Hz in flight; no plausible body closes the gap (docs/calibration.md, \"The full missile\", has the f_p scan and the probes)",
    ));
    fig11.statements.push(Statement::new(
        "A larger increase is observed in the 200 Hz fin-pitch oscillations",
        "larger increase",
        rf.map_or("not measured".into(), |r| format!("×{r:.2} against f_p = 25 Hz")),
        Verdict::of(matches!((rp, rf), (Some(p), Some(f)) if f > 1.0 && f > p)),
        "the 200 Hz component is the PWM harmonic nearest the fin-pitch resonance (at 1300 m/s near 7 × 25 Hz): moving f_p moves the harmonic off it, with a rigid body as with ours (docs/calibration.md, \"The full missile\")",
    ));
    let change = match (u25, c28.boundary.flutter_velocity_m_s) {
        (Some(a), Some(b)) => Some(b / a - 1.0),
        _ => None,
    };
    fig11.statements.push(Statement::new(
        "This interaction reduced the flutter velocity by about 2.5 % (the conclusions: a negligible effect)",
        "−2.5 % (text) / negligible (conclusions)",
        change.map_or("no boundary".into(), |c| format!("{:+.2} %", 100.0 * c)),
        match change {
            Some(c) if (-0.04..=-0.01).contains(&c) => Verdict::Holds,
            Some(c) if c.abs() < 0.01 => Verdict::Partly,
            _ => Verdict::DoesNotHold,
        },
        "ours agrees with the conclusions' negligible effect, not with the text's 2.5 %; the paper's own two statements differ",
    ));
    Ok(vec![fig10, fig11])
}
