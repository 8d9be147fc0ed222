//! The clamped fin's figures (paper Figs 2-7): DC step responses at 500, 545 and 540 m/s, the
//! flutter velocity vs DC with and without friction, the equivalent linear springs of Eq 17
//! against it, and the root loci with the equivalent springs.

use anyhow::{Context, Result};
use pneuflutter::analysis::equivalent::{EquivalentPoint, Spring, equivalent_boundary};
use pneuflutter::analysis::linear_flutter::linear_flutter;
use pneuflutter::report::{Plot, Table};
use pneuflutter::simulate::frequency::dominant_component;
use pneuflutter::simulate::{
    DutyCommand, Response, SimulationOptions, SimulationResult, options_for_model, simulate,
};
use pneuflutter::system::AeroelasticSystem;
use rayon::prelude::*;

use super::super::boundary::{Criterion, Row, Search, boundary_row};
use super::{Ctx, Figure, Statement, Verdict, history_plot};

pub(super) const FIG2: &str = "Fin angle response to a step command at 500 m/s";
pub(super) const FIG3: &str = "Fin angle response to a step command at 545 m/s";
pub(super) const FIG4: &str = "Fin angle response to a step command at 540 m/s, DC 40 %";
pub(super) const FIG5: &str = "Flutter velocity vs DC, no-friction and friction cases";
pub(super) const FIG6: &str = "Flutter velocity vs DC, linearized and nonlinear solutions";
pub(super) const FIG7: &str = "Root loci of the clamped fin with equivalent springs";

/// The band of the structural ripple on the saw tooth, Hz (above the saw tooth's first
/// harmonics, below the second elastic mode).
const RIPPLE_BAND_HZ: (f64, f64) = (60.0, 400.0);

/// The structural ripple on the saw tooth over the run's second half: the dominant component of
/// the pitch *acceleration* in [`RIPPLE_BAND_HZ`], as (frequency Hz, pitch amplitude deg). The
/// saw tooth's harmonics fall as about 1/n² in the pitch (a corner at each valve switch), so
/// they are level in the acceleration, and the harmonic a structural resonance amplifies stands
/// out; in the pitch itself the tooth's low harmonics (75, 100 Hz) would win.
fn ripple(r: &SimulationResult) -> Option<(f64, f64)> {
    let h = &r.history;
    let from = h.time_s.len() / 2;
    let (t, w) = (&h.time_s[from..], &h.pitch_rate_deg_s[from..]);
    let acc: Vec<f64> = t
        .windows(2)
        .zip(w.windows(2))
        .map(|(t, w)| (w[1] - w[0]) / (t[1] - t[0]))
        .collect();
    dominant_component(&t[1..], &acc, RIPPLE_BAND_HZ.0, RIPPLE_BAND_HZ.1).map(|c| {
        let omega = std::f64::consts::TAU * c.frequency_hz;
        (c.frequency_hz, c.amplitude / (omega * omega))
    })
}

/// The DCs of Figs 5 and 6, percent (the paper's 5 % increments).
fn duty_cycles() -> Vec<f64> {
    (1..=20).map(|k| 5.0 * k as f64).collect()
}

fn system(ctx: &Ctx) -> Result<AeroelasticSystem> {
    AeroelasticSystem::build(&ctx.clamped, Some(0.0)).context("clamped fin: cannot build")
}

/// A DC step run of the clamped fin, the paper's initial state, the model's Δt and duration
/// (`friction_duration_s` with friction).
fn step(
    sys: &AeroelasticSystem,
    u: f64,
    dc_percent: f64,
    friction: bool,
) -> Result<SimulationResult> {
    let options = SimulationOptions {
        friction,
        duration_s: sys.model.analysis.duration_for(friction),
        ..options_for_model(&sys.model)
    };
    simulate(sys, u, &DutyCommand::step(dc_percent / 100.0)?, options).with_context(|| {
        format!(
            "run at {u} m/s, DC {dc_percent} %{}",
            if friction { " with friction" } else { "" }
        )
    })
}

