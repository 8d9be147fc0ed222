//! The chordwise-tailoring figures (paper Figs 8-9): the flutter velocity at DC 0 against the
//! rear-part stiffness ratio E2/E0 (E1 = 2E0 − E2 keeps the bending frequency), and the
//! flutter velocity against the commanded fin lift for the nominal and the tailored fin. Both
//! are `study` runs of the clamped fin (Floquet criterion; DC 0 is the vented equilibrium).

use std::path::Path;

use anyhow::Result;
use indicatif::ProgressBar;
use pneuflutter::report::{Plot, Table};

use super::super::boundary::{Criterion, RangeFlags};
use super::super::study::{Plan, StudyRow, Vary};
use super::{Ctx, Figure, Statement, Verdict};

pub(super) const FIG8: &str = "Flutter velocity vs rear-part stiffness ratio, DC 0";
pub(super) const FIG9: &str = "Flutter velocity vs commanded fin lift, nominal and modified";

const KEY: &str = "structure.fin.rear_modulus_ratio";

/// (DC percent, flutter velocity m/s, lift N) of one row of Fig 9.
type LiftPoint = (f64, f64, f64);

fn study(ctx: &Ctx, ratios: &[f64], dcs: &[f64]) -> Result<Vec<StudyRow>> {
    let varies = [Vary {
        key: KEY.into(),
        values: ratios.to_vec(),
    }];
    let plan = Plan {
        table: &ctx.clamped_table,
        path: Path::new("built-in:examples/clamped_fin.toml"),
        varies: &varies,
        dcs,
        criterion: Criterion::Floquet,
        friction: false,
        range: RangeFlags {
            velocity_start: None,
            velocity_max: None,
        },
    };
    let variants = plan.variants(ratios.len())?;
    let rows = plan.rows(&variants, &ProgressBar::hidden(), None);
    if let Some(r) = rows.iter().find(|r| r.row.error.is_some()) {
        anyhow::bail!(
            "{KEY} = {}, DC {} %: {}",
            r.variant[KEY],
            r.row.dc_percent,
            r.row.error.as_deref().unwrap_or_default()
        );
    }
    Ok(rows)
}

fn ratio(r: &StudyRow) -> f64 {
    r.variant[KEY].as_f64().unwrap_or(f64::NAN)
}

pub(super) fn fig8(ctx: &Ctx) -> Result<Vec<Figure>> {
    let ratios = [1.0, 0.8, 0.6, 0.4, 0.2, 0.1];
    let rows = study(ctx, &ratios, &[0.0])?;
    let mut fig = Figure::new(8, FIG8);
    let mut t = Table::new(&[
        "rear_modulus_ratio",
        "flutter_velocity_m_s",
        "frequency_hz",
        "bending_frequency_hz",
    ]);
    let mut pts = Vec::new();
    for r in &rows {
        if let (Some(u), Some(f), Some(b)) = (
            r.row.flutter_velocity_m_s,
            r.row.frequency_hz,
            r.bending_frequency_hz,
        ) {
            t.push(vec![ratio(r), u, f, b]);
            pts.push((ratio(r), u));
        }
    }
    ctx.csv(&mut fig, "fig08_tailoring_dc0", &t)?;
    ctx.plot(
        &mut fig,
        "fig08_tailoring_dc0",
        &Plot::new(
            "Fig 8: flutter velocity vs rear-part stiffness ratio E2/E0, DC 0",
            "E2/E0",
            "flutter velocity (m/s)",
        )
        .line("DC 0 (vented equilibrium)", pts.clone())
        .points("", pts.clone()),
    )?;
    let all = pts.len() == ratios.len();
    let rising = all && pts.windows(2).all(|w| w[1].1 > w[0].1);
    fig.statements.push(Statement::new(
        "Reducing the rear chordwise stiffness increases the flutter velocity",
        "V_F rises as E2/E0 falls",
        match (pts.first(), pts.last()) {
            (Some(a), Some(b)) => format!(
                "{:.1} m/s at E2/E0 = {} to {:.1} m/s at {} ({:+.1} %){}",
                a.1,
                a.0,
                b.1,
                b.0,
                100.0 * (b.1 / a.1 - 1.0),
                if rising {
                    ", monotone"
                } else {
                    ", not monotone"
                }
            ),
            _ => "no boundary".into(),
        },
        Verdict::of(rising),
        "the tailored fin's flutter mechanism changes",
    ));
    let bend: Vec<f64> = rows.iter().filter_map(|r| r.bending_frequency_hz).collect();
    let original = bend.first().copied().unwrap_or(f64::NAN);
    let (lo, hi) = bend
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    let change = bend
        .iter()
        .map(|b| (b / original - 1.0).abs())
        .fold(0.0_f64, f64::max);
    let complete = bend.len() == ratios.len();
    fig.statements.push(Statement::new(
        "E1 = 2E0 − E2 keeps the fin bending frequency at its original value",
        "bending frequency kept",
        format!(
            "{lo:.1}-{hi:.1} Hz, within {:.1} % of the original {original:.1} Hz",
            100.0 * change
        ),
        if complete && change <= 0.02 {
            Verdict::Holds
        } else if complete && change <= 0.05 {
            Verdict::Partly
        } else {
            Verdict::DoesNotHold
        },
        "E1 = 2E0 − E2 keeps the mean modulus, not the bending stiffness: the stiffer front and softer rear change the mode shape, so the frequency moves by a few percent (docs/calibration.md, \"The paper, reproduced\")",
    ));
    Ok(vec![fig])
}

