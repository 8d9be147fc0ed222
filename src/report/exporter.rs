//! The export job: a model's matrices at one flight point written for other tools — CSV and
//! `.npy` per matrix with an `index.json` (MATLAB, NumPy), plus the same modes with the
//! piston-theory `Q(ik)` frozen at the export Mach (or at several Machs, a version-2 table) as
//! a `[structure.modal]` model `modal_model.toml` + `Q.qtab` that every analysis reads back;
//! one Nastran OUTPUT4 file `matrices.op4` (MHH, BHH, KHH, QHH and the state space of Eq 9-10);
//! or the finite-element fin as a Nastran SOL 103 deck `fin.bdf` ([`write_fin_bdf`]). The
//! command line's `export` and the Python package call [`export`].

use std::path::PathBuf;

use faer::Mat;

use crate::aero::piston::PistonAero;
use crate::aero::unsteady::mach_tables::MachTables;
use crate::aero::unsteady::tabulated::TabulatedQ;
use crate::linalg::zoh::discretize;
use crate::model::Model;
use crate::nastran::op4::Op4Matrix;
use crate::output::files::write_atomic;
use crate::system::{AeroelasticSystem, SystemAero};

use super::export::{
    Exported, ModalModelFile, ModalOp4, modal_model_toml, write_export, write_export_op4,
};

/// What `export` writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ExportFormat {
    /// CSV and `.npy` per matrix with `index.json`, `modal_model.toml` and `Q.qtab`.
    Csv,
    /// One Nastran OUTPUT4 text file `matrices.op4` with `index.json` and a `modal_model.toml`
    /// that reads it.
    Op4,
    /// The finite-element fin as a Nastran SOL 103 deck `fin.bdf` (a `[structure.fin]` only).
    Bdf,
}

impl ExportFormat {
    /// The format by name (`csv`, `op4`, `bdf`).
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "csv" => Some(Self::Csv),
            "op4" => Some(Self::Op4),
            "bdf" => Some(Self::Bdf),
            _ => None,
        }
    }
}

/// How the caller names the options in messages (flags or keyword arguments).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ExportNames {
    pub velocity: &'static str,
    pub dt: &'static str,
    pub pitch_stiffness: &'static str,
    pub table_velocities: &'static str,
    pub format: &'static str,
}

impl ExportNames {
    /// The command line's flags.
    pub const FLAGS: Self = Self {
        velocity: "--velocity",
        dt: "--dt",
        pitch_stiffness: "--pitch-stiffness",
        table_velocities: "--table-velocities",
        format: "--format",
    };
    /// Keyword arguments (the Python package).
    pub const KEYWORDS: Self = Self {
        velocity: "velocity",
        dt: "dt",
        pitch_stiffness: "pitch_stiffness",
        table_velocities: "table_velocities",
        format: "format",
    };
}

/// An export: the flight velocity, the output directory, the format, and overrides of the
/// discrete step (default the model's `time_step_s`), the hinge spring and the Mach numbers of
/// the `Q(ik)` table (velocities, m/s; default the export velocity's Mach only).
#[derive(Debug, Clone, PartialEq)]
pub struct ExportRequest {
    pub velocity_m_s: f64,
    pub out: PathBuf,
    pub format: ExportFormat,
    pub time_step_s: Option<f64>,
    pub pitch_stiffness_nm_per_rad: Option<f64>,
    pub table_velocities_m_s: Option<Vec<f64>>,
    pub names: ExportNames,
}

/// What an export wrote.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ExportSummary {
    pub format: ExportFormat,
    pub out: PathBuf,
    /// The files written, relative to `out`.
    pub files: Vec<String>,
    /// One line for the user ("wrote …").
    pub message: String,
}