/// Several step runs in parallel, in order.
fn steps(sys: &AeroelasticSystem, cases: &[(f64, f64, bool)]) -> Result<Vec<SimulationResult>> {
    cases
        .par_iter()
        .map(|&(u, dc, friction)| step(sys, u, dc, friction))
        .collect()
}

/// The dominant component of the fin pitch in `band` over the run's second half (the steady
/// part, after the 0.35 s build-up): (frequency Hz, amplitude deg).
fn component(r: &SimulationResult, band: (f64, f64)) -> Option<(f64, f64)> {
    let h = &r.history;
    let from = h.time_s.len() / 2;
    dominant_component(&h.time_s[from..], &h.fin_pitch_deg[from..], band.0, band.1)
        .map(|c| (c.frequency_hz, c.amplitude))
}

fn settling(r: &SimulationResult) -> String {
    r.summary
        .settling_time_s
        .map_or("not settled".into(), |t| format!("{t:.2} s"))
}

pub(super) fn fig2(ctx: &Ctx) -> Result<Vec<Figure>> {
    let sys = system(ctx)?;
    let pwm = ctx.clamped.actuator.map_or(25.0, |a| a.pwm_frequency_hz);
    let runs = steps(
        &sys,
        &[
            (500.0, 20.0, false),
            (500.0, 40.0, false),
            (500.0, 20.0, true),
            (500.0, 40.0, true),
        ],
    )?;
    let [d20, d40, f20, f40] = &runs[..] else {
        unreachable!("four runs")
    };
    let mut fig = Figure::new(2, FIG2);
    let named = [
        ("dc20", d20),
        ("dc40", d40),
        ("dc20_friction", f20),
        ("dc40_friction", f40),
    ];
    ctx.histories(&mut fig, "fig02_step_500", &named)?;
    ctx.plot(
        &mut fig,
        "fig02_step_500",
        &history_plot(
            "Fig 2: fin pitch after a DC step at 500 m/s (no friction)",
            &[("DC 20 %", d20), ("DC 40 %", d40)],
        ),
    )?;
    ctx.plot(
        &mut fig,
        "fig02_step_500_friction",
        &history_plot(
            "Fig 2 (friction, not shown in the paper): fin pitch after a DC step at 500 m/s",
            &[("DC 20 %, friction", f20), ("DC 40 %, friction", f40)],
        ),
    )?;
    let near = |r: &SimulationResult| {
        r.summary
            .settling_time_s
            .is_some_and(|t| (t - 0.35).abs() <= 0.1)
    };
    fig.statements.push(Statement::new(
        "Steady state is achieved after about 0.35 s (DC 20 and 40 %)",
        "≈ 0.35 s",
        format!("{} / {}", settling(d20), settling(d40)),
        Verdict::of(near(d20) && near(d40)),
        "the settling time is set by the orifices (docs/calibration.md, \"Chosen values\")",
    ));
    let tooth = [d20, d40].map(|r| component(r, (0.5 * pwm, 1.5 * pwm)));
    let period_ok = tooth
        .iter()
        .all(|c| c.is_some_and(|(f, _)| (1.0 / f - 1.0 / pwm).abs() < 0.05 / pwm));
    fig.statements.push(Statement::new(
        "Each saw tooth is the response in a pneumatic cycle of 0.04 s",
        "0.04 s (25 Hz)",
        tooth
            .iter()
            .map(|c| c.map_or("none".into(), |(f, _)| format!("{:.4} s", 1.0 / f)))
            .collect::<Vec<_>>()
            .join(" / "),
        Verdict::of(period_ok),
        "the saw tooth does not follow the PWM period",
    ));
    let ripple = [d20, d40].map(ripple);
    let ripple_ok = ripple
        .iter()
        .all(|c| c.is_some_and(|(f, _)| (80.0..=120.0).contains(&f)));
    fig.statements.push(Statement::new(
        "Small sinusoidal structural oscillations of about 100 Hz ride on the saw tooth",
        "≈ 100 Hz",
        ripple
            .iter()
            .map(|c| {
                c.map_or("none".into(), |(f, a)| {
                    format!("{f:.0} Hz ({a:.3}° amplitude)")
                })
            })
            .collect::<Vec<_>>()
            .join(" / "),
        Verdict::of(ripple_ok),
        "our ripple is the PWM harmonic nearest the lightly damped pitch-bending mode (≈ 140 Hz): a uniform plate fin with 202 Hz bending cannot put it at 100 Hz (docs/calibration.md, \"The ripple\")",
    ));
    let ratio = |f: &SimulationResult, d: &SimulationResult| {
        f.summary.pitch_peak_to_peak_deg / d.summary.pitch_peak_to_peak_deg
    };
    let (r20, r40) = (ratio(f20, d20), ratio(f40, d40));
    let band = |r: f64| (0.2..=0.7).contains(&r);
    let verdict = if band(r20) && band(r40) {
        Verdict::Holds
    } else if r20 < 1.0 && r40 < 1.0 && (r20 >= 0.01 || r40 >= 0.01) {
        Verdict::Partly
    } else {
        Verdict::DoesNotHold
    };
    fig.statements.push(Statement::new(
        "With friction (f1 = 0.06, f2 = 0.08) the saw-tooth amplitudes become significantly smaller than without",
        "significantly smaller, still visible (read here as 20-70 % of the no-friction peak-to-peak)",
        format!(
            "{:.1} % / {:.1} % of the no-friction peak-to-peak at DC 20 / 40 %",
            100.0 * r20,
            100.0 * r40
        ),
        verdict,
        "with Eq 16's static term at the supply pressure the Coulomb capacity exceeds the pressure moment's swing and the fin is held (docs/calibration.md, \"Friction\")",
    ));
    Ok(vec![fig])
}

