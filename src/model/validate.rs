//! Validation: the raw TOML structs become the typed model, and this is the only place that
//! reports user errors in a model file. Every error names the file, the key path and what is
//! allowed.

use std::path::{Path, PathBuf};

use faer::Mat;

use super::error::ModelError;
use super::raw::*;
use super::spec::*;
use crate::aero::unsteady::mach_tables::MachTables;
use crate::atmosphere::{self, MAX_ALTITUDE_M, MIN_ALTITUDE_M};
use crate::geometry::Planform;
use crate::limits::*;
use crate::nastran::op4::{Op4Error, Op4Matrix};
use crate::nastran::units::Units;
use crate::pneumatic::{FrictionLaw, PneumaticOptions};

/// Read, parse and validate a model file.
pub fn load(path: &Path) -> Result<Model, ModelError> {
    let text = read_text_file(path, MAX_MODEL_FILE_BYTES).map_err(|reason| ModelError::Read {
        file: path.to_owned(),
        reason,
    })?;
    parse(&text, path)
}

/// A TOML error as the line, the column and the parser's message, without the source excerpt
/// the error's display carries (the file may not be a model at all: its content is not echoed).
fn syntax_message(text: &str, e: &toml::de::Error) -> String {
    let message = e.message().trim_end();
    match e.span() {
        Some(span) => {
            let mut at = span.start.min(text.len());
            while !text.is_char_boundary(at) {
                at -= 1;
            }
            let before = &text[..at];
            let line = before.matches('\n').count() + 1;
            let line_start = before.rfind('\n').map_or(0, |i| i + 1);
            let column = before[line_start..].chars().count() + 1;
            // The key of a `key = value` line, when it is a plain TOML key (never other text).
            let key = text[line_start..]
                .lines()
                .next()
                .and_then(|l| l.split_once('='))
                .map(|(k, _)| k.trim())
                .filter(|k| {
                    !k.is_empty()
                        && k.len() <= 64
                        && k.chars()
                            .all(|c| c.is_ascii_alphanumeric() || "_-.".contains(c))
                });
            match key {
                Some(k) => format!("line {line}, column {column} (key `{k}`): {message}"),
                None => format!("line {line}, column {column}: {message}"),
            }
        }
        None => message.to_string(),
    }
}

/// Parse and validate model text; `path` is only used in messages.
pub fn parse(text: &str, path: &Path) -> Result<Model, ModelError> {
    let raw: RawModel = toml::from_str(text).map_err(|e| ModelError::Syntax {
        file: path.to_owned(),
        message: syntax_message(text, &e),
    })?;
    Checker {
        file: path.to_owned(),
    }
    .model(raw)
}

/// Carries the file name into every error.
struct Checker {
    file: PathBuf,
}

/// A value as an error message shows it (numbers short: [`num`]).
trait Shown {
    fn shown(&self) -> String;
}

impl Shown for f64 {
    fn shown(&self) -> String {
        num(*self)
    }
}

impl Shown for &f64 {
    fn shown(&self) -> String {
        num(**self)
    }
}

macro_rules! shown_by_display {
    ($($t:ty),*) => {
        $(impl Shown for $t {
            fn shown(&self) -> String {
                self.to_string()
            }
        })*
    };
}
shown_by_display!(usize, i64, &str, String);

impl Checker {
    fn out_of_range(&self, key: &str, value: impl Shown, allowed: &str) -> ModelError {
        ModelError::OutOfRange {
            file: self.file.clone(),
            key: key.to_owned(),
            value: value.shown(),
            allowed: allowed.to_owned(),
        }
    }

