//! `pneuflutter equivalent MODEL [--dc LIST] [--velocity U] [--with-nonlinear] [--json]
//! [--out DIR]`: the equivalent linear system of Eq 17 — hinge springs from the steady-state
//! `P/V` (max, mean, min) of a nonlinear run at each DC, linear flutter of the fin held by each
//! (the paper's Fig 6, optionally with the nonlinear paper-criterion boundary), and the root
//! loci of the pitch and bending branches vs dynamic pressure (Fig 7).

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use pneuflutter::analysis::equivalent::{
    EquivalentNames, EquivalentPoint, EquivalentReport as Summary, EquivalentRequest, Spring,
    equivalent,
};
use pneuflutter::analysis::linear_flutter::{default_velocities, linear_flutter};
use pneuflutter::output::write_records;
use pneuflutter::report::plot::Plot;
use pneuflutter::report::write_json;
use pneuflutter::system::AeroelasticSystem;

use super::boundary::progress;

#[derive(clap::Args)]
pub struct Args {
    /// Model file (TOML) with an [actuator] table.
    pub model: PathBuf,
    /// Duty cycles, percent, comma-separated (default 0, 5, …, 100).
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    pub dc: Option<Vec<f64>>,
    /// Velocity of the nonlinear run whose steady-state P/V defines the springs, m/s
    /// (default: the model's [flight] velocity_m_s).
    #[arg(long)]
    pub velocity: Option<f64>,
    /// Also compute the nonlinear boundary by the paper's criterion (no friction) for Fig 6.
    #[arg(long)]
    pub with_nonlinear: bool,
    /// First velocity of the nonlinear search, m/s (default: 90 % of the lowest equivalent
    /// flutter velocity, not below the model's velocity_min_m_s — far below flutter the static
    /// deflection at high DC can reach the divergence guard).
    #[arg(long)]
    pub velocity_start: Option<f64>,
    /// Print the JSON summary on stdout (nothing else).
    #[arg(long)]
    pub json: bool,
    /// Write equivalent.csv, flutter_vs_dc.png/.svg, root_loci.png/.svg and summary.json here.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

pub fn run(a: Args) -> Result<()> {
    let model = super::load_model(&a.model)?;
    let request = EquivalentRequest {
        dc_percent: a.dc.clone(),
        velocity_m_s: a.velocity,
        with_nonlinear: a.with_nonlinear,
        velocity_start_m_s: a.velocity_start,
        names: EquivalentNames::FLAGS,
    };
    let n_dcs = a.dc.as_ref().map_or(21, Vec::len);
    let bar = progress(
        n_dcs * if a.with_nonlinear { 2 } else { 1 },
        a.json,
        "duty cycles",
    );
    bar.set_message("equivalent system");
    let summary = equivalent(&model, &request, &|| bar.inc(1))?;
    bar.finish_and_clear();
    if let Some(dir) = &a.out {
        let sys = AeroelasticSystem::build(&model, Some(0.0)).with_context(|| {
            format!("{}: cannot build the aeroelastic system", a.model.display())
        })?;
        write_outputs(dir, &sys, &summary, &default_velocities(&sys))?;
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        print_human(&summary);
    }
    let failed = summary
        .nonlinear
        .iter()
        .flatten()
        .filter(|r| r.error.is_some())
        .count();
    if failed > 0 {
        anyhow::bail!(
            "{}: {failed} nonlinear boundaries failed; the table has the reason per row",
            a.model.display()
        );
    }
    Ok(())
}

fn write_outputs(
    dir: &Path,
    sys: &AeroelasticSystem,
    s: &Summary,
    velocities: &[f64],
) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    write_records(&dir.join("equivalent.csv"), &s.boundary)?;

    // Fig 6: flutter velocity vs DC, equivalent springs and (optionally) the nonlinear boundary.
    let mut plot = Plot::new(
        &format!(
            "{}: equivalent linear vs nonlinear flutter velocity",
            s.model
        ),
        "duty cycle (%)",
        "flutter velocity (m/s)",
    );
    for spring in Spring::ALL {
        let pts = s
            .boundary
            .iter()
            .filter(|p| p.spring == spring)
            .filter_map(|p| p.flutter_velocity_m_s.map(|u| (p.dc_percent, u)))
            .collect();
        plot = plot.line(&format!("equivalent, {} P/V", spring.name()), pts);
    }
    if let Some(nl) = &s.nonlinear {
        let pts = nl
            .iter()
            .filter_map(|r| r.flutter_velocity_m_s.map(|u| (r.dc_percent, u)))
            .collect();
        plot = plot.line("nonlinear (paper criterion)", pts);
    }
    plot.write(&dir.join("flutter_vs_dc"))?;

