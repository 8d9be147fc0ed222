//! The Python extension `pneuflutter._core` (PyO3): a model loaded or parsed by the library,
//! its modes, linear flutter by [`pneuflutter::analysis::flutter`] (the method chosen for the
//! model's kind, as on the command line) and time simulation, results as the command line's
//! `--json` objects and histories as NumPy arrays. Long calls
//! release the GIL. The Python-facing API is in `pneuflutter/__init__.py`.

use std::path::PathBuf;

use numpy::{PyArray2, ToPyArray};
use pneuflutter::analysis::simulation::{SimulateNames, SimulateRequest};
use pneuflutter::analysis::{FlutterMethod, FlutterRequest, OptionNames};
use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

create_exception!(
    _core,
    ModelError,
    PyValueError,
    "A model file, a key or an option the library refuses; the message names the file, the key, what is wrong and what is allowed."
);

/// The message of an error with its causes, as the command line prints them.
fn message(e: &(dyn std::error::Error + 'static)) -> String {
    let mut text = e.to_string();
    for cause in pneuflutter::errors::new_causes(e) {
        text.push_str("\n  caused by: ");
        text.push_str(&cause);
    }
    text
}

fn refuse(e: &(dyn std::error::Error + 'static)) -> PyErr {
    ModelError::new_err(message(e))
}

/// A validated model.
#[pyclass(module = "pneuflutter._core", frozen)]
struct Model {
    model: pneuflutter::model::Model,
    /// The model file's TOML text (for variants).
    text: String,
}

#[pymethods]
impl Model {
    /// Load and validate a model file.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        py.detach(|| {
            let text = std::fs::read_to_string(&path).ok();
            let model = pneuflutter::model::load(&path).map_err(|e| refuse(&e))?;
            Ok(Self {
                model,
                text: text.unwrap_or_default(),
            })
        })
    }

    /// Parse and validate a model given as TOML text; `path` names it in messages and anchors
    /// its relative paths (a `.qtab`, an `.op4`).
    #[staticmethod]
    #[pyo3(signature = (text, path = PathBuf::from("model.toml")))]
    fn from_toml(py: Python<'_>, text: String, path: PathBuf) -> PyResult<Self> {
        py.detach(|| {
            let model = pneuflutter::model::parse(&text, &path).map_err(|e| refuse(&e))?;
            Ok(Self { model, text })
        })
    }

    /// The model with numeric keys set (`{"flight.altitude_m": 5000.0}`), validated again.
    fn with_values(&self, py: Python<'_>, values: Vec<(String, f64)>) -> PyResult<Self> {
        py.detach(|| {
            let mut table: toml::Table = toml::from_str(&self.text)
                .map_err(|e| ModelError::new_err(format!("{}: {e}", self.model.file.display())))?;
            for (key, value) in &values {
                pneuflutter::model::variant::set_number(&mut table, key, *value, "values")
                    .map_err(|e| refuse(&e))?;
            }
            let text = toml::to_string(&table).map_err(|e| ModelError::new_err(e.to_string()))?;
            let model =
                pneuflutter::model::parse(&text, &self.model.file).map_err(|e| refuse(&e))?;
            Ok(Self { model, text })
        })
    }

    #[getter]
    fn name(&self) -> &str {
        &self.model.name
    }

    #[getter]
    fn file(&self) -> PathBuf {
        self.model.file.clone()
    }

    /// The normal modes (the `modes --json` object, as JSON text).
    #[pyo3(signature = (pitch_stiffness = None))]
    fn modes_json(&self, py: Python<'_>, pitch_stiffness: Option<f64>) -> PyResult<String> {
        py.detach(|| {
            let report =
                pneuflutter::analysis::modes(&self.model, pitch_stiffness, &OptionNames::KEYWORDS)
                    .map_err(|e| refuse(&e))?;
            serde_json::to_string(&report).map_err(|e| ModelError::new_err(e.to_string()))
        })
    }

    /// The coupled time simulation after a DC step: the `simulate --json` object as JSON text,
    /// and the history as NumPy arrays (the columns of `time_history.csv`, `modal` as an
    /// array modes × samples, and a missile's `body_heave_m`, `body_pitch_deg`).
    #[pyo3(signature = (velocity, dc = None, duration = None, dt = None, friction = false, schedule_1 = None, schedule_2 = None, disturbance_deg = None))]
    #[allow(clippy::too_many_arguments)]
    fn simulate_json<'py>(
        &self,
        py: Python<'py>,
        velocity: f64,
        dc: Option<f64>,
        duration: Option<f64>,
        dt: Option<f64>,
        friction: bool,
        schedule_1: Option<Vec<(f64, f64)>>,
        schedule_2: Option<Vec<(f64, f64)>>,
        disturbance_deg: Option<f64>,
    ) -> PyResult<(String, Bound<'py, PyDict>)> {
        if dc.is_some() && (schedule_1.is_some() || schedule_2.is_some()) {
            return Err(ModelError::new_err(
                "dc: not with schedule_1 / schedule_2 (a schedule replaces the step); allowed is one of them",
            ));
        }
        let schedules = pneuflutter::analysis::checks::schedules(
            ["schedule_1", "schedule_2"],
            [schedule_1.as_deref(), schedule_2.as_deref()],
        )
        .map_err(ModelError::new_err)?;
        let request = SimulateRequest {
            velocity_m_s: velocity,
            dc_percent: dc,
            schedules,
            duration_s: duration,
            time_step_s: dt,
            friction,
            disturbance_deg,
            names: SimulateNames::KEYWORDS,
        };
        let report = py.detach(|| {
            pneuflutter::analysis::simulation::simulate_model(&self.model, &request)
                .map_err(|e| refuse(&e))
        })?;
        let summary = serde_json::to_string(&report.result.summary)
            .map_err(|e| ModelError::new_err(e.to_string()))?;
        let h = &report.result.history;
        let d = PyDict::new(py);
        let columns: [(&str, &Vec<f64>); 9] = [
            ("time_s", &h.time_s),
            ("fin_pitch_deg", &h.fin_pitch_deg),
            ("pitch_rate_deg_s", &h.pitch_rate_deg_s),
            ("pressure_1_pa", &h.pressure_pa[0]),
            ("pressure_2_pa", &h.pressure_pa[1]),
            ("p_over_v_1_pa_m3", &h.p_over_v_pa_m3[0]),
            ("p_over_v_2_pa_m3", &h.p_over_v_pa_m3[1]),
            ("hinge_moment_nm", &h.hinge_moment_nm),
            ("friction_moment_nm", &h.friction_moment_nm),
        ];
        for (name, v) in columns {
            d.set_item(name, v.as_slice().to_pyarray(py))?;
        }
        let modal =
            PyArray2::from_vec2(py, &h.modal).map_err(|e| ModelError::new_err(e.to_string()))?;
        d.set_item("modal", modal)?;
        if let Some(m) = &report.missile {
            d.set_item("body_heave_m", m.body_heave_m.as_slice().to_pyarray(py))?;
            d.set_item("body_pitch_deg", m.body_pitch_deg.as_slice().to_pyarray(py))?;
        }
        Ok((summary, d))
    }

    /// Linear flutter (the `flutter --json` object, as JSON text).
    #[pyo3(signature = (method = "root-locus", pitch_stiffness = None, velocity_min = None, velocity_max = None, velocity_points = None))]
    fn flutter_json(
        &self,
        py: Python<'_>,
        method: &str,
        pitch_stiffness: Option<f64>,
        velocity_min: Option<f64>,
        velocity_max: Option<f64>,
        velocity_points: Option<usize>,
    ) -> PyResult<String> {
        let method = match method {
            "root-locus" | "root_locus" => FlutterMethod::RootLocus,
            "pk" | "p-k" => FlutterMethod::Pk,
            "k" => FlutterMethod::K,
            other => {
                return Err(ModelError::new_err(format!(
                    "method {other:?}: allowed are \"root-locus\", \"pk\" and \"k\""
                )));
            }
        };
        let request = FlutterRequest {
            method,
            pitch_stiffness_nm_per_rad: pitch_stiffness,
            velocity_min_m_s: velocity_min,
            velocity_max_m_s: velocity_max,
            velocity_points,
            names: OptionNames::KEYWORDS,
        };
        py.detach(|| {
            let report =
                pneuflutter::analysis::flutter(&self.model, &request).map_err(|e| refuse(&e))?;
            serde_json::to_string(&report).map_err(|e| ModelError::new_err(e.to_string()))
        })
    }

    /// The nonlinear flutter boundary over duty cycles (the `boundary --json` object, as JSON
    /// text): `criterion` "paper", "damping" or "floquet"; `friction` "off", "on" or "both".
    #[pyo3(signature = (dc = None, criterion = "paper", friction = "off", velocity_start = None, velocity_max = None, steps = None, tolerance = None, duration = None, dt = None, disturbance_deg = None))]
    #[allow(clippy::too_many_arguments)]
    fn boundary_json(
        &self,
        py: Python<'_>,
        dc: Option<Vec<f64>>,
        criterion: &str,
        friction: &str,
        velocity_start: Option<f64>,
        velocity_max: Option<f64>,
        steps: Option<(f64, f64)>,
        tolerance: Option<f64>,
        duration: Option<f64>,
        dt: Option<f64>,
        disturbance_deg: Option<f64>,
    ) -> PyResult<String> {
        use pneuflutter::analysis::boundary::{
            BoundaryNames, BoundaryRequest, Criterion, FrictionCases, boundary,
        };
        let criterion = Criterion::from_name(criterion).ok_or_else(|| {
            ModelError::new_err(format!(
                "criterion {criterion:?}: allowed are \"paper\", \"damping\" and \"floquet\""
            ))
        })?;
        let friction = match friction {
            "off" => FrictionCases::Off,
            "on" => FrictionCases::On,
            "both" => FrictionCases::Both,
            other => {
                return Err(ModelError::new_err(format!(
                    "friction {other:?}: allowed are \"off\", \"on\" and \"both\""
                )));
            }
        };
        let request = BoundaryRequest {
            dc_percent: dc,
            criterion,
            friction,
            velocity_start_m_s: velocity_start,
            velocity_max_m_s: velocity_max,
            steps_m_s: steps,
            tolerance_m_s: tolerance,
            duration_s: duration,
            time_step_s: dt,
            disturbance_deg,
            names: BoundaryNames::KEYWORDS,
        };
        py.detach(|| {
            let report = boundary(&self.model, &request).map_err(|e| refuse(&e))?;
            serde_json::to_string(&report).map_err(|e| ModelError::new_err(e.to_string()))
        })
    }

    /// The model's matrices at one flight point written to `out` (as `pneuflutter export`):
    /// `format` "csv", "op4" or "bdf"; returns what was written, as JSON text.
    #[pyo3(signature = (out, velocity, format = "csv", dt = None, pitch_stiffness = None, table_velocities = None))]
    #[allow(clippy::too_many_arguments)]
    fn export_json(
        &self,
        py: Python<'_>,
        out: PathBuf,
        velocity: f64,
        format: &str,
        dt: Option<f64>,
        pitch_stiffness: Option<f64>,
        table_velocities: Option<Vec<f64>>,
    ) -> PyResult<String> {
        use pneuflutter::report::exporter::{ExportFormat, ExportNames, ExportRequest, export};
        let format = ExportFormat::from_name(format).ok_or_else(|| {
            ModelError::new_err(format!(
                "format {format:?}: allowed are \"csv\", \"op4\" and \"bdf\""
            ))
        })?;
        let request = ExportRequest {
            velocity_m_s: velocity,
            out,
            format,
            time_step_s: dt,
            pitch_stiffness_nm_per_rad: pitch_stiffness,
            table_velocities_m_s: table_velocities,
            names: ExportNames::KEYWORDS,
        };
        py.detach(|| {
            let summary = export(&self.model, &request).map_err(|e| refuse(&e))?;
            serde_json::to_string(&summary).map_err(|e| ModelError::new_err(e.to_string()))
        })
    }

    /// The equivalent linear system of Eq 17 (the `equivalent --json` object, as JSON text).
    #[pyo3(signature = (dc = None, velocity = None, with_nonlinear = false, velocity_start = None))]
    fn equivalent_json(
        &self,
        py: Python<'_>,
        dc: Option<Vec<f64>>,
        velocity: Option<f64>,
        with_nonlinear: bool,
        velocity_start: Option<f64>,
    ) -> PyResult<String> {
        use pneuflutter::analysis::equivalent::{EquivalentNames, EquivalentRequest, equivalent};
        let request = EquivalentRequest {
            dc_percent: dc,
            velocity_m_s: velocity,
            with_nonlinear,
            velocity_start_m_s: velocity_start,
            names: EquivalentNames::KEYWORDS,
        };
        py.detach(|| {
            let report = equivalent(&self.model, &request, &|| {}).map_err(|e| refuse(&e))?;
            serde_json::to_string(&report).map_err(|e| ModelError::new_err(e.to_string()))
        })
    }
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // Bit-identical results for any thread count, as the binary (docs/architecture.md).
    pneuflutter::linalg::sequential_kernels();
    m.add_class::<Model>()?;
    m.add("ModelError", m.py().get_type::<ModelError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
