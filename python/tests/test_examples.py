"""The notebook-style examples of python/examples run as scripts and draw their figures."""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_fig5_envelope_example_runs(tmp_path):
    out = subprocess.run(
        [sys.executable, str(ROOT / "python" / "examples" / "fig5_envelope.py"), str(tmp_path)],
        capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stdout + out.stderr
    for name in ["fig5.png", "envelope.png"]:
        png = (tmp_path / name).read_bytes()
        assert png.startswith(b"\x89PNG") and len(png) > 10_000, name
    # Fig 5 as the paper reads it: friction raises every boundary.
    ratios = [float(t.split(": ")[1]) for t in
              out.stdout.split("friction / no friction: ")[1].splitlines()[0].split(", ")]
    assert len(ratios) == 20 and min(ratios) > 1.0
    print(out.stdout)
