//! `export`: the modal matrices, piston-theory `Q^R`/`Q^I`, the state-space `A`, `B`, `C` and
//! the discrete `Φ`, `Γ` of one flight point, as CSV and `.npy`, with a JSON index, so users
//! can take the model into MATLAB or Python; and the same modes with the piston-theory
//! `Q(ik) = Q^R + ik Q^I` frozen at the export Mach as a `[structure.modal]` model file and
//! its `.qtab` ([`modal_model_toml`]), which `flutter --method pk|k|root-locus` reads back and,
//! with its `hinge_pitch` and `[actuator]`, `simulate`, `boundary` and `equivalent` run on.

use std::path::Path;

use faer::Mat;

use crate::output::files::{OutputError, write_json, write_matrix_csv, write_npy};

/// One exported matrix: its name, a description with units, and the matrix.
pub struct Exported<'a> {
    pub name: &'static str,
    pub description: String,
    pub matrix: &'a Mat<f64>,
}

#[derive(serde::Serialize)]
struct IndexEntry {
    name: &'static str,
    description: String,
    rows: usize,
    cols: usize,
    csv: String,
    npy: String,
}

#[derive(serde::Serialize)]
struct Index<'a, M: serde::Serialize> {
    format: &'static str,
    metadata: &'a M,
    matrices: Vec<IndexEntry>,
}

/// Write every matrix as `NAME.csv` and `NAME.npy` in `dir` and an `index.json` listing them
/// with `metadata` (flight point, state layout, units).
pub fn write_export<M: serde::Serialize>(
    dir: &Path,
    metadata: &M,
    matrices: &[Exported],
) -> Result<(), OutputError> {
    let mut entries = Vec::with_capacity(matrices.len());
    for e in matrices {
        let csv = format!("{}.csv", e.name);
        let npy = format!("{}.npy", e.name);
        write_matrix_csv(&dir.join(&csv), e.matrix)?;
        write_npy(&dir.join(&npy), e.matrix)?;
        entries.push(IndexEntry {
            name: e.name,
            description: e.description.clone(),
            rows: e.matrix.nrows(),
            cols: e.matrix.ncols(),
            csv,
            npy,
        });
    }
    let index = Index {
        format: "pneuflutter export v0: CSV is row-major without a header; .npy is NumPy format 1.0, little-endian float64, C order",
        metadata,
        matrices: entries,
    };
    write_json(&dir.join("index.json"), &index)
}

/// What [`modal_model_toml`] writes: a modal model over the exported modes with tabulated
/// aerodynamics at one Mach.
pub struct ModalModelFile<'a> {
    pub name: &'a str,
    pub description: &'a str,
    /// Names of the generalized coordinates (made unique by numbering repeats).
    pub mode_names: &'a [String],
    pub mass: &'a Mat<f64>,
    pub damping: &'a Mat<f64>,
    pub stiffness: &'a Mat<f64>,
    /// `structure.modal.structural_damping_g`: the structural damping g of the p-k and k
    /// methods (the model's; 0 for a model that has none).
    pub structural_damping_g: f64,
    /// The `.qtab` file, relative to the model file.
    pub q_table: &'a str,
    /// Instead of the arrays and the `.qtab`: the matrices MHH, BHH, KHH and QHH by name in
    /// this OP4 file (relative to the model file), with the QHH's (Mach, k) pairs.
    pub op4: Option<ModalOp4<'a>>,
    /// How the table depends on Mach, for the file's header (e.g. "frozen at the export Mach").
    pub mach_note: &'a str,
    pub reference_semichord_m: f64,
    pub altitude_m: f64,
    pub velocity_min_m_s: f64,
    pub velocity_max_m_s: f64,
    pub velocity_points: usize,
    /// Relative fin-root pitch per unit coordinate (rad): `structure.modal.hinge_pitch`.
    pub hinge_pitch: &'a [f64],
    /// The model's actuator, written as `[actuator]` so the modal model can be simulated.
    pub actuator: Option<&'a crate::model::ActuatorSpec>,
    /// `[flight] velocity_m_s` (the model's default operating velocity).
    pub velocity_m_s: Option<f64>,
    pub time_step_s: f64,
    pub duration_s: f64,
}