pub(super) fn fig9(ctx: &Ctx) -> Result<Vec<Figure>> {
    let dcs: Vec<f64> = (1..=12).map(|k| 5.0 * k as f64).collect();
    let rows = study(ctx, &[1.0, 0.1], &dcs)?;
    let mut fig = Figure::new(9, FIG9);
    let mut t = Table::new(&[
        "rear_modulus_ratio",
        "dc_percent",
        "lift_n",
        "flutter_velocity_m_s",
    ]);
    let mut plot = Plot::new(
        "Fig 9: flutter velocity vs commanded fin lift",
        "fin lift (N)",
        "flutter velocity (m/s)",
    );
    let mut by_ratio: Vec<Vec<LiftPoint>> = vec![Vec::new(), Vec::new()];
    for r in &rows {
        if let (Some(u), Some(l)) = (r.row.flutter_velocity_m_s, r.lift_n) {
            t.push(vec![ratio(r), r.row.dc_percent, l, u]);
            let k = usize::from(ratio(r) != 1.0);
            by_ratio[k].push((r.row.dc_percent, u, l));
        }
    }
    for (k, name) in [(0, "nominal, E2/E0 = 1"), (1, "modified, E2/E0 = 0.1")] {
        let pts: Vec<(f64, f64)> = by_ratio[k].iter().map(|&(_, u, l)| (l, u)).collect();
        plot = plot.line(name, pts.clone()).points("", pts);
    }
    ctx.csv(&mut fig, "fig09_lift", &t)?;
    ctx.plot(&mut fig, "fig09_lift", &plot)?;
    let pairs: Vec<(LiftPoint, LiftPoint)> = by_ratio[0]
        .iter()
        .filter_map(|&a| Some((a, *by_ratio[1].iter().find(|b| b.0 == a.0)?)))
        .collect();
    let gains: Vec<f64> = pairs.iter().map(|(a, b)| b.1 / a.1 - 1.0).collect();
    let (gmin, gmax) = gains
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    let complete = pairs.len() == dcs.len();
    fig.statements.push(Statement::new(
        "Tailoring (E2/E0 = 0.1) raises the flutter velocity significantly, up to about 10 %",
        "up to ≈ 10 %",
        format!(
            "+{:.1} to +{:.1} % over DC 5-60 %",
            100.0 * gmin,
            100.0 * gmax
        ),
        Verdict::of(complete && gmin > 0.0 && (0.05..=0.15).contains(&gmax)),
        "the gain from the softer rear part depends on the fin's mode shapes (docs/calibration.md)",
    ));
    let lift_kept = pairs.iter().all(|(a, b)| b.2 >= 0.97 * a.2);
    let lift_ratio = pairs
        .iter()
        .map(|(a, b)| b.2 / a.2 - 1.0)
        .fold(f64::INFINITY, f64::min);
    fig.statements.push(Statement::new(
        "The gain comes without degrading the missile's maneuverability (the same commanded lift)",
        "lift kept",
        format!(
            "the modified fin's lift at each DC is at least {:+.1} % of the nominal's",
            100.0 * lift_ratio
        ),
        Verdict::of(complete && lift_kept),
        "the softer rear part reduces the fin's lift at the same DC",
    ));
    Ok(vec![fig])
}
