"""The nonlinear boundary and the equivalent system from Python against the command line's
``--json`` (the same library call; every number equal to the last digit, the run's wall time
aside)."""

import json

import pytest

import pneuflutter
from conftest import cli_json


def _without_wall_time(d):
    d = dict(d)
    d.pop("wall_time_s")
    return d


@pytest.mark.parametrize("criterion,friction,flags", [
    ("paper", "both", ["--both-friction"]),
    ("floquet", False, ["--no-friction"]),
    ("damping", False, []),
])
def test_boundary_equals_the_cli_json(examples, criterion, friction, flags):
    path = examples / "clamped_fin.toml"
    # DC 0 with friction is refused (stiction has no linearization): pulsed DCs only there.
    dcs = [20, 40] if friction == "both" else [0, 40]
    r = pneuflutter.Model.load(path).boundary(dc=dcs, criterion=criterion,
                                              friction=friction, velocity_start=520)
    cli = cli_json("boundary", path, "--dc", ",".join(map(str, dcs)), "--criterion", criterion,
                   "--velocity-start", 520, *flags)
    assert _without_wall_time(r.to_dict()) == _without_wall_time(cli)
    json.dumps(r.to_dict())
    assert r.criterion == criterion
    assert not r.unresolved
    (d_a, u_a), (d_b, u_b) = r.curve(friction=False)
    assert (d_a, d_b) == (dcs[0], 40.0) and 520 < u_b < u_a
    if friction == "both":
        # The paper: friction raises the boundary (docs/calibration.md, Fig 5).
        assert all(f > u for (_, f), (_, u) in zip(r.curve(friction=True),
                                                   r.curve(friction=False)))


def test_boundary_refusals_name_the_keyword(examples):
    m = pneuflutter.Model.load(examples / "clamped_fin.toml")
    with pytest.raises(pneuflutter.ModelError, match="dc 150: allowed is a duty cycle"):
        m.boundary(dc=[150])
    with pytest.raises(pneuflutter.ModelError, match="dc 20: the duty cycle is given twice"):
        m.boundary(dc=[20, 20])
    with pytest.raises(pneuflutter.ModelError, match="velocity_max 500: allowed is a velocity above"):
        m.boundary(dc=[20], velocity_start=600, velocity_max=500)
    with pytest.raises(pneuflutter.ModelError, match="allowed are \"paper\""):
        m.boundary(criterion="nope")
    with pytest.raises(pneuflutter.ModelError, match="friction 'x'"):
        m.boundary(friction="x")
    with pytest.raises(pneuflutter.ModelError, match="duration 0.1: allowed is at least 8 PWM"):
        m.boundary(dc=[20], duration=0.1)
    with pytest.raises(pneuflutter.ModelError, match="no \\[actuator\\] table"):
        pneuflutter.Model.load(examples / "panel_ssss.toml").boundary()


def test_equivalent_equals_the_cli_json(examples):
    path = examples / "clamped_fin.toml"
    r = pneuflutter.Model.load(path).equivalent(dc=[20, 40], with_nonlinear=True)
    cli = cli_json("equivalent", path, "--dc", "20,40", "--with-nonlinear")
    assert _without_wall_time(r.to_dict()) == _without_wall_time(cli)
    springs = r.springs("max")
    assert [s[0] for s in springs] == [20, 40]
    # Eq 17: the max-P/V spring is the stiffest of the three at each DC.
    for dc, k_max, _ in springs:
        assert all(k_max >= k for d, k, _ in r.springs("min") if d == dc)
    assert len(r.nonlinear) == 2


@pytest.mark.parametrize("fmt", ["csv", "op4", "bdf"])
def test_export_writes_what_the_cli_writes(examples, tmp_path, fmt):
    import subprocess
    from conftest import cli_bin
    path = examples / "clamped_fin.toml"
    ours, theirs = tmp_path / "py", tmp_path / "cli"
    r = pneuflutter.Model.load(path).export(ours, 500.0, format=fmt)
    out = subprocess.run([cli_bin(), "export", str(path), "--velocity", "500", "--format", fmt,
                          "--out", str(theirs)], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert r["format"] == fmt and r["files"]
    assert r["message"].replace(str(ours), str(theirs)) == out.stderr.strip()
    for name in r["files"]:
        assert (ours / name).read_bytes() == (theirs / name).read_bytes(), name
    with pytest.raises(pneuflutter.ModelError, match="allowed are \"csv\""):
        pneuflutter.Model.load(path).export(ours, 500.0, format="xls")
