//! The Python package (python/, PyO3 + maturin), installed by the README's command into a test
//! venv (`target/python-venv`, its pinned python/tests/requirements.txt: pytest, Dask), then
//! its pytest suite: every result equal to this binary's `--json` to the last digit, model
//! errors with the binary's messages, and a sweep on a Dask LocalCluster of 2 workers equal to
//! the serial one.
//!
//! The extension is built in this build's own target directory with Cargo's `dev` profile
//! (`MATURIN_PEP517_ARGS=--profile dev`; python/Cargo.toml's dev profile is the root's), so that
//! the dependencies `cargo test` has just compiled (faer, rayon, serde, ...) are reused, not
//! compiled again in release: on CI's 2 cores that is 3.5 minutes less. The library inside
//! is compiled as a dependency at `opt-level = 3`; its results are those of the release build
//! (no fast-math, no contraction: optimization does not change floating-point results, which
//! the equal-to-the-binary checks of the suite confirm). A user's `pip install ./python` builds
//! the release profile.

mod common;

use std::path::Path;
use std::process::Command;

#[test]
fn the_python_package_installs_and_its_tests_pass() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let python = common::venv::build(
        "python-venv",
        &root.join("python/tests/requirements.txt"),
        "import pytest, distributed",
    )
    .unwrap_or_else(|e| {
        panic!("the Python test venv could not be set up (python3 with venv and PyPI): {e}")
    });
    let target = Path::new(env!("CARGO_TARGET_TMPDIR")).parent().unwrap();
    // The README's install command.
    common::venv::step(
        Command::new(&python)
            .args([
                "-m",
                "pip",
                "install",
                "--no-input",
                "--disable-pip-version-check",
            ])
            .arg(root.join("python"))
            .env("CARGO_TARGET_DIR", target)
            .env("MATURIN_PEP517_ARGS", "--profile dev"),
        "pip install ./python",
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let out = Command::new(&python)
        .args(["-m", "pytest", "-q", "-p", "no:cacheprovider", "-s"])
        .arg(root.join("python/tests"))
        .env("PNEUFLUTTER_BIN", env!("CARGO_BIN_EXE_pneuflutter"))
        .env("PYTHONDONTWRITEBYTECODE", "1")
        .current_dir(root)
        .output()
        .expect("pytest runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    println!("{stdout}");
    assert!(
        out.status.success(),
        "pytest python/tests failed:\n{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains(" passed"), "pytest ran no test:\n{stdout}");
}