/// Why an export is refused or failed; each names the model file or the option.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    #[error("{0}")]
    Refused(String),
    #[error("{what}")]
    Failed {
        what: String,
        #[source]
        source: Box<dyn std::error::Error + Send + Sync + 'static>,
    },
    #[error(transparent)]
    System(#[from] crate::system::SystemError),
    #[error(transparent)]
    Output(#[from] crate::output::OutputError),
    #[error(transparent)]
    Op4(#[from] crate::nastran::op4::Op4Error),
}

/// Where the exported `Q(ik)` comes from: piston theory at the export velocity, or the
/// model's own tables.
enum AeroSource<'a> {
    Piston(PistonAero),
    Tabulated(&'a MachTables),
}

/// The reduced frequencies at which a typical section's Theodorsen `Q(ik)` is tabulated for
/// export: 0-1 by 0.02, 1.1-4 by 0.1, 4.5-12 by 0.5 (97 values; the grid of
/// examples/modal_section.qtab, whose p-k flutter point is the section's to 1.4e-8).
fn section_table_k() -> Vec<f64> {
    let mut k: Vec<f64> = (0..=50).map(|i| 0.02 * f64::from(i)).collect();
    k.extend((11..=40).map(|i| 0.1 * f64::from(i)));
    k.extend((9..=24).map(|i| 0.5 * f64::from(i)));
    k
}

/// A `[structure.typical_section]` with Theodorsen aerodynamics as a `[structure.modal]` with
/// tabulated aerodynamics: the section's matrices over `(h, α)` and Theodorsen's exact `Q(ik)`
/// at [`section_table_k`], Mach 0 (the theory is incompressible). `None` for any other model.
fn theodorsen_section_as_modal(model: &Model) -> Result<Option<Model>, ExportError> {
    use crate::analysis::section_flutter::{SectionAero, SectionSystem};
    use crate::model::{AeroTheory, ModalStructureSpec, QTableSpec, StructureSpec};
    if !matches!(model.structure, StructureSpec::TypicalSection(_))
        || model.aero.theory != AeroTheory::Theodorsen
    {
        return Ok(None);
    }
    let section = SectionSystem::build(model).map_err(failed(format!(
        "{}: cannot build the typical section",
        model.file.display()
    )))?;
    let SectionAero::Theodorsen(aero) = &section.aero else {
        return Ok(None);
    };
    let b = aero.semichord_m;
    let table = TabulatedQ::from_fn(0.0, b, section_table_k(), |k| aero.q(k))
        .map_err(failed("tabulating Theodorsen's Q(ik)"))?;
    let tables = MachTables::new(vec![table]).map_err(failed("tabulating Theodorsen's Q(ik)"))?;
    let m = &section.modal;
    let mut out = model.clone();
    out.structure = StructureSpec::Modal(ModalStructureSpec {
        mode_names: m.modes.iter().map(|x| x.description.clone()).collect(),
        mass: m.mass.clone(),
        damping: m.damping.clone(),
        stiffness: m.stiffness.clone(),
        structural_damping_g: section.structural_damping_g,
        hinge_pitch: None,
        op4_modes: None,
    });
    out.aero.theory = AeroTheory::Tabulated;
    out.aero.reference_semichord_m = b;
    out.q_table = Some(QTableSpec {
        path: model.file.with_extension("qtab"),
        tables,
    });
    out.description = format!(
        "{} (Theodorsen's Q(ik) tabulated at {} reduced frequencies, k 0-12)",
        model.description,
        section_table_k().len()
    );
    Ok(Some(out))
}

/// The error of a failed step `what`, with its cause.
fn failed<E: std::error::Error + Send + Sync + 'static>(
    what: impl Into<String>,
) -> impl FnOnce(E) -> ExportError {
    let what = what.into();
    move |e| ExportError::Failed {
        what,
        source: Box::new(e),
    }
}

#[derive(serde::Serialize)]
struct Metadata<'a> {
    model: &'a str,
    altitude_m: f64,
    velocity_m_s: f64,
    mach: f64,
    dynamic_pressure_pa: f64,
    density_kg_m3: f64,
    reference_semichord_m: f64,
    /// The piston theory of a piston-theory model (`None`: the model's tabulated `Q(ik)`).
    piston_theory: Option<crate::aero::piston::PistonTheory>,
    pitch_stiffness_nm_per_rad: f64,
    time_step_s: f64,
    modes: &'a [crate::structure::modal::Mode],
    state_layout: &'static str,
    input: &'static str,
    outputs: &'static str,
    equations: &'static str,
    /// The aerodynamics' states after the structure's (lag states of a tabulated model).
    aero_states: usize,
    /// The modal model of the exported modes with `Q(ik)` at this Mach, and its table.
    modal_model: &'static str,
    q_table: &'static str,
}

