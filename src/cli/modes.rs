//! `pneuflutter modes MODEL [--json] [--out DIR]`: flags → [`pneuflutter::analysis::modes`]
//! (finite elements, or the coupled in-vacuo modes of a section or modal model) → printed,
//! `modes.csv`, the shapes and `summary.json` written.

use std::path::PathBuf;

use anyhow::Result;
use pneuflutter::analysis::{ModesReport, OptionNames, modes};
use pneuflutter::report::{Table, write_json};
use pneuflutter::structure::modal::{Mode, ModeKind};
use pneuflutter::system::BuiltStructure;

#[derive(clap::Args)]
pub struct Args {
    /// Model file (TOML).
    model: PathBuf,
    /// Hinge spring for the modes, N·m/rad (overrides the model; 0 = free pitch).
    #[arg(long, allow_negative_numbers = true)]
    pitch_stiffness: Option<f64>,
    /// Print a JSON summary on stdout.
    #[arg(long)]
    json: bool,
    /// Write modes.csv, mode_shapes.csv and summary.json into this directory.
    #[arg(long)]
    out: Option<PathBuf>,
}

/// `modes.csv` and `modal_shapes.csv` of a typical section or a `[structure.modal]`.
pub(crate) fn write_modal(dir: &std::path::Path, r: &ModesReport) -> Result<()> {
    let (Some(coordinates), Some(shapes)) = (&r.coordinates, &r.shapes) else {
        return Ok(());
    };
    let mut t = Table::new(&["mode_number", "frequency_hz", "rigid"]);
    for m in &r.modes {
        t.push(vec![
            m.number as f64,
            m.frequency_hz,
            f64::from(u8::from(m.kind == ModeKind::Rigid)),
        ]);
    }
    t.write_csv(&dir.join("modes.csv"))?;
    // One row per generalized coordinate (index as in `coordinates`), one column per mode.
    let mut cols = vec!["coordinate".to_string()];
    cols.extend(r.modes.iter().map(|m| format!("mode{}_shape", m.number)));
    let mut s = Table {
        columns: cols,
        rows: Vec::new(),
    };
    for i in 0..coordinates.len() {
        let mut row = vec![i as f64];
        row.extend(shapes.iter().map(|sh| sh[i]));
        s.push(row);
    }
    s.write_csv(&dir.join("modal_shapes.csv"))?;
    Ok(())
}

fn print_modes(name: &str, modes: &[Mode]) {
    println!("{name}: {} modes", modes.len());
    for m in modes {
        println!(
            "  {:2}  {:10.3} Hz  {:8}  {}",
            m.number,
            m.frequency_hz,
            format!("{:?}", m.kind).to_lowercase(),
            m.description
        );
    }
}

pub fn run(a: Args) -> Result<()> {
    let model = super::load_model(&a.model)?;
    let r = modes(&model, a.pitch_stiffness, &OptionNames::FLAGS)?;
    if let Some(dir) = &a.out {
        match &r.structure {
            Some(structure) => write_modes(dir, structure)?,
            None => write_modal(dir, &r)?,
        }
        write_json(&dir.join("summary.json"), &r)?;
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&r)?);
    } else {
        print_modes(&model.name, &r.modes);
        if let Some(l) = r.missile {
            println!(
                "  half model ({} DOFs): {:.3} kg, centre of mass at {:.4} m, pitch inertia {:.4} kg·m²; hinge at {:.4} m, actuator backup at {:.4} m",
                l.n_dofs,
                l.half_model_mass_kg,
                l.center_of_mass_station_m,
                l.half_model_pitch_inertia_kg_m2,
                l.hinge_station_m,
                l.actuator_backup_station_m
            );
        }
    }
    Ok(())
}

/// modes.csv (frequencies) and mode_shapes.csv (nodal deflection of every mode).
pub fn write_modes(dir: &std::path::Path, structure: &BuiltStructure) -> Result<()> {
    let modes = &structure.modal().modes;
    let mut t = Table::new(&[
        "mode_number",
        "frequency_hz",
        "rigid",
        "relative_pitch_rad_per_unit",
    ]);
    for (m, r) in modes.iter().zip(&structure.modal().relative_pitch) {
        t.push(vec![
            m.number as f64,
            m.frequency_hz,
            f64::from(u8::from(
                m.kind == pneuflutter::structure::modal::ModeKind::Rigid,
            )),
            *r,
        ]);
    }
    t.write_csv(&dir.join("modes.csv"))?;
    let shapes = structure.nodal_shapes();
    let mut cols = vec!["x_m".to_string(), "y_m".to_string()];
    cols.extend(modes.iter().map(|m| format!("mode{}_w_m", m.number)));
    let mut s = Table {
        columns: cols,
        rows: Vec::new(),
    };
    for (node, xy) in shapes.nodes.iter().enumerate() {
        let mut row = vec![xy[0], xy[1]];
        row.extend(shapes.w.iter().map(|w| w[node]));
        s.push(row);
    }
    s.write_csv(&dir.join("mode_shapes.csv"))?;
    if let Some((stations, w)) = structure.body_shapes() {
        // The body's deflection at its nodes (mode_shapes.csv holds the movable fin's).
        let mut cols = vec!["x_m".to_string()];
        cols.extend(modes.iter().map(|m| format!("mode{}_w_m", m.number)));
        let mut b = Table {
            columns: cols,
            rows: Vec::new(),
        };
        for (node, &x) in stations.iter().enumerate() {
            let mut row = vec![x];
            row.extend(w.iter().map(|wj| wj[node]));
            b.push(row);
        }
        b.write_csv(&dir.join("body_mode_shapes.csv"))?;
    }
    Ok(())
}
