//! `pneuflutter run MODEL` on a model analysed in the frequency domain (a typical section with
//! Theodorsen aerodynamics, a `[structure.modal]` with a one-Mach `Q(ik)` table, a fin with
//! strip theory): what that model supports, in one report. Its modes (the coupled in-vacuo
//! modes, or the fin's finite elements), linear flutter by all three methods (p-k, k, and the
//! root locus of the rational-function state space, each by [`pneuflutter::analysis::flutter`]
//! with the outputs of `flutter --out` in `pk/`, `k/`, `root_locus/`: V-g, V-f, the locus, the
//! RFA fit report), their onsets side by side, and `report.md`. A method the model does not
//! take is listed with the library's reason, not silently left out. With an `[actuator]` (a
//! modal model with its `hinge_pitch`, as `export` writes one) the report adds the nonlinear
//! part of the main job ([`super::run_nonlinear`]: the Floquet boundary vs DC, the equivalent
//! springs of Eq 17, the DC-step histories), or the reason it cannot be computed.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Result;
use pneuflutter::analysis::method::SectionFlutterReport;
use pneuflutter::analysis::{
    FlutterMethod, FlutterReport, FlutterRequest, ModesReport, OptionNames, flutter, modes,
};
use pneuflutter::model::Model;
use pneuflutter::output::files::write_atomic;
use pneuflutter::report::write_json;

use super::run_nonlinear::{NonlinearSection, nonlinear_section};

/// One method's outcome: its summary (the `flutter --json` object), or why it does not apply.
#[derive(serde::Serialize)]
struct MethodOutcome<'a> {
    method: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    result: Option<&'a SectionFlutterReport>,
    #[serde(skip_serializing_if = "Option::is_none")]
    refused: Option<String>,
}

#[derive(serde::Serialize)]
struct SectionRunSummary<'a> {
    model: &'a str,
    modes: &'a ModesReport,
    flutter: Vec<MethodOutcome<'a>>,
    /// With an `[actuator]`: the nonlinear boundary and equivalent springs, or why not.
    #[serde(skip_serializing_if = "Option::is_none")]
    nonlinear: Option<&'a NonlinearSection>,
    #[serde(skip_serializing_if = "Option::is_none")]
    nonlinear_refused: Option<String>,
}

/// The three methods in the report's order, with their output folders.
const METHODS: [(FlutterMethod, &str); 3] = [
    (FlutterMethod::Pk, "pk"),
    (FlutterMethod::K, "k"),
    (FlutterMethod::RootLocus, "root_locus"),
];

pub fn run(model: &Model, dir: &Path, json: bool) -> Result<()> {
    let m = modes(model, None, &OptionNames::FLAGS)?;
    let results: Vec<(FlutterMethod, &str, Result<FlutterReport, String>)> = METHODS
        .iter()
        .map(|&(method, folder)| {
            let request = FlutterRequest {
                method,
                ..FlutterRequest::default()
            };
            let r = flutter(model, &request).map_err(|e| {
                std::iter::once(e.to_string())
                    .chain(pneuflutter::errors::new_causes(&e))
                    .collect::<Vec<_>>()
                    .join(": ")
            });
            (method, folder, r)
        })
        .collect();
    std::fs::create_dir_all(dir)?;
    match &m.structure {
        Some(structure) => super::modes::write_modes(dir, structure)?,
        None => super::modes::write_modal(dir, &m)?,
    }
    let mut outcomes = Vec::new();
    for (method, folder, r) in &results {
        let outcome = match r {
            Ok(FlutterReport::Section(s)) => {
                let sub = dir.join(folder);
                super::section::write_outputs(&sub, &s.system, &s.result, &model.name)?;
                write_json(&sub.join("summary.json"), s)?;
                MethodOutcome {
                    method: method.name(),
                    result: Some(s),
                    refused: None,
                }
            }
            Ok(FlutterReport::MatchPoint(_)) => {
                anyhow::bail!(
                    "{}: a frequency-domain model gave a match-point result",
                    model.file.display()
                )
            }
            Err(reason) => MethodOutcome {
                method: method.name(),
                result: None,
                refused: Some(reason.clone()),
            },
        };
        outcomes.push(outcome);
    }
    // The nonlinear part, searched from the p-k onset (else the first method's).
    let onset = outcomes
        .iter()
        .filter_map(|o| o.result.and_then(|r| r.flutter.first()))
        .map(|p| p.velocity_m_s)
        .next();
    let bar = if json {
        indicatif::ProgressBar::hidden()
    } else {
        super::boundary::progress(0, false, "duty cycles")
    };
    let (nonlinear, nonlinear_refused) = match nonlinear_section(model, onset, dir, &bar) {
        Ok(n) => (n, None),
        Err(e) => (None, Some(super::boundary::error_text(&e))),
    };
    bar.finish_and_clear();
    let summary = SectionRunSummary {
        model: &model.name,
        modes: &m,
        flutter: outcomes,
        nonlinear: nonlinear.as_ref(),
        nonlinear_refused,
    };
    write_json(&dir.join("summary.json"), &summary)?;
    write_atomic(&dir.join("report.md"), markdown(model, &summary).as_bytes())?;
    if json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        println!(
            "{}: report written to {}",
            model.name,
            dir.join("report.md").display()
        );
        for o in &summary.flutter {
            match (o.result, &o.refused) {
                (Some(s), _) => match s.flutter.first() {
                    Some(p) => println!(
                        "  {:10} {} at {:.3} m/s, {:.3} Hz ({})",
                        o.method,
                        super::section::kind_label(p.kind),
                        p.velocity_m_s,
                        p.frequency_hz,
                        p.mode
                    ),
                    None => println!(
                        "  {:10} no onset in {:.1}-{:.1} m/s",
                        o.method, s.velocity_min_m_s, s.velocity_max_m_s
                    ),
                },
                (None, Some(why)) => println!("  {:10} not available: {why}", o.method),
                (None, None) => {}
            }
        }
    }
    Ok(())
}