    /// A finite value strictly greater than zero.
    fn positive(&self, key: &str, v: f64) -> Result<f64, ModelError> {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(self.out_of_range(key, v, "a finite number > 0"))
        }
    }

    /// A finite value ≥ 0.
    fn non_negative(&self, key: &str, v: f64) -> Result<f64, ModelError> {
        if v.is_finite() && v >= 0.0 {
            Ok(v)
        } else {
            Err(self.out_of_range(key, v, "a finite number ≥ 0"))
        }
    }

    /// A finite value in [lo, hi], the limits of the method (`reason`).
    fn bounded(
        &self,
        key: &str,
        v: f64,
        (lo, hi): (f64, f64),
        reason: &str,
    ) -> Result<f64, ModelError> {
        let range = if lo == f64::MIN_POSITIVE {
            format!("a number > 0 and ≤ {}", num(hi))
        } else {
            format!("{} to {}", num(lo), num(hi))
        };
        if v.is_finite() && (lo..=hi).contains(&v) {
            Ok(v)
        } else {
            Err(self.out_of_range(key, v, &format!("{range}: {reason}")))
        }
    }

    /// A finite value in [lo, hi].
    fn within(&self, key: &str, v: f64, lo: f64, hi: f64) -> Result<f64, ModelError> {
        if v.is_finite() && (lo..=hi).contains(&v) {
            Ok(v)
        } else {
            Err(self.out_of_range(key, v, &format!("{lo} to {hi}")))
        }
    }

    /// An integer count from `min` to `max` (the resource limit, with its reason).
    fn count(
        &self,
        key: &str,
        n: usize,
        (min, max): (usize, usize),
        reason: &str,
    ) -> Result<usize, ModelError> {
        if n < min {
            Err(self.out_of_range(key, n, &format!("an integer ≥ {min}")))
        } else if n > max {
            Err(self.out_of_range(
                key,
                n,
                &format!("an integer from {min} to {max}: the limit is {max} because {reason}"),
            ))
        } else {
            Ok(n)
        }
    }

    fn model(&self, raw: RawModel) -> Result<Model, ModelError> {
        let units = self.units(raw.structure.modal.as_ref())?;
        let structure = self.structure(raw.structure)?;
        let (aero, q_table) = self.aero(raw.aerodynamics, &structure, units)?;
        let flight = self.flight(raw.flight)?;
        let actuator = raw
            .actuator
            .map(|a| self.actuator(a, flight.atmosphere.pressure_pa))
            .transpose()?;
        let analysis = self.analysis(raw.analysis, &flight, &aero)?;
        Ok(Model {
            file: self.file.clone(),
            name: raw.model.name,
            description: raw.model.description,
            structure,
            aero,
            flight,
            actuator,
            analysis,
            q_table,
        })
    }

    fn material(&self, key: &str, m: RawMaterial) -> Result<Material, ModelError> {
        Ok(Material {
            youngs_modulus_pa: self
                .positive(&format!("{key}.youngs_modulus_pa"), m.youngs_modulus_pa)?,
            poisson_ratio: self.within(
                &format!("{key}.poisson_ratio"),
                m.poisson_ratio,
                0.0,
                0.49,
            )?,
            density_kg_m3: self.positive(&format!("{key}.density_kg_m3"), m.density_kg_m3)?,
        })
    }

    fn structure(&self, raw: RawStructure) -> Result<StructureSpec, ModelError> {
        let given = [
            raw.fin.is_some(),
            raw.plate.is_some(),
            raw.typical_section.is_some(),
            raw.modal.is_some(),
            raw.missile.is_some(),
            raw.nastran.is_some(),
        ];
        match given.iter().filter(|g| **g).count() {
            0 => Err(ModelError::Missing {
                file: self.file.clone(),
                key: "structure.fin".into(),
                why: "give one of [structure.fin], [structure.plate], [structure.typical_section], [structure.modal], [structure.missile] or [structure.nastran]"
                    .into(),
            }),
            1 => {
                if let Some(f) = raw.fin {
                    self.fin(f).map(StructureSpec::Fin)
                } else if let Some(p) = raw.plate {
                    self.plate(p).map(StructureSpec::Plate)
                } else if let Some(m) = raw.modal {
                    self.modal(m).map(StructureSpec::Modal)
                } else if let Some(m) = raw.missile {
                    self.missile(m).map(|s| StructureSpec::Missile(Box::new(s)))
                } else if let Some(n) = raw.nastran {
                    self.nastran(n).map(|s| StructureSpec::Nastran(Box::new(s)))
                } else {
                    let t = raw.typical_section.expect("exactly one structure table is given");
                    self.typical_section(t).map(StructureSpec::TypicalSection)
                }
            }
            _ => Err(ModelError::Inconsistent {
                file: self.file.clone(),
                message: "more than one of [structure.fin], [structure.plate], [structure.typical_section], [structure.modal], [structure.missile], [structure.nastran] is given; give exactly one".into(),
            }),
        }
    }

    /// A structured mesh must resolve the requested modes: at least two elements each way and
    /// four elements per requested mode.
    fn mesh(&self, key: &str, nx: usize, ny: usize, modes: usize) -> Result<(), ModelError> {
        if nx * ny > MAX_MESH_ELEMENTS {
            return Err(ModelError::Inconsistent {
                file: self.file.clone(),
                message: format!(
                    "{key}: a {nx} × {ny} mesh has {} elements; the limit is {MAX_MESH_ELEMENTS} because {MESH_REASON}",
                    nx * ny
                ),
            });
        }
        if nx < 2 || ny < 2 || nx * ny < 4 * modes {
            return Err(ModelError::Inconsistent {
                file: self.file.clone(),
                message: format!(
                    "{key}: a {nx} × {ny} mesh is too coarse for {modes} modes \
                     (allowed: at least 2 elements each way and 4 elements per mode, i.e. ≥ {} elements)",
                    4 * modes
                ),
            });
        }
        Ok(())
    }

    fn fin(&self, f: RawFin) -> Result<FinSpec, ModelError> {
        self.fin_at("structure.fin", f)
    }

    /// A fin's plate keys under the table `table` (`structure.fin`, `structure.missile.movable_fin`).
    fn fin_at(&self, table: &str, f: RawFin) -> Result<FinSpec, ModelError> {
        let k = |s: &str| format!("{table}.{s}");
        let root = self.positive(&k("root_chord_m"), f.root_chord_m)?;
        let tip = self.positive(&k("tip_chord_m"), f.tip_chord_m)?;
        let span = self.positive(&k("span_m"), f.span_m)?;
        let sweep = self.within(&k("sweep_le_deg"), f.sweep_le_deg, -75.0, 75.0)?;
        let t_root = self.positive(&k("thickness_root_m"), f.thickness_root_m)?;
        let t_tip = self.positive(&k("thickness_tip_m"), f.thickness_tip_m.unwrap_or(t_root))?;
        let modes = self.count(&k("modes"), f.modes, (1, MAX_MODES), MODES_REASON)?;
        let mesh_span = self.count(
            &k("mesh_span"),
            f.mesh_span,
            (2, MAX_MESH_ELEMENTS / 2),
            MESH_REASON,
        )?;
        let mesh_chord = self.count(
            &k("mesh_chord"),
            f.mesh_chord,
            (2, MAX_MESH_ELEMENTS / 2),
            MESH_REASON,
        )?;
        self.mesh(&k("mesh_span × mesh_chord"), mesh_span, mesh_chord, modes)?;
        Ok(FinSpec {
            planform: Planform {
                root_chord_m: root,
                tip_chord_m: tip,
                span_m: span,
                sweep_le_rad: sweep.to_radians(),
            },
            thickness_root_m: t_root,
            thickness_tip_m: t_tip,
            trailing_edge_thickness_ratio: self.within(
                &k("trailing_edge_thickness_ratio"),
                f.trailing_edge_thickness_ratio,
                0.01,
                1.99,
            )?,
            material: self.material(&k("material"), f.material)?,
            rear_modulus_ratio: self.within(
                &k("rear_modulus_ratio"),
                f.rear_modulus_ratio,
                0.01,
                1.99,
            )?,
            zone_split_chord_fraction: self.within(
                &k("zone_split_chord_fraction"),
                f.zone_split_chord_fraction,
                0.0,
                1.0,
            )?,
            hinge_chord_fraction: self.within(
                &k("hinge_chord_fraction"),
                f.hinge_chord_fraction,
                0.0,
                1.0,
            )?,
            mesh_span,
            mesh_chord,
            modes,
            damping_ratio: self.within(&k("damping_ratio"), f.damping_ratio, 0.0, 0.5)?,
            pitch_stiffness_nm_per_rad: self.bounded(
                &k("pitch_stiffness_nm_per_rad"),
                f.pitch_stiffness_nm_per_rad,
                (0.0, MAX_PITCH_STIFFNESS),
                PITCH_STIFFNESS_REASON,
            )?,
            fictitious_pitch_inertia_kg_m2: self.non_negative(
                &k("fictitious_pitch_inertia_kg_m2"),
                f.fictitious_pitch_inertia_kg_m2,
            )?,
        })
    }

    /// `[structure.nastran]`: the keys checked, then the deck read and its cards turned into
    /// the FE fin ([`super::nastran`]); a deck error names the key, the deck and the card.
    fn nastran(&self, n: RawNastranFin) -> Result<NastranFinSpec, ModelError> {
        let k = |s: &str| format!("structure.nastran.{s}");
        let id = |key: &str, v: Option<i64>| -> Result<Option<u32>, ModelError> {
            match v {
                None => Ok(None),
                Some(v) if (1..=u32::MAX as i64).contains(&v) => Ok(Some(v as u32)),
                Some(v) => Err(self.out_of_range(
                    &k(key),
                    v,
                    &format!("a Nastran id from 1 to {}", u32::MAX),
                )),
            }
        };
        let (hinge_grid, hinge_line_grid) = match (n.hinge_grid, n.hinge_grids.as_deref()) {
            (Some(_), Some(_)) => {
                return Err(ModelError::Inconsistent {
                    file: self.file.clone(),
                    message: format!(
                        "{} and {} are both given: give one (hinge_grid: the grid whose R2 is the pitch, about basic Y; hinge_grids = [A, B]: a hinge line through two grids, A's rotation about it the pitch)",
                        k("hinge_grid"),
                        k("hinge_grids")
                    ),
                });
            }
            (h, None) => (id("hinge_grid", h)?, None),
            (None, Some(&[a, b])) => {
                let (a, b) = (id("hinge_grids", Some(a))?, id("hinge_grids", Some(b))?);
                if a == b {
                    return Err(self.out_of_range(
                        &k("hinge_grids"),
                        format!("[{}, {}]", a.unwrap_or(0), b.unwrap_or(0)),
                        "two different grids [A, B] on the hinge line",
                    ));
                }
                (a, b)
            }
            (None, Some(other)) => {
                return Err(self.out_of_range(
                    &k("hinge_grids"),
                    format!("{other:?}"),
                    "two grid ids [A, B] on the hinge line, A the grid whose rotation about the line is the pitch",
                ));
            }
        };
        let spc_set = id("spc_set", n.spc_set)?;
        let modes = self.count(&k("modes"), n.modes, (1, MAX_MODES), MODES_REASON)?;
        let damping_ratio = self.within(&k("damping_ratio"), n.damping_ratio, 0.0, 0.5)?;
        let pitch = self.bounded(
            &k("pitch_stiffness_nm_per_rad"),
            n.pitch_stiffness_nm_per_rad,
            (0.0, MAX_PITCH_STIFFNESS),
            PITCH_STIFFNESS_REASON,
        )?;
        let inertia = self.non_negative(
            &k("fictitious_pitch_inertia_kg_m2"),
            n.fictitious_pitch_inertia_kg_m2,
        )?;
        if hinge_grid.is_none() {
            for (key, v) in [
                ("pitch_stiffness_nm_per_rad", pitch),
                ("fictitious_pitch_inertia_kg_m2", inertia),
            ] {
                if v != 0.0 {
                    return Err(self.out_of_range(
                        &k(key),
                        v,
                        "0 without structure.nastran.hinge_grid or hinge_grids (the spring and inertia act on the hinge grid's pitch): give hinge_grid or hinge_grids",
                    ));
                }
            }
        }
        let planform = Planform {
            root_chord_m: self.positive(&k("root_chord_m"), n.root_chord_m)?,
            tip_chord_m: self.positive(&k("tip_chord_m"), n.tip_chord_m)?,
            span_m: self.positive(&k("span_m"), n.span_m)?,
            sweep_le_rad: self
                .within(&k("sweep_le_deg"), n.sweep_le_deg, -75.0, 75.0)?
                .to_radians(),
        };
        let root_leading_edge_m = match n.root_leading_edge_m.as_deref() {
            None => [0.0, 0.0],
            Some(&[x, y]) if x.is_finite() && y.is_finite() => [x, y],
            Some(other) => {
                return Err(self.out_of_range(
                    &k("root_leading_edge_m"),
                    format!("{other:?}"),
                    "two finite numbers [X, Y], m: the basic coordinates of the planform's root leading edge",
                ));
            }
        };
        let units = self.deck_units(&k("units"), n.units.as_deref())?;
        let path = self.relative(&n.deck);
        let deck_error = |message: String| ModelError::Inconsistent {
            file: self.file.clone(),
            message: format!("{} = \"{}\": {message}", k("deck"), n.deck),
        };
        let bulk = crate::nastran::bulk::read_bulk(&path).map_err(|e| deck_error(e.to_string()))?;
        let keys = super::nastran::DeckFinKeys {
            hinge_grid,
            hinge_line_grid,
            spc_set,
            modes,
            damping_ratio,
            pitch_stiffness_nm_per_rad: pitch,
            pitch_inertia_kg_m2: inertia,
            planform,
            root_leading_edge_m,
            units,
        };
        let (fin, warning) = super::nastran::shell_fin(&path, &bulk, &keys).map_err(deck_error)?;
        Ok(NastranFinSpec {
            deck: path,
            planform,
            fin,
            hinge_grid,
            warning,
        })
    }

    fn typical_section(&self, t: RawTypicalSection) -> Result<TypicalSectionSpec, ModelError> {
        let k = |s: &str| format!("structure.typical_section.{s}");
        Ok(TypicalSectionSpec {
            semichord_m: self.positive(&k("semichord_m"), t.semichord_m)?,
            elastic_axis_semichords: self.within(
                &k("elastic_axis_semichords"),
                t.elastic_axis_semichords,
                -1.0,
                1.0,
            )?,
            center_of_mass_offset_semichords: self.within(
                &k("center_of_mass_offset_semichords"),
                t.center_of_mass_offset_semichords,
                -2.0,
                2.0,
            )?,
            radius_of_gyration_squared: self.positive(
                &k("radius_of_gyration_squared"),
                t.radius_of_gyration_squared,
            )?,
            mass_ratio: self.positive(&k("mass_ratio"), t.mass_ratio)?,
            frequency_ratio: self.positive(&k("frequency_ratio"), t.frequency_ratio)?,
            pitch_frequency_rad_s: self
                .positive(&k("pitch_frequency_rad_s"), t.pitch_frequency_rad_s)?,
            structural_damping_g: self.within(
                &k("structural_damping_g"),
                t.structural_damping_g,
                0.0,
                1.0,
            )?,
        })
    }

    fn edge(&self, key: &str, s: &str) -> Result<Edge, ModelError> {
        match s {
            "clamped" => Ok(Edge::Clamped),
            "simply_supported" => Ok(Edge::SimplySupported),
            "free" => Ok(Edge::Free),
            other => Err(self.out_of_range(
                key,
                format!("\"{other}\""),
                "\"clamped\", \"simply_supported\" or \"free\"",
            )),
        }
    }

    fn plate(&self, p: RawPlate) -> Result<PlateSpec, ModelError> {
        let k = |s: &str| format!("structure.plate.{s}");
        let modes = self.count(&k("modes"), p.modes, (1, MAX_MODES), MODES_REASON)?;
        let mesh_x = self.count(
            &k("mesh_x"),
            p.mesh_x,
            (2, MAX_MESH_ELEMENTS / 2),
            MESH_REASON,
        )?;
        let mesh_y = self.count(
            &k("mesh_y"),
            p.mesh_y,
            (2, MAX_MESH_ELEMENTS / 2),
            MESH_REASON,
        )?;
        self.mesh("structure.plate.mesh_x × mesh_y", mesh_x, mesh_y, modes)?;
        if p.edges.len() != 4 {
            return Err(self.out_of_range(
                &k("edges"),
                format!("{} entries", p.edges.len()),
                "exactly 4 edges: [leading (x = 0), trailing (x = a), root (y = 0), tip (y = b)]",
            ));
        }
        let mut edges = [Edge::Free; 4];
        for (i, s) in p.edges.iter().enumerate() {
            edges[i] = self.edge(&format!("structure.plate.edges[{i}]"), s)?;
        }
        Ok(PlateSpec {
            length_m: self.positive(&k("length_m"), p.length_m)?,
            width_m: self.positive(&k("width_m"), p.width_m)?,
            thickness_m: self.positive(&k("thickness_m"), p.thickness_m)?,
            material: self.material("structure.plate.material", p.material)?,
            edges,
            mesh_x,
            mesh_y,
            modes,
            damping_ratio: self.within(&k("damping_ratio"), p.damping_ratio, 0.0, 0.5)?,
        })
    }

    fn aero(
        &self,
        a: RawAerodynamics,
        s: &StructureSpec,
        units: Units,
    ) -> Result<(AeroSpec, Option<QTableSpec>), ModelError> {
        let k = |s: &str| format!("aerodynamics.{s}");
        let theory = match (a.theory.as_str(), s) {
            ("tabulated", StructureSpec::Modal(_)) => AeroTheory::Tabulated,
            (other, StructureSpec::Modal(_)) => {
                return Err(self.out_of_range(
                    &k("theory"),
                    format!("\"{other}\""),
                    "\"tabulated\" (with q_table = \"FILE.qtab\") for a [structure.modal]",
                ));
            }
            ("theodorsen", StructureSpec::TypicalSection(_)) => AeroTheory::Theodorsen,
            (other, StructureSpec::TypicalSection(_)) => {
                return Err(self.out_of_range(
                    &k("theory"),
                    format!("\"{other}\""),
                    "\"theodorsen\" for a [structure.typical_section]",
                ));
            }
            ("strip", StructureSpec::Fin(_)) => AeroTheory::Strip,
            ("strip", _) => {
                return Err(self.out_of_range(
                    &k("theory"),
                    "\"strip\"",
                    "\"first_order\" or \"mach_corrected\" for a [structure.plate] or a [structure.missile]; Theodorsen strip theory needs a [structure.fin]",
                ));
            }
            ("first_order", _) => AeroTheory::Piston(PistonTheory::FirstOrder),
            ("mach_corrected", _) => AeroTheory::Piston(PistonTheory::MachCorrected),
            ("tabulated", _) => {
                return Err(self.out_of_range(
                    &k("theory"),
                    "\"tabulated\"",
                    "\"first_order\" or \"mach_corrected\" (piston theory on the panel grid); tabulated Q(ik) needs a [structure.modal]",
                ));
            }
            (other, _) => {
                return Err(self.out_of_range(
                    &k("theory"),
                    format!("\"{other}\""),
                    "\"first_order\" or \"mach_corrected\" (piston theory on the panel grid), or \"strip\" (Theodorsen strip theory over a fin)",
                ));
            }
        };
        if !(1..=2).contains(&a.faces) {
            return Err(self.out_of_range(
                &k("faces"),
                a.faces,
                "1 (one wetted face) or 2 (both faces)",
            ));
        }
        if !(1..=8).contains(&a.gauss_points) {
            return Err(self.out_of_range(&k("gauss_points"), a.gauss_points, "1 to 8"));
        }
        let q_table = match (theory, &a.q_table, &a.q_op4, s) {
            (_, Some(_), Some(file), _) => {
                return Err(self.out_of_range(
                    &k("q_op4"),
                    format!("\"{file}\""),
                    "either q_table (a .qtab file) or q_op4 (an OP4 file with the QHH), not both",
                ));
            }
            (AeroTheory::Tabulated, None, Some(file), StructureSpec::Modal(m)) => {
                Some(self.q_op4(&a, file, m.mode_names.len(), m.op4_modes.as_deref(), units)?)
            }
            (AeroTheory::Tabulated, Some(file), None, StructureSpec::Modal(m)) => {
                if units != Units::Si {
                    return Err(self.out_of_range(
                        "structure.modal.units",
                        "\"in_lbf_s\"",
                        "\"si\" with a .qtab q_table (the .qtab format is SI, per Pa); in-lbf-s needs the QHH from an OP4 file (aerodynamics.q_op4)",
                    ));
                }
                Some(self.q_table(file, m.mode_names.len())?)
            }
            (AeroTheory::Tabulated, None, None, _) => {
                return Err(ModelError::Missing {
                    file: self.file.clone(),
                    key: k("q_table"),
                    why: "theory = \"tabulated\" reads Q(ik) from a .qtab file, or from an OP4 file's QHH with q_op4 (paths relative to the model file)".into(),
                });
            }
            (_, Some(file), _, _) => {
                return Err(self.out_of_range(
                    &k("q_table"),
                    format!("\"{file}\""),
                    "only with theory = \"tabulated\" (remove the key)",
                ));
            }
            (_, _, Some(file), _) => {
                return Err(self.out_of_range(
                    &k("q_op4"),
                    format!("\"{file}\""),
                    "only with theory = \"tabulated\" (remove the key)",
                ));
            }
            _ => None,
        };
        if a.q_op4.is_none() {
            for (key, given) in [
                ("q_matrix", a.q_matrix.is_some()),
                ("q_mach_k", a.q_mach_k.is_some()),
                ("q_deck", a.q_deck.is_some()),
            ] {
                if given {
                    return Err(self.out_of_range(
                        &k(key),
                        "given",
                        "only with q_op4 = \"FILE.op4\" (the QHH from an OP4 file; remove the key)",
                    ));
                }
            }
        }
        let b = match (&q_table, a.reference_semichord_m) {
            (Some(t), given) => {
                let table_b = t.tables.reference_semichord_m();
                if let Some(b) = given
                    && !(b.is_finite() && (b - table_b).abs() <= 1e-9 * table_b)
                {
                    return Err(self.out_of_range(
                        &k("reference_semichord_m"),
                        b,
                        &format!(
                            "the q table's semichord_m = {table_b} ({}); omit the key to take it from the table",
                            t.path.display()
                        ),
                    ));
                }
                table_b
            }
            (None, Some(b)) => self.positive(&k("reference_semichord_m"), b)?,
            (None, None) => {
                0.5 * s
                    .planform()
                    .expect("every structure but a modal model has a planform")
                    .root_chord_m
            }
        };
        let default_lags = crate::aero::rational::ROGER_LAGS.to_vec();
        let lag_count = |n: i64| -> Result<usize, ModelError> {
            if (1..=12).contains(&n) {
                Ok(n as usize)
            } else {
                Err(self.out_of_range(
                    &k("rfa_lags"),
                    n,
                    "a list of 1 to 12 lag roots, a number of lags to search (1 to 12), or \"auto\" (4, searched)",
                ))
            }
        };
        let (rfa_lags, rfa_lag_search) = match &a.rfa_lags {
            None => (default_lags, None),
            Some(RawLags::Count(n)) => (default_lags, Some(lag_count(*n)?)),
            Some(RawLags::Word(w)) if w == "auto" => (default_lags, Some(4)),
            Some(RawLags::Word(w)) => {
                return Err(self.out_of_range(
                    &k("rfa_lags"),
                    format!("\"{w}\""),
                    "a list of 1 to 12 lag roots, a number of lags to search (1 to 12), or \"auto\" (4, searched)",
                ));
            }
            Some(RawLags::List(lags)) => {
                if lags.is_empty() || lags.len() > 12 {
                    return Err(self.out_of_range(
                        &k("rfa_lags"),
                        format!("{} values", lags.len()),
                        "1 to 12 lag roots (reduced frequencies)",
                    ));
                }
                for (i, &g) in lags.iter().enumerate() {
                    if !(g.is_finite() && g > 0.0) || lags[..i].contains(&g) {
                        return Err(self.out_of_range(
                            &format!("aerodynamics.rfa_lags[{i}]"),
                            g,
                            "a finite reduced frequency > 0, distinct from the others",
                        ));
                    }
                }
                (lags.clone(), None)
            }
        };
        let rfa = self.rfa_spec(&a)?;
        let panels_span = self.count(
            &k("panels_span"),
            a.panels_span,
            (1, MAX_PANELS_PER_SIDE),
            PANELS_REASON,
        )?;
        let panels_chord = self.count(
            &k("panels_chord"),
            a.panels_chord,
            (1, MAX_PANELS_PER_SIDE),
            PANELS_REASON,
        )?;
        if panels_span * panels_chord > MAX_PANELS {
            return Err(ModelError::Inconsistent {
                file: self.file.clone(),
                message: format!(
                    "aerodynamics.panels_span × panels_chord = {panels_span} × {panels_chord} = {} panels; the limit is {MAX_PANELS} because {PANELS_REASON}",
                    panels_span * panels_chord
                ),
            });
        }
        Ok((
            AeroSpec {
                theory,
                rfa_lags,
                rfa_lag_search,
                rfa,
                panels_span,
                panels_chord,
                gauss_points: a.gauss_points,
                faces: a.faces,
                reference_semichord_m: b,
            },
            q_table,
        ))
    }

    /// `aerodynamics.rfa`, `rfa_weighting` and `rfa_reference_velocity_m_s`.
    fn rfa_spec(&self, a: &RawAerodynamics) -> Result<crate::aero::rational::RfaSpec, ModelError> {
        use crate::aero::rational::rfa_weights::RfaWeighting;
        use crate::aero::rational::{RfaMethod, RfaSpec};
        let method = match a.rfa.as_deref() {
            None | Some("roger") => RfaMethod::Roger,
            Some("minimum_state") => RfaMethod::MinimumState,
            Some(other) => {
                return Err(self.out_of_range(
                    "aerodynamics.rfa",
                    format!("\"{other}\""),
                    "\"roger\" (Roger's least squares, n lag states per lag root) or \"minimum_state\" (Karpel's, one lag state per lag root)",
                ));
            }
        };
        let ms_only = |key: &str, v: String| {
            self.out_of_range(
                key,
                v,
                "only with aerodynamics.rfa = \"minimum_state\" (Roger's fit is entry by entry: weights cannot change it)",
            )
        };
        if method == RfaMethod::Roger {
            if let Some(w) = &a.rfa_weighting {
                return Err(ms_only("aerodynamics.rfa_weighting", format!("\"{w}\"")));
            }
            if let Some(u) = a.rfa_reference_velocity_m_s {
                return Err(ms_only(
                    "aerodynamics.rfa_reference_velocity_m_s",
                    u.to_string(),
                ));
            }
            return Ok(RfaSpec::default());
        }
        let weighting = match a.rfa_weighting.as_deref() {
            None | Some("physical") => RfaWeighting::Physical,
            Some("normalized") => RfaWeighting::Normalized,
            Some("none") => RfaWeighting::None,
            Some(other) => {
                return Err(self.out_of_range(
                    "aerodynamics.rfa_weighting",
                    format!("\"{other}\""),
                    "\"physical\" (after Karpel 1990, the default), \"normalized\" (1/max|Q_ij|) or \"none\"",
                ));
            }
        };
        let reference_velocity_m_s = match a.rfa_reference_velocity_m_s {
            None => None,
            Some(_) if weighting != RfaWeighting::Physical => {
                return Err(self.out_of_range(
                    "aerodynamics.rfa_reference_velocity_m_s",
                    a.rfa_reference_velocity_m_s.unwrap_or_default(),
                    "only with rfa_weighting = \"physical\"",
                ));
            }
            Some(u) => Some(self.positive("aerodynamics.rfa_reference_velocity_m_s", u)?),
        };
        Ok(RfaSpec {
            method,
            weighting,
            reference_velocity_m_s,
        })
    }

    /// Read `aerodynamics.q_table` (relative to the model file) and check it has `n` modes.
    fn q_table(&self, file: &str, n: usize) -> Result<QTableSpec, ModelError> {
        let key = "aerodynamics.q_table";
        let path = self
            .file
            .parent()
            .map_or_else(|| PathBuf::from(file), |dir| dir.join(file));
        let tables = MachTables::read(&path).map_err(|table_error| ModelError::QTable {
            file: self.file.clone(),
            key: key.into(),
            value: file.into(),
            table_error: Box::new(table_error),
        })?;
        let modes = tables.n_modes();
        if modes != n {
            return Err(ModelError::Inconsistent {
                file: self.file.clone(),
                message: format!(
                    "{key} = \"{file}\" ({}) has {modes} modes, but structure.modal.mode_names has {n}: the table must be over the model's generalized coordinates, in the same order",
                    path.display()
                ),
            });
        }
        Ok(QTableSpec { path, tables })
    }

    /// A path of the model file, relative to the model file's directory.
    fn relative(&self, file: &str) -> PathBuf {
        self.file
            .parent()
            .map_or_else(|| PathBuf::from(file), |dir| dir.join(file))
    }

    /// `structure.modal.units` (absent: SI; no modal model: SI).
    fn units(&self, m: Option<&RawModalStructure>) -> Result<Units, ModelError> {
        match m.and_then(|m| m.units.as_deref()) {
            None | Some("si") => Ok(Units::Si),
            Some("in_lbf_s") => Ok(Units::InLbfS),
            Some(other) => Err(self.out_of_range(
                "structure.modal.units",
                format!("\"{other}\""),
                "\"si\" (metres, kilograms, seconds; the default) or \"in_lbf_s\" (inches, pounds-force, seconds, Nastran's customary system: the matrices are converted to SI on input)",
            )),
        }
    }

    /// An OP4 error as a model error: the key that named the file or the matrix.
    fn op4_error(&self, key: &str, value: &str, e: Op4Error) -> ModelError {
        ModelError::Op4 {
            file: self.file.clone(),
            key: key.into(),
            value: value.into(),
            op4_error: Box::new(e),
        }
    }

    /// The matrices of `[structure.modal]` given by name, read from its `op4` file (with the
    /// key that named each).
    fn modal_op4(
        &self,
        m: &RawModalStructure,
        kept: Option<&[usize]>,
    ) -> Result<Vec<(String, Op4Matrix)>, ModelError> {
        let named: Vec<(&str, &str)> = [
            ("mass", Some(&m.mass)),
            ("stiffness", Some(&m.stiffness)),
            ("damping", m.damping.as_ref()),
        ]
        .into_iter()
        .filter_map(|(key, r)| match r {
            Some(RawMatrix::Op4(name)) => Some((key, name.as_str())),
            _ => None,
        })
        .collect();
        let file = match (&m.op4, named.first()) {
            (None, None) => return Ok(Vec::new()),
            (None, Some((key, name))) => {
                return Err(ModelError::Missing {
                    file: self.file.clone(),
                    key: "structure.modal.op4".into(),
                    why: format!(
                        "structure.modal.{key} = \"{name}\" names a matrix of an OP4 file: give the file, op4 = \"FILE.op4\" (relative to the model file), or the matrix as an array of rows"
                    ),
                });
            }
            (Some(file), None) => {
                return Err(self.out_of_range(
                    "structure.modal.op4",
                    format!("\"{file}\""),
                    "only with a matrix given by its name in the file, e.g. mass = \"MHH\" (remove the key)",
                ));
            }
            (Some(file), Some(_)) => file,
        };
        let path = self.relative(file);
        let names: Vec<&str> = named.iter().map(|(_, n)| *n).collect();
        // Shapes first (no allocation), so a header declaring a huge matrix is refused here.
        let n = m.mode_names.len();
        let listed = crate::nastran::op4::list(&path)
            .map_err(|e| self.op4_error("structure.modal.op4", file, e))?;
        for (key, name) in &named {
            if let Some(l) = listed.iter().find(|l| l.name == *name) {
                self.op4_modal_shape(key, name, l.nrows, l.ncols, n, kept)?;
            }
        }
        let matrices = crate::nastran::op4::read_named(&path, &names).map_err(|e| {
            let missing = match &e {
                Op4Error::NotFound { name, .. } | Op4Error::Duplicate { name, .. } => {
                    named.iter().find(|(_, n)| n == name)
                }
                _ => None,
            };
            match missing {
                Some((key, name)) => self.op4_error(&format!("structure.modal.{key}"), name, e),
                None => self.op4_error("structure.modal.op4", file, e),
            }
        })?;
        Ok(named
            .iter()
            .zip(matrices)
            .map(|((key, _), m)| ((*key).to_string(), m))
            .collect())
    }

    /// `structure.modal.op4_modes`, checked: one 1-based OP4 mode per mode name, no mode twice,
    /// the structural matrices read from an OP4 file; returned 0-based (`None` without the key).
    fn op4_modes(&self, m: &RawModalStructure) -> Result<Option<Vec<usize>>, ModelError> {
        let key = "structure.modal.op4_modes";
        let Some(modes) = &m.op4_modes else {
            return Ok(None);
        };
        if m.op4.is_none() {
            return Err(self.out_of_range(
                key,
                format!("{modes:?}"),
                "only with structure.modal.op4 = \"FILE.op4\" (it keeps some modes of the OP4 file's matrices; remove the key for matrices given as arrays)",
            ));
        }
        if modes.len() != m.mode_names.len() {
            return Err(ModelError::Inconsistent {
                file: self.file.clone(),
                message: format!(
                    "{key} has {} entries and structure.modal.mode_names {}: give one OP4 mode number per mode name",
                    modes.len(),
                    m.mode_names.len()
                ),
            });
        }
        for (i, &mode) in modes.iter().enumerate() {
            if mode == 0 || modes[..i].contains(&mode) {
                return Err(self.out_of_range(
                    &format!("{key}[{i}]"),
                    mode,
                    "a mode number of the OP4 matrices, from 1, not kept twice",
                ));
            }
        }
        Ok(Some(modes.iter().map(|m| m - 1).collect()))
    }

    /// The shape of an OP4 matrix of `structure.modal.{key}` (`name` in the file): `n × n`, or
    /// with `op4_modes` (`kept`, 0-based) square with every kept mode inside.
    fn op4_modal_shape(
        &self,
        key: &str,
        name: &str,
        rows: usize,
        cols: usize,
        n: usize,
        kept: Option<&[usize]>,
    ) -> Result<(), ModelError> {
        let message = match kept {
            None if (rows, cols) != (n, n) => format!(
                "structure.modal.{key} = \"{name}\" is {rows} × {cols} in the OP4 file, expected {n} × {n} (one row and column per entry of structure.modal.mode_names; structure.modal.op4_modes keeps some modes of a larger matrix)"
            ),
            Some(k) => {
                let highest = k.iter().max().map_or(0, |m| m + 1);
                if rows != cols || rows < highest {
                    format!(
                        "structure.modal.{key} = \"{name}\" is {rows} × {cols} in the OP4 file: structure.modal.op4_modes keeps mode {highest}, so a square matrix of at least {highest} modes is expected"
                    )
                } else {
                    return Ok(());
                }
            }
            None => return Ok(()),
        };
        Err(ModelError::Inconsistent {
            file: self.file.clone(),
            message,
        })
    }

    /// `structure.modal.{name}`: an array of rows or a real n × n matrix of the OP4 file
    /// (`from_op4`, by key), checked like an array, in SI.
    fn modal_matrix(
        &self,
        name: &str,
        raw: &RawMatrix,
        from_op4: &[(String, Op4Matrix)],
        units: Units,
        n: usize,
        kept: Option<&[usize]>,
    ) -> Result<Mat<f64>, ModelError> {
        let m = match raw {
            RawMatrix::Rows(rows) => self.matrix(name, rows, n)?,
            RawMatrix::Op4(matrix) => {
                let key = format!("structure.modal.{name}");
                let op4 = &from_op4
                    .iter()
                    .find(|(k, _)| k == name)
                    .expect("every named matrix was read")
                    .1;
                let real = op4.to_real().ok_or_else(|| {
                    self.out_of_range(
                        &key,
                        format!("\"{matrix}\""),
                        "a real matrix (the OP4 file's is complex)",
                    )
                })?;
                self.op4_modal_shape(name, matrix, real.nrows(), real.ncols(), n, kept)?;
                let mode = |i: usize| kept.map_or(i, |k| k[i]);
                let rows: Vec<Vec<f64>> = (0..n)
                    .map(|i| (0..n).map(|j| real[(mode(i), mode(j))]).collect())
                    .collect();
                self.matrix(name, &rows, n)?
            }
        };
        let f = units.structural();
        Ok(if f == 1.0 {
            m
        } else {
            Mat::from_fn(n, n, |i, j| f * m[(i, j)])
        })
    }

    /// The tabulated `Q(ik)` from the QHH of an OP4 file: `n` rows, `n` columns per (Mach, k)
    /// pair of `aerodynamics.q_mach_k` in that order, the reference semichord given.
    fn q_op4(
        &self,
        a: &RawAerodynamics,
        file: &str,
        n: usize,
        kept: Option<&[usize]>,
        units: Units,
    ) -> Result<QTableSpec, ModelError> {
        use crate::aero::unsteady::tabulated::TabulatedQ;
        let k = |s: &str| format!("aerodynamics.{s}");
        let name = a.q_matrix.as_deref().unwrap_or("QHH");
        let (pairs, b): (Vec<Vec<f64>>, f64) = match (&a.q_deck, &a.q_mach_k) {
            (Some(deck), Some(_)) => {
                return Err(self.out_of_range(
                    &k("q_deck"),
                    format!("\"{deck}\""),
                    "either q_mach_k (the pairs in the model file) or q_deck (the MKAERO cards of a bulk-data deck), not both",
                ));
            }
            (Some(deck), None) => {
                if let Some(b) = a.reference_semichord_m {
                    return Err(self.out_of_range(
                        &k("reference_semichord_m"),
                        b,
                        "taken from q_deck's AERO card (REFC / 2) with q_deck: remove the key",
                    ));
                }
                let bad = |message: String| ModelError::Inconsistent {
                    file: self.file.clone(),
                    message: format!("{} = \"{deck}\": {message}", k("q_deck")),
                };
                let cards = crate::nastran::deck::read_aero(&self.relative(deck)).map_err(bad)?;
                if cards.mach_k.is_empty() {
                    return Err(bad(
                        "the deck has no MKAERO1 or MKAERO2 card (the (Mach, k) pairs of the QHH)"
                            .into(),
                    ));
                }
                let Some(refc) = cards.reference_chord else {
                    return Err(bad(
                        "the deck has no AERO card (its REFC / 2 is the reference semichord)"
                            .into(),
                    ));
                };
                let b = 0.5 * refc * units.length();
                if !(b.is_finite() && b > 0.0) {
                    return Err(bad(format!(
                        "the AERO card's REFC {} is not > 0",
                        num(refc)
                    )));
                }
                (cards.mach_k.iter().map(|&(m, kk)| vec![m, kk]).collect(), b)
            }
            (None, Some(pairs)) => {
                let Some(b) = a.reference_semichord_m else {
                    return Err(ModelError::Missing {
                        file: self.file.clone(),
                        key: k("reference_semichord_m"),
                        why: "an OP4 QHH does not carry its reference length: give Nastran's REFC / 2 (the AERO card's reference chord halved), in metres, or q_deck".into(),
                    });
                };
                (
                    pairs.clone(),
                    self.positive(&k("reference_semichord_m"), b)?,
                )
            }
            (None, None) => {
                return Err(ModelError::Missing {
                    file: self.file.clone(),
                    key: k("q_mach_k"),
                    why: "the (Mach, k) pair of each block of n columns of the QHH, in its column order (the order of Nastran's MKAERO pairs), e.g. q_mach_k = [[0.8, 0.001], [0.8, 0.1]]; or q_deck = \"FILE.bdf\" with the MKAERO1/MKAERO2 and AERO cards".into(),
                });
            }
        };
        let pairs = &pairs;
        let most = MAX_TABLE_MACHS * MAX_TABLE_FREQUENCIES;
        if pairs.is_empty() || pairs.len() > most {
            return Err(self.out_of_range(
                &k("q_mach_k"),
                format!("{} pairs", pairs.len()),
                &format!("1 to {most} (Mach, k) pairs"),
            ));
        }
        for (i, p) in pairs.iter().enumerate() {
            let ok = p.len() == 2
                && p[0].is_finite()
                && (0.0..=MAX_MACH).contains(&p[0])
                && p[1].is_finite()
                && p[1] >= 0.0;
            if !ok {
                return Err(self.out_of_range(
                    &format!("aerodynamics.q_mach_k[{i}]"),
                    format!("{p:?}"),
                    &format!(
                        "a pair [Mach, k]: Mach 0 to {MAX_MACH}, reduced frequency k = ω b / U ≥ 0"
                    ),
                ));
            }
        }
        let path = self.relative(file);
        // With `op4_modes` the QHH holds all the OP4 output's modes (its rows), the kept ones
        // picked from each block.
        let highest = kept.map_or(n, |k| k.iter().max().map_or(0, |m| m + 1));
        let shape_ok = |rows: usize, cols: usize| match kept {
            None => (rows, cols) == (n, n * pairs.len()),
            Some(_) => rows >= highest && cols == rows * pairs.len(),
        };
        let shape_error = |rows: usize, cols: usize| ModelError::Inconsistent {
            file: self.file.clone(),
            message: match kept {
                None => format!(
                    "{} = \"{file}\": matrix `{name}` is {rows} × {cols}, expected {n} × {} (n = {n} generalized coordinates of structure.modal.mode_names; n columns for each of the {} (Mach, k) pairs of aerodynamics.q_mach_k)",
                    k("q_op4"),
                    n * pairs.len(),
                    pairs.len()
                ),
                Some(_) => format!(
                    "{} = \"{file}\": matrix `{name}` is {rows} × {cols}, expected N × N·{} with N ≥ {highest} (the OP4 output's N modes, as structure.modal.op4_modes keeps mode {highest}; N columns for each of the {} (Mach, k) pairs of aerodynamics.q_mach_k)",
                    k("q_op4"),
                    pairs.len(),
                    pairs.len()
                ),
            },
        };
        // The shape first (no allocation), so a header declaring a huge matrix is refused here.
        let listed =
            crate::nastran::op4::list(&path).map_err(|e| self.op4_error(&k("q_op4"), file, e))?;
        if let Some(l) = listed.iter().find(|l| l.name == name)
            && !shape_ok(l.nrows, l.ncols)
        {
            return Err(shape_error(l.nrows, l.ncols));
        }
        let q = crate::nastran::op4::read_named(&path, &[name])
            .map_err(|e| match e {
                Op4Error::NotFound { .. } | Op4Error::Duplicate { .. } if a.q_matrix.is_some() => {
                    self.op4_error(&k("q_matrix"), name, e)
                }
                e => self.op4_error(&k("q_op4"), file, e),
            })?
            .remove(0);
        if !shape_ok(q.nrows, q.ncols) {
            return Err(shape_error(q.nrows, q.ncols));
        }
        let total = q.nrows;
        let mode = |i: usize| kept.map_or(i, |k| k[i]);
        let source = format!("{} matrix {name}", path.display());
        let table_error = |e| ModelError::QTable {
            file: self.file.clone(),
            key: k("q_op4"),
            value: file.into(),
            table_error: Box::new(e),
        };
        let mut machs: Vec<f64> = pairs.iter().map(|p| p[0]).collect();
        machs.sort_by(f64::total_cmp);
        machs.dedup();
        if machs.len() > MAX_TABLE_MACHS {
            return Err(self.out_of_range(
                &k("q_mach_k"),
                format!("{} Mach numbers", machs.len()),
                &format!("at most {MAX_TABLE_MACHS} Mach numbers"),
            ));
        }
        let f = units.aerodynamic();
        let mut tables = Vec::with_capacity(machs.len());
        for &mach in &machs {
            let mut blocks: Vec<(f64, usize)> = pairs
                .iter()
                .enumerate()
                .filter(|(_, p)| p[0] == mach)
                .map(|(i, p)| (p[1], i))
                .collect();
            blocks.sort_by(|x, y| x.0.total_cmp(&y.0));
            if blocks.len() > MAX_TABLE_FREQUENCIES {
                return Err(self.out_of_range(
                    &k("q_mach_k"),
                    format!("{} reduced frequencies at Mach {}", blocks.len(), num(mach)),
                    &format!("at most {MAX_TABLE_FREQUENCIES} per Mach number"),
                ));
            }
            let ks: Vec<f64> = blocks.iter().map(|&(kk, _)| kk).collect();
            let mats: Vec<Mat<faer::c64>> = blocks
                .iter()
                .map(|&(_, p)| {
                    let m = q.complex_columns(p * total, total);
                    Mat::from_fn(n, n, |i, j| m[(mode(i), mode(j))] * f)
                })
                .collect();
            tables.push(TabulatedQ::build(&source, mach, b, ks, &mats).map_err(table_error)?);
        }
        let tables = MachTables::new(tables).map_err(table_error)?;
        Ok(QTableSpec { path, tables })
    }

    /// An n × n matrix of `structure.modal.{name}` with finite entries.
    fn matrix(&self, name: &str, rows: &[Vec<f64>], n: usize) -> Result<Mat<f64>, ModelError> {
        let key = format!("structure.modal.{name}");
        let inconsistent = |message: String| ModelError::Inconsistent {
            file: self.file.clone(),
            message,
        };
        if rows.len() != n {
            return Err(inconsistent(format!(
                "{key} has {} rows, expected {n} (an n × n array of rows, n = {n} entries of structure.modal.mode_names)",
                rows.len()
            )));
        }
        for (i, row) in rows.iter().enumerate() {
            if row.len() != n {
                return Err(inconsistent(format!(
                    "{key}[{i}] has {} entries, expected {n}: the matrix must be square, {n} × {n} (one row and column per entry of structure.modal.mode_names)",
                    row.len()
                )));
            }
            for (j, v) in row.iter().enumerate() {
                let a = v.abs();
                if !(v.is_finite() && a <= MAX_MODAL_ENTRY && (a == 0.0 || a >= MIN_MODAL_ENTRY)) {
                    return Err(self.out_of_range(
                        &format!("{key}[{i}][{j}]"),
                        v,
                        &format!(
                            "a finite number, 0 or of magnitude {} to {} (SI units of the generalized coordinates; rescale them otherwise: products such as K/M must stay within floating point)",
                            num(MIN_MODAL_ENTRY),
                            num(MAX_MODAL_ENTRY)
                        ),
                    ));
                }
            }
        }
        Ok(Mat::from_fn(n, n, |i, j| rows[i][j]))
    }

    /// `structure.modal.{name}` symmetric to [`SYMMETRY_TOLERANCE`] of its largest entry.
    fn symmetric(&self, name: &str, m: &Mat<f64>) -> Result<(), ModelError> {
        let n = m.nrows();
        let scale = (0..n)
            .flat_map(|i| (0..n).map(move |j| (i, j)))
            .fold(0.0_f64, |acc, (i, j)| acc.max(m[(i, j)].abs()));
        for i in 0..n {
            for j in 0..i {
                if (m[(i, j)] - m[(j, i)]).abs() > SYMMETRY_TOLERANCE * scale {
                    return Err(ModelError::Inconsistent {
                        file: self.file.clone(),
                        message: format!(
                            "structure.modal.{name} is not symmetric: {name}[{i}][{j}] = {} but {name}[{j}][{i}] = {} (allowed: a symmetric matrix, to {} of its largest entry)",
                            num(m[(i, j)]),
                            num(m[(j, i)]),
                            num(SYMMETRY_TOLERANCE)
                        ),
                    });
                }
            }
        }
        Ok(())
    }

    /// The smallest and largest eigenvalue of the symmetric `structure.modal.{name}`.
    fn eigenvalue_range(&self, name: &str, m: &Mat<f64>) -> Result<(f64, f64), ModelError> {
        let ev = m
            .self_adjoint_eigenvalues(faer::Side::Lower)
            .ok()
            .filter(|ev| ev.iter().all(|v| v.is_finite()))
            .ok_or_else(|| ModelError::Inconsistent {
                file: self.file.clone(),
                message: format!(
                    "structure.modal.{name}: its eigenvalues cannot be computed (allowed: a symmetric matrix of finite entries)"
                ),
            })?;
        let lo = ev.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = ev.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        Ok((lo, hi))
    }

    fn modal(&self, m: RawModalStructure) -> Result<ModalStructureSpec, ModelError> {
        let k = |s: &str| format!("structure.modal.{s}");
        let n = m.mode_names.len();
        if n > MAX_MODES {
            return Err(self.out_of_range(
                &k("mode_names"),
                format!("{n} names"),
                &format!("at most {MAX_MODES} generalized coordinates ({MODES_REASON})"),
            ));
        }
        if n == 0 {
            return Err(self.out_of_range(
                &k("mode_names"),
                "[]",
                "a list of one name per generalized coordinate (at least one)",
            ));
        }
        for (i, name) in m.mode_names.iter().enumerate() {
            if name.trim().is_empty() {
                return Err(self.out_of_range(
                    &format!("structure.modal.mode_names[{i}]"),
                    format!("\"{name}\""),
                    "a non-empty name",
                ));
            }
            if m.mode_names[..i].contains(name) {
                return Err(self.out_of_range(
                    &format!("structure.modal.mode_names[{i}]"),
                    format!("\"{name}\""),
                    "a name not used by another mode",
                ));
            }
        }
        let units = self.units(Some(&m))?;
        let kept = self.op4_modes(&m)?;
        let from_op4 = self.modal_op4(&m, kept.as_deref())?;
        let sel = kept.as_deref();
        let mass = self.modal_matrix("mass", &m.mass, &from_op4, units, n, sel)?;
        let stiffness = self.modal_matrix("stiffness", &m.stiffness, &from_op4, units, n, sel)?;
        let damping = match &m.damping {
            Some(d) => self.modal_matrix("damping", d, &from_op4, units, n, sel)?,
            None => Mat::zeros(n, n),
        };
        for (name, mat) in [
            ("mass", &mass),
            ("stiffness", &stiffness),
            ("damping", &damping),
        ] {
            self.symmetric(name, mat)?;
        }
        if let Some(pivot) = first_non_positive_pivot(&mass) {
            return Err(ModelError::Inconsistent {
                file: self.file.clone(),
                message: format!(
                    "structure.modal.mass is not positive definite (Cholesky factorization fails at row {pivot}; allowed: a symmetric positive-definite generalized mass)"
                ),
            });
        }
        let (lo, hi) = self.eigenvalue_range("mass", &mass)?;
        if hi > MAX_MASS_CONDITION * lo {
            return Err(ModelError::Inconsistent {
                file: self.file.clone(),
                message: format!(
                    "structure.modal.mass is ill-conditioned: its eigenvalues range from {} to {} (allowed: a ratio ≤ {}, so that M⁻¹K and M⁻¹B keep their digits)",
                    num(lo),
                    num(hi),
                    num(MAX_MASS_CONDITION)
                ),
            });
        }
        for (name, mat) in [("stiffness", &stiffness), ("damping", &damping)] {
            let (lo, hi) = self.eigenvalue_range(name, mat)?;
            if lo < -1e-9 * hi.abs().max(lo.abs()) {
                return Err(ModelError::Inconsistent {
                    file: self.file.clone(),
                    message: format!(
                        "structure.modal.{name} is not positive semi-definite: it has the eigenvalue {} (largest {}); allowed: a symmetric positive semi-definite generalized {name} (zero for rigid modes, never negative)",
                        num(lo),
                        num(hi)
                    ),
                });
            }
        }
        let hinge_pitch = match &m.hinge_pitch {
            None => None,
            Some(r) => {
                if r.len() != n {
                    return Err(ModelError::Inconsistent {
                        file: self.file.clone(),
                        message: format!(
                            "structure.modal.hinge_pitch has {} entries, expected {n} (one relative fin-root pitch, rad per unit coordinate, per entry of structure.modal.mode_names)",
                            r.len()
                        ),
                    });
                }
                for (i, v) in r.iter().enumerate() {
                    if !v.is_finite() {
                        return Err(self.out_of_range(
                            &format!("structure.modal.hinge_pitch[{i}]"),
                            v,
                            "a finite pitch, rad per unit generalized coordinate",
                        ));
                    }
                }
                if r.iter().all(|v| *v == 0.0) {
                    return Err(self.out_of_range(
                        &k("hinge_pitch"),
                        "all zeros",
                        "at least one non-zero entry (the actuator acts on the fin-root pitch); omit the key for a model without a hinge",
                    ));
                }
                Some(r.clone())
            }
        };
        Ok(ModalStructureSpec {
            hinge_pitch,
            op4_modes: kept,
            mode_names: m.mode_names,
            mass,
            damping,
            stiffness,
            structural_damping_g: self.within(
                &k("structural_damping_g"),
                m.structural_damping_g,
                0.0,
                1.0,
            )?,
        })
    }

    /// A bulk-data deck's unit system (`structure.nastran.units`, `structure.missile.body.units`).
    fn deck_units(&self, key: &str, v: Option<&str>) -> Result<Units, ModelError> {
        match v {
            None | Some("si") => Ok(Units::Si),
            Some("in_lbf_s") => Ok(Units::InLbfS),
            Some(other) => Err(self.out_of_range(
                key,
                format!("\"{other}\""),
                "\"si\" (metres, kilograms, seconds; the default) or \"in_lbf_s\" (inches, pounds-force, seconds; masses in lbf·s²/in times PARAM WTMASS: the deck is converted to SI on input; the model file's keys stay SI)",
            )),
        }
    }

    /// `[structure.missile.body]`'s station table (EI and mass per length, linear between the
    /// stations) and its uniform grid.
    fn body_table(
        &self,
        b: &RawBody,
        length: f64,
    ) -> Result<crate::structure::body::BodySections, ModelError> {
        let kb = |s: &str| format!("structure.missile.body.{s}");
        let need = |key: &str, v: &Option<Vec<f64>>| -> Result<Vec<f64>, ModelError> {
            v.clone().ok_or_else(|| ModelError::Missing {
                file: self.file.clone(),
                key: kb(key),
                why: "the body beam is a station table (stations_m, bending_stiffness_n_m2, mass_per_length_kg_m) or a bulk-data deck (deck = \"FILE.bdf\")".into(),
            })
        };
        let stations = need("stations_m", &b.stations_m)?;
        let bending = need("bending_stiffness_n_m2", &b.bending_stiffness_n_m2)?;
        let mass = need("mass_per_length_kg_m", &b.mass_per_length_kg_m)?;
        let n_st = stations.len();
        if !(2..=MAX_BODY_STATIONS).contains(&n_st) {
            return Err(self.out_of_range(
                &kb("stations_m"),
                format!("{n_st} stations"),
                &format!(
                    "2 to {MAX_BODY_STATIONS} stations, the first 0 and the last the body length"
                ),
            ));
        }
        for (i, w) in stations.windows(2).enumerate() {
            if !(w[0].is_finite() && w[1].is_finite() && w[1] > w[0]) {
                return Err(self.out_of_range(
                    &format!("{}[{}]", kb("stations_m"), i + 1),
                    w[1],
                    "stations increasing from 0 to the body length",
                ));
            }
        }
        let (first, last) = (stations[0], stations[n_st - 1]);
        if first != 0.0 || (last - length).abs() > 1e-9 * length {
            return Err(self.out_of_range(
                &kb("stations_m"),
                format!("[{}, …, {}]", num(first), num(last)),
                &format!("stations from 0 to the body length {}", num(length)),
            ));
        }
        for (key, values) in [
            ("bending_stiffness_n_m2", &bending),
            ("mass_per_length_kg_m", &mass),
        ] {
            if values.len() != n_st {
                return Err(self.out_of_range(
                    &kb(key),
                    format!("{} values", values.len()),
                    &format!("one value per station ({n_st})"),
                ));
            }
            for (i, &v) in values.iter().enumerate() {
                self.positive(&format!("{}[{i}]", kb(key)), v)?;
            }
        }
        let elements = self.count(
            &kb("elements"),
            b.elements.unwrap_or(40),
            (4, MAX_BODY_ELEMENTS),
            BODY_ELEMENTS_REASON,
        )?;
        Ok(crate::structure::body::BodySections::Stations {
            stations_m: stations,
            bending_stiffness_n_m2: bending,
            mass_per_length_kg_m: mass,
            n_elements: elements,
        })
    }

    /// `[structure.missile.body] deck`: the keys checked, the deck read and its bars turned
    /// into the body beam ([`super::nastran_body`]); a deck error names the key, the deck and
    /// the card.
    fn body_deck(
        &self,
        b: &RawBody,
        file: &str,
        length: f64,
    ) -> Result<
        (
            PathBuf,
            crate::nastran::bulk::BulkDeck,
            super::nastran_body::DeckBody,
        ),
        ModelError,
    > {
        let key = "structure.missile.body";
        let kb = |s: &str| format!("{key}.{s}");
        let units = self.deck_units(&kb("units"), b.units.as_deref())?;
        let nose_grid = match b.nose_grid {
            None => None,
            Some(v) if (1..=u32::MAX as i64).contains(&v) => Some(v as u32),
            Some(v) => {
                return Err(self.out_of_range(
                    &kb("nose_grid"),
                    v,
                    &format!("a Nastran grid id from 1 to {}", u32::MAX),
                ));
            }
        };
        let up = match b.up.as_deref() {
            None => [0.0, 0.0, 1.0],
            Some(&[x, y, z])
                if [x, y, z].iter().all(|v| v.is_finite()) && (x, y, z) != (0.0, 0.0, 0.0) =>
            {
                [x, y, z]
            }
            Some(other) => {
                return Err(self.out_of_range(
                    &kb("up"),
                    format!("{other:?}"),
                    "three finite numbers [X, Y, Z], not all 0: the basic direction of the pitch plane's up, normal to the body axis",
                ));
            }
        };
        let path = self.relative(file);
        let deck_error = |message: String| ModelError::Inconsistent {
            file: self.file.clone(),
            message: format!("{} = \"{file}\": {message}", kb("deck")),
        };
        let bulk = crate::nastran::bulk::read_bulk(&path).map_err(|e| deck_error(e.to_string()))?;
        let keys = super::nastran_body::DeckBodyKeys {
            units,
            nose_grid,
            up,
            length_m: length,
        };
        let body = super::nastran_body::deck_body(&path, &bulk, &keys, key).map_err(deck_error)?;
        Ok((path, bulk, body))
    }

    fn missile(&self, m: RawMissile) -> Result<MissileSpec, ModelError> {
        use crate::structure::body::{
            BodyBeam, BodySections, LumpedMass, NoseShape, SAME_NODE as BODY_SAME_NODE,
        };
        let k = |s: &str| format!("structure.missile.{s}");
        let modes = self.count(&k("modes"), m.modes, (1, MAX_MODES), MODES_REASON)?;
        let damping_ratio = self.within(&k("damping_ratio"), m.damping_ratio, 0.0, 0.5)?;
        let b = &m.body;
        let kb = |s: &str| format!("structure.missile.body.{s}");
        let length = self.positive(&kb("length_m"), b.length_m)?;
        let diameter = self.positive(&kb("diameter_m"), b.diameter_m)?;
        let nose_length = self.positive(&kb("nose_length_m"), b.nose_length_m)?;
        if nose_length > length {
            return Err(self.out_of_range(
                &kb("nose_length_m"),
                nose_length,
                &format!("a number > 0 and ≤ the body length {}", num(length)),
            ));
        }
        let nose = match b.nose_shape.as_deref().unwrap_or("tangent_ogive") {
            "tangent_ogive" => NoseShape::TangentOgive,
            "cone" => NoseShape::Cone,
            other => {
                return Err(self.out_of_range(
                    &kb("nose_shape"),
                    format!("\"{other}\""),
                    "\"tangent_ogive\" or \"cone\"",
                ));
            }
        };
        let nose_panels_key = kb("nose_panels");
        let (sections, deck_body) = match &b.deck {
            None => (self.body_table(b, length)?, None),
            Some(file) => {
                for (key, given) in [
                    ("stations_m", b.stations_m.is_some()),
                    ("bending_stiffness_n_m2", b.bending_stiffness_n_m2.is_some()),
                    ("mass_per_length_kg_m", b.mass_per_length_kg_m.is_some()),
                    ("elements", b.elements.is_some()),
                ] {
                    if given {
                        return Err(ModelError::Inconsistent {
                            file: self.file.clone(),
                            message: format!(
                                "{} and {} are both given: the deck's CBAR / CBEAM are the body beam (give the deck or the station table)",
                                kb("deck"),
                                kb(key)
                            ),
                        });
                    }
                }
                if !m.masses.is_empty() {
                    return Err(ModelError::Inconsistent {
                        file: self.file.clone(),
                        message: format!(
                            "{} and [[{}]] are both given: a deck body's lumped masses are its CONM2s (give them in the deck)",
                            kb("deck"),
                            k("masses")
                        ),
                    });
                }
                let (path, bulk, body) = self.body_deck(b, file, length)?;
                (
                    BodySections::Elements(body.elements.clone()),
                    Some((path, bulk, body)),
                )
            }
        };
        let nose_panels = self.count(
            &nose_panels_key,
            b.nose_panels.unwrap_or(8),
            (1, MAX_PANELS_PER_SIDE),
            PANELS_REASON,
        )?;
        let on_body = |key: &str, x: f64| -> Result<f64, ModelError> {
            self.bounded(
                key,
                x,
                (0.0, length),
                "a station on the body, from the nose tip (0) to the base",
            )
        };
        let mut masses = Vec::with_capacity(m.masses.len());
        if m.masses.len() > MAX_BODY_STATIONS {
            return Err(self.out_of_range(
                &k("masses"),
                format!("{} masses", m.masses.len()),
                &format!("at most {MAX_BODY_STATIONS}"),
            ));
        }
        for (i, lm) in m.masses.into_iter().enumerate() {
            let km = |s: &str| format!("structure.missile.masses[{i}].{s}");
            masses.push(LumpedMass {
                station_m: on_body(&km("station_m"), lm.station_m)?,
                mass_kg: self.positive(&km("mass_kg"), lm.mass_kg)?,
                pitch_inertia_kg_m2: self
                    .non_negative(&km("pitch_inertia_kg_m2"), lm.pitch_inertia_kg_m2)?,
                name: lm.name,
            });
        }
        let fin = |table: &str, f: RawBodyFin, movable: bool| -> Result<BodyFinSpec, ModelError> {
            let kf = |s: &str| format!("{table}.{s}");
            if !movable {
                for (key, given) in [
                    ("hinge_chord_fraction", f.hinge_chord_fraction.is_some()),
                    (
                        "pitch_stiffness_nm_per_rad",
                        f.pitch_stiffness_nm_per_rad.is_some(),
                    ),
                    (
                        "fictitious_pitch_inertia_kg_m2",
                        f.fictitious_pitch_inertia_kg_m2.is_some(),
                    ),
                    (
                        "actuator_backup_station_m",
                        f.actuator_backup_station_m.is_some(),
                    ),
                ] {
                    if given {
                        return Err(ModelError::Inconsistent {
                            file: self.file.clone(),
                            message: format!(
                                "{}: the fixed fin is attached rigidly and has no hinge or actuator; these keys belong to structure.missile.movable_fin",
                                kf(key)
                            ),
                        });
                    }
                }
            }
            let hinge = match (movable, f.hinge_chord_fraction) {
                (true, None) => {
                    return Err(ModelError::Missing {
                        file: self.file.clone(),
                        key: kf("hinge_chord_fraction"),
                        why: "the movable fin pitches about its hinge line (a fraction of the root chord from its leading edge)".into(),
                    });
                }
                (_, h) => h.unwrap_or(0.5),
            };
            let station = on_body(
                &kf("root_leading_edge_station_m"),
                f.root_leading_edge_station_m,
            )?;
            let raw = RawFin {
                root_chord_m: f.root_chord_m,
                tip_chord_m: f.tip_chord_m,
                span_m: f.span_m,
                sweep_le_deg: f.sweep_le_deg,
                thickness_root_m: f.thickness_root_m,
                thickness_tip_m: f.thickness_tip_m,
                trailing_edge_thickness_ratio: f.trailing_edge_thickness_ratio,
                material: f.material,
                rear_modulus_ratio: f.rear_modulus_ratio,
                zone_split_chord_fraction: f.zone_split_chord_fraction,
                hinge_chord_fraction: hinge,
                mesh_span: f.mesh_span,
                mesh_chord: f.mesh_chord,
                modes: 1,
                damping_ratio,
                pitch_stiffness_nm_per_rad: f.pitch_stiffness_nm_per_rad.unwrap_or(0.0),
                fictitious_pitch_inertia_kg_m2: f.fictitious_pitch_inertia_kg_m2.unwrap_or(0.0),
            };
            let mut spec = self.fin_at(table, raw)?;
            spec.modes = modes;
            if station + spec.planform.root_chord_m > length {
                return Err(self.out_of_range(
                    &kf("root_leading_edge_station_m"),
                    station,
                    &format!(
                        "a station with the root chord ({}) on the body: at most {}",
                        num(spec.planform.root_chord_m),
                        num(length - spec.planform.root_chord_m)
                    ),
                ));
            }
            Ok(BodyFinSpec {
                fin: spec,
                root_leading_edge_station_m: station,
            })
        };
        let backup = m.movable_fin.actuator_backup_station_m;
        let movable_fin = fin("structure.missile.movable_fin", m.movable_fin, true)?;
        let fixed_fin = m
            .fixed_fin
            .map(|f| fin("structure.missile.fixed_fin", f, false))
            .transpose()?;
        let elements_of = |f: &BodyFinSpec| f.fin.mesh_span * f.fin.mesh_chord;
        let fin_elements = elements_of(&movable_fin) + fixed_fin.as_ref().map_or(0, elements_of);
        if fin_elements > MAX_MESH_ELEMENTS {
            return Err(ModelError::Inconsistent {
                file: self.file.clone(),
                message: format!(
                    "structure.missile.movable_fin and fixed_fin meshes: {fin_elements} plate elements in all; the limit is {MAX_MESH_ELEMENTS} because {MESH_REASON}"
                ),
            });
        }
        let hinge_station = movable_fin.root_leading_edge_station_m
            + movable_fin.fin.hinge_chord_fraction * movable_fin.fin.planform.root_chord_m;
        let actuator_backup_station_m = match backup {
            Some(x) => on_body("structure.missile.movable_fin.actuator_backup_station_m", x)?,
            None => hinge_station,
        };
        let mut warning = None;
        if let Some((path, bulk_deck, body)) = deck_body {
            masses = body.masses;
            let mut notes = body.notes;
            // Attachments inside a deck element split it (the same prismatic beam).
            let nodes = &body.elements.nodes_m;
            let mut attachments = vec![
                ("the movable fin's hinge", hinge_station),
                ("the actuator backup", actuator_backup_station_m),
            ];
            if let Some(f) = &fixed_fin {
                attachments.push((
                    "the fixed fin's attachment (its root mid-chord)",
                    f.root_leading_edge_station_m + 0.5 * f.fin.planform.root_chord_m,
                ));
            }
            for (what, x) in attachments {
                let i = nodes.partition_point(|&v| v < x);
                let on_node = [i.checked_sub(1), Some(i)]
                    .into_iter()
                    .flatten()
                    .filter_map(|j| nodes.get(j))
                    .any(|&v| (v - x).abs() <= BODY_SAME_NODE * length);
                if !on_node && (1..nodes.len()).contains(&i) {
                    notes.push(format!(
                        "{what} at station {} m lies between GRID {} and GRID {}: their element is split there",
                        num(x),
                        body.grid_ids[i - 1],
                        body.grid_ids[i]
                    ));
                }
            }
            warning = super::nastran::deck_warning(&path, &bulk_deck, &notes);
        }
        Ok(MissileSpec {
            body: BodyBeam {
                length_m: length,
                diameter_m: diameter,
                nose_length_m: nose_length,
                nose,
                sections,
                masses,
            },
            nose_panels,
            movable_fin,
            fixed_fin,
            actuator_backup_station_m,
            modes,
            damping_ratio,
            warning,
        })
    }

    fn flight(&self, f: RawFlight) -> Result<FlightSpec, ModelError> {
        let h = self.within(
            "flight.altitude_m",
            f.altitude_m,
            MIN_ALTITUDE_M,
            MAX_ALTITUDE_M,
        )?;
        let atmosphere = atmosphere::isa(h).map_err(|e| {
            self.out_of_range(
                "flight.altitude_m",
                e.altitude_m,
                "-5000 to 86000 (geometric, m)",
            )
        })?;
        let velocity_m_s = f
            .velocity_m_s
            .map(|v| {
                let limit = MAX_MACH * atmosphere.speed_of_sound_m_s;
                self.bounded(
                    "flight.velocity_m_s",
                    v,
                    (f64::MIN_POSITIVE, limit.floor()),
                    &format!("at most Mach {MAX_MACH} at the flight altitude: {MACH_REASON}"),
                )
            })
            .transpose()?;
        Ok(FlightSpec {
            altitude_m: h,
            atmosphere,
            velocity_m_s,
        })
    }

    fn actuator(&self, a: RawActuator, ambient_pa: f64) -> Result<ActuatorSpec, ModelError> {
        let k = |s: &str| format!("actuator.{s}");
        let gas = match a.gas.as_str() {
            "nitrogen" => Gas::Nitrogen,
            "air" => Gas::Air,
            other => {
                return Err(self.out_of_range(
                    &k("gas"),
                    format!("\"{other}\""),
                    "\"nitrogen\" or \"air\"",
                ));
            }
        };
        let p_atm = self.positive(
            &k("atmospheric_pressure_pa"),
            a.atmospheric_pressure_pa.unwrap_or(ambient_pa),
        )?;
        let p_s = self.bounded(
            &k("supply_pressure_pa"),
            a.supply_pressure_pa,
            (f64::MIN_POSITIVE, MAX_SUPPLY_PRESSURE_PA),
            SUPPLY_PRESSURE_REASON,
        )?;
        if p_s <= p_atm {
            return Err(self.out_of_range(
                &k("supply_pressure_pa"),
                p_s,
                &format!(
                    "a pressure above the atmospheric (vent) pressure {} Pa",
                    num(p_atm)
                ),
            ));
        }
        let dc = self.within(&k("duty_cycle_percent"), a.duty_cycle_percent, 0.0, 100.0)?;
        Ok(ActuatorSpec {
            gas,
            supply_pressure_pa: p_s,
            atmospheric_pressure_pa: p_atm,
            gas_temperature_k: self.bounded(
                &k("gas_temperature_k"),
                a.gas_temperature_k,
                GAS_TEMPERATURE_K,
                GAS_TEMPERATURE_REASON,
            )?,
            piston_area_m2: self.bounded(
                &k("piston_area_m2"),
                a.piston_area_m2,
                ACTUATOR_AREA_M2,
                ACTUATOR_SIZE_REASON,
            )?,
            arm_m: self.bounded(&k("arm_m"), a.arm_m, ACTUATOR_ARM_M, ACTUATOR_SIZE_REASON)?,
            cylinder_volume_m3: self.bounded(
                &k("cylinder_volume_m3"),
                a.cylinder_volume_m3,
                ACTUATOR_VOLUME_M3,
                ACTUATOR_SIZE_REASON,
            )?,
            fill_orifice_area_m2: self.bounded(
                &k("fill_orifice_area_m2"),
                a.fill_orifice_area_m2,
                ACTUATOR_AREA_M2,
                ACTUATOR_SIZE_REASON,
            )?,
            vent_orifice_area_m2: self.bounded(
                &k("vent_orifice_area_m2"),
                a.vent_orifice_area_m2,
                ACTUATOR_AREA_M2,
                ACTUATOR_SIZE_REASON,
            )?,
            discharge_coefficient: self.within(
                &k("discharge_coefficient"),
                a.discharge_coefficient,
                0.01,
                1.0,
            )?,
            pwm_frequency_hz: self.bounded(
                &k("pwm_frequency_hz"),
                a.pwm_frequency_hz,
                PWM_FREQUENCY_HZ,
                PWM_REASON,
            )?,
            duty_cycle: dc / 100.0,
            friction_static: self.within(&k("friction_static"), a.friction_static, 0.0, 1.0)?,
            friction_dynamic: self.within(&k("friction_dynamic"), a.friction_dynamic, 0.0, 1.0)?,
            oring_assembly_pressure_pa: match a.oring_assembly_pressure_pa {
                Some(p) => self.bounded(
                    &k("oring_assembly_pressure_pa"),
                    p,
                    (0.0, MAX_SUPPLY_PRESSURE_PA),
                    SUPPLY_PRESSURE_REASON,
                )?,
                None => p_s,
            },
            options: self.actuator_options(&a, gas, a.pwm_frequency_hz)?,
        })
    }

    /// The `[actuator]` options beyond the paper, each checked with its key; absent keys keep
    /// the paper's defaults ([`PneumaticOptions::default`]).
    fn actuator_options(
        &self,
        a: &RawActuator,
        gas: Gas,
        pwm_frequency_hz: f64,
    ) -> Result<PneumaticOptions, ModelError> {
        let k = |s: &str| format!("actuator.{s}");
        let d = PneumaticOptions::default();
        let kc = gas.specific_heat_ratio();
        let n = match a.polytropic_exponent {
            Some(n) if !(n.is_finite() && (1.0..=kc).contains(&n)) => {
                return Err(self.out_of_range(
                    &k("polytropic_exponent"),
                    n,
                    &format!("1 (isothermal, the paper) to the gas's k = {kc} (adiabatic)"),
                ));
            }
            Some(n) => n,
            None => d.polytropic_exponent,
        };
        let laminar_band = match a.laminar_band {
            Some(e) => self.within(&k("laminar_band"), e, 1e-6, 0.1)?,
            None => d.laminar_band,
        };
        let period = 1.0 / pwm_frequency_hz;
        let delay = |key: &str, v: Option<f64>, default: f64| -> Result<f64, ModelError> {
            match v {
                Some(t) if !(t.is_finite() && t >= 0.0 && t < period) => Err(self.out_of_range(
                    &k(key),
                    t,
                    &format!(
                        "a delay ≥ 0 s shorter than the PWM period {} s",
                        num(period)
                    ),
                )),
                Some(t) => Ok(t),
                None => Ok(default),
            }
        };
        Ok(PneumaticOptions {
            polytropic_exponent: n,
            laminar_band,
            dead_volume_m3: match a.dead_volume_m3 {
                Some(v) => self.bounded(
                    &k("dead_volume_m3"),
                    v,
                    (0.0, ACTUATOR_VOLUME_M3.1),
                    ACTUATOR_SIZE_REASON,
                )?,
                None => d.dead_volume_m3,
            },
            valve_opening_delay_s: delay(
                "valve_opening_delay_s",
                a.valve_opening_delay_s,
                d.valve_opening_delay_s,
            )?,
            valve_closing_delay_s: delay(
                "valve_closing_delay_s",
                a.valve_closing_delay_s,
                d.valve_closing_delay_s,
            )?,
            supply_bottle_volume_m3: match a.supply_bottle_volume_m3 {
                Some(v) => Some(self.bounded(
                    &k("supply_bottle_volume_m3"),
                    v,
                    ACTUATOR_VOLUME_M3,
                    ACTUATOR_SIZE_REASON,
                )?),
                None => None,
            },
            leak_effective_area_m2: match a.leak_effective_area_m2 {
                Some(v) => self.bounded(
                    &k("leak_effective_area_m2"),
                    v,
                    (0.0, ACTUATOR_AREA_M2.1),
                    ACTUATOR_SIZE_REASON,
                )?,
                None => d.leak_effective_area_m2,
            },
            supply_backflow: a.supply_backflow.unwrap_or(d.supply_backflow),
            friction_law: match a.friction_law.as_deref() {
                None => d.friction_law,
                Some(word) => FrictionLaw::from_name(word).ok_or_else(|| {
                    self.out_of_range(
                        &k("friction_law"),
                        format!("\"{word}\""),
                        "\"stick\" (set-valued Coulomb, the default), \"regularized\" or \"sign\"",
                    )
                })?,
            },
            friction_velocity_scale_rad_s: match a.friction_velocity_scale_rad_s {
                Some(w) if !(w.is_finite() && (1e-9..=10.0).contains(&w)) => {
                    return Err(self.out_of_range(
                        &k("friction_velocity_scale_rad_s"),
                        w,
                        "1e-9 to 10 rad/s (the regularized law's velocity scale ω_ε)",
                    ));
                }
                Some(w) => w,
                None => d.friction_velocity_scale_rad_s,
            },
            ..d
        })
    }

    fn analysis(
        &self,
        a: RawAnalysis,
        flight: &FlightSpec,
        aero: &AeroSpec,
    ) -> Result<AnalysisSpec, ModelError> {
        let k = |s: &str| format!("analysis.{s}");
        let sound = flight.atmosphere.speed_of_sound_m_s;
        let piston = matches!(aero.theory, AeroTheory::Piston(_));
        // Piston theory is supersonic: its default sweep starts just above Mach 1.2; the
        // incompressible theory's default sweep is 0.1 to 0.9 times the speed of sound.
        let (vmin_default, vmax_default) = if piston {
            ((1.2 * sound).ceil(), (4.0 * sound).ceil())
        } else {
            (0.1 * sound, 0.9 * sound)
        };
        let vmin = self.positive(
            &k("velocity_min_m_s"),
            a.velocity_min_m_s.unwrap_or(vmin_default),
        )?;
        let vmax = self.positive(
            &k("velocity_max_m_s"),
            a.velocity_max_m_s.unwrap_or(vmax_default),
        )?;
        if vmax <= vmin {
            return Err(self.out_of_range(
                &k("velocity_max_m_s"),
                vmax,
                &format!("a velocity above velocity_min_m_s = {}", num(vmin)),
            ));
        }
        let v_limit = MAX_MACH * sound;
        if vmax > v_limit {
            return Err(self.out_of_range(
                &k("velocity_max_m_s"),
                vmax,
                &format!(
                    "at most Mach {MAX_MACH} ({} m/s at the flight altitude): {MACH_REASON}",
                    num(v_limit.floor())
                ),
            ));
        }
        if piston && vmin <= sound {
            return Err(self.out_of_range(
                &k("velocity_min_m_s"),
                vmin,
                &format!("a supersonic velocity (> {sound:.1} m/s, the speed of sound at the flight altitude): piston theory needs M > 1"),
            ));
        }
        let pitch_limit_deg = a
            .pitch_limit_deg
            .unwrap_or(crate::model::DEFAULT_PITCH_LIMIT_DEG);
        if !(pitch_limit_deg.is_finite() && pitch_limit_deg > 0.0 && pitch_limit_deg <= 90.0) {
            return Err(self.out_of_range(
                &k("pitch_limit_deg"),
                pitch_limit_deg,
                "an angle > 0 and ≤ 90",
            ));
        }
        let time_step_s = self.positive(&k("time_step_s"), a.time_step_s.unwrap_or(1e-4))?;
        let duration_s = self.positive(&k("duration_s"), a.duration_s.unwrap_or(0.5))?;
        time_steps(
            duration_s,
            time_step_s,
            ("analysis.duration_s", "analysis.time_step_s"),
        )
        .map_err(|message| ModelError::Inconsistent {
            file: self.file.clone(),
            message,
        })?;
        let friction_duration_s = match a.friction_duration_s {
            Some(d) => self.positive(&k("friction_duration_s"), d)?,
            None => duration_s,
        };
        time_steps(
            friction_duration_s,
            time_step_s,
            ("analysis.friction_duration_s", "analysis.time_step_s"),
        )
        .map_err(|message| ModelError::Inconsistent {
            file: self.file.clone(),
            message,
        })?;
        Ok(AnalysisSpec {
            velocity_min_m_s: vmin,
            velocity_max_m_s: vmax,
            velocity_points: self.count(
                &k("velocity_points"),
                a.velocity_points.unwrap_or(121),
                (3, MAX_VELOCITY_POINTS),
                VELOCITY_POINTS_REASON,
            )?,
            time_step_s,
            duration_s,
            friction_duration_s,
            pitch_limit_deg,
            moment_hold: match a.moment_hold.as_deref() {
                None => MomentHold::Auto,
                Some(word) => MomentHold::from_name(word).ok_or_else(|| {
                    self.out_of_range(
                        &k("moment_hold"),
                        format!("\"{word}\""),
                        "\"auto\" (the zero-order hold within the highest mode's step limit, the \
                         first-order hold beyond it; the default), \"zero_order\" or \"first_order\"",
                    )
                })?,
            },
        })
    }
}