fn response_name(r: &SimulationResult) -> String {
    r.summary.response.name().replace('_', " ")
}

pub(super) fn fig3(ctx: &Ctx) -> Result<Vec<Figure>> {
    let sys = system(ctx)?;
    let runs = steps(
        &sys,
        &[
            (545.0, 20.0, false),
            (545.0, 40.0, false),
            (500.0, 20.0, false),
        ],
    )?;
    let [d20, d40, ref20] = &runs[..] else {
        unreachable!("three runs")
    };
    let mut fig = Figure::new(3, FIG3);
    let named = [("dc20", d20), ("dc40", d40)];
    ctx.histories(&mut fig, "fig03_step_545", &named)?;
    ctx.plot(
        &mut fig,
        "fig03_step_545",
        &history_plot(
            "Fig 3: fin pitch after a DC step at 545 m/s",
            &[("DC 20 %", d20), ("DC 40 %", d40)],
        ),
    )?;
    fig.statements.push(Statement::new(
        "At 545 m/s, DC 20 %, the system is still stable",
        "stable",
        response_name(d20),
        Verdict::of(d20.summary.response == Response::Converging),
        "the DC 20 % boundary lies below 545 m/s (docs/calibration.md, \"Targets\")",
    ));
    fig.statements.push(Statement::new(
        "At 545 m/s, DC 40 %, the system is unstable and diverges (flutter)",
        "diverging",
        response_name(d40),
        Verdict::of(d40.summary.response == Response::Diverging),
        "the DC 40 % boundary lies above 545 m/s (docs/calibration.md, \"Targets\")",
    ));
    let (a545, a500) = (
        ripple(d20).map_or(0.0, |c| c.1),
        ripple(ref20).map_or(0.0, |c| c.1),
    );
    fig.statements.push(Statement::new(
        "At DC 20 % the structural oscillations are larger than at 500 m/s (Fig 2)",
        "larger",
        format!("{a545:.4}° against {a500:.4}° (amplitude of the 60-400 Hz ripple)"),
        Verdict::of(a545 > a500),
        "the ripple's resonance moves away from the PWM harmonic as the speed rises",
    ));
    Ok(vec![fig])
}