    // Fig 7: root loci of the two lowest branches (fin pitch and bending) vs dynamic pressure
    // for the max-P/V springs of up to five duty cycles spread over the list.
    let max_points: Vec<&EquivalentPoint> = s
        .boundary
        .iter()
        .filter(|p| p.spring == Spring::Max)
        .collect();
    let pick: Vec<&EquivalentPoint> = if max_points.len() <= 5 {
        max_points
    } else {
        (0..5)
            .map(|i| max_points[i * (max_points.len() - 1) / 4])
            .collect()
    };
    let mut loci = Plot::new(
        &format!(
            "{}: root loci of the pitch and bending branches (max P/V springs)",
            s.model
        ),
        "real part (1/s)",
        "frequency (Hz)",
    );
    for p in pick {
        let held = sys.with_modal_pitch_spring(p.stiffness_nm_per_rad);
        let f = linear_flutter(&held, velocities)?;
        if f.locus.branches.is_empty() {
            // A lag-state system (tabulated Q with lag terms): its onset comes from the largest
            // real part, without branch tracking; plot its two lowest oscillating roots at each
            // velocity (lag roots are real), which is what Fig 7's points show.
            loci = loci.points(
                &format!(
                    "DC {:.0} %, K {:.2} N·m/rad: two lowest roots (lag-state system, untracked)",
                    p.dc_percent, p.stiffness_nm_per_rad
                ),
                lowest_oscillating_roots(&held, velocities, 2)?,
            );
            continue;
        }
        let mut branches: Vec<_> = f.locus.branches.iter().collect();
        branches.sort_by(|a, b| {
            a.points[0]
                .frequency_hz
                .total_cmp(&b.points[0].frequency_hz)
        });
        for br in branches.into_iter().take(2) {
            let pts = br
                .points
                .iter()
                .map(|q| (q.eigenvalue_re, q.frequency_hz))
                .collect();
            loci = loci.points(
                &format!(
                    "DC {:.0} %, K {:.2} N·m/rad: {}",
                    p.dc_percent, p.stiffness_nm_per_rad, br.mode_name
                ),
                pts,
            );
        }
    }
    loci.write(&dir.join("root_loci"))?;
    write_json(&dir.join("summary.json"), s)?;
    Ok(())
}

/// `(Re λ, Im λ / 2π)` of the `count` lowest-frequency roots with `Im λ > 0` of the
/// time-domain state space at each velocity.
fn lowest_oscillating_roots(
    sys: &AeroelasticSystem,
    velocities: &[f64],
    count: usize,
) -> Result<Vec<(f64, f64)>> {
    let mut pts = Vec::new();
    for &u in velocities {
        let a = sys
            .time_state_space(u)
            .with_context(|| format!("state space at {u} m/s"))?
            .a;
        let mut roots: Vec<_> = a
            .eigenvalues()
            .map_err(|e| anyhow::anyhow!("eigenvalues at {u} m/s: {e:?}"))?
            .into_iter()
            .filter(|z| z.im > 0.0)
            .collect();
        roots.sort_by(|x, y| x.im.total_cmp(&y.im));
        pts.extend(
            roots
                .iter()
                .take(count)
                .map(|z| (z.re, z.im / std::f64::consts::TAU)),
        );
    }
    Ok(pts)
}

fn print_human(s: &Summary) {
    println!(
        "equivalent springs from the steady P/V at {:.0} m/s (Eq 17, both cylinders)",
        s.reference_velocity_m_s
    );
    println!("DC (%)  spring  K (N·m/rad)  flutter (m/s)  frequency (Hz)");
    for p in &s.boundary {
        println!(
            "{:6.1}  {:6}  {:11.3}  {:>13}  {:>14}",
            p.dc_percent,
            p.spring.name(),
            p.stiffness_nm_per_rad,
            match (p.flutter_velocity_m_s, p.unstable_at_sweep_start_m_s) {
                (Some(u), _) => format!("{u:.1}"),
                (None, Some(u)) => format!("< {u:.1} (unstable at the sweep start)"),
                (None, None) => "none".into(),
            },
            p.frequency_hz.map_or("-".into(), |f| format!("{f:.1}"))
        );
    }
    if let Some(nl) = &s.nonlinear {
        println!("nonlinear boundary (paper criterion, no friction):");
        for r in nl {
            let u = r
                .flutter_velocity_m_s
                .map_or("none".into(), |u| format!("{u:.1}"));
            println!(
                "{:6.1}  {:>13}{}",
                r.dc_percent,
                u,
                super::boundary::row_note(r)
            );
        }
    }
    println!("done in {:.2} s", s.wall_time_s);
}