/// The first row (0-based) at which the Cholesky factorization of the symmetric `m` meets a
/// pivot that is not positive, relative to the diagonal (`None`: positive definite).
fn first_non_positive_pivot(m: &Mat<f64>) -> Option<usize> {
    let n = m.nrows();
    let mut l = Mat::<f64>::zeros(n, n);
    for j in 0..n {
        let d = m[(j, j)] - (0..j).map(|p| l[(j, p)] * l[(j, p)]).sum::<f64>();
        let positive = d.is_finite() && d > 1e-14 * m[(j, j)].abs();
        if !positive {
            return Some(j);
        }
        let ljj = d.sqrt();
        l[(j, j)] = ljj;
        for i in j + 1..n {
            let v = m[(i, j)] - (0..j).map(|p| l[(i, p)] * l[(j, p)]).sum::<f64>();
            l[(i, j)] = v / ljj;
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    const EXAMPLE: &str = include_str!("../../examples/clamped_fin.toml");

    fn with(from: &str, to: &str) -> Result<Model, ModelError> {
        assert!(EXAMPLE.contains(from), "the example holds `{from}`");
        parse(&EXAMPLE.replacen(from, to, 1), Path::new("fin.toml"))
    }

    fn message(from: &str, to: &str) -> String {
        with(from, to)
            .expect_err("the edit must be rejected")
            .to_string()
    }

    #[test]
    fn the_shipped_example_is_valid() {
        let m = parse(EXAMPLE, Path::new("fin.toml")).unwrap();
        assert_eq!(m.actuator.unwrap().duty_cycle, 0.4);
        assert!(matches!(m.structure, StructureSpec::Fin(_)));
    }

    #[test]
    fn unknown_key_is_named_with_the_file() {
        let e = message("span_m = ", "spam_m = ");
        assert!(e.starts_with("fin.toml:") && e.contains("spam_m"), "{e}");
    }

    #[test]
    fn actuator_options_are_read_and_checked_with_their_keys() {
        // The example's own laminar band, the paper's defaults for the rest.
        let a = parse(EXAMPLE, Path::new("fin.toml"))
            .unwrap()
            .actuator
            .unwrap();
        assert_eq!(a.options.laminar_band, 0.1);
        assert_eq!(a.options.polytropic_exponent, 1.0);
        assert_eq!(a.options.supply_bottle_volume_m3, None);
        let extra = "laminar_band = 0.05\npolytropic_exponent = 1.4\ndead_volume_m3 = 2e-7\n\
                     valve_opening_delay_s = 0.002\nsupply_bottle_volume_m3 = 5e-5\n\
                     leak_effective_area_m2 = 1e-10\nsupply_backflow = false";
        let o = with("laminar_band = 0.1", extra)
            .unwrap()
            .actuator
            .unwrap()
            .options;
        assert_eq!(o.polytropic_exponent, 1.4);
        assert_eq!(o.dead_volume_m3, 2e-7);
        assert_eq!(o.valve_opening_delay_s, 0.002);
        assert_eq!(o.valve_closing_delay_s, 0.0);
        assert_eq!(o.supply_bottle_volume_m3, Some(5e-5));
        assert_eq!(o.leak_effective_area_m2, 1e-10);
        assert!(!o.supply_backflow);
        let e = message("laminar_band = 0.1", "laminar_band = 0.5");
        assert!(e.contains("actuator.laminar_band"), "{e}");
        let e = message("laminar_band = 0.1", "polytropic_exponent = 1.6");
        assert!(
            e.contains("actuator.polytropic_exponent") && e.contains("1.4"),
            "{e}"
        );
        let e = message("laminar_band = 0.1", "valve_opening_delay_s = 0.05");
        assert!(
            e.contains("valve_opening_delay_s") && e.contains("PWM period"),
            "{e}"
        );
        let e = message("laminar_band = 0.1", "supply_bottle_volume_m3 = 0.0");
        assert!(e.contains("supply_bottle_volume_m3"), "{e}");
    }

    #[test]
    fn missing_value_is_named() {
        let e = message("root_chord_m = 0.10\n", "");
        assert!(e.contains("root_chord_m"), "{e}");
    }

    #[test]
    fn negative_thickness_names_the_key_and_the_allowed_range() {
        let e = message("thickness_root_m = 0.002", "thickness_root_m = -0.002");
        assert!(
            e.contains("structure.fin.thickness_root_m") && e.contains("> 0"),
            "{e}"
        );
    }

    #[test]
    fn wedge_section_ratio_is_read_and_checked() {
        let wedge = |r: &str| {
            with(
                "thickness_tip_m = 0.00227387",
                &format!("thickness_tip_m = 0.00227387\ntrailing_edge_thickness_ratio = {r}"),
            )
        };
        let Ok(Model {
            structure: StructureSpec::Fin(f),
            ..
        }) = wedge("1.9")
        else {
            panic!("a fin");
        };
        assert_eq!(f.trailing_edge_thickness_ratio, 1.9);
        for bad in ["2.0", "0.0", "nan"] {
            let e = wedge(bad).expect_err("out of range").to_string();
            assert!(
                e.contains("structure.fin.trailing_edge_thickness_ratio")
                    && e.contains("0.01 to 1.99"),
                "{e}"
            );
        }
    }

    #[test]
    fn duty_cycle_outside_0_to_100_percent_is_rejected() {
        let e = message("duty_cycle_percent = 40.0", "duty_cycle_percent = 120.0");
        assert!(
            e.contains("actuator.duty_cycle_percent") && e.contains("0 to 100"),
            "{e}"
        );
        assert!(with("duty_cycle_percent = 40.0", "duty_cycle_percent = -1.0").is_err());
    }

    #[test]
    fn altitude_outside_the_atmosphere_table_is_rejected() {
        let e = message("altitude_m = 8000.0", "altitude_m = 120000.0");
        assert!(
            e.contains("flight.altitude_m") && e.contains("86000"),
            "{e}"
        );
    }

    #[test]
    fn mesh_too_coarse_for_the_requested_modes_is_rejected() {
        let e = message(
            "mesh_span = 12\nmesh_chord = 8",
            "mesh_span = 3\nmesh_chord = 2",
        );
        assert!(e.contains("too coarse") && e.contains("5 modes"), "{e}");
    }

    #[test]
    fn supply_below_atmospheric_is_rejected() {
        let e = message(
            "supply_pressure_pa = 5.8767e6",
            "supply_pressure_pa = 2.0e4",
        );
        assert!(
            e.contains("actuator.supply_pressure_pa") && e.contains("atmospheric"),
            "{e}"
        );
    }

    #[test]
    fn subsonic_sweep_start_is_rejected_for_piston_theory() {
        let e = message("velocity_min_m_s = 380.0", "velocity_min_m_s = 200.0");
        assert!(
            e.contains("analysis.velocity_min_m_s") && e.contains("M > 1"),
            "{e}"
        );
    }

    #[test]
    fn wrong_enumeration_value_lists_the_allowed_ones() {
        let e = message("theory = \"first_order\"", "theory = \"third_order\"");
        assert!(e.contains("\"first_order\" or \"mach_corrected\""), "{e}");
    }

    #[test]
    fn a_type_error_is_a_syntax_error_with_the_key() {
        let e = message("modes = 5", "modes = \"five\"");
        assert!(e.contains("modes"), "{e}");
    }

    // ---- [structure.modal] with theory = "tabulated" (examples/modal_section.toml) ----

    const MODAL: &str = include_str!("../../examples/modal_section.toml");

    /// The modal example (its table resolved next to it), with one text substitution.
    fn modal_with(from: &str, to: &str) -> Result<Model, ModelError> {
        assert!(MODAL.contains(from), "the modal example holds `{from}`");
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/modal_section.toml");
        parse(&MODAL.replacen(from, to, 1), &path)
    }

    fn modal_message(from: &str, to: &str) -> String {
        modal_with(from, to)
            .expect_err("the edit must be rejected")
            .to_string()
    }

    const MASS: &str = "mass = [[7.69689669758107e1, 7.696896697581071e0], [7.696896697581071e0, 1.8472552074194567e1]]";
    const STIFFNESS: &str = "stiffness = [[1.2315034716129712e5, 0e0], [0e0, 1.847255207419457e5]]";

    #[test]
    fn rfa_lags_take_a_list_a_count_to_search_or_auto() {
        const B: &str = "reference_semichord_m = 1e0\n";
        let with = |v: &str| modal_with(B, &format!("{B}rfa_lags = {v}\n"));
        let m = with("[0.1, 0.5]").unwrap();
        assert_eq!(
            (m.aero.rfa_lags.clone(), m.aero.rfa_lag_search),
            (vec![0.1, 0.5], None)
        );
        let m = with("\"auto\"").unwrap();
        assert_eq!(m.aero.rfa_lag_search, Some(4));
        assert_eq!(m.aero.rfa_lags, crate::aero::rational::ROGER_LAGS.to_vec());
        assert_eq!(with("7").unwrap().aero.rfa_lag_search, Some(7));
        assert_eq!(modal_with("", "").unwrap().aero.rfa_lag_search, None);
        for bad in ["0", "13", "-2", "\"best\""] {
            let e = with(bad).unwrap_err().to_string();
            assert!(
                e.contains("aerodynamics.rfa_lags")
                    && e.contains("1 to 12")
                    && e.contains("\"auto\""),
                "{bad}: {e}"
            );
        }
    }

    #[test]
    fn rfa_method_and_weighting_are_read() {
        use crate::aero::rational::rfa_weights::RfaWeighting;
        use crate::aero::rational::{RfaMethod, RfaSpec};
        const B: &str = "reference_semichord_m = 1e0\n";
        let with = |v: &str| modal_with(B, &format!("{B}{v}\n")).unwrap().aero.rfa;
        assert_eq!(modal_with("", "").unwrap().aero.rfa, RfaSpec::default());
        assert_eq!(RfaSpec::default().method, RfaMethod::Roger);
        assert_eq!(
            with("rfa = \"minimum_state\""),
            RfaSpec {
                method: RfaMethod::MinimumState,
                weighting: RfaWeighting::Physical,
                reference_velocity_m_s: None
            }
        );
        assert_eq!(
            with("rfa = \"minimum_state\"\nrfa_reference_velocity_m_s = 120.0"),
            RfaSpec {
                method: RfaMethod::MinimumState,
                weighting: RfaWeighting::Physical,
                reference_velocity_m_s: Some(120.0)
            }
        );
        assert_eq!(
            with("rfa = \"minimum_state\"\nrfa_weighting = \"none\"").weighting,
            RfaWeighting::None
        );
    }

    #[test]
    fn modal_hinge_pitch_is_checked_for_length_and_finiteness() {
        const G: &str = "structural_damping_g = 0.0\n";
        let ok = modal_with(G, "structural_damping_g = 0.0\nhinge_pitch = [0.0, 1.0]\n").unwrap();
        let StructureSpec::Modal(s) = &ok.structure else {
            panic!("a modal structure")
        };
        assert_eq!(s.hinge_pitch.as_deref(), Some(&[0.0, 1.0][..]));
        assert_eq!(s.modal_model().relative_pitch, vec![0.0, 1.0]);
        let e = modal_message(G, "structural_damping_g = 0.0\nhinge_pitch = [1.0]\n");
        assert!(
            e.contains("modal_section.toml")
                && e.contains("structure.modal.hinge_pitch has 1 entries, expected 2"),
            "{e}"
        );
        let e = modal_message(G, "structural_damping_g = 0.0\nhinge_pitch = [0.0, nan]\n");
        assert!(
            e.contains("structure.modal.hinge_pitch[1]") && e.contains("finite"),
            "{e}"
        );
        let e = modal_message(G, "structural_damping_g = 0.0\nhinge_pitch = [0.0, 0.0]\n");
        assert!(
            e.contains("structure.modal.hinge_pitch") && e.contains("non-zero"),
            "{e}"
        );
        // Without the key the model is valid and has no hinge.
        let StructureSpec::Modal(s) = modal_with("", "").unwrap().structure else {
            panic!("a modal structure")
        };
        assert!(s.hinge_pitch.is_none());
    }

    #[test]
    fn the_shipped_modal_example_is_valid_and_reads_its_table() {
        let m = modal_with("", "").unwrap();
        let StructureSpec::Modal(s) = &m.structure else {
            panic!("a modal structure")
        };
        assert_eq!(s.mode_names, ["heave", "pitch"]);
        assert_eq!(m.aero.theory, AeroTheory::Tabulated);
        let q = m.q_table.as_ref().unwrap();
        assert!(q.path.ends_with("examples/modal_section.qtab"));
        assert_eq!(q.tables.n_modes(), 2);
        assert_eq!(s.damping, Mat::<f64>::zeros(2, 2));
        // Damping is optional.
        assert!(modal_with("damping = [[0.0, 0.0], [0.0, 0.0]]\n", "").is_ok());
    }

    #[test]
    fn non_square_and_mismatched_matrices_name_the_key_and_the_size() {
        let e = modal_message(MASS, "mass = [[1.0, 0.0], [0.0, 1.0, 0.0]]");
        assert!(
            e.contains("structure.modal.mass[1]") && e.contains("3 entries, expected 2"),
            "{e}"
        );
        let e = modal_message(STIFFNESS, "stiffness = [[1.0, 0.0]]");
        assert!(
            e.contains("structure.modal.stiffness") && e.contains("1 rows, expected 2"),
            "{e}"
        );
        let e = modal_message(
            "damping = [[0.0, 0.0], [0.0, 0.0]]",
            "damping = [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]",
        );
        assert!(e.contains("structure.modal.damping"), "{e}");
    }

    #[test]
    fn asymmetric_or_indefinite_mass_is_rejected() {
        let e = modal_message(MASS, "mass = [[2.0, 0.5], [0.4, 1.0]]");
        assert!(
            e.contains("structure.modal.mass is not symmetric") && e.contains("mass[1][0] = 0.4"),
            "{e}"
        );
        let e = modal_message(MASS, "mass = [[1.0, 2.0], [2.0, 1.0]]");
        assert!(
            e.contains("not positive definite") && e.contains("row 1"),
            "{e}"
        );
        let e = modal_message(MASS, "mass = [[0.0, 0.0], [0.0, 1.0]]");
        assert!(
            e.contains("not positive definite") && e.contains("row 0"),
            "{e}"
        );
    }

    #[test]
    fn non_finite_entries_are_named_by_index() {
        let e = modal_message(STIFFNESS, "stiffness = [[1.0, 0.0], [0.0, nan]]");
        assert!(
            e.contains("structure.modal.stiffness[1][1]") && e.contains("finite"),
            "{e}"
        );
        let e = modal_message(MASS, "mass = [[inf, 0.0], [0.0, 1.0]]");
        assert!(e.contains("structure.modal.mass[0][0]"), "{e}");
    }

    #[test]
    fn mode_names_must_be_present_and_distinct() {
        let e = modal_message(
            "mode_names = [\"heave\", \"pitch\"]",
            "mode_names = [\"heave\", \"heave\"]",
        );
        assert!(e.contains("structure.modal.mode_names[1]"), "{e}");
    }

    #[test]
    fn table_with_another_number_of_modes_is_rejected() {
        let e = modal_message(
            &format!(
                "mode_names = [\"heave\", \"pitch\"]\n# rows [[kg, kg m], [kg m, kg m^2]]\n{MASS}\n# rows [[N/m, N], [N, N m/rad]]\n{STIFFNESS}\ndamping = [[0.0, 0.0], [0.0, 0.0]]"
            ),
            "mode_names = [\"a\", \"b\", \"c\"]\nmass = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]\nstiffness = [[1.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 3.0]]",
        );
        assert!(
            e.contains("aerodynamics.q_table")
                && e.contains("has 2 modes")
                && e.contains("mode_names has 3"),
            "{e}"
        );
    }

    #[test]
    fn missing_or_unreadable_table_names_the_key_and_the_file() {
        let e = modal_message("\"modal_section.qtab\"", "\"no_such_table.qtab\"");
        assert!(
            e.contains("aerodynamics.q_table")
                && e.contains("no_such_table.qtab")
                && e.contains("cannot read"),
            "{e}"
        );
        let e = modal_message("q_table = \"modal_section.qtab\"\n", "");
        assert!(
            e.contains("aerodynamics.q_table") && e.contains("missing"),
            "{e}"
        );
        // A file that is not a table: the reader's line-numbered error comes through.
        let e = modal_message("\"modal_section.qtab\"", "\"modal_section.toml\"");
        assert!(
            e.contains("aerodynamics.q_table")
                && e.contains("line")
                && e.contains("pneuflutter-q-table"),
            "{e}"
        );
    }

    #[test]
    fn semichord_must_agree_with_the_table() {
        let e = modal_message("reference_semichord_m = 1e0", "reference_semichord_m = 0.5");
        assert!(
            e.contains("aerodynamics.reference_semichord_m") && e.contains("semichord_m = 1"),
            "{e}"
        );
        let m = modal_with("reference_semichord_m = 1e0\n", "").unwrap();
        assert_eq!(m.aero.reference_semichord_m, 1.0);
    }

    #[test]
    fn theory_and_structure_must_match() {
        let e = modal_message("theory = \"tabulated\"", "theory = \"first_order\"");
        assert!(
            e.contains("aerodynamics.theory") && e.contains("[structure.modal]"),
            "{e}"
        );
        let e = message("theory = \"first_order\"", "theory = \"tabulated\"");
        assert!(
            e.contains("aerodynamics.theory") && e.contains("needs a [structure.modal]"),
            "{e}"
        );
        let e = message(
            "reference_semichord_m = 0.05",
            "reference_semichord_m = 0.05\nq_table = \"q.qtab\"",
        );
        assert!(
            e.contains("aerodynamics.q_table") && e.contains("only with"),
            "{e}"
        );
    }

    // ---- resource limits and physical bounds (docs/verification.md, "Input limits") ----

    #[test]
    fn sizes_are_bounded_with_the_key_the_limit_and_the_reason() {
        let e = message("modes = 5", "modes = 9223372036854775807");
        assert!(
            e.contains("structure.fin.modes")
                && e.contains("limit is 50")
                && e.contains("state space"),
            "{e}"
        );
        let e = message(
            "mesh_span = 12\nmesh_chord = 8",
            "mesh_span = 100\nmesh_chord = 100",
        );
        assert!(
            e.contains("10000 elements") && e.contains("limit is 1024") && e.contains("dense"),
            "{e}"
        );
        let e = message("mesh_span = 12", "mesh_span = 600");
        assert!(
            e.contains("structure.fin.mesh_span") && e.contains("2 to 512"),
            "{e}"
        );
        let e = message(
            "panels_span = 6\npanels_chord = 4",
            "panels_span = 500\npanels_chord = 500",
        );
        assert!(
            e.contains("aerodynamics.panels_span") && e.contains("limit is 200"),
            "{e}"
        );
        let e = message(
            "panels_span = 6\npanels_chord = 4",
            "panels_span = 200\npanels_chord = 200",
        );
        assert!(
            e.contains("40000 panels") && e.contains("limit is 10000"),
            "{e}"
        );
        let e = message("velocity_points = 125", "velocity_points = 10000000");
        assert!(
            e.contains("analysis.velocity_points") && e.contains("limit is 5000"),
            "{e}"
        );
        let e = message("duration_s = 2.0", "duration_s = 1e6");
        assert!(
            e.contains("analysis.duration_s 1e6 with analysis.time_step_s 0.0001")
                && e.contains("limit is 1e6"),
            "{e}"
        );
        let e = message("friction_duration_s = 6.0", "friction_duration_s = 1e6");
        assert!(
            e.contains("analysis.friction_duration_s 1e6 with analysis.time_step_s 0.0001")
                && e.contains("limit is 1e6"),
            "{e}"
        );
        let e = message("friction_duration_s = 6.0", "friction_duration_s = -1");
        assert!(
            e.contains("analysis.friction_duration_s") && e.contains("> 0"),
            "{e}"
        );
    }

    #[test]
    fn the_moment_hold_is_one_of_three_words() {
        assert_eq!(
            parse(EXAMPLE, Path::new("fin.toml"))
                .unwrap()
                .analysis
                .moment_hold,
            MomentHold::Auto
        );
        for (word, hold) in [
            ("auto", MomentHold::Auto),
            ("zero_order", MomentHold::Zero),
            ("first_order", MomentHold::FirstOrder),
        ] {
            let m = with(
                "friction_duration_s = 6.0",
                &format!("friction_duration_s = 6.0\nmoment_hold = \"{word}\""),
            )
            .unwrap();
            assert_eq!(m.analysis.moment_hold, hold);
            assert_eq!(hold.name(), word);
        }
        let e = message(
            "friction_duration_s = 6.0",
            "friction_duration_s = 6.0\nmoment_hold = \"linear\"",
        );
        assert!(
            e.contains("analysis.moment_hold")
                && e.contains("\"linear\"")
                && e.contains("\"zero_order\" or \"first_order\""),
            "{e}"
        );
    }

    #[test]
    fn actuator_and_flight_values_are_bounded_where_the_method_has_limits() {
        let e = message("piston_area_m2 = 1.1e-4", "piston_area_m2 = 1e308");
        assert!(
            e.contains("actuator.piston_area_m2")
                && e.contains("= 1e308")
                && e.contains("1e-12 to 0.01"),
            "{e}"
        );
        let e = message("supply_pressure_pa = 5.8767e6", "supply_pressure_pa = 1e12");
        assert!(
            e.contains("actuator.supply_pressure_pa") && e.contains("ideal"),
            "{e}"
        );
        let e = message("gas_temperature_k = 293.15", "gas_temperature_k = 5.0");
        assert!(
            e.contains("actuator.gas_temperature_k") && e.contains("100 to 1000"),
            "{e}"
        );
        let e = message("velocity_m_s = 500.0", "velocity_m_s = 1e308");
        assert!(
            e.contains("flight.velocity_m_s") && e.contains("Mach 10"),
            "{e}"
        );
        let e = message("velocity_max_m_s = 1000.0", "velocity_max_m_s = 1e9");
        assert!(
            e.contains("analysis.velocity_max_m_s") && e.contains("Mach 10"),
            "{e}"
        );
        let e = message(
            "pitch_stiffness_nm_per_rad = 0.0",
            "pitch_stiffness_nm_per_rad = 1e308",
        );
        assert!(
            e.contains("pitch_stiffness_nm_per_rad") && e.contains("0 to 1e9"),
            "{e}"
        );
        // The shipped value and the test suite's 1 µm arm stay valid.
        assert!(with("arm_m = 0.020", "arm_m = 1.0e-6").is_ok());
    }

    #[test]
    fn numbers_in_errors_are_short() {
        let e = message("span_m = 0.104488", "span_m = -1e308");
        assert!(e.contains("= -1e308") && e.len() < 200, "{e}");
        let e = message("velocity_min_m_s = 380.0", "velocity_min_m_s = 1e-300");
        assert!(e.contains("1e-300") && !e.contains("0.0000000"), "{e}");
    }

    #[test]
    fn a_plate_has_exactly_four_edges() {
        const PANEL: &str = include_str!("../../examples/panel_ssss.toml");
        let edges = "edges = [\"simply_supported\", \"simply_supported\", \"simply_supported\", \"simply_supported\"]";
        assert!(PANEL.contains(edges));
        let five = PANEL.replace(
            edges,
            "edges = [\"clamped\", \"clamped\", \"clamped\", \"clamped\", \"free\"]",
        );
        let e = parse(&five, Path::new("panel.toml"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("structure.plate.edges")
                && e.contains("5 entries")
                && e.contains("exactly 4"),
            "{e}"
        );
        let three = PANEL.replace(edges, "edges = [\"clamped\", \"clamped\", \"clamped\"]");
        assert!(parse(&three, Path::new("panel.toml")).is_err());
        assert!(parse(PANEL, Path::new("panel.toml")).is_ok());
    }

    #[test]
    fn a_syntax_error_gives_the_line_and_not_the_text() {
        let e = parse(
            "[model]\nname = \"x\"\nroot:$6$secret:19000:0:99999:7:::\n",
            Path::new("s.toml"),
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.starts_with("s.toml: line 3") && !e.contains("secret"),
            "{e}"
        );
    }

    #[test]
    fn modal_matrices_are_symmetric_definite_and_well_conditioned() {
        let e = modal_message(STIFFNESS, "stiffness = [[1.0, 0.5], [0.0, 1.0]]");
        assert!(
            e.contains("structure.modal.stiffness is not symmetric"),
            "{e}"
        );
        let e = modal_message(
            "damping = [[0.0, 0.0], [0.0, 0.0]]",
            "damping = [[1.0, 0.5], [0.0, 1.0]]",
        );
        assert!(
            e.contains("structure.modal.damping is not symmetric"),
            "{e}"
        );
        let e = modal_message(STIFFNESS, "stiffness = [[1.0, 0.0], [0.0, -1.0]]");
        assert!(
            e.contains("stiffness is not positive semi-definite") && e.contains("-1"),
            "{e}"
        );
        let e = modal_message(
            "damping = [[0.0, 0.0], [0.0, 0.0]]",
            "damping = [[1.0, 2.0], [2.0, 1.0]]",
        );
        assert!(e.contains("damping is not positive semi-definite"), "{e}");
        let e = modal_message(MASS, "mass = [[1.0, 0.0], [0.0, 1e-14]]");
        assert!(
            e.contains("mass is ill-conditioned") && e.contains("1e12"),
            "{e}"
        );
        let e = modal_message(MASS, "mass = [[1e-320, 0.0], [0.0, 1e-320]]");
        assert!(
            e.contains("structure.modal.mass[0][0]") && e.contains("1e-30 to 1e30"),
            "{e}"
        );
        // A rigid mode (a zero stiffness eigenvalue) is allowed.
        assert!(modal_with(STIFFNESS, "stiffness = [[0.0, 0.0], [0.0, 1.0]]").is_ok());
    }
}