/// The OP4 file of an exported modal model ([`ModalModelFile::op4`]).
pub struct ModalOp4<'a> {
    pub file: &'a str,
    /// The (Mach, k) pair of each block of n columns of its QHH.
    pub q_mach_k: &'a [(f64, f64)],
}

/// One exported matrix of an OP4 export: its name in the file, a description with units, the
/// shape.
#[derive(serde::Serialize)]
struct Op4IndexEntry {
    name: String,
    description: String,
    rows: usize,
    cols: usize,
    op4: String,
}

/// Write `matrices` (real and complex) as one text OP4 file `dir/file` (double precision,
/// dense) and an `index.json` listing them with `metadata`.
pub fn write_export_op4<M: serde::Serialize>(
    dir: &Path,
    file: &str,
    metadata: &M,
    matrices: &[(crate::nastran::op4::Op4Matrix, String)],
) -> Result<(), crate::nastran::op4::Op4Error> {
    let list: Vec<_> = matrices.iter().map(|(m, _)| m.clone()).collect();
    crate::nastran::op4::write(&dir.join(file), &list, crate::nastran::op4::Encoding::Text)?;
    #[derive(serde::Serialize)]
    struct Index<'a, M: serde::Serialize> {
        format: &'static str,
        metadata: &'a M,
        matrices: Vec<Op4IndexEntry>,
    }
    let index = Index {
        format: "pneuflutter export v0, OP4: one formatted (text) Nastran OUTPUT4 file, double precision, dense storage; read by Nastran's INPUTT4 or pyNastran's read_op4",
        metadata,
        matrices: matrices
            .iter()
            .map(|(m, d)| Op4IndexEntry {
                name: m.name.clone(),
                description: d.clone(),
                rows: m.nrows,
                cols: m.ncols,
                op4: file.into(),
            })
            .collect(),
    };
    write_json(&dir.join("index.json"), &index).map_err(|e| crate::nastran::op4::Op4Error::Write {
        file: dir.join("index.json").display().to_string(),
        message: e.to_string(),
    })
}

/// The `[actuator]` table of `a` (with its pneumatic options), every number written to
/// round-trip.
fn actuator_toml(a: &crate::model::ActuatorSpec) -> String {
    let gas = match a.gas {
        crate::model::Gas::Nitrogen => "nitrogen",
        crate::model::Gas::Air => "air",
    };
    let o = &a.options;
    let bottle = o.supply_bottle_volume_m3.map_or(String::new(), |v| {
        format!("supply_bottle_volume_m3 = {v:e}\n")
    });
    format!(
        "[actuator]\ngas = \"{gas}\"\nsupply_pressure_pa = {:e}\natmospheric_pressure_pa = {:e}\n\
         gas_temperature_k = {:e}\npiston_area_m2 = {:e}\narm_m = {:e}\ncylinder_volume_m3 = {:e}\n\
         fill_orifice_area_m2 = {:e}\nvent_orifice_area_m2 = {:e}\ndischarge_coefficient = {:e}\n\
         pwm_frequency_hz = {:e}\nduty_cycle_percent = {:e}\nfriction_static = {:e}\n\
         friction_dynamic = {:e}\noring_assembly_pressure_pa = {:e}\npolytropic_exponent = {:e}\nlaminar_band = {:e}\n\
         dead_volume_m3 = {:e}\nvalve_opening_delay_s = {:e}\nvalve_closing_delay_s = {:e}\n\
         {bottle}leak_effective_area_m2 = {:e}\nsupply_backflow = {}\nfriction_law = \"{}\"\n\
         friction_velocity_scale_rad_s = {:e}\n\n",
        a.supply_pressure_pa,
        a.atmospheric_pressure_pa,
        a.gas_temperature_k,
        a.piston_area_m2,
        a.arm_m,
        a.cylinder_volume_m3,
        a.fill_orifice_area_m2,
        a.vent_orifice_area_m2,
        a.discharge_coefficient,
        a.pwm_frequency_hz,
        100.0 * a.duty_cycle,
        a.friction_static,
        a.friction_dynamic,
        a.oring_assembly_pressure_pa,
        o.polytropic_exponent,
        o.laminar_band,
        o.dead_volume_m3,
        o.valve_opening_delay_s,
        o.valve_closing_delay_s,
        o.leak_effective_area_m2,
        o.supply_backflow,
        o.friction_law.name(),
        o.friction_velocity_scale_rad_s,
    )
}