pub(super) fn fig4(ctx: &Ctx) -> Result<Vec<Figure>> {
    let sys = system(ctx)?;
    let r = step(&sys, 540.0, 40.0, false)?;
    let mut fig = Figure::new(4, FIG4);
    ctx.histories(&mut fig, "fig04_step_540", &[("dc40", &r)])?;
    ctx.plot(
        &mut fig,
        "fig04_step_540",
        &history_plot(
            "Fig 4: fin pitch after a DC 40 % step at 540 m/s",
            &[("DC 40 %", &r)],
        ),
    )?;
    let c = &r.summary.classification;
    fig.statements.push(Statement::new(
        "At 540 m/s, DC 40 %, the response beats (the warning before flutter)",
        "beating",
        match c.envelope_growth_per_cycle {
            Some(g) => format!("{} (envelope ×{g:.3} per PWM cycle)", response_name(&r)),
            None => response_name(&r),
        },
        Verdict::of(r.summary.response == Response::Beating),
        "the beating band is a few m/s wide; its place depends on the calibration (docs/calibration.md, \"Targets\")",
    ));
    Ok(vec![fig])
}

/// One boundary task of Figs 5-6.
#[derive(Clone, Copy)]
enum Task {
    Paper { dc: f64, friction: bool },
    Floquet { dc: f64, friction: bool },
    Equivalent { dc: f64 },
}

enum Done {
    Row(Row),
    Equivalent(Result<Vec<EquivalentPoint>>),
}

/// The curve of one criterion as (DC, velocity) points, rows without a velocity left out.
fn curve(rows: &[&Row]) -> Vec<(f64, f64)> {
    rows.iter()
        .filter_map(|r| r.flutter_velocity_m_s.map(|u| (r.dc_percent, u)))
        .collect()
}

fn curve_table(points: &[(f64, f64)]) -> Table {
    let mut t = Table::new(&["dc_percent", "flutter_velocity_m_s"]);
    for &(d, u) in points {
        t.push(vec![d, u]);
    }
    t
}

fn min_at(points: &[(f64, f64)]) -> Option<(f64, f64)> {
    points.iter().copied().min_by(|a, b| a.1.total_cmp(&b.1))
}

fn spread(points: &[(f64, f64)]) -> Option<f64> {
    let max = points.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
    min_at(points).map(|(_, lo)| max - lo)
}

