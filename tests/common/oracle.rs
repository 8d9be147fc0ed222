//! The Python test oracle (pyNastran from PyPI): a virtual environment under `target/`,
//! created on first use with the pinned `tests/oracle/requirements.txt` and reused while that
//! file is unchanged. A file lock keeps parallel test binaries from building it twice. If it
//! cannot be built (no `python3` with `venv`, no access to PyPI) the calling test fails with the
//! reason: an oracle test never passes without its oracle.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

/// The repository's `tests/oracle` directory (the scripts and the requirements).
pub fn dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/oracle")
}

/// The venv's Python, with the requirements installed (built once per test process).
pub fn python() -> &'static Path {
    static PYTHON: OnceLock<PathBuf> = OnceLock::new();
    PYTHON.get_or_init(|| {
        set_up().unwrap_or_else(|e| {
            panic!(
                "the pyNastran test oracle could not be set up: {e}\n\
                 It needs `python3` (3.9-3.12, with the venv module; another interpreter via \
                 PNEUFLUTTER_PYTHON) and access to PyPI; it installs tests/oracle/requirements.txt \
                 into target/oracle-venv."
            )
        })
    })
}

/// A command running `tests/oracle/SCRIPT` with the oracle's Python (writing no `.pyc` into
/// the source tree).
pub fn script(script: &str) -> Command {
    let mut c = Command::new(python());
    c.env("PYTHONDONTWRITEBYTECODE", "1")
        .arg(dir().join(script));
    c
}

/// Run `tests/oracle/SCRIPT args…` with the oracle's Python, asserting success.
pub fn run(name: &str, args: &[&std::ffi::OsStr]) {
    output(name, args);
}

/// Run `tests/oracle/SCRIPT args…` with the oracle's Python, asserting success; its stdout.
pub fn output(name: &str, args: &[&std::ffi::OsStr]) -> String {
    let out = script(name)
        .args(args)
        .output()
        .expect("the oracle's python runs");
    assert!(
        out.status.success(),
        "oracle {name} {args:?} failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn set_up() -> Result<PathBuf, String> {
    super::venv::build(
        "oracle-venv",
        &dir().join("requirements.txt"),
        "import pyNastran.op4.op4, numpy, scipy",
    )
}

/// The input of `deck_fin.py`: the mesh our TOML fin `spec` is solved on, with the hinge spring
/// `spring` and the fictitious pitch inertia `inertia` (see the script for the keys); `extra`
/// keys added.
pub fn fin_mesh_json(
    spec: &pneuflutter::model::FinSpec,
    spring: f64,
    inertia: f64,
    extra: serde_json::Value,
) -> (serde_json::Value, pneuflutter::structure::mesh::QuadMesh) {
    let fin = pneuflutter::system::fin_structure(spec, spring);
    let (mesh, sections, _) = fin.mesh_sections().unwrap();
    let mut v = serde_json::json!({
        "grids": mesh.nodes,
        "quads": mesh.elements,
        "sections": sections
            .iter()
            .map(|s| [s.thickness_m, s.young_pa, s.poisson_ratio, s.density_kg_m3])
            .collect::<Vec<_>>(),
        "root": (0..=mesh.n_x).map(|j| mesh.node_index(0, j)).collect::<Vec<_>>(),
        "hinge": [spec.hinge_chord_fraction * spec.planform.root_chord_m, 0.0],
        "spring": spring,
        "inertia": inertia,
        "modes": spec.modes,
    });
    if let (Some(o), serde_json::Value::Object(e)) = (v.as_object_mut(), extra) {
        o.extend(e);
    }
    (v, mesh)
}