/// The TOML text of a `[structure.modal]` model with `theory = "tabulated"` (README's format),
/// every number written to round-trip exactly.
pub fn modal_model_toml(f: &ModalModelFile) -> String {
    use std::fmt::Write as _;
    let quote = |s: &str| toml::Value::String(s.to_owned()).to_string();
    let mut names: Vec<String> = Vec::with_capacity(f.mode_names.len());
    for (i, n) in f.mode_names.iter().enumerate() {
        let n = if f.mode_names[..i].contains(n) || n.trim().is_empty() {
            format!("{n} ({})", i + 1)
        } else {
            n.clone()
        };
        names.push(quote(&n));
    }
    let matrix = |m: &Mat<f64>| {
        let rows: Vec<String> = (0..m.nrows())
            .map(|i| {
                let r: Vec<String> = (0..m.ncols()).map(|j| format!("{:e}", m[(i, j)])).collect();
                format!("  [{}],", r.join(", "))
            })
            .collect();
        format!("[\n{}\n]", rows.join("\n"))
    };
    let (m_text, b_text, k_text, q_text) = match &f.op4 {
        None => (
            matrix(f.mass),
            matrix(f.damping),
            matrix(f.stiffness),
            format!("q_table = {}", quote(f.q_table)),
        ),
        Some(o) => {
            let pairs: Vec<String> = o
                .q_mach_k
                .iter()
                .map(|(m, k)| format!("[{m:e}, {k:e}]"))
                .collect();
            (
                format!("\"MHH\"\nop4 = {}", quote(o.file)),
                "\"BHH\"".into(),
                "\"KHH\"".into(),
                format!(
                    "q_op4 = {}\nq_matrix = \"QHH\"\n# (Mach, k) of each block of n columns of QHH\nq_mach_k = [{}]",
                    quote(o.file),
                    pairs.join(", ")
                ),
            )
        }
    };
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Written by `pneuflutter export`: the exported modes as a modal model, with the\n\
         # aerodynamics in {q}: {note}.\n\n\
         [model]\nname = {name}\ndescription = {desc}\n\n\
         [structure.modal]\nmode_names = [{names}]\nmass = {m}\ndamping = {b}\nstiffness = {k}\n\
         structural_damping_g = {g:e}\n\
         {hinge}\n\
         [aerodynamics]\ntheory = \"tabulated\"\n{qq}\nreference_semichord_m = {semi:e}\n\n\
         [flight]\naltitude_m = {alt:e}\n{vel}\n\
         {act}\
         [analysis]\nvelocity_min_m_s = {vmin:e}\nvelocity_max_m_s = {vmax:e}\nvelocity_points = {np}\n\
         time_step_s = {dt:e}\nduration_s = {dur:e}",
        q = f.q_table,
        note = f.mach_note,
        name = quote(f.name),
        desc = quote(f.description),
        names = names.join(", "),
        m = m_text,
        b = b_text,
        k = k_text,
        g = f.structural_damping_g,
        qq = q_text,
        semi = f.reference_semichord_m,
        alt = f.altitude_m,
        vmin = f.velocity_min_m_s,
        vmax = f.velocity_max_m_s,
        np = f.velocity_points,
        hinge = if f.hinge_pitch.iter().all(|&v| v == 0.0) {
            "# no hinge_pitch: the model has no actuator coupling\n".to_string()
        } else {
            format!(
                "# relative fin-root pitch, rad per unit generalized coordinate (actuator coupling)\nhinge_pitch = [{}]\n",
                f.hinge_pitch
                    .iter()
                    .map(|v| format!("{v:e}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        },
        vel = f
            .velocity_m_s
            .map_or(String::new(), |v| format!("velocity_m_s = {v:e}\n")),
        act = f.actuator.map_or(String::new(), actuator_toml),
        dt = f.time_step_s,
        dur = f.duration_s,
    );
    s
}