pub(super) fn figs5_6(ctx: &Ctx) -> Result<Vec<Figure>> {
    let sys = system(ctx)?;
    let model = &ctx.clamped;
    let dcs = duty_cycles();
    let search = Search::of_model(model);
    let reference = model.flight.velocity_m_s.unwrap_or(500.0);
    let velocities = model.analysis.velocities();
    let mut tasks = Vec::new();
    for &dc in &dcs {
        tasks.push(Task::Paper {
            dc,
            friction: false,
        });
        tasks.push(Task::Paper { dc, friction: true });
        tasks.push(Task::Floquet {
            dc,
            friction: false,
        });
        tasks.push(Task::Floquet { dc, friction: true });
        tasks.push(Task::Equivalent { dc });
    }
    let done: Vec<Done> = tasks
        .par_iter()
        .map(|&t| match t {
            Task::Paper { dc, friction } => {
                Done::Row(boundary_row(&sys, dc, Criterion::Paper, friction, &search))
            }
            Task::Floquet { dc, friction } => Done::Row(boundary_row(
                &sys,
                dc,
                Criterion::Floquet,
                friction,
                &search,
            )),
            Task::Equivalent { dc } => Done::Equivalent(
                equivalent_boundary(
                    &sys,
                    dc / 100.0,
                    reference,
                    options_for_model(model),
                    &velocities,
                )
                .with_context(|| format!("equivalent springs at DC {dc} %")),
            ),
        })
        .collect();
    let mut paper = Vec::new();
    let mut friction = Vec::new();
    let mut floquet = Vec::new();
    let mut floquet_friction = Vec::new();
    let mut equivalent = Vec::new();
    for (t, d) in tasks.iter().zip(&done) {
        match (t, d) {
            (
                Task::Paper {
                    friction: false, ..
                },
                Done::Row(r),
            ) => paper.push(r),
            (Task::Paper { friction: true, .. }, Done::Row(r)) => friction.push(r),
            (
                Task::Floquet {
                    friction: false, ..
                },
                Done::Row(r),
            ) => floquet.push(r),
            (Task::Floquet { friction: true, .. }, Done::Row(r)) => floquet_friction.push(r),
            (Task::Equivalent { .. }, Done::Equivalent(r)) => match r {
                Ok(points) => equivalent.extend(points.iter().cloned()),
                Err(e) => anyhow::bail!("{e:#}"),
            },
            _ => unreachable!("each task gives its kind of result"),
        }
    }
    for r in paper.iter().chain(&floquet) {
        if let Some(e) = &r.error {
            anyhow::bail!("boundary at DC {} %: {e}", r.dc_percent);
        }
    }

    // Fig 5.
    let mut fig5 = Figure::new(5, FIG5);
    let (p, f, q) = (curve(&paper), curve(&friction), curve(&floquet));
    // The exact boundary of the stick-slip orbit; a DC whose search did not resolve is left out
    // of the curve (its row in reproduce.json says why).
    let qf = curve(&floquet_friction);
    ctx.csv(&mut fig5, "fig05_paper_no_friction", &curve_table(&p))?;
    ctx.csv(&mut fig5, "fig05_paper_friction", &curve_table(&f))?;
    ctx.csv(&mut fig5, "fig05_floquet_no_friction", &curve_table(&q))?;
    ctx.csv(&mut fig5, "fig05_floquet_friction", &curve_table(&qf))?;
    let mut plot = Plot::new(
        "Fig 5: flutter velocity vs DC, no friction and friction",
        "duty cycle (%)",
        "flutter velocity (m/s)",
    )
    .line("no friction (paper criterion)", p.clone())
    .points("", p.clone())
    .line("no friction (Floquet, exact)", q.clone());
    if !f.is_empty() {
        plot = plot
            .line("friction (paper criterion)", f.clone())
            .points("", f.clone());
    }
    if !qf.is_empty() {
        plot = plot.points("friction (Floquet, stick law)", qf.clone());
    }
    ctx.plot(&mut fig5, "fig05_flutter_vs_dc", &plot)?;
    let lowest = min_at(&p);
    fig5.statements.push(Statement::new(
        "The minimal flutter velocities are reached at DC = 25-40 %",
        "DC 25-40 %",
        lowest.map_or("no boundary".into(), |(d, u)| {
            format!("{u:.1} m/s at DC {d:.0} % (Floquet: {})", {
                min_at(&q).map_or("none".into(), |(d, u)| format!("{u:.1} m/s at DC {d:.0} %"))
            })
        }),
        Verdict::of(lowest.is_some_and(|(d, _)| (25.0..=40.0).contains(&d))),
        "the depth and place of Fig 5's minimum are set by the gas calibration (docs/calibration.md)",
    ));
    let high: Vec<(f64, f64)> = p.iter().copied().filter(|x| x.0 >= 60.0).collect();
    let drop = match (p.first(), lowest) {
        (Some(first), Some(lo)) => first.1 - lo.1,
        _ => 0.0,
    };
    let high_spread = spread(&high);
    fig5.statements.push(Statement::new(
        "The flutter velocity varies little at high DC (the cylinder pressure approaches its maximum)",
        "small variation at high DC",
        high_spread.map_or("no boundary at DC ≥ 60 %".into(), |s| {
            format!("{s:.1} m/s over DC 60-100 %, against a {drop:.1} m/s drop from DC 5 % to the minimum")
        }),
        Verdict::of(high_spread.is_some_and(|s| s < 0.5 * drop)),
        "the high-DC end rises with the calibration's vent orifice (docs/calibration.md)",
    ));
    let no_flutter = friction
        .iter()
        .filter(|r| r.flutter_velocity_m_s.is_none() && r.error.is_none())
        .count();
    // (DC, friction / no-friction boundary) where both exist.
    let ratios: Vec<(f64, f64)> = paper
        .iter()
        .zip(&friction)
        .filter_map(|(a, b)| {
            Some((
                a.dc_percent,
                b.flutter_velocity_m_s? / a.flutter_velocity_m_s?,
            ))
        })
        .collect();
    let (min_dc, min_ratio) = ratios
        .iter()
        .copied()
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap_or((f64::NAN, f64::INFINITY));
    let all_ratio = ratios.len() == dcs.len();
    let held = no_flutter == dcs.len();
    let (ours, verdict) = if all_ratio {
        (
            format!(
                "+{:.1} % at least (DC {min_dc:.0} %; {} of {} DCs ≥ +20 %)",
                100.0 * (min_ratio - 1.0),
                ratios.iter().filter(|r| r.1 >= 1.2).count(),
                dcs.len()
            ),
            Verdict::of(min_ratio >= 1.2),
        )
    } else if held {
        (
            format!(
                "no flutter with friction up to {:.0} m/s at any DC (the fin is held)",
                search.max_m_s
            ),
            Verdict::Partly,
        )
    } else {
        (
            format!(
                "{} of {} DCs flutter with friction (lowest ratio +{:.1} % at DC {min_dc:.0} %)",
                ratios.len(),
                dcs.len(),
                100.0 * (min_ratio - 1.0)
            ),
            Verdict::Partly,
        )
    };
    fig5.statements.push(Statement::new(
        "The friction flutter velocities are larger than those without friction by 20 % and more",
        "+20 % and more",
        ours,
        verdict,
        if held {
            "friction holds the fin: the boundary is beyond the sweep, so the +20 % holds as a bound but Fig 5's friction curve does not exist (docs/calibration.md, \"Friction\")"
        } else {
            "where a DC falls short, the model's 2 s run reads a slow stick-slip transient as beating (longer runs converge; the Floquet criterion with friction does not depend on the run length): docs/calibration.md, \"Friction\""
        },
    ));
    let (sp, sf) = (spread(&p), spread(&f));
    fig5.statements.push(Statement::new(
        "With friction the flutter velocity is more sensitive to the DC (the hinge moment)",
        "larger variation over DC",
        match (sp, sf) {
            (Some(a), Some(b)) if all_ratio => {
                format!("{b:.1} m/s over DC with friction, {a:.1} m/s without")
            }
            _ => "no friction curve to compare".into(),
        },
        Verdict::of(all_ratio && matches!((sp, sf), (Some(a), Some(b)) if b > a)),
        "without a friction curve (the fin is held) there is no sensitivity to compare (docs/calibration.md, \"Friction\")",
    ));

    // Fig 6.
    let mut fig6 = Figure::new(6, FIG6);
    let eq = |s: Spring| -> Vec<(f64, f64)> {
        equivalent
            .iter()
            .filter(|e| e.spring == s)
            .filter_map(|e| e.flutter_velocity_m_s.map(|u| (e.dc_percent, u)))
            .collect()
    };
    let (emax, emean, emin) = (eq(Spring::Max), eq(Spring::Mean), eq(Spring::Min));
    let mut t = Table::new(&[
        "dc_percent",
        "stiffness_max_nm_per_rad",
        "stiffness_mean_nm_per_rad",
        "stiffness_min_nm_per_rad",
        "equivalent_max_flutter_velocity_m_s",
        "equivalent_mean_flutter_velocity_m_s",
        "equivalent_min_flutter_velocity_m_s",
    ]);
    for &dc in &dcs {
        let at = |s: Spring| {
            equivalent
                .iter()
                .find(|e| e.dc_percent == dc && e.spring == s)
        };
        if let (Some(a), Some(b), Some(c)) = (at(Spring::Max), at(Spring::Mean), at(Spring::Min))
            && let (Some(ua), Some(ub), Some(uc)) = (
                a.flutter_velocity_m_s,
                b.flutter_velocity_m_s,
                c.flutter_velocity_m_s,
            )
        {
            t.push(vec![
                dc,
                a.stiffness_nm_per_rad,
                b.stiffness_nm_per_rad,
                c.stiffness_nm_per_rad,
                ua,
                ub,
                uc,
            ]);
        }
    }
    ctx.csv(&mut fig6, "fig06_equivalent", &t)?;
    ctx.plot(
        &mut fig6,
        "fig06_equivalent_vs_nonlinear",
        &Plot::new(
            "Fig 6: flutter velocity vs DC, equivalent linear and nonlinear",
            "duty cycle (%)",
            "flutter velocity (m/s)",
        )
        .line("nonlinear (paper criterion)", p.clone())
        .points("", p.clone())
        .line("equivalent, max P/V", emax.clone())
        .line("equivalent, mean P/V", emean.clone())
        .line("equivalent, min P/V", emin.clone()),
    )?;
    // The flat high-DC end wiggles by a tenth of a m/s (the steady P/V's cycle sampling).
    let rise = emax
        .windows(2)
        .map(|w| w[1].1 - w[0].1)
        .fold(0.0_f64, f64::max);
    let falling = rise <= 0.5;
    fig6.statements.push(Statement::new(
        "The equivalent flutter speed falls as DC rises (larger springs from higher pressure)",
        "falling with DC",
        match (emax.first(), emax.last()) {
            (Some(a), Some(b)) => format!(
                "{:.1} m/s at DC {:.0} % to {:.1} m/s at DC {:.0} % (max P/V){}",
                a.1,
                a.0,
                b.1,
                b.0,
                if falling {
                    format!(", falling (no rise above {rise:.2} m/s)")
                } else {
                    format!(", rising by {rise:.2} m/s somewhere")
                }
            ),
            _ => "no equivalent boundary".into(),
        },
        Verdict::of(!emax.is_empty() && falling),
        "the equivalent spring does not grow with DC",
    ));
    let nl_at = |d: f64| p.iter().find(|x| x.0 == d).map(|x| x.1);
    let upto55: Vec<(f64, f64, f64, f64)> = emax
        .iter()
        .filter(|x| x.0 <= 55.0)
        .filter_map(|&(d, u)| {
            let umin = emin.iter().find(|x| x.0 == d)?.1;
            Some((d, u, umin, nl_at(d)?))
        })
        .collect();
    let conservative = upto55.iter().all(|&(_, u, _, nl)| u <= nl);
    let worst = upto55
        .iter()
        .map(|&(_, u, _, nl)| (nl - u) / nl)
        .fold(0.0_f64, f64::max);
    let beyond: Vec<f64> = emax
        .iter()
        .filter(|x| x.0 > 55.0)
        .filter_map(|&(d, u)| Some((nl_at(d)? - u) / nl_at(d)?))
        .collect();
    let worst_beyond = beyond.iter().copied().fold(0.0_f64, f64::max);
    fig6.statements.push(Statement::new(
        "The max-P/V equivalent spring is conservative and accurate up to DC 55 %",
        "conservative, accurate to DC 55 %",
        format!(
            "{} at DC 5-55 % (at most {:.1} % below the nonlinear boundary; {:.1} % beyond DC 55 %)",
            if conservative {
                "below the nonlinear boundary"
            } else {
                "above the nonlinear boundary somewhere"
            },
            100.0 * worst,
            100.0 * worst_beyond
        ),
        Verdict::of(!upto55.is_empty() && conservative && worst <= 0.05),
        "the equivalent spring neglects the pneumatic damping of the venting orifice (docs/boundaries.md)",
    ));
    Ok(vec![fig5, fig6])
}

