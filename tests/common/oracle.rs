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
    let out = script(name)
        .args(args)
        .output()
        .expect("the oracle's python runs");
    assert!(
        out.status.success(),
        "oracle {name} {args:?} failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn set_up() -> Result<PathBuf, String> {
    let requirements = dir().join("requirements.txt");
    let wanted = std::fs::read_to_string(&requirements)
        .map_err(|e| format!("cannot read {}: {e}", requirements.display()))?;
    let target = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .parent()
        .ok_or("no target directory")?
        .to_path_buf();
    let venv = target.join("oracle-venv");
    let python = if cfg!(windows) {
        venv.join("Scripts").join("python.exe")
    } else {
        venv.join("bin").join("python")
    };
    let stamp = venv.join("pneuflutter-requirements.txt");
    std::fs::create_dir_all(&target).map_err(|e| e.to_string())?;
    let lock_path = target.join("oracle-venv.lock");
    let lock = std::fs::File::create(&lock_path)
        .map_err(|e| format!("cannot create {}: {e}", lock_path.display()))?;
    lock.lock()
        .map_err(|e| format!("cannot lock {}: {e}", lock_path.display()))?;
    // Under the lock: another process may have built it meanwhile.
    if python.exists() && std::fs::read_to_string(&stamp).ok().as_deref() == Some(&wanted) {
        return Ok(python);
    }
    let _ = std::fs::remove_dir_all(&venv);
    let base = std::env::var("PNEUFLUTTER_PYTHON").unwrap_or_else(|_| "python3".into());
    step(
        Command::new(&base).args(["-m", "venv"]).arg(&venv),
        "create the venv",
    )?;
    step(
        Command::new(&python)
            .args([
                "-m",
                "pip",
                "install",
                "--no-input",
                "--disable-pip-version-check",
                "-r",
            ])
            .arg(&requirements),
        "pip install -r tests/oracle/requirements.txt",
    )?;
    step(
        Command::new(&python).args(["-c", "import pyNastran.op4.op4, numpy, scipy"]),
        "import pyNastran",
    )?;
    std::fs::write(&stamp, &wanted).map_err(|e| e.to_string())?;
    Ok(python)
}

fn step(cmd: &mut Command, what: &str) -> Result<(), String> {
    let out = cmd
        .output()
        .map_err(|e| format!("{what}: cannot run {:?}: {e}", cmd.get_program()))?;
    if out.status.success() {
        Ok(())
    } else {
        let err = String::from_utf8_lossy(&out.stderr);
        let tail: Vec<&str> = err.lines().rev().take(15).collect();
        Err(format!(
            "{what} failed ({}):\n{}",
            out.status,
            tail.into_iter().rev().collect::<Vec<_>>().join("\n")
        ))
    }
}