fn markdown(model: &Model, s: &SectionRunSummary) -> String {
    let mut md = String::new();
    let _ = writeln!(md, "# pneuflutter report: {}\n", model.name);
    let _ = writeln!(md, "{}\n", model.description);
    let atm = model.flight.atmosphere;
    let _ = writeln!(
        md,
        "Model file: `{}`. Altitude {} m (ρ = {:.4} kg/m³, a = {:.2} m/s). A model analysed in the frequency domain: its modes, and linear flutter by p-k, k and the root locus of the rational-function state space (Eq 4-5 into Eq 9).\n",
        model.file.display(),
        model.flight.altitude_m,
        atm.density_kg_m3,
        atm.speed_of_sound_m_s
    );
    let _ = writeln!(
        md,
        "## Normal modes\n\n| mode | frequency (Hz) | kind | description |\n| --- | --- | --- | --- |"
    );
    for m in &s.modes.modes {
        let _ = writeln!(
            md,
            "| {} | {:.4} | {} | {} |",
            m.number,
            m.frequency_hz,
            format!("{:?}", m.kind).to_lowercase(),
            m.description
        );
    }
    let _ = writeln!(
        md,
        "\n## Linear flutter by three methods\n\n| method | onset | velocity (m/s) | frequency (Hz) | k | branch |\n| --- | --- | --- | --- | --- | --- |"
    );
    for o in &s.flutter {
        match (o.result, &o.refused) {
            (Some(r), _) if r.flutter.is_empty() => {
                let _ = writeln!(
                    md,
                    "| {} | none in {:.1}-{:.1} m/s | | | | |",
                    o.method, r.velocity_min_m_s, r.velocity_max_m_s
                );
            }
            (Some(r), _) => {
                for p in &r.flutter {
                    let _ = writeln!(
                        md,
                        "| {} | {} | {:.3} | {:.3} | {:.4} | {} |",
                        o.method,
                        super::section::kind_label(p.kind),
                        p.velocity_m_s,
                        p.frequency_hz,
                        p.reduced_frequency,
                        p.mode
                    );
                }
            }
            (None, Some(why)) => {
                let _ = writeln!(md, "| {} | not available: {why} | | | | |", o.method);
            }
            (None, None) => {}
        }
    }
    for o in &s.flutter {
        let Some(r) = o.result else { continue };
        let folder = METHODS
            .iter()
            .find(|(m, _)| m.name() == o.method)
            .map_or("", |(_, f)| f);
        let _ = writeln!(md, "\n### {}\n", o.method);
        for w in &r.warnings {
            let _ = writeln!(md, "- warning: {w}");
        }
        if o.method == "root-locus" {
            let _ = writeln!(
                md,
                "Rational fit: {:?}, lags {:?}, largest relative error {:.2e} (`{folder}/rfa_fit_error.csv`). The root locus leaves out the structural damping g = {}.\n\n![root locus]({folder}/root_locus.png)\n",
                r.rfa,
                r.rfa_lags.as_deref().unwrap_or(&[]),
                r.rfa_fit_max_relative_error.unwrap_or(f64::NAN),
                r.structural_damping_g
            );
        } else {
            let _ = writeln!(
                md,
                "![V-g]({folder}/vg.png)\n\n![V-f]({folder}/vf.png)\n\nHistories: `{folder}/vg.csv`, `{folder}/flutter_summary.txt`.\n"
            );
        }
    }
    if let Some(n) = s.nonlinear {
        md.push('\n');
        md.push_str(&super::run_nonlinear::markdown(n));
    } else if let Some(why) = &s.nonlinear_refused {
        let _ = writeln!(
            md,
            "\n## Nonlinear flutter boundary vs duty cycle\n\nNot computed: {why}\n"
        );
    }
    let _ = writeln!(
        md,
        "Files: `modes.csv`, the mode shapes, `summary.json`, and per method its folder with `summary.json`; every plot also as SVG."
    );
    md
}