/// Export `model` as `r` asks.
pub fn export(model: &Model, r: &ExportRequest) -> Result<ExportSummary, ExportError> {
    let n = &r.names;
    let refuse = ExportError::Refused;
    crate::limits::pitch_stiffness(r.pitch_stiffness_nm_per_rad, n.pitch_stiffness)
        .map_err(refuse)?;
    crate::analysis::checks::velocity(n.velocity, r.velocity_m_s, model).map_err(refuse)?;
    if r.format == ExportFormat::Bdf {
        for (flag, given) in [
            (n.dt, r.time_step_s.is_some()),
            (n.table_velocities, r.table_velocities_m_s.is_some()),
        ] {
            if given {
                return Err(refuse(format!(
                    "{flag}: not used by {} bdf (the deck holds the structure alone); allowed with {} csv|op4",
                    n.format, n.format
                )));
            }
        }
        return write_fin_bdf(model, r);
    }
    for &u in r.table_velocities_m_s.iter().flatten() {
        crate::analysis::checks::velocity(n.table_velocities, u, model).map_err(refuse)?;
    }
    // A typical section with Theodorsen's exact aerodynamics has no time-domain system of its
    // own: it is exported as the modal model with its Q(ik) tabulated, which every analysis
    // reads back (its p-k flutter point equal to the section's to 1e-7).
    if let Some(section) = theodorsen_section_as_modal(model)? {
        return export(&section, r);
    }
    let sound = model.flight.atmosphere.speed_of_sound_m_s;
    let dt = r.time_step_s.unwrap_or(model.analysis.time_step_s);
    if !(dt.is_finite() && dt > 0.0) {
        return Err(refuse(format!(
            "{} {dt}: allowed is a time step > 0 s",
            n.dt
        )));
    }
    let sys =
        AeroelasticSystem::build(model, r.pitch_stiffness_nm_per_rad).map_err(failed(format!(
            "{}: cannot build the aeroelastic system",
            model.file.display()
        )))?;
    let piston_theory = sys.piston_theory();
    // Piston theory at the export velocity; a tabulated model (Theodorsen, a `.qtab`, strip
    // theory) exports its own tables and the lag-state system of Eq 4-5 in Eq 9.
    let (ss, source) = match &sys.aero {
        SystemAero::Piston { .. } => {
            if !(r.velocity_m_s.is_finite() && r.velocity_m_s > sound) {
                return Err(refuse(format!(
                    "{} {}: allowed is a supersonic velocity above {sound:.1} m/s at {} m (piston theory needs M > 1)",
                    n.velocity, r.velocity_m_s, model.flight.altitude_m
                )));
            }
            let (ss, aero) = sys.state_space_at(r.velocity_m_s)?;
            (ss, AeroSource::Piston(aero))
        }
        SystemAero::Rational { tables, .. } => {
            if r.table_velocities_m_s.is_some() {
                return Err(refuse(format!(
                    "{}: the model's aerodynamics are tabulated already (its own tables are exported); allowed with a piston-theory model",
                    n.table_velocities
                )));
            }
            (
                sys.time_state_space(r.velocity_m_s)?,
                AeroSource::Tabulated(tables),
            )
        }
    };
    let reference_semichord_m = match &source {
        AeroSource::Piston(aero) => aero.q.reference_semichord_m,
        AeroSource::Tabulated(t) => t.reference_semichord_m(),
    };
    let piston = match &source {
        AeroSource::Piston(aero) => Some(aero),
        AeroSource::Tabulated(_) => None,
    };
    let d = discretize(&ss.a, &ss.b, dt).map_err(failed("discretizing the state space"))?;
    let (mach, fp) = sys.flight_point(r.velocity_m_s);
    let m = sys.modal();
    let pitch_row = Mat::from_fn(m.n_modes(), 1, |i, _| m.relative_pitch[i]);
    let aero_states = ss.a.nrows() - 2 * m.n_modes();
    let meta = Metadata {
        model: &model.name,
        altitude_m: model.flight.altitude_m,
        velocity_m_s: r.velocity_m_s,
        mach,
        dynamic_pressure_pa: fp.dynamic_pressure_pa,
        density_kg_m3: model.flight.atmosphere.density_kg_m3,
        reference_semichord_m,
        piston_theory,
        pitch_stiffness_nm_per_rad: sys.pitch_stiffness_nm_per_rad,
        time_step_s: dt,
        modes: &m.modes,
        state_layout: if piston.is_some() {
            "x = [xi_1..xi_n, dxi_1/dt..dxi_n/dt] (modal coordinates and rates)"
        } else {
            "x = [xi_1..xi_n, dxi_1/dt..dxi_n/dt, lag states] (modal coordinates, rates, and the rational approximation's aerodynamic lag states, aero_states of them)"
        },
        input: "u = actuator hinge moment, N·m (equal and opposite on fin hinge and backup structure)",
        outputs: "y = [relative fin-root pitch, rad; pitch rate, rad/s]",
        equations: if piston.is_some() {
            "Mn xi'' + (Bn - q b/U QI) xi' + (Kn - q QR) xi = r M_p (Eq 8); x' = A x + B u, y = C x (Eq 9); x[k+1] = Phi x[k] + Gamma u[k] (Eq 10, zero-order hold)"
        } else {
            "Q(ik) ≈ A0 + ik A1 + (ik)² A2 + Σ lag terms (Eq 4-5) in Mn xi'' + Bn xi' + Kn xi = q Q xi + r M_p; x' = A x + B u, y = C x (Eq 9); x[k+1] = Phi x[k] + Gamma u[k] (Eq 10, zero-order hold)"
        },
        aero_states,
        modal_model: MODAL_MODEL,
        q_table: Q_TABLE,
    };
    let mut list = vec![
        Exported {
            name: "Mn",
            description: "generalized mass (kg·m² per unit coordinate²)".into(),
            matrix: &m.mass,
        },
        Exported {
            name: "Bn",
            description: "generalized structural damping".into(),
            matrix: &m.damping,
        },
        Exported {
            name: "Kn",
            description: "generalized stiffness".into(),
            matrix: &m.stiffness,
        },
        Exported {
            name: "r",
            description:
                "relative fin-root pitch per unit modal coordinate (rad); hinge-moment input column"
                    .into(),
            matrix: &pitch_row,
        },
        Exported {
            name: "A",
            description: "state-space system matrix, Eq 9".into(),
            matrix: &ss.a,
        },
        Exported {
            name: "B",
            description: "input matrix (hinge moment, N·m)".into(),
            matrix: &ss.b,
        },
        Exported {
            name: "C",
            description: "output matrix (pitch rad, pitch rate rad/s)".into(),
            matrix: &ss.c,
        },
        Exported {
            name: "Phi",
            description: format!("discrete transition e^(A dt), dt = {dt} s"),
            matrix: &d.phi,
        },
        Exported {
            name: "Gamma",
            description: format!("discrete input matrix, zero-order hold, dt = {dt} s"),
            matrix: &d.gamma,
        },
    ];
    if let Some(aero) = &piston {
        list.splice(
            3..3,
            [
                Exported {
                    name: "QR",
                    description:
                        "piston-theory Q^R at this Mach (per Pa of dynamic pressure), Eq 6".into(),
                    matrix: &aero.q.real,
                },
                Exported {
                    name: "QI",
                    description: "piston-theory Q^I at this Mach (k = 1), Eq 6".into(),
                    matrix: &aero.q.imag,
                },
            ],
        );
    }
    // Piston theory is linear in k, so any grid from k = 0 reproduces it exactly.
    let ks: Vec<f64> = (0..=8).map(|i| 0.25 * f64::from(i)).collect();
    let tables = match (&r.table_velocities_m_s, &source) {
        (_, AeroSource::Tabulated(t)) => Ok((*t).clone()),
        (None, AeroSource::Piston(aero)) => MachTables::new(vec![
            TabulatedQ::from_piston(&aero.q, mach, ks)
                .map_err(failed("tabulating the piston-theory Q(ik)"))?,
        ]),
        (Some(us), AeroSource::Piston(_)) => {
            if us.iter().any(|u| !u.is_finite()) || us.windows(2).any(|w| w[1] <= w[0]) {
                return Err(refuse(format!(
                    "{}: allowed is an increasing list of velocities, m/s",
                    n.table_velocities
                )));
            }
            let mut tables = Vec::with_capacity(us.len());
            for &u in us {
                if !(u.is_finite() && u > sound) {
                    return Err(refuse(format!(
                        "{} {u}: allowed are supersonic velocities above {sound:.1} m/s at {} m",
                        n.table_velocities, model.flight.altitude_m
                    )));
                }
                let q = sys.aero_at(u)?.q;
                let (m_u, _) = sys.flight_point(u);
                tables.push(
                    TabulatedQ::from_piston(&q, m_u, ks.clone())
                        .map_err(failed("tabulating the piston-theory Q(ik)"))?,
                );
            }
            MachTables::new(tables)
        }
    }
    .map_err(failed("collecting the Mach tables"))?;
    let header = match (&r.table_velocities_m_s, piston_theory) {
        (_, None) => format!(
            "# The tabulated Q(ik) of {} at Mach {:?} ({} m), written by `pneuflutter export`;\n# per Pa of dynamic pressure, exported modes.\n",
            model.name,
            tables.machs(),
            model.flight.altitude_m
        ),
        (None, Some(theory)) => format!(
            "# Piston-theory Q(ik) = Q^R + ik Q^I of {} ({theory:?}) at Mach {mach} (U = {} m/s, {} m),\n# written by `pneuflutter export`; per Pa of dynamic pressure, exported modes.\n",
            model.name, r.velocity_m_s, model.flight.altitude_m
        ),
        (Some(us), Some(theory)) => format!(
            "# Piston-theory Q(ik) = Q^R + ik Q^I of {} ({theory:?}) at Mach {:?} (U = {us:?} m/s, {} m),\n# written by `pneuflutter export`; per Pa of dynamic pressure, exported modes.\n",
            model.name,
            tables.machs(),
            model.flight.altitude_m
        ),
    };
    let mach_note = match (&r.table_velocities_m_s, piston_theory) {
        (_, None) => format!(
            "the model's own tables at Mach {:?}",
            tables.machs()
        ),
        (None, Some(_)) => "frozen at the export Mach (fixed Mach: flutter found with it is at that Mach, not at the match point)".to_string(),
        (Some(_), Some(_)) => format!(
            "piston theory at Mach {:?}, interpolated linearly in Mach to the flight Mach (refused outside)",
            tables.machs()
        ),
    };
    // QHH as Nastran writes it: n rows, n columns per (Mach, k) pair, Mach blocks, k increasing.
    let n = m.n_modes();
    let q_mach_k: Vec<(f64, f64)> = tables
        .tables()
        .iter()
        .flat_map(|t| t.k_values().iter().map(move |&k| (t.mach(), k)))
        .collect();
    let op4 = match r.format {
        ExportFormat::Csv => {
            write_export(&r.out, &meta, &list)?;
            let single = match piston {
                Some(_) => r.table_velocities_m_s.is_none(),
                None => tables.tables().len() == 1,
            };
            let text = if single {
                tables.tables()[0].to_text()
            } else {
                tables.to_text()
            };
            write_atomic(&r.out.join(Q_TABLE), format!("{header}{text}").as_bytes())?;
            None
        }
        ExportFormat::Op4 => {
            let blocks: Vec<&[faer::c64]> = tables
                .tables()
                .iter()
                .flat_map(|t| (0..t.k_values().len()).map(move |p| t.tabulated(p)))
                .collect();
            let qhh = Mat::from_fn(n, n * blocks.len(), |i, c| blocks[c / n][i * n + c % n]);
            let mut matrices: Vec<(Op4Matrix, String)> = vec![
                (
                    Op4Matrix::from_real("MHH", &m.mass),
                    list[0].description.clone(),
                ),
                (
                    Op4Matrix::from_real("BHH", &m.damping),
                    list[1].description.clone(),
                ),
                (
                    Op4Matrix::from_real("KHH", &m.stiffness),
                    list[2].description.clone(),
                ),
                (
                    Op4Matrix::from_complex("QHH", &qhh),
                    format!(
                        "piston-theory Q(ik) per Pa of dynamic pressure: n columns per (Mach, k) pair of metadata.qhh_mach_k, {}",
                        mach_note
                    ),
                ),
            ];
            for e in &list[3..] {
                matrices.push((
                    Op4Matrix::from_real(&e.name.to_uppercase(), e.matrix),
                    e.description.clone(),
                ));
            }
            #[derive(serde::Serialize)]
            struct WithPairs<'a, M: serde::Serialize> {
                #[serde(flatten)]
                meta: &'a M,
                qhh_mach_k: &'a [(f64, f64)],
            }
            write_export_op4(
                &r.out,
                MATRICES_OP4,
                &WithPairs {
                    meta: &meta,
                    qhh_mach_k: &q_mach_k,
                },
                &matrices,
            )?;
            Some(ModalOp4 {
                file: MATRICES_OP4,
                q_mach_k: &q_mach_k,
            })
        }
        ExportFormat::Bdf => unreachable!("--format bdf returns before the matrices"),
    };
    let names: Vec<String> = m.modes.iter().map(|md| md.description.clone()).collect();
    let description = format!(
        "{} exported at U = {} m/s, Mach {mach:.6}, hinge spring {} N·m/rad: modal model with {}",
        model.name,
        r.velocity_m_s,
        sys.pitch_stiffness_nm_per_rad,
        if piston.is_some() {
            "piston theory frozen at that Mach"
        } else {
            "the model's tabulated aerodynamics"
        }
    );
    let an = &model.analysis;
    let q_source = if op4.is_some() {
        "matrices.op4 (QHH)"
    } else {
        Q_TABLE
    };
    let text = modal_model_toml(&ModalModelFile {
        name: &format!("{} (modal, Mach {mach:.4})", model.name),
        description: &description,
        mode_names: &names,
        mass: &m.mass,
        damping: &m.damping,
        stiffness: &m.stiffness,
        // A modal model's g (a Theodorsen section arrives here as one, its g carried over).
        structural_damping_g: match &model.structure {
            crate::model::StructureSpec::Modal(s) => s.structural_damping_g,
            _ => 0.0,
        },
        q_table: q_source,
        op4,
        mach_note: &mach_note,
        reference_semichord_m,
        altitude_m: model.flight.altitude_m,
        // Several Mach tables: the sweep is the tabulated range (the analyses refuse outside).
        velocity_min_m_s: r
            .table_velocities_m_s
            .as_ref()
            .map_or(an.velocity_min_m_s, |us| us[0]),
        velocity_max_m_s: r
            .table_velocities_m_s
            .as_ref()
            .map_or(an.velocity_max_m_s, |us| us[us.len() - 1]),
        velocity_points: an.velocity_points,
        hinge_pitch: &m.relative_pitch,
        actuator: model.actuator.as_ref(),
        velocity_m_s: model.flight.velocity_m_s,
        time_step_s: an.time_step_s,
        duration_s: an.duration_s,
    });
    write_atomic(&r.out.join(MODAL_MODEL), text.as_bytes())?;
    let (mut files, message): (Vec<String>, String) = match r.format {
        ExportFormat::Csv => (
            list.iter()
                .flat_map(|e| [format!("{}.csv", e.name), format!("{}.npy", e.name)])
                .chain([Q_TABLE.to_string()])
                .collect(),
            format!(
                "wrote {} matrices, index.json, {MODAL_MODEL} and {Q_TABLE} to {}",
                list.len(),
                r.out.display()
            ),
        ),
        _ => (
            vec![MATRICES_OP4.to_string()],
            format!(
                "wrote {MATRICES_OP4} ({} matrices), index.json and {MODAL_MODEL} to {}",
                list.len() + 1,
                r.out.display()
            ),
        ),
    };
    files.extend(["index.json".to_string(), MODAL_MODEL.to_string()]);
    Ok(ExportSummary {
        format: r.format,
        out: r.out.clone(),
        files,
        message,
    })
}