pub(super) fn fig7(ctx: &Ctx) -> Result<Vec<Figure>> {
    let sys = system(ctx)?;
    let model = &ctx.clamped;
    let reference = model.flight.velocity_m_s.unwrap_or(500.0);
    let velocities = model.analysis.velocities();
    let mut fig = Figure::new(7, FIG7);
    let mut plot = Plot::new(
        "Fig 7: root loci of the pitch and bending branches, max P/V springs",
        "real part (1/s)",
        "frequency (Hz)",
    );
    let mut t = Table::new(&[
        "dc_percent",
        "velocity_m_s",
        "dynamic_pressure_pa",
        "pitch_re_1_s",
        "pitch_frequency_hz",
        "bending_re_1_s",
        "bending_frequency_hz",
    ]);
    // (DC, start pitch Hz, gap at start, gap at flutter, flutter q, pitch Hz at flutter).
    let mut measured = Vec::new();
    let rho = model.flight.atmosphere.density_kg_m3;
    for dc in [20.0, 40.0] {
        let points = equivalent_boundary(
            &sys,
            dc / 100.0,
            reference,
            options_for_model(model),
            &velocities,
        )
        .with_context(|| format!("equivalent spring at DC {dc} %"))?;
        let k = points
            .iter()
            .find(|p| p.spring == Spring::Max)
            .map(|p| p.stiffness_nm_per_rad)
            .context("no max-P/V spring")?;
        let f = linear_flutter(&sys.with_modal_pitch_spring(k), &velocities)?;
        let mut branches: Vec<_> = f.locus.branches.iter().collect();
        branches.sort_by(|a, b| {
            a.points[0]
                .frequency_hz
                .total_cmp(&b.points[0].frequency_hz)
        });
        let [pitch, bending] = branches[..2] else {
            anyhow::bail!("DC {dc} %: fewer than two branches");
        };
        for (a, b) in pitch.points.iter().zip(&bending.points) {
            t.push(vec![
                dc,
                a.parameter,
                0.5 * rho * a.parameter * a.parameter,
                a.eigenvalue_re,
                a.frequency_hz,
                b.eigenvalue_re,
                b.frequency_hz,
            ]);
        }
        for (name, br) in [("pitch", pitch), ("bending", bending)] {
            plot = plot.points(
                &format!("DC {dc:.0} % (K {k:.2} N·m/rad): {name}"),
                br.points
                    .iter()
                    .map(|q| (q.eigenvalue_re, q.frequency_hz))
                    .collect(),
            );
        }
        let lowest = f
            .lowest()
            .context("no linear flutter with the equivalent spring")?;
        let at = |br: &pneuflutter::flutter::Branch| {
            br.points
                .iter()
                .min_by(|a, b| {
                    (a.parameter - lowest.velocity_m_s)
                        .abs()
                        .total_cmp(&(b.parameter - lowest.velocity_m_s).abs())
                })
                .map_or(f64::NAN, |q| q.frequency_hz)
        };
        let start_pitch = pitch.points[0].frequency_hz;
        let start_gap = bending.points[0].frequency_hz - start_pitch;
        let pitch_at_flutter = at(pitch);
        let gap_at_flutter = at(bending) - pitch_at_flutter;
        measured.push((
            dc,
            start_pitch,
            start_gap,
            gap_at_flutter,
            lowest.dynamic_pressure_pa,
            pitch_at_flutter,
        ));
    }
    ctx.csv(&mut fig, "fig07_root_loci", &t)?;
    ctx.plot(&mut fig, "fig07_root_loci", &plot)?;
    let (d20, d40) = (measured[0], measured[1]);
    let rising = |m: (f64, f64, f64, f64, f64, f64)| m.5 > m.1 && m.3 < m.2;
    fig.statements.push(Statement::new(
        "The fin pitch frequency increases with the dynamic pressure and approaches the bending frequency; the two interact to produce flutter",
        "pitch rises towards bending",
        format!(
            "DC 20 %: pitch {:.1} → {:.1} Hz, gap to bending {:.1} → {:.1} Hz at flutter",
            d20.1, d20.5, d20.2, d20.3
        ),
        Verdict::of(rising(d20) && rising(d40)),
        "the pitch branch does not approach the bending branch",
    ));
    fig.statements.push(Statement::new(
        "A larger DC (stiffer equivalent spring) starts the pitch branch higher, and flutter comes at a lower dynamic pressure",
        "higher start, lower flutter q",
        format!(
            "pitch starts at {:.1} / {:.1} Hz, flutter at q = {:.0} / {:.0} Pa (DC 20 / 40 %)",
            d20.1, d40.1, d20.4, d40.4
        ),
        Verdict::of(d40.1 > d20.1 && d40.4 < d20.4),
        "the spring of the higher DC is not stiffer",
    ));
    Ok(vec![fig])
}