/// The deck of `--format bdf`.
const FIN_BDF: &str = "fin.bdf";

/// `--format bdf`: the model's finite-element fin (the mesh its modes are computed on) as a
/// Nastran SOL 103 deck `fin.bdf`, SI units. Grid `i + 1` is mesh node `i` at (x, y, 0) (x aft
/// from the root leading edge, y spanwise from the root), CQUAD4 `e + 1` is element `e` with
/// its nodes in the mesh's counter-clockwise order; one PSHELL per distinct element thickness
/// and modulus (MID1 = MID2 = MID3, 12I/T³ = 1, TS/T = 5/6: our MITC4's Mindlin plate), one
/// MAT1 per modulus (E, ν, ρ; G = E / (2 (1 + ν))). Our plate has only bending freedoms
/// (w, βx, βy), so the grids off the root are constrained permanently in T1, T2, R3
/// (PS = 126); a flat plate's membrane and bending decouple, so nothing else changes. The
/// hinge: the root grids (y = 0) follow a hinge grid at (x_h, 0, 0) rigidly (RBE2 123456), and
/// that grid is fixed in 12346 (SPC1): its R2 is the pitch θ (nose up, our sign), with the
/// model's (or `--pitch-stiffness`) spring as a CELAS2 and its fictitious pitch inertia as a
/// CONM2 when not zero. EIGRL asks for the model's number of modes. What SOL 103 will not
/// reproduce: the modal damping ratio (real modes), and our consistent mass's rotary inertia
/// ρh³/12 (Nastran's shells have none; PARAM COUPMASS 1 makes their translational mass
/// consistent), a relative effect of order (h / chord)² on the frequencies.
fn write_fin_bdf(model: &Model, r: &ExportRequest) -> Result<ExportSummary, ExportError> {
    use crate::model::spec::StructureSpec;
    use crate::nastran::bdf::{Root, ShellDeck, ShellSection, write_sol103};
    use crate::structure::FinRoot;
    use crate::system::{BuiltStructure, build_structure, fin_structure};
    let kind = match &model.structure {
        StructureSpec::Fin(f) => Ok(f),
        StructureSpec::Plate(_) => Err("a [structure.plate]"),
        StructureSpec::TypicalSection(_) => Err("a [structure.typical_section] (no mesh)"),
        StructureSpec::Modal(_) => Err("a [structure.modal] (matrices, no mesh)"),
        StructureSpec::Missile(_) => Err("a [structure.missile] (fins on a beam body)"),
        StructureSpec::Nastran(_) => Err("a [structure.nastran] (its deck is the input)"),
    };
    let spec = kind.map_err(|what| {
        ExportError::Refused(format!(
            "{}: {} bdf writes the finite-element fin of a [structure.fin] model, and this model's structure is {what}; allowed: a [structure.fin] model (or {} csv|op4 for the matrices)",
            model.file.display(),
            r.names.format,
            r.names.format
        ))
    })?;
    let (built, k) = build_structure(model, r.pitch_stiffness_nm_per_rad).map_err(failed(
        format!("{}: cannot build the fin", model.file.display()),
    ))?;
    let BuiltStructure::Fin(modes) = built else {
        return Err(ExportError::Refused(format!(
            "{}: a [structure.fin] built no fin",
            model.file.display()
        )));
    };
    let fin = fin_structure(spec, k);
    let mesh = modes.shapes.mesh();
    // The section of each element as `FinStructure` gives it (the one its modes use).
    let (_, plate_sections, _) = fin.mesh_sections().map_err(failed(format!(
        "{}: cannot build the fin",
        model.file.display()
    )))?;
    let sections: Vec<ShellSection> = plate_sections
        .iter()
        .map(|s| ShellSection {
            thickness_m: s.thickness_m,
            young_pa: s.young_pa,
            poisson_ratio: s.poisson_ratio,
            density_kg_m3: s.density_kg_m3,
        })
        .collect();
    let grids: Vec<[f64; 3]> = mesh.nodes.iter().map(|&[x, y]| [x, y, 0.0]).collect();
    let root_grids: Vec<usize> = (0..=mesh.n_x).map(|j| mesh.node_index(0, j)).collect();
    let root = match fin.root {
        FinRoot::Clamped => Root::Clamped,
        FinRoot::Hinged {
            pitch_spring_nm_per_rad,
            pitch_inertia_kg_m2,
        } => Root::Hinged {
            point_m: [modes.hinge_x_m, 0.0, 0.0],
            pitch_component: 5,
            spring_nm_per_rad: pitch_spring_nm_per_rad,
            inertia_kg_m2: pitch_inertia_kg_m2,
        },
    };
    let description = vec![
        format!(
            "{}: {}",
            model.name,
            model.description.replace(['\n', '\r'], " ")
        ),
        format!(
            "Written by `pneuflutter export --format bdf` from {}: the finite-element fin its modes use,",
            model.file.display()
        ),
        format!(
            "{} x {} MITC4 plates (chord x span), plate mass {} kg; hinge at x = {} m, pitch spring {} N*m/rad.",
            mesh.n_x, mesh.n_y, modes.mass_kg, modes.hinge_x_m, k
        ),
        "Grid i+1 = mesh node i (x aft from the root leading edge, y spanwise, z = 0); CQUAD4 e+1 = element e.".into(),
        "Bending only, as our plate: T1 T2 R3 fixed off the root (PS = 126). The pitch is the hinge grid's R2.".into(),
        format!(
            "Not in SOL 103: the modal damping ratio {} and the plates' rotary inertia rho h^3/12.",
            spec.damping_ratio
        ),
    ];
    let title = format!("{} normal modes (pneuflutter FE fin)", model.name);
    let (text, ids) = write_sol103(&ShellDeck {
        title: &title,
        description: &description,
        grids: &grids,
        quads: &mesh.elements,
        sections: &sections,
        shear_factor: crate::structure::fem::mitc4::SHEAR_CORRECTION,
        root_grids: &root_grids,
        root,
        ps: Some(126),
        modes: spec.modes,
    })
    .map_err(failed(format!(
        "{}: cannot write the fin's deck",
        model.file.display()
    )))?;
    write_atomic(&r.out.join(FIN_BDF), text.as_bytes())?;
    let message = format!(
        "wrote {FIN_BDF} ({} grids, {} CQUAD4, {} PSHELL, {} MAT1, SOL 103 for {} modes) to {}",
        grids.len() + usize::from(ids.hinge_grid.is_some()),
        mesh.elements.len(),
        ids.n_properties,
        ids.n_materials,
        spec.modes,
        r.out.display()
    );
    Ok(ExportSummary {
        format: ExportFormat::Bdf,
        out: r.out.clone(),
        files: vec![FIN_BDF.to_string()],
        message,
    })
}

/// The OP4 file of `--format op4`.
const MATRICES_OP4: &str = "matrices.op4";

/// The modal model file and its table, written next to the matrices.
const MODAL_MODEL: &str = "modal_model.toml";
const Q_TABLE: &str = "Q.qtab";
